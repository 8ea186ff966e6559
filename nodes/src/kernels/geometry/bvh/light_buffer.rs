//! Many rays from one origin: the light buffer of Haines and Greenberg (1986, "The light buffer:
//! a shadow-testing accelerator", IEEE Computer Graphics and Applications 6(9)).
//!
//! A cube is centred on the origin and each of its faces split into `n x n` cells of direction.
//! Every triangle is listed in each cell its central projection overlaps: the triangle is clipped
//! to the face's frustum (widened by a relative 1e-6 so neighbouring faces overlap), projected,
//! and its bounding rectangle padded by more than the rounding and the barycentric tolerance of
//! the exact test. A ray from the origin then tests only its cell's triangles, with the BVH's own
//! ray-triangle test. The cell's list holds every triangle the ray can hit, so any-hit answers
//! are the tree's; closest hits are the same distance (an exact tie between two triangles may
//! name the other one).
//!
//! Building visits every triangle once, so it pays when an origin casts many rays against a
//! scene of comparable size: thousands of sky or gather directions from a point under a shell.
//! [`OriginRays`] makes that choice.

use super::{intersect, Bvh, Tri};
use crate::kernels::geometry::buckets::Buckets;

/// Relative widening of each face's frustum, so a direction on a cube edge is inside the
/// frustum of the face it is looked up in.
const FRUSTUM_WIDEN: f64 = 1e-6;

/// The triangles of a [`Bvh`] binned by the direction they are seen in from one origin.
#[derive(Clone, Debug)]
pub struct LightBuffer<'a> {
    bvh: &'a Bvh,
    origin: [f64; 3],
    /// Cells per face axis.
    n: usize,
    /// Per cell (face-major, then row, then column), its triangles (indices into the BVH's
    /// triangle array), ascending.
    cells: Buckets,
    /// Per listed (triangle, face): the triangle and its cell rectangle, built in the first pass.
    rects: Vec<(u32, CellRect)>,
}

#[derive(Clone, Copy, Debug)]
pub(super) struct CellRect {
    pub face: u8,
    pub i0: u16,
    pub i1: u16,
    pub j0: u16,
    pub j1: u16,
}

/// The cube face a direction belongs to: its largest component's axis `a` and sign `s`; the
/// face's in-plane axes follow cyclically.
#[inline]
fn face_of(d: [f64; 3]) -> Option<(usize, f64)> {
    let m = d.map(f64::abs);
    let a = if m[0] >= m[1] && m[0] >= m[2] {
        0
    } else if m[1] >= m[2] {
        1
    } else {
        2
    };
    (m[a] > 0.0).then(|| (a, d[a].signum()))
}

/// Face `2 a + (s < 0)`'s axis `a`, sign `s` and in-plane axes.
fn face_frame(face: u8) -> (usize, f64, usize, usize) {
    let a = face as usize / 2;
    let s = if face & 1 == 0 { 1.0 } else { -1.0 };
    (a, s, (a + 1) % 3, (a + 2) % 3)
}

/// The face (`2 a + (s < 0)`) whose frustum, narrowed by a relative `FRUSTUM_WIDEN` and by
/// `2 slack`, holds `v`: the points within `slack` of it are then looked up in that face only.
#[inline]
fn inner_face(v: [f64; 3], slack: f64) -> Option<u8> {
    let (a, s) = face_of(v)?;
    let face = 2 * a as u8 + u8::from(s < 0.0);
    in_inner_frustum(v, slack, face).then_some(face)
}

/// Whether `v` lies in the frustum of `face` narrowed as in [`inner_face`].
#[inline]
fn in_inner_frustum(v: [f64; 3], slack: f64, face: u8) -> bool {
    let (a, s, b, c) = face_frame(face);
    let side = v[b].abs().max(v[c].abs());
    s * v[a] * (1.0 - FRUSTUM_WIDEN) - 2.0 * slack >= side
}

