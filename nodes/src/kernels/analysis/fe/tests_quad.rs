//! Verification of the MITC4 shell quad on whole models. Expected values: MacNeal & Harder
//! (1985) benchmarks, Timoshenko & Woinowsky-Krieger (1959) plates, CalculiX 2.20 on the same
//! meshes (`benches/peers/dome_calculix.py`). Element-level tests (rigid-body modes, patch
//! tests) are in `element_quad.rs` and the patch tests of `tests.rs`.
use super::models::*;
use super::tests::{assert_equilibrium, dome_apex_of, mat, plate_d, run, run_quads};
use super::*;

/// Mid free-edge deflection of the Scordelis-Lo roof on `n x n` quads.
fn scordelis_quads(n: usize) -> f64 {
    let (mesh, mid) = scordelis_lo(n);
    let mesh = mesh.with_grid_quads(n, n);
    let r = run(
        &mesh,
        SCORDELIS_LO_THICKNESS,
        SCORDELIS_LO_MATERIAL,
        &scordelis_lo_loads(),
        1e-3,
    );
    assert_equilibrium(&r, &mesh.nodes);
    assert_eq!(r.elements.len(), n * n);
    -r.displacements[mid as usize][2]
}

#[test]
fn quad_scordelis_lo_roof_converges() {
    // MacNeal & Harder (1985): 0.3024 at the mid free edge (it includes transverse shear, as
    // MITC4 does). Tolerances as the triangle's: 2 % at 16 x 16, 1 % at 32 x 32.
    let w: Vec<f64> = [4, 8, 16, 32].map(scordelis_quads).to_vec();
    let err: Vec<f64> = w.iter().map(|v| 100.0 * (v - 0.3024) / 0.3024).collect();
    eprintln!("quad scordelis 4/8/16/32: {w:?}, {err:?} %");
    assert!(err[2].abs() < 2.0, "{err:?}");
    assert!(err[3].abs() < 1.0, "{err:?}");
}

#[test]
fn quad_square_plates_timoshenko() {
    // Timoshenko & Woinowsky-Krieger (1959), Tables 8 and 35 (ν = 0.3): SS w = 0.00406235
    // q a⁴/D, M = 0.047886 q a² at the centre; clamped w = 0.0012653 q a⁴/D. a/t = 80, where
    // MITC4's shear flexibility adds under 0.1 %; tolerances as the triangle's (1 %, 3 % on
    // the moments averaged over the four quads at the centre, 1.5 % clamped).
    let (a, t, e, nu, q) = (4.0, 0.05, 30e9, 0.3, 5000.0);
    let d = plate_d(e, t, nu);
    let loads = Loads {
        area_load_pa: q,
        ..Default::default()
    };
    let n = 24;
    let (mesh, c) = square_plate(n, a, false);
    let mesh = mesh.with_grid_quads(n, n);
    let r = run(&mesh, t, mat(e, nu), &loads, 1e-3);
    assert_equilibrium(&r, &mesh.nodes);
    let w = -r.displacements[c as usize][2];
    let w_ref = 0.00406235 * q * a.powi(4) / d;
    let touching: Vec<usize> = (0..mesh.quads.len())
        .filter(|&i| mesh.quads[i].contains(&c))
        .collect();
    assert_eq!(touching.len(), 4);
    let m: [f64; 2] = std::array::from_fn(|k| {
        touching
            .iter()
            .map(|&i| r.elements[i].moments_nm_per_m[k])
            .sum::<f64>()
            / 4.0
    });
    let m_ref = 0.047886 * q * a * a;
    eprintln!("quad SS plate w {w} ref {w_ref}; M {m:?} ref {m_ref}");
    assert!((w - w_ref).abs() / w_ref < 0.01);
    for mk in m {
        assert!((mk.abs() - m_ref).abs() / m_ref < 0.03, "{m:?}");
    }
    let (mesh, c) = square_plate(n, a, true);
    let mesh = mesh.with_grid_quads(n, n);
    let r = run(&mesh, t, mat(e, nu), &loads, 1e-3);
    let w = -r.displacements[c as usize][2];
    let w_ref = 0.0012653 * q * a.powi(4) / d;
    eprintln!("quad clamped plate w {w} ref {w_ref}");
    assert!((w - w_ref).abs() / w_ref < 0.015);
}

#[test]
fn quad_twisted_beam_warped_elements() {
    // MacNeal & Harder (1985), twisted beam, t = 0.32, E = 29e6, ν = 0.22, 12 x 2 quads
    // (each warped by the 7.5° twist over its length), unit tip load shared 1/4, 1/2, 1/4:
    // tip deflection along the load 5.424e-3 in the tip's plane (z), 1.754e-3 out of it (y).
    // Tolerance 5 % (MacNeal & Harder grade a result within 2 % A, within 10 % B).
    let tip = twisted_beam_tip(QuadElement::Flat, 1e-3);
    for (w, reference) in tip.into_iter().zip([5.424e-3, 1.754e-3]) {
        eprintln!("twisted beam: {w} ref {reference}");
        assert!((w - reference).abs() / reference < 0.05, "{w}");
    }
}

