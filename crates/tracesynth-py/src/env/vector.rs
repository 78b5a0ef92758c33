//! One binding core for every vector env: Karel's, the grid's and the continuous world's.
//!
//! A vector env steps `n` envs of one task together in Rust, writing observations, rewards
//! and end flags into arrays the binding owns ([`VecBuffers`]), so that Python reads them
//! after each call without a copy. What differs between domains is the env and the element
//! types of its arrays; the binding only needs the env to [`reset`](VecCore::reset) and
//! [`step`](VecCore::step) into flat slices and to say, per env, its steps and whether a
//! termination is a success. [`VecBinding`] does the rest once: the buffers, the seeds, and
//! the step routine that runs the envs with the GIL released, so that other Python threads
//! run while they step. [`vec_env_class!`] writes the `#[pymethods]` every vector class
//! shares.

use crate::env::buffers::{Info, VecBuffers};
use crate::errors::{guard, value_error};
use numpy::ndarray::{Dimension, IntoDimension};
use numpy::Element;
use pyo3::prelude::*;
use std::fmt::Display;

/// A vector env as its binding steps it: each domain's vector env is a
/// `tracesynth_harness::VecEnv` of its env core behind the domain's own constructor, and
/// [`vec_core!`] implements this trait for each through it, adding what the binding reads of
/// one env ([`VecCore::lane`]).
pub(crate) trait VecCore: Send {
    /// An observation's element type.
    type Obs: Element + Send;
    /// A reward's type.
    type Reward: Element + Send;
    /// One env's action.
    type Action: Sync;
    /// The env's error for bad input (shown as `ValueError`).
    type Error: Display;

    /// New episodes everywhere, env `i`'s seed drawn from its stream reseeded with
    /// `seeds[i]`; writes every observation.
    fn reset(&mut self, seeds: &[Option<u64>], obs: &mut [Self::Obs]) -> Result<(), Self::Error>;

    /// Steps every env with its action, next-step autoreset, writing `out`.
    fn step(
        &mut self,
        actions: &[Self::Action],
        out: Lanes<'_, Self::Obs, Self::Reward>,
    ) -> Result<(), Self::Error>;

    /// Env `i`'s steps in its episode, and whether a termination of it is a success (under
    /// a crashing semantics a crash is not).
    fn lane(&self, i: usize) -> (u32, bool);
}

/// What a step writes, as flat slices: every env's observation, reward and end flags.
pub(crate) struct Lanes<'a, O, R> {
    pub(crate) obs: &'a mut [O],
    pub(crate) rewards: &'a mut [R],
    pub(crate) terminated: &'a mut [bool],
    pub(crate) truncated: &'a mut [bool],
}

/// Implements [`VecCore`] (and, given `reset_ended`, [`ResetEnded`]) for a domain's vector
/// env `$env`, which dereferences to the harness' `VecEnv` (whose `reset`, `step`,
/// `reset_ended` and `envs` it calls): observations `$obs`, rewards `$reward`, actions `$action`, errors `$error`;
/// `$lane(env)` is one env's steps and whether its termination is a success.
macro_rules! vec_core {
    ($env:ty, $obs:ty, $reward:ty, $action:ty, $error:ty, $lane:expr, reset_ended) => {
        $crate::env::vector::vec_core!($env, $obs, $reward, $action, $error, $lane);

        impl $crate::env::vector::ResetEnded for $env {
            fn reset_ended(&mut self, obs: &mut [$obs]) -> usize {
                std::ops::DerefMut::deref_mut(self).reset_ended(obs)
            }
        }
    };
    ($env:ty, $obs:ty, $reward:ty, $action:ty, $error:ty, $lane:expr) => {
        impl $crate::env::vector::VecCore for $env {
            type Obs = $obs;
            type Reward = $reward;
            type Action = $action;
            type Error = $error;

            fn reset(&mut self, seeds: &[Option<u64>], obs: &mut [$obs]) -> Result<(), $error> {
                std::ops::DerefMut::deref_mut(self).reset(seeds, obs)
            }

            fn step(
                &mut self,
                actions: &[$action],
                out: $crate::env::vector::Lanes<'_, $obs, $reward>,
            ) -> Result<(), $error> {
                let (te, tr) = (out.terminated, out.truncated);
                std::ops::DerefMut::deref_mut(self).step(actions, out.obs, out.rewards, te, tr)
            }

            fn lane(&self, i: usize) -> (u32, bool) {
                ($lane)(&self.envs()[i])
            }
        }
    };
}

/// A vector env that also resets, on demand, the envs whose episode just ended (same-step
/// autoreset, as stable-baselines3 does).
pub(crate) trait ResetEnded: VecCore {
    /// Resets the envs whose episode ended on the last step, writing their observations;
    /// returns how many.
    fn reset_ended(&mut self, obs: &mut [Self::Obs]) -> usize;
}

