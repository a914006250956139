//! `vibro._native`: the Rust side of the Python package, a thin layer over the `vibro`
//! library. Each entry point builds the library's typed request from keyword
//! arguments, runs it with the GIL released and returns the library's JSON record
//! (the very record the command line prints) with the warnings it gave; [`Law`] keeps
//! one stationary law for many evaluations on NumPy arrays. Errors name the keyword
//! argument at fault. The Python package (`python/vibro/__init__.py`) turns the JSON
//! into dicts of arrays.

use numpy::{IntoPyArray, PyArrayDyn, PyReadonlyArrayDyn};
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::time::Duration;
use vibro::compare::CompareRequest;
use vibro::engine::outputs::Outputs;
use vibro::engine::{self, EngineError, EnsembleSpec, ProgressMode, Sampling, SchemeKind};
use vibro::exact::ExactError;
use vibro::law::{Law as HostLaw, Needs, PdfKind, Theory};
use vibro::named::Named;
use vibro::simulation::SimulateRequest;
use vibro::stats::StatsRequest;
use vibro::{CoreError, Error, Param, Params};

pyo3::create_exception!(
    vibro,
    VibroError,
    PyRuntimeError,
    "A failure of vibro that is not bad input."
);
pyo3::create_exception!(
    vibro,
    UnstableError,
    VibroError,
    "A Monte Carlo run whose state left the stable range (step too large for the model)."
);
pyo3::create_exception!(
    vibro,
    NotConvergedError,
    VibroError,
    "A solver or quadrature that did not reach its tolerance: it printed no number."
);

/// The keyword argument that sets `param`.
fn keyword(param: Param) -> String {
    match param {
        Param::Energy | Param::Displacement | Param::Velocity | Param::Points => "x".into(),
        // The exact solver's tolerance is `tol` of `pdf`, `stats` and `Model`.
        Param::ExactTol => "tol".into(),
        other => other.name().replace('-', "_"),
    }
}

/// `text` with each backquoted parameter name spelled as its keyword argument.
fn with_keywords(text: &str) -> String {
    let mut parts = text.split('`');
    let mut out = parts.next().unwrap_or("").to_string();
    while let Some(quoted) = parts.next() {
        out.push_str(&quoted.replace('-', "_"));
        out.push_str(parts.next().unwrap_or(""));
    }
    out
}

/// The Python exception for a library error: bad input is a `ValueError` naming the
/// keyword argument.
fn to_py(err: Error) -> PyErr {
    let about =
        |param: Param, reason: &str| format!("{} {}", keyword(param), with_keywords(reason));
    match err {
        Error::Core(e) => core_to_py(e),
        Error::Engine(EngineError::Core(e)) => core_to_py(e),
        Error::Engine(EngineError::Invalid { param, reason })
        | Error::Invalid { param, reason }
        | Error::Exact(ExactError::Unsupported { param, reason }) => {
            PyValueError::new_err(about(param, &reason))
        }
        Error::Engine(EngineError::Interrupted) | Error::Exact(ExactError::Interrupted) => {
            PyKeyboardInterrupt::new_err("interrupted")
        }
        Error::Exact(e @ ExactError::NotConverged { .. }) => {
            NotConvergedError::new_err(format!("{e}; raise tol"))
        }
        Error::File { .. } => PyValueError::new_err(with_keywords(&err.to_string())),
        other => VibroError::new_err(other.to_string()),
    }
}

/// A core error: bad input names its keyword argument.
fn core_to_py(err: CoreError) -> PyErr {
    use CoreError as E;
    match err {
        E::NonFinite { param } => {
            PyValueError::new_err(format!("{} must be a finite number", keyword(param)))
        }
        E::OutOfRange { param, allowed } => {
            PyValueError::new_err(format!("{} must lie in {allowed}", keyword(param)))
        }
        E::Unsupported { param, reason } => {
            PyValueError::new_err(format!("{}: {reason}", keyword(param)))
        }
        E::NotNormalisable { reason } => PyValueError::new_err(format!(
            "no stationary density: {reason} (raise b or lower r)"
        )),
        E::Unstable { scheme, .. } => {
            // The splitting schemes are the stable ones: only a smaller step helps them.
            let advice = if scheme.starts_with("splitting") {
                "use a smaller dt"
            } else {
                "use a smaller dt or the splitting scheme"
            };
            UnstableError::new_err(format!("{err}; {advice}"))
        }
        E::QuadratureNotConverged { .. } => NotConvergedError::new_err(err.to_string()),
    }
}

