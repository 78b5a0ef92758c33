"""Sweeps on a real Ray cluster: a head and one more node, each of one worker process, on
loopback, started here and stopped at the end. Their rows are the local executor's (timings
aside) for every domain; a worker killed in the middle of a task costs no row and writes none
twice, and neither does a third node lost in the middle of one; a resumed run hands Ray only
the units its file lacks; no more tasks run at once than the executor's window allows; a unit
that fails is reported after every other row is written; a driver interrupted leaves a file
the next run finishes. Without Ray, ``executor="ray"`` says how to get it."""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import ray
import tracesynth
from sweeps import outcomes, strict_rows
from tracesynth._core import BenchUnit, ResultsWriter
from tracesynth.executors import RayExecutor, UnitsFailed

ROOT = Path(__file__).resolve().parent.parent

KAREL = ["d6-000", "d7-000", "d8-012", "d8-027"]
HEAVY = ["d8-012", "d8-027", "d8-010", "d8-045"]
CONFIGS = ["baseline", "probe", "hysynth"]


@pytest.fixture(scope="module")
def cluster():
    from ray._private import ray_constants
    from ray.cluster_utils import Cluster

    with pytest.MonkeyPatch.context() as patch:
        # Ray turns 127.0.0.1 in an address to connect to into the machine's outward address,
        # where a loopback cluster does not listen; this is its switch for "loopback only".
        patch.setattr(ray_constants, "ENABLE_RAY_CLUSTER", False)
        patch.delenv("RAY_ADDRESS", raising=False)
        loopback = {"num_cpus": 1, "node_ip_address": "127.0.0.1"}
        nodes = Cluster(
            initialize_head=True,
            head_node_args={**loopback, "include_dashboard": False},
            enable_token_auth=False,
        )
        try:
            nodes.add_node(**loopback)
            yield nodes
        finally:
            nodes.shutdown()


def karel(out, executor, problems=KAREL, **kwargs):
    kwargs = {"progress": False, "budget": 3000} | kwargs
    return tracesynth.bench(
        tracesynth.Dataset.standard(),
        CONFIGS,
        out,
        prior="stand-in",
        problems=problems,
        executor=executor,
        **kwargs,
    )


def units_of(rows):
    return [(r["problem"], r["config"]["name"]) for r in rows]


class Counting:
    """An executor that records the keys of the units it is handed, then hands them on."""

    def __init__(self, inner=None):
        self.inner = inner
        self.handed: list[list[str]] = []

    def __call__(self, units, writer):
        self.handed.append([u.key for u in units])
        if self.inner is not None:
            self.inner(units, writer)


class Connected:
    """A progress display that records the cluster the driver is connected to."""

    def __init__(self):
        self.addresses = set()

    def __call__(self, done, total, solved):
        if ray.is_initialized():
            self.addresses.add(ray.get_runtime_context().gcs_address)


def test_karel_rows_on_a_cluster_at_an_address_are_the_local_rows(cluster, tmp_path):
    local = karel(tmp_path / "local.jsonl", None)
    seen = Connected()
    on_ray = karel(tmp_path / "ray.jsonl", RayExecutor(cluster.address), progress=seen)
    assert len(local) == len(KAREL) * len(CONFIGS)
    assert outcomes(on_ray) == outcomes(local)
    assert seen.addresses == {cluster.address}
    assert not ray.is_initialized(), "a connection the executor made is closed after"


@pytest.mark.parametrize("domain", ["grid", "sygus"])
def test_grid_and_sygus_rows_on_ray_are_the_local_rows(cluster, domain, tmp_path):
    if domain == "grid":
        data, configs = tracesynth.GridDataset.standard(), CONFIGS
        kwargs = {"prior": "stand-in", "budget": 3000}
    else:
        data, configs = tracesynth.SygusSet.euphony(), ["baseline", "probe"]
        kwargs = {"budget": 2000}
    ids = [p.id for p in list(data)[:3]]

    def run(out, executor):
        return tracesynth.bench(
            data, configs, out, problems=ids, executor=executor, progress=False, **kwargs
        )

    local = run(tmp_path / "local.jsonl", None)
    assert len(local) == len(ids) * len(configs)
    assert outcomes(run(tmp_path / "ray.jsonl", RayExecutor(cluster.address))) == outcomes(local)


