//! The world drawn as an RGB image, for a Gymnasium env's `render_mode="rgb_array"`.
//!
//! The image covers the grid of the ASCII format and of the observation tensor, border walls
//! included: `(rows + 2) x (cols + 2)` square cells of `cell` pixels, row 0 at the top. Pixels
//! are row-major `(height, width, 3)` `u8`, ready for a NumPy array of that shape.
//!
//! The look is described at [`render_rgb`].
//!
//! Cells are at least 8 pixels: smaller sizes are drawn as 8. [`render_rgb_into`] draws into
//! a caller's buffer without allocating; [`render_rgb_padded`] draws a world inside a larger
//! canvas, so that episodes over worlds of different sizes give frames of one size.
//!
//! ```
//! use tracesynth_karel::{render_rgb, World, CELL_PIXELS};
//! let world = World::from_ascii("#####\n#>.o#\n#####\n").unwrap();
//! let (pixels, height, width) = render_rgb(&world, CELL_PIXELS);
//! assert_eq!((height, width), (3 * 32, 5 * 32));
//! assert_eq!(pixels.len(), height * width * 3);
//! // The top-left border cell is a wall: dark gray.
//! assert_eq!(&pixels[..3], &[64, 64, 64]);
//! ```

use crate::error::KarelError;
use crate::world::{Direction, World};

/// Pixels per cell of [`render_rgb`] by default.
pub const CELL_PIXELS: usize = 32;

/// Smallest cell size drawn: smaller requests are drawn at this size.
const MIN_CELL: usize = 8;

/// Largest cell size [`render_rgb_padded`] draws, 256 pixels: a larger `cell` is an error.
pub const MAX_CELL_PIXELS: usize = 256;

/// Largest frame [`render_rgb_padded`] allocates, 256 MiB (the largest canvas, 255 x 255, at
/// the default 32 pixels per cell is 203 MB): a larger frame is an error, not an allocation
/// that can abort the process.
pub const MAX_FRAME_BYTES: usize = 1 << 28;

type Rgb = [u8; 3];

const FLOOR: Rgb = [240, 240, 240];
const GRID: Rgb = [200, 200, 200];
const WALL: Rgb = [64, 64, 64];
const MARKER: Rgb = [255, 140, 0];
/// The disc of 10 or more markers; 5 to 9 are drawn between [`MARKER`] and this.
const MARKER_DEEP: Rgb = [150, 40, 0];
const BAR: Rgb = [90, 20, 0];
const HERO: Rgb = [30, 90, 220];

/// The world drawn as RGB pixels, row-major (height, width, 3) u8, border walls included:
/// height = (rows + 2) * cell, width = (cols + 2) * cell. Returns (pixels, height, width).
///
/// `cell` is the side of a cell in pixels; values below 8 are drawn as 8 (so `height` and
/// `width` use the clamped size).
///
/// | cell | drawing |
/// |---|---|
/// | floor | light gray (240, 240, 240), a 1-pixel grid line (200, 200, 200) on its top and left edge |
/// | wall (border or interior) | dark gray (64, 64, 64) |
/// | 1 marker | one orange disc in the middle |
/// | 2, 3, 4 markers | that many small orange discs: top-left, bottom-right, top-right, bottom-left |
/// | 5 or more markers | one disc shaded darker the more markers (up to 10), over a bar whose length grows with the count (full at 10) |
/// | the hero | a blue triangle pointing where it faces (North up, East right), drawn above the markers |
///
/// # Panics
///
/// Only when the image size overflows `usize` (like any allocation that large).
pub fn render_rgb(world: &World, cell: usize) -> (Vec<u8>, usize, usize) {
    let cell = cell.max(MIN_CELL);
    let (rows, cols) = (world.rows(), world.cols());
    let (height, width, len) =
        image_size(rows, cols, cell).expect("render_rgb: image size overflows usize");
    let mut out = vec![0; len];
    draw(world, cell, rows, cols, &mut out);
    (out, height, width)
}

