//! Karel program text as tokens, each with the position an error names.

use crate::language::error::{KarelError, Position};

#[derive(Clone, Debug)]
pub(super) struct Token<'a> {
    pub(super) text: &'a str,
    pub(super) position: Position,
}

/// Splits text into words, numbers and single punctuation characters `( ) , ; =`, except
/// that the token syntax's brackets (`m(`, `c)`, ...) stay whole.
pub(super) fn lex(text: &str) -> Result<Vec<Token<'_>>, KarelError> {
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
pub(super) fn excerpt(token: &str) -> String {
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

/// Where the text ends: the position an error at the end of input names.
pub(super) fn end_position(text: &str) -> Position {
    let line = text.lines().count().max(1);
    let column = text.lines().last().map_or(0, |l| l.chars().count()) + 1;
    Position { line, column }
}
