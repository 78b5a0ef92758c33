//! The cursor's unit tests: step by step, it acts as the whole run does, under every budget,
//! cap and failure rule.

use super::*;
use crate::language::semantics::Budget;
use crate::{
    execute_code, parse, random_program, KarelGrammar, RandomWorld, Recorder, MAX_TRACE_BYTES,
};
use proptest::prelude::*;
use Action::{Move, PickMarker, PutMarker, TurnLeft, TurnRight};

/// Steps a cursor over `code` from `start` as a policy's caller does, applying each action
/// with [`ProgramCursor::perform`] and stopping at a crash; checks that the actions, the trace, the final world and
/// the crash are those of a whole run of the interpreter, and returns the actions.
fn check(code: &[Op], start: &World, semantics: &Semantics) -> Vec<Action> {
    let mut cursor = ProgramCursor::new(code.to_vec(), semantics).unwrap();
    let mut world = start.clone();
    let mut trace = Recorder::new(start, MAX_TRACE_BYTES);
    assert!(trace.changed(start).is_continue());
    let mut actions = Vec::new();
    let mut crash = None;
    while let Some(action) = cursor.next_action(&world) {
        actions.push(action);
        let outcome = cursor.perform(action, &mut world, &mut trace);
        assert_ne!(outcome, Outcome::TraceLimit);
        if let Outcome::Crashed(c) = outcome {
            crash = Some(c);
            break;
        }
        assert!(actions.len() < 100_000_000, "runaway cursor");
    }
    assert!(cursor.finished(), "finished once the run ended");
    assert_eq!(cursor.next_action(&world), None, "and stays finished");
    let whole = execute_code(code, start, semantics, true);
    assert_eq!(actions.len() as u64, whole.actions, "actions {actions:?}");
    assert_eq!(
        trace.into_snapshots(),
        whole.trace,
        "trace of actions {actions:?}"
    );
    assert_eq!(world, whole.final_world);
    // The cursor ends at a repeated state without a crashing action.
    let crashed = match whole.outcome {
        Outcome::Crashed(Crash::RepeatedState) => None,
        Outcome::Crashed(c) => Some(c),
        _ => None,
    };
    assert_eq!(crash, crashed);
    actions
}

/// `semantics` with a budget of `max` of what `counting` counts.
fn with_budget(mut semantics: Semantics, counting: Counting, max: u64) -> Semantics {
    semantics.budget = Some(Budget { counting, max });
    semantics
}

fn with_api_calls(semantics: Semantics, max: u64) -> Semantics {
    with_budget(semantics, Counting::ApiCalls, max)
}

#[test]
fn leaps_guard_and_turn_arounds_as_the_interpreter_has_them() {
    let s = Semantics::leaps();
    let marked = world("###\n#>#\n###\nmarkers: (0,0)=1\n");
    let spin = code("WHILE(markersPresent, turnLeft)", "karel");
    assert_eq!(check(&spin, &marked, &s), [TurnLeft; 4]);
    let again = code(
        "REPEAT(R=2, (WHILE(noMarkersPresent, putMarker); pickMarker))",
        "karel",
    );
    assert_eq!(
        check(&again, &world("###\n#>#\n###\n"), &s),
        [PutMarker, PickMarker]
    );
    // The guard starts afresh at a restart, from the world of the first step.
    let mut cursor = ProgramCursor::new(spin, &s).unwrap();
    for _ in 0..2 {
        let mut turns = 0;
        while cursor.next_action(&marked).is_some() {
            turns += 1;
        }
        assert_eq!(
            turns, 1,
            "the world given never turns: the second test repeats"
        );
        cursor.restart();
    }
    let bump = code("(move; move; move; move)", "karel");
    assert_eq!(check(&bump, &world(ROW), &s), [Move; 4]);
}

