//! One fixed set of directions traced from each of many origins: a sky's patch rays from every
//! grid point, the gather directions from every point under a shell.
//!
//! The light buffer ([`super::LightBuffer`]) lists, per origin, each triangle in the cells of
//! direction it covers, and each ray then tests its cell's list. Here the directions are
//! binned into the same cells once, for every origin, and each triangle tests the directions
//! of its cells in turn, so nothing is listed per origin. From one origin the three numbers of
//! Moller and Trumbore's test that depend on the direction are dot products of the direction
//! with vectors of the triangle and the origin (`det = d.(e2 x e1)`, `u = d.(e2 x s)`,
//! `v = d.(s x e1)`, `s` the origin less the first corner), three per ray instead of two cross
//! products. Those are the same quantities in another order of operations, so they may differ
//! from the tree's test in the last bits: a pair is decided by them only when it is farther
//! than a bound of a thousand times the rounding from every edge of the test's tolerance; the
//! rest, the rays through an edge of the triangle, take the tree's own test. The answers are
//! therefore the tree's: the same any-hit booleans, and the closest hits of the light buffer
//! (the triangles in the tree's order, so an exact tie names the same triangle).

use nalgebra::Vector3;

use super::light_buffer::{direction_cell, hit_slack, triangle_rects};
use super::{intersect, l1, Bvh, Tri, EDGE_TOL, T_MIN_M};
use crate::kernels::geometry::buckets::Buckets;

/// Cube-face cells per direction of a [`RayFan::new`] (the answers do not depend on it).
const CELLS_PER_DIRECTION: f64 = 4.0;

/// A set of directions binned by the cube-face cells they are looked up in.
#[derive(Clone, Debug)]
pub struct RayFan {
    /// Cells per face axis.
    n: usize,
    /// The directions in cell order.
    dirs: Vec<[f64; 3]>,
    /// Per cell (face-major, then row, then column), the indices of its directions as given;
    /// position `p` in cell order is `cells.items()[p]`.
    cells: Buckets,
    /// Per cube face, whether any direction lies in it.
    face_used: [bool; 6],
    /// How many directions were given (zero and non-finite ones are never binned: no triangle
    /// can be hit along them).
    len: usize,
    /// The largest `|d_x| + |d_y| + |d_z|` of the directions, for the rounding bounds.
    d_l1: f64,
    /// Whether every direction points up (`d_z > 0`), or every one down.
    all_up: bool,
    all_down: bool,
}

impl RayFan {
    /// The directions binned in about four cells per direction: a triangle seen small then
    /// tests fewer directions outside it, and an empty cell costs one lookup per row.
    pub fn new(dirs: &[[f64; 3]]) -> RayFan {
        let n = ((CELLS_PER_DIRECTION * dirs.len() as f64 / 6.0)
            .sqrt()
            .ceil() as usize)
            .clamp(4, 128);
        RayFan::with_cells(dirs, n)
    }

    /// The directions binned in `n x n` cells per cube face (1..=1024).
    pub fn with_cells(dirs: &[[f64; 3]], n: usize) -> RayFan {
        let n = n.clamp(1, 1024);
        let cells = 6 * n * n;
        let cell: Vec<Option<usize>> = dirs
            .iter()
            .map(|&d| {
                d.iter()
                    .all(|x| x.is_finite())
                    .then(|| direction_cell(d, n))
                    .flatten()
            })
            .collect();
        let mut binned = Buckets::new();
        binned.fill(cells, || {
            cell.iter()
                .enumerate()
                .filter_map(|(i, c)| c.map(|c| (i as u32, c)))
        });
        let sorted: Vec<[f64; 3]> = binned.items().iter().map(|&i| dirs[i as usize]).collect();
        let face_used =
            std::array::from_fn(|f| !binned.run(f * n * n, (f + 1) * n * n - 1).is_empty());
        let d_l1 = sorted
            .iter()
            .map(|d| d[0].abs() + d[1].abs() + d[2].abs())
            .fold(0.0, f64::max);
        RayFan {
            n,
            all_up: sorted.iter().all(|d| d[2] > 0.0),
            all_down: sorted.iter().all(|d| d[2] < 0.0),
            dirs: sorted,
            cells: binned,
            face_used,
            len: dirs.len(),
            d_l1,
        }
    }

