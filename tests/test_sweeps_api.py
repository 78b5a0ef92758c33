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
from hypothesis import given, settings
from hypothesis import strategies as st
from sweeps import outcome, outcomes, unit
from tracesynth._core import ResultsWriter, merge_rows
from tracesynth.merge import DuplicateRows, merge_files

KAREL = ["d6-000", "d6-001", "d7-000", "d8-000"]
STANDARD = tracesynth.Dataset.named("standard")
OPEN_WRITER = "from tracesynth._core import ResultsWriter; ResultsWriter"


def collect(units, writer):
    """A user's executor: runs every unit here, in order, and keeps the units it ran."""
    collect.units = list(units)
    for u in units:
        writer.append(u.run())


def _sets():
    """Each domain's dataset, the problems and configurations of a small sweep over it."""
    return {
        "karel": (STANDARD, KAREL, ["baseline", "hysynth"]),
        "grid": (tracesynth.GridDataset.standard(), None, ["baseline"]),
        "sygus": (tracesynth.SygusSet.euphony(), ["exceljet1", "11604909"], ["baseline"]),
    }


def sweep(names, out, data=STANDARD, problems=KAREL, **kwargs):
    """A small sweep at budget 2000: of ``problems`` (the grid's first three), quiet unless
    ``progress`` is given, on the stand-in prior when a HYSYNTH row needs one."""
    if isinstance(data, tracesynth.GridDataset):
        problems = [data[i].id for i in range(3)]
    if any(str(n).startswith("hysynth") for n in names):
        kwargs["prior"] = "stand-in"  # so that units carry a prior's counts
    kwargs.setdefault("progress", False)
    return tracesynth.bench(data, names, out, budget=2000, problems=problems, **kwargs)


def _run(unit_bytes: bytes) -> dict:
    """A pickled unit's row, run in another process."""
    return pickle.loads(unit_bytes).run()


@pytest.mark.parametrize("domain", ["karel", "grid", "sygus"])
def test_units_pickle_and_give_their_row_in_another_process(tmp_path, domain):
    data, problems, names = _sets()[domain]
    rows = sweep(names, data=data, problems=problems, out=tmp_path / "r.jsonl", executor=collect)
    units = collect.units
    assert len(units) == len(rows) > 0
    again = [pickle.loads(pickle.dumps(u)) for u in units]
    assert [(u.key, u.problem_id, u.config_name) for u in again] == [
        (u.key, u.problem_id, u.config_name) for u in units
    ]
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        there = pool.map(_run, [pickle.dumps(u) for u in units])
    assert outcomes(there) == outcomes(rows)
    local = sweep(names, data=data, problems=problems, out=tmp_path / "local.jsonl")  # rayon, here
    assert outcomes(local) == outcomes(rows)


@pytest.mark.parametrize("domain", ["karel", "grid", "sygus"])
def test_a_dataset_that_travelled_gives_the_same_rows(tmp_path, domain):
    data, problems, names = _sets()[domain]
    copy = pickle.loads(pickle.dumps(data))
    assert copy == data
    rows = sweep(names, data=data, problems=problems, out=tmp_path / "a.jsonl")
    again = sweep(names, data=copy, problems=problems, out=tmp_path / "b.jsonl")
    assert outcomes(again) == outcomes(rows)


def test_configurations_results_and_priors_travel(tmp_path):
    rows = sweep(["probe+traces+depth"], tmp_path / "a.jsonl")
    config = pickle.loads(pickle.dumps(rows[0]["config"]))
    assert outcomes(sweep([config], tmp_path / "b.jsonl")) == outcomes(rows)
    result = tracesynth.synthesize(STANDARD[0], budget=2000)
    prior = tracesynth.count_answers(["(move; putMarker)", "turnLeft"])
    for value in (result, prior, STANDARD[0], tracesynth.GridDataset.standard()[0]):
        assert pickle.loads(pickle.dumps(value)) == value


def test_progress_is_monotone_from_the_held_rows_to_the_total(tmp_path):
    out = tmp_path / "r.jsonl"
    names = ["baseline", "probe"]
    held = sweep(names, out, problems=KAREL[:2])
    calls = []
    # The whole set, 300 units on every core: workers finish together, and their reports must
    # still arrive in order.
    every = [STANDARD[i].id for i in range(len(STANDARD))]
    rows = sweep(names, out, problems=every, progress=lambda *a: calls.append(a))
    total = len(rows)
    assert calls[0] == (len(held), total, sum(r["solved"] for r in held))
    assert calls[-1] == (total, total, sum(r["solved"] for r in rows))
    assert [c[0] for c in calls] == list(range(len(held), total + 1))
    assert all(c[1] == total for c in calls)
    assert all(a[2] <= b[2] for a, b in zip(calls, calls[1:], strict=False))


def test_progress_through_a_user_executor(tmp_path):
    calls = []
    rows = sweep(
        ["baseline"], tmp_path / "r.jsonl", executor=collect, progress=lambda *a: calls.append(a)
    )
    solved = [0] + [sum(r["solved"] for r in rows[: i + 1]) for i in range(len(rows))]
    assert calls == [(i, len(rows), solved[i]) for i in range(len(rows) + 1)]


