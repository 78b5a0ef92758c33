"""The world, token syntax and run of the independent LEAPS reference (:mod:`leaps_reference`
holds its tasks), as prog_policies (commit 9839058, GPL-3.0) implements them, written for
differential tests from the behaviour summarised in ``shared/reference/leaps-tasks.md`` (none
of its code is copied).

It keeps the two representations prog_policies keeps, because its quirks live between them:
the boolean state tensor ``t`` (16 x H x W: heading N/E/S/W, wall, 0..10 markers) and the
integer marker grid read from the tensor once, at load, and then changed only by picks and
puts. Sensors read the tensor's wall channel and the grid; Snake writes only the tensor.

- :func:`parse` reads the LEAPS token syntax into nested tuples.
- :class:`Env` is the world under ``crashable=False, leaps_behaviour=True``, 10,000 calls.
- :func:`run` executes a program as a generator that yields after each primitive action.
- :func:`evaluate` is ``BaseTask.evaluate_program``: the return of one run.
"""

from __future__ import annotations

import numpy as np

MAX_CALLS = 10_000
MAX_MARKERS = 10
CRASH_PENALTY = -1.0
DELTAS = ((-1, 0), (0, 1), (1, 0), (0, -1))  # N, E, S, W
ACTIONS = ("move", "turnLeft", "turnRight", "pickMarker", "putMarker")
PERCEPTIONS = ("frontIsClear", "leftIsClear", "rightIsClear", "markersPresent", "noMarkersPresent")


# -- the token syntax ---------------------------------------------------------------------


def parse(text: str):
    """A program ``DEF run m( ... m)`` as ``("seq", [stmt, ...])``; statements are
    ``("act", name)``, ``("if", cond, body)``, ``("ifelse", cond, body, orelse)``,
    ``("while", index, cond, body)`` (``index`` numbers the WHILE nodes) and
    ``("repeat", n, body)``; conditions ``("p", name)`` and ``("not", cond)``."""
    tokens = text.split()
    pos = 0
    whiles = 0

    def take(expected=None):
        nonlocal pos
        token = tokens[pos]
        if expected is not None and token != expected:
            raise ValueError(f"expected {expected!r} at token {pos}, got {token!r}")
        pos += 1
        return token

    def cond():
        take("c(")
        if tokens[pos] == "not":
            take("not")
            inner = cond()
            take("c)")
            return ("not", inner)
        name = take()
        if name not in PERCEPTIONS:
            raise ValueError(f"unknown perception {name!r}")
        take("c)")
        return ("p", name)

    def block(close):
        body = []
        while tokens[pos] != close:
            body.append(stmt())
        take(close)
        return ("seq", body)

    def stmt():
        nonlocal whiles
        token = take()
        if token in ACTIONS:
            return ("act", token)
        if token == "WHILE":
            c = cond()
            take("w(")
            whiles += 1
            index = whiles
            return ("while", index, c, block("w)"))
        if token == "IF":
            c = cond()
            take("i(")
            return ("if", c, block("i)"))
        if token == "IFELSE":
            c = cond()
            take("i(")
            body = block("i)")
            take("ELSE")
            take("e(")
            return ("ifelse", c, body, block("e)"))
        if token.startswith("R="):
            raise ValueError("REPEAT expected before R=")
        if token == "REPEAT":
            n = int(take().removeprefix("R="))
            take("r(")
            return ("repeat", n, block("r)"))
        raise ValueError(f"unexpected token {token!r}")

    take("DEF")
    take("run")
    take("m(")
    program = block("m)")
    if pos != len(tokens):
        raise ValueError("tokens after the program")
    return program


# -- the world ----------------------------------------------------------------------------


