"""Demonstrations, programs as policies, and transfer: the loop from a policy acting in
``KarelDemo-v0`` to a synthesized program acting in it again.

- :func:`collect_demos` runs a policy (``"expert"``: the task's reference program; an SB3
  model; or a callable ``obs -> action``) for ``n`` episodes and records each :class:`Demo`,
  at most ``karel.MAX_TRACE_BYTES`` of states an episode.
- :meth:`Demo.trace` abstracts an episode into the thesis' symbolic trace: steps that change
  nothing are dropped (repeated states collapse); ``cut_loops`` also cuts out every detour
  that comes back to a state already visited.
- :func:`demo_problem` turns demos into a synthesis problem; ``tracesynth.synthesize`` takes
  demos directly; :func:`task_max_depth` is a search depth that fits a task.
- :class:`ProgramPolicy` (:mod:`tracesynth.karel.policy`) acts out a program one primitive
  per step, evaluating conditions on the observation alone, with SB3's ``predict`` signature.
- :func:`evaluate_transfer` measures a program (or policy) on fresh worlds, beside the
  demonstrating policy on the same worlds (:mod:`tracesynth.transfer`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import gymnasium as gym
import numpy as np

from tracesynth import _core
from tracesynth.karel.envs import task_spec
from tracesynth.karel.policy import ProgramPolicy
from tracesynth.transfer import TransferRow, evaluate_episodes, transfer_rows

if TYPE_CHECKING:
    from tracesynth._core import _Match

THESIS_MAX_DEPTH = 8
"""The thesis' search limit on depth (a leaf has depth 1, as ``Program.depth`` counts)."""


@dataclass
class Demo:
    """One episode: the symbolic states (the reset state, then one per step), the actions and
    rewards, and whether it reached the goal."""

    states: list
    actions: list[int] = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    success: bool = False

    def trace(self, cut_loops: bool = False) -> list:
        """The episode as the thesis' trace: the start state and every state an action
        changed; consecutive repeats collapse. With ``cut_loops``, a return to an earlier
        state cuts out everything since it (a dithering agent's detours)."""
        trace: list = []
        where: dict = {}  # where: each kept state's index, so a cut costs what it removes
        for state in self.states:
            if trace and trace[-1] == state:
                continue
            if cut_loops and state in where:
                for gone in trace[where[state] + 1 :]:
                    del where[gone]
                del trace[where[state] + 1 :]
                continue
            where[state] = len(trace)
            trace.append(state)
        return trace


def _env(env, **kwargs) -> gym.Env:
    if isinstance(env, gym.Env):
        return env
    return gym.make("KarelDemo-v0", task=env, **kwargs)


def _actor(policy, env) -> tuple[Callable, Callable | None]:
    """A function ``(obs, episode_start) -> action`` for a policy argument, and for a program
    (``"expert"`` or a :class:`ProgramPolicy`) a function saying whether the program has run
    out (``None`` for other policies)."""
    if isinstance(policy, str):
        if policy != "expert":
            raise ValueError(f"policy must be 'expert', an SB3 model or a callable, not {policy!r}")
        # Its episodes end where it runs out (see `finished`), so it never idles.
        policy = ProgramPolicy(
            _core.parse(env.unwrapped.task_definition["program"], grammar=_grammar(env)),
            semantics=_semantics(env),
        )
    finished = (lambda: policy.finished[0]) if isinstance(policy, ProgramPolicy) else None
    if hasattr(policy, "predict"):
        return (
            lambda obs, start: int(
                np.asarray(
                    policy.predict(obs, episode_start=np.array([start]), deterministic=True)[0]
                )
            ),
            finished,
        )
    if callable(policy):
        return (lambda obs, start: int(policy(obs))), None
    raise TypeError("policy must be 'expert', an SB3 model (with predict) or a callable")


def _grammar(env) -> str:
    return env.unwrapped.task_definition.get("grammar", "thesis")


def _semantics(env) -> str:
    return env.unwrapped.task_definition.get("semantics", "thesis")