    /// How many directions were given.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when no directions were given.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// What the direction-dependent part of the test says about a ray and a triangle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Verdict {
    /// The exact test misses.
    Miss,
    /// The exact test hits.
    Hit,
    /// Too close to an edge of the tolerance to tell: run the exact test.
    Unsure,
}

/// One triangle seen from one origin: the vectors the test dots the direction with.
struct Seen {
    /// `e2 x e1`: `det = d.normal`.
    normal: Vector3<f64>,
    /// `e2 x s`: `u = d.edge_u`.
    edge_u: Vector3<f64>,
    /// `s x e1`: `v = d.edge_v`, and the test's own `q`.
    edge_v: Vector3<f64>,
    /// `e2.q`: `t = t_num / det`, bit for bit the test's numerator.
    t_num: f64,
    /// A bound, a thousand times larger than the rounding, of the difference between `det`,
    /// `u` and `v` computed here and in the test.
    slack: f64,
}

impl Seen {
    fn new(tri: &Tri, origin: [f64; 3], d_l1: f64) -> Seen {
        // As in the test, so that `q` and `t_num` are its own numbers.
        let s = Vector3::from(origin) - tri.v0;
        let q = s.cross(&tri.e1);
        let (ls, l1e, l2e) = (l1(&s), l1(&tri.e1), l1(&tri.e2));
        Seen {
            normal: tri.e2.cross(&tri.e1),
            edge_u: tri.e2.cross(&s),
            edge_v: q,
            t_num: tri.e2.dot(&q),
            // Each of the two ways of computing a triple product rounds by at most about
            // 6 eps |d|_1 |a|_1 |b|_1.
            slack: 1e-12 * d_l1 * (ls * l2e + ls * l1e + l1e * l2e),
        }
    }

    #[inline]
    fn verdict(&self, d: [f64; 3], t_max: f64) -> Verdict {
        let d = Vector3::from(d);
        let det = d.dot(&self.normal);
        let a = det.abs();
        let e = self.slack;
        // The sign of the test's determinant is this one's, and it is not below its cut-off.
        if !(a > 2.0 * e && a > 1e-290) {
            return Verdict::Unsure;
        }
        let sign = det.signum();
        let u = sign * d.dot(&self.edge_u);
        let v = sign * d.dot(&self.edge_v);
        let (lo, hi) = (-EDGE_TOL * a, (1.0 + EDGE_TOL) * a);
        let m = 3.0 * e;
        if u < lo - m || u > hi + m || v < lo - m || u + v > hi + 2.0 * m {
            return Verdict::Miss;
        }
        // `t_num` is the test's, and the signs of the determinants agree.
        let tn = sign * self.t_num;
        if tn <= 0.0 {
            return Verdict::Miss;
        }
        let t = tn / a;
        // The test's t is within a relative r of this one.
        let r = 4.0 * e / a + 8.0 * f64::EPSILON;
        if t * (1.0 + r) < T_MIN_M || t * (1.0 - r) > t_max {
            return Verdict::Miss;
        }
        let inside = u >= lo + m && u <= hi - m && v >= lo + m && u + v <= hi - 2.0 * m;
        if inside && t * (1.0 - r) > T_MIN_M && t * (1.0 + r) < t_max {
            Verdict::Hit
        } else {
            Verdict::Unsure
        }
    }
}

