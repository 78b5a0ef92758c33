//! Held-out worlds: what a benchmark keeps from the synthesizer to test whether a found
//! program transfers.
//!
//! A problem of any domain shows the synthesizer demonstrations and keeps back some input
//! worlds with the reference program's output on each ([`HeldOut`]). A found program
//! *transfers* on a held-out world when its run from the input finishes in that output; a
//! problem's transfer is the fraction of its held-out worlds on which it does
//! ([`transfer`]), and a problem without held-out worlds has none (`None`, not `0.0`: the
//! set measures nothing, which is not a failure).
//!
//! ```
//! use tracesynth_harness::{transfer, HeldOut};
//! let held_out = [HeldOut { input: 1, output: 2 }, HeldOut { input: 5, output: 7 }];
//! // A program that adds one: it ends in the output on the first world only.
//! assert_eq!(transfer(&held_out, |h| h.input + 1 == h.output), Some(0.5));
//! assert_eq!(transfer::<i32>(&[], |_| true), None);
//! ```

/// A held-out world and the reference program's output on it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeldOut<S> {
    /// The input world.
    pub input: S,
    /// The reference program's output.
    pub output: S,
}

/// The fraction of `held_out` on which `ends_in_output` holds (a program's run from the
/// input finishes in the output); `None` when there are no held-out worlds.
pub fn transfer<S>(
    held_out: &[HeldOut<S>],
    ends_in_output: impl FnMut(&&HeldOut<S>) -> bool,
) -> Option<f64> {
    if held_out.is_empty() {
        return None;
    }
    let hits = held_out.iter().filter(ends_in_output).count();
    Some(hits as f64 / held_out.len() as f64)
}
