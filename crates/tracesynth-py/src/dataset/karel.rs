//! Karel benchmark datasets from Python: `Dataset` (generate, the shipped sets, load, save),
//! `BenchmarkProblem`, and `bench`, the resumable runner over them.

use crate::args::{ints, Int, PathArg, Text};
use crate::dataset::wrapper::{dataset_class, problem_class};
use crate::errors::{guard, value_error};
use crate::karel::program::PyProgram;
use crate::karel::world::{marker_range, side_lengths, PyWorld};
use crate::pickle::{only_problem, reduce_to};
use crate::progress::generating;
use crate::synthesis::problem::{match_mode, PyProblem};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use tracesynth_engine::MatchMode;
use tracesynth_karel::{generate_with_progress, BenchmarkProblem, Dataset, Generator, RandomWorld};

/// A set of Karel benchmark problems in the versioned JSON format
/// (`envs/karel/dataset.schema.json`).
#[pyclass(module = "tracesynth._core", name = "Dataset", frozen, eq)]
#[derive(PartialEq)]
pub(crate) struct PyDataset {
    pub(crate) inner: Dataset,
}

/// One benchmark problem: demonstrations of a reference program, and held-out worlds.
#[pyclass(module = "tracesynth._core", name = "BenchmarkProblem", frozen, eq)]
#[derive(Clone, PartialEq)]
pub(crate) struct PyBenchmarkProblem {
    pub(crate) inner: BenchmarkProblem,
}

fn world(w: &tracesynth_karel::World) -> PyWorld {
    PyWorld { inner: w.clone() }
}

dataset_class!(PyDataset(Dataset) of PyBenchmarkProblem, "Dataset", {
    /// Generates a dataset with the thesis' generator (Section 6.1.2); every argument is one
    /// of its parameters (`depths` as the thesis counts depth, a leaf at 1; `actions` the list
    /// of action targets), the defaults make the standard set. Parallel, GIL released,
    /// deterministic for `seed` whatever the thread count. Bounded: a problem's traces hold
    /// at most `karel.MAX_TRACE_BYTES` together (an attempt needing more is rejected), and
    /// the attempts of each (depth, action target) draw at most 2^30 world cells, so large
    /// worlds get fewer than `max_attempts`; a failed generation names the bound that fired.
    /// `progress` is `False`, `True` (a tqdm bar of the problems found, with the attempts
    /// made) or a callable taking `(found, total, attempts)`, called after every batch.
    #[staticmethod]
    #[pyo3(signature = (*, depths=ints(&[6, 7, 8]), per_depth=Int::Value(50), worlds=Int::Value(5), held_out=Int::Value(5), rows=Int::Value(6), cols=Int::Value(6), wall_prob=0.1, markers=(Int::Value(1), Int::Value(5)), bag=Int::Value(0), actions=ints(&[3, 4, 5, 6]), pick_then_drop=true, fill_without_pick_then_drop=true, max_size=Int::Value(12), seed=Int::Value(0), max_attempts=Int::Value(2_000_000), grammar=Text::from("thesis"), semantics=Text::from("thesis"), progress=None), text_signature = "(*, depths=[6, 7, 8], per_depth=50, worlds=5, held_out=5, rows=6, cols=6, wall_prob=0.1, markers=(1, 5), bag=0, actions=[3, 4, 5, 6], pick_then_drop=True, fill_without_pick_then_drop=True, max_size=12, seed=0, max_attempts=2000000, grammar='thesis', semantics='thesis', progress=False)")]
    #[allow(clippy::too_many_arguments)] // the keyword arguments of the Python signature
    fn generate(
        py: Python<'_>,
        depths: Vec<Int>,
        per_depth: Int,
        worlds: Int,
        held_out: Int,
        rows: Int,
        cols: Int,
        wall_prob: f64,
        markers: (Int, Int),
        bag: Int,
        actions: Vec<Int>,
        pick_then_drop: bool,
        fill_without_pick_then_drop: bool,
        max_size: Int,
        seed: Int,
        max_attempts: Int,
        grammar: Text,
        semantics: Text,
        progress: Option<Bound<'_, PyAny>>,
    ) -> PyResult<PyDataset> {
        let (rows, cols) = side_lengths(rows, cols)?;
        let params = Generator {
            grammar: grammar.get("grammar")?.into(),
            semantics: semantics.get("semantics")?.into(),
            depths: Int::get_all(&depths, "depths", 0..=usize::MAX)?,
            per_depth: per_depth.get("per_depth")?,
            worlds: worlds.get("worlds")?,
            held_out: held_out.get("held_out")?,
            world: RandomWorld {
                rows,
                cols,
                wall_prob,
                markers: marker_range(markers)?,
            },
            bag: bag.get("bag")?,
            actions: Int::get_all(&actions, "actions", 0..=usize::MAX)?,
            pick_then_drop,
            fill_without_pick_then_drop,
            max_size: max_size.get("max_size")?,
            seed: seed.get("seed")?,
            max_attempts: max_attempts.get("max_attempts")?,
        };
        let inner = generating(py, progress.as_ref(), |r| generate_with_progress(&params, r))?;
        Ok(PyDataset { inner })
    }

    /// The standard set shipped with tracesynth (`envs/karel/benchmark.json`): 150 problems,
    /// 50 at each of the thesis' depths 6, 7 and 8, made by the generator's defaults.
    #[staticmethod]
    fn standard(py: Python<'_>) -> PyResult<PyDataset> {
        let inner = py.detach(|| guard(|| Ok(Dataset::standard())))?;
        Ok(PyDataset { inner })
    }

    /// The thesis' own problem set (`envs/karel/thesis-benchmark.json`), converted from its
    /// `karel_dataset_experiments.jls` by `tracesynth dataset import-thesis`: every world a
    /// demonstration, none held out; `source` says what converting it changed.
    #[staticmethod]
    fn thesis(py: Python<'_>) -> PyResult<PyDataset> {
        let inner = py.detach(|| guard(|| Dataset::named("thesis").map_err(value_error)))?;
        Ok(PyDataset { inner })
    }

    /// A shipped set by name: one of `Dataset.SHIPPED` (`"standard"`, `"thesis"`, and
    /// `"karel-package-shallow"` and `"karel-package-deep"`: 60 problems each drawn the way PyPI
    /// `karel` 1.3.0 draws them, by `tracesynth dataset karel-package`).
    #[staticmethod]
    fn named(py: Python<'_>, name: Text) -> PyResult<PyDataset> {
        let name = name.get("name")?;
        let inner = py.detach(|| guard(|| Dataset::named(name).map_err(value_error)))?;
        Ok(PyDataset { inner })
    }

    /// The names `Dataset.named` takes.
    #[classattr]
    #[allow(non_snake_case)] // a constant of the Python class
    fn SHIPPED() -> Vec<&'static str> {
        tracesynth_karel::SHIPPED.to_vec()
    }

    /// The format version this tracesynth reads and writes (the `version` field).
    #[classattr]
    #[allow(non_snake_case)] // a constant of the Python class
    fn VERSION() -> u32 {
        tracesynth_karel::DATASET_VERSION
    }

    /// Where a set converted from elsewhere comes from and what converting it changed (a
    /// dict: `repository`, `path`, `commit`, `converted_by`, `notes`), or `None`.
    #[getter]
    fn source(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        crate::pickle::to_python(py, &self.inner.source)
    }
});

