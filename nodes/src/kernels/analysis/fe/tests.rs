//! Verification tests. Expected values: analytic fields, Timoshenko & Woinowsky-Krieger
//! (1959) plate tables, MacNeal & Harder (1985) shell benchmarks, CalculiX peer runs.
use super::element::*;
use super::models::*;
use super::*;
use faer::prelude::*;
use faer::Mat;

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    v3(a).cross(&v3(b)).into()
}
fn norm(a: [f64; 3]) -> f64 {
    v3(a).norm()
}

fn tri3(p: [[f64; 3]; 3]) -> LocalTriangle {
    local_triangle(p).unwrap()
}

/// An arbitrary, irregular, tilted triangle in 3-D.
fn skew_tri() -> [[f64; 3]; 3] {
    [[0.3, -0.2, 0.1], [2.1, 0.4, 0.7], [0.9, 1.7, -0.4]]
}

// ---------------- element level ----------------

#[test]
fn dkt_reproduces_constant_curvature_exactly() {
    // Analytic: w = a x² + b xy + c y² + d x + e y + f has κ = (-2a, -2c, -2b) everywhere;
    // DKT passes the patch test (Batoz et al. 1980), so nodal (w, w,y, -w,x) give exact κ.
    let g = tri3([[0.0, 0.0, 0.0], [1.7, 0.0, 0.0], [0.4, 1.3, 0.0]]);
    let (a, b, c, d, e, f) = (0.7, -0.4, 1.1, 0.3, -0.2, 0.05);
    let mut u = [0.0; 9];
    for (n, [x, y]) in g.xy.iter().enumerate() {
        let (x, y) = (*x, *y);
        u[3 * n] = a * x * x + b * x * y + c * y * y + d * x + e * y + f;
        u[3 * n + 1] = b * x + 2.0 * c * y + e; // θx = w,y
        u[3 * n + 2] = -(2.0 * a * x + b * y + d); // θy = -w,x
    }
    for (xi, eta) in [(0.2, 0.1), (0.6, 0.3), (0.1, 0.8), (1.0 / 3.0, 1.0 / 3.0)] {
        let bm = dkt_b(&g, xi, eta);
        let k: Vec<f64> = (0..3)
            .map(|r| (0..9).map(|j| bm[(r, j)] * u[j]).sum())
            .collect();
        let exact = [-2.0 * a, -2.0 * c, -2.0 * b];
        for r in 0..3 {
            assert!((k[r] - exact[r]).abs() < 1e-12, "{k:?} vs {exact:?}");
        }
    }
}

#[test]
fn allman_reproduces_constant_strain_exactly_and_stabilisation_vanishes() {
    // Analytic linear field u = a0+a1x+a2y, v = b0+b1x+b2y, drilling θ = ω = (b1-a2)/2.
    let g = tri3([[0.0, 0.0, 0.0], [1.7, 0.0, 0.0], [0.4, 1.3, 0.0]]);
    let (a0, a1, a2, b0, b1, b2) = (0.1, 0.3, -0.7, -0.2, 0.5, 0.9);
    let mut d = [0.0; 9];
    for (n, [x, y]) in g.xy.iter().enumerate() {
        d[3 * n] = a0 + a1 * x + a2 * y;
        d[3 * n + 1] = b0 + b1 * x + b2 * y;
        d[3 * n + 2] = 0.5 * (b1 - a2);
    }
    for l in [[0.2, 0.3, 0.5], [0.6, 0.3, 0.1], [1.0 / 3.0; 3]] {
        let b = allman_b(&g, l);
        for (r, ex) in [a1, b2, a2 + b1].iter().enumerate() {
            let s: f64 = (0..9).map(|j| b[(r, j)] * d[j]).sum();
            assert!((s - ex).abs() < 1e-12);
        }
    }
    // Energy of the pure stabilisation part for this field is zero: K(α) d is independent of α.
    let k1 = allman_k(&g, 1.0, 0.25, 1.0, 1e-3);
    let k2 = allman_k(&g, 1.0, 0.25, 1.0, 10.0);
    for i in 0..9 {
        let f1: f64 = (0..9).map(|j| k1[(i, j)] * d[j]).sum();
        let f2: f64 = (0..9).map(|j| k2[(i, j)] * d[j]).sum();
        assert!((f1 - f2).abs() < 1e-12);
    }
}

#[test]
fn free_element_has_exactly_six_zero_energy_modes() {
    // Rigid-body motions (3 translations + 3 rotations) must be the only zero-energy modes.
    let g = tri3(skew_tri());
    let k = shell_k_global(&g, 2.0e10, 0.2, 0.1, 1e-3);
    let m = Mat::<f64>::from_fn(18, 18, |i, j| k[(i, j)]);
    let ev = m.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
    let max = ev.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
    let zeros = ev.iter().filter(|v| v.abs() < 1e-9 * max).count();
    assert_eq!(zeros, 6, "{ev:?}");
    assert!(ev.iter().all(|&v| v > -1e-9 * max));
    // Explicit rigid rotation about an arbitrary axis gives zero force.
    let p = skew_tri();
    let w = [0.3, -0.5, 0.8];
    let mut u = [0.0; 18];
    for n in 0..3 {
        let r = cross(w, p[n]);
        u[6 * n..6 * n + 3].copy_from_slice(&r);
        u[6 * n + 3..6 * n + 6].copy_from_slice(&w);
    }
    for row in k.row_iter() {
        let f: f64 = (0..18).map(|j| row[j] * u[j]).sum();
        assert!(f.abs() < 1e-9 * max);
    }
}

// ---------------- patch tests on an irregular patch ----------------

