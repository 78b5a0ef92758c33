//! The LEAPS worlds' unit tests: each task's layout, counts and size limits.

use super::*;

fn world(name: &str, size: (usize, usize), seed: u32) -> World {
    LeapsTask::by_name(name)
        .unwrap()
        .generate(size, seed)
        .unwrap()
        .0
}

#[test]
fn names_round_trip() {
    for name in LEAPS_TASK_NAMES {
        assert_eq!(LeapsTask::by_name(name).unwrap().name(), name);
    }
    assert!(
        LeapsTask::by_name("DoorKeySparse").is_err(),
        "prog_policies has none"
    );
}

#[test]
fn top_off_marks_the_reference_counts() {
    // leaps-tasks.md §3 TopOff, checked by running prog_policies.
    let m: Vec<u32> = (0..16)
        .map(|s| world("TopOff", (12, 12), s).total_markers())
        .collect();
    assert_eq!(m, [6, 1, 3, 4, 5, 7, 2, 7, 1, 1, 1, 6, 7, 3, 6, 8]);
}

#[test]
fn clean_house_has_160_free_cells_and_11_markers() {
    for seed in 0..8 {
        let w = world("CleanHouse", (14, 22), seed);
        assert_eq!(w.walls().iter().filter(|x| !**x).count(), 160);
        assert_eq!(w.total_markers(), 11);
        assert_eq!(w.markers_at(1, 11), 1, "the fixed marker at (2, 12)");
        assert_eq!((w.hero(), w.direction()), ((0, 12), Direction::S));
    }
    let e = LeapsTask::by_name("CleanHouse")
        .unwrap()
        .check_size((12, 12));
    assert!(e.unwrap_err().to_string().contains("fixed at 14 x 22"));
}

#[test]
fn clean_house_candidates_are_the_free_cells_beside_a_wall_less_the_six_barred() {
    let wall = |r: usize, c: usize| HOUSE[r].as_bytes()[c] == b'#';
    let barred = [(1, 13), (2, 12), (3, 10), (4, 11), (5, 11), (6, 10)];
    let mut expected: Vec<(u8, u8)> = (1..13)
        .flat_map(|r| (1..21).map(move |c| (r, c)))
        .filter(|&(r, c)| !wall(r, c) && !barred.contains(&(r, c)))
        .filter(|&(r, c)| wall(r - 1, c) || wall(r + 1, c) || wall(r, c - 1) || wall(r, c + 1))
        .map(|(r, c)| (r as u8, c as u8))
        .collect();
    let mut listed = HOUSE_CANDIDATES.to_vec();
    expected.sort_unstable();
    listed.sort_unstable();
    assert_eq!((listed.len(), listed), (121, expected));
}

/// The rooms of a maze and its free edges: the free cells form a tree (connected,
/// edges = cells - 1), i.e. a perfect maze.
fn assert_perfect(w: &World) {
    let open: Vec<usize> = (0..w.rows() * w.cols())
        .filter(|&i| !w.walls()[i])
        .collect();
    let edges = open
        .iter()
        .map(|&i| {
            let (r, c) = ((i / w.cols()) as isize, (i % w.cols()) as isize);
            usize::from(!w.is_wall(r + 1, c)) + usize::from(!w.is_wall(r, c + 1))
        })
        .sum::<usize>();
    assert_eq!(edges, open.len() - 1);
    let mut seen = vec![false; w.walls().len()];
    let mut todo = vec![w.hero()];
    let mut reached = 0;
    while let Some((r, c)) = todo.pop() {
        let i = r * w.cols() + c;
        if std::mem::replace(&mut seen[i], true) {
            continue;
        }
        reached += 1;
        for (dr, dc) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
            let (nr, nc) = (r as isize + dr, c as isize + dc);
            if !w.is_wall(nr, nc) {
                todo.push((nr as usize, nc as usize));
            }
        }
    }
    assert_eq!(reached, open.len(), "every free cell is reachable");
}

#[test]
fn mazes_are_perfect_over_their_rooms() {
    for (size, rooms) in [(12, [2, 4, 6, 8, 10].as_slice()), (8, [2, 4, 6].as_slice())] {
        for seed in 0..16 {
            let w = world("MazeSparse", (size, size), seed);
            assert_perfect(&w);
            for &r in rooms {
                for c in (1..size - 2).step_by(2) {
                    assert!(
                        !w.is_wall(r as isize - 1, c as isize - 1),
                        "room ({r}, {c})"
                    );
                }
            }
            assert!(
                (0..size - 2).all(|c| w.is_wall(0, c as isize)),
                "row 1 stays walls"
            );
            assert_eq!(w.total_markers(), 1);
            assert_ne!(w.markers_at(w.hero().0, w.hero().1), 1);
        }
    }
}

#[test]
fn door_key_walls_its_column_and_places_key_and_goal() {
    for seed in 0..16 {
        let w = world("DoorKey", (8, 8), seed);
        assert!(
            (0..6).all(|r| w.is_wall(r, 3)),
            "column 4 (border included) is walls"
        );
        let left: u32 = (0..6)
            .flat_map(|r| (0..3).map(move |c| (r, c)))
            .map(|(r, c)| w.markers_at(r, c) as u32)
            .sum();
        assert_eq!((left, w.total_markers()), (1, 2));
        assert!(w.hero().1 < 3 && w.markers_at(w.hero().0, w.hero().1) == 0);
    }
}

#[test]
fn sizes_below_the_minimum_are_errors() {
    for name in LEAPS_TASK_NAMES {
        let t = LeapsTask::by_name(name).unwrap();
        let (h, w) = t.min_size();
        assert!(t.generate((h, w), 3).is_ok(), "{name} at its minimum");
        assert!(t.generate((h - 1, w), 3).is_err(), "{name} below");
        assert!(t.generate((h, MAX_SIDE + 3), 3).is_err(), "{name} above");
    }
    let stairs = LeapsTask::by_name("StairClimber").unwrap();
    assert!(stairs.check_size((8, 12)).is_err());
    assert!(stairs.check_size((12, 8)).is_ok());
}
