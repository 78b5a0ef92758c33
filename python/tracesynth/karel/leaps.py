"""The LEAPS / KAREL-HARD tasks (prog_policies' ten Karel task families) and their program
evaluation as Carvalho et al. (ICLR 2024) score it.

The tasks are part of the standard task set under prog_policies' class names (``TASKS``), so
``gym.make("KarelDemo-v0", task="Maze")`` plays one; :func:`evaluate` runs a program once on
each of a task's instances, computing the task's reward after each primitive action, as
prog_policies' ``BaseTask.evaluate_program`` does.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from tracesynth import _core

TASKS = tuple(_core.LEAPS_TASK_NAMES)
"""prog_policies' task class names (``prog_policies/karel_tasks/__init__.py``)."""

MAX_EPISODE_STEPS = 10_000
"""Every task's step limit: prog_policies' budget of 10,000 calls, one per agent action."""


def env_id(task: str) -> str:
    """The Gymnasium id a task is registered under: ``Karel-<task>-v0``."""
    return f"Karel-{task}-v0"


PAPER_SEEDS = range(16)
"""The instances the paper scores a program on: ``RandomState(0)`` to ``RandomState(15)``."""


@dataclass(frozen=True)
class Episode:
    """One run of a program on one instance."""

    ret: float
    """The sum of the rewards."""
    actions: int
    """The primitive actions performed."""
    terminated: bool
    """Whether the task ended the episode (success or failure) rather than the program."""


@dataclass(frozen=True)
class Score:
    """A program's mean return over instances, and each episode."""

    mean: float
    episodes: tuple[Episode, ...]


def evaluate(
    task: str,
    program: str,
    seeds: Iterable[int] = PAPER_SEEDS,
    size: tuple[int, int] | None = None,
) -> Score:
    """Scores ``program`` (LEAPS token syntax, ``DEF run m( ... m)``) on the instances
    ``seeds`` (each in ``0..2**32``, at most 65,536 of them) of the LEAPS task ``task`` at
    ``size`` (``(H, W)`` with the border; the task's paper size by default), under the ``leaps``
    semantics. Each run stops at the task's termination or when the program stops (its end,
    the 10,000-call budget, the WHILE guard), with no penalty for stopping. Runs go in parallel
    in Rust without the GIL; the result does not depend on the thread count. ``ValueError``
    names a bad task, program, seed or size.

    >>> from tracesynth import leaps
    >>> program = "DEF run m( WHILE c( noMarkersPresent c) w( turnLeft move turnRight move w) m)"
    >>> leaps.evaluate("StairClimberSparse", program).mean
    1.0
    """
    mean, episodes = _core.leaps_evaluate(task, program, list(seeds), size)
    return Score(mean, tuple(Episode(*e) for e in episodes))


DSL_WEIGHTS = {
    "Start": 1.0,
    "Stmts=Stmt": 0.5,
    "Stmts=(Stmt; Stmts)": 0.5,
    "Stmt=Action": 0.4,
    "WHILE": 0.3,
    "IF": 0.16,
    "IFELSE": 0.08,
    "REPEAT": 0.06,
    "move": 0.5,
    "turnLeft": 0.15,
    "turnRight": 0.15,
    "pickMarker": 0.1,
    "putMarker": 0.1,
    "Cond=Test": 0.9,
    "NOT": 0.1,
    "frontIsClear": 0.5,
    "leftIsClear": 0.15,
    "rightIsClear": 0.15,
    "markersPresent": 0.1,
    "noMarkersPresent": 0.1,
}
"""prog_policies' program-sampling distribution (``base/dsl.py``, ``karel/dsl.py``) on the
``karel`` grammar's rules: a statement is a sequence (0.5), an action (0.2), WHILE (0.15), IF
(0.08), IFELSE (0.04) or REPEAT (0.03), here split into ``Stmts`` (sequence or not) and
``Stmt`` (the rest, renormalised); a condition a perception (0.9) or ``not`` (0.1). Each
``R=n`` has 1/20 (the count is uniform over 0..19)."""


DSL_COUNT_SCALE = 10_000
"""Counts per unit of :data:`DSL_WEIGHTS`: large enough that HYSYNTH's Laplace smoothing (1
added to every count, as the thesis does) moves no rule's probability by more than about 1%."""


def dsl_prior():
    """:data:`DSL_WEIGHTS` as HYSYNTH rule counts (the same at every depth, up to depth 64,
    scaled by :data:`DSL_COUNT_SCALE`), for ``tracesynth.synthesize(..., "hysynth",
    prior=leaps.dsl_prior())``: the prior knowledge the reward-driven searches (LEAPS, HC,
    CEBS) draw their programs from, in place of an LLM's."""
    from tracesynth._core import PriorCounts, count_answers

    rules = count_answers([], grammar="karel").rules
    row = [DSL_COUNT_SCALE * (1 / 20 if r.startswith("R=") else DSL_WEIGHTS[r]) for r in rules]
    return PriorCounts([row] * 64, grammar="karel")
