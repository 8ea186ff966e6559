//! The site and sun nodes through the engine, as a graph file uses them.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use heliform_graph::{
    Evaluation, Evaluator, FilePolicy, Graph, GraphFile, Request, Session, Status,
};
use heliform_nodes::kernels::geometry::mesh::Mesh;
use heliform_nodes::values::SunPath;
use serde_json::{json, Value as Json};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

fn session_in(dir: &Path) -> Session {
    Session::new(Arc::new(heliform_nodes::registry()), FilePolicy::new(dir))
}

/// Builds a graph from JSON (nodes and links) and evaluates it in `dir`.
fn run_in(dir: &Path, doc: Json) -> (Graph, Evaluation) {
    let file = GraphFile::parse(&doc.to_string()).unwrap();
    let session = session_in(dir);
    let graph = Graph::from_file(&file, &session.registry).unwrap_or_else(|e| panic!("{e}"));
    let e = Evaluator::new().evaluate(&graph, &Request::All, &session);
    (graph, e)
}

fn run(doc: Json) -> Evaluation {
    run_in(&examples(), doc).1
}

fn number(e: &Evaluation, port: &str) -> f64 {
    let (node, _) = port.split_once('.').unwrap();
    let n = e.node(node).unwrap();
    assert_eq!(n.status, Status::Computed, "{node}: {:?}", n.error);
    e.output(port).unwrap().as_number().unwrap()
}

fn load_error(doc: Json) -> String {
    let file = GraphFile::parse(&doc.to_string()).unwrap();
    match Graph::from_file(&file, &heliform_nodes::registry()) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_heimberg_site_example() {
    let registry = heliform_nodes::registry();
    let graph = Graph::load(&examples().join("heimberg_site.json"), &registry).unwrap();
    let e = Evaluator::new().evaluate(&graph, &Request::All, &session_in(&examples()));
    assert!(e.succeeded());
    // 48 x 72 m at 2 m: 24 x 36 quads.
    assert_eq!(number(&e, "mesh.face_count"), 864.0);
    assert_eq!(number(&e, "mesh.vertex_count"), 25.0 * 37.0);
    assert_eq!(number(&e, "footprint.area_m2"), 48.0 * 72.0);
    let mesh: &Mesh = e.output("mesh.mesh").unwrap().downcast().unwrap();
    let supports = e.output("supports.supports").unwrap().to_json();
    let mut at: Vec<[f64; 2]> = supports
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let v = mesh.vertices[s["vertex"].as_u64().unwrap() as usize];
            [v[0], v[1]]
        })
        .collect();
    at.sort_by(|a, b| a.partial_cmp(b).unwrap());
    // Five per long side (x = +-24), equally spaced over the 72 m length, corners included.
    let expected: Vec<[f64; 2]> = [-24.0, 24.0]
        .iter()
        .flat_map(|&x| [-36.0, -18.0, 0.0, 18.0, 36.0].map(|y| [x, y]))
        .collect();
    assert_eq!(at, expected);
    assert_eq!(supports[0]["fix"], json!(["ux", "uy", "uz"]));
    // The provider's annual sum for the shipped PVGIS file (examples/weather/README.md).
    assert!((number(&e, "weather.global_horizontal_kwh_m2") - 1435.9).abs() < 0.1);
    // Noon altitude at the June solstice: 90 - 46.7927 + 23.44 = 66.65 degrees (refraction adds ~0.007).
    assert!((number(&e, "sun.max_altitude_deg") - 66.65).abs() < 0.05);
    let sun: &SunPath = e.output("sun.sun").unwrap().downcast().unwrap();
    assert!(sun.has_irradiation() && sun.altitude_deg.iter().all(|&a| a > 0.0));
    // Daytime hours carry nearly all of the irradiation (what is lost is sunrise/sunset hours).
    let ghi: f64 = sun.global_horizontal_wh_m2.iter().sum::<f64>() / 1000.0;
    assert!(ghi > 0.99 * 1435.9 && ghi <= 1435.9, "{ghi}");
}

