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
//! [`BenchPrior`]; [`StandInPrior`] is one for every domain (random edits of the reference
//! program; not an LLM).

use crate::config::{run_config, Config};
use crate::cost::RuleCounts;
use crate::search::{Limits, SearchResult};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::fmt;
use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use tracesynth_grammar::{Grammar, Program};

/// Why a benchmark run could not go on; the message names the file, line or problem.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BenchError(pub String);

impl fmt::Display for BenchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BenchError {}

fn fail(message: impl Into<String>) -> BenchError {
    BenchError(message.into())
}

/// A benchmark problem of some domain: what [`run_bench`] needs of it.
pub trait BenchProblem: Sync {
    /// The problem's id, unique in its set.
    fn id(&self) -> &str;
    /// The reference program's depth, as [`tracesynth_grammar`'s docs](tracesynth_grammar#depth)
    /// count it (a leaf has depth 1).
    fn depth(&self) -> usize;
    /// The grammar programs are searched in.
    fn grammar(&self) -> &Grammar;
    /// The reference program's tree.
    fn reference(&self) -> Program;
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
pub fn solve_in<D: crate::Domain>(
    domain: &D,
    problem: &crate::Problem<D::State>,
    id: &str,
    config: &Config,
    counts: Option<&RuleCounts>,
    limits: &Limits,
) -> Result<SearchResult, BenchError> {
    run_config(domain, problem, config, counts, limits)
        .map_err(|e| fail(format!("problem {id:?}: {e}")))
}

/// Where a problem's prior rule counts come from.
pub trait BenchPrior<P>: Sync {
    /// The prior as a row records it.
    fn source(&self) -> PriorSource;
    /// The rule counts for `problem`, and the share of its answers that parsed (LLM samples).
    fn rule_counts(&self, problem: &P) -> Result<(RuleCounts, Option<f64>), BenchError>;
}

/// What a result row records of the prior it ran with, as data.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum PriorSource {
    /// [`StandInPrior`] with these parameters.
    StandIn {
        /// Samples per problem.
        samples: usize,
        /// The edit rate per node.
        rate: f64,
        /// The seed.
        seed: u64,
    },
    /// LLM samples read from a file.
    LlmSamples {
        /// The file's name (without its directory).
        file: String,
        /// FNV-1a 64 of the file's bytes, so that rows from another file never pass for these.
        digest: String,
        /// The models the file names, sorted.
        models: Vec<String>,
    },
}

impl PriorSource {
    /// How rows and reports name the prior; the stand-in says it is not an LLM.
    pub fn label(&self) -> String {
        match self {
            PriorSource::StandIn {
                samples,
                rate,
                seed,
            } => format!(
                "stand-in prior (not an LLM): {samples} random edits of the reference at rate {rate}, seed {seed}"
            ),
            PriorSource::LlmSamples { file, models, .. } if models.is_empty() => {
                format!("LLM samples from {file}")
            }
            PriorSource::LlmSamples { file, models, .. } => {
                format!("LLM samples from {file} ({})", models.join(", "))
            }
        }
    }
}

/// The stand-in prior: random edits of the reference program as prior samples.
///
/// It is **not an LLM**. It stands in for an LLM that has seen the examples, by sampling
/// programs near the answer: each sample is the problem's reference program with every node
/// replaced, with probability `rate`, by a random subtree of the same nonterminal (one rule
/// drawn uniformly at each node, within [`STAND_IN_MAX_DEPTH`]). The rules of the samples are
/// counted per node depth, as HYSYNTH counts an LLM's answers. Lower rates leak more of the
/// answer, so a result with this prior says how much help it had, and every row and report
/// names it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StandInPrior {
    /// Samples per problem (HYSYNTH drew 100 from its LLM).
    pub samples: usize,
    /// The probability that a node is replaced by a random subtree.
    pub rate: f64,
    /// The seed; each problem's samples also depend on its id.
    pub seed: u64,
}

/// The depth edited samples stay within: the thesis' max depth 8.
pub const STAND_IN_MAX_DEPTH: usize = 8;

impl StandInPrior {
    /// The samples for `problem`, deterministic for the seed and the problem's id.
    pub fn samples<P: BenchProblem + ?Sized>(&self, problem: &P) -> Vec<Program> {
        let grammar = problem.grammar();
        let reference = problem.reference();
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed ^ fnv(problem.id()));
        (0..self.samples)
            .map(|_| edit(grammar, &reference, self.rate, 0, &mut rng))
            .collect()
    }

    /// The samples' rule counts per node depth.
    pub fn counts<P: BenchProblem + ?Sized>(&self, problem: &P) -> RuleCounts {
        let mut counts = RuleCounts::new(problem.grammar().len());
        for sample in self.samples(problem) {
            counts.add_program(&sample);
        }
        counts
    }

    /// The prior as a row records it.
    pub fn source(&self) -> PriorSource {
        PriorSource::StandIn {
            samples: self.samples,
            rate: self.rate,
            seed: self.seed,
        }
    }
}

