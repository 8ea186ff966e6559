//! Snapshot tests: rendered with wgpu (on Mesa's lavapipe CPU Vulkan driver where there is no
//! GPU) and compared with the reference PNGs in `editor/tests/snapshots/`. After a deliberate
//! change of the look, `UPDATE_SNAPSHOTS=1 cargo test -p heliform-editor snapshot` rewrites them.

use egui_kittest::Harness;
use heliform_nodes::kernels::geometry::mesh::{Field, Mesh};
use heliform_nodes::kernels::site::supports::Supports;

use super::alternatives::{self, PlotState};
use super::app::EditorApp;
use super::tests::{alternatives_table, registry, settle_eval, sun_graph, year_sun_path};
use super::viewport::{Layer, Viewport};

#[test]
fn snapshot_canvas_with_a_small_graph() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/sum.json");
    canvas_snapshot(&path, "canvas_small_graph");
}

/// The canvas of the graph file at `path`, 1000 x 560 with the 3D view in the inspector,
/// evaluated, as snapshot `name`.
fn canvas_snapshot(path: &std::path::Path, name: &str) {
    let mut app = EditorApp::new(registry());
    app.open(path.to_path_buf()).unwrap();
    // Compute times differ from run to run.
    app.editor.model.ui.show_times = false;
    app.preview_dock = super::app::PreviewDock::Inspector;
    let mut h = Harness::builder()
        .with_size(egui::vec2(1000.0, 560.0))
        .wgpu()
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app);
    settle_eval(&mut h);
    // The status line shows the evaluation time and the file's absolute path, which vary with
    // the machine and the checkout: mask it.
    h.mask(egui::Rect::from_min_size(
        egui::pos2(0.0, 530.0),
        egui::vec2(1000.0, 30.0),
    ));
    h.snapshot(name);
}

/// The two inputs of a sum in a titled group, and a note beside them.
#[test]
fn snapshot_canvas_with_a_group_and_a_note() {
    let dir = std::env::temp_dir().join(format!("heliform_snapshot_group_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("grouped.json");
    std::fs::write(
        &path,
        r##"{ "heliform": 1,
  "nodes": {
    "a": { "type": "Number", "params": { "value": 2 } },
    "b": { "type": "Number", "params": { "value": 3 } },
    "sum": { "type": "Add", "params": {} },
    "why": { "type": "Note", "params": { "text": "a and b are the design inputs:\nchange them here." } } },
  "links": [["a.value", "sum.a"], ["b.value", "sum.b"]],
  "view": {
    "a": { "group": { "colour": "#5a8cc8", "title": "Inputs" } },
    "b": { "group": { "colour": "#5a8cc8", "title": "Inputs" } } } }"##,
    )
    .unwrap();
    canvas_snapshot(&path, "canvas_group_and_note");
    std::fs::remove_dir_all(&dir).ok();
}

/// A 12 m by 18 m vault, pinned along its long edges, coloured by a displacement-like field.
fn vault() -> (Mesh, Supports) {
    let (nx, ny) = (13usize, 19usize);
    let (a, b, rise) = (6.0, 9.0, 4.0);
    let mut v = vec![];
    for j in 0..ny {
        for i in 0..nx {
            let x = -a + 2.0 * a * i as f64 / (nx - 1) as f64;
            let y = -b + 2.0 * b * j as f64 / (ny - 1) as f64;
            v.push([x, y, rise * (1.0 - (x / a).powi(2))]);
        }
    }
    let mut faces = vec![];
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let k = (j * nx + i) as u32;
            faces.push(vec![k, k + 1, k + 1 + nx as u32, k + nx as u32]);
        }
    }
    // Largest at mid-span, mid-length: a sag shape.
    let field: Vec<f64> = v
        .iter()
        .map(|p| 0.01 * (1.0 - (p[0] / a).powi(2)) * (1.0 - (p[1] / b).powi(2)))
        .collect();
    let mut mesh = Mesh::new(v, &faces).unwrap();
    mesh.set_vertex_field("displacement_m", Field::new(1, "m", field))
        .unwrap();
    let fixed = (0..mesh.vertex_count() as u32)
        .filter(|k| {
            let i = *k as usize % nx;
            i == 0 || i == nx - 1
        })
        .map(|k| (k, Default::default()))
        .collect();
    (mesh, Supports { entries: fixed })
}

