//! Mesh generators for the standard shell benchmarks (MacNeal & Harder 1985 and the
//! Timoshenko plates) and a large doubly curved test shell. Used by tests, benches, examples.

use super::{Loads, Material, ShellModel};
use std::f64::consts::PI;

/// Owned mesh + supports; build a [`super::ShellModel`] from it.
#[derive(Clone, Debug)]
pub struct MeshData {
    pub nodes: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
    pub quads: Vec<[u32; 4]>,
    pub supports: Vec<(u32, [bool; 6])>,
}

impl MeshData {
    /// The shell model of this mesh and its supports.
    pub fn model<'a>(
        &'a self,
        thickness_m: f64,
        material: Material,
        loads: &'a Loads,
    ) -> ShellModel<'a> {
        ShellModel {
            nodes: &self.nodes,
            triangles: &self.triangles,
            quads: &self.quads,
            supports: &self.supports,
            thickness_m,
            material,
            loads,
            rigid_footings: &[],
            bearings: &[],
        }
    }

    /// The same nodes and supports with the elements of an `n x m` [`grid`] as its quads
    /// (no triangles): for meshes whose triangles split that grid.
    pub fn with_grid_quads(self, n: usize, m: usize) -> MeshData {
        MeshData {
            triangles: Vec::new(),
            quads: grid_quads(n, m),
            ..self
        }
    }
}

/// The quads `(i,j),(i+1,j),(i+1,j+1),(i,j+1)` of an `n x m` [`grid`], row by row (the winding
/// of its triangles).
pub fn grid_quads(n: usize, m: usize) -> Vec<[u32; 4]> {
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    (0..m)
        .flat_map(|j| (0..n).map(move |i| [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]))
        .collect()
}

/// Self-weight only.
pub fn self_weight() -> Loads {
    Loads {
        self_weight: true,
        ..Default::default()
    }
}

/// Structured grid of `(n+1) x (m+1)` nodes (index `j*(n+1)+i`) mapped by `f(i, j)`; each quad
/// `(i,j),(i+1,j),(i+1,j+1),(i,j+1)` is split along the diagonal (i,j)-(i+1,j+1), or with
/// alternating diagonals ("union jack"-like criss pattern) when `alternate`.
pub fn grid(
    n: usize,
    m: usize,
    alternate: bool,
    f: impl Fn(usize, usize) -> [f64; 3],
) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut nodes = Vec::with_capacity((n + 1) * (m + 1));
    for j in 0..=m {
        for i in 0..=n {
            nodes.push(f(i, j));
        }
    }
    let mut tris = Vec::with_capacity(2 * n * m);
    for j in 0..m {
        for i in 0..n {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if alternate && (i + j) % 2 == 1 {
                tris.push([a, b, d]);
                tris.push([b, c, d]);
            } else {
                tris.push([a, b, c]);
                tris.push([a, c, d]);
            }
        }
    }
    (nodes, tris)
}

const T: bool = true;
const F: bool = false;

fn merge(s: &mut Vec<(u32, [bool; 6])>, node: u32, f: [bool; 6]) {
    if let Some(e) = s.iter_mut().find(|e| e.0 == node) {
        for k in 0..6 {
            e.1[k] |= f[k];
        }
    } else {
        s.push((node, f));
    }
}

/// Scordelis-Lo roof quarter model, `n x n` quads (2 triangles each). Axis = y, vertical = z,
/// `x = R sin a, z = R cos a`, a in [0, 40°], y in [0, L/2] (R = 25, L = 50). Boundary
/// conditions as /work/shared/peers/scordelis_ccx.py: diaphragm y = 0: ux = uz = ry = 0;
/// symmetry y = L/2: uy = rx = rz = 0; symmetry x = 0: ux = ry = rz = 0.
/// Returns the mesh and the node at the middle of the free edge (a = 40°, y = L/2).
pub fn scordelis_lo(n: usize) -> (MeshData, u32) {
    let (r, l, phi) = (25.0, 50.0, 40f64.to_radians());
    let (nodes, triangles) = grid(n, n, false, |i, j| {
        let a = phi * i as f64 / n as f64;
        [r * a.sin(), l / 2.0 * j as f64 / n as f64, r * a.cos()]
    });
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut s = Vec::new();
    for i in 0..=n {
        merge(&mut s, id(i, 0), [T, F, T, F, T, F]);
        merge(&mut s, id(i, n), [F, T, F, T, F, T]);
    }
    for j in 0..=n {
        merge(&mut s, id(0, j), [T, F, F, F, T, T]);
    }
    (
        MeshData {
            nodes,
            triangles,
            quads: Vec::new(),
            supports: s,
        },
        id(n, n),
    )
}

