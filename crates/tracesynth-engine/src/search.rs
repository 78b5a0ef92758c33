//! The search loop: enumerate candidates in cost order, run each on every example, stop on the
//! first that matches, and say why the search stopped.
//!
//! The engine knows domains only through [`Domain`]: a grammar and a way to run a program tree
//! from a state while reporting the states it passes through. A [`Problem`] is a list of
//! [`Example`]s (input, demonstrated trace, output) and a [`MatchMode`].
//!
//! ```
//! use tracesynth_engine::{search, CostModel, Domain, Example, Limits, MatchMode, Problem, StopReason};
//! use tracesynth_grammar::{Grammar, Program};
//!
//! /// Counter = inc | dbl | (Counter; Counter): programs on integers.
//! struct Counter(Grammar);
//! impl Domain for Counter {
//!     type State = i64;
//!     type Compiled = Program;
//!     fn grammar(&self) -> &Grammar { &self.0 }
//!     fn compile(&self, p: &Program) -> Option<Program> { Some(p.clone()) }
//!     fn run(&self, p: &Program, input: &i64, step: &mut dyn FnMut(&i64)) -> bool {
//!         let mut x = *input;
//!         fn go(p: &Program, x: &mut i64, step: &mut dyn FnMut(&i64)) {
//!             match p.rule.0 {
//!                 0 => { *x += 1; step(x) }
//!                 1 => { *x *= 2; step(x) }
//!                 _ => p.children.iter().for_each(|c| go(c, x, step)),
//!             }
//!         }
//!         go(p, &mut x, step);
//!         true
//!     }
//! }
//! let mut b = Grammar::builder("counter", "C");
//! let c = b.nonterminal("C");
//! b.rule("inc", c, &[]);
//! b.rule("dbl", c, &[]);
//! b.rule("seq", c, &[c, c]);
//! let domain = Counter(b.build().unwrap());
//! let problem = Problem::new(vec![Example { input: 3, trace: vec![3, 4, 8], output: 8 }], MatchMode::Exact);
//! let result = search(&domain, &problem, &CostModel::uniform(), &Limits::default());
//! assert_eq!(result.stop, StopReason::Solved);
//! assert_eq!(result.program.unwrap().display(domain.grammar()).to_string(), "seq(inc, dbl)");
//! ```

use crate::cost::CostModel;
use crate::enumerate::Enumerator;
use crate::fit::{measure, used_states, Measure, TraceFit};
use crate::probe::{probe_update, RuleFits};
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};
use tracesynth_grammar::{Grammar, Program};

/// A domain the engine can search.
///
/// A candidate is compiled once ([`Domain::compile`]) and then run on every example
/// ([`Domain::run`]), so a domain can turn grammar trees into whatever runs fastest.
pub trait Domain {
    /// A world state: what examples and traces are made of.
    type State: PartialEq;

    /// A candidate in the form the domain runs.
    type Compiled;

    /// The grammar whose programs the engine enumerates.
    fn grammar(&self) -> &Grammar;

    /// The runnable form of `program`, or `None` when it is not a program of the domain
    /// (such a candidate matches nothing).
    fn compile(&self, program: &Program) -> Option<Self::Compiled>;

    /// Runs a compiled candidate from `input`, calling `step` with the state after every
    /// change (the thesis' trace without its initial state), so that the final state is the
    /// last one passed to `step`, or `input` when there was none. Returns whether the program
    /// ran to its end (`false` for a crash or a limit, as the domain defines them). Nothing
    /// is returned by value, so a domain can run in a reused buffer without allocating.
    fn run(
        &self,
        program: &Self::Compiled,
        input: &Self::State,
        step: &mut dyn FnMut(&Self::State),
    ) -> bool;
}

/// One demonstration: an input state, the demonstrated trace and the output state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Example<S> {
    /// The state the program starts from.
    pub input: S,
    /// The demonstrated states in order, starting with the input.
    pub trace: Vec<S>,
    /// The state the program must end in.
    pub output: S,
}

/// When a candidate solves a problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum MatchMode {
    /// The thesis' correctness: on every example the output and the whole trace are equal.
    Exact,
    /// On every example the output is equal; the trace is guidance only.
    Output,
}

/// A synthesis problem: examples and how a candidate must match them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Problem<S> {
    /// The demonstrations.
    pub examples: Vec<Example<S>>,
    /// When a candidate is a solution.
    pub match_mode: MatchMode,
}

impl<S> Problem<S> {
    /// A problem over `examples`.
    pub fn new(examples: Vec<Example<S>>, match_mode: MatchMode) -> Problem<S> {
        Problem {
            examples,
            match_mode,
        }
    }
}

/// The limits of one search.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// At most this many candidates are enumerated and evaluated.
    pub budget: u64,
    /// Candidates have height at most this (a single node has height 1). The enumerator
    /// recurses once per level, so keep it modest (the thesis: 8; the Python API allows 64).
    pub max_height: usize,
    /// Candidates have at most this many nodes.
    pub max_size: usize,
    /// Wall-clock limit, if any (the only limit that can make results depend on the machine).
    pub time_limit: Option<Duration>,
}

