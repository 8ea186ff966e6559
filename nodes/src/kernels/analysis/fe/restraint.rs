//! Support sufficiency: each connected part of the mesh must restrain its six rigid-body motions.

use super::element::v3;
use super::model::FeError;
use nalgebra::{Matrix6, SymmetricEigen, Vector3, Vector6};

/// Support sufficiency: each connected part must restrain its 6 rigid-body motions.
pub(super) fn check_rigid_body_restraint(
    nodes: &[[f64; 3]],
    tris: &[[u32; 3]],
    links: &[[u32; 2]],
    used: &[bool],
    fixed: &[bool],
) -> Result<(), FeError> {
    let n = nodes.len();
    // union-find over triangles
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    // Rigid links join their nodes as an edge does (they add no restraint: a rigid-body motion
    // of the part satisfies them).
    let linked = links.iter().map(|&[a, b]| [a, b, b]);
    for t in tris.iter().copied().chain(linked) {
        for &v in &t[1..] {
            // Both roots looked up afresh: the first vertex's root changes once it is joined.
            let a = find(&mut parent, t[0] as usize);
            let b = find(&mut parent, v as usize);
            if a != b {
                let (lo, hi) = if a < b { (a, b) } else { (b, a) };
                parent[hi] = lo;
            }
        }
    }
    let mut comps: Vec<Vec<usize>> = Vec::new();
    let mut comp_of = vec![usize::MAX; n];
    for i in 0..n {
        if !used[i] {
            continue;
        }
        let r = find(&mut parent, i);
        if comp_of[r] == usize::MAX {
            comp_of[r] = comps.len();
            comps.push(Vec::new());
        }
        comps[comp_of[r]].push(i);
    }
    for comp in &comps {
        let c = comp.iter().map(|&i| v3(nodes[i])).sum::<Vector3<f64>>() / comp.len() as f64;
        let size = comp
            .iter()
            .map(|&i| (v3(nodes[i]) - c).norm())
            .fold(0.0f64, f64::max);
        let size = if size > 0.0 { size } else { 1.0 };
        // Gram matrix of constraint rows in rigid-body parameters (t, ω·size).
        let mut gm = Matrix6::<f64>::zeros();
        for &i in comp {
            let d = (v3(nodes[i]) - c) / size;
            let rows = [
                [1.0, 0.0, 0.0, 0.0, d[2], -d[1]],
                [0.0, 1.0, 0.0, -d[2], 0.0, d[0]],
                [0.0, 0.0, 1.0, d[1], -d[0], 0.0],
                [0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
                [0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
                [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            ];
            for k in 0..6 {
                if fixed[i * 6 + k] {
                    let r = Vector6::from(rows[k]);
                    gm += r * r.transpose();
                }
            }
        }
        let eig = SymmetricEigen::new(gm);
        let tol = 1e-9 * eig.eigenvalues.amax().max(1.0);
        let mut free_dirs = Vec::new();
        for (k, &lam) in eig.eigenvalues.iter().enumerate() {
            if lam <= tol {
                free_dirs.push(describe_mode(
                    &eig.eigenvectors.column(k).into_owned(),
                    c,
                    size,
                ));
            }
        }
        if !free_dirs.is_empty() {
            return Err(FeError::Mechanism {
                directions: free_dirs.join(" and "),
                vertex_count: comp.len(),
                vertices: comp.iter().take(20).map(|&i| i as u32).collect(),
            });
        }
    }
    Ok(())
}

/// Names a rigid-body motion `u(x) = t + ω × (x − c)`, given as `[t, ω · size]`: a translation,
/// or a rotation about the axis through `c + ω × t / |ω|²` (where the motion is along ω).
fn describe_mode(v: &Vector6<f64>, c: Vector3<f64>, size: f64) -> String {
    let t: Vector3<f64> = v.fixed_rows::<3>(0).into_owned();
    let w: Vector3<f64> = v.fixed_rows::<3>(3).into_owned() / size;
    // Printed to 3 decimals, without "-0.000" for roundoff.
    let r = |x: f64| if x.abs() < 5e-4 { 0.0 } else { x };
    let fmt = |a: Vector3<f64>| {
        let a = a / a.norm();
        format!("({:.3}, {:.3}, {:.3})", r(a[0]), r(a[1]), r(a[2]))
    };
    let (tn, rn) = (t.norm(), w.norm() * size);
    if rn < 1e-6 * tn.max(1e-300) || rn < 1e-9 {
        return format!("translation along {}", fmt(t));
    }
    let p = c + w.cross(&t) / w.norm_squared();
    let along = t.dot(&w) / w.norm();
    let at = format!("({:.3}, {:.3}, {:.3})", r(p[0]), r(p[1]), r(p[2]));
    if along.abs() < 1e-6 * (tn + rn) {
        format!("rotation about axis {} through {at}", fmt(w))
    } else {
        format!("screw motion about axis {} through {at}", fmt(w))
    }
}

#[cfg(test)]
mod tests {
    use super::super::models::{doubly_curved_shell, grid, square_plate};
    use super::super::{analyze_shell, FeError, Loads, Material, ShellModel, SolverOptions};

    const PIN: [bool; 6] = [true, true, true, false, false, false];
    type Supports = Vec<(u32, [bool; 6])>;

    fn analyse(
        nodes: &[[f64; 3]],
        triangles: &[[u32; 3]],
        supports: &[(u32, [bool; 6])],
    ) -> Result<f64, FeError> {
        let loads = Loads {
            self_weight: true,
            ..Default::default()
        };
        let model = ShellModel {
            nodes,
            triangles,
            quads: &[],
            supports,
            thickness_m: 0.1,
            material: Material::c30_37(),
            loads: &loads,
            rigid_footings: &[],
            bearings: &[],
        };
        analyze_shell(&model, &SolverOptions::default()).map(|r| r.max_displacement_m)
    }

    /// Doubly curved 10 m cap, `n x n` quads each split along one diagonal, so the corners
    /// (n, 0) and (0, n) each sit in a single triangle; pinned on the boundary vertices within
    /// `footing_m` of a corner (the way footings hold a shell).
    fn corner_footings(n: usize, footing_m: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>, Supports) {
        let shell = doubly_curved_shell(n, 10.0, 2.0);
        let (_, tris) = grid(n, n, false, |i, j| shell.nodes[j * (n + 1) + i]);
        let corners = [[-5.0, -5.0], [5.0, -5.0], [5.0, 5.0], [-5.0, 5.0]];
        let supports = shell
            .supports
            .iter()
            .filter(|(v, _)| {
                let p = shell.nodes[*v as usize];
                corners
                    .iter()
                    .any(|c| (p[0] - c[0]).hypot(p[1] - c[1]) <= footing_m + 1e-9)
            })
            .map(|&(v, _)| (v, PIN))
            .collect();
        (shell.nodes, tris, supports)
    }

    #[test]
    fn corner_vertex_in_one_fully_pinned_triangle_is_not_a_mechanism() {
        // Corner (n, 0) is the only free-standing vertex of triangle [(n-1,0), (n,0), (n,1)],
        // all three pinned: its rotations are held by that triangle's bending stiffness.
        let n = 8;
        let (nodes, tris, supports) = corner_footings(n, 10.0 / n as f64);
        let corner = n as u32;
        assert_eq!(tris.iter().filter(|t| t.contains(&corner)).count(), 1);
        let d = analyse(&nodes, &tris, &supports).unwrap();
        assert!(d.is_finite() && d > 0.0);
    }

    #[test]
    fn corner_segment_supports_are_not_a_mechanism() {
        for n in [8, 16, 20] {
            let (nodes, tris, supports) = corner_footings(n, 1.0);
            let d = analyse(&nodes, &tris, &supports).unwrap_or_else(|e| panic!("n = {n}: {e}"));
            assert!(d.is_finite() && d > 0.0);
        }
    }

    #[test]
    fn pins_on_one_straight_edge_are_a_hinge() {
        // Rigid rotation about the pinned edge y = 0 (the x axis) is free: a true mechanism.
        let (mesh, _) = square_plate(4, 1.0, false);
        let supports: Vec<(u32, [bool; 6])> = (0..=4).map(|i| (i as u32, PIN)).collect();
        match analyse(&mesh.nodes, &mesh.triangles, &supports) {
            Err(FeError::Mechanism {
                directions,
                vertex_count,
                ..
            }) => {
                assert_eq!(vertex_count, 25);
                assert_eq!(directions.matches(" and ").count(), 0, "{directions}");
                // the hinge is the pinned edge y = z = 0
                assert!(
                    directions.starts_with("rotation about axis (1.000, 0.000, 0.000) through (")
                        || directions
                            .starts_with("rotation about axis (-1.000, 0.000, 0.000) through ("),
                    "{directions}"
                );
                assert!(directions.ends_with(", 0.000, 0.000)"), "{directions}");
            }
            other => panic!("expected a mechanism, got {other:?}"),
        }
    }

    #[test]
    fn vertex_in_one_triangle_listed_first_by_a_higher_index_is_in_the_part() {
        // Vertex 2 is only in the first triangle, listed after 3 and before 0: the part
        // {0, 1, 2, 3} is one, pinned at three corners, so it is no mechanism.
        let nodes = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.1],
            [0.0, 1.0, 0.1],
            [1.0, 1.0, 0.0],
        ];
        let tris = [[3, 2, 0], [0, 1, 3]];
        let supports: Vec<(u32, [bool; 6])> = [0, 1, 3].iter().map(|&v| (v, PIN)).collect();
        let d = analyse(&nodes, &tris, &supports).unwrap();
        assert!(d.is_finite() && d > 0.0);
    }
}
