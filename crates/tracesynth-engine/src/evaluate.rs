//! The evaluator: runs a candidate on every example once and measures what every purpose
//! needs (match, fit, the hash of its results).

use crate::domain::{compile, Domain};
use crate::fit::{measure, used_states, Measure, TraceFit};
use crate::hash::ResultHasher;
use crate::probe::FitSignal;
use crate::problem::{MatchMode, Problem};
use crate::signature::{Contexts, Step};
use std::hash::{Hash, Hasher};
use tracesynth_grammar::Program;

/// Runs candidates on the examples and measures what every purpose needs, once.
pub(crate) struct Evaluator<'p, S> {
    problem: &'p Problem<S>,
    /// The demonstrated states trace fit looks for, per example (empty without trace fit).
    wanted: Vec<Vec<&'p S>>,
    fit: Option<FitSignal>,
    equivalence: bool,
}

/// What one candidate did on all examples.
pub(crate) struct Run {
    pub(crate) solved: bool,
    /// Trace fit, or for IO fit the examples matched out of all (with no extra states).
    pub(crate) fit: TraceFit,
    /// The hash of its results, with observational equivalence.
    pub(crate) signature: Option<u64>,
}

impl Run {
    /// The run of a candidate that is not a program of the domain: it matches nothing.
    pub(crate) fn nothing() -> Run {
        Run {
            solved: false,
            fit: TraceFit::default(),
            signature: None,
        }
    }
}

impl<'p, S: PartialEq + Hash> Evaluator<'p, S> {
    /// An evaluator measuring `fit` (Probe's signal, if any), hashing results when `hashes`.
    pub(crate) fn new(
        problem: &'p Problem<S>,
        fit: Option<FitSignal>,
        hashes: bool,
    ) -> Evaluator<'p, S> {
        let wanted = problem
            .examples
            .iter()
            .map(|e| match fit {
                Some(FitSignal::Trace { max_states }) => used_states(e, max_states),
                _ => Vec::new(),
            })
            .collect();
        Evaluator {
            problem,
            wanted,
            fit,
            equivalence: hashes,
        }
    }

    /// A whole candidate's verdict from its trace signature `steps` (one per example, from its
    /// input): it solves the problem when from every input it returns at the trace's end
    /// within the work limit (under [`MatchMode::Prefix`], when it reaches the trace's end,
    /// whatever it does after); its fit is the trace prefix it follows (with no extra states:
    /// it leaves the trace where it first departs); its hash is that of its steps.
    pub(crate) fn verdict(
        &self,
        steps: &[Step],
        contexts: &Contexts<'_, S>,
        work_limit: Option<u64>,
    ) -> Run {
        let mut run = Run {
            solved: true,
            fit: TraceFit::default(),
            signature: None,
        };
        let prefix = self.problem.match_mode == MatchMode::Prefix;
        let mut hasher = ResultHasher::default();
        for (step, &(first, last)) in steps.iter().zip(contexts.bounds()) {
            let returns = !step.is_failed() && work_limit.is_none_or(|l| step.work.fits(l));
            let ends = step.position() == last && (returns || prefix);
            run.solved &= ends;
            run.fit.reached += (step.position() - first) as usize;
            run.fit.total += (last - first) as usize;
            hasher.mix(u64::from(step.key()) << 32 | u64::from(step.work.done));
            hasher.mix(u64::from(step.work.need));
        }
        run.signature = Some(hasher.finish());
        run
    }

    /// Runs `program` on the examples; without Probe or equivalence, only until one fails.
    pub(crate) fn evaluate<D: Domain<State = S>>(
        &self,
        domain: &D,
        arena: &D::Arena,
        program: D::Part,
    ) -> Run {
        let every = self.fit.is_some() || self.equivalence;
        let mut hasher = self.equivalence.then(ResultHasher::default);
        let mut solved = true;
        let (mut trace, mut outputs) = (TraceFit::default(), 0);
        for (example, wanted) in self.problem.examples.iter().zip(&self.wanted) {
            let m = measure(domain, arena, program, example, wanted, hasher.as_mut());
            solved &= matched(self.problem.match_mode, &m);
            trace.reached += m.reached;
            trace.total += wanted.len();
            trace.extra += m.extra;
            outputs += usize::from(m.output_equal);
            if !solved && !every {
                break;
            }
        }
        let fit = match self.fit {
            Some(FitSignal::Io) => TraceFit {
                reached: outputs,
                total: self.problem.examples.len(),
                extra: 0,
            },
            _ => trace,
        };
        Run {
            solved,
            fit,
            signature: hasher.map(|h| h.finish()),
        }
    }
}

/// Whether `program` matches every example of `problem`.
pub fn solves<D: Domain>(domain: &D, problem: &Problem<D::State>, program: &Program) -> bool {
    let mut arena = D::Arena::default();
    let Some(part) = compile(domain, &mut arena, program) else {
        return false;
    };
    problem.examples.iter().all(|example| {
        matched(
            problem.match_mode,
            &measure(domain, &arena, part, example, &[], None),
        )
    })
}

/// Whether one measured run matches its example under `mode`.
fn matched(mode: MatchMode, m: &Measure) -> bool {
    match mode {
        MatchMode::Exact => m.output_equal && m.trace_equal,
        MatchMode::Output => m.output_equal,
        MatchMode::Prefix => m.trace_prefix,
    }
}
