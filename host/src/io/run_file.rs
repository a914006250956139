//! A run read back from the JSON of `vibro simulate` (for `vibro merge`): the file's
//! shape as typed structs, then checked and turned into the engine's [`Ensemble`].

use crate::engine::impact_speeds::SpeedLadder;
use crate::engine::outputs::Outputs;
use crate::engine::{Ensemble, EnsembleSpec, Histograms, PathTable, Ranges, SchemeKind, MAX_BINS};
use crate::error::Error;
use crate::named::Named;
use serde::Deserialize;
use std::path::Path;
use vibro_core::sim::{Histogram, Histogram2};
use vibro_core::Params;

/// The keys of a simulate JSON that a merge reads (the rest is derived from them).
#[derive(Debug, Deserialize)]
pub struct RunFile {
    params: ModelKeys,
    sim: SimKeys,
    histograms: HistogramKeys,
    paths: PathKeys,
    path_steps: u64,
    wall_seconds: f64,
}

#[derive(Debug, Deserialize)]
struct ModelKeys {
    a: f64,
    b: f64,
    c: f64,
    f: f64,
    r: f64,
    eps: f64,
}

#[derive(Debug, Deserialize)]
struct SimKeys {
    scheme: String,
    dt: f64,
    stick: f64,
    burn: f64,
    time: f64,
    sample_every: u64,
    paths: u64,
    path_range: [u64; 2],
    seed: u64,
    bins: usize,
    joint_bins: usize,
    ranges: Ranges,
    impact_speeds: Vec<f64>,
    threads: u64,
}

#[derive(Debug, Deserialize)]
struct HistogramKeys {
    energy: CountKeys,
    displacement: CountKeys,
    velocity: CountKeys,
    impact_speed: CountKeys,
    joint: Option<JointKeys>,
}

#[derive(Debug, Deserialize)]
struct CountKeys {
    counts: Vec<u64>,
    below: u64,
    above: u64,
}

#[derive(Debug, Deserialize)]
struct JointKeys {
    counts: Vec<Vec<u64>>,
    outside: u64,
}

#[derive(Debug, Deserialize)]
struct PathKeys {
    first: u64,
    mean_energy: Vec<f64>,
    mean_displacement: Vec<f64>,
    velocity_variance: Vec<f64>,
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
    /// Absent in runs made before `--outputs` existed (they computed everything).
    outputs: Option<Vec<String>>,
}

impl RunFile {
    /// Reads and parses `path` (`name` is how messages name it), refusing a run made
    /// with only some outputs: a merge rebuilds every output from the per-path values
    /// and histograms.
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
        EnsembleSpec::builder(Params::new(p.a, p.b, p.c, p.f, p.r, p.eps)?)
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

impl CountKeys {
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

impl HistogramKeys {
    fn into_histograms(self, spec: &EnsembleSpec) -> Result<Histograms, Error> {
        let r = spec.ranges;
        let joint = match self.joint {
            None => None,
            Some(j) => {
                let by = j.counts.first().map_or(0, Vec::len);
                let rows = j.counts.iter().map(Vec::as_slice);
                let h =
                    Histogram2::from_counts(0.0, r.x_max, -r.v_max, r.v_max, rows, by, j.outside)?;
                Some(Box::new(h))
            }
        };
        Ok(Histograms {
            energy: self.energy.into_histogram(0.0, r.energy_max)?,
            displacement: self.displacement.into_histogram(0.0, r.x_max)?,
            velocity: self.velocity.into_histogram(-r.v_max, r.v_max)?,
            impact_speed: self.impact_speed.into_histogram(0.0, r.v_max)?,
            joint,
            ladder: SpeedLadder::new(&spec.impact_speeds),
        })
    }
}

impl PathKeys {
    /// The per-path table, refused unless it has one row per path of the range.
    fn into_table(self, spec: &EnsembleSpec, name: &str) -> Result<PathTable, Error> {
        let (start, end) = spec.path_range;
        let n = end.saturating_sub(start) as usize;
        let lengths = [
            self.mean_energy.len(),
            self.mean_displacement.len(),
            self.velocity_variance.len(),
            self.impacts.len(),
            self.sticks.len(),
            self.impacts_above.len(),
        ];
        let rungs = spec.impact_speeds.len();
        if lengths.iter().any(|&l| l != n)
            || self.impacts_above.iter().any(|row| row.len() != rungs)
            || self.first != start
        {
            return Err(Error::file(
                name,
                "the per-path arrays do not match sim.path_range",
            ));
        }
        Ok(PathTable {
            first: self.first,
            mean_energy: self.mean_energy,
            mean_displacement: self.mean_displacement,
            velocity_variance: self.velocity_variance,
            impacts: self.impacts,
            sticks: self.sticks,
            impacts_above: self.impacts_above,
        })
    }
}

/// `vibro merge` rebuilds every output from the per-path values and histograms, so it
/// takes only runs that computed all of them (no `--outputs`, or all of them listed).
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
