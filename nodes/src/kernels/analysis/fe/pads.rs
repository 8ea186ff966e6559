//! Supports with a physical size: the pad of nodes around each support node, held either node
//! by node or as one rigid footing.
//!
//! Why: a support at a single node is a singularity of shell theory (the displacement next to it
//! grows logarithmically as the mesh is refined, the stress without bound), so results on point
//! supports depend on the mesh. A footing of finite size holds a patch of the shell.

use super::model::RigidFooting;
use serde::{Deserialize, Serialize};

/// How the nodes of a support's pad are held.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PadHold {
    /// Every node of the pad is fixed in its support's directions (the shell cast into a
    /// footing that does not move).
    #[default]
    EachVertex,
    /// The pad's nodes move with the support node as one rigid body, held in the support's
    /// directions at the support node (a rigid footing on the support's bearing: on a pinned
    /// support it may rotate).
    RigidFooting,
}

/// Supports enlarged to pads.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PaddedSupports {
    /// The supports of the analysis: for `EachVertex` every pad node with its support's
    /// directions (sorted by node), for `RigidFooting` the input supports.
    pub supports: Vec<(u32, [bool; 6])>,
    /// For `RigidFooting`: one per support whose pad has nodes besides its own.
    pub rigid_footings: Vec<RigidFooting>,
    /// Per node: the support node whose pad it is in (itself for a support node), if any.
    pub pad_of: Vec<Option<u32>>,
}

/// Per node, the nearest of `centres` (its index there) and its distance, among the centres
/// within `radius_m` (Euclidean) that reach the node along triangle edges without leaving the
/// ball of that radius around the centre: the patch of surface around each centre, not a part
/// of the shell that merely passes near it. Ties: the lower centre index.
pub fn nearest_centre_within(
    nodes: &[[f64; 3]],
    triangles: &[[u32; 3]],
    centres: &[u32],
    radius_m: f64,
) -> Vec<Option<(usize, f64)>> {
    let n = nodes.len();
    let mut adjacency: Vec<Vec<u32>> = vec![Vec::new(); n];
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if (a as usize) < n && (b as usize) < n {
                adjacency[a as usize].push(b);
                adjacency[b as usize].push(a);
            }
        }
    }
    let mut best: Vec<Option<(usize, f64)>> = vec![None; n];
    let mut stamp = vec![usize::MAX; n];
    let mut stack = Vec::new();
    for (ci, &c) in centres.iter().enumerate() {
        let Some(x) = nodes.get(c as usize) else {
            continue;
        };
        stamp[c as usize] = ci;
        stack.push(c);
        while let Some(v) = stack.pop() {
            let p = nodes[v as usize];
            let d = ((p[0] - x[0]).powi(2) + (p[1] - x[1]).powi(2) + (p[2] - x[2]).powi(2)).sqrt();
            if d > radius_m && v != c {
                continue;
            }
            if best[v as usize].is_none_or(|(_, bd)| d < bd) {
                best[v as usize] = Some((ci, d));
            }
            for &w in &adjacency[v as usize] {
                if stamp[w as usize] != ci {
                    stamp[w as usize] = ci;
                    stack.push(w);
                }
            }
        }
    }
    best
}

