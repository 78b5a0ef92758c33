//! `tracesynth._core`: the Python binding of the tracesynth crates.
//!
//! This is the only crate that knows about Python, and it is thin: each module converts
//! Python arguments to a domain crate's types, calls it, and converts the answer back. The
//! modules follow the Python API's areas, each adding its classes to the one flat module
//! `tracesynth._core` with a `register` function, so this file only assembles them:
//!
//! - `karel`: worlds, programs, runs; `synthesis`: problems, configurations, results;
//! - `dataset`: the benchmark datasets of every domain and their bench runners;
//! - `env`: the Karel envs and the vector-env core every domain's vector env shares;
//! - `robotball`: grid states, programs and envs, the continuous world and its driver;
//! - `prior`: HYSYNTH priors from LLM answers; `leaps`: the LEAPS tasks' evaluation;
//! - `sygus`: the SyGuS string problems, their sets, their terms' evaluation and bench runner;
//! - `sweep`: a bench run's units for other executors (Ray), its results writer, merging.
//!
//! Every entry point runs under `errors::guard`, so a Rust panic (a bug) arrives as a
//! `RuntimeError` naming it rather than unwinding into the interpreter; bad input arrives as
//! `ValueError` with the Rust error's message. Integer, text and path parameters go through
//! `args`, so that a bad value's error names its argument. `python/tracesynth/_core.pyi`
//! types all of it, and `tests/test_stubs.py` keeps the stubs and the real signatures true.

mod args;
mod dataset;
mod env;
mod errors;
mod karel;
mod leaps;
mod module;
mod pickle;
mod prior;
mod progress;
mod robotball;
mod sweep;
mod sygus;
mod synthesis;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    karel::register(m)?;
    synthesis::register(m)?;
    dataset::register(m)?;
    robotball::register(m)?;
    env::register(m)?;
    prior::register(m)?;
    leaps::register(m)?;
    sygus::register(m)?;
    sweep::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
