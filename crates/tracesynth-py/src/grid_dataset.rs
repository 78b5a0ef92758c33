//! Grid benchmark datasets from Python: `GridDataset` (generate, load, save), `GridProblem`,
//! and `grid_bench`, the engine's resumable runner over them.

use crate::args::{ints, Int, PathArg, Text};
use crate::dataset::progress_line;
use crate::{guard, only_problem, reduce_to};
use pyo3::exceptions::{PyIndexError, PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use tracesynth_harness::{BenchPrior, StandInPrior};
use tracesynth_robotball::{
    generate_grid, grid_domain, GridDataset, GridGenerator, GridProblem, GridState, RobotBallError,
};

pub(crate) fn grid_error(e: RobotBallError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A state as a dict: `robot` and `ball` as `(x, y)`, `holds`, `size`.
pub(crate) fn state_dict<'py>(py: Python<'py>, s: &GridState) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("robot", s.robot)?;
    d.set_item("ball", s.ball)?;
    d.set_item("holds", s.holds)?;
    d.set_item("size", s.size)?;
    Ok(d)
}

/// A set of robot-and-ball grid benchmark problems in the versioned JSON format
/// (`envs/robotball/grid-dataset.schema.json`).
#[pyclass(module = "tracesynth._core", name = "GridDataset", frozen, eq)]
#[derive(PartialEq)]
pub(crate) struct PyGridDataset {
    inner: GridDataset,
}

/// One grid problem: demonstrations of a reference program, and held-out worlds. States are
/// dicts (`robot`, `ball`, `holds`, `size`).
#[pyclass(module = "tracesynth._core", name = "GridProblem", frozen, eq)]
#[derive(PartialEq)]
pub(crate) struct PyGridProblem {
    inner: GridProblem,
}

#[pymethods]
impl PyGridDataset {
    /// Generates a dataset; every argument is a generator parameter and the defaults make the
    /// shipped standard set. Parallel, GIL released, deterministic for `seed` whatever the
    /// thread count.
    #[staticmethod]
    #[pyo3(signature = (*, depths=ints(&[7, 8, 9]), per_depth=Int::Value(50), worlds=Int::Value(5), held_out=Int::Value(5), sizes=(Int::Value(4), Int::Value(8)), max_actions=Int::Value(20), carry=true, max_size=Int::Value(18), seed=Int::Value(0), max_attempts=Int::Value(2_000_000)))]
    #[allow(clippy::too_many_arguments)] // the keyword arguments of the Python signature
    fn generate(
        py: Python<'_>,
        depths: Vec<Int>,
        per_depth: Int,
        worlds: Int,
        held_out: Int,
        sizes: (Int, Int),
        max_actions: Int,
        carry: bool,
        max_size: Int,
        seed: Int,
        max_attempts: Int,
    ) -> PyResult<PyGridDataset> {
        let params = GridGenerator {
            depths: Int::get_all(&depths, "depths", 0..=usize::MAX)?,
            per_depth: per_depth.get("per_depth")?,
            worlds: worlds.get("worlds")?,
            held_out: held_out.get("held_out")?,
            sizes: (
                sizes.0.get("sizes' minimum")?,
                sizes.1.get("sizes' maximum")?,
            ),
            max_actions: max_actions.get("max_actions")?,
            carry,
            max_size: max_size.get("max_size")?,
            seed: seed.get("seed")?,
            max_attempts: max_attempts.get("max_attempts")?,
        };
        let inner = py.detach(|| guard(|| generate_grid(&params).map_err(grid_error)))?;
        Ok(PyGridDataset { inner })
    }

    /// The standard set shipped with tracesynth (`envs/robotball/grid-benchmark.json`): 150
    /// problems, 50 at each of depths 7, 8 and 9, made by the generator's defaults.
    #[staticmethod]
    fn standard(py: Python<'_>) -> PyResult<PyGridDataset> {
        let inner = py.detach(|| guard(|| Ok(GridDataset::standard())))?;
        Ok(PyGridDataset { inner })
    }

