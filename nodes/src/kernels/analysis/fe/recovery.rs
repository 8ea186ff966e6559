//! Nodal stress resultants by superconvergent patch recovery (Zienkiewicz & Zhu 1992, "The
//! superconvergent patch recovery and a posteriori error estimates", IJNME 33:1331-1364).
//!
//! Per vertex, the patch is the elements around it. Each element's sampled membrane forces N
//! and moments M are rotated into a common tangent frame at the vertex (its area-weighted
//! normal), a linear polynomial in the tangent-plane coordinates is fitted to them by least
//! squares and evaluated at the vertex. A boundary vertex takes the mean of the fits of the
//! interior vertices whose patches contain it (ZZ's rule), else its own fit when that is of
//! full rank, else the mean of its patch's other vertices' fits (a corner in one triangle),
//! else the area-weighted mean of its elements' values. The samples are the
//! element centres (the values [`super::ElementResult`] holds): the superconvergent point of
//! a constant-stress triangle, and of the bilinear quad's reduced (one-point) stress. As a
//! choice ([`QuadSampling::GaussPoints`]) the quads are sampled at their 2 x 2 Gauss points
//! and a boundary vertex takes its own fit first ([`BoundaryFit::OwnPatch`]).
//!
//! Tensors: `[xx, yy, xy]` components in a frame `[e1, e2, e3]` (rows); a moment changes sign
//! with the frame's normal (it is taken about the mid-surface towards `+e3`).

use super::model::{ElementResult, ShellResults};
use super::post::fibre_von_mises;
use crate::kernels::geometry::mesh::newell;
use nalgebra::{Matrix3, SMatrix, SymmetricEigen, Vector3};
use rayon::prelude::*;

/// One sampling point of an element's resultants.
#[derive(Clone, Debug, PartialEq)]
pub struct ResultantSample {
    /// Position, m.
    pub point: [f64; 3],
    /// The frame of the values (rows e1, e2, e3).
    pub frame: [[f64; 3]; 3],
    /// `[Nx, Ny, Nxy]`, N/m.
    pub membrane_forces_n_per_m: [f64; 3],
    /// `[Mx, My, Mxy]`, N·m/m.
    pub moments_nm_per_m: [f64; 3],
}

/// How a vertex's value was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RecoveryMethod {
    /// The least-squares fit of the vertex's own patch.
    OwnPatch,
    /// The mean of the fits of interior vertices whose patches hold this one (a boundary vertex).
    InteriorPatches,
    /// The mean of the fits of the patch's other (boundary) vertices: a boundary vertex whose
    /// own patch is too small for a fit and holds no interior vertex (a corner in one triangle).
    NeighbourPatches,
    /// The area-weighted mean of its elements' values: no fit of full rank reaches it.
    AreaAverage,
    /// In no sampled element: zero.
    Unused,
}

/// Recovered resultants at a vertex, in its tangent frame.
#[derive(Clone, Debug, PartialEq)]
pub struct VertexResultant {
    /// Rows t1, t2, n: n the area-weighted normal of its elements, t1 the projection of the
    /// global axis least aligned with n.
    pub frame: [[f64; 3]; 3],
    pub membrane_forces_n_per_m: [f64; 3],
    pub moments_nm_per_m: [f64; 3],
    pub method: RecoveryMethod,
}

impl VertexResultant {
    /// Plane-stress von Mises at the fibres `[top (+n), middle, bottom]`, Pa.
    pub fn von_mises_pa(&self, thickness_m: f64) -> [f64; 3] {
        fibre_von_mises(
            self.membrane_forces_n_per_m.into(),
            self.moments_nm_per_m.into(),
            thickness_m,
        )
    }
}

/// The centre samples of solved elements: `elements[i]` the vertices of the element of
/// `results[i]`, its sample at the mean of its vertices (a triangle's centroid, a bilinear
/// quad's centre).
pub fn centre_samples(
    nodes: &[[f64; 3]],
    elements: &[&[u32]],
    results: &[ElementResult],
) -> Vec<Vec<ResultantSample>> {
    elements
        .iter()
        .zip(results)
        .map(|(vs, r)| {
            let c = mean(vs.iter().map(|&v| v3(nodes[v as usize])));
            vec![ResultantSample {
                point: c.into(),
                frame: r.frame,
                membrane_forces_n_per_m: r.membrane_forces_n_per_m,
                moments_nm_per_m: r.moments_nm_per_m,
            }]
        })
        .collect()
}

fn v3(p: [f64; 3]) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}

fn mean(points: impl Iterator<Item = Vector3<f64>>) -> Vector3<f64> {
    let (s, n) = points.fold((Vector3::zeros(), 0.0), |(s, n), p| (s + p, n + 1.0));
    s / n
}

