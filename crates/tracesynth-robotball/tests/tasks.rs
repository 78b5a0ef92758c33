//! The 21-node grid tasks `to-corner` and `fetch-right`: synthesized from five demonstrations
//! with trace signatures within a budget of programs a one-second search reaches, and the
//! programs transfer to held-out instances.

use tracesynth_engine::{
    run_config, solves, Config, Domain, Equivalence, Example, Limits, MatchMode, Problem,
    StopReason,
};
use tracesynth_robotball::{execute, GridDomain, GridState, Instance, ReadyTask, TaskSet};

/// Candidates the `signatures` search may enumerate: well under what it enumerates in one
/// second (about 1.2 to 1.4 million a second in a release build, measured on these
/// problems), so a solve within it is a solve within 1 s on any machine near as fast.
const ONE_SECOND_BUDGET: u64 = 500_000;

/// The limits of the search: the references' depth (9) and size (21).
fn limits(budget: u64) -> Limits {
    Limits {
        budget,
        max_depth: 9,
        max_size: 21,
        time_limit: None,
    }
}

/// Whether an instance's demonstration shows every loop of the task's reference at work: the
/// robot starts at least 3 cells from each wall it walks to. A walk of at most two cells is
/// reproduced by a smaller program (two moves take 6 nodes, a loop 7), and demonstrations that
/// all walk little are reproduced by such programs, which miss on longer walks.
fn shows_every_loop(task: &str, i: &Instance) -> bool {
    let (x, y) = i.start.robot;
    let last = i.start.size - 1;
    match task {
        "to-corner" => x + 3 <= last && y + 3 <= last,
        "fetch-right" => x >= 3,
        _ => true,
    }
}

/// The reference's demonstration on an instance.
fn demo(task: &ReadyTask, i: &Instance) -> Example<GridState> {
    let run = execute(&GridDomain::new(), &task.program, &i.start);
    assert!(run.finished);
    Example {
        input: i.start,
        output: *run.trace.last().unwrap(),
        trace: run.trace,
    }
}

/// Five demonstrations: the first instances, by seed, that show every loop.
fn demos(name: &str) -> Problem<GridState> {
    let tasks = TaskSet::standard();
    let task = tasks.get(name).unwrap();
    let examples = (0..)
        .map(|seed| task.instance(seed))
        .filter(|i| shows_every_loop(name, i))
        .take(5)
        .map(|i| demo(task, &i))
        .collect();
    Problem::new(examples, MatchMode::Exact)
}

#[test]
fn the_21_node_tasks_are_synthesized_from_five_demos_and_transfer() {
    let domain = GridDomain::new();
    let tasks = TaskSet::standard();
    for name in ["to-corner", "fetch-right"] {
        let task = tasks.get(name).unwrap();
        assert_eq!(task.program.size(), 21, "{name}");
        assert_eq!(task.program.depth(), 9, "{name}");
        let problem = demos(name);
        // At depth 9 the budget binds on these sides: work is tracked, in units of one limit.
        let support = domain.trace_support(&problem, 9).unwrap();
        assert!(support.work_limit.is_some(), "{name}");
        let config = Config::named("signatures").unwrap();
        let result =
            run_config(&domain, &problem, &config, None, &limits(ONE_SECOND_BUDGET)).unwrap();
        eprintln!(
            "{name}: {} programs in {:.3} s",
            result.enumerated, result.seconds
        );
        assert_eq!(result.equivalence, Equivalence::Trace);
        assert_eq!(result.stop, StopReason::Solved, "{name}");
        let found = result.program.unwrap();
        assert!(solves(&domain, &problem, &found), "{name}");
        for seed in 1_000..1_020 {
            let i = task.instance(seed);
            let run = execute(&domain, &found, &i.start);
            let end = run.trace.last().unwrap();
            assert!(
                run.finished && i.solved_by(end),
                "{name}: {} misses the goal of instance {seed}",
                domain.print(&found)
            );
        }
    }
}

/// Prints what `baseline` and `signatures` enumerate, and how fast, to solve each task's five
/// demonstrations (`cargo test --release --test tasks -- --ignored --nocapture`).
#[test]
#[ignore = "a measurement: run it in a release build"]
fn measure() {
    let domain = GridDomain::new();
    for task in ["to-corner", "fetch-right"] {
        let problem = demos(task);
        for config in ["baseline", "signatures"] {
            let mut l = limits(20_000_000);
            l.time_limit = Some(std::time::Duration::from_secs(60));
            let r =
                run_config(&domain, &problem, &Config::named(config).unwrap(), None, &l).unwrap();
            eprintln!(
                "  {task} {config}: {:?} enumerated {} pruned {} in {:.3} s ({:.0}/s) {:?} {:?}",
                r.program.as_ref().map(|p| domain.print(p)),
                r.enumerated,
                r.pruned,
                r.seconds,
                r.enumerated as f64 / r.seconds,
                r.stop,
                r.equivalence
            );
        }
    }
}
