//! Sweeps beyond one process: the units of a bench run as objects an executor can ship
//! (`BenchUnit`), the one writer of their results file (`ResultsWriter`), and merging
//! results files or rows (`merge_results`, `merge_rows`). `run` is the part of every domain's bench function after
//! its arguments are read.

pub(crate) mod merge;
pub(crate) mod run;
pub(crate) mod unit;
pub(crate) mod writer;

use pyo3::prelude::*;

/// Adds the sweep classes, `merge_results` and `merge_rows` to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<unit::PyBenchUnit>()?;
    m.add_class::<writer::PyResultsWriter>()?;
    m.add_function(wrap_pyfunction!(merge::py_merge_results, m)?)?;
    m.add_function(wrap_pyfunction!(merge::py_merge_rows, m)?)?;
    Ok(())
}
