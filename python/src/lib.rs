//! # tvc._tvc: the engine for Python
//!
//! The native half of the `tvc` package (`python/tvc` is the pure-Python half, which turns
//! the arrays handed out here into dictionaries, record arrays and DataFrames). Nothing is
//! computed here that the core does not compute for the consoles: a session is the core's
//! `Session`, a run is the engine stepped exactly as `tvc run` steps it, so the arrays are
//! the CSV's numbers without the text in between.
//!
//! Long runs release the interpreter lock and look for a pending signal (Ctrl-C) between
//! slices of simulated time; a slice changes no step. Errors become the package's
//! exceptions with the core's file/line/field message; a panic becomes pyo3's
//! `PanicException`, never an abort.

mod analysis;
mod convert;
mod session;
mod studies;

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use pyo3::prelude::*;
use tvc_core::{Engine, Halt, Scheme, telemetry};

use crate::convert::{config_error, scenario_from, tvc_error};

pyo3::create_exception!(tvc, TvcError, pyo3::exceptions::PyException, "Every error the engine raises.");
pyo3::create_exception!(
    tvc,
    ConfigError,
    TvcError,
    "A parameter, scenario or plan file (or name) that is invalid: `file`, `line` and `field` say where."
);
pyo3::create_exception!(
    tvc,
    ArgumentError,
    TvcError,
    "An argument of a call that is of the wrong kind or out of range: the message starts with its name."
);
pyo3::create_exception!(tvc, CommandRefused, TvcError, "A command the session refused; the message says why.");
pyo3::create_exception!(
    tvc,
    EngineHalted,
    TvcError,
    "The engine stopped: a state diverged or left what the physics allows (the message says which)."
);

/// Simulated time stepped between two looks at Python's signals, s (about a millisecond of
/// wall time): Ctrl-C stops a run within that, at a whole step.
pub(crate) const SLICE: f64 = 1.0;

/// Names of the embedded configurations.
#[pyfunction]
fn configs() -> Vec<&'static str> {
    tvc_core::params::EMBEDDED.iter().map(|(n, _)| *n).collect()
}

/// The telemetry columns, in the CSV's order.
#[pyfunction]
fn columns() -> Vec<&'static str> {
    telemetry::COLUMNS.to_vec()
}

/// A configuration of the TVC system: an embedded one by name, or a parameter file.
#[pyclass(name = "Params", module = "tvc", frozen)]
pub(crate) struct PyParams {
    pub(crate) inner: tvc_core::Params,
    pub(crate) source: String,
}

#[pymethods]
impl PyParams {
    /// Load an embedded configuration (`flight`, `pqm1`, `pqm1-prime`) or a TOML file.
    #[staticmethod]
    fn load(name_or_path: &str) -> PyResult<Self> {
        let inner = tvc_core::Params::resolve(name_or_path, None).map_err(config_error)?;
        Ok(Self { inner, source: name_or_path.to_string() })
    }

    /// The configuration's own name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// As it was named when loaded.
    #[getter]
    fn source(&self) -> &str {
        &self.source
    }

    /// Every parameter as JSON text (the package's `to_dict` reads it).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner).map_err(|e| tvc_error(e.to_string()))
    }

    fn __repr__(&self) -> String {
        format!("Params({:?})", self.source)
    }
}

/// A scenario file: configuration, timing and events.
#[pyclass(name = "Scenario", module = "tvc", frozen)]
#[derive(Clone)]
pub(crate) struct PyScenario {
    pub(crate) inner: tvc_core::Scenario,
    pub(crate) path: String,
}

#[pymethods]
impl PyScenario {
    /// Load and validate a scenario file.
    #[staticmethod]
    fn load(path: &str) -> PyResult<Self> {
        let inner = tvc_core::Scenario::load(Path::new(path)).map_err(config_error)?;
        Ok(Self { inner, path: path.to_string() })
    }

    /// The same scenario with another duration (s), step (s) or integration scheme, under the
    /// rules of `tvc run --duration --dt --scheme`.
    #[pyo3(signature = (duration=None, dt=None, scheme=None))]
    fn with_timing(&self, duration: Option<f64>, dt: Option<f64>, scheme: Option<&str>) -> PyResult<Self> {
        Ok(Self { inner: convert::timed(&self.inner, duration, dt, scheme)?, path: self.path.clone() })
    }

    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }
    #[getter]
    fn description(&self) -> &str {
        &self.inner.description
    }
    #[getter]
    fn path(&self) -> &str {
        &self.path
    }
    /// The configuration as the file names it.
    #[getter]
    fn config(&self) -> &str {
        &self.inner.params_source
    }
    /// The controller at the start.
    #[getter]
    fn controller(&self) -> &'static str {
        self.inner.controller.name()
    }
    /// Simulated duration, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration
    }
    /// Integration step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt
    }
    #[getter]
    fn scheme(&self) -> String {
        self.inner.scheme.to_string()
    }
    /// Logging interval (one telemetry row each), s.
    #[getter]
    fn log_interval(&self) -> f64 {
        self.inner.log_interval
    }
    /// Whether it is a lesson.
    #[getter]
    fn is_lesson(&self) -> bool {
        self.inner.lesson.is_some()
    }
    /// The scheduled events as (time s, event).
    #[getter]
    fn events(&self) -> Vec<(f64, String)> {
        self.inner.events.iter().map(|(t, e)| (*t, e.to_string())).collect()
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?}, {:.3} s)", self.inner.name, self.inner.duration)
    }
}

