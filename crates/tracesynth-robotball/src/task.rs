//! Tasks of the robot-and-ball envs as data (`envs/robotball/tasks.json`): where the robot
//! and the ball start, the goal cell the ball must be put down on, a reference program in the
//! grid DSL that solves every instance, step limits, and the continuous world's parameters.
//!
//! Places are given per coordinate: `"any"` (uniform), `"left"`/`"top"` (0),
//! `"right"`/`"bottom"` (`n - 1`), `"robot"` (the robot's coordinate) or a number. The ball is
//! either such a place or `"robot"` (on the robot's cell). Grid sides are drawn from `size`.
//!
//! ```
//! use tracesynth_robotball::TaskSet;
//! let tasks = TaskSet::standard();
//! let carry = tasks.get("carry-right").unwrap();
//! let episode = carry.instance(3);
//! assert_eq!(episode.goal.0, episode.start.size - 1, "the goal is on the right wall");
//! assert_eq!(episode.start.ball, episode.start.robot);
//! ```

use crate::error::RobotBallError;
use crate::{execute, GridDomain, GridState};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use tracesynth_grammar::Program;

/// The format name of a task file.
pub const TASKS_FORMAT: &str = "tracesynth-robotball-tasks";
/// The version of the task format this library reads.
pub const TASKS_VERSION: u32 = 1;
/// Sampled instances on which a task's reference program must reach the goal.
pub const CHECKED_INSTANCES: u64 = 32;
/// Draws of an instance before one that starts solved is kept.
pub const MAX_DRAWS: usize = 64;

const STANDARD: &str = include_str!("../../../envs/robotball/tasks.json");

/// One coordinate of a place.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Coord {
    /// A fixed index.
    At(u8),
    /// `"any"`, `"left"`, `"top"`, `"right"`, `"bottom"` or `"robot"`.
    Named(Named),
}

/// The named coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Named {
    /// Uniform over the side.
    Any,
    /// 0 (x).
    Left,
    /// 0 (y).
    Top,
    /// `n - 1` (x).
    Right,
    /// `n - 1` (y).
    Bottom,
    /// The robot's coordinate.
    Robot,
}

/// A cell given per coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Place {
    /// The column.
    pub x: Coord,
    /// The row.
    pub y: Coord,
}

/// Where the ball starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum BallPlace {
    /// `"robot"`: on the robot's cell.
    OnRobot(OnRobot),
    /// A place of its own.
    At(Place),
}

/// The word `"robot"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OnRobot {
    /// On the robot's cell.
    Robot,
}

/// Episode step limits, per env.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaxSteps {
    /// Primitive steps of `RobotBallGrid-v0`.
    pub grid: u32,
    /// Physics steps of `RobotBall-v0`.
    pub continuous: u32,
}

/// A task as the file writes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Task {
    /// What the task asks, in a sentence.
    pub description: String,
    /// The grid side, an inclusive range.
    pub size: (u8, u8),
    /// Where the robot starts.
    pub robot: Place,
    /// Where the ball starts.
    pub ball: BallPlace,
    /// The cell the ball must be put down on.
    pub goal: Place,
    /// A grid-DSL program that solves every instance.
    pub program: String,
    /// Step limits.
    pub max_steps: MaxSteps,
}

/// The continuous world's physical parameters (lengths in metres, one cell is `cell`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldParams {
    /// A cell's side.
    pub cell: f32,
    /// The robot disc's radius.
    pub robot_radius: f32,
    /// The ball's radius.
    pub ball_radius: f32,
    /// The speed an action of 1 commands, per axis.
    pub max_speed: f32,
    /// The largest centre distance at which a grip takes the ball.
    pub reach: f32,
    /// The ball's linear damping (rolling resistance).
    pub ball_damping: f32,
    /// The robot's linear damping.
    pub robot_damping: f32,
    /// The ball's restitution against walls.
    pub ball_restitution: f32,
    /// The ball's friction against walls.
    pub ball_friction: f32,
    /// One env step's duration.
    pub dt: f32,
    /// Physics substeps per env step.
    pub substeps: u32,
}

/// One episode's start: the grid state and the goal cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Instance {
    /// The start.
    pub start: GridState,
    /// The cell the ball must be put down on.
    pub goal: (u8, u8),
}

