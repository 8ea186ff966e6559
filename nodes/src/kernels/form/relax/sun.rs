//! The sun behaviours: point attractors along the sun directions (the paper's), and a force
//! field parallel to the sun's rays.

use super::behaviours::{check_finite, check_index, Behaviour, BehaviourKind};
use super::RelaxError;

/// Photophilic (toward the attractors) or photophobic (away).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SunResponse {
    /// sign +1: pulled toward the attractor points.
    Photophilic,
    /// sign -1: pushed away from the attractor points.
    Photophobic,
}

/// The paper's sun behaviour. Every agent vertex within `threshold_m` of attractor `A_j` gets
/// `F = sign x S / N x D x w` along the unit vector from the agent toward `A_j`, with
/// `N` = number of attractor points, `S = strength_kn`, `w = weight` and the distance factor
/// `D = 4 x (1 - x)`, `x = d / threshold_m` (d = agent-attractor distance): continuous, bounded
/// by 1 (at half the threshold), zero at and beyond the threshold AND at the attractor itself.
/// Vanishing at the attractor is what makes an equilibrium exist: with a factor that is largest
/// at the attractor (such as `1 - x`) an attracted agent is pulled ever harder as it approaches
/// and overshoots, and a net whose springs are weaker than the pull is dragged onto the point
/// and oscillates there without converging. The forces of all attractors add. `weight == 0` contributes nothing
/// at all (the behaviour is skipped), so the pure form is reproduced bit for bit.
///
/// This is also the value the Photophilic and Photophobic nodes send to Relax. The attractors
/// are placed for the standing shell; with `invert` the solver mirrors them onto the hanging
/// form ([`Behaviour::mirrored`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SunAttraction {
    /// Attractor points A_j (m), computed by the caller.
    pub attractors: Vec<[f64; 3]>,
    /// Toward or away.
    pub response: SunResponse,
    /// S, kN.
    pub strength_kn: f64,
    /// Influence radius, m (> 0).
    pub threshold_m: f64,
    /// w, dimensionless (>= 0).
    pub weight: f64,
    /// Agent vertices; `None` = every vertex (fixed ones are ignored by the solvers).
    pub agents: Option<Vec<u32>>,
}

/// Agents per cell of the attractor culling: the agents are binned on a plan grid, and an
/// attractor farther than `threshold_m` plus the radius of a cell's bounding sphere from its
/// centre is skipped for the whole cell.
const CULL_CELL: usize = 8;
/// Fewer attractors than this are tested against every agent (the culling test would cost as
/// much as the pairs it removes).
const CULL_MIN_ATTRACTORS: usize = 4;

impl SunAttraction {
    fn sign(&self) -> f64 {
        match self.response {
            SunResponse::Photophilic => 1.0,
            SunResponse::Photophobic => -1.0,
        }
    }

    /// The force magnitude factor `S / N x w`.
    fn base(&self) -> f64 {
        self.strength_kn / self.attractors.len() as f64 * self.weight
    }

