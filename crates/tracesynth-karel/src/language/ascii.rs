//! The ASCII world format of the thesis' prompts, made exact.
//!
//! ```text
//! ######
//! #.o.v#
//! #2#..#
//! #*...#
//! ######
//! bag: 3
//! markers: (0,3)=1 (2,0)=12
//! ```
//!
//! The grid includes the border walls, which must all be `#`. Interior cells:
//!
//! | glyph | cell |
//! |---|---|
//! | `#` | wall |
//! | `.` | no markers |
//! | `o` | one marker |
//! | `2`..`9` | that many markers |
//! | `*` | ten or more markers: the count is on the `markers:` line |
//! | `^ > v <` | the hero facing N, E, S, W; its cell's markers (0 if absent) are on the `markers:` line |
//!
//! After the grid come optional lines: `bag: N` (default 0) and `markers:` followed by
//! `(row,col)=N` entries, with interior 0-based coordinates, for exactly the cells whose count
//! the grid cannot show (`*` cells and the hero's cell when it holds markers).
//! [`World::to_ascii`] always writes the `bag:` line, so `from_ascii(to_ascii(w)) == w`.

use crate::language::error::{KarelError, Position};
use crate::language::world::{Direction, World};

impl World {
    /// The world in the ASCII format of this module.
    pub fn to_ascii(&self) -> String {
        let mut out = String::with_capacity((self.rows() + 3) * (self.cols() + 3));
        let border = "#".repeat(self.cols() + 2);
        out.push_str(&border);
        out.push('\n');
        let mut hidden = Vec::new();
        for r in 0..self.rows() {
            out.push('#');
            for c in 0..self.cols() {
                let m = self.markers_at(r, c);
                let glyph = if self.hero() == (r, c) {
                    self.direction().glyph()
                } else if self.is_wall(r as isize, c as isize) {
                    '#'
                } else {
                    marker_glyph(m)
                };
                if m > 0 && (glyph == '*' || self.hero() == (r, c)) {
                    hidden.push(format!("({r},{c})={m}"));
                }
                out.push(glyph);
            }
            out.push_str("#\n");
        }
        out.push_str(&border);
        out.push_str(&format!("\nbag: {}\n", self.bag()));
        if !hidden.is_empty() {
            out.push_str("markers: ");
            out.push_str(&hidden.join(" "));
            out.push('\n');
        }
        out
    }

    /// Reads a world written in the ASCII format of this module.
    ///
    /// Errors give the line and column of the first problem and what was expected there.
    pub fn from_ascii(text: &str) -> Result<World, KarelError> {
        let lines: Vec<(usize, &str)> = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim_end()))
            .filter(|(_, l)| !l.is_empty())
            .collect();
        let grid_end = lines
            .iter()
            .position(|(_, l)| !l.starts_with('#'))
            .unwrap_or(lines.len());
        let (grid, trailer) = lines.split_at(grid_end);
        let cells = read_grid(grid, text.lines().count())?;
        let mut extra = Trailer::default();
        for &(line, content) in trailer {
            extra.read_line(line, content)?;
        }
        cells.into_world(extra)
    }
}

fn marker_glyph(m: u8) -> char {
    match m {
        0 => '.',
        1 => 'o',
        2..=9 => (b'0' + m) as char,
        _ => '*',
    }
}

fn at(line: usize, column: usize) -> Position {
    Position { line, column }
}

fn found_char(c: Option<char>) -> String {
    c.map_or("end of line".to_string(), |c| format!("{c:?}"))
}

/// What the grid lines say, before the trailer lines fill in the hidden counts.
struct Cells {
    rows: usize,
    cols: usize,
    walls: Vec<bool>,
    markers: Vec<u8>,
    /// Cells whose count must come from the `markers:` line (`*` cells).
    starred: Vec<usize>,
    hero: Option<(usize, Direction)>,
    /// Line of each grid row, border rows included, for error positions.
    lines: Vec<usize>,
}