fn spa_case(algorithm: &str) -> Json {
    json!({ "heliform": 1, "nodes": { "sun": { "type": "SunPath", "params": {
        "location_from": "params", "latitude_deg": 39.742476, "longitude_deg": -105.1786, "elevation_m": 1830.14,
        "pressure_hpa": 820.0, "temperature_c": 11.0, "delta_t_s": 67.0, "refraction_deg": 0.5667,
        "times": ["2003-10-17T12:30:30-07:00"], "algorithm": algorithm, "above_horizon_only": false } } } })
}

#[test]
fn sun_path_reproduces_the_spa_paper_test_case() {
    // Reda and Andreas (2004), NREL/TP-560-34302, Table A5.1: zenith 50.111622, azimuth 194.340241.
    let e = run(spa_case("spa"));
    let sun: &SunPath = e.output("sun.sun").unwrap().downcast().unwrap();
    assert!(
        (sun.zenith_deg[0] - 50.111622).abs() < 1e-5,
        "{}",
        sun.zenith_deg[0]
    );
    assert!(
        (sun.azimuth_deg[0] - 194.340241).abs() < 1e-5,
        "{}",
        sun.azimuth_deg[0]
    );
    let [x, y, z] = sun.direction[0];
    assert!(((x * x + y * y + z * z) - 1.0).abs() < 1e-12);
    assert!(
        x < 0.0 && y < 0.0,
        "azimuth 194 degrees is south-south-west"
    );
    // The fast algorithm is within its documented bounds.
    let e = run(spa_case("fast"));
    let fast: &SunPath = e.output("sun.sun").unwrap().downcast().unwrap();
    assert!((fast.zenith_deg[0] - 50.111622).abs() < 0.013);
    assert!((fast.azimuth_deg[0] - 194.340241).abs() < 0.16);
}

fn polar(latitude: f64, day: &str) -> Evaluation {
    run(
        json!({ "heliform": 1, "nodes": { "sun": { "type": "SunPath", "params": {
        "location_from": "params", "latitude_deg": latitude, "longitude_deg": 15.0,
        "period": { "year": 2025, "start": day, "end": day, "hours": [0, 24], "step_minutes": 60, "offset_minutes": 30 } } } } }),
    )
}

#[test]
fn polar_day_and_polar_night() {
    // Upper culmination altitude is 90 - |latitude - declination| (declination +-23.44 at the
    // solstices): 33.44 degrees at 80 N in June (lower culmination 80 + 23.44 - 90 = 13.44 > 0, so
    // up all day) and -13.44 in December (never up); 80 S mirrors it. Mid-hour samples miss the
    // culmination by up to 30 minutes, under 0.1 degrees this close to the pole.
    for (lat, day, up, noon) in [
        (80.0, "06-21", 24.0, 33.44),
        (80.0, "12-21", 0.0, -13.44),
        (-80.0, "12-21", 24.0, 33.44),
        (-80.0, "06-21", 0.0, -13.44),
    ] {
        let e = polar(lat, day);
        assert_eq!(number(&e, "sun.count"), up, "{lat} {day}");
        let max = number(&e, "sun.max_altitude_deg");
        assert!((max - noon).abs() < 0.2, "{lat} {day}: {max} vs {noon}");
    }
}

#[test]
fn equator_at_the_equinox() {
    // 2024 March equinox 03:06 UTC (USNO): at the equator and longitude 0 the noon sun is within
    // half a degree of the zenith.
    let e = run(
        json!({ "heliform": 1, "nodes": { "sun": { "type": "SunPath", "params": {
        "location_from": "params", "latitude_deg": 0.0, "longitude_deg": 0.0,
        "period": { "year": 2024, "start": "03-20", "end": "03-20", "hours": [11, 13], "step_minutes": 1 } } } } }),
    );
    assert!(number(&e, "sun.max_altitude_deg") > 89.5);
}

