//! Form finding of shells (Kangaroo-style particles + goal objects).
//!
//! Mesh vertices are particles joined by springs, loaded by gravity and other loads, held at
//! supports, plus the paper's photophilic/photophobic "sun behaviours". Input is plain data:
//! [`Network`] (positions in m with x east, y north, z up; edges; a fixed mask; behaviours).
//!
//! # Behaviours
//! Every force is a [`Behaviour`] goal object ([`Springs`], [`NodalLoad`] built by [`Gravity::nodal_load`] or
//! [`AreaLoad::nodal_load`], [`PointLoads`], [`Anchor`], [`SunAttraction`]). The solvers only call
//! `accumulate`; a new behaviour is a new type. Forces are kN, lengths m, stiffness kN/m.
//! The loads that make the form (`BehaviourKind::Load`) and the steering behaviours
//! (`BehaviourKind::Steering`, the sun) are multiplied by [`LoadFactors`] (1, or the values
//! found for `target_rise_m`, see [`RiseScaling`]); springs are not.
//!
//! Tributary areas ([`tributary_areas`]) are 1/n of the area of each incident n-gon (1/3 of
//! each incident triangle) of the INITIAL mesh; gravity does not follow the deformed area.
//!
//! # Solvers
//! * [`force_density`] — Schek (1974), "The force density method for form finding and
//!   computation of general networks", CMAME 3. Springs with rest length 0 give force
//!   densities `q = k`; `(C_N^T Q C_N) x_N = p_N - C_N^T Q C_F x_F` is solved with one sparse
//!   Cholesky factorisation (faer, AMD ordering, sequential so results are bit-reproducible)
//!   reused for the x, y, z right-hand sides. Position-dependent behaviours make the method a
//!   fixed-point iteration: loads are re-evaluated at the current shape; for springs with rest
//!   length `L0` the force density is updated by the length-matching rule
//!   `q <- k q L / (k L0 + q L)` whose fixed point is exactly `q L = k (L - L0)` (for `k -> inf`
//!   it is Schek's `q <- q L / L0`; the plain update `q = k (1 - L0/L)` diverges for stiff
//!   springs). Only the numeric factorisation is redone when q changes. Position-dependent
//!   loads use a proximal step `(A + D) x_new = p(x) + D x` with `D` the behaviours' diagonal
//!   stiffness estimates (same fixed point; the plain iteration oscillates around attractor
//!   points). The fixed-point residual is checked like DR's. The linear case is solved as
//!   corrections from the initial shape, `A dx = r(x)` (the exact solve, then up to four
//!   residual corrections against round-off) and is converged only if its residual passes the
//!   same test. A fixed-point iteration that stalls (best residual not down 10 % in 30 solves),
//!   runs 500 solves, loses positive definiteness or diverges is handed to dynamic relaxation
//!   from the initial shape, with a note in [`RelaxResult::notes`].
//! * [`dynamic_relaxation`] — explicit leapfrog with kinetic damping (Barnes 1999, "Form
//!   finding and analysis of tension structures by dynamic relaxation", IJSS 14; Day 1965).
//!   dt = 1 and fictitious masses `m_i = 1.05 x (dt^2/2) x S_i` with `S_i` the sum of connected
//!   spring stiffnesses plus behaviour stiffness estimates. By Gershgorin, `dt^2 lambda_max(M^-1 K)
//!   <= 2 S_i/m_i < 4`, so the scheme is stable for ANY stiffness ratio (it only gets slow).
//!   When the kinetic energy drops, the peak is taken half a step back (Barnes' correction
//!   `x* = x - 1.5 dt v + dt^2 R / (2m)`), velocities are zeroed and masses recomputed.
//!   Converged when the max free-vertex residual <= `tolerance x load scale`, evaluated at the
//!   returned positions (the step taken after that evaluation is undone), so the returned shape
//!   itself is in equilibrium to the tolerance whatever the velocities were; the history keeps
//!   the kinetic energy for inspection but it is not a separate criterion.
//! * [`newton_relaxation`] — Newton's method on the same equilibrium equations: the tangent
//!   stiffness `K = -dR/dx` of the free vertices (springs `k n n^T + T/L (I - n n^T)`, the
//!   geometric part of a slack spring left out; the other behaviours' per-vertex blocks from
//!   [`Behaviour::add_tangent`]) is factorised by sparse Cholesky (faer, AMD, sequential), the
//!   step `K dx = R` is halved until the squared residual decreases (with the exact tangent
//!   the step descends it), and the solve is converged by the same test as DR's at the
//!   returned positions. Where kinetic damping needs hundreds of steps Newton needs a handful
//!   (quadratic convergence). The last factorisation is reused for chord steps (also into the
//!   next solve of a rise search) while they cut the residual norm by 30 %, but not after a
//!   step the line search shortened. The free vertices are numbered in the approximate
//!   minimum degree order of their graph, so the tangent is assembled in its elimination
//!   order and no factorisation permutes it. A tangent that
//!   is not positive definite, a failed line search, more than 100 steps or a
//!   position-dependent behaviour without a tangent hand the solve to dynamic relaxation from
//!   the last shape, with a note.
//!
//! Load scale = max |applied nodal load| (loads at the initial shape, times the load factor);
//! if all loads are zero, the largest spring force |T| of the initial shape (noted in the
//! result); if that is zero too, the input is already in equilibrium. Both solvers return an
//! initial shape already within tolerance unchanged.
//!
//! Before iterating, a worst case of free vertices x `max_iterations` above
//! `max_vertex_iterations` is refused ([`RelaxError::WorkLimit`]); while iterating the solvers
//! poll [`RelaxOptions::cancel`]. A [`ShapeGuard`] fails a converged shape whose faces collapsed
//! or whose vertices left the footprint ([`RelaxError::DegenerateShape`]).
//!
//! Both solvers first check that every free vertex has a path (through edges) to a fixed
//! vertex; otherwise [`RelaxError::Mechanism`] lists them. Supports never move. Every iteration
//! checks finiteness and loops are bounded by `max_iterations`; non-convergence is reported as
//! `converged = false` with the residual ([`RelaxResult::into_converged`] turns it into
//! [`RelaxError::NotConverged`]).
//!
//! # Inversion and rise
//! `invert` mirrors the hanging form `z -> 2 z_s - z` about the support plane `z = z_s`
//! (Isler's hanging-fabric inversion), computed once from the held vertices; behaviours placed
//! for the standing shell act mirrored on the hanging form ([`Behaviour::mirrored`]); supports
//! must be coplanar and horizontal (else
//! [`RelaxError::InvertNonPlanarSupports`]: use upward loads instead). Edge forces change sign
//! (tension in the hanging form = compression in the shell). `rise_m = max_i |z_i - z_s|` with
//! `z_s` the mean support height. `target_rise_m` scales the loads as [`RiseScaling`] says
//! (all of them; only the form loads, the sun keeping its magnitude; or the pure form's factor,
//! the sun then changing the rise): for the linear FD case the rise is exactly proportional to
//! the load factor (one extra solve), otherwise a secant iteration on the load factor (<= 30
//! solves), each solve starting from the last one's shape, or from the third on from the shape
//! extrapolated from the last two along the load factor ([`RelaxOptions::warm_start`]). With
//! Newton's method the factorisation at hand also gives the rate of the solved shape in the
//! load factor, `K dx/ds = dR/ds`: the first step is then Newton's step on the rise, and every
//! solve starts from the shape predicted to first order. A
//! solve that does not converge ends the search and is returned as such, and a search that
//! stalls is [`RelaxError::RiseUnreachable`] with the rise it reached.