def collect_demos(env, policy="expert", n: int = 5, seed: int = 0) -> list[Demo]:
    """Runs ``policy`` for ``n`` episodes of ``env`` (an env, or a task name for
    ``KarelDemo-v0``), episode ``k`` reset with seed ``seed + k``, and records them.

    An episode records at most ``karel.MAX_TRACE_BYTES`` of states (``karel.snapshot_bytes``
    each, as a trace counts them); one that has not ended by then is a ``ValueError``, since
    the env's step limit lets it run longer than a demonstration can be kept. A program's
    episode (``"expert"`` or a :class:`ProgramPolicy`) ends where the program runs out, as
    prog_policies ends a program's run, not with the idling or restart that would follow; it
    is then not a success."""
    env = _env(env)
    act, finished = _actor(policy, env)
    demos = []
    for k in range(n):
        obs, info = env.reset(seed=seed + k)
        demo = Demo(states=[info["world"]])
        room = _core.MAX_TRACE_BYTES // _core.snapshot_bytes(info["world"])
        start = True
        while True:
            action = act(obs, start)
            if finished is not None and finished():
                break
            start = False
            obs, reward, terminated, truncated, info = env.step(action)
            demo.actions.append(action)
            demo.rewards.append(float(reward))
            demo.states.append(info["world"])
            if terminated or truncated:
                demo.success = bool(terminated)
                break
            if len(demo.states) >= room:
                raise ValueError(
                    f"episode {k} recorded {room} states, karel.MAX_TRACE_BYTES of them, without"
                    " ending; give the env a lower step limit (max_steps)"
                )
        demos.append(demo)
    return demos


def demo_problem(
    demos: list[Demo],
    *,
    match: _Match = "exact",
    successful_only: bool = True,
    cut_loops: bool = False,
    grammar: str = "thesis",
    semantics: str = "thesis",
):
    """The synthesis problem of some demos: each demo's trace is an example (its first state
    the input, its last the output). ``successful_only`` drops failed episodes; ``match`` is
    ``"exact"`` (reproduce every trace) or ``"output"`` (reproduce the outputs, traces only
    guiding Probe), the choice for noisy demos whose traces no short program reproduces."""
    kept = [d for d in demos if d.success or not successful_only]
    if not kept:
        raise ValueError("no demo to learn from: none reached the goal (successful_only=True)")
    examples = []
    for demo in kept:
        trace = demo.trace(cut_loops=cut_loops)
        examples.append((trace[0], trace, trace[-1]))
    return _core.Problem(examples, grammar=grammar, semantics=semantics, match=match)


def task_max_depth(task=None) -> int:
    """A search depth that fits ``task`` (a task name, ``"bench:<id>"`` or a definition): the
    thesis' max depth 8, or the depth of the task's reference program where that is deeper
    (``four-corners``' program has depth 9), so that the program the demos show is in reach."""
    _, spec = task_spec(task)
    reference = _core.parse(spec["program"], grammar=spec.get("grammar", "thesis"))
    return max(THESIS_MAX_DEPTH, reference.depth)


def evaluate_transfer(
    policy_or_program,
    task=None,
    episodes: int = 100,
    seed: int = 10_000,
    demonstrator=None,
    **env_kwargs,
) -> list[TransferRow]:
    """Success rate and mean return of a program (a ``Program``, its text, or a
    :class:`ProgramPolicy`) or any policy on ``episodes`` fresh worlds of ``task`` (episode
    ``k`` reset with ``seed + k``; ``env_kwargs`` such as ``layout={"length": [13, 30]}``
    draw larger worlds than the demos had), and the same for ``demonstrator`` (``"expert"``,
    an SB3 model or a callable) on the same worlds. A program's episode ends, failed, once the
    program has finished without reaching the goal."""
    env = _env(task, **env_kwargs)

    def score(policy) -> tuple[float, float]:
        if isinstance(policy, str | _core.Program) and not (
            isinstance(policy, str) and policy == "expert"
        ):
            policy = ProgramPolicy(policy, grammar=_grammar(env), semantics=_semantics(env))
        act, finished = _actor(policy, env)
        return evaluate_episodes(act, env, episodes, seed, finished)

    return transfer_rows(policy_or_program, demonstrator, episodes, score)


__all__ = [
    "THESIS_MAX_DEPTH",
    "Demo",
    "ProgramPolicy",
    "TransferRow",
    "collect_demos",
    "demo_problem",
    "evaluate_transfer",
    "task_max_depth",
]