def running_tasks() -> list[tuple[int, int]]:
    """The Ray workers running a batch now (Ray titles such a process by its task), as (pid,
    parent pid): a worker's parent is its node's raylet."""
    tasks = []
    for entry in Path("/proc").iterdir():
        try:
            if entry.name.isdigit() and (entry / "cmdline").read_bytes().startswith(
                b"ray::_run_batch"
            ):
                parent = (entry / "stat").read_text().rsplit(")", 1)[1].split()[1]
                tasks.append((int(entry.name), int(parent)))
        except OSError:
            continue
    return tasks


class Watching:
    """Watches the running tasks from a thread while a run lasts: the most seen at once; with
    ``kill``, the first one seen is killed with SIGKILL; with ``lose=(cluster, node)``, the node
    is removed, every process of it killed with SIGKILL, as soon as a task runs on it. The pids
    of the tasks so ended are in ``killed``."""

    def __init__(self, kill=False, lose=None):
        self.kill, self.lose, self.most, self.killed = kill, lose, 0, []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch)

    def _watch(self):
        while not self._stop.is_set():
            tasks = running_tasks()
            self.most = max(self.most, len(tasks))
            if not self.killed:
                self._end(tasks)
            time.sleep(0.01)

    def _end(self, tasks):
        if self.kill and tasks:
            os.kill(tasks[0][0], signal.SIGKILL)
            self.killed.append(tasks[0][0])
        if self.lose is not None:
            cluster, node = self.lose
            raylet = node.all_processes["raylet"][0].process.pid
            on_node = [pid for pid, parent in tasks if parent == raylet]
            if on_node:
                cluster.remove_node(node, allow_graceful=False)
                self.killed.extend(on_node)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *_):
        self._stop.set()
        self._thread.join()


def test_a_worker_killed_mid_task_loses_no_row_and_writes_none_twice(cluster, tmp_path):
    local = karel(tmp_path / "local.jsonl", None, problems=HEAVY, budget=200000)
    out = tmp_path / "ray.jsonl"
    with Watching(kill=True) as watch:
        karel(out, RayExecutor(cluster.address, batch=2), problems=HEAVY, budget=200000)
    assert watch.killed, "no task was seen running, so none was killed"
    rows = strict_rows(out)
    assert len(rows) == len(set(units_of(rows))) == len(HEAVY) * len(CONFIGS)
    assert outcomes(rows) == outcomes(local)


def deep_baseline(out, executor):
    """Baseline on every ``d8`` problem of the standard set: 50 units of about 0.1 s each,
    enough work that every worker of a new Ray job is up (the second node's a second or two
    after the first's) long before the last unit is handed out."""
    deep = [p.id for p in tracesynth.Dataset.standard() if p.id.startswith("d8-")]
    return tracesynth.bench(
        tracesynth.Dataset.standard(),
        ["baseline"],
        out,
        problems=deep,
        budget=200000,
        executor=executor,
        progress=False,
    )


def test_a_node_lost_mid_task_loses_no_row_and_writes_none_twice(cluster, tmp_path):
    extra = cluster.add_node(num_cpus=1, node_ip_address="127.0.0.1")
    cluster.wait_for_nodes()
    out = tmp_path / "ray.jsonl"
    watch = Watching(lose=(cluster, extra))
    try:
        with watch:
            on_ray = deep_baseline(out, RayExecutor(cluster.address, batch=2))
    finally:
        if not watch.killed:
            cluster.remove_node(extra)
    assert watch.killed, "no task was seen running on the third node, so it was not lost"
    rows = strict_rows(out)
    assert len(rows) == len(set(units_of(rows))) == 50
    local = deep_baseline(tmp_path / "local.jsonl", None)
    assert outcomes(rows) == outcomes(on_ray) == outcomes(local)


@pytest.mark.parametrize("in_flight, most", [(1, 1), (None, 2)])
def test_no_more_tasks_run_at_once_than_the_window_allows(cluster, in_flight, most, tmp_path):
    executor = RayExecutor(cluster.address, batch=1, in_flight=in_flight)
    with Watching() as watch:
        deep_baseline(tmp_path / "ray.jsonl", executor)
    # Two worker processes: the default window fills both, a window of one only one.
    assert watch.most == most


