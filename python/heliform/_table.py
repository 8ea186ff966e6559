"""Sweeps as pandas DataFrames: the rows come from the engine (``Graph.sweep_rows``, which
numbers runs as ``heliform run --sweep`` does), the Loop's tables from its ``alternatives``
output, joined in Rust as ``heliform merge`` joins them."""

from __future__ import annotations

import math
from typing import Any, Iterable, Mapping, Sequence, Union

from ._heliform import Graph

Variables = Union[Mapping[str, Sequence[Any]], Sequence[tuple]]


def _pairs(variables: Variables) -> list[tuple[str, list]]:
    items = variables.items() if isinstance(variables, Mapping) else variables
    return [(str(k), list(v)) for k, v in items]


def sweep_runs(variables: Variables) -> int:
    """How many runs a sweep makes: the product of its value counts."""
    return math.prod(len(v) for _, v in _pairs(variables))


def sweep_frame(rows: Iterable[Mapping[str, Any]], variables: Variables, metrics: Sequence[str]):
    """The sweep's table: one row per run in run order, columns ``run``, each variable
    (``node.param``), each metric (``node.port``, its report summary) and ``ok``; the values
    are those ``heliform run --sweep ... --report`` records."""
    import pandas as pd

    names = [k for k, _ in _pairs(variables)]
    records = []
    for row in sorted(rows, key=lambda r: r["run"]):
        record = {"run": row["run"]}
        for n in names:
            record[n] = row["set"][n]
        for m in metrics:
            # A number or a bool as it is; a series' or a mesh's summary as its dict.
            record[m] = row["metrics"][m]
        record["ok"] = row["ok"]
        records.append(record)
    return pd.DataFrame.from_records(records, columns=["run", *names, *metrics, "ok"])


def sweep(graph: Graph, variables: Variables, metrics: Sequence[str]):
    """Evaluates a sweep on this machine with the graph's warm evaluator and returns its
    table (see :func:`sweep_frame`). :func:`heliform.dask.sweep` runs the same on a cluster."""
    pairs = _pairs(variables)
    rows = graph.sweep_rows(pairs, list(metrics))
    return sweep_frame(rows, pairs, metrics)


def alternatives_frame(table: Mapping[str, Any]):
    """A Loop's alternatives table as a DataFrame with the columns of its CSV report: ``run``
    ("base" for the base case), the loop variable, each metric, ``targets_met``; then ``rank``
    and ``best``."""
    import pandas as pd

    variable = table["variable"]
    metrics = list(table["metrics"])
    records = []
    for r in table["runs"]:
        record = {"run": "base" if r["base_case"] else r["run"], variable: r["variable"]}
        for m in metrics:
            v = r["metrics"].get(m)
            record[m] = v if isinstance(v, (int, float, bool)) else None
        record["targets_met"] = r["stop"]
        record["rank"] = r["rank"]
        record["best"] = r["best"]
        records.append(record)
    return pd.DataFrame.from_records(
        records, columns=["run", variable, *metrics, "targets_met", "rank", "best"]
    )
