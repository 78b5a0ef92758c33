//! Writing a program in either syntax: the thesis syntax through `Display`, the token syntax
//! through [`KarelProgram::to_tokens`].

use crate::language::ast::{Block, Cond, KarelProgram, Stmt};
use std::fmt::{self, Write};

impl fmt::Display for KarelProgram {
    /// The thesis syntax, with flat sequences.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_block(f, &self.body)
    }
}

fn write_block(f: &mut impl Write, block: &Block) -> fmt::Result {
    if let [only] = block.as_slice() {
        return write_stmt(f, only);
    }
    if block.is_empty() {
        return f.write_str("()");
    }
    f.write_char('(')?;
    for (i, s) in block.iter().enumerate() {
        if i > 0 {
            f.write_str("; ")?;
        }
        write_stmt(f, s)?;
    }
    f.write_char(')')
}

fn write_stmt(f: &mut impl Write, stmt: &Stmt) -> fmt::Result {
    match stmt {
        Stmt::Action(a) => f.write_str(a.name()),
        Stmt::If(c, b) | Stmt::While(c, b) => {
            let word = if matches!(stmt, Stmt::If(..)) {
                "IF"
            } else {
                "WHILE"
            };
            write!(f, "{word}({}, ", CondText(c))?;
            write_block(f, b)?;
            f.write_char(')')
        }
        Stmt::IfElse(c, t, e) => {
            write!(f, "IFELSE({}, ", CondText(c))?;
            write_block(f, t)?;
            f.write_str(", ")?;
            write_block(f, e)?;
            f.write_char(')')
        }
        Stmt::Repeat(n, b) => {
            write!(f, "REPEAT(R={n}, ")?;
            write_block(f, b)?;
            f.write_char(')')
        }
    }
}

struct CondText<'a>(&'a Cond);

impl fmt::Display for CondText<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.0.negations as usize;
        write!(
            f,
            "{}{}{}",
            "NOT(".repeat(n),
            self.0.test.name(),
            ")".repeat(n)
        )
    }
}

impl KarelProgram {
    /// The program in the token syntax of the `karel` packages.
    ///
    /// ```
    /// use tracesynth_karel::{parse, KarelGrammar};
    /// let g = KarelGrammar::by_name("karel").unwrap();
    /// let p = parse("(move; IF(NOT(frontIsClear), turnLeft))", &g).unwrap();
    /// assert_eq!(p.to_tokens(), "DEF run m( move IF c( not c( frontIsClear c) c) i( turnLeft i) m)");
    /// assert_eq!(parse(&p.to_tokens(), &g).unwrap(), p);
    /// ```
    pub fn to_tokens(&self) -> String {
        let mut out = String::from("DEF run m(");
        tokens_block(&mut out, &self.body);
        out.push_str(" m)");
        out
    }
}

fn tokens_block(out: &mut String, block: &Block) {
    for s in block {
        match s {
            Stmt::Action(a) => {
                out.push(' ');
                out.push_str(a.name());
            }
            Stmt::If(c, b) => {
                out.push_str(" IF");
                tokens_cond(out, c);
                tokens_body(out, 'i', b);
            }
            Stmt::IfElse(c, t, e) => {
                out.push_str(" IFELSE");
                tokens_cond(out, c);
                tokens_body(out, 'i', t);
                out.push_str(" ELSE");
                tokens_body(out, 'e', e);
            }
            Stmt::While(c, b) => {
                out.push_str(" WHILE");
                tokens_cond(out, c);
                tokens_body(out, 'w', b);
            }
            Stmt::Repeat(n, b) => {
                let _ = write!(out, " REPEAT R={n}");
                tokens_body(out, 'r', b);
            }
        }
    }
}

fn tokens_body(out: &mut String, bracket: char, block: &Block) {
    let _ = write!(out, " {bracket}(");
    tokens_block(out, block);
    let _ = write!(out, " {bracket})");
}

fn tokens_cond(out: &mut String, c: &Cond) {
    for _ in 0..c.negations {
        out.push_str(" c( not");
    }
    let _ = write!(out, " c( {} c)", c.test.name());
    for _ in 0..c.negations {
        out.push_str(" c)");
    }
}
