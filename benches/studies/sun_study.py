#!/usr/bin/env python3
"""Sun behaviours against the pure form's rise family, on the Heimberg study graph.

Runs `heliform run examples/heimberg_sun_study.json` with command-line sweeps: first the pure
form at several rises (the rise family), then each sun behaviour at several weights with
`rise_scaling: base_form` (the pure form's load factor for 8 m, the behaviour then changing the
rise). Every alternative is compared with the pure form at its own rise, interpolated linearly in
the family: a behaviour helps only if it beats what simply changing the rise gives.

Usage: python3 benches/studies/sun_study.py [path/to/heliform]  (prints a Markdown table)
"""
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GRAPH = ROOT / "examples" / "heimberg_sun_study.json"
HELIFORM = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target" / "release" / "heliform")
METRICS = {
    "rise_m": ("form", "rise_m"),
    "energy_kwh": ("energy", "total_kwh"),
    "below_kwh_m2": ("radiation", "below_shell_kwh_m2"),
    "north": ("radiation", "below_north_kwh_m2"),
    "east": ("radiation", "below_east_kwh_m2"),
    "south": ("radiation", "below_south_kwh_m2"),
    "west": ("radiation", "below_west_kwh_m2"),
    "core": ("radiation", "below_core_kwh_m2"),
    "df_percent": ("daylight", "df_mean_percent"),
    "displacement_m": ("fe", "max_displacement_m"),
}
SIDES = ["north", "east", "south", "west", "core"]


def run(sets, sweeps):
    with tempfile.TemporaryDirectory() as out:
        report = Path(out) / "report.json"
        cmd = [HELIFORM, "run", str(GRAPH), "--out", out, "--report", str(report), "-q"]
        for s in sets:
            cmd += ["--set", s]
        for s in sweeps:
            cmd += ["--sweep", s]
        subprocess.run(cmd, check=True)
        runs = json.loads(report.read_text())["runs"]
    rows = []
    for r in runs:
        row = {"set": r.get("set", {})}
        for name, (node, port) in METRICS.items():
            row[name] = r["nodes"][node]["outputs"][port]
        rows.append(row)
    return rows


def interpolate(family, rise, key):
    pts = sorted((f["rise_m"], f[key]) for f in family)
    for (r0, v0), (r1, v1) in zip(pts, pts[1:]):
        if r0 <= rise <= r1:
            return v0 + (v1 - v0) * (rise - r0) / (r1 - r0)
    # outside the family: the nearest end's slope
    (r0, v0), (r1, v1) = (pts[0], pts[1]) if rise < pts[0][0] else (pts[-2], pts[-1])
    return v0 + (v1 - v0) * (rise - r0) / (r1 - r0)


def main():
    off = ["photophilic.weight=0", "lift.weight=0", "form.rise_scaling=all_loads"]
    family = run(off, ["form.target_rise_m=6.5,7,7.5,8,8.5,9,9.5"])
    studies = [
        ("rays, uniform, south strip", ["lift.weight=0"], "photophilic.weight=0.25,0.5,1,2"),
        ("rays, lit, south strip", ["lift.weight=0", "photophilic.exposure=lit"], "photophilic.weight=0.5,1,2"),
        ("edge lift south", ["photophilic.weight=0", "lift.weight=1"], "lift.arch_height_m=2.5,3,4,5"),
    ]
    print("| alternative | rise m | energy MWh (vs family) | under kWh/m2 (vs family) | N / E / S / W / core kWh/m2 | daylight % (vs family) | displacement mm (family) |")
    print("|---|---|---|---|---|---|---|")

    def row(label, r, family_rows):
        e = interpolate(family_rows, r["rise_m"], "energy_kwh")
        b = interpolate(family_rows, r["rise_m"], "below_kwh_m2")
        df = interpolate(family_rows, r["rise_m"], "df_percent")
        d = interpolate(family_rows, r["rise_m"], "displacement_m")
        sides = " / ".join(f"{r[k]:.0f}" for k in SIDES)
        print(f"| {label} | {r['rise_m']:.2f} | {r['energy_kwh'] / 1000:.1f} ({100 * (r['energy_kwh'] / e - 1):+.1f} %) | "
              f"{r['below_kwh_m2']:.1f} ({100 * (r['below_kwh_m2'] / b - 1):+.1f} %) | {sides} | "
              f"{r['df_percent']:.2f} ({100 * (r['df_percent'] / df - 1):+.1f} %) | {r['displacement_m'] * 1000:.1f} ({d * 1000:.1f}) |")

    for f in family:
        row(f"pure form, target {f['set']['form.target_rise_m']} m", f, family)
    for label, sets, sweep in studies:
        try:
            rows = run(sets, [sweep])
        except subprocess.CalledProcessError as e:
            print(f"| {label}: failed ({e}) | | | | | | |")
            continue
        for r in rows:
            (key, value), = r["set"].items()
            row(f"{label}, {key.split('.')[1]} {value}", r, family)


if __name__ == "__main__":
    main()
