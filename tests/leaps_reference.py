"""An independent Python implementation of the LEAPS Karel tasks and their semantics, as
prog_policies (commit 9839058, GPL-3.0) implements them, written for differential tests from
the behaviour summarised in ``shared/reference/leaps-tasks.md`` (none of its code is copied).

The world, the token syntax and the run are :mod:`leaps_reference_world`'s (re-exported here:
:func:`parse`, :class:`Env`, :func:`run`, :func:`evaluate`); this module holds the tasks.
``TASKS`` maps each prog_policies task class name to its task; ``task.instance(seed)`` builds
instance ``seed`` exactly as ``Task(seed=seed)`` does, with numpy's ``RandomState``.
"""

from __future__ import annotations

import math

import numpy as np
from leaps_reference_world import (
    ACTIONS,
    CRASH_PENALTY,
    DELTAS,
    MAX_CALLS,
    MAX_MARKERS,
    PERCEPTIONS,
    Env,
    evaluate,
    parse,
    run,
)

__all__ = [
    "ACTIONS",
    "CRASH_PENALTY",
    "DELTAS",
    "MAX_CALLS",
    "MAX_MARKERS",
    "PERCEPTIONS",
    "TASKS",
    "Env",
    "Task",
    "clean_house_candidates",
    "evaluate",
    "parse",
    "run",
]


# -- the tasks ----------------------------------------------------------------------------


def _bordered(h: int, w: int, empty_channel: bool = True) -> np.ndarray:
    t = np.zeros((16, h, w), dtype=bool)
    t[4, 0, :] = t[4, h - 1, :] = t[4, :, 0] = t[4, :, w - 1] = True
    if empty_channel:
        t[5] = True
    return t


def _mark(t: np.ndarray, r: int, c: int, n: int = 1) -> None:
    t[5:, r, c] = False
    t[5 + n, r, c] = True


class Task:
    """A task: ``size`` (H, W, border included) and ``build(rng, h, w)`` returning the
    initial tensor and a factory of the per-episode reward function."""

    def __init__(self, size, build) -> None:
        self.size = size
        self._build = build

    def instance(self, seed: int, size=None):
        rng = np.random.RandomState(seed)
        h, w = size or self.size
        tensor, make_reward = self._build(rng, h, w)
        return Env(tensor), make_reward()


def _progress(previous: list, now: float, scale: float) -> float:
    reward = (previous[0] - now) / scale
    previous[0] = now
    return reward


def _stair_climber(sparse: bool):
    def build(rng, h, w):
        t = _bordered(h, w)
        for i in range(1, w - 2):
            t[4, h - i - 1, i + 1] = t[4, h - i - 1, i + 2] = True
        stairs = [(h - i - 1, i) for i in range(1, w - 1)]
        valid = set(stairs) | {(h - i - 2, i) for i in range(1, w - 2)}
        start = rng.randint(0, len(stairs) - 1)
        goal = stairs[rng.randint(start + 1, len(stairs))]
        t[1, stairs[start][0], stairs[start][1]] = True
        _mark(t, *goal)
        first = abs(stairs[start][0] - goal[0]) + abs(stairs[start][1] - goal[1])

        def make():
            previous = [first]

            def reward(env):
                distance = abs(env.r - goal[0]) + abs(env.c - goal[1])
                at_goal = (env.r, env.c) == goal
                if sparse:
                    if at_goal:
                        return True, 1.0
                    return ((env.r, env.c) not in valid), (
                        0.0 if (env.r, env.c) in valid else CRASH_PENALTY
                    )
                r = _progress(previous, distance, first)
                if (env.r, env.c) not in valid:
                    return True, CRASH_PENALTY
                return at_goal, r

            return reward

        return t, make

    return build