/// Area of a (possibly warped) polygon: half the norm of its vector area.
fn polygon_area(nodes: &[[f64; 3]], vs: &[u32]) -> f64 {
    0.5 * v3(newell(vs.iter().map(|&v| nodes[v as usize]))).norm()
}

/// Six resultant components `[Nx, Ny, Nxy, Mx, My, Mxy]`.
type Six = SMatrix<f64, 1, 6>;

/// A sample in a patch: position, frame, values, weight (area share).
type Sample = (Vector3<f64>, Matrix3<f64>, Six, f64);

/// `[xx, yy, xy]` of the tensor given in the frame `from` (rows), in the frame `to`: the
/// in-plane tensor `Σ` of `from` projected on `to`'s plane; moments change sign with the normal.
fn rotate(s: &Six, from: &Matrix3<f64>, to: &Matrix3<f64>) -> Six {
    let (e1, e2, e3) = (from.row(0), from.row(1), from.row(2));
    let a = [to.row(0).dot(&e1), to.row(1).dot(&e1)];
    let b = [to.row(0).dot(&e2), to.row(1).dot(&e2)];
    let flip = if to.row(2).dot(&e3) < 0.0 { -1.0 } else { 1.0 };
    let comp = |x: f64, y: f64, xy: f64, i: usize, j: usize| {
        x * a[i] * a[j] + y * b[i] * b[j] + xy * (a[i] * b[j] + b[i] * a[j])
    };
    let mut out = Six::zeros();
    for (k, sign) in [(0, 1.0), (3, flip)] {
        let (x, y, xy) = (s[k], s[k + 1], s[k + 2]);
        out[k] = sign * comp(x, y, xy, 0, 0);
        out[k + 1] = sign * comp(x, y, xy, 1, 1);
        out[k + 2] = sign * comp(x, y, xy, 0, 1);
    }
    out
}

/// A vertex's tangent frame (rows t1, t2, n) from its normal.
fn tangent_frame(n: Vector3<f64>) -> Matrix3<f64> {
    let axis = (0..3)
        .min_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs()))
        .unwrap_or(0);
    let mut g = Vector3::zeros();
    g[axis] = 1.0;
    let t1 = (g - n * n.dot(&g)).normalize();
    let t2 = n.cross(&t1);
    Matrix3::from_rows(&[t1.transpose(), t2.transpose(), n.transpose()])
}

/// A vertex patch's linear fit `a + b ξ/h + c η/h` of the six components, in the vertex's frame.
struct Fit {
    origin: Vector3<f64>,
    frame: Matrix3<f64>,
    h: f64,
    coefficients: SMatrix<f64, 3, 6>,
}

impl Fit {
    fn at(&self, p: Vector3<f64>) -> Six {
        let d = p - self.origin;
        let basis = SMatrix::<f64, 1, 3>::new(
            1.0,
            self.frame.row(0).dot(&d.transpose()) / self.h,
            self.frame.row(1).dot(&d.transpose()) / self.h,
        );
        basis * self.coefficients
    }
}

/// The smallest over the largest eigenvalue of the scaled normal matrix under which the
/// patch's sampling points are taken as collinear (the fit as singular).
const RANK_TOLERANCE: f64 = 1e-8;

/// The least-squares fit over `samples` (position, frame, values), or `None` when the points
/// do not fix a plane (fewer than 3, or collinear).
fn fit(origin: Vector3<f64>, frame: &Matrix3<f64>, samples: &[Sample]) -> Option<Fit> {
    if samples.len() < 3 {
        return None;
    }
    let local = |p: &Vector3<f64>| {
        let d = p - origin;
        (
            frame.row(0).dot(&d.transpose()),
            frame.row(1).dot(&d.transpose()),
        )
    };
    let h = samples
        .iter()
        .map(|(p, _, _, _)| {
            let (x, y) = local(p);
            x.hypot(y)
        })
        .fold(0.0f64, f64::max);
    if !(h > 0.0 && h.is_finite()) {
        return None;
    }
    let mut a = Matrix3::zeros();
    let mut rhs = SMatrix::<f64, 3, 6>::zeros();
    for (p, f, s, _) in samples {
        let (x, y) = local(p);
        let basis = Vector3::new(1.0, x / h, y / h);
        a += basis * basis.transpose();
        rhs += basis * rotate(s, f, frame);
    }
    let eig = SymmetricEigen::new(a).eigenvalues;
    if eig.min() <= RANK_TOLERANCE * eig.max() {
        return None;
    }
    let coefficients = a.cholesky()?.solve(&rhs);
    Some(Fit {
        origin,
        frame: *frame,
        h,
        coefficients,
    })
}

