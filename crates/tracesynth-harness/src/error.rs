//! The harness's error: a message naming the file, line, problem or field at fault, which
//! each domain wraps in its own error type.

use std::fmt;

/// Why a benchmark run could not go on; the message names the file, line or problem.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BenchError(pub String);

impl fmt::Display for BenchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BenchError {}

pub(crate) fn fail(message: impl Into<String>) -> BenchError {
    BenchError(message.into())
}
