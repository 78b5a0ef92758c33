//! The search loop: enumerate candidates in cost order, run each on every example, stop on the
//! first that matches, and say why the search stopped.
//!
//! The engine knows domains only through [`Domain`]: a grammar and a way to run a program tree
//! from a state while reporting the states it passes through. A [`Problem`] is a list of
//! [`Example`](crate::Example)s (input, demonstrated trace, output) and a [`MatchMode`]. The
//! [crate documentation](crate) runs a search on a tiny domain. This module is the driver; the
//! types a search is given and returns live beside it and are re-exported here: [`Limits`]
//! and [`Options`], [`SearchResult`] with its [`Cycle`]s and [`StageTimes`], and the
//! [`StopReason`] that names the limit that fired.

use crate::bank::{Halt, Keeping, MAX_STEPS};
use crate::beam::root_depths;
use crate::candidates::{wrapped, Candidates};
use crate::cost::CostModel;
use crate::domain::Domain;
use crate::equivalence::{contexts, Equivalence};
use crate::evaluate::{Evaluator, Run};
use crate::hash::Seen;
pub use crate::limits::{Limits, StopReason};
pub use crate::options::Options;
pub use crate::outcome::{Cycle, SearchResult, StageTimes};
use crate::probe::{FitSignal, Learner};
use crate::problem::{MatchMode, Problem};
use crate::signature::{Contexts, TraceSupport};
use std::time::Instant;
use tracesynth_grammar::{NonterminalId, Program, RuleId};

/// Enumerates candidates in nondecreasing cost until one matches every example.
pub fn search<D: Domain>(
    domain: &D,
    problem: &Problem<D::State>,
    costs: &CostModel,
    limits: &Limits,
) -> SearchResult {
    search_with(domain, problem, costs, limits, &Options::default())
}

/// [`search`], with Probe updating the costs from partial solutions and equivalence as
/// `options` say.
///
/// The loop is a sequence of named stages over one candidate at a time: check the limits,
/// **enumerate** the next candidate (skipping one printed like an earlier one under the beam),
/// **evaluate** it (skipping, uncounted, one whose results equal an earlier one's under
/// observational equivalence), count it toward Probe's cycle, stop if it solves the problem, **learn**
/// from it, and **reset** the bank when Probe's schedule says so.
pub fn search_with<D: Domain>(
    domain: &D,
    problem: &Problem<D::State>,
    costs: &CostModel,
    limits: &Limits,
    options: &Options,
) -> SearchResult {
    let started = Instant::now();
    let observed = contexts(problem);
    let traces = traced_contexts(domain, problem, limits, options);
    let keeping = match (&traces, options.equivalence) {
        (Some((contexts, support)), _) => Keeping::Traced(contexts, *support),
        (None, Equivalence::Off) => Keeping::All,
        (None, _) => Keeping::Observed(&observed),
    };
    let mut s = Loop::new(domain, problem, costs, limits, options, &keeping, started);
    let stop = loop {
        if let Some(stop) = s.over_limits(started) {
            break stop;
        }
        let Some(cost) = s.timed(Stage::Enumerate, |s| s.candidates.next()) else {
            break s.exhausted();
        };
        s.enumerated += 1;
        // The thesis' driver counts the program that reaches its budget without evaluating it.
        if s.candidates.counts_like_the_thesis() && s.enumerated >= limits.budget {
            break StopReason::BudgetSpent(limits.budget);
        }
        if s.printed_before() {
            continue;
        }
        let run = s.timed(Stage::Evaluate, |s| s.evaluate());
        if s.repeats(&run) {
            continue;
        }
        if let Some(stop) = s.schedule() {
            break stop;
        }
        if run.solved {
            s.found = Some((
                s.candidates.lhs(domain.grammar()),
                s.candidates.program(),
                cost,
            ));
            break StopReason::Solved;
        }
        s.timed(Stage::Learn, |s| s.learn(&run));
        if s.learner.as_mut().is_some_and(Learner::reset_now) {
            s.reset();
        }
    };
    s.finish(stop, started)
}

/// The contexts and the domain's support for trace signatures, when they are asked for and
/// sound: exact matching of whole traces, a fit that uses every state (or none), exact
/// enumeration, traces from input to output, and a domain that computes meanings.
fn traced_contexts<'p, D: Domain>(
    domain: &D,
    problem: &'p Problem<D::State>,
    limits: &Limits,
    options: &Options,
) -> Option<(Contexts<'p, D::State>, TraceSupport)> {
    let whole_fit = options
        .probe
        .is_none_or(|p| p.fit == FitSignal::Trace { max_states: None });
    let sound = options.equivalence == Equivalence::Trace
        && matches!(problem.match_mode, MatchMode::Exact | MatchMode::Prefix)
        && whole_fit
        && options.beam.is_none();
    if !sound {
        return None;
    }
    let contexts = Contexts::new(problem)?;
    let support = domain.trace_support(problem, limits.max_depth)?;
    Some((contexts, support))
}

