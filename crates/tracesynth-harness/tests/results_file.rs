//! The results file's one-writer lock, its mending and its refusal of a doubled unit, and
//! merging rows: duplicates dropped, conflicts refused.

use proptest::prelude::*;
use std::io::Write;
use tracesynth_engine::{Config, Limits};
use tracesynth_harness::fixtures::Scratch;
use tracesynth_harness::{merge, read_rows, BenchRow, ResultsFile};

fn row(problem: &str, config: &str, enumerated: u64, seconds: f64) -> BenchRow {
    BenchRow {
        problem: problem.to_string(),
        depth: Some(3),
        config: Config::named(config).unwrap(),
        limits: Limits::default(),
        solved: enumerated.is_multiple_of(2),
        enumerated,
        equivalent: 0,
        pruned: 0,
        resets: 0,
        seconds,
        stop: "budget_spent".to_string(),
        program: None,
        transfer: None,
        prior: None,
        prior_parse_rate: None,
    }
}

#[test]
fn a_second_writer_is_refused_until_the_first_is_dropped() {
    let (_dir, out) = Scratch::with_file("lock", "rows.jsonl");
    let mut first = ResultsFile::open(&out).unwrap();
    let e = ResultsFile::open(&out).unwrap_err();
    assert!(e.0.contains("being written by another run"), "{e}");
    assert!(
        e.0.contains(&format!("process {}", std::process::id())),
        "{e}"
    );
    assert!(first.append(row("a", "baseline", 10, 0.1)).unwrap());
    drop(first);
    let second = ResultsFile::open(&out).unwrap();
    assert_eq!(second.rows().len(), 1);
}

#[test]
fn a_unit_already_held_is_not_written_again() {
    let (_dir, out) = Scratch::with_file("again", "rows.jsonl");
    let mut file = ResultsFile::open(&out).unwrap();
    assert!(file.append(row("a", "baseline", 10, 0.1)).unwrap());
    assert!(!file.append(row("a", "baseline", 10, 0.2)).unwrap());
    assert!(file.append(row("a", "probe", 10, 0.2)).unwrap());
    drop(file);
    assert_eq!(read_rows(&out).unwrap().len(), 2);
}

#[test]
fn a_torn_end_is_mended_and_a_doubled_unit_refused() {
    let (_dir, out) = Scratch::with_file("torn", "rows.jsonl");
    let whole = serde_json::to_string(&row("a", "baseline", 4, 0.1)).unwrap();
    std::fs::write(&out, format!("{whole}\n{}", &whole[..20])).unwrap();
    let mut file = ResultsFile::open(&out).unwrap();
    assert_eq!(file.rows().len(), 1);
    file.append(row("b", "baseline", 4, 0.1)).unwrap();
    drop(file);
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(text.lines().count(), 2, "{text}");
    assert!(text.ends_with('\n'));

    let mut doubled = std::fs::OpenOptions::new().append(true).open(&out).unwrap();
    writeln!(doubled, "{whole}").unwrap();
    let e = ResultsFile::open(&out).unwrap_err();
    assert!(e.0.contains("two rows of problem \"a\""), "{e}");
    assert!(e.0.contains("bench merge"), "{e}");
}

#[test]
fn merging_drops_duplicates_that_differ_only_in_time() {
    let rows = vec![
        row("a", "baseline", 10, 0.1),
        row("b", "baseline", 12, 0.3),
        row("a", "baseline", 10, 9.0),
        row("a", "probe", 10, 0.1),
    ];
    let merged = merge(rows.clone(), |i| format!("row {i}")).unwrap();
    assert_eq!(merged.duplicates, 1);
    assert_eq!(
        merged.rows,
        vec![rows[0].clone(), rows[1].clone(), rows[3].clone()]
    );
}

#[test]
fn merging_refuses_rows_of_one_unit_that_disagree() {
    let rows = vec![row("a", "baseline", 10, 0.1), row("a", "baseline", 11, 0.1)];
    let e = merge(rows, |i| format!("file{i}.jsonl")).unwrap_err();
    for part in [
        "problem \"a\"",
        "\"baseline\"",
        "file0.jsonl",
        "file1.jsonl",
    ] {
        assert!(e.0.contains(part), "{part}: {e}");
    }
    assert!(e.0.contains("enumerated") && e.0.contains("solved"), "{e}");
    assert!(!e.0.contains("seconds"), "{e}");
}

proptest! {
    /// Merging any split of a set of rows, each part possibly repeated, gives the set back,
    /// each unit once, with every extra copy counted.
    #[test]
    fn merging_copies_of_parts_gives_the_whole_once(
        units in prop::collection::btree_set((0u8..20, 0usize..3), 1..30),
        copies in prop::collection::vec(1usize..4, 30),
    ) {
        let configs = ["baseline", "probe", "probe+depth"];
        let whole: Vec<BenchRow> = units
            .iter()
            .map(|&(p, c)| row(&format!("p{p}"), configs[c], u64::from(p) * 7 + c as u64, 0.5))
            .collect();
        let mut given = Vec::new();
        for (i, r) in whole.iter().enumerate() {
            for k in 0..copies[i % copies.len()] {
                let mut copy = r.clone();
                copy.seconds = k as f64;
                given.push(copy);
            }
        }
        let extra = given.len() - whole.len();
        let merged = merge(given, |i| i.to_string()).unwrap();
        prop_assert_eq!(merged.duplicates, extra);
        let seconds_zeroed = |rows: Vec<BenchRow>| {
            rows.into_iter().map(|mut r| { r.seconds = 0.0; r }).collect::<Vec<_>>()
        };
        prop_assert_eq!(seconds_zeroed(merged.rows), seconds_zeroed(whole));
    }
}
