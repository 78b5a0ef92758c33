"""The argument checks every env shares: a bad value is a ``ValueError`` that names it and
quotes at most 40 characters of it, raised before anything runs, never a panic in Rust."""

from __future__ import annotations

import json
import operator

_QUOTED_CHARS = 40
"""At most this many characters of a bad value's ``repr`` are quoted in an error."""


def quoted(value) -> str:
    """``repr(value)``, cut to at most 40 characters, for an error message."""
    text = repr(value)
    return text if len(text) <= _QUOTED_CHARS else text[:_QUOTED_CHARS] + "..."


def whole_number(value, name: str, low: int, high: int) -> int:
    """``value`` as an int if it is a whole number (an int or a NumPy integer) in
    ``low..=high``; otherwise a ``ValueError`` naming ``name`` and the range."""
    try:
        number = operator.index(value)
    except TypeError:
        number = None
    if number is None or not low <= number <= high:
        raise ValueError(f"{name} must be a whole number in {low}..={high}; got {quoted(value)}")
    return number


def discrete_action(action, n: int) -> int:
    """``action`` as an index if it is in ``Discrete(n)``: an int, a NumPy integer or a 0-d
    integer array in ``0..n``. Anything else (a float, a string, another shape, out of range)
    is a ``ValueError``, before the env steps."""
    try:
        index = operator.index(action)
    except TypeError:
        index = -1
    if not 0 <= index < n:
        raise ValueError(f"action {quoted(action)} is not in 0..{n} (an integer of Discrete({n}))")
    return index


def task_json(name: str, spec: dict) -> str:
    """A task definition as JSON for the core; a ``ValueError`` when a number in it is NaN or
    infinite (rewards and limits must be finite)."""
    try:
        return json.dumps(spec, allow_nan=False)
    except ValueError:
        raise ValueError(f"task {name!r}: every number must be finite (no NaN or inf)") from None
