//! The continuous world drawn as an RGB image, for `RobotBall-v0`'s `render_mode="rgb_array"`.
//!
//! The image shows a canvas of `canvas x canvas` cells inside a one-cell wall border, so that
//! `(canvas + 2) * cell` pixels square; `RobotBall-v0` passes the episode's arena as the
//! canvas, so that its frames show the arena, not the task's largest. The arena sits at the canvas' top left
//! (world `(0, 0)` at pixel `(cell, cell)`, `y` downward as in the world); canvas cells beyond
//! it are walls. Pixels are row-major `(height, width, 3)` `u8`, ready for a NumPy array.
//!
//! | thing | drawing |
//! |---|---|
//! | floor | light gray (240, 240, 240), a 1-pixel grid line (200, 200, 200) on each cell's top and left edge |
//! | wall | dark gray (64, 64, 64) |
//! | goal cell | green (150, 215, 150), with its grid lines |
//! | ball | a red (220, 50, 40) disc of the ball's radius |
//! | robot | a ring of the robot's radius, blue (30, 90, 220) with the grip open, orange (235, 150, 0) while holding; hollow, so the ball under it shows |
//!
//! Cells are at least 8 pixels: smaller sizes are drawn as 8. [`render_rgb_into`] draws into
//! a caller's buffer and allocates nothing.
//!
//! ```
//! use tracesynth_robotball::GridState;
//! use tracesynth_robotball_continuous::{physics::ContinuousWorld, render, TaskSet};
//! let params = TaskSet::standard().world;
//! let start = GridState { robot: (0, 0), ball: (2, 1), holds: false, size: 4 };
//! let world = ContinuousWorld::new(&params, &start, [0.0; 4]);
//! let (pixels, height, width) = render::render_rgb(&world, (3, 1), 7, 32).unwrap();
//! assert_eq!((height, width), (9 * 32, 9 * 32));
//! let at = |x: usize, y: usize| &pixels[(y * width + x) * 3..][..3];
//! assert_eq!(at(3 * 32 + 16, 2 * 32 + 16), render::BALL, "the ball's centre");
//! ```

use crate::physics::ContinuousWorld;
use tracesynth_harness::canvas::{Canvas, Drawing};
use tracesynth_robotball::RobotBallError;

/// Pixels per cell by default.
pub const CELL_PIXELS: usize = 32;

/// Smallest cell size drawn: smaller requests are drawn at this size.
const MIN_CELL: usize = 8;

/// An RGB colour.
pub use tracesynth_harness::canvas::Rgb;

/// The floor.
pub const FLOOR: Rgb = [240, 240, 240];
/// The grid lines.
pub const GRID: Rgb = [200, 200, 200];
/// The walls: the border and canvas cells beyond the arena.
pub const WALL: Rgb = [64, 64, 64];
/// The goal cell.
pub const GOAL: Rgb = [150, 215, 150];
/// The ball.
pub const BALL: Rgb = [220, 50, 40];
/// The robot's ring with the grip open.
pub const ROBOT: Rgb = [30, 90, 220];
/// The robot's ring while it holds the ball.
pub const ROBOT_HOLDING: Rgb = [235, 150, 0];

/// Largest cell size drawn, 256 pixels: a larger `cell` is an error.
pub const MAX_CELL_PIXELS: usize = 256;

/// Largest frame drawn, 256 MiB (the largest canvas, 255 cells, at the default 32 pixels per
/// cell is 203 MB): a larger frame is an error, not an allocation that can abort the process.
pub const MAX_FRAME_BYTES: usize = 1 << 28;

