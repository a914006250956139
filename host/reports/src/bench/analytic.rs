//! `vibro bench`, the analytic path: the kernels' costs at the paper's default, and
//! their accuracy against cost against the mpmath references of the tests
//! (tests/reference, made by `gen_references.py`).

use super::report::fmt;
use serde::Serialize;
use std::fmt::Write as _;
use std::time::Instant;
use vibro::Error;
use vibro_core::averaging::probes;
use vibro_core::special::{complete_elliptic, complete_elliptic_steps};
use vibro_core::{Averaged, LossModel, Params};

const ELLIPTIC_REFERENCE: &str = include_str!("../../../../tests/reference/elliptic.txt");
const ORBIT_REFERENCE: &str = include_str!("../../../../tests/reference/orbit.txt");
const AVERAGED_REFERENCE: &str = include_str!("../../../../tests/reference/averaged.txt");

/// The tolerances swept for the adaptive quadratures.
const TOLERANCES: [f64; 7] = [1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14];

/// Cost and error of the analytic kernels at the paper's default.
#[derive(Debug, Clone, Serialize)]
pub struct AnalyticCosts {
    pub k_and_e_ns: f64,
    pub t4_closed_form_ns: f64,
    pub t4_r_quadrature_ns: f64,
    pub t4_quadrature_rel_diff: f64,
    pub r_quadrature_rel_diff: f64,
    pub pdf_energy_ns: f64,
    pub lambda_table_ns: f64,
    pub lambda_quadrature_ns: f64,
    pub lambda_table_vs_quadrature: f64,
    pub pdf_displacement_us: f64,
    pub model_construction_us: f64,
}

/// A row's setting: a number swept, or the default's description.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum Setting {
    Swept(f64),
    Default(&'static str),
}

/// K and E after a number of AGM steps (or the default stopping rule).
#[derive(Debug, Clone, Serialize)]
pub struct AgmRow {
    pub steps: Setting,
    pub k_error: f64,
    pub e_error: f64,
    pub ns: f64,
}

/// T4 and R at one quadrature tolerance (or the closed forms).
#[derive(Debug, Clone, Serialize)]
pub struct OrbitRow {
    pub tolerance: Setting,
    pub failed: usize,
    pub evaluations: f64,
    pub t4_error: f64,
    pub r_error: f64,
    pub ns: f64,
}

/// A density at one quadrature tolerance: its worst error, failures, evaluations, time.
#[derive(Debug, Clone, Serialize)]
pub struct DensityRow {
    pub tolerance: Setting,
    /// Whether this tolerance is the default (p_X1 only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub default: Option<bool>,
    pub failed: usize,
    pub evaluations: f64,
    pub error: f64,
    pub ns: f64,
}

/// The accuracy-against-cost tables.
#[derive(Debug, Clone, Serialize)]
pub struct AnalyticAccuracy {
    pub k_and_e: Vec<AgmRow>,
    pub t4_and_r: Vec<OrbitRow>,
    pub pdf_energy: Vec<DensityRow>,
    pub pdf_displacement: Vec<DensityRow>,
}

/// How long a timing runs: calls of a kernel are repeated (by factors of 4) until they
/// take at least `min_seconds`, so that the clock's resolution does not show.
#[derive(Debug, Clone, Copy)]
pub struct Timer {
    pub min_seconds: f64,
}

impl Timer {
    /// Seconds per call of `f`.
    pub fn per_call(self, mut f: impl FnMut() -> f64) -> f64 {
        let mut n = 1u64;
        loop {
            let t = Instant::now();
            let mut acc = 0.0;
            for _ in 0..n {
                acc += f();
            }
            std::hint::black_box(acc);
            let dt = t.elapsed().as_secs_f64();
            if dt > self.min_seconds {
                return dt / n as f64;
            }
            n *= 4;
        }
    }
}

