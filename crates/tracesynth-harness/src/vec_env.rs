//! `n` envs of one domain stepped together: the batch loop every domain's vector env shares.
//!
//! A domain writes its env core once, for one env ([`EnvCore`]: start an episode from a
//! seed, write an observation, perform one checked action); [`VecEnv`] runs `n` of them with
//! what a Gymnasium vector env promises:
//!
//! - **Seeds.** Env `i` draws its episode seeds from its own [`SeedStream`], as a single
//!   Gymnasium env draws them from its `np_random`, so the batch plays, env by env, the
//!   episodes of `SyncVectorEnv` over the single env with the same seeds ([`VecEnv::reset`]).
//! - **Next-step autoreset** (Gymnasium's default): an env whose episode ended on one step is
//!   reset by the next, which ignores its action and reports the new episode's first
//!   observation with reward 0 and no end flag ([`VecEnv::step`]).
//! - **Same-step autoreset** (stable-baselines3's): [`VecEnv::reset_ended`] resets, right
//!   after a step, the envs whose episode it ended.
//! - **Checked input.** A step checks every buffer's size and every action before it steps
//!   any env, so a bad call changes nothing.
//! - **No allocation per step.** The checked actions and the reset seeds go to buffers kept
//!   between steps; batches of at least [`EnvCore::PARALLEL_FROM`] envs step in parallel
//!   (rayon), smaller ones in a loop, which is cheaper for them.
//!
//! Observations, rewards and end flags are written into the caller's buffers (numpy arrays
//! in the Python package), `observation_len` elements per env, env after env.

use crate::episode_seeds::{initial_streams, reseed, SeedStream};
use rayon::prelude::*;
use std::fmt;

/// What one step of one env did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step<R = f64> {
    /// The step's reward.
    pub reward: R,
    /// The episode ended in the task's own way (reached, failed, crashed).
    pub terminated: bool,
    /// The episode ran out of steps first.
    pub truncated: bool,
}

impl<R: Default> Step<R> {
    /// The step that starts a new episode in an autoreset: reward 0, no end.
    pub fn restart() -> Step<R> {
        Step {
            reward: R::default(),
            terminated: false,
            truncated: false,
        }
    }
}

/// One env of a domain, as [`VecEnv`] steps it.
pub trait EnvCore: Send {
    /// One element of an observation.
    type Obs: Copy + Send + Sync;
    /// One element of the actions a batch step is given.
    type RawAction: Copy + Sync;
    /// An action checked and ready to perform.
    type Action: Copy + Send + Sync + fmt::Debug;
    /// A step's reward.
    type Reward: Copy + Send + Default;
    /// The domain's error, for bad actions and bad buffers.
    type Error;
    /// Raw elements per env's action (the continuous robot's is 3 floats).
    const ACTION_WIDTH: usize = 1;
    /// Batches at least this large step in parallel (`usize::MAX`: never).
    const PARALLEL_FROM: usize;

    /// Checks one env's action (`ACTION_WIDTH` raw elements).
    fn parse_action(raw: &[Self::RawAction]) -> Result<Self::Action, Self::Error>;
    /// The domain's error saying `message` (a bad buffer or seed list).
    fn invalid(message: String) -> Self::Error;
    /// Elements of this env's observation.
    fn observation_len(&self) -> usize;
    /// Starts the episode of seed `seed`.
    fn begin(&mut self, seed: u64);
    /// Writes the observation into `out` (`observation_len` elements).
    fn observe(&self, out: &mut [Self::Obs]);
    /// Performs `action` and brings `obs`, this env's observation before the step, up to date.
    fn act(&mut self, action: Self::Action, obs: &mut [Self::Obs]) -> Step<Self::Reward>;
}

/// Refuses a batch size outside `1..=max`; `name` is the limit's constant, for the message.
pub fn check_num_envs(n: usize, max: usize, name: &str) -> Result<(), String> {
    if (1..=max).contains(&n) {
        Ok(())
    } else {
        Err(format!("num_envs is {n}; it must be in 1..={max} ({name})"))
    }
}

