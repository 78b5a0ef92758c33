//! What every single env binding shares: Karel's, the grid's and the continuous world's.
//!
//! A single env core is one domain env behind a Python class `{ inner: Env }`. Gymnasium's
//! wrapper starts each episode with `reset(seed)` and reads `steps` for its info, and
//! `max_steps` is where it truncates; those three mean the same in every domain (draw the
//! episode of `seed`, answer its first observation; count the steps taken; the step limit),
//! so [`env_class!`] writes them once. What differs, the action a step takes, the
//! observation's type and what a state looks like, stays with each domain; a getter that
//! only answers the env's method of its name is a line of the class's `getters` list.

/// The `#[pymethods]` of a single env class `$class { inner: .. }`: `reset`, a getter for
/// `steps`, `max_steps` and each of the class's own `getters` (`name: type`, answering
/// `self.inner.name()`), then the class's own methods `$extra`. The env needs `reset(seed)`,
/// `steps()`, `max_steps()` and the getters' methods, the class an `observation(py)`
/// answering `PyResult<Bound<'py, $obs>>`.
macro_rules! env_class {
    (
        $class:ident,
        obs = $obs:ty,
        $(getters = { $($(#[$doc:meta])* $name:ident: $ty:ty),* $(,)? },)?
        { $($extra:tt)* }
    ) => {
        $crate::env::single::env_class!(@methods $class, $obs, [
            /// Steps taken in the episode.
            steps: u32,
            /// The step limit: an episode is truncated when it has taken this many steps.
            max_steps: u32,
            $($($(#[$doc])* $name: $ty,)*)?
        ], { $($extra)* });
    };
    (@methods $class:ident, $obs:ty, [$($(#[$doc:meta])* $name:ident: $ty:ty,)*], { $($extra:tt)* }) => {
        #[pymethods]
        impl $class {
            /// Starts the episode of `seed`; returns its first observation.
            fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, $obs>> {
                $crate::errors::guarded(|| self.inner.reset(seed))?;
                self.observation(py)
            }

            $(
                $(#[$doc])*
                #[getter]
                fn $name(&self) -> $ty {
                    self.inner.$name()
                }
            )*

            $($extra)*
        }
    };
}

pub(crate) use env_class;
