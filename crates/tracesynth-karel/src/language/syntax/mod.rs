//! The two surface syntaxes of Karel programs: parsing and printing.
//!
//! **Thesis syntax** (the thesis' prompts and Herb.jl's printing):
//! ```text
//! (move; WHILE(frontIsClear, (putMarker; move)); IFELSE(NOT(markersPresent), turnLeft, REPEAT(R=3, turnRight)))
//! ```
//! A sequence is `(s1; s2; ...; sn)`; the thesis grammar's right-nested `(a; (b; c))` reads
//! the same as the flat `(a; b; c)`, and programs print flat. A top-level sequence may omit
//! its parentheses.
//!
//! **Token syntax** (PyPI `karel` and `karel-for-synthesis`, for interchange), tokens
//! separated by whitespace:
//! ```text
//! DEF run m( move WHILE c( frontIsClear c) w( putMarker move w) IFELSE c( not c( markersPresent c) c) i( turnLeft i) ELSE e( REPEAT R=3 r( turnRight r) e) m)
//! ```
//!
//! [`parse`] detects the syntax (token syntax starts with `DEF`) and checks the program
//! against a grammar as it reads, so an error names the line and column where the program
//! leaves the grammar and what was expected there.
//!
//! The reading is in three steps, one file each: the lexer splits text into tokens, the
//! parser reads them by the grammar, and the printer writes a program back in either syntax.

mod lexer;
mod parser;
mod printer;

pub use self::parser::{parse, MAX_NESTING, MAX_STATEMENTS};

#[cfg(test)]
mod tests;
