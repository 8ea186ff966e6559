#!/usr/bin/env python3
"""CalculiX peer for the heliform shell solver: Scordelis-Lo roof, quarter model.

    apt-get install calculix-ccx                      # Debian 12: CalculiX 2.20, binary `ccx`
    python3 benches/peers/scordelis_calculix.py       # run from the repo root (or anywhere)

Not part of CI. Python 3 standard library only.

What it does
* CalculiX: for each element type (default S4, S8R) and N divisions per side (default 4 8 16 32) it writes
  the deck with the shared generator `../shared/peers/scordelis_ccx.py` (path relative to the repo root,
  override with --generator) in a temporary directory, runs `ccx` with OMP_NUM_THREADS=1 and times the wall
  time of the whole process (best of --reps runs; it includes start-up, input parsing and .frd/.dat output).
  The vertical displacement of the free-edge midside comes from the .dat NODE PRINT, which is in the
  cylindrical local frame (1 = r, 2 = theta, 3 = y): uz = u_r cos40 - u_theta sin40.
  In CalculiX a shell node whose translations only are fixed behaves as a hinge, so the deck fixes the
  symmetry rotations explicitly (and never the drilling dof).
* heliform: runs `cargo run --release -p heliform-nodes --example fe_scordelis` in the repo (set
  CARGO_TARGET_DIR yourself if you want a separate target dir) and parses its Markdown table. heliform
  meshes each of the n x n quads of the quarter model with 2 flat DKT + Allman triangles; its time is
  assembly + solve, each the best of 20 repetitions (3 above n = 32), without process start-up.

Model: R = 25 ft, L = 50 ft, 80 deg arc, t = 0.25 ft, E = 4.32e8 psf, nu = 0, self weight 90 psf, ends on rigid
diaphragms. Reference 0.3024 ft (MacNeal & Harder 1985); 0.3006 ft is the converged thin-shell value
(Kiendl et al.).

Prints a Markdown table: solver, element, N, displacement, error vs 0.3024, error vs 0.3006, time.
"""
import argparse
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

REF_MH, REF_THIN = 0.3024, 0.3006
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def find_ccx(explicit):
    for name in ([explicit] if explicit else ["ccx", "ccx2.20", "ccx_2.20"]):
        p = shutil.which(name)
        if p:
            return p
    return None


