//! The record of a Monte Carlo run: one type that `vibro simulate` writes and `vibro
//! merge` reads back (serde, both ways). Built from the engine's [`Ensemble`]; read back,
//! checked and turned into one again. Every statistic a path averages is written under
//! its key ([`Statistic::key`]), as a value with its standard error and, per path, in
//! `paths`.

use crate::engine::impact_speeds::{self, SpeedLadder};
use crate::engine::outputs::Outputs;
use crate::engine::{Ensemble, EnsembleSpec, Histograms, PathTable, Ranges, SchemeKind, WithError};
use crate::engine::{JointHistogram, MAX_BINS};
use crate::error::Error;
use crate::named::Named;
use crate::warnings;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use vibro_core::sim::{Histogram, Histogram2};
use vibro_core::{Params, Statistic, Statistics};

/// What the total impact count is, in every output that prints it.
pub const TOTAL_COUNTS: &str = "every impact the scheme resolves: at small r most impacts are slower than resolved_speed = f_e sqrt(dt) and the count grows as dt or --stick shrinks; the rates above a speed converge";

/// A run's record.
#[derive(Debug, Serialize, Deserialize)]
pub struct RunRecord {
    params: ModelRecord,
    sim: SimRecord,
    /// Each sampled statistic with its standard error, under its key.
    #[serde(flatten)]
    statistics: BTreeMap<String, StatisticRecord>,
    impact_rate: ImpactRateRecord,
    impacts: ImpactsRecord,
    stick_rate: StatisticRecord,
    histograms: HistogramsRecord,
    paths: PathsRecord,
    path_steps: u64,
    wall_seconds: f64,
    /// What a tolerance chose and the run reached (written by the run's request, not
    /// read back: slices of one study have the same).
    #[serde(default, skip_serializing, rename = "accuracy")]
    _accuracy: Option<serde_json::Value>,
}

/// The model as given and effective, with its stops (`null`: no stop there; a record
/// without them is the paper's scene, one stop at 0).
#[derive(Debug, Serialize, Deserialize)]
pub struct ModelRecord {
    a: f64,
    b: f64,
    c: f64,
    f: f64,
    r: f64,
    eps: f64,
    b_eff: f64,
    c_eff: f64,
    f_eff: f64,
    #[serde(default = "paper_stop")]
    stop: Option<f64>,
    #[serde(default)]
    upper_stop: Option<f64>,
    #[serde(default)]
    upper_r: Option<f64>,
}

/// The paper's lower stop, for records written before stops could move.
fn paper_stop() -> Option<f64> {
    Some(0.0)
}

impl ModelRecord {
    /// The record of `p`.
    pub fn of(p: &Params) -> Self {
        let stops = p.stops();
        ModelRecord {
            a: p.a(),
            b: p.b(),
            c: p.c(),
            f: p.f(),
            r: p.r(),
            eps: p.eps(),
            b_eff: p.b_eff(),
            c_eff: p.c_eff(),
            f_eff: p.f_eff(),
            stop: stops.lower().map(|s| s.position()),
            upper_stop: stops.upper().map(|s| s.position()),
            upper_r: stops.upper().map(|s| s.r()),
        }
    }

    /// The model it records.
    pub fn params(&self) -> Result<Params, vibro_core::Error> {
        let p = Params::new(self.a, self.b, self.c, self.f, self.r, self.eps)?;
        p.with_stops(self.stop, self.upper_stop, self.upper_r)
    }
}

/// Every setting of the run, as a merge checks them.
#[derive(Debug, Serialize, Deserialize)]
struct SimRecord {
    scheme: String,
    dt: f64,
    paths: u64,
    path_range: [u64; 2],
    burn: f64,
    time: f64,
    seed: u64,
    threads: u64,
    bins: usize,
    joint_bins: usize,
    sample_every: u64,
    stick: f64,
    ranges: Ranges,
    impact_speeds: Vec<f64>,
    version: String,
}

/// A statistic with its standard error, and the step's expected bias where it is
/// estimated (`null` otherwise).
#[derive(Debug, Serialize, Deserialize)]
struct StatisticRecord {
    value: f64,
    stderr: Option<f64>,
    step_bias: Option<f64>,
}

impl StatisticRecord {
    fn of(w: WithError, step_bias: Option<f64>) -> Self {
        StatisticRecord {
            value: w.value,
            stderr: w.stderr,
            step_bias,
        }
    }
}

