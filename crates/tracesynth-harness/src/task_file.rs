//! Task files: a domain's named env tasks in one versioned JSON document, each checked on read.
//!
//! Every domain's task file has the same frame,
//!
//! ```text
//! { "format": "<the domain's format name>", "version": 1, "default": "<a task's name>",
//!   ...what the domain's tasks share (the robot-and-ball world), if anything...,
//!   "tasks": { "<name>": { ...the domain's task... }, ... } }
//! ```
//!
//! and a domain says only what differs ([`TaskCodec`]): its format name and version, how a
//! task is checked and made ready, and what the tasks share. [`TaskFile::from_json`] reads
//! the frame, refuses another format or version, checks the shared part and every task (the
//! error names the task and field), and that the default task is in the file.

use serde::de::DeserializeOwned;
use serde::Deserialize;
use std::collections::BTreeMap;

/// What a domain's task file holds inside the shared frame.
pub trait TaskCodec {
    /// A task as the file spells it.
    type Task: DeserializeOwned;
    /// A task checked and ready to run.
    type Ready;
    /// The top-level fields besides the frame's, which every task shares
    /// ([`NothingShared`] when there are none).
    type Shared: DeserializeOwned;
    /// The domain's error.
    type Error;
    /// The `format` field of every task file of the domain.
    const FORMAT: &'static str;
    /// The version this library reads.
    const VERSION: u32;
    /// What errors call a file that does not parse (`"task file"`).
    const WHAT: &'static str;

    /// Checks the shared fields (nothing to check, unless the domain says otherwise).
    fn check_shared(_shared: &Self::Shared) -> Result<(), Self::Error> {
        Ok(())
    }
    /// Checks the task named `name` and makes it ready; errors name the task and field.
    fn ready(
        name: &str,
        task: &Self::Task,
        shared: &Self::Shared,
    ) -> Result<Self::Ready, Self::Error>;
    /// The domain's error saying `message`.
    fn invalid(message: String) -> Self::Error;
}

/// The shared part of a task file whose tasks share nothing: no further top-level field.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NothingShared {}

/// A task file read and checked: the default task's name, what the tasks share, and the
/// ready tasks by name.
pub struct TaskFile<C: TaskCodec> {
    /// The task an env runs when none is named.
    pub default: String,
    /// What the tasks share.
    pub shared: C::Shared,
    /// The tasks, ready, by name.
    pub tasks: BTreeMap<String, C::Ready>,
}

/// A domain's ready tasks by name, in name order, as an env looks them up: a name not in
/// the table is an error that lists every name the table has.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskTable<R>(BTreeMap<String, R>);

impl<R> TaskTable<R> {
    /// The task named `name`; otherwise the error `unknown task "name"; known: a, b` followed
    /// by `besides` (the names a domain makes up on the fly, `""` when there are none).
    pub fn find(&self, name: &str, besides: &str) -> Result<&R, String> {
        self.0.get(name).ok_or_else(|| {
            let known = self.names().collect::<Vec<_>>().join(", ");
            format!("unknown task {name:?}; known: {known}{besides}")
        })
    }

    /// The tasks' names, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.0.keys().map(String::as_str)
    }

    /// Adds `other`'s tasks; a name in both takes `other`'s task.
    pub fn extend(&mut self, other: TaskTable<R>) {
        self.0.extend(other.0);
    }
}

impl<R> From<BTreeMap<String, R>> for TaskTable<R> {
    fn from(tasks: BTreeMap<String, R>) -> TaskTable<R> {
        TaskTable(tasks)
    }
}

/// The frame as the file spells it; the fields it does not name are the shared part's.
#[derive(Deserialize)]
#[serde(bound = "T: DeserializeOwned")]
struct Frame<T> {
    format: String,
    version: u32,
    default: String,
    tasks: BTreeMap<String, T>,
}

/// The fields of [`Frame`].
const FRAME_FIELDS: [&str; 4] = ["format", "version", "default", "tasks"];

