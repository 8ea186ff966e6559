//! Form finding and structural analysis through the engine, as graph files use them.

use std::path::Path;
use std::sync::Arc;

use heliform_graph::{
    Evaluation, Evaluator, FilePolicy, Graph, GraphFile, Request, Session, Status,
};
use heliform_nodes::kernels::geometry::mesh::Mesh;
use serde_json::{json, Value as Json};

fn run(doc: Json) -> Evaluation {
    let file = GraphFile::parse(&doc.to_string()).unwrap();
    let session = Session::new(
        Arc::new(heliform_nodes::registry()),
        FilePolicy::new(Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")),
    );
    let graph = Graph::from_file(&file, &session.registry).unwrap_or_else(|e| panic!("{e}"));
    Evaluator::new().evaluate(&graph, &Request::All, &session)
}

fn number(e: &Evaluation, port: &str) -> f64 {
    let node = port.split_once('.').unwrap().0;
    let n = e.node(node).unwrap();
    assert_eq!(n.status, Status::Computed, "{node}: {:?}", n.error);
    e.output(port).unwrap().as_number().unwrap()
}

fn mesh<'a>(e: &'a Evaluation, port: &str) -> &'a Mesh {
    e.output(port)
        .unwrap_or_else(|| {
            panic!(
                "{port}: {:?}",
                e.node(port.split('.').next().unwrap()).unwrap().error
            )
        })
        .downcast()
        .unwrap()
}

/// A square net of `m` x `m` intervals of 1 m, boundary fixed, relaxed by `method`.
fn square_net(m: usize, method: &str, extra: Json) -> Json {
    let mut relax = json!({ "method": method, "force_density_kn_m": 1.0, "density_kg_m3": 0.0, "area_load_kn_m2": 1.0, "invert": false, "tolerance": 1e-9 });
    relax
        .as_object_mut()
        .unwrap()
        .extend(extra.as_object().unwrap().clone());
    json!({ "heliform": 1, "nodes": {
        "f": { "type": "Footprint", "params": { "rectangle": { "span": m as f64, "length": m as f64 } } },
        "t": { "type": "Topology", "params": { "divisions": { "span": m, "length": m } } },
        "s": { "type": "Supports", "params": { "rules": [{ "select": "boundary", "fix": "pinned" }] } },
        "r": { "type": "Relax", "params": relax } },
        "links": [["f.footprint", "t.footprint"], ["t.mesh", "s.mesh"], ["t.mesh", "r.mesh"], ["s.supports", "r.supports"]] })
}

#[test]
fn relax_matches_the_force_density_poisson_solution() {
    // Unit area load on 1 m cells is P = 1 kN per interior vertex (tributary area 1 m2), q = 1:
    // the centre sag of the 20 x 20 net is 29.410684 P/q (the issue's series solution of
    // q (4 z_ij - sum of neighbours) = P).
    for method in ["force_density", "dynamic_relaxation"] {
        let e = run(square_net(20, method, json!({})));
        assert!(
            (number(&e, "r.rise_m") - 29.410684).abs() < 1e-4 * 29.410684,
            "{method}: {}",
            number(&e, "r.rise_m")
        );
        let shape = mesh(&e, "r.mesh");
        assert!(
            shape.vertices.iter().all(|v| v[2] <= 1e-12),
            "hanging, not inverted"
        );
    }
    let e = run(square_net(20, "force_density", json!({ "invert": true })));
    let shape = mesh(&e, "r.mesh");
    assert!(
        shape.vertices.iter().all(|v| v[2] >= -1e-12),
        "inverted: standing above the supports"
    );
    // The inverted net is in compression everywhere.
    let forces = e.output("r.edge_forces_kn").unwrap().as_numbers().unwrap();
    assert!(
        forces.iter().all(|&f| f <= 1e-9),
        "max edge force {}",
        forces.iter().cloned().fold(f64::MIN, f64::max)
    );
}

#[test]
fn a_target_rise_scales_the_load() {
    // Rise is linear in load for a force-density net: asking for 2 m gives exactly 2 m.
    let e = run(square_net(
        20,
        "force_density",
        json!({ "target_rise_m": 2.0 }),
    ));
    assert!((number(&e, "r.rise_m") - 2.0).abs() < 1e-9);
}

fn sun_case(behaviour: &str, weight: f64) -> Json {
    let mut doc = square_net(
        12,
        "dynamic_relaxation",
        json!({ "tolerance": 1e-7, "invert": true }),
    );
    let nodes = doc["nodes"].as_object_mut().unwrap();
    nodes.insert("base".into(), nodes["r"].clone());
    // One sun position low in the east, attracting within 28 m of a point 30 m from the centre:
    // the eastern part of the net feels it, the western part does not.
    nodes.insert(
        "sun".into(),
        json!({ "type": "SunPath", "params": { "location_from": "params", "latitude_deg": 0.0,
        "times": ["2025-03-20T08:00:00Z"], "above_horizon_only": true } }),
    );
    nodes.insert("b".into(), json!({ "type": behaviour, "params": { "strength": 5.0, "weight": weight, "sphere_radius_m": 30.0, "threshold_m": 28.0 } }));
    let links = doc["links"].as_array_mut().unwrap();
    links.extend([
        json!(["sun.sun", "b.sun"]),
        json!(["t.mesh", "b.mesh"]),
        json!(["b.behaviour", "r.behaviours"]),
        json!(["t.mesh", "base.mesh"]),
        json!(["s.supports", "base.supports"]),
    ]);
    doc
}

