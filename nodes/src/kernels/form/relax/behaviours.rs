//! Goal objects ("behaviours", Kangaroo-style). A new behaviour is a new type implementing
//! [`Behaviour`]; the solvers never need to change.

use super::RelaxError;

/// Whether a behaviour is part of the structure (never scaled), a load that makes the form, or
/// a steering behaviour; the last two are scaled by the [`super::LoadFactors`] that
/// `target_rise_m` finds (1 unless it is set).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BehaviourKind {
    /// Internal forces of the network (springs) and soft constraints. Never scaled.
    Internal,
    /// The loads that make the form: gravity, area loads, point loads.
    Load,
    /// Forces that steer the form away from the pure form (the sun behaviours).
    Steering,
}

/// A goal object acting on the particles.
///
/// Contract:
/// - `accumulate` ADDS the forces (kN) the behaviour exerts on every vertex at positions `x` (m)
///   into `force`. Forces on fixed vertices are ignored by the solvers.
/// - If `stiffness` is `Some`, it also ADDS a non-negative per-vertex estimate of the stiffness
///   (kN/m, an upper bound of the largest eigenvalue of its 3x3 diagonal tangent block) used
///   for the fictitious masses of dynamic relaxation. `None` means the solver does not need it
///   in this call (the hot loop), so behaviours should skip the work.
/// - `is_position_dependent` is true when the force depends on `x`; the force-density solver
///   then iterates to a fixed point.
/// - `validate` is called once before solving with the vertex count.
pub trait Behaviour: Send + Sync {
    /// Human-readable name used in error messages.
    fn name(&self) -> &str;
    /// Internal (springs) or load.
    fn kind(&self) -> BehaviourKind {
        BehaviourKind::Load
    }
    /// Check indices and array lengths against the vertex count.
    fn validate(&self, n_vertices: usize) -> Result<(), RelaxError>;
    /// Add forces (kN) and optionally stiffness estimates (kN/m).
    fn accumulate(&self, x: &[[f64; 3]], force: &mut [[f64; 3]], stiffness: Option<&mut [f64]>);
    /// True when the force depends on the positions.
    fn is_position_dependent(&self) -> bool;
    /// For the Newton solver: ADDS `scale` x the tangent stiffness `-dF_i/dx_i` (kN/m) of the
    /// force on every vertex with respect to its own position into `blocks` (one symmetric 3x3
    /// block per vertex: xx, yy, zz, xy, xz, yz) and returns true; returns false when the
    /// behaviour has none of this form (its force on a vertex depends on other vertices too),
    /// and the Newton solver then hands the solve to dynamic relaxation. [`Springs`] are
    /// assembled by the solver itself. A position-independent force has no stiffness.
    fn add_tangent(&self, _x: &[[f64; 3]], _scale: f64, _blocks: &mut [[f64; 6]]) -> bool {
        !self.is_position_dependent()
    }
    /// Vertices this behaviour holds fixed (supports).
    fn anchored_vertices(&self) -> &[u32] {
        &[]
    }
    /// The spring network, if this behaviour is one (used by the force-density solver to
    /// assemble `C^T Q C`).
    fn as_springs(&self) -> Option<&Springs> {
        None
    }
    /// Name and strength for messages (the degenerate-shape guard names who pulled).
    fn describe(&self) -> String {
        self.name().to_string()
    }
    /// How the behaviour acts on the hanging form when the result is mirrored about the
    /// support plane `z = plane_z_m` (`invert`). `None`: unchanged (the loads that make the
    /// hanging form). A behaviour placed for the standing shell (sun attractors) returns its
    /// mirror image, so the standing shell moves toward or away from the real positions.
    fn mirrored(&self, _plane_z_m: f64) -> Option<Box<dyn Behaviour>> {
        None
    }
}

pub(crate) fn check_index(
    what: &str,
    index: usize,
    vertex: u32,
    n: usize,
) -> Result<(), RelaxError> {
    if (vertex as usize) < n {
        Ok(())
    } else {
        Err(RelaxError::VertexIndexOutOfRange {
            what: what.to_string(),
            index,
            vertex: vertex as usize,
            n_vertices: n,
        })
    }
}

pub(crate) fn check_finite(what: &str, index: usize, v: f64) -> Result<(), RelaxError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(RelaxError::NonFiniteInput {
            what: what.to_string(),
            index,
        })
    }
}

/// One spring element, packed for the hot loop.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SpringEl {
    pub i: u32,
    pub j: u32,
    /// Axial stiffness, kN per m of extension.
    pub k: f64,
    /// Rest length, m.
    pub l0: f64,
}

