//! The thesis' beam: bottom-up enumeration over program *shapes*, keeping the best few new
//! shapes at each combine step.
//!
//! This reproduces the search of the thesis' code (Herb.jl's depth-cost-based bottom-up
//! iterator with a beam of 10; `../shared/reference/thesis-implementation.md`):
//!
//! - A **shape** is a tree of *rule groups*: the rules that share a left-hand side and a list
//!   of child nonterminals (in the thesis grammar the five actions form one group, `IF` and
//!   `WHILE` another). A concrete program of a shape picks one rule of each node's group.
//! - The bank starts with the leaf shapes (one per group of rules without children), all new.
//! - Each **combine step** builds every parent shape that has at least one new child shape,
//!   drops those over the height or size limit (and, as the thesis' code does, those with more
//!   than `rules_per_height` times their height in nodes), ranks the rest by a depth-aware
//!   lower bound on cost (the cheapest rule of each node's group at that node's depth, with
//!   the shape's root at depth 0) and keeps the best `width`. The kept shapes join the bank as
//!   the new shapes; all others of this step are gone for good, which is what makes the search
//!   a beam (and able to run out of shapes long before the budget, as the thesis reports for
//!   its baseline).
//! - Each kept shape of the start symbol is then **expanded** into all its concrete programs,
//!   in nondecreasing depth-aware cost, before the next combine step.
//!
//! Costs are read when a shape is made, so Probe's updated costs reach a search only through a
//! reset bank, as in the thesis. Ties are broken by group, then by the bank order of the
//! children, so the enumeration is deterministic.
//!
//! ```
//! use tracesynth_engine::{CostModel, ShapeBeam, ShapeEnumerator};
//! use tracesynth_grammar::Grammar;
//! // E = x | y | (E + E)
//! let mut g = Grammar::builder("toy", "E");
//! let e = g.nonterminal("E");
//! g.rule("x", e, &[]);
//! g.rule("y", e, &[]);
//! g.rule("+", e, &[e, e]);
//! let g = g.build().unwrap();
//! let beam = ShapeBeam { width: 1, rules_per_height: None };
//! let mut shapes = ShapeEnumerator::new(&g, &CostModel::uniform(), 3, 7, beam);
//! let mut found = Vec::new();
//! while let Some(cost) = shapes.next_candidate() {
//!     found.push((shapes.program().display(&g).to_string(), cost));
//! }
//! // The leaf shape {x, y}; then {x,y} + {x,y}; then the best of the three shapes with a new
//! // child, {x,y} + ({x,y} + {x,y}) (the beam keeps one); then nothing fits in height 3.
//! assert_eq!(&found[..2], &[("x".to_string(), 1.0), ("y".to_string(), 1.0)]);
//! assert_eq!(found[2], ("+(x, x)".to_string(), 3.0));
//! assert_eq!(found.len(), 2 + 4 + 8);
//! ```

use crate::cost::CostModel;
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;
use std::collections::{BinaryHeap, VecDeque};
use tracesynth_grammar::{Grammar, NonterminalId, Program, RuleId};

/// The thesis' beam over shapes: how many new shapes each combine step keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeBeam {
    /// New shapes kept per combine step (the thesis: 10).
    pub width: usize,
    /// Drop shapes with more than this many nodes per level of height (the thesis' code: 2).
    pub rules_per_height: Option<usize>,
}

impl ShapeBeam {
    /// The thesis' setting: width 10, at most 2 nodes per level of height.
    pub fn thesis() -> ShapeBeam {
        ShapeBeam {
            width: 10,
            rules_per_height: Some(2),
        }
    }
}

/// Rules sharing a left-hand side and child nonterminals.
#[derive(Debug)]
struct Group {
    lhs: NonterminalId,
    children: Vec<NonterminalId>,
    rules: Vec<RuleId>,
}

/// A shape in the bank.
#[derive(Debug)]
struct Shape {
    group: usize,
    children: Vec<u32>,
    height: usize,
    size: usize,
    /// The lower bound on cost with the shape's root at each offset (infinite where the
    /// shape would pass the height limit).
    bound: Vec<f64>,
}

/// Which shapes the last combine step added, by shape and by nonterminal.
struct Step<'a> {
    fresh: &'a [bool],
    fresh_types: &'a [bool],
}

