//! Warnings on stderr where a printed number is known to be less accurate than it looks:
//! a step whose bias exceeds the printed standard error, a model outside the range where
//! the corrected theory was measured (an averaged theory's error against the exact law of
//! the model itself is [`crate::against_exact`]'s), the
//! averaged impact rate below `r = 0.99` (where its bias becomes visible), and the Monte
//! Carlo's total impact count below `r = 0.7` (slow impacts). Never silent, never fatal.

use crate::engine::impact_speeds;
use crate::engine::step_bias::{self, StepBias};
use crate::engine::{self, Ensemble};
use crate::law::Law;
use crate::named::Named;
use std::cell::RefCell;
use vibro_core::Params;

/// The corrected theory was measured against the exact law over the validity map:
/// `r >= 0.3`, `b_e / sqrt(a) <= 0.3`, `c_e f_e^2 / a^(5/2) <= 0.09` (docs/fidelity.md).
const MEASURED_R: f64 = 0.3;
const MEASURED_DAMPING: f64 = 0.3;
const MEASURED_CUBIC: f64 = 0.09;

/// The expected relative step bias of the run's `E[H]` ([`step_bias`]).
pub fn mean_energy_step_bias(run: &Ensemble) -> StepBias {
    let s = &run.spec;
    step_bias::mean_energy_step_bias(&s.params, s.scheme, s.dt)
}

/// Warnings for a Monte Carlo run; `impacts`: the command prints impact rates;
/// `planned`: the run was planned to a tolerance (its bias is the pilot's, in its bound).
pub fn run_warnings(run: &Ensemble, impacts: bool, planned: bool) -> Vec<String> {
    let mut out = Vec::new();
    let energy = run.mean_energy();
    // Without a standard error (one path) there is nothing to compare the bias with.
    let se = energy.stderr.map(|s| s / energy.value.abs());
    // A run planned to a tolerance has its pilot's bias in its bound: no rule of thumb.
    let bias = (!planned).then(|| mean_energy_step_bias(run));
    match (bias, se) {
        (Some(StepBias::Estimated(bias)), Some(se)) if bias.abs() > se => out.push(format!(
            "at `dt` {} the {} scheme's step bias of E[H] is expected near {:+.2} % ({}, omega dt = {:.3}), above its standard error {:.2} %; a smaller `dt` removes it",
            run.spec.dt,
            run.spec.scheme.name(),
            100.0 * bias,
            step_bias::rule(run.spec.scheme),
            engine::typical_frequency(&run.spec.params) * run.spec.dt,
            100.0 * se
        )),
        (Some(StepBias::Unbounded { growth }), _) => out.push(format!(
            "at `dt` {} the euler scheme's energy grows by omega^2 dt tau = {growth:.2} of itself per relaxation time: its E[H] is +100 % or more off, or unbounded; a `dt` {:.0}x smaller brings the bias near {:+.0} %",
            run.spec.dt,
            growth / 0.05,
            100.0 * 0.05 / 0.95
        )),
        (Some(StepBias::Unknown { damping_ratio }), _) => out.push(format!(
            "the step bias of E[H] is not estimated here: at damping b_e/omega = {damping_ratio:.3} (above {}) no rule of thumb holds; compare with a run at half the `dt`, or run to `tol`, whose pilot measures it",
            step_bias::TRUSTED_DAMPING
        )),
        _ => {}
    }
    out.extend(preloaded_note(&run.spec.params));
    if impacts && run.spec.params.stops().least_r() < 0.7 {
        out.push(impact_count_note(&run.spec.params, run.spec.dt));
    }
    out
}

/// A stop the spring presses the mass on (its force points into the wall): there the
/// impacts are frequent and slow, and a fixed step's statistics depend on it far more
/// than the harmonic rule of the step-bias estimate says (measured on the paper's model
/// with a stop at x = 2: E[v^2] 2.0e-3 at dt = 0.01, 9.8e-4 at dt = 0.002).
fn preloaded_note(p: &Params) -> Option<String> {
    let force = |x: f64| -x * (p.a() + p.c_eff() * x * x);
    let stops = p.stops();
    let pressed = (stops.lower().filter(|s| force(s.position()) < 0.0))
        .or(stops.upper().filter(|s| force(s.position()) > 0.0))?;
    Some(format!(
        "the spring presses the mass on the stop at x = {} (a preloaded stop): impacts there are frequent and slow, and the statistics may depend on `dt` far more than the step-bias estimate says; compare with a run at a smaller `dt`, or with vibro stats (the exact law)",
        pressed.position()
    ))
}

