//! Benchmark datasets from Python: `Dataset` (generate, load, save) and `BenchmarkProblem`.

use crate::args::{ints, Int, PathArg, Text};
use crate::{guard, only_problem, reduce_to, value_error, PyProblem, PyProgram, PyWorld};
use pyo3::exceptions::{PyIndexError, PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use tracesynth_engine::MatchMode;
use tracesynth_harness::Progress;
use tracesynth_karel::{
    BenchmarkProblem, Dataset, Generator, LlmSamples, Prior, RandomWorld, StandInPrior,
};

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

#[pymethods]
impl PyDataset {
    /// Generates a dataset with the thesis' generator (Section 6.1.2); every argument is one
    /// of its parameters (`depths` as the thesis counts depth, a leaf at 1; `actions` the list
    /// of action targets), the defaults make the standard set. Parallel, GIL released,
    /// deterministic for `seed` whatever the thread count. Bounded: a problem's traces hold
    /// at most `karel.MAX_TRACE_BYTES` together (an attempt needing more is rejected), and
    /// the attempts of each (depth, action target) draw at most 2^30 world cells, so large
    /// worlds get fewer than `max_attempts`; a failed generation names the bound that fired.
    #[staticmethod]
    #[pyo3(signature = (*, depths=ints(&[6, 7, 8]), per_depth=Int::Value(50), worlds=Int::Value(5), held_out=Int::Value(5), rows=Int::Value(6), cols=Int::Value(6), wall_prob=0.1, markers=(Int::Value(1), Int::Value(5)), bag=Int::Value(0), actions=ints(&[3, 4, 5, 6]), pick_then_drop=true, fill_without_pick_then_drop=true, max_size=Int::Value(12), seed=Int::Value(0), max_attempts=Int::Value(2_000_000), grammar=Text::from("thesis"), semantics=Text::from("thesis")))]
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
    ) -> PyResult<PyDataset> {
        let (rows, cols) = crate::side_lengths(rows, cols)?;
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
                markers: crate::marker_range(markers)?,
            },
            bag: bag.get("bag")?,
            actions: Int::get_all(&actions, "actions", 0..=usize::MAX)?,
            pick_then_drop,
            fill_without_pick_then_drop,
            max_size: max_size.get("max_size")?,
            seed: seed.get("seed")?,
            max_attempts: max_attempts.get("max_attempts")?,
        };
        let inner =
            py.detach(|| guard(|| tracesynth_karel::generate(&params).map_err(value_error)))?;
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
        let inner = py.detach(|| guard(|| Ok(Dataset::thesis())))?;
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

    /// Reads and validates a dataset file; `ValueError` names the problem and field at fault.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathArg) -> PyResult<PyDataset> {
        let path = path.get("path")?;
        let inner = py.detach(|| guard(|| Dataset::load(path).map_err(value_error)))?;
        Ok(PyDataset { inner })
    }

    /// Reads and validates a dataset from its JSON text.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: Text) -> PyResult<PyDataset> {
        let text = text.get("text")?;
        let inner = py.detach(|| guard(|| Dataset::from_json(text).map_err(value_error)))?;
        Ok(PyDataset { inner })
    }

    /// The dataset as JSON.
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// Writes the dataset atomically (a temporary file, then a rename).
    fn save(&self, path: PathArg) -> PyResult<()> {
        let path = path.get("path")?;
        guard(|| self.inner.save(path).map_err(value_error))
    }

    /// The generator parameters that made the set (a dict), or `None`.
    #[getter]
    fn generator(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let json = serde_json::to_string(&self.inner.generator)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(py.import("json")?.call_method1("loads", (json,))?.unbind())
    }

    /// Where a set converted from elsewhere comes from and what converting it changed (a
    /// dict: `repository`, `path`, `commit`, `converted_by`, `notes`), or `None`.
    #[getter]
    fn source(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let json = serde_json::to_string(&self.inner.source)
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
    fn __getitem__(&self, key: &Bound<'_, PyAny>) -> PyResult<PyBenchmarkProblem> {
        let found = if let Ok(i) = key.extract::<isize>() {
            let n = self.inner.problems.len() as isize;
            let at = if i < 0 { i + n } else { i };
            (0..n)
                .contains(&at)
                .then(|| &self.inner.problems[at as usize])
                .ok_or_else(|| PyIndexError::new_err(format!("problem {i} of {n}")))?
        } else {
            let id = key.extract::<Text>()?;
            let id = id.get("key")?;
            self.inner
                .problems
                .iter()
                .find(|p| p.id == id)
                .ok_or_else(|| PyKeyError::new_err(id.to_string()))?
        };
        Ok(PyBenchmarkProblem {
            inner: found.clone(),
        })
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        reduce_to::<PyDataset>(py, "from_json", (self.inner.to_json(),))
    }

    fn __repr__(&self) -> String {
        format!("Dataset({} problems)", self.inner.problems.len())
    }
}

#[pymethods]
impl PyBenchmarkProblem {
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

    /// The reference program.
    #[getter]
    fn program(&self) -> PyProgram {
        PyProgram::new(
            self.inner.program.clone(),
            self.inner.grammar.name().to_string(),
        )
    }

    /// The grammar's name.
    #[getter]
    fn grammar(&self) -> String {
        self.inner.grammar.name().to_string()
    }

