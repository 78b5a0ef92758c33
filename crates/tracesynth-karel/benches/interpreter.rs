//! Primitive actions per second of the interpreter on 8x8 worlds (6x6 interior).
//!
//! One workload per semantics preset, the contract shared with `scripts/bench_karel.py` (which
//! runs the Python oracles on the same workloads and checks the action totals agree): scanning
//! seeds 0, 1, 2, ..., `random_program(grammar, 10, seed)` on
//! `World::random(&RandomWorld::default(), seed)`, keeping the first 256 pairs that execute at
//! least 8 primitive actions under the preset. Criterion's throughput is the total number of
//! actions of one pass, so it reports actions/s.
//!
//! Benchmarks: `<preset>/no_trace` (`run_in_place` with `NoTrace` on a reused scratch world:
//! no allocation) and `thesis/trace` (`execute` with the full trace of snapshots).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use std::time::Duration;
use tracesynth_karel::{
    execute, random_program, run_in_place, KarelGrammar, KarelProgram, NoTrace, Op, RandomWorld,
    Semantics, World,
};

const PAIRS: usize = 256;
const MIN_ACTIONS: u64 = 8;
const MAX_DEPTH: usize = 10;

struct Workload {
    semantics: Semantics,
    pairs: Vec<(Vec<Op>, KarelProgram, World)>,
    actions: u64,
}

fn workload(preset: &str) -> Workload {
    let grammar = KarelGrammar::by_name(preset).expect("presets name their grammars");
    let semantics = Semantics::by_name(preset).expect("a preset");
    let mut pairs = Vec::with_capacity(PAIRS);
    let mut actions = 0;
    let mut seed = 0;
    while pairs.len() < PAIRS {
        let program = random_program(&grammar, MAX_DEPTH, seed).expect("depth 10 is reachable");
        let world = World::random(&RandomWorld::default(), seed).expect("default parameters");
        let ran = execute(&program, &world, &semantics, false).actions;
        if ran >= MIN_ACTIONS {
            actions += ran;
            pairs.push((program.compile(), program, world));
        }
        seed += 1;
    }
    Workload {
        semantics,
        pairs,
        actions,
    }
}

fn untraced(c: &mut Criterion, preset: &str) {
    let w = workload(preset);
    let mut group = c.benchmark_group(preset);
    group.throughput(Throughput::Elements(w.actions));
    let mut scratch = w.pairs[0].2.clone();
    group.bench_function("no_trace", |b| {
        b.iter(|| {
            for (code, _, world) in &w.pairs {
                scratch.clone_from(world);
                black_box(run_in_place(code, &mut scratch, &w.semantics, &mut NoTrace));
            }
        })
    });
    if preset == "thesis" {
        group.bench_function("trace", |b| {
            b.iter(|| {
                for (_, program, world) in &w.pairs {
                    black_box(execute(program, world, &w.semantics, true));
                }
            })
        });
    }
    group.finish();
}

fn interpreter(c: &mut Criterion) {
    for preset in ["thesis", "karel", "karel-for-synthesis"] {
        untraced(c, preset);
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    targets = interpreter
}
criterion_main!(benches);
