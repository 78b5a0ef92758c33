//! A reference interpreter written from the documented rules, and every invariant of one run
//! checked against it.

use proptest::prelude::*;
use std::sync::mpsc;
use std::time::Duration;
use tracesynth_karel::{
    execute, snapshot_bytes, Action, BagRule, Cond, Counting, Crash, Direction, Execution,
    FailureRule, KarelProgram, NoTrace, Observer, Outcome, Recorder, Semantics, Stmt, Test, World,
    MAX_TRACE_BYTES,
};

/// One primitive action on `w` under `sem`, written from the documented rules with the
/// public `World` API only: the next world, or why the action fails.
pub(crate) fn step(w: &World, action: Action, sem: &Semantics) -> Result<World, Crash> {
    let (r, c) = w.hero();
    let dir = w.direction();
    let here = w.markers_at(r, c);
    let finite = sem.bag == BagRule::Finite;
    match action {
        Action::Move => {
            let (dr, dc) = dir.delta();
            let (nr, nc) = (r as isize + dr, c as isize + dc);
            if w.is_wall(nr, nc) {
                return Err(Crash::MoveIntoWall);
            }
            Ok(w.clone().with_hero(nr as usize, nc as usize, dir).unwrap())
        }
        Action::TurnLeft => Ok(w.clone().with_hero(r, c, dir.left()).unwrap()),
        Action::TurnRight => Ok(w.clone().with_hero(r, c, dir.right()).unwrap()),
        Action::PickMarker => {
            if here == 0 {
                return Err(Crash::PickFromEmptyCell);
            }
            if finite && w.bag() == u32::MAX {
                return Err(Crash::BagFull);
            }
            let picked = w.clone().with_markers(r, c, here - 1).unwrap();
            Ok(if finite {
                picked.with_bag(w.bag() + 1)
            } else {
                picked
            })
        }
        Action::PutMarker => {
            if finite && w.bag() == 0 {
                return Err(Crash::PutWithEmptyBag);
            }
            if here == u8::MAX {
                return Err(Crash::MarkerOverflow);
            }
            if sem.marker_cap.is_some_and(|cap| here >= cap) {
                return Err(Crash::CellFull);
            }
            let put = w.clone().with_markers(r, c, here + 1).unwrap();
            Ok(if finite {
                put.with_bag(w.bag() - 1)
            } else {
                put
            })
        }
    }
}

/// The worlds one successful primitive action can lead to from `w` under `sem`.
pub(crate) fn successors(w: &World, sem: &Semantics) -> Vec<World> {
    Action::ALL
        .iter()
        .filter_map(|&a| step(w, a, sem).ok())
        .collect()
}

/// A reference interpreter without budgets: the semantics' failure rule, bag, marker cap and
/// WHILE cap, nothing else. It stops with `Err(None)` when `fuel` (actions plus condition
/// checks) runs out.
pub(crate) struct Reference<'a> {
    sem: &'a Semantics,
    while_cap: u64,
    fuel: u64,
    world: World,
    trace: Vec<World>,
    actions: u64,
    checks: u64,
}

pub(crate) type RefStep = Result<(), Option<Crash>>;

impl Reference<'_> {
    fn burn(&mut self) -> RefStep {
        if self.fuel == 0 {
            return Err(None);
        }
        self.fuel -= 1;
        Ok(())
    }

    fn block(&mut self, block: &[Stmt]) -> RefStep {
        block.iter().try_for_each(|s| self.stmt(s))
    }

    fn holds(&mut self, c: &Cond) -> Result<bool, Option<Crash>> {
        self.burn()?;
        self.checks += 1;
        let w = &self.world;
        let (r, c0) = w.hero();
        let d = w.direction();
        let clear = |d: Direction| {
            let (dr, dc) = d.delta();
            !w.is_wall(r as isize + dr, c0 as isize + dc)
        };
        let value = match c.test {
            Test::FrontIsClear => clear(d),
            Test::LeftIsClear => clear(d.left()),
            Test::RightIsClear => clear(d.right()),
            Test::MarkersPresent => w.markers_at(r, c0) > 0,
            Test::NoMarkersPresent => w.markers_at(r, c0) == 0,
        };
        Ok(value != (c.negations % 2 == 1))
    }

    fn stmt(&mut self, stmt: &Stmt) -> RefStep {
        match stmt {
            Stmt::Action(a) => {
                self.burn()?;
                self.actions += 1;
                match step(&self.world, *a, self.sem) {
                    Ok(next) => {
                        self.world = next;
                        self.trace.push(self.world.clone());
                    }
                    Err(crash)
                        if crash == Crash::MarkerOverflow
                            || self.sem.failures == FailureRule::Crash =>
                    {
                        return Err(Some(crash))
                    }
                    Err(_) => {}
                }
                Ok(())
            }
            Stmt::If(c, b) => {
                if self.holds(c)? {
                    self.block(b)?;
                }
                Ok(())
            }
            Stmt::IfElse(c, t, e) => {
                if self.holds(c)? {
                    self.block(t)
                } else {
                    self.block(e)
                }
            }
            Stmt::While(c, b) => {
                let mut iterations = 0;
                while iterations < self.while_cap && self.holds(c)? {
                    self.block(b)?;
                    iterations += 1;
                }
                Ok(())
            }
            Stmt::Repeat(n, b) => (0..*n).try_for_each(|_| self.block(b)),
        }
    }
}