/// Where a boundary vertex's value comes from first.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoundaryFit {
    /// The mean of the fits of the interior vertices whose patches hold it (ZZ's rule), then
    /// its own fit.
    InteriorPatches,
    /// Its own patch's fit where that is of full rank, then the interior vertices' fits.
    OwnPatch,
}

/// Recovered resultants at every node: `elements[i]` the vertices of element `i`, `samples[i]`
/// its sampling points (none: the element is left out, as a needle merged away is).
pub fn recover_vertex_resultants(
    nodes: &[[f64; 3]],
    elements: &[&[u32]],
    samples: &[Vec<ResultantSample>],
    boundary_fit: BoundaryFit,
) -> Vec<VertexResultant> {
    let n = nodes.len();
    let used: Vec<usize> = (0..elements.len().min(samples.len()))
        .filter(|&e| !samples[e].is_empty())
        .collect();
    let mut patch: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &e in &used {
        for &v in elements[e] {
            if !patch[v as usize].contains(&e) {
                patch[v as usize].push(e);
            }
        }
    }
    // An edge used by other than two elements is on the boundary.
    let mut edges: Vec<(u32, u32)> = used
        .iter()
        .flat_map(|&e| {
            let vs = elements[e];
            (0..vs.len()).map(move |k| {
                let (a, b) = (vs[k], vs[(k + 1) % vs.len()]);
                (a.min(b), a.max(b))
            })
        })
        .collect();
    edges.sort_unstable();
    let mut boundary = vec![false; n];
    let mut i = 0;
    while i < edges.len() {
        let j = edges[i..].iter().take_while(|&&x| x == edges[i]).count();
        if j != 2 {
            boundary[edges[i].0 as usize] = true;
            boundary[edges[i].1 as usize] = true;
        }
        i += j;
    }
    let area: Vec<f64> = elements.iter().map(|vs| polygon_area(nodes, vs)).collect();
    let frames: Vec<Matrix3<f64>> = patch
        .iter()
        .map(|es| {
            let mut nsum = Vector3::zeros();
            for &e in es {
                for s in &samples[e] {
                    nsum += v3(s.frame[2]) * (area[e] / samples[e].len() as f64);
                }
            }
            if nsum.norm() > 0.0 {
                tangent_frame(nsum.normalize())
            } else {
                // No element or normals that cancel: the first sample's frame.
                es.first()
                    .map(|&e| Matrix3::from_fn(|r, c| samples[e][0].frame[r][c]))
                    .unwrap_or_else(Matrix3::identity)
            }
        })
        .collect();
    // Per sample of the patch: position, frame, values and its share of the element's area.
    let patch_samples = |v: usize| -> Vec<Sample> {
        patch[v]
            .iter()
            .flat_map(|&e| samples[e].iter().map(move |s| (e, s)))
            .map(|(e, s)| {
                let values: [f64; 6] = std::array::from_fn(|k| {
                    if k < 3 {
                        s.membrane_forces_n_per_m[k]
                    } else {
                        s.moments_nm_per_m[k - 3]
                    }
                });
                (
                    v3(s.point),
                    Matrix3::from_fn(|r, c| s.frame[r][c]),
                    Six::from_row_slice(&values),
                    area[e] / samples[e].len() as f64,
                )
            })
            .collect()
    };
    let fits: Vec<Option<Fit>> = (0..n)
        .into_par_iter()
        .map(|v| fit(v3(nodes[v]), &frames[v], &patch_samples(v)))
        .collect();
    (0..n)
        .into_par_iter()
        .map(|v| {
            let frame = frames[v];
            let x = v3(nodes[v]);
            let (values, method) = if patch[v].is_empty() {
                (Six::zeros(), RecoveryMethod::Unused)
            } else {
                // The mean of the fits of the other vertices of the patch that `keep` admits.
                let neighbour_fits = |keep: &dyn Fn(usize) -> bool| -> Option<Six> {
                    let mut neighbours: Vec<u32> = patch[v]
                        .iter()
                        .flat_map(|&e| elements[e].iter().copied())
                        .filter(|&w| w as usize != v && keep(w as usize))
                        .filter(|&w| fits[w as usize].is_some())
                        .collect();
                    neighbours.sort_unstable();
                    neighbours.dedup();
                    let sum = neighbours.iter().fold(Six::zeros(), |s, &w| {
                        let f = fits[w as usize].as_ref().expect("filtered");
                        s + rotate(&f.at(x), &f.frame, &frame)
                    });
                    (!neighbours.is_empty()).then(|| sum / neighbours.len() as f64)
                };
                let own_first = boundary_fit == BoundaryFit::OwnPatch && fits[v].is_some();
                let interior = if boundary[v] && !own_first {
                    neighbour_fits(&|w| !boundary[w])
                } else {
                    None
                };
                if let Some(s) = interior {
                    (s, RecoveryMethod::InteriorPatches)
                } else if let Some(f) = &fits[v] {
                    (f.at(x), RecoveryMethod::OwnPatch)
                } else if let Some(s) = neighbour_fits(&|_| true) {
                    (s, RecoveryMethod::NeighbourPatches)
                } else {
                    let (mut s, mut w) = (Six::zeros(), 0.0);
                    for (_, f, vals, wt) in patch_samples(v) {
                        s += rotate(&vals, &f, &frame) * wt;
                        w += wt;
                    }
                    let s = if w > 0.0 { s / w } else { s };
                    (s, RecoveryMethod::AreaAverage)
                }
            };
            VertexResultant {
                frame: std::array::from_fn(|r| std::array::from_fn(|c| frame[(r, c)])),
                membrane_forces_n_per_m: [values[0], values[1], values[2]],
                moments_nm_per_m: [values[3], values[4], values[5]],
                method,
            }
        })
        .collect()
}

