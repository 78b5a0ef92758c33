//! The beam's emission (point 5 of the [beam](super)): the concrete programs of each kept
//! shape, its cost tensor's cells, merged over the shapes of one combine step in the order
//! the thesis' iterator yields them.

use super::bank::{Shape, ShapeBank};
use tracesynth_grammar::{NonterminalId, RuleId};

/// Costs closer than this are one cost level (HerbSearch's `cost_match_atol`).
const COST_ATOL: f64 = 1e-6;

/// The most programs one shape may have (2^22): a shape with more yields none. The thesis'
/// code builds the same dense cost tensor; no shape of at most 12 nodes of the Karel grammars
/// comes near this.
pub const MAX_CELLS: usize = 1 << 22;

/// One node of a kept shape, in preorder.
#[derive(Debug)]
pub(super) struct Slot {
    /// The group's rules (in grammar order) and their costs at this node's depth.
    options: Vec<(RuleId, f64)>,
    /// Whether the node has a choice (an axis of the cost tensor).
    axis: bool,
    /// Preorder indices of the children.
    pub(super) children: Vec<usize>,
    pub(super) depth: usize,
}

/// The concrete programs of one kept shape: its cost tensor's cells in emission order.
#[derive(Debug)]
struct Expansion {
    lhs: NonterminalId,
    slots: Vec<Slot>,
    /// (cost level, cell), in emission order.
    cells: Vec<(f64, u32)>,
    next: usize,
}

impl Expansion {
    /// The programs of shape `id` of `bank`, costed at its type's root depth.
    fn of(bank: &ShapeBank, id: u32, max_depth: usize) -> Expansion {
        let lhs = bank.groups[bank.shapes[id as usize].group].lhs;
        let mut e = Expansion {
            lhs,
            slots: Vec::new(),
            cells: Vec::new(),
            next: 0,
        };
        let root = bank.root_depth[lhs.0 as usize];
        let mut flat = Flattening {
            bank,
            max_depth,
            slots: &mut e.slots,
        };
        if flat.shape(&bank.shapes[id as usize], root, true) {
            e.order_cells();
        }
        e
    }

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

/// A shape's nodes laid out as slots, in preorder.
struct Flattening<'a> {
    bank: &'a ShapeBank,
    max_depth: usize,
    slots: &'a mut Vec<Slot>,
}

impl Flattening<'_> {
    /// Appends the slots of `s` at `depth`; `false` when a node is left without a choice
    /// among several rules, so that no program of the shape is yielded.
    fn shape(&mut self, s: &Shape, depth: usize, chosen: bool) -> bool {
        let bank = self.bank;
        let rules = &bank.groups[s.group].rules;
        // The thesis' iterator gives a node with children at its max depth no choice, and
        // stops there: nothing below gets one either.
        let axis = chosen && (s.children.is_empty() || depth < self.max_depth);
        if !axis && rules.len() > 1 {
            return false;
        }
        let at = self.slots.len();
        self.slots.push(Slot {
            options: rules.iter().map(|&r| (r, bank.cost(r, depth))).collect(),
            axis,
            children: Vec::new(),
            depth,
        });
        for &c in &s.children {
            let child = self.slots.len();
            if !self.shape(&bank.shapes[c as usize], depth + 1, axis) {
                return false;
            }
            self.slots[at].children.push(child);
        }
        true
    }
}

/// The programs of the shapes one combine step kept, being emitted, and the current one.
#[derive(Debug, Default)]
pub(super) struct Round {
    /// The kept shapes' expansions, in the thesis' heap order.
    expansions: Vec<Expansion>,
    /// The expansion of the current program, and its choice per slot.
    current: Option<usize>,
    choice: Vec<u16>,
}

impl Round {
    /// Starts a round: no shape's programs yet.
    pub(super) fn clear(&mut self) {
        self.expansions.clear();
    }

    /// Adds the programs of kept shape `id` of `bank`.
    pub(super) fn expand(&mut self, bank: &ShapeBank, id: u32, max_depth: usize) {
        self.expansions.push(Expansion::of(bank, id, max_depth));
    }

    /// Makes the round's next program current and returns its cost: the cheapest waiting
    /// cell, the first expansion's on ties. `None` when the round is over.
    pub(super) fn next(&mut self) -> Option<f64> {
        let mut best: Option<(f64, usize, usize)> = None;
        for (e, x) in self.expansions.iter().enumerate() {
            if let Some(&(cost, _)) = x.cells.get(x.next) {
                if best.is_none_or(|b| cost < b.0) {
                    best = Some((cost, x.next, e));
                }
            }
        }
        let Some((_, at, e)) = best else {
            self.current = None;
            return None;
        };
        let (cost, cell) = self.expansions[e].cells[at];
        self.expansions[e].next += 1;
        self.expansions[e].decode(cell, &mut self.choice);
        self.current = Some(e);
        Some(cost)
    }

    fn current(&self) -> &Expansion {
        &self.expansions[self.current.expect("next_candidate returned a program")]
    }

    /// The nonterminal of the current program.
    pub(super) fn lhs(&self) -> NonterminalId {
        self.current().lhs
    }

    /// The current program's node `slot` (in preorder).
    pub(super) fn slot(&self, slot: usize) -> &Slot {
        &self.current().slots[slot]
    }

    /// The rule the current program chose at node `slot`.
    pub(super) fn rule(&self, slot: usize) -> RuleId {
        self.slot(slot).options[self.choice[slot] as usize].0
    }

    /// The current program's number of nodes.
    pub(super) fn size(&self) -> usize {
        self.current().slots.len()
    }
}
