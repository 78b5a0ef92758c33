//! The worlds of the ten LEAPS / KAREL-HARD tasks, drawn as prog_policies draws them.
//!
//! A [`LeapsTask`] is one of prog_policies' task classes (`prog_policies/karel_tasks/*.py`,
//! named exactly as there), and [`LeapsTask::generate`] draws its instance `seed` with
//! numpy's `RandomState(seed)` ([`RandomState`]) making the same calls in the same order, so
//! instance `i` is prog_policies' `Task(seed=i)` world.
//!
//! Sizes are `(H, W)` as prog_policies counts them, the border ring included; the [`World`]
//! has the `H-2 x W-2` interior, prog_policies' cell `(r, c)` being the world's
//! `(r - 1, c - 1)`. Every task draws at any size from its smallest ([`LeapsTask::min_size`],
//! where numpy's `randint` would raise or a draw could never succeed) to `MAX_SIDE + 2`,
//! except CleanHouse, whose map is fixed at 14 x 22 as prog_policies asserts; StairClimber
//! needs `H >= W`, since for `W > H` prog_policies' staircase rows go negative and numpy's
//! indexing wraps them around.
//!
//! ```
//! use tracesynth_karel::LeapsTask;
//! let top_off = LeapsTask::by_name("TopOff").unwrap();
//! let (world, _) = top_off.generate((12, 12), 0).unwrap();
//! assert_eq!(world.total_markers(), 6, "TopOff(seed=0) marks 6 cells");
//! ```

use crate::language::error::KarelError;
use crate::language::world::{Direction, World, MAX_SIDE};
use crate::rl::random_state::RandomState;

/// Which of prog_policies' ten task families.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LeapsKind {
    /// `stair_climber.py`: climb a staircase to its marker.
    StairClimber,
    /// `maze.py`: find the marker in a perfect maze.
    Maze,
    /// `top_off.py`: put one more marker on each marked bottom-row cell.
    TopOff,
    /// `four_corners.py`: put a marker on each corner.
    FourCorners,
    /// `harvester.py`: pick every marker of a full grid.
    Harvester,
    /// `clean_house.py`: pick the 11 markers of a fixed house.
    CleanHouse,
    /// `door_key.py`: pick the key, go through the door, top off the goal.
    DoorKey,
    /// `one_stroke.py`: visit every cell once; cells left become walls.
    OneStroke,
    /// `seeder.py`: put one marker on every cell.
    Seeder,
    /// `snake.py`: eat 20 foods without biting the body.
    Snake,
}

/// A prog_policies task class: a family and its reward variant (dense, or `...Sparse`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LeapsTask {
    /// The family.
    pub kind: LeapsKind,
    /// The `...Sparse` class: reward 1 only on success.
    pub sparse: bool,
}

/// prog_policies' task class names (`prog_policies/karel_tasks/__init__.py`), in this order.
pub const LEAPS_TASK_NAMES: [&str; 16] = [
    "StairClimber",
    "StairClimberSparse",
    "Maze",
    "MazeSparse",
    "TopOff",
    "TopOffSparse",
    "FourCorners",
    "FourCornersSparse",
    "Harvester",
    "HarvesterSparse",
    "CleanHouse",
    "CleanHouseSparse",
    "DoorKey",
    "OneStroke",
    "Seeder",
    "Snake",
];

const KINDS: [(LeapsKind, bool); 16] = [
    (LeapsKind::StairClimber, false),
    (LeapsKind::StairClimber, true),
    (LeapsKind::Maze, false),
    (LeapsKind::Maze, true),
    (LeapsKind::TopOff, false),
    (LeapsKind::TopOff, true),
    (LeapsKind::FourCorners, false),
    (LeapsKind::FourCorners, true),
    (LeapsKind::Harvester, false),
    (LeapsKind::Harvester, true),
    (LeapsKind::CleanHouse, false),
    (LeapsKind::CleanHouse, true),
    (LeapsKind::DoorKey, false),
    (LeapsKind::OneStroke, false),
    (LeapsKind::Seeder, false),
    (LeapsKind::Snake, false),
];

