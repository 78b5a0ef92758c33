//! Test support shared by the engine's tests: small grammars, a small domain, and the random
//! grammars and costs of the enumerators' property tests.

use crate::cost::CostModel;
use crate::domain::Domain;
use proptest::prelude::*;
use std::cell::Cell;
use tracesynth_grammar::{Grammar, NonterminalId, Program, RuleId};

/// A grammar of one nonterminal `name`, its rules given as (name, arity).
pub(crate) fn one_nonterminal(name: &str, rules: &[(&str, usize)]) -> Grammar {
    let mut b = Grammar::builder(name, name);
    let n = b.nonterminal(name);
    for &(rule, arity) in rules {
        b.rule(rule, n, &vec![n; arity]);
    }
    b.build().unwrap()
}

/// `C = inc | dbl | seq(C, C)` on integers, compiled to op lists (a sequence's ops are its
/// parts' ops), optionally under a start rule `S = C` that prints as its child
/// ([`wrapped_grammar`]); it observes nothing, so only whole candidates are compared, and it
/// counts its runs.
pub(crate) struct Counter {
    grammar: Grammar,
    wrapped: bool,
    pub(crate) runs: Cell<u64>,
}

impl Counter {
    /// Programs of `C`.
    pub(crate) fn new() -> Counter {
        let grammar = one_nonterminal("C", &[("inc", 0), ("dbl", 0), ("seq", 2)]);
        Counter {
            grammar,
            wrapped: false,
            runs: Cell::new(0),
        }
    }

    /// Programs of `S = C`.
    pub(crate) fn wrapped() -> Counter {
        Counter {
            grammar: wrapped_grammar(),
            wrapped: true,
            runs: Cell::new(0),
        }
    }
}

impl Domain for Counter {
    type State = i64;
    type Part = (usize, usize);
    type Arena = Vec<u16>;
    fn grammar(&self) -> &Grammar {
        &self.grammar
    }
    fn compose(
        &self,
        ops: &mut Vec<u16>,
        rule: RuleId,
        kids: &[(usize, usize)],
    ) -> Option<(usize, usize)> {
        let start = ops.len();
        match kids {
            // The op of a leaf is its rule among `inc` and `dbl`.
            [] => ops.push(rule.0.saturating_sub(u16::from(self.wrapped))),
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
        self.runs.set(self.runs.get() + 1);
        let mut x = *input;
        for &op in &ops[a..b] {
            x = if op == 0 { x + 1 } else { x * 2 };
            step(&x);
        }
        true
    }
    fn runs(&self, _: NonterminalId) -> bool {
        true
    }
    fn prints_as_child(&self, rule: RuleId) -> bool {
        self.wrapped && rule.0 == 0
    }
}

/// `S = C`, `C = inc | dbl | seq(C, C)`: a start rule that only wraps one nonterminal.
pub(crate) fn wrapped_grammar() -> Grammar {
    let mut b = Grammar::builder("wrapped", "S");
    let (s, c) = (b.nonterminal("S"), b.nonterminal("C"));
    b.rule("S", s, &[c]);
    b.rule("inc", c, &[]);
    b.rule("dbl", c, &[]);
    b.rule("seq", c, &[c, c]);
    b.build().unwrap()
}

/// Every program of depth at most `h` rooted at `lhs`, by brute force.
pub(crate) fn all(g: &Grammar, lhs: NonterminalId, h: usize) -> Vec<Program> {
    if h == 0 {
        return Vec::new();
    }
    let mut out = Vec::new();
    for &rule in g.rules_for(lhs) {
        let mut partial = vec![Vec::new()];
        for &child in &g.rule(rule).children {
            let options = all(g, child, h - 1);
            partial = partial
                .iter()
                .flat_map(|prefix| {
                    options.iter().map(move |o| {
                        let mut p = prefix.clone();
                        p.push(o.clone());
                        p
                    })
                })
                .collect();
        }
        out.extend(
            partial
                .into_iter()
                .map(|children| Program::new(rule, children)),
        );
    }
    out
}

/// A random grammar ([`grammar`]; `None` when it does not build) under random costs, flat or
/// with depth rows ([`costs`]), each drawn from `0.05..4.0` and passed through `exact` (the
/// identity, or a rounding that keeps cost levels apart).
pub(crate) fn costed_grammar(
    exact: fn(f64) -> f64,
) -> impl Strategy<Value = Option<(Grammar, CostModel)>> {
    let seed = proptest::collection::vec(0.05f64..4.0, 1..40);
    (grammar(), any::<bool>(), seed).prop_map(move |(g, depth_aware, seed)| {
        let g = g?;
        let model = costs(g.len(), depth_aware, seed.into_iter().map(exact).collect());
        Some((g, model))
    })
}

/// A random grammar: (arity, child nonterminals) per rule, per nonterminal.
fn grammar() -> impl Strategy<Value = Option<Grammar>> {
    let rule = (0usize..3).prop_flat_map(|arity| proptest::collection::vec(0u16..3, arity));
    let nt = proptest::collection::vec(rule, 1..4);
    proptest::collection::vec(nt, 1..4).prop_map(|nts| {
        let mut b = Grammar::builder("random", "N0");
        let ids: Vec<_> = (0..nts.len())
            .map(|i| b.nonterminal(&format!("N{i}")))
            .collect();
        for (i, rules) in nts.iter().enumerate() {
            for (j, children) in rules.iter().enumerate() {
                let kids: Vec<_> = children
                    .iter()
                    .map(|&c| ids[c as usize % ids.len()])
                    .collect();
                b.rule(&format!("r{i}_{j}"), ids[i], &kids);
            }
        }
        b.build().ok()
    })
}

/// A cost model cycling through `seed`, flat or with 5 depth rows.
fn costs(rules: usize, depth_aware: bool, seed: Vec<f64>) -> CostModel {
    let at = |i: usize| seed[i % seed.len()];
    if depth_aware {
        CostModel::DepthPcfg {
            cost: (0..5)
                .map(|d| (0..rules).map(|r| at(d * rules + r)).collect())
                .collect(),
        }
    } else {
        CostModel::Pcfg {
            cost: (0..rules).map(at).collect(),
        }
    }
}
