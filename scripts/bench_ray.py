"""Sweep throughput on this machine, local against Ray: one sweep (the standard Karel set
under two configurations at a small budget) run by rayon with 1 and 2 threads, and on a local
Ray cluster of 1 and 2 worker processes at several batch sizes; with the rate of tasks that
do nothing (Ray's own cost per task, the driver's ``ray.wait`` loop included) and of the one
writer's ``ResultsWriter.append``. ``docs_tables.py`` renders the results file as the table of
``docs/ray.md``, with the projection of a large sweep that follows from it.

Usage: ``python scripts/bench_ray.py [--quick] [--json results/ray-throughput.json]``

Each measurement runs in a process of its own (rayon's thread count is fixed when its pool
starts, and each Ray cluster is started fresh), timed around the sweep alone, after the
workers have imported tracesynth, so it counts the run and not the start-up; each sweep's time
is the best of a few runs.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import docs_tables
import ray
import tracesynth
from _bench import command, write_json
from tracesynth._core import ResultsWriter
from tracesynth.results import load_average, machine

CONFIGS = ["baseline", "probe"]
FULL = {"problems": 150, "budget": 3000, "workers": [1, 2], "batches": [1, 8, 32], "repeats": 3}
QUICK = {"problems": 12, "budget": 3000, "workers": [1], "batches": [1, 8], "repeats": 1}
NULL_TASKS = 2000
WRITER_ROWS = 5000


def sweep(problems: int, budget: int, repeats: int, executor=None) -> float:
    """Seconds to run the sweep into a fresh file, the best of ``repeats`` runs (other jobs on
    a shared machine only ever slow a run down)."""
    data = tracesynth.Dataset.standard()
    ids = [p.id for p in list(data)[:problems]]
    best = float("inf")
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(repeats):
            out = Path(tmp) / f"run{i}.jsonl"
            start = time.perf_counter()
            tracesynth.bench(
                data, CONFIGS, out, budget=budget, problems=ids, executor=executor, progress=False
            )
            best = min(best, time.perf_counter() - start)
    return best


def _warm(workers: int) -> None:
    """Has every worker process import tracesynth, so no timed task pays for it."""

    @ray.remote
    def imported() -> int:
        import tracesynth  # noqa: F401

        return os.getpid()

    pids: set[int] = set()
    while len(pids) < workers:
        pids |= set(ray.get([imported.remote() for _ in range(4 * workers)]))


def _null_tasks(count: int) -> float:
    """Tasks per second of tasks that do nothing, each waited for as the executor waits."""

    @ray.remote
    def nothing() -> list:
        return []

    start = time.perf_counter()
    running = [nothing.remote() for _ in range(min(count, 64))]
    submitted = len(running)
    while running:
        ready, running = ray.wait(running, num_returns=1)
        ray.get(ready)
        if submitted < count:
            running.append(nothing.remote())
            submitted += 1
    return count / (time.perf_counter() - start)


def measure_ray(workers: int, batches: list[int], problems: int, budget: int, repeats: int) -> dict:
    """On a fresh local cluster of ``workers`` processes: the sweep's seconds per batch size
    and the null-task rate."""
    from tracesynth.executors import RayExecutor

    ray.init(address="local", num_cpus=workers, include_dashboard=False, log_to_driver=False)
    try:
        _warm(workers)
        seconds = {b: sweep(problems, budget, repeats, RayExecutor(batch=b)) for b in batches}
        return {"seconds": seconds, "null_tasks_per_s": _null_tasks(NULL_TASKS)}
    finally:
        ray.shutdown()


def measure_writer(rows: int) -> float:
    """Rows per second through ``ResultsWriter.append``, each row a distinct unit's."""
    with tempfile.TemporaryDirectory() as tmp:
        template = tracesynth.bench(
            tracesynth.Dataset.standard(),
            ["baseline"],
            Path(tmp) / "one.jsonl",
            budget=100,
            problems=["d6-000"],
            progress=False,
        )[0]
        distinct = [template | {"problem": f"w{i:06}"} for i in range(rows)]
        with ResultsWriter(Path(tmp) / "rows.jsonl") as writer:
            start = time.perf_counter()
            for row in distinct:
                writer.append(row)
            return rows / (time.perf_counter() - start)


def in_child(words: list[str], threads: int | None = None) -> dict:
    """Runs this script's ``--child`` measurement ``words`` in a new process."""
    env = dict(os.environ)
    if threads is not None:
        env["RAYON_NUM_THREADS"] = str(threads)
    done = subprocess.run(
        [sys.executable, __file__, "--child", *words],
        capture_output=True,
        text=True,
        env=env,
        timeout=1800,
        check=False,
    )
    if done.returncode != 0:
        raise SystemExit(f"bench_ray: {' '.join(words)} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def child(words: list[str]) -> dict:
    kind, problems, budget, repeats = words[0], int(words[1]), int(words[2]), int(words[3])
    if kind == "local":
        return {"seconds": sweep(problems, budget, repeats)}
    workers, batches = int(words[4]), [int(b) for b in words[5].split(",")]
    return measure_ray(workers, batches, problems, budget, repeats)


def measure(plan: dict) -> dict:
    """Every measurement of ``plan``, as the results file records them."""
    problems, budget = plan["problems"], plan["budget"]
    sizes = [str(problems), str(budget), str(plan["repeats"])]
    rows = []
    for workers in plan["workers"]:
        local = in_child(["local", *sizes], threads=workers)
        rows.append({"executor": "local", "workers": workers, "batch": None, **local})
    null_tasks = {}
    for workers in plan["workers"]:
        batches = ",".join(str(b) for b in plan["batches"])
        got = in_child(["ray", *sizes, str(workers), batches])
        null_tasks[str(workers)] = got["null_tasks_per_s"]
        for batch, seconds in got["seconds"].items():
            rows.append(
                {"executor": "ray", "workers": workers, "batch": int(batch), "seconds": seconds}
            )
    return {
        "units": problems * len(CONFIGS),
        "configs": CONFIGS,
        "budget": budget,
        "repeats": plan["repeats"],
        "rows": rows,
        "null_tasks_per_s": null_tasks,
        "writer_rows_per_s": measure_writer(WRITER_ROWS),
    }


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--child"]:
        print(json.dumps(child(argv[1:])))
        return 0
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a small sweep, for a test")
    parser.add_argument("--json", type=Path, help="write the results file here")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    versions = {"tracesynth": tracesynth.__version__, "ray": ray.__version__}
    results = {"machine": machine(versions, command())}
    results |= measure(QUICK if args.quick else FULL)
    results["machine"]["load_average_end"] = load_average()
    results["total_seconds"] = time.perf_counter() - start
    print(docs_tables.ray_table(results))
    print(f"total {results['total_seconds']:.1f} s")
    if args.json:
        write_json(args.json, results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
