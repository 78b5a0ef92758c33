//! The beam's tests, one or more per point of the [module documentation](super).

use super::bank::{groups, Group, Shape};
use super::combine::proposal;
use super::*;
use crate::testing::{all, costed_grammar, one_nonterminal};
use proptest::prelude::*;
use std::collections::BTreeSet;

/// S = B; B = A | (A; B) | C; A = a | b; C = if(K, B) | while(K, B) | rep(N, B);
/// N = n1 | n2; K = k1 | k2 | not(K): the thesis grammar in small.
fn karel_like() -> Grammar {
    let mut g = Grammar::builder("small", "S");
    let [s, b, a, c, n, k] = ["S", "B", "A", "C", "N", "K"].map(|x| g.nonterminal(x));
    g.rule("S", s, &[b]);
    g.rule("B=A", b, &[a]);
    g.rule("B=(A;B)", b, &[a, b]);
    g.rule("B=C", b, &[c]);
    g.rule("a", a, &[]);
    g.rule("b", a, &[]);
    g.rule("if", c, &[k, b]);
    g.rule("while", c, &[k, b]);
    g.rule("rep", c, &[n, b]);
    g.rule("n1", n, &[]);
    g.rule("n2", n, &[]);
    g.rule("k1", k, &[]);
    g.rule("k2", k, &[]);
    g.rule("not", k, &[k]);
    g.build().unwrap()
}

fn runs_karel_like(nt: NonterminalId) -> bool {
    nt.0 < 4
}

/// Every program the beam yields, with its cost.
fn run(
    g: &Grammar,
    model: &CostModel,
    depth: usize,
    size: usize,
    beam: ShapeBeam,
    roots: &[usize],
) -> Vec<(Program, f64)> {
    let mut e = ShapeEnumerator::new(g, model, depth, size, beam, roots);
    let mut out = Vec::new();
    while let Some(cost) = e.next_candidate() {
        let p = e.program();
        assert_eq!(e.size(), p.size());
        let root = roots[e.lhs().0 as usize];
        let nodes: Vec<(RuleId, usize)> = e.nodes().map(|(r, d, _)| (r, d)).collect();
        let expected: Vec<(RuleId, usize)> =
            p.nodes_with_depth().map(|(r, d)| (r, d + root)).collect();
        assert_eq!(nodes, expected);
        out.push((p, cost));
        assert!(out.len() < 200_000, "runaway enumeration");
    }
    out
}

/// A beam that keeps `width` shapes a step and prunes none.
fn keeping(width: usize) -> ShapeBeam {
    ShapeBeam {
        width,
        ..unbounded()
    }
}

fn unbounded() -> ShapeBeam {
    ShapeBeam {
        width: usize::MAX,
        nodes_per_depth: None,
        max_shape_depth: usize::MAX,
        tie_seed: 0,
    }
}

/// Nodes on the longest root-to-leaf path of `p` (the thesis' depth).
fn levels(p: &Program) -> usize {
    1 + p.children.iter().map(levels).max().unwrap_or(0)
}

/// The cost of the nodes of `p` (its root at depth `at`) that have a choice: all above a
/// node with children at `max_depth`; asserts that the others are of one-rule groups.
fn chosen_cost(
    model: &CostModel,
    p: &Program,
    at: usize,
    max_depth: usize,
    single: &[bool],
) -> f64 {
    if !p.children.is_empty() && at >= max_depth {
        assert!(
            unchosen_alone(p, single),
            "{p:?} needs a choice past the limit"
        );
        return 0.0;
    }
    model.cost(p.rule, at - 1)
        + p.children
            .iter()
            .map(|c| chosen_cost(model, c, at + 1, max_depth, single))
            .sum::<f64>()
}

fn unchosen_alone(p: &Program, single: &[bool]) -> bool {
    single[p.rule.0 as usize] && p.children.iter().all(|c| unchosen_alone(c, single))
}