/// `(obs, rewards, terminated, truncated)`, as Python gets them.
pub(crate) type Buffers<'py> = (
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
);

/// A vector env and the buffers it writes, observations of shape `D`.
pub(crate) struct VecBinding<C: VecCore, D: Dimension> {
    pub(crate) inner: C,
    buffers: VecBuffers<C::Obs, D, C::Reward>,
}

impl<C: VecCore, D: Dimension> VecBinding<C, D> {
    /// `inner`'s `n` envs with zeroed buffers, observations together of shape `obs_shape`.
    pub(crate) fn new(
        py: Python<'_>,
        inner: C,
        obs_shape: impl IntoDimension<Dim = D>,
        n: usize,
    ) -> Self {
        VecBinding {
            buffers: VecBuffers::zeros(py, obs_shape, n),
            inner,
        }
    }

    /// `(obs, rewards, terminated, truncated)`, the arrays themselves.
    pub(crate) fn buffers<'py>(&self, py: Python<'py>) -> Buffers<'py> {
        let (obs, rewards, terminated, truncated) = self.buffers.bound(py);
        (
            obs.into_any(),
            rewards.into_any(),
            terminated.into_any(),
            truncated.into_any(),
        )
    }

    /// The info arrays, `(steps, flags)`.
    pub(crate) fn info<'py>(&self, py: Python<'py>) -> Info<'py> {
        self.buffers.info(py)
    }

    /// New episodes everywhere (see [`VecCore::reset`]), the GIL released; writes `obs` and
    /// clears the info arrays.
    pub(crate) fn reset(&mut self, py: Python<'_>, seeds: &[Option<u64>]) -> PyResult<()> {
        let inner = &mut self.inner;
        self.buffers.reset(py, |obs| {
            py.detach(|| guard(|| inner.reset(seeds, obs).map_err(value_error)))
        })
    }

    /// Steps every env with its action, the GIL released while the envs step; writes the
    /// buffers and the info arrays. `actions` is the binding's own copy, so no Python thread
    /// can change it meanwhile.
    pub(crate) fn step(&mut self, py: Python<'_>, actions: &[C::Action]) -> PyResult<()> {
        let write = |inner: &mut C,
                     obs: &mut [C::Obs],
                     rewards: &mut [C::Reward],
                     te: &mut [bool],
                     tr: &mut [bool]| {
            let out = Lanes {
                obs,
                rewards,
                terminated: te,
                truncated: tr,
            };
            py.detach(|| guard(|| inner.step(actions, out).map_err(value_error)))
        };
        self.buffers.step(py, &mut self.inner, write, C::lane)
    }
}

impl<C: ResetEnded, D: Dimension> VecBinding<C, D> {
    /// Resets the envs whose episode ended on the last step (see [`ResetEnded`]), the GIL
    /// released; returns how many.
    pub(crate) fn reset_ended(&mut self, py: Python<'_>) -> PyResult<usize> {
        let inner = &mut self.inner;
        self.buffers
            .with_obs(py, |obs| py.detach(|| guard(|| Ok(inner.reset_ended(obs)))))
    }
}

/// The `#[pymethods]` of a vector env class `$class { core: VecBinding<..> }`: `buffers`,
/// `info` (its doc `$info`, which says what the domain counts as reaching the goal), `reset`,
/// and the class's own methods `$extra`.
macro_rules! vec_env_class {
    ($class:ident, info = $info:literal, { $($extra:tt)* }) => {
        #[pymethods]
        impl $class {
            /// The buffers: `(obs, rewards, terminated, truncated)`.
            fn buffers<'py>(&self, py: Python<'py>) -> $crate::env::vector::Buffers<'py> {
                self.core.buffers(py)
            }

            #[doc = concat!(
                "The info arrays, `(steps, flags)`: per env the steps of its episode; ",
                "`flags[0]` whether the last step reached the goal (", $info, "), ",
                "`flags[1]` whether it ended the episode."
            )]
            fn info<'py>(&self, py: Python<'py>) -> $crate::env::buffers::Info<'py> {
                self.core.info(py)
            }

            /// New episodes everywhere, env `i`'s seed drawn from its stream reseeded with
            /// `seeds[i]` (`None`: the stream goes on), as a single env's
            /// `reset(seed=seeds[i])` draws it; writes `obs` and the info arrays.
            fn reset(&mut self, py: Python<'_>, seeds: Vec<Option<u64>>) -> PyResult<()> {
                self.core.reset(py, &seeds)
            }

            $($extra)*
        }
    };
}

pub(crate) use {vec_core, vec_env_class};
