"""Learning robot-and-ball programs from continuous demonstrations: the loop from a policy
acting in ``RobotBall-v0`` to a grid program driving the physical robot again.

- :func:`collect_robotball_demos` runs a policy (``"scripted"``: the task's reference
  program through the closed-loop controllers; an SB3 model; or a callable ``obs -> action``)
  for ``n`` episodes and records each :class:`RobotBallDemo` (observations, actions, rewards).
- :meth:`RobotBallDemo.trace` abstracts an episode into a grid trace: the robot's cell, the
  ball's cell and the grip, with hysteresis at cell borders (``_core.abstract_trace``).
- :func:`synthesize_robotball` searches the grid DSL for a program that reproduces the
  successful demos' traces (``match="exact"``) or their end states (``match="output"``, for
  demonstrators that wander, such as trained agents).
- :class:`RobotBallProgramPolicy` (:mod:`tracesynth.robotball.policy`) runs a grid program
  as a policy; ``tracesynth.ProgramPolicy(program, env="RobotBall-v0")`` makes one too.
- :func:`evaluate_robotball_transfer` measures a program on fresh episodes beside the
  demonstrator on the same episodes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import gymnasium as gym
import numpy as np

from tracesynth import _core
from tracesynth.robotball.continuous import robotball_sb3_vec_env
from tracesynth.robotball.policy import IDLE, RobotBallProgramPolicy
from tracesynth.robotball.task import task_spec
from tracesynth.transfer import TransferRow, evaluate_episodes, transfer_rows

if TYPE_CHECKING:
    from tracesynth._core import _Match

ENV_ID = "RobotBall-v0"


@dataclass
class RobotBallDemo:
    """One episode: the observations (the reset one, then one per step), the actions and
    rewards, and whether it succeeded."""

    observations: list
    actions: list = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    success: bool = False

    def trace(self, margin: float | None = None) -> list[dict]:
        """The episode as a grid trace (state dicts ``robot``, ``ball``, ``holds``, ``size``):
        the first state and every change, a body changing cell only once it is ``margin`` of
        a cell (default 0.2) inside the new one."""
        rows = np.asarray(self.observations, dtype=np.float32)
        return _core.abstract_trace(rows, margin)


def _actor(policy, env) -> Callable:
    """``(obs, episode_start) -> action`` for a policy given as ``"scripted"``, a program
    policy, an SB3 model or a callable."""
    if isinstance(policy, str) and policy == "scripted":
        policy = RobotBallProgramPolicy(env.unwrapped.task_definition["program"])
    if isinstance(policy, str):
        policy = RobotBallProgramPolicy(policy)
    if hasattr(policy, "predict"):
        return lambda obs, start: policy.predict(obs, episode_start=[start], deterministic=True)[0]
    return lambda obs, start: policy(obs)


def task_program(task: str | dict | None = None) -> str:
    """The reference program of a task (a shipped task's name, a task dict, or ``None`` for
    the default task)."""
    return task_spec(task)[1]["program"]


def _env(task, **kwargs) -> gym.Env:
    return gym.make(ENV_ID, **({} if task is None else {"task": task}), **kwargs)


def collect_robotball_demos(
    n: int,
    task=None,
    policy="scripted",
    seed: int = 0,
    max_demo_bytes: int = _core.MAX_TRACE_BYTES,
    **env_kwargs,
) -> list[RobotBallDemo]:
    """Runs ``policy`` for ``n`` episodes of ``task`` (episode ``k`` reset with seed
    ``seed + k``) and records them. ``policy`` is ``"scripted"`` (the task's reference
    program), a program text, an SB3 model, or a callable ``obs -> action``.

    An episode records at most ``max_demo_bytes`` (by default ``karel.MAX_TRACE_BYTES``, the
    bound of a Karel trace) of observations, actions and rewards, counted by their data bytes;
    one that has not ended by then is a ``ValueError``, since a task's step limit (up to
    2^32 - 1) lets it run longer than a demonstration can be kept."""
    env = _env(task, **env_kwargs)
    act = _actor(policy, env)
    demos = []
    for k in range(n):
        obs, _ = env.reset(seed=seed + k)
        demo = RobotBallDemo([obs])
        start, recorded = True, obs.nbytes
        while True:
            action = np.asarray(act(obs, start), dtype=np.float32)
            start = False
            obs, reward, terminated, truncated, _ = env.step(action)
            demo.observations.append(obs)
            demo.actions.append(action)
            demo.rewards.append(float(reward))
            if terminated or truncated:
                demo.success = bool(terminated)
                break
            recorded += obs.nbytes + action.nbytes + 8
            if recorded >= max_demo_bytes:
                env.close()
                raise ValueError(
                    f"episode {k} recorded {len(demo.actions)} steps, {max_demo_bytes} bytes,"
                    " without ending; give the task a lower step limit (max_steps)"
                )
        demos.append(demo)
    env.close()
    return demos


def synthesize_robotball(
    demos: list[RobotBallDemo], match: _Match = "exact", margin: float | None = None, **kwargs
):
    """A grid program for the successful ``demos`` (failed episodes are left out): their
    traces matched ``"exact"``ly or on their end states (``"output"``). The keyword arguments
    are ``_core.grid_synthesize``'s (``config``, ``budget``, ``max_depth``, ``max_size``,
    ``time_limit``, ``equivalence``). Returns the program text (or ``None``) and the stats."""
    kept = [d for d in demos if d.success]
    if not kept:
        raise ValueError("no demo to learn from: none succeeded")
    return _core.grid_synthesize([d.trace(margin) for d in kept], match, **kwargs)


def evaluate_robotball_transfer(
    program, task=None, episodes: int = 100, seed: int = 10_000, demonstrator=None, **env_kwargs
) -> list[TransferRow]:
    """Success rate and mean return of a grid program (its text or a
    :class:`RobotBallProgramPolicy`) on ``episodes`` fresh episodes of ``task`` (episode ``k``
    reset with ``seed + k``), and the same for ``demonstrator`` (``"scripted"``, an SB3 model
    or a callable) on the same episodes. A program that ends before success idles until the
    episode is truncated."""
    env = _env(task, **env_kwargs)
    rows = transfer_rows(
        program,
        demonstrator,
        episodes,
        lambda p: evaluate_episodes(_actor(p, env), env, episodes, seed),
    )
    env.close()
    return rows


def train_robotball_agent(
    algo: str = "ppo",
    task=None,
    timesteps: int = 100_000,
    seed: int = 0,
    torch_threads: int | None = None,
    progress: bool = True,
):
    """An SB3 agent trained on ``RobotBall-v0`` for ``timesteps`` steps with ``seed``, on the
    CPU: ``"ppo"`` on 8 envs of the native SB3 vector env (rollouts of 256 steps, batches of
    256) or ``"sac"`` on one env (SB3's defaults; far slower per step). Torch computes with
    :func:`tracesynth.rl.configure_torch`'s threads (``torch_threads``, else
    ``$TRACESYNTH_TORCH_THREADS``, else 1); ``progress`` shows training's progress
    (:func:`tracesynth.rl.learn`). Needs stable-baselines3 (``pip install 'tracesynth[rl]'``)."""
    try:
        from stable_baselines3 import PPO, SAC
    except ImportError as e:
        raise ValueError(
            "training an agent needs stable-baselines3: pip install 'tracesynth[rl]'"
        ) from e
    from tracesynth import rl

    rl.configure_torch(torch_threads)
    model: PPO | SAC
    if algo == "ppo":
        venv = robotball_sb3_vec_env(8, task=task)
        venv.seed(seed)
        model = PPO("MlpPolicy", venv, n_steps=256, batch_size=256, seed=seed, device="cpu")
    elif algo == "sac":
        model = SAC("MlpPolicy", _env(task), seed=seed, device="cpu")
    else:
        raise ValueError(f"algo is 'ppo' or 'sac', got {algo!r}")
    return rl.learn(model, timesteps, progress)


__all__ = [
    "ENV_ID",
    "IDLE",
    "RobotBallDemo",
    "RobotBallProgramPolicy",
    "TransferRow",
    "collect_robotball_demos",
    "evaluate_robotball_transfer",
    "synthesize_robotball",
    "task_program",
    "train_robotball_agent",
]
