//! Reading tokens into a program by the grammar, so that an error names where the program
//! leaves the grammar and what was expected there.

use crate::language::ast::{Action, Block, Cond, KarelProgram, Stmt, Test};
use crate::language::error::{KarelError, Position};
use crate::language::grammar::{GrammarStyle, KarelGrammar};
use crate::language::syntax::lexer::{end_position, excerpt, lex, Token};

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
