//! Model and result types of the shell kernel, its errors, and the input checks.

use super::bearing::BearingPad;
use super::element_quad::QuadElement;
use super::recovery::ResultantSample;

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
    /// Quadrilaterals as node indices, counter-clockwise about the top side; may be warped
    /// (solved with the MITC4 shell quad, see `element_quad.rs`).
    pub quads: &'a [[u32; 4]],
    /// `(node, [ux, uy, uz, rx, ry, rz] fixed)`; repeated nodes are OR-ed.
    pub supports: &'a [(u32, [bool; 6])],
    pub thickness_m: f64,
    pub material: Material,
    pub loads: &'a Loads,
    /// Groups of nodes that move with a reference node as one rigid body (see [`RigidFooting`]).
    pub rigid_footings: &'a [RigidFooting],
    /// Elastic bearings (Winkler foundations) under supports, see [`BearingPad`]; their
    /// reactions are summed at their support vertex.
    pub bearings: &'a [BearingPad],
}

/// A rigid footing: `vertices` move with `reference` as one rigid body (translation
/// `u_ref + θ_ref × (x − x_ref)`, rotation `θ_ref`); the footing is held where `reference` is
/// supported. Its vertices must not be supported themselves nor be in another footing.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidFooting {
    pub reference: u32,
    pub vertices: Vec<u32>,
}

impl ShellModel<'_> {
    /// The vertical area load (Pa per area of shell surface, downward positive): the
    /// self-weight `ρ g t` if on, plus [`Loads::area_load_pa`].
    pub fn vertical_load_pa(&self) -> f64 {
        self.loads.area_load_pa
            + if self.loads.self_weight {
                self.material.density_kg_m3 * GRAVITY_M_S2 * self.thickness_m
            } else {
                0.0
            }
    }
}

/// Solver options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverOptions {
    /// Drilling stabilisation α of the triangles (dimensionless, multiplies G t A). Default 1e-3.
    /// The flat quads use their own ([`element_quad::DRILLING_PENALTY`](super)); the curved
    /// quads ([`QuadElement::Curved`](super::QuadElement)) this α at each corner.
    pub drilling_alpha: f64,
    /// Largest memory the assembly and factorisation may take (bytes), checked against an
    /// estimate before each allocates; `None`: no limit.
    pub memory_limit_bytes: Option<f64>,
    /// How area loads (self-weight, `area_load_pa`) are shared among a triangle's vertices.
    pub load_lumping: LoadLumping,
    /// Which shell quad solves the mesh's quads (triangles are DKT + Allman whatever this is).
    pub quad_element: QuadElement,
    /// Whether the results hold each quad's resultants at its 2 x 2 Gauss points
    /// ([`ShellResults::quad_gauss_samples`]); off by default, since with the curved quad
    /// they cost about four times the centres' (the results pass).
    pub quad_gauss_samples: bool,
}

/// Sharing of a triangle's area load among its three vertices (forces only).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadLumping {
    /// By the vertices' dual (mixed Voronoi) cells, so that the lumped load is in equilibrium
    /// with the membrane state at any vertex valence (see `assemble::dual_cell_areas`).
    DualCell,
    /// A/3 per vertex, the consistent load of linear shape functions.
    #[default]
    ThirdArea,
}
impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            drilling_alpha: 1e-3,
            memory_limit_bytes: None,
            load_lumping: LoadLumping::ThirdArea,
            quad_element: QuadElement::default(),
            quad_gauss_samples: false,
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

/// A triangle left out of the stiffness because an edge of it (or of a neighbour) is shorter
/// than [`super::SHORT_EDGE_RATIO`] of the triangle's longest: the edge's two vertices were
/// merged into one node (the mesh without the needle) and the triangle carries no stiffness.
/// Its load goes to the merged vertices; its results are from its own geometry and the merged
/// displacements.
#[derive(Clone, Debug, PartialEq)]
pub struct CollapsedTriangle {
    /// Index in the model's triangles.
    pub triangle: u32,
    /// Its input vertices.
    pub vertices: [u32; 3],
    /// The merged edge's vertices.
    pub short_edge: [u32; 2],
    /// That edge's length over the triangle's longest edge (0: collapsed by a neighbour's merge).
    pub edge_ratio: f64,
}

