//! Argument conversion that can name the argument at fault.
//!
//! PyO3 converts an out-of-range integer to an unsigned type with its own `OverflowError` and a
//! string holding a lone surrogate with its own `UnicodeEncodeError`, neither naming the
//! argument. So the extension's integer, text and path parameters take [`Int`], [`Text`] and
//! [`PathArg`], whose extraction only fails on a wrong type (PyO3's `TypeError`); the function
//! then reads the value with the argument's name (`Int::get`, `Text::get`, `PathArg::get`),
//! which raises `ValueError` naming it and the allowed range.

use pyo3::exceptions::{PyOverflowError, PyUnicodeEncodeError, PyValueError};
use pyo3::prelude::*;
use std::fmt::Display;
use std::ops::RangeInclusive;
use std::path::{Path, PathBuf};

/// A Python integer argument of any size (anything with `__index__`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Int {
    /// A value that fits an `i128`, as every range of the API does.
    Value(i128),
    /// A value beyond `i128`: below its minimum (`true`) or above its maximum.
    Beyond { negative: bool },
}

impl<'a, 'py> FromPyObject<'a, 'py> for Int {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Int> {
        match obj.extract::<i128>() {
            Ok(v) => Ok(Int::Value(v)),
            Err(e) if e.is_instance_of::<PyOverflowError>(obj.py()) => Ok(Int::Beyond {
                negative: obj.lt(0)?,
            }),
            Err(e) => Err(e),
        }
    }
}

/// The unsigned integer types the API's arguments convert to.
pub(crate) trait Unsigned: Copy + Display + TryFrom<i128> {
    /// The type's largest value.
    const MAX: Self;
    /// The type's smallest value.
    const MIN: Self;
    /// The value as a `u128`, which holds every value of every such type.
    fn wide(self) -> u128;
}

macro_rules! unsigned {
    ($($t:ty),*) => {$(
        impl Unsigned for $t {
            const MAX: $t = <$t>::MAX;
            const MIN: $t = 0;
            fn wide(self) -> u128 {
                self as u128
            }
        }
    )*};
}
unsigned!(u8, u32, u64, usize);

impl Int {
    /// The value as any `T` (`0..=T::MAX`), or `ValueError` naming `name` and that range.
    pub(crate) fn get<T: Unsigned>(self, name: &str) -> PyResult<T> {
        self.within(name, T::MIN..=T::MAX)
    }

    /// The value in `range`, or `ValueError` naming `name` and the range.
    pub(crate) fn within<T: Unsigned>(self, name: &str, range: RangeInclusive<T>) -> PyResult<T> {
        let (lo, hi) = (range.start().wide(), range.end().wide());
        if let Int::Value(v) = self {
            if u128::try_from(v).is_ok_and(|u| (lo..=hi).contains(&u)) {
                if let Ok(t) = T::try_from(v) {
                    return Ok(t);
                }
            }
        }
        let got = match self {
            Int::Value(v) => v.to_string(),
            Int::Beyond { negative: true } => "a number below -2^127".to_string(),
            Int::Beyond { negative: false } => "a number above 2^127 - 1".to_string(),
        };
        Err(PyValueError::new_err(format!(
            "{name} must be a whole number from {} to {}, got {got}",
            range.start(),
            range.end()
        )))
    }

    /// An optional argument's value as `T` (see [`Int::get`]).
    pub(crate) fn get_opt<T: Unsigned>(value: Option<Int>, name: &str) -> PyResult<Option<T>> {
        value.map(|v| v.get(name)).transpose()
    }

    /// A list argument's values as `T`, naming the item at fault (`name[i]`).
    pub(crate) fn get_all<T: Unsigned>(
        values: &[Int],
        name: &str,
        range: RangeInclusive<T>,
    ) -> PyResult<Vec<T>> {
        values
            .iter()
            .enumerate()
            .map(|(i, v)| v.within(&format!("{name}[{i}]"), range.clone()))
            .collect()
    }
}

/// A list of integers as a signature's default value.
pub(crate) fn ints(values: &[i128]) -> Vec<Int> {
    values.iter().map(|&v| Int::Value(v)).collect()
}

/// A Python `str` argument, which may hold lone surrogates (Rust text cannot).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Text {
    /// Valid text.
    Valid(String),
    /// Text with a lone surrogate at this character index.
    Surrogate(usize),
}

/// A conversion's value, or the index of the first lone surrogate a failed conversion to
/// UTF-8 met (`Err(i)`) when that is why it failed; any other failure stays PyO3's error.
fn or_surrogate<V>(py: Python<'_>, converted: PyResult<V>) -> PyResult<Result<V, usize>> {
    match converted {
        Ok(value) => Ok(Ok(value)),
        Err(e) if e.is_instance_of::<PyUnicodeEncodeError>(py) => {
            Ok(Err(e.value(py).getattr("start")?.extract()?))
        }
        Err(e) => Err(e),
    }
}

impl<'a, 'py> FromPyObject<'a, 'py> for Text {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Text> {
        or_surrogate(obj.py(), obj.extract()).map(|r| r.map_or_else(Text::Surrogate, Text::Valid))
    }
}

impl From<&str> for Text {
    fn from(s: &str) -> Text {
        Text::Valid(s.to_string())
    }
}

impl Text {
    /// The text, or `ValueError` naming `name` and where its lone surrogate is.
    pub(crate) fn get(&self, name: &str) -> PyResult<&str> {
        match self {
            Text::Valid(s) => Ok(s),
            Text::Surrogate(i) => Err(PyValueError::new_err(format!(
                "{name} is not valid UTF-8 text: it has a lone surrogate at index {i}"
            ))),
        }
    }

    /// An optional argument's text (see [`Text::get`]).
    pub(crate) fn get_opt<'t>(value: &'t Option<Text>, name: &str) -> PyResult<Option<&'t str>> {
        value.as_ref().map(|t| t.get(name)).transpose()
    }

    /// A list argument's texts, naming the item at fault (`name[i]`).
    pub(crate) fn get_all<'t>(values: &'t [Text], name: &str) -> PyResult<Vec<&'t str>> {
        values
            .iter()
            .enumerate()
            .map(|(i, t)| t.get(&format!("{name}[{i}]")))
            .collect()
    }
}

/// A file-system path argument (`str`, `bytes` or `os.PathLike`), which may hold a lone
/// surrogate the file-system encoding cannot encode.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum PathArg {
    /// A path the operating system can take.
    Valid(PathBuf),
    /// A path with an unencodable lone surrogate at this character index.
    Surrogate(usize),
}

impl<'a, 'py> FromPyObject<'a, 'py> for PathArg {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<PathArg> {
        let converted = or_surrogate(obj.py(), obj.extract())?;
        Ok(converted.map_or_else(PathArg::Surrogate, PathArg::Valid))
    }
}

impl PathArg {
    /// The path, or `ValueError` naming `name` and where its lone surrogate is.
    pub(crate) fn get(&self, name: &str) -> PyResult<&Path> {
        match self {
            PathArg::Valid(p) => Ok(p),
            PathArg::Surrogate(i) => Err(PyValueError::new_err(format!(
                "{name} is not a valid path: it has a lone surrogate at index {i}"
            ))),
        }
    }
}