impl<P: BenchProblem> BenchPrior<P> for StandInPrior {
    fn source(&self) -> PriorSource {
        StandInPrior::source(self)
    }

    fn rule_counts(&self, problem: &P) -> Result<(RuleCounts, Option<f64>), BenchError> {
        Ok((self.counts(problem), None))
    }
}

/// `tree`, whose root sits `above` nodes below the sample's root, with each node replaced by
/// a random subtree with probability `rate`.
fn edit(
    grammar: &Grammar,
    tree: &Program,
    rate: f64,
    above: usize,
    rng: &mut ChaCha8Rng,
) -> Program {
    if rng.random::<f64>() < rate {
        let lhs = grammar.rule(tree.rule).lhs;
        // The subtree's depth adds to the nodes above it.
        let room = STAND_IN_MAX_DEPTH.saturating_sub(above);
        if let Some(random) = grammar.random_program_at(rng, lhs, room) {
            return random;
        }
    }
    let children = tree
        .children
        .iter()
        .map(|c| edit(grammar, c, rate, above + 1, rng))
        .collect();
    Program::new(tree.rule, children)
}

/// FNV-1a 64 of `text`: a stable hash for seeds and file digests.
pub fn fnv(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// One result: a configuration on a problem.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BenchRow {
    /// The problem's id.
    pub problem: String,
    /// The reference program's depth (a leaf has depth 1; see [`BenchProblem::depth`]).
    pub depth: usize,
    /// The configuration that ran.
    pub config: Config,
    /// The limits it ran under.
    pub limits: Limits,
    /// Whether a program matched every example.
    pub solved: bool,
    /// Candidates enumerated (the thesis' steps).
    pub enumerated: u64,
    /// Candidates discarded as equivalent.
    pub equivalent: u64,
    /// Subprograms left out of the bank as equivalent.
    pub pruned: u64,
    /// Probe's bank resets.
    pub resets: u32,
    /// Wall time of the search.
    pub seconds: f64,
    /// Why the search stopped: [`StopReason::name`](crate::StopReason::name) (the limits are in `limits`).
    pub stop: String,
    /// The program found, in the domain's syntax.
    pub program: Option<String>,
    /// The found program's held-out transfer (`None` unsolved or without held-out worlds).
    pub transfer: Option<f64>,
    /// The prior, when the configuration used one.
    #[serde(default)]
    pub prior: Option<PriorSource>,
    /// With LLM samples, the share of the problem's answers that held a program.
    #[serde(default)]
    pub prior_parse_rate: Option<f64>,
}

impl BenchRow {
    /// What identifies a row for resuming: the problem, the configuration, the limits and the
    /// prior.
    pub fn key(&self) -> String {
        key(
            &self.problem,
            &self.config,
            &self.limits,
            self.prior.as_ref(),
        )
    }
}

fn key(problem: &str, config: &Config, limits: &Limits, prior: Option<&PriorSource>) -> String {
    let config = serde_json::to_string(config).expect("configurations serialize");
    let limits = serde_json::to_string(limits).expect("limits serialize");
    let prior = serde_json::to_string(&prior).expect("priors serialize");
    format!("{problem}\u{0}{config}\u{0}{limits}\u{0}{prior}")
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

/// Reads the rows of a results file, dropping a torn last line (a run killed mid-write);
/// every other line must be a row.
pub fn read_rows(path: &Path) -> Result<Vec<BenchRow>, BenchError> {
    read_file(path).map(|(rows, _)| rows)
}

/// The rows of a results file, and whether its end needs mending before rows can be appended
/// (a torn last line, or a last row without its newline).
fn read_file(path: &Path) -> Result<(Vec<BenchRow>, bool), BenchError> {
    let text = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok((Vec::new(), false)),
        Err(e) => return Err(fail(format!("cannot read {}: {e}", path.display()))),
    };
    let lines: Vec<&str> = text.lines().collect();
    let mut rows = Vec::with_capacity(lines.len());
    let mut torn = false;
    for (i, line) in lines.iter().enumerate() {
        match serde_json::from_str::<BenchRow>(line) {
            Ok(row) => rows.push(row),
            Err(_) if i + 1 == lines.len() => torn = true,
            Err(e) => {
                return Err(fail(format!(
                    "{}, line {}: not a result row: {e}",
                    path.display(),
                    i + 1
                )))
            }
        }
    }
    Ok((rows, torn || !(text.is_empty() || text.ends_with('\n'))))
}

