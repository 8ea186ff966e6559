//! Flat-facet shell quadrilateral: MITC4 plate (Dvorkin & Bathe 1984, "A continuum mechanics
//! based four-node shell element for general nonlinear analysis", Eng. Comput. 1:77-88, in its
//! flat form, Bathe, *Finite Element Procedures*, 2nd ed., §5.4.2) + Allman-type membrane quad
//! with drilling rotations (Ibrahimbegovic, Taylor & Wilson 1990, IJNME 30:445-457: the
//! 8-node serendipity field whose mid-side displacements are expressed through the corner
//! translations and drilling rotations), on the quad's mean plane with the rigid-link warping
//! correction (MacNeal 1978; Taylor 1987).
//!
//! Local frame: origin at the mean of the corners, `e3` along `(p3−p1) × (p4−p2)` (the
//! diagonals), `e1` along the mean of the edges 1→2 and 4→3 projected onto the plane,
//! `e2 = e3 × e1`. Corners are projected onto that plane; their heights `z_i` (±h, alternating)
//! are bridged by rigid offsets, `u_flat = u − z θy`, `v_flat = v + z θx`, so a rigid motion of
//! the warped quad is a rigid motion of the flat one (zero energy). Local dofs per node
//! `[u, v, w, θx, θy, θz]` as the triangle's (see `element.rs`).
//!
//! Why MITC4 and not DKQ: MITC4's assumed transverse shear removes shear locking with the plain
//! bilinear fields, so its plate part is a few lines checkable against the patch tests; its
//! shear flexibility matches the references quoted for Scordelis-Lo (0.3024, which includes it)
//! and vanishes for thin shells, where it agrees with the Kirchhoff DKT used on triangles.

use super::assemble::SHORT_EDGE_RATIO;
use super::element::{plane_stress, to_global, to_local, v3, Frame};
use super::element_quad_curved::{
    curved_k_and_recovery, curved_load_areas, curved_resultants, CurvedModes, CurvedQuad,
};
use nalgebra::{Matrix2, Matrix3, SMatrix, Vector3};

/// Element stiffness, 24 x 24 (4 nodes x 6 dofs).
pub(crate) type K24 = SMatrix<f64, 24, 24>;
/// Element dof vector, 24.
pub(crate) type U24 = SMatrix<f64, 24, 1>;
type K12 = SMatrix<f64, 12, 12>;
type B12 = SMatrix<f64, 3, 12>;

/// Geometry of one quad on its mean plane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LocalQuad {
    pub frame: Frame,
    /// Projected corner coordinates on the mean plane (m), counter-clockwise about `e3`.
    pub xy: [[f64; 2]; 4],
    /// Corner heights above the mean plane (m): the warping.
    pub z: [f64; 4],
    /// Area of the projected quad (m²).
    pub area_m2: f64,
    /// The curved element's surface (corners and shared directors), when the quad is solved
    /// as the curved MITC4 ([`QuadElement::Curved`], `element_quad_curved.rs`).
    pub curved: Option<CurvedQuad>,
}

/// Which shell quad solves a quad. The curved one is closer to the references on the shallow
/// dome at every density and level on Scordelis-Lo (docs/structure.md, "The curved quad"); the
/// flat one stays the default until the figures quoted for quad meshes are re-measured with it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum QuadElement {
    /// The flat MITC4 plate + drilling membrane on the quad's mean plane with rigid links to
    /// the warped corners.
    #[default]
    Flat,
    /// The degenerated-continuum MITC4 on the curved surface through the corners with the
    /// mesh's vertex normals as directors (Dvorkin & Bathe 1984, `element_quad_curved.rs`).
    Curved,
}

/// Corner natural coordinates, counter-clockwise.
pub(super) const CORNERS: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];
pub(super) const G: f64 = 0.577_350_269_189_625_8; // 1/sqrt(3)

/// Whether the four corners make a quad the MITC4 element takes: convex, not degenerate on
/// its mean plane and no needle (the test of [`local_quad`]).
pub fn quad_is_analysable(corners: [[f64; 3]; 4]) -> bool {
    local_quad(corners).is_some()
}

