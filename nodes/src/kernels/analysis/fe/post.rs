//! Result recovery: element forces, stresses, strain energy, reactions and load sums.

use super::assemble::AssembledSystem;
use super::element::{centroid_resultants, to_local, v3, Frame, U18};
use super::element_quad::{bilinear, gauss2, quad_resultants_at, LocalQuad, U24};
use super::element_quad_curved::CurvedModes;
use super::model::{ElementResult, FeError, ShellResults};
use super::recovery::ResultantSample;
use nalgebra::{SMatrix, Vector3};
use rayon::prelude::*;
use std::ops::SubAssign;

/// Element displacement vector with the element's rigid-body motion removed (translation of
/// vertex 1 and the mean rotation vector). K_e annihilates rigid motion analytically, so this
/// changes nothing but the roundoff: internal forces are then computed from the (small)
/// deformation rather than from large rigid displacements, which keeps the reaction balance
/// at ~1e-12 even for very flexible shells.
fn element_deformation<const N: usize, const D: usize>(
    nodes: &[[f64; 3]],
    tri: &[u32; N],
    u: &[f64],
) -> SMatrix<f64, D, 1> {
    let mut ue = SMatrix::<f64, D, 1>::zeros();
    for (p, &v) in tri.iter().enumerate() {
        ue.fixed_rows_mut::<6>(p * 6)
            .copy_from_slice(&u[v as usize * 6..v as usize * 6 + 6]);
    }
    let mut w = Vector3::zeros();
    for p in 0..N {
        w += ue.fixed_rows::<3>(p * 6 + 3) / N as f64;
    }
    let t0: Vector3<f64> = ue.fixed_rows::<3>(0).into_owned();
    let x0 = v3(nodes[tri[0] as usize]);
    for (p, &v) in tri.iter().enumerate() {
        let r = w.cross(&(v3(nodes[v as usize]) - x0));
        ue.fixed_rows_mut::<3>(p * 6).sub_assign(t0 + r);
        ue.fixed_rows_mut::<3>(p * 6 + 3).sub_assign(w);
    }
    ue
}

fn von_mises(s: Vector3<f64>) -> f64 {
    (s[0] * s[0] - s[0] * s[1] + s[1] * s[1] + 3.0 * s[2] * s[2])
        .max(0.0)
        .sqrt()
}

/// Von Mises of the fibre stresses `N/t ± 6M/t²` at `[top (+e3), middle, bottom]`.
pub(super) fn fibre_von_mises(nf: Vector3<f64>, m: Vector3<f64>, t: f64) -> [f64; 3] {
    [1.0, 0.0, -1.0].map(|side| von_mises(nf / t + m * (side * 6.0 / (t * t))))
}

/// An element's results from its centre resultants.
fn element_result(frame: &Frame, nf: Vector3<f64>, m: Vector3<f64>, t: f64) -> ElementResult {
    let vm = fibre_von_mises(nf, m, t);
    ElementResult {
        frame: std::array::from_fn(|r| std::array::from_fn(|c| frame[(r, c)])),
        membrane_forces_n_per_m: nf.into(),
        moments_nm_per_m: m.into(),
        von_mises_pa: vm,
    }
}

/// Triangles as evaluated: a collapsed triangle on its own vertices (which carry the merged
/// displacements), adding no force since it is not in the stiffness.
fn evaluated_triangles(sys: &AssembledSystem) -> (Vec<[u32; 3]>, Vec<bool>) {
    let mut vertices = sys.triangles.clone();
    let mut in_stiffness = vec![true; vertices.len()];
    for c in &sys.collapsed {
        vertices[c.triangle as usize] = c.vertices;
        in_stiffness[c.triangle as usize] = false;
    }
    (vertices, in_stiffness)
}

