//! Trace signatures: the bank keyed by what a subprogram does *along the demonstrations*.
//!
//! A demonstrated trace is the input and a snapshot after every action that changed the state.
//! So in a program that reproduces the trace exactly, every subprogram that is executed starts
//! at some trace position of some example and, until it returns, each change it makes is the
//! next state of that trace; it returns at a trace position. The positions of all examples'
//! traces are the *contexts* ([`Contexts`]); what a subprogram does from one of them is a
//! [`Step`]: the position it returns at, or that it fails there (a change off the trace, a
//! change past the trace's end, a crash, a run that never ends), with the work it spent when
//! the domain's run budget can bind. A subprogram's steps from every context are its *trace
//! signature*. Hence:
//! - two subprograms with equal signatures are interchangeable in any solution, so the bank
//!   keeps the first (cheapest) of each signature of each stream and leaves the rest out;
//! - a subprogram that fails from every context is never executed in a solution, but it can
//!   still fill a branch no demonstration takes: the all-failing signature keeps one, the
//!   cheapest, like any other;
//! - signatures compose: a sequence's step at `p` is its second part's step at the position
//!   where its first part returns, a conditional's is its branch's, a loop iterates its body's,
//!   so a domain computes a new subprogram's signature from its children's without running
//!   anything ([`crate::Domain::meaning`]); only a primitive is applied to trace states.
//!   Conditions are pure, so their signature is their value at each context.
//!
//! The equivalence is far stronger than equal outputs ([`crate::Equivalence::Observational`]):
//! most subprograms fail almost everywhere, so there are few signatures. A whole program only
//! matters from each example's input, so whole programs are keyed by their steps from the
//! inputs alone, and a candidate solves the problem when from every input it returns at the
//! trace's end: its verdict and its fit (the trace prefix it follows) cost one step per example.
//!
//! Where it does not hold the search falls back to observational equivalence: with `output`
//! matching, with a cap on the states used (the thesis' RQ3) or IO fit, under the thesis'
//! beam, when a trace does not run from its input to its output, and for domains that do not
//! compute meanings. Run budgets are handled exactly: when a domain's budget can bind within
//! the search's depth ([`TraceSupport::work_limit`]), each step carries the [`Work`] spent and
//! needed, and the work is part of the signature, so a kept subprogram never uses more of the
//! budget than one it stands for. A solution is also run once as the domain runs it before it
//! is returned. As with observational equivalence, a kept subprogram may be larger than one
//! it stands for (it is no dearer), so a tight size limit can lose a solution; and signatures
//! are compared by 64-bit hashes.

use crate::problem::Problem;
use tracesynth_grammar::{Grammar, RuleId};

/// The flag of a failed [`Step`]'s position.
const FAILED: u32 = 1 << 31;

/// A run's work against a domain's budget, as it composes: `done` units counted, and `need`,
/// the headroom the budget must have at the start (1 + the highest count, relative to the start,
/// at which a check occurs, plus 1 for a check that requires the count to stay below the
/// limit; 0 when nothing is checked). A run from count `s` stays within limit `max` iff
/// `need == 0 || s + need - 1 <= max`. Saturating, so that a saturated work never fits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Work {
    /// Units counted.
    pub done: u32,
    /// The headroom needed, as above.
    pub need: u32,
}

impl Work {
    /// Nothing counted, nothing checked.
    pub const NONE: Work = Work { done: 0, need: 0 };

    /// A check that the count is at most the limit here.
    pub const CHECK: Work = Work { done: 0, need: 1 };

    /// A check that the count is below the limit here.
    pub const CHECK_BELOW: Work = Work { done: 0, need: 2 };

    /// `n` units counted.
    pub const fn count(n: u32) -> Work {
        Work { done: n, need: 0 }
    }

    /// This work, then `next`.
    #[inline]
    pub fn then(self, next: Work) -> Work {
        Work {
            done: self.done.saturating_add(next.done),
            need: if next.need == 0 {
                self.need
            } else {
                self.need.max(self.done.saturating_add(next.need))
            },
        }
    }

    /// This work `times` times in a row.
    pub fn repeated(self, times: u64) -> Work {
        let times = u32::try_from(times).unwrap_or(u32::MAX);
        if times == 0 {
            return Work::NONE;
        }
        let before_last = self.done.saturating_mul(times - 1);
        Work {
            done: before_last.saturating_add(self.done),
            need: if self.need == 0 {
                0
            } else {
                before_last.saturating_add(self.need)
            },
        }
    }

    /// Whether a run with this work, started at count 0, stays within `limit`.
    pub fn fits(self, limit: u64) -> bool {
        self.need == 0 || (self.need != u32::MAX && u64::from(self.need - 1) <= limit)
    }
}

