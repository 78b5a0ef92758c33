//! Karel for reinforcement learning: tasks as environments, and a program run as a policy.
//!
//! This part serves the other side of the thesis' question: a synthesized program is a
//! policy, and an RL agent is scored on the same tasks. An agent sees the world as an
//! observation tensor ([`obs`]) or an image ([`render`]); `crate::task` reads tasks from
//! data and `crate::env` steps them, one primitive action per step. [`cursor`] runs a program
//! one primitive at a time between steps, so a program and an agent act through the same
//! interface. The LEAPS / KAREL-HARD tasks of prog_policies are rebuilt bit for bit: their
//! worlds ([`leaps_world`]) drawn with numpy's legacy generator ([`random_state`]), their
//! rewards ([`leaps_reward`]) and the paper's scoring of a program on them ([`leaps_eval`]).
//!
//! This part uses the language ([`crate::language`]). Its one edge to the benchmark
//! ([`crate::benchmark`]) points from here to there: `crate::task` turns a benchmark problem
//! into a task, so an agent can be scored on the problems synthesis is; the benchmark uses
//! nothing of this part.

pub(crate) mod cursor;
pub(crate) mod leaps_eval;
pub(crate) mod leaps_reward;
pub(crate) mod leaps_world;
pub(crate) mod obs;
pub(crate) mod random_state;
pub(crate) mod render;
