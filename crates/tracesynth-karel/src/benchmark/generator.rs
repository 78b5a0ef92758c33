//! The generator's parameters ([`Generator`], the flags of `tracesynth dataset generate`) and
//! their bounds: what a dataset file records of how it was made, read by the dataset file and
//! by the generator (`generate`), which depend on it and not on each other.

use crate::language::world::RandomWorld;
use serde::{Deserialize, Serialize};

/// The generator's parameters; every one is a flag of `tracesynth dataset generate`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Generator {
    /// The grammar programs are drawn from.
    pub grammar: String,
    /// The semantics traces are made under.
    pub semantics: String,
    /// Target depths ([depth](tracesynth_grammar#depth): a leaf has depth 1).
    pub depths: Vec<usize>,
    /// Problems per depth, shared as evenly as possible among the action targets (the first
    /// targets take the remainder).
    pub per_depth: usize,
    /// Worlds shown to the synthesizer per problem.
    pub worlds: usize,
    /// Held-out worlds per problem.
    pub held_out: usize,
    /// The random worlds.
    pub world: RandomWorld,
    /// Markers in the hero's bag at the start.
    pub bag: u32,
    /// The action targets: a problem drawn for target `t` has a shown world whose trace has at
    /// least `t` snapshots after the initial state.
    pub actions: Vec<usize>,
    /// Whether at least one world must show a pick-then-drop.
    pub pick_then_drop: bool,
    /// When a (depth, target) pair's `max_attempts` attempts give fewer problems that pass
    /// every filter than its share, fill the rest with programs that pass every filter but the
    /// pick-then-drop (in attempt order), as the thesis' released set does at depth 6.
    pub fill_without_pick_then_drop: bool,
    /// The most nodes a program may have.
    pub max_size: usize,
    /// The seed of everything random.
    pub seed: u64,
    /// Attempts per (depth, action target) before giving up.
    pub max_attempts: u64,
}

impl Default for Generator {
    /// The standard set: the thesis grammar and semantics, 50 problems at each of the thesis'
    /// depths 6, 7 and 8, 5 worlds of 8x8 with the border (walls with probability 0.1, 1 to 5
    /// markers, an empty bag), action targets 3, 4, 5 and 6 (a carry takes 3 actions), a
    /// pick-then-drop on some world where the attempts find enough (at depth 6 only 15
    /// programs carry, so the rest are filled), 5 held-out worlds, and at most 12 nodes, the
    /// thesis' shape limit, so that the thesis' search can build every reference program.
    fn default() -> Self {
        Generator {
            grammar: "thesis".into(),
            semantics: "thesis".into(),
            depths: vec![6, 7, 8],
            per_depth: 50,
            worlds: 5,
            held_out: 5,
            world: RandomWorld::default(),
            bag: 0,
            actions: vec![3, 4, 5, 6],
            pick_then_drop: true,
            fill_without_pick_then_drop: true,
            max_size: 12,
            seed: 0,
            max_attempts: 2_000_000,
        }
    }
}

/// The largest `max_size` the generator takes (64 nodes): counting the programs up to it stays
/// quick (the count tables grow with depth times size squared), and no program deeper than
/// its size exists, so depths are at most 64 too, the deepest `synthesize` searches.
pub const MAX_GENERATED_SIZE: usize = 64;

/// The most problems per depth the generator takes (10,000).
pub const MAX_PER_DEPTH: usize = 10_000;

/// The most shown worlds, and the most held-out worlds, per problem (100).
pub const MAX_WORLDS: usize = 100;

/// The most markers a random world of the generator scatters (255): they may all stack on
/// one cell, which holds at most 255.
pub const MAX_MARKERS: u32 = 255;

/// The most world cells the attempts of one (depth, action target) pair draw: 2^30, above
/// the 720 million of the default 2,000,000 attempts of 10 worlds of 6x6, so that on large
/// worlds the attempts stop long before `max_attempts` (2,752 attempts of 6 worlds of 255x255).
pub const MAX_GENERATION_CELLS: u64 = 1 << 30;
