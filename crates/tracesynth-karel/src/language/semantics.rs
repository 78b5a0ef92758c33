//! Karel semantics as a value: what a failing action does, the bag, caps and limits.
//!
//! Implementations in the field disagree on all of these; each is a named preset here, each
//! differential-tested against its source (see `tests/test_differential.py`):
//!
//! | preset | failing action | bag | markers per cell | loops bounded by |
//! |---|---|---|---|---|
//! | `thesis` (default; HerbBenchmarks, the thesis' benchmark) | no-op | finite, used | 255 | each WHILE stops silently after `2 * max(rows + 2, cols + 2)` iterations; a safety bound of 10,000,000 events |
//! | `karel` (PyPI `karel` 1.3.0) | no-op | unlimited | 255 | 50 statement calls |
//! | `karel-for-synthesis` (PyPI 1.4.0, Bunel et al. 2018) | crash | unlimited | 9 (a 10th crashes) | 1,000 events |
//! | `leaps` (prog_policies' `KarelEnvironment` as the 30 configs of Carvalho et al. 2024 set it: `crashable=False, leaps_behaviour=True`) | no-op, except a blocked move, which turns Karel around | unlimited | 10 (an 11th put is a no-op) | 10,000 API calls (actions and perceptions); a WHILE whose state repeats ends the run |
//!
//! "255" is this crate's storage limit, not part of any source: a put onto a cell holding 255
//! markers ends the run with [`Crash::MarkerOverflow`] under every preset.

use crate::language::error::KarelError;
use serde::{Deserialize, Serialize};

/// What an action that cannot be carried out does (a move into a wall, a pick from an empty
/// cell or into a full bag, a put with an empty bag or onto a full cell).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FailureRule {
    /// Nothing happens and the run goes on.
    NoOp,
    /// The run ends with [`crate::Outcome::Crashed`]; the world is as just before the action.
    Crash,
}

/// Whether the hero's bag limits puts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum BagRule {
    /// Picks add to the bag, puts take from it, a put with an empty bag fails.
    Finite,
    /// Puts always have a marker; neither picks nor puts change [`crate::World::bag`].
    Unlimited,
}

/// The cap on WHILE iterations, per execution of a WHILE statement; reaching it ends that
/// loop silently and the program goes on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum WhileCap {
    /// `k * max(rows + 2, cols + 2)` iterations: the grid's longer side, border included,
    /// times `k` (the thesis: `k = 2`, 16 on its 8x8 boards).
    SideTimes(u32),
    /// A fixed number of iterations.
    Fixed(u32),
}

/// What a `move` with a wall (or the grid's edge) in front does.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum BlockedMove {
    /// It fails, as [`FailureRule`] says.
    #[default]
    Fail,
    /// Karel turns 180 degrees in place, a change of state that never fails: prog_policies'
    /// `leaps_behaviour` (`karel/environment.py`, `move`).
    TurnAround,
}

/// How a run's work is counted against [`Budget::max`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Counting {
    /// PyPI `karel`'s `max_func_call`: every program, statement and sequence node is a call,
    /// counted when it returns (an action statement is 1 call; IF, IFELSE, WHILE, REPEAT and
    /// each link of a statement sequence are 2: the statement and the node; the program is 1,
    /// and sequences nest to the right). A call that *starts* when more than `max` calls have
    /// returned ends the run. Conditions and loop iterations are free. An empty body (only in
    /// grammars with empty bodies, which PyPI `karel` does not accept) counts as one call, so
    /// an empty WHILE still ends.
    StatementCalls,
    /// Bunel et al.'s events: each successful action (counted after it took effect), each
    /// condition evaluation of IF, IFELSE and WHILE (the final false check included), and
    /// `n + 1` per `REPEAT(R=n, ...)` (one before each iteration, one after the last). The
    /// event that brings the count to `max` ends the run.
    Events,
    /// prog_policies' API calls (`base/environment.py`, `num_calls`): one per primitive action,
    /// whether or not it fails, and one per perception evaluated (each IF, IFELSE and WHILE
    /// condition test, the final false WHILE test included; a `NOT` is free). REPEAT and
    /// sequencing are free. The call that brings the count to `max + 1` still takes effect,
    /// except that a `move` on it does not advance (under [`BlockedMove::TurnAround`] it turns
    /// Karel around, as any blocked move; otherwise it does nothing), and then the run ends.
    ApiCalls,
}

/// A limit on the work of one run; reaching it ends the run with [`crate::Outcome::Limit`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Budget {
    /// What is counted.
    pub counting: Counting,
    /// The limit, read as [`Counting`] describes.
    pub max: u64,
}

