//! Dof numbering, sparsity pattern and assembly of the stiffness matrix and load vector.

use super::bearing::BearingPad;
use super::element::{local_triangle, shell_k_global, v3, LocalTriangle, K18};
use super::element_quad::{
    local_quad, quad_k_and_modes, quad_load_areas, LocalQuad, QuadElement, K24,
};
use super::element_quad_curved::{curved_quad, CurvedModes};
use super::model::{
    check_inputs, check_memory, CollapsedTriangle, FeError, LoadLumping, RigidFooting, ShellModel,
    SolverOptions,
};
use super::restraint::check_rigid_body_restraint;
use nalgebra::Vector3;
use rayon::prelude::*;

/// Assembled, not yet factorised system (exposed so callers and benches can time the phases).
pub struct AssembledSystem {
    pub(super) n_nodes: usize,
    pub(super) nodes: Vec<[f64; 3]>,
    pub(super) triangles: Vec<[u32; 3]>,
    pub(super) geoms: Vec<LocalTriangle>,
    /// Quads with merged vertices, and their geometry.
    pub(super) quads: Vec<[u32; 4]>,
    pub(super) quad_geoms: Vec<LocalQuad>,
    /// The element matrices (global, unlinked) as assembled, in `geoms` / `quad_geoms` order:
    /// the result passes' internal forces `K u` reuse them.
    pub(super) triangle_k: Vec<K18>,
    pub(super) quad_k: Vec<K24>,
    /// Per quad, the curved element's incompatible modes as its stiffness formed them (the
    /// results' resultants need them); `None` for the flat element.
    pub(super) quad_modes: Vec<Option<CurvedModes>>,
    pub(super) e: f64,
    pub(super) nu: f64,
    pub(super) t: f64,
    pub(super) alpha: f64,
    /// global dof (node*6+k) -> free dof index or usize::MAX.
    pub(super) dof_map: Vec<usize>,
    pub(super) n_free: usize,
    pub(super) col_ptr: Vec<usize>,
    pub(super) row_idx: Vec<usize>,
    pub(super) values: Vec<f64>,
    /// full global load vector (node*6+k).
    pub(super) f: Vec<f64>,
    pub(super) supports: Vec<(u32, [bool; 6])>,
    pub(super) unused_nodes: Vec<u32>,
    /// Triangles left out of the stiffness because a short edge of theirs was merged, with
    /// their input vertices (`triangles` holds them with the merged vertices).
    pub(super) collapsed: Vec<CollapsedTriangle>,
    /// `(node, the node it was merged into)`: it takes that node's displacement.
    pub(super) merged_nodes: Vec<(u32, u32)>,
    /// Rigid-footing links: a node with no dofs of its own moving with its footing's reference.
    pub(super) rigid: Vec<RigidLink>,
    /// The bearings, on the merged nodes.
    pub(super) bearings: Vec<BearingPad>,
    /// Estimated memory of this system (bytes), see [`system_bytes`].
    pub(super) assembled_bytes: f64,
    pub(super) memory_limit_bytes: Option<f64>,
    /// Whether the results hold the quads' Gauss-point resultants ([`SolverOptions`]).
    pub(super) quad_gauss_samples: bool,
}

/// Memory of an assembled system (bytes): the upper-triangle pattern and values (16 bytes per
/// entry), column pointers, the dof map and load vector (6 per node), the element geometry and
/// the element matrices.
pub(super) fn system_bytes(
    nonzeros: usize,
    free_dofs: usize,
    nodes: usize,
    triangles: usize,
    quads: usize,
) -> f64 {
    let geometry = std::mem::size_of::<LocalTriangle>() + 12 + std::mem::size_of::<K18>();
    let quad_geometry = std::mem::size_of::<LocalQuad>()
        + 16
        + std::mem::size_of::<K24>()
        + std::mem::size_of::<Option<CurvedModes>>();
    (16 * nonzeros
        + 8 * free_dofs
        + 6 * 16 * nodes
        + 2 * 24 * nodes
        + geometry * triangles
        + quad_geometry * quads) as f64
}

impl AssembledSystem {
    /// Number of free (unknown) dofs.
    pub fn free_dofs(&self) -> usize {
        self.n_free
    }
    /// Stored nonzeros of the upper triangle.
    pub fn nonzeros(&self) -> usize {
        self.values.len()
    }
}