/// The Scordelis-Lo roof's section and load (MacNeal & Harder 1985): t = 0.25 ft,
/// E = 4.32e8 psf, ν = 0, weight 90 psf per area of surface (as an area load, no density).
pub const SCORDELIS_LO_THICKNESS: f64 = 0.25;
pub const SCORDELIS_LO_MATERIAL: Material = Material {
    youngs_modulus_pa: 4.32e8,
    poisson_ratio: 0.0,
    density_kg_m3: 0.0,
};
pub const SCORDELIS_LO_AREA_LOAD: f64 = 90.0;

/// The Scordelis-Lo load case: the roof's weight as an area load.
pub fn scordelis_lo_loads() -> Loads {
    Loads {
        area_load_pa: SCORDELIS_LO_AREA_LOAD,
        ..Default::default()
    }
}

/// The Scordelis-Lo model of a mesh from [`scordelis_lo`] (or the same nodes split otherwise).
pub fn scordelis_lo_model<'a>(mesh: &'a MeshData, loads: &'a Loads) -> ShellModel<'a> {
    mesh.model(SCORDELIS_LO_THICKNESS, SCORDELIS_LO_MATERIAL, loads)
}

/// Pinched cylinder octant: R = 300, L = 600, axis y, y in [0, L/2], a in [0, 90°],
/// `x = R sin a, z = R cos a`. Diaphragm y = 0: ux = uz = ry = 0; symmetry y = L/2:
/// uy = rx = rz = 0; symmetry x = 0: ux = ry = rz = 0; symmetry z = 0: uz = rx = ry = 0.
/// The load point is (0, L/2, R) (returned); apply P/4 in −z there.
pub fn pinched_cylinder(n: usize) -> (MeshData, u32) {
    let (r, l) = (300.0, 600.0);
    let (nodes, triangles) = grid(n, n, false, |i, j| {
        let a = PI / 2.0 * i as f64 / n as f64;
        [r * a.sin(), l / 2.0 * j as f64 / n as f64, r * a.cos()]
    });
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut s = Vec::new();
    for i in 0..=n {
        merge(&mut s, id(i, 0), [T, F, T, F, T, F]);
        merge(&mut s, id(i, n), [F, T, F, T, F, T]);
    }
    for j in 0..=n {
        merge(&mut s, id(0, j), [T, F, F, F, T, T]);
        merge(&mut s, id(n, j), [F, F, T, T, T, F]);
    }
    (
        MeshData {
            nodes,
            triangles,
            quads: Vec::new(),
            supports: s,
        },
        id(0, n),
    )
}

/// Pinched hemisphere with an 18° hole, quarter model: R = 10, polar angle θ in [18°, 90°]
/// (i), azimuth φ in [0, 90°] (j). Symmetry y = 0 (φ = 0): uy = rx = rz = 0; symmetry x = 0
/// (φ = 90°): ux = ry = rz = 0; uz fixed at the equator node midway (φ = 45°) to remove the
/// vertical rigid translation (the loads are self-equilibrated). Returns the load nodes
/// (R,0,0) [load +x] and (0,R,0) [load −y].
pub fn pinched_hemisphere(n: usize) -> (MeshData, u32, u32) {
    let r = 10.0;
    let (t0, t1) = (18f64.to_radians(), PI / 2.0);
    let (nodes, triangles) = grid(n, n, false, |i, j| {
        let th = t0 + (t1 - t0) * i as f64 / n as f64;
        let ph = PI / 2.0 * j as f64 / n as f64;
        [
            r * th.sin() * ph.cos(),
            r * th.sin() * ph.sin(),
            r * th.cos(),
        ]
    });
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut s = Vec::new();
    for i in 0..=n {
        merge(&mut s, id(i, 0), [F, T, F, T, F, T]);
        merge(&mut s, id(i, n), [T, F, F, F, T, T]);
    }
    merge(&mut s, id(n, n / 2), [F, F, T, F, F, F]);
    (
        MeshData {
            nodes,
            triangles,
            quads: Vec::new(),
            supports: s,
        },
        id(n, 0),
        id(n, n),
    )
}

