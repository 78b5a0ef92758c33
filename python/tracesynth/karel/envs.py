"""Gymnasium environments over the Rust Karel core: ``KarelDemo-v0``, its native vector env,
and a stable-baselines3 ``VecEnv`` over the same core (:func:`sb3_vec_env`). The argument
checks, the episode's end and the vector protocol are every env's (:mod:`tracesynth.checks`,
:mod:`tracesynth.episode`, :mod:`tracesynth.vector`); this module holds what is Karel's: the
tasks, the observation, the idle action.

``import tracesynth`` registers ``KarelDemo-v0``; ``gym.make("tracesynth:KarelDemo-v0")``
works without the import.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from tracesynth import _core
from tracesynth.checks import discrete_action, quoted, task_json, whole_number
from tracesynth.episode import EndedEpisode, finish_step
from tracesynth.task import named_task
from tracesynth.vector import RustVectorEnv, discrete_actions, refuse_render

if TYPE_CHECKING:
    from matplotlib.figure import Figure

ACTIONS = ("move", "turnLeft", "turnRight", "pickMarker", "putMarker")
"""The action indices' primitives."""

IDLE: int = _core.KarelEnvCore.IDLE_ACTION
"""The idle action, 5, offered by the Karel envs made with ``idle_action=True``: it changes
nothing, counts as a step and pays the task's step reward. A finished
:class:`tracesynth.ProgramPolicy` idles."""

MAX_ENVS: int = _core.KarelVecEnvCore.MAX_ENVS
"""Most envs in a :class:`KarelDemoVecEnv`, 65,536 (and their observations together at most
``MAX_OBSERVATION_BYTES``, 1 GiB); more is a ``ValueError``, not an allocation that can abort
the process."""

MAX_OBSERVATION_BYTES: int = _core.KarelVecEnvCore.MAX_OBSERVATION_BYTES
"""Most bytes of a :class:`KarelDemoVecEnv`'s observations together, 1 GiB."""

MAX_CELL_PIXELS: int = _core.KarelEnvCore.MAX_CELL_PIXELS
"""Largest ``cell`` (pixels per cell) of ``core.render_rgb(cell)``, 256; frames are also at most
``_core.KarelEnvCore.MAX_FRAME_BYTES``, 256 MiB."""

MAX_SIDE: int = _core.KarelEnvCore.MAX_SIDE
"""Largest side of a ``canvas``, 255 (a world's largest side)."""


def karel_action(action, n: int) -> int:
    """A Karel env's ``action`` checked as :func:`discrete_action` checks it; when the env
    offers no idle action (``n == 5``) and gets :data:`IDLE`, the error says how to have it."""
    try:
        return discrete_action(action, n)
    except ValueError as e:
        raise ValueError(f"{e}{_idle_hint(n, np.asarray(action))}") from None


def _idle_hint(n: int, actions: np.ndarray) -> str:
    """The hint added to an action error when the env has no idle action and got one."""
    if n != 5 or actions.dtype.kind not in "iu" or not (actions == IDLE).any():
        return ""
    return _core.KarelEnvCore.IDLE_HINT


def tasks() -> list[str]:
    """The shipped tasks' names (``envs/karel/tasks.json`` and the LEAPS tasks of
    ``envs/karel/leaps-tasks.json``)."""
    return _core.task_names()[0]


def default_task() -> str:
    """The task an env runs when none is named."""
    return _core.task_names()[1]


def task_spec(task: str | dict | None = None, *, layout=None, max_steps=None) -> tuple[str, dict]:
    """A task's name and definition (the JSON format of ``envs/karel/tasks.json``): a shipped
    task by name, ``"bench:<problem id>"``, or a definition given as a dict. ``layout``
    updates the layout's parameters (``{"length": [13, 30]}`` for longer corridors) and
    ``max_steps`` replaces the step limit."""
    name, spec = named_task(task, default_task, _core.task_json)
    if layout:
        if not isinstance(layout, dict) or not isinstance(spec.get("layout", {}), dict):
            raise ValueError(
                f"task {name!r}: layout and the task's layout must be dicts of layout parameters"
            )
        spec["layout"] = {**spec.get("layout", {}), **layout}
    if max_steps is not None:
        spec["max_steps"] = whole_number(max_steps, "max_steps", 1, 2**32 - 1)
    return name, spec


