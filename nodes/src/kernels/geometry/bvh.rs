//! Bounding volume hierarchy over triangles for shadow / visibility rays.
//!
//! Method: binned surface-area-heuristic (SAH) build (12 bins along the axis of largest centroid extent,
//! leaves of at most [`MAX_LEAF`] triangles or when splitting does not pay), stored as a flat
//! depth-first node array (left child = next node). Traversal is a bounded explicit stack with
//! slab tests; triangle tests are Moller-Trumbore (Moller & Trumbore 1997, "Fast, minimum storage
//! ray-triangle intersection", J. Graphics Tools 2(1)) in f64 with a tiny barycentric tolerance
//! so rays cannot leak through shared edges of a closed mesh.
//!
//! Self-intersection: a hit only counts for `t > T_MIN_M` (1e-9 m); callers that start rays on a
//! surface must additionally offset the origin along the normal (the radiation kernels do, with
//! a configurable `offset_m`). The build is fully deterministic (no parallelism, stable ordering).
//! Coordinates in metres.

use nalgebra::Vector3;

use thiserror::Error;

mod bundle;
mod fan;
mod light_buffer;
mod rings;
pub use bundle::{Bundle, ParallelRays};
pub use fan::{FanTracer, RayFan};
pub use light_buffer::{many_rays_per_origin, LightBuffer, OriginRays};
pub use rings::{RingTracer, SkyRings};

/// Smallest accepted hit distance, m (rejects the origin's own surface at exactly t = 0).
pub const T_MIN_M: f64 = 1e-9;
/// Maximum triangles per leaf.
pub const MAX_LEAF: usize = 4;
/// Barycentric tolerance of the ray-triangle test, relative to the triangle's edges.
const EDGE_TOL: f64 = 1e-10;
const N_BINS: usize = 12;
const MAX_DEPTH: usize = 60;
const STACK: usize = 64;

/// Errors of [`Bvh::build`].
#[derive(Debug, Error, PartialEq)]
pub enum BvhError {
    #[error("triangle {tri} references vertex {index} but only {n_vertices} vertices were given; fix the index buffer")]
    IndexOutOfRange {
        tri: usize,
        index: u32,
        n_vertices: usize,
    },
    #[error("vertex {index} has a non-finite coordinate {value:?}; remove NaN/inf vertices")]
    NonFiniteVertex { index: usize, value: [f64; 3] },
    #[error("too many triangles ({n}); at most {max} are supported (u32 indices)")]
    TooManyTriangles { n: usize, max: usize },
}

/// 32-byte node. Boxes are stored in f32, rounded outwards and padded (see [`pad_lo`]) so that
/// culling stays conservative; triangle tests are exact f64, so f32 only affects speed.
#[derive(Clone, Copy, Debug)]
struct Node {
    bmin: [f32; 3],
    bmax: [f32; 3],
    /// Leaf: first triangle in `tris`; inner: index of the right child.
    first_or_right: u32,
    /// Leaf: number of triangles (> 0); inner: 0.
    count: u32,
}

#[derive(Clone, Copy, Debug)]
struct Tri {
    v0: Vector3<f64>,
    e1: Vector3<f64>,
    e2: Vector3<f64>,
}

/// A static BVH over a triangle soup.
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
    tris: Vec<Tri>,
    /// Original triangle index of each entry of `tris`.
    order: Vec<u32>,
    /// The vertices as given, and each entry of `tris`'s three indices into them: which
    /// triangles share an edge ([`SkyRings`] counts the layers between their silhouettes).
    vertices: Vec<[f64; 3]>,
    corners: Vec<[u32; 3]>,
}

