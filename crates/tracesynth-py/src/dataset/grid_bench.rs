//! `grid_bench`: configurations over a robot-and-ball grid dataset into a resumable results
//! file, with the stand-in prior for the HYSYNTH rows.

use crate::args::{Int, PathArg, Text};
use crate::dataset::bench::{bench_function, checked};
use crate::dataset::grid::{PyGridDataset, PyGridProblem};
use crate::sweep::run::run_sweep;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use tracesynth_harness::BenchPrior;
use tracesynth_robotball::GridProblem;

bench_function! {
    /// Runs configurations over a grid dataset in parallel, appending one JSON row per (problem,
    /// configuration) to `out` and resuming from what `out` holds; rows have the format of
    /// `bench`'s. Arguments as `bench`'s, with the grid's limits by default (programs of depth at
    /// most 9 and at most 18 nodes, as the shipped set has). The HYSYNTH rows take
    /// `prior="stand-in"`; LLM samples are Karel-only. `problems`, `shard`, `executor` and
    /// `progress` as `bench`'s. Returns every row of `out` as a dict.
    py_grid_bench = "grid_bench"(PyGridDataset), max_depth = 9, max_size = 18,
    text_signature = "(dataset, configs, out, *, budget=100000, max_depth=9, max_size=18, time_limit=None, beam=None, tie_seed=None, cycle=None, max_states=None, equivalence=None, prior=None, prior_samples=None, stand_in_samples=20, stand_in_rate=0.2, seed=0, shard=None, problems=None, executor=None, progress=True)",
    |py, dataset, args| {
        if args.prior_samples.is_some() {
            return Err(PyValueError::new_err(
                "LLM samples are Karel-only: the grid domain's HYSYNTH rows take prior=\"stand-in\"",
            ));
        }
        let stand_in = args.stand_in()?;
        let prior = match Text::get_opt(&args.prior, "prior")? {
            None => None,
            Some("stand-in") => Some(checked(stand_in)?),
            Some(other) => {
                return Err(PyValueError::new_err(format!(
                    "prior must be \"stand-in\" on the grid domain, got {other:?}"
                )))
            }
        };
        let prior = prior.as_ref().map(|p| p as &dyn BenchPrior<GridProblem>);
        run_sweep(py, &args, &dataset.inner.problems, prior, |p| PyGridProblem { inner: p.clone() })
    }
}