    /// Reads and validates a dataset file; `ValueError` names the problem and field at fault.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathArg) -> PyResult<PyGridDataset> {
        let path = path.get("path")?;
        let inner = py.detach(|| guard(|| GridDataset::load(path).map_err(grid_error)))?;
        Ok(PyGridDataset { inner })
    }

    /// Reads and validates a dataset from its JSON text.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: Text) -> PyResult<PyGridDataset> {
        let text = text.get("text")?;
        let inner = py.detach(|| guard(|| GridDataset::from_json(text).map_err(grid_error)))?;
        Ok(PyGridDataset { inner })
    }

    /// The dataset as JSON.
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// Writes the dataset atomically (a temporary file, then a rename).
    fn save(&self, path: PathArg) -> PyResult<()> {
        let path = path.get("path")?;
        guard(|| self.inner.save(path).map_err(grid_error))
    }

    /// The generator parameters that made the set (a dict), or `None`.
    #[getter]
    fn generator(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let json = serde_json::to_string(&self.inner.generator)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(py.import("json")?.call_method1("loads", (json,))?.unbind())
    }

    /// The problems' ids, in order.
    #[getter]
    fn ids(&self) -> Vec<String> {
        self.inner.problems.iter().map(|p| p.id.clone()).collect()
    }

    fn __len__(&self) -> usize {
        self.inner.problems.len()
    }

    /// A problem by position or by id.
    fn __getitem__(&self, key: &Bound<'_, PyAny>) -> PyResult<PyGridProblem> {
        let problems = &self.inner.problems;
        let found = if let Ok(i) = key.extract::<isize>() {
            let n = problems.len() as isize;
            let at = if i < 0 { i + n } else { i };
            (0..n)
                .contains(&at)
                .then(|| &problems[at as usize])
                .ok_or_else(|| PyIndexError::new_err(format!("problem {i} of {n}")))?
        } else {
            let id = key.extract::<Text>()?;
            let id = id.get("key")?;
            problems
                .iter()
                .find(|p| p.id == id)
                .ok_or_else(|| PyKeyError::new_err(id.to_string()))?
        };
        Ok(PyGridProblem {
            inner: found.clone(),
        })
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        reduce_to::<PyGridDataset>(py, "from_json", (self.inner.to_json(),))
    }

    fn __repr__(&self) -> String {
        format!("GridDataset({} problems)", self.inner.problems.len())
    }
}

#[pymethods]
impl PyGridProblem {
    /// The problem's id, unique in its dataset.
    #[getter]
    fn id(&self) -> String {
        self.inner.id.clone()
    }

    /// The reference program's depth (nodes on its longest root-to-leaf path, as the thesis
    /// counts it).
    #[getter]
    fn depth(&self) -> usize {
        self.inner.depth
    }

    /// The reference program's text in the grid DSL.
    #[getter]
    fn program(&self) -> String {
        self.inner.program_text()
    }

    /// The demonstrations: `(input, trace, output)` triples of state dicts.
    #[getter]
    fn examples<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyAny>>> {
        self.inner
            .examples
            .iter()
            .map(|e| {
                let trace = e
                    .trace
                    .iter()
                    .map(|s| state_dict(py, s))
                    .collect::<PyResult<Vec<_>>>()?;
                let triple = (state_dict(py, &e.input)?, trace, state_dict(py, &e.output)?);
                Ok(triple.into_pyobject(py)?.into_any())
            })
            .collect()
    }

    /// The held-out worlds with the reference output on each: `(input, output)` pairs.
    #[getter]
    fn held_out<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Vec<(Bound<'py, PyDict>, Bound<'py, PyDict>)>> {
        self.inner
            .held_out
            .iter()
            .map(|h| Ok((state_dict(py, &h.input)?, state_dict(py, &h.output)?)))
            .collect()
    }

    /// The fraction of held-out worlds on which `program` (grid DSL text) ends in the
    /// reference output (`None` without held-out worlds); `ValueError` if it does not parse.
    fn transfer(&self, py: Python<'_>, program: Text) -> PyResult<Option<f64>> {
        let tree = grid_domain()
            .parse_tree(program.get("program")?)
            .map_err(PyValueError::new_err)?;
        py.detach(|| guard(|| Ok(self.inner.transfer(&tree))))
    }