/// A parent shape a combine step considers.
#[derive(Debug, PartialEq)]
struct Proposal {
    bound: f64,
    group: usize,
    children: Vec<u32>,
}

impl Eq for Proposal {}

impl PartialOrd for Proposal {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Proposal {
    /// Better proposals are smaller: a lower bound, then group, then children.
    fn cmp(&self, other: &Self) -> Ordering {
        self.bound
            .total_cmp(&other.bound)
            .then_with(|| self.group.cmp(&other.group))
            .then_with(|| self.children.cmp(&other.children))
    }
}

/// One node of the shape being expanded, in preorder.
#[derive(Debug)]
struct Slot {
    /// The group's rules sorted by cost at this node's depth, with their costs.
    choices: Vec<(f64, RuleId)>,
    /// Preorder indices of the children.
    children: Vec<usize>,
    depth: usize,
}

/// A choice vector waiting in the expansion frontier, `Expansion::pending[at..at + slots]`.
#[derive(Clone, Copy, Debug)]
struct Choice {
    cost: f64,
    order: u64,
    at: usize,
}

impl PartialEq for Choice {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Choice {}

impl PartialOrd for Choice {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Choice {
    /// Reversed for `BinaryHeap`: the cheapest first, then the first offered.
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .cost
            .total_cmp(&self.cost)
            .then_with(|| other.order.cmp(&self.order))
    }
}

/// The concrete programs of one shape in nondecreasing cost: a lazy k-best merge over one
/// sorted choice list per node, each combination offered once (as in [`crate::Enumerator`]).
#[derive(Debug, Default)]
struct Expansion {
    slots: Vec<Slot>,
    frontier: BinaryHeap<Choice>,
    pending: Vec<u16>,
    offered: u64,
    /// The choice of the current program, per slot.
    current: Vec<u16>,
}

impl Expansion {
    fn offer(&mut self, choice: &[u16]) {
        let cost = self
            .slots
            .iter()
            .zip(choice)
            .map(|(s, &c)| s.choices[c as usize].0)
            .sum::<f64>();
        if !cost.is_finite() {
            return;
        }
        let at = self.pending.len();
        self.pending.extend_from_slice(choice);
        self.frontier.push(Choice {
            cost,
            order: self.offered,
            at,
        });
        self.offered += 1;
    }

    /// Makes the next cheapest program current; its cost, or `None` when done.
    fn advance(&mut self) -> Option<f64> {
        let best = self.frontier.pop()?;
        let n = self.slots.len();
        let at = best.at;
        let mut choice = std::mem::take(&mut self.current);
        choice.clear();
        choice.extend_from_slice(&self.pending[at..at + n]);
        let last_nonzero = choice.iter().rposition(|&c| c > 0).unwrap_or(0);
        for j in last_nonzero..n {
            if (choice[j] as usize) + 1 < self.slots[j].choices.len() {
                choice[j] += 1;
                self.offer(&choice);
                choice[j] -= 1;
            }
        }
        self.current = choice;
        Some(best.cost)
    }

    fn rule(&self, slot: usize) -> RuleId {
        self.slots[slot].choices[self.current[slot] as usize].1
    }
}

/// Enumerates programs with the thesis' shape beam; see the [module documentation](self).
#[derive(Debug)]
pub struct ShapeEnumerator<'a> {
    grammar: &'a Grammar,
    costs: CostModel,
    beam: ShapeBeam,
    max_height: usize,
    max_size: usize,
    groups: Vec<Group>,
    /// The cheapest rule of each group at each depth.
    cheapest: Vec<Vec<f64>>,
    shapes: Vec<Shape>,
    /// Shape ids per nonterminal, in bank order.
    by_type: Vec<Vec<u32>>,
    /// Shapes added by the last step (or the leaves, at first).
    fresh: Vec<bool>,
    /// Kept shapes of the start symbol waiting to be expanded.
    queue: VecDeque<u32>,
    expansion: Option<Expansion>,
}

impl<'a> ShapeEnumerator<'a> {
    /// Enumerates programs of height at most `max_height` and at most `max_size` nodes under
    /// (a copy of) `costs`, keeping `beam.width` new shapes per combine step.
    pub fn new(
        grammar: &'a Grammar,
        costs: &CostModel,
        max_height: usize,
        max_size: usize,
        beam: ShapeBeam,
    ) -> ShapeEnumerator<'a> {
        let groups = groups(grammar);
        let cheapest = groups
            .iter()
            .map(|g| {
                (0..max_height)
                    .map(|d| {
                        g.rules
                            .iter()
                            .map(|&r| costs.cost(r, d))
                            .fold(f64::INFINITY, f64::min)
                    })
                    .collect()
            })
            .collect();
        let mut e = ShapeEnumerator {
            grammar,
            costs: costs.clone(),
            beam,
            max_height,
            max_size,
            groups,
            cheapest,
            shapes: Vec::new(),
            by_type: vec![Vec::new(); grammar.nonterminals().len()],
            fresh: Vec::new(),
            queue: VecDeque::new(),
            expansion: None,
        };
        for g in 0..e.groups.len() {
            if e.groups[g].children.is_empty() && max_height > 0 && max_size > 0 {
                e.add(g, Vec::new());
            }
        }
        e
    }