/// Which points of a quad the recovery samples (a triangle: its centroid).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuadSampling {
    /// The centre, the value [`ElementResult`] holds: the bilinear element's superconvergent
    /// point (Barlow 1976), ZZ's sampling point for it. A boundary vertex from its interior
    /// neighbours' fits ([`BoundaryFit::InteriorPatches`]).
    Centre,
    /// The 2 x 2 Gauss points ([`ShellResults::quad_gauss_samples`]), the centre where the
    /// results hold none. A boundary vertex from its own fit ([`BoundaryFit::OwnPatch`]): two
    /// quads on a free edge give eight points, a fit of full rank. Not superconvergent for
    /// the bilinear quads: a curvature is constant along its own direction in the element, so
    /// the points carry the centre's value ±h/(2√3) away from it (see the cantilever test).
    GaussPoints,
}

/// The sampling points of the results' elements (`elements`: the triangles, then the quads):
/// the centres, or a quad's Gauss points ([`QuadSampling`]); none for a needle triangle merged
/// away.
pub fn result_samples(
    nodes: &[[f64; 3]],
    elements: &[&[u32]],
    triangle_count: usize,
    r: &ShellResults,
    sampling: QuadSampling,
) -> Vec<Vec<ResultantSample>> {
    let mut samples = centre_samples(nodes, elements, &r.elements);
    let quads = &mut samples[triangle_count..];
    if sampling == QuadSampling::GaussPoints && r.quad_gauss_samples.len() == quads.len() {
        for (s, g) in quads.iter_mut().zip(&r.quad_gauss_samples) {
            *s = g.to_vec();
        }
    }
    for c in &r.collapsed_triangles {
        samples[c.triangle as usize].clear();
    }
    samples
}

/// The membrane forces and moments recovered at every analysed node (the elements of the
/// results: triangles, then quads), the quads sampled as `sampling` says; a needle triangle
/// merged away is left out.
pub fn recover_from_results(
    nodes: &[[f64; 3]],
    triangles: &[[u32; 3]],
    quads: &[[u32; 4]],
    r: &ShellResults,
    sampling: QuadSampling,
) -> Vec<VertexResultant> {
    let elements: Vec<&[u32]> = triangles
        .iter()
        .map(|t| &t[..])
        .chain(quads.iter().map(|q| &q[..]))
        .collect();
    let samples = result_samples(nodes, &elements, triangles.len(), r, sampling);
    let boundary_fit = match sampling {
        QuadSampling::Centre => BoundaryFit::InteriorPatches,
        QuadSampling::GaussPoints => BoundaryFit::OwnPatch,
    };
    recover_vertex_resultants(nodes, &elements, &samples, boundary_fit)
}

#[cfg(test)]
mod tests {
    use super::super::models::{doubly_curved_shell, grid, grid_quads, square_plate, MeshData};
    use super::super::{analyze_shell, Loads, Material, QuadElement, ShellResults, SolverOptions};
    use super::*;

    /// The element lists of a mesh's results (triangles, then quads).
    fn element_lists(mesh: &MeshData) -> Vec<&[u32]> {
        let tris = mesh.triangles.iter().map(|t| &t[..]);
        tris.chain(mesh.quads.iter().map(|q| &q[..])).collect()
    }

