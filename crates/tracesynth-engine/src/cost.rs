//! Cost models: what each rule costs at each depth of a program.
//!
//! Three models, as in the thesis (Chapter 5):
//! - [`CostModel::Uniform`]: every rule costs the same (the baseline; the thesis uses 1.0);
//! - a PCFG: one probability per rule, `cost = -log2 p` ([`CostModel::pcfg`]);
//! - a depth-aware PCFG: one probability per rule and node depth, the root at depth 0
//!   ([`CostModel::depth_pcfg`]).
//!
//! Probabilities come from [`RuleCounts`] (rule uses per depth, e.g. counted in LLM samples)
//! by optional kernel smoothing across depth, then Laplace smoothing with `alpha`, then
//! normalisation, as [`PriorParams`] sets. Costs stay floats; nothing here discretises them.
//!
//! The smoothing is the computation that reproduces Table 5.2 of the thesis from Table 5.1:
//! first the raw counts are smoothed across depth,
//! `S_d(r) = sum_d' K(d, d') C_d'(r) / sum_d' K(d, d')` with `K(d, d') = exp(-lambda |d - d'|)`,
//! then `P_d(r) = (S_d(r) + alpha) / sum_r' (S_d(r') + alpha)`. (The thesis prints the kernel
//! as `exp(+lambda |d - d'|)`, a typo: that kernel does not give its own table.)
//!
//! ```
//! use tracesynth_engine::{CostModel, Normalisation, PriorParams, RuleCounts};
//! // Table 5.1 of the thesis: WHILE, NotAtBottom, MoveDown, MoveRight, NotAtRight per depth.
//! let counts = RuleCounts::from_rows(vec![
//!     vec![2.0, 0.0, 0.0, 0.0, 0.0],
//!     vec![0.0, 1.0, 1.0, 1.0, 1.0],
//!     vec![2.0, 0.0, 0.0, 0.0, 0.0],
//!     vec![0.0, 1.0, 1.0, 1.0, 1.0],
//! ])
//! .unwrap();
//! let params = PriorParams { lambda: Some(1.0), ..PriorParams::thesis() };
//! let p = counts.probabilities(&params, None, 3).unwrap();
//! assert!((p[0][0] - 0.327).abs() < 0.001); // depth 0, WHILE
//! assert!((p[3][0] - 0.182).abs() < 0.001); // depth 3, WHILE
//! ```

use serde::{Deserialize, Serialize};
use std::fmt;
use tracesynth_grammar::{Grammar, Program, RuleId};

/// Why a cost model could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum CostError {
    /// Rows of counts of different lengths, or a row length that is not the grammar's.
    Shape(String),
    /// A negative or non-finite count, alpha, lambda or cost floor.
    Value(String),
}

impl fmt::Display for CostError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CostError::Shape(m) | CostError::Value(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for CostError {}

/// Rule uses per node depth: `row(d)[r]` is how often rule `r` was used at depth `d`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RuleCounts {
    rules: usize,
    rows: Vec<Vec<f64>>,
}

/// Which rules share a normalisation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Normalisation {
    /// Each depth row sums to one over all rules: the thesis' implementation (and Table 5.2).
    AllRules,
    /// The rules of each left-hand side sum to one (at each depth): the textbook PCFG, and the
    /// thesis' definition in Section 5.2.
    PerLhs,
}

/// How counts become probabilities.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PriorParams {
    /// Laplace smoothing added to every count (the thesis: 1).
    pub alpha: f64,
    /// Kernel smoothing across depth with `exp(-lambda |d - d'|)`, or none.
    pub lambda: Option<f64>,
    /// Which rules are normalised together.
    pub normalisation: Normalisation,
    /// The smallest cost a rule may have (the thesis: 0.001), so that no rule is free.
    pub min_cost: f64,
}

impl PriorParams {
    /// The thesis' implementation: `alpha = 1`, no depth smoothing, each depth row normalised
    /// over all rules, costs at least 0.001.
    pub fn thesis() -> PriorParams {
        PriorParams {
            alpha: 1.0,
            lambda: None,
            normalisation: Normalisation::AllRules,
            min_cost: 1e-3,
        }
    }

