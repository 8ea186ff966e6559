//! The polygon mesh type shared by every Heliform node (relaxation, FE, radiation, viewport).
//!
//! Frame: metres, x east, y north, z up. Faces are stored in CSR form (`face_offsets`,
//! `face_indices`) so that triangles, quads and general polygons live in one compact array;
//! faces are counter-clockwise seen from +z (i.e. from outside for a shell seen from above).
//!
//! Validation rules (enforced by every constructor): vertex coordinates finite, every index in
//! range, every face has at least 3 indices and no index repeated inside one face (a "pinched"
//! face is rejected because FE and triangulation cannot interpret it), and the vertex count is
//! at most [`MeshLimits::max_vertices`], checked before anything is allocated.
//!
//! Triangulation ([`Mesh::triangles`]): triangles are kept; quads are split along the shorter
//! diagonal (ties: diagonal 0-2), which maximises the minimum angle for convex planar quads
//! in the common cases; larger polygons are ear-clipped in the plane of their Newell normal,
//! always cutting the ear with the largest minimum angle (falls back to a fan if the polygon is
//! so degenerate that no ear exists). Areas and normals use Newell's vector area, exact for
//! planar polygons and the natural "projected" area for slightly warped ones.

use nalgebra::Vector3;

use std::collections::BTreeMap;

/// Upper bounds applied by everything that creates a mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshLimits {
    /// Maximum number of vertices a mesh may have (default 4 000 000).
    pub max_vertices: usize,
}

impl Default for MeshLimits {
    fn default() -> Self {
        Self {
            max_vertices: 4_000_000,
        }
    }
}

impl MeshLimits {
    /// Error if `requested` vertices exceed the limit. Call before allocating.
    pub fn check_vertices(&self, requested: usize) -> Result<(), MeshError> {
        if requested > self.max_vertices {
            Err(MeshError::TooManyVertices {
                requested,
                limit: self.max_vertices,
            })
        } else {
            Ok(())
        }
    }
}

/// A per-vertex or per-face result field. `values.len() == components * count`,
/// stored entity-major (`values[i * components + c]`).
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    pub components: usize,
    /// SI unit string, e.g. "m", "Pa".
    pub unit: String,
    pub values: Vec<f64>,
}

impl Field {
    pub fn new(components: usize, unit: impl Into<String>, values: Vec<f64>) -> Self {
        Self {
            components,
            unit: unit.into(),
            values,
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    #[error("mesh would have {requested} vertices, more than the limit of {limit}; use a coarser mesh or raise MeshLimits::max_vertices")]
    TooManyVertices { requested: usize, limit: usize },
    #[error("vertex {vertex} has a non-finite coordinate {coords:?}; all coordinates must be finite numbers")]
    NonFiniteVertex { vertex: usize, coords: [f64; 3] },
    #[error("face {face} refers to vertex {index}, but the mesh has only {vertex_count} vertices (valid 0..{vertex_count})")]
    IndexOutOfRange {
        face: usize,
        index: u32,
        vertex_count: usize,
    },
    #[error("face {face} has {count} vertices; a face needs at least 3 distinct vertices")]
    TooFewFaceVertices { face: usize, count: usize },
    #[error("face {face} uses vertex {index} more than once; split the face or remove the repeated index")]
    RepeatedFaceVertex { face: usize, index: u32 },
    #[error("CSR face offsets invalid: {0}")]
    BadOffsets(String),
    #[error("mesh too large for 32-bit indices: {0}")]
    IndexOverflow(String),
    #[error("field '{name}': {components} components x {count} entities needs {expected} values, got {got}")]
    FieldLength {
        name: String,
        components: usize,
        count: usize,
        expected: usize,
        got: usize,
    },
    #[error("field '{name}': components must be at least 1")]
    FieldComponents { name: String },
    #[error("field '{name}': value {index} is not finite")]
    FieldNonFinite { name: String, index: usize },
}

/// Polygon mesh; see the module docs for conventions.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<[f64; 3]>,
    face_offsets: Vec<u32>,
    face_indices: Vec<u32>,
    /// Per-vertex fields, e.g. "displacement_m" (3 components).
    pub vertex_fields: BTreeMap<String, Field>,
    /// Per-face fields, e.g. "von_mises_top_pa".
    pub face_fields: BTreeMap<String, Field>,
}

impl Mesh {
    /// Build from a list of faces with default [`MeshLimits`].
    pub fn new(vertices: Vec<[f64; 3]>, faces: &[Vec<u32>]) -> Result<Self, MeshError> {
        Self::new_limited(vertices, faces, &MeshLimits::default())
    }

