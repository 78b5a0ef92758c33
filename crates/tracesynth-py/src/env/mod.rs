//! The Karel envs' Rust cores from Python, and what every domain's env bindings share: a
//! single env's `reset` and `steps` (`single`), a vector env's buffers and the generic core
//! that steps it (`buffers`, `vector`).

pub(crate) mod buffers;
pub(crate) mod karel;
pub(crate) mod policy;
pub(crate) mod single;
pub(crate) mod vector;

use pyo3::prelude::*;

/// Adds the Karel env classes and the task functions to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<karel::PyEnvCore>()?;
    m.add_class::<karel::PyVecEnvCore>()?;
    m.add_class::<policy::PyPolicyCore>()?;
    m.add_function(wrap_pyfunction!(karel::py_task_json, m)?)?;
    m.add_function(wrap_pyfunction!(karel::py_task_names, m)?)?;
    Ok(())
}
