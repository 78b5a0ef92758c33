//! Tasks for the Karel environment: a world distribution, a reference program whose final
//! state is the goal, a step limit and a reward, as data (`envs/karel/tasks.json`).
//!
//! An episode is one [`Instance`] of a task: a world drawn from its [`Layout`] and the goal
//! that the reference program reaches from it. Layouts are parametrised by size ranges, so a
//! task's reference program must generalise across sizes (it needs loops or conditionals),
//! and a program synthesized from small worlds can be checked on larger ones.
//!
//! ```
//! use tracesynth_karel::TaskSet;
//! let tasks = TaskSet::standard();
//! let harvester = tasks.get("harvester").unwrap();
//! let episode = harvester.instance(7);
//! assert_eq!(episode.goal.total_markers(), 0, "the harvester picks every marker");
//! assert_eq!(episode.goal.bag(), episode.world.total_markers());
//! ```

use crate::benchmark::dataset::BenchmarkProblem;
use crate::language::ast::KarelProgram;
use crate::language::error::KarelError;
use crate::language::grammar::KarelGrammar;
use crate::language::interp::{execute_code, Outcome};
use crate::language::semantics::Semantics;
use crate::language::syntax::parse;
use crate::language::world::{Direction, World};
use crate::rl::layout::stairs;
pub use crate::rl::layout::Layout;
use crate::rl::leaps_reward::LeapsReward;
use crate::rl::leaps_world::LeapsTask;
use crate::rl::random_state::RandomState;
use crate::Op;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use tracesynth_harness::{NothingShared, TaskCodec, TaskFile, TaskTable};

/// The format name of a task file.
pub const TASKS_FORMAT: &str = "tracesynth-karel-tasks";
/// The version of the task format this library reads and writes.
pub const TASKS_VERSION: u32 = 1;

const STANDARD: &str = include_str!("../../../../envs/karel/tasks.json");
/// The LEAPS / KAREL-HARD tasks, named as prog_policies' classes; part of the standard set.
const LEAPS: &str = include_str!("../../../../envs/karel/leaps-tasks.json");

/// A task's reward: `goal` when the goal is reached, `step` every step, plus `shaping` times
/// the change in a potential: minus the hero's Manhattan distance to its goal cell, minus one
/// for a wrong direction, minus the markers by which each cell differs from the goal.
/// Potential-based shaping leaves the optimal policies unchanged (Ng et al., 1999).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reward {
    /// Paid on the step that reaches the goal.
    pub goal: f64,
    /// Paid on every step.
    pub step: f64,
    /// The weight of the potential's change.
    pub shaping: f64,
}

impl Default for Reward {
    fn default() -> Self {
        Reward {
            goal: 1.0,
            step: -0.01,
            shaping: 0.1,
        }
    }
}

/// A task: its worlds, its reference program, its step limit and reward.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Task {
    /// What the task asks, in a sentence or two.
    pub description: String,
    /// The reference program, in the thesis syntax of `grammar`.
    pub program: String,
    /// The grammar the program is in (`thesis` unless given).
    #[serde(default = "thesis")]
    pub grammar: String,
    /// The semantics preset episodes run under (`thesis` unless given).
    #[serde(default = "thesis")]
    pub semantics: String,
    /// How worlds are drawn.
    pub layout: Layout,
    /// Markers in the bag at the start.
    #[serde(default)]
    pub bag: u32,
    /// Steps after which an episode is truncated.
    pub max_steps: u32,
    /// The reward.
    #[serde(default)]
    pub reward: Reward,
}

fn thesis() -> String {
    "thesis".into()
}

/// An episode of a task: the start world and the goal the reference program reaches from it.
#[derive(Clone, Debug, PartialEq)]
pub struct Instance {
    /// The start world.
    pub world: World,
    /// The reference program's final world.
    pub goal: World,
}

/// A task made ready to run: its program compiled and its semantics resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct ReadyTask {
    /// The task as written.
    pub task: Task,
    /// Its name.
    pub name: String,
    /// The reference program.
    pub program: KarelProgram,
    /// Its flat code.
    pub code: Vec<Op>,
    /// The grammar.
    pub grammar: KarelGrammar,
    /// The semantics episodes run under.
    pub semantics: Semantics,
    /// The LEAPS task of a [`Layout::Leaps`] layout.
    pub leaps: Option<LeapsTask>,
    worlds: Vec<World>,
}

