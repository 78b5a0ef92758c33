"""``tracesynth leaps run | report``: the LEAPS / KAREL-HARD task suite measured into a
resumable JSONL file, and its table (``--page FILE`` fills a results page's leaps section)."""

from __future__ import annotations

import argparse

from tracesynth.cli.common import natural
from tracesynth.karel import leaps, leaps_suite


def _cmd_leaps_run(args: argparse.Namespace) -> int:
    rows = leaps_suite.run(
        args.out,
        tasks=args.tasks or leaps_suite.PAPER_TASKS,
        time_limit=args.time_limit,
        ppo_steps=args.ppo_steps,
        ppo_episodes=args.ppo_episodes,
        seed=args.seed,
    )
    print(leaps_suite.report(rows), end="")
    return 0


def _cmd_leaps_report(args: argparse.Namespace) -> int:
    if args.page:
        print(f"wrote {leaps_suite.update_readme(args.results, args.page)}")
        return 0
    print(leaps_suite.report(leaps_suite.read_rows(args.results)), end="")
    return 0


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not 0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"expected a number of seconds above 0, got {text!r}")
    return value


def add_commands(commands) -> None:
    leaps_cmd = commands.add_parser(
        "leaps",
        help="the LEAPS / KAREL-HARD task suite: demos -> program, beside PPO and published",
        description="The programmatic-RL task suite of prog_policies (LEAPS and KAREL-HARD).",
    )
    sub = leaps_cmd.add_subparsers(dest="leaps_command", required=True, metavar="COMMAND")
    run = sub.add_parser(
        "run",
        help="measure tasks into a resumable JSONL file and print the table",
        description="Per task: the expert, the program synthesized from 5 expert demos, PPO, "
        "on 1,000 fresh instances (the programs also on worlds with twice the sides); "
        "appends rows to OUT and resumes a file that holds some.",
    )
    run.add_argument("--out", required=True, help="the results file (JSONL)")
    run.add_argument("--tasks", nargs="+", choices=leaps.TASKS, help="default: the paper's 10")
    run.add_argument(
        "--time-limit",
        type=_positive_seconds,
        default=60.0,
        help="seconds of search per task (default 60)",
    )
    run.add_argument(
        "--ppo-steps",
        type=natural,
        default=100_000,
        help="PPO training steps per task, 0 for none (default 100,000)",
    )
    run.add_argument(
        "--ppo-episodes",
        type=natural,
        default=100,
        help="fresh instances PPO is scored on (default 100)",
    )
    run.add_argument("--seed", type=natural, default=0, help="demo and PPO seed (default 0)")
    run.set_defaults(func=_cmd_leaps_run)
    report = sub.add_parser(
        "report",
        help="the table of a results file",
        description="Prints the table, or writes it into a results page.",
    )
    report.add_argument("results", help="a results file of `tracesynth leaps run`")
    report.add_argument(
        "--page",
        "--readme",
        dest="page",
        metavar="FILE",
        help="replace the leaps section of FILE (a results page such as docs/results.md; "
        "--readme is its earlier name) instead",
    )
    report.set_defaults(func=_cmd_leaps_report)
