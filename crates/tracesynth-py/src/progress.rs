//! Progress displays from Python for long Rust work. `progress=True` is the package's tqdm
//! display (a class of `tracesynth.progress`), `False` none, or any callable. Rust calls it
//! from the loop doing the work, taking the GIL for the call only; the display's first error
//! is kept and raised when the work ends, so a display that fails never leaves the work
//! halfway (a bench's results file, say) in a state a rerun could not resume from.

use crate::errors::{guard, value_error};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use std::fmt;
use std::sync::Mutex;
use tracesynth_harness::GenerationProgress;

/// A progress display, called with three counts, and the first error it raised.
pub(crate) struct Display {
    display: Option<Py<PyAny>>,
    failed: Mutex<Option<PyErr>>,
}

impl Display {
    /// The display `progress` asks for: for `True`, a new `tracesynth.progress.<class>`;
    /// `takes` names the counts a callable is called with, for the error.
    pub(crate) fn asked(
        py: Python<'_>,
        progress: &Bound<'_, PyAny>,
        class: &str,
        takes: &str,
    ) -> PyResult<Display> {
        let display = if let Ok(on) = progress.extract::<bool>() {
            match on {
                true => Some((py.import("tracesynth.progress")?.getattr(class)?.call0()?).unbind()),
                false => None,
            }
        } else if progress.is_callable() {
            Some(progress.clone().unbind())
        } else {
            return Err(PyTypeError::new_err(format!(
                "progress must be True, False or a callable taking {takes}"
            )));
        };
        Ok(Display::of(display))
    }

    /// A display already chosen, or none.
    pub(crate) fn of(display: Option<Py<PyAny>>) -> Display {
        Display {
            display,
            failed: Mutex::new(None),
        }
    }

    /// The display itself, for work that calls it with the GIL held.
    pub(crate) fn into_callable(self) -> Option<Py<PyAny>> {
        self.display
    }

    /// Shows `counts`, taking the GIL; an error is kept for [`Display::around`] to raise.
    pub(crate) fn show(&self, counts: (usize, usize, u64)) {
        let Some(display) = &self.display else {
            return;
        };
        Python::attach(|py| {
            if let Err(e) = display.call1(py, counts) {
                (self.failed.lock().expect("no panic under this lock")).get_or_insert(e);
            }
        });
    }

    /// Runs `work`, which shows its progress here, with the GIL released and panics caught;
    /// its error is a `ValueError`, unless the display raised first: then the display's
    /// first error.
    pub(crate) fn around<T: Send, E: fmt::Display>(
        self,
        py: Python<'_>,
        work: impl FnOnce(&Display) -> Result<T, E> + Send,
    ) -> PyResult<T> {
        let result = py.detach(|| guard(|| work(&self).map_err(value_error)));
        match self.failed.into_inner().expect("no panic under this lock") {
            Some(e) => Err(e),
            None => result,
        }
    }
}

/// Runs `work` (a generator) with the GIL released and panics caught, its progress shown on
/// the display `progress` asks for (`None` or `False`: none; `True`: a
/// `tracesynth.progress.GenerationProgress`), called with `(found, total, attempts)`; its
/// error is a `ValueError`.
pub(crate) fn generating<T: Send, E: fmt::Display>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce(&dyn Fn(GenerationProgress)) -> Result<T, E> + Send,
) -> PyResult<T> {
    let takes = "(found, total, attempts)";
    let display = match progress {
        Some(p) => Display::asked(py, p, "GenerationProgress", takes)?,
        None => Display::of(None),
    };
    display.around(py, |d| work(&|p| d.show((p.found, p.total, p.attempts))))
}
