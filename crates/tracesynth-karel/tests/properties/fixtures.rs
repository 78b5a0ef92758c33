//! Shared fixtures: the named grammars, the semantics presets, the proptest configuration and
//! the depths random programs are drawn at.

use proptest::prelude::*;
use std::sync::LazyLock;
use tracesynth_karel::{Semantics, MAX_RANDOM_DEPTH};

pub(crate) const GRAMMAR_NAMES: [&str; 3] = ["thesis", "karel", "karel-for-synthesis"];

pub(crate) static GRAMMARS: LazyLock<Vec<tracesynth_karel::KarelGrammar>> = LazyLock::new(|| {
    GRAMMAR_NAMES
        .iter()
        .map(|n| tracesynth_karel::KarelGrammar::by_name(n).unwrap())
        .collect()
});

pub(crate) fn presets() -> [Semantics; 3] {
    [
        Semantics::thesis(),
        Semantics::karel(),
        Semantics::karel_for_synthesis(),
    ]
}

pub(crate) fn config() -> ProptestConfig {
    ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// The largest depth the tests ask random programs of: the `karel` grammar is
/// supercritical under uniform rule choice (median tree size 163 at depth 16, 8,000 at 32,
/// 65,000 at 40), so its random programs are only practical at small depths.
pub(crate) fn max_test_depth(gi: usize) -> usize {
    if GRAMMAR_NAMES[gi] == "karel" {
        16
    } else {
        MAX_RANDOM_DEPTH
    }
}

pub(crate) fn min_depth(gi: usize) -> usize {
    let g = GRAMMARS[gi].grammar();
    g.min_depth(g.start())
}
