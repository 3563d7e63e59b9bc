//! Rust errors as Python exceptions.

use pyo3::PyErr;
use pyo3::exceptions::PyValueError;

/// A `ValueError` carrying the Rust error's message (which names the field and what
/// is allowed).
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A `ValueError` for a bad argument `field`: `"<field>: <reason>"`.
pub fn arg_error(field: &str, reason: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{field}: {reason}"))
}