/// How often a running request looks for Ctrl-C.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Runs `work` on its own thread with the GIL released, checking for signals (Ctrl-C)
/// meanwhile; on one, asks the engine to stop, waits for it, and raises the signal's
/// exception. A panic in `work` becomes a `VibroError`, never a crash.
fn detached<T: Send>(py: Python<'_>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    let outcome = py.detach(|| {
        std::thread::scope(|scope| {
            let worker = scope.spawn(work);
            let mut signal = None;
            while !worker.is_finished() {
                std::thread::sleep(SIGNAL_POLL);
                if signal.is_none() {
                    signal = Python::attach(|py| py.check_signals().err());
                    if signal.is_some() {
                        engine::interrupt();
                    }
                }
            }
            (worker.join(), signal)
        })
    });
    match outcome {
        (_, Some(signal)) => Err(signal),
        (Ok(value), None) => Ok(value),
        (Err(_), None) => Err(VibroError::new_err(
            "vibro failed internally (a panic); please report it with the call that caused it",
        )),
    }
}

/// Runs `request` detached, capturing its warnings: the JSON text of its record and the
/// warnings, spelled with keyword arguments.
fn record(
    py: Python<'_>,
    request: impl FnOnce() -> Result<serde_json::Value, Error> + Send,
) -> PyResult<(String, Vec<String>)> {
    let (result, warnings) = detached(py, || vibro::capturing_warnings(request))?;
    let value = result.map_err(to_py)?;
    let warnings = warnings.iter().map(|w| with_keywords(w)).collect();
    Ok((value.to_string(), warnings))
}

/// The value of the choice `E` named `name`, or a `ValueError` naming the keyword
/// `what` and the names it takes.
fn value_of<E: Named>(what: &str, name: &str) -> PyResult<E> {
    E::from_name(name).ok_or_else(|| {
        PyValueError::new_err(format!(
            "{what}: unknown value {name:?} (expected one of {})",
            E::names()
        ))
    })
}

/// The model as Python hands it over: `(a, b, c, f, r, eps)` and the scene's stops,
/// `(stop, upper_stop, upper_r)` (`None`: no such stop; the upper stop's `r` that of
/// the lower).
type Scene = ([f64; 6], Option<f64>, Option<f64>, Option<f64>);

/// The model of `scene`, validated (a `ValueError` naming the first parameter refused).
fn model(([a, b, c, f, r, eps], stop, upper_stop, upper_r): Scene) -> PyResult<Params> {
    let params = Params::new(a, b, c, f, r, eps).map_err(|e| to_py(e.into()))?;
    (params.with_stops(stop, upper_stop, upper_r)).map_err(|e| to_py(e.into()))
}

/// A count given as a Python int: whole and not negative.
fn count(what: &str, value: i64) -> PyResult<u64> {
    u64::try_from(value).map_err(|_| {
        PyValueError::new_err(format!("{what} must be a whole number >= 0, got {value}"))
    })
}

/// The moments and impact statistics of a law: the record of `vibro stats`.
#[pyfunction]
#[pyo3(signature = (params, theory, tol=None, impact_speeds=None))]
fn stats(
    py: Python<'_>,
    params: Scene,
    theory: &str,
    tol: Option<f64>,
    impact_speeds: Option<Vec<f64>>,
) -> PyResult<(String, Vec<String>)> {
    let request = StatsRequest {
        params: model(params)?,
        theory: Some(value_of::<Theory>("theory", theory)?),
        exact_tol: tol,
        impact_speeds,
    };
    record(py, || vibro::stats::stats(&request)?.json())
}

/// The Monte Carlo settings of `simulate` and `compare`, as the keyword arguments name
/// them (a dict of them).
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
struct Run {
    scheme: String,
    dt: f64,
    paths: i64,
    burn: f64,
    time: f64,
    seed: i64,
    threads: Option<i64>,
    bins: i64,
    joint_bins: i64,
    tol: Option<f64>,
    outputs: Option<Vec<String>>,
    stick: f64,
    sample_every: Option<i64>,
    range: f64,
    impact_speeds: Option<Vec<f64>>,
    path_range: Option<(i64, i64)>,
    progress: bool,
}

impl Run {
    /// The library's request for these settings of `params`.
    fn request(&self, params: Params, in_slices: bool) -> PyResult<SimulateRequest> {
        let mut builder = EnsembleSpec::builder(params)
            .scheme(value_of::<SchemeKind>("scheme", &self.scheme)?)
            .dt(self.dt)
            .stick(self.stick)
            .burn(self.burn)
            .time(self.time)
            .sampling(match self.sample_every {
                Some(steps) => Sampling::Every(count("sample_every", steps)?),
                None => Sampling::Auto,
            })
            .paths(count("paths", self.paths)?)
            .seed(count("seed", self.seed)?)
            .bins(count("bins", self.bins)? as usize)
            .joint_bins(count("joint_bins", self.joint_bins)? as usize)
            .range_factor(self.range);
        if let Some((start, end)) = self.path_range {
            builder = builder.path_range(count("path_range", start)?, count("path_range", end)?);
        }
        if let Some(speeds) = &self.impact_speeds {
            builder = builder.impact_speeds(speeds.clone());
        }
        let spec = builder.build().map_err(|e| to_py(e.into()))?;
        let outputs = match &self.outputs {
            Some(names) => Outputs::parse(&names.join(","), spec.joint_bins()),
            None => Ok(Outputs::all(spec.joint_bins() > 0)),
        };
        let threads = match self.threads {
            Some(n) => Some(count("threads", n)? as usize),
            None => None,
        };
        engine::set_progress(if self.progress {
            ProgressMode::Always
        } else {
            ProgressMode::Never
        });
        Ok(SimulateRequest {
            spec,
            tol: self.tol,
            outputs: outputs.map_err(|e| to_py(e.into()))?,
            threads: engine::checked_threads(threads).map_err(|e| to_py(e.into()))?,
            in_slices,
        })
    }
}

