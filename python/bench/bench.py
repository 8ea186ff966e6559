"""Benchmarks of the Python module (not tests: they time, they do not assert).

1. The call overhead of a cached `Graph.get` (target: under 50 microseconds): `sum.value` of
   examples/sum.json read again and again with nothing changed, and a Mesh read the same way.
2. The Dask sweep's speed-up on 2 workers over 1 worker (target: at least 1.8x) on the
   Heimberg body (examples/heimberg_form.json): a sweep of the photophilic weight, each run
   relaxing the shell again while the site, weather and sun path stay warm on each worker.

    python python/bench/bench.py [--runs N] [--skip-dask]
"""

import argparse
import time
import timeit
from pathlib import Path

import heliform

ROOT = Path(__file__).resolve().parents[2]


def cached_get():
    g = heliform.Graph(ROOT / "examples" / "sum.json")
    g.get("sum.value")
    n = 200_000
    per_call = min(timeit.repeat(lambda: g.get("sum.value"), number=n, repeat=5)) / n
    print(f"cached get, a number: {per_call * 1e6:.2f} us per call")
    # One evaluation after a set: the incremental path (two nodes recompute).
    k = 2_000

    def set_and_get():
        g.set("a.value", 1.0)
        g.get("sum.value")
        g.set("a.value", 2.0)
        g.get("sum.value")

    per_eval = min(timeit.repeat(set_and_get, number=k, repeat=3)) / (2 * k)
    print(f"set + get (2 of 3 nodes recompute): {per_eval * 1e6:.1f} us per call")
    site = heliform.Graph(ROOT / "examples" / "heimberg_site.json")
    site.get("mesh.mesh")
    m = 2_000
    per_mesh = min(timeit.repeat(lambda: site.get("mesh.mesh"), number=m, repeat=3)) / m
    print(f"cached get, a 925-vertex Mesh (copied into NumPy): {per_mesh * 1e6:.1f} us per call")


def dask_speedup(runs: int):
    from dask.distributed import Client, LocalCluster

    import heliform.dask

    path = ROOT / "examples" / "heimberg_form.json"
    weights = [0.25 + 1.5 * k / max(1, runs - 1) for k in range(runs)]
    variables = {"photophilic.weight": weights}
    metrics = ["form.rise_m", "form.iterations"]
    times = {}
    tables = {}
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            # Warm each worker (imports, the loop-invariant part) outside the timing.
            heliform.dask.warm(path, variables, client, metrics, threads=1)
            start = time.perf_counter()
            tables[workers] = heliform.dask.sweep(path, variables, client, metrics, threads=1)
            times[workers] = time.perf_counter() - start
        print(f"dask sweep, {runs} runs on {workers} worker(s): {times[workers]:.2f} s")
    same = tables[1].equals(tables[2])
    print(f"speed-up 2 workers over 1: {times[1] / times[2]:.2f}x (tables equal: {same})")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=8)
    parser.add_argument("--skip-dask", action="store_true")
    args = parser.parse_args()
    cached_get()
    if not args.skip_dask:
        dask_speedup(args.runs)
