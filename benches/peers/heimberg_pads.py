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
`--stress-sampling face_centres | recovered_vertices | recovered_gauss_points` (FEAnalysis `stress_sampling`);
`--quad-element flat | curved` (FEAnalysis `quad_element`);
`--hold each_vertex | rigid_footing | bearing` (FEAnalysis `support_pad`), `--bearing-stiffness`
(`pad_bearing_stiffness_n_m3`, N/m3).
Printed per mesh: vertices, pad vertices (and per pad, min-max), max displacement, max von Mises and
max von Mises outside the support zones (the shell within --radius + --exclusion of a support: the
recovered vertex field at the vertices outside and where the edges leave a zone, or the faces with
no vertex in a zone), the change from the previous mesh, and where that stress is: its distance in
plan from the nearest support and whether it is on the free edge (on a boundary edge; a face centre
within 0.75 of the mesh edge of one).

Experiments on the pads' discretisation (the held vertices given to FEAnalysis as point supports,
the stress outside the same zones then taken by this script from the exported recovered field on
the quads' edges): `--hold-first-pads` holds at every level the region the first (form) mesh's pads
hold, so the held region is the same at every mesh; `--pad-rule faces` holds every vertex of the
faces whose centre is within --radius; `--snap-pads` moves the vertex nearest each pad circle's
crossing of an edge onto the circle before the analysis.
"""
import argparse
import json
import os
import re
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
HELIFORM = os.path.join(ROOT, "target", "release", "heliform")
# The binary run, `--binary` or the build's (a list so that main can set it).
BINARY = [HELIFORM]


def run(graph, out, sets=()):
    """The scalar and short list outputs of the graph's nodes, as `node.port`."""
    report = os.path.join(out, "report.json")
    args = [BINARY[0], "run", graph, "--out", out, "--report", report, "-q"]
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


def spline_second_derivatives(y):
    """Second derivatives of the not-a-knot cubic spline through y at the knots 0, 1, ..., n - 1
    (de Boor 2001, ch. IV): the third derivative continuous at the second and the last but one knot.
    With unit spacing those rows reduce to 6 M_1 = r_1 and 6 M_(n-2) = r_(n-2), and the rest is the
    tridiagonal M_(i-1) + 4 M_i + M_(i+1) = r_i, r_i = 6 (y_(i+1) - 2 y_i + y_(i-1))."""
    n = len(y)
    if n < 4:
        raise SystemExit("the spline surface needs at least 4 vertices along each grid line")
    r = [0.0] + [6.0 * (y[i + 1] - 2.0 * y[i] + y[i - 1]) for i in range(1, n - 1)] + [0.0]
    m = [0.0] * n
    m[1], m[n - 2] = r[1] / 6.0, r[n - 2] / 6.0
    # the interior rows 2 .. n-3 by the Thomas algorithm, M_1 and M_(n-2) known
    lo, hi = 2, n - 3
    if lo <= hi:
        rhs = [r[i] for i in range(lo, hi + 1)]
        rhs[0] -= m[1]
        rhs[-1] -= m[n - 2]
        c, d = [0.0] * len(rhs), [0.0] * len(rhs)
        for i, b in enumerate(rhs):
            denom = 4.0 - (c[i - 1] if i else 0.0)
            c[i] = 1.0 / denom
            d[i] = (b - (d[i - 1] if i else 0.0)) / denom
        for i in range(len(rhs) - 1, -1, -1):
            m[lo + i] = d[i] - (c[i] * m[lo + i + 1] if i < len(rhs) - 1 else 0.0)
    m[0] = 2.0 * m[1] - m[2]
    m[n - 1] = 2.0 * m[n - 2] - m[n - 3]
    return m


