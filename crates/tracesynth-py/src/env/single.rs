//! What every single env binding shares: Karel's, the grid's and the continuous world's.
//!
//! A single env core is one domain env behind a Python class `{ inner: Env }`. Gymnasium's
//! wrapper starts each episode with `reset(seed)` and reads `steps` for its info; those two
//! mean the same in every domain (draw the episode of `seed`, answer its first observation;
//! count the steps taken), so [`env_class!`] writes them once. What differs, the action a
//! step takes, the observation's type and what a state looks like, stays with each domain.

/// The `#[pymethods]` of a single env class `$class { inner: .. }`: `reset` and the `steps`
/// getter, then the class's own methods `$extra`. The env needs `reset(seed)` and `steps()`,
/// the class an `observation(py)` answering `PyResult<Bound<'py, $obs>>`.
macro_rules! env_class {
    ($class:ident, obs = $obs:ty, { $($extra:tt)* }) => {
        #[pymethods]
        impl $class {
            /// Starts the episode of `seed`; returns its first observation.
            fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, $obs>> {
                $crate::errors::guarded(|| self.inner.reset(seed))?;
                self.observation(py)
            }

            /// Steps taken in the episode.
            #[getter]
            fn steps(&self) -> u32 {
                self.inner.steps()
            }

            $($extra)*
        }
    };
}

pub(crate) use env_class;