/// Linear springs on edges: tension `T = k (L - L0)` (kN), `k` in kN/m of extension.
///
/// With rest length 0 the tension is `k L`, i.e. exactly a force density `q = k` (kN/m):
/// such springs are linear in the positions and the force-density solver needs no iteration.
/// Elements are stored sorted by their lower vertex index for memory locality; results are
/// reported in the caller's edge order.
#[derive(Clone, Debug)]
pub struct Springs {
    name: String,
    pub(crate) el: Vec<SpringEl>,
    /// `orig[e]` = caller's edge index of packed element `e`.
    pub(crate) orig: Vec<u32>,
    n_edges: usize,
    any_rest_length: bool,
    max_vertex: u32,
}

impl Springs {
    /// Springs with rest length `rest_length_factor x initial length` (from `positions`).
    /// `stiffness_kn_per_m` has one value (uniform) or one per edge.
    pub fn new(
        positions: &[[f64; 3]],
        edges: &[[u32; 2]],
        stiffness_kn_per_m: &[f64],
        rest_length_factor: f64,
    ) -> Result<Self, RelaxError> {
        if !(rest_length_factor.is_finite() && rest_length_factor >= 0.0) {
            return Err(RelaxError::InvalidParameter {
                name: "rest_length_factor".into(),
                value: rest_length_factor,
                reason: "must be finite and >= 0 (0 = pure force density)".into(),
            });
        }
        let mut rest = Vec::with_capacity(edges.len());
        for (e, &[a, b]) in edges.iter().enumerate() {
            check_index("Springs edge", e, a, positions.len())?;
            check_index("Springs edge", e, b, positions.len())?;
            if rest_length_factor == 0.0 {
                rest.push(0.0);
            } else {
                let (pa, pb) = (positions[a as usize], positions[b as usize]);
                let l =
                    ((pb[0] - pa[0]).powi(2) + (pb[1] - pa[1]).powi(2) + (pb[2] - pa[2]).powi(2))
                        .sqrt();
                rest.push(rest_length_factor * l);
            }
        }
        Self::with_rest_lengths(edges, stiffness_kn_per_m, &rest)
    }

    /// Force-density network: springs of zero rest length with `k = q` (kN/m).
    pub fn force_densities(edges: &[[u32; 2]], q_kn_per_m: &[f64]) -> Result<Self, RelaxError> {
        Self::with_rest_lengths(edges, q_kn_per_m, &vec![0.0; edges.len()])
    }

    /// Springs with explicit rest lengths (m), one per edge.
    pub fn with_rest_lengths(
        edges: &[[u32; 2]],
        stiffness_kn_per_m: &[f64],
        rest_lengths_m: &[f64],
    ) -> Result<Self, RelaxError> {
        let m = edges.len();
        if stiffness_kn_per_m.len() != 1 && stiffness_kn_per_m.len() != m {
            return Err(RelaxError::LengthMismatch {
                what: "Springs stiffness_kn_per_m (1 value or one per edge)".into(),
                expected: m,
                got: stiffness_kn_per_m.len(),
            });
        }
        if rest_lengths_m.len() != m {
            return Err(RelaxError::LengthMismatch {
                what: "Springs rest_lengths_m".into(),
                expected: m,
                got: rest_lengths_m.len(),
            });
        }
        let mut idx: Vec<u32> = (0..m as u32).collect();
        // Sort by (lower, upper) vertex for locality of the force scatter.
        idx.sort_by_key(|&e| {
            let [a, b] = edges[e as usize];
            (a.min(b), a.max(b))
        });
        let mut el = Vec::with_capacity(m);
        let mut max_vertex = 0;
        for &e in &idx {
            let e = e as usize;
            let k = if stiffness_kn_per_m.len() == 1 {
                stiffness_kn_per_m[0]
            } else {
                stiffness_kn_per_m[e]
            };
            check_finite("Springs stiffness_kn_per_m", e, k)?;
            if k < 0.0 {
                return Err(RelaxError::InvalidParameter {
                    name: format!("Springs stiffness_kn_per_m[{e}]"),
                    value: k,
                    reason: "must be >= 0".into(),
                });
            }
            let l0 = rest_lengths_m[e];
            check_finite("Springs rest_lengths_m", e, l0)?;
            if l0 < 0.0 {
                return Err(RelaxError::InvalidParameter {
                    name: format!("Springs rest_lengths_m[{e}]"),
                    value: l0,
                    reason: "must be >= 0".into(),
                });
            }
            let [a, b] = edges[e];
            max_vertex = max_vertex.max(a).max(b);
            el.push(SpringEl { i: a, j: b, k, l0 });
        }
        let any_rest_length = el.iter().any(|s| s.l0 != 0.0);
        Ok(Self {
            name: "Springs".into(),
            el,
            orig: idx,
            n_edges: m,
            any_rest_length,
            max_vertex,
        })
    }

