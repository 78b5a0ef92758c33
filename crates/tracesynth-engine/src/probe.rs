//! Probe: learn rule costs from partial solutions while searching, and its schedule.
//!
//! [`Probe`] says what a partial solution is measured by, when costs change and when the bank
//! resets; the search loop drives it through its learner, which keeps the best partial
//! solution, the best fit per rule, and the cycle count.
//!
//! The thesis (Section 5.4) updates `P_d(r) ∝ P_base,d(r)^(1 - Fit_d(r))`, normalised over the
//! rules of each left-hand side (at each depth when depth-aware), where `Fit_d(r)` is the best
//! fit of a partial solution that uses rule `r` at node depth `d`. In cost space, as the
//! thesis' code computes it: `b = (1 - fit) * base_cost`, then `cost = b + log2 sum 2^-b'`
//! over the rules `r'` of the same left-hand side, so that each group's probabilities
//! `2^-cost` sum to one. The flat variant takes each rule's best fit over all depths.

use crate::cost::CostModel;
use crate::fit::TraceFit;
use serde::{Deserialize, Serialize};
use tracesynth_grammar::{Grammar, NonterminalId, RuleId};

/// The best fit seen per rule and node depth among partial solutions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RuleFits {
    rules: usize,
    /// `by_depth[d][r]`, in `[0, 1]`.
    by_depth: Vec<Vec<f64>>,
}

impl RuleFits {
    /// No partial solutions yet, for a grammar of `rules` rules.
    pub fn new(rules: usize) -> RuleFits {
        RuleFits {
            rules,
            by_depth: Vec::new(),
        }
    }

    /// Records a partial solution with fit `fit` (clamped to `[0, 1]`), given as the
    /// (rule, node depth) of each of its nodes (for a tree: [`tracesynth_grammar::Program::nodes_with_depth`]):
    /// every rule it uses, at the depth it uses it, keeps the best fit seen.
    pub fn record(&mut self, nodes: impl IntoIterator<Item = (RuleId, usize)>, fit: f64) {
        let fit = fit.clamp(0.0, 1.0);
        for (rule, depth) in nodes {
            if self.by_depth.len() <= depth {
                self.by_depth.resize(depth + 1, vec![0.0; self.rules]);
            }
            if let Some(best) = self.by_depth[depth].get_mut(rule.0 as usize) {
                *best = best.max(fit);
            }
        }
    }

    /// The best fit of `rule` at `depth` (0 when no partial solution used it there).
    pub fn at(&self, rule: RuleId, depth: usize) -> f64 {
        self.by_depth
            .get(depth)
            .and_then(|row| row.get(rule.0 as usize))
            .copied()
            .unwrap_or(0.0)
    }

    /// The best fit of `rule` at any depth.
    pub fn anywhere(&self, rule: RuleId) -> f64 {
        (0..self.by_depth.len())
            .map(|d| self.at(rule, d))
            .fold(0.0, f64::max)
    }
}

/// The updated cost model: depth-aware with rows for node depths `0..max_depth` when
/// `depth_aware`, else one cost per rule from each rule's best fit anywhere (the base model's
/// costs are then read at depth 0).
pub fn probe_update(
    base: &CostModel,
    fits: &RuleFits,
    grammar: &Grammar,
    depth_aware: bool,
    max_depth: usize,
) -> CostModel {
    if depth_aware {
        let cost = (0..max_depth.max(1))
            .map(|d| updated_row(grammar, |r| (base.cost(r, d), fits.at(r, d))))
            .collect();
        CostModel::DepthPcfg { cost }
    } else {
        CostModel::Pcfg {
            cost: updated_row(grammar, |r| (base.cost(r, 0), fits.anywhere(r))),
        }
    }
}