/// Whether an edge of the quad is shorter than [`SHORT_EDGE_RATIO`] of its longest: a needle,
/// which is a triangle to within that ratio and whose stiffness against the relative motion of
/// the short edge's ends makes the system numerically singular (as a needle triangle's does).
/// Split into its two triangles, the one on the short edge is merged away
/// (`assemble::merge_short_edges`) and the other is the quad as a triangle.
fn is_needle(q: &[Vector3<f64>; 4]) -> bool {
    let edges = EDGES.map(|(i, j)| (q[j] - q[i]).norm());
    let longest = edges.iter().fold(0.0f64, |m, &l| m.max(l));
    edges.iter().any(|&l| l < SHORT_EDGE_RATIO * longest)
}

/// Returns `None` for a degenerate, non-convex, needle or non-finite quad (a Jacobian at a
/// corner not positive, relative to the quad's size; an edge under [`SHORT_EDGE_RATIO`] of
/// the longest).
pub(crate) fn local_quad(p: [[f64; 3]; 4]) -> Option<LocalQuad> {
    let q = p.map(v3);
    if is_needle(&q) {
        return None;
    }
    let c = (q[0] + q[1] + q[2] + q[3]) / 4.0;
    let n = (q[2] - q[0]).cross(&(q[3] - q[1]));
    let nn = n.norm();
    let scale = (q[2] - q[0]).norm() * (q[3] - q[1]).norm();
    if !(nn.is_finite() && scale.is_finite()) || nn <= 1e-12 * scale {
        return None;
    }
    let e3 = n / nn;
    let g1 = (q[1] + q[2] - q[0] - q[3]) / 2.0;
    let g1 = g1 - e3 * g1.dot(&e3);
    let l1 = g1.norm();
    if l1.is_nan() || l1 <= 1e-12 * scale.sqrt() {
        return None;
    }
    let e1 = g1 / l1;
    let e2 = e3.cross(&e1);
    let frame = Matrix3::from_rows(&[e1.transpose(), e2.transpose(), e3.transpose()]);
    let xy = q.map(|x| [(x - c).dot(&e1), (x - c).dot(&e2)]);
    let z = q.map(|x| (x - c).dot(&e3));
    let quad = LocalQuad {
        frame,
        xy,
        z,
        area_m2: 0.0,
        curved: None,
    };
    // The bilinear map's Jacobian at the corners bounds it over the element.
    for [xi, eta] in CORNERS {
        let det = jacobian(&quad, xi, eta).determinant();
        if det.is_nan() || det <= 1e-10 * scale {
            return None;
        }
    }
    let area = gauss2()
        .iter()
        .map(|&(xi, eta)| jacobian(&quad, xi, eta).determinant())
        .sum();
    Some(LocalQuad {
        area_m2: area,
        ..quad
    })
}

/// The 2x2 Gauss points (weights 1).
pub(super) fn gauss2() -> [(f64, f64); 4] {
    [(-G, -G), (G, -G), (G, G), (-G, G)]
}

/// Bilinear shape functions and their (ξ, η) derivatives.
pub(super) fn bilinear(xi: f64, eta: f64) -> ([f64; 4], [[f64; 4]; 2]) {
    let mut n = [0.0; 4];
    let mut d = [[0.0; 4]; 2];
    for (i, [a, b]) in CORNERS.iter().enumerate() {
        n[i] = 0.25 * (1.0 + a * xi) * (1.0 + b * eta);
        d[0][i] = 0.25 * a * (1.0 + b * eta);
        d[1][i] = 0.25 * b * (1.0 + a * xi);
    }
    (n, d)
}

/// `J = [[x,ξ, y,ξ], [x,η, y,η]]` of the bilinear map.
fn jacobian(q: &LocalQuad, xi: f64, eta: f64) -> Matrix2<f64> {
    let (_, d) = bilinear(xi, eta);
    let mut j = Matrix2::zeros();
    for i in 0..4 {
        for r in 0..2 {
            j[(r, 0)] += d[r][i] * q.xy[i][0];
            j[(r, 1)] += d[r][i] * q.xy[i][1];
        }
    }
    j
}

