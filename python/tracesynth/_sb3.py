"""The stable-baselines3 ``VecEnv`` over the Rust Karel core (see
:func:`tracesynth.envs.sb3_vec_env`); imported only when stable-baselines3 is wanted."""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from tracesynth.envs import KarelDemoVecEnv


class KarelSB3VecEnv(VecEnv):
    """SB3's vector-env protocol over :class:`KarelDemoVecEnv`'s core: ``reset()`` returns
    observations only; ``step_wait`` returns ``(obs, rewards, dones, infos)`` and resets a
    finished env in the same step, its last observation in ``info["terminal_observation"]``
    and ``info["TimeLimit.truncated"]`` telling truncation from termination."""

    def __init__(self, num_envs: int, task=None, **kwargs) -> None:
        self.venv = KarelDemoVecEnv(num_envs, task, copy=False, **kwargs)
        super().__init__(
            num_envs, self.venv.single_observation_space, self.venv.single_action_space
        )
        self._actions = np.zeros(num_envs, dtype=np.int64)
        self._seed = None

    def reset(self):
        obs, _ = self.venv.reset(seed=self._seed)
        self._seed = None
        return obs.copy()

    def seed(self, seed=None):
        self._seed = seed
        return [seed] * self.num_envs

    def step_async(self, actions) -> None:
        self._actions = np.asarray(actions).reshape(self.num_envs)

    def step_wait(self):
        obs, rewards, terminated, truncated, _ = self.venv.step(self._actions)
        dones = terminated | truncated
        infos = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = obs[i].copy()
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        if dones.any():
            self.venv.core.reset_ended()
        return obs.copy(), rewards.astype(np.float32), dones.copy(), infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name, indices=None):
        if attr_name == "render_mode":
            value = None
        elif hasattr(self.venv, attr_name):
            value = getattr(self.venv, attr_name)
        else:
            raise AttributeError(f"KarelSB3VecEnv has no attribute {attr_name!r}")
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name, value, indices=None) -> None:
        raise AttributeError(f"KarelSB3VecEnv's envs live in Rust; cannot set {attr_name!r}")

    def env_method(self, method_name, *args, indices=None, **kwargs):
        raise AttributeError(f"KarelSB3VecEnv's envs live in Rust; no method {method_name!r}")

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._indices(indices)]

    def _indices(self, indices):
        if indices is None:
            return range(self.num_envs)
        return [indices] if isinstance(indices, int) else indices
