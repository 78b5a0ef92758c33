//! The Karel environment's core: episodes of a [`ReadyTask`] stepped one primitive at a time,
//! one env ([`KarelEnv`]; a batch of them is a [`KarelVecEnv`](crate::KarelVecEnv)),
//! observations written into the caller's buffers. The Gymnasium classes of the Python package are thin wrappers over it.
//!
//! Observations are the world tensor of [`World::observation`] on a fixed canvas of
//! `rows x cols` interior cells (the task's largest world unless given): the world sits at
//! the top left and the cells beyond it are drawn as walls, so every episode's observation has
//! one shape. The bag channel is present under semantics with a finite bag.
//!
//! ```
//! use std::sync::Arc;
//! use tracesynth_karel::{Action, KarelEnv, TaskSet};
//! let task = Arc::new(TaskSet::standard().get("corridor").unwrap().clone());
//! let mut env = KarelEnv::new(task.clone(), None).unwrap();
//! env.reset(3);
//! let mut done = false;
//! while !done {
//!     let step = env.step(Action::Move);
//!     done = step.terminated || step.truncated;
//! }
//! assert_eq!(env.world(), env.goal(), "walking east reaches the corridor's end");
//! ```

use crate::language::ast::Action;
use crate::language::code::Op;
use crate::language::interp::{execute_code, run_in_place, NoTrace, Outcome};
use crate::language::semantics::BagRule;
use crate::language::world::{World, MAX_SIDE};
use crate::rl::leaps_reward::LeapsReward;
use crate::rl::task::ReadyTask;
use crate::KarelError;
use std::sync::Arc;
pub use tracesynth_harness::Step;

/// One Karel environment: an episode of a task at a time.
#[derive(Clone, Debug)]
pub struct KarelEnv {
    task: Arc<ReadyTask>,
    canvas: (usize, usize),
    bag_channel: bool,
    world: World,
    goal: World,
    steps: u32,
    potential: f64,
    /// Markers by which the world's cells differ from the goal's, kept as the hero changes
    /// its cell's markers, so a step costs no pass over the grid.
    marker_diff: u32,
    crashed: bool,
    /// The last step ended a LEAPS task's episode as a failure (its reward was the task's
    /// [`crate::rl::leaps_reward::FAILURE`]: every prog_policies failure pays it, no success does).
    failed: bool,
    /// A LEAPS task's reward state, which replaces the goal-based reward.
    leaps: Option<LeapsReward>,
}

impl KarelEnv {
    /// An env of `task` whose observations show `canvas` interior cells (`(rows, cols)`; the
    /// task's largest world when `None`). Errors when the task draws larger worlds or a side
    /// of the canvas is above [`MAX_SIDE`].
    pub fn new(
        task: Arc<ReadyTask>,
        canvas: Option<(usize, usize)>,
    ) -> Result<KarelEnv, KarelError> {
        let largest = task.max_size();
        let canvas = canvas.unwrap_or(largest);
        if canvas.0 > MAX_SIDE || canvas.1 > MAX_SIDE {
            return Err(KarelError::invalid(format!(
                "canvas is {}x{}; its sides must be at most {MAX_SIDE} (MAX_SIDE)",
                canvas.0, canvas.1
            )));
        }
        if canvas.0 < largest.0 || canvas.1 < largest.1 {
            return Err(KarelError::invalid(format!(
                "task {:?} draws worlds up to {}x{}, larger than the {}x{} canvas",
                task.name, largest.0, largest.1, canvas.0, canvas.1
            )));
        }
        let instance = task.instance(0);
        let mut env = KarelEnv {
            bag_channel: task.semantics.bag == BagRule::Finite,
            canvas,
            world: instance.world,
            goal: instance.goal,
            steps: 0,
            potential: 0.0,
            marker_diff: 0,
            crashed: false,
            failed: false,
            leaps: None,
            task,
        };
        if env.task.leaps.is_some() {
            env.reset(0);
        }
        env.start_episode();
        Ok(env)
    }

    /// The observation's shape, `(channels, rows + 2, cols + 2)` of the canvas.
    pub fn observation_shape(&self) -> (usize, usize, usize) {
        (
            crate::channels(self.bag_channel),
            self.canvas.0 + 2,
            self.canvas.1 + 2,
        )
    }

    /// Starts the episode of seed `seed` ([`ReadyTask::instance`]).
    pub fn reset(&mut self, seed: u64) {
        if self.task.leaps.is_some() {
            let (world, reward) = self.task.leaps_draw(seed);
            self.goal.clone_from(&world);
            self.world = world;
            self.leaps = Some(reward);
        } else {
            let instance = self.task.instance(seed);
            self.world = instance.world;
            self.goal = instance.goal;
        }
        self.start_episode();
    }

