//! The synthesis engine of tracesynth, generic over domains: nothing here knows Karel.
//!
//! This release holds the first stage of the thesis' pipeline, the cost models
//! ([`cost`]): uniform, PCFG and depth-aware PCFG costs built from rule counts with Laplace
//! and kernel smoothing. Bottom-up enumeration, observational equivalence, beams and Probe
//! updates build on it.

#![deny(missing_docs)]

pub mod cost;

pub use cost::{CostError, CostModel, Normalisation, PriorParams, RuleCounts};