/// Square plate `a x a` in the xy plane, `n x n` quads with alternating diagonals.
/// `clamped`: uz = rx = ry = 0 on all edges, else simply supported (uz = 0). In-plane rigid
/// motion is removed at two corners. Returns the mesh and the centre node (n even).
pub fn square_plate(n: usize, a: f64, clamped: bool) -> (MeshData, u32) {
    let (nodes, triangles) = grid(n, n, true, |i, j| {
        [a * i as f64 / n as f64, a * j as f64 / n as f64, 0.0]
    });
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let e = if clamped {
        [F, F, T, T, T, F]
    } else {
        [F, F, T, F, F, F]
    };
    let mut s = Vec::new();
    for k in 0..=n {
        for node in [id(k, 0), id(k, n), id(0, k), id(n, k)] {
            merge(&mut s, node, e);
        }
    }
    merge(&mut s, id(0, 0), [T, T, F, F, F, F]);
    merge(&mut s, id(n, 0), [F, T, F, F, F, F]);
    (
        MeshData {
            nodes,
            triangles,
            quads: Vec::new(),
            supports: s,
        },
        id(n / 2, n / 2),
    )
}

/// Doubly curved shell (elliptic paraboloid) over a `span x span` square,
/// `z = rise (1 - (2x/span)^2)(1 - (2y/span)^2)`-like cap, `n x n` quads; pinned edges
/// (ux = uy = uz = 0). `(n+1)^2` nodes; n = 128 gives 16641 nodes ≈ 100k dofs.
pub fn doubly_curved_shell(n: usize, span: f64, rise: f64) -> MeshData {
    let (nodes, triangles) = grid(n, n, true, |i, j| {
        let x = span * (i as f64 / n as f64 - 0.5);
        let y = span * (j as f64 / n as f64 - 0.5);
        let z = rise * (1.0 - (2.0 * x / span).powi(2)) * (1.0 - (2.0 * y / span).powi(2));
        [x, y, z]
    });
    MeshData {
        nodes,
        triangles,
        quads: Vec::new(),
        supports: pinned_grid_boundary(n),
    }
}

/// How the quads of [`shallow_dome`]'s mapped grid become triangles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuadSplit {
    /// Alternating diagonals ("union jack"): the apex (n even) and every other vertex have 8
    /// triangles around them, the others 4.
    Alternating,
    /// The same diagonal (i,j)-(i+1,j+1) in every quad: every interior vertex has 6.
    OneDiagonal,
    /// Each quad along its shorter diagonal (as FEAnalysis splits a quad mesh).
    Shorter,
    /// Each quad into four triangles around its centre (a vertex at the mapped centre of the
    /// grid cell, lifted onto the sphere): grid vertices have 8, centres 4.
    Centre,
    /// As `Centre`, with the centre at the mean of the quad's corners (what a mesh without its
    /// surface offers: slightly inside a convex surface).
    CentreMean,
}

/// An `n x m` [`grid`]'s nodes with each quad split into four triangles around a new node at
/// the mean of its corners (appended after the grid's nodes, quad by quad, row by row).
pub fn grid_centre_split(
    n: usize,
    m: usize,
    mut nodes: Vec<[f64; 3]>,
) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut tris = Vec::with_capacity(4 * n * m);
    for j in 0..m {
        for i in 0..n {
            let q = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
            let c = nodes.len() as u32;
            nodes.push(std::array::from_fn(|k| {
                q.iter().map(|&v| nodes[v as usize][k]).sum::<f64>() / 4.0
            }));
            for k in 0..4 {
                tris.push([q[k], q[(k + 1) % 4], c]);
            }
        }
    }
    (nodes, tris)
}

