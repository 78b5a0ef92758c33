//! The engine's resumable bench runner on grid problems: rows, resuming, the stand-in prior.

use tracesynth_engine::Limits;
use tracesynth_harness::fixtures::{assert_refused, comparable, configs, on_one_thread, Scratch};
use tracesynth_harness::{read_rows, run_bench, BenchPrior, PriorSource, StandInPrior};
use tracesynth_robotball::{generate_grid, grid_domain, run, GridGenerator, GridProblem};

fn problems() -> Vec<GridProblem> {
    let params = GridGenerator {
        depths: vec![7, 8],
        per_depth: 2,
        seed: 9,
        ..GridGenerator::default()
    };
    generate_grid(&params).unwrap().problems
}

fn limits(budget: u64) -> Limits {
    Limits {
        budget,
        max_size: 18,
        ..Limits::default()
    }
}

#[test]
fn grid_rows_resume_without_duplicates_and_their_programs_solve() {
    let (dir, out) = Scratch::with_file("r-", "grid.jsonl");
    let data = problems();
    let configs = configs(&["baseline", "probe+traces+depth+keep"]);
    let first = run_bench(&data, &configs, &limits(50_000), None, &out, &|_| {}).unwrap();
    assert_eq!(first.len(), 8);
    let domain = grid_domain();
    for row in &first {
        let problem = data.iter().find(|p| p.id == row.problem).unwrap();
        assert_eq!(row.depth, Some(problem.depth));
        assert_eq!(row.solved, row.stop == "Solved");
        if let Some(text) = &row.program {
            let found = domain.parse_tree(text).unwrap();
            for e in &problem.examples {
                assert_eq!(run(domain, &found, &e.input), e.trace, "{text}");
            }
            assert_eq!(row.transfer, problem.transfer(&found));
        }
    }
    assert!(first.iter().any(|r| r.solved), "some problem is solved");
    let text = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    std::fs::write(
        &out,
        format!("{}\n{}", lines[..3].join("\n"), &lines[3][..9]),
    )
    .unwrap();
    assert_eq!(
        read_rows(&out).unwrap().len(),
        3,
        "the torn line is dropped"
    );
    let resumed = run_bench(&data, &configs, &limits(50_000), None, &out, &|_| {}).unwrap();
    assert_eq!(comparable(resumed), comparable(first.clone()));
    assert_eq!(read_rows(&out).unwrap().len(), 8, "no duplicates");
    let one = on_one_thread(|| {
        run_bench(
            &data,
            &configs,
            &limits(50_000),
            None,
            &dir.file("one.jsonl"),
            &|_| {},
        )
        .unwrap()
    });
    assert_eq!(comparable(one), comparable(first));
}

#[test]
fn hysynth_rows_on_the_grid_take_the_stand_in_prior() {
    let (_dir, out) = Scratch::with_file("p-", "p.jsonl");
    let data = problems();
    let configs = configs(&["hysynth+depth"]);
    let refused = run_bench(&data, &configs, &limits(20_000), None, &out, &|_| {});
    assert_refused(refused, "needs prior rule counts");
    let exact = StandInPrior {
        samples: 5,
        rate: 0.0,
        seed: 2,
    };
    // At rate 0 every sample is the reference, so the counts are 5 per node of it.
    let (counts, rate) = exact.rule_counts(&data[0]).unwrap();
    assert_eq!(rate, None);
    let total: f64 = counts.rows().iter().flatten().sum();
    assert_eq!(total, 5.0 * data[0].program.size() as f64);
    let rows = run_bench(
        &data,
        &configs,
        &limits(20_000),
        Some(&exact),
        &out,
        &|_| {},
    )
    .unwrap();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        assert_eq!(
            r.prior,
            Some(PriorSource::StandIn {
                samples: 5,
                rate: 0.0,
                seed: 2
            })
        );
        assert!(r.solved, "the reference's own counts lead to it: {r:?}");
    }
}