mod behaviours;
mod dr;
mod edge_lift;
mod fd;
mod guard;
mod newton;
mod sun;
#[cfg(test)]
mod tests;

pub use behaviours::{
    Anchor, AreaLoad, Behaviour, BehaviourKind, Gravity, NodalLoad, PointLoads, Springs, G_M_PER_S2,
};
pub use dr::dynamic_relaxation;
pub use edge_lift::EdgeLift;
pub use fd::force_density;
pub use newton::newton_relaxation;
pub use sun::{Exposure, SunAttraction, SunRays, SunResponse};

/// Errors of the relax kernel.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum RelaxError {
    /// An array has the wrong length.
    #[error("{what}: expected length {expected}, got {got}; give one entry per item")]
    LengthMismatch {
        /// which array
        what: String,
        /// expected length
        expected: usize,
        /// actual length
        got: usize,
    },
    /// A vertex index is out of range.
    #[error("{what}[{index}] refers to vertex {vertex}, but there are only {n_vertices} vertices; fix the index")]
    VertexIndexOutOfRange {
        /// which list
        what: String,
        /// position in the list
        index: usize,
        /// offending vertex index
        vertex: usize,
        /// vertex count
        n_vertices: usize,
    },
    /// NaN or infinite input.
    #[error("{what}[{index}] is NaN or infinite; give finite values")]
    NonFiniteInput {
        /// which input
        what: String,
        /// index
        index: usize,
    },
    /// A parameter is out of its valid range.
    #[error("parameter {name} = {value} is invalid: {reason}")]
    InvalidParameter {
        /// parameter name
        name: String,
        /// value given
        value: f64,
        /// valid range
        reason: String,
    },
    /// A face has fewer than 3 vertices or repeats nothing usable.
    #[error("face {face} has {n} vertices; faces need at least 3")]
    DegenerateFace {
        /// face index
        face: usize,
        /// its vertex count
        n: usize,
    },
    /// Free vertices without a path to a support.
    #[error("{count} free vertices have no path through edges to a fixed vertex (mechanism), first: {first:?}; fix them or connect them")]
    Mechanism {
        /// number of unsupported vertices
        count: usize,
        /// the first few indices
        first: Vec<usize>,
    },
    /// The force-density method needs at least one `Springs` behaviour.
    #[error(
        "no Springs behaviour: the force-density method needs edge force densities (add Springs)"
    )]
    NoSprings,
    /// `C_N^T Q C_N` is not positive definite (e.g. zero or slack force densities).
    #[error("force-density matrix is not positive definite at iteration {iteration} (zero/negative force densities, e.g. slack springs with rest length); use positive stiffness or dynamic_relaxation")]
    NotPositiveDefinite {
        /// iteration at which the factorisation failed
        iteration: usize,
    },
    /// Sparse linear algebra failure (memory).
    #[error("sparse factorisation failed: {0}")]
    Factorization(String),
    /// NaN/inf appeared during the iteration.
    #[error("non-finite positions or forces at iteration {iteration}; reduce loads/weights or stiffness contrast")]
    NonFinite {
        /// iteration
        iteration: usize,
    },
    /// Not converged within `max_iterations`.
    #[error("not converged after {iterations} iterations, max residual {residual} kN; raise max_iterations or tolerance")]
    NotConverged {
        /// iterations used
        iterations: usize,
        /// max free-vertex residual, kN
        residual: f64,
    },
    /// `invert` with supports not on one horizontal plane.
    #[error("invert needs supports on one horizontal plane, but they deviate by {max_deviation_m} m from z = {plane_z_m} m; use upward loads instead of invert")]
    InvertNonPlanarSupports {
        /// max deviation, m
        max_deviation_m: f64,
        /// mean support height, m
        plane_z_m: f64,
    },
    /// The caller asked to stop.
    #[error("cancelled at iteration {iteration}")]
    Cancelled {
        /// iteration reached
        iteration: usize,
    },
    /// The worst-case work of the solve exceeds the limit.
    #[error("{vertices} free vertices x max_iterations {iterations} = {work:.2e} vertex-iterations, more than the limit {limit:.2e} (about {seconds:.0} s or more if it does not converge early); lower max_iterations, coarsen the mesh, use force_density for a linear network, or raise max_vertex_iterations")]
    WorkLimit {
        /// free vertices
        vertices: usize,
        /// iteration bound
        iterations: usize,
        /// their product
        work: f64,
        /// the limit
        limit: f64,
        /// time estimate at the measured speed, s
        seconds: f64,
    },
    /// The solved shape collapsed or left its footprint.
    #[error("the shape degenerated: {what}; acting: {behaviours}. Lower the weight or strength of the shape-dependent behaviours (or loosen min_face_area_fraction / max_outside_footprint_m)")]
    DegenerateShape {
        /// what was found
        what: String,
        /// the behaviours acting, with their weights
        behaviours: String,
    },
    /// A start shape that does not fit the network.
    #[error("the start shape {reason}; start from a shape of this mesh (the same vertices and faces, the supports where they are), such as the pure form's Relax of the same mesh and supports")]
    StartMismatch {
        /// what does not fit
        reason: String,
    },
    /// `target_rise_m` cannot be reached.
    #[error("target_rise_m = {target_m} cannot be reached: {reason}")]
    RiseUnreachable {
        /// requested rise
        target_m: f64,
        /// why
        reason: String,
    },
}