/// Cartesian derivatives of shape functions given their natural ones: `[d/dx; d/dy] = J⁻¹ [d/dξ; d/dη]`.
fn cartesian<const N: usize>(jinv: &Matrix2<f64>, d: &[[f64; N]; 2]) -> [[f64; N]; 2] {
    let mut out = [[0.0; N]; 2];
    for i in 0..N {
        for r in 0..2 {
            out[r][i] = jinv[(r, 0)] * d[0][i] + jinv[(r, 1)] * d[1][i];
        }
    }
    out
}

// ---------------------------------------------------------------------------------------------
// Membrane: serendipity Q8 with mid-side displacements through corner drilling rotations,
//   u_m = (u_i + u_j)/2 + (y_j − y_i)(θ_j − θ_i)/8,   v_m = (v_i + v_j)/2 + (x_i − x_j)(θ_j − θ_i)/8,
// integrated 3x3 (full for Q8), plus the penalty ½ γ t A (θ̄ − ω)² at the centre (θ̄ the mean
// drilling rotation, ω = ½(v,x − u,y) of the field) that removes the one spurious mode (equal
// θ, no translation) and vanishes for rigid motion and constant strain. γ = G as Ibrahimbegovic
// et al. recommend ([`DRILLING_PENALTY`]).
// ---------------------------------------------------------------------------------------------

/// Q8 shape-function (ξ, η) derivatives: corners 0..4, mid-sides 4 (edge 0-1), 5 (1-2),
/// 6 (2-3), 7 (3-0).
fn serendipity_d(xi: f64, eta: f64) -> [[f64; 8]; 2] {
    let mut d = [[0.0; 8]; 2];
    for (i, [a, b]) in CORNERS.iter().enumerate() {
        // N = ¼(1+aξ)(1+bη)(aξ+bη−1)
        d[0][i] = 0.25 * a * (1.0 + b * eta) * (2.0 * a * xi + b * eta);
        d[1][i] = 0.25 * b * (1.0 + a * xi) * (a * xi + 2.0 * b * eta);
    }
    // mid-sides: (0,-1), (1,0), (0,1), (-1,0)
    d[0][4] = -xi * (1.0 - eta);
    d[1][4] = -0.5 * (1.0 - xi * xi);
    d[0][5] = 0.5 * (1.0 - eta * eta);
    d[1][5] = -(1.0 + xi) * eta;
    d[0][6] = -xi * (1.0 + eta);
    d[1][6] = 0.5 * (1.0 - xi * xi);
    d[0][7] = -0.5 * (1.0 - eta * eta);
    d[1][7] = -(1.0 - xi) * eta;
    d
}

const EDGES: [(usize, usize); 4] = [(0, 1), (1, 2), (2, 3), (3, 0)];

/// Membrane B (3 x 12, dofs `[u1 v1 θ1 u2 ...]`) and the rotation row ω = ½(v,x − u,y) at (ξ, η).
fn membrane_b(q: &LocalQuad, xi: f64, eta: f64) -> (B12, SMatrix<f64, 1, 12>, f64) {
    let j = jacobian(q, xi, eta);
    let det = j.determinant();
    let jinv = j.try_inverse().unwrap_or_else(Matrix2::zeros);
    let [dx, dy] = cartesian(&jinv, &serendipity_d(xi, eta));
    let mut b = B12::zeros();
    let mut w = SMatrix::<f64, 1, 12>::zeros();
    let mut add = |col: usize, cu: f64, cv: f64, k: usize| {
        // node function k carries u = cu·dof, v = cv·dof
        b[(0, col)] += cu * dx[k];
        b[(1, col)] += cv * dy[k];
        b[(2, col)] += cu * dy[k] + cv * dx[k];
        w[(0, col)] += 0.5 * (cv * dx[k] - cu * dy[k]);
    };
    for i in 0..4 {
        add(3 * i, 1.0, 0.0, i);
        add(3 * i + 1, 0.0, 1.0, i);
    }
    for (k, &(i, jn)) in EDGES.iter().enumerate() {
        let m = 4 + k;
        let cu = (q.xy[jn][1] - q.xy[i][1]) / 8.0;
        let cv = (q.xy[i][0] - q.xy[jn][0]) / 8.0;
        for (n, s) in [(i, -1.0), (jn, 1.0)] {
            add(3 * n, 0.5, 0.0, m);
            add(3 * n + 1, 0.0, 0.5, m);
            add(3 * n + 2, s * cu, s * cv, m);
        }
    }
    (b, w, det)
}

