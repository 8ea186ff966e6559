use super::*;

/// Square net of m x m intervals (spacing 1 m), boundary fixed at z = 0.
pub(crate) use super::square_net as grid;

/// Analytic series for the discrete membrane (eigen-expansion of the 5-point Laplacian),
/// z_ij = (P/q)(4/m^2) sum_{odd k,l} sin(k pi i/m) sin(l pi j/m) cot(k pi/2m) cot(l pi/2m)
///        / (4 - 2cos(k pi/m) - 2cos(l pi/m)), sag positive (downward load P).
fn series_sag(m: usize, p_over_q: f64) -> Vec<f64> {
    use std::f64::consts::PI;
    let mf = m as f64;
    let ks: Vec<usize> = (1..m).step_by(2).collect();
    let s: Vec<Vec<f64>> = ks
        .iter()
        .map(|&k| {
            (0..=m)
                .map(|i| (k as f64 * PI * i as f64 / mf).sin())
                .collect()
        })
        .collect();
    let cot: Vec<f64> = ks
        .iter()
        .map(|&k| 1.0 / (k as f64 * PI / (2.0 * mf)).tan())
        .collect();
    let c: Vec<f64> = ks.iter().map(|&k| (k as f64 * PI / mf).cos()).collect();
    let mut out = vec![0.0; (m + 1) * (m + 1)];
    // coefficient matrix a_kl
    let a: Vec<Vec<f64>> = (0..ks.len())
        .map(|a| {
            (0..ks.len())
                .map(|b| cot[a] * cot[b] / (4.0 - 2.0 * c[a] - 2.0 * c[b]))
                .collect()
        })
        .collect();
    for i in 0..=m {
        for j in 0..=m {
            let mut z = 0.0;
            for ka in 0..ks.len() {
                let mut inner = 0.0;
                for lb in 0..ks.len() {
                    inner += s[lb][j] * a[ka][lb];
                }
                z += s[ka][i] * inner;
            }
            out[i * (m + 1) + j] = p_over_q * 4.0 / (mf * mf) * z;
        }
    }
    out
}

fn net_solve(m: usize, q: f64, p: f64, dr: bool, tol: f64) -> RelaxResult {
    let (pos, edges, fixed) = grid(m);
    let springs = Springs::force_densities(&edges, &[q]).unwrap();
    let load = NodalLoad::uniform(pos.len(), [0.0, 0.0, -p]);
    let bs: Vec<&dyn Behaviour> = vec![&springs, &load];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let opts = RelaxOptions {
        tolerance: tol,
        ..Default::default()
    };
    if dr {
        dynamic_relaxation(&net, &opts).unwrap()
    } else {
        force_density(&net, &opts).unwrap()
    }
}

#[test]
fn fd_net_matches_series_m20_and_centre_values() {
    // Reference centre sag 29.410684 P/q (m = 20), from the brief's series (independent).
    let (p, q) = (2.0, 0.5);
    let r = net_solve(20, q, p, false, 1e-9);
    assert!(r.converged);
    let centre = 10 * 21 + 10;
    let sag = -r.positions[centre][2];
    assert!(
        (sag / (p / q) - 29.410684).abs() < 1e-6,
        "{}",
        sag / (p / q)
    );
    let s = series_sag(20, p / q);
    for (k, x) in r.positions.iter().enumerate() {
        assert!(
            (-x[2] - s[k]).abs() < 1e-9 * (p / q) * 30.0,
            "vertex {k}: {} vs {}",
            -x[2],
            s[k]
        );
    }
    // interior equations q(4 z - sum of neighbours) = -P (P downward)
    let n = 21;
    for i in 1..20 {
        for j in 1..20 {
            let z = |a: usize, b: usize| r.positions[a * n + b][2];
            let lhs = q * (4.0 * z(i, j) - z(i - 1, j) - z(i + 1, j) - z(i, j - 1) - z(i, j + 1));
            assert!((lhs + p).abs() < 1e-9, "{lhs}");
        }
    }
}

#[test]
fn fd_net_m100_centre_and_series() {
    // Reference centre sag 736.655490 P/q for m = 100 (brief's series).
    let r = net_solve(100, 1.0, 1.0, false, 1e-9);
    let c = 50 * 101 + 50;
    assert!(
        (-r.positions[c][2] - 736.655490).abs() < 1e-5,
        "{}",
        r.positions[c][2]
    );
    let s = series_sag(100, 1.0);
    for (k, x) in r.positions.iter().enumerate() {
        assert!((-x[2] - s[k]).abs() < 1e-8 * 736.0, "vertex {k}");
    }
    // planar position unchanged (x, y equilibrium with uniform q on a regular grid)
    assert!((r.positions[c][0] - 50.0).abs() < 1e-9 && (r.positions[c][1] - 50.0).abs() < 1e-9);
    assert!((r.rise_m - 736.655490).abs() < 1e-5);
}

fn cable(nseg: usize, q: f64, p: f64) -> (Vec<[f64; 3]>, Vec<[u32; 2]>, Vec<bool>) {
    let pos: Vec<[f64; 3]> = (0..=nseg).map(|i| [i as f64 * 2.0, 0.0, 0.0]).collect();
    let edges: Vec<[u32; 2]> = (0..nseg as u32).map(|i| [i, i + 1]).collect();
    let fixed: Vec<bool> = (0..=nseg).map(|i| i == 0 || i == nseg).collect();
    let _ = (q, p);
    (pos, edges, fixed)
}