/// Checks `ex`, a run of `p` on `w` under `sem`, against the reference interpreter: a run
/// that did not hit its budget is exactly the reference run; a run that did is a prefix of it.
pub(crate) fn check_against_reference(
    p: &KarelProgram,
    w: &World,
    sem: &Semantics,
    ex: &Execution,
) -> Result<(), TestCaseError> {
    let mut reference = Reference {
        sem,
        while_cap: sem.while_iterations(w.rows(), w.cols()).unwrap_or(u64::MAX),
        fuel: ex.actions + ex.condition_checks + 16,
        world: w.clone(),
        trace: vec![w.clone()],
        actions: 0,
        checks: 0,
    };
    let result = reference.block(&p.body);
    let context = || format!("{} under {} on\n{}", p, sem.name, w.to_ascii());
    match ex.outcome {
        Outcome::Limit(_) | Outcome::TraceLimit => {
            prop_assert!(
                reference.trace.starts_with(&ex.trace),
                "the budgeted trace is not a prefix of the reference trace: {}",
                context()
            );
            prop_assert!(
                ex.actions <= reference.actions && ex.condition_checks <= reference.checks
            );
        }
        Outcome::Finished | Outcome::Crashed(_) => {
            let outcome = match result {
                Ok(()) => Outcome::Finished,
                Err(Some(crash)) => Outcome::Crashed(crash),
                Err(None) => {
                    return Err(TestCaseError::fail(format!(
                        "the reference needs more steps than the run took: {}",
                        context()
                    )))
                }
            };
            prop_assert_eq!(ex.outcome, outcome, "{}", context());
            prop_assert_eq!(&ex.final_world, &reference.world, "{}", context());
            prop_assert_eq!(
                (ex.actions, ex.condition_checks),
                (reference.actions, reference.checks),
                "{}",
                context()
            );
            prop_assert_eq!(&ex.trace, &reference.trace, "{}", context());
        }
    }
    Ok(())
}

/// `execute(p, w, sem, true)`, or a failure if it does not return within 5 s (a hung run is
/// left spinning on its own thread until the test binary exits).
pub(crate) fn execute_or_hang(
    p: &KarelProgram,
    w: &World,
    sem: &Semantics,
) -> Result<Execution, TestCaseError> {
    let (tx, rx) = mpsc::channel();
    let (p2, w2, sem2) = (p.clone(), w.clone(), sem.clone());
    std::thread::spawn(move || {
        let _ = tx.send(execute(&p2, &w2, &sem2, true));
    });
    rx.recv_timeout(Duration::from_secs(5)).map_err(|_| {
        TestCaseError::fail(format!(
            "execute did not return within 5 s: {p} under {} on\n{}",
            sem.name,
            w.to_ascii()
        ))
    })
}

