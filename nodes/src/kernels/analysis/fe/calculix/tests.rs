//! The CalculiX engine against beam theory, the Scordelis-Lo roof and the heliform solver. Each
//! test prints a message and returns when `ccx` is not installed (CI installs it).

use super::super::models::{
    grid, grid_quads, scordelis_lo, scordelis_lo_loads, scordelis_lo_model,
};
use super::super::{analyze_shell, Loads, Material, ShellModel, ShellResults, SolverOptions};
use super::{analyze_shell_calculix, find_calculix, CalculixError};
use crate::kernels::monitor::Unmonitored;

fn tool() -> Option<std::path::PathBuf> {
    match find_calculix() {
        Ok(p) => Some(p),
        Err(e) => {
            eprintln!("SKIPPED: {e}");
            None
        }
    }
}

const CLAMP: [bool; 6] = [true; 6];

/// Cantilever strip L x b in the xy plane, n x 2 quads split in two, clamped at x = 0, a total
/// tip force `p_n` in -z shared by the tip vertices; returns (nodes, triangles, supports, loads).
#[allow(clippy::type_complexity)]
fn strip(
    n: usize,
    l: f64,
    b: f64,
    p_n: f64,
) -> (Vec<[f64; 3]>, Vec<[u32; 3]>, Vec<(u32, [bool; 6])>, Loads) {
    let m = 2;
    let (nodes, tris) = grid(n, m, false, |i, j| {
        [l * i as f64 / n as f64, b * j as f64 / m as f64, 0.0]
    });
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let supports = (0..=m).map(|j| (id(0, j), CLAMP)).collect();
    let loads = Loads {
        point_loads: (0..=m)
            .map(|j| (id(n, j), [0.0, 0.0, -p_n / (m + 1) as f64]))
            .collect(),
        ..Default::default()
    };
    (nodes, tris, supports, loads)
}

/// The strip's model: thickness `t`, modulus `e`, ν = 0 (no plate stiffening), weightless.
fn strip_model<'a>(
    nodes: &'a [[f64; 3]],
    triangles: &'a [[u32; 3]],
    quads: &'a [[u32; 4]],
    supports: &'a [(u32, [bool; 6])],
    loads: &'a Loads,
    t: f64,
    e: f64,
) -> ShellModel<'a> {
    ShellModel {
        nodes,
        triangles,
        quads,
        supports,
        thickness_m: t,
        material: Material {
            youngs_modulus_pa: e,
            poisson_ratio: 0.0,
            density_kg_m3: 0.0,
        },
        loads,
        rigid_footings: &[],
        bearings: &[],
    }
}

/// Root bending stress 6 M / (b t^2) at the centre of each element of the strip's first bay,
/// M = P (L - x_c), within 5 %; the top fibre in tension under the hogging moment, so M along
/// x positive, within 10 %.
fn assert_root_bay<'a>(
    r: &ShellResults,
    nodes: &[[f64; 3]],
    elements: impl Iterator<Item = &'a [u32]>,
    p: f64,
    l: f64,
    b: f64,
    t: f64,
) {
    for (k, el) in elements.enumerate() {
        if !el.iter().all(|&v| nodes[v as usize][0] < 0.13) {
            continue;
        }
        let xc = el.iter().map(|&v| nodes[v as usize][0]).sum::<f64>() / el.len() as f64;
        let sigma = 6.0 * p * (l - xc) / (b * t * t);
        let vm = r.elements[k].von_mises_pa[0];
        assert!(
            (vm - sigma).abs() / sigma < 0.05,
            "element {k}: {vm} vs {sigma}"
        );
        let mx = r.elements[k].moments_nm_per_m;
        let m_beam = p * (l - xc) / b;
        // M_xx in global axes from the element frame's [Mx, My, Mxy]
        let (c1, c2) = (r.elements[k].frame[0][0], r.elements[k].frame[1][0]);
        let m_xx = c1 * c1 * mx[0] + c2 * c2 * mx[1] + 2.0 * c1 * c2 * mx[2];
        assert!(
            (m_xx - m_beam).abs() / m_beam < 0.1,
            "element {k}: {mx:?} ({m_xx}) vs {m_beam}"
        );
    }
}

