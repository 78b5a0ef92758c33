"""A task as every env takes it: ``None`` (the domain's default), a shipped task's name, or a
definition given as a dict, whose ``name`` key, if any, names it. Each domain then checks and
overrides the definition its own way (:func:`tracesynth.karel.envs.task_spec`,
:func:`tracesynth.robotball.task.task_spec`)."""

from __future__ import annotations

import json
from collections.abc import Callable


def named_task(
    task: str | dict | None, default: Callable[[], str], shipped_json: Callable[[str], str]
) -> tuple[str, dict]:
    """``task``'s name and a fresh copy of its definition: ``default()`` names the task when
    ``task`` is ``None``, ``shipped_json(name)`` is a shipped task's definition as JSON, and a
    dict without a name is ``"custom"``."""
    if task is None:
        task = default()
    if isinstance(task, dict):
        return task.get("name", "custom"), {k: v for k, v in task.items() if k != "name"}
    return task, json.loads(shipped_json(task))
