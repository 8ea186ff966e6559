//! Linear-elastic flat-facet triangular shell solver (Karamba-like check of thin concrete shells).
//!
//! # Method
//! * **Element**: each triangle is a flat facet with 6 dofs per node (`ux uy uz rx ry rz`).
//!   - Bending: DKT, the Discrete Kirchhoff Triangle (Batoz, Bathe & Ho 1980, IJNME 15:1771),
//!     integrated exactly with the 3 mid-side points. Kirchhoff theory: no transverse shear
//!     flexibility (fine for the thin shells this kernel checks, span/t > ~20).
//!   - Membrane: Allman's (1984) triangle with drilling rotations, built as the 6-node LST whose
//!     mid-side displacements are expressed through corner translations and rotations (Cook et
//!     al., *Concepts and Applications of FEA*, 4th ed., §9.4). Chosen over Felippa's ANDES-OPT
//!     because its stiffness is fully derivable from the LST and checkable (patch tests below).
//!   - Drilling stabilisation: the Allman field has one spurious zero-energy mode (all three
//!     drilling rotations equal, no translation). It is removed by the penalty
//!     `½ α G t A (θ̄ − ω)²`, θ̄ the mean nodal drilling rotation and ω = ½(v,x − u,y) of the
//!     corner-linear field. This vanishes for rigid-body motion and constant-strain states, so
//!     patch tests and rigid-body modes are unaffected; it also makes the global `rz` of nodes
//!     whose elements are all coplanar non-singular. Default `α = 1e-3`
//!     ([`SolverOptions::drilling_alpha`]); the tests show results change by < 0.1 % for
//!     α from 1e-5 to 1e-1.
//! * **Frames**: element frame origin at vertex 1, `e1` along edge 1→2, `e3` along
//!   `(p2−p1)×(p3−p1)` (so the vertex winding decides which side is "top"), `e2 = e3×e1`.
//! * **Loads**: self-weight (`ρ g t` per area, g = 9.81 m/s², −z) and the area load (Pa per
//!   area of shell surface, positive = downward −z) are lumped as A/3 per vertex (forces only);
//!   point loads are global force components at nodes (N).
//! * **Assembly**: element matrices are computed in parallel with rayon in fixed-size chunks and
//!   scattered into a precomputed CSC pattern (upper triangle of the free dofs) in element
//!   order, so the result is bit-identical for any thread count.
//! * **Solve**: faer 0.24 sparse supernodal Cholesky (LLᵀ) with AMD fill-reducing ordering, a
//!   fixed 2-way parallelism (deterministic), plus one step of iterative refinement.
//! * **Singularity**: before factorising, each connected part of the mesh is checked for
//!   support sufficiency against its six rigid-body motions; an unrestrained motion is reported
//!   by direction and with the part's vertices ([`FeError::Mechanism`]). A non-positive pivot
//!   left after that is reported with the node and dof ([`FeError::Singular`]).
//! * **Results** (at element centroids, element frame): membrane forces `N = [Nx, Ny, Nxy]`
//!   (N/m), moments `M = [Mx, My, Mxy]` (N·m/m, `M = D κ`, κx = −w,xx), fibre stresses
//!   `σ = N/t ± 6M/t²` (top = +e3 side) and their plane-stress von Mises value
//!   `sqrt(σx² − σxσy + σy² + 3τxy²)`. Reactions are `K u − f` on restrained dofs, assembled
//!   element by element.
//! * Nodes referenced by no triangle carry no dofs: they are listed in
//!   [`ShellResults::unused_nodes`] with zero displacement.
//!
//! # Verification (see `tests.rs`)
//! Scordelis-Lo roof, pinched cylinder, pinched hemisphere (MacNeal & Harder 1985, Finite
//! Elements in Analysis and Design 1:3-20), Timoshenko & Woinowsky-Krieger square plates,
//! patch tests, rigid-body modes, equilibrium, extreme parameters.
//!
//! Scordelis-Lo roof (quarter model, one diagonal per quad, mid free-edge vertical
//! displacement; 2 shared cores, assembly / solve incl. result recovery):
//!
//! | n x n | free dofs | w_mid | vs 0.3024 | vs 0.3006 (Kirchhoff) | assembly s | solve s |
//! |---|---|---|---|---|---|---|
//! | 4 | 108 | 0.30366 | +0.42 % | +1.02 % | 0.0001 | 0.0001 |
//! | 8 | 408 | 0.29855 | −1.27 % | −0.68 % | 0.0003 | 0.0008 |
//! | 16 | 1584 | 0.29980 | −0.86 % | −0.27 % | 0.0013 | 0.0054 |
//! | 32 | 6240 | 0.30032 | −0.69 % | −0.09 % | 0.0075 | 0.038 |
//! | 64 | 24768 | 0.30048 | −0.64 % | −0.04 % | 0.047 | 0.26 |
//! | 128 | 98688 | 0.30052 | −0.62 % | −0.02 % | 0.21 | 1.5 |
//!
//! DKT is a Kirchhoff element, so it converges to the Kirchhoff-Love value ≈ 0.3006
//! (Kiendl et al. 2009), not to MacNeal-Harder's 0.3024 (which includes shear flexibility).
//! Pinched cylinder (octant, P/4 = 0.25): 1.854e-5 / 1.847e-5 / 1.839e-5 for 16/32/48
//! divisions, i.e. +1.6 / +1.2 / +0.8 % vs 1.8248e-5, converging from above; use ≥ 32x32 on
//! the octant for ~1 %. Pinched hemisphere (quarter): 0.0360 / 0.0822 / 0.0926 / 0.0934 for
//! 8/16/32/64 vs 0.094 (0.0924): flat facets lock in membrane on coarse meshes; ≥ 32x32 needed.

