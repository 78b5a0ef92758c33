"""``tracesynth bench run | merge | report``: configurations over a dataset of any domain into
a resumable JSONL file (all of a sweep's units, or a slice of them for one job of many: a
shard, some problems), here or on a Ray cluster; the files of several such jobs merged into
one; and the report of one file or several (``--page FILE`` fills a results page between its
markers)."""

from __future__ import annotations

import argparse
import importlib.util
import sys
import warnings
from collections.abc import Callable
from pathlib import Path

import tracesynth
from tracesynth._core import configs
from tracesynth.cli.common import (
    BENCH_DOMAINS,
    GRID,
    MAX_DEPTH,
    SYGUS,
    bench_dataset,
    max_size,
    natural,
    positive,
    sygus_set,
)
from tracesynth.executors import RAY_MISSING, RayExecutor

# The thesis' rows, and those without a prior ('all' and 'prior-free'; the rows keyed by trace
# signatures are named one by one).
THESIS_ROWS = [n for n in configs() if "signatures" not in n]
PRIOR_FREE = [n for n in THESIS_ROWS if not n.startswith("hysynth")]


def _config_names(names: list[str], prior: str | Path | None) -> list[str]:
    out: list[str] = []
    for name in names:
        if name == "prior-free":
            out.extend(PRIOR_FREE)
        elif name == "all" and prior is None:
            raise ValueError(
                "'all' includes the HYSYNTH rows, which need a prior: add --prior-samples FILE "
                "(LLM answers) or --prior stand-in, or use 'prior-free'"
            )
        elif name == "all":
            out.extend(THESIS_ROWS)
        else:
            out.append(name)
    return out


def _dataset(args: argparse.Namespace):
    """``--dataset``, ``--domain`` and ``--semantics``: the domain and its problems (a
    folder is one of SyGuS files: the other domains' datasets are files)."""
    if args.dataset == SYGUS or args.domain == SYGUS or Path(args.dataset).is_dir():
        return SYGUS, sygus_set(args.dataset, args.semantics or "smtlib")
    if args.semantics is not None:
        raise ValueError("--semantics is SyGuS's: give --dataset sygus or --domain sygus")
    return bench_dataset(args.dataset, args.domain)


def _executor(args: argparse.Namespace) -> RayExecutor | None:
    """``--executor``, ``--address`` and ``--batch``: rayon here (``None``) or Ray."""
    if args.executor == "local":
        for flag, value in (("--address", args.address), ("--batch", args.batch)):
            if value is not None:
                raise ValueError(f"{flag} is Ray's: give --executor ray too")
        return None
    if importlib.util.find_spec("ray") is None:
        raise ValueError(RAY_MISSING)
    if args.batch is None:
        return RayExecutor(args.address)
    return RayExecutor(args.address, batch=args.batch)


