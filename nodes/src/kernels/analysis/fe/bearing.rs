//! Elastic bearings under the supports: a Winkler foundation of modulus `k_s` (N/m³) over the
//! part of the shell inside each support's ball, in the support's fixed translations.
//!
//! Why: a pad that holds the mesh's vertices within its radius holds a region that grows and
//! moves with the mesh (on a narrow wedge of shell at the outline, 3-4 vertices at 1 m and 15-29
//! at 0.25 m). The bearing acts on the surface itself, `K = k_s ∫_(element ∩ ball) Nᵀ N dA`
//! with the element's own translational shape functions (linear on triangles, bilinear on
//! quads), so the region it holds is the same at every mesh.
//!
//! Integration: each element's parameter cell is split four ways (triangles into triangles,
//! quads into parameter squares) until a cell is wholly inside the ball (all its mapped
//! corners inside: the mapped cell lies in their convex hull), wholly outside (its corners'
//! bounding sphere misses the ball), or no longer than [`CELL_FRACTION`] of the radius. Whole
//! cells are integrated exactly (7-point degree-5 rule on triangles, 3 x 3 Gauss on squares);
//! a cut cell is clipped at the points where its edges cross the ball's surface (found by
//! bisection) and the polygon integrated with the 7-point rule. The chord between two
//! crossings leaves out or adds the segment between chord and circle, `L³ / (12 ρ)` for a cell
//! of size `L` on a circle of radius `ρ`; over the `2 π ρ / L` cut cells of a whole disc that
//! is `π L² / 6`, a relative area error of `(L / r)² / 6` = 4e-5 at `L = r / 64`. Not seen: a
//! cell edge whose both ends are outside while its middle dips into the ball (at most
//! `L³ / (8 r)` per such cell).

use super::element::v3;
use super::pads::support_zones;
use rayon::prelude::*;
use std::collections::BTreeMap;

/// The largest cut cell, as a fraction of the ball's radius (see the module's error estimate).
pub const CELL_FRACTION: f64 = 1.0 / 64.0;

/// Cells are split at most this many times (a bound on the work for a ball far smaller than
/// an element; at 40 splits the cell is 1e-12 of the element).
const MAX_DEPTH: usize = 40;

/// One support's bearing.
#[derive(Clone, Debug, PartialEq)]
pub struct BearingPad {
    /// The support vertex (its reactions are the bearing's, summed).
    pub support: u32,
    /// The global translations `[x, y, z]` the bearing acts in.
    pub directions: [bool; 3],
    /// Subgrade modulus `k_s`, N/m³.
    pub stiffness_n_m3: f64,
    /// `∫ N_a N_b dA` over the shell inside the ball (m²), per pair of nodes `a <= b` (an off-
    /// diagonal entry stands for both `(a, b)` and `(b, a)`), in node order.
    pub area_matrix: Vec<([u32; 2], f64)>,
}

impl BearingPad {
    /// The area it bears on, `∫ dA = Σ_ab ∫ N_a N_b dA` (the shape functions sum to one).
    pub fn area_m2(&self) -> f64 {
        self.area_matrix
            .iter()
            .map(|&([a, b], m)| if a == b { m } else { 2.0 * m })
            .sum()
    }
}

/// Errors of the bearing pads.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum BearingError {
    #[error("support_pad_radius_m = {value} is invalid for a bearing: give a radius > 0 m (a bearing of no area holds nothing)")]
    Radius { value: f64 },
    #[error("pad_bearing_stiffness_n_m3 = {value} is invalid: give a finite value > 0 N/m3")]
    Stiffness { value: f64 },
    #[error("the bearings of supports at vertices {first} and {second} overlap ({distance_m:.3} m apart, under twice the pad radius {radius_m} m): lower support_pad_radius_m below {half:.3} m or join the supports", half = distance_m / 2.0)]
    Overlap {
        first: u32,
        second: u32,
        distance_m: f64,
        radius_m: f64,
    },
}

/// An element as the integration sees it: its corners and shape functions.
#[derive(Clone, Copy)]
enum Element {
    /// Parameters `(ξ, η)`, `ξ, η >= 0`, `ξ + η <= 1`; `N = [1 − ξ − η, ξ, η]`.
    Triangle([[f64; 3]; 3]),
    /// Parameters in `[−1, 1]²`, corners counter-clockwise from `(−1, −1)`; bilinear `N`.
    Quad([[f64; 3]; 4]),
}