/// Plain-data input network.
#[derive(Clone, Copy)]
pub struct Network<'a> {
    /// Initial positions (m): x east, y north, z up. Fixed vertices stay here.
    pub positions: &'a [[f64; 3]],
    /// Edges (vertex index pairs): topology used for the support-path check.
    pub edges: &'a [[u32; 2]],
    /// Fixed (support) mask, one per vertex. [`Anchor`] behaviours add to it.
    pub fixed: &'a [bool],
    /// Goal objects.
    pub behaviours: &'a [&'a dyn Behaviour],
}

/// A cancellation query the solvers poll while iterating (true = stop). The kernel stays free
/// of the engine: the caller passes whatever flag it has.
#[derive(Clone, Copy, Default)]
pub struct Cancel<'a>(pub Option<&'a dyn Fn() -> bool>);

impl Cancel<'_> {
    /// Whether the caller asked to stop.
    pub fn requested(&self) -> bool {
        self.0.is_some_and(|f| f())
    }
}

/// A watcher of the shape while the solvers iterate (the editor draws it): `due` is asked every
/// iteration and, when it says yes, `shape` gets the positions as the output will have them
/// (mirrored with `invert`). The kernel keeps no clock: the caller decides how often, and the
/// numbers do not depend on it.
#[derive(Clone, Copy, Default)]
pub struct Observe<'a>(pub Option<(Due<'a>, ShowShape<'a>)>);

/// Whether the watcher wants a shape now.
pub type Due<'a> = &'a dyn Fn() -> bool;
/// Takes a shape to show.
pub type ShowShape<'a> = &'a dyn Fn(&[[f64; 3]]);

impl Observe<'_> {
    /// Shows the solver's positions `x` to the watcher, if it wants them now.
    pub(crate) fn offer(&self, prep: &Prepared, invert: bool, x: &[[f64; 3]]) {
        let Some((due, shape)) = self.0 else {
            return;
        };
        if !due() {
            return;
        }
        if invert {
            let mut standing = x.to_vec();
            prep.mirror(&mut standing);
            shape(&standing);
        } else {
            shape(x);
        }
    }
}

impl std::fmt::Debug for Observe<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() {
            "Observe(set)"
        } else {
            "Observe(none)"
        })
    }
}

impl std::fmt::Debug for Cancel<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() {
            "Cancel(set)"
        } else {
            "Cancel(none)"
        })
    }
}

/// The degenerate-shape guard: limits the solved shape must respect, checked before inversion
/// (mirroring changes neither areas nor plan positions).
#[derive(Clone, Copy, Debug)]
pub struct ShapeGuard<'a> {
    /// Faces of the initial mesh (vertex indices, at least 3 each).
    pub faces: &'a [Vec<u32>],
    /// A face whose area falls below this fraction of its initial area has collapsed (0 = off).
    pub min_face_area_fraction: f64,
    /// Largest plan distance (m) a vertex may end up outside the initial mesh's plan outline
    /// (`f64::INFINITY` = off).
    pub max_outside_footprint_m: f64,
}

/// What `target_rise_m` scales.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RiseScaling {
    /// Every load, the sun behaviours included: the rise is the target, and the sun's share of
    /// the loads is scaled with the self-weight.
    #[default]
    AllLoads,
    /// Only the loads that make the form (self-weight, area and point loads); the sun behaviours
    /// keep their own magnitude, so they are not scaled away. The rise is the target.
    FormLoads,
    /// The load factor that gives the pure form (no sun behaviours) the target rise, kept when
    /// the sun behaviours are added at their own magnitude: the rise is then whatever they make
    /// it, so an alternative can be compared with the pure form at its own rise.
    BaseForm,
}

/// The factors the loads of one solve are multiplied by.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadFactors {
    /// On [`BehaviourKind::Load`]: self-weight, area and point loads.
    pub form: f64,
    /// On [`BehaviourKind::Steering`]: the sun behaviours.
    pub steering: f64,
}

impl LoadFactors {
    /// The same factor on every load.
    pub fn uniform(factor: f64) -> Self {
        Self {
            form: factor,
            steering: factor,
        }
    }

    /// The factor on a behaviour of this kind (springs and constraints are never scaled).
    pub fn of(&self, kind: BehaviourKind) -> f64 {
        match kind {
            BehaviourKind::Internal => 1.0,
            BehaviourKind::Load => self.form,
            BehaviourKind::Steering => self.steering,
        }
    }
}

/// Default work limit, vertex-iterations (about 15 to 50 s of dynamic relaxation at the
/// measured 7 to 25 ns per vertex-iteration).
pub const DEFAULT_MAX_VERTEX_ITERATIONS: f64 = 2e9;

/// Solver options (shared by both solvers).
#[derive(Clone, Debug)]
pub struct RelaxOptions<'a> {
    /// Relative residual tolerance (max free-vertex residual / load scale).
    pub tolerance: f64,
    /// Iteration bound (DR steps, or FD fixed-point solves).
    pub max_iterations: usize,
    /// Mirror the hanging form about the support plane.
    pub invert: bool,
    /// Scale the loads so that `rise_m` equals this (m).
    pub target_rise_m: Option<f64>,
    /// Which loads `target_rise_m` scales.
    pub rise_scaling: RiseScaling,
    /// Start each solve of the rise search from the previous solve's shape, from the third on
    /// from the shape extrapolated linearly in the load factor from the last two (false: from
    /// the initial mesh every time; the same equilibrium to the tolerance, more iterations).
    pub warm_start: bool,
    /// Record per-iteration (residual, kinetic energy).
    pub record_history: bool,
    /// Refuse an iterative solve whose worst case, free vertices x `max_iterations`, exceeds
    /// this (checked before any iteration).
    pub max_vertex_iterations: f64,
    /// Polled between iterations; a request ends the solve with [`RelaxError::Cancelled`].
    pub cancel: Cancel<'a>,
    /// Intermediate shapes for a live view.
    pub observe: Observe<'a>,
    /// Degenerate-shape limits checked on the solved shape (`None` = no check).
    pub shape_guard: Option<ShapeGuard<'a>>,
    /// An earlier equilibrium to start from instead of the initial mesh (`None`: a cold start).
    pub start: Option<StartFrom<'a>>,
}

/// A shape near the equilibrium to start the solve (and the rise search) from: an earlier
/// equilibrium of this network after a small change of a weight or a load, or that of a
/// network like it (the pure form, of which a sun-steered form is a perturbation). The result
/// is the same equilibrium to the tolerance as from a cold start, found in fewer iterations.
#[derive(Clone, Copy, Debug)]
pub struct StartFrom<'a> {
    /// The shape as a solve returned it (mirrored when `invert`), one position per vertex.
    pub positions: &'a [[f64; 3]],
    /// The load factor it was found at ([`RelaxResult::load_factor`]); `None` when it is not
    /// known (another network's shape): the rise search then starts at the factor that
    /// balances the shape best ([`balancing_factor`]).
    pub load_factor: Option<f64>,
}