#[test]
fn the_move_past_an_api_call_budget_is_flagged() {
    let p = code("(turnLeft; move; move)", "karel");
    let w = world(ROW);
    for (max, moves) in [(1, 1), (2, 2), (3, 2)] {
        let s = with_api_calls(Semantics::leaps(), max);
        assert_eq!(check(&p, &w, &s).len(), moves + 1);
    }
    let mut cursor = ProgramCursor::new(p.clone(), &with_api_calls(Semantics::leaps(), 1)).unwrap();
    assert_eq!(cursor.next_action(&w), Some(TurnLeft));
    assert!(!cursor.move_turns_around() && !cursor.finished());
    assert_eq!(cursor.next_action(&w), Some(Move));
    assert!(cursor.move_turns_around() && !cursor.move_stays() && cursor.finished());
    let mut failing = with_api_calls(Semantics::leaps(), 1);
    failing.blocked_move = BlockedMove::Fail;
    let mut cursor = ProgramCursor::new(p, &failing).unwrap();
    cursor.next_action(&w);
    assert_eq!(cursor.next_action(&w), Some(Move));
    assert!(cursor.move_stays() && !cursor.move_turns_around());
}

fn code(src: &str, grammar: &str) -> Vec<Op> {
    parse(src, &KarelGrammar::by_name(grammar).unwrap())
        .unwrap()
        .compile()
}

fn world(ascii: &str) -> World {
    World::from_ascii(ascii).unwrap()
}

/// A 1 x 3 corridor, the hero at its west end facing East.
const ROW: &str = "#####\n#>..#\n#####\n";

fn with_events(semantics: Semantics, max: u64) -> Semantics {
    with_budget(semantics, Counting::Events, max)
}

#[test]
fn while_stops_at_its_cap_and_each_while_start_gets_a_fresh_cap() {
    // 1 x 3 interior: the cap is 2 * (3 + 2) = 10 iterations.
    let turns = check(
        &code("WHILE(noMarkersPresent, turnLeft)", "thesis"),
        &world(ROW),
        &Semantics::thesis(),
    );
    assert_eq!(turns, [TurnLeft; 10]);
    let turns = check(
        &code("REPEAT(R=2, WHILE(noMarkersPresent, turnRight))", "thesis"),
        &world(ROW),
        &Semantics::thesis(),
    );
    assert_eq!(turns, [TurnRight; 20]);
    // A condition that turns false ends the loop before the cap.
    let moves = check(
        &code("WHILE(frontIsClear, move)", "thesis"),
        &world(ROW),
        &Semantics::thesis(),
    );
    assert_eq!(moves, [Move; 2]);
}

#[test]
fn repeat_runs_its_body_the_given_number_of_times() {
    let w = world(ROW);
    let s = Semantics::thesis();
    let turns = check(&code("REPEAT(R=3, turnLeft)", "thesis"), &w, &s);
    assert_eq!(turns, [TurnLeft; 3]);
    let none = check(&code("(REPEAT(R=0, move); turnRight)", "karel"), &w, &s);
    assert_eq!(none, [TurnRight]);
    let both = check(&code("REPEAT(R=2, (move; turnLeft))", "thesis"), &w, &s);
    assert_eq!(both, [Move, TurnLeft, Move, TurnLeft]);
}

#[test]
fn ifelse_takes_either_branch_by_its_condition() {
    let program = code("(IFELSE(frontIsClear, move, turnLeft); putMarker)", "karel");
    let s = Semantics::karel_for_synthesis();
    assert_eq!(check(&program, &world(ROW), &s), [Move, PutMarker]);
    let facing_wall = world("#####\n#..>#\n#####\n");
    assert_eq!(check(&program, &facing_wall, &s), [TurnLeft, PutMarker]);
    let when = code("(IF(NOT(frontIsClear), turnRight); move)", "karel");
    assert_eq!(check(&when, &world(ROW), &s), [Move]);
    assert_eq!(check(&when, &facing_wall, &s), [TurnRight, Move]);
}

#[test]
fn nested_loops() {
    let w = world("######\n#>...#\n######\n");
    let s = Semantics::thesis();
    let there_and_back = code(
        "REPEAT(R=2, (WHILE(frontIsClear, move); turnLeft; turnLeft))",
        "karel",
    );
    let half = [Move, Move, Move, TurnLeft, TurnLeft];
    assert_eq!(check(&there_and_back, &w, &s), [half, half].concat());
    let grid = code(
        "WHILE(frontIsClear, (move; REPEAT(R=2, IF(frontIsClear, (putMarker; pickMarker)))))",
        "karel",
    );
    let w = w.with_bag(1);
    let step = [Move, PutMarker, PickMarker, PutMarker, PickMarker];
    let mut expected = [step, step].concat();
    expected.push(Move); // the last move faces the wall: the IFs do nothing
    assert_eq!(check(&grid, &w, &s), expected);
}

