//! The worker: reads a range of one target's inputs and tells the driver, one line per
//! event on stdout, which input it is reading, so that a death names its input.
//!
//! Lines: `i INDEX` before each input, `p INDEX MESSAGE` after a panic, `v INDEX MESSAGE`
//! after a broken invariant (messages as JSON strings), `m BYTES` when an input sets a new
//! peak allocation, and `end` when the range or the time is done.

use crate::{alloc, check, on_small_stack, quiet_panics, Failure, Target};
use std::io::Write;
use std::time::{Duration, Instant};

/// What a worker reads.
#[derive(Clone, Debug)]
pub struct WorkerArgs {
    /// The target.
    pub target: &'static Target,
    /// The campaign's seed.
    pub seed: u64,
    /// The first input's index.
    pub from: u64,
    /// One past the last input's index.
    pub until: u64,
    /// When to stop, from the worker's start.
    pub time: Duration,
}

/// Reads the inputs of `args` on a thread of [`crate::STACK_SIZE`], reporting on stdout.
pub fn run_worker(args: WorkerArgs) -> std::io::Result<()> {
    quiet_panics();
    on_small_stack(move || read_range(&args))
}

fn read_range(args: &WorkerArgs) -> std::io::Result<()> {
    let deadline = Instant::now() + args.time;
    let mut out = std::io::stdout().lock();
    let mut peak = 0;
    for index in args.from..args.until {
        if Instant::now() >= deadline {
            break;
        }
        writeln!(out, "i {index}")?;
        alloc::begin_input();
        let text = crate::input(args.target, args.seed, index);
        match check(args.target, &text) {
            Ok(()) => {}
            Err(Failure::Panic(why)) => writeln!(out, "p {index} {}", json(&why))?,
            Err(Failure::Invariant(why)) => writeln!(out, "v {index} {}", json(&why))?,
        }
        let used = alloc::input_peak();
        if used > peak {
            peak = used;
            writeln!(out, "m {peak}")?;
        }
    }
    writeln!(out, "end")
}

fn json(text: &str) -> String {
    serde_json::to_string(text).expect("a string is JSON")
}