#[test]
fn sun_behaviours_pull_or_push_and_weight_zero_is_the_pure_form() {
    let e = run(sun_case("Photophilic", 0.0));
    assert_eq!(
        e.output("r.mesh").unwrap().content_hash(),
        e.output("base.mesh").unwrap().content_hash(),
        "weight 0 gives the pure form-found shape, bit for bit"
    );
    let base = mesh(&e, "base.mesh").vertices.clone();
    let sun: &heliform_nodes::values::SunPath = e.output("sun.sun").unwrap().downcast().unwrap();
    // Relax mirrors the attractor with the hanging form (invert), so compare in the hanging frame.
    let attractor = [
        sun.direction[0][0] * 30.0,
        sun.direction[0][1] * 30.0,
        -sun.direction[0][2] * 30.0,
    ];
    let dist = |p: &[f64; 3]| {
        ((p[0] - attractor[0]).powi(2)
            + (p[1] - attractor[1]).powi(2)
            + (p[2] - attractor[2]).powi(2))
        .sqrt()
    };
    for (behaviour, closer) in [("Photophilic", true), ("Photophobic", false)] {
        let e = run(sun_case(behaviour, 1.0));
        let moved: Vec<[f64; 3]> = mesh(&e, "r.mesh")
            .vertices
            .iter()
            .map(|v| [v[0], v[1], -v[2]])
            .collect();
        let base: Vec<[f64; 3]> = base.iter().map(|v| [v[0], v[1], -v[2]]).collect();
        // The free vertex nearest the attractor moves toward it (photophilic) or away (photophobic).
        let near = (0..base.len())
            .filter(|&i| base[i][2] < -1e-9)
            .min_by(|&a, &b| dist(&base[a]).total_cmp(&dist(&base[b])))
            .unwrap();
        assert_eq!(
            dist(&moved[near]) < dist(&base[near]),
            closer,
            "{behaviour}: {} -> {}",
            dist(&base[near]),
            dist(&moved[near])
        );
        assert_ne!(moved, base);
    }
}

#[test]
fn a_photophilic_relax_started_from_the_pure_form_finds_the_cold_shape() {
    // The sun case of the test above by Newton's method at a target rise, once started from
    // the pure form (`base.mesh` linked to `start`) and once cold. Both stop at the same two
    // tests (equilibrium to 1e-9 of the load, rise to 1e-9 of the target), which on this light
    // net leave far less than 1e-6 m between the shapes.
    let case = |start: bool| {
        let mut doc = sun_case("Photophilic", 1.0);
        for id in ["r", "base"] {
            let p = doc["nodes"][id]["params"].as_object_mut().unwrap();
            p.insert("method".into(), json!("newton"));
            p.insert("target_rise_m".into(), json!(3.0));
            p.insert("tolerance".into(), json!(1e-9));
        }
        if start {
            let links = doc["links"].as_array_mut().unwrap();
            links.push(json!(["base.mesh", "r.start"]));
        }
        run(doc)
    };
    let (warm, cold) = (case(true), case(false));
    let (a, b) = (
        &mesh(&warm, "r.mesh").vertices,
        &mesh(&cold, "r.mesh").vertices,
    );
    let gap = a
        .iter()
        .zip(b.iter())
        .flat_map(|(p, q)| (0..3).map(move |c| (p[c] - q[c]).abs()))
        .fold(0.0, f64::max);
    assert!(
        gap < 1e-6,
        "started from the pure form and cold differ by {gap} m"
    );
    for port in ["r.rise_m", "r.load_factor"] {
        let (w, c) = (number(&warm, port), number(&cold, port));
        assert!((w - c).abs() < 1e-6 * c, "{port}: {w} against {c}");
    }
    assert!((number(&warm, "r.rise_m") - 3.0).abs() <= 1e-9 * 3.0);
    let notes = warm
        .output("r.notes")
        .unwrap()
        .as_text()
        .unwrap()
        .to_string();
    assert!(notes.contains("started from the input `start`"), "{notes}");
}

