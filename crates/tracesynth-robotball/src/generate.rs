//! The grid dataset generator, seeded and deterministic: the thesis' Karel generator (Section
//! 6.1.2) carried over to the robot-and-ball grid.
//!
//! For each target depth, attempts are numbered 0, 1, 2, ...; attempt `k` draws, from its own
//! seeded stream, a program of exactly that depth ([depth](tracesynth_grammar#depth) as the
//! thesis counts it: a leaf has depth 1), uniformly among the grid programs with that depth and
//! at most `max_size` nodes
//! ([`ProgramCounts`]), and `worlds` random start states (plus `held_out` more): a side drawn
//! uniformly from `sizes`, the robot on a uniform cell, the ball lying on a uniform cell (it
//! may share the robot's). It runs the program on them with traces and accepts it when
//!
//! - **it changes every world**: on every shown world the final state differs from the start;
//! - **short traces**: no shown world's trace has more than `max_actions` changes (a loop
//!   spinning to its cap makes a long, uninformative demonstration);
//! - **carry** (when asked): on at least one shown world the robot grabs the ball, moves
//!   while holding it, then drops it, and the ball ends away from where it started;
//! - its printed text differs from every program accepted before at that depth.
//!
//! The grid grammar passes through `Start`, `Sequence` and `Operation` before any primitive,
//! so programs are large in nodes: `moveRight` alone has 4 nodes and depth 4, each further
//! operation of a sequence adds 3 nodes and 1 to the depth, and `(grab; moveRight; drop)` has
//! 10 nodes and depth 6.
//!
//! Attempts run in parallel batches but are accepted in attempt order, so the dataset depends
//! only on the parameters, never on the thread count.

use crate::dataset::{grid_domain, GridDataset, GridHeldOut, GridProblem};
use crate::error::RobotBallError;
use crate::generator::GridGenerator;
use crate::{execute, Execution, GridState};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::collections::HashSet;
use tracesynth_engine::{Domain, Example};
use tracesynth_grammar::{check_depths, check_range, stream_seed, Program, ProgramCounts};
use tracesynth_harness::{enough_programs, GenerationProgress, Tally};

/// Attempts run together before accepting in order.
const BATCH: u64 = 1024;

/// The largest `max_size` the grid generator takes (64 nodes): counting the programs up to it
/// stays quick, and no program deeper than its size exists, so depths are at most 64 too.
pub const MAX_GRID_GENERATED_SIZE: usize = 64;

/// The most problems per depth the grid generator takes (10,000).
pub const MAX_GRID_PER_DEPTH: usize = 10_000;

/// The most shown worlds, and the most held-out worlds, per grid problem (100).
pub const MAX_GRID_WORLDS: usize = 100;

/// Generates the dataset `params` describe, reporting to `progress` after every batch of
/// attempts (on the calling thread; the dataset does not depend on it).
pub fn generate_grid_with_progress(
    params: &GridGenerator,
    progress: &dyn Fn(GenerationProgress),
) -> Result<GridDataset, RobotBallError> {
    check(params)?;
    let grammar = grid_domain().grammar();
    let max_depth = params.depths.iter().copied().max().unwrap_or(0);
    let counts = ProgramCounts::new(grammar, max_depth, params.max_size);
    let mut problems = Vec::new();
    let mut tally = Tally::new(params.per_depth * params.depths.len(), progress);
    for &depth in &params.depths {
        let programs = counts.exact(grammar.start(), depth);
        enough_programs("grid", programs, depth, params.max_size, params.per_depth)
            .map_err(RobotBallError::invalid)?;
        let attempt = |k| attempt(params, &counts, depth, k);
        let found = accept_in_order(params, depth, attempt, &mut tally)?;
        for (i, accepted) in found.into_iter().enumerate() {
            let Accepted {
                program,
                examples,
                held_out,
            } = accepted;
            let id = format!("d{depth}-{i:03}");
            problems.push(GridProblem {
                id,
                setting: (),
                program,
                depth,
                examples,
                held_out,
            });
        }
    }
    Ok(GridDataset::generated(params.clone(), problems))
}

/// Generates the dataset `params` describe ([`generate_grid_with_progress`] with no display).
pub fn generate_grid(params: &GridGenerator) -> Result<GridDataset, RobotBallError> {
    generate_grid_with_progress(params, &|_| {})
}

