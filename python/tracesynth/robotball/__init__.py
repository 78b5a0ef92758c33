"""The robot-and-ball domain: the thesis' grid (Example 1) and a continuous world it abstracts.

- :mod:`tracesynth.robotball.task` -- the tasks both envs share (``envs/robotball/tasks.json``).
- :mod:`tracesynth.robotball.grid` -- ``RobotBallGrid-v0``, the grid DSL's world, and
  :func:`~tracesynth.robotball.grid.program_actions` (a grid program as a policy there).
- :mod:`tracesynth.robotball.continuous` -- ``RobotBall-v0``, rapier2d physics stepped in
  Rust, its native vector env and an SB3 ``VecEnv``.
- :mod:`tracesynth.robotball.policy` -- :class:`RobotBallProgramPolicy`, a grid program
  driving the continuous robot through closed-loop controllers.
- :mod:`tracesynth.robotball.demos` -- continuous demos abstracted into grid traces, a grid
  program synthesized from them, and its transfer to fresh episodes.

This package's own names are the continuous env's (``tracesynth.robotball.RobotBallEnv``, as
before the domain became a package); ``import tracesynth`` registers both envs.
"""

from tracesynth.robotball.continuous import (
    MAX_CELL_PIXELS,
    MAX_ENVS,
    GridStart,
    Instance,
    RobotBallEnv,
    RobotBallVecEnv,
    robotball_sb3_vec_env,
)
from tracesynth.robotball.task import default_task, task_spec, tasks, world

__all__ = [
    "MAX_CELL_PIXELS",
    "MAX_ENVS",
    "GridStart",
    "Instance",
    "RobotBallEnv",
    "RobotBallVecEnv",
    "default_task",
    "robotball_sb3_vec_env",
    "task_spec",
    "tasks",
    "world",
]