#[test]
fn a_start_of_another_mesh_or_other_supports_is_an_error_naming_it() {
    // `start` from a 10 x 10 net on the 12 x 12 one; from the triangle pattern (the same
    // vertices, other faces); from the net hung from its corners only (its boundary moved).
    let mut doc = square_net(12, "dynamic_relaxation", json!({}));
    let nodes = doc["nodes"].as_object_mut().unwrap();
    nodes.insert(
        "t10".into(),
        json!({ "type": "Topology", "params": { "divisions": { "span": 10, "length": 10 } } }),
    );
    nodes.insert("tri".into(), json!({ "type": "Topology", "params": { "pattern": "triangle", "divisions": { "span": 12, "length": 12 } } }));
    nodes.insert("corners".into(), json!({ "type": "Supports", "params": { "rules": [{ "select": "corners", "fix": "pinned" }] } }));
    nodes.insert("hung".into(), nodes["r"].clone());
    for id in ["small", "other_faces", "moved"] {
        nodes.insert(id.into(), nodes["r"].clone());
    }
    let links = doc["links"].as_array_mut().unwrap();
    for l in [
        ["f.footprint", "t10.footprint"],
        ["f.footprint", "tri.footprint"],
        ["t.mesh", "corners.mesh"],
        ["t.mesh", "hung.mesh"],
        ["corners.supports", "hung.supports"],
        ["t10.mesh", "small.start"],
        ["tri.mesh", "other_faces.start"],
        ["hung.mesh", "moved.start"],
    ] {
        links.push(json!(l));
    }
    for id in ["small", "other_faces", "moved"] {
        links.push(json!(["t.mesh", format!("{id}.mesh")]));
        links.push(json!(["s.supports", format!("{id}.supports")]));
    }
    let e = run(doc);
    for (id, what) in [
        ("small", "has 121 vertices, the mesh 169"),
        ("other_faces", "has other faces than the mesh"),
        ("moved", "has support vertex"),
    ] {
        let err = error_of(&e, id);
        assert!(
            err.contains("input `start`")
                && err.contains(what)
                && err.contains("start from a shape of this mesh"),
            "{id}: {err}"
        );
    }
    assert_eq!(e.node("hung").unwrap().status, Status::Computed);
}

#[test]
fn an_unsupported_part_is_a_mechanism_error() {
    let doc = json!({ "heliform": 1, "nodes": {
        "f": { "type": "Footprint", "params": { "rectangle": { "span": 10, "length": 10 } } },
        "t": { "type": "Topology", "params": { "edge_length_m": 5 } },
        "s": { "type": "Supports", "params": { "rules": [{ "select": { "indices": [0] }, "fix": "pinned" }] } },
        "r": { "type": "Relax", "params": { "max_iterations": 50 } },
        "fe": { "type": "FEAnalysis" } },
        "links": [["f.footprint", "t.footprint"], ["t.mesh", "s.mesh"], ["t.mesh", "r.mesh"], ["s.supports", "r.supports"], ["t.mesh", "fe.mesh"], ["s.supports", "fe.supports"]] });
    let e = run(doc);
    // One pinned vertex: the net can still hang from it (it is connected), but not converge to a
    // finite shape quickly; the FE model has free rigid-body rotations.
    let fe = e.node("fe").unwrap();
    assert_eq!(fe.status, Status::Failed);
    assert!(
        fe.error.as_deref().unwrap().contains("rotation"),
        "{:?}",
        fe.error
    );
    let r = e.node("r").unwrap();
    assert_eq!(r.status, Status::Failed);
    assert!(
        r.error
            .as_deref()
            .unwrap()
            .contains("not converged within 50 iterations"),
        "{:?}",
        r.error
    );
}

/// The plate's load, 1 kN/m2 on 100 m2, and the reactions balancing it to 1e-9.
fn assert_plate_balanced(e: &Evaluation, case: &str) {
    let numbers = |port: &str| e.output(port).unwrap().as_numbers().unwrap().to_vec();
    let (applied, reactions) = (numbers("fe.applied_load_n"), numbers("fe.reaction_sum_n"));
    assert!((applied[2] + 100_000.0).abs() < 1e-6, "{case}");
    for k in 0..3 {
        assert!(
            (applied[k] + reactions[k]).abs() <= 1e-9 * 100_000.0,
            "{case}: component {k}"
        );
    }
}

/// A simply supported square plate (side 10 m, t = 0.1 m, E = 30 GPa, nu = 0.3) under 1 kN/m2.
fn plate(fix: &str) -> Json {
    json!({ "heliform": 1, "nodes": {
        "f": { "type": "Footprint", "params": { "rectangle": { "span": 10, "length": 10 } } },
        "t": { "type": "Topology", "params": { "divisions": { "span": 20, "length": 20 } } },
        "s": { "type": "Supports", "params": { "rules": [
            { "select": "boundary", "fix": if fix == "simple" { json!(["uz"]) } else { json!("fixed") } },
            { "select": "corners", "fix": ["ux", "uy"] } ] } },
        "fe": { "type": "FEAnalysis", "params": { "material": "custom", "youngs_modulus_pa": 30e9, "poisson_ratio": 0.3,
            "thickness_m": 0.1, "self_weight": false, "area_load_kn_m2": 1.0 } } },
        "links": [["f.footprint", "t.footprint"], ["t.mesh", "s.mesh"], ["t.mesh", "fe.mesh"], ["s.supports", "fe.supports"]] })
}

