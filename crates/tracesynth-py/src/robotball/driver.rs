//! Learning robot-and-ball programs from continuous demonstrations, from Python: the
//! abstraction of trajectories into grid traces, and the driver that runs a grid program as
//! a policy in the continuous world.

use crate::args::Text;
use crate::errors::guard;
use crate::robotball::program::parse;
use crate::robotball::state::state_dict;
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tracesynth_grammar::Program;
use tracesynth_robotball::GridDomain;
use tracesynth_robotball_continuous::abstraction::{trace, DEFAULT_MARGIN};
use tracesynth_robotball_continuous::controller::{Drive, Driver, Failure};
use tracesynth_robotball_continuous::env::{sample_of, OBSERVATION_LEN};
use tracesynth_robotball_continuous::{TaskSet, WorldParams};

fn world() -> WorldParams {
    TaskSet::standard().world
}

fn observation(obs: &[f32]) -> PyResult<&[f32]> {
    if obs.len() != OBSERVATION_LEN || obs.iter().any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "a RobotBall-v0 observation is {OBSERVATION_LEN} finite floats, got {obs:?}"
        )));
    }
    let side = obs[11];
    if !(2.0..=64.0).contains(&side) || side.fract() != 0.0 {
        return Err(PyValueError::new_err(format!(
            "an observation's last float is the arena side in cells, got {side}"
        )));
    }
    Ok(obs)
}

/// The grid trace of a trajectory of `RobotBall-v0` observations (one per row, 12 floats),
/// with hysteresis of `margin` of a cell (default 0.2): the first state and every change.
#[pyfunction(name = "abstract_trace")]
#[pyo3(signature = (observations, margin=None))]
pub(crate) fn py_abstract_trace<'py>(
    py: Python<'py>,
    observations: PyReadonlyArray2<'py, f32>,
    margin: Option<f32>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let rows = observations.as_array();
    let samples = rows
        .rows()
        .into_iter()
        .map(|row| {
            let row = row.to_vec();
            let s = sample_of(observation(&row)?);
            Ok((
                s.robot_position(),
                s.ball_position(),
                s.holding,
                row[11] as u8,
            ))
        })
        .collect::<PyResult<Vec<_>>>()?;
    let Some(&(.., size)) = samples.first() else {
        return Ok(Vec::new());
    };
    if samples.iter().any(|s| s.3 != size) {
        return Err(PyValueError::new_err("a trajectory stays in one arena"));
    }
    let margin = margin.unwrap_or(DEFAULT_MARGIN);
    if !(0.0..0.5).contains(&margin) {
        return Err(PyValueError::new_err(format!(
            "margin must be in [0, 0.5), got {margin}"
        )));
    }
    let points: Vec<_> = samples.iter().map(|&(r, b, h, _)| (r, b, h)).collect();
    trace(size, world().cell, margin, &points)
        .iter()
        .map(|s| state_dict(py, s))
        .collect()
}

/// A grid program driving the continuous robot of `RobotBall-v0`: each primitive a
/// closed-loop controller with a timeout, conditions read from the grid abstraction of the
/// observations. Starts at the first `act`.
#[pyclass(module = "tracesynth._core", name = "RobotBallDriver")]
pub(crate) struct PyDriver {
    domain: GridDomain,
    program: Program,
    text: String,
    driver: Option<Driver>,
    last: Option<Drive>,
}

#[pymethods]
impl PyDriver {
    #[new]
    fn new(program: Text) -> PyResult<PyDriver> {
        let domain = GridDomain::new();
        let program = parse(&domain, program.get("program")?)?;
        Ok(PyDriver {
            text: domain.print(&program),
            domain,
            program,
            driver: None,
            last: None,
        })
    }

    /// The program, as the grid printer writes it.
    #[getter]
    fn program(&self) -> String {
        self.text.clone()
    }

    /// The action for this observation (a float32 array of 3), or `None` once the program
    /// has ended (see `status`).
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        obs: PyReadonlyArray1<'py, f32>,
    ) -> PyResult<Option<Bound<'py, PyArray1<f32>>>> {
        let obs = obs.as_slice()?;
        let now = sample_of(observation(obs)?);
        let size = obs[11] as u8;
        let params = world();
        let (domain, program) = (&self.domain, &self.program);
        let driver = self
            .driver
            .get_or_insert_with(|| Driver::new(domain, program, &params, &now, size));
        let drive = guard(|| Ok(driver.act(&now)))?;
        self.last = Some(drive);
        Ok(match drive {
            Drive::Act(a) => Some(PyArray1::from_slice(py, &a)),
            _ => None,
        })
    }

    /// `"ready"`, `"running"`, `"finished"`, `"timeout <primitive>"` or `"failed"` (the program
    /// failed on the grid's terms).
    #[getter]
    fn status(&self) -> String {
        match self.last {
            None => "ready".into(),
            Some(Drive::Act(_)) => "running".into(),
            Some(Drive::Finished) => "finished".into(),
            Some(Drive::Failed(Failure::Timeout(p))) => format!("timeout {}", p.name()),
            Some(Drive::Failed(Failure::Program)) => "failed".into(),
        }
    }

    /// The grid state the driver last saw, or `None` before the first `act`.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.driver
            .as_ref()
            .map(|d| state_dict(py, &d.state()))
            .transpose()
    }

    /// The primitive in progress, if any.
    #[getter]
    fn primitive(&self) -> Option<&'static str> {
        self.driver
            .as_ref()
            .and_then(Driver::primitive)
            .map(|p| p.name())
    }

    /// Back to the start; the next `act` starts the program afresh.
    fn restart(&mut self) {
        self.driver = None;
        self.last = None;
    }

    fn __repr__(&self) -> String {
        format!(
            "RobotBallDriver({:?}, status={:?})",
            self.text,
            self.status()
        )
    }
}