/// The same into a caller's buffer of exactly height*width*3 bytes (false, writing nothing,
/// otherwise), so a vectorised env can draw without allocating.
///
/// The sizes are those of [`render_rgb`] with the same `cell` (clamped to at least 8). Never
/// allocates and never panics.
pub fn render_rgb_into(world: &World, cell: usize, out: &mut [u8]) -> bool {
    let cell = cell.max(MIN_CELL);
    let (rows, cols) = (world.rows(), world.cols());
    match image_size(rows, cols, cell) {
        Some((_, _, len)) if len == out.len() => {
            draw(world, cell, rows, cols, out);
            true
        }
        _ => false,
    }
}

/// Like [`render_rgb`] but drawing the world inside a larger canvas of `rows` x `cols` interior
/// cells (padded cells drawn as walls), so episodes with worlds of different sizes give frames
/// of one size. Err if the world is larger than the canvas.
///
/// The world's interior is placed at the canvas' top-left, inside the canvas' border walls;
/// canvas cells right of or below it are walls. The result has height `(rows + 2) * cell`
/// and width `(cols + 2) * cell`, with `cell` clamped to at least 8 as in [`render_rgb`]; a
/// canvas of the world's own size gives exactly [`render_rgb`]'s image. Also `Err` when the
/// frame would have more than [`MAX_FRAME_BYTES`] or `cell` is above [`MAX_CELL_PIXELS`].
pub fn render_rgb_padded(
    world: &World,
    cell: usize,
    rows: usize,
    cols: usize,
) -> Result<(Vec<u8>, usize, usize), KarelError> {
    let cell = cell.max(MIN_CELL);
    if world.rows() > rows || world.cols() > cols {
        return Err(KarelError::invalid(format!(
            "a {} x {} world does not fit a {rows} x {cols} canvas",
            world.rows(),
            world.cols()
        )));
    }
    if cell > MAX_CELL_PIXELS {
        return Err(KarelError::invalid(format!(
            "cell is {cell} pixels; it must be at most {MAX_CELL_PIXELS} (MAX_CELL_PIXELS)"
        )));
    }
    let (height, width, len) = image_size(rows, cols, cell)
        .filter(|&(_, _, len)| len <= MAX_FRAME_BYTES)
        .ok_or_else(|| {
            KarelError::invalid(format!(
                "a {rows} x {cols} canvas of {cell}-pixel cells is a frame of more than \
                 {MAX_FRAME_BYTES} bytes (MAX_FRAME_BYTES); use a smaller cell"
            ))
        })?;
    let mut out = vec![0; len];
    draw(world, cell, rows, cols, &mut out);
    Ok((out, height, width))
}

/// (height, width, bytes) of a canvas of `rows x cols` interior cells, or `None` on overflow.
fn image_size(rows: usize, cols: usize, cell: usize) -> Option<(usize, usize, usize)> {
    let height = rows.checked_add(2)?.checked_mul(cell)?;
    let width = cols.checked_add(2)?.checked_mul(cell)?;
    let len = height.checked_mul(width)?.checked_mul(3)?;
    Some((height, width, len))
}

/// Draws `world` at the top-left of a canvas of `rows x cols` interior cells (at least the
/// world's) into `out`, which holds exactly the canvas' pixels. Allocates nothing.
fn draw(world: &World, cell: usize, rows: usize, cols: usize, out: &mut [u8]) {
    let mut canvas = Canvas {
        pixels: out,
        width: (cols + 2) * cell,
    };
    let s = cell as f32;
    for gr in 0..rows + 2 {
        for gc in 0..cols + 2 {
            let (x0, y0) = (gc * cell, gr * cell);
            // Interior coordinates of the world; border and padding cells are walls to it.
            let (r, c) = (gr as isize - 1, gc as isize - 1);
            if world.is_wall(r, c) {
                canvas.fill_rect(x0, y0, x0 + cell, y0 + cell, WALL);
                continue;
            }
            canvas.fill_rect(x0, y0, x0 + cell, y0 + cell, FLOOR);
            canvas.fill_rect(x0, y0, x0 + cell, y0 + 1, GRID);
            canvas.fill_rect(x0, y0, x0 + 1, y0 + cell, GRID);
            let (x, y) = (x0 as f32, y0 as f32);
            draw_markers(
                &mut canvas,
                x,
                y,
                s,
                world.markers_at(r as usize, c as usize),
            );
        }
    }
    let (hr, hc) = world.hero();
    let (x, y) = (((hc + 1) * cell) as f32, ((hr + 1) * cell) as f32);
    let (cx, cy) = (x + s / 2.0, y + s / 2.0);
    let [a, b, c] = hero_triangle(world.direction()).map(|(dx, dy)| (cx + dx * s, cy + dy * s));
    canvas.fill_triangle(a, b, c, HERO);
}