#[test]
fn empty_bodies_perform_nothing() {
    let s = Semantics::karel_for_synthesis();
    let g = "karel-for-synthesis";
    let w = world(ROW);
    assert_eq!(check(&code("()", g), &w, &s), []);
    assert_eq!(check(&[], &w, &s), []);
    let p = code("(IF(frontIsClear, ()); REPEAT(R=3, ()); move)", g);
    assert_eq!(check(&p, &w, &s), [Move]);
    let p = code("(IFELSE(frontIsClear, (), turnLeft); move)", g);
    assert_eq!(check(&p, &w, &s), [Move]);
    // An empty WHILE whose condition holds ends by the budget, as in the interpreter.
    let p = code("(WHILE(frontIsClear, ()); move)", g);
    assert_eq!(check(&p, &w, &s), []);
    let p = code("(WHILE(noMarkersPresent, ()); move)", g);
    assert_eq!(check(&p, &w.with_markers(0, 0, 1).unwrap(), &s), [Move]);
}

#[test]
fn restart_goes_back_to_the_start_with_the_whole_budget() {
    let program = code("(move; turnLeft; REPEAT(R=3, putMarker))", "karel");
    let s = with_events(Semantics::karel_for_synthesis(), 5);
    let w = world(ROW);
    let mut cursor = ProgramCursor::new(program, &s).unwrap();
    assert_eq!(cursor.next_action(&w), Some(Move));
    cursor.restart();
    // Without applying actions the world stays put; the program restarts all the same.
    let mut seen = Vec::new();
    while let Some(a) = cursor.next_action(&w) {
        seen.push(a);
    }
    // move, turnLeft, the REPEAT's first event, one put: the fifth event ends the run.
    assert_eq!(seen, [Move, TurnLeft, PutMarker]);
    assert!(cursor.finished());
    cursor.restart();
    assert!(!cursor.finished());
    assert_eq!(cursor.next_action(&w), Some(Move));
    assert_eq!(cursor.next_action(&w), Some(TurnLeft));
    assert_eq!(cursor.next_action(&w), Some(PutMarker));
}

#[test]
fn new_refuses_statement_call_budgets() {
    let err = ProgramCursor::new(code("move", "karel"), &Semantics::karel()).unwrap_err();
    let message = err.to_string();
    assert!(
        message.contains("Counting::StatementCalls")
            && message.contains("no budget, an event budget"),
        "{message}"
    );
    let mut unbounded = Semantics::karel();
    unbounded.budget = None;
    assert!(ProgramCursor::new(vec![], &unbounded).is_ok());
    assert!(ProgramCursor::new(vec![], &Semantics::thesis()).is_ok());
}

#[test]
fn the_event_budget_ends_the_run_where_the_interpreter_stops() {
    let turns = code("(turnLeft; turnLeft; turnLeft; turnLeft)", "karel");
    let w = world(ROW);
    let s = with_events(Semantics::karel_for_synthesis(), 3);
    // The action that brings the count to the budget takes effect.
    assert_eq!(check(&turns, &w, &s), [TurnLeft; 3]);
    let mut cursor = ProgramCursor::new(turns, &s).unwrap();
    for _ in 0..3 {
        assert!(!cursor.finished());
        assert_eq!(cursor.next_action(&w), Some(TurnLeft));
    }
    assert!(cursor.finished(), "known at once after the last action");
    // Condition tests count: test, turn, test, turn, test.
    let spin = code("WHILE(frontIsClear, turnLeft)", "karel");
    let w4 = world("#####\n#...#\n#.>.#\n#...#\n#####\n");
    assert_eq!(check(&spin, &w4, &with_events(s.clone(), 4)), [TurnLeft; 2]);
    assert_eq!(check(&spin, &w4, &with_events(s.clone(), 5)), [TurnLeft; 2]);
    // A REPEAT counts one event per iteration and one at its end.
    let rep = code("(REPEAT(R=2, turnLeft); turnRight)", "karel");
    assert_eq!(check(&rep, &w, &with_events(s.clone(), 5)), [TurnLeft; 2]);
    let all = [TurnLeft, TurnLeft, TurnRight];
    assert_eq!(check(&rep, &w, &with_events(s.clone(), 6)), all);
    // Failed actions that are no-ops cost nothing.
    let bump = code(
        "(move; move; move; move; move; turnLeft; turnLeft)",
        "thesis",
    );
    let mut bumps = [Move; 5].to_vec();
    bumps.push(TurnLeft);
    assert_eq!(
        check(&bump, &w, &with_events(Semantics::thesis(), 3)),
        bumps
    );
    assert_eq!(
        check(&bump, &w, &with_events(Semantics::thesis(), 0)),
        [Move]
    );
}

