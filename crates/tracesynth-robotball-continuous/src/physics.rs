//! The continuous robot-and-ball world on rapier2d: a walled `n x n` arena of cells of side
//! [`WorldParams::cell`], a dynamic disc robot (rotation locked) under velocity control and a
//! dynamic ball with damping that bounces off the walls.
//!
//! The robot is a gripper above the table: it collides with the walls but passes over the
//! ball, so the ball moves only when it is held (or rolls on after a drop). A grip taken within
//! [`WorldParams::reach`] of the ball holds it with a fixed joint that pulls it under the
//! robot's centre; releasing the grip removes the joint. Coordinates are the grid's: `x` to
//! the right, `y` downward, the arena spans `[0, n * cell]` on both axes, and cell `(i, j)`
//! spans `[i * cell, (i + 1) * cell)` in `x` and `[j * cell, (j + 1) * cell)` in `y`.
//!
//! Every env step runs [`WorldParams::substeps`] physics steps of `dt / substeps`. The world
//! is deterministic: the same start and actions give bit-identical states (rapier's
//! determinism on one machine), and [`ContinuousWorld::new`] rebuilds a world from scratch,
//! which is the cheapest reset of so small a scene.
//!
//! ```
//! use tracesynth_robotball::GridState;
//! use tracesynth_robotball_continuous::{physics::ContinuousWorld, TaskSet};
//! let params = TaskSet::standard().world;
//! let start = GridState { robot: (0, 1), ball: (0, 1), holds: false, size: 4 };
//! let mut world = ContinuousWorld::new(&params, &start, [0.0; 4]);
//! world.step([0.0, 0.0, 1.0]); // grip
//! assert!(world.holding());
//! for _ in 0..30 {
//!     world.step([1.0, 0.0, 1.0]); // right, holding
//! }
//! assert!(world.ball()[0] > 2.0, "the ball came along");
//! ```

use crate::world::WorldParams;
use rapier2d::prelude::*;
use tracesynth_robotball::GridState;

/// One body's position and velocity, `[x, y, vx, vy]`.
pub type BodyState = [f32; 4];

/// What a policy sees of the world at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// The robot's `[x, y, vx, vy]`.
    pub robot: BodyState,
    /// The ball's `[x, y, vx, vy]`.
    pub ball: BodyState,
    /// Whether the gripper holds the ball.
    pub holding: bool,
}

impl Sample {
    /// The robot's `[x, y]`.
    pub fn robot_position(&self) -> [f32; 2] {
        [self.robot[0], self.robot[1]]
    }

    /// The ball's `[x, y]`.
    pub fn ball_position(&self) -> [f32; 2] {
        [self.ball[0], self.ball[1]]
    }
}

/// The continuous world: the rapier scene and the grip.
pub struct ContinuousWorld {
    params: WorldParams,
    size: u8,
    physics: PhysicsWorld,
    robot: RigidBodyHandle,
    ball: RigidBodyHandle,
    grip: Option<ImpulseJointHandle>,
}

const ROBOT: Group = Group::GROUP_1;
const BALL: Group = Group::GROUP_2;
const WALL: Group = Group::GROUP_3;

fn groups(member: Group, filter: Group) -> InteractionGroups {
    InteractionGroups::new(member, filter, InteractionTestMode::And)
}

