//! The environmental nodes through the engine.

use std::path::Path;
use std::sync::Arc;

use heliform_graph::{Evaluator, FilePolicy, Graph, GraphFile, Request, Session, Status};
use heliform_nodes::kernels::geometry::mesh::Mesh;
use serde_json::json;

#[test]
fn an_unshaded_horizontal_shell_receives_the_weather_files_global_horizontal_sum() {
    // A flat 20 x 20 m "shell" facing up sees the whole sky: its annual irradiation is the EPW's
    // global horizontal sum, 1435.9 kWh/m2 (examples/weather/README.md). The patch-spread direct
    // component moves the sun to patch centres (Ladybug's sky-matrix method is 1.2-1.8 % low).
    for (sky, direct, tolerance) in [("tregenza", "patches", 0.01), ("reinhart", "sun", 0.005)] {
        let doc = json!({ "heliform": 1, "nodes": {
            "f": { "type": "Footprint", "params": { "rectangle": { "span": 20, "length": 20 } } },
            "t": { "type": "Topology", "params": { "edge_length_m": 5 } },
            "w": { "type": "Weather", "params": { "path": "weather/tmy_45.000_8.000_2005_2023.epw", "timestamps": "utc" } },
            "r": { "type": "Radiation", "params": { "sky": sky, "direct": direct, "grid_m": 5.0, "height_m": -1.0 } } },
            "links": [["f.footprint", "t.footprint"], ["t.mesh", "r.mesh"], ["w.weather", "r.weather"]] });
        let session = Session::new(
            Arc::new(heliform_nodes::registry()),
            FilePolicy::new(Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")),
        );
        let graph = Graph::from_file(
            &GraphFile::parse(&doc.to_string()).unwrap(),
            &session.registry,
        )
        .unwrap();
        let e = Evaluator::new().evaluate(&graph, &Request::All, &session);
        let r = e.node("r").unwrap();
        assert_eq!(r.status, Status::Computed, "{:?}", r.error);
        let on = e.output("r.on_shell_kwh_m2").unwrap().as_number().unwrap();
        assert!(
            (on / 1435.9 - 1.0).abs() < tolerance,
            "{sky} {direct}: {on}"
        );
        // Under a roof at ground level a grid 1 m below sees nothing but the sides.
        assert!(
            e.output("r.below_shell_kwh_m2")
                .unwrap()
                .as_number()
                .unwrap()
                < on
        );
    }
}

/// A 20 x 20 m roof at 4 m standing on its four corners (OBJ, 5 x 5 vertices, quads counter-
/// clockwise from above), written where the test's graph folder is; plus a canopy plate.
fn tent_folder() -> std::path::PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("tent_walls");
    std::fs::create_dir_all(&dir).unwrap();
    let mut obj = String::new();
    for j in 0..5 {
        for i in 0..5 {
            let corner = (i == 0 || i == 4) && (j == 0 || j == 4);
            let z = if corner { 0.0 } else { 4.0 };
            obj += &format!("v {} {} {z}\n", 5 * i, 5 * j);
        }
    }
    for j in 0..4 {
        for i in 0..4 {
            let a = 5 * j + i + 1;
            obj += &format!("f {} {} {} {}\n", a, a + 1, a + 6, a + 5);
        }
    }
    write_whole(&dir.join("tent.obj"), obj.as_bytes());
    // The same tent with every face the other way round (clockwise seen from above).
    let reversed: String = obj
        .lines()
        .map(|l| match l.strip_prefix("f ") {
            Some(f) => format!("f {}\n", f.split(' ').rev().collect::<Vec<_>>().join(" ")),
            None => format!("{l}\n"),
        })
        .collect();
    write_whole(&dir.join("tent_cw.obj"), reversed.as_bytes());
    // A canopy 2 m wide all round at 4.05 m (a frame of four quads outside the roof).
    let canopy = "v -2 -2 4.05\nv 22 -2 4.05\nv 22 22 4.05\nv -2 22 4.05\n\
                  v 0 0 4.05\nv 20 0 4.05\nv 20 20 4.05\nv 0 20 4.05\n\
                  f 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
    write_whole(&dir.join("canopy.obj"), canopy.as_bytes());
    let epw = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/weather/tmy_45.000_8.000_2005_2023.epw");
    write_whole(&dir.join("weather.epw"), &std::fs::read(epw).unwrap());
    dir
}

/// Writes a whole file under its name at once (a temporary file renamed over it), so that tests
/// running at the same time, which share the folder, never read it half written.
fn write_whole(path: &Path, bytes: &[u8]) {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = path.with_extension(format!("part{}-{n}", std::process::id()));
    std::fs::write(&tmp, bytes).unwrap();
    std::fs::rename(&tmp, path).unwrap();
}

/// A session on folder `dir` and the graph of `doc` in it.
fn graph_in(dir: &Path, doc: &serde_json::Value) -> (Session, Graph) {
    let session = Session::new(Arc::new(heliform_nodes::registry()), FilePolicy::new(dir));
    let graph = Graph::from_file(
        &GraphFile::parse(&doc.to_string()).unwrap(),
        &session.registry,
    )
    .unwrap();
    (session, graph)
}

