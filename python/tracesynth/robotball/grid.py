"""The robot-and-ball grid of the thesis (Example 1) as a Gymnasium environment,
``RobotBallGrid-v0``, stepped in Rust.

``import tracesynth`` registers ``RobotBallGrid-v0``; ``gym.make("tracesynth:RobotBallGrid-v0")``
works without the import. :func:`program_actions` turns a grid program into the actions it
performs from a state, so a synthesized program runs back in the env as a policy.
"""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from tracesynth import _core
from tracesynth.checks import discrete_action, task_json, whole_number
from tracesynth.episode import EndedEpisode, finish_step
from tracesynth.robotball.task import task_spec
from tracesynth.vector import RustVectorEnv, discrete_actions, refuse_render

ACTIONS = ("moveRight", "moveDown", "moveLeft", "moveUp", "drop", "grab")
"""The action indices' primitives (the grid DSL's, in its grammar's order)."""

MAX_ENVS: int = _core.RobotBallGridVecEnvCore.MAX_ENVS
"""Most envs in a :class:`RobotBallGridVecEnv`, 65,536; more is a ``ValueError``."""


def program_actions(program: str, state: dict) -> list[int]:
    """The actions that ``program`` (grid DSL text) performs from ``state`` (a dict with
    ``robot``, ``ball``, ``size`` and optionally ``holds``), leaving out those that change
    nothing: the program as a policy, one primitive per step."""
    return _core.grid_program_actions(program, state)


def _episodes(sizes, start, goal, task):
    """The task's name and definition (``None`` for random or fixed episodes) and the core's
    arguments that say which episodes it plays."""
    fixed = start is not None or goal is not None
    if fixed and task is not None:
        raise ValueError("give a task or a fixed start and goal, not both")
    if sizes is not None and task != "random":
        raise ValueError("sizes applies to task='random'; a task sets its own sides")
    if fixed or task == "random":
        return None, None, {"start": start, "goal": goal, "sizes": sizes, "task": None}
    name, definition = task_spec(task)
    named = (name, task_json(name, definition))
    return name, definition, {"start": None, "goal": None, "sizes": None, "task": named}