/// What a subprogram does from one context: where it returns (a context of the same trace,
/// or the context it started at when it changes nothing), or that it fails (with the furthest
/// context it reached first), and the work it spent. A condition's step holds its value
/// (0 or 1) as the position.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Step {
    at: u32,
    /// The work spent (and needed), when the domain's budget can bind; else [`Work::NONE`].
    pub work: Work,
}

impl Step {
    /// Returns at context `at` having spent nothing.
    #[inline]
    pub const fn at(at: u32) -> Step {
        Step {
            at,
            work: Work::NONE,
        }
    }

    /// Fails, having followed the trace up to context `furthest`.
    #[inline]
    pub const fn failed(furthest: u32) -> Step {
        Step {
            at: furthest | FAILED,
            work: Work::NONE,
        }
    }

    /// A condition's value.
    #[inline]
    pub const fn test(value: bool) -> Step {
        Step::at(value as u32)
    }

    /// Whether the subprogram fails.
    #[inline]
    pub const fn is_failed(self) -> bool {
        self.at & FAILED != 0
    }

    /// The context it returns at, or the furthest it reached when it fails; a condition's value.
    #[inline]
    pub const fn position(self) -> u32 {
        self.at & !FAILED
    }

    /// A condition step's value.
    #[inline]
    pub const fn holds(self) -> bool {
        self.at == 1
    }

    /// This step with `work` spent after it.
    #[inline]
    pub fn spend(self, work: Work) -> Step {
        Step {
            at: self.at,
            work: self.work.then(work),
        }
    }

    /// This step, then `next`, which must be what the next part does from `self.position()`.
    #[inline]
    pub fn then(self, next: Step) -> Step {
        Step {
            at: next.at,
            work: self.work.then(next.work),
        }
    }

    /// What the signature compares of the position: every failure alike.
    #[inline]
    pub(crate) fn key(self) -> u32 {
        if self.is_failed() {
            FAILED
        } else {
            self.at
        }
    }
}

/// How a domain supports trace signatures for one problem ([`crate::Domain::trace_support`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TraceSupport {
    /// The run budget, when it can bind within the search's depth: steps then carry their
    /// work, which is compared, and a whole program must fit it. `None` when no program
    /// within the depth can reach it (or there is none).
    pub work_limit: Option<u64>,
    /// The meanings leave part of the domain's semantics out (Karel's `leaps` preset: the
    /// WHILE guard, which depends on the states a loop saw before, and its API-call budget),
    /// so a signature's "solved" only nominates a candidate, which the confirming run then
    /// decides; two subprograms kept as one may then differ on that part, so the search is
    /// sound but may miss a solution whose loops the left-out part would stop.
    pub approximate: bool,
}

/// Every position of every example's trace, the contexts a subprogram of a solution can start
/// from, numbered in order example by example.
#[derive(Clone, Debug)]
pub struct Contexts<'p, S> {
    states: Vec<&'p S>,
    /// The next context of the same trace, or `NONE` at a trace's end.
    next: Vec<u32>,
    /// Each example's first context (its input) and last (its output).
    bounds: Vec<(u32, u32)>,
}

const NONE: u32 = u32::MAX;

impl<'p, S: PartialEq> Contexts<'p, S> {
    /// The contexts of `problem`'s traces, or `None` when some trace does not run from its
    /// example's input to its output (signatures would not be sound) or there are 2^31 or more.
    pub fn new(problem: &'p Problem<S>) -> Option<Contexts<'p, S>> {
        let mut contexts = Contexts {
            states: Vec::new(),
            next: Vec::new(),
            bounds: Vec::with_capacity(problem.examples.len()),
        };
        for example in &problem.examples {
            let trace = &example.trace;
            if trace.first() != Some(&example.input) || trace.last() != Some(&example.output) {
                return None;
            }
            let first = u32::try_from(contexts.states.len()).ok()?;
            let last = first.checked_add(u32::try_from(trace.len() - 1).ok()?)?;
            if last >= FAILED {
                return None;
            }
            contexts.states.extend(trace.iter());
            contexts.next.extend((first + 1..=last).chain([NONE]));
            contexts.bounds.push((first, last));
        }
        Some(contexts)
    }

    /// The step of a change from context `at` into `state`: on to the next context when
    /// `state` is the trace's next state, else a failure.
    #[inline]
    pub fn advance(&self, at: u32, state: &S) -> Step {
        match self.next[at as usize] {
            NONE => Step::failed(at),
            next if self.states[next as usize] == state => Step::at(next),
            _ => Step::failed(at),
        }
    }
}

impl<'p, S> Contexts<'p, S> {
    /// How many contexts there are.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// The state at context `at`.
    #[inline]
    pub fn state(&self, at: u32) -> &'p S {
        self.states[at as usize]
    }

    /// Every state, by context.
    pub fn states(&self) -> &[&'p S] {
        &self.states
    }

    /// Each example's first and last context.
    pub fn bounds(&self) -> &[(u32, u32)] {
        &self.bounds
    }
}