impl Default for RelaxOptions<'_> {
    fn default() -> Self {
        Self {
            tolerance: 1e-6,
            max_iterations: 100_000,
            invert: false,
            target_rise_m: None,
            rise_scaling: RiseScaling::AllLoads,
            warm_start: true,
            record_history: true,
            max_vertex_iterations: DEFAULT_MAX_VERTEX_ITERATIONS,
            cancel: Cancel::default(),
            observe: Observe::default(),
            shape_guard: None,
            start: None,
        }
    }
}

/// One iteration record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HistoryEntry {
    /// Max free-vertex residual force (kN).
    pub residual_kn: f64,
    /// Kinetic energy (fictitious units; 0 for FD).
    pub kinetic_energy: f64,
}

/// Result of a form-finding run.
#[derive(Clone, Debug)]
pub struct RelaxResult {
    /// Final positions (m).
    pub positions: Vec<[f64; 3]>,
    /// Whether the tolerance was met (always true for the linear FD case, an exact solve).
    pub converged: bool,
    /// Iterations (DR steps or FD solves) of the last run.
    pub iterations: usize,
    /// Max free-vertex residual (kN) at `positions` (before inversion).
    pub residual_kn: f64,
    /// Load scale used for the relative tolerance (kN).
    pub load_scale_kn: f64,
    /// Per-iteration history of the last run.
    pub history: Vec<HistoryEntry>,
    /// Axial force per input `Springs` element (kN, tension positive; sign flipped by
    /// `invert`), summed over all Springs behaviours that have the same edge count as
    /// `Network::edges`, in that edge order.
    pub edge_forces_kn: Vec<f64>,
    /// max_i |z_i - z_s|, z_s = mean support height (m).
    pub rise_m: f64,
    /// Load factor applied to the form loads (1 unless `target_rise_m`).
    pub load_factor: f64,
    /// Load factor applied to the steering (sun) behaviours.
    pub steering_factor: f64,
    /// What the caller should know about how the result was reached (a fallback to dynamic
    /// relaxation, the scale the residual is measured against when there are no loads, ...).
    pub notes: Vec<String>,
}

/// How one solve ended (for [`RelaxResult::of_solve`]).
pub(crate) struct SolveEnd {
    pub converged: bool,
    pub iterations: usize,
    pub residual_kn: f64,
    pub load_scale_kn: f64,
}

impl RelaxResult {
    /// The result of one solve at the load factors `lf` ending at `positions`, with the edge
    /// forces there (the rise is set by the driver).
    pub(crate) fn of_solve(
        prep: &Prepared,
        positions: Vec<[f64; 3]>,
        lf: LoadFactors,
        end: SolveEnd,
        history: Vec<HistoryEntry>,
        notes: Vec<String>,
    ) -> Self {
        let edge_forces_kn = prep.edge_forces(&positions);
        Self {
            positions,
            converged: end.converged,
            iterations: end.iterations,
            residual_kn: end.residual_kn,
            load_scale_kn: end.load_scale_kn,
            history,
            edge_forces_kn,
            rise_m: 0.0,
            load_factor: lf.form,
            steering_factor: lf.steering,
            notes,
        }
    }

    /// `Ok(self)` if converged, else [`RelaxError::NotConverged`].
    pub fn into_converged(self) -> Result<Self, RelaxError> {
        if self.converged {
            Ok(self)
        } else {
            Err(RelaxError::NotConverged {
                iterations: self.iterations,
                residual: self.residual_kn,
            })
        }
    }
}

/// Tributary area (m^2) per vertex: 1/n of the area of every incident n-gon (1/3 of incident
/// triangles), from `positions` (the initial mesh). Polygon area = |vector area|, exact for
/// planar polygons.
/// The classic force-density benchmark net: `m` x `m` unit cells in the plane z = 0 (vertex
/// (i, j) at x = j, y = i), its boundary vertices fixed. Returns positions, edges, fixed flags.
pub fn square_net(m: usize) -> (Vec<[f64; 3]>, Vec<[u32; 2]>, Vec<bool>) {
    let n = m + 1;
    let id = |i: usize, j: usize| (i * n + j) as u32;
    let (mut pos, mut fixed, mut edges) = (vec![], vec![], vec![]);
    for i in 0..n {
        for j in 0..n {
            pos.push([j as f64, i as f64, 0.0]);
            fixed.push(i == 0 || j == 0 || i == m || j == m);
            if j + 1 < n {
                edges.push([id(i, j), id(i, j + 1)]);
            }
            if i + 1 < n {
                edges.push([id(i, j), id(i + 1, j)]);
            }
        }
    }
    (pos, edges, fixed)
}

pub fn tributary_areas(positions: &[[f64; 3]], faces: &[Vec<u32>]) -> Result<Vec<f64>, RelaxError> {
    let n = positions.len();
    let mut a = vec![0.0; n];
    for (f, face) in faces.iter().enumerate() {
        if face.len() < 3 {
            return Err(RelaxError::DegenerateFace {
                face: f,
                n: face.len(),
            });
        }
        for (k, &v) in face.iter().enumerate() {
            if v as usize >= n {
                return Err(RelaxError::VertexIndexOutOfRange {
                    what: format!("faces[{f}]"),
                    index: k,
                    vertex: v as usize,
                    n_vertices: n,
                });
            }
        }
        let area = guard::face_area(positions, face);
        let share = area / face.len() as f64;
        for &v in face {
            a[v as usize] += share;
        }
    }
    Ok(a)
}

/// Validated problem shared by the solvers.
pub(crate) struct Prepared<'a> {
    pub net: Network<'a>,
    pub fixed: Vec<bool>,
    pub any_position_dependent: bool,
    /// Mean height of the supports (m): the plane the inverted form is mirrored about.
    pub support_z_m: f64,
    /// Per input behaviour, the copy acting on the hanging form when `invert` (see
    /// [`Behaviour::mirrored`]); `None` = the behaviour itself.
    mirrored: Vec<Option<Box<dyn Behaviour>>>,
}

impl<'a> Prepared<'a> {
    /// Mirrors the free vertices of the computed (hanging) form about the support plane into
    /// the standing shell: `z -> 2 z_s - z`.
    pub(crate) fn mirror(&self, positions: &mut [[f64; 3]]) {
        let z_s = self.support_z_m;
        for (p, &f) in positions.iter_mut().zip(&self.fixed) {
            if !f {
                p[2] = 2.0 * z_s - p[2];
            }
        }
    }

