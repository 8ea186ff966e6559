//! The shell analysis of a polygon mesh, as FEAnalysis runs it: the elements from the mesh's
//! faces (`QuadSplit`), the supports given a size (pads, bearings), the solve by either engine,
//! the stresses recovered at the vertices, the largest stress outside the support zones, the
//! mesh-quality notes and the analysed mesh with its result fields.

use serde::{Deserialize, Serialize};

use super::calculix::{analyze_shell_calculix, CalculixError};
use super::pad_outline::{cut_along_pads, PadOutline};
use super::pads::{
    max_outside_support_zones, max_outside_zones, padded_supports, support_pads, support_zones,
    PadHold,
};
use super::recovery::{recover_from_results, QuadSampling, RecoveryMethod};
use super::{
    analyze_shell, bearing_pads, face_von_mises, quad_is_analysable, BearingError,
    CollapsedTriangle, FeError, Loads, Material, ShellModel, ShellResults, SolverOptions,
    SHORT_EDGE_RATIO,
};
use crate::kernels::geometry::mesh::{Field, Mesh, MeshError};
use crate::kernels::geometry::quality::{mesh_quality, MeshQuality};
use crate::kernels::monitor::Monitor;

/// Who solves the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Engine {
    /// Heliform's own shell elements.
    Heliform,
    /// CalculiX (`ccx`): S6 shells on the triangles, or S4 on a mesh of quads only.
    Calculix,
}

/// How a quad face is analysed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum QuadSplit {
    /// Two triangles along the shorter diagonal.
    ShorterDiagonal,
    /// Four triangles around a node at the mean of the quad's corners.
    Centre,
    /// No split: the MITC4 shell quad on each quad face (triangles stay DKT + Allman).
    Quad4,
}

/// Where the summary stresses are taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StressSampling {
    /// The element centres (each face's largest).
    FaceCentres,
    /// The vertices, from the patch recovery of the element centres' resultants.
    RecoveredVertices,
    /// The vertices, from the patch recovery with the quads sampled at their 2 x 2 Gauss
    /// points (`QuadSampling::GaussPoints`).
    RecoveredGaussPoints,
}

/// What the analysis of a mesh is asked for, beside the mesh, its supports and its loads.
#[derive(Clone, Copy, Debug)]
pub struct MeshAnalysisOptions {
    pub engine: Engine,
    pub quad_split: QuadSplit,
    pub thickness_m: f64,
    pub material: Material,
    /// Each support's pad: held as `support_pad` within this distance of its vertex, m.
    pub support_pad_radius_m: f64,
    pub support_pad: PadHold,
    /// Which part of the shell a pad holds: the vertices within its radius, or its disc (the
    /// mesh cut along the circle).
    pub pad_outline: PadOutline,
    /// `k_s` of `PadHold::Bearing`, N/m³.
    pub pad_bearing_stiffness_n_m3: f64,
    /// The support zones the stress outside the supports leaves out reach this far beyond
    /// the pads, m.
    pub stress_exclusion_radius_m: f64,
    pub stress_sampling: StressSampling,
    pub solver: SolverOptions,
}

/// The results of [`analyse_mesh`], per vertex and face of the mesh.
#[derive(Clone, Debug)]
pub struct MeshAnalysis {
    /// Translation magnitude per vertex, m.
    pub displacement_m: Vec<f64>,
    pub max_displacement_m: f64,
    pub max_displacement_vertex: usize,
    /// Over the sampled fibres (`stress_sampling`), Pa.
    pub min_von_mises_pa: f64,
    pub max_von_mises_pa: f64,
    /// The largest outside the support zones, Pa, and where it is, m; `None` when everything
    /// is in a zone.
    pub outside_supports: Option<(f64, [f64; 3])>,
    /// Vertices held by the supports and their pads (with `PadOutline::Conforming` the
    /// outline's vertices too).
    pub pad_vertices: usize,
    /// Largest fibre von Mises stress per face (element centres), Pa.
    pub face_von_mises_pa: Vec<f64>,
    /// Largest recovered fibre von Mises stress per vertex, Pa.
    pub vertex_von_mises_pa: Vec<f64>,
    /// The engine's results (reactions, sums, strain energy), over the analysed nodes.
    pub results: ShellResults,
    pub quality: MeshQuality,
    /// Where the numbers are likely to depend on the mesh, one per entry.
    pub notes: Vec<String>,
    /// The mesh with its result fields.
    pub mesh: Mesh,
}

