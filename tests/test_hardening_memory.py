"""Issue 15, defect 2: every recorded trace, and everything built from one, has a bound in
bytes. Each reproducer runs in a subprocess under an address-space limit (a failed allocation
there aborts the subprocess, not the test run) and must end with the outcome named here."""

import json
import subprocess

import gymnasium as gym
import numpy as np
import pytest
import tracesynth
from isolated import run_isolated
from tracesynth import karel

ADDRESS_SPACE = 2 << 30


def run_limited(code: str) -> subprocess.CompletedProcess:
    return run_isolated(code, ADDRESS_SPACE, timeout=600)


def report(code: str) -> dict:
    """Runs `code` (which prints one JSON object last) under the limit and reads what it says."""
    done = run_limited(code)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.splitlines()[-1])


RUN_REPORT = (
    "import json\n"
    "from tracesynth import karel\n"
    "run = karel.run(program, world)\n"
    "trace = run.trace\n"
    "print(json.dumps({'outcome': run.outcome, 'reason': run.reason, 'actions': run.actions,\n"
    "    'trace_len': len(trace), 'snapshot': karel.snapshot_bytes(world),\n"
    "    'final_is_last': run.final == trace[-1],\n"
    "    'distinct': all(a != b for a, b in zip(trace, trace[1:])),\n"
    "    'final_dir': run.final.direction, 'last_dir': trace[-1].direction}))\n"
)


def test_snapshots_count_two_bytes_a_cell():
    small, large = karel.World(1, 1), karel.World(255, 255)
    assert karel.snapshot_bytes(large) - karel.snapshot_bytes(small) == 2 * (255 * 255 - 1)
    assert karel.MAX_TRACE_BYTES == 64 * 2**20


@pytest.mark.parametrize(
    ("setup", "last_turn"),
    [
        # Issue 15: 11 nested REPEAT(R=5) of a turn on 32x32 took over 16 GB, then SIGABRT.
        (
            "program = karel.parse('REPEAT(R=5, ' * 11 + 'turnLeft' + ')' * 11)\n"
            "world = karel.World(32, 32)\n",
            True,
        ),
        # Three nested WHILEs of turns on the largest world: some 5 million changes within the
        # thesis' 10,000,000 events, 130 kB each.
        (
            "program = karel.parse('WHILE(noMarkersPresent, (turnLeft; WHILE(noMarkersPresent,'\n"
            "    ' (turnLeft; WHILE(noMarkersPresent, turnLeft)))))')\n"
            "world = karel.World(255, 255)\n",
            True,
        ),
    ],
    ids=["nested-repeats-32x32", "nested-whiles-255x255"],
)
def test_a_long_trace_ends_at_the_trace_limit(setup, last_turn):
    got = report("from tracesynth import karel\n" + setup + RUN_REPORT)
    assert (got["outcome"], got["reason"]) == ("limit", "trace limit")
    # The trace holds as many states as fit; every one is a turn, as is the change that did
    # not fit, so the actions are the recorded changes plus that one.
    assert got["trace_len"] == karel.MAX_TRACE_BYTES // got["snapshot"]
    assert got["actions"] == got["trace_len"]
    assert got["distinct"] and not got["final_is_last"]
    turned_left = {"N": "W", "W": "S", "S": "E", "E": "N"}
    assert turned_left[got["last_dir"]] == got["final_dir"]


def test_the_untraced_run_of_the_same_program_reaches_the_event_limit():
    program = karel.parse(
        "WHILE(noMarkersPresent, (turnLeft; WHILE(noMarkersPresent,"
        " (turnLeft; WHILE(noMarkersPresent, turnLeft)))))"
    )
    run = karel.run(program, karel.World(255, 255), trace=False)
    assert (run.outcome, run.reason, run.trace) == ("limit", "event limit", [])


def test_a_bound_of_k_snapshots_records_k_states():
    world = karel.World(3, 4)
    program = karel.parse("REPEAT(R=5, turnRight)")
    for k in range(7):
        run = karel.run(program, world, max_trace_bytes=k * karel.snapshot_bytes(world))
        assert len(run.trace) == min(k, 6)
        assert run.outcome == ("finished" if k == 6 else "limit")
        # k states fit: the start and k - 1 turns; the k-th turn finds the trace full.
        assert run.actions == (5 if k == 6 else k)
    run = karel.run(program, world, max_trace_bytes=6 * karel.snapshot_bytes(world) - 1)
    assert (run.outcome, run.reason, len(run.trace)) == ("limit", "trace limit", 5)