def spline_samples(y, k):
    """The spline through y (unit knots) at the parameters a / k, a = 0 .. (n - 1) k."""
    m = spline_second_derivatives(y)
    out = []
    for a in range((len(y) - 1) * k + 1):
        i = min(a // k, len(y) - 2)
        s = (a - i * k) / k
        out.append((1 - s) * y[i] + s * y[i + 1]
                   + ((1 - s) ** 3 - (1 - s)) * m[i] / 6.0 + (s ** 3 - s) * m[i + 1] / 6.0)
    return out


def grid_columns(verts, faces):
    """The vertices per grid row of a structured quad grid numbered row by row (Topology's quad
    pattern on a rectangle), checked on every face."""
    nx = faces[0][3] - faces[0][0]
    if nx < 2 or len(verts) % nx:
        raise SystemExit("--surface spline needs the form mesh as a structured grid")
    for f in faces:
        a = f[0]
        if len(f) != 4 or f[1] != a + 1 or f[2] != a + nx + 1 or f[3] != a + nx:
            raise SystemExit("--surface spline needs the form mesh as a structured grid")
    return nx


def onto_spline(verts, faces, k, new_verts, new_faces):
    """The refined mesh's vertices moved onto the bicubic (tensor-product not-a-knot) spline surface
    through the form mesh's vertices: a smooth shell through the form, the same at every k, where the
    bilinear patches keep the form's kinks at its edges. The form's own vertices do not move."""
    nx = grid_columns(verts, faces)
    ny = len(verts) // nx
    # along the rows, then along the columns of the fine lattice
    rows = [[spline_samples([verts[j * nx + i][c] for i in range(nx)], k) for c in range(3)] for j in range(ny)]
    fine_nx = (nx - 1) * k + 1
    lattice = {}
    for a in range(fine_nx):
        cols = [spline_samples([rows[j][c][a] for j in range(ny)], k) for c in range(3)]
        for b in range((ny - 1) * k + 1):
            lattice[(a, b)] = [cols[c][b] for c in range(3)]
    out = [list(p) for p in new_verts]
    # each refined face is cell (i, j) of its form face's k x k split, in refine's order
    for n, f in enumerate(faces):
        a0, b0 = (f[0] % nx) * k, (f[0] // nx) * k
        for j in range(k):
            for i in range(k):
                q = new_faces[n * k * k + j * k + i]
                for (di, dj), vert in zip(((0, 0), (1, 0), (1, 1), (0, 1)), q):
                    out[vert] = lattice[(a0 + i + di, b0 + j + dj)]
    return out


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


def within(verts, face, centres, radius):
    """Whether the face's centre (its corners' mean) is within `radius` of one of `centres`."""
    m = [sum(verts[i][x] for i in face) / len(face) for x in range(3)]
    return any(sum((m[x] - verts[c][x]) ** 2 for x in range(3)) <= radius ** 2 for c in centres)


def zone_max(verts, faces, field, centres, radius):
    """With --hold-first-pads: the largest of the vertex field outside the balls of `radius` around
    the form's supports, at the vertices and where the faces' edges leave a ball (interpolated),
    as FEAnalysis takes it around its own supports (here on the quads' edges, not their diagonals),
    so that every level's zone is the same."""
    def inside(p):
        return [c for c in centres if sum((p[x] - verts[c][x]) ** 2 for x in range(3)) <= radius ** 2]
    zone = [inside(p) for p in verts]
    best = max(field[i] for i in range(len(verts)) if not zone[i])
    for e in {(min(a, b), max(a, b)) for f in faces for a, b in zip(f, f[1:] + f[:1])}:
        a, b = e
        if bool(zone[a]) == bool(zone[b]):
            continue
        pa, pb = verts[a], verts[b]
        d = [pb[x] - pa[x] for x in range(3)]
        for c in set(zone[a]) | set(zone[b]):
            r = [pa[x] - verts[c][x] for x in range(3)]
            dd, rd, rr = sum(x * x for x in d), sum(r[x] * d[x] for x in range(3)), sum(x * x for x in r)
            disc = rd * rd - dd * (rr - radius * radius)
            for s in ((-rd - disc ** 0.5) / dd, (-rd + disc ** 0.5) / dd) if disc >= 0 else ():
                q = [pa[x] + s * d[x] for x in range(3)]
                if 0 < s < 1 and not inside([q[x] + 1e-9 * (d[x] if zone[a] else -d[x]) for x in range(3)]):
                    best = max(best, (1 - s) * field[a] + s * field[b])
    return best


def ply_vertex_field(path, name):
    """One double vertex property of a binary little-endian PLY as MeshExport writes it."""
    import struct
    data = open(path, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    props, count, in_vertex = [], 0, False
    for line in data[:end].decode().splitlines():
        w = line.split()
        if w[:2] == ["element", "vertex"]:
            count, in_vertex = int(w[2]), True
        elif w[:1] == ["element"]:
            in_vertex = False
        elif in_vertex and w[:2] == ["property", "double"]:
            props.append(w[2])
    k, n = props.index(name), len(props)
    values = struct.unpack_from(f"<{count * n}d", data, end)
    return [values[i * n + k] for i in range(count)]


def snap_pads(verts, faces, centres, radius):
    """The mesh with the pads' outlines resolved: where an edge crosses a pad's circle (sphere of
    `radius` around a support), its end nearer the crossing is moved onto it (along the edge, so it
    stays on the faceted surface; each vertex once, the shortest moves first), so the held vertices'
    outline lies on the circle at every mesh."""
    out = [list(p) for p in verts]
    r = radius * (1 - 1e-9)
    moves = []
    for a, b in {(min(a, b), max(a, b)) for f in faces for a, b in zip(f, f[1:] + f[:1])}:
        for c in centres:
            da = sum((verts[a][x] - verts[c][x]) ** 2 for x in range(3)) ** 0.5
            db = sum((verts[b][x] - verts[c][x]) ** 2 for x in range(3)) ** 0.5
            if (da <= radius) == (db <= radius):
                continue
            pa, pb = verts[a], verts[b]
            d = [pb[x] - pa[x] for x in range(3)]
            q = [pa[x] - verts[c][x] for x in range(3)]
            dd, qd, qq = sum(x * x for x in d), sum(q[x] * d[x] for x in range(3)), sum(x * x for x in q)
            root = max(qd * qd - dd * (qq - r * r), 0.0) ** 0.5
            t = [t for t in ((-qd - root) / dd, (-qd + root) / dd) if 0 <= t <= 1]
            if not t:
                continue
            point = [pa[x] + t[0] * d[x] for x in range(3)]
            v, length = (a, t[0]) if t[0] < 0.5 else (b, 1 - t[0])
            moves.append((length * dd ** 0.5, v, point))
    moved = set()
    for _, v, point in sorted(moves):
        if v not in moved and v not in centres:
            out[v] = point
            moved.add(v)
    return out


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
    ap.add_argument("--hold", default="each_vertex", choices=["each_vertex", "rigid_footing", "bearing"],
                    help="FEAnalysis support_pad")
    ap.add_argument("--bearing-stiffness", type=float, default=None,
                    help="pad_bearing_stiffness_n_m3 with --hold bearing (default: FEAnalysis's)")
    ap.add_argument("--engine", default="heliform", choices=["heliform", "calculix"])
    ap.add_argument("--quad-split", default="shorter_diagonal", choices=["shorter_diagonal", "centre", "quad4"],
                    help="FEAnalysis quad_split (quad4: MITC4 quads; with --engine calculix, S4 quads)")
    ap.add_argument("--levels", default="1,2,4", help="quad splits k (k x k per quad of the form)")
    ap.add_argument("--stress-sampling", default="recovered_vertices",
                    choices=["face_centres", "recovered_vertices", "recovered_gauss_points"],
                    help="FEAnalysis stress_sampling")
    ap.add_argument("--quad-element", default="flat", choices=["flat", "curved"], help="FEAnalysis quad_element")
    ap.add_argument("--hold-first-pads", action="store_true",
                    help="hold at every level the region the first level's pads hold (its pad vertices, the edges "
                         "and faces between them) as point supports, so the held region is the same at every mesh: "
                         "the element's convergence without the pads' discretisation")
    ap.add_argument("--pad-rule", default="vertices", choices=["vertices", "faces"],
                    help="vertices: FEAnalysis's pads (the vertices within --radius); faces: every vertex of the "
                         "faces whose centre is within --radius of a support, held as point supports")
    ap.add_argument("--snap-pads", action="store_true",
                    help="move the vertices nearest each pad's circle onto it (snap_pads) before the analysis")
    ap.add_argument("--fe-param", action="append", default=[], metavar="NAME=JSON",
                    help="any other FEAnalysis param, e.g. drilling_alpha=0.1 (repeatable)")
    ap.add_argument("--surface", default="bilinear", choices=["bilinear", "spline"],
                    help="the refined meshes' points on each form quad's bilinear patch (the faceted form, its "
                         "kinks kept at every mesh) or on the bicubic spline surface through the form's vertices "
                         "(a smooth shell through the same points)")
    ap.add_argument("--binary", default=HELIFORM,
                    help="the heliform binary to run (a copy of an earlier build, to compare two)")
    ap.add_argument("--out", default="/tmp/heimberg_pads")
    a = ap.parse_args()
    BINARY[0] = os.path.abspath(a.binary)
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
    if a.bearing_stiffness is not None:
        fe_params["pad_bearing_stiffness_n_m3"] = a.bearing_stiffness
    fe_params["stress_exclusion_radius_m"] = a.exclusion
    fe_params["engine"] = a.engine
    fe_params["quad_split"] = a.quad_split
    fe_params["stress_sampling"] = a.stress_sampling
    fe_params["quad_element"] = a.quad_element
    for item in a.fe_param:
        name, _, value = item.partition("=")
        fe_params[name] = json.loads(value)
    print(f"engine {a.engine}; form found at {a.form_edge} m; pads of radius {a.radius} m, {a.hold}"
          f"{f' (k_s {a.bearing_stiffness:g} N/m3)' if a.bearing_stiffness else ''}; "
          f"stress outside {a.exclusion} m of the pads, sampled at {a.stress_sampling}; {a.quad_split}, "
          f"{a.quad_element} quad; {a.surface} surface{'; the first level pads held at every level' if a.hold_first_pads else ''}")
    print("| mesh edge | vertices | pad vertices | per pad | max displacement | change | max von Mises | "
          "max von Mises outside the support zones | change | where: from a support in plan | on the free edge |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    previous = None
    first_pads = None
    for k in [int(x) for x in a.levels.split(",")]:
        v, f, origin = refine(verts, faces, k)
        if a.surface == "spline":
            v = onto_spline(verts, faces, k, v, f)
        if a.snap_pads:
            v = snap_pads(v, f, held, a.radius)
        if a.pad_rule == "faces":
            region = sorted(set(held) | {i for q in f if within(v, q, held, a.radius) for i in q})
            graph_supports = {"type": "Supports", "params": {"rules": [{"fix": "pinned", "select": {"indices": region}}]}}
            level_params = dict(fe_params, support_pad_radius_m=0.0,
                                stress_exclusion_radius_m=a.radius + a.exclusion)
        elif a.hold_first_pads and first_pads is not None:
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
        explicit = a.hold_first_pads or a.pad_rule == "faces"
        if explicit:
            graph["nodes"]["export"] = {"type": "MeshExport", "params": {"path": f"fe{k}.ply"}}
            graph["links"].append(["fe.mesh", "export.mesh"])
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
            tol = 0.75 * h if a.stress_sampling == "face_centres" else 1e-3
            return f"{plan:.2f} m | {'yes' if near < tol else 'no'}"

        pads = {}
        for x in r.get("fe.reactions") or []:
            if isinstance(x, dict):
                pads[x["vertex"]] = x
        if a.hold_first_pads and first_pads is None:
            if k != 1:
                raise SystemExit("--hold-first-pads needs the first level 1 (the form mesh itself)")
            first_pads = list(pads)
        per_pad = per_pad_counts(v, held, list(pads)) if (graph_supports is supports or a.pad_rule == "faces") and a.hold != "bearing" else "-"
        d, s, so = r["fe.max_displacement_m"], r["fe.max_von_mises_pa"], r["fe.max_von_mises_outside_supports_pa"]
        if explicit:
            field = ply_vertex_field(os.path.join(a.out, f"fe{k}.ply"), "recovered_von_mises_max_pa")
            so = zone_max(v, f, field, held, a.radius + a.exclusion)
        change = lambda x, y: "" if previous is None else f"{100 * (x / y - 1):+.2f} %"
        print(f"| {a.form_edge / k:g} m | {len(v)} | {r['fe.pad_vertices']:.0f} | {per_pad} | {d:.5f} m | "
              f"{change(d, previous[0]) if previous else ''} | {s / 1e6:.2f} MPa | {so / 1e6:.2f} MPa | "
              f"{change(so, previous[1]) if previous else ''} | {where(r, v, f, a.form_edge / k)} |")
        previous = (d, so)


if __name__ == "__main__":
    main()
