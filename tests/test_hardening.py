"""Issue 15's reproducers that are fixed, each run where a crash cannot take the test run down
(a subprocess), with the error it must give instead."""

import json
import sys
from pathlib import Path

import pytest
from isolated import run_isolated
from tracesynth import karel


def test_a_long_flat_sequence_is_a_parse_error_not_a_stack_overflow():
    code = (
        "from tracesynth import karel\n"
        "for text in ['(' + '; '.join(['move'] * 50000) + ')',\n"
        "             'DEF run m( ' + ' '.join(['move'] * 50000) + ' m)']:\n"
        "    try:\n"
        "        karel.parse(text, grammar='karel' if text.startswith('DEF') else 'thesis')\n"
        "    except ValueError as e:\n"
        "        print(str(e)[:200])\n"
    )
    done = run_isolated(code)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.count("at most 1024 statements in a program") == 2, done.stdout


def test_the_longest_program_allowed_parses_and_runs():
    program = karel.parse("(" + "; ".join(["turnLeft"] * 1024) + ")")
    world = karel.World(3, 3)
    run = karel.run(program, world)
    assert len(run.trace) == 1025 and run.final.direction == world.direction


def test_a_parse_error_quotes_a_bounded_excerpt_of_a_huge_token():
    with pytest.raises(ValueError) as error:
        karel.parse("move" * 2_500_000)
    message = str(error.value)
    assert len(message) < 300 and "(10000000 characters)" in message, message[:300]


@pytest.mark.parametrize(
    "argv",
    [
        ["karel", "world", "--rows", "-1"],
        ["bench", "run", "--budget", "-1", "--out", "never.jsonl"],
        ["bench", "run", "--max-size", str(2**64), "--out", "never.jsonl"],
    ],
)
def test_bad_numbers_on_the_command_line_are_usage_errors(argv, capsys):
    from tracesynth.cli import main

    with pytest.raises(SystemExit) as done:
        main(argv)
    assert done.value.code == 2
    err = capsys.readouterr().err
    assert "is not between 0 and 2^63 - 1" in err and "Traceback" not in err


def test_a_samples_file_given_as_results_is_a_one_line_error(tmp_path, capsys):
    from tracesynth.cli import main

    samples = tmp_path / "samples.jsonl"
    samples.write_text('{"problem": "d6-000", "completions": ["move"]}\n')
    assert main(["bench", "report", str(samples), "--out", str(tmp_path / "report")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not a result row of tracesynth bench run" in err, err


def test_unknown_problem_ids_are_one_line_errors(tmp_path, capsys):
    from tracesynth.cli import main

    sample = ["prior", "sample", "--problems", "nope", "--out", str(tmp_path / "s.jsonl")]
    sample += ["--model", "m", "--base-url", "http://127.0.0.1:9", "--quiet"]
    for argv, wrong in [(["prior", "prompt", "d6-999"], "d6-999"), (sample, "nope")]:
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and f"no problem {wrong!r} in the dataset" in err, err


def test_a_lone_surrogate_in_an_answer_leaves_the_samples_file_readable(tmp_path, monkeypatch):
    sys.path.insert(0, str(Path(__file__).parent))
    from chat_server import ChatServer
    from tracesynth.cli import main

    monkeypatch.setenv("TRACESYNTH_TEST_KEY", "sk-test")
    samples = tmp_path / "samples.jsonl"
    with ChatServer(answer=lambda prompt, i: "\ud800 (move; putMarker)") as server:
        argv = ["prior", "sample", "--problems", "d6-000", "--out", str(samples), "-n", "2"]
        argv += ["--model", "m", "--base-url", server.url, "--quiet"]
        argv += ["--api-key-env", "TRACESYNTH_TEST_KEY"]
        assert main(argv) == 0
    (row,) = [json.loads(line) for line in samples.read_text().splitlines()]
    assert row["completions"] == ["\ufffd\ufffd\ufffd (move; putMarker)"] * 2
    assert main(["prior", "build", str(samples), "--out", str(tmp_path / "prior.json")]) == 0
