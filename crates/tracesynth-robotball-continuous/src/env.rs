//! The env core of `RobotBall-v0`: episodes of a task in the continuous world, with the
//! observation, reward and episode end the Gymnasium env documents, and a vector of them.
//!
//! - **Observation** ([`OBSERVATION_LEN`] floats): robot `x, y, vx, vy`, ball `x, y, vx,
//!   vy`, holding (0 or 1), the goal cell's centre `x, y`, and the arena's side in cells.
//!   Velocities are clipped to `±`[`VELOCITY_BOUND`]` * max_speed` (only the joint's first
//!   pull on a grabbed ball comes near).
//! - **Reward**: the change of the potential `-(d(robot, ball) if not holding) - d(ball,
//!   goal)` (metres), `-0.01` per step, and `+10` at success (potential-based shaping: the
//!   best policy is unchanged).
//! - **Success** (terminated): the ball lies, not held, inside the goal cell, slower than
//!   [`REST_SPEED`]. **Truncated** after the task's `max_steps.continuous` steps.
//! - An episode of seed `s` is the task's instance `s`, with the robot and the ball moved
//!   off their cell centres by up to a quarter cell, drawn from `s` too.

use crate::physics::{ContinuousWorld, Sample};
use crate::world::WorldParams;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tracesynth_harness::{check_num_envs, vec_env_newtype, EnvCore, Step as VecStep, VecEnv};
use tracesynth_robotball::{Instance, ReadyTask, RobotBallError};

/// Floats in an observation.
pub const OBSERVATION_LEN: usize = 12;
/// Observed velocities are clipped to this many times the robot's top speed.
pub const VELOCITY_BOUND: f32 = 4.0;
/// A ball slower than this (m/s) lies at rest.
pub const REST_SPEED: f32 = 0.05;
/// The reward of a success.
pub const SUCCESS_REWARD: f32 = 10.0;
/// The reward of every step.
pub const STEP_REWARD: f32 = -0.01;
/// The largest start offset from a cell centre, in cells.
pub const START_JITTER: f32 = 0.25;

/// What a step returns besides the observation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// The reward.
    pub reward: f32,
    /// The episode succeeded.
    pub terminated: bool,
    /// The episode ran out of steps.
    pub truncated: bool,
}

/// One env: a task, its world parameters and the episode in progress.
pub struct ContinuousEnv {
    task: ReadyTask,
    params: WorldParams,
    instance: Instance,
    world: ContinuousWorld,
    seed: u64,
    steps: u32,
    potential: f32,
}

/// Checks an action: three finite numbers in `[-1, 1]`.
pub fn check_action(action: &[f32]) -> Result<[f32; 3], RobotBallError> {
    match action {
        &[vx, vy, grip] if action.iter().all(|a| (-1.0..=1.0).contains(a)) => Ok([vx, vy, grip]),
        _ => Err(RobotBallError::invalid(format!(
            "an action is [vx, vy, grip], each in [-1, 1]; got {action:?}"
        ))),
    }
}

/// The observation's bounds, `(low, high)`, for `task` in a world of `params`: positions in
/// `[0, n * cell]` and the goal's centre in `[cell / 2, (n - 1/2) * cell]` with `n` the task's
/// largest side, velocities within `±`[`VELOCITY_BOUND`]` * max_speed`, holding in `[0, 1]`
/// and the side within the task's sides.
pub fn observation_bounds(
    task: &ReadyTask,
    params: &WorldParams,
) -> ([f32; OBSERVATION_LEN], [f32; OBSERVATION_LEN]) {
    let (lo, hi) = task.task.size;
    let (far, c) = (f32::from(hi) * params.cell, params.cell);
    let v = VELOCITY_BOUND * params.max_speed;
    let (goal_lo, goal_hi) = (c / 2.0, far - c / 2.0);
    (
        [
            0.0,
            0.0,
            -v,
            -v,
            0.0,
            0.0,
            -v,
            -v,
            0.0,
            goal_lo,
            goal_lo,
            f32::from(lo),
        ],
        [
            far,
            far,
            v,
            v,
            far,
            far,
            v,
            v,
            1.0,
            goal_hi,
            goal_hi,
            f32::from(hi),
        ],
    )
}

impl ContinuousEnv {
    /// An env of `task` in a world of `params`, at the episode of seed 0.
    pub fn new(task: ReadyTask, params: WorldParams) -> ContinuousEnv {
        let (instance, world) = episode(&task, &params, 0);
        let mut env = ContinuousEnv {
            task,
            params,
            instance,
            world,
            seed: 0,
            steps: 0,
            potential: 0.0,
        };
        env.potential = env.potential_now();
        env
    }

