"""Adapters for the two PyPI Karel interpreters used as differential-test oracles.

Install (CI must do this; the tests FAIL, they do not skip, when the oracles are missing)::

    pip install ply==3.11 numpy prompt_toolkit pyparsing pylru==1.2.0 attrs
    pip install --no-deps karel==1.3.0 karel-for-synthesis==1.4.0

(`karel-for-synthesis` pins attrs==20.3.0 but never uses attrs; `--no-deps` avoids the downgrade.
`karel` imports pyparsing without declaring it.)

Everything here speaks one neutral world description, the same conventions as
``tracesynth.karel.World``: ``rows, cols`` = INTERIOR size (border implicit), ``walls`` bool
(rows, cols), ``markers`` int (rows, cols), ``hero=(row, col)`` with row 0 at the TOP,
North = row-1, ``direction`` in "NESW". Marker bags: neither oracle has one (putMarker never
needs a marker in hand), so bags are not compared.

karel 1.3.0 (carpedm20/karel; ``karel.KarelForSynthesisParser``) -- preset "karel"
    * State ``H x W x 16`` int, border INCLUDED (H = rows+2, W = cols+2). Channel 4 = wall, and
      the border ring must be walls. Channels 0-3 = facing N, S, W, E. Channel 5+n = exactly n
      markers (1..10 on input). North is row-1. Our (r, c) -> (y, x) = (r+1, c+1).
      Internally hero.position is (x, y) and facing is (dx, dy), N = (0, -1).
    * move into a wall, pickMarker on an empty cell: silent no-ops. putMarker: always works,
      no cap. Nothing crashes.
    * REPEAT R=0..R=19 (lexer range), bodies must be non-empty, ``not`` does not nest.
    * Limit: ``max_func_call=50``. Every ``prog``, ``stmt``, ``stmt_stmt``, ``if``, ``ifelse``,
      ``while``, ``repeat`` node call checks ``counter > 50`` (raise) on entry and does
      ``counter += 1`` on return; sequences nest to the right. Conditions and actions themselves
      are not counted. Raises ``karel.utils.TimeoutError``; the world is left partially
      executed. (See tests/ORACLES.md, section A4, for the exact algorithm.)
    * Gotcha: ``Parser.run`` uses the globally last-built ply lexer unless ``lexer=`` is given.

karel-for-synthesis 1.4.0 (Bunel et al. 2018 runtime; ``karel_for_synthesis``) -- preset
"karel-for-synthesis"
    * Grid ``15 x H x W`` bool, border INCLUDED. Channels 0-3 = facing N, E, S, W; 4 = interior
      wall; 5 = border (whole outer ring); 6..14 = exactly 1..9 markers. Row 0 is the BOTTOM,
      North is row+1. Our (r, c) -> (y, x) = (rows - r, c + 1).
    * move into a wall, pickMarker on an empty cell, putMarker on a cell with 9 markers: the
      action fails without changing anything and ExecutorRuntimeException is raised.
    * Programs are TOKEN LISTS (a str would be split into characters). REPEAT R=2..R=10 only,
      empty bodies allowed, ``not`` does not nest.
    * Limit: 1000 events; the 1000th raises (``steps >= 1000``). Events: each successful action
      (counted after it took effect), each IF/IFELSE/WHILE condition evaluation (incl. the
      final false WHILE check), and n+1 per ``REPEAT R=n``. Crash and limit both surface as
      ExecutorRuntimeException; the limit one has ``__context__`` = TimeoutError.
    * ``record_trace=True`` is not usable for states: every grid after the first is the same
      (mutated) array object, and trace mode does not stop at a failed action. The adapter
      instead taps the runtime's action methods in the default strict mode.

Both adapters report the trace as: the initial state, then one snapshot after each primitive
action that changed the state (hero position, direction or markers).
"""

from __future__ import annotations

import contextlib
import io
import random
from dataclasses import dataclass, field

