//! A bench run of any domain, after its arguments are read: the units of the selection that
//! the results file lacks, run by rayon here (the local executor) or handed to an executor
//! given from Python (`tracesynth.executors.RayExecutor`, or a user's own), with one progress
//! display for both.

use crate::dataset::bench::BenchArgs;
use crate::errors::{guard, value_error};
use crate::pickle::to_python;
use crate::progress::Display;
use crate::sweep::unit::PyBenchUnit;
use crate::sweep::writer::PyResultsWriter;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::collections::HashMap;
use tracesynth_engine::{Config, Limits};
use tracesynth_harness::{
    pending, run_selected, BenchPrior, BenchProblem, BenchRow, Progress, Selection, UnitPrior,
};

/// What a run takes of its arguments: the configurations, the limits, the units selected and
/// the results file.
struct Plan<'a> {
    configs: Vec<Config>,
    limits: Limits,
    selection: Selection,
    out: &'a std::path::Path,
}

/// A domain's problems and the prior of their HYSYNTH rows, ready to run as `args` say;
/// `py_problem` gives a problem's Python object, which an executor's units carry.
struct Sweep<'a, P> {
    problems: &'a [P],
    prior: Option<&'a dyn BenchPrior<P>>,
    py_problem: &'a (dyn Fn(Python<'_>, &P) -> PyResult<Py<PyAny>> + Sync),
}

/// Runs `problems`, with `prior` for the HYSYNTH rows, as `args` say; a problem's Python
/// object (what an executor's units carry) is the class `wrap` makes of it.
pub(crate) fn run_sweep<P, T>(
    py: Python<'_>,
    args: &BenchArgs<'_>,
    problems: &[P],
    prior: Option<&dyn BenchPrior<P>>,
    wrap: impl Fn(&P) -> T + Sync,
) -> PyResult<Py<PyAny>>
where
    P: BenchProblem,
    T: pyo3::PyClass + Into<pyo3::PyClassInitializer<T>>,
{
    let py_problem = |py: Python<'_>, p: &P| Ok(Py::new(py, wrap(p))?.into_any());
    Sweep {
        problems,
        prior,
        py_problem: &py_problem,
    }
    .run(py, args)
}

impl<P: BenchProblem> Sweep<'_, P> {
    /// Runs the sweep as `args` say and returns every row of the results file as dicts.
    fn run(&self, py: Python<'_>, args: &BenchArgs<'_>) -> PyResult<Py<PyAny>> {
        let (configs, limits) = args.searches()?;
        let plan = Plan {
            configs,
            limits,
            selection: args.selection()?,
            out: args.out.get("out")?,
        };
        let progress = args.progress_display(py)?;
        let rows = match &args.executor {
            None => self.run_here(py, &plan, progress)?,
            Some(executor) => self.hand_to(py, executor, &plan, progress)?,
        };
        to_python(py, &rows)
    }

    /// Runs the units by rayon, the GIL released; progress reaches Python from the workers.
    fn run_here(
        &self,
        py: Python<'_>,
        plan: &Plan<'_>,
        progress: Display,
    ) -> PyResult<Vec<BenchRow>> {
        progress.around(py, |display| {
            run_selected(
                self.problems,
                &plan.configs,
                &plan.limits,
                self.prior,
                &plan.selection,
                plan.out,
                &|p: Progress| display.show((p.done, p.total, p.solved as u64)),
            )
        })
    }

    /// Hands the units the file lacks to `executor`, called as `executor(units, writer)`,
    /// and checks that it wrote every one.
    fn hand_to(
        &self,
        py: Python<'_>,
        executor: &Bound<'_, PyAny>,
        plan: &Plan<'_>,
        progress: Display,
    ) -> PyResult<Vec<BenchRow>> {
        let (file, units) = pending(
            self.problems,
            &plan.configs,
            &plan.limits,
            self.prior,
            &plan.selection,
            plan.out,
        )
        .map_err(value_error)?;
        let priors = self.unit_priors(py, &units)?;
        let mut objects: HashMap<&str, Py<PyAny>> = HashMap::new();
        let mut py_units = Vec::with_capacity(units.len());
        for ((problem, config), prior) in units.iter().zip(priors) {
            let object = match objects.get(problem.id()) {
                Some(o) => o.clone_ref(py),
                None => {
                    let o = (self.py_problem)(py, problem)?;
                    objects.insert(problem.id(), o.clone_ref(py));
                    o
                }
            };
            let unit = PyBenchUnit::new(
                object,
                problem.id().to_string(),
                (*config).clone(),
                plan.limits,
                prior,
            );
            py_units.push(Py::new(py, unit)?);
        }
        let wanted: Vec<String> = py_units.iter().map(|u| u.get().key().to_string()).collect();
        let total = file.rows().len() + py_units.len();
        let writer = Py::new(
            py,
            PyResultsWriter::new(py, file, total, progress.into_callable())?,
        )?;
        let called = executor.call1((py_units, writer.clone_ref(py)));
        let rows = writer.get().finish()?;
        called?;
        let written: std::collections::HashSet<String> = rows.iter().map(|r| r.key()).collect();
        let missing = wanted.iter().filter(|k| !written.contains(*k)).count();
        if missing > 0 {
            return Err(PyValueError::new_err(format!(
                "the executor returned with {missing} of {} units not written; a rerun runs them",
                wanted.len()
            )));
        }
        Ok(rows)
    }

    /// Each unit's prior (for the configurations that use one), computed here, once per
    /// problem, so units carry their rule counts and workers need no samples file.
    fn unit_priors(
        &self,
        py: Python<'_>,
        units: &[(&P, &Config)],
    ) -> PyResult<Vec<Option<UnitPrior>>> {
        let Some(prior) = self.prior else {
            return Ok(vec![None; units.len()]);
        };
        py.detach(|| {
            guard(|| {
                let mut by_problem: HashMap<&str, UnitPrior> = HashMap::new();
                let mut out = Vec::with_capacity(units.len());
                for (problem, config) in units {
                    if config.prior.is_none() {
                        out.push(None);
                        continue;
                    }
                    if !by_problem.contains_key(problem.id()) {
                        let counts = UnitPrior::of(prior, *problem).map_err(value_error)?;
                        by_problem.insert(problem.id(), counts);
                    }
                    out.push(by_problem.get(problem.id()).cloned());
                }
                Ok(out)
            })
        })
    }
}