/// Checks every parameter against its range before any attempt, so that a bad one is named
/// at once rather than after `max_attempts` attempts that cannot succeed.
fn check(params: &GridGenerator) -> Result<(), RobotBallError> {
    let (lo, hi) = params.sizes;
    if lo == 0 || lo > hi {
        return Err(RobotBallError::invalid(format!(
            "sizes must satisfy 1 <= min <= max, got ({lo}, {hi})"
        )));
    }
    let counts = || {
        check_range("max_size", params.max_size, 1, MAX_GRID_GENERATED_SIZE)?;
        check_depths(&params.depths, params.max_size)?;
        check_range("per_depth", params.per_depth, 1, MAX_GRID_PER_DEPTH)?;
        check_range("worlds", params.worlds, 1, MAX_GRID_WORLDS)?;
        check_range("held_out", params.held_out, 0, MAX_GRID_WORLDS)?;
        check_range("max_actions", params.max_actions, 1, usize::MAX)
    };
    counts().map_err(RobotBallError::invalid)?;
    if params.max_attempts == 0 {
        return Err(RobotBallError::invalid("max_attempts must be at least 1"));
    }
    Ok(())
}

/// The first `per_depth` accepted attempts with distinct texts, in attempt order, whatever
/// order the parallel batches finish in.
fn accept_in_order(
    params: &GridGenerator,
    depth: usize,
    attempt: impl Fn(u64) -> Option<Accepted> + Sync,
    tally: &mut Tally,
) -> Result<Vec<Accepted>, RobotBallError> {
    let mut seen = HashSet::new();
    let mut found = Vec::new();
    let mut next = 0;
    while found.len() < params.per_depth {
        if next >= params.max_attempts {
            return Err(RobotBallError::invalid(format!(
                "only {} of {} problems of depth {depth} in {} attempts; relax the filters or raise max_attempts",
                found.len(),
                params.per_depth,
                params.max_attempts
            )));
        }
        let end = (next + BATCH).min(params.max_attempts);
        let batch: Vec<Option<Accepted>> = (next..end).into_par_iter().map(&attempt).collect();
        next = end;
        for accepted in batch.into_iter().flatten() {
            let text = grid_domain().print(&accepted.program);
            if found.len() < params.per_depth && seen.insert(text) {
                found.push(accepted);
            }
        }
        tally.drawing(found.len(), next);
    }
    tally.drawn(found.len(), next);
    Ok(found)
}

/// A program that passed the filters, with its demonstrations.
struct Accepted {
    program: Program,
    examples: Vec<Example<GridState>>,
    held_out: Vec<GridHeldOut>,
}

/// A random start: a side from `sizes`, the robot and the ball on uniform cells.
fn random_start(sizes: (u8, u8), rng: &mut ChaCha8Rng) -> GridState {
    let size = rng.random_range(sizes.0..=sizes.1);
    let mut cell = || (rng.random_range(0..size), rng.random_range(0..size));
    GridState {
        robot: cell(),
        ball: cell(),
        holds: false,
        size,
    }
}

fn attempt(
    params: &GridGenerator,
    counts: &ProgramCounts,
    depth: usize,
    k: u64,
) -> Option<Accepted> {
    let domain = grid_domain();
    let mut rng = ChaCha8Rng::seed_from_u64(stream_seed(params.seed, depth, k));
    let program = counts.sample(&mut rng, domain.grammar().start(), depth)?;
    let inputs: Vec<GridState> = (0..params.worlds)
        .map(|_| random_start(params.sizes, &mut rng))
        .collect();
    let held: Vec<GridState> = (0..params.held_out)
        .map(|_| random_start(params.sizes, &mut rng))
        .collect();
    let mut examples = Vec::with_capacity(inputs.len());
    for input in inputs {
        let Execution { trace, finished } = execute(domain, &program, &input);
        let output = *trace.last().expect("a trace holds its start");
        if !finished || output == input || trace.len() > params.max_actions + 1 {
            return None;
        }
        examples.push(Example {
            input,
            trace,
            output,
        });
    }
    if params.carry && !examples.iter().any(|e| carries(&e.trace)) {
        return None;
    }
    let mut held_out = Vec::with_capacity(held.len());
    for input in held {
        let run = execute(domain, &program, &input);
        if !run.finished {
            return None;
        }
        let output = *run.trace.last().expect("a start");
        held_out.push(GridHeldOut { input, output });
    }
    Some(Accepted {
        program,
        examples,
        held_out,
    })
}

/// The carry filter on one trace: the robot grabs the ball, moves at least once while
/// holding it, later drops it, and at the end the ball lies away from its start.
pub fn carries(trace: &[GridState]) -> bool {
    let (Some(first), Some(last)) = (trace.first(), trace.last()) else {
        return false;
    };
    let grab = trace.windows(2).position(|w| !w[0].holds && w[1].holds);
    let Some(grab) = grab else { return false };
    let after = &trace[grab + 1..];
    let moved = after
        .windows(2)
        .position(|w| w[0].holds && w[1].holds && w[0].robot != w[1].robot);
    let dropped = moved.and_then(|m| {
        after[m + 1..]
            .windows(2)
            .position(|w| w[0].holds && !w[1].holds)
    });
    dropped.is_some() && !last.holds && last.ball != first.ball
}