    /// Build from a list of faces with explicit limits.
    pub fn new_limited(
        vertices: Vec<[f64; 3]>,
        faces: &[Vec<u32>],
        limits: &MeshLimits,
    ) -> Result<Self, MeshError> {
        limits.check_vertices(vertices.len())?;
        let total: usize = faces.iter().map(|f| f.len()).sum();
        if total > u32::MAX as usize {
            return Err(MeshError::IndexOverflow(format!(
                "{total} face indices exceed u32"
            )));
        }
        let mut offsets = Vec::with_capacity(faces.len() + 1);
        let mut indices = Vec::with_capacity(total);
        offsets.push(0u32);
        for f in faces {
            indices.extend_from_slice(f);
            offsets.push(indices.len() as u32);
        }
        Self::from_csr_limited(vertices, offsets, indices, limits)
    }

    /// Build from CSR arrays with default [`MeshLimits`].
    pub fn from_csr(
        vertices: Vec<[f64; 3]>,
        face_offsets: Vec<u32>,
        face_indices: Vec<u32>,
    ) -> Result<Self, MeshError> {
        Self::from_csr_limited(vertices, face_offsets, face_indices, &MeshLimits::default())
    }

    /// Build from CSR arrays (`face_offsets.len() == face_count + 1`, first 0, non-decreasing,
    /// last == `face_indices.len()`).
    pub fn from_csr_limited(
        vertices: Vec<[f64; 3]>,
        face_offsets: Vec<u32>,
        face_indices: Vec<u32>,
        limits: &MeshLimits,
    ) -> Result<Self, MeshError> {
        limits.check_vertices(vertices.len())?;
        if vertices.len() > u32::MAX as usize {
            return Err(MeshError::IndexOverflow(format!(
                "{} vertices exceed u32",
                vertices.len()
            )));
        }
        for (i, v) in vertices.iter().enumerate() {
            if !v.iter().all(|c| c.is_finite()) {
                return Err(MeshError::NonFiniteVertex {
                    vertex: i,
                    coords: *v,
                });
            }
        }
        if face_offsets.first() != Some(&0) {
            return Err(MeshError::BadOffsets(
                "face_offsets must start with 0 (len = face_count + 1)".into(),
            ));
        }
        if *face_offsets.last().unwrap_or(&0) as usize != face_indices.len() {
            return Err(MeshError::BadOffsets(format!(
                "last offset {} differs from face_indices.len() {}",
                face_offsets.last().unwrap_or(&0),
                face_indices.len()
            )));
        }
        let nv = vertices.len();
        let mut seen = vec![u32::MAX; nv];
        for f in 0..face_offsets.len() - 1 {
            let (a, b) = (face_offsets[f] as usize, face_offsets[f + 1] as usize);
            if b < a {
                return Err(MeshError::BadOffsets(format!(
                    "offsets decrease at face {f} ({a} > {b})"
                )));
            }
            if b - a < 3 {
                return Err(MeshError::TooFewFaceVertices {
                    face: f,
                    count: b - a,
                });
            }
            for &i in &face_indices[a..b] {
                if i as usize >= nv {
                    return Err(MeshError::IndexOutOfRange {
                        face: f,
                        index: i,
                        vertex_count: nv,
                    });
                }
                if seen[i as usize] == f as u32 {
                    return Err(MeshError::RepeatedFaceVertex { face: f, index: i });
                }
                seen[i as usize] = f as u32;
            }
        }
        Ok(Self {
            vertices,
            face_offsets,
            face_indices,
            vertex_fields: BTreeMap::new(),
            face_fields: BTreeMap::new(),
        })
    }