/// A node of a rigid footing: its motion is its reference's rigid-body motion,
/// `u = u_ref + θ_ref × offset`, `θ = θ_ref`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct RigidLink {
    pub(super) node: u32,
    pub(super) reference: u32,
    /// `x_node − x_ref` (m).
    pub(super) offset: [f64; 3],
}

impl RigidLink {
    /// The 6 x 6 map from the reference's dofs to the node's: `[[I, −[d]×], [0, I]]`.
    fn transform(&self) -> nalgebra::Matrix6<f64> {
        let d = Vector3::from(self.offset);
        let mut t = nalgebra::Matrix6::identity();
        t.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-d.cross_matrix()));
        t
    }
}

/// Adds each linked node's entries of a global vector (forces and moments) to its reference,
/// moved there by `Tᵀ` (the moment gains `d × F`), and zeroes them: the vector of the
/// reduced unknowns, with the same resultant about any point.
pub(super) fn condense(rigid: &[RigidLink], v: &mut [f64]) {
    for l in rigid {
        let (s, m) = (l.node as usize * 6, l.reference as usize * 6);
        let f = Vector3::new(v[s], v[s + 1], v[s + 2]);
        let moment = Vector3::from(l.offset).cross(&f);
        for k in 0..3 {
            v[m + k] += f[k];
            v[m + 3 + k] += v[s + 3 + k] + moment[k];
        }
        v[s..s + 6].iter_mut().for_each(|x| *x = 0.0);
    }
}

/// Gives each linked node its reference's rigid-body motion (the inverse of [`condense`]).
pub(super) fn expand_rigid(rigid: &[RigidLink], u: &mut [f64]) {
    for l in rigid {
        let (s, m) = (l.node as usize * 6, l.reference as usize * 6);
        let w = Vector3::new(u[m + 3], u[m + 4], u[m + 5]);
        let r = w.cross(&Vector3::from(l.offset));
        for k in 0..3 {
            u[s + k] = u[m + k] + r[k];
            u[s + 3 + k] = w[k];
        }
    }
}

/// The links of the footings of a (merged) model, checked: a footing's vertices must be
/// unsupported, in no other footing, and no footing's reference.
fn rigid_links(model: &ShellModel) -> Result<Vec<RigidLink>, FeError> {
    let n = model.nodes.len();
    let mut supported = vec![false; n];
    for s in model.supports {
        supported[s.0 as usize] |= s.1.iter().any(|&f| f);
    }
    let mut reference_of = vec![u32::MAX; n];
    for f in model.rigid_footings {
        reference_of[f.reference as usize] = f.reference;
    }
    let mut links = Vec::new();
    for (i, f) in model.rigid_footings.iter().enumerate() {
        let err = |vertex, reason| FeError::RigidFooting {
            index: i,
            vertex,
            reason,
        };
        if reference_of[f.reference as usize] != f.reference {
            return Err(err(
                f.reference,
                "is the reference of one footing and a vertex of another: join the two footings",
            ));
        }
        for &v in &f.vertices {
            if v == f.reference {
                continue;
            }
            if supported[v as usize] {
                return Err(err(
                    v,
                    "is supported itself: support the footing at its reference only",
                ));
            }
            if reference_of[v as usize] != u32::MAX {
                return Err(err(
                    v,
                    "is in two footings or the reference of another: give each vertex one footing",
                ));
            }
            reference_of[v as usize] = f.reference;
            let (p, q) = (model.nodes[v as usize], model.nodes[f.reference as usize]);
            links.push(RigidLink {
                node: v,
                reference: f.reference,
                offset: [p[0] - q[0], p[1] - q[1], p[2] - q[2]],
            });
        }
    }
    Ok(links)
}

/// `Tᵀ K T` for an element with rigidly linked nodes (`t[p]` the transform of its node `p`).
fn linked_element<const D: usize>(
    ke: &nalgebra::SMatrix<f64, D, D>,
    t: &[Option<nalgebra::Matrix6<f64>>],
) -> nalgebra::SMatrix<f64, D, D> {
    let mut big = nalgebra::SMatrix::<f64, D, D>::identity();
    for (p, tp) in t.iter().enumerate() {
        if let Some(tp) = tp {
            big.fixed_view_mut::<6, 6>(p * 6, p * 6).copy_from(tp);
        }
    }
    big.transpose() * ke * big
}

