//! The thesis' beam: bottom-up enumeration over program *shapes*, keeping the best few new
//! shapes at each combine step, as the thesis' code has it.
//!
//! This reproduces `DepthCostBasedBottomUpIterator` of the thesis' code
//! (`src/depth_based_synthesis.jl` of rutgerklaassen/HYSYNTH_julia, commit fa18c5c8, on
//! HerbSearch's cost bank), point by point as `../shared/thesis-data/README.md` lists them:
//!
//! 1. **Shapes are grouped by rule signature.** A shape node holds a *group*: the rules that
//!    share a left-hand side and a list of child nonterminals (in the thesis grammar `IF` and
//!    `WHILE` form one group, the five actions another). A leaf shape per nonterminal holds
//!    all its rules without children. A concrete program of a shape picks one rule per node.
//! 2. **Candidates of a combine step** are every (group, tuple of bank shapes of the child
//!    types) with at least one child added by the previous step; the bank is every shape kept
//!    so far, of every type.
//! 3. **Pruning** before ranking: more nodes than the size limit (the thesis: 12), more than
//!    `nodes_per_depth` (2) nodes per level of depth, deeper than `max_shape_depth` (9).
//! 4. **Ranking:** the best `width` (10) candidates by a depth-aware lower bound on cost, the
//!    sum over nodes of the cheapest rule of the node's group at the node's depth. The root's
//!    depth depends on the shape's type ([`root_depths`]: in the thesis grammar Start 1,
//!    Block 2, Action and ControlFlow 3, the others 1); children are one deeper; depths past
//!    the cost model's rows use its last row. On equal bounds the thesis' heap (DataStructures'
//!    `BinaryMaxHeap`, which moves an element up only past a strictly smaller one, and evicts
//!    its root) mostly keeps the candidate offered first, and it offers candidates group by
//!    group in grammar order, each group's tuples in the iteration order of a Julia `Dict` over
//!    the bank: arbitrary, but fixed. So ties go to the earlier group, and within a group to a
//!    seeded hash of the shape ([`ShapeBeam::tie_seed`]): one seed is one arbitrary order, and
//!    several seeds measure how much the order matters.
//! 5. **Emission:** after a combine step, the concrete programs of every kept shape, of every
//!    type (a `Block` or `Condition` shape is a program too), merged in nondecreasing cost
//!    (costs within 1e-6 are equal, as HerbSearch's `indices_at_cost` has it); at equal cost,
//!    shapes in the order the thesis' heap is emptied (worst bound first), and a shape's
//!    programs in the column-major order of its cost tensor (the root's choice varying
//!    fastest). A node with children at depth `max_depth` (8) or deeper gets no choice, nor
//!    does anything below it, so its program is never yielded (the thesis' iterator leaves it
//!    a hole, which cannot be frozen, and its driver skips it uncounted).
//! 6. **Exhaustion:** a combine step that keeps nothing ends the enumeration
//!    ([`ShapeEnumerator::next_candidate`] returns `None`): the thesis' iterator then returns
//!    `nothing` before its reset-on-exhaustion branch can run, so its driver stops there.
//!
//! Costs are read when a shape is kept; [`ShapeEnumerator::set_costs`] (the thesis' immediate
//! Probe update) reaches the bounds of later combine steps and the programs of shapes kept
//! after it, not the programs already waiting.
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
//! let beam = ShapeBeam { width: 1, nodes_per_depth: None, max_shape_depth: 9, tie_seed: 0 };
//! let mut shapes = ShapeEnumerator::new(&g, &CostModel::uniform(), 3, 7, beam, &[1]);
//! let mut found = Vec::new();
//! while let Some(cost) = shapes.next_candidate() {
//!     found.push((shapes.program().display(&g).to_string(), cost));
//! }
//! // The leaf shape {x, y}; then {x,y} + {x,y}, the first child varying fastest; then the
//! // best of the three shapes with a new child, {x,y} + ({x,y} + {x,y}) or its mirror (one
//! // is kept); then a shape too deep to yield programs at max depth 3; then none fits in 7
//! // nodes.
//! assert_eq!(&found[..2], &[("x".to_string(), 1.0), ("y".to_string(), 1.0)]);
//! assert_eq!(found[2], ("+(x, x)".to_string(), 3.0));
//! assert_eq!(found[3].0, "+(y, x)");
//! assert_eq!(found.len(), 2 + 4 + 8);
//! ```