/// The drilling penalty γ of the quad, times G. Not the triangle's small `drilling_alpha`: on
/// the twisted beam (warped quads whose drilling rotations meet their neighbours' bending
/// rotations) the tip deflections are +3.5 / +8.8 / +16 % (in the tip's plane) and +7.5 / +15 /
/// +21 % (out of it) at 12x2 / 24x4 / 48x8 with 1e-3 (softening with refinement), within 0.4 %
/// of the references at every density with 0.1 or 1; patch tests and rigid-body modes do not
/// depend on it.
pub(crate) const DRILLING_PENALTY: f64 = 1.0;

fn membrane_k(q: &LocalQuad, e: f64, nu: f64, t: f64) -> K12 {
    let c = plane_stress(e, nu);
    let (p, wt) = (
        [-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4],
        [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0],
    );
    let mut k = K12::zeros();
    for a in 0..3 {
        for bb in 0..3 {
            let (b, _, det) = membrane_b(q, p[a], p[bb]);
            k += b.transpose() * (c * b) * (det * wt[a] * wt[bb] * t);
        }
    }
    let (_, w, _) = membrane_b(q, 0.0, 0.0);
    let mut gv = -w.transpose();
    for i in 0..4 {
        gv[3 * i + 2] += 0.25;
    }
    let g = e / (2.0 * (1.0 + nu));
    k += gv * gv.transpose() * (DRILLING_PENALTY * g * t * q.area_m2);
    k
}

// ---------------------------------------------------------------------------------------------
// Plate: MITC4. Rotations β_x = θy, β_y = −θx (so that Kirchhoff gives θx = w,y, θy = −w,x as
// in the DKT); curvatures κ = [β_x,x, β_y,y, β_x,y + β_y,x] (κx = −w,xx), bilinear, 2x2 Gauss.
// Transverse shear: covariant γ_ξ tied at the mid-sides η = ±1, γ_η at ξ = ±1, interpolated
// linearly across, mapped by J⁻¹; shear stiffness (5/6) G t.
// ---------------------------------------------------------------------------------------------

/// Bending B (3 x 12, dofs `[w1 θx1 θy1 w2 ...]`) at (ξ, η), and det J.
fn bending_b(q: &LocalQuad, xi: f64, eta: f64) -> (B12, f64) {
    let j = jacobian(q, xi, eta);
    let det = j.determinant();
    let jinv = j.try_inverse().unwrap_or_else(Matrix2::zeros);
    let (_, d) = bilinear(xi, eta);
    let [dx, dy] = cartesian(&jinv, &d);
    let mut b = B12::zeros();
    for i in 0..4 {
        b[(0, 3 * i + 2)] = dx[i]; // θy,x
        b[(1, 3 * i + 1)] = -dy[i]; // −θx,y
        b[(2, 3 * i + 2)] = dy[i];
        b[(2, 3 * i + 1)] = -dx[i];
    }
    (b, det)
}

