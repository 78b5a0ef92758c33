//! The grid world as an environment's core (`RobotBallGrid-v0` wraps it): episodes drawn by
//! seed (a task's instances, [`GridEnv::task`]; uniformly random ones; or one fixed episode),
//! one primitive per step, a potential-shaped reward, a compact observation (its drawings
//! are `grid_render`).
//!
//! The reward of a step from `s` to `s'` is `step + shaping * (phi(s') - phi(s))`, plus `goal`
//! when `s'` has the ball lying, not held, on the goal cell. The potential `phi` is minus the
//! fewest primitives left: the robot's Manhattan distance to the ball, a grab, the ball's
//! distance to the goal and a drop (while held: the distance to the goal and a drop; 0 once
//! the ball lies on the goal). Shaping by a potential leaves the optimal policies unchanged.
//!
//! ```
//! use tracesynth_robotball::{Episode, GridEnv, GridReward, GridState, Primitive};
//! let start = GridState { robot: (0, 0), ball: (0, 0), holds: false, size: 4 };
//! let mut env = GridEnv::fixed(Episode { start, goal: (2, 0) }, 50, GridReward::default());
//! env.reset(0);
//! for p in [Primitive::Grab, Primitive::MoveRight, Primitive::MoveRight] {
//!     assert!(!env.step(p).terminated);
//! }
//! let last = env.step(Primitive::Drop);
//! assert!(last.terminated && last.reward > 1.0);
//! ```

use crate::{run, GridDomain, GridState, Primitive, ReadyTask, RobotBallError};
use std::sync::Arc;
use tracesynth_grammar::Program;
use tracesynth_harness::{check_num_envs, vec_env_newtype, EnvCore, Step, VecEnv};

/// One episode's start and the cell the ball must be put down on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Episode {
    /// The start state.
    pub start: GridState,
    /// The goal cell, `(x, y)`.
    pub goal: (u8, u8),
}

impl Episode {
    /// Whether `state` has the ball lying, not held, on the goal cell.
    pub fn solved_by(&self, state: &GridState) -> bool {
        !state.holds && state.ball == self.goal
    }

    /// Checks that both cells lie inside the grid.
    pub fn check(&self) -> Result<(), RobotBallError> {
        let s = &self.start;
        let inside = |(x, y): (u8, u8)| x < s.size && y < s.size;
        let holds_right = !s.holds || s.ball == s.robot;
        if s.size == 0 || !inside(s.robot) || !inside(s.ball) || !inside(self.goal) {
            return Err(RobotBallError::invalid(format!(
                "robot {:?}, ball {:?} and goal {:?} must lie inside a {n}x{n} grid (n >= 1)",
                s.robot,
                s.ball,
                self.goal,
                n = s.size
            )));
        }
        if !holds_right {
            return Err(RobotBallError::invalid(
                "a held ball lies on the robot's cell",
            ));
        }
        Ok(())
    }
}

/// The reward's parts (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridReward {
    /// On reaching the goal.
    pub goal: f64,
    /// Every step.
    pub step: f64,
    /// The weight of the potential's change.
    pub shaping: f64,
}

impl Default for GridReward {
    /// `goal` 1, `step` -0.01, `shaping` 0.1, as the Karel env's tasks.
    fn default() -> Self {
        GridReward {
            goal: 1.0,
            step: -0.01,
            shaping: 0.1,
        }
    }
}

/// What a step returns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridStep {
    /// The step's reward.
    pub reward: f64,
    /// The ball lies on the goal.
    pub terminated: bool,
    /// The step limit was reached first.
    pub truncated: bool,
}

/// Draws the episode of a seed.
pub type Sampler = Arc<dyn Fn(u64) -> Episode + Send + Sync>;

/// The environment's core: the current episode, state and step count.
#[derive(Clone)]
pub struct GridEnv {
    sampler: Sampler,
    max_side: u8,
    max_steps: u32,
    reward: GridReward,
    episode: Episode,
    state: GridState,
    steps: u32,
}