    pub fn new(net: Network<'a>, opts: &RelaxOptions) -> Result<Self, RelaxError> {
        let n = net.positions.len();
        if !(opts.tolerance.is_finite() && opts.tolerance > 0.0) {
            return Err(RelaxError::InvalidParameter {
                name: "tolerance".into(),
                value: opts.tolerance,
                reason: "must be finite and > 0".into(),
            });
        }
        if opts.max_iterations == 0 {
            return Err(RelaxError::InvalidParameter {
                name: "max_iterations".into(),
                value: 0.0,
                reason: "must be >= 1".into(),
            });
        }
        if net.fixed.len() != n {
            return Err(RelaxError::LengthMismatch {
                what: "fixed (one per vertex)".into(),
                expected: n,
                got: net.fixed.len(),
            });
        }
        for (i, p) in net.positions.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(RelaxError::NonFiniteInput {
                    what: "positions".into(),
                    index: i,
                });
            }
        }
        for (e, &[a, b]) in net.edges.iter().enumerate() {
            for v in [a, b] {
                if v as usize >= n {
                    return Err(RelaxError::VertexIndexOutOfRange {
                        what: "edges".into(),
                        index: e,
                        vertex: v as usize,
                        n_vertices: n,
                    });
                }
            }
        }
        let mut fixed = net.fixed.to_vec();
        let mut any_pd = false;
        for b in net.behaviours {
            b.validate(n)?;
            for &v in b.anchored_vertices() {
                fixed[v as usize] = true;
            }
            any_pd |= b.is_position_dependent();
        }
        // Support-path check (BFS from all fixed vertices over the edges).
        let mut deg = vec![0u32; n + 1];
        for &[a, b] in net.edges {
            deg[a as usize + 1] += 1;
            deg[b as usize + 1] += 1;
        }
        for i in 0..n {
            deg[i + 1] += deg[i];
        }
        let mut adj = vec![0u32; deg[n] as usize];
        let mut fill = deg.clone();
        for &[a, b] in net.edges {
            adj[fill[a as usize] as usize] = b;
            fill[a as usize] += 1;
            adj[fill[b as usize] as usize] = a;
            fill[b as usize] += 1;
        }
        let mut seen = fixed.clone();
        let mut stack: Vec<u32> = (0..n as u32).filter(|&i| fixed[i as usize]).collect();
        while let Some(v) = stack.pop() {
            for &w in &adj[deg[v as usize] as usize..deg[v as usize + 1] as usize] {
                if !seen[w as usize] {
                    seen[w as usize] = true;
                    stack.push(w);
                }
            }
        }
        let bad: Vec<usize> = (0..n).filter(|&i| !seen[i]).collect();
        if !bad.is_empty() {
            return Err(RelaxError::Mechanism {
                count: bad.len(),
                first: bad.into_iter().take(10).collect(),
            });
        }
        // The support plane, once: inversion mirrors about it, the rise is measured from it.
        let supports: Vec<f64> = (0..n)
            .filter(|&i| fixed[i])
            .map(|i| net.positions[i][2])
            .collect();
        let support_z_m = if supports.is_empty() {
            0.0
        } else {
            supports.iter().sum::<f64>() / supports.len() as f64
        };
        let mirrored = if opts.invert {
            let dev = supports
                .iter()
                .map(|z| (z - support_z_m).abs())
                .fold(0.0, f64::max);
            let scale = net
                .positions
                .iter()
                .flat_map(|p| p.iter())
                .fold(1.0f64, |m, c| m.max(c.abs()));
            if dev > 1e-9 * scale {
                return Err(RelaxError::InvertNonPlanarSupports {
                    max_deviation_m: dev,
                    plane_z_m: support_z_m,
                });
            }
            net.behaviours
                .iter()
                .map(|b| b.mirrored(support_z_m))
                .collect()
        } else {
            net.behaviours.iter().map(|_| None).collect()
        };
        Ok(Self {
            net,
            fixed,
            any_position_dependent: any_pd,
            support_z_m,
            mirrored,
        })
    }

    /// The free vertices numbered in order: per vertex its free index (`usize::MAX` when
    /// fixed), and per free index its vertex.
    pub fn free_numbering(&self) -> (Vec<usize>, Vec<usize>) {
        let mut index = vec![usize::MAX; self.fixed.len()];
        let mut free = Vec::new();
        for (i, fi) in index.iter_mut().enumerate() {
            if !self.fixed[i] {
                *fi = free.len();
                free.push(i);
            }
        }
        (index, free)
    }

    /// The behaviours as they act on the computed (hanging, when inverted) form.
    pub fn behaviours(&self) -> impl Iterator<Item = &dyn Behaviour> + '_ {
        self.net
            .behaviours
            .iter()
            .zip(&self.mirrored)
            .map(|(b, m)| m.as_deref().unwrap_or(*b))
    }

    /// Refuse an iterative solve whose worst case (free vertices x `max_iterations`) exceeds
    /// `max_vertex_iterations`, before any work is done.
    pub fn check_work(&self, opts: &RelaxOptions) -> Result<(), RelaxError> {
        let vertices = self.fixed.iter().filter(|f| !**f).count();
        let work = vertices as f64 * opts.max_iterations as f64;
        if work > opts.max_vertex_iterations {
            return Err(RelaxError::WorkLimit {
                vertices,
                iterations: opts.max_iterations,
                work,
                limit: opts.max_vertex_iterations,
                // 7.5 ns per vertex-iteration in cache (the 101 x 101 benchmark), the low end
                seconds: work * 7.5e-9,
            });
        }
        Ok(())
    }

    /// The load behaviours (form loads and steering) that `keep` accepts, grouped by the
    /// factor they are multiplied by: one group when the factors are equal, none for a factor
    /// of 0 (a behaviour switched off contributes nothing, not even its stiffness).
    pub fn load_groups(
        &self,
        lf: LoadFactors,
        keep: impl Fn(&dyn Behaviour) -> bool,
    ) -> Vec<(f64, Vec<&dyn Behaviour>)> {
        let kinds: &[BehaviourKind] = if lf.form == lf.steering {
            &[BehaviourKind::Load]
        } else {
            &[BehaviourKind::Load, BehaviourKind::Steering]
        };
        kinds
            .iter()
            .filter(|&&k| lf.of(k) != 0.0)
            .map(|&k| {
                let members = self
                    .behaviours()
                    .filter(|b| b.kind() != BehaviourKind::Internal)
                    .filter(|b| kinds.len() == 1 || b.kind() == k)
                    .filter(|b| keep(*b))
                    .collect::<Vec<_>>();
                (lf.of(k), members)
            })
            .filter(|(_, m)| !m.is_empty())
            .collect()
    }

    /// Whether some behaviour steers the form (its load factor may differ from the loads').
    pub fn has_steering(&self) -> bool {
        self.behaviours()
            .any(|b| b.kind() == BehaviourKind::Steering)
    }

    /// Loads (scaled) + internal forces at x into `force` (zeroed first).
    pub fn total_force(
        &self,
        x: &[[f64; 3]],
        lf: LoadFactors,
        force: &mut [[f64; 3]],
        tmp: &mut [[f64; 3]],
    ) {
        force.iter_mut().for_each(|f| *f = [0.0; 3]);
        for b in self.behaviours() {
            if b.kind() == BehaviourKind::Internal {
                b.accumulate(x, force, None);
            }
        }
        for (factor, group) in self.load_groups(lf, |_| true) {
            add_scaled(&group, factor, x, force, tmp);
        }
    }

    /// Max |force| over free vertices.
    pub fn max_free(&self, force: &[[f64; 3]]) -> f64 {
        let mut m: f64 = 0.0;
        for (f, &fx) in force.iter().zip(&self.fixed) {
            if !fx {
                let v = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
                if v > m || v.is_nan() {
                    m = v;
                }
            }
        }
        m
    }

    /// Load scale (kN) at the initial shape, see module docs, with a note when it is not the
    /// applied load. Zero only when there are neither loads nor spring forces.
    pub fn load_scale(&self, lf: LoadFactors) -> (f64, Option<String>) {
        let n = self.net.positions.len();
        let mut tmp = vec![[0.0; 3]; n];
        let groups = self.load_groups(lf, |_| true);
        let s = if let [(factor, group)] = groups.as_slice() {
            for b in group {
                b.accumulate(self.net.positions, &mut tmp, None);
            }
            self.max_free(&tmp) * factor.abs()
        } else {
            let mut total = vec![[0.0; 3]; n];
            for (factor, group) in &groups {
                add_scaled(group, *factor, self.net.positions, &mut total, &mut tmp);
            }
            self.max_free(&total)
        };
        if s > 0.0 {
            return (s, None);
        }
        let springs = self
            .behaviours()
            .filter_map(|b| b.as_springs())
            .map(|sp| sp.max_abs_tension(self.net.positions))
            .fold(0.0, f64::max);
        let note = if springs > 0.0 {
            format!("no applied load: the residual is measured against the largest spring force of the initial shape, {springs:.3e} kN")
        } else {
            "no applied load and no spring force: the initial shape is the equilibrium".into()
        };
        (springs, Some(note))
    }

    /// Edge forces (kN, tension positive) at x, in `Network::edges` order.
    pub fn edge_forces(&self, x: &[[f64; 3]]) -> Vec<f64> {
        let mut out = vec![0.0; self.net.edges.len()];
        for b in self.behaviours() {
            if let Some(s) = b.as_springs() {
                if s.len() == out.len() {
                    s.add_tensions(x, &mut out);
                }
            }
        }
        out
    }
}

