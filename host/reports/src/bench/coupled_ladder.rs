//! `vibro bench`, the coupled ladder: the splitting scheme's bias at each step `h` of
//! the bench's model, from differences between paths at `h` and `h/2` on the same
//! noise ([`vibro::engine::coupled`]), chained down to `h -> 0` and measured against the exact
//! stationary law (docs/theory.md, section 8). Independent runs cannot resolve biases
//! below their own noise (about 8e-4 of `E[H]` on the bench's budget); the coupled
//! differences resolve 1e-5.

use super::reference::Reference;
use serde::Serialize;
use std::fmt::Write as _;
use vibro::engine::coupled::{self, CoupledRun, CoupledSpec};
use vibro::engine::{EngineError, SchemeKind, WithError};
use vibro::named::Named;
use vibro::Error;
use vibro_core::Statistic;

/// The coarse steps of the pairs, each paired with half its size; the finest pair's
/// fine step ends the chain.
pub const COARSE_STEPS: [f64; 6] = [0.2, 0.1, 0.05, 0.025, 0.0125, 0.00625];
/// The quantities measured.
pub const QUANTITIES: [Statistic; 2] = [Statistic::MeanEnergy, Statistic::ImpactRate];

/// One rung: the bias of `quantity` at step `h`, relative to the exact value.
#[derive(Debug, Clone, Serialize)]
pub struct LadderRow {
    pub scheme: &'static str,
    pub r: f64,
    pub h: f64,
    pub quantity: &'static str,
    /// `(E_h - exact) / exact`, measured as `estimate` says.
    pub bias: f64,
    /// Its standard error (the differences' and the tail's, in quadrature; or the
    /// run's and the exact value's).
    pub bias_se: f64,
    /// How `bias` was measured: whichever of the two estimates has the smaller error.
    pub estimate: BiasEstimate,
    /// The coupled difference `(E_h - E_{h/2}) / exact` at this rung, with its error.
    pub difference: f64,
    pub difference_se: f64,
    /// Whether `bias_se` meets the target: at most `max(2e-5, |bias| / 5)`.
    pub meets_target: bool,
}

/// How a rung's bias was measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BiasEstimate {
    /// The sum of the coupled differences from the rung down, plus the tail.
    Chained,
    /// The rung's own coarse paths against the exact value.
    Direct,
}

/// The weak order fitted to the coupled differences, `|D(h)| ~ C h^p`, with its 95 %
/// confidence interval.
#[derive(Debug, Clone, Serialize)]
pub struct FittedOrder {
    pub scheme: &'static str,
    pub r: f64,
    pub quantity: &'static str,
    pub order: Option<f64>,
    pub interval: Option<[f64; 2]>,
    /// The rungs fitted (differences resolved to three standard errors).
    pub points: usize,
}

/// The ladder of one `r`: its rows, its orders, the reference and the pairs' cost.
#[derive(Debug, Clone, Serialize)]
pub struct Ladder {
    pub r: f64,
    /// The exact values (`E[H]`, the total impact rate) and their estimated errors.
    pub exact: [f64; 2],
    pub exact_error: [f64; 2],
    pub rows: Vec<LadderRow>,
    pub orders: Vec<FittedOrder>,
    /// The tail below the finest fine step, relative to the exact value, per quantity.
    pub tail: [f64; 2],
    pub path_time_per_pair: f64,
    pub wall_seconds: f64,
}

/// Runs the ladder of `reference`'s `r` with `paths` pairs of sampled time `time` per
/// rung, against its exact law.
pub fn ladder(
    reference: &Reference,
    paths: u64,
    time: f64,
    threads: usize,
) -> Result<Ladder, Error> {
    let (r, p) = (reference.r, reference.params);
    let exact = [reference.mean_energy, reference.impact_rate];
    let exact_errors = reference.errors;
    let runs = COARSE_STEPS
        .iter()
        .map(|&h| {
            let spec = CoupledSpec {
                params: p,
                scheme: SchemeKind::Splitting,
                fine_dt: 0.5 * h,
                burn: 40.0,
                time,
                sample_every: 1,
                paths,
                seed: 2024,
            };
            coupled::run(&spec, threads)
        })
        .collect::<Result<Vec<CoupledRun>, EngineError>>()?;
    let mut rows = Vec::new();
    let mut orders = Vec::new();
    let mut tail = [0.0; 2];
    for (k, q) in QUANTITIES.into_iter().enumerate() {
        let exact_value = exact[k];
        let diffs: Vec<WithError> = runs
            .iter()
            .map(|run| run.difference(q).relative_to(exact_value))
            .collect();
        let order = fit_order(&COARSE_STEPS, &diffs);
        let (t, t_se) = tail_below(diffs.last(), order.0);
        tail[k] = t;
        let direct = runs
            .iter()
            .map(|run| direct_bias(run.coarse(q), exact_value, exact_errors[k]));
        rows.extend(
            chain(&diffs, (t, t_se))
                .into_iter()
                .zip(direct)
                .zip(COARSE_STEPS)
                .zip(&diffs)
                .map(|(((chained, direct), h), d)| {
                    let (bias, bias_se, estimate) = better_of(chained, direct);
                    LadderRow {
                        scheme: SchemeKind::Splitting.name(),
                        r,
                        h,
                        quantity: q.key(),
                        bias,
                        bias_se,
                        estimate,
                        difference: d.value,
                        difference_se: d.stderr.unwrap_or(f64::INFINITY),
                        meets_target: bias_se <= (2e-5f64).max(bias.abs() / 5.0),
                    }
                }),
        );
        orders.push(FittedOrder {
            scheme: SchemeKind::Splitting.name(),
            r,
            quantity: q.key(),
            order: order.0,
            interval: order.1,
            points: order.2,
        });
    }
    Ok(Ladder {
        r,
        exact,
        exact_error: exact_errors,
        rows,
        orders,
        tail,
        path_time_per_pair: paths as f64 * time,
        wall_seconds: runs.iter().map(|r| r.wall_seconds).sum(),
    })
}

