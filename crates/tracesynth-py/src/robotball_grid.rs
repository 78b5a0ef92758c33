//! The robot-and-ball grid env's Rust core from Python; `tracesynth.grid.RobotBallGridEnv`
//! wraps it.

use crate::args::Text;
use crate::grid_dataset::{grid_error, state_dict};
use crate::guard;
use numpy::{IntoPyArray, PyArray1, PyArray3, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tracesynth_robotball::{
    grid_domain, program_actions, render_ascii, render_rgb, Episode, GridEnv, GridReward,
    GridState, Primitive, Task,
};

/// The step limit of random and fixed episodes when none is given.
const DEFAULT_MAX_STEPS: u32 = 100;

/// A cell from any sequence of two integers.
fn cell(value: &Bound<'_, PyAny>, what: &str) -> PyResult<(u8, u8)> {
    match value.extract::<Vec<u8>>()?[..] {
        [x, y] => Ok((x, y)),
        _ => Err(PyValueError::new_err(format!("{what} is a cell (x, y)"))),
    }
}

/// A state from a dict with `robot` and `ball` as `(x, y)`, `size`, and optionally `holds`.
pub(crate) fn state_of(d: &Bound<'_, PyDict>) -> PyResult<GridState> {
    let get = |key: &str| {
        d.get_item(key)?
            .ok_or_else(|| PyValueError::new_err(format!("a state needs {key:?}")))
    };
    let holds = match d.get_item("holds")? {
        Some(h) => h.extract()?,
        None => false,
    };
    Ok(GridState {
        robot: cell(&get("robot")?, "robot")?,
        ball: cell(&get("ball")?, "ball")?,
        holds,
        size: get("size")?.extract()?,
    })
}

fn primitive(action: i64) -> PyResult<Primitive> {
    usize::try_from(action)
        .ok()
        .and_then(|a| Primitive::ALL.get(a).copied())
        .ok_or_else(|| PyValueError::new_err(format!("action {action} is not in 0..6")))
}

/// One grid env: `RobotBallGridCore(start=None, goal=None, sizes=(4, 8), max_steps=None,
/// goal_reward=1.0, step_reward=-0.01, shaping=0.1, task=None)`. With `task`, a `(name,
/// task JSON)` pair in the format of `envs/robotball/tasks.json`, episodes are the task's
/// instances and the step limit is the task's grid limit unless `max_steps` is given (which
/// may be shorter than the task's program needs); with
/// `start` (a state dict) and `goal` (a cell) every episode is that one; with neither,
/// episodes are random (a side in `sizes`, the robot, the ball and the goal on uniform cells,
/// the goal away from the ball).
#[pyclass(module = "tracesynth._core", name = "RobotBallGridCore")]
pub(crate) struct PyGridEnvCore {
    inner: GridEnv,
}

#[pymethods]
impl PyGridEnvCore {
    #[new]
    #[pyo3(signature = (start=None, goal=None, sizes=(4, 8), max_steps=None, goal_reward=1.0, step_reward=-0.01, shaping=0.1, task=None))]
    #[allow(clippy::too_many_arguments)] // the keyword arguments of the Python signature
    fn new(
        start: Option<&Bound<'_, PyDict>>,
        goal: Option<(u8, u8)>,
        sizes: (u8, u8),
        max_steps: Option<u32>,
        goal_reward: f64,
        step_reward: f64,
        shaping: f64,
        task: Option<(String, String)>,
    ) -> PyResult<PyGridEnvCore> {
        if max_steps == Some(0) {
            return Err(PyValueError::new_err("max_steps must be at least 1"));
        }
        let reward = GridReward {
            goal: goal_reward,
            step: step_reward,
            shaping,
        };
        let inner = match (start, goal, task) {
            (None, None, Some((name, json))) => {
                let task: Task = serde_json::from_str(&json)
                    .map_err(|e| PyValueError::new_err(format!("task {name:?}: {e}")))?;
                let mut ready = guard(|| task.ready(&name).map_err(grid_error))?;
                if let Some(m) = max_steps {
                    ready.task.max_steps.grid = m;
                }
                GridEnv::task(&ready, reward)
            }
            (Some(_), _, Some(_)) | (_, Some(_), Some(_)) => {
                return Err(PyValueError::new_err(
                    "give a task or a fixed start and goal, not both",
                ))
            }
            (Some(start), Some(goal), None) => {
                let episode = Episode {
                    start: state_of(start)?,
                    goal,
                };
                episode.check().map_err(grid_error)?;
                GridEnv::fixed(episode, max_steps.unwrap_or(DEFAULT_MAX_STEPS), reward)
            }
            (None, None, None) => {
                GridEnv::random(sizes, max_steps.unwrap_or(DEFAULT_MAX_STEPS), reward)
                    .map_err(grid_error)?
            }
            _ => {
                return Err(PyValueError::new_err(
                    "give both start and goal, or neither for random episodes",
                ))
            }
        };
        Ok(PyGridEnvCore { inner })
    }

    /// The largest grid side an episode can have.
    #[getter]
    fn max_side(&self) -> u8 {
        self.inner.max_side()
    }

    /// The step limit.
    #[getter]
    fn max_steps(&self) -> u32 {
        self.inner.max_steps()
    }

    /// Steps taken in the episode.
    #[getter]
    fn steps(&self) -> u32 {
        self.inner.steps()
    }

    /// Starts the episode of `seed`; returns its first observation.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArray1<i64>>> {
        guard(|| {
            self.inner.reset(seed);
            Ok(())
        })?;
        Ok(self.observation(py))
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
        Ok((self.observation(py), s.reward, s.terminated, s.truncated))
    }

    /// `[robot x, robot y, ball x, ball y, holds, size, goal x, goal y]`, a new array.
    fn observation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let obs: Vec<i64> = self.inner.observation().map(i64::from).to_vec();
        obs.into_pyarray(py)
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

    /// The state drawn as RGB, `(height, width, 3)` uint8, on a canvas of the largest side.
    fn render_rgb<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let (pixels, h, w) = guard(|| {
            Ok(render_rgb(
                self.inner.state(),
                self.inner.episode().goal,
                self.inner.max_side(),
            ))
        })?;
        pixels.into_pyarray(py).reshape([h, w, 3])
    }
}

/// The actions (indices into the primitives) that `program`, grid DSL text, performs from
/// `state` (a dict), leaving out those that change nothing: the program as an open-loop
/// policy. `ValueError` when the program does not parse or the state is outside its grid.
#[pyfunction(name = "grid_program_actions")]
pub(crate) fn py_grid_program_actions(
    program: Text,
    state: &Bound<'_, PyDict>,
) -> PyResult<Vec<usize>> {
    let tree = grid_domain()
        .parse_tree(program.get("program")?)
        .map_err(PyValueError::new_err)?;
    let start = state_of(state)?;
    Episode {
        start,
        goal: start.ball,
    }
    .check()
    .map_err(grid_error)?;
    guard(|| {
        Ok(program_actions(grid_domain(), &tree, &start)
            .into_iter()
            .map(|p| p as usize)
            .collect())
    })
}
