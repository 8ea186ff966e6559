//! Flat-facet shell triangle: DKT plate bending + Allman membrane with drilling rotations.
//!
//! Local element frame: origin at vertex 1, `e1` along edge 1->2, `e3` = unit normal
//! `(p2-p1) x (p3-p1)`, `e2 = e3 x e1`. Local dof order per node is `[u, v, w, θx, θy, θz]`,
//! i.e. the same layout as the global `[ux, uy, uz, rx, ry, rz]`, so the element rotation is
//! the block-diagonal repetition of the 3x3 frame matrix.

/// 3x3 rotation (rows = local axes expressed in global coordinates).
pub(crate) type Frame = [[f64; 3]; 3];

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub(crate) fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// Geometry of one triangle in its local frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LocalTriangle {
    pub frame: Frame,
    /// local 2-D vertex coordinates (m); vertex 1 at the origin, vertex 2 on +x, y3 > 0.
    pub xy: [[f64; 2]; 3],
    pub area_m2: f64,
}

/// Returns `None` for a degenerate (zero-area or non-finite) triangle.
pub(crate) fn local_triangle(p: [[f64; 3]; 3]) -> Option<LocalTriangle> {
    let a = sub(p[1], p[0]);
    let b = sub(p[2], p[0]);
    let n = cross(a, b);
    let two_area = norm(n);
    let la = norm(a);
    // Relative degeneracy test: 2A compared to the product of two edge lengths.
    let scale = la * norm(b);
    if !(two_area.is_finite() && scale.is_finite()) || two_area <= 1e-12 * scale || la == 0.0 {
        return None;
    }
    let e1 = [a[0] / la, a[1] / la, a[2] / la];
    let e3 = [n[0] / two_area, n[1] / two_area, n[2] / two_area];
    let e2 = cross(e3, e1);
    let frame = [e1, e2, e3];
    let xy = [[0.0, 0.0], [la, 0.0], [dot(b, e1), dot(b, e2)]];
    Some(LocalTriangle {
        frame,
        xy,
        area_m2: 0.5 * two_area,
    })
}

/// Plane-stress constitutive matrix `E/(1-ν²) [[1,ν,0],[ν,1,0],[0,0,(1-ν)/2]]` (Pa).
pub(crate) fn plane_stress(e: f64, nu: f64) -> [[f64; 3]; 3] {
    let c = e / (1.0 - nu * nu);
    [
        [c, c * nu, 0.0],
        [c * nu, c, 0.0],
        [0.0, 0.0, c * (1.0 - nu) / 2.0],
    ]
}

// ---------------------------------------------------------------------------------------------
// Membrane: Allman (1984) triangle, built as T^T K_LST T (Cook et al., "Concepts and
// Applications of FEA", 4th ed., §9.4): the mid-side displacements of the 6-node linear-strain
// triangle are expressed through the corner translations and drilling rotations,
//   u_m = (u_i + u_j)/2 + (y_j - y_i)(θ_j - θ_i)/8,   v_m = (v_i + v_j)/2 + (x_i - x_j)(θ_j - θ_i)/8.
// Plus a penalty on (mean θ - continuum rotation ω of the linear field) that removes the one
// spurious zero-energy mode (equal θ at all nodes, no translation) without touching rigid-body
// motion or constant-strain states.
// ---------------------------------------------------------------------------------------------

