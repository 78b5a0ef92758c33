//! How a Karel task's worlds are drawn ([`Layout`]): corridors, rows of markers, rooms and
//! staircases in size ranges, given worlds, or a LEAPS task's own generator. A task's
//! reference program must work across a layout's sizes, so it needs loops or conditionals.

use crate::language::world::{Direction, World};
use serde::{Deserialize, Serialize};

/// How a task's worlds are drawn. Sizes are interior cells, as inclusive `[lo, hi]` ranges.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Layout {
    /// One row of `length` cells, the hero at the west end facing east.
    Corridor {
        /// Cells in the row.
        length: (usize, usize),
    },
    /// One row of `length` cells, the hero at the west end facing east; every other cell holds
    /// a number of markers in `markers` with probability `marker_prob`, else none.
    Row {
        /// Cells in the row.
        length: (usize, usize),
        /// The probability that a cell holds markers.
        marker_prob: f64,
        /// How many markers such a cell holds.
        markers: (u8, u8),
    },
    /// An empty room, the hero in the south-west corner facing south.
    Room {
        /// Interior rows.
        rows: (usize, usize),
        /// Interior columns.
        cols: (usize, usize),
    },
    /// A staircase of `steps` steps rising to the east (walls under it), a marker on the top
    /// step, the hero on the bottom step facing east.
    Stairs {
        /// Steps to climb.
        steps: (usize, usize),
    },
    /// Given worlds (ASCII), drawn uniformly: a benchmark problem's worlds, or any a user lists.
    Worlds {
        /// The worlds in the ASCII format.
        worlds: Vec<String>,
    },
    /// A LEAPS / KAREL-HARD task of prog_policies ([`LeapsTask`](crate::LeapsTask)): seed `s` draws its
    /// instance `s mod 2^32`, and the task's own reward ([`LeapsReward`]) replaces the
    /// goal-based one.
    ///
    /// [`LeapsReward`]: crate::LeapsReward
    Leaps {
        /// The prog_policies class name, e.g. `StairClimberSparse`.
        task: String,
        /// `(H, W)`, border included, as prog_policies counts it.
        size: (usize, usize),
    },
}

impl Layout {
    pub(crate) fn check(&self) -> Result<(), String> {
        let range = |name: &str, (lo, hi): (usize, usize), min: usize| {
            if lo < min || lo > hi || hi > crate::language::world::MAX_SIDE {
                Err(format!(
                    "{name} must be a range [lo, hi] with {min} <= lo <= hi <= {}",
                    crate::language::world::MAX_SIDE
                ))
            } else {
                Ok(())
            }
        };
        match self {
            Layout::Corridor { length } => range("length", *length, 2),
            Layout::Row {
                length,
                marker_prob,
                markers,
            } => {
                range("length", *length, 2)?;
                if !(0.0..=1.0).contains(marker_prob) {
                    return Err(format!("marker_prob must be in [0, 1], got {marker_prob}"));
                }
                if markers.0 > markers.1 || markers.0 == 0 {
                    return Err("markers must be a range [lo, hi] with 1 <= lo <= hi".into());
                }
                Ok(())
            }
            Layout::Room { rows, cols } => range("rows", *rows, 2).and(range("cols", *cols, 2)),
            // A staircase of n steps needs an (n + 1) x (n + 1) interior.
            Layout::Stairs { steps } => {
                range("steps", *steps, 1).and(range("steps + 1", (steps.0 + 1, steps.1 + 1), 2))
            }
            Layout::Worlds { worlds } if worlds.is_empty() => {
                Err("worlds must list at least one world".into())
            }
            Layout::Worlds { .. } => Ok(()),
            // Checked with the task's own rules in Task::ready.
            Layout::Leaps { .. } => Ok(()),
        }
    }
}

/// A staircase of `n` steps in an `(n + 1) x (n + 1)` interior: step `k` is cell
/// `(n - k, k)`, the cells under the stairs are walls, a marker lies on the top step.
pub(crate) fn stairs(n: usize) -> World {
    let side = n + 1;
    let mut w = World::new(side, side).expect("checked sizes");
    for r in 0..side {
        for c in 0..side {
            if r + c > n {
                w = w.with_wall(r, c).expect("an open cell");
            }
        }
    }
    w.with_markers(0, n, 1)
        .expect("the top step")
        .with_hero(n, 0, Direction::E)
        .expect("the bottom step")
}
