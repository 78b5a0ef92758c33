"""stable-baselines3's ``VecEnv`` over any native vector env (see
:func:`tracesynth.karel.envs.sb3_vec_env` and :func:`tracesynth.robotball.robotball_sb3_vec_env`);
imported only when stable-baselines3 is wanted, since it imports torch."""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv


class RustSB3VecEnv(VecEnv):
    """SB3's vector-env protocol over a native vector env's core (``venv``, built with
    ``copy=False``; its core has ``reset_ended``): ``reset()`` returns observations only;
    ``step_wait`` returns ``(obs, rewards, dones, infos)`` and resets a finished env in the
    same step, its last observation in ``info["terminal_observation"]``,
    ``info["TimeLimit.truncated"]`` telling truncation from termination and
    ``info["is_success"]`` whether it reached the goal (the vector env's ``is_success``, as
    the single envs report it on the step that ends an episode; a crash is a termination
    but no success)."""

    def __init__(self, venv) -> None:
        self.venv = venv
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)
        space = venv.single_action_space
        self._action_shape = (venv.num_envs, *space.shape)
        self._action_dtype = space.dtype
        self._actions = np.zeros(self._action_shape, dtype=self._action_dtype)
        self._seed = None

    def reset(self):
        obs, _ = self.venv.reset(seed=self._seed)
        self._seed = None
        return obs.copy()

    def seed(self, seed=None):
        self._seed = seed
        return [seed] * self.num_envs

    def step_async(self, actions) -> None:
        self._actions = np.asarray(actions, dtype=self._action_dtype).reshape(self._action_shape)

    def step_wait(self):
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        success = info["is_success"]
        infos: list[dict] = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = obs[i].copy()
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            infos[i]["is_success"] = bool(success[i])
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
            raise AttributeError(f"{type(self).__name__} has no attribute {attr_name!r}")
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name, value, indices=None) -> None:
        raise AttributeError(f"{type(self).__name__}'s envs live in Rust; cannot set {attr_name!r}")

    def env_method(self, method_name, *args, indices=None, **kwargs):
        raise AttributeError(
            f"{type(self).__name__}'s envs live in Rust; no method {method_name!r}"
        )

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._indices(indices)]

    def _indices(self, indices):
        if indices is None:
            return range(self.num_envs)
        return [indices] if isinstance(indices, int) else indices
