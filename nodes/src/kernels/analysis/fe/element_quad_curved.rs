//! Curved shell quadrilateral: the degenerated-continuum MITC4 of Dvorkin & Bathe (1984, "A
//! continuum mechanics based four-node shell element for general nonlinear analysis", Eng.
//! Comput. 1:77-88; Bathe, *Finite Element Procedures*, 2nd ed., §6.5.2-6.5.3), linear.
//!
//! Geometry `x(r, s, ζ) = Σ Nᵢ (xᵢ + ζ t/2 Vᵢ)` with the nodal directors `Vᵢ` (unit vertex
//! normals shared by the neighbouring elements, see `assemble::quad_directors`), displacements
//! `u = Σ Nᵢ (uᵢ + ζ t/2 θᵢ × Vᵢ)` with the three global rotations: a rigid motion
//! `u = ω × x` is reproduced exactly, so every covariant strain vanishes for it (zero energy
//! whatever the warping). Covariant strains `e_ij = ½(g_i·u,j + g_j·u,i)`; the transverse shears
//! `e_rζ` tied at `(0, ±1)` and `e_sζ` at `(±1, 0)` (MITC4), interpolated linearly across. They
//! are taken to the lamina frame (`e3` along `g_ζ`, the interpolated director) and the plane
//! stress law with shear (5/6) G applies there. Integration 2 x 2 in the surface and 2 points
//! through the thickness (the strains are linear in ζ up to the `1/(1 + ζ t κ)` of the metric,
//! which 2 points integrate to O((t κ)⁴)).
//!
//! Membrane: the bilinear field alone is too stiff in in-plane bending and locks on coarse
//! curved meshes (measured without them: twisted beam out of plane −8.1 %, Scordelis-Lo 4 x 4
//! −5.8 %, the dome at 8 divisions +9.2 %). Four incompatible in-plane modes, `(1 − r²)` and
//! `(1 − s²)` along the centre's lamina axes (Wilson, Taylor, Doherty & Ghaboussi 1973; as
//! CalculiX's C3D8I, into which its S4 expands), are condensed out of the element; their strains
//! less their volume mean, so constant strain states are untouched (Taylor, Beresford & Wilson
//! 1976, IJNME 10:1211).
//!
//! Drilling: the field has no stiffness for a rotation about the director. At each corner the
//! penalty `½ α G t A/4 (θᵢ·nᵢ − ωᵢ)²` ties the nodal rotation about the surface normal `nᵢ` to
//! the field's in-plane rotation `ωᵢ = ½(t₂·u,t₁ − t₁·u,t₂)` there; both are `ω·nᵢ` for a rigid
//! motion, so it adds no energy to one. α is the triangles' `drilling_alpha` (1e-3 by
//! default, the value they use, so one parameter holds both): it only has to make the otherwise
//! free drilling dof definite, and from 1e-6 to 1e-3 the results change by under 0.01 %
//! (tests_quad.rs); at 1e-1 the coarse meshes stiffen measurably (the dome at 8 divisions by
//! 0.8 %).
//!
//! Cost: every quantity that does not depend on the integration point is formed once per
//! element (the tying points' strains, linear in ζ, as two rows each; the lamina reference),
//! the strain rows are written per node from the covariant base, the eight points' strains are
//! stacked so that each sum over the points is one product (the stiffness only on and above
//! its diagonal), and the modes are condensed by a 4 x 4 Cholesky; the results take the modes'
//! map as the stiffness formed it ([`CurvedModes`]). Everything is fixed-size, on the stack.

use super::element::{plane_stress, v3, Frame};
use super::element_quad::{bilinear, gauss2, CORNERS, G, K24, U24};
use nalgebra::{Matrix3, SMatrix, Vector3};
use std::ops::SubAssign;

type Row = SMatrix<f64, 1, 24>;
/// The covariant strain rows `[e_rr, e_ss, e_ζζ, 2e_rs, 2e_rζ, 2e_sζ]` on the element dofs.
type Covariant = SMatrix<f64, 6, 24>;
/// Local strains `[ε11, ε22, γ12, γ13, γ23]` on the element dofs.
type B5 = SMatrix<f64, 5, 24>;
/// Local strains of the four incompatible modes.
type Bi = SMatrix<f64, 5, 4>;
/// Local strains (of `N` dofs or modes) at the eight integration points, five rows each.
type Stacked<const N: usize> = SMatrix<f64, 40, N>;

