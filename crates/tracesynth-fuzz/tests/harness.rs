//! The harness finds what it must: each self-check target fails in one way, and the
//! campaign reports it as a finding of that kind with the line that replays it.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const EXE: &str = env!("CARGO_BIN_EXE_tracesynth-fuzz");

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tracesynth-fuzz-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn fuzz(args: &[&str], out: &Path) -> Output {
    Command::new(EXE)
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("the fuzz binary runs")
}

/// The findings written to `out`, sorted by index.
fn findings(out: &Path) -> Vec<Value> {
    let mut all: Vec<Value> = std::fs::read_dir(out)
        .expect("the findings directory")
        .map(|e| e.expect("an entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .map(|p| serde_json::from_slice(&std::fs::read(p).expect("a finding")).expect("JSON"))
        .collect();
    all.sort_by_key(|f| f["index"].as_u64());
    all
}

fn assert_found(target: &str, kind: &str, message: &str, extra: &[&str]) {
    let out = out_dir(target);
    let mut args = vec!["--target", target, "--inputs", "2", "--seed", "7"];
    args.extend_from_slice(extra);
    let run = fuzz(&args, &out);
    assert_eq!(run.status.code(), Some(1), "{run:?}");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.contains(&format!("{target}: 2 inputs")), "{stdout}");
    assert!(stdout.contains("2 findings"), "{stdout}");
    let found = findings(&out);
    assert_eq!(found.len(), 2, "{found:?}");
    for (i, f) in found.iter().enumerate() {
        assert_eq!(f["kind"], kind, "{f}");
        assert_eq!(f["index"], i as u64);
        let replay = format!("tracesynth-fuzz --target {target} --seed 7 --index {i}");
        assert_eq!(f["replay"], replay.as_str());
        assert!(f["message"].as_str().unwrap().contains(message), "{f}");
    }
}

#[test]
fn a_panic_is_a_finding_and_the_worker_goes_on() {
    assert_found("selftest-panic", "panic", "a deliberate panic", &[]);
}

#[test]
fn an_allocation_over_the_bound_stops_the_worker_before_it_happens() {
    assert_found(
        "selftest-allocation",
        "allocation",
        "allocation bound exceeded",
        &[],
    );
}

#[test]
fn a_stack_overflow_kills_the_worker_and_names_the_input() {
    assert_found("selftest-overflow", "crash", "overflowed its stack", &[]);
}

#[test]
fn a_hang_is_killed_at_the_input_time_limit() {
    assert_found(
        "selftest-hang",
        "timeout",
        "no answer within",
        &["--input-time", "1"],
    );
}

#[test]
fn a_campaign_over_every_target_writes_its_summary() {
    let out = out_dir("summary");
    let summary = out.join("summary.json");
    let run = fuzz(
        &[
            "--inputs",
            "50",
            "--jobs",
            "2",
            "--summary",
            summary.to_str().unwrap(),
        ],
        &out,
    );
    let text = std::fs::read_to_string(&summary).expect("the summary");
    let summary: Value = serde_json::from_str(&text).expect("JSON");
    let targets = summary["targets"].as_array().unwrap();
    let names: Vec<&str> = targets
        .iter()
        .map(|t| t["target"].as_str().unwrap())
        .collect();
    assert_eq!(names.len(), 12, "{names:?}");
    assert!(names.iter().all(|n| !n.starts_with("selftest")));
    assert!(targets.iter().all(|t| t["inputs"] == 50));
    assert_eq!(summary["inputs"], 600);
    let findings: u64 = targets
        .iter()
        .map(|t| t["findings"].as_u64().unwrap())
        .sum();
    assert_eq!(summary["findings"], findings);
    assert_eq!(run.status.code(), Some(if findings > 0 { 1 } else { 0 }));
    assert_eq!(summary["allocation_bound_bytes"], 512 << 20);
    assert_eq!(summary["stack_bytes"], 2 << 20);
}

#[test]
fn a_replay_reads_the_same_input_as_the_campaign() {
    let replay = |index: &str| {
        Command::new(EXE)
            .args(["--target", "karel-thesis", "--seed", "3", "--index", index])
            .output()
            .expect("the fuzz binary runs")
    };
    let (first, again, other) = (replay("11"), replay("11"), replay("12"));
    assert_eq!(first.stdout, again.stdout);
    assert_ne!(first.stdout, other.stdout);
    let stdout = String::from_utf8_lossy(&first.stdout);
    assert!(stdout.starts_with("input: \""), "{stdout}");
}

#[test]
fn bad_flags_are_a_usage_error() {
    for args in [
        &["--time", "-1"][..],
        &["--target", "nope"],
        &["--inputs", "x"],
    ] {
        let run = Command::new(EXE).args(args).output().expect("runs");
        assert_eq!(run.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&run.stderr).starts_with("tracesynth-fuzz: "));
    }
}

#[test]
fn the_campaign_s_stack_overflow_in_the_grid_parser_replays_clean() {
    let replay = Command::new(EXE)
        .args([
            "--target",
            "grid-program",
            "--seed",
            "2026",
            "--index",
            "183055",
        ])
        .output()
        .expect("the fuzz binary runs");
    let stdout = String::from_utf8_lossy(&replay.stdout);
    assert!(
        stdout.starts_with("input: \"WHILE(notAtTop, WHILE(notAtTop, "),
        "{stdout}"
    );
    assert_eq!(replay.status.code(), Some(0), "{replay:?}");
    assert!(stdout.ends_with("ok\n"), "{stdout}");
}
