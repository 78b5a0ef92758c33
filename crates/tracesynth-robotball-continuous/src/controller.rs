//! Grid programs in the continuous world: each primitive runs as a closed-loop controller,
//! and a [`Driver`] runs a whole program, a primitive at a time, as a policy.
//!
//! - `moveRight`, `moveDown`, `moveLeft`, `moveUp` drive the robot to the centre of the next
//!   cell (a dead-beat velocity command, saturated at full speed); at the wall they do
//!   nothing, as on the grid.
//! - `grab` approaches the ball with the gripper closed until the world takes it and the
//!   ball has settled under the gripper's centre; it does nothing when the ball is not on the robot's cell or is held already.
//! - `drop` holds still until the ball is at rest, then opens the gripper; it does nothing
//!   when nothing is held.
//!
//! A controller that has not finished after [`Controller::timeout`] env steps fails, and the
//! driver's run with it. Conditions are read from the [`Abstraction`] of the world as the
//! controllers leave it, so the program sees the grid state its primitives reached.
//!
//! ```
//! use tracesynth_robotball::{GridDomain, GridState};
//! use tracesynth_robotball_continuous::controller::{Drive, Driver};
//! use tracesynth_robotball_continuous::{physics::ContinuousWorld, TaskSet};
//! let params = TaskSet::standard().world;
//! let domain = GridDomain::new();
//! let program = domain.parse_tree("(grab; WHILE(notAtRight, moveRight); drop)").unwrap();
//! let start = GridState { robot: (1, 2), ball: (1, 2), holds: false, size: 5 };
//! let mut world = ContinuousWorld::new(&params, &start, [0.1, -0.2, -0.1, 0.15]);
//! let mut driver = Driver::new(&domain, &program, &params, &world.sample(), start.size);
//! while let Drive::Act(action) = driver.act(&world.sample()) {
//!     world.step(action);
//! }
//! assert_eq!(driver.act(&world.sample()), Drive::Finished);
//! let end = driver.state();
//! assert_eq!((end.ball, end.holds), ((4, 2), false), "the ball lies on the right wall");
//! ```

use crate::abstraction::Abstraction;
use crate::physics::Sample;
use crate::world::WorldParams;
use tracesynth_grammar::Program;
use tracesynth_robotball::cursor::{GridCursor, Next};
use tracesynth_robotball::{GridDomain, GridState, Primitive};

/// How close to a cell centre a move ends, as a share of the cell's side.
pub const ARRIVAL: f32 = 0.03;

/// How far from the gripper's centre a held ball may be and count as settled, as a share of
/// the cell's side.
pub const SETTLED: f32 = 0.05;

/// One primitive in progress.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controller {
    /// The primitive.
    pub primitive: Primitive,
    /// A move's target, the centre of the cell it goes to.
    target: Option<[f32; 2]>,
    /// Env steps taken.
    pub steps: u32,
    /// Env steps allowed: three times a one-cell move at full speed, plus 10.
    pub timeout: u32,
}

/// What a controller or a driver does on this step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Drive {
    /// Take this action, `[vx, vy, grip]`.
    Act([f32; 3]),
    /// The primitive (or the program) is done.
    Finished,
    /// A controller timed out, or the program failed on the grid's terms (a `WHILE` past
    /// its cap, the primitive budget spent).
    Failed(Failure),
}

/// Why a run failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Failure {
    /// This primitive's controller ran out of steps.
    Timeout(Primitive),
    /// The program itself failed ([`Next::Failed`]).
    Program,
}

/// Whether a held ball has come to rest under the gripper's centre, so that letting it go or
/// moving off leaves it where the grid says.
fn settled(now: &Sample, params: &WorldParams) -> bool {
    let off = (now.ball[0] - now.robot[0]).hypot(now.ball[1] - now.robot[1]);
    let speed = (now.ball[2] - now.robot[2]).hypot(now.ball[3] - now.robot[3]);
    off < SETTLED * params.cell && speed < crate::env::REST_SPEED
}

