//! The world drawn as an RGB image, for a Gymnasium env's `render_mode="rgb_array"`.
//!
//! The image covers the world, border walls included: `(rows + 2) x (cols + 2)` square cells
//! of `cell` pixels, row 0 at the top, whatever canvas the env's observations are padded to.
//! Under a finite bag ([`BagRule::Finite`]) a strip one cell tall below the grid shows the
//! bag's count, labelled ("BAG 12"); under an unlimited bag there is no strip, since the bag
//! never changes. Pixels are row-major `(height, width, 3)` `u8`, ready for a NumPy array of
//! that shape.
//!
//! The look is described at [`render_rgb`]. Counts are drawn in a built-in 3 x 5 bitmap font
//! (`render/font.rs`), scaled with the cell.
//!
//! Cells are at least 14 pixels: smaller sizes are drawn as 14. [`render_rgb_into`] draws into
//! a caller's buffer of [`frame_size`] without allocating.
//!
//! ```
//! use tracesynth_karel::{render_rgb, BagRule, World, CELL_PIXELS};
//! let world = World::from_ascii("#####\n#>.o#\n#####\n").unwrap();
//! let (pixels, height, width) = render_rgb(&world, BagRule::Unlimited, CELL_PIXELS).unwrap();
//! assert_eq!((height, width), (3 * 32, 5 * 32));
//! assert_eq!(pixels.len(), height * width * 3);
//! // The top-left border cell is a wall: dark gray.
//! assert_eq!(&pixels[..3], &[64, 64, 64]);
//! // A finite bag adds a strip one cell tall.
//! let (_, height, _) = render_rgb(&world, BagRule::Finite, CELL_PIXELS).unwrap();
//! assert_eq!(height, 4 * 32);
//! ```

mod canvas;
mod font;

use crate::language::error::KarelError;
use crate::language::semantics::BagRule;
use crate::language::world::{Direction, World};
use canvas::{Text, ADVANCE};
use tracesynth_harness::canvas::{Canvas, Drawing, Rgb};

/// Pixels per cell of [`render_rgb`] by default.
pub const CELL_PIXELS: usize = 32;

/// Smallest cell size drawn: smaller requests are drawn at this size. At 14 pixels a full
/// cell's count (255, three digits 11 pixels wide) fits inside its cell, and the largest bag
/// (10 digits, 39 pixels) fits the strip of the narrowest world (3 cells, 42 pixels).
const MIN_CELL: usize = 14;

/// Largest cell size [`render_rgb`] draws, 256 pixels: a larger `cell` is an error.
pub const MAX_CELL_PIXELS: usize = 256;

/// Largest frame [`render_rgb`] draws, 256 MiB (the largest world, 255 x 255, at the default
/// 32 pixels per cell with the bag's strip is 204 MB): a larger frame is an error, not an
/// allocation that can abort the process.
pub const MAX_FRAME_BYTES: usize = 1 << 28;

const FLOOR: Rgb = [240, 240, 240];
const GRID: Rgb = [200, 200, 200];
const WALL: Rgb = [64, 64, 64];
const MARKER: Rgb = [255, 140, 0];
const HERO: Rgb = [30, 90, 220];
const STRIP: Rgb = [255, 255, 255];

/// `(height, width)` of the frame of `world` at `cell` pixels per cell (drawn as at least 14),
/// the bag's strip included under [`BagRule::Finite`]. Errs when `cell` is above
/// [`MAX_CELL_PIXELS`] or the frame would have more than [`MAX_FRAME_BYTES`].
pub fn frame_size(world: &World, bag: BagRule, cell: usize) -> Result<(usize, usize), KarelError> {
    if cell > MAX_CELL_PIXELS {
        return Err(KarelError::invalid(format!(
            "cell is {cell} pixels; it must be at most {MAX_CELL_PIXELS} (MAX_CELL_PIXELS)"
        )));
    }
    let s = cell.max(MIN_CELL);
    let strip = usize::from(bag == BagRule::Finite);
    // Sides are at most 255 (MAX_SIDE) and cells 256 pixels: no product overflows.
    let (height, width) = ((world.rows() + 2 + strip) * s, (world.cols() + 2) * s);
    if height * width * 3 > MAX_FRAME_BYTES {
        return Err(KarelError::invalid(format!(
            "a {} x {} world of {cell}-pixel cells is a frame of more than {MAX_FRAME_BYTES} \
             bytes (MAX_FRAME_BYTES); use a smaller cell",
            world.rows(),
            world.cols()
        )));
    }
    Ok((height, width))
}

