"""Transfer: a policy scored on fresh episodes, the measure both domains report beside their
demonstrator (:func:`tracesynth.karel.demos.evaluate_transfer`,
:func:`tracesynth.robotball.demos.evaluate_robotball_transfer`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass
class TransferRow:
    """A policy's results on fresh worlds."""

    policy: str
    episodes: int
    success_rate: float
    mean_return: float


def evaluate_episodes(actor, env, episodes: int, seed: int, finished=None) -> tuple[float, float]:
    """Success rate and mean return over ``episodes`` episodes; ``finished`` (for programs)
    ends an episode, failed, when the program has run out before the goal: the action it
    offers then is an idle (or its restart's), so it is not taken."""
    successes, returns = 0, []
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        total, start = 0.0, True
        while True:
            action = actor(obs, start)
            if finished is not None and finished():
                break
            start = False
            obs, reward, terminated, truncated, info = env.step(action)
            total += reward
            if terminated or truncated:
                successes += bool(info.get("is_success", terminated))
                break
        returns.append(total)
    return successes / episodes, float(np.mean(returns))


def transfer_rows(
    program, demonstrator, episodes: int, score: Callable[[Any], tuple[float, float]]
) -> list[TransferRow]:
    """The program's row, then the demonstrator's when there is one, each policy ``score``d
    (its success rate and mean return) on the same ``episodes`` episodes."""
    candidates = [("program", program)]
    if demonstrator is not None:
        candidates.append(("demonstrator", demonstrator))
    return [TransferRow(label, episodes, *score(policy)) for label, policy in candidates]