    /// Calls `f(i, candidates)` for every agent `i` with the attractors (indices, in their
    /// order) that may reach it: all of them, or with `culled` those within `threshold_m`
    /// plus a cell's radius of the centre of the agent's cell (cells of about [`CULL_CELL`]
    /// agents on a plan grid). Every attractor that reaches an agent is among its candidates,
    /// in the same order, so every per-agent sum built from them is exactly the all-pairs one.
    fn for_each_agent(&self, x: &[[f64; 3]], culled: bool, mut f: impl FnMut(usize, &[u32])) {
        let t = self.threshold_m;
        let listed: Option<&[u32]> = self.agents.as_deref();
        let count = listed.map_or(x.len(), <[u32]>::len);
        let agent = |k: usize| listed.map_or(k, |l| l[k] as usize);
        if count == 0 {
            return;
        }
        if !culled || self.attractors.len() < CULL_MIN_ATTRACTORS {
            let all: Vec<u32> = (0..self.attractors.len() as u32).collect();
            for k in 0..count {
                f(agent(k), &all);
            }
            return;
        }
        // Bin the agents on a plan grid of cells holding about CULL_CELL agents each (a
        // stable counting sort: an agent listed twice keeps its order).
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for k in 0..count {
            let p = x[agent(k)];
            for c in 0..2 {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
        }
        let cells_wanted = (count / CULL_CELL).max(1) as f64;
        let (wx, wy) = (hi[0] - lo[0], hi[1] - lo[1]);
        let side = if wx * wy > 0.0 {
            (wx * wy / cells_wanted).sqrt()
        } else {
            wx.max(wy) / cells_wanted
        };
        let cells_along = |w: f64| {
            if side > 0.0 && (w / side).is_finite() {
                ((w / side).ceil() as usize).clamp(1, count)
            } else {
                1
            }
        };
        let (nx, ny) = (cells_along(wx), cells_along(wy));
        let cell_of = |p: [f64; 3]| {
            let at = |v: f64, l: f64, n: usize| (((v - l) / side) as usize).min(n - 1);
            if side > 0.0 {
                at(p[1], lo[1], ny) * nx + at(p[0], lo[0], nx)
            } else {
                0
            }
        };
        let mut start = vec![0usize; nx * ny + 1];
        for k in 0..count {
            start[cell_of(x[agent(k)]) + 1] += 1;
        }
        for c in 0..nx * ny {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut order = vec![0usize; count];
        for k in 0..count {
            let c = cell_of(x[agent(k)]);
            order[fill[c]] = agent(k);
            fill[c] += 1;
        }
        let mut near: Vec<u32> = Vec::with_capacity(self.attractors.len());
        for cell in start.windows(2) {
            let members = &order[cell[0]..cell[1]];
            if members.is_empty() {
                continue;
            }
            let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
            for &i in members {
                let p = x[i];
                for c in 0..3 {
                    lo[c] = lo[c].min(p[c]);
                    hi[c] = hi[c].max(p[c]);
                }
            }
            let centre: [f64; 3] = std::array::from_fn(|c| 0.5 * (lo[c] + hi[c]));
            let half: [f64; 3] = std::array::from_fn(|c| 0.5 * (hi[c] - lo[c]));
            let radius = (half[0] * half[0] + half[1] * half[1] + half[2] * half[2]).sqrt();
            // |a - p| < t and |p - centre| <= radius give |a - centre| < t + radius; the margin
            // covers the rounding of these sums (never a pair too few).
            let scale = t + radius + centre.iter().fold(0.0f64, |m, c| m.max(c.abs()));
            let reach_m = t + radius + 1e-9 * scale;
            near.clear();
            for (j, a) in self.attractors.iter().enumerate() {
                let d = [a[0] - centre[0], a[1] - centre[1], a[2] - centre[2]];
                if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < reach_m * reach_m {
                    near.push(j as u32);
                }
            }
            if near.is_empty() {
                continue;
            }
            for &i in members {
                f(i, &near);
            }
        }
    }

    /// The forces (and stiffness estimates) with or without the culling.
    pub(super) fn accumulate_pairs(
        &self,
        x: &[[f64; 3]],
        force: &mut [[f64; 3]],
        mut st: Option<&mut [f64]>,
        culled: bool,
    ) {
        if !self.is_position_dependent() {
            return;
        }
        let (t2, inv_t) = (self.threshold_m.powi(2), 1.0 / self.threshold_m);
        // F = sign base 4 x (1 - x) d / dist with x = dist / t, i.e. (4 sign base / t) (1 - x) d
        let along = 4.0 * self.sign() * self.base() * inv_t;
        // radial |dF/dd| = 4 base |1 - 2x| / t and tangential |F| / d = 4 base (1 - x) / t
        // are both at most 4 base / t.
        let pair_stiffness = 8.0 * self.base().abs() * inv_t;
        self.for_each_agent(x, culled, |i, candidates| {
            let p = x[i];
            let (mut sum, mut reached) = ([0.0; 3], 0usize);
            for &j in candidates {
                let Some((d, dist)) = reach(&self.attractors[j as usize], p, t2) else {
                    continue;
                };
                let s = along * (1.0 - dist * inv_t);
                for c in 0..3 {
                    sum[c] += s * d[c];
                }
                reached += 1;
            }
            for c in 0..3 {
                force[i][c] += sum[c];
            }
            if let Some(st) = st.as_deref_mut() {
                st[i] += reached as f64 * pair_stiffness;
            }
        });
    }
}

/// The vector from `p` to attractor `a` and its length, when `0 < length < threshold`
/// (`t2` = threshold squared).
#[inline(always)]
fn reach(a: &[f64; 3], p: [f64; 3], t2: f64) -> Option<([f64; 3], f64)> {
    let d = [a[0] - p[0], a[1] - p[1], a[2] - p[2]];
    let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    (d2 < t2 && d2 > 0.0).then(|| (d, d2.sqrt()))
}

impl Behaviour for SunAttraction {
    fn kind(&self) -> BehaviourKind {
        BehaviourKind::Steering
    }
    fn name(&self) -> &str {
        match self.response {
            SunResponse::Photophilic => "Photophilic",
            SunResponse::Photophobic => "Photophobic",
        }
    }
    fn describe(&self) -> String {
        format!(
            "{} (weight {}, strength {} kN, {} attractors)",
            self.name(),
            self.weight,
            self.strength_kn,
            self.attractors.len()
        )
    }
    fn mirrored(&self, plane_z_m: f64) -> Option<Box<dyn Behaviour>> {
        let mut m = self.clone();
        for a in &mut m.attractors {
            a[2] = 2.0 * plane_z_m - a[2];
        }
        Some(Box::new(m))
    }
    fn validate(&self, n: usize) -> Result<(), RelaxError> {
        for (k, a) in self.attractors.iter().enumerate() {
            for &c in a {
                check_finite("SunAttraction attractors", k, c)?;
            }
        }
        for (name, v, ok) in [
            (
                "strength_kn",
                self.strength_kn,
                self.strength_kn.is_finite(),
            ),
            (
                "threshold_m",
                self.threshold_m,
                self.threshold_m.is_finite() && self.threshold_m > 0.0,
            ),
            (
                "weight",
                self.weight,
                self.weight.is_finite() && self.weight >= 0.0,
            ),
        ] {
            if !ok {
                return Err(RelaxError::InvalidParameter {
                    name: format!("SunAttraction {name}"),
                    value: v,
                    reason: "strength finite, threshold_m > 0, weight >= 0".into(),
                });
            }
        }
        if let Some(ag) = &self.agents {
            for (k, v) in ag.iter().enumerate() {
                check_index("SunAttraction agents", k, *v, n)?;
            }
        }
        Ok(())
    }
    fn accumulate(&self, x: &[[f64; 3]], force: &mut [[f64; 3]], st: Option<&mut [f64]>) {
        self.accumulate_pairs(x, force, st, true);
    }
    fn add_tangent(&self, x: &[[f64; 3]], scale: f64, blocks: &mut [[f64; 6]]) -> bool {
        if !self.is_position_dependent() {
            return true;
        }
        // F = sign g(d) u, u = d / dist toward the attractor, g = base 4 x (1 - x), x = dist / t;
        // -dF/dp = sign (g'(dist) u u^T + g / dist (I - u u^T)), g' = 4 base (1 - 2 x) / t.
        let (t, t2) = (self.threshold_m, self.threshold_m.powi(2));
        let k = scale * self.sign() * 4.0 * self.base() / t;
        self.for_each_agent(x, true, |i, candidates| {
            let p = x[i];
            let b = &mut blocks[i];
            for &j in candidates {
                let Some((d, dist)) = reach(&self.attractors[j as usize], p, t2) else {
                    continue;
                };
                let x = dist / t;
                let (along, across) = (k * (1.0 - 2.0 * x), k * (1.0 - x));
                let m = (along - across) / (dist * dist);
                b[0] += m * d[0] * d[0] + across;
                b[1] += m * d[1] * d[1] + across;
                b[2] += m * d[2] * d[2] + across;
                b[3] += m * d[0] * d[1];
                b[4] += m * d[0] * d[2];
                b[5] += m * d[1] * d[2];
            }
        });
        true
    }
    fn is_position_dependent(&self) -> bool {
        !(self.weight == 0.0 || self.attractors.is_empty() || self.strength_kn == 0.0)
    }
}

/// How much of the parallel field an agent feels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Exposure {
    /// Every agent the same, whatever its orientation: a constant load (linear in the shape).
    #[default]
    Uniform,
    /// In proportion to the cosine of incidence on the shell's upper side at the agent,
    /// `max(0, n . s)`, as irradiance is: only lit agents move, and the force follows the shape.
    Lit,
}

/// A solar force field parallel to the sun's rays (the sun is far: every agent sees the same
/// direction). With `N` sun directions `s_j` (unit, toward the sun), agent `i` of tributary
/// area `A_i` (of the initial mesh; `A` the agents' total) gets
/// `F_i = sign x w x S x (A_i / A) x (1/N) sum_j e_ij s_j`,
/// `e_ij = 1` ([`Exposure::Uniform`]) or `max(0, n_i . s_j)` ([`Exposure::Lit`]) with `n_i` the
/// unit normal of the upper side at the agent's current position (the area-weighted mean of its
/// faces' normals, oriented up in the standing shell). For uniform exposure the forces add up
/// to `sign x w x S x` the mean sun direction: `S` is the total force at full weight (kN).
/// Photophilic (+1) pulls the agents toward the sun, photophobic (-1) pushes them away.
#[derive(Clone, Debug, PartialEq)]
pub struct SunRays {
    /// Unit vectors toward the sun, in the frame of the standing shell.
    pub directions: Vec<[f64; 3]>,
    /// Toward or away.
    pub response: SunResponse,
    /// S, kN.
    pub strength_kn: f64,
    /// w, dimensionless (>= 0).
    pub weight: f64,
    /// Uniform or by the cosine of incidence.
    pub exposure: Exposure,
    /// Tributary area per vertex of the mesh the behaviour acts on, m2.
    pub areas_m2: Vec<f64>,
    /// The faces (vertex indices), for the normals of lit exposure.
    pub faces: Vec<Vec<u32>>,
    /// Agent vertices; `None` = every vertex (fixed ones are ignored by the solvers).
    pub agents: Option<Vec<u32>>,
    /// +1 when `z` up is the upper side (the standing shell), -1 on the mirrored hanging form.
    pub upper_side: f64,
}

impl SunRays {
    fn sign(&self) -> f64 {
        match self.response {
            SunResponse::Photophilic => 1.0,
            SunResponse::Photophobic => -1.0,
        }
    }

