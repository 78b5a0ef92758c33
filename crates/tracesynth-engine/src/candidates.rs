//! Where candidates come from: the exact cost-ordered bank, or the thesis' shape beam.

use crate::bank::{Bank, Halt, Keeping};
use crate::beam::ShapeEnumerator;
use crate::cost::CostModel;
use crate::domain::Domain;
use crate::enumerate::Enumerator;
use crate::hash::ResultHasher;
use crate::limits::Limits;
use crate::options::Options;
use crate::signature::Step;
use std::hash::Hasher;
use std::time::Instant;
use tracesynth_grammar::{Grammar, NonterminalId, Program, RuleId};

/// Where candidates come from: the exact cost-ordered bank, or the thesis' shape beam.
pub(crate) enum Candidates<'p, D: Domain> {
    /// The bank compiles every program it admits; the current candidate is item `index` of
    /// the start stream.
    Exact {
        bank: Enumerator<'p, Bank<'p, D>>,
        index: usize,
    },
    /// Each candidate is compiled afresh into `arena` from its nodes, children first.
    Beam {
        shapes: ShapeEnumerator,
        arena: D::Arena,
        parts: Vec<Option<D::Part>>,
        children: Vec<D::Part>,
    },
}

impl<'p, D: Domain> Candidates<'p, D> {
    pub(crate) fn new(
        domain: &'p D,
        keeping: &Keeping<'p, D::State>,
        costs: &CostModel,
        limits: &Limits,
        options: &Options,
        roots: &[usize],
        started: Instant,
    ) -> Candidates<'p, D> {
        let (grammar, depth, size) = (domain.grammar(), limits.max_depth, limits.max_size);
        match options.beam {
            None => {
                let admit = Bank::new(domain, keeping, limits, started);
                Candidates::Exact {
                    bank: Enumerator::with_admit(grammar, costs, depth, size, admit),
                    index: 0,
                }
            }
            Some(beam) => Candidates::Beam {
                shapes: ShapeEnumerator::new(grammar, costs, depth, size, beam, roots),
                arena: D::Arena::default(),
                parts: Vec::new(),
                children: Vec::new(),
            },
        }
    }

    /// The current candidate's trace signature from each example's input, in a traced bank.
    pub(crate) fn whole_signature(&self) -> Option<&[Step]> {
        match self {
            Candidates::Exact { bank, index } => bank.admitter().whole_signature(*index),
            Candidates::Beam { .. } => None,
        }
    }

    /// The limit that stopped the bank, if one did.
    pub(crate) fn halt(&self) -> Option<Halt> {
        match self {
            Candidates::Exact { bank, .. } => bank.admitter().halt,
            Candidates::Beam { .. } => None,
        }
    }

    /// Whether steps are counted as the thesis' driver counts them (under its beam).
    pub(crate) fn counts_like_the_thesis(&self) -> bool {
        matches!(self, Candidates::Beam { .. })
    }

    /// Makes the next candidate current; its cost.
    pub(crate) fn next(&mut self) -> Option<f64> {
        match self {
            Candidates::Exact { bank, index } => {
                let (i, cost) = bank.next_candidate()?;
                *index = i;
                Some(cost)
            }
            Candidates::Beam { shapes, .. } => shapes.next_candidate(),
        }
    }

    /// Under the beam, a hash of how the current candidate prints: its rules in preorder
    /// without those that print as their child ([`Domain::prints_as_child`]); a rule's arity
    /// is fixed, so the sequence determines the printed tree.
    pub(crate) fn printed(&self, domain: &D) -> Option<u64> {
        let Candidates::Beam { shapes, .. } = self else {
            return None;
        };
        let mut hasher = ResultHasher::default();
        for (rule, _, _) in shapes.nodes() {
            if !domain.prints_as_child(rule) {
                hasher.write_u64(u64::from(rule.0));
            }
        }
        Some(hasher.finish())
    }

    /// Replaces the costs of a beam at once (exact enumeration keeps its costs until a reset).
    pub(crate) fn set_costs(&mut self, costs: &CostModel) {
        if let Candidates::Beam { shapes, .. } = self {
            shapes.set_costs(costs);
        }
    }

    /// The current candidate's arena and part, compiled under the beam from its nodes,
    /// children first (`None` when it did not compile, or its type does not run).
    pub(crate) fn compiled(&mut self, domain: &D) -> (&D::Arena, Option<D::Part>) {
        match self {
            Candidates::Exact { bank, index } => {
                let admitted = bank.admitter();
                let start = admitted.domain.grammar().start();
                (
                    &admitted.arena,
                    Some(admitted.parts[0][start.0 as usize][*index]),
                )
            }
            Candidates::Beam {
                shapes,
                arena,
                parts,
                children,
            } => {
                domain.reset(arena);
                parts.clear();
                parts.resize(shapes.size(), None);
                if domain.runs(shapes.lhs()) {
                    for at in (0..shapes.size()).rev() {
                        let (rule, _, kids) = shapes.node(at);
                        children.clear();
                        children.extend(kids.iter().filter_map(|&k| parts[k]));
                        if children.len() == kids.len() {
                            parts[at] = domain.compose(arena, rule, children);
                        }
                    }
                }
                (arena, parts.first().copied().flatten())
            }
        }
    }

    /// The nonterminal of the current candidate.
    pub(crate) fn lhs(&self, grammar: &Grammar) -> NonterminalId {
        match self {
            Candidates::Exact { .. } => grammar.start(),
            Candidates::Beam { shapes, .. } => shapes.lhs(),
        }
    }

    pub(crate) fn program(&self) -> Program {
        match self {
            Candidates::Exact { bank, index } => bank.program(*index),
            Candidates::Beam { shapes, .. } => shapes.program(),
        }
    }

    /// The current candidate's (rule, cost row) per node: the row of a node at depth `d`
    /// (the root at 1) is `d - 1`.
    pub(crate) fn nodes(&self, out: &mut Vec<(RuleId, usize)>) {
        match self {
            Candidates::Exact { bank, index } => bank.nodes(*index, out),
            Candidates::Beam { shapes, .. } => {
                out.clear();
                out.extend(shapes.nodes().map(|(rule, depth, _)| (rule, depth - 1)));
            }
        }
    }

    pub(crate) fn size(&self) -> usize {
        match self {
            Candidates::Exact { bank, index } => bank.size(*index),
            Candidates::Beam { shapes, .. } => shapes.size(),
        }
    }

    /// Subprograms left out of the bank as equivalent.
    pub(crate) fn pruned(&self) -> u64 {
        match self {
            Candidates::Exact { bank, .. } => bank.admitter().pruned,
            Candidates::Beam { .. } => 0,
        }
    }
}

