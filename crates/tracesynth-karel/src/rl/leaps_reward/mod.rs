//! The rewards of the LEAPS / KAREL-HARD tasks: prog_policies' `get_reward` state machines
//! (`prog_policies/karel_tasks/*.py`), called after each primitive action with the world
//! after it, returning `(terminated, reward)`.
//!
//! A [`LeapsReward`] is built from the episode's start world, from which it derives what
//! prog_policies keeps from generation, so that any world of the task (a generated one, or
//! one given to the env) gets its reward state:
//!
//! | task | derived from the start world |
//! |---|---|
//! | StairClimber | the goal: the marker's cell; the valid cells: the staircase band of the size (stair cells `r + c = H - 1`, the cells above `r + c = H - 2`, border-included coordinates); the initial distance: hero to goal |
//! | Maze | the goal: the marker's cell; the initial distance: hero to goal |
//! | TopOff | the cells to top off: those holding markers, `m` their number |
//! | FourCorners | the four interior corners of the size |
//! | Harvester | the denominator `(H-2)(W-2)`, as prog_policies computes it |
//! | CleanHouse | the denominator: the world's total markers (11 when generated) |
//! | DoorKey | the key: the marker left of the wall column `ceil(W/2)`; the goal: the marker right of it; the door: that column's rows 2 and 3 |
//! | OneStroke, Seeder | the hero's start cell and `(H-2)(W-2)` |
//! | Snake | the food: the marker's cell; later food from the [`RandomState`] given |
//!
//! Tasks that change the world do so here: DoorKey opens its door when the key is taken,
//! OneStroke walls each cell the hero leaves. Snake's body and later food exist only in what
//! the observation shows ([`LeapsReward::overlay`]); the world's markers keep only the
//! initial food, as prog_policies' marker grid does (sensors and the WHILE guard never see
//! the body or later food there).

use crate::language::error::KarelError;
use crate::language::world::{Direction, World};
use crate::rl::leaps_world::{door_column, LeapsKind, LeapsTask, MAX_DRAWS};
use crate::rl::random_state::RandomState;

/// prog_policies' `crash_penalty`: the reward of a step that fails the task.
pub const FAILURE: f64 = -1.0;

/// Snake's longest body: 2 plus the 20 foods, plus the cell appended before the tail is cut.
const SNAKE_CELLS: usize = 23;

/// A task's reward state over one episode.
#[derive(Clone, Debug)]
pub struct LeapsReward {
    sparse: bool,
    state: State,
}

#[derive(Clone, Debug)]
enum State {
    /// StairClimber (with its valid band) and Maze (none).
    Distance {
        goal: (usize, usize),
        initial: usize,
        previous: usize,
        band: Option<usize>,
    },
    TopOff {
        cells: Vec<usize>,
        correct: u32,
    },
    FourCorners {
        corners: [usize; 4],
        correct: u32,
    },
    /// Harvester and CleanHouse.
    Harvest {
        initial: u32,
        previous: u32,
    },
    DoorKey {
        key: usize,
        goal: usize,
        door: [usize; 2],
        locked: bool,
    },
    OneStroke {
        previous: usize,
        visited: u32,
        cells: u32,
    },
    Seeder {
        cells: u32,
        previous: u32,
    },
    Snake(Box<Snake>),
}

/// Snake's state: the body (oldest cell first, the head last), its length limit, the food
/// and what the observation shows of each cell's markers.
#[derive(Clone, Debug)]
struct Snake {
    body: [usize; SNAKE_CELLS],
    len: usize,
    size: usize,
    food: Option<usize>,
    rng: RandomState,
    cols: usize,
    /// Per cell, prog_policies' marker planes 5..=15 of its state tensor as bits 0..=10:
    /// Snake writes planes 5 and 6 there and never the marker grid, and a pick or put then
    /// moves the one plane the grid's count names, so a cell can show several planes.
    planes: Vec<u16>,
    /// The world's marker counts as of the last step, to tell a pick or put on the hero's cell.
    grid: Vec<u8>,
}

/// Snake's writes to a cell's marker planes: one marker (plane 6 on, 5 off), or none.
const SHOW_ONE: (u16, u16) = (0b10, 0b01);
const SHOW_NONE: (u16, u16) = (0b01, 0b10);