/// How many worlds a task is checked on when it is loaded.
const CHECKED_WORLDS: u64 = 32;

impl Task {
    /// Checks the task and compiles it: the program parses in its grammar, ranges are
    /// non-empty and sizes fit, and the program finishes on sampled worlds (a goal the program
    /// never reaches would make a task no policy can solve). Errors name the task and field.
    /// A LEAPS task ([`Layout::Leaps`]) has no goal world, and its program may end by its
    /// budget or a WHILE guard: for it the layout must draw worlds and rewards for them.
    pub fn ready(&self, name: &str) -> Result<ReadyTask, KarelError> {
        let at =
            |field: &str, e: String| KarelError::invalid(format!("task {name:?}, {field}: {e}"));
        let grammar =
            KarelGrammar::by_name(&self.grammar).map_err(|e| at("grammar", e.to_string()))?;
        let semantics =
            Semantics::by_name(&self.semantics).map_err(|e| at("semantics", e.to_string()))?;
        let program = parse(&self.program, &grammar).map_err(|e| at("program", e.to_string()))?;
        self.layout.check().map_err(|e| at("layout", e))?;
        if self.max_steps == 0 {
            return Err(at("max_steps", "must be at least 1".into()));
        }
        let worlds = match &self.layout {
            Layout::Worlds { worlds } => worlds
                .iter()
                .enumerate()
                .map(|(i, w)| {
                    World::from_ascii(w)
                        .map_err(|e| at(&format!("layout.worlds[{i}]"), e.to_string()))
                })
                .collect::<Result<_, _>>()?,
            _ => Vec::new(),
        };
        let leaps = match &self.layout {
            Layout::Leaps { task, size } => {
                let t = LeapsTask::by_name(task).map_err(|e| at("layout.task", e.to_string()))?;
                t.check_size(*size)
                    .map_err(|e| at("layout.size", e.to_string()))?;
                Some(t)
            }
            _ => None,
        };
        let ready = ReadyTask {
            task: self.clone(),
            name: name.to_string(),
            code: program.compile(),
            program,
            grammar,
            semantics,
            leaps,
            worlds,
        };
        if ready.leaps.is_some() {
            for seed in 0..CHECKED_WORLDS {
                ready
                    .leaps_episode(seed)
                    .map_err(|e| at("layout", format!("seed {seed}: {e}")))?;
            }
            return Ok(ready);
        }
        for seed in 0..CHECKED_WORLDS {
            let world = ready.world(seed);
            let run = execute_code(&ready.code, &world, &ready.semantics, false);
            if run.outcome != Outcome::Finished {
                return Err(at(
                    "program",
                    format!(
                        "does not finish on the layout's world of seed {seed}: {:?}",
                        run.outcome
                    ),
                ));
            }
        }
        Ok(ready)
    }
}

impl ReadyTask {
    /// The start world of seed `seed`, deterministic on every platform.
    pub fn world(&self, seed: u64) -> World {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let bag = self.task.bag;
        let draw = |rng: &mut ChaCha8Rng, (lo, hi): (usize, usize)| rng.random_range(lo..=hi);
        let world = match &self.task.layout {
            Layout::Corridor { length } => {
                let n = draw(&mut rng, *length);
                World::new(1, n).expect("checked sizes")
            }
            Layout::Row {
                length,
                marker_prob,
                markers,
            } => {
                let n = draw(&mut rng, *length);
                let mut w = World::new(1, n).expect("checked sizes");
                for c in 1..n {
                    if rng.random_bool(*marker_prob) {
                        let k = rng.random_range(markers.0..=markers.1);
                        w = w.with_markers(0, c, k).expect("an open cell");
                    }
                }
                w
            }
            Layout::Room { rows, cols } => {
                let (r, c) = (draw(&mut rng, *rows), draw(&mut rng, *cols));
                World::new(r, c)
                    .expect("checked sizes")
                    .with_hero(r - 1, 0, Direction::S)
                    .expect("in the room")
            }
            Layout::Stairs { steps } => stairs(draw(&mut rng, *steps)),
            Layout::Worlds { .. } => {
                let i = rng.random_range(0..self.worlds.len() as u32) as usize;
                return self.worlds[i].clone();
            }
            Layout::Leaps { .. } => return self.leaps_draw(seed).0,
        };
        world.with_bag(bag)
    }

