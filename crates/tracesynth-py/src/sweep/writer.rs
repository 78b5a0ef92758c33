//! `ResultsWriter`: the one writer of a results file, for executors that run units elsewhere.
//!
//! An executor (Ray's, or a user's own) runs `BenchUnit`s wherever it likes and hands each
//! row back to the writer in the process that opened the file, which holds the file's lock
//! ([`ResultsFile`]), appends each row whole and flushed, skips a row whose unit the file
//! holds already (a retried task that finished twice) and reports progress after each.

use super::merge::row_of;
use crate::errors::value_error;
use crate::pickle::to_python;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::sync::Mutex;
use tracesynth_harness::{BenchRow, ResultsFile};

/// The open results file of a run, its lock held until `close()`.
#[pyclass(module = "tracesynth._core", name = "ResultsWriter", frozen)]
pub(crate) struct PyResultsWriter {
    state: Mutex<Option<Writing>>,
}

/// A writer's file and its progress.
struct Writing {
    file: ResultsFile,
    total: usize,
    solved: usize,
    progress: Option<Py<PyAny>>,
}

impl PyResultsWriter {
    /// The writer of `file`, whose run has `total` rows in all (those the file holds and
    /// those to come), reporting to `progress`, which is called at once.
    pub(crate) fn new(
        py: Python<'_>,
        file: ResultsFile,
        total: usize,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<PyResultsWriter> {
        let solved = file.rows().iter().filter(|r| r.solved).count();
        let writing = Writing {
            file,
            total,
            solved,
            progress,
        };
        writing.report(py)?;
        Ok(PyResultsWriter {
            state: Mutex::new(Some(writing)),
        })
    }

    /// The rows written, giving up the lock.
    pub(crate) fn finish(&self) -> PyResult<Vec<BenchRow>> {
        let writing = self.lock().take().ok_or_else(closed)?;
        Ok(writing.file.into_rows())
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Option<Writing>> {
        self.state
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

impl Writing {
    /// The progress callback and its arguments: rows done, rows in all, rows solved.
    fn progress_call(&self, py: Python<'_>) -> Option<(Py<PyAny>, (usize, usize, usize))> {
        let done = self.file.rows().len();
        (self.progress.as_ref()).map(|p| (p.clone_ref(py), (done, self.total, self.solved)))
    }

    fn report(&self, py: Python<'_>) -> PyResult<()> {
        match self.progress_call(py) {
            Some((progress, args)) => progress.call1(py, args).map(drop),
            None => Ok(()),
        }
    }
}

fn closed() -> PyErr {
    PyValueError::new_err("the results writer is closed")
}

#[pymethods]
impl PyResultsWriter {
    /// Opens `out` for writing, locked against other writers (`ValueError` naming the process
    /// that holds it), mending a torn last line.
    #[new]
    #[pyo3(signature = (out, *, progress=None))]
    fn open(
        py: Python<'_>,
        out: std::path::PathBuf,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<Self> {
        let file = ResultsFile::open(&out).map_err(value_error)?;
        let total = file.rows().len();
        PyResultsWriter::new(py, file, total, progress)
    }

    /// Appends `row` (a dict, as `BenchUnit.run` returns) unless the file holds its unit
    /// already; returns whether it was written.
    fn append(&self, py: Python<'_>, row: &Bound<'_, PyAny>) -> PyResult<bool> {
        let row = row_of(py, row)?;
        // The progress callback runs after the lock is let go: it may release the GIL, and
        // another thread that holds the GIL and waits on the lock would then never get it.
        let report = {
            let mut state = self.lock();
            let writing = state.as_mut().ok_or_else(closed)?;
            let solved = row.solved;
            if !writing.file.append(row).map_err(value_error)? {
                return Ok(false);
            }
            writing.solved += usize::from(solved);
            writing.total = writing.total.max(writing.file.rows().len());
            writing.progress_call(py)
        };
        if let Some((progress, args)) = report {
            progress.call1(py, args)?;
        }
        Ok(true)
    }

    /// Whether the file holds a row of the unit with this key (`BenchUnit.key`).
    fn holds(&self, key: &str) -> PyResult<bool> {
        Ok(self.lock().as_ref().ok_or_else(closed)?.file.holds(key))
    }

    /// Every row of the file, as dicts.
    fn rows(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let rows = self
            .lock()
            .as_ref()
            .ok_or_else(closed)?
            .file
            .rows()
            .to_vec();
        to_python(py, &rows)
    }

    /// Releases the lock; the writer takes no more rows.
    fn close(&self) {
        self.lock().take();
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    fn __exit__(
        &self,
        _kind: Option<&Bound<'_, PyAny>>,
        _value: Option<&Bound<'_, PyAny>>,
        _traceback: Option<&Bound<'_, PyAny>>,
    ) {
        self.close();
    }
}