impl ContinuousWorld {
    /// The world of grid state `start`: the robot and the ball at their cells' centres moved
    /// by `offsets` (`[robot dx, robot dy, ball dx, ball dy]`, in cells, each clamped so the
    /// body stays inside its cell), the grip open. `start.holds` is ignored: a world starts
    /// with the grip open.
    pub fn new(params: &WorldParams, start: &GridState, offsets: [f32; 4]) -> ContinuousWorld {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::ZERO;
        physics.integration_parameters.dt = params.dt / params.substeps as f32;
        let side = f32::from(start.size) * params.cell;
        for (x, y, hx, hy) in [
            (side / 2.0, -0.5, side / 2.0 + 1.0, 0.5),
            (side / 2.0, side + 0.5, side / 2.0 + 1.0, 0.5),
            (-0.5, side / 2.0, 0.5, side / 2.0 + 1.0),
            (side + 0.5, side / 2.0, 0.5, side / 2.0 + 1.0),
        ] {
            physics.insert(
                RigidBodyBuilder::fixed().translation(Vector::new(x, y)),
                ColliderBuilder::cuboid(hx, hy).collision_groups(groups(WALL, ROBOT | BALL)),
            );
        }
        let place = |cell: (u8, u8), dx: f32, dy: f32, radius: f32| {
            let slack = (0.5 - radius / params.cell).max(0.0);
            Vector::new(
                (f32::from(cell.0) + 0.5 + dx.clamp(-slack, slack)) * params.cell,
                (f32::from(cell.1) + 0.5 + dy.clamp(-slack, slack)) * params.cell,
            )
        };
        let (robot, _) = physics.insert(
            RigidBodyBuilder::dynamic()
                .translation(place(
                    start.robot,
                    offsets[0],
                    offsets[1],
                    params.robot_radius,
                ))
                .lock_rotations()
                .linear_damping(params.robot_damping)
                .can_sleep(false),
            ColliderBuilder::ball(params.robot_radius).collision_groups(groups(ROBOT, WALL)),
        );
        let (ball, _) = physics.insert(
            RigidBodyBuilder::dynamic()
                .translation(place(
                    start.ball,
                    offsets[2],
                    offsets[3],
                    params.ball_radius,
                ))
                .linear_damping(params.ball_damping)
                .can_sleep(false),
            ColliderBuilder::ball(params.ball_radius)
                .restitution(params.ball_restitution)
                .friction(params.ball_friction)
                .density(0.5)
                .collision_groups(groups(BALL, WALL)),
        );
        ContinuousWorld {
            params: *params,
            size: start.size,
            physics,
            robot,
            ball,
            grip: None,
        }
    }

    /// Runs one env step under `action`: `[vx, vy, grip]`, each in `[-1, 1]` (the caller
    /// checks). The robot is driven at `(vx, vy) * max_speed` (walls stop it); `grip > 0`
    /// closes the gripper, which takes the ball when its centre is within `reach` of the
    /// robot's, and `grip <= 0` opens it, dropping a held ball.
    pub fn step(&mut self, action: [f32; 3]) {
        if action[2] > 0.0 {
            self.close_grip();
        } else if let Some(joint) = self.grip.take() {
            self.physics.impulse_joints.remove(joint, true);
        }
        let velocity = Vector::new(action[0], action[1]) * self.params.max_speed;
        for _ in 0..self.params.substeps {
            self.physics.bodies[self.robot].set_linvel(velocity, true);
            self.physics.step();
        }
    }

    fn close_grip(&mut self) {
        if self.grip.is_some() {
            return;
        }
        let robot = self.physics.bodies[self.robot].translation();
        let ball = self.physics.bodies[self.ball].translation();
        if robot.distance(ball) <= self.params.reach {
            let joint = FixedJointBuilder::new().contacts_enabled(false);
            self.grip = Some(
                self.physics
                    .impulse_joints
                    .insert(self.robot, self.ball, joint, true),
            );
        }
    }

    /// The robot's `[x, y, vx, vy]`.
    pub fn robot(&self) -> BodyState {
        body_state(&self.physics.bodies[self.robot])
    }

    /// The ball's `[x, y, vx, vy]`.
    pub fn ball(&self) -> BodyState {
        body_state(&self.physics.bodies[self.ball])
    }

    /// The robot, the ball and the grip now.
    pub fn sample(&self) -> Sample {
        Sample {
            robot: self.robot(),
            ball: self.ball(),
            holding: self.holding(),
        }
    }

    /// Whether the gripper holds the ball.
    pub fn holding(&self) -> bool {
        self.grip.is_some()
    }

    /// The arena's side in cells.
    pub fn size(&self) -> u8 {
        self.size
    }

    /// The physical parameters.
    pub fn params(&self) -> &WorldParams {
        &self.params
    }
}