/// Length of [`GridEnv::observation`].
pub const OBSERVATION_LEN: usize = 8;

fn distance(a: (u8, u8), b: (u8, u8)) -> u32 {
    u32::from(a.0.abs_diff(b.0)) + u32::from(a.1.abs_diff(b.1))
}

impl GridEnv {
    /// An env whose episodes `sampler` draws by seed, on grids of side at most `max_side`.
    pub fn new(sampler: Sampler, max_side: u8, max_steps: u32, reward: GridReward) -> GridEnv {
        let episode = sampler(0);
        GridEnv {
            sampler,
            max_side,
            max_steps,
            reward,
            episode,
            state: episode.start,
            steps: 0,
        }
    }

    /// An env that plays `episode` whatever the seed.
    pub fn fixed(episode: Episode, max_steps: u32, reward: GridReward) -> GridEnv {
        GridEnv::new(
            Arc::new(move |_| episode),
            episode.start.size,
            max_steps,
            reward,
        )
    }

    /// An env of `task`'s episodes: the episode of seed `s` is the task's instance `s`
    /// ([`ReadyTask::instance`]), on grids of the task's sides, with the task's grid step
    /// limit.
    pub fn task(task: &ReadyTask, reward: GridReward) -> GridEnv {
        let t = task.clone();
        let sampler: Sampler = Arc::new(move |seed| {
            let i = t.instance(seed);
            Episode {
                start: i.start,
                goal: i.goal,
            }
        });
        GridEnv::new(sampler, task.task.size.1, task.task.max_steps.grid, reward)
    }

    /// An env of uniformly random episodes: a side in `sizes`, the robot, the ball and the
    /// goal on uniform cells, the goal away from the ball.
    pub fn random(
        sizes: (u8, u8),
        max_steps: u32,
        reward: GridReward,
    ) -> Result<GridEnv, RobotBallError> {
        if sizes.0 < 2 || sizes.0 > sizes.1 {
            return Err(RobotBallError::invalid(format!(
                "sizes must satisfy 2 <= min <= max, got {sizes:?}"
            )));
        }
        let sampler: Sampler = Arc::new(move |seed| random_episode(sizes, seed));
        Ok(GridEnv::new(sampler, sizes.1, max_steps, reward))
    }

    /// Starts the episode of `seed`.
    pub fn reset(&mut self, seed: u64) {
        self.episode = (self.sampler)(seed);
        self.state = self.episode.start;
        self.steps = 0;
    }

    /// Performs `action`.
    pub fn step(&mut self, action: Primitive) -> GridStep {
        let before = potential(&self.episode, &self.state);
        self.state = action.apply(self.state);
        self.steps += 1;
        let terminated = self.episode.solved_by(&self.state);
        let change = potential(&self.episode, &self.state) - before;
        let reward = self.reward.step
            + self.reward.shaping * change
            + if terminated { self.reward.goal } else { 0.0 };
        GridStep {
            reward,
            terminated,
            truncated: !terminated && self.steps >= self.max_steps,
        }
    }

    /// The state now.
    pub fn state(&self) -> &GridState {
        &self.state
    }

    /// The episode.
    pub fn episode(&self) -> &Episode {
        &self.episode
    }

    /// Steps taken in the episode.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// The step limit.
    pub fn max_steps(&self) -> u32 {
        self.max_steps
    }

    /// The largest grid side an episode can have.
    pub fn max_side(&self) -> u8 {
        self.max_side
    }

    /// `[robot x, robot y, ball x, ball y, holds, size, goal x, goal y]`.
    pub fn observation(&self) -> [u8; OBSERVATION_LEN] {
        let (s, g) = (&self.state, self.episode.goal);
        [
            s.robot.0,
            s.robot.1,
            s.ball.0,
            s.ball.1,
            u8::from(s.holds),
            s.size,
            g.0,
            g.1,
        ]
    }
}