/// `(height, width)` of a frame of a `canvas`-cell canvas at `cell` pixels per cell (clamped
/// to at least 8), border included. Errs when `cell` is above [`MAX_CELL_PIXELS`] or the frame
/// would have more than [`MAX_FRAME_BYTES`].
pub fn frame_size(canvas: u8, cell: usize) -> Result<(usize, usize), RobotBallError> {
    if cell > MAX_CELL_PIXELS {
        return Err(RobotBallError::invalid(format!(
            "cell is {cell} pixels; it must be at most {MAX_CELL_PIXELS} (MAX_CELL_PIXELS)"
        )));
    }
    // Both factors are bounded (the canvas by 255, the cell by MAX_CELL_PIXELS): no overflow.
    let side = (usize::from(canvas) + 2) * cell.max(MIN_CELL);
    if side * side * 3 > MAX_FRAME_BYTES {
        return Err(RobotBallError::invalid(format!(
            "a {canvas}-cell canvas of {cell}-pixel cells is a frame of more than \
             {MAX_FRAME_BYTES} bytes (MAX_FRAME_BYTES); use a smaller cell"
        )));
    }
    Ok((side, side))
}

/// The world drawn on a `canvas`-cell canvas, the goal cell `goal` highlighted (see the
/// module docs). Returns `(pixels, height, width)`. Errs when the arena is larger than the
/// canvas or the image size overflows.
pub fn render_rgb(
    world: &ContinuousWorld,
    goal: (u8, u8),
    canvas: u8,
    cell: usize,
) -> Result<(Vec<u8>, usize, usize), RobotBallError> {
    Scene {
        world,
        goal,
        canvas,
        cell,
    }
    .render_rgb()
}

/// The same into `out`, which must hold exactly `height * width * 3` bytes of
/// [`frame_size`]; allocates nothing when it draws. Errs, writing nothing, when the buffer
/// has another size or the arena is larger than the canvas.
pub fn render_rgb_into(
    world: &ContinuousWorld,
    goal: (u8, u8),
    canvas: u8,
    cell: usize,
    out: &mut [u8],
) -> Result<(), RobotBallError> {
    Scene {
        world,
        goal,
        canvas,
        cell,
    }
    .render_rgb_into(out)
}

/// What [`render_rgb`] draws: `world` on a `canvas`-cell canvas at `cell` pixels a cell
/// (drawn as at least 8), the `goal` cell highlighted.
struct Scene<'a> {
    world: &'a ContinuousWorld,
    goal: (u8, u8),
    canvas: u8,
    cell: usize,
}