    /// The agent vertices, without copying the list (the solvers call this every step).
    fn agent_indices(&self) -> impl Iterator<Item = usize> + '_ {
        let (listed, all): (&[u32], usize) = match &self.agents {
            Some(a) => (a, 0),
            None => (&[], self.areas_m2.len()),
        };
        listed.iter().map(|&i| i as usize).chain(0..all)
    }

    fn is_off(&self) -> bool {
        self.weight == 0.0 || self.strength_kn == 0.0 || self.directions.is_empty()
    }

    /// Unit upper-side normal per vertex at `x` (zero where no face touches a vertex).
    fn normals(&self, x: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let mut n = vec![[0.0; 3]; x.len()];
        for face in &self.faces {
            // Newell's vector area: exact for planar polygons, the mean plane otherwise.
            let mut a = [0.0; 3];
            for (k, &v) in face.iter().enumerate() {
                let p = x[v as usize];
                let q = x[face[(k + 1) % face.len()] as usize];
                a[0] += (p[1] - q[1]) * (p[2] + q[2]);
                a[1] += (p[2] - q[2]) * (p[0] + q[0]);
                a[2] += (p[0] - q[0]) * (p[1] + q[1]);
            }
            for &v in face {
                for c in 0..3 {
                    n[v as usize][c] += a[c];
                }
            }
        }
        for v in &mut n {
            let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if len > 0.0 {
                let s = if v[2] * self.upper_side < 0.0 {
                    -1.0
                } else {
                    1.0
                } / len;
                v.iter_mut().for_each(|c| *c *= s);
            }
        }
        n
    }
}

