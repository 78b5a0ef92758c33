"""Karel problems drawn the way PyPI ``karel`` 1.3.0 draws them, in tracesynth's format.

``karel`` (carpedm20/karel, the generator behind Bunel et al.'s and Chen et al.'s Karel data)
draws a program with ``Parser.random_code(stmt_max_depth=...)`` (parser_base.py:132) and a world
with ``Karel(world_size=..., wall_ratio=..., marker_ratio=...)`` (``Karel.random_world``,
karel.py:90), and runs one on the other with its own interpreter under its statement-call
limit (``max_func_call``, default 50). :func:`generate` does exactly that, with one seeded
``numpy.random.RandomState`` for both, and returns a dataset document in the format of
``envs/karel/dataset.schema.json`` (grammar ``karel``, semantics ``karel``: the preset that
matches karel 1.3.0, see ``tests/ORACLES.md``). ``tracesynth dataset karel-package`` writes
it; ``envs/karel/karel-package-shallow.json`` and ``karel-package-deep.json`` are its output
(``Dataset.named("karel-package-shallow")`` / ``("karel-package-deep")``).

How a problem is drawn (every choice is in the document's ``source.notes`` too):

- kinds: ``shallow`` is ``random_code(stmt_max_depth=3)``; ``deep`` is
  ``random_code(stmt_max_depth=5)`` kept only with at least 22 tokens (the package's lexer
  tokens, ``DEF run m(`` and ``m)`` included).
- REPEAT counts 1 to 5: the package draws a count with its ``random_INT``, uniform over the
  parser's ``min_int..max_int`` (0..19 by default); while drawing, that range is set to 1..5,
  so the counts are uniform over 1..5 from the same single draw (the rest of the random stream
  is unchanged). Running uses the package's own range again (0..19, which 1..5 is inside).
- worlds: ``world_size=(8, 8)`` as the package counts it, **the border included** (its
  ``random_world`` walls the outer ring of the array it draws; ``karel-dataset``'s
  ``generate.py`` uses this 8 x 8 default), so 6 x 6 interior cells as tracesynth counts them;
  ``wall_ratio=0.1``, ``marker_ratio=0.15``, at most one marker per cell, the hero's cell and
  direction as the package draws them (its cell is opened if the wall draw put a wall there).
- ten worlds per program, drawn after it: the first five are the demonstrations, the last
  five held out. A program that hits the call limit on any of the ten is dropped (as the
  package's own dataset script draws anew on ``TimeoutError``): a demonstration needs an
  output and so does a held-out world. Worlds are never redrawn for a program.
- filters, in this order, each counted in the notes: the program parses in tracesynth's
  ``karel`` grammar; (deep) at least 22 tokens; not the same program as one already kept; no
  call limit on any of the ten worlds; at least 3 of the 5 demonstrations change the world;
  at least one of them by at least 3 states (its trace, the input included, has at least 4
  worlds).
- traces are recorded from the package's interpreter, by tapping its five actions (a
  snapshot after every action that changed the hero or the markers: how tracesynth defines a
  trace), and each must equal what the ``karel`` preset produces; a difference is an error,
  not a filter.
- depth: the reference program's depth in the ``karel`` grammar (a leaf at 1), as
  :func:`tracesynth.karel.parse` computes it.
"""

from __future__ import annotations

import contextlib
import io
import warnings
from collections import Counter
from collections.abc import Callable
from typing import Any

from tracesynth import karel
from tracesynth._core import Dataset
from tracesynth.progress import GenerationProgress

