//! Cost-ordered enumeration with depth-aware costs charged exactly.
//!
//! A rule's cost depends on the depth of its node in the *whole* program, so a subprogram
//! costs differently as a root, as a child, as a grandchild. The bank therefore keeps one
//! stream per (nonterminal, root offset): stream `(N, o)` holds the programs rooted at `N`
//! in nondecreasing order of their cost when their root sits at depth `o`,
//! `cost_o(p) = cost(rule(p), o) + sum of cost_{o+1}(child)`. A stream is built bottom-up
//! from the streams at offset `o + 1` and only as far as asked (the lazy k-best merge of
//! Huang and Chiang, 2005): each rule keeps a frontier of child-index combinations, and
//! taking a combination offers its successors (one child index advanced). Only positions at
//! or after the last nonzero index are advanced, so every combination has exactly one
//! predecessor and is offered once, without a set of those seen. Candidates for the
//! whole program are the stream `(Start, 0)`, so they come out in exactly nondecreasing
//! float cost, with no discretisation into cost levels.
//!
//! Heights bound the streams: a program of height at most `max_height` (a single node has
//! height 1) has, at offset `o`, subtrees of height at most `max_height - o`, so every stream
//! is finite. Programs with more than `max_size` nodes are skipped, but their successors are
//! still offered, so nothing smaller behind them is lost. Ties are broken by rule id and
//! then child indices, so the order is deterministic.
//!
//! ```
//! use tracesynth_engine::{CostModel, Enumerator};
//! use tracesynth_grammar::Grammar;
//! // E = x | (E + E)
//! let mut g = Grammar::builder("toy", "E");
//! let e = g.nonterminal("E");
//! g.rule("x", e, &[]);
//! g.rule("+", e, &[e, e]);
//! let g = g.build().unwrap();
//! let costs = CostModel::uniform();
//! let found: Vec<(String, f64)> = Enumerator::new(&g, &costs, 3, 100)
//!     .map(|(p, c)| (p.display(&g).to_string(), c))
//!     .collect();
//! assert_eq!(found[0], ("x".to_string(), 1.0));
//! assert_eq!(found[1], ("+(x, x)".to_string(), 3.0));
//! assert_eq!(found.len(), 1 + 1 + 2 + 1); // x, x+x, x+(x+x), (x+x)+x, (x+x)+(x+x)
//! ```

use crate::cost::CostModel;
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use tracesynth_grammar::{Grammar, NonterminalId, Program, RuleId};

/// One program of a stream: a rule over items of the child streams one offset deeper.
#[derive(Clone, Debug)]
struct Item {
    rule: RuleId,
    children: Vec<u32>,
    cost: f64,
    size: usize,
}

/// A combination waiting in a stream's frontier.
#[derive(Clone, Debug)]
struct Candidate {
    cost: f64,
    rule: RuleId,
    children: Vec<u32>,
}

impl PartialEq for Candidate {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Candidate {}

impl PartialOrd for Candidate {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Candidate {
    /// Reversed, so that `BinaryHeap` pops the cheapest first (then lowest rule, indices).
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .cost
            .total_cmp(&self.cost)
            .then_with(|| other.rule.cmp(&self.rule))
            .then_with(|| other.children.cmp(&self.children))
    }
}

/// The programs rooted at one nonterminal, at one root offset, in cost order.
#[derive(Debug, Default)]
struct Stream {
    started: bool,
    items: Vec<Item>,
    frontier: BinaryHeap<Candidate>,
}

/// Enumerates the programs of a grammar in nondecreasing cost under a [`CostModel`].
///
/// An iterator of `(program, cost)`; see the [module documentation](self) for how depth-aware
/// costs are charged exactly.
#[derive(Debug)]
pub struct Enumerator<'a> {
    grammar: &'a Grammar,
    costs: CostModel,
    max_height: usize,
    max_size: usize,
    /// `streams[offset][nonterminal]`.
    streams: Vec<Vec<Stream>>,
    next_root: usize,
}

