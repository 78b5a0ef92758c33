//! How close a candidate comes to the demonstrations: trace fit and IO fit.
//!
//! **Trace fit** (the thesis, Section 5.4): on each example, the demonstrated states after the
//! input are reached *in order from the start*. The candidate's run is walked once; each of
//! its states that equals the next demonstrated state counts that state as reached and moves
//! on to the one after, other states of the run are *extra*. A run that never reaches the
//! first demonstrated state reaches none, whatever it matches later. [`TraceFit::fraction`]
//! is the number reached over all examples divided by the number demonstrated; what Probe
//! records is the thesis' `τ_s / |τ|` instead, the number reached over the number of traces
//! (examples), at most 1 (see [`crate::Probe`]).
//!
//! The thesis' RQ3 caps how many intermediate states are used: with `max_states = Some(k)`
//! only the first `k` intermediate states of each trace count, and the output state (the last
//! of the trace) always does, so `k = 0` leaves one state per example.
//!
//! **IO fit** (the original Probe): the fraction of examples whose output the candidate
//! produces.

use crate::domain::{compile, Domain};
use crate::hash::ResultHasher;
use crate::problem::{Example, Problem};
use serde::{Deserialize, Serialize};
use std::hash::Hasher;
use tracesynth_grammar::Program;

/// A candidate's trace fit on a problem.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct TraceFit {
    /// Demonstrated states reached in order, over all examples.
    pub reached: usize,
    /// Demonstrated states used, over all examples.
    pub total: usize,
    /// States of the candidate's runs that matched no demonstrated state.
    pub extra: usize,
}

impl TraceFit {
    /// `reached / total` (0 for a problem without demonstrated states).
    pub fn fraction(&self) -> f64 {
        if self.total == 0 {
            0.0
        } else {
            self.reached as f64 / self.total as f64
        }
    }

    /// The thesis' order of partial solutions: more states reached; then fewer extra states.
    /// (Program size, its last tie-break, is the caller's to compare.)
    pub fn better_than(&self, other: &TraceFit) -> bool {
        (self.reached, std::cmp::Reverse(self.extra))
            > (other.reached, std::cmp::Reverse(other.extra))
    }
}

/// The demonstrated states of `example` that trace fit uses, in order.
pub fn used_states<S>(example: &Example<S>, max_states: Option<usize>) -> Vec<&S> {
    let after_input = example.trace.get(1..).unwrap_or(&[]);
    let Some((output, intermediate)) = after_input.split_last() else {
        return Vec::new();
    };
    let kept = max_states.map_or(intermediate.len(), |k| k.min(intermediate.len()));
    intermediate[..kept]
        .iter()
        .chain(std::iter::once(output))
        .collect()
}

/// The trace fit of `program` on `problem`, using at most `max_states` intermediate states of
/// each trace.
pub fn trace_fit<D: Domain>(
    domain: &D,
    problem: &Problem<D::State>,
    program: &Program,
    max_states: Option<usize>,
) -> TraceFit {
    let mut fit = TraceFit::default();
    let mut arena = D::Arena::default();
    let compiled = compile(domain, &mut arena, program);
    for example in &problem.examples {
        let wanted = used_states(example, max_states);
        fit.total += wanted.len();
        let Some(part) = compiled else { continue };
        let m = measure(domain, &arena, part, example, &wanted, None);
        fit.reached += m.reached;
        fit.extra += m.extra;
    }
    fit
}

/// The fraction of examples of `problem` whose output `program` produces.
pub fn io_fit<D: Domain>(domain: &D, problem: &Problem<D::State>, program: &Program) -> f64 {
    let mut arena = D::Arena::default();
    let Some(part) = compile(domain, &mut arena, program).filter(|_| !problem.examples.is_empty())
    else {
        return 0.0;
    };
    let hits = problem
        .examples
        .iter()
        .filter(|e| measure(domain, &arena, part, e, &[], None).output_equal)
        .count();
    hits as f64 / problem.examples.len() as f64
}

/// One run of a candidate on one example, measured for every purpose at once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Measure {
    /// The run finished and its whole trace equals the demonstrated one.
    pub trace_equal: bool,
    /// The run finished in the demonstrated output.
    pub output_equal: bool,
    /// The run passed through the whole demonstrated trace in order, from the input, whether
    /// or not it finished (or finished there) afterwards.
    pub trace_prefix: bool,
    /// States of `wanted` reached in order.
    pub reached: usize,
    /// States of the run that matched none of `wanted`.
    pub extra: usize,
}

