//! Support (boundary-condition) selection on a mesh.
//!
//! A [`SupportRule`] = selector + fixed directions. Rules are resolved against the mesh alone
//! (no footprint needed, so they also work on imported or relaxed meshes):
//!
//! * `Corners`: boundary vertices where the boundary polyline turns by more than 30 deg
//!   (angle between the incoming and outgoing boundary edge, in 3D).
//! * `Boundary`: every vertex on a boundary edge.
//! * `AlongLongEdges(n)`: the outline is split into sides between consecutive corners; the
//!   first long side is the longest side (chord length; ties: lowest start vertex), the second
//!   is the longest remaining side parallel to it (within 10 deg), or else the longest
//!   remaining side. On each, `n >= 2` points equally spaced on the chord (ends = corners
//!   included) are snapped to the nearest boundary vertex (ties: lowest index). For the
//!   Heimberg 48 x 72 m rectangle, n = 5 gives the 10 supports at 18 m spacing.
//! * `Nearest(points)`: nearest vertex (any) to each point (ties: lowest index).
//! * `Plane { axis, value, tolerance }`: |coordinate - value| <= tolerance.
//! * `Indices(list)`: range-checked.
//!
//! A vertex selected by several rules gets the union of their directions. A rule that
//! selects nothing is an error naming the rule index and the selector.

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::Deserialize;
use thiserror::Error;

use crate::kernels::geometry::mesh::Mesh;

/// Set of fixed degrees of freedom (bit set over ux uy uz rx ry rz).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct FixSet(u8);

impl FixSet {
    pub const UX: FixSet = FixSet(1);
    pub const UY: FixSet = FixSet(2);
    pub const UZ: FixSet = FixSet(4);
    pub const RX: FixSet = FixSet(8);
    pub const RY: FixSet = FixSet(16);
    pub const RZ: FixSet = FixSet(32);
    /// All translations fixed (pin).
    pub const PINNED: FixSet = FixSet(7);
    /// Translations and rotations fixed (clamp).
    pub const FIXED: FixSet = FixSet(63);
    const NAMES: [&'static str; 6] = ["ux", "uy", "uz", "rx", "ry", "rz"];

    pub fn union(self, o: FixSet) -> FixSet {
        FixSet(self.0 | o.0)
    }
    pub fn contains(self, o: FixSet) -> bool {
        self.0 & o.0 == o.0
    }
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
    /// Flags in the order ux uy uz rx ry rz.
    pub fn as_array(self) -> [bool; 6] {
        std::array::from_fn(|k| self.0 & (1 << k) != 0)
    }
    /// Parse one direction name ("ux", ..., "rz").
    pub fn from_name(name: &str) -> Option<FixSet> {
        Self::NAMES
            .iter()
            .position(|&n| n == name)
            .map(|k| FixSet(1 << k))
    }
}

impl<'de> Deserialize<'de> for FixSet {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = FixSet;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(r#""pinned", "fixed" or a non-empty list like ["ux", "uz"]"#)
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<FixSet, E> {
                match s {
                    "pinned" => Ok(FixSet::PINNED),
                    "fixed" => Ok(FixSet::FIXED),
                    _ => Err(E::invalid_value(de::Unexpected::Str(s), &self)),
                }
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<FixSet, A::Error> {
                let mut f = FixSet(0);
                let mut n = 0usize;
                while let Some(s) = seq.next_element::<String>()? {
                    n += 1;
                    if n > 64 {
                        return Err(de::Error::custom("fix list too long"));
                    }
                    match FixSet::from_name(&s) {
                        Some(x) => f = f.union(x),
                        None => {
                            return Err(de::Error::custom(format!(
                                "unknown direction '{s}'; use ux, uy, uz, rx, ry, rz"
                            )))
                        }
                    }
                }
                if f.is_empty() {
                    return Err(de::Error::custom(
                        "fix list is empty; name at least one of ux, uy, uz, rx, ry, rz",
                    ));
                }
                Ok(f)
            }
        }
        d.deserialize_any(V)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    X,
    Y,
    Z,
}

#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Selector {
    Corners,
    Boundary,
    AlongLongEdges(usize),
    Nearest(Vec<[f64; 3]>),
    Plane {
        axis: Axis,
        value: f64,
        tolerance: f64,
    },
    Indices(Vec<u32>),
}

#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupportRule {
    pub select: Selector,
    pub fix: FixSet,
}