# Fail loudly (not skip) when the oracles are missing: CI installs them.
import karel as _cm  # carpedm20/karel 1.3.0
import karel.karel as _cm_karel
import karel.utils as _cm_utils
import karel_for_synthesis as _kfs
import numpy as np
from karel_for_synthesis import errors as _kfs_errors
from karel_for_synthesis.executor import KarelExecutor as _KfsExecutor
from karel_for_synthesis.runtime import KarelRuntime as _KfsRuntime

DIRECTIONS = "NESW"
CARPEDM20_MAX_FUNC_CALL = 50
KFS_EVENT_LIMIT = 1000
CARPEDM20_REPEAT_RANGE = (0, 19)
KFS_REPEAT_RANGE = (2, 10)
KFS_MAX_MARKERS = 9

# ---------------------------------------------------------------------------------------------
# Neutral world description and snapshots
# ---------------------------------------------------------------------------------------------


@dataclass
class PlainWorld:
    rows: int
    cols: int
    walls: np.ndarray  # bool (rows, cols)
    markers: np.ndarray  # int (rows, cols)
    hero: tuple[int, int]
    direction: str

    def __post_init__(self):
        self.walls = np.asarray(self.walls, dtype=bool)
        self.markers = np.asarray(self.markers, dtype=np.int64)
        assert self.walls.shape == (self.rows, self.cols)
        assert self.markers.shape == (self.rows, self.cols)
        r, c = self.hero
        assert 0 <= r < self.rows and 0 <= c < self.cols
        assert self.direction in DIRECTIONS

    def snap(self) -> Snap:
        return Snap(tuple(int(v) for v in self.hero), self.direction, _mtuple(self.markers))

    def ascii(self) -> str:
        return ascii_world(
            self.rows, self.cols, self.walls, self.markers, self.hero, self.direction
        )


def _mtuple(markers) -> tuple[tuple[int, ...], ...]:
    return tuple(tuple(int(v) for v in row) for row in np.asarray(markers).tolist())


@dataclass(frozen=True)
class Snap:
    """The mutable part of a Karel state (walls never change)."""

    hero: tuple[int, int]
    direction: str
    markers: tuple[tuple[int, ...], ...]

    def ascii(self, walls) -> str:
        walls = np.asarray(walls, dtype=bool)
        rows, cols = walls.shape
        return ascii_world(
            rows,
            cols,
            walls,
            np.array(self.markers, dtype=np.int64).reshape(rows, cols),
            self.hero,
            self.direction,
        )


def snap_of(world) -> Snap:
    """Snapshot of a tracesynth.karel.World (or PlainWorld)."""
    return Snap(tuple(int(v) for v in world.hero), str(world.direction), _mtuple(world.markers))


def ascii_world(rows, cols, walls, markers, hero, direction) -> str:
    """Row 0 on top. '#' wall, '.' empty, digit = markers (+ for >9), hero ^>v< (hero cell's
    marker count is listed below the map)."""
    arrow = {"N": "^", "E": ">", "S": "v", "W": "<"}[direction]
    lines = ["#" * (cols + 2)]
    for r in range(rows):
        row = ["#"]
        for c in range(cols):
            if (r, c) == tuple(hero):
                row.append(arrow)
            elif walls[r][c]:
                row.append("#")
            elif markers[r][c] > 0:
                row.append(str(markers[r][c]) if markers[r][c] <= 9 else "+")
            else:
                row.append(".")
        row.append("#")
        lines.append("".join(row))
    lines.append("#" * (cols + 2))
    hr, hc = hero
    lines.append(f"hero=({hr},{hc}) dir={direction} markers_under_hero={int(markers[hr][hc])}")
    return "\n".join(lines)