#[test]
fn cable_sag_pn2_over_8q() {
    // Analytic: midspan sag P N^2 / (8 q), N even.
    for (nseg, q, p) in [(10usize, 3.0, 1.5), (40, 0.2, 7.0)] {
        let (pos, edges, fixed) = cable(nseg, q, p);
        let s = Springs::force_densities(&edges, &[q]).unwrap();
        let loads = PointLoads {
            loads: (1..nseg as u32).map(|i| (i, [0.0, 0.0, -p])).collect(),
        };
        let bs: Vec<&dyn Behaviour> = vec![&s, &loads];
        let net = Network {
            positions: &pos,
            edges: &edges,
            fixed: &fixed,
            behaviours: &bs,
        };
        let expect = p * (nseg * nseg) as f64 / (8.0 * q);
        let fd = force_density(&net, &RelaxOptions::default()).unwrap();
        assert!((-fd.positions[nseg / 2][2] - expect).abs() < 1e-10 * expect);
        let dr = dynamic_relaxation(
            &net,
            &RelaxOptions {
                tolerance: 1e-10,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(dr.converged);
        assert!(
            (-dr.positions[nseg / 2][2] - expect).abs() < 1e-6 * expect,
            "{}",
            dr.positions[nseg / 2][2]
        );
    }
}

/// Chain of N links of 12/N on a span of 10, lumped weight 12/N on each interior node (the
/// end halves go straight into the supports). References from the brief: N = 10:
/// H = 4.681667795, sag 2.938642493; N = 20: H = 4.691972043, sag 2.927214753 (checked
/// independently by solving the discrete-chain equations for H by bisection).
fn chain(nlinks: usize, dr: bool) -> (f64, f64, bool) {
    let l0 = 12.0 / nlinks as f64;
    // start: a V-shaped guess between the supports with the right link lengths is not needed;
    // start from a shallow parabola
    let pos: Vec<[f64; 3]> = (0..=nlinks)
        .map(|i| {
            let x = 10.0 * i as f64 / nlinks as f64;
            [x, 0.0, -0.1 * x * (10.0 - x)]
        })
        .collect();
    let edges: Vec<[u32; 2]> = (0..nlinks as u32).map(|i| [i, i + 1]).collect();
    let fixed: Vec<bool> = (0..=nlinks).map(|i| i == 0 || i == nlinks).collect();
    let k = 1e7;
    let s = Springs::with_rest_lengths(&edges, &[k], &vec![l0; nlinks]).unwrap();
    let loads = PointLoads {
        loads: (1..nlinks as u32).map(|i| (i, [0.0, 0.0, -l0])).collect(),
    };
    let bs: Vec<&dyn Behaviour> = vec![&s, &loads];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    // tolerance 1e-7: k x ulp(L) ~ 1e7 x 2e-16 makes 1e-9 of the load unreachable in f64
    let opts = RelaxOptions {
        tolerance: 1e-7,
        max_iterations: 2_000_000,
        ..Default::default()
    };
    let r = if dr {
        dynamic_relaxation(&net, &opts)
    } else {
        force_density(&net, &opts)
    }
    .unwrap();
    // H = horizontal component of the first link force
    let p0 = r.positions[0];
    let p1 = r.positions[1];
    let l = ((p1[0] - p0[0]).powi(2) + (p1[2] - p0[2]).powi(2)).sqrt();
    let h = r.edge_forces_kn[0] * (p1[0] - p0[0]) / l;
    (h, -r.positions[nlinks / 2][2], r.converged)
}

#[test]
fn chain_converges_to_discrete_catenary() {
    for dr in [false, true] {
        for (nl, h_ref, sag_ref) in [
            (10, 4.681667795, 2.938642493),
            (20, 4.691972043, 2.927214753),
        ] {
            let (h, sag, conv) = chain(nl, dr);
            assert!(conv, "dr={dr} n={nl}");
            // springs of k = 1e7 stretch by ~T/k ~ 1e-6 relative
            assert!((h - h_ref).abs() < 2e-4 * h_ref, "dr={dr} n={nl} H={h}");
            assert!(
                (sag - sag_ref).abs() < 2e-4 * sag_ref,
                "dr={dr} n={nl} sag={sag}"
            );
        }
    }
    // continuous catenary (a = 4.695415231, sag 2.923437976) is the N -> inf limit:
    let (h20, s20, _) = chain(20, false);
    let (h10, s10, _) = chain(10, false);
    assert!((h20 - 4.695415231).abs() < (h10 - 4.695415231).abs());
    assert!((s20 - 2.923437976).abs() < (s10 - 2.923437976).abs());
}

#[test]
fn dr_equals_fd_zero_rest_length() {
    // Theory: zero-rest springs k == force densities q = k; both solve the same equations.
    let fd = net_solve(20, 1.0, 1.0, false, 1e-9);
    let dr = net_solve(20, 1.0, 1.0, true, 1e-8);
    assert!(dr.converged);
    let zmax = 29.410684;
    for (a, b) in fd.positions.iter().zip(&dr.positions) {
        for c in 0..3 {
            assert!((a[c] - b[c]).abs() < 1e-5 * zmax, "{a:?} {b:?}");
        }
    }
    for (a, b) in fd.edge_forces_kn.iter().zip(&dr.edge_forces_kn) {
        assert!((a - b).abs() < 1e-4 * (1.0 + a.abs()));
    }
}

fn sun_net(weight: f64, resp: SunResponse, dr: bool) -> (Vec<[f64; 3]>, [f64; 3]) {
    let (pos, edges, fixed) = grid(10);
    let springs = Springs::force_densities(&edges, &[1.0]).unwrap();
    let load = NodalLoad::uniform(pos.len(), [0.0, 0.0, -0.1]);
    // attractor near vertex (3,3), slightly below the flat plane
    let att = [3.0, 3.0, -1.0];
    let sun = SunAttraction {
        attractors: vec![att],
        response: resp,
        strength_kn: 0.5,
        threshold_m: 3.0,
        weight,
        agents: None,
    };
    let bs: Vec<&dyn Behaviour> = vec![&springs, &load, &sun];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let opts = RelaxOptions {
        tolerance: 1e-9,
        ..Default::default()
    };
    let r = if dr {
        dynamic_relaxation(&net, &opts)
    } else {
        force_density(&net, &opts)
    }
    .unwrap();
    assert!(r.converged);
    (r.positions, att)
}

fn pure_net(dr: bool) -> Vec<[f64; 3]> {
    let (pos, edges, fixed) = grid(10);
    let springs = Springs::force_densities(&edges, &[1.0]).unwrap();
    let load = NodalLoad::uniform(pos.len(), [0.0, 0.0, -0.1]);
    let bs: Vec<&dyn Behaviour> = vec![&springs, &load];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let opts = RelaxOptions {
        tolerance: 1e-9,
        ..Default::default()
    };
    if dr {
        dynamic_relaxation(&net, &opts)
    } else {
        force_density(&net, &opts)
    }
    .unwrap()
    .positions
}

#[test]
fn sun_weight_zero_is_bitwise_pure_and_signs_act() {
    for dr in [false, true] {
        let pure = pure_net(dr);
        let (w0, _) = sun_net(0.0, SunResponse::Photophilic, dr);
        assert_eq!(
            pure, w0,
            "weight 0 must reproduce the pure form bit for bit (dr={dr})"
        );
        let (phil, att) = sun_net(1.0, SunResponse::Photophilic, dr);
        let (phob, _) = sun_net(1.0, SunResponse::Photophobic, dr);
        let d = |p: [f64; 3]| {
            ((p[0] - att[0]).powi(2) + (p[1] - att[1]).powi(2) + (p[2] - att[2]).powi(2)).sqrt()
        };
        let v = 3 * 11 + 3; // vertex under the attractor
        assert!(d(phil[v]) < d(pure[v]) - 1e-3, "photophilic moves toward");
        assert!(d(phob[v]) > d(pure[v]) + 1e-3, "photophobic moves away");
        // far vertex (beyond threshold from attractor, but coupled): only small effect
        let far = 8 * 11 + 8;
        assert!((phil[far][2] - pure[far][2]).abs() < (phil[v][2] - pure[v][2]).abs());
    }
}

#[test]
fn sun_force_formula() {
    // F = S/N * 4x(1 - x) * w toward A, x = d/t (hand computation).
    let sun = SunAttraction {
        attractors: vec![[0.0, 0.0, 2.0], [0.0, 0.0, -10.0]],
        response: SunResponse::Photophilic,
        strength_kn: 4.0,
        threshold_m: 4.0,
        weight: 0.5,
        agents: None,
    };
    let x = vec![[0.0, 0.0, 0.0]];
    let mut f = vec![[0.0; 3]];
    sun.accumulate(&x, &mut f, None);
    // only the first attractor within 4 m: x = 1/2, 4/2 * (4 * 1/2 * 1/2) * 0.5 = 1.0 kN upward
    assert!((f[0][2] - 1.0).abs() < 1e-15 && f[0][0] == 0.0);
    // at a quarter of the threshold: 4/2 * (4 * 1/4 * 3/4) * 0.5 = 0.75 kN
    let mut f = vec![[0.0; 3]];
    sun.accumulate(&[[0.0, 0.0, 1.0]], &mut f, None);
    assert!((f[0][2] - 0.75).abs() < 1e-15);
}

#[test]
fn mechanism_detected_before_solving() {
    let (mut pos, mut edges, fixed) = grid(4);
    let base = pos.len() as u32;
    pos.push([10.0, 10.0, 0.0]);
    pos.push([11.0, 10.0, 0.0]);
    edges.push([base, base + 1]);
    let mut fixed = fixed;
    fixed.extend([false, false]);
    let s = Springs::force_densities(&edges, &[1.0]).unwrap();
    let bs: Vec<&dyn Behaviour> = vec![&s];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    for r in [
        force_density(&net, &RelaxOptions::default()),
        dynamic_relaxation(&net, &RelaxOptions::default()),
    ] {
        match r {
            Err(RelaxError::Mechanism { count, first }) => {
                assert_eq!(count, 2);
                assert_eq!(first, vec![base as usize, base as usize + 1]);
            }
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn loads_scale_linearly_over_extremes() {
    // Linearity of FD: sag = 29.410684 P/q for any P (analytic series value).
    for p in [1e-9, 1e9] {
        let r = net_solve(20, 1.0, p, false, 1e-6);
        assert!((-r.positions[220][2] / p - 29.410684).abs() < 1e-6);
        let d = net_solve(20, 1.0, p, true, 1e-6);
        assert!(d.converged);
        assert!((-d.positions[220][2] / p - 29.410684).abs() < 1e-3 * 29.4);
    }
}

#[test]
#[allow(clippy::needless_range_loop)]
fn stiffness_ratio_extremes_finite() {
    let (pos, edges, fixed) = grid(20);
    let q: Vec<f64> = (0..edges.len())
        .map(|e| if e % 2 == 0 { 1e9 } else { 1e-6 })
        .collect();
    let s = Springs::force_densities(&edges, &q).unwrap();
    let load = NodalLoad::uniform(pos.len(), [0.0, 0.0, -1.0]);
    let bs: Vec<&dyn Behaviour> = vec![&s, &load];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let fd = force_density(&net, &RelaxOptions::default()).unwrap();
    // The flag means what it says: a 1e15 contrast leaves a round-off residual of about 2e-6 kN
    // (the soft edges' forces are below what one ulp of a stiff edge's end resolves), more than
    // the 1e-6 tolerance, so the solve is reported unconverged, with the reason in the notes.
    assert!(fd.positions.iter().all(|p| p.iter().all(|c| c.is_finite())));
    assert_eq!(fd.converged, fd.residual_kn <= 1e-6 * fd.load_scale_kn);
    if !fd.converged {
        assert!(fd.notes.iter().any(|n| n.contains("double precision")));
    }
    // Independent equilibrium check at every free vertex: sum_e q_e (x_j - x_i) + p_i = 0,
    // to 1e-4 of the unit load: with a 1e15 stiffness contrast the condition number is ~1e15,
    // so in-plane round-off at soft vertices reaches ~1e-6 kN (backward-stable solve).
    let mut f = vec![[0.0f64; 3]; pos.len()];
    let mut mag = vec![0.0f64; pos.len()];
    for (e, &[a, b]) in edges.iter().enumerate() {
        let (a, b) = (a as usize, b as usize);
        for c in 0..3 {
            let t = q[e] * (fd.positions[b][c] - fd.positions[a][c]);
            f[a][c] += t;
            f[b][c] -= t;
            mag[a] = mag[a].max(t.abs());
            mag[b] = mag[b].max(t.abs());
        }
    }
    for i in 0..pos.len() {
        if !fixed[i] {
            f[i][2] -= 1.0;
            for c in 0..3 {
                assert!(
                    f[i][c].abs() <= 1e-4,
                    "vertex {i}: {:?} (edge forces up to {})",
                    f[i],
                    mag[i]
                );
            }
        }
    }
    let opts = RelaxOptions {
        max_iterations: 20_000,
        ..Default::default()
    };
    let dr = dynamic_relaxation(&net, &opts).unwrap();
    assert!(
        dr.residual_kn.is_finite() && dr.positions.iter().all(|p| p.iter().all(|c| c.is_finite()))
    );
    if !dr.converged {
        assert_eq!(dr.iterations, 20_000);
        assert!(matches!(
            dr.into_converged(),
            Err(RelaxError::NotConverged {
                iterations: 20_000,
                ..
            })
        ));
    }
}

#[test]
fn single_face_and_all_fixed() {
    // one triangle, two supports, gravity on the tributary area 1/3 of 0.5 m^2
    let pos = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let edges = vec![[0, 1], [1, 2], [2, 0]];
    let faces = vec![vec![0u32, 1, 2]];
    let a = tributary_areas(&pos, &faces).unwrap();
    assert!(a.iter().all(|v| (v - 0.5 / 3.0).abs() < 1e-15));
    let g = Gravity::nodal_load(&a, 2400.0, 0.1).unwrap();
    // 2400 * 9.81 * 0.1 * (1/6) / 1000 kN
    assert!((g.loads_kn[2][2] + 2400.0 * 9.81 * 0.1 / 6.0 / 1000.0).abs() < 1e-15);
    let s = Springs::force_densities(&edges, &[2.0]).unwrap();
    let fixed = vec![true, true, false];
    let bs: Vec<&dyn Behaviour> = vec![&s, &g];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let fd = force_density(&net, &RelaxOptions::default()).unwrap();
    // free vertex: 2q z = -W  => z = -W/(2q); x,y: q(2x - 0 - 1) = 0 => x = 0.5, y = 0.
    let w = 2400.0 * 9.81 * 0.1 / 6.0 / 1000.0;
    assert!((fd.positions[2][2] + w / 4.0).abs() < 1e-14);
    assert!((fd.positions[2][0] - 0.5).abs() < 1e-14 && fd.positions[2][1].abs() < 1e-14);
    assert_eq!(&fd.positions[..2], &pos[..2], "supports never move");
    let dr = dynamic_relaxation(
        &net,
        &RelaxOptions {
            tolerance: 1e-10,
            ..Default::default()
        },
    )
    .unwrap();
    assert!((dr.positions[2][2] + w / 4.0).abs() < 1e-9);
    let all = vec![true; 3];
    let net2 = Network { fixed: &all, ..net };
    let r = force_density(&net2, &RelaxOptions::default()).unwrap();
    assert!(r.converged && r.positions == pos);
    let r = dynamic_relaxation(&net2, &RelaxOptions::default()).unwrap();
    assert!(r.converged && r.positions == pos);
}

#[test]
fn huge_sun_weight_is_finite_or_not_converged() {
    let (pos, edges, fixed) = grid(10);
    let springs = Springs::force_densities(&edges, &[1.0]).unwrap();
    let sun = SunAttraction {
        attractors: vec![[3.0, 3.0, -1.0], [7.0, 6.0, 2.0]],
        response: SunResponse::Photophobic,
        strength_kn: 1.0,
        threshold_m: 3.0,
        weight: 1e6,
        agents: None,
    };
    let bs: Vec<&dyn Behaviour> = vec![&springs, &sun];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let opts = RelaxOptions {
        max_iterations: 5000,
        ..Default::default()
    };
    for r in [force_density(&net, &opts), dynamic_relaxation(&net, &opts)] {
        match r {
            Ok(r) => {
                assert!(r.positions.iter().all(|p| p.iter().all(|c| c.is_finite())));
                assert!(r.converged || r.iterations == 5000);
            }
            Err(e) => assert!(matches!(e, RelaxError::NonFinite { .. }), "{e}"),
        }
    }
}

#[test]
fn invert_and_target_rise() {
    let (pos, edges, fixed) = grid(20);
    let springs = Springs::force_densities(&edges, &[1.0]).unwrap();
    let load = NodalLoad::uniform(pos.len(), [0.0, 0.0, -1.0]);
    let bs: Vec<&dyn Behaviour> = vec![&springs, &load];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let opts = RelaxOptions {
        invert: true,
        target_rise_m: Some(2.0),
        ..Default::default()
    };
    let r = force_density(&net, &opts).unwrap();
    // rise linear in P/q: load factor = 2 / 29.410684 (series value)
    assert!((r.positions[220][2] - 2.0).abs() < 1e-9);
    assert!((r.load_factor - 2.0 / 29.410684).abs() < 1e-8);
    assert!(
        r.edge_forces_kn.iter().all(|t| *t <= 1e-12),
        "inverted: compression"
    );
    let d = dynamic_relaxation(
        &net,
        &RelaxOptions {
            tolerance: 1e-8,
            ..opts.clone()
        },
    )
    .unwrap();
    assert!(
        (d.positions[220][2] - 2.0).abs() < 1e-5,
        "{}",
        d.positions[220][2]
    );
    // non-planar supports
    let mut p2 = pos.clone();
    p2[0][2] = 1.0;
    let net2 = Network {
        positions: &p2,
        ..net
    };
    assert!(matches!(
        force_density(&net2, &opts),
        Err(RelaxError::InvertNonPlanarSupports { .. })
    ));
}

#[test]
fn rest_length_springs_fd_iterates_target_rise() {
    // nonlinear FD: springs with rest length factor 0.5 => q = k(1 - L0/L) iterated; secant on rise
    let (pos, edges, fixed) = grid(10);
    let springs = Springs::new(&pos, &edges, &[5.0], 0.5).unwrap();
    let load = NodalLoad::uniform(pos.len(), [0.0, 0.0, -1.0]);
    let bs: Vec<&dyn Behaviour> = vec![&springs, &load];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let opts = RelaxOptions {
        tolerance: 1e-9,
        target_rise_m: Some(1.5),
        ..Default::default()
    };
    let fd = force_density(&net, &opts).unwrap();
    assert!(fd.converged && (fd.rise_m - 1.5).abs() < 1e-6);
    let dr = dynamic_relaxation(&net, &opts).unwrap();
    assert!(dr.converged && (dr.rise_m - 1.5).abs() < 1e-6);
    for (a, b) in fd.positions.iter().zip(&dr.positions) {
        assert!((a[2] - b[2]).abs() < 1e-5);
    }
}

#[test]
fn bad_input_errors() {
    let (pos, edges, fixed) = grid(2);
    let s = Springs::force_densities(&edges, &[1.0]).unwrap();
    let bad = PointLoads {
        loads: vec![(99, [0.0, 0.0, 1.0])],
    };
    let bs: Vec<&dyn Behaviour> = vec![&s, &bad];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    assert!(matches!(
        force_density(&net, &RelaxOptions::default()),
        Err(RelaxError::VertexIndexOutOfRange { vertex: 99, .. })
    ));
    assert!(Springs::force_densities(&edges, &[f64::NAN]).is_err());
    assert!(Springs::force_densities(&edges, &[1.0, 2.0]).is_err());
    let bs: Vec<&dyn Behaviour> = vec![];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    assert!(matches!(
        force_density(&net, &RelaxOptions::default()),
        Err(RelaxError::NoSprings)
    ));
}

#[test]
#[ignore = "large: 1000 x 1000 FD (~1M unknowns)"]
fn fd_1000_grid() {
    let r = net_solve(1000, 1.0, 1.0, false, 1e-6);
    assert!(r.converged && r.positions.iter().all(|p| p[2].is_finite()));
    assert!(-r.positions[500 * 1001 + 500][2] > 0.0);
}

#[test]
fn deterministic_across_runs_and_threads() {
    // No rayon; faer runs with Par::Seq. Same bits on the main thread and on 2 worker threads.
    let a = net_solve(30, 1.0, 1.0, true, 1e-7);
    let b = net_solve(30, 1.0, 1.0, false, 1e-7);
    let handles: Vec<_> = (0..2)
        .map(|_| {
            std::thread::spawn(|| {
                (
                    net_solve(30, 1.0, 1.0, true, 1e-7),
                    net_solve(30, 1.0, 1.0, false, 1e-7),
                )
            })
        })
        .collect();
    for h in handles {
        let (da, db) = h.join().unwrap();
        assert_eq!(a.positions, da.positions);
        assert_eq!(b.positions, db.positions);
        assert_eq!(a.history, da.history);
    }
}

#[test]
fn anchor_equals_fixed_mask_and_area_load_equals_gravity() {
    let (pos, edges, fixed) = grid(6);
    let faces: Vec<Vec<u32>> = (0..6u32)
        .flat_map(|i| {
            (0..6u32).map(move |j| {
                vec![
                    i * 7 + j,
                    i * 7 + j + 1,
                    (i + 1) * 7 + j + 1,
                    (i + 1) * 7 + j,
                ]
            })
        })
        .collect();
    let a = tributary_areas(&pos, &faces).unwrap();
    // unit squares: interior vertex 4 x 1/4, edge vertex 2/4, corner 1/4 (hand count)
    assert!(
        (a[8] - 1.0).abs() < 1e-15 && (a[1] - 0.5).abs() < 1e-15 && (a[0] - 0.25).abs() < 1e-15
    );
    let g = Gravity::nodal_load(&a, 2500.0, 0.2).unwrap();
    let w = AreaLoad::nodal_load(&a, 2500.0 * 9.81 * 0.2 / 1000.0).unwrap();
    for (x, y) in g.loads_kn.iter().zip(&w.loads_kn) {
        assert!((x[2] - y[2]).abs() < 1e-15);
    }
    let s = Springs::force_densities(&edges, &[1.0]).unwrap();
    let anchor = Anchor {
        vertices: (0..pos.len() as u32)
            .filter(|&i| fixed[i as usize])
            .collect(),
    };
    let none = vec![false; pos.len()];
    let b1: Vec<&dyn Behaviour> = vec![&s, &g];
    let b2: Vec<&dyn Behaviour> = vec![&s, &g, &anchor];
    let n1 = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &b1,
    };
    let n2 = Network {
        positions: &pos,
        edges: &edges,
        fixed: &none,
        behaviours: &b2,
    };
    let o = RelaxOptions::default();
    assert_eq!(
        force_density(&n1, &o).unwrap().positions,
        force_density(&n2, &o).unwrap().positions
    );
    assert_eq!(
        dynamic_relaxation(&n1, &o).unwrap().positions,
        dynamic_relaxation(&n2, &o).unwrap().positions
    );
    // without the anchor there is no support at all
    let n3 = Network {
        behaviours: &b1,
        ..n2
    };
    assert!(matches!(
        force_density(&n3, &o),
        Err(RelaxError::Mechanism { count: 49, .. })
    ));
}

// ---- Extremes: a convergence flag that means what it says ----

/// Square net of m x m 1 m cells, boundary fixed, the given springs and a uniform downward
/// nodal load `p` (kN), solved by both methods.
fn extreme_net(
    m: usize,
    springs: impl Fn(&[[f64; 3]], &[[u32; 2]]) -> Springs,
    p: f64,
    opts: &RelaxOptions,
) -> (Vec<[f64; 3]>, [Result<RelaxResult, RelaxError>; 2]) {
    let (pos, edges, fixed) = grid(m);
    let s = springs(&pos, &edges);
    let load = NodalLoad::uniform(pos.len(), [0.0, 0.0, -p]);
    let bs: Vec<&dyn Behaviour> = vec![&s, &load];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let out = [force_density(&net, opts), dynamic_relaxation(&net, opts)];
    (pos, out)
}

fn flag_is_honest(r: &RelaxResult, tol: f64) {
    assert!(r.load_scale_kn > 0.0 || r.residual_kn == 0.0);
    assert_eq!(
        r.converged,
        r.residual_kn <= tol * r.load_scale_kn,
        "residual {} kN, scale {} kN",
        r.residual_kn,
        r.load_scale_kn
    );
}

#[test]
fn stiffness_1e15_converges_to_the_series_or_says_it_did_not() {
    // q = 1e15 kN/m, P = 1 kN: sag 29.410684 P/q (the series above). The in-plane grid is in
    // equilibrium, so only z moves; the residual test is applied to the linear solve too.
    let opts = RelaxOptions::default();
    let (_, [fd, dr]) = extreme_net(
        20,
        |_, e| Springs::force_densities(e, &[1e15]).unwrap(),
        1.0,
        &opts,
    );
    let fd = fd.unwrap();
    flag_is_honest(&fd, opts.tolerance);
    assert!(fd.converged, "{:?}", fd.notes);
    assert!((-fd.positions[220][2] * 1e15 - 29.410684).abs() < 1e-5);
    let dr = dr.unwrap();
    flag_is_honest(&dr, opts.tolerance);
}

#[test]
fn zero_load_is_measured_against_the_spring_forces() {
    // No load on a uniform grid: the initial net is the equilibrium (every interior vertex is
    // pulled equally from both sides). Before, the scale was 0 and the relative residual 1e295.
    let opts = RelaxOptions::default();
    for factor in [0.0, 0.9] {
        let (pos, out) = extreme_net(
            8,
            |p, e| Springs::new(p, e, &[10.0], factor).unwrap(),
            0.0,
            &opts,
        );
        for r in out {
            let r = r.unwrap();
            flag_is_honest(&r, opts.tolerance);
            assert!(
                r.converged && r.positions == pos,
                "factor {factor}: {:?}",
                r.notes
            );
            // the largest spring force of the initial net: k (1 - factor) x 1 m
            assert!((r.load_scale_kn - 10.0 * (1.0 - factor)).abs() < 1e-12);
            assert!(r.notes.iter().any(|n| n.contains("no applied load")));
        }
    }
    // Not in equilibrium without load (an interior vertex displaced): both find the same net.
    let (mut pos, edges, fixed) = grid(6);
    pos[3 * 7 + 3] = [3.4, 2.7, 0.5];
    let s = Springs::force_densities(&edges, &[2.0]).unwrap();
    let bs: Vec<&dyn Behaviour> = vec![&s];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let fd = force_density(&net, &opts).unwrap();
    let dr = dynamic_relaxation(&net, &opts).unwrap();
    flag_is_honest(&fd, opts.tolerance);
    flag_is_honest(&dr, opts.tolerance);
    assert!(fd.converged && dr.converged);
    // the unloaded uniform-q net's equilibrium is the regular grid (discrete harmonic map)
    let (grid_pos, _, _) = grid(6);
    for (a, b) in fd.positions.iter().zip(&grid_pos) {
        assert!((a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9 && a[2].abs() < 1e-9);
    }
}

#[test]
fn a_rise_search_reports_the_inner_non_convergence() {
    let (pos, edges, fixed) = grid(20);
    let springs = Springs::new(&pos, &edges, &[5.0], 0.5).unwrap();
    let load = NodalLoad::uniform(pos.len(), [0.0, 0.0, -1.0]);
    let bs: Vec<&dyn Behaviour> = vec![&springs, &load];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let opts = RelaxOptions {
        max_iterations: 40,
        target_rise_m: Some(3.0),
        ..Default::default()
    };
    let r = dynamic_relaxation(&net, &opts).unwrap();
    assert!(!r.converged);
    assert!(
        r.notes.iter().any(|n| n.contains("did not converge")),
        "{:?}",
        r.notes
    );
    // Inverted, the same unconverged shape comes back mirrored about the supports' plane (z = 0
    // here) with its forces negated, as a converged one does: not as the hanging form.
    let inverted = dynamic_relaxation(
        &net,
        &RelaxOptions {
            invert: true,
            ..opts
        },
    )
    .unwrap();
    assert!(!inverted.converged);
    for (a, b) in inverted.positions.iter().zip(&r.positions) {
        assert_eq!([a[0], a[1], a[2]], [b[0], b[1], -b[2]]);
    }
    for (a, b) in inverted.edge_forces_kn.iter().zip(&r.edge_forces_kn) {
        assert_eq!(*a, -*b);
    }
}

// ---- Extremes: force density as robust as dynamic relaxation, bounded ----

#[test]
fn force_density_hands_hard_cases_to_dynamic_relaxation() {
    let opts = RelaxOptions::default();
    for (factor, p) in [(2.0, 1.0), (0.9, 1e-9), (10.0, 1.0)] {
        let (_, [fd, dr]) = extreme_net(
            5,
            |pos, e| Springs::new(pos, e, &[100.0], factor).unwrap(),
            p,
            &opts,
        );
        let (fd, dr) = (fd.unwrap(), dr.unwrap());
        flag_is_honest(&fd, opts.tolerance);
        flag_is_honest(&dr, opts.tolerance);
        // Before, force density ran out of its 100000 solves (88 s for factor 10) or failed.
        assert!(
            fd.converged && dr.converged,
            "factor {factor}, load {p}: {:?}",
            fd.notes
        );
        assert_eq!(
            fd.positions, dr.positions,
            "the hand-over is dynamic relaxation itself"
        );
        assert!(fd
            .notes
            .iter()
            .any(|n| n.contains("solved by dynamic relaxation")));
    }
    // A photophilic pull of weight 1e6 (attractor below the net's centre).
    let (pos, edges, fixed) = grid(10);
    let springs = Springs::force_densities(&edges, &[1.0]).unwrap();
    let load = NodalLoad::uniform(pos.len(), [0.0, 0.0, -1.0]);
    let sun = SunAttraction {
        attractors: vec![[5.0, 5.0, -3.0]],
        response: SunResponse::Photophilic,
        strength_kn: 1.0,
        threshold_m: 6.0,
        weight: 1e6,
        agents: None,
    };
    let bs: Vec<&dyn Behaviour> = vec![&springs, &load, &sun];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let fd = force_density(&net, &opts).unwrap();
    let dr = dynamic_relaxation(&net, &opts).unwrap();
    // Here force density's proximal iteration converges while dynamic relaxation does not
    // within 1e5 steps: each flag says so.
    flag_is_honest(&fd, opts.tolerance);
    flag_is_honest(&dr, opts.tolerance);
    assert!(fd.converged);
    // ... but the converged shape has agents dragged onto the attractor: the guard names it.
    let faces: Vec<Vec<u32>> = (0..10u32)
        .flat_map(|i| {
            (0..10u32).map(move |j| {
                vec![
                    i * 11 + j,
                    i * 11 + j + 1,
                    (i + 1) * 11 + j + 1,
                    (i + 1) * 11 + j,
                ]
            })
        })
        .collect();
    let guarded = RelaxOptions {
        shape_guard: Some(ShapeGuard {
            faces: &faces,
            min_face_area_fraction: 0.01,
            max_outside_footprint_m: f64::INFINITY,
        }),
        ..Default::default()
    };
    match force_density(&net, &guarded) {
        Err(RelaxError::DegenerateShape { what, behaviours }) => {
            assert!(what.contains("faces shrank"), "{what}");
            assert!(
                behaviours.contains("Photophilic (weight 1000000, strength 1 kN"),
                "{behaviours}"
            );
        }
        other => panic!("expected a degenerate shape, got {other:?}"),
    }
    // A guard the shape meets changes nothing.
    let weak = SunAttraction {
        weight: 1.0,
        ..sun.clone()
    };
    let bs: Vec<&dyn Behaviour> = vec![&springs, &load, &weak];
    let net = Network {
        behaviours: &bs,
        ..net
    };
    let plain = force_density(&net, &opts).unwrap();
    let checked = force_density(&net, &guarded).unwrap();
    assert!(plain.converged && plain.positions == checked.positions);
}

#[test]
fn a_net_of_a_million_vertices_is_refused_before_solving() {
    // 1001 x 1001 vertices x 1e5 iterations = 1e11 vertex-iterations (about 55 min measured):
    // refused before any iteration; a lower max_iterations or a raised limit passes the check.
    let (pos, edges, fixed) = grid(1000);
    let s = Springs::force_densities(&edges, &[1.0]).unwrap();
    let load = NodalLoad::uniform(pos.len(), [0.0, 0.0, -1.0]);
    let bs: Vec<&dyn Behaviour> = vec![&s, &load];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    match dynamic_relaxation(&net, &RelaxOptions::default()) {
        Err(RelaxError::WorkLimit { vertices, work, .. }) => {
            assert_eq!(vertices, 999 * 999);
            assert!((work - 999.0 * 999.0 * 1e5).abs() < 1.0);
        }
        other => panic!(
            "expected the work limit, got {:?}",
            other.map(|r| r.iterations)
        ),
    }
    let r = dynamic_relaxation(
        &net,
        &RelaxOptions {
            max_iterations: 3,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(!r.converged && r.iterations == 3);
}

#[test]
fn a_cancel_request_stops_both_solvers_between_iterations() {
    use std::cell::Cell;
    let (pos, edges, fixed) = grid(10);
    let springs = Springs::new(&pos, &edges, &[5.0], 0.5).unwrap();
    let load = NodalLoad::uniform(pos.len(), [0.0, 0.0, -1.0]);
    let bs: Vec<&dyn Behaviour> = vec![&springs, &load];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    // The flag turns true at its third poll.
    let polls = Cell::new(0usize);
    let flag = || {
        polls.set(polls.get() + 1);
        polls.get() >= 3
    };
    let opts = RelaxOptions {
        cancel: Cancel(Some(&flag)),
        ..Default::default()
    };
    // Dynamic relaxation polls before every step (a tolerance it cannot reach keeps it
    // iterating): the third poll comes before step 3.
    let tight = RelaxOptions {
        tolerance: 1e-15,
        ..opts.clone()
    };
    match dynamic_relaxation(&net, &tight) {
        Err(RelaxError::Cancelled { iteration }) => assert_eq!(iteration, 2),
        other => panic!("{:?}", other.map(|r| r.iterations)),
    }
    polls.set(0);
    match force_density(&net, &opts) {
        Err(RelaxError::Cancelled { iteration }) => assert_eq!(iteration, 2),
        other => panic!("{:?}", other.map(|r| r.iterations)),
    }
}

#[test]
fn a_watcher_sees_the_standing_shape_while_both_solvers_iterate() {
    use std::cell::{Cell, RefCell};
    let (pos, edges, fixed) = grid(10);
    let springs = Springs::new(&pos, &edges, &[5.0], 0.5).unwrap();
    let load = NodalLoad::uniform(pos.len(), [0.0, 0.0, -1.0]);
    let bs: Vec<&dyn Behaviour> = vec![&springs, &load];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    // Every other iteration; the lowest free vertex of each shape seen.
    let asked = Cell::new(0usize);
    let due = || {
        asked.set(asked.get() + 1);
        asked.get().is_multiple_of(2)
    };
    let lowest = RefCell::new(Vec::<f64>::new());
    let show = |x: &[[f64; 3]]| {
        assert_eq!(x.len(), pos.len());
        let z = x
            .iter()
            .zip(&fixed)
            .filter(|(_, &f)| !f)
            .map(|(p, _)| p[2])
            .fold(f64::INFINITY, f64::min);
        lowest.borrow_mut().push(z);
    };
    for method in ["dynamic_relaxation", "newton"] {
        asked.set(0);
        lowest.borrow_mut().clear();
        let opts = RelaxOptions {
            invert: true,
            observe: Observe(Some((&due, &show))),
            ..Default::default()
        };
        let plain = RelaxOptions {
            invert: true,
            ..Default::default()
        };
        let (watched, unwatched) = match method {
            "newton" => (
                newton_relaxation(&net, &opts),
                newton_relaxation(&net, &plain),
            ),
            _ => (
                dynamic_relaxation(&net, &opts),
                dynamic_relaxation(&net, &plain),
            ),
        };
        let (watched, unwatched) = (watched.unwrap(), unwatched.unwrap());
        // Asked once per iteration, shown every other time.
        assert_eq!(asked.get(), watched.iterations, "{method}");
        assert_eq!(lowest.borrow().len(), watched.iterations / 2, "{method}");
        // A hanging form under a downward load, inverted: every shape shown stands on the
        // supports' plane (z = 0), none hangs below it.
        assert!(lowest.borrow().iter().all(|&z| z >= -1e-12), "{method}");
        assert!(lowest.borrow().iter().any(|&z| z > 0.0), "{method}");
        // Watching changes nothing.
        assert_eq!(watched.positions, unwatched.positions, "{method}");
    }
}

/// One free vertex (index 0) at the origin joined to four fixed vertices at (+-1, 0, 0) and
/// (0, +-1, 0) by force-density springs q, so the spring force on it is exactly -4 q x.
type Star = (
    Vec<[f64; 3]>,
    Vec<[u32; 2]>,
    Vec<bool>,
    Springs,
    Vec<Vec<u32>>,
);

fn star(q: f64) -> Star {
    let pos = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0],
    ];
    let edges = vec![[0, 1], [0, 2], [0, 3], [0, 4]];
    let fixed = vec![false, true, true, true, true];
    let springs = Springs::force_densities(&edges, &[q]).unwrap();
    let faces = vec![vec![0, 1, 2], vec![0, 2, 3], vec![0, 3, 4], vec![0, 4, 1]];
    (pos, edges, fixed, springs, faces)
}

fn rays(direction: [f64; 3], exposure: Exposure, response: SunResponse) -> SunRays {
    SunRays {
        directions: vec![direction],
        response,
        strength_kn: 6.0,
        weight: 0.5,
        exposure,
        // only the agent's share matters: it is the only free vertex
        areas_m2: vec![0.5; 5],
        faces: vec![vec![0, 1, 2], vec![0, 2, 3], vec![0, 3, 4], vec![0, 4, 1]],
        agents: Some(vec![0]),
        upper_side: 1.0,
    }
}

#[test]
fn a_single_agent_under_parallel_sun_rays_moves_by_the_force_over_its_springs() {
    // F = S w d = 3 kN along d, equilibrium x = F / (4 q)
    let q = 10.0;
    let (pos, edges, fixed, springs, _) = star(q);
    let d = [0.6, 0.0, 0.8];
    for (exposure, response, sign) in [
        (Exposure::Uniform, SunResponse::Photophilic, 1.0),
        (Exposure::Uniform, SunResponse::Photophobic, -1.0),
    ] {
        let sun = rays(d, exposure, response);
        let bs: Vec<&dyn Behaviour> = vec![&springs, &sun];
        let net = Network {
            positions: &pos,
            edges: &edges,
            fixed: &fixed,
            behaviours: &bs,
        };
        for r in [
            force_density(&net, &RelaxOptions::default()).unwrap(),
            dynamic_relaxation(
                &net,
                &RelaxOptions {
                    tolerance: 1e-10,
                    ..Default::default()
                },
            )
            .unwrap(),
        ] {
            for (c, dc) in d.iter().enumerate() {
                let expected = sign * 3.0 * dc / (4.0 * q);
                assert!(
                    (r.positions[0][c] - expected).abs() < 1e-8,
                    "{exposure:?} {c}: {:?}",
                    r.positions[0]
                );
            }
        }
    }
    // lit exposure: straight down on a flat star the normal stays vertical by symmetry, e = 1
    let sun = rays([0.0, 0.0, 1.0], Exposure::Lit, SunResponse::Photophilic);
    let bs: Vec<&dyn Behaviour> = vec![&springs, &sun];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let r = dynamic_relaxation(
        &net,
        &RelaxOptions {
            tolerance: 1e-10,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(
        (r.positions[0][2] - 3.0 / (4.0 * q)).abs() < 1e-8,
        "{:?}",
        r.positions[0]
    );
    // grazing sun on a flat star: cos(incidence) = 0, the agent is not lit and stays
    let sun = rays([1.0, 0.0, 0.0], Exposure::Lit, SunResponse::Photophilic);
    let bs: Vec<&dyn Behaviour> = vec![&springs, &sun];
    let r = dynamic_relaxation(
        &Network {
            behaviours: &bs,
            ..net
        },
        &RelaxOptions::default(),
    )
    .unwrap();
    assert_eq!(r.positions[0], [0.0, 0.0, 0.0]);
}

#[test]
fn an_edge_vertex_between_two_supports_is_lifted_to_the_spring_balance() {
    // one free vertex between supports at x = +-1, springs q, weight W down, lift k toward h:
    // -2 q z - W + k (h - z) = 0, z = (k h - W) / (2 q + k); inverted (hanging form, target
    // mirrored to -h, then mirrored back): z = (k h + W) / (2 q + k)
    let (q, w, k, h) = (5.0, 2.0, 400.0, 1.5);
    let pos = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]];
    let edges = vec![[0, 1], [0, 2]];
    let fixed = vec![false, true, true];
    let springs = Springs::force_densities(&edges, &[q]).unwrap();
    let load = NodalLoad::new("W", vec![[0.0, 0.0, -w], [0.0; 3], [0.0; 3]]);
    let lift = EdgeLift {
        vertices: vec![0],
        target_z_m: vec![h],
        stiffness_kn_per_m: k,
        weight: 1.0,
    };
    let bs: Vec<&dyn Behaviour> = vec![&springs, &load, &lift];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    for (invert, expected) in [
        (false, (k * h - w) / (2.0 * q + k)),
        (true, (k * h + w) / (2.0 * q + k)),
    ] {
        let opts = RelaxOptions {
            invert,
            tolerance: 1e-10,
            ..Default::default()
        };
        for r in [
            force_density(&net, &opts).unwrap(),
            dynamic_relaxation(&net, &opts).unwrap(),
        ] {
            assert!(
                (r.positions[0][2] - expected).abs() < 1e-8,
                "invert {invert}: {} vs {expected}",
                r.positions[0][2]
            );
        }
    }
}

#[test]
fn rise_scaling_modes_against_the_linear_solution() {
    // star, weight W down, uniform rays with vertical force f = 3 x 0.8 = 2.4 kN up (no
    // inversion): z = (-s W + sigma f) / (4 q), s the form factor, sigma the steering factor.
    let (q, w, target) = (10.0, 12.0, 0.5);
    let (pos, edges, fixed, springs, _) = star(q);
    let load = NodalLoad::new(
        "W",
        vec![[0.0, 0.0, -w], [0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3]],
    );
    let sun = rays([0.6, 0.0, 0.8], Exposure::Uniform, SunResponse::Photophilic);
    let f = 2.4;
    let bs: Vec<&dyn Behaviour> = vec![&springs, &load, &sun];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let opts = |rise_scaling| RelaxOptions {
        target_rise_m: Some(target),
        rise_scaling,
        tolerance: 1e-11,
        ..Default::default()
    };
    // The rise is max |z| over all vertices: the free one.
    for solver in [force_density, dynamic_relaxation] {
        // all loads: s = sigma, s (W - f) = 4 q R
        let r = solver(&net, &opts(RiseScaling::AllLoads)).unwrap();
        let s = 4.0 * q * target / (w - f);
        assert!(
            (r.load_factor - s).abs() < 1e-7 && (r.steering_factor - s).abs() < 1e-7,
            "{} {}",
            r.load_factor,
            r.steering_factor
        );
        // form loads: sigma = 1, s W - f = 4 q R
        let r = solver(&net, &opts(RiseScaling::FormLoads)).unwrap();
        assert!(
            (r.load_factor - (4.0 * q * target + f) / w).abs() < 1e-7,
            "{}",
            r.load_factor
        );
        assert_eq!(r.steering_factor, 1.0);
        assert!((r.rise_m - target).abs() < 1e-8);
        // base form: s = 4 q R / W from the pure form, then rise R - f / (4 q)
        let r = solver(&net, &opts(RiseScaling::BaseForm)).unwrap();
        assert!(
            (r.load_factor - 4.0 * q * target / w).abs() < 1e-7,
            "{}",
            r.load_factor
        );
        assert!(
            (r.rise_m - (target - f / (4.0 * q))).abs() < 1e-7,
            "{}",
            r.rise_m
        );
        assert!(
            r.notes.iter().any(|n| n.contains("base_form")),
            "{:?}",
            r.notes
        );
    }
}

#[test]
fn warm_started_rise_search_finds_the_cold_started_shape() {
    let (pos, edges, fixed) = grid(12);
    let springs = Springs::new(&pos, &edges, &[20.0], 0.5).unwrap();
    let load = NodalLoad::uniform(pos.len(), [0.0, 0.0, -1.0]);
    let sun = SunAttraction {
        attractors: vec![[3.0, 6.0, 8.0]],
        response: SunResponse::Photophilic,
        strength_kn: 5.0,
        threshold_m: 20.0,
        weight: 1.0,
        agents: None,
    };
    let bs: Vec<&dyn Behaviour> = vec![&springs, &load, &sun];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let opts = |warm_start| RelaxOptions {
        invert: true,
        target_rise_m: Some(3.0),
        tolerance: 1e-9,
        warm_start,
        ..Default::default()
    };
    for solver in [force_density, dynamic_relaxation] {
        let warm = solver(&net, &opts(true)).unwrap();
        let cold = solver(&net, &opts(false)).unwrap();
        assert!(warm.converged && cold.converged);
        let gap = warm
            .positions
            .iter()
            .zip(&cold.positions)
            .map(|(a, b)| (0..3).map(|c| (a[c] - b[c]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        // both are equilibria to 1e-9 of the load; the rise search stops at 1e-9 of the target
        assert!(gap < 1e-6, "warm and cold shapes differ by {gap} m");
        assert!((warm.load_factor - cold.load_factor).abs() < 1e-6 * cold.load_factor);
    }
}

/// A 30 x 30 m net (1 m cells) warped out of its plane, and 24 attractors around and above
/// it, most of them out of reach of most vertices.
fn warped_net_and_attractors() -> (Vec<[f64; 3]>, SunAttraction) {
    let (mut pos, _, _) = grid(30);
    for (k, p) in pos.iter_mut().enumerate() {
        p[2] =
            2.0 * (0.37 * k as f64).sin() - 0.02 * ((p[0] - 15.0).powi(2) + (p[1] - 15.0).powi(2));
    }
    let attractors = (0..24)
        .map(|j| {
            let a = j as f64 * std::f64::consts::TAU / 24.0;
            let r = 12.0 + 1.5 * j as f64;
            [15.0 + r * a.cos(), 15.0 + r * a.sin(), 3.0 + 0.5 * j as f64]
        })
        .collect();
    let sun = SunAttraction {
        attractors,
        response: SunResponse::Photophilic,
        strength_kn: 7.0,
        threshold_m: 14.0,
        weight: 1.3,
        agents: None,
    };
    (pos, sun)
}

#[test]
fn culled_attractors_give_the_all_pairs_forces_bit_for_bit() {
    let (pos, mut sun) = warped_net_and_attractors();
    let reach = |p: &[f64; 3], a: &[f64; 3]| {
        let d = ((a[0] - p[0]).powi(2) + (a[1] - p[1]).powi(2) + (a[2] - p[2]).powi(2)).sqrt();
        d < sun.threshold_m && d > 0.0
    };
    let within = pos
        .iter()
        .flat_map(|p| sun.attractors.iter().map(move |a| (p, a)))
        .filter(|(p, a)| reach(p, a))
        .count();
    let pairs = pos.len() * sun.attractors.len();
    // the culling has pairs to remove, and some pull remains
    assert!(
        within > 0 && within * 3 < pairs,
        "{within} of {pairs} pairs in reach"
    );
    let n = pos.len();
    for agents in [
        None,
        Some((0..n as u32).rev().step_by(3).collect::<Vec<_>>()),
    ] {
        sun.agents = agents;
        for response in [SunResponse::Photophilic, SunResponse::Photophobic] {
            sun.response = response;
            let run = |culled: bool| {
                let (mut f, mut st) = (vec![[0.0; 3]; n], vec![0.0; n]);
                sun.accumulate_pairs(&pos, &mut f, Some(&mut st), culled);
                let mut g = vec![[0.0; 3]; n];
                sun.accumulate_pairs(&pos, &mut g, None, culled);
                assert_eq!(f, g, "the stiffness estimate does not change the forces");
                (f, st)
            };
            let (all, culled) = (run(false), run(true));
            assert!(all.0.iter().any(|f| f[2] != 0.0));
            assert_eq!(all, culled, "culled and all-pairs forces and stiffnesses");
        }
    }
}

#[test]
fn attractor_tangent_matches_central_differences() {
    let (pos, sun) = warped_net_and_attractors();
    let n = pos.len();
    let mut blocks = vec![[0.0; 6]; n];
    assert!(sun.add_tangent(&pos, 2.0, &mut blocks));
    let h = 1e-5;
    let mut checked = 0;
    for i in (0..n).step_by(7) {
        if blocks[i] == [0.0; 6] {
            continue;
        }
        checked += 1;
        // column c of -dF_i/dx_i by central differences of the forces, times the scale 2
        for c in 0..3 {
            let force_at = |dx: f64| {
                let mut x = pos.clone();
                x[i][c] += dx;
                let mut f = vec![[0.0; 3]; n];
                sun.accumulate(&x, &mut f, None);
                f[i]
            };
            let (fp, fm) = (force_at(h), force_at(-h));
            let b = blocks[i];
            let full = [[b[0], b[3], b[4]], [b[3], b[1], b[5]], [b[4], b[5], b[2]]];
            for r in 0..3 {
                let fd = -2.0 * (fp[r] - fm[r]) / (2.0 * h);
                let scale = full.iter().flatten().fold(1e-12f64, |m, v| m.max(v.abs()));
                assert!(
                    (fd - full[r][c]).abs() <= 1e-6 * scale,
                    "vertex {i} ({r}, {c}): {} vs {fd}",
                    full[r][c]
                );
            }
        }
    }
    assert!(checked > 10);
}

/// A net with rest-length springs, self-weight and 24 attractors, inverted, at a target rise.
fn attracted_shell(
    solver: fn(&Network, &RelaxOptions) -> Result<RelaxResult, RelaxError>,
    warm_start: bool,
) -> RelaxResult {
    attracted_shell_scaled(solver, warm_start, RiseScaling::AllLoads)
}

/// [`attracted_shell`] with the rise scaling given.
fn attracted_shell_scaled(
    solver: fn(&Network, &RelaxOptions) -> Result<RelaxResult, RelaxError>,
    warm_start: bool,
    rise_scaling: RiseScaling,
) -> RelaxResult {
    attracted_shell_from(solver, warm_start, rise_scaling, 1.0, None)
}

/// [`attracted_shell_scaled`] with the sun's weight given, started from `start` if any.
fn attracted_shell_from(
    solver: fn(&Network, &RelaxOptions) -> Result<RelaxResult, RelaxError>,
    warm_start: bool,
    rise_scaling: RiseScaling,
    weight: f64,
    start: Option<StartFrom>,
) -> RelaxResult {
    let (pos, edges, fixed) = grid(16);
    let springs = Springs::new(&pos, &edges, &[200.0], 0.9).unwrap();
    let load = NodalLoad::uniform(pos.len(), [0.0, 0.0, -1.0]);
    let attractors = (0..24)
        .map(|j| {
            let a = j as f64 * std::f64::consts::PI / 24.0;
            [8.0 + 20.0 * a.cos(), 8.0 - 5.0, 20.0 * a.sin()]
        })
        .collect();
    let sun = SunAttraction {
        attractors,
        response: SunResponse::Photophilic,
        strength_kn: 30.0,
        threshold_m: 18.0,
        weight,
        agents: None,
    };
    let bs: Vec<&dyn Behaviour> = vec![&springs, &load, &sun];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let opts = RelaxOptions {
        invert: true,
        target_rise_m: Some(3.0),
        tolerance: 1e-9,
        warm_start,
        rise_scaling,
        start,
        ..Default::default()
    };
    solver(&net, &opts).unwrap()
}

#[test]
fn a_start_from_another_weights_equilibrium_finds_the_cold_started_shape() {
    type Solver = fn(&Network, &RelaxOptions) -> Result<RelaxResult, RelaxError>;
    let solvers: [(&str, Solver); 2] = [("dr", dynamic_relaxation), ("newton", newton_relaxation)];
    fn from(r: &RelaxResult) -> StartFrom<'_> {
        StartFrom {
            positions: &r.positions,
            load_factor: Some(r.load_factor),
        }
    }
    for (name, solver) in solvers {
        for scaling in [RiseScaling::AllLoads, RiseScaling::BaseForm] {
            let shell = |weight, start| attracted_shell_from(solver, true, scaling, weight, start);
            let before = shell(1.0, None);
            // A slider moved: the sun's weight from 1 to 1.2.
            let cold = shell(1.2, None);
            let warm = shell(1.2, Some(from(&before)));
            assert!(cold.converged && warm.converged, "{name} {scaling:?}");
            // both equilibria to 1e-9 of the load, the rise to 1e-9 of the target
            let gap = largest_gap(&cold.positions, &warm.positions);
            assert!(
                gap < 1e-6,
                "{name} {scaling:?}: warm and cold differ by {gap} m"
            );
            assert!((warm.load_factor - cold.load_factor).abs() < 1e-6 * cold.load_factor);
            // Unchanged: the start is the equilibrium already, found again at once.
            if scaling == RiseScaling::AllLoads {
                let again = shell(1.0, Some(from(&before)));
                assert!(largest_gap(&again.positions, &before.positions) < 1e-6);
                assert!(
                    again.iterations <= 2,
                    "{name}: {} iterations",
                    again.iterations
                );
            }
            // A start that does not fit (another vertex count, a factor of 0) is not used.
            let short = StartFrom {
                positions: &before.positions[1..],
                load_factor: Some(before.load_factor),
            };
            let zero = StartFrom {
                load_factor: Some(0.0),
                ..from(&before)
            };
            for bad in [short, zero] {
                assert_eq!(shell(1.2, Some(bad)).positions, cold.positions, "{name}");
            }
        }
    }
}

#[test]
fn a_start_from_the_pure_form_finds_the_cold_started_shape() {
    // The sun-steered shell started from the pure form (the same net without the sun, its
    // load factor not given) against a cold start. Both stop at the same two tests
    // (equilibrium to 1e-9 of the load, rise to 1e-9 of the target), so the shapes differ by
    // what those leave: 1e-6 m and 1e-6 of the factor, as in the tests above.
    type Solver = fn(&Network, &RelaxOptions) -> Result<RelaxResult, RelaxError>;
    let solvers: [(&str, Solver); 2] = [("dr", dynamic_relaxation), ("newton", newton_relaxation)];
    for (name, solver) in solvers {
        let pure = attracted_shell_from(solver, true, RiseScaling::AllLoads, 0.0, None);
        assert!(pure.converged, "{name}");
        let start = StartFrom {
            positions: &pure.positions,
            load_factor: None,
        };
        for scaling in [
            RiseScaling::AllLoads,
            RiseScaling::FormLoads,
            RiseScaling::BaseForm,
        ] {
            let cold = attracted_shell_from(solver, true, scaling, 1.0, None);
            let warm = attracted_shell_from(solver, true, scaling, 1.0, Some(start));
            assert!(cold.converged && warm.converged, "{name} {scaling:?}");
            assert_same_equilibrium(&warm, &cold, &format!("{name} {scaling:?}"));
            if scaling == RiseScaling::BaseForm {
                // the rise is the sun's: the same shape's, to the gap above
                assert!((warm.rise_m - cold.rise_m).abs() < 1e-6, "{name}");
            } else {
                assert!(
                    (warm.rise_m - 3.0).abs() <= 1e-9 * 3.0,
                    "{name} {scaling:?}"
                );
            }
        }
        // The pure form started from itself: the same shape, at once for Newton (at most 2
        // steps, as a start from the same weight's equilibrium above). Not asserted for
        // dynamic relaxation (bound 2 written first, 8 measured): the least-squares factor
        // differs from the start's by its residual, which leaves the largest residual just
        // above the tolerance, and kinetic damping takes a few steps to remove that.
        let again = attracted_shell_from(solver, true, RiseScaling::AllLoads, 0.0, Some(start));
        assert!(
            largest_gap(&again.positions, &pure.positions) < 1e-6,
            "{name}"
        );
        if name == "newton" {
            assert!(again.iterations <= 2, "{} iterations", again.iterations);
        }
    }
}

/// The factor that balances a shape best, by hand: a free vertex at (1, 0, -h) on two
/// zero-rest-length springs of stiffness k to supports at (0, 0, 0) and (2, 0, 0) is pulled up
/// by 2 k h and loaded by s P downward, so it is in equilibrium at s = 2 k h / P (10 kN/m,
/// 0.5 m, 4 kN: 2.5); with a sideways load too, the least-squares factor of the residual
/// (2 k h - s P, -s Q) is s = 2 k h P / (P^2 + Q^2).
#[test]
fn the_balancing_factor_of_a_hanging_vertex() {
    let pos = [[0.0, 0.0, 0.0], [1.0, 0.0, -0.5], [2.0, 0.0, 0.0]];
    let edges = [[0, 1], [1, 2]];
    let fixed = [true, false, true];
    let springs = Springs::force_densities(&edges, &[10.0]).unwrap();
    let factor = |load: [f64; 3]| {
        let load = NodalLoad::new("load", vec![[0.0; 3], load, [0.0; 3]]);
        let bs: Vec<&dyn Behaviour> = vec![&springs, &load];
        let net = Network {
            positions: &pos,
            edges: &edges,
            fixed: &fixed,
            behaviours: &bs,
        };
        let prep = Prepared::new(net, &RelaxOptions::default()).unwrap();
        balancing_factor(&prep, &pos, &LoadFactors::uniform)
    };
    for (q, expected) in [(0.0, 2.5), (3.0, 10.0 * 4.0 / 25.0)] {
        let s = factor([q, 0.0, -4.0]).unwrap();
        assert!((s - expected).abs() < 1e-12, "{s} against {expected}");
    }
    // the load pulls the vertex up, as the springs do: no positive factor balances it
    assert_eq!(factor([0.0, 0.0, 4.0]), None);
}

/// A start shape given by the caller is checked: one finite position per vertex, the supports
/// where they are.
#[test]
fn a_start_that_does_not_fit_is_an_error_naming_what() {
    let (pos, _, fixed) = grid(3);
    let mut moved = pos.clone();
    for (p, &f) in moved.iter_mut().zip(&fixed) {
        if !f {
            p[2] = -1.0;
        }
    }
    assert_eq!(check_start(&pos, &fixed, &moved), Ok(()));
    let err = |start: &[[f64; 3]]| match check_start(&pos, &fixed, start) {
        Err(RelaxError::StartMismatch { reason }) => reason,
        other => panic!("{other:?}"),
    };
    assert!(err(&moved[1..]).contains("15 vertices, the mesh 16"));
    let mut nan = moved.clone();
    nan[5][1] = f64::NAN;
    assert!(err(&nan).contains("vertex 5"));
    let mut support = moved.clone();
    support[0][2] = 0.01;
    assert!(err(&support).contains("support vertex 0"));
}

/// Two results of a rise search that stop at the same two tests (equilibrium to 1e-9 of the
/// load, rise to 1e-9 of the target): the shapes within 1e-6 m, the load factors within 1e-6.
fn assert_same_equilibrium(a: &RelaxResult, b: &RelaxResult, case: &str) {
    let gap = largest_gap(&a.positions, &b.positions);
    assert!(gap < 1e-6, "{case}: shapes differ by {gap} m");
    assert!(
        (a.load_factor - b.load_factor).abs() < 1e-6 * b.load_factor,
        "{case}: load factors {} and {}",
        a.load_factor,
        b.load_factor
    );
}

fn largest_gap(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(a, b)| (0..3).map(|c| (a[c] - b[c]).abs()).fold(0.0, f64::max))
        .fold(0.0, f64::max)
}

#[test]
fn newton_finds_the_dynamic_relaxation_shape_in_a_few_steps() {
    let dr = attracted_shell(dynamic_relaxation, true);
    let newton = attracted_shell(newton_relaxation, true);
    assert!(dr.converged && newton.converged);
    assert!(newton.notes.is_empty(), "{:?}", newton.notes);
    // both are equilibria to 1e-9 of the load; the rise search stops at 1e-9 of the target
    let gap = largest_gap(&dr.positions, &newton.positions);
    assert!(gap < 1e-6, "Newton and DR shapes differ by {gap} m");
    assert!((newton.rise_m - 3.0).abs() <= 1e-9 * 3.0);
    assert!((newton.load_factor - dr.load_factor).abs() < 1e-6 * dr.load_factor);
    // from the initial mesh: Newton's last solve of the search against DR's last solve
    let dr_cold = attracted_shell(dynamic_relaxation, false);
    assert!(
        newton.iterations * 3 < dr_cold.iterations,
        "Newton {} steps, DR {}",
        newton.iterations,
        dr_cold.iterations
    );
    // warm against cold start of the rise search
    let cold = attracted_shell(newton_relaxation, false);
    assert!(cold.converged);
    let gap = largest_gap(&cold.positions, &newton.positions);
    assert!(gap < 1e-6, "warm and cold Newton shapes differ by {gap} m");
}

#[test]
fn newton_hands_a_behaviour_without_tangent_to_dynamic_relaxation() {
    let (pos, edges, fixed) = grid(8);
    let springs = Springs::new(&pos, &edges, &[50.0], 0.8).unwrap();
    let load = NodalLoad::uniform(pos.len(), [0.0, 0.0, -1.0]);
    let faces: Vec<Vec<u32>> = (0..8u32)
        .flat_map(|i| {
            (0..8u32).map(move |j| vec![i * 9 + j, i * 9 + j + 1, i * 9 + j + 10, i * 9 + j + 9])
        })
        .collect();
    let lit = SunRays {
        directions: vec![[0.6, 0.0, 0.8]],
        response: SunResponse::Photophilic,
        strength_kn: 5.0,
        weight: 1.0,
        exposure: Exposure::Lit,
        areas_m2: tributary_areas(&pos, &faces).unwrap(),
        faces,
        agents: None,
        upper_side: 1.0,
    };
    let bs: Vec<&dyn Behaviour> = vec![&springs, &load, &lit];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let opts = RelaxOptions {
        tolerance: 1e-9,
        ..Default::default()
    };
    let newton = newton_relaxation(&net, &opts).unwrap();
    let dr = dynamic_relaxation(&net, &opts).unwrap();
    assert!(newton.converged);
    assert!(
        newton
            .notes
            .iter()
            .any(|n| n.contains("has no tangent stiffness")),
        "{:?}",
        newton.notes
    );
    assert_eq!(
        newton.positions, dr.positions,
        "DR from the same initial shape"
    );
}

#[test]
fn newtons_rise_search_finds_the_dynamic_relaxation_shape_for_each_scaling() {
    // Both stop at the same two tests (equilibrium to 1e-9 of the load, rise to 1e-9 of the
    // target), so their shapes differ by what those tolerances leave: at 1e-9 of the load
    // (30 kN here) over springs of 200 kN/m, well under a micrometre; 1e-6 m is the bound.
    for scaling in [
        RiseScaling::AllLoads,
        RiseScaling::FormLoads,
        RiseScaling::BaseForm,
    ] {
        let newton = attracted_shell_scaled(newton_relaxation, true, scaling);
        let dr = attracted_shell_scaled(dynamic_relaxation, true, scaling);
        assert!(newton.converged && dr.converged, "{scaling:?}");
        assert_same_equilibrium(&newton, &dr, &format!("{scaling:?}: Newton against DR"));
        if scaling != RiseScaling::BaseForm {
            assert!(
                (newton.rise_m - 3.0).abs() <= 1e-9 * 3.0,
                "{scaling:?}: rise {}",
                newton.rise_m
            );
        }
    }
}

#[test]
fn newtons_rise_search_gives_the_same_bits_on_other_threads() {
    let here = attracted_shell(newton_relaxation, true);
    let there = std::thread::spawn(|| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        pool.install(|| attracted_shell(newton_relaxation, true))
    })
    .join()
    .unwrap();
    assert_eq!(here.positions, there.positions);
    assert_eq!(here.load_factor, there.load_factor);
    assert_eq!(here.history, there.history);
}

#[test]
fn newtons_rise_search_by_the_shapes_rate_finds_the_plain_searchs_shape() {
    // The rate steps the load factor (Newton's step on the rise first) and starts each solve
    // from the shape predicted to first order; the plain search (proportional first step,
    // secant, extrapolated starts) stops at the same two tests (equilibrium to 1e-9 of the
    // load, rise to 1e-9 of the target), so the shapes differ by what those leave: 1e-6 m as
    // in the Newton against dynamic relaxation test.
    for scaling in [
        RiseScaling::AllLoads,
        RiseScaling::FormLoads,
        RiseScaling::BaseForm,
    ] {
        for warm_start in [true, false] {
            let by_rate = attracted_shell_scaled(newton_relaxation, warm_start, scaling);
            let plain = attracted_shell_scaled(
                super::newton::newton_relaxation_without_rate,
                warm_start,
                scaling,
            );
            assert!(by_rate.converged && plain.converged, "{scaling:?}");
            assert!(
                by_rate.notes.iter().all(|n| !n.contains("Newton:")),
                "{:?}",
                by_rate.notes
            );
            assert_same_equilibrium(&by_rate, &plain, &format!("{scaling:?} {warm_start}"));
        }
    }
}

/// The rise search's Newton step on the rise and its safeguard, by hand: the highest vertex
/// 2 m above the supports rising 0.5 m per unit of the factor reaches a 3 m rise at s = 1 +
/// (3 - 2) / 0.5 = 3; a rise that falls with the factor gives no step; the step is kept
/// going the proportional step's way and up to twice as far, else the proportional step.
#[test]
fn the_rise_search_s_newton_step_and_its_safeguard() {
    let x = [[0.0, 0.0, 0.5], [1.0, 0.0, 2.0], [2.0, 0.0, 1.0]];
    let v = [[0.0, 0.0, 9.0], [0.0, 0.0, 0.5], [0.0, 0.0, 9.0]];
    assert_eq!(rise_newton_factor(&x, &v, 0.0, 1.0, 3.0), Some(3.0));
    let falling = [[0.0; 3], [0.0, 0.0, -0.5], [0.0; 3]];
    assert_eq!(rise_newton_factor(&x, &falling, 0.0, 1.0, 3.0), None);
    // an inverted shape: below the supports, the rate's sign follows
    let hung = x.map(|p| [p[0], p[1], -p[2]]);
    let sinking = v.map(|d| [d[0], d[1], -d[2]]);
    assert_eq!(
        rise_newton_factor(&hung, &sinking, 0.0, 1.0, 3.0),
        Some(3.0)
    );
    // proportional step from s0 = 1 to 1.5
    assert_eq!(first_factor(1.0, 1.5, Some(1.8)), 1.8);
    assert_eq!(first_factor(1.0, 1.5, Some(2.0)), 2.0);
    assert_eq!(first_factor(1.0, 1.5, Some(2.1)), 1.5);
    assert_eq!(first_factor(1.0, 1.5, Some(0.9)), 1.5);
    assert_eq!(first_factor(1.0, 1.5, None), 1.5);
    assert_eq!(first_factor(1.0, 0.8, Some(0.7)), 0.7);
    assert_eq!(first_factor(1.0, 0.8, Some(1.1)), 0.8);
}
