//! Seeded random programs.

use crate::language::ast::KarelProgram;
use crate::language::error::KarelError;
use crate::language::grammar::KarelGrammar;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The largest `max_depth` [`random_program`] accepts: deeper trees would nest beyond what
/// the parser reads back ([`crate::MAX_NESTING`]).
pub const MAX_RANDOM_DEPTH: usize = 256;

/// Draws a deep grammar may make before one reads back through the parser.
const MAX_DRAWS: usize = 64;

/// A random program of depth at most `max_depth` (grammar-tree depth as
/// [`tracesynth_grammar`'s docs](tracesynth_grammar#depth) count it, a leaf at 1), drawn by
/// [`tracesynth_grammar::Grammar::random_program`]; deterministic for `seed` on every
/// platform. A draw with more than [`crate::MAX_STATEMENTS`] statements (possible from a depth
/// of about 100) would not read back, so it is drawn again, at most 64 times.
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
    for _ in 0..MAX_DRAWS {
        let tree = grammar.grammar().random_program(&mut rng, max_depth).ok_or_else(|| {
            KarelError::invalid(format!(
                "the {} grammar has no program of depth {max_depth} or less (its smallest has depth {})",
                grammar.name(),
                grammar.grammar().min_depth(grammar.grammar().start())
            ))
        })?;
        let program = grammar.from_tree(&tree)?;
        if crate::language::syntax::parse(&program.to_string(), grammar).is_ok() {
            return Ok(program);
        }
    }
    Err(KarelError::invalid(format!(
        "{MAX_DRAWS} random programs of depth {max_depth} in the {} grammar all had more than \
         {} statements; ask for a smaller depth",
        grammar.name(),
        crate::language::syntax::MAX_STATEMENTS
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_deep_draw_past_the_statement_bound_is_drawn_again() {
        // This seed's first draw at depth 124 has more than MAX_STATEMENTS statements (found
        // by the round-trip property test), which the parser would refuse.
        let g = KarelGrammar::by_name("karel-for-synthesis").unwrap();
        let p = random_program(&g, 124, 15_635_003_980_166_115_043).unwrap();
        assert_eq!(
            crate::language::syntax::parse(&p.to_string(), &g).unwrap(),
            p
        );
        let mut rng = ChaCha8Rng::seed_from_u64(15_635_003_980_166_115_043);
        let first = g
            .from_tree(&g.grammar().random_program(&mut rng, 124).unwrap())
            .unwrap();
        assert!(crate::language::syntax::parse(&first.to_string(), &g).is_err());
    }
}
