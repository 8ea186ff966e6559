//! Flat (z = 0) meshing of a [`Footprint`] with quad, triangle, rhombus or hexagon cells.
//!
//! Method. All work happens in the footprint's local frame (u = span axis, v = long axis,
//! see [`crate::kernels::site::footprint`]), so grids follow the footprint's orientation.
//!
//! * Quad / Triangle: a tensor-product grid whose lines pass through every corner coordinate
//!   of the footprint (breakpoints closer than half a cell are dropped), each interval split
//!   into `max(1, round(len / h))` equal parts. A rectangle therefore gets exactly
//!   `round(span/h) x round(length/h)` cells (48 x 72 m at 2 m: 24 x 36), and rectilinear
//!   outlines (L, T, U shapes) are meshed by whole rectangles with no cut cells at all.
//!   `Divisions { along_span, along_length }` sets the target spacing to bbox/divisions
//!   (exact counts for a rectangle). Triangle splits every (possibly snapped) cell with the
//!   diagonal that maximises the smallest angle (rectangles: ties along the 0-2 diagonal,
//!   lower-left to upper-right in the local frame); clipped polygons get the max-min-angle
//!   triangulation (dynamic programme, up to 16 vertices).
//! * Rhombus: diamonds with diagonals along u and v (a quad grid rotated 45 deg for square
//!   cells); `EdgeLength(h)` gives diagonals of about h*sqrt(2) (edge ~h).
//! * Hexagon: pointy-top hexagons (two vertices on the local v axis); `EdgeLength(h)` gives
//!   regular hexagons of edge ~h, `Divisions` sets the number of columns across the span and
//!   rows along the length (then the hexagons are stretched to fit).
//!
//! Non-rectangular outlines: every lattice cell is clipped against the footprint
//! (Sutherland-Hodgman, footprint clipped by the convex cell), vertices are welded within
//! 1e-9 x size, vertices within that tolerance of the outline are projected exactly onto it.
//! Slivers are then removed by collapsing every edge shorter than `snap x h_min` (h_min = the
//! shortest nominal cell edge), always moving the lower-priority end (interior < boundary <
//! corner; boundary vertices only slide along their own footprint edge, corners never move).
//! The result is validated (every face CCW with positive area, every directed edge used once,
//! each undirected edge by at most two faces, triangulated area = footprint area); if the
//! collapse produced an invalid mesh the snap fraction is reduced (0.45, 0.3, 0.15, 0) and the
//! pure clipped mesh is the last resort (0.45 first: boundary-adjacent corner cuts shorter
//! than ~h/2 are what limit the triangle angles; on the tested pentagons the minimum angle is
//! then >= 18 deg for quads and triangles). The report gives the minimum interior angle.
//!
//! A collapse never leaves a vertex outside the footprint: a candidate mesh with a vertex
//! farther than the welding tolerance outside is rejected like an invalid one (the clipped
//! mesh, the last resort, is inside by construction). Slivers the outline itself forces (a
//! spike, consecutive vertices of a finely sampled curve) can remain; `min_angle_deg` reports
//! them.
//!
//! Limits: cost is O(cells x footprint corners). Footprint parts narrower than a cell can give
//! a cell whose clip is disconnected; that is detected and reported as an error naming the
//! narrowest part's width and the edge length it needs, or, when that size would exceed
//! `max_vertices`, saying so. A refused size names the vertex count of the whole grid.

use std::collections::HashMap;

use serde::Deserialize;
use thiserror::Error;

use crate::kernels::geometry::mesh::{tri_min_angle, Mesh, MeshError, MeshLimits};
use crate::kernels::site::footprint::{seg_dist, signed_area, Footprint, REL_TOL};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Pattern {
    Quad,
    Triangle,
    Hexagon,
    Rhombus,
}

