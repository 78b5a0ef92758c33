//! The WHILE guard of [`Semantics::while_guard`](crate::Semantics::while_guard): the states
//! each WHILE statement saw its condition hold in, so that a repeat can end the run.
//!
//! A state is the hero's cell and heading and the marker counts (walls and bag ignored, as
//! prog_policies' `KarelEnvironment.__eq__` does). Storing every state whole would cost a
//! grid per WHILE iteration (650 MB for 10,000 iterations on a 255x255 world), so the guard
//! keeps instead the run's marker changes, one entry each, and records a state as the hero's
//! place and the number of changes made so far. A 64-bit fingerprint (hero, heading and a
//! running hash of the counts) finds the recorded states that may equal the current one;
//! each candidate is then compared exactly, by summing the changes made since it per cell,
//! so a collision of fingerprints costs time, never a wrong answer.
//!
//! Memory: 12 bytes per marker change, and 16 bytes plus a hash-map entry per recorded state,
//! one per WHILE iteration; both are bounded by the run's budget (10,000 calls under the
//! `leaps` preset), plus one `i32` per cell for the comparisons.

use crate::language::world::World;
use std::collections::HashMap;

/// "No earlier state with this key" in [`Recorded::previous`].
const NONE: u32 = u32::MAX;

/// The states seen by the WHILE statements of one run, by statement.
#[derive(Clone, Debug, Default)]
pub(crate) struct WhileGuard {
    /// The running hash of the marker counts: the wrapping sum of `mix` of each cell's index
    /// and count.
    markers: u64,
    /// Every marker change of the run, in order: the cell's index and +1 or -1.
    changes: Vec<(u32, i8)>,
    /// The newest recorded state of each (WHILE op index, fingerprint), as an index into
    /// `states`.
    newest: HashMap<(u32, u64), u32>,
    states: Vec<Recorded>,
    /// The net change per cell during a comparison; all zero between comparisons.
    net: Vec<i32>,
}

/// A recorded state: the hero's place, and the marker counts as the changes made so far.
#[derive(Clone, Copy, Debug)]
struct Recorded {
    hero: u32,
    heading: u8,
    changes: u32,
    /// The previous state with the same key, or [`NONE`].
    previous: u32,
}

impl WhileGuard {
    /// Forgets every state and starts a run from `world`.
    pub(crate) fn start(&mut self, world: &World) {
        self.changes.clear();
        self.newest.clear();
        self.states.clear();
        self.net.clear();
        self.net.resize(world.markers().len(), 0);
        self.markers = world
            .markers()
            .iter()
            .enumerate()
            .fold(0, |h, (i, &n)| h.wrapping_add(cell_hash(i, n)));
    }

    /// The count of cell `cell` went from `before` by `delta` (+1 or -1).
    pub(crate) fn changed(&mut self, cell: usize, before: u8, delta: i8) {
        let after = before.wrapping_add_signed(delta);
        self.markers = self
            .markers
            .wrapping_sub(cell_hash(cell, before))
            .wrapping_add(cell_hash(cell, after));
        self.changes.push((cell as u32, delta));
    }

    /// Whether the WHILE statement at op `node` recorded `world`'s state before in this run;
    /// if not, records it. `world`'s markers must be the start's with the changes reported.
    pub(crate) fn repeated(&mut self, node: usize, world: &World) -> bool {
        let hero = world.hero_index() as u32;
        let heading = world.direction().index() as u8;
        let key = (
            node as u32,
            mix(self.markers ^ mix(u64::from(hero) << 2 | heading as u64)),
        );
        let newest = self.newest.get(&key).copied().unwrap_or(NONE);
        let mut at = newest;
        while at != NONE {
            let s = self.states[at as usize];
            if s.hero == hero && s.heading == heading && self.unchanged_since(s.changes) {
                return true;
            }
            at = s.previous;
        }
        self.newest.insert(key, self.states.len() as u32);
        self.states.push(Recorded {
            hero,
            heading,
            changes: self.changes.len() as u32,
            previous: newest,
        });
        false
    }

    /// Whether the changes made after the first `since` leave every count as it was.
    fn unchanged_since(&mut self, since: u32) -> bool {
        let recent = &self.changes[since as usize..];
        for &(cell, delta) in recent {
            self.net[cell as usize] += i32::from(delta);
        }
        let mut same = true;
        for &(cell, _) in recent {
            same &= self.net[cell as usize] == 0;
            self.net[cell as usize] = 0;
        }
        same
    }
}

/// The hash of cell `cell` holding `count` markers.
fn cell_hash(cell: usize, count: u8) -> u64 {
    mix((cell as u64) << 8 | u64::from(count))
}

/// SplitMix64's finalizer: a bijection of `u64` that spreads every input bit.
fn mix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Direction;

    fn grid() -> World {
        World::new(2, 3).unwrap()
    }

    #[test]
    fn a_state_repeats_only_at_the_same_node_cell_heading_and_counts() {
        let mut g = WhileGuard::default();
        let w = grid();
        g.start(&w);
        assert!(!g.repeated(4, &w));
        assert!(g.repeated(4, &w));
        assert!(!g.repeated(5, &w), "another WHILE has its own states");
        let turned = w.clone().with_hero(0, 0, Direction::N).unwrap();
        assert!(!g.repeated(4, &turned));
        let moved = w.clone().with_hero(1, 2, Direction::E).unwrap();
        assert!(!g.repeated(4, &moved));
        // A put and a pick on the same cell restore the counts: the start state repeats.
        g.changed(3, 0, 1);
        assert!(!g.repeated(4, &w.clone().with_markers(1, 0, 1).unwrap()));
        g.changed(3, 1, -1);
        assert!(g.repeated(4, &w));
        // Markers moved from one cell to another are a different state.
        g.changed(0, 0, 1);
        g.changed(1, 0, 1);
        g.changed(0, 1, -1);
        assert!(!g.repeated(4, &w.clone().with_markers(0, 1, 1).unwrap()));
        assert!(g.repeated(4, &w.clone().with_markers(0, 1, 1).unwrap()));
    }

    #[test]
    fn start_forgets_every_state() {
        let mut g = WhileGuard::default();
        let w = grid();
        g.start(&w);
        assert!(!g.repeated(0, &w));
        g.start(&w);
        assert!(!g.repeated(0, &w));
    }
}
