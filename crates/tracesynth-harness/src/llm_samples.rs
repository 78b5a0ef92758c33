//! LLM answers per problem, read from a samples file, for any domain: what HYSYNTH's prior
//! is counted from (thesis §5.1).
//!
//! The thesis prompts an LLM several times per problem with the examples, a description of
//! the task and the grammar, and reads the answers (§5.1). Prompting is done once, offline
//! (`tracesynth prior sample`); [`LlmSamples`] reads what it wrote, keyed by problem id, so
//! that a benchmark run reads answers instead of calling a model, and every domain whose
//! problems implement [`ReadsAnswers`] counts them the same way ([`LlmSamples::counts`]). A
//! run checks first that the file covers every problem it will run
//! ([`LlmSamples::check_coverage`]), so a missing problem is an error before any search, not
//! a row without its prior.

use crate::answers::{count_answers, AnswerCounts, ReadsAnswers};
use crate::error::{fail, BenchError};
use crate::hashing::fnv;
use crate::prior::PriorSource;
use crate::runner::BenchProblem;
use serde::Deserialize;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use tracesynth_engine::bounded_message;

/// How many missing problems a coverage error names.
const MISSING_NAMED: usize = 3;

/// LLM answers per problem, read from a samples file.
///
/// A samples file is JSONL, one line per problem: an object with `"problem"` (the problem's
/// id) and `"completions"` (the answers, as text). Other fields (`tracesynth prior sample`
/// writes the model, its parameters and the prompt's hash) are kept as they are but not
/// needed, so a file written by another tool works when it has these two. A problem may have
/// one line only: two sets of answers for it (another model, other parameters) are refused
/// rather than mixed. The row's [`PriorSource`] names the file, the models it names and a
/// digest of its bytes, so rows from another file never pass for these.
///
/// ```
/// use tracesynth_harness::LlmSamples;
/// let text = r#"{"problem": "d6-000", "model": "m", "completions": ["move", "```\nWHILE(frontIsClear, move)\n```"]}"#;
/// let samples = LlmSamples::from_jsonl(text, "samples.jsonl").unwrap();
/// assert_eq!(samples.answers("d6-000").unwrap().len(), 2);
/// assert!(LlmSamples::from_jsonl("{\"problem\": 3}", "bad.jsonl").unwrap_err().to_string().contains("bad.jsonl, line 1"));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct LlmSamples {
    source: PriorSource,
    answers: BTreeMap<String, Vec<String>>,
}

#[derive(Deserialize)]
struct SampleLine {
    problem: String,
    completions: Vec<String>,
    #[serde(default)]
    model: Option<String>,
}

impl LlmSamples {
    /// Reads a samples file.
    pub fn load(path: &Path) -> Result<LlmSamples, BenchError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| refuse(format!("cannot read samples {}: {e}", path.display())))?;
        let file = path.file_name().map_or_else(
            || path.display().to_string(),
            |f| f.to_string_lossy().into(),
        );
        LlmSamples::from_jsonl(&text, &file)
    }

    /// Reads samples from JSONL text; `file` names it in errors and rows.
    pub fn from_jsonl(text: &str, file: &str) -> Result<LlmSamples, BenchError> {
        let mut answers = BTreeMap::new();
        let mut lines_of = BTreeMap::new();
        let mut models = BTreeSet::new();
        for (i, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let at = |e: String| refuse(format!("{file}, line {}: {e}", i + 1));
            let line: SampleLine = serde_json::from_str(line).map_err(|e| {
                at(format!(
                    "not a sample line (an object with \"problem\" and \"completions\"): {e}"
                ))
            })?;
            if let Some(first) = lines_of.insert(line.problem.clone(), i + 1) {
                return Err(at(format!(
                    "problem {:?} already has answers on line {first}; keep one set of answers per problem in a file",
                    line.problem
                )));
            }
            models.extend(line.model);
            answers.insert(line.problem, line.completions);
        }
        Ok(LlmSamples {
            source: PriorSource::LlmSamples {
                file: file.to_string(),
                digest: format!("fnv1a64:{:016x}", fnv(text)),
                models: models.into_iter().collect(),
            },
            answers,
        })
    }

    /// The answers for a problem, if the file has any.
    pub fn answers(&self, problem: &str) -> Option<&[String]> {
        self.answers.get(problem).map(Vec::as_slice)
    }

    /// The prior as a row records it.
    pub fn source(&self) -> PriorSource {
        self.source.clone()
    }

    /// The ids of the problems the file has answers for.
    pub fn problems(&self) -> impl Iterator<Item = &str> {
        self.answers.keys().map(String::as_str)
    }

    /// The rule counts of `problem`'s answers, read in its grammar; an error naming the
    /// problem when the file has no answers for it.
    pub fn counts<P: ReadsAnswers + ?Sized>(
        &self,
        problem: &P,
    ) -> Result<AnswerCounts, BenchError> {
        let answers = self.answers(problem.id()).ok_or_else(|| {
            refuse(format!(
                "{} holds no answers for problem {:?}",
                self.source.label(),
                problem.id()
            ))
        })?;
        Ok(count_answers(problem, answers.iter().map(String::as_str)))
    }

    /// Refuses samples that miss some of `problems`, naming the first few missing.
    pub fn check_coverage<'a, P: BenchProblem + 'a>(
        &self,
        problems: impl IntoIterator<Item = &'a P>,
    ) -> Result<(), BenchError> {
        self.check_ids(problems.into_iter().map(P::id))
    }

    /// Refuses samples that miss some of the problems of `ids`, naming the first few missing.
    pub fn check_ids<'a>(&self, ids: impl IntoIterator<Item = &'a str>) -> Result<(), BenchError> {
        let ids: Vec<&str> = ids.into_iter().collect();
        let missing: Vec<&str> = (ids.iter().copied())
            .filter(|id| self.answers(id).is_none())
            .collect();
        if missing.is_empty() {
            return Ok(());
        }
        Err(refuse(format!(
            "{} holds no answers for {} of the {} problems (first: {})",
            self.source.label(),
            missing.len(),
            ids.len(),
            missing[..missing.len().min(MISSING_NAMED)].join(", ")
        )))
    }
}

/// The error for a samples file or problem, bounded ([`bounded_message`]) since it quotes
/// problem ids and JSON from the file.
fn refuse(message: String) -> BenchError {
    fail(bounded_message(message))
}
