//! `vibro bench`, the independent runs: every scheme at every step at each `r`, each
//! run as two halves of its paths (joined, they are exactly the whole run), whose
//! difference measures the histograms' statistical noise. They give the biases of the
//! schemes the coupled ladder does not cover, the spread of the paths that sets every
//! scheme's standard error at any run length, and the histograms' L1 distances.

use super::reference::Reference;
use super::report::fmt;
use super::{spec, Budget, SCHEMES};
use serde::Serialize;
use std::fmt::Write as _;
use vibro::compare::distances;
use vibro::engine::{self, Ensemble, SchemeKind, WithError, MAX_BINS};
use vibro::named::Named;
use vibro::Error;
use vibro_core::sim::Histogram;
use vibro_core::Statistic;

/// One scheme at one step at one `r`.
pub struct Rung {
    pub scheme: SchemeKind,
    pub r: f64,
    pub dt: f64,
    /// The whole run, or why the scheme was unstable at this step.
    pub run: Result<Measured, String>,
}

/// A stable run with the L1 distance of its displacement histogram.
pub struct Measured {
    pub run: Ensemble,
    pub l1: HistogramError,
}

/// The L1 distance of a histogram from the exact bin probabilities, split into the part
/// its statistical noise explains and the rest.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct HistogramError {
    /// The measured L1 distance of the whole run.
    pub l1: f64,
    /// The expected L1 norm of the whole run's noise: half the L1 distance between its
    /// two halves (whose difference has twice the whole run's noise per bin).
    pub noise: f64,
    /// The standard error of `l1`: `sqrt(sum sigma_i^2)` over the bins, each
    /// `sigma_i^2` estimated by a quarter of the halves' squared difference.
    pub l1_se: f64,
}

impl HistogramError {
    fn of(halves: [&Histogram<MAX_BINS>; 2], whole: &Histogram<MAX_BINS>, exact: &[f64]) -> Self {
        let share = |h: &Histogram<MAX_BINS>| -> Vec<f64> {
            let total = h.total().max(1) as f64;
            let (below, above) = h.outside();
            (h.counts().map(|c| c as f64 / total))
                .chain([(below + above) as f64 / total])
                .collect()
        };
        let (a, b) = (share(halves[0]), share(halves[1]));
        let differences = a.iter().zip(&b).map(|(x, y)| x - y);
        HistogramError {
            l1: distances(whole, exact).l1,
            noise: 0.5 * differences.clone().map(f64::abs).sum::<f64>(),
            l1_se: 0.5 * differences.map(|d| d * d).sum::<f64>().sqrt(),
        }
    }

    /// The part of `l1` the noise does not explain (at least zero).
    pub fn bias(&self) -> f64 {
        (self.l1 - self.noise).max(0.0)
    }
}

/// Runs every scheme at every step at each r, each as two halves of its paths.
pub fn independent_runs(
    budget: &Budget,
    refs: &[Reference],
    threads: usize,
) -> Result<Vec<Rung>, Error> {
    let mut rungs = Vec::new();
    for reference in refs {
        for scheme in SCHEMES {
            for &dt in budget.steps {
                let run = halves(scheme, dt, budget.path_time, reference, threads)?;
                let r = reference.r;
                rungs.push(Rung { scheme, r, dt, run });
            }
        }
    }
    Ok(rungs)
}

/// One rung's two halves, joined; `Err` with the message where the scheme is unstable.
fn halves(
    scheme: SchemeKind,
    dt: f64,
    path_time: f64,
    reference: &Reference,
    threads: usize,
) -> Result<Result<Measured, String>, Error> {
    let whole = spec(reference.r, scheme, dt, path_time)?;
    // Odd path counts would make the halves unequal and their difference not twice the
    // whole run's noise.
    debug_assert!(whole.paths() % 2 == 0);
    let middle = whole.paths() / 2;
    let run_of = |(start, end): (u64, u64)| {
        let half = whole.rebuild().path_range(start, end).build()?;
        engine::run(&half, threads)
    };
    // An unstable first half ends the rung without running the second.
    let halves = run_of((0, middle)).and_then(|a| Ok((a, run_of((middle, whole.paths()))?)));
    let (mut first, second) = match halves {
        Ok(both) => both,
        Err(e) => return Ok(Err(e.to_string())),
    };
    let first_half = first.histograms.displacement.clone();
    first.append(&second)?;
    let l1 = HistogramError::of(
        [&first_half, &second.histograms.displacement],
        &first.histograms.displacement,
        &reference.displacement,
    );
    Ok(Ok(Measured { run: first, l1 }))
}

/// A value against the exact one: relative bias and relative standard error.
#[derive(Debug, Clone, Serialize)]
pub struct Against {
    pub value: f64,
    pub reference: f64,
    pub bias: f64,
    pub stderr: Option<f64>,
}

impl Against {
    fn new(value: WithError, reference: f64) -> Self {
        let bias = value.bias_against(reference);
        Against {
            value: value.value,
            reference,
            bias: bias.value,
            stderr: bias.stderr,
        }
    }
}

/// One rung as bench.json records it.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum RunRow {
    Unstable {
        scheme: &'static str,
        r: f64,
        dt: f64,
        unstable: String,
    },
    Stable {
        scheme: &'static str,
        r: f64,
        dt: f64,
        path_steps: u64,
        wall_seconds: f64,
        path_steps_per_second: f64,
        mean_energy: Against,
        impact_rate: Against,
        /// Against the exact Gibbs law at r = 1 (`None` elsewhere).
        l1_energy: Option<f64>,
        l1_displacement: f64,
        l1_displacement_noise: HistogramError,
    },
}

