//! The Karel environment's Rust core from Python: one env, a vector of them, and the shipped
//! tasks; the Gymnasium classes in `tracesynth.envs` wrap these.

use crate::args::Text;
use crate::env::single::env_class;
use crate::env::vector::{vec_core, vec_env_class, VecBinding};
use crate::errors::{env_at, guard, value_error};
use crate::karel::world::PyWorld;
use numpy::ndarray::Ix4;
use numpy::{IntoPyArray, PyArray3, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::sync::Arc;
use tracesynth_karel::{
    Dataset, KarelEnv, KarelError, KarelVecEnv, ReadyTask, Task, TaskSet, IDLE_ACTION,
};

/// What an action error adds when an env without the idle action is given it (action 5).
const IDLE_HINT: &str = "; action 5 idles, which a finished program does: make the env with \
                         idle_action=True or use ProgramPolicy(on_end='restart')";

/// A task by name: one of the shipped tasks, or `bench:<problem id>` of the standard set.
fn named(name: &str) -> PyResult<ReadyTask> {
    match name.strip_prefix("bench:") {
        Some(id) => {
            let data = Dataset::standard();
            let problem = data.problems.iter().find(|p| p.id == id).ok_or_else(|| {
                PyValueError::new_err(format!("no benchmark problem {id:?} in the standard set"))
            })?;
            ReadyTask::of_problem(problem).map_err(value_error)
        }
        None => TaskSet::standard().get(name).cloned().map_err(value_error),
    }
}

/// The task `name` as JSON (the format of a task in `envs/karel/tasks.json`).
#[pyfunction(name = "task_json")]
pub(crate) fn py_task_json(name: Text) -> PyResult<String> {
    serde_json::to_string(&named(name.get("name")?)?.task)
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The shipped tasks' names and the default one.
#[pyfunction(name = "task_names")]
pub(crate) fn py_task_names() -> (Vec<String>, String) {
    let set = TaskSet::standard();
    (set.names().map(String::from).collect(), set.default.clone())
}

fn ready(name: &Text, json: &Text) -> PyResult<Arc<ReadyTask>> {
    let (name, json) = (name.get("name")?, json.get("task_json")?);
    let task: Task = serde_json::from_str(json)
        .map_err(|e| PyValueError::new_err(format!("task {name:?}: {e}")))?;
    Ok(Arc::new(task.ready(name).map_err(value_error)?))
}

/// One Karel env: `KarelEnvCore(name, task_json, canvas=None)`.
#[pyclass(module = "tracesynth._core", name = "KarelEnvCore")]
pub(crate) struct PyEnvCore {
    inner: KarelEnv,
}

env_class!(PyEnvCore, obs = PyArray3<u8>, getters = {
    /// `(channels, rows + 2, cols + 2)` of the canvas.
    observation_shape: (usize, usize, usize),
    /// Whether the last action crashed (only under a crashing semantics).
    crashed: bool,
    /// Whether the last step, if it terminated the episode, did so by success: the goal
    /// reached, or a LEAPS task's own success (not one of its failures, nor a crash).
    succeeded: bool,
}, {
    #[new]
    #[pyo3(signature = (name, task_json, canvas=None))]
    fn new(name: Text, task_json: Text, canvas: Option<(usize, usize)>) -> PyResult<PyEnvCore> {
        let task = ready(&name, &task_json)?;
        Ok(PyEnvCore {
            inner: KarelEnv::new(task, canvas).map_err(value_error)?,
        })
    }

    /// Starts an episode in `world`, a `World` that fits the canvas (a LEAPS task derives its
    /// reward state from it; Snake's later food comes from `RandomState(seed mod 2**32)`);
    /// returns its first observation. `ValueError` for a world the task cannot start in.
    fn reset_world<'py>(
        &mut self,
        py: Python<'py>,
        world: &PyWorld,
        seed: u64,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        guard(|| {
            self.inner
                .reset_to(world.inner.clone(), seed)
                .map_err(value_error)
        })?;
        self.observation(py)
    }

    /// Performs action `0..5`, or idles for `IDLE_ACTION` (5); returns `(observation, reward,
    /// terminated, truncated)`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: i64,
    ) -> PyResult<(Bound<'py, PyArray3<u8>>, f64, bool, bool)> {
        let a = u8::try_from(action)
            .ok()
            .and_then(|a| tracesynth_karel::vec_action(a).ok())
            .ok_or_else(|| PyValueError::new_err(format!("action {action} is not in 0..6")))?;
        let s = guard(|| {
            Ok(match a {
                Some(a) => self.inner.step(a),
                None => self.inner.idle(),
            })
        })?;
        Ok((self.observation(py)?, s.reward, s.terminated, s.truncated))
    }

    /// The action index of idling.
    #[classattr]
    const IDLE_ACTION: u8 = IDLE_ACTION;

    /// What an action error adds when an env without the idle action is given it.
    #[classattr]
    const IDLE_HINT: &'static str = IDLE_HINT;

    /// The current observation, a new array.
    fn observation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let (c, h, w) = self.inner.observation_shape();
        let mut out = vec![0u8; c * h * w];
        self.inner.write_observation(&mut out);
        out.into_pyarray(py).reshape([c, h, w])
    }

    /// The world now.
    fn world(&self) -> PyWorld {
        PyWorld {
            inner: self.inner.world().clone(),
        }
    }

    /// The episode's goal.
    fn goal(&self) -> PyWorld {
        PyWorld {
            inner: self.inner.goal().clone(),
        }
    }

    /// Largest `cell` of `render_rgb`, in pixels.
    #[classattr]
    const MAX_CELL_PIXELS: usize = tracesynth_karel::MAX_CELL_PIXELS;

    /// Largest frame of `render_rgb`, in bytes.
    #[classattr]
    const MAX_FRAME_BYTES: usize = tracesynth_karel::MAX_FRAME_BYTES;

    /// Largest side of a canvas.
    #[classattr]
    const MAX_SIDE: usize = tracesynth_karel::MAX_SIDE;

    /// The world drawn as RGB, `(height, width, 3)` uint8: the episode's world (not the
    /// canvas its observations are padded to), with the bag's strip under a finite bag;
    /// `cell` pixels per cell (drawn as at least 14; at most `MAX_CELL_PIXELS`, 256, and a
    /// frame of at most `MAX_FRAME_BYTES`, 256 MiB: a `ValueError` otherwise).
    #[pyo3(signature = (cell=tracesynth_karel::CELL_PIXELS), text_signature = "($self, cell=32)")]
    fn render_rgb<'py>(&self, py: Python<'py>, cell: usize) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let (world, bag) = (self.inner.world(), self.inner.task().semantics.bag);
        let (h, w) = tracesynth_karel::frame_size(world, bag, cell).map_err(value_error)?;
        // Drawn straight into the NumPy array: one frame buffer, no copy.
        let frame = PyArray3::<u8>::zeros(py, [h, w, 3], false);
        {
            let mut pixels = frame.readwrite();
            let out = pixels.as_slice_mut().expect("a new array is contiguous");
            guard(|| {
                tracesynth_karel::render_rgb_into(world, bag, cell, out).map_err(value_error)
            })?;
        }
        Ok(frame)
    }
});

