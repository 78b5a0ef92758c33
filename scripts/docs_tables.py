"""The measured tables of the docs pages, each rendered from the results file its benchmark
wrote, so that no page holds a pasted number.

A page marks such a table as ``docs/results.md`` marks its own: between
``<!-- NAME report: begin (COMMAND) -->`` and ``<!-- NAME report: end -->``, where ``NAME`` is
the stem of the results file (``results/NAME.json``, or ``.jsonl`` for a file that collects
one row per run) and ``COMMAND`` is the line that fills the table in again:

    python scripts/docs_tables.py results/karel-interpreter.json                  # print it
    python scripts/docs_tables.py results/karel-interpreter.json --page docs/performance.md

:data:`SECTIONS` says which page each results file fills and which function renders it. The
benchmarks that write the files (``bench_karel.py``, ``bench_search.py``, ``bench_env.py`` and
``bench_robotball.py`` with ``--json``; ``tracesynth demo --json``) print their results through
the same functions. Every table opens with the record of where it was measured, the load
average above all: the machine these ran on is shared, so absolute rates fall with its load;
a ratio against a baseline measured in the same run moves less, unless load hits the two
sides unequally (the Python Karel oracles lose more to it than tracesynth does).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path

from tracesynth.results import read_jsonl, replace_section


def ratio(a: float | None, b: float | None) -> str:
    """``a / b`` as a factor, ``-`` when either is missing."""
    if not (a and b):
        return "-"
    return f"{a / b:.1f}x" if a >= b else f"{a / b:.3f}x"


def provenance(machine: dict) -> str:
    """Where, when and under what load a run measured, as one sentence."""
    load = ", ".join(f"{x:.2f}" for x in machine["load_average"])
    end = machine.get("load_average_end")
    after = "" if end is None else f" (at its end: {', '.join(f'{x:.2f}' for x in end)})"
    versions = ", ".join(f"{k} {v}" for k, v in machine["versions"].items())
    return (
        f"Measured {machine['date']} by `{machine['command']}` on {machine['cpu_count']} cores "
        f"({machine['cpu']}), Python {machine['python']}, {versions}; load average "
        f"{load} over 1, 5 and 15 minutes as the run started{after}."
    )


def env_tables(results: dict) -> str:
    """An env benchmark's two tables: one env per row (against the baseline env under the same
    wrapping, and unwrapped against wrapped), then N envs in lockstep (against a
    ``SyncVectorEnv`` over each env)."""
    ours, baseline = results["ours"], results["baseline"]
    lines = [provenance(results["machine"]), "", f"{results['seconds']:g} s per row.", ""]
    base = {(r["env_id"], r["wrapped"]): r["steps_per_s"] for r in results["single"]}
    lines += [
        f"| single env | us/step | steps/s | vs {baseline} (same wrapping) | vs wrapped |",
        "|---|---:|---:|---:|---:|",
    ]
    for r in results["single"]:
        rate = r["steps_per_s"]
        vs_base = ratio(rate, base.get((baseline, r["wrapped"]))) if r["env_id"] == ours else "-"
        vs_wrapped = "-" if r["wrapped"] else ratio(rate, base[(r["env_id"], True)])
        lines.append(
            f"| `{r['env']}` | {1e6 / rate:.2f} | {rate:,.0f} | {vs_base} | {vs_wrapped} |"
        )
    vec = {(r["env"], r["num_envs"]): r["steps_per_s"] for r in results["vector"]}
    sync_ours, sync_base = f"SyncVectorEnv({ours})", f"SyncVectorEnv({baseline})"
    lines += [
        "",
        f"| N | vector env | env steps/s | us/env step | vs {sync_ours} | vs {sync_base} |",
        "|---:|---|---:|---:|---:|---:|",
    ]
    for (name, n), rate in vec.items():
        vs_ours = ratio(rate, vec.get((sync_ours, n))) if name != sync_ours else "-"
        vs_base = ratio(rate, vec.get((sync_base, n))) if name != sync_base else "-"
        lines.append(f"| {n} | {name} | {rate:,.0f} | {1e6 / rate:.3f} | {vs_ours} | {vs_base} |")
    lines += [f"\nSkipped: {line}." for line in results["skipped"]]
    return "\n".join(lines) + "\n"


def interpreter_table(results: dict) -> str:
    """Karel interpreters' primitive actions per second on the shared workloads, each against
    the baseline its row names."""
    rates = {(r["workload"], r["interpreter"]): r["actions_per_s"] for r in results["rows"]}
    lines = [
        provenance(results["machine"]),
        "",
        f"Workloads of {results['pairs']} random programs (max depth {results['max_depth']}) "
        f"on 8x8 worlds, each with at least {results['min_actions']} actions; actions per "
        f"second at the median pass, at least {results['min_seconds']:g} s of passes per "
        "Python row.",
        "",
        "| workload | interpreter | actions/s | vs baseline |",
        "|---|---|---:|---:|",
    ]
    for r in results["rows"]:
        vs = (
            "baseline" if r["vs"] is None else f"{r['actions_per_s'] / rates[tuple(r['vs'])]:,.0f}x"
        )
        lines.append(f"| {r['workload']} | {r['interpreter']} | {r['actions_per_s']:,.0f} | {vs} |")
    return "\n".join(lines) + "\n"


def search_table(results: dict) -> str:
    """The search benchmark's candidates per second per configuration, against the exact
    baseline's in the same run."""
    rows = results["rows"]
    base = next((r["candidates_per_s"] for r in rows if r["configuration"] == "baseline"), None)
    lines = [
        provenance(results["machine"]),
        "",
        f"criterion `{' '.join(results['criterion_args'])}`; the median of its samples.",
        "",
        "| configuration | candidates per run | candidates/s | vs `baseline` |",
        "|---|---:|---:|---:|",
    ]
    for r in rows:
        rate = r["candidates_per_s"]
        lines.append(
            f"| `{r['configuration']}` | {r['candidates']:,} | {_short(rate)} | "
            f"{ratio(rate, base)} |"
        )
    return "\n".join(lines) + "\n"


