//! Mutations of valid inputs: at the level of tokens and characters for text, and of values
//! for JSON, so that most mutants stay close enough to the format to reach deep into a reader.

use rand::{Rng, RngExt};
use serde_json::Value;

/// Tokens a mutation may insert: words of every syntax, numbers at and past every bound,
/// punctuation, and characters the readers must reject cleanly.
const TOKENS: &[&str] = &[
    "(",
    ")",
    ",",
    ";",
    "=",
    "R=",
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
    "WHILE",
    "REPEAT",
    "IF",
    "IFELSE",
    "ELSE",
    "NOT",
    "not",
    "move",
    "turnLeft",
    "turnRight",
    "putMarker",
    "pickMarker",
    "frontIsClear",
    "leftIsClear",
    "rightIsClear",
    "markersPresent",
    "noMarkersPresent",
    "moveRight",
    "moveUp",
    "grab",
    "drop",
    "atTop",
    "notAtLeft",
    "0",
    "1",
    "5",
    "19",
    "20",
    "255",
    "256",
    "-1",
    "65535",
    "4294967296",
    "18446744073709551616",
    "99999999999999999999999",
    "1e308",
    "NaN",
    "#",
    ".",
    ">",
    "<",
    "^",
    "v",
    "*",
    "\n",
    "\r\n",
    "\t",
    " ",
    "\0",
    "\u{feff}",
    "é",
    "\u{202e}",
    "𝕄",
    "```",
    "```karel",
    ":",
    "markers:",
    "bag:",
    "(0,0)=1",
    "```\n",
];

/// A random token of the mutations' vocabulary (words, bounds, odd characters).
pub fn token<R: Rng + ?Sized>(rng: &mut R) -> &'static str {
    TOKENS[rng.random_range(0..TOKENS.len())]
}

/// `text` with one to `2^k` mutations; `splice` is another valid input to splice in.
pub fn mutate_text<R: Rng + ?Sized>(rng: &mut R, text: &str, splice: &str) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    let rounds = 1 << rng.random_range(0..4);
    for _ in 0..rounds {
        mutate_chars(rng, &mut chars, splice);
    }
    chars.into_iter().collect()
}

fn span<R: Rng + ?Sized>(rng: &mut R, len: usize) -> (usize, usize) {
    let a = rng.random_range(0..=len);
    let b = rng.random_range(0..=len);
    (a.min(b), a.max(b))
}

fn mutate_chars<R: Rng + ?Sized>(rng: &mut R, chars: &mut Vec<char>, splice: &str) {
    let (a, b) = span(rng, chars.len());
    match rng.random_range(0..10) {
        0 => {
            chars.drain(a..b);
        }
        1 => {
            let copy: Vec<char> = chars[a..b].to_vec();
            let at = rng.random_range(0..=chars.len());
            chars.splice(at..at, copy);
        }
        2 | 3 => {
            let at = rng.random_range(0..=chars.len());
            chars.splice(at..at, token(rng).chars());
        }
        4 => {
            if let Some(c) = chars.get_mut(a) {
                *c = char::from_u32(rng.random_range(0..0x11_0000)).unwrap_or('\u{fffd}');
            }
        }
        5 => {
            let other: Vec<char> = splice.chars().collect();
            let (c, d) = span(rng, other.len());
            chars.splice(a..b, other[c..d].iter().copied());
        }
        6 => repeat_span(rng, chars, a, b),
        7 => nest(rng, chars, a, b),
        8 => {
            if let Some(c) = chars.get_mut(a) {
                if let Some(d) = c.to_digit(10) {
                    *c = char::from_digit((d + 1) % 10, 10).unwrap_or('0');
                } else {
                    *c = if c.is_ascii_lowercase() {
                        c.to_ascii_uppercase()
                    } else {
                        c.to_ascii_lowercase()
                    };
                }
            }
        }
        _ => {
            let at = rng.random_range(0..=chars.len());
            let digits = rng.random_range(1..40);
            let number: String = (0..digits)
                .map(|_| char::from(b'0' + rng.random_range(0..10u8)))
                .collect();
            chars.splice(at..at, number.chars());
        }
    }
}

/// A span repeated up to thousands of times: long sequences, long lines, long tokens.
fn repeat_span<R: Rng + ?Sized>(rng: &mut R, chars: &mut Vec<char>, a: usize, b: usize) {
    let times = 1usize << rng.random_range(1..13);
    let copy: Vec<char> = chars[a..b.min(a + 32)].to_vec();
    let repeated: Vec<char> = copy
        .iter()
        .copied()
        .cycle()
        .take(copy.len() * times)
        .collect();
    chars.splice(a..a, repeated);
}

