//! The LEAPS rewards' unit tests: what each task pays along short episodes, and when it ends.

use super::*;

/// Instance `seed` of task `name` at `size` and its reward state.
fn episode(name: &str, size: (usize, usize), seed: u32) -> (World, LeapsReward) {
    let task = LeapsTask::by_name(name).unwrap();
    let (world, rng) = task.generate(size, seed).unwrap();
    let reward = LeapsReward::new(task, &world, rng).unwrap();
    (world, reward)
}

fn marked_cells(world: &World) -> Vec<(usize, usize)> {
    marked(world).map(|i| cell_of(world, i)).collect()
}

fn with_count(world: World, (r, c): (usize, usize), n: u8) -> World {
    world.with_markers(r, c, n).unwrap()
}

#[test]
fn top_off_pays_a_share_a_topped_cell_and_fails_on_strays_and_empties() {
    // TopOff(seed=0) marks m = 6 cells (leaps-tasks.md §3).
    let (world, mut reward) = episode("TopOff", (12, 12), 0);
    let cells = marked_cells(&world);
    assert_eq!(cells.len(), 6);
    let mut w = with_count(world.clone(), cells[0], 2);
    assert_eq!(reward.reward(&mut w), (false, 1.0 / 6.0));
    let mut w = with_count(w, cells[0], 1);
    assert_eq!(reward.reward(&mut w), (false, -1.0 / 6.0), "a 2 back to 1");
    let mut stray = with_count(world.clone(), (0, 0), 1);
    assert_eq!(reward.reward(&mut stray), (true, FAILURE));
    let (world, mut reward) = episode("TopOff", (12, 12), 0);
    let mut emptied = with_count(world, cells[1], 0);
    assert_eq!(reward.reward(&mut emptied), (true, FAILURE));
}

#[test]
fn top_off_completes_at_m_dense_and_sparse() {
    // TopOff(seed=1) marks m = 1 cell.
    for (name, paid) in [("TopOff", 1.0), ("TopOffSparse", 1.0)] {
        let (world, mut reward) = episode(name, (12, 12), 1);
        let cells = marked_cells(&world);
        assert_eq!(cells.len(), 1);
        let mut w = world.clone();
        assert_eq!(reward.reward(&mut w), (false, 0.0), "{name}: nothing yet");
        let mut w = with_count(w, cells[0], 2);
        assert_eq!(reward.reward(&mut w), (true, paid), "{name}");
    }
}

#[test]
fn four_corners_pays_a_quarter_a_corner() {
    let (world, mut reward) = episode("FourCorners", (12, 12), 3);
    let mut w = with_count(world, (0, 0), 1);
    assert_eq!(reward.reward(&mut w), (false, 0.25));
    let mut w = with_count(w, (9, 9), 1);
    assert_eq!(reward.reward(&mut w), (false, 0.25));
    let mut w = with_count(w, (0, 0), 2);
    assert_eq!(reward.reward(&mut w), (true, FAILURE), "2 on a corner");
    let (world, mut reward) = episode("FourCornersSparse", (12, 12), 3);
    let mut w = world;
    for corner in [(0, 0), (0, 9), (9, 0)] {
        w = with_count(w, corner, 1);
        assert_eq!(reward.reward(&mut w), (false, 0.0));
    }
    let mut w = with_count(w, (9, 9), 1);
    assert_eq!(reward.reward(&mut w), (true, 1.0));
}

#[test]
fn harvesting_pays_a_share_a_pick_and_fails_on_a_put() {
    let (world, mut reward) = episode("Harvester", (8, 8), 2);
    let mut w = with_count(world, (0, 0), 0);
    assert_eq!(reward.reward(&mut w), (false, 1.0 / 36.0));
    let mut w = with_count(w, (0, 0), 1);
    assert_eq!(reward.reward(&mut w), (true, FAILURE));
    let (world, mut reward) = episode("CleanHouse", (14, 22), 2);
    let cell = marked_cells(&world)[0];
    let mut w = with_count(world, cell, 0);
    assert_eq!(reward.reward(&mut w), (false, 1.0 / 11.0));
    let (world, mut reward) = episode("HarvesterSparse", (8, 8), 2);
    let mut w = world;
    for cell in 0..35 {
        w = with_count(w, (cell / 6, cell % 6), 0);
        assert_eq!(reward.reward(&mut w), (false, 0.0));
    }
    let mut w = with_count(w, (5, 5), 0);
    assert_eq!(reward.reward(&mut w), (true, 1.0));
}

#[test]
fn door_key_opens_the_door_then_pays_the_topped_goal() {
    let (world, mut reward) = episode("DoorKey", (8, 8), 4);
    let cells = marked_cells(&world);
    let (key, goal) = if cells[0].1 < 3 {
        (cells[0], cells[1])
    } else {
        (cells[1], cells[0])
    };
    assert!(
        world.is_wall(1, 3) && world.is_wall(2, 3),
        "the door is shut"
    );
    let mut w = world.clone();
    assert_eq!(reward.reward(&mut w), (false, 0.0));
    let mut w = with_count(w, key, 0);
    assert_eq!(reward.reward(&mut w), (false, 0.5));
    assert!(
        !w.is_wall(1, 3) && !w.is_wall(2, 3),
        "the key opens both door cells"
    );
    assert!(
        w.is_wall(0, 3) && w.is_wall(3, 3),
        "the rest of the column stays"
    );
    let mut topped = with_count(w.clone(), goal, 2);
    assert_eq!(reward.clone().reward(&mut topped), (true, 0.5));
    let mut stray = with_count(w.clone(), key, 1);
    assert_eq!(reward.clone().reward(&mut stray), (true, FAILURE));
    let mut picked = with_count(w, goal, 0);
    assert_eq!(reward.reward(&mut picked), (true, FAILURE));
    let (world, mut reward) = episode("DoorKey", (8, 8), 4);
    let mut put = with_count(world, goal, 2);
    assert_eq!(
        reward.reward(&mut put),
        (true, FAILURE),
        "a put while locked"
    );
}

