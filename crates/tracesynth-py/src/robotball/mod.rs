//! The robot-and-ball domain from Python: grid states, grid programs and their search, the
//! grid env, and the continuous world (`RobotBall-v0`) with the driver that runs a grid
//! program in it. Every `tracesynth_robotball` path the binding uses is in these files.

pub(crate) mod continuous;
pub(crate) mod driver;
pub(crate) mod grid_env;
pub(crate) mod program;
pub(crate) mod state;

use crate::module::register;

register!(
    /// Adds the robot-and-ball classes and functions to the module.
    classes: [
        grid_env::PyGridEnvCore,
        grid_env::PyGridVecEnvCore,
        continuous::PyContinuousEnvCore,
        continuous::PyContinuousVecEnvCore,
        driver::PyDriver,
    ],
    functions: [
        program::py_grid_program_actions,
        driver::py_abstract_trace,
        program::py_grid_synthesize,
        program::py_grid_execute,
    ],
);