impl Default for Limits {
    /// The thesis' setting: 100,000 programs, max depth 8; 12 nodes as its shape pruning.
    fn default() -> Self {
        Limits {
            budget: 100_000,
            max_height: 8,
            max_size: 12,
            time_limit: None,
        }
    }
}

/// Why a search stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopReason {
    /// A candidate matched every example.
    Solved,
    /// The budget of candidates was spent.
    BudgetSpent,
    /// Every program within the height and size limits was tried.
    SpaceExhausted,
    /// A Probe cycle ended without a better partial solution (the thesis' schedule).
    NoImprovement,
    /// The time limit passed.
    TimeLimit,
}

/// What Probe measures a partial solution by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FitSignal {
    /// Demonstrated states reached in order ([`crate::trace_fit`]), using at most
    /// `max_states` intermediate states of each trace (the thesis' RQ3; `None`: all).
    Trace {
        /// The cap on intermediate states.
        max_states: Option<usize>,
    },
    /// Examples whose output is matched ([`crate::io_fit`]): the original Probe.
    Io,
}

/// What Probe does when a cycle ends without a better partial solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Schedule {
    /// Stop with [`StopReason::NoImprovement`] (the thesis' schedule).
    StopWithoutImprovement,
    /// Keep enumerating under the current costs until the budget is spent.
    KeepSearching,
}

/// Probe: learn rule costs from partial solutions while searching.
///
/// Every candidate that reaches part of the demonstrations is a partial solution; each rule
/// keeps the best fit of a partial solution using it (per depth). Every `cycle` candidates
/// since the last reset, if the best partial solution improved, the bank is reset and the
/// search restarts under [`crate::probe_update`] of the *initial* costs with those fits (at
/// most `max_resets` times; after that it goes on without resetting).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Probe {
    /// What a partial solution is measured by.
    pub fit: FitSignal,
    /// Update costs per node depth, or per rule.
    pub depth_aware: bool,
    /// Candidates per cycle (the thesis: 20,000).
    pub cycle: u64,
    /// What happens after a cycle without improvement.
    pub schedule: Schedule,
    /// The most resets of one search (the thesis: 100).
    pub max_resets: u32,
}

impl Probe {
    /// The thesis' Probe with traces: trace fit on all states, depth-aware or not, cycles of
    /// 20,000 candidates, stop without improvement, at most 100 resets.
    pub fn thesis(depth_aware: bool) -> Probe {
        Probe {
            fit: FitSignal::Trace { max_states: None },
            depth_aware,
            cycle: 20_000,
            schedule: Schedule::StopWithoutImprovement,
            max_resets: 100,
        }
    }
}

/// What a search found and what it cost.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SearchResult {
    /// The solution, when one was found.
    pub program: Option<Program>,
    /// Its cost under the costs in force when it was found.
    pub cost: Option<f64>,
    /// Why the search stopped.
    pub stop: StopReason,
    /// Candidates enumerated and evaluated (the thesis' "steps"), the solution included.
    pub enumerated: u64,
    /// Bank resets by Probe.
    pub resets: u32,
    /// The best partial-solution fit seen (in `[0, 1]`; 1 for a solved problem), with Probe.
    pub best_fit: Option<f64>,
    /// Wall time of the search.
    pub seconds: f64,
}

/// Enumerates candidates in nondecreasing cost until one matches every example.
pub fn search<D: Domain>(
    domain: &D,
    problem: &Problem<D::State>,
    costs: &CostModel,
    limits: &Limits,
) -> SearchResult {
    search_with(domain, problem, costs, limits, None)
}

/// [`search`], with Probe updating the costs from partial solutions when `probe` is given.
pub fn search_with<D: Domain>(
    domain: &D,
    problem: &Problem<D::State>,
    costs: &CostModel,
    limits: &Limits,
    probe: Option<&Probe>,
) -> SearchResult {
    let started = Instant::now();
    let grammar = domain.grammar();
    let mut learner = probe.map(|p| Learner::new(*p, grammar.len()));
    // The demonstrated states trace fit looks for, per example, gathered once per search.
    let wanted: Vec<Vec<&D::State>> = match probe.map(|p| p.fit) {
        Some(FitSignal::Trace { max_states }) => problem
            .examples
            .iter()
            .map(|e| used_states(e, max_states))
            .collect(),
        _ => vec![Vec::new(); problem.examples.len()],
    };
    let mut candidates = Enumerator::new(grammar, costs, limits.max_height, limits.max_size);
    let mut enumerated = 0;
    let (stop, found) = loop {
        if enumerated >= limits.budget {
            break (StopReason::BudgetSpent, None);
        }
        if limits
            .time_limit
            .is_some_and(|t| enumerated % 256 == 0 && started.elapsed() >= t)
        {
            break (StopReason::TimeLimit, None);
        }
        let Some((program, cost)) = candidates.next() else {
            break (StopReason::SpaceExhausted, None);
        };
        enumerated += 1;
        let solved = match learner.as_mut() {
            None => solves(domain, problem, &program),
            Some(learner) => learner.evaluate(domain, problem, &wanted, &program),
        };
        if solved {
            break (StopReason::Solved, Some((program, cost)));
        }
        let Some(learner) = learner.as_mut() else {
            continue;
        };
        match learner.end_of_cycle(costs, grammar, limits.max_height) {
            Cycle::Continue => {}
            Cycle::Reset(updated) => {
                candidates = Enumerator::new(grammar, &updated, limits.max_height, limits.max_size)
            }
            Cycle::Stop => break (StopReason::NoImprovement, None),
        }
    };
    let solved = found.is_some();
    let (program, cost) = found.unzip();
    SearchResult {
        program,
        cost,
        stop,
        enumerated,
        resets: learner.as_ref().map_or(0, |l| l.resets),
        best_fit: learner.as_ref().map(|l| {
            if solved {
                1.0
            } else {
                l.best.map_or(0.0, |b| b.fit.fraction())
            }
        }),
        seconds: started.elapsed().as_secs_f64(),
    }
}