    /// Rebuilds a problem from the JSON of the one-problem dataset `__reduce__` wrote (for
    /// pickle).
    #[staticmethod]
    #[pyo3(name = "_from_json")]
    fn from_json(text: Text) -> PyResult<PyGridProblem> {
        let set = GridDataset::from_json(text.get("text")?).map_err(grid_error)?;
        let inner = only_problem(set.problems)?;
        Ok(PyGridProblem { inner })
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let set = GridDataset {
            generator: None,
            problems: vec![self.inner.clone()],
        };
        reduce_to::<PyGridProblem>(py, "_from_json", (set.to_json(),))
    }

    fn __repr__(&self) -> String {
        format!(
            "GridProblem({:?}, depth={}, program={:?})",
            self.inner.id,
            self.inner.depth,
            self.inner.program_text()
        )
    }
}

/// Runs configurations over a grid dataset in parallel, appending one JSON row per (problem,
/// configuration) to `out` and resuming from what `out` holds; rows have the format of
/// `bench`'s. Arguments as `bench`'s, with the grid's limits by default (programs of depth at
/// most 9 and at most 18 nodes, as the shipped set has). The HYSYNTH rows take
/// `prior="stand-in"`; LLM samples are Karel-only. Returns every row of `out` as a dict. The
/// GIL is released.
#[pyfunction(name = "grid_bench")]
#[pyo3(signature = (dataset, configs, out, *, budget=Int::Value(100_000), max_depth=Int::Value(9), max_size=Int::Value(18), time_limit=None, beam=None, tie_seed=None, cycle=None, max_states=None, equivalence=None, prior=None, prior_samples=None, stand_in_samples=Int::Value(20), stand_in_rate=0.2, seed=Int::Value(0), progress=true))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python signature
pub(crate) fn py_grid_bench(
    py: Python<'_>,
    dataset: &PyGridDataset,
    configs: Vec<Bound<'_, PyAny>>,
    out: PathArg,
    budget: Int,
    max_depth: Int,
    max_size: Int,
    time_limit: Option<f64>,
    beam: Option<Int>,
    tie_seed: Option<Int>,
    cycle: Option<Int>,
    max_states: Option<Int>,
    equivalence: Option<&Bound<'_, PyAny>>,
    prior: Option<Text>,
    prior_samples: Option<PathArg>,
    stand_in_samples: Int,
    stand_in_rate: f64,
    seed: Int,
    progress: bool,
) -> PyResult<Py<PyAny>> {
    if prior_samples.is_some() {
        return Err(PyValueError::new_err(
            "LLM samples are Karel-only: the grid domain's HYSYNTH rows take prior=\"stand-in\"",
        ));
    }
    let out = out.get("out")?;
    let stand_in = StandInPrior {
        samples: stand_in_samples.get("stand_in_samples")?,
        rate: stand_in_rate,
        seed: seed.get("seed")?,
    };
    let prior = match Text::get_opt(&prior, "prior")? {
        None => None,
        Some("stand-in") if (0.0..=1.0).contains(&stand_in_rate) => Some(stand_in),
        Some("stand-in") => {
            return Err(PyValueError::new_err(format!(
                "stand_in_rate must be in [0, 1], got {stand_in_rate}"
            )))
        }
        Some(other) => {
            return Err(PyValueError::new_err(format!(
                "prior must be \"stand-in\" on the grid domain, got {other:?}"
            )))
        }
    };
    let overrides = crate::Overrides::of(beam, tie_seed, cycle, max_states, equivalence)?;
    let configs = configs
        .iter()
        .map(|c| overrides.apply(crate::config(Some(c))?))
        .collect::<PyResult<Vec<_>>>()?;
    let limits = crate::limits(budget, max_depth, max_size, time_limit)?;
    let show = progress_line(progress);
    let prior = prior.as_ref().map(|p| p as &dyn BenchPrior<GridProblem>);
    let rows = py.detach(|| {
        guard(|| {
            tracesynth_harness::run_bench(
                &dataset.inner.problems,
                &configs,
                &limits,
                prior,
                out,
                &show,
            )
            .map_err(|e| PyValueError::new_err(e.to_string()))
        })
    })?;
    let json = serde_json::to_string(&rows).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (json,))?.unbind())
}