/// Cost and error of the analytic kernels: T4 and R by quadrature against the closed
/// forms (one G7K15 panel after y = A sin(theta)), and the densities' costs.
pub fn costs(timer: Timer) -> Result<AnalyticCosts, Error> {
    let m = Averaged::new(Params::paper_default(), LossModel::Paper)?;
    let h = 0.3;
    let (t4, r) = (m.quarter_period(h)?, m.quarter_area(h)?);
    let (t4q, rq) = m.orbit_by_quadrature(h)?;
    let ns = |f: &dyn Fn() -> f64| 1e9 * timer.per_call(f);
    Ok(AnalyticCosts {
        k_and_e_ns: ns(&|| complete_elliptic(0.3, 0.7).map_or(0.0, |v| v.k + v.e)),
        t4_closed_form_ns: ns(&|| m.quarter_period(h).unwrap_or(0.0)),
        t4_r_quadrature_ns: ns(&|| {
            m.orbit_by_quadrature(h)
                .map_or(0.0, |(a, b)| a.value + b.value)
        }),
        t4_quadrature_rel_diff: ((t4q.value - t4) / t4).abs(),
        r_quadrature_rel_diff: ((rq.value - r) / r).abs(),
        pdf_energy_ns: ns(&|| m.pdf_energy(0.07).unwrap_or(0.0)),
        lambda_table_ns: ns(&|| m.lambda_at(0.07).unwrap_or(0.0)),
        lambda_quadrature_ns: ns(&|| m.lambda_by_quadrature(0.07).unwrap_or(0.0)),
        lambda_table_vs_quadrature: (m.lambda_at(0.07)? - m.lambda_by_quadrature(0.07)?).abs(),
        pdf_displacement_us: 1e-3 * ns(&|| m.pdf_displacement(0.2).unwrap_or(0.0)),
        model_construction_us: 1e-3
            * ns(&|| {
                Averaged::new(Params::paper_default(), LossModel::Paper)
                    .map_or(0.0, |a| a.ln_normalisation())
            }),
    })
}

/// The numeric rows of a reference file (comments and blank lines skipped).
fn reference_rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            l.split_whitespace()
                .filter_map(|w| w.parse().ok())
                .collect()
        })
        .collect()
}

/// One line of tests/reference/averaged.txt: `name a b_e c_e f_e r loss kind values...`.
struct AveragedLine {
    name: &'static str,
    params: Vec<f64>,
    kind: &'static str,
    values: Vec<f64>,
}

fn averaged_lines() -> Vec<AveragedLine> {
    AVERAGED_REFERENCE
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .filter_map(|l| {
            let w: Vec<&'static str> = l.split_whitespace().collect();
            let number = |t: &&str| t.parse::<f64>().ok();
            (w.len() >= 9).then(|| AveragedLine {
                name: w[0],
                params: w[1..6].iter().filter_map(number).collect(),
                kind: w[7],
                values: w[8..].iter().filter_map(number).collect(),
            })
        })
        .collect()
}

/// Largest relative error of `got` against `want` over the pairs (0 for none; a
/// failed value, NaN, counts as infinite).
fn worst(pairs: &[(f64, f64)]) -> f64 {
    pairs.iter().fold(0.0, |w, &(got, want)| {
        let e = if want == 0.0 {
            got.abs()
        } else {
            ((got - want) / want).abs()
        };
        if e.is_nan() {
            f64::INFINITY
        } else {
            w.max(e)
        }
    })
}

/// How many of the values failed (NaN: the kernel returned an error).
fn failures(pairs: &[(f64, f64)]) -> usize {
    pairs.iter().filter(|p| p.0.is_nan()).count()
}

/// Accuracy against cost of each analytic kernel against the mpmath references of the
/// tests: AGM steps for K and E, and the quadrature tolerance (with the integrand
/// evaluations it took) for T4 and R, p(H) and p_X1; each table with the default beside.
pub fn accuracy(timer: Timer) -> Result<AnalyticAccuracy, Error> {
    let (pdf_energy, pdf_displacement) = density_rows(timer)?;
    Ok(AnalyticAccuracy {
        k_and_e: agm_rows(timer),
        t4_and_r: orbit_rows(timer)?,
        pdf_energy,
        pdf_displacement,
    })
}

