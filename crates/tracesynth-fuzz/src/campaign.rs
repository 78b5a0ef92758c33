//! The driver: runs each target in worker processes (this same binary with `--worker`),
//! restarts a worker that dies, and records every finding with the line that replays it.

use crate::{alloc, replay_line, Target};
use serde::Serialize;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How long the driver waits for a worker to finish one input before it kills it and
/// records a hang, unless told otherwise.
pub const INPUT_TIME_LIMIT: Duration = Duration::from_secs(30);

/// The most findings of one target the driver keeps, prints and writes; the rest are only
/// counted, so that a reader that fails on most inputs does not flood the disk.
pub const MAX_FINDINGS_KEPT: usize = 50;

/// The most bytes of a dead worker's stderr a finding quotes (its last ones).
const STDERR_TAIL: usize = 4_096;

/// What a campaign runs.
#[derive(Clone, Debug)]
pub struct Campaign {
    /// The worker program: this binary.
    pub exe: PathBuf,
    /// The targets, run in order by `jobs` workers at a time.
    pub targets: Vec<&'static Target>,
    /// The seed of every target's inputs.
    pub seed: u64,
    /// The whole campaign's time, shared evenly by the targets (each gets
    /// `time * jobs / targets`); `None`: no limit.
    pub time: Option<Duration>,
    /// The most inputs per target; `None`: no limit.
    pub inputs: Option<u64>,
    /// Targets run at once.
    pub jobs: usize,
    /// Where findings are written, one JSON file each.
    pub out: PathBuf,
    /// The time limit of one input ([`INPUT_TIME_LIMIT`] by default).
    pub input_time: Duration,
    /// Whether to print progress to stderr every few seconds.
    pub progress: bool,
}

/// What kind of failure a finding is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// A Rust panic (caught).
    Panic,
    /// An input read, but broke an invariant of its target.
    Invariant,
    /// The worker died: a signal, an abort, a stack overflow.
    Crash,
    /// The worker was stopped at [`alloc::MAX_INPUT_ALLOCATION`].
    Allocation,
    /// The input ran past the time limit.
    Timeout,
}

/// One failing input.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Finding {
    /// The target.
    pub target: String,
    /// The campaign's seed.
    pub seed: u64,
    /// The input's index.
    pub index: u64,
    /// What went wrong.
    pub kind: Kind,
    /// The panic message, the broken invariant, or the worker's exit and stderr.
    pub message: String,
    /// The command line that replays it.
    pub replay: String,
}

/// A target's counts after a campaign.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TargetSummary {
    /// The target.
    pub target: String,
    /// Inputs read.
    pub inputs: u64,
    /// Findings among them.
    pub findings: u64,
    /// The most bytes one input held at once.
    pub peak_bytes: u64,
    /// Seconds spent.
    pub seconds: f64,
}

/// Runs `campaign`: every target's summary, in the order of `campaign.targets`, with its
/// first [`MAX_FINDINGS_KEPT`] findings (also written to `campaign.out` as they happen).
pub fn run_campaign(campaign: &Campaign) -> std::io::Result<Vec<(TargetSummary, Vec<Finding>)>> {
    std::fs::create_dir_all(&campaign.out)?;
    let queue = Mutex::new(campaign.targets.iter().enumerate());
    let results = Mutex::new(Vec::new());
    let jobs = campaign.jobs.clamp(1, campaign.targets.len().max(1));
    let slot = campaign
        .time
        .map(|t| t.mul_f64(jobs as f64 / campaign.targets.len().max(1) as f64));
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| loop {
                let Some((i, target)) = queue.lock().expect("the queue").next() else {
                    break;
                };
                let result = run_target(campaign, target, slot);
                results.lock().expect("the results").push((i, result));
            });
        }
    });
    let mut results = results.into_inner().expect("the results");
    results.sort_by_key(|(i, _)| *i);
    results.into_iter().map(|(_, r)| r).collect()
}

/// Where a target stands during its campaign.
struct Progress {
    next: u64,
    inputs: u64,
    peak: u64,
    findings: Vec<Finding>,
    found: u64,
    in_flight: Option<u64>,
    last_report: Instant,
}

fn run_target(
    campaign: &Campaign,
    target: &'static Target,
    slot: Option<Duration>,
) -> std::io::Result<(TargetSummary, Vec<Finding>)> {
    let start = Instant::now();
    let limit = campaign.inputs.unwrap_or(u64::MAX);
    let mut p = Progress {
        next: 0,
        inputs: 0,
        peak: 0,
        findings: Vec::new(),
        found: 0,
        in_flight: None,
        last_report: start,
    };
    loop {
        let left = slot.map_or(Duration::MAX, |s| s.saturating_sub(start.elapsed()));
        if p.next >= limit || left.is_zero() {
            break;
        }
        if run_worker_once(campaign, target, &mut p, limit, left, start)? {
            break;
        }
    }
    let summary = TargetSummary {
        target: target.name.into(),
        inputs: p.inputs,
        findings: p.found,
        peak_bytes: p.peak,
        seconds: start.elapsed().as_secs_f64(),
    };
    Ok((summary, p.findings))
}