/// The supports of a shell with a pad of radius `radius_m` around each support node: the nodes
/// of [`nearest_centre_within`] the support nodes, each in the pad of its nearest support.
pub fn support_pads(
    nodes: &[[f64; 3]],
    triangles: &[[u32; 3]],
    supports: &[(u32, [bool; 6])],
    radius_m: f64,
    hold: PadHold,
) -> PaddedSupports {
    let centres: Vec<u32> = supports.iter().map(|s| s.0).collect();
    let nearest = nearest_centre_within(nodes, triangles, &centres, radius_m);
    let pad_of: Vec<Option<u32>> = nearest
        .iter()
        .map(|b| b.map(|(ci, _)| centres[ci]))
        .collect();
    match hold {
        PadHold::EachVertex => PaddedSupports {
            supports: nearest
                .iter()
                .enumerate()
                .filter_map(|(v, b)| b.map(|(ci, _)| (v as u32, supports[ci].1)))
                .collect(),
            rigid_footings: Vec::new(),
            pad_of,
        },
        PadHold::RigidFooting => {
            let mut vertices: Vec<Vec<u32>> = vec![Vec::new(); centres.len()];
            for (v, b) in nearest.iter().enumerate() {
                if let Some((ci, _)) = b {
                    if centres[*ci] != v as u32 {
                        vertices[*ci].push(v as u32);
                    }
                }
            }
            PaddedSupports {
                supports: supports.to_vec(),
                rigid_footings: centres
                    .iter()
                    .zip(vertices)
                    .filter(|(_, v)| !v.is_empty())
                    .map(|(&reference, vertices)| RigidFooting {
                        reference,
                        vertices,
                    })
                    .collect(),
                pad_of,
            }
        }
    }
}

/// Per analysed node, whether it is in a support zone: held (`held`) or within `radius_m` of a
/// held vertex (along the mesh, as a pad is found).
pub fn support_zone(
    nodes: &[[f64; 3]],
    triangles: &[[u32; 3]],
    held: &[bool],
    radius_m: f64,
) -> Vec<bool> {
    let centres: Vec<u32> = (0..held.len() as u32)
        .filter(|&v| held[v as usize])
        .collect();
    nearest_centre_within(nodes, triangles, &centres, radius_m)
        .iter()
        .map(|z| z.is_some())
        .collect()
}

/// The largest of `face_max` over the faces none of whose analysed vertices is in a support
/// zone (`zone`), and its face; `None` if every face is in a zone.
pub fn max_outside_support_zones(
    triangles: &[[u32; 3]],
    face_of: &[u32],
    zone: &[bool],
    face_max: &[f64],
) -> Option<(f64, usize)> {
    let mut in_zone = vec![false; face_max.len()];
    for (t, &f) in triangles.iter().zip(face_of) {
        in_zone[f as usize] |= t.iter().any(|&v| zone[v as usize]);
    }
    face_max
        .iter()
        .enumerate()
        .filter(|&(f, _)| !in_zone[f])
        .map(|(f, &s)| (s, f))
        .reduce(|a, b| if b.0 > a.0 { b } else { a })
}

/// The largest of `vertex_max` over the vertices in an element (`sampled`) and outside the
/// support zones (`zone`), and its vertex; `None` if there is none.
pub fn max_outside_at_vertices(
    zone: &[bool],
    sampled: &[bool],
    vertex_max: &[f64],
) -> Option<(f64, usize)> {
    vertex_max
        .iter()
        .enumerate()
        .filter(|&(v, _)| sampled[v] && !zone[v])
        .map(|(v, &s)| (s, v))
        .reduce(|a, b| if b.0 > a.0 { b } else { a })
}

#[cfg(test)]
mod tests {
    use super::super::models::{doubly_curved_shell, grid};
    use super::super::{analyze_shell, FeError, Loads, Material, ShellModel, SolverOptions};
    use super::*;

    const PIN: [bool; 6] = [true, true, true, false, false, false];
    const CLAMP: [bool; 6] = [true; 6];

    fn unit_grid(n: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        grid(n, n, false, |i, j| [i as f64, j as f64, 0.0])
    }

