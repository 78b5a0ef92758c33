//! The search loop: enumerate candidates in cost order, run each on every example, stop on the
//! first that matches, and say why the search stopped.
//!
//! The engine knows domains only through [`Domain`]: a grammar and a way to run a program tree
//! from a state while reporting the states it passes through. A [`Problem`] is a list of
//! [`Example`]s (input, demonstrated trace, output) and a [`MatchMode`].
//!
//! ```
//! use tracesynth_engine::{search, CostModel, Domain, Example, Limits, MatchMode, Problem, StopReason};
//! use tracesynth_grammar::{Grammar, RuleId};
//!
//! /// Counter = inc | dbl | (Counter; Counter): programs on integers, compiled to op lists.
//! struct Counter(Grammar);
//! impl Domain for Counter {
//!     type State = i64;
//!     type Part = (usize, usize); // a range of the op buffer
//!     type Arena = Vec<u16>; // ops: rule ids of inc and dbl
//!     fn grammar(&self) -> &Grammar { &self.0 }
//!     fn compose(&self, ops: &mut Vec<u16>, rule: RuleId, kids: &[(usize, usize)]) -> Option<(usize, usize)> {
//!         let start = ops.len();
//!         match kids {
//!             [] => ops.push(rule.0),
//!             _ => for &(a, b) in kids { ops.extend_from_within(a..b) },
//!         }
//!         Some((start, ops.len()))
//!     }
//!     fn run(&self, ops: &Vec<u16>, (a, b): (usize, usize), input: &i64, step: &mut dyn FnMut(&i64)) -> bool {
//!         let mut x = *input;
//!         for &op in &ops[a..b] {
//!             if op == 0 { x += 1 } else { x *= 2 }
//!             step(&x);
//!         }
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

use crate::bank::{contexts, Equivalence, Seen};
use crate::beam::{root_depths, ShapeBeam};
use crate::candidates::{wrapped, Candidates};
use crate::cost::CostModel;
use crate::domain::{Domain, Problem};
use crate::evaluate::{Evaluator, Run};
use crate::probe::{Learner, Probe};
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};
use tracesynth_grammar::Program;

/// How one search runs, besides its costs and limits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Options {
    /// Probe cost updates, or none.
    pub probe: Option<Probe>,
    /// Observational equivalence.
    #[serde(default)]
    pub equivalence: Equivalence,
    /// The thesis' shape beam, or `None` for exact cost-ordered enumeration.
    #[serde(default)]
    pub beam: Option<ShapeBeam>,
}

/// The limits of one search.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// At most this many candidates are enumerated and evaluated.
    pub budget: u64,
    /// Candidates have depth at most this, depth counted as the thesis and Herb.jl count it:
    /// the number of nodes on the longest root-to-leaf path, so a single node has depth 1 and
    /// the thesis' four-action sequences `Start(Block(A; Block(A; Block(A; Block(A)))))` have
    /// depth 6. The enumerator recurses once per level, so keep it modest (the thesis: 8; the
    /// Python API allows 64).
    pub max_depth: usize,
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
            max_depth: 8,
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
    /// Every program within the depth and size limits was tried.
    SpaceExhausted,
    /// A Probe cycle ended without a better partial solution (the thesis' schedule).
    NoImprovement,
    /// The time limit passed.
    TimeLimit,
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
    /// Candidates enumerated and evaluated (the thesis' "steps"), the solution and those
    /// discarded as equivalent included.
    pub enumerated: u64,
    /// Candidates discarded as equivalent to an earlier one ([`Equivalence`]).
    pub equivalent: u64,
    /// Subprograms left out of the bank as equivalent to an earlier one ([`Equivalence`]).
    pub pruned: u64,
    /// Candidates counted but not evaluated because they print as an earlier one (the
    /// thesis' beam yields a program once per type that can hold it: `move` as an Action,
    /// a Block and a Start program).
    #[serde(default)]
    pub duplicates: u64,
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
    search_with(domain, problem, costs, limits, &Options::default())
}