/// Covariant shear row at a tying point: `γ_r = w,r + β_x x,r + β_y y,r` (r = ξ for `dir` 0, η for 1).
fn covariant_shear(q: &LocalQuad, xi: f64, eta: f64, dir: usize) -> SMatrix<f64, 1, 12> {
    let (n, d) = bilinear(xi, eta);
    let j = jacobian(q, xi, eta);
    let (xr, yr) = (j[(dir, 0)], j[(dir, 1)]);
    let mut row = SMatrix::<f64, 1, 12>::zeros();
    for i in 0..4 {
        row[3 * i] = d[dir][i];
        row[3 * i + 2] = n[i] * xr; // β_x = θy
        row[3 * i + 1] = -n[i] * yr; // β_y = −θx
    }
    row
}

/// MITC4 shear B (2 x 12): `[γ_xz; γ_yz]` at (ξ, η).
fn shear_b(q: &LocalQuad, xi: f64, eta: f64) -> SMatrix<f64, 2, 12> {
    let (ga, gc) = (
        covariant_shear(q, 0.0, 1.0, 0),
        covariant_shear(q, 0.0, -1.0, 0),
    );
    let (gd, gb) = (
        covariant_shear(q, 1.0, 0.0, 1),
        covariant_shear(q, -1.0, 0.0, 1),
    );
    let g_xi = ga * (0.5 * (1.0 + eta)) + gc * (0.5 * (1.0 - eta));
    let g_eta = gd * (0.5 * (1.0 + xi)) + gb * (0.5 * (1.0 - xi));
    let jinv = jacobian(q, xi, eta)
        .try_inverse()
        .unwrap_or_else(Matrix2::zeros);
    let mut b = SMatrix::<f64, 2, 12>::zeros();
    for c in 0..12 {
        b[(0, c)] = jinv[(0, 0)] * g_xi[c] + jinv[(0, 1)] * g_eta[c];
        b[(1, c)] = jinv[(1, 0)] * g_xi[c] + jinv[(1, 1)] * g_eta[c];
    }
    b
}

fn plate_k(q: &LocalQuad, e: f64, nu: f64, t: f64) -> K12 {
    let db = plane_stress(e, nu) * (t * t * t / 12.0);
    let ds = 5.0 / 6.0 * e / (2.0 * (1.0 + nu)) * t;
    let mut k = K12::zeros();
    for (xi, eta) in gauss2() {
        let (b, det) = bending_b(q, xi, eta);
        let s = shear_b(q, xi, eta);
        k += b.transpose() * (db * b) * det;
        k += s.transpose() * s * (ds * det);
    }
    k
}

/// Membrane (u, v, θz) and plate (w, θx, θy) local dof indices in the 24-dof element vector.
const MEMB: [usize; 3] = [0, 1, 5];
const PLATE: [usize; 3] = [2, 3, 4];

/// The flat element's dofs from the warped corners' (per node `[I, offset]`, see module doc).
fn warping(q: &LocalQuad) -> K24 {
    let mut w = K24::identity();
    for i in 0..4 {
        w[(6 * i, 6 * i + 4)] = -q.z[i];
        w[(6 * i + 1, 6 * i + 3)] = q.z[i];
    }
    w
}

/// Local stiffness (24 x 24) of the warped quad in its mean-plane frame.
pub(crate) fn quad_k_local(q: &LocalQuad, e: f64, nu: f64, t: f64) -> K24 {
    let km = membrane_k(q, e, nu, t);
    let kb = plate_k(q, e, nu, t);
    let mut k = K24::zeros();
    for a in 0..12 {
        for b in 0..12 {
            let (ia, ib) = (6 * (a / 3), 6 * (b / 3));
            k[(ia + MEMB[a % 3], ib + MEMB[b % 3])] = km[(a, b)];
            k[(ia + PLATE[a % 3], ib + PLATE[b % 3])] = kb[(a, b)];
        }
    }
    if q.z.iter().any(|&z| z != 0.0) {
        warp(&mut k, q);
    }
    k
}

