//! The interpreter's inner loop allocates nothing when tracing is off, and the search
//! allocates nothing per candidate once its buffers have grown.
//!
//! A counting global allocator wraps the system one; resetting a scratch world with
//! `clone_from` and running `run_in_place` with `NoTrace` must not touch it, whatever the
//! program does, under every preset. (One test per binary, running both checks in turn: a
//! parallel test would allocate.)

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use tracesynth_karel::{parse, run_in_place, KarelGrammar, NoTrace, RandomWorld, Semantics, World};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn runs_and_search_do_not_allocate_per_step() {
    untraced_runs_do_not_allocate();
    search_allocates_only_as_its_buffers_grow();
}

/// A baseline search of 20,000 candidates allocates only when a stream, a pool or the code
/// buffer grows (geometrically), not once per candidate: far fewer allocations than
/// candidates, and doubling the candidates adds far fewer allocations than candidates.
fn search_allocates_only_as_its_buffers_grow() {
    use tracesynth_engine::{search, CostModel, Limits, MatchMode, Problem};
    use tracesynth_karel::{execute, KarelDomain};
    let domain = KarelDomain {
        grammar: KarelGrammar::by_name("thesis").unwrap(),
        semantics: Semantics::thesis(),
    };
    let reference = parse(
        "REPEAT(R=4, (putMarker; (move; (turnLeft; (move; pickMarker)))))",
        &domain.grammar,
    )
    .unwrap();
    let examples = (0..5)
        .map(|seed| {
            let input = World::random(&RandomWorld::default(), seed)
                .unwrap()
                .with_bag(3);
            execute(&reference, &input, &domain.semantics, true).into_example(input)
        })
        .collect();
    let problem = Problem::new(examples, MatchMode::Exact);
    let allocations = |budget: u64| {
        let limits = Limits {
            budget,
            ..Limits::default()
        };
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        let result = search(&domain, &problem, &CostModel::uniform(), &limits);
        assert_eq!(
            result.enumerated, budget,
            "the problem lies beyond the budget"
        );
        ALLOCATIONS.load(Ordering::SeqCst) - before
    };
    let (small, large) = (allocations(20_000), allocations(40_000));
    assert!(
        small < 20_000 / 10,
        "{small} allocations for 20,000 candidates"
    );
    assert!(
        large - small < 20_000 / 10,
        "{} more for 20,000 more",
        large - small
    );
}

fn untraced_runs_do_not_allocate() {
    let programs = [
        ("thesis", "WHILE(noMarkersPresent, (move; IF(frontIsClear, turnLeft)))"),
        ("thesis", "REPEAT(R=5, (putMarker; (pickMarker; IFELSE(NOT(rightIsClear), turnRight, WHILE(frontIsClear, move)))))"),
        ("karel", "DEF run m( WHILE c( frontIsClear c) w( move putMarker w) REPEAT R=19 r( turnLeft r) m)"),
        ("karel-for-synthesis", "DEF run m( REPEAT R=10 r( REPEAT R=10 r( turnLeft move r) r) m)"),
    ];
    let presets = [
        Semantics::thesis(),
        Semantics::karel(),
        Semantics::karel_for_synthesis(),
    ];
    for (grammar, text) in programs {
        let program = parse(text, &KarelGrammar::by_name(grammar).unwrap())
            .unwrap()
            .compile();
        for seed in 0..20 {
            let start = World::random(&RandomWorld::default(), seed)
                .unwrap()
                .with_bag(3);
            let mut world = start.clone();
            for semantics in &presets {
                let before = ALLOCATIONS.load(Ordering::SeqCst);
                world.clone_from(&start); // resetting a scratch world reuses its buffers
                let stats = run_in_place(&program, &mut world, semantics, &mut NoTrace);
                let after = ALLOCATIONS.load(Ordering::SeqCst);
                assert_eq!(after, before, "{text} allocated under {}", semantics.name);
                assert!(stats.actions > 0);
            }
        }
    }
}