    /// Makes the next program current and returns its cost; `None` when the beam has run out
    /// of shapes.
    pub fn next_candidate(&mut self) -> Option<f64> {
        loop {
            if let Some(cost) = self.expansion.as_mut().and_then(Expansion::advance) {
                return Some(cost);
            }
            self.expansion = None;
            match self.queue.pop_front() {
                Some(shape) => self.expansion = Some(self.expand(shape)),
                None => {
                    if !self.combine() {
                        return None;
                    }
                }
            }
        }
    }

    /// The current program's tree.
    pub fn program(&self) -> Program {
        let e = self.current();
        self.tree(e, 0)
    }

    fn tree(&self, e: &Expansion, slot: usize) -> Program {
        let children = e.slots[slot]
            .children
            .iter()
            .map(|&c| self.tree(e, c))
            .collect();
        Program::new(e.rule(slot), children)
    }

    /// The current program's nodes in preorder: (rule, node depth, preorder indices of its
    /// children).
    pub fn nodes(&self) -> impl Iterator<Item = (RuleId, usize, &[usize])> {
        (0..self.size()).map(|i| self.node(i))
    }

    /// Node `i` (in preorder) of the current program: its rule, depth and children.
    pub fn node(&self, i: usize) -> (RuleId, usize, &[usize]) {
        let e = self.current();
        let slot = &e.slots[i];
        (e.rule(i), slot.depth, slot.children.as_slice())
    }

    /// The current program's number of nodes.
    pub fn size(&self) -> usize {
        self.current().slots.len()
    }

    fn current(&self) -> &Expansion {
        self.expansion
            .as_ref()
            .expect("next_candidate returned a program")
    }

    /// Adds shape `group(children)` to the bank as a new shape.
    fn add(&mut self, group: usize, children: Vec<u32>) {
        let height = 1 + children
            .iter()
            .map(|&c| self.shapes[c as usize].height)
            .max()
            .unwrap_or(0);
        let size = 1 + children
            .iter()
            .map(|&c| self.shapes[c as usize].size)
            .sum::<usize>();
        let bound = (0..self.max_height)
            .map(|o| self.bound(group, &children, o))
            .collect();
        let id = self.shapes.len() as u32;
        let lhs = self.groups[group].lhs;
        self.shapes.push(Shape {
            group,
            children,
            height,
            size,
            bound,
        });
        self.fresh.push(true);
        self.by_type[lhs.0 as usize].push(id);
        if lhs == self.grammar.start() {
            self.queue.push_back(id);
        }
    }

    /// The lower bound on cost of `group(children)` with its root at `offset`.
    fn bound(&self, group: usize, children: &[u32], offset: usize) -> f64 {
        if offset >= self.max_height {
            return f64::INFINITY;
        }
        let below: f64 = children
            .iter()
            .map(|&c| {
                self.shapes[c as usize]
                    .bound
                    .get(offset + 1)
                    .copied()
                    .unwrap_or(f64::INFINITY)
            })
            .sum();
        self.cheapest[group][offset] + below
    }

