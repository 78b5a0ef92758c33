//! The Karel grammars, and conversion between [`KarelProgram`]s and grammar trees.
//!
//! Two grammar shapes, each with the REPEAT counts of its source:
//!
//! **thesis** (Appendix A of the thesis, 24 rules; REPEAT 1..5). A sequence starts with an
//! action, so `(WHILE(frontIsClear, move); turnLeft)` is not in it:
//! ```text
//! Start = Block
//! Block = Action | (Action; Block) | ControlFlow
//! Action = move | turnLeft | turnRight | pickMarker | putMarker
//! ControlFlow = IF(Condition, Block) | IFELSE(Condition, Block, Block)
//!             | WHILE(Condition, Block) | REPEAT(R=INT, Block)
//! INT = 1 | 2 | 3 | 4 | 5
//! Condition = frontIsClear | leftIsClear | rightIsClear | markersPresent
//!           | noMarkersPresent | NOT(Condition)
//! ```
//!
//! **standard** (the Karel grammar of Bunel et al. and of the `karel` packages): a block is
//! any non-empty sequence of statements and `NOT` applies to a test, once:
//! ```text
//! Start = Stmts
//! Stmts = Stmt | (Stmt; Stmts)
//! Stmt = Action | IF(Cond, Stmts) | IFELSE(Cond, Stmts, Stmts) | WHILE(Cond, Stmts)
//!      | REPEAT(R=INT, Stmts)
//! Action = move | turnLeft | turnRight | pickMarker | putMarker
//! INT = lo | ... | hi
//! Cond = Test | NOT(Test)
//! Test = frontIsClear | leftIsClear | rightIsClear | markersPresent | noMarkersPresent
//! ```
//! Named instances: `karel` (alias `standard`) with REPEAT 0..19 as PyPI `karel` 1.3.0
//! accepts, and `karel-for-synthesis` with REPEAT 2..10 and empty bodies, as Bunel et al.'s
//! runtime accepts. A grammar with empty bodies puts a `Body` between each body position and
//! its statements:
//! ```text
//! Start = Body
//! Body = () | Stmts
//! Stmt = ... | IF(Cond, Body) | IFELSE(Cond, Body, Body) | WHILE(Cond, Body) | REPEAT(R=INT, Body)
//! ```

use crate::language::ast::{Action, Block, Cond, KarelProgram, Stmt, Test};
use crate::language::error::KarelError;
pub use crate::language::rules::GrammarStyle;
use crate::language::rules::{build, kinds, Ids, Kind};
use tracesynth_grammar::{Grammar, Program, RuleId};

/// A Karel grammar: its shape, its REPEAT counts and the generic [`Grammar`] it induces.
///
/// ```
/// use tracesynth_karel::{parse, KarelGrammar};
/// let g = KarelGrammar::by_name("thesis").unwrap();
/// assert_eq!(g.grammar().len(), 24);
/// let p = parse("WHILE(frontIsClear, (move; turnLeft))", &g).unwrap();
/// let tree = g.to_tree(&p).unwrap();
/// assert_eq!(g.from_tree(&tree).unwrap(), p);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct KarelGrammar {
    style: GrammarStyle,
    repeat: (u8, u8),
    empty_blocks: bool,
    grammar: Grammar,
    ids: Ids,
    /// What each rule does when compiling, by rule id.
    kinds: Vec<Kind>,
}

impl KarelGrammar {
    /// The grammar of the given shape with REPEAT counts `lo..=hi`, and empty bodies when
    /// `empty_blocks` (standard shape only).
    pub fn new(
        name: &str,
        style: GrammarStyle,
        (lo, hi): (u8, u8),
        empty_blocks: bool,
    ) -> Result<KarelGrammar, KarelError> {
        if lo > hi {
            return Err(KarelError::invalid(format!(
                "REPEAT range must have lo <= hi, got {lo}..{hi}"
            )));
        }
        if empty_blocks && style == GrammarStyle::Thesis {
            return Err(KarelError::invalid(
                "the thesis grammar has no empty bodies",
            ));
        }
        let (grammar, ids) = build(name, style, lo, hi, empty_blocks);
        let kinds = kinds(style, lo, &grammar, &ids);
        Ok(KarelGrammar {
            style,
            repeat: (lo, hi),
            empty_blocks,
            grammar,
            ids,
            kinds,
        })
    }