/// CleanHouse's fixed map (`clean_house.py`), border included: `#` wall, `.` free.
const HOUSE: [&str; 14] = [
    "######################",
    "#..##########.#......#",
    "#..#..........#####.##",
    "##.#................##",
    "##........#.........##",
    "###.#.###.#..###.#.###",
    "#...#...#....#...#..##",
    "#...#...#....#...#...#",
    "#...#...#....#...##..#",
    "#...#...##..##...##.##",
    "#...#...##..##...#..##",
    "#...#...##..##...#..##",
    "#...#...##..##...#..##",
    "######################",
];

/// CleanHouse's 121 marker candidates, `(r, c)` border included, in the order prog_policies
/// shuffles them: `list(expected_marker_positions - hardcoded_invalid_marker_locations)`
/// iterates a Python set of int pairs, whose order is CPython's (3.8 on) hash-table order,
/// the same on every run. This list is that order (a test recomputes it with CPython).
const HOUSE_CANDIDATES: [(u8, u8); 121] = [
    (6, 18),
    (12, 1),
    (6, 15),
    (4, 9),
    (12, 10),
    (4, 6),
    (12, 19),
    (3, 16),
    (4, 15),
    (8, 9),
    (11, 5),
    (2, 2),
    (10, 3),
    (11, 14),
    (2, 11),
    (11, 11),
    (2, 8),
    (6, 2),
    (1, 18),
    (7, 1),
    (1, 15),
    (4, 2),
    (12, 3),
    (4, 8),
    (5, 3),
    (3, 18),
    (9, 1),
    (3, 15),
    (5, 12),
    (12, 18),
    (4, 17),
    (9, 10),
    (11, 7),
    (2, 4),
    (10, 5),
    (1, 2),
    (9, 19),
    (11, 16),
    (2, 1),
    (10, 14),
    (2, 10),
    (1, 20),
    (7, 3),
    (1, 17),
    (2, 19),
    (7, 12),
    (12, 5),
    (3, 2),
    (6, 19),
    (7, 18),
    (12, 14),
    (5, 5),
    (9, 3),
    (3, 17),
    (4, 19),
    (8, 1),
    (10, 7),
    (8, 19),
    (10, 16),
    (6, 6),
    (7, 5),
    (1, 19),
    (6, 3),
    (7, 14),
    (6, 12),
    (12, 7),
    (3, 4),
    (4, 3),
    (7, 20),
    (12, 16),
    (9, 5),
    (3, 19),
    (5, 16),
    (8, 3),
    (9, 14),
    (8, 12),
    (9, 11),
    (2, 5),
    (10, 18),
    (7, 7),
    (6, 5),
    (7, 16),
    (6, 14),
    (12, 6),
    (12, 15),
    (4, 14),
    (5, 9),
    (9, 7),
    (8, 5),
    (5, 18),
    (11, 1),
    (9, 16),
    (8, 14),
    (10, 11),
    (11, 10),
    (2, 7),
    (6, 1),
    (8, 20),
    (11, 19),
    (2, 13),
    (7, 9),
    (6, 7),
    (12, 2),
    (6, 16),
    (12, 11),
    (4, 7),
    (4, 4),
    (3, 14),
    (4, 13),
    (8, 7),
    (1, 1),
    (11, 3),
    (10, 1),
    (8, 16),
    (10, 10),
    (2, 9),
    (2, 6),
    (10, 19),
    (1, 16),
    (11, 18),
    (6, 9),
];

/// CleanHouse's start `(1, 13)` facing South, and the marker always put at `(2, 12)`.
const HOUSE_START: (usize, usize) = (1, 13);
const HOUSE_MARKER: (usize, usize) = (2, 12);