    /// Starts the episode of seed `seed`.
    pub fn reset(&mut self, seed: u64) {
        (self.instance, self.world) = episode(&self.task, &self.params, seed);
        self.seed = seed;
        self.steps = 0;
        self.potential = self.potential_now();
    }

    /// Runs one step of `action` (checked by [`check_action`]).
    pub fn step(&mut self, action: [f32; 3]) -> Step {
        self.world.step(action);
        self.steps += 1;
        let potential = self.potential_now();
        let terminated = self.succeeded();
        let reward = potential - self.potential
            + STEP_REWARD
            + if terminated { SUCCESS_REWARD } else { 0.0 };
        self.potential = potential;
        Step {
            reward,
            terminated,
            truncated: !terminated && self.steps >= self.max_steps(),
        }
    }

    fn goal_centre(&self) -> [f32; 2] {
        let (x, y) = self.instance.goal;
        let c = self.params.cell;
        [(f32::from(x) + 0.5) * c, (f32::from(y) + 0.5) * c]
    }

    fn potential_now(&self) -> f32 {
        let s = self.world.sample();
        let g = self.goal_centre();
        let to_ball = if s.holding {
            0.0
        } else {
            (s.robot[0] - s.ball[0]).hypot(s.robot[1] - s.ball[1])
        };
        -to_ball - (s.ball[0] - g[0]).hypot(s.ball[1] - g[1])
    }

    /// Whether the ball lies, not held, inside the goal cell, at rest.
    pub fn succeeded(&self) -> bool {
        let s = self.world.sample();
        let c = self.params.cell;
        let (gx, gy) = self.instance.goal;
        let inside = |p: f32, g: u8| p >= f32::from(g) * c && p < f32::from(g + 1) * c;
        !s.holding
            && inside(s.ball[0], gx)
            && inside(s.ball[1], gy)
            && s.ball[2].hypot(s.ball[3]) < REST_SPEED
    }

    /// Writes the observation ([`OBSERVATION_LEN`] floats; see the module docs).
    pub fn write_observation(&self, out: &mut [f32]) {
        let s = self.world.sample();
        let v = VELOCITY_BOUND * self.params.max_speed;
        let g = self.goal_centre();
        out[..OBSERVATION_LEN].copy_from_slice(&[
            s.robot[0],
            s.robot[1],
            s.robot[2].clamp(-v, v),
            s.robot[3].clamp(-v, v),
            s.ball[0],
            s.ball[1],
            s.ball[2].clamp(-v, v),
            s.ball[3].clamp(-v, v),
            f32::from(u8::from(s.holding)),
            g[0],
            g[1],
            f32::from(self.world.size()),
        ]);
    }

    /// The world now.
    pub fn world(&self) -> &ContinuousWorld {
        &self.world
    }

    /// The episode's grid instance: the start and the goal cell.
    pub fn instance(&self) -> Instance {
        self.instance
    }

    /// The seed of this episode: [`ContinuousEnv::reset`] with it replays the episode.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Steps taken in this episode.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// The task's step limit in the continuous world: an episode is truncated when it has
    /// taken this many steps.
    pub fn max_steps(&self) -> u32 {
        self.task.task.max_steps.continuous
    }

    /// The task.
    pub fn task(&self) -> &ReadyTask {
        &self.task
    }

    /// The world's parameters.
    pub fn params(&self) -> &WorldParams {
        &self.params
    }
}

/// The episode of seed `seed`: the task's instance and its world, the bodies jittered off
/// their cell centres by offsets drawn from the seed too.
fn episode(task: &ReadyTask, params: &WorldParams, seed: u64) -> (Instance, ContinuousWorld) {
    let instance = task.instance(seed);
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6a09_e667_f3bc_c908);
    let offsets = [(); 4].map(|()| rng.random_range(-START_JITTER..=START_JITTER));
    let world = ContinuousWorld::new(params, &instance.start, offsets);
    (instance, world)
}

/// A [`Sample`] read back from an observation.
pub fn sample_of(obs: &[f32]) -> Sample {
    Sample {
        robot: [obs[0], obs[1], obs[2], obs[3]],
        ball: [obs[4], obs[5], obs[6], obs[7]],
        holding: obs[8] > 0.5,
    }
}

/// Batches at least this large step in parallel.
const PARALLEL_FROM: usize = 64;