fn manhattan(a: (usize, usize), b: (usize, usize)) -> usize {
    a.0.abs_diff(b.0) + a.1.abs_diff(b.1)
}

fn marked(world: &World) -> impl Iterator<Item = usize> + '_ {
    (0..world.markers().len()).filter(|&i| world.markers()[i] > 0)
}

fn cell_of(world: &World, i: usize) -> (usize, usize) {
    (i / world.cols(), i % world.cols())
}

impl LeapsReward {
    /// The reward state of an episode of `task` starting in `world`; `rng` continues the
    /// instance's random state (only Snake draws from it). Errors when the world lacks what
    /// the task needs (a marker to reach, a key and a goal).
    pub fn new(
        task: LeapsTask,
        world: &World,
        rng: RandomState,
    ) -> Result<LeapsReward, KarelError> {
        let need =
            |what: &str| KarelError::invalid(format!("a {} world needs {what}", task.name()));
        let (rows, cols) = (world.rows(), world.cols());
        task.check_size((rows + 2, cols + 2))?;
        let cells = (rows * cols) as u32;
        let state = match task.kind {
            LeapsKind::StairClimber | LeapsKind::Maze => {
                let goal = marked(world).next().ok_or_else(|| need("a marker"))?;
                let goal = cell_of(world, goal);
                let initial = manhattan(world.hero(), goal);
                if initial == 0 {
                    return Err(need("its hero off the marker"));
                }
                // Interior (r, c) is prog_policies' (r + 1, c + 1): the stair cells have
                // r + c = H - 3 = rows - 1 here.
                let band = (task.kind == LeapsKind::StairClimber).then_some(rows - 1);
                State::Distance {
                    goal,
                    initial,
                    previous: initial,
                    band,
                }
            }
            LeapsKind::TopOff if world.total_markers() == 0 => return Err(need("a marker")),
            LeapsKind::TopOff => State::TopOff {
                cells: marked(world).collect(),
                correct: 0,
            },
            LeapsKind::CleanHouse if world.total_markers() == 0 => return Err(need("a marker")),
            LeapsKind::FourCorners => State::FourCorners {
                corners: [0, (rows - 1) * cols, cols - 1, rows * cols - 1],
                correct: 0,
            },
            LeapsKind::Harvester | LeapsKind::CleanHouse => {
                let initial = if task.kind == LeapsKind::Harvester {
                    cells
                } else {
                    world.total_markers()
                };
                State::Harvest {
                    initial,
                    previous: initial,
                }
            }
            LeapsKind::DoorKey => {
                let wall = door_column(cols + 2) - 1;
                let key = marked(world).find(|&i| i % cols < wall);
                let goal = marked(world).find(|&i| i % cols > wall);
                State::DoorKey {
                    key: key.ok_or_else(|| need("a key marker left of the door"))?,
                    goal: goal.ok_or_else(|| need("a goal marker right of the door"))?,
                    door: [cols + wall, 2 * cols + wall],
                    locked: true,
                }
            }
            LeapsKind::OneStroke => State::OneStroke {
                previous: world.hero_index(),
                visited: 0,
                cells,
            },
            LeapsKind::Seeder => State::Seeder { cells, previous: 0 },
            LeapsKind::Snake => {
                let mut body = [0; SNAKE_CELLS];
                body[0] = world.hero_index();
                State::Snake(Box::new(Snake {
                    body,
                    len: 1,
                    size: 2,
                    food: marked(world).next(),
                    rng,
                    cols,
                    planes: (world.markers().iter()).map(|&m| 1 << m.min(10)).collect(),
                    grid: world.markers().to_vec(),
                }))
            }
        };
        Ok(LeapsReward {
            sparse: task.sparse,
            state,
        })
    }

    /// The step's `(terminated, reward)` for `world`, the world after a primitive action;
    /// DoorKey and OneStroke change `world` as prog_policies changes its state.
    pub fn reward(&mut self, world: &mut World) -> (bool, f64) {
        let sparse = self.sparse;
        match &mut self.state {
            State::Distance {
                goal,
                initial,
                previous,
                band,
            } => distance(world, *goal, *initial, previous, *band, sparse),
            State::TopOff { cells, correct } => top_off(world, cells, correct, sparse),
            State::FourCorners { corners, correct } => {
                four_corners(world, corners, correct, sparse)
            }
            State::Harvest { initial, previous } => harvest(world, *initial, previous, sparse),
            State::DoorKey {
                key,
                goal,
                door,
                locked,
            } => door_key(world, *key, *goal, *door, locked),
            State::OneStroke {
                previous,
                visited,
                cells,
            } => one_stroke(world, previous, visited, *cells),
            State::Seeder { cells, previous } => seeder(world, *cells, previous),
            State::Snake(snake) => snake.step(world),
        }
    }

