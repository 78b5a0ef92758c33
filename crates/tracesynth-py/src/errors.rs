//! How a failure crosses into Python: bad input as `ValueError` with the Rust error's
//! message, a panic (a bug) as `RuntimeError` naming it, so that no panic unwinds into the
//! interpreter.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::PyErr;
use pyo3::PyResult;
use std::fmt::Display;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Runs `f`, turning a panic into `RuntimeError` so that no panic reaches Python.
pub(crate) fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into());
        Err(PyRuntimeError::new_err(format!(
            "internal error in tracesynth (please report it): {what}"
        )))
    })
}

/// Runs `f`, which cannot fail but for a bug, under [`guard`].
pub(crate) fn guarded(f: impl FnOnce()) -> PyResult<()> {
    guard(|| {
        f();
        Ok(())
    })
}

/// Env `i` of a vector env's `envs`; a `ValueError` for an `i` past them.
pub(crate) fn env_at<E>(envs: &[E], i: usize) -> PyResult<&E> {
    envs.get(i).ok_or_else(|| no_env(i))
}

/// The error for an env index past a vector env's envs.
pub(crate) fn no_env(i: usize) -> PyErr {
    PyValueError::new_err(format!("no env {i}"))
}

/// A domain's error (bad input) as `ValueError` with its message.
pub(crate) fn value_error(e: impl Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}
