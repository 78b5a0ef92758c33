//! Karel's trace signatures ([`tracesynth_engine::signature`]): what a block, statement,
//! action or condition does from every position of the demonstrated traces, composed from its
//! children's without running the interpreter.
//!
//! Only an action is applied to a trace state (by the interpreter's own [`perform`]); a
//! sequence follows its first part's step with its rest's, a conditional takes its branch's,
//! WHILE and REPEAT iterate their body's. WHILE caps are per execution of the loop, as the
//! interpreter has them, so a body that returns where it started (it changed nothing) repeats
//! the same iteration to the cap; without a cap such a loop never ends and fails. When the
//! semantics' budget can bind within the search's depth, each step carries the work the
//! interpreter counts ([`tracesynth_engine::Work`]): PyPI `karel`'s statement calls, checked
//! when a call starts and counted when it returns (a statement is one call, a control
//! statement two, each link of a sequence is checked before its first statement and counts
//! two), or Bunel et al.'s events (a successful action, a condition's evaluation, a REPEAT's
//! iteration and its end), each checked once counted.

use crate::language::code::Op;
use crate::language::compose::Part;
use crate::language::domain::KarelDomain;
use crate::language::interp::{perform, Rules};
use crate::language::rules::Kind;
use crate::language::semantics::{Counting, FailureRule};
use crate::language::world::World;
use std::cell::RefCell;
use tracesynth_engine::{fill, work_bound, Contexts, MeaningRequest, Step, TraceSupport, Work};

/// The work the interpreter counts, per construct, when it is tracked.
#[derive(Clone, Copy)]
struct Counts {
    calls: bool,
    events: bool,
}

impl Counts {
    /// A statement call's start: the budget is checked.
    fn call_start(self) -> Work {
        if self.calls {
            Work::CHECK
        } else {
            Work::NONE
        }
    }

    /// `n` nested statement calls return.
    fn call_end(self, n: u32) -> Work {
        if self.calls {
            Work::count(n)
        } else {
            Work::NONE
        }
    }

    /// One event, checked once counted.
    fn event(self) -> Work {
        if self.events {
            Work::count(1).then(Work::CHECK_BELOW)
        } else {
            Work::NONE
        }
    }
}

thread_local! {
    /// The world actions are applied in, reset from each context's state.
    static SCRATCH: RefCell<Option<World>> = const { RefCell::new(None) };
}