fn grip(holding: bool) -> f32 {
    if holding {
        1.0
    } else {
        -1.0
    }
}

fn centre(cell: (u8, u8), side: f32) -> [f32; 2] {
    [
        (f32::from(cell.0) + 0.5) * side,
        (f32::from(cell.1) + 0.5) * side,
    ]
}

impl Controller {
    /// The controller of `primitive` from grid state `state`.
    pub fn new(primitive: Primitive, state: &GridState, params: &WorldParams) -> Controller {
        let moved = primitive.apply(*state).robot;
        let is_move = !matches!(primitive, Primitive::Grab | Primitive::Drop);
        let per_cell = params.cell / (params.max_speed * params.dt);
        Controller {
            primitive,
            target: (is_move && moved != state.robot).then(|| centre(moved, params.cell)),
            steps: 0,
            timeout: (3.0 * per_cell).ceil() as u32 + 10,
        }
    }

    /// This step's action, given the world now and its grid state.
    pub fn act(&mut self, now: &Sample, state: &GridState, params: &WorldParams) -> Drive {
        let action = match self.primitive {
            Primitive::Grab if state.holds || state.ball != state.robot => None,
            Primitive::Grab if now.holding && settled(now, params) => None,
            Primitive::Grab if now.holding => Some([0.0, 0.0, 1.0]),
            Primitive::Grab => Some(self.toward([now.ball[0], now.ball[1]], now, params, 1.0)),
            Primitive::Drop if !now.holding => None,
            Primitive::Drop if !settled(now, params) => Some([0.0, 0.0, 1.0]),
            Primitive::Drop => Some([0.0, 0.0, -1.0]),
            _ => self.target.and_then(|t| {
                let far = (t[0] - now.robot[0]).abs().max((t[1] - now.robot[1]).abs());
                (far > ARRIVAL * params.cell)
                    .then(|| self.toward(t, now, params, grip(now.holding)))
            }),
        };
        let Some(action) = action else {
            return Drive::Finished;
        };
        if self.steps == self.timeout {
            return Drive::Failed(Failure::Timeout(self.primitive));
        }
        self.steps += 1;
        Drive::Act(action)
    }

    /// The velocity command that reaches `target` in one step, saturated at full speed.
    fn toward(&self, target: [f32; 2], now: &Sample, params: &WorldParams, grip: f32) -> [f32; 3] {
        let gain = 1.0 / (params.max_speed * params.dt);
        [
            ((target[0] - now.robot[0]) * gain).clamp(-1.0, 1.0),
            ((target[1] - now.robot[1]) * gain).clamp(-1.0, 1.0),
            grip,
        ]
    }
}

/// A grid program driving the continuous robot: the program's cursor, the controller of the
/// primitive in progress, and the abstraction that gives conditions their grid state.
#[derive(Clone, Debug)]
pub struct Driver {
    params: WorldParams,
    cursor: GridCursor,
    abstraction: Abstraction,
    active: Option<Controller>,
    end: Option<Drive>,
}

impl Driver {
    /// A driver at the start of `program` in a world of side `size` that is now at `now`.
    pub fn new(
        domain: &GridDomain,
        program: &Program,
        params: &WorldParams,
        now: &Sample,
        size: u8,
    ) -> Driver {
        Driver {
            params: *params,
            cursor: GridCursor::new(domain, program),
            abstraction: Abstraction::new(
                size,
                params.cell,
                now.robot_position(),
                now.ball_position(),
            ),
            active: None,
            end: None,
        }
    }