    /// Internal constructor for kernels that built valid CSR arrays themselves.
    pub(crate) fn from_parts_unchecked(
        vertices: Vec<[f64; 3]>,
        face_offsets: Vec<u32>,
        face_indices: Vec<u32>,
    ) -> Self {
        debug_assert_eq!(face_offsets.first(), Some(&0));
        Self {
            vertices,
            face_offsets,
            face_indices,
            vertex_fields: BTreeMap::new(),
            face_fields: BTreeMap::new(),
        }
    }

    pub fn vertex_count(&self) -> usize {
        self.vertices.len()
    }

    pub fn face_count(&self) -> usize {
        self.face_offsets.len() - 1
    }

    /// Vertex indices of face `f` (CCW). Panics if `f >= face_count()` like slice indexing.
    pub fn face(&self, f: usize) -> &[u32] {
        &self.face_indices[self.face_offsets[f] as usize..self.face_offsets[f + 1] as usize]
    }

    /// Iterator over all faces in order.
    pub fn faces(&self) -> impl ExactSizeIterator<Item = &[u32]> + '_ {
        self.face_offsets
            .windows(2)
            .map(move |w| &self.face_indices[w[0] as usize..w[1] as usize])
    }

    pub fn face_offsets(&self) -> &[u32] {
        &self.face_offsets
    }

    pub fn face_indices(&self) -> &[u32] {
        &self.face_indices
    }

    /// All face edges as (min, max) pairs with multiplicity, sorted.
    fn sorted_edge_list(&self) -> Vec<[u32; 2]> {
        let mut e = Vec::with_capacity(self.face_indices.len());
        for f in self.faces() {
            for k in 0..f.len() {
                let (a, b) = (f[k], f[(k + 1) % f.len()]);
                e.push(if a < b { [a, b] } else { [b, a] });
            }
        }
        e.sort_unstable();
        e
    }

    /// Unique undirected edges `[a, b]` with `a < b`, sorted lexicographically.
    pub fn edges(&self) -> Vec<[u32; 2]> {
        let mut e = self.sorted_edge_list();
        e.dedup();
        e
    }

    /// Edges used by exactly one face, `[a, b]` with `a < b`, sorted.
    pub fn boundary_edges(&self) -> Vec<[u32; 2]> {
        let e = self.sorted_edge_list();
        let mut out = Vec::new();
        let mut i = 0;
        while i < e.len() {
            let mut j = i + 1;
            while j < e.len() && e[j] == e[i] {
                j += 1;
            }
            if j - i == 1 {
                out.push(e[i]);
            }
            i = j;
        }
        out
    }

    /// Boundary edges oriented as they appear in their face (a -> b, CCW), sorted.
    pub fn boundary_edges_directed(&self) -> Vec<[u32; 2]> {
        let und = self.boundary_edges();
        let mut out = Vec::with_capacity(und.len());
        for f in self.faces() {
            for k in 0..f.len() {
                let (a, b) = (f[k], f[(k + 1) % f.len()]);
                let key = if a < b { [a, b] } else { [b, a] };
                if und.binary_search(&key).is_ok() {
                    out.push([a, b]);
                }
            }
        }
        out.sort_unstable();
        out
    }

    /// `true` for every vertex on a boundary edge.
    pub fn boundary_vertices(&self) -> Vec<bool> {
        let mut b = vec![false; self.vertex_count()];
        for [u, v] in self.boundary_edges() {
            b[u as usize] = true;
            b[v as usize] = true;
        }
        b
    }

    /// Newell vector (twice the vector area) of face `f`.
    fn newell(&self, f: usize) -> [f64; 3] {
        newell(self.face(f).iter().map(|&i| self.vertices[i as usize]))
    }

    /// Unit normal of face `f` (Newell); `[0, 0, 0]` for a zero-area face.
    pub fn face_normal(&self, f: usize) -> [f64; 3] {
        Vector3::from(self.newell(f))
            .try_normalize(0.0)
            .map_or([0.0; 3], Into::into)
    }

