"""The tracesynth console script, run as a user runs it."""

import json
import shutil
import subprocess
import sys

import pytest
from tracesynth import karel

COMMANDS = [[], ["karel"], ["karel", "run"], ["karel", "parse"], ["karel", "world"]]


def tracesynth(*args, stdin=None):
    exe = shutil.which("tracesynth")
    command = [exe] if exe else [sys.executable, "-m", "tracesynth.cli"]
    return subprocess.run(
        command + list(args), capture_output=True, text=True, input=stdin, timeout=60
    )


@pytest.mark.parametrize("command", COMMANDS)
def test_every_subcommand_has_help(command):
    result = tracesynth(*command, "--help")
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("usage: tracesynth")


def test_console_script_is_installed():
    assert shutil.which("tracesynth"), "pip install . must put `tracesynth` on PATH"


def test_default_run_prints_the_trace_of_the_embedded_example():
    result = tracesynth("karel", "run")
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert "-- initial state --" in out
    assert "outcome: finished" in out
    states = out.count("-- state ")
    program = karel.parse("WHILE(frontIsClear, (move; IF(markersPresent, pickMarker)))")
    from tracesynth.cli import DEFAULT_WORLD

    expected = karel.run(program, karel.World.from_ascii(DEFAULT_WORLD))
    assert states == len(expected.trace) - 1
    assert out.rstrip().endswith(f"{len(expected.trace)} trace states")


def test_run_reads_program_and_world_from_files(tmp_path):
    (tmp_path / "p.txt").write_text("DEF run m( putMarker move m)")
    (tmp_path / "w.txt").write_text("####\n#>.#\n####\n")
    result = tracesynth(
        "karel",
        "run",
        "--program",
        f"@{tmp_path / 'p.txt'}",
        "--grammar",
        "karel",
        "--semantics",
        "karel",
        "--world",
        f"@{tmp_path / 'w.txt'}",
        "--json",
    )
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout)
    assert out["program"] == "(putMarker; move)"
    assert [state["hero"] for state in out["trace"]] == [[0, 0], [0, 0], [0, 1]]


def test_parse_converts_between_syntaxes():
    result = tracesynth("karel", "parse", "REPEAT(R=2, (move; turnLeft))", "--to", "tokens")
    assert result.stdout.strip() == "DEF run m( REPEAT R=2 r( move turnLeft r) m)"
    back = tracesynth("karel", "parse", "-", stdin=result.stdout)
    assert back.stdout.strip() == "REPEAT(R=2, (move; turnLeft))"


def test_bad_input_is_a_clear_error_not_a_traceback():
    result = tracesynth("karel", "parse", "WHILE(frontIsClear move)")
    assert result.returncode == 2
    assert result.stderr.strip() == (
        "tracesynth: error: line 1, column 20: expected ',', found \"move\""
    )
    assert "Traceback" not in result.stderr


def test_world_prints_a_seeded_random_world():
    a = tracesynth("karel", "world", "--seed", "5").stdout
    assert a == tracesynth("karel", "world", "--seed", "5").stdout
    assert karel.World.from_ascii(a) == karel.World.random(6, 6, seed=5)