/// Apex deflection of the shallow dome on the grid's `n x n` quads.
fn dome_quads(n: usize) -> f64 {
    let (mesh, apex) = shallow_dome(n);
    dome_apex_of(&mesh.with_grid_quads(n, n), apex, LoadLumping::ThirdArea)
}

#[test]
fn quad_dome_apex_against_calculix_s4_on_the_same_quads() {
    // Reference: CalculiX S8R O-grid, 1.562710e-4 m (see `union_jack_dome_apex_with_dual_cell_loads`);
    // CalculiX 2.20 S4 on the same quads (benches/peers/dome_calculix.py): 1.585971e-4 (+1.49 %)
    // at 16, 1.566758e-4 (+0.26 %) at 32. At 8 divisions S4 is ahead (-5.4 % against MITC4's
    // +12.9 %, docs/structure.md): not asserted.
    let reference = 1.562710e-4;
    let err = |w: f64| (w - reference) / reference;
    for (n, s4) in [(16, 1.585971e-4), (32, 1.566758e-4)] {
        let quad = err(dome_quads(n));
        eprintln!(
            "quad dome {n}: {:+.3} % (S4 {:+.3} %)",
            100.0 * quad,
            100.0 * err(s4)
        );
        assert!(quad.abs() <= err(s4).abs(), "{n}: {quad} vs S4 {}", err(s4));
    }
}

#[test]
fn quads_and_triangles_in_one_mesh() {
    // The Scordelis-Lo roof at 16 x 16 with the quads of one half split into two triangles
    // each: the two elements share nodes and dofs; the result lies within 1 % of both the
    // all-quad and all-triangle meshes (each within 1 % of 0.3024 at 16).
    let n = 16;
    let (tri_mesh, mid) = scordelis_lo(n);
    let quad_mesh = tri_mesh.clone().with_grid_quads(n, n);
    let (quads, rest): (Vec<[u32; 4]>, Vec<[u32; 4]>) = quad_mesh
        .quads
        .iter()
        .partition(|q| (q[0] as usize % (n + 1)) < n / 2);
    let mixed = MeshData {
        triangles: rest
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect(),
        quads,
        ..tri_mesh.clone()
    };
    let w = |m: &MeshData| {
        let r = run(
            m,
            SCORDELIS_LO_THICKNESS,
            SCORDELIS_LO_MATERIAL,
            &scordelis_lo_loads(),
            1e-3,
        );
        assert_equilibrium(&r, &m.nodes);
        -r.displacements[mid as usize][2]
    };
    let (wm, wq, wt) = (w(&mixed), w(&quad_mesh), w(&tri_mesh));
    eprintln!("mixed {wm} quads {wq} triangles {wt}");
    assert!((wm - wq).abs() / wq < 0.01 && (wm - wt).abs() / wt < 0.01);
    assert!(!mixed.triangles.is_empty() && !mixed.quads.is_empty());
}

#[test]
fn bad_quads_are_clear_errors() {
    let (mesh, _) = square_plate(2, 1.0, false);
    let loads = self_weight();
    let mut bad = mesh.clone().with_grid_quads(2, 2);
    bad.quads[1] = [
        bad.quads[1][0],
        bad.quads[1][2],
        bad.quads[1][1],
        bad.quads[1][3],
    ];
    let r = analyze_shell(
        &bad.model(0.1, Material::c30_37(), &loads),
        &SolverOptions::default(),
    );
    assert!(
        matches!(r, Err(FeError::DegenerateQuad { quad: 1, .. })),
        "{r:?}"
    );
    let mut bad = mesh.with_grid_quads(2, 2);
    bad.quads[0][2] = 99;
    let r = analyze_shell(
        &bad.model(0.1, Material::c30_37(), &loads),
        &SolverOptions::default(),
    );
    assert!(
        matches!(
            r,
            Err(FeError::QuadNodeOutOfRange {
                quad: 0,
                node: 99,
                ..
            })
        ),
        "{r:?}"
    );
}

#[test]
fn quad_meshes_are_checked_for_mechanisms() {
    // A 2 x 2 quad plate on its simple supports (uz on the edges, in-plane at two corners) is
    // restrained; pinned at one vertex it can rotate about three axes through it.
    let (mesh, _) = square_plate(2, 1.0, false);
    let quads = mesh.with_grid_quads(2, 2);
    let loads = self_weight();
    let r = analyze_shell(
        &quads.model(0.1, Material::c30_37(), &loads),
        &SolverOptions::default(),
    )
    .unwrap();
    assert_equilibrium(&r, &quads.nodes);
    let one = MeshData {
        supports: vec![(0, [true, true, true, false, false, false])],
        ..quads
    };
    match analyze_shell(
        &one.model(0.1, Material::c30_37(), &loads),
        &SolverOptions::default(),
    ) {
        Err(FeError::Mechanism { directions, .. }) => {
            assert_eq!(directions.matches("rotation").count(), 3, "{directions}")
        }
        other => panic!("expected a mechanism, got {other:?}"),
    }
}

