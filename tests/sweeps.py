"""What the sweep tests share: the command line as a user runs it (in parallel when asked),
a row's unit and its outcome with the wall time aside, and a results file read strictly."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

# A quick sweep of the standard Karel set: 12 problems by 2 configurations, each solved in
# milliseconds at this budget.
PROBLEMS = [f"d{depth}-00{i}" for depth in (6, 7, 8) for i in range(4)]
QUICK = ["--dataset", "standard", "--configs", "baseline", "probe", "--budget", "3000"]
QUICK += ["--problems", *PROBLEMS, "--quiet"]
# A slow one, for killing a run or racing a second writer against it: the whole standard set
# (150 problems) under the default budget, about 5 s on an idle core.
SLOW = ["--dataset", "standard", "--configs", "baseline", "--quiet"]
SLOW_ROWS = 150


def command() -> list[str]:
    exe = shutil.which("tracesynth")
    return [exe] if exe else [sys.executable, "-m", "tracesynth.cli"]


def start(*args, cwd=None) -> subprocess.Popen:
    """``tracesynth ARGS`` started, its output captured."""
    return subprocess.Popen(
        command() + [str(a) for a in args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=cwd,
    )


def finish(job: subprocess.Popen, timeout: float = 300) -> subprocess.CompletedProcess:
    out, err = job.communicate(timeout=timeout)
    return subprocess.CompletedProcess(job.args, job.returncode, out, err)


def cli(*args, cwd=None, timeout: float = 300) -> subprocess.CompletedProcess:
    return finish(start(*args, cwd=cwd), timeout)


def unit(row: dict) -> tuple:
    """A row's unit: its problem, configuration, limits and prior (what resuming keys by)."""
    return tuple(
        json.dumps(row.get(k), sort_keys=True) for k in ("problem", "config", "limits", "prior")
    )


def outcome(row: dict) -> dict:
    """A row with its wall time aside: what a deterministic search must repeat."""
    return {k: v for k, v in row.items() if k != "seconds"}


def outcomes(rows: list[dict]) -> list[dict]:
    """Rows' outcomes in a fixed order, so runs that wrote them in other orders compare."""
    return sorted(map(outcome, rows), key=lambda r: json.dumps(r, sort_keys=True))


def strict_rows(path: Path) -> list[dict]:
    """Every line of ``path`` as a row: a torn or bad line fails."""
    return [json.loads(line) for line in path.read_text().splitlines()]