@dataclass
class OracleResult:
    outcome: str  # "finished" | "crashed" | "limit"
    reason: str | None
    final: Snap
    trace: list[Snap]  # initial, then after each state-changing action
    actions: int  # primitive action calls that took place (a failing one included)
    condition_checks: int  # primitive condition evaluations (`not` is free)
    noop_actions: int = 0  # carpedm20: actions that changed nothing
    failed_action: str | None = None  # karel-for-synthesis: the action that crashed
    stdout: str = ""
    extra: dict = field(default_factory=dict)


# ---------------------------------------------------------------------------------------------
# carpedm20 karel 1.3.0
# ---------------------------------------------------------------------------------------------

_CM_FACING = {"N": (0, -1), "S": (0, 1), "W": (-1, 0), "E": (1, 0)}
_CM_FACING_INV = {v: k for k, v in _CM_FACING.items()}
_CM_CHANNEL = {"N": 0, "S": 1, "W": 2, "E": 3}


def to_carpedm20_state(w: PlainWorld) -> np.ndarray:
    if w.markers.max(initial=0) > 10:
        raise ValueError("carpedm20 states hold at most 10 markers per cell")
    H, W = w.rows + 2, w.cols + 2
    s = np.zeros((H, W, 16), dtype=np.int8)
    s[0, :, 4] = s[-1, :, 4] = s[:, 0, 4] = s[:, -1, 4] = 1
    s[1:-1, 1:-1, 4] = w.walls
    s[:, :, 5] = 1
    for r, c in zip(*np.nonzero(w.markers), strict=False):
        n = int(w.markers[r, c])
        s[r + 1, c + 1, 5] = 0
        s[r + 1, c + 1, 5 + n] = 1
    s[w.hero[0] + 1, w.hero[1] + 1, _CM_CHANNEL[w.direction]] = 1
    return s


class _CarpedmTap(_cm_karel.Karel):
    """carpedm20 Karel that records a snapshot after each state-changing action.

    The parser looks actions and conditions up by their camelCase token name at run time
    (``getattr(self.karel, 'turnLeft')()``), so overriding those names observes every call
    without changing behaviour."""

    def _setup_tap(self, rows, cols):
        self.t_rows, self.t_cols = rows, cols
        self.t_actions = 0
        self.t_noop = 0
        self.t_checks = 0
        self.t_trace = [self.t_snap()]

    def t_snap(self) -> Snap:
        m = np.zeros((self.t_rows, self.t_cols), dtype=np.int64)
        for x, y in self.markers:
            m[y - 1, x - 1] += 1
        x, y = self.hero.position
        return Snap((int(y) - 1, int(x) - 1), _CM_FACING_INV[tuple(self.hero.facing)], _mtuple(m))

    def _act(self, fn):
        self.t_actions += 1
        try:
            return fn(self)
        finally:
            s = self.t_snap()
            if s != self.t_trace[-1]:
                self.t_trace.append(s)
            else:
                self.t_noop += 1

    def move(self):
        return self._act(_cm_karel.Karel.move)

    def turnLeft(self):
        return self._act(_cm_karel.Karel.turn_left)

    def turnRight(self):
        return self._act(_cm_karel.Karel.turn_right)

    def pickMarker(self):
        return self._act(_cm_karel.Karel.pick_marker)

    def putMarker(self):
        return self._act(_cm_karel.Karel.put_marker)

    def _cond(self, fn):
        self.t_checks += 1
        return fn(self)

    def frontIsClear(self):
        return self._cond(_cm_karel.Karel.front_is_clear)

    def leftIsClear(self):
        return self._cond(_cm_karel.Karel.left_is_clear)

    def rightIsClear(self):
        return self._cond(_cm_karel.Karel.right_is_clear)

    def markersPresent(self):
        return self._cond(_cm_karel.Karel.markers_present)

    def noMarkersPresent(self):
        return self._cond(_cm_karel.Karel.no_markers_present)


_CM_PARSER = None


def _cm_parser():
    global _CM_PARSER
    if _CM_PARSER is None:
        with contextlib.redirect_stdout(io.StringIO()):
            _CM_PARSER = _cm.KarelForSynthesisParser()
    return _CM_PARSER