/// K and E at 1-6 AGM steps and by default, over 157 parameters `m` on `[0, 1 - 1e-15]`.
fn agm_rows(timer: Timer) -> Vec<AgmRow> {
    let elliptic = reference_rows(ELLIPTIC_REFERENCE);
    let row = |steps: Option<usize>| {
        let run = |m: f64, m1: f64| match steps {
            Some(n) => complete_elliptic_steps(m, m1, n),
            None => complete_elliptic(m, m1),
        };
        let values: Vec<_> = (elliptic.iter())
            .map(|row| (run(row[0], row[1]).ok(), row))
            .collect();
        let k: Vec<_> = (values.iter())
            .map(|(v, row)| (v.map_or(f64::NAN, |v| v.k), row[2]))
            .collect();
        let e: Vec<_> = (values.iter())
            .filter_map(|(v, row)| Some((v.as_ref()?.e, row[3])))
            .collect();
        let ns =
            1e9 * timer.per_call(|| {
                (elliptic.iter())
                    .map(|r| run(r[0], r[1]).map_or(0.0, |v| v.k + v.e))
                    .sum()
            }) / elliptic.len() as f64;
        AgmRow {
            steps: steps.map_or(Setting::Default("default"), |n| Setting::Swept(n as f64)),
            k_error: worst(&k),
            e_error: worst(&e),
            ns,
        }
    };
    (1..=6).map(Some).chain([None]).map(row).collect()
}

/// T4 and R at each tolerance and by their closed forms, over 136 energies on four
/// models, from 1e-8 to far beyond the linear range.
fn orbit_rows(timer: Timer) -> Result<Vec<OrbitRow>, Error> {
    let orbit = reference_rows(ORBIT_REFERENCE);
    let models = (orbit.iter())
        .map(|row| {
            let p = Params::new(row[0], 0.01, row[1], 0.1, 0.9, 1.0)?;
            Ok(Averaged::new(p, LossModel::Paper)?)
        })
        .collect::<Result<Vec<_>, Error>>()?;
    let row = |tol: Option<f64>| {
        let eval = |m: &Averaged, h: f64, count: &mut u64| -> Option<(f64, f64)> {
            match tol {
                Some(t) => (probes::orbit_by_quadrature_to(m, h, t, count).ok())
                    .map(|(a, b)| (a.value, b.value)),
                None => Some((m.quarter_period(h).ok()?, m.quarter_area(h).ok()?)),
            }
        };
        let mut evaluations = 0u64;
        let (mut t_pairs, mut r_pairs) = (Vec::new(), Vec::new());
        for (m, row) in models.iter().zip(&orbit) {
            let (t4, r) = eval(m, row[2], &mut evaluations).unwrap_or((f64::NAN, f64::NAN));
            t_pairs.push((t4, row[3]));
            r_pairs.push((r, row[4]));
        }
        let ns =
            1e9 * timer.per_call(|| {
                (models.iter().zip(&orbit))
                    .map(|(m, row)| eval(m, row[2], &mut 0).map_or(0.0, |(a, b)| a + b))
                    .sum()
            }) / orbit.len() as f64;
        OrbitRow {
            tolerance: tol.map_or(Setting::Default("closed forms (default)"), Setting::Swept),
            failed: failures(&t_pairs).max(failures(&r_pairs)),
            evaluations: evaluations as f64 / orbit.len() as f64,
            t4_error: worst(&t_pairs),
            r_error: worst(&r_pairs),
            ns,
        }
    };
    Ok(TOLERANCES
        .iter()
        .map(|&t| Some(t))
        .chain([None])
        .map(row)
        .collect())
}

/// A model of tests/suite/averaged.rs and its mpmath points `(argument, value)` of p(H) and p_X1.
type DensityPoints = (Averaged, Vec<(f64, f64)>, Vec<(f64, f64)>);

/// The four models of tests/suite/averaged.rs with the paper's loss, and their points.
fn density_models() -> Result<Vec<DensityPoints>, Error> {
    let lines = averaged_lines();
    let mut models = Vec::new();
    for name in ["default", "fig4", "impact_only", "stiff"] {
        let Some(first) = lines.iter().find(|l| l.name == name && l.params.len() == 5) else {
            continue;
        };
        let p = &first.params;
        let params = Params::new(p[0], p[1], p[2], p[3], p[4], 1.0)?;
        let points = |kind: &str| -> Vec<(f64, f64)> {
            (lines.iter())
                .filter(|l| l.name == name && l.kind == kind && l.values.len() == 2)
                .map(|l| (l.values[0], l.values[1]))
                .collect()
        };
        let model = Averaged::new(params, LossModel::Paper)?;
        models.push((model, points("energy"), points("displacement")));
    }
    Ok(models)
}