    /// This step's action, or how the program ended (every later call returns the same).
    pub fn act(&mut self, now: &Sample) -> Drive {
        if let Some(end) = self.end {
            return end;
        }
        let state = self
            .abstraction
            .update(now.robot_position(), now.ball_position(), now.holding);
        loop {
            let controller = match &mut self.active {
                Some(c) => c,
                None => match self.cursor.next(&state) {
                    Next::Primitive(p) => {
                        self.active.insert(Controller::new(p, &state, &self.params))
                    }
                    Next::Finished => return *self.end.insert(Drive::Finished),
                    Next::Failed => return *self.end.insert(Drive::Failed(Failure::Program)),
                },
            };
            match controller.act(now, &state, &self.params) {
                Drive::Finished => self.active = None,
                Drive::Failed(f) => return *self.end.insert(Drive::Failed(f)),
                act => return act,
            }
        }
    }

    /// The grid state the driver last saw.
    pub fn state(&self) -> GridState {
        self.abstraction.state()
    }

    /// The primitive in progress, if any.
    pub fn primitive(&self) -> Option<Primitive> {
        self.active.map(|c| c.primitive)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TaskSet;

    fn still(robot: [f32; 2], ball: [f32; 2], holding: bool) -> Sample {
        Sample {
            robot: [robot[0], robot[1], 0.0, 0.0],
            ball: [ball[0], ball[1], 0.0, 0.0],
            holding,
        }
    }

    fn grid(robot: (u8, u8), ball: (u8, u8), holds: bool) -> GridState {
        GridState {
            robot,
            ball,
            holds,
            size: 4,
        }
    }

    #[test]
    fn a_move_that_makes_no_progress_times_out() {
        let params = TaskSet::standard().world;
        let state = grid((1, 1), (3, 3), false);
        let mut c = Controller::new(Primitive::MoveRight, &state, &params);
        let now = still([1.5, 1.5], [3.5, 3.5], false);
        for _ in 0..c.timeout {
            assert_eq!(c.act(&now, &state, &params), Drive::Act([1.0, 0.0, -1.0]));
        }
        assert_eq!(
            c.act(&now, &state, &params),
            Drive::Failed(Failure::Timeout(Primitive::MoveRight))
        );
    }

    #[test]
    fn primitives_that_change_nothing_on_the_grid_do_nothing() {
        let params = TaskSet::standard().world;
        let cases = [
            (
                Primitive::MoveRight,
                grid((3, 1), (0, 0), false),
                still([3.5, 1.5], [0.5, 0.5], false),
            ),
            (
                Primitive::MoveUp,
                grid((2, 0), (0, 0), false),
                still([2.5, 0.5], [0.5, 0.5], false),
            ),
            (
                Primitive::Grab,
                grid((1, 1), (2, 1), false),
                still([1.5, 1.5], [2.5, 1.5], false),
            ),
            (
                Primitive::Drop,
                grid((1, 1), (2, 1), false),
                still([1.5, 1.5], [2.5, 1.5], false),
            ),
        ];
        for (p, state, now) in cases {
            let mut c = Controller::new(p, &state, &params);
            assert_eq!(c.act(&now, &state, &params), Drive::Finished, "{p:?}");
        }
    }

    #[test]
    fn a_move_arrives_at_the_next_cell_centre_and_a_grab_chases_the_ball() {
        let params = TaskSet::standard().world;
        let state = grid((1, 1), (1, 1), true);
        let mut c = Controller::new(Primitive::MoveDown, &state, &params);
        let near = still([1.5, 2.45], [1.5, 2.45], true);
        let Drive::Act(a) = c.act(&near, &state, &params) else {
            panic!("still moving");
        };
        assert_eq!((a[0], a[2]), (0.0, 1.0));
        assert!(
            (a[1] - 0.5).abs() < 1e-5,
            "dead-beat: 0.05 m at 0.1 m per full step: {a:?}"
        );
        let there = still([1.5, 2.49], [1.5, 2.49], true);
        assert_eq!(c.act(&there, &state, &params), Drive::Finished);
        let state = grid((1, 1), (1, 1), false);
        let mut g = Controller::new(Primitive::Grab, &state, &params);
        let apart = still([1.3, 1.5], [1.7, 1.5], false);
        assert_eq!(g.act(&apart, &state, &params), Drive::Act([1.0, 0.0, 1.0]));
    }
}
