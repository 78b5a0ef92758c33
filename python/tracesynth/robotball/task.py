"""The robot-and-ball tasks (``envs/robotball/tasks.json``), shared by the grid env
``RobotBallGrid-v0`` and the continuous ``RobotBall-v0``: an episode of seed ``s`` starts from
the task's grid instance ``s`` in both."""

from __future__ import annotations

import json

from tracesynth import _core
from tracesynth.checks import quoted, whole_number
from tracesynth.task import named_task

_Core = _core.RobotBallEnvCore


def tasks() -> list[str]:
    """The shipped tasks' names (``envs/robotball/tasks.json``)."""
    return _Core.task_names()[0]


def default_task() -> str:
    """The task an env runs when none is named."""
    return _Core.task_names()[1]


def world() -> dict:
    """The shipped world's physical parameters (the ``world`` of ``envs/robotball/tasks.json``)."""
    return json.loads(_Core.world_json())


def task_spec(task: str | dict | None = None, *, max_steps=None):
    """A task's name and definition (the format of a task in ``envs/robotball/tasks.json``):
    a shipped task by name (``None``: the default) or a definition given as a dict (its
    ``name`` key, if any, names it). ``max_steps`` replaces ``RobotBall-v0``'s step limit
    (``max_steps.continuous``)."""
    name, spec = named_task(task, default_task, _Core.task_json)
    limits = spec.get("max_steps")
    if not isinstance(limits, dict):
        raise ValueError(
            f"task {name!r}: max_steps is the step limits of both envs, "
            f'{{"grid": n, "continuous": n}} (RobotBallGrid-v0 and RobotBall-v0 count steps '
            f"of different lengths); got {quoted(limits)}"
        )
    if max_steps is not None:
        limit = whole_number(max_steps, "max_steps", 1, 2**32 - 1)
        spec["max_steps"] = {**limits, "continuous": limit}
    return name, spec
