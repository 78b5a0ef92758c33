//! What Karel's frames draw beyond the shared canvas's shapes
//! ([`tracesynth_harness::canvas`]): marker counts as text, inked to contrast with what is
//! under them.

use crate::rl::render::font::{self, Glyph};
use tracesynth_harness::canvas::{Canvas, Rgb};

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

/// Text on a canvas: the font's glyphs, each pixel inked black or white.
pub(super) trait Text {
    /// `glyphs` left to right from top-left pixel `(x, y)`, each font pixel a `k x k` square,
    /// each pixel inked black or white, whichever contrasts more with what is under it.
    fn text(&mut self, x: usize, y: usize, k: usize, glyphs: &[Glyph]);

    /// Inks the `k x k` square at `(x, y)`, clipped to the image.
    fn ink_square(&mut self, x: usize, y: usize, k: usize);
}

impl Text for Canvas<'_> {
    fn text(&mut self, x: usize, y: usize, k: usize, glyphs: &[Glyph]) {
        for (i, &glyph) in glyphs.iter().enumerate() {
            let gx = x + i * ADVANCE * k;
            for fy in 0..font::HEIGHT {
                for fx in (0..font::WIDTH).filter(|&fx| glyph.ink(fx, fy)) {
                    self.ink_square(gx + fx * k, y + fy * k, k);
                }
            }
        }
    }

    fn ink_square(&mut self, x: usize, y: usize, k: usize) {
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
}