    /// Number of springs (edges).
    pub fn len(&self) -> usize {
        self.n_edges
    }

    /// True when there are no springs.
    pub fn is_empty(&self) -> bool {
        self.n_edges == 0
    }

    /// Largest |tension| (kN) of any spring at positions `x`.
    pub fn max_abs_tension(&self, x: &[[f64; 3]]) -> f64 {
        self.el
            .iter()
            .map(|s| {
                let (a, b) = (x[s.i as usize], x[s.j as usize]);
                let l =
                    ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
                (s.k * (l - s.l0)).abs()
            })
            .fold(0.0, f64::max)
    }

    /// Tension (kN, tension positive) of every spring at positions `x`, in the caller's edge
    /// order, ADDED into `out` (length = number of edges).
    pub fn add_tensions(&self, x: &[[f64; 3]], out: &mut [f64]) {
        for (s, &e) in self.el.iter().zip(&self.orig) {
            let (a, b) = (x[s.i as usize], x[s.j as usize]);
            let l = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
            out[e as usize] += s.k * (l - s.l0);
        }
    }
}

impl Behaviour for Springs {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> BehaviourKind {
        BehaviourKind::Internal
    }
    fn validate(&self, n_vertices: usize) -> Result<(), RelaxError> {
        if self.n_edges > 0 && self.max_vertex as usize >= n_vertices {
            return Err(RelaxError::VertexIndexOutOfRange {
                what: "Springs edge".into(),
                index: 0,
                vertex: self.max_vertex as usize,
                n_vertices,
            });
        }
        Ok(())
    }
    #[inline]
    fn accumulate(&self, x: &[[f64; 3]], force: &mut [[f64; 3]], stiffness: Option<&mut [f64]>) {
        if self.any_rest_length {
            for s in &self.el {
                let (i, j) = (s.i as usize, s.j as usize);
                let (a, b) = (x[i], x[j]);
                let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                // q = T / L; a zero-length spring with rest length has no direction: no force.
                let q = if l > 0.0 { s.k * (1.0 - s.l0 / l) } else { 0.0 };
                for c in 0..3 {
                    force[i][c] += q * d[c];
                    force[j][c] -= q * d[c];
                }
            }
        } else {
            for s in &self.el {
                let (i, j) = (s.i as usize, s.j as usize);
                let (a, b) = (x[i], x[j]);
                let q = s.k;
                let d = [q * (b[0] - a[0]), q * (b[1] - a[1]), q * (b[2] - a[2])];
                let fi = &mut force[i];
                fi[0] += d[0];
                fi[1] += d[1];
                fi[2] += d[2];
                let fj = &mut force[j];
                fj[0] -= d[0];
                fj[1] -= d[1];
                fj[2] -= d[2];
            }
        }
        if let Some(st) = stiffness {
            // Axial stiffness k bounds the tangent block (geometric part T/L <= k for L >= L0;
            // for slack springs T/L is negative and smaller in magnitude than k when L >= L0/2).
            for s in &self.el {
                let extra = if s.l0 > 0.0 {
                    let (a, b) = (x[s.i as usize], x[s.j as usize]);
                    let l = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2))
                        .sqrt();
                    // |T/L| = k |1 - L0/L| can exceed k only when strongly compressed.
                    (s.k * (1.0 - s.l0 / l.max(1e-300))).abs().max(s.k)
                } else {
                    s.k
                };
                st[s.i as usize] += extra;
                st[s.j as usize] += extra;
            }
        }
    }
    fn is_position_dependent(&self) -> bool {
        // Linear in x; the force-density solver handles zero-rest-length springs directly.
        self.any_rest_length
    }
    fn as_springs(&self) -> Option<&Springs> {
        Some(self)
    }
}

/// Position-independent nodal loads (kN), one vector per vertex. [`Gravity`] and [`AreaLoad`]
/// build one of these.
#[derive(Clone, Debug)]
pub struct NodalLoad {
    name: String,
    /// Load per vertex, kN.
    pub loads_kn: Vec<[f64; 3]>,
}

impl NodalLoad {
    /// Explicit per-vertex loads (kN).
    pub fn new(name: &str, loads_kn: Vec<[f64; 3]>) -> Self {
        Self {
            name: name.to_string(),
            loads_kn,
        }
    }
    /// The same load vector (kN) on every one of `n_vertices` vertices.
    pub fn uniform(n_vertices: usize, load_kn: [f64; 3]) -> Self {
        Self::new("NodalLoad", vec![load_kn; n_vertices])
    }
}