/// The ladders as a markdown section: one row per `r` and step.
pub fn markdown(ladders: &[Ladder]) -> String {
    let mut s = String::from(
        "## The coupled ladder: the splitting scheme's bias, resolved\n\n\
         Each row's bias is the sum of the coupled differences `E_h - E_h/2` from its step \
         down, each from pairs of paths at `h` and `h/2` on the same (unfolded) noise, plus \
         the tail below the finest step (the last difference continued geometrically at the \
         fitted order, counted in full as its own error); a se marked `d` is the rung's own \
         run against the exact value instead, where that is the smaller error (biases too \
         large for the tail to be known). Relative to the exact value; the target is a \
         standard error of at most `max(2e-5, |bias| / 5)`.\n\n\
         | r | h | E[H] bias | se | target | rate bias | se | target |\n|---|---|---|---|---|---|---|---|\n",
    );
    for l in ladders {
        for h in COARSE_STEPS {
            let row = |q: &str| l.rows.iter().find(|row| row.h == h && row.quantity == q);
            let (Some(e), Some(rate)) = (row("mean_energy"), row("impact_rate")) else {
                continue;
            };
            let mark = |ok: bool| if ok { "met" } else { "missed" };
            let _ = writeln!(
                s,
                "| {} | {} | {:+.3e} | {:.1e}{} | {} | {:+.3e} | {:.1e}{} | {} |",
                l.r,
                h,
                e.bias,
                e.bias_se,
                direct_mark(e),
                mark(e.meets_target),
                rate.bias,
                rate.bias_se,
                direct_mark(rate),
                mark(rate.meets_target),
            );
        }
    }
    let _ = writeln!(s, "\nReferences and cost:\n");
    for l in ladders {
        let _ =
            writeln!(
            s,
            "- r = {}: exact E[H] = {:.9} (est. error {:.0e}), total impact rate {:.6} ({:.0e}); \
             {:.1e} path-time per pair, {:.1} s on all cores",
            l.r, l.exact[0], l.exact_error[0], l.exact[1], l.exact_error[1],
            l.path_time_per_pair, l.wall_seconds
        );
    }
    s.push('\n');
    s
}

/// ` d` after a directly measured bias's se.
fn direct_mark(row: &LadderRow) -> &'static str {
    match row.estimate {
        BiasEstimate::Direct => " d",
        BiasEstimate::Chained => "",
    }
}

/// The fitted orders as a markdown table.
pub fn orders_markdown(orders: &[FittedOrder]) -> String {
    let mut s = String::from(
        "## Fitted weak orders, with 95 % intervals\n\n\
         Splitting: from the coupled differences; the others: from their biases against the \
         exact law. Only points resolved to three standard errors are fitted; the interval \
         is widened by the scatter where the points disagree beyond their errors.\n\n\
         | r | scheme | quantity | order | 95 % interval | points |\n|---|---|---|---|---|---|\n",
    );
    for o in orders {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            o.r,
            o.scheme,
            o.quantity,
            o.order.map_or("-".into(), |p| format!("{p:.2}")),
            o.interval
                .map_or("-".into(), |[a, b]| format!("[{a:.2}, {b:.2}]")),
            o.points
        );
    }
    s.push('\n');
    s
}

/// The bias at each rung: the sum of the differences from it down, plus the tail,
/// with the standard errors in quadrature.
fn chain(diffs: &[WithError], (tail, tail_se): (f64, f64)) -> Vec<(f64, f64)> {
    let mut out = vec![(0.0, 0.0); diffs.len()];
    let (mut sum, mut var) = (tail, tail_se * tail_se);
    for (k, d) in diffs.iter().enumerate().rev() {
        sum += d.value;
        var += d.stderr.map_or(f64::INFINITY, |s| s * s);
        out[k] = (sum, var.sqrt());
    }
    out
}

/// A rung's bias measured directly: its coarse paths' mean against the exact value,
/// `(bias, se)` relative, the exact value's estimated error counted in the se.
fn direct_bias(mean: WithError, exact: f64, exact_error: f64) -> (f64, f64) {
    let se = mean.stderr.map_or(f64::INFINITY, |s| s / exact);
    (mean.value / exact - 1.0, se.hypot(exact_error))
}

