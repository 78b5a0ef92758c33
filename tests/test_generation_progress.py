"""A generator's progress: every domain's ``generate(progress=...)`` reports the problems found
and the attempts made, counting up to the whole set, without changing the set; ``True`` is a
tqdm bar on standard error, a bad value a ``TypeError``, a display that raises an error raised
when the set is drawn; the PyPI ``karel`` sets report the same way."""

from __future__ import annotations

import pytest
import tracesynth
from tracesynth import karel_package_set

DOMAINS = [tracesynth.Dataset, tracesynth.GridDataset]
PARAMS = {"depths": [7], "per_depth": 3, "seed": 4}


def assert_counts_up(reports: list[tuple[int, int, int]], total: int) -> None:
    """Found and attempts never fall, found never passes the attempts, and the last report
    has every problem found."""
    found = [f for f, _, _ in reports]
    attempts = [a for _, _, a in reports]
    assert found == sorted(found) and attempts == sorted(attempts), reports
    assert all(t == total and f <= a for f, t, a in reports), reports
    assert reports[-1][:2] == (total, total), reports


@pytest.mark.parametrize("kind", DOMAINS, ids=lambda k: k.__name__)
def test_generation_reports_its_progress_and_draws_the_same_set(kind):
    reports = []
    watched = kind.generate(**PARAMS, progress=lambda *counts: reports.append(counts))
    assert watched == kind.generate(**PARAMS)
    assert_counts_up(reports, 3)


@pytest.mark.parametrize("kind", DOMAINS, ids=lambda k: k.__name__)
def test_the_default_bar_shows_problems_and_attempts_on_stderr(kind, capfd):
    kind.generate(**PARAMS, progress=True)
    err = capfd.readouterr().err
    assert "generate" in err and "3/3" in err and "attempts=" in err, err
    kind.generate(**PARAMS)
    assert capfd.readouterr().err == "", "no bar unless asked"


def test_a_bad_progress_value_is_a_type_error():
    with pytest.raises(TypeError, match=r"callable taking \(found, total, attempts\)"):
        tracesynth.GridDataset.generate(**PARAMS, progress="yes")


def test_a_display_that_raises_is_raised_when_the_set_is_drawn():
    def broken(*counts):
        raise RuntimeError(f"display broke at {counts}")

    with pytest.raises(RuntimeError, match="display broke at"):
        tracesynth.Dataset.generate(**PARAMS, progress=broken)


def test_the_karel_package_sets_report_the_same_way(capfd):
    reports = []
    first = karel_package_set.generate(
        "shallow", 3, 9, progress=lambda *counts: reports.append(counts)
    )
    assert first == karel_package_set.generate("shallow", 3, 9)
    assert_counts_up(reports, 3)
    karel_package_set.generate("shallow", 3, 9, progress=True)
    assert "karel-package shallow" in capfd.readouterr().err