use crate::cost::CostModel;
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;
use tracesynth_grammar::{Grammar, NonterminalId, Program, RuleId};

/// Costs closer than this are one cost level (HerbSearch's `cost_match_atol`).
const COST_ATOL: f64 = 1e-6;

/// The most programs one shape may have (2^22): a shape with more yields none. The thesis'
/// code builds the same dense cost tensor; no shape of at most 12 nodes of the Karel grammars
/// comes near this.
pub const MAX_CELLS: usize = 1 << 22;

/// The thesis' beam over shapes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeBeam {
    /// New shapes kept per combine step (the thesis: 10).
    pub width: usize,
    /// Drop shapes with more than this many nodes per level of depth (the thesis: 2).
    pub nodes_per_depth: Option<usize>,
    /// Drop shapes deeper than this (the thesis' code: 9, one more than its `max_depth`).
    pub max_shape_depth: usize,
    /// The seed of the order among shapes of equal bound.
    #[serde(default)]
    pub tie_seed: u64,
}

impl ShapeBeam {
    /// The thesis' setting: width 10, at most 2 nodes per level, shapes of depth at most 9,
    /// tie order 0.
    pub fn thesis() -> ShapeBeam {
        ShapeBeam {
            width: 10,
            nodes_per_depth: Some(2),
            max_shape_depth: 9,
            tie_seed: 0,
        }
    }
}

/// The depth at which the beam charges the root of a shape of each nonterminal: the shallowest
/// depth at which the nonterminal occurs in a program (the start symbol at 1) for the
/// nonterminals whose programs run (`runs`), and 1 for the others, as the thesis' code lifts
/// statement shapes under an implicit `Start` and leaves conditions and counts at the root.
pub fn root_depths(grammar: &Grammar, runs: impl Fn(NonterminalId) -> bool) -> Vec<usize> {
    let n = grammar.nonterminals().len();
    let mut depth = vec![usize::MAX; n];
    depth[grammar.start().0 as usize] = 1;
    // Breadth-first over "appears as a child of": at most `n` rounds settle every distance.
    for _ in 0..n {
        for rule in grammar.rules() {
            let at = depth[rule.lhs.0 as usize];
            for c in &rule.children {
                let d = &mut depth[c.0 as usize];
                *d = (*d).min(at.saturating_add(1));
            }
        }
    }
    (0..n)
        .map(|i| match depth[i] {
            d if d != usize::MAX && runs(NonterminalId(i as u16)) => d,
            _ => 1,
        })
        .collect()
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
    depth: usize,
    nodes: usize,
    /// A structural hash: equal for equal shapes.
    key: u64,
    /// The lower bound on cost with the root at depth `d`: `bound[min(d, rows) - 1]`.
    bound: Vec<f64>,
}

/// A parent shape a combine step ranks.
#[derive(Debug)]
struct Proposal {
    bound: f64,
    tie: u64,
    group: usize,
    children: Vec<u32>,
    key: u64,
    depth: usize,
    nodes: usize,
}

impl Proposal {
    /// Better proposals come first: a lower bound, then an earlier group, then the seeded
    /// order.
    fn order(&self, other: &Proposal) -> Ordering {
        self.bound
            .total_cmp(&other.bound)
            .then(self.group.cmp(&other.group))
            .then(self.tie.cmp(&other.tie))
    }
}

/// One node of a kept shape, in preorder.
#[derive(Debug)]
struct Slot {
    /// The group's rules (in grammar order) and their costs at this node's depth.
    options: Vec<(RuleId, f64)>,
    /// Whether the node has a choice (an axis of the cost tensor).
    axis: bool,
    /// Preorder indices of the children.
    children: Vec<usize>,
    depth: usize,
}

