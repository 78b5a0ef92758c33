//! `tracesynth-fuzz`: the fuzz campaign's command line (see the crate docs).

use serde_json::json;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;
use tracesynth_fuzz::alloc::{CountingAlloc, MAX_INPUT_ALLOCATION};
use tracesynth_fuzz::campaign::{write_atomically, INPUT_TIME_LIMIT};
use tracesynth_fuzz::targets::{targets, MAX_MESSAGE, RUN_EVENTS};
use tracesynth_fuzz::{
    by_name, input, quiet_panics, run_campaign, run_input, run_worker, Campaign, Target,
    TargetSummary, WorkerArgs, STACK_SIZE,
};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

const USAGE: &str = "\
usage: tracesynth-fuzz [--target T[,T...]|all] [--time SECONDS] [--inputs N] [--seed S]
                       [--jobs J] [--out DIR] [--summary FILE] [--input-time SECONDS]
       tracesynth-fuzz --target T --seed S --index I    (replay one input)
       tracesynth-fuzz --list

Runs every target (all: the parsers, world, dataset, task and answer readers) on seeded,
mutated inputs in worker processes; any panic, crash, abort, hang, allocation over 512 MiB
or broken invariant is a finding, written to --out (default fuzz-findings) with the line
that replays it. Without --time and --inputs, runs 60 seconds. Exit 1 on any finding.";

/// The parsed command line.
#[derive(Default)]
struct Args {
    targets: Option<String>,
    time: Option<f64>,
    inputs: Option<u64>,
    seed: u64,
    jobs: Option<usize>,
    out: Option<PathBuf>,
    summary: Option<PathBuf>,
    input_time: Option<f64>,
    index: Option<u64>,
    list: bool,
    worker: bool,
    from: u64,
    until: Option<u64>,
    millis: Option<u64>,
}

fn parse_args(mut words: impl Iterator<Item = String>) -> Result<Args, String> {
    let mut args = Args::default();
    while let Some(flag) = words.next() {
        let mut value = || words.next().ok_or(format!("{flag} needs a value"));
        match flag.as_str() {
            "--target" => args.targets = Some(value()?),
            "--time" => args.time = Some(seconds(&flag, &value()?)?),
            "--inputs" => args.inputs = Some(number(&flag, &value()?)?),
            "--seed" => args.seed = number(&flag, &value()?)?,
            "--jobs" => args.jobs = Some(number(&flag, &value()?)?.clamp(1, 64) as usize),
            "--out" => args.out = Some(value()?.into()),
            "--summary" => args.summary = Some(value()?.into()),
            "--input-time" => args.input_time = Some(seconds(&flag, &value()?)?),
            "--index" => args.index = Some(number(&flag, &value()?)?),
            "--list" => args.list = true,
            "--worker" => args.worker = true,
            "--from" => args.from = number(&flag, &value()?)?,
            "--until" => args.until = Some(number(&flag, &value()?)?),
            "--millis" => args.millis = Some(number(&flag, &value()?)?),
            "-h" | "--help" => return Err(String::new()),
            _ => return Err(format!("unknown argument {flag:?}")),
        }
    }
    Ok(args)
}

fn number(flag: &str, text: &str) -> Result<u64, String> {
    text.parse()
        .map_err(|_| format!("{flag} takes a whole number from 0 to 2^64 - 1, got {text:?}"))
}

fn seconds(flag: &str, text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 && s <= 1e7 => Ok(s),
        _ => Err(format!(
            "{flag} takes seconds above 0, up to 10^7, got {text:?}"
        )),
    }
}

fn chosen_targets(spec: Option<&str>) -> Result<Vec<&'static Target>, String> {
    match spec.unwrap_or("all") {
        "all" => Ok(targets().iter().collect()),
        list => list
            .split(',')
            .map(|name| by_name(name).ok_or(format!("unknown target {name:?}; see --list")))
            .collect(),
    }
}

fn main() -> ExitCode {
    match parse_args(std::env::args().skip(1)).and_then(run) {
        Ok(code) => code,
        Err(why) if why.is_empty() => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        Err(why) => {
            eprintln!("tracesynth-fuzz: {why}\n\n{USAGE}");
            ExitCode::from(2)
        }
    }
}

