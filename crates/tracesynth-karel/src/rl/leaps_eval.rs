//! A program scored on a LEAPS task as the paper scores it (prog_policies'
//! `BaseTask.evaluate_program`, `prog_policies/base/task.py`): the program runs once on the
//! instance, the task's reward is computed after each primitive action, and the episode ends
//! at the task's termination or when the program stops (its end, a crash, the budget or the
//! WHILE guard of the semantics), with no penalty for the stop. The paper's score is the mean
//! return over instances 0..16 ([`leaps_mean`]).

use crate::language::code::Op;
use crate::language::error::KarelError;
use crate::language::interp::{NoTrace, Outcome};
use crate::language::semantics::Semantics;
use crate::rl::cursor::ProgramCursor;
use crate::rl::leaps_reward::LeapsReward;
use crate::rl::leaps_world::LeapsTask;
use rayon::prelude::*;

/// Most seeds one [`leaps_mean`] call scores, 65,536: each is a whole episode.
pub const MAX_LEAPS_SEEDS: usize = 1 << 16;

/// One scored episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeapsEpisode {
    /// The sum of the step rewards.
    pub ret: f64,
    /// Primitive actions performed.
    pub actions: u64,
    /// Whether the task ended the episode (success or failure), rather than the program.
    pub terminated: bool,
}

/// A LEAPS task at a size under a semantics: what [`leaps_evaluate`] runs.
#[derive(Clone, Debug)]
pub struct LeapsSetup {
    /// The task class.
    pub task: LeapsTask,
    /// `(H, W)`, border included.
    pub size: (usize, usize),
    /// The semantics programs run under.
    pub semantics: Semantics,
}

/// Runs `code` once on instance `seed` of the setup's task and scores it. Errors when the
/// size is out of the task's range or the semantics is not one a [`ProgramCursor`] runs.
/// Every episode ends: the cursor ends at the semantics' budget, and the task's own state
/// changes only with actions.
pub fn leaps_evaluate(
    setup: &LeapsSetup,
    code: &[Op],
    seed: u32,
) -> Result<LeapsEpisode, KarelError> {
    let (mut world, rng) = setup.task.generate(setup.size, seed)?;
    let mut reward = LeapsReward::new(setup.task, &world, rng)?;
    let mut cursor = ProgramCursor::new(code.to_vec(), &setup.semantics)?;
    let mut episode = LeapsEpisode {
        ret: 0.0,
        actions: 0,
        terminated: false,
    };
    while let Some(action) = cursor.next_action(&world) {
        let outcome = cursor.perform(action, &mut world, &mut NoTrace);
        episode.actions += 1;
        let (terminated, r) = reward.reward(&mut world);
        episode.ret += r;
        if terminated {
            episode.terminated = true;
            break;
        }
        if matches!(outcome, Outcome::Crashed(_)) {
            break;
        }
    }
    Ok(episode)
}