/// The concrete programs of one kept shape: its cost tensor's cells in emission order.
#[derive(Debug, Default)]
struct Expansion {
    lhs: Option<NonterminalId>,
    slots: Vec<Slot>,
    /// (cost level, cell), in emission order.
    cells: Vec<(f64, u32)>,
    next: usize,
}

impl Expansion {
    /// The cell's choice per slot, decoded column-major (the first axis varies fastest).
    fn decode(&self, mut cell: u32, choice: &mut Vec<u16>) {
        choice.clear();
        for slot in &self.slots {
            if slot.axis {
                let radix = slot.options.len() as u32;
                choice.push((cell % radix) as u16);
                cell /= radix;
            } else {
                choice.push(0);
            }
        }
    }

    /// Orders every cell of the tensor: by cost level, each level's cells column-major. A
    /// cell's cost is summed over the axes in preorder, as HerbSearch's tensor is built, and a
    /// cell within [`COST_ATOL`] of two levels is listed at both, as its `indices_at_cost`
    /// finds it.
    fn order_cells(&mut self) {
        let axes: Vec<&Slot> = self.slots.iter().filter(|s| s.axis).collect();
        let total = axes
            .iter()
            .try_fold(1usize, |n, s| n.checked_mul(s.options.len()))
            .filter(|&n| n <= MAX_CELLS);
        let Some(total) = total else {
            return;
        };
        let mut valued: Vec<(f64, u32)> = (0..total as u32)
            .map(|cell| {
                let (mut rest, mut cost) = (cell, 0.0);
                for s in &axes {
                    let radix = s.options.len() as u32;
                    cost += s.options[(rest % radix) as usize].1;
                    rest /= radix;
                }
                (cost, cell)
            })
            .filter(|(c, _)| c.is_finite())
            .collect();
        valued.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut level = 0;
        while level < valued.len() {
            let u = valued[level].0;
            let same = level + valued[level..].partition_point(|c| c.0 == u);
            let lo = valued.partition_point(|c| c.0 < u - COST_ATOL);
            let hi = valued.partition_point(|c| c.0 <= u + COST_ATOL);
            if (lo, hi) == (level, same) {
                self.cells
                    .extend(valued[lo..hi].iter().map(|&(_, c)| (u, c)));
            } else {
                let mut window: Vec<u32> = valued[lo..hi].iter().map(|c| c.1).collect();
                window.sort_unstable();
                self.cells.extend(window.into_iter().map(|c| (u, c)));
            }
            level = same;
        }
    }
}

/// Enumerates programs with the thesis' shape beam; see the [module documentation](self).
#[derive(Debug)]
pub struct ShapeEnumerator {
    costs: CostModel,
    rows: usize,
    beam: ShapeBeam,
    max_depth: usize,
    max_size: usize,
    root_depth: Vec<usize>,
    groups: Vec<Group>,
    /// The cheapest rule of each group at each cost row.
    cheapest: Vec<Vec<f64>>,
    shapes: Vec<Shape>,
    /// Shape ids per nonterminal, in bank order.
    by_type: Vec<Vec<u32>>,
    /// Shapes added by the last step (or the leaves, at first).
    fresh: Vec<bool>,
    /// The kept shapes of the last step, in the thesis' heap order, being emitted.
    round: Vec<Expansion>,
    /// The expansion and choice per slot of the current program.
    current: Option<usize>,
    choice: Vec<u16>,
}

