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

use crate::ast::{Action, Block, Cond, KarelProgram, Stmt, Test};
use crate::error::{KarelError, Position};
use crate::grammar::{GrammarStyle, KarelGrammar};
use std::fmt::{self, Write};

/// Parses a program in either surface syntax and checks it against `grammar`.
///
/// ```
/// use tracesynth_karel::{parse, KarelGrammar};
/// let g = KarelGrammar::by_name("thesis").unwrap();
/// let p = parse("REPEAT(R=3, (putMarker; move))", &g).unwrap();
/// assert_eq!(p.to_string(), "REPEAT(R=3, (putMarker; move))");
/// let err = parse("WHILE(frontIsClear move)", &g).unwrap_err();
/// assert_eq!(err.to_string(), "line 1, column 20: expected ',', found \"move\"");
/// ```
pub fn parse(text: &str, grammar: &KarelGrammar) -> Result<KarelProgram, KarelError> {
    let tokens = lex(text)?;
    let token_syntax = tokens.first().is_some_and(|t| t.text == "DEF");
    let mut p = Parser {
        tokens,
        next: 0,
        grammar,
        end: end_position(text),
        depth: 0,
        statements: 0,
    };
    let program = if token_syntax {
        p.token_program()?
    } else {
        p.thesis_program()?
    };
    grammar.validate(&program)?;
    Ok(program)
}

#[derive(Clone, Debug)]
struct Token<'a> {
    text: &'a str,
    position: Position,
}

/// Splits text into words, numbers and single punctuation characters `( ) , ; =`, except
/// that the token syntax's brackets (`m(`, `c)`, ...) stay whole.
fn lex(text: &str) -> Result<Vec<Token<'_>>, KarelError> {
    let mut tokens = Vec::new();
    for (l, line) in text.lines().enumerate() {
        let mut chars = line.char_indices().peekable();
        let mut column = 0;
        while let Some((start, ch)) = chars.next() {
            column += 1;
            let position = Position {
                line: l + 1,
                column,
            };
            if ch.is_whitespace() {
                continue;
            }
            let mut end = start + ch.len_utf8();
            if ch.is_ascii_alphanumeric() || ch == '_' {
                while let Some(&(i, c)) = chars.peek() {
                    if !(c.is_ascii_alphanumeric() || c == '_') {
                        break;
                    }
                    end = i + c.len_utf8();
                    column += 1;
                    chars.next();
                }
                let bracket = matches!(&line[start..end], "m" | "c" | "i" | "e" | "w" | "r");
                if let Some(&(i, c @ ('(' | ')'))) = chars.peek() {
                    if bracket {
                        end = i + c.len_utf8();
                        column += 1;
                        chars.next();
                    }
                }
            } else if !"(),;=".contains(ch) {
                return Err(KarelError::parse(
                    position,
                    "a name, a number or one of ( ) , ; =",
                    format!("{ch:?}"),
                ));
            }
            tokens.push(Token {
                text: &line[start..end],
                position,
            });
        }
    }
    Ok(tokens)
}

/// A token as an error quotes it: whole, or its first 40 characters and how long it is, so
/// that a message stays short whatever the input.
fn excerpt(token: &str) -> String {
    const SHOWN: usize = 40;
    match token.char_indices().nth(SHOWN) {
        None => format!("{token:?}"),
        Some((end, _)) => format!(
            "{:?}... ({} characters)",
            &token[..end],
            token.chars().count()
        ),
    }
}

fn end_position(text: &str) -> Position {
    let line = text.lines().count().max(1);
    let column = text.lines().last().map_or(0, |l| l.chars().count()) + 1;
    Position { line, column }
}

struct Parser<'a, 'g> {
    tokens: Vec<Token<'a>>,
    next: usize,
    grammar: &'g KarelGrammar,
    end: Position,
    /// Current nesting of blocks, parentheses and `NOT`s, bounded by [`MAX_NESTING`].
    depth: usize,
    /// Statements read so far, bounded by [`MAX_STATEMENTS`].
    statements: usize,
}

/// The deepest nesting of blocks, parentheses and `NOT`s a program text may have; deeper
/// text is a parse error rather than a risk to the stack.
pub const MAX_NESTING: usize = 200;