/// The markers of one cell whose top-left corner is `(x, y)` and side `s`.
fn draw_markers(canvas: &mut Canvas<'_>, x: f32, y: f32, s: f32, count: u8) {
    let (cx, cy) = (x + s / 2.0, y + s / 2.0);
    match count {
        0 => {}
        1 => canvas.fill_disc(cx, cy, 0.3 * s, MARKER),
        2..=4 => {
            // Quadrant centres in the order the count fills them.
            const SPOTS: [(f32, f32); 4] = [(-1.0, -1.0), (1.0, 1.0), (1.0, -1.0), (-1.0, 1.0)];
            for &(dx, dy) in &SPOTS[..count as usize] {
                canvas.fill_disc(cx + dx * 0.22 * s, cy + dy * 0.22 * s, 0.15 * s, MARKER);
            }
        }
        _ => {
            // 5 -> 1/6 of the way to the deep shade and a 5/10 bar, 10 or more -> all the way.
            let level = count.min(10);
            let t = f32::from(level - 4) / 6.0;
            let shade = [0, 1, 2].map(|i| {
                let (from, to) = (f32::from(MARKER[i]), f32::from(MARKER_DEEP[i]));
                (from + (to - from) * t).round() as u8
            });
            canvas.fill_disc(cx, cy - 0.06 * s, 0.26 * s, shade);
            let left = x + 0.15 * s;
            let len = 0.7 * s * f32::from(level) / 10.0;
            canvas.fill_rect_f(left, y + 0.8 * s, left + len, y + 0.9 * s, BAR);
        }
    }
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

/// A row-major RGB image being drawn on. Shapes are clipped to the image; a pixel belongs to
/// a shape when its centre `(x + 0.5, y + 0.5)` does.
struct Canvas<'a> {
    pixels: &'a mut [u8],
    width: usize,
}

