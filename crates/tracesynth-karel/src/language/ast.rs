//! Karel programs as a typed syntax tree, the form the interpreter runs.
//!
//! The synthesis engine sees programs as grammar trees ([`tracesynth_grammar::Program`]);
//! [`crate::KarelGrammar`] converts between the two.

use crate::language::world::World;
use serde::{Deserialize, Serialize};

/// A primitive action.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Action {
    /// Step one cell forward.
    Move,
    /// Quarter turn counter-clockwise.
    TurnLeft,
    /// Quarter turn clockwise.
    TurnRight,
    /// Take one marker from the hero's cell.
    PickMarker,
    /// Put one marker on the hero's cell.
    PutMarker,
}

impl Action {
    /// All actions, in the order of the thesis' grammar.
    pub const ALL: [Action; 5] = [
        Action::Move,
        Action::TurnLeft,
        Action::TurnRight,
        Action::PickMarker,
        Action::PutMarker,
    ];

    /// The action's name in both surface syntaxes (`move`, `turnLeft`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Action::Move => "move",
            Action::TurnLeft => "turnLeft",
            Action::TurnRight => "turnRight",
            Action::PickMarker => "pickMarker",
            Action::PutMarker => "putMarker",
        }
    }

    /// The action named `name`, if any.
    pub fn from_name(name: &str) -> Option<Action> {
        Action::ALL.into_iter().find(|a| a.name() == name)
    }
}

/// A primitive condition (a test that never changes the world).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Test {
    /// The cell in front of the hero is not a wall.
    FrontIsClear,
    /// The cell to the hero's left is not a wall.
    LeftIsClear,
    /// The cell to the hero's right is not a wall.
    RightIsClear,
    /// The hero's cell holds at least one marker.
    MarkersPresent,
    /// The hero's cell holds no marker.
    NoMarkersPresent,
}

impl Test {
    /// All tests, in the order of the thesis' grammar.
    pub const ALL: [Test; 5] = [
        Test::FrontIsClear,
        Test::LeftIsClear,
        Test::RightIsClear,
        Test::MarkersPresent,
        Test::NoMarkersPresent,
    ];

    /// The test's name in both surface syntaxes (`frontIsClear`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Test::FrontIsClear => "frontIsClear",
            Test::LeftIsClear => "leftIsClear",
            Test::RightIsClear => "rightIsClear",
            Test::MarkersPresent => "markersPresent",
            Test::NoMarkersPresent => "noMarkersPresent",
        }
    }

    /// The test named `name`, if any.
    pub fn from_name(name: &str) -> Option<Test> {
        Test::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// A condition: a test under zero or more negations.
///
/// Stored flat (`negations` counts the `NOT`s) so that evaluating it needs no pointer chasing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Cond {
    /// The primitive test.
    pub test: Test,
    /// How many `NOT`s wrap it.
    pub negations: u8,
}

impl Cond {
    /// The bare test.
    pub fn test(test: Test) -> Cond {
        Cond { test, negations: 0 }
    }

    /// Whether the condition holds in `world` (a test reads, never changes, the world).
    #[inline]
    pub fn holds(&self, world: &World) -> bool {
        let d = world.direction();
        let value = match self.test {
            Test::FrontIsClear => world.open_neighbour(d).is_some(),
            Test::LeftIsClear => world.open_neighbour(d.left()).is_some(),
            Test::RightIsClear => world.open_neighbour(d.right()).is_some(),
            Test::MarkersPresent => world.markers()[world.hero_index()] > 0,
            Test::NoMarkersPresent => world.markers()[world.hero_index()] == 0,
        };
        value ^ (self.negations & 1 == 1)
    }
}

impl std::ops::Not for Cond {
    type Output = Cond;

    /// `NOT(self)`.
    ///
    /// # Panics
    /// Past 255 negations (the parser stops far earlier, at [`crate::MAX_NESTING`] levels).
    fn not(self) -> Cond {
        Cond {
            negations: self
                .negations
                .checked_add(1)
                .expect("at most 255 negations"),
            ..self
        }
    }
}

/// A statement.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Stmt {
    /// A primitive action.
    Action(Action),
    /// `IF(c, body)`: run the body once if the condition holds.
    If(Cond, Block),
    /// `IFELSE(c, then, else)`.
    IfElse(Cond, Block, Block),
    /// `WHILE(c, body)`, bounded by the semantics' limits.
    While(Cond, Block),
    /// `REPEAT(R=n, body)`: run the body n times.
    Repeat(u8, Block),
}

/// A non-empty sequence of statements.
pub type Block = Vec<Stmt>;

/// A whole Karel program: its body.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct KarelProgram {
    /// The statements of the program, in order; never empty.
    pub body: Block,
}
