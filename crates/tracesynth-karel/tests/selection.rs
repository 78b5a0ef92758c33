//! A sweep run in parts: shards of N, merged, are the whole run; a problem selection runs
//! exactly those problems; a second writer on the file is refused while the first runs.

use std::path::Path;
use tracesynth_engine::{Config, Limits};
use tracesynth_harness::fixtures::{comparable, configs, on_one_thread, Scratch};
use tracesynth_harness::{merge, run_bench, run_selected, BenchError, BenchRow, Selection, Shard};
use tracesynth_karel::{generate, Dataset, Generator};

fn dataset() -> Dataset {
    generate(&Generator {
        depths: vec![6, 7],
        per_depth: 2,
        ..Generator::default()
    })
    .unwrap()
}

fn limits() -> Limits {
    Limits {
        budget: 2_000,
        ..Limits::default()
    }
}

/// `configs` on the units of `data` that `selection` takes, into `out`.
fn run(
    data: &Dataset,
    configs: &[Config],
    selection: &Selection,
    out: &Path,
) -> Result<Vec<BenchRow>, BenchError> {
    run_selected(
        &data.problems,
        configs,
        &limits(),
        None,
        selection,
        out,
        &|_| {},
    )
}

#[test]
fn shards_merged_are_the_whole_run() {
    let dir = Scratch::new("shards-");
    let data = dataset();
    let configs = configs(&["baseline", "probe", "probe+depth"]);
    let whole = run_bench(
        &data.problems,
        &configs,
        &limits(),
        None,
        &dir.file("whole.jsonl"),
        &|_| {},
    )
    .unwrap();
    assert_eq!(whole.len(), data.problems.len() * configs.len());
    let mut parts = Vec::new();
    for i in 1..=3 {
        let selection = Selection {
            shard: Some(Shard::new(i, 3).unwrap()),
            ..Selection::default()
        };
        let out = dir.file(&format!("shard{i}.jsonl"));
        let rows = on_one_thread(|| run(&data, &configs, &selection, &out)).unwrap();
        parts.push(rows);
    }
    let sizes: Vec<usize> = parts.iter().map(Vec::len).collect();
    assert_eq!(sizes.iter().sum::<usize>(), whole.len(), "{sizes:?}");
    let merged = merge(parts.into_iter().flatten(), |i| i.to_string()).unwrap();
    assert_eq!(merged.duplicates, 0, "the shards are disjoint");
    assert_eq!(comparable(merged.rows), comparable(whole));
}

#[test]
fn a_problem_selection_runs_those_problems_and_names_an_unknown_one() {
    let dir = Scratch::new("selected-");
    let data = dataset();
    let configs = configs(&["baseline"]);
    let wanted = vec![data.problems[1].id.clone(), data.problems[3].id.clone()];
    let selection = Selection {
        problems: Some(wanted.clone()),
        ..Selection::default()
    };
    let out = dir.file("some.jsonl");
    let rows = run(&data, &configs, &selection, &out).unwrap();
    let mut got: Vec<String> = rows.iter().map(|r| r.problem.clone()).collect();
    got.sort();
    let mut want = wanted;
    want.sort();
    assert_eq!(got, want);

    let typo = Selection {
        problems: Some(vec!["no-such-problem".into()]),
        ..Selection::default()
    };
    let e = run(&data, &configs, &typo, &out).unwrap_err();
    assert!(e.0.contains("\"no-such-problem\""), "{e}");
}

#[test]
fn a_second_run_on_a_file_being_written_is_refused() {
    let dir = Scratch::new("busy-");
    let data = dataset();
    let out = dir.file("busy.jsonl");
    let configs = configs(&["baseline"]);
    let refused = std::sync::Mutex::new(None);
    // The first run's progress callback starts the second run while the first holds the file.
    let second = |_| {
        let mut refused = refused.lock().unwrap();
        if refused.is_none() {
            *refused = Some(run_bench(
                &data.problems,
                &configs,
                &limits(),
                None,
                &out,
                &|_| {},
            ));
        }
    };
    let first = run_bench(&data.problems, &configs, &limits(), None, &out, &second).unwrap();
    assert_eq!(first.len(), data.problems.len());
    let e = refused.into_inner().unwrap().unwrap().unwrap_err();
    assert!(e.0.contains("being written by another run"), "{e}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(
        text.lines().count(),
        data.problems.len(),
        "the refused run wrote nothing"
    );
}