#[test]
fn point_1_shapes_group_rules_by_signature() {
    let g = karel_like();
    let names =
        |grp: &Group| -> Vec<&str> { grp.rules.iter().map(|&r| g.rule(r).name.as_str()).collect() };
    let found: Vec<Vec<&str>> = groups(&g).iter().map(names).collect();
    let expected: Vec<Vec<&str>> = vec![
        vec!["S"],
        vec!["B=A"],
        vec!["B=(A;B)"],
        vec!["B=C"],
        vec!["a", "b"],
        vec!["if", "while"],
        vec!["rep"],
        vec!["n1", "n2"],
        vec!["k1", "k2"],
        vec!["not"],
    ];
    assert_eq!(found, expected);
    // The root depths: statement types lifted under an implicit start, the others at 1.
    assert_eq!(root_depths(&g, runs_karel_like), vec![1, 2, 3, 3, 1, 1]);
}

/// The (group, children) keys a combine step should rank: every tuple of bank shapes of
/// the child types with a new one, within the pruning limits, by brute force.
fn admissible(e: &ShapeEnumerator, fresh: &[bool]) -> BTreeSet<(usize, Vec<u32>)> {
    let mut out = BTreeSet::new();
    for (gi, grp) in e.bank.groups.iter().enumerate() {
        if grp.children.is_empty() {
            continue;
        }
        let mut tuples: Vec<Vec<u32>> = vec![Vec::new()];
        for kind in &grp.children {
            tuples = tuples
                .into_iter()
                .flat_map(|t| {
                    e.bank.by_type[kind.0 as usize].iter().map(move |&s| {
                        let mut t = t.clone();
                        t.push(s);
                        t
                    })
                })
                .collect();
        }
        for t in tuples {
            let shapes: Vec<&Shape> = t.iter().map(|&c| &e.bank.shapes[c as usize]).collect();
            let nodes = 1 + shapes.iter().map(|s| s.nodes).sum::<usize>();
            let depth = 1 + shapes.iter().map(|s| s.depth).max().unwrap_or(0);
            let fine = nodes <= e.max_size
                && nodes <= 2 * depth
                && depth <= e.beam.max_shape_depth
                && t.iter().any(|&c| fresh[c as usize]);
            if fine {
                out.insert((gi, t));
            }
        }
    }
    out
}

#[test]
fn points_2_and_3_a_step_ranks_every_admissible_tuple_with_a_new_child() {
    let g = karel_like();
    let beam = ShapeBeam {
        nodes_per_depth: Some(2),
        max_shape_depth: 5,
        ..unbounded()
    };
    let roots = root_depths(&g, runs_karel_like);
    let mut e = ShapeEnumerator::new(&g, &CostModel::uniform(), 8, 7, beam, &roots);
    let mut steps = 0;
    loop {
        let before = e.bank.shapes.len();
        let expected = admissible(&e, &e.bank.fresh.clone());
        let kept = e.combine();
        let added: BTreeSet<(usize, Vec<u32>)> = e.bank.shapes[before..]
            .iter()
            .map(|s| (s.group, s.children.clone()))
            .collect();
        assert_eq!(added, expected, "step {steps}");
        assert_eq!(kept, !expected.is_empty());
        steps += 1;
        if !kept {
            break;
        }
    }
    assert!(steps >= 4, "the small grammar takes several steps: {steps}");
}

