//! Grid states between Python and Rust: a state is a dict (`robot` and `ball` as `(x, y)`,
//! `holds`, `size`) on the Python side, a `GridState` on the Rust side. Every value read is
//! checked, and a bad one is a `ValueError` naming what it should have been.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tracesynth_robotball::GridState;

/// A state as a dict: `robot` and `ball` as `(x, y)`, `holds`, `size`.
pub(crate) fn state_dict<'py>(py: Python<'py>, s: &GridState) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("robot", s.robot)?;
    d.set_item("ball", s.ball)?;
    d.set_item("holds", s.holds)?;
    d.set_item("size", s.size)?;
    Ok(d)
}

/// At most this many characters of a bad value's `repr` are quoted in an error.
const QUOTED_CHARS: usize = 40;

/// A `ValueError`: `what` must be `allowed`, quoting at most [`QUOTED_CHARS`] of `value`.
pub(crate) fn refused(value: &Bound<'_, PyAny>, what: &str, allowed: &str) -> PyErr {
    let repr = value.repr().map_or_else(|_| "?".into(), |r| r.to_string());
    let quoted: String = repr.chars().take(QUOTED_CHARS).collect();
    let more = if quoted.len() < repr.len() { "..." } else { "" };
    PyValueError::new_err(format!("{what} must be {allowed}; got {quoted}{more}"))
}

/// A grid coordinate or side: a whole number in `0..=255`.
fn coordinate(value: &Bound<'_, PyAny>, what: &str) -> PyResult<u8> {
    value
        .extract()
        .map_err(|_| refused(value, what, "a whole number in 0..=255"))
}

/// A cell from any sequence of two whole numbers in `0..=255`.
pub(crate) fn cell(value: &Bound<'_, PyAny>, what: &str) -> PyResult<(u8, u8)> {
    let pair: Vec<u8> = value
        .extract()
        .map_err(|_| refused(value, what, "a cell (x, y) of whole numbers in 0..=255"))?;
    match pair[..] {
        [x, y] => Ok((x, y)),
        _ => Err(refused(value, what, "a cell (x, y)")),
    }
}

/// A state from a dict with `robot` and `ball` as `(x, y)`, `size`, and optionally `holds`.
pub(crate) fn state_of(d: &Bound<'_, PyDict>) -> PyResult<GridState> {
    let get = |key: &str| {
        d.get_item(key)?
            .ok_or_else(|| PyValueError::new_err(format!("a state needs {key:?}")))
    };
    let holds = match d.get_item("holds")? {
        Some(h) => h
            .extract()
            .map_err(|_| refused(&h, "holds", "True or False"))?,
        None => false,
    };
    Ok(GridState {
        robot: cell(&get("robot")?, "robot")?,
        ball: cell(&get("ball")?, "ball")?,
        holds,
        size: coordinate(&get("size")?, "size")?,
    })
}

/// `state` if it is on its grid and a held ball is on the robot's cell.
pub(crate) fn checked(state: GridState) -> PyResult<GridState> {
    let inside = |c: (u8, u8)| c.0 < state.size && c.1 < state.size;
    if state.size < 2 || !inside(state.robot) || !inside(state.ball) {
        return Err(PyValueError::new_err(format!(
            "a state off its grid: {state:?}"
        )));
    }
    if state.holds && state.ball != state.robot {
        return Err(PyValueError::new_err(format!(
            "a held ball is on the robot's cell: {state:?}"
        )));
    }
    Ok(state)
}