def _canvas(canvas):
    """``canvas`` checked: ``None`` or ``(rows, cols)``, whole numbers in ``1..=MAX_SIDE``."""
    if canvas is None:
        return None
    try:
        rows, cols = canvas
    except (TypeError, ValueError):
        raise ValueError(f"canvas must be (rows, cols); got {quoted(canvas)}") from None
    return tuple(whole_number(side, "canvas", 1, MAX_SIDE) for side in (rows, cols))


# "human" (a matplotlib window) is offered only where a display exists.
_HUMAN = ["human"] if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") else []


def _observation_space(shape) -> spaces.Box:
    high = np.ones(shape, dtype=np.uint8)
    if shape[0] == 17:
        high[16] = 255  # the bag channel
    return spaces.Box(low=0, high=high, shape=shape, dtype=np.uint8)


class KarelDemoEnv(gym.Env):
    """Karel tasks for learning from demonstration.

    ## Description
    Karel walks a grid world of walls and markers. An episode is one instance of a task: a
    world drawn from the task's world distribution (sizes vary between episodes) and, as the
    goal, the state that the task's reference program reaches from it. The tasks
    (``envs/karel/tasks.json``) need loops or conditionals to generalise across world sizes:
    ``corridor`` (default), ``harvester``, ``top-off``, ``stair-climber``, ``four-corners``;
    ``"bench:<problem id>"`` replays a benchmark problem's worlds. The world is stepped in Rust.

    The LEAPS / KAREL-HARD tasks (``envs/karel/leaps-tasks.json``, prog_policies' class names:
    ``StairClimber``, ``StairClimberSparse``, ``Maze``, ``MazeSparse``, ``TopOff``,
    ``TopOffSparse``, ``FourCorners``, ``FourCornersSparse``, ``Harvester``,
    ``HarvesterSparse``, ``CleanHouse``, ``CleanHouseSparse``, ``DoorKey``, ``OneStroke``,
    ``Seeder``, ``Snake``) run under the ``leaps`` semantics at the paper's sizes: the episode
    seed ``s`` draws prog_policies' instance ``Task(seed=s mod 2**32)``, the observation has 16
    channels (no bag), and the task's own reward (``tracesynth.leaps``) replaces the goal-based
    one described below; it terminates the episode when the task says so (success, or a
    failure paying -1), and ``max_steps`` is 10,000. Under ``leaps`` a move into a wall turns
    Karel around. DoorKey's door opens and OneStroke's
    cells left become walls in the world itself; Snake's body and later food appear only in
    the observation (one marker), never in ``info["world"]`` or the sensors, as in
    prog_policies.

    ## Action Space
    ``Discrete(5)``, the primitives; ``Discrete(6)`` with ``idle_action=True``, which adds
    ``idle``:

    | action | primitive | effect |
    |---|---|---|
    | 0 | move | one cell forward; into a wall, nothing happens |
    | 1 | turnLeft | turn 90 degrees left |
    | 2 | turnRight | turn 90 degrees right |
    | 3 | pickMarker | move a marker from the cell into the bag; none there, nothing |
    | 4 | putMarker | move a marker from the bag onto the cell; empty bag, nothing |
    | 5 | idle (``idle_action=True`` only) | nothing; counts as a step, pays the step reward |

    A finished :class:`tracesynth.ProgramPolicy` idles (``on_end="idle"``, its default), so
    ``evaluate_policy`` scores a program with the episode it plays and no more: give it an
    env with ``idle_action=True``.

    ## Observation Space
    ``Box(0, high, (C, rows + 2, cols + 2), uint8)``, the world tensor of
    ``tracesynth.karel.World.observation`` on a fixed canvas: the task's largest world (or
    ``canvas``), the world at its top left, cells beyond it drawn as walls.

    | channel | meaning | high |
    |---|---|---|
    | 0-3 | Karel here, facing North, East, South, West | 1 |
    | 4 | wall (border, interior or beyond the world) | 1 |
    | 5 + k, k = 0..9 | exactly k markers | 1 |
    | 15 | 10 or more markers | 1 |
    | 16 | the bag, ``min(bag, 255)``, in every cell (finite-bag semantics: every task) | 255 |

    ## Rewards
    Per step: the task's ``step`` reward (default -0.01), plus ``shaping`` (default 0.1) times
    the change in a potential (minus Karel's Manhattan distance to its goal cell, minus 1 for a
    wrong direction, minus the markers by which cells differ from the goal), plus ``goal``
    (default 1) on reaching the goal. The shaping is potential-based, so it leaves the optimal
    policies unchanged.

    ## Starting State
    A world of the task's layout, drawn from ``reset(seed=...)``: the seed seeds
    ``self.np_random``, which draws the episode's seed for the Rust core.
    ``reset(options={"world": w})`` starts from the ``tracesynth.karel.World`` ``w`` instead
    (it must fit the canvas): its goal is the reference program's final world, or, for a LEAPS
    task, its reward state is derived from ``w`` (a ``ValueError`` when ``w`` lacks what the
    task needs, such as Maze's marker).

    ## Episode End
    Terminated when the world equals the goal (Karel's cell and direction, every cell's
    markers, the bag). Truncated after the task's ``max_steps``. A ``step()`` after the end
    without ``reset()`` does what Gymnasium's own envs do: it warns (once), changes nothing,
    pays 0 and reports the end again.

    ## Info
    ``info["world"]``: the symbolic state, a ``tracesynth.karel.World``; ``info["steps"]``,
    the steps taken in the episode; on reset also ``info["goal"]``. On the step that ends the
    episode, ``info["is_success"]``: whether it reached the goal (false for a truncation or a
    crash; for a LEAPS task, whether the task ended it by its success, not by one of its
    failures, which pay -1); stable-baselines3's key, from which its algorithms log
    ``rollout/success_rate`` and ``EvalCallback`` its success rate.

    ## Rendering
    ``"rgb_array"`` gives ``(height, width, 3)`` uint8 frames of the episode's world only,
    border walls included, not the padded canvas: ``(rows + 2) * 32`` pixels tall (one cell
    more with the bag's strip) by ``(cols + 2) * 32`` wide, so frames change size with the
    world. Walls are dark gray, floor light gray, a
    cell's markers an orange disc with their count in digits, Karel a blue triangle pointing
    where it faces. Under a finite bag (the default ``thesis`` semantics) a strip one cell
    tall below the grid shows the bag's count, ``BAG 4``; under an unlimited bag
    (``"semantics": "karel"``) there is no strip. ``core.render_rgb(cell)`` draws ``cell``
    pixels per cell (14 to 256).
    ``"ansi"`` gives the world's ASCII text.

    ## Arguments
    | argument | default | meaning |
    |---|---|---|
    | ``task`` | ``"corridor"`` | a task name, ``"bench:<problem id>"``, or a task dict |
    | ``render_mode`` | ``None`` | ``"ansi"``, ``"rgb_array"``, ``"human"`` (with a display) |
    | ``canvas`` | the task's largest world | ``(rows, cols)`` of the observation |
    | ``layout`` | ``None`` | updates to the layout's parameters, e.g. ``{"length": [13, 30]}`` |
    | ``max_steps`` | the task's | the step limit |
    | ``idle_action`` | ``False`` | offer action 5, ``idle`` (``Discrete(6)``) |

    The env's ``task`` is the task's name, ``task_definition`` its definition (a dict in the
    format of ``envs/karel/tasks.json``, overrides applied) and ``expert`` its program, a
    ``tracesynth.karel.Program``. Each LEAPS task is also registered on its own, with
    ``spec.max_episode_steps`` 10,000: ``gym.make("Karel-Maze-v0")`` is
    ``gym.make("KarelDemo-v0", task="Maze")`` (``tracesynth.leaps.env_id``).

    ## Errors and bounds
    Every bad value is a ``ValueError`` that names it, raised before anything runs: an action
    that is not in the action space (a float such as ``1.7``, a string such as ``"3"``,
    ``2**64``, ``inf``, an array; ``5`` without ``idle_action=True``, whose message says how to
    have the idle action); ``canvas`` sides outside ``1..=MAX_SIDE`` (255); ``max_steps`` outside
    ``1..=2**32 - 1``; a task definition that is not one (a missing field, a ``layout`` that
    is not a dict) or holds a NaN or infinite number; ``core.render_rgb(cell)`` with ``cell``
    above ``MAX_CELL_PIXELS`` (256) or a frame above 256 MiB.

    ## Vectorized environment
    ``gym.make_vec("KarelDemo-v0", num_envs=N, vectorization_mode="vector_entry_point")``
    gives :class:`KarelDemoVecEnv`, which steps all N worlds in Rust in one call; ``N`` is at
    most ``MAX_ENVS`` (65,536) and the N observations at most 1 GiB together. Reset with the
    same seed, env ``i`` of it plays the episodes of this env reset with ``seed + i``, as in
    Gymnasium's ``SyncVectorEnv``; its info is Gymnasium's vector convention (``steps`` and
    ``is_success`` arrays with their ``_steps``, ``_is_success`` masks).

    ## Version History
    - v0: initial version; ``idle_action`` and ``info["is_success"]`` added.
    """

    metadata = {"render_modes": ["ansi", "rgb_array", *_HUMAN], "render_fps": 4}
    action_space: spaces.Discrete

    def __init__(
        self,
        task: str | dict | None = None,
        render_mode: str | None = None,
        canvas: Sequence[int] | None = None,
        layout: dict | None = None,
        max_steps: int | None = None,
        idle_action: bool = False,
    ) -> None:
        if render_mode is not None and render_mode not in ("ansi", "rgb_array", "human"):
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}")
        if render_mode == "human" and not _HUMAN:
            raise ValueError("render_mode='human' needs a display; use 'rgb_array' or 'ansi'")
        self.task, spec = task_spec(task, layout=layout, max_steps=max_steps)
        self.task_definition = spec
        self.core = _core.KarelEnvCore(self.task, task_json(self.task, spec), _canvas(canvas))
        self.observation_space = _observation_space(self.core.observation_shape)
        self.action_space = spaces.Discrete(6 if idle_action else 5)
        self.render_mode = render_mode
        self._figure: Figure | None = None
        self._ended: EndedEpisode | None = None

    @property
    def expert(self):
        """The task's expert (reference) program, a ``tracesynth.karel.Program`` in the
        task's grammar: the program whose final state is the goal, or for a LEAPS task the
        best program known here (``envs/karel/leaps-tasks.json``)."""
        spec = self.task_definition
        return _core.parse(spec["program"], grammar=spec.get("grammar", "thesis"))

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        episode = int(self.np_random.integers(2**63))
        if options is not None and "world" in options:
            obs = self.core.reset_world(options["world"], episode)
        else:
            obs = self.core.reset(episode)
        info = {"world": self.core.world(), "goal": self.core.goal(), "steps": 0}
        self._ended = None
        if self.render_mode == "human":
            self.render()
        return obs, info

    def step(self, action):
        action = karel_action(action, int(self.action_space.n))
        if self._ended is not None:
            return self._ended.step()
        obs, reward, terminated, truncated = self.core.step(action)
        info = {"world": self.core.world(), "steps": self.core.steps}
        succeeded = self.core.succeeded
        result, self._ended = finish_step(obs, reward, terminated, truncated, info, succeeded)
        if self.render_mode == "human":
            self.render()
        return result

    def render(self):
        if self.render_mode == "ansi":
            return self.core.world().to_ascii()
        if self.render_mode == "rgb_array":
            return self.core.render_rgb()
        if self.render_mode == "human":
            import matplotlib.pyplot as plt

            if self._figure is None:
                self._figure = plt.figure(f"KarelDemo-v0: {self.task}")
            self._figure.clf()
            self._figure.gca().imshow(self.core.render_rgb())
            self._figure.gca().set_axis_off()
            plt.pause(1 / self.metadata["render_fps"])
        return None

    def close(self):
        if self._figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self._figure)
            self._figure = None


