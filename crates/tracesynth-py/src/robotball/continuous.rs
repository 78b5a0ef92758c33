//! The continuous robot-and-ball env's Rust core from Python (`RobotBall-v0`), one env and a
//! vector of them; the Gymnasium classes in `tracesynth.robotball` wrap these.

use crate::args::Text;
use crate::env::single::env_class;
use crate::env::vector::{vec_core, vec_env_class, VecBinding};
use crate::errors::{env_at, guard, guarded, value_error};
use crate::robotball::state::state_dict;
use numpy::ndarray::Ix2;
use numpy::{PyArray1, PyArray3, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tracesynth_robotball::RobotBallError;
use tracesynth_robotball::{Instance, ReadyTask, Task};
use tracesynth_robotball_continuous::env::{
    check_action, observation_bounds, ContinuousEnv, ContinuousVecEnv, MAX_ENVS, OBSERVATION_LEN,
};
use tracesynth_robotball_continuous::render::{
    frame_size, render_rgb_into, CELL_PIXELS, MAX_CELL_PIXELS, MAX_FRAME_BYTES,
};
use tracesynth_robotball_continuous::TaskSet;

/// A task from its name and its JSON (the format of a task in `envs/robotball/tasks.json`),
/// checked as the task file's are.
fn ready(name: &Text, json: &Text) -> PyResult<ReadyTask> {
    let (name, json) = (name.get("name")?, json.get("task_json")?);
    let task: Task = serde_json::from_str(json)
        .map_err(|e| PyValueError::new_err(format!("task {name:?}: {e}")))?;
    task.ready(name).map_err(value_error)
}

/// An action from a float32 array (the fast path) or any sequence of three numbers.
fn action(value: &Bound<'_, PyAny>) -> PyResult<[f32; 3]> {
    if let Ok(array) = value.cast::<PyArray1<f32>>() {
        if let Ok(slice) = array.readonly().as_slice() {
            return check_action(slice).map_err(value_error);
        }
    }
    match value.extract::<Vec<f32>>() {
        Ok(v) => check_action(&v).map_err(value_error),
        Err(_) => Err(PyValueError::new_err(format!(
            "an action is [vx, vy, grip], three numbers each in [-1, 1]; got {}",
            value.repr().map_or_else(|_| "?".into(), |r| r.to_string())
        ))),
    }
}

/// An episode's instance as a dict: `start` (a grid state dict) and `goal` (a cell).
fn instance_dict<'py>(py: Python<'py>, i: &Instance) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("start", state_dict(py, &i.start)?)?;
    d.set_item("goal", i.goal)?;
    Ok(d)
}

/// The observation's `(low, high)` bounds as lists.
type Bounds = (Vec<f32>, Vec<f32>);

fn bounds(env: &ContinuousEnv) -> Bounds {
    let (low, high) = observation_bounds(env.task(), env.params());
    (low.to_vec(), high.to_vec())
}

/// One continuous env: `RobotBallEnvCore(name, task_json)`, in the shipped world.
#[pyclass(module = "tracesynth._core", name = "RobotBallEnvCore")]
pub(crate) struct PyContinuousEnvCore {
    inner: ContinuousEnv,
}

env_class!(PyContinuousEnvCore, obs = PyArray1<f32>, {
    /// Largest `cell` of `render_rgb`, in pixels.
    #[classattr]
    const MAX_CELL_PIXELS: usize = MAX_CELL_PIXELS;

    /// Largest frame of `render_rgb`, in bytes.
    #[classattr]
    const MAX_FRAME_BYTES: usize = MAX_FRAME_BYTES;

    #[new]
    fn new(name: Text, task_json: Text) -> PyResult<PyContinuousEnvCore> {
        guard(|| {
            let task = ready(&name, &task_json)?;
            Ok(PyContinuousEnvCore {
                inner: ContinuousEnv::new(task, TaskSet::standard().world),
            })
        })
    }

    /// Checks `action` as `step` does (a `ValueError` unless it is `[vx, vy, grip]`, each in
    /// `[-1, 1]`), stepping nothing.
    #[staticmethod]
    fn check_action(action: &Bound<'_, PyAny>) -> PyResult<()> {
        self::action(action).map(|_| ())
    }

    /// The shipped task `name` as JSON (the format of a task in `envs/robotball/tasks.json`).
    #[staticmethod]
    fn task_json(name: Text) -> PyResult<String> {
        let set = TaskSet::standard();
        let task = set.get(name.get("name")?).map_err(value_error)?;
        serde_json::to_string(&task.task).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The shipped tasks' names and the default one.
    #[staticmethod]
    fn task_names() -> (Vec<String>, String) {
        let set = TaskSet::standard();
        (set.names().map(String::from).collect(), set.default.clone())
    }

    /// The shipped world's parameters as JSON (the `world` of `envs/robotball/tasks.json`).
    #[staticmethod]
    fn world_json() -> PyResult<String> {
        serde_json::to_string(&TaskSet::standard().world)
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The observation's `(low, high)` bounds.
    #[getter]
    fn observation_bounds(&self) -> Bounds {
        bounds(&self.inner)
    }

    /// Performs `action` (`[vx, vy, grip]`, each in `[-1, 1]`: a float32 array or any sequence
    /// of three numbers; anything else is a `ValueError`); returns `(observation, reward,
    /// terminated, truncated)`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, f64, bool, bool)> {
        let a = self::action(action)?;
        let s = guard(|| Ok(self.inner.step(a)))?;
        Ok((
            self.observation(py)?,
            f64::from(s.reward),
            s.terminated,
            s.truncated,
        ))
    }

    /// The observation now, a new float32 array of 12.
    fn observation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let mut obs = [0.0; OBSERVATION_LEN];
        guarded(|| self.inner.write_observation(&mut obs))?;
        Ok(PyArray1::from_slice(py, &obs))
    }

    /// Whether the ball lies, not held, at rest inside the goal cell.
    fn succeeded(&self) -> bool {
        self.inner.succeeded()
    }

    /// The episode's grid instance: `{"start": state dict, "goal": (x, y)}`.
    fn instance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        instance_dict(py, &self.inner.instance())
    }

    /// The world drawn as RGB, `(height, width, 3)` uint8: the episode's arena and its wall
    /// border (not the task's largest arena), `cell` pixels per cell (drawn as at least 8; at
    /// most `MAX_CELL_PIXELS`, 256, and a frame of at most `MAX_FRAME_BYTES`, 256 MiB: a
    /// `ValueError` otherwise).
    #[pyo3(signature = (cell=CELL_PIXELS), text_signature = "($self, cell=32)")]
    fn render_rgb<'py>(&self, py: Python<'py>, cell: usize) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let canvas = self.inner.world().size();
        let (h, w) = frame_size(canvas, cell).map_err(value_error)?;
        let frame = PyArray3::<u8>::zeros(py, [h, w, 3], false);
        {
            let mut pixels = frame.readwrite();
            let out = pixels.as_slice_mut().expect("a new array is contiguous");
            let env = &self.inner;
            guard(|| {
                render_rgb_into(env.world(), env.instance().goal, canvas, cell, out)
                    .map_err(value_error)
            })?;
        }
        Ok(frame)
    }
});