/// Declares a domain's vector env: a newtype over [`VecEnv`] of one env core, so that the
/// domain gives it its own name and constructor (its limits, its observation budget) while
/// every batch method stays [`VecEnv`]'s, reached through `Deref`/`DerefMut`.
///
/// ```
/// use tracesynth_harness::{vec_env_newtype, EnvCore, Step, VecEnv};
///
/// #[derive(Clone)]
/// struct Coin(u64);
///
/// impl EnvCore for Coin {
///     type Obs = u64;
///     type RawAction = u64;
///     type Action = u64;
///     type Reward = f64;
///     type Error = String;
///     const PARALLEL_FROM: usize = usize::MAX;
///
///     fn parse_action(raw: &[u64]) -> Result<u64, String> {
///         Ok(raw[0])
///     }
///     fn invalid(message: String) -> String {
///         message
///     }
///     fn observation_len(&self) -> usize {
///         1
///     }
///     fn begin(&mut self, seed: u64) {
///         self.0 = seed % 2;
///     }
///     fn observe(&self, out: &mut [u64]) {
///         out[0] = self.0;
///     }
///     fn act(&mut self, action: u64, obs: &mut [u64]) -> Step {
///         obs[0] = action;
///         Step { reward: 1.0, terminated: true, truncated: false }
///     }
/// }
///
/// vec_env_newtype! {
///     /// Coins flipped together.
///     #[derive(Clone)]
///     struct Coins(Coin);
/// }
///
/// impl Coins {
///     fn new(n: usize) -> Coins {
///         Coins(VecEnv::from_envs(vec![Coin(0); n]))
///     }
/// }
///
/// let coins = Coins::new(3);
/// assert_eq!(coins.envs().len(), 3, "a VecEnv method, through Deref");
/// ```
#[macro_export]
macro_rules! vec_env_newtype {
    ($(#[$meta:meta])* $vis:vis struct $name:ident($env:ty);) => {
        $(#[$meta])*
        $vis struct $name($crate::VecEnv<$env>);

        /// The shared core does the batch; this vector env adds the domain's constructor.
        impl ::std::ops::Deref for $name {
            type Target = $crate::VecEnv<$env>;

            fn deref(&self) -> &$crate::VecEnv<$env> {
                &self.0
            }
        }

        impl ::std::ops::DerefMut for $name {
            fn deref_mut(&mut self) -> &mut $crate::VecEnv<$env> {
                &mut self.0
            }
        }
    };
}

/// `n` envs stepped together (see the module docs).
#[derive(Clone, Debug)]
pub struct VecEnv<E: EnvCore> {
    envs: Vec<E>,
    streams: Vec<SeedStream>,
    episode_seeds: Vec<u64>,
    ended: Vec<bool>,
    /// The checked actions of the step in progress, kept so that a step allocates nothing.
    actions: Vec<E::Action>,
    /// The reset seeds of the step in progress (for the envs whose episode ended).
    resets: Vec<Option<u64>>,
}

/// One env's share of a batch step: the env, its observation, action and reset seed, and
/// where its reward and end flags go.
type Lane<'a, E> = (
    (
        (
            (
                (
                    (&'a mut E, &'a mut [<E as EnvCore>::Obs]),
                    &'a <E as EnvCore>::Action,
                ),
                &'a Option<u64>,
            ),
            &'a mut <E as EnvCore>::Reward,
        ),
        (&'a mut bool, &'a mut bool),
    ),
    &'a mut bool,
);

impl<E: EnvCore> VecEnv<E> {
    /// A batch of `envs` (at least one; the domain checks its own limit, see
    /// [`check_num_envs`]), env `i`'s seeds as if reset with seed `i`.
    pub fn from_envs(envs: Vec<E>) -> VecEnv<E> {
        let n = envs.len();
        assert!(n > 0, "a vector env has at least one env");
        VecEnv {
            envs,
            streams: initial_streams(n),
            episode_seeds: vec![0; n],
            ended: vec![false; n],
            actions: Vec::with_capacity(n),
            resets: vec![None; n],
        }
    }

    /// The envs.
    pub fn envs(&self) -> &[E] {
        &self.envs
    }

    /// How many envs.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Always false: a batch has at least one env.
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// Elements of one env's observation.
    pub fn observation_size(&self) -> usize {
        self.envs[0].observation_len()
    }

    /// The seed of env `i`'s episode: its env core begun with it plays the same episode.
    pub fn episode_seed(&self, i: usize) -> Option<u64> {
        self.episode_seeds.get(i).copied()
    }

    /// Starts new episodes everywhere, env `i`'s from its stream reseeded with `seeds[i]`
    /// (`None`: its stream goes on, see [`reseed`]); writes all observations. Errors, changing
    /// nothing, without one seed per env.
    pub fn reset(&mut self, seeds: &[Option<u64>], obs: &mut [E::Obs]) -> Result<(), E::Error> {
        reseed(&mut self.streams, seeds).map_err(E::invalid)?;
        let size = self.observation_size();
        for (((env, out), stream), seed) in (self.envs.iter_mut())
            .zip(obs.chunks_exact_mut(size))
            .zip(self.streams.iter_mut())
            .zip(self.episode_seeds.iter_mut())
        {
            *seed = stream.next_seed();
            env.begin(*seed);
            env.observe(out);
        }
        self.ended.fill(false);
        Ok(())
    }

    /// Resets now the envs whose episode ended on the last step, writing their new first
    /// observations, so that the next step steps them (same-step autoreset, as
    /// stable-baselines3's vector envs do). Returns how many were reset.
    pub fn reset_ended(&mut self, obs: &mut [E::Obs]) -> usize {
        let size = self.observation_size();
        let mut count = 0;
        for ((((env, out), ended), stream), seed) in (self.envs.iter_mut())
            .zip(obs.chunks_exact_mut(size))
            .zip(self.ended.iter_mut())
            .zip(self.streams.iter_mut())
            .zip(self.episode_seeds.iter_mut())
        {
            if std::mem::take(ended) {
                *seed = stream.next_seed();
                env.begin(*seed);
                env.observe(out);
                count += 1;
            }
        }
        count
    }

    /// Steps every env with its action (`ACTION_WIDTH` raw elements each), writing
    /// observations, rewards and end flags; an env whose episode ended on the last step is
    /// reset instead (next-step autoreset). Errors, stepping nothing, when an action is bad
    /// or a buffer has the wrong size.
    pub fn step(
        &mut self,
        actions: &[E::RawAction],
        obs: &mut [E::Obs],
        rewards: &mut [E::Reward],
        terminated: &mut [bool],
        truncated: &mut [bool],
    ) -> Result<(), E::Error> {
        let n = self.envs.len();
        let size = self.observation_size();
        if actions.len() != E::ACTION_WIDTH * n
            || obs.len() != size * n
            || [rewards.len(), terminated.len(), truncated.len()] != [n; 3]
        {
            let each = match E::ACTION_WIDTH {
                1 => String::new(),
                w => format!(" of {w}"),
            };
            return Err(E::invalid(format!(
                "a step of {n} envs needs {n} actions{each} and buffers for {n}"
            )));
        }
        self.actions.clear();
        for raw in actions.chunks_exact(E::ACTION_WIDTH) {
            self.actions.push(E::parse_action(raw)?);
        }
        for (((reset, &ended), stream), seed) in (self.resets.iter_mut())
            .zip(&self.ended)
            .zip(&mut self.streams)
            .zip(&mut self.episode_seeds)
        {
            *reset = ended.then(|| stream.next_seed());
            if let Some(next) = *reset {
                *seed = next;
            }
        }
        let one = |((((((env, out), a), reset), r), (te, tr)), ended): Lane<'_, E>| {
            let s = match reset {
                Some(seed) => {
                    env.begin(*seed);
                    env.observe(out);
                    Step::restart()
                }
                None => env.act(*a, out),
            };
            (*r, *te, *tr) = (s.reward, s.terminated, s.truncated);
            *ended = s.terminated || s.truncated;
        };
        if n >= E::PARALLEL_FROM {
            (self.envs.par_iter_mut())
                .zip(obs.par_chunks_exact_mut(size))
                .zip(self.actions.par_iter())
                .zip(self.resets.par_iter())
                .zip(rewards.par_iter_mut())
                .zip(terminated.par_iter_mut().zip(truncated.par_iter_mut()))
                .zip(self.ended.par_iter_mut())
                .for_each(one);
        } else {
            (self.envs.iter_mut())
                .zip(obs.chunks_exact_mut(size))
                .zip(self.actions.iter())
                .zip(self.resets.iter())
                .zip(rewards.iter_mut())
                .zip(terminated.iter_mut().zip(truncated.iter_mut()))
                .zip(self.ended.iter_mut())
                .for_each(one);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Counts up by its action from its seed's last digit; the episode ends at 10 or more,
    /// truncated after 4 steps.
    #[derive(Clone, Debug, Default)]
    struct Counter {
        value: i64,
        steps: u32,
    }

    impl EnvCore for Counter {
        type Obs = i64;
        type RawAction = i64;
        type Action = i64;
        type Reward = f64;
        type Error = String;
        const PARALLEL_FROM: usize = 8;

        fn parse_action(raw: &[i64]) -> Result<i64, String> {
            (0..=5)
                .contains(&raw[0])
                .then_some(raw[0])
                .ok_or_else(|| format!("action {} is not in 0..6", raw[0]))
        }
        fn invalid(message: String) -> String {
            message
        }
        fn observation_len(&self) -> usize {
            2
        }
        fn begin(&mut self, seed: u64) {
            (self.value, self.steps) = ((seed % 10) as i64, 0);
        }
        fn observe(&self, out: &mut [i64]) {
            out.copy_from_slice(&[self.value, i64::from(self.steps)]);
        }
        fn act(&mut self, action: i64, obs: &mut [i64]) -> Step {
            self.value += action;
            self.steps += 1;
            self.observe(obs);
            let terminated = self.value >= 10;
            Step {
                reward: action as f64,
                terminated,
                truncated: !terminated && self.steps >= 4,
            }
        }
    }

    /// One batch step's outputs: observations, rewards, terminated, truncated.
    type Outputs = (Vec<i64>, Vec<f64>, Vec<bool>, Vec<bool>);

    /// Plays `steps` steps of `n` counters, returning every step's outputs.
    fn play(n: usize, steps: usize) -> Vec<Outputs> {
        let mut venv = VecEnv::from_envs(vec![Counter::default(); n]);
        let mut obs = vec![0; 2 * n];
        venv.reset(&vec![Some(3); n], &mut obs).unwrap();
        let (mut r, mut te, mut tr) = (vec![0.0; n], vec![false; n], vec![false; n]);
        (0..steps)
            .map(|k| {
                let acts: Vec<i64> = (0..n).map(|i| ((i + k) % 6) as i64).collect();
                venv.step(&acts, &mut obs, &mut r, &mut te, &mut tr)
                    .unwrap();
                (obs.clone(), r.clone(), te.clone(), tr.clone())
            })
            .collect()
    }

    #[test]
    fn an_ended_episode_restarts_on_the_next_step_with_the_streams_next_seed() {
        let mut venv = VecEnv::from_envs(vec![Counter::default(); 2]);
        let mut obs = [0; 4];
        venv.reset(&[Some(42), None], &mut obs).unwrap();
        let mut stream = SeedStream::new(42);
        assert_eq!(venv.episode_seed(0), Some(stream.next_seed()));
        let (mut r, mut te, mut tr) = ([0.0; 2], [false; 2], [false; 2]);
        while !(te[0] || tr[0]) {
            venv.step(&[5, 0], &mut obs, &mut r, &mut te, &mut tr)
                .unwrap();
        }
        venv.step(&[5, 0], &mut obs, &mut r, &mut te, &mut tr)
            .unwrap();
        let next = stream.next_seed();
        assert_eq!((r[0], te[0], tr[0]), (0.0, false, false), "the reset step");
        assert_eq!(venv.episode_seed(0), Some(next));
        assert_eq!(obs[..2], [(next % 10) as i64, 0]);
    }

    #[test]
    fn same_step_autoreset_resets_only_the_ended_envs() {
        let mut venv = VecEnv::from_envs(vec![Counter::default(); 2]);
        let mut obs = [0; 4];
        venv.reset(&[Some(9), Some(0)], &mut obs).unwrap();
        let (mut r, mut te, mut tr) = ([0.0; 2], [false; 2], [false; 2]);
        // Env 0 reaches 10 within two steps of 5; env 1, standing still, is not truncated
        // before its fourth step.
        while !te[0] {
            venv.step(&[5, 0], &mut obs, &mut r, &mut te, &mut tr)
                .unwrap();
        }
        assert!(!(te[1] || tr[1]));
        assert_eq!(venv.reset_ended(&mut obs), 1);
        assert_eq!(obs[1], 0, "a new episode");
        assert_eq!(venv.reset_ended(&mut obs), 0);
    }

    #[test]
    fn parallel_batches_step_as_the_loop_does() {
        // Env 0 of a parallel batch plays what a batch of one, stepped in a loop, plays with
        // the same actions and seeds.
        let (many, one) = (play(9, 20), play(1, 20));
        for (k, ((obs, r, te, tr), single)) in many.iter().zip(&one).enumerate() {
            assert_eq!(obs[..2], single.0[..], "step {k}");
            assert_eq!(
                (r[0], te[0], tr[0]),
                (single.1[0], single.2[0], single.3[0]),
                "step {k}"
            );
        }
    }

    #[test]
    fn bad_calls_change_nothing_and_say_why() {
        let mut venv = VecEnv::from_envs(vec![Counter::default(); 2]);
        let mut obs = [0; 4];
        venv.reset(&[Some(1), Some(2)], &mut obs).unwrap();
        let before = venv.clone();
        let (mut r, mut te, mut tr) = ([0.0; 2], [false; 2], [false; 2]);
        let e = venv
            .step(&[0], &mut obs, &mut r, &mut te, &mut tr)
            .unwrap_err();
        assert_eq!(e, "a step of 2 envs needs 2 actions and buffers for 2");
        let e = venv
            .step(&[0, 7], &mut obs, &mut r, &mut te, &mut tr)
            .unwrap_err();
        assert_eq!(e, "action 7 is not in 0..6");
        let e = venv.reset(&[None], &mut obs).unwrap_err();
        assert!(e.contains("1 for 2 envs"), "{e}");
        assert_eq!(venv.envs()[0].value, before.envs()[0].value);
        assert_eq!(venv.streams, before.streams);
        assert_eq!(
            check_num_envs(0, 4, "MAX_ENVS").unwrap_err(),
            "num_envs is 0; it must be in 1..=4 (MAX_ENVS)"
        );
    }
}
