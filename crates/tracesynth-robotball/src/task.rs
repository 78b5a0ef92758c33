//! Tasks of the robot-and-ball envs as data (`envs/robotball/tasks.json`): where the robot
//! and the ball start, the goal cell the ball must be put down on, a reference program in the
//! grid DSL that solves every instance, and step limits. The file's `world` section holds the
//! continuous world's parameters, which the grid does not read: a [`Tasks`] is generic over
//! what reads that section ([`World`]); the grid's [`TaskSet`] only requires it to be there
//! ([`Unread`]), and the continuous crate reads it as its `WorldParams`.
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
use serde::de::{DeserializeOwned, Deserializer, IgnoredAny};
use serde::{Deserialize, Serialize};
use std::marker::PhantomData;
use tracesynth_grammar::Program;
use tracesynth_harness::{TaskCodec, TaskFile, TaskTable};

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

/// What reads a task file's `world` section: the env whose world it describes, and its check.
pub trait World: Clone + std::fmt::Debug + PartialEq + DeserializeOwned {
    /// Checks the section's values; errors name the field (`world, <field>: ...`).
    fn check(&self) -> Result<(), RobotBallError>;
}

/// The `world` section as the grid reads it: required, not interpreted (the grid env has no
/// physics).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Unread;

impl<'de> Deserialize<'de> for Unread {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Unread, D::Error> {
        IgnoredAny::deserialize(d).map(|_| Unread)
    }
}

impl World for Unread {
    fn check(&self) -> Result<(), RobotBallError> {
        Ok(())
    }
}

/// A named set of tasks and the world they share (the format of `envs/robotball/tasks.json`),
/// the world read as `W`.
#[derive(Clone, Debug, PartialEq)]
pub struct Tasks<W> {
    /// The task an env runs when none is named.
    pub default: String,
    /// The world's parameters.
    pub world: W,
    tasks: TaskTable<ReadyTask>,
}

/// The task file as the grid reads it.
pub type TaskSet = Tasks<Unread>;

/// The robot-and-ball frame of the shared task-file loader: tasks made ready by
/// [`Task::ready`], the `world` section shared by them all, read as `W`.
struct Codec<W>(PhantomData<W>);

/// The top-level fields besides the frame's: the world.
#[derive(Deserialize)]
#[serde(deny_unknown_fields, bound = "W: DeserializeOwned")]
struct Shared<W> {
    world: W,
}

impl<W: World> TaskCodec for Codec<W> {
    type Task = Task;
    type Ready = ReadyTask;
    type Shared = Shared<W>;
    type Error = RobotBallError;
    const FORMAT: &'static str = TASKS_FORMAT;
    const VERSION: u32 = TASKS_VERSION;
    const WHAT: &'static str = "robot-and-ball task file";

    fn check_shared(shared: &Shared<W>) -> Result<(), RobotBallError> {
        shared.world.check()
    }

    fn ready(name: &str, task: &Task, _shared: &Shared<W>) -> Result<ReadyTask, RobotBallError> {
        task.ready(name)
    }

    fn invalid(message: String) -> RobotBallError {
        RobotBallError::invalid(message)
    }
}

impl<W: World> Tasks<W> {
    /// The shipped tasks (`envs/robotball/tasks.json`, compiled in): the tasks read and
    /// checked once per process, the world section read as `W` per call.
    pub fn standard() -> Tasks<W> {
        static SET: std::sync::OnceLock<(TaskSet, serde_json::Value)> = std::sync::OnceLock::new();
        let (set, world) = SET.get_or_init(|| {
            let set = TaskSet::from_json(STANDARD).expect("the shipped tasks are valid");
            let file: serde_json::Value = serde_json::from_str(STANDARD).expect("the file is JSON");
            (set, file["world"].clone())
        });
        let world = W::deserialize(world).expect("the shipped world is valid");
        world.check().expect("the shipped world is valid");
        Tasks {
            default: set.default.clone(),
            world,
            tasks: set.tasks.clone(),
        }
    }

    /// Reads a task file, checking the world ([`World::check`]) and every task
    /// ([`Task::ready`]).
    pub fn from_json(text: &str) -> Result<Tasks<W>, RobotBallError> {
        let file = TaskFile::<Codec<W>>::from_json(text)?;
        Ok(Tasks {
            default: file.default,
            world: file.shared.world,
            tasks: file.tasks.into(),
        })
    }

    /// The task named `name`.
    pub fn get(&self, name: &str) -> Result<&ReadyTask, RobotBallError> {
        (self.tasks.find(name, "")).map_err(RobotBallError::invalid)
    }

    /// The tasks' names, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.tasks.names()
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
    fn too_few_grid_steps_are_refused() {
        let e = edit(|v| v["tasks"]["carry-right"]["max_steps"]["grid"] = 3.into()).unwrap_err();
        assert!(e.0.contains("within 3 steps"), "{e}");
    }
}