#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Size {
    /// Target cell edge length, m.
    EdgeLength(f64),
    /// Cell counts across the span (local u) and along the length (local v).
    Divisions {
        along_span: usize,
        along_length: usize,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct MeshReport {
    pub mesh: Mesh,
    /// Smallest interior angle over all faces, degrees.
    pub min_angle_deg: f64,
    pub vertex_count: usize,
    pub face_count: usize,
    /// Sliver-collapse fraction of the cell size that was used (0 = none needed/possible).
    pub snap_fraction: f64,
    /// Faces the collapse could not make well shaped; `None` when every angle is at least
    /// [`SLIVER_ANGLE_DEG`].
    pub slivers: Option<Slivers>,
}

/// An interior angle under which a face counts as a sliver, degrees. Shell and plate elements
/// lose accuracy well before that (their error grows with 1 / sin of the smallest angle), and
/// the relaxation's tributary areas of such a face are near zero.
pub const SLIVER_ANGLE_DEG: f64 = 10.0;

/// The faces with an interior angle under [`SLIVER_ANGLE_DEG`].
#[derive(Clone, Debug, PartialEq)]
pub struct Slivers {
    pub count: usize,
    /// The face with the smallest angle.
    pub worst_face: usize,
    /// That face's centroid in the footprint plane (world x, y, m).
    pub worst_at: [f64; 2],
    /// Every vertex of that face lies on the outline: the outline itself forces it (a spike,
    /// consecutive corners of a finely sampled curve), so a smaller edge length does not
    /// remove it; simplifying the outline does.
    pub on_outline: bool,
}

impl std::fmt::Display for Slivers {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} face(s) have an angle under {SLIVER_ANGLE_DEG} deg; the worst, face {} at ({:.3}, {:.3}) m, ",
            self.count, self.worst_face, self.worst_at[0], self.worst_at[1]
        )?;
        if self.on_outline {
            write!(f, "has all its vertices on the outline, which forces it (a spike or closely spaced corners): simplify the outline there")
        } else {
            write!(
                f,
                "comes from the cell pattern: use a smaller edge length or cells closer to square"
            )
        }
    }
}

/// The sliver statement of a mesh from its faces' smallest angles; `corners(f)` gives face f's
/// corners in the footprint plane (world x, y) and `on_outline` whether a point lies on the
/// footprint's outline.
fn slivers(
    angles: &[f64],
    corners: impl Fn(usize) -> Vec<[f64; 2]>,
    on_outline: impl Fn([f64; 2]) -> bool,
) -> Option<Slivers> {
    let count = angles.iter().filter(|&&a| a < SLIVER_ANGLE_DEG).count();
    if count == 0 {
        return None;
    }
    let worst_face = (0..angles.len()).min_by(|&a, &b| angles[a].total_cmp(&angles[b]))?;
    let pts = corners(worst_face);
    let n = pts.len() as f64;
    let worst_at = pts
        .iter()
        .fold([0.0; 2], |c, p| [c[0] + p[0] / n, c[1] + p[1] / n]);
    Some(Slivers {
        count,
        worst_face,
        worst_at,
        on_outline: pts.iter().all(|&p| on_outline(p)),
    })
}

