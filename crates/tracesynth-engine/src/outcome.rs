//! What a search found and what it cost: the [`SearchResult`], its Probe [`Cycle`]s and the
//! time of each stage of the loop.

use crate::equivalence::Equivalence;
use crate::limits::StopReason;
use serde::{Deserialize, Serialize};
use tracesynth_grammar::Program;

/// One cycle of a search: the programs between two bank resets (one cycle without Probe).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cycle {
    /// Candidates enumerated in the cycle.
    pub enumerated: u64,
    /// Subprograms its bank left out as equivalent.
    pub pruned: u64,
    /// Probe's cost updates in the cycle.
    pub updates: u32,
    /// The best partial-solution fit at its end, with Probe.
    pub best_fit: Option<f64>,
    /// Wall time of the cycle.
    pub seconds: f64,
}

/// Seconds spent in each stage of the loop. Resets are rare and each is timed; of the other
/// stages only every 64th candidate's are (timing each would cost a good part of a
/// candidate), so their counters are estimates: the sampled times, scaled to add up to the
/// loop's wall time without resets.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StageTimes {
    /// Making the next candidate: the bank's enumeration, compilation and signatures.
    pub enumerate: f64,
    /// Running it on the examples, or reading its trace signature.
    pub evaluate: f64,
    /// Probe's learning from it.
    pub learn: f64,
    /// Bank resets.
    pub reset: f64,
}

impl StageTimes {
    /// The sampled stages scaled to add up to `total` seconds less the resets'.
    pub(crate) fn scaled_to(self, total: f64) -> StageTimes {
        let sampled = self.enumerate + self.evaluate + self.learn;
        let factor = if sampled > 0.0 {
            (total - self.reset).max(0.0) / sampled
        } else {
            0.0
        };
        StageTimes {
            enumerate: self.enumerate * factor,
            evaluate: self.evaluate * factor,
            learn: self.learn * factor,
            reset: self.reset,
        }
    }
}

/// What a search found and what it cost.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SearchResult {
    /// The solution, when one was found.
    pub program: Option<Program>,
    /// Its cost under the costs in force when it was found.
    pub cost: Option<f64>,
    /// Why the search stopped.
    pub stop: StopReason,
    /// Candidates enumerated and evaluated (the thesis' "steps", what the budget counts), the
    /// solution included; those discarded as equivalent are included under trace signatures
    /// and not under observational equivalence, where they are no new candidates.
    pub enumerated: u64,
    /// Candidates discarded as equivalent to an earlier one ([`Equivalence`]).
    pub equivalent: u64,
    /// Subprograms left out of the bank as equivalent to an earlier one ([`Equivalence`]).
    pub pruned: u64,
    /// Candidates counted but not evaluated because they print as an earlier one (the
    /// thesis' beam yields a program once per type that can hold it: `move` as an Action,
    /// a Block and a Start program).
    pub duplicates: u64,
    /// Bank resets by Probe.
    pub resets: u32,
    /// The best partial-solution fit seen (in `[0, 1]`; 1 for a solved problem), with Probe.
    pub best_fit: Option<f64>,
    /// The equivalence in force: the one asked for, or observational equivalence where
    /// trace signatures are not sound ([`Equivalence::Trace`]).
    pub equivalence: Equivalence,
    /// Every cycle, in order.
    pub cycles: Vec<Cycle>,
    /// Time per stage of the loop.
    pub stages: StageTimes,
    /// Wall time of the search.
    pub seconds: f64,
}
