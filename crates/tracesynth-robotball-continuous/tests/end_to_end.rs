//! The whole loop in Rust: scripted demonstrations in the continuous world, abstracted into
//! grid traces, a program synthesized from them, and that program driving the physical robot
//! from fresh episodes.

use tracesynth_engine::{run_config, Config, Example, Limits, MatchMode, Problem};
use tracesynth_grammar::Program;
use tracesynth_robotball::{GridDomain, GridState};
use tracesynth_robotball_continuous::abstraction::{trace, Point, DEFAULT_MARGIN};
use tracesynth_robotball_continuous::controller::{Drive, Driver};
use tracesynth_robotball_continuous::env::ContinuousEnv;
use tracesynth_robotball_continuous::TaskSet;

/// Runs `program` as the policy of an episode; the trajectory's samples and whether the
/// episode succeeded.
fn episode(env: &mut ContinuousEnv, program: &Program, seed: u64) -> (Vec<Point>, bool) {
    let domain = GridDomain::new();
    env.reset(seed);
    let size = env.instance().start.size;
    let start = env.world().sample();
    let mut driver = Driver::new(&domain, program, env.params(), &start, size);
    let mut samples = vec![(start.robot_position(), start.ball_position(), start.holding)];
    loop {
        let now = env.world().sample();
        let action = match driver.act(&now) {
            Drive::Act(a) => a,
            Drive::Finished => [0.0, 0.0, -1.0],
            Drive::Failed(_) => return (samples, false),
        };
        let step = env.step(action);
        let s = env.world().sample();
        samples.push((s.robot_position(), s.ball_position(), s.holding));
        if step.terminated || step.truncated {
            return (samples, step.terminated);
        }
    }
}

#[test]
fn scripted_demos_give_programs_that_succeed_on_fresh_continuous_episodes() {
    let tasks = TaskSet::standard();
    let domain = GridDomain::new();
    for name in tasks.names() {
        let task = tasks.get(name).unwrap();
        let mut env = ContinuousEnv::new(task.clone(), tasks.world);
        let examples: Vec<Example<GridState>> = (0..10)
            .map(|seed| {
                let (samples, ok) = episode(&mut env, &task.program, seed);
                assert!(ok, "{name}: the scripted demo {seed} succeeds");
                let t = trace(
                    env.instance().start.size,
                    tasks.world.cell,
                    DEFAULT_MARGIN,
                    &samples,
                );
                Example {
                    input: t[0],
                    output: *t.last().unwrap(),
                    trace: t,
                }
            })
            .collect();
        // The 21-node tasks (`to-corner`, `fetch-right`) need depth 9 and 21 nodes; trace
        // signatures keep that search within the budget.
        let limits = Limits {
            budget: 1_000_000,
            max_depth: 9,
            max_size: 21,
            ..Limits::default()
        };
        let config = Config::named("probe+traces+depth+keep+signatures").unwrap();
        let problem = Problem::new(examples, MatchMode::Exact);
        let found = run_config(&domain, &problem, &config, None, &limits)
            .unwrap()
            .program
            .unwrap_or_else(|| panic!("{name}: no program"));
        let wins = (1000..1100)
            .filter(|&seed| episode(&mut env, &found, seed).1)
            .count();
        assert!(
            wins >= 95,
            "{name}: {} succeeds on {wins} of 100",
            domain.print(&found)
        );
    }
}