/// The surface geometry of a curved quad: corners and unit directors (m, global).
#[derive(Clone, Copy, Debug)]
pub(crate) struct CurvedQuad {
    pub x: [Vector3<f64>; 4],
    pub v: [Vector3<f64>; 4],
}

/// What the geometry gives at a surface point (r, s): the shape functions and their
/// derivatives, the mid-surface tangents `a_k = Σ Nᵢ,k xᵢ`, the directors' derivatives
/// `b_k = Σ Nᵢ,k Vᵢ` and `g_ζ = t/2 Σ Nᵢ Vᵢ`, so that `g_k(ζ) = a_k + ζ t/2 b_k`.
struct Surface {
    n: [f64; 4],
    d: [[f64; 4]; 2],
    a: [Vector3<f64>; 2],
    b: [Vector3<f64>; 2],
    gz: Vector3<f64>,
}

fn surface(q: &CurvedQuad, h: f64, r: f64, s: f64) -> Surface {
    let (n, d) = bilinear(r, s);
    let mut a = [Vector3::zeros(); 2];
    let mut b = [Vector3::zeros(); 2];
    let mut gz = Vector3::zeros();
    for i in 0..4 {
        for k in 0..2 {
            a[k] += q.x[i] * d[k][i];
            b[k] += q.v[i] * d[k][i];
        }
        gz += q.v[i] * (h * n[i]);
    }
    Surface { n, d, a, b, gz }
}

impl Surface {
    /// The covariant base `[g_r, g_s, g_ζ]` at ζ.
    fn base(&self, h: f64, z: f64) -> [Vector3<f64>; 3] {
        [
            self.a[0] + self.b[0] * (z * h),
            self.a[1] + self.b[1] * (z * h),
            self.gz,
        ]
    }
}

/// Writes a node's translation and rotation coefficients into row `row` of `m`.
fn put(m: &mut Covariant, row: usize, node: usize, u: &Vector3<f64>, th: &Vector3<f64>) {
    for k in 0..3 {
        m[(row, 6 * node + k)] = u[k];
        m[(row, 6 * node + 3 + k)] = th[k];
    }
}

/// The tied transverse shears: `2e_rζ` at (0, ±1) and `2e_sζ` at (±1, 0), each linear in ζ,
/// as `[ζ⁰, ζ¹]` rows; index `[e_rζ at s = +1, at −1, e_sζ at r = +1, at −1]`.
struct Tying([[Row; 2]; 4]);

/// `2e_kζ = g_k·u,ζ + g_ζ·u,k` with `u = Σ Nᵢ (uᵢ + ζ t/2 θᵢ × Vᵢ)`: the translations enter
/// through `Nᵢ,k g_ζ`, the rotations through `t/2 Nᵢ (Vᵢ × g_k) + ζ t/2 Nᵢ,k (Vᵢ × g_ζ)`
/// (`g·(θ × V) = θ·(V × g)`).
fn tying(q: &CurvedQuad, h: f64) -> Tying {
    let points = [(0.0, 1.0, 0), (0.0, -1.0, 0), (1.0, 0.0, 1), (-1.0, 0.0, 1)];
    Tying(points.map(|(r, s, k)| {
        let sf = surface(q, h, r, s);
        let mut rows = [Row::zeros(); 2];
        for i in 0..4 {
            let u = sf.gz * sf.d[k][i];
            let th0 = q.v[i].cross(&sf.a[k]) * (h * sf.n[i]);
            let th1 = q.v[i].cross(&sf.b[k]) * (h * h * sf.n[i])
                + q.v[i].cross(&sf.gz) * (h * sf.d[k][i]);
            for c in 0..3 {
                rows[0][6 * i + c] = u[c];
                rows[0][6 * i + 3 + c] = th0[c];
                rows[1][6 * i + 3 + c] = th1[c];
            }
        }
        rows
    }))
}