#[derive(Clone, Copy)]
struct Aabb {
    min: [f64; 3],
    max: [f64; 3],
}
impl Aabb {
    fn empty() -> Self {
        Aabb {
            min: [f64::INFINITY; 3],
            max: [f64::NEG_INFINITY; 3],
        }
    }
    fn grow(&mut self, p: [f64; 3]) {
        for (k, x) in p.iter().enumerate() {
            self.min[k] = self.min[k].min(*x);
            self.max[k] = self.max[k].max(*x);
        }
    }
    fn merge(&mut self, o: &Aabb) {
        for k in 0..3 {
            self.min[k] = self.min[k].min(o.min[k]);
            self.max[k] = self.max[k].max(o.max[k]);
        }
    }
    fn area(&self) -> f64 {
        if self.min[0] > self.max[0] {
            return 0.0;
        }
        let d: [f64; 3] = (Vector3::from(self.max) - Vector3::from(self.min)).into();
        2.0 * (d[0] * d[1] + d[1] * d[2] + d[2] * d[0])
    }
}

struct Prim {
    bb: Aabb,
    c: [f64; 3],
    idx: u32,
}

impl Bvh {
    /// Builds the hierarchy. Degenerate (zero-area) triangles are accepted and never hit.
    pub fn build(vertices: &[[f64; 3]], triangles: &[[u32; 3]]) -> Result<Bvh, BvhError> {
        if triangles.len() >= u32::MAX as usize / 2 {
            return Err(BvhError::TooManyTriangles {
                n: triangles.len(),
                max: u32::MAX as usize / 2,
            });
        }
        for (i, v) in vertices.iter().enumerate() {
            if !v.iter().all(|x| x.is_finite()) {
                return Err(BvhError::NonFiniteVertex {
                    index: i,
                    value: *v,
                });
            }
        }
        let mut prims = Vec::with_capacity(triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            let mut bb = Aabb::empty();
            for &ix in tri {
                let v = vertices.get(ix as usize).ok_or(BvhError::IndexOutOfRange {
                    tri: t,
                    index: ix,
                    n_vertices: vertices.len(),
                })?;
                bb.grow(*v);
            }
            let c = [
                0.5 * (bb.min[0] + bb.max[0]),
                0.5 * (bb.min[1] + bb.max[1]),
                0.5 * (bb.min[2] + bb.max[2]),
            ];
            prims.push(Prim {
                bb,
                c,
                idx: t as u32,
            });
        }
        let mut nodes = Vec::with_capacity(2 * prims.len() / MAX_LEAF + 1);
        if !prims.is_empty() {
            build_rec(&mut prims, 0, &mut nodes, 0);
        }
        let order: Vec<u32> = prims.iter().map(|p| p.idx).collect();
        let corners: Vec<[u32; 3]> = order.iter().map(|&t| triangles[t as usize]).collect();
        let tris = corners
            .iter()
            .map(|&[a, b, c]| {
                let v0 = Vector3::from(vertices[a as usize]);
                Tri {
                    v0,
                    e1: Vector3::from(vertices[b as usize]) - v0,
                    e2: Vector3::from(vertices[c as usize]) - v0,
                }
            })
            .collect();
        Ok(Bvh {
            nodes,
            tris,
            order,
            vertices: vertices.to_vec(),
            corners,
        })
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.tris.len()
    }
    /// True when built from no triangles.
    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// True when the ray `origin + t dir`, `T_MIN_M < t < t_max`, hits any triangle.
    /// `dir` need not be normalised (t is then in units of |dir|).
    pub fn any_hit(&self, origin: [f64; 3], dir: [f64; 3], t_max: f64) -> bool {
        self.traverse(origin, dir, t_max, true, None).is_some()
    }

    /// [`Bvh::any_hit`] that first tests the leaf that blocked the previous ray (`hint`, start
    /// with 0) and updates it: coherent rays (neighbouring sky patches from one point) often hit
    /// the same leaf. Same answer as `any_hit`, deterministic.
    pub fn any_hit_hint(
        &self,
        origin: [f64; 3],
        dir: [f64; 3],
        t_max: f64,
        hint: &mut u32,
    ) -> bool {
        if let Some(n) = self.nodes.get(*hint as usize) {
            if n.count > 0 {
                let s = n.first_or_right as usize;
                for k in s..s + n.count as usize {
                    if intersect(&self.tris[k], origin, dir, t_max).is_some() {
                        return true;
                    }
                }
            }
        }
        self.traverse(origin, dir, t_max, true, Some(hint))
            .is_some()
    }

