//! Karel envs stepped together: the shared vector core ([`VecEnv`]) over [`KarelEnv`], with
//! Karel's action indices (the five primitives and idling) and its batch limits.
//!
//! ```
//! use std::sync::Arc;
//! use tracesynth_karel::{KarelVecEnv, TaskSet, IDLE_ACTION};
//! let task = Arc::new(TaskSet::standard().get("corridor").unwrap().clone());
//! let mut envs = KarelVecEnv::new(task, 2, None).unwrap();
//! let mut obs = vec![0; 2 * envs.observation_size()];
//! envs.reset(&[Some(3), Some(4)], &mut obs).unwrap();
//! let (mut rewards, mut terminated, mut truncated) = ([0.0; 2], [false; 2], [false; 2]);
//! envs.step(&[0, IDLE_ACTION], &mut obs, &mut rewards, &mut terminated, &mut truncated).unwrap();
//! assert_eq!(envs.envs()[1].steps(), 1, "idling counts as a step");
//! ```

use crate::language::ast::Action;
use crate::rl::env::{action, KarelEnv, Step};
use crate::rl::task::ReadyTask;
use crate::KarelError;
use std::sync::Arc;
use tracesynth_harness::{check_num_envs, vec_env_newtype, EnvCore, VecEnv};

/// The action index of idling ([`KarelEnv::idle`]) in a [`KarelVecEnv`] step, after the five
/// primitives.
pub const IDLE_ACTION: u8 = 5;

/// What action index `index` does in a [`KarelVecEnv`] step: a primitive (`0..5`, see
/// [`action`]) or, for [`IDLE_ACTION`], nothing (`None`).
pub fn vec_action(index: u8) -> Result<Option<Action>, KarelError> {
    if index == IDLE_ACTION {
        return Ok(None);
    }
    action(index).map(Some).map_err(|_| {
        KarelError::invalid(format!(
            "action {index} is not in 0..6 (move, turnLeft, turnRight, pickMarker, putMarker, \
             idle)"
        ))
    })
}

/// Batches of at least this size step in parallel; smaller ones are cheaper stepped in a loop.
const PARALLEL_FROM: usize = 1024;

/// Most envs in a [`KarelVecEnv`], 65,536: a larger batch is an error, not an allocation that
/// can abort the process.
pub const MAX_ENVS: usize = 1 << 16;

/// Most bytes of a [`KarelVecEnv`]'s observations together, 1 GiB (65,536 envs on a 16 x 16
/// canvas take 361 MB). An env's world and goal take less than its observation, so this
/// bounds the batch's memory too.
pub const MAX_VEC_OBSERVATION_BYTES: usize = 1 << 30;

vec_env_newtype! {
    /// `n` Karel envs stepped together, with Gymnasium's next-step autoreset: an env whose
    /// episode ended on one step is reset by the next, which ignores its action and reports the
    /// new episode's first observation with reward 0. Env `i`'s episode seeds come from its own
    /// seed stream, as a single Gymnasium env's come from its `np_random`. Its methods are
    /// [`VecEnv`]'s: `reset(seeds, obs)`, `reset_ended(obs)`, `step(actions, obs, rewards,
    /// terminated, truncated)` with action indices `0..5` a primitive and [`IDLE_ACTION`] idle.
    #[derive(Clone, Debug)]
    pub struct KarelVecEnv(KarelEnv);
}

impl KarelVecEnv {
    /// `n` envs of `task` on one canvas (see [`KarelEnv::new`]). Errors when `n` is not in
    /// `1..=`[`MAX_ENVS`] or their observations take more than [`MAX_VEC_OBSERVATION_BYTES`].
    pub fn new(
        task: Arc<ReadyTask>,
        n: usize,
        canvas: Option<(usize, usize)>,
    ) -> Result<KarelVecEnv, KarelError> {
        check_num_envs(n, MAX_ENVS, "MAX_ENVS").map_err(KarelError::invalid)?;
        let env = KarelEnv::new(task, canvas)?;
        let (c, h, w) = env.observation_shape();
        if n * c * h * w > MAX_VEC_OBSERVATION_BYTES {
            return Err(KarelError::invalid(format!(
                "num_envs is {n}: {n} observations of {c}x{h}x{w} bytes are more than \
                 {MAX_VEC_OBSERVATION_BYTES} bytes (MAX_VEC_OBSERVATION_BYTES); use fewer \
                 envs or a smaller canvas"
            )));
        }
        Ok(KarelVecEnv(VecEnv::from_envs(vec![env; n])))
    }
}

