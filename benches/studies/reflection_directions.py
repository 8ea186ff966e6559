#!/usr/bin/env python3
"""Radiation's `reflection_directions` (the underside bounce's gather): error against time.

Runs `examples/heimberg_environment.json`'s two Radiation nodes (`radiation`, the photophilic
shell, and `radiation_base`, the pure form) with each setting on one thread, and prints, per node
and setting, the node's own time (the median of `--repeat` runs, interleaved) and every output's
difference from the reference setting (`standard`, the default): the scalar outputs (totals and
means) relative, the hourly wall and roof series as their annual sums and the worst hour (per
cent of the series' peak), and the grid field under the shell as its worst point (kWh/m2 and per
cent of that point) and its mean absolute difference.

The rule for the default, written before the first run: a cheaper setting becomes the default
only if, on both shells, every scalar output and the annual sum of each hourly series is within
0.5 % of `standard`'s. The grid field's worst point is reported beside it, not part of the rule
(the heuristics of the design loops read the means; the field is for display).

    python3 benches/studies/reflection_directions.py --binary target/release/heliform --repeat 3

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
NODES = ["radiation", "radiation_base"]
SERIES = ["wall_irradiance_w_m2", "roof_irradiance_w_m2"]
FIELD = "below_grid_kwh_m2"


def sets(setting):
    out = []
    for n in NODES:
        out += ["--set", f"{n}.reflection_directions={setting}"]
    return out


def run(binary, setting, threads):
    """One run: {node: (seconds, {scalar output: value})}."""
    with tempfile.TemporaryDirectory(prefix="heliform-refl-") as out:
        report = os.path.join(out, "report.json")
        cmd = [binary, "run", GRAPH, "--out", out, "--report", report, "-q",
               "--threads", str(threads)] + sets(setting)
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit(f"{' '.join(cmd)} failed:\n{p.stderr}")
        with open(report) as f:
            nodes = json.load(f)["runs"][0]["nodes"]
    return {n: (nodes[n]["seconds"],
                {k: v for k, v in nodes[n]["outputs"].items() if isinstance(v, (int, float))})
            for n in NODES}


def get(binary, setting, port, threads):
    with tempfile.TemporaryDirectory(prefix="heliform-refl-") as out:
        cmd = [binary, "get", GRAPH, port, "--threads", str(threads)] + sets(setting)
        p = subprocess.run(cmd, capture_output=True, text=True, cwd=out)
        if p.returncode != 0:
            sys.exit(f"{' '.join(cmd)} failed:\n{p.stderr}")
        return json.loads(p.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--binary", default=os.path.join(ROOT, "target", "release", "heliform"))
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--settings", default="coarse,standard,fine")
    ap.add_argument("--reference", default="standard")
    a = ap.parse_args()
    settings = a.settings.split(",")
    times = {s: {n: [] for n in NODES} for s in settings}
    scalars = {}
    for _ in range(a.repeat):
        for s in settings:
            r = run(a.binary, s, a.threads)
            for n in NODES:
                times[s][n].append(r[n][0])
            scalars[s] = {n: r[n][1] for n in NODES}
    arrays = {s: {n: {k: get(a.binary, s, f"{n}.{k}", a.threads) for k in SERIES + [FIELD]}
                  for n in NODES} for s in settings}
    ref = a.reference
    print(f"load average {os.getloadavg()[0]:.1f} (1 min) at the end; threads {a.threads}; "
          f"median of {a.repeat} runs; differences against `{ref}`")
    rule_ok = {s: True for s in settings}
    for n in NODES:
        print(f"\n{n}")
        print("| setting | node s | worst scalar (output, rel.) | wall annual | roof annual | "
              "worst wall hour (% peak) | grid: worst point kWh/m2 (% of it) | grid: mean abs |")
        print("|---|---|---|---|---|---|---|---|")
        for s in settings:
            t = statistics.median(times[s][n])
            worst = ("", 0.0)
            for k, v in scalars[s][n].items():
                r0 = scalars[ref][n].get(k)
                if r0 is None or k == "uncovered_points":
                    continue
                rel = 0.0 if v == r0 else abs(v - r0) / max(abs(r0), 1e-300)
                if rel > worst[1] or not worst[0]:
                    worst = (k, rel)
            cols = []
            for k in SERIES:
                x, x0 = arrays[s][n][k], arrays[ref][n][k]
                ann = sum(x) / 1000.0
                ann0 = sum(x0) / 1000.0
                rel = abs(ann - ann0) / max(abs(ann0), 1e-300)
                cols.append(f"{ann:.3f} kWh/m2 ({rel * 100:+.3f} %)")
                if rel > 0.005:
                    rule_ok[s] = False
            w, w0 = arrays[s][n][SERIES[0]], arrays[ref][n][SERIES[0]]
            peak = max(w0) if w0 else 1.0
            hour = max((abs(p - q) for p, q in zip(w, w0)), default=0.0) / max(peak, 1e-300)
            g, g0 = arrays[s][n][FIELD], arrays[ref][n][FIELD]
            d = [p - q for p, q in zip(g, g0)]
            i = max(range(len(d)), key=lambda j: abs(d[j])) if d else 0
            gw = f"{d[i]:+.3f} ({d[i] / g0[i] * 100:+.2f} %)" if d else ""
            gm = statistics.mean(abs(x) for x in d) if d else 0.0
            if worst[1] > 0.005:
                rule_ok[s] = False
            print(f"| `{s}` | {t:.3f} | {worst[0]} {worst[1] * 100:.3f} % | {cols[0]} | {cols[1]} | "
                  f"{hour * 100:.4f} % | {gw} | {gm:.4f} |")
        for s in settings:
            print(f"  {s}: " + ", ".join(
                f"{k} {v:.6g}" for k, v in sorted(scalars[s][n].items())
                if k in ("below_shell_kwh_m2", "below_reflected_kwh_m2", "on_shell_kwh", "wall_kwh_m2")))
    print("\nrule (every scalar and annual series sum within 0.5 % on both shells): " +
          ", ".join(f"{s} {'met' if ok else 'not met'}" for s, ok in rule_ok.items() if s != ref))


if __name__ == "__main__":
    main()