const QUAD_CORNERS: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];

impl Element {
    fn len(&self) -> usize {
        match self {
            Element::Triangle(_) => 3,
            Element::Quad(_) => 4,
        }
    }

    fn shape(&self, s: [f64; 2]) -> [f64; 4] {
        match self {
            Element::Triangle(_) => [1.0 - s[0] - s[1], s[0], s[1], 0.0],
            Element::Quad(_) => {
                QUAD_CORNERS.map(|c| 0.25 * (1.0 + c[0] * s[0]) * (1.0 + c[1] * s[1]))
            }
        }
    }

    fn point(&self, s: [f64; 2]) -> [f64; 3] {
        let n = self.shape(s);
        let p = self.corners();
        std::array::from_fn(|k| (0..self.len()).map(|i| n[i] * p[i][k]).sum())
    }

    fn corners(&self) -> [[f64; 3]; 4] {
        match *self {
            Element::Triangle(p) => [p[0], p[1], p[2], p[2]],
            Element::Quad(p) => p,
        }
    }

    /// `|x_ξ × x_η|`: area of the surface per unit parameter area.
    fn jacobian(&self, s: [f64; 2]) -> f64 {
        let p = self.corners();
        let (dxi, deta): ([f64; 3], [f64; 3]) = match self {
            Element::Triangle(_) => (sub(p[1], p[0]), sub(p[2], p[0])),
            Element::Quad(_) => {
                let d = |dir: usize| -> [f64; 3] {
                    std::array::from_fn(|k| {
                        (0..4)
                            .map(|i| {
                                let c = QUAD_CORNERS[i];
                                let dn = if dir == 0 {
                                    0.25 * c[0] * (1.0 + c[1] * s[1])
                                } else {
                                    0.25 * c[1] * (1.0 + c[0] * s[0])
                                };
                                dn * p[i][k]
                            })
                            .sum()
                    })
                };
                (d(0), d(1))
            }
        };
        v3(dxi).cross(&v3(deta)).norm()
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    (v3(a) - v3(b)).into()
}
fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (v3(a) - v3(b)).norm()
}

/// The ball the bearing acts in.
#[derive(Clone, Copy)]
struct Ball {
    centre: [f64; 3],
    radius: f64,
}

impl Ball {
    /// Negative inside, positive outside.
    fn level(&self, x: [f64; 3]) -> f64 {
        (v3(x) - v3(self.centre)).norm_squared() - self.radius * self.radius
    }
}

/// Radon's 7-point rule on a triangle, exact to degree 5 (Stroud 1971, T2:5-1): barycentric
/// points and weights (summing to 1).
fn radon_rule() -> [([f64; 3], f64); 7] {
    let r = 15f64.sqrt();
    let (a1, a2) = ((6.0 - r) / 21.0, (6.0 + r) / 21.0);
    let (w1, w2) = ((155.0 - r) / 1200.0, (155.0 + r) / 1200.0);
    let third = 1.0 / 3.0;
    [
        ([third, third, third], 9.0 / 40.0),
        ([a1, a1, 1.0 - 2.0 * a1], w1),
        ([a1, 1.0 - 2.0 * a1, a1], w1),
        ([1.0 - 2.0 * a1, a1, a1], w1),
        ([a2, a2, 1.0 - 2.0 * a2], w2),
        ([a2, 1.0 - 2.0 * a2, a2], w2),
        ([1.0 - 2.0 * a2, a2, a2], w2),
    ]
}

/// Adds `∫ N_i N_j dA` over the parameter triangle `t` (signed by its orientation) to `m`.
fn add_triangle(e: &Element, t: [[f64; 2]; 3], m: &mut [[f64; 4]; 4]) {
    let area = 0.5
        * ((t[1][0] - t[0][0]) * (t[2][1] - t[0][1]) - (t[2][0] - t[0][0]) * (t[1][1] - t[0][1]));
    if area == 0.0 {
        return;
    }
    for (b, w) in radon_rule() {
        let s = [
            b[0] * t[0][0] + b[1] * t[1][0] + b[2] * t[2][0],
            b[0] * t[0][1] + b[1] * t[1][1] + b[2] * t[2][1],
        ];
        add_point(e, s, w * area, m);
    }
}