    /// A LEAPS task's world of seed `seed` (instance `seed mod 2^32`) and its reward state.
    /// Errors for a task that is not a LEAPS one, or when generation gives up (see
    /// [`LeapsTask::generate`]).
    pub fn leaps_episode(&self, seed: u64) -> Result<(World, LeapsReward), KarelError> {
        let (task, size) = self.leaps_setup()?;
        let (world, rng) = task.generate(size, seed as u32)?;
        let reward = LeapsReward::new(task, &world, rng)?;
        Ok((world, reward))
    }

    /// The reward state of a LEAPS task's episode starting in `world` (a world of the task's
    /// size), Snake's later food drawn from `RandomState(seed mod 2^32)`.
    pub fn leaps_reward_for(&self, world: &World, seed: u64) -> Result<LeapsReward, KarelError> {
        let (task, _) = self.leaps_setup()?;
        LeapsReward::new(task, world, RandomState::new(seed as u32))
    }

    fn leaps_setup(&self) -> Result<(LeapsTask, (usize, usize)), KarelError> {
        match (&self.task.layout, self.leaps) {
            (Layout::Leaps { size, .. }, Some(task)) => Ok((task, *size)),
            _ => Err(KarelError::invalid(format!(
                "task {:?} is not a LEAPS task",
                self.name
            ))),
        }
    }

    /// The world and reward of [`leaps_episode`](Self::leaps_episode), or, should generation
    /// give up (a chance below e^-16), those of seed 0, which [`Task::ready`] drew.
    pub(crate) fn leaps_draw(&self, seed: u64) -> (World, LeapsReward) {
        self.leaps_episode(seed)
            .or_else(|_| self.leaps_episode(0))
            .expect("Task::ready drew seed 0")
    }

    /// The episode of seed `seed`: its world and the goal the reference program reaches. A
    /// LEAPS task has no goal world: its goal is the start world.
    pub fn instance(&self, seed: u64) -> Instance {
        let world = self.world(seed);
        if self.leaps.is_some() {
            return Instance {
                goal: world.clone(),
                world,
            };
        }
        let goal = execute_code(&self.code, &world, &self.semantics, false).final_world;
        Instance { world, goal }
    }

    /// The largest interior the layout draws, `(rows, cols)`: the env's observation size.
    pub fn max_size(&self) -> (usize, usize) {
        match &self.task.layout {
            Layout::Corridor { length } | Layout::Row { length, .. } => (1, length.1),
            Layout::Room { rows, cols } => (rows.1, cols.1),
            Layout::Stairs { steps } => (steps.1 + 1, steps.1 + 1),
            Layout::Leaps { size, .. } => (size.0 - 2, size.1 - 2),
            Layout::Worlds { .. } => self
                .worlds
                .iter()
                .fold((1, 1), |(r, c), w| (r.max(w.rows()), c.max(w.cols()))),
        }
    }
}

/// A named set of tasks, read from JSON (the format of `envs/karel/tasks.json`).
#[derive(Clone, Debug, PartialEq)]
pub struct TaskSet {
    /// The task an env runs when none is named.
    pub default: String,
    tasks: TaskTable<ReadyTask>,
}

/// Karel's tasks in the shared task file frame: nothing shared besides the tasks.
struct KarelTasks;

impl TaskCodec for KarelTasks {
    type Task = Task;
    type Ready = ReadyTask;
    type Shared = NothingShared;
    type Error = KarelError;
    const FORMAT: &'static str = TASKS_FORMAT;
    const VERSION: u32 = TASKS_VERSION;
    const WHAT: &'static str = "task file";

    fn ready(name: &str, task: &Task, _: &NothingShared) -> Result<ReadyTask, KarelError> {
        task.ready(name)
    }

    fn invalid(message: String) -> KarelError {
        KarelError::invalid(message)
    }
}