    #[test]
    fn a_pad_is_the_vertices_within_its_radius_each_in_its_nearest_support() {
        let (nodes, tris) = unit_grid(6);
        let id = |i: usize, j: usize| (j * 7 + i) as u32;
        // Radius 1.5 around (3, 3): the vertex, its 4 edge neighbours and 4 diagonal ones
        // (sqrt 2 < 1.5); radius 0: the vertex alone.
        let near = nearest_centre_within(&nodes, &tris, &[id(3, 3)], 1.5);
        assert_eq!(near.iter().filter(|b| b.is_some()).count(), 9);
        assert_eq!(near[id(4, 4) as usize].map(|b| b.0), Some(0));
        assert!(near[id(5, 3) as usize].is_none());
        let alone = nearest_centre_within(&nodes, &tris, &[id(3, 3)], 0.0);
        assert_eq!(alone.iter().filter(|b| b.is_some()).count(), 1);
        // Radius 0 is the point supports as given, either way of holding.
        let supports = vec![(id(1, 1), PIN), (id(3, 3), CLAMP)];
        for hold in [PadHold::EachVertex, PadHold::RigidFooting] {
            let pads = support_pads(&nodes, &tris, &supports, 0.0, hold);
            assert_eq!(pads.supports, supports);
            assert!(pads.rigid_footings.is_empty());
        }
        // Two centres 2 apart, radius 1.5: (2, 3) is 1 from (1, 3) and 1 from (3, 3): the
        // lower index; (2, 4) is sqrt 2 from both, the same; (3, 4) only near the second.
        let near = nearest_centre_within(&nodes, &tris, &[id(1, 3), id(3, 3)], 1.5);
        assert_eq!(near[id(2, 3) as usize].map(|b| b.0), Some(0));
        assert_eq!(near[id(3, 4) as usize].map(|b| b.0), Some(1));
        assert_eq!(near[id(0, 3) as usize].map(|b| b.0), Some(0));
    }

    #[test]
    fn a_pad_does_not_reach_a_part_of_the_shell_that_merely_passes_near() {
        // Two parallel unit grids 0.3 apart, not joined: a pad of radius 1 on the lower one
        // takes none of the upper one's vertices, though 4 of them are within 1 of its centre.
        let (mut nodes, mut tris) = unit_grid(4);
        let offset = nodes.len() as u32;
        let upper: Vec<[f64; 3]> = nodes.iter().map(|p| [p[0], p[1], 0.3]).collect();
        tris.extend(
            tris.clone()
                .iter()
                .map(|t| t.map(|v| v + offset))
                .collect::<Vec<_>>(),
        );
        nodes.extend(upper);
        let near = nearest_centre_within(&nodes, &tris, &[12], 1.0);
        assert_eq!(near[..25].iter().filter(|b| b.is_some()).count(), 5);
        assert!(near[25..].iter().all(|b| b.is_none()));
    }

    /// A strip on a rigid footing over `0 <= x <= a`, pinned at its root's middle vertex and
    /// resting on a line of rollers at x = L, a point load P at midspan: a simply supported beam
    /// whose first `a` is rigid. By the unit-load method, the midspan deflection is
    /// `∫_a^L M² / (P E I) dx = P L³ / (48 E I) − P a³ / (12 E I)` (for a <= L/2).
    #[test]
    fn a_pinned_rigid_footing_is_a_rigid_end_zone_on_a_hinge() {
        let (l, b, t, e, p, a): (f64, f64, f64, f64, f64, f64) =
            (4.0, 0.2, 0.02, 2.1e11, 100.0, 1.0);
        let (n, m) = (40, 2);
        let (nodes, tris) = grid(n, m, false, |i, j| {
            [l * i as f64 / n as f64, b * j as f64 / m as f64, 0.0]
        });
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        let reference = id(0, 1);
        let mut supports = vec![(reference, PIN)];
        supports.extend((0..=m).map(|j| (id(n, j), [false, j == 1, true, false, false, false])));
        let footing = RigidFooting {
            reference,
            vertices: (0..=m)
                .flat_map(|j| (0..=n / 4).map(move |i| (i, j)))
                .map(|(i, j)| id(i, j))
                .filter(|&v| v != reference)
                .collect(),
        };
        let loads = Loads {
            point_loads: (0..=m)
                .map(|j| (id(n / 2, j), [0.0, 0.0, -p / (m + 1) as f64]))
                .collect(),
            ..Default::default()
        };
        let model = ShellModel {
            nodes: &nodes,
            triangles: &tris,
            quads: &[],
            supports: &supports,
            thickness_m: t,
            material: Material {
                youngs_modulus_pa: e,
                poisson_ratio: 0.0,
                density_kg_m3: 0.0,
            },
            loads: &loads,
            rigid_footings: std::slice::from_ref(&footing),
        };
        let r = analyze_shell(&model, &SolverOptions::default()).unwrap();
        let ei = e * b * t.powi(3) / 12.0;
        let expected = p * l.powi(3) / (48.0 * ei) - p * a.powi(3) / (12.0 * ei);
        let w = -r.displacements[id(n / 2, 1) as usize][2];
        assert!(
            (w / expected - 1.0).abs() < 0.01,
            "midspan {w} m, beam with a rigid end zone {expected} m"
        );
        // The footing carries half the load at its pin (statics), gathered from all its vertices.
        let pin = r.reactions.iter().find(|(v, _)| *v == reference).unwrap().1;
        assert!((pin[2] / (p / 2.0) - 1.0).abs() < 1e-9, "{pin:?}");
        // Its vertices move as one rigid body with the pin: no distance between two of them
        // changes, (u_a − u_b) · (x_a − x_b) = 0 to first order.
        let pad: Vec<u32> = footing
            .vertices
            .iter()
            .copied()
            .chain([reference])
            .collect();
        for &va in &pad {
            for &vb in &pad {
                let (ua, ub) = (r.displacements[va as usize], r.displacements[vb as usize]);
                let (xa, xb) = (nodes[va as usize], nodes[vb as usize]);
                let stretch: f64 = (0..3).map(|k| (ua[k] - ub[k]) * (xa[k] - xb[k])).sum();
                assert!(stretch.abs() < 1e-9 * w * l, "{va}-{vb}: {stretch}");
            }
        }
    }

