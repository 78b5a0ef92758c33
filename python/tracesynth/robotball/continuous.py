"""The continuous robot-and-ball world (rapier2d, stepped in Rust) as a Gymnasium environment,
``RobotBall-v0``, its native vector env, and a stable-baselines3 ``VecEnv`` over the same core.

``import tracesynth`` registers ``RobotBall-v0``; ``gym.make("tracesynth:RobotBall-v0")`` works
without the import. The tasks (``envs/robotball/tasks.json``) are shared with
``RobotBallGrid-v0``: an episode of seed ``s`` starts from the task's grid instance ``s``.
"""

from __future__ import annotations

from typing import NamedTuple

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from tracesynth import _core
from tracesynth.checks import task_json, whole_number
from tracesynth.episode import EndedEpisode, finish_step
from tracesynth.robotball.task import task_spec
from tracesynth.vector import RustVectorEnv, refuse_render

_Core = _core.RobotBallEnvCore

MAX_ENVS: int = _core.RobotBallVecEnvCore.MAX_ENVS
"""Most envs in a :class:`RobotBallVecEnv`, 16,384 (an env's physics world takes about 32 KB);
more is a ``ValueError``, not an allocation that can abort the process."""

MAX_CELL_PIXELS: int = _Core.MAX_CELL_PIXELS
"""Largest ``cell`` (pixels per cell) of ``core.render_rgb(cell)``, 256; frames are also at most
``_core.RobotBallEnvCore.MAX_FRAME_BYTES``, 256 MiB."""


class GridStart(NamedTuple):
    """An episode's grid start: cells as ``(x, y)``."""

    robot: tuple[int, int]
    ball: tuple[int, int]
    holds: bool
    size: int


class Instance(NamedTuple):
    """An episode's grid instance: where it starts and the goal cell. Immutable, so every
    step's info can carry it without copying."""

    start: GridStart
    goal: tuple[int, int]


def _instance(d: dict) -> Instance:
    return Instance(GridStart(**d["start"]), d["goal"])


def _observation_space(bounds) -> spaces.Box:
    low, high = (np.array(b, dtype=np.float32) for b in bounds)
    return spaces.Box(low=low, high=high, dtype=np.float32)


def _action_space() -> spaces.Box:
    return spaces.Box(low=-1.0, high=1.0, shape=(3,), dtype=np.float32)