#[test]
fn point_4_a_step_keeps_the_width_best_by_the_bound_at_each_types_root_depth() {
    let g = karel_like();
    let roots = root_depths(&g, runs_karel_like);
    // Rows are depths 1, 2, 3, 4+: `if` is dear at depth 3 (where ControlFlow shapes have
    // their root) and cheap below; `B=(A;B)` is cheap at depth 2 (Block's root).
    let mut rows = vec![vec![1.0; g.len()]; 4];
    rows[2][6] = 9.0; // if at depth 3
    rows[2][7] = 9.0; // while at depth 3
    rows[1][2] = 0.25; // B=(A;B) at depth 2
    let model = CostModel::DepthPcfg { cost: rows };
    let beam = ShapeBeam {
        width: 3,
        ..ShapeBeam::thesis()
    };
    let mut e = ShapeEnumerator::new(&g, &model, 8, 12, beam, &roots);
    for _ in 0..4 {
        let fresh = e.bank.fresh.clone();
        let mut ranked: Vec<(f64, usize, Vec<u32>)> = admissible(&e, &fresh)
            .into_iter()
            .map(|(gi, t)| {
                let shape = proposal(&e.bank, e.beam.tie_seed, gi, &t);
                let tree = Program::new(e.bank.groups[gi].rules[0], Vec::new());
                let _ = tree;
                (shape.bound, gi, t)
            })
            .collect();
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
        let before = e.bank.shapes.len();
        assert!(e.combine());
        let kept: Vec<f64> = e.bank.shapes[before..]
            .iter()
            .map(|s| {
                let root = roots[e.bank.groups[s.group].lhs.0 as usize];
                e.bank.bound_at(s, root)
            })
            .collect();
        // Kept worst first; the kept bounds are the `width` smallest.
        let mut want: Vec<f64> = ranked.iter().take(3).map(|r| r.0).collect();
        want.reverse();
        assert_eq!(kept, want);
    }
    // A bound is the cheapest program of the shape with its root at its type's depth.
    for s in 0..e.bank.shapes.len() {
        let shape = &e.bank.shapes[s];
        let root = roots[e.bank.groups[shape.group].lhs.0 as usize];
        let cheapest = cheapest_program(&e, &model, s as u32, root);
        assert!((e.bank.bound_at(shape, root) - cheapest).abs() < 1e-12);
    }
}

/// The least cost of a concrete program of shape `s` rooted at `depth`, by brute force.
fn cheapest_program(e: &ShapeEnumerator, model: &CostModel, s: u32, depth: usize) -> f64 {
    let shape = &e.bank.shapes[s as usize];
    let own = e.bank.groups[shape.group]
        .rules
        .iter()
        .map(|&r| model.cost(r, depth - 1))
        .fold(f64::INFINITY, f64::min);
    own + shape
        .children
        .iter()
        .map(|&c| cheapest_program(e, model, c, depth + 1))
        .sum::<f64>()
}

#[test]
fn point_4_ties_go_to_the_earlier_group_then_follow_the_seed() {
    let g = karel_like();
    let roots = root_depths(&g, runs_karel_like);
    for seed in 0..4 {
        let beam = ShapeBeam {
            width: 3,
            tie_seed: seed,
            ..ShapeBeam::thesis()
        };
        let mut e = ShapeEnumerator::new(&g, &CostModel::uniform(), 8, 12, beam, &roots);
        for step in 0..4 {
            let fresh = e.bank.fresh.clone();
            let mut offered: Vec<(f64, usize)> = admissible(&e, &fresh)
                .into_iter()
                .map(|(gi, t)| (proposal(&e.bank, e.beam.tie_seed, gi, &t).bound, gi))
                .collect();
            offered.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let before = e.bank.shapes.len();
            e.combine();
            let mut kept: Vec<(f64, usize)> = e.bank.shapes[before..]
                .iter()
                .map(|s| {
                    (
                        e.bank
                            .bound_at(s, roots[e.bank.groups[s.group].lhs.0 as usize]),
                        s.group,
                    )
                })
                .collect();
            kept.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            assert_eq!(kept, offered[..kept.len()], "seed {seed}, step {step}");
        }
    }
    // E = x | y | u(E) | p(E, E) with one shape per step and a dear u: after P =
    // p({x,y}, {x,y}), p({x,y}, P) and p(P, {x,y}) tie in bound and group, and the seed
    // picks one.
    let g = unary_binary();
    let third = |seed: u64| {
        let beam = ShapeBeam {
            tie_seed: seed,
            ..keeping(1)
        };
        let model = CostModel::Pcfg {
            cost: vec![1.0, 1.0, 5.0, 0.5],
        };
        let mut e = ShapeEnumerator::new(&g, &model, 9, 12, beam, &[1]);
        e.combine();
        e.combine();
        e.bank.shapes.last().map(|s| s.key)
    };
    assert_eq!(third(4), third(4), "one seed, one order");
    let distinct: BTreeSet<Option<u64>> = (0..8).map(third).collect();
    assert!(distinct.len() >= 2, "ties within a group follow the seed");
}

