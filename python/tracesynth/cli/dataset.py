"""``tracesynth dataset generate | import-thesis | karel-package | check``: benchmark sets in
the versioned JSON format, of either domain."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from tracesynth import karel
from tracesynth._core import Dataset, GridDataset
from tracesynth.cli.common import (
    ACTIONS,
    DEPTHS,
    DOMAINS,
    GRID,
    SHIPPED,
    load,
    max_size,
    natural,
    random_world_flags,
)


def _cmd_dataset_generate(args: argparse.Namespace) -> int:
    shared = dict(
        depths=args.depths or DEPTHS[args.domain],
        per_depth=args.per_depth,
        worlds=args.worlds,
        held_out=args.held_out,
        seed=args.seed,
        max_attempts=args.max_attempts,
        progress=not args.quiet,
    )
    if args.domain == GRID:
        data: Dataset | GridDataset = GridDataset.generate(
            **shared,
            sizes=tuple(args.sizes),
            max_actions=args.max_actions,
            carry=not args.no_carry,
            max_size=max_size(args.max_size, GRID, 0),
        )
    else:
        data = Dataset.generate(
            **shared,
            rows=args.rows,
            cols=args.cols,
            wall_prob=args.wall_prob,
            markers=tuple(args.markers),
            bag=args.bag,
            actions=args.actions,
            pick_then_drop=not args.no_pick_then_drop,
            fill_without_pick_then_drop=not args.no_fill,
            max_size=max_size(args.max_size, "karel", 0),
            grammar=args.grammar,
            semantics=args.semantics,
        )
    data.save(args.out)
    print(f"wrote {len(data)} {args.domain} problems to {args.out}")
    return 0


def _cmd_dataset_import_thesis(args: argparse.Namespace) -> int:
    from tracesynth.karel.thesis_import import convert

    doc, left_out = convert(args.jls)
    data = Dataset.from_json(json.dumps(doc))
    data.save(args.out)
    for reason in left_out:
        print(f"tracesynth: warning: {reason}", file=sys.stderr)
    print(f"wrote {len(data)} problems to {args.out}")
    if left_out:
        print(
            f"{len(left_out)} of {len(data) + len(left_out)} problems could not be represented "
            "and are left out (the warnings above; the file's source.notes lists them)"
        )
    return 0


def _cmd_dataset_karel_package(args: argparse.Namespace) -> int:
    from tracesynth.karel import package_set

    try:
        doc = package_set.generate(
            args.kind, args.count, args.seed, max_draws=args.max_draws, progress=not args.quiet
        )
    except ImportError as e:
        raise ValueError(str(e)) from e
    data = Dataset.from_json(json.dumps(doc))
    data.save(args.out)
    print(f"wrote {len(data)} {args.kind} problems to {args.out} ({doc['source']['notes'][0]})")
    return 0


def _cmd_dataset_check(args: argparse.Namespace) -> int:
    shipped = args.path in Dataset.SHIPPED
    data = Dataset.named(args.path) if shipped else load(args.path, None)[1]
    depths: dict[int, int] = {}
    for i in range(len(data)):
        depths[data[i].depth] = depths.get(data[i].depth, 0) + 1
    per_depth = ", ".join(f"depth {d}: {n}" for d, n in sorted(depths.items()))
    print(f"{args.path}: {len(data)} valid problems ({per_depth})")
    return 0


def add_commands(commands) -> None:
    dataset = commands.add_parser(
        "dataset",
        help="benchmark datasets: generate, import-thesis, karel-package, check",
        description="Karel benchmark datasets in the versioned JSON format "
        "(envs/karel/dataset.schema.json).",
    )
    dataset_sub = dataset.add_subparsers(dest="dataset_command", required=True, metavar="COMMAND")
    generate = dataset_sub.add_parser(
        "generate",
        help="generate a dataset with the thesis' generator",
        description="Draw programs of each target depth uniformly (at most --max-size nodes), "
        "run them on random worlds, keep those that pass the filters (Karel: a pick-then-drop "
        "on some world and, for each action target, at least that many actions on some world; "
        "robotball-grid: every world changes, at "
        "most --max-actions changes per world, a grab-carry-drop on some world), deduplicate, "
        "and add held-out worlds. Seeded and deterministic; the defaults make the shipped "
        "standard set of the domain.",
    )
    generate.add_argument("--out", type=Path, required=True, help="the dataset file to write")
    generate.add_argument("--quiet", action="store_true", help="no progress bar")
    generate.add_argument(
        "--domain", choices=DOMAINS, default="karel", help="the domain (default karel)"
    )
    generate.add_argument(
        "--depths",
        type=natural,
        nargs="+",
        help="target depths, a leaf at depth 1 as the thesis counts (karel 6 7 8, grid 7 8 9)",
    )
    generate.add_argument("--per-depth", type=natural, default=50, help="problems per depth (50)")
    generate.add_argument(
        "--worlds", type=natural, default=5, help="worlds per problem (default 5)"
    )
    generate.add_argument("--held-out", type=natural, default=5, help="held-out worlds (default 5)")
    generate.add_argument("--bag", type=natural, default=0, help="markers in the bag (default 0)")
    generate.add_argument(
        "--actions",
        type=natural,
        nargs="+",
        default=ACTIONS,
        help="action targets; each depth's problems are shared among them, each with at least "
        f"that many actions on some world (default {' '.join(map(str, ACTIONS))})",
    )
    generate.add_argument(
        "--no-pick-then-drop", action="store_true", help="drop the pick-then-drop filter"
    )
    generate.add_argument(
        "--no-fill",
        action="store_true",
        help="fail, instead of filling a target's share with programs that pass every filter "
        "but the pick-then-drop, when --max-attempts give too few",
    )
    generate.add_argument(
        "--max-size", type=natural, help="most program nodes (karel 12, robotball-grid 18)"
    )
    generate.add_argument(
        "--sizes",
        type=natural,
        nargs=2,
        default=(4, 8),
        metavar=("MIN", "MAX"),
        help="robotball-grid: grid sides (default 4 8)",
    )
    generate.add_argument(
        "--max-actions",
        type=natural,
        default=20,
        help="robotball-grid: most changes per world (20)",
    )
    generate.add_argument(
        "--no-carry", action="store_true", help="robotball-grid: drop the carry filter"
    )
    generate.add_argument(
        "--max-attempts",
        type=natural,
        default=2_000_000,
        help="attempts per depth and action target (2000000)",
    )
    generate.add_argument("--grammar", default="thesis", choices=karel.GRAMMARS)
    generate.add_argument("--semantics", default="thesis", choices=karel.SEMANTICS)
    random_world_flags(generate)
    generate.set_defaults(func=_cmd_dataset_generate)
    import_thesis = dataset_sub.add_parser(
        "import-thesis",
        help="convert the thesis' own Karel set from its Julia file",
        description="Read the thesis' karel_dataset_experiments.jls (Julia's Serialization "
        "format), convert its programs and worlds, check that every reference program "
        "reproduces its traces, and write the dataset atomically (the shipped "
        "envs/karel/thesis-benchmark.json is this command's output). Problems that cannot be "
        "represented are left out with a warning, and listed in the file's source.notes.",
    )
    import_thesis.add_argument("jls", type=Path, help="the thesis' .jls file")
    import_thesis.add_argument("--out", type=Path, required=True, help="the dataset to write")
    import_thesis.set_defaults(func=_cmd_dataset_import_thesis)
    package = dataset_sub.add_parser(
        "karel-package",
        help="draw Karel problems the way PyPI karel 1.3.0 draws them",
        description="Draw programs with PyPI karel 1.3.0's random_code (shallow: "
        "stmt_max_depth=3; deep: stmt_max_depth=5 and at least 22 tokens; REPEAT counts 1-5) "
        "and 10 worlds each with its random_world (8x8 with the border, wall ratio 0.1, marker "
        "ratio 0.15; 5 demonstrations, 5 held out), record the traces with its interpreter "
        "(call limit 50), keep programs that change at least 3 of the 5 demonstrations and one "
        "by at least 3 states, and write the dataset atomically (grammar and semantics "
        "'karel'). Seeded and deterministic: the shipped envs/karel/karel-package-shallow.json "
        "and karel-package-deep.json are its output with the seeds in their source field. "
        "Needs karel: pip install --no-deps karel==1.3.0 (tests/ORACLES.md).",
    )
    package.add_argument("--kind", choices=("shallow", "deep"), required=True, help="the set")
    package.add_argument("--count", type=natural, default=60, help="problems (default 60)")
    package.add_argument("--seed", type=natural, required=True, help="the numpy RandomState seed")
    package.add_argument(
        "--max-draws", type=natural, help="most programs drawn (default 20000 per problem)"
    )
    package.add_argument("--out", type=Path, required=True, help="the dataset to write")
    package.add_argument("--quiet", action="store_true", help="no progress bar")
    package.set_defaults(func=_cmd_dataset_karel_package)
    check = dataset_sub.add_parser(
        "check",
        help="validate a dataset and summarise it",
        description="Read a dataset, check every problem (the error names the problem and "
        "field) and print how many problems it has per depth.",
    )
    check.add_argument("path", help=f"a dataset file, or a shipped set: {SHIPPED}")
    check.set_defaults(func=_cmd_dataset_check)
