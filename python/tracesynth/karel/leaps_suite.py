"""The task suite measured: 5 expert demonstrations -> a synthesized program, beside the expert,
PPO and the published returns, on the LEAPS / KAREL-HARD tasks (``tracesynth leaps run`` and
``tracesynth leaps report``).

Per task (the variants the papers report, :data:`PAPER_TASKS`):

- **expert**: the task's program (``envs/karel/leaps-tasks.json``), scored as the paper scores a
  program (:func:`tracesynth.leaps.evaluate`: one run per instance, the reward after each
  action, no penalty when the program stops) on instances ``FRESH_SEEDS`` (numpy
  ``RandomState(1000)`` to ``RandomState(1999)``);
- **synthesized**: the expert acted out in ``KarelDemo-v0`` for 5 episodes (reset with seeds
  0..4), each demonstration ending where the task ended it or the program ran out; the
  program searched for reproduces them as prefixes (``match="prefix"``: the task may end an
  episode while the program would go on) under the ``leaps`` semantics and the ``karel``
  grammar, by the HYSYNTH search with trace signatures, its costs from prog_policies' own
  program-sampling distribution (:func:`tracesynth.leaps.dsl_prior`, no LLM), within
  ``time_limit`` seconds; scored like the expert, on the
  same instances, and on worlds with twice the sides (:data:`LARGER_SIZE`, 4x the cells or
  more) where the task draws such worlds;
- **ppo**: stable-baselines3's PPO (``MlpPolicy``, its defaults, 8 envs, torch on one thread)
  trained for ``ppo_steps`` steps in the same env, scored deterministically on the first
  ``ppo_episodes`` of the same instances, each run to its end or the 10,000-step limit.

A return counts as a success when it reaches the task's maximum (1, or 35/36 for OneStroke,
whose last cell cannot be reached). Rows go to a JSONL file, one per (task, method, worlds),
appended as each is measured, so an interrupted run resumes where it stopped.
"""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Callable, Iterable
from pathlib import Path

import numpy as np

from tracesynth import _core
from tracesynth.karel import envs, leaps
from tracesynth.results import read_jsonl, replace_section, write_atomically

PAPER_TASKS = (
    "StairClimberSparse",
    "MazeSparse",
    "TopOff",
    "FourCorners",
    "Harvester",
    "CleanHouse",
    "DoorKey",
    "OneStroke",
    "Seeder",
    "Snake",
)
"""The task variants Carvalho et al. (ICLR 2024) report (``sample_args/paper``): the sparse
StairClimber and Maze, the dense others."""

KAREL_TASKS = PAPER_TASKS[:6]
"""LEAPS' six tasks (KAREL); the other four are HPRL's KAREL-HARD."""

FRESH_SEEDS = range(1000, 2000)
"""The instances every program is scored on: none is a paper instance (0..15)."""

LARGER_SIZE = {
    "StairClimberSparse": (24, 24),
    "MazeSparse": (24, 24),
    "TopOff": (24, 24),
    "FourCorners": (24, 24),
    "Harvester": (16, 16),
    "DoorKey": (16, 16),
    "OneStroke": (16, 16),
    "Seeder": (16, 16),
    "Snake": (16, 16),
}
"""Twice each side of the paper's size (border included): at least 4x the interior cells.
CleanHouse's map is fixed, so it has no larger worlds."""

DEMOS = 5
"""Demonstrations per task."""


def max_return(task: str) -> float:
    """The most a program can earn on ``task``: 1, or 35/36 on OneStroke (its start cell is
    already used, so 35 of its 36 cells can be entered)."""
    return 35 / 36 if task == "OneStroke" else 1.0


def successes(task: str, returns: Iterable[float]) -> float:
    """The share of ``returns`` that reach the task's maximum."""
    best = max_return(task) - 1e-9
    returns = list(returns)
    return sum(r >= best for r in returns) / len(returns)


def expert_program(task: str) -> str:
    """The task's expert program (LEAPS token syntax)."""
    return envs.task_spec(task)[1]["program"]


def score(task: str, program: str, seeds=FRESH_SEEDS, size=None) -> dict:
    """Mean return and success rate of ``program`` on instances ``seeds``."""
    result = leaps.evaluate(task, program, seeds=seeds, size=size)
    returns = [e.ret for e in result.episodes]
    return {
        "episodes": len(returns),
        "mean_return": float(np.mean(returns)),
        "success_rate": successes(task, returns),
    }


def synthesize(task: str, time_limit: float, seed: int = 0) -> dict:
    """The program synthesized from :data:`DEMOS` expert demonstrations of ``task`` (reset
    with seeds ``seed..seed + 4``), and the search's statistics; ``program`` is ``None`` when
    the search stopped without one."""
    import gymnasium as gym

    import tracesynth

    env = gym.make("KarelDemo-v0", task=task)
    demos = tracesynth.collect_demos(env, "expert", n=DEMOS, seed=seed)
    problem = tracesynth.demo_problem(
        demos,
        match="prefix",
        successful_only=False,
        grammar="karel",
        semantics="leaps",
    )
    found = tracesynth.synthesize(
        problem,
        "hysynth",
        prior=leaps.dsl_prior(),
        equivalence="trace",
        time_limit=time_limit,
        budget=10**12,
        max_size=40,
        max_depth=40,
    )
    stats = found.stats
    return {
        "program": str(found.program) if found.solved else None,
        "demo_actions": [len(d.actions) for d in demos],
        "stop": stats["stop"],
        "stop_reason": stats["stop_reason"],
        "enumerated": stats["enumerated"],
        "search_seconds": stats["seconds"],
    }


