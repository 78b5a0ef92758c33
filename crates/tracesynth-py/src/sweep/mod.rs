//! Sweeps beyond one process: the units of a bench run as objects an executor can ship
//! (`BenchUnit`), the one writer of their results file (`ResultsWriter`), and merging
//! result rows (`merge_rows`). `run` is the part of every
//! domain's bench function after its arguments are read.

pub(crate) mod merge;
pub(crate) mod run;
pub(crate) mod unit;
pub(crate) mod writer;

use crate::module::register;

register!(
    /// Adds the sweep classes and `merge_rows` to the module.
    classes: [unit::PyBenchUnit, writer::PyResultsWriter],
    functions: [merge::py_merge_rows],
);
