#!/usr/bin/env python3
"""Mesh convergence of the Heimberg base case on pad supports: the FE analysis alone on one form.

    cargo build --release --locked --bin heliform
    python3 benches/peers/heimberg_pads.py [--form-edge 1.0] [--radius 1.5] [--out /tmp/heimberg_pads]

Not part of CI. Python 3 standard library only.

Why a script: re-running examples/heimberg_fe.json with another `mesh.edge_length_m` finds the form
again on the new mesh (the hanging net's springs are per edge), so the shell itself changes with the
mesh. Here the base form is found once (the example's Footprint, Topology at --form-edge, Supports and
form_base Relax, exported to OBJ), then each of its quads is split bilinearly into k x k quads (k = 1,
2, 4: the same shell, the points on each quad's bilinear patch), and each mesh is analysed with the
example's fe_base params on its 10 supports (the example's, pinned) with pads of --radius.
`--engine calculix` solves each mesh with CalculiX instead (S6 shells on the same triangles; S4 on the
quads with `--quad-split quad4`);
`--quad-split quad4` with MITC4 quads instead of two triangles per quad.
`--stress-sampling face_centres | recovered_vertices` (FEAnalysis `stress_sampling`).
Printed per mesh: vertices, pad vertices, max displacement, max von Mises and max von Mises outside
the support zones (vertices, or faces with a vertex, in a pad or within --exclusion of one), the change
from the previous mesh, and where that stress is: its distance in plan from the nearest support and
whether it is on the free edge (a boundary vertex; a face centre within 0.75 of the mesh edge of one).
"""
import argparse
import json
import os
import re
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
HELIFORM = os.path.join(ROOT, "target", "release", "heliform")


def run(graph, out, sets=()):
    """The scalar and short list outputs of the graph's nodes, as `node.port`."""
    report = os.path.join(out, "report.json")
    args = [HELIFORM, "run", graph, "--out", out, "--report", report, "-q"]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True, capture_output=True, text=True)
    nodes = json.load(open(report))["runs"][0]["nodes"]
    return {f"{n}.{k}": v for n, r in nodes.items() for k, v in (r.get("outputs") or {}).items()
            if isinstance(v, (int, float, list))}


def boundary_edges(faces):
    """Edges of one face only."""
    count = {}
    for f in faces:
        for a, b in zip(f, f[1:] + f[:1]):
            key = (min(a, b), max(a, b))
            count[key] = count.get(key, 0) + 1
    return [e for e, c in count.items() if c == 1]


def to_segment(p, a, b):
    """Distance from point p to the segment a-b."""
    d = [b[c] - a[c] for c in range(3)]
    dd = sum(x * x for x in d)
    s = 0.0 if dd == 0 else max(0.0, min(1.0, sum((p[c] - a[c]) * d[c] for c in range(3)) / dd))
    return sum((p[c] - a[c] - s * d[c]) ** 2 for c in range(3)) ** 0.5


def read_obj(path):
    verts, faces = [], []
    for line in open(path):
        p = line.split()
        if p and p[0] == "v":
            verts.append([float(x) for x in p[1:4]])
        elif p and p[0] == "f":
            faces.append([int(x.split("/")[0]) - 1 for x in p[1:]])
    return verts, faces


def refine(verts, faces, k):
    """Each quad into k x k quads on its bilinear patch; shared edge points made once. Also per
    new vertex where it lies on the form mesh: ("v", i) its vertex i, ("e", a, b) on its edge a-b,
    ("f", n) inside its face n."""
    out = [list(v) for v in verts]
    origin = [("v", i) for i in range(len(verts))]
    index = {}

    def point(f, i, j):
        # corners of the quad: (0,0) f0, (k,0) f1, (k,k) f2, (0,k) f3
        corner = {(0, 0): f[0], (k, 0): f[1], (k, k): f[2], (0, k): f[3]}
        if (i, j) in corner:
            return corner[(i, j)]
        s, t = i / k, j / k
        p = [(1 - s) * (1 - t) * verts[f[0]][c] + s * (1 - t) * verts[f[1]][c]
             + s * t * verts[f[2]][c] + (1 - s) * t * verts[f[3]][c] for c in range(3)]
        # an edge point is keyed by its edge and its position along it, so neighbours share it
        if i in (0, k) or j in (0, k):
            if j == 0:
                a, b, u = f[0], f[1], i
            elif i == k:
                a, b, u = f[1], f[2], j
            elif j == k:
                a, b, u = f[3], f[2], i
            else:
                a, b, u = f[0], f[3], j
            key = (a, b, u) if a < b else (b, a, k - u)
            where = ("e", min(a, b), max(a, b))
        else:
            key = (id(f), i, j)
            where = ("f", faces_index[id(f)])
        if key not in index:
            index[key] = len(out)
            out.append(p)
            origin.append(where)
        return index[key]

    faces_index = {id(f): n for n, f in enumerate(faces)}
    new_faces = []
    for f in faces:
        if len(f) != 4:
            raise SystemExit("the form mesh must be all quads")
        for j in range(k):
            for i in range(k):
                new_faces.append([point(f, i, j), point(f, i + 1, j), point(f, i + 1, j + 1), point(f, i, j + 1)])
    return out, new_faces, origin