/// The mean return of `code` over `seeds` (the paper's score for seeds 0..16), with each
/// episode; episodes run in parallel and the result does not depend on the thread count
/// (each episode is independent and the mean is summed in seed order). Errors for an empty
/// list or more than [`MAX_LEAPS_SEEDS`] seeds, or as [`leaps_evaluate`].
pub fn leaps_mean(
    setup: &LeapsSetup,
    code: &[Op],
    seeds: &[u32],
) -> Result<(f64, Vec<LeapsEpisode>), KarelError> {
    if seeds.is_empty() || seeds.len() > MAX_LEAPS_SEEDS {
        return Err(KarelError::invalid(format!(
            "seeds has {} entries; it must have 1 to {MAX_LEAPS_SEEDS} (MAX_LEAPS_SEEDS)",
            seeds.len()
        )));
    }
    let episodes = seeds
        .par_iter()
        .map(|&s| leaps_evaluate(setup, code, s))
        .collect::<Result<Vec<_>, _>>()?;
    let mean = episodes.iter().map(|e| e.ret).sum::<f64>() / episodes.len() as f64;
    Ok((mean, episodes))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{parse, KarelGrammar, TaskSet};

    fn setup(name: &str) -> (LeapsSetup, Vec<Op>) {
        let set = TaskSet::standard();
        let task = set.get(name).unwrap();
        let (rows, cols) = task.max_size();
        let setup = LeapsSetup {
            task: task.leaps.unwrap(),
            size: (rows + 2, cols + 2),
            semantics: task.semantics.clone(),
        };
        (setup, task.code.clone())
    }

    #[test]
    fn the_reference_stair_climber_scores_one_on_the_paper_instances() {
        // leaps-tasks.md §3 StairClimber: 1.0 on instances 0..16, dense and sparse.
        let seeds: Vec<u32> = (0..16).collect();
        for name in ["StairClimber", "StairClimberSparse"] {
            let (setup, code) = setup(name);
            let (mean, episodes) = leaps_mean(&setup, &code, &seeds).unwrap();
            assert!((mean - 1.0).abs() < 1e-12, "{name}: {mean}");
            assert!(
                episodes.iter().all(|e| e.terminated),
                "{name} reaches every goal"
            );
        }
    }

    #[test]
    fn a_move_on_the_call_past_the_budget_only_turns_around() {
        // 10,000 turns use the budget up, so the move is call 10,001: prog_policies sets the
        // crash flag first and turns Karel around, so OneStroke pays nothing for it. With
        // 8,000 turns the move is within the budget and enters a new cell (1/36) wherever
        // the front is clear.
        let (setup, _) = setup("OneStroke");
        let g = KarelGrammar::by_name("karel").unwrap();
        let turns = |inner: u32| {
            let src = format!(
                "DEF run m( REPEAT R=10 r( REPEAT R=10 r( REPEAT R=10 r( REPEAT R={inner} r( \
                 turnLeft turnRight r) r) r) r) move m)"
            );
            parse(&src, &g).unwrap().compile()
        };
        let seeds: Vec<u32> = (0..16).collect();
        let (_, past) = leaps_mean(&setup, &turns(5), &seeds).unwrap();
        assert!(
            past.iter().all(|e| e.ret == 0.0 && e.actions == 10_001),
            "{past:?}"
        );
        let (_, within) = leaps_mean(&setup, &turns(4), &seeds).unwrap();
        let entered = within.iter().filter(|e| e.ret == 1.0 / 36.0).count();
        assert!(entered > 0, "some instance's front is clear: {within:?}");
    }

    #[test]
    fn the_top_off_walk_tops_every_cell_off() {
        // Walking the bottom row east and putting a marker on each marked cell tops every
        // original cell off: return 1 (m shares of 1/m), ended by completion.
        let (setup, code) = setup("TopOff");
        let seeds: Vec<u32> = (0..16).collect();
        let (mean, episodes) = leaps_mean(&setup, &code, &seeds).unwrap();
        assert!((mean - 1.0).abs() < 1e-12, "{mean}");
        assert!(episodes.iter().all(|e| e.terminated));
    }

    #[test]
    fn a_program_that_stops_early_is_not_penalised() {
        // One turn on StairClimber pays nothing and ends with the program, not the task.
        let (setup, _) = setup("StairClimber");
        let g = KarelGrammar::by_name("karel").unwrap();
        let code = parse("DEF run m( turnLeft m)", &g).unwrap().compile();
        let e = leaps_evaluate(&setup, &code, 3).unwrap();
        assert_eq!(
            e,
            LeapsEpisode {
                ret: 0.0,
                actions: 1,
                terminated: false
            }
        );
    }

    #[test]
    fn scores_do_not_depend_on_the_thread_count() {
        let (setup, code) = setup("Harvester");
        let seeds: Vec<u32> = (0..64).collect();
        let run = |threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| leaps_mean(&setup, &code, &seeds).unwrap())
        };
        assert_eq!(run(1), run(3));
        assert!(leaps_mean(&setup, &code, &[]).is_err());
    }
}