    /// Area of face `f` in m^2 (magnitude of the Newell vector area).
    pub fn face_area(&self, f: usize) -> f64 {
        0.5 * Vector3::from(self.newell(f)).norm()
    }

    /// Total area in m^2.
    pub fn area(&self) -> f64 {
        (0..self.face_count()).map(|f| self.face_area(f)).sum()
    }

    /// Axis-aligned bounds `(min, max)`; `None` for a mesh without vertices.
    pub fn bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        let first = *self.vertices.first()?;
        let (mut lo, mut hi) = (first, first);
        for v in &self.vertices {
            for k in 0..3 {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
        Some((lo, hi))
    }

    /// Triangulation (see module docs for the rule). Deterministic.
    pub fn triangles(&self) -> Vec<[u32; 3]> {
        self.triangles_with_faces().0
    }

    /// [`Mesh::triangles`] with, for each triangle, the face it came from (to map per-triangle
    /// results back to faces).
    pub fn triangles_with_faces(&self) -> (Vec<[u32; 3]>, Vec<u32>) {
        let mut out = Vec::with_capacity(self.face_indices.len());
        let mut from = Vec::with_capacity(self.face_indices.len());
        for (fi, f) in self.faces().enumerate() {
            let before = out.len();
            match f.len() {
                3 => out.push([f[0], f[1], f[2]]),
                4 => {
                    let p = |k: usize| self.vertices[f[k] as usize];
                    let d02 = dist2(p(0), p(2));
                    let d13 = dist2(p(1), p(3));
                    if d13 < d02 {
                        out.push([f[1], f[2], f[3]]);
                        out.push([f[3], f[0], f[1]]);
                    } else {
                        out.push([f[0], f[1], f[2]]);
                        out.push([f[2], f[3], f[0]]);
                    }
                }
                _ => {
                    let n = self.newell(fi);
                    let pts: Vec<[f64; 2]> = f
                        .iter()
                        .map(|&i| project_to_plane(self.vertices[i as usize], n))
                        .collect();
                    for [a, b, c] in triangulate_polygon(&pts) {
                        out.push([f[a], f[b], f[c]]);
                    }
                }
            }
            from.resize(out.len(), fi as u32);
            debug_assert!(out.len() > before);
        }
        (out, from)
    }

    /// Set a per-vertex field (length checked: `components * vertex_count` finite values).
    pub fn set_vertex_field(&mut self, name: &str, field: Field) -> Result<(), MeshError> {
        check_field(name, &field, self.vertex_count())?;
        self.vertex_fields.insert(name.to_string(), field);
        Ok(())
    }

    /// Set a per-face field (length checked: `components * face_count` finite values).
    pub fn set_face_field(&mut self, name: &str, field: Field) -> Result<(), MeshError> {
        check_field(name, &field, self.face_count())?;
        self.face_fields.insert(name.to_string(), field);
        Ok(())
    }
}

fn check_field(name: &str, field: &Field, count: usize) -> Result<(), MeshError> {
    if field.components == 0 {
        return Err(MeshError::FieldComponents { name: name.into() });
    }
    let expected = field.components.saturating_mul(count);
    if field.values.len() != expected {
        return Err(MeshError::FieldLength {
            name: name.into(),
            components: field.components,
            count,
            expected,
            got: field.values.len(),
        });
    }
    if let Some(index) = field.values.iter().position(|v| !v.is_finite()) {
        return Err(MeshError::FieldNonFinite {
            name: name.into(),
            index,
        });
    }
    Ok(())
}

pub(crate) fn newell(pts: impl Iterator<Item = [f64; 3]> + Clone) -> [f64; 3] {
    // Shift by the first point to reduce cancellation for meshes far from the origin.
    let mut it = pts.clone();
    let o = match it.next() {
        Some(p) => p,
        None => return [0.0; 3],
    };
    let rel: Vec<[f64; 3]> = pts
        .map(|p| [p[0] - o[0], p[1] - o[1], p[2] - o[2]])
        .collect();
    let mut n = [0.0; 3];
    for k in 0..rel.len() {
        let a = rel[k];
        let b = rel[(k + 1) % rel.len()];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    n
}

fn dist2(a: [f64; 3], b: [f64; 3]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
}

/// 2D coordinates in a plane perpendicular to `n` (right-handed, so CCW about `n` stays CCW).
fn project_to_plane(p: [f64; 3], n: [f64; 3]) -> [f64; 2] {
    let Some(n) = Vector3::from(n).try_normalize(0.0) else {
        return [p[0], p[1]];
    };
    // A helper axis not parallel to n.
    let h = if n.z.abs() < 0.9 {
        Vector3::z()
    } else {
        Vector3::x()
    };
    let e1 = h.cross(&n).normalize();
    let e2 = n.cross(&e1);
    let p = Vector3::from(p);
    [p.dot(&e1), p.dot(&e2)]
}

fn cross2(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Minimum interior angle (radians) of triangle abc.
pub(crate) fn tri_min_angle(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let ang = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        let u = [q[0] - p[0], q[1] - p[1]];
        let v = [r[0] - p[0], r[1] - p[1]];
        let cr = u[0] * v[1] - u[1] * v[0];
        let d = u[0] * v[0] + u[1] * v[1];
        cr.abs().atan2(d)
    };
    ang(a, b, c).min(ang(b, c, a)).min(ang(c, a, b))
}

/// Triangulation of a simple polygon (either orientation): for up to 16 vertices the
/// triangulation maximising the smallest angle (dynamic programme over valid diagonals,
/// O(n^3)), else [`ear_clip`]. Falls back to ear clipping if no valid triangulation is found.
pub(crate) fn triangulate_polygon(pts: &[[f64; 2]]) -> Vec<[usize; 3]> {
    let n = pts.len();
    if !(4..=16).contains(&n) {
        return ear_clip(pts);
    }
    let area2: f64 = (0..n)
        .map(|k| {
            let (a, b) = (pts[k], pts[(k + 1) % n]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum();
    let flip = area2 < 0.0;
    let p: Vec<[f64; 2]> = pts
        .iter()
        .map(|q| if flip { [q[0], -q[1]] } else { *q })
        .collect();
    let orient = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| cross2(a, b, c);
    let seg_touch = |a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]| {
        let (o1, o2, o3, o4) = (
            orient(a, b, c),
            orient(a, b, d),
            orient(c, d, a),
            orient(c, d, b),
        );
        (o1 * o2 <= 0.0) && (o3 * o4 <= 0.0)
    };
    let inside = |q: [f64; 2]| {
        let mut c = false;
        for i in 0..n {
            let (a, b) = (p[i], p[(i + 1) % n]);
            if (a[1] > q[1]) != (b[1] > q[1]) {
                let x = a[0] + (q[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                if q[0] < x {
                    c = !c;
                }
            }
        }
        c
    };
    let mut valid = vec![false; n * n];
    for i in 0..n {
        for j in i + 1..n {
            let ok = if j == i + 1 || (i == 0 && j == n - 1) {
                true
            } else {
                let mid = [(p[i][0] + p[j][0]) / 2.0, (p[i][1] + p[j][1]) / 2.0];
                inside(mid)
                    && (0..n).all(|e| {
                        let f = (e + 1) % n;
                        e == i || e == j || f == i || f == j || !seg_touch(p[i], p[j], p[e], p[f])
                    })
            };
            valid[i * n + j] = ok;
        }
    }
    // best[i][j]: max-min angle of the sub-polygon i..=j, choice[i][j]: apex k
    let mut best = vec![f64::INFINITY; n * n];
    let mut choice = vec![usize::MAX; n * n];
    for len in 2..n {
        for i in 0..n - len {
            let j = i + len;
            let mut b = f64::NEG_INFINITY;
            if valid[i * n + j] {
                for k in i + 1..j {
                    if !valid[i * n + k] || !valid[k * n + j] || choice_ok(&choice, n, i, k, j) {
                        continue;
                    }
                    if orient(p[i], p[k], p[j]) <= 0.0 {
                        continue;
                    }
                    let v = best[i * n + k]
                        .min(best[k * n + j])
                        .min(tri_min_angle(p[i], p[k], p[j]));
                    if v > b {
                        b = v;
                        choice[i * n + j] = k;
                    }
                }
            }
            best[i * n + j] = b;
        }
    }
    if best[n - 1] <= 0.0 {
        return ear_clip(pts);
    }
    let mut out = Vec::with_capacity(n - 2);
    let mut stack = vec![(0usize, n - 1)];
    while let Some((i, j)) = stack.pop() {
        if j < i + 2 {
            continue;
        }
        let k = choice[i * n + j];
        out.push([i, k, j]);
        stack.push((i, k));
        stack.push((k, j));
    }
    out
}

/// Sub-polygons that are unsolvable are marked by best = -inf; this helper rejects apexes
/// whose sub-chains have no triangulation (choice unset for a chain of >= 3 vertices).
fn choice_ok(choice: &[usize], n: usize, i: usize, k: usize, j: usize) -> bool {
    (k >= i + 2 && choice[i * n + k] == usize::MAX)
        || (j >= k + 2 && choice[k * n + j] == usize::MAX)
}

/// Ear clipping of a CCW simple polygon; returns local index triples. Picks the ear with the
/// largest minimum angle at each step (O(n^3) worst case, polygons here are small). Falls back
/// to a fan when no valid ear exists (degenerate input), so it always terminates.
pub(crate) fn ear_clip(pts: &[[f64; 2]]) -> Vec<[usize; 3]> {
    let n = pts.len();
    let mut out = Vec::with_capacity(n.saturating_sub(2));
    if n < 3 {
        return out;
    }
    // orientation: make working order CCW
    let area2: f64 = (0..n)
        .map(|k| {
            let (a, b) = (pts[k], pts[(k + 1) % n]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum();
    let mut idx: Vec<usize> = (0..n).collect();
    let flip = area2 < 0.0;
    let p = |i: usize| {
        let q = pts[i];
        if flip {
            [q[0], -q[1]]
        } else {
            q
        }
    };
    while idx.len() > 3 {
        let m = idx.len();
        let mut best: Option<(f64, usize)> = None;
        for k in 0..m {
            let (ia, ib, ic) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
            let (a, b, c) = (p(ia), p(ib), p(ic));
            if cross2(a, b, c) <= 0.0 {
                continue; // reflex or degenerate corner
            }
            let blocked = idx.iter().any(|&j| {
                if j == ia || j == ib || j == ic {
                    return false;
                }
                let q = p(j);
                cross2(a, b, q) >= 0.0 && cross2(b, c, q) >= 0.0 && cross2(c, a, q) >= 0.0
            });
            if blocked {
                continue;
            }
            let q = tri_min_angle(a, b, c);
            if best.is_none_or(|(bq, _)| q > bq) {
                best = Some((q, k));
            }
        }
        let k = match best {
            Some((_, k)) => k,
            None => {
                // degenerate: fan the rest
                for t in 1..m - 1 {
                    out.push([idx[0], idx[t], idx[t + 1]]);
                }
                return out;
            }
        };
        let m = idx.len();
        out.push([idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]]);
        idx.remove(k);
    }
    out.push([idx[0], idx[1], idx[2]]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_square() -> Mesh {
        Mesh::new(
            vec![[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]],
            &[vec![0, 1, 2, 3]],
        )
        .unwrap()
    }

    #[test]
    fn validation_errors() {
        let v = vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]];
        assert!(matches!(
            Mesh::new(v.clone(), &[vec![0, 1, 3]]),
            Err(MeshError::IndexOutOfRange {
                face: 0,
                index: 3,
                ..
            })
        ));
        assert!(matches!(
            Mesh::new(v.clone(), &[vec![0, 1]]),
            Err(MeshError::TooFewFaceVertices { face: 0, count: 2 })
        ));
        assert!(matches!(
            Mesh::new(v.clone(), &[vec![0, 1, 2], vec![0, 1, 1]]),
            Err(MeshError::RepeatedFaceVertex { face: 1, index: 1 })
        ));
        let mut bad = v.clone();
        bad[2][1] = f64::NAN;
        assert!(matches!(
            Mesh::new(bad, &[vec![0, 1, 2]]),
            Err(MeshError::NonFiniteVertex { vertex: 2, .. })
        ));
        let lim = MeshLimits { max_vertices: 2 };
        let e = Mesh::new_limited(v.clone(), &[vec![0, 1, 2]], &lim).unwrap_err();
        assert_eq!(
            e,
            MeshError::TooManyVertices {
                requested: 3,
                limit: 2
            }
        );
        assert!(e.to_string().contains('3') && e.to_string().contains('2'));
        assert!(matches!(
            Mesh::from_csr(v, vec![0, 3, 2], vec![0, 1, 2]),
            Err(MeshError::BadOffsets(_))
        ));
    }

    #[test]
    fn square_geometry() {
        let m = unit_square();
        assert_eq!(m.face_area(0), 1.0);
        assert_eq!(m.face_normal(0), [0.0, 0.0, 1.0]);
        assert_eq!(m.edges(), vec![[0, 1], [0, 3], [1, 2], [2, 3]]);
        assert_eq!(m.boundary_edges().len(), 4);
        assert_eq!(m.boundary_vertices(), vec![true; 4]);
        assert_eq!(m.bounds(), Some(([0., 0., 0.], [1., 1., 0.])));
        let t = m.triangles();
        assert_eq!(t.len(), 2);
    }

    #[test]
    fn two_squares_shared_edge_is_interior() {
        let m = Mesh::new(
            vec![
                [0., 0., 0.],
                [1., 0., 0.],
                [2., 0., 0.],
                [0., 1., 0.],
                [1., 1., 0.],
                [2., 1., 0.],
            ],
            &[vec![0, 1, 4, 3], vec![1, 2, 5, 4]],
        )
        .unwrap();
        assert_eq!(m.edges().len(), 7);
        assert_eq!(m.boundary_edges().len(), 6);
        assert!(!m.boundary_edges().contains(&[1, 4]));
        assert_eq!(m.area(), 2.0);
    }

    #[test]
    fn quad_split_uses_shorter_diagonal() {
        // Rhombus with diagonals 0-2 of length 4 and 1-3 of length 2: split must use 1-3.
        let m = Mesh::new(
            vec![[-2., 0., 0.], [0., -1., 0.], [2., 0., 0.], [0., 1., 0.]],
            &[vec![0, 1, 2, 3]],
        )
        .unwrap();
        let t = m.triangles();
        for tri in &t {
            assert!(tri.contains(&1) && tri.contains(&3));
        }
    }

    #[test]
    fn polygon_triangulation_area_and_orientation() {
        // L-shaped hexagon (non-convex), area 3 (three unit squares).
        let v = vec![
            [0., 0., 0.],
            [2., 0., 0.],
            [2., 1., 0.],
            [1., 1., 0.],
            [1., 2., 0.],
            [0., 2., 0.],
        ];
        let m = Mesh::new(v.clone(), &[vec![0, 1, 2, 3, 4, 5]]).unwrap();
        assert!((m.area() - 3.0).abs() < 1e-15);
        let t = m.triangles();
        assert_eq!(t.len(), 4);
        let mut a = 0.0;
        for [i, j, k] in t {
            let (p, q, r) = (v[i as usize], v[j as usize], v[k as usize]);
            let s = 0.5 * ((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]));
            assert!(s > 0.0, "triangle must be CCW");
            a += s;
        }
        assert!((a - 3.0).abs() < 1e-12);
    }

    #[test]
    fn fields_are_length_checked() {
        let mut m = unit_square();
        assert!(m
            .set_vertex_field("d", Field::new(3, "m", vec![0.0; 12]))
            .is_ok());
        assert!(matches!(
            m.set_vertex_field("d", Field::new(3, "m", vec![0.0; 11])),
            Err(MeshError::FieldLength {
                expected: 12,
                got: 11,
                ..
            })
        ));
        assert!(m
            .set_face_field("s", Field::new(1, "Pa", vec![1.0]))
            .is_ok());
        assert!(m
            .set_face_field("s", Field::new(1, "Pa", vec![f64::NAN]))
            .is_err());
    }
}