    /// Closest hit `(t, original triangle index)` with `T_MIN_M < t < t_max`, if any.
    pub fn closest_hit(&self, origin: [f64; 3], dir: [f64; 3], t_max: f64) -> Option<(f64, usize)> {
        self.traverse(origin, dir, t_max, false, None)
            .map(|(t, i)| (t, self.order[i] as usize))
    }

    fn traverse(
        &self,
        o: [f64; 3],
        d: [f64; 3],
        t_max: f64,
        any: bool,
        mut hint: Option<&mut u32>,
    ) -> Option<(f64, usize)> {
        let mut best_t = t_max;
        let mut best: Option<usize> = None;
        self.leaves(o, d, t_max, |ni, tris| {
            for k in tris {
                if let Some(t) = intersect(&self.tris[k], o, d, best_t) {
                    best_t = t;
                    best = Some(k);
                    if any {
                        if let Some(h) = hint.as_deref_mut() {
                            *h = ni as u32;
                        }
                        return None;
                    }
                }
            }
            Some(best_t)
        });
        best.map(|k| (best_t, k))
    }

    /// Visits the leaves whose boxes the ray `o + t d` enters before `t_max`, the nearer child
    /// first: `leaf(node, its triangles)` returns the bound for the boxes still to visit
    /// (`None` stops).
    pub(super) fn leaves(
        &self,
        o: [f64; 3],
        d: [f64; 3],
        t_max: f64,
        mut leaf: impl FnMut(usize, std::ops::Range<usize>) -> Option<f64>,
    ) {
        if self.nodes.is_empty() || t_max.partial_cmp(&T_MIN_M) != Some(std::cmp::Ordering::Greater)
        {
            return;
        }
        let inv = [
            (1.0 / d[0]) as f32,
            (1.0 / d[1]) as f32,
            (1.0 / d[2]) as f32,
        ];
        let o32 = [o[0] as f32, o[1] as f32, o[2] as f32];
        // f32 bound of the distance, rounded up so culling stays conservative.
        let cull = |t: f64| (t * (1.0 + 1e-6)) as f32;
        let mut bound = cull(t_max);
        if slab(&self.nodes[0], o32, inv, bound).is_none() {
            return;
        }
        let mut stack = [0u32; STACK];
        let mut sp = 0usize;
        let mut ni = 0usize;
        loop {
            let n = &self.nodes[ni];
            if n.count > 0 {
                let s = n.first_or_right as usize;
                match leaf(ni, s..s + n.count as usize) {
                    Some(t) => bound = cull(t),
                    None => return,
                }
            } else {
                // Ordered traversal: descend into the nearer child, defer the farther one.
                let (l, r) = (ni + 1, n.first_or_right as usize);
                let tl = slab(&self.nodes[l], o32, inv, bound);
                let tr = slab(&self.nodes[r], o32, inv, bound);
                match (tl, tr) {
                    (Some(a), Some(b)) => {
                        let (near, far) = if a <= b { (l, r) } else { (r, l) };
                        // Depth is bounded by MAX_DEPTH < STACK, so the push always fits.
                        if sp < STACK {
                            stack[sp] = far as u32;
                            sp += 1;
                        }
                        ni = near;
                        continue;
                    }
                    (Some(_), None) => {
                        ni = l;
                        continue;
                    }
                    (None, Some(_)) => {
                        ni = r;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            if sp == 0 {
                break;
            }
            sp -= 1;
            ni = stack[sp] as usize;
        }
    }
}

/// `|x| + |y| + |z|`: the rounding bounds of the triple products are in 1-norms.
#[inline]
fn l1(v: &Vector3<f64>) -> f64 {
    v.x.abs() + v.y.abs() + v.z.abs()
}

/// Outward padding covering f32 rounding of box corners and of ray origins (|x| 2^-17 + 1e-6 m).
fn pad_lo(x: f64) -> f32 {
    (x - x.abs() * 7.6e-6 - 1e-6) as f32
}
fn pad_hi(x: f64) -> f32 {
    (x + x.abs() * 7.6e-6 + 1e-6) as f32
}

/// Entry distance of the ray into the node box, if it enters before `t_max`.
#[inline]
fn slab(n: &Node, o: [f32; 3], inv: [f32; 3], t_max: f32) -> Option<f32> {
    let mut t0 = 0.0f32;
    let mut t1 = t_max;
    for k in 0..3 {
        let a = (n.bmin[k] - o[k]) * inv[k];
        let b = (n.bmax[k] - o[k]) * inv[k];
        // f64::min/max ignore a NaN operand (0 * inf when the origin lies on a slab plane).
        t0 = t0.max(a.min(b));
        t1 = t1.min(a.max(b));
    }
    (t0 <= t1 * (1.0 + 1e-5)).then_some(t0)
}

#[inline]
fn intersect(tr: &Tri, o: [f64; 3], d: [f64; 3], t_max: f64) -> Option<f64> {
    // Moller and Trumbore (1997), the barycentric tests on the numerators scaled by |det| so
    // that the division waits until the ray meets the triangle (most tests end before).
    let (o, d) = (Vector3::from(o), Vector3::from(d));
    let p = d.cross(&tr.e2);
    let det = tr.e1.dot(&p);
    if det.abs() < 1e-300 {
        return None;
    }
    let sign = det.signum();
    let a = det.abs();
    let s = o - tr.v0;
    let u = sign * s.dot(&p);
    if !(-EDGE_TOL * a..=(1.0 + EDGE_TOL) * a).contains(&u) {
        return None;
    }
    let q = s.cross(&tr.e1);
    let v = sign * d.dot(&q);
    if v < -EDGE_TOL * a || u + v > (1.0 + EDGE_TOL) * a {
        return None;
    }
    let t = tr.e2.dot(&q) * (1.0 / det);
    (t > T_MIN_M && t < t_max).then_some(t)
}

fn build_rec(prims: &mut [Prim], offset: usize, nodes: &mut Vec<Node>, depth: usize) {
    let mut bb = Aabb::empty();
    let mut cb = Aabb::empty();
    for p in prims.iter() {
        bb.merge(&p.bb);
        cb.grow(p.c);
    }
    let me = nodes.len();
    nodes.push(Node {
        bmin: bb.min.map(pad_lo),
        bmax: bb.max.map(pad_hi),
        first_or_right: offset as u32,
        count: prims.len() as u32,
    });
    let n = prims.len();
    if n <= MAX_LEAF || depth >= MAX_DEPTH {
        return;
    }
    // Binned SAH.
    let mut best: Option<(f64, usize, f64)> = None; // (cost, axis, split coordinate)
                                                    // Bin only along the axis of largest centroid extent (3x cheaper build, near-equal trees).
    let ext3: [f64; 3] = (Vector3::from(cb.max) - Vector3::from(cb.min)).into();
    let big = if ext3[0] >= ext3[1] && ext3[0] >= ext3[2] {
        0
    } else if ext3[1] >= ext3[2] {
        1
    } else {
        2
    };
    for axis in [big] {
        let lo = cb.min[axis];
        let ext = cb.max[axis] - lo;
        if ext.partial_cmp(&1e-12) != Some(std::cmp::Ordering::Greater) {
            continue;
        }
        let scale = N_BINS as f64 / ext;
        let mut bins = [(Aabb::empty(), 0usize); N_BINS];
        for p in prims.iter() {
            let b = (((p.c[axis] - lo) * scale) as usize).min(N_BINS - 1);
            bins[b].0.merge(&p.bb);
            bins[b].1 += 1;
        }
        let mut right_area = [0.0; N_BINS];
        let mut right_cnt = [0usize; N_BINS];
        let mut acc = Aabb::empty();
        let mut cnt = 0;
        for i in (1..N_BINS).rev() {
            acc.merge(&bins[i].0);
            cnt += bins[i].1;
            right_area[i] = acc.area();
            right_cnt[i] = cnt;
        }
        let mut lacc = Aabb::empty();
        let mut lcnt = 0;
        for i in 0..N_BINS - 1 {
            lacc.merge(&bins[i].0);
            lcnt += bins[i].1;
            if lcnt == 0 || right_cnt[i + 1] == 0 {
                continue;
            }
            let cost = lacc.area() * lcnt as f64 + right_area[i + 1] * right_cnt[i + 1] as f64;
            if best.is_none_or(|b| cost < b.0) {
                best = Some((cost, axis, lo + (i + 1) as f64 / scale));
            }
        }
    }
    let leaf_cost = bb.area() * n as f64;
    let (axis, split) = match best {
        Some((cost, axis, split)) if cost < leaf_cost || n > 16 => (axis, split),
        _ => return,
    };
    // Stable partition keeps the build deterministic.
    let mut mid = partition(prims, |p| p.c[axis] < split);
    if mid == 0 || mid == n {
        mid = n / 2; // all centroids in one bin (cannot happen with ext > 0, kept as a guard)
    }
    nodes[me].count = 0;
    let (l, r) = prims.split_at_mut(mid);
    build_rec(l, offset, nodes, depth + 1);
    nodes[me].first_or_right = nodes.len() as u32;
    build_rec(r, offset + mid, nodes, depth + 1);
}

fn partition(prims: &mut [Prim], pred: impl Fn(&Prim) -> bool) -> usize {
    let mut i = 0;
    for j in 0..prims.len() {
        if pred(&prims[j]) {
            prims.swap(i, j);
            i += 1;
        }
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::test_support::lcg;

    fn quad(z: f64, h: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        (
            vec![[-h, -h, z], [h, -h, z], [h, h, z], [-h, h, z]],
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    #[test]
    fn hits_and_misses_a_square() {
        let (v, t) = quad(5.0, 5.0);
        let b = Bvh::build(&v, &t).unwrap();
        assert!(b.any_hit([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 1e9));
        // exactly through the shared diagonal: must not leak
        assert!(b.any_hit([1.0, 1.0, 0.0], [0.0, 0.0, 1.0], 1e9));
        assert!(!b.any_hit([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 4.9));
        assert!(!b.any_hit([0.0, 0.0, 0.0], [0.0, 0.0, -1.0], 1e9));
        assert!(!b.any_hit([6.0, 0.0, 0.0], [0.0, 0.0, 1.0], 1e9));
        // 45 deg: reaches x = 5 at z = 5 -> edge, x slightly beyond misses
        assert!(!b.any_hit([0.1, 0.0, 0.0], [1.0, 0.0, 1.0], 1e9));
        let (t_hit, _) = b
            .closest_hit([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 1e9)
            .unwrap();
        assert!((t_hit - 5.0).abs() < 1e-12);
    }

    #[test]
    fn matches_brute_force_on_random_soup() {
        // Deterministic LCG soup; BVH answers must equal testing every triangle.
        let mut rnd = lcg(12345);
        let mut v = Vec::new();
        let mut t = Vec::new();
        for i in 0..2000u32 {
            let c = [rnd() * 20.0, rnd() * 20.0, rnd() * 20.0];
            for _ in 0..3 {
                v.push([c[0] + rnd() - 0.5, c[1] + rnd() - 0.5, c[2] + rnd() - 0.5]);
            }
            t.push([3 * i, 3 * i + 1, 3 * i + 2]);
        }
        let b = Bvh::build(&v, &t).unwrap();
        let tris: Vec<Tri> = t
            .iter()
            .map(|tr| {
                let v0 = Vector3::from(v[tr[0] as usize]);
                Tri {
                    v0,
                    e1: Vector3::from(v[tr[1] as usize]) - v0,
                    e2: Vector3::from(v[tr[2] as usize]) - v0,
                }
            })
            .collect();
        for _ in 0..2000 {
            let o = [rnd() * 20.0, rnd() * 20.0, rnd() * 20.0];
            let d = [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5];
            let brute = tris
                .iter()
                .filter_map(|tr| intersect(tr, o, d, 1e9))
                .fold(f64::INFINITY, f64::min);
            let got = b
                .closest_hit(o, d, 1e9)
                .map(|x| x.0)
                .unwrap_or(f64::INFINITY);
            assert_eq!(brute, got);
            assert_eq!(brute.is_finite(), b.any_hit(o, d, 1e9));
        }
    }

    /// Moller and Trumbore as published: the barycentric coordinates divided out first.
    fn moller_trumbore(tr: &Tri, o: [f64; 3], d: [f64; 3], t_max: f64) -> Option<f64> {
        const EDGE_TOL: f64 = 1e-10;
        let (o, d) = (Vector3::from(o), Vector3::from(d));
        let p = d.cross(&tr.e2);
        let det = tr.e1.dot(&p);
        if det.abs() < 1e-300 {
            return None;
        }
        let inv = 1.0 / det;
        let s = o - tr.v0;
        let u = s.dot(&p) * inv;
        if !(-EDGE_TOL..=1.0 + EDGE_TOL).contains(&u) {
            return None;
        }
        let q = s.cross(&tr.e1);
        let v = d.dot(&q) * inv;
        if v < -EDGE_TOL || u + v > 1.0 + EDGE_TOL {
            return None;
        }
        let t = tr.e2.dot(&q) * inv;
        (t > T_MIN_M && t < t_max).then_some(t)
    }

    #[test]
    fn the_triangle_test_is_moller_trumbores() {
        // Rays at random, and aimed at the corners and edges, where the barycentric bounds
        // decide: the same hits, bit for bit the same distances, from either side.
        let mut rnd = lcg(3);
        let (mut hits, mut rays) = (0, 0);
        for _ in 0..300 {
            let v = [(); 3].map(|_| [rnd() * 4.0, rnd() * 4.0, rnd() * 4.0]);
            let v0 = Vector3::from(v[0]);
            let tr = Tri {
                v0,
                e1: Vector3::from(v[1]) - v0,
                e2: Vector3::from(v[2]) - v0,
            };
            for _ in 0..100 {
                let o = [rnd() * 20.0 - 8.0, rnd() * 20.0 - 8.0, rnd() * 20.0 - 8.0];
                // A point of the triangle's plane at barycentric (a, b), often on an edge.
                let pick = |x: f64| match (x * 6.0) as u32 {
                    0 => 0.0,
                    1 => 1.0,
                    _ => x * 1.2 - 0.1,
                };
                let (a, b) = (pick(rnd()), pick(rnd()));
                let target = tr.v0 + a * tr.e1 + b * tr.e2;
                let d = [target.x - o[0], target.y - o[1], target.z - o[2]];
                for t_max in [f64::INFINITY, 0.999, 1.0] {
                    let want = moller_trumbore(&tr, o, d, t_max);
                    assert_eq!(intersect(&tr, o, d, t_max), want, "{o:?} {d:?}");
                    hits += usize::from(want.is_some());
                    rays += 1;
                }
            }
        }
        // Both outcomes are exercised.
        assert!(hits > rays / 10 && hits < rays * 9 / 10, "{hits} of {rays}");
    }

    #[test]
    fn bad_input_is_reported() {
        let (v, _) = quad(0.0, 1.0);
        assert_eq!(
            Bvh::build(&v, &[[0, 1, 7]]).unwrap_err(),
            BvhError::IndexOutOfRange {
                tri: 0,
                index: 7,
                n_vertices: 4
            }
        );
        let mut v2 = v.clone();
        v2[2][1] = f64::NAN;
        assert!(matches!(
            Bvh::build(&v2, &[[0, 1, 2]]),
            Err(BvhError::NonFiniteVertex { index: 2, .. })
        ));
        let e = Bvh::build(&v, &[]).unwrap();
        assert!(!e.any_hit([0.0; 3], [0.0, 0.0, 1.0], 1.0));
    }
}
