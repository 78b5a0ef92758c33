"""Env stepping throughput: ``KarelDemo-v0`` against MiniGrid, one machine, one run.

Usage: ``python scripts/bench_env.py [--seconds 1.0] [--sizes 1 16 256 4096] [--json PATH]``
(needs the package, gymnasium and minigrid installed).

It measures, with random actions drawn up front from a seeded numpy generator:

- one env through the full Gymnasium API (``gym.make``, ``step``, ``reset`` when an episode
  ends): ``KarelDemo-v0`` (task ``corridor``) and ``MiniGrid-Empty-8x8-v0`` (actions 0..3), each
  also as ``env.unwrapped`` to show the wrappers' overhead; microseconds per step;
- N envs in lockstep: the native vector env (``gym.make_vec(..., "vector_entry_point")``,
  Rust, next-step autoreset), with and without ``copy=False``, against Gymnasium's
  ``SyncVectorEnv`` over ``KarelDemo-v0`` and over MiniGrid; env steps per second.

Each measurement warms up briefly, then steps in growing chunks for ``--seconds`` of wall time
(``time.perf_counter``). A SyncVectorEnv(MiniGrid) size is skipped when, extrapolated from the
previous size, fewer than 10 batch steps would fit the time. No timing is asserted.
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
import minigrid
import numpy as np
import tracesynth
from _bench import measure, ratio, write_json

KAREL = "KarelDemo-v0"
MINIGRID = next(
    i for i in ("MiniGrid-Empty-8x8-v0", "MiniGrid-Empty-Random-6x6-v0") if i in gym.registry
)
ACTIONS = {KAREL: 5, MINIGRID: 4}  # KarelDemo: Discrete(5); MiniGrid: left, right, forward, pickup
POOL = 4096  # pre-drawn actions (single env) or rows of N actions (vector envs), cycled


def single_stepper(env, env_id: str):
    """One ``step`` (and ``reset`` when the episode ended) of ``env``."""
    env.reset(seed=0)
    actions = itertools.cycle(np.random.default_rng(0).integers(0, ACTIONS[env_id], POOL))

    def step():
        _, _, terminated, truncated, _ = env.step(next(actions))
        if terminated or truncated:
            env.reset()

    return step


def vector_stepper(env, env_id: str, n: int):
    """One batch step of the vector env ``env`` (which autoresets itself)."""
    env.reset(seed=0)
    rows = max(1, min(POOL, 2**20 // n))
    actions = itertools.cycle(np.random.default_rng(0).integers(0, ACTIONS[env_id], (rows, n)))
    return lambda: env.step(next(actions))


def sync_vec(env_id: str, n: int):
    return gym.vector.SyncVectorEnv([lambda: gym.make(env_id) for _ in range(n)])


def native_vec(n: int, **kwargs):
    return gym.make_vec(KAREL, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


def bench_single(seconds: float) -> list[dict]:
    rows = []
    for env_id in (KAREL, MINIGRID):
        for wrapped in (True, False):
            env = gym.make(env_id)
            rate = measure(single_stepper(env if wrapped else env.unwrapped, env_id), seconds)
            env.close()
            name = f"gym.make({env_id!r})" + ("" if wrapped else ".unwrapped")
            rows.append({"env": name, "env_id": env_id, "wrapped": wrapped, "steps_per_s": rate})
    return rows


def bench_vector(sizes: list[int], seconds: float) -> tuple[list[dict], list[str]]:
    rows, skipped, minigrid_step_s = [], [], 0.0
    for n in sizes:
        cases = {
            "native": lambda n=n: native_vec(n),
            "native copy=False": lambda n=n: native_vec(n, copy=False),
            f"SyncVectorEnv({KAREL})": lambda n=n: sync_vec(KAREL, n),
            f"SyncVectorEnv({MINIGRID})": lambda n=n: sync_vec(MINIGRID, n),
        }
        for name, make in cases.items():
            env_id = MINIGRID if MINIGRID in name else KAREL
            if env_id == MINIGRID and minigrid_step_s * n * 10 > seconds:
                skipped.append(
                    f"{name} at N={n}: ~{minigrid_step_s * n:.2f} s per batch step "
                    f"(extrapolated), fewer than 10 would fit --seconds {seconds}"
                )
                continue
            env = make()
            batches = measure(vector_stepper(env, env_id, n), seconds)
            env.close()
            if env_id == MINIGRID:
                minigrid_step_s = 1 / (batches * n)  # seconds per env step
            rows.append({"env": name, "num_envs": n, "steps_per_s": batches * n})
    return rows, skipped


def print_tables(results: dict) -> None:
    m = results["machine"]
    print(f"cpu_count {m['cpu_count']}, Python {m['python']}, {m['platform']}")
    print(", ".join(f"{k} {v}" for k, v in m["versions"].items()))
    print(f"{results['seconds']} s per measurement\n")

    single = {r["env"]: r for r in results["single"]}
    base = {(r["env_id"], r["wrapped"]): r["steps_per_s"] for r in results["single"]}
    print(f"| single env | us/step | steps/s | vs {MINIGRID} (same wrapping) | vs wrapped |")
    print("|---|---:|---:|---:|---:|")
    for name, r in single.items():
        rate = r["steps_per_s"]
        vs_mg = ratio(rate, base[(MINIGRID, r["wrapped"])]) if r["env_id"] == KAREL else "-"
        vs_wrapped = "-" if r["wrapped"] else ratio(rate, base[(r["env_id"], True)])
        print(f"| {name} | {1e6 / rate:.2f} | {rate:,.0f} | {vs_mg} | {vs_wrapped} |")

    vec = {(r["env"], r["num_envs"]): r["steps_per_s"] for r in results["vector"]}
    sync_k, sync_mg = f"SyncVectorEnv({KAREL})", f"SyncVectorEnv({MINIGRID})"
    print(f"\n| N | vector env | env steps/s | us/env step | vs {sync_k} | vs {sync_mg} |")
    print("|---:|---|---:|---:|---:|---:|")
    for (name, n), rate in vec.items():
        vs_k = ratio(rate, vec.get((sync_k, n))) if name != sync_k else "-"
        vs_mg = ratio(rate, vec.get((sync_mg, n))) if name != sync_mg else "-"
        print(f"| {n} | {name} | {rate:,.0f} | {1e6 / rate:.3f} | {vs_k} | {vs_mg} |")
    for line in results["skipped"]:
        print(f"\nskipped: {line}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.0, help="wall time per measurement")
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 16, 256, 4096])
    parser.add_argument("--json", type=Path, help="also write the results here as JSON")
    args = parser.parse_args()

    start = time.perf_counter()
    versions = {"gymnasium": gym.__version__, "minigrid": minigrid.__version__}
    versions |= {"tracesynth": tracesynth.__version__, "numpy": np.__version__}
    results = {
        "machine": {
            "cpu_count": os.cpu_count(),
            "python": sys.version.split()[0],
            "platform": platform.platform(),
            "versions": versions,
        },
        "seconds": args.seconds,
        "minigrid_env": MINIGRID,
        "single": bench_single(args.seconds),
    }
    results["vector"], results["skipped"] = bench_vector(args.sizes, args.seconds)
    results["total_seconds"] = time.perf_counter() - start
    print_tables(results)
    print(f"\ntotal {results['total_seconds']:.1f} s")
    if args.json:
        write_json(args.json, results)


if __name__ == "__main__":
    main()
