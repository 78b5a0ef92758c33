//! The search loop: enumerate candidates in cost order, run each on every example, stop on the
//! first that matches, and say why the search stopped.
//!
//! The engine knows domains only through [`Domain`]: a grammar and a way to run a program tree
//! from a state while reporting the states it passes through. A [`Problem`] is a list of
//! [`Example`]s (input, demonstrated trace, output) and a [`MatchMode`].
//!
//! ```
//! use tracesynth_engine::{search, CostModel, Domain, Example, Limits, MatchMode, Problem, StopReason};
//! use tracesynth_grammar::{Grammar, Program};
//!
//! /// Counter = inc | dbl | (Counter; Counter): programs on integers.
//! struct Counter(Grammar);
//! impl Domain for Counter {
//!     type State = i64;
//!     fn grammar(&self) -> &Grammar { &self.0 }
//!     fn run(&self, p: &Program, input: &i64, step: &mut dyn FnMut(&i64)) -> Option<i64> {
//!         let mut x = *input;
//!         fn go(p: &Program, x: &mut i64, step: &mut dyn FnMut(&i64)) {
//!             match p.rule.0 {
//!                 0 => { *x += 1; step(x) }
//!                 1 => { *x *= 2; step(x) }
//!                 _ => p.children.iter().for_each(|c| go(c, x, step)),
//!             }
//!         }
//!         go(p, &mut x, step);
//!         Some(x)
//!     }
//! }
//! let mut b = Grammar::builder("counter", "C");
//! let c = b.nonterminal("C");
//! b.rule("inc", c, &[]);
//! b.rule("dbl", c, &[]);
//! b.rule("seq", c, &[c, c]);
//! let domain = Counter(b.build().unwrap());
//! let problem = Problem::new(vec![Example { input: 3, trace: vec![3, 4, 8], output: 8 }], MatchMode::Exact);
//! let result = search(&domain, &problem, &CostModel::uniform(), &Limits::default());
//! assert_eq!(result.stop, StopReason::Solved);
//! assert_eq!(result.program.unwrap().display(domain.grammar()).to_string(), "seq(inc, dbl)");
//! ```

use crate::cost::CostModel;
use crate::enumerate::Enumerator;
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};
use tracesynth_grammar::{Grammar, Program};

/// A domain the engine can search.
pub trait Domain {
    /// A world state: what examples and traces are made of.
    type State: PartialEq;

    /// The grammar whose programs the engine enumerates.
    fn grammar(&self) -> &Grammar;

    /// Runs `program` from `input`, calling `step` with the state after every change (the
    /// thesis' trace without its initial state). Returns the final state, or `None` when the
    /// program cannot run to a final state (a crash or a limit, as the domain defines them).
    fn run(
        &self,
        program: &Program,
        input: &Self::State,
        step: &mut dyn FnMut(&Self::State),
    ) -> Option<Self::State>;
}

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

/// The limits of one search.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// At most this many candidates are enumerated and evaluated.
    pub budget: u64,
    /// Candidates have height at most this (a single node has height 1).
    pub max_height: usize,
    /// Candidates have at most this many nodes.
    pub max_size: usize,
    /// Wall-clock limit, if any (the only limit that can make results depend on the machine).
    pub time_limit: Option<Duration>,
}

impl Default for Limits {
    /// The thesis' setting: 100,000 programs, max depth 8; 12 nodes as its shape pruning.
    fn default() -> Self {
        Limits {
            budget: 100_000,
            max_height: 8,
            max_size: 12,
            time_limit: None,
        }
    }
}

/// Why a search stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopReason {
    /// A candidate matched every example.
    Solved,
    /// The budget of candidates was spent.
    BudgetSpent,
    /// Every program within the height and size limits was tried.
    SpaceExhausted,
    /// The time limit passed.
    TimeLimit,
}

/// What a search found and what it cost.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SearchResult {
    /// The solution, when one was found.
    pub program: Option<Program>,
    /// Its cost under the search's cost model.
    pub cost: Option<f64>,
    /// Why the search stopped.
    pub stop: StopReason,
    /// Candidates enumerated and evaluated (the thesis' "steps"), the solution included.
    pub enumerated: u64,
    /// Wall time of the search.
    pub seconds: f64,
}

/// Enumerates candidates in nondecreasing cost until one matches every example.
pub fn search<D: Domain>(
    domain: &D,
    problem: &Problem<D::State>,
    costs: &CostModel,
    limits: &Limits,
) -> SearchResult {
    let started = Instant::now();
    let mut candidates =
        Enumerator::new(domain.grammar(), costs, limits.max_height, limits.max_size);
    let mut enumerated = 0;
    let finish = |program: Option<Program>, cost, stop, enumerated| SearchResult {
        program,
        cost,
        stop,
        enumerated,
        seconds: started.elapsed().as_secs_f64(),
    };
    loop {
        if enumerated >= limits.budget {
            return finish(None, None, StopReason::BudgetSpent, enumerated);
        }
        let timed_out = limits
            .time_limit
            .is_some_and(|t| enumerated % 256 == 0 && started.elapsed() >= t);
        if timed_out {
            return finish(None, None, StopReason::TimeLimit, enumerated);
        }
        let Some((program, cost)) = candidates.next() else {
            return finish(None, None, StopReason::SpaceExhausted, enumerated);
        };
        enumerated += 1;
        if solves(domain, problem, &program) {
            return finish(Some(program), Some(cost), StopReason::Solved, enumerated);
        }
    }
}

/// Whether `program` matches every example of `problem`.
pub fn solves<D: Domain>(domain: &D, problem: &Problem<D::State>, program: &Program) -> bool {
    problem
        .examples
        .iter()
        .all(|example| matches(domain, example, problem.match_mode, program))
}

fn matches<D: Domain>(
    domain: &D,
    example: &Example<D::State>,
    mode: MatchMode,
    program: &Program,
) -> bool {
    // The trace is checked as it is produced: `next` is the index of the demonstrated state
    // the run must reach next, and any departure sets it past the end.
    let mut next = 1;
    let demo = &example.trace;
    let mut step = |state: &D::State| {
        next = if demo.get(next) == Some(state) {
            next + 1
        } else {
            usize::MAX
        };
    };
    let Some(output) = domain.run(program, &example.input, &mut step) else {
        return false;
    };
    let trace_ok =
        mode == MatchMode::Output || (next == demo.len() && demo.first() == Some(&example.input));
    trace_ok && output == example.output
}
