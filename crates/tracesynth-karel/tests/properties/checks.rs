//! Checks shared by several properties: errors point inside the text, and programs survive
//! every printing and the tree conversion.

use crate::fixtures::GRAMMARS;
use crate::printer::nested;
use proptest::prelude::*;
use tracesynth_karel::{parse, KarelError, KarelProgram, Position};

/// Whether `pos` lies inside `text`: a line that exists (line 1 for empty text) and a column
/// at most one past that line's last character.
pub(crate) fn position_in(text: &str, pos: Position) -> bool {
    let lines: Vec<&str> = text.lines().collect();
    let line_ok = pos.line >= 1 && pos.line <= lines.len().max(1);
    let width = lines
        .get(pos.line.wrapping_sub(1))
        .map_or(0, |l| l.chars().count());
    line_ok && pos.column >= 1 && pos.column <= width + 1
}

/// An error of `parse` or `World::from_ascii` on `text`: a parse error inside the text, or an
/// invalid value.
pub(crate) fn check_error(text: &str, err: &KarelError) -> Result<(), TestCaseError> {
    match err {
        KarelError::Parse(e) => {
            prop_assert!(
                e.position.line >= 1 && e.position.column >= 1,
                "{e} for {text:?}"
            );
            prop_assert!(position_in(text, e.position), "{e} points outside {text:?}");
            prop_assert!(!e.expected.is_empty() && !e.found.is_empty(), "{e:?}");
        }
        KarelError::Invalid(m) => prop_assert!(!m.is_empty()),
    }
    Ok(())
}

/// `p`, a program of grammar `gi`, survives every printing and the tree conversion.
pub(crate) fn check_round_trips(gi: usize, p: &KarelProgram) -> Result<(), TestCaseError> {
    let g = &GRAMMARS[gi];
    let text = p.to_string();
    prop_assert_eq!(parse(&text, g), Ok(p.clone()), "thesis syntax {}", text);
    let tokens = p.to_tokens();
    prop_assert_eq!(parse(&tokens, g), Ok(p.clone()), "token syntax {}", tokens);
    // Layout does not matter: any whitespace, including newlines, between tokens.
    let spread = text.replace(' ', "\n \t");
    prop_assert_eq!(parse(&spread, g), Ok(p.clone()), "spread-out {:?}", spread);
    let spread = tokens.replace(' ', "\r\n  ");
    prop_assert_eq!(parse(&spread, g), Ok(p.clone()), "spread-out {:?}", spread);
    // The right-nested spelling reads as the flat one.
    let deep = nested(&p.body);
    prop_assert_eq!(parse(&deep, g), Ok(p.clone()), "nested {}", deep);
    // A top-level sequence may drop its parentheses.
    if p.body.len() > 1 {
        let bare = &text[1..text.len() - 1];
        prop_assert_eq!(
            parse(bare, g),
            Ok(p.clone()),
            "without outer parentheses {}",
            bare
        );
    }
    // The grammar tree.
    let tree = g
        .to_tree(p)
        .map_err(|e| TestCaseError::fail(format!("to_tree({text}): {e}")))?;
    prop_assert!(
        g.grammar().check(&tree).is_ok(),
        "{}",
        tree.display(g.grammar())
    );
    let back = g
        .from_tree(&tree)
        .map_err(|e| TestCaseError::fail(format!("from_tree: {e}")))?;
    prop_assert_eq!(&back, p);
    prop_assert_eq!(g.to_tree(&back).ok(), Some(tree));
    Ok(())
}