fn run_in(dir: &Path, doc: serde_json::Value) -> heliform_graph::Evaluation {
    let (session, graph) = graph_in(dir, &doc);
    Evaluator::new().evaluate(&graph, &Request::All, &session)
}

#[test]
fn curtain_wall_irradiance_of_an_unshaded_square_hall_matches_pvlib() {
    // Reference: pvlib 0.16.1 Perez (1990) transposition of the shipped weather file
    // (benches/peers/radiation_pvlib.py), vertical planes: north 404.5, east 806.5, south 1249.1,
    // west 977.6 kWh/m2. The square hall has the same wall area on each side and its roof lies
    // behind the wall planes (no shading), so the area-weighted mean is their mean, 859.4.
    // Tolerance 3 %: the kernel's monthly comparison per orientation is within 4 % (8 % north).
    let dir = tent_folder();
    let doc = json!({ "heliform": 1, "nodes": {
        "m": { "type": "MeshImport", "params": { "path": "tent.obj" } },
        "w": { "type": "Weather", "params": { "path": "weather.epw", "timestamps": "utc" } },
        "r": { "type": "Radiation", "params": { "sky": "reinhart", "direct": "sun", "grid_m": 1.0, "height_m": 1.0, "rays_per_patch": 2 } },
        "e": { "type": "Energy", "params": {} } },
        "links": [["m.mesh", "r.mesh"], ["w.weather", "r.weather"], ["m.mesh", "e.mesh"],
                  ["w.weather", "e.weather"], ["r.wall_irradiance_w_m2", "e.wall_irradiance_w_m2"],
                  ["r.roof_irradiance_w_m2", "e.roof_irradiance_w_m2"]] });
    let e = run_in(&dir, doc);
    for n in ["r", "e"] {
        let s = e.node(n).unwrap();
        assert_eq!(s.status, Status::Computed, "{n}: {:?}", s.error);
    }
    let wall = e.output("r.wall_kwh_m2").unwrap().as_number().unwrap();
    assert!((wall / 859.4 - 1.0).abs() < 0.03, "{wall} kWh/m2");
    let hourly = e.output("r.wall_irradiance_w_m2").unwrap();
    let hourly = hourly.as_numbers().unwrap();
    assert_eq!(hourly.len(), 8760);
    assert!((hourly.iter().sum::<f64>() / 1000.0 - wall).abs() < 1e-9 * wall);
    // The roof is flat but for its four sloped corner bays, and nothing shades it: its mean
    // irradiation is about the EPW's global horizontal sum, 1435.9 kWh/m2 (within 3 %).
    let roof = e.output("r.roof_irradiance_w_m2").unwrap();
    let roof: f64 = roof.as_numbers().unwrap().iter().sum::<f64>() / 1000.0;
    assert!((roof / 1435.9 - 1.0).abs() < 0.03, "{roof} kWh/m2");
    // Energy's roof gain is ISO 13790's alpha R_se U A I - R_se U A h_r dtheta: positive in the
    // year here (0.6 x 1436 kWh/m2 against 4.5 W/m2K x 11 K x 8760 h = 434 kWh/m2 of sky loss).
    let roof_solar = e.output("e.roof_solar_kwh").unwrap().as_number().unwrap();
    assert!(roof_solar > 0.0, "{roof_solar}");
    // All glass (glazing_fraction 1): the walls' only flow besides the transmitted solar is the
    // glass's radiation to the sky, ISO 13790 eq. 45: F_r 0.5 x R_se 0.04 x U 5.8 x A x
    // h_r (5 x 0.837) x 11 K, all year.
    let glass = e.output("e.glazing_area_m2").unwrap().as_number().unwrap();
    let expected = -0.5 * 0.04 * 5.8 * glass * 5.0 * 0.837 * 11.0 * 8760.0 / 1000.0;
    let wall_solar = e.output("e.wall_solar_kwh").unwrap().as_number().unwrap();
    assert!(
        (wall_solar - expected).abs() < 1e-9 * expected.abs(),
        "{wall_solar} vs {expected}"
    );
}

