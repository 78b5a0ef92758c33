//! Running configurations over a Karel dataset: one result row per (problem, configuration),
//! in parallel, appended to a JSONL file as each finishes, resumable.
//!
//! A row records the problem id and depth, the whole configuration and the limits, whether it
//! solved, the programs enumerated (and discarded as equivalent, and pruned), Probe's resets,
//! the wall time, the stop reason, the program and its held-out transfer (the fraction of
//! held-out worlds on which it ends in the reference output).
//!
//! The runner is the harness's, shared by every domain ([`tracesynth_harness::runner`]): rows
//! are appended whole and flushed one by one, so killing a run loses at most the rows in
//! flight. A rerun reads the file, drops a torn last line, and skips every (problem,
//! configuration, limits) it already holds; so a finished run reruns in no time and an
//! interrupted one resumes without duplicating a row. A Karel problem is a
//! [`BenchProblem`](tracesynth_harness::BenchProblem) as every demonstrated problem is
//! ([`tracesynth_harness::demonstrated`]); before a run, the prior checks that LLM samples
//! cover the dataset.

use crate::benchmark::dataset::{BenchmarkProblem, Dataset};
use crate::benchmark::prior::Prior;
use crate::language::error::KarelError;
use std::path::Path;
use tracesynth_engine::{Config, Limits};
use tracesynth_harness::{BenchError, BenchPrior};
pub use tracesynth_harness::{BenchRow, Progress};
#[cfg(test)]
use {std::sync::Mutex, tracesynth_harness::PriorSource};

/// Reads the rows of a results file, dropping a torn last line (a run killed mid-write);
/// every other line must be a row.
pub fn read_rows(path: &Path) -> Result<Vec<BenchRow>, KarelError> {
    tracesynth_harness::read_rows(path).map_err(invalid)
}

fn invalid(e: BenchError) -> KarelError {
    KarelError::invalid(e.0)
}

