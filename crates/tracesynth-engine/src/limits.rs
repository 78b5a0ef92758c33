//! The limits of one search and the [`StopReason`] that names the one that fired.

use serde::{Deserialize, Serialize};
use std::time::Duration;

/// The limits of one search.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// At most this many candidates are enumerated and evaluated.
    pub budget: u64,
    /// Candidates have depth at most this, depth counted as the thesis and Herb.jl count it:
    /// the number of nodes on the longest root-to-leaf path, so a single node has depth 1 and
    /// the thesis' four-action sequences `Start(Block(A; Block(A; Block(A; Block(A)))))` have
    /// depth 6. The enumerator recurses once per level, so keep it modest (the thesis: 8; the
    /// Python API allows 64).
    pub max_depth: usize,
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
            max_depth: 8,
            max_size: 12,
            time_limit: None,
        }
    }
}

/// Why a search stopped, with the limit that fired.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopReason {
    /// A candidate matched every example.
    Solved,
    /// The budget of candidates, this many, was spent.
    BudgetSpent(u64),
    /// Every program within the depth and size limits, these, was tried.
    SpaceExhausted {
        /// The depth limit.
        max_depth: usize,
        /// The size limit.
        max_size: usize,
    },
    /// A Probe cycle of this many programs ended without a better partial solution (the
    /// thesis' schedule).
    NoImprovement(u64),
    /// The time limit, this long, passed.
    TimeLimit(Duration),
    /// The bank's trace signatures reached their memory bound, this many steps.
    MemoryLimit(usize),
    /// The bank was offered this many subprograms (a bound of 256 per candidate of the
    /// budget) without making a new candidate.
    SubprogramLimit(u64),
}

impl StopReason {
    /// The reason's name without its limit: `Solved`, `BudgetSpent`, `SpaceExhausted`,
    /// `NoImprovement`, `TimeLimit`, `MemoryLimit` or `SubprogramLimit` (how result files
    /// record it).
    pub fn name(&self) -> &'static str {
        match self {
            StopReason::Solved => "Solved",
            StopReason::BudgetSpent(_) => "BudgetSpent",
            StopReason::SpaceExhausted { .. } => "SpaceExhausted",
            StopReason::NoImprovement(_) => "NoImprovement",
            StopReason::TimeLimit(_) => "TimeLimit",
            StopReason::MemoryLimit(_) => "MemoryLimit",
            StopReason::SubprogramLimit(_) => "SubprogramLimit",
        }
    }
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StopReason::Solved => write!(f, "solved"),
            StopReason::BudgetSpent(n) => write!(f, "the budget of {n} programs was spent"),
            StopReason::SpaceExhausted {
                max_depth,
                max_size,
            } => write!(
                f,
                "every program of depth at most {max_depth} and at most {max_size} nodes was tried"
            ),
            StopReason::NoImprovement(n) => {
                write!(f, "a Probe cycle of {n} programs ended without improvement")
            }
            StopReason::TimeLimit(t) => {
                write!(f, "the time limit of {:.3} s passed", t.as_secs_f64())
            }
            StopReason::MemoryLimit(n) => {
                write!(f, "the bank's signatures reached their bound of {n} steps")
            }
            StopReason::SubprogramLimit(n) => {
                write!(f, "the bank was offered {n} subprograms, its bound")
            }
        }
    }
}