impl Canvas<'_> {
    fn height(&self) -> usize {
        self.pixels.len() / 3 / self.width
    }

    fn put(&mut self, x: usize, y: usize, color: Rgb) {
        let i = (y * self.width + x) * 3;
        self.pixels[i..i + 3].copy_from_slice(&color);
    }

    /// Pixels `x0..x1` by `y0..y1`.
    fn fill_rect(&mut self, x0: usize, y0: usize, x1: usize, y1: usize, color: Rgb) {
        let (x1, y1) = (x1.min(self.width), y1.min(self.height()));
        let x0 = x0.min(x1);
        for y in y0..y1 {
            let row = y * self.width;
            for px in self.pixels[(row + x0) * 3..(row + x1) * 3].chunks_exact_mut(3) {
                px.copy_from_slice(&color);
            }
        }
    }

    /// The pixels whose centres lie in `[x0, x1) x [y0, y1)`.
    fn fill_rect_f(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, color: Rgb) {
        let first = |v: f32| (v - 0.5).ceil().max(0.0) as usize;
        self.fill_rect(first(x0), first(y0), first(x1), first(y1), color);
    }

    /// The pixels whose centres lie within `r` of `(cx, cy)`.
    fn fill_disc(&mut self, cx: f32, cy: f32, r: f32, color: Rgb) {
        let xs = span(cx - r, cx + r, self.width);
        let ys = span(cy - r, cy + r, self.height());
        for y in ys.0..ys.1 {
            let dy = y as f32 + 0.5 - cy;
            for x in xs.0..xs.1 {
                let dx = x as f32 + 0.5 - cx;
                if dx * dx + dy * dy <= r * r {
                    self.put(x, y, color);
                }
            }
        }
    }

    /// The pixels whose centres lie in the triangle `a b c` (either winding), by edge functions.
    fn fill_triangle(&mut self, a: (f32, f32), b: (f32, f32), c: (f32, f32), color: Rgb) {
        // Twice the signed area of p q r: positive when r is left of p -> q (y down).
        let edge = |p: (f32, f32), q: (f32, f32), r: (f32, f32)| {
            (q.0 - p.0) * (r.1 - p.1) - (q.1 - p.1) * (r.0 - p.0)
        };
        let area = edge(a, b, c);
        if area == 0.0 {
            return;
        }
        let sign = area.signum();
        let xs = span(a.0.min(b.0).min(c.0), a.0.max(b.0).max(c.0), self.width);
        let ys = span(a.1.min(b.1).min(c.1), a.1.max(b.1).max(c.1), self.height());
        for y in ys.0..ys.1 {
            for x in xs.0..xs.1 {
                let p = (x as f32 + 0.5, y as f32 + 0.5);
                let inside = [edge(a, b, p), edge(b, c, p), edge(c, a, p)]
                    .iter()
                    .all(|&e| e * sign >= 0.0);
                if inside {
                    self.put(x, y, color);
                }
            }
        }
    }
}

