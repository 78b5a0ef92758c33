//! The synthesis engine of tracesynth, generic over domains: nothing here knows Karel.
//!
//! The stages of the thesis' search, one module each:
//! - [`cost`]: uniform, PCFG and depth-aware PCFG costs built from rule counts with Laplace
//!   and kernel smoothing;
//! - [`enumerate`]: the program bank, one cost-ordered stream per (nonterminal, root offset),
//!   so that depth-aware costs are charged exactly and candidates come out in nondecreasing
//!   cost, with an [`Admit`] hook through which the search compiles and prunes each program;
//! - [`beam`]: the thesis' beam, bottom-up over program shapes keeping the best few per step;
//! - [`mod@search`]: the loop over candidates with a budget, depth and size limits, a time
//!   limit and a stop reason, observational equivalence, through the [`Domain`] trait that
//!   domains implement;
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
mod evaluate;
pub mod fit;
mod message;
pub mod probe;
pub mod search;
pub mod signature;
#[cfg(test)]
mod testing;

pub use bank::Equivalence;
pub use beam::{ShapeBeam, ShapeEnumerator};
pub use config::{run_config, Config, ConfigError, PriorUse};
pub use cost::{CostError, CostModel, Normalisation, PriorParams, RuleCounts};
pub use domain::{compile, Domain, Example, MatchMode, Problem};
pub use enumerate::{Admit, AdmitAll, Enumerator};
pub use evaluate::solves;
pub use fit::{io_fit, trace_fit, TraceFit};
pub use message::{bounded_message, MAX_MESSAGE_CHARS};
pub use probe::{probe_update, RuleFits};
pub use probe::{FitSignal, Probe, Schedule};
pub use search::{search, search_with, Limits, Options, SearchResult, StopReason};
pub use signature::{fill, work_bound, Contexts, Step, TraceSupport, Work};