impl ShapeEnumerator {
    /// Enumerates programs (of every nonterminal) whose nodes with children lie above depth
    /// `max_depth`, from shapes of at most `max_size` nodes, under (a copy of) `costs`; a
    /// shape of nonterminal `n` has its root at depth `root_depth[n]` ([`root_depths`]).
    pub fn new(
        grammar: &Grammar,
        costs: &CostModel,
        max_depth: usize,
        max_size: usize,
        beam: ShapeBeam,
        root_depth: &[usize],
    ) -> ShapeEnumerator {
        let mut e = ShapeEnumerator {
            costs: costs.clone(),
            rows: 1,
            beam,
            max_depth,
            max_size,
            root_depth: root_depth.to_vec(),
            groups: groups(grammar),
            cheapest: Vec::new(),
            shapes: Vec::new(),
            by_type: vec![Vec::new(); grammar.nonterminals().len()],
            fresh: Vec::new(),
            round: Vec::new(),
            current: None,
            choice: Vec::new(),
        };
        e.set_costs(costs);
        let mut leaves: Vec<Proposal> = (0..e.groups.len())
            .filter(|&g| e.groups[g].children.is_empty() && max_size > 0)
            .map(|g| e.proposal(g, &[]))
            .collect();
        leaves.sort_by(Proposal::order);
        e.keep(leaves);
        e
    }

    /// Replaces the costs: later combine steps rank by them and later kept shapes' programs
    /// are costed by them (the thesis' immediate Probe update).
    pub fn set_costs(&mut self, costs: &CostModel) {
        self.costs = costs.clone();
        self.rows = match costs {
            CostModel::DepthPcfg { cost } => cost.len().max(1),
            _ => 1,
        };
        self.cheapest = self
            .groups
            .iter()
            .map(|g| {
                (0..self.rows)
                    .map(|row| {
                        g.rules
                            .iter()
                            .map(|&r| self.costs.cost(r, row))
                            .fold(f64::INFINITY, f64::min)
                    })
                    .collect()
            })
            .collect();
        for s in 0..self.shapes.len() {
            let bound = self.bounds(self.shapes[s].group, &self.shapes[s].children);
            self.shapes[s].bound = bound;
        }
    }

    /// Makes the next program current and returns its cost; `None` when a combine step kept
    /// no shape.
    pub fn next_candidate(&mut self) -> Option<f64> {
        loop {
            if let Some((at, e)) = self.next_in_round() {
                let (cost, cell) = self.round[e].cells[at];
                self.round[e].next += 1;
                self.round[e].decode(cell, &mut self.choice);
                self.current = Some(e);
                return Some(cost);
            }
            self.current = None;
            if !self.combine() {
                return None;
            }
        }
    }

    /// The expansion holding the round's next program (the cheapest waiting cell, the first
    /// expansion on ties), with the cell's position.
    fn next_in_round(&self) -> Option<(usize, usize)> {
        let mut best: Option<(f64, usize, usize)> = None;
        for (e, x) in self.round.iter().enumerate() {
            if let Some(&(cost, _)) = x.cells.get(x.next) {
                if best.is_none_or(|b| cost < b.0) {
                    best = Some((cost, x.next, e));
                }
            }
        }
        best.map(|(_, at, e)| (at, e))
    }

    fn current(&self) -> &Expansion {
        &self.round[self.current.expect("next_candidate returned a program")]
    }

    /// The nonterminal of the current program.
    pub fn lhs(&self) -> NonterminalId {
        self.current().lhs.expect("a kept shape has a type")
    }

    /// The current program's tree.
    pub fn program(&self) -> Program {
        self.tree(0)
    }

    fn tree(&self, slot: usize) -> Program {
        let children = self.current().slots[slot]
            .children
            .iter()
            .map(|&c| self.tree(c))
            .collect();
        Program::new(self.rule(slot), children)
    }

    fn rule(&self, slot: usize) -> RuleId {
        self.current().slots[slot].options[self.choice[slot] as usize].0
    }

    /// The current program's nodes in preorder: (rule, node depth, preorder indices of its
    /// children), the depth counted from the shape's root depth.
    pub fn nodes(&self) -> impl Iterator<Item = (RuleId, usize, &[usize])> {
        (0..self.size()).map(|i| self.node(i))
    }

