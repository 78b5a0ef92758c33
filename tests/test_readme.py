"""The README's promises: its set-up commands, and every Python example in it runs."""

import json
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


def test_the_results_tables_are_the_report_of_the_committed_results():
    from tracesynth.report import README_BEGIN, README_END, read_rows, readme_section

    section = README.split(README_BEGIN, 1)[1].split(README_END, 1)[0]
    rows = read_rows(ROOT / "results" / "thesis-ablation.jsonl.gz")
    assert section.strip() == readme_section(rows).strip()
    # The results are the thesis' problems, every prior-free row under 5 tie orders.
    assert {r["problem"][:2] for r in rows} == {"t6", "t7", "t8"}
    beam = [r for r in rows if r["config"]["beam"] and r["prior"] is None]
    assert {r["config"]["beam"]["tie_seed"] for r in beam} == {0, 1, 2, 3, 4}


SEARCH_SETS = ["thesis", "standard", "karel-package-shallow", "karel-package-deep"]


@pytest.mark.parametrize("name", SEARCH_SETS)
def test_the_search_tables_are_the_report_of_the_committed_results(name):
    from tracesynth.report import markers, read_rows, readme_section, run_label

    begin, end = markers(f"search-{name}")
    section = README.split(begin, 1)[1].split(end, 1)[0]
    rows = read_rows(ROOT / "results" / f"search-{name}.jsonl.gz")
    assert section.strip() == readme_section(rows, f"search-{name}").strip()
    # Six runs on the same problems with the same limits: exact and beam, with and without
    # signatures.
    runs = {run_label(r) for r in rows}
    assert len(runs) == 6, runs
    assert len({r["problem"] for r in rows}) * 6 == len(rows)
    assert len({json.dumps(r["limits"], sort_keys=True) for r in rows}) == 1


def test_the_signature_search_meets_the_issue_s_marks_on_the_committed_results():
    from tracesynth.report import read_rows

    def signatures(name):
        rows = read_rows(ROOT / "results" / f"search-{name}.jsonl.gz")
        return [r for r in rows if r["config"]["name"] == "signatures"]

    thesis = signatures("thesis")
    assert sum(r["solved"] for r in thesis) >= 145
    assert sum(r["enumerated"] for r in thesis) / len(thesis) <= 3000
    shallow, deep = signatures("karel-package-shallow"), signatures("karel-package-deep")
    assert sum(r["solved"] for r in shallow) >= 0.98 * len(shallow)
    assert sum(r["solved"] for r in deep) >= 0.90 * len(deep)
    assert all(r["enumerated"] <= 1_000_000 and r["seconds"] <= 2.05 for r in shallow + deep)
