//! A results file: JSON lines of [`BenchRow`]s with one writer at a time.
//!
//! A run appends each row whole and flushed as it finishes, so a killed run leaves at most a
//! torn last line, which the next writer mends. Two writers on one file would interleave or
//! duplicate rows (each resumes from what it read before the other wrote), so opening a file
//! for writing takes an advisory lock ([`std::fs::File::try_lock`], `flock` on Unix) on a
//! sidecar file `.NAME.lock` beside it, and a second writer is refused with an error that
//! says which process holds it. The lock lives in a sidecar because mending rewrites the
//! results file by a rename, which would leave a lock on the old file guarding nothing; the
//! sidecar is never removed, since removing it while another process waits on it would let
//! two writers in. The lock is the kernel's: it is released when its holder exits, however it
//! exits, so a killed run never leaves a stale lock behind.
//!
//! Readers need no lock: they see whole rows and at most a torn last line, which
//! [`read_rows`] drops.

use crate::error::{fail, BenchError};
use crate::files::write_atomically;
use crate::row::BenchRow;
use std::collections::HashSet;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// A results file opened for appending, locked against other writers until dropped.
#[derive(Debug)]
pub struct ResultsFile {
    path: PathBuf,
    file: File,
    rows: Vec<BenchRow>,
    keys: HashSet<String>,
    _lock: File,
}

impl ResultsFile {
    /// Locks `path` against other writers, reads its rows and mends a torn end. Refused when
    /// another process (or another `ResultsFile` in this one) is writing the file, or when a
    /// line other than the last is not a row, or when the file holds one unit's row twice.
    pub fn open(path: &Path) -> Result<ResultsFile, BenchError> {
        let lock = take_lock(path)?;
        let (rows, mend) = read_file(path)?;
        let mut keys = HashSet::with_capacity(rows.len());
        if let Some(twice) = rows.iter().find(|r| !keys.insert(r.key())) {
            return Err(fail(format!(
                "{} holds two rows of problem {:?}, configuration {:?}: it was written by two \
                 runs at once; `tracesynth bench merge` keeps one of each",
                path.display(),
                twice.problem,
                twice.config.name
            )));
        }
        if mend {
            rewrite(path, &rows)?;
        }
        let file = OpenOptions::new()
            .append(true)
            .create(true)
            .open(path)
            .map_err(|e| fail(format!("cannot write {}: {e}", path.display())))?;
        Ok(ResultsFile {
            path: path.to_path_buf(),
            file,
            rows,
            keys,
            _lock: lock,
        })
    }

    /// The rows the file holds, those it had when opened and then those appended, in order.
    pub fn rows(&self) -> &[BenchRow] {
        &self.rows
    }

    /// The rows, giving up the lock.
    pub fn into_rows(self) -> Vec<BenchRow> {
        self.rows
    }

    /// Whether the file holds a row of the unit `key` ([`BenchRow::key`]).
    pub fn holds(&self, key: &str) -> bool {
        self.keys.contains(key)
    }

    /// Appends `row` and its newline, flushed, unless the file holds its unit already (a
    /// retried task that finished twice): returns whether it was written.
    pub fn append(&mut self, row: BenchRow) -> Result<bool, BenchError> {
        if !self.keys.insert(row.key()) {
            return Ok(false);
        }
        let line = serde_json::to_string(&row).expect("rows serialize") + "\n";
        self.file
            .write_all(line.as_bytes())
            .and_then(|()| self.file.flush())
            .map_err(|e| fail(format!("cannot write {}: {e}", self.path.display())))?;
        self.rows.push(row);
        Ok(true)
    }
}

/// The sidecar lock of `path`, taken, with this process' id written into it for the message
/// a second writer gets.
fn take_lock(path: &Path) -> Result<File, BenchError> {
    let lock_path = lock_path(path)?;
    let mut lock = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&lock_path)
        .map_err(|e| fail(format!("cannot open the lock {}: {e}", lock_path.display())))?;
    match lock.try_lock() {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => {
            let mut holder = String::new();
            let _ = lock.read_to_string(&mut holder);
            let holder = match holder.trim() {
                "" => String::new(),
                pid => format!(" (process {pid})"),
            };
            return Err(fail(format!(
                "{} is being written by another run{holder}: wait for it to finish, or write \
                 to another file and combine them with `tracesynth bench merge`",
                path.display()
            )));
        }
        Err(TryLockError::Error(e)) => {
            return Err(fail(format!("cannot lock {}: {e}", lock_path.display())))
        }
    }
    let pid = std::process::id().to_string();
    lock.set_len(0)
        .and_then(|()| lock.seek(SeekFrom::Start(0)))
        .and_then(|_| lock.write_all(pid.as_bytes()))
        .map_err(|e| {
            fail(format!(
                "cannot write the lock {}: {e}",
                lock_path.display()
            ))
        })?;
    Ok(lock)
}

/// `.NAME.lock` beside `path`.
fn lock_path(path: &Path) -> Result<PathBuf, BenchError> {
    let name = path
        .file_name()
        .ok_or_else(|| fail(format!("{} is not a file path", path.display())))?;
    let mut lock = std::ffi::OsString::from(".");
    lock.push(name);
    lock.push(".lock");
    Ok(path.with_file_name(lock))
}

/// Reads the rows of a results file, dropping a torn last line (a run killed mid-write);
/// every other line must be a row. A missing file holds no rows.
pub fn read_rows(path: &Path) -> Result<Vec<BenchRow>, BenchError> {
    read_file(path).map(|(rows, _)| rows)
}

/// The rows of a results file, and whether its end needs mending before rows can be appended
/// (a torn last line, or a last row without its newline).
fn read_file(path: &Path) -> Result<(Vec<BenchRow>, bool), BenchError> {
    let text = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok((Vec::new(), false)),
        Err(e) => return Err(fail(format!("cannot read {}: {e}", path.display()))),
    };
    let lines: Vec<&str> = text.lines().collect();
    let mut rows = Vec::with_capacity(lines.len());
    let mut torn = false;
    for (i, line) in lines.iter().enumerate() {
        match serde_json::from_str::<BenchRow>(line) {
            Ok(row) => rows.push(row),
            Err(_) if i + 1 == lines.len() => torn = true,
            Err(e) => {
                return Err(fail(format!(
                    "{}, line {}: not a result row: {e}",
                    path.display(),
                    i + 1
                )))
            }
        }
    }
    Ok((rows, torn || !(text.is_empty() || text.ends_with('\n'))))
}

/// Rewrites `out` with exactly `rows` (dropping a torn last line), atomically.
fn rewrite(out: &Path, rows: &[BenchRow]) -> Result<(), BenchError> {
    let text: String = rows
        .iter()
        .map(|r| serde_json::to_string(r).expect("rows serialize") + "\n")
        .collect();
    write_atomically(out, text.as_bytes())
}