/// Draws of a rejection loop before generation gives up with an error. Every loop accepts a
/// draw with probability at least 1 / (H-2)(W-2) >= 1 / 65,025 at the sizes allowed, so
/// giving up is a chance below e^-16 per loop.
pub(crate) const MAX_DRAWS: u32 = 1 << 20;

impl LeapsTask {
    /// The class called `name` (prog_policies' spelling, see [`LEAPS_TASK_NAMES`]).
    pub fn by_name(name: &str) -> Result<LeapsTask, KarelError> {
        let i = LEAPS_TASK_NAMES.iter().position(|n| *n == name);
        let (kind, sparse) = i.map(|i| KINDS[i]).ok_or_else(|| {
            KarelError::invalid(format!(
                "unknown LEAPS task {name:?}; known: {}",
                LEAPS_TASK_NAMES.join(", ")
            ))
        })?;
        Ok(LeapsTask { kind, sparse })
    }

    /// Its prog_policies class name.
    pub fn name(&self) -> &'static str {
        let i = KINDS.iter().position(|k| *k == (self.kind, self.sparse));
        i.map_or("?", |i| LEAPS_TASK_NAMES[i])
    }

    /// The smallest `(H, W)`, border included, at which the task draws worlds.
    pub fn min_size(&self) -> (usize, usize) {
        match self.kind {
            LeapsKind::StairClimber => (4, 4),
            LeapsKind::Maze => (5, 5),
            LeapsKind::DoorKey => (5, 6),
            LeapsKind::CleanHouse => (14, 22),
            LeapsKind::OneStroke => (3, 3),
            _ => (3, 5),
        }
    }

    /// Checks `(H, W)`: at least [`min_size`](Self::min_size), at most `MAX_SIDE + 2` a side,
    /// 14 x 22 for CleanHouse and `H >= W` for StairClimber.
    pub fn check_size(&self, (h, w): (usize, usize)) -> Result<(), KarelError> {
        let (lo_h, lo_w) = self.min_size();
        let name = self.name();
        if self.kind == LeapsKind::CleanHouse && (h, w) != (14, 22) {
            return Err(KarelError::invalid(format!(
                "{name}'s map is fixed at 14 x 22 (H x W, border included), got {h} x {w}"
            )));
        }
        let top = MAX_SIDE + 2;
        if !(lo_h..=top).contains(&h) || !(lo_w..=top).contains(&w) {
            return Err(KarelError::invalid(format!(
                "size of {name} must be H in {lo_h}..={top} and W in {lo_w}..={top} (border \
                 included), got {h} x {w}"
            )));
        }
        if self.kind == LeapsKind::StairClimber && h < w {
            return Err(KarelError::invalid(format!(
                "size of {name} must have H >= W (its staircase rises one row a column), got \
                 {h} x {w}"
            )));
        }
        Ok(())
    }

    /// Instance `seed` at `size` (`(H, W)`, border included): the world and the random state
    /// after generation (Snake draws its later food from it).
    pub fn generate(
        &self,
        size: (usize, usize),
        seed: u32,
    ) -> Result<(World, RandomState), KarelError> {
        self.check_size(size)?;
        let mut rng = RandomState::new(seed);
        let mut g = Grid::bordered(size);
        match self.kind {
            LeapsKind::StairClimber => stair_climber(&mut g, &mut rng),
            LeapsKind::Maze => maze(&mut g, &mut rng)?,
            LeapsKind::TopOff => top_off(&mut g, &mut rng),
            LeapsKind::FourCorners | LeapsKind::Harvester => {
                g.hero = (g.h - 2, draw(&mut rng, 2, g.w - 2));
                if self.kind == LeapsKind::Harvester {
                    g.fill_interior(1);
                }
            }
            LeapsKind::CleanHouse => clean_house(&mut g, &mut rng),
            LeapsKind::DoorKey => door_key(&mut g, &mut rng)?,
            LeapsKind::OneStroke => {
                let col = draw(&mut rng, 1, g.w - 1);
                g.hero = (draw(&mut rng, 1, g.h - 1), col);
            }
            LeapsKind::Seeder | LeapsKind::Snake => {
                let col = draw(&mut rng, 2, g.w - 2);
                g.hero = (draw(&mut rng, 1, g.h - 1), col);
                if self.kind == LeapsKind::Snake {
                    let hero = g.hero;
                    let food = g.free_draw(&mut rng, |_, cell| cell != hero)?;
                    g.markers[food] = 1;
                }
            }
        }
        Ok((g.into_world()?, rng))
    }
}