#[test]
fn cantilever_strip_tip_deflection_and_root_stress_match_beam_theory() {
    let Some(tool) = tool() else { return };
    let (l, b, t, e, p) = (1.0, 0.2, 0.01, 2.1e11, 10.0);
    let (nodes, tris, supports, loads) = strip(8, l, b, p);
    let model = strip_model(&nodes, &tris, &[], &supports, &loads, t, e);
    let r = analyze_shell_calculix(&model, &SolverOptions::default(), Some(tool), &Unmonitored)
        .unwrap();
    // Euler-Bernoulli: w = P L^3 / (3 E I), I = b t^3 / 12 (nu = 0: no plate stiffening).
    let w_beam = p * l.powi(3) / (3.0 * e * b * t.powi(3) / 12.0);
    let tip = 8usize; // vertex (n, 0)
    let w = -r.displacements[tip][2];
    assert!(
        (w - w_beam).abs() / w_beam < 0.01,
        "ccx {w} vs beam {w_beam}"
    );
    assert_root_bay(&r, &nodes, tris.iter().map(|t| t.as_slice()), p, l, b, t);
    // Equilibrium: the reactions balance the load.
    assert!(
        (r.reaction_sum[2] - p).abs() < 1e-6 * p,
        "{:?}",
        r.reaction_sum
    );
    assert!((r.applied_load_sum[2] + p).abs() < 1e-12 * p);
    // Strain energy = half the work of the load: P w / 2 with the mean tip deflection.
    let w_mean: f64 = (0..3).map(|j| -r.displacements[j * 9 + 8][2]).sum::<f64>() / 3.0;
    assert!(
        (r.strain_energy_j - 0.5 * p * w_mean).abs() / (0.5 * p * w_mean) < 0.01,
        "{}",
        r.strain_energy_j
    );
    // The heliform solver on the same model: within 2 %.
    let h = analyze_shell(&model, &SolverOptions::default()).unwrap();
    let wh = -h.displacements[tip][2];
    assert!((w - wh).abs() / wh < 0.02, "ccx {w} vs heliform {wh}");
}

#[test]
fn tilted_clamped_strip_holds_its_rotations_in_the_surface_frame() {
    // The strip rotated 30 deg about x, loaded normal to itself: the clamp's rotations are
    // about axes that are no global axis, so the deck needs the per-node local frames.
    let Some(tool) = tool() else { return };
    let (l, b, t, e, p) = (1.0, 0.2, 0.01, 2.1e11, 10.0);
    let (nodes, tris, supports, mut loads) = strip(8, l, b, p);
    let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let nodes: Vec<[f64; 3]> = nodes.iter().map(|q| [q[0], q[1] * c, q[1] * s]).collect();
    for (_, f) in &mut loads.point_loads {
        *f = [0.0, -f[2] * s, f[2] * c];
    }
    let model = strip_model(&nodes, &tris, &[], &supports, &loads, t, e);
    let r = analyze_shell_calculix(&model, &SolverOptions::default(), Some(tool), &Unmonitored)
        .unwrap();
    let w_beam = p * l.powi(3) / (3.0 * e * b * t.powi(3) / 12.0);
    let d = r.displacements[8];
    let w = d[1] * s - d[2] * c; // along the load, -normal
    assert!(
        (w - w_beam).abs() / w_beam < 0.01,
        "ccx {w} vs beam {w_beam}"
    );
    for k in 0..3 {
        assert!(
            (r.reaction_sum[k] + r.applied_load_sum[k]).abs() < 1e-6 * p,
            "{:?}",
            r.reaction_sum
        );
    }
}