#[test]
fn a_crashing_action_is_returned_and_ends_the_run() {
    let p = code("(move; move; move; turnLeft)", "karel");
    let s = Semantics::karel_for_synthesis();
    assert_eq!(check(&p, &world(ROW), &s), [Move; 3]);
    // 255 markers on a cell end the run under every semantics.
    let full = world(ROW).with_markers(0, 0, 255).unwrap().with_bag(2);
    let p = code("(putMarker; move)", "thesis");
    assert_eq!(check(&p, &full, &Semantics::thesis()), [PutMarker]);
}

/// Random code of the grammar `gi`: one random program per part, each wrapped in a WHILE,
/// a REPEAT or an IF by its `wrap` byte (or not), one after the other (flat code
/// concatenates), so that loops nest and runs are long more often than in random programs
/// alone, most of which are a statement or two.
fn random_code(gi: usize, parts: &[(u64, usize, u8)]) -> Vec<Op> {
    let name = ["thesis", "karel", "karel-for-synthesis"][gi];
    let g = KarelGrammar::by_name(name).unwrap();
    let min = g.grammar().min_depth(g.grammar().start());
    let mut code = Vec::new();
    for &(seed, depth, wrap) in parts {
        let part = random_program(&g, depth.max(min), seed).unwrap().compile();
        let body = part.len() as u32;
        let cond = Cond {
            test: crate::Test::ALL[wrap as usize / 4 % 5],
            negations: wrap / 20 % 2,
        };
        match wrap % 4 {
            0 => {}
            1 => code.push(Op::While { cond, body }),
            2 => code.push(Op::Repeat {
                times: wrap / 4 % 6,
                body,
            }),
            _ => code.push(Op::If { cond, then: body }),
        }
        code.extend(part);
    }
    code
}

fn random_world() -> impl Strategy<Value = World> {
    let params = (1usize..=8, 1usize..=8, 0.0..0.5f64, 0u32..=40).prop_map(
        |(rows, cols, wall_prob, markers)| RandomWorld {
            rows,
            cols,
            wall_prob,
            markers: (0, markers),
        },
    );
    (
        prop_oneof![Just(RandomWorld::default()), params],
        any::<u64>(),
        prop_oneof![Just(0u32), 0u32..=20],
    )
        .prop_map(|(params, seed, bag)| World::random(&params, seed).unwrap().with_bag(bag))
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 400,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn stepping_the_cursor_is_running_the_program(
        gi in 0..3usize,
        parts in proptest::collection::vec((any::<u64>(), 1usize..=12, any::<u8>()), 1..=5),
        start in random_world(),
        max in 0u64..300,
    ) {
        let code = random_code(gi, &parts);
        for semantics in [
            Semantics::thesis(),
            Semantics::karel_for_synthesis(),
            with_events(Semantics::thesis(), max),
            with_events(Semantics::karel_for_synthesis(), max),
            Semantics::leaps(),
            with_api_calls(Semantics::leaps(), max),
            with_api_calls(Semantics::karel_for_synthesis(), max),
            with_events(Semantics::leaps(), max),
        ] {
            check(&code, &start, &semantics);
        }
    }
}
