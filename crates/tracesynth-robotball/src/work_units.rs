//! The work a grid run does, as the engine counts it: the run's budget is [`PRIMITIVES_PER_CELL`]` * n * n` primitives (checked before each runs:
//! a primitive runs iff fewer than the budget have run, [`Work::CHECK_BELOW`], then counts
//! one). Work is tracked only when a program of the search's depth could reach the budget of
//! some example's grid ([`GridDomain::work_bound`]). The budget depends on the grid's side,
//! while the engine compares all work against one limit per problem
//! ([`TraceSupport::work_limit`]). That is enough: a run never leaves its grid, and each
//! context's steps only compose with steps of the same trace, so work is counted in units
//! scaled per side: the limit is a number `M` ([`work_limit`]) and a primitive on a grid of
//! side `n`, whose budget is `L`, counts `u = ceil(M / L)` units, with `M` chosen so that
//! `c * u < M` iff `c < L` for every count `c` on every side: every budget check passes or
//! fails as the interpreter's does, and the work compared at one context is in one unit.
//! (With one side, `M = L` and `u = 1`.) Only when no such `M` fits the engine's work counts
//! (sides far larger than the shipped tasks') does the domain give no trace support, and the
//! search falls back to observational equivalence.
//! At the default depth of 8 the budget can bind only on grids of side 3 or less; at depth 9
//! (the shipped 21-node tasks) on sides up to 6, at depth 10 (two nested loops) on any.

use crate::{GridDomain, Kind, PRIMITIVES_PER_CELL, WHILE_CAP_PER_SIDE};
use tracesynth_engine::{work_bound, TraceSupport, Work};

/// The primitives a run on a grid of side `size` may execute.
pub(crate) fn budget(size: u8) -> u64 {
    (PRIMITIVES_PER_CELL as u64) * u64::from(size) * u64::from(size)
}

/// The common work limit `M` of grids of sides `sizes`, and so the unit a primitive counts on
/// each ([`unit`]): the least `M` such that on every side `n`, with budget `L` and unit
/// `u = ceil(M / L)`, `(L - 1) * u < M`, so that `c * u < M` iff `c < L` for every count `c`.
/// With one side `M = L` and `u = 1`; `M = L * (L - 1)` for the largest budget always works
/// (every `[M / L, M / (L - 1))` then holds an integer), so `M` is at most that: 65,280 for
/// sides up to 8. `None` when `M` does not fit the engine's work counts with room for a check
/// (which saturate at their largest value, so a count past `M` stays past it).
pub(crate) fn work_limit(sizes: impl Iterator<Item = u8>) -> Option<u64> {
    let mut budgets: Vec<u64> = sizes.map(budget).collect();
    budgets.sort_unstable();
    budgets.dedup();
    let &most = budgets.last()?;
    let exact = |m: u64| budgets.iter().all(|&l| (l - 1) * m.div_ceil(l) < m);
    let surely = most * (most - 1).max(1);
    let limit = (most..surely.min(most + SEARCHED))
        .find(|&m| exact(m))
        .unwrap_or(surely);
    (limit + 2 <= largest_count()).then_some(limit)
}

/// Limits tried before the one that always works.
const SEARCHED: u64 = 1 << 16;

/// The unit a primitive counts on a grid of side `size` under limit `limit` ([`work_limit`]).
pub(crate) fn unit(limit: u64, size: u8) -> u64 {
    limit.div_ceil(budget(size))
}

/// The largest count [`Work`] holds (its counts saturate there), whatever its width.
fn largest_count() -> u64 {
    u64::from(Work::count(1).repeated(u64::MAX).done)
}

/// The iterations a `WHILE` may run on a grid of side `size`.
pub(crate) fn while_cap(size: u8) -> u64 {
    (WHILE_CAP_PER_SIDE as u64) * u64::from(size)
}