    fn check(&self) -> Result<(), CostError> {
        let ok = |x: f64| x.is_finite() && x >= 0.0;
        if !ok(self.alpha) || !ok(self.min_cost) || !self.lambda.is_none_or(ok) {
            return Err(CostError::Value(format!(
                "alpha, lambda and min_cost must be finite and >= 0, got {self:?}"
            )));
        }
        Ok(())
    }
}

impl RuleCounts {
    /// No uses yet, for a grammar of `rules` rules.
    pub fn new(rules: usize) -> RuleCounts {
        RuleCounts {
            rules,
            rows: Vec::new(),
        }
    }

    /// Counts given as rows, one per depth from 0; every row must have the same length.
    pub fn from_rows(rows: Vec<Vec<f64>>) -> Result<RuleCounts, CostError> {
        let rules = rows.first().map_or(0, Vec::len);
        if rows.iter().any(|r| r.len() != rules) {
            return Err(CostError::Shape(
                "every depth row must have one count per rule".into(),
            ));
        }
        if rows.iter().flatten().any(|c| !c.is_finite() || *c < 0.0) {
            return Err(CostError::Value("counts must be finite and >= 0".into()));
        }
        Ok(RuleCounts { rules, rows })
    }

    /// Adds the uses of every rule of `program`, at each node's depth from the root.
    pub fn add_program(&mut self, program: &Program) {
        for (rule, depth) in program.nodes_with_depth() {
            self.add(rule, depth, 1.0);
        }
    }

    /// Adds `amount` uses of `rule` at node depth `depth` (fractions for uses whose depth
    /// is spread over several rows); rules outside the grammar are ignored, as in
    /// [`RuleCounts::add_program`].
    pub fn add(&mut self, rule: RuleId, depth: usize, amount: f64) {
        if self.rows.len() <= depth {
            self.rows.resize(depth + 1, vec![0.0; self.rules]);
        }
        if let Some(c) = self.rows[depth].get_mut(rule.0 as usize) {
            *c += amount;
        }
    }

    /// Number of rules per row.
    pub fn rules(&self) -> usize {
        self.rules
    }