impl<'a> LightBuffer<'a> {
    /// An empty buffer over `bvh` with `n x n` cells per face (1..=1024).
    pub fn new(bvh: &'a Bvh, n: usize) -> LightBuffer<'a> {
        let n = n.clamp(1, 1024);
        LightBuffer {
            bvh,
            origin: [f64::NAN; 3],
            n,
            cells: Buckets::new(),
            rects: Vec::new(),
        }
    }

    /// The origin the buffer was last aimed from.
    pub fn origin(&self) -> [f64; 3] {
        self.origin
    }

    /// Bins the triangles as seen from `origin` (reusing the allocations).
    pub fn aim(&mut self, origin: [f64; 3]) {
        self.origin = origin;
        let n = self.n;
        self.rects.clear();
        let rects = &mut self.rects;
        for (k, tri) in self.bvh.tris.iter().enumerate() {
            let slack = hit_slack(tri, origin);
            triangle_rects(tri, origin, slack, n, |r| rects.push((k as u32, r)));
        }
        let cell = move |f: u8, i: u16, j: u16| (f as usize * n + j as usize) * n + i as usize;
        let rects = &self.rects;
        // In triangle order, so each cell's list ascends.
        self.cells.fill(6 * n * n, || {
            rects.iter().flat_map(move |&(k, r)| {
                (r.j0..=r.j1).flat_map(move |j| (r.i0..=r.i1).map(move |i| (k, cell(r.face, i, j))))
            })
        });
    }

    /// The triangles a ray from the origin along `d` can hit.
    #[inline]
    fn candidates(&self, d: [f64; 3]) -> &[u32] {
        let Some(cell) = direction_cell(d, self.n) else {
            return &[];
        };
        self.cells.get(cell)
    }

    /// True when the ray `origin + t d`, `T_MIN_M < t < t_max`, hits a triangle (the answer of
    /// [`Bvh::any_hit`]).
    pub fn any_hit(&self, d: [f64; 3], t_max: f64) -> bool {
        let mut none = u32::MAX;
        self.any_hit_hint(d, t_max, &mut none)
    }

    /// [`LightBuffer::any_hit`] that first tests the triangle that blocked the previous ray
    /// (`hint`, an index into the tree's triangles; out of range for none) and updates it. Any
    /// triangle hit answers an any-hit query, so the answer is the same; neighbouring sky
    /// directions from one point mostly meet the same triangle.
    pub fn any_hit_hint(&self, d: [f64; 3], t_max: f64, hint: &mut u32) -> bool {
        let tris: &[Tri] = &self.bvh.tris;
        if let Some(tri) = tris.get(*hint as usize) {
            if intersect(tri, self.origin, d, t_max).is_some() {
                return true;
            }
        }
        match self
            .candidates(d)
            .iter()
            .find(|&&k| intersect(&tris[k as usize], self.origin, d, t_max).is_some())
        {
            Some(&k) => {
                *hint = k;
                true
            }
            None => false,
        }
    }

    /// The closest hit `(t, original triangle index)` with `T_MIN_M < t < t_max` (the distance
    /// of [`Bvh::closest_hit`]).
    pub fn closest_hit(&self, d: [f64; 3], t_max: f64) -> Option<(f64, usize)> {
        let mut best_t = t_max;
        let mut best = None;
        for &k in self.candidates(d) {
            if let Some(t) = intersect(&self.bvh.tris[k as usize], self.origin, d, best_t) {
                best_t = t;
                best = Some(k);
            }
        }
        best.map(|k| (best_t, self.bvh.order[k as usize] as usize))
    }
}

/// The cell (face-major, then row, then column, `n x n` per face) a direction from the origin
/// is looked up in, if it is not zero.
#[inline]
pub(super) fn direction_cell(d: [f64; 3], n: usize) -> Option<usize> {
    let (a, s) = face_of(d)?;
    let (b, c) = ((a + 1) % 3, (a + 2) % 3);
    let w = s * d[a];
    let index = |x: f64| (((x / w + 1.0) * 0.5 * n as f64) as usize).min(n - 1);
    let face = 2 * a + usize::from(s < 0.0);
    Some((face * n + index(d[c])) * n + index(d[b]))
}

/// How far from `tri` a point on a ray from `origin` can be and still count as a hit: the
/// barycentric tolerance of the exact test (the tree's `EDGE_TOL` of 1e-10 per edge, here 1e-9
/// of both edges) and the rounding of coordinates this large.
#[inline]
pub(super) fn hit_slack(tri: &Tri, origin: [f64; 3]) -> f64 {
    let l1 = |v: [f64; 3]| v[0].abs() + v[1].abs() + v[2].abs();
    let v0 = [
        tri.v0.x - origin[0],
        tri.v0.y - origin[1],
        tri.v0.z - origin[2],
    ];
    let scale = l1(origin) + l1(v0) + l1(tri.e1.into()) + l1(tri.e2.into());
    1e-9 * (l1(tri.e1.into()) + l1(tri.e2.into())) + 16.0 * f64::EPSILON * scale
}

/// The cell rectangles, one per cube face it is seen through, of `n x n` cells per face that
/// hold every direction from `origin` in which the exact test can hit `tri` (`slack` its
/// [`hit_slack`]).
#[inline]
pub(super) fn triangle_rects(
    tri: &Tri,
    origin: [f64; 3],
    slack: f64,
    n: usize,
    mut push: impl FnMut(CellRect),
) {
    let v0 = [
        tri.v0.x - origin[0],
        tri.v0.y - origin[1],
        tri.v0.z - origin[2],
    ];
    let q = [
        v0,
        [v0[0] + tri.e1.x, v0[1] + tri.e1.y, v0[2] + tri.e1.z],
        [v0[0] + tri.e2.x, v0[1] + tri.e2.y, v0[2] + tri.e2.z],
    ];
    // Most triangles lie well inside one face's frustum (it is convex, so their
    // corners' face is theirs) and need no clipping. A point inside a face's narrowed frustum
    // has that face's axis as its largest, so the first corner's face is the only candidate.
    match inner_face(q[0], slack) {
        Some(f) if q[1..].iter().all(|&v| in_inner_frustum(v, slack, f)) => {
            push(projected_rect(&q, slack, f, n))
        }
        _ => {
            for face in 0..6u8 {
                if let Some(r) = cell_rect(&q, slack, face, n) {
                    push(r);
                }
            }
        }
    }
}

/// The cells of `face` (`2 a + (s < 0)`) that the triangle `q` (relative to the origin; points
/// within `slack` of it can count as hits) covers, if any: the triangle clipped to the widened frustum
/// `s q_a (1 + FRUSTUM_WIDEN) >= |q_b|, |q_c|`, projected onto `q_a = s`.
fn cell_rect(q: &[[f64; 3]; 3], slack: f64, face: u8, n: usize) -> Option<CellRect> {
    let (a, s, b, c) = face_frame(face);
    if q.iter().all(|v| s * v[a] <= 0.0) {
        return None;
    }
    let planes = [(b, 1.0), (b, -1.0), (c, 1.0), (c, -1.0)];
    let g = |v: &[f64; 3], (k, sign): (usize, f64)| s * v[a] * (1.0 + FRUSTUM_WIDEN) - sign * v[k];
    if planes.iter().any(|&p| q.iter().all(|v| g(v, p) < 0.0)) {
        return None;
    }
    // In front of the face's plane, the triangle projects onto it as a triangle that holds the
    // projection of its clipped part: the corners' rectangle, clamped to the face, holds that
    // part's cells, without the clipping (the common case of a triangle across a face's edge).
    // Its nearest corner is no farther than the clipped part's, so the padding is no smaller.
    if q.iter().all(|v| s * v[a] > 0.0) {
        return Some(projected_rect(q, slack, face, n));
    }
    let mut poly = [[0.0; 3]; 8];
    let mut len = 3;
    poly[..3].copy_from_slice(q);
    for plane in planes {
        let g = |v: &[f64; 3]| g(v, plane);
        let mut out = [[0.0; 3]; 8];
        let mut m = 0;
        for i in 0..len {
            let (p, r) = (poly[i], poly[(i + 1) % len]);
            let (gp, gr) = (g(&p), g(&r));
            if gp >= 0.0 {
                out[m] = p;
                m += 1;
            }
            if (gp >= 0.0) != (gr >= 0.0) {
                let t = gp / (gp - gr);
                out[m] = [
                    p[0] + t * (r[0] - p[0]),
                    p[1] + t * (r[1] - p[1]),
                    p[2] + t * (r[2] - p[2]),
                ];
                m += 1;
            }
        }
        // A convex polygon cut by four planes has at most 7 corners.
        poly = out;
        len = m.min(7);
        if len == 0 {
            return None;
        }
    }
    Some(projected_rect(&poly[..len], slack, face, n))
}

/// The cells of `face` covered by the polygon `poly` (relative to the origin), which lies in the
/// face's widened frustum.
fn projected_rect(poly: &[[f64; 3]], slack: f64, face: u8, n: usize) -> CellRect {
    let (a, s, b, c) = face_frame(face);
    let w_min = poly.iter().map(|v| s * v[a]).fold(f64::INFINITY, f64::min);
    let last = (n - 1) as u16;
    // The origin within the slack of the triangle: it can be hit in any direction of the face.
    if w_min <= 2.0 * slack + f64::MIN_POSITIVE {
        return CellRect {
            face,
            i0: 0,
            i1: last,
            j0: 0,
            j1: last,
        };
    }
    let (mut u0, mut u1, mut v0, mut v1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for v in poly {
        // The product by the reciprocal rounds differently from the quotients, by far less
        // than the padding's 1e-6.
        let r = 1.0 / (s * v[a]);
        let (u, t) = (v[b] * r, v[c] * r);
        u0 = u0.min(u);
        u1 = u1.max(u);
        v0 = v0.min(t);
        v1 = v1.max(t);
    }
    // The hit points the tolerance admits lie within `slack` of the triangle, which moves their
    // projection by at most 2 slack / w; the rest covers rounding.
    let pad = 1e-6 + 4.0 * slack / w_min;
    let index = |x: f64| (((x + 1.0) * 0.5 * n as f64).max(0.0) as usize).min(n - 1) as u16;
    CellRect {
        face,
        i0: index(u0 - pad),
        i1: index(u1 + pad),
        j0: index(v0 - pad),
        j1: index(v1 + pad),
    }
}

/// Whether `rays_per_origin` rays from each origin pay for seeing every triangle of `bvh` from
/// it (a light buffer's binning, a [`super::RayFan`]'s sweep) rather than tracing them through the
/// tree: seeing a triangle costs about as much as a ray through the tree.
pub fn many_rays_per_origin(bvh: &Bvh, rays_per_origin: usize) -> bool {
    rays_per_origin >= 256 && 4 * rays_per_origin >= bvh.len()
}

/// Rays cast from one origin after another: through a light buffer when each origin casts enough
/// rays to pay for binning the scene, else through the tree. Both give the tree's answers.
pub struct OriginRays<'a> {
    bvh: &'a Bvh,
    buffer: Option<LightBuffer<'a>>,
    origin: [f64; 3],
    /// The tree's leaf, or the buffer's triangle, that blocked the last any-hit ray.
    hint: u32,
}

impl<'a> OriginRays<'a> {
    /// For about `rays_per_origin` rays from each origin into `bvh`.
    pub fn new(bvh: &'a Bvh, rays_per_origin: usize) -> OriginRays<'a> {
        if many_rays_per_origin(bvh, rays_per_origin) {
            let n = ((rays_per_origin as f64 / 6.0).sqrt().ceil() as usize).clamp(4, 64);
            OriginRays::through_buffer(bvh, n)
        } else {
            OriginRays::through_tree(bvh)
        }
    }

    /// Every ray through the tree.
    pub fn through_tree(bvh: &'a Bvh) -> OriginRays<'a> {
        OriginRays {
            bvh,
            buffer: None,
            origin: [f64::NAN; 3],
            hint: 0,
        }
    }

    /// Every ray through a light buffer of `n x n` cells per cube face.
    pub fn through_buffer(bvh: &'a Bvh, n: usize) -> OriginRays<'a> {
        OriginRays {
            buffer: Some(LightBuffer::new(bvh, n)),
            ..OriginRays::through_tree(bvh)
        }
    }

    /// The origin of the next rays.
    pub fn aim(&mut self, origin: [f64; 3]) {
        self.origin = origin;
        if let Some(b) = &mut self.buffer {
            b.aim(origin);
        }
    }

    /// [`Bvh::any_hit`] from the origin.
    pub fn any_hit(&mut self, d: [f64; 3], t_max: f64) -> bool {
        match &self.buffer {
            Some(b) => b.any_hit_hint(d, t_max, &mut self.hint),
            None => self.bvh.any_hit_hint(self.origin, d, t_max, &mut self.hint),
        }
    }

    /// [`Bvh::closest_hit`] from the origin.
    pub fn closest_hit(&mut self, d: [f64; 3], t_max: f64) -> Option<(f64, usize)> {
        match &self.buffer {
            Some(b) => b.closest_hit(d, t_max),
            None => self.bvh.closest_hit(self.origin, d, t_max),
        }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::kernels::test_support::lcg;

    /// A random soup, with some triangles right next to the origins, some huge and some
    /// degenerate.
    pub(in super::super) fn soup(rnd: &mut impl FnMut() -> f64) -> Bvh {
        soup_of(rnd, 1500, (50, 30.0), 1.0, Some(97))
    }

    /// `count` separate triangles of `small` m about random centres in a 20 m cube, every
    /// `big.0`-th of `big.1` m, every `degenerate`-th with two corners at one point.
    pub(in super::super) fn soup_of(
        rnd: &mut impl FnMut() -> f64,
        count: u32,
        big: (u32, f64),
        small: f64,
        degenerate: Option<u32>,
    ) -> Bvh {
        let mut v = Vec::new();
        let mut t = Vec::new();
        for i in 0..count {
            let size = if i % big.0 == 0 { big.1 } else { small };
            let c = [rnd() * 20.0, rnd() * 20.0, rnd() * 20.0];
            for _ in 0..3 {
                v.push([
                    c[0] + size * (rnd() - 0.5),
                    c[1] + size * (rnd() - 0.5),
                    c[2] + size * (rnd() - 0.5),
                ]);
            }
            if degenerate.is_some_and(|k| i % k == 0) {
                let l = v.len();
                v[l - 1] = v[l - 2];
            }
            t.push([3 * i, 3 * i + 1, 3 * i + 2]);
        }
        Bvh::build(&v, &t).unwrap()
    }

    /// `count` random directions, then the cube's axes, edges and corners, and zero, none of
    /// them normalised.
    pub(in super::super) fn directions(
        rnd: &mut impl FnMut() -> f64,
        count: usize,
    ) -> Vec<[f64; 3]> {
        let mut dirs: Vec<[f64; 3]> = (0..count)
            .map(|_| [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5])
            .collect();
        for x in [-1.0, 0.0, 1.0] {
            for y in [-1.0, 0.0, 1.0] {
                for z in [-1.0, 0.0, 1.0] {
                    dirs.push([x * 3.0, y * 3.0, z * 3.0]);
                }
            }
        }
        dirs
    }

    #[test]
    fn answers_as_the_tree_does() {
        let mut rnd = lcg(7);
        let bvh = soup(&mut rnd);
        for n in [1, 3, 16, 40] {
            let mut lb = LightBuffer::new(&bvh, n);
            // Carried over rays and origins, as the radiation kernels do.
            let mut hint = u32::MAX;
            for _ in 0..40 {
                let o = [rnd() * 20.0, rnd() * 20.0, rnd() * 20.0];
                lb.aim(o);
                for d in directions(&mut rnd, 300) {
                    for t_max in [f64::INFINITY, 5.0] {
                        let tree = bvh.any_hit(o, d, t_max);
                        assert_eq!(lb.any_hit(d, t_max), tree, "{o:?} {d:?}");
                        assert_eq!(lb.any_hit_hint(d, t_max, &mut hint), tree, "{o:?} {d:?}");
                        assert_eq!(
                            lb.closest_hit(d, t_max).map(|h| h.0),
                            bvh.closest_hit(o, d, t_max).map(|h| h.0)
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn rays_through_a_triangles_corners_and_from_its_surface() {
        // Rays at a triangle's vertices and edges, whose projection sits on its rectangle's
        // border, and from origins a hair above the triangle, where it fills whole faces.
        let v = vec![
            [-1.0, -1.0, 2.0],
            [3.0, -1.0, 2.0],
            [-1.0, 3.0, 2.0],
            [0.0, 0.0, 0.0],
        ];
        let bvh = Bvh::build(&v, &[[0, 1, 2]]).unwrap();
        let mut lb = LightBuffer::new(&bvh, 8);
        for o in [
            [0.0, 0.0, 0.0],
            [0.5, 0.5, 2.0 - 1e-12],
            [0.5, 0.5, 2.0 + 1e-9],
        ] {
            lb.aim(o);
            let mut targets: Vec<[f64; 3]> = v[..3].to_vec();
            for (p, q) in [(0, 1), (1, 2), (2, 0)] {
                targets.push([0.5 * (v[p][0] + v[q][0]), 0.5 * (v[p][1] + v[q][1]), 2.0]);
            }
            targets.push([0.0, 0.0, 2.0]);
            for p in targets {
                for d in [[p[0] - o[0], p[1] - o[1], p[2] - o[2]], [0.3, -0.2, -1.0]] {
                    assert_eq!(
                        lb.any_hit(d, f64::INFINITY),
                        bvh.any_hit(o, d, f64::INFINITY)
                    );
                }
            }
        }
    }

    #[test]
    fn a_point_in_a_faces_narrowed_frustum_has_that_face() {
        // The rectangles take the first corner's face and test the others against its
        // frustum alone: the same as each corner's own face, on cube edges and diagonals
        // (ties between axes), a hair off them and at random.
        let mut rnd = lcg(31);
        let mut inside = 0;
        for i in 0..20_000 {
            let pick = |x: f64| match (x * 5.0) as u32 {
                0 => 1.0,
                1 => -1.0,
                2 => 1.0 + 1e-7,
                _ => x * 4.0 - 2.0,
            };
            let v = [pick(rnd()), pick(rnd()), pick(rnd())].map(|x| x * 10f64.powi(i % 7 - 3));
            let slack = [0.0, 1e-12, 1e-3 * rnd()][i as usize % 3];
            for face in 0..6u8 {
                if in_inner_frustum(v, slack, face) {
                    assert_eq!(inner_face(v, slack), Some(face), "{v:?} {slack}");
                    inside += 1;
                }
            }
        }
        assert!(inside > 5_000, "{inside}");
    }

    #[test]
    fn origin_rays_take_either_path_with_the_same_answers() {
        let mut rnd = lcg(11);
        let bvh = soup(&mut rnd);
        let mut tree = OriginRays::new(&bvh, 10);
        let mut buffered = OriginRays::new(&bvh, 5000);
        assert!(tree.buffer.is_none() && buffered.buffer.is_some());
        for _ in 0..20 {
            let o = [rnd() * 20.0, rnd() * 20.0, rnd() * 20.0];
            tree.aim(o);
            buffered.aim(o);
            for _ in 0..200 {
                let d = [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5];
                assert_eq!(
                    tree.any_hit(d, f64::INFINITY),
                    buffered.any_hit(d, f64::INFINITY)
                );
                assert_eq!(
                    tree.closest_hit(d, f64::INFINITY).map(|h| h.0),
                    buffered.closest_hit(d, f64::INFINITY).map(|h| h.0)
                );
            }
        }
    }
}
