//! Running a Karel program from Python: `run` and the `Execution` it returns.

use crate::args::{Int, Text};
use crate::errors::guard;
use crate::karel::program::{semantics, PyProgram};
use crate::karel::world::PyWorld;
use crate::pickle::{from_json, reduce_to, to_json};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use tracesynth_karel::{execute_code, execute_traced, snapshot_bytes, Execution, MAX_TRACE_BYTES};

/// The result of `run`: the final world, the trace, the outcome and the counts.
#[pyclass(module = "tracesynth._core", name = "Execution", frozen, eq)]
#[derive(PartialEq)]
pub(crate) struct PyExecution {
    inner: Execution,
}

#[pymethods]
impl PyExecution {
    /// Rebuilds an execution from the JSON `__reduce__` wrote (for pickle).
    #[staticmethod]
    #[pyo3(name = "_from_json")]
    fn from_json(text: Text) -> PyResult<PyExecution> {
        let inner = self::from_json(text.get("text")?, "execution JSON")?;
        Ok(PyExecution { inner })
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        reduce_to::<PyExecution>(py, "_from_json", (to_json(&self.inner)?,))
    }

    /// The world when the run ended.
    #[getter]
    fn r#final(&self) -> PyWorld {
        PyWorld {
            inner: self.inner.final_world.clone(),
        }
    }

    /// The initial world, then a snapshot after every action that changed the world (empty
    /// when `run` was called with `trace=False`), at most `max_trace_bytes` of them (see
    /// `run`).
    #[getter]
    fn trace(&self) -> Vec<PyWorld> {
        self.inner
            .trace
            .iter()
            .map(|w| PyWorld { inner: w.clone() })
            .collect()
    }

    /// `"finished"`, `"crashed"` or `"limit"` (the semantics' budget or the trace bound).
    #[getter]
    fn outcome(&self) -> &'static str {
        self.inner.outcome.kind()
    }

    /// Why the run crashed or hit a limit (`None` when it finished): a crash's cause,
    /// `"statement-call limit"`, `"event limit"`, `"API-call limit"` or `"trace limit"`.
    #[getter]
    fn reason(&self) -> Option<String> {
        self.inner.outcome.reason()
    }

    /// Primitive actions executed, failed ones included.
    #[getter]
    fn actions(&self) -> u64 {
        self.inner.actions
    }

    /// Conditions evaluated.
    #[getter]
    fn condition_checks(&self) -> u64 {
        self.inner.condition_checks
    }

    fn __repr__(&self) -> String {
        format!(
            "Execution(outcome={:?}, reason={:?}, actions={}, condition_checks={}, trace_len={})",
            self.inner.outcome.kind(),
            self.inner.outcome.reason(),
            self.inner.actions,
            self.inner.condition_checks,
            self.inner.trace.len()
        )
    }
}

/// Runs `program` on `world` under a semantics preset; the input world is not changed.
///
/// With `trace`, the trace holds at most `max_trace_bytes` of snapshots (`MAX_TRACE_BYTES`,
/// 64 MiB, by default; a snapshot counts `snapshot_bytes` of the world): a run that would
/// record more ends with outcome `"limit"` and reason `"trace limit"`, its trace the first
/// states that fit and its final world one change further.
#[pyfunction(name = "run")]
#[pyo3(signature = (program, world, semantics=Text::from("thesis"), trace=true, max_trace_bytes=None), text_signature = "(program, world, semantics='thesis', trace=True, max_trace_bytes=None)")]
pub(crate) fn py_run(
    py: Python<'_>,
    program: &PyProgram,
    world: &PyWorld,
    semantics: Text,
    trace: bool,
    max_trace_bytes: Option<Int>,
) -> PyResult<PyExecution> {
    let sem = self::semantics(semantics.get("semantics")?)?;
    let bound = match max_trace_bytes {
        Some(bytes) => bytes.within("max_trace_bytes", 0..=i64::MAX as usize)?,
        None => MAX_TRACE_BYTES,
    };
    let (code, w) = (&program.code, &world.inner);
    py.detach(|| {
        guard(|| {
            Ok(if trace {
                execute_traced(code, w, &sem, bound)
            } else {
                execute_code(code, w, &sem, false)
            })
        })
    })
    .map(|inner| PyExecution { inner })
}

/// The bytes one snapshot of `world` counts against `max_trace_bytes`: the world value and
/// two bytes per cell (its walls and markers).
#[pyfunction(name = "snapshot_bytes")]
pub(crate) fn py_snapshot_bytes(world: &PyWorld) -> usize {
    snapshot_bytes(&world.inner)
}
