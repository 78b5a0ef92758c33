//! The thesis' dataset generator (Section 6.1.2), seeded and deterministic.
//!
//! Each target depth's problems are shared among the action targets, as the thesis built its
//! datasets for several action targets. For each (depth, target) pair, attempts are numbered
//! 0, 1, 2, ...; attempt `k` draws, from its own seeded stream, a program of exactly that depth
//! ([depth](tracesynth_grammar#depth) as the thesis counts it: a leaf has depth 1),
//! uniformly among the programs of the grammar with that depth and at most `max_size` nodes
//! ([`ProgramCounts`]), and `worlds` random worlds (plus `held_out` more). It runs the program
//! on them with traces by the thesis' snapshot rule and accepts it when
//!
//! - it finishes on every world (no crash, no limit), its traces holding at most
//!   [`MAX_TRACE_BYTES`] of snapshots together (so a problem's demonstrations are bounded);
//! - **pick-then-drop** (when asked): on at least one world the hero picks a marker at a cell
//!   A, moves at least once, then drops one at a different cell B, never picks at B afterwards,
//!   and at the end B holds more markers than at the start and A fewer;
//! - **action count**: on at least one world the trace has at least the target's number of
//!   snapshots after the initial state (the thesis: "a specified minimum number of
//!   intermediate states");
//! - its printed text differs from every program accepted before at that depth, for any
//!   target.
//!
//! Few shallow programs carry: at depth 6 and 12 nodes only 15 do (the four-action sequences
//! `(pickMarker; move; putMarker; turnLeft)` and the like). With `fill_without_pick_then_drop`,
//! a pair whose `max_attempts` attempts give fewer than its share of problems takes the rest,
//! in attempt order, from the attempts that passed every filter but the pick-then-drop; the
//! thesis' released set has the same make-up at depth 6 (those 15 first, then programs such
//! as `(turnLeft; IF(noMarkersPresent, turnRight))`).
//!
//! Attempts run in parallel batches but are accepted in attempt order, so the dataset depends
//! only on the parameters, never on the thread count. A batch keeps of each attempt only its
//! text and verdict, and the few attempts taken are run again for their demonstrations, so
//! memory is bounded by the attempts in flight (one per thread, each at most
//! [`MAX_TRACE_BYTES`] of traces and its worlds) and the problems taken.
//!
//! The work is bounded too: besides `max_attempts`, a pair stops after the attempts that draw
//! [`MAX_GENERATION_CELLS`] world cells, each attempt drawing `worlds + held_out` worlds of
//! `rows x cols` cells, so large worlds get fewer attempts.
//!
//! A pair whose filters few programs pass runs all its attempts (at depth 6, the standard
//! set's four pairs take about 80 s of its 90 on two cores), so [`generate_with_progress`] reports the
//! problems found and the attempts made after every batch.

use crate::benchmark::dataset::{BenchmarkProblem, Dataset, HeldOut};
pub use crate::benchmark::generator::{
    Generator, MAX_GENERATED_SIZE, MAX_GENERATION_CELLS, MAX_MARKERS, MAX_PER_DEPTH, MAX_WORLDS,
};
use crate::language::ast::KarelProgram;
use crate::language::error::KarelError;
use crate::language::grammar::KarelGrammar;
use crate::language::interp::{
    execute_code, execute_traced, snapshot_bytes, Outcome, MAX_TRACE_BYTES,
};
use crate::language::semantics::Semantics;
use crate::language::world::World;
use crate::KarelDomain;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::collections::HashSet;
use tracesynth_engine::Example;
use tracesynth_grammar::{check_depths, check_range, stream_seed, ProgramCounts};
use tracesynth_harness::{enough_programs, GenerationProgress, Tally};

/// Attempts run together before accepting in order.
const BATCH: u64 = 1024;

/// What every attempt shares: the parameters, the grammar, the semantics and the counts.
struct Context<'a> {
    params: &'a Generator,
    grammar: &'a KarelGrammar,
    semantics: &'a Semantics,
    counts: ProgramCounts<'a>,
}

/// Generates the dataset `params` describe.
pub fn generate(params: &Generator) -> Result<Dataset, KarelError> {
    generate_with_progress(params, &|_| {})
}

