//! The grid generator's parameters, which a generated dataset file records beside its
//! problems; [`crate::generate_grid`] draws the problems from them.

use serde::{Deserialize, Serialize};

/// The generator's parameters; every one is a flag of
/// `tracesynth dataset generate --domain robotball-grid`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridGenerator {
    /// Target depths ([depth](tracesynth_grammar#depth): a leaf has depth 1).
    pub depths: Vec<usize>,
    /// Problems per depth.
    pub per_depth: usize,
    /// Worlds shown to the synthesizer per problem.
    pub worlds: usize,
    /// Held-out worlds per problem.
    pub held_out: usize,
    /// The smallest and largest grid side, inclusive.
    pub sizes: (u8, u8),
    /// The most changes a shown world's trace may have.
    pub max_actions: usize,
    /// Whether at least one world must show a grab, a carrying move and a drop elsewhere.
    pub carry: bool,
    /// The most nodes a program may have.
    pub max_size: usize,
    /// The seed of everything random.
    pub seed: u64,
    /// Attempts per depth before giving up.
    pub max_attempts: u64,
}

impl Default for GridGenerator {
    /// The standard grid set (`envs/robotball/grid-benchmark.json`): 50 problems at each of
    /// depths 7, 8 and 9, 5 shown and 5 held-out worlds of sides 4 to 8, at most 20 changes
    /// per shown trace, a carry on some world, programs of at most 18 nodes. Depth 6 holds
    /// only three-primitive sequences (216 programs, a handful of which carry), so the set
    /// starts at 7; 18 nodes leave room for a loop or a conditional at every depth (at 14,
    /// depth 9 has 5,184 programs, at 18 129,600).
    fn default() -> Self {
        GridGenerator {
            depths: vec![7, 8, 9],
            per_depth: 50,
            worlds: 5,
            held_out: 5,
            sizes: (4, 8),
            max_actions: 20,
            carry: true,
            max_size: 18,
            seed: 0,
            max_attempts: 2_000_000,
        }
    }
}
