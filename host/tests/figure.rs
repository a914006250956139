//! `vibro figure` renders a panel that a real SVG renderer turns into a non-blank image.

mod common;

use std::process::Command;

#[test]
fn a_rendered_panel_is_not_blank() {
    let dir = common::run_into_temp_dir("figure", &["figure", "fig3b", "--quick"]);
    let svg = dir.join("fig3b.svg");
    let data: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fig3b.json")).unwrap()).unwrap();
    let curves = data["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 3, "one curve per f");
    for c in curves {
        assert_eq!(c["monte_carlo"]["seed"].as_u64(), Some(2024));
        assert!(
            c["l1"].as_f64().unwrap() < 0.05,
            "r = 0.99 agrees: {}",
            c["l1"]
        );
    }
    // Render with librsvg (installed by .ci/run) and count the pixels that are not white.
    let png = dir.join("fig3b.png");
    let status = Command::new("rsvg-convert")
        .arg(&svg)
        .arg("-o")
        .arg(&png)
        .status();
    let status =
        status.expect("rsvg-convert is installed (Debian librsvg2-bin; .ci/run installs it)");
    assert!(status.success());
    let decoder = png::Decoder::new(std::fs::File::open(&png).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let pixels = buf[..info.buffer_size()].chunks(channels);
    let total = pixels.len();
    let inked = pixels
        .filter(|p| p.iter().take(3).any(|&c| c < 200))
        .count();
    let coloured = buf[..info.buffer_size()]
        .chunks(channels)
        .filter(|p| p.len() >= 3 && (i32::from(p[0]) - i32::from(p[2])).abs() > 60)
        .count();
    assert!(info.width >= 600 && info.height >= 400);
    assert!(
        inked * 100 > total,
        "at least 1 % of the image is drawn ({inked} of {total})"
    );
    assert!(
        coloured > 500,
        "the coloured curves are there ({coloured} pixels)"
    );
    std::fs::remove_dir_all(&dir).ok();
}