fn body_state(body: &RigidBody) -> BodyState {
    let (p, v) = (body.translation(), body.linvel());
    [p.x, p.y, v.x, v.y]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TaskSet;

    fn world(robot: (u8, u8), ball: (u8, u8), size: u8) -> ContinuousWorld {
        let start = GridState {
            robot,
            ball,
            holds: false,
            size,
        };
        ContinuousWorld::new(&TaskSet::standard().world, &start, [0.0; 4])
    }

    #[test]
    fn bodies_start_at_their_cell_centres_and_offsets_stay_in_the_cell() {
        let w = world((1, 2), (3, 0), 4);
        assert_eq!(&w.robot()[..2], &[1.5, 2.5]);
        assert_eq!(&w.ball()[..2], &[3.5, 0.5]);
        let start = GridState {
            robot: (0, 0),
            ball: (0, 0),
            holds: false,
            size: 4,
        };
        let w = ContinuousWorld::new(&TaskSet::standard().world, &start, [-9.0, 0.1, 9.0, 0.0]);
        assert_eq!(
            w.robot()[0],
            0.3,
            "clamped so the robot disc stays in its cell"
        );
        assert!((w.robot()[1] - 0.6).abs() < 1e-6);
        assert_eq!(w.ball()[0], 0.85);
    }

    #[test]
    fn the_robot_moves_at_the_commanded_speed_and_the_wall_stops_it() {
        let mut w = world((0, 0), (3, 3), 4);
        let params = TaskSet::standard().world;
        w.step([1.0, 0.0, -1.0]);
        let r = w.robot();
        assert!((r[2] - params.max_speed).abs() < 1e-3, "{r:?}");
        assert!(
            (r[0] - (0.5 + params.max_speed * params.dt)).abs() < 1e-3,
            "{r:?}"
        );
        for _ in 0..100 {
            w.step([1.0, 0.0, -1.0]);
        }
        let wall = 4.0 - params.robot_radius;
        assert!((w.robot()[0] - wall).abs() < 0.02, "{:?}", w.robot());
        assert_eq!(
            w.ball()[..2],
            [3.5, 3.5],
            "the robot passes over nothing else"
        );
    }

    #[test]
    fn a_grip_takes_a_ball_in_reach_carries_it_and_drops_it() {
        let mut w = world((1, 1), (2, 1), 4);
        w.step([0.0, 0.0, 1.0]);
        assert!(!w.holding(), "the ball is a cell away");
        for _ in 0..6 {
            w.step([1.0, 0.0, 1.0]);
        }
        assert!(!w.holding(), "0.4 from the ball, beyond reach");
        w.step([1.0, 0.0, 1.0]);
        w.step([0.0, 0.0, 1.0]);
        assert!(w.holding(), "taken at 0.3");
        for _ in 0..10 {
            w.step([0.0, 1.0, 1.0]);
        }
        let (r, b) = (w.robot(), w.ball());
        assert!(
            (r[0] - b[0]).abs() < 0.02 && (r[1] - b[1]).abs() < 0.02,
            "{r:?} {b:?}"
        );
        assert!(b[1] > 2.4, "carried down: {b:?}");
        for _ in 0..10 {
            w.step([0.0, 0.0, 1.0]);
        }
        w.step([0.0, 0.0, -1.0]);
        assert!(!w.holding());
        for _ in 0..40 {
            w.step([-1.0, 0.0, -1.0]);
        }
        let b2 = w.ball();
        assert!(
            (b2[0] - b[0]).abs() < 0.05,
            "the dropped ball stays: {b:?} {b2:?}"
        );
        assert!(b2[2].abs() < 1e-3 && b2[3].abs() < 1e-3);
    }

    #[test]
    fn a_thrown_ball_bounces_off_the_wall_and_comes_to_rest() {
        let mut w = world((2, 1), (2, 1), 4);
        w.step([0.0, 0.0, 1.0]);
        for _ in 0..6 {
            w.step([1.0, 0.0, 1.0]);
        }
        w.step([1.0, 0.0, -1.0]);
        let mut rightmost: f32 = 0.0;
        for _ in 0..200 {
            w.step([0.0, 0.0, -1.0]);
            rightmost = rightmost.max(w.ball()[0]);
        }
        let params = TaskSet::standard().world;
        assert!(rightmost <= 4.0 - params.ball_radius + 0.01, "{rightmost}");
        let b = w.ball();
        assert!(b[2].abs() < 0.01, "at rest: {b:?}");
        assert!(
            b[0] < 4.0 - params.ball_radius - 0.01,
            "bounced back: {b:?}"
        );
    }

    #[test]
    fn the_same_start_and_actions_give_bit_identical_states() {
        let run = || {
            let mut w = world((1, 1), (1, 2), 5);
            let mut states = Vec::new();
            for i in 0..120u32 {
                let a = [
                    ((i * 7) % 13) as f32 / 6.5 - 1.0,
                    ((i * 3) % 5) as f32 / 2.5 - 1.0,
                    1.0,
                ];
                w.step(a);
                states.push((w.robot(), w.ball(), w.holding()));
            }
            states
        };
        assert_eq!(run(), run());
    }
}
