//! Printing, parsing and grammar trees.

use crate::checks::{check_error, check_round_trips};
use crate::fixtures::{config, max_test_depth, min_depth, GRAMMARS, GRAMMAR_NAMES};
use crate::strategies::{grammar_and_program, program, ANY_SHAPE};
use proptest::prelude::*;
use tracesynth_karel::{
    execute, parse, random_program, GrammarStyle, KarelError, Outcome, Semantics, Stmt, World,
    MAX_NESTING, MAX_RANDOM_DEPTH,
};

proptest! {
    #![proptest_config(config())]

    #[test]
    fn random_programs_round_trip(
        gi in 0..GRAMMARS.len(),
        h in prop_oneof![
            4 => 1usize..=10,
            1 => 11..=MAX_RANDOM_DEPTH,
            1 => MAX_RANDOM_DEPTH + 1..=1000,
        ],
        seed in any::<u64>(),
    ) {
        let g = &GRAMMARS[gi];
        if h > MAX_RANDOM_DEPTH {
            prop_assert!(matches!(random_program(g, h, seed), Err(KarelError::Invalid(_))));
            return Ok(());
        }
        let h = h.min(max_test_depth(gi));
        match random_program(g, h, seed) {
            Ok(p) => {
                prop_assert!(h >= min_depth(gi));
                prop_assert!(g.validate(&p).is_ok());
                let tree = g.to_tree(&p).unwrap();
                prop_assert!(tree.depth() <= h, "depth {} > {} for {}", tree.depth(), h, p);
                prop_assert_eq!(random_program(g, h, seed), Ok(p.clone()), "not deterministic");
                check_round_trips(gi, &p)?;
            }
            Err(e) => {
                prop_assert!(h < min_depth(gi), "no program of depth {} in {}: {}", h, g.name(), e);
                prop_assert!(matches!(e, KarelError::Invalid(_)));
            }
        }
    }

    #[test]
    fn generated_asts_round_trip((gi, p) in grammar_and_program()) {
        check_round_trips(gi, &p)?;
    }

    /// On ASTs of no grammar in particular, the parser accepts the printed program exactly when
    /// `validate` does, in both syntaxes, and then reads back the same program.
    #[test]
    fn parser_accepts_exactly_the_grammar(p in program(ANY_SHAPE)) {
        for (gi, g) in GRAMMARS.iter().enumerate() {
            let valid = g.validate(&p).is_ok();
            let text = p.to_string();
            let tokens = p.to_tokens();
            if valid {
                check_round_trips(gi, &p)?;
            } else {
                let thesis = parse(&text, g);
                prop_assert!(thesis.is_err(), "{} accepts {} but validate rejects it", g.name(), text);
                check_error(&text, &thesis.unwrap_err())?;
                let token = parse(&tokens, g);
                prop_assert!(token.is_err(), "{} accepts {} but validate rejects it", g.name(), tokens);
                check_error(&tokens, &token.unwrap_err())?;
                prop_assert!(g.to_tree(&p).is_err());
            }
        }
    }

    /// Any number of NOTs: the thesis grammar takes them up to the nesting limit, the
    /// standard grammars one; beyond that a parse error, never a panic (255 is also the
    /// storage limit of `Cond::negations`).
    #[test]
    fn stacked_nots_parse_or_fail_cleanly(
        n in prop_oneof![0usize..=4, MAX_NESTING - 5..=MAX_NESTING + 5, 250usize..=260, 0usize..=600],
    ) {
        let thesis = format!("IF({}frontIsClear{}, move)", "NOT(".repeat(n), ")".repeat(n));
        let tokens = format!(
            "DEF run m( IF {}c( frontIsClear c){} i( move i) m)",
            "c( not ".repeat(n),
            " c)".repeat(n)
        );
        for g in GRAMMARS.iter() {
            // Accepted for sure / rejected for sure; in between, the exact nesting count
            // (the IF's block and condition count too) decides.
            let (surely_ok, surely_err) = match g.style() {
                GrammarStyle::Thesis => (MAX_NESTING - 10, MAX_NESTING),
                GrammarStyle::Standard => (1, 2),
            };
            for text in [&thesis, &tokens] {
                match parse(text, g) {
                    Ok(p) => {
                        prop_assert!(n < surely_err, "{} accepted {} NOTs", g.name(), n);
                        let Stmt::If(c, _) = &p.body[0] else { panic!("{p}") };
                        prop_assert_eq!(c.negations as usize, n);
                        prop_assert_eq!(parse(&p.to_string(), g), Ok(p.clone()));
                    }
                    Err(e) => {
                        prop_assert!(n > surely_ok, "{} rejected {} NOTs: {}", g.name(), n, e);
                        prop_assert!(matches!(e, KarelError::Parse(_)), "{e:?}");
                        check_error(text, &e)?;
                    }
                }
            }
        }
    }

    /// Nesting within the limit parses in both syntaxes and runs; any deeper nesting, however
    /// deep, is a parse error rather than a stack overflow.
    #[test]
    fn deep_nesting_parses_or_fails_cleanly(
        depth in prop_oneof![9 => 1usize..=MAX_NESTING + 10, 1 => Just(20_000)],
        parens in prop_oneof![9 => 0usize..=MAX_NESTING + 10, 1 => Just(20_000)],
        tokens in any::<bool>(),
    ) {
        let text = if tokens {
            format!(
                "DEF run m( {}move{} m)",
                "IF c( frontIsClear c) i( ".repeat(depth),
                " i)".repeat(depth)
            )
        } else {
            let inner = format!("{}move{}", "(".repeat(parens), ")".repeat(parens));
            format!("{}{inner}{}", "IF(frontIsClear, ".repeat(depth), ")".repeat(depth))
        };
        let nesting = if tokens { depth } else { depth + parens };
        for g in GRAMMARS.iter() {
            match parse(&text, g) {
                Ok(p) => {
                    prop_assert!(nesting <= MAX_NESTING, "{} levels accepted", nesting);
                    prop_assert_eq!(parse(&p.to_tokens(), g), Ok(p.clone()));
                    prop_assert_eq!(parse(&p.to_string(), g), Ok(p.clone()));
                    let w = World::new(3, 3).unwrap();
                    let ex = execute(&p, &w, &Semantics::thesis(), true);
                    prop_assert_eq!(ex.outcome, Outcome::Finished);
                    prop_assert_eq!(ex.actions, 1);
                }
                Err(e) => {
                    prop_assert!(nesting + 2 > MAX_NESTING, "{} levels rejected: {}", nesting, e);
                    prop_assert!(matches!(e, KarelError::Parse(_)), "{e:?}");
                    check_error(&text, &e)?;
                }
            }
        }
    }
}

#[test]
fn random_programs_use_every_rule() {
    for (gi, g) in GRAMMARS.iter().enumerate() {
        let mut used = vec![false; g.grammar().len()];
        for seed in 0..3000 {
            let p = random_program(g, 8, seed).unwrap();
            for (rule, _) in g.to_tree(&p).unwrap().nodes_with_depth() {
                used[rule.0 as usize] = true;
            }
        }
        let unused: Vec<&str> = g
            .grammar()
            .rules()
            .iter()
            .zip(&used)
            .filter(|(_, &u)| !u)
            .map(|(r, _)| r.name.as_str())
            .collect();
        assert!(
            unused.is_empty(),
            "{}: rules never drawn: {unused:?}",
            GRAMMAR_NAMES[gi]
        );
    }
}
