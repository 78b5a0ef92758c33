//! The Probe update: lower the cost of rules that partial solutions use.
//!
//! The thesis (Section 5.4) updates `P_d(r) ∝ P_base,d(r)^(1 - Fit_d(r))`, normalised over the
//! rules of each left-hand side (at each depth when depth-aware), where `Fit_d(r)` is the best
//! fit of a partial solution that uses rule `r` at node depth `d`. In cost space, as the
//! thesis' code computes it: `b = (1 - fit) * base_cost`, then `cost = b + log2 sum 2^-b'`
//! over the rules `r'` of the same left-hand side, so that each group's probabilities
//! `2^-cost` sum to one. The flat variant takes each rule's best fit over all depths.

use crate::cost::CostModel;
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

#[cfg(test)]
mod tests {
    use super::*;
    use tracesynth_grammar::Program;

    /// S = a | b | f(S)
    fn grammar() -> Grammar {
        let mut g = Grammar::builder("toy", "S");
        let s = g.nonterminal("S");
        g.rule("a", s, &[]);
        g.rule("b", s, &[]);
        g.rule("f", s, &[s]);
        g.build().unwrap()
    }

    fn probabilities_sum_to_one(model: &CostModel, depth: usize) -> bool {
        let total: f64 = (0..3).map(|r| (-model.cost(RuleId(r), depth)).exp2()).sum();
        (total - 1.0).abs() < 1e-12
    }

    #[test]
    fn the_update_matches_the_formula() {
        let g = grammar();
        let mut fits = RuleFits::new(3);
        // f(a) reached half the states: f at depth 0 and a at depth 1 get fit 0.5.
        fits.record(
            Program::new(RuleId(2), vec![Program::leaf(RuleId(0))]).nodes_with_depth(),
            0.5,
        );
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
        let mut fits = RuleFits::new(3);
        fits.record(
            Program::new(RuleId(2), vec![Program::leaf(RuleId(0))]).nodes_with_depth(),
            0.25,
        );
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
}