impl Behaviour for NodalLoad {
    fn name(&self) -> &str {
        &self.name
    }
    fn validate(&self, n_vertices: usize) -> Result<(), RelaxError> {
        if self.loads_kn.len() != n_vertices {
            return Err(RelaxError::LengthMismatch {
                what: format!("{} loads_kn (one per vertex)", self.name),
                expected: n_vertices,
                got: self.loads_kn.len(),
            });
        }
        if let Some(i) = self
            .loads_kn
            .iter()
            .position(|l| !l.iter().all(|c| c.is_finite()))
        {
            return Err(RelaxError::NonFiniteInput {
                what: format!("{} loads_kn", self.name),
                index: i,
            });
        }
        Ok(())
    }
    fn accumulate(&self, _x: &[[f64; 3]], force: &mut [[f64; 3]], _s: Option<&mut [f64]>) {
        for (f, l) in force.iter_mut().zip(&self.loads_kn) {
            f[0] += l[0];
            f[1] += l[1];
            f[2] += l[2];
        }
    }
    fn is_position_dependent(&self) -> bool {
        false
    }
}

/// Standard gravity, m/s^2.
pub const G_M_PER_S2: f64 = 9.81;

/// Self-weight: `density x g x thickness x tributary area` per vertex, downward (-z), in kN.
pub struct Gravity;

impl Gravity {
    /// `tributary_areas_m2` from [`super::tributary_areas`] (of the INITIAL mesh; the load does
    /// not follow the deformed area). `density_kg_per_m3` (e.g. 2400 for concrete),
    /// `thickness_m`. Result in kN (`/1000`).
    pub fn nodal_load(
        tributary_areas_m2: &[f64],
        density_kg_per_m3: f64,
        thickness_m: f64,
    ) -> Result<NodalLoad, RelaxError> {
        for (name, v) in [
            ("density_kg_per_m3", density_kg_per_m3),
            ("thickness_m", thickness_m),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(RelaxError::InvalidParameter {
                    name: format!("Gravity {name}"),
                    value: v,
                    reason: "must be finite and >= 0".into(),
                });
            }
        }
        let w = density_kg_per_m3 * G_M_PER_S2 * thickness_m / 1000.0;
        Ok(NodalLoad::new(
            "Gravity",
            tributary_areas_m2
                .iter()
                .map(|a| [0.0, 0.0, -w * a])
                .collect(),
        ))
    }
}

/// Uniform area load (kN/m^2, positive = downward -z) x tributary area per vertex.
pub struct AreaLoad;

impl AreaLoad {
    /// `load_kn_per_m2` positive acts downward.
    pub fn nodal_load(
        tributary_areas_m2: &[f64],
        load_kn_per_m2: f64,
    ) -> Result<NodalLoad, RelaxError> {
        check_finite("AreaLoad load_kn_per_m2", 0, load_kn_per_m2)?;
        Ok(NodalLoad::new(
            "AreaLoad",
            tributary_areas_m2
                .iter()
                .map(|a| [0.0, 0.0, -load_kn_per_m2 * a])
                .collect(),
        ))
    }
}

/// Point loads (kN) on given vertices.
#[derive(Clone, Debug)]
pub struct PointLoads {
    /// (vertex, load in kN)
    pub loads: Vec<(u32, [f64; 3])>,
}

impl Behaviour for PointLoads {
    fn name(&self) -> &str {
        "PointLoads"
    }
    fn validate(&self, n: usize) -> Result<(), RelaxError> {
        for (k, (v, l)) in self.loads.iter().enumerate() {
            check_index("PointLoads", k, *v, n)?;
            for &c in l {
                check_finite("PointLoads load", k, c)?;
            }
        }
        Ok(())
    }
    fn accumulate(&self, _x: &[[f64; 3]], force: &mut [[f64; 3]], _s: Option<&mut [f64]>) {
        for (v, l) in &self.loads {
            let f = &mut force[*v as usize];
            f[0] += l[0];
            f[1] += l[1];
            f[2] += l[2];
        }
    }
    fn is_position_dependent(&self) -> bool {
        false
    }
}

/// Supports: the listed vertices are held at their initial positions (treated exactly like
/// `fixed[i] = true`).
#[derive(Clone, Debug)]
pub struct Anchor {
    /// Anchored vertex indices.
    pub vertices: Vec<u32>,
}

impl Behaviour for Anchor {
    fn name(&self) -> &str {
        "Anchor"
    }
    fn validate(&self, n: usize) -> Result<(), RelaxError> {
        for (k, v) in self.vertices.iter().enumerate() {
            check_index("Anchor vertices", k, *v, n)?;
        }
        Ok(())
    }
    fn accumulate(&self, _: &[[f64; 3]], _: &mut [[f64; 3]], _: Option<&mut [f64]>) {}
    fn is_position_dependent(&self) -> bool {
        false
    }
    fn anchored_vertices(&self) -> &[u32] {
        &self.vertices
    }
}