/// The stages of the loop, for their time counters.
#[derive(Clone, Copy)]
enum Stage {
    Enumerate,
    Evaluate,
    Learn,
}

/// Every 64th candidate has its stages timed.
const SAMPLE_EVERY: u64 = 64;

/// The state of one search between its stages.
struct Loop<'p, D: Domain> {
    started: Instant,
    domain: &'p D,
    limits: &'p Limits,
    options: &'p Options,
    keeping: &'p Keeping<'p, D::State>,
    roots: Vec<usize>,
    candidates: Candidates<'p, D>,
    evaluator: Evaluator<'p, D::State>,
    learner: Option<Learner>,
    /// Results of whole candidates seen, and printed forms under the beam.
    seen: Seen,
    printed: Seen,
    nodes: Vec<(RuleId, usize)>,
    enumerated: u64,
    equivalent: u64,
    duplicates: u64,
    pruned: u64,
    cycles: Vec<Cycle>,
    /// The cycle's start: candidates enumerated, Probe's updates, and when.
    cycle_start: (u64, u32, Instant),
    updates: u32,
    stages: StageTimes,
    found: Option<(NonterminalId, Program, f64)>,
}

impl<'p, D: Domain> Loop<'p, D> {
    fn new(
        domain: &'p D,
        problem: &'p Problem<D::State>,
        costs: &CostModel,
        limits: &'p Limits,
        options: &'p Options,
        keeping: &'p Keeping<'p, D::State>,
        started: Instant,
    ) -> Loop<'p, D> {
        let grammar = domain.grammar();
        let roots = root_depths(grammar, |nt| domain.runs(nt));
        let hashes = !matches!(keeping, Keeping::All);
        Loop {
            started,
            domain,
            limits,
            options,
            keeping,
            candidates: Candidates::new(domain, keeping, costs, limits, options, &roots, started),
            roots,
            evaluator: Evaluator::new(problem, options.probe.map(|p| p.fit), hashes),
            learner: options.probe.map(|p| {
                Learner::new(
                    p,
                    costs,
                    limits.max_depth,
                    grammar.len(),
                    problem.examples.len(),
                )
            }),
            seen: Seen::default(),
            printed: Seen::default(),
            nodes: Vec::new(),
            enumerated: 0,
            equivalent: 0,
            duplicates: 0,
            pruned: 0,
            cycles: Vec::new(),
            cycle_start: (0, 0, Instant::now()),
            updates: 0,
            stages: StageTimes::default(),
            found: None,
        }
    }

    /// Runs `stage`, timing it for a sampled candidate.
    #[inline]
    fn timed<T>(&mut self, stage: Stage, f: impl FnOnce(&mut Self) -> T) -> T {
        // Not the first candidate, whose enumeration starts the bank.
        if self.enumerated % SAMPLE_EVERY != SAMPLE_EVERY / 2 {
            return f(self);
        }
        let t = Instant::now();
        let out = f(self);
        let spent = t.elapsed().as_secs_f64();
        match stage {
            Stage::Enumerate => self.stages.enumerate += spent,
            Stage::Evaluate => self.stages.evaluate += spent,
            Stage::Learn => self.stages.learn += spent,
        }
        out
    }

    /// The budget (counted before a candidate, outside the thesis' beam) and the time limit.
    fn over_limits(&self, started: Instant) -> Option<StopReason> {
        if !self.candidates.counts_like_the_thesis() && self.enumerated >= self.limits.budget {
            return Some(StopReason::BudgetSpent(self.limits.budget));
        }
        if let Some(t) = self.limits.time_limit {
            if self.enumerated.is_multiple_of(256) && started.elapsed() >= t {
                return Some(StopReason::TimeLimit(t));
            }
        }
        None
    }

    /// Why no candidate came: a limit stopped the bank, or the space is exhausted.
    fn exhausted(&self) -> StopReason {
        match self.candidates.halt() {
            Some(Halt::Time) => StopReason::TimeLimit(self.limits.time_limit.unwrap_or_default()),
            Some(Halt::Tried(n)) => StopReason::SubprogramLimit(n),
            Some(Halt::Memory) => StopReason::MemoryLimit(MAX_STEPS),
            None => StopReason::SpaceExhausted {
                max_depth: self.limits.max_depth,
                max_size: self.limits.max_size,
            },
        }
    }

    /// Whether the trace signatures in use are approximate ([`TraceSupport::approximate`]).
    fn approximate(&self) -> bool {
        matches!(self.keeping, Keeping::Traced(_, support) if support.approximate)
    }

    /// Under the beam, whether the candidate prints as an earlier one (it is counted, not run).
    fn printed_before(&mut self) -> bool {
        let again = self
            .candidates
            .printed(self.domain)
            .is_some_and(|key| !self.printed.insert(key));
        self.duplicates += u64::from(again);
        again
    }

    /// Counts the candidate toward Probe's cycle; the stop when the thesis' schedule ends.
    fn schedule(&mut self) -> Option<StopReason> {
        let probe = self.learner.as_mut()?;
        (!probe.tick()).then_some(StopReason::NoImprovement(probe.cycle()))
    }

    /// The candidate's run on the examples, or its verdict from its trace signature (a
    /// solution so found is run once as the domain runs it, to confirm it).
    fn evaluate(&mut self) -> Run {
        let traced = self.candidates.whole_signature().map(|steps| {
            let Keeping::Traced(contexts, support) = self.keeping else {
                unreachable!("signatures only in a traced bank")
            };
            self.evaluator.verdict(steps, contexts, support.work_limit)
        });
        let confirm = traced.as_ref().is_none_or(|run| run.solved);
        let mut run = traced.unwrap_or_else(Run::nothing);
        if confirm {
            let ran = match self.candidates.compiled(self.domain) {
                (arena, Some(part)) => self.evaluator.evaluate(self.domain, arena, part),
                (_, None) => Run::nothing(),
            };
            debug_assert!(
                !run.solved || ran.solved || self.approximate(),
                "a trace signature said solved where the run does not"
            );
            if !run.solved {
                run = ran;
            } else {
                run.solved = ran.solved;
            }
        }
        run
    }

    /// Under observational equivalence, whether the candidate's results on the examples equal
    /// an earlier candidate's: it is then no new candidate, so it is not counted as a step of
    /// the budget (nor toward Probe's cycle), only as equivalent. (Under trace signatures
    /// such a candidate is still a step, as the committed Karel rows were measured.)
    fn repeats(&mut self, run: &Run) -> bool {
        if !matches!(self.keeping, Keeping::Observed(_)) {
            return false;
        }
        let again = run.signature.is_some_and(|h| !self.seen.insert(h));
        if again {
            self.enumerated -= 1;
            self.equivalent += 1;
        }
        again
    }

    /// Probe learns from a candidate not seen before; the equivalent ones are counted (under
    /// observational equivalence, [`Loop::repeats`] has already left them out).
    fn learn(&mut self, run: &Run) {
        let observed = matches!(self.keeping, Keeping::Observed(_));
        let fresh = observed || run.signature.is_none_or(|h| self.seen.insert(h));
        self.equivalent += u64::from(!fresh);
        let Some(learner) = self.learner.as_mut() else {
            return;
        };
        if fresh {
            self.candidates.nodes(&mut self.nodes);
            let grammar = self.domain.grammar();
            if learner.learn(&self.nodes, run.fit, self.candidates.size(), grammar) {
                self.updates += 1;
                self.candidates.set_costs(&learner.costs);
            }
        }
    }

    /// A new bank under Probe's costs, closing the cycle.
    fn reset(&mut self) {
        let t = Instant::now();
        self.close_cycle();
        self.pruned += self.candidates.pruned();
        let costs = &self.learner.as_ref().expect("resets come from Probe").costs;
        self.candidates = Candidates::new(
            self.domain,
            self.keeping,
            costs,
            self.limits,
            self.options,
            &self.roots,
            self.started,
        );
        self.seen.clear();
        self.stages.reset += t.elapsed().as_secs_f64();
    }

    /// Records the cycle that ends now.
    fn close_cycle(&mut self) {
        let (enumerated, updates, since) = self.cycle_start;
        self.cycles.push(Cycle {
            enumerated: self.enumerated - enumerated,
            pruned: self.candidates.pruned(),
            updates: self.updates - updates,
            best_fit: self.learner.as_ref().map(Learner::best_fit),
            seconds: since.elapsed().as_secs_f64(),
        });
        self.cycle_start = (self.enumerated, self.updates, Instant::now());
    }

    fn finish(mut self, stop: StopReason, started: Instant) -> SearchResult {
        self.close_cycle();
        let grammar = self.domain.grammar();
        let solved = self.found.is_some();
        let found = self
            .found
            .take()
            .map(|(lhs, program, cost)| (wrapped(grammar, lhs, program), cost));
        let (program, cost) = found.unzip();
        SearchResult {
            program,
            cost,
            stop,
            enumerated: self.enumerated,
            equivalent: self.equivalent,
            pruned: self.pruned + self.candidates.pruned(),
            duplicates: self.duplicates,
            resets: self.learner.as_ref().map_or(0, |l| l.resets),
            best_fit: self
                .learner
                .as_ref()
                .map(|l| if solved { 1.0 } else { l.best_fit() }),
            equivalence: match self.keeping {
                Keeping::All => Equivalence::Off,
                Keeping::Observed(_) => Equivalence::Observational,
                Keeping::Traced(..) => Equivalence::Trace,
            },
            cycles: self.cycles,
            stages: self.stages.scaled_to(started.elapsed().as_secs_f64()),
            seconds: started.elapsed().as_secs_f64(),
        }
    }
}

#[cfg(test)]
mod tests;
