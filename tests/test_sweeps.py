"""Sweeps across processes, through the command line as a batch scheduler's jobs run it:
shards run apart and merged, a second writer refused, a killed writer resumed, merging and
reporting several files with duplicates and conflicts."""

import gzip
import json
import os
import re
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import tracesynth
from sweeps import (
    PROBLEMS,
    QUICK,
    SLOW,
    SLOW_ROWS,
    cli,
    finish,
    outcomes,
    start,
    strict_rows,
    unit,
)
from tracesynth.results import read_jsonl


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    """The quick sweep run whole, in this process: what its shards must add up to."""
    out = tmp_path_factory.mktemp("whole") / "whole.jsonl"
    standard = tracesynth.Dataset.named("standard")
    return tracesynth.bench(
        standard, ["baseline", "probe"], out, budget=3000, problems=PROBLEMS, progress=False
    )


def test_three_shards_run_as_separate_processes_merge_into_the_whole_run(tmp_path, whole):
    shards = [tmp_path / f"shard-{i}.jsonl" for i in (1, 2, 3)]
    jobs = [
        start("bench", "run", "--out", s, "--shard", f"{i}/3", *QUICK)
        for i, s in enumerate(shards, 1)
    ]
    for job in jobs:
        done = finish(job)
        assert done.returncode == 0, done.stderr
    units = [{unit(r) for r in strict_rows(s)} for s in shards]
    assert all(units), "each shard takes some of the 24 units"
    assert sum(map(len, units)) == len(set().union(*units)) == len(whole)
    merged = tmp_path / "merged.jsonl"
    done = cli("bench", "merge", *shards, "--out", merged)
    assert done.returncode == 0, done.stderr
    assert "duplicate" not in done.stderr
    assert f"{len(whole)} rows in {merged}" in done.stdout
    assert outcomes(strict_rows(merged)) == outcomes(whole)


def test_a_second_writer_is_refused_and_the_file_stays_whole(tmp_path):
    out = tmp_path / "results.jsonl"
    first, second = (start("bench", "run", "--out", out, *SLOW) for _ in range(2))
    done = [finish(first), finish(second)]
    codes = sorted(d.returncode for d in done)
    assert codes == [0, 2], [d.stderr for d in done]
    winner, loser = (first, second) if done[0].returncode == 0 else (second, first)
    refused = done[[first, second].index(loser)].stderr
    assert f"is being written by another run (process {winner.pid})" in refused
    assert "Traceback" not in refused
    rows = strict_rows(out)
    assert len(rows) == len({unit(r) for r in rows}) == SLOW_ROWS
    again = cli("bench", "run", "--out", out, *SLOW)
    assert again.returncode == 0, again.stderr
    assert outcomes(strict_rows(out)) == outcomes(rows)


def test_a_writer_killed_mid_run_leaves_a_file_that_resumes_without_a_duplicate(tmp_path):
    out = tmp_path / "results.jsonl"
    job = start("bench", "run", "--out", out, *SLOW)
    deadline = time.monotonic() + 120
    while not (out.exists() and len(out.read_bytes().splitlines()) >= 20):
        assert job.poll() is None, "the run ended before it could be killed"
        assert time.monotonic() < deadline, "the run wrote too few rows to kill it mid-run"
        time.sleep(0.05)
    os.kill(job.pid, signal.SIGKILL)
    job.wait(timeout=60)
    held = read_jsonl(out)
    assert 20 <= len(held) < SLOW_ROWS
    resumed = cli("bench", "run", "--out", out, *SLOW)
    assert resumed.returncode == 0, resumed.stderr
    rows = strict_rows(out)
    assert len(rows) == len({unit(r) for r in rows}) == SLOW_ROWS
    assert rows[: len(held)] == held, "the killed run's rows stay as they were"


def _two_files(tmp_path, whole):
    """``whole``'s rows as two overlapping files: the first 16, and the last 16."""
    a, b = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
    a.write_text("".join(json.dumps(r) + "\n" for r in whole[:16]))
    b.write_text("".join(json.dumps(r) + "\n" for r in whole[8:]))
    return a, b


