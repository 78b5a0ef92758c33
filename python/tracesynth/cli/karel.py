"""``tracesynth karel run | parse | world``: the Karel world from the command line. ``run``
with no arguments runs the embedded example below, offline."""

from __future__ import annotations

import argparse
import json

from tracesynth import karel
from tracesynth.cli.common import random_world_flags, read_text

DEFAULT_PROGRAM = "WHILE(frontIsClear, (move; IF(markersPresent, pickMarker)))"
DEFAULT_WORLD = """\
########
#>.o.2.#
#......#
########
"""


def _world(args: argparse.Namespace) -> karel.World:
    if args.world is not None:
        text = read_text(args.world)
        if text.lstrip().startswith("{"):
            return karel.World.from_json(text)
        return karel.World.from_ascii(text)
    if args.random:
        return karel.World.random(
            args.rows,
            args.cols,
            wall_prob=args.wall_prob,
            markers=tuple(args.markers),
            seed=args.seed,
        )
    return karel.World.from_ascii(DEFAULT_WORLD)


def _cmd_run(args: argparse.Namespace) -> int:
    program = karel.parse(read_text(args.program), grammar=args.grammar)
    world = _world(args)
    execution = karel.run(program, world, semantics=args.semantics, trace=True)
    if args.json:
        print(
            json.dumps(
                {
                    "program": str(program),
                    "grammar": program.grammar,
                    "semantics": args.semantics,
                    "outcome": execution.outcome,
                    "reason": execution.reason,
                    "actions": execution.actions,
                    "condition_checks": execution.condition_checks,
                    "trace": [json.loads(w.to_json()) for w in execution.trace],
                },
                indent=2,
            )
        )
        return 0
    print(f"program:   {program}")
    print(f"grammar:   {program.grammar}    semantics: {args.semantics}")
    for step, state in enumerate(execution.trace):
        label = "initial state" if step == 0 else f"state {step}"
        print(f"\n-- {label} --")
        print(state.to_ascii(), end="")
    reason = f" ({execution.reason})" if execution.reason else ""
    print(
        f"\noutcome: {execution.outcome}{reason}; {execution.actions} actions, "
        f"{execution.condition_checks} condition checks, {len(execution.trace)} trace states"
    )
    return 0


def _cmd_parse(args: argparse.Namespace) -> int:
    program = karel.parse(read_text(args.program), grammar=args.grammar)
    print(program.to_tokens() if args.to == "tokens" else str(program))
    return 0


def _cmd_world(args: argparse.Namespace) -> int:
    world = karel.World.random(
        args.rows, args.cols, wall_prob=args.wall_prob, markers=tuple(args.markers), seed=args.seed
    )
    print(world.to_json() if args.json else world.to_ascii(), end="\n" if args.json else "")
    return 0


def add_commands(commands) -> None:
    karel_cmd = commands.add_parser(
        "karel", help="the Karel world: run, parse, make worlds", description="The Karel world."
    )
    karel_sub = karel_cmd.add_subparsers(dest="karel_command", required=True, metavar="COMMAND")

    run = karel_sub.add_parser(
        "run",
        help="run a program on a world and print the trace",
        description="Parse a Karel program, run it on a world and print the trace "
        "(the initial state, then a snapshot after each action that changed it). "
        "Without arguments, runs an embedded example.",
    )
    run.add_argument(
        "--program",
        default=DEFAULT_PROGRAM,
        help="program text, @FILE or - for stdin (default: an embedded example)",
    )
    run.add_argument("--grammar", default="thesis", choices=karel.GRAMMARS)
    run.add_argument("--semantics", default="thesis", choices=karel.SEMANTICS)
    run.add_argument("--world", help="world as ASCII or JSON text, @FILE or - (default: embedded)")
    run.add_argument("--random", action="store_true", help="use a seeded random world instead")
    run.add_argument("--json", action="store_true", help="print the result as JSON")
    random_world_flags(run)
    run.set_defaults(func=_cmd_run)

    parse = karel_sub.add_parser(
        "parse",
        help="check a program and print it in either syntax",
        description="Parse a program (thesis syntax or DEF run m( ... m) token syntax) "
        "and print it.",
    )
    parse.add_argument("program", help="program text, @FILE or - for stdin")
    parse.add_argument("--grammar", default="thesis", choices=karel.GRAMMARS)
    parse.add_argument("--to", default="thesis", choices=("thesis", "tokens"))
    parse.set_defaults(func=_cmd_parse)

    world = karel_sub.add_parser(
        "world", help="print a seeded random world", description="Print a seeded random world."
    )
    random_world_flags(world)
    world.add_argument("--json", action="store_true", help="print JSON instead of ASCII")
    world.set_defaults(func=_cmd_world)