/// The most statements a program text may have. A sequence is a chain of nested rules in the
/// grammar tree (`(A; (B; ...))`), which every tree walk follows one level at a time, so a
/// longer program is a parse error rather than a risk to the stack (a walk overflowed a 2 MB
/// thread from about 10,000 statements in release builds, far fewer in debug builds).
pub const MAX_STATEMENTS: usize = 1_024;

type Parsed<T> = Result<T, KarelError>;

impl<'a> Parser<'a, '_> {
    fn peek(&self) -> Option<&Token<'a>> {
        self.tokens.get(self.next)
    }

    fn position(&self) -> Position {
        self.peek().map_or(self.end, |t| t.position)
    }

    fn error<T>(&self, expected: &str) -> Parsed<T> {
        let found = self
            .peek()
            .map_or("end of input".to_string(), |t| excerpt(t.text));
        Err(KarelError::parse(self.position(), expected, found))
    }

    fn bump(&mut self) -> Option<Token<'a>> {
        let t = self.tokens.get(self.next).cloned();
        self.next += usize::from(t.is_some());
        t
    }

    fn eat(&mut self, text: &str) -> bool {
        let hit = self.peek().is_some_and(|t| t.text == text);
        self.next += usize::from(hit);
        hit
    }

    fn expect(&mut self, text: &str) -> Parsed<()> {
        if self.eat(text) {
            Ok(())
        } else {
            self.error(&format!("'{text}'"))
        }
    }

    /// Runs `f` one nesting level deeper, failing past [`MAX_NESTING`].
    fn nested<T>(&mut self, f: impl FnOnce(&mut Self) -> Parsed<T>) -> Parsed<T> {
        if self.depth >= MAX_NESTING {
            return self.error(&format!(
                "at most {MAX_NESTING} nested blocks, parentheses and NOTs"
            ));
        }
        self.depth += 1;
        let result = f(self);
        self.depth -= 1;
        result
    }

    fn finish(&self, program: KarelProgram) -> Parsed<KarelProgram> {
        if self.peek().is_some() {
            return self.error("end of input");
        }
        Ok(program)
    }

    fn thesis_program(&mut self) -> Parsed<KarelProgram> {
        if self.peek().is_none() {
            return self.error("a program");
        }
        if let Some(empty) = self.empty_body()? {
            return self.finish(KarelProgram { body: empty });
        }
        let mut body = Vec::new();
        self.thesis_item(&mut body)?;
        while self.eat(";") {
            self.check_sequence_head(&body)?;
            self.thesis_item(&mut body)?;
        }
        self.finish(KarelProgram { body })
    }

    /// In the thesis grammar only the last element of a sequence may be other than an action.
    fn check_sequence_head(&self, seen: &Block) -> Parsed<()> {
        if self.grammar.style() == GrammarStyle::Thesis
            && !matches!(seen.last(), Some(Stmt::Action(_)))
        {
            let at = self.tokens[self.next - 1].position;
            return Err(KarelError::parse(
                at,
                "the end of the sequence: in the thesis grammar only an action can be followed by ';'",
                "';'",
            ));
        }
        Ok(())
    }

    /// One element of a sequence: a statement, or a parenthesised sequence spliced in.
    fn thesis_item(&mut self, out: &mut Block) -> Parsed<()> {
        self.nested(|p| p.thesis_item_at_depth(out))
    }

    fn thesis_item_at_depth(&mut self, out: &mut Block) -> Parsed<()> {
        if self.eat("(") {
            self.thesis_item(out)?;
            while self.eat(";") {
                self.check_sequence_head(out)?;
                self.thesis_item(out)?;
            }
            return self.expect(")").or_else(|_| self.error("';' or ')'"));
        }
        let stmt = self.thesis_stmt()?;
        out.push(stmt);
        Ok(())
    }

    /// `()` as a whole body: an empty block where the grammar allows it, an error elsewhere.
    fn empty_body(&mut self) -> Parsed<Option<Block>> {
        let empty = self.peek().is_some_and(|t| t.text == "(")
            && self
                .tokens
                .get(self.next + 1)
                .is_some_and(|t| t.text == ")");
        if !empty {
            return Ok(None);
        }
        if !self.grammar.empty_blocks() {
            self.next += 1;
            return self.error("a statement (empty bodies are not in the grammar)");
        }
        self.next += 2;
        Ok(Some(Vec::new()))
    }

    fn thesis_block(&mut self) -> Parsed<Block> {
        if let Some(empty) = self.empty_body()? {
            return Ok(empty);
        }
        let mut block = Vec::new();
        self.thesis_item(&mut block)?;
        Ok(block)
    }

    /// Counts a statement about to be read, failing past [`MAX_STATEMENTS`].
    fn count_statement(&mut self) -> Parsed<()> {
        self.statements += 1;
        if self.statements > MAX_STATEMENTS {
            return self.error(&format!("at most {MAX_STATEMENTS} statements in a program"));
        }
        Ok(())
    }

    fn thesis_stmt(&mut self) -> Parsed<Stmt> {
        const EXPECTED: &str = "an action, IF, IFELSE, WHILE, REPEAT or '('";
        self.count_statement()?;
        let Some(word) = self.peek().map(|t| t.text) else {
            return self.error(EXPECTED);
        };
        if let Some(a) = Action::from_name(word) {
            self.bump();
            return Ok(Stmt::Action(a));
        }
        if !matches!(word, "IF" | "IFELSE" | "WHILE" | "REPEAT") {
            return self.error(EXPECTED);
        }
        self.bump();
        self.expect("(")?;
        let stmt = if word == "REPEAT" {
            let n = self.repeat_count()?;
            self.expect(",")?;
            Stmt::Repeat(n, self.thesis_block()?)
        } else {
            let c = self.thesis_cond()?;
            self.expect(",")?;
            let body = self.thesis_block()?;
            match word {
                "IF" => Stmt::If(c, body),
                "WHILE" => Stmt::While(c, body),
                _ => {
                    self.expect(",")?;
                    Stmt::IfElse(c, body, self.thesis_block()?)
                }
            }
        };
        self.expect(")")?;
        Ok(stmt)
    }

    fn thesis_cond(&mut self) -> Parsed<Cond> {
        self.nested(|p| p.thesis_cond_at_depth())
    }

    fn thesis_cond_at_depth(&mut self) -> Parsed<Cond> {
        let start = self.position();
        if self.eat("NOT") {
            self.expect("(")?;
            let inner = self.thesis_cond()?;
            self.expect(")")?;
            return self.negate(inner, start);
        }
        self.test()
    }

    fn negate(&self, inner: Cond, start: Position) -> Parsed<Cond> {
        if self.grammar.style() == GrammarStyle::Standard && inner.negations > 0 {
            return Err(KarelError::parse(
                start,
                "a test: this grammar allows NOT only on a test",
                "a nested NOT",
            ));
        }
        Ok(!inner)
    }

    fn test(&mut self) -> Parsed<Cond> {
        match self.peek().and_then(|t| Test::from_name(t.text)) {
            Some(t) => {
                self.bump();
                Ok(Cond::test(t))
            }
            None => self.error("a condition (frontIsClear, leftIsClear, rightIsClear, markersPresent, noMarkersPresent or NOT)"),
        }
    }

    /// Reads `R=n`, checking `n` against the grammar's REPEAT range.
    fn repeat_count(&mut self) -> Parsed<u8> {
        self.expect("R")?;
        self.expect("=")?;
        let (lo, hi) = self.grammar.repeat_range();
        let expected = format!(
            "a REPEAT count from {lo} to {hi} (the {} grammar)",
            self.grammar.name()
        );
        let n = self.peek().and_then(|t| t.text.parse::<u8>().ok());
        match n {
            Some(n) if (lo..=hi).contains(&n) => {
                self.bump();
                Ok(n)
            }
            _ => self.error(&expected),
        }
    }

    fn token_program(&mut self) -> Parsed<KarelProgram> {
        self.expect("DEF")?;
        self.expect("run")?;
        self.expect("m(")?;
        let body = self.token_block("m)")?;
        self.finish(KarelProgram { body })
    }

    fn token_block(&mut self, close: &str) -> Parsed<Block> {
        self.nested(|p| p.token_block_at_depth(close))
    }

    fn token_block_at_depth(&mut self, close: &str) -> Parsed<Block> {
        let mut body = Vec::new();
        loop {
            if self.eat(close) {
                if body.is_empty() && !self.grammar.empty_blocks() {
                    return Err(KarelError::parse(
                        self.tokens[self.next - 1].position,
                        "a statement (empty bodies are not in the grammar)",
                        format!("'{close}'"),
                    ));
                }
                return Ok(body);
            }
            if !body.is_empty() {
                self.check_sequence_head(&body)?;
            }
            body.push(self.token_stmt(close)?);
        }
    }

    fn token_stmt(&mut self, close: &str) -> Parsed<Stmt> {
        let Some(word) = self.peek().map(|t| t.text) else {
            return self.error(&format!("a statement or '{close}'"));
        };
        self.count_statement()?;
        if let Some(a) = Action::from_name(word) {
            self.bump();
            return Ok(Stmt::Action(a));
        }
        match word {
            "REPEAT" => {
                self.bump();
                let n = self.repeat_count()?;
                self.expect("r(")?;
                Ok(Stmt::Repeat(n, self.token_block("r)")?))
            }
            "IF" | "IFELSE" | "WHILE" => {
                self.bump();
                let c = self.token_cond()?;
                if word == "WHILE" {
                    self.expect("w(")?;
                    return Ok(Stmt::While(c, self.token_block("w)")?));
                }
                self.expect("i(")?;
                let then = self.token_block("i)")?;
                if word == "IF" {
                    return Ok(Stmt::If(c, then));
                }
                self.expect("ELSE")?;
                self.expect("e(")?;
                Ok(Stmt::IfElse(c, then, self.token_block("e)")?))
            }
            _ => self.error(&format!(
                "an action, IF, IFELSE, WHILE, REPEAT or '{close}'"
            )),
        }
    }

    fn token_cond(&mut self) -> Parsed<Cond> {
        self.nested(|p| p.token_cond_at_depth())
    }

    fn token_cond_at_depth(&mut self) -> Parsed<Cond> {
        self.expect("c(")?;
        let start = self.position();
        let c = if self.eat("not") {
            let inner = self.token_cond()?;
            self.negate(inner, start)?
        } else {
            self.test()?
        };
        self.expect("c)")?;
        Ok(c)
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;

    fn g(name: &str) -> KarelGrammar {
        KarelGrammar::by_name(name).unwrap()
    }

    #[test]
    fn nested_and_flat_sequences_read_the_same() {
        let a = parse("(move; (turnLeft; (putMarker; move)))", &g("thesis")).unwrap();
        let b = parse("(move; turnLeft; putMarker; move)", &g("thesis")).unwrap();
        let c = parse("move; turnLeft; putMarker; move", &g("thesis")).unwrap();
        assert_eq!(a, b);
        assert_eq!(b, c);
        assert_eq!(a.body.len(), 4);
    }

    #[test]
    fn thesis_grammar_rejects_control_flow_before_a_semicolon() {
        let err = parse("(WHILE(frontIsClear, move); turnLeft)", &g("thesis")).unwrap_err();
        let KarelError::Parse(e) = err else { panic!() };
        assert_eq!(e.position.column, 27);
        assert!(parse("(WHILE(frontIsClear, move); turnLeft)", &g("karel")).is_ok());
    }

    #[test]
    fn repeat_counts_follow_the_grammar() {
        assert!(parse("REPEAT(R=6, move)", &g("thesis")).is_err());
        assert!(parse("REPEAT(R=6, move)", &g("karel")).is_ok());
        assert!(parse(
            "DEF run m( REPEAT R=1 r( move r) m)",
            &g("karel-for-synthesis")
        )
        .is_err());
        assert!(parse(
            "DEF run m( REPEAT R=10 r( move r) m)",
            &g("karel-for-synthesis")
        )
        .is_ok());
    }

    #[test]
    fn nested_not_only_in_the_thesis_grammar() {
        let p = parse("IF(NOT(NOT(markersPresent)), move)", &g("thesis")).unwrap();
        assert_eq!(p.to_string(), "IF(NOT(NOT(markersPresent)), move)");
        assert_eq!(parse(&p.to_tokens(), &g("thesis")).unwrap(), p);
        assert!(parse("IF(NOT(NOT(markersPresent)), move)", &g("karel")).is_err());
    }

    #[test]
    fn long_programs_and_long_tokens_are_short_errors() {
        let thesis = g("thesis");
        let flat = |n: usize| format!("({})", vec!["move"; n].join("; "));
        assert!(parse(&flat(MAX_STATEMENTS), &thesis).is_ok());
        let err = parse(&flat(50_000), &thesis).unwrap_err().to_string();
        assert!(err.contains("at most 1024 statements"), "{err}");
        let column = 1 + 6 * MAX_STATEMENTS + 1;
        assert!(
            err.starts_with(&format!("line 1, column {column}:")),
            "{err}"
        );
        let tokens = format!("DEF run m( {} m)", vec!["move"; 5_000].join(" "));
        let err = parse(&tokens, &g("karel")).unwrap_err().to_string();
        assert!(err.contains("at most 1024 statements"), "{err}");
        let err = parse(&"move".repeat(2_500_000), &thesis)
            .unwrap_err()
            .to_string();
        assert!(
            err.len() < 200 && err.contains("(10000000 characters)"),
            "{err}"
        );
    }

    #[test]
    fn errors_give_line_column_and_expectation() {
        let KarelError::Parse(e) = parse("IF(frontIsClear,\n   jump)", &g("thesis")).unwrap_err()
        else {
            panic!()
        };
        assert_eq!((e.position.line, e.position.column), (2, 4));
        assert!(e.expected.contains("an action"), "{e}");
        let KarelError::Parse(e) = parse("DEF run m( move", &g("karel")).unwrap_err() else {
            panic!()
        };
        assert_eq!(e.found, "end of input");
        let KarelError::Parse(e) = parse("DEF run m( m)", &g("karel")).unwrap_err() else {
            panic!()
        };
        assert!(e.expected.contains("empty bodies"), "{e}");
        assert!(parse("", &g("thesis")).is_err());
        assert!(parse("move)", &g("thesis")).is_err());
    }

    #[test]
    fn empty_bodies_only_where_the_grammar_has_them() {
        let bunel = g("karel-for-synthesis");
        let p = parse(
            "DEF run m( WHILE c( frontIsClear c) w( w) IF c( markersPresent c) i( i) m)",
            &bunel,
        )
        .unwrap();
        assert_eq!(
            p.to_string(),
            "(WHILE(frontIsClear, ()); IF(markersPresent, ()))"
        );
        assert_eq!(parse(&p.to_string(), &bunel).unwrap(), p);
        assert_eq!(parse("DEF run m( m)", &bunel).unwrap().body, vec![]);
        assert_eq!(parse("()", &bunel).unwrap().to_tokens(), "DEF run m( m)");
        assert!(parse("(move; ())", &bunel).is_err());
        assert!(parse("WHILE(frontIsClear, ())", &g("karel")).is_err());
        assert!(parse("()", &g("thesis")).is_err());
    }

    #[test]
    fn nesting_is_bounded() {
        let deep = |n: usize| format!("{}move{}", "IF(frontIsClear, ".repeat(n), ")".repeat(n));
        assert!(parse(&deep(100), &g("thesis")).is_ok());
        let KarelError::Parse(e) = parse(&deep(100_000), &g("thesis")).unwrap_err() else {
            panic!()
        };
        assert!(e.expected.contains("nested"), "{e}");
        let nots = format!(
            "IF({}frontIsClear{}, move)",
            "NOT(".repeat(300),
            ")".repeat(300)
        );
        assert!(parse(&nots, &g("thesis")).is_err());
        let parens = format!("{}move{}", "(".repeat(1_000_000), ")".repeat(1_000_000));
        assert!(parse(&parens, &g("karel")).is_err());
        let tokens = format!(
            "DEF run m( {} move {} m)",
            "WHILE c( frontIsClear c) w( ".repeat(50_000),
            "w) ".repeat(50_000)
        );
        assert!(parse(&tokens, &g("karel")).is_err());
    }

    #[test]
    fn token_syntax_round_trips() {
        let text = "DEF run m( move WHILE c( frontIsClear c) w( putMarker move w) IFELSE c( not c( markersPresent c) c) i( turnLeft i) ELSE e( REPEAT R=3 r( turnRight r) e) m)";
        let p = parse(text, &g("karel")).unwrap();
        assert_eq!(p.to_tokens(), text);
        assert_eq!(
            p.to_string(),
            "(move; WHILE(frontIsClear, (putMarker; move)); IFELSE(NOT(markersPresent), turnLeft, REPEAT(R=3, turnRight)))"
        );
    }
}
