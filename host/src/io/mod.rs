//! The files vibro writes and reads: numbers as text, atomic writes, the JSON of a
//! model, a run read back for a merge.

pub mod run_record;

use crate::error::Error;
use crate::law::Theory;
use crate::named::Named;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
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

/// The peak resident memory of this process so far (Linux `VmHWM`), if known: since
/// its start, or since the last restart of the peak (the bench restarts it).
pub fn peak_memory_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// The model parameters without a loss model (the Monte Carlo has none).
pub fn params_json_of(p: &vibro_core::Params) -> Value {
    serde_json::to_value(run_record::ModelRecord::of(p)).unwrap_or(Value::Null)
}

/// Draws into a temporary file and renames it into place, so no half-written file is left.
pub fn draw_tmp(path: &Path, draw: impl FnOnce(&Path) -> Result<(), Error>) -> Result<(), Error> {
    let tmp = tmp_path(path);
    let result =
        draw(&tmp).and_then(|()| std::fs::rename(&tmp, path).map_err(|e| cannot_write(path, e)));
    if result.is_err() {
        // Whatever failed, drawing or the rename, no half-written file stays behind.
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(".tmp");
    path.with_file_name(name)
}

/// Writes a file through a temporary name.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), Error> {
    // The message names the file asked for: the temporary name is ours, not the user's.
    draw_tmp(path, |tmp| {
        std::fs::write(tmp, text).map_err(|e| cannot_write(path, e))
    })
}

fn cannot_write(path: &Path, e: std::io::Error) -> Error {
    Error::file(path.display().to_string(), format!("cannot write: {e}"))
}

/// Refuses to print a result that holds a NaN or an infinity: a bug, never the input's
/// fault, so it says to report the flags.
pub fn check_finite(values: impl IntoIterator<Item = f64>) -> Result<(), Error> {
    if values.into_iter().all(f64::is_finite) {
        Ok(())
    } else {
        Err(Error::NonFinite)
    }
}

/// Every number in a JSON value (a non-finite one as NaN, which serde_json cannot hold
/// as a number anyway).
pub fn json_numbers(value: &Value) -> Vec<f64> {
    fn walk(v: &Value, out: &mut Vec<f64>) {
        match v {
            Value::Number(n) => out.push(n.as_f64().unwrap_or(f64::NAN)),
            Value::Array(a) => a.iter().for_each(|v| walk(v, out)),
            Value::Object(o) => o.values().for_each(|v| walk(v, out)),
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk(value, &mut out);
    out
}