class OracleSyntaxError(Exception):
    pass


def run_carpedm20(
    program: str, world: PlainWorld, max_func_call: int = CARPEDM20_MAX_FUNC_CALL
) -> OracleResult:
    """Run token-syntax `program` on `world` with karel 1.3.0's KarelForSynthesisParser."""
    parser = _cm_parser()
    parser.max_func_call = max_func_call
    k = _CarpedmTap(state=to_carpedm20_state(world))
    k._setup_tap(world.rows, world.cols)
    parser.karel = k
    out = io.StringIO()
    outcome, reason = "finished", None
    with contextlib.redirect_stdout(out):
        try:
            # lexer= is essential: by default ply uses the last lexer built by ANY package.
            parser.run(program, lexer=parser.lexer)
        except _cm_utils.TimeoutError:
            outcome, reason = "limit", "statement-call limit"
        except TypeError as e:  # p_error only prints; run() then calls None
            raise OracleSyntaxError(
                f"carpedm20 rejected {program!r}: {out.getvalue().strip()} ({e})"
            ) from e
    text = out.getvalue()
    if text.strip():  # 'Illegal character' / 'Syntax error' are printed, not raised
        raise OracleSyntaxError(f"carpedm20 complained about {program!r}: {text.strip()}")
    return OracleResult(
        outcome=outcome,
        reason=reason,
        final=k.t_snap(),
        trace=k.t_trace,
        actions=k.t_actions,
        condition_checks=k.t_checks,
        noop_actions=k.t_noop,
        stdout=text,
        extra={"call_counter": parser.call_counter[0]},
    )


# ---------------------------------------------------------------------------------------------
# karel-for-synthesis 1.4.0 (Bunel et al.)
# ---------------------------------------------------------------------------------------------

_KFS_CHANNEL = {"N": 0, "E": 1, "S": 2, "W": 3}
_KFS_REASON = {
    "move": "move into wall",
    "pickMarker": "pick from empty cell",
    "putMarker": "too many markers on a cell",
}


def to_kfs_grid(w: PlainWorld) -> np.ndarray:
    if w.markers.max(initial=0) > KFS_MAX_MARKERS:
        raise ValueError("karel-for-synthesis grids hold at most 9 markers per cell")
    H, W = w.rows + 2, w.cols + 2
    g = np.zeros((15, H, W), dtype=bool)
    g[5, 0, :] = g[5, -1, :] = g[5, :, 0] = g[5, :, -1] = True
    # our row r (0 = top) is Bunel row rows - r (row 0 = bottom border)
    g[4, 1:-1, 1:-1] = w.walls[::-1, :]
    for r, c in zip(*np.nonzero(w.markers), strict=False):
        g[5 + int(w.markers[r, c]), w.rows - r, c + 1] = True
    g[_KFS_CHANNEL[w.direction], w.rows - w.hero[0], w.hero[1] + 1] = True
    return g


def kfs_grid_snap(g: np.ndarray, rows: int, cols: int) -> Snap:
    inner = g[:, 1 : rows + 1, 1 : cols + 1][:, ::-1, :]  # back to row 0 = top
    counts = np.zeros((rows, cols), dtype=np.int64)
    for n in range(1, 10):
        counts[inner[5 + n]] = n
    ys, xs = np.nonzero(inner[:4].any(axis=0))
    (d,) = np.nonzero(inner[:4].any(axis=(1, 2)))
    assert len(ys) == 1 and len(d) == 1, "invalid hero channels"
    return Snap((int(ys[0]), int(xs[0])), DIRECTIONS[int(d[0])], _mtuple(counts))


