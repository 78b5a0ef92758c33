//! Test support shared by the enumerators' property tests.

use crate::cost::CostModel;
use proptest::prelude::*;
use tracesynth_grammar::{Grammar, NonterminalId, Program};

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

/// A random grammar: (arity, child nonterminals) per rule, per nonterminal.
pub(crate) fn grammar() -> impl Strategy<Value = Option<Grammar>> {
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
pub(crate) fn costs(rules: usize, depth_aware: bool, seed: Vec<f64>) -> CostModel {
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
