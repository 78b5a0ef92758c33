//! Candidates per second of the synthesis engine on a Karel problem: 5 worlds of 8x8 (6x6
//! interior), the thesis grammar and semantics, one core.
//!
//! The problem's reference program lies beyond the budget, so every run enumerates and
//! evaluates exactly `BUDGET` candidates; criterion's throughput is candidates/s.
//! `baseline` is uniform costs without Probe; `probe+traces+depth` adds trace fit for every
//! candidate and Probe's bank resets.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use std::time::Duration;
use tracesynth_engine::{run_config, Config, Example, Limits, MatchMode, Problem, Schedule};
use tracesynth_karel::{execute, parse, KarelDomain, KarelGrammar, RandomWorld, Semantics, World};

const BUDGET: u64 = 20_000;

fn problem(domain: &KarelDomain) -> Problem<World> {
    let reference = parse(
        "REPEAT(R=4, (putMarker; (move; (turnLeft; (move; pickMarker)))))",
        &domain.grammar,
    )
    .expect("a thesis program");
    let examples = (0..5)
        .map(|seed| {
            let input = World::random(&RandomWorld::default(), seed)
                .expect("default worlds")
                .with_bag(3);
            let run = execute(&reference, &input, &domain.semantics, true);
            Example {
                input,
                trace: run.trace,
                output: run.final_world,
            }
        })
        .collect();
    Problem::new(examples, MatchMode::Exact)
}

fn candidates(c: &mut Criterion) {
    let domain = KarelDomain {
        grammar: KarelGrammar::by_name("thesis").expect("the thesis grammar"),
        semantics: Semantics::thesis(),
    };
    let problem = problem(&domain);
    let limits = Limits {
        budget: BUDGET,
        ..Limits::default()
    };
    let mut group = c.benchmark_group("search");
    group.throughput(Throughput::Elements(BUDGET));
    for name in ["baseline", "probe+traces+depth"] {
        let mut config = Config::named(name).expect("a named configuration");
        if let Some(probe) = config.probe.as_mut() {
            probe.schedule = Schedule::KeepSearching;
        }
        let run = run_config(&domain, &problem, &config, None, &limits).expect("prior-free");
        assert_eq!(run.enumerated, BUDGET, "{name} must spend the whole budget");
        group.bench_function(name, |b| {
            b.iter(|| black_box(run_config(&domain, &problem, &config, None, &limits)))
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    targets = candidates
}
criterion_main!(benches);
