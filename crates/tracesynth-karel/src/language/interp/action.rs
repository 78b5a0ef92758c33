//! One primitive action under a semantics' rules: the step every run, every cursor and every
//! trace signature shares.

use crate::language::ast::Action;
use crate::language::interp::outcome::Crash;
use crate::language::semantics::{BagRule, BlockedMove, Semantics};
use crate::language::world::World;

/// A `move` with a wall in front: a turn-around or a failure.
#[cold]
fn blocked_move(w: &mut World, turn_around: bool) -> Result<(), Crash> {
    if !turn_around {
        return Err(Crash::MoveIntoWall);
    }
    w.set_direction(w.direction().left().left());
    Ok(())
}

/// The parts of a semantics that say what an action does.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Rules {
    /// The bag is finite ([`BagRule::Finite`]).
    pub(crate) finite_bag: bool,
    /// A put onto a cell holding this many fails.
    pub(crate) marker_cap: u8,
    /// A blocked move turns around ([`BlockedMove::TurnAround`]).
    pub(crate) turn_around: bool,
}

impl Rules {
    /// The rules of `semantics`.
    pub(crate) fn of(semantics: &Semantics) -> Rules {
        Rules {
            finite_bag: semantics.bag == BagRule::Finite,
            marker_cap: semantics.marker_cap.unwrap_or(u8::MAX),
            turn_around: semantics.blocked_move == BlockedMove::TurnAround,
        }
    }
}

/// Carries out `action` on `w`, or says why it cannot be carried out (the world is then
/// unchanged): the rules every run and every trace signature share. A failure is a no-op or a
/// crash as the semantics says, except [`Crash::MarkerOverflow`], which always crashes.
#[inline]
pub(crate) fn perform(w: &mut World, action: Action, rules: &Rules) -> Result<(), Crash> {
    let &Rules {
        finite_bag,
        marker_cap,
        turn_around,
    } = rules;
    match action {
        Action::Move => match w.open_neighbour(w.direction()) {
            Some(cell) => w.set_hero(cell),
            None => return blocked_move(w, turn_around),
        },
        Action::TurnLeft => w.set_direction(w.direction().left()),
        Action::TurnRight => w.set_direction(w.direction().right()),
        Action::PickMarker => {
            let i = w.hero_index();
            if w.markers()[i] == 0 {
                return Err(Crash::PickFromEmptyCell);
            }
            if finite_bag && w.bag() == u32::MAX {
                return Err(Crash::BagFull);
            }
            w.markers_mut()[i] -= 1;
            if finite_bag {
                *w.bag_mut() += 1;
            }
        }
        Action::PutMarker => {
            let i = w.hero_index();
            let here = w.markers()[i];
            if finite_bag && w.bag() == 0 {
                return Err(Crash::PutWithEmptyBag);
            }
            if here == u8::MAX {
                return Err(Crash::MarkerOverflow);
            }
            if here >= marker_cap {
                return Err(Crash::CellFull);
            }
            w.markers_mut()[i] = here + 1;
            if finite_bag {
                *w.bag_mut() -= 1;
            }
        }
    }
    Ok(())
}
