"""Merging results: the rows of several results files (the shards of a sweep, runs on several
machines, or one file a unit reached twice) as one set with each unit once.

One rule decides, the harness's (``tracesynth._core.merge_rows``, the rule ``bench run``
resumes by): two rows are of one *unit* when their problem, configuration, limits and prior
are equal. A search is deterministic, so two rows of one unit that differ only in wall time
(``seconds``) are a *duplicate*: the first is kept, the others dropped and counted, and a
:class:`DuplicateRows` warning says how many. Rows of one unit that differ in anything else
(steps, the program found) came from different code or data; no choice between them is safe,
so merging refuses with a ``ValueError`` naming the unit and the file and line of both.

:func:`read_results` is what the reports read; :func:`merge_files` writes a merged file through
the :class:`~tracesynth._core.ResultsWriter`, so it holds the file's lock like any run and
resumes like one (the output may be one of the inputs: its rows count first).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterable
from pathlib import Path

from tracesynth._core import ResultsWriter, merge_rows
from tracesynth.runs import read_rows


class DuplicateRows(UserWarning):
    """Rows of a unit seen again, dropped so that the unit counts once."""


def read_results(results: str | Path | Iterable[str | Path]) -> list[dict]:
    """The rows of one results file or several (plain or ``.gz``), each unit once: see the
    module docs. A duplicate is a :class:`DuplicateRows` warning, a conflict a ``ValueError``."""
    paths = [results] if isinstance(results, str | Path) else list(results)
    rows: list[dict] = []
    sources: list[str] = []
    for path in paths:
        _read_into(path, rows, sources)
    return _merged(rows, sources)


def merge_files(inputs: Iterable[str | Path], out: str | Path) -> tuple[int, int]:
    """Merges the rows of ``inputs`` into ``out`` (plain JSONL, locked while written, its own
    rows counted first when it is one of the inputs or exists); returns the rows ``out`` holds
    and how many this call wrote."""
    out = Path(out)
    if out.suffix == ".gz":
        raise ValueError(
            f"{out}: a merged file is written row by row under its lock, so plain JSONL; "
            "name it without .gz and gzip it afterwards"
        )
    with ResultsWriter(out) as writer:
        held = writer.rows()
        rows, sources = held, [f"{out}, line {i + 1}" for i in range(len(held))]
        for path in inputs:
            if not _same_file(path, out):
                _read_into(path, rows, sources)
        merged = _merged(rows, sources)
        written = sum(writer.append(row) for row in merged)
    return len(merged), written


def _read_into(path: str | Path, rows: list[dict], sources: list[str]) -> None:
    """Adds the rows of ``path`` to ``rows``, and where each came from (its file and line) to
    ``sources``."""
    read = read_rows(path)
    rows.extend(read)
    sources.extend(f"{path}, line {i + 1}" for i in range(len(read)))


def _merged(rows: list[dict], sources: list[str]) -> list[dict]:
    merged, duplicates = merge_rows(rows, sources)
    if duplicates:
        warnings.warn(
            f"dropped {duplicates} duplicate rows (a unit's row again, only its wall time "
            "differing: a unit run twice, or overlapping files); each unit counts once",
            DuplicateRows,
            stacklevel=3,
        )
    return merged


def _same_file(a: str | Path, b: Path) -> bool:
    """Whether ``a`` names the file ``b`` (``b`` exists: its writer created it)."""
    return Path(a).exists() and os.path.samefile(a, b)