    /// The named grammars: `thesis`, `karel` (alias `standard`), `karel-for-synthesis`.
    pub fn by_name(name: &str) -> Result<KarelGrammar, KarelError> {
        match name {
            "thesis" => KarelGrammar::new("thesis", GrammarStyle::Thesis, (1, 5), false),
            "karel" | "standard" => {
                KarelGrammar::new("karel", GrammarStyle::Standard, (0, 19), false)
            }
            "karel-for-synthesis" => {
                KarelGrammar::new("karel-for-synthesis", GrammarStyle::Standard, (2, 10), true)
            }
            _ => Err(KarelError::invalid(format!(
                "unknown grammar {name:?}; known: thesis, karel (standard), karel-for-synthesis"
            ))),
        }
    }

    /// The grammar's name.
    pub fn name(&self) -> &str {
        self.grammar.name()
    }

    /// The grammar's shape.
    pub fn style(&self) -> GrammarStyle {
        self.style
    }

    /// The inclusive range of REPEAT counts.
    pub fn repeat_range(&self) -> (u8, u8) {
        self.repeat
    }

    /// Whether bodies (and the program) may be empty.
    pub fn empty_blocks(&self) -> bool {
        self.empty_blocks
    }

    /// The generic grammar the synthesis engine enumerates.
    pub fn grammar(&self) -> &Grammar {
        &self.grammar
    }

    /// The grammar as the CFG block of the thesis' prompt (Appendix A.1): one `Lhs = rhs`
    /// line per rule, in the surface syntax a program is written in, with the REPEAT counts
    /// as `INT = |(lo:hi)`.
    ///
    /// ```
    /// use tracesynth_karel::KarelGrammar;
    /// let cfg = KarelGrammar::by_name("thesis").unwrap().cfg();
    /// assert!(cfg.starts_with("Start = Block\n\nBlock = Action\nBlock = (Action; Block)\n"));
    /// assert!(cfg.contains("ControlFlow = REPEAT(R=INT, Block)\nINT = |(1:5)\n"));
    /// ```
    pub fn cfg(&self) -> String {
        let (lo, hi) = self.repeat;
        let (block, stmt, cond, test, unit) = match self.style {
            GrammarStyle::Thesis => ("Block", "ControlFlow", "Condition", "Condition", "Action"),
            GrammarStyle::Standard => ("Stmts", "Stmt", "Cond", "Test", "Stmt"),
        };
        let body = if self.empty_blocks { "Body" } else { block };
        let mut out = format!("Start = {body}\n\n");
        if self.empty_blocks {
            out += &format!("Body = ()\nBody = {block}\n\n");
        }
        out += &format!("{block} = {unit}\n{block} = ({unit}; {block})\n");
        out += &match self.style {
            GrammarStyle::Thesis => format!("{block} = {stmt}\n\n"),
            GrammarStyle::Standard => format!("{stmt} = Action\n\n"),
        };
        for a in Action::ALL {
            out += &format!("Action = {}\n", a.name());
        }
        out += &format!(
            "\n{stmt} = IF({cond}, {body})\n{stmt} = IFELSE({cond}, {body}, {body})\n\
             {stmt} = WHILE({cond}, {body})\n{stmt} = REPEAT(R=INT, {body})\nINT = |({lo}:{hi})\n\n"
        );
        if self.style == GrammarStyle::Standard {
            out += &format!("{cond} = {test}\n{cond} = NOT({test})\n");
        }
        for t in Test::ALL {
            out += &format!("{test} = {}\n", t.name());
        }
        if self.style == GrammarStyle::Thesis {
            out += "Condition = NOT(Condition)\n";
        }
        out
    }

    /// What `rule` does when compiling ([`KarelGrammar::compose`]).
    pub(crate) fn kind(&self, rule: RuleId) -> Kind {
        self.kinds[rule.0 as usize]
    }

    /// Checks that `program` belongs to this grammar, with a message saying where it does not.
    pub fn validate(&self, program: &KarelProgram) -> Result<(), KarelError> {
        self.to_tree(program).map(drop)
    }

    /// The derivation tree of `program` in this grammar.
    pub fn to_tree(&self, program: &KarelProgram) -> Result<Program, KarelError> {
        Ok(Program::new(
            self.ids.start,
            vec![self.body(&program.body)?],
        ))
    }