def test_merge_drops_duplicates_with_a_warning_and_reads_gzip(tmp_path, whole):
    a, b = _two_files(tmp_path, whole)
    zipped = tmp_path / "b.jsonl.gz"
    zipped.write_bytes(gzip.compress(b.read_bytes()))
    out = tmp_path / "merged.jsonl"
    done = cli("bench", "merge", a, zipped, "--out", out)
    assert done.returncode == 0, done.stderr
    assert "tracesynth: warning: dropped 8 duplicate rows" in done.stderr
    assert outcomes(strict_rows(out)) == outcomes(whole)
    again = cli("bench", "merge", a, out, "--out", out)
    assert again.returncode == 0, again.stderr
    assert "dropped 16 duplicate rows" in again.stderr
    assert f"{len(whole)} rows in {out}, 0 of them written now" in again.stdout
    assert len(strict_rows(out)) == len(whole)


def test_merge_refuses_conflicting_rows_naming_the_unit_and_both_files(tmp_path, whole):
    a, b = _two_files(tmp_path, whole)
    rows = strict_rows(b)
    rows[3]["enumerated"] += 1
    b.write_text("".join(json.dumps(r) + "\n" for r in rows))
    out = tmp_path / "merged.jsonl"
    done = cli("bench", "merge", a, b, "--out", out)
    assert done.returncode == 2
    message = done.stderr
    assert message.startswith("tracesynth: error: conflicting rows for problem ")
    assert f'"{rows[3]["problem"]}"' in message and rows[3]["config"]["name"] in message
    assert f"{a}, line 12" in message and f"{b}, line 4" in message
    assert "disagree on enumerated" in message and "Traceback" not in message
    assert strict_rows(out) == [], "nothing is written when the inputs conflict"


def test_merge_refuses_a_gzipped_output(tmp_path, whole):
    a, _ = _two_files(tmp_path, whole)
    done = cli("bench", "merge", a, "--out", tmp_path / "merged.jsonl.gz")
    assert done.returncode == 2 and "plain JSONL" in done.stderr
    assert not (tmp_path / "merged.jsonl.gz").exists()


def test_report_counts_a_duplicated_unit_once(tmp_path, whole):
    once = tmp_path / "once.jsonl"
    once.write_text("".join(json.dumps(r) + "\n" for r in whole))
    twice = tmp_path / "twice.jsonl"
    twice.write_text(once.read_text() * 2)
    expected = cli("bench", "report", once, "--out", tmp_path / "once")
    assert expected.returncode == 0 and expected.stderr == ""
    done = cli("bench", "report", twice, "--out", tmp_path / "twice")
    assert done.returncode == 0, done.stderr
    assert f"dropped {len(whole)} duplicate rows" in done.stderr
    report = (tmp_path / "twice" / "report.md").read_text()
    assert report == (tmp_path / "once" / "report.md").read_text()
    assert f"{len(whole)} rows, 2 runs." in report
    for name in ("baseline", "probe"):
        solved = sum(r["solved"] for r in whole if r["config"]["name"] == name)
        assert f"| {name}, budget 3000 | {solved} |" in report


def test_report_over_several_files_reads_them_as_one(tmp_path, whole):
    a, b = _two_files(tmp_path, whole)
    once = tmp_path / "once.jsonl"
    once.write_text("".join(json.dumps(r) + "\n" for r in whole))
    cli("bench", "report", once, "--out", tmp_path / "once")
    done = cli("bench", "report", a, b, "--out", tmp_path / "both")
    assert done.returncode == 0 and "dropped 8 duplicate rows" in done.stderr
    both = (tmp_path / "both" / "report.md").read_text()
    assert both == (tmp_path / "once" / "report.md").read_text()


def test_report_refuses_conflicting_rows(tmp_path, whole):
    rows = [dict(r) for r in whole]
    rows.append(dict(rows[0], solved=not rows[0]["solved"]))
    path = tmp_path / "conflict.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    done = cli("bench", "report", path, "--out", tmp_path / "report")
    assert done.returncode == 2
    assert "conflicting rows for problem" in done.stderr and "disagree on " in done.stderr
    assert f"{path}, line 1 and {path}, line {len(rows)}" in done.stderr
    assert not (tmp_path / "report" / "report.md").exists()