    /// Starts an episode in `world`: its goal is the reference program's final world, or,
    /// for a LEAPS task, the task's reward state derived from the world
    /// ([`ReadyTask::leaps_reward_for`], Snake's later food from `seed`). Errors, changing
    /// nothing, when the world does not fit the canvas or lacks what the task needs.
    pub fn reset_to(&mut self, world: World, seed: u64) -> Result<(), KarelError> {
        if world.rows() > self.canvas.0 || world.cols() > self.canvas.1 {
            return Err(KarelError::invalid(format!(
                "the world is {}x{}, larger than the env's {}x{} canvas",
                world.rows(),
                world.cols(),
                self.canvas.0,
                self.canvas.1
            )));
        }
        if self.task.leaps.is_some() {
            self.leaps = Some(self.task.leaps_reward_for(&world, seed)?);
            self.goal.clone_from(&world);
        } else {
            self.goal =
                execute_code(&self.task.code, &world, &self.task.semantics, false).final_world;
        }
        self.world = world;
        self.start_episode();
        Ok(())
    }

    fn start_episode(&mut self) {
        self.steps = 0;
        self.crashed = false;
        self.failed = false;
        self.marker_diff = (self.world.markers().iter())
            .zip(self.goal.markers())
            .map(|(x, y)| u32::from(x.abs_diff(*y)))
            .sum();
        self.potential = self.potential();
    }

    /// Performs `action` under the task's semantics and scores it.
    pub fn step(&mut self, action: Action) -> Step {
        let cell = self.world.hero_index();
        let before = self.world.markers()[cell];
        let stats = run_in_place(
            &[Op::Act(action)],
            &mut self.world,
            &self.task.semantics,
            &mut NoTrace,
        );
        self.crashed = matches!(stats.outcome, Outcome::Crashed(_));
        self.steps += 1;
        if let Some(leaps) = &mut self.leaps {
            let (done, reward) = leaps.reward(&mut self.world);
            self.failed = done && reward == crate::rl::leaps_reward::FAILURE;
            let terminated = done || self.crashed;
            return Step {
                reward,
                terminated,
                truncated: !terminated && self.steps >= self.max_steps(),
            };
        }
        let goal = self.goal.markers()[cell];
        let after = self.world.markers()[cell];
        self.marker_diff =
            self.marker_diff + u32::from(after.abs_diff(goal)) - u32::from(before.abs_diff(goal));
        self.score()
    }

    /// Idles: changes nothing but counts as a step, so it pays the task's step reward and
    /// the step limit comes nearer. A finished program's policy idles out the episode, which
    /// it could otherwise only fill with actions its program does not perform.
    pub fn idle(&mut self) -> Step {
        self.crashed = false;
        self.failed = false;
        self.steps += 1;
        self.score()
    }

    /// The reward and end flags of the step just taken.
    fn score(&mut self) -> Step {
        let reward = self.task.task.reward;
        let now = self.potential();
        let before = std::mem::replace(&mut self.potential, now);
        let (w, g) = (&self.world, &self.goal);
        let reached = self.marker_diff == 0
            && w.hero() == g.hero()
            && w.direction() == g.direction()
            && w.bag() == g.bag();
        Step {
            reward: reward.step
                + reward.shaping * (self.potential - before)
                + if reached { reward.goal } else { 0.0 },
            terminated: reached || self.crashed,
            truncated: !reached && !self.crashed && self.steps >= self.max_steps(),
        }
    }

    /// Performs `action` like [`KarelEnv::step`] and brings `obs`, this env's observation
    /// before the step, up to date by rewriting only what a primitive can change: the hero's
    /// old and new cells, and the bag plane when the bag changed.
    /// A LEAPS task's step may change walls (DoorKey, OneStroke) and what the observation
    /// shows (Snake), so its observation is rewritten whole.
    pub fn step_into(&mut self, action: Action, obs: &mut [u8]) -> Step {
        let (old_cell, old_bag) = (self.world.hero(), self.world.bag());
        let step = self.step(action);
        if self.leaps.is_some() {
            self.write_observation(obs);
            return step;
        }
        let (c, h, w) = self.observation_shape();
        let plane = h * w;
        for (r, col) in [old_cell, self.world.hero()] {
            let cell = (r + 1) * w + col + 1;
            (0..4).for_each(|d| obs[d * plane + cell] = 0);
            (5..16).for_each(|k| obs[k * plane + cell] = 0);
            let m = self.world.markers_at(r, col).min(10) as usize;
            obs[(5 + m) * plane + cell] = 1;
        }
        let (hr, hc) = self.world.hero();
        obs[self.world.direction().index() * plane + (hr + 1) * w + hc + 1] = 1;
        if c == 17 && self.world.bag() != old_bag {
            obs[16 * plane..].fill(self.world.bag().min(255) as u8);
        }
        step
    }