fn add_point(e: &Element, s: [f64; 2], weight: f64, m: &mut [[f64; 4]; 4]) {
    let n = e.shape(s);
    let wj = weight * e.jacobian(s);
    for i in 0..e.len() {
        for j in 0..e.len() {
            m[i][j] += wj * n[i] * n[j];
        }
    }
}

/// Adds the integral over the parameter rectangle `[a, b]` by 3 x 3 Gauss points (exact for
/// the bilinear products times a flat quad's bilinear Jacobian).
fn add_rectangle(e: &Element, a: [f64; 2], b: [f64; 2], m: &mut [[f64; 4]; 4]) {
    let g = (0.6f64).sqrt();
    let rule = [(-g, 5.0 / 9.0), (0.0, 8.0 / 9.0), (g, 5.0 / 9.0)];
    let (hx, hy) = (0.5 * (b[0] - a[0]), 0.5 * (b[1] - a[1]));
    let (cx, cy) = (0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]));
    for (x, wx) in rule {
        for (y, wy) in rule {
            add_point(e, [cx + hx * x, cy + hy * y], wx * wy * hx * hy, m);
        }
    }
}

/// The parameter point where the ball's surface crosses the edge `a`-`b` of a cell, `a`
/// inside and `b` outside (or the reverse), by bisection.
fn crossing(e: &Element, ball: &Ball, a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    let at = |s: f64| [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
    let inside_a = ball.level(e.point(a)) <= 0.0;
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..52 {
        let mid = 0.5 * (lo + hi);
        if (ball.level(e.point(at(mid))) <= 0.0) == inside_a {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    at(0.5 * (lo + hi))
}

/// Integrates over the part of the parameter cell `cell` (3 corners: a triangle, 4: a
/// rectangle) inside the ball.
fn integrate_cell(
    e: &Element,
    ball: &Ball,
    cell: &[[f64; 2]],
    depth: usize,
    m: &mut [[f64; 4]; 4],
) {
    let mapped: Vec<[f64; 3]> = cell.iter().map(|&s| e.point(s)).collect();
    let level: Vec<f64> = mapped.iter().map(|&x| ball.level(x)).collect();
    if level.iter().all(|&l| l <= 0.0) {
        if cell.len() == 3 {
            add_triangle(e, [cell[0], cell[1], cell[2]], m);
        } else {
            add_rectangle(e, cell[0], cell[2], m);
        }
        return;
    }
    let k = mapped.len() as f64;
    let centroid: [f64; 3] = std::array::from_fn(|i| mapped.iter().map(|x| x[i]).sum::<f64>() / k);
    let reach = mapped
        .iter()
        .map(|&x| distance(x, centroid))
        .fold(0.0, f64::max);
    if distance(centroid, ball.centre) > ball.radius + reach {
        return;
    }
    let size = (0..mapped.len())
        .map(|i| distance(mapped[i], mapped[(i + 1) % mapped.len()]))
        .fold(0.0, f64::max);
    if size <= CELL_FRACTION * ball.radius || depth >= MAX_DEPTH {
        // Clip at the edges' crossings (Sutherland-Hodgman against the ball).
        let mut polygon: Vec<[f64; 2]> = Vec::with_capacity(cell.len() + 2);
        for i in 0..cell.len() {
            let j = (i + 1) % cell.len();
            let (inside_i, inside_j) = (level[i] <= 0.0, level[j] <= 0.0);
            if inside_i {
                polygon.push(cell[i]);
            }
            if inside_i != inside_j {
                polygon.push(crossing(e, ball, cell[i], cell[j]));
            }
        }
        for w in 1..polygon.len().saturating_sub(1) {
            add_triangle(e, [polygon[0], polygon[w], polygon[w + 1]], m);
        }
        return;
    }
    let mid = |a: [f64; 2], b: [f64; 2]| [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
    if cell.len() == 3 {
        let (a, b, c) = (cell[0], cell[1], cell[2]);
        let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
        for t in [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]] {
            integrate_cell(e, ball, &t, depth + 1, m);
        }
    } else {
        let (a, c) = (cell[0], cell[2]);
        let o = mid(a, c);
        for (lo, hi) in [
            (a, o),
            ([o[0], a[1]], [c[0], o[1]]),
            (o, c),
            ([a[0], o[1]], [o[0], c[1]]),
        ] {
            integrate_cell(
                e,
                ball,
                &[lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]],
                depth + 1,
                m,
            );
        }
    }
}

/// `∫ N_i N_j dA` over the part of the triangle `p` inside the ball of `radius` around
/// `centre` (m²).
pub fn triangle_ball_matrix(p: [[f64; 3]; 3], centre: [f64; 3], radius: f64) -> [[f64; 3]; 3] {
    let e = Element::Triangle(p);
    let mut m = [[0.0; 4]; 4];
    integrate_cell(
        &e,
        &Ball { centre, radius },
        &[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
        0,
        &mut m,
    );
    std::array::from_fn(|i| std::array::from_fn(|j| m[i][j]))
}

/// `∫ N_i N_j dA` (bilinear `N`) over the part of the quad `p` (corners counter-clockwise)
/// inside the ball of `radius` around `centre` (m²).
pub fn quad_ball_matrix(p: [[f64; 3]; 4], centre: [f64; 3], radius: f64) -> [[f64; 4]; 4] {
    let e = Element::Quad(p);
    let mut m = [[0.0; 4]; 4];
    integrate_cell(&e, &Ball { centre, radius }, &QUAD_CORNERS, 0, &mut m);
    m
}

/// The bearings of `supports` (those fixed in a translation): per support, the area matrix of
/// the elements (`triangles`, `quads`) with a vertex in its ball of `radius_m`, reached along
/// `walk_triangles` as a pad is ([`super::pads::support_zones`]). Balls of two supports must
/// not overlap (a point of the shell would bear twice).
pub fn bearing_pads(
    nodes: &[[f64; 3]],
    walk_triangles: &[[u32; 3]],
    triangles: &[[u32; 3]],
    quads: &[[u32; 4]],
    supports: &[(u32, [bool; 6])],
    radius_m: f64,
    stiffness_n_m3: f64,
) -> Result<Vec<BearingPad>, BearingError> {
    if !(radius_m.is_finite() && radius_m > 0.0) {
        return Err(BearingError::Radius { value: radius_m });
    }
    if !(stiffness_n_m3.is_finite() && stiffness_n_m3 > 0.0) {
        return Err(BearingError::Stiffness {
            value: stiffness_n_m3,
        });
    }
    // One bearing per support vertex (repeated supports OR-ed, as the supports are).
    let mut borne: Vec<(u32, [bool; 3])> = Vec::new();
    for &(v, f) in supports.iter().filter(|s| s.1[..3].iter().any(|&f| f)) {
        match borne.iter_mut().find(|b| b.0 == v) {
            Some(b) => (0..3).for_each(|k| b.1[k] |= f[k]),
            None => borne.push((v, [f[0], f[1], f[2]])),
        }
    }
    for (i, a) in borne.iter().enumerate() {
        for b in &borne[i + 1..] {
            let d = distance(nodes[a.0 as usize], nodes[b.0 as usize]);
            if d < 2.0 * radius_m {
                return Err(BearingError::Overlap {
                    first: a.0,
                    second: b.0,
                    distance_m: d,
                    radius_m,
                });
            }
        }
    }
    let centres: Vec<u32> = borne.iter().map(|b| b.0).collect();
    let zones = support_zones(nodes, walk_triangles, &centres, radius_m);
    let elements: Vec<(Vec<u32>, Element)> = triangles
        .iter()
        .map(|t| (t.to_vec(), Element::Triangle(t.map(|v| nodes[v as usize]))))
        .chain(
            quads
                .iter()
                .map(|q| (q.to_vec(), Element::Quad(q.map(|v| nodes[v as usize])))),
        )
        .collect();
    // Per element, per ball it is reached by: the element's matrix (in parallel, summed in
    // element order below, so the same bits on any number of threads).
    let per_element: Vec<Vec<(usize, [[f64; 4]; 4])>> = elements
        .par_iter()
        .map(|(vertices, e)| {
            let mut balls: Vec<usize> = vertices
                .iter()
                .flat_map(|&v| zones.zones_of[v as usize].iter().map(|&z| z as usize))
                .collect();
            balls.sort_unstable();
            balls.dedup();
            balls
                .into_iter()
                .map(|z| {
                    let ball = Ball {
                        centre: zones.centres[z],
                        radius: radius_m,
                    };
                    let mut m = [[0.0; 4]; 4];
                    let cell: &[[f64; 2]] = match e {
                        Element::Triangle(_) => &[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
                        Element::Quad(_) => &QUAD_CORNERS,
                    };
                    integrate_cell(e, &ball, cell, 0, &mut m);
                    (z, m)
                })
                .collect()
        })
        .collect();
    let mut sums: Vec<BTreeMap<[u32; 2], f64>> = vec![BTreeMap::new(); borne.len()];
    for ((vertices, _), parts) in elements.iter().zip(&per_element) {
        for (z, m) in parts {
            for (i, &a) in vertices.iter().enumerate() {
                for (j, &b) in vertices.iter().enumerate() {
                    // Each unordered pair once: the upper entry, from (i, j) with a <= b.
                    if a < b || (a == b && i == j) {
                        *sums[*z].entry([a, b]).or_insert(0.0) += m[i][j];
                    }
                }
            }
        }
    }
    Ok(borne
        .iter()
        .zip(sums)
        .map(|(&(support, directions), s)| BearingPad {
            support,
            directions,
            stiffness_n_m3,
            area_matrix: s.into_iter().filter(|e| e.1 != 0.0).collect(),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::super::models::{grid, grid_quads};
    use super::super::tests::on_one_and_two_threads;
    use super::super::{analyze_shell, Loads, Material, ShellModel, ShellResults, SolverOptions};
    use super::*;

    const PIN: [bool; 6] = [true, true, true, false, false, false];
    /// The integration's relative area error, from the module's estimate `(L / r)² / 6` =
    /// 4e-5, with room for the cells that are not cut along a whole circle.
    const AREA_TOL: f64 = 1e-4;

    /// Nodes, triangles and quads of a plate.
    type Plate = (Vec<[f64; 3]>, Vec<[u32; 3]>, Vec<[u32; 4]>);

    /// An `n x m` grid of spacing `h` (triangles, and the same cells as quads), its interior
    /// vertices moved off the grid by up to `jitter` of `h` in a fixed pattern.
    fn plate(n: usize, m: usize, h: f64, jitter: f64) -> Plate {
        let (nodes, tris) = grid(n, m, false, |i, j| {
            let interior = i > 0 && j > 0 && i < n && j < m;
            let (dx, dy) = if interior {
                (
                    jitter * (((i * 7 + j * 3) % 5) as f64 / 2.0 - 1.0),
                    jitter * (((i * 2 + j * 5) % 7) as f64 / 3.0 - 1.0),
                )
            } else {
                (0.0, 0.0)
            };
            [h * (i as f64 + dx), h * (j as f64 + dy), 0.0]
        });
        (nodes, tris, grid_quads(n, m))
    }

    fn model<'a>(
        nodes: &'a [[f64; 3]],
        tris: &'a [[u32; 3]],
        quads: &'a [[u32; 4]],
        supports: &'a [(u32, [bool; 6])],
        loads: &'a Loads,
        bearings: &'a [BearingPad],
    ) -> ShellModel<'a> {
        ShellModel {
            nodes,
            triangles: tris,
            quads,
            supports,
            thickness_m: 0.1,
            material: Material::c30_37(),
            loads,
            rigid_footings: &[],
            bearings,
        }
    }

    /// A plate wholly on a bearing under a uniform load q: it sinks rigidly by w = q / k_s
    /// (the shell is unstrained; the consistent loads of linear triangles and bilinear quads
    /// equal the bearing's consistent matrix times a uniform w). Tolerance: roundoff, 1e-9.
    #[test]
    fn a_plate_wholly_on_the_bearing_sinks_by_q_over_k() {
        let (n, h) = (8, 0.5);
        let (nodes, tris, quads) = plate(n, n, h, 0.2);
        let centre = (n / 2 * (n + 1) + n / 2) as u32;
        let (q, k) = (5.0e3, 2.0e7);
        let loads = Loads {
            area_load_pa: q,
            ..Default::default()
        };
        for quad_mesh in [false, true] {
            let (t, qd): (&[[u32; 3]], &[[u32; 4]]) = if quad_mesh {
                (&[], &quads)
            } else {
                (&tris, &[])
            };
            let pads = bearing_pads(&nodes, &tris, t, qd, &[(centre, PIN)], 10.0, k).unwrap();
            let r = analyze_shell(
                &model(&nodes, t, qd, &[], &loads, &pads),
                &SolverOptions::default(),
            )
            .unwrap();
            for d in &r.displacements {
                assert!(
                    (d[2] / (-q / k) - 1.0).abs() < 1e-9,
                    "quads {quad_mesh}: {d:?}"
                );
                assert!(d[0].abs() + d[1].abs() < 1e-9 * q / k, "{d:?}");
            }
            // The bearing carries the load, reported at its support vertex.
            let area = (n as f64 * h).powi(2);
            assert_eq!(r.reactions.len(), 1);
            assert!(
                (r.reactions[0].1[2] / (q * area) - 1.0).abs() < 1e-9,
                "{:?}",
                r.reactions
            );
            assert!((pads[0].area_m2() / area - 1.0).abs() < 1e-12);
        }
    }

    /// The pad's area `Σ m_ab` over a disc of radius r wholly inside a mesh (irregular
    /// triangles and quads) is π r² within [`AREA_TOL`] at every spacing.
    #[test]
    fn a_disc_inside_the_mesh_bears_on_pi_r_squared_at_every_spacing() {
        let r = 1.5;
        for (n, h) in [(8, 1.0), (16, 0.5), (32, 0.25)] {
            let (nodes, tris, quads) = plate(n, n, h, 0.2);
            let centre = (n / 2 * (n + 1) + n / 2) as u32;
            for quad_mesh in [false, true] {
                let (t, qd): (&[[u32; 3]], &[[u32; 4]]) = if quad_mesh {
                    (&[], &quads)
                } else {
                    (&tris, &[])
                };
                let pads = bearing_pads(&nodes, &tris, t, qd, &[(centre, PIN)], r, 1.0).unwrap();
                let area = pads[0].area_m2();
                let disc = std::f64::consts::PI * r * r;
                assert!(
                    (area / disc - 1.0).abs() < AREA_TOL,
                    "h {h}, quads {quad_mesh}: {area} vs {disc}"
                );
            }
        }
    }

    /// At a corner of a mesh (a wedge of shell: the square's 90°, and a 45° corner of a sheared
    /// grid) the pad bears on the disc's sector, `θ r² / 2`, within [`AREA_TOL`] at 1 / 0.5 /
    /// 0.25 m.
    #[test]
    fn a_pad_at_a_corner_bears_on_the_same_sector_at_every_spacing() {
        let r = 1.5;
        let s = std::f64::consts::FRAC_1_SQRT_2;
        for (angle, shear) in [
            (std::f64::consts::FRAC_PI_2, false),
            (std::f64::consts::FRAC_PI_4, true),
        ] {
            for (n, h) in [(6, 1.0), (12, 0.5), (24, 0.25)] {
                let (nodes, tris) = grid(n, n, false, |i, j| {
                    let (x, y) = (h * i as f64, h * j as f64);
                    if shear {
                        [x + s * y, s * y, 0.0]
                    } else {
                        [x, y, 0.0]
                    }
                });
                let quads = grid_quads(n, n);
                for (t, qd) in [(&tris[..], &[][..]), (&[][..], &quads[..])] {
                    let pads = bearing_pads(&nodes, &tris, t, qd, &[(0, PIN)], r, 1.0).unwrap();
                    let sector = 0.5 * angle * r * r;
                    let area = pads[0].area_m2();
                    assert!(
                        (area / sector - 1.0).abs() < AREA_TOL,
                        "{angle} h {h}: {area} vs {sector}"
                    );
                }
            }
        }
    }

    fn held_or_borne(
        nodes: &[[f64; 3]],
        tris: &[[u32; 3]],
        corner: u32,
        radius: f64,
        k: Option<f64>,
    ) -> ShellResults {
        let loads = Loads {
            self_weight: true,
            ..Default::default()
        };
        let supports = [(corner, PIN), (0, PIN)];
        match k {
            Some(k) => {
                let pads = bearing_pads(nodes, tris, tris, &[], &supports, radius, k).unwrap();
                analyze_shell(
                    &model(nodes, tris, &[], &[], &loads, &pads),
                    &SolverOptions::default(),
                )
            }
            None => {
                // The region a very stiff bearing holds: every vertex of an element it bears on.
                let pads = bearing_pads(nodes, tris, tris, &[], &supports, radius, 1.0).unwrap();
                let held: Vec<(u32, [bool; 6])> = pads
                    .iter()
                    .flat_map(|p| {
                        p.area_matrix
                            .iter()
                            .filter(|e| e.0[0] == e.0[1])
                            .map(|e| (e.0[0], PIN))
                    })
                    .collect();
                analyze_shell(
                    &model(nodes, tris, &[], &held, &loads, &[]),
                    &SolverOptions::default(),
                )
            }
        }
        .unwrap()
    }

    /// A 6 x 4 m plate (t = 0.1 m) on bearings of r = 1.2 m at two corners of one long side,
    /// under self-weight, for k_s from 1e3 to 1e18 N/m³ (from far softer than the plate to far
    /// stiffer): every one solves, the reactions balance the loads, and stiffer bearings move
    /// less. As k_s grows the bearing holds every vertex of every element it bears on (a
    /// linear field zero on part of an element is zero on all of it), the region held by
    /// pinning those vertices; the gap closes as 1 / k_s, set by the least-covered vertex
    /// (0.25 % of a full vertex's area here, the ball grazing its element): 0.45 % at 1e14
    /// (measured), so the test asks 1e-4 at 1e18 (4.5e-7 by the 1 / k_s law) and a gap that
    /// falls tenfold or more per hundredfold k_s from 1e12.
    #[test]
    fn bearings_from_soft_to_stiff_solve_and_the_stiff_end_holds_the_region() {
        let (n, m, h) = (24, 16, 0.25);
        let (nodes, tris, _) = plate(n, m, h, 0.0);
        let corner = n as u32;
        let held = held_or_borne(&nodes, &tris, corner, 1.2, None);
        let mut last = f64::INFINITY;
        let mut last_gap = f64::INFINITY;
        for e in 3..=18 {
            let r = held_or_borne(&nodes, &tris, corner, 1.2, Some(10f64.powi(e)));
            for k in 0..6 {
                let scale = r.applied_load_sum[2].abs() * 10.0;
                assert!(
                    (r.reaction_sum[k] + r.applied_load_sum[k]).abs() < 1e-8 * scale,
                    "1e{e}: {:?} vs {:?}",
                    r.reaction_sum,
                    r.applied_load_sum
                );
            }
            assert!(
                r.max_displacement_m < last,
                "1e{e}: stiffer bearings move less"
            );
            last = r.max_displacement_m;
            let gap = (r.max_displacement_m / held.max_displacement_m - 1.0).abs();
            if e >= 12 && e % 2 == 0 {
                assert!(gap < 0.1 * last_gap, "1e{e}: gap {gap}, before {last_gap}");
                last_gap = gap;
            }
        }
        assert!(last_gap < 1e-4, "{last_gap}");
    }

    /// One and two threads give the same bits (pads, assembly and solve).
    #[test]
    fn bearings_are_deterministic_across_threads() {
        let (nodes, tris, quads) = plate(16, 12, 0.25, 0.2);
        let go = || {
            let loads = Loads {
                self_weight: true,
                ..Default::default()
            };
            let supports = [(0u32, PIN), (16, PIN), (12 * 17 + 8, PIN)];
            let pads = bearing_pads(&nodes, &tris, &[], &quads, &supports, 0.9, 1e9).unwrap();
            let r = analyze_shell(
                &model(&nodes, &[], &quads, &[], &loads, &pads),
                &SolverOptions::default(),
            )
            .unwrap();
            (pads, r)
        };
        let (a, b) = on_one_and_two_threads(go);
        assert_eq!(a.0, b.0);
        assert_eq!(a.1, b.1);
    }

    #[test]
    fn bearings_refuse_overlap_and_no_area() {
        let (nodes, tris, _) = plate(4, 4, 1.0, 0.0);
        let s = [(0u32, PIN), (2, PIN)];
        assert!(matches!(
            bearing_pads(&nodes, &tris, &tris, &[], &s, 1.5, 1e9),
            Err(BearingError::Overlap {
                first: 0,
                second: 2,
                ..
            })
        ));
        assert!(matches!(
            bearing_pads(&nodes, &tris, &tris, &[], &s, 0.0, 1e9),
            Err(BearingError::Radius { .. })
        ));
        // A vertex supported twice (uz, then ux uy) has one bearing, in the three directions.
        let twice = [
            (0u32, [false, false, true, false, false, false]),
            (0, [true, true, false, false, false, false]),
        ];
        let pads = bearing_pads(&nodes, &tris, &tris, &[], &twice, 0.5, 1e9).unwrap();
        assert_eq!(pads.len(), 1);
        assert_eq!(pads[0].directions, [true; 3]);
        assert!(matches!(
            bearing_pads(&nodes, &tris, &tris, &[], &s, 0.5, -1.0),
            Err(BearingError::Stiffness { .. })
        ));
    }

    /// A flat triangle wholly inside a ball: the consistent mass matrix `A / 12 (1 + δ_ij)`.
    #[test]
    fn a_triangle_inside_the_ball_gives_the_consistent_area_matrix() {
        let p = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.3, 1.5, 0.0]];
        let m = triangle_ball_matrix(p, [0.5, 0.5, 0.0], 10.0);
        let area = 1.5;
        for i in 0..3 {
            for j in 0..3 {
                let expected = area / 12.0 * if i == j { 2.0 } else { 1.0 };
                assert!((m[i][j] - expected).abs() < 1e-14, "{m:?}");
            }
        }
        // A bilinear rectangle a x b: (a b / 36) [4 2 1 2; ...] (the consistent mass pattern).
        let q = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let m = quad_ball_matrix(q, [1.0, 0.5, 0.0], 10.0);
        let pattern = [
            [4.0, 2.0, 1.0, 2.0],
            [2.0, 4.0, 2.0, 1.0],
            [1.0, 2.0, 4.0, 2.0],
            [2.0, 1.0, 2.0, 4.0],
        ];
        for i in 0..4 {
            for j in 0..4 {
                assert!((m[i][j] - 2.0 / 36.0 * pattern[i][j]).abs() < 1e-14);
            }
        }
    }

    /// A disc of radius r cut from one large triangle or quad: `Σ m_ij` is its area `π r²`,
    /// within the chord error `(L / r)² / 6` = 4e-5 (module doc) plus roundoff: tolerance 1e-4;
    /// and the first moment `Σ_j m_ij` of a linear N about the disc's centre, `N_i(c) π r²`.
    #[test]
    fn a_disc_inside_one_element_has_its_exact_area() {
        let (r, c) = (0.37, [0.6, 0.5, 0.0]);
        let disc = std::f64::consts::PI * r * r;
        let p = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]];
        let m = triangle_ball_matrix(p, c, r);
        let total: f64 = m.iter().flatten().sum();
        assert!((total / disc - 1.0).abs() < 1e-4, "{total} vs {disc}");
        let n = [1.0 - c[0] / 2.0 - c[1] / 2.0, c[0] / 2.0, c[1] / 2.0];
        for i in 0..3 {
            let row: f64 = m[i].iter().sum();
            assert!((row / (n[i] * disc) - 1.0).abs() < 1e-4, "{row}");
        }
        let q = [
            [-1.0, -1.0, 0.0],
            [1.5, -1.0, 0.0],
            [1.2, 1.4, 0.0],
            [-1.0, 1.0, 0.0],
        ];
        let m = quad_ball_matrix(q, c, r);
        let total: f64 = m.iter().flatten().sum();
        assert!((total / disc - 1.0).abs() < 1e-4, "{total} vs {disc}");
    }
}
