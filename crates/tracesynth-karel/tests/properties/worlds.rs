//! Worlds.

use crate::fixtures::config;
use crate::strategies::{any_bag, arb_world, random_params};
use proptest::prelude::*;
use tracesynth_karel::{KarelError, RandomWorld, World};

proptest! {
    #![proptest_config(config())]

    #[test]
    fn worlds_round_trip_through_ascii_and_json(w in arb_world(32, any_bag())) {
        let ascii = w.to_ascii();
        prop_assert_eq!(World::from_ascii(&ascii), Ok(w.clone()), "{}", ascii);
        prop_assert_eq!(World::from_ascii(&ascii.replace('\n', "\r\n")), Ok(w.clone()), "CRLF");
        prop_assert_eq!(ascii.lines().count() - ascii.lines().filter(|l| !l.starts_with('#')).count(), w.rows() + 2);
        prop_assert_eq!(w.to_string(), ascii.clone());

        let json = serde_json::to_string(&w).unwrap();
        prop_assert_eq!(serde_json::from_str::<World>(&json).ok(), Some(w.clone()), "{}", json);

        // Deserialization checks the invariants: no hero or markers on a wall, grid shapes.
        if let Some(i) = w.walls().iter().position(|&b| b) {
            let (r, c) = (i / w.cols(), i % w.cols());
            let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
            v["hero"] = serde_json::json!([r, c]);
            prop_assert!(serde_json::from_value::<World>(v).is_err(), "hero on the wall ({r}, {c}) accepted");
            let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
            v["markers"][r][c] = serde_json::json!(1);
            prop_assert!(serde_json::from_value::<World>(v).is_err(), "markers on the wall ({r}, {c}) accepted");
        }
        let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
        v["walls"][0].as_array_mut().unwrap().push(serde_json::json!(false));
        prop_assert!(serde_json::from_value::<World>(v).is_err(), "ragged walls accepted");
    }

    #[test]
    fn random_worlds_follow_their_parameters(params in random_params(32), seed in any::<u64>()) {
        let w = World::random(&params, seed);
        prop_assert!(w.is_ok(), "{:?}: {:?}", params, w);
        let w = w.unwrap();
        prop_assert_eq!(World::random(&params, seed), Ok(w.clone()), "not deterministic");
        prop_assert_eq!((w.rows(), w.cols()), (params.rows, params.cols));
        let (r, c) = w.hero();
        prop_assert!(!w.is_wall(r as isize, c as isize));
        for (i, (&wall, &m)) in w.walls().iter().zip(w.markers()).enumerate() {
            prop_assert!(!(wall && m > 0), "markers on the wall {}", i);
        }
        let (lo, hi) = params.markers;
        prop_assert!((lo..=hi).contains(&w.total_markers()), "{} markers, range {:?}", w.total_markers(), params.markers);
        prop_assert_eq!(w.bag(), 0);
        let walls = w.walls().iter().filter(|&&b| b).count();
        if params.wall_prob == 0.0 {
            prop_assert_eq!(walls, 0);
        }
        if params.wall_prob == 1.0 {
            prop_assert_eq!(walls, params.rows * params.cols - 1);
        }
        prop_assert_eq!(World::from_ascii(&w.to_ascii()), Ok(w.clone()));
    }

    /// Marker ranges a small world cannot hold: an `Invalid` error, never a panic.
    #[test]
    fn random_worlds_with_too_many_markers_fail_cleanly(
        rows in 1usize..=3,
        cols in 1usize..=3,
        lo in 0u32..=3000,
        extra in 0u32..=100,
        seed in any::<u64>(),
    ) {
        let params = RandomWorld { rows, cols, wall_prob: 0.3, markers: (lo, lo + extra) };
        match World::random(&params, seed) {
            Ok(w) => prop_assert!((lo..=lo + extra).contains(&w.total_markers())),
            Err(e) => {
                prop_assert!(matches!(e, KarelError::Invalid(_)), "{e:?}");
                prop_assert!(lo + extra > 255, "{:?} failed: {}", params, e);
            }
        }
        if lo > 255 * (rows * cols) as u32 {
            prop_assert!(World::random(&params, seed).is_err());
        }
    }

    #[test]
    fn random_worlds_reject_bad_parameters(
        which in 0usize..6,
        side in prop_oneof![Just(0usize), 256usize..=1000],
        prob in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), -10.0..-1e-9f64, 1.0 + 1e-9..10.0f64],
        seed in any::<u64>(),
    ) {
        let mut params = RandomWorld::default();
        match which {
            0 => params.rows = side,
            1 => params.cols = side,
            2 => params.wall_prob = prob,
            3 => params.markers = (6, 5),
            4 => params.markers = (u32::MAX, 0),
            _ => { params.rows = side; params.wall_prob = prob; }
        }
        let w = World::random(&params, seed);
        prop_assert!(matches!(w, Err(KarelError::Invalid(_))), "{:?} gave {:?}", params, w);
    }
}

/// The error for a `*` cell without a count points at the `*`, also when blank lines (which
/// the format skips) come before its row. Minimal case of `mutated_worlds_never_panic`.
#[test]
fn missing_star_count_error_points_at_the_star() {
    let text = "####\n\n#>*#\n####\n";
    let Err(KarelError::Parse(e)) = World::from_ascii(text) else {
        panic!("{text:?} parsed")
    };
    assert!(e.expected.contains("'*'"), "{e}");
    assert_eq!((e.position.line, e.position.column), (3, 3), "{e}");
}

/// Guards platform-independent seeding: `World::random` must give this world for seed 0 on
/// every platform and toolchain (ChaCha8 seeded with `seed_from_u64`, 32-bit draws only). A
/// change here breaks every seeded benchmark; update it only on purpose.
#[test]
fn random_world_golden_value() {
    let w = World::random(&RandomWorld::default(), 0).unwrap();
    assert_eq!(
        w.to_ascii(),
        "########\n#o.#...#\n#......#\n#...o..#\n#.....v#\n#o.....#\n#..#...#\n########\nbag: 0\n"
    );
}