/// The total count below `r = 0.7`: what it misses and how slowly it converges.
fn impact_count_note(p: &Params, dt: f64) -> String {
    let theta = crate::exact::slow_impact_exponent(p.stops().least_r()).unwrap_or(0.0);
    format!(
        "at r = {} (slow-impact exponent theta = {theta:.2}) many impacts are very slow: the total impact rate misses those slower than about f_e sqrt(dt) = {:.2e}, converges only like dt^{:.2} and depends on `stick`; the rates above a speed converge where it is at least {} f_e sqrt(dt) (resolved: true; docs/theory.md, section 7)",
        p.stops().least_r(),
        impact_speeds::resolved_speed(p, dt),
        0.5 * theta,
        impact_speeds::RESOLVED_MULTIPLE
    )
}

/// Warnings for a theory's results; `impacts`: the command prints the impact rate.
pub fn law_warnings(law: &Law, impacts: bool) -> Vec<String> {
    let mut out = Vec::new();
    let Law::Averaged(theory) = law else {
        return out;
    };
    let p = theory.params();
    if let Some(why) = outside_measured_range(p) {
        out.push(format!(
            "{why}: outside the range where the corrected theory was measured against the exact law (r >= {MEASURED_R}, b_e/sqrt(a) <= {MEASURED_DAMPING}, c_e f_e^2/a^2.5 <= {MEASURED_CUBIC}){}",
            if p.r() >= crate::exact::MIN_RESTITUTION {
                "; check with `theory` exact"
            } else {
                ""
            }
        ));
    }
    if impacts && p.r() < 0.99 {
        out.push(format!(
            "the averaged impact rate misses the slow impacts of small r, more the smaller r (docs/fidelity.md); `theory` exact gives the total (r = {})",
            p.r()
        ));
    }
    out
}

fn outside_measured_range(p: &Params) -> Option<String> {
    let a = p.a();
    let damping = p.b_eff() / a.sqrt();
    let cubic = p.c_eff() * p.f_eff() * p.f_eff() / (a * a * a.sqrt());
    if p.r() < MEASURED_R {
        Some(format!("r = {}", p.r()))
    } else if damping > MEASURED_DAMPING {
        Some(format!("b_e/sqrt(a) = {damping:.3}"))
    } else if cubic > MEASURED_CUBIC {
        Some(format!("c_e f_e^2/a^2.5 = {cubic:.3}"))
    } else {
        None
    }
}

/// How a front end spells the parameters a warning names in backquotes (`` `dt` ``):
/// set once by it (the command line: as flags); as written otherwise.
static SPELLING: std::sync::OnceLock<fn(&str) -> String> = std::sync::OnceLock::new();

/// Sets how warnings printed on stderr spell the parameters they name (once per
/// process; later calls are ignored).
pub fn set_spelling(spell: fn(&str) -> String) {
    let _ = SPELLING.set(spell);
}

fn spelled(text: &str) -> String {
    SPELLING
        .get()
        .map_or_else(|| text.to_string(), |spell| spell(text))
}

thread_local! {
    /// The warnings of the command running on this thread, when its caller collects
    /// them ([`capturing`]) instead of having them printed.
    static CAPTURED: RefCell<Option<Vec<String>>> = const { RefCell::new(None) };
}

/// Prints each warning on stderr, or hands it to the caller collecting them.
pub fn emit(warnings: &[String]) {
    CAPTURED.with_borrow_mut(|captured| match captured {
        Some(list) => list.extend(warnings.iter().cloned()),
        None => warnings
            .iter()
            .for_each(|w| eprintln!("warning: {}", spelled(w))),
    });
}

/// Prints an informational note on stderr; a caller collecting warnings gets none
/// (what a note says is in the output too).
pub fn note(text: &str) {
    CAPTURED.with_borrow(|captured| {
        if captured.is_none() {
            eprintln!("note: {}", spelled(text));
        }
    });
}

/// Runs `f`, collecting the warnings it emits on this thread instead of printing them.
pub fn capturing<T>(f: impl FnOnce() -> T) -> (T, Vec<String>) {
    let outer = CAPTURED.replace(Some(Vec::new()));
    let value = f();
    let warnings = CAPTURED.replace(outer).unwrap_or_default();
    (value, warnings)
}