    /// A footing clamped at its reference holds its vertices as clamping each of them does.
    #[test]
    fn a_clamped_rigid_footing_equals_clamping_each_pad_vertex() {
        let shell = doubly_curved_shell(16, 10.0, 2.0);
        let n = 16;
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        let corners: Vec<(u32, [bool; 6])> = [id(0, 0), id(n, 0), id(n, n), id(0, n)]
            .iter()
            .map(|&v| (v, CLAMP))
            .collect();
        let loads = Loads {
            self_weight: true,
            ..Default::default()
        };
        let solve = |hold| {
            let pads = support_pads(&shell.nodes, &shell.triangles, &corners, 1.5, hold);
            let model = ShellModel {
                nodes: &shell.nodes,
                triangles: &shell.triangles,
                quads: &[],
                supports: &pads.supports,
                thickness_m: 0.1,
                material: Material::c30_37(),
                loads: &loads,
                rigid_footings: &pads.rigid_footings,
            };
            (
                pads.clone(),
                analyze_shell(&model, &SolverOptions::default()).unwrap(),
            )
        };
        let (each_pads, each) = solve(PadHold::EachVertex);
        let (rigid_pads, rigid) = solve(PadHold::RigidFooting);
        // 1.5 m at a 0.625 m grid: the corner, 2 + 2 along the edges, and (1, 1), (2, 1), (1, 2).
        assert_eq!(each_pads.supports.len(), 4 * 8);
        assert_eq!(rigid_pads.rigid_footings.len(), 4);
        assert!(rigid_pads
            .rigid_footings
            .iter()
            .all(|f| f.vertices.len() == 7));
        let scale = each.max_displacement_m;
        for (a, b) in each.displacements.iter().zip(&rigid.displacements) {
            for k in 0..3 {
                assert!((a[k] - b[k]).abs() < 1e-9 * scale, "{a:?} vs {b:?}");
            }
        }
        for k in 0..6 {
            let tol = 1e-9 * each.reaction_sum[2].abs() * 10.0;
            assert!((each.reaction_sum[k] - rigid.reaction_sum[k]).abs() < tol);
            assert!((rigid.reaction_sum[k] + rigid.applied_load_sum[k]).abs() < tol);
        }
        assert_eq!(rigid.reactions.len(), 4);
    }