@pytest.mark.parametrize(
    ("value", "error"),
    [
        (-1, ValueError),
        (2**63, ValueError),
        (2**64, ValueError),
        (1.5, TypeError),
        ("8", TypeError),
    ],
)
def test_max_trace_bytes_is_a_byte_count(value, error):
    with pytest.raises(error, match="max_trace_bytes"):
        karel.run(karel.parse("move"), karel.World(2, 2), max_trace_bytes=value)


def test_generation_on_the_largest_worlds_ends_in_bounded_memory():
    # Issue 15: the traces of one batch of attempts on 255x255 worlds took all memory.
    got = report(
        "import json\n"
        "from tracesynth import Dataset, karel\n"
        "try:\n"
        "    d = Dataset.generate(depths=[6], per_depth=1, rows=255, cols=255, worlds=1)\n"
        "    p = d[0]\n"
        "    states = sum(len(e[1]) for e in p.examples)\n"
        "    print(json.dumps({'problems': len(d), 'states': states,\n"
        "        'snapshot': karel.snapshot_bytes(p.examples[0][0])}))\n"
        "except ValueError as e:\n"
        "    print(json.dumps({'error': str(e)}))\n"
    )
    assert got.get("problems") == 1, got
    assert got["states"] * got["snapshot"] <= karel.MAX_TRACE_BYTES


def test_reading_a_dataset_does_not_record_more_than_its_trace():
    # A short trace in the file and a program that runs 10,000,000 events on a 255x255 world:
    # checking it used to record millions of snapshots.
    got = report(
        "import json\n"
        "from tracesynth import Dataset, karel\n"
        "d = json.loads(Dataset.generate(depths=[6], per_depth=1, worlds=1, held_out=0,\n"
        "    actions=[3], pick_then_drop=False).to_json())\n"
        "big = karel.World(255, 255).to_ascii()\n"
        "p = d['problems'][0]\n"
        "p['program'] = 'WHILE(noMarkersPresent, (turnLeft; WHILE(noMarkersPresent,'\\\n"
        "    ' (turnLeft; WHILE(noMarkersPresent, turnLeft)))))'\n"
        "p['depth'] = karel.parse(p['program']).depth\n"
        "p['examples'] = [{'input': big, 'trace': [big], 'output': big}]\n"
        "try:\n"
        "    Dataset.from_json(json.dumps(d))\n"
        "    print(json.dumps({'read': True}))\n"
        "except ValueError as e:\n"
        "    print(json.dumps({'error': str(e)}))\n"
    )
    assert "does not reproduce this trace" in got.get("error", ""), got


def test_a_demo_that_never_ends_stops_at_the_trace_bound():
    env = gym.make(
        "KarelDemo-v0",
        task="four-corners",
        layout={"rows": [255, 255], "cols": [255, 255]},
        max_steps=10**6,
    )
    # Turning on the spot never puts the four markers down.
    with pytest.raises(ValueError, match="without ending") as error:
        tracesynth.collect_demos(env, lambda obs: 1, n=1)
    states = karel.MAX_TRACE_BYTES // karel.snapshot_bytes(karel.World(255, 255))
    assert f"episode 0 recorded {states} states" in str(error.value)


def test_a_robotball_demo_that_never_ends_stops_at_its_byte_bound():
    from tracesynth import robotball_demos

    env = gym.make("RobotBall-v0")
    obs, _ = env.reset(seed=0)
    rest = np.zeros(env.action_space.shape, np.float32)  # never reaches the goal
    step_bytes = obs.nbytes + rest.nbytes + 8
    env.close()
    with pytest.raises(ValueError, match="recorded 10 steps") as error:
        robotball_demos.collect_robotball_demos(
            1,
            None,
            lambda obs: rest,
            max_steps=1_000_000,
            max_demo_bytes=obs.nbytes + 10 * step_bytes,
        )
    assert "max_steps" in str(error.value)