/// Of a rung's chained and direct bias, `(bias, se)` each, the one with the smaller
/// error, and which. The chain resolves small biases far better (the pairs' common
/// noise cancels); the direct estimate needs no tail below the ladder, which is
/// uncertain wherever the differences shrink slowly (the total impact rate at small r,
/// like `h^(theta / 2)`, docs/theory.md section 7).
fn better_of(chained: (f64, f64), direct: (f64, f64)) -> (f64, f64, BiasEstimate) {
    if direct.1 < chained.1 {
        (direct.0, direct.1, BiasEstimate::Direct)
    } else {
        (chained.0, chained.1, BiasEstimate::Chained)
    }
}

/// The rest of the chain below the finest pair, `D q / (1 - q)` with `q = 2^-p` (a
/// geometric series of differences of order `p`; `p = 1` where no order was fitted),
/// and as its error the whole tail: an order that changes below the ladder would change
/// it by that much.
fn tail_below(last: Option<&WithError>, order: Option<f64>) -> (f64, f64) {
    let Some(d) = last else {
        return (0.0, 0.0);
    };
    let q = 0.5f64.powf(order.unwrap_or(1.0).max(0.25));
    let tail = d.value * q / (1.0 - q);
    let se = d.stderr.unwrap_or(f64::INFINITY) * q / (1.0 - q);
    (tail, tail.abs().hypot(se))
}

/// The weak order `p` of `|D(h)| ~ C h^p`: weighted least squares on `ln |D|` against
/// `ln h` over the rungs resolved to three standard errors (weights from `se / |D|`),
/// with a 95 % interval from the fit's covariance, widened by the scatter when the
/// points disagree beyond their errors. `(order, interval, points)`.
pub fn fit_order(steps: &[f64], diffs: &[WithError]) -> (Option<f64>, Option<[f64; 2]>, usize) {
    let points: Vec<(f64, f64, f64)> = steps
        .iter()
        .zip(diffs)
        .filter_map(|(&h, d)| {
            let se = d.stderr?;
            (d.value.abs() > 3.0 * se).then(|| (h.ln(), d.value.abs().ln(), se / d.value.abs()))
        })
        .collect();
    if points.len() < 2 {
        return (None, None, points.len());
    }
    let (mut sw, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(x, y, s) in &points {
        let w = 1.0 / (s * s);
        (sw, sx, sy, sxx, sxy) = (
            sw + w,
            sx + w * x,
            sy + w * y,
            sxx + w * x * x,
            sxy + w * x * y,
        );
    }
    let det = sw * sxx - sx * sx;
    let slope = (sw * sxy - sx * sy) / det;
    let intercept = (sy - slope * sx) / sw;
    let chi2: f64 = points
        .iter()
        .map(|&(x, y, s)| ((y - intercept - slope * x) / s).powi(2))
        .sum();
    let dof = points.len() as f64 - 2.0;
    let scatter = if dof > 0.0 {
        (chi2 / dof).max(1.0)
    } else {
        1.0
    };
    let se = (sw / det * scatter).sqrt();
    let half = 1.96 * se;
    (
        Some(slope),
        Some([slope - half, slope + half]),
        points.len(),
    )
}

#[cfg(test)]
mod tests {
    use super::{chain, fit_order, tail_below};
    use vibro::engine::WithError;

    fn d(value: f64, se: f64) -> WithError {
        WithError::new(value, se)
    }

    #[test]
    fn an_exact_power_law_gives_its_order_with_a_narrow_interval() {
        let steps = [0.2, 0.1, 0.05, 0.025];
        let diffs: Vec<_> = steps
            .iter()
            .map(|h: &f64| d(-3.0 * h.powi(2), 1e-7))
            .collect();
        let (p, ci, n) = fit_order(&steps, &diffs);
        assert_eq!(n, 4);
        assert!((p.unwrap() - 2.0).abs() < 1e-12);
        let [lo, hi] = ci.unwrap();
        assert!(lo < 2.0 && hi > 2.0 && hi - lo < 1e-3);
    }

    #[test]
    fn unresolved_differences_are_left_out_of_the_fit() {
        let steps = [0.2, 0.1, 0.05];
        let diffs = [d(4e-2, 1e-4), d(1e-2, 1e-4), d(1e-5, 1e-4)];
        let (p, _, n) = fit_order(&steps, &diffs);
        assert_eq!(n, 2);
        assert!((p.unwrap() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn the_chain_sums_the_differences_below_each_rung_and_the_tail() {
        let diffs = [d(4.0, 0.3), d(2.0, 0.4)];
        let (tail, tail_se) = tail_below(diffs.last(), Some(1.0));
        assert_eq!(tail, 2.0);
        assert!((tail_se - (4.0f64 + 0.16).sqrt()).abs() < 1e-12);
        let out = chain(&diffs, (tail, tail_se));
        assert_eq!(out[1].0, 4.0);
        assert_eq!(out[0].0, 8.0);
        assert!((out[0].1 - (0.09f64 + 0.16 + 4.16).sqrt()).abs() < 1e-12);
    }
}
