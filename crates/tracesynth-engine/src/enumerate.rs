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
//! predecessor and is offered once, without a set of those seen. A successor whose child
//! item is not made within a few steps of that child stream (`EAGER_STEPS`) waits under a
//! lower bound, the cost of that child stream's cheapest
//! waiting combination (costs only grow), and when it comes up that child stream takes one
//! step and the successor goes back under its new bound or exact cost: a child makes an item
//! only when a combination needs it, which matters when the [`Admit`] hook leaves many
//! programs out (with equivalence, a stream's next item can take millions of equivalent
//! subprograms that its parent never needs). Candidates for the
//! whole program are the stream `(Start, 0)`, so they come out in exactly nondecreasing
//! float cost, with no discretisation into cost levels.
//!
//! Depths bound the streams: a program of depth at most `max_depth` (a single node has
//! depth 1, as `tracesynth_grammar` counts it) has, at offset `o`, subtrees of depth at most
//! `max_depth - o`, so every stream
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

/// Decides which produced programs join the bank: the hook through which a search compiles
/// each program from its children as it is made, and prunes equivalent ones.
pub trait Admit {
    /// Called once for each program the enumerator produces for stream `(lhs, offset)`
    /// before it joins the stream: `rule` over, for each child position `i`, item
    /// `children[i]` of the stream of the rule's `i`-th child nonterminal at `offset + 1`.
    /// Returning `false` leaves it out: it is then neither a candidate nor a child of later
    /// programs (successor combinations are still offered, so nothing behind it is lost).
    fn admit(&mut self, lhs: NonterminalId, offset: usize, rule: RuleId, children: &[u32]) -> bool;

    /// Whether the admitter has stopped the enumeration (a limit of its own fired): every
    /// stream then reports that it has no more programs. The default never stops.
    fn halted(&self) -> bool {
        false
    }
}

/// Admits every program.
#[derive(Clone, Copy, Debug, Default)]
pub struct AdmitAll;

impl Admit for AdmitAll {
    fn admit(&mut self, _: NonterminalId, _: usize, _: RuleId, _: &[u32]) -> bool {
        true
    }
}

/// One program of a stream: a rule over items of the child streams one offset deeper, whose
/// indices are `Stream::kids[at..at + arity]`.
#[derive(Clone, Copy, Debug)]
struct Item {
    rule: RuleId,
    at: usize,
    cost: f64,
    size: u32,
}

/// A combination waiting in a stream's frontier; its child indices are
/// `Stream::pending[at..at + arity]`, and `order` (when it was offered) breaks ties.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    /// The exact cost, or a lower bound while a child item is not yet produced.
    cost: f64,
    rule: RuleId,
    order: u64,
    at: usize,
    exact: bool,
}

/// The steps a child stream takes toward an item a combination asks about before the
/// combination waits under a bound instead: a stream that admits what it makes has its
/// item after a step or two, and making it at once saves the combination a trip through the
/// frontier (waiting for every child cost Karel's unpruned searches 1.3 to 1.8 times their
/// time); one whose next item takes millions of steps is stopped after these few.
const EAGER_STEPS: usize = 4;

/// What one step of a stream did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Stepped {
    /// An item joined the stream.
    Produced,
    /// A combination was left out or had its bound raised.
    Progressed,
    /// The stream has no more items.
    Exhausted,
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
    /// Reversed, so that `BinaryHeap` pops the cheapest first (then lowest rule, then first
    /// offered).
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .cost
            .total_cmp(&self.cost)
            .then_with(|| other.rule.cmp(&self.rule))
            .then_with(|| other.order.cmp(&self.order))
    }
}

/// The programs rooted at one nonterminal, at one root offset, in cost order. Child indices
/// live in two pools that only grow, so producing an item allocates nothing once they have
/// grown.
#[derive(Debug, Default)]
struct Stream {
    started: bool,
    items: Vec<Item>,
    kids: Vec<u32>,
    frontier: BinaryHeap<Candidate>,
    pending: Vec<u32>,
    offered: u64,
}