#[derive(Debug, Clone, PartialEq, Error)]
pub enum TopologyError {
    #[error("size: edge length {0} m is invalid; give a finite length > 0")]
    BadEdgeLength(f64),
    #[error("size: divisions must be at least 1 (got along_span = {along_span}, along_length = {along_length})")]
    BadDivisions {
        along_span: usize,
        along_length: usize,
    },
    #[error("requested mesh needs about {requested} vertices, more than the limit of {limit}; increase the edge length or raise the `max_vertices` param")]
    TooManyVertices { requested: usize, limit: usize },
    #[error("meshing failed: {0}")]
    Invalid(String),
    #[error(transparent)]
    Mesh(#[from] MeshError),
}

/// Mesh a footprint in the plane z = 0. See the module docs.
pub fn mesh_footprint(
    fp: &Footprint,
    pattern: Pattern,
    size: Size,
    limits: &MeshLimits,
) -> Result<MeshReport, TopologyError> {
    let local: Vec<[f64; 2]> = fp.corners.iter().map(|&c| fp.to_local(c)).collect();
    let (lo, hi) = bbox(&local);
    let (w, l) = (hi[0] - lo[0], hi[1] - lo[1]);
    // target spacing along u and v
    let (hu, hv) = match size {
        Size::EdgeLength(h) => {
            if !(h.is_finite() && h > 0.0) {
                return Err(TopologyError::BadEdgeLength(h));
            }
            match pattern {
                Pattern::Rhombus => (h * 2f64.sqrt(), h * 2f64.sqrt()),
                Pattern::Hexagon => (h * 3f64.sqrt(), 1.5 * h),
                _ => (h, h),
            }
        }
        Size::Divisions {
            along_span,
            along_length,
        } => {
            if along_span == 0 || along_length == 0 {
                return Err(TopologyError::BadDivisions {
                    along_span,
                    along_length,
                });
            }
            (w / along_span as f64, l / along_length as f64)
        }
    };
    let tol = REL_TOL * fp.size();
    let is_rect = local.len() == 4
        && local.iter().all(|p| {
            ((p[0] - lo[0]).abs() <= tol || (p[0] - hi[0]).abs() <= tol)
                && ((p[1] - lo[1]).abs() <= tol || (p[1] - hi[1]).abs() <= tol)
        });
    let limit_err = |requested: f64| TopologyError::TooManyVertices {
        requested: requested as usize,
        limit: limits.max_vertices,
    };
    match pattern {
        Pattern::Quad | Pattern::Triangle => {
            // The grid has (lines along u) x (lines along v) vertices: when one axis alone is
            // refused, the estimate is still the product of both counts.
            let grid_estimate = ((w / hu).round() + 1.0) * ((l / hv).round() + 1.0);
            let us = breakpoints(&local, 0, lo[0], hi[0], hu, limits.max_vertices)
                .ok_or_else(|| limit_err(grid_estimate))?;
            let vs = breakpoints(&local, 1, lo[1], hi[1], hv, limits.max_vertices)
                .ok_or_else(|| limit_err(grid_estimate))?;
            let requested = us.len() as f64 * vs.len() as f64;
            if requested > limits.max_vertices as f64 {
                return Err(limit_err(requested));
            }
            if is_rect {
                return Ok(structured(fp, &us, &vs, pattern == Pattern::Triangle));
            }
            let lat = Lattice::Tensor { us, vs };
            general(fp, &local, &lat, pattern == Pattern::Triangle, limits)
                .map_err(|e| advise(e, &local, hu.min(hv), requested, limits))
        }
        Pattern::Rhombus => {
            let nx = (w / hu).round().max(1.0);
            let ny = (l / hv).round().max(1.0);
            let requested = (2.0 * nx + 3.0) * (2.0 * ny + 3.0) / 2.0;
            if requested > limits.max_vertices as f64 {
                return Err(limit_err(requested));
            }
            let (nx, ny) = (nx as i64, ny as i64);
            let lat = Lattice::Rhombus {
                o: lo,
                su: w / nx as f64 / 2.0,
                sv: l / ny as f64 / 2.0,
                nx,
                ny,
            };
            general(fp, &local, &lat, false, limits)
                .map_err(|e| advise(e, &local, hu.min(hv), requested, limits))
        }
        Pattern::Hexagon => {
            let nx = (w / hu).round().max(1.0);
            let ny = (l / hv).round().max(1.0);
            let requested = 2.0 * (nx + 3.0) * (ny + 3.0);
            if requested > limits.max_vertices as f64 {
                return Err(limit_err(requested));
            }
            let (nx, ny) = (nx as i64, ny as i64);
            let lat = Lattice::Hex {
                o: lo,
                su: w / nx as f64 / 2.0,
                sv: l / ny as f64 / 3.0,
                nx,
                ny,
            };
            general(fp, &local, &lat, false, limits)
                .map_err(|e| advise(e, &local, hu.min(hv), requested, limits))
        }
    }
}

/// Narrowest part of the outline (m): the smallest distance from a corner to an edge not
/// touching it (a slit's width, a neck's waist).
fn narrowest(local: &[[f64; 2]]) -> f64 {
    let n = local.len();
    let mut w = f64::INFINITY;
    for c in 0..n {
        for e in 0..n {
            if e == c || (e + 1) % n == c {
                continue;
            }
            w = w.min(seg_dist(local[c], local[e], local[(e + 1) % n]).0);
        }
    }
    w
}

/// A meshing failure's advice: the edge length that resolves the narrowest part (half its
/// width) and the vertices that needs; when that is over `max_vertices` the advice says so
/// instead of suggesting a size the limit would refuse.
fn advise(
    e: TopologyError,
    local: &[[f64; 2]],
    spacing_m: f64,
    requested: f64,
    limits: &MeshLimits,
) -> TopologyError {
    match e {
        TopologyError::Invalid(why) => {
            let h = 0.5 * narrowest(local);
            let needed = requested * (spacing_m / h).powi(2);
            TopologyError::Invalid(if needed > limits.max_vertices as f64 {
                format!(
                    "{why}; the narrowest part of the footprint is {:.3e} m wide, and cells of half that need about {needed:.2e} vertices, more than max_vertices = {}: widen or remove the narrow part of the footprint, or raise max_vertices",
                    2.0 * h,
                    limits.max_vertices
                )
            } else {
                format!(
                    "{why}; the narrowest part of the footprint is {:.3e} m wide: try an edge length of at most {h:.3e} m (about {needed:.2e} vertices)",
                    2.0 * h
                )
            })
        }
        e => e,
    }
}

/// `Err` naming the first vertex (local frame) farther than the welding tolerance outside the
/// footprint: a collapse may slide a boundary vertex past a corner.
fn inside_footprint(fp: &Footprint, pts: &[[f64; 2]]) -> Result<(), String> {
    match pts.iter().position(|&p| !fp.contains(fp.to_world(p))) {
        Some(i) => Err(format!(
            "vertex {i} lies {:.3e} m outside the footprint",
            fp.distance_to_boundary(fp.to_world(pts[i]))
        )),
        None => Ok(()),
    }
}

fn bbox(p: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for q in p {
        for k in 0..2 {
            lo[k] = lo[k].min(q[k]);
            hi[k] = hi[k].max(q[k]);
        }
    }
    (lo, hi)
}

/// Grid line coordinates along axis `k`: through every corner coordinate (dropping those
/// closer than h/2 to a kept one), intervals split evenly at spacing ~h. `None` if the count
/// exceeds `max` (checked before allocating).
fn breakpoints(
    local: &[[f64; 2]],
    k: usize,
    lo: f64,
    hi: f64,
    h: f64,
    max: usize,
) -> Option<Vec<f64>> {
    let mut cs: Vec<f64> = local.iter().map(|p| p[k]).collect();
    cs.sort_by(f64::total_cmp);
    let mut b = vec![lo];
    for &c in &cs {
        if c - b[b.len() - 1] >= 0.5 * h && hi - c >= 0.5 * h {
            b.push(c);
        }
    }
    b.push(hi);
    let counts: Vec<f64> = b
        .windows(2)
        .map(|w| ((w[1] - w[0]) / h).round().max(1.0))
        .collect();
    let total: f64 = counts.iter().sum::<f64>() + 1.0;
    if total > max as f64 {
        return None;
    }
    let mut out = Vec::with_capacity(total as usize);
    for (w, &n) in b.windows(2).zip(&counts) {
        let n = n as usize;
        for i in 0..n {
            out.push(if i == 0 {
                w[0]
            } else {
                w[0] + (w[1] - w[0]) * (i as f64 / n as f64)
            });
        }
    }
    out.push(hi);
    Some(out)
}

/// Structured grid on a rectangle (fast path, no clipping).
fn structured(fp: &Footprint, us: &[f64], vs: &[f64], tri: bool) -> MeshReport {
    let (nu, nv) = (us.len(), vs.len());
    let mut vertices = Vec::with_capacity(nu * nv);
    for &v in vs {
        for &u in us {
            let p = fp.to_world([u, v]);
            vertices.push([p[0], p[1], 0.0]);
        }
    }
    let (cx, cy) = (nu - 1, nv - 1);
    let nf = cx * cy * if tri { 2 } else { 1 };
    let mut offsets = Vec::with_capacity(nf + 1);
    let mut indices = Vec::with_capacity(cx * cy * if tri { 6 } else { 4 });
    offsets.push(0u32);
    let mut angles = Vec::with_capacity(nf);
    for j in 0..cy {
        for i in 0..cx {
            let a = (j * nu + i) as u32;
            let b = a + 1;
            let c = b + nu as u32;
            let d = a + nu as u32;
            if tri {
                let (du, dv) = (us[i + 1] - us[i], vs[j + 1] - vs[j]);
                let angle = (du.min(dv) / du.max(dv)).atan().to_degrees();
                angles.extend([angle, angle]);
                // Both diagonals have equal length in a rectangle: tie rule = diagonal a-c.
                indices.extend_from_slice(&[a, b, c]);
                offsets.push(indices.len() as u32);
                indices.extend_from_slice(&[c, d, a]);
                offsets.push(indices.len() as u32);
            } else {
                indices.extend_from_slice(&[a, b, c, d]);
                offsets.push(indices.len() as u32);
                angles.push(90.0);
            }
        }
    }
    let min_angle = angles.iter().copied().fold(90.0f64, f64::min);
    let mesh = Mesh::from_parts_unchecked(vertices, offsets, indices);
    let corners = |f: usize| {
        let v = &mesh.vertices;
        mesh.face(f)
            .iter()
            .map(|&i| [v[i as usize][0], v[i as usize][1]])
            .collect()
    };
    MeshReport {
        slivers: slivers(&angles, corners, |_| false),
        vertex_count: mesh.vertex_count(),
        face_count: mesh.face_count(),
        mesh,
        min_angle_deg: min_angle,
        snap_fraction: 0.0,
    }
}

enum Lattice {
    Tensor {
        us: Vec<f64>,
        vs: Vec<f64>,
    },
    Rhombus {
        o: [f64; 2],
        su: f64,
        sv: f64,
        nx: i64,
        ny: i64,
    },
    Hex {
        o: [f64; 2],
        su: f64,
        sv: f64,
        nx: i64,
        ny: i64,
    },
}

impl Lattice {
    /// Shortest nominal cell edge, m.
    fn h_min(&self) -> f64 {
        match self {
            Lattice::Tensor { us, vs } => us
                .windows(2)
                .chain(vs.windows(2))
                .map(|w| w[1] - w[0])
                .fold(f64::INFINITY, f64::min),
            Lattice::Rhombus { su, sv, .. } => su.hypot(*sv),
            Lattice::Hex { su, sv, .. } => (2.0 * sv).min(su.hypot(*sv)),
        }
    }

