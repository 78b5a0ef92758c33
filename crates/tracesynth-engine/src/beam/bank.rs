//! The beam's bank: every shape kept so far, of every type, the rule groups its nodes hold,
//! and each shape's lower bound on cost at every root depth (point 1 and the bound of point 4
//! of the [beam](super)).

use crate::cost::CostModel;
use tracesynth_grammar::{Grammar, NonterminalId, RuleId};

/// Rules sharing a left-hand side and child nonterminals.
#[derive(Debug)]
pub(super) struct Group {
    pub(super) lhs: NonterminalId,
    pub(super) children: Vec<NonterminalId>,
    pub(super) rules: Vec<RuleId>,
}

/// A shape: a tree of groups, each child a shape of the bank.
#[derive(Debug)]
pub(super) struct Shape {
    pub(super) group: usize,
    pub(super) children: Vec<u32>,
    pub(super) depth: usize,
    pub(super) nodes: usize,
    /// A structural hash: equal for equal shapes.
    pub(super) key: u64,
    /// The lower bound on cost with the root at depth `d`: `bound[min(d, rows) - 1]`; empty
    /// until the shape is kept.
    pub(super) bound: Vec<f64>,
}

/// The shapes kept so far and the costs that bound them.
#[derive(Debug)]
pub(super) struct ShapeBank {
    costs: CostModel,
    rows: usize,
    /// The depth of the root of a shape of each nonterminal ([`super::root_depths`]).
    pub(super) root_depth: Vec<usize>,
    pub(super) groups: Vec<Group>,
    /// The cheapest rule of each group at each cost row.
    cheapest: Vec<Vec<f64>>,
    pub(super) shapes: Vec<Shape>,
    /// Shape ids per nonterminal, in bank order.
    pub(super) by_type: Vec<Vec<u32>>,
    /// Shapes added by the last step (or the leaves, at first).
    pub(super) fresh: Vec<bool>,
}

impl ShapeBank {
    /// An empty bank over `grammar`'s groups under (a copy of) `costs`.
    pub(super) fn new(grammar: &Grammar, costs: &CostModel, root_depth: &[usize]) -> ShapeBank {
        let mut bank = ShapeBank {
            costs: costs.clone(),
            rows: 1,
            root_depth: root_depth.to_vec(),
            groups: groups(grammar),
            cheapest: Vec::new(),
            shapes: Vec::new(),
            by_type: vec![Vec::new(); grammar.nonterminals().len()],
            fresh: Vec::new(),
        };
        bank.set_costs(costs);
        bank
    }

    /// Replaces the costs, and the bounds of every shape with them.
    pub(super) fn set_costs(&mut self, costs: &CostModel) {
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

    /// The cost row of a node at `depth` (the root at 1): depths past the rows use the last.
    pub(super) fn row(&self, depth: usize) -> usize {
        depth.min(self.rows) - 1
    }

    /// The cost of `rule` at a node at `depth`.
    pub(super) fn cost(&self, rule: RuleId, depth: usize) -> f64 {
        self.costs.cost(rule, self.row(depth))
    }

    /// The cheapest rule of `group` at a node at `depth`.
    pub(super) fn cheapest(&self, group: usize, depth: usize) -> f64 {
        self.cheapest[group][self.row(depth)]
    }

    /// The lower bound of `group(children)` at every root depth.
    fn bounds(&self, group: usize, children: &[u32]) -> Vec<f64> {
        (1..=self.rows)
            .map(|d| {
                let below: f64 = children
                    .iter()
                    .map(|&c| self.bound_at(&self.shapes[c as usize], d + 1))
                    .sum();
                self.cheapest(group, d) + below
            })
            .collect()
    }

    /// The lower bound of a kept `shape` with its root at `depth`.
    pub(super) fn bound_at(&self, shape: &Shape, depth: usize) -> f64 {
        shape.bound[self.row(depth)]
    }

    /// Starts a combine step: the shapes the last one added, which the new shapes must use,
    /// and none added yet.
    pub(super) fn take_fresh(&mut self) -> Vec<bool> {
        std::mem::replace(&mut self.fresh, vec![false; self.shapes.len()])
    }

    /// Keeps `shape`, bounded under the current costs, as a fresh shape; its id.
    pub(super) fn add(&mut self, mut shape: Shape) -> u32 {
        let id = self.shapes.len() as u32;
        shape.bound = self.bounds(shape.group, &shape.children);
        self.by_type[self.groups[shape.group].lhs.0 as usize].push(id);
        self.shapes.push(shape);
        self.fresh.push(true);
        id
    }
}

/// SplitMix64's finaliser: a well-mixed hash of `x`.
pub(super) fn mix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// The rule groups of a grammar, in the order of their first rule.
pub(super) fn groups(grammar: &Grammar) -> Vec<Group> {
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
