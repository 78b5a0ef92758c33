//! The robot-and-ball grid env's Rust core from Python, one env and a vector of them;
//! `tracesynth.grid.RobotBallGridEnv` wraps it.

use crate::env::buffers::contiguous;
use crate::env::single::env_class;
use crate::env::vector::{vec_core, vec_env_class, VecBinding};
use crate::errors::{env_at, guard, no_env, value_error};
use crate::robotball::state::{cell, refused, state_dict, state_of};
use numpy::ndarray::Ix2;
use numpy::{IntoPyArray, PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tracesynth_robotball::{
    render_ascii, render_rgb, Episode, GridEnv, GridReward, GridVecEnv, Primitive, RobotBallError,
    Task, GRID_OBSERVATION_LEN, MAX_GRID_ENVS,
};

/// The step limit of random and fixed episodes when none is given.
const DEFAULT_MAX_STEPS: u32 = 100;

/// The sides of random episodes when none are given.
const DEFAULT_SIZES: (u8, u8) = (4, 8);

fn primitive(action: i64) -> PyResult<Primitive> {
    tracesynth_robotball::primitive(action)
        .ok_or_else(|| PyValueError::new_err(format!("action {action} is not in 0..6")))
}

/// The step limit: `None`, or a whole number in `1..=2**32 - 1`.
fn step_limit(value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<u32>> {
    let Some(value) = value else { return Ok(None) };
    match value.extract::<u32>() {
        Ok(m) if m >= 1 => Ok(Some(m)),
        _ => Err(refused(
            value,
            "max_steps",
            "a whole number in 1..=4294967295",
        )),
    }
}

/// The reward's parts, each a finite number (a NaN or infinite reward would spoil every
/// return it enters).
fn reward(goal: f64, step: f64, shaping: f64) -> PyResult<GridReward> {
    for (what, value) in [
        ("goal_reward", goal),
        ("step_reward", step),
        ("shaping", shaping),
    ] {
        if !value.is_finite() {
            return Err(PyValueError::new_err(format!(
                "{what} must be a finite number; got {value}"
            )));
        }
    }
    Ok(GridReward {
        goal,
        step,
        shaping,
    })
}

/// A grid env's configuration, the keyword arguments of `RobotBallGridCore` (and of the
/// vector core): `task`, `start` and `goal`, or neither for random episodes of `sizes`.
struct Config<'a, 'py> {
    start: Option<&'a Bound<'py, PyDict>>,
    goal: Option<&'a Bound<'py, PyAny>>,
    sizes: &'a Bound<'py, PyAny>,
    max_steps: Option<&'a Bound<'py, PyAny>>,
    reward: GridReward,
    task: Option<(String, String)>,
}

impl Config<'_, '_> {
    /// The env the configuration describes; `ValueError` for every bad value.
    fn env(self) -> PyResult<GridEnv> {
        let max_steps = step_limit(self.max_steps)?;
        Ok(match (self.start, self.goal, self.task) {
            (None, None, Some((name, json))) => {
                let task: Task = serde_json::from_str(&json)
                    .map_err(|e| PyValueError::new_err(format!("task {name:?}: {e}")))?;
                let mut ready = guard(|| task.ready(&name).map_err(value_error))?;
                if let Some(m) = max_steps {
                    ready.task.max_steps.grid = m;
                }
                GridEnv::task(&ready, self.reward)
            }
            (Some(_), _, Some(_)) | (_, Some(_), Some(_)) => {
                return Err(PyValueError::new_err(
                    "give a task or a fixed start and goal, not both",
                ))
            }
            (Some(start), Some(goal), None) => {
                let episode = Episode {
                    start: state_of(start)?,
                    goal: cell(goal, "goal")?,
                };
                episode.check().map_err(value_error)?;
                let limit = max_steps.unwrap_or(DEFAULT_MAX_STEPS);
                GridEnv::fixed(episode, limit, self.reward)
            }
            (None, None, None) => {
                let sizes = cell(self.sizes, "sizes")?;
                let limit = max_steps.unwrap_or(DEFAULT_MAX_STEPS);
                GridEnv::random(sizes, limit, self.reward).map_err(value_error)?
            }
            _ => {
                return Err(PyValueError::new_err(
                    "give both start and goal, or neither for random episodes",
                ))
            }
        })
    }
}

/// One grid env: `RobotBallGridCore(start=None, goal=None, sizes=(4, 8), max_steps=None,
/// goal_reward=1.0, step_reward=-0.01, shaping=0.1, task=None)`. With `task`, a `(name,
/// task JSON)` pair in the format of `envs/robotball/tasks.json`, episodes are the task's
/// instances and the step limit is the task's grid limit unless `max_steps` is given (which
/// may be shorter than the task's program needs); with
/// `start` (a state dict) and `goal` (a cell) every episode is that one; with neither,
/// episodes are random (a side in `sizes`, the robot, the ball and the goal on uniform cells,
/// the goal away from the ball). A bad value is a `ValueError` naming its argument.
#[pyclass(module = "tracesynth._core", name = "RobotBallGridCore")]
pub(crate) struct PyGridEnvCore {
    inner: GridEnv,
}

env_class!(PyGridEnvCore, obs = PyArray1<i64>, getters = {
    /// The largest grid side an episode can have.
    max_side: u8,
}, {
    #[new]
    #[pyo3(signature = (start=None, goal=None, sizes=None, max_steps=None, goal_reward=1.0, step_reward=-0.01, shaping=0.1, task=None), text_signature = "(start=None, goal=None, sizes=None, max_steps=None, goal_reward=1.0, step_reward=-0.01, shaping=0.1, task=None)")]
    #[allow(clippy::too_many_arguments)] // the keyword arguments of the Python signature
    fn new<'py>(
        py: Python<'py>,
        start: Option<&Bound<'py, PyDict>>,
        goal: Option<&Bound<'py, PyAny>>,
        sizes: Option<&Bound<'py, PyAny>>,
        max_steps: Option<&Bound<'py, PyAny>>,
        goal_reward: f64,
        step_reward: f64,
        shaping: f64,
        task: Option<(String, String)>,
    ) -> PyResult<PyGridEnvCore> {
        let default_sizes = DEFAULT_SIZES.into_pyobject(py)?.into_any();
        let config = Config {
            start,
            goal,
            sizes: sizes.unwrap_or(&default_sizes),
            max_steps,
            reward: reward(goal_reward, step_reward, shaping)?,
            task,
        };
        Ok(PyGridEnvCore {
            inner: config.env()?,
        })
    }

    /// Performs action `0..6` (the primitives in `Primitive::ALL`'s order); returns
    /// `(observation, reward, terminated, truncated)`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: i64,
    ) -> PyResult<(Bound<'py, PyArray1<i64>>, f64, bool, bool)> {
        let a = primitive(action)?;
        let s = guard(|| Ok(self.inner.step(a)))?;
        Ok((self.observation(py)?, s.reward, s.terminated, s.truncated))
    }

    /// `[robot x, robot y, ball x, ball y, holds, size, goal x, goal y]`, a new array.
    fn observation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<i64>>> {
        let obs: Vec<i64> = self.inner.observation().map(i64::from).to_vec();
        Ok(obs.into_pyarray(py))
    }

    /// The state now, as a dict.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state_dict(py, self.inner.state())
    }

    /// The episode's goal cell.
    fn goal(&self) -> (u8, u8) {
        self.inner.episode().goal
    }

    /// The state drawn as text (see `tracesynth.grid`).
    fn render_ascii(&self) -> String {
        render_ascii(self.inner.state(), self.inner.episode().goal)
    }

    /// The state drawn as RGB, `(height, width, 3)` uint8: the episode's grid, 16 pixels a cell.
    fn render_rgb<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let (pixels, h, w) =
            guard(|| Ok(render_rgb(self.inner.state(), self.inner.episode().goal)))?;
        pixels.into_pyarray(py).reshape([h, w, 3])
    }
});