/// Minus the fewest primitives that put the ball on the goal from `state`.
fn potential(episode: &Episode, state: &GridState) -> f64 {
    let left = if episode.solved_by(state) {
        0
    } else if state.holds {
        distance(state.robot, episode.goal) + 1
    } else {
        distance(state.robot, state.ball) + 1 + distance(state.ball, episode.goal) + 1
    };
    -f64::from(left)
}

fn random_episode(sizes: (u8, u8), seed: u64) -> Episode {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let n = rng.random_range(sizes.0..=sizes.1);
    let mut cell = || (rng.random_range(0..n), rng.random_range(0..n));
    let (robot, ball) = (cell(), cell());
    let goal = loop {
        let g = cell();
        if g != ball {
            break g;
        }
    };
    Episode {
        start: GridState {
            robot,
            ball,
            holds: false,
            size: n,
        },
        goal,
    }
}

/// The primitive that takes `a` to `b`, if one does.
fn primitive_between(a: &GridState, b: &GridState) -> Option<Primitive> {
    Primitive::ALL.into_iter().find(|p| p.apply(*a) == *b)
}

/// Most envs in a [`GridVecEnv`], 65,536 (an env takes about 100 bytes): a larger batch is
/// an error, not an allocation that can abort the process.
pub const MAX_GRID_ENVS: usize = 1 << 16;

vec_env_newtype! {
    /// `n` grid envs stepped together: the shared vector core ([`VecEnv`]) over [`GridEnv`], with
    /// Gymnasium's next-step autoreset (as the Karel and continuous vector envs): an env whose
    /// episode ended on one step is reset by the next, which ignores its action and reports the
    /// new episode's first observation with reward 0. Env `i`'s episodes are those of the seeds
    /// [`VecEnv::episode_seed`] reports, drawn from its own [`SeedStream`](tracesynth_harness::SeedStream), as a single
    /// Gymnasium env's come from its `np_random`. Its methods are [`VecEnv`]'s: `reset(seeds, obs)`,
    /// `step(actions, obs, rewards, terminated, truncated)` with actions indices into
    /// [`Primitive::ALL`] and observations [`OBSERVATION_LEN`] `i64`s per env.
    #[derive(Clone)]
    pub struct GridVecEnv(GridEnv);
}

impl GridVecEnv {
    /// `n` copies of `env`. Errors when `n` is not in `1..=`[`MAX_GRID_ENVS`].
    pub fn new(env: GridEnv, n: usize) -> Result<GridVecEnv, RobotBallError> {
        check_num_envs(n, MAX_GRID_ENVS, "MAX_GRID_ENVS").map_err(RobotBallError::invalid)?;
        Ok(GridVecEnv(VecEnv::from_envs(vec![env; n])))
    }
}

impl EnvCore for GridEnv {
    type Obs = i64;
    type RawAction = i64;
    type Action = Primitive;
    type Reward = f64;
    type Error = RobotBallError;
    /// A grid step is a few comparisons: a batch is never worth the threads.
    const PARALLEL_FROM: usize = usize::MAX;