/// Internal forces (global, full, condensed onto the rigid links' references) and strain
/// energy for displacements `u`, from the element matrices as assembled.
pub(super) fn element_forces(sys: &AssembledSystem, u: &[f64]) -> (Vec<f64>, f64) {
    let (vertices, in_stiffness) = evaluated_triangles(sys);
    let per_triangle: Vec<(U18, f64)> = (0..vertices.len())
        .into_par_iter()
        .map(|i| {
            let ue: U18 = element_deformation(&sys.nodes, &vertices[i], u);
            let fe = if in_stiffness[i] {
                sys.triangle_k[i] * ue
            } else {
                U18::zeros()
            };
            (fe, 0.5 * ue.dot(&fe))
        })
        .collect();
    let per_quad: Vec<(U24, f64)> = sys
        .quad_k
        .par_iter()
        .zip(sys.quads.par_iter())
        .map(|(ke, quad)| {
            let ue: U24 = element_deformation(&sys.nodes, quad, u);
            let fe = ke * ue;
            (fe, 0.5 * ue.dot(&fe))
        })
        .collect();
    let mut fint = vec![0.0f64; sys.n_nodes * 6];
    let mut energy = 0.0;
    let tri_parts = per_triangle
        .iter()
        .zip(&sys.triangles)
        .map(|((fe, en), t)| (fe.as_slice(), en, t.as_slice()));
    let quad_parts = per_quad
        .iter()
        .zip(&sys.quads)
        .map(|((fe, en), q)| (fe.as_slice(), en, q.as_slice()));
    for (fe, en, verts) in tri_parts.chain(quad_parts) {
        for (p, &v) in verts.iter().enumerate() {
            for k in 0..6 {
                fint[v as usize * 6 + k] += fe[p * 6 + k];
            }
        }
        energy += en;
    }
    energy += super::assemble::bearing_forces(&sys.bearings, u, &mut fint);
    super::assemble::condense(&sys.rigid, &mut fint);
    (fint, energy)
}

/// Resultants and stresses at each element's centre for displacements `u`, triangles first,
/// and, if the system asks for them, each quad's resultants at its 2 x 2 Gauss points.
pub(super) fn element_results(
    sys: &AssembledSystem,
    u: &[f64],
) -> (Vec<ElementResult>, Vec<[ResultantSample; 4]>) {
    let (e, nu, t, alpha) = (sys.e, sys.nu, sys.t, sys.alpha);
    let (vertices, _) = evaluated_triangles(sys);
    let mut elements: Vec<ElementResult> = sys
        .geoms
        .par_iter()
        .zip(vertices.par_iter())
        .map(|(g, tri)| {
            let ue: U18 = element_deformation(&sys.nodes, tri, u);
            let (nf, m) = centroid_resultants(g, &to_local(&g.frame, &ue), e, nu, t);
            element_result(&g.frame, nf, m, t)
        })
        .collect();
    let quads = sys
        .quad_geoms
        .par_iter()
        .zip(sys.quad_modes.par_iter())
        .zip(sys.quads.par_iter());
    let material = (e, nu, t, alpha);
    let centre = |g: &LocalQuad, modes: &Option<CurvedModes>, ue: &U24| {
        let [(frame, nf, m)] = quad_resultants_at(g, modes.as_ref(), ue, material, [(0.0, 0.0)]);
        element_result(&frame, nf, m, t)
    };
    if !sys.quad_gauss_samples {
        elements.par_extend(
            quads.map(|((g, modes), quad)| {
                centre(g, modes, &element_deformation(&sys.nodes, quad, u))
            }),
        );
        return (elements, Vec::new());
    }
    let (quad_elements, gauss): (Vec<ElementResult>, Vec<[ResultantSample; 4]>) = quads
        .map(|((g, modes), quad)| {
            let points = gauss2();
            let ue: U24 = element_deformation(&sys.nodes, quad, u);
            let at = quad_resultants_at(g, modes.as_ref(), &ue, material, points);
            let samples = std::array::from_fn(|k| {
                let (frame, nf, m) = at[k];
                let (n, _) = bilinear(points[k].0, points[k].1);
                let point = (0..4).fold(Vector3::zeros(), |p, i| {
                    p + v3(sys.nodes[quad[i] as usize]) * n[i]
                });
                ResultantSample {
                    point: point.into(),
                    frame: std::array::from_fn(|r| std::array::from_fn(|c| frame[(r, c)])),
                    membrane_forces_n_per_m: nf.into(),
                    moments_nm_per_m: m.into(),
                }
            });
            (centre(g, modes, &ue), samples)
        })
        .unzip();
    elements.extend(quad_elements);
    (elements, gauss)
}

/// The smallest and largest von Mises stress over elements and fibres, with the element.
pub(super) fn von_mises_range(elements: &[ElementResult]) -> ((f64, u32), (f64, u32)) {
    let mut vmin = (f64::INFINITY, 0u32);
    let mut vmax = (f64::NEG_INFINITY, 0u32);
    for (i, er) in elements.iter().enumerate() {
        for &v in &er.von_mises_pa {
            if v < vmin.0 {
                vmin = (v, i as u32);
            }
            if v > vmax.0 {
                vmax = (v, i as u32);
            }
        }
    }
    (vmin, vmax)
}

