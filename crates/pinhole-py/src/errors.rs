//! The exceptions the bindings raise: `PinholeError` with the library's
//! message for a `pinhole::Error` (`err`), and for the bindings' own
//! checks of argument values (`value_error`).

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

pyo3::create_exception!(
    _pinhole,
    PinholeError,
    PyValueError,
    "An error of the pinhole library (bad input, impossible camera or setting), with the library's message."
);

/// The library's error as a Python exception.
pub(crate) fn err(e: pinhole::Error) -> PyErr {
    PinholeError::new_err(e.to_string())
}

pub(crate) fn value_error(msg: impl Into<String>) -> PyErr {
    PinholeError::new_err(msg.into())
}