def _short(rate: float) -> str:
    return f"{rate / 1e6:.2f}M" if rate >= 1e6 else f"{rate / 1e3:.0f}k"


def demo_table(rows: list[dict]) -> str:
    """``tracesynth demo --json`` runs, one per row: the demos, the program found and both
    policies' success on the same fresh episodes; then, per row, its training, episodes,
    synthesis time and where it was measured."""
    lines = [
        "| task | demonstrator | demos (succeeded) | program found | success: program "
        "| success: demonstrator |",
        "|---|---|---:|---|---:|---:|",
    ]
    for r in rows:
        who = r["policy"] if r["training"] is None else _agent(r)
        program = "none" if r["program"] is None else f"`{r['program']}`"
        lines.append(
            f"| `{r['task']}` | {who} | {r['demos']} ({r['succeeded']}) | {program} | "
            f"{_rate(r['program_success'])} | {_rate(r['demonstrator_success'])} |"
        )
    lines.append("")
    for i, r in enumerate(rows, 1):
        t = r["training"]
        trained = (
            "" if t is None else f"agent imported, built and trained in {t['seconds']:.1f} s; "
        )
        took = r["synthesis_seconds"]
        synthesis = "no synthesis" if took is None else f"synthesis {took:.2f} s"
        lines.append(
            f"- Row {i}: {trained}{r['episodes']} fresh episodes from seed {r['eval_seed']:,}; "
            f"{synthesis}. {provenance(r['machine'])}"
        )
    return "\n".join(lines) + "\n"


def _agent(row: dict) -> str:
    t = row["training"]
    return f"{row['policy'].upper()}, {t['steps']:,} steps, {t['torch_threads']} torch thread(s)"


def _rate(success: float | None) -> str:
    return "-" if success is None else f"{success:.2f}"


# The sweep the Ray page projects to, from the rates measured here (docs/ray.md).
SWEEP_UNITS, SWEEP_NODES, CORES_PER_NODE = 100_000, 100, 2


