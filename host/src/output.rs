//! Writers shared by the commands.

use crate::cli::Theory;
use serde_json::{json, Value};
use vibro_core::Averaged;

/// A number as text that round-trips exactly and stays short: plain decimals for
/// moderate magnitudes, exponent notation for the rest (Rust's `{}` would print
/// `1e-300` with three hundred zeros).
pub fn format_number(x: f64) -> String {
    let magnitude = x.abs();
    if x == 0.0 || (1e-4..1e15).contains(&magnitude) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// The model parameters as given and effective, with the theory and its loss model,
/// for every JSON output of the theory.
pub fn params_json(model: &Averaged, theory: Theory) -> Value {
    let mut v = params_json_of(model.params());
    v["theory"] = json!(theory.name());
    v["loss"] = json!(model.loss_model().name());
    v["loss_factor"] = json!(model.loss_factor());
    v
}

/// The peak resident memory of this process so far (Linux `VmHWM`), if known.
pub fn peak_memory_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// The model parameters without a loss model (the Monte Carlo has none).
pub fn params_json_of(p: &vibro_core::Params) -> Value {
    json!({
        "a": p.a(),
        "b": p.b(),
        "c": p.c(),
        "f": p.f(),
        "r": p.r(),
        "eps": p.eps(),
        "b_eff": p.b_eff(),
        "c_eff": p.c_eff(),
        "f_eff": p.f_eff(),
    })
}

/// Registers the bundled DejaVu Sans as the plots' "sans-serif", so that text renders
/// without any system font (host/assets, with its licence).
pub fn register_font() -> Result<(), crate::error::CliError> {
    plotters::style::register_font(
        "sans-serif",
        plotters::style::FontStyle::Normal,
        include_bytes!("../assets/DejaVuSans.ttf"),
    )
    .map_err(|_| crate::error::CliError::internal("the bundled font could not be loaded"))
}

/// Creates `--out` if needed and checks that it is writable, so that a command fails
/// with a clear message before its work rather than after it.
pub fn prepare_out_dir(out: &std::path::Path) -> Result<(), crate::error::CliError> {
    use crate::error::CliError;
    std::fs::create_dir_all(out).map_err(|e| {
        CliError::usage(format!(
            "--out {}: cannot create the directory: {e}",
            out.display()
        ))
    })?;
    let probe = out.join(".vibro-write-test");
    std::fs::write(&probe, b"")
        .map_err(|e| CliError::usage(format!("--out {}: not writable: {e}", out.display())))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}