/// Most envs in a [`ContinuousVecEnv`], 16,384: an env's physics world takes about 32 KB, so
/// the largest batch about 540 MB; a larger batch is an error, not an allocation that can
/// abort the process.
pub const MAX_ENVS: usize = 1 << 14;

vec_env_newtype! {
    /// `n` envs stepped together: the shared vector core ([`VecEnv`]) over [`ContinuousEnv`], with
    /// Gymnasium's next-step autoreset: an env whose episode ended on one step is reset by the
    /// next, which ignores its action and reports the new episode's first observation with
    /// reward 0. Env `i`'s episode seeds come from its own
    /// [`SeedStream`](tracesynth_harness::SeedStream), as a single Gymnasium env's come from its
    /// `np_random`. Its methods are [`VecEnv`]'s: `reset(seeds, obs)`, `reset_ended(obs)`,
    /// `step(actions, obs, rewards, terminated, truncated)` with 3 floats of action and
    /// [`OBSERVATION_LEN`] floats of observation per env.
    pub struct ContinuousVecEnv(ContinuousEnv);
}

impl ContinuousVecEnv {
    /// `n` envs of `task`. Errors when `n` is not in `1..=`[`MAX_ENVS`].
    pub fn new(task: &ReadyTask, params: WorldParams, n: usize) -> Result<Self, RobotBallError> {
        check_num_envs(n, MAX_ENVS, "MAX_ENVS").map_err(RobotBallError::invalid)?;
        let envs = (0..n)
            .map(|_| ContinuousEnv::new(task.clone(), params))
            .collect();
        Ok(ContinuousVecEnv(VecEnv::from_envs(envs)))
    }
}

impl EnvCore for ContinuousEnv {
    type Obs = f32;
    type RawAction = f32;
    type Action = [f32; 3];
    type Reward = f32;
    type Error = RobotBallError;
    const ACTION_WIDTH: usize = 3;
    const PARALLEL_FROM: usize = PARALLEL_FROM;

    fn parse_action(raw: &[f32]) -> Result<[f32; 3], RobotBallError> {
        check_action(raw)
    }

    fn invalid(message: String) -> RobotBallError {
        RobotBallError::invalid(message)
    }

    fn observation_len(&self) -> usize {
        OBSERVATION_LEN
    }

    fn begin(&mut self, seed: u64) {
        self.reset(seed);
    }

    fn observe(&self, out: &mut [f32]) {
        self.write_observation(out);
    }

