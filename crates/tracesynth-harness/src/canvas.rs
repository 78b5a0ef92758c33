//! The pixels a domain's frame is drawn on, for an env's `render_mode="rgb_array"`: a
//! row-major `(height, width, 3)` `u8` image, ready for a NumPy array, with the shapes every
//! domain's renderer draws (rectangles, rings and discs, triangles), each clipped to the image.
//!
//! A pixel belongs to a shape when its centre `(x + 0.5, y + 0.5)` does, so shapes given in
//! fractional pixels (a world's metres times a scale) are drawn without gaps or overlaps
//! between neighbours. A renderer draws a frame of its own ([`frame`]) or into a caller's
//! buffer reused across steps ([`frame_into`]), which is checked once ([`check_frame_buffer`])
//! and written only when it fits; drawing allocates nothing. A renderer whose frame's size is
//! known, or refused, before it draws is a [`Drawing`]: those two steps and both entry points
//! come with it.
//!
//! ```
//! use tracesynth_harness::canvas::{check_frame_buffer, frame, frame_into, Canvas};
//! let mut pixels = vec![0; 4 * 6 * 3];
//! check_frame_buffer(4, 6, pixels.len()).unwrap();
//! let mut canvas = Canvas { pixels: &mut pixels, width: 6 };
//! canvas.fill_rect(1, 1, 100, 2, [255, 0, 0]);
//! assert_eq!(canvas.get(5, 1), [255, 0, 0], "clipped to the image, not dropped");
//! assert_eq!(canvas.get(0, 1), [0, 0, 0]);
//! assert!(check_frame_buffer(4, 6, 71).is_err());
//!
//! // A renderer's two entry points, one drawing function.
//! let red = |out: &mut [u8]| Canvas { pixels: out, width: 6 }.fill_rect(0, 0, 6, 4, [255, 0, 0]);
//! let (fresh, height, width) = frame(4, 6, red);
//! assert_eq!((fresh.len(), height, width), (72, 4, 6));
//! let mut reused = vec![7; 72];
//! frame_into(4, 6, &mut reused, red).unwrap();
//! assert_eq!(reused, fresh);
//! let mut short = vec![7; 71];
//! assert!(frame_into(4, 6, &mut short, red).is_err());
//! assert!(short.iter().all(|&b| b == 7), "a refused buffer is not written");
//! ```

/// One pixel's colour.
pub type Rgb = [u8; 3];

/// Refuses a frame buffer that is not exactly `height * width * 3` bytes, saying both sizes.
pub fn check_frame_buffer(height: usize, width: usize, len: usize) -> Result<(), String> {
    let needed = height * width * 3;
    if len == needed {
        Ok(())
    } else {
        Err(format!(
            "a {height}x{width} frame needs {needed} bytes, got a buffer of {len}"
        ))
    }
}

/// A new `height x width` frame, black, drawn on by `draw`: `(pixels, height, width)`, as a
/// renderer's `render_rgb` answers it.
pub fn frame(height: usize, width: usize, draw: impl FnOnce(&mut [u8])) -> (Vec<u8>, usize, usize) {
    let mut pixels = vec![0; height * width * 3];
    draw(&mut pixels);
    (pixels, height, width)
}

/// `draw` on the caller's buffer `out` once it holds exactly a `height x width` frame
/// ([`check_frame_buffer`]'s error otherwise, nothing written): a renderer's `render_rgb_into`.
pub fn frame_into(
    height: usize,
    width: usize,
    out: &mut [u8],
    draw: impl FnOnce(&mut [u8]),
) -> Result<(), String> {
    check_frame_buffer(height, width, out.len())?;
    draw(out);
    Ok(())
}

/// What a domain draws: a frame whose size is checked first, then the pixels. Its renderer's
/// `render_rgb` and `render_rgb_into` are the provided methods, so every domain sizes, checks
/// and fills a frame the same way.
///
/// ```
/// use tracesynth_harness::canvas::{Canvas, Drawing};
/// /// A red square of `side` pixels, refused above 64.
/// struct Square(usize);
/// impl Drawing for Square {
///     type Error = String;
///     fn frame_size(&self) -> Result<(usize, usize), String> {
///         (self.0 <= 64).then_some((self.0, self.0)).ok_or(format!("{} is over 64", self.0))
///     }
///     fn draw(&self, mut canvas: Canvas<'_>) {
///         canvas.fill_rect(0, 0, self.0, self.0, [255, 0, 0]);
///     }
///     fn invalid(message: String) -> String {
///         message
///     }
/// }
/// let (pixels, height, width) = Square(2).render_rgb().unwrap();
/// assert_eq!((pixels, height, width), (vec![255, 0, 0].repeat(4), 2, 2));
/// assert_eq!(Square(65).render_rgb().unwrap_err(), "65 is over 64");
/// let mut short = vec![7; 11];
/// assert!(Square(2).render_rgb_into(&mut short).is_err());
/// assert!(short.iter().all(|&b| b == 7), "a refused buffer is not written");
/// ```
pub trait Drawing {
    /// The renderer's error.
    type Error;