/// Shallow spherical dome of `benches/peers/dome_calculix.py`: sphere radius 20 m, cap
/// half-angle 20° (plan radius 6.840 m, rise 1.206 m). An `n x n` grid on [-1, 1]² is mapped
/// onto the unit disc by `u = x sqrt(1 - y²/2)`, `v = y sqrt(1 - x²/2)`, scaled to the plan
/// radius and lifted onto the sphere (z = 0 on the rim); the quads are split with alternating
/// diagonals ("union jack"), so the apex (n even) has 8 triangles around it. Rim pinned
/// (ux = uy = uz = 0). Returns the mesh and the apex node.
pub fn shallow_dome(n: usize) -> (MeshData, u32) {
    shallow_dome_split(n, QuadSplit::Alternating)
}

/// [`shallow_dome`] with the quads split by `split`; the apex is node `(n/2, n/2)` of the grid.
pub fn shallow_dome_split(n: usize, split: QuadSplit) -> (MeshData, u32) {
    let (r, half) = (20.0f64, 20f64.to_radians());
    let (a, z0) = (r * half.sin(), r * half.cos());
    let point = |x: f64, y: f64| {
        let (u, v) = (
            x * (1.0 - y * y / 2.0).sqrt(),
            y * (1.0 - x * x / 2.0).sqrt(),
        );
        let (px, py) = (a * u, a * v);
        [px, py, (r * r - px * px - py * py).sqrt() - z0]
    };
    let at = |i: f64| -1.0 + 2.0 * i / n as f64;
    let (mut nodes, mut triangles) = grid(n, n, split == QuadSplit::Alternating, |i, j| {
        point(at(i as f64), at(j as f64))
    });
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    match split {
        QuadSplit::Alternating | QuadSplit::OneDiagonal => {}
        QuadSplit::CentreMean => (nodes, triangles) = grid_centre_split(n, n, nodes),
        QuadSplit::Shorter | QuadSplit::Centre => {
            triangles.clear();
            for j in 0..n {
                for i in 0..n {
                    let q = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
                    let d2 = |a: u32, b: u32| {
                        let (p, s) = (nodes[a as usize], nodes[b as usize]);
                        (0..3).map(|k| (p[k] - s[k]).powi(2)).sum::<f64>()
                    };
                    if split == QuadSplit::Centre {
                        let c = nodes.len() as u32;
                        nodes.push(point(at(i as f64 + 0.5), at(j as f64 + 0.5)));
                        for k in 0..4 {
                            triangles.push([q[k], q[(k + 1) % 4], c]);
                        }
                    } else if d2(q[1], q[3]) < d2(q[0], q[2]) {
                        triangles.push([q[1], q[2], q[3]]);
                        triangles.push([q[3], q[0], q[1]]);
                    } else {
                        triangles.push([q[0], q[1], q[2]]);
                        triangles.push([q[2], q[3], q[0]]);
                    }
                }
            }
        }
    }
    (
        MeshData {
            nodes,
            triangles,
            quads: Vec::new(),
            supports: pinned_grid_boundary(n),
        },
        id(n / 2, n / 2),
    )
}

/// MacNeal & Harder's (1985) twisted beam: length 12, width 1.1, twisted 90° from root to tip,
/// `n` elements along and `m` across (12 x 2 in the paper), as quads of a [`grid`] (i along
/// the length, j across); at x the width is along `(0, cos φ, sin φ)`, φ = 90° x / 12. Root
/// (x = 0) clamped. Returns the mesh and the tip nodes (j = 0..=m).
pub fn twisted_beam(n: usize, m: usize) -> (MeshData, Vec<u32>) {
    let (l, w) = (12.0, 1.1);
    let (nodes, _) = grid(n, m, false, |i, j| {
        let x = l * i as f64 / n as f64;
        let phi = PI / 2.0 * x / l;
        let s = w * (j as f64 / m as f64 - 0.5);
        [x, s * phi.cos(), s * phi.sin()]
    });
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let supports = (0..=m).map(|j| (id(0, j), [T; 6])).collect();
    (
        MeshData {
            nodes,
            triangles: Vec::new(),
            quads: grid_quads(n, m),
            supports,
        },
        (0..=m).map(|j| id(n, j)).collect(),
    )
}