    /// One combine step: keeps the best `width` admissible parent shapes with a new child.
    /// `false` when there were none.
    fn combine(&mut self) -> bool {
        let fresh = std::mem::replace(&mut self.fresh, vec![false; self.shapes.len()]);
        let mut fresh_types = vec![false; self.by_type.len()];
        for (t, shapes) in self.by_type.iter().enumerate() {
            fresh_types[t] = shapes.iter().any(|&s| fresh[s as usize]);
        }
        let step = Step {
            fresh: &fresh,
            fresh_types: &fresh_types,
        };
        let mut best: BinaryHeap<Proposal> = BinaryHeap::new();
        let mut children = Vec::new();
        for group in 0..self.groups.len() {
            if !self.groups[group].children.is_empty() {
                self.propose(group, 0, false, &step, &mut children, &mut best);
            }
        }
        let mut kept = best.into_sorted_vec();
        if kept.is_empty() {
            return false;
        }
        kept.truncate(self.beam.width);
        for p in kept {
            self.add(p.group, p.children);
        }
        true
    }

    /// Extends `children` (a prefix of the child shapes of `group`) in every admissible way,
    /// offering each full combination that uses a new shape to `best`.
    fn propose(
        &self,
        group: usize,
        position: usize,
        any_fresh: bool,
        step: &Step,
        children: &mut Vec<u32>,
        best: &mut BinaryHeap<Proposal>,
    ) {
        let kinds = &self.groups[group].children;
        if position == kinds.len() {
            if any_fresh {
                self.consider(group, children, best);
            }
            return;
        }
        if !any_fresh
            && !kinds[position..]
                .iter()
                .any(|k| step.fresh_types[k.0 as usize])
        {
            return;
        }
        for &shape in &self.by_type[kinds[position].0 as usize] {
            children.push(shape);
            let fresh = any_fresh || step.fresh[shape as usize];
            self.propose(group, position + 1, fresh, step, children, best);
            children.pop();
        }
    }

    /// Keeps `group(children)` among the `width` best proposals if it is admissible.
    fn consider(&self, group: usize, children: &[u32], best: &mut BinaryHeap<Proposal>) {
        let shapes = children.iter().map(|&c| &self.shapes[c as usize]);
        let height = 1 + shapes.clone().map(|s| s.height).max().unwrap_or(0);
        let size = 1 + shapes.map(|s| s.size).sum::<usize>();
        let crowded = self
            .beam
            .rules_per_height
            .is_some_and(|k| size > k * height);
        if height > self.max_height || size > self.max_size || crowded {
            return;
        }
        let bound = self.bound(group, children, 0);
        if !bound.is_finite() || self.beam.width == 0 {
            return;
        }
        if best.len() == self.beam.width {
            let worst = best.peek().expect("a full beam");
            let candidate = (bound, group, children);
            if (candidate.0, candidate.1, candidate.2)
                >= (worst.bound, worst.group, worst.children.as_slice())
            {
                return;
            }
            best.pop();
        }
        best.push(Proposal {
            bound,
            group,
            children: children.to_vec(),
        });
    }

    /// The expansion of a shape of the start symbol into its concrete programs.
    fn expand(&self, shape: u32) -> Expansion {
        let mut e = Expansion::default();
        self.flatten(shape, 0, &mut e.slots);
        let zeros = vec![0; e.slots.len()];
        if e.slots.iter().all(|s| !s.choices.is_empty()) {
            e.offer(&zeros);
        }
        e
    }

    /// Appends the slots of `shape` at `depth` in preorder; returns the index of its root.
    fn flatten(&self, shape: u32, depth: usize, slots: &mut Vec<Slot>) -> usize {
        let s = &self.shapes[shape as usize];
        let mut choices: Vec<(f64, RuleId)> = self.groups[s.group]
            .rules
            .iter()
            .map(|&r| (self.costs.cost(r, depth), r))
            .collect();
        choices.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let at = slots.len();
        slots.push(Slot {
            choices,
            children: Vec::new(),
            depth,
        });
        for &c in &s.children {
            let child = self.flatten(c, depth + 1, slots);
            slots[at].children.push(child);
        }
        at
    }
}

