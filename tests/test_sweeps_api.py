"""Sweeps from Python: what travels to workers pickles and gives the same rows there, the
progress a run reports, the results writer an executor writes through, and merging rows."""

import json
import multiprocessing
import os
import pickle
import subprocess
import sys

import pytest
import tracesynth
from sweeps import outcome, outcomes
from tracesynth._core import ResultsWriter, merge_results, merge_rows

KAREL = ["d6-000", "d6-001", "d7-000", "d8-000"]
OPEN_WRITER = "from tracesynth._core import ResultsWriter; ResultsWriter"


def collect(units, writer):
    """A user's executor: runs every unit here, in order, and keeps the units it ran."""
    collect.units = list(units)
    for u in units:
        writer.append(u.run())


def _sets():
    """Each domain's dataset, the problems and configurations of a small sweep over it."""
    return {
        "karel": (tracesynth.Dataset.named("standard"), KAREL, ["baseline", "hysynth"]),
        "grid": (tracesynth.GridDataset.standard(), None, ["baseline"]),
        "sygus": (tracesynth.SygusSet.euphony(), ["exceljet1", "11604909"], ["baseline"]),
    }


def _bench(data, problems, names, out, **kwargs):
    if isinstance(data, tracesynth.GridDataset):
        problems = [data[i].id for i in range(3)]
    if any(n.startswith("hysynth") for n in names):
        kwargs["prior"] = "stand-in"  # so that units carry a prior's counts
    return tracesynth.bench(
        data, names, out, budget=2000, problems=problems, progress=False, **kwargs
    )


def _run(unit_bytes: bytes) -> dict:
    """A pickled unit's row, run in another process."""
    return pickle.loads(unit_bytes).run()


@pytest.mark.parametrize("domain", ["karel", "grid", "sygus"])
def test_units_pickle_and_give_their_row_in_another_process(tmp_path, domain):
    data, problems, names = _sets()[domain]
    rows = _bench(data, problems, names, tmp_path / "r.jsonl", executor=collect)
    units = collect.units
    assert len(units) == len(rows) > 0
    again = [pickle.loads(pickle.dumps(u)) for u in units]
    assert [(u.key, u.problem_id, u.config_name) for u in again] == [
        (u.key, u.problem_id, u.config_name) for u in units
    ]
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        there = pool.map(_run, [pickle.dumps(u) for u in units])
    assert outcomes(there) == outcomes(rows)
    local = _bench(data, problems, names, tmp_path / "local.jsonl")  # rayon, here
    assert outcomes(local) == outcomes(rows)


@pytest.mark.parametrize("domain", ["karel", "grid", "sygus"])
def test_a_dataset_that_travelled_gives_the_same_rows(tmp_path, domain):
    data, problems, names = _sets()[domain]
    copy = pickle.loads(pickle.dumps(data))
    assert copy == data
    rows = _bench(data, problems, names, tmp_path / "a.jsonl")
    assert outcomes(_bench(copy, problems, names, tmp_path / "b.jsonl")) == outcomes(rows)


def test_configurations_results_and_priors_travel(tmp_path):
    data = tracesynth.Dataset.named("standard")
    rows = tracesynth.bench(
        data,
        ["probe+traces+depth"],
        tmp_path / "a.jsonl",
        budget=2000,
        problems=KAREL,
        progress=False,
    )
    config = pickle.loads(pickle.dumps(rows[0]["config"]))
    by_dict = tracesynth.bench(
        data, [config], tmp_path / "b.jsonl", budget=2000, problems=KAREL, progress=False
    )
    assert outcomes(by_dict) == outcomes(rows)
    result = tracesynth.synthesize(data[0], budget=2000)
    prior = tracesynth.count_answers(["(move; putMarker)", "turnLeft"])
    for value in (result, prior, data[0], tracesynth.GridDataset.standard()[0]):
        assert pickle.loads(pickle.dumps(value)) == value


def test_progress_is_monotone_from_the_held_rows_to_the_total(tmp_path):
    data = tracesynth.Dataset.named("standard")
    out = tmp_path / "r.jsonl"
    names = ["baseline", "probe"]
    held = tracesynth.bench(data, names, out, budget=2000, problems=KAREL[:2], progress=False)
    calls = []
    rows = tracesynth.bench(
        data, names, out, budget=2000, problems=KAREL, progress=lambda *a: calls.append(a)
    )
    total = len(rows)
    assert calls[0] == (len(held), total, sum(r["solved"] for r in held))
    assert calls[-1] == (total, total, sum(r["solved"] for r in rows))
    assert [c[0] for c in calls] == list(range(len(held), total + 1))
    assert all(c[1] == total for c in calls)
    assert all(a[2] <= b[2] for a, b in zip(calls, calls[1:], strict=False))