/// The geometry of each quad, or the error naming the first degenerate one.
fn quad_geometry(nodes: &[[f64; 3]], quads: &[[u32; 4]]) -> Result<Vec<LocalQuad>, FeError> {
    element_geometry(nodes, quads, local_quad).map_err(|i| FeError::DegenerateQuad {
        quad: i,
        nodes: quads[i],
    })
}

/// Each element's geometry by `local` (in parallel), or the index of the first it refuses.
fn element_geometry<const N: usize, G: Send>(
    nodes: &[[f64; 3]],
    elements: &[[u32; N]],
    local: impl Fn([[f64; 3]; N]) -> Option<G> + Sync,
) -> Result<Vec<G>, usize> {
    let geoms: Vec<Option<G>> = elements
        .par_iter()
        .map(|e| local(e.map(|v| nodes[v as usize])))
        .collect();
    geoms
        .into_iter()
        .enumerate()
        .map(|(i, g)| g.ok_or(i))
        .collect()
}

/// An edge shorter than this fraction of its triangle's longest edge is merged into a point
/// (its two vertices share their dofs) and the triangles on it are left out of the stiffness.
/// Why: such a needle's stiffness against the relative motion of the edge's ends grows as the
/// inverse of the ratio (squared in bending) and swamps the Cholesky pivots; on a doubly curved
/// cap a needle of 1e-5 still gives the result of the mesh without it to 2e-6, one of 1e-6
/// makes the matrix numerically singular. At 1e-4 merging moves the geometry by 1e-4 of an
/// element, far below the discretisation error.
pub const SHORT_EDGE_RATIO: f64 = 1e-4;

/// The geometry of each triangle, or the error naming the first degenerate one.
fn triangle_geometry(nodes: &[[f64; 3]], tris: &[[u32; 3]]) -> Result<Vec<LocalTriangle>, FeError> {
    element_geometry(nodes, tris, local_triangle).map_err(|i| FeError::DegenerateTriangle {
        triangle: i,
        nodes: tris[i],
    })
}

/// The model with every edge shorter than [`SHORT_EDGE_RATIO`] of its triangle's longest merged:
/// per node the node it is merged into (itself if none), the triangles with merged vertices, and
/// the triangles that collapse.
fn merge_short_edges(
    nodes: &[[f64; 3]],
    tris: &[[u32; 3]],
) -> (Vec<u32>, Vec<[u32; 3]>, Vec<CollapsedTriangle>) {
    let mut parent: Vec<u32> = (0..nodes.len() as u32).collect();
    fn find(p: &mut [u32], mut x: u32) -> u32 {
        while p[x as usize] != x {
            p[x as usize] = p[p[x as usize] as usize];
            x = p[x as usize];
        }
        x
    }
    let len = |a: u32, b: u32| {
        let (p, q) = (nodes[a as usize], nodes[b as usize]);
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
    };
    let mut short = Vec::new();
    for (ti, t) in tris.iter().enumerate() {
        let edges = [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])];
        let lens = edges.map(|(a, b)| len(a, b));
        let longest = lens.iter().fold(0.0f64, |m, &l| m.max(l));
        for (k, &(a, b)) in edges.iter().enumerate() {
            if lens[k] < SHORT_EDGE_RATIO * longest {
                short.push((ti, [a, b], lens[k] / longest));
                let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
                if ra != rb {
                    let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
                    parent[hi as usize] = lo;
                }
            }
        }
    }
    let rep: Vec<u32> = (0..nodes.len() as u32)
        .map(|i| find(&mut parent, i))
        .collect();
    let merged: Vec<[u32; 3]> = tris.iter().map(|t| t.map(|v| rep[v as usize])).collect();
    let mut collapsed: Vec<CollapsedTriangle> = Vec::new();
    for (ti, edge, ratio) in short {
        if collapsed.last().is_some_and(|c| c.triangle == ti as u32) {
            continue;
        }
        collapsed.push(CollapsedTriangle {
            triangle: ti as u32,
            vertices: tris[ti],
            short_edge: edge,
            edge_ratio: ratio,
        });
    }
    // A triangle with no short edge of its own can still lose a vertex to a merge chain.
    for (ti, m) in merged.iter().enumerate() {
        if (m[0] == m[1] || m[1] == m[2] || m[2] == m[0])
            && !collapsed.iter().any(|c| c.triangle == ti as u32)
        {
            collapsed.push(CollapsedTriangle {
                triangle: ti as u32,
                vertices: tris[ti],
                short_edge: [tris[ti][0], tris[ti][1]],
                edge_ratio: 0.0,
            });
        }
    }
    collapsed.sort_by_key(|c| c.triangle);
    (rep, merged, collapsed)
}

