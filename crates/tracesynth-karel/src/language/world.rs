//! The Karel world: interior walls, markers per cell, the hero and the marker bag.

use crate::language::error::KarelError;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Largest number of interior rows or columns a world may have.
pub const MAX_SIDE: usize = 255;

/// Where the hero faces. North is up: moving North decreases the row.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Direction {
    /// Up, row - 1.
    N,
    /// Right, column + 1.
    E,
    /// Down, row + 1.
    S,
    /// Left, column - 1.
    W,
}

impl Direction {
    /// All directions in clockwise order from North (the LEAPS channel order).
    pub const ALL: [Direction; 4] = [Direction::N, Direction::E, Direction::S, Direction::W];

    /// The direction after a quarter turn counter-clockwise.
    pub fn left(self) -> Direction {
        Direction::ALL[(self.index() + 3) % 4]
    }

    /// The direction after a quarter turn clockwise.
    pub fn right(self) -> Direction {
        Direction::ALL[(self.index() + 1) % 4]
    }

    /// Position in [`Direction::ALL`]: N = 0, E = 1, S = 2, W = 3.
    pub fn index(self) -> usize {
        self as usize
    }

    /// (row, column) offset of one step in this direction.
    pub fn delta(self) -> (isize, isize) {
        match self {
            Direction::N => (-1, 0),
            Direction::E => (0, 1),
            Direction::S => (1, 0),
            Direction::W => (0, -1),
        }
    }

    /// The hero glyph of the ASCII format: `^ > v <`.
    pub fn glyph(self) -> char {
        match self {
            Direction::N => '^',
            Direction::E => '>',
            Direction::S => 'v',
            Direction::W => '<',
        }
    }

    /// Parses `N`, `E`, `S`, `W` (or `north`, `east`, ... in any case).
    pub fn parse(text: &str) -> Result<Direction, KarelError> {
        match text.to_ascii_lowercase().as_str() {
            "n" | "north" => Ok(Direction::N),
            "e" | "east" => Ok(Direction::E),
            "s" | "south" => Ok(Direction::S),
            "w" | "west" => Ok(Direction::W),
            _ => Err(KarelError::invalid(format!(
                "direction must be N, E, S or W, got {text:?}"
            ))),
        }
    }
}

impl fmt::Display for Direction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            Direction::N => "N",
            Direction::E => "E",
            Direction::S => "S",
            Direction::W => "W",
        };
        f.write_str(s)
    }
}

/// A Karel world.
///
/// The grid has `rows x cols` interior cells, indexed `(row, col)` from the top-left, row 0
/// at the top; the border walls around it are always present and are not stored. Each
/// interior cell is a wall or holds 0 to 255 markers. The hero stands on a non-wall cell,
/// facing a [`Direction`], and carries `bag` markers (the bag is used only by semantics with
/// a finite bag, see [`crate::Semantics`]).
///
/// Invariants, enforced by every constructor: `1 <= rows, cols <= MAX_SIDE`, the hero is
/// inside and not on a wall, and wall cells hold no markers.
#[derive(Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "WorldData", into = "WorldData")]
pub struct World {
    // Field order is comparison order: the hero, direction and bag differ between most pairs
    // of states a trace is matched against, and are cheaper to compare than the grids.
    hero: (usize, usize),
    dir: Direction,
    bag: u32,
    rows: usize,
    cols: usize,
    walls: Vec<bool>,
    markers: Vec<u8>,
}

impl Clone for World {
    fn clone(&self) -> World {
        World {
            walls: self.walls.clone(),
            markers: self.markers.clone(),
            ..*self
        }
    }

    /// Copies `source` into `self` reusing `self`'s buffers: resetting a scratch world to a
    /// start state allocates nothing once the buffers are large enough.
    fn clone_from(&mut self, source: &World) {
        self.walls.clone_from(&source.walls);
        self.markers.clone_from(&source.markers);
        self.rows = source.rows;
        self.cols = source.cols;
        self.hero = source.hero;
        self.dir = source.dir;
        self.bag = source.bag;
    }
}