/// Writes `f`'s step for each context of `at` into `out`: how a domain's
/// [`meaning`](crate::Domain::meaning) fills its answer, one context at a time.
#[inline(always)]
pub fn fill(out: &mut [Step], at: &[u32], mut f: impl FnMut(u32) -> Step) {
    for (o, &p) in out.iter_mut().zip(at) {
        *o = f(p);
    }
}

/// An upper bound on the work of any program of `grammar` of depth at most `max_depth`, from
/// `work(rule, children)`, a bound on a program made by `rule` from children whose bounds are
/// `children` (saturating): the largest such bound over the rules of the start symbol, by
/// depth, bottom-up. A domain compares it with its budget to tell whether work must be tracked
/// ([`TraceSupport::work_limit`]).
pub fn work_bound(
    grammar: &Grammar,
    max_depth: usize,
    work: impl Fn(RuleId, &[u64]) -> u64,
) -> u64 {
    // `most[nt]`: the bound for programs of `nt` of the depth reached so far (None: none).
    let mut most: Vec<Option<u64>> = vec![None; grammar.nonterminals().len()];
    let mut kids = Vec::new();
    for _ in 0..max_depth {
        let below = most.clone();
        for (i, rule) in grammar.rules().iter().enumerate() {
            kids.clear();
            let bounded = rule.children.iter().all(|c| match below[c.0 as usize] {
                Some(b) => {
                    kids.push(b);
                    true
                }
                None => false,
            });
            if !bounded {
                continue;
            }
            let w = work(RuleId(i as u16), &kids);
            let slot = &mut most[rule.lhs.0 as usize];
            *slot = Some(slot.map_or(w, |m| m.max(w)));
        }
    }
    most[grammar.start().0 as usize].unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Example, MatchMode};
    use proptest::prelude::*;

    /// The reference meaning of a work list: a run from count `s` stays within `max` iff every
    /// check passes; `Count` adds, `Check` needs `count <= max`, `Below` needs `count < max`.
    #[derive(Clone, Copy, Debug)]
    enum Unit {
        Count(u32),
        Check,
        Below,
    }

    fn run(units: &[Unit], start: u64, max: u64) -> (bool, u64) {
        let mut count = start;
        for u in units {
            match *u {
                Unit::Count(n) => count += u64::from(n),
                Unit::Check if count > max => return (false, count),
                Unit::Below if count >= max => return (false, count),
                _ => {}
            }
        }
        (true, count)
    }

    fn work(units: &[Unit]) -> Work {
        units.iter().fold(Work::NONE, |w, u| {
            w.then(match *u {
                Unit::Count(n) => Work::count(n),
                Unit::Check => Work::CHECK,
                Unit::Below => Work::CHECK_BELOW,
            })
        })
    }

    fn unit() -> impl Strategy<Value = Unit> {
        prop_oneof![
            (0u32..4).prop_map(Unit::Count),
            Just(Unit::Check),
            Just(Unit::Below)
        ]
    }

    proptest! {
        /// Composed work says what running the units says, from any start and limit, however
        /// the list is split and composed.
        #[test]
        fn work_composes_like_the_run(
            units in prop::collection::vec(unit(), 0..12),
            split in 0usize..12,
            start in 0u64..20,
            max in 0u64..20,
            times in 0u64..4,
        ) {
            let split = split.min(units.len());
            let w = work(&units[..split]).then(work(&units[split..]));
            let (ok, end) = run(&units, start, max);
            let shifted = Work::count(u32::try_from(start).unwrap()).then(w);
            prop_assert_eq!(shifted.fits(max), ok);
            if ok {
                prop_assert_eq!(u64::from(shifted.done), end);
            }
            let repeated: Vec<Unit> = (0..times).flat_map(|_| units.iter().copied()).collect();
            let (ok, _) = run(&repeated, start, max);
            prop_assert_eq!(Work::count(start as u32).then(work(&units).repeated(times)).fits(max), ok);
        }
    }

    #[test]
    fn contexts_number_every_trace_position_and_refuse_broken_traces() {
        let example = |trace: Vec<i32>| Example {
            input: trace[0],
            output: *trace.last().unwrap(),
            trace,
        };
        let problem = Problem::new(
            vec![example(vec![1, 2, 3]), example(vec![5, 6])],
            MatchMode::Exact,
        );
        let c = Contexts::new(&problem).unwrap();
        assert_eq!(c.len(), 5);
        assert_eq!(c.bounds(), &[(0, 2), (3, 4)]);
        assert_eq!(c.advance(0, &2), Step::at(1));
        assert!(c.advance(0, &3).is_failed());
        assert!(c.advance(2, &4).is_failed(), "no change past a trace's end");
        assert_eq!(c.advance(3, &6), Step::at(4));
        let mut broken = problem.clone();
        broken.examples[1].output = 7;
        assert!(Contexts::new(&broken).is_none());
    }
}