pub(crate) fn parse_scheme(name: &str) -> PyResult<Scheme> {
    Scheme::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = Scheme::ALL.iter().map(|s| s.name()).collect();
        convert::argument_error("scheme", format!("`{name}` is not one of {}", names.join(", ")))
    })
}

/// What a headless run hands back: columns × rows, the event log, the alarms that rose, and
/// the halt if the engine stopped early.
type RunResult = (Py<PyAny>, Vec<(f64, String)>, Vec<(f64, String)>, Option<String>);

/// Run a scenario to its end as `tvc run` does (same engine, same steps, the same rows as
/// its CSV) and return the telemetry as a (columns, rows) array.
#[pyfunction]
#[pyo3(signature = (scenario, duration=None, dt=None, scheme=None))]
fn run(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    duration: Option<f64>,
    dt: Option<f64>,
    scheme: Option<&str>,
) -> PyResult<RunResult> {
    let mut s = scenario_from(scenario)?;
    if duration.is_some() || dt.is_some() || scheme.is_some() {
        s = convert::timed(&s, duration, dt, scheme)?;
    }
    // The ring holds two slices' rows: they are taken after each slice.
    let mut engine = s.engine_keeping((2.0 * SLICE / s.log_interval).ceil() as usize + 16);
    // One row per logging interval from t = 0 to the end, both included.
    let mut rows = convert::Columns::with_capacity((s.duration / s.log_interval).round() as usize + 2);
    let mut seen = 0;
    let end = s.duration;
    let halt = loop {
        // Stepped as `tvc run` steps it: slices to the end, then the state there logged.
        let done = engine.time() >= end - 0.5 * engine.dt();
        let r = py.detach(|| {
            let r = if done {
                engine.run_until(end).map(|()| engine.log_final_sample())
            } else {
                engine.run_until((engine.time() + SLICE).min(end))
            };
            take_rows(&engine, &mut rows, &mut seen);
            r
        });
        match r {
            Err(h) => break Some(h),
            Ok(()) if done => break None,
            Ok(()) => py.check_signals()?,
        }
    };
    let array = rows.into_array(py)?;
    Ok((array, events(&engine), risings(&engine), halt.as_ref().map(Halt::to_string)))
}

/// Run `work` on a thread of its own while this one, holding the interpreter lock between
/// naps, looks for Ctrl-C; on a signal `work` is told to stop (through the flag it is
/// handed), is waited for, and the signal's exception is raised.
pub(crate) fn interruptible<T: Send>(py: Python<'_>, work: impl FnOnce(&AtomicBool) -> T + Send) -> PyResult<T> {
    let cancel = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let worker = scope.spawn(|| work(&cancel));
        while !worker.is_finished() {
            py.detach(|| std::thread::sleep(std::time::Duration::from_millis(20)));
            if let Err(e) = py.check_signals() {
                cancel.store(true, Ordering::Relaxed);
                let _ = py.detach(|| worker.join());
                return Err(e);
            }
        }
        worker.join().map_err(|_| pyo3::exceptions::PyRuntimeError::new_err("the engine's thread panicked"))
    })
}

/// The rows the engine logged since `seen` (its ring holds two minutes; a slice is one
/// second), into a run's columns or a session's ring.
pub(crate) fn take_rows(engine: &Engine, rows: &mut impl convert::TakesRows, seen: &mut u64) {
    let ring = engine.telemetry();
    for s in ring.since(*seen) {
        rows.push(s);
    }
    *seen = ring.total();
}

/// The event log as (time, line).
pub(crate) fn events(engine: &Engine) -> Vec<(f64, String)> {
    engine.event_log().iter().cloned().collect()
}

/// Every alarm that rose, as (time raised, alarm).
pub(crate) fn risings(engine: &Engine) -> Vec<(f64, String)> {
    engine.alarms().history().iter().map(|r| (r.raised, r.kind.to_string())).collect()
}

/// The native module; `tvc/__init__.py` re-exports it.
#[pymodule]
fn _tvc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("TvcError", py.get_type::<TvcError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("ArgumentError", py.get_type::<ArgumentError>())?;
    m.add("CommandRefused", py.get_type::<CommandRefused>())?;
    m.add("EngineHalted", py.get_type::<EngineHalted>())?;
    m.add("DEFAULT_DT", tvc_core::DEFAULT_DT)?;
    m.add_function(wrap_pyfunction!(configs, m)?)?;
    m.add_function(wrap_pyfunction!(columns, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::analyze, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::dispersion, m)?)?;
    m.add_function(wrap_pyfunction!(studies::campaign_columns, m)?)?;
    m.add_function(wrap_pyfunction!(studies::campaign_size, m)?)?;
    m.add_function(wrap_pyfunction!(studies::campaign_run, m)?)?;
    m.add_function(wrap_pyfunction!(studies::campaign_case, m)?)?;
    m.add_function(wrap_pyfunction!(studies::sweep_cases, m)?)?;
    m.add_function(wrap_pyfunction!(studies::sweep_case, m)?)?;
    m.add_function(wrap_pyfunction!(studies::sweep_table, m)?)?;
    m.add_function(wrap_pyfunction!(studies::sweep_run, m)?)?;
    m.add_class::<PyParams>()?;
    m.add_class::<PyScenario>()?;
    m.add_class::<session::PySession>()?;
    m.add_class::<session::PySnapshot>()?;
    Ok(())
}
