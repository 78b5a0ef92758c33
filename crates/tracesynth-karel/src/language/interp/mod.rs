//! The interpreter: runs a [`KarelProgram`] on a [`World`] under a [`Semantics`].
//!
//! [`run_in_place`] is the core: it mutates the world, reports each change of state to an
//! [`Observer`] and allocates nothing (with [`NoTrace`] the observer compiles away), except
//! under a semantics with the WHILE guard ([`Semantics::while_guard`]), whose records of
//! states grow with the run (see the `guard` module).
//! [`execute`] wraps it for callers that want the final world and, optionally, the trace.
//!
//! A trace follows the thesis' rule: the initial state, then a snapshot after each primitive
//! action that changed the state. Failed actions change nothing and leave no snapshot, so
//! consecutive snapshots always differ.
//!
//! A recorded trace is bounded: it holds at most [`MAX_TRACE_BYTES`] of snapshots by default
//! (any bound with [`execute_traced`]), each counted as [`snapshot_bytes`]. A change that
//! finds the trace full ends the run with [`Outcome::TraceLimit`]: the trace then holds the
//! first `max_trace_bytes / snapshot_bytes` states and the final world is the state that did
//! not fit. Without the bound, a run within the thesis' budget of 10,000,000 events could
//! record millions of snapshots (gigabytes on a 32x32 world).
//!
//! ```
//! use tracesynth_karel::{execute, parse, KarelGrammar, Outcome, Semantics, World};
//! let g = KarelGrammar::by_name("thesis").unwrap();
//! let p = parse("WHILE(frontIsClear, move)", &g).unwrap();
//! let w = World::from_ascii("#####\n#>..#\n#####\n").unwrap();
//! let ex = execute(&p, &w, &Semantics::thesis(), true);
//! assert_eq!(ex.outcome, Outcome::Finished);
//! assert_eq!(ex.final_world.hero(), (0, 2));
//! assert_eq!(ex.trace.len(), 3); // start, after the first move, after the second
//! assert_eq!(ex.actions, 2);
//! assert_eq!(ex.condition_checks, 3);
//! ```

mod action;
mod machine;
mod outcome;
mod trace;

pub(crate) use self::action::{perform, Rules};
pub use self::outcome::{Crash, Outcome, RunStats};
pub use self::trace::{snapshot_bytes, NoTrace, Observer, Recorder, MAX_TRACE_BYTES};

use crate::language::ast::KarelProgram;
use crate::language::code::Op;
use crate::language::semantics::{Counting, Semantics};
use crate::language::world::World;
use machine::Run;
use serde::{Deserialize, Serialize};
use std::ops::ControlFlow;
use tracesynth_engine::Example;

/// A finished run: the final world, the trace if one was asked for, and the counts.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Execution {
    /// The world when the run ended.
    pub final_world: World,
    /// The initial world and a snapshot after each change, as many as the trace bound allows
    /// ([`execute_traced`]); empty when tracing was off.
    pub trace: Vec<World>,
    /// How the run ended.
    pub outcome: Outcome,
    /// Primitive actions executed, failed ones included.
    pub actions: u64,
    /// Conditions evaluated.
    pub condition_checks: u64,
}

/// Runs `program` on a copy of `world`; with `trace`, records the thesis' trace, at most
/// [`MAX_TRACE_BYTES`] of it.
pub fn execute(
    program: &KarelProgram,
    world: &World,
    semantics: &Semantics,
    trace: bool,
) -> Execution {
    execute_code(&program.compile(), world, semantics, trace)
}

/// [`execute`] for a program already compiled ([`KarelProgram::compile`]), so that a program
/// run many times is compiled once.
pub fn execute_code(code: &[Op], world: &World, semantics: &Semantics, trace: bool) -> Execution {
    if trace {
        return execute_traced(code, world, semantics, MAX_TRACE_BYTES);
    }
    let mut final_world = world.clone();
    let stats = run_in_place(code, &mut final_world, semantics, &mut NoTrace);
    Execution::new(final_world, Vec::new(), stats)
}

/// [`execute_code`] with the trace recorded up to `max_trace_bytes` of snapshots
/// ([`snapshot_bytes`] each, the initial state included): a run whose trace would need more
/// ends with [`Outcome::TraceLimit`], and one whose initial state does not fit ends before its
/// first step.
pub fn execute_traced(
    code: &[Op],
    world: &World,
    semantics: &Semantics,
    max_trace_bytes: usize,
) -> Execution {
    let mut final_world = world.clone();
    let mut recorder = Recorder::new(world, max_trace_bytes);
    let stats = match recorder.changed(world) {
        ControlFlow::Continue(()) => run_in_place(code, &mut final_world, semantics, &mut recorder),
        ControlFlow::Break(()) => RunStats {
            outcome: Outcome::TraceLimit,
            actions: 0,
            condition_checks: 0,
        },
    };
    Execution::new(final_world, recorder.into_snapshots(), stats)
}

impl Execution {
    /// The run as a demonstration the engine learns from: `input`, the world it started in
    /// (the trace's first state when traced), then the trace and the final world.
    ///
    /// ```
    /// use tracesynth_karel::{execute, parse, KarelGrammar, Semantics, World};
    /// let g = KarelGrammar::by_name("thesis").unwrap();
    /// let input = World::from_ascii("#####\n#>..#\n#####\n").unwrap();
    /// let run = execute(&parse("move", &g).unwrap(), &input, &Semantics::thesis(), true);
    /// let example = run.into_example(input);
    /// assert_eq!(example.trace.len(), 2);
    /// assert_eq!(example.output.hero(), (0, 1));
    /// ```
    pub fn into_example(self, input: World) -> Example<World> {
        Example {
            input,
            trace: self.trace,
            output: self.final_world,
        }
    }

    fn new(final_world: World, trace: Vec<World>, stats: RunStats) -> Execution {
        Execution {
            final_world,
            trace,
            outcome: stats.outcome,
            actions: stats.actions,
            condition_checks: stats.condition_checks,
        }
    }
}

/// Runs the flat `code` of a program ([`KarelProgram::compile`]) on `world` in place,
/// reporting each change to `observer`.
///
/// Allocation-free (all state lives in the world and on the stack) unless the semantics has
/// the WHILE guard.
pub fn run_in_place<O: Observer>(
    code: &[Op],
    world: &mut World,
    semantics: &Semantics,
    observer: &mut O,
) -> RunStats {
    let (counting, max) = semantics
        .budget
        .map_or((None, u64::MAX), |b| (Some(b.counting), b.max));
    let run = Run {
        code,
        semantics,
        events: counting == Some(Counting::Events),
        max,
    };
    match (counting, semantics.while_guard) {
        (Some(Counting::StatementCalls), false) => {
            run.machine::<O, true, false, false>(world, observer)
        }
        (Some(Counting::StatementCalls), true) => {
            run.machine::<O, true, false, true>(world, observer)
        }
        (Some(Counting::ApiCalls), false) => run.machine::<O, false, true, false>(world, observer),
        (Some(Counting::ApiCalls), true) => run.machine::<O, false, true, true>(world, observer),
        (_, false) => run.machine::<O, false, false, false>(world, observer),
        (_, true) => run.machine::<O, false, false, true>(world, observer),
    }
}

#[cfg(test)]
mod tests;
