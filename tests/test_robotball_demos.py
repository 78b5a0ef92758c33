"""Programs from continuous demonstrations in RobotBall-v0: abstraction, synthesis,
programs driving the physical robot, SB3 demonstrators, the CLI."""

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
import tracesynth
from hypothesis import given, settings
from hypothesis import strategies as st
from tracesynth import _core
from tracesynth import robotball_demos as rb

TASKS = tracesynth.robotball.tasks()


@pytest.fixture(scope="module")
def scripted():
    return {task: rb.collect_robotball_demos(10, task, "scripted", seed=0) for task in TASKS}


def test_the_shipped_tasks_are_the_ones_we_test():
    assert TASKS == ["carry-right", "carry-up", "fetch-right", "to-corner"]


# The 21-node tasks need depth 9 and 21 nodes, searched with trace signatures.
SEARCH = {
    "fetch-right": {"config": "signatures", "max_depth": 9, "max_size": 21},
    "to-corner": {"config": "signatures", "max_depth": 9, "max_size": 21},
}


@pytest.mark.parametrize("task", TASKS)
def test_scripted_demos_give_a_program_that_succeeds_on_95_of_100_fresh_episodes(scripted, task):
    demos = scripted[task]
    assert all(d.success for d in demos)
    program, stats = rb.synthesize_robotball(demos, **SEARCH.get(task, {}))
    assert program is not None, stats
    rows = rb.evaluate_robotball_transfer(program, task, 100, seed=5_000, demonstrator="scripted")
    program_row, scripted_row = rows
    assert program_row.episodes == 100
    assert program_row.success_rate >= 0.95, program
    assert scripted_row.success_rate >= 0.95


def test_a_wrong_program_fails_on_fresh_episodes():
    rows = rb.evaluate_robotball_transfer("(grab; moveRight; drop)", "carry-right", 40, seed=7)
    assert rows[0].success_rate < 0.5


def test_a_scripted_demo_abstracts_into_the_reference_trace(scripted):
    demo = scripted["carry-up"][0]
    trace = demo.trace()
    start = trace[0]
    reference, finished = _core.grid_execute(rb.task_program("carry-up"), start)
    assert finished
    assert trace == reference
    assert [s["holds"] for s in trace] == [False, True] + [True] * (len(trace) - 3) + [False]


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), amplitude=st.floats(0.0, 0.15))
def test_noisy_observations_give_the_clean_trace(scripted, seed, amplitude):
    demo = scripted["carry-right"][1]
    rng = np.random.default_rng(seed)
    noisy = np.array(demo.observations, dtype=np.float32)
    noisy[:, [0, 1, 4, 5]] += rng.uniform(-amplitude, amplitude, (len(noisy), 4)).astype(np.float32)
    assert rb.RobotBallDemo(list(noisy)).trace() == demo.trace()


def test_noise_beyond_the_margin_would_make_spurious_states(scripted):
    demo = scripted["carry-right"][1]
    obs = np.array(demo.observations, dtype=np.float32)
    obs[:, 1] += np.where(np.arange(len(obs)) % 2 == 0, 0.49, -0.49).astype(np.float32)
    assert len(rb.RobotBallDemo(list(obs)).trace(margin=0.0)) > len(demo.trace())


def test_the_policy_batches_restarts_and_is_made_by_program_policy():
    program = rb.task_program("carry-right")
    policy = tracesynth.ProgramPolicy(program, env="RobotBall-v0")
    assert isinstance(policy, rb.RobotBallProgramPolicy)
    assert isinstance(tracesynth.ProgramPolicy("move", env=None), tracesynth.ProgramPolicy)
    env = gym.make("RobotBall-v0", task="carry-right")
    obs = np.stack([env.reset(seed=s)[0] for s in (1, 2)])
    batched, _ = policy.predict(obs)
    singles = [rb.RobotBallProgramPolicy(program).predict(o)[0] for o in obs]
    np.testing.assert_array_equal(batched, np.stack(singles))
    assert batched.shape == (2, 3) and batched.dtype == np.float32
    assert policy.status == ["running", "running"]
    policy.predict(obs, episode_start=[True, False])
    assert policy.status == ["running", "running"]


def test_sb3_evaluate_policy_runs_a_program_policy():
    from stable_baselines3.common.evaluation import evaluate_policy

    env = gym.make("RobotBall-v0", task="carry-up")
    policy = rb.RobotBallProgramPolicy(rb.task_program("carry-up"))
    rewards, _ = evaluate_policy(policy, env, n_eval_episodes=5, return_episode_rewards=True)
    assert min(rewards) > 5.0, rewards


def test_bad_input_is_a_clear_error():
    with pytest.raises(ValueError, match="not a grid program"):
        _core.RobotBallDriver("(grab; moveSideways)")
    with pytest.raises(ValueError, match="12 finite floats"):
        _core.RobotBallDriver("grab").act(np.zeros(5, dtype=np.float32))
    with pytest.raises(ValueError, match="off its grid"):
        _core.grid_synthesize([[{"robot": (5, 0), "ball": (0, 0), "size": 4}]])
    with pytest.raises(ValueError, match="at least one trace"):
        _core.grid_synthesize([])
    with pytest.raises(ValueError, match="needs a prior"):
        _core.grid_synthesize([[{"robot": (0, 0), "ball": (0, 0), "size": 4}]], config="hysynth")
    with pytest.raises(ValueError, match="none succeeded"):
        rb.synthesize_robotball([rb.RobotBallDemo([np.zeros(12, np.float32)])])
    with pytest.raises(ValueError, match="unknown task"):
        rb.task_program("juggle")


def test_an_sb3_agent_demonstrates_and_its_program_transfers_beside_it():
    agent = rb.train_robotball_agent("ppo", "carry-right", timesteps=100_000, seed=0)
    demos = rb.collect_robotball_demos(20, "carry-right", agent, seed=0)
    assert any(d.success for d in demos), "the trained agent succeeds on some demos"
    program, stats = rb.synthesize_robotball(demos, match="output")
    assert program is not None, stats
    rows = rb.evaluate_robotball_transfer(
        program, "carry-right", 50, seed=9_000, demonstrator=agent
    )
    assert rows[0].success_rate >= 0.95, program
    assert [r.policy for r in rows] == ["program", "demonstrator"]
    assert rows[1].episodes == 50 and 0.0 <= rows[1].success_rate <= 1.0


def test_the_cli_runs_the_loop_on_robotball():
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "tracesynth.cli",
            "demo",
            "--env",
            "RobotBall-v0",
            "--episodes",
            "20",
        ],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert "5 demos, 5 succeeded" in out
    assert "program: " in out and "WHILE(notAtRight" in out
    assert "| synthesized program | 20 fresh | 1.00 |" in out