/// A checked task: its file entry and its parsed reference program.
#[derive(Clone, Debug, PartialEq)]
pub struct ReadyTask {
    /// The task's name.
    pub name: String,
    /// The task.
    pub task: Task,
    /// The reference program.
    pub program: Program,
}

fn named(n: u8, robot: u8, rng: &mut ChaCha8Rng, c: Coord) -> u8 {
    match c {
        Coord::At(i) => i,
        Coord::Named(Named::Any) => rng.random_range(0..n),
        Coord::Named(Named::Left | Named::Top) => 0,
        Coord::Named(Named::Right | Named::Bottom) => n - 1,
        Coord::Named(Named::Robot) => robot,
    }
}

impl Task {
    /// The instance of seed `seed`: the same seed always gives the same instance. Draws that
    /// start solved (the ball already lying on the goal) are drawn again, up to
    /// [`MAX_DRAWS`] times; [`Task::ready`] refuses a task whose draws are mostly solved.
    pub fn instance(&self, seed: u64) -> Instance {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut episode = self.draw(&mut rng);
        for _ in 1..MAX_DRAWS {
            if !episode.solved_by(&episode.start) {
                break;
            }
            episode = self.draw(&mut rng);
        }
        episode
    }

    fn draw(&self, rng: &mut ChaCha8Rng) -> Instance {
        let n = rng.random_range(self.size.0..=self.size.1);
        let rx = named(n, 0, rng, self.robot.x);
        let ry = named(n, 0, rng, self.robot.y);
        let ball = match self.ball {
            BallPlace::OnRobot(_) => (rx, ry),
            BallPlace::At(p) => (named(n, rx, rng, p.x), named(n, ry, rng, p.y)),
        };
        let goal = (
            named(n, rx, rng, self.goal.x),
            named(n, ry, rng, self.goal.y),
        );
        Instance {
            start: GridState {
                robot: (rx, ry),
                ball,
                holds: false,
                size: n,
            },
            goal,
        }
    }

    /// Checks the task and parses its program: sides of at least 2, fixed coordinates inside
    /// the smallest grid, a robot placed without reference to itself, positive step limits,
    /// and a program that reaches the goal on [`CHECKED_INSTANCES`] sampled instances within
    /// the grid step limit. Errors name the task and the field.
    pub fn ready(&self, name: &str) -> Result<ReadyTask, RobotBallError> {
        let bad = |field: &str, why: String| {
            RobotBallError::invalid(format!("task {name:?}, {field}: {why}"))
        };
        let (lo, hi) = self.size;
        if lo < 2 || lo > hi || hi > 64 {
            return Err(bad(
                "size",
                format!("need 2 <= lo <= hi <= 64, got [{lo}, {hi}]"),
            ));
        }
        let ball = match self.ball {
            BallPlace::OnRobot(_) => None,
            BallPlace::At(p) => Some(p),
        };
        let places = [
            ("robot", Some(self.robot)),
            ("ball", ball),
            ("goal", Some(self.goal)),
        ];
        for (field, place) in places {
            for c in place.iter().flat_map(|p| [p.x, p.y]) {
                if let Coord::At(i) = c {
                    if i >= lo {
                        return Err(bad(field, format!("{i} is outside a {lo}x{lo} grid")));
                    }
                }
                if field == "robot" && c == Coord::Named(Named::Robot) {
                    return Err(bad(field, "the robot cannot be placed at itself".into()));
                }
            }
        }
        if self.max_steps.grid == 0 || self.max_steps.continuous == 0 {
            return Err(bad("max_steps", "limits must be positive".into()));
        }
        let domain = GridDomain::new();
        let program = domain
            .parse_tree(&self.program)
            .map_err(|e| bad("program", e))?;
        for seed in 0..CHECKED_INSTANCES {
            let episode = self.instance(seed);
            if episode.solved_by(&episode.start) {
                return Err(bad(
                    "goal",
                    format!("instance {seed} starts solved, draw after draw"),
                ));
            }
            let run = execute(&domain, &program, &episode.start);
            let end = run.trace.last().expect("a trace holds its start");
            let steps = run.trace.len() - 1;
            if !run.finished || !episode.solved_by(end) || steps > self.max_steps.grid as usize {
                return Err(bad(
                    "program",
                    format!(
                        "does not put the ball on the goal within {} steps from {:?} (instance {seed})",
                        self.max_steps.grid, episode
                    ),
                ));
            }
        }
        Ok(ReadyTask {
            name: name.into(),
            task: self.clone(),
            program,
        })
    }
}