// Small dense element kernels read clearer with index loops.
#![allow(clippy::needless_range_loop)]

mod element;
pub mod models;
#[cfg(test)]
mod tests;

use element::{local_triangle, shell_k_global, to_local, LocalTriangle};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use rayon::prelude::*;

/// Standard gravity (m/s²) used for self-weight.
pub const GRAVITY_M_S2: f64 = 9.81;

/// Isotropic linear-elastic material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
    pub density_kg_m3: f64,
}

impl Material {
    /// Normal-weight concrete, f'c = 4000 psi: ACI 318-19 §19.2.2.1(b) `Ec = 57000 √f'c` (psi)
    /// = 3.605e6 psi = 24.86 GPa; ν = 0.2 (ACI 318 commentary / typical); 2400 kg/m³ (plain
    /// normal-weight concrete).
    pub fn concrete_4000psi() -> Self {
        let ec_psi = 57000.0 * 4000f64.sqrt();
        Material {
            youngs_modulus_pa: ec_psi * 6894.757293168,
            poisson_ratio: 0.2,
            density_kg_m3: 2400.0,
        }
    }
    /// Eurocode 2 (EN 1992-1-1) Table 3.1, class C30/37: Ecm = 33 GPa; ν = 0.2 (§3.1.3(4));
    /// 2500 kg/m³ for reinforced concrete (EN 1991-1-1 Annex A).
    pub fn c30_37() -> Self {
        Material {
            youngs_modulus_pa: 33.0e9,
            poisson_ratio: 0.2,
            density_kg_m3: 2500.0,
        }
    }
}

/// Load case.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Loads {
    /// Self-weight `ρ g t` per unit area, downward (−z).
    pub self_weight: bool,
    /// Vertical area load in Pa per unit shell-surface area; positive = downward (−z).
    pub area_load_pa: f64,
    /// `(node index, [Fx, Fy, Fz] in N, global)`.
    pub point_loads: Vec<(u32, [f64; 3])>,
}

/// Plain-data shell model.
#[derive(Clone, Copy, Debug)]
pub struct ShellModel<'a> {
    /// Node coordinates (m).
    pub nodes: &'a [[f64; 3]],
    /// Triangles as node indices; the winding defines the element normal (top side).
    pub triangles: &'a [[u32; 3]],
    /// `(node, [ux, uy, uz, rx, ry, rz] fixed)`; repeated nodes are OR-ed.
    pub supports: &'a [(u32, [bool; 6])],
    pub thickness_m: f64,
    pub material: Material,
    pub loads: &'a Loads,
}

/// Solver options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverOptions {
    /// Drilling stabilisation α (dimensionless, multiplies G t A). Default 1e-3.
    pub drilling_alpha: f64,
}
impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            drilling_alpha: 1e-3,
        }
    }
}

/// Element results at the centroid, in the element frame.
#[derive(Clone, Debug, PartialEq)]
pub struct ElementResult {
    /// Rows: local axes e1, e2, e3 in global coordinates.
    pub frame: [[f64; 3]; 3],
    /// `[Nx, Ny, Nxy]` (N/m).
    pub membrane_forces_n_per_m: [f64; 3],
    /// `[Mx, My, Mxy]` (N·m/m).
    pub moments_nm_per_m: [f64; 3],
    /// von Mises stress at `[top (+e3), middle, bottom]` fibres (Pa).
    pub von_mises_pa: [f64; 3],
}