def test_progress_off_writes_nothing_and_the_default_bar_goes_to_stderr(tmp_path, capfd):
    sweep(["baseline"], tmp_path / "a.jsonl", progress=False)
    assert capfd.readouterr() == ("", "")
    sweep(["baseline"], tmp_path / "b.jsonl", progress=True)
    out, err = capfd.readouterr()
    assert out == "" and f"{len(KAREL)}/{len(KAREL)}" in err and "solved=" in err


@pytest.mark.parametrize("bad", ["yes", 3, [1]])
def test_a_bad_progress_value_is_a_type_error(tmp_path, bad):
    with pytest.raises(TypeError, match="progress must be True, False or a callable"):
        sweep(["baseline"], tmp_path / "r.jsonl", progress=bad)


def test_the_writer_skips_a_held_unit_and_refuses_rows_when_closed(tmp_path):
    rows = sweep(["baseline"], tmp_path / "a.jsonl")
    out = tmp_path / "w.jsonl"
    with ResultsWriter(out) as writer:
        assert writer.append(rows[0]) is True
        assert writer.append(dict(rows[0], seconds=9.0)) is False
        assert [outcome(r) for r in writer.rows()] == [outcome(rows[0])]
        sweep(["baseline"], tmp_path / "b.jsonl", problems=[rows[0]["problem"]], executor=collect)
        key = collect.units[0].key
        assert writer.holds(key) and not writer.holds(key + "x")
        with pytest.raises(ValueError, match="not a result row"):
            writer.append({"problem": "d6-000"})
    with pytest.raises(ValueError, match="the results writer is closed"):
        writer.append(rows[1])
    assert [json.loads(line) for line in out.read_text().splitlines()] == [rows[0]]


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


def test_merging_files_keeps_the_rows_merge_rows_keeps_and_writes_each_unit_once(tmp_path):
    rows = sweep(["baseline", "probe"], tmp_path / "a.jsonl")
    (tmp_path / "b.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows[2:]))
    files = [tmp_path / "a.jsonl", tmp_path / "b.jsonl"]
    read = [json.loads(line) for f in files for line in f.read_text().splitlines()]
    from_rows = merge_rows(read)
    assert from_rows[1] == len(rows) - 2
    assert from_rows[0] == read[: len(rows)], "the dicts given come back as they were"
    with pytest.warns(DuplicateRows, match=f"dropped {len(rows) - 2} duplicate rows"):
        held, written = merge_files(files, tmp_path / "merged.jsonl")
    assert held == written == len(rows)
    merged = [json.loads(line) for line in (tmp_path / "merged.jsonl").read_text().splitlines()]
    assert outcomes(merged) == outcomes(from_rows[0]) == outcomes(rows)


def test_merge_rows_names_where_conflicting_rows_came_from(tmp_path):
    rows = sweep(["baseline"], tmp_path / "r.jsonl", problems=KAREL[:1])
    other = dict(rows[0], program="move")
    with pytest.raises(ValueError, match=r"here and there disagree on program"):
        merge_rows([rows[0], other], ["here", "there"])
    with pytest.raises(ValueError, match=r"row 1 and row 2 disagree on program"):
        merge_rows([rows[0], other])
    with pytest.raises(ValueError, match="sources has 1 names but there are 2 rows"):
        merge_rows([rows[0], other], ["here"])
    with pytest.raises(ValueError, match="there: not a result row"):
        merge_rows([rows[0], {"problem": "x"}], ["here", "there"])


@pytest.fixture(scope="module")
def real_rows(tmp_path_factory):
    """Real rows of two configurations on the standard set's first problems."""
    out = tmp_path_factory.mktemp("rows") / "r.jsonl"
    return sweep(["baseline", "probe"], out, problems=KAREL)


def reference_merge(rows: list[dict]) -> tuple[list[dict], int] | str:
    """The merging rule written again from its statement, in Python: each unit's first row,
    later rows of the unit equal to it but for ``seconds`` counted as duplicates, any other
    later row of the unit a conflict (returned as the problem it names)."""
    first: dict[tuple, dict] = {}
    duplicates = 0
    for row in rows:
        kept = first.setdefault(unit(row), row)
        if kept is row:
            continue
        if outcome(kept) != outcome(row):
            return row["problem"]
        duplicates += 1
    return list(first.values()), duplicates


@settings(max_examples=200, deadline=None)
@given(data=st.data())
def test_merge_rows_agrees_with_the_rule_written_again(real_rows, data):
    picks = data.draw(st.lists(st.integers(0, len(real_rows) - 1), max_size=24))
    rows = []
    for i in picks:
        row = dict(real_rows[i], seconds=data.draw(st.floats(0, 10)))
        if data.draw(st.integers(0, 9)) == 0:  # now and then, a row from other code
            row["enumerated"] += 1
        rows.append(row)
    expected = reference_merge(rows)
    if isinstance(expected, str):
        with pytest.raises(ValueError, match=f'conflicting rows for problem "{expected}"'):
            merge_rows(rows)
    else:
        assert merge_rows(rows) == expected
