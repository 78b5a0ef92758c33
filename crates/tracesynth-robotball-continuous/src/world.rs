//! The continuous world's parameters, the `world` section of a robot-and-ball task file
//! (`envs/robotball/tasks.json`), and the task file read with them ([`TaskSet`]): the grid
//! crate reads the tasks and leaves the section to this crate, whose physics it describes.
//!
//! ```
//! use tracesynth_robotball_continuous::TaskSet;
//! let tasks = TaskSet::standard();
//! assert!(2.0 * tasks.world.robot_radius < tasks.world.cell);
//! ```

use serde::{Deserialize, Serialize};
use tracesynth_robotball::task::{Tasks, World};
use tracesynth_robotball::RobotBallError;

/// The task file with its world read as [`WorldParams`] and checked.
pub type TaskSet = Tasks<WorldParams>;

/// The continuous world's physical parameters (lengths in metres, one cell is `cell`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldParams {
    /// A cell's side.
    pub cell: f32,
    /// The robot disc's radius.
    pub robot_radius: f32,
    /// The ball's radius.
    pub ball_radius: f32,
    /// The speed an action of 1 commands, per axis.
    pub max_speed: f32,
    /// The largest centre distance at which a grip takes the ball.
    pub reach: f32,
    /// The ball's linear damping (rolling resistance).
    pub ball_damping: f32,
    /// The robot's linear damping.
    pub robot_damping: f32,
    /// The ball's restitution against walls.
    pub ball_restitution: f32,
    /// The ball's friction against walls.
    pub ball_friction: f32,
    /// One env step's duration.
    pub dt: f32,
    /// Physics substeps per env step.
    pub substeps: u32,
}

impl World for WorldParams {
    /// Checks that every length, speed and time is positive and finite, the bodies fit in a
    /// cell, and restitution and friction are non-negative.
    fn check(&self) -> Result<(), RobotBallError> {
        let positive = [
            ("cell", self.cell),
            ("robot_radius", self.robot_radius),
            ("ball_radius", self.ball_radius),
            ("max_speed", self.max_speed),
            ("reach", self.reach),
            ("dt", self.dt),
        ];
        let non_negative = [
            ("ball_damping", self.ball_damping),
            ("robot_damping", self.robot_damping),
            ("ball_restitution", self.ball_restitution),
            ("ball_friction", self.ball_friction),
        ];
        let bad = |field: &str, v: f32| {
            RobotBallError::invalid(format!("world, {field}: {v} is out of range"))
        };
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(field, v));
            }
        }
        for (field, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(field, v));
            }
        }
        if 2.0 * self.robot_radius.max(self.ball_radius) >= self.cell {
            return Err(bad("robot_radius", self.robot_radius));
        }
        if self.substeps == 0 || self.substeps > 64 {
            return Err(RobotBallError::invalid(format!(
                "world, substeps: need 1 to 64, got {}",
                self.substeps
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STANDARD: &str = include_str!("../../../envs/robotball/tasks.json");

    fn edit(f: impl FnOnce(&mut serde_json::Value)) -> Result<TaskSet, RobotBallError> {
        let mut v: serde_json::Value = serde_json::from_str(STANDARD).unwrap();
        f(&mut v);
        TaskSet::from_json(&v.to_string())
    }

    #[test]
    fn bad_fields_are_refused_with_their_names() {
        type Edit = fn(&mut serde_json::Value);
        let cases: [(&str, Edit); 6] = [
            ("size", |v| {
                v["tasks"]["carry-right"]["size"] = serde_json::json!([5, 4])
            }),
            ("robot", |v| {
                v["tasks"]["carry-right"]["robot"]["x"] = "robot".into()
            }),
            ("goal", |v| {
                v["tasks"]["carry-right"]["goal"]["y"] = 9.into()
            }),
            ("max_steps", |v| {
                v["tasks"]["carry-right"]["max_steps"]["grid"] = 0.into()
            }),
            ("world, dt", |v| v["world"]["dt"] = (-1.0).into()),
            ("default task", |v| v["default"] = "nope".into()),
        ];
        for (field, f) in cases {
            let e = edit(f).unwrap_err();
            assert!(e.0.contains(field), "{field}: {e}");
        }
        assert!(edit(|v| v["tasks"]["carry-right"]["ball"] = "held".into()).is_err());
        assert!(edit(|v| v["world"]["robot_radius"] = 0.6.into()).is_err());
        let solved = edit(|v| v["tasks"]["carry-up"]["goal"]["y"] = "robot".into()).unwrap_err();
        assert!(solved.0.contains("starts solved"), "{solved}");
    }
}