class _KfsTap(_KfsRuntime):
    """KarelRuntime recording a snapshot after each state-changing action and counting
    condition evaluations. The parser binds ``getattr(self.karel, 'turnLeft')`` etc. at parse
    time, so this object must be installed before the first parse on its executor."""

    def _setup_tap(self, rows, cols):
        self.t_rows, self.t_cols = rows, cols
        self.t_actions = 0
        self.t_checks = 0
        self.t_failed = None
        self.t_in_action = False
        self.t_trace = [self.t_snap()]

    def t_snap(self) -> Snap:
        return kfs_grid_snap(self.world, self.t_rows, self.t_cols)

    def _act(self, name, fn, metadata):
        self.t_actions += 1
        self.t_in_action = True
        try:
            return fn(self, metadata)
        except _kfs.ExecutorRuntimeException:
            self.t_failed = name  # strict mode: the failed action raised from its callback
            raise
        finally:
            self.t_in_action = False
            s = self.t_snap()
            if s != self.t_trace[-1]:
                self.t_trace.append(s)

    def move(self, metadata=None):
        return self._act("move", _KfsRuntime.move, metadata)

    def turnLeft(self, metadata=None):
        return self._act("turnLeft", _KfsRuntime.turn_left, metadata)

    def turnRight(self, metadata=None):
        return self._act("turnRight", _KfsRuntime.turn_right, metadata)

    def pickMarker(self, metadata=None):
        return self._act("pickMarker", _KfsRuntime.pick_marker, metadata)

    def putMarker(self, metadata=None):
        return self._act("putMarker", _KfsRuntime.put_marker, metadata)

    def _cond(self, fn):
        if not self.t_in_action:  # move() itself calls self.frontIsClear()
            self.t_checks += 1
        return fn(self)

    def frontIsClear(self):
        return self._cond(_KfsRuntime.front_is_clear)

    def leftIsClear(self):
        return self._cond(_KfsRuntime.left_is_clear)

    def rightIsClear(self):
        return self._cond(_KfsRuntime.right_is_clear)

    def markersPresent(self):
        return self._cond(_KfsRuntime.markers_present)

    def noMarkersPresent(self):
        return self._cond(_KfsRuntime.no_markers_present)


_KFS_EXECUTOR = None


def _kfs_executor():
    global _KFS_EXECUTOR
    if _KFS_EXECUTOR is None:
        ex = _KfsExecutor(action_limit=KFS_EVENT_LIMIT)
        ex.parser.karel = _KfsTap()
        _KFS_EXECUTOR = ex
    return _KFS_EXECUTOR


def run_kfs(program: str, world: PlainWorld) -> OracleResult:
    """Run token-syntax `program` on `world` with karel_for_synthesis (strict, no trace mode)."""
    ex = _kfs_executor()
    tap = ex.parser.karel
    grid = to_kfs_grid(world)
    # execute() calls tap.init_from_array(copy) itself; set up the tap on the same geometry.
    tap.init_from_array(grid.copy())
    tap._setup_tap(world.rows, world.cols)
    outcome, reason = "finished", None
    try:
        res = ex.execute(program.split(), grid)
        assert res.result is not None
        final = kfs_grid_snap(res.result, world.rows, world.cols)
        assert final == tap.t_snap()
    except _kfs.ExecutorSyntaxException as e:
        raise OracleSyntaxError(
            f"karel-for-synthesis rejected {program!r}: {e.__context__!r}"
        ) from e
    except _kfs.ExecutorRuntimeException as e:
        if isinstance(e.__context__, _kfs_errors.TimeoutError):
            outcome, reason = "limit", "event limit"
        else:
            assert tap.t_failed is not None, "runtime exception without a failed action"
            outcome, reason = "crashed", _KFS_REASON[tap.t_failed]
        final = tap.t_snap()
    return OracleResult(
        outcome=outcome,
        reason=reason,
        final=final,
        trace=tap.t_trace,
        actions=tap.t_actions,
        condition_checks=tap.t_checks,
        failed_action=tap.t_failed if outcome == "crashed" else None,
    )


# ---------------------------------------------------------------------------------------------
# Seeded generators (independent of tracesynth's own generator)
# ---------------------------------------------------------------------------------------------

