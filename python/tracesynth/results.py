"""Results files and the pages their reports fill, shared by the bench report, the task
suite and the prior's samples: JSON lines read so that a killed run's torn last line is
skipped while any other bad line is an error, and files rewritten atomically (a reader never
sees half of one), a page's marked section among them."""

from __future__ import annotations

import gzip
import json
from pathlib import Path


def read_jsonl(path: str | Path) -> list:
    """The lines of a results file (JSON lines), plain or gzipped (``.gz``); a torn last line,
    from a killed run, is skipped, and any other line that is not JSON is a ``ValueError``
    naming it."""
    data = Path(path).read_bytes()
    if Path(path).suffix == ".gz":
        data = gzip.decompress(data)
    lines = data.decode().splitlines()
    rows = []
    for i, line in enumerate(lines):
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            if i + 1 < len(lines):
                raise ValueError(f"{path}, line {i + 1}: not a result row") from None
    return rows


def replace_section(readme: str | Path, begin: str, end: str, body: str) -> Path:
    """Replaces the text between the markers ``begin`` and ``end`` of ``readme`` by ``body``,
    atomically; a ``ValueError`` when the file lacks them."""
    path = Path(readme)
    text = path.read_text()
    if begin not in text or end not in text:
        raise ValueError(f"{path}: no '{begin}' ... '{end}' section to replace")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    write_atomically(path, f"{head}{begin}\n\n{body}\n{end}{tail}")
    return path


def write_atomically(path: Path, text: str) -> None:
    """Writes ``text`` to ``path`` through a temporary file beside it, so a reader never sees
    half of it."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    tmp.replace(path)
