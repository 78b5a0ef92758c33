//! SyGuS string problems from Python: the thesis' second benchmark.
//!
//! `tracesynth_sygus` reads the SyGuS-IF files of the 2019 PBE strings track, evaluates their
//! terms under two semantics (SMT-LIB's, and the thesis' interpreter's) and searches their
//! grammars with the engine. What Python sees of it is small and mirrors the Karel datasets:
//!
//! - [`set`]: `SygusSet`, the shipped 100 problems (`euphony`) or a folder of `.sl` files;
//! - [`problem`]: `SygusProblem`, one function to synthesize from input/output examples;
//! - [`value`]: SyGuS values as Python `str`, `int` and `bool`, and `sygus_evaluate`;
//! - [`bench`]: `sygus_bench`, the resumable runner, with the keywords of every bench.
//!
//! A problem keeps the text it was read from, so that it pickles as that text and shows its
//! grammar to an LLM as the file has it.

pub(crate) mod bench;
pub(crate) mod problem;
pub(crate) mod set;
pub(crate) mod value;

use crate::module::register;

register!(
    /// Adds the SyGuS classes and functions to the module.
    classes: [set::PySygusSet, problem::PySygusProblem],
    functions: [value::py_sygus_evaluate, bench::py_sygus_bench],
);