def train_ppo(task: str, steps: int, seed: int = 0, progress: bool = True):
    """PPO (``MlpPolicy``, SB3's defaults, 8 envs stepped in Rust) trained ``steps`` steps on
    ``task``, torch on one thread (:func:`tracesynth.rl.configure_torch`)."""
    from stable_baselines3 import PPO

    from tracesynth import rl

    rl.configure_torch()
    model = PPO("MlpPolicy", envs.sb3_vec_env(8, task=task), seed=seed, device="cpu", verbose=0)
    return rl.learn(model, steps, progress=progress)


def score_policy(task: str, model, seeds: Iterable[int]) -> dict:
    """Mean return and success rate of an SB3 ``model``, acting deterministically, on
    instances ``seeds`` of ``task``, each episode to its end or the step limit: one env per
    instance, stepped together, one batched ``predict`` a step."""
    name, spec = envs.task_spec(task)
    definition = envs.task_json(name, spec)
    cores = [_core.KarelEnvCore(name, definition, None) for _ in seeds]
    obs = np.stack([core.reset(int(s)) for core, s in zip(cores, seeds, strict=True)])
    returns = np.zeros(len(cores))
    live = np.ones(len(cores), dtype=bool)
    while live.any():
        actions, _ = model.predict(obs, deterministic=True)
        for i in np.flatnonzero(live):
            o, reward, terminated, truncated = cores[i].step(int(actions[i]))
            obs[i], returns[i] = o, returns[i] + reward
            live[i] = not (terminated or truncated)
    return {
        "episodes": len(cores),
        "mean_return": float(returns.mean()),
        "success_rate": successes(task, returns),
    }


def _key(row: dict) -> tuple:
    return row["task"], row["method"], row["worlds"]


def read_rows(path: str | Path) -> list[dict]:
    """The rows of a results file (none when there is no file), as
    :func:`tracesynth.results.read_jsonl` reads them: a torn last line (a run killed while
    writing) is left out, any other bad line is a ``ValueError``."""
    return read_jsonl(path) if Path(path).exists() else []


def _append(path: Path, row: dict) -> None:
    with path.open("a") as f:
        f.write(json.dumps(row, sort_keys=True) + "\n")
        f.flush()
        os.fsync(f.fileno())


def _resume(path: Path) -> set:
    """The keys already measured, after rewriting the file without a torn last line."""
    rows = read_rows(path)
    if path.exists():
        write_atomically(path, "".join(json.dumps(r, sort_keys=True) + "\n" for r in rows))
    return {_key(r) for r in rows}