KINDS = {
    "shallow": {"stmt_max_depth": 3, "min_tokens": 0},
    "deep": {"stmt_max_depth": 5, "min_tokens": 22},
}
WORLD_SIZE = (8, 8)  # the package's world_size: rows and columns, the border included
WALL_RATIO = 0.1
MARKER_RATIO = 0.15
REPEAT_COUNTS = (1, 5)
DEMONSTRATIONS = 5
HELD_OUT = 5
MIN_CHANGED = 3  # demonstrations that must change the world
MIN_STATES = 3  # states (trace length - 1) at least one demonstration must change
PACKAGE_VERSION = "1.3.0"
INSTALL = (
    "pip install ply==3.11 numpy pyparsing && pip install --no-deps karel==1.3.0 "
    "(see tests/ORACLES.md)"
)
SOURCE = {
    "repository": "https://pypi.org/project/karel/1.3.0/ (carpedm20/karel)",
    "path": "karel/parser_base.py (Parser.random_code), karel/karel.py (Karel.random_world)",
    "commit": f"karel=={PACKAGE_VERSION}",
}
# Why a drawn program is not kept, in the order the filters apply.
REJECTIONS = (
    "not in the karel grammar",
    "fewer than 22 tokens",
    "a duplicate",
    "call limit on a world",
    "fewer than 3 demonstrations change the world",
    "no demonstration changes 3 states",
)
# By default, give up after this many draws per problem asked for.
DRAWS_PER_PROBLEM = 20_000
_DIRECTION = {(0, -1): "N", (0, 1): "S", (-1, 0): "W", (1, 0): "E"}


