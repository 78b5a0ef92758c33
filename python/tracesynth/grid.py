"""The robot-and-ball grid of the thesis (Example 1) as a Gymnasium environment,
``RobotBallGrid-v0``, stepped in Rust.

``import tracesynth`` registers ``RobotBallGrid-v0``; ``gym.make("tracesynth:RobotBallGrid-v0")``
works without the import. :func:`program_actions` turns a grid program into the actions it
performs from a state, so a synthesized program runs back in the env as a policy.
"""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from tracesynth import _core
from tracesynth.robotball import task_spec

ACTIONS = ("moveRight", "moveDown", "moveLeft", "moveUp", "drop", "grab")
"""The action indices' primitives (the grid DSL's, in its grammar's order)."""


def program_actions(program: str, state: dict) -> list[int]:
    """The actions that ``program`` (grid DSL text) performs from ``state`` (a dict with
    ``robot``, ``ball``, ``size`` and optionally ``holds``), leaving out those that change
    nothing: the program as a policy, one primitive per step."""
    return _core.grid_program_actions(program, state)


class RobotBallGridEnv(gym.Env):
    """The robot-and-ball grid: fetch the ball and put it down on the goal cell.

    ## Description
    A robot on an ``n x n`` grid (``x`` to the right, ``y`` downward, ``(0, 0)`` the top
    left) must grab a ball, carry it and drop it on a goal cell: the thesis' Example 1, whose
    DSL (``moveRight``, ``moveDown``, ``moveLeft``, ``moveUp``, ``drop``, ``grab``, ``IF``,
    ``WHILE`` over the edge conditions) the synthesizer searches. Nothing ever fails: a move
    off the grid, a grab away from the ball or with the ball held, and a drop with nothing
    held do nothing. A held ball travels with the robot. Episodes are a task's instances
    (``envs/robotball/tasks.json``, shared with ``RobotBall-v0``: ``carry-right``, the
    default, ``carry-up``, ``to-corner`` and ``fetch-right``), uniformly random ones
    (``task="random"``: a side drawn from ``sizes``, the robot, the ball and the goal on
    uniform cells, the goal away from the ball), or one fixed episode given as ``start`` and
    ``goal``. The world is stepped in Rust.

    ## Action Space
    ``Discrete(6)``, the primitives:

    | action | primitive | effect |
    |---|---|---|
    | 0 | moveRight | ``x + 1``; at the right edge, nothing |
    | 1 | moveDown | ``y + 1``; at the bottom edge, nothing |
    | 2 | moveLeft | ``x - 1``; at the left edge, nothing |
    | 3 | moveUp | ``y - 1``; at the top edge, nothing |
    | 4 | drop | put a held ball down on the robot's cell; holding none, nothing |
    | 5 | grab | take the ball lying on the robot's cell; otherwise nothing |

    ## Observation Space
    ``Box(0, high, (8,), int64)``, with ``m`` the largest side an episode can have:

    | index | meaning | high |
    |---|---|---|
    | 0, 1 | the robot's ``x``, ``y`` | ``m - 1`` |
    | 2, 3 | the ball's ``x``, ``y`` (the robot's while held) | ``m - 1`` |
    | 4 | 1 while the robot holds the ball | 1 |
    | 5 | the grid's side ``n`` | ``m`` |
    | 6, 7 | the goal cell's ``x``, ``y`` | ``m - 1`` |

    ## Rewards
    Per step: ``step_reward`` (default -0.01), plus ``shaping`` (default 0.1) times the change
    in a potential, plus ``goal_reward`` (default 1) on the step that puts the ball on the
    goal. The potential is minus the fewest primitives left (the robot's Manhattan distance to
    the ball, a grab, the ball's distance to the goal, a drop); shaping by a potential leaves
    the optimal policies unchanged. ``shaping=0`` turns it off.

    ## Starting State
    Drawn from ``reset(seed=...)``: the seed seeds ``self.np_random``, which draws the
    episode's seed for the Rust core (for a task: the task's instance of that seed, as in
    ``RobotBall-v0``); the same seed gives the same episode and steps.

    ## Episode End
    Terminated when the ball lies, not held, on the goal cell. Truncated after ``max_steps``
    steps (default: the task's ``max_steps.grid``, 40; 100 for random or fixed episodes).

    ## Info
    ``info["state"]``: the state as a dict (``robot``, ``ball``, ``holds``, ``size``);
    ``info["steps"]``; on reset also ``info["goal"]``.

    ## Arguments
    | argument | default | meaning |
    |---|---|---|
    | ``render_mode`` | ``None`` | ``"ansi"`` (text, below) or ``"rgb_array"`` |
    | ``task`` | ``"carry-right"`` | a task name, a task dict, or ``"random"`` |
    | ``sizes`` | ``(4, 8)`` | the smallest and largest side of ``task="random"`` episodes |
    | ``start``, ``goal`` | ``None`` | one fixed episode: a state dict and a cell (no task) |
    | ``max_steps`` | the task's, or 100 | the step limit |
    | ``goal_reward``, ``step_reward``, ``shaping`` | ``1.0``, ``-0.01``, ``0.1`` | the reward |

    ``"ansi"`` draws one character per cell, rows top to bottom: ``.`` empty, ``G`` the goal,
    ``o`` the ball, ``R`` the robot, ``r`` the robot on the lying ball, ``H`` the robot holding
    the ball. ``"rgb_array"`` draws 16 pixels per cell on a canvas of the largest side (cells
    beyond the grid dark): the goal green, the robot a blue square, the ball a red disc.

    ## Version History
    - v0: initial version; episodes from the shared tasks by default (``task="random"`` is
      the earlier default).
    """

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 4}

    def __init__(
        self,
        render_mode=None,
        sizes=None,
        start=None,
        goal=None,
        max_steps=None,
        goal_reward=1.0,
        step_reward=-0.01,
        shaping=0.1,
        task=None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}")
        fixed = start is not None or goal is not None
        if fixed and task is not None:
            raise ValueError("give a task or a fixed start and goal, not both")
        if sizes is not None and task != "random":
            raise ValueError("sizes applies to task='random'; a task sets its own sides")
        self.task = self.task_definition = None
        if not fixed and task != "random":
            self.task, self.task_definition = task_spec(task)
        self.core = _core.RobotBallGridCore(
            start,
            None if goal is None else tuple(goal),
            tuple(sizes or (4, 8)),
            None if max_steps is None else int(max_steps),
            float(goal_reward),
            float(step_reward),
            float(shaping),
            None if self.task is None else (self.task, json.dumps(self.task_definition)),
        )
        m = self.core.max_side
        high = np.array([m - 1, m - 1, m - 1, m - 1, 1, m, m - 1, m - 1], dtype=np.int64)
        self.observation_space = spaces.Box(low=0, high=high, shape=(8,), dtype=np.int64)
        self.action_space = spaces.Discrete(len(ACTIONS))
        self.render_mode = render_mode

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        obs = self.core.reset(int(self.np_random.integers(2**63)))
        info = {"state": self.core.state(), "goal": self.core.goal(), "steps": 0}
        return obs, info

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not in 0..{len(ACTIONS)}")
        obs, reward, terminated, truncated = self.core.step(int(action))
        info = {"state": self.core.state(), "steps": self.core.steps}
        return obs, reward, terminated, truncated, info

    def render(self):
        if self.render_mode == "ansi":
            return self.core.render_ascii()
        if self.render_mode == "rgb_array":
            return self.core.render_rgb()
        return None