impl GridDomain {
    /// See [`tracesynth_engine::Domain::trace_support`] for a problem whose examples' grids
    /// have the sides `sizes`, which alone decide it: every grid problem has signatures (every
    /// `WHILE` is capped, so every run ends); the work is tracked, against the limit of
    /// [`work_limit`], when a program of depth at most `max_depth` could reach the budget of
    /// some example's grid; `None` when that limit does not fit 32-bit counts.
    pub(crate) fn support_on_sides(
        &self,
        sizes: impl Iterator<Item = u8> + Clone,
        max_depth: usize,
    ) -> Option<TraceSupport> {
        let binds = sizes
            .clone()
            .any(|n| self.work_bound(max_depth, while_cap(n)) > budget(n));
        if !binds {
            return Some(TraceSupport {
                work_limit: None,
                approximate: false,
            });
        }
        Some(TraceSupport {
            work_limit: Some(work_limit(sizes)?),
            approximate: false,
        })
    }

    /// An upper bound on the primitives any program of depth at most `max_depth` executes in
    /// one run, with each `WHILE` running at most `cap` iterations. A run of `k` primitives
    /// passes every budget check iff `k <= budget`, so the budget can bind iff this exceeds it.
    pub(crate) fn work_bound(&self, max_depth: usize, cap: u64) -> u64 {
        work_bound(&self.grammar, max_depth, |rule, kids| {
            let kid = |j: usize| kids.get(j).copied().unwrap_or(0);
            match self.kind(rule) {
                Kind::Prim(_) => 1,
                Kind::Pass => kid(0),
                Kind::Seq => kid(0).saturating_add(kid(1)),
                Kind::If => kid(1).max(kid(2)),
                Kind::While => cap.saturating_mul(kid(1)),
                Kind::Cond(_) => 0,
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GridState;
    use tracesynth_engine::{Domain, Example, MatchMode, Problem};

    #[test]
    fn work_is_tracked_only_when_the_budget_can_bind_against_one_common_limit() {
        let d = GridDomain::new();
        let example = |size: u8| {
            let s = GridState {
                robot: (0, 0),
                ball: (0, 0),
                holds: false,
                size,
            };
            Example {
                input: s,
                trace: vec![s],
                output: s,
            }
        };
        let one = Problem::new(vec![example(4), example(4)], MatchMode::Exact);
        let mixed = Problem::new(vec![example(4), example(5)], MatchMode::Exact);
        // Depth 8 holds no nested loop: at most a few primitives per iteration.
        assert!(d.work_bound(8, while_cap(4)) <= budget(4));
        assert_eq!(
            d.trace_support(&one, 8),
            Some(TraceSupport {
                work_limit: None,
                approximate: false,
            })
        );
        assert_eq!(
            d.trace_support(&mixed, 8),
            Some(TraceSupport {
                work_limit: None,
                approximate: false,
            })
        );
        // Depth 10 nests two loops: (4n)^2 primitives exceed 4n^2.
        assert!(d.work_bound(10, while_cap(4)) > budget(4));
        assert_eq!(
            d.trace_support(&one, 10),
            Some(TraceSupport {
                work_limit: Some(64),
                approximate: false,
            })
        );
        // Sides 4 and 5: budgets 64 and 100, one limit.
        let limit = d.trace_support(&mixed, 10).unwrap().work_limit.unwrap();
        assert_eq!(Some(limit), work_limit([4, 5].into_iter()));
        assert_eq!(
            work_limit([7, 7].into_iter()),
            Some(budget(7)),
            "one side: its budget"
        );
    }

    /// A common limit makes every side's budget checks exact, for every set of sides up to 8
    /// (the shipped tasks') and for any set it returns one for beyond.
    #[test]
    fn one_limit_checks_every_sides_budget_exactly() {
        let mut sets: Vec<Vec<u8>> = (1u16..1 << 8)
            .map(|mask| (1..=8).filter(|n| mask & (1 << (n - 1)) != 0).collect())
            .collect();
        sets.extend([vec![30, 31, 60, 64], vec![200, 255], (2..=255).collect()]);
        for sizes in sets {
            let Some(m) = work_limit(sizes.iter().copied()) else {
                assert!(sizes.iter().any(|&n| n > 8), "{sizes:?}");
                continue;
            };
            if sizes.iter().all(|&n| n <= 8) {
                assert!(m <= 65_280, "{sizes:?}: {m}");
            }
            for &n in &sizes {
                let (l, u) = (budget(n), unit(m, n));
                assert!((l - 1) * u < m && l * u >= m, "{sizes:?}: side {n} of {m}");
            }
        }
    }
}