/// Runs every configuration on every problem of `dataset` under `limits` that `out` does not
/// hold yet, in parallel over (problem, configuration) pairs, appending each row to `out` as
/// it finishes and calling `progress` after each. Configurations with a prior (the HYSYNTH
/// rows) take their rule counts from `prior`. Returns all rows of the file.
pub fn run_bench(
    dataset: &Dataset,
    configs: &[Config],
    limits: &Limits,
    prior: Option<&Prior>,
    out: &Path,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Vec<BenchRow>, KarelError> {
    let prior = prior.map(|p| p as &dyn BenchPrior<BenchmarkProblem>);
    tracesynth_harness::run_bench(&dataset.problems, configs, limits, prior, out, progress)
        .map_err(invalid)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Generator, LlmSamples, StandInPrior};
    use tracesynth_harness::fixtures::{
        assert_refused, comparable, configs, on_one_thread, Scratch,
    };

    fn dataset() -> Dataset {
        crate::generate(&Generator {
            depths: vec![6, 7],
            per_depth: 2,
            ..Generator::default()
        })
        .unwrap()
    }

    #[test]
    fn rows_are_appended_and_a_rerun_resumes_without_duplicates() {
        let (_dir, out) = Scratch::with_file("bench-r-", "results.jsonl");
        let data = dataset();
        let configs = configs(&["baseline", "probe+traces+depth"]);
        let limits = Limits {
            budget: 5_000,
            ..Limits::default()
        };
        let seen = Mutex::new(Vec::new());
        let record = |p: Progress| seen.lock().unwrap().push(p);
        let first = run_bench(&data, &configs, &limits, None, &out, &record).unwrap();
        assert_eq!(first.len(), 8);
        let last = *seen.lock().unwrap().last().unwrap();
        assert_eq!((last.done, last.total), (8, 8));
        assert_eq!(last.solved, first.iter().filter(|r| r.solved).count());
        for row in &first {
            assert_eq!(row.solved, row.program.is_some());
            assert_eq!(row.solved, row.stop == "Solved");
            if row.solved {
                assert!(row.transfer.is_some());
            }
        }
        // Rerun: nothing new.
        let again = run_bench(&data, &configs, &limits, None, &out, &|_| {}).unwrap();
        assert_eq!(comparable(again), comparable(first.clone()));
        assert_eq!(read_rows(&out).unwrap().len(), 8);
        // Killed mid-write: the last row torn, and two rows missing; a rerun completes it.
        let text = std::fs::read_to_string(&out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let torn = format!(
            "{}\n{}",
            lines[..5].join("\n"),
            &lines[5][..lines[5].len() / 2]
        );
        std::fs::write(&out, torn).unwrap();
        assert_eq!(read_rows(&out).unwrap().len(), 5);
        let resumed = run_bench(&data, &configs, &limits, None, &out, &|_| {}).unwrap();
        assert_eq!(comparable(resumed), comparable(first.clone()));
        assert_eq!(read_rows(&out).unwrap().len(), 8, "no duplicates");
        // Killed between a row and its newline: the next row must not join its line.
        let whole = std::fs::read_to_string(&out).unwrap();
        std::fs::write(&out, whole.trim_end()).unwrap();
        let more = Limits {
            budget: 4_000,
            ..limits
        };
        run_bench(&data, &configs[..1], &more, None, &out, &|_| {}).unwrap();
        let rows = read_rows(&out).unwrap();
        assert_eq!(
            rows.len(),
            12,
            "the 8 rows and 4 new ones, each on its line"
        );
        std::fs::write(&out, whole).unwrap();
        // Other limits are other rows.
        let more = Limits {
            budget: 6_000,
            ..limits
        };
        assert_eq!(
            run_bench(&data, &configs[..1], &more, None, &out, &|_| {})
                .unwrap()
                .len(),
            12
        );
        // A damaged line before the end is an error naming the line.
        std::fs::write(&out, format!("{{}}\n{}\n", lines[0])).unwrap();
        let e = run_bench(&data, &configs, &limits, None, &out, &|_| {})
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 1: not a result row"), "{e}");
    }

    #[test]
    fn hysynth_rows_need_a_prior_and_name_the_stand_in() {
        let (_dir, out) = Scratch::with_file("bench-p-", "p.jsonl");
        let data = dataset();
        let configs = configs(&["hysynth+traces+probe+depth", "baseline"]);
        let limits = Limits {
            budget: 3_000,
            ..Limits::default()
        };
        let refused = run_bench(&data, &configs, &limits, None, &out, &|_| {});
        assert_refused(refused, "needs prior rule counts");
        let stand_in = StandInPrior {
            samples: 10,
            rate: 0.2,
            seed: 1,
        };
        let prior = Prior::StandIn(stand_in);
        let rows = run_bench(&data, &configs, &limits, Some(&prior), &out, &|_| {}).unwrap();
        assert_eq!(rows.len(), 8);
        for r in &rows {
            let expected = (r.config.prior.is_some()).then_some(PriorSource::StandIn {
                samples: 10,
                rate: 0.2,
                seed: 1,
            });
            assert_eq!(r.prior, expected);
            assert_eq!(r.prior_parse_rate, None);
        }
        // Another prior is another row; the same one resumes.
        let other = Prior::StandIn(StandInPrior {
            rate: 0.5,
            ..stand_in
        });
        assert_eq!(
            run_bench(&data, &configs, &limits, Some(&other), &out, &|_| {})
                .unwrap()
                .len(),
            12
        );
        assert_eq!(
            run_bench(&data, &configs, &limits, Some(&prior), &out, &|_| {})
                .unwrap()
                .len(),
            12
        );
    }

    #[test]
    fn llm_samples_give_each_problem_its_own_counts_and_parse_rate() {
        let (dir, out) = Scratch::with_file("bench-l-", "l.jsonl");
        let data = dataset();
        let line = |id: &str, answers: &[String]| {
            serde_json::json!({"problem": id, "model": "test-model", "completions": answers})
                .to_string()
        };
        // The first problem's answers are its reference in a fence and one that does not
        // parse; the others' are prose only.
        let first = &data.problems[0];
        let mut text = line(
            &first.id,
            &[format!("```\n{}\n```", first.program), "WHILE(".into()],
        );
        for p in &data.problems[1..] {
            text += "\n";
            text += &line(&p.id, &["I do not know.".into()]);
        }
        let samples = LlmSamples::from_jsonl(&text, "s.jsonl").unwrap();
        let prior = Prior::Llm(samples);
        let configs = configs(&["hysynth"]);
        let limits = Limits {
            budget: 20_000,
            ..Limits::default()
        };
        let rows = run_bench(&data, &configs, &limits, Some(&prior), &out, &|_| {}).unwrap();
        let rate = |id: &str| {
            rows.iter()
                .find(|r| r.problem == id)
                .unwrap()
                .prior_parse_rate
        };
        assert_eq!(rate(&first.id), Some(0.5));
        assert_eq!(rate(&data.problems[1].id), Some(0.0));
        assert!(rows[0]
            .prior
            .as_ref()
            .unwrap()
            .label()
            .contains("s.jsonl (test-model)"));
        let solved = rows.iter().find(|r| r.problem == first.id).unwrap();
        assert!(
            solved.solved,
            "a prior from the reference guides the search to it: {solved:?}"
        );
        // A file that misses a problem is refused before anything runs.
        let partial = Prior::Llm(LlmSamples::from_jsonl(&line(&first.id, &[]), "p.jsonl").unwrap());
        let x = dir.file("x.jsonl");
        let refused = run_bench(&data, &configs, &limits, Some(&partial), &x, &|_| {});
        assert_refused(refused, "holds no answers for 3 of the 4 problems");
        assert!(!dir.file("x.jsonl").exists());
    }

    #[test]
    fn rows_do_not_depend_on_the_thread_count() {
        let dir = Scratch::new("bench-t-");
        let data = dataset();
        let configs = configs(&["probe+traces+depth+keep"]);
        let limits = Limits {
            budget: 3_000,
            ..Limits::default()
        };
        let (a, b) = (dir.file("a.jsonl"), dir.file("b.jsonl"));
        let many = run_bench(&data, &configs, &limits, None, &a, &|_| {}).unwrap();
        let one = on_one_thread(|| run_bench(&data, &configs, &limits, None, &b, &|_| {}).unwrap());
        assert_eq!(comparable(many), comparable(one));
    }
}