/// Every invariant of one run of `p` on `w` under `sem`.
pub(crate) fn check_run(p: &KarelProgram, w: &World, sem: &Semantics) -> Result<(), TestCaseError> {
    let ex = execute_or_hang(p, w, sem)?;
    check_against_reference(p, w, sem, &ex)?;
    let trace = &ex.trace;
    let context = || format!("{} under {} on\n{}", p, sem.name, w.to_ascii());

    // Shape of the trace.
    prop_assert_eq!(trace.first(), Some(w), "{}", context());
    prop_assert_eq!(trace.last(), Some(&ex.final_world), "{}", context());
    let changes = trace.len() as u64 - 1;
    prop_assert!(
        changes <= ex.actions,
        "{} snapshots after {} actions: {}",
        changes,
        ex.actions,
        context()
    );
    for (i, pair) in trace.windows(2).enumerate() {
        prop_assert_ne!(
            &pair[0],
            &pair[1],
            "snapshots {} and {} are equal: {}",
            i,
            i + 1,
            context()
        );
        prop_assert!(
            successors(&pair[0], sem).contains(&pair[1]),
            "snapshot {} is not one successful action after snapshot {}:\n{}\n{}\n{}",
            i + 1,
            i,
            pair[0].to_ascii(),
            pair[1].to_ascii(),
            context()
        );
    }

    // What the semantics promise about every state.
    let initial_total = w.total_markers() as u64 + w.bag() as u64;
    for (i, s) in trace.iter().enumerate() {
        prop_assert_eq!((s.rows(), s.cols()), (w.rows(), w.cols()));
        prop_assert_eq!(
            s.walls(),
            w.walls(),
            "walls changed at snapshot {}: {}",
            i,
            context()
        );
        match sem.bag {
            BagRule::Finite => prop_assert_eq!(
                s.total_markers() as u64 + s.bag() as u64,
                initial_total,
                "markers + bag not conserved at snapshot {}: {}",
                i,
                context()
            ),
            BagRule::Unlimited => {
                prop_assert_eq!(s.bag(), w.bag(), "an unlimited bag changed: {}", context())
            }
        }
        if let Some(cap) = sem.marker_cap {
            for (cell, (&now, &before)) in s.markers().iter().zip(w.markers()).enumerate() {
                prop_assert!(
                    now <= cap.max(before),
                    "cell {} holds {} > cap {} at snapshot {}: {}",
                    cell,
                    now,
                    cap,
                    i,
                    context()
                );
            }
        }
    }

    // Outcome and counts.
    let fw = &ex.final_world;
    let (hr, hc) = fw.hero();
    let here = fw.markers_at(hr, hc);
    match ex.outcome {
        Outcome::Finished => {}
        Outcome::TraceLimit => {
            prop_assert_eq!(ex.trace.len(), MAX_TRACE_BYTES / snapshot_bytes(w))
        }
        Outcome::Limit(counting) => {
            prop_assert_eq!(
                sem.budget.map(|b| b.counting),
                Some(counting),
                "{}",
                context()
            )
        }
        Outcome::Crashed(Crash::MarkerOverflow) => prop_assert_eq!(here, u8::MAX, "{}", context()),
        Outcome::Crashed(Crash::RepeatedState) => prop_assert!(sem.while_guard, "{}", context()),
        Outcome::Crashed(crash) => {
            prop_assert_eq!(
                sem.failures,
                FailureRule::Crash,
                "{:?} under no-op failures: {}",
                crash,
                context()
            );
            let (dr, dc) = fw.direction().delta();
            let ok = match crash {
                Crash::MoveIntoWall => fw.is_wall(hr as isize + dr, hc as isize + dc),
                Crash::PickFromEmptyCell => here == 0,
                Crash::PutWithEmptyBag => sem.bag == BagRule::Finite && fw.bag() == 0,
                Crash::CellFull => sem.marker_cap.is_some_and(|cap| here >= cap),
                Crash::BagFull => sem.bag == BagRule::Finite && fw.bag() == u32::MAX,
                Crash::MarkerOverflow | Crash::RepeatedState => unreachable!(),
            };
            prop_assert!(
                ok,
                "{:?} does not match the final world: {}",
                crash,
                context()
            );
        }
    }
    if sem.failures == FailureRule::Crash {
        // No failed action goes unnoticed: every action but a crashing one, or one that found
        // the trace full, left a snapshot.
        let failed = u64::from(matches!(
            ex.outcome,
            Outcome::Crashed(_) | Outcome::TraceLimit
        ));
        prop_assert_eq!(
            changes + failed,
            ex.actions,
            "{:?}: {}",
            ex.outcome,
            context()
        );
    }
    match sem.budget {
        Some(b) if b.counting == Counting::Events => {
            prop_assert!(
                changes <= b.max,
                "{} successful actions, budget {}",
                changes,
                b.max
            )
        }
        Some(b) => prop_assert!(
            ex.actions <= b.max + 1,
            "{} actions, budget {}",
            ex.actions,
            b.max
        ),
        None => {}
    }

    // Untraced runs, run_in_place with either observer, and a second run agree.
    let plain = execute(p, w, sem, false);
    prop_assert!(plain.trace.is_empty());
    let summary = |e: &Execution| {
        (
            e.final_world.clone(),
            e.outcome,
            e.actions,
            e.condition_checks,
        )
    };
    prop_assert_eq!(
        summary(&plain),
        summary(&ex),
        "traced and untraced runs differ: {}",
        context()
    );
    let mut scratch = w.clone();
    let code = p.compile();
    let stats = tracesynth_karel::run_in_place(&code, &mut scratch, sem, &mut NoTrace);
    prop_assert_eq!(&scratch, &ex.final_world);
    prop_assert_eq!(
        (stats.outcome, stats.actions, stats.condition_checks),
        (ex.outcome, ex.actions, ex.condition_checks)
    );
    let mut snapshots = Recorder::new(w, MAX_TRACE_BYTES);
    prop_assert!(snapshots.changed(w).is_continue());
    let mut scratch = w.clone();
    tracesynth_karel::run_in_place(&code, &mut scratch, sem, &mut snapshots);
    prop_assert_eq!(&snapshots.into_snapshots()[..], &trace[..]);
    prop_assert_eq!(
        execute(p, w, sem, true),
        ex,
        "a second run differs: {}",
        context()
    );
    Ok(())
}