/// The angle between a vertex normal and an element's own normal at that corner beyond which
/// the element takes its own as the director: a crease (a fold, an edge of a box) is a kink
/// of the surface, not a curve to smooth. 20° as Abaqus uses for its shells' nodal normals
/// (Abaqus Analysis User's Guide, "Defining the initial geometry of conventional shell
/// elements").
const CREASE_ANGLE_RAD: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// Each quad's directors: the unit vertex normals, the area-weighted mean of the normals of
/// the faces (quads and triangles) around each vertex, shared by the elements there so the
/// surface is continuous across them; at a crease ([`CREASE_ANGLE_RAD`]) the quad's own
/// normal at that corner.
fn quad_directors(
    nodes: &[[f64; 3]],
    tris: &[[u32; 3]],
    quads: &[[u32; 4]],
) -> Vec<[Vector3<f64>; 4]> {
    let p = |v: u32| v3(nodes[v as usize]);
    let mut sum = vec![Vector3::zeros(); nodes.len()];
    for t in tris {
        // Twice the area times the unit normal: half of it is the face's area-weighted normal.
        let n = (p(t[1]) - p(t[0])).cross(&(p(t[2]) - p(t[0]))) * 0.5;
        t.iter().for_each(|&v| sum[v as usize] += n);
    }
    for q in quads {
        // The diagonals' cross product is twice the (projected) area times the mean normal.
        let n = (p(q[2]) - p(q[0])).cross(&(p(q[3]) - p(q[1]))) * 0.5;
        q.iter().for_each(|&v| sum[v as usize] += n);
    }
    let cos_crease = CREASE_ANGLE_RAD.cos();
    quads
        .iter()
        .map(|q| {
            std::array::from_fn(|i| {
                let (prev, next) = (q[(i + 3) % 4], q[(i + 1) % 4]);
                let own = (p(next) - p(q[i])).cross(&(p(prev) - p(q[i]))).normalize();
                let shared = sum[q[i] as usize].normalize();
                if shared.dot(&own) >= cos_crease {
                    shared
                } else {
                    own
                }
            })
        })
        .collect()
}

