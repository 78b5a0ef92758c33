//! The generator's unit tests: determinism, shares among targets, bad parameters and bounds.

use super::*;
use crate::{execute, parse, RandomWorld};
use tracesynth_harness::fixtures::assert_generation_sound;

fn trace(program: &str, world: &str) -> Vec<World> {
    let g = KarelGrammar::by_name("thesis").unwrap();
    let p = parse(program, &g).unwrap();
    execute(
        &p,
        &World::from_ascii(world).unwrap(),
        &Semantics::thesis(),
        true,
    )
    .trace
}

#[test]
fn pick_then_drop_needs_a_carry_to_another_cell() {
    let world = "######\n#>o..#\n######\n";
    assert!(pick_then_drop(&trace(
        "(move; pickMarker; move; putMarker)",
        world
    )));
    // Dropped back where it was picked: not a carry.
    assert!(!pick_then_drop(&trace(
        "(move; pickMarker; putMarker)",
        world
    )));
    // No move between the pick and the drop.
    assert!(!pick_then_drop(&trace(
        "(move; pickMarker; turnLeft; putMarker)",
        world
    )));
    // Picked up again at B afterwards, so B does not end with more.
    assert!(!pick_then_drop(&trace(
        "(move; pickMarker; move; putMarker; pickMarker)",
        world
    )));
    // A put with an empty bag is a no-op, so nothing is carried.
    assert!(!pick_then_drop(&trace("(move; move; putMarker)", world)));
}

#[test]
fn generation_is_deterministic_filtered_and_thread_independent() {
    // One problem per action target at each depth, all of them carrying.
    let params = Generator {
        depths: vec![7, 8],
        per_depth: 4,
        actions: vec![3, 4, 5, 6],
        seed: 11,
        ..Generator::default()
    };
    let draw = |progress: &dyn Fn(_)| generate_with_progress(&params, progress).unwrap();
    let a = assert_generation_sound(draw, (8, 5), params.max_size);
    for (i, p) in a.problems.iter().enumerate() {
        let target = params.actions[i % 4];
        assert!(p.examples.iter().any(|e| e.trace.len() > target));
        assert!(p.examples.iter().any(|e| pick_then_drop(&e.trace)));
        for e in &p.examples {
            assert_eq!((e.input.rows(), e.input.cols(), e.input.bag()), (6, 6, 0));
            let run = execute(&p.program, &e.input, &Semantics::thesis(), true);
            assert_eq!((&run.trace, &run.final_world), (&e.trace, &e.output));
        }
    }
    let other = generate(&Generator { seed: 12, ..params }).unwrap();
    assert_ne!(other.problems[0].program, a.problems[0].program);
}

#[test]
fn targets_share_a_depth_evenly_and_draw_on_their_own() {
    assert_eq!(shares(50, 4).collect::<Vec<_>>(), vec![13, 13, 12, 12]);
    assert_eq!(shares(2, 3).collect::<Vec<_>>(), vec![1, 1, 0]);
    let both = Generator {
        depths: vec![7],
        per_depth: 4,
        actions: vec![3, 5],
        ..Generator::default()
    };
    let only_five = Generator {
        per_depth: 2,
        actions: vec![5],
        ..both.clone()
    };
    let (both, only_five) = (generate(&both).unwrap(), generate(&only_five).unwrap());
    // Target 5's draws do not depend on target 3's (which here took none of its texts).
    let taken: HashSet<String> = both.problems[..2]
        .iter()
        .map(|p| p.program.to_string())
        .collect();
    let fives: Vec<String> = only_five
        .problems
        .iter()
        .map(|p| p.program.to_string())
        .collect();
    assert!(fives.iter().all(|t| !taken.contains(t)));
    let later: Vec<String> = both.problems[2..]
        .iter()
        .map(|p| p.program.to_string())
        .collect();
    assert_eq!(later, fives);
    for p in &both.problems[2..] {
        assert!(p.examples.iter().any(|e| e.trace.len() > 5));
    }
    let none = Generator {
        actions: vec![],
        ..Generator::default()
    };
    assert!(generate(&none).is_err());
}