/// Resolved supports, sorted by vertex, one entry per vertex.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Supports {
    pub entries: Vec<(u32, FixSet)>,
}

impl Supports {
    /// `true` for every supported vertex of a mesh of `vertex_count` vertices; `Err` gives the
    /// first support that is not a vertex of it.
    pub fn fixed_mask(&self, vertex_count: usize) -> Result<Vec<bool>, u32> {
        let mut fixed = vec![false; vertex_count];
        for &(v, _) in &self.entries {
            *fixed.get_mut(v as usize).ok_or(v)? = true;
        }
        Ok(fixed)
    }
}

#[derive(Debug, Clone, PartialEq, Error)]
pub enum SupportsError {
    #[error(
        "support rule {rule} ({selector}) selects no vertex; check the selector against the mesh"
    )]
    Empty { rule: usize, selector: String },
    #[error("support rule {rule}: vertex index {index} out of range (mesh has {count} vertices)")]
    IndexOutOfRange {
        rule: usize,
        index: u32,
        count: usize,
    },
    #[error("support rule {rule}: {what}")]
    BadParameter { rule: usize, what: String },
    #[error("support rule {rule} fixes no direction; give at least one of ux uy uz rx ry rz")]
    NoDirections { rule: usize },
    #[error("support rule {rule}: the mesh outline has {found} sides between corners; along_long_edges needs at least 2")]
    NoLongEdges { rule: usize, found: usize },
}

/// Turn angle (deg) above which a boundary vertex counts as a corner.
pub const CORNER_TURN_DEG: f64 = 30.0;

/// Resolve the rules on `mesh`.
pub fn resolve_supports(mesh: &Mesh, rules: &[SupportRule]) -> Result<Supports, SupportsError> {
    let nv = mesh.vertex_count();
    let mut fix = vec![FixSet(0); nv];
    let mut outline: Option<Outline> = None;
    for (ri, rule) in rules.iter().enumerate() {
        if rule.fix.is_empty() {
            return Err(SupportsError::NoDirections { rule: ri });
        }
        let sel: Vec<u32> = match &rule.select {
            Selector::Boundary => mesh
                .boundary_vertices()
                .iter()
                .enumerate()
                .filter(|(_, &b)| b)
                .map(|(i, _)| i as u32)
                .collect(),
            Selector::Corners => outline
                .get_or_insert_with(|| Outline::new(mesh))
                .corners
                .clone(),
            Selector::AlongLongEdges(n) => {
                if *n < 2 || *n > 100_000 {
                    return Err(SupportsError::BadParameter {
                        rule: ri,
                        what: format!(
                            "along_long_edges needs 2..=100000 points per edge (ends included), got {n}"
                        ),
                    });
                }
                let o = outline.get_or_insert_with(|| Outline::new(mesh));
                along_long_edges(mesh, o, *n, ri)?
            }
            Selector::Nearest(points) => {
                let mut out = Vec::with_capacity(points.len());
                for p in points {
                    if !p.iter().all(|c| c.is_finite()) {
                        return Err(SupportsError::BadParameter {
                            rule: ri,
                            what: format!("nearest point {p:?} is not finite"),
                        });
                    }
                    if let Some(i) = nearest(mesh, *p, |_| true) {
                        out.push(i);
                    }
                }
                out
            }
            Selector::Plane {
                axis,
                value,
                tolerance,
            } => {
                if !value.is_finite() || !tolerance.is_finite() || *tolerance < 0.0 {
                    return Err(SupportsError::BadParameter {
                        rule: ri,
                        what: format!(
                            "plane value {value} and tolerance {tolerance} must be finite, tolerance >= 0"
                        ),
                    });
                }
                let k = match axis {
                    Axis::X => 0,
                    Axis::Y => 1,
                    Axis::Z => 2,
                };
                (0..nv as u32)
                    .filter(|&i| (mesh.vertices[i as usize][k] - value).abs() <= *tolerance)
                    .collect()
            }
            Selector::Indices(list) => {
                for &i in list {
                    if i as usize >= nv {
                        return Err(SupportsError::IndexOutOfRange {
                            rule: ri,
                            index: i,
                            count: nv,
                        });
                    }
                }
                list.clone()
            }
        };
        if sel.is_empty() {
            return Err(SupportsError::Empty {
                rule: ri,
                selector: format!("{:?}", rule.select),
            });
        }
        for i in sel {
            fix[i as usize] = fix[i as usize].union(rule.fix);
        }
    }
    Ok(Supports {
        entries: fix
            .into_iter()
            .enumerate()
            .filter(|(_, f)| !f.is_empty())
            .map(|(i, f)| (i as u32, f))
            .collect(),
    })
}