/// Irregular patch in a tilted plane: boundary nodes prescribed by an exact field, interior
/// nodes solved from the assembled element matrices (classical displacement patch test), on
/// the patch's ten triangles or (`quads`) its five quadrilaterals as the flat or the curved
/// quad (directors the plane's normal) (MacNeal & Harder 1985, Fig. 2).
fn patch_test(
    field: impl Fn([f64; 2]) -> [f64; 6],
    quads: Option<QuadElement>,
) -> (Vec<[f64; 6]>, Vec<[f64; 6]>) {
    // plane frame: origin o, axes ex, ey (orthonormal), normal ez
    let ex = [0.6, 0.8, 0.0];
    let ez0 = [0.0, 0.3, 1.0];
    let ez = {
        let n = norm(ez0);
        let c = cross(ex, ez0);
        let _ = n;
        let ey = c; // not normalised yet
        let ny = norm(ey);
        let ey = [ey[0] / ny, ey[1] / ny, ey[2] / ny];
        cross(ey, ex)
    };
    let ey = cross(ez, ex);
    let o = [1.0, -2.0, 0.5];
    let p2 = [
        [0.0, 0.0],
        [2.0, 0.0],
        [2.0, 3.0],
        [0.0, 3.0],
        [0.4, 0.5],
        [1.4, 0.6],
        [1.5, 2.0],
        [0.3, 2.2],
    ];
    let tris: [[usize; 3]; 10] = [
        [0, 1, 5],
        [0, 5, 4],
        [1, 2, 6],
        [1, 6, 5],
        [2, 3, 7],
        [2, 7, 6],
        [3, 0, 4],
        [3, 4, 7],
        [4, 5, 6],
        [4, 6, 7],
    ];
    let to3 = |q: [f64; 2]| {
        [
            o[0] + q[0] * ex[0] + q[1] * ey[0],
            o[1] + q[0] * ex[1] + q[1] * ey[1],
            o[2] + q[0] * ex[2] + q[1] * ey[2],
        ]
    };
    let nn = p2.len();
    let mut k = vec![vec![0.0; nn * 6]; nn * 6];
    let quad_elements: [[usize; 4]; 5] = [
        [0, 1, 5, 4],
        [1, 2, 6, 5],
        [2, 3, 7, 6],
        [3, 0, 4, 7],
        [4, 5, 6, 7],
    ];
    for q in quad_elements.iter().filter(|_| quads.is_some()) {
        let corners = q.map(|v| to3(p2[v]));
        let mut g = super::element_quad::local_quad(corners).unwrap();
        if quads == Some(QuadElement::Curved) {
            let n = nalgebra::Vector3::from(ez);
            g.curved = Some(super::element_quad_curved::curved_quad(corners, [n; 4]));
        }
        let ke = super::element_quad::quad_k_global(&g, 3.0e10, 0.25, 0.2, 1e-3);
        for a in 0..4 {
            for b in 0..4 {
                for i in 0..6 {
                    for j in 0..6 {
                        k[q[a] * 6 + i][q[b] * 6 + j] += ke[(a * 6 + i, b * 6 + j)];
                    }
                }
            }
        }
    }
    for t in tris.iter().filter(|_| quads.is_none()) {
        let g = tri3([to3(p2[t[0]]), to3(p2[t[1]]), to3(p2[t[2]])]);
        let ke = shell_k_global(&g, 3.0e10, 0.25, 0.2, 1e-3);
        for a in 0..3 {
            for b in 0..3 {
                for i in 0..6 {
                    for j in 0..6 {
                        k[t[a] * 6 + i][t[b] * 6 + j] += ke[(a * 6 + i, b * 6 + j)];
                    }
                }
            }
        }
    }
    // exact field in plane coordinates -> global dofs
    let glob = |q: [f64; 2]| {
        let l = field(q);
        let mut g = [0.0; 6];
        for c in 0..3 {
            g[c] = l[0] * ex[c] + l[1] * ey[c] + l[2] * ez[c];
            g[3 + c] = l[3] * ex[c] + l[4] * ey[c] + l[5] * ez[c];
        }
        g
    };
    let exact: Vec<[f64; 6]> = p2.iter().map(|&q| glob(q)).collect();
    let (bnd, int) = ((0..4).collect::<Vec<_>>(), (4..8).collect::<Vec<_>>());
    let ni = int.len() * 6;
    let kii = Mat::<f64>::from_fn(ni, ni, |r, c| {
        k[int[r / 6] * 6 + r % 6][int[c / 6] * 6 + c % 6]
    });
    let rhs = Mat::<f64>::from_fn(ni, 1, |r, _| {
        let mut s = 0.0;
        for &b in &bnd {
            for j in 0..6 {
                s -= k[int[r / 6] * 6 + r % 6][b * 6 + j] * exact[b][j];
            }
        }
        s
    });
    let sol = kii.partial_piv_lu().solve(&rhs);
    let got: Vec<[f64; 6]> = (0..int.len())
        .map(|n| std::array::from_fn(|j| sol[(n * 6 + j, 0)]))
        .collect();
    (got, int.iter().map(|&i| exact[i]).collect())
}

#[test]
fn membrane_patch_test_irregular_tilted_patch() {
    // Constant strain εx = 1e-3, εy = -4e-4, γ = 6e-4 with rigid rotation; drilling θ = ω.
    let (a1, a2, b1, b2) = (1e-3, 2e-4, 4e-4, -4e-4);
    for quads in [None, Some(QuadElement::Flat), Some(QuadElement::Curved)] {
        let (got, exact) = patch_test(
            |[x, y]| {
                [
                    a1 * x + a2 * y,
                    b1 * x + b2 * y,
                    0.0,
                    0.0,
                    0.0,
                    0.5 * (b1 - a2),
                ]
            },
            quads,
        );
        for (g, e) in got.iter().zip(&exact) {
            for j in 0..6 {
                assert!(
                    (g[j] - e[j]).abs() < 1e-12,
                    "quads {quads:?}: {g:?} vs {e:?}"
                );
            }
        }
    }
}

