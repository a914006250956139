//! A quick `vibro figure` panel rendered by a real SVG renderer (resvg, with the bundled
//! DejaVu Sans for the labels) is a non-blank image with its coloured curves.
//!
//! The panel is drawn by the `vibro` binary of the workspace's test build
//! (`target/opt-test/vibro`, built by `cargo test --workspace --profile opt-test`), or the
//! one `VIBRO_CLI` names.

use resvg::{tiny_skia, usvg};
use std::path::PathBuf;
use std::process::Command;

/// The `vibro` binary to drive; a missing one fails the check with how to build it.
fn vibro_binary() -> PathBuf {
    let binary = std::env::var_os("VIBRO_CLI").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/opt-test/vibro"),
        PathBuf::from,
    );
    assert!(
        binary.is_file(),
        "no vibro binary at {}: run `cargo test --workspace --profile opt-test` first, or set VIBRO_CLI",
        binary.display()
    );
    binary
}

/// Rasterises an SVG as a browser would, with the font the figures embed in their metrics.
fn render(svg: &str) -> tiny_skia::Pixmap {
    let mut fonts = usvg::fontdb::Database::new();
    fonts.load_font_data(include_bytes!("../../assets/DejaVuSans.ttf").to_vec());
    fonts.set_sans_serif_family("DejaVu Sans");
    let options = usvg::Options {
        fontdb: std::sync::Arc::new(fonts),
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(svg, &options).expect("the figure is valid SVG");
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height()).expect("non-empty");
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap
}

#[test]
#[ignore = "slow tier: cargo test -p vibro-render-check --profile opt-test --features render -- --ignored"]
fn a_rendered_panel_is_not_blank() {
    let dir = std::env::temp_dir().join(format!("vibro-render-{}", std::process::id()));
    let dir_text = dir.display().to_string();
    let done = Command::new(vibro_binary())
        .args(["figure", "fig3b", "--quick", "--out-dir", &dir_text])
        .output()
        .expect("vibro runs");
    assert!(
        done.status.success(),
        "the figure is drawn: {}",
        String::from_utf8_lossy(&done.stderr)
    );
    let svg = std::fs::read_to_string(dir.join("fig3b.svg")).unwrap();
    let pixmap = render(&svg);
    let pixels: Vec<&[u8]> = pixmap.data().chunks(4).collect();
    let total = pixels.len();
    let inked = pixels
        .iter()
        .filter(|p| p.iter().take(3).any(|&c| c < 200))
        .count();
    let coloured = pixels
        .iter()
        .filter(|p| (i32::from(p[0]) - i32::from(p[2])).abs() > 60)
        .count();
    assert!(pixmap.width() >= 600 && pixmap.height() >= 400);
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
