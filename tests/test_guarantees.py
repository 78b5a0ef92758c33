"""The guarantees issue 15's campaign found holding, re-tested so that they keep holding: a run
killed with SIGKILL resumes to the rows of an uninterrupted one, results do not depend on the
thread count, the LLM client recovers from every transient fault and gives up with a clear
error after its retries, and threads can use the API at once.

Everything that could crash, hang or depend on process-wide state (rayon's pool, the GIL's
switch interval) runs in a subprocess with a generous timeout."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest
import tracesynth
from chat_server import ChatServer
from tracesynth import prior

SECRET = "sk-test-guarantees-SECRET"
KEY_ENV = "TRACESYNTH_TEST_KEY"
TIMEOUT = 600  # seconds; a bound on a hang, not a measurement
CLI = "import sys; from tracesynth.cli import main; sys.exit(main())"


def _env(**extra) -> dict:
    return {**os.environ, KEY_ENV: SECRET, **extra}


def _python(code: str, *args: str, **extra) -> str:
    """What ``python -c code args`` printed, asserting it succeeded."""
    done = subprocess.run(
        [sys.executable, "-c", code, *args],
        env=_env(**extra),
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout


def _cli(argv: list[str], **extra) -> str:
    return _python(CLI, *argv, **extra)


def _lines(path) -> list[str]:
    return path.read_text().splitlines() if path.exists() else []


def _kill_after_first_row(argv: list[str], out, **extra) -> int:
    """Runs the command line, SIGKILLs it once ``out`` holds a whole row, and returns how many
    rows it had written. Fails if the run ended on its own first (then nothing was killed)."""
    proc = subprocess.Popen(
        [sys.executable, "-c", CLI, *argv],
        env=_env(**extra),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + TIMEOUT
        while not (out.exists() and "\n" in out.read_text()):
            assert proc.poll() is None, "the run ended before it wrote a row"
            assert time.monotonic() < deadline, "no row within the timeout"
            time.sleep(0.01)
        assert proc.poll() is None, "the run ended before the kill"
        os.kill(proc.pid, signal.SIGKILL)
        assert proc.wait(TIMEOUT) == -signal.SIGKILL
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return len(_lines(out))


def _tear(out) -> None:
    """Appends half a row without its newline, as a kill in the middle of a write leaves it."""
    first = _lines(out)[0]
    with out.open("a") as file:
        file.write(first[: len(first) // 2])


def _untimed(row: dict) -> dict:
    return {k: v for k, v in row.items() if k != "seconds"}


# Resuming after kill -9


def test_bench_run_killed_with_sigkill_resumes_to_the_uninterrupted_rows(tmp_path):
    # 150 problems on one thread: rows finish one by one, so the kill lands between them.
    argv = ["bench", "run", "--configs", "baseline", "--budget", "20000", "--quiet"]
    problems = len(tracesynth.Dataset.standard())
    whole, killed = tmp_path / "whole.jsonl", tmp_path / "killed.jsonl"
    _cli([*argv, "--out", str(whole)])
    expected = [json.loads(line) for line in _lines(whole)]
    assert len(expected) == problems
    written = _kill_after_first_row([*argv, "--out", str(killed)], killed, RAYON_NUM_THREADS="1")
    assert 1 <= written < problems
    _tear(killed)
    _cli([*argv, "--out", str(killed)])
    rows = [json.loads(line) for line in _lines(killed)]
    assert len(rows) == problems, "one row per (problem, configuration), the torn one redone"
    assert sorted(map(_untimed, rows), key=json.dumps) == sorted(
        map(_untimed, expected), key=json.dumps
    )


def test_prior_sample_killed_with_sigkill_resumes_to_the_uninterrupted_rows(tmp_path):
    data = tmp_path / "set.json"
    small = tracesynth.Dataset.generate(depths=[6, 7], per_depth=2, seed=3)
    small.save(data)
    whole, killed = tmp_path / "whole.jsonl", tmp_path / "killed.jsonl"
    with ChatServer(delay=0.3) as server:
        argv = ["prior", "sample", "--dataset", str(data), "--model", "m", "-n", "2"]
        argv += ["--base-url", server.url, "--api-key-env", KEY_ENV, "--concurrency", "1"]
        _cli([*argv, "--out", str(whole)])
        asked = len(server.requests)
        written = _kill_after_first_row([*argv, "--out", str(killed)], killed)
        assert 1 <= written < len(small)
        _tear(killed)
        _cli([*argv, "--out", str(killed)])
        # At most the one request in flight at the kill is asked twice.
        assert len(server.requests) - asked <= len(small) + 1
    rows = prior.read_samples(killed)
    assert len(_lines(killed)) == len(rows) == len(small), "the torn line was dropped"
    by_problem = lambda r: r["problem"]  # noqa: E731
    assert sorted(rows, key=by_problem) == sorted(prior.read_samples(whole), key=by_problem)


# Thread counts

_PER_THREAD_COUNT = """
import json, sys, tracesynth
data = tracesynth.Dataset.generate(depths=[6, 7], per_depth=2, seed=4)
rows = tracesynth.bench(
    data, ["baseline", "probe+traces+depth"], sys.argv[1], budget=8000, progress=False
)
result = tracesynth.synthesize(data[1], config="probe+traces+depth", budget=20000)
stats = {k: v for k, v in result.stats.items() if k != "seconds"}
rows = sorted(({k: v for k, v in r.items() if k != "seconds"} for r in rows), key=json.dumps)
print(json.dumps({"dataset": data.to_json(), "rows": rows,
                  "program": str(result.program), "stats": stats}, sort_keys=True, default=str))