/// Membrane strain-displacement matrix of the Allman element at area coordinates `l`.
/// Returns B (3 x 9), dofs `[u1 v1 θ1 u2 v2 θ2 u3 v3 θ3]`.
pub(crate) fn allman_b(tri: &LocalTriangle, l: [f64; 3]) -> [[f64; 9]; 3] {
    let [[x1, y1], [x2, y2], [x3, y3]] = tri.xy;
    let two_a = 2.0 * tri.area_m2;
    let bx = [(y2 - y3) / two_a, (y3 - y1) / two_a, (y1 - y2) / two_a]; // dL_i/dx
    let by = [(x3 - x2) / two_a, (x1 - x3) / two_a, (x2 - x1) / two_a]; // dL_i/dy
                                                                        // LST shape-function derivatives: corners 0..3, mid-sides 3 (edge 0-1), 4 (1-2), 5 (2-0).
    let mut dnx = [0.0; 6];
    let mut dny = [0.0; 6];
    for i in 0..3 {
        dnx[i] = (4.0 * l[i] - 1.0) * bx[i];
        dny[i] = (4.0 * l[i] - 1.0) * by[i];
    }
    let edges = [(0usize, 1usize), (1, 2), (2, 0)];
    for (k, &(i, j)) in edges.iter().enumerate() {
        dnx[3 + k] = 4.0 * (l[i] * bx[j] + l[j] * bx[i]);
        dny[3 + k] = 4.0 * (l[i] * by[j] + l[j] * by[i]);
    }
    // LST B (3 x 12) then multiply by the Allman transformation T (12 x 9).
    let mut b = [[0.0; 9]; 3];
    let xy = tri.xy;
    // corner contributions
    for i in 0..3 {
        b[0][3 * i] += dnx[i];
        b[1][3 * i + 1] += dny[i];
        b[2][3 * i] += dny[i];
        b[2][3 * i + 1] += dnx[i];
    }
    for (k, &(i, j)) in edges.iter().enumerate() {
        let m = 3 + k;
        // u_m = (u_i+u_j)/2 + cu (θ_j - θ_i), v_m = (v_i+v_j)/2 + cv (θ_j - θ_i)
        let cu = (xy[j][1] - xy[i][1]) / 8.0;
        let cv = (xy[i][0] - xy[j][0]) / 8.0;
        for &(n, s) in &[(i, -1.0), (j, 1.0)] {
            // translations
            b[0][3 * n] += 0.5 * dnx[m];
            b[1][3 * n + 1] += 0.5 * dny[m];
            b[2][3 * n] += 0.5 * dny[m];
            b[2][3 * n + 1] += 0.5 * dnx[m];
            // rotation
            b[0][3 * n + 2] += s * cu * dnx[m];
            b[1][3 * n + 2] += s * cv * dny[m];
            b[2][3 * n + 2] += s * (cu * dny[m] + cv * dnx[m]);
        }
    }
    b
}

/// Mid-side 3-point rule (exact for quadratics): area coordinates; weights are A/3 each.
pub(crate) const MIDSIDE: [[f64; 3]; 3] = [[0.5, 0.5, 0.0], [0.0, 0.5, 0.5], [0.5, 0.0, 0.5]];

/// Allman membrane stiffness (9x9) with drilling stabilisation `alpha` (dimensionless, times G t A).
pub(crate) fn allman_k(tri: &LocalTriangle, e: f64, nu: f64, t: f64, alpha: f64) -> [[f64; 9]; 9] {
    let c = plane_stress(e, nu);
    let mut k = [[0.0; 9]; 9];
    let w = tri.area_m2 / 3.0 * t;
    for l in MIDSIDE {
        let b = allman_b(tri, l);
        add_btdb(&mut k, &b, &c, w);
    }
    // Stabilisation: ½ α G t A (θ̄ - ω)², ω = ½(v,x - u,y) of the corner-linear field.
    let g = e / (2.0 * (1.0 + nu));
    let [[x1, y1], [x2, y2], [x3, y3]] = tri.xy;
    let two_a = 2.0 * tri.area_m2;
    let bx = [(y2 - y3) / two_a, (y3 - y1) / two_a, (y1 - y2) / two_a];
    let by = [(x3 - x2) / two_a, (x1 - x3) / two_a, (x2 - x1) / two_a];
    let mut gv = [0.0; 9];
    for i in 0..3 {
        gv[3 * i] = 0.5 * by[i];
        gv[3 * i + 1] = -0.5 * bx[i];
        gv[3 * i + 2] = 1.0 / 3.0;
    }
    let ks = alpha * g * t * tri.area_m2;
    for i in 0..9 {
        for j in 0..9 {
            k[i][j] += ks * gv[i] * gv[j];
        }
    }
    k
}