impl Drawing for Scene<'_> {
    type Error = RobotBallError;

    /// [`frame_size`] of the canvas, once the arena fits it.
    fn frame_size(&self) -> Result<(usize, usize), RobotBallError> {
        let (n, canvas) = (self.world.size(), self.canvas);
        if n > canvas {
            return Err(RobotBallError::invalid(format!(
                "a {n}x{n} arena does not fit a {canvas}x{canvas} canvas"
            )));
        }
        frame_size(canvas, self.cell)
    }

    /// Draws on `canvas`, a frame `canvas.width` pixels square.
    fn draw(&self, mut canvas: Canvas<'_>) {
        let (world, goal, cell) = (self.world, self.goal, self.cell.max(MIN_CELL));
        let width = canvas.width;
        canvas.fill_rect(0, 0, width, width, WALL);
        let n = usize::from(world.size());
        for j in 0..n {
            for i in 0..n {
                let (x0, y0) = ((i + 1) * cell, (j + 1) * cell);
                let floor = if (i, j) == (usize::from(goal.0), usize::from(goal.1)) {
                    GOAL
                } else {
                    FLOOR
                };
                canvas.fill_rect(x0, y0, x0 + cell, y0 + cell, floor);
                canvas.fill_rect(x0, y0, x0 + cell, y0 + 1, GRID);
                canvas.fill_rect(x0, y0, x0 + 1, y0 + cell, GRID);
            }
        }
        let params = world.params();
        // Pixels per metre, and a world point's pixel coordinates (the border is one cell).
        let scale = cell as f32 / params.cell;
        let at = |p: [f32; 4]| (p[0] * scale + cell as f32, p[1] * scale + cell as f32);
        let (bx, by) = at(world.ball());
        canvas.fill_ring(bx, by, 0.0, params.ball_radius * scale, BALL);
        let (rx, ry) = at(world.robot());
        let outer = params.robot_radius * scale;
        // Thick enough to see at every cell size, thin enough to leave the ball visible inside.
        let thickness = (cell as f32 / 10.0).max(2.0);
        let colour = if world.holding() {
            ROBOT_HOLDING
        } else {
            ROBOT
        };
        canvas.fill_ring(rx, ry, outer - thickness, outer, colour);
    }

    fn invalid(message: String) -> RobotBallError {
        RobotBallError::invalid(message)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TaskSet;
    use tracesynth_robotball::GridState;

    const S: usize = CELL_PIXELS;

    fn world(robot: (u8, u8), ball: (u8, u8), size: u8) -> ContinuousWorld {
        let start = GridState {
            robot,
            ball,
            holds: false,
            size,
        };
        ContinuousWorld::new(&TaskSet::standard().world, &start, [0.0; 4])
    }

    fn pixel(pixels: &[u8], width: usize, x: usize, y: usize) -> Rgb {
        let i = (y * width + x) * 3;
        [pixels[i], pixels[i + 1], pixels[i + 2]]
    }

    /// The pixel under world point `(x, y)` (metres; one cell is one metre here).
    fn under(pixels: &[u8], width: usize, x: f32, y: f32) -> Rgb {
        let p = |v: f32| ((v + 1.0) * S as f32) as usize;
        pixel(pixels, width, p(x), p(y))
    }

    #[test]
    fn the_frame_is_the_canvas_with_its_border_and_small_cells_are_clamped() {
        let w = world((0, 0), (1, 1), 4);
        let (pixels, h, wd) = render_rgb(&w, (3, 0), 7, S).unwrap();
        assert_eq!((h, wd, pixels.len()), (9 * S, 9 * S, 9 * S * 9 * S * 3));
        assert_eq!(frame_size(7, 3).unwrap(), (72, 72));
        let (pixels, h, _) = render_rgb(&w, (3, 0), 4, 1).unwrap();
        assert_eq!((h, pixels.len()), (48, 48 * 48 * 3));
        assert!(
            render_rgb(&w, (3, 0), 3, S).is_err(),
            "a 4x4 arena on 3 cells"
        );
        assert!(render_rgb(&w, (3, 0), 4, usize::MAX).is_err());
        let (side, _) = frame_size(255, 32).unwrap();
        assert_eq!(side, 257 * 32, "the default cell fits the largest canvas");
        let big = frame_size(255, MAX_CELL_PIXELS).unwrap_err().to_string();
        assert!(big.contains("MAX_FRAME_BYTES"), "{big}");
        let huge = frame_size(4, MAX_CELL_PIXELS + 1).unwrap_err().to_string();
        assert!(huge.contains("at most 256 (MAX_CELL_PIXELS)"), "{huge}");
    }

    #[test]
    fn the_centres_show_the_ball_the_goal_the_floor_inside_the_ring_and_walls_beyond() {
        let w = world((0, 0), (2, 1), 4);
        let (px, _, wd) = render_rgb(&w, (3, 1), 5, S).unwrap();
        let params = TaskSet::standard().world;
        assert_eq!(under(&px, wd, 2.5, 1.5), BALL);
        assert_eq!(under(&px, wd, 3.5, 1.5), GOAL);
        assert_eq!(under(&px, wd, 1.5, 2.5), FLOOR);
        assert_eq!(under(&px, wd, 0.5, 0.5), FLOOR, "the ring is hollow");
        let rim = 0.5 + params.robot_radius - 0.03;
        assert_eq!(under(&px, wd, rim, 0.5), ROBOT, "the ring, right");
        assert_eq!(under(&px, wd, 0.5, rim), ROBOT, "the ring, below");
        assert_eq!(
            under(&px, wd, 4.5, 0.5),
            WALL,
            "the canvas beyond the 4x4 arena"
        );
        assert_eq!(under(&px, wd, -0.5, 2.5), WALL, "the border");
        assert_eq!(under(&px, wd, 5.5, 5.5), WALL, "the far corner");
        assert_eq!(pixel(&px, wd, 3 * S + S / 2, 3 * S), GRID, "a top edge");
        assert_eq!(pixel(&px, wd, 3 * S, 3 * S + S / 2), GRID, "a left edge");
    }

    #[test]
    fn holding_recolours_the_ring_and_the_ball_shows_inside_it() {
        let mut w = world((1, 1), (1, 1), 4);
        w.step([0.0, 0.0, 1.0]);
        assert!(w.holding());
        let (px, _, wd) = render_rgb(&w, (3, 1), 4, S).unwrap();
        let [x, y, ..] = w.robot();
        let r = TaskSet::standard().world.robot_radius - 0.03;
        assert_eq!(under(&px, wd, x, y), BALL, "the held ball under the robot");
        assert_eq!(under(&px, wd, x + r, y), ROBOT_HOLDING);
        assert!(!px.chunks(3).any(|p| p == ROBOT), "no open-grip colour");
    }

    #[test]
    fn moving_the_robot_changes_only_the_pixels_around_its_old_and_new_place() {
        let mut w = world((0, 2), (3, 0), 5);
        let before = render_rgb(&w, (4, 4), 5, S).unwrap().0;
        let old = w.robot();
        for _ in 0..10 {
            w.step([1.0, 0.0, -1.0]);
        }
        let new = w.robot();
        assert!(new[0] - old[0] > 0.5, "it moved: {old:?} {new:?}");
        let (after, _, wd) = render_rgb(&w, (4, 4), 5, S).unwrap();
        let r = TaskSet::standard().world.robot_radius * S as f32 + 1.0;
        let near = |x: usize, y: usize, p: [f32; 4]| {
            let c = |v: f32| (v + 1.0) * S as f32;
            (x as f32 + 0.5 - c(p[0])).abs() <= r && (y as f32 + 0.5 - c(p[1])).abs() <= r
        };
        let mut changed = 0;
        for (i, (a, b)) in before.chunks(3).zip(after.chunks(3)).enumerate() {
            if a != b {
                let (x, y) = (i % wd, i / wd);
                assert!(near(x, y, old) || near(x, y, new), "pixel ({x}, {y})");
                changed += 1;
            }
        }
        assert!(changed > 100, "{changed} pixels changed");
        assert_eq!(under(&after, wd, new[0] + 0.27, new[1]), ROBOT);
        assert_eq!(under(&after, wd, old[0] + 0.27, old[1]), FLOOR);
        assert_eq!(under(&after, wd, 3.5, 0.5), BALL, "the ball stayed");
    }

    #[test]
    fn drawing_into_a_buffer_checks_its_size_and_redraws_it_whole() {
        let mut w = world((0, 0), (1, 1), 4);
        let (pixels, h, wd) = render_rgb(&w, (3, 0), 6, 12).unwrap();
        let len = h * wd * 3;
        for wrong in [0, len - 1, len + 1] {
            let mut buf = vec![7u8; wrong];
            assert!(render_rgb_into(&w, (3, 0), 6, 12, &mut buf).is_err());
            assert!(buf.iter().all(|&b| b == 7), "{wrong} bytes: written to");
        }
        let mut buf = vec![7u8; len];
        render_rgb_into(&w, (3, 0), 6, 12, &mut buf).unwrap();
        assert_eq!(buf, pixels);
        w.step([0.0, 1.0, -1.0]);
        render_rgb_into(&w, (3, 0), 6, 12, &mut buf).unwrap();
        assert_eq!(buf, render_rgb(&w, (3, 0), 6, 12).unwrap().0);
        assert_ne!(buf, pixels);
    }
}
