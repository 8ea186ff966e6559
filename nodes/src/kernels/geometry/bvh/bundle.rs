//! Parallel rays: one direction cast from each of many origins (a sky patch's direction from
//! every grid point, a gather direction from every point under a shell).
//!
//! For one direction `d` the traced origins are binned by their orthographic projection on the
//! plane normal to `d`, in a 2-D grid of about one cell per origin. A ray along `d` stays at its
//! origin's projection, so each triangle, projected once and padded, is tested (with the tree's
//! own ray-triangle test) only from the origins in the cells its padded rectangle touches, and
//! of those only from the ones inside its widened projection and in front of it. This costs one
//! projection per triangle and direction, against the tree's traversal per ray or the fan's
//! ([`super::RayFan`]) central projection per triangle and origin.
//!
//! The padding holds every triangle the exact test can hit: a hit's barycentric coordinates,
//! rounding included, lie within a margin `eps` of the triangle's (the test's tolerance and a
//! bound of its rounding relative to the determinant), and the rectangle is that of the
//! widened triangle, plus the rounding of the projections. A triangle seen so nearly edge-on
//! that the rounding may decide the test is tested from every origin. The answers are therefore
//! the tree's: the same any-hit booleans, the same closest distances, and, the candidates
//! being tested in the tree's triangle order, an exact tie names the triangle the fan and the
//! light buffer name.

use nalgebra::Vector3;

use super::{intersect, l1, Bvh, EDGE_TOL};
use crate::kernels::geometry::buckets::Buckets;

/// Per triangle, what binning needs in every direction.
#[derive(Clone, Copy, Debug)]
struct Prep {
    /// `e1 x e2`: the test's determinant is `d . normal` up to the sign.
    normal: Vector3<f64>,
    /// `|e1|_1 |e2|_1`: the scale of the determinant's rounding.
    e1e2: f64,
    /// Per unit `|d|_1`, a bound of the rounding of the test's barycentric numerators from any
    /// of the origins.
    noise: f64,
    /// A bound of the rounding of the projections of the triangle, and of the ray's drift off
    /// its origin's projection (the frame is normal to `d` only to rounding), m.
    rounding: f64,
}

/// A set of origins, and the triangles of a [`Bvh`] prepared for tracing parallel rays from
/// them ([`Bundle`]); shared by the threads.
#[derive(Clone, Debug)]
pub struct ParallelRays<'a> {
    bvh: &'a Bvh,
    origins: Vec<[f64; 3]>,
    prep: Vec<Prep>,
}

/// How many cells per origin the grid on the projection plane has (square cells).
const CELLS_PER_ORIGIN: f64 = 1.0;
/// The most cells along a grid axis.
const MAX_CELLS_AXIS: usize = 2048;

impl<'a> ParallelRays<'a> {
    /// For rays from `origins` (finite; a non-finite origin's rays hit nothing) into `bvh`.
    pub fn new(bvh: &'a Bvh, origins: Vec<[f64; 3]>) -> ParallelRays<'a> {
        let o_l1 = origins
            .iter()
            .filter(|o| o.iter().all(|x| x.is_finite()))
            .map(|o| o[0].abs() + o[1].abs() + o[2].abs())
            .fold(0.0, f64::max);
        let eps = f64::EPSILON;
        let prep = bvh
            .tris
            .iter()
            .map(|t| {
                let (l1e1, l1e2, l1v) = (l1(&t.e1), l1(&t.e2), l1(&t.v0));
                // `s` = origin less the first corner, as in the test.
                let s = o_l1 + l1v;
                Prep {
                    normal: t.e1.cross(&t.e2),
                    e1e2: l1e1 * l1e2,
                    noise: 16.0 * eps * (s * (l1e1 + l1e2) + l1e1 * l1e2),
                    rounding: 64.0 * eps * (2.0 * s + 2.0 * (l1e1 + l1e2)),
                }
            })
            .collect();
        ParallelRays { bvh, origins, prep }
    }

    /// A tracer of its own (one per thread).
    pub fn bundle(&self) -> Bundle<'_> {
        Bundle {
            rays: self,
            bins: Bins::default(),
            limit: Vec::new(),
            done: Vec::new(),
            best: Vec::new(),
        }
    }
}