#[test]
fn bending_patch_test_irregular_tilted_patch() {
    // w = a x² + b xy + c y²: constant curvature; θx = w,y, θy = -w,x (analytic).
    let (a, b, c) = (1e-3, -5e-4, 2e-3);
    for quads in [None, Some(QuadElement::Flat), Some(QuadElement::Curved)] {
        let (got, exact) = patch_test(
            |[x, y]| {
                [
                    0.0,
                    0.0,
                    a * x * x + b * x * y + c * y * y,
                    b * x + 2.0 * c * y,
                    -(2.0 * a * x + b * y),
                    0.0,
                ]
            },
            quads,
        );
        for (g, e) in got.iter().zip(&exact) {
            for j in 0..6 {
                assert!(
                    (g[j] - e[j]).abs() < 1e-11,
                    "quads {quads:?}: {g:?} vs {e:?}"
                );
            }
        }
    }
}

// ---------------- helpers for global runs ----------------

pub(super) fn run(
    mesh: &MeshData,
    t: f64,
    mat: Material,
    loads: &Loads,
    alpha: f64,
) -> ShellResults {
    run_quads(mesh, t, mat, loads, alpha, QuadElement::default())
}

/// A mesh's analysis with its quads as `quad_element` (drilling `alpha`).
pub(super) fn run_quads(
    mesh: &MeshData,
    t: f64,
    material: Material,
    loads: &Loads,
    alpha: f64,
    quad_element: QuadElement,
) -> ShellResults {
    let model = ShellModel {
        nodes: &mesh.nodes,
        triangles: &mesh.triangles,
        quads: &mesh.quads,
        supports: &mesh.supports,
        thickness_m: t,
        material,
        loads,
        rigid_footings: &[],
        bearings: &[],
    };
    let options = SolverOptions {
        drilling_alpha: alpha,
        quad_element,
        ..Default::default()
    };
    solve_assembled(&assemble(&model, &options).unwrap()).unwrap()
}

pub(super) fn mat(e: f64, nu: f64) -> Material {
    Material {
        youngs_modulus_pa: e,
        poisson_ratio: nu,
        density_kg_m3: 0.0,
    }
}

/// Reactions + applied loads = 0 to 1e-9 relative; moment scale = force scale x model size.
pub(super) fn assert_equilibrium(r: &ShellResults, nodes: &[[f64; 3]]) {
    let fs = r.applied_load_sum[..3]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let size = nodes.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    for k in 0..6 {
        let scale = if k < 3 { fs } else { fs * size };
        let s = r.reaction_sum[k] + r.applied_load_sum[k];
        assert!(s.abs() <= 1e-9 * scale, "component {k}: {s} vs {scale}");
    }
}

fn scordelis(n: usize, alpha: f64) -> (f64, ShellResults) {
    let (mesh, mid) = scordelis_lo(n);
    let r = run(
        &mesh,
        SCORDELIS_LO_THICKNESS,
        SCORDELIS_LO_MATERIAL,
        &scordelis_lo_loads(),
        alpha,
    );
    assert_equilibrium(&r, &mesh.nodes);
    (-r.displacements[mid as usize][2], r)
}

// ---------------- published benchmarks ----------------

#[test]
fn scordelis_lo_roof_converges() {
    // MacNeal & Harder (1985): vertical displacement at mid free edge 0.3024.
    let mut vals = Vec::new();
    for n in [4, 8, 16, 32] {
        let (w, _) = scordelis(n, 1e-3);
        vals.push(w);
    }
    eprintln!("scordelis 4/8/16/32: {vals:?}");
    assert!((vals[2] - 0.3024).abs() / 0.3024 < 0.02, "{vals:?}");
    assert!((vals[3] - 0.3024).abs() / 0.3024 < 0.01, "{vals:?}");
    // Kirchhoff-Love (no transverse shear) converged value 0.3006 (Kiendl et al. 2009, CMAME
    // 198:3902): DKT has no shear flexibility, so 32x32 must be within 0.3 % of it.
    assert!((vals[3] - 0.3006).abs() / 0.3006 < 0.003, "{vals:?}");
    // CalculiX S8R peer (scordelis_ccx.py) at 32: 0.30195 -> within 1 %.
    assert!((vals[3] - 0.30195).abs() / 0.30195 < 0.01, "{vals:?}");
}

#[test]
fn scordelis_lo_drilling_stabilisation_insensitive() {
    // Results must not depend on the drilling penalty α over four decades (16x16 mesh).
    let (w0, _) = scordelis(16, 1e-3);
    for alpha in [1e-5, 1e-4, 1e-2, 1e-1] {
        let (w, _) = scordelis(16, alpha);
        eprintln!("alpha {alpha}: {w} (ref alpha 1e-3: {w0})");
        assert!((w - w0).abs() / w0 < 1e-3, "alpha {alpha}: {w} vs {w0}");
    }
}

#[test]
fn pinched_cylinder_with_diaphragms() {
    // MacNeal & Harder (1985): radial displacement under the load 1.8248e-5 (P = 1).
    let mut out = Vec::new();
    for n in [16usize, 32, 48] {
        let (mesh, load) = pinched_cylinder(n);
        let loads = Loads {
            point_loads: vec![(load, [0.0, 0.0, -0.25])],
            ..Default::default()
        };
        let r = run(&mesh, 3.0, mat(3e6, 0.3), &loads, 1e-3);
        assert_equilibrium(&r, &mesh.nodes);
        out.push(-r.displacements[load as usize][2]);
    }
    eprintln!("pinched cylinder 16/32/48: {out:?}");
    // Converges from above (flat facets, point load): +1.6 % at 16, +1.2 % at 32, +0.8 % at 48.
    for w in &out {
        assert!((w - 1.8248e-5).abs() / 1.8248e-5 < 0.02, "{out:?}");
    }
    assert!(out[2] < out[1] && out[1] < out[0]);
}