#[test]
fn radiations_sharing_a_weather_give_what_each_gives_alone() {
    // The weather value keeps its hourly skies for every reader (per subdivision): a Radiation
    // whose skies another computed (another direct mode, on one thread or two) gives what it
    // gives with a weather of its own, every output to the last bit.
    let dir = tent_folder();
    let radiation = |sky: &str, direct: &str| json!({ "type": "Radiation", "params": { "sky": sky, "direct": direct, "grid_m": 2.0, "height_m": 1.0 } });
    let weather =
        json!({ "type": "Weather", "params": { "path": "weather.epw", "timestamps": "utc" } });
    let mesh = json!({ "type": "MeshImport", "params": { "path": "tent.obj" } });
    let shared = json!({ "heliform": 1, "nodes": {
        "m": mesh, "w": weather,
        "first": radiation("tregenza", "sun"), "t": radiation("tregenza", "patches"),
        "r": radiation("reinhart", "sun") },
        "links": [["m.mesh", "first.mesh"], ["m.mesh", "t.mesh"], ["m.mesh", "r.mesh"],
                  ["w.weather", "first.weather"], ["w.weather", "t.weather"], ["w.weather", "r.weather"]] });
    let alone = |id: &str, node: serde_json::Value| {
        json!({ "heliform": 1, "nodes": { "m": mesh, "w": weather, id: node },
            "links": [["m.mesh", format!("{id}.mesh")], ["w.weather", format!("{id}.weather")]] })
    };
    let hashes = |e: &heliform_graph::Evaluation, id: &str| {
        let n = e.node(id).unwrap();
        assert_eq!(n.status, Status::Computed, "{id}: {:?}", n.error);
        n.outputs
            .iter()
            .map(|o| o.as_ref().map(|v| v.content_hash()))
            .collect::<Vec<_>>()
    };
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let both = pool.install(|| run_in(&dir, shared.clone()));
        for (id, node) in [
            ("t", radiation("tregenza", "patches")),
            ("r", radiation("reinhart", "sun")),
        ] {
            let single = pool.install(|| run_in(&dir, alone(id, node)));
            assert_eq!(
                hashes(&both, id),
                hashes(&single, id),
                "{id}, {threads} threads"
            );
        }
    }
}

#[test]
fn a_canopy_shades_the_curtain_walls_and_lowers_the_cooling() {
    // The same hall with a 2 m canopy all round at the roof's height: the canopy hides the upper
    // sky from the walls (for a 4 m wall, sin(atan(h / 2)) averaged over its height is 0.74 of
    // the diffuse), so the walls receive less and the hall needs less cooling and more heating
    // than with the unshaded walls.
    let dir = tent_folder();
    let graph = |context: bool| {
        let mut links = vec![
            json!(["m.mesh", "r.mesh"]),
            json!(["w.weather", "r.weather"]),
            json!(["m.mesh", "e.mesh"]),
            json!(["w.weather", "e.weather"]),
            json!(["r.wall_irradiance_w_m2", "e.wall_irradiance_w_m2"]),
        ];
        if context {
            links.push(json!(["c.mesh", "r.context"]));
        }
        json!({ "heliform": 1, "nodes": {
            "m": { "type": "MeshImport", "params": { "path": "tent.obj" } },
            "c": { "type": "MeshImport", "params": { "path": "canopy.obj" } },
            "w": { "type": "Weather", "params": { "path": "weather.epw", "timestamps": "utc" } },
            "r": { "type": "Radiation", "params": { "grid_m": 1.0, "height_m": 1.0 } },
            "e": { "type": "Energy", "params": { "program": "office" } } },
            "links": links })
    };
    let open = run_in(&dir, graph(false));
    let shaded = run_in(&dir, graph(true));
    let get = |e: &heliform_graph::Evaluation, o: &str| e.output(o).unwrap().as_number().unwrap();
    let (w0, w1) = (get(&open, "r.wall_kwh_m2"), get(&shaded, "r.wall_kwh_m2"));
    assert!(w1 < 0.95 * w0 && w1 > 0.5 * w0, "{w1} vs {w0}");
    assert!(get(&shaded, "e.cooling_kwh") < get(&open, "e.cooling_kwh"));
    assert!(get(&shaded, "e.heating_kwh") > get(&open, "e.heating_kwh"));
}

#[test]
fn a_wall_series_of_the_wrong_length_names_the_input() {
    let dir = tent_folder();
    let doc = json!({ "heliform": 1, "nodes": {
        "m": { "type": "MeshImport", "params": { "path": "tent.obj" } },
        "w": { "type": "Weather", "params": { "path": "weather.epw", "timestamps": "utc" } },
        "r": { "type": "Radiation", "params": { "grid_m": 2.0, "height_m": 1.0 } },
        "e": { "type": "Energy", "params": {} } },
        "links": [["m.mesh", "r.mesh"], ["w.weather", "r.weather"], ["m.mesh", "e.mesh"],
                  ["w.weather", "e.weather"], ["r.below_grid_kwh_m2", "e.wall_irradiance_w_m2"]] });
    let e = run_in(&dir, doc);
    let s = e.node("e").unwrap();
    assert_eq!(s.status, Status::Failed);
    let msg = s.error.as_ref().unwrap().to_string();
    assert!(
        msg.contains("wall_irradiance_w_m2") && msg.contains("8760"),
        "{msg}"
    );
}