problem_class!(PyBenchmarkProblem(Dataset), "BenchmarkProblem", {
    /// The reference program.
    #[getter]
    fn program(&self) -> PyProgram {
        PyProgram::new(
            self.inner.program.clone(),
            self.inner.setting.grammar.name().to_string(),
        )
    }

    /// The grammar's name.
    #[getter]
    fn grammar(&self) -> String {
        self.inner.setting.grammar.name().to_string()
    }

    /// The semantics preset's name.
    #[getter]
    fn semantics(&self) -> String {
        self.inner.setting.semantics.name.clone()
    }

    /// The demonstrations: `(input, trace, output)` triples of worlds.
    #[getter]
    fn examples(&self) -> Vec<(PyWorld, Vec<PyWorld>, PyWorld)> {
        self.inner
            .examples
            .iter()
            .map(|e| {
                (
                    world(&e.input),
                    e.trace.iter().map(world).collect(),
                    world(&e.output),
                )
            })
            .collect()
    }

    /// The held-out worlds with the reference output on each: `(input, output)` pairs.
    #[getter]
    fn held_out(&self) -> Vec<(PyWorld, PyWorld)> {
        self.inner
            .held_out
            .iter()
            .map(|h| (world(&h.input), world(&h.output)))
            .collect()
    }

    /// The synthesis problem of its demonstrations; `match` as for `Problem`.
    #[pyo3(signature = (r#match=Text::from("exact")), text_signature = "($self, match='exact')")]
    fn problem(&self, r#match: Text) -> PyResult<PyProblem> {
        Ok(PyProblem {
            domain: self.inner.domain().clone(),
            problem: self.inner.problem(match_mode(&r#match)?),
        })
    }

    /// The fraction of held-out worlds on which `program` ends in the reference output
    /// (`None` without held-out worlds).
    fn transfer(&self, py: Python<'_>, program: &PyProgram) -> PyResult<Option<f64>> {
        py.detach(|| guard(|| Ok(self.inner.transfer(&program.inner))))
    }
});

/// The problem a `synthesize` argument stands for: a `Problem`, or a `BenchmarkProblem` as
/// an exact-match problem.
pub(crate) fn problem_of(value: &Bound<'_, PyAny>) -> PyResult<PyProblem> {
    if let Ok(p) = value.cast::<PyProblem>() {
        let p = p.get();
        return Ok(PyProblem {
            domain: p.domain.clone(),
            problem: p.problem.clone(),
        });
    }
    if let Ok(b) = value.cast::<PyBenchmarkProblem>() {
        return Ok(PyProblem {
            domain: b.get().inner.domain().clone(),
            problem: b.get().inner.problem(MatchMode::Exact),
        });
    }
    Err(pyo3::exceptions::PyTypeError::new_err(
        "synthesize takes a Problem or a BenchmarkProblem",
    ))
}
