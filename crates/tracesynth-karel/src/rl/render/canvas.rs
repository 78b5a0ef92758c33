//! The pixels a frame is drawn on: a row-major RGB image with the shapes the renderer needs
//! (rectangles, discs, triangles, text), each clipped to the image.

use crate::rl::render::font::{self, Glyph};

/// One pixel's colour.
pub(super) type Rgb = [u8; 3];

/// Ink on a light background; [`INK_ON_DARK`] on a dark one.
pub(super) const INK: Rgb = [0, 0, 0];
pub(super) const INK_ON_DARK: Rgb = [255, 255, 255];

/// A count's glyph columns plus the gap after each, in font pixels.
pub(super) const ADVANCE: usize = font::WIDTH + 1;

/// Whether black ink contrasts more with `c` than white ink does: its relative luminance
/// (WCAG 2) is above 0.179, where the two contrast ratios are equal.
fn is_light(c: Rgb) -> bool {
    let linear = |v: u8| {
        let v = f32::from(v) / 255.0;
        if v <= 0.040_45 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    let l = 0.2126 * linear(c[0]) + 0.7152 * linear(c[1]) + 0.0722 * linear(c[2]);
    l > 0.179
}

/// A row-major RGB image being drawn on. Shapes are clipped to the image; a pixel belongs to
/// a shape when its centre `(x + 0.5, y + 0.5)` does.
pub(super) struct Canvas<'a> {
    pub(super) pixels: &'a mut [u8],
    pub(super) width: usize,
}

impl Canvas<'_> {
    pub(super) fn height(&self) -> usize {
        self.pixels.len() / 3 / self.width
    }

    pub(super) fn put(&mut self, x: usize, y: usize, color: Rgb) {
        let i = (y * self.width + x) * 3;
        self.pixels[i..i + 3].copy_from_slice(&color);
    }

    pub(super) fn get(&self, x: usize, y: usize) -> Rgb {
        let i = (y * self.width + x) * 3;
        [self.pixels[i], self.pixels[i + 1], self.pixels[i + 2]]
    }

    /// `glyphs` left to right from top-left pixel `(x, y)`, each font pixel a `k x k` square,
    /// each pixel inked black or white, whichever contrasts more with what is under it.
    pub(super) fn text(&mut self, x: usize, y: usize, k: usize, glyphs: &[Glyph]) {
        for (i, &glyph) in glyphs.iter().enumerate() {
            let gx = x + i * ADVANCE * k;
            for fy in 0..font::HEIGHT {
                for fx in (0..font::WIDTH).filter(|&fx| glyph.ink(fx, fy)) {
                    self.ink_square(gx + fx * k, y + fy * k, k);
                }
            }
        }
    }

    /// Inks the `k x k` square at `(x, y)`, clipped to the image.
    pub(super) fn ink_square(&mut self, x: usize, y: usize, k: usize) {
        for py in y..(y + k).min(self.height()) {
            for px in x..(x + k).min(self.width) {
                let ink = if is_light(self.get(px, py)) {
                    INK
                } else {
                    INK_ON_DARK
                };
                self.put(px, py, ink);
            }
        }
    }

    /// Pixels `x0..x1` by `y0..y1`.
    pub(super) fn fill_rect(&mut self, x0: usize, y0: usize, x1: usize, y1: usize, color: Rgb) {
        let (x1, y1) = (x1.min(self.width), y1.min(self.height()));
        let x0 = x0.min(x1);
        for y in y0..y1 {
            let row = y * self.width;
            for px in self.pixels[(row + x0) * 3..(row + x1) * 3].chunks_exact_mut(3) {
                px.copy_from_slice(&color);
            }
        }
    }

    /// The pixels whose centres lie within `r` of `(cx, cy)`.
    pub(super) fn fill_disc(&mut self, cx: f32, cy: f32, r: f32, color: Rgb) {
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
    pub(super) fn fill_triangle(
        &mut self,
        a: (f32, f32),
        b: (f32, f32),
        c: (f32, f32),
        color: Rgb,
    ) {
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
