//! Support sufficiency: each connected part of the mesh must restrain its six rigid-body motions.

use super::element::v3;
use super::model::FeError;
use nalgebra::{Matrix6, SymmetricEigen, Vector3, Vector6};

/// Support sufficiency: each connected part must restrain its 6 rigid-body motions.
pub(super) fn check_rigid_body_restraint(
    nodes: &[[f64; 3]],
    tris: &[[u32; 3]],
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
    for t in tris {
        let a = find(&mut parent, t[0] as usize);
        for &v in &t[1..] {
            let b = find(&mut parent, v as usize);
            if a != b {
                let (lo, hi) = if a < b { (a, b) } else { (b, a) };
                parent[hi] = lo;
            }
        }
        let _ = a;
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
                free_dirs.push(describe_mode(&eig.eigenvectors.column(k).into_owned(), c));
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

fn describe_mode(v: &Vector6<f64>, c: Vector3<f64>) -> String {
    let t = v.fixed_rows::<3>(0).into_owned();
    let r = v.fixed_rows::<3>(3).into_owned();
    let (tn, rn) = (t.norm(), r.norm());
    let fmt = |a: Vector3<f64>| {
        let a = a / a.norm();
        format!("({:.3}, {:.3}, {:.3})", a[0] + 0.0, a[1] + 0.0, a[2] + 0.0)
    };
    if rn < 1e-6 * tn.max(1e-300) || rn < 1e-9 {
        format!("translation along {}", fmt(t))
    } else if tn < 1e-6 {
        format!(
            "rotation about axis {} through ({:.3}, {:.3}, {:.3})",
            fmt(r),
            c[0],
            c[1],
            c[2]
        )
    } else {
        format!(
            "rigid motion (translation {} combined with rotation about {} near ({:.3}, {:.3}, {:.3}))",
            fmt(t),
            fmt(r),
            c[0],
            c[1],
            c[2]
        )
    }
}
