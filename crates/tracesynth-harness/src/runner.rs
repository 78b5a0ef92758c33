//! Running configurations over a set of benchmark problems, for any domain: one result row
//! per (problem, configuration), in parallel, appended to a JSONL file as each finishes,
//! resumable.
//!
//! A domain's problem implements [`BenchProblem`] (its id, depth, grammar and reference
//! program, and how to solve it under a configuration), and [`run_bench`] does the rest: it
//! reads what the results file holds, mends a torn end, runs the missing (problem,
//! configuration, limits, prior) keys in parallel and appends each [`BenchRow`] whole, flushed
//! one by one. Killing a run loses at most the rows in flight; a rerun skips every key the
//! file holds, so a finished run reruns in no time and an interrupted one resumes without
//! duplicating a row. Rows do not depend on the thread count, apart from their timings.
//!
//! Configurations with a prior (the HYSYNTH rows) take per-problem rule counts from a
//! [`BenchPrior`]; [`StandInPrior`](crate::StandInPrior) is one for every domain (random edits of the reference
//! program; not an LLM).

use crate::error::{fail, BenchError};
use crate::prior::{BenchPrior, PriorSource};
use crate::results_file::ResultsFile;
use crate::row::{unit_key, BenchRow};
use crate::selection::Selection;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use tracesynth_engine::{run_config, Config, Domain, Limits, Problem, RuleCounts, SearchResult};
use tracesynth_grammar::{Grammar, Program};

/// A benchmark problem of some domain: what [`run_bench`] needs of it.
pub trait BenchProblem: Sync {
    /// The problem's id, unique in its set.
    fn id(&self) -> &str;
    /// The reference program's depth, as [`tracesynth_grammar`'s docs](tracesynth_grammar#depth)
    /// count it (a leaf has depth 1); `None` for a problem given by examples alone, with no
    /// reference program (a SyGuS problem).
    fn depth(&self) -> Option<usize>;
    /// The grammar programs are searched in.
    fn grammar(&self) -> &Grammar;
    /// The reference program's tree; `None` for a problem without one.
    fn reference(&self) -> Option<Program>;
    /// Runs `config` (with prior rule counts `counts` when it uses a prior) under `limits`.
    fn solve(
        &self,
        config: &Config,
        counts: Option<&RuleCounts>,
        limits: &Limits,
    ) -> Result<Solved, BenchError>;
}

/// What solving a [`BenchProblem`] gave.
#[derive(Clone, Debug)]
pub struct Solved {
    /// The search's result.
    pub result: SearchResult,
    /// The program found, in the domain's syntax.
    pub program: Option<String>,
    /// The found program's held-out transfer (`None` unsolved or without held-out worlds).
    pub transfer: Option<f64>,
}

/// Runs `config` on `problem` of `domain` by [`run_config`], naming the problem in an error.
pub fn solve_in<D: Domain>(
    domain: &D,
    problem: &Problem<D::State>,
    id: &str,
    config: &Config,
    counts: Option<&RuleCounts>,
    limits: &Limits,
) -> Result<SearchResult, BenchError> {
    run_config(domain, problem, config, counts, limits)
        .map_err(|e| fail(format!("problem {id:?}: {e}")))
}

/// How far a run has got, for a progress display.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Rows finished in this run or found in the file.
    pub done: usize,
    /// Rows of the whole run.
    pub total: usize,
    /// Of the finished rows, those that solved their problem.
    pub solved: usize,
}