#[test]
fn fe_reproduces_timoshenkos_square_plates_and_balances_its_reactions() {
    // Timoshenko and Woinowsky-Krieger, Theory of Plates and Shells, tables 8 and 35:
    // w_max = 0.00406235 q a^4 / D (simply supported), 0.0012653 q a^4 / D (clamped).
    let d = 30e9 * 0.1f64.powi(3) / (12.0 * (1.0 - 0.09));
    let qa4_d = 1000.0 * 10.0f64.powi(4) / d;
    let cases = [("simple", 0.00406235), ("clamped", 0.0012653)];
    for ((fix, coefficient), (split, element)) in cases.into_iter().flat_map(|c| {
        [
            (c, ("shorter_diagonal", "flat")),
            (c, ("centre", "flat")),
            (c, ("quad4", "flat")),
            (c, ("quad4", "curved")),
        ]
    }) {
        let mut doc = plate(fix);
        doc["nodes"]["fe"]["params"]["quad_split"] = json!(split);
        doc["nodes"]["fe"]["params"]["quad_element"] = json!(element);
        let fix = format!("{fix}, {split}, {element}");
        let e = run(doc);
        let w = number(&e, "fe.max_displacement_m");

        assert!(
            (w / (coefficient * qa4_d) - 1.0).abs() < 0.02,
            "{fix}: {w} vs {}",
            coefficient * qa4_d
        );
        assert_plate_balanced(&e, &fix);
        let shell = mesh(&e, "fe.mesh");
        assert_eq!(shell.vertex_fields["displacement_m"].components, 3);
        assert_eq!(
            shell.face_fields["von_mises_max_pa"].values.len(),
            shell.face_count()
        );
        // 0.5 m squares split in two: right isosceles triangles, 45 deg and an aspect ratio of
        // (sqrt 2 + 1) / sqrt 3; every interior vertex joins four quads; the edge is supported
        // along its length: nothing for the notes.
        assert!((number(&e, "fe.min_angle_deg") - 45.0).abs() < 1e-9);
        let ratio = (2f64.sqrt() + 1.0) / 3f64.sqrt();
        assert!((number(&e, "fe.max_aspect_ratio") - ratio).abs() < 1e-9);
        assert_eq!(number(&e, "fe.irregular_vertices"), 0.0);
        assert_eq!(e.output("fe.notes").unwrap().as_text(), Some(""), "{fix}");
    }
}

#[test]
fn quad4_with_calculix_solves_a_quad_mesh_with_s4_shells() {
    // A mesh of quads only: CalculiX takes them as S4 with `quad4` (not the S6 triangles of
    // the shorter-diagonal split, whose numbers differ), within 2 % of Timoshenko's
    // 0.00406235 q a^4 / D as the heliform solver's plates above, with no note.
    let with_split = |split: &str| {
        let mut doc = plate("simple");
        doc["nodes"]["fe"]["params"]["quad_split"] = json!(split);
        doc["nodes"]["fe"]["params"]["engine"] = json!("calculix");
        run(doc)
    };
    let quad4 = with_split("quad4");
    let fe = quad4.node("fe").unwrap();
    if let Some(error) = fe
        .error
        .as_deref()
        .filter(|e| e.contains("CalculiX not found"))
    {
        eprintln!("SKIPPED: {error}");
        return;
    }
    assert_eq!(fe.status, Status::Computed, "{:?}", fe.error);
    let d = 30e9 * 0.1f64.powi(3) / (12.0 * (1.0 - 0.09));
    let w_ref = 0.00406235 * 1000.0 * 10.0f64.powi(4) / d;
    let w = number(&quad4, "fe.max_displacement_m");
    eprintln!("S4 plate: {w} vs {w_ref}");
    assert!((w / w_ref - 1.0).abs() < 0.02, "{w} vs {w_ref}");
    assert_eq!(quad4.output("fe.notes").unwrap().as_text(), Some(""));
    let split = with_split("shorter_diagonal");
    assert_ne!(
        number(&quad4, "fe.max_displacement_m"),
        number(&split, "fe.max_displacement_m")
    );
}

#[test]
fn the_heimberg_examples_run_and_the_photophilic_form_differs() {
    let registry = heliform_nodes::registry();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let graph = Graph::load(&dir.join("heimberg_fe.json"), &registry).unwrap();
    let mut session = Session::new(Arc::new(registry), FilePolicy::new(&dir));
    session.files.out_dir =
        std::env::temp_dir().join(format!("heliform-fe-{}", std::process::id()));
    let e = Evaluator::new().evaluate(&graph, &Request::All, &session);
    assert!(
        e.succeeded(),
        "{:?}",
        e.nodes()
            .filter(|n| n.error.is_some())
            .map(|n| (n.id.to_string(), n.error.clone()))
            .collect::<Vec<_>>()
    );
    assert_ne!(
        e.output("form.mesh").unwrap().content_hash(),
        e.output("form_base.mesh").unwrap().content_hash()
    );
    // Self-weight of 100 mm of 2400 kg/m3 concrete over the analysed area balances the reactions:
    // a (warped) quad face is a MITC4 quad on its mean plane, whose area is half the norm of the
    // diagonals' cross product; a triangle its own area.
    let shell = mesh(&e, "fe_base.mesh");
    let cross_norm = |u: [f64; 3], v: [f64; 3]| {
        ((u[1] * v[2] - u[2] * v[1]).powi(2)
            + (u[2] * v[0] - u[0] * v[2]).powi(2)
            + (u[0] * v[1] - u[1] * v[0]).powi(2))
        .sqrt()
    };
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let area: f64 = shell
        .faces()
        .map(|f| {
            let p = |k: usize| shell.vertices[f[k] as usize];
            match f.len() {
                4 => 0.5 * cross_norm(sub(p(2), p(0)), sub(p(3), p(1))),
                3 => 0.5 * cross_norm(sub(p(1), p(0)), sub(p(2), p(0))),
                n => panic!("the Heimberg mesh has a face of {n} vertices"),
            }
        })
        .sum();
    // Its ten supports (five along each long edge) have 1.5 m pads cut into the 2 m mesh, so no
    // support holds a single vertex, which the notes would say.
    let notes = e.output("fe_base.notes").unwrap().as_text().unwrap();
    assert!(!notes.contains("hold a single vertex"), "{notes}");
    let weight = area * 0.1 * 2400.0 * 9.81;
    let reactions = e
        .output("fe_base.reaction_sum_n")
        .unwrap()
        .as_numbers()
        .unwrap();
    assert!(
        (reactions[2] - weight).abs() < 1e-6 * weight,
        "{} vs {weight}",
        reactions[2]
    );
}

