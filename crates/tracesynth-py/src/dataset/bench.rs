//! What every domain's bench function reads alike from its arguments: the configurations
//! with their overrides, the limits, the stand-in prior, the selection (`shard`,
//! `problems`), the executor and the progress display.

use crate::args::{Int, PathArg, Text};
use crate::errors::value_error;
use crate::progress::Display;
use crate::synthesis::config::{config, limits, Overrides};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use tracesynth_engine::{Config, Limits};
use tracesynth_harness::{Selection, Shard, StandInPrior};

/// The arguments every bench function takes, whatever its domain.
pub(crate) struct BenchArgs<'py> {
    pub(crate) configs: Vec<Bound<'py, PyAny>>,
    pub(crate) out: PathArg,
    pub(crate) limits: (Int, Int, Int),
    pub(crate) time_limit: Option<f64>,
    pub(crate) beam: Option<Int>,
    pub(crate) tie_seed: Option<Int>,
    pub(crate) cycle: Option<Int>,
    pub(crate) max_states: Option<Int>,
    pub(crate) equivalence: Option<Bound<'py, PyAny>>,
    pub(crate) prior: Option<Text>,
    pub(crate) prior_samples: Option<PathArg>,
    pub(crate) stand_in: (Int, f64, Int),
    pub(crate) shard: Option<Text>,
    pub(crate) problems: Option<Vec<String>>,
    pub(crate) executor: Option<Bound<'py, PyAny>>,
    pub(crate) progress: Bound<'py, PyAny>,
}

impl BenchArgs<'_> {
    /// The configurations, with the overrides, each checked, and the limits of every row.
    pub(crate) fn searches(&self) -> PyResult<(Vec<Config>, Limits)> {
        let overrides = Overrides::of(
            self.beam,
            self.tie_seed,
            self.cycle,
            self.max_states,
            self.equivalence.as_ref(),
        )?;
        let configs = (self.configs.iter())
            .map(|c| overrides.apply(config(Some(c))?))
            .collect::<PyResult<Vec<_>>>()?;
        let (budget, max_depth, max_size) = self.limits;
        let limits = limits(budget, max_depth, max_size, self.time_limit)?;
        Ok((configs, limits))
    }

    /// The units to run: `problems` (ids) and `shard` (`"I/N"`).
    pub(crate) fn selection(&self) -> PyResult<Selection> {
        let shard = match Text::get_opt(&self.shard, "shard")? {
            Some(text) => Some(text.parse::<Shard>().map_err(value_error)?),
            None => None,
        };
        Ok(Selection {
            shard,
            problems: self.problems.clone(),
        })
    }

    /// What shows progress: `progress=True` the package's display
    /// (`tracesynth.progress.BenchProgress`, a tqdm bar), `False` none, or a callable taking
    /// `(done, total, solved)`.
    pub(crate) fn progress_display(&self, py: Python<'_>) -> PyResult<Display> {
        let takes = "(done, total, solved)";
        Display::asked(py, &self.progress, "BenchProgress", takes)
    }

    /// The stand-in prior of `stand_in_samples`, `stand_in_rate` and `seed`.
    pub(crate) fn stand_in(&self) -> PyResult<StandInPrior> {
        let (samples, rate, seed) = self.stand_in;
        Ok(StandInPrior {
            samples: samples.get("stand_in_samples")?,
            rate,
            seed: seed.get("seed")?,
        })
    }
}

/// A bench function `$name`, `$pyname` in Python, over the datasets of `$set`: its Python
/// signature (every domain's, with the domain's default `max_depth` and `max_size` and the
/// same `$text` signature) and `$body`, which runs with the arguments as `$args`.
macro_rules! bench_function {
    (
        $(#[$doc:meta])*
        $name:ident = $pyname:tt($set:ty), max_depth = $depth:tt, max_size = $size:tt,
        text_signature = $text:tt,
        |$py:ident, $dataset:ident, $args:ident| $body:block
    ) => {
        $(#[$doc])*
        #[pyfunction(name = $pyname)]
        #[pyo3(signature = (dataset, configs, out, *, budget=Int::Value(100_000), max_depth=Int::Value($depth), max_size=Int::Value($size), time_limit=None, beam=None, tie_seed=None, cycle=None, max_states=None, equivalence=None, prior=None, prior_samples=None, stand_in_samples=Int::Value(20), stand_in_rate=0.2, seed=Int::Value(0), shard=None, problems=None, executor=None, progress=None), text_signature = $text)]
        #[allow(clippy::too_many_arguments)] // the keyword arguments of the Python signature
        pub(crate) fn $name<'py>(
            $py: Python<'py>,
            $dataset: &$set,
            configs: Vec<Bound<'py, PyAny>>,
            out: PathArg,
            budget: Int,
            max_depth: Int,
            max_size: Int,
            time_limit: Option<f64>,
            beam: Option<Int>,
            tie_seed: Option<Int>,
            cycle: Option<Int>,
            max_states: Option<Int>,
            equivalence: Option<Bound<'py, PyAny>>,
            prior: Option<Text>,
            prior_samples: Option<PathArg>,
            stand_in_samples: Int,
            stand_in_rate: f64,
            seed: Int,
            shard: Option<Text>,
            problems: Option<Vec<String>>,
            executor: Option<Bound<'py, PyAny>>,
            progress: Option<Bound<'py, PyAny>>,
        ) -> PyResult<Py<PyAny>> {
            let $args = $crate::dataset::bench::BenchArgs {
                configs,
                out,
                limits: (budget, max_depth, max_size),
                time_limit,
                beam,
                tie_seed,
                cycle,
                max_states,
                equivalence,
                prior,
                prior_samples,
                stand_in: (stand_in_samples, stand_in_rate, seed),
                shard,
                problems,
                executor,
                progress: progress.unwrap_or_else(|| pyo3::types::PyBool::new($py, true).to_owned().into_any()),
            };
            $body
        }
    };
}

pub(crate) use bench_function;

/// `prior="stand-in"`'s prior, or `ValueError` when its rate is not a probability.
pub(crate) fn checked(stand_in: StandInPrior) -> PyResult<StandInPrior> {
    if (0.0..=1.0).contains(&stand_in.rate) {
        Ok(stand_in)
    } else {
        Err(PyValueError::new_err(format!(
            "stand_in_rate must be in [0, 1], got {}",
            stand_in.rate
        )))
    }
}
