//! Robustness: parse and from_ascii are total.

use crate::fixtures::{config, min_depth, GRAMMARS};
use crate::fuzz::{apply, check_parse_total, check_world_total, edit, token_soup};
use crate::strategies::{any_bag, arb_world};
use proptest::collection::vec;
use proptest::prelude::*;
use tracesynth_karel::random_program;

proptest! {
    #![proptest_config(config())]

    #[test]
    fn arbitrary_strings_never_panic(text in any::<String>()) {
        check_parse_total(&text)?;
        check_world_total(&text)?;
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in vec(any::<u8>(), 0..256)) {
        let text = String::from_utf8_lossy(&bytes);
        check_parse_total(&text)?;
        check_world_total(&text)?;
    }

    #[test]
    fn token_soup_never_panics(text in token_soup()) {
        check_parse_total(&text)?;
    }

    #[test]
    fn mutated_programs_never_panic(
        gi in 0..GRAMMARS.len(),
        h in 1usize..=8,
        seed in any::<u64>(),
        tokens in any::<bool>(),
        edits in vec(edit(), 1..=4),
    ) {
        let p = random_program(&GRAMMARS[gi], h.max(min_depth(gi)), seed).unwrap();
        let base = if tokens { p.to_tokens() } else { p.to_string() };
        check_parse_total(&apply(&base, &edits))?;
    }

    #[test]
    fn mutated_worlds_never_panic(w in arb_world(8, any_bag()), edits in vec(edit(), 1..=4)) {
        check_world_total(&apply(&w.to_ascii(), &edits))?;
    }

    /// A valid grid followed by arbitrary `bag:` and `markers:` lines: huge coordinates and
    /// counts, junk entries, non-ASCII text.
    #[test]
    fn arbitrary_world_trailers_never_panic(
        w in arb_world(6, any_bag()),
        keep in any::<bool>(),
        trailer in vec(
            prop_oneof![
                vec(
                    prop_oneof![
                        (
                            prop_oneof![0usize..40, any::<usize>(), Just(usize::MAX)],
                            prop_oneof![0usize..40, any::<usize>(), Just(usize::MAX)],
                            prop_oneof![0u64..300, any::<u64>()],
                        )
                            .prop_map(|(r, c, n)| format!("({r},{c})={n}")),
                        "\\PC{0,8}",
                    ],
                    0..4,
                )
                .prop_map(|entries| format!("markers: {}", entries.join(" "))),
                prop_oneof![any::<u64>().prop_map(|n| n.to_string()), "\\PC{0,6}"].prop_map(|b| format!("bag: {b}")),
            ],
            0..3,
        ),
    ) {
        let ascii = w.to_ascii();
        let grid: Vec<&str> = ascii.lines().filter(|l| keep || l.starts_with('#')).collect();
        let text = format!("{}\n{}\n", grid.join("\n"), trailer.join("\n"));
        check_world_total(&text)?;
    }
}