    /// Node `i` (in preorder) of the current program: its rule, depth and children.
    pub fn node(&self, i: usize) -> (RuleId, usize, &[usize]) {
        let slot = &self.current().slots[i];
        (self.rule(i), slot.depth, slot.children.as_slice())
    }

    /// The current program's number of nodes.
    pub fn size(&self) -> usize {
        self.current().slots.len()
    }

    /// The lower bound of `group(children)` at every root depth.
    fn bounds(&self, group: usize, children: &[u32]) -> Vec<f64> {
        (1..=self.rows)
            .map(|d| {
                let below: f64 = children
                    .iter()
                    .map(|&c| self.bound_at(&self.shapes[c as usize], d + 1))
                    .sum();
                self.cheapest[group][d - 1] + below
            })
            .collect()
    }

    fn bound_at(&self, shape: &Shape, depth: usize) -> f64 {
        shape.bound[depth.min(self.rows) - 1]
    }

    /// The proposal `group(children)`, ranked at its type's root depth.
    fn proposal(&self, group: usize, children: &[u32]) -> Proposal {
        let kids = children.iter().map(|&c| &self.shapes[c as usize]);
        let key = kids
            .clone()
            .fold(mix(group as u64 + 1), |h, s| mix(h ^ s.key));
        let root = self.root_depth[self.groups[group].lhs.0 as usize];
        let below: f64 = kids.clone().map(|s| self.bound_at(s, root + 1)).sum();
        Proposal {
            bound: self.cheapest[group][root.min(self.rows) - 1] + below,
            tie: mix(key ^ mix(self.beam.tie_seed)),
            group,
            children: Vec::new(),
            key,
            depth: 1 + kids.clone().map(|s| s.depth).max().unwrap_or(0),
            nodes: 1 + kids.map(|s| s.nodes).sum::<usize>(),
        }
    }

    /// One combine step: keeps the best `width` admissible parent shapes with a new child.
    /// `false` when it kept none.
    fn combine(&mut self) -> bool {
        let fresh = std::mem::replace(&mut self.fresh, vec![false; self.shapes.len()]);
        let mut best: Vec<Proposal> = Vec::new();
        let mut children = Vec::new();
        for group in 0..self.groups.len() {
            if !self.groups[group].children.is_empty() {
                self.propose(group, 0, false, &fresh, &mut children, &mut best);
            }
        }
        if best.is_empty() {
            return false;
        }
        self.keep(best);
        true
    }

    /// Extends `children` (a prefix of the child shapes of `group`) in every way, offering
    /// each full tuple with a new shape to `best`.
    fn propose(
        &self,
        group: usize,
        position: usize,
        any_fresh: bool,
        fresh: &[bool],
        children: &mut Vec<u32>,
        best: &mut Vec<Proposal>,
    ) {
        let kinds = &self.groups[group].children;
        if position == kinds.len() {
            if any_fresh {
                self.consider(group, children, best);
            }
            return;
        }
        let used: usize = children
            .iter()
            .map(|&c| self.shapes[c as usize].nodes)
            .sum();
        // Every remaining child has a node at least, so this prefix can only grow too big.
        if 1 + used + (kinds.len() - position) > self.max_size {
            return;
        }
        for &shape in &self.by_type[kinds[position].0 as usize] {
            children.push(shape);
            let f = any_fresh || fresh[shape as usize];
            self.propose(group, position + 1, f, fresh, children, best);
            children.pop();
        }
    }

    /// Ranks `group(children)` among the `width` best proposals if it survives the pruning.
    fn consider(&self, group: usize, children: &[u32], best: &mut Vec<Proposal>) {
        let mut p = self.proposal(group, children);
        let crowded = self
            .beam
            .nodes_per_depth
            .is_some_and(|k| p.nodes > k * p.depth);
        if p.nodes > self.max_size || crowded || p.depth > self.beam.max_shape_depth {
            return;
        }
        let at = best.partition_point(|b| b.order(&p) != Ordering::Greater);
        if at >= self.beam.width || !p.bound.is_finite() {
            return;
        }
        p.children = children.to_vec();
        best.insert(at, p);
        best.truncate(self.beam.width);
    }

