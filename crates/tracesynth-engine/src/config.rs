//! Named configurations: the rows of the thesis' ablation tables as serde values.
//!
//! A [`Config`] says where the initial costs come from (uniform, or an LLM prior's rule
//! counts as a flat or depth-aware PCFG, optionally kernel-smoothed) and whether Probe updates
//! them during the search, with which fit signal. The thesis' names map as follows
//! (Tables 6.1-6.11): "Probe" is Probe with IO fit, "Probe + Traces" with trace fit,
//! "+ Depth" makes both the prior and the Probe update depth-aware, "+ Smoothing" smooths the
//! prior across depth (lambda = 1).
//!
//! ```
//! use tracesynth_engine::Config;
//! let c = Config::named("probe+traces+depth").unwrap();
//! assert!(c.prior.is_none() && c.probe.unwrap().depth_aware);
//! assert_eq!(Config::names().len(), 13);
//! let json = serde_json::to_string(&c).unwrap();
//! assert_eq!(serde_json::from_str::<Config>(&json).unwrap(), c);
//! ```

use crate::beam::ShapeBeam;
use crate::cost::{CostError, CostModel, PriorParams, RuleCounts};
use crate::domain::Domain;
use crate::equivalence::Equivalence;
use crate::limits::Limits;
use crate::options::Options;
use crate::outcome::SearchResult;
use crate::probe::{FitSignal, Probe, Schedule};
use crate::problem::Problem;
use crate::search::search_with;
use serde::{Deserialize, Serialize};
use std::fmt;

/// How the initial costs come from an LLM prior (HYSYNTH).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PriorUse {
    /// A depth-aware PCFG (else a flat one).
    pub depth_aware: bool,
    /// Laplace, smoothing and normalisation parameters.
    pub params: PriorParams,
}

/// A search configuration: initial costs and Probe.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// The configuration's name.
    pub name: String,
    /// Costs from an LLM prior, or uniform when `None`.
    pub prior: Option<PriorUse>,
    /// Probe cost updates, or none.
    pub probe: Option<Probe>,
    /// Equivalence (off in every row of the thesis, as in its code; trace signatures in the
    /// `+signatures` rows).
    #[serde(default)]
    pub equivalence: Equivalence,
    /// The thesis' shape beam, or `None` for exact cost-ordered enumeration (see
    /// [`Config::thesis`]).
    #[serde(default)]
    pub beam: Option<ShapeBeam>,
}

/// Why a configuration could not run.
#[derive(Clone, Debug, PartialEq)]
pub enum ConfigError {
    /// No configuration has this name.
    UnknownName(String),
    /// The configuration uses a prior and none was given.
    MissingPrior(String),
    /// The prior's counts do not fit the grammar or its parameters are invalid.
    Prior(CostError),
    /// A setting is out of its range ([`Config::check`]).
    Invalid(String),
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConfigError::UnknownName(n) => write!(
                f,
                "unknown configuration {n:?}; known: {}",
                Config::names().join(", ")
            ),
            ConfigError::MissingPrior(n) => write!(
                f,
                "configuration {n:?} needs prior rule counts (LLM samples)"
            ),
            ConfigError::Prior(e) => write!(f, "invalid prior: {e}"),
            ConfigError::Invalid(why) => write!(f, "invalid configuration: {why}"),
        }
    }
}

impl std::error::Error for ConfigError {}

const NAMES: [&str; 13] = [
    "baseline",
    "probe",
    "probe+depth",
    "probe+traces",
    "probe+traces+depth",
    "hysynth",
    "hysynth+depth",
    "hysynth+depth+smoothing",
    "hysynth+probe",
    "hysynth+traces+probe",
    "hysynth+probe+depth",
    "hysynth+traces+probe+depth",
    "hysynth+traces+probe+depth+smoothing",
];

/// The rows keyed by trace signatures that stand beside the thesis' (prior-free).
const SIGNATURE_ROWS: [&str; 2] = ["signatures", "probe+traces+depth+signatures"];

