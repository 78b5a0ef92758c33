//! What every tracesynth domain shares for experiments and environments, so that a domain
//! crate holds only its own language, codec and semantics, and the synthesis engine only the
//! search.
//!
//! A domain (Karel, the robot-and-ball grid) plugs into four pieces, each through one trait
//! that says only what is the domain's own:
//!
//! - **The experiment runner** ([`run_bench`] over [`BenchProblem`]s): configurations of the
//!   engine over a benchmark into a JSONL results file, one [`BenchRow`] per (problem,
//!   configuration, limits, prior), appended as each finishes, so a killed run resumes
//!   without repeating or duplicating a row; HYSYNTH's [`Prior`] from LLM samples
//!   ([`LlmSamples`], each answer read by the domain's [`ReadsAnswers`]) or the
//!   [`StandInPrior`] (random edits of the reference, not an LLM), recorded in every row.
//! - **Dataset files** ([`DatasetFile`] over a [`ProblemCodec`]): one versioned JSON format
//!   whose top-level `domain` names the domain, checked on read with errors naming the
//!   problem and field, saved atomically ([`write_atomically`]), shipped sets embedded once
//!   ([`Shipped`]).
//! - **Demonstrated problems** ([`Demonstrated`] and its set [`DemoSet`] over a
//!   [`DemoDomain`]): the benchmark problem the thesis draws, a reference program's
//!   demonstrations and held-out worlds, with its checks on reading, its transfer and its
//!   [`BenchProblem`] impl written once for every domain that has reference programs.
//! - **Task files** ([`TaskFile`] over a [`TaskCodec`]): an env's named tasks, the format and
//!   version checked, every task made ready or refused by name.
//! - **The vector env** ([`VecEnv`] over an [`EnvCore`]): `n` envs stepped together as
//!   Gymnasium's vector envs step them, each with its own episode seed stream
//!   ([`SeedStream`], numpy's, so a batch plays `SyncVectorEnv`'s episodes), autoreset on the
//!   next step or the same one, buffers checked before anything moves, no allocation per
//!   step, and rayon past a batch size.
//!
//! Beside them, the [`canvas`] every domain's renderer draws its `rgb_array` frames on, each
//! renderer a [`canvas::Drawing`] (its frame's size and pixels; both entry points provided).
//!
//! A domain's env core is a handful of methods; the batch comes free:
//!
//! ```
//! use tracesynth_harness::{EnvCore, Step, VecEnv};
//!
//! /// A walk on a line that ends at `goal` or after 8 steps.
//! #[derive(Clone, Debug)]
//! struct Walk { at: i64, goal: i64, steps: u32 }
//!
//! impl EnvCore for Walk {
//!     type Obs = i64;
//!     type RawAction = i64;
//!     type Action = i64;
//!     type Reward = f64;
//!     type Error = String;
//!     const PARALLEL_FROM: usize = 1024;
//!
//!     fn parse_action(raw: &[i64]) -> Result<i64, String> {
//!         [-1, 1].contains(&raw[0]).then_some(raw[0]).ok_or(format!("action {} is not -1 or 1", raw[0]))
//!     }
//!     fn invalid(message: String) -> String { message }
//!     fn observation_len(&self) -> usize { 2 }
//!     fn begin(&mut self, seed: u64) { (self.at, self.goal, self.steps) = (0, 1 + (seed % 3) as i64, 0) }
//!     fn observe(&self, out: &mut [i64]) { out.copy_from_slice(&[self.at, self.goal]) }
//!     fn act(&mut self, action: i64, obs: &mut [i64]) -> Step {
//!         self.at += action;
//!         self.steps += 1;
//!         self.observe(obs);
//!         let terminated = self.at == self.goal;
//!         Step { reward: if terminated { 1.0 } else { -0.1 }, terminated, truncated: !terminated && self.steps >= 8 }
//!     }
//! }
//!
//! let mut envs = VecEnv::from_envs(vec![Walk { at: 0, goal: 1, steps: 0 }; 3]);
//! let mut obs = vec![0; 3 * envs.observation_size()];
//! envs.reset(&[Some(0), Some(1), Some(2)], &mut obs).unwrap();
//! let (mut rewards, mut terminated, mut truncated) = ([0.0; 3], [false; 3], [false; 3]);
//! let mut returns = [0.0; 3];
//! for _ in 0..3 {
//!     envs.step(&[1, 1, 1], &mut obs, &mut rewards, &mut terminated, &mut truncated).unwrap();
//!     (0..3).for_each(|i| returns[i] += rewards[i]);
//! }
//! // Walking right reaches every goal (1, 2 or 3 cells away) within 3 steps; an env that
//! // got there is reset by its next step, with reward 0.
//! assert!(returns.iter().all(|&r| r > 0.7));
//! let e = envs.step(&[1, 0, 1], &mut obs, &mut rewards, &mut terminated, &mut truncated);
//! assert_eq!(e.unwrap_err(), "action 0 is not -1 or 1");
//! ```

#![deny(missing_docs)]

pub mod answers;
pub mod canvas;
pub mod dataset_file;
pub mod demonstrated;
mod episode_seeds;
mod error;
mod files;
pub mod fixtures;
mod generation;
mod hashing;
mod held_out;
pub mod llm_samples;
pub mod merge;
pub mod prior;
pub mod prior_choice;
pub mod results_file;
pub mod row;
pub mod runner;
pub mod selection;
pub mod stand_in;
pub mod task_file;
pub mod vec_env;

pub use answers::{
    count_answers, count_readings, AnswerCounts, Reading, ReadsAnswers, PRIOR_MAX_DEPTH,
};
pub use dataset_file::{At, DatasetFile, ExampleText, HeldOutText, ProblemCodec, Shipped, Source};
pub use demonstrated::{
    DemoAnswers, DemoCodec, DemoDomain, DemoFormat, DemoSet, DemoText, Demonstrated,
};
pub use episode_seeds::{initial_streams, reseed, SeedStream};
pub use error::BenchError;
pub use files::write_atomically;
pub use generation::{enough_programs, GenerationProgress, Tally};
pub use hashing::fnv;
pub use held_out::{transfer, HeldOut};
pub use llm_samples::LlmSamples;
pub use merge::{merge, Merged};
pub use prior::{BenchPrior, PriorSource};
pub use prior_choice::Prior;
pub use results_file::{read_rows, ResultsFile};
pub use row::{unit_key, BenchRow};
pub use runner::{
    pending, run_bench, run_selected, run_unit, solve_in, BenchProblem, Progress, Solved,
    UnitPrior, Units,
};
pub use selection::{Selection, Shard};
pub use stand_in::{StandInPrior, STAND_IN_MAX_DEPTH};
pub use task_file::{NothingShared, TaskCodec, TaskFile, TaskTable};
pub use vec_env::{check_num_envs, EnvCore, Step, VecEnv};
