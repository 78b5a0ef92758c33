//! A 3 x 5 bitmap font of the ten digits and the letters of "BAG", built in so that drawing a
//! count needs no font file. 3 x 5 is the smallest grid on which every digit stays distinct.

/// Columns of a glyph.
pub(super) const WIDTH: usize = 3;
/// Rows of a glyph.
pub(super) const HEIGHT: usize = 5;

/// One glyph: 5 rows of 3 bits, the top row in the highest bits, the leftmost column in the
/// highest bit of its row.
#[derive(Clone, Copy)]
pub(super) struct Glyph(u16);

impl Glyph {
    /// Whether font pixel `(x, y)` (`x < WIDTH`, `y < HEIGHT`) is ink.
    pub(super) fn ink(self, x: usize, y: usize) -> bool {
        let bit = (HEIGHT - 1 - y) * WIDTH + (WIDTH - 1 - x);
        self.0 >> bit & 1 == 1
    }
}

/// No ink: the filler of a digit buffer.
pub(super) const BLANK: Glyph = Glyph(0);

/// A glyph from its rows, top first, each 3 bits left to right.
const fn rows(r: [u16; HEIGHT]) -> Glyph {
    Glyph(r[0] << 12 | r[1] << 9 | r[2] << 6 | r[3] << 3 | r[4])
}

const DIGITS: [Glyph; 10] = [
    rows([0b111, 0b101, 0b101, 0b101, 0b111]),
    rows([0b010, 0b110, 0b010, 0b010, 0b111]),
    rows([0b111, 0b001, 0b111, 0b100, 0b111]),
    rows([0b111, 0b001, 0b111, 0b001, 0b111]),
    rows([0b101, 0b101, 0b111, 0b001, 0b001]),
    rows([0b111, 0b100, 0b111, 0b001, 0b111]),
    rows([0b111, 0b100, 0b111, 0b101, 0b111]),
    rows([0b111, 0b001, 0b001, 0b001, 0b001]),
    rows([0b111, 0b101, 0b111, 0b101, 0b111]),
    rows([0b111, 0b101, 0b111, 0b001, 0b111]),
];

/// "BAG", the label of the bag's count.
pub(super) const BAG: [Glyph; 3] = [
    rows([0b110, 0b101, 0b110, 0b101, 0b110]),
    rows([0b010, 0b101, 0b111, 0b101, 0b101]),
    rows([0b011, 0b100, 0b101, 0b101, 0b011]),
];

/// Most decimal digits of a `u32`.
pub(super) const MAX_DIGITS: usize = 10;

/// The decimal digits of `n` (no leading zeros; "0" for 0) as glyphs, in `buf`.
pub(super) fn decimal(n: u32, buf: &mut [Glyph; MAX_DIGITS]) -> &[Glyph] {
    let mut rest = n;
    let mut start = MAX_DIGITS;
    loop {
        start -= 1;
        buf[start] = DIGITS[(rest % 10) as usize];
        rest /= 10;
        if rest == 0 {
            return &buf[start..];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bitmap(g: Glyph) -> Vec<bool> {
        (0..HEIGHT)
            .flat_map(|y| (0..WIDTH).map(move |x| g.ink(x, y)))
            .collect()
    }

    #[test]
    fn every_glyph_is_distinct() {
        let all: Vec<Vec<bool>> = DIGITS.iter().chain(&BAG).map(|&g| bitmap(g)).collect();
        for (i, a) in all.iter().enumerate() {
            assert!(a.iter().any(|&b| b), "glyph {i} is blank");
            for (j, b) in all.iter().enumerate().skip(i + 1) {
                assert_ne!(a, b, "glyphs {i} and {j}");
            }
        }
    }

    #[test]
    fn one_has_its_stem_in_the_middle_column() {
        // From the bitmap drawn above: 010 / 110 / 010 / 010 / 111.
        let one = bitmap(DIGITS[1]);
        let expected = [
            false, true, false, true, true, false, false, true, false, false, true, false, true,
            true, true,
        ];
        assert_eq!(one, expected);
    }

    #[test]
    fn decimal_writes_the_digits_of_a_number() {
        let mut buf = [BLANK; MAX_DIGITS];
        for (n, digits) in [
            (0u32, "0"),
            (7, "7"),
            (12, "12"),
            (255, "255"),
            (u32::MAX, "4294967295"),
        ] {
            let got: Vec<Vec<bool>> = decimal(n, &mut buf).iter().map(|&g| bitmap(g)).collect();
            let want: Vec<Vec<bool>> = digits
                .bytes()
                .map(|d| bitmap(DIGITS[usize::from(d - b'0')]))
                .collect();
            assert_eq!(got, want, "{n}");
        }
    }
}
