//! Property tests of `tracesynth-karel`.
//!
//! - Printing and parsing: `parse(print(p)) == p` in both surface syntaxes for seeded random
//!   programs and for ASTs built directly by a recursive strategy, under all three grammars;
//!   nested, whitespace-laden and paren-less spellings read the same; the parser accepts a
//!   program exactly when `KarelGrammar::validate` does.
//! - Grammar trees: `from_tree(to_tree(p)) == p`, the tree checks, and random programs respect
//!   their depth bound.
//! - The interpreter: trace invariants under every semantics preset (first and last state,
//!   one successful primitive action between consecutive states, counts, conservation of
//!   markers with a finite bag, the marker cap of karel-for-synthesis, crash reasons);
//!   agreement with a small reference interpreter written here from the documented rules
//!   (exactly, for runs that did not hit their budget; as a prefix, for runs that did);
//!   traced and untraced runs agree, runs are deterministic and terminate (a 5 s watchdog),
//!   `NoTrace` runs allocate nothing.
//! - Worlds: ASCII and JSON round trips of arbitrary worlds; `World::random` follows its
//!   parameters, is deterministic and (golden value) platform-independent.
//! - Robustness: arbitrary text, token soup and mutated valid texts never make `parse` or
//!   `World::from_ascii` panic, and errors point inside the text; nesting and NOTs beyond
//!   `MAX_NESTING` are parse errors, not stack overflows; `from_tree` takes any NOT depth.
//!
//! Failure persistence is off (no `proptest-regressions/` files): a failing case is printed,
//! shrunk, in the test output.
//!
//! One test binary, one module per property area (`syntax`, `interpreter`, `worlds`,
//! `robustness`) over shared helpers: fixtures, strategies, checks and the reference
//! interpreter.

mod alloc;
mod checks;
mod fixtures;
mod fuzz;
mod printer;
mod reference;
mod strategies;

mod interpreter;
mod robustness;
mod syntax;
mod worlds;