/// `k = Wᵀ k W` with W = `warping(q)`, by its eight off-diagonal entries instead of two dense
/// products: each adds one row (of `Wᵀ k`), then one column, times the corner's offset, in the
/// dense products' order, so every entry is rounded as theirs.
fn warp(k: &mut K24, q: &LocalQuad) {
    for i in 0..4 {
        let z = q.z[i];
        for b in 0..24 {
            k[(6 * i + 4, b)] += -z * k[(6 * i, b)];
            k[(6 * i + 3, b)] += z * k[(6 * i + 1, b)];
        }
    }
    for i in 0..4 {
        let z = q.z[i];
        for a in 0..24 {
            k[(a, 6 * i + 4)] += -z * k[(a, 6 * i)];
            k[(a, 6 * i + 3)] += z * k[(a, 6 * i + 1)];
        }
    }
}

/// Global stiffness: the curved element's, or the flat one's `Tᵀ K_local T`, T = blockdiag(R)
/// (eight 3x3 blocks). `alpha`: the curved element's drilling penalty.
#[cfg(test)]
pub(crate) fn quad_k_global(q: &LocalQuad, e: f64, nu: f64, t: f64, alpha: f64) -> K24 {
    quad_k_and_modes(q, e, nu, t, alpha).0
}

/// The global stiffness ([`quad_k_global`]) and, for the curved element, what its results
/// need of the incompatible modes ([`quad_resultants`]).
pub(crate) fn quad_k_and_modes(
    q: &LocalQuad,
    e: f64,
    nu: f64,
    t: f64,
    alpha: f64,
) -> (K24, Option<CurvedModes>) {
    match &q.curved {
        Some(c) => {
            let (k, modes) = curved_k_and_recovery(c, e, nu, t, alpha);
            (k, Some(modes))
        }
        None => (to_global(&quad_k_local(q, e, nu, t), &q.frame), None),
    }
}

/// Consistent shares of a uniform area load, `∫ N_i dA` over the quad's surface (m²): the
/// curved one, or the projected flat one.
pub(crate) fn quad_load_areas(q: &LocalQuad) -> [f64; 4] {
    if let Some(c) = &q.curved {
        return curved_load_areas(c);
    }
    let mut a = [0.0; 4];
    for (xi, eta) in gauss2() {
        let (n, _) = bilinear(xi, eta);
        let det = jacobian(q, xi, eta).determinant();
        for i in 0..4 {
            a[i] += n[i] * det;
        }
    }
    a
}

/// The frame of the results at the centre and the membrane forces N (N/m) and moments M
/// (N·m/m) in it, from the quad's global displacements; a curved quad's with the modes its
/// stiffness kept ([`quad_k_and_modes`]), formed again if not given.
#[cfg(test)]
pub(crate) fn quad_resultants(
    q: &LocalQuad,
    modes: Option<&CurvedModes>,
    ue: &U24,
    material: (f64, f64, f64, f64),
) -> (Frame, Vector3<f64>, Vector3<f64>) {
    quad_resultants_at(q, modes, ue, material, [(0.0, 0.0)])[0]
}

/// As [`quad_resultants`], at each of the natural points `(ξ, η)` of `points`.
pub(crate) fn quad_resultants_at<const P: usize>(
    q: &LocalQuad,
    modes: Option<&CurvedModes>,
    ue: &U24,
    (e, nu, t, alpha): (f64, f64, f64, f64),
    points: [(f64, f64); P],
) -> [(Frame, Vector3<f64>, Vector3<f64>); P] {
    match &q.curved {
        Some(c) => {
            let formed;
            let modes = match modes {
                Some(m) => m,
                None => {
                    formed = curved_k_and_recovery(c, e, nu, t, alpha).1;
                    &formed
                }
            };
            curved_resultants(c, modes, ue, e, nu, t, points)
        }
        None => {
            let uf = warping(q) * to_local(&q.frame, ue);
            points.map(|(xi, eta)| {
                let (nf, m) = flat_resultants(q, &uf, (xi, eta), e, nu, t);
                (q.frame, nf, m)
            })
        }
    }
}

