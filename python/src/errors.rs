//! How polydem's errors reach Python: bad input as `ValueError` (with the CLI's message),
//! a failure while running as `RuntimeError`, a missing file as `FileNotFoundError`.

use polydem::cli::Failure;
use pyo3::PyErr;
use pyo3::exceptions::{PyRuntimeError, PyValueError};

/// The CLI's failure as a Python exception.
pub fn failure(f: Failure) -> PyErr {
    match f {
        Failure::Input(m) => PyValueError::new_err(m),
        Failure::Run(m) => PyRuntimeError::new_err(m),
    }
}

/// An error while running.
pub fn runtime(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// Bad input.
pub fn value(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}