impl Config {
    /// The names of the thesis' rows, in the order of its tables.
    pub fn names() -> &'static [&'static str] {
        &NAMES
    }

    /// The rows keyed by trace signatures shown beside the thesis' ([`Equivalence::Trace`]):
    /// `signatures` (the baseline so keyed) and `probe+traces+depth+signatures`. Any row of
    /// [`Config::names`] takes the `+signatures` suffix.
    pub fn signature_rows() -> &'static [&'static str] {
        &SIGNATURE_ROWS
    }

    /// The configuration called `name`: one of [`Config::names`]; a row with Probe followed
    /// by `+keep`, which keeps searching to the budget after a cycle without improvement
    /// ([`Schedule::KeepSearching`]) instead of stopping; either followed by `+signatures`,
    /// which keys the bank by trace signatures ([`Equivalence::Trace`]); or `signatures`,
    /// the baseline so keyed.
    pub fn named(name: &str) -> Result<Config, ConfigError> {
        let (rest, signatures) = match name.strip_suffix("+signatures") {
            _ if name == "signatures" => ("baseline", true),
            Some(rest) => (rest, true),
            None => (name, false),
        };
        let (row, keep) = match rest.strip_suffix("+keep") {
            Some(row) if row.contains("probe") => (row, true),
            _ => (rest, false),
        };
        if !NAMES.contains(&row) {
            return Err(ConfigError::UnknownName(name.to_string()));
        }
        let parts: Vec<&str> = row.split('+').collect();
        let has = |p: &str| parts.contains(&p);
        let depth = has("depth");
        let prior = has("hysynth").then(|| PriorUse {
            depth_aware: depth,
            params: PriorParams {
                lambda: has("smoothing").then_some(1.0),
                ..PriorParams::thesis()
            },
        });
        let probe = (has("probe")).then(|| Probe {
            fit: if has("traces") {
                FitSignal::Trace { max_states: None }
            } else {
                FitSignal::Io
            },
            schedule: if keep {
                Schedule::KeepSearching
            } else {
                Schedule::StopWithoutImprovement
            },
            ..Probe::thesis(depth)
        });
        Ok(Config {
            name: name.to_string(),
            prior,
            probe,
            equivalence: if signatures {
                Equivalence::Trace
            } else {
                Equivalence::Off
            },
            beam: None,
        })
    }

    /// The row called `name` as the thesis ran it: [`Config::named`] with the thesis' shape
    /// beam of width 10 ([`ShapeBeam::thesis`]).
    pub fn thesis(name: &str) -> Result<Config, ConfigError> {
        Ok(Config {
            beam: Some(ShapeBeam::thesis()),
            ..Config::named(name)?
        })
    }

    /// Checks the settings a configuration written by hand may get wrong: the beam keeps at
    /// least one shape per step (`width`), of at least one node per level
    /// (`nodes_per_depth`) and one level (`max_shape_depth`); a Probe cycle has at least one
    /// candidate. [`run_config`] checks them, and so should whoever reads a configuration.
    pub fn check(&self) -> Result<(), ConfigError> {
        let at_least_one = |what: &str, value: u64| {
            if value == 0 {
                Err(ConfigError::Invalid(format!(
                    "{what} must be at least 1, got 0"
                )))
            } else {
                Ok(())
            }
        };
        if let Some(beam) = &self.beam {
            at_least_one("beam width", beam.width as u64)?;
            at_least_one(
                "beam nodes_per_depth",
                beam.nodes_per_depth.unwrap_or(1) as u64,
            )?;
            at_least_one("beam max_shape_depth", beam.max_shape_depth as u64)?;
        }
        if let Some(probe) = &self.probe {
            at_least_one("Probe cycle", probe.cycle)?;
        }
        Ok(())
    }

    /// The initial cost model for a grammar of `rules` rules searched to depth `max_depth`.
    pub fn costs(
        &self,
        rules: usize,
        prior: Option<&RuleCounts>,
        max_depth: usize,
    ) -> Result<CostModel, ConfigError> {
        let Some(used) = self.prior else {
            return Ok(CostModel::uniform());
        };
        let counts = prior.ok_or_else(|| ConfigError::MissingPrior(self.name.clone()))?;
        if counts.rules() != rules {
            return Err(ConfigError::Prior(CostError::Shape(format!(
                "the prior counts {} rules, the grammar has {rules}",
                counts.rules()
            ))));
        }
        let model = if used.depth_aware {
            CostModel::depth_pcfg(counts, &used.params, None, max_depth.saturating_sub(1))
        } else {
            CostModel::pcfg(counts, &used.params, None)
        };
        model.map_err(ConfigError::Prior)
    }
}

