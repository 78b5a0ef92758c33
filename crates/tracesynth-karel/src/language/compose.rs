//! Building flat code from grammar rules, one rule at a time: how the synthesis engine
//! compiles a candidate from its already-compiled children without building a tree.

use crate::language::ast::{Action, Cond};
use crate::language::code::Op;
use crate::language::grammar::KarelGrammar;
use crate::language::rules::Kind;
use tracesynth_grammar::{NonterminalId, RuleId};

/// A compiled part of a Karel program, as the engine's bank keeps it: the code of a block or
/// statement (a range of a shared code buffer), or the value of an action, condition or count.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Part {
    /// Code: `len` ops from `start` of the buffer.
    Code {
        /// The first op.
        start: u32,
        /// How many ops.
        len: u32,
    },
    /// An `Action` that is not yet a statement.
    Action(Action),
    /// A condition.
    Cond(Cond),
    /// A REPEAT count.
    Count(u8),
}

impl Part {
    /// The ops of a code part (empty for the others).
    pub fn code<'a>(&self, buffer: &'a [Op]) -> &'a [Op] {
        match *self {
            Part::Code { start, len } => &buffer[start as usize..(start + len) as usize],
            _ => &[],
        }
    }
}

impl KarelGrammar {
    /// Compiles `rule` over its children's parts, appending any new code to `buffer`.
    ///
    /// `None` when the children do not fit the rule (parts made for another rule, or a 256th
    /// `NOT`), or the buffer would pass 2^32 ops.
    ///
    /// ```
    /// use tracesynth_karel::{parse, KarelGrammar, Part};
    /// use tracesynth_grammar::Program;
    /// let g = KarelGrammar::by_name("thesis").unwrap();
    /// let tree = g.to_tree(&parse("(move; IF(frontIsClear, turnLeft))", &g).unwrap()).unwrap();
    /// fn build(g: &KarelGrammar, t: &Program, buffer: &mut Vec<tracesynth_karel::Op>) -> Part {
    ///     let kids: Vec<Part> = t.children.iter().map(|c| build(g, c, buffer)).collect();
    ///     g.compose(t.rule, &kids, buffer).unwrap()
    /// }
    /// let mut buffer = Vec::new();
    /// let part = build(&g, &tree, &mut buffer);
    /// let program = parse("(move; IF(frontIsClear, turnLeft))", &g).unwrap();
    /// assert_eq!(part.code(&buffer), &program.compile()[..]);
    /// ```
    pub fn compose(&self, rule: RuleId, children: &[Part], buffer: &mut Vec<Op>) -> Option<Part> {
        let start = u32::try_from(buffer.len()).ok()?;
        let body = |part: Part, buffer: &mut Vec<Op>| -> Option<u32> {
            match part {
                Part::Code { start, len } => {
                    let from = start as usize;
                    buffer.extend_from_within(from..from + len as usize);
                    Some(len)
                }
                Part::Action(a) => {
                    buffer.push(Op::Act(a));
                    Some(1)
                }
                _ => None,
            }
        };
        let cond = |i: usize| match children.get(i) {
            Some(Part::Cond(c)) => Some(*c),
            _ => None,
        };
        let head = |buffer: &mut Vec<Op>, op: Op| {
            buffer.push(op);
            buffer.len() - 1
        };
        let part = match self.kind(rule) {
            Kind::Pass => return children.first().copied(),
            Kind::Action(a) => return Some(Part::Action(a)),
            Kind::Count(n) => return Some(Part::Count(n)),
            Kind::Test(t) => return Some(Part::Cond(Cond::test(t))),
            Kind::Empty => return Some(Part::Code { start, len: 0 }),
            Kind::Not => {
                let c = cond(0)?;
                return Some(Part::Cond(Cond {
                    negations: c.negations.checked_add(1)?,
                    ..c
                }));
            }
            Kind::Statement | Kind::Seq => {
                for &child in children {
                    body(child, buffer)?;
                }
                Part::Code { start, len: 0 }
            }
            Kind::If | Kind::While => {
                let c = cond(0)?;
                let at = head(buffer, Op::Act(Action::Move));
                let len = body(*children.get(1)?, buffer)?;
                buffer[at] = if self.kind(rule) == Kind::If {
                    Op::If { cond: c, then: len }
                } else {
                    Op::While { cond: c, body: len }
                };
                Part::Code { start, len: 0 }
            }
            Kind::IfElse => {
                let c = cond(0)?;
                let at = head(buffer, Op::Act(Action::Move));
                let then = body(*children.get(1)?, buffer)?;
                let other = body(*children.get(2)?, buffer)?;
                buffer[at] = Op::IfElse {
                    cond: c,
                    then,
                    other,
                };
                Part::Code { start, len: 0 }
            }
            Kind::Repeat => {
                let Some(Part::Count(times)) = children.first().copied() else {
                    return None;
                };
                let at = head(buffer, Op::Act(Action::Move));
                let len = body(*children.get(1)?, buffer)?;
                buffer[at] = Op::Repeat { times, body: len };
                Part::Code { start, len: 0 }
            }
        };
        let Part::Code { start, .. } = part else {
            return Some(part);
        };
        let len = u32::try_from(buffer.len()).ok()? - start;
        Some(Part::Code { start, len })
    }
}

impl KarelGrammar {
    /// Whether programs of nonterminal `nt` run: blocks, statements and actions do;
    /// conditions and REPEAT counts do not.
    pub fn runs(&self, nt: NonterminalId) -> bool {
        !self
            .grammar()
            .rules_for(nt)
            .iter()
            .any(|&r| matches!(self.kind(r), Kind::Test(_) | Kind::Not | Kind::Count(_)))
    }

    /// Whether `rule` prints as its only child (`Start`, `Block=Action`, `Block=ControlFlow`,
    /// `Cond=Test`, ...).
    pub fn prints_as_child(&self, rule: RuleId) -> bool {
        matches!(self.kind(rule), Kind::Pass | Kind::Statement)
    }
}