/// One row of updated costs; `inputs(r)` gives rule `r`'s base cost and fit.
fn updated_row(grammar: &Grammar, inputs: impl Fn(RuleId) -> (f64, f64)) -> Vec<f64> {
    let mut row = vec![0.0; grammar.len()];
    for lhs in 0..grammar.nonterminals().len() {
        let rules = grammar.rules_for(NonterminalId(lhs as u16));
        let b: Vec<f64> = rules
            .iter()
            .map(|&r| {
                let (cost, fit) = inputs(r);
                (1.0 - fit) * cost
            })
            .collect();
        let log_total = b.iter().map(|x| (-x).exp2()).sum::<f64>().log2();
        for (r, x) in rules.iter().zip(&b) {
            row[r.0 as usize] = x + log_total;
        }
    }
    row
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
    /// Stop with [`StopReason::NoImprovement`](crate::StopReason::NoImprovement) (the thesis' schedule).
    StopWithoutImprovement,
    /// Keep enumerating under the current costs until the budget is spent.
    KeepSearching,
}

/// Probe: learn rule costs from partial solutions while searching, as the thesis describes it
/// (Section 5.4) and its code does it (`src/main.jl`, `run_depth_iter_for_problem`).
///
/// A candidate reaching at least one demonstrated state (one example's output, with IO fit)
/// is a partial solution. Only a partial solution that *improves* on the best so far (more
/// states reached; or as many and fewer extra states; or as many of both and fewer nodes)
/// updates the costs: each rule it uses, at the depth it uses it, keeps the best fit (what the
/// candidate reached over the number of examples, at most 1: the thesis' `τ_s / |τ|`), and the
/// costs become [`crate::probe_update`] of the *initial* costs at once. Under the thesis' beam
/// the new costs rank the next combine step and cost the shapes it keeps; exact enumeration
/// fixes its costs per bank, so there they apply from the next reset. Every `cycle` programs
/// evaluated since the last reset (a printed duplicate is not evaluated, so it does not count),
/// if the best improved in the cycle the bank resets (at most `max_resets` times; after that
/// the search goes on without resetting), else the search stops or, with
/// [`Schedule::KeepSearching`], goes on.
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

/// The best partial solution's measure, ordered as the thesis orders partial solutions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Progress {
    pub(crate) fit: TraceFit,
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
pub(crate) struct Learner {
    probe: Probe,
    /// The initial costs, which every update starts from.
    base: CostModel,
    /// The costs in force: the initial ones updated by the fits so far.
    pub(crate) costs: CostModel,
    /// Cost rows of the update: the search's depths when depth-aware, else one.
    rows: usize,
    /// The problem's examples: its traces.
    examples: usize,
    fits: RuleFits,
    pub(crate) best: Option<Progress>,
    improved: bool,
    since_reset: u64,
    reset_due: bool,
    pub(crate) resets: u32,
}

impl Learner {
    pub(crate) fn new(
        probe: Probe,
        costs: &CostModel,
        max_depth: usize,
        rules: usize,
        examples: usize,
    ) -> Learner {
        Learner {
            probe,
            base: costs.clone(),
            costs: costs.clone(),
            examples,
            rows: if probe.depth_aware {
                max_depth.max(1)
            } else {
                1
            },
            fits: RuleFits::new(rules),
            best: None,
            improved: false,
            since_reset: 0,
            reset_due: false,
            resets: 0,
        }
    }

    /// Counts a program about to be evaluated toward the cycle. At the cycle's end, after an
    /// improvement, a reset falls due; without one, `false` when the search stops.
    pub(crate) fn tick(&mut self) -> bool {
        self.since_reset += 1;
        if self.since_reset < self.probe.cycle {
            return true;
        }
        self.since_reset = 0;
        if std::mem::take(&mut self.improved) {
            self.reset_due = true;
            return true;
        }
        self.probe.schedule == Schedule::KeepSearching
    }

    /// Learns from a candidate that reached a demonstrated state, if it improves on the best
    /// partial solution: its rules keep its [coverage](Learner::coverage) at their rows (the
    /// deepest row standing for all below, as the thesis' fit matrix has it) and the costs
    /// are updated. Whether it did.
    pub(crate) fn learn(
        &mut self,
        nodes: &[(RuleId, usize)],
        fit: TraceFit,
        size: usize,
        grammar: &Grammar,
    ) -> bool {
        let progress = Progress { fit, size };
        if fit.reached == 0 || self.best.is_some_and(|b| !progress.better_than(&b)) {
            return false;
        }
        self.best = Some(progress);
        self.improved = true;
        let last = self.rows - 1;
        self.fits.record(
            nodes.iter().map(|&(rule, row)| (rule, row.min(last))),
            self.coverage(fit),
        );
        self.costs = probe_update(
            &self.base,
            &self.fits,
            grammar,
            self.probe.depth_aware,
            self.rows,
        );
        true
    }