/// Errors of [`analyse_mesh`].
#[derive(Debug, thiserror::Error)]
pub enum MeshAnalysisError {
    #[error("support vertex {vertex} is not a vertex of the mesh ({count} vertices): choose the supports on this mesh")]
    SupportVertex { vertex: u32, count: usize },
    #[error(
        "engine = calculix does not take {0}: use `support_pad = each_vertex` or engine heliform"
    )]
    EngineTakesNoPads(&'static str),
    #[error(transparent)]
    Bearing(BearingError),
    #[error("face {face} (vertices {nodes:?}) is not a convex quad, which `quad_split = quad4` needs: fix the face or use `quad_split = shorter_diagonal`")]
    NotConvexQuad { face: u32, nodes: [u32; 4] },
    #[error(transparent)]
    Fe(FeError),
    #[error(transparent)]
    Calculix(CalculixError),
    #[error(transparent)]
    Mesh(#[from] MeshError),
    #[error("cancelled")]
    Cancelled,
}

/// The analysed nodes and triangles of `mesh` and each triangle's face: the mesh's own
/// triangulation, with every quad split into four around its corners' mean for `Centre` (the
/// centre nodes come after the mesh's vertices).
fn analysed_triangles(mesh: &Mesh, split: QuadSplit) -> (Vec<[f64; 3]>, Vec<[u32; 3]>, Vec<u32>) {
    let (triangles, face_of) = mesh.triangles_with_faces();
    let mut nodes = mesh.vertices.clone();
    if split != QuadSplit::Centre {
        return (nodes, triangles, face_of);
    }
    let mut out = Vec::with_capacity(triangles.len() * 2);
    let mut out_face = Vec::with_capacity(triangles.len() * 2);
    for (t, (tri, &fi)) in triangles.iter().zip(&face_of).enumerate() {
        let f = mesh.face(fi as usize);
        if f.len() != 4 {
            out.push(*tri);
            out_face.push(fi);
        } else if t == 0 || face_of[t - 1] != fi {
            let c = nodes.len() as u32;
            nodes.push(std::array::from_fn(|k| {
                f.iter().map(|&v| mesh.vertices[v as usize][k]).sum::<f64>() / 4.0
            }));
            for k in 0..4 {
                out.push([f[k], f[(k + 1) % 4], c]);
                out_face.push(fi);
            }
        }
    }
    (nodes, out, out_face)
}

/// The elements solved and the face of each (triangles first, then quads, the order of the
/// results).
struct Elements {
    triangles: Vec<[u32; 3]>,
    quads: Vec<[u32; 4]>,
    face: Vec<u32>,
    /// Quad faces analysed as their two triangles.
    split_quads: Vec<u32>,
}

/// The analysed elements for `quad_split = quad4`, from the split of [`analysed_triangles`]:
/// the quad faces as quads, the other faces' triangles; a quad face the element does not take
/// (non-convex or degenerate) keeps its two triangles, so that a mesh the split analyses is
/// analysed by default too.
fn quad4_elements(mesh: &Mesh, triangles: &[[u32; 3]], face_of: &[u32]) -> Elements {
    let (mut tris, mut quads, mut tri_face, mut quad_face) = (vec![], vec![], vec![], vec![]);
    let mut split_faces = vec![];
    for (t, (tri, &fi)) in triangles.iter().zip(face_of).enumerate() {
        let f = mesh.face(fi as usize);
        let first_of_face = t == 0 || face_of[t - 1] != fi;
        let quad = [f[0], f[1], f[2], f.get(3).copied().unwrap_or(f[0])];
        if f.len() == 4 && quad_is_analysable(quad.map(|v| mesh.vertices[v as usize])) {
            if first_of_face {
                quads.push(quad);
                quad_face.push(fi);
            }
        } else {
            if f.len() == 4 && first_of_face {
                split_faces.push(fi);
            }
            tris.push(*tri);
            tri_face.push(fi);
        }
    }
    tri_face.extend(quad_face);
    Elements {
        triangles: tris,
        quads,
        face: tri_face,
        split_quads: split_faces,
    }
}

/// Analyses `mesh` on `supports` (vertex, fixed `[ux, uy, uz, rx, ry, rz]`) under `loads`.
pub fn analyse_mesh(
    mesh: &Mesh,
    supports: &[(u32, [bool; 6])],
    loads: &Loads,
    o: &MeshAnalysisOptions,
    monitor: &dyn Monitor,
) -> Result<MeshAnalysis, MeshAnalysisError> {
    if let Some(&(v, _)) = supports
        .iter()
        .find(|s| s.0 as usize >= mesh.vertex_count())
    {
        return Err(MeshAnalysisError::SupportVertex {
            vertex: v,
            count: mesh.vertex_count(),
        });
    }
    let pad_radius = o.support_pad_radius_m;
    let centres: Vec<u32> = supports.iter().map(|s| s.0).collect();
    // The analysed mesh: the mesh itself, or cut along the pads' circles (its vertices first,
    // the outline's after them; each face's pieces keep the face's index in `face_origin`).
    let cut = (o.pad_outline == PadOutline::Conforming && pad_radius > 0.0)
        .then(|| cut_along_pads(mesh, &centres, pad_radius))
        .transpose()?;
    let am = cut.as_ref().map_or(mesh, |c| &c.mesh);
    let origin = |f: u32| cut.as_ref().map_or(f, |c| c.face_origin[f as usize]);
    let (nodes, triangles, am_face_of) = analysed_triangles(am, o.quad_split);
    // The elements solved: the triangles above, or the quads whole with `quad4`; the face
    // of each (the triangles above also serve the pads, zones and mesh quality). CalculiX
    // takes the quads as S4 when every face is a quad it takes, else all faces as the
    // triangles (S6) of the shorter-diagonal split (one deck holds one element type).
    let quad4 =
        (o.quad_split == QuadSplit::Quad4).then(|| quad4_elements(am, &triangles, &am_face_of));
    let calculix_split = o.engine == Engine::Calculix
        && quad4
            .as_ref()
            .is_some_and(|e| !e.triangles.is_empty() && !e.quads.is_empty());
    let Elements {
        triangles: element_tris,
        quads: element_quads,
        face: element_face,
        split_quads,
    } = match quad4 {
        Some(e) if !calculix_split => e,
        _ => Elements {
            triangles: triangles.clone(),
            quads: Vec::new(),
            face: am_face_of.clone(),
            split_quads: Vec::new(),
        },
    };
    // From here on faces are the mesh's own.
    let face_of: Vec<u32> = am_face_of.iter().map(|&f| origin(f)).collect();
    let element_face: Vec<u32> = element_face.iter().map(|&f| origin(f)).collect();
    let mut split_quads: Vec<u32> = split_quads.iter().map(|&f| origin(f)).collect();
    split_quads.dedup();
    if o.engine == Engine::Calculix {
        match o.support_pad {
            PadHold::Bearing => return Err(MeshAnalysisError::EngineTakesNoPads("bearings")),
            PadHold::RigidFooting => {
                return Err(MeshAnalysisError::EngineTakesNoPads("rigid footings"))
            }
            PadHold::EachVertex => {}
        }
    }
    let padded = match &cut {
        Some(c) => {
            let mut pad_of = c.pad_of.clone();
            pad_of.resize(nodes.len(), None);
            padded_supports(&pad_of, supports, o.support_pad)
        }
        None => support_pads(&nodes, &triangles, supports, pad_radius, o.support_pad),
    };
    let bearings = if o.support_pad == PadHold::Bearing {
        bearing_pads(
            &nodes,
            &triangles,
            &element_tris,
            &element_quads,
            supports,
            pad_radius,
            o.pad_bearing_stiffness_n_m3,
        )
        .map_err(MeshAnalysisError::Bearing)?
    } else {
        Vec::new()
    };
    let model = ShellModel {
        nodes: &nodes,
        triangles: &element_tris,
        quads: &element_quads,
        supports: &padded.supports,
        thickness_m: o.thickness_m,
        material: o.material,
        loads,
        rigid_footings: &padded.rigid_footings,
        bearings: &bearings,
    };
    monitor
        .checkpoint()
        .map_err(|_| MeshAnalysisError::Cancelled)?;
    let solver = SolverOptions {
        quad_gauss_samples: o.stress_sampling == StressSampling::RecoveredGaussPoints,
        ..o.solver
    };
    let r = match o.engine {
        Engine::Heliform => analyze_shell(&model, &solver).map_err(|e| match e {
            FeError::DegenerateQuad { quad, nodes } => MeshAnalysisError::NotConvexQuad {
                face: element_face[element_tris.len() + quad],
                nodes,
            },
            e => MeshAnalysisError::Fe(e),
        })?,
        Engine::Calculix => {
            analyze_shell_calculix(&model, &o.solver, None, monitor).map_err(|e| match e {
                CalculixError::Cancelled => MeshAnalysisError::Cancelled,
                CalculixError::Model(e) => MeshAnalysisError::Fe(e),
                e => MeshAnalysisError::Calculix(e),
            })?
        }
    };
    // The quality of the mesh the user made, not of its cut pieces; quad centres are no
    // vertices of the mesh: left out of the irregular count as the boundary is.
    let uncut = cut.as_ref().map(|_| analysed_triangles(mesh, o.quad_split));
    let (q_nodes, q_triangles) = uncut
        .as_ref()
        .map_or((&nodes, &triangles), |u| (&u.0, &u.1));
    let mut skip = mesh.boundary_vertices();
    skip.resize(q_nodes.len(), true);
    let quality = mesh_quality(q_nodes, q_triangles, mesh.faces(), &skip);
    let mut r = r;
    if let Some(c) = &cut {
        let outline = mesh.vertex_count()..c.mesh.vertex_count();
        r.reactions =
            outline_reactions_at_supports(&r.reactions, &nodes, outline, &c.pad_of, &centres);
    }
    let held: Vec<bool> = padded.pad_of.iter().map(|c| c.is_some()).collect();
    let mut notes = mesh_notes(am, supports, &held, &quality);
    notes.extend(collapsed_note(&r.collapsed_triangles, &element_face));
    notes.extend(split_quads_note(&split_quads, mesh));
    if calculix_split {
        notes.push("engine = calculix: the mesh has triangle faces (or quad faces the quad element cannot take) beside its quads, and a CalculiX deck holds one element type, so every quad face was analysed as two S6 triangles along the shorter diagonal, not as an S4; use engine heliform to keep the quads".into());
    }
    let fibres = face_von_mises(&r.elements, &element_face, mesh.face_count());
    let face_max: Vec<f64> = fibres.iter().map(|f| f[0].max(f[1]).max(f[2])).collect();
    let quad_sampling = match o.stress_sampling {
        StressSampling::RecoveredGaussPoints => QuadSampling::GaussPoints,
        StressSampling::FaceCentres | StressSampling::RecoveredVertices => QuadSampling::Centre,
    };
    let recovered = recover_from_results(&nodes, &element_tris, &element_quads, &r, quad_sampling);
    let vertex_fibres: Vec<[f64; 3]> = recovered
        .iter()
        .map(|v| v.von_mises_pa(o.thickness_m))
        .collect();
    let vertex_max: Vec<f64> = vertex_fibres
        .iter()
        .map(|f| f[0].max(f[1]).max(f[2]))
        .collect();
    let zones = support_zones(
        &nodes,
        &triangles,
        &centres,
        pad_radius + o.stress_exclusion_radius_m,
    );
    let (outside, (vmin, vmax)) = match o.stress_sampling {
        StressSampling::FaceCentres => {
            let outside =
                max_outside_support_zones(&triangles, &face_of, &zones.in_zone(), &face_max)
                    .map(|(s, f)| (s, face_centre(mesh, f)));
            (outside, (r.von_mises_min_pa.0, r.von_mises_max_pa.0))
        }
        StressSampling::RecoveredVertices | StressSampling::RecoveredGaussPoints => {
            let sampled: Vec<bool> = recovered
                .iter()
                .map(|v| v.method != RecoveryMethod::Unused)
                .collect();
            let outside = max_outside_zones(&nodes, &triangles, &zones, &sampled, &vertex_max)
                .map(|m| (m.value, m.point));
            let range = vertex_fibres
                .iter()
                .zip(&sampled)
                .filter(|(_, &s)| s)
                .flat_map(|(f, _)| f.iter().copied())
                .fold((f64::INFINITY, 0.0f64), |(lo, hi), x| {
                    (lo.min(x), hi.max(x))
                });
            (outside, range)
        }
    };
    if outside.is_none() {
        notes.push("everything is in a support zone (within `support_pad_radius_m` + `stress_exclusion_radius_m` of a support vertex): max_von_mises_outside_supports_pa is 0; lower `stress_exclusion_radius_m` or the pads".into());
    }
    // The mesh's vertices only (quad centres, if any, come after them).
    let nv = mesh.vertex_count();
    let magnitude: Vec<f64> = r.displacements[..nv]
        .iter()
        .map(|d| (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt())
        .collect();
    let (max_vertex, max_displacement) = magnitude
        .iter()
        .copied()
        .enumerate()
        .fold((0, 0.0f64), |m, (i, d)| if d > m.1 { (i, d) } else { m });
    let out = result_mesh(mesh, &r, &fibres, &face_max, o.engine == Engine::Heliform)
        .and_then(|m| recovered_fields(m, &vertex_fibres[..nv], &vertex_max[..nv]))?;
    Ok(MeshAnalysis {
        displacement_m: magnitude,
        max_displacement_m: max_displacement,
        max_displacement_vertex: max_vertex,
        min_von_mises_pa: vmin,
        max_von_mises_pa: vmax,
        outside_supports: outside,
        pad_vertices: held.iter().filter(|&&h| h).count(),
        face_von_mises_pa: face_max,
        vertex_von_mises_pa: vertex_max[..nv].to_vec(),
        results: r,
        quality,
        notes,
        mesh: out,
    })
}

/// The reactions with those of the pads' outline vertices (not vertices of the mesh) moved to
/// their pad's support vertex, statically equivalent: the force added, its moment about the
/// support vertex added to the moment.
fn outline_reactions_at_supports(
    reactions: &[(u32, [f64; 6])],
    nodes: &[[f64; 3]],
    outline: std::ops::Range<usize>,
    pad_of: &[Option<(usize, f64)>],
    centres: &[u32],
) -> Vec<(u32, [f64; 6])> {
    let mut out: Vec<(u32, [f64; 6])> = Vec::with_capacity(reactions.len());
    let mut at = std::collections::HashMap::new();
    let mut add = |v: u32, f: [f64; 6]| {
        let k = *at.entry(v).or_insert_with(|| {
            out.push((v, [0.0; 6]));
            out.len() - 1
        });
        for (s, x) in out[k].1.iter_mut().zip(f) {
            *s += x;
        }
    };
    for &(v, f) in reactions {
        let pad = outline
            .contains(&(v as usize))
            .then(|| pad_of[v as usize])
            .flatten();
        let Some((c, _)) = pad else {
            add(v, f);
            continue;
        };
        let (x, o) = (nodes[v as usize], nodes[centres[c] as usize]);
        let d = [x[0] - o[0], x[1] - o[1], x[2] - o[2]];
        let m = [
            d[1] * f[2] - d[2] * f[1],
            d[2] * f[0] - d[0] * f[2],
            d[0] * f[1] - d[1] * f[0],
        ];
        add(
            centres[c],
            [f[0], f[1], f[2], f[3] + m[0], f[4] + m[1], f[5] + m[2]],
        );
    }
    out
}

/// An aspect ratio above which a flat shell triangle is noted as poorly shaped: its bending
/// and membrane stiffness then depend on the direction of the split more than on the surface.
const POOR_ASPECT_RATIO: f64 = 5.0;

/// The mean of a face's vertices.
fn face_centre(mesh: &Mesh, face: usize) -> [f64; 3] {
    let f = mesh.face(face);
    std::array::from_fn(|k| {
        f.iter().map(|&v| mesh.vertices[v as usize][k]).sum::<f64>() / f.len() as f64
    })
}

/// What makes the analysis's numbers depend on the mesh; `held`: per analysed vertex, held by
/// a support or its pad.
fn mesh_notes(
    mesh: &Mesh,
    supports: &[(u32, [bool; 6])],
    held: &[bool],
    quality: &MeshQuality,
) -> Vec<String> {
    let mut notes = Vec::new();
    let mut has_supported_neighbour = vec![false; mesh.vertex_count()];
    for [a, b] in mesh.edges() {
        has_supported_neighbour[a as usize] |= held[b as usize];
        has_supported_neighbour[b as usize] |= held[a as usize];
    }
    let points: Vec<u32> = supports
        .iter()
        .map(|(v, _)| *v)
        .filter(|&v| !has_supported_neighbour[v as usize])
        .collect();
    if !points.is_empty() {
        let listed: Vec<String> = points.iter().take(10).map(|v| v.to_string()).collect();
        notes.push(format!(
            "{} support(s) hold a single vertex each (vertices {}{}): a point support is a singularity, so the displacement and stress next to it grow as the mesh is refined; give the supports the size of their footings with `support_pad_radius_m` (with `support_pad_outline = vertices` a pad radius under the mesh spacing holds the vertex alone)",
            points.len(),
            listed.join(", "),
            if points.len() > 10 { ", ..." } else { "" }
        ));
    }
    if let Some(&v) = quality.irregular_vertices.first() {
        notes.push(format!(
            "{} interior vertex(es) are irregular (first: {v}): results there converge more slowly with the mesh",
            quality.irregular_vertices.len()
        ));
    }
    if quality.max_aspect_ratio > POOR_ASPECT_RATIO {
        notes.push(format!(
            "the worst analysed triangle ({}) has an aspect ratio of {:.3e}, the smallest angle of any is {:.3e} deg: results near such triangles depend on the mesh",
            quality.worst_triangle, quality.max_aspect_ratio, quality.min_angle_deg
        ));
    }
    notes
}

/// The note naming the faces whose needle triangles were merged away, if any.
fn collapsed_note(collapsed: &[CollapsedTriangle], face_of: &[u32]) -> Option<String> {
    let first = collapsed.first()?;
    let [a, b] = first.short_edge;
    Some(format!(
        "{} needle triangle(s) had an edge shorter than {SHORT_EDGE_RATIO:e} of their longest and were left out of the stiffness, the edge's vertices merged into one (first: face {}, vertices {a} and {b}, edge {:.1e} of the longest): fix the mesh there if the short edge is not meant",
        collapsed.len(),
        face_of[first.triangle as usize],
        first.edge_ratio
    ))
}

/// The note for the quad faces `quad4` analysed as two triangles.
fn split_quads_note(split_faces: &[u32], mesh: &Mesh) -> Option<String> {
    let &first = split_faces.first()?;
    Some(format!(
        "{} quad face(s) are not convex, are degenerate or are needles (an edge under 1e-4 of the longest), which the MITC4 quad cannot take, and were analysed as two triangles along the shorter diagonal, a needle's short edge merged so that it is one triangle (first: face {first}, vertices {:?}): fix the face there if its shape is not meant",
        split_faces.len(),
        mesh.face(first as usize)
    ))
}

/// The analysed mesh: displacements and (where the engine gives them) rotations per vertex,
/// von Mises stresses per face.
fn result_mesh(
    mesh: &Mesh,
    r: &ShellResults,
    fibres: &[[f64; 3]],
    face_max: &[f64],
    rotations: bool,
) -> Result<Mesh, MeshError> {
    let mut out = mesh.clone();
    let per_vertex = |range: std::ops::Range<usize>| -> Vec<f64> {
        r.displacements[..mesh.vertex_count()]
            .iter()
            .flat_map(|d| d[range.clone()].to_vec())
            .collect()
    };
    out.set_vertex_field("displacement_m", Field::new(3, "m", per_vertex(0..3)))?;
    if rotations {
        out.set_vertex_field("rotation_rad", Field::new(3, "rad", per_vertex(3..6)))?;
    }
    for (k, name) in [
        "von_mises_top_pa",
        "von_mises_mid_pa",
        "von_mises_bottom_pa",
    ]
    .into_iter()
    .enumerate()
    {
        out.set_face_field(
            name,
            Field::new(1, "Pa", fibres.iter().map(|f| f[k]).collect()),
        )?;
    }
    out.set_face_field("von_mises_max_pa", Field::new(1, "Pa", face_max.to_vec()))?;
    Ok(out)
}

/// The recovered von Mises stresses per vertex as the mesh's vertex fields.
fn recovered_fields(mut out: Mesh, fibres: &[[f64; 3]], vmax: &[f64]) -> Result<Mesh, MeshError> {
    for (k, side) in ["top", "mid", "bottom"].into_iter().enumerate() {
        out.set_vertex_field(
            &format!("recovered_von_mises_{side}_pa"),
            Field::new(1, "Pa", fibres.iter().map(|f| f[k]).collect()),
        )?;
    }
    out.set_vertex_field(
        "recovered_von_mises_max_pa",
        Field::new(1, "Pa", vmax.to_vec()),
    )?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::quad4_elements;
    use crate::kernels::geometry::mesh::Mesh;

    #[test]
    fn quad4_keeps_the_triangles_of_a_quad_it_cannot_take() {
        // Two unit quads side by side, the second's far corner pushed back past its diagonal
        // (a dart, non-convex), and a triangle.
        let vertices = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
            [1.2, 0.2, 0.0],
            [0.0, 2.0, 0.0],
        ];
        let faces = vec![vec![0, 1, 4, 3], vec![1, 2, 5, 4], vec![3, 4, 6]];
        let mut needle_vertices = vertices[..5].to_vec();
        let mesh = Mesh::new(vertices, &faces).unwrap();
        let (triangles, face_of) = mesh.triangles_with_faces();
        let e = quad4_elements(&mesh, &triangles, &face_of);
        let (tris, quads, element_face, split) = (e.triangles, e.quads, e.face, e.split_quads);
        assert_eq!(quads, [[0, 1, 4, 3]]);
        assert_eq!(split, [1]);
        // The dart's two triangles and the triangle face, then the quad.
        let dart: Vec<[u32; 3]> = triangles
            .iter()
            .zip(&face_of)
            .filter(|(_, &f)| f == 1)
            .map(|(t, _)| *t)
            .collect();
        assert_eq!(dart.len(), 2);
        assert_eq!(tris.len(), 3);
        assert_eq!(tris[..2], dart[..]);
        assert_eq!(element_face, [1, 1, 2, 0]);
        // A needle quad (an edge 1e-6 of the others) is kept as its two triangles too.
        needle_vertices.push([1.0 + 1e-6, 1.0, 0.0]);
        let mesh = Mesh::new(needle_vertices, &[vec![0, 1, 4, 3], vec![1, 2, 5, 4]]).unwrap();
        let (triangles, face_of) = mesh.triangles_with_faces();
        let e = quad4_elements(&mesh, &triangles, &face_of);
        assert_eq!((e.quads, e.split_quads), (vec![[0, 1, 4, 3]], vec![1]));
        assert_eq!(e.triangles.len(), 2);
    }
}