class KarelDemoVecEnv(RustVectorEnv):
    """``num_envs`` KarelDemo envs stepped together in Rust (GIL released; in parallel with
    rayon from 1024 envs). Next-step autoreset: an env whose episode ended on one step is
    reset by the next, which ignores its action and returns the new episode's first
    observation with reward 0. With ``copy=False`` the returned arrays are the core's own
    buffers, updated in place by the next step (faster): copy what you keep, and do not write
    to them, since a step rewrites only the cells it changes. Arguments as
    :class:`KarelDemoEnv`; ``max_episode_steps`` (what ``gym.make_vec`` passes) sets the step
    limit. ``num_envs`` is a whole number in ``1..=MAX_ENVS`` (65,536) whose observations take
    at most ``MAX_OBSERVATION_BYTES`` (1 GiB); actions are an integer array of shape
    ``(num_envs,)`` in ``0..5``, or ``0..6`` with ``idle_action=True`` (floats, other shapes:
    ``ValueError``, nothing stepped). Seeds and info as :class:`RustVectorEnv`: the episodes
    of ``SyncVectorEnv`` over ``KarelDemo-v0`` reset with the same seed."""

    def __init__(
        self,
        num_envs: int = 1,
        task: str | dict | None = None,
        canvas: Sequence[int] | None = None,
        layout: dict | None = None,
        max_steps: int | None = None,
        max_episode_steps: int | None = None,
        copy: bool = True,
        render_mode: str | None = None,
        idle_action: bool = False,
    ) -> None:
        refuse_render(render_mode, "KarelDemo-v0")
        self.task, spec = task_spec(task, layout=layout, max_steps=max_episode_steps or max_steps)
        num_envs = whole_number(num_envs, "num_envs", 1, MAX_ENVS)
        core = _core.KarelVecEnvCore(
            self.task,
            task_json(self.task, spec),
            num_envs,
            _canvas(canvas),
            idle_action=bool(idle_action),
        )
        shape = core.buffers()[0].shape[1:]
        action_space = spaces.Discrete(6 if idle_action else 5)
        self._attach(core, num_envs, _observation_space(shape), action_space, copy)

    single_action_space: spaces.Discrete

    def _core_actions(self, actions):
        return discrete_actions(actions, self.num_envs, int(self.single_action_space.n))


def sb3_vec_env(num_envs: int = 8, task=None, **kwargs):
    """A stable-baselines3 ``VecEnv`` of ``num_envs`` KarelDemo envs stepped in Rust, with
    SB3's same-step autoreset (``info["terminal_observation"]``, ``info["TimeLimit.truncated"]``),
    so ``PPO("MlpPolicy", sb3_vec_env(8))`` trains on it. Needs stable-baselines3."""
    from tracesynth.sb3 import RustSB3VecEnv

    return RustSB3VecEnv(KarelDemoVecEnv(num_envs, task, copy=False, **kwargs))
