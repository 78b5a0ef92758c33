//! Seeded random programs.

use crate::ast::KarelProgram;
use crate::error::KarelError;
use crate::grammar::KarelGrammar;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The largest `max_height` [`random_program`] accepts: deeper trees would nest beyond what
/// the parser reads back ([`crate::MAX_NESTING`]).
pub const MAX_RANDOM_HEIGHT: usize = 256;

/// A random program of height at most `max_height` (grammar-tree height, Herb.jl's depth),
/// drawn by [`tracesynth_grammar::Grammar::random_program`]; deterministic for `seed` on
/// every platform.
pub fn random_program(
    grammar: &KarelGrammar,
    max_height: usize,
    seed: u64,
) -> Result<KarelProgram, KarelError> {
    if max_height > MAX_RANDOM_HEIGHT {
        return Err(KarelError::invalid(format!(
            "max height {max_height} is above {MAX_RANDOM_HEIGHT}, the most random programs may have"
        )));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let tree = grammar.grammar().random_program(&mut rng, max_height).ok_or_else(|| {
        KarelError::invalid(format!(
            "the {} grammar has no program of height {max_height} or less (its smallest has height {})",
            grammar.name(),
            grammar.grammar().min_height(grammar.grammar().start())
        ))
    })?;
    grammar.from_tree(&tree)
}
