//! The Karel benchmark: the problems the thesis measures synthesis on, and the prior that
//! guides it.
//!
//! A benchmark problem is a set of demonstrations (start worlds and the traces a hidden
//! program leaves on them) with held-out worlds to check a found program against.
//! [`generate`] draws such problems as the thesis does (Section 6.1.2), seeded and
//! deterministic, from random programs of an exact depth ([`random`]); the dataset file that
//! stores them is `crate::dataset`. HYSYNTH's first phase reads programs out of LLM answers
//! and counts their rules per depth ([`answer`]); [`prior`] turns those counts, or offline
//! the stand-in prior, into the rule costs the engine's search runs with; `crate::bench`
//! runs configurations over a dataset.
//!
//! This part uses the language ([`crate::language`]) and nothing of the RL part
//! ([`crate::rl`]).

pub(crate) mod answer;
pub(crate) mod generate;
pub(crate) mod prior;
pub(crate) mod random;