#[cfg(test)]
mod tests {
    use super::*;
    use tracesynth_harness::fixtures::assert_generation_sound;

    fn trace(program: &str, start: GridState) -> Vec<GridState> {
        let d = grid_domain();
        crate::run(d, &d.parse_tree(program).unwrap(), &start)
    }

    fn at(robot: (u8, u8), ball: (u8, u8)) -> GridState {
        GridState {
            robot,
            ball,
            holds: false,
            size: 4,
        }
    }

    #[test]
    fn carrying_needs_a_grab_a_carrying_move_and_a_drop_elsewhere() {
        let on = at((1, 1), (1, 1));
        assert!(carries(&trace("(grab; moveRight; drop)", on)));
        assert!(carries(&trace(
            "(grab; moveDown; moveRight; drop; moveUp)",
            on
        )));
        assert!(!carries(&trace("(grab; drop)", on)), "no move");
        assert!(!carries(&trace("(grab; moveRight)", on)), "never dropped");
        assert!(
            !carries(&trace("(moveRight; grab; moveLeft; drop)", on)),
            "nothing to grab at (2, 1)"
        );
        assert!(
            !carries(&trace("(grab; moveRight; drop; grab)", on)),
            "held again at the end"
        );
        assert!(
            !carries(&trace("(grab; moveRight; moveLeft; drop)", on)),
            "put back where it was"
        );
        let wall = at((3, 1), (3, 1));
        assert!(
            !carries(&trace("(grab; moveRight; drop)", wall)),
            "a move into the wall carries nothing"
        );
    }

    #[test]
    fn program_sizes_and_depths_are_as_the_docs_say() {
        let d = grid_domain();
        for (text, size, depth) in [
            // Start > Sequence > Operation > moveRight.
            ("moveRight", 4, 4),
            // Each further operation adds a Sequence, an Operation and a primitive.
            ("(grab; moveRight; drop)", 10, 6),
            // The loop body sits below Operation > WHILE > Sequence > Operation.
            ("(grab; WHILE(notAtRight, moveRight); drop)", 14, 8),
        ] {
            let p = d.parse_tree(text).unwrap();
            assert_eq!((p.size(), p.depth()), (size, depth), "{text}");
        }
    }

    #[test]
    fn generation_is_deterministic_filtered_and_thread_independent() {
        let params = GridGenerator {
            depths: vec![7, 8],
            per_depth: 4,
            seed: 5,
            ..GridGenerator::default()
        };
        let draw = |progress: &dyn Fn(_)| generate_grid_with_progress(&params, progress).unwrap();
        let a = assert_generation_sound(draw, (8, 5), params.max_size);
        let d = grid_domain();
        for p in &a.problems {
            assert!(p.examples.iter().any(|e| carries(&e.trace)));
            for e in &p.examples {
                assert!((4..=8).contains(&e.input.size) && !e.input.holds);
                assert_ne!(e.input, e.output, "every world changes");
                assert!(e.trace.len() <= params.max_actions + 1);
                assert_eq!(crate::run(d, &p.program, &e.input), e.trace);
            }
        }
        let other = generate_grid(&GridGenerator { seed: 6, ..params }).unwrap();
        assert_ne!(other.problems[0].program, a.problems[0].program);
    }

    #[test]
    fn impossible_parameters_are_clear_errors() {
        let e = |p: GridGenerator| generate_grid(&p).unwrap_err().to_string();
        let base = GridGenerator {
            per_depth: 1,
            ..GridGenerator::default()
        };
        assert!(e(GridGenerator {
            sizes: (5, 4),
            ..base.clone()
        })
        .contains("1 <= min <= max"));
        assert!(e(GridGenerator {
            depths: vec![2],
            ..base.clone()
        })
        .contains("has no program of depth 2 with at most 18 nodes, fewer than per_depth (1)"));
        assert_eq!(
            e(GridGenerator {
                worlds: 0,
                ..base.clone()
            }),
            "worlds must be from 1 to 100, got 0"
        );
        assert_eq!(
            e(GridGenerator {
                depths: vec![19],
                ..base.clone()
            }),
            "depths[0] must be from 1 to 18, got 19"
        );
        assert_eq!(
            e(GridGenerator {
                depths: vec![7, 7],
                ..base.clone()
            }),
            "depth 7 is given twice"
        );
        assert_eq!(
            e(GridGenerator {
                max_size: 1000,
                ..base.clone()
            }),
            "max_size must be from 1 to 64, got 1000"
        );
        assert_eq!(
            e(GridGenerator {
                per_depth: 0,
                ..base.clone()
            }),
            "per_depth must be from 1 to 10000, got 0"
        );
        assert!(e(GridGenerator {
            max_attempts: 10,
            ..base
        })
        .contains("in 10 attempts"));
    }
}
