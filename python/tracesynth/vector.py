"""Gymnasium's vector-env protocol over a Rust vector-env core, shared by every native vector
env (``KarelDemo-v0``, ``RobotBallGrid-v0``, ``RobotBall-v0``): the seeds it hands out, its
action check and :class:`RustVectorEnv`, which reads the core's buffers in place."""

from __future__ import annotations

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from tracesynth.checks import whole_number

MAX_SEED: int = 2**64 - 1
"""Largest seed of a native vector env's ``reset`` (a seed of ``reset(seed=s)`` of env ``i``
is ``s + i``, so an int ``s`` is at most ``MAX_SEED - (num_envs - 1)``)."""


def vector_seeds(seed, num_envs: int) -> list:
    """A vector env's ``reset(seed=...)`` as one seed (or ``None``) per env, as Gymnasium's
    ``SyncVectorEnv`` hands them out: an int ``s`` gives env ``i`` the seed ``s + i``; a list
    gives each env its own (``None``: that env's seed stream goes on); ``None`` lets every
    stream go on. A ``ValueError`` names anything else."""
    if seed is None:
        return [None] * num_envs
    if isinstance(seed, list | tuple | np.ndarray):
        if len(seed) != num_envs:
            raise ValueError(
                f"seed must be an int, None, or a list of {num_envs} seeds (one per env); "
                f"got {len(seed)} seeds"
            )
        return [None if s is None else whole_number(s, "seed", 0, MAX_SEED) for s in seed]
    first = whole_number(seed, "seed", 0, MAX_SEED - (num_envs - 1))
    return [first + i for i in range(num_envs)]


def refuse_render(render_mode, single: str) -> None:
    """A vector env does not render: a ``ValueError`` for any ``render_mode`` but ``None``,
    naming ``single``, the single env that does."""
    if render_mode is not None:
        raise ValueError(f"the vector env does not render; render a single {single}")


def discrete_actions(actions, num_envs: int, n: int) -> np.ndarray:
    """A vector env's ``actions`` as an int64 array if they are an integer array of shape
    ``(num_envs,)`` (the core checks the range ``0..n``); otherwise a ``ValueError``."""
    array = np.asarray(actions)
    if array.shape != (num_envs,) or array.dtype.kind not in "iu":
        raise ValueError(
            f"actions must be {num_envs} integers in 0..{n}, an integer array of shape "
            f"({num_envs},); got a {array.dtype} array of shape {array.shape}"
        )
    return np.ascontiguousarray(array, dtype=np.int64)


class RustVectorEnv(VectorEnv):
    """Gymnasium's vector-env protocol over a Rust vector-env core (``core.buffers()``,
    ``core.info()``, ``core.reset(seeds)``, ``core.step(actions)``), shared by the native
    vector envs. With ``copy=False`` the returned arrays are the core's own buffers, rewritten
    by the next step. Subclasses call :meth:`_attach` and say how actions reach the core
    (:meth:`_core_actions`).

    ``reset(seed=s)`` gives env ``i`` the episodes of the single env reset with ``s + i``,
    and ``reset(seed=[s0, s1, ...])`` those of ``s0``, ``s1``, ...; a reset without a seed
    (and every autoreset) goes on with each env's own seed stream, as a single env's
    ``np_random`` goes on: env by env, the episodes of Gymnasium's ``SyncVectorEnv`` over the
    single env. Seeds are whole numbers in ``0..=MAX_SEED`` (``2**64 - 1``).

    The info is Gymnasium's vector convention, read from arrays the core fills in Rust:
    ``info["steps"]`` (int64, every env: the steps of its episode, 0 on a reset) with the
    mask ``info["_steps"]``, and ``info["is_success"]`` (bool: the episode reached the goal)
    with the mask ``info["_is_success"]``, true for the envs whose episode the step ended."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def _attach(
        self, core, num_envs: int, single_observation_space, single_action_space, copy: bool
    ) -> None:
        self.core = core
        self.num_envs = num_envs
        self.copy = copy
        self.render_mode = None
        self.single_observation_space = single_observation_space
        self.single_action_space = single_action_space
        self.observation_space = batch_space(single_observation_space, self.num_envs)
        self.action_space = batch_space(single_action_space, self.num_envs)
        self._buffers = core.buffers()
        steps, flags = core.info()
        self._info_buffers = (steps, flags[0], flags[1])  # steps, is_success, its mask
        self._every = np.ones(num_envs, dtype=bool)
        self._seeded = False

    def _core_actions(self, actions):
        """``actions`` checked and converted as the core takes them (each env says how)."""
        raise NotImplementedError

    def _out(self, array):
        return array.copy() if self.copy else array

    def reset(self, *, seed=None, options=None):
        seeds = vector_seeds(seed, self.num_envs)
        if isinstance(seed, int | np.integer):
            super().reset(seed=int(seed))
        if seed is None and not self._seeded:
            # Unseeded envs draw fresh entropy, as an unseeded np_random does.
            fresh = np.random.default_rng().integers(0, MAX_SEED, self.num_envs, np.uint64)
            seeds = fresh.tolist()
        self.core.reset(seeds)
        self._seeded = True
        steps = self._info_buffers[0]
        info = {"steps": self._out(steps), "_steps": self._out(self._every)}
        return self._out(self._buffers[0]), info

    def step(self, actions):
        self.core.step(self._core_actions(actions))
        obs, rewards, terminated, truncated = self._buffers
        steps, success, ended = self._info_buffers
        info = {
            "steps": self._out(steps),
            "_steps": self._out(self._every),
            "is_success": self._out(success),
            "_is_success": self._out(ended),
        }
        out = (self._out(obs), self._out(rewards), self._out(terminated), self._out(truncated))
        return (*out, info)