/// A Monte Carlo run: the record of `vibro simulate`.
#[pyfunction]
fn simulate(py: Python<'_>, params: Scene, run: Run) -> PyResult<(String, Vec<String>)> {
    let request = run.request(model(params)?, false)?;
    record(py, || vibro::simulation::simulate(&request)?.json())
}

/// A Monte Carlo run beside a law: the record of `vibro compare`.
#[pyfunction]
#[pyo3(signature = (params, theory, run, exact_tol=None))]
fn compare(
    py: Python<'_>,
    params: Scene,
    theory: &str,
    run: Run,
    exact_tol: Option<f64>,
) -> PyResult<(String, Vec<String>)> {
    let request = CompareRequest {
        simulation: run.request(model(params)?, true)?,
        theory: value_of::<Theory>("theory", theory)?,
        exact_tol,
    };
    record(py, || Ok(vibro::compare::compare(&request)?.json()))
}

/// One theory of one model, built once (the exact law solved once) and evaluated at
/// many points.
#[pyclass(frozen)]
struct Law {
    law: HostLaw,
    theory: Theory,
    warnings: Vec<String>,
    /// An averaged theory's judge, the exact law at a loose tolerance, solved on the
    /// first density (`None` inside: there is none, or the law is the exact one).
    judge: std::sync::OnceLock<Option<vibro::exact::Exact>>,
}

#[pymethods]
impl Law {
    #[new]
    #[pyo3(signature = (params, theory, tol=None))]
    fn new(py: Python<'_>, params: Scene, theory: &str, tol: Option<f64>) -> PyResult<Self> {
        let theory = value_of::<Theory>("theory", theory)?;
        let params = model(params)?;
        let law = detached(py, || HostLaw::new(&params, theory, tol, Needs::Bulk))?;
        let law = law.map_err(to_py)?;
        Ok(Law {
            warnings: (vibro::density_warnings(&law).iter())
                .map(|w| with_keywords(w))
                .collect(),
            law,
            theory,
            judge: std::sync::OnceLock::new(),
        })
    }

    /// The warnings a density of this model and theory carries.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// The density `kind` at `points` (`joint`: shape `(n, 2)`), and the warnings of
    /// `vibro pdf` at those points (an averaged theory's error against the exact law,
    /// singular points of the exact one).
    fn pdf<'py>(
        &self,
        py: Python<'py>,
        kind: &str,
        points: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<(Bound<'py, PyArrayDyn<f64>>, Vec<String>)> {
        let kind = value_of::<PdfKind>("kind", kind)?;
        let view = points.as_array();
        let shape = view.shape().to_vec();
        let values: Vec<f64> = view.iter().copied().collect();
        let (densities, warnings) = py.detach(|| {
            vibro::capturing_warnings(|| -> Result<Vec<f64>, vibro::Error> {
                let judge = (self.judge).get_or_init(|| vibro::against_exact::judge_of(&self.law));
                let densities = vibro::against_exact::densities(
                    &self.law,
                    self.theory,
                    kind,
                    &values,
                    judge.as_ref(),
                )?;
                Ok(densities.iter().map(|d| d.value).collect())
            })
        });
        let density = densities.map_err(to_py)?;
        let warnings = warnings.iter().map(|w| with_keywords(w)).collect();
        let out_shape = match kind {
            PdfKind::Joint => vec![shape.first().copied().unwrap_or(0)],
            _ => shape,
        };
        let array = numpy::ndarray::ArrayD::from_shape_vec(out_shape, density)
            .map_err(|e| VibroError::new_err(format!("density of the wrong shape: {e}")))?;
        Ok((array.into_pyarray(py), warnings))
    }

    /// The `params` object of the records, as text.
    fn params_json(&self) -> String {
        self.law.params_json(self.theory).to_string()
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("VibroError", m.py().get_type::<VibroError>())?;
    m.add("UnstableError", m.py().get_type::<UnstableError>())?;
    m.add("NotConvergedError", m.py().get_type::<NotConvergedError>())?;
    m.add_function(wrap_pyfunction!(stats, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_class::<Law>()?;
    Ok(())
}