CONDITIONS = ("frontIsClear", "leftIsClear", "rightIsClear", "markersPresent", "noMarkersPresent")
ACTIONS = ("move", "turnLeft", "turnRight", "pickMarker", "putMarker")


@dataclass
class Dialect:
    name: str
    repeat_range: tuple[int, int]
    allow_empty: bool
    max_markers: int


CARPEDM20 = Dialect("karel", CARPEDM20_REPEAT_RANGE, allow_empty=False, max_markers=10)
KFS = Dialect(
    "karel-for-synthesis", KFS_REPEAT_RANGE, allow_empty=True, max_markers=KFS_MAX_MARKERS
)


def random_program(
    rng: random.Random,
    dialect: Dialect,
    max_depth: int = 4,
    max_len: int = 4,
    p_control: float = 0.45,
    p_not: float = 0.3,
    p_empty: float = 0.08,
    actions: tuple[str, ...] = ACTIONS + ("move", "move"),
) -> str:
    """A random token-syntax program valid for `dialect`'s oracle parser. `actions` is the
    multiset primitive actions are drawn from (default: biased towards move, to bump walls)."""

    def cond():
        c = rng.choice(CONDITIONS)
        if rng.random() < p_not:
            return ["not", "c(", c, "c)"]
        return [c]

    def block(depth):
        if dialect.allow_empty and rng.random() < p_empty:
            return []
        n = rng.randint(1, max_len)
        out = []
        for _ in range(n):
            out += stmt(depth)
        return out

    def stmt(depth):
        if depth >= max_depth or rng.random() >= p_control:
            return [rng.choice(actions)]
        kind = rng.choice(("IF", "IFELSE", "WHILE", "REPEAT", "REPEAT"))
        if kind == "IF":
            return ["IF", "c(", *cond(), "c)", "i(", *block(depth + 1), "i)"]
        if kind == "IFELSE":
            return [
                "IFELSE",
                "c(",
                *cond(),
                "c)",
                "i(",
                *block(depth + 1),
                "i)",
                "ELSE",
                "e(",
                *block(depth + 1),
                "e)",
            ]
        if kind == "WHILE":
            return ["WHILE", "c(", *cond(), "c)", "w(", *block(depth + 1), "w)"]
        lo, hi = dialect.repeat_range
        n = rng.randint(lo, hi) if rng.random() < 0.5 else rng.randint(lo, min(hi, lo + 4))
        return ["REPEAT", f"R={n}", "r(", *block(depth + 1), "r)"]

    body = block(0)
    return " ".join(["DEF", "run", "m(", *body, "m)"])


def random_world(rng: random.Random, dialect: Dialect, rows: int, cols: int) -> PlainWorld:
    wall_p = rng.choice((0.0, 0.1, 0.2, 0.3))
    walls = np.array(
        [[rng.random() < wall_p for _ in range(cols)] for _ in range(rows)], dtype=bool
    )
    hero = (rng.randrange(rows), rng.randrange(cols))
    walls[hero] = False
    markers = np.zeros((rows, cols), dtype=np.int64)
    mode = rng.random()
    mark_p = rng.choice((0.0, 0.1, 0.3, 0.6))
    for r in range(rows):
        for c in range(cols):
            if walls[r, c] or rng.random() >= mark_p:
                continue
            if mode < 0.25:  # heavy cells: exercise the marker cap
                markers[r, c] = rng.randint(dialect.max_markers - 2, dialect.max_markers)
            else:
                markers[r, c] = rng.randint(1, 3)
    return PlainWorld(rows, cols, walls, markers, hero, rng.choice(DIRECTIONS))


def random_size(rng: random.Random) -> tuple[int, int]:
    u = rng.random()
    if u < 0.15:
        return rng.randint(1, 2), rng.randint(1, 3)
    if u < 0.3:
        n = rng.randint(1, 12)
        return n, n
    return rng.randint(1, 12), rng.randint(1, 12)