/// Runs `program` once on `example`, matching its states against the demonstrated trace and,
/// for trace fit, against `wanted` (from [`used_states`]); feeds `signature` the run's
/// results (every state, how many, and whether it finished) when given.
pub(crate) fn measure<D: Domain>(
    domain: &D,
    arena: &D::Arena,
    program: D::Part,
    example: &Example<D::State>,
    wanted: &[&D::State],
    mut signature: Option<&mut ResultHasher>,
) -> Measure {
    let demo = &example.trace;
    // `next_demo` is the index of the demonstrated state the run must reach next for the
    // traces to be equal; a departure sets it past the end.
    let (mut next_demo, mut next_wanted, mut extra) = (1, 0, 0);
    let mut at_output = example.input == example.output;
    let mut followed = demo.len() == 1;
    let mut steps = 0u64;
    let mut step = |state: &D::State| {
        if let Some(h) = signature.as_deref_mut() {
            domain.fingerprint(state, h);
        }
        steps += 1;
        at_output = *state == example.output;
        next_demo = if demo.get(next_demo) == Some(state) {
            next_demo + 1
        } else {
            usize::MAX
        };
        followed |= next_demo == demo.len();
        if wanted.get(next_wanted).is_some_and(|w| *w == state) {
            next_wanted += 1;
        } else {
            extra += 1;
        }
    };
    let finished = domain.run(arena, program, &example.input, &mut step);
    if let Some(h) = signature {
        h.write_u64(steps);
        h.write_u8(u8::from(finished));
    }
    Measure {
        trace_equal: finished && next_demo == demo.len() && demo.first() == Some(&example.input),
        output_equal: finished && at_output,
        trace_prefix: followed && demo.first() == Some(&example.input),
        reached: next_wanted,
        extra,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::MatchMode;
    use tracesynth_grammar::{Grammar, RuleId};

    /// A domain whose programs are lists of numbers to emit: `emit(n)` nodes in sequence.
    struct Emitter(Grammar);

    impl Domain for Emitter {
        type State = u32;
        /// The index of the program's tree in the arena.
        type Part = usize;
        type Arena = Vec<Program>;
        fn grammar(&self) -> &Grammar {
            &self.0
        }
        fn compose(&self, trees: &mut Vec<Program>, rule: RuleId, kids: &[usize]) -> Option<usize> {
            let children = kids.iter().map(|&k| trees[k].clone()).collect();
            trees.push(Program::new(rule, children));
            Some(trees.len() - 1)
        }
        fn run(&self, trees: &Vec<Program>, p: usize, _: &u32, step: &mut dyn FnMut(&u32)) -> bool {
            let mut node = Some(&trees[p]);
            while let Some(n) = node {
                step(&(n.rule.0 as u32));
                node = n.children.first();
            }
            true
        }
    }

    fn emitter() -> Emitter {
        let mut b = Grammar::builder("emit", "S");
        let s = b.nonterminal("S");
        for i in 0..6 {
            b.rule(&format!("emit{i}"), s, &[s]);
        }
        b.rule("end", s, &[]);
        Emitter(b.build().unwrap())
    }

    /// The program emitting `states` in order (then 6, the `end` rule).
    fn emitting(states: &[u16]) -> Program {
        states
            .iter()
            .rev()
            .fold(Program::leaf(RuleId(6)), |tail, &s| {
                Program::new(RuleId(s), vec![tail])
            })
    }

    fn problem(traces: &[&[u32]]) -> Problem<u32> {
        let examples = traces
            .iter()
            .map(|t| Example {
                input: t[0],
                trace: t.to_vec(),
                output: *t.last().unwrap(),
            })
            .collect();
        Problem::new(examples, MatchMode::Exact)
    }

    #[test]
    fn states_are_reached_in_order_from_the_start() {
        let d = emitter();
        let p = problem(&[&[0, 1, 2, 3, 6]]);
        let fit = |states: &[u16]| trace_fit(&d, &p, &emitting(states), None);
        assert_eq!(
            fit(&[1, 2, 3]),
            TraceFit {
                reached: 4,
                total: 4,
                extra: 0
            }
        );
        assert_eq!(
            fit(&[1, 5, 2]),
            TraceFit {
                reached: 2,
                total: 4,
                extra: 2
            },
            "5 and the end are extra"
        );
        assert_eq!(
            fit(&[2, 3]).reached,
            0,
            "missing the first state reaches none"
        );
        assert_eq!(fit(&[]).reached, 0);
        assert!((fit(&[1, 2]).fraction() - 0.5).abs() < 1e-12);
    }

    #[test]
    fn max_states_keeps_the_first_intermediate_states_and_the_output() {
        let example = Example {
            input: 0,
            trace: vec![0, 1, 2, 3, 4],
            output: 4,
        };
        assert_eq!(used_states(&example, None), vec![&1, &2, &3, &4]);
        assert_eq!(used_states(&example, Some(2)), vec![&1, &2, &4]);
        assert_eq!(used_states(&example, Some(0)), vec![&4]);
        assert_eq!(used_states(&example, Some(9)), vec![&1, &2, &3, &4]);
        let only_input = Example {
            input: 0,
            trace: vec![0],
            output: 0,
        };
        assert!(used_states(&only_input, None).is_empty());
    }

    #[test]
    fn fit_sums_over_examples_and_orders_partial_solutions() {
        let d = emitter();
        let p = problem(&[&[0, 1, 2, 6], &[0, 1, 3, 6]]);
        let a = trace_fit(&d, &p, &emitting(&[1, 2]), None);
        assert_eq!((a.reached, a.total), (3 + 1, 6));
        let b = trace_fit(&d, &p, &emitting(&[1, 4, 2]), None);
        assert_eq!(b.reached, a.reached);
        assert!(a.better_than(&b), "equal hits, fewer extra states");
        assert!(!b.better_than(&a) && !a.better_than(&a));
        assert!(
            (io_fit(&d, &p, &emitting(&[1, 2])) - 1.0).abs() < 1e-12,
            "both end in 6"
        );
        assert_eq!(io_fit(&d, &problem(&[&[0, 1, 5]]), &emitting(&[1])), 0.0);
    }
}
