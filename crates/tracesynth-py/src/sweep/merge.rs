//! Merging results: `merge_rows` over rows Python read (from plain or gzipped files: the
//! shards of a sweep, runs on several machines, a report's inputs) by the one rule of
//! [`tracesynth_harness::merge`]: each unit once, exact duplicates dropped and counted,
//! conflicting rows of one unit refused. `tracesynth.merge` reads the files and writes a
//! merged one through the `ResultsWriter`, so a file is merged one way only.

use crate::errors::{guard, value_error};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyList;
use std::collections::HashSet;
use tracesynth_harness::{merge, BenchRow};

/// A row dict (as `BenchUnit.run` returns and a results file holds) as the harness's row.
pub(crate) fn row_of(py: Python<'_>, row: &Bound<'_, PyAny>) -> PyResult<BenchRow> {
    let text: String = py
        .import("json")?
        .call_method1("dumps", (row,))?
        .extract()?;
    serde_json::from_str(&text).map_err(|e| PyValueError::new_err(format!("not a result row: {e}")))
}

/// Merges `rows` (dicts, the rows of several files one after another) and returns
/// `(rows, duplicates)`: every unit's first row, the very dict given (a row read back through
/// Rust's float parser may differ in a last digit), and how many rows were dropped as
/// duplicates of an earlier one (same unit, same outcome, only the wall time differing). Rows of one
/// unit that disagree on anything else are a `ValueError` naming the unit and, from
/// `sources` (one name per row, such as the file it came from), where both came from.
#[pyfunction(name = "merge_rows")]
#[pyo3(signature = (rows, sources=None))]
pub(crate) fn py_merge_rows(
    py: Python<'_>,
    rows: Vec<Bound<'_, PyAny>>,
    sources: Option<Vec<String>>,
) -> PyResult<(Py<PyAny>, usize)> {
    if let Some(sources) = &sources {
        if sources.len() != rows.len() {
            return Err(PyValueError::new_err(format!(
                "sources has {} names but there are {} rows",
                sources.len(),
                rows.len()
            )));
        }
    }
    let read = (rows.iter().enumerate())
        .map(|(i, row)| {
            row_of(py, row).map_err(|e| {
                PyValueError::new_err(format!("{}: {}", name(&sources, i), e.value(py)))
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    let keys: Vec<String> = read.iter().map(BenchRow::key).collect();
    let merged = py.detach(|| guard(|| merge(read, |i| name(&sources, i)).map_err(value_error)))?;
    let mut seen = HashSet::new();
    let kept: Vec<_> = (rows.into_iter().zip(&keys))
        .filter(|(_, key)| seen.insert(key.as_str()))
        .map(|(row, _)| row)
        .collect();
    debug_assert_eq!(
        kept.len(),
        merged.rows.len(),
        "merge keeps each unit's first row"
    );
    Ok((
        PyList::new(py, kept)?.into_any().unbind(),
        merged.duplicates,
    ))
}

/// Where row `i` came from: its source, or its position.
fn name(sources: &Option<Vec<String>>, i: usize) -> String {
    match sources {
        Some(sources) => sources[i].clone(),
        None => format!("row {}", i + 1),
    }
}