/// E = x | y | u(E) | p(E, E).
fn unary_binary() -> Grammar {
    one_nonterminal("E", &[("x", 0), ("y", 0), ("u", 1), ("p", 2)])
}

#[test]
fn point_5_programs_merge_by_cost_worst_shape_first_each_column_major() {
    let g = unary_binary();
    let model = CostModel::Pcfg {
        cost: vec![1.0, 2.0, 1.0, 1.0],
    };
    let beam = keeping(2);
    let found: Vec<(String, f64)> = run(&g, &model, 2, 3, beam, &[1])
        .into_iter()
        .map(|(p, c)| (p.display(&g).to_string(), c))
        .collect();
    // u({x,y}) has bound 2, p({x,y}, {x,y}) bound 3: p is emptied from the heap first, so
    // at cost 3 its program comes before u(y); p's cells vary the first child fastest.
    let expected = [
        ("x", 1.0),
        ("y", 2.0),
        ("u(x)", 2.0),
        ("p(x, x)", 3.0),
        ("u(y)", 3.0),
        ("p(y, x)", 4.0),
        ("p(x, y)", 4.0),
        ("p(y, y)", 5.0),
    ];
    let expected: Vec<(String, f64)> = expected.iter().map(|&(p, c)| (p.to_string(), c)).collect();
    assert_eq!(found, expected);
}

#[test]
fn point_5_a_program_within_the_tolerance_of_two_levels_is_listed_at_both() {
    let g = unary_binary();
    // p(y, x) and p(x, y) cost 0.3 + 0.2 + 0.1 summed in two orders: two float levels
    // 1e-16 apart, each listing both programs, as HerbSearch's `indices_at_cost` does.
    let model = CostModel::Pcfg {
        cost: vec![0.1, 0.2, 10.0, 0.3],
    };
    assert_ne!(0.3 + 0.2 + 0.1, 0.3 + 0.1 + 0.2);
    let beam = keeping(1);
    let found: Vec<String> = run(&g, &model, 2, 3, beam, &[1])
        .into_iter()
        .map(|(p, _)| p.display(&g).to_string())
        .collect();
    assert_eq!(
        found,
        ["x", "y", "p(x, x)", "p(y, x)", "p(x, y)", "p(y, x)", "p(x, y)", "p(y, y)"]
    );
}

#[test]
fn point_5_a_node_with_children_at_max_depth_yields_no_program() {
    let g = unary_binary();
    let depths = |max_depth: usize, root: usize| -> BTreeSet<usize> {
        run(
            &g,
            &CostModel::uniform(),
            max_depth,
            5,
            unbounded(),
            &[root],
        )
        .iter()
        .map(|(p, _)| levels(p))
        .collect()
    };
    // Depth counts nodes on the longest path, so a root at depth 1 allows max_depth levels.
    assert_eq!(depths(3, 1), BTreeSet::from([1, 2, 3]));
    assert_eq!(depths(3, 2), BTreeSet::from([1, 2]));
    assert_eq!(depths(1, 1), BTreeSet::from([1]));
}

