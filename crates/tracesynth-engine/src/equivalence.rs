//! Equivalence: which candidates and subprograms the search leaves out because they behave
//! like an earlier one, and the contexts observational equivalence runs subprograms from.

use crate::problem::Problem;
use serde::{Deserialize, Serialize};

/// Observational equivalence: which candidates and subprograms are discarded because they
/// behave like an earlier one.
///
/// With [`Equivalence::Observational`]:
/// - a **candidate** whose results on all examples (outcome, every state of its trace and its
///   final state) equal an earlier candidate's is discarded. It is no new candidate: it is
///   run once to find its results, but it is not a step of the budget
///   ([`Limits::budget`](crate::Limits::budget)) nor of Probe's cycle, only counted as
///   equivalent ([`SearchResult::equivalent`](crate::SearchResult::equivalent)), and Probe
///   does not learn from it; a budget of `n` is `n` programs that each do something new;
/// - a **subprogram** is left out of the bank when, from every *context* (each example's input
///   and every demonstrated state), it does what an earlier, no dearer subprogram of the same
///   stream does ([`Domain::observe`](crate::Domain::observe)).
///
/// In the `exact` match mode with whole traces, every subprogram of a solution starts from a
/// demonstrated state (the thesis' traces record every change of state), so the pruning loses
/// no solution, only dearer copies; it can lose one when the domain's run limits bind (two
/// subprograms that behave alike may use up different amounts of a work limit), with `output`
/// matching, or with a cap on the states used, where a solution may pass through undemonstrated
/// states. Results are compared by 64-bit hashes, so a hash collision (about one in 2^64 per
/// pair) could discard a distinct program. The thesis' own code had none of this, so it is off
/// in the thesis' rows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Equivalence {
    /// Every program is kept (the thesis).
    #[default]
    Off,
    /// Candidates and subprograms equivalent on the examples are discarded.
    Observational,
    /// The bank is keyed by trace signatures ([`crate::signature`]): subprograms that do the
    /// same along the demonstrations from every trace position are kept once. Where
    /// signatures are not sound it is [`Equivalence::Observational`]
    /// ([`SearchResult::equivalence`](crate::SearchResult::equivalence) says which ran).
    /// Unlike under observational equivalence, a whole candidate whose signature repeats an
    /// earlier one's is a step of the budget, as the committed Karel rows were measured.
    Trace,
}

/// The states a subprogram can start from in a solution: every input and demonstrated state,
/// each once.
pub(crate) fn contexts<S: PartialEq>(problem: &Problem<S>) -> Vec<&S> {
    let mut out: Vec<&S> = Vec::new();
    for example in &problem.examples {
        for state in std::iter::once(&example.input).chain(&example.trace) {
            if !out.contains(&state) {
                out.push(state);
            }
        }
    }
    out
}
