//! The default answers keep their word: on nine models across the command line's range,
//! every value that `vibro stats` prints without `--theory` is within three times its
//! printed error bound of the exact law on every level up to 840 000 cells, and every
//! density that `vibro pdf` prints at twenty points per density is within three times its
//! pointwise error estimate of it, or marked singular; where the exact law is not
//! available the answer says so in a warning (tests/reference/default_answers.txt, from
//! host/examples/default_answers_reference.rs).

use vibro::law::{evaluate_with_errors, Law, Needs, PdfKind};
use vibro::named::Named;
use vibro::stats::{exact_outputs, stats, StatsRequest};
use vibro_core::{Params, Statistic};
use vibro_suite::read_words;

const REFERENCE: &str = include_str!("../reference/default_answers.txt");

/// The printed bound may be off by this factor before the test fails.
const MARGIN: f64 = 3.0;

/// One model's block of the reference file.
struct Block<'a> {
    params: Params,
    rows: Vec<&'a [&'a str]>,
}

fn blocks<'a>(rows: &'a [Vec<&'a str>]) -> Vec<Block<'a>> {
    let mut out: Vec<Block> = Vec::new();
    for row in rows {
        if row[0] == "model" {
            let m: Vec<f64> = row[1..].iter().map(|w| w.parse().unwrap()).collect();
            let params = Params::new(m[0], m[1], m[2], m[3], m[4], m[5]).unwrap();
            out.push(Block {
                params,
                rows: Vec::new(),
            });
        } else {
            out.last_mut().expect("a model first").rows.push(row);
        }
    }
    out
}

fn number(word: &str) -> f64 {
    word.parse().expect("a number")
}

/// The default `stats` of a block against its reference; `false` where it fell back.
fn check_stats(block: &Block) -> bool {
    let request = StatsRequest {
        params: block.params,
        theory: None,
        exact_tol: None,
        impact_speeds: None,
    };
    let (result, warnings) = vibro::capturing_warnings(|| stats(&request));
    let result = result.expect("the default answers");
    let Law::Exact(exact) = &result.law else {
        assert!(block.rows.is_empty(), "{:?} fell back", block.params);
        assert!(
            warnings
                .iter()
                .any(|w| w.contains("the exact law is not available here")),
            "{warnings:?}"
        );
        return false;
    };
    let (values, estimates) = exact_outputs(exact);
    let tol = exact.tol();
    let mut checked = 0;
    for row in &block.rows {
        let (printed, reference) = match row[0] {
            "stat" => {
                let q = Statistic::ALL
                    .into_iter()
                    .find(|q| q.key() == row[1])
                    .unwrap();
                (exact.converged((values[q], estimates[q])), number(row[2]))
            }
            "rate" => {
                let rate = result
                    .rates
                    .iter()
                    .find(|r| r.speed == number(row[1]))
                    .unwrap();
                (rate.converged, number(row[2]))
            }
            _ => continue,
        };
        // The judge's own estimate is added to the bound (the impact totals and the
        // slowest rates at small r converge slowly even on the finest grids); a value
        // counts as checked where the judge is within a tenth of the bound.
        let judge_error = number(row[3]);
        if let Some(v) = printed {
            let error = (v / reference - 1.0).abs();
            assert!(
                error <= MARGIN * (tol + judge_error),
                "{:?} {row:?}: printed {v}, off by {error:.1e}",
                block.params
            );
            checked += usize::from(judge_error < 0.1 * tol);
        }
    }
    // At least the three bulk moments, which the refinement requires.
    assert!(
        checked >= 3,
        "{:?}: only {checked} values printed",
        block.params
    );
    true
}

/// The default `pdf` of a block at its reference points.
fn check_pdfs(block: &Block) {
    let (law, _) = Law::chosen(&block.params, None, None, Needs::Bulk).unwrap();
    for kind in [PdfKind::Energy, PdfKind::Displacement, PdfKind::Velocity] {
        let rows: Vec<_> = (block.rows.iter())
            .filter(|r| r[0] == "pdf" && r[1] == kind.name())
            .collect();
        let points: Vec<f64> = rows.iter().map(|r| number(r[2])).collect();
        let densities = evaluate_with_errors(&law, kind, &points).unwrap();
        assert_eq!(densities.len(), 20);
        for (d, row) in densities.iter().zip(&rows) {
            let reference = number(row[3]);
            let error = d.error.expect("the exact law estimates its error");
            assert!(
                d.singular || (d.value - reference).abs() <= MARGIN * error,
                "{:?} {row:?}: printed {} +- {error:.1e}",
                block.params,
                d.value
            );
        }
    }
}

#[test]
fn the_default_answers_are_within_their_printed_errors_of_the_exact_law() {
    let rows = read_words(REFERENCE);
    let blocks = blocks(&rows);
    assert_eq!(blocks.len(), 9);
    let mut exact = 0;
    for block in &blocks {
        if check_stats(block) {
            check_pdfs(block);
            exact += 1;
        }
    }
    assert_eq!(exact, 8, "one model lies below the exact solver's range");
}
