//! The arrays a vector env core owns and its `reset`, `step` and `reset_ended` write in place
//! (observations, rewards, terminated and truncated flags, and the info arrays: each env's
//! steps and success), shared by the Karel, grid and continuous vector envs: Python reads them
//! after each call without a copy.

use numpy::ndarray::{Dimension, IntoDimension};
use numpy::{Element, PyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// `(obs, rewards, terminated, truncated)`, as Python gets them.
pub(crate) type Bound4<'py, T, D, R> = (
    Bound<'py, PyArray<T, D>>,
    Bound<'py, PyArray1<R>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
);

/// `(steps, flags)`: the info arrays, as Python gets them; `flags` row 0 is `is_success`,
/// row 1 its mask (the episode ended on the step).
pub(crate) type Info<'py> = (Bound<'py, PyArray1<i64>>, Bound<'py, PyArray2<bool>>);

/// A vector env's buffers: observations `T` of shape `D`, rewards `R`, the two end flags, and
/// the info arrays (per env, the steps of its episode; whether the last step reached the
/// task's goal and whether it ended the episode, two rows of one array so that a step borrows
/// one array for both).
pub(crate) struct VecBuffers<T: Element, D: Dimension, R: Element> {
    obs: Py<PyArray<T, D>>,
    rewards: Py<PyArray1<R>>,
    terminated: Py<PyArray1<bool>>,
    truncated: Py<PyArray1<bool>>,
    steps: Py<PyArray1<i64>>,
    flags: Py<PyArray2<bool>>,
}

impl<T: Element, D: Dimension, R: Element> VecBuffers<T, D, R> {
    /// Zeroed buffers for `n` envs whose observations together have shape `obs_shape`.
    pub(crate) fn zeros(py: Python<'_>, obs_shape: impl IntoDimension<Dim = D>, n: usize) -> Self {
        VecBuffers {
            obs: PyArray::zeros(py, obs_shape, false).unbind(),
            rewards: PyArray1::zeros(py, n, false).unbind(),
            terminated: PyArray1::zeros(py, n, false).unbind(),
            truncated: PyArray1::zeros(py, n, false).unbind(),
            steps: PyArray1::zeros(py, n, false).unbind(),
            flags: PyArray2::zeros(py, [2, n], false).unbind(),
        }
    }

    /// The four arrays, for Python.
    pub(crate) fn bound<'py>(&self, py: Python<'py>) -> Bound4<'py, T, D, R> {
        (
            self.obs.bind(py).clone(),
            self.rewards.bind(py).clone(),
            self.terminated.bind(py).clone(),
            self.truncated.bind(py).clone(),
        )
    }

    /// The info arrays, for Python.
    pub(crate) fn info<'py>(&self, py: Python<'py>) -> Info<'py> {
        (self.steps.bind(py).clone(), self.flags.bind(py).clone())
    }

    /// `write` given the observations, as a flat slice, then the info arrays cleared (a reset
    /// writes nothing else: every env is at step 0).
    pub(crate) fn reset<X>(
        &self,
        py: Python<'_>,
        write: impl FnOnce(&mut [T]) -> PyResult<X>,
    ) -> PyResult<X> {
        let written = self.with_obs(py, write)?;
        let mut steps = self.steps.bind(py).readwrite();
        steps.as_slice_mut().map_err(contiguous)?.fill(0);
        let mut flags = self.flags.bind(py).readwrite();
        flags.as_slice_mut().map_err(contiguous)?.fill(false);
        Ok(written)
    }

    /// `write` given the observations, as a flat slice.
    pub(crate) fn with_obs<X>(
        &self,
        py: Python<'_>,
        write: impl FnOnce(&mut [T]) -> PyResult<X>,
    ) -> PyResult<X> {
        let mut obs = self.obs.bind(py).readwrite();
        write(obs.as_slice_mut().map_err(contiguous)?)
    }

    /// A step: `write(core, ...)` given all four buffers as flat slices, then the info arrays
    /// in one pass over the envs, `lane(core, i)` giving env `i`'s steps and whether a
    /// termination of it is a success (under a crashing semantics a crash is not).
    pub(crate) fn step<C>(
        &self,
        py: Python<'_>,
        core: &mut C,
        write: impl FnOnce(&mut C, &mut [T], &mut [R], &mut [bool], &mut [bool]) -> PyResult<()>,
        lane: impl Fn(&C, usize) -> (u32, bool),
    ) -> PyResult<()> {
        let mut obs = self.obs.bind(py).readwrite();
        let mut rewards = self.rewards.bind(py).readwrite();
        let mut terminated = self.terminated.bind(py).readwrite();
        let mut truncated = self.truncated.bind(py).readwrite();
        let (te, tr) = (
            terminated.as_slice_mut().map_err(contiguous)?,
            truncated.as_slice_mut().map_err(contiguous)?,
        );
        write(
            core,
            obs.as_slice_mut().map_err(contiguous)?,
            rewards.as_slice_mut().map_err(contiguous)?,
            te,
            tr,
        )?;
        let mut steps = self.steps.bind(py).readwrite();
        let mut flags = self.flags.bind(py).readwrite();
        let flags = flags.as_slice_mut().map_err(contiguous)?;
        let (success, ended) = flags.split_at_mut(te.len());
        let lanes = (steps.as_slice_mut().map_err(contiguous)?.iter_mut())
            .zip(success.iter_mut().zip(ended.iter_mut()))
            .zip(te.iter().zip(tr.iter()));
        for (i, ((steps, (success, ended)), (&te, &tr))) in lanes.enumerate() {
            let (n, succeeds) = lane(core, i);
            (*steps, *success, *ended) = (i64::from(n), te && succeeds, te || tr);
        }
        Ok(())
    }
}

/// The error of an array that is not one contiguous block.
pub(crate) fn contiguous(e: numpy::AsSliceError) -> PyErr {
    PyValueError::new_err(e.to_string())
}