/// [`search`], with Probe updating the costs from partial solutions and observational
/// equivalence as `options` say.
pub fn search_with<D: Domain>(
    domain: &D,
    problem: &Problem<D::State>,
    costs: &CostModel,
    limits: &Limits,
    options: &Options,
) -> SearchResult {
    let started = Instant::now();
    let grammar = domain.grammar();
    let mut learner = options.probe.map(|p| {
        Learner::new(
            p,
            costs,
            limits.max_depth,
            grammar.len(),
            problem.examples.len(),
        )
    });
    let evaluator = Evaluator::new(problem, options);
    let contexts = contexts(problem);
    let roots = root_depths(grammar, |nt| domain.runs(nt));
    let mut candidates = Candidates::new(domain, &contexts, costs, limits, options, &roots);
    let (mut seen, mut printed) = (Seen::default(), Seen::default());
    let (mut enumerated, mut equivalent, mut duplicates, mut pruned) = (0, 0, 0, 0);
    let mut nodes = Vec::new();
    let (stop, found) = loop {
        if !candidates.counts_like_the_thesis() && enumerated >= limits.budget {
            break (StopReason::BudgetSpent, None);
        }
        if limits
            .time_limit
            .is_some_and(|t| enumerated % 256 == 0 && started.elapsed() >= t)
        {
            break (StopReason::TimeLimit, None);
        }
        let Some(cost) = candidates.next() else {
            break (StopReason::SpaceExhausted, None);
        };
        enumerated += 1;
        // The thesis' driver counts the program that reaches its budget without evaluating it.
        if candidates.counts_like_the_thesis() && enumerated >= limits.budget {
            break (StopReason::BudgetSpent, None);
        }
        if candidates
            .printed(domain)
            .is_some_and(|key| !printed.insert(key))
        {
            duplicates += 1;
            continue;
        }
        if learner.as_mut().is_some_and(|l| !l.tick()) {
            break (StopReason::NoImprovement, None);
        }
        let run = match candidates.compiled(domain) {
            (arena, Some(part)) => evaluator.evaluate(domain, arena, part),
            (_, None) => Run::nothing(),
        };
        if run.solved {
            let program = wrapped(grammar, candidates.lhs(grammar), candidates.program());
            break (StopReason::Solved, Some((program, cost)));
        }
        let fresh = run.signature.is_none_or(|h| seen.insert(h));
        equivalent += u64::from(!fresh);
        let Some(learner) = learner.as_mut() else {
            continue;
        };
        if fresh {
            candidates.nodes(&mut nodes);
            if learner.learn(&nodes, run.fit, candidates.size(), grammar) {
                candidates.set_costs(&learner.costs);
            }
        }
        if learner.reset_now() {
            pruned += candidates.pruned();
            candidates =
                Candidates::new(domain, &contexts, &learner.costs, limits, options, &roots);
            seen.clear();
        }
    };
    let solved = found.is_some();
    let (program, cost) = found.unzip();
    SearchResult {
        program,
        cost,
        stop,
        enumerated,
        equivalent,
        pruned: pruned + candidates.pruned(),
        duplicates,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::{Example, MatchMode};
    use tracesynth_grammar::{Grammar, NonterminalId, RuleId};

    /// C = inc | dbl | (C; C) on integers, compiled to op lists; observes nothing, so only
    /// whole candidates are compared.
    struct Counter(Grammar);

    impl Domain for Counter {
        type State = i64;
        type Part = (usize, usize);
        type Arena = Vec<u16>;
        fn grammar(&self) -> &Grammar {
            &self.0
        }
        fn compose(
            &self,
            ops: &mut Vec<u16>,
            rule: RuleId,
            kids: &[(usize, usize)],
        ) -> Option<(usize, usize)> {
            let start = ops.len();
            match kids {
                [] => ops.push(rule.0),
                _ => kids.iter().for_each(|&(a, b)| ops.extend_from_within(a..b)),
            }
            Some((start, ops.len()))
        }
        fn run(
            &self,
            ops: &Vec<u16>,
            (a, b): (usize, usize),
            input: &i64,
            step: &mut dyn FnMut(&i64),
        ) -> bool {
            let mut x = *input;
            for &op in &ops[a..b] {
                x = if op == 0 { x + 1 } else { x * 2 };
                step(&x);
            }
            true
        }
    }

    fn counter() -> Counter {
        let mut b = Grammar::builder("counter", "C");
        let c = b.nonterminal("C");
        b.rule("inc", c, &[]);
        b.rule("dbl", c, &[]);
        b.rule("seq", c, &[c, c]);
        Counter(b.build().unwrap())
    }

    #[test]
    fn candidates_with_equal_results_are_discarded_and_counted() {
        let d = counter();
        // Unreachable: 5 -> 1000 exactly is not in the small space, so the budget ends both.
        let problem = Problem::new(
            vec![Example {
                input: 5,
                trace: vec![5, 1000],
                output: 1000,
            }],
            MatchMode::Exact,
        );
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
        assert_eq!((off.enumerated, on.enumerated), (500, 500));
        assert_eq!(off.equivalent, 0);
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
        assert_eq!(all.stop, StopReason::SpaceExhausted);
        // Programs of size 1, 3, 5, 7 are 1, 2, 3, 4 ops; 2 + 4 + 8 + 16 distinct op lists.
        assert_eq!(all.enumerated - all.equivalent, 2 + 4 + 8 + 16);
    }

    /// S = C (printing as C); C = inc | dbl | seq(C, C); counts its runs.
    struct Wrapped(Counter, std::cell::Cell<u64>);

    impl Domain for Wrapped {
        type State = i64;
        type Part = (usize, usize);
        type Arena = Vec<u16>;
        fn grammar(&self) -> &Grammar {
            &self.0 .0
        }
        fn compose(
            &self,
            ops: &mut Vec<u16>,
            rule: RuleId,
            kids: &[(usize, usize)],
        ) -> Option<(usize, usize)> {
            self.0.compose(ops, RuleId(rule.0.saturating_sub(1)), kids)
        }
        fn run(
            &self,
            ops: &Vec<u16>,
            part: (usize, usize),
            input: &i64,
            step: &mut dyn FnMut(&i64),
        ) -> bool {
            self.1.set(self.1.get() + 1);
            self.0.run(ops, part, input, step)
        }
        fn runs(&self, _: NonterminalId) -> bool {
            true
        }
        fn prints_as_child(&self, rule: RuleId) -> bool {
            rule.0 == 0
        }
    }

    fn wrapped() -> Wrapped {
        let mut b = Grammar::builder("wrapped", "S");
        let (s, c) = (b.nonterminal("S"), b.nonterminal("C"));
        b.rule("S", s, &[c]);
        b.rule("inc", c, &[]);
        b.rule("dbl", c, &[]);
        b.rule("seq", c, &[c, c]);
        Wrapped(Counter(b.build().unwrap()), std::cell::Cell::new(0))
    }

    fn unreachable_problem() -> Problem<i64> {
        let example = Example {
            input: 5,
            trace: vec![5, 1000],
            output: 1000,
        };
        Problem::new(vec![example], MatchMode::Exact)
    }

    #[test]
    fn point_7_under_the_beam_duplicates_and_the_budgeth_program_are_counted_not_run() {
        let d = wrapped();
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
        assert_eq!((r.stop, r.enumerated), (StopReason::BudgetSpent, 60));
        // inc and dbl come as C programs, then again as S(inc), S(dbl): printed alike.
        assert!(r.duplicates >= 2, "{r:?}");
        assert_eq!(d.1.get(), 60 - 1 - r.duplicates, "runs: {r:?}");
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
        let d = wrapped();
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
}
