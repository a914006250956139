//! `vibro validity --quick`: the whole grid runs, every file is written, and the map
//! tells the theories apart where their errors are far above the quick run's noise.

mod common;

#[test]
fn quick_map_covers_the_grid_and_separates_the_theories() {
    let dir = common::run_into_temp_dir("validity", &["validity", "--quick"]);
    for name in [
        "map.md",
        "mean_energy.svg",
        "impact_rate.svg",
        "l1_energy.svg",
        "l1_displacement.svg",
        "l1_velocity.svg",
    ] {
        let len = std::fs::metadata(dir.join(name))
            .map(|m| m.len())
            .unwrap_or(0);
        assert!(len > 1000, "{name} written ({len} bytes)");
    }
    let map: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("map.json")).unwrap()).unwrap();
    assert_eq!(map["corrected"], "calibrated");
    let cells = map["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 7 * 4, "r x eps grid");
    let error = |r: f64, eps: f64, theory: &str| -> (f64, f64) {
        let cell = cells
            .iter()
            .find(|c| c["r"].as_f64() == Some(r) && c["eps"].as_f64() == Some(eps))
            .unwrap();
        let mc = &cell["monte_carlo"]["mean_energy"];
        let rel_se = mc["stderr"].as_f64().unwrap() / mc["value"].as_f64().unwrap();
        let e = cell["theories"][theory]["mean_energy_rel_error"]
            .as_f64()
            .unwrap();
        (e, rel_se)
    };
    for cell in cells {
        for theory in [
            "paper",
            "ivanov",
            "energy",
            "sawtooth",
            "jump",
            "linear-exact",
            "calibrated",
        ] {
            let t = &cell["theories"][theory];
            for key in [
                "mean_energy_rel_error",
                "impact_rate_rel_error",
                "l1_energy",
                "l1_displacement",
                "l1_velocity",
            ] {
                assert!(
                    t[key].as_f64().is_some_and(f64::is_finite),
                    "{key} of {theory}"
                );
            }
        }
    }
    // r = 0.7, eps = 0.01: the full map (docs/fidelity.md) has the paper 11 % high, the
    // jump theory 1.6 % low and the corrected (calibrated) one within 0.1 %. The quick run's standard error is about 1.5 %, so
    // 4 se either side still separates them.
    let (paper, se) = error(0.7, 0.01, "paper");
    assert!(se > 0.005 && se < 0.03, "quick se {se}");
    assert!(
        (paper - 0.12).abs() < 0.01 + 4.0 * se,
        "paper error {paper}"
    );
    let (jump, se) = error(0.7, 0.01, "jump");
    assert!((jump + 0.016).abs() < 4.0 * se, "jump error {jump}");
    let (corrected, se) = error(0.7, 0.01, "calibrated");
    assert!(corrected.abs() < 4.0 * se, "corrected error {corrected}");
    let _ = std::fs::remove_dir_all(&dir);
}
