//! The observation tensor: the world as channels-first `uint8` planes.
//!
//! Shape `(C, rows + 2, cols + 2)`: the border is included, so the wall plane shows it.
//!
//! | channel | meaning (1 where true, else 0) |
//! |---|---|
//! | 0 | the hero is here facing North |
//! | 1 | the hero is here facing East |
//! | 2 | the hero is here facing South |
//! | 3 | the hero is here facing West |
//! | 4 | wall (border or interior) |
//! | 5 + k, k = 0..=9 | exactly k markers (wall cells hold 0) |
//! | 15 | 10 or more markers |
//! | 16 | only with a finite bag: every cell holds `min(bag, 255)` |
//!
//! Channels 0-15 are the LEAPS / `prog_policies` layout. Channel 16 makes the state fully
//! observable under semantics whose bag matters (the thesis'); with an unlimited bag the
//! tensor has 16 channels.

use crate::language::error::KarelError;
use crate::language::world::{Direction, World};

/// Number of channels: 16, plus one for the bag when `bag_channel`.
pub fn channels(bag_channel: bool) -> usize {
    16 + usize::from(bag_channel)
}

impl World {
    /// `(channels, rows + 2, cols + 2)` of [`World::observation`].
    pub fn observation_shape(&self, bag_channel: bool) -> (usize, usize, usize) {
        (channels(bag_channel), self.rows() + 2, self.cols() + 2)
    }

    /// The observation tensor of this module, flattened in C order.
    pub fn observation(&self, bag_channel: bool) -> Vec<u8> {
        let (c, h, w) = self.observation_shape(bag_channel);
        let mut out = vec![0; c * h * w];
        self.write_observation(bag_channel, &mut out);
        out
    }

    /// Writes the observation into `out`, which must hold exactly `C * (rows + 2) * (cols + 2)`
    /// bytes; returns `false` (writing nothing) when it does not.
    pub fn write_observation(&self, bag_channel: bool, out: &mut [u8]) -> bool {
        self.write_padded_observation(bag_channel, (self.rows(), self.cols()), out)
    }

    /// Writes the observation on a `canvas` of `(rows, cols)` interior cells, at least the
    /// world's: the world at the top left, the cells beyond it drawn as walls. `out` must
    /// hold exactly `C * (rows + 2) * (cols + 2)` bytes; returns `false` (writing nothing)
    /// when it does not or the canvas is smaller than the world.
    pub fn write_padded_observation(
        &self,
        bag_channel: bool,
        (rows, cols): (usize, usize),
        out: &mut [u8],
    ) -> bool {
        let (h, w) = (rows + 2, cols + 2);
        if out.len() != channels(bag_channel) * h * w || rows < self.rows() || cols < self.cols() {
            return false;
        }
        out.fill(0);
        let plane = h * w;
        for r in 0..h {
            for col in 0..w {
                let cell = r * w + col;
                let (ir, ic) = (r as isize - 1, col as isize - 1);
                if self.is_wall(ir, ic) {
                    out[4 * plane + cell] = 1;
                    out[5 * plane + cell] = 1;
                    continue;
                }
                let m = self.markers_at(ir as usize, ic as usize).min(10) as usize;
                out[(5 + m) * plane + cell] = 1;
            }
        }
        let (hr, hc) = self.hero();
        out[self.direction().index() * plane + (hr + 1) * w + hc + 1] = 1;
        if bag_channel {
            out[16 * plane..].fill(self.bag().min(255) as u8);
        }
        true
    }
}

impl World {
    /// The world an observation shows, from the tensor alone: `obs` is `(C, H, W)` flattened
    /// (16 or 17 channels, the border included), in this module's layout or the LEAPS /
    /// `prog_policies` one, which it extends (a LEAPS state may leave channel 5 unset on
    /// empty cells; they read as 0 markers). Cells with 10 or more markers read as 10 and a
    /// saturated bag as 255, which no condition can tell apart; a padded observation reads as
    /// a world of the whole canvas, its padding as walls.
    ///
    /// Errors say which cell breaks the layout: a plane value other than 0 or 1 (channels
    /// 0-15), a border cell that is not a wall (a world's border is always walls), two
    /// marker planes set on one cell, no hero or two, the hero on a wall.
    pub fn from_observation(
        obs: &[u8],
        (c, h, w): (usize, usize, usize),
    ) -> Result<World, KarelError> {
        if !(c == 16 || c == 17) || h < 3 || w < 3 || obs.len() != c * h * w {
            return Err(KarelError::invalid(format!(
                "an observation is (16 or 17, rows + 2, cols + 2) uint8; got {} values for ({c}, {h}, {w})",
                obs.len()
            )));
        }
        let plane = h * w;
        if let Some(i) = obs[..16 * plane].iter().position(|&v| v > 1) {
            let (ch, cell) = (i / plane, i % plane);
            return Err(KarelError::invalid(format!(
                "channel {ch} holds {} at ({}, {}); channels 0-15 are 0 or 1",
                obs[i],
                cell / w,
                cell % w
            )));
        }
        // The border cells in row order: whole first and last rows, the two ends of the others.
        let ends = |r: usize| (0..w).step_by(if r == 0 || r == h - 1 { 1 } else { w - 1 });
        let mut border = (0..h).flat_map(|r| ends(r).map(move |col| (r, col)));
        if let Some((r, col)) = border.find(|&(r, col)| obs[4 * plane + r * w + col] != 1) {
            return Err(KarelError::invalid(format!(
                "border cell ({r}, {col}) is not a wall (channel 4); a world's border is walls"
            )));
        }
        let (rows, cols) = (h - 2, w - 2);
        let mut walls = vec![false; rows * cols];
        let mut markers = vec![0u8; rows * cols];
        let mut hero = None;
        for r in 0..rows {
            for col in 0..cols {
                let cell = (r + 1) * w + col + 1;
                walls[r * cols + col] = obs[4 * plane + cell] == 1;
                markers[r * cols + col] = marker_plane(obs, plane, cell).map_err(|e| {
                    KarelError::invalid(format!("cell ({}, {}): {e}", r + 1, col + 1))
                })?;
                if let Some(d) = (0..4).find(|&d| obs[d * plane + cell] == 1) {
                    if hero.replace((r, col, Direction::ALL[d])).is_some() {
                        return Err(KarelError::invalid("the observation shows the hero twice"));
                    }
                }
            }
        }
        let (hr, hc, dir) =
            hero.ok_or_else(|| KarelError::invalid("the observation shows no hero"))?;
        let bag = if c == 17 {
            u32::from(obs[16 * plane])
        } else {
            0
        };
        World::from_parts(rows, cols, walls, markers, (hr, hc), dir, bag)
    }
}

