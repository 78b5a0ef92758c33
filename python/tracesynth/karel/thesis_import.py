"""The thesis' own Karel benchmark, imported from its Julia file into tracesynth's format.

The thesis' experiments read ``karel_dataset_experiments.jls`` (HYSYNTH_julia, commit
fa18c5c8): 150 problems in Julia's ``Serialization`` format, each a program as Julia source
text, its depth, 5 worlds, their final states and traces, made by the generator in
HerbBenchmarks' ``Karel_2018``. :func:`convert` reads it with
:mod:`tracesynth.julia_serialization` and returns a dataset document in the format of
``envs/karel/dataset.schema.json``; ``tracesynth dataset import-thesis`` writes it, and
``envs/karel/thesis-benchmark.json`` is the result, embedded as ``Dataset.thesis()``.

The mapping, checked on every stored trace (no move enters a wall; the reference program
reproduces every trace under the ``thesis`` semantics, which loading the dataset checks again):

- a ``KarelState``'s ``world`` is a ``Bool`` matrix indexed ``[y, x]``, 1-based, border
  included; the hero's ``position`` and the ``markers`` keys are ``(x, y)``; y grows
  downward. tracesynth counts interior cells from 0, so ``(x, y)`` is row ``y - 2``, column
  ``x - 2``.
- ``Direction`` is an ``@enum``: 1 North, 2 East, 3 South, 4 West; ``marker_count`` is the bag.
- programs: ``begin a b end`` is the sequence ``(a; b)``; ``IF``, ``IFELSE``, ``WHILE``,
  ``NOT`` and ``REPEAT(R = n, ...)`` read as in the thesis syntax. The file's ``depth`` is
  checked against the program's Herb.jl depth (nodes on the longest root-to-leaf path,
  ``Start`` included), which is how the format counts the problem's ``depth`` too.

What the file holds that tracesynth cannot, and what is done about it (``EXPLAINED``, and per
problem in the document's ``source.notes``): the hero or markers on a wall cell (markers there
are dropped, exactly; the wall under the hero's start is opened, which is exact only for
programs that do not come back to it), and REPEAT bodies run 5 times whatever their count
(where that matters the reference program's counts are set to 5). A problem whose reference
program does not reproduce its traces once represented is left out, and :func:`convert`
returns the reasons.
"""

from __future__ import annotations

import re
from pathlib import Path

from tracesynth import karel
from tracesynth._core import Dataset
from tracesynth.karel import julia_serialization as jl

KAREL = "HerbBenchmarks.Karel_2018"
# The layouts of the file's user types, as HerbBenchmarks defines them.
JULIA_TYPES: dict[str, jl.Struct | jl.Primitive] = {
    f"{KAREL}.KarelState": jl.Struct(("world", "markers", "hero")),
    f"{KAREL}.Hero": jl.Struct(("position", "direction", "marker_count")),
    f"{KAREL}.Direction": jl.Primitive(4),
    "HerbSpecification.Trace": jl.Struct(("exec_path",), parametric=True),
}
DIRECTIONS = {1: "N", 2: "E", 3: "S", 4: "W"}
SOURCE: dict[str, object] = {
    "repository": "https://github.com/rutgerklaassen/HYSYNTH_julia",
    "path": "src/karel_dataset_experiments.jls",
    "commit": "fa18c5c8",
}


# Explained once in the notes; each problem's notes name what was done to it.
EXPLAINED = [
    "walls: the thesis' worlds may put the hero or markers on a wall cell, tracesynth's may "
    "not; markers on a wall the hero never stands on can never be picked or sensed and are "
    "dropped from every state of the example (exact for every program); a wall under the "
    "hero's start becomes open (exact while the hero stands on it; a program that senses or "
    "re-enters the cell later sees it open, where the thesis' interpreter sees a wall); a "
    "problem whose reference program then no longer reproduces its traces is left out",
    "REPEAT: the thesis' generator ran every REPEAT body 5 times, whatever its R (the stored "
    "traces of every REPEAT problem show it; tracesynth's thesis semantics runs it R times); "
    "where the file's program does not reproduce its traces, its REPEAT counts are set to 5",
    "depth: the file's depth (Herb.jl's: the nodes on the longest root-to-leaf path, a leaf "
    "at 1) was checked against each program and names the ids; the format counts depth the "
    "same way, so each problem's depth field is the file's",
]