/// Traces one direction from every origin of its [`ParallelRays`] at a time (one per thread:
/// it holds the per-direction state).
pub struct Bundle<'a> {
    rays: &'a ParallelRays<'a>,
    bins: Bins,
    /// Per origin: its ray's length limit, then the closest hit so far (NaN: not traced).
    limit: Vec<f64>,
    /// Per origin: nothing more to find (hit, or not traced).
    done: Vec<bool>,
    /// Per origin: its closest triangle so far (`u32::MAX`: none).
    best: Vec<u32>,
}

/// The traced origins binned by their projection on the plane normal to one direction.
#[derive(Default)]
struct Bins {
    /// The plane's frame, and the unit direction normal to it.
    frame: [[f64; 3]; 2],
    unit: [f64; 3],
    /// The window (the traced origins' projections), lower and upper corner.
    lo: [f64; 2],
    hi: [f64; 2],
    /// Cells along each axis, and the inverse of their side.
    n: [usize; 2],
    inv: f64,
    /// Per cell (row-major), its traced origins, ascending.
    cells: Buckets,
    /// Per origin, its projection on the plane and its depth along the unit direction.
    at: Vec<[f64; 3]>,
}

/// An orthonormal pair normal to the unit `n` (Duff et al. 2017, "Building an orthonormal basis,
/// revisited", J. Computer Graphics Techniques 6(1)).
fn frame(n: [f64; 3]) -> [[f64; 3]; 2] {
    let sign = 1f64.copysign(n[2]);
    let a = -1.0 / (sign + n[2]);
    let b = n[0] * n[1] * a;
    [
        [1.0 + sign * n[0] * n[0] * a, sign * b, -sign * n[0]],
        [b, sign + n[1] * n[1] * a, -n[1]],
    ]
}

#[inline]
fn dot(b: &[f64; 3], v: [f64; 3]) -> f64 {
    b[0] * v[0] + b[1] * v[1] + b[2] * v[2]
}

impl Bins {
    /// Monotone in `x`, so a point inside a rectangle has its cell inside the rectangle's.
    #[inline]
    fn index(&self, x: f64, axis: usize) -> usize {
        cell_index(x, self.lo[axis], self.inv, self.n[axis])
    }

    /// Bins the origins whose `limit` is not NaN, seen along the unit `u`; false when there
    /// are none.
    fn fill(&mut self, origins: &[[f64; 3]], limit: &[f64], u: [f64; 3]) -> bool {
        self.frame = frame(u);
        self.unit = u;
        let [b1, b2] = self.frame;
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        let mut traced = 0usize;
        for (o, l) in origins.iter().zip(limit) {
            if !l.is_nan() {
                let p = [dot(&b1, *o), dot(&b2, *o)];
                for k in 0..2 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
                traced += 1;
            }
        }
        if traced == 0 {
            return false;
        }
        let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
        let cell = (w * h / (CELLS_PER_ORIGIN * traced as f64))
            .sqrt()
            .max(w.max(h) / (MAX_CELLS_AXIS - 1) as f64);
        (self.lo, self.hi) = (lo, hi);
        if cell > 0.0 && cell.is_finite() {
            let n = |e: f64| ((e / cell) as usize + 1).min(MAX_CELLS_AXIS);
            self.n = [n(w), n(h)];
            self.inv = 1.0 / cell;
        } else {
            self.n = [1, 1];
            self.inv = 0.0;
        }
        self.at.clear();
        self.at.extend(
            origins
                .iter()
                .map(|o| [dot(&b1, *o), dot(&b2, *o), dot(&u, *o)]),
        );
        let (at, lo, inv, n) = (&self.at, self.lo, self.inv, self.n);
        self.cells.fill(n[0] * n[1], || {
            at.iter()
                .zip(limit)
                .enumerate()
                .filter(|(_, (_, l))| !l.is_nan())
                .map(move |(p, (&[x, y, _], _))| {
                    let c =
                        cell_index(y, lo[1], inv, n[1]) * n[0] + cell_index(x, lo[0], inv, n[0]);
                    (p as u32, c)
                })
        });
        true
    }
}

