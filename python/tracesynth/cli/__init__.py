"""The ``tracesynth`` command line (also ``python -m tracesynth``), one module per command
group:

- ``tracesynth karel run | parse | world`` (:mod:`tracesynth.cli.karel`) runs a Karel program
  on a world and prints the trace (with no arguments, the embedded example, offline), converts
  between the thesis syntax and the token syntax, and prints a seeded random world.
- ``tracesynth dataset generate | import-thesis | karel-package | check``
  (:mod:`tracesynth.cli.dataset`) makes a benchmark set with the thesis' generator
  (``--domain robotball-grid`` for the robot-and-ball grid), converts the thesis' own set from
  its Julia file, draws problems as PyPI ``karel`` 1.3.0 draws them, and validates one.
- ``tracesynth bench run | report`` (:mod:`tracesynth.cli.bench`) runs configurations over a
  dataset of either domain into a resumable JSONL file, and reports one.
- ``tracesynth prior prompt | sample | build`` (:mod:`tracesynth.cli.prior`) makes HYSYNTH
  priors from an LLM.
- ``tracesynth leaps run | report`` (:mod:`tracesynth.cli.leaps`) measures the LEAPS /
  KAREL-HARD task suite.
- ``tracesynth demo`` (:mod:`tracesynth.cli.demo`) runs the whole loop in ``KarelDemo-v0`` or
  ``RobotBall-v0``: demos, synthesis, transfer.

A bad value is a usage error or ``tracesynth: error: ...`` with exit status 2, never a
traceback.
"""

from __future__ import annotations

import argparse
import sys

from tracesynth._core import __version__
from tracesynth.cli import bench, dataset, demo, karel, leaps, prior
from tracesynth.cli.common import file_domain, natural
from tracesynth.cli.karel import DEFAULT_PROGRAM, DEFAULT_WORLD
from tracesynth.executors import UnitsFailed


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tracesynth",
        description="Robot behaviour learned from demonstrations by program synthesis.",
    )
    parser.add_argument("--version", action="version", version=f"tracesynth {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for group in (karel, dataset, bench, prior, leaps, demo):
        group.add_commands(commands)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except BrokenPipeError:
        sys.stdout = None  # the reader left (e.g. `| head`): nothing more to print
        return 0
    except (ValueError, OSError, UnitsFailed) as error:
        print(f"tracesynth: error: {error}", file=sys.stderr)
        return 2


__all__ = ["DEFAULT_PROGRAM", "DEFAULT_WORLD", "build_parser", "file_domain", "main", "natural"]