/// Enumerates the programs of a grammar in nondecreasing cost under a [`CostModel`].
///
/// As an iterator it yields `(program, cost)`; a search that compiles programs as they are
/// made uses [`Enumerator::next_candidate`] and an [`Admit`] hook instead, and never builds a
/// tree. See the [module documentation](self) for how depth-aware costs are charged exactly.
#[derive(Debug)]
pub struct Enumerator<'a, A: Admit = AdmitAll> {
    grammar: &'a Grammar,
    costs: CostModel,
    max_depth: usize,
    max_size: usize,
    /// The dearest finite rule cost at any depth: a program of cost `c` has at least
    /// `c / dearest` nodes, so a stream whose cheapest waiting combination costs more than
    /// `max_size` times it holds no program within the size limit.
    dearest: f64,
    /// `streams[offset][nonterminal]`.
    streams: Vec<Vec<Stream>>,
    next_root: usize,
    admit: A,
    /// Child indices being worked on, per offset (producing an item can produce items of
    /// deeper streams, never of its own offset), reused so that producing allocates nothing.
    scratch: Vec<Vec<u32>>,
}

impl<'a> Enumerator<'a> {
    /// Enumerates programs from the start symbol of depth at most `max_depth` and at most
    /// `max_size` nodes, under (a copy of) `costs`.
    pub fn new(
        grammar: &'a Grammar,
        costs: &CostModel,
        max_depth: usize,
        max_size: usize,
    ) -> Enumerator<'a> {
        Enumerator::with_admit(grammar, costs, max_depth, max_size, AdmitAll)
    }
}