#[test]
fn scordelis_lo_roof_matches_macneal_harder_and_heliform() {
    // MacNeal & Harder (1985): 0.3024 ft at the middle of the free edge. S6 on the 16 x 16
    // quarter model's triangles: within 2 % of it, and within 2 % of the heliform solver.
    let Some(tool) = tool() else { return };
    let (mesh, mid) = scordelis_lo(16);
    let loads = scordelis_lo_loads();
    let model = scordelis_lo_model(&mesh, &loads);
    let r = analyze_shell_calculix(&model, &SolverOptions::default(), Some(tool), &Unmonitored)
        .unwrap();
    let w = -r.displacements[mid as usize][2];
    eprintln!("scordelis S6 16x16: {w}");
    assert!((w - 0.3024).abs() / 0.3024 < 0.02, "{w}");
    let h = analyze_shell(&model, &SolverOptions::default()).unwrap();
    let wh = -h.displacements[mid as usize][2];
    assert!((w - wh).abs() / wh < 0.02, "ccx {w} vs heliform {wh}");
    // The applied load is the model's (exact: the facets' area times 90); CalculiX's reactions
    // at supports that fix rotations do not balance a distributed load exactly (3.3 % short
    // here, see the module docs): a sanity bound only.
    assert!((r.applied_load_sum[2] - h.applied_load_sum[2]).abs() < 1e-9 * h.reaction_sum[2]);
    assert!(
        (r.reaction_sum[2] - h.reaction_sum[2]).abs() < 0.05 * h.reaction_sum[2],
        "{:?} vs {:?}",
        r.reaction_sum,
        h.reaction_sum
    );
}

#[test]
fn quads_are_s4_shells_checked_against_beam_theory_and_scordelis_lo() {
    // The strip of the first test as 8 x 2 quads: S4 tip deflection within 1 % of
    // Euler-Bernoulli, the root bay's stresses and moments as the triangles' (the hogging sign
    // checks which of the C3D8I's levels is the top).
    let Some(tool) = tool() else { return };
    let solve = |model: &ShellModel| {
        analyze_shell_calculix(
            model,
            &SolverOptions::default(),
            Some(tool.clone()),
            &Unmonitored,
        )
    };
    let (l, b, t, e, p) = (1.0, 0.2, 0.01, 2.1e11, 10.0);
    let (nodes, _, supports, loads) = strip(8, l, b, p);
    let quads = grid_quads(8, 2);
    let model = strip_model(&nodes, &[], &quads, &supports, &loads, t, e);
    let r = solve(&model).unwrap();
    let w_beam = p * l.powi(3) / (3.0 * e * b * t.powi(3) / 12.0);
    let w = -r.displacements[8][2];
    assert!(
        (w - w_beam).abs() / w_beam < 0.01,
        "S4 {w} vs beam {w_beam}"
    );
    assert_eq!(r.elements.len(), quads.len());
    assert_root_bay(&r, &nodes, quads.iter().map(|q| q.as_slice()), p, l, b, t);
    assert!(
        (r.reaction_sum[2] - p).abs() < 1e-6 * p,
        "{:?}",
        r.reaction_sum
    );

    // Scordelis-Lo, 16 x 16 quads: MacNeal & Harder (1985) 0.3024 ft, within 1 %.
    let (mesh, mid) = scordelis_lo(16);
    let mesh = mesh.with_grid_quads(16, 16);
    let loads = scordelis_lo_loads();
    let model = scordelis_lo_model(&mesh, &loads);
    let r = solve(&model).unwrap();
    let w = -r.displacements[mid as usize][2];
    eprintln!("scordelis S4 16x16: {w}");
    assert!((w - 0.3024).abs() / 0.3024 < 0.01, "{w}");
    let h = analyze_shell(&model, &SolverOptions::default()).unwrap();
    assert!(
        (r.applied_load_sum[2] - h.applied_load_sum[2]).abs() < 1e-9 * h.applied_load_sum[2].abs()
    );

    // Triangles and quads together: refused (no S6 beside an S4).
    let (mesh, _) = scordelis_lo(4);
    let quads = grid_quads(4, 4);
    let model = ShellModel {
        quads: &quads[..1],
        ..scordelis_lo_model(&mesh, &loads)
    };
    let e = solve(&model).unwrap_err();
    assert!(matches!(e, CalculixError::MixedElements), "{e}");
}