def convert(path: str | Path) -> tuple[dict, list[str]]:
    """The dataset document of the thesis' ``.jls`` file at ``path`` (problems in the file's
    order, ids ``t<depth>-<nnn>`` numbered per thesis depth in that order), and the problems
    left out because tracesynth cannot represent them, each with the reason. ``ValueError``
    names the problem of a fault in the file."""
    data = jl.load(path, JULIA_TYPES)
    if not isinstance(data, dict) or not isinstance(data.get("programs"), list):
        raise ValueError(f"{path}: not the thesis' problem set (no 'programs' list)")
    problems: list[dict] = []
    notes: list[str] = []
    left_out: list[str] = []
    ids: list[tuple[int, bool]] = []
    for i, entry in enumerate(data["programs"]):
        depth = entry["depth"]
        pid = f"t{depth}-{sum(d == depth for d, _ in ids):03d}"
        try:
            problem, changes = _problem(entry)
        except (KeyError, TypeError, AttributeError, ValueError) as e:
            raise ValueError(f"{path}: problem {i} ({pid}): {e}") from e
        ids.append((depth, problem is not None))
        if problem is None:
            left_out.append(f"{pid}: left out: {'; '.join(changes)}")
        else:
            problems.append({"id": pid} | problem)
            notes += [f"{pid}: {c}" for c in changes]
    source = SOURCE | {"converted_by": "tracesynth dataset import-thesis"}
    source["notes"] = [_summary(data, ids, notes), *EXPLAINED, *left_out, *notes]
    doc = {"format": "tracesynth-karel-dataset", "version": Dataset.VERSION, "generator": None}
    return doc | {"source": source, "problems": problems}, left_out


def _summary(data: dict, ids: list[tuple[int, bool]], notes: list[str]) -> str:
    def counts(kept_only: bool) -> str:
        depths = [d for d, kept in ids if kept or not kept_only]
        per_depth = ", ".join(f"depth {d}: {depths.count(d)}" for d in sorted(set(depths)))
        return f"{len(depths)} problems ({per_depth})"

    def problems_noting(text: str) -> int:
        return len({n.split(":")[0] for n in notes if text in n})

    return (
        f"the file holds {counts(False)} by the thesis' depth (its target: {data.get('target')} "
        f"actions, max depth {data.get('max_depth')}); {counts(True)} are here, "
        f"{sum(not kept for _, kept in ids)} left out; every world is a demonstration, none is "
        f"held out; the hero starts on a wall in some example of "
        f"{problems_noting('hero starts on a wall')} problems, markers lie on walls in "
        f"{problems_noting('on the wall')}, the REPEAT counts are set to 5 in "
        f"{problems_noting('REPEAT counts')}"
    )


def _problem(entry: dict) -> tuple[dict | None, list[str]]:
    """The problem (without its id) and what was changed to represent it, or None and why it
    cannot be represented."""
    examples, changes = [], []
    triples = zip(entry["worlds"], entry["traces"], entry["finals"], strict=True)
    for k, (start, trace, final) in enumerate(triples):
        fix = _Fix(start)
        worlds = [fix.world(s) for s in trace.fields["exec_path"]]
        examples.append({"input": fix.world(start), "trace": worlds, "output": fix.world(final)})
        changes.append([f"example {k}: {c}" for c in fix.changes])
    program, depth = program_text(entry["program"])
    if depth != entry["depth"]:
        raise ValueError(f"its depth is {entry['depth']}, but its program has depth {depth}")
    as_written = program
    if _failing(program, examples) is not None and "REPEAT" in program:
        program, _ = program_text(entry["program"], repeat=5)
    rewritten = [f"REPEAT counts set to 5; the file's program is {as_written}"]
    rewritten = rewritten if program != as_written else []
    failing = _failing(program, examples)
    if failing is not None:
        why = f"{program} does not reproduce example {failing} as represented here"
        return None, [why, *changes[failing], *rewritten]
    problem = {
        "grammar": "thesis",
        "semantics": "thesis",
        "program": program,
        "depth": karel.parse(program).depth,
        "examples": examples,
        "held_out": [],
    }
    return problem, [c for cs in changes for c in cs] + rewritten