    /// Adds the kept proposals (best first) to the bank as the new shapes, in the order the
    /// thesis' heap gives them up (worst first), and makes their programs the next round.
    fn keep(&mut self, kept: Vec<Proposal>) {
        self.round.clear();
        for p in kept.into_iter().rev() {
            let id = self.shapes.len() as u32;
            let lhs = self.groups[p.group].lhs;
            let bound = self.bounds(p.group, &p.children);
            self.shapes.push(Shape {
                group: p.group,
                children: p.children,
                depth: p.depth,
                nodes: p.nodes,
                key: p.key,
                bound,
            });
            self.fresh.push(true);
            self.by_type[lhs.0 as usize].push(id);
            let expansion = self.expand(id);
            self.round.push(expansion);
        }
    }

    /// The programs of shape `id`, costed at its type's root depth.
    fn expand(&self, id: u32) -> Expansion {
        let lhs = self.groups[self.shapes[id as usize].group].lhs;
        let mut e = Expansion {
            lhs: Some(lhs),
            ..Expansion::default()
        };
        let root = self.root_depth[lhs.0 as usize];
        if self.flatten(id, root, true, &mut e.slots) {
            e.order_cells();
        }
        e
    }

    /// Appends the slots of `shape` at `depth` in preorder; `false` when a node is left
    /// without a choice among several rules, so that no program of the shape is yielded.
    fn flatten(&self, shape: u32, depth: usize, chosen: bool, slots: &mut Vec<Slot>) -> bool {
        let s = &self.shapes[shape as usize];
        let rules = &self.groups[s.group].rules;
        let row = depth.min(self.rows) - 1;
        // The thesis' iterator gives a node with children at its max depth no choice, and
        // stops there: nothing below gets one either.
        let axis = chosen && (s.children.is_empty() || depth < self.max_depth);
        if !axis && rules.len() > 1 {
            return false;
        }
        let at = slots.len();
        slots.push(Slot {
            options: rules
                .iter()
                .map(|&r| (r, self.costs.cost(r, row)))
                .collect(),
            axis,
            children: Vec::new(),
            depth,
        });
        for &c in &s.children {
            let child = slots.len();
            if !self.flatten(c, depth + 1, axis, slots) {
                return false;
            }
            slots[at].children.push(child);
        }
        true
    }
}