/// `randint(low, high)` over grid indices.
fn draw(rng: &mut RandomState, low: usize, high: usize) -> usize {
    rng.randint(low as i64, high as i64) as usize
}

/// A world as prog_policies builds it: `h x w` cells, border included.
struct Grid {
    h: usize,
    w: usize,
    walls: Vec<bool>,
    markers: Vec<u8>,
    hero: (usize, usize),
    dir: Direction,
}

impl Grid {
    /// Walls on the border ring only, the hero at (1, 1) facing East.
    fn bordered((h, w): (usize, usize)) -> Grid {
        let walls = (0..h * w)
            .map(|i| {
                let (r, c) = (i / w, i % w);
                r == 0 || c == 0 || r == h - 1 || c == w - 1
            })
            .collect();
        Grid {
            h,
            w,
            walls,
            markers: vec![0; h * w],
            hero: (1, 1),
            dir: Direction::E,
        }
    }

    fn at(&self, (r, c): (usize, usize)) -> usize {
        r * self.w + c
    }

    fn fill_interior(&mut self, count: u8) {
        for i in 0..self.h * self.w {
            if !self.walls[i] {
                self.markers[i] = count;
            }
        }
    }

    /// prog_policies' loop `while not valid: ym = randint(1, H-1); xm = randint(1, W-1)`,
    /// accepting a cell where `valid(grid, cell)` holds; the cell's index. At most
    /// [`MAX_DRAWS`] draws.
    fn free_draw(
        &self,
        rng: &mut RandomState,
        valid: impl Fn(&Grid, (usize, usize)) -> bool,
    ) -> Result<usize, KarelError> {
        for _ in 0..MAX_DRAWS {
            let r = draw(rng, 1, self.h - 1);
            let c = draw(rng, 1, self.w - 1);
            if valid(self, (r, c)) {
                return Ok(self.at((r, c)));
            }
        }
        Err(KarelError::invalid(format!(
            "no valid cell in {MAX_DRAWS} draws (MAX_DRAWS)"
        )))
    }

    fn into_world(self) -> Result<World, KarelError> {
        let (rows, cols) = (self.h - 2, self.w - 2);
        let walls = interior(&self.walls, self.w);
        let markers = interior(&self.markers, self.w);
        let (r, c) = self.hero;
        World::from_parts(rows, cols, walls, markers, (r - 1, c - 1), self.dir, 0)
    }
}

/// The interior of a bordered row-major grid `w` cells wide.
fn interior<T: Copy>(grid: &[T], w: usize) -> Vec<T> {
    let h = grid.len() / w;
    (1..h - 1)
        .flat_map(|r| grid[r * w + 1..(r + 1) * w - 1].iter().copied())
        .collect()
}

fn stair_climber(g: &mut Grid, rng: &mut RandomState) {
    let (h, w) = (g.h, g.w);
    for i in 1..w - 2 {
        for c in [i + 1, i + 2] {
            let cell = g.at((h - i - 1, c));
            g.walls[cell] = true;
        }
    }
    let steps = w - 2;
    let start = draw(rng, 0, steps - 1);
    let goal = draw(rng, start + 1, steps);
    // Stair cell k is (H-2-k, 1+k): prog_policies' on_stair_positions[k].
    g.hero = (h - 2 - start, 1 + start);
    let goal = g.at((h - 2 - goal, 1 + goal));
    g.markers[goal] = 1;
}

