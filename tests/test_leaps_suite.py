"""The task suite's measurement (``tracesynth leaps run`` / ``report``): scores, resuming,
the report, and the results page's table as the report of the committed results."""

import json
from pathlib import Path

import gymnasium as gym
import pytest
import tracesynth
from tracesynth import karel, leaps, leaps_suite
from tracesynth.cli import main

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "results" / "leaps-suite.jsonl"


def test_success_is_reaching_the_task_s_most():
    assert leaps_suite.max_return("OneStroke") == pytest.approx(35 / 36)
    assert leaps_suite.successes("TopOff", [1.0, 0.5, 1.0, -1.0]) == 0.5
    assert leaps_suite.successes("OneStroke", [35 / 36, 34 / 36]) == 0.5


@pytest.mark.parametrize("task", ["StairClimberSparse", "TopOff", "Harvester"])
def test_a_policy_stepped_in_the_env_scores_what_the_program_evaluation_gives(task):
    """Differential: the expert acted out one primitive a step in KarelDemo-v0 (through the
    PPO scorer's batched loop) earns, instance by instance, what leaps.evaluate computes by
    running it in Rust."""
    expert = leaps_suite.expert_program(task)
    policy = tracesynth.ProgramPolicy(expert, grammar="karel", semantics="leaps")
    seeds = range(1000, 1012)
    stepped = leaps_suite.score_policy(task, policy, seeds)
    evaluated = leaps_suite.score(task, expert, seeds=seeds)
    assert stepped["mean_return"] == pytest.approx(evaluated["mean_return"])
    assert stepped["success_rate"] == evaluated["success_rate"] == 1.0


