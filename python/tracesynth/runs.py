"""Runs of ``tracesynth bench`` results: a *run* is one configuration under one setting (its
name plus any beam, RQ3 cap, equivalence or prior it ran with, its budget, and its size and
depth limits where they are not the thesis' 12 nodes and depth 8). :func:`summarise` groups a
results file's rows by run and gives each its problems solved and mean steps, overall and per
depth, over every tie seed of a beam; the reports (:mod:`tracesynth.report`) lay them out."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

from tracesynth.results import read_jsonl


def read_rows(path: str | Path) -> list[dict]:
    """The rows of a ``tracesynth bench run`` results file, as :func:`read_jsonl` reads them."""
    rows = read_jsonl(path)
    for i, row in enumerate(rows):
        if not isinstance(row, dict) or not {"problem", "config", "limits"} <= row.keys():
            raise ValueError(
                f"{path}, line {i + 1}: not a result row of tracesynth bench run "
                "(it has no problem, config and limits)"
            )
    return rows


def prior_label(prior: dict) -> str:
    """A short name of the prior a row ran with; the stand-in says it is not an LLM."""
    if prior["kind"] == "stand-in":
        return f"stand-in prior (not an LLM) at rate {prior['rate']}, seed {prior['seed']}"
    models = f" ({', '.join(prior['models'])})" if prior["models"] else ""
    return f"LLM samples {prior['file']}{models}"


def run_label(row: dict) -> str:
    """The name of a row's run: its configuration and what it ran with beyond the name."""
    parts = [row["config"]["name"]] + _setting_parts(row)
    if row.get("prior"):
        parts.insert(-1 - _limit_parts(row), prior_label(row["prior"]))
    return ", ".join(parts)


def setting(row: dict) -> str:
    """What a row ran under, apart from its configuration's name and prior: the search
    (``exact`` or the beam), any RQ3 cap or equivalence, and its limits."""
    parts = _setting_parts(row)
    return ", ".join(parts if row["config"].get("beam") else ["exact", *parts])


def _limit_parts(row: dict) -> int:
    limits = row["limits"]
    return (limits["max_size"] != 12) + (limits["max_depth"] != 8)


def _setting_parts(row: dict) -> list[str]:
    config = row["config"]
    parts = []
    if config.get("beam"):
        parts.append(f"beam {config['beam']['width']}")
    fit = (config.get("probe") or {}).get("fit")
    if isinstance(fit, dict) and fit.get("Trace", {}).get("max_states") is not None:
        parts.append(f"states {fit['Trace']['max_states']}")
    if config.get("equivalence") == "Observational":
        parts.append("equivalence")
    if config.get("equivalence") == "Trace" and "signatures" not in config["name"]:
        parts.append("signatures")
    limits = row["limits"]
    parts.append(f"budget {limits['budget']}")
    if limits.get("time_limit"):
        t = limits["time_limit"]
        parts.append(f"{t['secs'] + t['nanos'] / 1e9:g} s")
    if limits["max_size"] != 12:
        parts.append(f"size {limits['max_size']}")
    if limits["max_depth"] != 8:
        parts.append(f"depth {limits['max_depth']}")
    return parts


def tie_seed(row: dict) -> int | None:
    """The seed of the beam's order among shapes of equal bound (``None`` without a beam)."""
    beam = row["config"].get("beam")
    return beam.get("tie_seed", 0) if beam else None


def summarise(rows: list[dict]) -> dict[str, dict]:
    """Per run: problems, solved and mean steps overall and per depth, mean transfer. A run
    under the beam with several tie seeds gives the mean over its seeds, with the least and
    most solved in ``solved_range`` (and per depth)."""
    runs: dict[str, list[dict]] = defaultdict(list)
    for row in rows:
        runs[run_label(row)].append(row)
    out = {}
    for label, mine in runs.items():
        seeds: dict = defaultdict(list)
        for r in mine:
            seeds[tie_seed(r)].append(r)
        per_seed = [_one_order(rs) for rs in seeds.values()]
        fit = (mine[0]["config"].get("probe") or {}).get("fit")
        found = [r["transfer"] for r in mine if r["solved"] and r["transfer"] is not None]
        depths = sorted({d for s in per_seed for d in s["by_depth"]})
        out[label] = {
            "name": mine[0]["config"]["name"],
            "setting": setting(mine[0]),
            "prior": prior_label(mine[0]["prior"]) if mine[0].get("prior") else None,
            "max_states": fit["Trace"]["max_states"] if isinstance(fit, dict) else None,
            "seeds": len(per_seed),
            "problems": per_seed[0]["problems"],
            "solved": mean([s["solved"] for s in per_seed]),
            "solved_range": _range([s["solved"] for s in per_seed]),
            "mean_steps": mean([s["mean_steps"] for s in per_seed]),
            "transfer": sum(found) / len(found) if found else None,
            "by_depth": {
                d: {
                    "solved": mean([s["by_depth"][d]["solved"] for s in per_seed]),
                    "solved_range": _range([s["by_depth"][d]["solved"] for s in per_seed]),
                    "mean_steps": mean([s["by_depth"][d]["mean_steps"] for s in per_seed]),
                }
                for d in depths
            },
        }
    return out


def _one_order(mine: list[dict]) -> dict:
    """Problems, solved and mean steps of one tie order's rows, overall and per depth."""
    depths = sorted({r["depth"] for r in mine})
    return {
        "problems": len(mine),
        "solved": sum(r["solved"] for r in mine),
        "mean_steps": mean([r["enumerated"] for r in mine]),
        "by_depth": {
            d: {
                "solved": sum(r["solved"] for r in mine if r["depth"] == d),
                "mean_steps": mean([r["enumerated"] for r in mine if r["depth"] == d]),
            }
            for d in depths
        },
    }


def _range(values: list[float]) -> tuple:
    return (min(values), max(values))


def mean(values: list[float]) -> float:
    return sum(values) / len(values)
