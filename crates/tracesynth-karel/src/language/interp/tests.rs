//! The interpreter's unit tests: each semantics rule on small worlds.

use super::*;
use crate::language::ast::{Action, Cond};
use crate::{parse, KarelGrammar, Stmt};

fn run(src: &str, grammar: &str, world: &str, sem: Semantics) -> Execution {
    let p = parse(src, &KarelGrammar::by_name(grammar).unwrap()).unwrap();
    execute(&p, &World::from_ascii(world).unwrap(), &sem, true)
}

const ROW: &str = "#####\n#>..#\n#####\n";

#[test]
fn failures_are_no_ops_or_crashes_by_semantics() {
    let ex = run(
        "(move; move; move; turnLeft)",
        "thesis",
        ROW,
        Semantics::thesis(),
    );
    assert_eq!(ex.outcome, Outcome::Finished);
    assert_eq!(ex.actions, 4);
    assert_eq!(
        ex.trace.len(),
        4,
        "the failed third move leaves no snapshot"
    );
    let ex = run(
        "(move; move; move; turnLeft)",
        "karel",
        ROW,
        Semantics::karel_for_synthesis(),
    );
    assert_eq!(ex.outcome, Outcome::Crashed(Crash::MoveIntoWall));
    assert_eq!(ex.final_world.hero(), (0, 2));
    assert_eq!(ex.final_world.direction(), crate::Direction::E);
}

#[test]
fn finite_bag_moves_markers_between_cell_and_bag() {
    let w = "#####\n#>o.#\n#####\n";
    let ex = run(
        "(putMarker; move; pickMarker; pickMarker; move; putMarker; putMarker)",
        "thesis",
        w,
        Semantics::thesis(),
    );
    assert_eq!(ex.final_world.markers(), &[0, 0, 1]);
    assert_eq!(ex.final_world.bag(), 0);
    // put (empty bag), second pick (empty cell) and second put fail: 4 changes + start.
    assert_eq!(ex.trace.len(), 5);
    let ex = run(
        "(putMarker; move; pickMarker)",
        "thesis",
        w,
        Semantics::karel(),
    );
    assert_eq!(ex.final_world.markers(), &[1, 0, 0]);
    assert_eq!(ex.final_world.bag(), 0, "an unlimited bag is never touched");
}

#[test]
fn thesis_while_stops_silently_at_twice_the_bordered_side() {
    // 1 x 3 interior: the longer bordered side is 5, so the cap is 10 iterations.
    let ex = run(
        "WHILE(noMarkersPresent, turnLeft)",
        "thesis",
        ROW,
        Semantics::thesis(),
    );
    assert_eq!(ex.outcome, Outcome::Finished);
    assert_eq!(ex.actions, 10);
}

#[test]
fn karel_statement_call_limit_allows_51_turns() {
    let ex = run(
        "WHILE(frontIsClear, turnLeft)",
        "karel",
        "#####\n#...#\n#.>.#\n#...#\n#####\n",
        Semantics::karel(),
    );
    assert_eq!(ex.outcome, Outcome::Limit(Counting::StatementCalls));
    assert_eq!(ex.actions, 51);
}

#[test]
fn bunel_event_limit_lets_the_thousandth_event_take_effect() {
    let mut sem = Semantics::karel_for_synthesis();
    let w = World::new(3, 3).unwrap();
    let turns = |n: usize| KarelProgram {
        body: vec![Stmt::Action(Action::TurnLeft); n],
    };
    let ex = execute(&turns(999), &w, &sem, false);
    assert_eq!(ex.outcome, Outcome::Finished);
    let ex = execute(&turns(1000), &w, &sem, false);
    assert_eq!(ex.outcome, Outcome::Limit(Counting::Events));
    assert_eq!(
        ex.final_world.direction(),
        crate::Direction::E,
        "1000 left turns applied"
    );
    sem.budget = None;
    assert_eq!(
        execute(&turns(5000), &w, &sem, false).outcome,
        Outcome::Finished
    );
}