/// The best partial solution's measure, ordered as the thesis orders partial solutions.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Progress {
    /// Trace fit, or for IO fit the examples matched out of all (with no extra states).
    fit: TraceFit,
    size: usize,
}

impl Progress {
    /// A better fit ([`TraceFit::better_than`]); at an equal fit, a smaller program.
    fn better_than(&self, other: &Progress) -> bool {
        let same_fit = (self.fit.reached, self.fit.extra) == (other.fit.reached, other.fit.extra);
        self.fit.better_than(&other.fit) || (same_fit && self.size < other.size)
    }
}

/// Probe's state during one search.
struct Learner {
    probe: Probe,
    fits: RuleFits,
    best: Option<Progress>,
    improved: bool,
    since_reset: u64,
    resets: u32,
}

enum Cycle {
    Continue,
    Reset(CostModel),
    Stop,
}

impl Learner {
    fn new(probe: Probe, rules: usize) -> Learner {
        Learner {
            probe,
            fits: RuleFits::new(rules),
            best: None,
            improved: false,
            since_reset: 0,
            resets: 0,
        }
    }

    /// Runs a candidate once per example; learns from it if it is a partial solution, and
    /// says whether it solves the problem.
    fn evaluate<D: Domain>(
        &mut self,
        domain: &D,
        problem: &Problem<D::State>,
        wanted: &[Vec<&D::State>],
        program: &Program,
    ) -> bool {
        self.since_reset += 1;
        let Some(compiled) = domain.compile(program) else {
            return false;
        };
        let mut solved = true;
        let (mut trace, mut outputs) = (TraceFit::default(), 0);
        for (example, wanted) in problem.examples.iter().zip(wanted) {
            let m = measure(domain, example, wanted, &compiled);
            solved &= matched(problem.match_mode, &m);
            trace.reached += m.reached;
            trace.total += wanted.len();
            trace.extra += m.extra;
            outputs += usize::from(m.output_equal);
        }
        let fit = match self.probe.fit {
            FitSignal::Trace { .. } => trace,
            FitSignal::Io => TraceFit {
                reached: outputs,
                total: problem.examples.len(),
                extra: 0,
            },
        };
        let progress = Progress {
            fit,
            size: program.size(),
        };
        if !solved && progress.fit.reached > 0 {
            self.fits.record(program, progress.fit.fraction());
            if self.best.is_none_or(|b| progress.better_than(&b)) {
                self.best = Some(progress);
                self.improved = true;
            }
        }
        solved
    }

    /// At the end of a cycle: reset under updated costs, stop, or go on.
    fn end_of_cycle(&mut self, base: &CostModel, grammar: &Grammar, max_height: usize) -> Cycle {
        if self.since_reset < self.probe.cycle {
            return Cycle::Continue;
        }
        self.since_reset = 0;
        if !std::mem::take(&mut self.improved) {
            return match self.probe.schedule {
                Schedule::StopWithoutImprovement => Cycle::Stop,
                Schedule::KeepSearching => Cycle::Continue,
            };
        }
        if self.resets >= self.probe.max_resets {
            return Cycle::Continue;
        }
        self.resets += 1;
        Cycle::Reset(probe_update(
            base,
            &self.fits,
            grammar,
            self.probe.depth_aware,
            max_height,
        ))
    }
}

/// Whether `program` matches every example of `problem`.
pub fn solves<D: Domain>(domain: &D, problem: &Problem<D::State>, program: &Program) -> bool {
    let Some(compiled) = domain.compile(program) else {
        return false;
    };
    problem.examples.iter().all(|example| {
        matched(
            problem.match_mode,
            &measure(domain, example, &[], &compiled),
        )
    })
}

/// Whether one measured run matches its example under `mode`.
fn matched(mode: MatchMode, m: &Measure) -> bool {
    m.output_equal && (mode == MatchMode::Output || m.trace_equal)
}
