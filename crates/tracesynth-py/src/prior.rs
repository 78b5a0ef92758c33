//! HYSYNTH priors from Python: reading LLM answers, counting their rules per depth.

use crate::args::{PathArg, Text};
use crate::dataset::karel::PyDataset;
use crate::errors::{guard, value_error};
use crate::karel::program::{grammar, PyProgram};
use crate::module::register;
use crate::pickle::reduce_to;
use crate::sygus::set::PySygusSet;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::path::Path;
use tracesynth_engine::RuleCounts;
use tracesynth_grammar::Grammar;
use tracesynth_harness::{AnswerCounts, LlmSamples, ReadsAnswers};
use tracesynth_karel::{count_answers, read_answer, KarelGrammar, Reading};
use tracesynth_sygus::SygusProblem;

/// Rule counts per node depth for the HYSYNTH rows, from LLM answers (`count_answers`) or
/// given directly: `rows[d][r]` is how often rule `r` (named by `rules[r]`) was used at nodes
/// of depth `d + 1` (the root has depth 1, as `tracesynth_grammar`'s docs count it).
#[pyclass(module = "tracesynth._core", name = "PriorCounts", frozen, eq)]
#[derive(Clone, PartialEq)]
pub(crate) struct PyPriorCounts {
    grammar: String,
    /// The grammar's rule names, in count order: kept, since a SyGuS problem's grammar is
    /// its own and cannot be looked up by name as Karel's are.
    rules: Vec<String>,
    counts: AnswerCounts,
}

impl PyPriorCounts {
    fn of(grammar: &Grammar, counts: AnswerCounts) -> PyPriorCounts {
        PyPriorCounts {
            grammar: grammar.name().to_string(),
            rules: grammar.rules().iter().map(|r| r.name.clone()).collect(),
            counts,
        }
    }
}

impl PyPriorCounts {
    /// Counts given as rows over the rules `rules` of the grammar named `grammar`.
    fn given(rows: Vec<Vec<f64>>, grammar: String, rules: Vec<String>) -> PyResult<Self> {
        if let Some((d, row)) = rows
            .iter()
            .enumerate()
            .find(|(_, r)| r.len() != rules.len())
        {
            return Err(PyValueError::new_err(format!(
                "row {d} has {} counts; the {grammar} grammar has {} rules",
                row.len(),
                rules.len()
            )));
        }
        let counts =
            RuleCounts::from_rows(rows).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let counts = AnswerCounts {
            counts,
            answers: 0,
            parsed: 0,
        };
        Ok(PyPriorCounts {
            grammar,
            rules,
            counts,
        })
    }
}

#[pymethods]
impl PyPriorCounts {
    /// Counts given as rows (row `d` for node depth `d + 1`, the root's first; one entry per
    /// rule of `grammar`).
    #[new]
    #[pyo3(signature = (rows, grammar=Text::from("thesis")), text_signature = "(rows, grammar='thesis')")]
    fn new(rows: Vec<Vec<f64>>, grammar: Text) -> PyResult<PyPriorCounts> {
        let g = self::grammar(grammar.get("grammar")?)?;
        let names = g.grammar().rules().iter().map(|r| r.name.clone()).collect();
        PyPriorCounts::given(rows, g.name().to_string(), names)
    }

    /// The grammar the counts are over.
    #[getter]
    fn grammar(&self) -> String {
        self.grammar.clone()
    }

    /// The names of the grammar's rules, in count order.
    #[getter]
    fn rules(&self) -> Vec<String> {
        self.rules.clone()
    }

    /// The counts, row `d` for node depth `d + 1` (the root's row first).
    #[getter]
    fn rows(&self) -> Vec<Vec<f64>> {
        self.counts.counts.rows().to_vec()
    }

    /// How many answers were read (0 for counts given directly).
    #[getter]
    fn answers(&self) -> usize {
        self.counts.answers
    }

    /// How many of them held a program of the grammar.
    #[getter]
    fn parsed(&self) -> usize {
        self.counts.parsed
    }

    /// `parsed / answers` (0 without answers).
    #[getter]
    fn parse_rate(&self) -> f64 {
        self.counts.parse_rate()
    }

    /// Rebuilds counts from the parts `__reduce__` wrote (for pickle).
    #[staticmethod]
    #[pyo3(name = "_from_parts")]
    fn from_parts(
        rows: Vec<Vec<f64>>,
        grammar: String,
        rules: Vec<String>,
        answers: usize,
        parsed: usize,
    ) -> PyResult<PyPriorCounts> {
        let given = PyPriorCounts::given(rows, grammar, rules)?;
        let counts = AnswerCounts {
            answers,
            parsed,
            ..given.counts
        };
        Ok(PyPriorCounts { counts, ..given })
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let parts = (
            self.rows(),
            self.grammar.clone(),
            self.rules.clone(),
            self.answers(),
            self.parsed(),
        );
        reduce_to::<PyPriorCounts>(py, "_from_parts", parts)
    }

