//! The synthesis engine of tracesynth, generic over domains: nothing here knows Karel.
//!
//! So far it holds two stages of the thesis' search:
//! - [`cost`]: uniform, PCFG and depth-aware PCFG costs built from rule counts with Laplace
//!   and kernel smoothing;
//! - [`enumerate`]: the program bank, one cost-ordered stream per (nonterminal, root offset),
//!   so that depth-aware costs are charged exactly and candidates come out in nondecreasing
//!   cost.
//!
//! Observational equivalence, beams, trace fit and Probe updates build on them.

#![deny(missing_docs)]

pub mod cost;
pub mod enumerate;

pub use cost::{CostError, CostModel, Normalisation, PriorParams, RuleCounts};
pub use enumerate::Enumerator;
