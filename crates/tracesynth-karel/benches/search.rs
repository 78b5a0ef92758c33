//! Candidates per second of the synthesis engine on a Karel problem: 5 worlds of 8x8 (6x6
//! interior), the thesis grammar and semantics, one core.
//!
//! The problem's reference program lies beyond the budget, so every run enumerates and
//! evaluates `BUDGET` candidates (or fewer, when the thesis' beam runs out of shapes first);
//! criterion's throughput is candidates/s. `baseline` is uniform costs without Probe;
//! `probe+traces+depth` adds trace fit for every candidate and Probe's bank resets (kept
//! searching, so that the whole budget runs); "thesis beam" enumerates with the thesis'
//! shape beam of width 10 instead of exactly, where a candidate is a step as the thesis'
//! driver counts them (a program printed like an earlier one is counted, not run);
//! "equivalence" adds observational equivalence, and "trace signatures" keys the bank by trace
//! signatures instead (a candidate equivalent to an earlier one is counted, as with
//! observational equivalence).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use std::time::Duration;
use tracesynth_engine::{
    run_config, Config, Equivalence, Example, Limits, MatchMode, Problem, Schedule, StopReason,
};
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
    let beam = |name: &str| Config::thesis(name).expect("a named configuration");
    let mut observed = Config::named("baseline").expect("a named configuration");
    observed.equivalence = Equivalence::Observational;
    let named = |name: &str| Config::named(name).expect("a named configuration");
    let configs = [
        (
            "baseline",
            Config::named("baseline").expect("a named configuration"),
        ),
        ("baseline, thesis beam", beam("baseline")),
        ("baseline, equivalence", observed),
        ("baseline, trace signatures", named("signatures")),
        (
            "probe+traces+depth, trace signatures",
            named("probe+traces+depth+signatures"),
        ),
        (
            "probe+traces+depth",
            Config::named("probe+traces+depth").expect("named"),
        ),
        (
            "probe+traces+depth, thesis beam",
            beam("probe+traces+depth"),
        ),
    ];
    for (name, mut config) in configs {
        if let Some(probe) = config.probe.as_mut() {
            probe.schedule = Schedule::KeepSearching;
        }
        let run = run_config(&domain, &problem, &config, None, &limits).expect("prior-free");
        assert_ne!(
            run.stop,
            StopReason::Solved,
            "{name} must not solve the problem"
        );
        // The beam can run out of shapes before the budget: throughput counts what ran.
        group.throughput(Throughput::Elements(run.enumerated));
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