/// The covariant strain rows at (r, s, ζ) with the base `g` there, the shears MITC4-tied
/// (interpolated linearly between the tying points).
fn covariant_rows(
    q: &CurvedQuad,
    h: f64,
    sf: &Surface,
    g: &[Vector3<f64>; 3],
    ty: &Tying,
    (r, s, z): (f64, f64, f64),
) -> Covariant {
    let mut m = Covariant::zeros();
    for i in 0..4 {
        let (dr, ds) = (sf.d[0][i], sf.d[1][i]);
        let vg = [
            q.v[i].cross(&g[0]) * h,
            q.v[i].cross(&g[1]) * h,
            q.v[i].cross(&g[2]) * h,
        ];
        put(&mut m, 0, i, &(g[0] * dr), &(vg[0] * (z * dr)));
        put(&mut m, 1, i, &(g[1] * ds), &(vg[1] * (z * ds)));
        put(&mut m, 2, i, &Vector3::zeros(), &(vg[2] * sf.n[i]));
        put(
            &mut m,
            3,
            i,
            &(g[0] * ds + g[1] * dr),
            &((vg[0] * ds + vg[1] * dr) * z),
        );
    }
    let at = |k: usize| ty.0[k][0] + ty.0[k][1] * z;
    m.set_row(4, &(at(0) * (0.5 * (1.0 + s)) + at(1) * (0.5 * (1.0 - s))));
    m.set_row(5, &(at(2) * (0.5 * (1.0 + r)) + at(3) * (0.5 * (1.0 - r))));
    m
}

/// The lamina frame at a point (rows e1, e2, e3): `e3` along `g_ζ`, `e1` the element's
/// [`frame_reference`] made normal to `e3`, `e2 = e3 × e1`. One in-plane orientation for the
/// whole element, so that the incompatible modes' mean strain is taken in one frame (on a flat
/// element every point has the same frame).
pub(super) fn lamina_frame(g: &[Vector3<f64>; 3], reference: &Vector3<f64>) -> Frame {
    let e3 = g[2].normalize();
    let e1 = (reference - e3 * reference.dot(&e3)).normalize();
    let e2 = e3.cross(&e1);
    Matrix3::from_rows(&[e1.transpose(), e2.transpose(), e3.transpose()])
}

/// The element's in-plane reference direction: `g_s × V` at the centre (Bathe's `e1`, normal to
/// `g_s` and the director), `g_s` and `V` the mean of the corners'.
pub(super) fn frame_reference(q: &CurvedQuad) -> Vector3<f64> {
    let gs = q.x[2] + q.x[3] - q.x[0] - q.x[1];
    gs.cross(&(q.v[0] + q.v[1] + q.v[2] + q.v[3]))
}

/// The map from the covariant strains (as [`Covariant`]'s rows) to the local ones in the
/// lamina frame at a point with base `g`, the frame and det of the base (the volume Jacobian).
pub(super) fn lamina_map(
    g: &[Vector3<f64>; 3],
    reference: &Vector3<f64>,
) -> (SMatrix<f64, 5, 6>, Frame, f64) {
    let gm = Matrix3::from_columns(g);
    let det = gm.determinant();
    // Contravariant base: the rows of G⁻¹.
    let inv = gm.try_inverse().unwrap_or_else(Matrix3::zeros);
    let frame = lamina_frame(g, reference);
    // a[(i, a)] = gⁱ · e_a
    let a = inv * frame.transpose();
    // ε'_ab = Σ_ij e_ij a_ia a_jb; e_ij with i ≠ j carried as 2e_ij, counted once per pair.
    let pairs = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
    let out = [(0, 0), (1, 1), (0, 1), (0, 2), (1, 2)];
    let mut map = SMatrix::<f64, 5, 6>::zeros();
    for (o, &(p, qq)) in out.iter().enumerate() {
        let shear = if p == qq { 1.0 } else { 2.0 };
        for (k, &(i, j)) in pairs.iter().enumerate() {
            let c = if i == j {
                a[(i, p)] * a[(j, qq)]
            } else {
                // 2e_ij (a_ip a_jq + a_jp a_iq) / 2
                0.5 * (a[(i, p)] * a[(j, qq)] + a[(j, p)] * a[(i, qq)])
            };
            map[(o, k)] = shear * c;
        }
    }
    (map, frame, det)
}