/// Runs the search a configuration describes.
pub fn run_config<D: Domain>(
    domain: &D,
    problem: &Problem<D::State>,
    config: &Config,
    prior: Option<&RuleCounts>,
    limits: &Limits,
) -> Result<SearchResult, ConfigError> {
    config.check()?;
    let costs = config.costs(domain.grammar().len(), prior, limits.max_depth)?;
    let options = Options {
        probe: config.probe,
        equivalence: config.equivalence,
        beam: config.beam,
    };
    Ok(search_with(domain, problem, &costs, limits, &options))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_map_to_the_thesis_rows() {
        let c = |n: &str| Config::named(n).unwrap();
        assert_eq!((c("baseline").prior, c("baseline").probe), (None, None));
        assert_eq!(c("probe").probe.unwrap().fit, FitSignal::Io);
        assert!(!c("probe").probe.unwrap().depth_aware);
        assert_eq!(
            c("probe+traces").probe.unwrap().fit,
            FitSignal::Trace { max_states: None }
        );
        let full = c("hysynth+traces+probe+depth+smoothing");
        assert_eq!(full.prior.unwrap().params.lambda, Some(1.0));
        assert!(full.prior.unwrap().depth_aware && full.probe.unwrap().depth_aware);
        assert_eq!(c("hysynth+depth").prior.unwrap().params.lambda, None);
        assert!(c("hysynth").probe.is_none());
        assert!(matches!(
            Config::named("probe+baseline"),
            Err(ConfigError::UnknownName(_))
        ));
        let keep = c("probe+traces+depth+keep");
        assert_eq!(keep.probe.unwrap().schedule, Schedule::KeepSearching);
        assert_eq!(
            c("probe+traces+depth").probe.unwrap().schedule,
            Schedule::StopWithoutImprovement
        );
        assert_eq!(keep.name, "probe+traces+depth+keep");
        assert!(Config::named("baseline+keep").is_err(), "keep needs Probe");
        for name in Config::names() {
            assert_eq!(&c(name).name, name);
        }
    }

    #[test]
    fn check_refuses_an_empty_beam_or_cycle() {
        for name in Config::names() {
            assert_eq!(Config::thesis(name).unwrap().check(), Ok(()));
        }
        let mut beam = Config::thesis("baseline").unwrap();
        beam.beam.as_mut().unwrap().width = 0;
        assert_eq!(
            beam.check().unwrap_err().to_string(),
            "invalid configuration: beam width must be at least 1, got 0"
        );
        let mut probe = Config::named("probe").unwrap();
        probe.probe.as_mut().unwrap().cycle = 0;
        assert!(matches!(probe.check(), Err(ConfigError::Invalid(_))));
    }

    #[test]
    fn prior_configurations_need_matching_counts() {
        let hysynth = Config::named("hysynth+depth").unwrap();
        assert!(matches!(
            hysynth.costs(3, None, 8),
            Err(ConfigError::MissingPrior(_))
        ));
        let counts = RuleCounts::from_rows(vec![vec![1.0, 0.0]]).unwrap();
        assert!(matches!(
            hysynth.costs(3, Some(&counts), 8),
            Err(ConfigError::Prior(_))
        ));
        match hysynth.costs(2, Some(&counts), 8).unwrap() {
            CostModel::DepthPcfg { cost } => assert_eq!(cost.len(), 8),
            other => panic!("{other:?}"),
        }
        assert_eq!(
            Config::named("probe").unwrap().costs(2, None, 8).unwrap(),
            CostModel::uniform()
        );
    }
}