#[test]
fn weather_errors_name_the_line_and_the_node() {
    let dir = std::env::temp_dir().join(format!("heliform-weather-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good =
        std::fs::read_to_string(examples().join("weather/tmy_45.000_8.000_2005_2023.epw")).unwrap();
    let mut lines: Vec<&str> = good.lines().collect();
    let broken = lines[100].replacen(',', ",x", 1);
    lines[100] = &broken;
    std::fs::write(dir.join("bad.epw"), lines.join("\n")).unwrap();
    let (_, e) = run_in(
        &dir,
        json!({ "heliform": 1, "nodes": {
        "w": { "type": "Weather", "params": { "path": "bad.epw" } },
        "sun": { "type": "SunPath" } }, "links": [["w.weather", "sun.weather"]] }),
    );
    let w = e.node("w").unwrap();
    assert_eq!(w.status, Status::Failed);
    let msg = w.error.clone().unwrap();
    assert!(
        msg.starts_with("param `path`: ") && msg.contains("bad.epw") && msg.contains("line 101"),
        "{msg}"
    );
    assert_eq!(e.node("sun").unwrap().status, Status::Blocked);
    // A path that leaves the graph's folder is refused.
    let (_, e) = run_in(
        &dir,
        json!({ "heliform": 1, "nodes": { "w": { "type": "Weather", "params": { "path": "../../etc/x.epw" } } } }),
    );
    assert!(e
        .node("w")
        .unwrap()
        .error
        .as_deref()
        .unwrap()
        .contains("outside the graph's folder"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_footprints_and_meshes_are_load_errors_naming_the_param() {
    let fp = |params: Json| json!({ "heliform": 1, "nodes": { "f": { "type": "Footprint", "params": params } } });
    let cases = [
        (
            json!({ "polygon": [[0, 0], [1, 0]] }),
            "node `f`, param `polygon`",
        ),
        (
            json!({ "polygon": [[0, 0], [10, 10], [10, 0], [0, 10]] }),
            "intersect",
        ),
        (
            json!({ "polygon": [[0, 0], [5, 0], [10, 0]] }),
            "param `polygon`",
        ),
        (
            json!({ "rectangle": { "span": 0, "length": 72 } }),
            "param `rectangle`",
        ),
        (
            json!({ "rectangle": { "span": 48, "length": 72 }, "polygon": [[0, 0], [1, 0], [0, 1]] }),
            "not both",
        ),
        (json!({}), "give a `rectangle`"),
        (
            json!({ "rectangle": { "span": 48, "lenght": 72 } }),
            "unknown field `lenght`",
        ),
    ];
    for (params, want) in cases {
        let err = load_error(fp(params.clone()));
        assert!(err.contains(want), "{params}: {err}");
    }
    let mesh = |params: Json| {
        json!({ "heliform": 1, "nodes": {
        "f": { "type": "Footprint", "params": { "rectangle": { "span": 48, "length": 72 } } },
        "m": { "type": "Topology", "params": params } }, "links": [["f.footprint", "m.footprint"]] })
    };
    let e = run(mesh(json!({ "edge_length_m": 0.01, "max_vertices": 1000 })));
    assert!(e
        .node("m")
        .unwrap()
        .error
        .as_deref()
        .unwrap()
        .contains("more than the limit of 1000"));
    assert!(load_error(mesh(json!({ "pattern": "quads" }))).contains("did you mean `quad`?"));
    let e = run(mesh(
        json!({ "divisions": { "span": 4, "length": 6 }, "pattern": "triangle" }),
    ));
    assert_eq!(number(&e, "m.face_count"), 48.0);
}

#[test]
fn support_rules_that_select_nothing_are_errors() {
    let e = run(json!({ "heliform": 1, "nodes": {
        "f": { "type": "Footprint", "params": { "rectangle": { "span": 10, "length": 20 } } },
        "m": { "type": "Topology" },
        "s": { "type": "Supports", "params": { "rules": [
            { "select": "corners", "fix": "fixed" },
            { "select": { "plane": { "axis": "x", "value": 100.0, "tolerance": 1e-6 } }, "fix": ["uz"] } ] } } },
        "links": [["f.footprint", "m.footprint"], ["m.mesh", "s.mesh"]] }));
    let err = e.node("s").unwrap().error.clone().unwrap();
    assert!(
        err.contains("rule 1") && err.contains("selects no vertex"),
        "{err}"
    );
}

#[test]
fn meshes_export_and_import_round_trip_inside_the_folders() {
    let dir = std::env::temp_dir().join(format!("heliform-meshio-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let doc = json!({ "heliform": 1, "nodes": {
        "f": { "type": "Footprint", "params": { "polygon": [[0, 0], [30, 0], [30, 10], [10, 10], [10, 25], [0, 25]] } },
        "m": { "type": "Topology", "params": { "pattern": "triangle", "edge_length_m": 2.5 } },
        "obj": { "type": "MeshExport", "params": { "path": "shell.obj" } },
        "ply": { "type": "MeshExport", "params": { "path": "out/shell.ply" } },
        "escape": { "type": "MeshExport", "params": { "path": "../shell.obj" } } },
        "links": [["f.footprint", "m.footprint"], ["m.mesh", "obj.mesh"], ["m.mesh", "ply.mesh"], ["m.mesh", "escape.mesh"]] });
    let (_, e) = run_in(&dir, doc);
    assert!(e
        .node("escape")
        .unwrap()
        .error
        .as_deref()
        .unwrap()
        .contains("outside the output folder"));
    assert!(dir.join("out/shell.ply").is_file());
    let original: &Mesh = e.output("m.mesh").unwrap().downcast().unwrap();
    // The L-shape's area, 30 x 10 + 10 x 15.
    assert!((original.area() - 450.0).abs() < 1e-9);
    let (_, e) = run_in(
        &dir,
        json!({ "heliform": 1, "nodes": { "i": { "type": "MeshImport", "params": { "path": "shell.obj" } } } }),
    );
    let imported: &Mesh = e.output("i.mesh").unwrap().downcast().unwrap();
    assert_eq!(imported.vertex_count(), original.vertex_count());
    assert_eq!(imported.face_count(), original.face_count());
    assert!((imported.area() - 450.0).abs() < 1e-9);
    std::fs::write(dir.join("broken.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
    let (_, e) = run_in(
        &dir,
        json!({ "heliform": 1, "nodes": { "i": { "type": "MeshImport", "params": { "path": "broken.obj" } } } }),
    );
    assert!(
        e.node("i")
            .unwrap()
            .error
            .as_deref()
            .unwrap()
            .contains("line 3"),
        "{:?}",
        e.node("i").unwrap().error
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sun_positions_do_not_depend_on_the_thread_count() {
    let file =
        GraphFile::parse(&std::fs::read_to_string(examples().join("heimberg_site.json")).unwrap())
            .unwrap();
    let session = session_in(&examples());
    let graph = Graph::from_file(&file, &session.registry).unwrap();
    let hash = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let e = pool.install(|| Evaluator::new().evaluate(&graph, &Request::All, &session));
        e.output("sun.sun").unwrap().content_hash()
    };
    assert_eq!(hash(1), hash(2));
}

#[test]
fn a_weather_file_edited_on_disk_is_read_again_by_a_long_lived_evaluator() {
    // The editor keeps one evaluator: a file a node reads is part of its cache key (size and
    // modification time), a file it writes is not (else every run would write it again).
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("weather_edit");
    std::fs::create_dir_all(&dir).unwrap();
    let epw = examples().join("weather/tmy_45.000_8.000_2005_2023.epw");
    let text = std::fs::read_to_string(&epw).unwrap();
    std::fs::write(dir.join("w.epw"), &text).unwrap();
    let doc = json!({ "heliform": 1, "nodes": {
        "w": { "type": "Weather", "params": { "path": "w.epw", "timestamps": "utc" } },
        "f": { "type": "Footprint", "params": { "rectangle": { "span": 4, "length": 4 } } },
        "t": { "type": "Topology", "params": { "edge_length_m": 2 } },
        "x": { "type": "MeshExport", "params": { "path": "m.obj" } } },
        "links": [["f.footprint", "t.footprint"], ["t.mesh", "x.mesh"]] });
    let session = session_in(&dir);
    let graph = Graph::from_file(
        &GraphFile::parse(&doc.to_string()).unwrap(),
        &session.registry,
    )
    .unwrap();
    let mut ev = Evaluator::new();
    let first = ev.evaluate(&graph, &Request::All, &session);
    let t0 = number(&first, "w.mean_dry_bulb_c");
    let again = ev.evaluate(&graph, &Request::All, &session);
    assert_eq!(again.node("w").unwrap().status, Status::Cached);
    assert_eq!(again.node("x").unwrap().status, Status::Cached);
    // Every dry bulb 1 K warmer: the mean moves by 1 K (field 7 of each data row).
    let warmer: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i < 8 {
                return l.to_string();
            }
            let mut f: Vec<String> = l.split(',').map(String::from).collect();
            let t: f64 = f[6].parse().unwrap();
            f[6] = format!("{:.2}", t + 1.0);
            f.join(",")
        })
        .collect();
    // A different length too, so the stamp changes even on a coarse file-system clock.
    std::fs::write(dir.join("w.epw"), warmer.join("\n") + "\n\n").unwrap();
    let edited = ev.evaluate(&graph, &Request::All, &session);
    assert_eq!(edited.node("w").unwrap().status, Status::Computed);
    assert!((number(&edited, "w.mean_dry_bulb_c") - t0 - 1.0).abs() < 1e-6);
}

#[test]
fn an_empty_times_list_is_an_error_naming_the_param() {
    let e = run(json!({ "heliform": 1, "nodes": {
        "sun": { "type": "SunPath", "params": { "location_from": "params", "latitude_deg": 45, "times": [] } } },
        "links": [] }));
    let s = e.node("sun").unwrap();
    assert_eq!(s.status, Status::Failed);
    let msg = s.error.as_ref().unwrap().to_string();
    assert!(msg.contains("times") && msg.contains("no instant"), "{msg}");
}

#[test]
fn a_leap_year_weather_file_loses_29_february_with_a_note() {
    // The reference file with 29 February inserted after 28 February (its rows copied, 10 K
    // warmer and twice the global horizontal, so a leftover would show): the node must give
    // the 365-day file's sums and mean, and say what it left out.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("weather_leap");
    std::fs::create_dir_all(&dir).unwrap();
    let epw = examples().join("weather/tmy_45.000_8.000_2005_2023.epw");
    let text = std::fs::read_to_string(&epw).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // 8 header lines, January (744 rows), February 1..28 (672 rows).
    let split = 8 + 744 + 672;
    let mut leap: Vec<String> = lines[..split].iter().map(|l| l.to_string()).collect();
    for row in &lines[split - 24..split] {
        let mut f: Vec<String> = row.split(',').map(String::from).collect();
        assert_eq!((f[1].as_str(), f[2].as_str()), ("2", "28"));
        f[0] = "2008".into();
        f[2] = "29".into();
        f[6] = format!("{:.2}", f[6].parse::<f64>().unwrap() + 10.0);
        f[13] = format!("{:.0}", 2.0 * f[13].parse::<f64>().unwrap());
        leap.push(f.join(","));
    }
    leap.extend(lines[split..].iter().map(|l| l.to_string()));
    assert_eq!(leap.len() - 8, 8784);
    std::fs::write(dir.join("leap.epw"), leap.join("\n") + "\n").unwrap();
    std::fs::write(dir.join("common.epw"), &text).unwrap();
    let doc = |path: &str| {
        json!({ "heliform": 1, "nodes": {
            "w": { "type": "Weather", "params": { "path": path, "timestamps": "utc" } } },
            "links": [] })
    };
    let (_, common) = run_in(&dir, doc("common.epw"));
    let (_, leap) = run_in(&dir, doc("leap.epw"));
    for port in [
        "w.mean_dry_bulb_c",
        "w.global_horizontal_kwh_m2",
        "w.direct_normal_kwh_m2",
        "w.missing_values",
    ] {
        assert_eq!(number(&leap, port), number(&common, port), "{port}");
    }
    let notes = leap
        .output("w.notes")
        .unwrap()
        .as_text()
        .unwrap()
        .to_string();
    assert!(notes.contains("29 February left out (24 rows)"), "{notes}");
    assert_eq!(common.output("w.notes").unwrap().as_text(), Some(""));
}
