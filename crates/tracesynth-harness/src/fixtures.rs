//! What every domain's tests of the runner need: a scratch directory for a results file, and
//! rows in a form two runs can be compared in.

use crate::runner::BenchRow;
use std::path::PathBuf;

/// A fresh, empty directory under the system's temporary one, named by `tag` and the
/// process, for one test's files.
pub fn scratch_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tracesynth-{tag}{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("the temporary directory is writable");
    dir
}

/// `rows` as any run of the same keys gives them, whatever its thread count or order: the
/// timings zeroed, sorted by key.
pub fn comparable(mut rows: Vec<BenchRow>) -> Vec<BenchRow> {
    for r in &mut rows {
        r.seconds = 0.0;
    }
    rows.sort_by_key(BenchRow::key);
    rows
}