fn error_of(e: &Evaluation, node: &str) -> String {
    e.node(node)
        .unwrap()
        .error
        .clone()
        .unwrap_or_else(|| panic!("{node} should fail"))
        .to_string()
}

#[test]
fn force_density_notes_its_hand_over_and_a_long_solve_is_refused_up_front() {
    // Rest length twice the initial edge: force density's fixed point stalls, dynamic
    // relaxation finishes and the notes say so.
    let e = run(square_net(
        5,
        "force_density",
        json!({ "force_density_kn_m": null, "stiffness_kn_m": 100.0, "rest_length_factor": 2.0, "tolerance": 1e-6 }),
    ));
    assert!(e.output("r.converged").unwrap().as_bool().unwrap());
    let notes = e.output("r.notes").unwrap();
    assert!(
        format!("{notes:?}").contains("solved by dynamic relaxation"),
        "{notes:?}"
    );
    // 16 free vertices x 1e5 iterations = 1.6e6 vertex-iterations, over a limit of 1e6.
    let e = run(square_net(
        5,
        "dynamic_relaxation",
        json!({ "max_vertex_iterations": 1e6 }),
    ));
    let err = error_of(&e, "r");
    assert!(
        err.contains("max_vertex_iterations") && err.contains("1.60e6"),
        "{err}"
    );
}

/// An 8 x 8 m net of 1 m cells held at its four corners, hung under 1 kN/m2 and inverted, with
/// the nodes of the aimed sun behaviours around it.
fn aimed_case(extra_nodes: Json, extra_links: Json) -> Json {
    let mut doc = square_net(
        8,
        "dynamic_relaxation",
        json!({ "invert": true, "tolerance": 1e-9 }),
    );
    doc["nodes"]["s"]["params"] = json!({ "rules": [{ "select": "corners", "fix": "pinned" }] });
    let nodes = doc["nodes"].as_object_mut().unwrap();
    nodes.extend(extra_nodes.as_object().unwrap().clone());
    let links = doc["links"].as_array_mut().unwrap();
    links.extend(extra_links.as_array().unwrap().iter().cloned());
    doc
}

/// The initial mesh's vertices on the line y = -4 (the south edge; the footprint is centred).
fn south_edge(initial: &Mesh) -> Vec<usize> {
    (0..initial.vertex_count())
        .filter(|&i| (initial.vertices[i][1] + 4.0).abs() < 1e-9)
        .collect()
}

#[test]
fn an_edge_lift_raises_the_south_edge_to_its_arch() {
    // With a lift stiffness 1e6 times the force densities the edge vertices reach their targets
    // to about (the other forces at a vertex) / k, a few 1e-6 m here.
    let lift = |weight: f64| {
        aimed_case(
            json!({ "lift": { "type": "EdgeLift", "params": { "side": "south", "arch_height_m": 2.0, "stiffness_kn_m": 1e6, "weight": weight } } }),
            json!([
                ["t.mesh", "lift.mesh"],
                ["s.supports", "lift.supports"],
                ["lift.behaviour", "r.behaviours"]
            ]),
        )
    };
    let e = run(lift(1.0));
    assert_eq!(
        number(&e, "lift.vertex_count"),
        7.0,
        "the south edge between its corners"
    );
    let (initial, shape) = (mesh(&e, "t.mesh"), mesh(&e, "r.mesh"));
    let south = south_edge(initial);
    assert_eq!(south.len(), 9);
    for &i in &south {
        let s = (initial.vertices[i][0] + 4.0) / 8.0;
        let target = 2.0 * 4.0 * s * (1.0 - s);
        let z = shape.vertices[i][2];
        assert!(
            (z - target).abs() < 1e-4,
            "vertex {i}: {z} vs arch height {target}"
        );
    }
    // without the lift the hanging edge finds its own height (far from the arch: the lift, not
    // the form, put the crown at 2 m)
    let crown = south[4];
    let free = mesh(&run(lift(0.0)), "r.mesh").vertices[crown][2];
    assert!(
        (free - 2.0).abs() > 1.0,
        "without the lift the south crown is at {free} m"
    );
}