impl KarelDomain {
    /// See [`tracesynth_engine::Domain::trace_support`] for a problem whose traces pass
    /// through `states`, whose sides alone decide it (they set the WHILE cap): every Karel
    /// problem has signatures unless its semantics has neither a budget nor a WHILE cap (a
    /// loop could run forever); the work is tracked when a program of depth at most
    /// `max_depth` could reach the budget. Under the WHILE guard or an API-call budget (the
    /// `leaps` preset) they are approximate: a WHILE's step there also depends on the states
    /// the loop saw before, and signatures track no API calls, so the meanings leave both out
    /// (loops that would repeat a state then fail as uncapped loops do) and every solution
    /// they find is confirmed by a run.
    pub(crate) fn support_through<'w>(
        &self,
        states: impl Iterator<Item = &'w World>,
        max_depth: usize,
    ) -> Option<TraceSupport> {
        let budget = self.semantics.budget;
        let approximate =
            self.semantics.while_guard || budget.is_some_and(|b| b.counting == Counting::ApiCalls);
        if approximate {
            return Some(TraceSupport {
                work_limit: None,
                approximate,
            });
        }
        if budget.is_none() && self.semantics.while_cap.is_none() {
            return None;
        }
        let cap = states
            .map(|w| self.semantics.while_iterations(w.rows(), w.cols()))
            .try_fold(0u64, |most, cap| cap.map(|c| most.max(c)));
        let bound = self.work_bound(max_depth, cap);
        Some(TraceSupport {
            work_limit: budget
                .filter(|b| bound.saturating_add(2) > b.max)
                .map(|b| b.max),
            approximate: false,
        })
    }

    /// An upper bound on the calls or events of any program of depth at most `max_depth`, with
    /// WHILE loops capped at `cap` iterations (`None`: uncapped, so unbounded).
    fn work_bound(&self, max_depth: usize, cap: Option<u64>) -> u64 {
        let hi = u64::from(self.grammar.repeat_range().1);
        work_bound(self.grammar.grammar(), max_depth, |rule, kids| {
            let kid = |j: usize| kids.get(j).copied().unwrap_or(0);
            let body = |j: usize, times: Option<u64>| {
                times.map_or(u64::MAX, |t| t.saturating_mul(kid(j).saturating_add(1)))
            };
            match self.grammar.kind(rule) {
                Kind::Action(_) | Kind::Empty => 1,
                Kind::Pass | Kind::Statement => kid(0),
                Kind::Seq => kid(0).saturating_add(kid(1)).saturating_add(2),
                Kind::If => kid(1).saturating_add(3),
                Kind::IfElse => kid(1).max(kid(2)).saturating_add(3),
                Kind::While => body(1, cap).saturating_add(3),
                Kind::Repeat => body(1, Some(hi)).saturating_add(3),
                Kind::Count(_) | Kind::Test(_) | Kind::Not => 0,
            }
        })
    }

    /// See [`tracesynth_engine::Domain::meaning`].
    pub(crate) fn meaning_of(&self, ask: &MeaningRequest<'_, '_, Self>, out: &mut [Step]) -> bool {
        let &MeaningRequest {
            arena: code,
            rule,
            part,
            children,
            contexts,
            at,
            track_work,
        } = ask;
        let counts = Counts {
            calls: track_work
                && self
                    .semantics
                    .budget
                    .is_some_and(|b| b.counting == Counting::StatementCalls),
            events: track_work
                && self
                    .semantics
                    .budget
                    .is_some_and(|b| b.counting == Counting::Events),
        };
        let kid = |i: usize| children.get(i).copied().flatten();
        match self.grammar.kind(rule) {
            Kind::Pass | Kind::Statement => {
                let Some(child) = kid(0) else { return false };
                fill(out, at, |p| child[p as usize]);
            }
            Kind::Action(a) => SCRATCH.with(|scratch| {
                let mut scratch = scratch.borrow_mut();
                let world = scratch.get_or_insert_with(|| contexts.state(0).clone());
                fill(out, at, |p| self.act(a, p, contexts, counts, world));
            }),
            Kind::Test(_) | Kind::Not => {
                let Part::Cond(c) = part else { return false };
                fill(out, at, |p| Step::test(c.holds(contexts.state(p))));
            }
            Kind::Count(_) => return false,
            Kind::Empty => {
                let call = counts.call_start().then(counts.call_end(1));
                fill(out, at, |p| Step::at(p).spend(call));
            }
            Kind::Seq => {
                let (Some(first), Some(rest)) = (kid(0), kid(1)) else {
                    return false;
                };
                fill(out, at, |p| {
                    let s = Step::at(p)
                        .spend(counts.call_start())
                        .then(first[p as usize]);
                    finish(
                        s,
                        |s| s.then(rest[s.position() as usize]),
                        counts.call_end(2),
                    )
                });
            }
            Kind::If | Kind::IfElse => {
                let (Some(cond), Some(then)) = (kid(0), kid(1)) else {
                    return false;
                };
                let other = kid(2);
                if self.grammar.kind(rule) == Kind::IfElse && other.is_none() {
                    return false;
                }
                fill(out, at, |p| {
                    let s = Step::at(p).spend(counts.call_start().then(counts.event()));
                    let branch = match (cond[p as usize].holds(), other) {
                        (true, _) => then[p as usize],
                        (false, Some(other)) => other[p as usize],
                        (false, None) => Step::at(p),
                    };
                    finish(s, |s| s.then(branch), counts.call_end(2))
                });
            }
            Kind::While => {
                let (Some(cond), Some(body)) = (kid(0), kid(1)) else {
                    return false;
                };
                fill(out, at, |p| {
                    let world = contexts.state(p);
                    let cap = self.semantics.while_iterations(world.rows(), world.cols());
                    let s = Step::at(p).spend(counts.call_start());
                    finish(
                        s,
                        |s| iterate(s, cond, body, cap, counts),
                        counts.call_end(2),
                    )
                });
            }
            Kind::Repeat => {
                let Some(body) = kid(1) else { return false };
                let Some(&Op::Repeat { times, .. }) = part.code(code).first() else {
                    return false;
                };
                fill(out, at, |p| {
                    let mut s = Step::at(p).spend(counts.call_start());
                    for _ in 0..times {
                        s = s.spend(counts.event());
                        s = s.then(body[s.position() as usize]);
                        if s.is_failed() {
                            return s;
                        }
                    }
                    s.spend(counts.event().then(counts.call_end(2)))
                });
            }
        }
        true
    }

    /// What action `a` does from context `p` as a statement (one call).
    fn act(
        &self,
        a: crate::language::ast::Action,
        p: u32,
        contexts: &Contexts<'_, World>,
        counts: Counts,
        world: &mut World,
    ) -> Step {
        world.clone_from(contexts.state(p));
        let crashes = self.semantics.failures == FailureRule::Crash;
        let (step, work) = match perform(world, a, &Rules::of(&self.semantics)) {
            Ok(()) => (contexts.advance(p, world), counts.event()),
            Err(crate::language::interp::Crash::MarkerOverflow) => (Step::failed(p), Work::NONE),
            Err(_) if crashes => (Step::failed(p), Work::NONE),
            Err(_) => (Step::at(p), Work::NONE),
        };
        step.spend(counts.call_start().then(work).then(counts.call_end(1)))
    }
}

/// `s` continued by `rest` and then `end`, unless it failed already.
fn finish(s: Step, rest: impl FnOnce(Step) -> Step, end: Work) -> Step {
    if s.is_failed() {
        return s;
    }
    let s = rest(s);
    if s.is_failed() {
        s
    } else {
        s.spend(end)
    }
}

/// A WHILE loop's iterations from `s`: while the condition holds and the cap (per execution of
/// the loop) is not reached, its body. A body that returns where it started repeats the same
/// iteration: up to the cap, or, without one, forever (the run fails).
fn iterate(mut s: Step, cond: &[Step], body: &[Step], cap: Option<u64>, counts: Counts) -> Step {
    let mut iterations = 0u64;
    loop {
        if cap.is_some_and(|c| iterations >= c) {
            return s;
        }
        let here = s.position();
        s = s.spend(counts.event());
        if !cond[here as usize].holds() {
            return s;
        }
        let b = body[here as usize];
        s = s.then(b);
        iterations += 1;
        if s.is_failed() {
            return s;
        }
        if b.position() != here {
            continue;
        }
        return match cap {
            None => Step::failed(here),
            Some(c) => s.spend(counts.event().then(b.work).repeated(c - iterations)),
        };
    }
}