/// The world drawn as RGB pixels, row-major (height, width, 3) u8, of [`frame_size`]:
/// height = (rows + 2) * cell (one cell more for the bag's strip under [`BagRule::Finite`]),
/// width = (cols + 2) * cell. Returns (pixels, height, width).
///
/// `cell` is the side of a cell in pixels; values below 14 are drawn as 14 (so `height` and
/// `width` use the clamped size), values above [`MAX_CELL_PIXELS`] are an error, and so is a
/// frame of more than [`MAX_FRAME_BYTES`].
///
/// | thing | drawing |
/// |---|---|
/// | floor | light gray (240, 240, 240), a 1-pixel grid line (200, 200, 200) on its top and left edge |
/// | wall (border or interior) | dark gray (64, 64, 64) |
/// | a cell's markers | an orange disc in the middle, the count on it in digits (1 to 255), the same size in every cell |
/// | the hero | a blue triangle pointing where it faces (North up, East right), above the disc and under the count |
/// | the bag (finite only) | a white strip below the grid: "BAG" and the count, or the count alone if both do not fit |
///
/// Digits are black, or white where they cross the hero or a dark pixel, so they contrast
/// with whatever is under them.
pub fn render_rgb(
    world: &World,
    bag: BagRule,
    cell: usize,
) -> Result<(Vec<u8>, usize, usize), KarelError> {
    Scene { world, bag, cell }.render_rgb()
}

/// The same into `out`, which must hold exactly `height * width * 3` bytes of [`frame_size`]:
/// one frame buffer reused across steps. Errs, writing nothing, otherwise. Never allocates.
pub fn render_rgb_into(
    world: &World,
    bag: BagRule,
    cell: usize,
    out: &mut [u8],
) -> Result<(), KarelError> {
    Scene { world, bag, cell }.render_rgb_into(out)
}

/// What [`render_rgb`] draws: `world` under `bag` at `cell` pixels a cell (drawn as at least
/// 14).
struct Scene<'a> {
    world: &'a World,
    bag: BagRule,
    cell: usize,
}

impl Drawing for Scene<'_> {
    type Error = KarelError;

    fn frame_size(&self) -> Result<(usize, usize), KarelError> {
        frame_size(self.world, self.bag, self.cell)
    }

    /// Draws on `canvas`, exactly the frame at `cell` (at least 14) pixels.
    fn draw(&self, mut canvas: Canvas<'_>) {
        let (world, cell) = (self.world, self.cell.max(MIN_CELL));
        for gr in 0..world.rows() + 2 {
            for gc in 0..world.cols() + 2 {
                draw_cell(&mut canvas, world, cell, gr, gc);
            }
        }
        draw_hero(&mut canvas, world, cell);
        // The counts go on last, so that the hero never hides one.
        let scale = count_scale(cell);
        for r in 0..world.rows() {
            for c in 0..world.cols() {
                let n = world.markers_at(r, c);
                if n > 0 {
                    draw_count(&mut canvas, (c + 1) * cell, (r + 1) * cell, cell, scale, n);
                }
            }
        }
        if self.bag == BagRule::Finite {
            draw_bag(&mut canvas, (world.rows() + 2) * cell, cell, world.bag());
        }
    }

    fn invalid(message: String) -> KarelError {
        KarelError::invalid(message)
    }
}

/// Grid cell `(gr, gc)` (border included): a wall, or floor with its marker disc.
fn draw_cell(canvas: &mut Canvas<'_>, world: &World, cell: usize, gr: usize, gc: usize) {
    let (x0, y0) = (gc * cell, gr * cell);
    // Interior coordinates of the world; border cells are walls to it.
    let (r, c) = (gr as isize - 1, gc as isize - 1);
    if world.is_wall(r, c) {
        canvas.fill_rect(x0, y0, x0 + cell, y0 + cell, WALL);
        return;
    }
    canvas.fill_rect(x0, y0, x0 + cell, y0 + cell, FLOOR);
    canvas.fill_rect(x0, y0, x0 + cell, y0 + 1, GRID);
    canvas.fill_rect(x0, y0, x0 + 1, y0 + cell, GRID);
    if world.markers_at(r as usize, c as usize) > 0 {
        let (s, half) = (cell as f32, cell as f32 / 2.0);
        canvas.fill_ring(x0 as f32 + half, y0 as f32 + half, 0.0, 0.42 * s, MARKER);
    }
}

