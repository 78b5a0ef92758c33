"""The progress display of a bench run, local or on Ray: rows done of all, solved so far,
rate and time left, as a tqdm bar (a notebook widget under Jupyter, text on a terminal).

A run calls its display as ``display(done, total, solved)`` after it reads the results file
and after each row; rows the file held already count as done, so a resumed run's bar starts
where the last one stopped, and its rate and time left count only this run's rows.
"""

from __future__ import annotations

import sys

from tqdm.auto import tqdm


class BenchProgress:
    """A tqdm bar over a run's rows; ``desc`` names it."""

    def __init__(self, desc: str = "bench") -> None:
        self.desc = desc
        self._bar: tqdm | None = None

    def __call__(self, done: int, total: int, solved: int) -> None:
        if self._bar is None:
            self._bar = tqdm(total=total, initial=done, desc=self.desc, unit="row", file=sys.stderr)
        bar = self._bar
        bar.total = max(bar.total or 0, total)
        bar.set_postfix(solved=solved, refresh=False)
        bar.update(done - bar.n)
        if done >= total:
            bar.close()