    fn act(&mut self, action: [f32; 3], obs: &mut [f32]) -> VecStep<f32> {
        let s = self.step(action);
        self.write_observation(obs);
        VecStep {
            reward: s.reward,
            terminated: s.terminated,
            truncated: s.truncated,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::{Drive, Driver};
    use crate::TaskSet;
    use tracesynth_harness::SeedStream;
    use tracesynth_robotball::GridDomain;

    fn env(task: &str) -> ContinuousEnv {
        let tasks = TaskSet::standard();
        ContinuousEnv::new(tasks.get(task).unwrap().clone(), tasks.world)
    }

    /// Runs the task's reference program through the controllers; the steps it took and the
    /// last step.
    fn solve(env: &mut ContinuousEnv) -> (u32, Step) {
        let domain = GridDomain::new();
        let program = env.task().program.clone();
        let size = env.instance().start.size;
        let mut driver = Driver::new(&domain, &program, env.params(), &env.world().sample(), size);
        let mut last = None;
        while let Drive::Act(a) = driver.act(&env.world().sample()) {
            let s = env.step(a);
            last = Some(s);
            if s.terminated || s.truncated {
                break;
            }
        }
        (env.steps(), last.expect("a step"))
    }

    #[test]
    fn the_reference_programs_solve_every_task_through_the_controllers() {
        for task in TaskSet::standard().names() {
            let mut e = env(task);
            for seed in 0..50 {
                e.reset(seed);
                let mut last = solve(&mut e).1;
                while !last.terminated && !last.truncated {
                    last = e.step([0.0, 0.0, -1.0]);
                }
                assert!(last.terminated, "{task} seed {seed}: {:?}", e.instance());
                assert!(e.succeeded());
            }
        }
    }

    #[test]
    fn observations_read_back_and_follow_the_instance() {
        let mut e = env("carry-right");
        e.reset(5);
        let mut obs = [0.0; OBSERVATION_LEN];
        e.write_observation(&mut obs);
        let i = e.instance();
        let s = sample_of(&obs);
        assert_eq!(s, e.world().sample());
        assert_eq!(obs[11], f32::from(i.start.size));
        assert_eq!(
            [obs[9], obs[10]],
            [f32::from(i.goal.0) + 0.5, f32::from(i.goal.1) + 0.5]
        );
        let cell = |p: f32| p.floor() as u8;
        assert_eq!(
            (cell(obs[0]), cell(obs[1])),
            i.start.robot,
            "jitter stays in the cell"
        );
    }

    #[test]
    fn rewards_are_shaped_truncation_comes_at_max_steps_and_seeds_repeat() {
        let mut e = env("carry-up");
        e.reset(3);
        let first = e.step([0.0, 0.0, -1.0]);
        assert!(
            (first.reward - STEP_REWARD).abs() < 1e-6,
            "standing still: {first:?}"
        );
        let max = e.task().task.max_steps.continuous;
        let mut last = first;
        for _ in 1..max {
            last = e.step([0.0, 0.0, -1.0]);
        }
        assert!(last.truncated && !last.terminated);
        let run = |seed| {
            let mut e = env("carry-up");
            e.reset(seed);
            (0..40)
                .map(|i| e.step([(i % 3) as f32 - 1.0, 0.5, 1.0]).reward)
                .collect::<Vec<_>>()
        };
        assert_eq!(run(8), run(8));
        assert_ne!(run(8), run(9));
    }

    #[test]
    fn observations_stay_within_their_bounds() {
        for task in TaskSet::standard().names() {
            let mut e = env(task);
            let (low, high) = observation_bounds(e.task(), e.params());
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            let mut obs = [0.0; OBSERVATION_LEN];
            for seed in 0..10 {
                e.reset(seed);
                for i in 0..200 {
                    e.write_observation(&mut obs);
                    for (k, o) in obs.iter().enumerate() {
                        assert!(
                            (low[k]..=high[k]).contains(o),
                            "{task} {seed} {i}: obs[{k}] = {o}"
                        );
                    }
                    // Long pushes into the walls with the grip toggled now and then.
                    let a = [(); 3].map(|()| if rng.random_bool(0.9) { 1.0 } else { -1.0 });
                    e.step([a[0] * if seed % 2 == 0 { 1.0 } else { -1.0 }, a[1], a[2]]);
                }
            }
        }
    }

    #[test]
    fn bad_actions_are_refused() {
        assert!(check_action(&[0.0, 1.0, -1.0]).is_ok());
        for bad in [&[0.0, 1.1, 0.0][..], &[f32::NAN, 0.0, 0.0], &[0.0, 0.0]] {
            assert!(check_action(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn the_vector_env_matches_single_envs_and_autoresets_next_step() {
        let tasks = TaskSet::standard();
        let task = tasks.get("carry-right").unwrap();
        for n in [3, PARALLEL_FROM + 1] {
            let mut v = ContinuousVecEnv::new(task, tasks.world, n).unwrap();
            let mut obs = vec![0.0; n * OBSERVATION_LEN];
            let seeds: Vec<Option<u64>> = (0..n as u64).map(|i| Some(11 + i)).collect();
            v.reset(&seeds, &mut obs).unwrap();
            let mut singles: Vec<ContinuousEnv> = (0..n as u64)
                .map(|i| {
                    let mut e = ContinuousEnv::new(task.clone(), tasks.world);
                    e.reset(SeedStream::new(11 + i).next_seed());
                    e
                })
                .collect();
            let (mut r, mut te, mut tr) = (vec![0.0; n], vec![false; n], vec![false; n]);
            let max = task.task.max_steps.continuous;
            for _ in 0..max {
                let actions: Vec<f32> = (0..n).flat_map(|i| [1.0, (i % 2) as f32, -1.0]).collect();
                v.step(&actions, &mut obs, &mut r, &mut te, &mut tr)
                    .unwrap();
                for (i, e) in singles.iter_mut().enumerate() {
                    let s = e.step([1.0, (i % 2) as f32, -1.0]);
                    assert_eq!((r[i], te[i], tr[i]), (s.reward, s.terminated, s.truncated));
                }
            }
            assert!(
                tr.iter().all(|&t| t),
                "every episode truncated at max steps"
            );
            let before = obs.clone();
            v.step(&vec![1.0; 3 * n], &mut obs, &mut r, &mut te, &mut tr)
                .unwrap();
            assert!(
                r.iter().all(|&x| x == 0.0) && !tr.iter().any(|&t| t),
                "the reset step"
            );
            assert_ne!(obs, before);
            let bad = v.step(&vec![2.0; 3 * n], &mut obs, &mut r, &mut te, &mut tr);
            assert!(bad.is_err());
        }
    }
}