def _failing(program: str, examples: list[dict]) -> int | None:
    """The first example whose trace ``program`` does not reproduce under the thesis
    semantics, or None."""
    parsed = karel.parse(program)
    for k, e in enumerate(examples):
        run = karel.run(parsed, karel.World.from_ascii(e["input"]))
        trace = [w.to_ascii() for w in run.trace]
        if run.outcome != "finished" or trace != e["trace"] or trace[-1] != e["output"]:
            return k
    return None


class _Fix:
    """One example's mapping onto tracesynth's worlds: the wall under the hero's start is
    opened, markers on other walls are dropped, the same in every state of the example."""

    def __init__(self, start: jl.Object):
        walls = start.fields["world"]
        rows, cols = (n - 2 for n in walls.dims)
        self.rows, self.cols, self.julia_walls = rows, cols, walls.values
        border = [(y, x) for y in (1, rows + 2) for x in range(1, cols + 3)]
        border += [(y, x) for x in (1, cols + 2) for y in range(1, rows + 3)]
        if not all(walls[c] for c in border):
            raise ValueError("a world whose border is not all walls")
        self.walls = [[walls[(r + 2, c + 2)] for c in range(cols)] for r in range(rows)]
        self.changes: list[str] = []
        r, c = self.cell(start.fields["hero"].fields["position"])
        if self.walls[r][c]:
            self.walls[r][c] = False
            self.changes.append(f"the hero starts on a wall at (row {r}, col {c}): opened")
        self.dropped: dict[tuple[int, int], int] = {}
        for (r, c), n in self.markers(start).items():
            if self.walls[r][c]:
                self.dropped[(r, c)] = n
                self.changes.append(f"{n} marker(s) on the wall at (row {r}, col {c}): dropped")

    def cell(self, xy: tuple[int, int]) -> tuple[int, int]:
        x, y = xy
        r, c = y - 2, x - 2
        if not (0 <= r < self.rows and 0 <= c < self.cols):
            raise ValueError(f"position {xy} is not inside the border")
        return r, c

    def markers(self, state: jl.Object) -> dict[tuple[int, int], int]:
        return {self.cell(xy): n for xy, n in state.fields["markers"].items()}

    def world(self, state: jl.Object) -> str:
        if state.fields["world"].values != self.julia_walls:
            raise ValueError("the walls change within an example")
        grid = [[0] * self.cols for _ in range(self.rows)]
        for (r, c), n in self.markers(state).items():
            if self.dropped.get((r, c)) not in (None, n):
                raise ValueError(f"the markers on the wall at (row {r}, col {c}) change")
            if (r, c) not in self.dropped:
                grid[r][c] = n
        hero = state.fields["hero"].fields
        world = karel.World(
            self.rows,
            self.cols,
            walls=[[int(w) for w in row] for row in self.walls],
            markers=grid,
            hero=self.cell(hero["position"]),
            direction=DIRECTIONS[hero["direction"].value],
            bag=hero["marker_count"],
        )
        return world.to_ascii()


_TOKEN = re.compile(r"\s*(?:(?P<word>[A-Za-z_]\w*|\d+)|(?P<sym>[(),=]))")
MAX_NESTING = 64
ACTIONS = ("move", "turnLeft", "turnRight", "pickMarker", "putMarker")
CONDITIONS = ("frontIsClear", "leftIsClear", "rightIsClear", "markersPresent", "noMarkersPresent")
# The children of each control statement after its first: a condition or a count, then blocks.
CONTROL = {"IF": 1, "IFELSE": 2, "WHILE": 1, "REPEAT": 1}


def program_text(julia: str, repeat: int | None = None) -> tuple[str, int]:
    """A thesis program's Julia text (``begin a b end`` blocks, calls) in the thesis syntax of
    :func:`tracesynth.karel.parse`, every REPEAT count replaced by ``repeat`` when given, and
    its depth as Herb.jl counts it (nodes on the longest root-to-leaf path of its tree in the
    thesis grammar, ``Start`` included). ``ValueError`` names the offset of a fault."""
    tokens = _tokens(julia)
    if repeat is not None:
        count = str(repeat)
        tokens = [(at, count if _is_count(tokens, j) else t) for j, (at, t) in enumerate(tokens)]
    text, depth, end = _block(tokens, 0, 0)
    if end != len(tokens):
        raise ValueError(f"program text: unexpected {tokens[end][1]!r} at offset {tokens[end][0]}")
    return text, 1 + depth