/// Runs every configuration on every problem under `limits` that `out` does not hold yet:
/// [`run_selected`] with every unit selected.
pub fn run_bench<P: BenchProblem>(
    problems: &[P],
    configs: &[Config],
    limits: &Limits,
    prior: Option<&dyn BenchPrior<P>>,
    out: &Path,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Vec<BenchRow>, BenchError> {
    let all = Selection::default();
    run_selected(problems, configs, limits, prior, &all, out, progress)
}

/// Runs the units of `selection` that `out` does not hold yet, in parallel over (problem,
/// configuration) pairs, appending each row to `out` as it finishes and calling `progress`
/// after each. `out` is locked against other writers for the run ([`ResultsFile`]).
/// Configurations with a prior (the HYSYNTH rows) take their rule counts from `prior`;
/// without one they are refused before anything runs. Returns all rows of the file.
pub fn run_selected<P: BenchProblem>(
    problems: &[P],
    configs: &[Config],
    limits: &Limits,
    prior: Option<&dyn BenchPrior<P>>,
    selection: &Selection,
    out: &Path,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Vec<BenchRow>, BenchError> {
    let (file, units) = pending(problems, configs, limits, prior, selection, out)?;
    let held = file.rows().len();
    let total = held + units.len();
    let solved = AtomicUsize::new(file.rows().iter().filter(|r| r.solved).count());
    let finished = AtomicUsize::new(held);
    let writer = Mutex::new(file);
    progress(Progress {
        done: held,
        total,
        solved: solved.load(Ordering::SeqCst),
    });
    units.par_iter().try_for_each(|(problem, config)| {
        let unit_prior = match prior.filter(|_| config.prior.is_some()) {
            Some(p) => Some(UnitPrior::of(p, *problem)?),
            None => None,
        };
        let row = run_unit(*problem, config, limits, unit_prior.as_ref())?;
        let won = usize::from(row.solved);
        let mut file = writer
            .lock()
            .expect("a writer never panics holding the lock");
        file.append(row)?;
        // Reported under the writer's lock: a display then sees the rows done in order, each
        // with the problems solved as of that row, whichever worker finished first.
        progress(Progress {
            done: finished.fetch_add(1, Ordering::SeqCst) + 1,
            total,
            solved: solved.fetch_add(won, Ordering::SeqCst) + won,
        });
        Ok::<(), BenchError>(())
    })?;
    let file = writer
        .into_inner()
        .expect("a writer never panics holding the lock");
    Ok(file.into_rows())
}

/// A sweep's units: each a problem and a configuration to run on it.
pub type Units<'a, P> = Vec<(&'a P, &'a Config)>;

/// The results file `out`, opened for the run (locked, [`ResultsFile`]), and the units of
/// `selection` it does not hold yet, problem by problem in the set's order: what every
/// executor runs. `prior` gives the prior configurations' counts and the source their rows
/// record; when one of `configs` needs a prior and there is none, or the prior does not cover
/// every selected problem ([`BenchPrior::check_coverage`]), the sweep is refused before
/// anything runs or the file is opened.
pub fn pending<'a, P: BenchProblem>(
    problems: &'a [P],
    configs: &'a [Config],
    limits: &Limits,
    prior: Option<&dyn BenchPrior<P>>,
    selection: &Selection,
    out: &Path,
) -> Result<(ResultsFile, Units<'a, P>), BenchError> {
    let units = selected_units(problems, configs, limits, prior, selection)?;
    let file = ResultsFile::open(out)?;
    let units = (units.into_iter())
        .filter(|(_, _, key)| !file.holds(key))
        .map(|(problem, config, _)| (problem, config))
        .collect();
    Ok((file, units))
}

/// The units of `selection`, problem by problem in the set's order, each with its unit key,
/// refused as [`pending`] says.
fn selected_units<'a, P: BenchProblem>(
    problems: &'a [P],
    configs: &'a [Config],
    limits: &Limits,
    prior: Option<&dyn BenchPrior<P>>,
    selection: &Selection,
) -> Result<Vec<(&'a P, &'a Config, String)>, BenchError> {
    let wanted = selection.problems(problems.iter().map(BenchProblem::id))?;
    let selected: Vec<&P> = (problems.iter())
        .filter(|p| wanted.as_ref().is_none_or(|w| w.contains(p.id())))
        .collect();
    if let Some(c) = configs.iter().find(|c| c.prior.is_some()) {
        let Some(prior) = prior else {
            return Err(fail(format!(
                "configuration {:?} needs prior rule counts: give LLM samples or the stand-in prior",
                c.name
            )));
        };
        prior.check_coverage(&selected)?;
    }
    let source = prior.map(|p| p.source());
    let key = |p: &P, c: &Config| unit_key(p.id(), c, limits, c.prior.and(source.as_ref()));
    Ok(selected
        .into_iter()
        .flat_map(|p| configs.iter().map(move |c| (p, c, key(p, c))))
        .filter(|(_, _, key)| selection.shard.is_none_or(|s| s.takes(key)))
        .collect())
}

/// A prior's rule counts for one problem, with the source its row records.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UnitPrior {
    /// The rule counts.
    pub counts: RuleCounts,
    /// With LLM samples, the share of the problem's answers that held a program.
    pub parse_rate: Option<f64>,
    /// Where the counts came from.
    pub source: PriorSource,
}

impl UnitPrior {
    /// `prior`'s counts for `problem`.
    pub fn of<P>(prior: &dyn BenchPrior<P>, problem: &P) -> Result<UnitPrior, BenchError> {
        let (counts, parse_rate) = prior.rule_counts(problem)?;
        Ok(UnitPrior {
            counts,
            parse_rate,
            source: prior.source(),
        })
    }
}

/// Runs one configuration on one problem into its row; `prior` is given exactly when the
/// configuration uses one. Every executor runs a unit by this, so their rows are identical
/// but for the wall time.
pub fn run_unit<P: BenchProblem>(
    problem: &P,
    config: &Config,
    limits: &Limits,
    prior: Option<&UnitPrior>,
) -> Result<BenchRow, BenchError> {
    let solved = problem.solve(config, prior.map(|p| &p.counts), limits)?;
    let result = solved.result;
    Ok(BenchRow {
        problem: problem.id().to_string(),
        depth: problem.depth(),
        config: config.clone(),
        limits: *limits,
        solved: solved.program.is_some(),
        enumerated: result.enumerated,
        equivalent: result.equivalent,
        pruned: result.pruned,
        resets: result.resets,
        seconds: result.seconds,
        stop: result.stop.name().to_string(),
        transfer: solved.transfer,
        program: solved.program,
        prior: prior.map(|p| p.source.clone()),
        prior_parse_rate: prior.and_then(|p| p.parse_rate),
    })
}