/// `program`, of nonterminal `lhs`, as a program of the start symbol: under the shortest
/// chain of one-child rules from the start symbol down to `lhs` (`Start(Block=Action(move))`
/// for the action `move`), which changes nothing it does. Returned as it is when there is no
/// such chain.
pub(crate) fn wrapped(grammar: &Grammar, lhs: NonterminalId, program: Program) -> Program {
    // Breadth-first from `lhs` up through the rules that wrap one nonterminal.
    let mut via: Vec<Option<Option<RuleId>>> = vec![None; grammar.nonterminals().len()];
    via[lhs.0 as usize] = Some(None);
    let mut frontier = vec![lhs];
    while !frontier.is_empty() && via[grammar.start().0 as usize].is_none() {
        let mut next = Vec::new();
        for (i, rule) in grammar.rules().iter().enumerate() {
            if let [child] = rule.children[..] {
                if frontier.contains(&child) && via[rule.lhs.0 as usize].is_none() {
                    via[rule.lhs.0 as usize] = Some(Some(RuleId(i as u16)));
                    next.push(rule.lhs);
                }
            }
        }
        frontier = next;
    }
    let mut at = grammar.start();
    let mut chain = Vec::new();
    while let Some(Some(rule)) = via[at.0 as usize] {
        chain.push(rule);
        at = grammar.rule(rule).children[0];
    }
    if at != lhs {
        return program;
    }
    chain
        .into_iter()
        .rev()
        .fold(program, |inner, rule| Program::new(rule, vec![inner]))
}