/// Checks inputs, builds the dof numbering and sparsity pattern and assembles K and f, the
/// quads as `options.quad_element`.
pub fn assemble(model: &ShellModel, options: &SolverOptions) -> Result<AssembledSystem, FeError> {
    check_inputs(model, options)?;
    let n_nodes = model.nodes.len();
    let input_geo = triangle_geometry(model.nodes, model.triangles)?;
    let (rep, merged_tris, collapsed) = merge_short_edges(model.nodes, model.triangles);
    let merged_nodes: Vec<(u32, u32)> = (0..n_nodes as u32)
        .filter(|&i| rep[i as usize] != i)
        .map(|i| (i, rep[i as usize]))
        .collect();
    let is_collapsed = {
        let mut c = vec![false; model.triangles.len()];
        collapsed.iter().for_each(|t| c[t.triangle as usize] = true);
        c
    };
    // The merged model: the triangles that keep their area, supports and point loads moved to
    // the node their vertex was merged into.
    let kept: Vec<[u32; 3]> = merged_tris
        .iter()
        .zip(&is_collapsed)
        .filter(|(_, &c)| !c)
        .map(|(t, _)| *t)
        .collect();
    // Quads take part in no merge of their own; a merged vertex of theirs moves them with it.
    let quads: Vec<[u32; 4]> = model
        .quads
        .iter()
        .map(|q| q.map(|v| rep[v as usize]))
        .collect();
    if kept.is_empty() && quads.is_empty() {
        return Err(FeError::NoTriangles);
    }
    let mut quad_geo = quad_geometry(model.nodes, &quads).map_err(|e| match e {
        FeError::DegenerateQuad { quad, .. } => FeError::DegenerateQuad {
            quad,
            nodes: model.quads[quad],
        },
        e => e,
    })?;
    if options.quad_element == QuadElement::Curved {
        let directors = quad_directors(model.nodes, &kept, &quads);
        for ((g, q), v) in quad_geo.iter_mut().zip(&quads).zip(directors) {
            g.curved = Some(curved_quad(q.map(|i| model.nodes[i as usize]), v));
        }
    }
    let merged_supports: Vec<(u32, [bool; 6])> = model
        .supports
        .iter()
        .map(|&(v, f)| (rep[v as usize], f))
        .collect();
    let merged_loads = super::model::Loads {
        point_loads: model
            .loads
            .point_loads
            .iter()
            .map(|&(v, f)| (rep[v as usize], f))
            .collect(),
        ..model.loads.clone()
    };
    let merged_footings: Vec<RigidFooting> = model
        .rigid_footings
        .iter()
        .map(|f| {
            let reference = rep[f.reference as usize];
            let mut vertices: Vec<u32> = f
                .vertices
                .iter()
                .map(|&v| rep[v as usize])
                .filter(|&v| v != reference)
                .collect();
            vertices.sort_unstable();
            vertices.dedup();
            RigidFooting {
                reference,
                vertices,
            }
        })
        .collect();
    let merged_bearings: Vec<BearingPad> = model
        .bearings
        .iter()
        .map(|b| merged_bearing(b, &rep))
        .collect();
    let merged_model = ShellModel {
        triangles: &kept,
        quads: &quads,
        supports: &merged_supports,
        loads: &merged_loads,
        rigid_footings: &merged_footings,
        bearings: &merged_bearings,
        ..*model
    };
    let rigid = rigid_links(&merged_model)?;
    // The node whose dofs each node's motion is expressed in (itself unless rigidly linked).
    let mut master: Vec<u32> = (0..n_nodes as u32).collect();
    let mut link_of: Vec<Option<RigidLink>> = vec![None; n_nodes];
    for l in &rigid {
        master[l.node as usize] = l.reference;
        link_of[l.node as usize] = Some(*l);
    }
    let tris = merged_tris.as_slice();
    // Kept triangles take their merged vertices' positions (the mesh without the needles);
    // a collapsed one keeps its own geometry for its results.
    let geo: Vec<LocalTriangle> = if collapsed.is_empty() {
        input_geo
    } else {
        let merged_geo = triangle_geometry(model.nodes, &kept)?;
        let mut k = merged_geo.into_iter();
        input_geo
            .into_iter()
            .zip(&is_collapsed)
            .map(|(g, &c)| if c { g } else { k.next().unwrap_or(g) })
            .collect()
    };
    let SupportedModel {
        used,
        unused_nodes,
        fixed,
        supports,
    } = supported_model(&merged_model)?;
    let merged_away: Vec<bool> = (0..n_nodes).map(|i| rep[i] != i as u32).collect();
    let unused_nodes: Vec<u32> = unused_nodes
        .into_iter()
        .filter(|&v| !merged_away[v as usize])
        .collect();

    // Dof numbering: used nodes in index order, free dofs only.
    let mut dof_map = vec![usize::MAX; n_nodes * 6];
    let mut n_free = 0usize;
    for i in 0..n_nodes {
        if used[i] && master[i] == i as u32 {
            for k in 0..6 {
                if !fixed[i * 6 + k] {
                    dof_map[i * 6 + k] = n_free;
                    n_free += 1;
                }
            }
        }
    }
    // Node adjacency (including self), sorted.
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); n_nodes];
    let elements = kept
        .iter()
        .map(|t| t.as_slice())
        .chain(quads.iter().map(|q| q.as_slice()));
    for t in elements {
        for &a in t {
            for &b in t {
                adj[master[a as usize] as usize].push(master[b as usize]);
            }
        }
    }
    adj.par_iter_mut().for_each(|v| {
        v.sort_unstable();
        v.dedup();
    });
    // Memory of the pattern and values (8 + 8 bytes per stored entry), counted before allocating.
    let free_of = |a: usize| (0..6).filter(|&k| dof_map[a * 6 + k] != usize::MAX).count();
    let nonzeros: usize = (0..n_nodes)
        .filter(|&b| used[b])
        .map(|b| {
            let fb = free_of(b);
            adj[b]
                .iter()
                .map(|&a| a as usize)
                .take_while(|&a| a <= b)
                .map(|a| {
                    if a == b {
                        fb * (fb + 1) / 2
                    } else {
                        fb * free_of(a)
                    }
                })
                .sum::<usize>()
        })
        .sum();
    let assembled_bytes = system_bytes(nonzeros, n_free, n_nodes, tris.len(), quads.len());
    check_memory(
        "assembly",
        assembled_bytes,
        n_free,
        options.memory_limit_bytes,
    )?;
    // CSC upper pattern: column j (node b, comp k): rows = free dofs of neighbours a <= b.
    let mut col_ptr = Vec::with_capacity(n_free + 1);
    col_ptr.push(0usize);
    let mut row_idx = Vec::with_capacity(nonzeros);
    for b in 0..n_nodes {
        if !used[b] {
            continue;
        }
        for k in 0..6 {
            let j = dof_map[b * 6 + k];
            if j == usize::MAX {
                continue;
            }
            for &a in &adj[b] {
                let a = a as usize;
                if a > b {
                    break;
                }
                for kk in 0..6 {
                    let r = dof_map[a * 6 + kk];
                    if r != usize::MAX && r <= j {
                        row_idx.push(r);
                    }
                }
            }
            col_ptr.push(row_idx.len());
        }
    }
    drop(adj);
    let mut values = vec![0.0f64; row_idx.len()];
    let (e, nu, t) = (
        model.material.youngs_modulus_pa,
        model.material.poisson_ratio,
        model.thickness_m,
    );
    let alpha = options.drilling_alpha;
    // Adds one element matrix (global, node dofs in `verts` order) into the CSC values.
    let mut scatter = |ke: &[f64], d: usize, verts: &[u32]| {
        let links: Vec<_> = verts
            .iter()
            .map(|&v| link_of[v as usize].map(|l| l.transform()))
            .collect();
        let mut dofs = [usize::MAX; 24];
        for (p, &v) in verts.iter().enumerate() {
            for k in 0..6 {
                dofs[p * 6 + k] = dof_map[master[v as usize] as usize * 6 + k];
            }
        }
        let linked;
        let ke = if links.iter().any(|l| l.is_some()) {
            linked = if d == 18 {
                linked_element(&K18::from_column_slice(ke), &links)
                    .as_slice()
                    .to_vec()
            } else {
                linked_element(&K24::from_column_slice(ke), &links)
                    .as_slice()
                    .to_vec()
            };
            linked.as_slice()
        } else {
            ke
        };
        for (q, &cj) in dofs[..d].iter().enumerate() {
            if cj == usize::MAX {
                continue;
            }
            let (s, eidx) = (col_ptr[cj], col_ptr[cj + 1]);
            let rows = &row_idx[s..eidx];
            let column = &ke[q * d..(q + 1) * d];
            // A node's free dofs are consecutive rows of the column (the pattern lists each
            // neighbour's free dofs in order): one search per node, then the next entries.
            for (block, node_dofs) in dofs[..d].chunks_exact(6).enumerate() {
                let mut pos = None;
                for (k, &ri) in node_dofs.iter().enumerate() {
                    if ri == usize::MAX || ri > cj {
                        continue;
                    }
                    let at = match pos {
                        Some(p) if rows.get(p) == Some(&ri) => p,
                        // pattern built from the same adjacency: the entry exists
                        _ => match rows.binary_search(&ri) {
                            Ok(p) => p,
                            Err(_) => continue,
                        },
                    };
                    values[s + at] += column[block * 6 + k];
                    pos = Some(at + 1);
                }
            }
        }
    };
    // Element matrices in parallel, scattered in element order (deterministic).
    let triangle_k: Vec<K18> = geo
        .par_iter()
        .map(|g| shell_k_global(g, e, nu, t, alpha))
        .collect();
    for (i, ke) in triangle_k.iter().enumerate() {
        if !is_collapsed[i] {
            scatter(ke.as_slice(), 18, &tris[i]);
        }
    }
    let (quad_k, quad_modes): (Vec<K24>, Vec<Option<CurvedModes>>) = quad_geo
        .par_iter()
        .map(|g| quad_k_and_modes(g, e, nu, t, alpha))
        .unzip();
    for (ke, quad) in quad_k.iter().zip(&quads) {
        scatter(ke.as_slice(), 24, quad);
    }
    // Bearings: k_s m_ab on each direction's dofs of a and b (a pair of one element, so in the
    // pattern; the upper entry stands for both).
    for b in &merged_bearings {
        for &([na, nb], m) in &b.area_matrix {
            for (d, _) in b.directions.iter().enumerate().filter(|x| *x.1) {
                let (ra, rb) = (dof_map[na as usize * 6 + d], dof_map[nb as usize * 6 + d]);
                if ra == usize::MAX || rb == usize::MAX {
                    continue;
                }
                let (r, c) = (ra.min(rb), ra.max(rb));
                let (s, eidx) = (col_ptr[c], col_ptr[c + 1]);
                if let Ok(pos) = row_idx[s..eidx].binary_search(&r) {
                    values[s + pos] += b.stiffness_n_m3 * m;
                }
            }
        }
    }
    // Load vector (full).
    let mut f = vec![0.0f64; n_nodes * 6];
    let q_area = model.vertical_load_pa();
    if q_area != 0.0 {
        for (tri, g) in tris.iter().zip(&geo) {
            let shares = match options.load_lumping {
                LoadLumping::DualCell => dual_cell_areas(g),
                LoadLumping::ThirdArea => [g.area_m2 / 3.0; 3],
            };
            for (&v, a) in tri.iter().zip(shares) {
                f[v as usize * 6 + 2] -= q_area * a;
            }
        }
        // Quads: the consistent load of their bilinear fields, whatever the lumping.
        for (quad, g) in quads.iter().zip(&quad_geo) {
            for (&v, a) in quad.iter().zip(quad_load_areas(g)) {
                f[v as usize * 6 + 2] -= q_area * a;
            }
        }
    }
    for (node, p) in &merged_loads.point_loads {
        for k in 0..3 {
            f[*node as usize * 6 + k] += p[k];
        }
    }
    condense(&rigid, &mut f);
    Ok(AssembledSystem {
        n_nodes,
        nodes: model.nodes.to_vec(),
        triangles: tris.to_vec(),
        geoms: geo,
        quads,
        quad_geoms: quad_geo,
        triangle_k,
        quad_k,
        quad_modes,
        e,
        nu,
        t,
        alpha,
        dof_map,
        n_free,
        col_ptr,
        row_idx,
        values,
        f,
        supports,
        unused_nodes,
        collapsed,
        merged_nodes,
        rigid,
        bearings: merged_bearings,
        assembled_bytes,
        memory_limit_bytes: options.memory_limit_bytes,
        quad_gauss_samples: options.quad_gauss_samples,
    })
}