/// Generates the dataset `params` describe, reporting to `progress` after every batch of
/// attempts (on the calling thread; the dataset does not depend on it).
pub fn generate_with_progress(
    params: &Generator,
    progress: &dyn Fn(GenerationProgress),
) -> Result<Dataset, KarelError> {
    let grammar = KarelGrammar::by_name(&params.grammar)?;
    let semantics = Semantics::by_name(&params.semantics)?;
    check(params)?;
    let max_depth = params.depths.iter().copied().max().unwrap_or(0);
    let counts = ProgramCounts::new(grammar.grammar(), max_depth, params.max_size);
    let ctx = Context {
        params,
        grammar: &grammar,
        semantics: &semantics,
        counts,
    };
    let mut problems = Vec::new();
    let mut tally = Tally::new(params.per_depth * params.depths.len(), progress);
    for &depth in &params.depths {
        let programs = ctx.counts.exact(grammar.grammar().start(), depth);
        enough_programs(
            grammar.name(),
            programs,
            depth,
            params.max_size,
            params.per_depth,
        )
        .map_err(KarelError::invalid)?;
        let found = at_depth(&ctx, depth, &mut tally)?;
        problems.extend(
            found
                .into_iter()
                .enumerate()
                .map(|(i, a)| BenchmarkProblem {
                    id: format!("d{depth}-{i:03}"),
                    setting: KarelDomain {
                        grammar: grammar.clone(),
                        semantics: semantics.clone(),
                    },
                    program: a.program,
                    depth,
                    examples: a.examples,
                    held_out: a.held_out,
                }),
        );
    }
    Ok(Dataset::generated(params.clone(), problems))
}

/// Checks every parameter against its range before any attempt, so that a bad one is named
/// at once rather than after `max_attempts` attempts that cannot succeed.
fn check(params: &Generator) -> Result<(), KarelError> {
    let counts = || {
        check_range("max_size", params.max_size, 1, MAX_GENERATED_SIZE)?;
        check_depths(&params.depths, params.max_size)?;
        check_range("per_depth", params.per_depth, 1, MAX_PER_DEPTH)?;
        check_range("worlds", params.worlds, 1, MAX_WORLDS)?;
        check_range("held_out", params.held_out, 0, MAX_WORLDS)
    };
    counts().map_err(KarelError::invalid)?;
    if params.actions.is_empty() {
        return Err(KarelError::invalid("give at least one action target"));
    }
    if params.max_attempts == 0 {
        return Err(KarelError::invalid("max_attempts must be at least 1"));
    }
    let (lo, hi) = params.world.markers;
    if lo > hi || hi > MAX_MARKERS {
        return Err(KarelError::invalid(format!(
            "markers must be a range (min, max) with min <= max <= {MAX_MARKERS}, got ({lo}, {hi})"
        )));
    }
    // The rest of the world's parameters (size, wall probability) as `World::random` checks them.
    World::random(&params.world, params.seed).map(|_| ())
}

/// How many of a depth's `per_depth` problems each action target gets: as even as possible,
/// the first targets taking the remainder.
fn shares(per_depth: usize, targets: usize) -> impl Iterator<Item = usize> {
    (0..targets).map(move |i| per_depth / targets + usize::from(i < per_depth % targets))
}

/// The problems of one depth, target after target, with distinct texts across targets.
fn at_depth(ctx: &Context, depth: usize, tally: &mut Tally) -> Result<Vec<Accepted>, KarelError> {
    let params = ctx.params;
    let mut seen = HashSet::new();
    let mut found = Vec::new();
    let targets = params.actions.iter();
    for (&target, share) in targets.zip(shares(params.per_depth, params.actions.len())) {
        found.extend(for_target(ctx, depth, (target, share), &mut seen, tally)?);
    }
    Ok(found)
}