def test_a_run_resumes_without_losing_or_repeating_a_row(tmp_path, capsys):
    out = tmp_path / "suite.jsonl"
    args = ["leaps", "run", "--out", str(out), "--tasks", "TopOff", "--time-limit", "5"]
    assert main([*args, "--ppo-steps", "0"]) == 0
    rows = leaps_suite.read_rows(out)
    keys = [(r["task"], r["method"], r["worlds"]) for r in rows]
    assert keys == [
        ("TopOff", "expert", "paper"),
        ("TopOff", "synthesized", "paper"),
        ("TopOff", "expert", "larger"),
        ("TopOff", "synthesized", "larger"),
    ]
    synthesized = rows[1]
    assert synthesized["program"] and synthesized["mean_return"] == 1.0
    # The program synthesized from the demos reproduces them: scored by the paper's rule it
    # earns the expert's return on the fresh instances.
    assert leaps.evaluate("TopOff", synthesized["program"], seeds=range(1000, 1100)).mean == 1.0
    text = out.read_text().splitlines()
    out.write_text("\n".join(text[:2]) + "\n" + text[2][: len(text[2]) // 2])  # killed mid-row
    assert main([*args, "--ppo-steps", "0"]) == 0
    again = leaps_suite.read_rows(out)
    assert [(r["task"], r["method"], r["worlds"]) for r in again] == keys
    assert again[:2] == rows[:2], "rows already written are kept as they were"
    table = capsys.readouterr().out
    assert "| TopOff | 1.00 (100%) | 1.00 (100%) |" in table


def test_a_bad_task_or_limit_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["leaps", "run", "--out", str(tmp_path / "x.jsonl"), "--tasks", "Maze2"])
    assert exit_info.value.code == 2
    with pytest.raises(SystemExit):
        main(["leaps", "run", "--out", str(tmp_path / "x.jsonl"), "--time-limit", "-1"])
    assert "above 0" in capsys.readouterr().err


def test_the_readme_table_is_the_report_of_the_committed_results():
    readme = (ROOT / "docs" / "results.md").read_text()
    section = readme.split(leaps_suite.README_BEGIN, 1)[1].split(leaps_suite.README_END, 1)[0]
    rows = leaps_suite.read_rows(RESULTS)
    assert section.strip() == leaps_suite.report(rows).strip()


def test_the_committed_results_cover_the_suite_as_the_issue_asks():
    rows = leaps_suite.read_rows(RESULTS)
    by = {(r["task"], r["method"], r["worlds"]): r for r in rows}
    for task in leaps_suite.PAPER_TASKS:
        for method in ("expert", "synthesized", "ppo"):
            assert (task, method, "paper") in by, (task, method)
        assert by[(task, "expert", "paper")]["episodes"] == 1000
        if task in leaps_suite.LARGER_SIZE:
            assert (task, "synthesized", "larger") in by
    # Every expert reaches the task's most on every fresh instance, except OneStroke's, the
    # best program known here.
    for task in leaps_suite.PAPER_TASKS:
        expert = by[(task, "expert", "paper")]
        assert expert["success_rate"] == 1.0 or task == "OneStroke", task
    assert len({json.dumps([r["time_limit"], r["ppo_steps"]]) for r in rows}) == 1


def test_the_report_sets_published_numbers_beside_their_source():
    published = leaps_suite.published()["results"]
    rows = [
        {
            "task": "Harvester",
            "method": "expert",
            "worlds": "paper",
            "program": "x",
            "episodes": 3,
            "mean_return": 1.0,
            "success_rate": 1.0,
            "time_limit": 1.0,
            "ppo_steps": 0,
            "ppo_episodes": 0,
        },
        {
            "task": "Harvester",
            "method": "synthesized",
            "worlds": "paper",
            "program": None,
            "demo_actions": [1],
            "stop": "time_limit",
            "enumerated": 5,
            "search_seconds": 1.0,
            "time_limit": 1.0,
            "ppo_steps": 0,
            "ppo_episodes": 0,
        },
    ]
    table = leaps_suite.report(rows)
    leaps_mean = published["Harvester"]["LEAPS"]["mean"]
    assert f"| Harvester | 1.00 (100%) | none found | - | - | - | {leaps_mean:.2f} ± " in table
    assert "| n/a | n/a |" in table, "HC and CEBS have no number here"
    assert "0 of 1 KAREL tasks" in table


def test_every_paper_task_is_registered_with_its_limit_and_expert():
    for task in leaps.TASKS:
        env = gym.make(leaps.env_id(task))
        assert env.spec.max_episode_steps == leaps.MAX_EPISODE_STEPS
        assert env.unwrapped.task == task
        expert = karel.parse(env.unwrapped.task_definition["program"], grammar="karel")
        assert str(env.unwrapped.expert) == str(expert)
        assert env.observation_space.shape[0] == 16, "the leaps semantics has no bag channel"


def test_a_leaps_failure_ends_the_episode_but_is_no_success():
    """TopOff's hero starts on an unmarked cell: a put there is a marker where none belongs,
    which the task fails with -1 (single and vector env alike)."""
    env = gym.make("Karel-TopOff-v0")
    env.reset(seed=0)
    _, reward, terminated, _, info = env.step(4)
    assert (reward, terminated, info["is_success"]) == (-1.0, True, False)
    venv = tracesynth.envs.KarelDemoVecEnv(2, task="TopOff")
    venv.reset(seed=0)
    _, rewards, ended, _, info = venv.step([4, 4])
    assert rewards.tolist() == [-1.0, -1.0] and ended.all()
    assert info["is_success"].tolist() == [False, False] and info["_is_success"].all()


def test_an_expert_episode_in_the_env_is_a_success():
    env = gym.make("Karel-Harvester-v0")
    policy = tracesynth.ProgramPolicy(env.unwrapped.expert, semantics="leaps", grammar="karel")
    obs, _ = env.reset(seed=3)
    total, done = 0.0, False
    while not done:
        action, _ = policy.predict(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        total, done = total + reward, terminated or truncated
    assert terminated and info["is_success"] and total == pytest.approx(1.0)


def test_a_bad_line_before_the_last_is_an_error_not_a_cut(tmp_path):
    """Only a torn last line is dropped on resume; a bad line inside the file is an error, so
    a resume never rewrites away the rows after it."""
    out = tmp_path / "suite.jsonl"
    row = json.dumps({"task": "TopOff", "method": "expert", "worlds": "paper"})
    text = f"{row}\nnot json\n{row}\n"
    out.write_text(text)
    with pytest.raises(ValueError, match="line 2"):
        leaps_suite.run(out, tasks=["TopOff"], ppo_steps=0)
    assert out.read_text() == text