impl Rung {
    /// The relative bias of `q` against the exact law, with its standard error (`None`
    /// for a statistic the reference does not hold).
    pub fn bias(&self, q: Statistic, reference: &Reference) -> Option<WithError> {
        let run = &self.run.as_ref().ok()?.run;
        let exact = match q {
            Statistic::MeanEnergy => reference.mean_energy,
            Statistic::ImpactRate => reference.impact_rate,
            _ => return None,
        };
        Some(run.estimate(q)?.bias_against(exact)).filter(|b| b.stderr.is_some())
    }

    /// The row of bench.json.
    pub fn row(&self, reference: &Reference) -> RunRow {
        let (scheme, r, dt) = (self.scheme.name(), self.r, self.dt);
        let m = match &self.run {
            Err(message) => {
                let unstable = message.clone();
                return RunRow::Unstable {
                    scheme,
                    r,
                    dt,
                    unstable,
                };
            }
            Ok(m) => m,
        };
        let run = &m.run;
        RunRow::Stable {
            scheme,
            r,
            dt,
            path_steps: run.path_steps,
            wall_seconds: run.wall_seconds,
            path_steps_per_second: run.path_steps as f64 / run.wall_seconds,
            mean_energy: Against::new(run.mean_energy(), reference.mean_energy),
            impact_rate: Against::new(run.impact_rate(), reference.impact_rate),
            l1_energy: (reference.energy.as_ref()).map(|p| distances(&run.histograms.energy, p).l1),
            l1_displacement: m.l1.l1,
            l1_displacement_noise: m.l1,
        }
    }
}

/// The independent runs' table.
pub fn markdown(rows: &[RunRow]) -> String {
    let mut s = String::from(
        "## Independent runs: relative bias of the mean energy and impact rate, with the standard error beside it\n\n\
         | r | scheme | dt | E[H] bias | se | rate bias | se | L1 p(H) | L1 p_X1 | its noise | path-steps/s (all cores) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for row in rows {
        match row {
            RunRow::Unstable {
                scheme,
                r,
                dt,
                unstable,
            } => {
                let _ = writeln!(
                    s,
                    "| {r} | {scheme} | {dt} | unstable: {unstable} | | | | | | | |"
                );
            }
            RunRow::Stable {
                scheme,
                r,
                dt,
                path_steps_per_second,
                mean_energy: e,
                impact_rate: q,
                l1_energy,
                l1_displacement,
                l1_displacement_noise: n,
                ..
            } => {
                let _ = writeln!(
                    s,
                    "| {r} | {scheme} | {dt} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    fmt(e.bias),
                    e.stderr.map_or("-".into(), fmt),
                    fmt(q.bias),
                    q.stderr.map_or("-".into(), fmt),
                    l1_energy.map_or("-".into(), fmt),
                    fmt(*l1_displacement),
                    fmt(n.noise),
                    fmt(*path_steps_per_second),
                );
            }
        }
    }
    s.push_str(
        "\nEvery bias and L1 distance is against the exact stationary law of the impacting \
         system (`--theory exact`; E[H] to 1e-5, --quick 1e-4, the total impact rate as its limit in depth; \
         L1 p(H) only at r = 1, where the Gibbs law gives it in closed form). Independent runs \
         resolve a bias only above about twice their standard error (about 1e-3 of E[H] here); \
         the coupled ladder below resolves the splitting scheme's to 1e-5. The noise of L1 \
         p_X1 is half the L1 distance between the run's two halves of paths: the part of the \
         distance the run's length explains.\n\n",
    );
    s
}

#[cfg(test)]
mod tests {
    use super::HistogramError;
    use vibro_core::sim::Histogram;

    fn histogram(samples: &[f64]) -> Histogram<{ vibro::engine::MAX_BINS }> {
        let mut h = Histogram::new(0.0, 4.0, 4).unwrap();
        samples.iter().for_each(|&x| h.push(x));
        h
    }

    #[test]
    fn the_halves_difference_is_the_noise_and_the_rest_the_bias() {
        // Halves of four samples each, one sample moved from bin 0 to bin 1; the exact law
        // puts a quarter in each bin.
        let a = histogram(&[0.5, 0.5, 1.5, 2.5]);
        let b = histogram(&[0.5, 1.5, 1.5, 2.5]);
        let mut whole = a.clone();
        whole.merge(&b).unwrap();
        let e = HistogramError::of([&a, &b], &whole, &[0.25; 4]);
        // Shares differ by 1/4 in two bins: noise = (1/4 + 1/4) / 2, se = sqrt(2/16) / 2.
        assert_eq!(e.noise, 0.25);
        assert!((e.l1_se - 0.125f64.sqrt() / 2.0).abs() < 1e-15);
        // The whole run: 3/8, 3/8, 2/8, 0 against a quarter each: L1 = 1/8 + 1/8 + 0 + 1/4.
        assert!((e.l1 - 0.5).abs() < 1e-15);
        assert_eq!(e.bias(), 0.25);
        let same = HistogramError::of([&a, &a], &whole, &[0.25; 4]);
        assert_eq!((same.noise, same.l1_se), (0.0, 0.0));
    }
}