#[test]
fn marker_cap_and_overflow() {
    let w = World::new(1, 1).unwrap();
    let puts = |n: u8| KarelProgram {
        body: vec![Stmt::Repeat(n, vec![Stmt::Action(Action::PutMarker)])],
    };
    let ex = execute(&puts(10), &w, &Semantics::karel_for_synthesis(), false);
    assert_eq!(ex.outcome, Outcome::Crashed(Crash::CellFull));
    assert_eq!(ex.final_world.markers(), &[9]);
    let mut sem = Semantics::karel();
    sem.budget = None;
    let ex = execute(&puts(255), &w, &sem, false);
    assert_eq!(
        (ex.outcome, ex.final_world.markers()[0]),
        (Outcome::Finished, 255)
    );
    let twice = KarelProgram {
        body: vec![
            Stmt::Repeat(255, vec![Stmt::Action(Action::PutMarker)]),
            Stmt::Action(Action::PutMarker),
        ],
    };
    assert_eq!(
        execute(&twice, &w, &sem, false).outcome,
        Outcome::Crashed(Crash::MarkerOverflow)
    );
}

/// Snapshot bytes of a world of `rows x cols`, from the world's layout: the value itself,
/// then one `bool` wall flag and one `u8` marker count per cell.
fn layout_bytes(rows: usize, cols: usize) -> usize {
    std::mem::size_of::<World>() + rows * cols * (size_of::<bool>() + size_of::<u8>())
}

#[test]
fn a_trace_holds_as_many_snapshots_as_its_bytes_allow() {
    let w = World::new(4, 7).unwrap();
    let spin = KarelProgram {
        body: vec![Stmt::Repeat(5, vec![Stmt::Action(Action::TurnLeft); 5])],
    }
    .compile();
    for fit in [0, 1, 2, 17] {
        let bytes = fit * layout_bytes(4, 7);
        for bound in [bytes, bytes + layout_bytes(4, 7) - 1] {
            let ex = execute_traced(&spin, &w, &Semantics::thesis(), bound);
            assert_eq!(ex.outcome, Outcome::TraceLimit);
            assert_eq!(ex.trace.len(), fit, "bound {bound}");
            // The start and `fit - 1` turns are recorded; the next turn did not fit.
            assert_eq!(ex.actions, fit as u64);
            let turns = fit % 4;
            let expected = (0..turns).fold(w.direction(), |d, _| d.left());
            assert_eq!(ex.final_world.direction(), expected);
        }
    }
    let all = execute_traced(&spin, &w, &Semantics::thesis(), 26 * layout_bytes(4, 7));
    assert_eq!((all.outcome, all.trace.len()), (Outcome::Finished, 26));
    assert_eq!(all.outcome.reason(), None);
    let cut = execute_traced(&spin, &w, &Semantics::thesis(), 25 * layout_bytes(4, 7));
    assert_eq!(cut.outcome.to_string(), "limit (trace limit)");
}

#[test]
fn the_default_trace_bound_stops_a_run_of_millions_of_changes() {
    let w = World::new(32, 32).unwrap();
    let ex = run_nested_repeats(&w, true);
    assert_eq!(ex.outcome, Outcome::TraceLimit);
    assert_eq!(ex.trace.len(), MAX_TRACE_BYTES / layout_bytes(32, 32));
    let untraced = run_nested_repeats(&w, false);
    assert_eq!(untraced.outcome, Outcome::Limit(Counting::Events));
}

/// 11 nested `REPEAT(R=5, ...)` around a turn, issue 15's reproducer: 5^11 turns.
fn run_nested_repeats(w: &World, trace: bool) -> Execution {
    let body = (0..11).fold(vec![Stmt::Action(Action::TurnLeft)], |body, _| {
        vec![Stmt::Repeat(5, body)]
    });
    execute(&KarelProgram { body }, w, &Semantics::thesis(), trace)
}

fn leaps(src: &str, world: &str) -> Execution {
    run(src, "karel", world, Semantics::leaps())
}

