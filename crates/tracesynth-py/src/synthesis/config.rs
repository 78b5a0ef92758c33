//! A search's configuration and limits from Python arguments: a configuration by name or
//! dict, the keyword arguments that override it, and the limits every search takes.

use crate::args::{Int, Text};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use tracesynth_engine::{Config, Equivalence, FitSignal, Limits, ShapeBeam};

/// The deepest programs `synthesize` searches: the enumerator recurses once per level, and
/// the thesis' programs have depth 8, so 64 leaves room without risking the stack.
const MAX_DEPTH: usize = 64;

/// The configuration `synthesize` runs when given none: the one that solved the most of the
/// thesis' problems, the standard set and the karel-package sets, in the fewest programs
/// (the README's search results).
const DEFAULT_CONFIG: &str = "signatures";

/// What `synthesize` and `bench` let a caller change in a configuration.
pub(crate) struct Overrides {
    pub(crate) beam: Option<usize>,
    pub(crate) tie_seed: Option<u64>,
    pub(crate) equivalence: Option<Equivalence>,
    pub(crate) cycle: Option<u64>,
    pub(crate) max_states: Option<usize>,
}

impl Overrides {
    /// The keyword arguments `beam`, `tie_seed`, `cycle`, `max_states` and `equivalence`.
    pub(crate) fn of(
        beam: Option<Int>,
        tie_seed: Option<Int>,
        cycle: Option<Int>,
        max_states: Option<Int>,
        equivalence: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Overrides> {
        Ok(Overrides {
            beam: Int::get_opt(beam, "beam")?,
            tie_seed: Int::get_opt(tie_seed, "tie_seed")?,
            equivalence: self::equivalence(equivalence)?,
            cycle: Int::get_opt(cycle, "cycle")?,
            max_states: Int::get_opt(max_states, "max_states")?,
        })
    }

    /// `config` with the overrides, checked (`Config::check`): the one place where a
    /// configuration from a name, a dict or keyword arguments is validated.
    pub(crate) fn apply(&self, mut config: Config) -> PyResult<Config> {
        if let Some(width) = self.beam {
            config.beam = Some(ShapeBeam {
                width,
                ..ShapeBeam::thesis()
            });
        }
        if let Some(seed) = self.tie_seed {
            let beam = config.beam.as_mut().ok_or_else(|| {
                PyValueError::new_err("tie_seed orders the beam's ties: give a beam width too")
            })?;
            beam.tie_seed = seed;
        }
        if let Some(equivalence) = self.equivalence {
            config.equivalence = equivalence;
        }
        if let Some(cycle) = self.cycle {
            let probe = config.probe.as_mut().ok_or_else(|| {
                PyValueError::new_err(format!("cycle needs Probe, and {} has none", config.name))
            })?;
            probe.cycle = cycle;
        }
        if let Some(k) = self.max_states {
            match config.probe.as_mut().map(|p| &mut p.fit) {
                Some(FitSignal::Trace { max_states }) => *max_states = Some(k),
                _ => {
                    return Err(PyValueError::new_err(format!(
                        "max_states needs Probe with traces, and {} has none",
                        config.name
                    )))
                }
            }
        }
        config
            .check()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(config)
    }
}

/// An `equivalence` argument: `True` (observational), `False` (off), or one of `"off"`,
/// `"observational"` and `"trace"` (trace signatures).
pub(crate) fn equivalence(value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Equivalence>> {
    let Some(value) = value.filter(|v| !v.is_none()) else {
        return Ok(None);
    };
    if let Ok(on) = value.extract::<bool>() {
        return Ok(Some(if on {
            Equivalence::Observational
        } else {
            Equivalence::Off
        }));
    }
    match value.extract::<String>().ok().as_deref() {
        Some("off") => Ok(Some(Equivalence::Off)),
        Some("observational") => Ok(Some(Equivalence::Observational)),
        Some("trace") => Ok(Some(Equivalence::Trace)),
        _ => Err(PyValueError::new_err(format!(
            "equivalence must be True, False, \"off\", \"observational\" or \"trace\", got {value}"
        ))),
    }
}

/// The limits of a search from the Python arguments (`max_depth` counts as `Limits::max_depth`):
/// a budget of at least one program, a depth from 1 to `MAX_DEPTH`, at least one node.
pub(crate) fn limits(
    budget: Int,
    max_depth: Int,
    max_size: Int,
    time_limit: Option<f64>,
) -> PyResult<Limits> {
    let budget = budget.within("budget", 1..=u64::MAX)?;
    let max_depth = max_depth.within("max_depth", 1..=MAX_DEPTH)?;
    let max_size = max_size.within("max_size", 1..=usize::MAX)?;
    let time_limit = time_limit
        .map(|s| {
            std::time::Duration::try_from_secs_f64(s)
                .map_err(|e| PyValueError::new_err(format!("time_limit: {e}")))
        })
        .transpose()?;
    Ok(Limits {
        budget,
        max_depth,
        max_size,
        time_limit,
    })
}

/// A `config` argument: a configuration's name, a dict (a result's `stats["config"]`), or
/// `None` for `DEFAULT_CONFIG`; checked when `Overrides::apply` is applied to it.
pub(crate) fn config(value: Option<&Bound<'_, PyAny>>) -> PyResult<Config> {
    let named = |name: &str| Config::named(name).map_err(|e| PyValueError::new_err(e.to_string()));
    let Some(value) = value else {
        return named(DEFAULT_CONFIG);
    };
    if let Ok(name) = value.extract::<Text>() {
        return named(name.get("config")?);
    }
    let text: String = value
        .py()
        .import("json")?
        .call_method1("dumps", (value,))?
        .extract()?;
    serde_json::from_str(&text)
        .map_err(|e| PyValueError::new_err(format!("invalid configuration: {e}")))
}
