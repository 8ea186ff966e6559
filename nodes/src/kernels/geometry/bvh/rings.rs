//! Sky rays from one origin after another, answered by counting the scene's layers along rings
//! of equal altitude.
//!
//! A sky's rays lie on a few rings of one altitude each (a row of patches split into sub-rows).
//! From an origin, the number of triangles the ray along `d` passes through changes only where
//! `d` crosses the central projection of a silhouette edge: an edge of one triangle (a boundary),
//! or one whose triangles are both seen from the same side (a fold). Where two triangles meet
//! seen from opposite sides, the ray leaves one as it enters the other. Seen from under a shell
//! that is its free edges: a hundred or so, against thousands of triangles and rays.
//!
//! So per origin:
//! 1. each triangle's orientation as seen from the origin (the sign of the triple product of its
//!    corners), and from those the silhouette edges and how many layers each adds on its side;
//! 2. where each silhouette crosses each ring (a great-circle arc against a circle of altitude,
//!    solved in closed form), in azimuth;
//! 3. one reference ray counted exactly, carried down a meridian to every ring by the
//!    silhouettes crossing the meridian;
//! 4. a walk round each ring, adding the layers at each crossing: a ray is blocked where the
//!    count is above zero.
//!
//! A ray through no layer meets nothing at any length, so the count also answers rays of a
//! finite length (the tree checks only those it finds blocked). A ray through exactly one layer
//! has that layer's triangle as its closest hit: it is found by walking across the triangles,
//! edge by edge, from the triangle of the ray before it on its ring, and the tree's own test of
//! that triangle gives the distance. Rays below the horizon (an underside's view of the floor)
//! are counted on the scene mirrored in the horizontal plane, where they are above it.
//!
//! Every decision has a margin. A ray near a silhouette (or near where a ring touches one) is
//! traced through the tree, and an origin where a decision is too close to call (a triangle seen
//! edge-on, an origin almost on a triangle, no clear meridian) is traced as a fan. The margin
//! round a silhouette is [`NEAR_RAD`], grown by its triangles' size over its distance from the
//! origin: the tree's test widens each triangle by 1e-10 of its size, an angle that grows as
//! the edge comes nearer. Outside those margins the count's answer is the tree's: a ray that far
//! from every silhouette is that far inside or outside the union of the triangles. The answers are therefore the tree's
//! (`answers_as_the_tree_does` checks them on shells, folds and soups).

use std::collections::{BTreeMap, HashMap};
use std::f64::consts::{PI, TAU};

use nalgebra::Vector3;

use super::{l1, Bvh, FanTracer, RayFan, T_MIN_M};

/// Angular distance, rad, within which a ray is traced through the tree instead of counted, for
/// a silhouette no nearer the origin than its triangles' size: a thousand times the tree test's
/// widening of a triangle (1e-10 of its size) seen from as far as it is large. A nearer
/// silhouette's margin grows as its size over its distance.
const NEAR_RAD: f64 = 1e-7;
/// Difference of altitude sines within which a ring is taken to touch a silhouette's end or
/// highest point, where the two run side by side and crossings are ill-conditioned.
const TOUCH: f64 = 1e-4;
/// An origin closer than this to a triangle's plane is traced as a fan, m.
const PLANE_GAP_M: f64 = 1e-6;
/// Barycentric margin of the reference ray's exact count.
const REFERENCE_MARGIN: f64 = 1e-9;
/// Azimuths (rad) of the meridians tried in turn to carry the reference count to the rings.
const MERIDIANS: [f64; 6] = [0.3217, 2.1071, 4.2259, 1.1447, 3.3069, 5.4413];
/// Fewest rays on a ring; rays on smaller rings are traced through the tree.
const MIN_RING: usize = 4;
/// Most steps of the walk across the triangles to a ray's one layer (past it, the tree).
const WALK_STEPS: usize = 64;
/// Barycentric margin within which a ray's one layer is left to the tree: a ray that near an
/// edge of its triangle may be missed by the tree's test of it. (The neighbours' widening
/// across its edges is kept off by an angular margin, as round a silhouette.)
const WALK_MARGIN: f64 = 1e-7;
/// No neighbour across an edge: a boundary, or an edge of more than two triangles.
const NO_TRIANGLE: u32 = u32::MAX;

/// The scene's triangles as a surface: shared corners welded, and per edge the triangles on it.
#[derive(Clone, Debug)]
struct Edges {
    points: Vec<Vector3<f64>>,
    /// Per triangle of the tree (its order), the welded corners.
    tris: Vec<[u32; 3]>,
    /// Per triangle, `(p1 - p0) x (p2 - p0)` of its welded corners, its length (twice the
    /// area, m2) and the product of its edges' 1-norms (for the rounding bound).
    normal: Vec<Vector3<f64>>,
    double_area: Vec<f64>,
    edge_l1: Vec<f64>,
    /// Per edge, its corners (ascending), and two triangles on it, each with the sign that
    /// turns the triangle's orientation into the side of the edge it lies on (0 for none: a
    /// boundary edge). An edge of more than two triangles is listed once per two.
    ends: Vec<[u32; 2]>,
    sides: Vec<[(u32, i8); 2]>,
    /// Per triangle, the triangle across each of its edges `(c0, c1)`, `(c1, c2)`, `(c2, c0)`
    /// ([`NO_TRIANGLE`] for none or for more than one).
    neighbours: Vec<[u32; 3]>,
    /// Per edge, its length and the longest edge of the triangles on it and round its two
    /// corners (the tree's widening of any of them may reach past the edge), m.
    length: Vec<f64>,
    size: Vec<f64>,
    /// Per triangle, the longest edge of the triangles round its three corners, m: those whose
    /// widening may reach across its edges.
    reach: Vec<f64>,
}

impl Edges {
    /// `None` for a scene with a degenerate triangle (two corners at one point, or no area):
    /// its edges do not bound it, so its rays stay with the fan. With `mirror` the scene is
    /// taken mirrored in the horizontal plane (z to -z), for rays below the horizon.
    fn new(bvh: &Bvh, mirror: bool) -> Option<Edges> {
        let mut welded = vec![u32::MAX; bvh.vertices.len()];
        let mut by_bits: HashMap<[u64; 3], u32> = HashMap::new();
        let mut points = Vec::new();
        let mut id = |i: u32| -> u32 {
            let i = i as usize;
            if welded[i] == u32::MAX {
                // + 0.0 makes -0 and 0 one point.
                let v = framed(bvh.vertices[i], mirror).map(|x| x + 0.0);
                welded[i] = *by_bits.entry(v.map(f64::to_bits)).or_insert_with(|| {
                    points.push(Vector3::from(v));
                    (points.len() - 1) as u32
                });
            }
            welded[i]
        };
        let tris: Vec<[u32; 3]> = bvh.corners.iter().map(|c| c.map(&mut id)).collect();
        let mut normal = Vec::with_capacity(tris.len());
        let mut double_area = Vec::with_capacity(tris.len());
        let mut edge_l1 = Vec::with_capacity(tris.len());
        let mut longest = Vec::with_capacity(tris.len());
        let mut entries: Vec<([u32; 2], u32, i8)> = Vec::with_capacity(3 * tris.len());
        for (k, &[a, b, c]) in tris.iter().enumerate() {
            if a == b || b == c || c == a {
                return None;
            }
            let (pa, pb, pc) = (points[a as usize], points[b as usize], points[c as usize]);
            let n = (pb - pa).cross(&(pc - pa));
            let area2 = n.norm();
            if area2.is_nan() || area2 <= 0.0 {
                return None;
            }
            longest.push((pb - pa).norm().max((pc - pb).norm()).max((pa - pc).norm()));
            normal.push(n);
            double_area.push(area2);
            edge_l1.push(l1(&(pb - pa)) * l1(&(pc - pa)));
            for (x, y) in [(a, b), (b, c), (c, a)] {
                let parity = if x < y { 1 } else { -1 };
                entries.push(([x.min(y), x.max(y)], k as u32, parity));
            }
        }
        entries.sort_unstable();
        let (mut ends, mut sides) = (Vec::new(), Vec::new());
        for &(key, k, parity) in &entries {
            let open = sides.last().is_some_and(|s: &[(u32, i8); 2]| s[1].1 == 0);
            match ends.last() == Some(&key) && open {
                true => sides.last_mut().expect("listed")[1] = (k, parity),
                false => {
                    ends.push(key);
                    sides.push([(k, parity), (0, 0)]);
                }
            }
        }
        let mut neighbours = vec![[NO_TRIANGLE; 3]; tris.len()];
        for group in entries.chunk_by(|x, y| x.0 == y.0) {
            if let [(key, k, _), (_, l, _)] = *group {
                for (from, to) in [(k, l), (l, k)] {
                    let t = tris[from as usize];
                    let at = (0..3)
                        .find(|&j| {
                            let (x, y) = (t[j], t[(j + 1) % 3]);
                            [x.min(y), x.max(y)] == key
                        })
                        .expect("the edge is the triangle's");
                    neighbours[from as usize][at] = to;
                }
            }
        }
        let mut at_point = vec![0.0f64; points.len()];
        for (t, &l) in tris.iter().zip(&longest) {
            for &p in t {
                at_point[p as usize] = at_point[p as usize].max(l);
            }
        }
        // The triangles round the two corners include those on the edge.
        let size = ends
            .iter()
            .map(|&[a, b]| at_point[a as usize].max(at_point[b as usize]))
            .collect();
        let length = ends
            .iter()
            .map(|&[a, b]| (points[b as usize] - points[a as usize]).norm())
            .collect();
        let reach = tris
            .iter()
            .map(|t| t.iter().map(|&p| at_point[p as usize]).fold(0.0, f64::max))
            .collect();
        Some(Edges {
            points,
            tris,
            normal,
            double_area,
            edge_l1,
            ends,
            sides,
            neighbours,
            length,
            size,
            reach,
        })
    }
}

/// `v`, mirrored in the horizontal plane when `mirror`.
#[inline]
fn framed(v: [f64; 3], mirror: bool) -> [f64; 3] {
    match mirror {
        true => [v[0], v[1], -v[2]],
        false => v,
    }
}