    fn recovered(mesh: &MeshData, r: &ShellResults) -> Vec<VertexResultant> {
        let elements = element_lists(mesh);
        let samples = centre_samples(&mesh.nodes, &elements, &r.elements);
        recover_vertex_resultants(
            &mesh.nodes,
            &elements,
            &samples,
            BoundaryFit::InteriorPatches,
        )
    }

    /// The 3-D tensor `xx e1e1 + yy e2e2 + xy (e1e2 + e2e1)` of components in `frame`.
    fn tensor3(s: [f64; 3], frame: [[f64; 3]; 3]) -> Matrix3<f64> {
        let (e1, e2) = (v3(frame[0]), v3(frame[1]));
        e1 * e1.transpose() * s[0]
            + e2 * e2.transpose() * s[1]
            + (e1 * e2.transpose() + e2 * e1.transpose()) * s[2]
    }

    #[test]
    fn a_linear_field_is_recovered_exactly_on_a_distorted_tilted_patch() {
        // A 4 x 4 patch of perturbed cells on a tilted plane, quads and triangle pairs mixed,
        // every element's frame turned by its own angle, a third of them upside down. The field
        // is linear in the plane coordinates (u, v); each element's centre value is the field
        // there, written in the element's frame by the textbook tensor transformation.
        let n = 4;
        let tilt = nalgebra::Rotation3::from_euler_angles(0.4, -0.3, 0.7);
        let (g1, g2, g3) = (
            tilt * Vector3::x(),
            tilt * Vector3::y(),
            tilt * Vector3::z(),
        );
        let uv = |i: usize, j: usize| {
            let (i, j) = (i as f64, j as f64);
            [
                i + 0.23 * ((3.1 * i + 1.7 * j).sin()),
                j + 0.21 * ((2.3 * i - 1.3 * j).cos()),
            ]
        };
        let (nodes, tris) = grid(n, n, true, |i, j| {
            let [u, v] = uv(i, j);
            (g1 * u + g2 * v + Vector3::new(1.0, 2.0, 3.0)).into()
        });
        let quads = grid_quads(n, n);
        // Cells with (i + j) even are quads, the others their two triangles.
        let mut elements: Vec<Vec<u32>> = Vec::new();
        for c in 0..n * n {
            if (c % n + c / n) % 2 == 0 {
                elements.push(quads[c].to_vec());
            } else {
                elements.push(tris[2 * c].to_vec());
                elements.push(tris[2 * c + 1].to_vec());
            }
        }
        let coeffs = |k: usize| {
            let k = k as f64;
            [1.0 + k, 0.5 - 0.3 * k, 0.2 * k - 0.7]
        };
        // Component k (Nx, Ny, Nxy, Mx, My, Mxy in the (g1, g2, g3) frame) at (u, v).
        let field = |p: Vector3<f64>| -> [f64; 6] {
            let d = p - Vector3::new(1.0, 2.0, 3.0);
            let (u, v) = (d.dot(&g1), d.dot(&g2));
            std::array::from_fn(|k| {
                let c = coeffs(k);
                c[0] + c[1] * u + c[2] * v
            })
        };
        let samples: Vec<Vec<ResultantSample>> = elements
            .iter()
            .enumerate()
            .map(|(e, vs)| {
                let centre = mean(vs.iter().map(|&v| v3(nodes[v as usize])));
                let f = field(centre);
                let angle = 0.9 * e as f64;
                let (c, s) = (angle.cos(), angle.sin());
                let up = if e % 3 == 0 { -1.0 } else { 1.0 };
                let e1 = g1 * c + g2 * s;
                let e3 = g3 * up;
                let e2 = e3.cross(&e1);
                let turn = |x: f64, y: f64, xy: f64| {
                    [
                        x * c * c + y * s * s + 2.0 * xy * c * s,
                        x * s * s + y * c * c - 2.0 * xy * c * s,
                        up * ((y - x) * c * s + xy * (c * c - s * s)),
                    ]
                };
                let nm = turn(f[0], f[1], f[2]);
                let m = turn(f[3], f[4], f[5]).map(|x| x * up);
                vec![ResultantSample {
                    point: centre.into(),
                    frame: [e1.into(), e2.into(), e3.into()],
                    membrane_forces_n_per_m: nm,
                    moments_nm_per_m: m,
                }]
            })
            .collect();
        let lists: Vec<&[u32]> = elements.iter().map(|e| &e[..]).collect();
        let out = recover_vertex_resultants(&nodes, &lists, &samples, BoundaryFit::InteriorPatches);
        let mut methods = Vec::new();
        for (v, r) in out.iter().enumerate() {
            let f = field(v3(nodes[v]));
            let g = [g1.into(), g2.into(), g3.into()];
            let up = v3(r.frame[2]).dot(&g3).signum();
            let n_err =
                tensor3(r.membrane_forces_n_per_m, r.frame) - tensor3([f[0], f[1], f[2]], g);
            let m_err = tensor3(r.moments_nm_per_m, r.frame) * up - tensor3([f[3], f[4], f[5]], g);
            assert!(
                n_err.norm() < 1e-11 && m_err.norm() < 1e-11,
                "vertex {v}: {n_err} {m_err}"
            );
            methods.push(r.method);
        }
        // Interior vertices from their own patches, boundary ones from interior patches.
        let interior = (1..n).flat_map(|j| (1..n).map(move |i| j * (n + 1) + i));
        for v in interior {
            assert_eq!(methods[v], RecoveryMethod::OwnPatch);
        }
        assert_eq!(methods[0], RecoveryMethod::InteriorPatches);
        assert_eq!(methods[n], RecoveryMethod::InteriorPatches);
    }