#[test]
fn sun_rays_on_the_south_strip_from_the_morning_sun() {
    // Eight winter-solstice hours at 46.8 N, 0 E, 08:30 to 15:30 UTC (solar noon is 11:58 UTC):
    // the morning window 90 to 180 degrees keeps 08:30 to 11:30.
    let times: Vec<String> = (8..16)
        .map(|h| format!("2025-12-21T{h:02}:30:00Z"))
        .collect();
    let doc = |weight: f64| {
        aimed_case(
            json!({
                "sun": { "type": "SunPath", "params": { "location_from": "params", "latitude_deg": 46.8, "times": times } },
                "morning": { "type": "SunFilter", "params": { "azimuth_from_deg": 90.0, "azimuth_to_deg": 180.0 } },
                "strip": { "type": "Agents", "params": { "region": "side", "side": "south", "depth_m": 0.0 } },
                "rays": { "type": "Photophilic", "params": { "field": "rays", "strength": 2.0, "weight": weight } }
            }),
            json!([
                ["sun.sun", "morning.sun"],
                ["morning.sun", "rays.sun"],
                ["t.mesh", "strip.mesh"],
                ["t.mesh", "rays.mesh"],
                ["strip.agents", "rays.agents"],
                ["rays.behaviour", "r.behaviours"]
            ]),
        )
    };
    let e = run(doc(1.0));
    assert_eq!(number(&e, "sun.count"), 8.0);
    assert_eq!(number(&e, "morning.count"), 4.0);
    assert_eq!(number(&e, "strip.count"), 9.0, "the south row");
    let moved = mesh(&e, "r.mesh").vertices.clone();
    let pure = mesh(&run(doc(0.0)), "r.mesh").vertices.clone();
    // the morning sun is low in the south-east: the strip's middle vertex moves toward it
    // (south and east, and up in the standing shell)
    let i = south_edge(mesh(&e, "t.mesh"))[4];
    let d: Vec<f64> = (0..3).map(|c| moved[i][c] - pure[i][c]).collect();
    assert!(d[0] > 0.0 && d[1] < 0.0 && d[2] > 0.0, "{d:?}");
    // an empty region is an error naming the param
    let mut bad = doc(1.0);
    bad["nodes"]["strip"]["params"] =
        json!({ "region": "polygon", "polygon": [[100.0, 100.0], [101.0, 100.0], [101.0, 101.0]] });
    let e = run(bad);
    let err = e.node("strip").unwrap().error.clone().unwrap_or_default();
    assert!(
        err.contains("polygon") && err.contains("selects no vertex"),
        "{err}"
    );
}

#[test]
fn corner_footings_on_a_hanging_form_are_not_a_mechanism() {
    // A net hung from short boundary segments at its four corners (each corner and its two
    // boundary neighbours pinned, the way a footing holds a shell), analysed on the same
    // supports. Split along their shorter diagonals, the doubly curved quads leave corners in a
    // single triangle with all three vertices pinned: its rotations are held by that triangle's
    // bending stiffness, so this is no mechanism. The MITC4 quads (the default) hold it too.
    let mut points = Vec::new();
    // The footprint is centred on the origin.
    for (cx, cy) in [(-5.0, -5.0), (5.0, -5.0), (5.0, 5.0), (-5.0, 5.0)] {
        let (sx, sy) = (
            if cx > 0.0 { -1.25 } else { 1.25 },
            if cy > 0.0 { -1.25 } else { 1.25 },
        );
        points.extend([[cx, cy, 0.0], [cx + sx, cy, 0.0], [cx, cy + sy, 0.0]]);
    }
    let doc = json!({ "heliform": 1, "nodes": {
        "f": { "type": "Footprint", "params": { "rectangle": { "span": 10, "length": 10 } } },
        "t": { "type": "Topology", "params": { "divisions": { "span": 8, "length": 8 } } },
        "s": { "type": "Supports", "params": { "rules": [{ "select": { "nearest": points }, "fix": "pinned" }] } },
        "r": { "type": "Relax", "params": { "method": "force_density", "force_density_kn_m": 1.0, "area_load_kn_m2": 1.0, "target_rise_m": 2.0, "min_face_area_fraction": 1e-6 } },
        "s2": { "type": "Supports", "params": { "rules": [{ "select": { "nearest": points }, "fix": "pinned" }] } },
        "fe": { "type": "FEAnalysis", "params": { "thickness_m": 0.1, "quad_split": "shorter_diagonal" } },
        "fe_quad4": { "type": "FEAnalysis", "params": { "thickness_m": 0.1, "quad_element": "flat" } },
        "fe_curved": { "type": "FEAnalysis", "params": { "thickness_m": 0.1, "quad_element": "curved" } } },
        "links": [["f.footprint", "t.footprint"], ["t.mesh", "s.mesh"], ["t.mesh", "r.mesh"], ["s.supports", "r.supports"],
                  ["r.mesh", "s2.mesh"], ["r.mesh", "fe.mesh"], ["s2.supports", "fe.supports"],
                  ["r.mesh", "fe_quad4.mesh"], ["s2.supports", "fe_quad4.supports"],
                  ["r.mesh", "fe_curved.mesh"], ["s2.supports", "fe_curved.supports"]] });
    let e = run(doc);
    let shell = mesh(&e, "r.mesh");
    let (triangles, _) = shell.triangles_with_faces();
    let corner_in_one_triangle = (0..shell.vertex_count() as u32).any(|v| {
        let p = shell.vertices[v as usize];
        let at_corner = (p[0].abs() - 5.0).abs() < 1e-6 && (p[1].abs() - 5.0).abs() < 1e-6;
        at_corner && triangles.iter().filter(|t| t.contains(&v)).count() == 1
    });
    assert!(
        corner_in_one_triangle,
        "no corner sits in a single triangle: the test would not test"
    );
    for fe in ["fe", "fe_quad4", "fe_curved"] {
        let w = number(&e, &format!("{fe}.max_displacement_m"));
        assert!(w.is_finite() && w > 0.0, "{fe}: {w}");
    }
    // The curved quad on the same doubly curved quads: another element (on a flat plate the
    // two coincide), close to the flat one (on the shallow dome at 8 divisions they differ by
    // 7 %, docs/structure.md).
    let (flat, curved) = (
        number(&e, "fe_quad4.max_displacement_m"),
        number(&e, "fe_curved.max_displacement_m"),
    );
    let difference = (curved / flat - 1.0).abs();
    assert!(difference > 1e-6 && difference < 0.15, "{curved} vs {flat}");
}

