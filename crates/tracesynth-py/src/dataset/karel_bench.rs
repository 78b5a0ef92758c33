//! `bench`: configurations over a Karel dataset into a resumable results file, with LLM
//! samples or the stand-in prior for the HYSYNTH rows.

use crate::args::{Int, PathArg, Text};
use crate::dataset::bench::{bench_function, checked};
use crate::dataset::karel::{PyBenchmarkProblem, PyDataset};
use crate::errors::value_error;
use crate::sweep::run::run_sweep;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use tracesynth_harness::BenchPrior;
use tracesynth_karel::{BenchmarkProblem, LlmSamples, Prior};

bench_function! {
    /// Runs configurations over a dataset in parallel, appending one JSON row per (problem,
    /// configuration) to `out` and resuming from what `out` holds. `configs` are configuration
    /// names or dicts. Each row's limits are `budget`, `max_depth`, `max_size` and `time_limit`
    /// (seconds per search, or none); `beam` (a
    /// width), `cycle` (Probe's cycle length), `max_states` (RQ3's cap on intermediate states)
    /// and `equivalence` override the configurations. The HYSYNTH rows need a prior: either
    /// `prior_samples`, a samples file of LLM answers (JSONL of `problem` and `completions`, as
    /// `tracesynth prior sample` writes), or `prior="stand-in"`, where `stand_in_samples` random
    /// edits of each reference program at rate `stand_in_rate` (seeded by `seed`) stand in for an
    /// LLM's answers; every such row records which prior it had. `problems` (ids) and `shard`
    /// (`"I/N"`, by a stable hash of each unit) run part of the sweep. `executor`, when given,
    /// is called as `executor(units, writer)` to run the `BenchUnit`s the file lacks elsewhere
    /// (`tracesynth.executors.RayExecutor` on a Ray cluster); by default rayon runs them here, the
    /// GIL released. `progress` is `True` (a tqdm bar: rows, solved, rate, time left), `False`,
    /// or a callable taking `(done, total, solved)`. The file is locked against a second
    /// writer. Returns every row of `out` as a dict.
    py_bench = "bench"(PyDataset), max_depth = 8, max_size = 12,
    text_signature = "(dataset, configs, out, *, budget=100000, max_depth=8, max_size=12, time_limit=None, beam=None, tie_seed=None, cycle=None, max_states=None, equivalence=None, prior=None, prior_samples=None, stand_in_samples=20, stand_in_rate=0.2, seed=0, shard=None, problems=None, executor=None, progress=True)",
    |py, dataset, args| {
        let prior_samples = args.prior_samples
            .as_ref()
            .map(|p| p.get("prior_samples"))
            .transpose()?;
        let stand_in = args.stand_in()?;
        let prior = match (Text::get_opt(&args.prior, "prior")?, prior_samples) {
            (None, None) => None,
            (None, Some(path)) => Some(Prior::Llm(LlmSamples::load(path).map_err(value_error)?)),
            (Some("stand-in"), None) => Some(Prior::StandIn(checked(stand_in)?)),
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
        let prior = prior.as_ref().map(|p| p as &dyn BenchPrior<BenchmarkProblem>);
        run_sweep(py, &args, &dataset.inner.problems, prior, |p| PyBenchmarkProblem { inner: p.clone() })
    }
}