class RobotBallEnv(gym.Env):
    """The continuous robot-and-ball world: carry the ball to the goal cell and put it down.

    ## Description
    A disc robot (a gripper above the table) moves in a walled ``n x n`` arena of 1 m cells
    (``x`` to the right, ``y`` downward, ``(0, 0)`` the top-left corner) under velocity
    control; walls stop it, and it passes over the ball. Closing the grip within 0.35 m of the
    ball takes it with a joint; opening it drops the ball, which rolls on, damped, and bounces
    off walls. The tasks are the grid env's (``envs/robotball/tasks.json``): ``carry-right``
    (default), ``carry-up``, ``to-corner`` and ``fetch-right``. rapier2d physics, stepped in
    Rust: 0.05 s per step in 2 substeps.

    ## Action Space
    ``Box(-1, 1, (3,), float32)``; anything else (NaN, out of range, another shape) raises
    ``ValueError``.

    | index | meaning |
    |---|---|
    | 0, 1 | velocity ``vx``, ``vy`` in units of the top speed (2 m/s) |
    | 2 | grip: ``> 0`` closes (takes the ball if in reach), ``<= 0`` opens (drops it) |

    ## Observation Space
    ``Box(low, high, (12,), float32)``, ``m`` the task's largest side (metres):

    | index | meaning | bounds |
    |---|---|---|
    | 0-3 | robot ``x, y, vx, vy`` | ``[0, m]``, velocities ``±8`` (clipped) |
    | 4-7 | ball ``x, y, vx, vy`` | the same |
    | 8 | 1 while holding the ball | ``[0, 1]`` |
    | 9, 10 | the goal cell's centre ``x, y`` | ``[0.5, m - 0.5]`` |
    | 11 | the arena's side ``n`` in cells | the task's sides |

    ## Rewards
    The change of the potential ``-(robot-to-ball distance, unless holding) - ball-to-goal
    distance``, ``-0.01`` per step, and ``+10`` on success (potential-based shaping).

    ## Starting State
    The task's grid instance drawn from ``reset(seed=...)`` (which seeds ``self.np_random``,
    which draws the core's episode seed: the same seed, the same episode), the robot and the
    ball moved off their cell centres by up to a quarter cell, the grip open.

    ## Episode End
    Terminated (success) when the ball lies, not held, inside the goal cell slower than
    0.05 m/s. Truncated after the task's ``max_steps.continuous`` steps (300). A ``step()``
    after the end without ``reset()`` does what Gymnasium's own envs do: it warns (once),
    changes nothing, pays 0 and reports the end again.

    ## Info
    ``info["instance"]``: the episode's grid instance, an :class:`Instance` (``.start.robot``,
    ``.start.ball``, ``.start.size``, ``.goal``; cells as ``(x, y)``); ``info["steps"]``, the
    steps taken in the episode. On the step that ends the episode, ``info["is_success"]``
    (the same as terminated; stable-baselines3's key, from which its algorithms log
    ``rollout/success_rate`` and ``EvalCallback`` its success rate), as in the other tracesynth
    envs. ``info["success"]``, on every step, is a deprecated alias of terminated, kept for
    this release so that code reading it does not silently read ``None``; it goes in the next
    one: read ``is_success``.

    ## Arguments
    | argument | default | meaning |
    |---|---|---|
    | ``task`` | ``"carry-right"`` | a task name or a task dict (the format of ``tasks.json``) |
    | ``max_steps`` | the task's | the step limit |
    | ``render_mode`` | ``None`` | ``"rgb_array"``: the episode's arena and border, 32 px a cell |

    ## Errors and bounds
    Every bad value is a ``ValueError`` that names it: an action outside the action space;
    ``max_steps`` outside ``1..=2**32 - 1``; a task definition that is not one (a missing
    field, ``max_steps`` not a dict ``{"grid": n, "continuous": n}``) or holds a NaN or
    infinite number; ``core.render_rgb(cell)`` with ``cell`` above ``MAX_CELL_PIXELS`` (256)
    or a frame above 256 MiB.

    ``gym.make_vec("RobotBall-v0", num_envs=N, vectorization_mode="vector_entry_point")`` gives
    :class:`RobotBallVecEnv` (``N`` in ``1..=MAX_ENVS``, 16,384), whose env ``i`` plays the
    episodes of this env reset with ``seed + i`` (as Gymnasium's ``SyncVectorEnv``), with the
    vector info convention of :class:`tracesynth.vector.RustVectorEnv`;
    :func:`robotball_sb3_vec_env` an SB3 ``VecEnv``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, task=None, max_steps=None, render_mode=None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}")
        self.task, self.task_definition = task_spec(task, max_steps=max_steps)
        self.core = _Core(self.task, task_json(self.task, self.task_definition))
        self.observation_space = _observation_space(self.core.observation_bounds)
        self.action_space = _action_space()
        self.render_mode = render_mode
        self._instance = _instance(self.core.instance())
        self._ended: EndedEpisode | None = None

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        obs = self.core.reset(int(self.np_random.integers(2**63)))
        self._instance = _instance(self.core.instance())
        self._ended = None
        return obs, {"success": False, "instance": self._instance, "steps": 0}

    def step(self, action):
        if self._ended is not None:
            _Core.check_action(action)
            return self._ended.step()
        obs, reward, terminated, truncated = self.core.step(action)
        info = {"success": terminated, "instance": self._instance, "steps": self.core.steps}
        result, self._ended = finish_step(obs, reward, terminated, truncated, info)
        return result

    def render(self):
        if self.render_mode == "rgb_array":
            return self.core.render_rgb()
        return None


class RobotBallVecEnv(RustVectorEnv):
    """``num_envs`` RobotBall envs stepped together in Rust (GIL released; in parallel with
    rayon from 64 envs). Next-step autoreset: an env whose episode ended on one step is reset
    by the next, which ignores its action and returns the new episode's first observation
    with reward 0. Actions are a float32 ``(num_envs, 3)`` array, checked in Rust before any
    env steps (``ValueError``). Seeds and info as :class:`tracesynth.vector.RustVectorEnv`: the
    episodes of ``SyncVectorEnv`` over ``RobotBall-v0`` reset with the same seed;
    ``terminated`` is success; ``core.instance(i)`` is env ``i``'s
    grid instance (a dict). With ``copy=False`` the returned arrays are the core's own buffers,
    rewritten in place by the next step: copy what you keep. Arguments as
    :class:`RobotBallEnv`; ``max_episode_steps`` (what ``gym.make_vec`` passes) sets the limit.
    """

    def __init__(
        self,
        num_envs: int = 1,
        task=None,
        max_steps=None,
        max_episode_steps=None,
        copy: bool = True,
        render_mode=None,
    ) -> None:
        refuse_render(render_mode, "RobotBall-v0")
        limit = max_episode_steps or max_steps
        self.task, self.task_definition = task_spec(task, max_steps=limit)
        num_envs = whole_number(num_envs, "num_envs", 1, MAX_ENVS)
        spec = task_json(self.task, self.task_definition)
        core = _core.RobotBallVecEnvCore(self.task, spec, num_envs)
        bounds = core.observation_bounds
        self._attach(core, num_envs, _observation_space(bounds), _action_space(), copy)

    def _core_actions(self, actions):
        array = np.asarray(actions)
        if array.dtype.kind not in "iuf":
            raise ValueError(
                f"actions must be a ({self.num_envs}, 3) array of numbers in [-1, 1]; "
                f"got a {array.dtype} array"
            )
        return array.astype(np.float32, copy=False)


def robotball_sb3_vec_env(num_envs: int = 8, task=None, **kwargs):
    """A stable-baselines3 ``VecEnv`` of ``num_envs`` RobotBall envs stepped in Rust, with SB3's
    same-step autoreset (``info["terminal_observation"]``, ``info["TimeLimit.truncated"]``,
    ``info["is_success"]``), so ``PPO("MlpPolicy", robotball_sb3_vec_env(8))`` trains on it.
    Needs stable-baselines3."""
    from tracesynth.sb3 import RustSB3VecEnv

    return RustSB3VecEnv(RobotBallVecEnv(num_envs, task, copy=False, **kwargs))