/// The parts of a triangle's area in its vertices' dual cells: the "mixed" Voronoi areas of
/// Meyer, Desbrun, Schröder and Barr (2003, "Discrete differential-geometry operators for
/// triangulated 2-manifolds", Fig. 4): `(|e_ij|² cot γ_k + |e_ik|² cot γ_j) / 8` for vertex i
/// of a non-obtuse triangle (γ the angle opposite), else A/2 at the obtuse vertex and A/4 at
/// the others. They sum to A. Under a uniform membrane stress N, the nodal forces of flat
/// facets are N times the cotangent Laplacian of the positions, which is 2 H n times exactly
/// these areas; so loads lumped with them are carried in membrane action at a vertex of any
/// valence, where A/3 lumping over- or under-loads vertices whose dual cell differs from A/3
/// per triangle (a valence-8 vertex of a union-jack grid: 4/3 h² instead of h²).
pub(super) fn dual_cell_areas(g: &LocalTriangle) -> [f64; 3] {
    let p = g.xy;
    let edge = |i: usize, j: usize| [p[j][0] - p[i][0], p[j][1] - p[i][1]];
    let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
    // cos-sign of the angle at vertex i, and its cotangent (2A = |cross| of the two edges).
    let two_a = 2.0 * g.area_m2;
    let angle = |i: usize| {
        let (a, b) = (edge(i, (i + 1) % 3), edge(i, (i + 2) % 3));
        (dot(a, b), dot(a, b) / two_a)
    };
    let (c, cot): (Vec<f64>, Vec<f64>) = (0..3).map(angle).unzip();
    if let Some(obtuse) = (0..3).find(|&i| c[i] < 0.0) {
        let mut a = [g.area_m2 / 4.0; 3];
        a[obtuse] = g.area_m2 / 2.0;
        return a;
    }
    let len2 = |i: usize, j: usize| dot(edge(i, j), edge(i, j));
    std::array::from_fn(|i| {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        (len2(i, j) * cot[k] + len2(i, k) * cot[j]) / 8.0
    })
}