/// Every (triangle, direction) pair whose cells meet, triangle by triangle in the tree's order:
/// `visit(k, seen, position)` with `position` in the fan's cell order.
fn sweep(fan: &RayFan, bvh: &Bvh, origin: [f64; 3], mut visit: impl FnMut(usize, &Seen, usize)) {
    let n = fan.n;
    for (k, tri) in bvh.tris.iter().enumerate() {
        let slack = hit_slack(tri, origin);
        // A ray going up meets nothing below its origin: skip the triangles wholly below (or
        // above, for rays going down) by more than a hit's slack.
        if fan.all_up || fan.all_down {
            let z0 = tri.v0.z - origin[2];
            let z = [z0, z0 + tri.e1.z, z0 + tri.e2.z];
            if (fan.all_up && z.iter().all(|&z| z < -slack))
                || (fan.all_down && z.iter().all(|&z| z > slack))
            {
                continue;
            }
        }
        let mut seen: Option<Seen> = None;
        triangle_rects(tri, origin, slack, n, |r| {
            if !fan.face_used[r.face as usize] {
                return;
            }
            let seen = seen.get_or_insert_with(|| Seen::new(tri, origin, fan.d_l1));
            for j in r.j0 as usize..=r.j1 as usize {
                // A row's cells are consecutive, so are their directions.
                let row = (r.face as usize * n + j) * n;
                let from = fan.cells.start(row + r.i0 as usize);
                let to = fan.cells.start(row + r.i1 as usize + 1);
                for p in from..to {
                    visit(k, seen, p);
                }
            }
        });
    }
}

/// Traces a [`RayFan`] from one origin after another against a [`Bvh`] (one per thread: it
/// holds the per-origin state).
pub struct FanTracer<'a> {
    fan: &'a RayFan,
    bvh: &'a Bvh,
    /// Per position: the ray's length limit (NaN: not traced).
    t_max: Vec<f64>,
    /// Per position: nothing more to find (hit, or not traced).
    done: Vec<bool>,
    /// Per position: the closest triangle so far (`u32::MAX`: none).
    best: Vec<u32>,
}