impl Instance {
    /// Whether `state` has the ball lying, not held, on the goal cell.
    pub fn solved_by(&self, state: &GridState) -> bool {
        !state.holds && state.ball == self.goal
    }
}

impl ReadyTask {
    /// The instance of seed `seed` ([`Task::instance`]).
    pub fn instance(&self, seed: u64) -> Instance {
        self.task.instance(seed)
    }
}

/// A named set of tasks and the world they share (the format of `envs/robotball/tasks.json`).
#[derive(Clone, Debug, PartialEq)]
pub struct TaskSet {
    /// The task an env runs when none is named.
    pub default: String,
    /// The continuous world's parameters.
    pub world: WorldParams,
    tasks: BTreeMap<String, ReadyTask>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TaskFile {
    format: String,
    version: u32,
    default: String,
    world: WorldParams,
    tasks: BTreeMap<String, Task>,
}

impl WorldParams {
    /// Checks that every length, speed and time is positive and finite, the bodies fit in a
    /// cell, and restitution and friction are non-negative.
    pub fn check(&self) -> Result<(), RobotBallError> {
        let positive = [
            ("cell", self.cell),
            ("robot_radius", self.robot_radius),
            ("ball_radius", self.ball_radius),
            ("max_speed", self.max_speed),
            ("reach", self.reach),
            ("dt", self.dt),
        ];
        let non_negative = [
            ("ball_damping", self.ball_damping),
            ("robot_damping", self.robot_damping),
            ("ball_restitution", self.ball_restitution),
            ("ball_friction", self.ball_friction),
        ];
        let bad = |field: &str, v: f32| {
            RobotBallError::invalid(format!("world, {field}: {v} is out of range"))
        };
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(field, v));
            }
        }
        for (field, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(field, v));
            }
        }
        if 2.0 * self.robot_radius.max(self.ball_radius) >= self.cell {
            return Err(bad("robot_radius", self.robot_radius));
        }
        if self.substeps == 0 || self.substeps > 64 {
            return Err(RobotBallError::invalid(format!(
                "world, substeps: need 1 to 64, got {}",
                self.substeps
            )));
        }
        Ok(())
    }
}

impl TaskSet {
    /// The shipped tasks (`envs/robotball/tasks.json`, compiled in), read and checked once
    /// per process.
    pub fn standard() -> TaskSet {
        static SET: std::sync::OnceLock<TaskSet> = std::sync::OnceLock::new();
        SET.get_or_init(|| TaskSet::from_json(STANDARD).expect("the shipped tasks are valid"))
            .clone()
    }

    /// Reads a task file, checking the world ([`WorldParams::check`]) and every task
    /// ([`Task::ready`]).
    pub fn from_json(text: &str) -> Result<TaskSet, RobotBallError> {
        let file: TaskFile = serde_json::from_str(text)
            .map_err(|e| RobotBallError::invalid(format!("not a robot-and-ball task file: {e}")))?;
        if file.format != TASKS_FORMAT || file.version != TASKS_VERSION {
            return Err(RobotBallError::invalid(format!(
                "a task file has format {TASKS_FORMAT:?} version {TASKS_VERSION}, got {:?} version {}",
                file.format, file.version
            )));
        }
        file.world.check()?;
        let tasks = file
            .tasks
            .iter()
            .map(|(name, t)| t.ready(name).map(|r| (name.clone(), r)))
            .collect::<Result<BTreeMap<_, _>, _>>()?;
        if !tasks.contains_key(&file.default) {
            return Err(RobotBallError::invalid(format!(
                "the default task {:?} is not in the file",
                file.default
            )));
        }
        Ok(TaskSet {
            default: file.default,
            world: file.world,
            tasks,
        })
    }

    /// The task named `name`.
    pub fn get(&self, name: &str) -> Result<&ReadyTask, RobotBallError> {
        self.tasks.get(name).ok_or_else(|| {
            RobotBallError::invalid(format!(
                "unknown task {name:?}; known: {}",
                self.names().collect::<Vec<_>>().join(", ")
            ))
        })
    }