/// Analysis results.
#[derive(Clone, Debug, PartialEq)]
pub struct ShellResults {
    /// Per node `[ux, uy, uz (m), rx, ry, rz (rad)]`, global.
    pub displacements: Vec<[f64; 6]>,
    /// Largest translation magnitude (m) and its node.
    pub max_displacement_m: f64,
    pub max_displacement_node: u32,
    pub elements: Vec<ElementResult>,
    /// Smallest / largest von Mises stress over all elements and fibres (Pa), with the element.
    pub von_mises_min_pa: (f64, u32),
    pub von_mises_max_pa: (f64, u32),
    /// Per support node (in input order, merged): `[Fx, Fy, Fz (N), Mx, My, Mz (N·m)]`.
    pub reactions: Vec<(u32, [f64; 6])>,
    /// Sum of reactions: forces and moments about the global origin.
    pub reaction_sum: [f64; 6],
    /// Sum of applied loads: forces and moments about the global origin.
    pub applied_load_sum: [f64; 6],
    /// ½ uᵀ K u (J).
    pub strain_energy_j: f64,
    /// Nodes referenced by no triangle (no dofs; zero displacement reported).
    pub unused_nodes: Vec<u32>,
}

/// Errors of the shell kernel.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum FeError {
    #[error("triangles is empty: give at least one triangle")]
    NoTriangles,
    #[error("nodes[{index}] has a non-finite coordinate {coord:?}: give finite coordinates in m")]
    NonFiniteNode { index: usize, coord: [f64; 3] },
    #[error("triangles[{triangle}] refers to node {node}, but only {count} nodes exist: use indices < {count}")]
    TriangleNodeOutOfRange {
        triangle: usize,
        node: u32,
        count: usize,
    },
    #[error("triangles[{triangle}] = {nodes:?} is degenerate (zero area or repeated vertex): remove it or fix its vertices")]
    DegenerateTriangle { triangle: usize, nodes: [u32; 3] },
    #[error("thickness_m = {value} is invalid: give a finite thickness > 0 m")]
    InvalidThickness { value: f64 },
    #[error("material.{parameter} = {value} is invalid: {hint}")]
    InvalidMaterial {
        parameter: &'static str,
        value: f64,
        hint: &'static str,
    },
    #[error("supports[{index}] refers to node {node}, but only {count} nodes exist")]
    SupportNodeOutOfRange {
        index: usize,
        node: u32,
        count: usize,
    },
    #[error("loads.point_loads[{index}] refers to node {node}, which {reason}: move the load to a node of the mesh")]
    PointLoadNode {
        index: usize,
        node: u32,
        reason: &'static str,
    },
    #[error("{parameter} = {value} is not finite: give finite load values")]
    NonFiniteLoad { parameter: String, value: f64 },
    #[error("options.drilling_alpha = {value} is invalid: give a finite value > 0 (default 1e-3)")]
    InvalidDrillingAlpha { value: f64 },
    #[error("the structure is a mechanism: mesh part with {vertex_count} vertices (first: {vertices:?}) can move freely by {directions}; add supports restraining these motions")]
    Mechanism {
        directions: String,
        vertex_count: usize,
        vertices: Vec<u32>,
    },
    #[error("stiffness matrix is singular or indefinite at node {node} dof {dof} (non-positive Cholesky pivot): a local mechanism (e.g. a hinge line or a part joined at a single vertex) or an extreme stiffness ratio; add supports near node {node}")]
    Singular { node: u32, dof: &'static str },
    #[error("sparse solver failed: {0}")]
    Solver(String),
    #[error("the solution is not finite (overflow): check units of E, thickness and loads")]
    NonFiniteSolution,
}

const DOF_NAMES: [&str; 6] = ["ux", "uy", "uz", "rx", "ry", "rz"];
/// Elements per rayon chunk: bounds the transient memory of element matrices.
const CHUNK: usize = 2048;
/// Fixed parallelism of the factorisation so the bits do not depend on the pool size.
const FACTOR_THREADS: usize = 2;