def _tokens(text: str) -> list[tuple[int, str]]:
    tokens, pos = [], 0
    while text[pos:].strip():
        m = _TOKEN.match(text, pos)
        if m is None:
            raise ValueError(f"program text: unexpected {text[pos:].lstrip()[:1]!r} near {pos}")
        kind = m.lastgroup
        assert kind is not None  # every alternative of _TOKEN is a named group
        tokens.append((m.start(kind), m.group(kind)))
        pos = m.end()
    return tokens


def _is_count(tokens, j: int) -> bool:
    """Whether token ``j`` is the ``n`` of ``REPEAT(R = n``."""
    return j >= 4 and [t for _, t in tokens[j - 4 : j]] == ["REPEAT", "(", "R", "="]


def _word(tokens, i: int, want: tuple[str, ...] | str, what: str) -> int:
    """The index after token ``i``, which must be ``want`` (or one of them)."""
    wanted = (want,) if isinstance(want, str) else want
    if i >= len(tokens) or tokens[i][1] not in wanted:
        found = f"{tokens[i][1]!r} at offset {tokens[i][0]}" if i < len(tokens) else "the end"
        raise ValueError(f"program text: expected {what}, found {found}")
    return i + 1


def _block(tokens, i: int, nesting: int) -> tuple[str, int, int]:
    """A Block from token ``i``: its text, its Herb depth and the index after it. A Block is
    an action, ``begin action block end`` or a control statement."""
    if nesting > MAX_NESTING:
        raise ValueError(f"program text: nested deeper than {MAX_NESTING}")
    word = tokens[i][1] if i < len(tokens) else ""
    if word == "begin":
        first = _word(tokens, i + 1, ACTIONS, "an action (a sequence starts with one)")
        rest, depth, i = _block(tokens, first, nesting + 1)
        i = _word(tokens, i, "end", "'end' (a sequence has an action and a block)")
        return f"({tokens[first - 1][1]}; {rest})", 1 + max(1, depth), i
    if word in CONTROL:
        text, depth, i = _control(tokens, i, nesting + 1)
        return text, 2 + depth, i  # Block = ControlFlow, then the statement's own node
    i = _word(tokens, i, ACTIONS, "a statement")
    return word, 2, i  # Block = Action, then the action


def _control(tokens, i: int, nesting: int) -> tuple[str, int, int]:
    """A control statement's text, the depth below its node, and the index after it."""
    name, i = tokens[i][1], _word(tokens, i + 1, "(", "'('")
    if name == "REPEAT":
        i = _word(tokens, _word(tokens, i, "R", "'R'"), "=", "'='")
        if i >= len(tokens) or not tokens[i][1].isdigit():
            raise ValueError("program text: REPEAT needs R = <count>")
        args, depths, i = [f"R={tokens[i][1]}"], [1], i + 1
    else:
        cond, depth, i = _condition(tokens, i, nesting)
        args, depths = [cond], [depth]
    for _ in range(CONTROL[name]):
        i = _word(tokens, i, ",", "','")
        text, depth, i = _block(tokens, i, nesting)
        args.append(text)
        depths.append(depth)
    i = _word(tokens, i, ")", "')'")
    return f"{name}({', '.join(args)})", max(depths), i


def _condition(tokens, i: int, nesting: int) -> tuple[str, int, int]:
    if nesting > MAX_NESTING:
        raise ValueError(f"program text: nested deeper than {MAX_NESTING}")
    if i < len(tokens) and tokens[i][1] == "NOT":
        inner, depth, i = _condition(tokens, _word(tokens, i + 1, "(", "'('"), nesting + 1)
        return f"NOT({inner})", 1 + depth, _word(tokens, i, ")", "')'")
    i = _word(tokens, i, CONDITIONS, "a condition")
    return tokens[i - 1][1], 1, i