    #[test]
    fn a_patch_without_a_fit_falls_back_to_the_area_weighted_mean() {
        // Two triangles in a strip, all four vertices on the boundary, no interior vertex; each
        // vertex's patch has at most two sampling points, too few for a plane: the fit is
        // singular everywhere, so every vertex takes the area-weighted mean of its elements.
        let nodes = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 3.0, 0.0],
        ];
        let elements: Vec<&[u32]> = vec![&[0, 1, 2], &[0, 2, 3]];
        let frame = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let sample = |x: f64| {
            vec![ResultantSample {
                point: [0.0; 3],
                frame,
                membrane_forces_n_per_m: [x, 2.0 * x, 0.5],
                moments_nm_per_m: [-x, 0.0, x],
            }]
        };
        let samples = vec![sample(3.0), sample(6.0)];
        let out =
            recover_vertex_resultants(&nodes, &elements, &samples, BoundaryFit::InteriorPatches);
        // Areas 0.5 and 1.5: the mean at vertices 0 and 2 is (0.5 * 3 + 1.5 * 6) / 2 = 5.25.
        let expected = [5.25, 3.0, 5.25, 6.0];
        for (v, r) in out.iter().enumerate() {
            assert_eq!(r.method, RecoveryMethod::AreaAverage);
            assert!((r.membrane_forces_n_per_m[0] - expected[v]).abs() < 1e-12);
            assert!((r.moments_nm_per_m[2] - expected[v]).abs() < 1e-12);
        }
    }

    /// A cantilever plate strip `l x b` along x, clamped at x = 0, with a total tip force `p`
    /// (N, -z) shared along the free end as a linear edge's consistent load, ν = 0.
    fn cantilever(quads: bool) -> (MeshData, ShellResults, f64, f64, f64) {
        cantilever_of(quads.then_some(QuadElement::Flat))
    }

    /// [`cantilever`] with its cells as triangles (`None`) or quads solved as `quad_element`.
    fn cantilever_of(quad_element: Option<QuadElement>) -> (MeshData, ShellResults, f64, f64, f64) {
        let (l, b, p, nx, ny) = (10.0, 1.0, 1000.0, 20, 2);
        let (nodes, triangles) = grid(nx, ny, false, |i, j| {
            [l * i as f64 / nx as f64, b * j as f64 / ny as f64, 0.0]
        });
        let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
        let supports = (0..=ny).map(|j| (id(0, j), [true; 6])).collect();
        let mesh = MeshData {
            nodes,
            triangles,
            quads: Vec::new(),
            supports,
        };
        let mesh = if quad_element.is_some() {
            mesh.with_grid_quads(nx, ny)
        } else {
            mesh
        };
        let loads = Loads {
            point_loads: (0..=ny)
                .map(|j| {
                    let share = if j == 0 || j == ny { 0.5 } else { 1.0 };
                    (id(nx, j), [0.0, 0.0, -p * share / ny as f64])
                })
                .collect(),
            ..Default::default()
        };
        let material = Material {
            youngs_modulus_pa: 30e9,
            poisson_ratio: 0.0,
            density_kg_m3: 0.0,
        };
        let options = SolverOptions {
            quad_element: quad_element.unwrap_or_default(),
            quad_gauss_samples: true,
            ..Default::default()
        };
        let r = analyze_shell(&mesh.model(0.1, material, &loads), &options).unwrap();
        (mesh, r, l, b, p)
    }

    #[test]
    fn on_a_cantilever_strip_the_quad_centres_recover_the_linear_moment_and_the_gauss_points_do_not(
    ) {
        // Beam theory (ν = 0): Mx = P (L - x) / b, zero at the free tip. Both quads' centre
        // moments are exact, so the centre sampling recovers Mx exactly at the clamped root and
        // at the free tip (1e-9 of P L / b). At the Gauss points a quad's curvature κx = βx,x
        // is that of its centre (bilinear rotations: constant along x on a rectangle), so the
        // points carry the centre's moment h/(2√3) away from it. A free vertex's own patch is
        // one element deep along x: its fit has no slope in x and gives the moment at the
        // elements' centre line, h/2 inside: -P h/(2b) at the root (P (L - h/2) / b, -2.5 %
        // with h = 0.5 m, L = 10 m) and P h/(2b) at the tip, where Mx is zero.
        for quad_element in [QuadElement::Flat, QuadElement::Curved] {
            let (mesh, r, l, b, p) = cantilever_of(Some(quad_element));
            let h = l / 20.0;
            for (sampling, root, tip) in [
                (QuadSampling::Centre, p * l / b, 0.0),
                (
                    QuadSampling::GaussPoints,
                    p * (l - h / 2.0) / b,
                    p * h / (2.0 * b),
                ),
            ] {
                assert_eq!(r.quad_gauss_samples.len(), mesh.quads.len());
                let out = recover_from_results(&mesh.nodes, &[], &mesh.quads, &r, sampling);
                for (v, x) in mesh.nodes.iter().enumerate() {
                    let expected = if x[0] == 0.0 {
                        root
                    } else if x[0] == l {
                        tip
                    } else {
                        continue;
                    };
                    assert!((r_x(&out[v]) - 1.0).abs() < 1e-12);
                    let mx = out[v].moments_nm_per_m[0].abs();
                    assert!(
                        (mx - expected).abs() < 1e-9 * p * l / b,
                        "{quad_element:?} {sampling:?} vertex {v} at x = {}: {mx} vs {expected}",
                        x[0]
                    );
                }
            }
        }
    }

    #[test]
    fn a_cantilever_strip_s_linear_moment_is_recovered_at_the_root_and_midspan() {
        // Beam theory (exact for a plate strip with ν = 0): Mx = P (L - x) / b per width.
        // Tolerances set before the run: 2 % at the clamped root (boundary vertices, from the
        // interior patches; the corner in one triangle from its neighbours' patches), 1 % at
        // midspan. The quads' centre moments are exact here, the DKT triangles' are not.
        for quads in [false, true] {
            let (mesh, r, l, b, p) = cantilever(quads);
            let out = recovered(&mesh, &r);
            for (v, x) in mesh.nodes.iter().enumerate() {
                let tol = if x[0] == 0.0 {
                    0.02
                } else if x[0] == l / 2.0 {
                    0.01
                } else {
                    continue;
                };
                let expected = p * (l - x[0]) / b;
                // The vertex frame's t1 is x (the axis least aligned with the normal z).
                assert!((r_x(&out[v]) - 1.0).abs() < 1e-12);
                let mx = out[v].moments_nm_per_m[0].abs();
                eprintln!("quads {quads} vertex {v} x {} Mx {mx} vs {expected}", x[0]);
                assert!((mx - expected).abs() < tol * expected, "{mx} vs {expected}");
            }
        }
    }

    fn r_x(r: &VertexResultant) -> f64 {
        r.frame[0][0]
    }

    /// The moments `[Mx, My, Mxy]` of a simply supported square plate `a x a` under a uniform
    /// load `q` at `(x, y)`: Navier's double series (Timoshenko & Woinowsky-Krieger 1959, §28),
    /// odd terms up to `m, n = 199`.
    fn navier_moments(a: f64, q: f64, nu: f64, x: f64, y: f64) -> [f64; 3] {
        use std::f64::consts::PI;
        let mut m_out = [0.0; 3];
        for m in (1..200).step_by(2) {
            for n in (1..200).step_by(2) {
                let (mf, nf) = (m as f64, n as f64);
                let (al, be) = (mf * PI / a, nf * PI / a);
                // w_mn D: 16 q / (π⁶ m n (m²/a² + n²/a²)²)
                let wd =
                    16.0 * q / (PI.powi(6) * mf * nf * ((mf * mf + nf * nf) / (a * a)).powi(2));
                let (sx, sy, cx, cy) = (
                    (al * x).sin(),
                    (be * y).sin(),
                    (al * x).cos(),
                    (be * y).cos(),
                );
                m_out[0] += wd * (al * al + nu * be * be) * sx * sy;
                m_out[1] += wd * (be * be + nu * al * al) * sx * sy;
                m_out[2] -= wd * (1.0 - nu) * al * be * cx * cy;
            }
        }
        m_out
    }

    fn bending_von_mises(m: [f64; 3], t: f64) -> f64 {
        let k = 6.0 / (t * t);
        k * (m[0] * m[0] - m[0] * m[1] + m[1] * m[1] + 3.0 * m[2] * m[2]).sqrt()
    }

    #[test]
    fn the_recovered_plate_stress_converges_better_than_the_face_centres() {
        // The largest fibre von Mises stress of a simply supported square plate under a
        // uniform load (ν = 0.3), against Navier's series: it is at the corners, where the
        // twisting moment is Mxy = R / 2 = 0.0325 q a² (T&W Table 8: corner force R = 0.065 q a²,
        // which checks the series). At the centre Mx = My = 0.047886 q a² (Table 8); there the
        // recovered value equals the mean of the elements around the centre vertex (the patch
        // is symmetric), so the comparison is made where the stress is largest. Face centres:
        // the largest element-centre value. Expected: the recovered maximum nearer the series
        // at each mesh; the orders are printed.
        let (a, t, q, nu) = (4.0, 0.05, 5000.0, 0.3);
        let corner = navier_moments(a, q, nu, 0.0, 0.0);
        assert!(
            (corner[2].abs() / (q * a * a) - 0.0325).abs() < 0.0005,
            "{corner:?}"
        );
        let centre = navier_moments(a, q, nu, a / 2.0, a / 2.0);
        assert!(
            (centre[0] / (q * a * a) - 0.047886).abs() < 1e-5,
            "{centre:?}"
        );
        // The series' largest stress over a 41 x 41 grid of the plate (the corner, expected).
        let k = 40;
        let exact = (0..=k)
            .flat_map(|i| (0..=k).map(move |j| (i, j)))
            .map(|(i, j)| {
                let (x, y) = (a * i as f64 / k as f64, a * j as f64 / k as f64);
                bending_von_mises(navier_moments(a, q, nu, x, y), t)
            })
            .fold(0.0f64, f64::max);
        assert!((exact - bending_von_mises(corner, t)).abs() < 1e-9 * exact);
        let loads = Loads {
            area_load_pa: q,
            ..Default::default()
        };
        let material = Material {
            youngs_modulus_pa: 30e9,
            poisson_ratio: nu,
            density_kg_m3: 0.0,
        };
        let mut errors = Vec::new();
        for n in [8, 16, 32] {
            let (mesh, _) = square_plate(n, a, false);
            let r =
                analyze_shell(&mesh.model(t, material, &loads), &SolverOptions::default()).unwrap();
            let out = recovered(&mesh, &r);
            let rec = out
                .iter()
                .map(|v| v.von_mises_pa(t)[0])
                .fold(0.0f64, f64::max);
            let face = r
                .elements
                .iter()
                .map(|e| e.von_mises_pa[0])
                .fold(0.0f64, f64::max);
            let (rec_err, face_err) = ((rec - exact) / exact, (face - exact) / exact);
            eprintln!("n {n}: recovered {rec_err:+.3e}, face centres {face_err:+.3e}");
            assert!(
                rec_err.abs() < face_err.abs(),
                "n {n}: {rec_err} vs {face_err}"
            );
            errors.push((rec_err.abs(), face_err.abs()));
        }
        for w in errors.windows(2) {
            eprintln!(
                "orders: recovered {:.2}, face centres {:.2}",
                (w[0].0 / w[1].0).log2(),
                (w[0].1 / w[1].1).log2()
            );
        }
    }

    #[test]
    fn the_recovery_gives_the_same_bits_on_one_and_two_threads() {
        let triangles = doubly_curved_shell(16, 20.0, 3.0);
        let quads = triangles.clone().with_grid_quads(16, 16);
        let loads = Loads {
            self_weight: true,
            point_loads: vec![(100, [1e3, -2e3, -5e3])],
            ..Default::default()
        };
        for (mesh, quad_element) in [
            (triangles, QuadElement::Flat),
            (quads.clone(), QuadElement::Flat),
            (quads, QuadElement::Curved),
        ] {
            let options = SolverOptions {
                quad_element,
                quad_gauss_samples: true,
                ..Default::default()
            };
            let r = analyze_shell(&mesh.model(0.08, Material::c30_37(), &loads), &options).unwrap();
            let go = || {
                [QuadSampling::Centre, QuadSampling::GaussPoints]
                    .map(|s| recover_from_results(&mesh.nodes, &mesh.triangles, &mesh.quads, &r, s))
            };
            let pool = |k| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(k)
                    .build()
                    .unwrap()
            };
            let (a, b) = (pool(1).install(go), pool(2).install(go));
            assert_eq!(a, b);
            assert!(a
                .iter()
                .flatten()
                .all(|v| v.moments_nm_per_m.iter().all(|m| m.is_finite())));
        }
    }
}
