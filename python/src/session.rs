//! `tvc.Session`: the core's operator session, driven by a script with the consoles'
//! command language, keeping the last `keep` seconds of telemetry at full resolution (a
//! ring: a session of hours costs what its last minutes do).

use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tvc_core::pacing::WallClock;
use tvc_core::{ControllerKind, Effect, EngineConfig, Kept, Session};

use crate::convert::{Ring, argument_error, params_from, scenario_from, tvc_error};
use crate::{CommandRefused, EngineHalted, SLICE, events, parse_scheme, risings, take_rows};

/// The monotonic clock a `record` command bounds its flush with (the core reads none).
struct Monotonic(Instant);

impl WallClock for Monotonic {
    fn now(&self) -> f64 {
        self.0.elapsed().as_secs_f64()
    }
}

/// The session and the telemetry rows it logged, the newest `keep` seconds of them, in time
/// order (after a restore or a reset, the rows past the new time are let go, as the
/// consoles' charts let them go).
struct Inner {
    session: Session,
    rows: Ring,
    seen: u64,
}

/// Telemetry a session keeps unless told, s of simulated time (the engine's own ring holds
/// two minutes): 120,000 rows at the 1 ms logging interval, 32 MB.
const KEEP: f64 = 120.0;

impl Inner {
    fn new(mut session: Session, keep: Option<f64>) -> PyResult<Self> {
        let rows = match keep {
            None => None,
            Some(k) if k.is_finite() && k > 0.0 && k <= tvc_core::command_rule::MAX_DURATION => {
                Some(((k / session.engine().log_interval()).ceil() as usize).max(1))
            }
            Some(k) => {
                return Err(argument_error(
                    "keep",
                    format!(
                        "{k} s: the seconds of telemetry kept lie in (0, {}] (None keeps all)",
                        tvc_core::command_rule::MAX_DURATION
                    ),
                ));
            }
        };
        session.set_wall_clock(Arc::new(Monotonic(Instant::now())));
        let mut inner = Self { session, rows: Ring::new(rows), seen: 0 };
        inner.take();
        Ok(inner)
    }

    fn take(&mut self) {
        take_rows(self.session.engine(), &mut self.rows, &mut self.seen);
    }

    /// After time jumped: keep the rows up to what the engine's ring still holds.
    fn resync(&mut self) {
        let ring = self.session.engine().telemetry();
        let last = ring.latest().map_or(f64::NEG_INFINITY, |s| s.t_s);
        self.rows.truncate_after(last);
        self.seen = ring.total();
    }
}

/// An operator session on a configuration, as a console opens it.
///
/// ``Session(config="flight", controller=None, supply=None, dt=None, scheme=None,
/// keep=120.0)``: the controller defaults to the configuration's own (the ILCU on the PQM-1
/// stand, the FLCU elsewhere), the supply to its flight units; the newest ``keep`` seconds
/// of telemetry are kept (``None``: all).
#[pyclass(name = "Session", module = "tvc")]
pub(crate) struct PySession {
    inner: Mutex<Inner>,
}

/// A kept state of a session, to return to with `Session.restore`.
#[pyclass(name = "Snapshot", module = "tvc", frozen)]
pub(crate) struct PySnapshot {
    kept: Mutex<Kept>,
    time: f64,
}

#[pymethods]
impl PySnapshot {
    /// Simulated time it was taken at, s.
    #[getter]
    fn time(&self) -> f64 {
        self.time
    }

    fn __repr__(&self) -> String {
        format!("Snapshot(t={:.4})", self.time)
    }
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A poisoned lock means a panic mid-step, which pyo3 raised already; the state is the
    // last whole step's.
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

#[pymethods]
impl PySession {
    #[new]
    #[pyo3(signature = (config=None, controller=None, supply=None, dt=None, scheme=None, keep=Some(KEEP)))]
    fn new(
        config: Option<&Bound<'_, PyAny>>,
        controller: Option<&str>,
        supply: Option<&str>,
        dt: Option<f64>,
        scheme: Option<&str>,
        keep: Option<f64>,
    ) -> PyResult<Self> {
        let (params, source) = params_from(config)?;
        let kind = match controller {
            None => params.lcu.default_controller,
            Some(name) => crate::convert::controller(name, &ControllerKind::ALL)?,
        };
        let scheme = scheme.map(parse_scheme).transpose()?.unwrap_or_default();
        // The rule of a scenario's `dt` and of `tvc run --dt`: what this session saves, `tvc
        // run` runs.
        let step = dt.unwrap_or(tvc_core::DEFAULT_DT);
        let log = tvc_core::DEFAULT_LOG_INTERVAL;
        tvc_core::check_timing(step, step, scheme, log, false, &[kind], params.flp.sample_time).map_err(|e| {
            argument_error(if e.field == "dt" { "dt" } else { "dt (against the 1 ms logging interval)" }, e.message)
        })?;
        let mut cfg = EngineConfig::new(params).controller(kind).scheme(scheme).dt(step);
        if let Some(name) = supply {
            cfg = cfg.supply(crate::convert::supply(name)?);
        }
        let mut session = Session::new(cfg);
        session.set_params_source(&source);
        Ok(Self { inner: Mutex::new(Inner::new(session, keep)?) })
    }

    /// A session running a scenario's events (a lesson with its model answer unless
    /// ``answer=False``, as the consoles' ``--answer``).
    #[staticmethod]
    #[pyo3(signature = (scenario, answer=true, keep=Some(KEEP)))]
    fn from_scenario(scenario: &Bound<'_, PyAny>, answer: bool, keep: Option<f64>) -> PyResult<Self> {
        let s = scenario_from(scenario)?;
        let s = if answer { s } else { s.for_trainee() };
        Ok(Self { inner: Mutex::new(Inner::new(Session::from_scenario(&s), keep)?) })
    }

