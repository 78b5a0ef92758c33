"""Compatibility path: the Karel envs are :mod:`tracesynth.karel.envs`, the checks and the
vector protocol every env shares :mod:`tracesynth.checks`, :mod:`tracesynth.episode` and
:mod:`tracesynth.vector`. This module re-exports them under the names it had."""

from tracesynth.checks import discrete_action, quoted, task_json, whole_number
from tracesynth.episode import EndedEpisode, ended, success_info
from tracesynth.karel.envs import (
    ACTIONS,
    IDLE,
    MAX_CELL_PIXELS,
    MAX_ENVS,
    MAX_OBSERVATION_BYTES,
    MAX_SIDE,
    KarelDemoEnv,
    KarelDemoVecEnv,
    default_task,
    karel_action,
    sb3_vec_env,
    task_spec,
    tasks,
)
from tracesynth.vector import MAX_SEED, RustVectorEnv, discrete_actions, vector_seeds

__all__ = [
    "ACTIONS",
    "IDLE",
    "MAX_CELL_PIXELS",
    "MAX_ENVS",
    "MAX_OBSERVATION_BYTES",
    "MAX_SEED",
    "MAX_SIDE",
    "EndedEpisode",
    "KarelDemoEnv",
    "KarelDemoVecEnv",
    "RustVectorEnv",
    "default_task",
    "discrete_action",
    "discrete_actions",
    "ended",
    "karel_action",
    "quoted",
    "sb3_vec_env",
    "success_info",
    "task_json",
    "task_spec",
    "tasks",
    "vector_seeds",
    "whole_number",
]