#[test]
fn pinched_hemisphere_with_hole() {
    // MacNeal & Harder (1985): 0.094 at the load point (quarter model loads of 1).
    let mut out = Vec::new();
    for n in [8usize, 16, 32] {
        let (mesh, a, b) = pinched_hemisphere(n);
        let loads = Loads {
            point_loads: vec![(a, [1.0, 0.0, 0.0]), (b, [0.0, -1.0, 0.0])],
            ..Default::default()
        };
        let r = run(&mesh, 0.04, mat(6.825e7, 0.3), &loads, 1e-3);
        assert_equilibrium(&r, &mesh.nodes);
        let ua = r.displacements[a as usize][0];
        let ub = -r.displacements[b as usize][1];
        // symmetric loading: both load points move by the same amount
        eprintln!("hemisphere n {n}: {ua} {ub}");
        assert!((ua - ub).abs() < 0.05 * ua.abs());
        out.push(ua);
    }
    eprintln!("hemisphere 8/16/32: {out:?}");
    // membrane locking of flat facets: 8x8 is far too stiff; 32x32 within 2 % of 0.094 and
    // 1 % of 0.0924 (64x64 gives 0.0934, not run here for time)
    assert!((out[2] - 0.094).abs() / 0.094 < 0.02, "{out:?}");
    assert!((out[2] - 0.0924).abs() / 0.0924 < 0.01, "{out:?}");
    assert!(out[0] < out[1] && out[1] < out[2]);
}

pub(super) fn plate_d(e: f64, t: f64, nu: f64) -> f64 {
    e * t * t * t / (12.0 * (1.0 - nu * nu))
}

#[test]
fn square_plates_timoshenko() {
    // Timoshenko & Woinowsky-Krieger (1959), Tables 8 and 35 (ν = 0.3):
    // SS: w = 0.00406235 q a^4/D, Mx = My = 0.047886 q a² at the centre; clamped: 0.0012653.
    let (a, t, e, nu, q) = (4.0, 0.05, 30e9, 0.3, 5000.0);
    let d = plate_d(e, t, nu);
    let loads = Loads {
        area_load_pa: q,
        ..Default::default()
    };
    let (mesh, c) = square_plate(24, a, false);
    let r = run(&mesh, t, mat(e, nu), &loads, 1e-3);
    assert_equilibrium(&r, &mesh.nodes);
    let w = -r.displacements[c as usize][2];
    let w_ref = 0.00406235 * q * a.powi(4) / d;
    eprintln!("SS plate w {w} ref {w_ref}");
    assert!((w - w_ref).abs() / w_ref < 0.01);
    // centre moments: average over elements touching the centre node
    let m_ref = 0.047886 * q * a * a;
    let touching: Vec<usize> = mesh
        .triangles
        .iter()
        .enumerate()
        .filter(|(_, t)| t.contains(&c))
        .map(|(i, _)| i)
        .collect();
    let nt = touching.len() as f64;
    let mut mx = 0.0;
    let mut my = 0.0;
    let mut vm_top = 0.0;
    let mut vm_bot = 0.0;
    for &i in &touching {
        // element frames of a flat plate: e3 = ±z; moments are frame-invariant for Mx+My
        let er = &r.elements[i];
        mx += er.moments_nm_per_m[0] / nt;
        my += er.moments_nm_per_m[1] / nt;
        vm_top += er.von_mises_pa[0] / nt;
        vm_bot += er.von_mises_pa[2] / nt;
        // mid-surface stress is ~0 (no membrane action in a flat plate under lateral load)
        assert!(er.von_mises_pa[1] < 1e-6 * er.von_mises_pa[0]);
    }
    eprintln!("SS plate M {mx} {my} ref {m_ref}; vm {vm_top} {vm_bot}");
    // sign: sagging (w down, κ = -w,xx > 0 for the upward normal) -> positive M
    let s = mx.signum();
    assert!((s * mx - m_ref).abs() / m_ref < 0.03);
    assert!((s * my - m_ref).abs() / m_ref < 0.03);
    // von Mises at the centre: σx = σy = 6M/t², τ = 0 -> σ_vm = 6M/t² (analytic)
    let vm_ref = 6.0 * m_ref / (t * t);
    assert!((vm_top - vm_ref).abs() / vm_ref < 0.03);
    assert!((vm_bot - vm_ref).abs() / vm_ref < 0.03);

    let (mesh, c) = square_plate(24, a, true);
    let r = run(&mesh, t, mat(e, nu), &loads, 1e-3);
    assert_equilibrium(&r, &mesh.nodes);
    let w = -r.displacements[c as usize][2];
    let w_ref = 0.0012653 * q * a.powi(4) / d;
    eprintln!("clamped plate w {w} ref {w_ref}");
    assert!((w - w_ref).abs() / w_ref < 0.015);
}

#[test]
fn self_weight_equals_equivalent_area_load() {
    // ρ g t = 90 must give exactly the same loads as area_load_pa = 90 (definition).
    let (mesh, mid) = scordelis_lo(8);
    let rho = 90.0 / (GRAVITY_M_S2 * 0.25);
    let m = Material {
        density_kg_m3: rho,
        ..SCORDELIS_LO_MATERIAL
    };
    let r1 = run(
        &mesh,
        SCORDELIS_LO_THICKNESS,
        m,
        &Loads {
            self_weight: true,
            ..Default::default()
        },
        1e-3,
    );
    let (w2, _) = scordelis(8, 1e-3);
    let w1 = -r1.displacements[mid as usize][2];
    assert!((w1 - w2).abs() < 1e-12 * w2);
    // total vertical reaction = weight = 90 * arc area (R φ L/2 = 25 * 0.6981 * 25) analytic
    // up to the chordal facet area (8 facets on 40°: area ratio sin(θ/2)/(θ/2))
    let h = 40f64.to_radians() / 8.0;
    let area = 25.0 * 40f64.to_radians() * 25.0 * (h / 2.0).sin() / (h / 2.0);
    assert!((r1.reaction_sum[2] - 90.0 * area).abs() < 1e-9 * 90.0 * area);
}