fn maze(g: &mut Grid, rng: &mut RandomState) -> Result<(), KarelError> {
    let (h, w) = (g.h, g.w);
    g.walls.fill(true);
    let start = (h - 2, 1);
    g.hero = start;
    let s = g.at(start);
    g.walls[s] = false;
    let mut visited = vec![false; h * w];
    visited[s] = true;
    // Each cell is pushed once (when first visited), so the stack holds at most h * w cells.
    let mut stack = vec![start];
    while let Some((r, c)) = stack.pop() {
        let mut next: Vec<(usize, usize)> = Vec::with_capacity(4);
        if r > 2 {
            next.push((r - 2, c));
        }
        if r + 2 < h - 1 {
            next.push((r + 2, c));
        }
        if c > 2 {
            next.push((r, c - 2));
        }
        if c + 2 < w - 1 {
            next.push((r, c + 2));
        }
        rng.shuffle(&mut next);
        for n in next {
            let i = g.at(n);
            if !visited[i] {
                visited[i] = true;
                let between = g.at(((r + n.0) / 2, (c + n.1) / 2));
                g.walls[between] = false;
                g.walls[i] = false;
                stack.push(n);
            }
        }
    }
    let goal = g.free_draw(rng, |g, cell| !g.walls[g.at(cell)] && cell != start)?;
    g.markers[goal] = 1;
    Ok(())
}

fn top_off(g: &mut Grid, rng: &mut RandomState) {
    let row = g.h - 2;
    g.hero = (row, 1);
    let mut cells: Vec<usize> = (2..g.w - 1).collect();
    rng.shuffle(&mut cells);
    let m = draw(rng, 1, cells.len());
    for &c in &cells[..m] {
        let i = g.at((row, c));
        g.markers[i] = 1;
    }
}

fn clean_house(g: &mut Grid, rng: &mut RandomState) {
    for (r, line) in HOUSE.iter().enumerate() {
        for (c, ch) in line.bytes().enumerate() {
            g.walls[r * g.w + c] = ch == b'#';
        }
    }
    g.hero = HOUSE_START;
    g.dir = Direction::S;
    let mut cells = HOUSE_CANDIDATES;
    rng.shuffle(&mut cells);
    for &(r, c) in &cells[..10] {
        let i = g.at((r as usize, c as usize));
        g.markers[i] = 1;
    }
    let i = g.at(HOUSE_MARKER);
    g.markers[i] = 1;
}

/// DoorKey's wall column, `ceil(W / 2)` (border included).
pub(crate) fn door_column(w: usize) -> usize {
    w.div_ceil(2)
}

fn door_key(g: &mut Grid, rng: &mut RandomState) -> Result<(), KarelError> {
    let (h, w) = (g.h, g.w);
    let wall = door_column(w);
    for r in 0..h {
        let i = g.at((r, wall));
        g.walls[i] = true;
    }
    let key_row = draw(rng, 1, h - 1);
    let key = g.at((key_row, draw(rng, 1, wall)));
    let goal_row = draw(rng, 1, h - 1);
    let goal = g.at((goal_row, draw(rng, wall + 1, w - 1)));
    g.markers[key] = 1;
    g.markers[goal] = 1;
    for _ in 0..MAX_DRAWS {
        let r = draw(rng, 1, h - 1);
        let c = draw(rng, 1, wall);
        if g.markers[g.at((r, c))] == 0 {
            g.hero = (r, c);
            return Ok(());
        }
    }
    Err(KarelError::invalid(format!(
        "no valid cell in {MAX_DRAWS} draws (MAX_DRAWS)"
    )))
}

#[cfg(test)]
mod tests;