    /// Every cell as CCW local polygon; cells are generated in a fixed order.
    fn for_each_cell(&self, mut f: impl FnMut(&[[f64; 2]])) {
        match self {
            Lattice::Tensor { us, vs } => {
                for j in 0..vs.len() - 1 {
                    for i in 0..us.len() - 1 {
                        f(&[
                            [us[i], vs[j]],
                            [us[i + 1], vs[j]],
                            [us[i + 1], vs[j + 1]],
                            [us[i], vs[j + 1]],
                        ]);
                    }
                }
            }
            Lattice::Rhombus { o, su, sv, nx, ny } => {
                let p = |i: i64, j: i64| [o[0] + i as f64 * su, o[1] + j as f64 * sv];
                for j in -1..=2 * ny + 1 {
                    for i in -1..=2 * nx + 1 {
                        if (i + j).rem_euclid(2) == 1 {
                            f(&[p(i, j - 1), p(i + 1, j), p(i, j + 1), p(i - 1, j)]);
                        }
                    }
                }
            }
            Lattice::Hex { o, su, sv, nx, ny } => {
                let p = |i: i64, j: i64| [o[0] + i as f64 * su, o[1] + j as f64 * sv];
                for r in -1..=ny + 1 {
                    for c in -1..=nx + 1 {
                        let (cu, cv) = (2 * c + r.rem_euclid(2), 3 * r);
                        f(&[
                            p(cu, cv - 2),
                            p(cu + 1, cv - 1),
                            p(cu + 1, cv + 1),
                            p(cu, cv + 2),
                            p(cu - 1, cv + 1),
                            p(cu - 1, cv - 1),
                        ]);
                    }
                }
            }
        }
    }
}

/// Sutherland-Hodgman: clip `subject` (any simple polygon) by convex CCW `cell`.
fn clip(subject: &[[f64; 2]], cell: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = subject.to_vec();
    let m = cell.len();
    for k in 0..m {
        if out.is_empty() {
            break;
        }
        let (a, b) = (cell[k], cell[(k + 1) % m]);
        let e = [b[0] - a[0], b[1] - a[1]];
        let side = |p: [f64; 2]| e[0] * (p[1] - a[1]) - e[1] * (p[0] - a[0]);
        let input = std::mem::take(&mut out);
        let n = input.len();
        for i in 0..n {
            let p = input[(i + n - 1) % n];
            let q = input[i];
            let (dp, dq) = (side(p), side(q));
            if dq >= 0.0 {
                if dp < 0.0 {
                    let t = dp / (dp - dq);
                    out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
                }
                out.push(q);
            } else if dp >= 0.0 {
                let t = dp / (dp - dq);
                out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
            }
        }
    }
    out
}

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
enum Class {
    Interior,
    /// On footprint edge `e` (edge e runs from corner e to e+1).
    Boundary(usize),
    Corner(usize),
}

fn rank(c: Class) -> u8 {
    match c {
        Class::Interior => 0,
        Class::Boundary(_) => 1,
        Class::Corner(_) => 2,
    }
}

struct Welder {
    tol: f64,
    bucket: f64,
    map: HashMap<(i64, i64), Vec<u32>>,
    pts: Vec<[f64; 2]>,
}

impl Welder {
    fn key(&self, p: [f64; 2]) -> (i64, i64) {
        (
            (p[0] / self.bucket).floor() as i64,
            (p[1] / self.bucket).floor() as i64,
        )
    }