/// One worker from `p.next`: `true` when it read its whole range or time, `false` when it
/// died or hung (recorded as a finding; `p.next` then skips the input).
fn run_worker_once(
    campaign: &Campaign,
    target: &'static Target,
    p: &mut Progress,
    limit: u64,
    left: Duration,
    start: Instant,
) -> std::io::Result<bool> {
    let mut child = Command::new(&campaign.exe)
        .args(["--worker", "--target", target.name])
        .args(["--seed", &campaign.seed.to_string()])
        .args(["--from", &p.next.to_string(), "--until", &limit.to_string()])
        .args([
            "--millis",
            &left.as_millis().min(u128::from(u64::MAX)).to_string(),
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()?;
    let lines = spawn_line_reader(&mut child);
    let stderr = spawn_tail_reader(&mut child);
    p.in_flight = None;
    let mut ended = false;
    let hung = loop {
        match lines.recv_timeout(campaign.input_time) {
            Ok(line) => ended |= read_line(campaign, target, p, &line)?,
            Err(RecvTimeoutError::Timeout) => break true,
            Err(RecvTimeoutError::Disconnected) => break false,
        }
        if campaign.progress && p.last_report.elapsed() >= Duration::from_secs(5) {
            p.last_report = Instant::now();
            report_progress(target, p, start);
        }
    };
    if hung {
        child.kill()?;
    }
    let status = child.wait()?;
    let stderr = stderr.join().unwrap_or_default();
    if ended && status.success() {
        return Ok(true);
    }
    let index = p.in_flight.unwrap_or(p.next);
    let (kind, message) = if hung {
        (
            crate::Kind::Timeout,
            format!("no answer within {:?}", campaign.input_time),
        )
    } else if stderr.contains(alloc::OVER_BOUND) {
        (crate::Kind::Allocation, format!("{status}: {stderr}"))
    } else {
        (crate::Kind::Crash, format!("{status}: {stderr}"))
    };
    record(campaign, target, p, index, kind, message)?;
    p.next = index + 1;
    Ok(false)
}

/// Acts on one worker line; `true` for `end`.
fn read_line(
    campaign: &Campaign,
    target: &'static Target,
    p: &mut Progress,
    line: &str,
) -> std::io::Result<bool> {
    let mut parts = line.splitn(3, ' ');
    let tag = parts.next().unwrap_or_default();
    let number = parts.next().and_then(|n| n.parse::<u64>().ok());
    match (tag, number) {
        ("i", Some(index)) => {
            p.in_flight = Some(index);
            p.next = index + 1;
            p.inputs += 1;
        }
        ("m", Some(bytes)) => p.peak = p.peak.max(bytes),
        (tag @ ("p" | "v"), Some(index)) => {
            let message = serde_json::from_str(parts.next().unwrap_or("\"\"")).unwrap_or_default();
            let kind = if tag == "p" {
                crate::Kind::Panic
            } else {
                crate::Kind::Invariant
            };
            record(campaign, target, p, index, kind, message)?;
        }
        ("end", None) => return Ok(true),
        _ => {}
    }
    Ok(false)
}

fn record(
    campaign: &Campaign,
    target: &Target,
    p: &mut Progress,
    index: u64,
    kind: crate::Kind,
    message: String,
) -> std::io::Result<()> {
    p.found += 1;
    if p.findings.len() >= MAX_FINDINGS_KEPT {
        return Ok(());
    }
    let replay = replay_line(target.name, campaign.seed, index);
    eprintln!("finding ({kind:?}) in {}: {replay}", target.name);
    let finding = Finding {
        target: target.name.into(),
        seed: campaign.seed,
        index,
        kind,
        message,
        replay,
    };
    let path = campaign
        .out
        .join(format!("{}-{}-{}.json", target.name, campaign.seed, index));
    write_atomically(&path, &serde_json::to_vec_pretty(&finding)?)?;
    p.findings.push(finding);
    Ok(())
}

fn report_progress(target: &Target, p: &Progress, start: Instant) {
    let rate = p.inputs as f64 / start.elapsed().as_secs_f64().max(1e-9);
    eprintln!(
        "  {}: {} inputs, {rate:.0}/s, {} findings",
        target.name, p.inputs, p.found
    );
}

fn spawn_line_reader(child: &mut Child) -> mpsc::Receiver<String> {
    let stdout = child.stdout.take().expect("a piped stdout");
    let (send, receive) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            let Ok(line) = line else { break };
            if send.send(line).is_err() {
                break;
            }
        }
    });
    receive
}

/// Reads a worker's stderr to its end, keeping the last [`STDERR_TAIL`] bytes.
fn spawn_tail_reader(child: &mut Child) -> std::thread::JoinHandle<String> {
    let mut stderr = child.stderr.take().expect("a piped stderr");
    std::thread::spawn(move || {
        let mut tail = Vec::new();
        let mut buffer = [0u8; 4_096];
        while let Ok(n @ 1..) = stderr.read(&mut buffer) {
            tail.extend_from_slice(&buffer[..n]);
            let excess = tail.len().saturating_sub(STDERR_TAIL);
            tail.drain(..excess);
        }
        String::from_utf8_lossy(&tail).trim().to_string()
    })
}

/// Writes `bytes` to `path` through a temporary file renamed over it, so that a reader
/// never sees half a file.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path)
}
