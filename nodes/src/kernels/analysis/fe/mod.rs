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
//! * **Quads** ([`ShellModel::quads`], `element_quad.rs`): MITC4 plate (Dvorkin & Bathe 1984,
//!   assumed transverse shear tied at the mid-sides) + Allman-type membrane quad with drilling
//!   rotations (Ibrahimbegovic, Taylor & Wilson 1990; serendipity field, penalty γ = G at the
//!   centre), flat on the quad's mean plane with rigid links to warped corners; consistent
//!   (bilinear) area loads whatever [`LoadLumping`]; results at the quad's centre, after the
//!   triangles' in [`ShellResults::elements`]. Triangles and quads mix in one mesh.
//!   [`SolverOptions::quad_element`] = [`QuadElement::Curved`] solves them instead as the curved
//!   degenerated-continuum MITC4 (`element_quad_curved.rs`: directors from the mesh's vertex
//!   normals, incompatible membrane modes, drilling penalty `drilling_alpha`); the flat one is
//!   the default (docs/structure.md, "The curved quad").
//! * **Frames**: element frame origin at vertex 1, `e1` along edge 1→2, `e3` along
//!   `(p2−p1)×(p3−p1)` (so the vertex winding decides which side is "top"), `e2 = e3×e1`.
//! * **Loads**: self-weight (`ρ g t` per area, g = 9.81 m/s², −z) and the area load (Pa per
//!   area of shell surface, positive = downward −z) are lumped as forces, A/3 per vertex or by
//!   the vertices' dual cells ([`LoadLumping`]); point loads are global force components at
//!   nodes (N).
//! * **Needles**: an edge shorter than [`SHORT_EDGE_RATIO`] of its triangle's longest is merged
//!   into a point (its vertices share one node's dofs) and the triangles on it are left out of
//!   the stiffness ([`CollapsedTriangle`], listed in [`ShellResults::collapsed_triangles`]).
//!   A quad with such an edge is refused ([`FeError::DegenerateQuad`]): given as its two
//!   triangles (as FEAnalysis does), the one on the short edge collapses and the other is the
//!   quad as a triangle.
//! * **Memory**: the system's and the factor's memory are estimated before each is allocated
//!   and checked against [`SolverOptions::memory_limit_bytes`] ([`FeError::MemoryLimit`]).
//! * **Assembly**: element matrices are computed in parallel with rayon in fixed-size chunks and
//!   scattered into a precomputed CSC pattern (upper triangle of the free dofs) in element
//!   order, so the result is bit-identical for any thread count.
//! * **Solve**: faer 0.24 sparse supernodal Cholesky (LLᵀ) with AMD fill-reducing ordering on
//!   the nodes' graph (each node's dofs together), one thread below 20,000 free dofs and a
//!   fixed 2-way parallelism above (deterministic either way), plus iterative refinement.
//! * **Singularity**: before factorising, each connected part of the mesh is checked for
//!   support sufficiency against its six rigid-body motions; an unrestrained motion is reported
//!   by direction and with the part's vertices ([`FeError::Mechanism`]). A non-positive pivot
//!   left after that is reported with the node and dof ([`FeError::Singular`]).
//! * **Results** (at element centroids, element frame): membrane forces `N = [Nx, Ny, Nxy]`
//!   (N/m), moments `M = [Mx, My, Mxy]` (N·m/m, `M = D κ`, κx = −w,xx), fibre stresses
//!   `σ = N/t ± 6M/t²` (top = +e3 side) and their plane-stress von Mises value
//!   `sqrt(σx² − σxσy + σy² + 3τxy²)`. Reactions are `K u − f` on restrained dofs, assembled
//!   element by element. `recovery.rs`: resultants at the vertices by superconvergent patch
//!   recovery (Zienkiewicz & Zhu 1992) of the element centre values.
//! * Nodes referenced by no triangle carry no dofs: they are listed in
//!   [`ShellResults::unused_nodes`] with zero displacement.
//!
//! * **Bearings** ([`ShellModel::bearings`], `bearing.rs`): Winkler foundations under the
//!   supports, `k_s ∫ Nᵀ N dA` over the shell inside each support's ball, added to the
//!   stiffness of the translations they act in; their reactions summed at the support vertex.
//!
//! Files: `model.rs` (types, checks), `assemble.rs`, `bearing.rs`, `solve.rs`, `post.rs` (results),
//! `restraint.rs` (support sufficiency), `element.rs` (DKT + Allman), `element_quad.rs` (MITC4),
//! `element_quad_curved.rs` (curved MITC4),
//! `models.rs` (benchmarks);
//! `calculix/` solves the same model with CalculiX, the reference engine.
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

mod assemble;
pub mod bearing;
pub mod calculix;
mod element;
mod element_quad;
mod element_quad_curved;
pub mod mesh_analysis;
mod model;
pub mod models;
pub mod pad_outline;
pub mod pads;
mod post;
pub mod recovery;
mod restraint;
mod solve;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_quad;

pub use assemble::{assemble, AssembledSystem, SHORT_EDGE_RATIO};
pub use bearing::{bearing_pads, BearingError, BearingPad};
pub use element_quad::{quad_is_analysable, QuadElement};
pub use model::{
    available_memory_bytes, CollapsedTriangle, ElementResult, FeError, LoadLumping, Loads,
    Material, RigidFooting, ShellModel, ShellResults, SolverOptions, GRAVITY_M_S2,
};
pub use post::face_von_mises;
pub use recovery::{recover_vertex_resultants, RecoveryMethod, ResultantSample, VertexResultant};
pub use solve::solve_assembled;

/// Assemble + solve.
pub fn analyze_shell(model: &ShellModel, options: &SolverOptions) -> Result<ShellResults, FeError> {
    let sys = assemble(model, options)?;
    solve_assembled(&sys)
}