    /// Rewrites an observation of the world (channels first, on a `canvas` of `(rows, cols)`
    /// interior cells, the border around it) with what prog_policies' state tensor shows and
    /// its marker grid does not: Snake's body and food, as one marker, and an eaten or cut-off
    /// cell as none, with the planes of picks and puts on such cells as prog_policies moves
    /// them. Other tasks' observations are the world's. A buffer smaller than 16 planes of the
    /// canvas is left as it is.
    pub fn overlay(&self, canvas: (usize, usize), obs: &mut [u8]) {
        let State::Snake(snake) = &self.state else {
            return;
        };
        let w = canvas.1 + 2;
        let plane = (canvas.0 + 2) * w;
        if obs.len() < 16 * plane
            || snake.cols > canvas.1
            || snake.planes.len() > canvas.0 * canvas.1
        {
            return;
        }
        let cols = snake.cols;
        for (i, &bits) in snake.planes.iter().enumerate() {
            let cell = (i / cols + 1) * w + i % cols + 1;
            for k in 0..11 {
                obs[(5 + k) * plane + cell] = u8::from(bits >> k & 1 == 1);
            }
        }
    }
}

fn distance(
    world: &World,
    goal: (usize, usize),
    initial: usize,
    previous: &mut usize,
    band: Option<usize>,
    sparse: bool,
) -> (bool, f64) {
    let hero = world.hero();
    let now = manhattan(hero, goal);
    let reached = hero == goal;
    // StairClimber's valid cells: on the stairs (r + c = band) or one above (band - 1),
    // at interior columns 0..cols and 0..cols-1 respectively.
    let outside = band.is_some_and(|b| {
        let s = hero.0 + hero.1;
        !((s == b && hero.1 < world.cols()) || (s + 1 == b && hero.1 + 1 < world.cols()))
    });
    let dense = (*previous as f64 - now as f64) / initial as f64;
    *previous = now;
    match (sparse, reached, outside) {
        (true, true, _) => (true, 1.0),
        (true, false, true) => (true, FAILURE),
        (true, false, false) => (false, 0.0),
        (false, _, true) => (true, FAILURE),
        (false, reached, false) => (reached, dense),
    }
}

fn top_off(world: &World, cells: &[usize], correct: &mut u32, sparse: bool) -> (bool, f64) {
    let m = cells.len() as u32;
    let mut now = 0;
    for &i in cells {
        match world.markers()[i] {
            0 => return (true, FAILURE),
            2 => now += 1,
            _ => {}
        }
    }
    let extra = world.total_markers() > now + m;
    let dense = (f64::from(now) - f64::from(*correct)) / f64::from(m);
    *correct = now;
    let done = now == m;
    if sparse {
        // prog_policies' TopOffSparse tests completion after the failure, so completion
        // wins when both hold.
        match (done, extra) {
            (true, _) => (true, 1.0),
            (false, true) => (true, FAILURE),
            (false, false) => (false, 0.0),
        }
    } else if extra {
        (true, FAILURE)
    } else {
        (done, dense)
    }
}

fn four_corners(
    world: &World,
    corners: &[usize; 4],
    correct: &mut u32,
    sparse: bool,
) -> (bool, f64) {
    let now = corners.iter().filter(|&&i| world.markers()[i] > 0).count() as u32;
    let dense = (f64::from(now) - f64::from(*correct)) / 4.0;
    *correct = now;
    if world.total_markers() > now {
        (true, FAILURE)
    } else if now == 4 {
        (true, if sparse { 1.0 } else { dense })
    } else {
        (false, if sparse { 0.0 } else { dense })
    }
}

fn harvest(world: &World, initial: u32, previous: &mut u32, sparse: bool) -> (bool, f64) {
    let now = world.total_markers();
    let dense = (f64::from(*previous) - f64::from(now)) / f64::from(initial);
    let put = now > *previous;
    // The sparse classes never update previous_number_of_markers: it stays the initial count.
    if !sparse {
        *previous = now;
    }
    if put {
        (true, FAILURE)
    } else if now == 0 {
        (true, if sparse { 1.0 } else { dense })
    } else {
        (false, if sparse { 0.0 } else { dense })
    }
}