def run(
    out: str | Path,
    tasks: Iterable[str] = PAPER_TASKS,
    time_limit: float = 60.0,
    ppo_steps: int = 100_000,
    ppo_episodes: int = 100,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> list[dict]:
    """Measures every task (expert, synthesized, PPO; larger worlds for the programs) into
    ``out``, resuming a file that already holds some rows; returns all its rows.
    ``progress`` (default: a line on stderr) hears what is measured as it starts."""
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    done = _resume(path)
    say = progress or (lambda text: print(text, file=sys.stderr, flush=True))
    limits = {"time_limit": time_limit, "ppo_steps": ppo_steps, "ppo_episodes": ppo_episodes}
    for task in tasks:
        if task not in leaps.TASKS:
            raise ValueError(f"unknown LEAPS task {task!r}; known: {', '.join(leaps.TASKS)}")
        for method, worlds, measure in _measures(task, time_limit, ppo_steps, ppo_episodes, seed):
            if (task, method, worlds) in done:
                continue
            say(f"{task}: {method} on {worlds} worlds")
            start = time.perf_counter()
            row = {"task": task, "method": method, "worlds": worlds, **limits, **measure()}
            row["seconds"] = round(time.perf_counter() - start, 3)
            _append(path, row)
    return read_rows(path)


def _measures(task, time_limit, ppo_steps, ppo_episodes, seed):
    """``(method, worlds, measure)`` for one task, in order; the synthesized program is
    searched once and scored on both sizes."""
    found: dict = {}

    def synthesized(size):
        def measure():
            if "program" not in found:
                found.update(synthesize(task, time_limit, seed))
            scored = score(task, found["program"], size=size) if found["program"] else {}
            return {**found, **scored}

        return measure

    expert = expert_program(task)
    yield "expert", "paper", lambda: {"program": expert, **score(task, expert)}
    yield "synthesized", "paper", synthesized(None)
    if task in LARGER_SIZE:
        size = LARGER_SIZE[task]
        yield "expert", "larger", lambda: {"program": expert, **score(task, expert, size=size)}
        yield "synthesized", "larger", synthesized(size)
    if ppo_steps > 0:

        def ppo():
            model = train_ppo(task, ppo_steps, seed)
            scored = score_policy(task, model, FRESH_SEEDS[:ppo_episodes])
            return {"ppo_trained_steps": int(model.num_timesteps), **scored}

        yield "ppo", "paper", ppo


PUBLISHED_METHODS = ("LEAPS", "HPRL", "CEBS", "HC")
"""The published reward-driven methods set beside ours (``envs/karel/leaps-published.json``;
HPRL is its PPO row)."""

README_BEGIN = (
    "<!-- leaps report: begin (tracesynth leaps report RESULTS --page docs/results.md) -->"
)
README_END = "<!-- leaps report: end -->"


def published() -> dict:
    """The published returns (``envs/karel/leaps-published.json``, compiled in)."""
    from tracesynth import _core

    return json.loads(_core.leaps_published())


def _cell(row: dict | None) -> str:
    if row is None:
        return "-"
    if "mean_return" not in row:
        return "none found"
    return f"{row['mean_return']:.2f} ({row['success_rate']:.0%})"


def _published_cell(entry: dict | None) -> str:
    if not entry or entry.get("mean") is None:
        return "n/a"
    spread = "" if entry.get("std") is None else f" ± {entry['std']:.2f}"
    return f"{entry['mean']:.2f}{spread}"


def matches_expert(rows: list[dict], task: str) -> bool:
    """Whether the synthesized program's mean return equals the expert's on the fresh
    instances of the paper's size."""
    got = {(r["method"], r["worlds"]): r for r in rows if r["task"] == task}
    mine, expert = got.get(("synthesized", "paper")), got.get(("expert", "paper"))
    return bool(
        mine and expert and "mean_return" in mine and mine["mean_return"] >= expert["mean_return"]
    )


def report(rows: list[dict]) -> str:
    """The results as Markdown: per task mean return (success rate) of the expert, the
    synthesized program and PPO on the fresh instances, the programs on larger worlds, the
    published returns; then the synthesized programs; then how many tasks match the expert."""
    results = published()["results"]
    by = {_key(r): r for r in rows}
    tasks = [t for t in PAPER_TASKS if any(r["task"] == t for r in rows)]
    if not tasks:
        raise ValueError("no LEAPS results in these rows")
    first = next(r for r in rows if r["task"] in tasks)
    ppo = next((r for r in rows if r["method"] == "ppo"), None)
    ppo_label = f"PPO ({ppo['ppo_trained_steps']:,} steps)" if ppo else "PPO"
    head = (
        "| Task | Expert | Synthesized | Expert, 2x sides | Synthesized, 2x sides | "
        f"{ppo_label} | " + " | ".join(PUBLISHED_METHODS) + " |"
    )
    lines = [head, "|---" + "|---:" * (5 + len(PUBLISHED_METHODS)) + "|"]
    for task in tasks:
        cells = [
            _cell(by.get((task, method, worlds)))
            for method, worlds in (
                ("expert", "paper"),
                ("synthesized", "paper"),
                ("expert", "larger"),
                ("synthesized", "larger"),
                ("ppo", "paper"),
            )
        ]
        cells += [_published_cell(results.get(task, {}).get(m)) for m in PUBLISHED_METHODS]
        lines.append(f"| {task} | " + " | ".join(cells) + " |")
    lines += ["", "| Task | Synthesized program | Demo actions | Search |", "|---|---|---|---|"]
    for task in tasks:
        row = by.get((task, "synthesized", "paper"))
        if row is None:
            continue
        program = f"`{row['program']}`" if row["program"] else "none"
        search = f"{row['stop']}, {row['enumerated']:,} programs, {row['search_seconds']:.1f} s"
        actions = ", ".join(str(a) for a in row["demo_actions"])
        lines.append(f"| {task} | {program} | {actions} | {search} |")
    karel = sum(matches_expert(rows, t) for t in tasks if t in KAREL_TASKS)
    hard = sum(matches_expert(rows, t) for t in tasks if t not in KAREL_TASKS)
    lines += [
        "",
        f"The synthesized program matches the expert's mean return on {karel} of "
        f"{sum(t in KAREL_TASKS for t in tasks)} KAREL tasks and {hard} of "
        f"{sum(t not in KAREL_TASKS for t in tasks)} KAREL-HARD tasks "
        f"({len(FRESH_SEEDS):,} fresh instances; search limit {first['time_limit']:g} s per task"
        + (f"; PPO scored on {ppo['ppo_episodes']} of the instances" if ppo else "")
        + ").",
    ]
    return "\n".join(lines) + "\n"


def update_readme(results: str | Path, readme: str | Path) -> Path:
    """Replaces the text between the README's leaps markers by the :func:`report` of
    ``results``, atomically."""
    return replace_section(readme, README_BEGIN, README_END, report(read_rows(results)))