/// The cell along an axis from `lo` with `n` cells of side `1 / inv` that holds `x` (clamped).
#[inline]
fn cell_index(x: f64, lo: f64, inv: f64, n: usize) -> usize {
    (((x - lo) * inv).max(0.0) as usize).min(n - 1)
}

/// Every (triangle, origin) pair whose projections may meet, triangle by triangle in the tree's
/// order: `visit(k, p)`.
fn sweep(rays: &ParallelRays, bins: &Bins, d: [f64; 3], mut visit: impl FnMut(usize, usize)) {
    let [b1, b2] = bins.frame;
    let d_l1 = d[0].abs() + d[1].abs() + d[2].abs();
    let eps = f64::EPSILON;
    let [nx, ny] = bins.n;
    for (k, (t, p)) in rays.bvh.tris.iter().zip(&rays.prep).enumerate() {
        let det = (d[0] * p.normal.x + d[1] * p.normal.y + d[2] * p.normal.z).abs();
        // The rounding of this determinant and of the test's.
        let det_err = 8.0 * eps * d_l1 * p.e1e2;
        let noise = d_l1 * p.noise;
        let a = det - det_err;
        let mut r = [0, nx - 1, 0, ny - 1];
        // Seen edge-on, only the rounding can decide, wherever the origin: every origin is
        // visited. Else those a hit can be near, in the plane and in depth.
        let mut near: Option<Near> = None;
        if a > 1e3 * (noise + det_err) {
            // The exact barycentric coordinates of a hit lie within `margin` of the triangle.
            let margin = EDGE_TOL + 4.0 * eps + 4.0 * (noise + det_err) / a;
            let mut outside = false;
            let mut c = [[0.0; 3]; 2];
            for (axis, b) in [b1, b2].iter().enumerate() {
                let x0 = dot(b, t.v0.into());
                let (x1, x2) = (dot(b, t.e1.into()), dot(b, t.e2.into()));
                c[axis] = [x0, x1, x2];
                let pad = 3.0 * margin * (x1.abs() + x2.abs()) + p.rounding;
                let from = x0 + x1.min(x2).min(0.0) - pad;
                let to = x0 + x1.max(x2).max(0.0) + pad;
                if to < bins.lo[axis] || from > bins.hi[axis] {
                    outside = true;
                    break;
                }
                r[2 * axis] = bins.index(from, axis);
                r[2 * axis + 1] = bins.index(to, axis);
            }
            if outside {
                continue;
            }
            let u = &bins.unit;
            let (z0, z1, z2) = (
                dot(u, t.v0.into()),
                dot(u, t.e1.into()),
                dot(u, t.e2.into()),
            );
            near = Some(Near::new(c, margin, p.rounding, [z0, z1, z2]));
        } else if p.e1e2 == 0.0 {
            // A zero edge: the test's determinant is exactly zero.
            continue;
        }
        for j in r[2]..=r[3] {
            let row = j * nx;
            for &o in bins.cells.run(row + r[0], row + r[1]) {
                if near.as_ref().is_none_or(|n| n.may_hit(bins.at[o as usize])) {
                    visit(k, o as usize);
                }
            }
        }
    }
}

/// A triangle projected on the plane normal to a direction: which origins a hit can be seen
/// from, by their projections and depths.
struct Near {
    /// The first corner's projection and the two edges', per plane axis.
    c: [[f64; 3]; 2],
    /// `sign(area)` and `|area|` of the projected triangle (twice the area).
    sign: f64,
    area: f64,
    /// The barycentric numerators' threshold, `|area|` times the margin and the rounding, and
    /// its growth with the origin's distance from the first corner.
    base: f64,
    per_m: f64,
    /// The deepest a hit can be along the direction; an origin deeper sees the triangle
    /// behind it.
    deepest: f64,
}

