//! Between the core's types and Python's: errors, scenarios named either way, telemetry
//! arrays.

use std::path::Path;

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use tvc_core::diag::FileError;
use tvc_core::telemetry::{COLUMNS, Sample};

use tvc_core::ControllerKind;

use crate::{ConfigError, PyParams, PyScenario, TvcError, parse_scheme};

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
    let name: String = any.extract()?;
    Ok((tvc_core::Params::resolve(&name, None).map_err(config_error)?, name))
}

/// A controller by name; an unknown one is refused with `listed`, the ones the caller offers.
pub(crate) fn controller(name: &str, listed: &[ControllerKind]) -> PyResult<ControllerKind> {
    ControllerKind::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = listed.iter().map(|k| k.name()).collect();
        pyo3::exceptions::PyValueError::new_err(format!("controller `{name}`: one of {}", names.join(", ")))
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
    s.with_timing(duration, dt, scheme).map_err(|e| ConfigError::new_err(format!("{}: {}", e.field, e.message)))
}

/// A scenario given as a loaded `Scenario` or as a path.
pub(crate) fn scenario_from(any: &Bound<'_, PyAny>) -> PyResult<tvc_core::Scenario> {
    if let Ok(s) = any.cast::<PyScenario>() {
        return Ok(s.get().inner.clone());
    }
    let path: std::path::PathBuf = any
        .extract()
        .map_err(|_| pyo3::exceptions::PyTypeError::new_err("a scenario is a tvc.Scenario or the path of its file"))?;
    tvc_core::Scenario::load(Path::new(&path)).map_err(config_error)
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

    /// Let go of the rows after time `t`, s.
    pub(crate) fn truncate_after(&mut self, t: f64) {
        while self.len > 0 && self.flat[self.len - 1] > t {
            self.len -= 1;
        }
    }

    /// A (columns, rows) copy.
    pub(crate) fn to_array(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f64>>> {
        let mut flat = Vec::with_capacity(COLUMNS.len() * self.len);
        for c in 0..COLUMNS.len() {
            flat.extend_from_slice(&self.flat[c * self.cap..c * self.cap + self.len]);
        }
        Ok(PyArray1::from_vec(py, flat).reshape([COLUMNS.len(), self.len])?.unbind())
    }

    /// The (columns, rows) array, the buffer itself (a view of its first rows).
    pub(crate) fn into_array(self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let whole = PyArray1::from_vec(py, self.flat).reshape([COLUMNS.len(), self.cap])?;
        let rows = pyo3::types::PySlice::new(py, 0, self.len as isize, 1);
        let all = pyo3::types::PySlice::full(py);
        Ok(whole.into_any().get_item((all, rows))?.unbind())
    }
}
