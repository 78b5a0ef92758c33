//! The fuzz suite of tracesynth: seeded, grammar-aware inputs for every parser and reader,
//! run in worker processes that the driver restarts, so that every kind of failure is found
//! and named by the line that replays it.
//!
//! - [`targets`]: what is read and which invariants a successful read must keep (print and
//!   re-parse gives the same program, a world written reads back the same, a run stays inside
//!   its world and its budget, an error message is short).
//! - [`input`]: input `index` of a target under a seed, always the same: a valid input from
//!   the target's generator (random programs of the grammars, random worlds, pieces of the
//!   shipped files under `envs/`), then, for seven inputs in eight, mutations of its
//!   characters, tokens or JSON values ([`mutate`]).
//! - [`run_input`]: one input on a thread of [`STACK_SIZE`], panics caught; [`alloc`]
//!   counts its allocations and aborts the worker before one takes it over
//!   [`alloc::MAX_INPUT_ALLOCATION`].
//! - [`campaign`]: the driver; a worker that dies (a signal, an abort, the allocation bound)
//!   or hangs past its time limit is a finding at the input it was reading, and a new worker
//!   goes on from the next one.

#![deny(missing_docs)]

pub mod alloc;
pub mod campaign;
pub mod mutate;
pub mod targets;
mod worker;

pub use campaign::{run_campaign, Campaign, Finding, Kind, TargetSummary};
pub use targets::{by_name, self_checks, Seed, Target};
pub use worker::{run_worker, WorkerArgs};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::panic::AssertUnwindSafe;

/// The stack of the thread that reads inputs: 2 MiB, Rust's default for spawned threads
/// (rayon's workers and `std::thread::spawn` get it), the smallest stack a reader of
/// tracesynth runs on, where the main thread has 8 MiB.
pub const STACK_SIZE: usize = 2 << 20;

/// Input `index` of `target` under `seed`: the same text on every run and platform.
pub fn input(target: &Target, seed: u64, index: u64) -> String {
    let salt = target.name.bytes().fold(0u64, |h, b| {
        h.rotate_left(5) ^ u64::from(b).wrapping_mul(0x100_0000_01b3)
    });
    let stream = tracesynth_grammar::stream_seed(seed ^ salt, 0, index);
    let mut rng = ChaCha8Rng::seed_from_u64(stream);
    let valid = (target.valid)(&mut rng);
    let unmutated = rng.random_ratio(1, 8);
    match valid {
        Seed::Text(text) if unmutated => text,
        Seed::Json(value) if unmutated => value.to_string(),
        Seed::Text(text) => {
            let splice = match (target.valid)(&mut rng) {
                Seed::Text(t) => t,
                Seed::Json(v) => v.to_string(),
            };
            mutate::mutate_text(&mut rng, &text, &splice)
        }
        Seed::Json(mut value) => {
            if rng.random_ratio(3, 4) {
                mutate::mutate_json(&mut rng, &mut value);
                value.to_string()
            } else {
                mutate::mutate_text(&mut rng, &value.to_string(), "")
            }
        }
    }
}

/// How one input went wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Failure {
    /// The target panicked, with this message.
    Panic(String),
    /// The input read, but broke an invariant.
    Invariant(String),
}

/// Reads `text` with `target` on the current thread, panics caught (silence them with
/// [`quiet_panics`]).
pub fn check(target: &Target, text: &str) -> Result<(), Failure> {
    match std::panic::catch_unwind(AssertUnwindSafe(|| (target.check)(text))) {
        Ok(Ok(())) => Ok(()),
        Ok(Err(why)) => Err(Failure::Invariant(why)),
        Err(payload) => Err(Failure::Panic(panic_message(payload.as_ref()))),
    }
}

/// Runs `work` on a fresh thread of [`STACK_SIZE`] and returns its result.
pub fn on_small_stack<T: Send + 'static>(work: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .name("tracesynth-fuzz-input".into())
        .stack_size(STACK_SIZE)
        .spawn(work)
        .expect("a thread for the inputs")
        .join()
        .unwrap_or_else(|payload| std::panic::resume_unwind(payload))
}

/// Input `index` of `target` under `seed`, read on a thread of [`STACK_SIZE`].
pub fn run_input(target: &'static Target, seed: u64, index: u64) -> Result<(), Failure> {
    on_small_stack(move || check(target, &input(target, seed, index)))
}

/// Stops panics from printing: a caught panic is reported as a finding, with its message.
pub fn quiet_panics() {
    std::panic::set_hook(Box::new(|_| {}));
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".into()
    }
}

/// The command line that replays input `index` of `target` under `seed`.
pub fn replay_line(target: &str, seed: u64, index: u64) -> String {
    format!("tracesynth-fuzz --target {target} --seed {seed} --index {index}")
}