#[test]
fn one_stroke_walls_each_cell_left_and_tops_out_at_35_of_36() {
    // A world of the task with the hero at (0, 0): a serpentine over the 6 x 6 interior
    // is a Hamiltonian path, 35 moves to new cells.
    let task = LeapsTask::by_name("OneStroke").unwrap();
    let start = World::new(6, 6).unwrap();
    let mut reward = LeapsReward::new(task, &start, RandomState::new(0)).unwrap();
    let mut w = start;
    let mut total = 0.0;
    for k in 1..36 {
        let (r, c) = (k / 6, if (k / 6) % 2 == 0 { k % 6 } else { 5 - k % 6 });
        let before = w.hero();
        w = w.with_hero(r, c, Direction::E).unwrap();
        let (done, r) = reward.reward(&mut w);
        assert!(!done);
        assert_eq!(r, 1.0 / 36.0);
        assert!(
            w.is_wall(before.0 as isize, before.1 as isize),
            "the cell left is a wall"
        );
        total += r;
    }
    assert_eq!(
        reward.reward(&mut w),
        (false, 0.0),
        "a step in place pays nothing"
    );
    assert!((total - 35.0 / 36.0).abs() < 1e-12, "{total}");
}

#[test]
fn seeder_pays_a_share_a_put_and_fails_on_a_second_or_a_pick() {
    let (world, mut reward) = episode("Seeder", (8, 8), 5);
    let mut w = with_count(world, (1, 1), 1);
    assert_eq!(reward.reward(&mut w), (false, 1.0 / 36.0));
    let mut second = with_count(w.clone(), (1, 1), 2);
    assert_eq!(reward.clone().reward(&mut second), (true, FAILURE));
    let mut picked = with_count(w, (1, 1), 0);
    assert_eq!(reward.reward(&mut picked), (true, FAILURE));
}

#[test]
fn snake_eats_grows_and_dies_on_its_body() {
    let task = LeapsTask::by_name("Snake").unwrap();
    // Hero at (2, 1) facing East, the food at (2, 2): one move eats it.
    let start = World::new(6, 6)
        .unwrap()
        .with_hero(2, 1, Direction::E)
        .unwrap()
        .with_markers(2, 2, 1)
        .unwrap();
    let mut reward = LeapsReward::new(task, &start, RandomState::new(9)).unwrap();
    let mut w = start.with_hero(2, 2, Direction::E).unwrap();
    assert_eq!(reward.reward(&mut w), (false, 0.05));
    assert_eq!(
        w.markers_at(2, 2),
        1,
        "the marker grid keeps the eaten food"
    );
    // Back onto the old head: the body (length 2 once it has grown) holds it.
    let mut back = w.with_hero(2, 1, Direction::W).unwrap();
    assert_eq!(reward.reward(&mut back), (true, FAILURE));
    // Sensing never sees the body: the overlay shows it. The eating move left (2, 1),
    // which shows one marker; the eaten food at (2, 2) shows none, though the marker
    // grid still holds it.
    let mut obs = back.observation(false);
    reward.overlay((6, 6), &mut obs);
    let (plane, body, food) = (8 * 8, 3 * 8 + 2, 3 * 8 + 3);
    assert_eq!((obs[5 * plane + body], obs[6 * plane + body]), (0, 1));
    assert_eq!((obs[5 * plane + food], obs[6 * plane + food]), (1, 0));
}

#[test]
fn distance_tasks_pay_progress_and_end_at_the_goal_or_off_the_stairs() {
    for name in ["StairClimber", "Maze"] {
        let (world, mut reward) = episode(name, (12, 12), 6);
        let goal = marked_cells(&world)[0];
        let mut w = world
            .clone()
            .with_hero(goal.0, goal.1, Direction::E)
            .unwrap();
        assert_eq!(
            reward.reward(&mut w),
            (true, 1.0),
            "{name}: straight to the goal"
        );
    }
    let (world, mut reward) = episode("StairClimberSparse", (12, 12), 6);
    // Interior (0, 0) is prog_policies' (1, 1), far above the staircase band.
    let mut off = world.with_hero(0, 0, Direction::E).unwrap();
    assert_eq!(reward.reward(&mut off), (true, FAILURE));
}

#[test]
fn a_world_without_what_the_task_needs_is_an_error() {
    let empty = World::new(10, 10).unwrap();
    for name in ["StairClimber", "Maze", "TopOff", "DoorKey"] {
        let task = LeapsTask::by_name(name).unwrap();
        let e = LeapsReward::new(task, &empty, RandomState::new(0)).unwrap_err();
        assert!(e.to_string().contains(name), "{e}");
    }
    let small = World::new(2, 2).unwrap();
    let harvester = LeapsTask::by_name("Harvester").unwrap();
    assert!(LeapsReward::new(harvester, &small, RandomState::new(0)).is_err());
}
