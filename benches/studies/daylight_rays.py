#!/usr/bin/env python3
"""Daylight's `rays_per_patch` (the sky component's rays): error against time.

Runs `examples/heimberg_environment.json`'s two Daylight nodes (`daylight`, the photophilic
shell, and `daylight_base`, the pure form) with each setting on one thread, and prints, per node
and setting, the node's own time (the median of `--repeat` runs, interleaved) and the daylight
factor's difference from the reference setting (16 rays per patch axis, 256 per patch): the mean
over the grid (DF points), the worst point and the mean absolute difference over the points.

    python3 benches/studies/daylight_rays.py --binary target/release/heliform --repeat 3

Each run writes only into a temporary folder (`--out`). Python 3 standard library only.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
GRAPH = os.path.join(ROOT, "examples", "heimberg_environment.json")
NODES = ["daylight", "daylight_base"]


def heliform(binary, args, setting, threads):
    """`heliform ARGS` with every Daylight node at `setting` rays per patch axis, in a scratch
    folder; its stdout."""
    sets = []
    for n in NODES:
        sets += ["--set", f"{n}.rays_per_patch={setting}"]
    with tempfile.TemporaryDirectory(prefix="heliform-day-") as out:
        cmd = [binary] + args(out) + ["--threads", str(threads)] + sets
        p = subprocess.run(cmd, capture_output=True, text=True, cwd=out)
        if p.returncode != 0:
            sys.exit(f"{' '.join(cmd)} failed:\n{p.stderr}")
        report = os.path.join(out, "report.json")
        if os.path.exists(report):
            with open(report) as f:
                return json.load(f)
        return json.loads(p.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--binary", default=os.path.join(ROOT, "target", "release", "heliform"))
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--settings", default="1,2,4,8")
    ap.add_argument("--reference", default="16")
    a = ap.parse_args()
    settings = a.settings.split(",")
    run = lambda out: ["run", GRAPH, "--out", out, "--report", os.path.join(out, "report.json"), "-q"]
    times = {s: {n: [] for n in NODES} for s in settings}
    for _ in range(a.repeat):
        for s in settings:
            nodes = heliform(a.binary, run, s, a.threads)["runs"][0]["nodes"]
            for n in NODES:
                times[s][n].append(nodes[n]["seconds"])
    field = {s: {n: heliform(a.binary, lambda out: ["get", GRAPH, f"{n}.df_percent"], s, a.threads)
                 for n in NODES} for s in settings + [a.reference]}
    print(f"load average {os.getloadavg()[0]:.1f} (1 min) at the end; threads {a.threads}; "
          f"median of {a.repeat} runs; differences against {a.reference} rays per patch axis")
    for n in NODES:
        ref = field[a.reference][n]
        print(f"\n{n} ({len(ref)} points; reference mean DF {statistics.mean(ref):.4f} %)")
        print("| rays_per_patch | node ms | mean DF % (diff) | worst point (DF points) | mean abs |")
        print("|---|---|---|---|---|")
        for s in settings:
            x = field[s][n]
            d = [p - q for p, q in zip(x, ref)]
            worst = max(d, key=abs)
            print(f"| {s} | {statistics.median(times[s][n]) * 1e3:.1f} | "
                  f"{statistics.mean(x):.4f} ({statistics.mean(x) - statistics.mean(ref):+.4f}) | "
                  f"{worst:+.3f} | {statistics.mean(abs(v) for v in d):.4f} |")


if __name__ == "__main__":
    main()