fn add_btdb<const N: usize>(k: &mut [[f64; N]; N], b: &[[f64; N]; 3], d: &[[f64; 3]; 3], w: f64) {
    // db = D B (3 x N)
    let mut db = [[0.0; N]; 3];
    for r in 0..3 {
        for c in 0..N {
            db[r][c] = d[r][0] * b[0][c] + d[r][1] * b[1][c] + d[r][2] * b[2][c];
        }
    }
    for i in 0..N {
        for j in 0..N {
            k[i][j] += w * (b[0][i] * db[0][j] + b[1][i] * db[1][j] + b[2][i] * db[2][j]);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Bending: DKT (Batoz, Bathe & Ho 1980, IJNME 15:1771-1812, eqs. for H_x, H_y).
// Nodal dofs [w, θx, θy] with θx = w,y and θy = -w,x (right-handed rotations about x, y);
// β_x = H_x·U, β_y = H_y·U, curvature κ = [β_x,x ; β_y,y ; β_x,y + β_y,x] (κx = -w,xx),
// moments M = D_b κ with D_b = t³/12 · plane-stress matrix.
// ---------------------------------------------------------------------------------------------

/// Derivatives (dξ, dη) of the DKT interpolation vectors H_x, H_y (9 each).
fn dkt_dh(tri: &LocalTriangle, xi: f64, eta: f64) -> ([[f64; 9]; 2], [[f64; 9]; 2]) {
    let [[x1, y1], [x2, y2], [x3, y3]] = tri.xy;
    // sides k = 4,5,6 <-> ij = 23, 31, 12 (index 0,1,2)
    let xij = [x2 - x3, x3 - x1, x1 - x2];
    let yij = [y2 - y3, y3 - y1, y1 - y2];
    let mut a = [0.0; 3];
    let mut b = [0.0; 3];
    let mut c = [0.0; 3];
    let mut d = [0.0; 3];
    let mut e = [0.0; 3];
    for k in 0..3 {
        let l2 = xij[k] * xij[k] + yij[k] * yij[k];
        a[k] = -xij[k] / l2;
        b[k] = 0.75 * xij[k] * yij[k] / l2;
        c[k] = (0.25 * xij[k] * xij[k] - 0.5 * yij[k] * yij[k]) / l2;
        d[k] = -yij[k] / l2;
        e[k] = (0.25 * yij[k] * yij[k] - 0.5 * xij[k] * xij[k]) / l2;
    }
    // quadratic shape-function derivatives N1..N6 (N4: side 23, N5: 31, N6: 12)
    let z = 1.0 - xi - eta;
    let dn_dxi = [
        -(4.0 * z - 1.0),
        4.0 * xi - 1.0,
        0.0,
        4.0 * eta,
        -4.0 * eta,
        4.0 * (z - xi),
    ];
    let dn_deta = [
        -(4.0 * z - 1.0),
        0.0,
        4.0 * eta - 1.0,
        4.0 * xi,
        4.0 * (z - eta),
        -4.0 * xi,
    ];
    let h = |n: &[f64; 6]| -> ([f64; 9], [f64; 9]) {
        let (n1, n2, n3, n4, n5, n6) = (n[0], n[1], n[2], n[3], n[4], n[5]);
        let (a4, a5, a6) = (a[0], a[1], a[2]);
        let (b4, b5, b6) = (b[0], b[1], b[2]);
        let (c4, c5, c6) = (c[0], c[1], c[2]);
        let (d4, d5, d6) = (d[0], d[1], d[2]);
        let (e4, e5, e6) = (e[0], e[1], e[2]);
        let hx = [
            1.5 * (a6 * n6 - a5 * n5),
            b5 * n5 + b6 * n6,
            n1 - c5 * n5 - c6 * n6,
            1.5 * (a4 * n4 - a6 * n6),
            b6 * n6 + b4 * n4,
            n2 - c6 * n6 - c4 * n4,
            1.5 * (a5 * n5 - a4 * n4),
            b4 * n4 + b5 * n5,
            n3 - c4 * n4 - c5 * n5,
        ];
        let hy = [
            1.5 * (d6 * n6 - d5 * n5),
            -n1 + e5 * n5 + e6 * n6,
            -hx[1],
            1.5 * (d4 * n4 - d6 * n6),
            -n2 + e6 * n6 + e4 * n4,
            -hx[4],
            1.5 * (d5 * n5 - d4 * n4),
            -n3 + e4 * n4 + e5 * n5,
            -hx[7],
        ];
        (hx, hy)
    };
    let (hx_xi, hy_xi) = h(&dn_dxi);
    let (hx_eta, hy_eta) = h(&dn_deta);
    ([hx_xi, hx_eta], [hy_xi, hy_eta])
}

/// DKT curvature matrix B (3 x 9) at (ξ, η); dofs `[w1 θx1 θy1 w2 ...]`.
pub(crate) fn dkt_b(tri: &LocalTriangle, xi: f64, eta: f64) -> [[f64; 9]; 3] {
    let [[x1, y1], [x2, y2], [x3, y3]] = tri.xy;
    let (x31, y31, x12, y12) = (x3 - x1, y3 - y1, x1 - x2, y1 - y2);
    let two_a = 2.0 * tri.area_m2;
    let (hx, hy) = dkt_dh(tri, xi, eta);
    let mut b = [[0.0; 9]; 3];
    for j in 0..9 {
        b[0][j] = (y31 * hx[0][j] + y12 * hx[1][j]) / two_a;
        b[1][j] = (-x31 * hy[0][j] - x12 * hy[1][j]) / two_a;
        b[2][j] = (-x31 * hx[0][j] - x12 * hx[1][j] + y31 * hy[0][j] + y12 * hy[1][j]) / two_a;
    }
    b
}

/// DKT bending stiffness (9x9), exact 3-point mid-side integration (B is linear).
pub(crate) fn dkt_k(tri: &LocalTriangle, e: f64, nu: f64, t: f64) -> [[f64; 9]; 9] {
    let mut db = plane_stress(e, nu);
    let f = t * t * t / 12.0;
    for r in db.iter_mut() {
        for v in r.iter_mut() {
            *v *= f;
        }
    }
    let mut k = [[0.0; 9]; 9];
    // (ξ, η) of the mid-side points
    for (xi, eta) in [(0.5, 0.0), (0.5, 0.5), (0.0, 0.5)] {
        let b = dkt_b(tri, xi, eta);
        add_btdb(&mut k, &b, &db, tri.area_m2 / 3.0);
    }
    k
}

/// Membrane local dof indices (u, v, θz) and plate local dof indices (w, θx, θy) in the
/// 18-dof element vector `[u v w θx θy θz]` x 3 nodes.
pub(crate) const MEMB_DOF: [usize; 9] = [0, 1, 5, 6, 7, 11, 12, 13, 17];
pub(crate) const PLATE_DOF: [usize; 9] = [2, 3, 4, 8, 9, 10, 14, 15, 16];

/// Full local shell stiffness 18x18.
pub(crate) fn shell_k_local(
    tri: &LocalTriangle,
    e: f64,
    nu: f64,
    t: f64,
    alpha: f64,
) -> [[f64; 18]; 18] {
    let km = allman_k(tri, e, nu, t, alpha);
    let kb = dkt_k(tri, e, nu, t);
    let mut k = [[0.0; 18]; 18];
    for i in 0..9 {
        for j in 0..9 {
            k[MEMB_DOF[i]][MEMB_DOF[j]] = km[i][j];
            k[PLATE_DOF[i]][PLATE_DOF[j]] = kb[i][j];
        }
    }
    k
}

/// Global element stiffness: T^T K_local T with T = blockdiag(R) (six 3x3 blocks).
pub(crate) fn shell_k_global(
    tri: &LocalTriangle,
    e: f64,
    nu: f64,
    t: f64,
    alpha: f64,
) -> [[f64; 18]; 18] {
    let kl = shell_k_local(tri, e, nu, t, alpha);
    let r = tri.frame;
    // K T: (18x18)(18x18), T block-diagonal
    let mut kt = [[0.0; 18]; 18];
    for i in 0..18 {
        for bj in 0..6 {
            for c in 0..3 {
                let mut s = 0.0;
                for a in 0..3 {
                    s += kl[i][3 * bj + a] * r[a][c];
                }
                kt[i][3 * bj + c] = s;
            }
        }
    }
    let mut kg = [[0.0; 18]; 18];
    for bi in 0..6 {
        for rr in 0..3 {
            for j in 0..18 {
                let mut s = 0.0;
                for a in 0..3 {
                    s += r[a][rr] * kt[3 * bi + a][j];
                }
                kg[3 * bi + rr][j] = s;
            }
        }
    }
    // enforce exact symmetry (roundoff) so the assembled matrix is symmetric bit-for-bit
    for i in 0..18 {
        for j in 0..i {
            let m = 0.5 * (kg[i][j] + kg[j][i]);
            kg[i][j] = m;
            kg[j][i] = m;
        }
    }
    kg
}

/// Global 18-vector -> local 18-vector.
pub(crate) fn to_local(frame: &Frame, ug: &[f64; 18]) -> [f64; 18] {
    let mut ul = [0.0; 18];
    for b in 0..6 {
        for a in 0..3 {
            ul[3 * b + a] = dot(frame[a], [ug[3 * b], ug[3 * b + 1], ug[3 * b + 2]]);
        }
    }
    ul
}

/// Membrane forces N (N/m) and moments M (N·m/m) at the centroid, local frame,
/// from local element displacements.
pub(crate) fn centroid_resultants(
    tri: &LocalTriangle,
    ul: &[f64; 18],
    e: f64,
    nu: f64,
    t: f64,
) -> ([f64; 3], [f64; 3]) {
    let c = plane_stress(e, nu);
    let bm = allman_b(tri, [1.0 / 3.0; 3]);
    let bb = dkt_b(tri, 1.0 / 3.0, 1.0 / 3.0);
    let mut eps = [0.0; 3];
    let mut kap = [0.0; 3];
    for r in 0..3 {
        for j in 0..9 {
            eps[r] += bm[r][j] * ul[MEMB_DOF[j]];
            kap[r] += bb[r][j] * ul[PLATE_DOF[j]];
        }
    }
    let mut n = [0.0; 3];
    let mut m = [0.0; 3];
    let f = t * t * t / 12.0;
    for r in 0..3 {
        for s in 0..3 {
            n[r] += t * c[r][s] * eps[s];
            m[r] += f * c[r][s] * kap[s];
        }
    }
    (n, m)
}
