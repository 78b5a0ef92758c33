//! The thesis' dataset generator (Section 6.1.2), seeded and deterministic.
//!
//! For each target depth, attempts are numbered 0, 1, 2, ...; attempt `k` draws, from its own
//! seeded stream, a program of exactly that depth (its deepest node at that depth from the
//! root), uniformly among the programs of the grammar with that depth and at most `max_size`
//! nodes ([`ProgramCounts`]), and `worlds` random worlds (plus `held_out` more). It runs the program on them with traces by the
//! thesis' snapshot rule and accepts it when
//!
//! - it finishes on every world (no crash, no limit);
//! - **pick-then-drop** (when asked): on at least one world the hero picks a marker at a cell
//!   A, moves at least once, then drops one at a different cell B, never picks at B afterwards,
//!   and at the end B holds more markers than at the start and A fewer;
//! - **action count**: on at least one world the trace has exactly `actions` snapshots after
//!   the initial state;
//! - its printed text differs from every program accepted before at that depth.
//!
//! Attempts run in parallel batches but are accepted in attempt order, so the dataset depends
//! only on the parameters, never on the thread count.

use crate::ast::KarelProgram;
use crate::dataset::{BenchmarkProblem, Dataset, HeldOut};
use crate::error::KarelError;
use crate::grammar::KarelGrammar;
use crate::interp::{execute, Outcome};
use crate::semantics::Semantics;
use crate::world::{RandomWorld, World};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use tracesynth_engine::Example;
use tracesynth_grammar::{stream_seed, ProgramCounts};

/// The generator's parameters; every one is a flag of `tracesynth dataset generate`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Generator {
    /// The grammar programs are drawn from.
    pub grammar: String,
    /// The semantics traces are made under.
    pub semantics: String,
    /// Target depths (of the deepest node, the root at 0).
    pub depths: Vec<usize>,
    /// Problems per depth.
    pub per_depth: usize,
    /// Worlds shown to the synthesizer per problem.
    pub worlds: usize,
    /// Held-out worlds per problem.
    pub held_out: usize,
    /// The random worlds.
    pub world: RandomWorld,
    /// Markers in the hero's bag at the start.
    pub bag: u32,
    /// Snapshots after the initial state that at least one world's trace must have exactly.
    pub actions: usize,
    /// Whether at least one world must show a pick-then-drop.
    pub pick_then_drop: bool,
    /// The most nodes a program may have.
    pub max_size: usize,
    /// The seed of everything random.
    pub seed: u64,
    /// Attempts per depth before giving up.
    pub max_attempts: u64,
}

impl Default for Generator {
    /// The thesis' set: the thesis grammar and semantics, 50 problems at each of depths 6, 7
    /// and 8, 5 worlds of 8x8 with the border (walls with probability 0.1, 1 to 5 markers, an
    /// empty bag), exactly 5 actions and a pick-then-drop on some world, and 5 held-out worlds.
    /// Programs have at most 14 nodes: the thesis' filters pass no depth-8 program of 12 nodes
    /// or fewer (none in 2,000,000 attempts), and 14 is the smallest bound that yields them.
    /// The thesis' search builds at most 12 nodes, so a depth-8 problem is solved by a smaller
    /// program that behaves the same on its worlds, or not at all.
    fn default() -> Self {
        Generator {
            grammar: "thesis".into(),
            semantics: "thesis".into(),
            depths: vec![6, 7, 8],
            per_depth: 50,
            worlds: 5,
            held_out: 5,
            world: RandomWorld::default(),
            bag: 0,
            actions: 5,
            pick_then_drop: true,
            max_size: 14,
            seed: 0,
            max_attempts: 2_000_000,
        }
    }
}

/// Attempts run together before accepting in order.
const BATCH: u64 = 1024;

