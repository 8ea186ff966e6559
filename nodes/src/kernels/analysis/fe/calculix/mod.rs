//! The reference engine: the same shell model solved by CalculiX (`ccx`, Dhondt), so a chosen
//! design can be checked with a tool the profession uses.
//!
//! # Steps
//! * `deck.rs` writes the `.inp` from the [`ShellModel`] the heliform solver takes: each triangle
//!   becomes an `S6` (quadratic triangle; the mid-side nodes at the mid-points of the flat facet's
//!   edges, so the geometry is the same facets), and each quad an `S4` on its four corners
//!   (CalculiX's bilinear shell, expanded into `C3D8I`, with vertex normals, so a mesh of quads
//!   is compared with CalculiX's quad on the same mesh). A deck has one or the other: an S6
//!   beside an S4 would leave the S6's mid-side node on their shared edge unconnected
//!   ([`CalculixError::MixedElements`]). `S3` is not used: CalculiX expands it into a
//!   linear wedge `C3D6` that locks in bending (a clamped strip at L/t = 100 comes out 6 times too
//!   stiff), while `S6` (expanded into `C3D15`) is within 0.3 % of beam theory. Self-weight and the
//!   area load are one body force (`*DLOAD GRAV`, density 1, magnitude `q / t`), so the load per
//!   area of surface is the same as the heliform solver's; point loads are `*CLOAD`s.
//!   Supports: fixed translations are `*BOUNDARY` on global dofs 1-3. CalculiX treats a shell
//!   node with its translations only fixed as a hinge, and its rotation about the shell normal
//!   (the drilling rotation) must not be fixed; so a node with fixed rotations gets its own
//!   `*TRANSFORM` (local 1, 2 tangent to the surface, 3 along the vertex normal), and the fixed
//!   global rotation axes, projected onto the tangent plane, become fixed local rotations 4, 5;
//!   the fixed translations must be local axes of that frame (else an error names the vertex).
//!   The mean facet normal at a symmetry line leans by half an element's angle, so the global
//!   axis nearest the normal, when within 15° of it, is tried as the normal too. A fixed
//!   rotation about an axis within 15° of the normal is the drilling rotation and is dropped. A mid-side node is fixed in the directions
//!   both its edge's ends are fixed in.
//! * `run.rs` finds `ccx` (`HELIFORM_CALCULIX`, else `ccx` on `PATH`), runs it in a temporary
//!   folder with one thread and a time limit, and kills it when over.
//! * `parse.rs` reads the `.dat`: `NODE PRINT U` at the vertices (global frame: the vertices
//!   carry no transform), `NODE PRINT RF` at the supported nodes (rotated back from the local
//!   frame where a transform is set), `EL PRINT S` (stresses at the 9 integration points of each
//!   expanded `C3D15`: 3 in the plane at each of 3 Gauss levels through the thickness) and
//!   `EL PRINT ELSE` (element strain energy).
//!
//! # What the results are, against the heliform solver's
//! * Displacements: translations at the mesh vertices, exact CalculiX output. Rotations are not
//!   given by CalculiX for expanded shells: they are reported as 0 and the node leaves the
//!   `rotation_rad` field out.
//! * Stresses: per triangle, the 3 in-plane points of each level are averaged (the centroid value
//!   of a linear field), and the top and bottom fibres are extrapolated linearly from the levels
//!   at ±√0.6 · t/2; per quad, the 4 points of each of the `C3D8I`'s two levels at ±t/(2√3)
//!   (points 1-4 the bottom, 5-8 the top) likewise, in the heliform quad's frame. Von Mises is the full 3-D value of the extrapolated tensor (in a thin shell
//!   the normal and transverse shear stresses are small, so it is close to the plane-stress value
//!   the heliform solver gives). `N = σ_mid t`, `M = (σ_top − σ_mid) t² / 6` in the element frame
//!   of the heliform solver.
//! * Reactions: the forces at the supported nodes; a mid-side node's reaction is shared half and
//!   half between its edge's ends. Reaction moments are not given by CalculiX for shells and are
//!   reported as 0 (the sums' moments are those of the forces). Where supports fix rotations
//!   (CalculiX then ties the node's expanded nodes into a rigid "knot"), CalculiX's reaction
//!   forces do not balance a distributed load exactly: on the Scordelis-Lo roof (16 x 16) the
//!   vertical reactions are 3.3 % short of the weight (1.1 % with the peer deck's cylindrical
//!   frames, `benches/peers/`), while point loads on a clamped strip balance to 1e-6. The
//!   applied-load output is the model's own (each facet's load at its centroid).
//! * Strain energy: the sum of the elements' internal energy.

