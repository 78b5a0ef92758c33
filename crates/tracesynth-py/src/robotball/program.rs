//! Grid programs from Python: running one from a state, its actions as an open-loop policy,
//! and searching the grid DSL for one that reproduces grid traces.

use crate::args::{Int, Text};
use crate::errors::{guard, value_error};
use crate::robotball::state::{checked, state_dict, state_of};
use crate::synthesis::config::{config, limits, Overrides};
use crate::synthesis::problem::match_mode;
use crate::synthesis::result::result_stats;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use tracesynth_engine::{run_config, Example, Problem};
use tracesynth_grammar::Program;
use tracesynth_robotball::{grid_domain, program_actions, Episode, GridDomain};

/// A grid program from its text, or `ValueError`.
pub(crate) fn parse(domain: &GridDomain, text: &str) -> PyResult<Program> {
    domain
        .parse_tree(text)
        .map_err(|e| PyValueError::new_err(format!("not a grid program: {e}")))
}

/// Searches the grid DSL for a program that reproduces grid traces (lists of state dicts,
/// from `abstract_trace`), matched `"exact"`ly (every trace) or on their `"output"`s. The
/// other arguments are `synthesize`'s; the GIL is released while it runs. Returns the program
/// text, or `None`, and the search's stats.
#[pyfunction(name = "grid_synthesize")]
#[pyo3(signature = (traces, r#match=Text::from("exact"), config=None, budget=Int::Value(1_000_000), max_depth=Int::Value(9), max_size=Int::Value(18), time_limit=None, equivalence=None), text_signature = "(traces, match='exact', config=None, budget=1000000, max_depth=9, max_size=18, time_limit=None, equivalence=None)")]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python signature
pub(crate) fn py_grid_synthesize(
    py: Python<'_>,
    traces: Vec<Vec<Bound<'_, PyDict>>>,
    r#match: Text,
    config: Option<&Bound<'_, PyAny>>,
    budget: Int,
    max_depth: Int,
    max_size: Int,
    time_limit: Option<f64>,
    equivalence: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Option<String>, Py<PyAny>)> {
    let mode = match_mode(&r#match)?;
    let examples = traces
        .iter()
        .map(|t| {
            let trace = t
                .iter()
                .map(|d| state_of(d).and_then(checked))
                .collect::<PyResult<Vec<_>>>()?;
            match (trace.first(), trace.last()) {
                (Some(&input), Some(&output)) => Ok(Example {
                    input,
                    output,
                    trace,
                }),
                _ => Err(PyValueError::new_err("a trace holds at least its start")),
            }
        })
        .collect::<PyResult<Vec<_>>>()?;
    if examples.is_empty() {
        return Err(PyValueError::new_err("synthesis needs at least one trace"));
    }
    let overrides = Overrides::of(None, None, None, None, equivalence)?;
    let config = overrides.apply(self::config(config)?)?;
    if config.prior.is_some() {
        return Err(PyValueError::new_err(format!(
            "{} needs a prior, which grid traces do not come with; use a prior-free configuration",
            config.name
        )));
    }
    let limits = limits(budget, max_depth, max_size, time_limit)?;
    let domain = GridDomain::new();
    let problem = Problem::new(examples, mode);
    let result = py
        .detach(|| guard(|| Ok(run_config(&domain, &problem, &config, None, &limits))))?
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let program = result.program.as_ref().map(|p| domain.print(p));
    Ok((program, result_stats(py, &result, &config)?))
}

/// Runs a grid program from a state: the trace (state dicts) and whether it ended (`False`
/// when a `WHILE` ran past its cap or the run past its primitive budget).
#[pyfunction(name = "grid_execute")]
pub(crate) fn py_grid_execute<'py>(
    py: Python<'py>,
    program: Text,
    state: &Bound<'py, PyDict>,
) -> PyResult<(Bound<'py, PyList>, bool)> {
    let domain = GridDomain::new();
    let program = parse(&domain, program.get("program")?)?;
    let run = tracesynth_robotball::execute(&domain, &program, &checked(state_of(state)?)?);
    let states = run
        .trace
        .iter()
        .map(|s| state_dict(py, s))
        .collect::<PyResult<Vec<_>>>()?;
    Ok((PyList::new(py, states)?, run.finished))
}

/// The actions (indices into the primitives) that `program`, grid DSL text, performs from
/// `state` (a dict), leaving out those that change nothing: the program as an open-loop
/// policy. `ValueError` when the program does not parse or the state is outside its grid.
#[pyfunction(name = "grid_program_actions")]
pub(crate) fn py_grid_program_actions(
    program: Text,
    state: &Bound<'_, PyDict>,
) -> PyResult<Vec<usize>> {
    let tree = grid_domain()
        .parse_tree(program.get("program")?)
        .map_err(PyValueError::new_err)?;
    let start = state_of(state)?;
    Episode {
        start,
        goal: start.ball,
    }
    .check()
    .map_err(value_error)?;
    guard(|| {
        Ok(program_actions(grid_domain(), &tree, &start)
            .into_iter()
            .map(|p| p as usize)
            .collect())
    })
}
