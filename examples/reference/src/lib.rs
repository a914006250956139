//! The fixed inputs of the cross-target checks, in one place: the host
//! (`cargo run --example embedded_reference`) and the firmware (`examples/firmware`)
//! both print these `name decimal bits` lines, and `examples/compare_outputs.py` requires
//! the firmware's (and the WASM module's, which `examples/wasm/run.mjs` produces through
//! the C ABI) to be the host's bit for bit, analytic values and Monte Carlo alike.
#![no_std]
#![forbid(unsafe_code)]

use core::fmt::Write;
use vibro_core::sim::impact::{Below, Between, Walls};
use vibro_core::sim::{path_rng, run_path, Chatter, PathSummary, Schedule, Splitting, Ziggurat};
use vibro_core::{Averaged, LossModel, Params, Statistic};

/// Why a report stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReportError {
    /// The core refused an input or failed (not expected on these inputs).
    Core(vibro_core::Error),
    /// The output would not take a line.
    Write,
}

impl From<vibro_core::Error> for ReportError {
    fn from(e: vibro_core::Error) -> Self {
        ReportError::Core(e)
    }
}

impl From<core::fmt::Error> for ReportError {
    fn from(_: core::fmt::Error) -> Self {
        ReportError::Write
    }
}

/// The paper's Figs 2(a)/3(a): `a = b = c = f = 1`, `r = 0.9`, `eps = 0.01`.
fn params() -> Result<Params, vibro_core::Error> {
    Params::new(1.0, 1.0, 1.0, 1.0, 0.9, 0.01)
}

/// One `name decimal bits` line.
fn line(out: &mut impl Write, name: &str, value: f64) -> core::fmt::Result {
    writeln!(out, "{name} {value:e} {:016x}", value.to_bits())
}

/// The averaged theory: three densities, the four moments, the corrected mean energy.
///
/// # Errors
/// [`ReportError`] should the core fail or the output refuse a line.
// Never inlined, so that a caller measuring each path's stack measures only its own.
#[inline(never)]
pub fn analytic(out: &mut impl Write) -> Result<(), ReportError> {
    let params = params()?;
    let model = Averaged::new(params, LossModel::Paper)?;
    line(out, "pdf_energy_0.05", model.pdf_energy(0.05)?)?;
    line(out, "pdf_displacement_0.2", model.pdf_displacement(0.2)?)?;
    line(out, "pdf_velocity_-0.1", model.pdf_velocity(-0.1)?)?;
    for statistic in [
        Statistic::MeanEnergy,
        Statistic::MeanDisplacement,
        Statistic::VelocityVariance,
        Statistic::ImpactRate,
    ] {
        let value = model.statistic(statistic)?.unwrap_or(f64::NAN);
        line(out, statistic.key(), value)?;
    }
    let corrected = Averaged::new(params, LossModel::CORRECTED)?;
    line(out, "corrected_mean_energy", corrected.mean_energy()?)?;
    Ok(())
}

/// One 11 000-step splitting path with seed 7 (`dt = 0.01`, burn-in 10, time 100).
///
/// # Errors
/// As [`analytic`].
#[inline(never)]
pub fn monte_carlo(out: &mut impl Write) -> Result<(), ReportError> {
    let s = reference_path::<Below>(&params()?)?;
    line(out, "mc_mean_energy", s.mean_energy())?;
    line(out, "mc_velocity_variance", s.velocity_variance())?;
    writeln!(out, "mc_impacts {}", s.impacts)?;
    writeln!(out, "mc_steps {}", s.steps)?;
    scene_monte_carlo(out)
}

/// The reference path of `params`, whose stops have the shape `W`: seed 7, `dt = 0.01`,
/// burn-in 10, time 100, a sample every 4 steps.
fn reference_path<W: Walls>(params: &Params) -> Result<PathSummary, ReportError> {
    let scheme = Splitting::<W>::with_walls(params, 0.01, Chatter::default())?;
    let schedule = Schedule::new(0.01, 10.0, 100.0, 4)?;
    let mut rng = path_rng(7, 0);
    let gauss = Ziggurat::new();
    Ok(run_path(
        &scheme,
        params,
        &gauss,
        &mut rng,
        &schedule,
        &mut (),
    )?)
}

/// The same path between two stops, at `x = -0.3` (restitution 0.9) and `x = 0.4`
/// (restitution 0.6): the scene's shape of walls on every target.
fn scene_monte_carlo(out: &mut impl Write) -> Result<(), ReportError> {
    let params = params()?.with_stops(Some(-0.3), Some(0.4), Some(0.6))?;
    let s = reference_path::<Between>(&params)?;
    line(out, "scene_mc_mean_energy", s.mean_energy())?;
    let x = s.mean(Statistic::MeanDisplacement).unwrap_or(f64::NAN);
    line(out, "scene_mc_mean_displacement", x)?;
    writeln!(out, "scene_mc_impacts {}", s.impacts)?;
    Ok(())
}
