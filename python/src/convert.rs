//! Between the core's types and Python's: errors, scenarios named either way, telemetry
//! arrays.

use std::path::Path;

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use tvc_core::diag::FileError;
use tvc_core::telemetry::{COLUMNS, Sample};

use crate::{ConfigError, PyScenario, TvcError};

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

/// Rows as a (columns, rows) array: each column's values contiguous, so the package hands
/// out each column as a plain one-dimensional view.
pub(crate) fn columns(py: Python<'_>, rows: &[Sample]) -> PyResult<Py<PyArray2<f64>>> {
    let n = rows.len();
    let mut flat = vec![0.0; COLUMNS.len() * n];
    for (i, s) in rows.iter().enumerate() {
        for (c, v) in s.values().into_iter().enumerate() {
            flat[c * n + i] = v;
        }
    }
    Ok(PyArray1::from_vec(py, flat).reshape([COLUMNS.len(), n])?.unbind())
}