/// The rule groups of a grammar, in the order of their first rule.
fn groups(grammar: &Grammar) -> Vec<Group> {
    let mut groups: Vec<Group> = Vec::new();
    for (i, rule) in grammar.rules().iter().enumerate() {
        let id = RuleId(i as u16);
        match groups
            .iter_mut()
            .find(|g| g.lhs == rule.lhs && g.children == rule.children)
        {
            Some(g) => g.rules.push(id),
            None => groups.push(Group {
                lhs: rule.lhs,
                children: rule.children.clone(),
                rules: vec![id],
            }),
        }
    }
    groups
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{all, costs, grammar};
    use proptest::prelude::*;
    use std::collections::BTreeSet;

    /// Every program the beam yields, with its cost and the cost the model gives it.
    fn run(
        g: &Grammar,
        model: &CostModel,
        height: usize,
        size: usize,
        beam: ShapeBeam,
    ) -> Vec<(Program, f64)> {
        let mut e = ShapeEnumerator::new(g, model, height, size, beam);
        let mut out = Vec::new();
        while let Some(cost) = e.next_candidate() {
            let p = e.program();
            assert_eq!(e.size(), p.size());
            let nodes: Vec<(RuleId, usize)> = e.nodes().map(|(r, d, _)| (r, d)).collect();
            assert_eq!(nodes, p.nodes_with_depth().collect::<Vec<_>>());
            out.push((p, cost));
            assert!(out.len() < 100_000, "runaway enumeration");
        }
        out
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        /// An unbounded beam yields exactly the programs within the limits, each once, at
        /// their cost; a bounded one yields a subset, each once, and each shape's programs in
        /// nondecreasing cost.
        #[test]
        fn beam_yields_programs_once_at_their_cost(
            g in grammar(),
            depth_aware in any::<bool>(),
            seed in proptest::collection::vec(0.05f64..4.0, 1..40),
            height in 1usize..5,
            max_size in 1usize..14,
            width in 1usize..4,
        ) {
            let Some(g) = g else { return Ok(()) };
            let model = costs(g.len(), depth_aware, seed);
            let expected: BTreeSet<String> = all(&g, g.start(), height)
                .into_iter()
                .filter(|p| p.size() <= max_size)
                .map(|p| format!("{p:?}"))
                .collect();
            prop_assume!(expected.len() <= 3000);
            let unbounded = ShapeBeam { width: usize::MAX, rules_per_height: None };
            let found = run(&g, &model, height, max_size, unbounded);
            let names: Vec<String> = found.iter().map(|(p, _)| format!("{p:?}")).collect();
            let distinct: BTreeSet<String> = names.iter().cloned().collect();
            prop_assert_eq!(distinct.len(), names.len(), "a program came twice");
            prop_assert_eq!(&distinct, &expected);
            for (p, c) in &found {
                prop_assert!((model.program_cost(p) - c).abs() < 1e-9);
            }
            let narrow = ShapeBeam { width, rules_per_height: Some(2) };
            let some = run(&g, &model, height, max_size, narrow);
            let names: Vec<String> = some.iter().map(|(p, _)| format!("{p:?}")).collect();
            let distinct: BTreeSet<String> = names.iter().cloned().collect();
            prop_assert_eq!(distinct.len(), names.len(), "a program came twice");
            prop_assert!(distinct.is_subset(&expected));
            for (p, c) in &some {
                prop_assert!((model.program_cost(p) - c).abs() < 1e-9);
                prop_assert!(p.size() <= 2 * p.height(), "{:?} is too crowded", p);
            }
        }
    }

    #[test]
    fn each_step_keeps_the_width_best_shapes_by_depth_aware_lower_bound() {
        // S = a | b | f(S) | g(S, S); f is cheap at the root and g dear, so with width 1 the
        // first step keeps f({a,b}) and the second f(f({a,b})) over g-shapes.
        let mut b = Grammar::builder("toy", "S");
        let s = b.nonterminal("S");
        b.rule("a", s, &[]);
        b.rule("b", s, &[]);
        b.rule("f", s, &[s]);
        b.rule("g", s, &[s, s]);
        let g = b.build().unwrap();
        let costs = CostModel::DepthPcfg {
            cost: vec![
                vec![1.0, 2.0, 0.5, 3.0],
                vec![1.0, 2.0, 0.5, 3.0],
                vec![1.0, 2.0, 0.5, 3.0],
            ],
        };
        let beam = ShapeBeam {
            width: 1,
            rules_per_height: None,
        };
        let found: Vec<String> = run(&g, &costs, 3, 10, beam)
            .into_iter()
            .map(|(p, _)| p.display(&g).to_string())
            .collect();
        assert_eq!(found, ["a", "b", "f(a)", "f(b)", "f(f(a))", "f(f(b))"]);
    }
}