/// A bearing on the merged nodes `rep`: a pair merged into one node adds both its entries to
/// that node's diagonal.
fn merged_bearing(b: &BearingPad, rep: &[u32]) -> BearingPad {
    let area_matrix = b
        .area_matrix
        .iter()
        .map(|&([a, c], m)| {
            let (ra, rc) = (rep[a as usize], rep[c as usize]);
            let m = if a != c && ra == rc { 2.0 * m } else { m };
            ([ra.min(rc), ra.max(rc)], m)
        })
        .collect();
    BearingPad {
        support: rep[b.support as usize],
        area_matrix,
        ..b.clone()
    }
}

/// The forces `K_b u` of the bearings (global, full) and their energy `½ uᵀ K_b u`.
pub(super) fn bearing_forces(bearings: &[BearingPad], u: &[f64], f: &mut [f64]) -> f64 {
    let mut energy = 0.0;
    for b in bearings {
        for &([na, nb], m) in &b.area_matrix {
            let km = b.stiffness_n_m3 * m;
            for (d, _) in b.directions.iter().enumerate().filter(|x| *x.1) {
                let (ga, gb) = (na as usize * 6 + d, nb as usize * 6 + d);
                f[ga] += km * u[gb];
                if na != nb {
                    f[gb] += km * u[ga];
                    energy += km * u[ga] * u[gb];
                } else {
                    energy += 0.5 * km * u[ga] * u[ga];
                }
            }
        }
    }
    energy
}