#[test]
fn snapshot_viewport_with_a_coloured_mesh() {
    let (mesh, supports) = vault();
    let e = sun_graph();
    let mut overlays = super::app::overlays(&e);
    overlays.supports = Some(std::sync::Arc::new(supports));
    let layers = [Layer::new(std::sync::Arc::new(mesh), 1, true)];
    let mut vp = Viewport::default();
    vp.field = Some("displacement_m".into());
    let mut h = Harness::builder()
        .with_size(egui::vec2(560.0, 460.0))
        .wgpu()
        .build_ui_state(
            move |ui, vp: &mut Viewport| vp.show(ui, &layers, &overlays, None),
            vp,
        );
    h.run_steps(2);
    h.snapshot("viewport_coloured_mesh");
}

#[test]
fn snapshot_parallel_coordinates() {
    let t = alternatives_table();
    let mut state = PlotState::default();
    let mut h = Harness::builder()
        .with_size(egui::vec2(640.0, 320.0))
        .wgpu()
        .build_ui_state(
            move |ui, s: &mut PlotState| {
                alternatives::show(ui, &t, s, 300.0);
            },
            {
                // Runs 3 m and 4 m (the base case) inside the brush, 3 m selected.
                state.brush = vec![Some((2.5, 4.5)), None, None, None];
                state.selected = Some(2);
                state
            },
        );
    h.run_steps(2);
    h.snapshot("parallel_coordinates");
}

/// Frame time with a 100,000-triangle mesh in the viewport, coloured by a field, the camera
/// turning every frame (so the far-to-near sort and projection redo each frame). Prints the
/// figure; asserts nothing about speed. Run:
/// `cargo test --release -p heliform-editor frame_time_100k -- --ignored --nocapture`.
#[test]
#[ignore]
fn frame_time_100k_triangles() {
    use std::time::Instant;
    // 224 x 224 quads: 100,352 triangles.
    let n = 225usize;
    let mut v = vec![];
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f64 / 4.0, j as f64 / 4.0);
            v.push([x, y, 6.0 * (x * 0.1).sin() * (y * 0.1).sin()]);
        }
    }
    let mut faces = vec![];
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let k = (j * n + i) as u32;
            faces.push(vec![k, k + 1, k + 1 + n as u32, k + n as u32]);
        }
    }
    let field: Vec<f64> = v.iter().map(|p| p[2]).collect();
    let mut mesh = Mesh::new(v, &faces).unwrap();
    mesh.set_vertex_field("displacement_m", Field::new(1, "m", field))
        .unwrap();
    let tris = super::viewport::MeshTriangles::new(&mesh, 0).triangle_count();
    let layers = [Layer::new(std::sync::Arc::new(mesh), 7, true)];
    let mut vp = Viewport::default();
    vp.field = Some("displacement_m".into());
    let overlays = super::viewport::Overlays::default();
    let mut h = Harness::builder()
        .with_size(egui::vec2(900.0, 700.0))
        .wgpu()
        .build_ui_state(
            move |ui, vp: &mut Viewport| {
                vp.camera.yaw += 0.01;
                vp.show(ui, &layers, &overlays, None)
            },
            vp,
        );
    h.run_steps(3);
    h.render().unwrap();
    let frames = 30;
    let (mut ui_s, mut render_s) = (0.0, 0.0);
    for _ in 0..frames {
        let t = Instant::now();
        h.step();
        ui_s += t.elapsed().as_secs_f64();
        let t = Instant::now();
        h.render().unwrap();
        render_s += t.elapsed().as_secs_f64();
    }
    let ms = |s: f64| s / frames as f64 * 1e3;
    eprintln!(
        "frame time, {tris} triangles: ui (projection, sort, mesh build) {:.1} ms, render (tessellate, wgpu draw, read back) {:.1} ms, total {:.1} ms",
        ms(ui_s),
        ms(render_s),
        ms(ui_s + render_s)
    );
}