def ccx_version(ccx):
    try:
        p = subprocess.run([ccx, "-v"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True,
                           timeout=30)
        m = re.search(r"Version\s+(\S+)", p.stdout)
        return m.group(1) if m else "?"
    except (OSError, subprocess.SubprocessError):
        return "?"


def run_ccx(ccx, gen, elt, n, reps, keep):
    work = tempfile.mkdtemp(prefix="scordelis_ccx_")
    try:
        subprocess.run([sys.executable, gen, str(n), elt], cwd=work, check=True)
        job = "roof_%s_%d" % (elt, n)
        env = dict(os.environ, OMP_NUM_THREADS="1", CCX_NPROC_STIFFNESS="1", CCX_NPROC_EQUATION_SOLVER="1")
        best = math.inf
        for _ in range(reps):
            t0 = time.perf_counter()
            p = subprocess.run([ccx, job], cwd=work, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               universal_newlines=True)
            dt = time.perf_counter() - t0
            if p.returncode != 0:
                raise RuntimeError("ccx %s failed (rc %d):\n%s" % (job, p.returncode, p.stdout[-2000:]))
            best = min(best, dt)
        dat = open(os.path.join(work, job + ".dat")).read()
        # last data line of the NODE PRINT block: "<node> <u1> <u2> <u3> [L]"
        rows = re.findall(r"^\s*\d+\s+(\S+)\s+(\S+)\s+(\S+)(?:\s+L)?\s*$", dat, re.M)
        if not rows:
            raise RuntimeError("no displacement in %s.dat:\n%s" % (job, dat))
        ur, ut, _uy = (float(v) for v in rows[-1])
        a = math.radians(40.0)
        uz = ur * math.cos(a) - ut * math.sin(a)
        return -uz, best
    finally:
        if keep:
            dst = os.path.join(keep, "%s_%d" % (elt, n))
            shutil.rmtree(dst, ignore_errors=True)
            shutil.copytree(work, dst)
        shutil.rmtree(work, ignore_errors=True)


def run_heliform(binary=None):
    if binary:
        cmd = [binary]
    else:
        cmd = ["cargo", "run", "--release", "-p", "heliform-nodes", "--example", "fe_scordelis"]
    print("# running: %s (in %s)" % (" ".join(cmd), REPO), file=sys.stderr)
    p = subprocess.run(cmd, cwd=REPO, stdout=subprocess.PIPE, universal_newlines=True)
    if p.returncode != 0:
        raise RuntimeError("heliform example failed (rc %d)" % p.returncode)
    out = []
    for line in p.stdout.splitlines():
        c = [x.strip() for x in line.strip().strip("|").split("|")]
        if len(c) == 6 and c[0].isdigit():  # | n | dofs | w_mid | err | assembly s | solve s |
            out.append((int(c[0]), int(c[1]), float(c[2]), float(c[4]) + float(c[5])))
    if not out:
        raise RuntimeError("could not parse the heliform table:\n" + p.stdout)
    return out


def row(solver, elt, n, w, t):
    return "| %s | %s | %d | %.5f | %+.2f%% | %+.2f%% | %s |" % (
        solver, elt, n, w, (w - REF_MH) / REF_MH * 100, (w - REF_THIN) / REF_THIN * 100,
        ("%.3f" % t) if t >= 0.01 else ("%.4f" % t))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--generator", default=os.path.join("..", "shared", "peers", "scordelis_ccx.py"),
                    help="CalculiX deck generator, relative to the repo root (default %(default)s)")
    ap.add_argument("--ccx", help="CalculiX binary (default: ccx, ccx2.20 on PATH)")
    ap.add_argument("--n", default="4,8,16,32", help="CalculiX divisions per side (default %(default)s)")
    ap.add_argument("--elements", default="S4,S8R", help="CalculiX element types (default %(default)s)")
    ap.add_argument("--reps", type=int, default=3, help="ccx runs per case, best wall time kept (default 3)")
    ap.add_argument("--keep", help="copy each CalculiX run directory here")
    ap.add_argument("--heliform-n", default="",
                    help="only show these heliform n (default: all rows the example prints, 4 ... 128)")
    ap.add_argument("--heliform-bin", help="run this already built fe_scordelis binary instead of `cargo run`")
    ap.add_argument("--no-heliform", action="store_true", help="skip the heliform run")
    ap.add_argument("--no-ccx", action="store_true", help="skip the CalculiX runs")
    args = ap.parse_args()

    rows = []
    if not args.no_ccx:
        ccx = find_ccx(args.ccx)
        gen = args.generator if os.path.isabs(args.generator) else os.path.join(REPO, args.generator)
        if ccx is None:
            print("# CalculiX not found: install it with `apt-get install calculix-ccx` (Debian/Ubuntu; binary "
                  "`ccx`) or pass --ccx PATH. Printing heliform's side only.", file=sys.stderr)
        elif not os.path.isfile(gen):
            print("# deck generator %s not found (use --generator). Printing heliform's side only." % gen,
                  file=sys.stderr)
        else:
            if args.keep:
                os.makedirs(args.keep, exist_ok=True)
            label = "CalculiX " + ccx_version(ccx)
            for elt in [e.strip().upper() for e in args.elements.split(",") if e.strip()]:
                for n in [int(x) for x in args.n.split(",") if x.strip()]:
                    w, t = run_ccx(ccx, gen, elt, n, args.reps, args.keep)
                    print("# ccx %s N=%d: %.5f in %.3f s" % (elt, n, w, t), file=sys.stderr)
                    rows.append(row(label, elt, n, w, t))
    if not args.no_heliform:
        keep_n = {int(x) for x in args.heliform_n.split(",") if x.strip()}
        try:
            for n, dofs, w, t in run_heliform(args.heliform_bin):
                if not keep_n or n in keep_n:
                    rows.append(row("heliform", "DKT+Allman T3 x2", n, w, t))
        except (OSError, RuntimeError) as e:
            print("# heliform side failed: %s" % e, file=sys.stderr)

    print("| solver | element | N | w_mid (ft) | err vs 0.3024 | err vs 0.3006 | time (s) |")
    print("|---|---|---|---|---|---|---|")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
