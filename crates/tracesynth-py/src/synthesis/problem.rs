//! `Problem`: a synthesis problem over Karel worlds, and the `match` argument every problem
//! takes.

use crate::args::Text;
use crate::karel::program::{grammar, semantics};
use crate::karel::world::PyWorld;
use crate::pickle::{from_json, reduce_to, to_json};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use tracesynth_engine::{Example, MatchMode, Problem};
use tracesynth_karel::{KarelDomain, World};

/// A synthesis problem over Karel worlds: demonstrations and how a program must match them.
#[pyclass(module = "tracesynth._core", name = "Problem", frozen)]
pub(crate) struct PyProblem {
    pub(crate) domain: KarelDomain,
    pub(crate) problem: Problem<World>,
}

/// A `match` argument: `"exact"`, `"output"` or `"prefix"`.
pub(crate) fn match_mode(name: &Text) -> PyResult<MatchMode> {
    match name.get("match")? {
        "exact" => Ok(MatchMode::Exact),
        "output" => Ok(MatchMode::Output),
        "prefix" => Ok(MatchMode::Prefix),
        _ => Err(PyValueError::new_err(format!(
            "match must be \"exact\", \"output\" or \"prefix\", got {name:?}"
        ))),
    }
}

type PyExample<'py> = (
    Bound<'py, PyWorld>,
    Vec<Bound<'py, PyWorld>>,
    Bound<'py, PyWorld>,
);

#[pymethods]
impl PyProblem {
    /// `examples`: `(input_world, trace, output_world)` triples, the trace a list of worlds
    /// from the input to the output (the thesis' trace). `match` is `"exact"` (output and
    /// whole trace), `"output"` (output only; the trace guides Probe) or `"prefix"` (the run
    /// passes through the whole trace, whatever it does after: demonstrations an env cut
    /// short when its task ended).
    #[new]
    #[pyo3(signature = (examples, grammar=Text::from("thesis"), semantics=Text::from("thesis"), r#match=Text::from("exact")), text_signature = "(examples, grammar='thesis', semantics='thesis', match='exact')")]
    fn new(
        examples: Vec<PyExample<'_>>,
        grammar: Text,
        semantics: Text,
        r#match: Text,
    ) -> PyResult<PyProblem> {
        let domain = KarelDomain {
            grammar: self::grammar(grammar.get("grammar")?)?,
            semantics: self::semantics(semantics.get("semantics")?)?,
        };
        let mode = match_mode(&r#match)?;
        if examples.is_empty() {
            return Err(PyValueError::new_err(
                "a problem needs at least one example",
            ));
        }
        let examples = examples
            .iter()
            .enumerate()
            .map(|(i, (input, trace, output))| {
                let trace: Vec<World> = trace.iter().map(|w| w.get().inner.clone()).collect();
                let (input, output) = (input.get().inner.clone(), output.get().inner.clone());
                if trace.first() != Some(&input) || trace.last() != Some(&output) {
                    return Err(PyValueError::new_err(format!(
                        "example {i}: the trace must start with the input world and end with the output world"
                    )));
                }
                Ok(Example { input, trace, output })
            })
            .collect::<PyResult<Vec<_>>>()?;
        Ok(PyProblem {
            domain,
            problem: Problem::new(examples, mode),
        })
    }

    /// The grammar programs are searched in.
    #[getter]
    fn grammar(&self) -> String {
        self.domain.grammar.name().to_string()
    }

    /// Rebuilds a problem from the parts `__reduce__` wrote (for pickle): the grammar's name,
    /// the semantics' JSON and the problem's JSON.
    #[staticmethod]
    #[pyo3(name = "_from_json")]
    fn from_json(grammar: Text, semantics: Text, problem: Text) -> PyResult<PyProblem> {
        Ok(PyProblem {
            domain: KarelDomain {
                grammar: self::grammar(grammar.get("grammar")?)?,
                semantics: self::from_json(semantics.get("semantics")?, "semantics JSON")?,
            },
            problem: self::from_json(problem.get("problem")?, "problem JSON")?,
        })
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let parts = (
            self.grammar(),
            to_json(&self.domain.semantics)?,
            to_json(&self.problem)?,
        );
        reduce_to::<PyProblem>(py, "_from_json", parts)
    }

    fn __eq__(&self, other: &PyProblem) -> bool {
        self.domain.grammar.name() == other.domain.grammar.name()
            && self.domain.semantics == other.domain.semantics
            && self.problem == other.problem
    }

    /// The semantics candidates run under.
    #[getter]
    fn semantics(&self) -> String {
        self.domain.semantics.name.clone()
    }

    fn __len__(&self) -> usize {
        self.problem.examples.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Problem({} examples, grammar={:?}, semantics={:?}, match={:?})",
            self.problem.examples.len(),
            self.grammar(),
            self.semantics(),
            format!("{:?}", self.problem.match_mode).to_lowercase()
        )
    }
}
