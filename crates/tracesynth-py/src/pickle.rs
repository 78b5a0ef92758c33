//! Pickling: every class of the extension pickles through its JSON or text form, rebuilt by
//! a static method of its class (`from_json`, `_from_json`, `_from_parts`).

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// What `__reduce__` returns so that pickle rebuilds an object of class `T` by calling
/// `T.<method>(*args)`.
pub(crate) fn reduce_to<'py, T: pyo3::PyTypeInfo>(
    py: Python<'py>,
    method: &str,
    args: impl IntoPyObject<'py, Target = PyTuple, Output = Bound<'py, PyTuple>>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
    let args = args.into_pyobject(py).map_err(Into::into)?;
    Ok((py.get_type::<T>().getattr(method)?, args))
}

/// The problem of a pickled problem, which is written as a one-problem dataset.
pub(crate) fn only_problem<T>(mut problems: Vec<T>) -> PyResult<T> {
    match (problems.pop(), problems.is_empty()) {
        (Some(problem), true) => Ok(problem),
        _ => Err(PyValueError::new_err(
            "a pickled problem is a one-problem dataset",
        )),
    }
}

/// A value's JSON, for pickling.
pub(crate) fn to_json(value: &impl serde::Serialize) -> PyResult<String> {
    serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// A value from the JSON `to_json` wrote, for unpickling.
pub(crate) fn from_json<T: serde::de::DeserializeOwned>(text: &str, what: &str) -> PyResult<T> {
    serde_json::from_str(text).map_err(|e| PyValueError::new_err(format!("invalid {what}: {e}")))
}

/// A value as the Python object its JSON reads as (dicts, lists, numbers, `None`).
pub(crate) fn to_python(py: Python<'_>, value: &impl serde::Serialize) -> PyResult<Py<PyAny>> {
    let json = serde_json::to_string(value).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (json,))?.unbind())
}