    fn __repr__(&self) -> String {
        format!(
            "PriorCounts(grammar={:?}, depths={}, answers={}, parsed={})",
            self.grammar,
            self.counts.counts.rows().len(),
            self.counts.answers,
            self.counts.parsed
        )
    }
}

/// The program in an LLM answer (fenced or not, with prose around it, names in the wrong
/// case...), or `None` when it holds none of the grammar.
#[pyfunction(name = "read_answer")]
#[pyo3(signature = (text, grammar=Text::from("thesis")), text_signature = "(text, grammar='thesis')")]
pub(crate) fn py_read_answer(text: Text, grammar: Text) -> PyResult<Option<PyProgram>> {
    let text = text.get("text")?;
    let g = self::grammar(grammar.get("grammar")?)?;
    guard(|| {
        Ok(match read_answer(text, &g) {
            Reading::Program(p) => Some(PyProgram::new(p, g.name().to_string())),
            Reading::Rules(_) => None,
        })
    })
}

/// Counts the rules of LLM answers per depth: a program's nodes at their depths, and for an
/// answer without one, the rules its words name, spread over depths 1 to 8.
#[pyfunction(name = "count_answers")]
#[pyo3(signature = (answers, grammar=Text::from("thesis")), text_signature = "(answers, grammar='thesis')")]
pub(crate) fn py_count_answers(answers: Vec<Text>, grammar: Text) -> PyResult<PyPriorCounts> {
    let answers = Text::get_all(&answers, "answers")?;
    let g = self::grammar(grammar.get("grammar")?)?;
    guard(|| {
        let counts = count_answers(answers, &g);
        Ok(PyPriorCounts::of(g.grammar(), counts))
    })
}

/// The counts of every problem of `dataset` (a Karel `Dataset` or a `SygusSet`) that a
/// samples file (JSONL of `problem` and `completions`) has answers for, by problem id (a
/// SyGuS problem's bare id), read in each problem's grammar; the same counts
/// `bench(prior_samples=...)` uses.
#[pyfunction(name = "prior_counts")]
pub(crate) fn py_prior_counts(
    py: Python<'_>,
    dataset: &Bound<'_, PyAny>,
    samples: PathArg,
) -> PyResult<Vec<(String, PyPriorCounts)>> {
    let samples = samples.get("samples")?;
    if let Ok(set) = dataset.cast::<PySygusSet>() {
        let problems: Vec<SygusProblem> =
            set.get().problems.iter().map(|p| p.inner.clone()).collect();
        return py.detach(|| guard(|| counts_by_problem(&problems, samples)));
    }
    let dataset = dataset
        .cast::<PyDataset>()
        .map_err(|_| PyTypeError::new_err("prior_counts takes a Dataset (Karel) or a SygusSet"))?;
    let problems = &dataset.get().inner.problems;
    py.detach(|| guard(|| counts_by_problem(problems, samples)))
}

/// The counts of every one of `problems` that the samples file at `samples` has answers for,
/// by problem id, each read by its domain's reader in its grammar: the
/// core of `prior_counts` for any domain.
pub(crate) fn counts_by_problem<P: ReadsAnswers>(
    problems: &[P],
    samples: &Path,
) -> PyResult<Vec<(String, PyPriorCounts)>> {
    let samples = LlmSamples::load(samples).map_err(value_error)?;
    problems
        .iter()
        .filter(|p| samples.answers(p.id()).is_some())
        .map(|p| {
            let counts = samples.counts(p).map_err(value_error)?;
            Ok((p.id().to_string(), PyPriorCounts::of(p.grammar(), counts)))
        })
        .collect()
}

/// The grammar as the CFG block of the thesis' prompt (Appendix A.1).
#[pyfunction(name = "grammar_cfg")]
pub(crate) fn py_grammar_cfg(grammar: Text) -> PyResult<String> {
    Ok(self::grammar(grammar.get("grammar")?)?.cfg())
}

/// The counts a `synthesize(prior=...)` argument stands for: `PriorCounts` over the problem's
/// grammar, or a list of answers counted in it.
pub(crate) fn counts_of(value: &Bound<'_, PyAny>, grammar: &KarelGrammar) -> PyResult<RuleCounts> {
    if let Ok(c) = value.cast::<PyPriorCounts>() {
        let c = c.get();
        if c.grammar != grammar.name() {
            return Err(PyValueError::new_err(format!(
                "the prior counts rules of the {} grammar; the problem is in {}",
                c.grammar,
                grammar.name()
            )));
        }
        return Ok(c.counts.counts.clone());
    }
    let answers: Vec<Text> = value.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(
            "prior must be PriorCounts or a list of answers (str)",
        )
    })?;
    let answers = Text::get_all(&answers, "prior")?;
    Ok(count_answers(answers, grammar).counts)
}

register!(
    /// Adds the prior classes and functions to the module.
    classes: [PyPriorCounts],
    functions: [py_read_answer, py_count_answers, py_prior_counts, py_grammar_cfg],
);