impl Near {
    fn new(c: [[f64; 3]; 2], margin: f64, rounding: f64, z: [f64; 3]) -> Near {
        let eps = f64::EPSILON;
        let [[_, x1, x2], [_, y1, y2]] = c;
        let area = x1 * y2 - y1 * x2;
        let e = x1.abs() + y1.abs() + x2.abs() + y2.abs();
        Near {
            c,
            sign: area.signum(),
            area: area.abs(),
            base: (2.0 * margin + 1e-12) * area.abs() + 4.0 * rounding * e,
            per_m: 8.0 * rounding + 16.0 * eps * e,
            deepest: z[0]
                + z[1].max(z[2]).max(0.0)
                + 3.0 * margin * (z[1].abs() + z[2].abs())
                + rounding,
        }
    }

    /// False when the ray from the origin at `at` (its projection and depth) certainly misses:
    /// the triangle lies behind it, or its projection outside the widened triangle's.
    #[inline]
    fn may_hit(&self, at: [f64; 3]) -> bool {
        if at[2] >= self.deepest {
            return false;
        }
        let [[x0, x1, x2], [y0, y1, y2]] = self.c;
        let (sx, sy) = (at[0] - x0, at[1] - y0);
        let tol = self.base + (sx.abs() + sy.abs()) * self.per_m;
        let u = self.sign * (sx * y2 - sy * x2);
        let v = self.sign * (x1 * sy - y1 * sx);
        u >= -tol && v >= -tol && u + v <= self.area + 2.0 * tol
    }
}