    /// The fit Probe records, the thesis' `τ_s / |τ|` (§5.4): what the candidate reached over
    /// the number of traces, one per example, at most 1, as its code computes it
    /// (`clamp(hits / N, 0, 1)` in `update_fit_from_program!`). With trace fit `τ_s` counts
    /// demonstrated states, so reaching one state of each example already fits fully; with IO
    /// fit it counts the examples whose output is matched.
    fn coverage(&self, fit: TraceFit) -> f64 {
        (fit.reached as f64 / self.examples.max(1) as f64).min(1.0)
    }

    /// Programs per cycle.
    pub(crate) fn cycle(&self) -> u64 {
        self.probe.cycle
    }

    /// The best partial solution's fit so far, in `[0, 1]`.
    pub(crate) fn best_fit(&self) -> f64 {
        self.best.map_or(0.0, |b| b.fit.fraction())
    }

    /// Whether the bank resets now: a reset is due and fewer than `max_resets` were made.
    pub(crate) fn reset_now(&mut self) -> bool {
        if !std::mem::take(&mut self.reset_due) || self.resets >= self.probe.max_resets {
            return false;
        }
        self.resets += 1;
        self.since_reset = 0;
        self.improved = false;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::one_nonterminal;
    use tracesynth_grammar::Program;

    /// S = a | b | f(S)
    fn grammar() -> Grammar {
        one_nonterminal("S", &[("a", 0), ("b", 0), ("f", 1)])
    }

    /// The fits after one partial solution, `f(a)`, with fit `fit`.
    fn fits_of_f_of_a(fit: f64) -> RuleFits {
        let mut fits = RuleFits::new(3);
        fits.record(
            Program::new(RuleId(2), vec![Program::leaf(RuleId(0))]).nodes_with_depth(),
            fit,
        );
        fits
    }

    fn probabilities_sum_to_one(model: &CostModel, depth: usize) -> bool {
        let total: f64 = (0..3).map(|r| (-model.cost(RuleId(r), depth)).exp2()).sum();
        (total - 1.0).abs() < 1e-12
    }

    #[test]
    fn the_update_matches_the_formula() {
        let g = grammar();
        // f(a) reached half the states: f at depth 0 and a at depth 1 get fit 0.5.
        let fits = fits_of_f_of_a(0.5);
        let base = CostModel::uniform();
        let m = probe_update(&base, &fits, &g, true, 3);
        // Depth 0: b = (1, 1, 0.5); depth 1: b = (0.5, 1, 1); depth 2: all 1.
        let expect = |b: [f64; 3]| {
            let log_total = b.iter().map(|x| (-x).exp2()).sum::<f64>().log2();
            b.map(|x| x + log_total)
        };
        for (d, b) in [[1.0, 1.0, 0.5], [0.5, 1.0, 1.0], [1.0, 1.0, 1.0]]
            .into_iter()
            .enumerate()
        {
            let want = expect(b);
            for r in 0..3 {
                assert!(
                    (m.cost(RuleId(r), d) - want[r as usize]).abs() < 1e-12,
                    "depth {d} rule {r}"
                );
            }
            assert!(probabilities_sum_to_one(&m, d));
        }
        assert!(
            m.cost(RuleId(2), 0) < m.cost(RuleId(0), 0),
            "f got cheaper at the root"
        );
        assert!(
            m.cost(RuleId(0), 1) < m.cost(RuleId(1), 1),
            "a got cheaper below it"
        );
        assert!(
            (m.cost(RuleId(0), 2) - 3f64.log2()).abs() < 1e-12,
            "untouched rows: log2 3"
        );
    }

    #[test]
    fn the_flat_update_takes_the_best_fit_anywhere() {
        let g = grammar();
        let mut fits = fits_of_f_of_a(0.25);
        fits.record(Program::leaf(RuleId(0)).nodes_with_depth(), 0.75);
        assert_eq!(fits.anywhere(RuleId(0)), 0.75);
        assert_eq!(fits.at(RuleId(0), 1), 0.25);
        let m = probe_update(&CostModel::uniform(), &fits, &g, false, 3);
        assert!(matches!(m, CostModel::Pcfg { .. }));
        assert!(probabilities_sum_to_one(&m, 5));
        assert!(
            m.cost(RuleId(0), 0) < m.cost(RuleId(2), 0)
                && m.cost(RuleId(2), 0) < m.cost(RuleId(1), 0)
        );
    }

    #[test]
    fn a_perfect_fit_makes_a_rule_the_likeliest_and_fits_are_clamped() {
        let g = grammar();
        let mut fits = RuleFits::new(3);
        fits.record(Program::leaf(RuleId(1)).nodes_with_depth(), 7.0);
        assert_eq!(fits.at(RuleId(1), 0), 1.0);
        let m = probe_update(&CostModel::uniform(), &fits, &g, true, 1);
        // b = (1, 0, 1): P(b) = 1 / (1 + 2 * 0.5) = 0.5.
        assert!((m.cost(RuleId(1), 0) - 1.0).abs() < 1e-12);
    }

    fn fit(reached: usize, extra: usize) -> TraceFit {
        TraceFit {
            reached,
            total: 4,
            extra,
        }
    }

    #[test]
    fn probe_learns_only_from_improving_partial_solutions_at_once() {
        let g = crate::testing::wrapped_grammar();
        let probe = Probe {
            cycle: 3,
            ..Probe::thesis(true)
        };
        let base = CostModel::uniform();
        // Four examples: the fit is the states reached over 4, at most 1.
        let mut learner = Learner::new(probe, &base, 4, g.len(), 4);
        let (inc, dbl, seq) = (RuleId(1), RuleId(2), RuleId(3));
        let at = |rule, row| (rule, row);
        // (nodes, fit, size, improves?)
        type Partial = (Vec<(RuleId, usize)>, TraceFit, usize, bool);
        let sequence: Vec<Partial> = vec![
            (vec![at(inc, 1)], fit(0, 0), 1, false), // reaches nothing
            (vec![at(seq, 1), at(inc, 2), at(dbl, 2)], fit(2, 3), 3, true),
            (vec![at(dbl, 1)], fit(2, 3), 3, false), // equal everywhere: not better
            (vec![at(dbl, 1)], fit(2, 3), 4, false), // bigger
            (vec![at(inc, 1)], fit(2, 2), 9, true),  // fewer extra states
            (vec![at(dbl, 1)], fit(2, 2), 1, true),  // as good, smaller
            (vec![at(seq, 3)], fit(1, 0), 1, false), // fewer states reached
            (vec![at(seq, 1), at(inc, 7)], fit(3, 9), 30, true), // more states; row 7 is row 3
        ];
        let mut fits = RuleFits::new(g.len());
        let mut expected = base.clone();
        for (i, (nodes, f, size, improves)) in sequence.into_iter().enumerate() {
            let learned = learner.learn(&nodes, f, size, &g);
            assert_eq!(learned, improves, "partial solution {i}");
            if improves {
                let coverage = f.reached as f64 / 4.0;
                fits.record(nodes.iter().map(|&(r, d)| (r, d.min(3))), coverage);
                expected = probe_update(&base, &fits, &g, true, 4);
            }
            assert_eq!(learner.costs, expected, "after {i}");
        }
        assert_eq!(
            fits.at(inc, 3),
            0.75,
            "the deepest row stands for the rows below it"
        );
        assert_eq!(
            fits.at(seq, 3),
            0.0,
            "a non-improving program teaches nothing"
        );
        assert_eq!(
            learner.coverage(fit(9, 0)),
            1.0,
            "more states than traces fit fully"
        );
        // The cycle: after an improvement a reset falls due at the third program...
        assert!(learner.tick() && learner.tick() && learner.tick());
        assert!(learner.reset_now() && !learner.reset_now());
        assert_eq!(learner.resets, 1);
        // ...and a cycle without one stops the search, unless it keeps searching.
        assert!(learner.tick() && learner.tick() && !learner.tick());
        learner.probe.schedule = Schedule::KeepSearching;
        assert!(learner.tick() && learner.tick() && learner.tick());
        assert!(!learner.reset_now());
    }
}