/// The total impact rate, what it counts and the speed it resolves.
#[derive(Debug, Serialize, Deserialize)]
struct ImpactRateRecord {
    #[serde(flatten)]
    rate: StatisticRecord,
    counts: String,
    resolved_speed: f64,
}

/// The impacts by speed: the rate above each speed of the ladder, the density between
/// them, and the exponent of the slow impacts.
#[derive(Debug, Serialize, Deserialize)]
struct ImpactsRecord {
    rate_above: Vec<RateAboveRecord>,
    speed_density: SpeedDensityRecord,
    slow_impact_exponent: Option<f64>,
}

#[derive(Debug, Serialize, Deserialize)]
struct RateAboveRecord {
    speed: f64,
    #[serde(flatten)]
    rate: StatisticRecord,
    resolved: bool,
}

#[derive(Debug, Serialize, Deserialize)]
struct SpeedDensityRecord {
    edges: Vec<f64>,
    density: Vec<f64>,
    stderr: Vec<Option<f64>>,
}

#[derive(Debug, Serialize, Deserialize)]
struct HistogramsRecord {
    energy: HistogramRecord,
    displacement: HistogramRecord,
    velocity: HistogramRecord,
    impact_speed: HistogramRecord,
    #[serde(skip_serializing_if = "Option::is_none")]
    joint: Option<JointRecord>,
}

#[derive(Debug, Serialize, Deserialize)]
struct HistogramRecord {
    edges: Vec<f64>,
    density: Vec<f64>,
    counts: Vec<u64>,
    below: u64,
    above: u64,
}

impl HistogramRecord {
    fn of<const N: usize>(h: &Histogram<N>) -> Self {
        let (below, above) = h.outside();
        HistogramRecord {
            edges: (0..=h.bins()).map(|i| h.edge(i)).collect(),
            density: (0..h.bins()).map(|i| h.density(i)).collect(),
            counts: h.counts().collect(),
            below,
            above,
        }
    }

    fn into_histogram(self, lo: f64, hi: f64) -> Result<Histogram<MAX_BINS>, Error> {
        Ok(Histogram::from_counts(
            lo,
            hi,
            &self.counts,
            self.below,
            self.above,
        )?)
    }
}

#[derive(Debug, Serialize, Deserialize)]
struct JointRecord {
    x_edges: Vec<f64>,
    v_edges: Vec<f64>,
    density: Vec<Vec<f64>>,
    counts: Vec<Vec<u64>>,
    outside: u64,
}

impl JointRecord {
    fn of(j: &JointHistogram) -> Self {
        let (bx, by) = j.shape();
        JointRecord {
            x_edges: (0..=bx).map(|i| j.edges(i, 0).0).collect(),
            v_edges: (0..=by).map(|k| j.edges(0, k).1).collect(),
            density: (0..bx)
                .map(|i| (0..by).map(|k| j.density(i, k)).collect())
                .collect(),
            counts: (0..bx)
                .map(|i| (0..by).map(|k| j.count(i, k)).collect())
                .collect(),
            outside: j.outside(),
        }
    }
}

/// The per-path values, in path order: each sampled statistic's mean under its key,
/// the impact counts, the counts above each speed of the ladder.
#[derive(Debug, Serialize, Deserialize)]
struct PathsRecord {
    first: u64,
    #[serde(flatten)]
    means: BTreeMap<String, Vec<f64>>,
    impacts: Vec<u64>,
    sticks: Vec<u64>,
    impacts_above: Vec<Vec<u64>>,
}

/// The keys read first, to refuse a partial run before looking for what it lacks.
#[derive(Debug, Deserialize)]
struct Header {
    sim: HeaderKeys,
}

#[derive(Debug, Deserialize)]
struct HeaderKeys {
    joint_bins: usize,
    /// Absent in runs made before a run could compute only some outputs.
    outputs: Option<Vec<String>>,
}

/// The statistics a path averages over its samples.
fn sampled() -> impl Iterator<Item = Statistic> {
    Statistic::ALL.into_iter().filter(|s| s.is_sampled())
}