/// Assembled, not yet factorised system (exposed so callers and benches can time the phases).
pub struct AssembledSystem {
    n_nodes: usize,
    nodes: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
    geoms: Vec<LocalTriangle>,
    e: f64,
    nu: f64,
    t: f64,
    alpha: f64,
    /// global dof (node*6+k) -> free dof index or usize::MAX.
    dof_map: Vec<usize>,
    n_free: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
    /// full global load vector (node*6+k).
    f: Vec<f64>,
    supports: Vec<(u32, [bool; 6])>,
    unused_nodes: Vec<u32>,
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

fn check_inputs(m: &ShellModel, o: &SolverOptions) -> Result<(), FeError> {
    if m.triangles.is_empty() {
        return Err(FeError::NoTriangles);
    }
    for (i, p) in m.nodes.iter().enumerate() {
        if !p.iter().all(|c| c.is_finite()) {
            return Err(FeError::NonFiniteNode {
                index: i,
                coord: *p,
            });
        }
    }
    let n = m.nodes.len();
    for (ti, t) in m.triangles.iter().enumerate() {
        for &v in t {
            if v as usize >= n {
                return Err(FeError::TriangleNodeOutOfRange {
                    triangle: ti,
                    node: v,
                    count: n,
                });
            }
        }
    }
    if !(m.thickness_m.is_finite() && m.thickness_m > 0.0) {
        return Err(FeError::InvalidThickness {
            value: m.thickness_m,
        });
    }
    let mat = m.material;
    if !(mat.youngs_modulus_pa.is_finite() && mat.youngs_modulus_pa > 0.0) {
        return Err(FeError::InvalidMaterial {
            parameter: "youngs_modulus_pa",
            value: mat.youngs_modulus_pa,
            hint: "give a finite value > 0 Pa",
        });
    }
    if !(mat.poisson_ratio.is_finite() && mat.poisson_ratio > -1.0 && mat.poisson_ratio < 0.5) {
        return Err(FeError::InvalidMaterial {
            parameter: "poisson_ratio",
            value: mat.poisson_ratio,
            hint: "give a value in (-1, 0.5)",
        });
    }
    if !(mat.density_kg_m3.is_finite() && mat.density_kg_m3 >= 0.0) {
        return Err(FeError::InvalidMaterial {
            parameter: "density_kg_m3",
            value: mat.density_kg_m3,
            hint: "give a finite value >= 0 kg/m3",
        });
    }
    if !(o.drilling_alpha.is_finite() && o.drilling_alpha > 0.0) {
        return Err(FeError::InvalidDrillingAlpha {
            value: o.drilling_alpha,
        });
    }
    for (i, s) in m.supports.iter().enumerate() {
        if s.0 as usize >= n {
            return Err(FeError::SupportNodeOutOfRange {
                index: i,
                node: s.0,
                count: n,
            });
        }
    }
    if !m.loads.area_load_pa.is_finite() {
        return Err(FeError::NonFiniteLoad {
            parameter: "loads.area_load_pa".into(),
            value: m.loads.area_load_pa,
        });
    }
    for (i, (node, f)) in m.loads.point_loads.iter().enumerate() {
        if *node as usize >= n {
            return Err(FeError::PointLoadNode {
                index: i,
                node: *node,
                reason: "does not exist",
            });
        }
        for (k, v) in f.iter().enumerate() {
            if !v.is_finite() {
                return Err(FeError::NonFiniteLoad {
                    parameter: format!("loads.point_loads[{i}].1[{k}]"),
                    value: *v,
                });
            }
        }
    }
    Ok(())
}

/// Checks inputs, builds the dof numbering and sparsity pattern and assembles K and f.
pub fn assemble(model: &ShellModel, options: &SolverOptions) -> Result<AssembledSystem, FeError> {
    check_inputs(model, options)?;
    let n_nodes = model.nodes.len();
    let tris = model.triangles;
    // Element geometry (parallel, order-preserving collect).
    let geoms: Vec<Option<LocalTriangle>> = tris
        .par_iter()
        .map(|t| {
            local_triangle([
                model.nodes[t[0] as usize],
                model.nodes[t[1] as usize],
                model.nodes[t[2] as usize],
            ])
        })
        .collect();
    let mut geo = Vec::with_capacity(tris.len());
    for (i, g) in geoms.into_iter().enumerate() {
        match g {
            Some(g) => geo.push(g),
            None => {
                return Err(FeError::DegenerateTriangle {
                    triangle: i,
                    nodes: tris[i],
                })
            }
        }
    }
    let mut used = vec![false; n_nodes];
    for t in tris {
        for &v in t {
            used[v as usize] = true;
        }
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
    check_rigid_body_restraint(model.nodes, tris, &used, &fixed)?;

    // Dof numbering: used nodes in index order, free dofs only.
    let mut dof_map = vec![usize::MAX; n_nodes * 6];
    let mut n_free = 0usize;
    for i in 0..n_nodes {
        if used[i] {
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
    for t in tris {
        for &a in t {
            for &b in t {
                adj[a as usize].push(b);
            }
        }
    }
    adj.par_iter_mut().for_each(|v| {
        v.sort_unstable();
        v.dedup();
    });
    // CSC upper pattern: column j (node b, comp k): rows = free dofs of neighbours a <= b.
    let mut col_ptr = Vec::with_capacity(n_free + 1);
    col_ptr.push(0usize);
    let mut row_idx = Vec::new();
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
    // Element matrices in parallel chunks, scattered in element order (deterministic).
    for (ci, chunk) in geo.chunks(CHUNK).enumerate() {
        let kes: Vec<[[f64; 18]; 18]> = chunk
            .par_iter()
            .map(|g| shell_k_global(g, e, nu, t, alpha))
            .collect();
        for (li, ke) in kes.iter().enumerate() {
            let tri = tris[ci * CHUNK + li];
            let mut dofs = [usize::MAX; 18];
            for (p, &v) in tri.iter().enumerate() {
                for k in 0..6 {
                    dofs[p * 6 + k] = dof_map[v as usize * 6 + k];
                }
            }
            for (q, &cj) in dofs.iter().enumerate() {
                if cj == usize::MAX {
                    continue;
                }
                let (s, eidx) = (col_ptr[cj], col_ptr[cj + 1]);
                let rows = &row_idx[s..eidx];
                for (p, &ri) in dofs.iter().enumerate() {
                    if ri == usize::MAX || ri > cj {
                        continue;
                    }
                    // pattern built from the same adjacency: the entry exists
                    if let Ok(pos) = rows.binary_search(&ri) {
                        values[s + pos] += ke[p][q];
                    }
                }
            }
        }
    }
    // Load vector (full).
    let mut f = vec![0.0f64; n_nodes * 6];
    let q_area = model.loads.area_load_pa
        + if model.loads.self_weight {
            model.material.density_kg_m3 * GRAVITY_M_S2 * t
        } else {
            0.0
        };
    if q_area != 0.0 {
        for (tri, g) in tris.iter().zip(&geo) {
            let fz = -q_area * g.area_m2 / 3.0;
            for &v in tri {
                f[v as usize * 6 + 2] += fz;
            }
        }
    }
    for (node, p) in &model.loads.point_loads {
        for k in 0..3 {
            f[*node as usize * 6 + k] += p[k];
        }
    }
    Ok(AssembledSystem {
        n_nodes,
        nodes: model.nodes.to_vec(),
        triangles: tris.to_vec(),
        geoms: geo,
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
    })
}

/// y += A x for the symmetric matrix stored as its upper triangle.
fn sym_upper_matvec(col_ptr: &[usize], row_idx: &[usize], vals: &[f64], x: &[f64], y: &mut [f64]) {
    for j in 0..x.len() {
        let mut acc = 0.0;
        for p in col_ptr[j]..col_ptr[j + 1] {
            let i = row_idx[p];
            let a = vals[p];
            acc += a * x[i];
            if i != j {
                y[i] += a * x[j];
            }
        }
        y[j] += acc;
    }
}

/// Factorises and solves an assembled system and recovers all results.
pub fn solve_assembled(sys: &AssembledSystem) -> Result<ShellResults, FeError> {
    let n = sys.n_free;
    let mut u_free = vec![0.0f64; n];
    if n > 0 {
        let a_sym = SymbolicSparseColMatRef::new_checked(n, n, &sys.col_ptr, None, &sys.row_idx);
        let a = SparseColMatRef::new(a_sym, &sys.values);
        let symbolic: SymbolicCholesky<usize> = factorize_symbolic_cholesky(
            a_sym,
            Side::Upper,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|e| FeError::Solver(format!("{e:?}")))?;
        let par = Par::rayon(FACTOR_THREADS);
        let mut l_values = vec![0.0f64; symbolic.len_val()];
        let mut mem = MemBuffer::try_new(
            symbolic
                .factorize_numeric_llt_scratch::<f64>(par, Default::default())
                .or(symbolic.solve_in_place_scratch::<f64>(1, par)),
        )
        .map_err(|e| FeError::Solver(format!("{e:?}")))?;
        let stack = MemStack::new(&mut mem);
        let res = symbolic.factorize_numeric_llt::<f64>(
            &mut l_values,
            a,
            Side::Upper,
            LltRegularization::default(),
            par,
            stack,
            Default::default(),
        );
        match res {
            Ok(_) => {}
            Err(faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index }) => {
                let orig = symbolic
                    .perm()
                    .map(|p| p.arrays().0[index])
                    .unwrap_or(index);
                let g = sys.dof_map.iter().position(|&d| d == orig).unwrap_or(0);
                return Err(FeError::Singular {
                    node: (g / 6) as u32,
                    dof: DOF_NAMES[g % 6],
                });
            }
        }
        let llt = LltRef::<usize, f64>::new(&symbolic, &l_values);
        let mut rhs = vec![0.0f64; n];
        for g in 0..sys.n_nodes * 6 {
            let d = sys.dof_map[g];
            if d != usize::MAX {
                rhs[d] = sys.f[g];
            }
        }
        u_free.copy_from_slice(&rhs);
        llt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut u_free, n, 1),
            par,
            stack,
        );
        // Iterative refinement (at most 3 steps): r = f - K u, u += K⁻¹ r.
        let fnorm = rhs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut ku = vec![0.0f64; n];
        for _ in 0..3 {
            ku.iter_mut().for_each(|v| *v = 0.0);
            sym_upper_matvec(&sys.col_ptr, &sys.row_idx, &sys.values, &u_free, &mut ku);
            let mut r: Vec<f64> = rhs.iter().zip(&ku).map(|(f, k)| f - k).collect();
            let rnorm = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if rnorm.is_nan() || rnorm <= 1e-15 * fnorm {
                break;
            }
            llt.solve_in_place_with_conj(
                Conj::No,
                MatMut::from_column_major_slice_mut(&mut r, n, 1),
                par,
                stack,
            );
            for (u, d) in u_free.iter_mut().zip(&r) {
                *u += d;
            }
        }
        if !u_free.iter().all(|v| v.is_finite()) {
            return Err(FeError::NonFiniteSolution);
        }
        // Element-based refinement: the residual from deformation-only element forces is far
        // more accurate than K u with large rigid displacements (flexible shells), so this
        // is what makes reactions balance the loads to ~1e-12.
        let fsum: f64 = rhs.iter().map(|v| v.abs()).sum();
        for _ in 0..2 {
            let u = expand(sys, &u_free);
            let pass = element_pass(sys, &u);
            let mut r = vec![0.0f64; n];
            for g in 0..sys.n_nodes * 6 {
                let d = sys.dof_map[g];
                if d != usize::MAX {
                    r[d] = sys.f[g] - pass.0[g];
                }
            }
            let rmax = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if rmax.is_nan() || rmax <= 1e-14 * fsum {
                return postprocess(sys, &u, pass);
            }
            llt.solve_in_place_with_conj(
                Conj::No,
                MatMut::from_column_major_slice_mut(&mut r, n, 1),
                par,
                stack,
            );
            for (u, d) in u_free.iter_mut().zip(&r) {
                *u += d;
            }
        }
    }
    let u = expand(sys, &u_free);
    let pass = element_pass(sys, &u);
    postprocess(sys, &u, pass)
}

fn expand(sys: &AssembledSystem, u_free: &[f64]) -> Vec<f64> {
    let mut u = vec![0.0f64; sys.n_nodes * 6];
    for g in 0..sys.n_nodes * 6 {
        let d = sys.dof_map[g];
        if d != usize::MAX {
            u[g] = u_free[d];
        }
    }
    u
}

/// Assemble + solve.
pub fn analyze_shell(model: &ShellModel, options: &SolverOptions) -> Result<ShellResults, FeError> {
    let sys = assemble(model, options)?;
    solve_assembled(&sys)
}

/// Element displacement vector with the element's rigid-body motion removed (translation of
/// vertex 1 and the mean rotation vector). K_e annihilates rigid motion analytically, so this
/// changes nothing but the roundoff: internal forces are then computed from the (small)
/// deformation rather than from large rigid displacements, which keeps the reaction balance
/// at ~1e-12 even for very flexible shells.
fn element_deformation(nodes: &[[f64; 3]], tri: &[u32; 3], u: &[f64]) -> [f64; 18] {
    let mut ue = [0.0; 18];
    for (p, &v) in tri.iter().enumerate() {
        ue[p * 6..p * 6 + 6].copy_from_slice(&u[v as usize * 6..v as usize * 6 + 6]);
    }
    let mut w = [0.0; 3];
    for p in 0..3 {
        for k in 0..3 {
            w[k] += ue[p * 6 + 3 + k] / 3.0;
        }
    }
    let t0 = [ue[0], ue[1], ue[2]];
    let x0 = nodes[tri[0] as usize];
    for (p, &v) in tri.iter().enumerate() {
        let d = element::sub(nodes[v as usize], x0);
        let r = element::cross(w, d);
        for k in 0..3 {
            ue[p * 6 + k] -= t0[k] + r[k];
            ue[p * 6 + 3 + k] -= w[k];
        }
    }
    ue
}

fn von_mises(s: [f64; 3]) -> f64 {
    (s[0] * s[0] - s[0] * s[1] + s[1] * s[1] + 3.0 * s[2] * s[2])
        .max(0.0)
        .sqrt()
}

type ElementPass = (Vec<f64>, f64, Vec<ElementResult>);

/// Internal forces (global, full), strain energy and element results for displacements `u`.
fn element_pass(sys: &AssembledSystem, u: &[f64]) -> ElementPass {
    let (e, nu, t, alpha) = (sys.e, sys.nu, sys.t, sys.alpha);
    // Per element: internal force vector (global), energy, resultants.
    let per_elem: Vec<([f64; 18], f64, ElementResult)> = sys
        .geoms
        .par_iter()
        .zip(sys.triangles.par_iter())
        .map(|(g, tri)| {
            let ue = element_deformation(&sys.nodes, tri, u);
            let ke = shell_k_global(g, e, nu, t, alpha);
            let mut fe = [0.0; 18];
            let mut en = 0.0;
            for i in 0..18 {
                let mut s = 0.0;
                for j in 0..18 {
                    s += ke[i][j] * ue[j];
                }
                fe[i] = s;
                en += 0.5 * ue[i] * s;
            }
            let ul = to_local(&g.frame, &ue);
            let (nf, m) = element::centroid_resultants(g, &ul, e, nu, t);
            let mut vm = [0.0; 3];
            for (fi, sgn) in [1.0, 0.0, -1.0].iter().enumerate() {
                let s = [
                    nf[0] / t + sgn * 6.0 * m[0] / (t * t),
                    nf[1] / t + sgn * 6.0 * m[1] / (t * t),
                    nf[2] / t + sgn * 6.0 * m[2] / (t * t),
                ];
                vm[fi] = von_mises(s);
            }
            (
                fe,
                en,
                ElementResult {
                    frame: g.frame,
                    membrane_forces_n_per_m: nf,
                    moments_nm_per_m: m,
                    von_mises_pa: vm,
                },
            )
        })
        .collect();
    let mut fint = vec![0.0f64; sys.n_nodes * 6];
    let mut energy = 0.0;
    let mut elements = Vec::with_capacity(per_elem.len());
    for ((fe, en, er), tri) in per_elem.into_iter().zip(&sys.triangles) {
        for (p, &v) in tri.iter().enumerate() {
            for k in 0..6 {
                fint[v as usize * 6 + k] += fe[p * 6 + k];
            }
        }
        energy += en;
        elements.push(er);
    }
    (fint, energy, elements)
}

fn postprocess(
    sys: &AssembledSystem,
    u: &[f64],
    pass: ElementPass,
) -> Result<ShellResults, FeError> {
    let (fint, energy, elements) = pass;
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
    let mut displacements = Vec::with_capacity(sys.n_nodes);
    let mut umax = (0.0f64, 0u32);
    for i in 0..sys.n_nodes {
        let mut d = [0.0; 6];
        d.copy_from_slice(&u[i * 6..i * 6 + 6]);
        let m = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if m > umax.0 {
            umax = (m, i as u32);
        }
        displacements.push(d);
    }
    if !(energy.is_finite() && umax.0.is_finite()) {
        return Err(FeError::NonFiniteSolution);
    }
    Ok(ShellResults {
        displacements,
        max_displacement_m: umax.0,
        max_displacement_node: umax.1,
        elements,
        von_mises_min_pa: vmin,
        von_mises_max_pa: vmax,
        reactions,
        reaction_sum: [0.0; 6],
        applied_load_sum: [0.0; 6],
        strain_energy_j: energy,
        unused_nodes: sys.unused_nodes.clone(),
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
            let p = pos[node];
            let fv = [v[0], v[1], v[2]];
            let m = element::cross(p, fv);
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

/// Support sufficiency: each connected part must restrain its 6 rigid-body motions.
fn check_rigid_body_restraint(
    nodes: &[[f64; 3]],
    tris: &[[u32; 3]],
    used: &[bool],
    fixed: &[bool],
) -> Result<(), FeError> {
    let n = nodes.len();
    // union-find over triangles
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for t in tris {
        let a = find(&mut parent, t[0] as usize);
        for &v in &t[1..] {
            let b = find(&mut parent, v as usize);
            if a != b {
                let (lo, hi) = if a < b { (a, b) } else { (b, a) };
                parent[hi] = lo;
            }
        }
        let _ = a;
    }
    let mut comps: Vec<Vec<usize>> = Vec::new();
    let mut comp_of = vec![usize::MAX; n];
    for i in 0..n {
        if !used[i] {
            continue;
        }
        let r = find(&mut parent, i);
        if comp_of[r] == usize::MAX {
            comp_of[r] = comps.len();
            comps.push(Vec::new());
        }
        comps[comp_of[r]].push(i);
    }
    for comp in &comps {
        let mut c = [0.0; 3];
        for &i in comp {
            for k in 0..3 {
                c[k] += nodes[i][k];
            }
        }
        for v in c.iter_mut() {
            *v /= comp.len() as f64;
        }
        let mut size = 0.0f64;
        for &i in comp {
            size = size.max(element::norm(element::sub(nodes[i], c)));
        }
        let size = if size > 0.0 { size } else { 1.0 };
        // Gram matrix of constraint rows in rigid-body parameters (t, ω·size).
        let mut gm = [[0.0f64; 6]; 6];
        for &i in comp {
            let d = element::sub(nodes[i], c);
            let d = [d[0] / size, d[1] / size, d[2] / size];
            let rows: [[f64; 6]; 6] = [
                [1.0, 0.0, 0.0, 0.0, d[2], -d[1]],
                [0.0, 1.0, 0.0, -d[2], 0.0, d[0]],
                [0.0, 0.0, 1.0, d[1], -d[0], 0.0],
                [0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
                [0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
                [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            ];
            for k in 0..6 {
                if fixed[i * 6 + k] {
                    let r = rows[k];
                    for a in 0..6 {
                        for b in 0..6 {
                            gm[a][b] += r[a] * r[b];
                        }
                    }
                }
            }
        }
        let (evals, evecs) = jacobi_eigen6(gm);
        let tol = 1e-9 * evals.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let mut free_dirs = Vec::new();
        for (k, &lam) in evals.iter().enumerate() {
            if lam <= tol {
                free_dirs.push(describe_mode(&evecs[k], c));
            }
        }
        if !free_dirs.is_empty() {
            return Err(FeError::Mechanism {
                directions: free_dirs.join(" and "),
                vertex_count: comp.len(),
                vertices: comp.iter().take(20).map(|&i| i as u32).collect(),
            });
        }
    }
    Ok(())
}

fn describe_mode(v: &[f64; 6], c: [f64; 3]) -> String {
    let tn = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let rn = (v[3] * v[3] + v[4] * v[4] + v[5] * v[5]).sqrt();
    let fmt = |a: &[f64]| {
        let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        format!(
            "({:.3}, {:.3}, {:.3})",
            a[0] / n + 0.0,
            a[1] / n + 0.0,
            a[2] / n + 0.0
        )
    };
    if rn < 1e-6 * tn.max(1e-300) || rn < 1e-9 {
        format!("translation along {}", fmt(&v[0..3]))
    } else if tn < 1e-6 {
        format!(
            "rotation about axis {} through ({:.3}, {:.3}, {:.3})",
            fmt(&v[3..6]),
            c[0],
            c[1],
            c[2]
        )
    } else {
        format!(
            "rigid motion (translation {} combined with rotation about {} near ({:.3}, {:.3}, {:.3}))",
            fmt(&v[0..3]),
            fmt(&v[3..6]),
            c[0],
            c[1],
            c[2]
        )
    }
}

/// Cyclic Jacobi eigen-decomposition of a symmetric 6x6 (bounded sweeps).
/// Returns eigenvalues and eigenvectors (evecs[k] is the k-th eigenvector).
fn jacobi_eigen6(mut a: [[f64; 6]; 6]) -> ([f64; 6], [[f64; 6]; 6]) {
    let mut v = [[0.0f64; 6]; 6];
    for (i, r) in v.iter_mut().enumerate() {
        r[i] = 1.0;
    }
    for _sweep in 0..100 {
        let mut off = 0.0;
        for i in 0..6 {
            for j in i + 1..6 {
                off += a[i][j] * a[i][j];
            }
        }
        if off < 1e-30 {
            break;
        }
        for p in 0..6 {
            for q in p + 1..6 {
                if a[p][q].abs() < 1e-300 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..6 {
                    let akp = a[k][p];
                    let akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..6 {
                    let apk = a[p][k];
                    let aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let vp = row[p];
                    let vq = row[q];
                    row[p] = c * vp - s * vq;
                    row[q] = s * vp + c * vq;
                }
            }
        }
    }
    let mut evals = [0.0; 6];
    let mut evecs = [[0.0; 6]; 6];
    for k in 0..6 {
        evals[k] = a[k][k];
        for i in 0..6 {
            evecs[k][i] = v[i][k];
        }
    }
    (evals, evecs)
}