/// Generates the dataset `params` describe.
pub fn generate(params: &Generator) -> Result<Dataset, KarelError> {
    let grammar = KarelGrammar::by_name(&params.grammar)?;
    let semantics = Semantics::by_name(&params.semantics)?;
    if params.worlds == 0 {
        return Err(KarelError::invalid("a problem needs at least one world"));
    }
    let max_height = params.depths.iter().copied().max().unwrap_or(0) + 1;
    let counts = ProgramCounts::new(grammar.grammar(), max_height, params.max_size);
    let mut problems = Vec::new();
    for &depth in &params.depths {
        if counts.exact(grammar.grammar().start(), depth + 1) == 0.0 {
            return Err(KarelError::invalid(format!(
                "the {} grammar has no program of depth {depth} with at most {} nodes",
                grammar.name(),
                params.max_size
            )));
        }
        let attempt = |k: u64| attempt(params, &grammar, &semantics, &counts, depth, k);
        let mut seen = HashSet::new();
        let mut found = Vec::new();
        let mut next = 0;
        while found.len() < params.per_depth {
            if next >= params.max_attempts {
                return Err(KarelError::invalid(format!(
                    "only {} of {} problems of depth {depth} in {} attempts; relax the filters or raise max_attempts",
                    found.len(),
                    params.per_depth,
                    params.max_attempts
                )));
            }
            let end = (next + BATCH).min(params.max_attempts);
            let batch: Vec<Option<Accepted>> = (next..end).into_par_iter().map(attempt).collect();
            next = end;
            for accepted in batch.into_iter().flatten() {
                if found.len() < params.per_depth && seen.insert(accepted.program.to_string()) {
                    found.push(accepted);
                }
            }
        }
        problems.extend(
            found
                .into_iter()
                .enumerate()
                .map(|(i, a)| BenchmarkProblem {
                    id: format!("d{depth}-{i:03}"),
                    grammar: grammar.clone(),
                    semantics: semantics.clone(),
                    program: a.program,
                    depth,
                    examples: a.examples,
                    held_out: a.held_out,
                }),
        );
    }
    Ok(Dataset {
        generator: Some(params.clone()),
        source: None,
        problems,
    })
}

/// A program that passed the filters, with its demonstrations.
struct Accepted {
    program: KarelProgram,
    examples: Vec<Example<World>>,
    held_out: Vec<HeldOut>,
}

fn attempt(
    params: &Generator,
    grammar: &KarelGrammar,
    semantics: &Semantics,
    counts: &ProgramCounts,
    depth: usize,
    k: u64,
) -> Option<Accepted> {
    let mut rng = ChaCha8Rng::seed_from_u64(stream_seed(params.seed, depth, k));
    let tree = counts.sample(&mut rng, grammar.grammar().start(), depth + 1)?;
    let program = grammar.from_tree(&tree).ok()?;
    let mut world = || {
        World::random(&params.world, rng.random::<u64>())
            .map(|w| w.with_bag(params.bag))
            .ok()
    };
    let inputs: Vec<World> = (0..params.worlds).map(|_| world()).collect::<Option<_>>()?;
    let held: Vec<World> = (0..params.held_out)
        .map(|_| world())
        .collect::<Option<_>>()?;
    let mut examples = Vec::with_capacity(inputs.len());
    for input in inputs {
        let run = execute(&program, &input, semantics, true);
        if run.outcome != Outcome::Finished {
            return None;
        }
        examples.push(Example {
            input,
            trace: run.trace,
            output: run.final_world,
        });
    }
    let counted = examples.iter().any(|e| e.trace.len() == params.actions + 1);
    let carried = !params.pick_then_drop || examples.iter().any(|e| pick_then_drop(&e.trace));
    if !counted || !carried {
        return None;
    }
    let mut held_out = Vec::with_capacity(held.len());
    for input in held {
        let run = execute(&program, &input, semantics, false);
        if run.outcome != Outcome::Finished {
            return None;
        }
        held_out.push(HeldOut {
            input,
            output: run.final_world,
        });
    }
    Some(Accepted {
        program,
        examples,
        held_out,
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
mod tests {
    use super::*;
    use crate::parse;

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
        let params = Generator {
            depths: vec![6, 7],
            per_depth: 3,
            seed: 11,
            ..Generator::default()
        };
        let a = generate(&params).unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let b = pool.install(|| generate(&params).unwrap());
        assert_eq!(a, b);
        assert_eq!(a.problems.len(), 6);
        let grammar = KarelGrammar::by_name("thesis").unwrap();
        let mut texts = HashSet::new();
        for p in &a.problems {
            assert!(
                texts.insert(p.program.to_string()),
                "duplicate {}",
                p.program
            );
            let tree = grammar.to_tree(&p.program).unwrap();
            assert_eq!(tree.depth(), p.depth);
            assert!(tree.size() <= params.max_size);
            assert_eq!((p.examples.len(), p.held_out.len()), (5, 5));
            assert!(p.examples.iter().any(|e| e.trace.len() == 6));
            assert!(p.examples.iter().any(|e| pick_then_drop(&e.trace)));
            for e in &p.examples {
                assert_eq!((e.input.rows(), e.input.cols(), e.input.bag()), (6, 6, 0));
                let run = execute(&p.program, &e.input, &Semantics::thesis(), true);
                assert_eq!((&run.trace, &run.final_world), (&e.trace, &e.output));
            }
            assert_eq!(p.transfer(&p.program), Some(1.0));
        }
        let other = generate(&Generator { seed: 12, ..params }).unwrap();
        assert_ne!(other.problems[0].program, a.problems[0].program);
    }
}