vec_core!(
    KarelVecEnv,
    u8,
    f64,
    u8,
    KarelError,
    |env: &KarelEnv| (env.steps(), env.succeeded()),
    reset_ended
);

/// `n` Karel envs stepped together in Rust:
/// `KarelVecEnvCore(name, task_json, n, canvas=None, idle_action=False)`. `reset` and `step`
/// write into arrays the core owns (`obs`, `rewards`, `terminated`, `truncated`, and the info
/// arrays `steps`, `success`), overwritten by the next call.
#[pyclass(module = "tracesynth._core", name = "KarelVecEnvCore")]
pub(crate) struct PyVecEnvCore {
    core: VecBinding<KarelVecEnv, Ix4>,
    /// The number of action indices: 5 primitives, and idle when offered.
    actions: u8,
}

vec_env_class!(PyVecEnvCore, info = "terminated without a crash", {
    /// Most envs in one vector env.
    #[classattr]
    const MAX_ENVS: usize = tracesynth_karel::MAX_ENVS;

    /// Most bytes of a vector env's observations together.
    #[classattr]
    const MAX_OBSERVATION_BYTES: usize = tracesynth_karel::MAX_VEC_OBSERVATION_BYTES;

    #[new]
    #[pyo3(signature = (name, task_json, n, canvas=None, idle_action=false))]
    fn new(
        py: Python<'_>,
        name: Text,
        task_json: Text,
        n: usize,
        canvas: Option<(usize, usize)>,
        idle_action: bool,
    ) -> PyResult<PyVecEnvCore> {
        let inner = KarelVecEnv::new(ready(&name, &task_json)?, n, canvas).map_err(value_error)?;
        let (c, h, w) = inner.envs()[0].observation_shape();
        Ok(PyVecEnvCore {
            core: VecBinding::new(py, inner, [n, c, h, w], n),
            actions: 5 + u8::from(idle_action),
        })
    }

    /// Steps every env with its action (a 1-D int64 array of `0..5`, or `0..6` with the idle
    /// action), next-step autoreset; writes the buffers and the info arrays. The GIL is
    /// released.
    fn step(&mut self, py: Python<'_>, actions: PyReadonlyArray1<'_, i64>) -> PyResult<()> {
        let (n, count) = (self.core.inner.envs().len(), self.actions);
        let actions: Vec<u8> = actions
            .as_array()
            .iter()
            .map(|&a| u8::try_from(a).ok().filter(|&a| a < count))
            .collect::<Option<_>>()
            .filter(|a: &Vec<u8>| a.len() == n)
            .ok_or_else(|| {
                let idle = i64::from(IDLE_ACTION);
                let idled = count == 5 && actions.as_array().iter().any(|&a| a == idle);
                let hint = if idled { IDLE_HINT } else { "" };
                PyValueError::new_err(format!("actions must be {n} integers in 0..{count}{hint}"))
            })?;
        self.core.step(py, &actions)
    }

    /// Resets the envs whose episode ended on the last step (same-step autoreset); writes
    /// their new observations into `obs`. Returns how many.
    fn reset_ended(&mut self, py: Python<'_>) -> PyResult<usize> {
        self.core.reset_ended(py)
    }

    /// The world of env `i`.
    fn world(&self, i: usize) -> PyResult<PyWorld> {
        Ok(PyWorld {
            inner: env_at(self.core.inner.envs(), i)?.world().clone(),
        })
    }

    /// The goal of env `i`'s episode.
    fn goal(&self, i: usize) -> PyResult<PyWorld> {
        Ok(PyWorld {
            inner: env_at(self.core.inner.envs(), i)?.goal().clone(),
        })
    }
});
