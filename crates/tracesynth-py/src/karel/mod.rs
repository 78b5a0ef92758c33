//! The Karel language from Python: worlds, programs, and running a program on a world.

pub(crate) mod execution;
pub(crate) mod program;
pub(crate) mod world;

use pyo3::prelude::*;

/// Adds the Karel language's classes, functions and constants to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<world::PyWorld>()?;
    m.add_class::<program::PyProgram>()?;
    m.add_class::<execution::PyExecution>()?;
    m.add_function(wrap_pyfunction!(program::py_parse, m)?)?;
    m.add_function(wrap_pyfunction!(execution::py_run, m)?)?;
    m.add_function(wrap_pyfunction!(execution::py_snapshot_bytes, m)?)?;
    m.add("MAX_TRACE_BYTES", tracesynth_karel::MAX_TRACE_BYTES)?;
    m.add_function(wrap_pyfunction!(program::py_random_program, m)?)?;
    Ok(())
}
