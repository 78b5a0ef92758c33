//! `merge_results`: several results files (shards of a sweep, runs on several machines) into
//! one, each unit once ([`tracesynth_harness::merge`]).

use crate::errors::{guard, value_error};
use crate::pickle::to_python;
use pyo3::prelude::*;
use std::path::PathBuf;
use tracesynth_harness::{merge, read_rows, ResultsFile};

/// Merges the rows of `inputs` (results files, in order) and returns `(rows, duplicates)`:
/// every unit's first row, and how many rows were dropped as duplicates of an earlier one
/// (same unit, same outcome, only the wall time differing). Rows of one unit that disagree
/// on anything else are a `ValueError` naming both files. With `out`, the merged rows are
/// also appended to that file (locked, resumed: rows it holds already count as earlier rows),
/// which may be one of the inputs.
#[pyfunction(name = "merge_results")]
#[pyo3(signature = (inputs, out=None))]
pub(crate) fn py_merge_results(
    py: Python<'_>,
    inputs: Vec<PathBuf>,
    out: Option<PathBuf>,
) -> PyResult<(Py<PyAny>, usize)> {
    let merged = py.detach(|| {
        guard(|| {
            let mut rows = Vec::new();
            let mut from = Vec::new();
            let mut file = out
                .as_deref()
                .map(ResultsFile::open)
                .transpose()
                .map_err(value_error)?;
            if let (Some(file), Some(path)) = (&file, &out) {
                rows.extend(file.rows().iter().cloned());
                from.extend(std::iter::repeat_n(path.clone(), file.rows().len()));
            }
            for input in inputs.iter().filter(|i| Some(*i) != out.as_ref()) {
                let read = read_rows(input).map_err(value_error)?;
                from.extend(std::iter::repeat_n(input.clone(), read.len()));
                rows.extend(read);
            }
            let merged = merge(rows, |i| from[i].display().to_string()).map_err(value_error)?;
            if let Some(file) = &mut file {
                for row in &merged.rows {
                    if !file.holds(&row.key()) {
                        file.append(row.clone()).map_err(value_error)?;
                    }
                }
            }
            Ok(merged)
        })
    })?;
    Ok((to_python(py, &merged.rows)?, merged.duplicates))
}
