"""A grid program driving the continuous robot: each primitive a closed-loop controller with a
timeout (in Rust, ``_core.RobotBallDriver``), conditions read from the observation's grid
abstraction, so the program the grid search found acts in ``RobotBall-v0``."""

from __future__ import annotations

import numpy as np

from tracesynth import _core

#: An idle action: stand still with the gripper open.
IDLE = np.array([0.0, 0.0, -1.0], dtype=np.float32)


class RobotBallProgramPolicy:
    """A grid program acting as a policy in ``RobotBall-v0``. ``predict`` has SB3's signature
    and takes one observation ``(12,)`` or a batch ``(N, 12)``, each env with its own driver;
    ``episode_start`` (as ``evaluate_policy`` passes it) or :meth:`reset` starts the program
    anew. Once a program has ended (or failed: see :attr:`status`) its env gets the idle
    action, gripper open."""

    def __init__(self, program: str) -> None:
        self.program = _core.RobotBallDriver(program).program
        self._drivers: list = []

    def _drivers_for(self, n: int) -> list:
        if len(self._drivers) != n:
            self._drivers = [_core.RobotBallDriver(self.program) for _ in range(n)]
        return self._drivers

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation, dtype=np.float32)
        single = obs.ndim == 1
        batch = np.ascontiguousarray(obs[None] if single else obs)
        drivers = self._drivers_for(len(batch))
        if episode_start is not None:
            for driver, start in zip(drivers, np.atleast_1d(episode_start), strict=True):
                if start:
                    driver.restart()
        actions = np.stack([_act(d, o) for d, o in zip(drivers, batch, strict=True)])
        return (actions[0] if single else actions), state

    @property
    def status(self) -> list[str]:
        """Each env's program: ``ready``, ``running``, ``finished``, ``timeout <primitive>``
        or ``failed``."""
        return [d.status for d in self._drivers]

    def reset(self) -> None:
        for d in self._drivers:
            d.restart()


def _act(driver, obs) -> np.ndarray:
    action = driver.act(obs)
    return IDLE.copy() if action is None else action