#[test]
fn strain_energy_equals_half_work_of_loads() {
    // Clapeyron: U = ½ fᵀu for linear elasticity with zero prescribed displacements.
    let (mesh, mid) = scordelis_lo(8);
    let (_, r) = scordelis(8, 1e-3);
    let _ = mid;
    let mut work = 0.0;
    let mut area = vec![0.0; mesh.nodes.len()];
    for t in &mesh.triangles {
        let g = tri3([
            mesh.nodes[t[0] as usize],
            mesh.nodes[t[1] as usize],
            mesh.nodes[t[2] as usize],
        ]);
        for &v in t {
            area[v as usize] += g.area_m2 / 3.0;
        }
    }
    for (i, d) in r.displacements.iter().enumerate() {
        work += 0.5 * (-90.0 * area[i]) * d[2];
    }
    assert!(
        (r.strain_energy_j - work).abs() < 1e-9 * work,
        "{} {work}",
        r.strain_energy_j
    );
}

#[test]
fn extreme_thickness_and_modulus() {
    // SS plate, analytic Kirchhoff solution w = 0.00406235 q a^4 / D (Timoshenko) for
    // t = 1 mm .. 1 m and E = 1e3 .. 1e12 Pa (DKT is shear-rigid, so even a/t = 10 matches).
    let (a, nu, q) = (10.0, 0.3, 1000.0);
    let (mesh, c) = square_plate(12, a, false);
    let loads = Loads {
        area_load_pa: q,
        ..Default::default()
    };
    for &t in &[1e-3, 1e-2, 0.1, 1.0] {
        for &e in &[1e3, 1e6, 1e9, 1e12] {
            let r = run(&mesh, t, mat(e, nu), &loads, 1e-3);
            let w = -r.displacements[c as usize][2];
            let w_ref = 0.00406235 * q * a.powi(4) / plate_d(e, t, nu);
            assert!(
                w.is_finite() && (w - w_ref).abs() / w_ref < 0.02,
                "t {t} E {e}: {w} {w_ref}"
            );
            assert_equilibrium(&r, &mesh.nodes);
        }
    }
}

#[test]
fn almost_flat_shell_matches_flat_plate() {
    // A 1e-7 rise "shell" (all elements nearly coplanar, no rz supports): drilling dofs must
    // be stable and the answer the flat plate's Timoshenko value (analytic limit).
    let (a, t, e, nu, q) = (4.0, 0.05, 30e9, 0.3, 5000.0);
    let (mut mesh, c) = square_plate(16, a, false);
    for p in mesh.nodes.iter_mut() {
        p[2] = 1e-7 * (p[0] * (a - p[0]) + p[1] * (a - p[1]));
    }
    let loads = Loads {
        area_load_pa: q,
        ..Default::default()
    };
    let r = run(&mesh, t, mat(e, nu), &loads, 1e-3);
    let w = -r.displacements[c as usize][2];
    let w_ref = 0.00406235 * q * a.powi(4) / plate_d(e, t, nu);
    assert!((w - w_ref).abs() / w_ref < 0.01, "{w} {w_ref}");
    assert!(r.displacements.iter().flatten().all(|v| v.is_finite()));
}

#[test]
fn single_triangle_pinned_at_corners() {
    // All load goes straight into the supports: u = 0 and reactions = -loads (statics).
    let nodes = [[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.0, 2.0, 1.0]];
    let tris = [[0u32, 1, 2]];
    let sup: Vec<(u32, [bool; 6])> = (0..3)
        .map(|i| (i, [true, true, true, false, false, false]))
        .collect();
    let loads = Loads {
        self_weight: true,
        area_load_pa: 100.0,
        ..Default::default()
    };
    let m = Material::c30_37();
    let model = ShellModel {
        nodes: &nodes,
        triangles: &tris,
        quads: &[],
        supports: &sup,
        thickness_m: 0.1,
        material: m,
        loads: &loads,
        rigid_footings: &[],
        bearings: &[],
    };
    let r = analyze_shell(&model, &SolverOptions::default()).unwrap();
    assert!(r.max_displacement_m == 0.0);
    let area = 0.5 * norm(cross([3.0, 0.0, 0.0], [0.0, 2.0, 1.0]));
    let total = (100.0 + 2500.0 * GRAVITY_M_S2 * 0.1) * area;
    assert!((r.reaction_sum[2] - total).abs() < 1e-12 * total);
    assert!(r.von_mises_max_pa.0 == 0.0);
}

