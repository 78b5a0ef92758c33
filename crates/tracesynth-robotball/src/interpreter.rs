//! The interpreter: a compiled program run from a state, every change reported, within the
//! `WHILE` cap and the primitive budget of the crate docs ([`execute`], [`run`]).

use crate::rules::{Arena, Kind};
use crate::{GridDomain, GridState};
use tracesynth_engine::Domain;
use tracesynth_grammar::Program;

/// A `WHILE` may run at most this many times the grid's side iterations; one more fails
/// the run.
pub const WHILE_CAP_PER_SIDE: usize = 4;

/// A run may execute at most this many times the grid's cells primitives (those that change
/// nothing included); one more fails the run. Without it nested loops could run `(4n)^k`
/// primitives.
pub const PRIMITIVES_PER_CELL: usize = 4;

/// A run in progress: the state, the primitives it may still execute, and where it reports
/// changes.
pub(crate) struct Run<'a> {
    pub(crate) state: GridState,
    pub(crate) budget: usize,
    pub(crate) step: &'a mut dyn FnMut(&GridState),
}

impl GridDomain {
    /// Runs `node` of `arena` from `state`, calling `step` after every change.
    /// Runs `node`; `false` when a `WHILE` ran past its cap or the run spent its `budget` of
    /// primitives (the run stops there).
    pub(crate) fn exec(&self, arena: &Arena, node: u32, run: &mut Run<'_>) -> bool {
        let n = &arena.nodes[node as usize];
        match self.kind(n.rule) {
            Kind::Pass => self.exec(arena, n.kids[0], run),
            Kind::Seq => self.exec(arena, n.kids[0], run) && self.exec(arena, n.kids[1], run),
            Kind::Prim(p) => {
                if run.budget == 0 {
                    return false;
                }
                run.budget -= 1;
                let next = p.apply(run.state);
                if next != run.state {
                    run.state = next;
                    (run.step)(&next);
                }
                true
            }
            Kind::If => {
                let branch = if self.test(arena, n.kids[0], &run.state) {
                    n.kids[1]
                } else {
                    n.kids[2]
                };
                self.exec(arena, branch, run)
            }
            Kind::While => {
                let cap = WHILE_CAP_PER_SIDE * usize::from(run.state.size);
                for _ in 0..cap {
                    if !self.test(arena, n.kids[0], &run.state) {
                        return true;
                    }
                    if !self.exec(arena, n.kids[1], run) {
                        return false;
                    }
                }
                !self.test(arena, n.kids[0], &run.state)
            }
            Kind::Cond(_) => true,
        }
    }

    pub(crate) fn test(&self, arena: &Arena, node: u32, state: &GridState) -> bool {
        match self.kind(arena.nodes[node as usize].rule) {
            Kind::Cond(c) => c.holds(state),
            _ => unreachable!("a Condition node"),
        }
    }
}

/// A run of a program: its trace and whether it ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Execution {
    /// The start and every state a primitive changed, up to the end or the failure.
    pub trace: Vec<GridState>,
    /// `false` when a `WHILE` ran past its cap or the run past its primitive budget.
    pub finished: bool,
}

/// Runs `program` from `start` (see the module docs for the semantics).
pub fn execute(domain: &GridDomain, program: &Program, start: &GridState) -> Execution {
    let mut arena = Arena::default();
    let root =
        tracesynth_engine::compile(domain, &mut arena, program).expect("grid programs compile");
    let mut trace = vec![*start];
    let finished = domain.run(&arena, root, start, &mut |s| trace.push(*s));
    Execution { trace, finished }
}

/// The trace of `program` from `start` ([`execute`] without the outcome).
pub fn run(domain: &GridDomain, program: &Program, start: &GridState) -> Vec<GridState> {
    execute(domain, program, start).trace
}