#[test]
fn point_6_a_step_that_keeps_nothing_ends_the_enumeration() {
    let g = unary_binary();
    let beam = keeping(1);
    // After x, y and the best one-step shape u({x,y}), every two-step shape has 3 nodes
    // or more; with at most 2 nodes the next step keeps nothing.
    let mut e = ShapeEnumerator::new(&g, &CostModel::uniform(), 9, 2, beam, &[1]);
    let mut n = 0;
    while e.next_candidate().is_some() {
        n += 1;
    }
    assert_eq!(n, 2 + 2);
    assert!(e.next_candidate().is_none(), "it stays ended");
}

#[test]
fn new_costs_reach_later_steps_not_waiting_programs() {
    let g = unary_binary();
    let beam = keeping(1);
    let old = CostModel::uniform();
    let new = CostModel::Pcfg {
        cost: vec![0.5, 0.5, 3.0, 0.25],
    };
    let mut e = ShapeEnumerator::new(&g, &old, 4, 9, beam, &[1]);
    assert_eq!(e.next_candidate(), Some(1.0));
    e.set_costs(&new);
    assert_eq!(e.next_candidate(), Some(1.0), "y was costed when x was");
    // The next step ranks under the new costs: p (0.25 + 0.5 + 0.5) beats u (3.5).
    let cost = e.next_candidate().unwrap();
    assert_eq!(e.program().display(&g).to_string(), "p(x, x)");
    assert!((cost - 1.25).abs() < 1e-12);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// An unbounded beam yields every program of every nonterminal within the limits, each
    /// once, at its cost with its root at depth 1, and no other program but those whose
    /// nodes past the depth limit are all of one-rule groups (they need no choice); a
    /// bounded one yields a subset, each once.
    #[test]
    fn the_beam_yields_programs_once_at_their_cost(
        // Eighths add up exactly, so that no two cost levels fall within 1e-6 (which
        // would list a program at both: see the test of that).
        costed in costed_grammar(|x| (x * 8.0).round() / 8.0 + 0.125),
        depth in 1usize..5,
        max_size in 1usize..12,
        width in 1usize..4,
        tie_seed in any::<u64>(),
    ) {
        let Some((g, model)) = costed else { return Ok(()) };
        let roots = vec![1; g.nonterminals().len()];
        let mut expected = BTreeSet::new();
        for nt in 0..g.nonterminals().len() {
            for p in all(&g, NonterminalId(nt as u16), depth) {
                if p.size() <= max_size {
                    expected.insert(format!("{p:?}"));
                }
            }
        }
        prop_assume!(expected.len() <= 3000);
        let single: Vec<bool> = {
            let mut one = vec![false; g.len()];
            for grp in groups(&g) {
                for &r in &grp.rules {
                    one[r.0 as usize] = grp.rules.len() == 1;
                }
            }
            one
        };
        let found = run(&g, &model, depth, max_size, unbounded(), &roots);
        let names: Vec<String> = found.iter().map(|(p, _)| format!("{p:?}")).collect();
        let distinct: BTreeSet<String> = names.iter().cloned().collect();
        prop_assert_eq!(distinct.len(), names.len(), "a program came twice");
        prop_assert!(expected.is_subset(&distinct));
        for (p, c) in &found {
            prop_assert!((chosen_cost(&model, p, 1, depth, &single) - c).abs() < 1e-9);
            let name = format!("{p:?}");
            prop_assert!(expected.contains(&name) || levels(p) > depth, "{}", name);
        }
        let narrow = ShapeBeam { width, tie_seed, ..ShapeBeam::thesis() };
        let some = run(&g, &model, depth, max_size, narrow, &roots);
        let names: Vec<String> = some.iter().map(|(p, _)| format!("{p:?}")).collect();
        let kept: BTreeSet<String> = names.iter().cloned().collect();
        prop_assert_eq!(kept.len(), names.len(), "a program came twice");
        prop_assert!(kept.is_subset(&distinct));
        for (p, _) in &some {
            prop_assert!(p.size() <= 2 * levels(p), "{:?} is too crowded", p);
        }
    }
}
