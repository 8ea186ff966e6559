//! Which vertices a behaviour acts on: regions of a shell's plan (a side of the hall, a band
//! along the boundary, a polygon, a list), and the free edges between supports that an edge
//! lift raises.
//!
//! Plan directions are by true north (x east, y north). A boundary edge belongs to the side its
//! outward normal faces (within 45 degrees); a vertex to a side when it lies within `depth_m`
//! (plan distance) of that side's boundary edges.

use crate::kernels::geometry::mesh::Mesh;
use crate::kernels::site::footprint::{point_in_polygon, seg_dist};

/// A side of the hall, by the direction its boundary faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    North,
    East,
    South,
    West,
}

impl Side {
    /// Unit plan vector the side faces.
    pub fn outward(self) -> [f64; 2] {
        match self {
            Side::North => [0.0, 1.0],
            Side::East => [1.0, 0.0],
            Side::South => [0.0, -1.0],
            Side::West => [-1.0, 0.0],
        }
    }
}

/// A set of agents.
#[derive(Clone, Debug, PartialEq)]
pub enum Region {
    /// Every vertex.
    All,
    /// Vertices within `depth_m` of the boundary edges facing `side`.
    Side { side: Side, depth_m: f64 },
    /// Vertices within `distance_m` of the boundary (any side).
    Boundary { distance_m: f64 },
    /// Vertices whose plan position lies inside the polygon (x, y in m; either orientation).
    Polygon(Vec<[f64; 2]>),
    /// These vertices.
    Vertices(Vec<u32>),
}

/// Errors of the region selection.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RegionError {
    #[error(
        "vertex {vertex} is not in the mesh ({count} vertices): list vertices of the linked mesh"
    )]
    VertexOutOfRange { vertex: u32, count: usize },
    #[error("the polygon has {0} corners: give at least 3 [x, y] corners")]
    Polygon(usize),
    #[error("{name} = {value} must be finite and >= 0")]
    Distance { name: &'static str, value: f64 },
    #[error("the mesh has no boundary (a closed surface): a side or band cannot be found")]
    NoBoundary,
}

/// Boundary edges oriented so that their right-hand side is outside, in plan.
fn outward_boundary(mesh: &Mesh) -> Vec<[u32; 2]> {
    // Faces counter-clockwise seen from above have the inside on the left of their edges.
    let up: f64 = (0..mesh.face_count())
        .map(|f| mesh.face_normal(f)[2] * mesh.face_area(f))
        .sum();
    mesh.boundary_edges_directed()
        .into_iter()
        .map(|[a, b]| if up >= 0.0 { [a, b] } else { [b, a] })
        .collect()
}

fn plan(mesh: &Mesh, v: u32) -> [f64; 2] {
    let p = mesh.vertices[v as usize];
    [p[0], p[1]]
}

/// Plan distance from p to the segment a-b.
fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    seg_dist(p, a, b).0
}

/// Whether the outward boundary edge a -> b faces `side` (within 45 degrees).
fn faces_side(a: [f64; 2], b: [f64; 2], side: Side) -> bool {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len = (dx * dx + dy * dy).sqrt();
    if len == 0.0 {
        return false;
    }
    let normal = [dy / len, -dx / len];
    let o = side.outward();
    // cos 45 degrees; an edge exactly at 45 degrees goes to the side clockwise after it
    normal[0] * o[0] + normal[1] * o[1] > std::f64::consts::FRAC_1_SQRT_2 - 1e-12
}

fn check_distance(name: &'static str, value: f64) -> Result<(), RegionError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(RegionError::Distance { name, value })
    }
}

fn near_edges(mesh: &Mesh, edges: &[[u32; 2]], within_m: f64) -> Vec<u32> {
    (0..mesh.vertex_count() as u32)
        .filter(|&v| {
            let p = plan(mesh, v);
            edges
                .iter()
                .any(|&[a, b]| segment_distance(p, plan(mesh, a), plan(mesh, b)) <= within_m)
        })
        .collect()
}

/// Point in polygon by the even-odd rule, a point on an edge counting as inside.
fn inside(p: [f64; 2], poly: &[[f64; 2]]) -> bool {
    let on_edge =
        (0..poly.len()).any(|k| segment_distance(p, poly[k], poly[(k + 1) % poly.len()]) <= 1e-9);
    on_edge || point_in_polygon(p, poly)
}

