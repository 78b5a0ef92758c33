//! `sygus_bench`: configurations over a `SygusSet` into a resumable results file.
//!
//! The rows are every bench's rows, with one difference: a row's `problem` is the problem's
//! id qualified by its semantics (`thesis/11604909`). The same file may then hold both
//! semantics' runs, each resuming on its own (a row's resume key is its problem,
//! configuration, limits and prior), and a report can tell which semantics a row ran under.

use crate::args::{Int, PathArg, Text};
use crate::dataset::bench::{bench_function, BenchArgs};
use crate::errors::value_error;
use crate::sweep::run::run_sweep;
use crate::sygus::problem::{row_id, PySygusProblem};
use crate::sygus::set::PySygusSet;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::collections::HashMap;
use tracesynth_engine::RuleCounts;
use tracesynth_harness::{BenchError, BenchPrior, LlmSamples, Prior, PriorSource};
use tracesynth_sygus::SygusProblem;

bench_function! {
    /// Runs configurations over a SyGuS set in parallel, appending one JSON row per (problem,
    /// configuration) to `out` and resuming from what `out` holds; arguments and rows as
    /// `bench`'s, with a row's `problem` the id qualified by the set's semantics
    /// (`"thesis/11604909"`) and its `depth` `None` (a SyGuS problem has no reference program).
    /// The limits by default are the thesis code's search limits (depth 8, 10,000 nodes). The
    /// HYSYNTH rows need LLM answers, `prior_samples` (JSONL of `problem`, the bare id, and
    /// `completions`, each answer read as an s-expression in the problem's grammar); the
    /// stand-in prior edits a reference program, which SyGuS problems do not have. Returns
    /// every row of `out` as a dict. `problems` takes bare or qualified ids; `shard`,
    /// `executor` and `progress` as `bench`'s.
    py_sygus_bench = "sygus_bench"(PySygusSet), max_depth = 8, max_size = 10_000,
    text_signature = "(dataset, configs, out, *, budget=100000, max_depth=8, max_size=10000, time_limit=None, beam=None, tie_seed=None, cycle=None, max_states=None, equivalence=None, prior=None, prior_samples=None, stand_in_samples=20, stand_in_rate=0.2, seed=0, shard=None, problems=None, executor=None, progress=True)",
    |py, dataset, args| {
        if Text::get_opt(&args.prior, "prior")?.is_some() {
            return Err(PyValueError::new_err(
                "the stand-in prior edits a problem's reference program, and a SyGuS problem \
                 has none: SyGuS's HYSYNTH rows need LLM answers",
            ));
        }
        let samples = match &args.prior_samples {
            Some(path) => Some(Prior::Llm(
                LlmSamples::load(path.get("prior_samples")?).map_err(value_error)?,
            )),
            None => None,
        };
        let prior = samples.as_ref().map(BareIds);
        let semantics = dataset.semantics.name();
        let args = BenchArgs {
            problems: (args.problems.clone()).map(|ids| {
                ids.into_iter()
                    .map(|id| if id.contains('/') { id } else { format!("{semantics}/{id}") })
                    .collect()
            }),
            ..args
        };
        let problems: Vec<SygusProblem> = (dataset.problems.iter())
            .map(|p| SygusProblem {
                id: row_id(&p.inner),
                ..p.inner.clone()
            })
            .collect();
        let by_row_id: HashMap<String, &PySygusProblem> =
            dataset.problems.iter().map(|p| (row_id(&p.inner), p)).collect();
        let prior = prior.as_ref().map(|p| p as &dyn BenchPrior<SygusProblem>);
        run_sweep(py, &args, &problems, prior, |p| by_row_id[&p.id].clone())
    }
}

/// A prior whose samples name problems by their bare ids, for problems whose row ids carry
/// their semantics ([`row_id`]): the same answers serve both semantics' rows.
struct BareIds<'a>(&'a Prior);

impl BenchPrior<SygusProblem> for BareIds<'_> {
    fn source(&self) -> PriorSource {
        self.0.source()
    }

    fn rule_counts(&self, problem: &SygusProblem) -> Result<(RuleCounts, Option<f64>), BenchError> {
        self.0.rule_counts(&bare(problem))
    }

    fn check_coverage(&self, problems: &[&SygusProblem]) -> Result<(), BenchError> {
        self.0.check_ids(problems.iter().map(|p| bare_id(&p.id)))
    }
}

/// A row id without its semantics, as the samples name the problem.
fn bare_id(id: &str) -> &str {
    id.split_once('/').map_or(id, |(_, bare)| bare)
}

/// `problem` under its bare id.
fn bare(problem: &SygusProblem) -> SygusProblem {
    SygusProblem {
        id: bare_id(&problem.id).to_string(),
        ..problem.clone()
    }
}
