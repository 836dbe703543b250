//! Between the core's types and Python's: errors, scenarios named either way, telemetry
//! arrays.

use std::path::Path;

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use tvc_core::diag::FileError;
use tvc_core::telemetry::{COLUMNS, Sample};

use tvc_core::ControllerKind;

use crate::{ArgumentError, ConfigError, PyParams, PyScenario, TvcError, parse_scheme};

/// A file error as `ConfigError`, its message the core's (`file:line: field `x`: why`) and
/// its parts as attributes.
pub(crate) fn config_error(e: FileError) -> PyErr {
    let err = ConfigError::new_err(e.to_string());
    Python::attach(|py| {
        let v = err.value(py);
        // Attributes on a fresh exception object cannot fail but for memory; the message
        // carries the same facts.
        let _ = v.setattr("file", e.file.display().to_string());
        let _ = v.setattr("line", e.line);
        let _ = v.setattr("field", e.field.clone());
    });
    err
}

/// An argument of the wrong kind or out of range, the message led by its name.
pub(crate) fn argument_error(argument: &str, why: impl std::fmt::Display) -> PyErr {
    ArgumentError::new_err(format!("{argument}: {why}"))
}

/// An argument as a `T`, or an [`ArgumentError`] naming it and what it must be.
pub(crate) fn extract<'py, T: pyo3::conversion::FromPyObjectOwned<'py>>(
    any: &Bound<'py, PyAny>,
    argument: &str,
    must_be: &str,
) -> PyResult<T> {
    any.extract::<T>().map_err(|_| {
        let kind = any.get_type().name().map_or_else(|_| "?".to_string(), |n| n.to_string());
        argument_error(argument, format!("must be {must_be}, not {kind}"))
    })
}

/// Any other failure of the engine's side.
pub(crate) fn tvc_error(message: impl Into<String>) -> PyErr {
    TvcError::new_err(message.into())
}

/// A configuration given as a loaded `Params`, a name or a path (none: flight), with how it
/// was named.
pub(crate) fn params_from(any: Option<&Bound<'_, PyAny>>) -> PyResult<(tvc_core::Params, String)> {
    let Some(any) = any else {
        return Ok((tvc_core::Params::embedded("flight").map_err(config_error)?, "flight".into()));
    };
    if let Ok(p) = any.cast::<PyParams>() {
        return Ok((p.get().inner.clone(), p.get().source.clone()));
    }
    let name: String = extract(any, "config", "a configuration's name, a parameter file's path or a tvc.Params")?;
    Ok((tvc_core::Params::resolve(&name, None).map_err(config_error)?, name))
}

/// A controller by name; an unknown one (or one the caller does not offer) is refused with
/// `listed`, the ones it offers.
pub(crate) fn controller(name: &str, listed: &[ControllerKind]) -> PyResult<ControllerKind> {
    ControllerKind::from_name(name).filter(|k| listed.contains(k)).ok_or_else(|| {
        let names: Vec<&str> = listed.iter().map(|k| k.name()).collect();
        argument_error("controller", format!("`{name}` is not one of {}", names.join(", ")))
    })
}

/// A supply by name.
pub(crate) fn supply(name: &str) -> PyResult<tvc_core::SupplyKind> {
    tvc_core::SupplyKind::ALL.into_iter().find(|k| k.name() == name).ok_or_else(|| {
        let names: Vec<&str> = tvc_core::SupplyKind::ALL.iter().map(|k| k.name()).collect();
        argument_error("supply", format!("`{name}` is not one of {}", names.join(", ")))
    })
}

/// The scenario with the timing of `tvc run --duration --dt --scheme`, the error naming the
/// option.
pub(crate) fn timed(
    s: &tvc_core::Scenario,
    duration: Option<f64>,
    dt: Option<f64>,
    scheme: Option<&str>,
) -> PyResult<tvc_core::Scenario> {
    let scheme = scheme.map(parse_scheme).transpose()?;
    // The options' rule (`tvc run --duration --dt`), the argument named as Python names it.
    s.with_timing(duration, dt, scheme).map_err(|e| {
        let argument = if e.field == "--duration" { "duration" } else { "dt" };
        argument_error(argument, e.message)
    })
}

/// A scenario given as a loaded `Scenario` or as a path.
pub(crate) fn scenario_from(any: &Bound<'_, PyAny>) -> PyResult<tvc_core::Scenario> {
    if let Ok(s) = any.cast::<PyScenario>() {
        return Ok(s.get().inner.clone());
    }
    let path: std::path::PathBuf = extract(any, "scenario", "a tvc.Scenario or the path of its file")?;
    tvc_core::Scenario::load(Path::new(&path)).map_err(config_error)
}

/// Where telemetry rows are kept as they are taken from the engine.
pub(crate) trait TakesRows {
    /// Keep one more row.
    fn push(&mut self, s: &Sample);
}

impl TakesRows for Columns {
    fn push(&mut self, s: &Sample) {
        Columns::push(self, s);
    }
}

impl TakesRows for Ring {
    fn push(&mut self, s: &Sample) {
        Ring::push(self, s);
    }
}

/// Telemetry rows kept as columns, each contiguous: what the arrays are made of, written
/// once as the engine logs (a run's length is known, so its buffer is allocated once and
/// handed to NumPy without a copy).
pub(crate) struct Columns {
    flat: Vec<f64>,
    cap: usize,
    len: usize,
}