/// The vertices of `mesh` in `region`, ascending.
pub fn select(mesh: &Mesh, region: &Region) -> Result<Vec<u32>, RegionError> {
    let n = mesh.vertex_count();
    match region {
        Region::All => Ok((0..n as u32).collect()),
        Region::Vertices(list) => {
            let mut out = list.clone();
            if let Some(&vertex) = out.iter().find(|&&v| v as usize >= n) {
                return Err(RegionError::VertexOutOfRange { vertex, count: n });
            }
            out.sort_unstable();
            out.dedup();
            Ok(out)
        }
        Region::Polygon(poly) => {
            if poly.len() < 3 {
                return Err(RegionError::Polygon(poly.len()));
            }
            Ok((0..n as u32)
                .filter(|&v| inside(plan(mesh, v), poly))
                .collect())
        }
        Region::Boundary { distance_m } => {
            check_distance("distance_m", *distance_m)?;
            let edges = outward_boundary(mesh);
            if edges.is_empty() {
                return Err(RegionError::NoBoundary);
            }
            Ok(near_edges(mesh, &edges, *distance_m))
        }
        Region::Side { side, depth_m } => {
            check_distance("depth_m", *depth_m)?;
            let edges = outward_boundary(mesh);
            if edges.is_empty() {
                return Err(RegionError::NoBoundary);
            }
            let facing: Vec<[u32; 2]> = edges
                .into_iter()
                .filter(|&[a, b]| faces_side(plan(mesh, a), plan(mesh, b), *side))
                .collect();
            Ok(near_edges(mesh, &facing, *depth_m))
        }
    }
}