#[test]
fn mechanism_is_reported_with_directions_and_vertices() {
    // Plate supported only vertically: x, y translations and rotation about z are free.
    let (mut mesh, _) = square_plate(4, 1.0, false);
    mesh.supports
        .iter_mut()
        .for_each(|s| s.1 = [false, false, s.1[2], false, false, false]);
    let loads = Loads {
        area_load_pa: 1.0,
        ..Default::default()
    };
    let model = ShellModel {
        nodes: &mesh.nodes,
        triangles: &mesh.triangles,
        quads: &[],
        supports: &mesh.supports,
        thickness_m: 0.01,
        material: mat(1e9, 0.3),
        loads: &loads,
        rigid_footings: &[],
        bearings: &[],
    };
    match analyze_shell(&model, &SolverOptions::default()) {
        Err(FeError::Mechanism {
            directions,
            vertex_count,
            vertices,
        }) => {
            assert_eq!(vertex_count, 25);
            assert!(!vertices.is_empty());
            assert_eq!(directions.matches(" and ").count(), 2, "{directions}");
            assert!(
                directions.contains("rotation about axis (0.000, 0.000, 1.000)")
                    || directions.contains("rotation about axis (0.000, 0.000, -1.000)"),
                "{directions}"
            );
        }
        other => panic!("expected mechanism, got {other:?}"),
    }
    // A second, unsupported mesh part is named too.
    let mut nodes = mesh.nodes.clone();
    nodes.extend([[5.0, 0.0, 0.0], [6.0, 0.0, 0.0], [5.0, 1.0, 0.0]]);
    let mut tris = mesh.triangles.clone();
    tris.push([25, 26, 27]);
    let (m2, _) = square_plate(4, 1.0, false);
    let model = ShellModel {
        nodes: &nodes,
        triangles: &tris,
        quads: &[],
        supports: &m2.supports,
        thickness_m: 0.01,
        material: mat(1e9, 0.3),
        loads: &loads,
        rigid_footings: &[],
        bearings: &[],
    };
    match analyze_shell(&model, &SolverOptions::default()) {
        Err(FeError::Mechanism { vertices, .. }) => assert_eq!(vertices, vec![25, 26, 27]),
        other => panic!("expected mechanism, got {other:?}"),
    }
}

#[test]
fn bad_inputs_give_errors_not_nan() {
    let (mesh, _) = square_plate(2, 1.0, false);
    let loads = Loads::default();
    let base = ShellModel {
        nodes: &mesh.nodes,
        triangles: &mesh.triangles,
        quads: &[],
        supports: &mesh.supports,
        thickness_m: 0.01,
        material: mat(1e9, 0.3),
        loads: &loads,
        rigid_footings: &[],
        bearings: &[],
    };
    let o = SolverOptions::default();
    assert!(matches!(
        analyze_shell(
            &ShellModel {
                thickness_m: 0.0,
                ..base
            },
            &o
        ),
        Err(FeError::InvalidThickness { .. })
    ));
    assert!(matches!(
        analyze_shell(
            &ShellModel {
                thickness_m: f64::NAN,
                ..base
            },
            &o
        ),
        Err(FeError::InvalidThickness { .. })
    ));
    assert!(matches!(
        analyze_shell(
            &ShellModel {
                material: mat(-1.0, 0.3),
                ..base
            },
            &o
        ),
        Err(FeError::InvalidMaterial {
            parameter: "youngs_modulus_pa",
            ..
        })
    ));
    assert!(matches!(
        analyze_shell(
            &ShellModel {
                material: mat(1.0, 0.5),
                ..base
            },
            &o
        ),
        Err(FeError::InvalidMaterial {
            parameter: "poisson_ratio",
            ..
        })
    ));
    let tris = [[0u32, 1, 99]];
    assert!(matches!(
        analyze_shell(
            &ShellModel {
                triangles: &tris,
                ..base
            },
            &o
        ),
        Err(FeError::TriangleNodeOutOfRange {
            triangle: 0,
            node: 99,
            ..
        })
    ));
    let tris = [[0u32, 1, 2]]; // collinear nodes on the bottom edge
    assert!(matches!(
        analyze_shell(
            &ShellModel {
                triangles: &tris,
                ..base
            },
            &o
        ),
        Err(FeError::DegenerateTriangle { triangle: 0, .. })
    ));
    let mut nodes = mesh.nodes.clone();
    nodes[3][1] = f64::INFINITY;
    assert!(matches!(
        analyze_shell(
            &ShellModel {
                nodes: &nodes,
                ..base
            },
            &o
        ),
        Err(FeError::NonFiniteNode { index: 3, .. })
    ));
    let l2 = Loads {
        point_loads: vec![(0, [f64::NAN, 0.0, 0.0])],
        ..Default::default()
    };
    assert!(matches!(
        analyze_shell(&ShellModel { loads: &l2, ..base }, &o),
        Err(FeError::NonFiniteLoad { .. })
    ));
    assert!(matches!(
        analyze_shell(
            &base,
            &SolverOptions {
                drilling_alpha: 0.0,
                ..Default::default()
            }
        ),
        Err(FeError::InvalidDrillingAlpha { .. })
    ));
    // unused node: reported, zero displacement; a load on it is an error
    let mut nodes = mesh.nodes.clone();
    nodes.push([9.0, 9.0, 9.0]);
    let l3 = Loads {
        area_load_pa: 1.0,
        ..Default::default()
    };
    let r = analyze_shell(
        &ShellModel {
            nodes: &nodes,
            loads: &l3,
            ..base
        },
        &o,
    )
    .unwrap();
    assert_eq!(r.unused_nodes, vec![9]);
    assert_eq!(r.displacements[9], [0.0; 6]);
    let l4 = Loads {
        point_loads: vec![(9, [0.0, 0.0, 1.0])],
        ..Default::default()
    };
    assert!(matches!(
        analyze_shell(
            &ShellModel {
                nodes: &nodes,
                loads: &l4,
                ..base
            },
            &o
        ),
        Err(FeError::PointLoadNode {
            index: 0,
            node: 9,
            ..
        })
    ));
}