impl<'a> FanTracer<'a> {
    pub fn new(fan: &'a RayFan, bvh: &'a Bvh) -> FanTracer<'a> {
        FanTracer {
            fan,
            bvh,
            t_max: Vec::new(),
            done: Vec::new(),
            best: Vec::new(),
        }
    }

    /// The directions' length limits in cell order: `t_max(i)` for direction `i`, `None` for a
    /// ray not to trace.
    fn limits(&mut self, t_max: impl Fn(usize) -> Option<f64>) {
        self.t_max.clear();
        self.done.clear();
        for &i in self.fan.cells.items() {
            match t_max(i as usize) {
                Some(t) if t > T_MIN_M => {
                    self.t_max.push(t);
                    self.done.push(false);
                }
                _ => {
                    self.t_max.push(f64::NAN);
                    self.done.push(true);
                }
            }
        }
    }

    /// `hit[i]`: whether the ray `origin + t d_i`, `T_MIN_M < t < t_max(i)`, hits a triangle
    /// (the answer of [`Bvh::any_hit`]); false where `t_max(i)` is `None`.
    pub fn any_hits(
        &mut self,
        origin: [f64; 3],
        t_max: impl Fn(usize) -> Option<f64>,
        hit: &mut Vec<bool>,
    ) {
        self.limits(t_max);
        let (fan, bvh) = (self.fan, self.bvh);
        let (done, limit) = (&mut self.done, &self.t_max);
        hit.clear();
        hit.resize(fan.len, false);
        sweep(fan, bvh, origin, |k, seen, p| {
            if done[p] {
                return;
            }
            let d = fan.dirs[p];
            let blocked = match seen.verdict(d, limit[p]) {
                Verdict::Miss => false,
                Verdict::Hit => true,
                Verdict::Unsure => intersect(&bvh.tris[k], origin, d, limit[p]).is_some(),
            };
            if blocked {
                done[p] = true;
                hit[fan.cells.items()[p] as usize] = true;
            }
        });
    }

    /// `hits[i]`: the closest hit `(t, original triangle index)` of the ray along `d_i` with
    /// `T_MIN_M < t < t_max(i)` (the distance of [`Bvh::closest_hit`]); `None` where
    /// `t_max(i)` is.
    pub fn closest_hits(
        &mut self,
        origin: [f64; 3],
        t_max: impl Fn(usize) -> Option<f64>,
        hits: &mut Vec<Option<(f64, usize)>>,
    ) {
        self.limits(t_max);
        let (fan, bvh) = (self.fan, self.bvh);
        self.best.clear();
        self.best.resize(fan.dirs.len(), u32::MAX);
        // `t_max` becomes the closest distance so far: a triangle certainly beyond it is
        // certainly missed by the test below.
        let (done, closest, best) = (&self.done, &mut self.t_max, &mut self.best);
        sweep(fan, bvh, origin, |k, seen, p| {
            if done[p] {
                return;
            }
            let d = fan.dirs[p];
            if seen.verdict(d, closest[p]) == Verdict::Miss {
                return;
            }
            if let Some(t) = intersect(&bvh.tris[k], origin, d, closest[p]) {
                closest[p] = t;
                best[p] = k as u32;
            }
        });
        hits.clear();
        hits.resize(fan.len, None);
        for (p, &k) in self.best.iter().enumerate() {
            if k != u32::MAX {
                hits[fan.cells.items()[p] as usize] =
                    Some((self.t_max[p], bvh.order[k as usize] as usize));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::light_buffer::tests::{directions, soup};
    use super::super::LightBuffer;
    use super::*;
    use crate::kernels::test_support::lcg;

    #[test]
    fn answers_as_the_tree_and_the_light_buffer_do() {
        let mut rnd = lcg(19);
        let bvh = soup(&mut rnd);
        let dirs = directions(&mut rnd, 1500);
        let limit = |i: usize| match i % 5 {
            0 => None,
            1 => Some(4.0),
            _ => Some(f64::INFINITY),
        };
        let (mut hit, mut closest) = (Vec::new(), Vec::new());
        let mut buffer = LightBuffer::new(&bvh, 16);
        // All of them, and the ones going up or down alone (which skip the triangles behind).
        let up: Vec<[f64; 3]> = dirs.iter().copied().filter(|d| d[2] > 0.0).collect();
        let down: Vec<[f64; 3]> = dirs.iter().copied().filter(|d| d[2] < 0.0).collect();
        for (n, dirs) in [(1, &dirs), (7, &dirs), (16, &up), (40, &down), (16, &dirs)] {
            let fan = RayFan::with_cells(dirs, n);
            assert_eq!(
                (fan.all_up, fan.all_down),
                (n == 16 && dirs.len() == up.len(), n == 40)
            );
            let mut tracer = FanTracer::new(&fan, &bvh);
            for _ in 0..12 {
                let o = [rnd() * 20.0, rnd() * 20.0, rnd() * 20.0];
                tracer.any_hits(o, limit, &mut hit);
                tracer.closest_hits(o, limit, &mut closest);
                buffer.aim(o);
                for (i, &d) in dirs.iter().enumerate() {
                    let Some(t_max) = limit(i) else {
                        assert!(!hit[i] && closest[i].is_none());
                        continue;
                    };
                    assert_eq!(hit[i], bvh.any_hit(o, d, t_max), "{o:?} {d:?}");
                    assert_eq!(closest[i], buffer.closest_hit(d, t_max), "{o:?} {d:?}");
                    assert_eq!(
                        closest[i].map(|h| h.0),
                        bvh.closest_hit(o, d, t_max).map(|h| h.0)
                    );
                }
            }
        }
    }

    #[test]
    fn the_verdicts_are_the_tests_and_all_three_occur() {
        // Rays at random, and aimed at corners and edges (barycentric 0 or 1), where the
        // verdict must leave it to the exact test; a length limit at random around the hit.
        let mut rnd = lcg(23);
        let mut count = [0usize; 3];
        for _ in 0..300 {
            let v = [(); 3].map(|_| [rnd() * 4.0, rnd() * 4.0, rnd() * 4.0]);
            let v0 = Vector3::from(v[0]);
            let tri = Tri {
                v0,
                e1: Vector3::from(v[1]) - v0,
                e2: Vector3::from(v[2]) - v0,
            };
            let o = [rnd() * 20.0 - 8.0, rnd() * 20.0 - 8.0, rnd() * 20.0 - 8.0];
            let seen = Seen::new(&tri, o, 3f64.sqrt());
            for _ in 0..100 {
                let pick = |x: f64| match (x * 6.0) as u32 {
                    0 => 0.0,
                    1 => 1.0,
                    _ => x * 1.2 - 0.1,
                };
                let (a, b) = (pick(rnd()), pick(rnd()));
                let p = tri.v0 + a * tri.e1 + b * tri.e2;
                let d = Vector3::new(p.x - o[0], p.y - o[1], p.z - o[2]).normalize();
                let d = [d.x, d.y, d.z];
                let t_max = [f64::INFINITY, rnd() * 30.0][(rnd() * 2.0) as usize];
                let exact = intersect(&tri, o, d, t_max).is_some();
                match seen.verdict(d, t_max) {
                    Verdict::Hit => {
                        assert!(exact, "{o:?} {d:?}");
                        count[0] += 1;
                    }
                    Verdict::Miss => {
                        assert!(!exact, "{o:?} {d:?}");
                        count[1] += 1;
                    }
                    Verdict::Unsure => count[2] += 1,
                }
            }
        }
        // Each verdict is exercised (of the 30,000 pairs, 1,626 hits, 21,515 misses and 6,859
        // left to the exact test: the rays aimed at an edge or a corner, and some near a limit).
        assert!(count.iter().all(|c| *c > 1000), "{count:?}");
    }

    #[test]
    fn rays_through_a_triangles_corners_and_edges_and_from_its_surface() {
        // Rays aimed exactly at corners and edges (where only the exact test can tell) and
        // from origins a hair off the triangle's plane and on it.
        let v = vec![[-1.0, -1.0, 2.0], [3.0, -1.0, 2.0], [-1.0, 3.0, 2.0]];
        let bvh = Bvh::build(&v, &[[0, 1, 2]]).unwrap();
        for o in [
            [0.0, 0.0, 0.0],
            [0.5, 0.5, 2.0 - 1e-12],
            [0.5, 0.5, 2.0 + 1e-9],
            [0.5, 0.5, 2.0],
        ] {
            let mut targets: Vec<[f64; 3]> = v.clone();
            for (p, q) in [(0, 1), (1, 2), (2, 0)] {
                for f in [0.5, 0.25, 1e-9] {
                    targets.push([
                        v[p][0] + f * (v[q][0] - v[p][0]),
                        v[p][1] + f * (v[q][1] - v[p][1]),
                        2.0,
                    ]);
                }
            }
            targets.push([0.0, 0.0, 2.0]);
            let mut dirs: Vec<[f64; 3]> = targets
                .iter()
                .map(|p| [p[0] - o[0], p[1] - o[1], p[2] - o[2]])
                .collect();
            dirs.push([0.3, -0.2, -1.0]);
            dirs.push([1.0, 0.0, 0.0]);
            let fan = RayFan::with_cells(&dirs, 8);
            let mut tracer = FanTracer::new(&fan, &bvh);
            let (mut hit, mut closest) = (Vec::new(), Vec::new());
            for t_max in [f64::INFINITY, 1.0, 1e-10] {
                tracer.any_hits(o, |_| Some(t_max), &mut hit);
                tracer.closest_hits(o, |_| Some(t_max), &mut closest);
                for (i, &d) in dirs.iter().enumerate() {
                    assert_eq!(hit[i], bvh.any_hit(o, d, t_max), "{o:?} {d:?} {t_max}");
                    assert_eq!(closest[i], bvh.closest_hit(o, d, t_max), "{o:?} {d:?}");
                }
            }
        }
    }
}
