//! The grid world's state: the robot's and the ball's cells, the grip and the side.

/// A state of the grid world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct GridState {
    /// The robot's cell, `(x, y)`.
    pub robot: (u8, u8),
    /// The ball's cell, `(x, y)`; the robot's while it holds the ball.
    pub ball: (u8, u8),
    /// Whether the robot holds the ball.
    pub holds: bool,
    /// The grid's side, `n`.
    pub size: u8,
}
