//! The thesis' beam: bottom-up enumeration over program *shapes*, keeping the best few new
//! shapes at each combine step, as the thesis' code has it.
//!
//! The thesis' method (its Chapter 5) enumerates programs bottom-up under depth-aware costs;
//! its code does so over shapes, with a beam, in `DepthCostBasedBottomUpIterator`
//! (`src/depth_based_synthesis.jl` of rutgerklaassen/HYSYNTH_julia, commit fa18c5c8, on
//! HerbSearch's cost bank) driven by `src/main.jl`. This module reproduces that code point by
//! point, each point pinned by a test; points 1 to 4 are the combine step over the bank of
//! shapes, point 5 the emission of their programs, each in a file of its own beside this one:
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
//! How the driver counts these programs is the search's: every program yielded is a step, a
//! program printed like an earlier one is counted and skipped, and the one that reaches the
//! budget is counted but not run ([`search_with`](crate::search_with)).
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

mod bank;
mod combine;
mod emit;
#[cfg(test)]
mod tests;

use self::bank::ShapeBank;
pub use self::combine::ShapeBeam;
use self::combine::{combine, leaves, Proposal};
use self::emit::Round;
pub use self::emit::MAX_CELLS;
use crate::cost::CostModel;
use tracesynth_grammar::{Grammar, NonterminalId, Program, RuleId};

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

/// Enumerates programs with the thesis' shape beam; see the [module documentation](self).
#[derive(Debug)]
pub struct ShapeEnumerator {
    bank: ShapeBank,
    beam: ShapeBeam,
    max_depth: usize,
    max_size: usize,
    /// The programs of the shapes the last step kept, being emitted.
    round: Round,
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
            bank: ShapeBank::new(grammar, costs, root_depth),
            beam,
            max_depth,
            max_size,
            round: Round::default(),
        };
        let leaves = leaves(&e.bank, &beam, max_size);
        e.keep(leaves);
        e
    }

    /// Replaces the costs: later combine steps rank by them and later kept shapes' programs
    /// are costed by them (the thesis' immediate Probe update).
    pub fn set_costs(&mut self, costs: &CostModel) {
        self.bank.set_costs(costs);
    }

    /// Makes the next program current and returns its cost; `None` when a combine step kept
    /// no shape.
    pub fn next_candidate(&mut self) -> Option<f64> {
        loop {
            if let Some(cost) = self.round.next() {
                return Some(cost);
            }
            if !self.combine() {
                return None;
            }
        }
    }

    /// The nonterminal of the current program.
    pub fn lhs(&self) -> NonterminalId {
        self.round.lhs()
    }

    /// The current program's tree.
    pub fn program(&self) -> Program {
        self.tree(0)
    }

    fn tree(&self, slot: usize) -> Program {
        let children = self
            .round
            .slot(slot)
            .children
            .iter()
            .map(|&c| self.tree(c))
            .collect();
        Program::new(self.round.rule(slot), children)
    }

    /// The current program's nodes in preorder: (rule, node depth, preorder indices of its
    /// children), the depth counted from the shape's root depth.
    pub fn nodes(&self) -> impl Iterator<Item = (RuleId, usize, &[usize])> {
        (0..self.size()).map(|i| self.node(i))
    }

    /// Node `i` (in preorder) of the current program: its rule, depth and children.
    pub fn node(&self, i: usize) -> (RuleId, usize, &[usize]) {
        let slot = self.round.slot(i);
        (self.round.rule(i), slot.depth, slot.children.as_slice())
    }

    /// The current program's number of nodes.
    pub fn size(&self) -> usize {
        self.round.size()
    }

    /// One combine step: keeps the best `width` admissible parent shapes with a new child.
    /// `false` when it kept none.
    fn combine(&mut self) -> bool {
        let fresh = self.bank.take_fresh();
        let best = combine(&self.bank, &self.beam, self.max_size, &fresh);
        if best.is_empty() {
            return false;
        }
        self.keep(best);
        true
    }

    /// Adds the kept proposals (best first) to the bank as the new shapes, in the order the
    /// thesis' heap gives them up (worst first), and makes their programs the next round.
    fn keep(&mut self, kept: Vec<Proposal>) {
        self.round.clear();
        for p in kept.into_iter().rev() {
            let id = self.bank.add(p.shape);
            self.round.expand(&self.bank, id, self.max_depth);
        }
    }
}