/// The covariant strains (6 x 4) of the four incompatible in-plane modes at (r, s) with base
/// `g`: the displacements `(1 − r²) (a₁ e₁ + a₂ e₂) + (1 − s²) (a₃ e₁ + a₄ e₂)` along the
/// centre's lamina axes `f0`, the same through the thickness, so only the membrane components.
fn incompatible_covariant(g: &[Vector3<f64>; 3], f0: &Frame, r: f64, s: f64) -> SMatrix<f64, 6, 4> {
    let (e1, e2): (Vector3<f64>, Vector3<f64>) = (f0.row(0).transpose(), f0.row(1).transpose());
    let mut m = SMatrix::<f64, 6, 4>::zeros();
    m[(0, 0)] = -2.0 * r * g[0].dot(&e1);
    m[(0, 1)] = -2.0 * r * g[0].dot(&e2);
    m[(1, 2)] = -2.0 * s * g[1].dot(&e1);
    m[(1, 3)] = -2.0 * s * g[1].dot(&e2);
    m[(3, 0)] = -2.0 * r * g[1].dot(&e1);
    m[(3, 1)] = -2.0 * r * g[1].dot(&e2);
    m[(3, 2)] = -2.0 * s * g[0].dot(&e1);
    m[(3, 3)] = -2.0 * s * g[0].dot(&e2);
    m
}

/// The 5 x 5 law of the lamina: plane stress and transverse shear (5/6) G.
pub(super) fn lamina_law(e: f64, nu: f64) -> SMatrix<f64, 5, 5> {
    let mut c = SMatrix::<f64, 5, 5>::zeros();
    c.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&plane_stress(e, nu));
    let gs = 5.0 / 6.0 * e / (2.0 * (1.0 + nu));
    c[(3, 3)] = gs;
    c[(4, 4)] = gs;
    c
}

/// The parts of an element that every point uses: half the thickness, the tied shears, the
/// lamina reference direction and the centre's lamina frame (the incompatible modes' axes).
struct Element<'a> {
    q: &'a CurvedQuad,
    h: f64,
    ty: Tying,
    reference: Vector3<f64>,
    f0: Frame,
}

/// One point of the results: the local strains of the element dofs and of the incompatible
/// modes (not yet less their mean) and the lamina frame.
struct Point {
    b: B5,
    bi: Bi,
    frame: Frame,
}

impl<'a> Element<'a> {
    fn new(q: &'a CurvedQuad, t: f64) -> Self {
        let h = 0.5 * t;
        let reference = frame_reference(q);
        let f0 = lamina_frame(&surface(q, h, 0.0, 0.0).base(h, 0.0), &reference);
        Element {
            q,
            h,
            ty: tying(q, h),
            reference,
            f0,
        }
    }

    fn point_on(&self, sf: &Surface, (r, s, z): (f64, f64, f64)) -> Point {
        let g = sf.base(self.h, z);
        let (map, frame, _) = lamina_map(&g, &self.reference);
        let e = covariant_rows(self.q, self.h, sf, &g, &self.ty, (r, s, z));
        Point {
            b: map * e,
            bi: map * incompatible_covariant(&g, &self.f0, r, s),
            frame,
        }
    }

    /// The local strains of the element dofs and of the incompatible modes (not yet less
    /// their mean) at the 2 x 2 x 2 points in the order of [`gauss_points`], stacked five rows
    /// per point so that each sum over the points is one product, and the volume Jacobians;
    /// each surface point's geometry formed once for its two thickness points.
    fn stacked_points(&self) -> (Stacked<24>, Stacked<4>, [f64; 8]) {
        let mut b = Stacked::<24>::zeros();
        let mut bi = Stacked::<4>::zeros();
        let mut det = [0.0; 8];
        for (k, (r, s)) in gauss2().into_iter().enumerate() {
            let sf = surface(self.q, self.h, r, s);
            for (m, z) in [-G, G].into_iter().enumerate() {
                let p = 2 * k + m;
                let g = sf.base(self.h, z);
                let (map, _, d) = lamina_map(&g, &self.reference);
                let e = covariant_rows(self.q, self.h, &sf, &g, &self.ty, (r, s, z));
                b.fixed_rows_mut::<5>(5 * p).gemm(1.0, &map, &e, 0.0);
                let modes = incompatible_covariant(&g, &self.f0, r, s);
                bi.fixed_rows_mut::<5>(5 * p).gemm(1.0, &map, &modes, 0.0);
                det[p] = d;
            }
        }
        (b, bi, det)
    }
}

/// The 2 x 2 x 2 points `(r, s, ζ)`, weights 1.
#[cfg(test)]
pub(super) fn gauss_points() -> impl Iterator<Item = (f64, f64, f64)> {
    gauss2()
        .into_iter()
        .flat_map(|(r, s)| [-G, G].map(move |z| (r, s, z)))
}