#[test]
fn the_walls_and_the_roof_do_not_depend_on_the_faces_winding() {
    // An OBJ from another modeller may wind its faces clockwise: the outward side of a standing
    // shell is still the upper one, so the same tent either way gets the same results.
    let dir = tent_folder();
    let graph = |file: &str| {
        json!({ "heliform": 1, "nodes": {
            "m": { "type": "MeshImport", "params": { "path": file } },
            "w": { "type": "Weather", "params": { "path": "weather.epw", "timestamps": "utc" } },
            "r": { "type": "Radiation", "params": { "grid_m": 2.0, "height_m": 1.0 } },
            "e": { "type": "Energy", "params": {} } },
            "links": [["m.mesh", "r.mesh"], ["w.weather", "r.weather"], ["m.mesh", "e.mesh"],
                      ["w.weather", "e.weather"], ["r.wall_irradiance_w_m2", "e.wall_irradiance_w_m2"],
                      ["r.roof_irradiance_w_m2", "e.roof_irradiance_w_m2"]] })
    };
    let (ccw, cw) = (
        run_in(&dir, graph("tent.obj")),
        run_in(&dir, graph("tent_cw.obj")),
    );
    for port in [
        "r.wall_kwh_m2",
        "r.on_shell_kwh_m2",
        "r.below_shell_kwh_m2",
        "e.glazing_solar_kwh",
        "e.roof_solar_kwh",
        "e.total_kwh",
    ] {
        let get = |e: &heliform_graph::Evaluation| e.output(port).unwrap().as_number().unwrap();
        let (a, b) = (get(&ccw), get(&cw));
        assert!(
            (a - b).abs() <= 1e-6 * a.abs().max(1.0),
            "{port}: {a} vs {b}"
        );
    }
}

/// A 20 x 20 m shell on a 5 m grid of vertices (triangles written out, so the test knows them),
/// 4 m high inside, standing on its four corners and on the middles of its south and north edges,
/// its west edge a low arch 0.8 m high: next to the mid-edge supports and along the west edge it
/// lies below a 1 m work plane. Interior vertices are moved a little in plan so that no grid
/// point falls on an edge of a triangle. Returns the folder and the triangles.
fn dipping_shell_folder() -> (std::path::PathBuf, Vec<[[f64; 3]; 3]>) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("dipping_shell");
    std::fs::create_dir_all(&dir).unwrap();
    let vertex = |i: usize, j: usize| {
        let edge = i == 0 || i == 4 || j == 0 || j == 4;
        let support = (i == 0 || i == 4 || i == 2) && (j == 0 || j == 4);
        let z = if support {
            0.0
        } else if i == 0 {
            0.8
        } else {
            4.0
        };
        let (dx, dy) = if edge {
            (0.0, 0.0)
        } else {
            (0.13 * j as f64, 0.07 * i as f64)
        };
        [5.0 * i as f64 + dx, 5.0 * j as f64 + dy, z]
    };
    let mut obj = String::new();
    let mut tris = Vec::new();
    for j in 0..5 {
        for i in 0..5 {
            let v = vertex(i, j);
            obj += &format!("v {} {} {}\n", v[0], v[1], v[2]);
        }
    }
    for j in 0..4 {
        for i in 0..4 {
            let a = 5 * j + i + 1;
            obj += &format!("f {} {} {}\nf {} {} {}\n", a, a + 1, a + 6, a, a + 6, a + 5);
            tris.push([vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1)]);
            tris.push([vertex(i, j), vertex(i + 1, j + 1), vertex(i, j + 1)]);
        }
    }
    write_whole(&dir.join("dipping.obj"), obj.as_bytes());
    let epw = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/weather/tmy_45.000_8.000_2005_2023.epw");
    write_whole(&dir.join("weather.epw"), &std::fs::read(epw).unwrap());
    (dir, tris)
}

/// The shell's height over the plan point `(x, y)`, if a triangle lies over it.
fn height_over(tris: &[[[f64; 3]; 3]], x: f64, y: f64) -> Option<f64> {
    tris.iter().find_map(|[a, b, c]| {
        let det = (b[1] - c[1]) * (a[0] - c[0]) + (c[0] - b[0]) * (a[1] - c[1]);
        let l1 = ((b[1] - c[1]) * (x - c[0]) + (c[0] - b[0]) * (y - c[1])) / det;
        let l2 = ((c[1] - a[1]) * (x - c[0]) + (a[0] - c[0]) * (y - c[1])) / det;
        let l3 = 1.0 - l1 - l2;
        (l1 >= 0.0 && l2 >= 0.0 && l3 >= 0.0).then(|| l1 * a[2] + l2 * b[2] + l3 * c[2])
    })
}