"""


def test_results_are_the_same_for_every_thread_count(tmp_path):
    runs = {
        threads: _python(
            _PER_THREAD_COUNT, str(tmp_path / f"r{threads}.jsonl"), RAYON_NUM_THREADS=str(threads)
        )
        for threads in (1, 2, 8)
    }
    first = json.loads(runs[1])
    assert len(first["rows"]) == 8 and first["program"] != "None"
    assert runs[2] == runs[1] and runs[8] == runs[1]


# The LLM client's recovery

# Each transient fault, and the error once the retries are spent.
FAULTS = {
    "429": (("status", 429, {"Retry-After": "0"}), "answered 429"),
    "500": (("status", 500, {}), "answered 500"),
    "503": (("status", 503, {}), "answered 503"),
    "timeout": (("slow", 2.0), "no answer within 0.5 s"),
    "dropped connection": (("drop",), "cannot reach"),
    "connection reset": (("reset",), "cannot reach"),
    "malformed JSON": (("malformed",), "malformed responses"),
}


def _config(server, retries: int) -> prior.LLMConfig:
    return prior.LLMConfig(
        model="m", base_url=server.url, n=2, retries=retries, timeout=0.5, api_key_env=KEY_ENV
    )


@pytest.mark.parametrize("fault", FAULTS)
def test_the_client_recovers_from_each_fault_and_gives_up_after_its_retries(fault, monkeypatch):
    monkeypatch.setenv(KEY_ENV, SECRET)
    behaviour, message = FAULTS[fault]
    with ChatServer() as server:
        server.script = [behaviour, behaviour]
        assert prior.complete("p", _config(server, retries=2)) == ["answer 0", "answer 1"]
        assert len(server.requests) == 3, "two faults, then the answer"
        server.default = behaviour
        with pytest.raises(prior.LLMError, match=message) as error:
            prior.complete("p", _config(server, retries=2))
        assert len(server.requests) == 3 + 3, "the first try and exactly 2 retries"
    assert server.url in str(error.value)


# Threads

_THREADS = """
import json, sys, threading
from concurrent.futures import ThreadPoolExecutor
import gymnasium as gym
import tracesynth
from tracesynth import karel

data = tracesynth.Dataset.generate(depths=[6, 7], per_depth=2, seed=4)

def solve(i):
    r = tracesynth.synthesize(data[i], config="probe+traces+depth", budget=10000)
    return str(r.program), r.stats["enumerated"]

def run(i):
    world = data[i].examples[0][0]
    done = karel.run(data[i].program, world)
    return done.outcome, [w.to_ascii() for w in done.trace]

def generate(i):
    d = tracesynth.Dataset.generate(depths=[6], per_depth=2, seed=100 + i)
    return d.to_json(), d[0].transfer(d[1].program)

def steps(i):
    env = gym.make("KarelDemo-v0")
    obs, _ = env.reset(seed=i)
    out = [obs.tobytes().hex()]
    for t in range(40):
        obs, reward, terminated, truncated, _ = env.step((i + t) % 5)
        out.append([obs.tobytes().hex(), float(reward), terminated, truncated])
        if terminated or truncated:
            obs, _ = env.reset(seed=i + t)
    return out

jobs = [(f, i) for i in range(4) for f in (solve, run, generate, steps)]
sequential = [f(i) for f, i in jobs]
with ThreadPoolExecutor(8) as pool:
    for _ in range(3):
        futures = [pool.submit(f, i) for f, i in reversed(jobs)]
        threaded = [fut.result() for fut in reversed(futures)]
        assert threaded == sequential, [j for j, a, b in zip(jobs, threaded, sequential) if a != b]
print(len(jobs), "jobs, threaded as sequential")
"""


def test_eight_threads_at_once_give_the_sequential_results():
    assert _python(_THREADS).strip() == "16 jobs, threaded as sequential"


_GIL = """
import sys, threading, time
import tracesynth

# A search of about 140,000 candidates: long enough for the counter to tick many times.
problem = tracesynth.Dataset.standard()["d8-010"]
ticks = 0
stop = False

def count():
    global ticks
    while not stop:
        ticks += 1
        time.sleep(0.0005)  # releases the GIL, so that the main thread can take it back

# With a switch interval this long, a thread that holds the GIL keeps it until it releases
# it itself: the counter can only tick while the main thread has released it.
sys.setswitchinterval(1000)
counter = threading.Thread(target=count)
counter.start()

def ticks_during(work):
    before = ticks
    work()
    return ticks - before

busy = ticks_during(lambda: sum(range(3_000_000)))
search = ticks_during(
    lambda: tracesynth.synthesize(problem, config="baseline", budget=1_000_000)
)
stop = True
counter.join()
print(busy, search)
"""


def test_a_long_synthesize_releases_the_gil():
    busy, search = map(int, _python(_GIL).split())
    assert busy == 0, "Python code holds the GIL: the counter cannot tick (the control)"
    assert search > 0, "the counter ticked while synthesize ran: it released the GIL"