/// The stiffness without drilling with the incompatible modes condensed out, the map from the
/// element dofs to the modes' amplitudes (`a = R u`) and the modes' mean strain.
fn condensed_k(el: &Element, e: f64, nu: f64) -> (K24, SMatrix<f64, 4, 24>, Bi) {
    let c = lamina_law(e, nu);
    let (b, mut bi, det) = el.stacked_points();
    // The modes' strains less their volume mean, so that they carry no constant strain and
    // the patch tests hold on any shape (the role of Taylor, Beresford & Wilson's 1976
    // correction).
    let mut mean = Bi::zeros();
    for (p, d) in det.iter().enumerate() {
        mean += bi.fixed_rows::<5>(5 * p) * *d;
    }
    mean /= det.iter().sum::<f64>();
    // C times the strains, weighted by the volume Jacobian; C is the plane-stress block and
    // the two shears' diagonal ([`lamina_law`]).
    let (cp, gs) = (c.fixed_view::<3, 3>(0, 0).into_owned(), c[(3, 3)]);
    let mut cb = Stacked::<24>::zeros();
    let mut cbi = Stacked::<4>::zeros();
    for (p, d) in det.iter().enumerate() {
        bi.fixed_rows_mut::<5>(5 * p).sub_assign(&mean);
        cb.fixed_rows_mut::<3>(5 * p)
            .gemm(*d, &cp, &b.fixed_rows::<3>(5 * p), 0.0);
        cb.fixed_rows_mut::<2>(5 * p + 3)
            .copy_from(&(b.fixed_rows::<2>(5 * p + 3) * (*d * gs)));
        cbi.fixed_rows_mut::<3>(5 * p)
            .gemm(*d, &cp, &bi.fixed_rows::<3>(5 * p), 0.0);
        cbi.fixed_rows_mut::<2>(5 * p + 3)
            .copy_from(&(bi.fixed_rows::<2>(5 * p + 3) * (*d * gs)));
    }
    let mut k = K24::zeros();
    add_upper(&mut k, 1.0, &b, &cb);
    let kau = bi.tr_mul(&cb);
    let kaa = bi.tr_mul(&cbi);
    // K_aa is positive definite for any element the quad check admits (four independent
    // in-plane modes); a failed factorisation would mean a degenerate element, which is
    // refused before, so it condenses nothing rather than panic.
    let recover = kaa
        .cholesky()
        .map(|ch| -ch.solve(&kau))
        .unwrap_or_else(SMatrix::zeros);
    add_upper(&mut k, 1.0, &kau, &recover);
    (k, recover, mean)
}

/// `K += α Aᵀ B` for a symmetric result: only the entries on and above the diagonal (the
/// rest is [`mirror_upper`]'s), each a dot product of a column of `A` with one of `B`.
fn add_upper<const N: usize>(
    k: &mut K24,
    alpha: f64,
    a: &SMatrix<f64, N, 24>,
    b: &SMatrix<f64, N, 24>,
) {
    for j in 0..24 {
        let bj = b.column(j);
        for i in 0..=j {
            k[(i, j)] += alpha * a.column(i).dot(&bj);
        }
    }
}

/// Fills the entries below the diagonal from those above ([`add_upper`]).
fn mirror_upper(k: &mut K24) {
    for j in 0..24 {
        for i in 0..j {
            k[(j, i)] = k[(i, j)];
        }
    }
}

/// The surface normal and the in-plane rotation row `ω = ½(t₂·u,t₁ − t₁·u,t₂)` at (r, s) on
/// the mid-surface, where `u,k = Σ Nᵢ,k uᵢ` (the rotations enter only off it).
fn field_rotation(q: &CurvedQuad, r: f64, s: f64) -> (Vector3<f64>, Row) {
    let sf = surface(q, 0.0, r, s);
    let [gr, gs] = sf.a;
    let n = gr.cross(&gs).normalize();
    let t1 = gr.normalize();
    let t2 = n.cross(&t1);
    // [u,r u,s] = [u,t1 u,t2] J with J[a][b] = t_a·g_b.
    let j = nalgebra::Matrix2::new(t1.dot(&gr), t1.dot(&gs), t2.dot(&gr), t2.dot(&gs));
    let ji = j.try_inverse().unwrap_or_else(nalgebra::Matrix2::zeros);
    let mut w = Row::zeros();
    for i in 0..4 {
        let d_t1 = sf.d[0][i] * ji[(0, 0)] + sf.d[1][i] * ji[(1, 0)];
        let d_t2 = sf.d[0][i] * ji[(0, 1)] + sf.d[1][i] * ji[(1, 1)];
        let c = (t2 * d_t1 - t1 * d_t2) * 0.5;
        for k in 0..3 {
            w[6 * i + k] = c[k];
        }
    }
    (n, w)
}