    #[test]
    fn a_shell_on_one_pinned_rigid_footing_is_a_mechanism() {
        // The footing turns about its pin with the shell: its links restrain no rigid motion.
        let (nodes, tris) = unit_grid(4);
        let footing = RigidFooting {
            reference: 0,
            vertices: vec![1, 5, 6],
        };
        let loads = Loads {
            self_weight: true,
            ..Default::default()
        };
        let model = ShellModel {
            nodes: &nodes,
            triangles: &tris,
            quads: &[],
            supports: &[(0, PIN)],
            thickness_m: 0.1,
            material: Material::c30_37(),
            loads: &loads,
            rigid_footings: std::slice::from_ref(&footing),
        };
        match analyze_shell(&model, &SolverOptions::default()) {
            Err(FeError::Mechanism { directions, .. }) => {
                assert_eq!(directions.matches("rotation").count(), 3, "{directions}")
            }
            other => panic!("expected a mechanism, got {other:?}"),
        }
        let supported = RigidFooting {
            reference: 0,
            vertices: vec![1, 5],
        };
        let bad = ShellModel {
            supports: &[(0, PIN), (5, PIN)],
            rigid_footings: std::slice::from_ref(&supported),
            ..model
        };
        assert!(matches!(
            analyze_shell(&bad, &SolverOptions::default()),
            Err(FeError::RigidFooting { vertex: 5, .. })
        ));
    }

    #[test]
    fn the_stress_outside_the_support_zones_leaves_out_the_faces_at_held_vertices() {
        // 3 x 3 unit quads, two triangles each (face = quad); vertex 0 (corner) held.
        let (nodes, tris) = grid(3, 3, false, |i, j| [i as f64, j as f64, 0.0]);
        let face_of: Vec<u32> = (0..tris.len() as u32).map(|t| t / 2).collect();
        let mut held = vec![false; nodes.len()];
        held[0] = true;
        // The largest stress is in the corner quad, the second in quad 1 (next to it), then quad 8.
        let mut face_max = vec![1.0; 9];
        face_max[0] = 100.0;
        face_max[1] = 50.0;
        face_max[8] = 10.0;
        let outside = |r| {
            let zone = support_zone(&nodes, &tris, &held, r);
            max_outside_support_zones(&tris, &face_of, &zone, &face_max)
        };
        assert_eq!(outside(0.0), Some((50.0, 1)));
        // Within 1.5 of the corner: vertices (1, 0), (0, 1), (1, 1), so quads 0, 1, 3 and 4.
        assert_eq!(outside(1.5), Some((10.0, 8)));
        assert_eq!(outside(10.0), None);
    }

    #[test]
    fn the_stress_outside_the_support_zones_at_vertices_leaves_out_the_zone_and_unused_vertices() {
        // 3 x 3 unit quads as triangles, vertex 0 (corner) held. The largest vertex stress is at
        // the held vertex, then 50 at (1, 0), 20 at (2, 0); vertex 10 is in no element (as a
        // vertex no element uses) and carries 1000.
        let (nodes, tris) = grid(3, 3, false, |i, j| [i as f64, j as f64, 0.0]);
        let mut held = vec![false; nodes.len()];
        held[0] = true;
        let mut vertex_max = vec![1.0; nodes.len()];
        vertex_max[0] = 100.0;
        vertex_max[1] = 50.0;
        vertex_max[2] = 20.0;
        vertex_max[10] = 1000.0;
        let mut sampled = vec![true; nodes.len()];
        sampled[10] = false;
        let outside = |r| {
            let zone = support_zone(&nodes, &tris, &held, r);
            max_outside_at_vertices(&zone, &sampled, &vertex_max)
        };
        assert_eq!(outside(0.0), Some((50.0, 1)));
        // Within 1.5 of the corner: (1, 0), (0, 1), (1, 1); (2, 0) is 2 away.
        assert_eq!(outside(1.5), Some((20.0, 2)));
        assert_eq!(outside(10.0), None);
    }
}