impl TaskSet {
    /// The shipped tasks (`envs/karel/tasks.json` and the LEAPS tasks of
    /// `envs/karel/leaps-tasks.json`, compiled in), read and checked once per process; the
    /// default is `tasks.json`'s.
    pub fn standard() -> TaskSet {
        static SET: std::sync::OnceLock<TaskSet> = std::sync::OnceLock::new();
        SET.get_or_init(|| {
            let mut set = TaskSet::from_json(STANDARD).expect("the shipped tasks are valid");
            let leaps = TaskSet::from_json(LEAPS).expect("the shipped LEAPS tasks are valid");
            set.tasks.extend(leaps.tasks);
            set
        })
        .clone()
    }

    /// Reads a task file, checking every task ([`Task::ready`]).
    pub fn from_json(text: &str) -> Result<TaskSet, KarelError> {
        let file = TaskFile::<KarelTasks>::from_json(text)?;
        Ok(TaskSet {
            default: file.default,
            tasks: file.tasks.into(),
        })
    }

    /// The task named `name`.
    pub fn get(&self, name: &str) -> Result<&ReadyTask, KarelError> {
        (self.tasks.find(name, ", or bench:<problem id>")).map_err(KarelError::invalid)
    }

    /// The tasks' names, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.tasks.names()
    }
}