#[test]
fn no_grid_point_outside_the_shells_plan_cover_enters_radiation_or_daylight() {
    let (dir, tris) = dipping_shell_folder();
    let doc = json!({ "heliform": 1, "nodes": {
        "m": { "type": "MeshImport", "params": { "path": "dipping.obj" } },
        "w": { "type": "Weather", "params": { "path": "weather.epw", "timestamps": "utc" } },
        "r": { "type": "Radiation", "params": { "grid_m": 1.0, "height_m": 1.0 } },
        "d": { "type": "Daylight", "params": { "grid_m": 1.0, "height_m": 1.0, "sky": "tregenza", "rays_per_patch": 1 } } },
        "links": [["m.mesh", "r.mesh"], ["w.weather", "r.weather"], ["m.mesh", "d.mesh"]] });
    let e = run_in(&dir, doc);
    for n in ["r", "d"] {
        let s = e.node(n).unwrap();
        assert_eq!(s.status, Status::Computed, "{n}: {:?}", s.error);
    }
    // By hand: the 400 cell centres of the 20 x 20 m square at 1 m, the shell's height over each
    // from its triangles; those where it is not above the 1 m work plane are outside its cover.
    let centres: Vec<[f64; 2]> = (0..20)
        .flat_map(|j| (0..20).map(move |i| [i as f64 + 0.5, j as f64 + 0.5]))
        .collect();
    let covered: Vec<[f64; 2]> = centres
        .iter()
        .copied()
        .filter(|c| height_over(&tris, c[0], c[1]).is_some_and(|z| z > 1.0))
        .collect();
    let outside = centres.len() - covered.len();
    assert!(outside > 0, "the shell must dip below the work plane");
    let number = |port: &str| e.output(port).unwrap().as_number().unwrap();
    assert_eq!(number("r.uncovered_points") as usize, outside);
    assert_eq!(number("d.uncovered_points") as usize, outside);
    // The points Radiation measured are exactly the covered ones...
    let points = e.output("r.below_grid_points").unwrap();
    let points: Vec<[f64; 3]> = serde_json::from_value(points.as_json().unwrap().clone()).unwrap();
    assert_eq!(points.len(), covered.len());
    for (p, c) in points.iter().zip(&covered) {
        assert!(
            (p[0] - c[0]).abs() < 1e-9 && (p[1] - c[1]).abs() < 1e-9,
            "{p:?} vs {c:?}"
        );
    }
    // ... and its metrics are made of them alone.
    let grid = e.output("r.below_grid_kwh_m2").unwrap();
    let grid = grid.as_numbers().unwrap();
    assert_eq!(grid.len(), covered.len());
    let mean = grid.iter().sum::<f64>() / grid.len() as f64;
    assert!((number("r.below_shell_kwh_m2") - mean).abs() < 1e-9 * mean);
    assert!((number("r.below_area_m2") - covered.len() as f64).abs() < 1e-9);
    assert!((number("r.below_shell_kwh") - mean * covered.len() as f64).abs() < 1e-6 * mean);
    let df = e.output("d.df_percent").unwrap();
    let df = df.as_numbers().unwrap();
    assert_eq!(df.len(), covered.len());
    let df_mean = df.iter().sum::<f64>() / df.len() as f64;
    assert!((number("d.df_mean_percent") - df_mean).abs() < 1e-9 * df_mean);
    // Each node's grid mesh is those covered cells (1 x 1 m around each centre), carrying the
    // node's per-point values.
    for (mesh_port, field, values) in [
        ("r.grid_mesh", "below_grid_kwh_m2", grid),
        ("d.grid_mesh", "df_percent", df),
    ] {
        let mesh = e.output(mesh_port).unwrap();
        let mesh = mesh.downcast::<Mesh>().unwrap();
        assert_eq!(mesh.face_count(), covered.len(), "{mesh_port}");
        assert!(
            (mesh.area() - covered.len() as f64).abs() < 1e-9,
            "{mesh_port}"
        );
        for (f, c) in covered.iter().enumerate() {
            let face = mesh.face(f);
            let mean = |k: usize| {
                face.iter()
                    .map(|&v| mesh.vertices[v as usize][k])
                    .sum::<f64>()
                    / 4.0
            };
            assert!(
                (mean(0) - c[0]).abs() < 1e-9 && (mean(1) - c[1]).abs() < 1e-9,
                "{mesh_port} {f}"
            );
        }
        assert_eq!(mesh.face_fields[field].values, values, "{mesh_port}");
    }
    // An uncovered point would see open sky (1436 kWh/m2, DF 100 %) through the walls' glass:
    // none is left.
    assert!(grid.iter().all(|v| *v < 0.8 * 1435.9), "{grid:?}");
    // Both nodes say so, and that the low west edge (0.8 m) is below the 1 m work plane.
    for n in ["r", "d"] {
        let notes = e.output(&format!("{n}.notes")).unwrap();
        let notes = notes.as_text().unwrap();
        assert!(notes.contains(&format!("{outside} of 400")), "{notes}");
        assert!(
            notes.contains("`height_m` = 1 m") && notes.contains("0.80 m"),
            "{notes}"
        );
    }
}

#[test]
fn the_per_side_means_split_the_grid_by_the_side_it_is_nearest() {
    // The tent (20 x 20 m, 4 m high) at a 2 m grid, strips 4 m deep: the core is the 6 x 6
    // points 5 to 15 m from both edges (which side the others are on: `scene::zones`' tests).
    let dir = tent_folder();
    let doc = json!({ "heliform": 1, "nodes": {
        "m": { "type": "MeshImport", "params": { "path": "tent.obj" } },
        "w": { "type": "Weather", "params": { "path": "weather.epw", "timestamps": "utc" } },
        "r": { "type": "Radiation", "params": { "grid_m": 2.0, "height_m": 1.0, "strip_width_m": 4.0 } },
        "direct": { "type": "Radiation", "params": { "grid_m": 2.0, "height_m": 1.0, "strip_width_m": 4.0, "interreflection": false } } },
        "links": [["m.mesh", "r.mesh"], ["w.weather", "r.weather"], ["m.mesh", "direct.mesh"], ["w.weather", "direct.weather"]] });
    let e = run_in(&dir, doc);
    let number = |port: &str| e.output(port).unwrap().as_number().unwrap();
    let grid = e.output("r.below_grid_kwh_m2").unwrap();
    let grid = grid.as_numbers().unwrap().to_vec();
    assert_eq!(grid.len(), 100);
    // Points 1, 3 m from an edge are in its strip; the core is 5..15 m: 6 x 6 = 36 points.
    let at = |i: usize, j: usize| grid[j * 10 + i];
    let core: f64 = (2..8)
        .flat_map(|j| (2..8).map(move |i| (i, j)))
        .map(|(i, j)| at(i, j))
        .sum::<f64>()
        / 36.0;
    assert!((number("r.below_core_kwh_m2") - core).abs() < 1e-9 * core);
    // The sides are brighter than the core, and the reflected part lights the core.
    for side in ["north", "east", "south", "west"] {
        assert!(number(&format!("r.below_{side}_kwh_m2")) > core, "{side}");
    }
    let reflected = number("r.below_reflected_kwh_m2");
    assert!(reflected > 0.0);
    assert_eq!(number("direct.below_reflected_kwh_m2"), 0.0);
    assert!(
        (number("r.below_shell_kwh_m2") - number("direct.below_shell_kwh_m2") - reflected).abs()
            < 1e-9 * reflected.max(1.0)
    );
    assert!(number("r.below_core_kwh_m2") > number("direct.below_core_kwh_m2"));
}