#[test]
fn needle_quads_become_triangles_and_match_the_mesh_without_them() {
    // Scordelis-Lo on 8 x 8 quads; the quad (a, b, c, d) at the free edge (c on it) given as
    // its two triangles (a, b, c), (a, c, d): the mesh without the needle. The needle mesh: c
    // split into c and c' = c + ratio (d − c), the first triangle a quad (a, b, c, c') whose
    // edge c c' is `ratio` of the others, the second triangle and the quad above on c'. The
    // element refuses the needle quad (an error naming it, not a singular matrix); split into
    // its two triangles, as FEAnalysis does with a quad face it cannot take, the one on the
    // short edge is merged away and the other is the quad as a triangle: the result is the
    // mesh without the needle's, to 1 %.
    let n = 8;
    let (mut good, mid) = scordelis_lo(n);
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let jc = 4;
    let (a, b, c, d) = (id(n - 1, jc - 1), id(n, jc - 1), id(n, jc), id(n - 1, jc));
    let (q, q_up) = ((jc - 1) * n + n - 1, jc * n + n - 1);
    let mut quads = grid_quads(n, n);
    assert_eq!(quads[q], [a, b, c, d]);
    assert_eq!(quads[q_up][..2], [d, c]);
    quads.remove(q);
    good.quads = quads;
    good.triangles = vec![[a, b, c], [a, c, d]];
    let loads = scordelis_lo_loads();
    let solve = |mesh: &MeshData| {
        analyze_shell(&scordelis_lo_model(mesh, &loads), &SolverOptions::default())
    };
    let r0 = solve(&good).unwrap();
    assert!(r0.collapsed_triangles.is_empty());
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
    for ratio in [1e-5, 1e-6, 1e-8] {
        let mut needle = good.clone();
        let (pc, pd) = (needle.nodes[c as usize], needle.nodes[d as usize]);
        let w = needle.nodes.len() as u32;
        needle
            .nodes
            .push(std::array::from_fn(|k| pc[k] + ratio * (pd[k] - pc[k])));
        let up = needle.quads.iter().position(|x| x[..2] == [d, c]).unwrap();
        needle.quads[up][1] = w;
        let quad = [a, b, c, w];
        assert!(!quad_is_analysable(quad.map(|v| needle.nodes[v as usize])));
        needle.triangles = vec![[a, w, d]];
        needle.quads.push(quad);
        match solve(&needle) {
            Err(FeError::DegenerateQuad { quad: k, nodes }) => {
                assert_eq!((k, nodes), (needle.quads.len() - 1, quad))
            }
            other => panic!("ratio {ratio}: expected the needle quad refused, got {other:?}"),
        }
        // Its two triangles along the shorter diagonal (b c').
        needle.quads.pop();
        needle.triangles.extend([[a, b, w], [b, c, w]]);
        let r = solve(&needle).unwrap_or_else(|e| panic!("ratio {ratio}: {e}"));
        let collapsed: Vec<u32> = r.collapsed_triangles.iter().map(|t| t.triangle).collect();
        assert_eq!(collapsed, [2], "ratio {ratio}");
        let wm = -r.displacements[mid as usize][2];
        let wm0 = -r0.displacements[mid as usize][2];
        eprintln!(
            "needle quad {ratio}: mid {:.2e}, max displacement {:.2e}, energy {:.2e} relative",
            rel(wm, wm0),
            rel(r.max_displacement_m, r0.max_displacement_m),
            rel(r.strain_energy_j, r0.strain_energy_j)
        );
        assert!(rel(wm, wm0) < 0.01);
        assert!(rel(r.max_displacement_m, r0.max_displacement_m) < 0.01);
        assert!(rel(r.strain_energy_j, r0.strain_energy_j) < 0.01);
        // c and c' move as one, as c of the mesh without the needle
        for k in 0..3 {
            let (u, v, o) = (
                r.displacements[c as usize][k],
                r.displacements[w as usize][k],
                r0.displacements[c as usize][k],
            );
            assert_eq!(u, v);
            assert!((u - o).abs() < 0.01 * r0.max_displacement_m, "{u} {o}");
        }
        assert_equilibrium(&r, &needle.nodes);
        assert!(r
            .elements
            .iter()
            .all(|e| e.von_mises_pa.iter().all(|s| s.is_finite())));
    }
}

/// Scordelis-Lo mid free-edge deflection on `n x n` curved quads.
fn scordelis_curved(n: usize, alpha: f64) -> f64 {
    let (mesh, mid) = scordelis_lo(n);
    let mesh = mesh.with_grid_quads(n, n);
    let r = run_quads(
        &mesh,
        SCORDELIS_LO_THICKNESS,
        SCORDELIS_LO_MATERIAL,
        &scordelis_lo_loads(),
        alpha,
        QuadElement::Curved,
    );
    assert_equilibrium(&r, &mesh.nodes);
    -r.displacements[mid as usize][2]
}