def ray_table(results: dict) -> str:
    """The same sweep run locally and on Ray: units per second, per worker process, and Ray's
    cost per unit over the local run with as many workers; then the null-task and writer
    rates, and the projection of a large sweep that follows from them."""
    units, rows = results["units"], results["rows"]
    local = {r["workers"]: r["seconds"] for r in rows if r["executor"] == "local"}
    lines = [
        provenance(results["machine"]),
        "",
        f"{units} units: the first {units // len(results['configs'])} problems of the standard "
        f"Karel set under {', '.join(f'`{c}`' for c in results['configs'])}, budget "
        f"{results['budget']:,}; each time the best of {results['repeats']} runs.",
        "",
        "| executor | worker processes | batch | seconds | units/s | units/s per worker "
        "| overhead per unit per worker |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        rate = units / r["seconds"]
        over = "-" if r["batch"] is None else f"{_overhead(r, local, units) * 1e3:.2f} ms"
        lines.append(
            f"| {r['executor']} | {r['workers']} | {r['batch'] or '-'} | {r['seconds']:.2f} "
            f"| {rate:,.0f} | {rate / r['workers']:,.0f} | {over} |"
        )
    return "\n".join(lines + ["", *_projection(results, local)]) + "\n"


def _overhead(row: dict, local: dict, units: int) -> float:
    """Ray's worker-seconds per unit over the local run's with as many workers."""
    return (row["seconds"] - local[row["workers"]]) * row["workers"] / units


def _projection(results: dict, local: dict) -> list[str]:
    """The wall time of a sweep of SWEEP_UNITS on SWEEP_NODES, term by term."""
    units, rows = results["units"], results["rows"]
    most = max(r["workers"] for r in rows if r["executor"] == "ray")
    ray_rows = [r for r in rows if r["executor"] == "ray" and r["workers"] == most]
    best = min(ray_rows, key=lambda r: r["seconds"])
    unit = local[1] / units
    over = max(0.0, _overhead(best, local, units))
    tasks = results["null_tasks_per_s"][str(most)]
    writer = results["writer_rows_per_s"]
    workers = SWEEP_NODES * CORES_PER_NODE
    compute = SWEEP_UNITS * (unit + over) / workers
    driver = SWEEP_UNITS / (best["batch"] * tasks)
    written = SWEEP_UNITS / writer
    terms = {"the workers": compute, "the driver's task loop": driver, "the one writer": written}
    bound = max(terms, key=lambda k: terms[k])
    return [
        f"Fastest batch with {most} worker process(es): {best['batch']}. Tasks that do nothing "
        f"run at {tasks:,.0f}/s through one driver; the writer appends {writer:,.0f} rows/s.",
        "",
        f"Projection: {SWEEP_UNITS:,} such units on {SWEEP_NODES} nodes of {CORES_PER_NODE} "
        f"cores ({workers} worker processes), batch {best['batch']}: the workers need "
        f"N·(t + o)/P = {SWEEP_UNITS:,}·({unit * 1e3:.2f} + {over * 1e3:.2f} ms)/{workers} "
        f"= {compute:.1f} s, the driver's loop N/(b·r) = {SWEEP_UNITS:,}/({best['batch']}·"
        f"{tasks:,.0f}/s) = {driver:.1f} s, the writer N/w = {written:.1f} s; the wall time "
        f"is about the largest, {terms[bound]:.1f} s, bound by {bound}.",
    ]


# Results file stem -> (the page its table is on, the function that renders it).
SECTIONS: dict[str, tuple[str, Callable]] = {
    "karel-interpreter": ("docs/performance.md", interpreter_table),
    "search-speed": ("docs/synthesis.md", search_table),
    "karel-env": ("docs/envs.md", env_tables),
    "karel-demos": ("docs/envs.md", demo_table),
    "robotball-env": ("docs/robotball.md", env_tables),
    "robotball-demos": ("docs/robotball.md", demo_table),
    "ray-throughput": ("docs/ray.md", ray_table),
}


def section(results: str | Path) -> str:
    """The section a results file fills: its name without ``.json`` or ``.jsonl``."""
    name = Path(results).name.removesuffix(".jsonl").removesuffix(".json")
    if name not in SECTIONS:
        raise ValueError(f"{results}: not a docs table's results file ({', '.join(SECTIONS)})")
    return name


def markers(name: str) -> tuple[str, str]:
    """The markers around section ``name`` on its page."""
    suffix = ".jsonl" if SECTIONS[name][1] is demo_table else ".json"
    command = f"python scripts/docs_tables.py results/{name}{suffix} --page {SECTIONS[name][0]}"
    return f"<!-- {name} report: begin ({command}) -->", f"<!-- {name} report: end -->"


def render(results: str | Path) -> str:
    """The table of a results file."""
    path = Path(results)
    data = read_jsonl(path) if path.suffix == ".jsonl" else json.loads(path.read_text())
    return SECTIONS[section(path)][1](data)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path, help="a results file: results/NAME.json(l)")
    parser.add_argument("--page", type=Path, help="fill the table between the page's markers")
    args = parser.parse_args(argv)
    try:
        table = render(args.results)
        if args.page:
            replace_section(args.page, *markers(section(args.results)), table)
            print(f"wrote {args.page}")
        else:
            sys.stdout.write(table)
    except (OSError, ValueError) as e:
        raise SystemExit(f"docs_tables: {e}") from None
    except KeyError as e:
        raise SystemExit(
            f"docs_tables: {args.results} has no {e}: not what its bench wrote"
        ) from None
    return 0


if __name__ == "__main__":
    sys.exit(main())
