//! The rules of a Karel grammar: how each grammar shape is built, the ids of its rules, and
//! what each rule does when compiling ([`Kind`]).
//!
//! The rule table is what conversion (`grammar`) and compilation (`compose`) share: the one
//! reads and writes trees by rule id, the other appends a rule's code from its children's,
//! and neither looks a rule up by name.

use crate::language::ast::{Action, Test};
use serde::{Deserialize, Serialize};
use tracesynth_grammar::{Grammar, RuleId};

/// Which of the two grammar shapes of the `grammar` module.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum GrammarStyle {
    /// The thesis' grammar: sequences start with an action, `NOT` nests.
    Thesis,
    /// The standard Karel grammar: any sequence, one level of `NOT`.
    Standard,
}

/// Rule ids of the grammar, so conversion needs no lookups by name.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Ids {
    pub(crate) start: RuleId,
    /// `Block = Action` / `Stmts = Stmt`.
    pub(crate) single: RuleId,
    /// `Block = (Action; Block)` / `Stmts = (Stmt; Stmts)`.
    pub(crate) seq: RuleId,
    /// `Block = ControlFlow` (thesis) / `Stmt = Action` (standard).
    pub(crate) wrap: RuleId,
    pub(crate) actions: [RuleId; 5],
    pub(crate) if_: RuleId,
    pub(crate) ifelse: RuleId,
    pub(crate) while_: RuleId,
    pub(crate) repeat: RuleId,
    pub(crate) ints: Vec<RuleId>,
    pub(crate) tests: [RuleId; 5],
    pub(crate) not: RuleId,
    /// `Cond = Test` (standard only; equal to `not` in the thesis grammar, never used there).
    pub(crate) cond_test: RuleId,
    /// `Body = ()` and `Body = Stmts`, in grammars with empty bodies.
    pub(crate) body: Option<(RuleId, RuleId)>,
}

/// What a rule does to its children's parts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    /// Passes its only child on (`Start`, `Block=ControlFlow`, `Stmts=Stmt`, `Cond=Test`,
    /// `Body=Stmts`).
    Pass,
    /// Makes its action child a statement (`Block=Action`, `Stmt=Action`).
    Statement,
    /// `(first; rest)`.
    Seq,
    Action(Action),
    If,
    IfElse,
    While,
    Repeat,
    Count(u8),
    Test(Test),
    Not,
    /// `Body=()`.
    Empty,
}

/// The generic grammar of a shape and REPEAT range, with the ids of its rules.
pub(crate) fn build(
    name: &str,
    style: GrammarStyle,
    lo: u8,
    hi: u8,
    empty_blocks: bool,
) -> (Grammar, Ids) {
    let thesis = style == GrammarStyle::Thesis;
    let mut g = Grammar::builder(name, "Start");
    let start_nt = g.nonterminal("Start");
    let (block, stmt, cond) = if thesis {
        (
            g.nonterminal("Block"),
            g.nonterminal("ControlFlow"),
            g.nonterminal("Condition"),
        )
    } else {
        (
            g.nonterminal("Stmts"),
            g.nonterminal("Stmt"),
            g.nonterminal("Cond"),
        )
    };
    let action = g.nonterminal("Action");
    let int = g.nonterminal("INT");
    let test = if thesis { cond } else { g.nonterminal("Test") };
    let body_nt = if empty_blocks {
        g.nonterminal("Body")
    } else {
        block
    };
    let start = g.rule("Start", start_nt, &[body_nt]);
    let body = empty_blocks.then(|| {
        (
            g.rule("Body=()", body_nt, &[]),
            g.rule("Body=Stmts", body_nt, &[block]),
        )
    });
    let (single, seq, wrap) = if thesis {
        (
            g.rule("Block=Action", block, &[action]),
            g.rule("Block=(Action; Block)", block, &[action, block]),
            g.rule("Block=ControlFlow", block, &[stmt]),
        )
    } else {
        (
            g.rule("Stmts=Stmt", block, &[stmt]),
            g.rule("Stmts=(Stmt; Stmts)", block, &[stmt, block]),
            g.rule("Stmt=Action", stmt, &[action]),
        )
    };
    let actions = Action::ALL.map(|a| g.rule(a.name(), action, &[]));
    let if_ = g.rule("IF", stmt, &[cond, body_nt]);
    let ifelse = g.rule("IFELSE", stmt, &[cond, body_nt, body_nt]);
    let while_ = g.rule("WHILE", stmt, &[cond, body_nt]);
    let repeat = g.rule("REPEAT", stmt, &[int, body_nt]);
    let ints = (lo..=hi)
        .map(|n| g.rule(&format!("R={n}"), int, &[]))
        .collect();
    let (not, cond_test, tests);
    if thesis {
        tests = Test::ALL.map(|t| g.rule(t.name(), cond, &[]));
        not = g.rule("NOT", cond, &[cond]);
        cond_test = not;
    } else {
        cond_test = g.rule("Cond=Test", cond, &[test]);
        not = g.rule("NOT", cond, &[test]);
        tests = Test::ALL.map(|t| g.rule(t.name(), test, &[]));
    }
    let grammar = g
        .build()
        .expect("the Karel grammars are productive by construction");
    (
        grammar,
        Ids {
            start,
            single,
            seq,
            wrap,
            actions,
            if_,
            ifelse,
            while_,
            repeat,
            ints,
            tests,
            not,
            cond_test,
            body,
        },
    )
}

/// The kind of every rule of a grammar, by id.
pub(crate) fn kinds(style: GrammarStyle, lo: u8, grammar: &Grammar, ids: &Ids) -> Vec<Kind> {
    let mut kinds = vec![Kind::Pass; grammar.len()];
    let mut set = |r: RuleId, k: Kind| kinds[r.0 as usize] = k;
    set(ids.start, Kind::Pass);
    match style {
        GrammarStyle::Thesis => {
            set(ids.single, Kind::Statement);
            set(ids.wrap, Kind::Pass);
        }
        GrammarStyle::Standard => {
            set(ids.single, Kind::Pass);
            set(ids.wrap, Kind::Statement);
            set(ids.cond_test, Kind::Pass);
        }
    }
    set(ids.seq, Kind::Seq);
    for (a, &r) in Action::ALL.iter().zip(&ids.actions) {
        set(r, Kind::Action(*a));
    }
    set(ids.if_, Kind::If);
    set(ids.ifelse, Kind::IfElse);
    set(ids.while_, Kind::While);
    set(ids.repeat, Kind::Repeat);
    for (i, &r) in ids.ints.iter().enumerate() {
        set(r, Kind::Count(lo + i as u8));
    }
    for (t, &r) in Test::ALL.iter().zip(&ids.tests) {
        set(r, Kind::Test(*t));
    }
    set(ids.not, Kind::Not);
    if let Some((empty, nonempty)) = ids.body {
        set(empty, Kind::Empty);
        set(nonempty, Kind::Pass);
    }
    kinds
}