/// The serialized form of a [`World`]: validated into a `World` on deserialization.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct WorldData {
    rows: usize,
    cols: usize,
    /// Row-major interior walls.
    walls: Vec<Vec<bool>>,
    /// Row-major interior marker counts.
    markers: Vec<Vec<u8>>,
    hero: (usize, usize),
    direction: Direction,
    bag: u32,
}

impl TryFrom<WorldData> for World {
    type Error = KarelError;
    fn try_from(d: WorldData) -> Result<World, KarelError> {
        let walls = flatten("walls", d.walls, d.rows, d.cols)?;
        let markers = flatten("markers", d.markers, d.rows, d.cols)?;
        World::from_parts(d.rows, d.cols, walls, markers, d.hero, d.direction, d.bag)
    }
}

fn flatten<T>(
    name: &str,
    grid: Vec<Vec<T>>,
    rows: usize,
    cols: usize,
) -> Result<Vec<T>, KarelError> {
    if grid.len() != rows || grid.iter().any(|r| r.len() != cols) {
        return Err(KarelError::invalid(format!(
            "{name} must be a {rows} x {cols} grid"
        )));
    }
    Ok(grid.into_iter().flatten().collect())
}

impl From<World> for WorldData {
    fn from(w: World) -> WorldData {
        WorldData {
            rows: w.rows,
            cols: w.cols,
            walls: w.walls.chunks(w.cols).map(<[bool]>::to_vec).collect(),
            markers: w.markers.chunks(w.cols).map(<[u8]>::to_vec).collect(),
            hero: w.hero,
            direction: w.dir,
            bag: w.bag,
        }
    }
}

/// Parameters of [`World::random`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RandomWorld {
    /// Interior rows.
    pub rows: usize,
    /// Interior columns.
    pub cols: usize,
    /// Probability that an interior cell is a wall (the hero's cell never is).
    pub wall_prob: f64,
    /// Inclusive range of the number of markers scattered on non-wall cells (they may stack).
    pub markers: (u32, u32),
}

impl Default for RandomWorld {
    /// The thesis' benchmark worlds: 8x8 with the border (6x6 interior), walls with
    /// probability 0.1, 1 to 5 markers.
    fn default() -> Self {
        RandomWorld {
            rows: 6,
            cols: 6,
            wall_prob: 0.1,
            markers: (1, 5),
        }
    }
}

impl World {
    /// An empty world: no interior walls, no markers, hero at (0, 0) facing East, empty bag.
    pub fn new(rows: usize, cols: usize) -> Result<World, KarelError> {
        check_size(rows, cols)?;
        Ok(World {
            rows,
            cols,
            walls: vec![false; rows * cols],
            markers: vec![0; rows * cols],
            hero: (0, 0),
            dir: Direction::E,
            bag: 0,
        })
    }

    /// A world from row-major interior `walls` and `markers`, checking every invariant.
    pub fn from_parts(
        rows: usize,
        cols: usize,
        walls: Vec<bool>,
        markers: Vec<u8>,
        hero: (usize, usize),
        dir: Direction,
        bag: u32,
    ) -> Result<World, KarelError> {
        check_size(rows, cols)?;
        if walls.len() != rows * cols || markers.len() != rows * cols {
            return Err(KarelError::invalid(format!(
                "walls and markers must each have {rows} x {cols} = {} cells",
                rows * cols
            )));
        }
        if let Some(i) = (0..rows * cols).find(|&i| walls[i] && markers[i] > 0) {
            return Err(KarelError::invalid(format!(
                "cell ({}, {}) is a wall and cannot hold markers",
                i / cols,
                i % cols
            )));
        }
        let world = World {
            rows,
            cols,
            walls,
            markers,
            hero: (0, 0),
            dir,
            bag,
        };
        world.with_hero(hero.0, hero.1, dir)
    }