/// A complete Karel semantics.
///
/// ```
/// use tracesynth_karel::{Semantics, FailureRule};
/// let s = Semantics::by_name("karel-for-synthesis").unwrap();
/// assert_eq!(s.failures, FailureRule::Crash);
/// assert_eq!(s.marker_cap, Some(9));
/// assert_eq!(Semantics::default(), Semantics::by_name("thesis").unwrap());
/// ```
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Semantics {
    /// The preset's name, or a name of the user's choosing.
    pub name: String,
    /// What failing actions do.
    pub failures: FailureRule,
    /// Whether the bag is finite.
    pub bag: BagRule,
    /// A put onto a cell already holding this many markers fails (`None`: no cap below 255).
    pub marker_cap: Option<u8>,
    /// The per-loop WHILE cap, if any.
    pub while_cap: Option<WhileCap>,
    /// The per-run budget, if any. Every preset has one; a semantics with neither a budget
    /// nor a WHILE cap runs a WHILE whose condition stays true forever.
    pub budget: Option<Budget>,
    /// What a blocked `move` does (absent from semantics serialized before it: `Fail`).
    #[serde(default)]
    pub blocked_move: BlockedMove,
    /// prog_policies' WHILE guard (`base/dsl_nodes/dsl_nodes.py`, `While`): each time a WHILE's
    /// condition holds, the state (hero cell and heading, marker counts; walls and bag
    /// ignored) is compared with every state that same WHILE statement recorded earlier in
    /// the run, even in an earlier execution of the loop; a repeat ends the run with
    /// [`crate::Crash::RepeatedState`], otherwise the state is recorded and the body runs. The
    /// records take a few dozen bytes per WHILE iteration and per marker change, so the
    /// budget bounds them (absent from semantics serialized before it: `false`).
    #[serde(default)]
    pub while_guard: bool,
}

impl Semantics {
    /// The thesis' semantics (HerbBenchmarks): failures are no-ops, a finite bag, and each
    /// WHILE stops silently after `2 * max(rows + 2, cols + 2)` iterations. The budget of
    /// 10,000,000 events is tracesynth's own guard against runaway nesting, far above any
    /// run of the thesis' benchmark (the original had none).
    pub fn thesis() -> Semantics {
        Semantics {
            name: "thesis".into(),
            failures: FailureRule::NoOp,
            bag: BagRule::Finite,
            marker_cap: None,
            while_cap: Some(WhileCap::SideTimes(2)),
            budget: Some(Budget {
                counting: Counting::Events,
                max: 10_000_000,
            }),
            blocked_move: BlockedMove::Fail,
            while_guard: false,
        }
    }

    /// PyPI `karel` 1.3.0: failures are no-ops, an unlimited bag, no marker cap, and
    /// `max_func_call = 50` statement calls.
    pub fn karel() -> Semantics {
        Semantics {
            name: "karel".into(),
            failures: FailureRule::NoOp,
            bag: BagRule::Unlimited,
            marker_cap: None,
            while_cap: None,
            budget: Some(Budget {
                counting: Counting::StatementCalls,
                max: 50,
            }),
            blocked_move: BlockedMove::Fail,
            while_guard: false,
        }
    }

    /// PyPI `karel-for-synthesis` 1.4.0 (Bunel et al. 2018): a move into a wall, a pick from
    /// an empty cell and a 10th marker on a cell crash; an unlimited bag; 1,000 events.
    pub fn karel_for_synthesis() -> Semantics {
        Semantics {
            name: "karel-for-synthesis".into(),
            failures: FailureRule::Crash,
            bag: BagRule::Unlimited,
            marker_cap: Some(9),
            while_cap: None,
            budget: Some(Budget {
                counting: Counting::Events,
                max: 1000,
            }),
            blocked_move: BlockedMove::Fail,
            while_guard: false,
        }
    }

    /// prog_policies' `KarelEnvironment` as all 30 of its paper configs run it
    /// (`crashable=False, leaps_behaviour=True, max_calls=10000`): a blocked move turns Karel
    /// around, a pick from an empty cell and a put onto a cell holding 10 markers are no-ops,
    /// an unlimited bag, 10,000 API calls, and the WHILE guard ([`Semantics::while_guard`]).
    pub fn leaps() -> Semantics {
        Semantics {
            name: "leaps".into(),
            failures: FailureRule::NoOp,
            bag: BagRule::Unlimited,
            marker_cap: Some(10),
            while_cap: None,
            budget: Some(Budget {
                counting: Counting::ApiCalls,
                max: 10_000,
            }),
            blocked_move: BlockedMove::TurnAround,
            while_guard: true,
        }
    }

    /// The preset called `name`: `thesis`, `karel`, `karel-for-synthesis` or `leaps`.
    pub fn by_name(name: &str) -> Result<Semantics, KarelError> {
        match name {
            "thesis" => Ok(Semantics::thesis()),
            "karel" => Ok(Semantics::karel()),
            "karel-for-synthesis" => Ok(Semantics::karel_for_synthesis()),
            "leaps" => Ok(Semantics::leaps()),
            _ => Err(KarelError::invalid(format!(
                "unknown semantics {name:?}; known: thesis, karel, karel-for-synthesis, leaps"
            ))),
        }
    }

    /// The WHILE cap in iterations on a world of `rows x cols` interior cells.
    pub fn while_iterations(&self, rows: usize, cols: usize) -> Option<u64> {
        self.while_cap.map(|cap| match cap {
            WhileCap::SideTimes(k) => k as u64 * (rows.max(cols) as u64 + 2),
            WhileCap::Fixed(n) => n as u64,
        })
    }
}

impl Default for Semantics {
    /// The thesis' semantics.
    fn default() -> Self {
        Semantics::thesis()
    }
}