/// Twisted-beam tip deflections `[in the tip's plane (z), out of it (y)]` on 12 x 2 quads.
fn twisted_beam_tip(quad_element: QuadElement, alpha: f64) -> [f64; 2] {
    let (mesh, tip) = twisted_beam(12, 2);
    [2usize, 1].map(|dir| {
        let point_loads = tip
            .iter()
            .zip([0.25, 0.5, 0.25])
            .map(|(&v, s)| {
                let mut f = [0.0; 3];
                f[dir] = s;
                (v, f)
            })
            .collect();
        let loads = Loads {
            point_loads,
            ..Default::default()
        };
        let r = run_quads(&mesh, 0.32, mat(29e6, 0.22), &loads, alpha, quad_element);
        assert_equilibrium(&r, &mesh.nodes);
        tip.iter()
            .map(|&v| r.displacements[v as usize][dir])
            .sum::<f64>()
            / tip.len() as f64
    })
}

/// Shallow-dome apex deflection on the grid's `n x n` curved quads.
fn dome_curved(n: usize, alpha: f64) -> f64 {
    let (mesh, apex) = shallow_dome(n);
    let mesh = mesh.with_grid_quads(n, n);
    let r = run_quads(
        &mesh,
        SHALLOW_DOME_THICKNESS_M,
        SHALLOW_DOME_MATERIAL,
        &self_weight(),
        alpha,
        QuadElement::Curved,
    );
    assert_equilibrium(&r, &mesh.nodes);
    -r.displacements[apex as usize][2]
}

#[test]
fn curved_quad_scordelis_lo_roof_converges() {
    // MacNeal & Harder (1985): 0.3024. Tolerances as the flat quad's: 2 % at 16, 1 % at 32.
    let w = [4, 8, 16, 32].map(|n| scordelis_curved(n, 1e-3));
    let err = w.map(|v| 100.0 * (v - 0.3024) / 0.3024);
    eprintln!("curved quad scordelis 4/8/16/32: {w:?}, {err:?} %");
    assert!(err[2].abs() < 2.0, "{err:?}");
    assert!(err[3].abs() < 1.0, "{err:?}");
}

#[test]
fn curved_quad_twisted_beam() {
    // MacNeal & Harder (1985), as `quad_twisted_beam_warped_elements`: 5.424e-3 in the tip's
    // plane, 1.754e-3 out of it, both within 5 % (the flat quad's tolerance). Near the root the
    // second load bends the 2-element-wide strip in its plane: the incompatible modes carry it
    // (without them the bilinear membrane gave −8.1 %).
    let [z, y] = twisted_beam_tip(QuadElement::Curved, 1e-3);
    eprintln!("curved twisted beam: {z} (5.424e-3), {y} (1.754e-3)");
    assert!((z - 5.424e-3).abs() / 5.424e-3 < 0.05, "{z}");
    assert!((y - 1.754e-3).abs() / 1.754e-3 < 0.05, "{y}");
}

#[test]
fn curved_quad_pinched_hemisphere() {
    // MacNeal & Harder (1985): 0.094 at the load points (0.0924 the converged thin-shell
    // value). Tolerance 2 % of 0.094 at 32 x 32, as the triangles'.
    let n = 32;
    let (mesh, a, b) = pinched_hemisphere(n);
    let mesh = mesh.with_grid_quads(n, n);
    let loads = Loads {
        point_loads: vec![(a, [1.0, 0.0, 0.0]), (b, [0.0, -1.0, 0.0])],
        ..Default::default()
    };
    for qe in [QuadElement::Flat, QuadElement::Curved] {
        let r = run_quads(&mesh, 0.04, mat(6.825e7, 0.3), &loads, 1e-3, qe);
        assert_equilibrium(&r, &mesh.nodes);
        let w = r.displacements[a as usize][0];
        eprintln!("pinched hemisphere {qe:?} {n}: {w}");
        assert!((w - 0.094).abs() / 0.094 < 0.02, "{qe:?}: {w}");
    }
}

#[test]
fn curved_quad_dome_converges_to_the_s8r_reference() {
    // Reference: CalculiX S8R O-grid, 1.562710e-4 m (`union_jack_dome_apex_with_dual_cell_loads`).
    // The curved quad converges to it (error falling with every refinement, within 1 % at 32)
    // and is no further from it than CalculiX 2.20 S4 on the same quads at any density from 8 to
    // 64 (`benches/peers/dome_calculix.py`: 1.477896e-4, 1.585971e-4, 1.566758e-4, 1.563568e-4).
    let reference = 1.562710e-4;
    let err = |w: f64| (w - reference) / reference;
    let s4 = [1.477896e-4, 1.585971e-4, 1.566758e-4, 1.563568e-4].map(err);
    let curved = [8, 16, 32, 64].map(|n| err(dome_curved(n, 1e-3)));
    eprintln!(
        "curved dome 8/16/32/64: {:?} %, S4 {:?} %",
        curved.map(|e| 100.0 * e),
        s4.map(|e| 100.0 * e)
    );
    assert!(
        curved.windows(2).all(|p| p[1].abs() < p[0].abs()),
        "{curved:?}"
    );
    assert!(curved[2].abs() < 0.01, "{curved:?}");
    for (c, s) in curved.iter().zip(s4) {
        assert!(c.abs() <= s.abs(), "{curved:?} vs S4 {s4:?}");
    }
}