/// Runs every configuration on every problem under `limits` that `out` does not hold yet, in
/// parallel over (problem, configuration) pairs, appending each row to `out` as it finishes
/// and calling `progress` after each. Configurations with a prior (the HYSYNTH rows) take
/// their rule counts from `prior`; without one they are refused before anything runs. Returns
/// all rows of the file.
pub fn run_bench<P: BenchProblem>(
    problems: &[P],
    configs: &[Config],
    limits: &Limits,
    prior: Option<&dyn BenchPrior<P>>,
    out: &Path,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Vec<BenchRow>, BenchError> {
    if let (Some(c), None) = (configs.iter().find(|c| c.prior.is_some()), prior) {
        return Err(fail(format!(
            "configuration {:?} needs prior rule counts: give LLM samples or the stand-in prior",
            c.name
        )));
    }
    let (existing, mend) = read_file(out)?;
    if mend {
        rewrite(out, &existing)?;
    }
    let source = |c: &Config| c.prior.and(prior.map(|p| p.source()));
    let done: HashSet<String> = existing.iter().map(BenchRow::key).collect();
    let pending: Vec<(&P, &Config)> = problems
        .iter()
        .flat_map(|p| configs.iter().map(move |c| (p, c)))
        .filter(|(p, c)| !done.contains(&key(p.id(), c, limits, source(c).as_ref())))
        .collect();
    let total = existing.len() + pending.len();
    let solved = AtomicUsize::new(existing.iter().filter(|r| r.solved).count());
    let finished = AtomicUsize::new(existing.len());
    let file = std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .open(out)
        .map_err(|e| fail(format!("cannot write {}: {e}", out.display())))?;
    let writer = Mutex::new(file);
    progress(Progress {
        done: existing.len(),
        total,
        solved: solved.load(Ordering::SeqCst),
    });
    let new_rows = pending
        .par_iter()
        .map(|(problem, config)| {
            let row = run_row(
                *problem,
                config,
                limits,
                prior.filter(|_| config.prior.is_some()),
            )?;
            append(&writer, &row, out)?;
            let solved = solved.fetch_add(usize::from(row.solved), Ordering::SeqCst)
                + usize::from(row.solved);
            let done = finished.fetch_add(1, Ordering::SeqCst) + 1;
            progress(Progress {
                done,
                total,
                solved,
            });
            Ok(row)
        })
        .collect::<Result<Vec<_>, BenchError>>()?;
    Ok(existing.into_iter().chain(new_rows).collect())
}

/// Appends one row and its newline, flushed, under the writer's lock.
fn append(writer: &Mutex<std::fs::File>, row: &BenchRow, out: &Path) -> Result<(), BenchError> {
    let line = serde_json::to_string(row).expect("rows serialize") + "\n";
    let mut file = writer
        .lock()
        .expect("a writer never panics holding the lock");
    file.write_all(line.as_bytes())
        .and_then(|()| file.flush())
        .map_err(|e| fail(format!("cannot write {}: {e}", out.display())))
}

/// Rewrites `out` with exactly `rows` (dropping a torn last line) before appending, written
/// atomically.
fn rewrite(out: &Path, rows: &[BenchRow]) -> Result<(), BenchError> {
    let text: String = rows
        .iter()
        .map(|r| serde_json::to_string(r).expect("rows serialize") + "\n")
        .collect();
    write_atomically(out, text.as_bytes())
}

/// Runs one configuration on one problem; `prior` is given exactly when the configuration
/// uses one.
fn run_row<P: BenchProblem>(
    problem: &P,
    config: &Config,
    limits: &Limits,
    prior: Option<&dyn BenchPrior<P>>,
) -> Result<BenchRow, BenchError> {
    let (counts, parse_rate) = match prior {
        Some(p) => {
            let (counts, rate) = p.rule_counts(problem)?;
            (Some(counts), rate)
        }
        None => (None, None),
    };
    let solved = problem.solve(config, counts.as_ref(), limits)?;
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
        prior: prior.map(|p| p.source()),
        prior_parse_rate: parse_rate,
    })
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename, so
/// that readers see the old file or the new one, never a part.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), BenchError> {
    let failed = |e: std::io::Error| fail(format!("cannot write {}: {e}", path.display()));
    let name = path
        .file_name()
        .ok_or_else(|| fail(format!("{} is not a file path", path.display())))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp{}", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    std::fs::write(&tmp, bytes).map_err(failed)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        failed(e)
    })
}
