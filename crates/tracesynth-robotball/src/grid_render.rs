//! The grid drawn for `RobotBallGrid-v0`'s render modes: text (`"ansi"`) and an RGB image
//! (`"rgb_array"`), the goal cell marked.

use crate::GridState;
use tracesynth_harness::canvas::frame;

/// The state drawn in text: `.` empty, `G` the goal, `o` the ball, `R` the robot, `r` the
/// robot on the lying ball, `H` the robot holding the ball; rows top to bottom.
pub fn render_ascii(state: &GridState, goal: (u8, u8)) -> String {
    let mut out = String::new();
    for y in 0..state.size {
        for x in 0..state.size {
            let c = (x, y);
            out.push(match (c == state.robot, c == state.ball, state.holds) {
                (true, _, true) => 'H',
                (true, true, false) => 'r',
                (true, false, _) => 'R',
                (false, true, false) => 'o',
                _ if c == goal => 'G',
                _ => '.',
            });
        }
        out.push('\n');
    }
    out
}

/// Pixels per cell of [`render_rgb`].
pub const GRID_CELL_PIXELS: usize = 16;

/// The state drawn as RGB, `(height, width, 3)` row-major, `size x size` cells of
/// [`GRID_CELL_PIXELS`] (the episode's grid only, whatever the largest side of the task):
/// light cells, the goal green, the robot a blue square, the ball a red disc (small and on
/// the robot while held).
pub fn render_rgb(state: &GridState, goal: (u8, u8)) -> (Vec<u8>, usize, usize) {
    // At most 255 cells of 16 pixels a side: a frame of at most 50 MB.
    let side = usize::from(state.size) * GRID_CELL_PIXELS;
    frame(side, side, |pixels| {
        for (i, px) in pixels.chunks_exact_mut(3).enumerate() {
            let (x, y) = (i % side, i / side);
            px.copy_from_slice(&pixel(state, goal, x, y));
        }
    })
}

fn pixel(state: &GridState, goal: (u8, u8), x: usize, y: usize) -> [u8; 3] {
    let c = GRID_CELL_PIXELS;
    let cell = ((x / c) as u8, (y / c) as u8);
    let (dx, dy) = ((x % c) as i32 - c as i32 / 2, (y % c) as i32 - c as i32 / 2);
    let ball_radius = if state.holds { 3 } else { 5 };
    if cell == state.ball && dx * dx + dy * dy <= ball_radius * ball_radius {
        return [220, 40, 40];
    }
    if cell == state.robot && dx.abs() <= 6 && dy.abs() <= 6 {
        return [40, 80, 220];
    }
    if x.is_multiple_of(c) || y.is_multiple_of(c) {
        return [180, 180, 180];
    }
    if cell == goal {
        [120, 210, 120]
    } else {
        [245, 245, 245]
    }
}
