//! Karel programs as flat code: the form the interpreter runs and the synthesis engine builds.
//!
//! A statement is one [`Op`] followed by its bodies, each a run of statements laid out the same
//! way; an op records how long its bodies are, so code is position-independent and a program
//! is assembled by concatenating the code of its parts. The engine builds each candidate from
//! its children's code this way ([`KarelGrammar::compose`](crate::KarelGrammar::compose)),
//! without building a tree.
//!
//! ```
//! use tracesynth_karel::{parse, KarelGrammar, Op, Action};
//! let g = KarelGrammar::by_name("thesis").unwrap();
//! let code = parse("(move; WHILE(frontIsClear, move))", &g).unwrap().compile();
//! assert_eq!(code.len(), 3);
//! assert_eq!(code[0], Op::Act(Action::Move));
//! assert_eq!(code[1].span(), 2); // the WHILE and its one-op body
//! ```

use crate::language::ast::{Action, Block, Cond, KarelProgram, Stmt};

/// One instruction of flat code. Lengths count ops of the body that follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Op {
    /// A primitive action.
    Act(Action),
    /// `IF(cond, body)`; the body is the next `then` ops.
    If {
        /// The condition.
        cond: Cond,
        /// Ops in the body.
        then: u32,
    },
    /// `IFELSE(cond, then, else)`; the next `then` ops, then `other` ops.
    IfElse {
        /// The condition.
        cond: Cond,
        /// Ops in the first body.
        then: u32,
        /// Ops in the second body.
        other: u32,
    },
    /// `WHILE(cond, body)`; the body is the next `body` ops.
    While {
        /// The condition.
        cond: Cond,
        /// Ops in the body.
        body: u32,
    },
    /// `REPEAT(R=times, body)`; the body is the next `body` ops.
    Repeat {
        /// The iteration count.
        times: u8,
        /// Ops in the body.
        body: u32,
    },
}

impl Op {
    /// Ops taken by the statement this op starts: itself and its bodies.
    pub fn span(&self) -> usize {
        1 + match *self {
            Op::Act(_) => 0,
            Op::If { then, .. } => then as usize,
            Op::IfElse { then, other, .. } => then as usize + other as usize,
            Op::While { body, .. } | Op::Repeat { body, .. } => body as usize,
        }
    }
}

impl KarelProgram {
    /// The program's flat code.
    pub fn compile(&self) -> Vec<Op> {
        let mut code = Vec::new();
        emit_block(&self.body, &mut code);
        code
    }
}

fn emit_block(block: &Block, code: &mut Vec<Op>) {
    for stmt in block {
        emit_stmt(stmt, code);
    }
}

/// Emits `body` and returns its length in ops.
fn emit_body(body: &Block, code: &mut Vec<Op>) -> u32 {
    let start = code.len();
    emit_block(body, code);
    u32::try_from(code.len() - start).expect("a body of fewer than 2^32 ops")
}

fn emit_stmt(stmt: &Stmt, code: &mut Vec<Op>) {
    let at = code.len();
    code.push(Op::Act(Action::Move)); // patched below, once the bodies' lengths are known
    code[at] = match stmt {
        Stmt::Action(a) => Op::Act(*a),
        Stmt::If(cond, b) => Op::If {
            cond: *cond,
            then: emit_body(b, code),
        },
        Stmt::IfElse(cond, t, e) => {
            let then = emit_body(t, code);
            Op::IfElse {
                cond: *cond,
                then,
                other: emit_body(e, code),
            }
        }
        Stmt::While(cond, b) => Op::While {
            cond: *cond,
            body: emit_body(b, code),
        },
        Stmt::Repeat(times, b) => Op::Repeat {
            times: *times,
            body: emit_body(b, code),
        },
    };
}
