"""Progress displays, as tqdm bars (a notebook widget under Jupyter, text on a terminal).

A bench run, local or on Ray, calls :class:`BenchProgress` as ``display(done, total, solved)``
after it reads the results file and after each row; rows the file held already count as done,
so a resumed run's bar starts where the last one stopped, and its rate and time left count
only this run's rows.

A dataset generator calls :class:`GenerationProgress` as ``display(found, total, attempts)``
after every batch of attempts: the bar counts problems found, and says how many attempts it
took, which is where the time goes when few programs pass the filters.
"""

from __future__ import annotations

import sys

from tqdm.auto import tqdm


class _Bar:
    """A tqdm bar over ``total`` items of ``unit``, with a third count as its postfix
    ``counted``; it closes when every item is done."""

    unit = "item"
    counted = "count"

    def __init__(self, desc: str) -> None:
        self.desc = desc
        self._bar: tqdm | None = None

    def __call__(self, done: int, total: int, count: int) -> None:
        if self._bar is None:
            self._bar = tqdm(
                total=total, initial=done, desc=self.desc, unit=self.unit, file=sys.stderr
            )
        bar = self._bar
        bar.total = max(bar.total or 0, total)
        bar.set_postfix({self.counted: count}, refresh=False)
        bar.update(done - bar.n)
        if done >= total:
            bar.close()


class BenchProgress(_Bar):
    """A tqdm bar over a run's rows, with the rows solved; ``desc`` names it."""

    unit = "row"
    counted = "solved"

    def __init__(self, desc: str = "bench") -> None:
        super().__init__(desc)


class GenerationProgress(_Bar):
    """A tqdm bar over a generation's problems, with the attempts made; ``desc`` names it."""

    unit = "problem"
    counted = "attempts"

    def __init__(self, desc: str = "generate") -> None:
        super().__init__(desc)