/// p(H) at each tolerance of lambda's inner integral and by its Chebyshev table, and
/// p_X1 at each tolerance (the default among them).
fn density_rows(timer: Timer) -> Result<(Vec<DensityRow>, Vec<DensityRow>), Error> {
    let models = density_models()?;
    let energy: Vec<(&Averaged, f64, f64)> = (models.iter())
        .flat_map(|(m, e, _)| e.iter().map(move |&(h, want)| (m, h, want)))
        .collect();
    let displacement: Vec<(&Averaged, f64, f64)> = (models.iter())
        .flat_map(|(m, _, d)| d.iter().map(move |&(x, want)| (m, x, want)))
        .collect();
    let energy_row = |tol: Option<f64>| {
        let tolerance = tol.map_or(
            Setting::Default("Chebyshev table (default)"),
            Setting::Swept,
        );
        sweep(
            &energy,
            tolerance,
            None,
            timer,
            |m, h, evaluations| match tol {
                Some(t) => (probes::lambda_by_quadrature_to(m, h, t, evaluations))
                    .map_or(f64::NAN, |l| (-m.ln_normalisation() - l).exp()),
                None => m.pdf_energy(h).unwrap_or(f64::NAN),
            },
        )
    };
    let displacement_row = |tol: f64| {
        let default = Some(tol == Averaged::MARGINAL_TOLERANCE);
        sweep(
            &displacement,
            Setting::Swept(tol),
            default,
            timer,
            |m, x, evaluations| {
                (probes::pdf_displacement_to(m, x, tol, evaluations)).unwrap_or(f64::NAN)
            },
        )
    };
    let mut tolerances = TOLERANCES.to_vec();
    tolerances.push(Averaged::MARGINAL_TOLERANCE);
    tolerances.sort_by(|a, b| b.total_cmp(a));
    Ok((
        TOLERANCES
            .iter()
            .map(|&t| Some(t))
            .chain([None])
            .map(energy_row)
            .collect(),
        tolerances.iter().map(|&t| displacement_row(t)).collect(),
    ))
}

/// `kernel` (model, argument, evaluation counter) at every `(model, argument, mpmath
/// value)` of `points`: the largest relative error, the failures, the integrand
/// evaluations and the time per value.
fn sweep(
    points: &[(&Averaged, f64, f64)],
    tolerance: Setting,
    default: Option<bool>,
    timer: Timer,
    kernel: impl Fn(&Averaged, f64, &mut u64) -> f64,
) -> DensityRow {
    let mut evaluations = 0u64;
    let pairs: Vec<(f64, f64)> = (points.iter())
        .map(|&(m, x, want)| (kernel(m, x, &mut evaluations), want))
        .collect();
    let per_value = points.len().max(1) as f64;
    let seconds = timer.per_call(|| points.iter().map(|&(m, x, _)| kernel(m, x, &mut 0)).sum());
    DensityRow {
        tolerance,
        default,
        failed: failures(&pairs),
        evaluations: evaluations as f64 / per_value,
        error: worst(&pairs),
        ns: 1e9 * seconds / per_value,
    }
}

impl Setting {
    fn text(&self) -> String {
        match self {
            Setting::Swept(x) if x.fract() == 0.0 && *x >= 1.0 => format!("{x}"),
            Setting::Swept(x) => fmt(*x),
            Setting::Default(text) => text.to_string(),
        }
    }
}

/// Mean integrand evaluations per value.
fn evaluations(n: f64) -> String {
    if n == 0.0 {
        "0".into()
    } else {
        format!("{n:.1}")
    }
}

/// An error over values of which some failed: say how many.
fn error(failed: usize, error: f64) -> String {
    if failed > 0 {
        format!("{failed} not converged")
    } else {
        fmt(error)
    }
}