    fn parse_action(raw: &[i64]) -> Result<Primitive, RobotBallError> {
        primitive(raw[0]).ok_or_else(|| {
            RobotBallError::invalid(format!(
                "action {} is not in 0..{}",
                raw[0],
                Primitive::ALL.len()
            ))
        })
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

    fn observe(&self, out: &mut [i64]) {
        for (o, v) in out.iter_mut().zip(self.observation()) {
            *o = i64::from(v);
        }
    }

    fn act(&mut self, action: Primitive, obs: &mut [i64]) -> Step {
        let s = GridEnv::step(self, action);
        self.observe(obs);
        Step {
            reward: s.reward,
            terminated: s.terminated,
            truncated: s.truncated,
        }
    }
}

/// The primitive of an action index, `None` outside `0..6`.
pub fn primitive(action: i64) -> Option<Primitive> {
    usize::try_from(action)
        .ok()
        .and_then(|a| Primitive::ALL.get(a).copied())
}

/// The primitives `program` performs from `start` that change the state, in order: the
/// program as an open-loop policy, one action per step.
pub fn program_actions(
    domain: &GridDomain,
    program: &Program,
    start: &GridState,
) -> Vec<Primitive> {
    run(domain, program, start)
        .windows(2)
        .map(|w| primitive_between(&w[0], &w[1]).expect("a trace step is one primitive"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{render_ascii, render_rgb};

    fn episode() -> Episode {
        Episode {
            start: GridState {
                robot: (0, 1),
                ball: (1, 1),
                holds: false,
                size: 3,
            },
            goal: (2, 2),
        }
    }

    #[test]
    fn the_potential_counts_the_primitives_left() {
        let e = episode();
        // moveRight, grab, moveRight, moveDown, drop.
        assert_eq!(potential(&e, &e.start), -5.0);
        let mut env = GridEnv::fixed(e, 10, GridReward::default());
        env.reset(7);
        let plan = [
            Primitive::MoveRight,
            Primitive::Grab,
            Primitive::MoveRight,
            Primitive::MoveDown,
        ];
        for p in plan {
            let s = env.step(p);
            assert!((s.reward - (-0.01 + 0.1)).abs() < 1e-12, "{p:?}: {s:?}");
            assert!(!s.terminated && !s.truncated);
        }
        let last = env.step(Primitive::Drop);
        assert!(last.terminated && !last.truncated);
        assert!((last.reward - (-0.01 + 0.1 + 1.0)).abs() < 1e-12);
        assert_eq!(env.observation(), [2, 2, 2, 2, 0, 3, 2, 2]);
    }

    #[test]
    fn episodes_end_at_the_step_limit_and_depend_only_on_the_seed() {
        let mut env = GridEnv::fixed(episode(), 2, GridReward::default());
        env.reset(0);
        let first = env.step(Primitive::MoveUp);
        assert!(!first.truncated && first.reward < 0.0, "away from the ball");
        assert!(
            env.step(Primitive::MoveUp).truncated,
            "a no-op counts as a step"
        );
        let mut a = GridEnv::random((4, 8), 50, GridReward::default()).unwrap();
        let mut b = a.clone();
        a.reset(11);
        b.reset(11);
        assert_eq!(a.episode(), b.episode());
        let seen: std::collections::HashSet<_> = (0..20)
            .map(|seed| {
                a.reset(seed);
                let e = *a.episode();
                assert!(e.check().is_ok() && e.goal != e.start.ball);
                assert!((4..=8).contains(&e.start.size));
                e
            })
            .collect();
        assert!(seen.len() > 15, "seeds give other episodes");
        let bad = GridEnv::random((1, 3), 5, GridReward::default())
            .err()
            .unwrap();
        assert!(bad.to_string().contains("2 <= min <= max"));
    }

    #[test]
    fn a_task_env_plays_the_tasks_instances_and_its_program_solves_them() {
        let tasks = crate::TaskSet::standard();
        let d = GridDomain::new();
        for name in tasks.names() {
            let task = tasks.get(name).unwrap();
            let mut env = GridEnv::task(task, GridReward::default());
            assert_eq!(env.max_steps(), task.task.max_steps.grid);
            assert_eq!(env.max_side(), task.task.size.1);
            for seed in 0..20 {
                env.reset(seed);
                let i = task.instance(seed);
                assert_eq!((env.episode().start, env.episode().goal), (i.start, i.goal));
                let actions = program_actions(&d, &task.program, &i.start);
                let last = actions.iter().map(|&a| env.step(a)).last().unwrap();
                assert!(last.terminated, "{name} seed {seed}");
            }
        }
    }

    #[test]
    fn a_program_as_a_policy_reaches_the_goal() {
        let d = GridDomain::new();
        let e = Episode {
            start: GridState {
                robot: (0, 2),
                ball: (0, 2),
                holds: false,
                size: 5,
            },
            goal: (4, 2),
        };
        let program = d
            .parse_tree("(grab; WHILE(notAtRight, moveRight); drop)")
            .unwrap();
        let actions = program_actions(&d, &program, &e.start);
        assert_eq!(actions.len(), 6, "a grab, four moves and a drop");
        let mut env = GridEnv::fixed(e, 20, GridReward::default());
        env.reset(0);
        let ends: Vec<bool> = actions.iter().map(|&a| env.step(a).terminated).collect();
        assert_eq!(ends.iter().filter(|&&t| t).count(), 1);
        assert!(ends[5]);
    }

    #[test]
    fn drawings_show_each_thing_where_it_is() {
        let e = episode();
        assert_eq!(render_ascii(&e.start, e.goal), "...\nRo.\n..G\n");
        let held = Primitive::Grab.apply(Primitive::MoveRight.apply(e.start));
        assert_eq!(render_ascii(&held, e.goal), "...\n.H.\n..G\n");
        let (px, h, w) = render_rgb(&e.start, e.goal);
        assert_eq!((h, w, px.len()), (48, 48, 48 * 48 * 3), "the 3x3 grid only");
        let at = |cx: usize, cy: usize| {
            let (x, y) = (cx * 16 + 8, cy * 16 + 8);
            let i = (y * w + x) * 3;
            [px[i], px[i + 1], px[i + 2]]
        };
        assert_eq!(at(0, 1), [40, 80, 220], "the robot");
        assert_eq!(at(1, 1), [220, 40, 40], "the ball");
        assert_ne!(at(2, 2), at(2, 0), "the goal stands out");
    }

    #[test]
    fn a_vector_env_is_bounded_refuses_bad_actions_and_autoresets_next_step() {
        let env = GridEnv::fixed(episode(), 2, GridReward::default());
        for n in [0, MAX_GRID_ENVS + 1] {
            let e = GridVecEnv::new(env.clone(), n).err().unwrap().to_string();
            assert!(e.contains("(MAX_GRID_ENVS)"), "{e}");
        }
        let mut venv = GridVecEnv::new(env.clone(), 2).unwrap();
        let mut obs = [0; 2 * OBSERVATION_LEN];
        venv.reset(&[Some(4), None], &mut obs).unwrap();
        let (mut r, mut te, mut tr) = ([0.0; 2], [false; 2], [false; 2]);
        for bad in [[0, 6], [-1, 0]] {
            let e = venv.step(&bad, &mut obs, &mut r, &mut te, &mut tr);
            assert!(e.unwrap_err().to_string().contains("is not in 0..6"));
        }
        assert_eq!(venv.envs()[0].steps(), 0, "a refused step steps nothing");
        let mut single = env;
        single.reset(venv.episode_seed(0).unwrap());
        for _ in 0..2 {
            venv.step(&[0, 3], &mut obs, &mut r, &mut te, &mut tr)
                .unwrap();
            let s = single.step(Primitive::MoveRight);
            assert_eq!((r[0], te[0], tr[0]), (s.reward, s.terminated, s.truncated));
        }
        assert_eq!(tr, [true, true], "the limit of 2 steps");
        venv.step(&[0, 3], &mut obs, &mut r, &mut te, &mut tr)
            .unwrap();
        assert_eq!(
            (r, te, tr),
            ([0.0; 2], [false; 2], [false; 2]),
            "the reset step"
        );
        assert_eq!(venv.envs()[1].steps(), 0);
        let start = episode().start.robot;
        assert_eq!((obs[0], obs[1]), (i64::from(start.0), i64::from(start.1)));
    }
}
