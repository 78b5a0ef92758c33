//! The robot-and-ball grid domain of the thesis (Example 1, Figure 2.3): a robot on an
//! `n x n` grid fetches a ball. The state is the robot's and the ball's cells, whether the
//! robot holds the ball, and the grid size.
//!
//! The DSL, as a [`Grammar`](tracesynth_grammar::Grammar) the synthesis engine enumerates ([`grid_grammar`]):
//! ```text
//! Start = Sequence
//! Sequence = Operation | (Operation; Sequence)
//! Operation = Transformation | ControlStatement
//! Transformation = moveRight | moveDown | moveLeft | moveUp | drop | grab
//! ControlStatement = IF(Condition, Sequence, Sequence) | WHILE(Condition, Sequence)
//! Condition = atTop | atBottom | atLeft | atRight
//!           | notAtTop | notAtBottom | notAtLeft | notAtRight
//! ```
//!
//! Semantics ([`GridDomain`]): `x` grows to the right and `y` downward, `(0, 0)` is the top
//! left. Nothing ever fails:
//! - a move off the grid does nothing; a robot holding the ball carries it;
//! - `grab` takes the ball when it lies on the robot's cell and the robot holds nothing, and
//!   does nothing otherwise; `drop` puts a held ball down on the robot's cell, and does nothing
//!   when the robot holds none;
//! - `atTop` is `y == 0`, `atBottom` is `y == n - 1`, `atLeft` is `x == 0`, `atRight` is
//!   `x == n - 1`, and `notAt...` their negations;
//! - a `WHILE` whose condition still holds after [`WHILE_CAP_PER_SIDE`]` * n` iterations
//!   fails the run ([`Execution::finished`] is `false`): no program that ends needs more, as
//!   each iteration that changes nothing repeats forever, and a silent stop would let the
//!   synthesizer accept loops that only end by exhaustion (`WHILE(notAtTop, moveRight)` as
//!   "move to the right wall"), which break on the worlds where their condition is false.
//!
//! - a run fails once it has executed [`PRIMITIVES_PER_CELL`]` * n * n` primitives.
//!
//! A run's trace is its initial state and the state after every primitive that changed it.
//!
//! The crate is the grid domain whole, and builds without physics:
//! - the language: [`GridState`] (`state`), [`Primitive`] and [`Condition`] (`primitive`), the
//!   text (`syntax`), the interpreter ([`execute`], `interpreter`), the [`Domain`](tracesynth_engine::Domain)
//!   of the synthesis engine (`domain`) and its trace signatures (`signature`);
//! - the benchmark: generated problems ([`generate_grid`]) and their dataset file
//!   ([`GridDataset`]);
//! - the tasks of the envs ([`task`], `envs/robotball/tasks.json`) and the env core of
//!   `RobotBallGrid-v0` ([`GridEnv`], [`GridVecEnv`]); [`cursor`] runs a program a primitive
//!   at a time, as a policy.
//!
//! The same task in a continuous world (rapier2d physics, the `RobotBall-v0` env, grid
//! programs run there by closed-loop controllers, trajectories abstracted back to grid traces)
//! is the crate `tracesynth-robotball-continuous`, built on this one.
//!
//! ```
//! use tracesynth_robotball::{run, GridDomain, GridState};
//! let domain = GridDomain::new();
//! let fetch = domain.parse_tree("(WHILE(notAtRight, moveRight); grab)").unwrap();
//! let start = GridState { robot: (0, 2), ball: (3, 2), holds: false, size: 4 };
//! let trace = run(&domain, &fetch, &start);
//! assert_eq!(trace.len(), 5); // the start, three moves and the grab
//! assert!(trace.last().unwrap().holds);
//! ```

#![deny(missing_docs)]

pub mod cursor;
mod dataset;
mod domain;
mod error;
mod generate;
mod generator;
mod grid_env;
mod grid_render;
mod interpreter;
mod primitive;
mod rules;
mod signature;
mod state;
mod syntax;
pub mod task;
mod work_units;

