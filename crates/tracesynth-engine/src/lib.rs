//! The synthesis engine of tracesynth, generic over domains: nothing here knows Karel.
//!
//! # What it does
//!
//! Given demonstrations, a [`Problem`] (for each [`Example`] an input state, the trace of
//! states the demonstrator passed through, and the output state), and a language of programs,
//! a [`Domain`] (a grammar, and a way to run a program from a state reporting each state it
//! passes through), the engine finds a cheap program that reproduces the demonstrations. It is
//! bottom-up enumerative synthesis: programs are built from smaller programs, cheapest first,
//! under a cost per grammar rule ([`CostModel`]: uniform, or `-log2 p` of a probabilistic
//! grammar, per node depth if asked, learned from an LLM's programs as HYSYNTH does), and each
//! candidate is run on every example until one matches as the [`MatchMode`] says. Three things
//! keep the search small and fast:
//! - the bank compiles each program once, as it is made, from its children's compiled parts
//!   ([`Domain::compose`]), so no candidate tree is built and no program is compiled twice;
//! - [`Equivalence`] keeps one of the subprograms that behave alike along the demonstrations
//!   (observationally, or by their trace signatures) and leaves the rest out of the bank;
//! - [`Probe`] learns while it searches: a candidate that reaches part of the demonstrated
//!   trace in order (a partial solution, measured by its [`TraceFit`]) makes the rules it uses
//!   cheaper, and the bank starts again under the new costs.
//!
//! # Limits, and the stop reason that names the one that fired
//!
//! A [`search()`] runs until one of these holds, and says which in [`SearchResult::stop`], a
//! [`StopReason`] carrying the limit that fired, as egg's `Runner` does:
//!
//! | when | limit, default | stop reason |
//! |---|---|---|
//! | a candidate matches every example | | `Solved` |
//! | the budget of candidates is spent | [`Limits::budget`], 100,000 | `BudgetSpent(budget)` |
//! | every program within the depth and size limits was tried | [`Limits::max_depth`], 8; [`Limits::max_size`], 12 nodes | `SpaceExhausted { max_depth, max_size }` |
//! | the time limit passed | [`Limits::time_limit`], none | `TimeLimit(limit)` |
//! | a Probe cycle ended without a better partial solution | [`Probe::cycle`], 20,000 in [`Probe::thesis`], under [`Schedule::StopWithoutImprovement`] | `NoImprovement(cycle)` |
//! | the bank's trace signatures reached their memory bound | 2^26 steps (about 800 MB) | `MemoryLimit(steps)` |
//! | the bank was offered that many subprograms without making a new candidate | 256 per candidate of the budget | `SubprogramLimit(n)` |
//!
//! The defaults are the thesis' setting ([`Limits::default`]). Every limit but the time limit
//! counts rather than times, so without one a search is deterministic: the same problem,
//! costs and limits give the same result on any machine.
//!
//! # Example
//!
//! A domain of integer counters, `C = inc | dbl | seq(C, C)`, compiled to lists of ops:
//!
//! ```
//! use tracesynth_engine::{search, CostModel, Domain, Example, Limits, MatchMode, Problem, StopReason};
//! use tracesynth_grammar::{Grammar, RuleId};
//!
//! struct Counter(Grammar);
//! impl Domain for Counter {
//!     type State = i64;
//!     type Part = (usize, usize); // a range of the op buffer
//!     type Arena = Vec<u16>; // ops: the rule ids of inc and dbl
//!     fn grammar(&self) -> &Grammar { &self.0 }
//!     fn compose(&self, ops: &mut Vec<u16>, rule: RuleId, kids: &[(usize, usize)]) -> Option<(usize, usize)> {
//!         let start = ops.len();
//!         match kids {
//!             [] => ops.push(rule.0),
//!             _ => for &(a, b) in kids { ops.extend_from_within(a..b) },
//!         }
//!         Some((start, ops.len()))
//!     }
//!     fn run(&self, ops: &Vec<u16>, (a, b): (usize, usize), input: &i64, step: &mut dyn FnMut(&i64)) -> bool {
//!         let mut x = *input;
//!         for &op in &ops[a..b] {
//!             if op == 0 { x += 1 } else { x *= 2 }
//!             step(&x);
//!         }
//!         true
//!     }
//! }
//! let mut b = Grammar::builder("counter", "C");
//! let c = b.nonterminal("C");
//! b.rule("inc", c, &[]);
//! b.rule("dbl", c, &[]);
//! b.rule("seq", c, &[c, c]);
//! let domain = Counter(b.build().unwrap());
//!
//! // 3, then 4, then 8: one increment, then one doubling.
//! let demo = |input, trace: Vec<i64>| Example { input, output: *trace.last().unwrap(), trace };
//! let problem = Problem::new(vec![demo(3, vec![3, 4, 8])], MatchMode::Exact);
//! let result = search(&domain, &problem, &CostModel::uniform(), &Limits::default());
//! assert_eq!(result.stop, StopReason::Solved);
//! assert_eq!(result.program.unwrap().display(domain.grammar()).to_string(), "seq(inc, dbl)");
//!
//! // 5 to 1000 in one step is beyond this language: a limit fires, and says which.
//! let problem = Problem::new(vec![demo(5, vec![5, 1000])], MatchMode::Exact);
//! let limits = Limits { budget: 10, ..Limits::default() };
//! let result = search(&domain, &problem, &CostModel::uniform(), &limits);
//! assert_eq!((result.stop, result.enumerated), (StopReason::BudgetSpent(10), 10));
//! let limits = Limits { max_depth: 2, max_size: 3, ..Limits::default() };
//! let result = search(&domain, &problem, &CostModel::uniform(), &limits);
//! assert_eq!(result.stop, StopReason::SpaceExhausted { max_depth: 2, max_size: 3 });
//! assert_eq!(result.enumerated, 2 + 2 * 2); // inc, dbl, and seq of two of them
//! assert_eq!(
//!     result.stop.to_string(),
//!     "every program of depth at most 2 and at most 3 nodes was tried"
//! );
//! ```
//!
//! [`search_with`] adds [`Options`]: Probe, equivalence, and the thesis' shape beam in place of
//! exact cost-ordered enumeration; [`Config`] names the thesis' rows as such options.
//!
//! # The stages, one module each
//!
//! - [`domain`]: the [`Domain`] trait a domain implements, and the [`Problem`]s it is given;
//! - [`cost`]: uniform, PCFG and depth-aware PCFG costs built from rule counts with Laplace
//!   and kernel smoothing;
//! - [`enumerate`]: the program bank, one cost-ordered stream per (nonterminal, root offset),
//!   so that depth-aware costs are charged exactly and candidates come out in nondecreasing
//!   cost, with an [`Admit`] hook through which the search compiles and prunes each program;
//! - [`beam`]: the thesis' beam, bottom-up over program shapes keeping the best few per step;
//! - [`signature`]: trace signatures, the bank keyed by what each subprogram does along the
//!   demonstrations, whose meanings a domain composes without running anything;
//! - [`mod@search`]: the loop that drives the stages, one candidate at a time, with its
//!   [`Limits`], [`Options`], [`SearchResult`] and [`StopReason`];
//! - [`fit`]: trace fit (demonstrated states reached in order, with the RQ3 cap on
//!   intermediate states) and IO fit, the signals of Probe's partial solutions;
//! - [`probe`]: the Probe update of rule costs from the best fits of partial solutions,
//!   depth-aware or flat (its schedules live in the search loop);
//! - [`config`]: the thesis' rows (baseline, HYSYNTH, Probe, Probe + traces, with and without
//!   depth and smoothing, and their combinations) as named, serializable configurations.
//!
//! Running configurations over a benchmark (the resumable results file, the stand-in prior)
//! is the experiment harness's, `tracesynth-harness`, not the search's.

#![deny(missing_docs)]

mod bank;
pub mod beam;
mod candidates;
pub mod config;
pub mod cost;
pub mod domain;
pub mod enumerate;
mod equivalence;
mod evaluate;
pub mod fit;
mod hash;
mod limits;
mod message;
mod options;
mod outcome;
pub mod probe;
mod problem;
pub mod search;
pub mod signature;
#[cfg(test)]
mod testing;

pub use beam::{ShapeBeam, ShapeEnumerator};
pub use config::{run_config, Config, ConfigError, PriorUse};
pub use cost::{CostError, CostModel, Normalisation, PriorParams, RuleCounts};
pub use domain::{compile, Domain, Example, MatchMode, MeaningRequest, Problem};
pub use enumerate::{Admit, AdmitAll, Enumerator};
pub use equivalence::Equivalence;
pub use evaluate::solves;
pub use fit::{io_fit, trace_fit, TraceFit};
pub use message::{bounded_message, MAX_MESSAGE_CHARS};
pub use probe::{probe_update, RuleFits};
pub use probe::{FitSignal, Probe, Schedule};
pub use search::{search, search_with, Limits, Options, SearchResult, StopReason};
pub use signature::{fill, work_bound, Contexts, Step, TraceSupport, Work};
