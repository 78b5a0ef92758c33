//! The enumerator's tests: its order against brute force, with and without a hook that
//! leaves programs out, and depth-aware costs.

use super::*;
use crate::testing::{all, costed_grammar, one_nonterminal};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// The enumeration equals brute-force enumeration sorted by cost, with and without depth,
    /// and with a hook that leaves programs out (`picky`), the programs every subtree of which
    /// the hook keeps: nothing behind a left-out program is lost, and a child stream asked for
    /// less than it used to be (it waits under a lower bound) still gives every program.
    #[test]
    fn order_matches_brute_force(
        costed in costed_grammar(|x| x),
        height in 1usize..5,
        max_size in 1usize..20,
        picky in any::<bool>(),
    ) {
        let Some((g, model)) = costed else { return Ok(()) };
        let mut expected: Vec<(f64, Program)> = all(&g, g.start(), height)
            .into_iter()
            .filter(|p| p.size() <= max_size && (!picky || picked_throughout(p, 0)))
            .map(|p| (model.program_cost(&p), p))
            .collect();
        prop_assume!(expected.len() <= 3000);
        expected.sort_by(|a, b| a.0.total_cmp(&b.0));
        let found: Vec<(Program, f64)> = if picky {
            Enumerator::with_admit(&g, &model, height, max_size, Picky::new(&g, height)).collect()
        } else {
            Enumerator::new(&g, &model, height, max_size).collect()
        };
        prop_assert_eq!(found.len(), expected.len());
        for (i, ((p, c), (e, _))) in found.iter().zip(&expected).enumerate() {
            prop_assert!((c - e).abs() < 1e-9, "position {}: cost {} vs {}", i, c, e);
            prop_assert!((model.program_cost(p) - c).abs() < 1e-9);
            prop_assert!(p.depth() <= height && p.size() <= max_size);
            g.check(p).unwrap();
        }
        let mut a: Vec<String> = found.iter().map(|(p, _)| format!("{p:?}")).collect();
        let mut b: Vec<String> = expected.iter().map(|(_, p)| format!("{p:?}")).collect();
        a.sort();
        b.sort();
        prop_assert_eq!(a, b, "the same programs, each once");
    }
}

/// Admits a program unless a hash of its tree and offset is 0 mod 3 (so by what it is,
/// not by when it comes), keeping each stream's admitted trees to know its children.
struct Picky {
    /// Each rule's child nonterminals.
    children: Vec<Vec<usize>>,
    /// `trees[offset][nonterminal]`: the admitted trees, in order.
    trees: Vec<Vec<Vec<Program>>>,
}

impl Picky {
    fn new(g: &Grammar, height: usize) -> Picky {
        let children = (g.rules().iter())
            .map(|r| r.children.iter().map(|n| n.0 as usize).collect())
            .collect();
        let streams = vec![Vec::new(); g.nonterminals().len()];
        Picky {
            children,
            trees: vec![streams; height + 1],
        }
    }
}

fn picks(program: &Program, offset: usize) -> bool {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    std::hash::Hash::hash(&(format!("{program:?}"), offset), &mut h);
    !std::hash::Hasher::finish(&h).is_multiple_of(3)
}

impl Admit for Picky {
    fn admit(&mut self, lhs: NonterminalId, offset: usize, rule: RuleId, kids: &[u32]) -> bool {
        let nts = &self.children[rule.0 as usize];
        let children = (nts.iter().zip(kids))
            .map(|(&nt, &i)| self.trees[offset + 1][nt][i as usize].clone())
            .collect();
        let program = Program::new(rule, children);
        let kept = picks(&program, offset);
        if kept {
            self.trees[offset][lhs.0 as usize].push(program);
        }
        kept
    }
}

/// Whether every subtree of `program`, rooted at depth offset `offset`, is picked.
fn picked_throughout(program: &Program, offset: usize) -> bool {
    picks(program, offset)
        && program
            .children
            .iter()
            .all(|c| picked_throughout(c, offset + 1))
}

#[test]
fn uniform_costs_enumerate_by_size() {
    let g = one_nonterminal("E", &[("x", 0), ("y", 0), ("neg", 1), ("+", 2)]);
    let costs = CostModel::uniform();
    let sizes: Vec<usize> = Enumerator::new(&g, &costs, 4, 7)
        .map(|(p, _)| p.size())
        .collect();
    assert!(sizes.windows(2).all(|w| w[0] <= w[1]));
    assert_eq!(&sizes[..2], &[1, 1]);
}

#[test]
fn depth_aware_costs_reorder_programs() {
    // S = a | f(S); f is cheap at the root and dear below, so f(a) comes before f(f(a))
    // even though a at depth 2 is cheap.
    let g = one_nonterminal("S", &[("a", 0), ("f", 1)]);
    let costs = CostModel::DepthPcfg {
        cost: vec![vec![5.0, 0.5], vec![1.0, 3.0], vec![0.1, 3.0]],
    };
    let found: Vec<(String, f64)> = Enumerator::new(&g, &costs, 3, 10)
        .map(|(p, c)| (p.display(&g).to_string(), c))
        .collect();
    assert_eq!(
        found,
        vec![
            ("f(a)".to_string(), 1.5),
            ("f(f(a))".to_string(), 3.6),
            ("a".to_string(), 5.0)
        ]
    );
}