    /// The rows, one per depth from 0 (as deep as the deepest use counted).
    pub fn rows(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// The counts summed over depth (the input of a depth-agnostic PCFG).
    pub fn flat(&self) -> Vec<f64> {
        let mut total = vec![0.0; self.rules];
        for row in &self.rows {
            total.iter_mut().zip(row).for_each(|(t, c)| *t += c);
        }
        total
    }

    /// Probabilities per depth `0..=max_depth`: `p[d][r]`.
    ///
    /// Depths without counts are zero rows before smoothing. `grammar` is needed only for
    /// [`Normalisation::PerLhs`] and must then have as many rules as the counts.
    pub fn probabilities(
        &self,
        params: &PriorParams,
        grammar: Option<&Grammar>,
        max_depth: usize,
    ) -> Result<Vec<Vec<f64>>, CostError> {
        params.check()?;
        let mut rows = self.rows.clone();
        rows.resize(rows.len().max(max_depth + 1), vec![0.0; self.rules]);
        let smoothed = match params.lambda {
            Some(lambda) => kernel_smooth(&rows, lambda),
            None => rows,
        };
        smoothed
            .iter()
            .take(max_depth + 1)
            .map(|row| normalise(row, params, grammar))
            .collect()
    }
}

/// `S_d(r) = sum_d' K(d, d') C_d'(r) / sum_d' K(d, d')`, `K = exp(-lambda |d - d'|)`.
fn kernel_smooth(rows: &[Vec<f64>], lambda: f64) -> Vec<Vec<f64>> {
    (0..rows.len())
        .map(|d| {
            let weights: Vec<f64> = (0..rows.len())
                .map(|e| (-lambda * d.abs_diff(e) as f64).exp())
                .collect();
            let total: f64 = weights.iter().sum();
            let mut out = vec![0.0; rows[d].len()];
            for (row, w) in rows.iter().zip(&weights) {
                out.iter_mut()
                    .zip(row)
                    .for_each(|(o, c)| *o += w * c / total);
            }
            out
        })
        .collect()
}

/// Laplace-smooths one row and normalises it as `params` says.
fn normalise(
    row: &[f64],
    params: &PriorParams,
    grammar: Option<&Grammar>,
) -> Result<Vec<f64>, CostError> {
    let smoothed: Vec<f64> = row.iter().map(|c| c + params.alpha).collect();
    match params.normalisation {
        Normalisation::AllRules => {
            let total: f64 = smoothed.iter().sum();
            Ok(smoothed.iter().map(|s| share(*s, total)).collect())
        }
        Normalisation::PerLhs => {
            let grammar = grammar.filter(|g| g.len() == row.len()).ok_or_else(|| {
                CostError::Shape(
                    "per-left-hand-side normalisation needs the counts' grammar".into(),
                )
            })?;
            let mut out = vec![0.0; row.len()];
            for lhs in 0..grammar.nonterminals().len() {
                let rules = grammar.rules_for(tracesynth_grammar::NonterminalId(lhs as u16));
                let total: f64 = rules.iter().map(|r| smoothed[r.0 as usize]).sum();
                for r in rules {
                    out[r.0 as usize] = share(smoothed[r.0 as usize], total);
                }
            }
            Ok(out)
        }
    }
}

/// `part / total`; a group with no mass at all (alpha = 0 and no counts) gets probability 0.
fn share(part: f64, total: f64) -> f64 {
    if total > 0.0 {
        part / total
    } else {
        0.0
    }
}

/// What a rule costs at a depth; a program costs the sum over its nodes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum CostModel {
    /// Every rule costs `cost` at every depth.
    Uniform {
        /// The cost of every rule.
        cost: f64,
    },
    /// One cost per rule, at every depth.
    Pcfg {
        /// `cost[r]`.
        cost: Vec<f64>,
    },
    /// One cost per rule and depth; depths past the last row cost as the last row.
    DepthPcfg {
        /// `cost[d][r]`.
        cost: Vec<Vec<f64>>,
    },
}

impl CostModel {
    /// The baseline: every rule costs 1.0.
    pub fn uniform() -> CostModel {
        CostModel::Uniform { cost: 1.0 }
    }

    /// A depth-agnostic PCFG from counts summed over depth (kernel smoothing does not apply).
    pub fn pcfg(
        counts: &RuleCounts,
        params: &PriorParams,
        grammar: Option<&Grammar>,
    ) -> Result<CostModel, CostError> {
        let flat = RuleCounts::from_rows(vec![counts.flat()])?;
        let params = PriorParams {
            lambda: None,
            ..*params
        };
        let p = flat.probabilities(&params, grammar, 0)?;
        Ok(CostModel::Pcfg {
            cost: to_costs(&p[0], params.min_cost),
        })
    }

    /// A depth-aware PCFG with rows for depths `0..=max_depth`.
    pub fn depth_pcfg(
        counts: &RuleCounts,
        params: &PriorParams,
        grammar: Option<&Grammar>,
        max_depth: usize,
    ) -> Result<CostModel, CostError> {
        let p = counts.probabilities(params, grammar, max_depth)?;
        Ok(CostModel::DepthPcfg {
            cost: p.iter().map(|row| to_costs(row, params.min_cost)).collect(),
        })
    }

    /// The cost of `rule` applied at a node in row `depth`: the nodes at depth `depth + 1` as
    /// [`tracesynth_grammar`](tracesynth_grammar#depth) counts depth (the root in row 0).
    ///
    /// Rules outside the model's rows cost `f64::INFINITY`: they can never be chosen.
    pub fn cost(&self, rule: RuleId, depth: usize) -> f64 {
        let r = rule.0 as usize;
        match self {
            CostModel::Uniform { cost } => *cost,
            CostModel::Pcfg { cost } => cost.get(r).copied().unwrap_or(f64::INFINITY),
            CostModel::DepthPcfg { cost } => cost
                .get(depth.min(cost.len().saturating_sub(1)))
                .and_then(|row| row.get(r))
                .copied()
                .unwrap_or(f64::INFINITY),
        }
    }

