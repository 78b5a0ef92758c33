"""Executors: what runs a bench sweep's units when not rayon in this process.

``tracesynth.bench`` (and ``tracesynth bench run``) finds the units its results file lacks,
each a :class:`~tracesynth._core.BenchUnit` (a problem, a configuration, the limits and the
prior's rule counts, picklable), and calls ``executor(units, writer)``. The executor runs the
units anywhere and hands each row (``unit.run()``'s dict) to ``writer.append``: the writer is
the one process that writes the file, under its lock, skips a unit it holds already and shows
progress. A unit's row is the local runner's row for it, timings aside, since both run it by
the same function. When the executor returns, every unit must have been written, or the run
says how many are missing; a rerun then runs only those.

:class:`RayExecutor` runs units as Ray tasks, on the cluster at ``address`` or on one it
starts on this machine. Units travel in batches of ``batch`` (Ray's cost per task, a few
milliseconds through one driver, is more than many Karel searches take; docs/ray.md measures
it), with at most ``in_flight`` batches submitted at once so a sweep of any size keeps the
driver's memory flat. A task whose worker dies (killed, out of memory, node lost) is retried
by Ray up to ``max_retries`` times; a row reaches the writer only from a finished task's
result, so no unit is lost or written twice. A unit that raises costs only its own row; it,
and a batch that lost its worker too often, are reported once every other row is written. A
driver that stops (an error, ``KeyboardInterrupt``) cancels its tasks and leaves a file a
rerun resumes.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

RAY_MISSING = "executor 'ray' needs Ray: pip install 'tracesynth[ray]'"


class UnitsFailed(RuntimeError):
    """Units that raised, or lost their worker more often than the retries allow; every
    other row is written, so a rerun runs only these."""


def _run_batch(units: Sequence[Any]) -> tuple[list[dict], list[str]]:
    """The rows of a batch of units, run in order (in a Ray worker), and what each unit that
    raised raised: one unit's error does not cost its batch the others' rows."""
    rows, errors = [], []
    for unit in units:
        try:
            rows.append(unit.run())
        except Exception as e:
            errors.append(f"{unit!r}: {type(e).__name__}: {e}")
    return rows, errors


class RayExecutor:
    """Runs a sweep's units as Ray tasks.

    ``address`` is a running cluster's (``"host:6379"``, ``"ray://host:10001"``, or ``"auto"``
    for the one last started on this machine); without one, the cluster ``RAY_ADDRESS`` names,
    else a new local cluster of ``num_cpus`` worker processes (default: one per core), started
    for the run and stopped after. ``batch`` units per task (default 8), at most ``in_flight``
    tasks submitted at once (default four per CPU of the cluster), each retried up to
    ``max_retries`` times when its worker dies. A driver already connected (``ray.init``
    called) runs on that connection.
    """

    def __init__(
        self,
        address: str | None = None,
        *,
        batch: int = 8,
        in_flight: int | None = None,
        max_retries: int = 3,
        num_cpus: int | None = None,
    ) -> None:
        if batch < 1:
            raise ValueError(f"batch must be at least 1, got {batch}")
        if in_flight is not None and in_flight < 1:
            raise ValueError(f"in_flight must be at least 1, got {in_flight}")
        if max_retries < 0:
            raise ValueError(f"max_retries must be at least 0, got {max_retries}")
        if num_cpus is not None and (num_cpus < 1 or address is not None):
            raise ValueError(f"num_cpus is a new local cluster's, at least 1, got {num_cpus}")
        self.address = address
        self.batch = batch
        self.in_flight = in_flight
        self.max_retries = max_retries
        self.num_cpus = num_cpus

    def __call__(self, units: Sequence[Any], writer: Any) -> None:
        ray = _ray()
        if not units:
            return
        started = not ray.is_initialized()
        if started:
            # "local" rather than None: Ray's None joins whichever cluster was started last on
            # this machine (its address file in /tmp), which may be another user's.
            address = self.address or os.environ.get("RAY_ADDRESS") or "local"
            local = {"num_cpus": self.num_cpus} if address == "local" else {}
            ray.init(address=address, include_dashboard=False, log_to_driver=False, **local)
        try:
            self._run(ray, units, writer)
        finally:
            if started:
                ray.shutdown()

    def _run(self, ray: Any, units: Sequence[Any], writer: Any) -> None:
        task = ray.remote(max_retries=self.max_retries, retry_exceptions=False)(_run_batch)
        window = self.in_flight or 4 * max(1, int(ray.cluster_resources().get("CPU", 1)))
        waiting = (list(units[i : i + self.batch]) for i in range(0, len(units), self.batch))
        running: dict[Any, list] = {}
        failed: list[tuple[int, str]] = []

        def submit() -> None:
            batch = next(waiting, None)
            if batch is not None:
                running[task.remote(batch)] = batch

        try:
            for _ in range(window):
                submit()
            self._collect(ray, running, submit, writer, failed)
        except BaseException:
            for ref in running:
                ray.cancel(ref)
            raise
        if failed:
            lost = sum(count for count, _ in failed)
            raise UnitsFailed(
                f"{lost} units failed on Ray, by raising or by losing their worker more than "
                f"{self.max_retries} times (first: {failed[0][1]}); the other rows are "
                "written, and a rerun runs the failed units"
            )

    @staticmethod
    def _collect(ray: Any, running: dict, submit: Any, writer: Any, failed: list) -> None:
        """Hands each finished task's rows to the writer and submits the next batch in its
        place, until no task runs; each unit that raised, and each batch whose task failed
        for good, joins ``failed``."""
        while running:
            ready, _ = ray.wait(list(running), num_returns=1)
            for ref in ready:
                batch = running.pop(ref)
                try:
                    rows, errors = ray.get(ref)
                except ray.exceptions.RayError as e:
                    failed.append((len(batch), f"{type(e).__name__}: {e}"))
                else:
                    for row in rows:
                        writer.append(row)
                    failed.extend((1, error) for error in errors)
                submit()


def _ray() -> Any:
    try:
        import ray
    except ImportError:
        raise ImportError(RAY_MISSING) from None
    return ray


def executor_of(executor: str | Any | None, address: str | None = None) -> Any:
    """The executor ``bench`` takes: ``None``/``"local"`` for rayon here, ``"ray"`` for a
    :class:`RayExecutor` on ``address``, or any callable ``executor(units, writer)``."""
    if executor is None or executor == "local":
        if address is not None:
            raise ValueError("address is a Ray cluster's: give executor='ray' too")
        return None
    if executor == "ray":
        _ray()
        return RayExecutor(address)
    if callable(executor):
        return executor
    raise ValueError(f"executor must be 'local', 'ray' or a callable, got {executor!r}")
