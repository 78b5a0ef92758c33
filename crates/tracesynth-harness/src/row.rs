//! A result row, one per unit of a sweep (a problem, a configuration, the limits and the
//! prior), and the key that identifies its unit for resuming and merging.

use crate::prior::PriorSource;
use serde::{Deserialize, Serialize};
use tracesynth_engine::{Config, Limits};

/// One result: a configuration on a problem.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BenchRow {
    /// The problem's id.
    pub problem: String,
    /// The reference program's depth (a leaf has depth 1; see [`BenchProblem::depth`](crate::BenchProblem::depth)); `null`
    /// for a problem without a reference program.
    pub depth: Option<usize>,
    /// The configuration that ran.
    pub config: Config,
    /// The limits it ran under.
    pub limits: Limits,
    /// Whether a program matched every example.
    pub solved: bool,
    /// Candidates enumerated (the thesis' steps).
    pub enumerated: u64,
    /// Candidates discarded as equivalent.
    pub equivalent: u64,
    /// Subprograms left out of the bank as equivalent.
    pub pruned: u64,
    /// Probe's bank resets.
    pub resets: u32,
    /// Wall time of the search.
    pub seconds: f64,
    /// Why the search stopped: [`StopReason::name`](tracesynth_engine::StopReason::name) (the limits are in `limits`).
    pub stop: String,
    /// The program found, in the domain's syntax.
    pub program: Option<String>,
    /// The found program's held-out transfer (`None` unsolved or without held-out worlds).
    pub transfer: Option<f64>,
    /// The prior, when the configuration used one.
    #[serde(default)]
    pub prior: Option<PriorSource>,
    /// With LLM samples, the share of the problem's answers that held a program.
    #[serde(default)]
    pub prior_parse_rate: Option<f64>,
}

impl BenchRow {
    /// What identifies a row's unit, for resuming and merging: the problem, the
    /// configuration, the limits and the prior.
    pub fn key(&self) -> String {
        unit_key(
            &self.problem,
            &self.config,
            &self.limits,
            self.prior.as_ref(),
        )
    }
}

/// The resume key of the unit `problem` (an id), `config`, `limits` and `prior`.
pub fn unit_key(
    problem: &str,
    config: &Config,
    limits: &Limits,
    prior: Option<&PriorSource>,
) -> String {
    let config = serde_json::to_string(config).expect("configurations serialize");
    let limits = serde_json::to_string(limits).expect("limits serialize");
    let prior = serde_json::to_string(&prior).expect("priors serialize");
    format!("{problem}\u{0}{config}\u{0}{limits}\u{0}{prior}")
}
