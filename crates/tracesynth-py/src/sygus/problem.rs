//! `SygusProblem`: one function to synthesize from input/output examples, in Python.

use crate::args::Text;
use crate::errors::{guard, value_error};
use crate::pickle::reduce_to;
use crate::sygus::value::{self, to_python};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::sync::Arc;
use tracesynth_sygus::{evaluate, parse_term, SygusProblem};

/// An example in Python: its inputs, one per parameter, and its output.
type Example<'py> = (Vec<Bound<'py, PyAny>>, Bound<'py, PyAny>);

/// A SyGuS programming-by-example problem: a function (`function`, its `params` and return
/// `sort`), its grammar, its input/output `examples` (as `str`, `int` and `bool` values),
/// and the `semantics` its terms are evaluated under. It pickles as the text it was read from.
#[pyclass(module = "tracesynth._core", name = "SygusProblem", frozen, eq)]
#[derive(Clone)]
pub(crate) struct PySygusProblem {
    pub(crate) inner: SygusProblem,
    /// The SyGuS-IF text the problem was read from.
    pub(crate) source: Arc<str>,
}

impl PartialEq for PySygusProblem {
    /// Two problems are equal when read from the same text under the same id and semantics.
    fn eq(&self, other: &PySygusProblem) -> bool {
        self.source == other.source
            && self.inner.id == other.inner.id
            && self.inner.semantics == other.inner.semantics
    }
}

impl PySygusProblem {
    /// The problem `text` (SyGuS-IF) holds, named `id`, under `semantics`.
    pub(crate) fn read(text: Arc<str>, id: &str, semantics: &Text) -> PyResult<PySygusProblem> {
        let semantics = value::semantics(semantics)?;
        let inner = guard(|| SygusProblem::from_sl(&text, id, semantics).map_err(value_error))?;
        Ok(PySygusProblem {
            inner,
            source: text,
        })
    }
}

#[pymethods]
impl PySygusProblem {
    /// Reads a problem from its SyGuS-IF text; `ValueError` with line and column for text it
    /// cannot read.
    #[staticmethod]
    #[pyo3(signature = (text, id, semantics=Text::from("smtlib")), text_signature = "(text, id, semantics='smtlib')")]
    fn from_sl(text: Text, id: Text, semantics: Text) -> PyResult<PySygusProblem> {
        let text: Arc<str> = text.get("text")?.into();
        PySygusProblem::read(text, id.get("id")?, &semantics)
    }

    /// The problem's id: its file's name without `.sl`.
    #[getter]
    fn id(&self) -> String {
        self.inner.id.clone()
    }

    /// The name of the function to synthesize.
    #[getter]
    fn function(&self) -> String {
        self.inner.function.clone()
    }

    /// The function's parameters: `(name, sort)` pairs, sorts named `String`, `Int`, `Bool`.
    #[getter]
    fn params(&self) -> Vec<(String, &'static str)> {
        (self.inner.params.iter())
            .map(|(name, sort)| (name.clone(), sort.name()))
            .collect()
    }

    /// The function's return sort.
    #[getter]
    fn sort(&self) -> &'static str {
        self.inner.sort.name()
    }

    /// The semantics its terms are evaluated under: `"smtlib"` or `"thesis"`.
    #[getter]
    fn semantics(&self) -> &'static str {
        self.inner.semantics.name()
    }

    /// The examples: `(inputs, output)` pairs, `inputs` a list with one value per parameter.
    #[getter]
    fn examples<'py>(&self, py: Python<'py>) -> PyResult<Vec<Example<'py>>> {
        (self.inner.examples.iter())
            .map(|e| {
                let inputs = (e.inputs.iter())
                    .map(|v| to_python(py, v))
                    .collect::<PyResult<_>>()?;
                Ok((inputs, to_python(py, &e.output)?))
            })
            .collect()
    }

    /// The SyGuS-IF text the problem was read from.
    #[getter]
    fn source(&self) -> &str {
        &self.source
    }

    /// The `synth-fun` command as the file writes it: the function's signature and grammar,
    /// what the thesis' prompt (Appendix A.2) shows as `[GRAMMAR]`.
    #[getter]
    fn grammar_text(&self) -> String {
        synth_fun(&self.source).to_string()
    }

    /// Whether the term `term` (SMT-LIB text over the parameters) gives each example's output
    /// under the problem's semantics, one `bool` per example (an evaluation that fails does
    /// not); `ValueError` with line and column for a term that does not parse or type-check.
    fn check(&self, py: Python<'_>, term: Text) -> PyResult<Vec<bool>> {
        let text = term.get("term")?;
        py.detach(|| {
            guard(|| {
                let term = parse_term(text, &self.inner.params).map_err(value_error)?;
                Ok((self.inner.examples.iter())
                    .map(|e| {
                        evaluate(&term, &e.inputs, self.inner.semantics).as_ref() == Ok(&e.output)
                    })
                    .collect())
            })
        })
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let args = (&*self.source, &self.inner.id, self.inner.semantics.name());
        reduce_to::<PySygusProblem>(py, "from_sl", args)
    }

    fn __repr__(&self) -> String {
        format!(
            "SygusProblem({:?}, {} examples, semantics={:?})",
            self.inner.id,
            self.inner.examples.len(),
            self.inner.semantics.name()
        )
    }
}

/// The `(synth-fun ...)` command of a SyGuS-IF text that has been read (so it has one, with
/// balanced parentheses): from its opening parenthesis to the one that closes it, skipping
/// string literals (where `""` is an escaped quote, which toggling on every `"` handles).
fn synth_fun(text: &str) -> &str {
    let Some(start) = text.find("(synth-fun") else {
        return "";
    };
    let (mut depth, mut quoted) = (0usize, false);
    for (i, c) in text[start..].char_indices() {
        match c {
            '"' => quoted = !quoted,
            '(' if !quoted => depth += 1,
            ')' if !quoted => {
                depth -= 1;
                if depth == 0 {
                    return &text[start..=start + i];
                }
            }
            _ => {}
        }
    }
    &text[start..]
}

/// `problem`'s id as the bench rows name it: qualified by its semantics.
pub(crate) fn row_id(problem: &SygusProblem) -> String {
    format!("{}/{}", problem.semantics.name(), problem.id)
}