    /// The tasks' names, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.tasks.keys().map(String::as_str)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edit(f: impl FnOnce(&mut serde_json::Value)) -> Result<TaskSet, RobotBallError> {
        let mut v: serde_json::Value = serde_json::from_str(STANDARD).unwrap();
        f(&mut v);
        TaskSet::from_json(&v.to_string())
    }

    #[test]
    fn the_shipped_tasks_read_and_their_instances_follow_the_places() {
        let tasks = TaskSet::standard();
        assert_eq!(
            tasks.names().collect::<Vec<_>>(),
            ["carry-right", "carry-up", "fetch-right", "to-corner"]
        );
        let up = tasks.get("carry-up").unwrap();
        let mut sizes = std::collections::BTreeSet::new();
        let mut rows = std::collections::BTreeSet::new();
        for seed in 0..200 {
            let e = up.instance(seed);
            let n = e.start.size;
            sizes.insert(n);
            rows.insert(e.start.robot.1);
            assert!(e.start.robot.0 < n && e.start.robot.1 < n);
            assert_eq!(e.start.ball, e.start.robot);
            assert_eq!(e.goal, (e.start.robot.0, 0));
            assert_ne!(e.start.robot.1, 0, "never starts solved");
            assert!(!e.start.holds);
        }
        assert_eq!(sizes.into_iter().collect::<Vec<_>>(), [4, 5, 6, 7]);
        assert_eq!(rows.into_iter().collect::<Vec<_>>(), [1, 2, 3, 4, 5, 6]);
        assert_eq!(up.instance(9), up.instance(9));
        assert_ne!(
            (0..20).map(|s| up.instance(s)).collect::<Vec<_>>(),
            (20..40).map(|s| up.instance(s)).collect::<Vec<_>>()
        );
        let placed = serde_json::json!({"x": 1, "y": "robot"});
        let fetch: Place = serde_json::from_value(placed).unwrap();
        assert_eq!(
            (fetch.x, fetch.y),
            (Coord::At(1), Coord::Named(Named::Robot))
        );
    }

    #[test]
    fn a_program_that_misses_the_goal_is_refused_with_the_task_named() {
        let e = edit(|v| v["tasks"]["carry-right"]["program"] = "(grab; moveRight; drop)".into())
            .unwrap_err();
        assert!(e.0.contains("\"carry-right\", program"), "{e}");
        let e = edit(|v| v["tasks"]["carry-up"]["program"] = "(grab; moveUp".into()).unwrap_err();
        assert!(e.0.contains("\"carry-up\", program"), "{e}");
    }

    #[test]
    fn bad_fields_are_refused_with_their_names() {
        type Edit = fn(&mut serde_json::Value);
        let cases: [(&str, Edit); 6] = [
            ("size", |v| {
                v["tasks"]["carry-right"]["size"] = serde_json::json!([5, 4])
            }),
            ("robot", |v| {
                v["tasks"]["carry-right"]["robot"]["x"] = "robot".into()
            }),
            ("goal", |v| {
                v["tasks"]["carry-right"]["goal"]["y"] = 9.into()
            }),
            ("max_steps", |v| {
                v["tasks"]["carry-right"]["max_steps"]["grid"] = 0.into()
            }),
            ("world, dt", |v| v["world"]["dt"] = (-1.0).into()),
            ("default task", |v| v["default"] = "nope".into()),
        ];
        for (field, f) in cases {
            let e = edit(f).unwrap_err();
            assert!(e.0.contains(field), "{field}: {e}");
        }
        assert!(edit(|v| v["tasks"]["carry-right"]["ball"] = "held".into()).is_err());
        assert!(edit(|v| v["world"]["robot_radius"] = 0.6.into()).is_err());
        let solved = edit(|v| v["tasks"]["carry-up"]["goal"]["y"] = "robot".into()).unwrap_err();
        assert!(solved.0.contains("starts solved"), "{solved}");
    }

    #[test]
    fn too_few_grid_steps_are_refused() {
        let e = edit(|v| v["tasks"]["carry-right"]["max_steps"]["grid"] = 3.into()).unwrap_err();
        assert!(e.0.contains("within 3 steps"), "{e}");
    }
}
