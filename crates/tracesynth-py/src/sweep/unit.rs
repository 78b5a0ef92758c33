//! `BenchUnit`: one (problem, configuration) of a sweep, with its limits and its prior's rule
//! counts, runnable anywhere: it pickles (its problem by the problem's own pickling, the rest
//! as JSON), so an executor can ship it to another process or machine, and `run` gives the
//! row the local runner would write for it, timings aside.

use crate::dataset::grid::PyGridProblem;
use crate::dataset::karel::PyBenchmarkProblem;
use crate::errors::{guard, value_error};
use crate::pickle::{from_json, reduce_to, to_json, to_python};
use crate::sygus::problem::{row_id, PySygusProblem};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use tracesynth_engine::{Config, Limits};
use tracesynth_harness::{run_unit, unit_key, BenchProblem, BenchRow, UnitPrior};
use tracesynth_sygus::SygusProblem;

/// One unit of a sweep: run it with `run()`, anywhere; it pickles.
#[pyclass(module = "tracesynth._core", name = "BenchUnit", frozen)]
pub(crate) struct PyBenchUnit {
    /// The problem, a `BenchmarkProblem`, `GridProblem` or `SygusProblem`.
    problem: Py<PyAny>,
    config: Config,
    limits: Limits,
    prior: Option<UnitPrior>,
    key: String,
    id: String,
}

impl PyBenchUnit {
    /// The unit of `problem` (its Python object, and the id its rows give it), `config`,
    /// `limits` and `prior`.
    pub(crate) fn new(
        problem: Py<PyAny>,
        id: String,
        config: Config,
        limits: Limits,
        prior: Option<UnitPrior>,
    ) -> PyBenchUnit {
        let key = unit_key(&id, &config, &limits, prior.as_ref().map(|p| &p.source));
        PyBenchUnit {
            problem,
            config,
            limits,
            prior,
            key,
            id,
        }
    }

    /// Runs the unit on `problem`, without the GIL.
    fn run_on<P: BenchProblem + Send>(&self, py: Python<'_>, problem: &P) -> PyResult<BenchRow> {
        py.detach(|| {
            guard(|| {
                run_unit(problem, &self.config, &self.limits, self.prior.as_ref())
                    .map_err(value_error)
            })
        })
    }
}

#[pymethods]
impl PyBenchUnit {
    /// The unit's resume key: its problem, configuration, limits and prior.
    #[getter]
    pub(crate) fn key(&self) -> &str {
        &self.key
    }

    /// The problem's id as its row names it.
    #[getter]
    fn problem_id(&self) -> &str {
        &self.id
    }

    /// The configuration's name.
    #[getter]
    fn config_name(&self) -> &str {
        &self.config.name
    }

    /// Runs the configuration on the problem (GIL released) and returns its row as a dict,
    /// the row `bench` would write for it.
    fn run(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let problem = self.problem.bind(py);
        let row = if let Ok(p) = problem.cast::<PyBenchmarkProblem>() {
            self.run_on(py, &p.get().inner)?
        } else if let Ok(p) = problem.cast::<PyGridProblem>() {
            self.run_on(py, &p.get().inner)?
        } else if let Ok(p) = problem.cast::<PySygusProblem>() {
            let qualified = SygusProblem {
                id: row_id(&p.get().inner),
                ..p.get().inner.clone()
            };
            self.run_on(py, &qualified)?
        } else {
            return Err(PyTypeError::new_err(
                "a unit's problem is a BenchmarkProblem, GridProblem or SygusProblem",
            ));
        };
        to_python(py, &row)
    }

    /// Rebuilds a unit from the parts `__reduce__` wrote (for pickle).
    #[staticmethod]
    #[pyo3(name = "_from_parts")]
    fn from_parts(
        problem: Py<PyAny>,
        id: String,
        config: &str,
        limits: &str,
        prior: &str,
    ) -> PyResult<PyBenchUnit> {
        Ok(PyBenchUnit::new(
            problem,
            id,
            from_json(config, "configuration")?,
            from_json(limits, "limits")?,
            from_json(prior, "prior")?,
        ))
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let parts = (
            self.problem.clone_ref(py),
            self.id.clone(),
            to_json(&self.config)?,
            to_json(&self.limits)?,
            to_json(&self.prior)?,
        );
        reduce_to::<PyBenchUnit>(py, "_from_parts", parts)
    }

    fn __repr__(&self) -> String {
        format!("BenchUnit({:?}, {:?})", self.id, self.config.name)
    }
}