#[test]
fn leaps_while_guard_ends_a_loop_back_in_its_first_state() {
    // Reference §2: four left turns bring the hero back to its first state; the fifth
    // test finds it recorded. 4 actions + 5 perceptions = 9 API calls.
    let ex = leaps(
        "WHILE(markersPresent, turnLeft)",
        "###\n#>#\n###\nmarkers: (0,0)=1\n",
    );
    assert_eq!(ex.outcome, Outcome::Crashed(Crash::RepeatedState));
    assert_eq!((ex.actions, ex.condition_checks), (4, 5));
    assert_eq!(ex.final_world.direction(), crate::Direction::E);
    assert_eq!(
        ex.outcome.to_string(),
        "crashed (a WHILE loop repeated a state)"
    );
}

#[test]
fn leaps_while_states_survive_reentry_but_are_per_statement() {
    // First entry: empty cell recorded, put, test false. The pick empties the cell; the
    // second entry's first test finds the empty cell recorded.
    let again = "REPEAT(R=2, (WHILE(noMarkersPresent, putMarker); pickMarker))";
    let ex = leaps(again, "###\n#>#\n###\n");
    assert_eq!(ex.outcome, Outcome::Crashed(Crash::RepeatedState));
    assert_eq!((ex.actions, ex.condition_checks), (2, 3));
    assert_eq!(ex.final_world.markers(), &[0]);
    // Two WHILE statements in the same state: each has its own records.
    let two =
        "(WHILE(noMarkersPresent, putMarker); pickMarker; WHILE(noMarkersPresent, putMarker))";
    let ex = leaps(two, "###\n#>#\n###\n");
    assert_eq!(ex.outcome, Outcome::Finished);
    assert_eq!((ex.actions, ex.condition_checks), (3, 4));
    assert_eq!(ex.final_world.markers(), &[1]);
}

#[test]
fn leaps_blocked_move_turns_around_and_marker_failures_are_no_ops() {
    // East twice, the third move meets the border and turns West, the fourth goes back.
    let ex = leaps("(move; move; move; move)", ROW);
    assert_eq!(ex.outcome, Outcome::Finished);
    assert_eq!(ex.final_world.hero(), (0, 1));
    assert_eq!(ex.final_world.direction(), crate::Direction::W);
    assert_eq!(ex.trace.len(), 5, "the turn-around is a change of state");
    let one = "###\n#>#\n###\n";
    let ex = leaps("(pickMarker; REPEAT(R=11, putMarker))", one);
    assert_eq!(ex.outcome, Outcome::Finished);
    assert_eq!(ex.final_world.markers(), &[10], "the 11th put is a no-op");
    assert_eq!(ex.actions, 12);
    assert_eq!(ex.trace.len(), 11, "start and the 10 puts that took effect");
}

/// `n` left turns followed by `last`.
fn turns_then(n: usize, last: Vec<Stmt>) -> KarelProgram {
    let mut body = vec![Stmt::Action(Action::TurnLeft); n];
    body.extend(last);
    KarelProgram { body }
}