class Env:
    """A LEAPS Karel world: tensor, marker grid, hero, call counter and crash flag."""

    def __init__(self, tensor: np.ndarray) -> None:
        self.t = tensor.copy()
        d, r, c = (int(x) for x in np.argwhere(self.t[:4])[0])
        self.r, self.c, self.d = r, c, d
        self.grid = self.t[5:].argmax(axis=0).astype(np.int64)
        self.calls = 0
        self.crashed = False

    @property
    def shape(self) -> tuple[int, int]:
        return self.t.shape[1], self.t.shape[2]

    def clear(self, r: int, c: int) -> bool:
        h, w = self.shape
        return 0 <= r < h and 0 <= c < w and not self.t[4, r, c]

    def _ahead(self, d: int) -> bool:
        dr, dc = DELTAS[d]
        return self.clear(self.r + dr, self.c + dc)

    def _count(self) -> None:
        self.calls += 1
        if self.calls > MAX_CALLS:
            self.crashed = True

    def perceive(self, name: str) -> bool:
        self._count()
        here = self.grid[self.r, self.c]
        return {
            "frontIsClear": lambda: self._ahead(self.d),
            "leftIsClear": lambda: self._ahead((self.d + 3) % 4),
            "rightIsClear": lambda: self._ahead((self.d + 1) % 4),
            "markersPresent": lambda: bool(here > 0),
            "noMarkersPresent": lambda: bool(here == 0),
        }[name]()

    def act(self, name: str) -> None:
        self._count()
        getattr(self, "_" + name)()

    def _face(self, d: int) -> None:
        self.t[self.d, self.r, self.c] = False
        self.d = d
        self.t[d, self.r, self.c] = True

    def _move(self) -> None:
        dr, dc = DELTAS[self.d]
        r, c = self.r + dr, self.c + dc
        if not self.crashed and self.clear(r, c):
            self.t[self.d, self.r, self.c] = False
            self.r, self.c = r, c
            self.t[self.d, r, c] = True
        else:
            self._face((self.d + 2) % 4)

    def _turnLeft(self) -> None:  # noqa: N802 (the action's name)
        self._face((self.d + 3) % 4)

    def _turnRight(self) -> None:  # noqa: N802
        self._face((self.d + 1) % 4)

    def _pickMarker(self) -> None:  # noqa: N802
        n = self.grid[self.r, self.c]
        if n > 0:
            self.t[5 + n, self.r, self.c] = False
            self.t[4 + n, self.r, self.c] = True
            self.grid[self.r, self.c] -= 1

    def _putMarker(self) -> None:  # noqa: N802
        n = self.grid[self.r, self.c]
        if n < MAX_MARKERS:
            self.t[5 + n, self.r, self.c] = False
            self.t[6 + n, self.r, self.c] = True
            self.grid[self.r, self.c] += 1

    def key(self) -> tuple:
        """What prog_policies' state equality compares: hero and marker grid."""
        return (self.r, self.c, self.d, self.grid.tobytes())

    def walls(self) -> np.ndarray:
        return self.t[4].copy()


# -- the interpreter ----------------------------------------------------------------------


def _cond(cond, env: Env) -> bool:
    if cond[0] == "not":
        return not _cond(cond[1], env)
    return env.perceive(cond[1])


def run(node, env: Env, seen: dict | None = None):
    """Runs ``node`` on ``env``, yielding each primitive action's name after it took effect.
    ``seen`` holds each WHILE node's recorded states (the repeat guard)."""
    seen = {} if seen is None else seen
    kind = node[0]
    if kind == "seq":
        for child in node[1]:
            yield from run(child, env, seen)
    elif kind == "act":
        if not env.crashed:
            env.act(node[1])
            yield node[1]
    elif kind == "if":
        if _cond(node[1], env):
            yield from run(node[2], env, seen)
    elif kind == "ifelse":
        yield from run(node[2] if _cond(node[1], env) else node[3], env, seen)
    elif kind == "repeat":
        for _ in range(node[1]):
            yield from run(node[2], env, seen)
    elif kind == "while":
        states = seen.setdefault(node[1], set())
        while _cond(node[2], env):
            key = env.key()
            if key in states:
                env.crashed = True
            states.add(key)
            if env.crashed:
                return
            yield from run(node[3], env, seen)


def evaluate(task, program, seed: int) -> float:
    """The return of ``program`` (text or parsed) on instance ``seed`` of ``task``."""
    if isinstance(program, str):
        program = parse(program)
    env, reward = task.instance(seed)
    total = 0.0
    for _ in run(program, env):
        terminated, r = reward(env)
        total += r
        if terminated or env.crashed:
            break
    return total