/// Adds `factor` x the forces of `group` at `x` into `out`; `tmp` is scratch.
pub(crate) fn add_scaled(
    group: &[&dyn Behaviour],
    factor: f64,
    x: &[[f64; 3]],
    out: &mut [[f64; 3]],
    tmp: &mut [[f64; 3]],
) {
    tmp.iter_mut().for_each(|f| *f = [0.0; 3]);
    for b in group {
        b.accumulate(x, tmp, None);
    }
    for (o, t) in out.iter_mut().zip(tmp.iter()) {
        for c in 0..3 {
            o[c] += factor * t[c];
        }
    }
}

pub(crate) fn rise(x: &[[f64; 3]], z_s: f64) -> f64 {
    x.iter().map(|p| (p[2] - z_s).abs()).fold(0.0, f64::max)
}

/// Shared driver: target rise by load scaling, the shape guard, then inversion. A solve that
/// does not converge ends the rise search (its result is returned, `converged = false`, with a
/// note), so an inner failure is never reported as a rise that could not be reached. `solve`
/// takes the load factors and the shape to start from (`None`: the initial mesh).
pub(crate) fn drive<F>(
    prep: &Prepared,
    opts: &RelaxOptions,
    linear: bool,
    solve: F,
) -> Result<RelaxResult, RelaxError>
where
    F: FnMut(LoadFactors, Option<&[[f64; 3]]>) -> Result<RelaxResult, RelaxError>,
{
    drive_search(prep, opts, linear, &mut Plain(solve))
}

/// One solver as the rise search sees it: a solve at some load factors from a start, and,
/// when the solver has a tangent at hand, the rate of the solved shape in the load factor.
pub(crate) trait SearchSolver {
    /// One solve at `lf` from `start` (`None`: the initial mesh).
    fn solve(
        &mut self,
        lf: LoadFactors,
        start: Option<&[[f64; 3]]>,
    ) -> Result<RelaxResult, RelaxError>;
    /// `dx/ds` at the equilibrium `x` of the last solve when the loads change by
    /// `dlf` per unit of the search's factor `s`: `K dx/ds = dR/ds` with `K` the tangent
    /// stiffness. `None` when the solver has no tangent (the search then extrapolates).
    fn rate(&mut self, _x: &[[f64; 3]], _dlf: LoadFactors) -> Option<Vec<[f64; 3]>> {
        None
    }
}

/// A solver without a tangent: a solve function.
struct Plain<F>(F);

impl<F> SearchSolver for Plain<F>
where
    F: FnMut(LoadFactors, Option<&[[f64; 3]]>) -> Result<RelaxResult, RelaxError>,
{
    fn solve(
        &mut self,
        lf: LoadFactors,
        start: Option<&[[f64; 3]]>,
    ) -> Result<RelaxResult, RelaxError> {
        (self.0)(lf, start)
    }
}