def _maze(sparse: bool):
    def build(rng, h, w):
        t = np.zeros((16, h, w), dtype=bool)
        t[4] = True
        start = (h - 2, 1)
        t[1, start[0], start[1]] = True
        t[4, start[0], start[1]] = False
        visited = np.zeros((h, w), dtype=bool)
        visited[start] = True
        stack = [start]
        while stack:
            r, c = stack.pop()
            around = [
                (r + dr, c + dc)
                for dr, dc in ((-2, 0), (2, 0), (0, -2), (0, 2))
                if 0 < r + dr < h - 1 and 0 < c + dc < w - 1
            ]
            around = [list(p) for p in around]
            rng.shuffle(around)
            for nr, nc in around:
                if not visited[nr, nc]:
                    visited[nr, nc] = True
                    t[4, (r + nr) // 2, (c + nc) // 2] = False
                    t[4, nr, nc] = False
                    stack.append((nr, nc))
        t[5] = True
        while True:
            gr, gc = rng.randint(1, h - 1), rng.randint(1, w - 1)
            if not t[4, gr, gc] and not t[1, gr, gc]:
                break
        _mark(t, gr, gc)
        first = abs(start[0] - gr) + abs(start[1] - gc)

        def make():
            previous = [first]

            def reward(env):
                at_goal = (env.r, env.c) == (gr, gc)
                if sparse:
                    return at_goal, 1.0 if at_goal else 0.0
                return at_goal, _progress(previous, abs(env.r - gr) + abs(env.c - gc), first)

            return reward

        return t, make

    return build


def _top_off(sparse: bool):
    def build(rng, h, w):
        t = _bordered(h, w, empty_channel=False)
        t[1, h - 2, 1] = True
        cells = [[h - 2, i] for i in range(2, w - 1)]
        rng.shuffle(cells)
        m = rng.randint(1, len(cells))
        marked = [tuple(x) for x in cells[:m]]
        for r, c in marked:
            t[6, r, c] = True

        def make():
            previous = [0]

            def reward(env):
                correct = 0
                for r, c in marked:
                    if env.grid[r, c] == 2:
                        correct += 1
                    elif env.grid[r, c] == 0:
                        return True, CRASH_PENALTY
                total = int(env.grid.sum())
                gain = (correct - previous[0]) / m
                previous[0] = correct
                if sparse and correct == m:  # the sparse class checks completion last
                    return True, 1.0
                if total > correct + m:
                    return True, CRASH_PENALTY
                if correct == m:
                    return True, gain
                return False, 0.0 if sparse else gain

            return reward

        return t, make

    return build


def _four_corners(sparse: bool):
    def build(rng, h, w):
        t = _bordered(h, w, empty_channel=False)
        t[1, h - 2, rng.randint(2, w - 2)] = True
        corners = [(1, 1), (h - 2, 1), (1, w - 2), (h - 2, w - 2)]

        def make():
            previous = [0]

            def reward(env):
                placed = int(env.grid.sum())
                correct = sum(1 for r, c in corners if env.grid[r, c])
                gain = (correct - previous[0]) / 4
                previous[0] = correct
                if placed > correct:
                    return True, CRASH_PENALTY
                if correct == 4:
                    return True, 1.0 if sparse else gain
                return False, 0.0 if sparse else gain

            return reward

        return t, make

    return build


def _collect(initial_total, sparse: bool):
    """Harvester's and CleanHouse's reward: progress in picking every marker; a put fails.
    The sparse classes never update their previous count, so there only a total above the
    initial one fails."""
    previous = [initial_total]

    def reward(env):
        now = int(env.grid.sum())
        gain = (previous[0] - now) / initial_total
        grew = now > previous[0]
        if not sparse:
            previous[0] = now
        if grew:
            return True, CRASH_PENALTY
        if now == 0:
            return True, 1.0 if sparse else gain
        return False, 0.0 if sparse else gain

    return reward


def _harvester(sparse: bool):
    def build(rng, h, w):
        t = _bordered(h, w, empty_channel=False)
        t[1, h - 2, rng.randint(2, w - 2)] = True
        t[6, 1 : h - 1, 1 : w - 1] = True
        return t, lambda: _collect((h - 2) * (w - 2), sparse)

    return build


CLEAN_HOUSE_MAP = (
    "######################",
    "#..##########S#......#",
    "#..#........k.#####.##",
    "##.#......x.........##",
    "##........#x........##",
    "###.#.###.#x.###.#.###",
    "#...#...#.x..#...#..##",
    "#...#...#....#...#...#",
    "#...#...#....#...##..#",
    "#...#...##..##...##.##",
    "#...#...##..##...#..##",
    "#...#...##..##...#..##",
    "#...#...##..##...#..##",
    "######################",
)


def clean_house_candidates(h: int = 14, w: int = 22) -> list:
    """The cells CleanHouse may mark, in the order CPython's set iteration gives them (the
    order its shuffle starts from): built as prog_policies builds its set (walls scanned row by
    row, each wall's up, down, left, right free neighbour added), less the 6 barred cells."""
    wall = np.array([[ch == "#" for ch in row] for row in CLEAN_HOUSE_MAP])
    found = set()
    for y in range(h):
        for x in range(w):
            if wall[y, x]:
                if y - 1 > 0 and not wall[y - 1, x]:
                    found.add((y - 1, x))
                if y + 1 < h - 1 and not wall[y + 1, x]:
                    found.add((y + 1, x))
                if x - 1 > 0 and not wall[y, x - 1]:
                    found.add((y, x - 1))
                if x + 1 < w - 1 and not wall[y, x + 1]:
                    found.add((y, x + 1))
    barred = {(1, 13), (2, 12), (3, 10), (4, 11), (5, 11), (6, 10)}
    return list(found - barred)


def _clean_house(sparse: bool):
    def build(rng, h, w):
        if (h, w) != (14, 22):
            raise ValueError("CleanHouse's map is 14 x 22")
        t = np.zeros((16, h, w), dtype=bool)
        t[5] = True
        t[4] = np.array([[ch == "#" for ch in row] for row in CLEAN_HOUSE_MAP])
        t[2, 1, 13] = True
        cells = clean_house_candidates(h, w)
        rng.shuffle(cells)
        for r, c in cells[:10]:
            _mark(t, r, c)
        _mark(t, 2, 12)
        return t, lambda: _collect(11, sparse)

    return build


def _door_key(rng, h, w):
    t = _bordered(h, w)
    wall = math.ceil(w / 2)
    t[4, :, wall] = True
    key = (rng.randint(1, h - 1), rng.randint(1, wall))
    goal = (rng.randint(1, h - 1), rng.randint(wall + 1, w - 1))
    _mark(t, *key)
    _mark(t, *goal)
    while True:
        r, c = rng.randint(1, h - 1), rng.randint(1, wall)
        if not t[6, r, c]:
            break
    t[1, r, c] = True
    doors = [(2, wall), (3, wall)]

    def make():
        locked = [True]

        def reward(env):
            total = int(env.grid.sum())
            if locked[0]:
                if total > 2:
                    return True, CRASH_PENALTY
                if env.grid[key] == 0:
                    locked[0] = False
                    for door in doors:
                        env.t[4][door] = False
                    return False, 0.5
                return False, 0.0
            if total > 1:
                return True, 0.5 if env.grid[goal] == 2 else CRASH_PENALTY
            if total == 0:
                return True, CRASH_PENALTY
            return False, 0.0

        return reward

    return t, make


def _one_stroke(rng, h, w):
    t = _bordered(h, w)
    x, y = rng.randint(1, w - 1), rng.randint(1, h - 1)
    t[1, y, x] = True
    cells = (h - 2) * (w - 2)

    def make():
        last, visited = [(y, x)], [0]

        def reward(env):
            here = (env.r, env.c)
            gain = 0.0
            if here != last[0]:
                visited[0] += 1
                gain = 1.0 / cells
                env.t[4][last[0]] = True
            last[0] = here
            return visited[0] == cells, gain

        return reward

    return t, make


def _seeder(rng, h, w):
    t = _bordered(h, w)
    x = rng.randint(2, w - 2)
    y = rng.randint(1, h - 1)
    t[1, y, x] = True
    cells = (h - 2) * (w - 2)

    def make():
        previous = [0]

        def reward(env):
            now = int(env.grid.sum())
            gain = (now - previous[0]) / cells
            fell = now < previous[0]
            previous[0] = now
            if (env.grid > 1).any() or fell:
                return True, CRASH_PENALTY
            return now == cells, gain

        return reward

    return t, make


def _snake(rng, h, w):
    t = _bordered(h, w)
    x = rng.randint(2, w - 2)
    y = rng.randint(1, h - 1)
    t[1, y, x] = True
    while True:
        fr, fc = rng.randint(1, h - 1), rng.randint(1, w - 1)
        if not t[1, fr, fc]:
            break
    _mark(t, fr, fc)

    def make():
        # Later food comes from the instance's generator, continuing after generation.
        body, length, food = [(y, x)], [2], [(fr, fc)]

        def reward(env):
            here = (env.r, env.c)
            gain, ended = 0.0, False
            if here == food[0]:
                length[0] += 1
                env.t[6][food[0]] = False
                env.t[5][food[0]] = True
                gain = 1 / 20
                if length[0] == 22:
                    ended = True
                else:
                    while True:
                        r, c = rng.randint(1, h - 1), rng.randint(1, w - 1)
                        if not env.t[1, r, c] and not env.t[4, r, c]:
                            break
                    env.t[6, r, c] = True
                    env.t[5, r, c] = False
                    food[0] = (r, c)
            if here in body[:-1]:
                return True, CRASH_PENALTY
            if here != body[-1]:
                env.t[6][body[-1]] = True
                env.t[5][body[-1]] = False
                body.append(here)
                if len(body) > length[0]:
                    tail = body.pop(0)
                    env.t[6][tail] = False
                    env.t[5][tail] = True
            return ended, gain

        return reward

    return t, make


TASKS = {
    "StairClimber": Task((12, 12), _stair_climber(False)),
    "StairClimberSparse": Task((12, 12), _stair_climber(True)),
    "Maze": Task((12, 12), _maze(False)),
    "MazeSparse": Task((12, 12), _maze(True)),
    "TopOff": Task((12, 12), _top_off(False)),
    "TopOffSparse": Task((12, 12), _top_off(True)),
    "FourCorners": Task((12, 12), _four_corners(False)),
    "FourCornersSparse": Task((12, 12), _four_corners(True)),
    "Harvester": Task((8, 8), _harvester(False)),
    "HarvesterSparse": Task((8, 8), _harvester(True)),
    "CleanHouse": Task((14, 22), _clean_house(False)),
    "CleanHouseSparse": Task((14, 22), _clean_house(True)),
    "DoorKey": Task((8, 8), _door_key),
    "OneStroke": Task((8, 8), _one_stroke),
    "Seeder": Task((8, 8), _seeder),
    "Snake": Task((8, 8), _snake),
}
"""Every prog_policies Karel task class, at the paper's size."""
