"""Env stepping throughput: ``RobotBall-v0`` against Gymnasium's ``LunarLander-v3`` (continuous),
one machine, one run.

Usage: ``python scripts/bench_robotball.py [--seconds 1.0] [--sizes 1 64 1024] [--json PATH]``
(needs the package and gymnasium; LunarLander needs Box2D: ``pip install swig`` then
``pip install "gymnasium[box2d]"``; without it its rows are left out and say so).

It measures, with random actions in ``[-1, 1]^3`` (RobotBall) or ``[-1, 1]^2`` (LunarLander)
drawn up front from a seeded numpy generator:

- one env through the full Gymnasium API (``gym.make``, ``step``, ``reset`` when an episode
  ends): ``RobotBall-v0`` (task ``carry-right``) and ``LunarLander-v3`` with
  ``continuous=True``, each also as ``env.unwrapped`` to show the wrappers' overhead;
  microseconds per step;
- N envs in lockstep: the native vector env (``gym.make_vec(..., "vector_entry_point")``,
  Rust, next-step autoreset), with and without ``copy=False``, against Gymnasium's
  ``SyncVectorEnv`` over ``RobotBall-v0`` and over LunarLander; env steps per second.

Each measurement warms up briefly, then steps in growing chunks for ``--seconds`` of wall time
(``time.perf_counter``). A SyncVectorEnv(LunarLander) size is skipped when, extrapolated from
the previous size, fewer than 10 batch steps would fit the time. No timing is asserted.
"""

from __future__ import annotations

import argparse
import itertools
import os
import platform
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import tracesynth
from _bench import measure, ratio, write_json

ROBOTBALL = "RobotBall-v0"
LUNAR = "LunarLander-v3"
KWARGS = {ROBOTBALL: {}, LUNAR: {"continuous": True}}
ACTION_DIMS = {ROBOTBALL: 3, LUNAR: 2}
POOL = 4096  # pre-drawn actions (single env) or rows of N actions (vector envs), cycled


def box2d_missing() -> str | None:
    """Why LunarLander cannot run here, or ``None`` when it can."""
    try:
        import Box2D  # noqa: F401
    except ImportError as e:
        return f"LunarLander-v3 needs Box2D ({e}); pip install swig 'gymnasium[box2d]'"
    return None


def actions(env_id: str, shape) -> itertools.cycle:
    draws = np.random.default_rng(0).uniform(-1, 1, (*shape, ACTION_DIMS[env_id]))
    return itertools.cycle(draws.astype(np.float32))


def single_stepper(env, env_id: str):
    """One ``step`` (and ``reset`` when the episode ended) of ``env``."""
    env.reset(seed=0)
    pool = actions(env_id, (POOL,))

    def step():
        _, _, terminated, truncated, _ = env.step(next(pool))
        if terminated or truncated:
            env.reset()

    return step