#[test]
fn material_presets_match_codes() {
    // ACI 318-19 19.2.2.1: Ec = 57000 sqrt(4000) psi = 3.605e6 psi = 24.86 GPa.
    let c = Material::concrete_4000psi();
    assert!((c.youngs_modulus_pa - 24.86e9).abs() < 0.01e9);
    assert_eq!((c.poisson_ratio, c.density_kg_m3), (0.2, 2400.0));
    // EN 1992-1-1 Table 3.1: C30/37 Ecm = 33 GPa.
    let c = Material::c30_37();
    assert_eq!(
        (c.youngs_modulus_pa, c.poisson_ratio, c.density_kg_m3),
        (33e9, 0.2, 2500.0)
    );
}

#[test]
fn deterministic_across_thread_counts() {
    // Same inputs, same bits with 1 and 2 rayon threads, on triangles and on the same grid's quads.
    let triangles = doubly_curved_shell(24, 20.0, 3.0);
    let quads = triangles.clone().with_grid_quads(24, 24);
    let loads = Loads {
        self_weight: true,
        point_loads: vec![(300, [1e3, -2e3, -5e3])],
        ..Default::default()
    };
    let cases = [
        (triangles, QuadElement::Flat),
        (quads.clone(), QuadElement::Flat),
        (quads, QuadElement::Curved),
    ];
    for (mesh, qe) in cases {
        let (a, b) =
            on_one_and_two_threads(|| run_quads(&mesh, 0.08, Material::c30_37(), &loads, 1e-3, qe));
        assert_eq!(a, b);
        assert_equilibrium(&a, &mesh.nodes);
    }
}

#[test]
fn memory_limit_refuses_before_allocating() {
    let (mesh, _) = scordelis_lo(16);
    let loads = scordelis_lo_loads();
    let model = scordelis_lo_model(&mesh, &loads);
    let sys = assemble(&model, &SolverOptions::default()).unwrap();
    // The estimate covers what the system holds: 16 bytes per stored entry at least.
    assert!(sys.assembled_bytes >= 16.0 * sys.nonzeros() as f64);
    let limited = |bytes: f64| SolverOptions {
        memory_limit_bytes: Some(bytes),
        ..Default::default()
    };
    match analyze_shell(&model, &limited(1e3)) {
        Err(FeError::MemoryLimit {
            stage, free_dofs, ..
        }) => {
            assert_eq!(stage, "assembly");
            assert_eq!(free_dofs, sys.free_dofs());
        }
        other => panic!("expected a memory error, got {other:?}"),
    }
    // Enough for the system, not for its factor.
    match analyze_shell(&model, &limited(sys.assembled_bytes * 1.001)) {
        Err(FeError::MemoryLimit { stage, .. }) => assert_eq!(stage, "factorisation"),
        other => panic!("expected a memory error, got {other:?}"),
    }
    assert!(analyze_shell(&model, &limited(1e9)).is_ok());
    assert!(matches!(
        analyze_shell(&model, &limited(f64::NAN)),
        Err(FeError::InvalidMemoryLimit { .. })
    ));
}

