"""What a single env does at an episode's end, shared by every env: ``info["is_success"]`` on
the step that ends it, and a ``step()`` after it without ``reset()`` as Gymnasium's own envs
answer one."""

from __future__ import annotations

from gymnasium import logger


def success_info(info: dict, terminated: bool, truncated: bool, success: bool) -> dict:
    """``info`` with ``info["is_success"] = success`` when the step ended the episode, unchanged
    otherwise: SB3's key, from which its algorithms log ``rollout/success_rate`` and
    ``EvalCallback`` its success rate."""
    if terminated or truncated:
        info["is_success"] = success
    return info


class EndedEpisode:
    """An episode's last step, kept so that a ``step()`` after it without ``reset()`` does
    what Gymnasium's own envs do (CartPole): warn once, change nothing, pay 0, and report the
    episode's end again."""

    __slots__ = ("last", "warned")

    def __init__(self, obs, terminated: bool, truncated: bool, info: dict) -> None:
        self.last = (obs, terminated, truncated, info)
        self.warned = False

    def step(self):
        """The step after the end: ``(obs, 0.0, terminated, truncated, info)`` of the last one."""
        if not self.warned:
            logger.warn(
                "You are calling 'step()' even though this environment has already returned "
                "terminated = True or truncated = True. You should always call 'reset()' once "
                "you receive it; this step changes nothing and pays 0."
            )
            self.warned = True
        obs, terminated, truncated, info = self.last
        return obs, 0.0, terminated, truncated, info


def ended(obs, terminated: bool, truncated: bool, info: dict) -> EndedEpisode | None:
    """The :class:`EndedEpisode` of a step that ended its episode, else ``None``."""
    return EndedEpisode(obs, terminated, truncated, info) if terminated or truncated else None


def finish_step(
    obs, reward, terminated: bool, truncated: bool, info: dict, succeeded: bool = True
) -> tuple[tuple, EndedEpisode | None]:
    """A core's step as Gymnasium's ``step()`` returns it, ``(obs, reward, terminated,
    truncated, info)`` with ``info`` marked by :func:`success_info`, and the step's
    :class:`EndedEpisode` (see :func:`ended`), which the env keeps for a ``step()`` after the
    end. ``succeeded`` says whether a termination is a success (under a crashing semantics a
    crash is not)."""
    success_info(info, terminated, truncated, terminated and succeeded)
    return (obs, reward, terminated, truncated, info), ended(obs, terminated, truncated, info)