/// SplitMix64's finaliser: a well-mixed hash of `x`.
fn mix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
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
        let names = |grp: &Group| -> Vec<&str> {
            grp.rules.iter().map(|&r| g.rule(r).name.as_str()).collect()
        };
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
        for (gi, grp) in e.groups.iter().enumerate() {
            if grp.children.is_empty() {
                continue;
            }
            let mut tuples: Vec<Vec<u32>> = vec![Vec::new()];
            for kind in &grp.children {
                tuples = tuples
                    .into_iter()
                    .flat_map(|t| {
                        e.by_type[kind.0 as usize].iter().map(move |&s| {
                            let mut t = t.clone();
                            t.push(s);
                            t
                        })
                    })
                    .collect();
            }
            for t in tuples {
                let shapes: Vec<&Shape> = t.iter().map(|&c| &e.shapes[c as usize]).collect();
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
            let before = e.shapes.len();
            let expected = admissible(&e, &e.fresh.clone());
            let kept = e.combine();
            let added: BTreeSet<(usize, Vec<u32>)> = e.shapes[before..]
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
            let fresh = e.fresh.clone();
            let mut ranked: Vec<(f64, usize, Vec<u32>)> = admissible(&e, &fresh)
                .into_iter()
                .map(|(gi, t)| {
                    let shape = e.proposal(gi, &t);
                    let tree = Program::new(e.groups[gi].rules[0], Vec::new());
                    let _ = tree;
                    (shape.bound, gi, t)
                })
                .collect();
            ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
            let before = e.shapes.len();
            assert!(e.combine());
            let kept: Vec<f64> = e.shapes[before..]
                .iter()
                .map(|s| {
                    let root = roots[e.groups[s.group].lhs.0 as usize];
                    e.bound_at(s, root)
                })
                .collect();
            // Kept worst first; the kept bounds are the `width` smallest.
            let mut want: Vec<f64> = ranked.iter().take(3).map(|r| r.0).collect();
            want.reverse();
            assert_eq!(kept, want);
        }
        // A bound is the cheapest program of the shape with its root at its type's depth.
        for s in 0..e.shapes.len() {
            let shape = &e.shapes[s];
            let root = roots[e.groups[shape.group].lhs.0 as usize];
            let cheapest = cheapest_program(&e, &model, s as u32, root);
            assert!((e.bound_at(shape, root) - cheapest).abs() < 1e-12);
        }
    }

    /// The least cost of a concrete program of shape `s` rooted at `depth`, by brute force.
    fn cheapest_program(e: &ShapeEnumerator, model: &CostModel, s: u32, depth: usize) -> f64 {
        let shape = &e.shapes[s as usize];
        let own = e.groups[shape.group]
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
                let fresh = e.fresh.clone();
                let mut offered: Vec<(f64, usize)> = admissible(&e, &fresh)
                    .into_iter()
                    .map(|(gi, t)| (e.proposal(gi, &t).bound, gi))
                    .collect();
                offered.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                let before = e.shapes.len();
                e.combine();
                let mut kept: Vec<(f64, usize)> = e.shapes[before..]
                    .iter()
                    .map(|s| {
                        (
                            e.bound_at(s, roots[e.groups[s.group].lhs.0 as usize]),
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
                width: 1,
                tie_seed: seed,
                ..unbounded()
            };
            let model = CostModel::Pcfg {
                cost: vec![1.0, 1.0, 5.0, 0.5],
            };
            let mut e = ShapeEnumerator::new(&g, &model, 9, 12, beam, &[1]);
            e.combine();
            e.combine();
            e.shapes.last().map(|s| s.key)
        };
        assert_eq!(third(4), third(4), "one seed, one order");
        let distinct: BTreeSet<Option<u64>> = (0..8).map(third).collect();
        assert!(distinct.len() >= 2, "ties within a group follow the seed");
    }

    /// E = x | y | u(E) | p(E, E).
    fn unary_binary() -> Grammar {
        let mut g = Grammar::builder("ub", "E");
        let e = g.nonterminal("E");
        g.rule("x", e, &[]);
        g.rule("y", e, &[]);
        g.rule("u", e, &[e]);
        g.rule("p", e, &[e, e]);
        g.build().unwrap()
    }

    #[test]
    fn point_5_programs_merge_by_cost_worst_shape_first_each_column_major() {
        let g = unary_binary();
        let model = CostModel::Pcfg {
            cost: vec![1.0, 2.0, 1.0, 1.0],
        };
        let beam = ShapeBeam {
            width: 2,
            ..unbounded()
        };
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
        let expected: Vec<(String, f64)> =
            expected.iter().map(|&(p, c)| (p.to_string(), c)).collect();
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
        let beam = ShapeBeam {
            width: 1,
            ..unbounded()
        };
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
        let beam = ShapeBeam {
            width: 1,
            ..unbounded()
        };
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
        let beam = ShapeBeam {
            width: 1,
            ..unbounded()
        };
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
            g in grammar(),
            depth_aware in any::<bool>(),
            seed in proptest::collection::vec(0.05f64..4.0, 1..40),
            depth in 1usize..5,
            max_size in 1usize..12,
            width in 1usize..4,
            tie_seed in any::<u64>(),
        ) {
            let Some(g) = g else { return Ok(()) };
            // Eighths add up exactly, so that no two cost levels fall within 1e-6 (which
            // would list a program at both: see the test of that).
            let seed = seed.iter().map(|x| (x * 8.0).round() / 8.0 + 0.125).collect();
            let model = costs(g.len(), depth_aware, seed);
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
}