impl Behaviour for SunRays {
    fn kind(&self) -> BehaviourKind {
        BehaviourKind::Steering
    }
    fn name(&self) -> &str {
        match self.response {
            SunResponse::Photophilic => "Photophilic (sun rays)",
            SunResponse::Photophobic => "Photophobic (sun rays)",
        }
    }
    fn describe(&self) -> String {
        format!(
            "{} (weight {}, strength {} kN, {} sun directions)",
            self.name(),
            self.weight,
            self.strength_kn,
            self.directions.len()
        )
    }
    fn mirrored(&self, _plane_z_m: f64) -> Option<Box<dyn Behaviour>> {
        let mut m = self.clone();
        for d in &mut m.directions {
            d[2] = -d[2];
        }
        m.upper_side = -self.upper_side;
        Some(Box::new(m))
    }
    fn validate(&self, n: usize) -> Result<(), RelaxError> {
        if self.areas_m2.len() != n {
            return Err(RelaxError::LengthMismatch {
                what: "SunRays areas_m2 (one per vertex: link the mesh that Relax relaxes)".into(),
                expected: n,
                got: self.areas_m2.len(),
            });
        }
        for (k, d) in self.directions.iter().enumerate() {
            for &c in d {
                check_finite("SunRays directions", k, c)?;
            }
        }
        for (k, a) in self.areas_m2.iter().enumerate() {
            check_finite("SunRays areas_m2", k, *a)?;
        }
        for (name, v, ok) in [
            (
                "strength_kn",
                self.strength_kn,
                self.strength_kn.is_finite(),
            ),
            (
                "weight",
                self.weight,
                self.weight.is_finite() && self.weight >= 0.0,
            ),
        ] {
            if !ok {
                return Err(RelaxError::InvalidParameter {
                    name: format!("SunRays {name}"),
                    value: v,
                    reason: "strength finite, weight >= 0".into(),
                });
            }
        }
        for (f, face) in self.faces.iter().enumerate() {
            for (k, &v) in face.iter().enumerate() {
                check_index(&format!("SunRays faces[{f}]"), k, v, n)?;
            }
        }
        if let Some(ag) = &self.agents {
            for (k, v) in ag.iter().enumerate() {
                check_index("SunRays agents", k, *v, n)?;
            }
        }
        Ok(())
    }
    fn accumulate(&self, x: &[[f64; 3]], force: &mut [[f64; 3]], stiffness: Option<&mut [f64]>) {
        if self.is_off() {
            return;
        }
        let total: f64 = self.agent_indices().map(|i| self.areas_m2[i]).sum();
        if total <= 0.0 {
            return;
        }
        let per_area = self.sign() * self.weight * self.strength_kn / total;
        let per_sun = 1.0 / self.directions.len() as f64;
        let normals = (self.exposure == Exposure::Lit).then(|| self.normals(x));
        for i in self.agent_indices() {
            let scale = per_area * self.areas_m2[i] * per_sun;
            for d in &self.directions {
                let e = match &normals {
                    None => 1.0,
                    Some(n) => (n[i][0] * d[0] + n[i][1] * d[1] + n[i][2] * d[2]).max(0.0),
                };
                for c in 0..3 {
                    force[i][c] += scale * e * d[c];
                }
            }
        }
        if let (Some(st), true) = (stiffness, normals.is_some()) {
            // Turning an agent's normal by an angle t changes its force by at most |F| t; a
            // displacement u turns it by about u / h, h = sqrt(A_i) the agent's size.
            for i in self.agent_indices() {
                let a = self.areas_m2[i];
                if a > 0.0 {
                    st[i] += 2.0 * (per_area * a).abs() / a.sqrt();
                }
            }
        }
    }
    fn is_position_dependent(&self) -> bool {
        !self.is_off() && self.exposure == Exposure::Lit
    }
}