/// The marker count a cell's planes 5-15 show: the one plane set (none: 0 markers, as in
/// LEAPS states that leave plane 5 unset), or an error naming two planes set at once.
fn marker_plane(obs: &[u8], plane: usize, cell: usize) -> Result<u8, String> {
    let mut set = (0..=10u8).filter(|&k| obs[(5 + k as usize) * plane + cell] == 1);
    match (set.next(), set.next()) {
        (Some(a), Some(b)) => Err(format!("planes {} and {} are both set", 5 + a, 5 + b)),
        (first, _) => Ok(first.unwrap_or(0)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planes_follow_the_documented_layout() {
        let w = World::from_ascii("#####\n#v2*#\n#####\nbag: 300\nmarkers: (0,2)=12\n").unwrap();
        let obs = w.observation(true);
        let (c, h, wd) = w.observation_shape(true);
        assert_eq!((c, h, wd), (17, 3, 5));
        let at = |ch: usize, r: usize, col: usize| obs[ch * h * wd + r * wd + col];
        assert_eq!(at(2, 1, 1), 1, "hero facing South at interior (0, 0)");
        assert_eq!((0..4).map(|d| at(d, 1, 1)).sum::<u8>(), 1);
        assert_eq!(at(4, 0, 0), 1);
        assert_eq!(at(4, 1, 1), 0);
        assert_eq!(at(5, 1, 1), 1, "the hero's cell holds no marker");
        assert_eq!(at(7, 1, 2), 1, "two markers");
        assert_eq!(at(15, 1, 3), 1, "12 markers fall in the 10-or-more plane");
        assert_eq!(at(16, 2, 4), 255, "the bag saturates at 255");
        for r in 0..h {
            for col in 0..wd {
                assert_eq!(
                    (4..16).map(|ch| at(ch, r, col)).filter(|&v| v == 1).count(),
                    1 + usize::from(at(4, r, col) == 1)
                );
            }
        }
        assert_eq!(w.observation(false).len(), 16 * 15);
    }

    #[test]
    fn an_observation_reads_back_as_its_world() {
        for seed in 0..50 {
            let params = crate::RandomWorld {
                rows: 3 + seed as usize % 5,
                cols: 2 + seed as usize % 7,
                wall_prob: 0.2,
                markers: (0, 9),
            };
            let w = World::random(&params, seed)
                .unwrap()
                .with_bag(seed as u32 * 5);
            let shape = w.observation_shape(true);
            assert_eq!(
                World::from_observation(&w.observation(true), shape).unwrap(),
                w
            );
            let plain = World::from_observation(&w.observation(false), w.observation_shape(false));
            assert_eq!(plain.unwrap(), w.clone().with_bag(0));
        }
        let many = World::from_ascii("####\n#>*#\n####\nbag: 300\nmarkers: (0,1)=12\n").unwrap();
        let read = World::from_observation(&many.observation(true), (17, 3, 4)).unwrap();
        assert_eq!(
            (read.markers_at(0, 1), read.bag()),
            (10, 255),
            "saturated, as documented"
        );
        let w = World::from_ascii("####\n#>.#\n####\n").unwrap();
        let mut obs = w.observation(true);
        obs[2 * 12 + 6] = 1;
        let e = World::from_observation(&obs, (17, 3, 4))
            .unwrap_err()
            .to_string();
        assert!(e.contains("hero twice"), "{e}");
        assert!(World::from_observation(&obs[1..], (17, 3, 4)).is_err());
    }

    #[test]
    fn a_leaps_state_may_leave_plane_5_unset_but_not_break_the_layout() {
        let w = World::from_ascii("#####\n#>o.#\n#####\n").unwrap();
        let (c, h, wd) = w.observation_shape(false);
        let plane = h * wd;
        let mut obs = w.observation(false);
        obs[5 * plane..6 * plane].fill(0);
        assert_eq!(World::from_observation(&obs, (c, h, wd)).unwrap(), w);
        let error = |obs: &[u8]| {
            World::from_observation(obs, (c, h, wd))
                .unwrap_err()
                .to_string()
        };
        let mut open_border = obs.clone();
        open_border[4 * plane + 2] = 0;
        assert!(error(&open_border).contains("border cell (0, 2) is not a wall"));
        let mut two = obs.clone();
        two[8 * plane + wd + 2] = 1;
        assert!(error(&two).contains("cell (1, 2): planes 6 and 8 are both set"));
        let mut not_bool = obs;
        not_bool[3 * plane] = 2;
        assert!(error(&not_bool).contains("channel 3 holds 2 at (0, 0)"));
    }
}