def generate(
    kind: str,
    count: int,
    seed: int,
    *,
    max_draws: int | None = None,
    progress: bool | Callable[[int, int, int], object] = False,
) -> dict:
    """``count`` problems of ``kind`` (``"shallow"`` or ``"deep"``) drawn by PyPI ``karel``
    1.3.0 from ``seed``, as a dataset document (a dict; ``json.dumps`` it, or give it to
    ``Dataset.from_json``, which checks every trace again). Deterministic for ``seed``; the
    first ``n`` problems are the same whatever ``count`` is. At most ``max_draws`` programs
    are drawn (default ``count * 20000``): ``ValueError`` if too few pass. ``progress`` is
    ``False``, ``True`` (a tqdm bar of the problems found, with the draws made) or a callable
    taking ``(found, count, draws)``, called after every draw that finds a problem and every
    100th. ``ImportError`` says how to install ``karel``."""
    if kind not in KINDS:
        raise ValueError(f"unknown kind {kind!r}; known: {', '.join(KINDS)}")
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ValueError(f"count must be a positive integer, not {count!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**32:
        raise ValueError(f"seed must be an integer in 0..2**32-1 (numpy's), not {seed!r}")
    if max_draws is None:
        max_draws = count * DRAWS_PER_PROBLEM
    if isinstance(max_draws, bool) or not isinstance(max_draws, int) or max_draws < 1:
        raise ValueError(f"max_draws must be a positive integer, not {max_draws!r}")
    package = _Package.get()
    np = package.np
    rng = np.random.RandomState(seed)
    params = KINDS[kind]
    rejected = dict.fromkeys(REJECTIONS, 0)
    problems: list[dict] = []
    seen: set[str] = set()
    display = GenerationProgress(f"karel-package {kind}") if progress is True else progress
    draws = 0
    while len(problems) < count:
        if draws >= max_draws:
            raise ValueError(
                f"{kind}: only {len(problems)} of {count} problems in {max_draws} draws "
                f"(seed {seed}); rejected: {_rejections(rejected)}"
            )
        draws += 1
        code = package.random_code(rng, params["stmt_max_depth"])
        why, problem = _problem(package, rng, code, params["min_tokens"], seen)
        if why is not None:
            rejected[why] += 1
        else:
            seen.add(problem["program"])
            problems.append({"id": f"{kind}-{len(problems):03d}"} | problem)
        if display and (why is None or draws % 100 == 0):
            display(len(problems), count, draws)
    source = SOURCE | {
        "converted_by": (
            f"tracesynth dataset karel-package --kind {kind} --count {count} --seed {seed}"
        ),
        "notes": _notes(kind, count, seed, draws, rejected, package.max_func_call),
    }
    doc = {"format": "tracesynth-karel-dataset", "version": Dataset.VERSION, "generator": None}
    return doc | {"source": source, "problems": problems}


def _rejections(rejected: dict[str, int]) -> str:
    return ", ".join(f"{why}: {n}" for why, n in rejected.items())


def _notes(kind, count, seed, draws, rejected, max_func_call) -> list[str]:
    params = KINDS[kind]
    tokens = f", kept with at least {params['min_tokens']} tokens" if params["min_tokens"] else ""
    lo, hi = REPEAT_COUNTS
    return [
        f"{count} {kind} problems drawn by PyPI karel {PACKAGE_VERSION} from "
        f"numpy.random.RandomState({seed}) (one stream for programs and worlds); {draws} "
        f"programs drawn, {draws - count} rejected ({_rejections(rejected)})",
        f"programs: KarelForSynthesisParser.random_code(stmt_max_depth="
        f"{params['stmt_max_depth']}){tokens} (the package's lexer tokens, DEF run m( and m) "
        "included); a program already kept is drawn again",
        f"REPEAT counts: {lo}..{hi}, drawn by the package's random_INT with the parser's "
        f"min_int..max_int set to {lo}..{hi} while drawing (uniform, one draw per count, as "
        "with its own 0..19); parsing and running use its 0..19",
        f"worlds: Karel(world_size={WORLD_SIZE}, wall_ratio={WALL_RATIO}, "
        f"marker_ratio={MARKER_RATIO}) (Karel.random_world): {WORLD_SIZE[0]} x {WORLD_SIZE[1]} "
        f"with the border, as the package counts it, so {WORLD_SIZE[0] - 2} x "
        f"{WORLD_SIZE[1] - 2} interior cells here; at most one marker per cell; the hero where "
        "and as the package draws it; the package's (x, y) is interior row y - 1, column x - 1",
        f"{DEMONSTRATIONS + HELD_OUT} worlds per program, drawn after it: the first "
        f"{DEMONSTRATIONS} are the demonstrations, the other {HELD_OUT} held out; a program "
        f"that hits the package's call limit (max_func_call={max_func_call}, its default) on "
        "any of them is dropped, no world is redrawn",
        f"kept when at least {MIN_CHANGED} of the {DEMONSTRATIONS} demonstrations change the "
        f"world and one of them by at least {MIN_STATES} states (a trace of at least "
        f"{MIN_STATES + 1} worlds, the input included)",
        "traces: recorded from the package's interpreter (a snapshot after each of its actions "
        "that changed the hero or the markers) and checked equal to the karel preset's",
        "depth: the program's depth in the karel grammar, a leaf at 1",
    ]


def _problem(package, rng, code: str, min_tokens: int, seen: set[str]):
    """(why the program is rejected, None) or (None, the problem without its id)."""
    try:
        program = karel.parse(code, grammar="karel")
    except ValueError:
        return "not in the karel grammar", None
    if package.tokens(code) < min_tokens:
        return "fewer than 22 tokens", None
    text = str(program)
    if text in seen:
        return "a duplicate", None
    runs = []
    for _ in range(DEMONSTRATIONS + HELD_OUT):
        run = package.run(code, package.random_world(rng))
        if run is None:
            return "call limit on a world", None
        runs.append(run)
    demonstrations = runs[:DEMONSTRATIONS]
    changed = [len(trace) - 1 for trace in demonstrations if len(trace) > 1]
    if len(changed) < MIN_CHANGED:
        return "fewer than 3 demonstrations change the world", None
    if max(changed) < MIN_STATES:
        return "no demonstration changes 3 states", None
    for trace in runs:
        _check_preset(program, code, trace)
    return None, {
        "grammar": "karel",
        "semantics": "karel",
        "program": text,
        "depth": program.depth,
        "examples": [{"input": t[0], "trace": t, "output": t[-1]} for t in demonstrations],
        "held_out": [{"input": t[0], "output": t[-1]} for t in runs[DEMONSTRATIONS:]],
    }


def _check_preset(program, code: str, trace: list[str]) -> None:
    run = karel.run(program, karel.World.from_ascii(trace[0]), semantics="karel", trace=True)
    ours = [w.to_ascii() for w in run.trace]
    if run.outcome != "finished" or ours != trace:
        raise ValueError(
            f"the karel preset does not reproduce karel {PACKAGE_VERSION} on {code!r} from\n"
            f"{trace[0]}(preset: {run.outcome}, {len(ours)} states; package: {len(trace)})"
        )


class _Package:
    """PyPI karel 1.3.0: one parser (the package runs whichever parser it built last, so only
    one is built here, and its own is put in place around each run), and a Karel subclass that
    records the trace."""

    _instance: _Package | None = None

    @classmethod
    def get(cls) -> _Package:
        if cls._instance is None:
            cls._instance = cls()
        return cls._instance

    def __init__(self):
        try:
            import karel as package
            import karel.karel as package_world
            import karel.utils as package_utils
            import karel.yacc as package_yacc
            import numpy as np
        except ImportError as e:
            raise ImportError(
                f"the karel-package sets need PyPI karel {PACKAGE_VERSION} ({e}): {INSTALL}"
            ) from e
        version = getattr(package, "__version__", None)
        if version != PACKAGE_VERSION:
            raise ImportError(
                f"the karel-package sets need PyPI karel {PACKAGE_VERSION}, not {version}: "
                f"{INSTALL}"
            )
        self.np, self.yacc, self.limit_error = np, package_yacc, package_utils.TimeoutError
        self.tap = _tap_class(package_world.Karel)
        others = package_yacc.parse if hasattr(package_yacc, "parse") else None
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            self.parser = package.KarelForSynthesisParser()
        self.parse = package_yacc.parse  # this parser's LR parser
        if others is not None:  # leave any parser built before as the package's current one
            package_yacc.parse = others
        self.max_func_call = self.parser.max_func_call

    def random_code(self, rng, stmt_max_depth: int) -> str:
        parser = self.parser
        saved = parser.rng, parser.min_int, parser.max_int
        parser.rng, (parser.min_int, parser.max_int) = rng, REPEAT_COUNTS
        try:
            return parser.random_code(stmt_max_depth=stmt_max_depth)
        finally:
            parser.rng, parser.min_int, parser.max_int = saved

    def tokens(self, code: str) -> int:
        lexer = self.parser.lexer.clone()
        lexer.input(code)
        return sum(1 for _ in iter(lexer.token, None))

    def random_world(self, rng):
        with warnings.catch_warnings():  # it builds its grid with numpy 2's deprecated chararray
            warnings.simplefilter("ignore", DeprecationWarning)
            return self.tap(
                world_size=WORLD_SIZE, rng=rng, wall_ratio=WALL_RATIO, marker_ratio=MARKER_RATIO
            )

    def run(self, code: str, world) -> list[str] | None:
        """The trace (ASCII worlds) of ``code`` on ``world``, or None at the call limit."""
        world.start_tap()
        self.parser.karel = world
        others, self.yacc.parse = self.yacc.parse, self.parse
        out = io.StringIO()
        try:
            with contextlib.redirect_stdout(out):
                self.parser.run(code, lexer=self.parser.lexer)
        except self.limit_error:
            return None
        except TypeError as e:  # a syntax error is printed, then run() calls None
            raise ValueError(f"karel {PACKAGE_VERSION} rejects {code!r}: {out.getvalue()}") from e
        finally:
            self.yacc.parse = others
        if out.getvalue().strip():
            raise ValueError(f"karel {PACKAGE_VERSION} complains about {code!r}: {out.getvalue()}")
        return world.trace


def _tap_class(base: Any) -> Any:
    # The base is the optional, untyped package's Karel, known only once it is imported.
    class Tap(base):
        """The package's Karel, recording a snapshot after each action that changed the hero
        or the markers (the parser calls the actions by their token names at run time)."""

        def start_tap(self):
            self.trace = [self.ascii()]
            self.last = self.snapshot()

        def snapshot(self):
            return self.hero.position, self.hero.facing, Counter(self.markers)

        def ascii(self) -> str:
            rows, cols = len(self.world) - 2, len(self.world[0]) - 2
            walls = [[self.world[r + 1][c + 1] == "#" for c in range(cols)] for r in range(rows)]
            markers = [[0] * cols for _ in range(rows)]
            counts: Counter[tuple[int, int]] = Counter(self.markers)
            for (x, y), n in counts.items():
                markers[int(y) - 1][int(x) - 1] = n
            x, y = self.hero.position
            world = karel.World(
                rows,
                cols,
                walls=walls,
                markers=markers,
                hero=(int(y) - 1, int(x) - 1),
                direction=_DIRECTION[tuple(self.hero.facing)],
            )
            return world.to_ascii()

        def _act(self, action):
            action(self)
            now = self.snapshot()
            if now != self.last:
                self.last = now
                self.trace.append(self.ascii())

        def move(self):
            self._act(base.move)

        def turnLeft(self):
            self._act(base.turn_left)

        def turnRight(self):
            self._act(base.turn_right)

        def pickMarker(self):
            self._act(base.pick_marker)

        def putMarker(self):
            self._act(base.put_marker)

    return Tap