fn nearest(mesh: &Mesh, p: [f64; 3], keep: impl Fn(usize) -> bool) -> Option<u32> {
    let mut best: Option<(f64, u32)> = None;
    for (i, v) in mesh.vertices.iter().enumerate() {
        if !keep(i) {
            continue;
        }
        let d = (v[0] - p[0]).powi(2) + (v[1] - p[1]).powi(2) + (v[2] - p[2]).powi(2);
        if best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, i as u32));
        }
    }
    best.map(|b| b.1)
}

/// Boundary loops with their corners.
struct Outline {
    /// Corner vertices, sorted.
    corners: Vec<u32>,
    /// Sides: (start corner, end corner) in loop order.
    sides: Vec<(u32, u32)>,
    boundary: Vec<bool>,
}

impl Outline {
    fn new(mesh: &Mesh) -> Self {
        let directed = mesh.boundary_edges_directed();
        let boundary = mesh.boundary_vertices();
        // next[a] = b for directed boundary edge a -> b (first one if non-manifold)
        let mut next = vec![u32::MAX; mesh.vertex_count()];
        for &[a, b] in &directed {
            if next[a as usize] == u32::MAX {
                next[a as usize] = b;
            }
        }
        let mut visited = vec![false; mesh.vertex_count()];
        let mut corners = Vec::new();
        let mut sides = Vec::new();
        for &[start, _] in &directed {
            if visited[start as usize] {
                continue;
            }
            // walk the loop (bounded by the number of boundary edges)
            let mut lp = vec![start];
            visited[start as usize] = true;
            let mut cur = next[start as usize];
            let mut steps = 0;
            while cur != u32::MAX && cur != start && steps <= directed.len() {
                if visited[cur as usize] {
                    break;
                }
                visited[cur as usize] = true;
                lp.push(cur);
                cur = next[cur as usize];
                steps += 1;
            }
            let n = lp.len();
            if n < 3 {
                continue;
            }
            let cos_lim = CORNER_TURN_DEG.to_radians().cos();
            let lc: Vec<u32> = (0..n)
                .filter(|&k| {
                    let p = mesh.vertices[lp[(k + n - 1) % n] as usize];
                    let v = mesh.vertices[lp[k] as usize];
                    let q = mesh.vertices[lp[(k + 1) % n] as usize];
                    let a = [v[0] - p[0], v[1] - p[1], v[2] - p[2]];
                    let b = [q[0] - v[0], q[1] - v[1], q[2] - v[2]];
                    let la = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                    let lb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
                    la > 0.0
                        && lb > 0.0
                        && (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (la * lb) < cos_lim
                })
                .map(|k| lp[k])
                .collect();
            for k in 0..lc.len() {
                sides.push((lc[k], lc[(k + 1) % lc.len()]));
            }
            corners.extend(lc);
        }
        corners.sort_unstable();
        Self {
            corners,
            sides,
            boundary,
        }
    }
}

fn along_long_edges(
    mesh: &Mesh,
    o: &Outline,
    n: usize,
    rule: usize,
) -> Result<Vec<u32>, SupportsError> {
    if o.sides.len() < 2 {
        return Err(SupportsError::NoLongEdges {
            rule,
            found: o.sides.len(),
        });
    }
    let p = |i: u32| mesh.vertices[i as usize];
    let vec = |s: (u32, u32)| {
        let (a, b) = (p(s.0), p(s.1));
        [b[0] - a[0], b[1] - a[1], b[2] - a[2]]
    };
    let len = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    // longest side; ties: lowest start vertex
    let by_len = |i: &usize, j: &usize| {
        len(vec(o.sides[*i]))
            .total_cmp(&len(vec(o.sides[*j])))
            .then(o.sides[*j].0.cmp(&o.sides[*i].0))
    };
    let idx: Vec<usize> = (0..o.sides.len()).collect();
    let first = *idx.iter().max_by(|a, b| by_len(a, b)).unwrap_or(&0);
    let d1 = vec(o.sides[first]);
    let parallel = |i: usize| {
        let d = vec(o.sides[i]);
        let c = (d[0] * d1[0] + d[1] * d1[1] + d[2] * d1[2]) / (len(d) * len(d1));
        c.abs() >= 10f64.to_radians().cos()
    };
    let rest: Vec<usize> = idx.iter().copied().filter(|&i| i != first).collect();
    let second = rest
        .iter()
        .copied()
        .filter(|&i| parallel(i))
        .max_by(|a, b| by_len(a, b))
        .or_else(|| rest.iter().copied().max_by(|a, b| by_len(a, b)))
        .unwrap_or(first);
    let mut out = Vec::with_capacity(2 * n);
    for s in [o.sides[first], o.sides[second]] {
        let (a, b) = (p(s.0), p(s.1));
        for k in 0..n {
            let t = k as f64 / (n - 1) as f64;
            let q = [
                a[0] + t * (b[0] - a[0]),
                a[1] + t * (b[1] - a[1]),
                a[2] + t * (b[2] - a[2]),
            ];
            if let Some(i) = nearest(mesh, q, |i| o.boundary[i]) {
                out.push(i);
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::geometry::mesh::MeshLimits;
    use crate::kernels::site::footprint::Footprint;
    use crate::kernels::site::topology::{mesh_footprint, Pattern, Size};

    fn heimberg() -> Mesh {
        let fp = Footprint::rectangle(48.0, 72.0, 0.0).unwrap();
        mesh_footprint(
            &fp,
            Pattern::Quad,
            Size::EdgeLength(2.0),
            &MeshLimits::default(),
        )
        .unwrap()
        .mesh
    }

    fn rules(json: &str) -> Vec<SupportRule> {
        serde_json::from_str(json).unwrap()
    }

    #[test]
    fn heimberg_ten_supports() {
        // Heimberg: 10 supports, 5 per long side, 18 m apart on x = +-24 (orientation 0).
        let m = heimberg();
        let s = resolve_supports(
            &m,
            &rules(r#"[{"select": {"along_long_edges": 5}, "fix": "pinned"}]"#),
        )
        .unwrap();
        assert_eq!(s.entries.len(), 10);
        let mut pts: Vec<(f64, f64)> = s
            .entries
            .iter()
            .map(|&(i, f)| {
                assert_eq!(f, FixSet::PINNED);
                let v = m.vertices[i as usize];
                (v[0], v[1])
            })
            .collect();
        pts.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let mut want = Vec::new();
        for x in [-24.0, 24.0] {
            for y in [-36.0, -18.0, 0.0, 18.0, 36.0] {
                want.push((x, y));
            }
        }
        assert_eq!(pts, want);
        // sorted by vertex
        assert!(s.entries.windows(2).all(|w| w[0].0 < w[1].0));
    }

    #[test]
    fn corners_boundary_and_union() {
        let m = heimberg();
        let s = resolve_supports(
            &m,
            &rules(
                r#"[{"select": "boundary", "fix": ["uz"]},
                    {"select": "corners", "fix": "fixed"},
                    {"select": {"plane": {"axis": "x", "value": -24.0, "tolerance": 1e-9}}, "fix": ["ux", "uy"]}]"#,
            ),
        )
        .unwrap();
        // boundary of a 24 x 36 grid: 2 * (24 + 36) = 120 vertices
        assert_eq!(s.entries.len(), 120);
        let get = |x: f64, y: f64| {
            let i = m
                .vertices
                .iter()
                .position(|v| v[0] == x && v[1] == y)
                .unwrap() as u32;
            s.entries.iter().find(|e| e.0 == i).map(|e| e.1)
        };
        assert_eq!(get(24.0, 36.0), Some(FixSet::FIXED));
        assert_eq!(get(24.0, 0.0), Some(FixSet::UZ));
        assert_eq!(get(-24.0, 0.0), Some(FixSet::PINNED)); // uz + ux + uy
        assert_eq!(get(0.0, 0.0), None);
        let c =
            resolve_supports(&m, &rules(r#"[{"select": "corners", "fix": "pinned"}]"#)).unwrap();
        assert_eq!(c.entries.len(), 4);
    }

    #[test]
    fn nearest_and_indices() {
        let m = heimberg();
        let s = resolve_supports(
            &m,
            &rules(r#"[{"select": {"nearest": [[0.9, 1.1, 0.3], [100, 100, 0]]}, "fix": ["rz"]}, {"select": {"indices": [0]}, "fix": "pinned"}]"#),
        )
        .unwrap();
        let pos: Vec<[f64; 3]> = s.entries.iter().map(|e| m.vertices[e.0 as usize]).collect();
        // Vertex 0 is the (-24, -36) corner. Grid vertices sit on even coordinates; from
        // (0.9, 1.1, 0.3): (0, 2) is 1.31 m away, (2, 2) and (0, 0) 1.45 m, so (0, 2) wins.
        // (100, 100) -> corner (24, 36).
        assert!(pos.contains(&[-24.0, -36.0, 0.0]));
        assert!(pos.contains(&[0.0, 2.0, 0.0]));
        assert!(pos.contains(&[24.0, 36.0, 0.0]));
        assert_eq!(s.entries.len(), 3);
    }

    #[test]
    fn errors() {
        let m = heimberg();
        let e = resolve_supports(
            &m,
            &rules(r#"[{"select": "corners", "fix": "pinned"}, {"select": {"plane": {"axis": "z", "value": 5.0, "tolerance": 0.1}}, "fix": "fixed"}]"#),
        )
        .unwrap_err();
        assert!(matches!(e, SupportsError::Empty { rule: 1, .. }));
        assert!(e.to_string().contains("rule 1") && e.to_string().contains("Plane"));
        assert!(matches!(
            resolve_supports(
                &m,
                &rules(r#"[{"select": {"indices": [925]}, "fix": "pinned"}]"#)
            ),
            Err(SupportsError::IndexOutOfRange {
                rule: 0,
                index: 925,
                count: 925
            })
        ));
        assert!(matches!(
            resolve_supports(
                &m,
                &rules(r#"[{"select": {"along_long_edges": 1}, "fix": "pinned"}]"#)
            ),
            Err(SupportsError::BadParameter { rule: 0, .. })
        ));
        // JSON strictness
        for bad in [
            r#"[{"select": "corners", "fix": "pinned", "extra": 1}]"#,
            r#"[{"select": "corner", "fix": "pinned"}]"#,
            r#"[{"select": "corners", "fix": ["uw"]}]"#,
            r#"[{"select": "corners", "fix": []}]"#,
            r#"[{"select": "corners", "fix": "clamped"}]"#,
            r#"[{"select": {"plane": {"axis": "x", "value": 0, "tolerance": 0, "foo": 1}}, "fix": "pinned"}]"#,
        ] {
            assert!(
                serde_json::from_str::<Vec<SupportRule>>(bad).is_err(),
                "{bad}"
            );
        }
    }
}
