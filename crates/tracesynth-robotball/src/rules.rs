//! The grid DSL's rules: the grammar of the crate docs built once, what each rule does
//! ([`Kind`]), and programs compiled into an [`Arena`] of nodes, which the interpreter, the
//! trace signatures and the [`Domain`](tracesynth_engine::Domain) impl all read.

use crate::{Condition, Primitive};
use tracesynth_grammar::{Grammar, Program, RuleId};

/// What a rule does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Kind {
    /// `Start`, `Sequence = Operation`, `Operation = ...`: its one child.
    Pass,
    /// `(Operation; Sequence)`.
    Seq,
    Prim(Primitive),
    If,
    While,
    Cond(Condition),
}

/// The grid domain: its grammar and interpreter, a [`Domain`](tracesynth_engine::Domain) of
/// the synthesis engine.
#[derive(Clone, Debug)]
pub struct GridDomain {
    pub(crate) grammar: Grammar,
    kinds: Vec<Kind>,
}

impl Default for GridDomain {
    fn default() -> Self {
        GridDomain::new()
    }
}

/// The grid DSL as a generic grammar (21 rules; see the module docs).
pub fn grid_grammar() -> Grammar {
    GridDomain::new().grammar
}

impl GridDomain {
    /// The domain with the grammar of the module docs.
    pub fn new() -> GridDomain {
        let mut g = Grammar::builder("robot-ball-grid", "Start");
        let start = g.nonterminal("Start");
        let seq = g.nonterminal("Sequence");
        let op = g.nonterminal("Operation");
        let tr = g.nonterminal("Transformation");
        let ctrl = g.nonterminal("ControlStatement");
        let cond = g.nonterminal("Condition");
        let mut kinds = vec![Kind::Pass];
        g.rule("Start", start, &[seq]);
        g.rule("Sequence=Operation", seq, &[op]);
        g.rule("Sequence=(Operation; Sequence)", seq, &[op, seq]);
        g.rule("Operation=Transformation", op, &[tr]);
        g.rule("Operation=ControlStatement", op, &[ctrl]);
        kinds.extend([Kind::Pass, Kind::Seq, Kind::Pass, Kind::Pass]);
        for p in Primitive::ALL {
            g.rule(p.name(), tr, &[]);
            kinds.push(Kind::Prim(p));
        }
        g.rule("IF", ctrl, &[cond, seq, seq]);
        g.rule("WHILE", ctrl, &[cond, seq]);
        kinds.extend([Kind::If, Kind::While]);
        for c in Condition::ALL {
            g.rule(c.name(), cond, &[]);
            kinds.push(Kind::Cond(c));
        }
        let grammar = g.build().expect("the grid grammar is productive");
        GridDomain { grammar, kinds }
    }
    pub(crate) fn kind(&self, rule: RuleId) -> Kind {
        self.kinds[rule.0 as usize]
    }

    pub(crate) fn rule(&self, name: &str) -> RuleId {
        let i = self
            .grammar
            .rules()
            .iter()
            .position(|r| r.name == name)
            .expect("a rule of the grid grammar");
        RuleId(i as u16)
    }

    /// A `Sequence` tree of operations, right-nested.
    pub(crate) fn sequence(&self, mut ops: Vec<Program>) -> Program {
        let last = ops.pop().expect("a sequence has an operation");
        let tail = Program::new(self.rule("Sequence=Operation"), vec![last]);
        ops.into_iter().rev().fold(tail, |rest, op| {
            Program::new(self.rule("Sequence=(Operation; Sequence)"), vec![op, rest])
        })
    }
}

/// One compiled rule application: the rule and its children's nodes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Node {
    pub(crate) rule: RuleId,
    pub(crate) kids: [u32; 3],
}

/// Where the grid domain's compiled programs live: one node per rule application.
#[derive(Clone, Debug, Default)]
pub struct Arena {
    pub(crate) nodes: Vec<Node>,
}