def test_progress_through_a_user_executor(tmp_path):
    data = tracesynth.Dataset.named("standard")
    calls = []
    rows = tracesynth.bench(
        data,
        ["baseline"],
        tmp_path / "r.jsonl",
        budget=2000,
        problems=KAREL,
        executor=collect,
        progress=lambda *a: calls.append(a),
    )
    solved = [0] + [sum(r["solved"] for r in rows[: i + 1]) for i in range(len(rows))]
    assert calls == [(i, len(rows), solved[i]) for i in range(len(rows) + 1)]


def test_progress_off_writes_nothing_and_the_default_bar_goes_to_stderr(tmp_path, capfd):
    data = tracesynth.Dataset.named("standard")
    tracesynth.bench(
        data, ["baseline"], tmp_path / "a.jsonl", budget=2000, problems=KAREL, progress=False
    )
    assert capfd.readouterr() == ("", "")
    tracesynth.bench(
        data, ["baseline"], tmp_path / "b.jsonl", budget=2000, problems=KAREL, progress=True
    )
    out, err = capfd.readouterr()
    assert out == "" and f"{len(KAREL)}/{len(KAREL)}" in err and "solved=" in err


@pytest.mark.parametrize("bad", ["yes", 3, [1]])
def test_a_bad_progress_value_is_a_type_error(tmp_path, bad):
    with pytest.raises(TypeError, match="progress must be True, False or a callable"):
        tracesynth.bench(
            tracesynth.Dataset.named("standard"),
            ["baseline"],
            tmp_path / "r.jsonl",
            budget=2000,
            problems=KAREL,
            progress=bad,
        )


def test_the_writer_skips_a_held_unit_and_refuses_rows_when_closed(tmp_path):
    data = tracesynth.Dataset.named("standard")
    rows = tracesynth.bench(
        data, ["baseline"], tmp_path / "a.jsonl", budget=2000, problems=KAREL, progress=False
    )
    out = tmp_path / "w.jsonl"
    with ResultsWriter(out) as writer:
        assert writer.append(rows[0]) is True
        assert writer.append(dict(rows[0], seconds=9.0)) is False
        assert [outcome(r) for r in writer.rows()] == [outcome(rows[0])]
        key = collect_key(data, rows[0], tmp_path / "scratch.jsonl")
        assert writer.holds(key) and not writer.holds(key + "x")
        with pytest.raises(ValueError, match="not a result row"):
            writer.append({"problem": "d6-000"})
    with pytest.raises(ValueError, match="the results writer is closed"):
        writer.append(rows[1])
    assert [json.loads(line) for line in out.read_text().splitlines()] == [rows[0]]


def collect_key(data, row, scratch):
    """The key of the unit of ``row``, as the units bench hands an executor name it."""
    config, budget = row["config"]["name"], row["limits"]["budget"]
    tracesynth.bench(
        data,
        [config],
        scratch,
        budget=budget,
        problems=[row["problem"]],
        executor=collect,
        progress=False,
    )
    return collect.units[0].key


def test_a_second_writer_is_told_which_process_holds_the_file(tmp_path):
    out = tmp_path / "r.jsonl"
    with ResultsWriter(out):
        other = subprocess.run(
            [sys.executable, "-c", f"{OPEN_WRITER}({str(out)!r})"],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert other.returncode == 1
        assert f"is being written by another run (process {os.getpid()})" in other.stderr
        assert "ValueError" in other.stderr
    ResultsWriter(out).close()  # the lock went with the first writer


def test_merge_rows_is_merge_results_on_rows_read_by_python(tmp_path):
    data = tracesynth.Dataset.named("standard")
    rows = tracesynth.bench(
        data,
        ["baseline", "probe"],
        tmp_path / "a.jsonl",
        budget=2000,
        problems=KAREL,
        progress=False,
    )
    (tmp_path / "b.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows[2:]))
    files = [tmp_path / "a.jsonl", tmp_path / "b.jsonl"]
    from_files = merge_results(files)
    read = [json.loads(line) for f in files for line in f.read_text().splitlines()]
    from_rows = merge_rows(read)
    assert from_rows[1] == from_files[1] == len(rows) - 2
    assert outcomes(from_rows[0]) == outcomes(from_files[0]) == outcomes(rows)
    assert from_rows[0] == read[: len(rows)], "the dicts given come back as they were"


def test_merge_rows_names_where_conflicting_rows_came_from(tmp_path):
    data = tracesynth.Dataset.named("standard")
    rows = tracesynth.bench(
        data, ["baseline"], tmp_path / "r.jsonl", budget=2000, problems=KAREL[:1], progress=False
    )
    other = dict(rows[0], program="move")
    with pytest.raises(ValueError, match=r"here and there disagree on program"):
        merge_rows([rows[0], other], ["here", "there"])
    with pytest.raises(ValueError, match=r"row 1 and row 2 disagree on program"):
        merge_rows([rows[0], other])
    with pytest.raises(ValueError, match="sources has 1 names but there are 2 rows"):
        merge_rows([rows[0], other], ["here"])
    with pytest.raises(ValueError, match="there: not a result row"):
        merge_rows([rows[0], {"problem": "x"}], ["here", "there"])