def vector_stepper(env, env_id: str, n: int):
    """One batch step of the vector env ``env`` (which autoresets itself)."""
    env.reset(seed=0)
    pool = actions(env_id, (max(1, min(POOL, 2**20 // n)), n))
    return lambda: env.step(next(pool))


def sync_vec(env_id: str, n: int):
    return gym.vector.SyncVectorEnv([lambda: gym.make(env_id, **KWARGS[env_id]) for _ in range(n)])


def native_vec(n: int, **kwargs):
    return gym.make_vec(ROBOTBALL, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


def bench_single(env_ids, seconds: float) -> list[dict]:
    rows = []
    for env_id in env_ids:
        for wrapped in (True, False):
            env = gym.make(env_id, **KWARGS[env_id])
            rate = measure(single_stepper(env if wrapped else env.unwrapped, env_id), seconds)
            env.close()
            name = f"gym.make({env_id!r})" + ("" if wrapped else ".unwrapped")
            rows.append({"env": name, "env_id": env_id, "wrapped": wrapped, "steps_per_s": rate})
    return rows


def bench_vector(sizes: list[int], seconds: float, lunar: bool) -> tuple[list[dict], list[str]]:
    rows, skipped, lunar_step_s = [], [], 0.0
    for n in sizes:
        cases = {
            "native": lambda n=n: native_vec(n),
            "native copy=False": lambda n=n: native_vec(n, copy=False),
            f"SyncVectorEnv({ROBOTBALL})": lambda n=n: sync_vec(ROBOTBALL, n),
        }
        if lunar:
            cases[f"SyncVectorEnv({LUNAR})"] = lambda n=n: sync_vec(LUNAR, n)
        for name, make in cases.items():
            env_id = LUNAR if LUNAR in name else ROBOTBALL
            if env_id == LUNAR and lunar_step_s * n * 10 > seconds:
                skipped.append(
                    f"{name} at N={n}: ~{lunar_step_s * n:.2f} s per batch step "
                    f"(extrapolated), fewer than 10 would fit --seconds {seconds}"
                )
                continue
            env = make()
            batches = measure(vector_stepper(env, env_id, n), seconds)
            env.close()
            if env_id == LUNAR:
                lunar_step_s = 1 / (batches * n)  # seconds per env step
            rows.append({"env": name, "num_envs": n, "steps_per_s": batches * n})
    return rows, skipped


def print_tables(results: dict) -> None:
    m = results["machine"]
    print(f"cpu_count {m['cpu_count']}, Python {m['python']}, {m['platform']}")
    print(", ".join(f"{k} {v}" for k, v in m["versions"].items()))
    print(f"{results['seconds']} s per measurement\n")

    base = {(r["env_id"], r["wrapped"]): r["steps_per_s"] for r in results["single"]}
    print(f"| single env | us/step | steps/s | vs {LUNAR} (same wrapping) | vs wrapped |")
    print("|---|---:|---:|---:|---:|")
    for r in results["single"]:
        rate = r["steps_per_s"]
        vs_ll = ratio(rate, base.get((LUNAR, r["wrapped"]))) if r["env_id"] == ROBOTBALL else "-"
        vs_wrapped = "-" if r["wrapped"] else ratio(rate, base[(r["env_id"], True)])
        print(f"| {r['env']} | {1e6 / rate:.2f} | {rate:,.0f} | {vs_ll} | {vs_wrapped} |")

    vec = {(r["env"], r["num_envs"]): r["steps_per_s"] for r in results["vector"]}
    sync_rb, sync_ll = f"SyncVectorEnv({ROBOTBALL})", f"SyncVectorEnv({LUNAR})"
    print(f"\n| N | vector env | env steps/s | us/env step | vs {sync_rb} | vs {sync_ll} |")
    print("|---:|---|---:|---:|---:|---:|")
    for (name, n), rate in vec.items():
        vs_rb = ratio(rate, vec.get((sync_rb, n))) if name != sync_rb else "-"
        vs_ll = ratio(rate, vec.get((sync_ll, n))) if name != sync_ll else "-"
        print(f"| {n} | {name} | {rate:,.0f} | {1e6 / rate:.3f} | {vs_rb} | {vs_ll} |")
    for line in results["skipped"]:
        print(f"\nskipped: {line}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.0, help="wall time per measurement")
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 64, 1024])
    parser.add_argument("--json", type=Path, help="also write the results here as JSON")
    args = parser.parse_args()

    start = time.perf_counter()
    missing = box2d_missing()
    versions = {"gymnasium": gym.__version__, "tracesynth": tracesynth.__version__}
    versions["numpy"] = np.__version__
    if not missing:
        import Box2D

        versions["box2d"] = Box2D.__version__
    results = {
        "machine": {
            "cpu_count": os.cpu_count(),
            "python": sys.version.split()[0],
            "platform": platform.platform(),
            "versions": versions,
        },
        "seconds": args.seconds,
        "single": bench_single([ROBOTBALL] if missing else [ROBOTBALL, LUNAR], args.seconds),
    }
    results["vector"], results["skipped"] = bench_vector(args.sizes, args.seconds, not missing)
    if missing:
        results["skipped"].append(missing)
    results["total_seconds"] = time.perf_counter() - start
    print_tables(results)
    print(f"\ntotal {results['total_seconds']:.1f} s")
    if args.json:
        write_json(args.json, results)


if __name__ == "__main__":
    main()
