//! The search loop's tests: what equivalence discards and counts, the beam's duplicates,
//! and solutions of another type.

use super::*;
use crate::beam::ShapeBeam;
use crate::enumerate::Enumerator;
use crate::problem::Example;
use crate::testing::Counter;

#[test]
fn candidates_with_equal_results_are_discarded_and_counted() {
    let d = Counter::new();
    // Unreachable: 5 -> 1000 exactly is not in the small space, so the budget ends both.
    let problem = unreachable_problem();
    let limits = Limits {
        budget: 500,
        max_depth: 4,
        ..Limits::default()
    };
    let run = |equivalence| {
        let options = Options {
            equivalence,
            ..Options::default()
        };
        search_with(&d, &problem, &CostModel::uniform(), &limits, &options)
    };
    let (off, on) = (run(Equivalence::Off), run(Equivalence::Observational));
    assert_eq!(
        (off.stop, off.enumerated),
        (StopReason::BudgetSpent(500), 500)
    );
    assert_eq!(off.equivalent, 0);
    // The equivalent candidates are not steps: the 12-node limit allows at most 6 ops,
    // and there are 2 + 4 + ... + 64 = 126 op lists of 1 to 6 ops, fewer than the budget.
    assert_eq!(
        (on.stop, on.enumerated),
        (
            StopReason::SpaceExhausted {
                max_depth: 4,
                max_size: 12
            },
            126
        )
    );
    // seq(seq(a, b), c) and seq(a, seq(b, c)) run the same ops: each such pair is one
    // discard, so there are many.
    assert!(on.equivalent > 100, "{on:?}");
    assert_eq!(on.pruned, 0, "Counter observes no subprogram");
    // Every distinct op list up to 8 ops is enumerated exactly once among the others.
    let limits = Limits {
        budget: 1_000_000,
        max_depth: 4,
        max_size: 7,
        ..Limits::default()
    };
    let options = Options {
        equivalence: Equivalence::Observational,
        ..Options::default()
    };
    let all = search_with(&d, &problem, &CostModel::uniform(), &limits, &options);
    assert_eq!(
        all.stop,
        StopReason::SpaceExhausted {
            max_depth: 4,
            max_size: 7
        }
    );
    // Programs of size 1, 3, 5, 7 are 1, 2, 3, 4 ops; 2 + 4 + 8 + 16 distinct op lists,
    // and only they count.
    assert_eq!(all.enumerated, 2 + 4 + 8 + 16);
}

/// The ops a program of `C = inc | dbl | seq(C, C)` runs, read off its tree.
fn ops(program: &Program, out: &mut Vec<u16>) {
    match &program.children[..] {
        [] => out.push(program.rule.0),
        kids => kids.iter().for_each(|k| ops(k, out)),
    }
}

#[test]
fn under_observational_equivalence_the_budget_counts_distinct_results_only() {
    let d = Counter::new();
    // 5 -> 6 -> 12 -> 24: inc, dbl, dbl.
    let problem = demonstrated(vec![5, 6, 12, 24]);
    let limits = Limits {
        budget: 1_000_000,
        max_depth: 5,
        ..Limits::default()
    };
    // Independently: every program in cost order, and the op lists seen before the first
    // that runs inc, dbl, dbl (op lists are what Counter's results are).
    let order: Vec<Vec<u16>> = Enumerator::new(d.grammar(), &CostModel::uniform(), 5, 12)
        .map(|(p, _)| {
            let mut out = Vec::new();
            ops(&p, &mut out);
            out
        })
        .collect();
    let at = order.iter().position(|o| o == &[0, 1, 1]).unwrap();
    let distinct: std::collections::HashSet<&Vec<u16>> = order[..=at].iter().collect();
    let rank = distinct.len() as u64;
    assert!(
        rank < at as u64 + 1,
        "some candidates before it repeat a result"
    );
    let run = |budget| {
        let options = Options {
            equivalence: Equivalence::Observational,
            ..Options::default()
        };
        let limits = Limits { budget, ..limits };
        search_with(&d, &problem, &CostModel::uniform(), &limits, &options)
    };
    let solved = run(rank);
    assert_eq!(solved.stop, StopReason::Solved, "{solved:?}");
    assert_eq!(
        (solved.enumerated, solved.equivalent),
        (rank, at as u64 + 1 - rank)
    );
    let short = run(rank - 1);
    assert_eq!(short.stop, StopReason::BudgetSpent(rank - 1), "{short:?}");
    // Without equivalence every program is a step.
    let off = search_with(
        &d,
        &problem,
        &CostModel::uniform(),
        &limits,
        &Options::default(),
    );
    assert_eq!(
        (off.stop, off.enumerated),
        (StopReason::Solved, at as u64 + 1)
    );
}

/// The problem of one example demonstrated by `trace`, from its first state to its last.
fn demonstrated(trace: Vec<i64>) -> Problem<i64> {
    let example = Example {
        input: trace[0],
        output: *trace.last().expect("a trace"),
        trace,
    };
    Problem::new(vec![example], MatchMode::Exact)
}

fn unreachable_problem() -> Problem<i64> {
    demonstrated(vec![5, 1000])
}

#[test]
fn point_7_under_the_beam_duplicates_and_the_budgeth_program_are_counted_not_run() {
    let d = Counter::wrapped();
    let limits = Limits {
        budget: 60,
        ..Limits::default()
    };
    let options = Options {
        beam: Some(ShapeBeam::thesis()),
        ..Options::default()
    };
    let r = search_with(
        &d,
        &unreachable_problem(),
        &CostModel::uniform(),
        &limits,
        &options,
    );
    assert_eq!((r.stop, r.enumerated), (StopReason::BudgetSpent(60), 60));
    // inc and dbl come as C programs, then again as S(inc), S(dbl): printed alike.
    assert!(r.duplicates >= 2, "{r:?}");
    assert_eq!(d.runs.get(), 60 - 1 - r.duplicates, "runs: {r:?}");
    // Exact enumeration yields start programs only, each once, and runs its budget.
    let exact = search_with(
        &d,
        &unreachable_problem(),
        &CostModel::uniform(),
        &limits,
        &Options::default(),
    );
    assert_eq!((exact.enumerated, exact.duplicates), (60, 0));
}

#[test]
fn a_solution_of_another_type_is_returned_under_the_start_symbol() {
    let d = Counter::wrapped();
    let example = Example {
        input: 3,
        trace: vec![3, 4, 8],
        output: 8,
    };
    let problem = Problem::new(vec![example], MatchMode::Exact);
    let options = Options {
        beam: Some(ShapeBeam::thesis()),
        ..Options::default()
    };
    let r = search_with(
        &d,
        &problem,
        &CostModel::uniform(),
        &Limits::default(),
        &options,
    );
    assert_eq!(r.stop, StopReason::Solved);
    let program = r.program.unwrap();
    assert_eq!(program.display(d.grammar()).to_string(), "S(seq(inc, dbl))");
}