impl RunRecord {
    /// The record of `run`, which ran on `threads` threads.
    pub fn of(run: &Ensemble, threads: usize) -> Self {
        let s = &run.spec;
        let energy_bias =
            (warnings::mean_energy_step_bias(run).value()).map(|b| b * run.mean_energy().value);
        let statistics = sampled()
            .map(|stat| {
                let bias = (stat == Statistic::MeanEnergy)
                    .then_some(energy_bias)
                    .flatten();
                let estimate = run.estimate(stat).unwrap_or(WithError {
                    value: f64::NAN,
                    stderr: None,
                });
                (stat.key().to_string(), StatisticRecord::of(estimate, bias))
            })
            .collect();
        RunRecord {
            params: ModelRecord::of(&s.params),
            sim: sim_record(s, threads),
            statistics,
            impact_rate: ImpactRateRecord {
                rate: StatisticRecord::of(run.impact_rate(), None),
                counts: TOTAL_COUNTS.into(),
                resolved_speed: impact_speeds::resolved_speed(&s.params, s.dt),
            },
            impacts: impacts_record(run),
            stick_rate: StatisticRecord::of(run.stick_rate(), None),
            histograms: histograms_record(&run.histograms),
            paths: paths_record(&run.paths),
            path_steps: run.path_steps,
            wall_seconds: run.wall_seconds,
            _accuracy: None,
        }
    }

    /// Reads and parses `path` (`name` is how messages name it), refusing a run made
    /// with only some outputs: a merge rebuilds every output from the per-path values
    /// and histograms.
    ///
    /// # Errors
    /// A file that cannot be read, is not a whole run's record, or lacks outputs.
    pub fn read_complete(path: &Path, name: &str) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::file(name, format!("cannot read: {e}")))?;
        let not_a_run = |e: serde_json::Error| {
            Error::file(
                name,
                format!("not the JSON of vibro simulate with its per-path values: {e}"),
            )
        };
        let header: Header = serde_json::from_str(&text).map_err(not_a_run)?;
        refuse_partial(&header.sim, name)?;
        serde_json::from_str(&text).map_err(not_a_run)
    }

    /// The run as the engine holds it, with the thread count it ran on.
    ///
    /// # Errors
    /// Settings the engine refuses, histograms or per-path arrays that do not match them.
    pub fn into_ensemble(self, name: &str) -> Result<(Ensemble, u64), Error> {
        let threads = self.sim.threads;
        let spec = self.spec(name)?;
        let histograms = Box::new(self.histograms.into_histograms(&spec)?);
        let paths = self.paths.into_table(&spec, name)?;
        let run = Ensemble {
            spec,
            histograms,
            paths,
            path_steps: self.path_steps,
            wall_seconds: self.wall_seconds,
        };
        Ok((run, threads))
    }

    fn spec(&self, name: &str) -> Result<EnsembleSpec, Error> {
        let (p, s) = (&self.params, &self.sim);
        let scheme = SchemeKind::from_name(&s.scheme)
            .ok_or_else(|| Error::file(name, format!("unknown sim.scheme {:?}", s.scheme)))?;
        EnsembleSpec::builder(p.params()?)
            .scheme(scheme)
            .dt(s.dt)
            .stick(s.stick)
            .burn(s.burn)
            .time(s.time)
            .sample_every(s.sample_every)
            .paths(s.paths)
            .path_range(s.path_range[0], s.path_range[1])
            .seed(s.seed)
            .bins(s.bins)
            .joint_bins(s.joint_bins)
            .ranges(s.ranges)
            .impact_speeds(s.impact_speeds.clone())
            .build()
            .map_err(|e| crate::simulation::in_file(name, e.into()))
    }
}

fn sim_record(s: &EnsembleSpec, threads: usize) -> SimRecord {
    SimRecord {
        scheme: s.scheme.name().into(),
        dt: s.dt,
        paths: s.paths,
        path_range: [s.path_range.0, s.path_range.1],
        burn: s.burn,
        time: s.time,
        seed: s.seed,
        threads: threads as u64,
        bins: s.bins,
        joint_bins: s.joint_bins,
        sample_every: s.sample_every,
        stick: s.chatter.factor,
        ranges: s.ranges,
        impact_speeds: s.impact_speeds.clone(),
        version: env!("CARGO_PKG_VERSION").into(),
    }
}