def test_a_resumed_run_hands_ray_only_the_units_its_file_lacks(cluster, tmp_path):
    out = tmp_path / "ray.jsonl"
    first = Counting(RayExecutor(cluster.address, batch=3))
    half = karel(out, first, shard="1/2")
    assert 0 < len(first.handed[0]) < len(KAREL) * len(CONFIGS)
    rest = Counting(RayExecutor(cluster.address, batch=3))
    rows = karel(out, rest)
    assert len(rows) == len(KAREL) * len(CONFIGS)
    assert len(rest.handed[0]) == len(rows) - len(half)
    assert not set(rest.handed[0]) & set(first.handed[0])
    again = Counting(RayExecutor(cluster.address))
    assert outcomes(karel(out, again)) == outcomes(rows)
    assert again.handed == [[]]


def test_a_failing_unit_is_reported_after_every_other_row_is_written(cluster, tmp_path):
    held = []

    def keep(us, writer):
        held.extend(us)

    with pytest.raises(ValueError, match="not written"):
        karel(tmp_path / "kept.jsonl", keep)
    rebuild, (_, _, config, limits, prior) = held[0].__reduce__()
    broken = rebuild("not a problem", "broken", config, limits, prior)
    assert isinstance(broken, BenchUnit)
    with ResultsWriter(tmp_path / "ray.jsonl") as writer:
        with pytest.raises(
            UnitsFailed,
            match=r"1 units failed on Ray, .*\(first: BenchUnit\(.broken., .baseline.\): "
            r"TypeError: a unit.s problem",
        ):
            # In the first batch of 8, whose other units must still be written.
            RayExecutor(cluster.address)([*held[:5], broken, *held[5:]], writer)
        assert all(writer.holds(u.key) for u in held)
        assert not writer.holds(broken.key)


def test_an_interrupted_driver_leaves_a_file_the_next_run_finishes(cluster, tmp_path):
    out = tmp_path / "ray.jsonl"

    def interrupt(done, total, solved):
        if done >= 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        karel(out, RayExecutor(cluster.address), progress=interrupt)
    assert not ray.is_initialized()
    written = strict_rows(out)
    assert 3 <= len(written) < len(KAREL) * len(CONFIGS)
    rest = Counting(RayExecutor(cluster.address))
    rows = karel(out, rest)
    assert len(rest.handed[0]) == len(rows) - len(written)
    assert outcomes(rows) == outcomes(karel(tmp_path / "local.jsonl", None))


def test_without_an_address_a_local_cluster_runs_and_is_stopped(cluster, tmp_path):
    seen = Connected()
    rows = karel(tmp_path / "ray.jsonl", RayExecutor(num_cpus=1), progress=seen)
    assert outcomes(rows) == outcomes(karel(tmp_path / "local.jsonl", None))
    assert len(seen.addresses) == 1 and cluster.address not in seen.addresses
    assert not ray.is_initialized()


def test_without_ray_the_ray_executor_says_how_to_install_it(tmp_path):
    script = (
        "import sys; sys.modules['ray'] = None\n"
        "import tracesynth\n"
        "try:\n"
        "    tracesynth.bench(tracesynth.Dataset.standard(), ['baseline'], sys.argv[1],\n"
        "                     executor='ray', problems=['d6-000'])\n"
        "except ImportError as e:\n"
        "    print(e)\n"
    )
    out = tmp_path / "rows.jsonl"
    done = subprocess.run(
        [sys.executable, "-c", script, str(out)], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert "pip install 'tracesynth[ray]'" in done.stdout
    assert not out.exists() or not out.read_text()


def test_the_throughput_bench_writes_a_file_its_docs_table_renders_row_for_row(tmp_path):
    sys.path.insert(0, str(ROOT / "scripts"))
    import docs_tables

    out = tmp_path / "ray-throughput.json"
    words = [sys.executable, "scripts/bench_ray.py", "--quick", "--json", str(out)]
    done = subprocess.run(words, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    data = json.loads(out.read_text())
    assert data["machine"]["command"] == f"python scripts/bench_ray.py --quick --json {out}"
    assert len(data["machine"]["load_average_end"]) == 3
    kinds = [(r["executor"], r["workers"], r["batch"]) for r in data["rows"]]
    assert kinds == [("local", 1, None), ("ray", 1, 1), ("ray", 1, 8)]
    table = docs_tables.render(out)
    assert table.strip() in done.stdout
    for r in data["rows"]:
        assert f"| {data['units'] / r['seconds']:,.0f} |" in table
    assert f"the writer N/w = {100_000 / data['writer_rows_per_s']:.1f} s" in table
