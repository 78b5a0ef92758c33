//! Seeded random programs.

use crate::ast::KarelProgram;
use crate::error::KarelError;
use crate::grammar::KarelGrammar;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The largest `max_depth` [`random_program`] accepts: deeper trees would nest beyond what
/// the parser reads back ([`crate::MAX_NESTING`]).
pub const MAX_RANDOM_DEPTH: usize = 256;

/// A random program of depth at most `max_depth` (grammar-tree depth as
/// [`tracesynth_grammar`'s docs](tracesynth_grammar#depth) count it, a leaf at 1), drawn by
/// [`tracesynth_grammar::Grammar::random_program`]; deterministic for `seed` on every
/// platform.
pub fn random_program(
    grammar: &KarelGrammar,
    max_depth: usize,
    seed: u64,
) -> Result<KarelProgram, KarelError> {
    if max_depth > MAX_RANDOM_DEPTH {
        return Err(KarelError::invalid(format!(
            "max depth {max_depth} is above {MAX_RANDOM_DEPTH}, the most random programs may have"
        )));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let tree = grammar.grammar().random_program(&mut rng, max_depth).ok_or_else(|| {
        KarelError::invalid(format!(
            "the {} grammar has no program of depth {max_depth} or less (its smallest has depth {})",
            grammar.name(),
            grammar.grammar().min_depth(grammar.grammar().start())
        ))
    })?;
    grammar.from_tree(&tree)
}