/// The hero's triangle in its cell.
fn draw_hero(canvas: &mut Canvas<'_>, world: &World, cell: usize) {
    let s = cell as f32;
    let (hr, hc) = world.hero();
    let (x, y) = (((hc + 1) * cell) as f32, ((hr + 1) * cell) as f32);
    let (cx, cy) = (x + s / 2.0, y + s / 2.0);
    let [a, b, c] = hero_triangle(world.direction()).map(|(dx, dy)| (cx + dx * s, cy + dy * s));
    canvas.fill_triangle(a, b, c, HERO);
}

/// Font pixels per glyph pixel of a cell's count: the largest at which three digits fit in
/// the cell inside its grid line (11 font pixels in `cell - 1`), at least 1 (`cell >= 14`).
fn count_scale(cell: usize) -> usize {
    ((cell - 1) / (3 * ADVANCE - 1)).max(1)
}

/// The count `n` centred in the cell whose top-left pixel is `(x0, y0)`, inside its grid line.
fn draw_count(canvas: &mut Canvas<'_>, x0: usize, y0: usize, cell: usize, k: usize, n: u8) {
    let mut buf = [font::BLANK; font::MAX_DIGITS];
    let digits = font::decimal(u32::from(n), &mut buf);
    let (w, h) = (text_width(digits.len(), k), font::HEIGHT * k);
    let left = x0 + 1 + (cell - 1 - w) / 2;
    let top = y0 + 1 + (cell - 1 - h) / 2;
    canvas.text(left, top, k, digits);
}

/// Pixels of `glyphs` glyphs at scale `k`, without a gap after the last.
fn text_width(glyphs: usize, k: usize) -> usize {
    (glyphs * ADVANCE - 1) * k
}

/// The bag's strip: one cell tall from pixel row `y0`, "BAG" and the count on white.
fn draw_bag(canvas: &mut Canvas<'_>, y0: usize, cell: usize, bag: u32) {
    let width = canvas.width;
    canvas.fill_rect(0, y0, width, y0 + cell, STRIP);
    let mut buf = [font::BLANK; font::MAX_DIGITS];
    let digits = font::decimal(bag, &mut buf);
    let margin = cell / 4;
    let (labelled, k) = strip_layout(digits.len(), width - margin, cell);
    let top = y0 + (cell - font::HEIGHT * k) / 2;
    let mut x = margin;
    if labelled {
        canvas.text(x, top, k, &font::BAG);
        // The label, then a blank glyph's width.
        x += (font::BAG.len() + 1) * ADVANCE * k;
    }
    canvas.text(x, top, k, digits);
}

/// Whether the strip's text is labelled, and its scale: the label and `digits` digits at the
/// largest scale (text at most 3/5 of the cell tall) that fits `room` pixels, else the digits
/// alone. `MIN_CELL` makes the digits alone fit at scale 1 in every world.
fn strip_layout(digits: usize, room: usize, cell: usize) -> (bool, usize) {
    let tallest = (cell * 3 / 5 / font::HEIGHT).max(1);
    let labelled = font::BAG.len() + 1 + digits;
    for (glyphs, label) in [(labelled, true), (digits, false)] {
        if let Some(k) = (1..=tallest).rev().find(|&k| text_width(glyphs, k) <= room) {
            return (label, k);
        }
    }
    (false, 1)
}

/// The hero's triangle for `dir`: corners as offsets from the cell centre, in cell sides.
fn hero_triangle(dir: Direction) -> [(f32, f32); 3] {
    // Pointing North (y grows downward), with a margin of 1/8 cell on every side.
    const NORTH: [(f32, f32); 3] = [(0.0, -0.375), (-0.375, 0.375), (0.375, 0.375)];
    NORTH.map(|(x, y)| match dir {
        Direction::N => (x, y),
        Direction::E => (-y, x),
        Direction::S => (-x, -y),
        Direction::W => (y, -x),
    })
}

#[cfg(test)]
mod tests;