fn read_grid(grid: &[(usize, &str)], total_lines: usize) -> Result<Cells, KarelError> {
    let Some(&(first_line, top)) = grid.first() else {
        return Err(KarelError::parse(
            at(total_lines.max(1), 1),
            "a grid line of '#'",
            "no grid",
        ));
    };
    let width = top.chars().count();
    if grid.len() < 3 || width < 3 {
        return Err(KarelError::parse(
            at(first_line, 1),
            "a grid of at least 3 x 3 characters including the border",
            format!("{} x {}", width, grid.len()),
        ));
    }
    let (rows, cols) = (grid.len() - 2, width - 2);
    if rows > crate::language::world::MAX_SIDE || cols > crate::language::world::MAX_SIDE {
        return Err(KarelError::parse(
            at(first_line, 1),
            format!(
                "at most {0} x {0} interior cells",
                crate::language::world::MAX_SIDE
            ),
            format!("{rows} x {cols}"),
        ));
    }
    let mut cells = Cells {
        rows,
        cols,
        walls: vec![false; rows * cols],
        markers: vec![0; rows * cols],
        starred: Vec::new(),
        hero: None,
        lines: grid.iter().map(|&(line, _)| line).collect(),
    };
    for (r, &(line, content)) in grid.iter().enumerate() {
        let chars: Vec<char> = content.chars().collect();
        if chars.len() != width {
            return Err(KarelError::parse(
                at(line, chars.len().min(width) + 1),
                format!("a row of {width} characters"),
                format!("a row of {}", chars.len()),
            ));
        }
        for (c, &ch) in chars.iter().enumerate() {
            let border = r == 0 || r == rows + 1 || c == 0 || c == cols + 1;
            if border {
                if ch != '#' {
                    return Err(KarelError::parse(
                        at(line, c + 1),
                        "'#' (border wall)",
                        found_char(Some(ch)),
                    ));
                }
                continue;
            }
            cells.read_cell(r - 1, c - 1, ch, at(line, c + 1))?;
        }
    }
    Ok(cells)
}

impl Cells {
    fn read_cell(&mut self, r: usize, c: usize, ch: char, pos: Position) -> Result<(), KarelError> {
        let i = r * self.cols + c;
        match ch {
            '#' => self.walls[i] = true,
            '.' => {}
            'o' => self.markers[i] = 1,
            '2'..='9' => self.markers[i] = ch as u8 - b'0',
            '*' => self.starred.push(i),
            '^' | '>' | 'v' | '<' => {
                if self.hero.is_some() {
                    return Err(KarelError::parse(
                        pos,
                        "one hero only",
                        found_char(Some(ch)),
                    ));
                }
                let dir = Direction::ALL
                    .into_iter()
                    .find(|d| d.glyph() == ch)
                    .unwrap_or(Direction::N);
                self.hero = Some((i, dir));
            }
            _ => {
                return Err(KarelError::parse(
                    pos,
                    "one of '#', '.', 'o', '2'-'9', '*', '^', '>', 'v', '<'",
                    found_char(Some(ch)),
                ))
            }
        }
        Ok(())
    }

    fn into_world(mut self, extra: Trailer) -> Result<World, KarelError> {
        let Some((hero, dir)) = self.hero else {
            return Err(KarelError::parse(
                at(self.lines[0], 1),
                "a hero ('^', '>', 'v' or '<') in the grid",
                "none",
            ));
        };
        for &(line, column, r, c, n) in &extra.counts {
            let i = r.saturating_mul(self.cols).saturating_add(c);
            let shown_elsewhere = !(self.starred.contains(&i) || i == hero);
            if r >= self.rows || c >= self.cols || shown_elsewhere {
                return Err(KarelError::parse(
                    at(line, column),
                    "an entry for a '*' cell or the hero's cell",
                    format!("({r},{c})"),
                ));
            }
            if self.starred.contains(&i) && n < 10 {
                return Err(KarelError::parse(
                    at(line, column),
                    "a count of 10 or more for a '*' cell",
                    n.to_string(),
                ));
            }
            self.markers[i] = n;
        }
        if let Some(&i) = self.starred.iter().find(|&&i| self.markers[i] == 0) {
            return Err(KarelError::parse(
                at(self.lines[1 + i / self.cols], i % self.cols + 2),
                "a 'markers:' entry giving this '*' cell's count",
                "none",
            ));
        }
        World::from_parts(
            self.rows,
            self.cols,
            self.walls,
            self.markers,
            (hero / self.cols, hero % self.cols),
            dir,
            extra.bag,
        )
    }
}