    /// `(height, width)` of the frame, or why it cannot be drawn (nothing is drawn then).
    fn frame_size(&self) -> Result<(usize, usize), Self::Error>;

    /// Draws on `canvas`, a black frame of [`Drawing::frame_size`].
    fn draw(&self, canvas: Canvas<'_>);

    /// The renderer's error for a refused buffer, from [`check_frame_buffer`]'s message.
    fn invalid(message: String) -> Self::Error;

    /// A new frame, `(pixels, height, width)`.
    fn render_rgb(&self) -> Result<(Vec<u8>, usize, usize), Self::Error> {
        let (height, width) = self.frame_size()?;
        Ok(frame(height, width, |pixels| {
            self.draw(Canvas { pixels, width })
        }))
    }

    /// The frame drawn into `out`, which must hold exactly it; errs, writing nothing,
    /// otherwise. Allocates nothing.
    fn render_rgb_into(&self, out: &mut [u8]) -> Result<(), Self::Error> {
        let (height, width) = self.frame_size()?;
        frame_into(height, width, out, |pixels| {
            self.draw(Canvas { pixels, width })
        })
        .map_err(Self::invalid)
    }
}

/// A row-major RGB image `width` pixels wide being drawn on (see the module docs).
pub struct Canvas<'a> {
    /// The image, `height * width * 3` bytes.
    pub pixels: &'a mut [u8],
    /// Pixels per row.
    pub width: usize,
}

impl Canvas<'_> {
    /// Pixels per column.
    pub fn height(&self) -> usize {
        self.pixels.len() / 3 / self.width
    }

    /// Sets pixel `(x, y)`, which must lie in the image.
    pub fn put(&mut self, x: usize, y: usize, color: Rgb) {
        let i = (y * self.width + x) * 3;
        self.pixels[i..i + 3].copy_from_slice(&color);
    }

    /// Pixel `(x, y)`, which must lie in the image.
    pub fn get(&self, x: usize, y: usize) -> Rgb {
        let i = (y * self.width + x) * 3;
        [self.pixels[i], self.pixels[i + 1], self.pixels[i + 2]]
    }

    /// Pixels `x0..x1` by `y0..y1`, clipped to the image.
    pub fn fill_rect(&mut self, x0: usize, y0: usize, x1: usize, y1: usize, color: Rgb) {
        let (x1, y1) = (x1.min(self.width), y1.min(self.height()));
        let x0 = x0.min(x1);
        for y in y0..y1 {
            let row = y * self.width;
            for px in self.pixels[(row + x0) * 3..(row + x1) * 3].chunks_exact_mut(3) {
                px.copy_from_slice(&color);
            }
        }
    }

    /// The pixels whose centres lie at a distance in `[inner, outer]` from `(cx, cy)`: a disc
    /// of radius `outer` when `inner <= 0`.
    pub fn fill_ring(&mut self, cx: f32, cy: f32, inner: f32, outer: f32, color: Rgb) {
        let xs = span(cx - outer, cx + outer, self.width);
        let ys = span(cy - outer, cy + outer, self.height());
        let (lo, hi) = (inner.max(0.0).powi(2), outer * outer);
        for y in ys.0..ys.1 {
            let dy = y as f32 + 0.5 - cy;
            for x in xs.0..xs.1 {
                let dx = x as f32 + 0.5 - cx;
                let d = dx * dx + dy * dy;
                if d <= hi && (inner <= 0.0 || d >= lo) {
                    self.put(x, y, color);
                }
            }
        }
    }

    /// The pixels whose centres lie in the triangle `a b c` (either winding), by edge functions.
    pub fn fill_triangle(&mut self, a: (f32, f32), b: (f32, f32), c: (f32, f32), color: Rgb) {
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