#[test]
fn curved_quad_results_do_not_depend_on_the_drilling_penalty() {
    // α from 1e-6 to 1e-3 (three decades, the default at the top): the Scordelis-Lo, dome and
    // twisted-beam values change by under 0.1 % of themselves.
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    for n in [4, 16] {
        let (lo, hi) = (scordelis_curved(n, 1e-6), scordelis_curved(n, 1e-3));
        assert!(rel(lo, hi) < 1e-3, "scordelis {n}: {lo} {hi}");
    }
    let (lo, hi) = (dome_curved(8, 1e-6), dome_curved(8, 1e-3));
    assert!(rel(lo, hi) < 1e-3, "dome: {lo} {hi}");
    let (lo, hi) = (
        twisted_beam_tip(QuadElement::Curved, 1e-6),
        twisted_beam_tip(QuadElement::Curved, 1e-3),
    );
    for k in 0..2 {
        assert!(rel(lo[k], hi[k]) < 1e-3, "twisted {k}: {lo:?} {hi:?}");
    }
}

/// The shallow dome's `n x n` grid quads under self-weight, assembled as curved quads.
fn curved_dome_system(n: usize) -> (MeshData, AssembledSystem) {
    let (mesh, _) = shallow_dome(n);
    let mesh = mesh.with_grid_quads(n, n);
    let loads = self_weight();
    let model = mesh.model(SHALLOW_DOME_THICKNESS_M, SHALLOW_DOME_MATERIAL, &loads);
    let options = SolverOptions {
        quad_element: QuadElement::Curved,
        ..Default::default()
    };
    let sys = assemble(&model, &options).unwrap();
    (mesh, sys)
}

#[test]
fn curved_directors_are_shared_and_follow_the_sphere() {
    // On the dome (a sphere of R = 20 m centred on the axis), each director of an interior
    // vertex is the same in every quad around it and within 0.5° of the sphere's normal at
    // 16 divisions (the area-weighted mean of the chordal faces' normals).
    let (mesh, sys) = curved_dome_system(16);
    let centre = nalgebra::Vector3::new(0.0, 0.0, -20.0 * 20f64.to_radians().cos());
    let mut seen: Vec<Option<nalgebra::Vector3<f64>>> = vec![None; mesh.nodes.len()];
    for (q, g) in sys.quads.iter().zip(&sys.quad_geoms) {
        let c = g.curved.expect("curved geometry");
        for (k, &v) in q.iter().enumerate() {
            let normal = (nalgebra::Vector3::from(mesh.nodes[v as usize]) - centre).normalize();
            let on_rim = mesh.supports.iter().any(|s| s.0 == v);
            if !on_rim {
                assert!(c.v[k].dot(&normal) > 0.5f64.to_radians().cos(), "{v}");
            }
            match seen[v as usize] {
                Some(d) => assert_eq!(d, c.v[k]),
                None => seen[v as usize] = Some(c.v[k]),
            }
        }
    }
}

/// The curved quad's stiffness formed point by point, as the formulas read: at each of the
/// 2 x 2 x 2 points the covariant base and `[u,r u,s u,ζ]` as full 3 x 24 operators, the
/// tied shears re-formed at the four tying points, the incompatible modes' strains and
/// their mean formed again, the modes condensed by an inverse. The reference of the fast
/// element in `element_quad_curved.rs`, which shares with it only the lamina frame, the
/// material law and the map to the lamina.
mod plain_curved {
    use super::super::element::symmetrise;
    use super::super::element_quad::{bilinear, CORNERS, K24};
    use super::super::element_quad_curved::{
        curved_area, frame_reference, gauss_points, lamina_law, lamina_map, CurvedQuad,
    };
    use nalgebra::{Matrix3, SMatrix, Vector3};

    type Row = SMatrix<f64, 1, 24>;

    fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
        Matrix3::new(0.0, -a[2], a[1], a[2], 0.0, -a[0], -a[1], a[0], 0.0)
    }

    fn kinematics(
        q: &CurvedQuad,
        t: f64,
        r: f64,
        s: f64,
        z: f64,
    ) -> ([Vector3<f64>; 3], [SMatrix<f64, 3, 24>; 3]) {
        let (n, d) = bilinear(r, s);
        let h = 0.5 * t;
        let mut g = [Vector3::zeros(); 3];
        let mut du = [SMatrix::<f64, 3, 24>::zeros(); 3];
        for i in 0..4 {
            // θ × V = −[V]× θ
            let rot = -skew(&q.v[i]) * h;
            for k in 0..2 {
                g[k] += (q.x[i] + q.v[i] * (z * h)) * d[k][i];
                du[k]
                    .fixed_view_mut::<3, 3>(0, 6 * i)
                    .copy_from(&(Matrix3::identity() * d[k][i]));
                du[k]
                    .fixed_view_mut::<3, 3>(0, 6 * i + 3)
                    .copy_from(&(rot * (z * d[k][i])));
            }
            g[2] += q.v[i] * (h * n[i]);
            du[2]
                .fixed_view_mut::<3, 3>(0, 6 * i + 3)
                .copy_from(&(rot * n[i]));
        }
        (g, du)
    }

    fn strain_row(g: &[Vector3<f64>; 3], du: &[SMatrix<f64, 3, 24>; 3], i: usize, j: usize) -> Row {
        g[i].transpose() * du[j] + g[j].transpose() * du[i]
    }

    fn covariant_strains(
        q: &CurvedQuad,
        t: f64,
        r: f64,
        s: f64,
        z: f64,
    ) -> ([Vector3<f64>; 3], SMatrix<f64, 6, 24>) {
        let (g, du) = kinematics(q, t, r, s, z);
        let tied = |rt: f64, st: f64, i: usize| {
            let (g, du) = kinematics(q, t, rt, st, z);
            strain_row(&g, &du, i, 2)
        };
        let e_rz = tied(0.0, 1.0, 0) * (0.5 * (1.0 + s)) + tied(0.0, -1.0, 0) * (0.5 * (1.0 - s));
        let e_sz = tied(1.0, 0.0, 1) * (0.5 * (1.0 + r)) + tied(-1.0, 0.0, 1) * (0.5 * (1.0 - r));
        let rows = [
            strain_row(&g, &du, 0, 0) * 0.5,
            strain_row(&g, &du, 1, 1) * 0.5,
            strain_row(&g, &du, 2, 2) * 0.5,
            strain_row(&g, &du, 0, 1),
            e_rz,
            e_sz,
        ];
        (g, SMatrix::<f64, 6, 24>::from_rows(&rows))
    }

    fn local_b(
        q: &CurvedQuad,
        t: f64,
        r: f64,
        s: f64,
        z: f64,
    ) -> (SMatrix<f64, 5, 24>, Matrix3<f64>, f64) {
        let (g, e) = covariant_strains(q, t, r, s, z);
        let (map, frame, det) = lamina_map(&g, &frame_reference(q));
        (map * e, frame, det)
    }

    fn incompatible_b(
        q: &CurvedQuad,
        t: f64,
        (r, s, z): (f64, f64, f64),
        f0: &Matrix3<f64>,
    ) -> (SMatrix<f64, 5, 4>, f64) {
        let (g, _) = kinematics(q, t, r, s, z);
        let (e1, e2): (Vector3<f64>, Vector3<f64>) = (f0.row(0).transpose(), f0.row(1).transpose());
        let z4 = SMatrix::<f64, 1, 4>::zeros();
        let err =
            SMatrix::<f64, 1, 4>::new(-2.0 * r * g[0].dot(&e1), -2.0 * r * g[0].dot(&e2), 0.0, 0.0);
        let ess =
            SMatrix::<f64, 1, 4>::new(0.0, 0.0, -2.0 * s * g[1].dot(&e1), -2.0 * s * g[1].dot(&e2));
        let ers = SMatrix::<f64, 1, 4>::new(
            -2.0 * r * g[1].dot(&e1),
            -2.0 * r * g[1].dot(&e2),
            -2.0 * s * g[0].dot(&e1),
            -2.0 * s * g[0].dot(&e2),
        );
        let e = SMatrix::<f64, 6, 4>::from_rows(&[err, ess, z4, ers, z4, z4]);
        let (map, _, det) = lamina_map(&g, &frame_reference(q));
        (map * e, det)
    }

    fn field_rotation(q: &CurvedQuad, t: f64, r: f64, s: f64) -> (Vector3<f64>, Row) {
        let (g, du) = kinematics(q, t, r, s, 0.0);
        let n = g[0].cross(&g[1]).normalize();
        let t1 = g[0].normalize();
        let t2 = n.cross(&t1);
        let j = nalgebra::Matrix2::new(t1.dot(&g[0]), t1.dot(&g[1]), t2.dot(&g[0]), t2.dot(&g[1]));
        let ji = j.try_inverse().unwrap();
        let du_t1 = du[0] * ji[(0, 0)] + du[1] * ji[(1, 0)];
        let du_t2 = du[0] * ji[(0, 1)] + du[1] * ji[(1, 1)];
        (n, (t2.transpose() * du_t1 - t1.transpose() * du_t2) * 0.5)
    }

    /// The global stiffness and the map from the element dofs to the incompatible modes, for
    /// the material `(E, ν)`.
    pub(super) fn k_and_recovery(
        q: &CurvedQuad,
        (e, nu): (f64, f64),
        t: f64,
        alpha: f64,
    ) -> (K24, SMatrix<f64, 4, 24>) {
        let c = lamina_law(e, nu);
        let (_, f0, _) = local_b(q, t, 0.0, 0.0, 0.0);
        let (sum, vol) = gauss_points()
            .map(|p| incompatible_b(q, t, p, &f0))
            .fold((SMatrix::<f64, 5, 4>::zeros(), 0.0), |(m, v), (b, det)| {
                (m + b * det, v + det)
            });
        let mean = sum / vol;
        let mut k = K24::zeros();
        let mut kaa = SMatrix::<f64, 4, 4>::zeros();
        let mut kau = SMatrix::<f64, 4, 24>::zeros();
        for (r, s, z) in gauss_points() {
            let bi = incompatible_b(q, t, (r, s, z), &f0).0 - mean;
            let (b, _, det) = local_b(q, t, r, s, z);
            let cb = c * b * det;
            k += b.transpose() * cb;
            kau += bi.transpose() * cb;
            kaa += bi.transpose() * c * bi * det;
        }
        let recover = -(kaa.try_inverse().unwrap() * kau);
        k += kau.transpose() * recover;
        let kd = alpha * e / (2.0 * (1.0 + nu)) * t * curved_area(q) / 4.0;
        for (i, [r, s]) in CORNERS.iter().enumerate() {
            let (n, mut w) = field_rotation(q, t, *r, *s);
            w = -w;
            for k3 in 0..3 {
                w[6 * i + 3 + k3] += n[k3];
            }
            k += w.transpose() * w * kd;
        }
        symmetrise(&mut k);
        (k, recover)
    }
}