impl ReadyTask {
    /// A benchmark problem as a task: its demonstration and held-out input worlds, drawn
    /// uniformly, and its reference program; truncated after 10 times the longest
    /// demonstration's actions.
    pub fn of_problem(problem: &BenchmarkProblem) -> Result<ReadyTask, KarelError> {
        let worlds = problem
            .examples
            .iter()
            .map(|e| &e.input)
            .chain(problem.held_out.iter().map(|h| &h.input))
            .map(World::to_ascii)
            .collect();
        let longest = problem
            .examples
            .iter()
            .map(|e| e.trace.len())
            .max()
            .unwrap_or(1) as u32;
        Task {
            description: format!(
                "benchmark problem {}: reproduce its reference program's output",
                problem.id
            ),
            program: problem.program.to_string(),
            grammar: problem.setting.grammar.name().to_string(),
            semantics: problem.setting.semantics.name.clone(),
            layout: Layout::Worlds { worlds },
            bag: 0,
            max_steps: 10 * longest.max(1),
            reward: Reward::default(),
        }
        .ready(&format!("bench:{}", problem.id))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::{json, Value};
    use tracesynth_harness::fixtures::error_after_edit;

    #[test]
    fn every_shipped_task_generalises_across_its_sizes() {
        let tasks = TaskSet::standard();
        assert!(tasks.names().count() >= 5);
        // LEAPS tasks draw one size and have no goal world (tested in `leaps_tasks_...`).
        for name in tasks
            .names()
            .filter(|n| tasks.get(n).unwrap().leaps.is_none())
        {
            let task = tasks.get(name).unwrap();
            let mut sizes = std::collections::BTreeSet::new();
            for seed in 0..64 {
                let e = task.instance(seed);
                sizes.insert((e.world.rows(), e.world.cols()));
                assert_ne!(e.world, e.goal, "{name}: the goal differs from the start");
                let (r, c) = task.max_size();
                assert!(e.world.rows() <= r && e.world.cols() <= c);
            }
            assert!(sizes.len() >= 3, "{name} draws several sizes: {sizes:?}");
            assert_eq!(task.world(5), task.world(5), "seeded");
        }
    }

    #[test]
    fn leaps_tasks_are_prog_policies_classes_at_the_paper_sizes() {
        // The sizes of sample_args/paper/HC/01-10.json; the sparse variants the paper does
        // not run take their dense class's.
        let tasks = TaskSet::standard();
        for (name, size) in [
            ("StairClimber", (12, 12)),
            ("StairClimberSparse", (12, 12)),
            ("Maze", (12, 12)),
            ("MazeSparse", (12, 12)),
            ("TopOff", (12, 12)),
            ("TopOffSparse", (12, 12)),
            ("FourCorners", (12, 12)),
            ("FourCornersSparse", (12, 12)),
            ("Harvester", (8, 8)),
            ("HarvesterSparse", (8, 8)),
            ("CleanHouse", (14, 22)),
            ("CleanHouseSparse", (14, 22)),
            ("DoorKey", (8, 8)),
            ("OneStroke", (8, 8)),
            ("Seeder", (8, 8)),
            ("Snake", (8, 8)),
        ] {
            let task = tasks.get(name).unwrap();
            assert_eq!(task.leaps.unwrap().name(), name);
            assert_eq!(task.max_size(), (size.0 - 2, size.1 - 2), "{name}");
            assert_eq!(task.task.max_steps, 10_000, "{name}");
            assert_eq!(task.semantics.name, "leaps", "{name}");
            let e = task.instance(5);
            assert_eq!(e.world, e.goal, "{name}: no goal world");
            let (world, _) = task.leaps_episode(5).unwrap();
            assert_eq!(world, e.world, "{name}: the env's world is the generator's");
            assert_eq!(
                task.world(5),
                task.world(5 + (1 << 32)),
                "{name}: seeds mod 2^32"
            );
        }
    }

    #[test]
    fn a_leaps_task_with_a_bad_layout_is_refused() {
        let cases = [
            (
                r#""task": "Mazes""#,
                "layout.task: unknown LEAPS task \"Mazes\"",
            ),
            (
                r#""task": "CleanHouse""#,
                "layout.size: CleanHouse's map is fixed at 14 x 22",
            ),
        ];
        for (task, expected) in cases {
            let text = format!(
                r#"{{"format": "tracesynth-karel-tasks", "version": 1, "default": "t",
                "tasks": {{"t": {{"description": "", "program": "DEF run m( move m)",
                "grammar": "karel", "layout": {{"kind": "leaps", {task}, "size": [8, 8]}},
                "max_steps": 10}}}}}}"#
            );
            let e = TaskSet::from_json(&text).unwrap_err().to_string();
            assert!(e.contains(expected), "{expected:?} in {e:?}");
        }
    }

    #[test]
    fn layouts_draw_what_they_say() {
        let tasks = TaskSet::standard();
        let stairs = tasks.get("stair-climber").unwrap().instance(3);
        let n = stairs.world.rows() - 1;
        assert_eq!(stairs.world.hero(), (n, 0));
        assert_eq!(
            stairs.goal.hero(),
            (0, n),
            "the climber ends on the top step"
        );
        let corners = tasks.get("four-corners").unwrap().instance(4);
        let (r, c) = (corners.goal.rows() - 1, corners.goal.cols() - 1);
        for (row, col) in [(0, 0), (0, c), (r, 0), (r, c)] {
            assert_eq!(corners.goal.markers_at(row, col), 1);
        }
        assert_eq!(corners.goal.total_markers(), 4);
        let top = tasks.get("top-off").unwrap().instance(9);
        for col in 0..top.world.cols() {
            let (before, after) = (top.world.markers_at(0, col), top.goal.markers_at(0, col));
            assert_eq!(after, if before > 0 { before + 1 } else { 0 });
        }
    }

    #[test]
    fn bad_tasks_are_refused_with_the_task_and_field() {
        let refused = |edit: &dyn Fn(&mut Value), expected: &str| {
            let e = error_after_edit(STANDARD, TaskSet::from_json, edit);
            assert!(e.contains(expected), "{expected:?} in {e:?}");
        };
        refused(&|v| v["version"] = json!(2), "version 1");
        refused(
            &|v| v["tasks"]["corridor"]["program"] = json!("WHILE(frontIsClear move)"),
            "task \"corridor\", program: line 1, column 20",
        );
        refused(
            &|v| v["tasks"]["corridor"]["layout"]["length"] = json!([12, 4]),
            "task \"corridor\", layout: length",
        );
        refused(&|v| v["default"] = json!("nope"), "default task \"nope\"");
        refused(
            &|v| {
                let corridor = &mut v["tasks"]["corridor"];
                corridor["program"] = json!("WHILE(noMarkersPresent, turnLeft)");
                corridor["semantics"] = json!("karel");
            },
            "task \"corridor\", program: does not finish",
        );
    }

    #[test]
    fn a_benchmark_problem_is_a_task_over_its_worlds() {
        let data = crate::Dataset::standard();
        let problem = &data.problems[3];
        let task = ReadyTask::of_problem(problem).unwrap();
        for seed in 0..20 {
            let e = task.instance(seed);
            let known = problem
                .examples
                .iter()
                .map(|x| (&x.input, &x.output))
                .chain(problem.held_out.iter().map(|h| (&h.input, &h.output)))
                .any(|(i, o)| *i == e.world && *o == e.goal);
            assert!(
                known,
                "seed {seed} is one of the problem's worlds with its output"
            );
        }
    }
}
