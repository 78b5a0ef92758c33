//! The robot-and-ball task of the thesis (Example 1, Figure 2.3) in a continuous world: the
//! robot is a disc under velocity control and the ball a damped disc on rapier2d physics,
//! in a walled arena of the grid's cells. The grid domain ([`tracesynth_robotball`]) is the
//! symbolic abstraction of this world; this crate connects the two both ways:
//!
//! - [`physics`]: the world, built from a grid state ([`physics::ContinuousWorld`]);
//! - [`env`](mod@env): the `RobotBall-v0` env core and its vector ([`ContinuousEnv`],
//!   [`ContinuousVecEnv`]), episodes drawn from the grid tasks' instances;
//! - [`abstraction`]: continuous trajectories to grid traces, which the synthesizer learns
//!   programs from (demonstrations in the world, synthesis on the grid);
//! - [`controller`]: a grid program run in the world, each primitive a closed-loop
//!   controller (the learned program as a policy);
//! - [`render`]: frames of the world;
//! - [`world`]: the world's parameters, the task file's `world` section ([`TaskSet`]).
//!
//! The grid crate builds without rapier2d: everything physical lives here.
//!
//! A grid program, synthesized or written, fetches the ball in the continuous world:
//! ```
//! use tracesynth_robotball::GridDomain;
//! use tracesynth_robotball_continuous::controller::{Drive, Driver};
//! use tracesynth_robotball_continuous::{ContinuousEnv, TaskSet};
//! let tasks = TaskSet::standard();
//! let mut env = ContinuousEnv::new(tasks.get("fetch-right").unwrap().clone(), tasks.world);
//! env.reset(3);
//! let domain = GridDomain::new();
//! let program = env.task().program.clone();
//! let size = env.instance().start.size;
//! let mut driver = Driver::new(&domain, &program, env.params(), &env.world().sample(), size);
//! let mut ended = false;
//! while let Drive::Act(action) = driver.act(&env.world().sample()) {
//!     let step = env.step(action);
//!     if step.terminated || step.truncated {
//!         ended = step.terminated;
//!         break;
//!     }
//! }
//! assert!(ended, "the ball lies on the goal");
//! ```

#![deny(missing_docs)]

pub mod abstraction;
pub mod controller;
pub mod env;
pub mod physics;
pub mod render;
pub mod world;

pub use env::{ContinuousEnv, ContinuousVecEnv};
pub use world::{TaskSet, WorldParams};