fn impacts_record(run: &Ensemble) -> ImpactsRecord {
    let s = &run.spec;
    let rate_above = (s.impact_speeds.iter())
        .zip(run.rates_above())
        .map(|(&speed, w)| RateAboveRecord {
            speed,
            rate: StatisticRecord::of(w, None),
            resolved: impact_speeds::is_resolved(speed, &s.params, s.dt),
        })
        .collect();
    let bins = run.speed_density();
    ImpactsRecord {
        rate_above,
        speed_density: SpeedDensityRecord {
            edges: s.impact_speeds.clone(),
            density: bins.iter().map(|b| b.density.value).collect(),
            stderr: bins.iter().map(|b| b.density.stderr).collect(),
        },
        slow_impact_exponent: crate::exact::slow_impact_exponent(s.params.stops().least_r()),
    }
}

fn histograms_record(h: &Histograms) -> HistogramsRecord {
    HistogramsRecord {
        energy: HistogramRecord::of(&h.energy),
        displacement: HistogramRecord::of(&h.displacement),
        velocity: HistogramRecord::of(&h.velocity),
        impact_speed: HistogramRecord::of(&h.impact_speed),
        joint: h.joint.as_deref().map(JointRecord::of),
    }
}

fn paths_record(paths: &PathTable) -> PathsRecord {
    PathsRecord {
        first: paths.first,
        means: sampled()
            .map(|stat| (stat.key().to_string(), paths.means_of(stat).to_vec()))
            .collect(),
        impacts: paths.impacts.clone(),
        sticks: paths.sticks.clone(),
        impacts_above: paths.impacts_above.clone(),
    }
}

impl HistogramsRecord {
    fn into_histograms(self, spec: &EnsembleSpec) -> Result<Histograms, Error> {
        let r = spec.ranges;
        let joint = match self.joint {
            None => None,
            Some(j) => {
                let by = j.counts.first().map_or(0, Vec::len);
                let rows = j.counts.iter().map(Vec::as_slice);
                let h = Histogram2::from_counts(
                    r.x_min, r.x_max, -r.v_max, r.v_max, rows, by, j.outside,
                )?;
                Some(Box::new(h))
            }
        };
        Ok(Histograms {
            energy: self.energy.into_histogram(r.energy_min, r.energy_max)?,
            displacement: self.displacement.into_histogram(r.x_min, r.x_max)?,
            velocity: self.velocity.into_histogram(-r.v_max, r.v_max)?,
            impact_speed: self.impact_speed.into_histogram(0.0, r.v_max)?,
            joint,
            ladder: SpeedLadder::new(&spec.impact_speeds),
        })
    }
}

impl PathsRecord {
    /// The per-path table, refused unless it has one row per path of the range and a
    /// column of every sampled statistic.
    fn into_table(mut self, spec: &EnsembleSpec, name: &str) -> Result<PathTable, Error> {
        let (start, end) = spec.path_range;
        let n = end.saturating_sub(start) as usize;
        let mismatch = || Error::file(name, "the per-path arrays do not match sim.path_range");
        let mut means = Statistics::from_fn(|_| Vec::new());
        for stat in sampled() {
            let column = (self.means.remove(stat.key())).ok_or_else(|| {
                Error::file(name, format!("no per-path values of {}", stat.key()))
            })?;
            if column.len() != n {
                return Err(mismatch());
            }
            means[stat] = column;
        }
        let rungs = spec.impact_speeds.len();
        if [
            self.impacts.len(),
            self.sticks.len(),
            self.impacts_above.len(),
        ] != [n; 3]
            || self.impacts_above.iter().any(|row| row.len() != rungs)
            || self.first != start
        {
            return Err(mismatch());
        }
        Ok(PathTable {
            first: self.first,
            means,
            impacts: self.impacts,
            sticks: self.sticks,
            impacts_above: self.impacts_above,
        })
    }
}

/// A merge rebuilds every output from the per-path values and histograms, so it takes
/// only runs that computed all of them.
fn refuse_partial(sim: &HeaderKeys, name: &str) -> Result<(), Error> {
    let Some(listed) = &sim.outputs else {
        return Ok(());
    };
    let joint = sim.joint_bins > 0;
    let all = Outputs::all(joint).names();
    let missing: Vec<&str> = (all.iter().copied())
        .filter(|n| !listed.iter().any(|l| l == n))
        .collect();
    if missing.is_empty() {
        return Ok(());
    }
    Err(Error::file(
        name,
        format!(
            "was run with `outputs` without {}; vibro merge rebuilds every output from the per-path values and histograms, so it merges only runs with all outputs (run the slices without `outputs`)",
            missing.join(", ")
        ),
    ))
}