mod deck;
mod parse;
mod run;

use super::model::{check_inputs, ShellModel, ShellResults, SolverOptions};
use super::FeError;
use crate::kernels::monitor::Monitor;
use std::path::PathBuf;

pub use run::{find_calculix, CALCULIX_ENV};

/// Errors of the CalculiX engine.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum CalculixError {
    #[error("CalculiX not found: install it with `apt-get install calculix-ccx` or set {CALCULIX_ENV}{detail}")]
    NotFound { detail: String },
    #[error("{0}")]
    Model(#[from] FeError),
    #[error("vertex {vertex} fixes {fixed}: CalculiX holds a shell's rotations in a frame of the surface (axes 1, 2 tangent, 3 normal), and no such frame there has these translations along its axes; fix all or none of ux, uy, uz where rotations are fixed, or use engine heliform")]
    NoSurfaceFrame { vertex: u32, fixed: String },
    #[error("rigid footings are not written to CalculiX decks: hold the pads vertex by vertex (`support_pad = each_vertex`) or use engine heliform")]
    RigidFootings,
    #[error("bearings are not written to CalculiX decks: hold the pads vertex by vertex (`support_pad = each_vertex`) or use engine heliform")]
    Bearings,
    #[error("triangles and quads in one CalculiX deck would join S6 and S4 shells along edges where only the S6 has a mid-side node: give quads only (S4) or triangles only (S6), or use engine heliform")]
    MixedElements,
    #[error("CalculiX could not be run in a temporary folder: {0}")]
    Io(String),
    #[error("CalculiX ({tool}) took longer than {limit_s:.0} s and was stopped: coarsen the mesh or use engine heliform")]
    Timeout { tool: String, limit_s: f64 },
    #[error("CalculiX ({tool}) failed: {message}")]
    ToolFailed { tool: String, message: String },
    #[error("CalculiX's results could not be read: {0}")]
    Parse(String),
    #[error("cancelled")]
    Cancelled,
}

/// Time allowed to one CalculiX run, s: a fixed start plus a share per vertex, generous for the
/// one-thread sparse solve of the expanded model (the Heimberg shell, 925 vertices, takes ~1 s).
pub fn time_limit_s(vertices: usize) -> f64 {
    60.0 + 0.05 * vertices as f64
}

/// Solves `model` with CalculiX. `options.drilling_alpha` and `load_lumping` are the heliform
/// solver's and not used; the inputs are checked as the heliform solver checks them, and a
/// mechanism is reported before CalculiX is run.
pub fn analyze_shell_calculix(
    model: &ShellModel,
    options: &SolverOptions,
    tool: Option<PathBuf>,
    monitor: &dyn Monitor,
) -> Result<ShellResults, CalculixError> {
    check_inputs(model, options)?;
    if !model.rigid_footings.is_empty() {
        return Err(CalculixError::RigidFootings);
    }
    if !model.bearings.is_empty() {
        return Err(CalculixError::Bearings);
    }
    let tool = match tool {
        Some(t) => t,
        None => find_calculix()?,
    };
    let deck = deck::write_deck(model)?;
    let limit = time_limit_s(model.nodes.len());
    let dat = run::run_ccx(&tool, &deck.text, limit, monitor)?;
    parse::results(model, &deck, &dat)
}

#[cfg(test)]
mod tests;