impl Columns {
    /// Room for `rows` rows (more grow the buffer).
    pub(crate) fn with_capacity(rows: usize) -> Self {
        let cap = rows.max(16);
        Self { flat: vec![0.0; COLUMNS.len() * cap], cap, len: 0 }
    }

    pub(crate) fn push(&mut self, s: &Sample) {
        if self.len == self.cap {
            self.grow(2 * self.cap);
        }
        for (c, v) in s.values().into_iter().enumerate() {
            self.flat[c * self.cap + self.len] = v;
        }
        self.len += 1;
    }

    fn grow(&mut self, cap: usize) {
        let mut flat = vec![0.0; COLUMNS.len() * cap];
        for c in 0..COLUMNS.len() {
            flat[c * cap..c * cap + self.len].copy_from_slice(&self.flat[c * self.cap..c * self.cap + self.len]);
        }
        (self.flat, self.cap) = (flat, cap);
    }

    /// The (columns, rows) array, the buffer itself (a view of its first rows).
    pub(crate) fn into_array(self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let whole = PyArray1::from_vec(py, self.flat).reshape([COLUMNS.len(), self.cap])?;
        let rows = pyo3::types::PySlice::new(py, 0, self.len as isize, 1);
        let all = pyo3::types::PySlice::full(py);
        Ok(whole.into_any().get_item((all, rows))?.unbind())
    }
}

/// A session's telemetry: the newest `bound` rows as a ring of columns (every row when
/// unbounded), and how many were logged since the last [`Ring::take_new`].
pub(crate) struct Ring {
    /// Column `c`'s slot `i` at `c·cap + i`.
    flat: Vec<f64>,
    cap: usize,
    bound: Option<usize>,
    /// The oldest row's slot.
    start: usize,
    len: usize,
    /// Rows pushed, less those let go after a jump back.
    pushed: u64,
    /// `pushed` at the last [`Ring::take_new`].
    taken: u64,
}

impl Ring {
    /// Keeping the newest `bound` rows (`None`: all).
    pub(crate) fn new(bound: Option<usize>) -> Self {
        let cap = bound.map_or(1 << 14, |b| b.min(1 << 14)).max(1);
        Self { flat: vec![0.0; COLUMNS.len() * cap], cap, bound, start: 0, len: 0, pushed: 0, taken: 0 }
    }

    /// Rows kept now.
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// The most it keeps.
    pub(crate) fn capacity(&self) -> Option<usize> {
        self.bound
    }

    fn slot(&self, i: usize) -> usize {
        (self.start + i) % self.cap
    }

    pub(crate) fn push(&mut self, s: &Sample) {
        if self.len == self.cap {
            match self.bound {
                // Full: the oldest row's slot takes the new one.
                Some(b) if self.cap >= b => {
                    self.start = (self.start + 1) % self.cap;
                    self.len -= 1;
                }
                // Not yet at the bound, so never wrapped: grow in place of the columns.
                _ => {
                    let cap = self.bound.map_or(2 * self.cap, |b| (2 * self.cap).min(b));
                    let mut flat = vec![0.0; COLUMNS.len() * cap];
                    for c in 0..COLUMNS.len() {
                        flat[c * cap..c * cap + self.len]
                            .copy_from_slice(&self.flat[c * self.cap..c * self.cap + self.len]);
                    }
                    (self.flat, self.cap) = (flat, cap);
                }
            }
        }
        let at = self.slot(self.len);
        for (c, v) in s.values().into_iter().enumerate() {
            self.flat[c * self.cap + at] = v;
        }
        self.len += 1;
        self.pushed += 1;
    }

    /// Let go of the rows after time `t`, s.
    pub(crate) fn truncate_after(&mut self, t: f64) {
        while self.len > 0 && self.flat[self.slot(self.len - 1)] > t {
            self.len -= 1;
            self.pushed -= 1;
        }
        self.taken = self.taken.min(self.pushed);
    }

    /// The newest `n` rows as a (columns, rows) copy.
    fn newest(&self, py: Python<'_>, n: usize) -> PyResult<Py<PyArray2<f64>>> {
        let mut flat = Vec::with_capacity(COLUMNS.len() * n);
        let first = self.len - n;
        for c in 0..COLUMNS.len() {
            let column = &self.flat[c * self.cap..(c + 1) * self.cap];
            let (a, b) = (self.slot(first), self.slot(first) + n);
            if b <= self.cap {
                flat.extend_from_slice(&column[a..b]);
            } else {
                flat.extend_from_slice(&column[a..]);
                flat.extend_from_slice(&column[..b - self.cap]);
            }
        }
        Ok(PyArray1::from_vec(py, flat).reshape([COLUMNS.len(), n])?.unbind())
    }

    /// Every row kept, as a (columns, rows) copy.
    pub(crate) fn to_array(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f64>>> {
        self.newest(py, self.len)
    }

    /// The rows logged since the last call that are still kept.
    pub(crate) fn take_new(&mut self, py: Python<'_>) -> PyResult<Py<PyArray2<f64>>> {
        let n = usize::try_from(self.pushed - self.taken).unwrap_or(usize::MAX).min(self.len);
        let out = self.newest(py, n)?;
        self.taken = self.pushed;
        Ok(out)
    }
}