/// [`drive`] with a solver that may give the rate of its shape in the load factor (the rise
/// search then steps and starts from it).
pub(crate) fn drive_search<S: SearchSolver>(
    prep: &Prepared,
    opts: &RelaxOptions,
    linear: bool,
    solver: &mut S,
) -> Result<RelaxResult, RelaxError> {
    let z_s = prep.support_z_m;
    let mut notes: Vec<String> = Vec::new();
    let start = start_shape(prep, opts);
    let start = start.as_ref().map(|(x, s)| (x.as_slice(), *s));
    let Some(target) = opts.target_rise_m else {
        let mut res = solver.solve(LoadFactors::uniform(1.0), start.map(|(x, _)| x))?;
        res.rise_m = rise(&res.positions, z_s);
        return finish(prep, opts, res);
    };
    if !(target.is_finite() && target > 0.0) {
        return Err(RelaxError::InvalidParameter {
            name: "target_rise_m".into(),
            value: target,
            reason: "must be finite and > 0".into(),
        });
    }
    let scaling = if prep.has_steering() {
        opts.rise_scaling
    } else {
        RiseScaling::AllLoads
    };
    let factors = |s: f64| match scaling {
        RiseScaling::AllLoads => LoadFactors::uniform(s),
        RiseScaling::FormLoads => LoadFactors {
            form: s,
            steering: 1.0,
        },
        RiseScaling::BaseForm => LoadFactors {
            form: s,
            steering: 0.0,
        },
    };
    let mut res = secant(
        prep, opts, linear, solver, target, &factors, scaling, start, &mut notes,
    )?;
    if !res.converged {
        // Returned as it stands (the caller reports it), mirrored like a converged shape.
        res.notes = notes;
        return finish(prep, opts, res);
    }
    if scaling == RiseScaling::BaseForm {
        let pure_rise = res.rise_m;
        let lf = LoadFactors {
            form: res.load_factor,
            steering: 1.0,
        };
        let start = opts.warm_start.then_some(res.positions.as_slice());
        res = solver.solve(lf, start)?;
        keep(&mut notes, &mut res);
        res.rise_m = rise(&res.positions, z_s);
        notes.push(format!(
            "rise_scaling base_form: load factor {:.6e} gives the pure form the rise {pure_rise:.4} m; with the sun behaviours at their own magnitude the rise is {:.4} m",
            lf.form, res.rise_m
        ));
    }
    res.notes = notes;
    finish(prep, opts, res)
}

/// The hanging shape and load factor to start from, when `opts.start` fits the network: one
/// finite position per vertex and, when given, a finite positive factor. The held vertices are
/// put back at their own positions (the supports may have changed since).
fn start_shape(prep: &Prepared, opts: &RelaxOptions) -> Option<(Vec<[f64; 3]>, Option<f64>)> {
    let st = opts.start?;
    let initial = prep.net.positions;
    let fits = st.positions.len() == initial.len()
        && st.load_factor.is_none_or(|s| s.is_finite() && s > 0.0)
        && st.positions.iter().flatten().all(|c| c.is_finite());
    if !fits {
        return None;
    }
    let mut x = st.positions.to_vec();
    if opts.invert {
        prep.mirror(&mut x);
    }
    for ((p, q), &held) in x.iter_mut().zip(initial).zip(&prep.fixed) {
        if held {
            *p = *q;
        }
    }
    Some((x, st.load_factor))
}

/// Checks a start shape given for the network of `initial` positions with the held vertices
/// `fixed`: one finite position per vertex, the held ones where they are (to 1e-9 of the
/// mesh's size: a shape found with other supports is not an equilibrium of this network).
pub fn check_start(
    initial: &[[f64; 3]],
    fixed: &[bool],
    start: &[[f64; 3]],
) -> Result<(), RelaxError> {
    let mismatch = |reason: String| Err(RelaxError::StartMismatch { reason });
    if start.len() != initial.len() {
        return mismatch(format!(
            "has {} vertices, the mesh {}",
            start.len(),
            initial.len()
        ));
    }
    if let Some(i) = start.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
        return mismatch(format!("has a NaN or infinite position at vertex {i}"));
    }
    let size = initial.iter().flatten().fold(1.0f64, |m, c| m.max(c.abs()));
    for (i, ((p, q), &held)) in start.iter().zip(initial).zip(fixed).enumerate() {
        let off = (0..3).map(|c| (p[c] - q[c]).abs()).fold(0.0, f64::max);
        if held && off > 1e-9 * size {
            return mismatch(format!(
                "has support vertex {i} at {p:?}, {off:.3e} m from the mesh's {q:?}"
            ));
        }
    }
    Ok(())
}

/// Keeps the notes of a solve (each once).
fn keep(notes: &mut Vec<String>, res: &mut RelaxResult) {
    for n in res.notes.drain(..) {
        if !notes.contains(&n) {
            notes.push(n);
        }
    }
}