/// The area of the mid-surface (m²), 2 x 2 Gauss.
pub(crate) fn curved_area(q: &CurvedQuad) -> f64 {
    curved_load_areas(q).iter().sum()
}

/// What the results take from the stiffness's formation besides the displacements: the map
/// from the element dofs to the incompatible modes' amplitudes (`a = R u`) and the modes' mean
/// strain. Kept per element by the assembly, so the results pass forms no element matrix.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CurvedModes {
    recover: SMatrix<f64, 4, 24>,
    mean: Bi,
}

/// Global stiffness (24 x 24, dofs `[u, θ]` per node), drilling penalty `alpha`.
#[cfg(test)]
pub(crate) fn curved_k_global(q: &CurvedQuad, e: f64, nu: f64, t: f64, alpha: f64) -> K24 {
    curved_k_and_recovery(q, e, nu, t, alpha).0
}

/// The global stiffness and what the results need of its incompatible modes.
pub(crate) fn curved_k_and_recovery(
    q: &CurvedQuad,
    e: f64,
    nu: f64,
    t: f64,
    alpha: f64,
) -> (K24, CurvedModes) {
    let el = Element::new(q, t);
    let (mut k, recover, mean) = condensed_k(&el, e, nu);
    let gmod = e / (2.0 * (1.0 + nu));
    let kd = alpha * gmod * t * curved_area(q) / 4.0;
    // The four corners' penalty rows `θᵢ·nᵢ − ωᵢ`.
    let mut w = SMatrix::<f64, 4, 24>::zeros();
    for (i, [r, s]) in CORNERS.iter().enumerate() {
        let (n, wi) = field_rotation(q, *r, *s);
        w.set_row(i, &(-wi));
        for k3 in 0..3 {
            w[(i, 6 * i + 3 + k3)] += n[k3];
        }
    }
    add_upper(&mut k, kd, &w, &w);
    mirror_upper(&mut k);
    (k, CurvedModes { recover, mean })
}

/// The results' frame, N (N/m) and M (N·m/m) at each natural point `(r, s)` of `points`, from
/// the global element displacements and the modes kept from the stiffness
/// ([`curved_k_and_recovery`]).
pub(crate) fn curved_resultants<const P: usize>(
    q: &CurvedQuad,
    modes: &CurvedModes,
    ue: &U24,
    e: f64,
    nu: f64,
    t: f64,
    points: [(f64, f64); P],
) -> [(Frame, Vector3<f64>, Vector3<f64>); P] {
    let el = Element::new(q, t);
    let amplitudes = modes.recover * ue;
    points.map(|rs| point_resultants(&el, ue, &amplitudes, &modes.mean, rs, (e, nu, t)))
}

/// Consistent shares of a uniform area load, `∫ Nᵢ dA` over the mid-surface (m²).
pub(crate) fn curved_load_areas(q: &CurvedQuad) -> [f64; 4] {
    let mut a = [0.0; 4];
    for (r, s) in gauss2() {
        let sf = surface(q, 0.0, r, s);
        let da = sf.a[0].cross(&sf.a[1]).norm();
        for i in 0..4 {
            a[i] += sf.n[i] * da;
        }
    }
    a
}

