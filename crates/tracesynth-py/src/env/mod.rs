//! The Karel envs' Rust cores from Python, and what every domain's vector env binding shares
//! (the buffers it writes, the generic core that steps it).

pub(crate) mod buffers;
pub(crate) mod karel;
pub(crate) mod policy;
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