    fn id(&mut self, p: [f64; 2]) -> u32 {
        let (kx, ky) = self.key(p);
        let mut best: Option<u32> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                if let Some(v) = self.map.get(&(kx + dx, ky + dy)) {
                    for &i in v {
                        let q = self.pts[i as usize];
                        if (q[0] - p[0]).abs() <= self.tol
                            && (q[1] - p[1]).abs() <= self.tol
                            && best.is_none_or(|b| i < b)
                        {
                            best = Some(i);
                        }
                    }
                }
            }
        }
        if let Some(b) = best {
            return b;
        }
        let id = self.pts.len() as u32;
        self.pts.push(p);
        self.map.entry((kx, ky)).or_default().push(id);
        id
    }
}

fn poly_area(pts: &[[f64; 2]], f: &[u32]) -> f64 {
    let v: Vec<[f64; 2]> = f.iter().map(|&i| pts[i as usize]).collect();
    signed_area(&v)
}

/// Remove cyclic consecutive duplicates; split at repeated vertices into simple loops.
fn clean_face(f: &[u32]) -> Vec<Vec<u32>> {
    let mut g: Vec<u32> = Vec::with_capacity(f.len());
    for &i in f {
        if g.last() != Some(&i) {
            g.push(i);
        }
    }
    while g.len() > 1 && g.first() == g.last() {
        g.pop();
    }
    let mut loops = Vec::new();
    let mut path: Vec<u32> = Vec::with_capacity(g.len());
    for &i in &g {
        if let Some(pos) = path.iter().position(|&x| x == i) {
            let lp: Vec<u32> = path.drain(pos + 1..).collect();
            if lp.len() >= 2 {
                let mut l = vec![i];
                l.extend(lp);
                loops.push(l);
            }
        } else {
            path.push(i);
        }
    }
    loops.push(path);
    loops.retain(|l| l.len() >= 3);
    loops
}