#[test]
fn leaps_call_past_the_budget_takes_effect_but_a_move_turns_around() {
    let w = World::new(1, 3).unwrap();
    let sem = Semantics::leaps();
    let act = |a| vec![Stmt::Action(a)];
    // 99 x 101 no-op picks (REPEATs are free) make 9,999 calls; call 10,000 is the move:
    // it advances and the run finishes.
    let picks = Stmt::Repeat(
        99,
        vec![Stmt::Repeat(101, vec![Stmt::Action(Action::PickMarker)])],
    );
    let p = KarelProgram {
        body: vec![picks, Stmt::Action(Action::Move)],
    };
    let ex = execute(&p, &w, &sem, false);
    assert_eq!(
        (ex.outcome, ex.final_world.hero()),
        (Outcome::Finished, (0, 1))
    );
    assert_eq!(ex.actions, 10_000);
    // Call 10,001 is the move: 10,000 turns face East again, the move turns West.
    let ex = execute(&turns_then(10_000, act(Action::Move)), &w, &sem, true);
    assert_eq!(ex.outcome, Outcome::Limit(Counting::ApiCalls));
    assert_eq!(ex.outcome.reason().as_deref(), Some("API-call limit"));
    assert_eq!(ex.actions, 10_001);
    assert_eq!(ex.final_world.hero(), (0, 0));
    assert_eq!(ex.final_world.direction(), crate::Direction::W);
    assert_eq!(ex.trace.len(), 10_002);
    // A put on call 10,001 takes effect; the turn after it does not run.
    let put_turn = vec![
        Stmt::Action(Action::PutMarker),
        Stmt::Action(Action::TurnLeft),
    ];
    let ex = execute(&turns_then(10_000, put_turn), &w, &sem, false);
    assert_eq!(ex.outcome, Outcome::Limit(Counting::ApiCalls));
    assert_eq!(ex.actions, 10_001);
    assert_eq!(ex.final_world.markers(), &[1, 0, 0]);
    assert_eq!(ex.final_world.direction(), crate::Direction::E);
    // A perception on call 10,001 ends the run before its body.
    let cond = Cond {
        test: crate::Test::FrontIsClear,
        negations: 0,
    };
    let guarded = vec![Stmt::If(cond, act(Action::Move))];
    let ex = execute(&turns_then(10_000, guarded), &w, &sem, false);
    assert_eq!(ex.outcome, Outcome::Limit(Counting::ApiCalls));
    assert_eq!((ex.actions, ex.condition_checks), (10_000, 1));
    assert_eq!(ex.final_world.hero(), (0, 0));
}

#[test]
fn leaps_counts_no_op_failures_but_not_repeats() {
    // 10,000 calls of no-op picks (100 x 100 REPEAT iterations, free), then a move on
    // call 10,001.
    let picks = Stmt::Repeat(
        100,
        vec![Stmt::Repeat(100, vec![Stmt::Action(Action::PickMarker)])],
    );
    let p = KarelProgram {
        body: vec![picks, Stmt::Action(Action::Move)],
    };
    let mut sem = Semantics::leaps();
    let w = World::new(1, 3).unwrap();
    let ex = execute(&p, &w, &sem, false);
    assert_eq!(ex.outcome, Outcome::Limit(Counting::ApiCalls));
    assert_eq!(ex.final_world.direction(), crate::Direction::W);
    // With a failing blocked move, the move past the budget does nothing.
    sem.blocked_move = crate::BlockedMove::Fail;
    let ex = execute(&p, &w, &sem, false);
    assert_eq!(ex.outcome, Outcome::Limit(Counting::ApiCalls));
    assert_eq!(ex.final_world, w);
}

#[test]
fn semantics_serialized_without_the_leaps_fields_read_as_before() {
    let mut json: serde_json::Value = serde_json::to_value(Semantics::thesis()).unwrap();
    let fields = json.as_object_mut().unwrap();
    assert!(fields.remove("blocked_move").is_some() && fields.remove("while_guard").is_some());
    let read: Semantics = serde_json::from_value(json).unwrap();
    assert_eq!(read, Semantics::thesis());
    let leaps = serde_json::to_string(&Semantics::leaps()).unwrap();
    assert_eq!(
        serde_json::from_str::<Semantics>(&leaps).unwrap(),
        Semantics::leaps()
    );
}

#[test]
fn untraced_run_matches_traced_final_state() {
    let p = parse(
        "(move; WHILE(frontIsClear, (putMarker; move)))",
        &KarelGrammar::by_name("thesis").unwrap(),
    )
    .unwrap();
    let w = World::from_ascii("######\n#>...#\n######\nbag: 2\n").unwrap();
    let a = execute(&p, &w, &Semantics::thesis(), true);
    let b = execute(&p, &w, &Semantics::thesis(), false);
    assert_eq!(a.final_world, b.final_world);
    assert_eq!(a.trace.last(), Some(&a.final_world));
    assert!(b.trace.is_empty());
    assert_eq!(a.final_world.markers(), &[0, 1, 1, 0]);
}