impl Bundle<'_> {
    /// The limits of the rays along `d` and the binned origins; false when nothing can be hit.
    fn prepare(&mut self, d: [f64; 3], t_max: impl Fn(usize) -> Option<f64>) -> bool {
        let n = self.rays.origins.len();
        self.limit.clear();
        self.done.clear();
        for (p, o) in self.rays.origins.iter().enumerate() {
            match t_max(p) {
                Some(t) if t > super::T_MIN_M && o.iter().all(|x| x.is_finite()) => {
                    self.limit.push(t);
                    self.done.push(false);
                }
                _ => {
                    self.limit.push(f64::NAN);
                    self.done.push(true);
                }
            }
        }
        debug_assert_eq!(self.limit.len(), n);
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        len.is_finite()
            && len > 0.0
            && self
                .bins
                .fill(&self.rays.origins, &self.limit, d.map(|x| x / len))
    }

    /// `hit[p]`: whether the ray from origin `p` along `d` (need not be unit),
    /// `T_MIN_M < t < t_max(p)`, hits a triangle (the answer of [`Bvh::any_hit`]); false where
    /// `t_max(p)` is `None`.
    pub fn any_hits(
        &mut self,
        d: [f64; 3],
        t_max: impl Fn(usize) -> Option<f64>,
        hit: &mut Vec<bool>,
    ) {
        hit.clear();
        hit.resize(self.rays.origins.len(), false);
        if !self.prepare(d, t_max) {
            return;
        }
        let (rays, tris) = (self.rays, &self.rays.bvh.tris);
        let (done, limit) = (&mut self.done, &self.limit);
        sweep(rays, &self.bins, d, |k, p| {
            if !done[p] && intersect(&tris[k], rays.origins[p], d, limit[p]).is_some() {
                done[p] = true;
                hit[p] = true;
            }
        });
    }

    /// `hits[p]`: the closest hit `(t, original triangle index)` of the ray from origin `p`
    /// along `d` with `T_MIN_M < t < t_max(p)` (the distance of [`Bvh::closest_hit`]; of
    /// equally close triangles the first in the tree's order); `None` where `t_max(p)` is.
    pub fn closest_hits(
        &mut self,
        d: [f64; 3],
        t_max: impl Fn(usize) -> Option<f64>,
        hits: &mut Vec<Option<(f64, usize)>>,
    ) {
        hits.clear();
        hits.resize(self.rays.origins.len(), None);
        if !self.prepare(d, t_max) {
            return;
        }
        self.best.clear();
        self.best.resize(self.rays.origins.len(), u32::MAX);
        let (rays, tris) = (self.rays, &self.rays.bvh.tris);
        let (closest, best) = (&mut self.limit, &mut self.best);
        sweep(rays, &self.bins, d, |k, p| {
            if let Some(t) = intersect(&tris[k], rays.origins[p], d, closest[p]) {
                closest[p] = t;
                best[p] = k as u32;
            }
        });
        for (p, &k) in self.best.iter().enumerate() {
            if k != u32::MAX {
                hits[p] = Some((self.limit[p], rays.bvh.order[k as usize] as usize));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::light_buffer::tests::{directions, soup};
    use super::super::Tri;
    use super::*;
    use crate::kernels::test_support::lcg;

    /// The plain reference: every triangle tested in the tree's order, the first of the
    /// closest kept.
    fn brute_closest(bvh: &Bvh, o: [f64; 3], d: [f64; 3], t_max: f64) -> Option<(f64, usize)> {
        let mut best: Option<(f64, usize)> = None;
        for (k, tri) in bvh.tris.iter().enumerate() {
            if let Some(t) = intersect(tri, o, d, best.map_or(t_max, |b| b.0)) {
                best = Some((t, k));
            }
        }
        best.map(|(t, k)| (t, bvh.order[k] as usize))
    }

    /// Every origin of `origins` along every direction of `dirs`, each length limit: the tree's
    /// any-hit answer and closest distance, and the plain reference's closest triangle.
    fn check(bvh: &Bvh, origins: Vec<[f64; 3]>, dirs: &[[f64; 3]], limits: &[f64]) -> usize {
        let rays = ParallelRays::new(bvh, origins.clone());
        let mut bundle = rays.bundle();
        let mut hits = 0;
        let (mut any, mut closest) = (Vec::new(), Vec::new());
        for &d in dirs {
            for &t_max in limits {
                // Every third origin not traced.
                let limit = |p: usize| (p % 3 != 2).then_some(t_max);
                bundle.any_hits(d, limit, &mut any);
                bundle.closest_hits(d, limit, &mut closest);
                for (p, &o) in origins.iter().enumerate() {
                    if limit(p).is_none() {
                        assert!(!any[p] && closest[p].is_none());
                        continue;
                    }
                    assert_eq!(any[p], bvh.any_hit(o, d, t_max), "{o:?} {d:?} {t_max}");
                    assert_eq!(closest[p], brute_closest(bvh, o, d, t_max), "{o:?} {d:?}");
                    assert_eq!(
                        closest[p].map(|h| h.0),
                        bvh.closest_hit(o, d, t_max).map(|h| h.0),
                        "{o:?} {d:?}"
                    );
                    hits += usize::from(any[p]);
                }
            }
        }
        hits
    }

    #[test]
    fn answers_as_the_tree_on_a_random_soup() {
        // Huge and degenerate triangles among small ones, random origins and directions, the
        // axes and the cube's edges and corners, and zero.
        let mut rnd = lcg(29);
        let bvh = soup(&mut rnd);
        let origins: Vec<[f64; 3]> = (0..150)
            .map(|_| [rnd() * 20.0, rnd() * 20.0, rnd() * 20.0])
            .collect();
        let dirs = directions(&mut rnd, 60);
        let hits = check(&bvh, origins, &dirs, &[f64::INFINITY, 4.0, 1e-10]);
        assert!(hits > 1000, "{hits}");
    }

    #[test]
    fn origins_on_cell_borders_and_rays_through_vertices_and_edges() {
        // Origins on a regular lattice (their projections along the axes fall on the grid's
        // cell borders), on a triangle's plane (a vertex, an edge's middle, inside, outside),
        // a hair off it; directions along the axes, at the triangle's corners and edges, and
        // nearly parallel to its plane.
        let v = vec![
            [-1.0, -1.0, 2.0],
            [3.0, -1.0, 2.0],
            [-1.0, 3.0, 2.0],
            [0.0, 0.0, 5.0],
            [4.0, 0.0, 5.0],
            [0.0, 4.0, 6.0],
        ];
        let bvh = Bvh::build(&v, &[[0, 1, 2], [3, 4, 5], [3, 4, 4]]).unwrap();
        let mut origins = Vec::new();
        for i in -2..=4 {
            for j in -2..=4 {
                origins.push([i as f64, j as f64, 0.0]);
                origins.push([i as f64, 0.5 * j as f64, 2.0]);
            }
        }
        origins.extend([
            [-1.0, -1.0, 2.0],
            [1.0, -1.0, 2.0],
            [0.5, 0.5, 2.0],
            [7.0, 1.0, 2.0],
            [0.5, 0.5, 2.0 - 1e-12],
            [0.5, 0.5, 2.0 + 1e-9],
        ]);
        let mut dirs: Vec<[f64; 3]> = vec![
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            [1.0, 0.0, 0.0],
            [0.0, -1.0, 0.0],
            [1.0, 1.0, 1.0],
        ];
        // From the first origin at the corners and along the edges of both triangles.
        let o = [0.0, 0.0, 0.0];
        for t in [[0usize, 1, 2], [3, 4, 5]] {
            for (p, q) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                for f in [0.0, 0.5, 0.25, 1e-9] {
                    let x: [f64; 3] = std::array::from_fn(|k| v[p][k] + f * (v[q][k] - v[p][k]));
                    dirs.push([x[0] - o[0], x[1] - o[1], x[2] - o[2]]);
                }
            }
        }
        // In the first triangle's plane, and tilted out of it by a hair.
        for tilt in [0.0, 1e-15, 1e-12, 1e-9, -1e-9] {
            dirs.push([1.0, 0.3, tilt]);
            dirs.push([-0.2, 1.0, tilt]);
        }
        let hits = check(&bvh, origins, &dirs, &[f64::INFINITY, 1.0, 2.0, 1e-10]);
        assert!(hits > 50, "{hits}");
    }

    #[test]
    fn directions_nearly_in_the_triangles_planes() {
        // For triangles of a random soup, directions along an edge tilted out of the plane by a
        // relative 1e-16 to 1e-4, from origins near the triangle's plane.
        let mut rnd = lcg(31);
        let bvh = soup(&mut rnd);
        let mut origins = Vec::new();
        let mut dirs = Vec::new();
        for k in (0..bvh.tris.len()).step_by(97) {
            let Tri { v0, e1, e2 } = bvh.tris[k];
            let n = e1.cross(&e2);
            if n.norm() == 0.0 {
                continue;
            }
            let n = n.normalize();
            for tilt in [0.0, 1e-16, 1e-12, 1e-8, 1e-4] {
                let d = e1 + tilt * e1.norm() * n;
                dirs.push([d.x, d.y, d.z]);
                let d = e1 - 0.5 * e2 - tilt * e2.norm() * n;
                dirs.push([d.x, d.y, d.z]);
            }
            for (a, b, h) in [(-0.5, 0.2, 0.0), (0.1, 0.1, 1e-12), (-0.3, 0.5, -1e-9)] {
                let p = v0 + a * e1 + b * e2 + h * n;
                origins.push([p.x, p.y, p.z]);
            }
        }
        for _ in 0..30 {
            origins.push([rnd() * 20.0, rnd() * 20.0, rnd() * 20.0]);
        }
        check(&bvh, origins, &dirs, &[f64::INFINITY, 3.0]);
    }

    #[test]
    fn nothing_is_hit_without_origins_or_direction() {
        let mut rnd = lcg(37);
        let bvh = soup(&mut rnd);
        let rays = ParallelRays::new(&bvh, vec![[5.0, 5.0, 5.0], [f64::NAN, 0.0, 0.0]]);
        let mut b = rays.bundle();
        let (mut any, mut closest) = (Vec::new(), Vec::new());
        let all = |_| Some(f64::INFINITY);
        for d in [[0.0; 3], [f64::NAN, 1.0, 0.0], [f64::INFINITY, 0.0, 0.0]] {
            b.any_hits(d, all, &mut any);
            b.closest_hits(d, all, &mut closest);
            assert_eq!(
                (any.clone(), closest.clone()),
                (vec![false; 2], vec![None; 2])
            );
        }
        // The non-finite origin sees nothing; the other is under a triangle somewhere up.
        b.any_hits([0.0, 0.0, 1.0], all, &mut any);
        assert!(!any[1]);
        assert_eq!(
            any[0],
            bvh.any_hit([5.0, 5.0, 5.0], [0.0, 0.0, 1.0], f64::INFINITY)
        );
        let none = ParallelRays::new(&bvh, Vec::new());
        none.bundle().any_hits([0.0, 0.0, 1.0], all, &mut any);
        assert!(any.is_empty());
    }
}