/// A random curved quad of size ~1: a perturbed square, warped by up to ±0.15, rotated, with
/// directors tilted off the corner normals by up to ~0.3 rad (as vertex normals of a coarse
/// curved mesh are), and a thickness from 0.005 to 0.3.
fn random_curved_quad(
    next: &mut impl FnMut() -> f64,
) -> (super::element_quad_curved::CurvedQuad, f64) {
    let mut u = || 2.0 * next() - 1.0;
    let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let r = nalgebra::Rotation3::from_euler_angles(3.0 * u(), 3.0 * u(), 3.0 * u());
    let mut x = [nalgebra::Vector3::zeros(); 4];
    let mut v = [nalgebra::Vector3::zeros(); 4];
    for i in 0..4 {
        let p = nalgebra::Vector3::new(
            square[i][0] + 0.2 * u(),
            square[i][1] + 0.2 * u(),
            0.15 * u(),
        );
        x[i] = r * p;
        v[i] = r * nalgebra::Vector3::new(0.3 * u(), 0.3 * u(), 1.0).normalize();
    }
    let t = 0.005 + 0.295 * next();
    (super::element_quad_curved::CurvedQuad { x, v }, t)
}

#[test]
fn curved_quad_matrices_equal_the_plain_formation() {
    // 200 random warped quads with tilted directors: the fast element's stiffness and mode
    // map equal the plain point-by-point formation to round-off, each entry of K within
    // 1e-12 of sqrt(K_ii K_jj) (the scale of its row and column, so rotation and translation
    // dofs count alike), the mode map within 1e-12 of its norm.
    let mut next = crate::kernels::test_support::lcg(20);
    let mut worst = [0.0f64; 2];
    for _ in 0..200 {
        let (q, t) = random_curved_quad(&mut next);
        let (k, r) = super::element_quad_curved::curved_k_and_modes(&q, 30e9, 0.2, t, 1e-3);
        let (k0, r0) = plain_curved::k_and_recovery(&q, (30e9, 0.2), t, 1e-3);
        for i in 0..24 {
            for j in 0..24 {
                let scale = (k0[(i, i)] * k0[(j, j)]).sqrt();
                worst[0] = worst[0].max((k[(i, j)] - k0[(i, j)]).abs() / scale);
            }
        }
        worst[1] = worst[1].max((r - r0).norm() / r0.norm());
    }
    eprintln!(
        "curved fast vs plain, worst relative: K {:.1e}, modes {:.1e}",
        worst[0], worst[1]
    );
    assert!(worst[0] < 1e-12 && worst[1] < 1e-12, "{worst:?}");
}

#[test]
fn curved_quad_results_from_the_kept_modes_equal_those_formed_again() {
    // The results pass takes each curved quad's incompatible modes as its assembly formed them
    // instead of forming the element again: on the dome at 8 divisions every quad's centre
    // membrane forces and moments equal those of the element formed again from the solved
    // displacements, within 1e-9 of the largest over the mesh (the results remove each
    // element's rigid motion first, this check does not: round-off of that order), and the
    // same frame to 1e-15.
    let (_, sys) = curved_dome_system(8);
    let r = solve_assembled(&sys).unwrap();
    let quads = &r.elements[sys.triangles.len()..];
    assert_eq!(quads.len(), 64);
    let largest = |f: fn(&ElementResult) -> [f64; 3]| {
        quads
            .iter()
            .flat_map(|e| f(e).map(f64::abs))
            .fold(0.0f64, f64::max)
    };
    let (n_max, m_max) = (
        largest(|e| e.membrane_forces_n_per_m),
        largest(|e| e.moments_nm_per_m),
    );
    let material = (sys.e, sys.nu, sys.t, sys.alpha);
    for ((g, quad), got) in sys.quad_geoms.iter().zip(&sys.quads).zip(quads) {
        assert!(g.curved.is_some());
        let ue = element_quad::U24::from_fn(|j, _| r.displacements[quad[j / 6] as usize][j % 6]);
        let (frame, nf, m) = element_quad::quad_resultants(g, None, &ue, material);
        for k in 0..3 {
            assert!((got.membrane_forces_n_per_m[k] - nf[k]).abs() <= 1e-9 * n_max);
            assert!((got.moments_nm_per_m[k] - m[k]).abs() <= 1e-9 * m_max);
            for c in 0..3 {
                assert!((got.frame[k][c] - frame[(k, c)]).abs() <= 1e-15);
            }
        }
    }
}

