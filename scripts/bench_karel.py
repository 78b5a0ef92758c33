"""Karel interpreter throughput: tracesynth against the PyPI Karel oracles, one machine, one run.

Usage: ``python scripts/bench_karel.py [--quick]`` (needs the test dependencies of
``scripts/test.sh``: the package and both oracles installed, and cargo).

It runs the criterion benchmark ``crates/tracesynth-karel/benches/interpreter.rs`` and then the
Python interpreters on the *same* workloads, and prints primitive actions per second as a
markdown table of ratios against the named baseline of each workload:

- ``karel``: PyPI ``karel`` 1.3.0 against tracesynth's ``karel`` preset;
- ``karel-for-synthesis``: PyPI ``karel-for-synthesis`` 1.4.0 against its preset;
- ``thesis``: tracesynth alone (the thesis' Julia interpreter is not runnable here), with and
  without traces, against PyPI ``karel`` 1.3.0's rate on the ``karel`` workload.

A workload (the contract shared with the criterion benchmark) is: scanning seeds 0, 1, 2, ...,
``random_program(grammar, max_depth=10, seed)`` on ``World.random(6, 6, seed=seed)``
(8x8 with the border), keeping the first 256 pairs that execute at least 8 primitive actions
under the preset.
The script checks that its workload has the same total action count as the one criterion
measured, so the two sides provably ran the same programs on the same worlds.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

import oracles  # noqa: E402  (the oracle adapters of the differential tests)
from tracesynth import karel  # noqa: E402

PAIRS = 256
MIN_ACTIONS = 8
MAX_DEPTH = 10  # as the criterion benchmark
WORKLOADS = {"karel": "karel", "karel-for-synthesis": "karel-for-synthesis", "thesis": "thesis"}


def workload(preset: str) -> list[tuple[karel.Program, karel.World, int]]:
    grammar = WORKLOADS[preset]
    pairs, seed = [], 0
    while len(pairs) < PAIRS:
        program = karel.random_program(grammar, max_depth=MAX_DEPTH, seed=seed)
        world = karel.World.random(6, 6, seed=seed)
        actions = karel.run(program, world, semantics=preset, trace=False).actions
        if actions >= MIN_ACTIONS:
            pairs.append((program, world, actions))
        seed += 1
    return pairs


def plain(world: karel.World) -> oracles.PlainWorld:
    return oracles.PlainWorld(
        world.rows,
        world.cols,
        world.walls,
        world.markers.astype("int64"),
        world.hero,
        world.direction,
    )


def rate(run_once, total_actions: int, min_seconds: float) -> float:
    """Actions per second at the median pass; ``run_once()`` runs one pass, returns its seconds."""
    run_once()  # warm-up: both oracles compile and cache each program on first sight
    passes: list[float] = []
    while sum(passes) < min_seconds or len(passes) < 5:
        passes.append(run_once())
    return total_actions / statistics.median(passes)


def carpedm20_pass(pairs):
    parser = oracles._cm_parser()
    codes = [program.to_tokens() for program, _, _ in pairs]
    states = [oracles.to_carpedm20_state(plain(world)) for _, world, _ in pairs]

    def run_once():
        worlds = [oracles._cm_karel.Karel(state=s) for s in states]  # fresh worlds, untimed
        start = time.perf_counter()
        for code, world in zip(codes, worlds, strict=True):
            parser.karel = world
            try:
                parser.run(code, lexer=parser.lexer)
            except oracles._cm_utils.TimeoutError:
                pass
        return time.perf_counter() - start

    return run_once


def kfs_pass(pairs):
    executor = oracles._KfsExecutor(action_limit=oracles.KFS_EVENT_LIMIT)  # the plain runtime
    codes = [tuple(program.to_tokens().split()) for program, _, _ in pairs]
    grids = [oracles.to_kfs_grid(plain(world)) for _, world, _ in pairs]

    def run_once():
        start = time.perf_counter()
        for code, grid in zip(codes, grids, strict=True):
            try:
                executor.execute(code, grid)  # copies the grid itself
            except oracles._kfs.ExecutorRuntimeException:
                pass
        return time.perf_counter() - start

    return run_once


def tracesynth_pass(pairs, preset: str):
    def run_once():
        start = time.perf_counter()
        for program, world, _ in pairs:
            karel.run(program, world, semantics=preset, trace=False)
        return time.perf_counter() - start

    return run_once


def criterion(quick: bool) -> dict[str, tuple[float, int]]:
    """Runs the criterion benchmark; returns {id: (actions per second, actions per pass)}."""
    command = ["cargo", "bench", "-p", "tracesynth-karel", "--bench", "interpreter", "--"]
    if quick:
        command += ["--warm-up-time", "0.5", "--measurement-time", "1"]
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"cargo bench failed:\n{done.stderr}")
    results = {}
    for estimates in (ROOT / "target" / "criterion").glob("*/*/new/estimates.json"):
        bench = json.loads((estimates.parent / "benchmark.json").read_text())
        elements = bench["throughput"]["Elements"]
        seconds = json.loads(estimates.read_text())["median"]["point_estimate"] * 1e-9
        results[bench["full_id"]] = (elements / seconds, elements)
    return results


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="shorter measurements")
    args = parser.parse_args()
    min_seconds = 1.0 if args.quick else 3.0

    rust = criterion(args.quick)
    rows = []
    baselines = {}
    for preset in WORKLOADS:
        pairs = workload(preset)
        total = sum(actions for _, _, actions in pairs)
        native = rust[f"{preset}/no_trace"]
        if native[1] != total:
            raise SystemExit(
                f"workload mismatch for {preset}: criterion ran {native[1]} actions, "
                f"this script's workload has {total}"
            )
        if preset == "karel":
            baselines[preset] = (
                "PyPI karel 1.3.0",
                rate(carpedm20_pass(pairs), total, min_seconds),
            )
        elif preset == "karel-for-synthesis":
            baselines[preset] = (
                "PyPI karel-for-synthesis 1.4.0",
                rate(kfs_pass(pairs), total, min_seconds),
            )
        else:
            baselines[preset] = baselines["karel"]
        name, base = baselines[preset]
        rows.append((preset, name, base, "baseline", None))
        python = rate(tracesynth_pass(pairs, preset), total, min_seconds)
        rows.append((preset, "tracesynth via Python `karel.run`, no trace", python, "", base))
        rows.append((preset, "tracesynth Rust `run_in_place`, no trace", native[0], "", base))
        if f"{preset}/trace" in rust:
            rows.append(
                (
                    preset,
                    "tracesynth Rust `execute`, full trace",
                    rust[f"{preset}/trace"][0],
                    "",
                    base,
                )
            )

    print(
        f"Workloads: {PAIRS} random programs (max depth {MAX_DEPTH}) on 8x8 worlds, each with "
        f">= {MIN_ACTIONS} actions; actions per second at the median pass.\n"
    )
    print("| workload | interpreter | actions/s | vs baseline |")
    print("|---|---|---:|---:|")
    for preset, name, value, note, base in rows:
        ratio = note or f"{value / base:,.0f}x"
        print(f"| {preset} | {name} | {value:,.0f} | {ratio} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