#[test]
fn a_calculix_error_is_reported_with_its_own_message() {
    let Some(tool) = tool() else { return };
    let deck = "*NODE\n1, 0, 0, 0\n*ELEMENT, TYPE=S6, ELSET=EALL\n1, 1, 2, 3, 4, 5, 6\n*STEP\n*STATIC\n*END STEP\n";
    match super::run::run_ccx(&tool, deck, 30.0, &Unmonitored) {
        Err(CalculixError::ToolFailed { message, .. }) => {
            assert!(message.contains("*ERROR"), "{message}")
        }
        other => panic!("expected a CalculiX error, got {other:?}"),
    }
}

/// The strip of [`strip`] as a 10 mm C30/37 shell with no pads.
fn strip_shell<'a>(
    nodes: &'a [[f64; 3]],
    triangles: &'a [[u32; 3]],
    supports: &'a [(u32, [bool; 6])],
    loads: &'a Loads,
) -> ShellModel<'a> {
    ShellModel {
        nodes,
        triangles,
        quads: &[],
        supports,
        thickness_m: 0.01,
        material: Material::c30_37(),
        loads,
        rigid_footings: &[],
        bearings: &[],
    }
}

#[test]
fn a_missing_tool_is_a_clear_error() {
    let (nodes, tris, supports, loads) = strip(2, 1.0, 0.2, 1.0);
    let model = strip_shell(&nodes, &tris, &supports, &loads);
    let missing = std::path::PathBuf::from("/nonexistent/ccx");
    let e = analyze_shell_calculix(
        &model,
        &SolverOptions::default(),
        Some(missing),
        &Unmonitored,
    )
    .unwrap_err();
    assert!(matches!(e, CalculixError::ToolFailed { .. }), "{e}");
    assert!(!e.to_string().is_empty());
}

#[test]
fn fortran_numbers_with_three_digit_exponents_are_read() {
    assert_eq!(super::parse::number("1.5E-05"), Some(1.5e-5));
    assert_eq!(super::parse::number("-1.234567-105"), Some(-1.234567e-105));
    assert_eq!(super::parse::number("abc"), None);
}

#[test]
fn pads_a_deck_cannot_hold_are_refused_before_calculix_runs() {
    // No tool is needed: the model is refused before one is looked for or run.
    let (nodes, tris, supports, loads) = strip(2, 1.0, 0.2, 1.0);
    let bearing = super::super::BearingPad {
        support: supports[0].0,
        directions: [true; 3],
        stiffness_n_m3: 1e8,
        area_matrix: vec![([supports[0].0, supports[0].0], 0.01)],
    };
    let footing = super::super::RigidFooting {
        reference: supports[0].0,
        vertices: vec![supports[1].0],
    };
    let base = strip_shell(&nodes, &tris, &supports, &loads);
    let missing = || Some(std::path::PathBuf::from("/nonexistent/ccx"));
    let options = SolverOptions::default();
    let bearings = [bearing];
    let with_bearing = ShellModel {
        bearings: &bearings,
        ..base
    };
    let e = analyze_shell_calculix(&with_bearing, &options, missing(), &Unmonitored).unwrap_err();
    assert!(matches!(e, CalculixError::Bearings), "{e}");
    assert!(e.to_string().contains("support_pad = each_vertex"), "{e}");
    let footings = [footing];
    let with_footing = ShellModel {
        rigid_footings: &footings,
        ..base
    };
    let e = analyze_shell_calculix(&with_footing, &options, missing(), &Unmonitored).unwrap_err();
    assert!(matches!(e, CalculixError::RigidFootings), "{e}");
}