fn general(
    fp: &Footprint,
    local: &[[f64; 2]],
    lat: &Lattice,
    tri: bool,
    limits: &MeshLimits,
) -> Result<MeshReport, TopologyError> {
    let size = fp.size();
    let tol = REL_TOL * size;
    let (lo, hi) = bbox(local);
    let mut welder = Welder {
        tol,
        bucket: 4.0 * tol,
        map: HashMap::new(),
        pts: Vec::new(),
    };
    let h_min = lat.h_min();
    let min_area = 1e-12 * h_min * h_min;
    let mut faces: Vec<Vec<u32>> = Vec::new();
    let mut over = false;
    lat.for_each_cell(|cell| {
        if over {
            return;
        }
        let (clo, chi) = bbox(cell);
        if clo[0] >= hi[0] || chi[0] <= lo[0] || clo[1] >= hi[1] || chi[1] <= lo[1] {
            return;
        }
        let piece = clip(local, cell);
        if piece.len() < 3 || signed_area(&piece) <= min_area {
            return;
        }
        let ids: Vec<u32> = piece.iter().map(|&p| welder.id(p)).collect();
        if welder.pts.len() > limits.max_vertices {
            over = true;
            return;
        }
        faces.extend(clean_face(&ids));
    });
    if over {
        return Err(TopologyError::TooManyVertices {
            requested: welder.pts.len(),
            limit: limits.max_vertices,
        });
    }
    let mut pts = welder.pts;
    // classify and project onto the outline
    let n = local.len();
    let mut class = vec![Class::Interior; pts.len()];
    for (i, p) in pts.iter_mut().enumerate() {
        if let Some(c) = (0..n).find(|&c| {
            let q = local[c];
            (q[0] - p[0]).abs() <= tol && (q[1] - p[1]).abs() <= tol
        }) {
            *p = local[c];
            class[i] = Class::Corner(c);
            continue;
        }
        let mut best = (f64::INFINITY, 0, *p);
        for e in 0..n {
            let (d, q) = seg_dist(*p, local[e], local[(e + 1) % n]);
            if d < best.0 {
                best = (d, e, q);
            }
        }
        if best.0 <= tol {
            *p = best.2;
            class[i] = Class::Boundary(best.1);
        }
    }
    let target_area = signed_area(local);
    let mut last_err = String::new();
    for &snap in &[0.45, 0.3, 0.15, 0.0] {
        let (vp, fs) = collapse(&pts, &class, &faces, snap * h_min, n, min_area);
        let fs = if tri { triangulate(&vp, &fs) } else { fs };
        match validate(&vp, &fs, target_area, min_area).and_then(|()| inside_footprint(fp, &vp)) {
            Ok(()) => {
                let angles: Vec<f64> = fs.iter().map(|f| min_interior_angle(&vp, f)).collect();
                let min_angle = angles.iter().copied().fold(180.0f64, f64::min);
                let plan: Vec<[f64; 2]> = vp.iter().map(|&p| fp.to_world(p)).collect();
                let corners = |f: usize| fs[f].iter().map(|&i| plan[i as usize]).collect();
                let slivers = slivers(&angles, corners, |p| fp.distance_to_boundary(p) <= tol);
                let vertices: Vec<[f64; 3]> = plan.iter().map(|w| [w[0], w[1], 0.0]).collect();
                let mesh = Mesh::new_limited(vertices, &fs, limits)?;
                return Ok(MeshReport {
                    slivers,
                    vertex_count: mesh.vertex_count(),
                    face_count: mesh.face_count(),
                    mesh,
                    min_angle_deg: min_angle,
                    snap_fraction: snap,
                });
            }
            Err(e) => last_err = format!("{e} (snap fraction {snap})"),
        }
    }
    Err(TopologyError::Invalid(last_err))
}