    /// The program a derivation tree of this grammar denotes.
    pub fn from_tree(&self, tree: &Program) -> Result<KarelProgram, KarelError> {
        self.grammar
            .check(tree)
            .map_err(|e| KarelError::invalid(format!("not a {} tree: {e}", self.name())))?;
        Ok(KarelProgram {
            body: self.read_body(&tree.children[0])?,
        })
    }

    /// The tree of a body position: a `Body` in grammars with empty bodies, else a block.
    fn body(&self, stmts: &[Stmt]) -> Result<Program, KarelError> {
        match (self.ids.body, stmts) {
            (Some((empty, _)), []) => Ok(Program::leaf(empty)),
            (Some((_, nonempty)), _) => Ok(Program::new(nonempty, vec![self.block(stmts)?])),
            (None, _) => self.block(stmts),
        }
    }

    fn block(&self, stmts: &[Stmt]) -> Result<Program, KarelError> {
        let ids = &self.ids;
        match stmts {
            [] => Err(KarelError::invalid(format!(
                "the {} grammar has no empty bodies",
                self.name()
            ))),
            [only] => {
                let rule = match (self.style, only) {
                    (GrammarStyle::Thesis, Stmt::Action(_)) | (GrammarStyle::Standard, _) => {
                        ids.single
                    }
                    (GrammarStyle::Thesis, _) => ids.wrap,
                };
                Ok(Program::new(rule, vec![self.stmt(only)?]))
            }
            [first, rest @ ..] => {
                if self.style == GrammarStyle::Thesis && !matches!(first, Stmt::Action(_)) {
                    return Err(KarelError::invalid(
                        "in the thesis grammar a sequence must start with an action (Block = (Action; Block))",
                    ));
                }
                Ok(Program::new(
                    ids.seq,
                    vec![self.stmt(first)?, self.block(rest)?],
                ))
            }
        }
    }

    /// The tree of one statement: an `Action` or `ControlFlow` (thesis), a `Stmt` (standard).
    fn stmt(&self, stmt: &Stmt) -> Result<Program, KarelError> {
        let ids = &self.ids;
        Ok(match stmt {
            Stmt::Action(a) => {
                let leaf = Program::leaf(ids.actions[*a as usize]);
                match self.style {
                    GrammarStyle::Thesis => leaf,
                    GrammarStyle::Standard => Program::new(ids.wrap, vec![leaf]),
                }
            }
            Stmt::If(c, b) => Program::new(ids.if_, vec![self.cond(c)?, self.body(b)?]),
            Stmt::IfElse(c, t, e) => Program::new(
                ids.ifelse,
                vec![self.cond(c)?, self.body(t)?, self.body(e)?],
            ),
            Stmt::While(c, b) => Program::new(ids.while_, vec![self.cond(c)?, self.body(b)?]),
            Stmt::Repeat(n, b) => Program::new(ids.repeat, vec![self.int(*n)?, self.body(b)?]),
        })
    }

    fn int(&self, n: u8) -> Result<Program, KarelError> {
        let (lo, hi) = self.repeat;
        if !(lo..=hi).contains(&n) {
            return Err(KarelError::invalid(format!(
                "REPEAT count {n} is outside {lo}..{hi} of the {} grammar",
                self.name()
            )));
        }
        Ok(Program::leaf(self.ids.ints[(n - lo) as usize]))
    }

    fn cond(&self, c: &Cond) -> Result<Program, KarelError> {
        let test = Program::leaf(self.ids.tests[c.test as usize]);
        match (self.style, c.negations) {
            (GrammarStyle::Thesis, n) => {
                Ok((0..n).fold(test, |inner, _| Program::new(self.ids.not, vec![inner])))
            }
            (GrammarStyle::Standard, 0) => Ok(Program::new(self.ids.cond_test, vec![test])),
            (GrammarStyle::Standard, 1) => Ok(Program::new(self.ids.not, vec![test])),
            (GrammarStyle::Standard, _) => Err(KarelError::invalid(format!(
                "the {} grammar allows NOT only on a test, not nested",
                self.name()
            ))),
        }
    }

    /// The statements of a checked body-position tree.
    fn read_body(&self, tree: &Program) -> Result<Block, KarelError> {
        let mut out = Vec::new();
        match self.ids.body {
            Some((empty, _)) if tree.rule == empty => {}
            Some(_) => self.read_block(&tree.children[0], &mut out)?,
            None => self.read_block(tree, &mut out)?,
        }
        Ok(out)
    }