fn door_key(
    world: &mut World,
    key: usize,
    goal: usize,
    door: [usize; 2],
    locked: &mut bool,
) -> (bool, f64) {
    let total = world.total_markers();
    if *locked {
        if total > 2 {
            (true, FAILURE)
        } else if world.markers()[key] == 0 {
            *locked = false;
            door.iter().for_each(|&i| world.set_wall(i, false));
            (false, 0.5)
        } else {
            (false, 0.0)
        }
    } else if total > 1 {
        (
            true,
            if world.markers()[goal] == 2 {
                0.5
            } else {
                FAILURE
            },
        )
    } else if total == 0 {
        (true, FAILURE)
    } else {
        (false, 0.0)
    }
}

fn one_stroke(
    world: &mut World,
    previous: &mut usize,
    visited: &mut u32,
    cells: u32,
) -> (bool, f64) {
    let now = world.hero_index();
    let mut reward = 0.0;
    if now != *previous {
        *visited += 1;
        reward = 1.0 / f64::from(cells);
        world.set_wall(*previous, true);
    }
    *previous = now;
    (*visited == cells, reward)
}

fn seeder(world: &World, cells: u32, previous: &mut u32) -> (bool, f64) {
    let now = world.total_markers();
    let dense = (f64::from(now) - f64::from(*previous)) / f64::from(cells);
    let picked = now < *previous;
    *previous = now;
    if world.markers().iter().any(|&m| m > 1) || picked {
        (true, FAILURE)
    } else {
        (now == cells, dense)
    }
}

impl Snake {
    fn show(&mut self, cell: usize, (on, off): (u16, u16)) {
        self.planes[cell] = (self.planes[cell] | on) & !off;
    }

    /// A pick or put since the last step moves one plane of the hero's cell, from the old
    /// count's to the new count's, as prog_policies' `pick_marker` and `put_marker` do.
    fn follow_marker_change(&mut self, world: &World) {
        let cell = world.hero_index();
        let (old, new) = (self.grid[cell], world.markers()[cell]);
        if old != new {
            let (from, to) = (1u16 << old.min(10), 1u16 << new.min(10));
            self.show(cell, (to, from));
            self.grid[cell] = new;
        }
    }

    fn step(&mut self, world: &World) -> (bool, f64) {
        self.follow_marker_change(world);
        let head = world.hero_index();
        let mut terminated = false;
        let mut reward = 0.0;
        if self.food == Some(head) {
            // Saturating: after the 20th food the episode has ended, and a caller that
            // steps on must not grow the body past its array.
            self.size = (self.size + 1).min(22);
            self.show(head, SHOW_NONE);
            reward = 1.0 / 20.0;
            if self.size == 22 {
                terminated = true;
            } else {
                self.food = self.draw_food(world);
                // Food that cannot be placed ends the episode (see MAX_DRAWS).
                terminated = self.food.is_none();
            }
        }
        let last = self.body[self.len - 1];
        if self.body[..self.len - 1].contains(&head) {
            return (true, FAILURE);
        }
        if head != last {
            self.show(last, SHOW_ONE);
            self.body[self.len] = head;
            self.len += 1;
            if self.len > self.size {
                self.show(self.body[0], SHOW_NONE);
                self.body.copy_within(1..self.len, 0);
                self.len -= 1;
            }
        }
        (terminated, reward)
    }

    /// prog_policies' new food: a uniform interior cell that is neither a wall nor the hero
    /// facing East (its test reads the East channel only), at most [`MAX_DRAWS`] draws.
    fn draw_food(&mut self, world: &World) -> Option<usize> {
        let (rows, cols) = (world.rows(), world.cols());
        for _ in 0..MAX_DRAWS {
            let r = self.rng.randint(1, rows as i64 + 1) as usize - 1;
            let c = self.rng.randint(1, cols as i64 + 1) as usize - 1;
            let east_hero = world.hero() == (r, c) && world.direction() == Direction::E;
            if !east_hero && !world.is_wall(r as isize, c as isize) {
                let i = r * cols + c;
                self.show(i, SHOW_ONE);
                return Some(i);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests;
