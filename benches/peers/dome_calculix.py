#!/usr/bin/env python3
"""CalculiX peer for the heliform shell solver: shallow spherical dome, pinned rim, self-weight.

    apt-get install calculix-ccx                      # Debian 12: CalculiX 2.20, binary `ccx`
    python3 benches/peers/dome_calculix.py            # from the repo root; Python 3 standard library only

Not part of CI.

Model (same numbers as `heliform_nodes::kernels::fe::models::shallow_dome`): sphere radius R = 20 m, cap
half-angle 20 deg (plan radius a = R sin 20 = 6.840 m, rise R (1 - cos 20) = 1.206 m), t = 0.05 m,
E = 30 GPa, nu = 0.2, 2500 kg/m3, g = 9.81 m/s2, self-weight only; rim pinned (translations fixed,
rotations free). Value: the vertical displacement of the apex.

Meshes
* "union jack" (the mesh family a designer gets from a square grid mapped onto a disc): an n x n grid on
  [-1, 1]^2 mapped onto the unit disc by u = x sqrt(1 - y^2/2), v = y sqrt(1 - x^2/2), scaled by a and
  lifted onto the sphere. CalculiX meshes each quad with one S4; heliform splits the same quads into
  triangles four ways (`models::QuadSplit`): alternating diagonals (the apex, n even, has 8 triangles
  around it), one diagonal throughout (6 at every interior vertex), the shorter diagonal of each quad (as
  FEAnalysis splits a quad mesh), and four triangles around each quad's centre; and solves the quads
  whole as MITC4 elements.
* reference: S8R on an O-grid (a centre square of half-size 0.5 a and four blended ring blocks, m x m
  quadratic quads each, midside nodes on the sphere) at m = 8, 16, 32; the finest is the reference.

CalculiX runs with one thread (OMP_NUM_THREADS=1); its time is the wall time of the whole process (best of
--reps, including start-up and output). heliform's side is `cargo run --release -p heliform-nodes
--example fe_dome`, whose time is assembly + solve without process start-up.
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

R, HALF_ANGLE_DEG, T, E, NU, RHO, G = 20.0, 20.0, 0.05, 30e9, 0.2, 2500.0, 9.81
A = R * math.sin(math.radians(HALF_ANGLE_DEG))
Z0 = R * math.cos(math.radians(HALF_ANGLE_DEG))
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def lift(u, v):
    """Unit-disc point -> point on the sphere (m), z = 0 on the rim."""
    x, y = A * u, A * v
    return (x, y, math.sqrt(R * R - x * x - y * y) - Z0)


def disc(x, y):
    return (x * math.sqrt(1.0 - y * y / 2.0), y * math.sqrt(1.0 - x * x / 2.0))


def deck_union_jack_s4(n):
    """S4 on the n x n mapped grid. Returns (deck text, apex node)."""
    nid = lambda i, j: j * (n + 1) + i + 1
    o = ["*NODE, NSET=NALL"]
    rim = []
    for j in range(n + 1):
        for i in range(n + 1):
            p = lift(*disc(-1.0 + 2.0 * i / n, -1.0 + 2.0 * j / n))
            o.append("%d, %.15g, %.15g, %.15g" % (nid(i, j), p[0], p[1], p[2]))
            if i in (0, n) or j in (0, n):
                rim.append(nid(i, j))
    o.append("*ELEMENT, TYPE=S4, ELSET=EALL")
    e = 0
    for j in range(n):
        for i in range(n):
            e += 1
            o.append("%d, %d, %d, %d, %d" % (e, nid(i, j), nid(i + 1, j), nid(i + 1, j + 1), nid(i, j + 1)))
    return finish(o, rim, nid(n // 2, n // 2)), nid(n // 2, n // 2)


def deck_ogrid_s8r(m, core=0.5):
    """S8R on an O-grid of the disc; each block has m x m elements (2m + 1 nodes a side)."""
    k = 2 * m
    ids, o, rim = {}, ["*NODE, NSET=NALL"], []

    def node(u, v, on_rim):
        key = (round(u, 9), round(v, 9))
        if key not in ids:
            ids[key] = len(ids) + 1
            p = lift(u, v)
            o.append("%d, %.15g, %.15g, %.15g" % (ids[key], p[0], p[1], p[2]))
            if on_rim:
                rim.append(ids[key])
        return ids[key]

    def block(point):
        g = [[None] * (k + 1) for _ in range(k + 1)]
        for b in range(k + 1):
            for a in range(k + 1):
                if a % 2 == 0 or b % 2 == 0:  # serendipity S8R: no centre node
                    u, v, on_rim = point(a / k, b / k)
                    g[b][a] = node(u, v, on_rim)
        return g

    blocks = [block(lambda s, t: (core * (2 * s - 1), core * (2 * t - 1), False))]
    for q in range(4):  # ring blocks, rotated by q * 90 deg; (radial, along-side) is counter-clockwise
        c, s_ = [(1, 0), (0, 1), (-1, 0), (0, -1)][q]

        def ring(r, tau, c=c, s_=s_):
            tau = 2 * tau - 1
            th = tau * math.pi / 4
            x = (1 - r) * core + r * math.cos(th)
            y = (1 - r) * core * tau + r * math.sin(th)
            return (c * x - s_ * y, s_ * x + c * y, r == 1.0)

        blocks.append(block(ring))
    els = ["*ELEMENT, TYPE=S8R, ELSET=EALL"]
    e = 0
    for g in blocks:
        for b in range(0, k, 2):
            for a in range(0, k, 2):
                e += 1
                c = [g[b][a], g[b][a + 2], g[b + 2][a + 2], g[b + 2][a],
                     g[b][a + 1], g[b + 1][a + 2], g[b + 2][a + 1], g[b + 1][a]]
                els.append("%d, " % e + ", ".join(map(str, c)))
    apex = ids[(0.0, 0.0)]
    return finish(o + els, rim, apex), apex


def finish(o, rim, apex):
    o.append("*NSET, NSET=NRIM")
    o.extend(", ".join(map(str, rim[k:k + 10])) for k in range(0, len(rim), 10))
    o += ["*NSET, NSET=NAPEX", str(apex),
          "*MATERIAL, NAME=CONC", "*ELASTIC", "%g, %g" % (E, NU), "*DENSITY", "%g" % RHO,
          "*SHELL SECTION, ELSET=EALL, MATERIAL=CONC", "%g" % T,
          "*BOUNDARY", "NRIM, 1, 3",            # pinned: translations only (a hinge in CalculiX)
          "*STEP", "*STATIC, SOLVER=SPOOLES",
          "*DLOAD", "EALL, GRAV, %g, 0., 0., -1." % G,
          "*NODE PRINT, NSET=NAPEX", "U",
          "*END STEP"]
    return "\n".join(o) + "\n"


def run_ccx(ccx, deck, job, reps):
    work = tempfile.mkdtemp(prefix="dome_ccx_")
    try:
        open(os.path.join(work, job + ".inp"), "w").write(deck)
        env = dict(os.environ, OMP_NUM_THREADS="1", CCX_NPROC_STIFFNESS="1", CCX_NPROC_EQUATION_SOLVER="1")
        best = math.inf
        for _ in range(reps):
            t0 = time.perf_counter()
            p = subprocess.run([ccx, job], cwd=work, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               universal_newlines=True)
            best = min(best, time.perf_counter() - t0)
            if p.returncode != 0:
                raise RuntimeError("ccx %s failed (rc %d):\n%s" % (job, p.returncode, p.stdout[-2000:]))
        dat = open(os.path.join(work, job + ".dat")).read()
        rows = re.findall(r"^\s*\d+\s+(\S+)\s+(\S+)\s+(\S+)\s*$", dat, re.M)
        if not rows:
            raise RuntimeError("no displacement in %s.dat:\n%s" % (job, dat))
        return -float(rows[-1][2]), best
    finally:
        shutil.rmtree(work, ignore_errors=True)


def run_heliform(binary):
    cmd = [binary] if binary else ["cargo", "run", "--release", "-p", "heliform-nodes", "--example", "fe_dome"]
    print("# running: %s (in %s)" % (" ".join(cmd), REPO), file=sys.stderr)
    p = subprocess.run(cmd, cwd=REPO, stdout=subprocess.PIPE, universal_newlines=True)
    if p.returncode != 0:
        raise RuntimeError("heliform example failed (rc %d)" % p.returncode)
    out = []
    for line in p.stdout.splitlines():
        c = [x.strip() for x in line.strip().strip("|").split("|")]
        if len(c) == 4 and c[0].isdigit():  # | n | lumping | w_apex m | time s |
            out.append((int(c[0]), c[1], float(c[2]), float(c[3])))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--ccx", default="ccx")
    ap.add_argument("--n", default="8,16,32,64", help="union-jack divisions (default %(default)s)")
    ap.add_argument("--ref-m", default="8,16,32", help="S8R O-grid block sizes (default %(default)s)")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--heliform-bin", help="an already built fe_dome binary instead of `cargo run`")
    args = ap.parse_args()
    ccx = shutil.which(args.ccx)
    if ccx is None:
        sys.exit("CalculiX not found: apt-get install calculix-ccx, or pass --ccx PATH")
    ref = None
    print("| reference | m | elements | w_apex (m) | time (s) |")
    print("|---|---|---|---|---|")
    for m in [int(x) for x in args.ref_m.split(",")]:
        deck, _ = deck_ogrid_s8r(m)
        w, t = run_ccx(ccx, deck, "dome_s8r_%d" % m, 1)
        ref = w
        print("| CalculiX S8R O-grid | %d | %d | %.6e | %.2f |" % (m, 5 * m * m, w, t))
    print()
    rows = {}
    for n in [int(x) for x in args.n.split(",")]:
        deck, _ = deck_union_jack_s4(n)
        w, t = run_ccx(ccx, deck, "dome_s4_%d" % n, args.reps)
        rows.setdefault(n, []).append(("CalculiX S4 (quads)", w, t))
    for n, lumping, w, t in run_heliform(args.heliform_bin):
        if n in rows:
            rows[n].append(("heliform %s loads" % lumping, w, t))
    print("| n | solver | w_apex (m) | error vs S8R | time (s) |")
    print("|---|---|---|---|---|")
    for n in sorted(rows):
        for name, w, t in rows[n]:
            print("| %d | %s | %.6e | %+.2f %% | %.3f |" % (n, name, w, (w - ref) / ref * 100, t))


if __name__ == "__main__":
    main()
