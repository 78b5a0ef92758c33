//! Grid benchmark datasets from Python: `GridDataset` (generate, load, save), `GridProblem`,
//! and `grid_bench`, the engine's resumable runner over them.

use crate::args::{ints, Int, PathArg, Text};
use crate::dataset::wrapper::{dataset_class, problem_class};
use crate::errors::{guard, value_error};
use crate::pickle::{only_problem, reduce_to};
use crate::progress::generating;
use crate::robotball::state::state_dict;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use tracesynth_robotball::{
    generate_grid_with_progress, grid_domain, GridDataset, GridGenerator, GridProblem,
};

/// A set of robot-and-ball grid benchmark problems in the versioned JSON format
/// (`envs/robotball/grid-dataset.schema.json`).
#[pyclass(module = "tracesynth._core", name = "GridDataset", frozen, eq)]
#[derive(PartialEq)]
pub(crate) struct PyGridDataset {
    pub(crate) inner: GridDataset,
}

/// One grid problem: demonstrations of a reference program, and held-out worlds. States are
/// dicts (`robot`, `ball`, `holds`, `size`).
#[pyclass(module = "tracesynth._core", name = "GridProblem", frozen, eq)]
#[derive(PartialEq)]
pub(crate) struct PyGridProblem {
    pub(crate) inner: GridProblem,
}

dataset_class!(PyGridDataset(GridDataset) of PyGridProblem, "GridDataset", {
    /// Generates a dataset; every argument is a generator parameter and the defaults make the
    /// shipped standard set. Parallel, GIL released, deterministic for `seed` whatever the
    /// thread count. `progress` is `False`, `True` (a tqdm bar of the problems found, with the
    /// attempts made) or a callable taking `(found, total, attempts)`, called after every
    /// batch of attempts.
    #[allow(clippy::too_many_arguments)] // the keyword arguments of the Python signature
    #[staticmethod]
    #[pyo3(signature = (*, depths=ints(&[7, 8, 9]), per_depth=Int::Value(50), worlds=Int::Value(5), held_out=Int::Value(5), sizes=(Int::Value(4), Int::Value(8)), max_actions=Int::Value(20), carry=true, max_size=Int::Value(18), seed=Int::Value(0), max_attempts=Int::Value(2_000_000), progress=None), text_signature = "(*, depths=[7, 8, 9], per_depth=50, worlds=5, held_out=5, sizes=(4, 8), max_actions=20, carry=True, max_size=18, seed=0, max_attempts=2000000, progress=False)")]
    fn generate(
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
        progress: Option<Bound<'_, PyAny>>,
        py: Python<'_>,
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
        let inner = generating(py, progress.as_ref(), |r| {
            generate_grid_with_progress(&params, r)
        })?;
        Ok(PyGridDataset { inner })
    }

    /// The standard set shipped with tracesynth (`envs/robotball/grid-benchmark.json`): 150
    /// problems, 50 at each of depths 7, 8 and 9, made by the generator's defaults.
    #[staticmethod]
    fn standard(py: Python<'_>) -> PyResult<PyGridDataset> {
        let inner = py.detach(|| guard(|| Ok(GridDataset::standard())))?;
        Ok(PyGridDataset { inner })
    }

});

problem_class!(PyGridProblem(GridDataset), "GridProblem", {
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
});