impl<'a, A: Admit> Enumerator<'a, A> {
    /// [`Enumerator::new`], asking `admit` about every program before it joins the bank.
    pub fn with_admit(
        grammar: &'a Grammar,
        costs: &CostModel,
        max_depth: usize,
        max_size: usize,
        admit: A,
    ) -> Enumerator<'a, A> {
        let streams = (0..max_depth)
            .map(|_| {
                (0..grammar.nonterminals().len())
                    .map(|_| Stream::default())
                    .collect()
            })
            .collect();
        let dearest = (0..grammar.len())
            .flat_map(|r| (0..max_depth).map(move |d| costs.cost(RuleId(r as u16), d)))
            .filter(|c| c.is_finite())
            .fold(0.0, f64::max);
        Enumerator {
            grammar,
            dearest,
            costs: costs.clone(),
            max_depth,
            max_size,
            streams,
            next_root: 0,
            admit,
            scratch: vec![Vec::new(); max_depth],
        }
    }

    /// The hook.
    pub fn admitter(&self) -> &A {
        &self.admit
    }

    /// The next whole program: its index in the stream `(start, 0)` and its cost.
    pub fn next_candidate(&mut self) -> Option<(usize, f64)> {
        let cost = self.item(self.grammar.start(), 0, self.next_root)?;
        self.next_root += 1;
        Some((self.next_root - 1, cost))
    }

    /// The tree of whole program `index` (from [`Enumerator::next_candidate`]).
    pub fn program(&self, index: usize) -> Program {
        self.tree(self.grammar.start(), 0, index)
    }

    /// The number of nodes of whole program `index`.
    pub fn size(&self, index: usize) -> usize {
        self.stream(self.grammar.start(), 0).items[index].size as usize
    }

    /// Replaces `out` with the (rule, node depth) of every node of whole program `index`.
    pub fn nodes(&self, index: usize, out: &mut Vec<(RuleId, usize)>) {
        out.clear();
        self.collect_nodes(self.grammar.start(), 0, index, out);
    }

    fn collect_nodes(
        &self,
        lhs: NonterminalId,
        offset: usize,
        index: usize,
        out: &mut Vec<(RuleId, usize)>,
    ) {
        let stream = self.stream(lhs, offset);
        let item = stream.items[index];
        out.push((item.rule, offset));
        let rhs = &self.grammar.rule(item.rule).children;
        for (i, nt) in rhs.iter().enumerate() {
            let child = stream.kids[item.at + i] as usize;
            self.collect_nodes(*nt, offset + 1, child, out);
        }
    }

    fn stream(&self, lhs: NonterminalId, offset: usize) -> &Stream {
        &self.streams[offset][lhs.0 as usize]
    }

    fn stream_mut(&mut self, lhs: NonterminalId, offset: usize) -> &mut Stream {
        &mut self.streams[offset][lhs.0 as usize]
    }

    /// The cost of item `index` of stream `(lhs, offset)`, producing it if needed; `None` past
    /// the end.
    fn item(&mut self, lhs: NonterminalId, offset: usize, index: usize) -> Option<f64> {
        if offset >= self.max_depth {
            return None;
        }
        while self.stream(lhs, offset).items.len() <= index {
            if !self.produce(lhs, offset) {
                return None;
            }
        }
        Some(self.stream(lhs, offset).items[index].cost)
    }

    /// Moves the cheapest admissible candidate of a stream into its items; `false` when the
    /// stream is exhausted.
    fn produce(&mut self, lhs: NonterminalId, offset: usize) -> bool {
        loop {
            match self.step(lhs, offset) {
                Stepped::Produced => return true,
                Stepped::Exhausted => return false,
                Stepped::Progressed => {}
            }
        }
    }

    /// Offers a stream's first combinations (every child index 0), once.
    fn start(&mut self, lhs: NonterminalId, offset: usize) {
        if self.stream(lhs, offset).started {
            return;
        }
        self.stream_mut(lhs, offset).started = true;
        let mut zeros = std::mem::take(&mut self.scratch[offset]);
        for &rule in self.grammar.rules_for(lhs) {
            zeros.clear();
            zeros.resize(self.grammar.rule(rule).children.len(), 0);
            self.offer(lhs, offset, rule, &zeros, None);
        }
        self.scratch[offset] = zeros;
    }

    /// Pops a stream's cheapest waiting combination: an exact one is offered its successors
    /// and asked to join the stream; one with a bound has a waiting child stream stepped once
    /// and goes back with its new bound.
    fn step(&mut self, lhs: NonterminalId, offset: usize) -> Stepped {
        self.start(lhs, offset);
        if self.admit.halted() {
            return Stepped::Exhausted;
        }
        let Some(best) = self.stream_mut(lhs, offset).frontier.pop() else {
            return Stepped::Exhausted;
        };
        // Costs (and bounds) only grow from here, so every program left is too large.
        if best.cost > (self.max_size as f64 + 0.5) * self.dearest {
            self.stream_mut(lhs, offset).frontier.clear();
            return Stepped::Exhausted;
        }
        let arity = self.grammar.rule(best.rule).children.len();
        let mut children = std::mem::take(&mut self.scratch[offset]);
        children.clear();
        children.extend_from_slice(&self.stream(lhs, offset).pending[best.at..best.at + arity]);
        let stepped = if best.exact {
            self.take(lhs, offset, best.rule, &mut children)
        } else {
            self.refine(lhs, offset, best, &children);
            Stepped::Progressed
        };
        self.scratch[offset] = children;
        stepped
    }

    /// Offers the successors of an exact combination and asks the hook to admit it.
    fn take(
        &mut self,
        lhs: NonterminalId,
        offset: usize,
        rule: RuleId,
        children: &mut [u32],
    ) -> Stepped {
        let arity = children.len();
        let last_nonzero = children.iter().rposition(|&i| i > 0).unwrap_or(0);
        for j in last_nonzero..arity {
            children[j] += 1;
            self.offer(lhs, offset, rule, children, None);
            children[j] -= 1;
        }
        let size = 1 + self.child_sizes(rule, offset, children);
        if size > self.max_size || !self.admit.admit(lhs, offset, rule, children) {
            return Stepped::Progressed;
        }
        let cost = self.exact_cost(rule, offset, children);
        let stream = self.stream_mut(lhs, offset);
        let at = stream.kids.len();
        stream.kids.extend_from_slice(children);
        stream.items.push(Item {
            rule,
            at,
            cost,
            size: size as u32,
        });
        Stepped::Produced
    }

    /// Steps the first child stream whose item a bounded combination waits for (the child
    /// then has that item, or a higher bound, or none), and offers the combination again
    /// under its first offer's place in the tie order.
    fn refine(&mut self, lhs: NonterminalId, offset: usize, waiting: Candidate, children: &[u32]) {
        let rhs = &self.grammar.rule(waiting.rule).children;
        let missing = rhs
            .iter()
            .zip(children)
            .find(|(nt, &i)| self.stream(**nt, offset + 1).items.len() <= i as usize);
        if let Some((&nt, _)) = missing {
            if self.step(nt, offset + 1) == Stepped::Exhausted {
                // A stream that has stopped has a frontier no more; the bound below says so.
                self.stream_mut(nt, offset + 1).frontier.clear();
            }
        }
        self.offer(lhs, offset, waiting.rule, children, Some(waiting));
    }

    fn child_sizes(&self, rule: RuleId, offset: usize, children: &[u32]) -> usize {
        let rhs = &self.grammar.rule(rule).children;
        rhs.iter()
            .zip(children)
            .map(|(nt, &i)| self.stream(*nt, offset + 1).items[i as usize].size as usize)
            .sum()
    }

    /// The cost of `rule` over child items that all exist.
    fn exact_cost(&self, rule: RuleId, offset: usize, children: &[u32]) -> f64 {
        let rhs = &self.grammar.rule(rule).children;
        let mut cost = self.costs.cost(rule, offset);
        for (nt, &i) in rhs.iter().zip(children) {
            cost += self.stream(*nt, offset + 1).items[i as usize].cost;
        }
        cost
    }

    /// What item `index` of stream `(lhs, offset)` costs, producing it only if
    /// `EAGER_STEPS` steps do: its cost and `true` when it exists, else a lower bound (the
    /// cheapest waiting combination's, as costs only grow) and `false`; `None` when the
    /// stream can have no such item.
    fn bound(&mut self, lhs: NonterminalId, offset: usize, index: usize) -> Option<(f64, bool)> {
        if offset >= self.max_depth {
            return None;
        }
        self.start(lhs, offset);
        for _ in 0..EAGER_STEPS {
            if self.stream(lhs, offset).items.len() > index {
                break;
            }
            if self.step(lhs, offset) == Stepped::Exhausted {
                return None;
            }
        }
        let stream = self.stream(lhs, offset);
        match stream.items.get(index) {
            Some(item) => Some((item.cost, true)),
            None => stream.frontier.peek().map(|c| (c.cost, false)),
        }
    }

    /// Puts `rule` over child items `children` into the frontier, under its exact cost when
    /// all children exist, else under a lower bound that [`Enumerator::refine`] raises when
    /// the combination comes up (so no child stream is made to produce an item before a
    /// combination needs it: producing one item can mean trying many equivalent
    /// subprograms). `again` is the same combination offered before, whose place it keeps.
    fn offer(
        &mut self,
        lhs: NonterminalId,
        offset: usize,
        rule: RuleId,
        children: &[u32],
        again: Option<Candidate>,
    ) {
        let grammar = self.grammar;
        let mut cost = self.costs.cost(rule, offset);
        let mut exact = true;
        for (nt, &i) in grammar.rule(rule).children.iter().zip(children) {
            match self.bound(*nt, offset + 1, i as usize) {
                Some((c, known)) => {
                    cost += c;
                    exact &= known;
                }
                None => return,
            }
        }
        if !cost.is_finite() {
            return;
        }
        let stream = self.stream_mut(lhs, offset);
        let candidate = match again {
            Some(c) => Candidate { cost, exact, ..c },
            None => {
                let at = stream.pending.len();
                stream.pending.extend_from_slice(children);
                stream.offered += 1;
                Candidate {
                    cost,
                    rule,
                    order: stream.offered - 1,
                    at,
                    exact,
                }
            }
        };
        stream.frontier.push(candidate);
    }

    /// The program tree of item `index` of stream `(lhs, offset)`.
    fn tree(&self, lhs: NonterminalId, offset: usize, index: usize) -> Program {
        let stream = self.stream(lhs, offset);
        let item = stream.items[index];
        let rhs = &self.grammar.rule(item.rule).children;
        let children = rhs
            .iter()
            .enumerate()
            .map(|(i, nt)| {
                let child = stream.kids[item.at + i] as usize;
                self.tree(*nt, offset + 1, child)
            })
            .collect();
        Program::new(item.rule, children)
    }
}

impl<A: Admit> Iterator for Enumerator<'_, A> {
    type Item = (Program, f64);

    fn next(&mut self) -> Option<(Program, f64)> {
        let (index, cost) = self.next_candidate()?;
        Some((self.program(index), cost))
    }
}

#[cfg(test)]
mod tests;
