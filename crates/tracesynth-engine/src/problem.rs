//! What the engine is asked: a [`Problem`], demonstrations ([`Example`]s) and the
//! [`MatchMode`] that says when a candidate reproduces them.

use serde::{Deserialize, Serialize};

/// One demonstration: an input state, the demonstrated trace and the output state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Example<S> {
    /// The state the program starts from.
    pub input: S,
    /// The demonstrated states in order, starting with the input.
    pub trace: Vec<S>,
    /// The state the program must end in.
    pub output: S,
}

/// When a candidate solves a problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum MatchMode {
    /// The thesis' correctness: on every example the output and the whole trace are equal.
    Exact,
    /// On every example the output is equal; the trace is guidance only.
    Output,
    /// On every example the run passes through the whole demonstrated trace, in order, from
    /// its input; what it does after the trace's last state does not matter. For
    /// demonstrations an environment cut short (a task that ends its episode when its goal is
    /// met, while the demonstrating program would go on), which a program that reproduces
    /// them must only reach, not stop at.
    Prefix,
}

/// A synthesis problem: examples and how a candidate must match them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Problem<S> {
    /// The demonstrations.
    pub examples: Vec<Example<S>>,
    /// When a candidate is a solution.
    pub match_mode: MatchMode,
}

impl<S> Problem<S> {
    /// A problem over `examples`.
    pub fn new(examples: Vec<Example<S>>, match_mode: MatchMode) -> Problem<S> {
        Problem {
            examples,
            match_mode,
        }
    }
}