/// Pixel indices whose centres may lie in `[lo, hi]`, clipped to `0..limit`.
fn span(lo: f32, hi: f32, limit: usize) -> (usize, usize) {
    let start = lo.floor().max(0.0) as usize;
    let end = (hi.ceil().max(0.0) as usize).min(limit);
    (start.min(end), end)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The colour of pixel `(x, y)` of an image `width` pixels wide.
    fn pixel(pixels: &[u8], width: usize, x: usize, y: usize) -> Rgb {
        let i = (y * width + x) * 3;
        [pixels[i], pixels[i + 1], pixels[i + 2]]
    }

    /// The pixels of grid cell `(gr, gc)` (border included), row by row.
    fn cell_pixels(pixels: &[u8], width: usize, cell: usize, gr: usize, gc: usize) -> Vec<u8> {
        (0..cell)
            .flat_map(|y| {
                let i = ((gr * cell + y) * width + gc * cell) * 3;
                pixels[i..i + cell * 3].to_vec()
            })
            .collect()
    }

    #[test]
    fn dimensions_include_the_border_and_clamp_small_cells() {
        let world = World::new(3, 5).unwrap();
        let (pixels, h, w) = render_rgb(&world, CELL_PIXELS);
        assert_eq!((h, w), (5 * 32, 7 * 32));
        assert_eq!(pixels.len(), h * w * 3);
        let (pixels, h, w) = render_rgb(&world, 10);
        assert_eq!((h, w, pixels.len()), (50, 70, 50 * 70 * 3));
        for tiny in [0, 1, 7] {
            let (pixels, h, w) = render_rgb(&world, tiny);
            assert_eq!((h, w, pixels.len()), (40, 56, 40 * 56 * 3));
        }
    }

    #[test]
    fn walls_and_floor_have_their_colours() {
        // Interior wall at (0, 1); the hero at (0, 0); (1, 1) is empty floor.
        let world = World::from_ascii("#####\n#>#.#\n#...#\n#####\n").unwrap();
        let s = CELL_PIXELS;
        let (pixels, _, w) = render_rgb(&world, s);
        let centre = |gr: usize, gc: usize| pixel(&pixels, w, gc * s + s / 2, gr * s + s / 2);
        assert_eq!(centre(1, 2), WALL, "interior wall");
        assert_eq!(centre(0, 0), WALL, "border corner");
        assert_eq!(centre(3, 4), WALL, "border corner");
        assert_eq!(centre(2, 2), FLOOR, "empty floor");
        assert_eq!(pixel(&pixels, w, 2 * s + 3, 2 * s + 5), FLOOR);
        // The grid lines: the floor cell's top row and left column.
        assert_eq!(pixel(&pixels, w, 2 * s + s / 2, 2 * s), GRID);
        assert_eq!(pixel(&pixels, w, 2 * s, 2 * s + s / 2), GRID);
    }

    #[test]
    fn the_hero_points_where_it_faces() {
        let s = CELL_PIXELS;
        for dir in Direction::ALL {
            let world = World::new(3, 3).unwrap().with_hero(1, 1, dir).unwrap();
            let (pixels, _, w) = render_rgb(&world, s);
            // The hero's cell is grid cell (2, 2); `at(ahead, side)` is the pixel at `ahead`
            // cells towards `dir` and `side` cells to its right, from the cell centre.
            let at = |ahead: f32, side: f32| {
                let (dx, dy) = match dir {
                    Direction::N => (side, -ahead),
                    Direction::E => (ahead, side),
                    Direction::S => (-side, ahead),
                    Direction::W => (-ahead, -side),
                };
                let centre = (2 * s) as f32 + s as f32 / 2.0;
                let x = (centre + dx * s as f32).floor() as usize;
                let y = (centre + dy * s as f32).floor() as usize;
                pixel(&pixels, w, x, y)
            };
            assert_eq!(at(0.25, 0.0), HERO, "{dir}: near the tip");
            assert_ne!(at(0.48, 0.0), HERO, "{dir}: beyond the tip");
            assert_ne!(at(-0.48, 0.0), HERO, "{dir}: the opposite edge's centre");
            // The tip is narrow and the base wide.
            assert_ne!(at(0.25, 0.25), HERO, "{dir}: beside the tip");
            assert_ne!(at(0.25, -0.25), HERO, "{dir}: beside the tip");
            assert_eq!(at(-0.25, 0.25), HERO, "{dir}: the base");
            assert_eq!(at(-0.25, -0.25), HERO, "{dir}: the base");
        }
    }

    #[test]
    fn the_hero_is_drawn_above_markers() {
        let s = CELL_PIXELS;
        let world = World::new(1, 1).unwrap().with_markers(0, 0, 1).unwrap();
        let (pixels, _, w) = render_rgb(&world, s);
        // Facing East: the cell centre is inside the triangle and inside the marker disc.
        assert_eq!(pixel(&pixels, w, s + s / 2, s + s / 2), HERO);
        // The disc still shows beside the tip.
        assert_eq!(pixel(&pixels, w, s + s / 2 + 4, s + s / 2 - 7), MARKER);
    }

    #[test]
    fn marker_counts_are_distinguishable() {
        let s = CELL_PIXELS;
        // Hero at (0, 0); counts 1, 2, 3, 4, 5, 9, 10, 255 on (1, 0..8).
        let counts = [1u8, 2, 3, 4, 5, 9, 10, 255];
        let mut world = World::new(2, counts.len()).unwrap();
        for (c, &n) in counts.iter().enumerate() {
            world = world.with_markers(1, c, n).unwrap();
        }
        let (pixels, _, w) = render_rgb(&world, s);
        let centre = |gc: usize| pixel(&pixels, w, gc * s + s / 2, 2 * s + s / 2);
        assert_eq!(centre(1), MARKER, "one marker fills the centre");
        assert_eq!(centre(2), FLOOR, "two markers leave the centre free");
        let cells: Vec<Vec<u8>> = (0..counts.len())
            .map(|c| cell_pixels(&pixels, w, s, 2, c + 1))
            .collect();
        let empty = cell_pixels(&pixels, w, s, 1, 2);
        for (i, a) in cells.iter().enumerate() {
            assert_ne!(a, &empty, "{} markers look like none", counts[i]);
            for (j, b) in cells.iter().enumerate().skip(i + 1) {
                // 10 and 255 both show the full bar and deepest shade.
                if (counts[i], counts[j]) != (10, 255) {
                    assert_ne!(a, b, "{} and {} markers look alike", counts[i], counts[j]);
                }
            }
        }
    }

    #[test]
    fn one_and_two_markers_give_different_images() {
        let world = World::new(2, 2).unwrap();
        let one = render_rgb(&world.clone().with_markers(1, 1, 1).unwrap(), 16);
        let two = render_rgb(&world.with_markers(1, 1, 2).unwrap(), 16);
        assert_eq!((one.1, one.2), (two.1, two.2));
        assert_ne!(one.0, two.0);
    }

    #[test]
    fn many_markers_render_at_every_cell_size() {
        for cell in [0, 8, 9, 13, 32, 64] {
            for n in [5, 10, 255] {
                let world = World::new(1, 2).unwrap().with_markers(0, 1, n).unwrap();
                let (pixels, h, w) = render_rgb(&world, cell);
                assert_eq!(pixels.len(), h * w * 3);
                let s = cell.max(8);
                // Something of the markers shows in their cell.
                let drawn = cell_pixels(&pixels, w, s, 1, 2)
                    .chunks(3)
                    .any(|p| p != FLOOR && p != GRID);
                assert!(drawn, "cell {cell}, {n} markers");
            }
        }
    }

    #[test]
    fn padded_rendering_puts_the_world_top_left_among_walls() {
        let s = 16;
        let world = World::from_ascii("####\n#>.#\n#.o#\n####\n").unwrap();
        let (own, oh, ow) = render_rgb(&world, s);
        let (pixels, h, w) = render_rgb_padded(&world, s, 3, 4).unwrap();
        assert_eq!((h, w), (5 * s, 6 * s));
        assert_eq!(pixels.len(), h * w * 3);
        // The world's own image minus its right and bottom border is the canvas' top-left.
        for y in 0..oh - s {
            let row =
                |img: &[u8], width: usize| img[y * width * 3..(y * width + ow - s) * 3].to_vec();
            assert_eq!(row(&pixels, w), row(&own, ow), "row {y}");
        }
        // Every grid cell outside the world's interior is a wall.
        for gr in 0..5 {
            for gc in 0..6 {
                let inside = (1..=2).contains(&gr) && (1..=2).contains(&gc);
                let colour = pixel(&pixels, w, gc * s + s / 2, gr * s + s / 2);
                assert_eq!(colour == WALL, !inside, "cell ({gr}, {gc})");
            }
        }
        // A canvas of the world's own size is the plain image.
        assert_eq!(render_rgb_padded(&world, s, 2, 2).unwrap(), (own, oh, ow));
    }

    #[test]
    fn padded_rendering_refuses_a_small_canvas() {
        let world = World::new(3, 4).unwrap();
        assert!(render_rgb_padded(&world, 16, 2, 4).is_err());
        assert!(render_rgb_padded(&world, 16, 3, 3).is_err());
        assert!(render_rgb_padded(&world, 16, 3, 4).is_ok());
        assert!(render_rgb_padded(&world, usize::MAX, 3, 4).is_err());
        assert!(render_rgb_padded(&world, MAX_CELL_PIXELS, 3, 4).is_ok());
        let e = render_rgb_padded(&world, MAX_CELL_PIXELS + 1, 3, 4).unwrap_err();
        assert!(
            e.to_string().contains("at most 256 (MAX_CELL_PIXELS)"),
            "{e}"
        );
        let e = render_rgb_padded(&world, MAX_CELL_PIXELS, 255, 255).unwrap_err();
        assert!(e.to_string().contains("MAX_FRAME_BYTES"), "{e}");
        let (h, w, len) = image_size(255, 255, CELL_PIXELS).unwrap();
        assert!(
            len <= MAX_FRAME_BYTES,
            "the default cell fits the largest canvas: {h}x{w}"
        );
    }

    #[test]
    fn render_into_checks_the_buffer_size() {
        let world = World::from_ascii("####\n#v.#\n#.3#\n####\n").unwrap();
        let (pixels, h, w) = render_rgb(&world, 12);
        let len = h * w * 3;
        for wrong in [0, len - 1, len + 1, len * 2] {
            let mut buf = vec![7u8; wrong];
            assert!(!render_rgb_into(&world, 12, &mut buf), "{wrong} bytes");
            assert!(buf.iter().all(|&b| b == 7), "{wrong} bytes: written to");
        }
        let mut buf = vec![7u8; len];
        assert!(render_rgb_into(&world, 12, &mut buf));
        assert_eq!(buf, pixels);
        // A reused buffer is fully redrawn.
        let moved = world.clone().with_hero(0, 1, Direction::E).unwrap();
        assert!(render_rgb_into(&moved, 12, &mut buf));
        assert_eq!(buf, render_rgb(&moved, 12).0);
        assert!(!render_rgb_into(&world, usize::MAX, &mut buf));
    }

    /// A sample world as an uncompressed PNG at `$TMPDIR/karel-render.png`, for looking at:
    /// `cargo test -p tracesynth-karel --lib render -- --ignored`.
    #[test]
    #[ignore = "writes a file for a visual check"]
    fn write_sample_png() {
        let world = World::from_ascii(
            "##########\n#.o2#....#\n#.34#.5*.#\n#....#...#\n#.o..#9.^#\n##########\nmarkers: (1,6)=12\n",
        )
        .unwrap();
        let (pixels, h, w) = render_rgb(&world, CELL_PIXELS);
        let path = std::env::temp_dir().join("karel-render.png");
        std::fs::write(&path, png(&pixels, w, h)).unwrap();
        eprintln!("wrote {}", path.display());
    }

    /// An RGB PNG with stored (uncompressed) deflate blocks.
    fn png(pixels: &[u8], width: usize, height: usize) -> Vec<u8> {
        fn crc32(bytes: &[u8]) -> u32 {
            let mut crc = !0u32;
            for &b in bytes {
                crc ^= u32::from(b);
                for _ in 0..8 {
                    crc = if crc & 1 == 1 {
                        (crc >> 1) ^ 0xEDB8_8320
                    } else {
                        crc >> 1
                    };
                }
            }
            !crc
        }
        fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
            out.extend_from_slice(&(data.len() as u32).to_be_bytes());
            let start = out.len();
            out.extend_from_slice(kind);
            out.extend_from_slice(data);
            let crc = crc32(&out[start..]);
            out.extend_from_slice(&crc.to_be_bytes());
        }
        let mut raw = Vec::with_capacity(height * (width * 3 + 1));
        for row in pixels.chunks(width * 3) {
            raw.push(0); // filter: none
            raw.extend_from_slice(row);
        }
        let mut zlib = vec![0x78, 0x01];
        let blocks: Vec<&[u8]> = raw.chunks(65_535).collect();
        for (i, block) in blocks.iter().enumerate() {
            zlib.push(u8::from(i + 1 == blocks.len()));
            let len = block.len() as u16;
            zlib.extend_from_slice(&len.to_le_bytes());
            zlib.extend_from_slice(&(!len).to_le_bytes());
            zlib.extend_from_slice(block);
        }
        let (mut a, mut b) = (1u32, 0u32);
        for &byte in &raw {
            a = (a + u32::from(byte)) % 65_521;
            b = (b + a) % 65_521;
        }
        zlib.extend_from_slice(&((b << 16) | a).to_be_bytes());
        let mut ihdr = Vec::new();
        ihdr.extend_from_slice(&(width as u32).to_be_bytes());
        ihdr.extend_from_slice(&(height as u32).to_be_bytes());
        ihdr.extend_from_slice(&[8, 2, 0, 0, 0]); // 8-bit RGB, no interlace
        let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
        chunk(&mut out, b"IHDR", &ihdr);
        chunk(&mut out, b"IDAT", &zlib);
        chunk(&mut out, b"IEND", &[]);
        out
    }
}