/// The tent with the shipped weather and an Energy node of these params.
fn tent_energy(params: serde_json::Value) -> serde_json::Value {
    json!({ "heliform": 1, "nodes": {
        "m": { "type": "MeshImport", "params": { "path": "tent.obj" } },
        "w": { "type": "Weather", "params": { "path": "weather.epw", "timestamps": "utc" } },
        "e": { "type": "Energy", "params": params } },
        "links": [["m.mesh", "e.mesh"], ["w.weather", "e.weather"]] })
}

/// A number output of an evaluation.
fn number(e: &heliform_graph::Evaluation, output: &str) -> f64 {
    e.output(output).unwrap().as_number().unwrap()
}

#[test]
fn energy_per_area_and_the_operation_modes_through_the_graph() {
    let dir = tent_folder();
    let graph = tent_energy;
    let get = number;
    let both = run_in(&dir, graph(json!({})));
    let total = get(&both, "e.total_kwh");
    assert!(
        (get(&both, "e.total_kwh_per_glazing_m2") - total / get(&both, "e.glazing_area_m2")).abs()
            < 1e-9 * total
    );
    assert!((get(&both, "e.total_kwh_m2") - total / 400.0).abs() < 1e-9 * total);
    let free = run_in(&dir, graph(json!({ "conditioning": "unconditioned" })));
    assert_eq!(get(&free, "e.total_kwh"), 0.0);
    assert!(get(&free, "e.hours_above_cooling_setpoint") > 0.0);
    assert!(get(&free, "e.degree_hours_below_k_h") > 0.0);
    // ISO 13370 for the tent's 20 x 20 m floor (P 80 m): 0.4728 W/m2K (kernel test by hand).
    let slab = run_in(&dir, graph(json!({ "floor": "ground_slab" })));
    assert!((get(&slab, "e.floor_u_w_m2k") - 0.472802).abs() < 1e-6);
    assert!(get(&slab, "e.heating_kwh") > get(&both, "e.heating_kwh"));
    // The two choices reach the kernel (whose tests check their values by hand): in the shipped
    // weather's light wind the glazing loses less in winter; the mass from the elements is
    // another network.
    let wind = run_in(&dir, graph(json!({ "glazing_film": "wind" })));
    assert!(get(&wind, "e.heating_kwh") < get(&both, "e.heating_kwh"));
    assert!(get(&wind, "e.wall_solar_kwh") < get(&both, "e.wall_solar_kwh"));
    let elements = run_in(&dir, graph(json!({ "mass": "elements" })));
    assert!((get(&elements, "e.heating_kwh") - get(&both, "e.heating_kwh")).abs() > 1.0);
    // `solar_split: floor` reaches the kernel: a white floor (absorptance 0) reflects all the
    // solar, which is then shared by area as with `area`; a concrete one holds it in the mass.
    let white = json!({ "solar_split": "floor", "floor_solar_absorptance": 0.0 });
    let white = run_in(&dir, graph(white));
    for o in ["e.heating_kwh", "e.cooling_kwh"] {
        assert_eq!(get(&white, o), get(&both, o), "{o}");
    }
    let floor = run_in(&dir, graph(json!({ "solar_split": "floor" })));
    assert!((get(&floor, "e.cooling_kwh") - get(&both, "e.cooling_kwh")).abs() > 1.0);
    // The heat loss's choices reach the kernel (whose tests check their values by hand): the
    // inside film by natural convection and the wind at the walls' height lower the winter
    // loss; the shipped weather's sky is colder than 11 K below the air on average.
    let convection = json!({ "glazing_inside_film": "natural_convection" });
    let convection = run_in(&dir, graph(convection));
    assert!(get(&convection, "e.heating_kwh") < get(&both, "e.heating_kwh"));
    let local = run_in(&dir, graph(json!({ "glazing_film": "local_wind" })));
    assert!(get(&local, "e.heating_kwh") < get(&wind, "e.heating_kwh"));
    let sky = run_in(&dir, graph(json!({ "sky_temperature": "weather" })));
    assert!(get(&sky, "e.roof_solar_kwh") < get(&both, "e.roof_solar_kwh"));
}

