"""A program acting as a policy in the env it was learned for: :class:`ProgramPolicy` acts out
a Karel program on ``KarelDemo-v0``'s observations, and ``ProgramPolicy(program,
env="RobotBall-v0")`` makes the robot-and-ball domain's policy instead."""

from __future__ import annotations

from typing import Any

import numpy as np

from tracesynth import _core
from tracesynth.checks import quoted
from tracesynth.robotball.policy import RobotBallProgramPolicy


class _ForEnv(type):
    """``ProgramPolicy``'s metaclass: calling the class with a ``RobotBall-v0`` ``env`` makes a
    :class:`RobotBallProgramPolicy`, so that the one public name
    ``tracesynth.ProgramPolicy(program, env=...)`` serves both domains while
    ``isinstance(policy, ProgramPolicy)`` still names the Karel policy (a class whose
    ``__new__`` returned another class's object skipped its ``__init__`` unseen)."""

    # The signature is ProgramPolicy.__init__'s, since help() and IDEs read this one.
    def __call__(
        cls,
        program,
        semantics: str = "thesis",
        grammar: str = "thesis",
        env=None,
        on_end: str = "idle",
    ) -> Any:
        if _is_robotball(env):
            return RobotBallProgramPolicy(program)
        return super().__call__(program, semantics, grammar, on_end=on_end)


class ProgramPolicy(metaclass=_ForEnv):
    """A program acting as a policy: one primitive per env step, conditions evaluated on the
    world the observation shows (no access to the env). ``predict`` has SB3's signature and
    takes one observation ``(C, H, W)`` or a batch ``(N, C, H, W)``, each env with its own
    place in the program; ``episode_start`` (as ``evaluate_policy`` passes it) or
    :meth:`reset` begins the program anew. :attr:`finished` says which envs' programs have
    finished.

    ``on_end`` says what a finished program does until its episode ends: ``"idle"`` (the
    default) returns the idle action, 5 (:data:`tracesynth.karel.envs.IDLE`), so the env must be
    made with ``idle_action=True``: ``evaluate_policy(ProgramPolicy("move"),
    gym.make("KarelDemo-v0", idle_action=True))`` scores the program's own episode.
    ``"restart"`` starts it again from the top (which scores a program by what its repeats
    do; an env without the idle action then suffices).

    Loops are capped as under the semantics, by the observation's canvas (which may be larger
    than the world); this differs from a run on the world only for loops that make no
    progress.

    With ``env="RobotBall-v0"`` (or a ``RobotBall-v0`` env) the program is a grid program and
    the policy a :class:`tracesynth.robotball.policy.RobotBallProgramPolicy`
    (the metaclass makes it).
    """

    def __init__(
        self,
        program,
        semantics: str = "thesis",
        grammar: str = "thesis",
        env=None,
        on_end: str = "idle",
    ) -> None:
        if on_end not in ("idle", "restart"):
            raise ValueError(f"on_end must be 'idle' or 'restart'; got {quoted(on_end)}")
        if isinstance(program, str):
            program = _core.parse(program, grammar=grammar)
        self.program = program
        self.on_end = on_end
        self.core = _core.ProgramPolicyCore(program, semantics, on_end)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation, dtype=np.uint8)
        single = obs.ndim == 3
        batch = np.ascontiguousarray(obs[None] if single else obs)
        starts = None if episode_start is None else [bool(s) for s in np.atleast_1d(episode_start)]
        actions = np.asarray(self.core.act(batch, starts), dtype=np.int64)
        return (actions[0] if single else actions), state

    @property
    def finished(self) -> list[bool]:
        return self.core.finished

    def reset(self) -> None:
        self.core.reset()


def _is_robotball(env) -> bool:
    """Whether ``env`` (an env id or an env) is ``RobotBall-v0``."""
    if env is None:
        return False
    if isinstance(env, str):
        return env.removeprefix("tracesynth:") == "RobotBall-v0"
    spec = getattr(env, "spec", None)
    return spec is not None and spec.id.removeprefix("tracesynth:") == "RobotBall-v0"
