//! Synthesis from Python: `synthesize` over a Karel problem, its configuration and limits,
//! its result. The grid domain's search (`grid_synthesize`) shares all but the problem.

pub(crate) mod config;
pub(crate) mod problem;
pub(crate) mod result;

use config::{config, limits, Overrides};
use problem::PyProblem;
use result::{result_stats, PySynthesisResult};

use crate::args::Int;
use crate::dataset::karel::problem_of;
use crate::errors::{guard, value_error};
use crate::karel::program::PyProgram;
use crate::module::register;
use crate::prior::counts_of;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use tracesynth_engine::{run_config, Config};

/// Searches for a program that reproduces the problem's demonstrations.
///
/// `problem` is a `Problem` or a `BenchmarkProblem` (matched exactly). `config` is a configuration name (see `configs()`), a configuration dict (the `config` of
/// a result's stats), or `None` for `"signatures"`. `max_size` defaults to 40 nodes, room for
/// the signature search (the thesis' beam kept shapes of 12). `beam` (a width) switches to the
/// thesis' shape beam, `tie_seed` orders its ties (see `ShapeBeam`), and `equivalence` (`True`, `False`, `"off"`, `"observational"` or `"trace"`) sets equivalence, over
/// what the configuration says. The HYSYNTH configurations take their costs from `prior`:
/// `PriorCounts`, or a list of LLM answers (read and counted in the problem's grammar). The
/// GIL is released while it runs.
#[pyfunction(name = "synthesize")]
#[pyo3(signature = (problem, config=None, budget=Int::Value(100_000), max_depth=Int::Value(8), max_size=Int::Value(40), time_limit=None, beam=None, tie_seed=None, equivalence=None, prior=None), text_signature = "(problem, config=None, budget=100000, max_depth=8, max_size=40, time_limit=None, beam=None, tie_seed=None, equivalence=None, prior=None)")]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python signature
pub(crate) fn py_synthesize(
    py: Python<'_>,
    problem: &Bound<'_, PyAny>,
    config: Option<&Bound<'_, PyAny>>,
    budget: Int,
    max_depth: Int,
    max_size: Int,
    time_limit: Option<f64>,
    beam: Option<Int>,
    tie_seed: Option<Int>,
    equivalence: Option<&Bound<'_, PyAny>>,
    prior: Option<&Bound<'_, PyAny>>,
) -> PyResult<PySynthesisResult> {
    let problem = &problem_of(problem)?;
    let counts = prior
        .map(|p| counts_of(p, &problem.domain.grammar))
        .transpose()?;
    let overrides = Overrides::of(beam, tie_seed, None, None, equivalence)?;
    let config = overrides.apply(self::config(config)?)?;
    if counts.is_some() && config.prior.is_none() {
        return Err(PyValueError::new_err(format!(
            "{} takes no prior; give prior= to a HYSYNTH configuration (hysynth, hysynth+depth, ...)",
            config.name
        )));
    }
    let limits = self::limits(budget, max_depth, max_size, time_limit)?;
    let result = py
        .detach(|| {
            guard(|| {
                Ok(run_config(
                    &problem.domain,
                    &problem.problem,
                    &config,
                    counts.as_ref(),
                    &limits,
                ))
            })
        })?
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let program = match &result.program {
        Some(tree) => Some(PyProgram::new(
            problem
                .domain
                .grammar
                .from_tree(tree)
                .map_err(value_error)?,
            problem.domain.grammar.name().to_string(),
        )),
        None => None,
    };
    Ok(PySynthesisResult {
        program,
        stats: result_stats(py, &result, &config)?,
    })
}

/// The names of the configurations `synthesize` accepts: the thesis' rows, then those keyed
/// by trace signatures (any row also takes `+keep` and `+signatures`).
#[pyfunction(name = "configs")]
pub(crate) fn py_configs() -> Vec<&'static str> {
    [Config::names(), Config::signature_rows()].concat()
}

register!(
    /// Adds the synthesis classes and functions to the module.
    classes: [PyProblem, PySynthesisResult],
    functions: [py_synthesize, py_configs],
);