#[test]
fn a_custom_program_through_the_graph() {
    let dir = tent_folder();
    let graph = tent_energy;
    let get = number;
    // The sports hall's program written out (programs.rs: 6 W/m2 of people on TEASER's gym
    // profile every day, 10.5 W/m2 of light while occupied) is the sports hall's year, to the bit.
    let occupancy = [
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.4, 0.8, 1.0, 1.0, 0.8, 0.0, 0.8, 1.0, 1.0, 0.8, 0.5,
        0.8, 0.8, 0.8, 0.5, 0.5, 0.0,
    ];
    let lighting = occupancy.map(|o| if o > 0.0 { 1.0 } else { 0.0 });
    let custom = json!({ "program": "custom", "custom_program": {
        "occupancy_w_m2": 6.0, "lighting_w_m2": 10.5,
        "weekday": { "occupancy": occupancy, "lighting": lighting } } });
    let custom = run_in(&dir, graph(custom));
    let sports = run_in(&dir, graph(json!({ "program": "sports_hall" })));
    for o in ["e.heating_kwh", "e.cooling_kwh"] {
        assert_eq!(get(&custom, o), get(&sports, o), "{o}");
    }
    // Without gains the hall needs more heating and less cooling.
    let empty = json!({ "program": "custom", "custom_program": { "weekday": {} } });
    let empty = run_in(&dir, graph(empty));
    assert!(get(&empty, "e.heating_kwh") > get(&sports, "e.heating_kwh"));
    assert!(get(&empty, "e.cooling_kwh") < get(&sports, "e.cooling_kwh"));
    // Faults name the node's param and say what to do.
    for (params, says) in [
        (
            json!({ "program": "custom" }),
            "is needed with `program: custom`",
        ),
        (
            json!({ "custom_program": { "weekday": {} } }),
            "set `program` to `custom`",
        ),
        (
            json!({ "program": "custom", "custom_program": {
                "lighting_w_m2": 10.0, "weekday": { "lighting": [1.0, 1.0] } } }),
            "24 hourly fractions",
        ),
    ] {
        // Refused when the graph is built (the node's validation) or when it runs.
        let session = Session::new(Arc::new(heliform_nodes::registry()), FilePolicy::new(&dir));
        let file = GraphFile::parse(&graph(params).to_string()).unwrap();
        let msg = match Graph::from_file(&file, &session.registry) {
            Err(e) => e.to_string(),
            Ok(g) => {
                let e = Evaluator::new().evaluate(&g, &Request::All, &session);
                let s = e.node("e").unwrap();
                assert_eq!(s.status, Status::Failed);
                s.error.as_ref().unwrap().to_string()
            }
        };
        assert!(
            msg.contains("custom_program") && msg.contains(says),
            "{msg}"
        );
    }
}

#[test]
fn the_energyplus_engine_through_the_graph() {
    // The tent hall on a slab on the ground, simulated by EnergyPlus: the same floor U as the
    // 5R1C (ISO 13370, 0.4728 W/m2K), the year's hours and months adding up to the annual sums,
    // and EnergyPlus's own input errors reported on `engine`. Skipped without EnergyPlus.
    use heliform_nodes::kernels::analysis::energy::energyplus::find_energyplus;
    if let Err(e) = find_energyplus() {
        eprintln!("SKIPPED: {e}");
        return;
    }
    let dir = tent_folder();
    let graph = |params: serde_json::Value| {
        json!({ "heliform": 1, "nodes": {
            "m": { "type": "MeshImport", "params": { "path": "tent.obj" } },
            "w": { "type": "Weather", "params": { "path": "weather.epw", "timestamps": "utc" } },
            "e": { "type": "Energy", "params": params },
            "h": { "type": "Statistics", "params": {} } },
            "links": [["m.mesh", "e.mesh"], ["w.weather", "e.weather"], ["e.hourly_heating_w", "h.list"]] })
    };
    let get = |e: &heliform_graph::Evaluation, o: &str| e.output(o).unwrap().as_number().unwrap();
    let e = run_in(
        &dir,
        graph(json!({ "engine": "energyplus", "floor": "ground_slab" })),
    );
    let s = e.node("e").unwrap();
    assert_eq!(s.status, Status::Computed, "{:?}", s.error);
    assert!((get(&e, "e.floor_u_w_m2k") - 0.472802).abs() < 1e-6);
    let heating = get(&e, "e.heating_kwh");
    assert!(heating > 0.0 && get(&e, "e.cooling_kwh") > 0.0);
    assert!((get(&e, "h.sum") / 1000.0 - heating).abs() < 1e-6 * heating);
    let monthly = e.output("e.monthly_heating_kwh").unwrap();
    let monthly: f64 = monthly.as_numbers().unwrap().iter().sum();
    assert!((monthly - heating).abs() < 1e-6 * heating);
    assert!((get(&e, "e.floor_area_m2") - 400.0).abs() < 1e-9);
    let bad = run_in(
        &dir,
        graph(json!({ "engine": "energyplus", "glazing_g": 1.0 })),
    );
    let msg = bad.node("e").unwrap().error.as_ref().unwrap().to_string();
    assert!(msg.contains("engine") && msg.contains("Severe"), "{msg}");
}