vec_core!(
    ContinuousVecEnv,
    f32,
    f32,
    f32,
    RobotBallError,
    |env: &ContinuousEnv| (env.steps(), true),
    reset_ended
);

/// `n` continuous envs stepped together in Rust: `RobotBallVecEnvCore(name, task_json, n)`.
/// `reset`, `step` and `reset_ended` write into arrays the core owns (`obs` `(n, 12)`,
/// `rewards`, `terminated`, `truncated`), overwritten by the next call.
#[pyclass(module = "tracesynth._core", name = "RobotBallVecEnvCore")]
pub(crate) struct PyContinuousVecEnvCore {
    core: VecBinding<ContinuousVecEnv, Ix2>,
}

vec_env_class!(PyContinuousVecEnvCore, info = "the same as `terminated`", {
    /// Most envs in one vector env.
    #[classattr]
    const MAX_ENVS: usize = MAX_ENVS;

    #[new]
    fn new(
        py: Python<'_>,
        name: Text,
        task_json: Text,
        n: usize,
    ) -> PyResult<PyContinuousVecEnvCore> {
        let task = ready(&name, &task_json)?;
        let inner = guard(|| {
            ContinuousVecEnv::new(&task, TaskSet::standard().world, n).map_err(value_error)
        })?;
        Ok(PyContinuousVecEnvCore {
            core: VecBinding::new(py, inner, [n, OBSERVATION_LEN], n),
        })
    }

    /// The observation's `(low, high)` bounds, the same for every env.
    #[getter]
    fn observation_bounds(&self) -> Bounds {
        bounds(&self.core.inner.envs()[0])
    }

    /// Steps every env with its row of `actions`, a float32 array of shape `(n, 3)`, each
    /// number in `[-1, 1]` (checked in Rust before any env steps), with next-step autoreset;
    /// writes the buffers. The GIL is released while the envs step (in parallel from 64).
    fn step(&mut self, py: Python<'_>, actions: PyReadonlyArrayDyn<'_, f32>) -> PyResult<()> {
        let n = self.core.inner.envs().len();
        if actions.shape() != [n, 3] {
            return Err(PyValueError::new_err(format!(
                "actions must have shape ({n}, 3), got {:?}",
                actions.shape()
            )));
        }
        // A copy, so that no Python thread can write to the actions while the envs step.
        let actions: Vec<f32> = match actions.as_slice() {
            Ok(slice) => slice.to_vec(),
            Err(_) => actions.as_array().iter().copied().collect(),
        };
        self.core.step(py, &actions)
    }

    /// Resets now the envs whose episode ended on the last step (same-step autoreset, as
    /// stable-baselines3 does), writing their first observations into `obs`. Returns how many.
    fn reset_ended(&mut self, py: Python<'_>) -> PyResult<usize> {
        self.core.reset_ended(py)
    }

    /// The grid instance of env `i`'s episode: `{"start": state dict, "goal": (x, y)}`.
    fn instance<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyDict>> {
        instance_dict(py, &env_at(self.core.inner.envs(), i)?.instance())
    }

    /// The seed of env `i`'s episode: a single core reset with it plays the same episode.
    fn episode_seed(&self, i: usize) -> PyResult<u64> {
        Ok(env_at(self.core.inner.envs(), i)?.seed())
    }

    /// Per env: whether its ball lies, not held, at rest inside the goal cell.
    fn succeeded(&self) -> Vec<bool> {
        self.core
            .inner
            .envs()
            .iter()
            .map(ContinuousEnv::succeeded)
            .collect()
    }
});