    /// The cost of a whole program: the sum of `cost(rule, depth)` over its nodes.
    pub fn program_cost(&self, program: &Program) -> f64 {
        program
            .nodes_with_depth()
            .map(|(r, d)| self.cost(r, d))
            .sum()
    }
}

/// `max(-log2 p, min_cost)`; a probability of 0 costs infinity.
fn to_costs(p: &[f64], min_cost: f64) -> Vec<f64> {
    p.iter().map(|&p| (-p.log2()).max(min_cost)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 5.1 of the thesis (columns: WHILE, NotAtBottom, MoveDown, MoveRight, NotAtRight).
    fn table_5_1() -> RuleCounts {
        let a = vec![2.0, 0.0, 0.0, 0.0, 0.0];
        let b = vec![0.0, 1.0, 1.0, 1.0, 1.0];
        RuleCounts::from_rows(vec![a.clone(), b.clone(), a, b]).unwrap()
    }

    #[test]
    fn table_5_2_is_reproduced_within_a_thousandth() {
        // Table 5.2 as printed in the thesis.
        let expected = [
            [0.327, 0.168, 0.168, 0.168, 0.168],
            [0.218, 0.196, 0.196, 0.196, 0.196],
            [0.284, 0.179, 0.179, 0.179, 0.179],
            [0.182, 0.205, 0.205, 0.205, 0.205],
        ];
        let params = PriorParams {
            lambda: Some(1.0),
            ..PriorParams::thesis()
        };
        let p = table_5_1().probabilities(&params, None, 3).unwrap();
        for (d, row) in expected.iter().enumerate() {
            for (r, want) in row.iter().enumerate() {
                assert!(
                    (p[d][r] - want).abs() < 1e-3,
                    "depth {d} rule {r}: {} vs {want}",
                    p[d][r]
                );
            }
        }
    }

    #[test]
    fn without_smoothing_rows_are_laplace_normalised_counts() {
        let p = table_5_1()
            .probabilities(&PriorParams::thesis(), None, 5)
            .unwrap();
        assert_eq!(p.len(), 6);
        assert!((p[0][0] - 3.0 / 7.0).abs() < 1e-12);
        assert!((p[1][1] - 2.0 / 9.0).abs() < 1e-12);
        assert!(
            p[5].iter().all(|&x| (x - 0.2).abs() < 1e-12),
            "unseen depths are uniform"
        );
    }

    #[test]
    fn per_lhs_normalisation_sums_to_one_per_nonterminal() {
        let mut b = Grammar::builder("toy", "S");
        let s = b.nonterminal("S");
        let a = b.nonterminal("A");
        b.rule("pair", s, &[a, a]);
        b.rule("one", s, &[a]);
        b.rule("x", a, &[]);
        b.rule("y", a, &[]);
        b.rule("z", a, &[]);
        let g = b.build().unwrap();
        let counts = RuleCounts::from_rows(vec![
            vec![3.0, 1.0, 0.0, 0.0, 0.0],
            vec![0.0, 0.0, 4.0, 2.0, 1.0],
        ])
        .unwrap();
        let params = PriorParams {
            normalisation: Normalisation::PerLhs,
            ..PriorParams::thesis()
        };
        let p = counts.probabilities(&params, Some(&g), 1).unwrap();
        assert!((p[0][0] + p[0][1] - 1.0).abs() < 1e-12);
        assert!((p[1][2] + p[1][3] + p[1][4] - 1.0).abs() < 1e-12);
        assert!((p[1][2] - 5.0 / 10.0).abs() < 1e-12);
        assert!(counts.probabilities(&params, None, 1).is_err());
    }

    #[test]
    fn costs_are_minus_log2_with_a_floor_and_programs_sum_them() {
        let counts = RuleCounts::from_rows(vec![vec![6.0, 0.0], vec![0.0, 0.0]]).unwrap();
        let m = CostModel::depth_pcfg(&counts, &PriorParams::thesis(), None, 1).unwrap();
        assert!((m.cost(RuleId(0), 0) - (-(7.0f64 / 8.0).log2())).abs() < 1e-12);
        assert!((m.cost(RuleId(1), 0) - 3.0).abs() < 1e-12);
        assert!(
            (m.cost(RuleId(1), 9) - 1.0).abs() < 1e-12,
            "deeper depths use the last row"
        );
        let floor = PriorParams {
            alpha: 0.0,
            ..PriorParams::thesis()
        };
        let m = CostModel::depth_pcfg(&counts, &floor, None, 0).unwrap();
        assert_eq!(m.cost(RuleId(0), 0), 1e-3, "p = 1 costs the floor, not 0");
        assert_eq!(m.cost(RuleId(1), 0), f64::INFINITY);
        let p = Program::new(RuleId(0), vec![Program::leaf(RuleId(1))]);
        let u = CostModel::uniform();
        assert_eq!(u.program_cost(&p), 2.0);
    }

    #[test]
    fn flat_pcfg_sums_counts_over_depth() {
        let m = CostModel::pcfg(&table_5_1(), &PriorParams::thesis(), None).unwrap();
        // totals 4, 2, 2, 2, 2 (+1 each) over 17.
        assert!((m.cost(RuleId(0), 3) - (-(5.0f64 / 17.0).log2())).abs() < 1e-12);
        assert_eq!(m.cost(RuleId(7), 0), f64::INFINITY);
    }

    #[test]
    fn counts_come_from_programs_by_node_depth() {
        let mut c = RuleCounts::new(2);
        c.add_program(&Program::new(
            RuleId(0),
            vec![Program::leaf(RuleId(1)), Program::leaf(RuleId(1))],
        ));
        assert_eq!(c.rows(), &[vec![1.0, 0.0], vec![0.0, 2.0]]);
        assert_eq!(c.flat(), vec![1.0, 2.0]);
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert!(RuleCounts::from_rows(vec![vec![1.0], vec![1.0, 2.0]]).is_err());
        assert!(RuleCounts::from_rows(vec![vec![-1.0]]).is_err());
        assert!(RuleCounts::from_rows(vec![vec![f64::NAN]]).is_err());
        let bad = PriorParams {
            lambda: Some(-1.0),
            ..PriorParams::thesis()
        };
        assert!(table_5_1().probabilities(&bad, None, 3).is_err());
    }

    proptest::proptest! {
        #[test]
        fn rows_are_distributions_and_costs_respect_the_floor(
            rows in proptest::collection::vec(proptest::collection::vec(0.0f64..50.0, 6), 1..8),
            alpha in 0.01f64..3.0,
            lambda in proptest::option::of(0.0f64..4.0),
            max_depth in 0usize..10,
        ) {
            let counts = RuleCounts::from_rows(rows).unwrap();
            let params = PriorParams { alpha, lambda, ..PriorParams::thesis() };
            let p = counts.probabilities(&params, None, max_depth).unwrap();
            proptest::prop_assert_eq!(p.len(), max_depth + 1);
            for row in &p {
                proptest::prop_assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-9);
                proptest::prop_assert!(row.iter().all(|&x| x > 0.0));
            }
            let m = CostModel::depth_pcfg(&counts, &params, None, max_depth).unwrap();
            for d in 0..=max_depth + 2 {
                for r in 0..6 {
                    let c = m.cost(RuleId(r), d);
                    proptest::prop_assert!(c >= params.min_cost && c.is_finite());
                }
            }
        }

        #[test]
        fn kernel_smoothing_keeps_each_rules_share_of_a_constant_table(
            row in proptest::collection::vec(0.0f64..20.0, 4),
            depths in 1usize..6,
            lambda in 0.0f64..5.0,
        ) {
            // When every depth holds the same counts, smoothing across depth changes nothing.
            let counts = RuleCounts::from_rows(vec![row.clone(); depths]).unwrap();
            let plain = counts.probabilities(&PriorParams::thesis(), None, depths - 1).unwrap();
            let params = PriorParams { lambda: Some(lambda), ..PriorParams::thesis() };
            let smoothed = counts.probabilities(&params, None, depths - 1).unwrap();
            for (a, b) in plain.iter().flatten().zip(smoothed.iter().flatten()) {
                proptest::prop_assert!((a - b).abs() < 1e-9);
            }
        }
    }
}