/// `share` problems of `depth` for action `target` whose texts are not in `seen` (which
/// takes theirs): those that pass every filter, in attempt order; if `max_attempts` give too
/// few and `fill_without_pick_then_drop` is set, then those that pass every filter but the
/// pick-then-drop, in attempt order.
fn for_target(
    ctx: &Context,
    depth: usize,
    (target, share): (usize, usize),
    seen: &mut HashSet<String>,
    tally: &mut Tally,
) -> Result<Vec<Accepted>, KarelError> {
    let params = ctx.params;
    // Each pair has its own streams, so a target's problems do not depend on the others.
    let seed = stream_seed(params.seed, depth, target as u64);
    let attempt = |k: u64| attempt(ctx, depth, target, stream_seed(seed, depth, k));
    let (mut found, mut spare) = (Vec::new(), Vec::new());
    // `found` takes at most `share` texts that a spare may share, so twice `share` distinct
    // spares leave enough.
    let mut spare_texts = HashSet::new();
    let mut rejected = Rejections::default();
    let attempts = attempt_cap(params);
    let mut next = 0;
    while found.len() < share && next < attempts {
        let end = (next + BATCH).min(attempts);
        let batch: Vec<Result<(String, bool), Rejection>> = (next..end)
            .into_par_iter()
            .map(|k| attempt(k).map(|a| (a.program.to_string(), a.carried)))
            .collect();
        for (k, verdict) in (next..end).zip(batch) {
            let (text, carried) = match verdict {
                Ok(passed) => passed,
                Err(why) => {
                    rejected.count(why);
                    continue;
                }
            };
            if !carried {
                if spare.len() < 2 * share
                    && !seen.contains(&text)
                    && spare_texts.insert(text.clone())
                {
                    spare.push((k, text));
                }
            } else if found.len() < share && seen.insert(text) {
                found.push(k);
            }
        }
        next = end;
        tally.drawing(found.len(), next);
    }
    for (k, text) in spare {
        if found.len() < share && seen.insert(text) {
            found.push(k);
        }
    }
    if found.len() < share {
        return Err(KarelError::invalid(format!(
            "only {} of {share} problems of depth {depth} (action target {target}) in {next} attempts{}{}; {}",
            found.len(),
            rejected.describe(),
            capped(params, attempts),
            if attempts < params.max_attempts {
                "relax the filters or use fewer or smaller worlds"
            } else {
                "relax the filters or raise max_attempts"
            }
        )));
    }
    tally.drawn(found.len(), next);
    // Attempts are deterministic: one that passed passes again, with the same demonstrations.
    Ok(found
        .into_iter()
        .map(|k| attempt(k).unwrap_or_else(|_| unreachable!("attempt {k} passed once")))
        .collect())
}

/// The attempts a pair may make: `max_attempts`, or fewer when they would draw more than
/// [`MAX_GENERATION_CELLS`] world cells.
fn attempt_cap(params: &Generator) -> u64 {
    let cells =
        (params.worlds + params.held_out) as u64 * (params.world.rows * params.world.cols) as u64;
    params.max_attempts.min(MAX_GENERATION_CELLS / cells.max(1))
}

/// How the attempt count of a failed pair came to be below `max_attempts`, or nothing.
fn capped(params: &Generator, attempts: u64) -> String {
    if attempts >= params.max_attempts {
        return String::new();
    }
    format!(
        " (max_attempts cut to the attempts whose {} worlds of {}x{} draw at most 2^30 world cells, MAX_GENERATION_CELLS)",
        params.worlds + params.held_out,
        params.world.rows,
        params.world.cols
    )
}

/// Why an attempt gave no problem, as far as a failed generation reports it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Rejection {
    /// Its demonstrations' traces needed more than [`MAX_TRACE_BYTES`].
    TraceLimit,
    /// A run reached the semantics' budget.
    Budget,
    /// Anything else: no program or world drawn, a crash, a filter.
    Other,
}

/// The rejections a failed generation names: those by a bound.
#[derive(Default)]
struct Rejections {
    trace_limit: u64,
    budget: u64,
}

impl Rejections {
    fn count(&mut self, why: Rejection) {
        match why {
            Rejection::TraceLimit => self.trace_limit += 1,
            Rejection::Budget => self.budget += 1,
            Rejection::Other => {}
        }
    }

    /// `" (n ended at the trace limit ..., m ended at the semantics' budget)"`, or nothing.
    fn describe(&self) -> String {
        let mut parts = Vec::new();
        if self.trace_limit > 0 {
            parts.push(format!(
                "{} ended at the trace limit of {MAX_TRACE_BYTES} bytes of snapshots per problem (MAX_TRACE_BYTES)",
                self.trace_limit
            ));
        }
        if self.budget > 0 {
            parts.push(format!("{} ended at the semantics' budget", self.budget));
        }
        if parts.is_empty() {
            return String::new();
        }
        format!(" ({})", parts.join(", "))
    }
}

