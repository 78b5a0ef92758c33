//! How each area of the binding adds itself to `tracesynth._core`.
//!
//! Every area (`karel`, `robotball`, `env`, ...) puts its classes, functions and constants in
//! the one flat module, and the steps are the same for all of them: add each class, wrap and
//! add each function, add each constant, in that order. [`register!`] writes that `register`
//! function from the three lists, so an area names what it exports and nothing else:
//!
//! ```ignore
//! register!(
//!     /// Adds the Karel language's classes, functions and constants to the module.
//!     classes: [world::PyWorld, program::PyProgram],
//!     functions: [program::py_parse],
//!     constants: [("MAX_TRACE_BYTES", tracesynth_karel::MAX_TRACE_BYTES)],
//! );
//! ```
//!
//! (`ignore`: a doctest cannot reach a crate-private macro; `tests/test_stubs.py` checks that
//! every name each list adds is in the module, with the signature its stub gives.)

/// `pub(crate) fn register(m)`, with the doc comments given, adding the `classes` (pyclass
/// types), then the `functions` (pyfunction paths), then the `constants` (`(name, value)`).
macro_rules! register {
    (
        $(#[$doc:meta])*
        classes: [$($class:ty),* $(,)?],
        functions: [$($function:path),* $(,)?]
        $(, constants: [$(($name:literal, $value:expr)),* $(,)?])?
        $(,)?
    ) => {
        $(#[$doc])*
        pub(crate) fn register(
            m: &pyo3::Bound<'_, pyo3::types::PyModule>,
        ) -> pyo3::PyResult<()> {
            use pyo3::types::PyModuleMethods;
            $(m.add_class::<$class>()?;)*
            $(m.add_function(pyo3::wrap_pyfunction!($function, m)?)?;)*
            $($(m.add($name, $value)?;)*)?
            Ok(())
        }
    };
}

pub(crate) use register;