def _warning_lines(run: Callable[[], int]) -> int:
    """Runs ``run`` and prints its warnings (a report's or merge's dropped duplicates) as the
    command line's own, ``tracesynth: warning: ...`` on stderr."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        status = run()
    for warning in caught:
        print(f"tracesynth: warning: {warning.message}", file=sys.stderr)
    return status


def _cmd_bench_run(args: argparse.Namespace) -> int:
    domain, data = _dataset(args)
    executor = _executor(args)
    if domain == GRID and args.prior_samples:
        raise ValueError(
            "LLM samples (--prior-samples) are Karel-only; on robotball-grid use --prior stand-in"
        )
    if args.tie_seeds and args.beam is None:
        raise ValueError("--tie-seeds orders the beam's ties: give --beam WIDTH too")
    for tie_seed in args.tie_seeds or [None]:
        rows = tracesynth.bench(
            data,
            _config_names(args.configs, args.prior or args.prior_samples),
            args.out,
            budget=args.budget,
            max_depth=args.max_depth or MAX_DEPTH[domain],
            max_size=max_size(args.max_size, domain, 1),
            time_limit=args.time_limit,
            beam=args.beam,
            tie_seed=tie_seed,
            cycle=args.cycle,
            max_states=args.max_states,
            equivalence=True if args.equivalence else None,
            prior=args.prior,
            prior_samples=args.prior_samples,
            stand_in_samples=args.stand_in_samples,
            stand_in_rate=args.stand_in_rate,
            seed=args.seed,
            shard=args.shard,
            problems=args.problems,
            executor=executor,
            progress=not args.quiet,
        )
    solved = sum(r["solved"] for r in rows)
    print(f"{len(rows)} rows in {args.out}, {solved} solved")
    return 0


def _cmd_bench_merge(args: argparse.Namespace) -> int:
    from tracesynth.merge import merge_files

    def run() -> int:
        held, written = merge_files(args.inputs, args.out)
        print(f"{held} rows in {args.out}, {written} of them written now")
        return 0

    return _warning_lines(run)


def _cmd_bench_report(args: argparse.Namespace) -> int:
    from tracesynth.report import update_readme, write_report

    def run() -> int:
        if args.page:
            print(f"wrote {update_readme(args.results, args.page, args.section)}")
            return 0
        for path in write_report(args.results, args.out):
            print(f"wrote {path}")
        return 0

    return _warning_lines(run)


def add_commands(commands) -> None:
    bench_cmd = commands.add_parser(
        "bench",
        help="run configurations over a dataset",
        description="Benchmark configurations over a dataset.",
    )
    bench_sub = bench_cmd.add_subparsers(dest="bench_command", required=True, metavar="COMMAND")
    run_bench = bench_sub.add_parser(
        "run",
        help="run configurations over a dataset into a JSONL file",
        description="Run each configuration on each problem, in parallel, appending one JSON "
        "row per (problem, configuration) to --out as it finishes. A rerun skips the rows the "
        "file holds, so an interrupted run resumes.",
    )
    run_bench.add_argument("--out", type=Path, required=True, help="the results file (JSONL)")
    run_bench.add_argument(
        "--dataset",
        default="standard",
        help="a dataset file (its domain is read from it), or a shipped set: 'standard' "
        "(default), 'thesis' (the thesis' own Karel set), 'karel-package-shallow' or "
        "'karel-package-deep' (drawn as PyPI karel 1.3.0 draws them), 'sygus' (the thesis' "
        "100 SyGuS string problems), or with --domain sygus a folder of .sl files",
    )
    run_bench.add_argument(
        "--domain",
        choices=BENCH_DOMAINS,
        help="the domain: of 'standard' (default karel), or the one a file must have",
    )
    run_bench.add_argument(
        "--semantics",
        choices=("smtlib", "thesis"),
        help="SyGuS only: the operators' meaning, SMT-LIB's (default) or the thesis' "
        "interpreter's (1-based positions, errors out of range)",
    )
    run_bench.add_argument(
        "--configs",
        nargs="+",
        default=["prior-free"],
        help="configuration names, 'prior-free' for the thesis' rows without a prior, or 'all' "
        "for all 13 of the thesis' rows",
    )
    run_bench.add_argument("--budget", type=natural, default=100_000, help="programs (100000)")
    run_bench.add_argument(
        "--max-depth",
        type=natural,
        help="max depth, a leaf at 1 (default karel 8, robotball-grid 9, sygus 8)",
    )
    run_bench.add_argument(
        "--max-size",
        type=natural,
        help="max nodes (default karel 12, robotball-grid 18, sygus 10000)",
    )
    run_bench.add_argument(
        "--time-limit", type=float, metavar="SECONDS", help="wall-clock limit per search"
    )
    run_bench.add_argument("--beam", type=natural, help="the thesis' shape beam of this width")
    run_bench.add_argument(
        "--tie-seeds",
        type=natural,
        nargs="+",
        metavar="SEED",
        help="with --beam: run once per seed of the order among shapes of equal bound "
        "(the thesis' order is arbitrary; default: seed 0)",
    )
    run_bench.add_argument("--cycle", type=natural, help="Probe's cycle length (thesis: 20000)")
    run_bench.add_argument(
        "--max-states", type=natural, help="use the first N intermediate states of each trace (RQ3)"
    )
    run_bench.add_argument(
        "--equivalence", action="store_true", help="turn observational equivalence on"
    )
    run_bench.add_argument(
        "--prior-samples",
        type=Path,
        metavar="FILE",
        help="the HYSYNTH rows' prior: LLM answers (JSONL of problem and completions, as "
        "'tracesynth prior sample' writes)",
    )
    run_bench.add_argument(
        "--prior",
        choices=("stand-in",),
        help="offline instead: the stand-in prior (random edits of the reference; not an LLM)",
    )
    run_bench.add_argument(
        "--stand-in-samples", type=natural, default=20, help="stand-in samples per problem (20)"
    )
    run_bench.add_argument(
        "--stand-in-rate", type=float, default=0.2, help="stand-in edit rate per node (0.2)"
    )
    run_bench.add_argument("--seed", type=natural, default=0, help="the stand-in prior's seed (0)")
    _slice_flags(run_bench)
    run_bench.add_argument("--quiet", action="store_true", help="no progress bar")
    run_bench.set_defaults(func=_cmd_bench_run)
    _add_merge(bench_sub)
    report = bench_sub.add_parser(
        "report",
        help="the thesis' tables and cactus plots from results files",
        description="Write report.md (every run, then the thesis' Tables 6.1-6.12 for the runs "
        "they name, and its SyGuS Tables 6.5, 6.6 and 6.11 for SyGuS rows) and cactus plots "
        "(PNG, needs matplotlib) from one results file or several, read as one.",
    )
    report.add_argument(
        "results",
        type=Path,
        nargs="+",
        help="results files of tracesynth bench run (plain or .gz), read as one: a unit's "
        "row seen twice counts once, with a warning; rows of a unit that disagree are refused",
    )
    report.add_argument("--out", type=Path, default=Path("report"), help="directory (report)")
    report.add_argument(
        "--page",
        "--readme",
        dest="page",
        type=Path,
        metavar="FILE",
        help="instead, put the side-by-side tables into FILE (a results page such as "
        "docs/results.md; --readme is its earlier name) between its bench-report markers",
    )
    report.add_argument(
        "--section",
        default="bench",
        help="with --page: which markers to fill, 'bench' (the thesis' tables, default), "
        "'sygus' (the thesis' SyGuS Tables 6.5, 6.6 and 6.11) or another name (a search "
        "table of the results: solved, steps, seconds, transfer and ratios to the exact and "
        "beam baselines)",
    )
    report.set_defaults(func=_cmd_bench_report)


def _slice_flags(run_bench: argparse.ArgumentParser) -> None:
    """``bench run``'s flags for running part of a sweep, or running it elsewhere."""
    run_bench.add_argument(
        "--shard",
        metavar="I/N",
        help="only shard I of N (such as 2/3) of the units, by a stable hash of each unit: "
        "N jobs with shards 1/N to N/N run the whole sweep once, to be merged with bench merge",
    )
    run_bench.add_argument(
        "--problems",
        nargs="+",
        metavar="ID",
        help="only these problems (ids as the dataset names them; SyGuS ids bare or "
        "SEMANTICS/ID); an unknown id is an error",
    )
    run_bench.add_argument(
        "--executor",
        choices=("local", "ray"),
        default="local",
        help="where units run: 'local' (threads here, default) or 'ray' (Ray tasks; rows "
        "come back to this process, the file's one writer; needs tracesynth[ray])",
    )
    run_bench.add_argument(
        "--address",
        metavar="ADDR",
        help="with --executor ray: the cluster's address ('auto', 'host:6379', "
        "'ray://host:10001'); default a local cluster started for the run",
    )
    run_bench.add_argument(
        "--batch",
        type=positive,
        metavar="K",
        help="with --executor ray: units per Ray task (default 8; more spreads Ray's "
        "per-task overhead over fast units)",
    )


def _add_merge(bench_sub) -> None:
    merge = bench_sub.add_parser(
        "merge",
        help="combine results files (the shards of a sweep) into one",
        description="Combine results files (plain or .gz) into --out, each unit once: rows "
        "of one unit that differ only in wall time are duplicates, dropped with a warning; "
        "rows of one unit that differ in anything else are refused, naming the unit and both "
        "files. --out is written row by row under its lock, like a run's file, and may be "
        "one of the inputs (its rows count first); a rerun of an interrupted merge completes it.",
    )
    merge.add_argument("inputs", type=Path, nargs="+", metavar="FILE", help="results files")
    merge.add_argument("--out", type=Path, required=True, help="the merged file (plain JSONL)")
    merge.set_defaults(func=_cmd_bench_merge)
