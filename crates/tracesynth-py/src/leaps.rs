//! The LEAPS / KAREL-HARD tasks' program evaluation from Python: a program scored on a task's
//! instances as the paper scores it ([`tracesynth_karel::leaps_mean`]).

use crate::args::{Int, Text};
use crate::errors::{guard, value_error};
use crate::module::register;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use tracesynth_karel::{leaps_mean, parse, LeapsSetup, TaskSet, LEAPS_TASK_NAMES, MAX_LEAPS_SEEDS};

/// One episode's `(return, actions, terminated)`.
type Episode = (f64, u64, bool);

/// `leaps_evaluate(task, program, seeds, size=None) -> (mean, [(return, actions,
/// terminated), ...])`: `program` (in the task's grammar, LEAPS token syntax for the shipped
/// tasks) run once on each instance `seed` (`0..2**32`; the paper uses 0..16) of the LEAPS task
/// `task` (a prog_policies class name) at `size` (`(H, W)` with the border; the task's), under
/// the task's semantics, in parallel without the GIL. `ValueError` for an unknown task, a bad
/// program, seed or size.
#[pyfunction(name = "leaps_evaluate")]
#[pyo3(signature = (task, program, seeds, size=None))]
pub(crate) fn py_leaps_evaluate(
    py: Python<'_>,
    task: Text,
    program: Text,
    seeds: Vec<Int>,
    size: Option<(usize, usize)>,
) -> PyResult<(f64, Vec<Episode>)> {
    let name = task.get("task")?;
    let set = TaskSet::standard();
    let ready = set.get(name).map_err(value_error)?;
    let Some(kind) = ready.leaps else {
        return Err(PyValueError::new_err(format!(
            "task {name:?} is not a LEAPS task; LEAPS tasks: {}",
            LEAPS_TASK_NAMES.join(", ")
        )));
    };
    let code = parse(program.get("program")?, &ready.grammar)
        .map_err(|e| PyValueError::new_err(format!("program: {e}")))?
        .compile();
    if seeds.len() > MAX_LEAPS_SEEDS {
        return Err(PyValueError::new_err(format!(
            "seeds has {} entries; at most {MAX_LEAPS_SEEDS} (MAX_LEAPS_SEEDS)",
            seeds.len()
        )));
    }
    let seeds = seeds
        .into_iter()
        .enumerate()
        .map(|(i, s)| s.get::<u32>(&format!("seeds[{i}]")))
        .collect::<PyResult<Vec<_>>>()?;
    // A LEAPS task's largest world is its size less the border.
    let (rows, cols) = ready.max_size();
    let size = size.unwrap_or((rows + 2, cols + 2));
    kind.check_size(size)
        .map_err(|e| PyValueError::new_err(format!("size: {e}")))?;
    let setup = LeapsSetup {
        task: kind,
        size,
        semantics: ready.semantics.clone(),
    };
    let (mean, episodes) =
        py.detach(|| guard(|| leaps_mean(&setup, &code, &seeds).map_err(value_error)))?;
    let episodes = episodes
        .iter()
        .map(|e| (e.ret, e.actions, e.terminated))
        .collect();
    Ok((mean, episodes))
}

/// Most items [`PyRandomState::shuffled`] shuffles, 2^24.
const MAX_SHUFFLED: usize = 1 << 24;

/// numpy's legacy `RandomState(seed)` for the calls the LEAPS tasks make:
/// `LeapsRandomState(seed)` with `seed` in `0..2**32`, `randint(low, high)` and `shuffled(n)`
/// (what `shuffle` makes of `list(range(n))`).
#[pyclass(module = "tracesynth._core", name = "LeapsRandomState")]
pub(crate) struct PyRandomState {
    inner: tracesynth_karel::RandomState,
}

#[pymethods]
impl PyRandomState {
    #[new]
    fn new(seed: Int) -> PyResult<PyRandomState> {
        Ok(PyRandomState {
            inner: tracesynth_karel::RandomState::new(seed.get::<u32>("seed")?),
        })
    }

    /// A uniform integer in `low..high`; `ValueError` unless `low < high` and the range has
    /// at most 2**32 values.
    fn randint(&mut self, low: i64, high: i64) -> PyResult<i64> {
        if low >= high || (high as i128 - low as i128) > 1 << 32 {
            return Err(PyValueError::new_err(format!(
                "randint needs low < high with at most 2**32 values, got low={low}, high={high}"
            )));
        }
        Ok(self.inner.randint(low, high))
    }

    /// `list(range(n))` shuffled as numpy's `shuffle` shuffles a list; `n` at most 2**24.
    fn shuffled(&mut self, n: Int) -> PyResult<Vec<u32>> {
        let n = n.within("n", 0..=MAX_SHUFFLED)?;
        let mut items: Vec<u32> = (0..n as u32).collect();
        self.inner.shuffle(&mut items);
        Ok(items)
    }
}

/// The published per-task returns on the LEAPS / KAREL-HARD tasks
/// (`envs/karel/leaps-published.json`, compiled in), as JSON text.
#[pyfunction]
pub(crate) fn leaps_published() -> &'static str {
    include_str!("../../../envs/karel/leaps-published.json")
}

register!(
    /// Adds the LEAPS functions, classes and task names to the module.
    classes: [PyRandomState],
    functions: [py_leaps_evaluate, leaps_published],
    constants: [("LEAPS_TASK_NAMES", LEAPS_TASK_NAMES.to_vec())],
);