/// An attempt's rejection when a run ended with `outcome`, or `Ok` when it finished.
fn finished(outcome: Outcome) -> Result<(), Rejection> {
    match outcome {
        Outcome::Finished => Ok(()),
        Outcome::TraceLimit => Err(Rejection::TraceLimit),
        Outcome::Limit(_) => Err(Rejection::Budget),
        Outcome::Crashed(_) => Err(Rejection::Other),
    }
}

/// A program that passed the filters, with its demonstrations.
struct Accepted {
    program: KarelProgram,
    examples: Vec<Example<World>>,
    held_out: Vec<HeldOut>,
    /// Whether it passed the pick-then-drop filter (always, when that filter is off).
    carried: bool,
}

fn attempt(ctx: &Context, depth: usize, target: usize, seed: u64) -> Result<Accepted, Rejection> {
    let (params, semantics) = (ctx.params, ctx.semantics);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let tree = ctx
        .counts
        .sample(&mut rng, ctx.grammar.grammar().start(), depth)
        .ok_or(Rejection::Other)?;
    let program = ctx.grammar.from_tree(&tree).map_err(|_| Rejection::Other)?;
    let mut world = || {
        World::random(&params.world, rng.random::<u64>())
            .map(|w| w.with_bag(params.bag))
            .map_err(|_| Rejection::Other)
    };
    let inputs: Vec<World> = (0..params.worlds)
        .map(|_| world())
        .collect::<Result<_, _>>()?;
    let held: Vec<World> = (0..params.held_out)
        .map(|_| world())
        .collect::<Result<_, _>>()?;
    let code = program.compile();
    let mut room = MAX_TRACE_BYTES;
    let mut examples = Vec::with_capacity(inputs.len());
    for input in inputs {
        let run = execute_traced(&code, &input, semantics, room);
        finished(run.outcome)?;
        room -= run.trace.len() * snapshot_bytes(&input);
        examples.push(run.into_example(input));
    }
    // A trace holds the initial state and then one snapshot per action that changed it.
    let counted = examples.iter().any(|e| e.trace.len() > target);
    let carried = !params.pick_then_drop || examples.iter().any(|e| pick_then_drop(&e.trace));
    if !counted || !(carried || params.fill_without_pick_then_drop) {
        return Err(Rejection::Other);
    }
    let mut held_out = Vec::with_capacity(held.len());
    for input in held {
        let run = execute_code(&code, &input, semantics, false);
        finished(run.outcome)?;
        held_out.push(HeldOut {
            input,
            output: run.final_world,
        });
    }
    Ok(Accepted {
        program,
        examples,
        held_out,
        carried,
    })
}

/// What one step of a trace did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Step {
    Pick(usize),
    Drop(usize),
    Move,
    Turn,
}

fn steps(trace: &[World]) -> Vec<Step> {
    trace
        .windows(2)
        .map(|w| {
            let (before, after) = (&w[0], &w[1]);
            let cell = before.hero_index();
            if before.hero() != after.hero() {
                Step::Move
            } else if after.markers()[cell] < before.markers()[cell] {
                Step::Pick(cell)
            } else if after.markers()[cell] > before.markers()[cell] {
                Step::Drop(cell)
            } else {
                Step::Turn
            }
        })
        .collect()
}

/// The thesis' pick-then-drop filter on one trace: the hero picks a marker at a cell A,
/// moves at least once, then drops one at a different cell B, never picks at B afterwards, and
/// at the end B holds more markers than at the start and A fewer.
pub fn pick_then_drop(trace: &[World]) -> bool {
    let (Some(first), Some(last)) = (trace.first(), trace.last()) else {
        return false;
    };
    let steps = steps(trace);
    steps.iter().enumerate().any(|(i, s)| {
        let Step::Pick(a) = *s else { return false };
        let Some(moved) = steps[i + 1..].iter().position(|s| *s == Step::Move) else {
            return false;
        };
        steps[i + 1 + moved..].iter().enumerate().any(|(j, s)| {
            let Step::Drop(b) = *s else { return false };
            let later = &steps[i + 1 + moved + j + 1..];
            b != a
                && !later.contains(&Step::Pick(b))
                && last.markers()[b] > first.markers()[b]
                && last.markers()[a] < first.markers()[a]
        })
    })
}

#[cfg(test)]
mod tests;