def held_region(faces, held, origin):
    """The new vertices in the region the form mesh's `held` vertices hold: those vertices, the
    points of edges between two of them and of faces all of whose corners they are (what the
    form mesh's elements hold there, since their displacement is fixed along a held edge)."""
    held = set(held)
    def inside(o):
        if o[0] == "v":
            return o[1] in held
        if o[0] == "e":
            return o[1] in held and o[2] in held
        return all(v in held for v in faces[o[1]])
    return [i for i, o in enumerate(origin) if inside(o)]


def per_pad_counts(verts, centres, held):
    """The held vertices per support (each with its nearest support), as min-max."""
    count = {c: 0 for c in centres}
    for i in held:
        c = min(centres, key=lambda c: sum((verts[i][x] - verts[c][x]) ** 2 for x in range(3)))
        count[c] += 1
    return f"{min(count.values())}-{max(count.values())}"


def write_obj(path, verts, faces):
    with open(path, "w") as o:
        for v in verts:
            o.write("v {:.12e} {:.12e} {:.12e}\n".format(*v))
        for f in faces:
            o.write("f " + " ".join(str(i + 1) for i in f) + "\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--form-edge", type=float, default=1.0)
    ap.add_argument("--radius", type=float, default=1.5)
    ap.add_argument("--exclusion", type=float, default=0.0, help="stress_exclusion_radius_m")
    ap.add_argument("--hold", default="each_vertex", choices=["each_vertex", "rigid_footing"])
    ap.add_argument("--engine", default="heliform", choices=["heliform", "calculix"])
    ap.add_argument("--quad-split", default="shorter_diagonal", choices=["shorter_diagonal", "centre", "quad4"],
                    help="FEAnalysis quad_split (quad4: MITC4 quads; with --engine calculix, S4 quads)")
    ap.add_argument("--levels", default="1,2,4", help="quad splits k (k x k per quad of the form)")
    ap.add_argument("--stress-sampling", default="recovered_vertices",
                    choices=["face_centres", "recovered_vertices"], help="FEAnalysis stress_sampling")
    ap.add_argument("--quad-element", default="flat", choices=["flat", "curved"], help="FEAnalysis quad_element")
    ap.add_argument("--hold-first-pads", action="store_true",
                    help="hold at every level the region the first level's pads hold (its pad vertices, the edges "
                         "and faces between them) as point supports, so the held region is the same at every mesh: "
                         "the element's convergence without the pads' discretisation")
    ap.add_argument("--out", default="/tmp/heimberg_pads")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    example = json.load(open(os.path.join(ROOT, "examples", "heimberg_fe.json")))["nodes"]
    form = {
        "heliform": 1,
        "nodes": {k: example[k] for k in ("footprint", "mesh", "supports", "form_base")},
        "links": [["footprint.footprint", "mesh.footprint"], ["mesh.mesh", "form_base.mesh"],
                  ["mesh.mesh", "supports.mesh"], ["supports.supports", "form_base.supports"],
                  ["form_base.mesh", "export.mesh"]],
    }
    form["nodes"]["mesh"]["params"]["edge_length_m"] = a.form_edge
    form["nodes"]["export"] = {"type": "MeshExport", "params": {"path": "form.obj"}}
    form_graph = os.path.join(a.out, "form.json")
    json.dump(form, open(form_graph, "w"))
    run(form_graph, a.out)
    verts, faces = read_obj(os.path.join(a.out, "form.obj"))
    # The supports are the vertices the relaxation held on the ground (the free ones rise); by
    # index, since the outline of the form has other corners than the flat mesh's.
    held = [i for i, p in enumerate(verts) if abs(p[2]) < 1e-9]
    if len(held) != 10:
        raise SystemExit(f"expected the 10 supports on the ground, found {len(held)}")
    supports = {"type": "Supports", "params": {"rules": [{"fix": "pinned", "select": {"indices": held}}]}}
    fe_params = dict(example["fe_base"]["params"])
    fe_params["support_pad_radius_m"] = a.radius
    fe_params["support_pad"] = a.hold
    fe_params["stress_exclusion_radius_m"] = a.exclusion
    fe_params["engine"] = a.engine
    fe_params["quad_split"] = a.quad_split
    fe_params["stress_sampling"] = a.stress_sampling
    fe_params["quad_element"] = a.quad_element
    print(f"engine {a.engine}; form found at {a.form_edge} m; pads of radius {a.radius} m, {a.hold}; "
          f"stress outside {a.exclusion} m of the pads, sampled at {a.stress_sampling}; {a.quad_split}, "
          f"{a.quad_element} quad{'; the first level pads held at every level' if a.hold_first_pads else ''}")
    print("| mesh edge | vertices | pad vertices | per pad | max displacement | change | max von Mises | "
          "max von Mises outside the support zones | change | where: from a support in plan | on the free edge |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    previous = None
    first_pads = None
    for k in [int(x) for x in a.levels.split(",")]:
        v, f, origin = refine(verts, faces, k)
        if a.hold_first_pads and first_pads is not None:
            region = held_region(faces, first_pads, origin)
            graph_supports = {"type": "Supports", "params": {"rules": [{"fix": "pinned", "select": {"indices": region}}]}}
            # the region as given (no pads); the stress zones then reach `--radius + --exclusion` from it
            level_params = dict(fe_params, support_pad_radius_m=0.0,
                                stress_exclusion_radius_m=a.radius + a.exclusion)
        else:
            graph_supports = supports
            level_params = fe_params
        write_obj(os.path.join(a.out, f"mesh{k}.obj"), v, f)
        graph = {
            "heliform": 1,
            "nodes": {
                "import": {"type": "MeshImport", "params": {"path": f"mesh{k}.obj"}},
                "supports": graph_supports,
                "fe": {"type": "FEAnalysis", "params": level_params},
            },
            "links": [["import.mesh", "supports.mesh"], ["import.mesh", "fe.mesh"],
                      ["supports.supports", "fe.supports"]],
        }
        path = os.path.join(a.out, f"fe{k}.json")
        json.dump(graph, open(path, "w"))
        r = run(path, a.out)

        def where(r, v, f, h):
            at = r.get("fe.max_von_mises_outside_supports_at") or []
            if len(at) != 3:
                return "- | -"
            plan = min(((at[0] - v[i][0]) ** 2 + (at[1] - v[i][1]) ** 2) ** 0.5 for i in held)
            near = min(to_segment(at, v[e[0]], v[e[1]]) for e in boundary_edges(f))
            # a point on the edge (a vertex or where an edge leaves a zone), or a face centre in a face on it
            tol = 1e-3 if a.stress_sampling == "recovered_vertices" else 0.75 * h
            return f"{plan:.2f} m | {'yes' if near < tol else 'no'}"

        pads = {}
        for x in r.get("fe.reactions") or []:
            if isinstance(x, dict):
                pads[x["vertex"]] = x
        if a.hold_first_pads and first_pads is None:
            if k != 1:
                raise SystemExit("--hold-first-pads needs the first level 1 (the form mesh itself)")
            first_pads = list(pads)
        per_pad = per_pad_counts(v, held, list(pads)) if graph_supports is supports else "-"
        d, s, so = r["fe.max_displacement_m"], r["fe.max_von_mises_pa"], r["fe.max_von_mises_outside_supports_pa"]
        change = lambda x, y: "" if previous is None else f"{100 * (x / y - 1):+.2f} %"
        print(f"| {a.form_edge / k:g} m | {len(v)} | {r['fe.pad_vertices']:.0f} | {per_pad} | {d:.5f} m | "
              f"{change(d, previous[0]) if previous else ''} | {s / 1e6:.2f} MPa | {so / 1e6:.2f} MPa | "
              f"{change(so, previous[1]) if previous else ''} | {where(r, v, f, a.form_edge / k)} |")
        previous = (d, so)


if __name__ == "__main__":
    main()