    /// Carry out one line of the consoles' command language (``step pitch 1``, ``pump a
    /// fail``, ``controller ilcu``); returns the confirmation, raises ``CommandRefused`` with
    /// the reason.
    fn execute(&self, line: &str) -> PyResult<String> {
        let mut g = lock(&self.inner);
        let out = g.session.run_line(line).map_err(|e| CommandRefused::new_err(e.to_string()))?;
        if out.effect == Effect::Jump {
            g.resync();
        } else {
            g.take();
        }
        Ok(out.message)
    }

    /// Run `seconds` of simulated time as fast as the machine goes, without the interpreter
    /// lock; Ctrl-C stops it within a second of simulated time, at a whole step.
    fn run(&self, py: Python<'_>, seconds: f64) -> PyResult<()> {
        if !(seconds.is_finite() && (0.0..=tvc_core::command_rule::MAX_DURATION).contains(&seconds)) {
            return Err(argument_error(
                "seconds",
                format!("{seconds}: a time from 0 to {} s", tvc_core::command_rule::MAX_DURATION),
            ));
        }
        let end = lock(&self.inner).session.engine().time() + seconds;
        loop {
            let r = py.detach(|| {
                let mut g = lock(&self.inner);
                let dt = g.session.engine().dt();
                if g.session.engine().time() >= end - 0.5 * dt {
                    return Ok(true);
                }
                let until = (g.session.engine().time() + SLICE).min(end);
                let r = g.session.run_headless(until);
                g.take();
                r.map(|()| false)
            });
            match r {
                Ok(true) => return Ok(()),
                Ok(false) => py.check_signals()?,
                Err(h) => return Err(EngineHalted::new_err(h.to_string())),
            }
        }
    }

    /// Keep the whole state now, to come back to with ``restore``.
    fn snapshot(&self) -> PySnapshot {
        let g = lock(&self.inner);
        PySnapshot { kept: Mutex::new(g.session.kept()), time: g.session.engine().time() }
    }

    /// Return exactly to a snapshot of a session of this configuration, step and scheme;
    /// the telemetry after it is let go.
    fn restore(&self, snap: &PySnapshot) -> PyResult<()> {
        let mut g = lock(&self.inner);
        let kept = lock(&snap.kept);
        g.session.restore_kept(&kept).map_err(|why| argument_error("snapshot", why))?;
        g.resync();
        Ok(())
    }

    /// The rows kept as a (columns, rows) array: all of them, or (`new`) those logged since
    /// the last call with `new` that are still kept.
    #[pyo3(signature = (new=false))]
    fn telemetry_array(&self, py: Python<'_>, new: bool) -> PyResult<Py<PyArray2<f64>>> {
        let mut g = lock(&self.inner);
        if new { g.rows.take_new(py) } else { g.rows.to_array(py) }
    }

    /// Rows kept now, and the most it keeps (`None`: all).
    #[getter]
    fn kept_rows(&self) -> (usize, Option<usize>) {
        let g = lock(&self.inner);
        (g.rows.len(), g.rows.capacity())
    }

    /// Simulated time, s.
    #[getter]
    fn time(&self) -> f64 {
        lock(&self.inner).session.engine().time()
    }

    /// Integration step, s.
    #[getter]
    fn dt(&self) -> f64 {
        lock(&self.inner).session.engine().dt()
    }

    /// The loop closure unit in force.
    #[getter]
    fn controller(&self) -> &'static str {
        lock(&self.inner).session.engine().controller_kind().name()
    }

    /// The supply in force, in words.
    #[getter]
    fn supply(&self) -> String {
        lock(&self.inner).session.engine().supply().describe()
    }

    /// The configuration's name.
    #[getter]
    fn config(&self) -> String {
        lock(&self.inner).session.engine().params().name.clone()
    }

    /// The halt, if the engine stopped.
    #[getter]
    fn halt(&self) -> Option<String> {
        lock(&self.inner).session.engine().halt().map(ToString::to_string)
    }

    /// The alarms now: one dict each (``kind``, ``raised``, ``active``, ``acknowledged``).
    #[getter]
    fn alarms<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let g = lock(&self.inner);
        g.session
            .engine()
            .alarms()
            .list()
            .iter()
            .map(|a| {
                let d = PyDict::new(py);
                d.set_item("kind", a.kind.to_string())?;
                d.set_item("raised", a.raised)?;
                d.set_item("active", a.active)?;
                d.set_item("acknowledged", a.acknowledged)?;
                Ok(d)
            })
            .collect()
    }

    /// Every alarm that rose, as (time s, alarm), oldest first.
    #[getter]
    fn alarm_history(&self) -> Vec<(f64, String)> {
        risings(lock(&self.inner).session.engine())
    }

    /// The event log as (time s, line), oldest first.
    #[getter]
    fn events(&self) -> Vec<(f64, String)> {
        events(lock(&self.inner).session.engine())
    }

    /// The console's message line, oldest first (confirmations and refusals).
    #[getter]
    fn messages(&self) -> Vec<String> {
        lock(&self.inner).session.messages().iter().cloned().collect()
    }

    /// Save the session so far as a scenario file that ``tvc run`` replays bit for bit.
    fn save(&self, path: std::path::PathBuf) -> PyResult<()> {
        lock(&self.inner).session.save_scenario(&path).map_err(|e| tvc_error(format!("{}: {e}", path.display())))
    }

    fn __repr__(&self) -> String {
        let g = lock(&self.inner);
        let e = g.session.engine();
        format!("Session({}, {}, t={:.4} s)", e.params().name, e.controller_kind().name(), e.time())
    }
}
