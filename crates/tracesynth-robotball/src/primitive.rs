//! The DSL's leaves and their meaning on a state: the six primitives ([`Primitive::apply`])
//! and the eight conditions ([`Condition::holds`]), as the crate docs define them. The
//! interpreter, the trace signatures and the env all apply these, so there is one rule.

use crate::GridState;

/// The primitives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Primitive {
    /// `x + 1`.
    MoveRight,
    /// `y + 1`.
    MoveDown,
    /// `x - 1`.
    MoveLeft,
    /// `y - 1`.
    MoveUp,
    /// Put a held ball down.
    Drop,
    /// Take the ball from the robot's cell.
    Grab,
}

impl Primitive {
    /// All primitives, in the grammar's order.
    pub const ALL: [Primitive; 6] = [
        Primitive::MoveRight,
        Primitive::MoveDown,
        Primitive::MoveLeft,
        Primitive::MoveUp,
        Primitive::Drop,
        Primitive::Grab,
    ];

    /// The name in the DSL.
    pub fn name(self) -> &'static str {
        [
            "moveRight",
            "moveDown",
            "moveLeft",
            "moveUp",
            "drop",
            "grab",
        ][self as usize]
    }

    /// `state` after this primitive, as the module docs define it.
    pub fn apply(self, mut s: GridState) -> GridState {
        let last = s.size - 1;
        let (x, y) = s.robot;
        match self {
            Primitive::MoveRight if x < last => s.robot.0 += 1,
            Primitive::MoveDown if y < last => s.robot.1 += 1,
            Primitive::MoveLeft if x > 0 => s.robot.0 -= 1,
            Primitive::MoveUp if y > 0 => s.robot.1 -= 1,
            Primitive::Drop => s.holds = false,
            Primitive::Grab if s.ball == s.robot => s.holds = true,
            _ => {}
        }
        if s.holds {
            s.ball = s.robot;
        }
        s
    }
}

/// The conditions: `atTop`, `atBottom`, `atLeft`, `atRight` and their negations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Condition {
    /// 0 top, 1 bottom, 2 left, 3 right.
    pub edge: u8,
    /// `notAt...`.
    pub negated: bool,
}

impl Condition {
    /// All conditions, in the grammar's order.
    pub const ALL: [Condition; 8] = [
        Condition::at(0, false),
        Condition::at(1, false),
        Condition::at(2, false),
        Condition::at(3, false),
        Condition::at(0, true),
        Condition::at(1, true),
        Condition::at(2, true),
        Condition::at(3, true),
    ];

    const fn at(edge: u8, negated: bool) -> Condition {
        Condition { edge, negated }
    }

    /// The name in the DSL.
    pub fn name(self) -> &'static str {
        let names = [
            "atTop",
            "atBottom",
            "atLeft",
            "atRight",
            "notAtTop",
            "notAtBottom",
            "notAtLeft",
            "notAtRight",
        ];
        names[self.edge as usize + 4 * usize::from(self.negated)]
    }

    /// Whether it holds in `s`.
    pub fn holds(self, s: &GridState) -> bool {
        let (x, y) = s.robot;
        let last = s.size - 1;
        let at = [y == 0, y == last, x == 0, x == last][self.edge as usize];
        at != self.negated
    }
}
