"""The README's promises: its set-up commands, and every Python example in it runs."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

README = (ROOT / "README.md").read_text()


def blocks(language):
    return re.findall(rf"```{language}\n(.*?)```", README, flags=re.S)


def test_first_two_commands_are_install_and_run_then_the_test_suite():
    first = blocks("sh")[0].strip().splitlines()
    assert first == ["pip install . && tracesynth demo", "bash scripts/test.sh"]
    ci = (ROOT / ".ci" / "run").read_text()
    assert "bash scripts/test.sh" in ci


@pytest.mark.parametrize("index", range(len(blocks("python"))))
def test_python_example_runs(index):
    code = blocks("python")[index]
    exec(compile(code, f"README.md python block {index}", "exec"), {})


def test_there_are_python_examples():
    assert blocks("python"), "the README must show the Python API"