/// The free-edge vertices facing `side` and their target heights for an arch of
/// `arch_height_m` above the supports' mean height: along each span of the boundary between two
/// consecutive support vertices, `z_t = z_s + h 4 s (1 - s)`, `s` the span's arc-length fraction
/// (a parabolic arch, zero at the supports). A span counts when most of its length faces the
/// side. Returns (vertices, target heights) with the support vertices left out.
pub fn free_edge_arches(
    mesh: &Mesh,
    fixed: &[bool],
    side: Side,
    arch_height_m: f64,
) -> Result<(Vec<u32>, Vec<f64>), RegionError> {
    if !arch_height_m.is_finite() {
        return Err(RegionError::Distance {
            name: "arch_height_m",
            value: arch_height_m,
        });
    }
    let edges = outward_boundary(mesh);
    if edges.is_empty() {
        return Err(RegionError::NoBoundary);
    }
    let supports: Vec<f64> = (0..mesh.vertex_count())
        .filter(|&v| fixed.get(v).copied().unwrap_or(false))
        .map(|v| mesh.vertices[v][2])
        .collect();
    let z_s = supports.iter().sum::<f64>() / supports.len().max(1) as f64;
    // next boundary vertex along the outward-oriented loops
    let mut next = std::collections::BTreeMap::new();
    for &[a, b] in &edges {
        next.insert(a, b);
    }
    let is_fixed = |v: u32| fixed.get(v as usize).copied().unwrap_or(false);
    let (mut vertices, mut targets) = (Vec::new(), Vec::new());
    let mut visited = std::collections::BTreeSet::new();
    for &start in next.keys() {
        if !is_fixed(start) {
            continue;
        }
        // walk each span that starts at a support
        let mut span = vec![start];
        let mut v = start;
        while let Some(&w) = next.get(&v) {
            span.push(w);
            if is_fixed(w) || w == start || span.len() > edges.len() + 1 {
                break;
            }
            v = w;
        }
        if span.len() < 3 || !visited.insert((span[0], span[1])) {
            continue;
        }
        let lengths: Vec<f64> = span
            .windows(2)
            .map(|e| {
                let (a, b) = (plan(mesh, e[0]), plan(mesh, e[1]));
                ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
            })
            .collect();
        let total: f64 = lengths.iter().sum();
        let facing: f64 = span
            .windows(2)
            .zip(&lengths)
            .filter(|(e, _)| faces_side(plan(mesh, e[0]), plan(mesh, e[1]), side))
            .map(|(_, l)| l)
            .sum();
        if total <= 0.0 || facing <= 0.5 * total {
            continue;
        }
        let mut along = 0.0;
        for (k, &v) in span.iter().enumerate().skip(1) {
            along += lengths[k - 1];
            if is_fixed(v) {
                continue;
            }
            let s = along / total;
            vertices.push(v);
            targets.push(z_s + arch_height_m * 4.0 * s * (1.0 - s));
        }
    }
    Ok((vertices, targets))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4 x 2 grid of 1 m quads: x 0..4 (east), y 0..2 (north).
    fn grid() -> Mesh {
        let mut v = Vec::new();
        for j in 0..3 {
            for i in 0..5 {
                v.push([i as f64, j as f64, 0.0]);
            }
        }
        let id = |i: u32, j: u32| j * 5 + i;
        let mut f = Vec::new();
        for j in 0..2 {
            for i in 0..4 {
                f.push(vec![id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        Mesh::new(v, &f).unwrap()
    }

    #[test]
    fn sides_are_the_rows_and_columns_facing_them() {
        let m = grid();
        let south = select(
            &m,
            &Region::Side {
                side: Side::South,
                depth_m: 0.0,
            },
        )
        .unwrap();
        assert_eq!(south, vec![0, 1, 2, 3, 4]);
        let north = select(
            &m,
            &Region::Side {
                side: Side::North,
                depth_m: 1.0,
            },
        )
        .unwrap();
        assert_eq!(north, (5..15).collect::<Vec<u32>>());
        let east = select(
            &m,
            &Region::Side {
                side: Side::East,
                depth_m: 0.5,
            },
        )
        .unwrap();
        assert_eq!(east, vec![4, 9, 14]);
        // the same faces wound clockwise give the same sides
        let flipped: Vec<Vec<u32>> = m
            .faces()
            .map(|f| f.iter().rev().copied().collect())
            .collect();
        let m2 = Mesh::new(m.vertices.clone(), &flipped).unwrap();
        let west = select(
            &m2,
            &Region::Side {
                side: Side::West,
                depth_m: 0.0,
            },
        )
        .unwrap();
        assert_eq!(west, vec![0, 5, 10]);
    }

    #[test]
    fn band_polygon_and_list() {
        let m = grid();
        // the only vertices farther than 0.5 m from the boundary are the middle row's inner ones
        let band = select(&m, &Region::Boundary { distance_m: 0.5 }).unwrap();
        assert_eq!(band.len(), 15 - 3);
        assert!(!band.contains(&6) && !band.contains(&7) && !band.contains(&8));
        let poly = select(
            &m,
            &Region::Polygon(vec![[-0.5, -0.5], [1.5, -0.5], [1.5, 1.5], [-0.5, 1.5]]),
        )
        .unwrap();
        assert_eq!(poly, vec![0, 1, 5, 6]);
        assert_eq!(
            select(&m, &Region::Vertices(vec![7, 3, 7])).unwrap(),
            vec![3, 7]
        );
        assert!(matches!(
            select(&m, &Region::Vertices(vec![15])),
            Err(RegionError::VertexOutOfRange { vertex: 15, .. })
        ));
        assert!(select(&m, &Region::Polygon(vec![[0.0, 0.0], [1.0, 0.0]])).is_err());
    }

    #[test]
    fn the_south_edge_between_corner_supports_gets_a_parabolic_arch() {
        let m = grid();
        let mut fixed = vec![false; 15];
        for v in [0, 4, 10, 14] {
            fixed[v] = true;
        }
        let (v, z) = free_edge_arches(&m, &fixed, Side::South, 2.0).unwrap();
        assert_eq!(v, vec![1, 2, 3]);
        // s = 1/4, 1/2, 3/4: 4 s (1 - s) = 0.75, 1, 0.75
        let expected = [1.5, 2.0, 1.5];
        for (a, b) in z.iter().zip(expected) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
        // the east edge's one free vertex, halfway between its supports
        let (v, _) = free_edge_arches(&m, &fixed, Side::East, 2.0).unwrap();
        assert_eq!(v, vec![9]);
    }
}