/// Membrane forces N (N/m) and moments M (N·m/m) at `(ξ, η)`, local frame, from the flat
/// element's dofs (local, warping-corrected).
fn flat_resultants(
    q: &LocalQuad,
    uf: &U24,
    (xi, eta): (f64, f64),
    e: f64,
    nu: f64,
    t: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let c = plane_stress(e, nu);
    let (bm, _, _) = membrane_b(q, xi, eta);
    let (bb, _) = bending_b(q, xi, eta);
    let um = SMatrix::<f64, 12, 1>::from_fn(|j, _| uf[6 * (j / 3) + MEMB[j % 3]]);
    let up = SMatrix::<f64, 12, 1>::from_fn(|j, _| uf[6 * (j / 3) + PLATE[j % 3]]);
    (c * (bm * um) * t, c * (bb * up) * (t * t * t / 12.0))
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use nalgebra::SymmetricEigen;

    pub(crate) fn irregular() -> [[f64; 3]; 4] {
        [
            [0.1, -0.2, 0.0],
            [2.3, 0.1, 0.0],
            [1.9, 1.7, 0.0],
            [-0.3, 1.2, 0.0],
        ]
    }

    /// The irregular quad, rotated off the axes and warped by ±h (h = 0.15 on ~2 m).
    fn warped_tilted(h: f64) -> [[f64; 3]; 4] {
        let r = nalgebra::Rotation3::from_euler_angles(0.4, -0.7, 1.1);
        let mut p = irregular();
        for (i, x) in p.iter_mut().enumerate() {
            x[2] = if i % 2 == 0 { h } else { -h };
            *x = (r * v3(*x)).into();
        }
        p
    }

    /// Six rigid-body modes, global dofs, about the origin.
    pub(crate) fn rigid_modes(p: &[[f64; 3]; 4]) -> Vec<U24> {
        (0..6)
            .map(|m| {
                let mut u = U24::zeros();
                for (i, x) in p.iter().enumerate() {
                    if m < 3 {
                        u[6 * i + m] = 1.0;
                    } else {
                        let mut w = Vector3::zeros();
                        w[m - 3] = 1.0;
                        let d = w.cross(&v3(*x));
                        for k in 0..3 {
                            u[6 * i + k] = d[k];
                            u[6 * i + 3 + k] = w[k];
                        }
                    }
                }
                u
            })
            .collect()
    }

    #[test]
    fn rigid_body_motions_have_zero_energy_and_there_are_exactly_six() {
        // Flat and warped: rigid motion gives K u = 0 to roundoff (1e-9 of ‖K‖), and the
        // 7th-smallest eigenvalue is well above roundoff (no spurious modes).
        for h in [0.0, 0.15] {
            let p = warped_tilted(h);
            let q = local_quad(p).unwrap();
            let k = quad_k_global(&q, 30e9, 0.2, 0.1, 1e-3);
            let kn = k.norm();
            for u in rigid_modes(&p) {
                assert!((k * u).norm() < 1e-9 * kn, "h {h}: {}", (k * u).norm() / kn);
            }
            let mut ev: Vec<f64> = SymmetricEigen::new(k).eigenvalues.iter().copied().collect();
            ev.sort_by(f64::total_cmp);
            assert!(ev[5].abs() < 1e-9 * ev[23], "h {h}: {ev:?}");
            assert!(ev[6] > 1e-7 * ev[23], "h {h}: 7th {} of {}", ev[6], ev[23]);
        }
    }

    #[test]
    fn constant_membrane_strain_is_reproduced_exactly() {
        // u = a x + b y, v = c x + d y, θz = ω = (c − b)/2: strain [a, d, b + c] at any point,
        // the drilling penalty zero.
        let q = local_quad(irregular()).unwrap();
        let (a, b, c, d) = (1e-3, -4e-4, 7e-4, 2e-4);
        let mut u = SMatrix::<f64, 12, 1>::zeros();
        for i in 0..4 {
            let [x, y] = q.xy[i];
            u[3 * i] = a * x + b * y;
            u[3 * i + 1] = c * x + d * y;
            u[3 * i + 2] = 0.5 * (c - b);
        }
        for (xi, eta) in [(0.3, -0.8), (-0.5, 0.6), (0.0, 0.0)] {
            let (bm, w, _) = membrane_b(&q, xi, eta);
            let eps = bm * u;
            for (got, want) in eps.iter().zip([a, d, b + c]) {
                assert!((got - want).abs() < 1e-15, "{got} vs {want}");
            }
            assert!(((w * u)[0] - 0.5 * (c - b)).abs() < 1e-15);
        }
        let k = membrane_k(&q, 30e9, 0.2, 0.1);
        // Energy of the state equals ½ εᵀ C ε t A (no penalty contribution).
        let eps = Vector3::new(a, d, b + c);
        let want = 0.5 * (eps.transpose() * plane_stress(30e9, 0.2) * eps)[0] * 0.1 * q.area_m2;
        let got = 0.5 * (u.transpose() * k * u)[0];
        assert!((got - want).abs() < 1e-10 * want, "{got} vs {want}");
    }

    #[test]
    fn constant_curvature_is_reproduced_with_zero_shear() {
        // w = −(kx x² + ky y² + kxy x y)/2, θx = w,y, θy = −w,x: curvature [kx, ky, kxy]
        // everywhere and MITC4's tied shear strains zero (the Kirchhoff state is exact).
        let q = local_quad(irregular()).unwrap();
        let (kx, ky, kxy) = (2e-3, -1e-3, 5e-4);
        let mut u = SMatrix::<f64, 12, 1>::zeros();
        for i in 0..4 {
            let [x, y] = q.xy[i];
            u[3 * i] = -(kx * x * x + ky * y * y + kxy * x * y) / 2.0;
            u[3 * i + 1] = -(ky * y + kxy * x / 2.0); // w,y
            u[3 * i + 2] = kx * x + kxy * y / 2.0; // −w,x
        }
        for (xi, eta) in [(0.3, -0.8), (-0.5, 0.6), (0.0, 0.0)] {
            let (bb, _) = bending_b(&q, xi, eta);
            let kap = bb * u;
            for (got, want) in kap.iter().zip([kx, ky, kxy]) {
                assert!((got - want).abs() < 1e-15, "{got} vs {want}");
            }
            let s = shear_b(&q, xi, eta) * u;
            assert!(s.norm() < 1e-15, "shear {s}");
        }
    }

    #[test]
    fn the_warping_by_entries_is_the_dense_product_bit_for_bit() {
        let q = local_quad(warped_tilted(0.15)).unwrap();
        assert!(q.z.iter().all(|&z| z != 0.0));
        // A full, unsymmetric matrix of mixed magnitudes, so every entry's rounding shows.
        let mut k = K24::from_fn(|i, j| {
            ((i * 31 + j * 17) as f64 * 0.37).sin() * 10f64.powi((i % 7) as i32 - 3)
        });
        let w = warping(&q);
        let dense = w.transpose() * k * w;
        warp(&mut k, &q);
        for (a, b) in dense.iter().zip(k.iter()) {
            assert_eq!(a.to_bits(), b.to_bits(), "{a} against {b}");
        }
    }

    #[test]
    fn load_areas_sum_to_the_area() {
        let q = local_quad(warped_tilted(0.15)).unwrap();
        let a = quad_load_areas(&q);
        assert!((a.iter().sum::<f64>() - q.area_m2).abs() < 1e-12 * q.area_m2);
        // Shoelace area of the projected quad (independent of the Gauss rule).
        let s: f64 = (0..4)
            .map(|i| {
                let (p, r) = (q.xy[i], q.xy[(i + 1) % 4]);
                p[0] * r[1] - r[0] * p[1]
            })
            .sum::<f64>()
            / 2.0;
        assert!((s - q.area_m2).abs() < 1e-12 * s);
    }

    #[test]
    fn degenerate_and_non_convex_quads_are_refused() {
        let mut p = irregular();
        p[2] = [0.5, 0.3, 0.0]; // inside the triangle of the others: non-convex
        assert!(local_quad(p).is_none());
        let p = [[0.0; 3], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        assert!(local_quad(p).is_none());
        assert!(local_quad([[f64::NAN; 3]; 4]).is_none());
    }
}
