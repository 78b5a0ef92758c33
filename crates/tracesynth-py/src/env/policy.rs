//! A Karel program run as a policy from Python: `ProgramPolicyCore`, one primitive per env
//! step for a batch of envs, each at its own place in the program.

use crate::args::Text;
use crate::errors::{guard, value_error};
use crate::karel::program::PyProgram;
use numpy::PyUntypedArrayMethods;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use tracesynth_karel::{Action, ProgramCursor, World, IDLE_ACTION};

/// The action index of a program's next step from `world`; when the program finishes, `done`
/// is set and the program restarts (`restart`) or idles.
fn next_index(
    cursor: &mut ProgramCursor,
    done: &mut bool,
    restart: bool,
    world: &World,
) -> PyResult<i64> {
    let mut action = cursor.next_action(world);
    if action.is_none() {
        *done = true;
        if !restart {
            return Ok(i64::from(IDLE_ACTION));
        }
        cursor.restart();
        action = cursor.next_action(world);
    }
    let action = action.ok_or_else(|| {
        PyValueError::new_err(
            "the program performs no action from this state, even started anew; \
             a policy must act, so the episode cannot go on under it",
        )
    })?;
    Ok(Action::ALL
        .iter()
        .position(|&a| a == action)
        .expect("a primitive") as i64)
}

/// A program run as a policy, one primitive per env step, for a batch of envs:
/// `ProgramPolicyCore(program, semantics="thesis", on_end="idle")`. Each env has its own
/// place in the program; conditions are evaluated on the world its observation shows. A
/// program that has finished idles (action `IDLE_ACTION`, 5) until its episode ends, or, with
/// `on_end="restart"`, starts again from the top.
#[pyclass(module = "tracesynth._core", name = "ProgramPolicyCore")]
pub(crate) struct PyPolicyCore {
    code: Vec<tracesynth_karel::Op>,
    semantics: tracesynth_karel::Semantics,
    cursors: Vec<ProgramCursor>,
    /// Per env: whether its program has finished at least once since its episode began.
    finished: Vec<bool>,
    /// What a finished program does: restart (`true`) or idle.
    restart: bool,
}

#[pymethods]
impl PyPolicyCore {
    #[new]
    #[pyo3(signature = (program, semantics=Text::from("thesis"), on_end=Text::from("idle")), text_signature = "(program, semantics='thesis', on_end='idle')")]
    fn new(program: &PyProgram, semantics: Text, on_end: Text) -> PyResult<PyPolicyCore> {
        let semantics = crate::karel::program::semantics(semantics.get("semantics")?)?;
        let restart = match on_end.get("on_end")? {
            "idle" => false,
            "restart" => true,
            other => {
                return Err(PyValueError::new_err(format!(
                    "on_end must be 'idle' or 'restart'; got {other:?}"
                )))
            }
        };
        let code = program.inner.compile();
        ProgramCursor::new(code.clone(), &semantics).map_err(value_error)?;
        if code.is_empty() {
            return Err(PyValueError::new_err("an empty program performs no action"));
        }
        Ok(PyPolicyCore {
            code,
            semantics,
            cursors: Vec::new(),
            finished: Vec::new(),
            restart,
        })
    }

    /// The action of each env for a batch of observations `(N, C, H, W)`; envs whose
    /// `episode_start` is true begin the program anew.
    #[pyo3(signature = (obs, episode_start=None))]
    fn act(
        &mut self,
        py: Python<'_>,
        obs: numpy::PyReadonlyArray4<'_, u8>,
        episode_start: Option<Vec<bool>>,
    ) -> PyResult<Vec<i64>> {
        let shape = obs.shape().to_vec();
        let (n, c, h, w) = (shape[0], shape[1], shape[2], shape[3]);
        let flat = obs
            .as_slice()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        if self.cursors.len() != n {
            let cursor =
                ProgramCursor::new(self.code.clone(), &self.semantics).map_err(value_error)?;
            self.cursors = vec![cursor; n];
            self.finished = vec![false; n];
        }
        if let Some(starts) = &episode_start {
            if starts.len() != n {
                return Err(PyValueError::new_err(format!(
                    "episode_start has {} flags for {n} observations",
                    starts.len()
                )));
            }
            for (i, _) in starts.iter().enumerate().filter(|(_, &s)| s) {
                self.cursors[i].restart();
                self.finished[i] = false;
            }
        }
        let size = c * h * w;
        let (cursors, finished, restart) = (&mut self.cursors, &mut self.finished, self.restart);
        py.detach(|| {
            guard(|| {
                cursors
                    .iter_mut()
                    .zip(finished.iter_mut())
                    .zip(flat.chunks_exact(size))
                    .map(|((cursor, done), one)| {
                        if *done && !restart {
                            return Ok(i64::from(IDLE_ACTION));
                        }
                        let world = World::from_observation(one, (c, h, w)).map_err(value_error)?;
                        next_index(cursor, done, restart, &world)
                    })
                    .collect()
            })
        })
    }

    /// Per env: whether its program has finished since its episode began.
    #[getter]
    fn finished(&self) -> Vec<bool> {
        self.finished.clone()
    }

    /// Every env begins the program anew.
    fn reset(&mut self) {
        self.cursors.iter_mut().for_each(ProgramCursor::restart);
        self.finished.fill(false);
    }
}