def test_problems_with_an_unknown_id_is_an_error_naming_it(tmp_path):
    out = tmp_path / "results.jsonl"
    done = cli("bench", "run", "--out", out, "--problems", "d6-000", "d6-999", "--quiet")
    assert done.returncode == 2
    assert done.stderr.startswith("tracesynth: error: ") and '"d6-999"' in done.stderr
    assert not out.exists() or strict_rows(out) == []


def test_sygus_problems_are_named_bare_or_by_semantics(tmp_path):
    args = ["--dataset", "sygus", "--configs", "baseline", "--budget", "500", "--quiet"]
    bare, named = tmp_path / "bare.jsonl", tmp_path / "named.jsonl"
    done = cli("bench", "run", "--out", bare, *args, "--problems", "exceljet1")
    assert done.returncode == 0, done.stderr
    cli("bench", "run", "--out", named, *args, "--problems", "smtlib/exceljet1")
    assert [r["problem"] for r in strict_rows(bare)] == ["smtlib/exceljet1"]
    assert outcomes(strict_rows(bare)) == outcomes(strict_rows(named))


@pytest.mark.parametrize(
    "flags, message",
    [
        (["--address", "auto"], "--address is Ray's: give --executor ray too"),
        (["--batch", "4"], "--batch is Ray's: give --executor ray too"),
        (["--shard", "0/3"], "a shard is I/N with 1 <= I <= N, got 0/3"),
        (["--shard", "two"], 'a shard is I/N such as 2/3, got "two"'),
    ],
)
def test_bad_slicing_and_executor_flags_are_clear_errors(tmp_path, flags, message):
    done = cli("bench", "run", "--out", tmp_path / "r.jsonl", *QUICK, *flags)
    assert done.returncode == 2
    assert done.stderr.strip() == f"tracesynth: error: {message}"


def test_batch_must_be_positive(tmp_path):
    done = cli("bench", "run", "--out", tmp_path / "r.jsonl", "--executor", "ray", "--batch", "0")
    assert done.returncode == 2 and "0 is not at least 1" in done.stderr


def test_executor_ray_without_ray_says_how_to_install_it(tmp_path):
    hide_ray = "import sys; sys.modules['ray'] = None; from tracesynth.cli import main; "
    args = ["bench", "run", "--out", str(tmp_path / "r.jsonl"), *QUICK, "--executor", "ray"]
    done = subprocess.run(
        [sys.executable, "-c", hide_ray + f"sys.exit(main({args!r}))"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2
    assert (
        done.stderr.strip()
        == "tracesynth: error: executor 'ray' needs Ray: pip install 'tracesynth[ray]'"
    )


def test_executor_ray_gives_the_local_rows(tmp_path, whole):
    out = tmp_path / "ray.jsonl"
    done = cli("bench", "run", "--out", out, *QUICK, "--executor", "ray", "--batch", "5")
    assert done.returncode == 0, done.stderr
    assert outcomes(strict_rows(out)) == outcomes(whole)


def test_the_console_examples_of_the_sweeps_page_print_what_they_show(tmp_path):
    page = (Path(__file__).resolve().parent.parent / "docs" / "sweeps.md").read_text()
    blocks = re.findall(r"```console\n(.*?)```", page, flags=re.S)
    assert len(blocks) >= 2
    for block in blocks:
        for command, shown in _commands(block):
            done = cli(*shlex.split(command)[1:], cwd=tmp_path)
            assert done.returncode == 0, (command, done.stderr)
            # What the command line says as itself goes to stderr, the rest to stdout.
            errors = [line for line in shown if line.startswith("tracesynth: ")]
            assert done.stderr.splitlines() == errors, command
            assert done.stdout.splitlines() == [s for s in shown if s not in errors], command


def _commands(block: str) -> list[tuple[str, list[str]]]:
    """A console block's commands (``$ tracesynth ...``), each with the lines it shows."""
    commands: list[tuple[str, list[str]]] = []
    for line in block.splitlines():
        if line.startswith("$ "):
            assert line.startswith("$ tracesynth "), line
            commands.append((line[2:], []))
        else:
            commands[-1][1].append(line)
    return commands
