"""Training stable-baselines3 agents on tracesynth's envs: torch's thread count and progress.

:func:`configure_torch` sets torch to one thread unless told otherwise, and :func:`learn` trains
a model with a progress bar (SB3's, which needs ``tqdm`` and ``rich``, both in the ``rl`` extra)
or, without them, a progress line now and then. The CLI's ``--policy ppo`` and
:func:`tracesynth.robotball_demos.train_robotball_agent` train through both.
"""

from __future__ import annotations

import os
import sys
import time

from tracesynth.checks import whole_number

TORCH_THREADS_VARIABLE = "TRACESYNTH_TORCH_THREADS"
"""The environment variable that, when set, gives :func:`configure_torch`'s default."""

MAX_TORCH_THREADS = 1024
"""Most threads :func:`configure_torch` sets."""

PROGRESS_LINES = 10
"""Progress lines :func:`learn` prints over a run when it cannot show a bar."""


def configure_torch(threads: int | None = None) -> int:
    """Sets the threads torch computes with (``torch.set_num_threads``) and returns how many:
    ``threads`` if given, else ``$TRACESYNTH_TORCH_THREADS`` if set, else 1.

    One, because tracesynth's policies are small MLPs (two layers of 64) on batches of at most
    a few hundred rows: each operation is microseconds of work, which torch's pool (a thread
    per core by default) spends longer handing out and joining than computing, while the
    envs, stepped in Rust, want the same cores. On this project's 2-core machine 4,096 PPO
    steps on ``KarelDemo-v0`` took 66 s with torch's default and 3.9 s with one thread. Give
    more for large policies (CNNs on big observations). A number outside
    ``1..=MAX_TORCH_THREADS`` (1,024), or a variable that is not one, is a ``ValueError``."""
    if threads is None:
        value = os.environ.get(TORCH_THREADS_VARIABLE)
        if value is None:
            threads = 1
        else:
            threads = _number(value, TORCH_THREADS_VARIABLE)
    threads = whole_number(threads, "threads", 1, MAX_TORCH_THREADS)
    import torch

    torch.set_num_threads(threads)
    return threads


def _number(text: str, name: str) -> int:
    """``text`` as a whole number of threads; a ``ValueError`` naming ``name`` otherwise."""
    try:
        value = int(text)
    except ValueError:
        value = None
    if value is None or not 1 <= value <= MAX_TORCH_THREADS:
        raise ValueError(f"{name} must be a whole number in 1..={MAX_TORCH_THREADS}; got {text!r}")
    return value


def progress_bar_available() -> bool:
    """Whether SB3's progress bar can be shown (``tqdm`` and ``rich`` import)."""
    try:
        import rich  # noqa: F401
        import tqdm  # noqa: F401
    except ImportError:
        return False
    return True


def learn(model, timesteps: int, progress: bool = True):
    """``model.learn(timesteps)`` with progress shown when ``progress``: SB3's progress bar
    (drawn by rich on stdout) if :func:`progress_bar_available`, else :data:`PROGRESS_LINES`
    lines of steps done and seconds taken, on stderr. Returns the model."""
    if not progress:
        return model.learn(timesteps)
    if progress_bar_available():
        return model.learn(timesteps, progress_bar=True)
    return model.learn(timesteps, callback=_progress_lines(timesteps))


def _progress_lines(timesteps: int):
    """An SB3 callback that prints a progress line each tenth of ``timesteps``."""
    from stable_baselines3.common.callbacks import BaseCallback

    class ProgressLines(BaseCallback):
        """Prints ``steps / total (percent), seconds`` when a tenth more is done."""

        def _on_training_start(self) -> None:
            self.start = time.perf_counter()
            self.first = self.model.num_timesteps
            self.next_line = 1

        def _on_step(self) -> bool:
            done = self.model.num_timesteps - self.first
            while self.next_line <= PROGRESS_LINES and (
                done * PROGRESS_LINES >= self.next_line * timesteps
            ):
                seconds = time.perf_counter() - self.start
                percent = 100 * self.next_line // PROGRESS_LINES
                print(
                    f"trained {done:,} / {timesteps:,} steps ({percent}%), {seconds:.1f} s",
                    file=sys.stderr,
                    flush=True,
                )
                self.next_line += 1
            return True

    return ProgressLines()
