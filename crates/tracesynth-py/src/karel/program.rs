//! `Program`: a Karel program of a named grammar, parsed or drawn at random.

use crate::args::{Int, Text};
use crate::errors::{guard, value_error};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use tracesynth_karel::{parse, random_program, KarelGrammar, KarelProgram, Op, Semantics};

/// A grammar by name (`"thesis"`, `"karel"`/`"standard"`, `"karel-for-synthesis"`).
pub(crate) fn grammar(name: &str) -> PyResult<KarelGrammar> {
    KarelGrammar::by_name(name).map_err(value_error)
}

/// A semantics preset by name.
pub(crate) fn semantics(name: &str) -> PyResult<Semantics> {
    Semantics::by_name(name).map_err(value_error)
}

/// A Karel program of a named grammar. `str(p)` is the thesis syntax.
#[pyclass(module = "tracesynth._core", name = "Program", frozen, eq, hash)]
#[derive(Clone, PartialEq, Eq, Hash)]
pub(crate) struct PyProgram {
    pub(crate) inner: KarelProgram,
    pub(crate) grammar: String,
    /// The program's flat code, compiled once so that `run` does not compile per call.
    pub(crate) code: Vec<Op>,
}

impl PyProgram {
    pub(crate) fn new(inner: KarelProgram, grammar: String) -> PyProgram {
        PyProgram {
            code: inner.compile(),
            inner,
            grammar,
        }
    }
}

#[pymethods]
impl PyProgram {
    /// The name of the grammar the program was parsed in.
    #[getter]
    fn grammar(&self) -> String {
        self.grammar.clone()
    }

    /// The program in the token syntax of the `karel` packages (`DEF run m( ... m)`).
    fn to_tokens(&self) -> String {
        self.inner.to_tokens()
    }

    /// Number of nodes of the program's grammar tree.
    #[getter]
    fn size(&self) -> PyResult<usize> {
        guard(|| Ok(self.tree()?.size()))
    }

    /// Depth of the program's grammar tree: the number of nodes on its longest root-to-leaf
    /// path, as the thesis and Herb.jl count it (`tracesynth_grammar`'s docs define it).
    #[getter]
    fn depth(&self) -> PyResult<usize> {
        guard(|| Ok(self.tree()?.depth()))
    }

    fn __str__(&self) -> String {
        self.inner.to_string()
    }

    fn __repr__(&self) -> String {
        format!(
            "parse({:?}, grammar={:?})",
            self.inner.to_string(),
            self.grammar
        )
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let module = py.import("tracesynth._core")?;
        let args = (self.inner.to_string(), self.grammar.clone()).into_pyobject(py)?;
        Ok((module.getattr("parse")?, args))
    }
}

impl PyProgram {
    fn tree(&self) -> PyResult<tracesynth_grammar::Program> {
        grammar(&self.grammar)?
            .to_tree(&self.inner)
            .map_err(value_error)
    }
}

/// Parses a program in the thesis syntax or the token syntax (detected by a leading `DEF`)
/// and checks it against `grammar` (`"thesis"`, `"karel"`/`"standard"`, `"karel-for-synthesis"`).
#[pyfunction(name = "parse")]
#[pyo3(signature = (text, grammar=Text::from("thesis")), text_signature = "(text, grammar='thesis')")]
pub(crate) fn py_parse(text: Text, grammar: Text) -> PyResult<PyProgram> {
    let (text, grammar) = (text.get("text")?, grammar.get("grammar")?);
    guard(|| {
        let g = self::grammar(grammar)?;
        let inner = parse(text, &g).map_err(value_error)?;
        Ok(PyProgram::new(inner, g.name().to_string()))
    })
}

/// A seeded random program of the grammar of depth at most `max_depth` (a leaf has depth 1;
/// see `tracesynth_grammar`'s docs).
#[pyfunction(name = "random_program")]
#[pyo3(signature = (grammar=Text::from("thesis"), max_depth=Int::Value(8), seed=Int::Value(0)), text_signature = "(grammar='thesis', max_depth=8, seed=0)")]
pub(crate) fn py_random_program(grammar: Text, max_depth: Int, seed: Int) -> PyResult<PyProgram> {
    let grammar = grammar.get("grammar")?;
    let (max_depth, seed) = (max_depth.get("max_depth")?, seed.get("seed")?);
    guard(|| {
        let g = self::grammar(grammar)?;
        let inner = random_program(&g, max_depth, seed).map_err(value_error)?;
        Ok(PyProgram::new(inner, g.name().to_string()))
    })
}
