//! The beam's combine step (points 2 to 4 of the [beam](super)): every parent shape over the
//! bank with a new child, pruned, ranked by its lower bound on cost, the best few kept; and
//! [`ShapeBeam`], the settings that rule it.

use super::bank::{mix, Shape, ShapeBank};
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;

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

/// A parent shape a combine step ranks: its bound at its type's root depth, its place in the
/// seeded order of ties, and the shape (unbounded, and without children until it is ranked).
#[derive(Debug)]
pub(super) struct Proposal {
    pub(super) bound: f64,
    tie: u64,
    pub(super) shape: Shape,
}

impl Proposal {
    /// Better proposals come first: a lower bound, then an earlier group, then the seeded
    /// order.
    fn order(&self, other: &Proposal) -> Ordering {
        self.bound
            .total_cmp(&other.bound)
            .then(self.shape.group.cmp(&other.shape.group))
            .then(self.tie.cmp(&other.tie))
    }
}

/// The proposal `group(children)`, ranked at its type's root depth.
pub(super) fn proposal(
    bank: &ShapeBank,
    tie_seed: u64,
    group: usize,
    children: &[u32],
) -> Proposal {
    let kids = children.iter().map(|&c| &bank.shapes[c as usize]);
    let key = kids
        .clone()
        .fold(mix(group as u64 + 1), |h, s| mix(h ^ s.key));
    let root = bank.root_depth[bank.groups[group].lhs.0 as usize];
    let below: f64 = kids.clone().map(|s| bank.bound_at(s, root + 1)).sum();
    Proposal {
        bound: bank.cheapest(group, root) + below,
        tie: mix(key ^ mix(tie_seed)),
        shape: Shape {
            group,
            children: Vec::new(),
            depth: 1 + kids.clone().map(|s| s.depth).max().unwrap_or(0),
            nodes: 1 + kids.map(|s| s.nodes).sum::<usize>(),
            key,
            bound: Vec::new(),
        },
    }
}

/// The leaf shapes, one per group without children, best first (none when no shape fits
/// `max_size`).
pub(super) fn leaves(bank: &ShapeBank, beam: &ShapeBeam, max_size: usize) -> Vec<Proposal> {
    let mut leaves: Vec<Proposal> = (0..bank.groups.len())
        .filter(|&g| bank.groups[g].children.is_empty() && max_size > 0)
        .map(|g| proposal(bank, beam.tie_seed, g, &[]))
        .collect();
    leaves.sort_by(Proposal::order);
    leaves
}

/// One combine step over `bank`, whose shapes added by the step before are `fresh`: the best
/// `beam.width` admissible parent shapes with a fresh child, best first (none when every one
/// was pruned).
pub(super) fn combine(
    bank: &ShapeBank,
    beam: &ShapeBeam,
    max_size: usize,
    fresh: &[bool],
) -> Vec<Proposal> {
    let step = Step {
        bank,
        beam,
        max_size,
        fresh,
    };
    let mut best: Vec<Proposal> = Vec::new();
    let mut children = Vec::new();
    for group in 0..bank.groups.len() {
        if !bank.groups[group].children.is_empty() {
            step.propose(group, 0, false, &mut children, &mut best);
        }
    }
    best
}

/// What one combine step ranks over.
struct Step<'a> {
    bank: &'a ShapeBank,
    beam: &'a ShapeBeam,
    max_size: usize,
    fresh: &'a [bool],
}

impl Step<'_> {
    /// Extends `children` (a prefix of the child shapes of `group`) in every way, offering
    /// each full tuple with a new shape to `best`.
    fn propose(
        &self,
        group: usize,
        position: usize,
        any_fresh: bool,
        children: &mut Vec<u32>,
        best: &mut Vec<Proposal>,
    ) {
        let kinds = &self.bank.groups[group].children;
        if position == kinds.len() {
            if any_fresh {
                self.consider(group, children, best);
            }
            return;
        }
        let used: usize = children
            .iter()
            .map(|&c| self.bank.shapes[c as usize].nodes)
            .sum();
        // Every remaining child has a node at least, so this prefix can only grow too big.
        if 1 + used + (kinds.len() - position) > self.max_size {
            return;
        }
        for &shape in &self.bank.by_type[kinds[position].0 as usize] {
            children.push(shape);
            let f = any_fresh || self.fresh[shape as usize];
            self.propose(group, position + 1, f, children, best);
            children.pop();
        }
    }

    /// Ranks `group(children)` among the `width` best proposals if it survives the pruning.
    fn consider(&self, group: usize, children: &[u32], best: &mut Vec<Proposal>) {
        let mut p = proposal(self.bank, self.beam.tie_seed, group, children);
        let (nodes, depth) = (p.shape.nodes, p.shape.depth);
        let crowded = self.beam.nodes_per_depth.is_some_and(|k| nodes > k * depth);
        if nodes > self.max_size || crowded || depth > self.beam.max_shape_depth {
            return;
        }
        let at = best.partition_point(|b| b.order(&p) != Ordering::Greater);
        if at >= self.beam.width || !p.bound.is_finite() {
            return;
        }
        p.shape.children = children.to_vec();
        best.insert(at, p);
        best.truncate(self.beam.width);
    }
}
