//! An independent printer: right-nested sequences `(a; (b; c))`, as the thesis grammar
//! derives them.

use tracesynth_karel::{Cond, Stmt};

pub(crate) fn cond_text(c: &Cond) -> String {
    let n = c.negations as usize;
    format!("{}{}{}", "NOT(".repeat(n), c.test.name(), ")".repeat(n))
}

pub(crate) fn nested(block: &[Stmt]) -> String {
    match block {
        [] => "()".into(),
        [only] => nested_stmt(only),
        [first, rest @ ..] => format!("({}; {})", nested_stmt(first), nested(rest)),
    }
}

pub(crate) fn nested_stmt(stmt: &Stmt) -> String {
    match stmt {
        Stmt::Action(a) => a.name().into(),
        Stmt::If(c, b) => format!("IF({}, {})", cond_text(c), nested(b)),
        Stmt::IfElse(c, t, e) => format!("IFELSE({}, {}, {})", cond_text(c), nested(t), nested(e)),
        Stmt::While(c, b) => format!("WHILE({}, {})", cond_text(c), nested(b)),
        Stmt::Repeat(n, b) => format!("REPEAT(R={n}, {})", nested(b)),
    }
}