fn find(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        let g = parent[parent[i as usize] as usize];
        parent[i as usize] = g;
        i = g;
    }
    i
}

/// Collapse short edges (see module docs). Returns compacted vertices and faces.
fn collapse(
    pts: &[[f64; 2]],
    class: &[Class],
    faces: &[Vec<u32>],
    len: f64,
    ncorners: usize,
    min_area: f64,
) -> (Vec<[f64; 2]>, Vec<Vec<u32>>) {
    let mut parent: Vec<u32> = (0..pts.len() as u32).collect();
    if len > 0.0 {
        let mut cand: Vec<(f64, u32, u32)> = Vec::new();
        for f in faces {
            for k in 0..f.len() {
                let (a, b) = (f[k], f[(k + 1) % f.len()]);
                let d = crate::kernels::site::footprint::dist(pts[a as usize], pts[b as usize]);
                if d < len {
                    cand.push((d, a.min(b), a.max(b)));
                }
            }
        }
        cand.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
        cand.dedup();
        for (_, a, b) in cand {
            let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
            if ra == rb {
                continue;
            }
            let (ca, cb) = (class[ra as usize], class[rb as usize]);
            if crate::kernels::site::footprint::dist(pts[ra as usize], pts[rb as usize]) >= len {
                continue;
            }
            // winner keeps its position
            let on_edge_of_corner = |e: usize, c: usize| e == c || (e + 1) % ncorners == c;
            let winner = match (ca, cb) {
                (Class::Interior, Class::Interior) => None,
                (Class::Corner(_), Class::Corner(_)) => None,
                (Class::Boundary(e1), Class::Boundary(e2)) => {
                    if e1 == e2 {
                        Some(ra.min(rb))
                    } else {
                        None
                    }
                }
                (Class::Corner(c), Class::Boundary(e)) => on_edge_of_corner(e, c).then_some(ra),
                (Class::Boundary(e), Class::Corner(c)) => on_edge_of_corner(e, c).then_some(rb),
                _ => Some(if rank(ca) > rank(cb) { ra } else { rb }),
            };
            if let Some(wi) = winner {
                let lo = if wi == ra { rb } else { ra };
                parent[lo as usize] = wi;
            }
        }
    }
    // compact
    let mut new_id = vec![u32::MAX; pts.len()];
    let mut vp = Vec::new();
    let mut fs = Vec::with_capacity(faces.len());
    for f in faces {
        let mapped: Vec<u32> = f.iter().map(|&i| find(&mut parent, i)).collect();
        for lp in clean_face(&mapped) {
            if poly_area(pts, &lp) <= min_area {
                continue;
            }
            let g: Vec<u32> = lp
                .iter()
                .map(|&i| {
                    if new_id[i as usize] == u32::MAX {
                        new_id[i as usize] = vp.len() as u32;
                        vp.push(pts[i as usize]);
                    }
                    new_id[i as usize]
                })
                .collect();
            fs.push(g);
        }
    }
    (vp, fs)
}