/// Which nodes carry dofs and which dofs are fixed, checked for point loads on unused nodes and
/// for support sufficiency (shared by the heliform solver and the CalculiX deck).
pub(super) struct SupportedModel {
    /// Per node: referenced by a triangle.
    pub(super) used: Vec<bool>,
    pub(super) unused_nodes: Vec<u32>,
    /// Per global dof `node * 6 + k`: fixed.
    pub(super) fixed: Vec<bool>,
    /// Merged supports (OR of repeated nodes), in first-appearance order.
    pub(super) supports: Vec<(u32, [bool; 6])>,
}

pub(super) fn supported_model(model: &ShellModel) -> Result<SupportedModel, FeError> {
    let n_nodes = model.nodes.len();
    let tris = model.triangles;
    let mut used = vec![false; n_nodes];
    for &v in tris.iter().flatten().chain(model.quads.iter().flatten()) {
        used[v as usize] = true;
    }
    let unused_nodes: Vec<u32> = (0..n_nodes as u32).filter(|&i| !used[i as usize]).collect();
    for (i, (node, _)) in model.loads.point_loads.iter().enumerate() {
        if !used[*node as usize] {
            return Err(FeError::PointLoadNode {
                index: i,
                node: *node,
                reason: "is used by no triangle (it has no stiffness)",
            });
        }
    }
    // Merge supports (OR), keep first-appearance order.
    let mut fixed = vec![false; n_nodes * 6];
    let mut supports: Vec<(u32, [bool; 6])> = Vec::new();
    let mut sup_pos = vec![usize::MAX; n_nodes];
    for &(node, f) in model.supports {
        let ni = node as usize;
        if sup_pos[ni] == usize::MAX {
            sup_pos[ni] = supports.len();
            supports.push((node, [false; 6]));
        }
        for k in 0..6 {
            if f[k] {
                fixed[ni * 6 + k] = true;
                supports[sup_pos[ni]].1[k] = true;
            }
        }
    }
    // Support sufficiency per connected part (clear error instead of a failed pivot).
    let links: Vec<[u32; 2]> = model
        .rigid_footings
        .iter()
        .flat_map(|f| f.vertices.iter().map(|&v| [f.reference, v]))
        .collect();
    // A quad joins its vertices as its two triangles would.
    let connected: Vec<[u32; 3]> = tris
        .iter()
        .copied()
        .chain(
            model
                .quads
                .iter()
                .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]),
        )
        .collect();
    // A bearing restrains the rigid motions that move a vertex it bears on in its directions
    // (its energy k_s ∫ |u_d|² dA is then positive), as holding those vertices would.
    let restrained = if model.bearings.is_empty() {
        std::borrow::Cow::Borrowed(&fixed)
    } else {
        let mut r = fixed.clone();
        for b in model.bearings {
            for &([a, c], m) in &b.area_matrix {
                if a == c && m > 0.0 {
                    for (d, _) in b.directions.iter().enumerate().filter(|x| *x.1) {
                        r[a as usize * 6 + d] = true;
                    }
                }
            }
        }
        std::borrow::Cow::Owned(r)
    };
    check_rigid_body_restraint(model.nodes, &connected, &links, &used, &restrained)?;
    Ok(SupportedModel {
        used,
        unused_nodes,
        fixed,
        supports,
    })
}