/// Material and thickness of [`shallow_dome`], as in `benches/peers/dome_calculix.py`.
pub const SHALLOW_DOME_MATERIAL: Material = Material {
    youngs_modulus_pa: 30e9,
    poisson_ratio: 0.2,
    density_kg_m3: 2500.0,
};
pub const SHALLOW_DOME_THICKNESS_M: f64 = 0.05;

/// Pins (ux = uy = uz = 0) on the boundary of an `n x n` [`grid`].
fn pinned_grid_boundary(n: usize) -> Vec<(u32, [bool; 6])> {
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut s = Vec::new();
    for k in 0..=n {
        for node in [id(k, 0), id(k, n), id(0, k), id(n, k)] {
            merge(&mut s, node, [T, T, T, F, F, F]);
        }
    }
    s
}

/// Splits vertex `(i, j)` of an `n x n` [`grid`] mesh (interior, `0 < i, j < n`) into two
/// vertices `gap_ratio` times the grid edge to `(i - 1, j)` apart, joined by two needle
/// triangles (one edge `gap_ratio` of the others) along the grid line j: the triangles around
/// the vertex on the side of row `j - 1` move to the new vertex (appended last), and the needles
/// `[(i-1, j), v, v']` and `[v, (i+1, j), v']` (winding of the grid) fill the gap. Merging the
/// two vertices gives the original mesh back. Returns the mesh and the needles' indices.
pub fn split_grid_vertex(
    mesh: &MeshData,
    n: usize,
    (i, j): (usize, usize),
    gap_ratio: f64,
) -> (MeshData, [usize; 2]) {
    assert!(0 < i && i < n && 0 < j && j < n, "interior vertex");
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let (v, left, right, below) = (id(i, j), id(i - 1, j), id(i + 1, j), id(i, j - 1));
    let p = |k: u32| mesh.nodes[k as usize];
    let (pv, pl, pb) = (p(v), p(left), p(below));
    let h = (0..3).map(|k| (pv[k] - pl[k]).powi(2)).sum::<f64>().sqrt();
    let down: Vec<f64> = (0..3).map(|k| pb[k] - pv[k]).collect();
    let dn = down.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut nodes = mesh.nodes.clone();
    let w = nodes.len() as u32;
    nodes.push(std::array::from_fn(|k| {
        pv[k] + gap_ratio * h * down[k] / dn
    }));
    // A triangle at v lies below the grid line j when its other vertices are in rows <= j,
    // one of them in row j - 1.
    let row = |k: u32| k as usize / (n + 1);
    let mut triangles = mesh.triangles.clone();
    for t in triangles.iter_mut().filter(|t| t.contains(&v)) {
        if t.iter().all(|&k| row(k) <= j) && t.iter().any(|&k| row(k) + 1 == j) {
            t.iter_mut().filter(|k| **k == v).for_each(|k| *k = w);
        }
    }
    // The grid winds counter-clockwise seen from +z in index space: left -> v -> (above) for
    // the triangles above; the needles, below the line, wind left -> w -> v and v -> w -> right.
    let needles = [triangles.len(), triangles.len() + 1];
    triangles.push([left, w, v]);
    triangles.push([v, w, right]);
    let mut supports = mesh.supports.clone();
    if let Some(&(_, f)) = mesh.supports.iter().find(|s| s.0 == v) {
        supports.push((w, f));
    }
    (
        MeshData {
            nodes,
            triangles,
            quads: Vec::new(),
            supports,
        },
        needles,
    )
}