/// The Heimberg photophilic study as a designer opens it: the Loop, then its body (the whole
/// pipeline) on its own canvas at the default zoom, laid out without overlaps.
#[test]
fn snapshot_heimberg_photophilic_body_at_the_default_zoom() {
    let mut app = EditorApp::new(registry());
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/heimberg_photophilic.json");
    app.open(path).unwrap();
    app.editor.model.ui.show_times = false;
    app.editor.enter_body("loop", "body").unwrap();
    let mut h = Harness::builder()
        .with_size(egui::vec2(1600.0, 900.0))
        .wgpu()
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app);
    settle_eval(&mut h);
    h.run_steps(4);
    h.mask(egui::Rect::from_min_size(
        egui::pos2(0.0, 870.0),
        egui::vec2(1600.0, 30.0),
    ));
    // The pins show computed values (Relax's residual to four digits): a last digit that
    // differs on another CPU changes some tens of pixels, a layout change tens of thousands.
    let options = egui_kittest::SnapshotOptions::new().max_failed_pixels(1500);
    h.snapshot_options("heimberg_photophilic_body", &options);
    let ed = &h.state().editor;
    let zoom = ed.model.ui.to_global.scaling;
    assert!(
        zoom >= super::canvas::READABLE_ZOOM - 1e-6,
        "the default zoom {zoom} is unreadable"
    );
    let rects: Vec<(&String, egui::Rect)> = ed
        .model
        .ui
        .node_rects
        .iter()
        .map(|(k, r)| (k, *r))
        .collect();
    assert!(
        rects.len() >= 10,
        "the body's nodes are on the canvas: {}",
        rects.len()
    );
    for (i, (a, ra)) in rects.iter().enumerate() {
        for (b, rb) in &rects[i + 1..] {
            assert!(!ra.intersects(*rb), "`{a}` {ra:?} overlaps `{b}` {rb:?}");
        }
    }
    // The sources (the site, the weather) are in view.
    for id in ["footprint", "weather"] {
        let screen = ed.model.ui.to_global * ed.model.ui.node_rects[id];
        assert!(
            ed.model.ui.canvas_rect.contains_rect(screen),
            "`{id}` at {screen:?} is out of view"
        );
    }
}

/// The vault under a year's sun-path diagram: month arcs, hour lines with their times, the
/// compass.
#[test]
fn snapshot_sun_path_diagram() {
    let (mesh, supports) = vault();
    let mut overlays = super::viewport::Overlays::default();
    overlays.sun.push(year_sun_path());
    overlays.supports = Some(std::sync::Arc::new(supports));
    let layers = [Layer::new(std::sync::Arc::new(mesh), 1, true)];
    let mut vp = Viewport::default();
    vp.fit(&layers, &overlays);
    let mut h = Harness::builder()
        .with_size(egui::vec2(700.0, 520.0))
        .wgpu()
        .build_ui(move |ui| vp.show(ui, &layers, &overlays, None));
    h.run_steps(2);
    h.snapshot("sun_path_diagram");
}

/// The vault inspected over a previewed grid under it coloured by its field: the vault, which
/// lacks the field, is drawn see-through so the grid shows; the legend spans the grid alone.
#[test]
fn snapshot_a_shell_over_its_coloured_grid() {
    let (mesh, supports) = vault();
    let (lo, hi) = mesh.bounds().unwrap();
    let cell = 1.0;
    let mut points = vec![];
    let (nx, ny) = (
        ((hi[0] - lo[0]) / cell) as usize,
        ((hi[1] - lo[1]) / cell) as usize,
    );
    for j in 0..ny {
        for i in 0..nx {
            points.push([
                lo[0] + (i as f64 + 0.5) * cell,
                lo[1] + (j as f64 + 0.5) * cell,
                lo[2] + 0.5,
            ]);
        }
    }
    // Brightest along the long edges, darkest in the middle, as under a vault open at its sides.
    let mid = (lo[1] + hi[1]) / 2.0;
    let values = points.iter().map(|p| (p[1] - mid).abs()).collect();
    let grid = heliform_nodes::kernels::analysis::scene::grid_mesh(
        &points,
        [cell; 2],
        "df_percent",
        "%",
        values,
    )
    .unwrap();
    let mut overlays = super::viewport::Overlays::default();
    overlays.supports = Some(std::sync::Arc::new(supports));
    let layers = [
        Layer::new(std::sync::Arc::new(mesh), 1, true),
        Layer::new(std::sync::Arc::new(grid), 2, false),
    ];
    let mut vp = Viewport::default();
    vp.field = Some("df_percent".into());
    let mut h = Harness::builder()
        .with_size(egui::vec2(560.0, 460.0))
        .wgpu()
        .build_ui(move |ui| vp.show(ui, &layers, &overlays, None));
    h.run_steps(2);
    h.snapshot("shell_over_coloured_grid");
}