vec_core!(
    GridVecEnv,
    i64,
    f64,
    i64,
    RobotBallError,
    |env: &GridEnv| (env.steps(), true)
);

/// `n` grid envs stepped together in Rust: `RobotBallGridVecEnvCore(n, ...)`, the other
/// arguments those of `RobotBallGridCore`. `reset` and `step` write into arrays the core owns
/// (`obs` `(n, 8)` int64, `rewards`, `terminated`, `truncated`), overwritten by the next call.
#[pyclass(module = "tracesynth._core", name = "RobotBallGridVecEnvCore")]
pub(crate) struct PyGridVecEnvCore {
    core: VecBinding<GridVecEnv, Ix2>,
}

vec_env_class!(PyGridVecEnvCore, info = "the same as `terminated`", {
    /// Most envs in one vector env.
    #[classattr]
    const MAX_ENVS: usize = MAX_GRID_ENVS;

    #[new]
    #[pyo3(signature = (n, start=None, goal=None, sizes=None, max_steps=None, goal_reward=1.0, step_reward=-0.01, shaping=0.1, task=None), text_signature = "(n, start=None, goal=None, sizes=None, max_steps=None, goal_reward=1.0, step_reward=-0.01, shaping=0.1, task=None)")]
    #[allow(clippy::too_many_arguments)] // the keyword arguments of the Python signature
    fn new<'py>(
        py: Python<'py>,
        n: usize,
        start: Option<&Bound<'py, PyDict>>,
        goal: Option<&Bound<'py, PyAny>>,
        sizes: Option<&Bound<'py, PyAny>>,
        max_steps: Option<&Bound<'py, PyAny>>,
        goal_reward: f64,
        step_reward: f64,
        shaping: f64,
        task: Option<(String, String)>,
    ) -> PyResult<PyGridVecEnvCore> {
        let one = PyGridEnvCore::new(
            py,
            start,
            goal,
            sizes,
            max_steps,
            goal_reward,
            step_reward,
            shaping,
            task,
        )?;
        let inner = GridVecEnv::new(one.inner, n).map_err(value_error)?;
        Ok(PyGridVecEnvCore {
            core: VecBinding::new(py, inner, [n, GRID_OBSERVATION_LEN], n),
        })
    }

    /// The largest grid side an episode can have.
    #[getter]
    fn max_side(&self) -> u8 {
        self.core.inner.envs()[0].max_side()
    }

    /// Steps every env with its action (a 1-D int64 array of `0..6`, checked before any env
    /// steps), next-step autoreset; writes the buffers.
    fn step(&mut self, py: Python<'_>, actions: PyReadonlyArray1<'_, i64>) -> PyResult<()> {
        let actions = actions.as_slice().map_err(contiguous)?.to_vec();
        self.core.step(py, &actions)
    }

    /// The seed of env `i`'s episode: a `RobotBallGridCore` reset with it plays the same
    /// episode.
    fn episode_seed(&self, i: usize) -> PyResult<u64> {
        self.core.inner.episode_seed(i).ok_or_else(|| no_env(i))
    }

    /// The state of env `i`, as a dict.
    fn state<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyDict>> {
        state_dict(py, env_at(self.core.inner.envs(), i)?.state())
    }
});
