//! The Karel world of tracesynth.
//!
//! The crate is three parts, each a folder of `src/` whose module doc says what it is: the
//! language the thesis synthesizes in (`language`), the benchmark its synthesis is measured on
//! (`benchmark`) and the environments that run Karel for reinforcement learning (`rl`). The
//! language uses neither of the others; the benchmark uses the language; the RL part uses the
//! language and reads a benchmark problem as a task. Every public item is re-exported here,
//! at the crate root.
//!
//! **The language**
//! - [`World`]: walls, markers, hero and bag; the ASCII format ([`World::to_ascii`],
//!   [`World::from_ascii`]), JSON through serde, seeded random worlds ([`World::random`]) and
//!   the observation tensor ([`World::observation`], drawn by the RL part).
//! - [`Semantics`]: what failures, the bag and loop limits do, with one named preset per
//!   implementation in the field.
//! - [`KarelGrammar`]: the thesis' grammar and the standard Karel grammar, as generic
//!   [`tracesynth_grammar::Grammar`]s the synthesis engine can enumerate.
//! - [`parse`] and printing (`Display`, [`KarelProgram::to_tokens`]) for the thesis syntax
//!   and the token syntax of the `karel` packages.
//! - [`execute`] and [`run_in_place`]: the interpreter over flat code ([`Op`]), with the
//!   thesis' traces.
//! - [`KarelDomain`]: Karel as a domain of the synthesis engine, compiling candidates part by
//!   part ([`KarelGrammar::compose`]).
//!
//! **Reinforcement learning**
//! - [`render_rgb`]: the world drawn as an RGB image (a Gymnasium env's `rgb_array`), marker
//!   counts in digits and the bag's count under a finite bag, also into a caller's buffer
//!   ([`render_rgb_into`]) of [`frame_size`].
//! - [`TaskSet`], [`KarelEnv`] and [`KarelVecEnv`]: tasks as data (`envs/karel/tasks.json`)
//!   and the environment's core, single and batched; [`ProgramCursor`] runs a program as a
//!   policy, one primitive per step.
//! - [`LeapsTask`], [`LeapsReward`] and [`RandomState`]: prog_policies' LEAPS / KAREL-HARD
//!   tasks (a task layout of [`TaskSet::standard`]), their rewards and numpy's legacy
//!   `RandomState` their instances are drawn with; [`leaps_mean`]: a program scored on them
//!   as the paper scores it.
//!
//! **The benchmark**
//! - [`Dataset`] and [`generate`]: benchmark sets in a versioned JSON format and the thesis'
//!   generator; [`run_bench`]: configurations over a dataset, resumable.
//!
//! ```
//! use tracesynth_karel::{execute, parse, KarelGrammar, Semantics, World};
//! let grammar = KarelGrammar::by_name("thesis").unwrap();
//! let program = parse("(pickMarker; move; putMarker)", &grammar).unwrap();
//! let world = World::from_ascii("#####\n#>..#\n#####\nmarkers: (0,0)=1\n").unwrap();
//! let run = execute(&program, &world, &Semantics::thesis(), true);
//! assert_eq!(run.trace.len(), 4);
//! assert_eq!(run.final_world.to_ascii(), "#####\n#.>.#\n#####\nbag: 0\nmarkers: (0,1)=1\n");
//! ```

#![deny(missing_docs)]

mod benchmark;
mod language;
mod rl;

pub use benchmark::answer::{count_answers, read_answer, AnswerCounts, Reading, PRIOR_MAX_DEPTH};
pub use benchmark::bench::{read_rows, run_bench, BenchRow, Progress};
pub use benchmark::dataset::{
    write_atomically, BenchmarkProblem, Dataset, HeldOut, Source, DATASET_FORMAT, DATASET_VERSION,
    SHIPPED,
};
pub use benchmark::generate::{
    generate, generate_with_progress, pick_then_drop, Generator, MAX_GENERATED_SIZE,
    MAX_GENERATION_CELLS, MAX_MARKERS, MAX_PER_DEPTH, MAX_WORLDS,
};
pub use benchmark::prior::{LlmSamples, Prior, PriorSource, StandInPrior};
pub use benchmark::random::{random_program, MAX_RANDOM_DEPTH};
pub use language::ast::{Action, Block, Cond, KarelProgram, Stmt, Test};
pub use language::code::Op;
pub use language::compose::Part;
pub use language::domain::KarelDomain;
pub use language::error::{KarelError, ParseError, Position};
pub use language::grammar::{GrammarStyle, KarelGrammar};
pub use language::interp::{
    execute, execute_code, execute_traced, run_in_place, snapshot_bytes, Crash, Execution, NoTrace,
    Observer, Outcome, Recorder, RunStats, MAX_TRACE_BYTES,
};
pub use language::semantics::{
    BagRule, BlockedMove, Budget, Counting, FailureRule, Semantics, WhileCap,
};
pub use language::syntax::{parse, MAX_NESTING, MAX_STATEMENTS};
pub use language::world::{Direction, RandomWorld, World, MAX_SIDE};
pub use rl::cursor::ProgramCursor;
pub use rl::env::{action, KarelEnv, Step};
pub use rl::leaps_eval::{leaps_evaluate, leaps_mean, LeapsEpisode, LeapsSetup, MAX_LEAPS_SEEDS};
pub use rl::leaps_reward::LeapsReward;
pub use rl::leaps_world::{LeapsKind, LeapsTask, LEAPS_TASK_NAMES};
pub use rl::obs::channels;
pub use rl::random_state::RandomState;
pub use rl::render::{
    frame_size, render_rgb, render_rgb_into, CELL_PIXELS, MAX_CELL_PIXELS, MAX_FRAME_BYTES,
};
pub use rl::task::{
    Instance, Layout, ReadyTask, Reward, Task, TaskSet, TASKS_FORMAT, TASKS_VERSION,
};
pub use rl::vec_env::{vec_action, KarelVecEnv, IDLE_ACTION, MAX_ENVS, MAX_VEC_OBSERVATION_BYTES};