/// A span wrapped in up to thousands of levels of a nesting construct.
fn nest<R: Rng + ?Sized>(rng: &mut R, chars: &mut Vec<char>, a: usize, b: usize) {
    const WRAPS: &[(&str, &str)] = &[
        ("(", ")"),
        ("NOT(", ")"),
        ("not c( ", " c)"),
        ("WHILE(frontIsClear, ", ")"),
        ("REPEAT(R=5, ", ")"),
        ("IF(atTop, ", ", drop)"),
        ("WHILE(notAtTop, ", ")"),
        ("[", "]"),
        ("{\"a\":", "}"),
    ];
    let (open, close) = WRAPS[rng.random_range(0..WRAPS.len())];
    let depth = 1usize << rng.random_range(1..12);
    chars.splice(b..b, close.repeat(depth).chars());
    chars.splice(a..a, open.repeat(depth).chars());
}

/// `value` with one to eight changes at random places of its tree.
pub fn mutate_json<R: Rng + ?Sized>(rng: &mut R, value: &mut Value) {
    let rounds = 1 << rng.random_range(0..4);
    for _ in 0..rounds {
        let node = pick(rng, value);
        change(rng, node);
    }
}

/// A node of `value` reached by a random walk from the root.
fn pick<'v, R: Rng + ?Sized>(rng: &mut R, value: &'v mut Value) -> &'v mut Value {
    let stop = rng.random_bool(0.25);
    let len = match value {
        Value::Array(items) => items.len(),
        Value::Object(map) => map.len(),
        _ => 0,
    };
    if stop || len == 0 {
        return value;
    }
    let i = rng.random_range(0..len);
    match value {
        Value::Array(items) => pick(rng, &mut items[i]),
        Value::Object(map) => {
            let (_, child) = map.iter_mut().nth(i).expect("i < len");
            pick(rng, child)
        }
        _ => unreachable!("only containers have children"),
    }
}

fn change<R: Rng + ?Sized>(rng: &mut R, node: &mut Value) {
    match rng.random_range(0..8) {
        0 => *node = number(rng),
        1 => *node = Value::String(string(rng)),
        2 => {
            *node = [Value::Null, Value::Bool(true), Value::Array(vec![])][rng.random_range(0..3)]
                .clone()
        }
        3 => shrink(rng, node),
        4 => grow(rng, node),
        5 => {
            if let Value::String(s) = node {
                *s = mutate_text(rng, s, "");
            } else {
                *node = number(rng);
            }
        }
        6 => {
            let depth = 1usize << rng.random_range(1..10);
            for _ in 0..depth {
                *node = Value::Array(vec![std::mem::take(node)]);
            }
        }
        _ => {
            if let Value::Object(map) = node {
                map.insert(string(rng), number(rng));
            } else {
                *node = Value::Object(Default::default());
            }
        }
    }
}

/// A number at or past a bound of some reader, or a small one.
fn number<R: Rng + ?Sized>(rng: &mut R) -> Value {
    const EDGES: &[i128] = &[
        -1,
        0,
        1,
        2,
        7,
        8,
        9,
        20,
        255,
        256,
        1000,
        65535,
        65536,
        1 << 31,
        1 << 32,
        1 << 53,
        i64::MAX as i128,
        u64::MAX as i128,
        i64::MIN as i128,
    ];
    match rng.random_range(0..4) {
        0 => Value::from(rng.random_range(-3..300i64)),
        1 => serde_json::from_str(&EDGES[rng.random_range(0..EDGES.len())].to_string())
            .expect("an integer is JSON"),
        2 => Value::from([0.5, -0.0, 1e-300, 1e300, 2.5e9][rng.random_range(0..5)]),
        _ => serde_json::from_str("1e400").unwrap_or(Value::from(f64::MAX)),
    }
}

fn string<R: Rng + ?Sized>(rng: &mut R) -> String {
    let n = rng.random_range(0..4);
    (0..n).map(|_| token(rng)).collect()
}

fn shrink<R: Rng + ?Sized>(rng: &mut R, node: &mut Value) {
    match node {
        Value::Array(items) if !items.is_empty() => {
            let i = rng.random_range(0..items.len());
            items.remove(i);
        }
        Value::Object(map) if !map.is_empty() => {
            let key = map.keys().nth(rng.random_range(0..map.len())).cloned();
            map.remove(&key.expect("a key"));
        }
        Value::String(s) => s.clear(),
        _ => *node = Value::Null,
    }
}

/// The most bytes one duplication of array elements adds to a document, so that repeated changes
/// cannot compound into an input too big to generate.
pub const MAX_GROWTH: usize = 1 << 20;

/// An array's element duplicated up to thousands of times, at most [`MAX_GROWTH`] bytes.
fn grow<R: Rng + ?Sized>(rng: &mut R, node: &mut Value) {
    if let Value::Array(items) = node {
        if let Some(item) = items.first().cloned() {
            let most = MAX_GROWTH / item.to_string().len().max(1);
            let times = (1usize << rng.random_range(0..11)).min(most);
            items.extend(std::iter::repeat_n(item, times));
            return;
        }
    }
    *node = Value::Array(vec![std::mem::take(node)]);
}
