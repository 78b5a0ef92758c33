//! Fuzzing helpers: edits of valid texts, token soup, and the totality checks of `parse` and
//! `World::from_ascii`.

use crate::checks::check_error;
use crate::fixtures::GRAMMARS;
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::select;
use tracesynth_karel::{parse, World};

#[derive(Clone, Debug)]
pub(crate) enum Edit {
    Delete(usize),
    Insert(usize, char),
    Replace(usize, char),
    /// Copies `len` characters from `from` to just after them (duplicates a piece of text).
    Duplicate(usize, usize),
}

pub(crate) const STRUCTURAL: &[char] = &[
    '(', ')', ',', ';', '=', ' ', '\n', '0', '1', '9', 'R', 'N', 'O', 'T', 'I', 'F', 'm', 'c', 'i',
    'e', 'w', 'r', '#', '.', 'o', '2', '*', '^', '>', 'v', '<', ':', '_', 'é',
];

pub(crate) fn edit() -> impl Strategy<Value = Edit> {
    let ch = prop_oneof![3 => select(STRUCTURAL), 1 => any::<char>()];
    prop_oneof![
        any::<usize>().prop_map(Edit::Delete),
        (any::<usize>(), ch.clone()).prop_map(|(i, c)| Edit::Insert(i, c)),
        (any::<usize>(), ch).prop_map(|(i, c)| Edit::Replace(i, c)),
        (any::<usize>(), 1usize..12).prop_map(|(i, n)| Edit::Duplicate(i, n)),
    ]
}

pub(crate) fn apply(text: &str, edits: &[Edit]) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for e in edits {
        let len = chars.len();
        match *e {
            Edit::Delete(i) if len > 0 => {
                chars.remove(i % len);
            }
            Edit::Insert(i, c) => chars.insert(i % (len + 1), c),
            Edit::Replace(i, c) if len > 0 => chars[i % len] = c,
            Edit::Duplicate(i, n) if len > 0 => {
                let start = i % len;
                let piece: Vec<char> = chars[start..(start + n).min(len)].to_vec();
                let at = start + piece.len();
                chars.splice(at..at, piece);
            }
            _ => {}
        }
    }
    chars.into_iter().collect()
}

pub(crate) const TOKENS: &[&str] = &[
    "(",
    ")",
    ",",
    ";",
    "=",
    "R",
    "R=",
    "0",
    "1",
    "3",
    "5",
    "10",
    "19",
    "20",
    "255",
    "256",
    "NOT",
    "not",
    "IF",
    "IFELSE",
    "WHILE",
    "REPEAT",
    "ELSE",
    "DEF",
    "run",
    "m(",
    "m)",
    "c(",
    "c)",
    "i(",
    "i)",
    "e(",
    "e)",
    "w(",
    "w)",
    "r(",
    "r)",
    "move",
    "turnLeft",
    "turnRight",
    "pickMarker",
    "putMarker",
    "frontIsClear",
    "leftIsClear",
    "rightIsClear",
    "markersPresent",
    "noMarkersPresent",
    "\n",
    "é",
    "#",
    "m",
    "(move; turnLeft)",
];

/// Sequences of the syntaxes' own tokens, so that the parser gets past its first token.
pub(crate) fn token_soup() -> impl Strategy<Value = String> {
    (
        any::<bool>(),
        vec(select(TOKENS), 0..40),
        select(vec![" ", "", "\t"]),
    )
        .prop_map(|(def, tokens, sep)| {
            let head = if def { "DEF run m( " } else { "" };
            format!("{head}{}", tokens.join(sep))
        })
}

/// `parse` under every grammar: no panic, an error inside the text, or a program that
/// belongs to the grammar and round trips.
pub(crate) fn check_parse_total(text: &str) -> Result<(), TestCaseError> {
    for g in GRAMMARS.iter() {
        match parse(text, g) {
            Ok(q) => {
                prop_assert!(
                    g.validate(&q).is_ok(),
                    "{} parsed {:?} into {}",
                    g.name(),
                    text,
                    q
                );
                prop_assert_eq!(parse(&q.to_string(), g), Ok(q.clone()));
                prop_assert_eq!(parse(&q.to_tokens(), g), Ok(q.clone()));
            }
            Err(e) => check_error(text, &e)?,
        }
    }
    Ok(())
}

/// `World::from_ascii`: no panic, an error inside the text, or a world that round trips.
pub(crate) fn check_world_total(text: &str) -> Result<(), TestCaseError> {
    match World::from_ascii(text) {
        Ok(w) => prop_assert_eq!(
            World::from_ascii(&w.to_ascii()),
            Ok(w.clone()),
            "from {:?}",
            text
        ),
        Err(e) => check_error(text, &e)?,
    }
    Ok(())
}
