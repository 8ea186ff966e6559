//! The degenerate-shape guard: strong shape-dependent behaviours can drag agents onto their
//! attractors, collapsing faces or pulling the net off its footprint, while the residual still
//! converges. The solved shape is compared with the initial mesh and such a result fails,
//! naming the behaviours that act.

use super::{BehaviourKind, Prepared, RelaxError, ShapeGuard};
use crate::kernels::site::footprint::seg_dist;

/// |Vector area| (m^2) of a polygon face (at least 3 vertices): exact for planar polygons.
pub(crate) fn face_area(x: &[[f64; 3]], face: &[u32]) -> f64 {
    let o = x[face[0] as usize];
    let mut s = [0.0; 3];
    for w in 1..face.len() - 1 {
        let p = x[face[w] as usize];
        let q = x[face[w + 1] as usize];
        let u = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
        let v = [q[0] - o[0], q[1] - o[1], q[2] - o[2]];
        s[0] += u[1] * v[2] - u[2] * v[1];
        s[1] += u[2] * v[0] - u[0] * v[2];
        s[2] += u[0] * v[1] - u[1] * v[0];
    }
    0.5 * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt()
}

/// How far (m) the plan point `p` lies outside the plan region bounded by `boundary`
/// (segments of the mesh's boundary loops, holes included): 0 inside, else the distance to
/// the nearest boundary segment. Even-odd crossing rule.
fn outside_distance(p: [f64; 2], boundary: &[([f64; 2], [f64; 2])]) -> f64 {
    let mut inside = false;
    for &(a, b) in boundary {
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if x > p[0] {
                inside = !inside;
            }
        }
    }
    if inside {
        return 0.0;
    }
    boundary
        .iter()
        .map(|&(a, b)| seg_dist(p, a, b).0)
        .fold(f64::INFINITY, f64::min)
}

/// Check the solved (hanging-frame) shape `x` against the guard's limits.
pub(crate) fn check_shape(
    prep: &Prepared,
    x: &[[f64; 3]],
    guard: &ShapeGuard,
) -> Result<(), RelaxError> {
    let x0 = prep.net.positions;
    let n = x0.len();
    let mut findings = Vec::new();
    if guard.min_face_area_fraction > 0.0 {
        let (mut count, mut smallest) = (0usize, f64::INFINITY);
        for face in guard.faces {
            if face.len() < 3 || face.iter().any(|&v| v as usize >= n) {
                continue;
            }
            let a0 = face_area(x0, face);
            if a0 <= 0.0 {
                continue;
            }
            let ratio = face_area(x, face) / a0;
            smallest = smallest.min(ratio);
            if ratio < guard.min_face_area_fraction {
                count += 1;
            }
        }
        if count > 0 {
            findings.push(format!(
                "{count} faces shrank below {} of their initial area (the smallest to {smallest:.2e})",
                guard.min_face_area_fraction
            ));
        }
    }
    if guard.max_outside_footprint_m.is_finite() {
        let limit = guard.max_outside_footprint_m;
        // Only a vertex that moved more than the limit in plan can be that far outside.
        let moved: Vec<usize> = (0..n)
            .filter(|&i| {
                ((x[i][0] - x0[i][0]).powi(2) + (x[i][1] - x0[i][1]).powi(2)).sqrt() > limit
            })
            .collect();
        if !moved.is_empty() {
            let mut edges: Vec<(u32, u32)> = guard
                .faces
                .iter()
                .filter(|f| f.len() >= 3 && f.iter().all(|&v| (v as usize) < n))
                .flat_map(|f| {
                    (0..f.len()).map(move |k| {
                        let (a, b) = (f[k], f[(k + 1) % f.len()]);
                        (a.min(b), a.max(b))
                    })
                })
                .collect();
            edges.sort_unstable();
            let mut boundary = Vec::new();
            let mut k = 0;
            while k < edges.len() {
                let mut m = k + 1;
                while m < edges.len() && edges[m] == edges[k] {
                    m += 1;
                }
                if m - k == 1 {
                    let (a, b) = edges[k];
                    let (pa, pb) = (x0[a as usize], x0[b as usize]);
                    boundary.push(([pa[0], pa[1]], [pb[0], pb[1]]));
                }
                k = m;
            }
            if !boundary.is_empty() {
                let (mut count, mut worst) = (0usize, 0.0f64);
                for &i in &moved {
                    let d = outside_distance([x[i][0], x[i][1]], &boundary);
                    if d > limit {
                        count += 1;
                        worst = worst.max(d);
                    }
                }
                if count > 0 {
                    findings.push(format!(
                        "{count} vertices ended up outside the footprint (the initial mesh's plan outline) by more than {limit} m, up to {worst:.3} m"
                    ));
                }
            }
        }
    }
    if findings.is_empty() {
        return Ok(());
    }
    let acting: Vec<String> = prep
        .behaviours()
        .filter(|b| {
            b.kind() == BehaviourKind::Steering
                || (b.kind() == BehaviourKind::Load && b.is_position_dependent())
        })
        .map(|b| b.describe())
        .collect();
    Err(RelaxError::DegenerateShape {
        what: findings.join("; "),
        behaviours: if acting.is_empty() {
            "no steering or shape-dependent behaviour (springs and loads only: check the rest lengths and loads)".into()
        } else {
            acting.join(", ")
        },
    })
}
