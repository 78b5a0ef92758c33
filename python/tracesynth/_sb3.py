"""Compatibility path: the SB3 ``VecEnv`` is :class:`tracesynth.sb3.RustSB3VecEnv`."""

from tracesynth.karel.envs import KarelDemoVecEnv
from tracesynth.sb3 import RustSB3VecEnv


class KarelSB3VecEnv(RustSB3VecEnv):
    """:class:`RustSB3VecEnv` over :class:`KarelDemoVecEnv` (what
    :func:`tracesynth.karel.envs.sb3_vec_env` makes)."""

    def __init__(self, num_envs: int, task=None, **kwargs) -> None:
        super().__init__(KarelDemoVecEnv(num_envs, task, copy=False, **kwargs))


__all__ = ["KarelSB3VecEnv", "RustSB3VecEnv"]
