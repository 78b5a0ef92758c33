//! Which units of a sweep a run takes: some problems by id, one shard of N, or both.
//!
//! A sweep is every (problem, configuration) unit under one set of limits and one prior. A
//! batch scheduler runs it as N independent jobs, job I taking `--shard I/N`; their results
//! files, combined by [`merge`](crate::merge::merge), hold the whole sweep once. A unit's shard is a
//! stable hash ([`fnv`]) of its resume key modulo N, so it depends on that unit alone: adding
//! a problem or a configuration to a sweep moves no unit that ran already to another shard,
//! and each shard's file resumes on its own.

use crate::error::{fail, BenchError};
use crate::hashing::fnv;
use std::collections::HashSet;
use std::fmt;
use std::str::FromStr;

/// Shard `index` of `count` (1-based, as `I/N` on the command line).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    index: u64,
    count: u64,
}

impl Shard {
    /// Shard `index` of `count`, `1 <= index <= count`.
    pub fn new(index: u64, count: u64) -> Result<Shard, BenchError> {
        if count == 0 || index == 0 || index > count {
            return Err(fail(format!(
                "a shard is I/N with 1 <= I <= N, got {index}/{count}"
            )));
        }
        Ok(Shard { index, count })
    }

    /// Whether the unit with resume key `key` is in this shard.
    pub fn takes(&self, key: &str) -> bool {
        fnv(key) % self.count == self.index - 1
    }
}

impl FromStr for Shard {
    type Err = BenchError;

    /// `I/N`, as `2/3`.
    fn from_str(text: &str) -> Result<Shard, BenchError> {
        let bad = || fail(format!("a shard is I/N such as 2/3, got {text:?}"));
        let (index, count) = text.split_once('/').ok_or_else(bad)?;
        let number = |t: &str| t.trim().parse::<u64>().map_err(|_| bad());
        Shard::new(number(index)?, number(count)?)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The units a run takes: all of them by default.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Selection {
    /// Only the units of this shard.
    pub shard: Option<Shard>,
    /// Only the units of these problems (by id).
    pub problems: Option<Vec<String>>,
}

impl Selection {
    /// The selected problems' ids as a set, each checked against `ids`, the set's problems:
    /// an unknown id is an error naming it (a typo would otherwise run nothing).
    pub(crate) fn problems<'a>(
        &'a self,
        ids: impl Iterator<Item = &'a str>,
    ) -> Result<Option<HashSet<&'a str>>, BenchError> {
        let Some(wanted) = &self.problems else {
            return Ok(None);
        };
        let known: HashSet<&str> = ids.collect();
        if let Some(missing) = wanted.iter().find(|id| !known.contains(id.as_str())) {
            let mut some: Vec<&str> = known.iter().copied().collect();
            some.sort_unstable();
            some.truncate(5);
            return Err(fail(format!(
                "no problem {missing:?} in the set (its ids are like {})",
                some.join(", ")
            )));
        }
        Ok(Some(wanted.iter().map(String::as_str).collect()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_refuse_what_is_not_one() {
        assert_eq!("2/3".parse::<Shard>().unwrap(), Shard::new(2, 3).unwrap());
        assert_eq!(Shard::new(2, 3).unwrap().to_string(), "2/3");
        for bad in ["0/3", "4/3", "1/0", "3", "a/b", "1/2/3", ""] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(e.0.contains("I/N"), "{bad}: {e}");
        }
    }

    #[test]
    fn the_shards_of_n_cover_every_key_once() {
        for count in 1..6 {
            let shards: Vec<Shard> = (1..=count).map(|i| Shard::new(i, count).unwrap()).collect();
            for k in 0..500 {
                let key = format!("problem-{k}\u{0}baseline");
                let takers = shards.iter().filter(|s| s.takes(&key)).count();
                assert_eq!(takers, 1, "{key:?} with {count} shards");
            }
        }
    }

    #[test]
    fn shards_are_balanced_within_a_fifth() {
        let shards: Vec<Shard> = (1..=4).map(|i| Shard::new(i, 4).unwrap()).collect();
        let keys: Vec<String> = (0..2000).map(|k| format!("p{k}\u{0}probe")).collect();
        for shard in &shards {
            let n = keys.iter().filter(|k| shard.takes(k)).count();
            assert!((400..=600).contains(&n), "{shard}: {n} of 2000");
        }
    }

    #[test]
    fn unknown_problems_are_named() {
        let selection = Selection {
            problems: Some(vec!["a".into(), "zz".into()]),
            ..Selection::default()
        };
        let e = selection.problems(["a", "b"].into_iter()).unwrap_err();
        assert!(e.0.contains("\"zz\""), "{e}");
        let all = Selection::default();
        assert_eq!(all.problems(["a"].into_iter()).unwrap(), None);
    }
}