impl<C: TaskCodec> TaskFile<C> {
    /// Reads a task file, checking the shared part and every task.
    pub fn from_json(text: &str) -> Result<TaskFile<C>, C::Error> {
        let not_one = |e: serde_json::Error| C::invalid(format!("not a {}: {e}", C::WHAT));
        let fields: serde_json::Map<String, serde_json::Value> =
            serde_json::from_str(text).map_err(not_one)?;
        let (fields, shared): (serde_json::Map<_, _>, serde_json::Map<_, _>) =
            (fields.into_iter()).partition(|(k, _)| FRAME_FIELDS.contains(&k.as_str()));
        // The shared part first, so that a field neither part names is the error, as a
        // struct that denies unknown fields reports it, before any field found missing.
        let shared: C::Shared =
            serde_json::from_value(serde_json::Value::Object(shared)).map_err(not_one)?;
        let frame: Frame<C::Task> =
            serde_json::from_value(serde_json::Value::Object(fields)).map_err(not_one)?;
        if frame.format != C::FORMAT || frame.version != C::VERSION {
            return Err(C::invalid(format!(
                "a task file has format {:?} version {}, got {:?} version {}",
                C::FORMAT,
                C::VERSION,
                frame.format,
                frame.version
            )));
        }
        C::check_shared(&shared)?;
        let tasks = (frame.tasks.iter())
            .map(|(name, t)| C::ready(name, t, &shared).map(|r| (name.clone(), r)))
            .collect::<Result<BTreeMap<_, _>, _>>()?;
        if !tasks.contains_key(&frame.default) {
            return Err(C::invalid(format!(
                "the default task {:?} is not in the file",
                frame.default
            )));
        }
        Ok(TaskFile {
            default: frame.default,
            shared,
            tasks,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tasks that are numbers below the file's shared `limit`.
    struct Numbers;

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Limit {
        limit: u32,
    }

    impl TaskCodec for Numbers {
        type Task = u32;
        type Ready = u32;
        type Shared = Limit;
        type Error = String;
        const FORMAT: &'static str = "numbers";
        const VERSION: u32 = 1;
        const WHAT: &'static str = "number file";

        fn check_shared(shared: &Limit) -> Result<(), String> {
            (shared.limit > 0)
                .then_some(())
                .ok_or_else(|| "limit: must be positive".to_string())
        }
        fn ready(name: &str, task: &u32, shared: &Limit) -> Result<u32, String> {
            (*task < shared.limit)
                .then_some(*task)
                .ok_or_else(|| format!("task {name:?}: {task} is not below the limit"))
        }
        fn invalid(message: String) -> String {
            message
        }
    }

    fn read(text: &str) -> Result<TaskFile<Numbers>, String> {
        TaskFile::<Numbers>::from_json(text)
    }

    #[test]
    fn a_file_reads_with_its_shared_part_and_ready_tasks() {
        let file = read(
            r#"{"format": "numbers", "version": 1, "default": "a", "limit": 9,
                "tasks": {"a": 1, "b": 8}}"#,
        )
        .unwrap();
        assert_eq!(file.default, "a");
        assert_eq!(file.shared.limit, 9);
        assert_eq!(
            file.tasks.into_iter().collect::<Vec<_>>(),
            [("a".into(), 1), ("b".into(), 8)]
        );
    }

    #[test]
    fn faults_are_named() {
        let cases = [
            (
                r#"{"format": "words", "version": 1, "default": "a", "limit": 9, "tasks": {"a": 1}}"#,
                "a task file has format \"numbers\" version 1, got \"words\" version 1",
            ),
            (
                r#"{"format": "numbers", "version": 2, "default": "a", "limit": 9, "tasks": {"a": 1}}"#,
                "version 1, got \"numbers\" version 2",
            ),
            (
                r#"{"format": "numbers", "version": 1, "default": "z", "limit": 9, "tasks": {"a": 1}}"#,
                "the default task \"z\" is not in the file",
            ),
            (
                r#"{"format": "numbers", "version": 1, "default": "a", "limit": 1, "tasks": {"a": 1}}"#,
                "task \"a\": 1 is not below the limit",
            ),
            (
                r#"{"format": "numbers", "version": 1, "default": "a", "limit": 0, "tasks": {"a": 1}}"#,
                "limit: must be positive",
            ),
            (
                r#"{"format": "numbers", "version": 1, "default": "a", "limit": 9, "extra": 0,
                 "tasks": {"a": 1}}"#,
                "not a number file: unknown field `extra`",
            ),
            (
                r#"{"format": "numbers", "version": 1, "default": "a", "tasks": {"a": 1}}"#,
                "not a number file: missing field `limit`",
            ),
            ("[", "not a number file"),
        ];
        for (text, expected) in cases {
            let e = read(text).err().unwrap();
            assert!(e.contains(expected), "{expected:?} in {e:?}");
        }
    }
}