    /// The semantics preset's name.
    #[getter]
    fn semantics(&self) -> String {
        self.inner.semantics.name.clone()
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
    #[pyo3(signature = (r#match=Text::from("exact")))]
    fn problem(&self, r#match: Text) -> PyResult<PyProblem> {
        Ok(PyProblem {
            domain: self.inner.domain(),
            problem: self.inner.problem(crate::match_mode(&r#match)?),
        })
    }

    /// The fraction of held-out worlds on which `program` ends in the reference output
    /// (`None` without held-out worlds).
    fn transfer(&self, py: Python<'_>, program: &PyProgram) -> PyResult<Option<f64>> {
        py.detach(|| guard(|| Ok(self.inner.transfer(&program.inner))))
    }

    /// Rebuilds a problem from the JSON of the one-problem dataset `__reduce__` wrote (for
    /// pickle).
    #[staticmethod]
    #[pyo3(name = "_from_json")]
    fn from_json(text: Text) -> PyResult<PyBenchmarkProblem> {
        let set = Dataset::from_json(text.get("text")?).map_err(value_error)?;
        let inner = only_problem(set.problems)?;
        Ok(PyBenchmarkProblem { inner })
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let set = Dataset {
            generator: None,
            source: None,
            problems: vec![self.inner.clone()],
        };
        reduce_to::<PyBenchmarkProblem>(py, "_from_json", (set.to_json(),))
    }

    fn __repr__(&self) -> String {
        format!(
            "BenchmarkProblem({:?}, depth={}, program={:?})",
            self.inner.id,
            self.inner.depth,
            self.inner.program.to_string()
        )
    }
}

/// With `on`, a bench progress line on stderr, updated about a hundred times per run so that
/// a log of it stays short.
pub(crate) fn progress_line(on: bool) -> impl Fn(Progress) + Sync {
    move |p: Progress| {
        let step = (p.total / 100).max(1);
        if on && (p.done % step == 0 || p.done == p.total) {
            eprint!("\rbench: {}/{} rows, {} solved", p.done, p.total, p.solved);
            if p.done == p.total {
                eprintln!();
            }
        }
    }
}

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
            domain: b.get().inner.domain(),
            problem: b.get().inner.problem(MatchMode::Exact),
        });
    }
    Err(pyo3::exceptions::PyTypeError::new_err(
        "synthesize takes a Problem or a BenchmarkProblem",
    ))
}

/// Runs configurations over a dataset in parallel, appending one JSON row per (problem,
/// configuration) to `out` and resuming from what `out` holds. `configs` are configuration
/// names or dicts. Each row's limits are `budget`, `max_depth`, `max_size` and `time_limit`
/// (seconds per search, or none); `beam` (a
/// width), `cycle` (Probe's cycle length), `max_states` (RQ3's cap on intermediate states)
/// and `equivalence` override the configurations. The HYSYNTH rows need a prior: either
/// `prior_samples`, a samples file of LLM answers (JSONL of `problem` and `completions`, as
/// `tracesynth prior sample` writes), or `prior="stand-in"`, where `stand_in_samples` random
/// edits of each reference program at rate `stand_in_rate` (seeded by `seed`) stand in for an
/// LLM's answers; every such row records which prior it had. With `progress`, a line
/// on stderr shows the rows done and solved so far. Returns every row of `out` as a dict. The
/// GIL is released.
#[pyfunction(name = "bench")]
#[pyo3(signature = (dataset, configs, out, *, budget=Int::Value(100_000), max_depth=Int::Value(8), max_size=Int::Value(12), time_limit=None, beam=None, tie_seed=None, cycle=None, max_states=None, equivalence=None, prior=None, prior_samples=None, stand_in_samples=Int::Value(20), stand_in_rate=0.2, seed=Int::Value(0), progress=true))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python signature
pub(crate) fn py_bench(
    py: Python<'_>,
    dataset: &PyDataset,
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
    let out = out.get("out")?;
    let prior_samples = prior_samples
        .as_ref()
        .map(|p| p.get("prior_samples"))
        .transpose()?;
    let stand_in = StandInPrior {
        samples: stand_in_samples.get("stand_in_samples")?,
        rate: stand_in_rate,
        seed: seed.get("seed")?,
    };
    let prior = match (Text::get_opt(&prior, "prior")?, prior_samples) {
        (None, None) => None,
        (None, Some(path)) => Some(Prior::Llm(LlmSamples::load(path).map_err(value_error)?)),
        (Some("stand-in"), None) if (0.0..=1.0).contains(&stand_in_rate) => {
            Some(Prior::StandIn(stand_in))
        }
        (Some("stand-in"), None) => {
            return Err(PyValueError::new_err(format!(
                "stand_in_rate must be in [0, 1], got {stand_in_rate}"
            )))
        }
        (Some("stand-in"), Some(_)) => {
            return Err(PyValueError::new_err(
                "give one prior: prior=\"stand-in\" or prior_samples=FILE, not both",
            ))
        }
        (Some(other), _) => {
            return Err(PyValueError::new_err(format!(
            "prior must be \"stand-in\" (or give LLM answers as prior_samples=FILE), got {other:?}"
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
    let rows = py.detach(|| {
        guard(|| {
            tracesynth_karel::run_bench(
                &dataset.inner,
                &configs,
                &limits,
                prior.as_ref(),
                out,
                &show,
            )
            .map_err(value_error)
        })
    })?;
    let json = serde_json::to_string(&rows).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (json,))?.unbind())
}