#[test]
fn dual_cell_areas_partition_the_triangle() {
    // Right isosceles triangle: circumcentre at the hypotenuse midpoint, so the right-angle
    // vertex's Voronoi part is A/2 and the others A/4 (Meyer et al. 2003); an equilateral
    // triangle gives A/3 each; an obtuse one A/2 at the obtuse vertex.
    let right = tri3([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let a = super::assemble::dual_cell_areas(&right);
    for (got, want) in a.iter().zip([0.25, 0.125, 0.125]) {
        assert!((got - want).abs() < 1e-15, "{a:?}");
    }
    let h = 3f64.sqrt() / 2.0;
    let equi = tri3([[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.5, h, 1.0]]);
    for got in super::assemble::dual_cell_areas(&equi) {
        assert!((got - equi.area_m2 / 3.0).abs() < 1e-15);
    }
    let obtuse = tri3([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 0.2, 0.3]]);
    let a = super::assemble::dual_cell_areas(&obtuse);
    assert!((a[2] - obtuse.area_m2 / 2.0).abs() < 1e-15, "{a:?}");
    assert!((a.iter().sum::<f64>() - obtuse.area_m2).abs() < 1e-15);
    // An irregular acute triangle: the parts sum to the area.
    let g = tri3([[0.1, 0.0, 0.0], [1.3, 0.2, 0.4], [0.5, 1.1, -0.2]]);
    let a = super::assemble::dual_cell_areas(&g);
    assert!(a.iter().all(|&v| v > 0.0));
    assert!((a.iter().sum::<f64>() - g.area_m2).abs() < 1e-14 * g.area_m2);
}

/// Apex deflection of `models::shallow_dome` (R 20 m, 20° cap, t 0.05 m, E 30 GPa, ν 0.2,
/// 2500 kg/m³, self-weight, pinned rim).
fn dome_apex(n: usize, lumping: LoadLumping) -> f64 {
    dome_apex_split(n, QuadSplit::Alternating, lumping)
}

fn dome_apex_split(n: usize, split: QuadSplit, lumping: LoadLumping) -> f64 {
    let (mesh, apex) = shallow_dome_split(n, split);
    dome_apex_of(&mesh, apex, lumping)
}

/// Apex deflection of a mesh of the shallow dome (material, thickness and supports of
/// `models::shallow_dome`), equilibrium checked.
pub(super) fn dome_apex_of(mesh: &MeshData, apex: u32, lumping: LoadLumping) -> f64 {
    let loads = self_weight();
    let model = mesh.model(SHALLOW_DOME_THICKNESS_M, SHALLOW_DOME_MATERIAL, &loads);
    let options = SolverOptions {
        load_lumping: lumping,
        ..Default::default()
    };
    let r = analyze_shell(&model, &options).unwrap();
    assert_equilibrium(&r, &mesh.nodes);
    -r.displacements[apex as usize][2]
}

#[test]
fn union_jack_dome_apex_with_dual_cell_loads() {
    // Reference: CalculiX 2.20, S8R on the O-grid of benches/peers/dome_calculix.py with
    // m = 16 (1280 elements): 1.562710e-4 m (m = 8 gives 1.562647e-4, 0.004 % less).
    let reference = 1.562710e-4;
    let err = |w: f64| (w - reference) / reference;
    let dual_16 = err(dome_apex(16, LoadLumping::DualCell));
    let third_16 = err(dome_apex(16, LoadLumping::ThirdArea));
    // The apex has 8 triangles: A/3 lumping loads it with 4/3 of its dual cell, which the
    // membrane cannot carry there; the dual-cell share more than halves the error.
    assert!(dual_16.abs() < 0.5 * third_16.abs(), "{dual_16} {third_16}");
    let dual_32 = err(dome_apex(32, LoadLumping::DualCell));
    assert!(dual_32.abs() < 0.01, "{dual_32}");
}

/// Self-weight analysis of a doubly curved 10 m cap (t 0.1 m, C30/37, pinned edges).
fn cap(mesh: &MeshData) -> Result<ShellResults, FeError> {
    let loads = self_weight();
    let model = mesh.model(0.1, Material::c30_37(), &loads);
    analyze_shell(&model, &SolverOptions::default())
}

#[test]
fn needle_triangles_are_merged_and_match_the_mesh_without_them() {
    // An interior vertex of a doubly curved cap split in two, 1e-6 (and 1e-5, 1e-8) of an
    // element apart, with two needle triangles in the gap: without merging the short edge the
    // Cholesky factorisation fails at 1e-6. Merged, the analysis is that of the original mesh.
    let n = 8;
    let good = doubly_curved_shell(n, 10.0, 2.0);
    let r0 = cap(&good).unwrap();
    assert!(r0.collapsed_triangles.is_empty());
    let v = 4 * (n + 1) + 3;
    for ratio in [1e-5, 1e-6, 1e-8] {
        let (needle, [t1, t2]) = split_grid_vertex(&good, n, (3, 4), ratio);
        let r = cap(&needle).unwrap_or_else(|e| panic!("gap {ratio}: {e}"));
        let collapsed: Vec<u32> = r.collapsed_triangles.iter().map(|c| c.triangle).collect();
        assert_eq!(collapsed, vec![t1 as u32, t2 as u32], "gap {ratio}");
        let w = good.nodes.len();
        for c in &r.collapsed_triangles {
            assert_eq!(
                c.short_edge
                    .map(|k| k as usize)
                    .iter()
                    .filter(|&&k| k == v || k == w)
                    .count(),
                2
            );
            assert!(c.edge_ratio > 0.5 * ratio && c.edge_ratio < 2.0 * ratio);
        }
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        eprintln!(
            "gap {ratio}: max displacement {:.2e}, energy {:.2e}, max von Mises {:.2e} relative",
            rel(r.max_displacement_m, r0.max_displacement_m),
            rel(r.strain_energy_j, r0.strain_energy_j),
            rel(r.von_mises_max_pa.0, r0.von_mises_max_pa.0)
        );
        assert!(rel(r.max_displacement_m, r0.max_displacement_m) < 0.01);
        // the two halves of the split vertex move as the original vertex
        for k in 0..3 {
            let (a, b, o) = (
                r.displacements[v][k],
                r.displacements[w][k],
                r0.displacements[v][k],
            );
            assert_eq!(a, b);
            assert!((a - o).abs() < 0.01 * r0.max_displacement_m, "{a} {o}");
        }
        assert!(rel(r.strain_energy_j, r0.strain_energy_j) < 0.01);
        // the load of the needles' area (a gap-ratio fraction of an element's) comes on top
        assert!(rel(r.reaction_sum[2], r0.reaction_sum[2]) < ratio);
        assert_equilibrium(&r, &needle.nodes);
        assert_eq!(r.elements.len(), needle.triangles.len());
        assert!(r
            .elements
            .iter()
            .all(|e| e.von_mises_pa.iter().all(|s| s.is_finite())));
        assert!(rel(r.von_mises_max_pa.0, r0.von_mises_max_pa.0) < 0.01);
    }
    // A gap of a tenth of an element is a legitimate (if poor) triangle: not merged.
    let (coarse, _) = split_grid_vertex(&good, n, (3, 4), 0.1);
    assert!(cap(&coarse).unwrap().collapsed_triangles.is_empty());
}

#[test]
fn centre_split_dome_is_ahead_of_calculix_s4_on_the_same_quads() {
    // Reference as above (S8R O-grid, 1.562710e-4 m); CalculiX 2.20 S4 on the same n x n quads
    // (benches/peers/dome_calculix.py): 1.585971e-4 (+1.49 %) at 16, 1.566758e-4 (+0.26 %) at 32.
    let reference = 1.562710e-4;
    let err = |w: f64| (w - reference) / reference;
    for (n, s4) in [(16, 1.585971e-4), (32, 1.566758e-4)] {
        let centre = err(dome_apex_split(n, QuadSplit::Centre, LoadLumping::DualCell));
        assert!(
            centre.abs() < err(s4).abs(),
            "{n}: {centre} vs S4 {}",
            err(s4)
        );
    }
    // The shorter diagonals of the mapped grid all point at the apex or all away from it:
    // an irregular apex, like the union jack's.
    for n in [8, 16] {
        let (mesh, apex) = shallow_dome_split(n, QuadSplit::Shorter);
        let valence = mesh.triangles.iter().filter(|t| t.contains(&apex)).count();
        eprintln!("shorter diagonal, n {n}: apex valence {valence}");
        assert_ne!(valence, 6);
    }
}

/// `go` run on one thread and on two.
pub(super) fn on_one_and_two_threads<T: Send>(go: impl Fn() -> T + Send + Sync) -> (T, T) {
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    (pool(1).install(&go), pool(2).install(&go))
}