impl<'a> Enumerator<'a> {
    /// Enumerates programs from the start symbol of height at most `max_height` and at most
    /// `max_size` nodes, under (a copy of) `costs`.
    pub fn new(
        grammar: &'a Grammar,
        costs: &CostModel,
        max_height: usize,
        max_size: usize,
    ) -> Enumerator<'a> {
        let streams = (0..max_height)
            .map(|_| {
                (0..grammar.nonterminals().len())
                    .map(|_| Stream::default())
                    .collect()
            })
            .collect();
        Enumerator {
            grammar,
            costs: costs.clone(),
            max_height,
            max_size,
            streams,
            next_root: 0,
        }
    }

    /// The cost of item `index` of stream `(lhs, offset)`, producing it if needed; `None` past
    /// the end.
    fn item(&mut self, lhs: NonterminalId, offset: usize, index: usize) -> Option<f64> {
        if offset >= self.max_height {
            return None;
        }
        while self.streams[offset][lhs.0 as usize].items.len() <= index {
            if !self.produce(lhs, offset) {
                return None;
            }
        }
        let item = &self.streams[offset][lhs.0 as usize].items[index];
        Some(item.cost)
    }

    /// Moves the cheapest admissible candidate of a stream into its items; `false` when the
    /// stream is exhausted.
    fn produce(&mut self, lhs: NonterminalId, offset: usize) -> bool {
        if !self.streams[offset][lhs.0 as usize].started {
            self.streams[offset][lhs.0 as usize].started = true;
            for &rule in self.grammar.rules_for(lhs) {
                let arity = self.grammar.rule(rule).children.len();
                self.offer(lhs, offset, rule, vec![0; arity]);
            }
        }
        loop {
            let Some(best) = self.streams[offset][lhs.0 as usize].frontier.pop() else {
                return false;
            };
            let last_nonzero = best.children.iter().rposition(|&i| i > 0).unwrap_or(0);
            for j in last_nonzero..best.children.len() {
                let mut next = best.children.clone();
                next[j] += 1;
                self.offer(lhs, offset, best.rule, next);
            }
            let size = 1 + self.child_sizes(best.rule, offset, &best.children);
            if size <= self.max_size {
                self.streams[offset][lhs.0 as usize].items.push(Item {
                    rule: best.rule,
                    children: best.children,
                    cost: best.cost,
                    size,
                });
                return true;
            }
        }
    }

    fn child_sizes(&self, rule: RuleId, offset: usize, children: &[u32]) -> usize {
        let rhs = &self.grammar.rule(rule).children;
        rhs.iter()
            .zip(children)
            .map(|(nt, &i)| self.streams[offset + 1][nt.0 as usize].items[i as usize].size)
            .sum()
    }

    /// Puts `rule` over child items `children` into the frontier if all children exist.
    fn offer(&mut self, lhs: NonterminalId, offset: usize, rule: RuleId, children: Vec<u32>) {
        let grammar = self.grammar;
        let mut cost = self.costs.cost(rule, offset);
        for (nt, &i) in grammar.rule(rule).children.iter().zip(&children) {
            match self.item(*nt, offset + 1, i as usize) {
                Some(c) => cost += c,
                None => return,
            }
        }
        if cost.is_finite() {
            self.streams[offset][lhs.0 as usize]
                .frontier
                .push(Candidate {
                    cost,
                    rule,
                    children,
                });
        }
    }

    /// The program tree of item `index` of stream `(lhs, offset)`.
    fn tree(&self, lhs: NonterminalId, offset: usize, index: usize) -> Program {
        let item = &self.streams[offset][lhs.0 as usize].items[index];
        let rhs = &self.grammar.rule(item.rule).children;
        let children = rhs
            .iter()
            .zip(&item.children)
            .map(|(nt, &i)| self.tree(*nt, offset + 1, i as usize))
            .collect();
        Program::new(item.rule, children)
    }
}

impl Iterator for Enumerator<'_> {
    type Item = (Program, f64);

    fn next(&mut self) -> Option<(Program, f64)> {
        let start = self.grammar.start();
        let cost = self.item(start, 0, self.next_root)?;
        let program = self.tree(start, 0, self.next_root);
        self.next_root += 1;
        Some((program, cost))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Every program of height at most `h` rooted at `lhs`, by brute force.
    fn all(g: &Grammar, lhs: NonterminalId, h: usize) -> Vec<Program> {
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

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        /// The enumeration equals brute-force enumeration sorted by cost, with and without depth.
        #[test]
        fn order_matches_brute_force(
            g in grammar(),
            depth_aware in any::<bool>(),
            seed in proptest::collection::vec(0.05f64..4.0, 1..40),
            height in 1usize..5,
            max_size in 1usize..20,
        ) {
            let Some(g) = g else { return Ok(()) };
            let model = costs(g.len(), depth_aware, seed);
            let mut expected: Vec<(f64, Program)> = all(&g, g.start(), height)
                .into_iter()
                .filter(|p| p.size() <= max_size)
                .map(|p| (model.program_cost(&p), p))
                .collect();
            prop_assume!(expected.len() <= 3000);
            expected.sort_by(|a, b| a.0.total_cmp(&b.0));
            let found: Vec<(Program, f64)> = Enumerator::new(&g, &model, height, max_size).collect();
            prop_assert_eq!(found.len(), expected.len());
            for (i, ((p, c), (e, _))) in found.iter().zip(&expected).enumerate() {
                prop_assert!((c - e).abs() < 1e-9, "position {}: cost {} vs {}", i, c, e);
                prop_assert!((model.program_cost(p) - c).abs() < 1e-9);
                prop_assert!(p.height() <= height && p.size() <= max_size);
                g.check(p).unwrap();
            }
            let mut a: Vec<String> = found.iter().map(|(p, _)| format!("{p:?}")).collect();
            let mut b: Vec<String> = expected.iter().map(|(_, p)| format!("{p:?}")).collect();
            a.sort();
            b.sort();
            prop_assert_eq!(a, b, "the same programs, each once");
        }
    }

    #[test]
    fn uniform_costs_enumerate_by_size() {
        let mut b = Grammar::builder("toy", "E");
        let e = b.nonterminal("E");
        b.rule("x", e, &[]);
        b.rule("y", e, &[]);
        b.rule("neg", e, &[e]);
        b.rule("+", e, &[e, e]);
        let g = b.build().unwrap();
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
        let mut b = Grammar::builder("toy", "S");
        let s = b.nonterminal("S");
        b.rule("a", s, &[]);
        b.rule("f", s, &[s]);
        let g = b.build().unwrap();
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
}