/// Analysis results.
#[derive(Clone, Debug, PartialEq)]
pub struct ShellResults {
    /// Per node `[ux, uy, uz (m), rx, ry, rz (rad)]`, global.
    pub displacements: Vec<[f64; 6]>,
    /// Largest translation magnitude (m) and its node.
    pub max_displacement_m: f64,
    pub max_displacement_node: u32,
    /// Per element: the triangles in input order, then the quads (results at the quad's centre).
    pub elements: Vec<ElementResult>,
    /// Per quad, in input order: its resultants at the 2 x 2 Gauss points, the samples the
    /// stress recovery can take for it; empty unless [`SolverOptions::quad_gauss_samples`]
    /// asks for them, and from an engine that gives none (CalculiX).
    pub quad_gauss_samples: Vec<[ResultantSample; 4]>,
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
    /// Needle triangles whose short edge was merged (see [`CollapsedTriangle`]).
    pub collapsed_triangles: Vec<CollapsedTriangle>,
}

/// Errors of the shell kernel.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum FeError {
    #[error("triangles and quads are empty: give at least one element")]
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
    #[error(
        "quads[{quad}] refers to node {node}, but only {count} nodes exist: use indices < {count}"
    )]
    QuadNodeOutOfRange {
        quad: usize,
        node: u32,
        count: usize,
    },
    #[error("quads[{quad}] = {nodes:?} is degenerate, not convex or a needle (a corner angle of 180° or more, a repeated vertex, or an edge shorter than 1e-4 of its longest): split it into two triangles (a needle's short edge is then merged) or fix its vertices")]
    DegenerateQuad { quad: usize, nodes: [u32; 4] },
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
    #[error("rigid_footings[{index}]: vertex {vertex} {reason}")]
    RigidFooting {
        index: usize,
        vertex: u32,
        reason: &'static str,
    },
    #[error("bearings[{index}]: {reason}")]
    Bearing { index: usize, reason: String },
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
    #[error("options.memory_limit_bytes = {value} is invalid: give a finite value > 0 bytes or no limit")]
    InvalidMemoryLimit { value: f64 },
    #[error("the {stage} needs about {needed_gb:.2} GB for {free_dofs} free degrees of freedom, above the memory limit of {limit_gb:.2} GB: coarsen the mesh or raise the memory limit")]
    MemoryLimit {
        stage: &'static str,
        needed_gb: f64,
        limit_gb: f64,
        free_dofs: usize,
    },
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

pub(super) fn check_inputs(m: &ShellModel, o: &SolverOptions) -> Result<(), FeError> {
    if m.triangles.is_empty() && m.quads.is_empty() {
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
    for (qi, q) in m.quads.iter().enumerate() {
        if let Some(&v) = q.iter().find(|&&v| v as usize >= n) {
            return Err(FeError::QuadNodeOutOfRange {
                quad: qi,
                node: v,
                count: n,
            });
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
    if let Some(v) = o.memory_limit_bytes {
        if !(v.is_finite() && v > 0.0) {
            return Err(FeError::InvalidMemoryLimit { value: v });
        }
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
    for (i, f) in m.rigid_footings.iter().enumerate() {
        if let Some(&v) = std::iter::once(&f.reference)
            .chain(&f.vertices)
            .find(|&&v| v as usize >= n)
        {
            return Err(FeError::RigidFooting {
                index: i,
                vertex: v,
                reason: "does not exist: use node indices of the mesh",
            });
        }
    }
    for (i, b) in m.bearings.iter().enumerate() {
        let err = |reason: String| Err(FeError::Bearing { index: i, reason });
        if !(b.stiffness_n_m3.is_finite() && b.stiffness_n_m3 > 0.0) {
            return err(format!(
                "stiffness {} N/m3 is invalid: give a finite value > 0",
                b.stiffness_n_m3
            ));
        }
        if let Some(&v) = std::iter::once(&b.support)
            .chain(b.area_matrix.iter().flat_map(|e| &e.0))
            .find(|&&v| v as usize >= n)
        {
            return err(format!(
                "vertex {v} does not exist: use node indices of the mesh"
            ));
        }
        if let Some(e) = b.area_matrix.iter().find(|e| !e.1.is_finite()) {
            return err(format!("area entry {:?} = {} is not finite", e.0, e.1));
        }
        if !m.rigid_footings.is_empty() {
            return err(
                "bearings and rigid footings cannot be combined: give one kind of pad".into(),
            );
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

/// Refuses a stage whose memory estimate is above the limit.
pub(super) fn check_memory(
    stage: &'static str,
    needed_bytes: f64,
    free_dofs: usize,
    limit_bytes: Option<f64>,
) -> Result<(), FeError> {
    match limit_bytes {
        Some(limit) if needed_bytes > limit => Err(FeError::MemoryLimit {
            stage,
            needed_gb: needed_bytes / 1e9,
            limit_gb: limit / 1e9,
            free_dofs,
        }),
        _ => Ok(()),
    }
}

/// Memory the operating system can give without swapping (Linux `MemAvailable`), bytes;
/// `None` where it cannot be read.
pub fn available_memory_bytes() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}
