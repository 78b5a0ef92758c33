//! Combining results: the shards of a sweep, or runs on several machines, into one set of
//! rows with each unit once.
//!
//! Two rows are of the same unit when their resume keys ([`BenchRow::key`]: problem,
//! configuration, limits, prior) are equal. A search is deterministic, so two rows of one unit
//! agree on everything but their wall time (`seconds`): such a pair is a *duplicate* (a unit
//! run twice, by two runs writing one file or by overlapping shards), and the first is kept.
//! Rows of one unit that disagree on anything else are a *conflict*: they came from different
//! code or data, and no choice between them is safe, so merging refuses and names the unit.

use crate::error::{fail, BenchError};
use crate::row::BenchRow;
use std::collections::HashMap;

/// Rows with each unit once, and how many duplicates were dropped.
#[derive(Clone, Debug, PartialEq)]
pub struct Merged {
    /// The rows, each unit's first in the order given.
    pub rows: Vec<BenchRow>,
    /// Rows dropped as duplicates of an earlier row of their unit.
    pub duplicates: usize,
}

/// Merges `rows` (the rows of several files, one after another): see the [module
/// docs](self). `source` names where row `i` came from, for a conflict's message.
pub fn merge(
    rows: impl IntoIterator<Item = BenchRow>,
    source: impl Fn(usize) -> String,
) -> Result<Merged, BenchError> {
    let mut first: HashMap<String, usize> = HashMap::new();
    let mut kept: Vec<(usize, BenchRow)> = Vec::new();
    let mut duplicates = 0;
    for (i, row) in rows.into_iter().enumerate() {
        let key = row.key();
        match first.get(&key) {
            None => {
                first.insert(key, kept.len());
                kept.push((i, row));
            }
            Some(&at) if same_outcome(&kept[at].1, &row) => duplicates += 1,
            Some(&at) => {
                return Err(fail(format!(
                    "conflicting rows for problem {:?}, configuration {:?}: {} and {} \
                     disagree on {}; they came from different code or data, so neither is kept",
                    row.problem,
                    row.config.name,
                    source(kept[at].0),
                    source(i),
                    differences(&kept[at].1, &row).join(", ")
                )))
            }
        }
    }
    Ok(Merged {
        rows: kept.into_iter().map(|(_, row)| row).collect(),
        duplicates,
    })
}

/// Whether two rows of one unit agree on everything but their wall time.
fn same_outcome(a: &BenchRow, b: &BenchRow) -> bool {
    differences(a, b).is_empty()
}

/// The fields (by their JSON names) two rows disagree on, wall time aside.
fn differences(a: &BenchRow, b: &BenchRow) -> Vec<String> {
    let fields = |r: &BenchRow| match serde_json::to_value(r).expect("rows serialize") {
        serde_json::Value::Object(fields) => fields,
        _ => unreachable!("a row serializes as an object"),
    };
    let (a, b) = (fields(a), fields(b));
    a.iter()
        .filter(|(name, value)| name.as_str() != "seconds" && b.get(name.as_str()) != Some(value))
        .map(|(name, _)| name.clone())
        .collect()
}