#[test]
fn quad_gauss_point_resultants_reproduce_in_plane_pure_bending() {
    // A 2 x 1.2 m rectangle, tilted in space, in pure in-plane bending (ν = 0): u = κ x y,
    // v = −κ x²/2 in its plane, the drilling rotation θ = ½(v,x − u,y) = −κ x; the exact
    // membrane force Nx = E t κ y, Ny = Nxy = 0, no moment. Both quads hold this field (the
    // flat one's drilling membrane interpolates it exactly, the curved one's incompatible modes
    // take up its strain), so their resultants at the 2 x 2 Gauss points are it, to 1e-9 of
    // the largest.
    let (e, t, kappa, (a, b)) = (30e9, 0.1, 1e-4, (2.0, 1.2));
    let tilt = nalgebra::Rotation3::from_euler_angles(0.3, -0.5, 0.8);
    let (g1, g2, g3) = (
        tilt * nalgebra::Vector3::x(),
        tilt * nalgebra::Vector3::y(),
        tilt * nalgebra::Vector3::z(),
    );
    let origin = nalgebra::Vector3::new(1.0, -2.0, 0.5);
    // Corners counter-clockwise about g3, the plane coordinates off the origin.
    let (x0, y0) = (0.4, -0.3);
    let plane = [[x0, y0], [x0 + a, y0], [x0 + a, y0 + b], [x0, y0 + b]];
    let corners = plane.map(|[x, y]| (origin + g1 * x + g2 * y).into());
    let mut ue = element_quad::U24::zeros();
    for (i, [x, y]) in plane.iter().enumerate() {
        let d = g1 * (kappa * x * y) - g2 * (kappa * x * x / 2.0);
        let th = g3 * (-kappa * x);
        for k in 0..3 {
            ue[6 * i + k] = d[k];
            ue[6 * i + 3 + k] = th[k];
        }
    }
    let flat = element_quad::local_quad(corners).unwrap();
    let curved = element_quad::LocalQuad {
        curved: Some(element_quad_curved::curved_quad(corners, [g3; 4])),
        ..flat
    };
    let largest = e * t * kappa * (y0 + b).abs().max(y0.abs());
    for q in [flat, curved] {
        let points = element_quad::gauss2();
        let at = element_quad::quad_resultants_at(&q, None, &ue, (e, 0.0, t, 1e-3), points);
        for ((xi, eta), (frame, nf, m)) in points.into_iter().zip(at) {
            let y = y0 + b * (1.0 + eta) / 2.0;
            assert!(xi.abs() > 0.5);
            // The tensor N in global coordinates against E t κ y g1 g1ᵀ.
            let (e1, e2) = (frame.row(0).transpose(), frame.row(1).transpose());
            let n = e1 * e1.transpose() * nf[0]
                + e2 * e2.transpose() * nf[1]
                + (e1 * e2.transpose() + e2 * e1.transpose()) * nf[2];
            let exact = g1 * g1.transpose() * (e * t * kappa * y);
            let curved = q.curved.is_some();
            assert!(
                (n - exact).norm() < 1e-9 * largest,
                "curved {curved} at ({xi}, {eta}): {n} vs {exact}"
            );
            assert!(m.norm() < 1e-9 * largest * t, "curved {curved}: M {m}");
        }
    }
}

#[test]
fn asking_for_the_gauss_point_samples_leaves_every_other_result_as_it_was() {
    // The shallow dome at 8 divisions on flat and curved quads: with `quad_gauss_samples` the
    // results are the same bits (centre resultants, displacements, reactions) and hold four
    // samples per quad; without, none.
    let (mesh, _) = shallow_dome(8);
    let mesh = mesh.with_grid_quads(8, 8);
    let loads = self_weight();
    let model = mesh.model(SHALLOW_DOME_THICKNESS_M, SHALLOW_DOME_MATERIAL, &loads);
    for quad_element in [QuadElement::Flat, QuadElement::Curved] {
        let run = |quad_gauss_samples| {
            let options = SolverOptions {
                quad_element,
                quad_gauss_samples,
                ..Default::default()
            };
            analyze_shell(&model, &options).unwrap()
        };
        let (plain, sampled) = (run(false), run(true));
        assert!(plain.quad_gauss_samples.is_empty());
        assert_eq!(sampled.quad_gauss_samples.len(), mesh.quads.len());
        let without = ShellResults {
            quad_gauss_samples: Vec::new(),
            ..sampled
        };
        assert_eq!(plain, without, "{quad_element:?}");
    }
}
