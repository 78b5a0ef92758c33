//! The grid DSL's text: programs printed as the crate docs write them (`(a; b; c)`,
//! `IF(c, a, b)`, `WHILE(c, a)`) and parsed back, with bounds on nesting and length so that
//! no text can overflow the stack of a walk over its tree.

use crate::rules::Kind;
use crate::{Condition, GridDomain, Primitive};
use std::fmt::Write;
use tracesynth_grammar::Program;

/// The deepest nesting of `IF`s and `WHILE`s a program text may have; deeper text is a parse
/// error rather than a risk to the stack (every walk of a program tree recurses per level).
pub const MAX_GRID_NESTING: usize = 200;

/// The most operations a program text may have. A sequence is a chain of nested rules in the
/// tree (`(a; (b; ...))`), which printing, running and dropping a program follow one level
/// at a time, so a longer program is a parse error rather than a risk to the stack.
pub const MAX_GRID_STATEMENTS: usize = 1_024;

impl GridDomain {
    /// A program's text: sequences as `(a; b; c)`, as the module docs write them.
    pub fn print(&self, program: &Program) -> String {
        let mut out = String::new();
        self.print_into(program, &mut out, false);
        out
    }

    fn print_into(&self, p: &Program, out: &mut String, in_seq: bool) {
        match self.kind(p.rule) {
            Kind::Pass => self.print_into(&p.children[0], out, in_seq),
            Kind::Seq => {
                if !in_seq {
                    out.push('(');
                }
                self.print_into(&p.children[0], out, false);
                out.push_str("; ");
                self.print_into(&p.children[1], out, true);
                if !in_seq {
                    out.push(')');
                }
            }
            Kind::Prim(prim) => out.push_str(prim.name()),
            Kind::Cond(c) => out.push_str(c.name()),
            Kind::If | Kind::While => {
                let name = if self.kind(p.rule) == Kind::If {
                    "IF"
                } else {
                    "WHILE"
                };
                let _ = write!(out, "{name}(");
                for (i, c) in p.children.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    self.print_into(c, out, false);
                }
                out.push(')');
            }
        }
    }

    /// The program tree of a text in the syntax [`GridDomain::print`] writes (a top-level
    /// sequence may omit its parentheses), with the position of the first error (a message
    /// of at most [`tracesynth_engine::MAX_MESSAGE_CHARS`], whatever the token it quotes).
    pub fn parse_tree(&self, text: &str) -> Result<Program, String> {
        self.parse_unbounded(text)
            .map_err(tracesynth_engine::bounded_message)
    }

    fn parse_unbounded(&self, text: &str) -> Result<Program, String> {
        let tokens = tokens(text);
        let mut parser = Parser {
            domain: self,
            tokens: &tokens,
            next: 0,
            depth: 0,
            statements: 0,
        };
        let ops = parser.sequence_items(true)?;
        if parser.next != tokens.len() {
            return Err(format!(
                "unexpected {:?} at token {}",
                tokens[parser.next],
                parser.next + 1
            ));
        }
        Ok(Program::new(self.rule("Start"), vec![self.sequence(ops)]))
    }
}

fn tokens(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut word = String::new();
    for c in text.chars().chain([' ']) {
        if c.is_ascii_alphanumeric() {
            word.push(c);
            continue;
        }
        if !word.is_empty() {
            out.push(std::mem::take(&mut word));
        }
        if !c.is_whitespace() {
            out.push(c.to_string());
        }
    }
    out
}

struct Parser<'a> {
    domain: &'a GridDomain,
    tokens: &'a [String],
    next: usize,
    /// `IF`s and `WHILE`s open, bounded by [`MAX_GRID_NESTING`].
    depth: usize,
    /// Operations read so far, bounded by [`MAX_GRID_STATEMENTS`].
    statements: usize,
}

impl Parser<'_> {
    fn peek(&self) -> Option<&str> {
        self.tokens.get(self.next).map(String::as_str)
    }

    fn expect(&mut self, what: &str) -> Result<(), String> {
        match self.peek() {
            Some(t) if t == what => {
                self.next += 1;
                Ok(())
            }
            other => Err(format!(
                "expected {what:?} at token {}, found {other:?}",
                self.next + 1
            )),
        }
    }

    /// Operations separated by `;`; at the top level without parentheses.
    fn sequence_items(&mut self, top: bool) -> Result<Vec<Program>, String> {
        let parenthesised = self.peek() == Some("(");
        if parenthesised {
            self.next += 1;
        } else if !top {
            return Ok(vec![self.operation()?]);
        }
        let mut ops = vec![self.operation()?];
        while self.peek() == Some(";") {
            self.next += 1;
            ops.push(self.operation()?);
        }
        if parenthesised {
            self.expect(")")?;
        }
        Ok(ops)
    }

    fn seq(&mut self) -> Result<Program, String> {
        let ops = self.sequence_items(false)?;
        Ok(self.domain.sequence(ops))
    }

    fn operation(&mut self) -> Result<Program, String> {
        let d = self.domain;
        let word = self
            .peek()
            .ok_or("expected an operation, found the end")?
            .to_string();
        self.next += 1;
        self.statements += 1;
        if self.statements > MAX_GRID_STATEMENTS {
            return Err(format!(
                "at most {MAX_GRID_STATEMENTS} operations in a program, found more at token {}",
                self.next
            ));
        }
        if let Some(p) = Primitive::ALL.iter().find(|p| p.name() == word) {
            let leaf = Program::leaf(d.rule(p.name()));
            return Ok(Program::new(d.rule("Operation=Transformation"), vec![leaf]));
        }
        if matches!(word.as_str(), "IF" | "WHILE") && self.depth == MAX_GRID_NESTING {
            return Err(format!(
                "at most {MAX_GRID_NESTING} nested IFs and WHILEs, found more at token {}",
                self.next
            ));
        }
        self.depth += 1;
        let control = self.control(&word);
        self.depth -= 1;
        Ok(Program::new(
            d.rule("Operation=ControlStatement"),
            vec![control?],
        ))
    }

    /// The `IF` or `WHILE` whose name `word` was just read.
    fn control(&mut self, word: &str) -> Result<Program, String> {
        let d = self.domain;
        let control = match word {
            "IF" => {
                self.expect("(")?;
                let c = self.condition()?;
                self.expect(",")?;
                let then = self.seq()?;
                self.expect(",")?;
                let other = self.seq()?;
                self.expect(")")?;
                Program::new(d.rule("IF"), vec![c, then, other])
            }
            "WHILE" => {
                self.expect("(")?;
                let c = self.condition()?;
                self.expect(",")?;
                let body = self.seq()?;
                self.expect(")")?;
                Program::new(d.rule("WHILE"), vec![c, body])
            }
            _ => {
                return Err(format!(
                    "expected an operation at token {}, found {word:?}",
                    self.next
                ))
            }
        };
        Ok(control)
    }

    fn condition(&mut self) -> Result<Program, String> {
        let word = self
            .peek()
            .ok_or("expected a condition, found the end")?
            .to_string();
        let c = Condition::ALL
            .iter()
            .find(|c| c.name() == word)
            .ok_or_else(|| {
                format!(
                    "expected a condition at token {}, found {word:?}",
                    self.next + 1
                )
            })?;
        self.next += 1;
        Ok(Program::leaf(self.domain.rule(c.name())))
    }
}