pub use dataset::{
    grid_domain, GridDataset, GridHeldOut, GridProblem, GRID_DATASET_VERSION, GRID_DOMAIN,
};
pub use error::RobotBallError;
pub use generate::{
    carries, generate_grid, generate_grid_with_progress, MAX_GRID_GENERATED_SIZE,
    MAX_GRID_PER_DEPTH, MAX_GRID_WORLDS,
};
pub use generator::GridGenerator;
pub use grid_env::{
    primitive, program_actions, Episode, GridEnv, GridReward, GridStep, GridVecEnv, Sampler,
    MAX_GRID_ENVS, OBSERVATION_LEN as GRID_OBSERVATION_LEN,
};
pub use grid_render::{render_ascii, render_rgb, GRID_CELL_PIXELS};
pub use interpreter::{execute, run, Execution, PRIMITIVES_PER_CELL, WHILE_CAP_PER_SIDE};
pub use primitive::{Condition, Primitive};
pub use rules::{grid_grammar, Arena, GridDomain};
pub use state::GridState;
pub use syntax::{MAX_GRID_NESTING, MAX_GRID_STATEMENTS};
pub use task::{Instance, ReadyTask, Task, TaskSet};

#[cfg(test)]
pub(crate) use interpreter::Run;
pub(crate) use rules::Kind;

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::SeedableRng;
    use tracesynth_engine::{run_config, Config, Domain, Example, Limits, MatchMode, Problem};

    fn state(robot: (u8, u8), ball: (u8, u8), size: u8) -> GridState {
        GridState {
            robot,
            ball,
            holds: false,
            size,
        }
    }

    #[test]
    fn the_semantics_of_the_module_docs() {
        let s = state((0, 0), (1, 0), 3);
        assert_eq!(Primitive::MoveLeft.apply(s), s, "off the grid: nothing");
        assert_eq!(Primitive::MoveUp.apply(s), s);
        assert_eq!(Primitive::Grab.apply(s), s, "away from the ball: nothing");
        assert_eq!(Primitive::Drop.apply(s), s, "holding nothing: nothing");
        let at = Primitive::MoveRight.apply(s);
        assert_eq!(at.robot, (1, 0));
        let held = Primitive::Grab.apply(at);
        assert!(held.holds);
        let carried = Primitive::MoveDown.apply(Primitive::MoveRight.apply(held));
        assert_eq!(
            (carried.robot, carried.ball),
            ((2, 1), (2, 1)),
            "the ball travels along"
        );
        let dropped = Primitive::Drop.apply(carried);
        assert!(!dropped.holds && dropped.ball == (2, 1));
        assert_eq!(
            Primitive::MoveLeft.apply(dropped).ball,
            (2, 1),
            "a dropped ball stays"
        );
        let corner = state((2, 2), (0, 0), 3);
        let names = |s: &GridState| {
            Condition::ALL
                .iter()
                .filter(|c| c.holds(s))
                .map(|c| c.name())
                .collect::<Vec<_>>()
        };
        assert_eq!(
            names(&corner),
            ["atBottom", "atRight", "notAtTop", "notAtLeft"]
        );
    }

    #[test]
    fn a_while_past_its_cap_fails_the_run() {
        let d = GridDomain::new();
        let spin = d.parse_tree("WHILE(atTop, (moveRight; moveLeft))").unwrap();
        let run = execute(&d, &spin, &state((0, 0), (2, 2), 3));
        assert!(!run.finished);
        assert_eq!(run.trace.len(), 1 + 2 * WHILE_CAP_PER_SIDE * 3);
        let stuck = d.parse_tree("(WHILE(notAtTop, moveRight); grab)").unwrap();
        let run = execute(&d, &stuck, &state((0, 2), (0, 2), 4));
        assert!(
            !run.finished,
            "stops by exhaustion, never reaching the grab"
        );
        assert_eq!(run.trace.last().unwrap().robot, (3, 2));
        assert!(!run.trace.last().unwrap().holds);
        let walk = d
            .parse_tree("WHILE(notAtLeft, (moveLeft; moveLeft))")
            .unwrap();
        let run = execute(&d, &walk, &state((3, 0), (0, 0), 4));
        assert!(run.finished, "ends within its cap, with moves at the wall");
        assert_eq!(run.trace.last().unwrap().robot, (0, 0));
    }

    #[test]
    fn a_run_past_its_primitive_budget_fails() {
        let d = GridDomain::new();
        let pace = "WHILE(notAtRight, (WHILE(notAtBottom, moveDown); WHILE(notAtTop, moveUp)))";
        let run = execute(&d, &d.parse_tree(pace).unwrap(), &state((0, 0), (3, 3), 4));
        assert!(!run.finished);
        assert_eq!(
            run.trace.len(),
            1 + PRIMITIVES_PER_CELL * 16,
            "every move changed the state"
        );
    }

    #[test]
    fn printing_and_parsing_round_trip() {
        let d = GridDomain::new();
        for text in [
            "moveRight",
            "(moveRight; grab)",
            "(WHILE(notAtRight, moveRight); grab; IF(atBottom, drop, (moveDown; drop)))",
        ] {
            let tree = d.parse_tree(text).unwrap();
            d.grammar().check(&tree).unwrap();
            assert_eq!(d.print(&tree), text);
        }
        assert_eq!(
            d.print(&d.parse_tree("moveUp; drop").unwrap()),
            "(moveUp; drop)"
        );
        assert!(d
            .parse_tree("WHILE(atTop moveRight)")
            .unwrap_err()
            .contains("expected \",\""));
        assert!(d.parse_tree("jump").unwrap_err().contains("\"jump\""));
    }

    proptest! {
        #[test]
        fn random_programs_print_parse_and_run_within_bounds(seed in any::<u64>(), x in 0u8..5, y in 0u8..5) {
            let d = GridDomain::new();
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let p = d.grammar().random_program(&mut rng, 7).unwrap();
            prop_assert_eq!(d.parse_tree(&d.print(&p)).unwrap(), p.clone());
            let start = state((x, y), (4 - x, y), 5);
            let trace = run(&d, &p, &start);
            for pair in trace.windows(2) {
                prop_assert_ne!(pair[0], pair[1], "only changes are recorded");
                let (a, b) = (pair[0], pair[1]);
                prop_assert!(a.robot.0.abs_diff(b.robot.0) + a.robot.1.abs_diff(b.robot.1) <= 1);
                prop_assert!(b.robot.0 < 5 && b.robot.1 < 5);
                prop_assert!(!b.holds || b.ball == b.robot);
            }
        }
    }

    #[test]
    fn the_engine_synthesizes_a_fetch_program_from_demonstrations() {
        let d = GridDomain::new();
        let reference = d
            .parse_tree("(WHILE(notAtRight, moveRight); grab)")
            .unwrap();
        let examples: Vec<Example<GridState>> = [(0, 1, 4), (1, 0, 5), (2, 3, 6)]
            .iter()
            .map(|&(x, y, n)| {
                let start = state((x, y), (n - 1, y), n);
                let trace = run(&d, &reference, &start);
                Example {
                    input: start,
                    output: *trace.last().unwrap(),
                    trace,
                }
            })
            .collect();
        let problem = Problem::new(examples.clone(), MatchMode::Exact);
        let limits = Limits {
            budget: 200_000,
            max_size: 14,
            ..Limits::default()
        };
        let result = run_config(
            &d,
            &problem,
            &Config::named("probe+traces+depth+keep").unwrap(),
            None,
            &limits,
        )
        .unwrap();
        let found = result.program.expect("solved");
        let fresh = state((0, 0), (6, 0), 7);
        assert_eq!(
            run(&d, &found, &fresh).last(),
            run(&d, &reference, &fresh).last(),
            "{}",
            d.print(&found)
        );
        for e in &examples {
            assert_eq!(run(&d, &found, &e.input), e.trace);
        }
    }
}