/// Membrane forces N (N/m) and moments M (N·m/m) at `(r, s)` on the mid-surface, in the
/// lamina frame there (returned), from the global element displacements and the incompatible
/// modes' amplitudes: `M` from the strains' gradient through the thickness between the two
/// Gauss points.
fn point_resultants(
    el: &Element,
    ue: &U24,
    modes: &SMatrix<f64, 4, 1>,
    mean: &Bi,
    (r, s): (f64, f64),
    (e, nu, t): (f64, f64, f64),
) -> (Frame, Vector3<f64>, Vector3<f64>) {
    let c = plane_stress(e, nu);
    let sf = surface(el.q, el.h, r, s);
    let strain = |z: f64| {
        let p = el.point_on(&sf, (r, s, z));
        (p.b * ue + (p.bi - mean) * modes, p.frame)
    };
    let ((ep, frame), (em, _)) = (strain(G), strain(-G));
    let dz = 2.0 * G * sf.gz.norm();
    let eps = Vector3::new(ep[0] + em[0], ep[1] + em[1], ep[2] + em[2]) * 0.5;
    let kap = Vector3::new(ep[0] - em[0], ep[1] - em[1], ep[2] - em[2]) / dz;
    (frame, c * eps * t, c * kap * (t * t * t / 12.0))
}

/// The global stiffness and the map from the element dofs to the incompatible modes.
#[cfg(test)]
pub(super) fn curved_k_and_modes(
    q: &CurvedQuad,
    e: f64,
    nu: f64,
    t: f64,
    alpha: f64,
) -> (K24, SMatrix<f64, 4, 24>) {
    let (k, modes) = curved_k_and_recovery(q, e, nu, t, alpha);
    (k, modes.recover)
}

/// Local strains (5 x 24) at (r, s, ζ), the lamina frame and the volume Jacobian there.
#[cfg(test)]
fn local_b(q: &CurvedQuad, t: f64, r: f64, s: f64, z: f64) -> (B5, Frame, f64) {
    let el = Element::new(q, t);
    let sf = surface(q, el.h, r, s);
    let p = el.point_on(&sf, (r, s, z));
    (p.b, p.frame, lamina_map(&sf.base(el.h, z), &el.reference).2)
}

/// A curved quad from corners and directors.
pub(crate) fn curved_quad(x: [[f64; 3]; 4], v: [Vector3<f64>; 4]) -> CurvedQuad {
    CurvedQuad { x: x.map(v3), v }
}

#[cfg(test)]
mod tests {
    use super::super::element_quad::tests::{irregular, rigid_modes};
    use super::*;
    use nalgebra::SymmetricEigen;

    /// A warped, tilted quad with directors off the normals (as vertex normals of a curved
    /// mesh are): the corners of `irregular` at heights ±h, rotated, directors tilted by ~0.2.
    fn warped(h: f64) -> CurvedQuad {
        let r = nalgebra::Rotation3::from_euler_angles(0.4, -0.7, 1.1);
        let mut p = irregular();
        let mut v = [Vector3::zeros(); 4];
        for (i, x) in p.iter_mut().enumerate() {
            x[2] = if i % 2 == 0 { h } else { -h };
            let tilt = Vector3::new(0.2 * (x[0] - 1.0), 0.15 * (x[1] - 0.7), 1.0).normalize();
            *x = (r * v3(*x)).into();
            v[i] = r * tilt;
        }
        curved_quad(p, v)
    }

    #[test]
    fn curved_rigid_body_motions_have_zero_energy_and_there_are_exactly_six() {
        // Flat and warped (h = 0.15 on ~2 m), directors off the normals: rigid motion gives
        // K u = 0 to roundoff (1e-10 of ‖K‖ ‖u‖), and the 7th-smallest eigenvalue is well
        // above roundoff (no spurious mode, drilling included).
        for h in [0.0, 0.15] {
            let q = warped(h);
            let k = curved_k_global(&q, 30e9, 0.2, 0.1, 1e-3);
            let kn = k.norm();
            for u in rigid_modes(&q.x.map(|x| x.into())) {
                let r = (k * u).norm() / (kn * u.norm());
                assert!(r < 1e-12, "h {h}: {r}");
            }
            let mut ev: Vec<f64> = SymmetricEigen::new(k).eigenvalues.iter().copied().collect();
            ev.sort_by(f64::total_cmp);
            assert!(ev[5].abs() < 1e-10 * ev[23], "h {h}: {ev:?}");
            assert!(ev[6] > 1e-9 * ev[23], "h {h}: 7th {} of {}", ev[6], ev[23]);
        }
    }

    /// The flat irregular quad with directors = the plane normal, in the plane z = 0.
    fn flat() -> CurvedQuad {
        curved_quad(irregular(), [Vector3::z(); 4])
    }

