//! The renderer's unit tests: sizes, colours, the hero, marker counts, the bag strip and bounds.

use super::canvas::{INK, INK_ON_DARK};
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

fn render(world: &World, bag: BagRule, cell: usize) -> (Vec<u8>, usize, usize) {
    render_rgb(world, bag, cell).unwrap()
}

#[test]
fn dimensions_are_the_worlds_with_a_strip_for_a_finite_bag() {
    let world = World::new(3, 5).unwrap();
    let (pixels, h, w) = render(&world, BagRule::Unlimited, CELL_PIXELS);
    assert_eq!((h, w), (5 * 32, 7 * 32));
    assert_eq!(pixels.len(), h * w * 3);
    let (pixels, h, w) = render(&world, BagRule::Finite, 20);
    assert_eq!((h, w, pixels.len()), (6 * 20, 7 * 20, 6 * 20 * 7 * 20 * 3));
    for tiny in [0, 1, 13] {
        let (pixels, h, w) = render(&world, BagRule::Unlimited, tiny);
        assert_eq!((h, w, pixels.len()), (5 * 14, 7 * 14, 5 * 14 * 7 * 14 * 3));
    }
}

#[test]
fn walls_and_floor_have_their_colours() {
    // Interior wall at (0, 1); the hero at (0, 0); (1, 1) is empty floor.
    let world = World::from_ascii("#####\n#>#.#\n#...#\n#####\n").unwrap();
    let s = CELL_PIXELS;
    let (pixels, _, w) = render(&world, BagRule::Unlimited, s);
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
        let (pixels, _, w) = render(&world, BagRule::Unlimited, s);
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
fn the_count_shows_over_the_hero_and_the_disc_beside_it() {
    let s = CELL_PIXELS;
    let world = World::new(1, 1).unwrap().with_markers(0, 0, 8).unwrap();
    let (pixels, _, w) = render(&world, BagRule::Unlimited, s);
    let colours: Vec<Rgb> = cell_pixels(&pixels, w, s, 1, 1)
        .chunks(3)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    for (what, colour) in [
        ("hero", HERO),
        ("disc", MARKER),
        ("ink on the hero", INK_ON_DARK),
    ] {
        assert!(colours.contains(&colour), "{what} missing");
    }
    // The hero faces East and its triangle covers the cell centre, so the "8" there is
    // white ink on blue (its middle bar crosses the centre row).
    let row = s + s / 2 - 1;
    let inked = (s..2 * s).any(|x| pixel(&pixels, w, x, row) == INK_ON_DARK);
    assert!(inked, "no white ink on the centre row");
}

/// The frame of a 3 x 4 world with `n` markers at `(r, c)` and the hero at (2, 3).
fn with_count(n: u8, r: usize, c: usize, cell: usize) -> (Vec<u8>, usize) {
    let world = World::new(3, 4)
        .unwrap()
        .with_hero(2, 3, Direction::S)
        .unwrap()
        .with_markers(r, c, n)
        .unwrap();
    let (pixels, _, w) = render(&world, BagRule::Unlimited, cell);
    (pixels, w)
}

#[test]
fn every_count_looks_different_and_stays_in_its_cell() {
    for cell in [0, 14, 17, 32, 45] {
        let s = cell.max(MIN_CELL);
        let (empty, w) = with_count(0, 0, 0, cell);
        let images: Vec<Vec<u8>> = (1..=255u8)
            .map(|n| {
                let (pixels, _) = with_count(n, 1, 2, cell);
                // Every pixel outside grid cell (2, 3) is that of the empty world.
                for (i, (a, b)) in pixels.chunks(3).zip(empty.chunks(3)).enumerate() {
                    let (x, y) = (i % w, i / w);
                    let inside = (3 * s..4 * s).contains(&x) && (2 * s..3 * s).contains(&y);
                    assert!(
                        inside || a == b,
                        "{n} markers at cell {cell}: pixel ({x}, {y})"
                    );
                }
                cell_pixels(&pixels, w, s, 2, 3)
            })
            .collect();
        for (i, a) in images.iter().enumerate() {
            for (j, b) in images.iter().enumerate().skip(i + 1) {
                assert_ne!(a, b, "{} and {} markers at cell {cell}", i + 1, j + 1);
            }
        }
    }
}

#[test]
fn a_count_looks_the_same_in_every_cell() {
    for n in [1, 9, 10, 99, 100, 255] {
        let (a, w) = with_count(n, 0, 0, 20);
        let (b, _) = with_count(n, 2, 1, 20);
        assert_eq!(
            cell_pixels(&a, w, 20, 1, 1),
            cell_pixels(&b, w, 20, 3, 2),
            "{n}"
        );
    }
}

/// The strip's pixels: the rows below the grid.
fn strip(world: &World, cell: usize) -> Vec<u8> {
    let (pixels, _, w) = render(world, BagRule::Finite, cell);
    pixels[(world.rows() + 2) * cell * w * 3..].to_vec()
}

#[test]
fn the_strip_shows_the_bag_and_only_the_bag() {
    let world = World::from_ascii("#####\n#>.3#\n#####\n").unwrap();
    let (plain, h, _) = render(&world, BagRule::Unlimited, 32);
    let strips: Vec<Vec<u8>> = [0, 3, 12, 255, u32::MAX]
        .into_iter()
        .map(|bag| {
            let bagged = world.clone().with_bag(bag);
            let (pixels, _, w) = render(&bagged, BagRule::Finite, 32);
            assert_eq!(
                &pixels[..h * w * 3],
                &plain[..],
                "bag {bag}: the grid changed"
            );
            assert_eq!(
                render(&bagged, BagRule::Unlimited, 32).0,
                plain,
                "bag {bag}"
            );
            strip(&bagged, 32)
        })
        .collect();
    for (i, a) in strips.iter().enumerate() {
        assert!(a.chunks(3).any(|p| p == INK), "strip {i} has no ink");
        for b in &strips[i + 1..] {
            assert_ne!(a, b);
        }
    }
}

#[test]
fn the_strip_fits_its_text_in_every_world() {
    for cols in 1..=6 {
        for cell in MIN_CELL..=40 {
            let (width, margin) = ((cols + 2) * cell, cell / 4);
            let (labelled, k) = strip_layout(font::MAX_DIGITS, width - margin, cell);
            let glyphs = font::MAX_DIGITS + if labelled { 4 } else { 0 };
            assert!(
                margin + text_width(glyphs, k) <= width,
                "{cols} cols, cell {cell}"
            );
            assert!(font::HEIGHT * k <= cell, "{cols} cols, cell {cell}");
        }
    }
    // The default cell labels small bags even in the narrowest world.
    assert!(strip_layout(2, 3 * 32 - 8, 32).0);
}

#[test]
fn bounds_are_errors() {
    let world = World::new(3, 4).unwrap();
    assert!(render_rgb(&world, BagRule::Finite, MAX_CELL_PIXELS).is_ok());
    for cell in [MAX_CELL_PIXELS + 1, usize::MAX] {
        let e = render_rgb(&world, BagRule::Finite, cell).unwrap_err();
        assert!(
            e.to_string().contains("at most 256 (MAX_CELL_PIXELS)"),
            "{e}"
        );
    }
    let largest = World::new(255, 255).unwrap();
    let e = frame_size(&largest, BagRule::Unlimited, MAX_CELL_PIXELS).unwrap_err();
    assert!(e.to_string().contains("MAX_FRAME_BYTES"), "{e}");
    let (h, w) = frame_size(&largest, BagRule::Finite, CELL_PIXELS).unwrap();
    assert_eq!(
        (h, w),
        (258 * 32, 257 * 32),
        "the default cell fits the largest world"
    );
}

#[test]
fn render_into_checks_the_buffer_size() {
    let world = World::from_ascii("####\n#v.#\n#.3#\n####\nbag: 5\n").unwrap();
    let (pixels, h, w) = render(&world, BagRule::Finite, 16);
    let len = h * w * 3;
    for wrong in [0, len - 1, len + 1, len * 2] {
        let mut buf = vec![7u8; wrong];
        assert!(render_rgb_into(&world, BagRule::Finite, 16, &mut buf).is_err());
        assert!(buf.iter().all(|&b| b == 7), "{wrong} bytes: written to");
    }
    let mut buf = vec![7u8; len];
    render_rgb_into(&world, BagRule::Finite, 16, &mut buf).unwrap();
    assert_eq!(buf, pixels);
    // A reused buffer is fully redrawn.
    let moved = world
        .clone()
        .with_hero(0, 1, Direction::E)
        .unwrap()
        .with_bag(0);
    render_rgb_into(&moved, BagRule::Finite, 16, &mut buf).unwrap();
    assert_eq!(buf, render(&moved, BagRule::Finite, 16).0);
    assert!(render_rgb_into(&world, BagRule::Finite, usize::MAX, &mut buf).is_err());
}

/// A sample world as an uncompressed PNG at `$TMPDIR/karel-render.png`, for looking at:
/// `cargo test -p tracesynth-karel --lib render -- --ignored`.
#[test]
#[ignore = "writes a file for a visual check"]
fn write_sample_png() {
    let world = World::from_ascii(
        "##########\n#.o2#....#\n#.34#.5*.#\n#*...#...#\n#.o..#9.^#\n##########\nbag: 12\nmarkers: (1,6)=12 (2,0)=255\n",
    )
    .unwrap();
    let (pixels, h, w) = render(&world, BagRule::Finite, CELL_PIXELS);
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
