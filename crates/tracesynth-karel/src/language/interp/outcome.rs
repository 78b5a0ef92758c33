//! How a run ended and what it counted: the interpreter's answer besides the world.

use crate::language::semantics::Counting;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Why a run crashed (only under [`FailureRule::Crash`], except [`Crash::MarkerOverflow`] and
/// [`Crash::RepeatedState`]).
///
/// [`FailureRule::Crash`]: crate::FailureRule::Crash
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Crash {
    /// `move` with a wall in front.
    MoveIntoWall,
    /// `pickMarker` on a cell without markers.
    PickFromEmptyCell,
    /// `putMarker` with an empty finite bag.
    PutWithEmptyBag,
    /// `pickMarker` with a finite bag already holding `u32::MAX` markers.
    BagFull,
    /// `putMarker` onto a cell at the semantics' marker cap.
    CellFull,
    /// `putMarker` onto a cell holding 255 markers, the storage limit (any semantics).
    MarkerOverflow,
    /// A WHILE's condition held in a state that same WHILE statement had seen it hold in
    /// before (only under [`Semantics::while_guard`]); the world is that state.
    ///
    /// [`Semantics::while_guard`]: crate::Semantics::while_guard
    RepeatedState,
}

impl fmt::Display for Crash {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Crash::MoveIntoWall => "move into wall",
            Crash::PickFromEmptyCell => "pick from empty cell",
            Crash::PutWithEmptyBag => "put with empty bag",
            Crash::BagFull => "pick into a full bag",
            Crash::CellFull => "too many markers on a cell",
            Crash::MarkerOverflow => "more than 255 markers on a cell",
            Crash::RepeatedState => "a WHILE loop repeated a state",
        })
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Outcome {
    /// The program ran to its end.
    Finished,
    /// An action failed under a crashing semantics, or a WHILE repeated a state
    /// ([`Crash::RepeatedState`]); the world is as just before the action, or that state.
    Crashed(Crash),
    /// The semantics' budget ran out; the world is as far as the run got.
    Limit(Counting),
    /// The recorded trace was full (see [`execute_traced`]), or an [`Observer`] stopped the
    /// run; the world is as far as the run got, one change past the trace's last snapshot.
    ///
    /// [`execute_traced`]: crate::execute_traced
    /// [`Observer`]: crate::Observer
    TraceLimit,
}

impl Outcome {
    /// `"finished"`, `"crashed"` or `"limit"`.
    pub fn kind(&self) -> &'static str {
        match self {
            Outcome::Finished => "finished",
            Outcome::Crashed(_) => "crashed",
            Outcome::Limit(_) | Outcome::TraceLimit => "limit",
        }
    }

    /// The reason of a crash or a limit, `None` for a finished run.
    pub fn reason(&self) -> Option<String> {
        match self {
            Outcome::Finished => None,
            Outcome::Crashed(c) => Some(c.to_string()),
            Outcome::Limit(Counting::StatementCalls) => Some("statement-call limit".into()),
            Outcome::Limit(Counting::Events) => Some("event limit".into()),
            Outcome::Limit(Counting::ApiCalls) => Some("API-call limit".into()),
            Outcome::TraceLimit => Some("trace limit".into()),
        }
    }
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.reason() {
            None => f.write_str(self.kind()),
            Some(r) => write!(f, "{} ({r})", self.kind()),
        }
    }
}

/// What a run did, besides changing the world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunStats {
    /// How the run ended.
    pub outcome: Outcome,
    /// Primitive actions executed, failed ones (no-ops or the crashing one) included.
    pub actions: u64,
    /// Conditions evaluated (a `NOT` does not add an evaluation).
    pub condition_checks: u64,
}
