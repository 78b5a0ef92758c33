//! The Karel envs' Rust cores from Python, and what every domain's env bindings share: a
//! single env's `reset` and `steps` (`single`), a vector env's buffers and the generic core
//! that steps it (`buffers`, `vector`).

pub(crate) mod buffers;
pub(crate) mod karel;
pub(crate) mod policy;
pub(crate) mod single;
pub(crate) mod vector;

use crate::module::register;

register!(
    /// Adds the Karel env classes and the task functions to the module.
    classes: [karel::PyEnvCore, karel::PyVecEnvCore, policy::PyPolicyCore],
    functions: [karel::py_task_json, karel::py_task_names],
);
