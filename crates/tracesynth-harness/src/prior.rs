//! Where the HYSYNTH rows' rule counts come from ([`BenchPrior`]: LLM samples, or the
//! stand-in prior), and how a result row records the prior it ran with ([`PriorSource`]), so
//! that rows from another prior never pass for these when a run resumes.

use crate::error::BenchError;
use serde::{Deserialize, Serialize};
use tracesynth_engine::RuleCounts;

/// Where a problem's prior rule counts come from.
pub trait BenchPrior<P>: Sync {
    /// The prior as a row records it.
    fn source(&self) -> PriorSource;
    /// The rule counts for `problem`, and the share of its answers that parsed (LLM samples).
    fn rule_counts(&self, problem: &P) -> Result<(RuleCounts, Option<f64>), BenchError>;
    /// Refuses a prior without counts for some of `problems` (LLM samples that miss one),
    /// naming them, so that a sweep stops before any search rather than at the first unit of
    /// such a problem. Every problem is covered unless a prior says otherwise.
    fn check_coverage(&self, problems: &[&P]) -> Result<(), BenchError> {
        let _ = problems;
        Ok(())
    }
}

/// What a result row records of the prior it ran with, as data.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum PriorSource {
    /// [`StandInPrior`](crate::StandInPrior) with these parameters.
    StandIn {
        /// Samples per problem.
        samples: usize,
        /// The edit rate per node.
        rate: f64,
        /// The seed.
        seed: u64,
    },
    /// LLM samples read from a file.
    LlmSamples {
        /// The file's name (without its directory).
        file: String,
        /// FNV-1a 64 of the file's bytes, so that rows from another file never pass for these.
        digest: String,
        /// The models the file names, sorted.
        models: Vec<String>,
    },
}

impl PriorSource {
    /// How rows and reports name the prior; the stand-in says it is not an LLM.
    pub fn label(&self) -> String {
        match self {
            PriorSource::StandIn {
                samples,
                rate,
                seed,
            } => format!(
                "stand-in prior (not an LLM): {samples} random edits of the reference at rate {rate}, seed {seed}"
            ),
            PriorSource::LlmSamples { file, models, .. } if models.is_empty() => {
                format!("LLM samples from {file}")
            }
            PriorSource::LlmSamples { file, models, .. } => {
                format!("LLM samples from {file} ({})", models.join(", "))
            }
        }
    }
}