    #[test]
    fn curved_constant_membrane_strain_is_reproduced_exactly() {
        // Flat element: u = a x + b y, v = c x + d y, θz = (c − b)/2 gives the strain
        // [a, d, b + c] and no transverse shear at every point; energy ½ εᵀ C ε t A.
        let q = flat();
        let (a, b, c, d) = (1e-3, -4e-4, 7e-4, 2e-4);
        let mut u = U24::zeros();
        for i in 0..4 {
            let [x, y, _] = irregular()[i];
            u[6 * i] = a * x + b * y;
            u[6 * i + 1] = c * x + d * y;
            u[6 * i + 5] = 0.5 * (c - b);
        }
        for (r, s, z) in [(0.3, -0.8, 0.5), (-0.5, 0.6, -1.0), (0.0, 0.0, 0.0)] {
            let (bm, frame, _) = local_b(&q, 0.1, r, s, z);
            // rotate the global strain into the point's lamina frame
            let eg = Matrix3::new(a, 0.5 * (b + c), 0.0, 0.5 * (b + c), d, 0.0, 0.0, 0.0, 0.0);
            let el = frame * eg * frame.transpose();
            let want = [el[(0, 0)], el[(1, 1)], 2.0 * el[(0, 1)], 0.0, 0.0];
            let got = bm * u;
            for (g, w) in got.iter().zip(want) {
                assert!((g - w).abs() < 1e-15, "{got} vs {want:?}");
            }
        }
        let k = curved_k_global(&q, 30e9, 0.2, 0.1, 1e-3);
        let eps = Vector3::new(a, d, b + c);
        let want =
            0.5 * (eps.transpose() * plane_stress(30e9, 0.2) * eps)[0] * 0.1 * curved_area(&q);
        let got = 0.5 * (u.transpose() * k * u)[0];
        assert!((got - want).abs() < 1e-10 * want, "{got} vs {want}");
    }

    #[test]
    fn curved_constant_curvature_is_reproduced_with_zero_shear() {
        // Flat element: w = −(kx x² + ky y² + kxy x y)/2, θx = w,y, θy = −w,x: bending strain
        // z κ at every point (frame as above), zero transverse shear, energy ½ κᵀ D κ A.
        let q = flat();
        let t = 0.1;
        let (kx, ky, kxy) = (2e-3, -1e-3, 5e-4);
        let mut u = U24::zeros();
        for i in 0..4 {
            let [x, y, _] = irregular()[i];
            u[6 * i + 2] = -(kx * x * x + ky * y * y + kxy * x * y) / 2.0;
            u[6 * i + 3] = -(ky * y + kxy * x / 2.0);
            u[6 * i + 4] = kx * x + kxy * y / 2.0;
        }
        for (r, s, z) in [(0.3, -0.8, 0.5), (-0.5, 0.6, -1.0), (0.2, 0.1, G)] {
            let (bm, frame, _) = local_b(&q, t, r, s, z);
            let zz = z * t / 2.0;
            let kg = Matrix3::new(kx, 0.5 * kxy, 0.0, 0.5 * kxy, ky, 0.0, 0.0, 0.0, 0.0);
            let kl = frame * kg * frame.transpose() * zz;
            let want = [kl[(0, 0)], kl[(1, 1)], 2.0 * kl[(0, 1)], 0.0, 0.0];
            let got = bm * u;
            for (g, w) in got.iter().zip(want) {
                assert!((g - w).abs() < 1e-16, "{got} vs {want:?}");
            }
        }
        let k = curved_k_global(&q, 30e9, 0.2, t, 1e-3);
        let kap = Vector3::new(kx, ky, kxy);
        let d = plane_stress(30e9, 0.2) * (t * t * t / 12.0);
        let want = 0.5 * (kap.transpose() * d * kap)[0] * curved_area(&q);
        let got = 0.5 * (u.transpose() * k * u)[0];
        assert!((got - want).abs() < 1e-10 * want, "{got} vs {want}");
    }

    #[test]
    fn curved_load_areas_of_a_flat_quad_are_the_shoelace_area() {
        let q = flat();
        let p = irregular();
        let s: f64 = (0..4)
            .map(|i| p[i][0] * p[(i + 1) % 4][1] - p[(i + 1) % 4][0] * p[i][1])
            .sum::<f64>()
            / 2.0;
        assert!((curved_area(&q) - s).abs() < 1e-12 * s);
    }
}
