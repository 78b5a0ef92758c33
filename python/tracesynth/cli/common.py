"""What the command groups share: the domains and their defaults, argument types that make a
bad value a usage error, and reading a dataset by name or file."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from tracesynth._core import Dataset, GridDataset, SygusSet

GRID = "robotball-grid"
DOMAINS = ("karel", GRID)
# SyGuS is a benchmark of .sl files, not a dataset file: bench run reads it, generate does not.
SYGUS = "sygus"
BENCH_DOMAINS = (*DOMAINS, SYGUS)
# The most program nodes by domain when --max-size is not given: (generate, bench run). The
# grid grammar passes through three rules before any primitive, so its programs are larger.
# SyGuS's are the thesis code's search limits (HYSYNTH_julia's src/main.jl: depth 8, 10,000
# nodes, so that depth alone bounds a term).
MAX_SIZE = {"karel": (12, 12), GRID: (18, 18), SYGUS: (10_000, 10_000)}
# By domain, when not given: the depths generate draws (those of the standard set) and bench
# run's --max-depth. Depth counts as the thesis counts it (a leaf has depth 1); the grid's
# shallowest useful depth is 7 (at 6 it has only three-primitive sequences).
DEPTHS = {"karel": [6, 7, 8], GRID: [7, 8, 9]}
MAX_DEPTH = {"karel": 8, GRID: 9, SYGUS: 8}
# Karel's action targets when --actions is not given: those of the standard set.
ACTIONS = [3, 4, 5, 6]
# The shipped Karel sets, for the help of --dataset and dataset check.
SHIPPED = ", ".join(f"'{name}'" for name in Dataset.SHIPPED)


def read_text(value: str) -> str:
    """``@path`` reads a file, ``-`` reads standard input, anything else is the text itself."""
    if value == "-":
        return sys.stdin.read()
    if value.startswith("@"):
        return Path(value[1:]).read_text()
    return value


def max_size(given: int | None, domain: str, which: int) -> int:
    return MAX_SIZE[domain][which] if given is None else given


def shipped_or_file(name: str) -> Dataset:
    """A shipped set by name (``Dataset.SHIPPED``), or a dataset file."""
    return Dataset.named(name) if name in Dataset.SHIPPED else Dataset.load(name)


def file_domain(path: str | Path) -> str:
    """The domain a dataset file declares: a grid dataset names it in ``domain``; a Karel
    dataset has none (its ``format`` says Karel)."""
    try:
        doc = json.loads(Path(path).read_text())
    except json.JSONDecodeError as e:
        raise ValueError(f"{path}: not a dataset (not JSON: {e})") from e
    domain = doc.get("domain", "karel") if isinstance(doc, dict) else "karel"
    if domain not in DOMAINS:
        raise ValueError(f"{path}: unknown domain {domain!r}; known: {', '.join(DOMAINS)}")
    return domain


def load(path: str | Path, domain: str | None):
    """A dataset file's domain and contents; a ``domain`` it does not declare is refused."""
    found = file_domain(path)
    if domain is not None and found != domain:
        raise ValueError(f"{path} is a {found} dataset, not {domain} (--domain {domain})")
    return found, (GridDataset.load(path) if found == GRID else Dataset.load(path))


def bench_dataset(name: str, domain: str | None):
    """``--dataset`` and ``--domain`` of ``bench run``: the standard set of the domain
    (Karel's by default), the thesis' own Karel set, or a file, whose declared domain wins over
    none given."""
    if name not in Dataset.SHIPPED:
        return load(name, domain)
    if domain == GRID and name == "standard":
        return GRID, GridDataset.standard()
    if domain == GRID:
        raise ValueError(f"the {name!r} set is Karel's; {GRID} ships only 'standard'")
    return "karel", Dataset.named(name)


def sygus_set(name: str, semantics: str) -> SygusSet:
    """``--dataset sygus`` (the shipped 100 problems) or a folder of ``.sl`` files, under
    ``semantics``."""
    return SygusSet.euphony(semantics) if name == SYGUS else SygusSet.load(name, semantics)


def natural(text: str) -> int:
    """An argparse type: a whole number from 0 to 2^63 - 1 (every count, size, limit and seed
    here), so that a bad one is a usage error rather than an overflow deep inside."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if not 0 <= value < 2**63:
        raise argparse.ArgumentTypeError(f"{value} is not between 0 and 2^63 - 1")
    return value


def positive(text: str) -> int:
    """An argparse type: a whole number of at least 1 (a count that must be some)."""
    value = natural(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} is not at least 1")
    return value


def problem_by_id(data: Dataset, problem_id: str):
    """A dataset's problem by id, or a ValueError naming the ids it has."""
    try:
        return data[problem_id]
    except KeyError:
        first = data[0].id if len(data) else None
        raise ValueError(
            f"no problem {problem_id!r} in the dataset ({len(data)} problems, the first {first!r})"
        ) from None


def problems_by_id(data: Dataset, ids: list[str] | None) -> list:
    return [problem_by_id(data, i) for i in ids] if ids else [data[i] for i in range(len(data))]


def random_world_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--rows", type=natural, default=6, help="interior rows (default 6: 8x8 with border)"
    )
    p.add_argument("--cols", type=natural, default=6, help="interior columns (default 6)")
    p.add_argument("--wall-prob", type=float, default=0.1, help="wall probability (default 0.1)")
    p.add_argument(
        "--markers",
        type=natural,
        nargs=2,
        default=(1, 5),
        metavar=("MIN", "MAX"),
        help="marker count range (default 1 5)",
    )
    p.add_argument("--seed", type=natural, default=0, help="random seed (default 0)")