    /// A random world, deterministic for `seed` on every platform.
    ///
    /// Each interior cell is a wall with probability `wall_prob`; the hero is placed on a
    /// uniformly chosen non-wall cell (which is never made a wall) with a uniform direction;
    /// then a uniform number of markers in `markers` is dropped one at a time on uniformly
    /// chosen non-wall cells (so they may stack). The bag starts empty.
    pub fn random(params: &RandomWorld, seed: u64) -> Result<World, KarelError> {
        let RandomWorld {
            rows,
            cols,
            wall_prob,
            markers: (lo, hi),
        } = *params;
        check_size(rows, cols)?;
        if !(0.0..=1.0).contains(&wall_prob) {
            return Err(KarelError::invalid(format!(
                "wall_prob must be in [0, 1], got {wall_prob}"
            )));
        }
        if lo > hi {
            return Err(KarelError::invalid(format!(
                "marker range must have min <= max, got ({lo}, {hi})"
            )));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let cells = (rows * cols) as u32;
        let hero = rng.random_range(0..cells) as usize;
        let dir = Direction::ALL[rng.random_range(0..4u32) as usize];
        let walls: Vec<bool> = (0..rows * cols)
            .map(|i| rng.random_bool(wall_prob) && i != hero)
            .collect();
        let open: Vec<usize> = (0..rows * cols).filter(|&i| !walls[i]).collect();
        let mut counts = vec![0u8; rows * cols];
        let n = rng.random_range(lo..=hi);
        for _ in 0..n {
            let cell = open[rng.random_range(0..open.len() as u32) as usize];
            counts[cell] = counts[cell].checked_add(1).ok_or_else(|| {
                KarelError::invalid("too many markers for the world: a cell would exceed 255")
            })?;
        }
        World::from_parts(
            rows,
            cols,
            walls,
            counts,
            (hero / cols, hero % cols),
            dir,
            0,
        )
    }

    /// Interior rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Interior columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// The hero's (row, col).
    pub fn hero(&self) -> (usize, usize) {
        self.hero
    }

    /// The hero's direction.
    pub fn direction(&self) -> Direction {
        self.dir
    }

    /// Markers in the hero's bag.
    pub fn bag(&self) -> u32 {
        self.bag
    }

    /// Row-major interior walls.
    pub fn walls(&self) -> &[bool] {
        &self.walls
    }

    /// Row-major interior marker counts.
    pub fn markers(&self) -> &[u8] {
        &self.markers
    }

    /// Whether interior cell `(row, col)` is a wall. Cells outside the interior are border walls.
    pub fn is_wall(&self, row: isize, col: isize) -> bool {
        match self.index(row, col) {
            Some(i) => self.walls[i],
            None => true,
        }
    }

    /// Markers on cell `(row, col)`; 0 for cells outside the interior.
    pub fn markers_at(&self, row: usize, col: usize) -> u8 {
        if row < self.rows && col < self.cols {
            self.markers[row * self.cols + col]
        } else {
            0
        }
    }

    /// Total number of markers on the grid.
    pub fn total_markers(&self) -> u32 {
        self.markers.iter().map(|&m| m as u32).sum()
    }

    /// The same world with the hero moved to `(row, col)` facing `dir`.
    pub fn with_hero(
        mut self,
        row: usize,
        col: usize,
        dir: Direction,
    ) -> Result<World, KarelError> {
        if row >= self.rows || col >= self.cols {
            return Err(KarelError::invalid(format!(
                "hero ({row}, {col}) is outside the {} x {} interior",
                self.rows, self.cols
            )));
        }
        if self.walls[row * self.cols + col] {
            return Err(KarelError::invalid(format!(
                "hero ({row}, {col}) stands on a wall"
            )));
        }
        self.hero = (row, col);
        self.dir = dir;
        Ok(self)
    }

    /// The same world with `bag` markers in the bag.
    pub fn with_bag(mut self, bag: u32) -> World {
        self.bag = bag;
        self
    }

    /// The same world with `count` markers on `(row, col)`.
    pub fn with_markers(mut self, row: usize, col: usize, count: u8) -> Result<World, KarelError> {
        let i = self.checked_index(row, col)?;
        if self.walls[i] && count > 0 {
            return Err(KarelError::invalid(format!(
                "cell ({row}, {col}) is a wall and cannot hold markers"
            )));
        }
        self.markers[i] = count;
        Ok(self)
    }

    /// The same world with a wall on `(row, col)` (whose markers are then gone).
    pub fn with_wall(mut self, row: usize, col: usize) -> Result<World, KarelError> {
        let i = self.checked_index(row, col)?;
        if self.hero == (row, col) {
            return Err(KarelError::invalid(format!(
                "cannot put a wall on the hero's cell ({row}, {col})"
            )));
        }
        self.walls[i] = true;
        self.markers[i] = 0;
        Ok(self)
    }

    fn checked_index(&self, row: usize, col: usize) -> Result<usize, KarelError> {
        if row < self.rows && col < self.cols {
            Ok(row * self.cols + col)
        } else {
            Err(KarelError::invalid(format!(
                "cell ({row}, {col}) is outside the {} x {} interior",
                self.rows, self.cols
            )))
        }
    }

    fn index(&self, row: isize, col: isize) -> Option<usize> {
        let inside =
            row >= 0 && col >= 0 && (row as usize) < self.rows && (col as usize) < self.cols;
        inside.then(|| row as usize * self.cols + col as usize)
    }

    /// The cell next to the hero in direction `dir`, if it is inside and not a wall.
    #[inline]
    pub(crate) fn open_neighbour(&self, dir: Direction) -> Option<(usize, usize)> {
        let (r, c) = self.hero;
        let next = match dir {
            Direction::N => (r.wrapping_sub(1), c),
            Direction::E => (r, c + 1),
            Direction::S => (r + 1, c),
            Direction::W => (r, c.wrapping_sub(1)),
        };
        let inside = next.0 < self.rows && next.1 < self.cols;
        (inside && !self.walls[next.0 * self.cols + next.1]).then_some(next)
    }

    #[inline]
    pub(crate) fn hero_index(&self) -> usize {
        self.hero.0 * self.cols + self.hero.1
    }

    #[inline]
    pub(crate) fn set_hero(&mut self, cell: (usize, usize)) {
        self.hero = cell;
    }

    #[inline]
    pub(crate) fn set_direction(&mut self, dir: Direction) {
        self.dir = dir;
    }

    #[inline]
    pub(crate) fn markers_mut(&mut self) -> &mut [u8] {
        &mut self.markers
    }

    /// Makes interior cell `i` a wall (its markers go, as a wall holds none) or opens it;
    /// the hero's cell is never walled. For tasks that change the map as they are played.
    pub(crate) fn set_wall(&mut self, i: usize, wall: bool) {
        if i < self.walls.len() && i != self.hero_index() {
            self.walls[i] = wall;
            if wall {
                self.markers[i] = 0;
            }
        }
    }

    #[inline]
    pub(crate) fn bag_mut(&mut self) -> &mut u32 {
        &mut self.bag
    }
}

fn check_size(rows: usize, cols: usize) -> Result<(), KarelError> {
    if (1..=MAX_SIDE).contains(&rows) && (1..=MAX_SIDE).contains(&cols) {
        Ok(())
    } else {
        Err(KarelError::invalid(format!(
            "interior size must be between 1 x 1 and {MAX_SIDE} x {MAX_SIDE}, got {rows} x {cols}"
        )))
    }
}

impl fmt::Display for World {
    /// The ASCII grid of [`World::to_ascii`].
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.to_ascii())
    }
}
