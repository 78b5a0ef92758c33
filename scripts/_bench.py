"""The timing loop and table helpers the env benchmarks share (``bench_env.py``,
``bench_robotball.py``)."""

from __future__ import annotations

import json
import os
import tempfile
import time
from pathlib import Path


def measure(step, min_seconds: float, warmup: float = 0.2) -> float:
    """Calls per second of ``step()``: a warm-up of ``warmup * min_seconds``, then chunks of
    calls, growing while a chunk stays under a tenth of the budget, until ``min_seconds``."""

    def run(seconds):
        calls, chunk, start = 0, 1, time.perf_counter()
        while (elapsed := time.perf_counter() - start) < seconds:
            for _ in range(chunk):
                step()
            calls += chunk
            if (time.perf_counter() - start - elapsed) * 2 < seconds / 10:
                chunk *= 2
        return calls / (time.perf_counter() - start)

    run(warmup * min_seconds)
    return run(min_seconds)


def ratio(a: float | None, b: float | None) -> str:
    if not (a and b):
        return "-"
    return f"{a / b:.1f}x" if a >= b else f"{a / b:.3f}x"


def write_json(path: Path, results: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile("w", dir=path.parent, suffix=".tmp", delete=False) as f:
        json.dump(results, f, indent=2)
    os.replace(f.name, path)