/// The largest translation magnitude and its node.
pub(super) fn largest_translation(displacements: &[[f64; 6]]) -> (f64, u32) {
    let mut umax = (0.0f64, 0u32);
    for (i, d) in displacements.iter().enumerate() {
        let m = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if m > umax.0 {
            umax = (m, i as u32);
        }
    }
    umax
}

pub(super) fn postprocess(
    sys: &AssembledSystem,
    u: &[f64],
    (fint, energy): (Vec<f64>, f64),
) -> Result<ShellResults, FeError> {
    let (elements, quad_gauss_samples) = element_results(sys, u);
    let (vmin, vmax) = von_mises_range(&elements);
    let mut reactions = Vec::with_capacity(sys.supports.len());
    for &(node, flags) in &sys.supports {
        let mut r = [0.0; 6];
        for k in 0..6 {
            if flags[k] {
                let g = node as usize * 6 + k;
                r[k] = fint[g] - sys.f[g];
            }
        }
        reactions.push((node, r));
    }
    // A bearing's reaction: its forces on the shell, −K_b u, summed at its support vertex
    // (the moment about that vertex), added to the vertex's own if it is held too.
    for b in &sys.bearings {
        let mut own = vec![0.0; sys.n_nodes * 6];
        super::assemble::bearing_forces(std::slice::from_ref(b), u, &mut own);
        let x0 = v3(sys.nodes[b.support as usize]);
        let mut r = [0.0; 6];
        for i in 0..sys.n_nodes {
            let f = -Vector3::new(own[i * 6], own[i * 6 + 1], own[i * 6 + 2]);
            if f == Vector3::zeros() {
                continue;
            }
            let m = (v3(sys.nodes[i]) - x0).cross(&f);
            for k in 0..3 {
                r[k] += f[k];
                r[3 + k] += m[k];
            }
        }
        match reactions.iter_mut().find(|(v, _)| *v == b.support) {
            Some((_, held)) => (0..6).for_each(|k| held[k] += r[k]),
            None => reactions.push((b.support, r)),
        }
    }
    let displacements: Vec<[f64; 6]> = (0..sys.n_nodes)
        .map(|i| std::array::from_fn(|k| u[i * 6 + k]))
        .collect();
    let umax = largest_translation(&displacements);
    if !(energy.is_finite() && umax.0.is_finite()) {
        return Err(FeError::NonFiniteSolution);
    }
    Ok(ShellResults {
        displacements,
        max_displacement_m: umax.0,
        max_displacement_node: umax.1,
        elements,
        quad_gauss_samples,
        von_mises_min_pa: vmin,
        von_mises_max_pa: vmax,
        reactions,
        reaction_sum: [0.0; 6],
        applied_load_sum: [0.0; 6],
        strain_energy_j: energy,
        unused_nodes: sys.unused_nodes.clone(),
        collapsed_triangles: sys.collapsed.clone(),
    })
    .map(|mut r| {
        let (rs, ls) = sys.sums(&r.reactions);
        r.reaction_sum = rs;
        r.applied_load_sum = ls;
        r
    })
}

impl AssembledSystem {
    /// Resultant (forces, moments about the origin) of reactions and of applied loads.
    fn sums(&self, reactions: &[(u32, [f64; 6])]) -> ([f64; 6], [f64; 6]) {
        let pos = &self.nodes;
        let acc = |node: usize, v: &[f64], out: &mut [f64; 6]| {
            let fv = Vector3::new(v[0], v[1], v[2]);
            let m = v3(pos[node]).cross(&fv);
            for k in 0..3 {
                out[k] += fv[k];
                out[3 + k] += m[k] + v[3 + k];
            }
        };
        let mut rs = [0.0; 6];
        for (node, r) in reactions {
            acc(*node as usize, r, &mut rs);
        }
        let mut ls = [0.0; 6];
        for i in 0..self.n_nodes {
            acc(i, &self.f[i * 6..i * 6 + 6], &mut ls);
        }
        (rs, ls)
    }
}

/// Per polygon face of a mesh split into triangles (`face_of[t]` = the face of triangle `t`):
/// the largest von Mises stress of its triangles at each fibre `[top, middle, bottom]` (Pa).
pub fn face_von_mises(elements: &[ElementResult], face_of: &[u32], faces: usize) -> Vec<[f64; 3]> {
    let mut fibres = vec![[0.0f64; 3]; faces];
    for (e, &f) in elements.iter().zip(face_of) {
        for (fk, vk) in fibres[f as usize].iter_mut().zip(e.von_mises_pa) {
            *fk = fk.max(vk);
        }
    }
    fibres
}