#[test]
fn a_share_without_enough_carries_is_filled_or_fails() {
    // No depth-6 program that carries makes 5 actions: a carry at depth 6 is a sequence
    // of 4 actions, and deeper loops or a fifth action do not fit.
    let params = Generator {
        depths: vec![6],
        per_depth: 2,
        actions: vec![5],
        max_attempts: 20_000,
        ..Generator::default()
    };
    let filled = generate(&params).unwrap();
    assert_eq!(filled.problems.len(), 2);
    for p in &filled.problems {
        assert!(p.examples.iter().all(|e| !pick_then_drop(&e.trace)));
        assert!(p.examples.iter().any(|e| e.trace.len() > 5));
    }
    let strict = Generator {
        fill_without_pick_then_drop: false,
        ..params
    };
    let e = generate(&strict).unwrap_err().to_string();
    assert!(
        e.contains("only 0 of 2 problems of depth 6 (action target 5) in 20000 attempts"),
        "{e}"
    );
}

#[test]
fn bad_parameters_are_named_before_any_attempt() {
    let error = |change: fn(&mut Generator)| {
        let mut params = Generator {
            max_attempts: 1,
            ..Generator::default()
        };
        change(&mut params);
        generate(&params).unwrap_err().to_string()
    };
    assert_eq!(
        error(|p| p.world.markers = (5, 1)),
        "markers must be a range (min, max) with min <= max <= 255, got (5, 1)"
    );
    assert_eq!(
        error(|p| p.world.markers = (0, 256)),
        "markers must be a range (min, max) with min <= max <= 255, got (0, 256)"
    );
    assert_eq!(
        error(|p| p.depths = vec![13]),
        "depths[0] must be from 1 to 12, got 13"
    );
    assert_eq!(error(|p| p.depths = vec![6, 6]), "depth 6 is given twice");
    assert_eq!(error(|p| p.depths = vec![]), "give at least one depth");
    assert_eq!(
        error(|p| p.per_depth = 0),
        "per_depth must be from 1 to 10000, got 0"
    );
    assert_eq!(
        error(|p| p.worlds = 101),
        "worlds must be from 1 to 100, got 101"
    );
    assert_eq!(
        error(|p| p.max_size = 65),
        "max_size must be from 1 to 64, got 65"
    );
    assert_eq!(
        error(|p| p.max_attempts = 0),
        "max_attempts must be at least 1"
    );
    assert!(error(|p| p.world.rows = 0).contains("interior size"));
    assert!(error(|p| p.world.wall_prob = f64::NAN).contains("wall_prob"));
    // Depth 3 has fewer than 50 programs of at most 12 nodes.
    let few = error(|p| p.depths = vec![3]);
    assert!(few.contains("fewer than per_depth (50)"), "{few}");
}

#[test]
fn large_worlds_cut_the_attempts_to_the_cell_bound() {
    let large = |worlds, held_out| Generator {
        worlds,
        held_out,
        world: RandomWorld {
            rows: 255,
            cols: 255,
            ..RandomWorld::default()
        },
        ..Generator::default()
    };
    // One attempt draws 6 worlds of 65,025 cells; 2^30 cells make 2,752 attempts.
    assert_eq!(attempt_cap(&large(1, 5)), 2752);
    assert_eq!(attempt_cap(&Generator::default()), 2_000_000);
    let few = Generator {
        max_attempts: 10,
        ..large(1, 5)
    };
    assert_eq!(attempt_cap(&few), 10);
    assert!(capped(&few, 10).is_empty());
    assert!(capped(&large(1, 5), 2752).contains("MAX_GENERATION_CELLS"));
}

#[test]
fn a_failed_generation_names_the_bounds_that_fired() {
    let mut r = Rejections::default();
    assert_eq!(r.describe(), "");
    r.count(Rejection::Other);
    assert_eq!(r.describe(), "");
    r.count(Rejection::TraceLimit);
    r.count(Rejection::Budget);
    r.count(Rejection::Budget);
    let d = r.describe();
    assert!(
        d.contains("1 ended at the trace limit of 67108864 bytes"),
        "{d}"
    );
    assert!(d.contains("2 ended at the semantics' budget"), "{d}");
    assert_eq!(finished(Outcome::TraceLimit), Err(Rejection::TraceLimit));
    assert_eq!(finished(Outcome::Finished), Ok(()));
}