impl EnvCore for KarelEnv {
    type Obs = u8;
    type RawAction = u8;
    /// A primitive, or `None` to idle.
    type Action = Option<Action>;
    type Reward = f64;
    type Error = KarelError;
    const PARALLEL_FROM: usize = PARALLEL_FROM;

    fn parse_action(raw: &[u8]) -> Result<Option<Action>, KarelError> {
        vec_action(raw[0])
    }

    fn invalid(message: String) -> KarelError {
        KarelError::invalid(message)
    }

    fn observation_len(&self) -> usize {
        let (c, h, w) = self.observation_shape();
        c * h * w
    }

    fn begin(&mut self, seed: u64) {
        self.reset(seed);
    }

    fn observe(&self, out: &mut [u8]) {
        self.write_observation(out);
    }

    /// A primitive's step rewrites only the cells it changed ([`KarelEnv::step_into`]); idling
    /// changes nothing, the observation included.
    fn act(&mut self, action: Option<Action>, obs: &mut [u8]) -> Step {
        match action {
            Some(a) => self.step_into(a, obs),
            None => self.idle(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::language::world::MAX_SIDE;
    use crate::TaskSet;

    fn task(name: &str) -> Arc<ReadyTask> {
        Arc::new(TaskSet::standard().get(name).unwrap().clone())
    }

    fn obs_size(env: &KarelEnv) -> usize {
        let (c, h, w) = env.observation_shape();
        c * h * w
    }

    #[test]
    fn batches_and_canvases_are_bounded() {
        let t = task("corridor");
        for n in [0, MAX_ENVS + 1] {
            let e = KarelVecEnv::new(t.clone(), n, None)
                .unwrap_err()
                .to_string();
            assert!(e.contains("it must be in 1..=65536 (MAX_ENVS)"), "{e}");
        }
        let largest = Some((MAX_SIDE, MAX_SIDE));
        let e = KarelVecEnv::new(t.clone(), MAX_ENVS, largest)
            .unwrap_err()
            .to_string();
        assert!(e.contains("MAX_VEC_OBSERVATION_BYTES"), "{e}");
        let e = KarelEnv::new(t.clone(), Some((3, MAX_SIDE + 1)))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("its sides must be at most 255 (MAX_SIDE)"),
            "{e}"
        );
        assert!(KarelEnv::new(t, largest).is_ok());
    }

    #[test]
    fn idling_changes_nothing_pays_the_step_reward_and_counts_toward_the_limit() {
        let t = task("corridor");
        let mut env = KarelEnv::new(t.clone(), None).unwrap();
        env.reset(4);
        let start = env.world().clone();
        for k in 1..t.task.max_steps {
            let s = env.idle();
            assert_eq!(
                (s.reward, s.terminated, s.truncated),
                (t.task.reward.step, false, false)
            );
            assert_eq!((env.world(), env.steps()), (&start, k));
        }
        assert!(env.idle().truncated, "the last idle reaches the step limit");
        let mut venv = KarelVecEnv::new(t, 2, None).unwrap();
        let size = venv.observation_size();
        let mut obs = vec![0; 2 * size];
        venv.reset(&[Some(4), Some(4)], &mut obs).unwrap();
        let before = obs.clone();
        let (mut r, mut te, mut tr) = ([0.0; 2], [false; 2], [false; 2]);
        venv.step(&[IDLE_ACTION, 0], &mut obs, &mut r, &mut te, &mut tr)
            .unwrap();
        assert_eq!(
            obs[..size],
            before[..size],
            "an idle env's observation stays"
        );
        assert_ne!(obs[size..], before[size..], "a move changes the other's");
        assert_eq!(venv.envs()[0].steps(), 1);
    }

    #[test]
    fn a_vector_env_autoresets_on_the_next_step_and_matches_single_envs() {
        for name in ["harvester", "top-off", "four-corners"] {
            let t = task(name);
            let mut venv = KarelVecEnv::new(t.clone(), 4, None).unwrap();
            let size = venv.observation_size();
            let mut obs = vec![0; 4 * size];
            venv.reset(&[Some(2); 4], &mut obs).unwrap();
            let (mut r, mut te, mut tr) = ([0.0; 4], [false; 4], [false; 4]);
            let mut state = 7u64;
            for _ in 0..300 {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let acts: Vec<u8> = (0..4)
                    .map(|i| ((state >> (8 * i + 16)) % 5) as u8)
                    .collect();
                venv.step(&acts, &mut obs, &mut r, &mut te, &mut tr)
                    .unwrap();
                for (i, env) in venv.envs().iter().enumerate() {
                    let mut full = vec![0; size];
                    env.write_observation(&mut full);
                    assert_eq!(
                        &obs[i * size..(i + 1) * size],
                        &full[..],
                        "{name}: incremental = full"
                    );
                }
            }
        }
        // Ten or more markers on one cell, and back: the 10-or-more plane is cleared too.
        let mut env = KarelEnv::new(task("top-off"), None).unwrap();
        env.reset(0);
        let size = obs_size(&env);
        let mut obs = vec![0; size];
        env.write_observation(&mut obs);
        let acts = [Action::PutMarker; 11]
            .into_iter()
            .chain([Action::PickMarker; 3]);
        for a in acts {
            env.step_into(a, &mut obs);
            let mut full = vec![0; size];
            env.write_observation(&mut full);
            assert_eq!(
                obs,
                full,
                "after {a:?} with {} markers",
                env.world().markers_at(0, 0)
            );
        }
        let t = task("corridor");
        for n in [3, PARALLEL_FROM + 5] {
            let mut venv = KarelVecEnv::new(t.clone(), n, None).unwrap();
            let size = venv.observation_size();
            let mut obs = vec![0; n * size];
            venv.reset(&vec![Some(11); n], &mut obs).unwrap();
            let mut singles: Vec<KarelEnv> = venv.envs().to_vec();
            let (mut r, mut te, mut tr) = (vec![0.0; n], vec![false; n], vec![false; n]);
            let mut ended = vec![false; n];
            let mut finished = 0;
            for step in 0..30 {
                let acts: Vec<u8> = (0..n)
                    .map(|i| if (i + step) % 3 == 0 { 3 } else { 0 })
                    .collect();
                venv.step(&acts, &mut obs, &mut r, &mut te, &mut tr)
                    .unwrap();
                for i in 0..n {
                    if ended[i] {
                        assert_eq!((r[i], te[i], tr[i]), (0.0, false, false), "reset step");
                        singles[i] = venv.envs()[i].clone();
                    } else {
                        let s = singles[i].step(action(acts[i]).unwrap());
                        assert_eq!((s.reward, s.terminated, s.truncated), (r[i], te[i], tr[i]));
                    }
                    let mut one = vec![0; size];
                    singles[i].write_observation(&mut one);
                    assert_eq!(&obs[i * size..(i + 1) * size], &one[..]);
                    ended[i] = te[i] || tr[i];
                    finished += usize::from(ended[i]);
                }
            }
            assert!(
                finished >= n,
                "every env ended an episode and was reset: {finished}"
            );
        }
        let mut venv = KarelVecEnv::new(t.clone(), 2, None).unwrap();
        let size = venv.observation_size();
        let mut obs = vec![0; 2 * size];
        venv.reset(&[Some(5), Some(6)], &mut obs).unwrap();
        let (mut r, mut te, mut tr) = ([0.0; 2], [false; 2], [false; 2]);
        while !te[0] {
            venv.step(&[0, 1], &mut obs, &mut r, &mut te, &mut tr)
                .unwrap();
        }
        assert_eq!(venv.reset_ended(&mut obs), 1, "only the env that ended");
        assert_eq!(venv.envs()[0].steps(), 0);
        venv.step(&[0, 1], &mut obs, &mut r, &mut te, &mut tr)
            .unwrap();
        assert_eq!(venv.envs()[0].steps(), 1, "stepped, not reset again");
        let e = venv
            .step(
                &[0, 7],
                &mut vec![0; 2 * size],
                &mut [0.0; 2],
                &mut [false; 2],
                &mut [false; 2],
            )
            .unwrap_err();
        assert!(e.to_string().contains("action 7 is not in 0..6"), "{e}");
    }
}