/// A set of directions grouped in rings of one altitude, with the scene's edges: the plan of
/// [`RingTracer`]. The rings lie above the horizon (a sky's) or, mirrored, below it.
#[derive(Clone, Debug)]
pub struct SkyRings {
    dirs: Vec<[f64; 3]>,
    /// The rings are below the horizon: the counting works on the scene and the directions
    /// mirrored in the horizontal plane (`z` to `-z`), where they are above it.
    mirror: bool,
    /// Per ring (ascending altitude): its altitude's sine, cosine and range in `members`.
    rings: Vec<Ring>,
    /// The rays on rings, ring by ring, each ring's by azimuth: (azimuth, direction index).
    members: Vec<(f64, u32)>,
    /// Per direction, its position in `members` (`u32::MAX`: on no ring, traced through the
    /// tree).
    position: Vec<u32>,
    edges: Edges,
    /// For the origins where the count is not certain.
    fan: RayFan,
}

#[derive(Clone, Copy, Debug)]
struct Ring {
    z: f64,
    cos: f64,
    start: usize,
    end: usize,
}

impl SkyRings {
    /// The plan for `dirs` against `bvh`, when most directions are unit vectors on one side of
    /// the horizon (the side most of them are on) on rings of at least [`MIN_RING`] and the
    /// scene has no degenerate triangle (else `None`: trace a [`RayFan`]).
    pub fn new(bvh: &Bvh, dirs: &[[f64; 3]]) -> Option<SkyRings> {
        let below = dirs.iter().filter(|d| d[2] < 0.0).count();
        let mirror = 2 * below > dirs.len();
        let mut by_z: BTreeMap<u64, Vec<u32>> = BTreeMap::new();
        let mut loose = Vec::new();
        for (i, d) in dirs.iter().enumerate() {
            let d = framed(*d, mirror);
            let norm = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            // Off the zenith by more than 0.08 degrees, so every ray's azimuth is well defined.
            if (norm - 1.0).abs() <= 1e-12 && d[2] > 0.0 && d[2] < 1.0 - 1e-6 {
                by_z.entry(d[2].to_bits()).or_default().push(i as u32);
            } else {
                loose.push(i as u32);
            }
        }
        let (mut rings, mut members) = (Vec::new(), Vec::new());
        for (z, ids) in by_z {
            if ids.len() < MIN_RING {
                loose.extend(ids);
                continue;
            }
            let z = f64::from_bits(z);
            let start = members.len();
            members.extend(ids.iter().map(|&i| {
                let d = framed(dirs[i as usize], mirror);
                (d[1].atan2(d[0]), i)
            }));
            members[start..].sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            rings.push(Ring {
                z,
                cos: (1.0 - z * z).sqrt(),
                start,
                end: members.len(),
            });
        }
        if rings.is_empty() || 20 * loose.len() > dirs.len() {
            return None;
        }
        let mut position = vec![u32::MAX; dirs.len()];
        for (q, m) in members.iter().enumerate() {
            position[m.1 as usize] = q as u32;
        }
        Some(SkyRings {
            dirs: dirs.to_vec(),
            mirror,
            rings,
            members,
            position,
            edges: Edges::new(bvh, mirror)?,
            fan: RayFan::new(dirs),
        })
    }

    /// How many directions were given.
    pub fn len(&self) -> usize {
        self.dirs.len()
    }

    /// True when no directions were given.
    pub fn is_empty(&self) -> bool {
        self.dirs.is_empty()
    }

    /// The index of the first ring whose altitude sine is at least `z`.
    fn ring_at(&self, z: f64) -> usize {
        self.rings.partition_point(|r| r.z < z)
    }
}

/// A silhouette edge seen from the origin: its arc on the sphere of directions.
///
/// A point of the arc is `c u + s e` with `(c, s) = (cos a, sin a)`, `0 <= a <= arc`; its
/// altitude sine is `c u_z + s e_z`. Everything below works on such pairs, without angles.
#[derive(Clone, Copy, Debug)]
struct Silhouette {
    /// Layers added on the side of `u x e` (the arc's normal).
    layers: i32,
    /// Unit direction to the first end, and the unit vector normal to it in the arc's plane
    /// towards the second end.
    u: Vector3<f64>,
    e: Vector3<f64>,
    /// `(cos arc, sin arc)`: the second end.
    end: (f64, f64),
    /// The angular margin round the arc within which the tree's widening of its triangles may
    /// reach, rad.
    near: f64,
    /// Altitude sines of the two ends.
    z_u: f64,
    z_v: f64,
    /// The ends as seen from the origin (not normalised), for the meridian.
    w_u: Vector3<f64>,
    w_v: Vector3<f64>,
}

impl Silhouette {
    fn at(&self, (c, s): (f64, f64)) -> Vector3<f64> {
        c * self.u + s * self.e
    }

    /// Whether `(c, s)` lies on the arc strictly between its ends.
    fn inside(&self, (c, s): (f64, f64)) -> bool {
        s > 0.0 && self.end.0 * s - self.end.1 * c < 0.0
    }

    /// `(c, s)`, or the nearer end when it is off the arc (by rounding).
    fn clamp(&self, (c, s): (f64, f64)) -> (f64, f64) {
        if self.inside((c, s)) {
            (c, s)
        } else if c >= c * self.end.0 + s * self.end.1 {
            (1.0, 0.0)
        } else {
            self.end
        }
    }
}

/// A decision too close to call: the origin is traced as a fan.
struct Unsure;

/// Traces a [`SkyRings`] plan from one origin after another (one per thread: it holds the
/// per-origin state).
pub struct RingTracer<'a> {
    plan: &'a SkyRings,
    bvh: &'a Bvh,
    fan: FanTracer<'a>,
    /// Per point, from the origin: the vector to it and its 1-norm.
    w: Vec<Vector3<f64>>,
    l1: Vec<f64>,
    /// Per triangle, its orientation seen from the origin.
    sign: Vec<i8>,
    silhouettes: Vec<Silhouette>,
    /// Per ring: the silhouettes' crossings `(azimuth, layers added going east)` and the
    /// windows `(azimuth, half width)` whose rays are traced through the tree.
    events: Vec<Vec<(f64, i32)>>,
    windows: Vec<Vec<(f64, f64)>>,
    /// The silhouettes' crossings of the meridian: `(altitude sine, layers added going down)`,
    /// and per ring the count where the meridian meets it.
    meridian: Vec<(f64, i32)>,
    base: Vec<i32>,
    /// Per member: the layers its ray passes through (0, 1, or 2 for two or more), and whether
    /// to trace it through the tree instead.
    layers: Vec<u8>,
    near: Vec<bool>,
    /// The origin aimed at, whether it was traced as a fan and the fan's answers.
    origin: [f64; 3],
    as_fan: bool,
    fan_hit: Vec<bool>,
    /// Rays whose one layer the walk found, and those left to the tree.
    pub walked: usize,
    pub walks_failed: usize,
    /// Origins traced so far, and how many of them as a fan.
    pub origins: usize,
    pub fanned: usize,
}