/// Bearings under the four corners of the square plate (1 m radius, a quarter disc each):
/// the bearings carry the whole load (reactions balance to 1e-9, triangles and quads),
/// and CalculiX is refused with the fix named.
#[test]
fn bearing_pads_carry_the_plate_and_balance_its_load() {
    let mut doc = plate("simple");
    doc["nodes"]["s"]["params"]["rules"] = json!([{ "select": "corners", "fix": "pinned" }]);
    for split in ["shorter_diagonal", "quad4"] {
        let p = &mut doc["nodes"]["fe"]["params"];
        p["quad_split"] = json!(split);
        p["support_pad"] = json!("bearing");
        p["support_pad_radius_m"] = json!(1.0);
        p["pad_bearing_stiffness_n_m3"] = json!(1e9);
        let e = run(doc.clone());
        assert_plate_balanced(&e, split);
        assert!(number(&e, "fe.max_displacement_m").is_finite());
    }
    doc["nodes"]["fe"]["params"]["engine"] = json!("calculix");
    let e = run(doc);
    assert!(
        error_of(&e, "fe").contains("does not take bearings"),
        "{}",
        error_of(&e, "fe")
    );
}

/// The zones `max_von_mises_outside_supports_pa` leaves out reach `support_pad_radius_m +
/// stress_exclusion_radius_m` from each support vertex: on a flat plate pinned at its corners
/// (where straight-line and along-the-mesh distances agree) the node's maximum and its place
/// equal the largest of the exported recovered field over the vertices beyond that distance and
/// the points where an edge crosses it (the field linear along the edge), found here directly;
/// the zones are wide enough to take in the free edges' midpoints, where the plate's stress
/// peaks, so a zone of the pad alone or of the exclusion alone gives another maximum.
#[test]
fn the_stress_outside_the_support_zones_leaves_out_pad_plus_exclusion() {
    let mut doc = plate("simple");
    doc["nodes"]["s"]["params"]["rules"] = json!([{ "select": "corners", "fix": "pinned" }]);
    let (pad, exclusion) = (1.0, 4.6);
    let p = &mut doc["nodes"]["fe"]["params"];
    p["support_pad_radius_m"] = json!(pad);
    p["stress_exclusion_radius_m"] = json!(exclusion);
    let e = run(doc);
    let m = mesh(&e, "fe.mesh");
    let field = &m.vertex_fields["recovered_von_mises_max_pa"].values;
    let (lo, hi) = m
        .vertices
        .iter()
        .fold(([f64::MAX; 2], [f64::MIN; 2]), |(lo, hi), v| {
            (
                [lo[0].min(v[0]), lo[1].min(v[1])],
                [hi[0].max(v[0]), hi[1].max(v[1])],
            )
        });
    let corners = [
        [lo[0], lo[1]],
        [hi[0], lo[1]],
        [hi[0], hi[1]],
        [lo[0], hi[1]],
    ];
    let near = |p: [f64; 2]| {
        corners
            .iter()
            .map(|c| ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2)).sqrt())
            .fold(f64::MAX, f64::min)
    };
    let expected = |radius: f64| {
        let mut best = (f64::MIN, [0.0; 2]);
        for (i, v) in m.vertices.iter().enumerate() {
            if near([v[0], v[1]]) > radius && field[i] > best.0 {
                best = (field[i], [v[0], v[1]]);
            }
        }
        for f in m.faces() {
            for k in 0..f.len() {
                let (a, b) = (f[k] as usize, f[(k + 1) % f.len()] as usize);
                let (pa, pb) = (m.vertices[a], m.vertices[b]);
                let at = |s: f64| [pa[0] + s * (pb[0] - pa[0]), pa[1] + s * (pb[1] - pa[1])];
                // where the edge crosses the circle about each corner, by bisection
                for c in &corners {
                    let d = |s: f64| {
                        let x = at(s);
                        ((x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2)).sqrt() - radius
                    };
                    if d(0.0).signum() == d(1.0).signum() {
                        continue;
                    }
                    let (mut s0, mut s1) = (0.0, 1.0);
                    for _ in 0..80 {
                        let s = 0.5 * (s0 + s1);
                        if d(s).signum() == d(0.0).signum() {
                            s0 = s
                        } else {
                            s1 = s
                        }
                    }
                    let s = 0.5 * (s0 + s1);
                    let value = (1.0 - s) * field[a] + s * field[b];
                    if near(at(s)) >= radius * (1.0 - 1e-9) && value > best.0 {
                        best = (value, at(s));
                    }
                }
            }
        }
        best
    };
    let best = expected(pad + exclusion);
    let node = number(&e, "fe.max_von_mises_outside_supports_pa");
    assert!(
        (node - best.0).abs() <= 1e-9 * best.0,
        "{node} against {}",
        best.0
    );
    let at = e
        .output("fe.max_von_mises_outside_supports_at")
        .unwrap()
        .as_numbers()
        .unwrap()
        .to_vec();
    let gap = ((at[0] - best.1[0]).powi(2) + (at[1] - best.1[1]).powi(2)).sqrt();
    assert!(gap < 1e-6, "at {at:?}, expected {:?}", best.1);
    for other in [pad, exclusion] {
        let o = expected(other).0;
        assert!(
            o > 1.01 * best.0,
            "a zone of {other} m gives {o}, not above {}",
            best.0
        );
    }
}