fn triangulate(pts: &[[f64; 2]], faces: &[Vec<u32>]) -> Vec<Vec<u32>> {
    let mut out = Vec::with_capacity(faces.len() * 2);
    for f in faces {
        match f.len() {
            3 => out.push(f.clone()),
            4 => {
                // Choose the diagonal that maximises the smallest angle (clipped quads can be
                // very unequal); exact ties (rectangles) keep diagonal 0-2.
                let p = |k: usize| pts[f[k] as usize];
                let q = |a: usize, b: usize, c: usize| {
                    if signed_area(&[p(a), p(b), p(c)]) <= 0.0 {
                        -1.0
                    } else {
                        tri_min_angle(p(a), p(b), p(c))
                    }
                };
                let s02 = q(0, 1, 2).min(q(2, 3, 0));
                let s13 = q(1, 2, 3).min(q(3, 0, 1));
                if s13 > s02 {
                    out.push(vec![f[1], f[2], f[3]]);
                    out.push(vec![f[3], f[0], f[1]]);
                } else {
                    out.push(vec![f[0], f[1], f[2]]);
                    out.push(vec![f[2], f[3], f[0]]);
                }
            }
            _ => {
                let lp: Vec<[f64; 2]> = f.iter().map(|&i| pts[i as usize]).collect();
                for [a, b, c] in crate::kernels::geometry::mesh::triangulate_polygon(&lp) {
                    out.push(vec![f[a], f[b], f[c]]);
                }
            }
        }
    }
    out
}

fn validate(
    pts: &[[f64; 2]],
    faces: &[Vec<u32>],
    target_area: f64,
    min_area: f64,
) -> Result<(), String> {
    let mut directed: Vec<(u32, u32)> = Vec::new();
    let mut total = 0.0;
    for (fi, f) in faces.iter().enumerate() {
        let a = poly_area(pts, f);
        if a <= min_area {
            return Err(format!("face {fi} is inverted or degenerate (area {a})"));
        }
        // simple polygon check through triangulation: all ears positive and summing to a
        if f.len() > 3 {
            let lp: Vec<[f64; 2]> = f.iter().map(|&i| pts[i as usize]).collect();
            let mut s = 0.0;
            for [x, y, z] in crate::kernels::geometry::mesh::ear_clip(&lp) {
                let t = signed_area(&[lp[x], lp[y], lp[z]]);
                if t <= 0.0 {
                    return Err(format!("face {fi} is not a simple polygon"));
                }
                s += t;
            }
            if (s - a).abs() > 1e-9 * a {
                return Err(format!("face {fi} is self-overlapping"));
            }
        }
        total += a;
        for k in 0..f.len() {
            directed.push((f[k], f[(k + 1) % f.len()]));
        }
    }
    if (total - target_area).abs() > 1e-9 * target_area {
        return Err(format!(
            "mesh area {total} m^2 differs from footprint area {target_area} m^2"
        ));
    }
    directed.sort_unstable();
    if let Some(w) = directed.windows(2).find(|w| w[0] == w[1]) {
        return Err(format!(
            "edge {}->{} is used twice in the same direction (non-manifold or flipped)",
            w[0].0, w[0].1
        ));
    }
    Ok(())
}

/// Smallest interior angle of a CCW polygon, degrees.
pub(crate) fn min_interior_angle(pts: &[[f64; 2]], f: &[u32]) -> f64 {
    let n = f.len();
    let mut m = 360.0f64;
    for k in 0..n {
        let a = pts[f[(k + n - 1) % n] as usize];
        let b = pts[f[k] as usize];
        let c = pts[f[(k + 1) % n] as usize];
        let u = [c[0] - b[0], c[1] - b[1]];
        let v = [a[0] - b[0], a[1] - b[1]];
        let ang = (u[0] * v[1] - u[1] * v[0])
            .atan2(u[0] * v[0] + u[1] * v[1])
            .to_degrees()
            .rem_euclid(360.0);
        m = m.min(ang);
    }
    m
}

#[cfg(test)]
mod tests;
