//! `SynthesisResult`: what a search found and its statistics, as the `stats` dict every
//! search of the extension returns.

use crate::karel::program::PyProgram;
use crate::pickle::{reduce_to, to_python};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use tracesynth_engine::{Config, SearchResult, StopReason};

/// The result of `synthesize`: whether it solved the problem, the program, the statistics.
#[pyclass(module = "tracesynth._core", name = "SynthesisResult", frozen)]
pub(crate) struct PySynthesisResult {
    pub(crate) program: Option<PyProgram>,
    pub(crate) stats: Py<PyAny>,
}

#[pymethods]
impl PySynthesisResult {
    /// Whether a program matching every example was found.
    #[getter]
    fn solved(&self) -> bool {
        self.program.is_some()
    }

    /// The program found, or `None`.
    #[getter]
    fn program(&self) -> Option<PyProgram> {
        self.program.clone()
    }

    /// `enumerated` (candidates, those discarded as equivalent included), `equivalent`,
    /// `pruned` (subprograms left out of the bank as equivalent), `resets`, `best_fit`,
    /// `seconds`, `stop`, `cost` and the `config` that ran.
    #[getter]
    fn stats(&self, py: Python<'_>) -> Py<PyAny> {
        self.stats.clone_ref(py)
    }

    /// Rebuilds a result from its program and stats (for pickle).
    #[staticmethod]
    #[pyo3(name = "_from_parts")]
    fn from_parts(program: Option<&PyProgram>, stats: Py<PyAny>) -> PySynthesisResult {
        PySynthesisResult {
            program: program.cloned(),
            stats,
        }
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let parts = (self.program.clone(), self.stats.clone_ref(py));
        reduce_to::<PySynthesisResult>(py, "_from_parts", parts)
    }

    fn __eq__(&self, py: Python<'_>, other: &PySynthesisResult) -> PyResult<bool> {
        Ok(self.program == other.program && self.stats.bind(py).eq(other.stats.bind(py))?)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let program = match &self.program {
            Some(p) => format!("{:?}", p.inner.to_string()),
            None => "None".into(),
        };
        let solved = if self.solved() { "True" } else { "False" };
        let stats = self.stats.bind(py).repr()?;
        Ok(format!(
            "SynthesisResult(solved={solved}, program={program}, stats={stats})"
        ))
    }
}

fn stop_name(stop: StopReason) -> &'static str {
    match stop {
        StopReason::Solved => "solved",
        StopReason::BudgetSpent(_) => "budget_spent",
        StopReason::SpaceExhausted { .. } => "space_exhausted",
        StopReason::NoImprovement(_) => "no_improvement",
        StopReason::TimeLimit(_) => "time_limit",
        StopReason::MemoryLimit(_) => "memory_limit",
        StopReason::SubprogramLimit(_) => "subprogram_limit",
    }
}

/// A search's statistics as the `stats` dict of a result.
pub(crate) fn result_stats(
    py: Python<'_>,
    result: &SearchResult,
    config: &Config,
) -> PyResult<Py<PyAny>> {
    let stats = pyo3::types::PyDict::new(py);
    stats.set_item("stop", stop_name(result.stop))?;
    stats.set_item("stop_reason", result.stop.to_string())?;
    stats.set_item(
        "equivalence",
        format!("{:?}", result.equivalence).to_lowercase(),
    )?;
    stats.set_item("enumerated", result.enumerated)?;
    stats.set_item("equivalent", result.equivalent)?;
    stats.set_item("pruned", result.pruned)?;
    stats.set_item("resets", result.resets)?;
    stats.set_item("best_fit", result.best_fit)?;
    stats.set_item("cost", result.cost)?;
    stats.set_item("seconds", result.seconds)?;
    stats.set_item("config", to_python(py, config)?)?;
    Ok(stats.into_any().unbind())
}