impl<'a> RingTracer<'a> {
    /// A tracer of `plan` against `bvh`, the tree the plan was made for.
    pub fn new(plan: &'a SkyRings, bvh: &'a Bvh) -> RingTracer<'a> {
        debug_assert_eq!(plan.edges.tris.len(), bvh.len(), "the plan's own tree");
        RingTracer {
            plan,
            bvh,
            fan: FanTracer::new(&plan.fan, bvh),
            w: Vec::new(),
            l1: Vec::new(),
            sign: Vec::new(),
            silhouettes: Vec::new(),
            events: vec![Vec::new(); plan.rings.len()],
            windows: vec![Vec::new(); plan.rings.len()],
            meridian: Vec::new(),
            base: vec![0; plan.rings.len()],
            layers: vec![0; plan.members.len()],
            near: vec![false; plan.members.len()],
            origin: [f64::NAN; 3],
            as_fan: false,
            fan_hit: Vec::new(),
            walked: 0,
            walks_failed: 0,
            origins: 0,
            fanned: 0,
        }
    }

    /// Aims at `origin`: counts the layers along the rings, or, where a decision is too close
    /// to call, traces the fan with the rays' length limits `t_max(i)` (`None`: not traced).
    pub fn aim(&mut self, origin: [f64; 3], t_max: impl Fn(usize) -> Option<f64>) {
        if self.counted_from(origin).is_err() {
            self.fan.any_hits(origin, t_max, &mut self.fan_hit);
        }
    }

    /// Counts the layers from `origin`, the origin aimed at from now on; an error where the
    /// origin is to be traced as a fan instead.
    fn counted_from(&mut self, origin: [f64; 3]) -> Result<(), Unsure> {
        self.origins += 1;
        self.origin = origin;
        let counted = self.count(origin);
        self.as_fan = counted.is_err();
        self.fanned += usize::from(self.as_fan);
        counted
    }

    /// Whether ray `i` from the origin aimed at hits a triangle before `t_max` (the limit given
    /// to [`RingTracer::aim`]): the answer of [`Bvh::any_hit`]. A ray through no layer meets
    /// nothing at any length; rays on no ring, near a silhouette, or through a layer that may
    /// lie beyond a finite `t_max` are traced through the tree.
    #[inline]
    pub fn blocked(&self, i: usize, t_max: f64) -> bool {
        if self.as_fan {
            return self.fan_hit[i];
        }
        let q = self.plan.position[i] as usize;
        if q == u32::MAX as usize || self.near[q] {
            return self.bvh.any_hit(self.origin, self.plan.dirs[i], t_max);
        }
        match self.layers[q] {
            0 => false,
            _ if t_max.is_infinite() => true,
            _ => self.bvh.any_hit(self.origin, self.plan.dirs[i], t_max),
        }
    }

    /// `hits[i]`: the closest hit `(t, original triangle index)` of the ray from `origin` along
    /// `d_i` with `T_MIN_M < t < t_max(i)`, the answer of [`Bvh::closest_hit`]; `None` where
    /// `t_max(i)` is. A ray through no layer has none; the triangle of a ray through one layer
    /// is found by walking across the triangles from the last ray's, the rays taken round each
    /// ring in turn; the others go through the tree.
    pub fn closest_hits(
        &mut self,
        origin: [f64; 3],
        t_max: impl Fn(usize) -> Option<f64>,
        hits: &mut Vec<Option<(f64, usize)>>,
    ) {
        if self.counted_from(origin).is_err() {
            self.fan.closest_hits(origin, t_max, hits);
            return;
        }
        let plan = self.plan;
        hits.clear();
        hits.resize(plan.len(), None);
        let tree = |i: usize, t: f64| self.bvh.traverse(origin, plan.dirs[i], t, false, None);
        for (i, &q) in plan.position.iter().enumerate() {
            if q == u32::MAX {
                hits[i] = t_max(i)
                    .and_then(|t| tree(i, t))
                    .map(|(t, k)| (t, self.bvh.order[k] as usize));
            }
        }
        // Where the next ray's walk starts: the triangle (tree order) of the last ray's hit on
        // this ring, or, for a ring's first ray, that of the ring below's first.
        let (mut last, mut ring_first) = (None, None);
        for ring in &plan.rings {
            last = ring_first.or(last);
            ring_first = None;
            for q in ring.start..ring.end {
                let i = plan.members[q].1 as usize;
                let Some(limit) = t_max(i) else {
                    continue;
                };
                let hit = match (self.near[q], self.layers[q]) {
                    (false, 0) => None,
                    // The one layer is the closest hit if it lies before the limit (its
                    // distance by the tree's own test of the triangle, the same bits).
                    (false, 1) => match last.and_then(|k| self.one_layer(k, i)) {
                        Some(hit) => {
                            self.walked += 1;
                            Some(hit).filter(|&(t, _)| t < limit)
                        }
                        None => {
                            self.walks_failed += 1;
                            tree(i, limit)
                        }
                    },
                    _ => tree(i, limit),
                };
                if let Some((_, k)) = hit {
                    last = Some(k);
                    ring_first = ring_first.or(last);
                }
                hits[i] = hit.map(|(t, k)| (t, self.bvh.order[k] as usize));
            }
        }
    }

    /// The distance to the one triangle the ray along direction `i` passes through and the
    /// triangle (tree order), found by walking from triangle `k` across the edges the ray lies
    /// beyond; `None` where the walk is left to the tree (a boundary on the way, too many
    /// steps, the ray near an edge).
    fn one_layer(&self, mut k: usize, i: usize) -> Option<(f64, usize)> {
        let edges = &self.plan.edges;
        let d = Vector3::from(framed(self.plan.dirs[i], self.plan.mirror));
        for _ in 0..WALK_STEPS {
            let t = edges.tris[k];
            let s = f64::from(self.sign[k]);
            let [a, b, c] = t.map(|p| &self.w[p as usize]);
            // The ray is beyond edge j where the cone over the edge turns it out: the triple
            // product of the edge's ends and the ray, with the triangle's orientation.
            let cones = [a.cross(b), b.cross(c), c.cross(a)];
            let beyond = cones.map(|n| s * n.dot(&d));
            let (j, least) = beyond
                .iter()
                .copied()
                .enumerate()
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .expect("three edges");
            if least > 0.0 {
                // The tree's widening of a triangle round a corner reaches across the edges:
                // the ray must be as far from each as from a silhouette ([`NEAR_RAD`], grown
                // by their size over the edge's distance). `beyond / |n|` is the sine of the
                // ray's angle to the edge's plane through the origin, `|n| / length` that
                // distance; past the triple product's rounding, below 12 eps of its 1-norms.
                let ends = [(a, b), (b, c), (c, a)];
                let l1 = t.map(|p| self.l1[p as usize]);
                let clear = (0..3).all(|j| {
                    let length = (ends[j].1 - ends[j].0).norm();
                    let n = cones[j].norm();
                    let rounding = 1e-14 * l1[j] * l1[(j + 1) % 3];
                    beyond[j] > NEAR_RAD * (edges.reach[k] * length).max(n) + rounding
                });
                return clear.then(|| self.hit_inside(k, i)).flatten();
            }
            let next = edges.neighbours[k][j];
            if next == NO_TRIANGLE {
                return None;
            }
            k = next as usize;
        }
        None
    }

    /// The tree's hit of ray `i` on triangle `k` (tree order), when the ray lies inside it by
    /// more than [`WALK_MARGIN`] of its barycentric coordinates (the tree's test, `intersect`,
    /// then accepts it at this distance).
    fn hit_inside(&self, k: usize, i: usize) -> Option<(f64, usize)> {
        let (o, d) = (self.origin, self.plan.dirs[i]);
        let tri = &self.bvh.tris[k];
        let (o3, d3) = (Vector3::from(o), Vector3::from(d));
        let p = d3.cross(&tri.e2);
        let det = tri.e1.dot(&p);
        let s = o3 - tri.v0;
        let q = s.cross(&tri.e1);
        let (u, v) = (s.dot(&p) / det, d3.dot(&q) / det);
        let m = WALK_MARGIN;
        if !(u > m && v > m && u + v < 1.0 - m) {
            return None;
        }
        // The distance as the tree's test computes it, to the same bits.
        let t = tri.e2.dot(&q) * (1.0 / det);
        (t > T_MIN_M).then_some((t, k))
    }

    /// `hit[i]`: whether the ray `origin + t d_i`, `T_MIN_M < t < t_max(i)`, hits a triangle
    /// (the answer of [`Bvh::any_hit`]); false where `t_max(i)` is `None`.
    pub fn any_hits(
        &mut self,
        origin: [f64; 3],
        t_max: impl Fn(usize) -> Option<f64>,
        hit: &mut Vec<bool>,
    ) {
        self.aim(origin, &t_max);
        hit.clear();
        hit.extend((0..self.plan.len()).map(|i| t_max(i).is_some_and(|t| self.blocked(i, t))));
    }

    /// Counts the layers along every ring from `o` into `blocked`, marking in `near` the rays
    /// too close to a silhouette to be decided by it.
    fn count(&mut self, o: [f64; 3]) -> Result<(), Unsure> {
        self.silhouettes_from(o)?;
        self.crossings();
        let meridian = self.meridian_counts(o)?;
        self.walk(meridian)
    }

    /// Step 1: the triangles' orientations from `o` and the edges where they do not cancel.
    fn silhouettes_from(&mut self, o: [f64; 3]) -> Result<(), Unsure> {
        let edges = &self.plan.edges;
        let o = Vector3::from(framed(o, self.plan.mirror));
        self.w.clear();
        self.w.extend(edges.points.iter().map(|p| p - o));
        self.l1.clear();
        self.l1.extend(self.w.iter().map(l1));
        self.sign.resize(edges.tris.len(), 0);
        let mut clear = true;
        for (k, (t, sign)) in edges.tris.iter().zip(&mut self.sign).enumerate() {
            // The triple product of the corners seen from the origin, `(p0 - o) . n`: its
            // rounding (and the normal's) is below 12 eps |p0 - o|_1 |e1|_1 |e2|_1, and it is
            // twice the area times the distance to the plane.
            let a = t[0] as usize;
            let det = self.w[a].dot(&edges.normal[k]);
            let bound =
                (1e-14 * self.l1[a] * edges.edge_l1[k]).max(PLANE_GAP_M * edges.double_area[k]);
            clear &= det.abs() > bound;
            *sign = if det > 0.0 { 1 } else { -1 };
        }
        if !clear {
            return Err(Unsure);
        }
        self.silhouettes.clear();
        for (e, (&[a, b], &[(k, p), (l, q)])) in edges.ends.iter().zip(&edges.sides).enumerate() {
            let layers = i32::from(p * self.sign[k as usize] + q * self.sign[l as usize]);
            if layers == 0 {
                continue;
            }
            let (w_u, w_v) = (self.w[a as usize], self.w[b as usize]);
            let (n_u, n_v) = (w_u.norm(), w_v.norm());
            let (u, v) = (w_u / n_u, w_v / n_v);
            let x = v - u.dot(&v) * u;
            let sx = x.norm();
            if sx.is_nan() || sx <= 1e-12 {
                return Err(Unsure);
            }
            // The origin's distance to the edge's line: |w_u x w_v| / length.
            let distance = n_u * n_v * sx / edges.length[e];
            self.silhouettes.push(Silhouette {
                layers,
                u,
                e: x / sx,
                end: (u.dot(&v), sx),
                near: NEAR_RAD * (edges.size[e] / distance).max(1.0),
                z_u: u.z,
                z_v: v.z,
                w_u,
                w_v,
            });
        }
        Ok(())
    }

    /// Step 2: where each silhouette crosses each ring, and the windows round the crossings and
    /// round the points where a ring touches a silhouette.
    fn crossings(&mut self) {
        let plan = self.plan;
        for r in 0..plan.rings.len() {
            self.events[r].clear();
            self.windows[r].clear();
        }
        for s in &self.silhouettes {
            // The altitude sine along the arc, `c a + s b`, peaks at `(a, b) / amplitude`.
            let (a, b) = (s.u.z, s.e.z);
            let r2 = a * a + b * b;
            let amplitude = r2.sqrt();
            let top = (a / amplitude, b / amplitude);
            let has_top = amplitude > 0.0 && s.inside(top);
            let has_bottom = amplitude > 0.0 && s.inside((-top.0, -top.1));
            let (lo, hi) = match (has_top, has_bottom) {
                (true, _) => (s.z_u.min(s.z_v), amplitude),
                (_, true) => (-amplitude, s.z_u.max(s.z_v)),
                _ => (s.z_u.min(s.z_v), s.z_u.max(s.z_v)),
            };
            let touch = TOUCH.max(s.near);
            for r in plan.ring_at(lo - touch)..plan.ring_at(hi + touch) {
                let ring = plan.rings[r];
                let z = ring.z;
                let azimuth = |p: Vector3<f64>| p.y.atan2(p.x);
                let touch_width = |dz: f64| 2.0 * (2.0 * (dz + s.near)).sqrt() / ring.cos;
                let touches = [(s.z_u, (1.0, 0.0)), (s.z_v, s.end), (amplitude, top)];
                for (zt, at) in touches.into_iter().take(2 + usize::from(has_top)) {
                    let dz = (zt - z).abs();
                    if dz < touch {
                        let w = touch_width(dz) + s.near;
                        self.windows[r].push((azimuth(s.at(at)), w));
                    }
                }
                // The two points of the great circle at altitude sine z, where the altitude
                // rises and falls along the arc; the slope there is `h` either way.
                let h = (r2 - z * z).max(0.0).sqrt();
                let ascending = ((z * a + b * h) / r2, (z * b - a * h) / r2);
                let descending = ((z * a - b * h) / r2, (z * b + a * h) / r2);
                let mut cross = |at: (f64, f64), up: bool| {
                    let phi = azimuth(s.at(s.clamp(at)));
                    // Going east across an ascending arc leaves the side its normal points to.
                    self.events[r].push((phi, if up { -s.layers } else { s.layers }));
                    self.windows[r].push((phi, s.near / h.max(1e-300) + s.near));
                };
                match (has_top, has_bottom) {
                    // An end at exactly z counts as below it, so that of two arcs meeting there
                    // exactly one crosses.
                    (true, _) => {
                        if s.z_u <= z && z < amplitude {
                            cross(ascending, true);
                        }
                        if s.z_v <= z && z < amplitude {
                            cross(descending, false);
                        }
                    }
                    (_, true) => {
                        if z < s.z_u {
                            cross(descending, false);
                        }
                        if z < s.z_v {
                            cross(ascending, true);
                        }
                    }
                    _ => {
                        if s.z_u <= z && z < s.z_v {
                            cross(ascending, true);
                        } else if s.z_v <= z && z < s.z_u {
                            cross(descending, false);
                        }
                    }
                }
            }
        }
    }

    /// Step 3: a meridian clear of every window, the exact count of a reference ray on it above
    /// the highest ring, and from it the count where the meridian meets each ring (`base`);
    /// returns the meridian's azimuth.
    fn meridian_counts(&mut self, o: [f64; 3]) -> Result<f64, Unsure> {
        let plan = self.plan;
        let top = plan.rings[plan.rings.len() - 1].z;
        let z_ref = 0.5 * (top + 1.0);
        'meridians: for &phi0 in &MERIDIANS {
            let clear = self.windows.iter().flatten().all(|&(phi, w)| {
                let d = ((phi - phi0 + PI).rem_euclid(TAU) - PI).abs();
                d > w + NEAR_RAD
            });
            if !clear {
                continue;
            }
            let (sin0, cos0) = phi0.sin_cos();
            let c = (1.0 - z_ref * z_ref).sqrt();
            let reference = framed([c * cos0, c * sin0, z_ref], plan.mirror);
            let Some(count) = self.reference_count(o, reference) else {
                continue;
            };
            let across = Vector3::new(-sin0, cos0, 0.0);
            let along = Vector3::new(cos0, sin0, 0.0);
            self.meridian.clear();
            for s in &self.silhouettes {
                let (su, sv) = (s.w_u.dot(&across), s.w_v.dot(&across));
                let (on_u, on_v) = (
                    su.abs() <= 1e-12 * l1(&s.w_u),
                    sv.abs() <= 1e-12 * l1(&s.w_v),
                );
                if on_u || on_v {
                    // An end straight overhead is on every meridian, far above the reference
                    // ray: the arc meets this meridian there only, unless it runs down it.
                    let overhead =
                        |v: &Vector3<f64>| v.x.abs() + v.y.abs() <= 1e-12 * l1(v) && v.z > 0.0;
                    match (overhead(&s.w_u), overhead(&s.w_v)) {
                        (true, _) if !on_v => continue,
                        (_, true) if !on_u => continue,
                        _ => continue 'meridians,
                    }
                }
                if (su > 0.0) == (sv > 0.0) {
                    continue;
                }
                let p = s.w_u + su / (su - sv) * (s.w_v - s.w_u);
                let (x, n) = (p.dot(&along), p.norm());
                if x.abs() <= 1e-9 * n {
                    continue 'meridians;
                }
                if x < 0.0 {
                    continue;
                }
                let z = p.z / n;
                if (z - z_ref).abs() <= 1e-9 {
                    continue 'meridians;
                }
                if z > z_ref {
                    continue;
                }
                let r = plan.ring_at(z);
                let near_ring =
                    |r: usize| plan.rings.get(r).is_some_and(|g| (g.z - z).abs() <= 1e-9);
                if near_ring(r) || (r > 0 && near_ring(r - 1)) {
                    continue 'meridians;
                }
                let down = Vector3::new(z * cos0, z * sin0, -(1.0 - z * z).max(0.0).sqrt());
                let side = down.dot(&s.u.cross(&s.e));
                if side.abs() <= 1e-9 {
                    continue 'meridians;
                }
                self.meridian
                    .push((z, if side > 0.0 { s.layers } else { -s.layers }));
            }
            self.meridian.sort_by(|a, b| b.0.total_cmp(&a.0));
            let (mut layers, mut next) = (count, 0);
            for r in (0..plan.rings.len()).rev() {
                while next < self.meridian.len() && self.meridian[next].0 > plan.rings[r].z {
                    layers += self.meridian[next].1;
                    next += 1;
                }
                self.base[r] = layers;
            }
            return Ok(phi0);
        }
        Err(Unsure)
    }

    /// The number of triangles the ray from `o` along the unit `d` passes through, when no
    /// triangle is near enough to its edge or to parallel to the ray to be in doubt.
    fn reference_count(&self, o: [f64; 3], d: [f64; 3]) -> Option<i32> {
        let (o3, d3) = (Vector3::from(o), Vector3::from(d));
        let double_area = &self.plan.edges.double_area;
        let m = REFERENCE_MARGIN;
        let mut count = Some(0);
        // The leaves the ray passes through: the boxes are padded far beyond the margin.
        self.bvh.leaves(o, d, f64::INFINITY, |_, tris| {
            for k in tris {
                let tri = &self.bvh.tris[k];
                let p = d3.cross(&tri.e2);
                let det = tri.e1.dot(&p);
                // The ray within 1e-9 rad of the triangle's plane.
                if det.is_nan() || det.abs() <= 1e-9 * double_area[k] {
                    count = None;
                    return None;
                }
                let s = o3 - tri.v0;
                let u = s.dot(&p) / det;
                if u < -m || u > 1.0 + m {
                    continue;
                }
                let q = s.cross(&tri.e1);
                let v = d3.dot(&q) / det;
                if v < -m || u + v > 1.0 + m {
                    continue;
                }
                // The origin is more than PLANE_GAP_M off every plane, so t's sign is certain.
                if tri.e2.dot(&q) / det < 0.0 {
                    continue;
                }
                if u > m && v > m && u + v < 1.0 - m {
                    count = count.map(|c| c + 1);
                } else {
                    count = None;
                    return None;
                }
            }
            Some(f64::INFINITY)
        });
        count
    }

    /// Step 4: round each ring from the meridian, the count changing at each crossing.
    fn walk(&mut self, meridian: f64) -> Result<(), Unsure> {
        let plan = self.plan;
        // The meridian as an azimuth in (-pi, pi], as the members' and the events' are, and
        // an azimuth's angle east of it in [0, 2 pi).
        let start = (meridian + PI).rem_euclid(TAU) - PI;
        let rel = |phi: f64| {
            let a = phi - start;
            if a < 0.0 {
                a + TAU
            } else {
                a
            }
        };
        let mut traced = 0;
        for (r, ring) in plan.rings.iter().enumerate() {
            let members = &plan.members[ring.start..ring.end];
            let near = &mut self.near[ring.start..ring.end];
            near.fill(false);
            for &(phi, w) in &self.windows[r] {
                if w >= PI {
                    near.fill(true);
                    break;
                }
                // The members within `w` of `phi`, the range wrapped round at +-pi.
                let mut mark = |lo: f64, hi: f64| {
                    let a = members.partition_point(|m| m.0 < lo);
                    let b = members.partition_point(|m| m.0 <= hi);
                    near[a..b.max(a)].fill(true);
                };
                mark(phi - w, phi + w);
                if phi + w > PI {
                    mark(phi - w - TAU, phi + w - TAU);
                }
                if phi - w < -PI {
                    mark(phi - w + TAU, phi + w + TAU);
                }
            }
            // Rays through the tree cost several times a fan's: past an eighth, trace the fan.
            traced += near.iter().filter(|x| **x).count();
            if 8 * traced > plan.members.len() {
                return Err(Unsure);
            }
            let events = &mut self.events[r];
            events.sort_by(|a, b| rel(a.0).total_cmp(&rel(b.0)));
            // Members east of the meridian first, then those west of it: position `j` of the
            // walk is member `(first + j) % n`, its angle east of the meridian ascending.
            let n = members.len();
            let first = members.partition_point(|m| m.0 < start);
            // The walk's position of the first member at or east of `phi` (the members sorted
            // by azimuth from -pi, the walk from the meridian).
            let position = |phi: f64| match phi >= start {
                true => members[first..].partition_point(|m| m.0 < phi),
                false => n - first + members[..first].partition_point(|m| m.0 < phi),
            };
            let layers = &mut self.layers[ring.start..ring.end];
            let mut fill = |from: usize, to: usize, count: i32| {
                let value = count.clamp(0, 2) as u8;
                let (a, b) = ((first + from) % n, (first + to) % n);
                if from < to && a < b {
                    layers[a..b].fill(value);
                } else if from < to {
                    layers[a..].fill(value);
                    layers[..b].fill(value);
                }
            };
            // Between two crossings the count holds: a run of members.
            let (mut count, mut from) = (self.base[r], 0);
            for &(at, layers) in events.iter() {
                let lo = position(at).max(from);
                if lo > from && count < 0 {
                    return Err(Unsure);
                }
                fill(from, lo, count);
                from = lo;
                count += layers;
            }
            if from < n && count < 0 {
                return Err(Unsure);
            }
            fill(from, n, count);
            // Round the ring the layers come back to the meridian's.
            if count != self.base[r] {
                return Err(Unsure);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::light_buffer::tests::soup_of;
    use super::*;
    use crate::kernels::climate::sky::{sky_patches, SkySubdivision};
    use crate::kernels::test_support::lcg;

    /// A sky's cell directions: Reinhart MF:2 patches split `k x k`, or Tregenza's.
    fn sky(subdivision: SkySubdivision, k: usize) -> Vec<[f64; 3]> {
        sky_patches(subdivision)
            .unwrap()
            .iter()
            .flat_map(|p| p.cells(k))
            .map(|c| c.0)
            .collect()
    }

    /// A vault over `[0, 48] x [0, 72]` on `n x m` quads split into triangles, rising from
    /// `z0` at its edges by `rise`, and its vertices.
    fn vault(n: usize, m: usize, z0: f64, rise: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let mut v = Vec::new();
        for j in 0..=m {
            for i in 0..=n {
                let (x, y) = (i as f64 / n as f64, j as f64 / m as f64);
                let z = z0 + rise * 16.0 * x * (1.0 - x) * y * (1.0 - y);
                v.push([48.0 * x, 72.0 * y, z]);
            }
        }
        let mut t = Vec::new();
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        for j in 0..m {
            for i in 0..n {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                if (i + j) % 2 == 0 {
                    t.extend([[a, b, c], [a, c, d]]);
                } else {
                    t.extend([[a, b, d], [b, c, d]]);
                }
            }
        }
        (v, t)
    }

    /// Appends `(v, t)` to `(vs, ts)`.
    fn append(
        vs: &mut Vec<[f64; 3]>,
        ts: &mut Vec<[u32; 3]>,
        (v, t): (Vec<[f64; 3]>, Vec<[u32; 3]>),
    ) {
        let o = vs.len() as u32;
        vs.extend(v);
        ts.extend(t.iter().map(|t| t.map(|i| i + o)));
    }

    /// A closed box `[lo, hi]`, its faces wound outwards.
    fn cuboid(lo: [f64; 3], hi: [f64; 3]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let v: Vec<[f64; 3]> = (0..8)
            .map(|i| {
                [
                    if i & 1 == 0 { lo[0] } else { hi[0] },
                    if i & 2 == 0 { lo[1] } else { hi[1] },
                    if i & 4 == 0 { lo[2] } else { hi[2] },
                ]
            })
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let t = quads
            .iter()
            .flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]])
            .collect();
        (v, t)
    }

    /// [`compare`], where some rays are blocked and some are not; returns how many origins were
    /// traced as a fan.
    fn check(bvh: &Bvh, dirs: &[[f64; 3]], origins: &[[f64; 3]]) -> usize {
        let (fanned, blocked, total) = compare(bvh, dirs, origins);
        assert!(blocked > 0 && blocked < total);
        fanned
    }

    /// The vault on `n x m` quads with a block of `block_x` in x beside it, and its vertices.
    fn vault_and_block(n: usize, m: usize, block_x: [f64; 2]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let (mut v, mut t) = vault(n, m, 0.5, 8.0);
        let block = cuboid([block_x[0], 10.0, 0.0], [block_x[1], 50.0, 15.0]);
        append(&mut v, &mut t, block);
        (v, t)
    }

    #[test]
    fn answers_as_the_tree_does_under_over_and_on_a_shell_with_a_block_beside_it() {
        let (v, t) = vault_and_block(24, 36, [60.0, 70.0]);
        let bvh = Bvh::build(&v, &t).unwrap();
        let mut rnd = lcg(5);
        let mut origins = Vec::new();
        // A grid under the shell at 1 m, points just under and over its faces, and at random.
        for j in 0..9 {
            for i in 0..6 {
                origins.push([4.0 + 8.0 * i as f64, 4.0 + 8.0 * j as f64, 1.0]);
            }
        }
        for k in (0..t.len()).step_by(97) {
            let [a, b, c] = t[k].map(|i| Vector3::from(v[i as usize]));
            let n = (b - a).cross(&(c - a)).normalize();
            let m = (a + b + c) / 3.0;
            for off in [-0.01, 0.01] {
                origins.push((m + off * n).into());
            }
        }
        for _ in 0..30 {
            origins.push([rnd() * 90.0 - 10.0, rnd() * 90.0 - 10.0, rnd() * 12.0]);
        }
        for (subdivision, k) in [
            (SkySubdivision::Reinhart { mf: 2 }, 4),
            (SkySubdivision::Tregenza, 2),
        ] {
            let dirs = sky(subdivision, k);
            let fanned = check(&bvh, &dirs, &origins);
            // The count, not the fan, answers almost every origin.
            assert!(
                fanned * 20 <= origins.len(),
                "{fanned} of {}",
                origins.len()
            );
        }
    }

    /// The tracer's closest hits of every ray of no length limit from `o`, into `closest`,
    /// checked against the tree's.
    fn closest_as_the_tree(
        tracer: &mut RingTracer,
        bvh: &Bvh,
        dirs: &[[f64; 3]],
        o: [f64; 3],
        closest: &mut Vec<Option<(f64, usize)>>,
    ) {
        tracer.closest_hits(o, |_| Some(f64::INFINITY), closest);
        for (k, &d) in dirs.iter().enumerate() {
            assert_eq!(
                closest[k],
                bvh.closest_hit(o, d, f64::INFINITY),
                "{o:?} {k}"
            );
        }
    }

    #[test]
    fn closest_hits_under_a_shell_are_found_by_walking_across_its_triangles() {
        // The gather of the underside's light: rays up from a grid under the vault, most
        // meeting one layer; the walk, not the tree, finds almost all of those (the tree takes
        // a ring's first, and where the rays pass from the vault to the block beside it).
        let (v, t) = vault_and_block(24, 36, [60.0, 70.0]);
        let bvh = Bvh::build(&v, &t).unwrap();
        let dirs = sky(SkySubdivision::Tregenza, 2);
        let plan = SkyRings::new(&bvh, &dirs).unwrap();
        let mut tracer = RingTracer::new(&plan, &bvh);
        let mut closest = Vec::new();
        let mut hits = 0;
        for j in 0..18 {
            for i in 0..12 {
                let o = [2.0 + 4.0 * i as f64, 2.0 + 4.0 * j as f64, 1.0];
                closest_as_the_tree(&mut tracer, &bvh, &dirs, o, &mut closest);
                hits += closest.iter().filter(|h| h.is_some()).count();
            }
        }
        assert!(tracer.fanned * 5 <= 216, "{}", tracer.fanned);
        assert!(hits > dirs.len() * 216 / 2, "{hits}");
        assert!(
            10 * tracer.walks_failed < tracer.walked,
            "walked {}, left to the tree {}",
            tracer.walked,
            tracer.walks_failed
        );
    }

    #[test]
    fn answers_as_the_tree_does_between_folds_and_layers() {
        // Two vaults, one over the other, and a folded sheet: every edge of the fold is a
        // silhouette from somewhere, and counts of two and three layers occur.
        let (mut v, mut t) = vault(12, 18, 3.0, 6.0);
        append(&mut v, &mut t, vault(10, 14, 6.0, 8.0));
        let n = 20;
        let mut fold = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let (x, y) = (i as f64 / n as f64, j as f64 / n as f64);
                // x goes out and back: the sheet folds over itself.
                let xs = 30.0 * (std::f64::consts::PI * x).sin() + 5.0 * x;
                fold.push([xs, 60.0 * y, 12.0 + 6.0 * x + 0.3 * (5.0 * y).sin()]);
            }
        }
        let mut ft = Vec::new();
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        for j in 0..n {
            for i in 0..n {
                ft.extend([
                    [id(i, j), id(i + 1, j), id(i + 1, j + 1)],
                    [id(i, j), id(i + 1, j + 1), id(i, j + 1)],
                ]);
            }
        }
        append(&mut v, &mut t, (fold, ft));
        let bvh = Bvh::build(&v, &t).unwrap();
        let mut rnd = lcg(11);
        let origins: Vec<[f64; 3]> = (0..80)
            .map(|_| [rnd() * 60.0 - 5.0, rnd() * 80.0 - 5.0, rnd() * 20.0])
            .collect();
        let fanned = check(&bvh, &sky(SkySubdivision::Reinhart { mf: 2 }, 2), &origins);
        assert!(fanned * 10 <= origins.len(), "{fanned} of 80");
    }

    #[test]
    fn answers_as_the_tree_does_in_a_soup() {
        // Separate triangles at random, of every size: each edge is a silhouette.
        let mut rnd = lcg(3);
        let bvh = soup_of(&mut rnd, 600, (40, 25.0), 2.0, None);
        let origins: Vec<[f64; 3]> = (0..40)
            .map(|_| [rnd() * 20.0, rnd() * 20.0, rnd() * 20.0])
            .collect();
        check(&bvh, &sky(SkySubdivision::Reinhart { mf: 2 }, 2), &origins);
    }

    #[test]
    fn a_degenerate_triangle_or_directions_off_rings_leave_the_rays_to_the_fan() {
        let (mut v, mut t) = vault(4, 4, 1.0, 2.0);
        let dirs = sky(SkySubdivision::Tregenza, 2);
        assert!(SkyRings::new(&Bvh::build(&v, &t).unwrap(), &dirs).is_some());
        let mut rnd = lcg(2);
        let scattered: Vec<[f64; 3]> = (0..500)
            .map(|_| {
                let d = Vector3::new(rnd() - 0.5, rnd() - 0.5, rnd() + 0.01).normalize();
                [d.x, d.y, d.z]
            })
            .collect();
        assert!(SkyRings::new(&Bvh::build(&v, &t).unwrap(), &scattered).is_none());
        v.push(v[0]);
        t.push([0, 1, v.len() as u32 - 1]);
        assert!(SkyRings::new(&Bvh::build(&v, &t).unwrap(), &dirs).is_none());
    }

    /// Every ray from every origin against the tree, any hit and closest hit, along `dirs` and
    /// along their mirror images below the horizon, with no assumption on how many are
    /// blocked: (origins traced as a fan by the any-hit rays along `dirs`, rays blocked, rays
    /// compared).
    fn compare(bvh: &Bvh, dirs: &[[f64; 3]], origins: &[[f64; 3]]) -> (usize, usize, usize) {
        let below: Vec<[f64; 3]> = dirs.iter().map(|d| [d[0], d[1], -d[2]]).collect();
        let limit = |i: usize| match i % 23 {
            0 => None,
            1 => Some(7.0),
            _ => Some(f64::INFINITY),
        };
        let mut counts = None;
        for (dirs, mirror) in [(dirs, false), (&below[..], true)] {
            let plan = SkyRings::new(bvh, dirs).expect("rings apply");
            assert_eq!(plan.mirror, mirror);
            let mut tracer = RingTracer::new(&plan, bvh);
            let (mut hit, mut closest) = (Vec::new(), Vec::new());
            let (mut blocked, mut wrong) = (0, Vec::new());
            for &o in origins {
                tracer.any_hits(o, limit, &mut hit);
                for (i, &d) in dirs.iter().enumerate() {
                    let expected = limit(i).is_some_and(|t| bvh.any_hit(o, d, t));
                    if hit[i] != expected {
                        wrong.push((o, i, d, "any hit"));
                    }
                    blocked += usize::from(expected);
                }
            }
            assert_eq!(tracer.origins, origins.len());
            let fanned = tracer.fanned;
            for &o in origins {
                tracer.closest_hits(o, limit, &mut closest);
                for (i, &d) in dirs.iter().enumerate() {
                    if closest[i] != limit(i).and_then(|t| bvh.closest_hit(o, d, t)) {
                        wrong.push((o, i, d, "closest hit"));
                    }
                }
            }
            assert!(
                wrong.is_empty(),
                "{} rays differ from the tree's (mirrored: {mirror}), the first (origin, ray, \
                 direction, which): {:?}",
                wrong.len(),
                &wrong[..wrong.len().min(4)]
            );
            counts.get_or_insert((fanned, blocked, dirs.len() * origins.len()));
        }
        counts.expect("two sets")
    }

    /// A flat grid of `n x n` squares of `size` m at height `z`, corner `(x0, y0)`, split into
    /// triangles along alternating diagonals.
    fn grid(n: usize, size: f64, x0: f64, y0: f64, z: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        // The vault's triangulation, its vertices moved onto the flat grid.
        let (mut v, t) = vault(n, n, z, 0.0);
        for (k, p) in v.iter_mut().enumerate() {
            let (i, j) = (k % (n + 1), k / (n + 1));
            *p = [x0 + size * i as f64, y0 + size * j as f64, z];
        }
        (v, t)
    }

    #[test]
    fn a_ray_through_the_trees_widening_of_a_large_triangle_near_the_origin() {
        // One roof triangle of 10 km legs at z = 1, its edge on x = 0: the tree's test takes
        // x >= -1e-10 * 1e4 m = -1e-6 m as inside. A ray that meets the plane at x = -5e-7 m,
        // 0.2 m from the origin, passes some 2e-6 rad off the edge's arc, twenty NEAR_RADs.
        let l = 1e4;
        let v = vec![[0.0, 0.0, 1.0], [l, 0.0, 1.0], [0.0, l, 1.0]];
        let t = vec![[0, 1, 2]];
        let bvh = Bvh::build(&v, &t).unwrap();
        let dirs = sky(SkySubdivision::Tregenza, 2);
        let plan = SkyRings::new(&bvh, &dirs).unwrap();
        let i = (0..dirs.len())
            .filter(|&i| i % 23 > 1 && plan.position[i] != u32::MAX)
            .min_by(|&a, &b| {
                let f = |d: [f64; 3]| (d[2] - 0.5).abs() + (d[1]).abs();
                f(dirs[a]).total_cmp(&f(dirs[b]))
            })
            .unwrap();
        let d = dirs[i];
        let (p, s) = ([-5e-7, 10.0, 1.0], 0.2);
        let o = [p[0] - s * d[0], p[1] - s * d[1], p[2] - s * d[2]];
        assert!(
            bvh.any_hit(o, d, f64::INFINITY),
            "the tree's widening takes the ray"
        );
        let mut tracer = RingTracer::new(&plan, &bvh);
        tracer.aim(o, |_| Some(f64::INFINITY));
        eprintln!("widening: fanned {}", tracer.fanned);
        assert!(
            tracer.blocked(i, f64::INFINITY),
            "ray {i} {d:?} from {o:?}: the count says clear, the tree hits"
        );
    }

    #[test]
    fn grid_points_just_under_a_roof_grid_near_its_edges() {
        // A 10 m grid roof, points at grid positions under its vertices and edge midpoints at
        // 1e-5 m: the tree widens the boundary triangles by 1e-9 m, 1e-4 rad from there.
        let (v, t) = grid(4, 10.0, 0.0, 0.0, 3.0);
        let bvh = Bvh::build(&v, &t).unwrap();
        let mut origins = Vec::new();
        for j in 0..=8 {
            for i in 0..=8 {
                origins.push([5.0 * i as f64, 5.0 * j as f64, 3.0 - 1e-5]);
            }
        }
        // And at random along the free edge x = 0, within 2e-5 m of it across.
        let mut rnd = lcg(17);
        for _ in 0..40 {
            origins.push([4e-5 * (rnd() - 0.5), 40.0 * rnd(), 3.0 - 1e-5]);
        }
        let (fanned, ..) = compare(&bvh, &sky(SkySubdivision::Reinhart { mf: 2 }, 4), &origins);
        eprintln!("under a grid's edges: fanned {fanned} of {}", origins.len());
    }

    #[test]
    fn grid_points_under_and_at_the_altitude_of_a_grid_roof() {
        // A Heimberg-like grid: a 1 m grid roof at z = 3 and points at grid positions, under
        // its vertices and edges at 1e-2 .. 1 m, level with it outside, and in its plane far
        // away (a decision the count must leave to the fan).
        let (mut v, mut t) = grid(12, 1.0, 0.0, 0.0, 3.0);
        append(&mut v, &mut t, grid(2, 1.0, 30.0, 0.0, 3.0));
        let bvh = Bvh::build(&v, &t).unwrap();
        let mut origins = Vec::new();
        for dz in [1e-2, 1e-1, 1.0] {
            for j in 0..=12 {
                for i in (0..=12).step_by(3) {
                    origins.push([i as f64 + 0.5 * (j % 2) as f64, j as f64, 3.0 - dz]);
                }
            }
        }
        let under = origins.len();
        for k in 0..10 {
            origins.push([-5.0 - k as f64, 6.0, 3.0]);
            origins.push([20.0, 0.5 * k as f64, 3.0 + 1e-9 * k as f64]);
        }
        let dirs = sky(SkySubdivision::Reinhart { mf: 2 }, 2);
        let plan = SkyRings::new(&bvh, &dirs).unwrap();
        let mut tracer = RingTracer::new(&plan, &bvh);
        for &o in &origins[..under] {
            tracer.aim(o, |_| Some(f64::INFINITY));
        }
        let fanned_under = tracer.fanned;
        let (fanned, ..) = compare(&bvh, &dirs, &origins);
        eprintln!(
            "grid roof: fanned {fanned} of {}, under it {fanned_under} of {under}",
            origins.len()
        );
        // Points under the free edge x = 0 (a silhouette on a meridian) fall back to the fan.
        assert!(fanned_under * 2 <= under, "{fanned_under} of {under}");
    }

    #[test]
    fn a_vault_at_lv95_coordinates() {
        // The vault and block moved to x = 2.6e6 m, y = 1.2e6 m, z = 500 m: every coordinate's
        // ulp is some 5e-10 m.
        let (mut v, t) = vault_and_block(24, 36, [60.0, 70.0]);
        let shift = [2.6e6, 1.2e6, 500.0];
        for p in &mut v {
            for k in 0..3 {
                p[k] += shift[k];
            }
        }
        let bvh = Bvh::build(&v, &t).unwrap();
        let mut rnd = lcg(23);
        let origins: Vec<[f64; 3]> = (0..40)
            .map(|_| {
                [
                    shift[0] + rnd() * 90.0 - 10.0,
                    shift[1] + rnd() * 90.0 - 10.0,
                    shift[2] + rnd() * 12.0,
                ]
            })
            .collect();
        let (fanned, blocked, total) = compare(&bvh, &sky(SkySubdivision::Tregenza, 4), &origins);
        eprintln!(
            "LV95: fanned {fanned} of {}, blocked {blocked} of {total}",
            origins.len()
        );
        assert!(fanned * 10 <= origins.len() && blocked > 0 && blocked < total);
    }

    #[test]
    fn closed_boxes_round_and_beside_the_origin() {
        // Inside a closed box every ray is blocked; inside a box inside a box, by two layers;
        // beside a thin wall and under a sliver.
        let (mut v, mut t) = cuboid([0.0, 0.0, 0.0], [10.0, 8.0, 6.0]);
        append(&mut v, &mut t, cuboid([2.0, 2.0, 1.0], [6.0, 5.0, 4.0]));
        let bvh = Bvh::build(&v, &t).unwrap();
        let mut rnd = lcg(29);
        let origins: Vec<[f64; 3]> = (0..30)
            .map(|_| [rnd() * 10.0, rnd() * 8.0, rnd() * 6.0])
            .collect();
        let (fanned, blocked, total) = compare(&bvh, &sky(SkySubdivision::Tregenza, 2), &origins);
        eprintln!("boxes: fanned {fanned} of 30, blocked {blocked} of {total}");
        assert!(fanned * 10 <= origins.len());
        // Every ray of no length limit is blocked (7 m may end inside the outer box).
        let dirs = sky(SkySubdivision::Tregenza, 2);
        let unlimited = (0..dirs.len()).filter(|i| i % 23 > 1).count();
        let limited = (0..dirs.len()).filter(|i| i % 23 == 1).count();
        assert!(blocked >= unlimited * origins.len());
        assert!(blocked <= (unlimited + limited) * origins.len());

        // A wall 1e-3 m thick and 20 m high, a needle 1e-4 m wide and 30 m long over it.
        let (mut v, mut t) = cuboid([0.0, 0.0, 0.0], [20.0, 1e-3, 20.0]);
        let o = v.len() as u32;
        v.extend([[0.0, 3.0, 25.0], [30.0, 3.0, 25.0], [30.0, 3.0001, 25.0]]);
        t.push([o, o + 1, o + 2]);
        let bvh = Bvh::build(&v, &t).unwrap();
        let origins: Vec<[f64; 3]> = (0..40)
            .map(|_| [rnd() * 30.0 - 5.0, rnd() * 10.0 - 5.0, rnd() * 24.0])
            .collect();
        let (fanned, ..) = compare(&bvh, &sky(SkySubdivision::Reinhart { mf: 2 }, 2), &origins);
        eprintln!("wall and needle: fanned {fanned} of 40");
        assert!(fanned * 4 <= origins.len());
    }

    #[test]
    fn non_manifold_edges_duplicated_vertices_and_mixed_winding() {
        // Fins round one edge (three and four triangles on it), a grid whose vertices are
        // duplicated per triangle, and one whose triangles are wound at random.
        let mut v = vec![[10.0, 0.0, 8.0], [10.0, 20.0, 8.0]];
        let mut t = Vec::new();
        for (k, a) in [0.3f64, 1.4, 2.5, 4.0].iter().enumerate() {
            v.push([10.0 + 6.0 * a.cos(), 10.0, 8.0 + 6.0 * a.sin()]);
            if k < 3 {
                t.push([0, 1, 2 + k as u32]);
            }
        }
        let (gv, gt) = grid(6, 2.0, 20.0, 0.0, 5.0);
        // Duplicated vertices: each triangle its own three (same positions).
        let o = v.len() as u32;
        for (k, tri) in gt.iter().enumerate() {
            v.extend(tri.map(|i| gv[i as usize]));
            let b = o + 3 * k as u32;
            t.push([b, b + 1, b + 2]);
        }
        // A second grid with shared vertices, every third triangle wound the other way.
        let (hv, ht) = grid(6, 2.0, 0.0, 25.0, 6.0);
        let flipped: Vec<[u32; 3]> = ht
            .iter()
            .enumerate()
            .map(|(k, &[a, b, c])| if k % 3 == 0 { [a, c, b] } else { [a, b, c] })
            .collect();
        append(&mut v, &mut t, (hv, flipped));
        let mut rnd = lcg(31);
        let origins: Vec<[f64; 3]> = (0..60)
            .map(|_| [rnd() * 40.0 - 2.0, rnd() * 40.0 - 2.0, rnd() * 10.0])
            .collect();
        for fins in [3, 4] {
            let mut t = t.clone();
            if fins == 4 {
                t.push([1, 0, 5]);
            }
            let bvh = Bvh::build(&v, &t).unwrap();
            let (fanned, ..) = compare(&bvh, &sky(SkySubdivision::Reinhart { mf: 2 }, 2), &origins);
            eprintln!("{fins} fins: fanned {fanned} of 60");
            assert!(fanned * 10 <= origins.len());
        }
    }

    #[test]
    fn origins_very_close_to_a_face() {
        // Origins 1e-7, 1e-6 (fanned: within PLANE_GAP_M) and 1e-5, 1e-4 m under a vault's
        // faces, at each face's centroid.
        let (v, t) = vault(12, 18, 3.0, 6.0);
        let bvh = Bvh::build(&v, &t).unwrap();
        let mut origins = Vec::new();
        for off in [1e-7, 1e-6, 1e-5, 1e-4] {
            for k in (0..t.len()).step_by(37) {
                let [a, b, c] = t[k].map(|i| Vector3::from(v[i as usize]));
                let n = (b - a).cross(&(c - a)).normalize();
                let m = (a + b + c) / 3.0;
                origins.push((m - off * n.z.signum() * n).into());
            }
        }
        let (fanned, ..) = compare(&bvh, &sky(SkySubdivision::Reinhart { mf: 2 }, 2), &origins);
        eprintln!("close to faces: fanned {fanned} of {}", origins.len());
    }

    #[test]
    fn every_sky_tregenza_and_reinhart_mf1_to_4_split_1_to_4() {
        let (v, t) = vault_and_block(12, 18, [55.0, 62.0]);
        let bvh = Bvh::build(&v, &t).unwrap();
        let mut rnd = lcg(37);
        let origins: Vec<[f64; 3]> = (0..12)
            .map(|_| [rnd() * 70.0 - 5.0, rnd() * 80.0 - 5.0, rnd() * 10.0])
            .collect();
        let mut skies = vec![SkySubdivision::Tregenza];
        skies.extend((1..=4).map(|mf| SkySubdivision::Reinhart { mf }));
        for subdivision in skies {
            for k in 1..=4 {
                let dirs = sky(subdivision, k);
                let Some(plan) = SkyRings::new(&bvh, &dirs) else {
                    eprintln!("{subdivision:?} k {k}: no rings");
                    continue;
                };
                let small = plan.rings.iter().filter(|r| r.end - r.start <= 8).count();
                let (fanned, blocked, total) = compare(&bvh, &dirs, &origins);
                eprintln!(
                    "{subdivision:?} k {k}: {} rays, {} rings ({small} of <= 8), fanned {fanned} \
                     of 12, blocked {blocked} of {total}",
                    dirs.len(),
                    plan.rings.len()
                );
            }
        }
    }

    #[test]
    fn a_ring_through_silhouette_vertices_at_its_exact_altitude() {
        // A 1 m grid roof at z = 3; from (3, 5, -2) its free edge x = 0 has the vertices
        // (0, 1, 3) and (0, 9, 3) at 5 m across and 5 m up: 45 degrees, a ring of MF:2 split 2.
        let (v, t) = grid(12, 1.0, 0.0, 0.0, 3.0);
        let bvh = Bvh::build(&v, &t).unwrap();
        let mut origins = Vec::new();
        // (a, b, c) with a^2 + b^2 = c^2: from (a, y, 3 - c) the vertices (0, y +- b, 3) are at
        // 45 degrees; for b = 4, y = 4 .. 8 keeps both on the edge. From (a, y, 3 + c) they are
        // 45 degrees below, on a ring of the mirrored sky.
        for (a, c) in [(3.0, 5.0), (4.0, 5.0)] {
            for y in 4..=8 {
                origins.push([a, y as f64, 3.0 - c]);
                origins.push([a, y as f64, 3.0 + c]);
            }
        }
        let dirs = sky(SkySubdivision::Reinhart { mf: 2 }, 2);
        assert!(dirs.iter().any(|d| (d[2] - 0.5f64.sqrt()).abs() < 1e-15));
        let (fanned, ..) = compare(&bvh, &dirs, &origins);
        eprintln!(
            "ring through vertices: fanned {fanned} of {}",
            origins.len()
        );
    }

    /// The ring direction nearest altitude sine `z` and azimuth `phi` among those of no length
    /// limit in [`compare`] (`i % 23 > 1`) on a ring of `plan`.
    fn ring_ray(plan: &SkyRings, dirs: &[[f64; 3]], z: f64, phi: f64) -> usize {
        (0..dirs.len())
            .filter(|&i| i % 23 > 1 && plan.position[i] != u32::MAX)
            .min_by(|&a, &b| {
                let f = |d: [f64; 3]| (d[2].abs() - z).abs() + (d[1].atan2(d[0]) - phi).abs();
                f(dirs[a]).total_cmp(&f(dirs[b]))
            })
            .expect("a ray on a ring")
    }

    #[test]
    fn a_ray_just_inside_a_sliver_within_its_large_neighbours_widening() {
        // A sliver 1e-3 m wide and 100 m long on the edge y = 5 of a 55 m triangle tilted up
        // away from it. The tree widens the large triangle across the shared edge by 1e-10 of
        // its 55 m height, 5.5e-9 m; a ray through the sliver 5e-10 m inside that edge (5e-7 of
        // the sliver's own width, past the walk's barycentric margin) meets the large
        // triangle's plane first, 4.5e-11 m lower: the tree's closest hit is the large one.
        let (e1, e2) = ([-50.0, 5.0, 3.0], [50.0, 5.0, 3.0]);
        let (s, q, r) = ([0.0, 5.0 + 1e-3, 3.0], [0.0, -50.0, 8.0], [0.0, 60.0, 3.0]);
        let mut v = vec![e1, e2, s, q, r];
        let t = vec![[0, 1, 3], [0, 1, 2], [0, 2, 4], [2, 1, 4]];
        let dirs = sky(SkySubdivision::Reinhart { mf: 2 }, 2);
        let p = [-20.0, 5.0 + 5e-10, 3.0];
        for mirrored in [false, true] {
            if mirrored {
                for x in &mut v {
                    x[2] = 6.0 - x[2];
                }
            }
            let bvh = Bvh::build(&v, &t).unwrap();
            let below: Vec<[f64; 3]> = dirs.iter().map(|d| [d[0], d[1], -d[2]]).collect();
            let dirs = if mirrored { &below } else { &dirs };
            let plan = SkyRings::new(&bvh, dirs).unwrap();
            let i = ring_ray(&plan, dirs, 0.6, 1.2);
            let d = dirs[i];
            let o = [p[0] - 4.0 * d[0], p[1] - 4.0 * d[1], p[2] - 4.0 * d[2]];
            let tree = bvh.closest_hit(o, d, f64::INFINITY);
            assert_eq!(
                tree.map(|h| h.1),
                Some(0),
                "the tree takes the large triangle"
            );
            let mut tracer = RingTracer::new(&plan, &bvh);
            let mut closest = Vec::new();
            tracer.closest_hits(o, |_| Some(f64::INFINITY), &mut closest);
            eprintln!(
                "sliver (mirrored {mirrored}): fanned {}, walked {}, ray {i} {:?} tree {tree:?}",
                tracer.fanned, tracer.walked, closest[i]
            );
            assert_eq!(
                closest[i], tree,
                "ray {i} {d:?} from {o:?}, mirrored {mirrored}"
            );
        }
    }

    #[test]
    fn a_double_skinned_vault_over_a_floor_from_between_and_beside_its_skins() {
        // Two skins 1e-3 m apart (counts of 2 where rounding might say 1) over a floor, and
        // origins between the skins, 1e-3 m under the inner one and over the outer one: rays
        // up and (mirrored) down to the floor, any and closest hits.
        let (mut v, mut t) = vault(12, 18, 3.0, 6.0);
        append(&mut v, &mut t, vault(12, 18, 3.0 + 1e-3, 6.0));
        append(&mut v, &mut t, grid(6, 10.0, -6.0, -6.0, 0.0));
        let bvh = Bvh::build(&v, &t).unwrap();
        let n = 12 * 18 * 2;
        let mut origins = Vec::new();
        for k in (0..n).step_by(29) {
            let [a, b, c] = t[k].map(|i| Vector3::from(v[i as usize]));
            let m = (a + b + c) / 3.0;
            for dz in [-1e-3, 5e-4, 2e-3] {
                origins.push([m.x, m.y, m.z + dz]);
            }
        }
        let (fanned, blocked, total) = compare(&bvh, &sky(SkySubdivision::Tregenza, 2), &origins);
        eprintln!(
            "double skin: fanned {fanned} of {}, blocked {blocked} of {total}",
            origins.len()
        );
    }

    #[test]
    fn a_heimberg_like_shell_at_lv95_from_just_inside_looking_down() {
        // A curved shell at LV95 coordinates over a floor, origins 1e-3 m inside its
        // underside at its faces' centroids: the underside's view of the floor (rays down,
        // the mirrored scene) and of the shell (rays up).
        let (mut v, mut t) = vault(16, 24, 0.5, 8.0);
        append(&mut v, &mut t, grid(8, 8.0, -8.0, -8.0, 0.0));
        let shift = [2.6e6, 1.2e6, 560.0];
        for p in &mut v {
            for k in 0..3 {
                p[k] += shift[k];
            }
        }
        let bvh = Bvh::build(&v, &t).unwrap();
        let mut origins = Vec::new();
        for k in (0..16 * 24 * 2).step_by(17) {
            let [a, b, c] = t[k].map(|i| Vector3::from(v[i as usize]));
            let n = (b - a).cross(&(c - a)).normalize();
            let m = (a + b + c) / 3.0;
            origins.push((m - 1e-3 * n.z.signum() * n).into());
        }
        let (fanned, blocked, total) =
            compare(&bvh, &sky(SkySubdivision::Reinhart { mf: 2 }, 2), &origins);
        eprintln!(
            "Heimberg-like at LV95: fanned {fanned} of {}, blocked {blocked} of {total}",
            origins.len()
        );
    }

    #[test]
    fn mixed_winding_from_just_under_and_over_its_faces() {
        // A vault whose every other triangle is wound the other way, origins 1e-5 m and
        // 1e-2 m under and over its faces: closest hits walk across edges whose triangles'
        // orientations disagree.
        let (v, t) = vault(12, 18, 3.0, 6.0);
        let t: Vec<[u32; 3]> = t
            .iter()
            .enumerate()
            .map(|(k, &[a, b, c])| if k % 2 == 0 { [a, c, b] } else { [a, b, c] })
            .collect();
        let bvh = Bvh::build(&v, &t).unwrap();
        let mut origins = Vec::new();
        for k in (0..t.len()).step_by(23) {
            let [a, b, c] = t[k].map(|i| Vector3::from(v[i as usize]));
            let m = (a + b + c) / 3.0;
            for dz in [-1e-2, -1e-5, 1e-5, 1e-2] {
                origins.push([m.x, m.y, m.z + dz]);
            }
        }
        let (fanned, ..) = compare(&bvh, &sky(SkySubdivision::Tregenza, 2), &origins);
        eprintln!("mixed winding: fanned {fanned} of {}", origins.len());
    }

    #[test]
    fn closest_and_any_hits_limited_exactly_at_the_one_layer() {
        // Each ray's limit at its own closest hit (the tree: no hit, t < t_max is strict) or
        // one ulp past it (the hit), up under a vault and down over a floor.
        let (mut v, mut t) = vault(12, 18, 3.0, 6.0);
        append(&mut v, &mut t, grid(6, 10.0, -6.0, -6.0, 0.0));
        let bvh = Bvh::build(&v, &t).unwrap();
        let dirs = sky(SkySubdivision::Tregenza, 2);
        let below: Vec<[f64; 3]> = dirs.iter().map(|d| [d[0], d[1], -d[2]]).collect();
        let mut rnd = lcg(41);
        let origins: Vec<[f64; 3]> = (0..12)
            .map(|_| [rnd() * 48.0, rnd() * 72.0, 0.5 + rnd() * 2.0])
            .collect();
        let (mut hits, mut closest, mut any) = (0, Vec::new(), Vec::new());
        for dirs in [&dirs, &below] {
            let plan = SkyRings::new(&bvh, dirs).unwrap();
            let mut tracer = RingTracer::new(&plan, &bvh);
            for &o in &origins {
                let at: Vec<Option<f64>> = dirs
                    .iter()
                    .map(|&d| bvh.closest_hit(o, d, f64::INFINITY).map(|h| h.0))
                    .collect();
                for past in [false, true] {
                    let limit = |i: usize| match (at[i], past) {
                        (Some(t), true) => Some(f64::from_bits(t.to_bits() + 1)),
                        (Some(t), false) => Some(t),
                        (None, _) => Some(1.0 + i as f64 % 7.0),
                    };
                    tracer.closest_hits(o, limit, &mut closest);
                    tracer.any_hits(o, limit, &mut any);
                    for (i, &d) in dirs.iter().enumerate() {
                        let t_max = limit(i).unwrap();
                        let tree = bvh.closest_hit(o, d, t_max);
                        assert_eq!(closest[i], tree, "{o:?} {i} past {past}");
                        assert_eq!(any[i], bvh.any_hit(o, d, t_max), "{o:?} {i} past {past}");
                        hits += usize::from(tree.is_some());
                    }
                }
            }
            assert!(tracer.walked > 0);
        }
        assert!(hits > 0);
    }

    #[test]
    fn rays_exactly_through_an_inner_vertex_and_along_an_inner_edge() {
        // Rays aimed at a grid roof's inner vertices and edge midpoints from 1 .. 4 m below
        // and (mirrored) above: the walk meets a ray on its triangles' edges.
        let (v, t) = grid(12, 1.0, 0.0, 0.0, 3.0);
        let bvh = Bvh::build(&v, &t).unwrap();
        let dirs = sky(SkySubdivision::Reinhart { mf: 2 }, 2);
        let below: Vec<[f64; 3]> = dirs.iter().map(|d| [d[0], d[1], -d[2]]).collect();
        for (dirs, side) in [(&dirs, -1.0), (&below, 1.0)] {
            let plan = SkyRings::new(&bvh, dirs).unwrap();
            let mut tracer = RingTracer::new(&plan, &bvh);
            let mut closest = Vec::new();
            let mut checked = 0;
            for (k, &(phi, z)) in [(0.4, 0.5), (1.9, 0.7), (3.3, 0.3), (5.0, 0.85)]
                .iter()
                .enumerate()
            {
                let i = ring_ray(&plan, dirs, z, phi - PI);
                let d = dirs[i];
                for p in [
                    [6.0, 6.0, 3.0],
                    [5.5, 7.0, 3.0],
                    [4.0, 4.5, 3.0],
                    [7.5, 7.5, 3.0],
                ] {
                    let s = (1.0 + k as f64) / d[2].abs();
                    let o = [p[0] - s * d[0], p[1] - s * d[1], p[2] - s * d[2]];
                    assert!((o[2] - 3.0) * side > 0.0);
                    closest_as_the_tree(&mut tracer, &bvh, dirs, o, &mut closest);
                    assert!(closest[i].is_some());
                    checked += 1;
                }
            }
            eprintln!(
                "through vertices and edges: {checked} origins, fanned {}, walked {}, left to \
                 the tree {}",
                tracer.fanned, tracer.walked, tracer.walks_failed
            );
        }
    }

    #[test]
    fn rays_aimed_inside_slivers_of_every_width_beside_folded_large_triangles() {
        // The sliver of the test above at widths 1e-2 .. 1e-5 m beside a neighbour 55 m high
        // folded by 0.1 .. 0.5 up and down, its mirror image, and rays aimed 1e-11 .. 5e-9 m
        // inside the shared edge (in and past the neighbour's widening, 5.5e-9 m) at points
        // along it: every ray from those origins against the tree.
        let dirs = sky(SkySubdivision::Reinhart { mf: 2 }, 2);
        let below: Vec<[f64; 3]> = dirs.iter().map(|d| [d[0], d[1], -d[2]]).collect();
        let mut origins_total = 0;
        for width in [1e-2, 1e-4, 1e-5] {
            for slope in [-0.5, 0.1, 0.5] {
                for mirrored in [false, true] {
                    let z = |z: f64| if mirrored { 6.0 - z } else { z };
                    let v = vec![
                        [-50.0, 5.0, z(3.0)],
                        [50.0, 5.0, z(3.0)],
                        [0.0, 5.0 + width, z(3.0)],
                        [0.0, -50.0, z(3.0 + 55.0 * slope)],
                        [0.0, 60.0, z(3.0)],
                    ];
                    let t = vec![[0, 1, 3], [0, 1, 2], [0, 2, 4], [2, 1, 4]];
                    let bvh = Bvh::build(&v, &t).unwrap();
                    let rays = if mirrored { &below } else { &dirs };
                    let plan = SkyRings::new(&bvh, rays).unwrap();
                    let mut origins = Vec::new();
                    for (k, &(zr, phi)) in [(0.3, -2.0), (0.6, 1.2), (0.9, 0.4)].iter().enumerate()
                    {
                        let d = rays[ring_ray(&plan, rays, zr, phi)];
                        for delta in [1e-11, 1e-10, 1e-9, 5e-9] {
                            let x = -30.0 + 20.0 * k as f64;
                            let p = [x, 5.0 + delta, z(3.0)];
                            origins.push([p[0] - 4.0 * d[0], p[1] - 4.0 * d[1], p[2] - 4.0 * d[2]]);
                        }
                    }
                    origins_total += origins.len();
                    compare(&bvh, &dirs, &origins);
                }
            }
        }
        assert_eq!(origins_total, 3 * 3 * 2 * 12);
    }
}
