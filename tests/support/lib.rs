//! Shared helpers for the cross-crate tests in `tests/`: tolerances in one place, and
//! the Monte Carlo run the tests vary one field of at a time.

use vibro::engine::{EnsembleBuilder, EnsembleSpec};
use vibro_core::Params;

/// A splitting run of `paths` paths of 1000 time units (20 of burn-in) at `dt = 0.01`,
/// a sample every 8th step, seed 7, 20 bins on the automatic ranges and the default
/// impact speeds: tests change what they vary before building it.
pub fn ensemble(params: Params, paths: u64) -> EnsembleBuilder {
    EnsembleSpec::builder(params)
        .burn(20.0)
        .time(1000.0)
        .sample_every(8)
        .paths(paths)
        .seed(7)
        .bins(20)
}

/// Distance in units in the last place between two finite binary64 numbers.
pub fn ulp_distance(x: f64, y: f64) -> u64 {
    fn ordered(v: f64) -> i64 {
        let bits = v.to_bits() as i64;
        if bits < 0 {
            i64::MIN - bits
        } else {
            bits
        }
    }
    ordered(x).abs_diff(ordered(y))
}

/// `|x - y| / |y|`, with `y = 0` giving `|x|`.
pub fn rel_error(x: f64, y: f64) -> f64 {
    if y == 0.0 {
        x.abs()
    } else {
        ((x - y) / y).abs()
    }
}

/// Asserts `|x - y| <= tol |y|` with a message naming `what`.
#[track_caller]
pub fn assert_rel(what: &str, x: f64, y: f64, tol: f64) {
    let e = rel_error(x, y);
    assert!(
        x.is_finite() && e <= tol,
        "{what}: got {x:e}, want {y:e}, relative error {e:e} > {tol:e}"
    );
}

/// Splits a reference file into its rows' words: `#` comments and empty lines skipped.
pub fn read_words(text: &str) -> Vec<Vec<&str>> {
    text.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(|l| l.split_whitespace().collect())
        .collect()
}

/// Parses a reference file of numbers: [`read_words`], each word a number.
pub fn read_table(text: &str) -> Vec<Vec<f64>> {
    (read_words(text).iter())
        .map(|row| {
            (row.iter())
                .map(|t| t.parse::<f64>().expect("reference files hold numbers"))
                .collect()
        })
        .collect()
}
