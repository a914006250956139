//! `vibro._native`: the Rust side of the Python package. Two entry points, both thin:
//! [`run`] hands a command line to the `vibro` library (so every number and every
//! message is the CLI's), and [`Law`] keeps one theory built for many evaluations on
//! NumPy arrays. The Python package (`python/vibro/__init__.py`) turns keyword
//! arguments into the command line and the JSON into dicts of arrays.

use clap::Parser;
use numpy::{IntoPyArray, PyArrayDyn, PyReadonlyArrayDyn};
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::time::Duration;
use vibro::cli::Cli;
use vibro::law::{Law as HostLaw, Needs, PdfKind, Theory};
use vibro::named::Named;
use vibro::{CliError, ErrorKind};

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

/// The Python exception for a failed command: bad input is a `ValueError` with the
/// command line's message.
fn to_py(err: CliError) -> PyErr {
    match err.kind {
        ErrorKind::Usage => PyValueError::new_err(err.message),
        ErrorKind::Unstable => UnstableError::new_err(err.message),
        ErrorKind::NotConverged => NotConvergedError::new_err(err.message),
        ErrorKind::Interrupted => PyKeyboardInterrupt::new_err(err.message),
        ErrorKind::Internal => VibroError::new_err(err.message),
    }
}

/// How often a running command looks for Ctrl-C.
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
                        vibro::engine::interrupt();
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

/// Runs the `vibro` command line `argv` (without the program name) and returns its
/// standard output and the warnings it gave.
#[pyfunction]
fn run(py: Python<'_>, argv: Vec<String>) -> PyResult<(String, Vec<String>)> {
    let cli = Cli::try_parse_from(std::iter::once("vibro".to_string()).chain(argv))
        .map_err(|e| PyValueError::new_err(clap_message(&e)))?;
    let (result, warnings) = detached(py, || vibro::run_capturing(&cli))?;
    Ok((result.map_err(to_py)?, warnings))
}

/// A clap error as one line, with its possible values but without the usage block
/// meant for a terminal.
fn clap_message(err: &clap::Error) -> String {
    let text = err.to_string();
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let first = lines.next().unwrap_or("invalid arguments");
    let mut message = first.trim_start_matches("error: ").to_string();
    if let Some(values) = lines.find(|l| l.starts_with("[possible values")) {
        message = format!("{message} {values}");
    }
    message
}

/// One theory of one model, built once (the exact law solved once) and evaluated at
/// many points.
#[pyclass(frozen)]
struct Law {
    law: HostLaw,
    theory: Theory,
    warnings: Vec<String>,
}

#[pymethods]
impl Law {
    #[new]
    #[pyo3(signature = (a, b, c, f, r, eps, theory, tol=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        a: f64,
        b: f64,
        c: f64,
        f: f64,
        r: f64,
        eps: f64,
        theory: &str,
        tol: Option<f64>,
    ) -> PyResult<Self> {
        let theory = value_of::<Theory>("theory", theory)?;
        let params = vibro_core_params(a, b, c, f, r, eps)?;
        let law = detached(py, || HostLaw::new(&params, theory, tol, Needs::Bulk))?;
        let law = law.map_err(to_py)?;
        Ok(Law {
            warnings: vibro::density_warnings(&law),
            law,
            theory,
        })
    }

    /// The warnings `vibro pdf` gives for this model and theory.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// The density `kind` at `points` (`joint`: shape `(n, 2)`).
    fn pdf<'py>(
        &self,
        py: Python<'py>,
        kind: &str,
        points: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let kind = value_of::<PdfKind>("kind", kind)?;
        let view = points.as_array();
        let shape = view.shape().to_vec();
        let values: Vec<f64> = view.iter().copied().collect();
        let density = py
            .detach(|| vibro::law::evaluate(&self.law, kind, &values, "x"))
            .map_err(to_py)?;
        let out_shape = match kind {
            PdfKind::Joint => vec![shape.first().copied().unwrap_or(0)],
            _ => shape,
        };
        let array = numpy::ndarray::ArrayD::from_shape_vec(out_shape, density)
            .map_err(|e| VibroError::new_err(format!("density of the wrong shape: {e}")))?;
        Ok(array.into_pyarray(py))
    }

    /// The `params` object of the command line's JSON, as text.
    fn params_json(&self) -> String {
        self.law.params_json(self.theory).to_string()
    }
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

/// The model's parameters, validated (a `ValueError` naming the first one refused).
fn vibro_core_params(a: f64, b: f64, c: f64, f: f64, r: f64, eps: f64) -> PyResult<vibro::Params> {
    vibro::Params::new(a, b, c, f, r, eps).map_err(|e| to_py(CliError::from(e)))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("VibroError", m.py().get_type::<VibroError>())?;
    m.add("UnstableError", m.py().get_type::<UnstableError>())?;
    m.add("NotConvergedError", m.py().get_type::<NotConvergedError>())?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_class::<Law>()?;
    Ok(())
}
