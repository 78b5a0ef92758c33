//! The prior a benchmark run's HYSYNTH rows take, for any domain whose problems read LLM
//! answers: an LLM's answers from a samples file ([`LlmSamples`]), or offline the stand-in
//! prior ([`StandInPrior`]), which is not an LLM.
//!
//! Both give per-problem rule counts per depth, the statistics HYSYNTH builds its
//! probabilistic grammar from (thesis §3.3, §5.1.1); a [`Prior`] is the choice between them
//! as one [`BenchPrior`], so a domain's command line and bindings take either without caring
//! which. Before a run, [`Prior::check_coverage`] refuses samples that miss a problem.

use crate::answers::ReadsAnswers;
use crate::error::BenchError;
use crate::llm_samples::LlmSamples;
use crate::prior::{BenchPrior, PriorSource};
use crate::runner::BenchProblem;
use crate::stand_in::StandInPrior;
use tracesynth_engine::RuleCounts;

/// A prior for the HYSYNTH rows: per problem, rule counts per depth.
#[derive(Clone, Debug, PartialEq)]
pub enum Prior {
    /// Random edits of the reference program; not an LLM.
    StandIn(StandInPrior),
    /// An LLM's answers, read from a samples file.
    Llm(LlmSamples),
}

impl Prior {
    /// The prior as a row records it.
    pub fn source(&self) -> PriorSource {
        match self {
            Prior::StandIn(p) => p.source(),
            Prior::Llm(s) => s.source(),
        }
    }

    /// The rule counts for `problem`, and the share of its answers that parsed (LLM samples
    /// only).
    pub fn counts<P: ReadsAnswers>(
        &self,
        problem: &P,
    ) -> Result<(RuleCounts, Option<f64>), BenchError> {
        match self {
            Prior::StandIn(p) => p.counts(problem).map(|c| (c, None)),
            Prior::Llm(s) => s.counts(problem).map(|c| {
                let rate = c.parse_rate();
                (c.counts, Some(rate))
            }),
        }
    }

    /// Refuses LLM samples that miss some of `problems` ([`LlmSamples::check_coverage`]);
    /// the stand-in prior covers every problem it can edit.
    pub fn check_coverage<'a, P: BenchProblem + 'a>(
        &self,
        problems: impl IntoIterator<Item = &'a P>,
    ) -> Result<(), BenchError> {
        self.check_ids(problems.into_iter().map(P::id))
    }

    /// [`Prior::check_coverage`] of the problems of `ids`.
    pub fn check_ids<'a>(&self, ids: impl IntoIterator<Item = &'a str>) -> Result<(), BenchError> {
        match self {
            Prior::StandIn(_) => Ok(()),
            Prior::Llm(s) => s.check_ids(ids),
        }
    }
}

impl<P: ReadsAnswers> BenchPrior<P> for Prior {
    fn source(&self) -> PriorSource {
        Prior::source(self)
    }

    fn rule_counts(&self, problem: &P) -> Result<(RuleCounts, Option<f64>), BenchError> {
        self.counts(problem)
    }

    fn check_coverage(&self, problems: &[&P]) -> Result<(), BenchError> {
        Prior::check_coverage(self, problems.iter().copied())
    }
}