fn run(args: Args) -> Result<ExitCode, String> {
    if args.list {
        for t in targets() {
            println!("{:<22} {}", t.name, t.about);
        }
        return Ok(ExitCode::SUCCESS);
    }
    let chosen = chosen_targets(args.targets.as_deref())?;
    if args.worker {
        return worker(&args, chosen[0]);
    }
    if let Some(index) = args.index {
        let [target] = chosen[..] else {
            return Err("--index replays one input of one --target".into());
        };
        return Ok(replay(target, args.seed, index));
    }
    campaign(&args, chosen)
}

fn worker(args: &Args, target: &'static Target) -> Result<ExitCode, String> {
    let work = WorkerArgs {
        target,
        seed: args.seed,
        from: args.from,
        until: args.until.unwrap_or(u64::MAX),
        time: Duration::from_millis(args.millis.unwrap_or(u64::MAX)),
    };
    run_worker(work).map_err(|e| format!("worker: {e}"))?;
    Ok(ExitCode::SUCCESS)
}

fn replay(target: &'static Target, seed: u64, index: u64) -> ExitCode {
    tracesynth_fuzz::alloc::begin_input();
    let text = input(target, seed, index);
    println!(
        "input: {}",
        serde_json::to_string(&text).expect("a string is JSON")
    );
    let _ = std::io::stdout().flush();
    quiet_panics();
    match run_input(target, seed, index) {
        Ok(()) => {
            println!("ok");
            ExitCode::SUCCESS
        }
        Err(failure) => {
            println!("finding: {failure:?}");
            ExitCode::from(1)
        }
    }
}

fn campaign(args: &Args, chosen: Vec<&'static Target>) -> Result<ExitCode, String> {
    let time = match (args.time, args.inputs) {
        (None, None) => Some(60.0),
        (time, _) => time,
    };
    let campaign = Campaign {
        exe: std::env::current_exe().map_err(|e| format!("this program's path: {e}"))?,
        targets: chosen,
        seed: args.seed,
        time: time.map(Duration::from_secs_f64),
        inputs: args.inputs,
        jobs: args.jobs.unwrap_or(1),
        out: args.out.clone().unwrap_or_else(|| "fuzz-findings".into()),
        input_time: args
            .input_time
            .map_or(INPUT_TIME_LIMIT, Duration::from_secs_f64),
        progress: true,
    };
    let results = run_campaign(&campaign).map_err(|e| format!("campaign: {e}"))?;
    let summaries: Vec<&TargetSummary> = results.iter().map(|(s, _)| s).collect();
    for s in &summaries {
        println!(
            "{}: {} inputs ({:.0}/s), {} findings, peak allocation {:.1} MiB",
            s.target,
            s.inputs,
            s.inputs as f64 / s.seconds.max(1e-9),
            s.findings,
            s.peak_bytes as f64 / f64::from(1 << 20)
        );
    }
    if let Some(path) = &args.summary {
        write_summary(path, &campaign, &summaries)
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let found = summaries.iter().any(|s| s.findings > 0);
    Ok(if found {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// The campaign's JSON summary: the counts per target and the bounds they were checked
/// against (the README's reliability section is generated from it).
fn write_summary(
    path: &std::path::Path,
    campaign: &Campaign,
    summaries: &[&TargetSummary],
) -> std::io::Result<()> {
    let summary = json!({
        "format": "tracesynth-fuzz-campaign",
        "version": 1,
        "seed": campaign.seed,
        "jobs": campaign.jobs,
        "time_seconds": campaign.time.map(|t| t.as_secs_f64()),
        "inputs_per_target": campaign.inputs,
        "stack_bytes": STACK_SIZE,
        "allocation_bound_bytes": MAX_INPUT_ALLOCATION,
        "input_time_limit_seconds": campaign.input_time.as_secs_f64(),
        "max_message_chars": MAX_MESSAGE,
        "run_events": RUN_EVENTS,
        "inputs": summaries.iter().map(|s| s.inputs).sum::<u64>(),
        "findings": summaries.iter().map(|s| s.findings).sum::<u64>(),
        "targets": summaries,
    });
    let mut text = serde_json::to_vec_pretty(&summary)?;
    text.push(b'\n');
    write_atomically(path, &text)
}