/// The analytic path's costs at the paper's default.
pub fn costs_markdown(a: &AnalyticCosts) -> String {
    let rows = [
        (
            "K and E (one AGM)",
            format!("{} ns", fmt(a.k_and_e_ns)),
            "within 2 ulp of mpmath (tests)".to_string(),
        ),
        (
            "T4 closed form",
            format!("{} ns", fmt(a.t4_closed_form_ns)),
            "reference".into(),
        ),
        (
            "T4 and R by adaptive G7K15",
            format!("{} ns", fmt(a.t4_r_quadrature_ns)),
            format!(
                "{} and {} relative to the closed forms",
                fmt(a.t4_quadrature_rel_diff),
                fmt(a.r_quadrature_rel_diff)
            ),
        ),
        (
            "lambda(H), Chebyshev table",
            format!("{} ns", fmt(a.lambda_table_ns)),
            format!("{} from the quadrature", fmt(a.lambda_table_vs_quadrature)),
        ),
        (
            "lambda(H), adaptive quadrature",
            format!("{} ns", fmt(a.lambda_quadrature_ns)),
            "reference".into(),
        ),
        (
            "p(H)",
            format!("{} ns", fmt(a.pdf_energy_ns)),
            "1e-10 (tests, mpmath)".into(),
        ),
        (
            "p_X1(x1)",
            format!("{} us", fmt(a.pdf_displacement_us)),
            "1e-10 (tests, mpmath)".into(),
        ),
        (
            "Averaged::new",
            format!("{} us", fmt(a.model_construction_us)),
            "-".into(),
        ),
    ];
    let mut s = String::from(
        "\n## The analytic path (paper default)\n\n| quantity | cost | error |\n|---|---|---|\n",
    );
    for (what, cost, err) in rows {
        let _ = writeln!(s, "| {what} | {cost} | {err} |");
    }
    s
}

/// The markdown of [`accuracy`]'s tables.
pub fn accuracy_markdown(acc: &AnalyticAccuracy) -> String {
    let mut s = String::from(
        "\n## The analytic path: accuracy against cost\n\n\
         Largest relative error against the mpmath references of the tests \
         (tests/reference, `gen_references.py`), and the time per value.\n\n\
         K and E, 157 parameters `m` on `[0, 1 - 1e-15]`:\n\n\
         | AGM steps | K error | E error | ns per (K, E) |\n|---|---|---|---|\n",
    );
    for r in &acc.k_and_e {
        let steps = match r.steps {
            Setting::Default(_) => "default: to `(a - b)/2 < 1e-4 a`, then a series".into(),
            ref n => n.text(),
        };
        let _ = writeln!(
            s,
            "| {steps} | {} | {} | {} |",
            fmt(r.k_error),
            fmt(r.e_error),
            fmt(r.ns)
        );
    }
    s.push_str(
        "\nT4 and R, 136 energies on four models (`c_e/a` from `1e-6` to 100, `H` from \
         `1e-8` to far past the linear range), adaptive G7K15:\n\n\
         | tolerance | evaluations | T4 error | R error | ns per (T4, R) |\n|---|---|---|---|---|\n",
    );
    for r in &acc.t4_and_r {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            r.tolerance.text(),
            evaluations(r.evaluations),
            error(r.failed, r.t4_error),
            error(r.failed, r.r_error),
            fmt(r.ns)
        );
    }
    s.push_str(
        "\np(H), 24 energies on the four models of tests/suite/averaged.rs, the inner integral of \
         lambda by adaptive G10K21:\n\n\
         | tolerance | evaluations | error | ns per value |\n|---|---|---|---|\n",
    );
    density_table(&mut s, &acc.pdf_energy, 1.0);
    s.push_str(
        "\np_X1, 20 displacements on the same models, adaptive G10K21 (each evaluation \
         one lambda from the table):\n\n\
         | tolerance | evaluations | error | us per value |\n|---|---|---|---|\n",
    );
    density_table(&mut s, &acc.pdf_displacement, 1e-3);
    s
}

/// One density's rows, its times in ns scaled by `unit`.
fn density_table(s: &mut String, rows: &[DensityRow], unit: f64) {
    for r in rows {
        let mut tol = r.tolerance.text();
        if r.default == Some(true) {
            tol.push_str(" (default)");
        }
        let _ = writeln!(
            s,
            "| {tol} | {} | {} | {} |",
            evaluations(r.evaluations),
            error(r.failed, r.error),
            fmt(r.ns * unit)
        );
    }
}
