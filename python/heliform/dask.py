"""Sweeps on a Dask cluster (``dask.distributed``).

Each worker process keeps one warm :class:`heliform.Graph` per graph (and per Loop shard), so
what does not depend on the swept params (the loop-invariant part: weather, sun path, site)
is computed once per worker, and consecutive runs of a chunk recompute only what changed::

    from dask.distributed import Client, LocalCluster
    import heliform.dask
    client = Client(LocalCluster(n_workers=2, threads_per_worker=1))
    table = heliform.dask.sweep("examples/sum.json", {"a.value": [1, 2, 3]}, client,
                                metrics=["sum.value"])

The table has the columns and numbers of ``heliform run --sweep`` (see
:func:`heliform.sweep_frame`). On an HPC scheduler the same call runs on a
``dask_jobqueue.SLURMCluster`` (docs/python.md).
"""

from __future__ import annotations

import os
import threading
from typing import Any, Mapping, Optional, Sequence, Union

from ._heliform import Graph, join_tables
from ._table import Variables, _pairs, alternatives_frame, sweep_frame, sweep_runs

GraphSource = Union[str, "os.PathLike[str]", Mapping[str, Any]]

# Per worker process: (graph key, shard) -> (lock, Graph). A Graph is used by one task at a
# time; its lock serialises tasks of one worker that share it.
_WARM: dict = {}
_WARM_LOCK = threading.Lock()


def _source(graph: GraphSource) -> tuple:
    """What a worker needs to load the graph: a path (absolute: workers may run elsewhere on a
    shared file system) or the graph file's JSON text."""
    if isinstance(graph, Graph):
        return ("json", graph.to_json())
    if isinstance(graph, Mapping):
        return ("json", Graph(dict(graph)).to_json())
    return ("path", os.path.abspath(os.fspath(graph)))


def _warm(source: tuple, key: Any, threads: Optional[int]):
    with _WARM_LOCK:
        entry = _WARM.get((source, key))
        if entry is None:
            g = Graph(source[1], threads=threads)
            entry = (threading.Lock(), g)
            _WARM[(source, key)] = entry
    return entry


def _run_chunk(source, pairs, metrics, runs, threads):
    lock, g = _warm(source, "sweep", threads)
    with lock:
        return g.sweep_rows(pairs, metrics, runs)


def _run_shard(source, node, shard, threads):
    lock, g = _warm(source, ("loop", tuple(shard)), threads)
    with lock:
        return g.loop_table(node, tuple(shard))


# Default blocks of runs per worker in `sweep`.
BLOCKS_PER_WORKER = 4


def _workers(client) -> int:
    return max(1, len(client.scheduler_info().get("workers", {})))


def _chunks(count: int, parts: int) -> list[list[int]]:
    """Contiguous blocks of run indices, so neighbouring runs (which differ in the innermost
    variable only) share a warm evaluator."""
    parts = max(1, min(parts, count))
    size, extra = divmod(count, parts)
    out, start = [], 0
    for i in range(parts):
        end = start + size + (1 if i < extra else 0)
        out.append(list(range(start, end)))
        start = end
    return out


def warm(
    graph: GraphSource,
    variables: Variables,
    client,
    metrics: Sequence[str],
    *,
    threads: Optional[int] = None,
):
    """Evaluates the first run of a ``sweep`` of ``variables`` once on every worker of ``client``
    (with ``client.run``, not as a task, so no worker is skipped), so the sweep that follows
    finds the loop-invariant part (site, weather, sun path) computed everywhere. Returns each
    worker's row, by worker address."""
    return client.run(_run_chunk, _source(graph), _pairs(variables), list(metrics), [0], threads)


def sweep(
    graph: GraphSource,
    variables: Variables,
    client,
    metrics: Sequence[str],
    *,
    chunks: Optional[int] = None,
    threads: Optional[int] = None,
):
    """Evaluates every combination of ``variables`` (``{"node.param": [values]}``, first
    outermost, as ``heliform run --sweep``) on the cluster behind ``client`` and returns the
    table as a pandas DataFrame: ``run``, the variables, each of ``metrics`` (``node.port``)
    and ``ok``. ``chunks`` (default: four per worker, for load balance) splits the runs into contiguous blocks;
    ``threads`` sets each worker's engine threads (default: one per core)."""
    pairs = _pairs(variables)
    metrics = list(metrics)
    count = sweep_runs(pairs)
    source = _source(graph)
    # Fail on a bad variable or metric here, before the cluster spends time on it.
    probe = Graph(source[1])
    for port, values in pairs:
        for v in values:
            probe.set(port, v)
    # Several blocks per worker: runs differ in cost (a relaxation's iterations vary with the
    # variables), and with one block each the slowest block sets the time. A worker keeps its
    # warm graph between blocks, so the extra blocks cost only their scheduling.
    blocks = _chunks(count, chunks or BLOCKS_PER_WORKER * _workers(client))
    futures = [
        client.submit(_run_chunk, source, pairs, metrics, runs, threads, pure=False)
        for runs in blocks
    ]
    rows = [row for part in client.gather(futures) for row in part]
    return sweep_frame(rows, pairs, metrics)


def sweep_loop(
    graph: GraphSource,
    node: str,
    client,
    *,
    shards: Optional[int] = None,
    threads: Optional[int] = None,
):
    """Evaluates the Loop node ``node``'s sweep split into ``shards`` (default: one per worker),
    each shard as ``heliform run --shard I/N`` would, joins the shards' tables as ``heliform
    merge`` does, and returns the joined table's DataFrame (:func:`heliform.alternatives_frame`)
    and the table itself."""
    source = _source(graph)
    n = shards or _workers(client)
    futures = [
        client.submit(_run_shard, source, node, (i, n), threads, pure=False) for i in range(n)
    ]
    table = join_tables(client.gather(futures))
    return alternatives_frame(table), table