/// The secant search on the load factor for `target` (m), one solve per step, from load factor
/// 1 and the initial mesh or from `start` (a shape and its factor, if known). A solve that does not
/// converge ends it: that result is returned (`converged = false`) with a note in `notes`.
#[allow(clippy::too_many_arguments)]
fn secant<S: SearchSolver>(
    prep: &Prepared,
    opts: &RelaxOptions,
    linear: bool,
    solver: &mut S,
    target: f64,
    factors: &dyn Fn(f64) -> LoadFactors,
    scaling: RiseScaling,
    start: Option<(&[[f64; 3]], Option<f64>)>,
    notes: &mut Vec<String>,
) -> Result<RelaxResult, RelaxError> {
    let z_s = prep.support_z_m;
    let s_start = match start {
        Some((_, Some(s))) => s,
        Some((x, None)) => balancing_factor(prep, x, factors).unwrap_or(1.0),
        None => 1.0,
    };
    let mut res = solver.solve(factors(s_start), start.map(|(x, _)| x))?;
    keep(notes, &mut res);
    res.rise_m = rise(&res.positions, z_s);
    if !res.converged {
        notes.push(format!(
            "the solve at load factor {s_start:.6e}, the start of the search for target_rise_m = {target} m, did not converge"
        ));
        return Ok(res);
    }
    if res.rise_m.is_nan() || res.rise_m <= 0.0 {
        return Err(RelaxError::RiseUnreachable {
            target_m: target,
            reason: format!("the rise at load factor {s_start:.6e} is zero (no loads?)"),
        });
    }
    let rtol = opts.tolerance.max(1e-12);
    if (res.rise_m - target).abs() <= rtol * target {
        return Ok(res); // the start's factor already gives the rise (an unchanged warm start)
    }
    // The loads' change per unit of the search's factor (the factors are linear in it).
    let dlf = {
        let (f0, f1) = (factors(0.0), factors(1.0));
        LoadFactors {
            form: f1.form - f0.form,
            steering: f1.steering - f0.steering,
        }
    };
    let mut rate = solver.rate(&res.positions, dlf);
    let (mut s0, mut r0) = (s_start, res.rise_m);
    let mut s_before = f64::NAN;
    // Newton's step on the rise when the solver gives the shape's rate, else the rise taken
    // as proportional to the factor. The Newton step is kept when it goes the same way and at
    // most twice as far (a trust region: a rise barely growing at the start would send it
    // far beyond where the search can converge).
    let s_proportional = s_start * target / r0;
    let mut s1 = first_factor(
        s0,
        s_proportional,
        rate.as_deref()
            .and_then(|v| rise_newton_factor(&res.positions, v, z_s, s0, target)),
    );
    let mut solves = 1;
    let mut why_stopped = None;
    // The shape of the solve before the last: from the third solve on, without a rate, the
    // start is the shape extrapolated linearly in the load factor from the last two (the
    // secant's own model).
    let mut before: Option<Vec<[f64; 3]>> = None;
    let mut start = Vec::new();
    while why_stopped.is_none() {
        let start = opts.warm_start.then(|| {
            start.clear();
            let w = (s1 - s0) / (s0 - s_before);
            match (&rate, &before) {
                // the first-order prediction of the shape at s1
                (Some(v), _) => start.extend(
                    res.positions
                        .iter()
                        .zip(v)
                        .map(|(p, d)| std::array::from_fn(|c| p[c] + (s1 - s0) * d[c])),
                ),
                (None, Some(x0)) if w.is_finite() => {
                    start.extend(
                        res.positions
                            .iter()
                            .zip(x0)
                            .map(|(p1, p0)| std::array::from_fn(|c| p1[c] + w * (p1[c] - p0[c]))),
                    );
                }
                _ => start.extend_from_slice(&res.positions),
            }
            start.as_slice()
        });
        let mut r = solver.solve(factors(s1), start)?;
        solves += 1;
        keep(notes, &mut r);
        r.rise_m = rise(&r.positions, z_s);
        let r1 = r.rise_m;
        let last = std::mem::replace(&mut res, r);
        before = Some(last.positions);
        if !res.converged {
            notes.push(format!(
                "while scaling the loads to target_rise_m = {target} m, the solve at load factor {s1:.6e} did not converge"
            ));
            return Ok(res);
        }
        // A linear network's rise is proportional to a common factor on all its loads.
        let proportional = linear && scaling != RiseScaling::FormLoads;
        if proportional || (r1 - target).abs() <= rtol * target {
            break;
        }
        rate = solver.rate(&res.positions, dlf);
        let slope = (r1 - r0) / (s1 - s0);
        let s2 = s1 + (target - r1) / slope;
        why_stopped = if !(slope.is_finite() && slope != 0.0) {
            Some("the rise no longer changes with the load factor")
        } else if !s2.is_finite() {
            Some("the next load factor is not finite")
        } else if solves > 30 {
            Some("30 solves did not reach it")
        } else {
            None
        };
        (s_before, s0, r0, s1) = (s0, s1, r1, s2);
    }
    if let Some(why) = why_stopped {
        return Err(RelaxError::RiseUnreachable {
            target_m: target,
            reason: format!(
                "the secant search on the load factor stalled after {solves} solves at rise {:.4} m, load factor {:.4e}: {why}. Lower the sun behaviours' weights, use rise_scaling `form_loads` or `base_form`, or leave target_rise_m null",
                res.rise_m, res.load_factor
            ),
        });
    }
    Ok(res)
}

/// The search's factor `s` at which the (hanging) shape `x` is nearest equilibrium: the
/// residual is affine in it, `R(s) = R(0) + s (R(1) - R(0))` (the loads at `factors(s)`, the
/// springs not scaled), and `s` minimises its squared norm over the free vertices. For an
/// equilibrium of this network it is the factor it was found at. `None` when the loads do not
/// act on the free vertices or the factor is not finite and positive.
pub(crate) fn balancing_factor(
    prep: &Prepared,
    x: &[[f64; 3]],
    factors: &dyn Fn(f64) -> LoadFactors,
) -> Option<f64> {
    let n = x.len();
    let (mut r0, mut r1, mut tmp) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
    prep.total_force(x, factors(0.0), &mut r0, &mut tmp);
    prep.total_force(x, factors(1.0), &mut r1, &mut tmp);
    let (mut along, mut norm) = (0.0, 0.0);
    for ((a, b), &held) in r0.iter().zip(&r1).zip(&prep.fixed) {
        if !held {
            for c in 0..3 {
                let d = b[c] - a[c];
                along += a[c] * d;
                norm += d * d;
            }
        }
    }
    let s = -along / norm;
    (s.is_finite() && s > 0.0).then_some(s)
}

/// The rise search's second factor from `s0`: Newton's `newton` when it steps the same way as
/// the rise taken proportional to the factor (`proportional`) and at most twice as far, else
/// `proportional`.
fn first_factor(s0: f64, proportional: f64, newton: Option<f64>) -> f64 {
    newton
        .filter(|s| {
            let (step, model) = (s - s0, proportional - s0);
            step * model > 0.0 && step.abs() <= 2.0 * model.abs()
        })
        .unwrap_or(proportional)
}

/// Newton's step on the rise from the shape `x` at factor `s` with rate `v = dx/ds`: the
/// factor where the rise's tangent reaches `target`. `None` when the rise does not grow with
/// the factor or the step is not a finite positive factor.
fn rise_newton_factor(
    x: &[[f64; 3]],
    v: &[[f64; 3]],
    z_s: f64,
    s: f64,
    target: f64,
) -> Option<f64> {
    // the vertex that sets the rise (the first of the highest, as `rise` takes them)
    let (mut top, mut r) = (0, f64::NEG_INFINITY);
    for (i, p) in x.iter().enumerate() {
        let h = (p[2] - z_s).abs();
        if h > r {
            (top, r) = (i, h);
        }
    }
    let slope = (x[top][2] - z_s).signum() * v[top][2];
    let next = s + (target - r) / slope;
    (slope > 0.0 && next.is_finite() && next > 0.0).then_some(next)
}

/// The shape guard on a converged shape, then the inversion.
fn finish(
    prep: &Prepared,
    opts: &RelaxOptions,
    mut res: RelaxResult,
) -> Result<RelaxResult, RelaxError> {
    // A converged shape is checked (an unconverged one is reported as such already).
    if let (Some(guard), true) = (&opts.shape_guard, res.converged) {
        guard::check_shape(prep, &res.positions, guard)?;
    }
    if opts.invert {
        prep.mirror(&mut res.positions);
        res.edge_forces_kn.iter_mut().for_each(|t| *t = -*t);
    }
    Ok(res)
}