    /// Appends the statements of a checked `Block`/`Stmts` tree to `out`.
    fn read_block(&self, tree: &Program, out: &mut Block) -> Result<(), KarelError> {
        let mut node = tree;
        while node.rule == self.ids.seq {
            out.push(self.read_stmt(&node.children[0])?);
            node = &node.children[1];
        }
        out.push(self.read_stmt(&node.children[0])?);
        Ok(())
    }

    fn read_stmt(&self, tree: &Program) -> Result<Stmt, KarelError> {
        let ids = &self.ids;
        let tree = if tree.rule == ids.wrap {
            &tree.children[0]
        } else {
            tree
        };
        if let Some(a) = ids.actions.iter().position(|&r| r == tree.rule) {
            return Ok(Stmt::Action(Action::ALL[a]));
        }
        let body = |i: usize| self.read_body(&tree.children[i]);
        let r = tree.rule;
        if r == ids.repeat {
            let n = ids
                .ints
                .iter()
                .position(|&i| i == tree.children[0].rule)
                .unwrap_or(0);
            return Ok(Stmt::Repeat(self.repeat.0 + n as u8, body(1)?));
        }
        let cond = self.read_cond(&tree.children[0])?;
        Ok(if r == ids.if_ {
            Stmt::If(cond, body(1)?)
        } else if r == ids.ifelse {
            Stmt::IfElse(cond, body(1)?, body(2)?)
        } else {
            Stmt::While(cond, body(1)?)
        })
    }

    fn read_cond(&self, tree: &Program) -> Result<Cond, KarelError> {
        let mut node = tree;
        let mut negations = 0u8;
        while node.rule == self.ids.not
            || (node.rule == self.ids.cond_test && self.style == GrammarStyle::Standard)
        {
            if node.rule == self.ids.not {
                negations = negations
                    .checked_add(1)
                    .ok_or_else(|| KarelError::invalid("a condition may have at most 255 NOTs"))?;
            }
            node = &node.children[0];
        }
        let t = self
            .ids
            .tests
            .iter()
            .position(|&r| r == node.rule)
            .unwrap_or(0);
        Ok(Cond {
            test: Test::ALL[t],
            negations,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thesis_grammar_has_the_24_rules_of_appendix_a() {
        let g = KarelGrammar::by_name("thesis").unwrap();
        let names: Vec<&str> = g
            .grammar()
            .rules()
            .iter()
            .map(|r| r.name.as_str())
            .collect();
        assert_eq!(names.len(), 24);
        for n in [
            "Start",
            "Block=Action",
            "Block=(Action; Block)",
            "Block=ControlFlow",
            "move",
            "IFELSE",
            "R=1",
            "R=5",
            "NOT",
            "noMarkersPresent",
        ] {
            assert!(names.contains(&n), "{n} missing from {names:?}");
        }
    }

    #[test]
    fn standard_grammars_count_repeat_as_their_sources() {
        let k = KarelGrammar::by_name("karel").unwrap();
        let b = KarelGrammar::by_name("karel-for-synthesis").unwrap();
        assert_eq!(k.repeat_range(), (0, 19));
        assert_eq!(b.repeat_range(), (2, 10));
        // Start, 2 Stmts, Stmt=Action + 4 control, 5 actions, ints, Cond=Test + NOT, 5 tests.
        assert_eq!(k.grammar().len(), 1 + 2 + 5 + 5 + 20 + 2 + 5);
        // ... and two Body rules for the empty bodies Bunel et al.'s runtime allows.
        assert_eq!(b.grammar().len(), 1 + 2 + 5 + 5 + 9 + 2 + 5 + 2);
        assert!(b.empty_blocks() && !k.empty_blocks());
    }

    #[test]
    fn thesis_rejects_a_sequence_starting_with_control_flow() {
        let g = KarelGrammar::by_name("thesis").unwrap();
        let p = KarelProgram {
            body: vec![
                Stmt::While(
                    Cond::test(Test::FrontIsClear),
                    vec![Stmt::Action(Action::Move)],
                ),
                Stmt::Action(Action::TurnLeft),
            ],
        };
        assert!(g.validate(&p).is_err());
        assert!(KarelGrammar::by_name("karel").unwrap().validate(&p).is_ok());
    }

    #[test]
    fn unknown_grammar_names_are_rejected() {
        assert!(KarelGrammar::by_name("Thesis").is_err());
    }
}