def _observation_space(m: int) -> spaces.Box:
    """The observation's box when ``m`` is the largest side."""
    high = np.array([m - 1, m - 1, m - 1, m - 1, 1, m, m - 1, m - 1], dtype=np.int64)
    return spaces.Box(low=0, high=high, shape=(8,), dtype=np.int64)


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
    steps (default: the task's ``max_steps.grid``, 40; 100 for random or fixed episodes). A
    ``step()`` after the end without ``reset()`` does what Gymnasium's own envs do: it warns
    (once), changes nothing, pays 0 and reports the end again.

    ## Info
    ``info["state"]``: the state as a dict (``robot``, ``ball``, ``holds``, ``size``);
    ``info["steps"]``, the steps taken in the episode; on reset also ``info["goal"]``. On the
    step that ends the episode, ``info["is_success"]``: whether the ball lies on the goal
    (stable-baselines3's key, from which its algorithms log ``rollout/success_rate`` and
    ``EvalCallback`` its success rate).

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
    the ball. ``"rgb_array"`` draws the episode's grid, 16 pixels per cell (frames vary in size with
    the episode's side): the goal green, the robot a blue square, the ball a red disc.

    ## Errors and bounds
    Every bad value is a ``ValueError`` that names it, raised before anything runs: an action
    that is not in ``Discrete(6)`` (a float, a string, ``2**64``, an array); a cell, side or
    ``sizes`` outside ``0..=255``; ``max_steps`` outside ``1..=2**32 - 1``; a
    ``goal_reward``, ``step_reward`` or ``shaping`` that is NaN or infinite; a task definition
    that is not one.

    ## Vectorized environment
    ``gym.make_vec("RobotBallGrid-v0", num_envs=N, vectorization_mode="vector_entry_point")``
    gives :class:`RobotBallGridVecEnv`, which steps all N envs in Rust in one call (``N`` in
    ``1..=MAX_ENVS``, 65,536), with next-step autoreset; env ``i`` plays the episodes of this
    env reset with ``seed + i`` (as Gymnasium's ``SyncVectorEnv``), and its info is the
    vector convention of :class:`tracesynth.vector.RustVectorEnv`.

    ## Version History
    - v0: initial version; episodes from the shared tasks by default (``task="random"`` is
      the earlier default).
    """

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 4}

    def __init__(
        self,
        render_mode: str | None = None,
        sizes: Sequence[int] | None = None,
        start: dict | None = None,
        goal: Sequence[int] | None = None,
        max_steps: int | None = None,
        goal_reward: float = 1.0,
        step_reward: float = -0.01,
        shaping: float = 0.1,
        task: str | dict | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}")
        self.task, self.task_definition, episodes = _episodes(sizes, start, goal, task)
        self.core = _core.RobotBallGridCore(
            **episodes,
            max_steps=max_steps,
            goal_reward=goal_reward,
            step_reward=step_reward,
            shaping=shaping,
        )
        self.observation_space = _observation_space(self.core.max_side)
        self.action_space = spaces.Discrete(len(ACTIONS))
        self.render_mode = render_mode
        self._ended: EndedEpisode | None = None

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        obs = self.core.reset(int(self.np_random.integers(2**63)))
        info = {"state": self.core.state(), "goal": self.core.goal(), "steps": 0}
        self._ended = None
        return obs, info

    def step(self, action):
        action = discrete_action(action, len(ACTIONS))
        if self._ended is not None:
            return self._ended.step()
        obs, reward, terminated, truncated = self.core.step(action)
        info = {"state": self.core.state(), "steps": self.core.steps}
        result, self._ended = finish_step(obs, reward, terminated, truncated, info)
        return result

    def render(self):
        if self.render_mode == "ansi":
            return self.core.render_ascii()
        if self.render_mode == "rgb_array":
            return self.core.render_rgb()
        return None


class RobotBallGridVecEnv(RustVectorEnv):
    """``num_envs`` RobotBallGrid envs stepped together in Rust (one call per batch step).
    Next-step autoreset, as :class:`tracesynth.karel.envs.KarelDemoVecEnv`: an env whose episode
    ended on one step is reset by the next, which ignores its action and returns the new
    episode's first observation with reward 0. Actions are an integer array of shape
    ``(num_envs,)`` in ``0..6``, checked before any env steps (``ValueError``);
    ``core.episode_seed(i)`` is the seed of env ``i``'s episode (a single
    ``RobotBallGridCore`` reset with it plays the same episode) and ``core.state(i)`` its state.
    ``num_envs`` is a whole number in ``1..=MAX_ENVS`` (65,536). With ``copy=False`` the
    returned arrays are the core's own buffers, rewritten by the next step: copy what you keep.
    Seeds and info as :class:`tracesynth.vector.RustVectorEnv`. Arguments as
    :class:`RobotBallGridEnv`; ``max_episode_steps`` (what ``gym.make_vec``
    passes) sets the step limit."""

    def __init__(
        self,
        num_envs: int = 1,
        sizes: Sequence[int] | None = None,
        start: dict | None = None,
        goal: Sequence[int] | None = None,
        max_steps: int | None = None,
        goal_reward: float = 1.0,
        step_reward: float = -0.01,
        shaping: float = 0.1,
        task: str | dict | None = None,
        max_episode_steps: int | None = None,
        copy: bool = True,
        render_mode: str | None = None,
    ) -> None:
        refuse_render(render_mode, "RobotBallGrid-v0")
        num_envs = whole_number(num_envs, "num_envs", 1, MAX_ENVS)
        self.task, self.task_definition, episodes = _episodes(sizes, start, goal, task)
        core = _core.RobotBallGridVecEnvCore(
            num_envs,
            **episodes,
            max_steps=max_episode_steps or max_steps,
            goal_reward=goal_reward,
            step_reward=step_reward,
            shaping=shaping,
        )
        space = _observation_space(core.max_side)
        self._attach(core, num_envs, space, spaces.Discrete(len(ACTIONS)), copy)

    def _core_actions(self, actions):
        return discrete_actions(actions, self.num_envs, len(ACTIONS))