#[test]
fn the_radiance_engine_through_the_graph() {
    // The tent under the shipped year by Radiance, through the nodes: Radiation and Daylight
    // give the same outputs as with the heliform engine (the same grid, the per-side means),
    // the roof's hourly series sums to its annual irradiation, and without interreflection
    // nothing is reflected. Skipped without Radiance.
    use heliform_nodes::kernels::analysis::radiance::find_radiance;
    if let Err(e) = find_radiance() {
        eprintln!("SKIPPED: {e}");
        return;
    }
    let dir = tent_folder();
    let graph = |engine: &str| {
        json!({ "heliform": 1, "nodes": {
            "m": { "type": "MeshImport", "params": { "path": "tent.obj" } },
            "w": { "type": "Weather", "params": { "path": "weather.epw", "timestamps": "utc" } },
            "r": { "type": "Radiation", "params": { "engine": engine, "grid_m": 5.0, "interreflection": false } },
            "d": { "type": "Daylight", "params": { "engine": engine, "grid_m": 5.0 } },
            "h": { "type": "Statistics", "params": {} } },
            "links": [["m.mesh", "r.mesh"], ["m.mesh", "d.mesh"], ["w.weather", "r.weather"], ["r.roof_irradiance_w_m2", "h.list"]] })
    };
    let get = |e: &heliform_graph::Evaluation, o: &str| e.output(o).unwrap().as_number().unwrap();
    let rad = run_in(&dir, graph("radiance"));
    let fast = run_in(&dir, graph("heliform"));
    for node in ["r", "d"] {
        let s = rad.node(node).unwrap();
        assert_eq!(s.status, Status::Computed, "{node}: {:?}", s.error);
    }
    let on = get(&rad, "r.on_shell_kwh_m2");
    assert!((get(&rad, "h.sum") / 1000.0 / on - 1.0).abs() < 1e-6);
    assert_eq!(get(&rad, "r.below_reflected_kwh_m2"), 0.0);
    for o in ["r.below_grid_kwh_m2", "d.df_percent"] {
        let n = |e: &heliform_graph::Evaluation| e.output(o).unwrap().as_numbers().unwrap().len();
        assert_eq!(n(&rad), n(&fast), "{o}");
    }
    for o in ["r.below_core_kwh_m2", "d.df_core_percent", "d.irc_percent"] {
        eprintln!(
            "{o}: heliform {:.2}, radiance {:.2}",
            get(&fast, o),
            get(&rad, o)
        );
        assert!(get(&rad, o) > 0.0, "{o}");
    }
}

#[test]
fn radiation_traces_the_grid_only_for_the_outputs_that_read_it() {
    // Asked for the curtain walls' series and the roof's total alone (what Energy reads),
    // Radiation traces nothing under the shell: the grid's outputs are absent, the others are
    // the full run's to the last bit. Asked next for the light under the shell, the same
    // evaluator computes the node again (nothing stale from the cache) and gives the full run's.
    let dir = tent_folder();
    let doc = json!({ "heliform": 1, "nodes": {
        "m": { "type": "MeshImport", "params": { "path": "tent.obj" } },
        "w": { "type": "Weather", "params": { "path": "weather.epw", "timestamps": "utc" } },
        "r": { "type": "Radiation", "params": { "grid_m": 2.0, "height_m": 1.0 } } },
        "links": [["m.mesh", "r.mesh"], ["w.weather", "r.weather"]] });
    let full = run_in(&dir, doc.clone());
    let (session, graph) = graph_in(&dir, &doc);
    let mut evaluator = Evaluator::new();
    let on_shell = ["r.wall_irradiance_w_m2", "r.on_shell_kwh"];
    let request = Request::outputs(&graph, on_shell).unwrap();
    let e = evaluator.evaluate(&graph, &request, &session);
    let hash =
        |e: &heliform_graph::Evaluation, port: &str| e.output(port).map(|v| v.content_hash());
    for port in on_shell {
        assert!(hash(&e, port).is_some(), "{port}");
        assert_eq!(hash(&e, port), hash(&full, port), "{port}");
    }
    for port in [
        "r.below_shell_kwh_m2",
        "r.below_reflected_kwh_m2",
        "r.below_grid_kwh_m2",
        "r.below_core_kwh_m2",
    ] {
        assert!(e.output(port).is_none(), "{port} was computed");
        assert!(full.output(port).is_some(), "{port}");
    }
    let under = [
        "r.below_shell_kwh_m2",
        "r.below_reflected_kwh_m2",
        "r.below_grid_kwh_m2",
    ];
    let request = Request::outputs(&graph, under).unwrap();
    let again = evaluator.evaluate(&graph, &request, &session);
    assert_eq!(again.node("r").unwrap().status, Status::Computed);
    for port in under {
        assert_eq!(hash(&again, port), hash(&full, port), "{port}");
    }
    assert!(number(&full, "r.below_reflected_kwh_m2") > 0.0);
}