/// Pads cut into the mesh (`support_pad_outline = conforming`) on the corner-pinned square
/// plate: every hold and quad split balances the load; the reactions are at the mesh's own
/// vertices, the outline's moved to their support statically (the moments about the plate's
/// centre balance to 1e-9 of the load times the half-side, as the uniform load's resultant
/// acts there); the output mesh is the input mesh.
#[test]
fn conforming_pads_balance_the_plate_at_the_mesh_vertices() {
    let mut doc = plate("simple");
    doc["nodes"]["s"]["params"]["rules"] = json!([{ "select": "corners", "fix": "pinned" }]);
    for (split, hold) in [
        ("quad4", "each_vertex"),
        ("shorter_diagonal", "each_vertex"),
        ("centre", "each_vertex"),
        ("quad4", "rigid_footing"),
        ("quad4", "bearing"),
    ] {
        let case = format!("{split}, {hold}");
        let p = &mut doc["nodes"]["fe"]["params"];
        p["quad_split"] = json!(split);
        p["support_pad"] = json!(hold);
        p["support_pad_radius_m"] = json!(1.3);
        p["support_pad_outline"] = json!("conforming");
        p["pad_bearing_stiffness_n_m3"] = json!(1e9);
        let e = run(doc.clone());
        assert_plate_balanced(&e, &case);
        let m = mesh(&e, "fe.mesh");
        assert_eq!(m.vertices.len(), 21 * 21, "{case}");
        let c: [f64; 3] = std::array::from_fn(|k| {
            m.vertices.iter().map(|v| v[k]).sum::<f64>() / m.vertices.len() as f64
        });
        let reactions = e.output("fe.reactions").unwrap().as_json().unwrap().clone();
        let mut moment = [0.0; 3];
        for r in reactions.as_array().unwrap() {
            let v = r["vertex"].as_u64().unwrap() as usize;
            assert!(v < m.vertices.len(), "{case}: reaction at {v}");
            let f: Vec<f64> = (0..3).map(|k| r["force_n"][k].as_f64().unwrap()).collect();
            let mm: Vec<f64> = (0..3)
                .map(|k| r["moment_nm"][k].as_f64().unwrap())
                .collect();
            let d: Vec<f64> = (0..3).map(|k| m.vertices[v][k] - c[k]).collect();
            moment[0] += d[1] * f[2] - d[2] * f[1] + mm[0];
            moment[1] += d[2] * f[0] - d[0] * f[2] + mm[1];
            moment[2] += d[0] * f[1] - d[1] * f[0] + mm[2];
        }
        for (k, x) in moment.iter().enumerate() {
            assert!(
                x.abs() <= 1e-9 * 100_000.0 * 5.0,
                "{case}: moment {k} = {x}"
            );
        }
        assert!(number(&e, "fe.pad_vertices") > 4.0 * 3.0, "{case}");
    }
    // A pad under the mesh spacing (0.5 m) holds a quarter disc when cut in, the corner alone
    // with the vertex rule, which the notes say.
    let p = &mut doc["nodes"]["fe"]["params"];
    p["support_pad"] = json!("each_vertex");
    p["support_pad_radius_m"] = json!(0.3);
    for (outline, single) in [("conforming", false), ("vertices", true)] {
        doc["nodes"]["fe"]["params"]["support_pad_outline"] = json!(outline);
        let e = run(doc.clone());
        assert_plate_balanced(&e, outline);
        let notes = e.output("fe.notes").unwrap().as_text().unwrap().to_string();
        assert_eq!(
            notes.contains("4 support(s) hold a single vertex each"),
            single,
            "{outline}: {notes}"
        );
    }
}