/// The `bag:` and `markers:` lines.
#[derive(Default)]
struct Trailer {
    bag: u32,
    /// (line, column, row, col, count) of each `markers:` entry.
    counts: Vec<(usize, usize, usize, usize, u8)>,
}

impl Trailer {
    fn read_line(&mut self, line: usize, content: &str) -> Result<(), KarelError> {
        if let Some(rest) = content.strip_prefix("bag:") {
            let column = content.chars().count() - rest.trim_start().chars().count() + 1;
            self.bag = rest.trim().parse().map_err(|_| {
                KarelError::parse(
                    at(line, column),
                    "a bag count (0 to 4294967295)",
                    format!("{:?}", rest.trim()),
                )
            })?;
            return Ok(());
        }
        let Some(rest) = content.strip_prefix("markers:") else {
            return Err(KarelError::parse(
                at(line, 1),
                "a grid row, 'bag: N' or 'markers: (row,col)=N ...'",
                format!("{content:?}"),
            ));
        };
        let mut offset = "markers:".len();
        for entry in rest.split(' ') {
            let column = offset + 2;
            offset += entry.chars().count() + 1; // columns count characters, not bytes
            if entry.is_empty() {
                continue;
            }
            let parsed = parse_entry(entry).ok_or_else(|| {
                KarelError::parse(
                    at(line, column),
                    "an entry '(row,col)=N' with N at most 255",
                    format!("{entry:?}"),
                )
            })?;
            self.counts
                .push((line, column, parsed.0, parsed.1, parsed.2));
        }
        Ok(())
    }
}

fn parse_entry(entry: &str) -> Option<(usize, usize, u8)> {
    let (cell, count) = entry.split_once('=')?;
    let (r, c) = cell.strip_prefix('(')?.strip_suffix(')')?.split_once(',')?;
    Some((
        r.trim().parse().ok()?,
        c.trim().parse().ok()?,
        count.parse().ok()?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_documented_example() {
        let text = "######\n#.o.v#\n#2#..#\n#*...#\n######\nbag: 3\nmarkers: (0,3)=1 (2,0)=12\n";
        let w = World::from_ascii(text).unwrap();
        assert_eq!((w.rows(), w.cols()), (3, 4));
        assert_eq!(w.hero(), (0, 3));
        assert_eq!(w.direction(), Direction::S);
        assert_eq!(w.markers_at(0, 1), 1);
        assert_eq!(w.markers_at(0, 3), 1);
        assert_eq!(w.markers_at(1, 0), 2);
        assert_eq!(w.markers_at(2, 0), 12);
        assert!(w.is_wall(1, 1));
        assert_eq!(w.bag(), 3);
        assert_eq!(w.to_ascii(), text);
    }

    #[test]
    fn errors_name_line_and_column() {
        let err = World::from_ascii("####\n#>x#\n####\n").unwrap_err();
        let KarelError::Parse(e) = err else {
            panic!("{err}")
        };
        assert_eq!((e.position.line, e.position.column), (2, 3));
        let KarelError::Parse(e) = World::from_ascii("####\n#>.#\n#.#\n####\n").unwrap_err() else {
            panic!()
        };
        assert_eq!(e.position.line, 3);
        let KarelError::Parse(e) = World::from_ascii("###\n#*#\n###\n").unwrap_err() else {
            panic!()
        };
        assert!(e.expected.contains("hero"), "{e}");
        let KarelError::Parse(e) = World::from_ascii("####\n#>*#\n####\nbag: x\n").unwrap_err()
        else {
            panic!()
        };
        assert_eq!((e.position.line, e.position.column), (4, 6));
    }

    #[test]
    fn starred_cells_need_their_count() {
        assert!(World::from_ascii("####\n#>*#\n####\n").is_err());
        assert!(World::from_ascii("####\n#>*#\n####\nmarkers: (0,1)=9\n").is_err());
        let w = World::from_ascii("####\n#>*#\n####\nmarkers: (0,1)=10\n").unwrap();
        assert_eq!(w.markers_at(0, 1), 10);
        assert!(World::from_ascii("####\n#>o#\n####\nmarkers: (0,1)=3\n").is_err());
    }
}
