//! The interpreter.

use crate::alloc::allocations;
use crate::fixtures::{config, min_depth, presets, GRAMMARS};
use crate::reference::{check_run, execute_or_hang};
use crate::strategies::{any_bag, arb_world, grammar_and_program, random_params};
use proptest::prelude::*;
use tracesynth_grammar::Program;
use tracesynth_karel::{
    execute, parse, random_program, BagRule, Crash, FailureRule, KarelError, NoTrace, Outcome,
    RandomWorld, Semantics, World,
};

proptest! {
    #![proptest_config(config())]

    #[test]
    fn traces_of_random_programs_on_random_worlds(
        gi in 0..GRAMMARS.len(),
        h in 1usize..=9,
        program_seed in any::<u64>(),
        params in prop_oneof![Just(RandomWorld::default()), random_params(8)],
        world_seed in any::<u64>(),
    ) {
        let p = random_program(&GRAMMARS[gi], h.max(min_depth(gi)), program_seed).unwrap();
        let w = World::random(&params, world_seed).unwrap();
        for sem in presets() {
            check_run(&p, &w, &sem)?;
            // A finite bag starting empty never holds the 256th marker a put onto a full cell
            // needs; 50 statement calls put at most 51 markers.
            let room = sem.bag == BagRule::Finite || params.markers.1 + 51 < 255;
            if sem.failures == FailureRule::NoOp && room {
                prop_assert!(!matches!(execute(&p, &w, &sem, false).outcome, Outcome::Crashed(_)));
            }
        }
    }

    #[test]
    fn traces_of_generated_programs_on_arbitrary_worlds(
        (_, p) in grammar_and_program(),
        w in arb_world(10, any_bag()),
    ) {
        for sem in presets() {
            check_run(&p, &w, &sem)?;
        }
    }

    #[test]
    fn untraced_runs_allocate_nothing(
        gi in 0..GRAMMARS.len(),
        h in 1usize..=9,
        program_seed in any::<u64>(),
        w in prop_oneof![
            any::<u64>().prop_map(|s| World::random(&RandomWorld::default(), s).unwrap()),
            arb_world(12, any_bag()),
        ],
    ) {
        let p = random_program(&GRAMMARS[gi], h.max(min_depth(gi)), program_seed).unwrap();
        for sem in presets() {
            execute_or_hang(&p, &w, &sem)?;
            let mut scratch = w.clone();
            let code = p.compile();
            let before = allocations();
            let stats = tracesynth_karel::run_in_place(&code, &mut scratch, &sem, &mut NoTrace);
            let allocated = allocations() - before;
            prop_assert_eq!(allocated, 0, "{} allocations running {} under {}", allocated, p, sem.name);
            prop_assert_eq!(stats.actions, execute(&p, &w, &sem, false).actions);
        }
    }
}

/// A pick into a full `u32` bag fails instead of destroying a marker.
#[test]
fn a_pick_into_a_full_bag_conserves_markers() {
    let g = tracesynth_karel::KarelGrammar::by_name("thesis").unwrap();
    let p = parse("(pickMarker; move)", &g).unwrap();
    let text = format!("####\n#>.#\n####\nbag: {}\nmarkers: (0,0)=1\n", u32::MAX);
    let w = World::from_ascii(&text).unwrap();
    let ex = execute(&p, &w, &Semantics::thesis(), true);
    assert_eq!(ex.outcome, Outcome::Finished);
    assert_eq!(ex.final_world.bag(), u32::MAX);
    assert_eq!(
        ex.final_world.markers(),
        &[1, 0],
        "the failed pick kept the marker"
    );
    assert_eq!(ex.trace.len(), 2, "only the move changed the world");
    let mut crashing = Semantics::thesis();
    crashing.failures = FailureRule::Crash;
    let ex = execute(&p, &w, &crashing, false);
    assert_eq!(ex.outcome, Outcome::Crashed(Crash::BagFull));
}

/// Every preset bounds every program of every named grammar. Minimal case: an empty WHILE
/// body (karel-for-synthesis grammar) makes no statement call, and conditions are free under
/// `Counting::StatementCalls`, so nothing bounded the loop under `Semantics::karel()`.
#[test]
fn empty_while_bodies_terminate_under_every_preset() {
    let g = tracesynth_karel::KarelGrammar::by_name("karel-for-synthesis").unwrap();
    let p = parse("WHILE(noMarkersPresent, ())", &g).unwrap();
    let w = World::new(1, 1).unwrap();
    for sem in presets() {
        let ex = execute_or_hang(&p, &w, &sem).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(ex.actions, 0);
    }
}

/// A thesis tree of any NOT depth (the grammar allows any) converts to a program or to an
/// error, never a panic; a program it converts to converts back to the same tree.
#[test]
fn deeply_negated_trees_convert_or_fail_cleanly() {
    let g = tracesynth_karel::KarelGrammar::by_name("thesis").unwrap();
    let not = g.grammar().rule_id("NOT").unwrap();
    for n in [0usize, 1, 200, 255, 256, 300] {
        let mut tree = g
            .to_tree(&parse("IF(frontIsClear, move)", &g).unwrap())
            .unwrap();
        // Start(Block=ControlFlow(IF(Condition, Block)))
        let cond = &mut tree.children[0].children[0].children[0];
        for _ in 0..n {
            *cond = Program::new(not, vec![cond.clone()]);
        }
        g.grammar().check(&tree).unwrap();
        let converted = std::panic::catch_unwind(|| g.from_tree(&tree));
        match converted {
            Ok(Ok(p)) => assert_eq!(g.to_tree(&p).as_ref(), Ok(&tree), "{n} NOTs"),
            Ok(Err(e)) => assert!(matches!(e, KarelError::Invalid(_)), "{e:?}"),
            Err(_) => panic!("from_tree panicked on a valid tree with {n} NOTs"),
        }
    }
}
