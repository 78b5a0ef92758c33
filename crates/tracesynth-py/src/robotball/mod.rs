//! The robot-and-ball domain from Python: grid states, grid programs and their search, the
//! grid env, and the continuous world (`RobotBall-v0`) with the driver that runs a grid
//! program in it. Every `tracesynth_robotball` path the binding uses is in these files.

pub(crate) mod continuous;
pub(crate) mod driver;
pub(crate) mod grid_env;
pub(crate) mod program;
pub(crate) mod state;

use pyo3::prelude::*;

/// Adds the robot-and-ball classes and functions to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<grid_env::PyGridEnvCore>()?;
    m.add_class::<grid_env::PyGridVecEnvCore>()?;
    m.add_class::<continuous::PyContinuousEnvCore>()?;
    m.add_class::<continuous::PyContinuousVecEnvCore>()?;
    m.add_function(wrap_pyfunction!(program::py_grid_program_actions, m)?)?;
    m.add_function(wrap_pyfunction!(driver::py_abstract_trace, m)?)?;
    m.add_function(wrap_pyfunction!(program::py_grid_synthesize, m)?)?;
    m.add_function(wrap_pyfunction!(program::py_grid_execute, m)?)?;
    m.add_class::<driver::PyDriver>()?;
    Ok(())
}