    /// The reward's potential: minus the hero's distance to its goal cell, minus one for a
    /// wrong direction, minus the marker differences over all cells.
    fn potential(&self) -> f64 {
        let (a, b) = (self.world.hero(), self.goal.hero());
        let distance = a.0.abs_diff(b.0)
            + a.1.abs_diff(b.1)
            + usize::from(self.world.direction() != self.goal.direction());
        -f64::from(distance as u32 + self.marker_diff)
    }

    /// Writes the observation into `out` (exactly the shape's size).
    pub fn write_observation(&self, out: &mut [u8]) {
        let written = self
            .world
            .write_padded_observation(self.bag_channel, self.canvas, out);
        assert!(written, "observation buffer size");
        if let Some(leaps) = &self.leaps {
            leaps.overlay(self.canvas, out);
        }
    }

    /// A LEAPS task's reward state in this episode.
    pub fn leaps_reward(&self) -> Option<&LeapsReward> {
        self.leaps.as_ref()
    }

    /// The world now.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The episode's goal.
    pub fn goal(&self) -> &World {
        &self.goal
    }

    /// Steps taken in this episode.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// The task's step limit: an episode is truncated when it has taken this many steps.
    pub fn max_steps(&self) -> u32 {
        self.task.task.max_steps
    }

    /// Whether the last action crashed (only under a crashing semantics).
    pub fn crashed(&self) -> bool {
        self.crashed
    }

    /// Whether the last step, if it terminated the episode, did so by success: the goal
    /// reached, or a LEAPS task's own success (not one of its failures, nor a crash).
    pub fn succeeded(&self) -> bool {
        !self.crashed && !self.failed
    }

    /// The task.
    pub fn task(&self) -> &ReadyTask {
        &self.task
    }
}

