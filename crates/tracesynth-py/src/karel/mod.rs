//! The Karel language from Python: worlds, programs, and running a program on a world.

pub(crate) mod execution;
pub(crate) mod program;
pub(crate) mod world;

use crate::module::register;

register!(
    /// Adds the Karel language's classes, functions and constants to the module.
    classes: [world::PyWorld, program::PyProgram, execution::PyExecution],
    functions: [
        program::py_parse,
        execution::py_run,
        execution::py_snapshot_bytes,
        program::py_random_program,
    ],
    constants: [("MAX_TRACE_BYTES", tracesynth_karel::MAX_TRACE_BYTES)],
);