/// The primitive of an action index `0..5` (move, turnLeft, turnRight, pickMarker, putMarker).
pub fn action(index: u8) -> Result<Action, KarelError> {
    Action::ALL.get(index as usize).copied().ok_or_else(|| {
        KarelError::invalid(format!(
            "action {index} is not in 0..5 (move, turnLeft, turnRight, pickMarker, putMarker)"
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TaskSet;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn task(name: &str) -> Arc<ReadyTask> {
        Arc::new(TaskSet::standard().get(name).unwrap().clone())
    }

    #[test]
    fn a_leaps_episode_pays_the_tasks_reward_and_ends_when_it_says() {
        let t = task("StairClimberSparse");
        let mut env = KarelEnv::new(t.clone(), None).unwrap();
        assert_eq!(
            env.observation_shape(),
            (16, 12, 12),
            "the 12 x 12 canvas, no bag"
        );
        for seed in 0..16 {
            env.reset(seed);
            let mut cursor = crate::ProgramCursor::new(t.code.clone(), &t.semantics).unwrap();
            let (mut total, mut last) = (0.0, None);
            while let Some(a) = cursor.next_action(env.world()) {
                let s = env.step(a);
                total += s.reward;
                last = Some(s);
                if s.terminated {
                    break;
                }
            }
            let last = last.unwrap();
            assert!(last.terminated && !last.truncated, "seed {seed}");
            assert_eq!((total, last.reward), (1.0, 1.0), "seed {seed}");
        }
    }

    #[test]
    fn a_given_world_derives_the_reward_state_its_generation_had() {
        // Except Snake, whose later food comes from another random state.
        let names = crate::LEAPS_TASK_NAMES.iter().filter(|n| **n != "Snake");
        for name in names {
            let t = task(name);
            let mut drawn = KarelEnv::new(t.clone(), None).unwrap();
            let mut given = drawn.clone();
            let mut rng = ChaCha8Rng::seed_from_u64(7);
            for seed in 0..8 {
                drawn.reset(seed);
                given.reset_to(drawn.world().clone(), 99).unwrap();
                let (mut a, mut b) = (vec![0; obs_size(&drawn)], vec![0; obs_size(&given)]);
                drawn.write_observation(&mut a);
                given.write_observation(&mut b);
                for _ in 0..200 {
                    let action = Action::ALL[rng.random_range(0..5usize)];
                    let x = drawn.step_into(action, &mut a);
                    let y = given.step_into(action, &mut b);
                    assert_eq!(x, y, "{name} seed {seed}");
                    assert_eq!(a, b, "{name} seed {seed}");
                    if x.terminated {
                        break;
                    }
                }
            }
        }
    }

    #[test]
    fn a_world_that_does_not_fit_or_lacks_what_the_task_needs_is_refused() {
        let mut env = KarelEnv::new(task("Harvester"), None).unwrap();
        let big = World::new(7, 6).unwrap();
        assert!(env
            .reset_to(big, 0)
            .unwrap_err()
            .to_string()
            .contains("canvas"));
        assert!(env.reset_to(World::new(6, 6).unwrap(), 0).is_ok());
        let mut maze = KarelEnv::new(task("Maze"), None).unwrap();
        let e = maze.reset_to(World::new(10, 10).unwrap(), 0).unwrap_err();
        assert!(e.to_string().contains("a Maze world needs a marker"), "{e}");
    }

    #[test]
    fn the_reference_program_as_actions_reaches_the_goal_with_the_goal_reward() {
        for name in [
            "corridor",
            "harvester",
            "top-off",
            "stair-climber",
            "four-corners",
        ] {
            let t = task(name);
            let mut env = KarelEnv::new(t.clone(), None).unwrap();
            for seed in 0..10 {
                env.reset(seed);
                let actions = actions_of(&t, env.world());
                let mut last = None;
                for a in actions {
                    last = Some(env.step(a));
                }
                let last = last.unwrap();
                assert!(last.terminated && !last.truncated, "{name} seed {seed}");
                assert!(last.reward > 0.5, "the goal pays: {}", last.reward);
            }
        }
    }

    /// The primitives the reference program performs from `world`, by an independent route:
    /// the trace's consecutive states, mapped back to the action between them.
    fn actions_of(task: &ReadyTask, world: &World) -> Vec<Action> {
        let run = crate::execute_code(&task.code, world, &task.semantics, true);
        run.trace
            .windows(2)
            .map(|w| {
                Action::ALL
                    .into_iter()
                    .find(|&a| {
                        let mut x = w[0].clone();
                        run_in_place(&[Op::Act(a)], &mut x, &task.semantics, &mut NoTrace);
                        x == w[1]
                    })
                    .expect("each trace step is one action")
            })
            .collect()
    }

    fn obs_size(env: &KarelEnv) -> usize {
        let (c, h, w) = env.observation_shape();
        c * h * w
    }

    #[test]
    fn shaping_rewards_progress_and_truncation_comes_at_the_limit() {
        let t = task("corridor");
        let mut env = KarelEnv::new(t.clone(), None).unwrap();
        env.reset(1);
        let r = t.task.reward;
        let toward = env.step(Action::Move);
        assert!(
            (toward.reward - (r.step + r.shaping)).abs() < 1e-12,
            "{toward:?}"
        );
        let away = env.step(Action::TurnLeft);
        assert!(
            (away.reward - (r.step - r.shaping)).abs() < 1e-12,
            "{away:?}"
        );
        let mut last = away;
        while env.steps() < t.task.max_steps {
            last = env.step(Action::TurnLeft);
        }
        assert!(last.truncated && !last.terminated);
    }

    #[test]
    fn padded_observations_put_walls_beyond_the_world() {
        let t = task("corridor");
        let mut env = KarelEnv::new(t, Some((3, 14))).unwrap();
        env.reset(0);
        let (c, h, w) = env.observation_shape();
        assert_eq!((c, h, w), (17, 5, 16));
        let mut obs = vec![0; c * h * w];
        env.write_observation(&mut obs);
        let wall = |r: usize, col: usize| obs[4 * h * w + r * w + col] == 1;
        assert!(!wall(1, 1) && wall(2, 1) && wall(1, env.world().cols() + 1) && wall(4, 15));
        let direct = env.world().observation(true);
        let ww = env.world().cols() + 2;
        for ch in 0..c {
            for r in 0..3 {
                for col in 0..ww {
                    assert_eq!(
                        obs[ch * h * w + r * w + col],
                        direct[ch * 3 * ww + r * ww + col]
                    );
                }
            }
        }
        let small = KarelEnv::new(task("corridor"), Some((1, 5)))
            .unwrap_err()
            .to_string();
        assert!(small.contains("larger than the 1x5 canvas"), "{small}");
    }
}
