//! Interaction tests (egui_kittest, no rendering) and model tests.
//!
//! Expected values come from arithmetic on the inputs (Add of x and x is 2x) or from the engine
//! itself (its refusal message for a link, computed on a separate graph), never from the editor.

use std::sync::Arc;
use std::time::{Duration, Instant};

use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use egui_snarl::ui::SnarlViewer;
use egui_snarl::{InPinId, OutPinId};
use heliform_graph::{Graph, GraphFile};
use heliform_nodes::design::alternatives::AlternativesTable;

use super::app::EditorApp;
use super::canvas::Viewer;
use super::state::Editor;

pub(crate) fn registry() -> Arc<heliform_graph::Registry> {
    Arc::new(heliform_nodes::registry())
}

/// A folder of this test process's own for test `name`'s files.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("heliform_editor_{name}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn harness() -> Harness<'static, EditorApp> {
    Harness::builder()
        .with_size(egui::vec2(1400.0, 900.0))
        .build_ui_state(
            |ui, app: &mut EditorApp| app.show(ui),
            EditorApp::new(registry()),
        )
}

/// Steps until the worker has no evaluation pending and the canvas has settled its layout and
/// framing (at most 20 s).
pub(crate) fn settle_eval(h: &mut Harness<'_, EditorApp>) {
    let start = Instant::now();
    loop {
        h.step();
        let model = &h.state().editor.model;
        if !model.evaluation.worker.busy()
            && model.evaluation.last.is_some()
            && model.ui.relayout.is_empty()
            && !model.ui.frame_request
        {
            h.step();
            h.step();
            return;
        }
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "evaluation did not finish"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Links through the canvas viewer's `connect`, the path a wire drag takes.
fn canvas_link(h: &mut Harness<'_, EditorApp>, from: (&str, usize), to: (&str, usize)) {
    let app = h.state_mut();
    let a = app
        .editor
        .snarl_id(from.0)
        .expect("source node on the canvas");
    let b = app
        .editor
        .snarl_id(to.0)
        .expect("target node on the canvas");
    let out = app.editor.snarl.out_pin(OutPinId {
        node: a,
        output: from.1,
    });
    let inp = app.editor.snarl.in_pin(InPinId {
        node: b,
        input: to.1,
    });
    let ed = &mut app.editor;
    Viewer {
        model: &mut ed.model,
    }
    .connect(&out, &inp, &mut ed.snarl);
}

fn click_palette(h: &mut Harness<'_, EditorApp>, type_name: &str) {
    h.get_by_role_and_label(Role::Button, type_name).click();
    h.run_steps(3);
}

#[test]
fn palette_adds_a_node_with_an_id_from_the_graph() {
    let mut h = harness();
    h.run_steps(2);
    click_palette(&mut h, "Number");
    let app = h.state();
    assert!(app.editor.model.document.graph.node("number").is_some());
    assert_eq!(app.editor.snarl.nodes().count(), 1);
    assert_eq!(app.editor.snarl.nodes().next().unwrap().id, "number");
    // Searching narrows the palette: `Add` is found, `Topology` is not.
    h.get_by_role(Role::TextInput).focus();
    h.get_by_role(Role::TextInput).type_text("add");
    h.run_steps(3);
    assert!(h.query_by_role_and_label(Role::Button, "Add").is_some());
    assert!(h
        .query_by_role_and_label(Role::Button, "Topology")
        .is_none());
}

#[test]
fn palette_ranks_names_before_descriptions_and_enter_adds_the_first() {
    let reg = registry();
    let names = |q: &str| -> Vec<&str> {
        super::canvas::palette_matches(&reg, q)
            .iter()
            .map(|d| d.type_name)
            .collect()
    };
    // "num" names Number; Daylight only mentions it in its description.
    let num = names("num");
    assert_eq!(num.first(), Some(&"Number"), "{num:?}");
    if let Some(daylight) = num.iter().position(|n| *n == "Daylight") {
        assert!(daylight > 0);
    }
    // An exact name comes before names that merely start with it.
    assert_eq!(names("loop").first(), Some(&"Loop"));
    assert!(names("zzzz-no-such-node").is_empty());

    let mut h = harness();
    h.run_steps(2);
    h.get_by_role(Role::TextInput).focus();
    h.get_by_role(Role::TextInput).type_text("num");
    h.run_steps(2);
    h.key_press(egui::Key::Enter);
    h.run_steps(3);
    let graph = &h.state().editor.model.document.graph;
    assert!(graph.node("number").is_some(), "Enter adds the top hit");
    assert_eq!(graph.ids().count(), 1);
}

#[test]
fn opening_a_graph_without_a_layout_leaves_it_unmodified() {
    // The examples carry no `view`: the editor lays them out, which is not an edit.
    let dir = scratch("open");
    let path = dir.join("site.json");
    let example =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/heimberg_site.json");
    std::fs::copy(&example, &path).unwrap();
    let before = std::fs::read(&path).unwrap();
    let mut h = harness();
    h.state_mut().open(path.clone()).unwrap();
    h.run_steps(5);
    let app = h.state_mut();
    assert!(!app.editor.model.document.is_dirty());
    assert!(matches!(app.dialog, super::app::Dialog::None));
    app.editor.autosave(true);
    assert!(
        !Editor::autosave_path(&path).exists(),
        "nothing to autosave"
    );
    assert_eq!(std::fs::read(&path).unwrap(), before);
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        names,
        vec![std::ffi::OsString::from("site.json")],
        "nothing written beside it"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn link_edit_value_see_downstream_and_undo() {
    let mut h = harness();
    h.run_steps(2);
    click_palette(&mut h, "Number");
    click_palette(&mut h, "Add");
    canvas_link(&mut h, ("number", 0), ("add", 0));
    canvas_link(&mut h, ("number", 0), ("add", 1));
    h.run_steps(2);
    assert_eq!(h.state().editor.snarl.wires().count(), 2);
    assert_eq!(h.state().editor.model.document.links.len(), 2);
    settle_eval(&mut h);

    // Pointer drags on widgets inside the canvas do not reach them in kittest (the canvas layer is
    // transformed), so the edit goes through `Model::set_param`, the call the widget makes on change.
    let drag = |h: &mut Harness<'_, EditorApp>, x: f64| -> f64 {
        h.state_mut()
            .editor
            .model
            .set_param("number", "value", Some(serde_json::json!(x)))
            .unwrap();
        h.run_steps(3);
        settle_eval(h);
        x
    };
    let x1 = drag(&mut h, 4.0);
    assert!(x1 > 0.0, "the drag should raise the number, got {x1}");
    let ev = h.state().editor.model.evaluation.last.clone().unwrap();
    // Add(x, x) = 2x.
    assert_eq!(
        ev.output("add.value").and_then(|v| v.as_number()),
        Some(2.0 * x1)
    );
    assert!(
        h.query_by_label(&format!("value = {}", 2.0 * x1)).is_some(),
        "Add's pin should show 2x"
    );
    let x2 = drag(&mut h, 7.0);
    assert!(x2 > x1, "{x2} > {x1}");
    let ev = h.state().editor.model.evaluation.last.clone().unwrap();
    assert_eq!(
        ev.output("add.value").and_then(|v| v.as_number()),
        Some(2.0 * x2)
    );

    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    settle_eval(&mut h);
    let ev = h.state().editor.model.evaluation.last.clone().unwrap();
    // Undo restores the first drag's value, and the downstream result with it.
    assert_eq!(
        ev.output("add.value").and_then(|v| v.as_number()),
        Some(2.0 * x1)
    );
    assert!(h.query_by_label(&format!("value = {}", 2.0 * x1)).is_some());
    // The undo kept the links (the canvas was rebuilt from the graph).
    assert_eq!(h.state().editor.snarl.wires().count(), 2);
}

#[test]
fn incompatible_link_is_refused_with_the_engine_message() {
    let mut h = harness();
    h.run_steps(2);
    click_palette(&mut h, "Topology");
    click_palette(&mut h, "Add");
    canvas_link(&mut h, ("topology", 0), ("add", 0));
    h.run_steps(3);
    // The engine's own message for the same link on a separate graph.
    let reg = registry();
    let mut g = Graph::new();
    g.add_node("topology", "Topology", Default::default(), &reg)
        .unwrap();
    g.add_node("add", "Add", Default::default(), &reg).unwrap();
    let expected = g.connect("topology.mesh", "add.a").unwrap_err().to_string();
    assert!(expected.contains("Mesh"), "{expected}");
    assert!(
        h.query_by_label(&expected).is_some(),
        "status bar should show: {expected}"
    );
    assert_eq!(h.state().editor.snarl.wires().count(), 0);
    assert!(h
        .state()
        .editor
        .model
        .document
        .graph
        .to_file()
        .links
        .is_empty());
}

#[test]
fn failed_open_keeps_the_graph_and_reports_the_engine_message() {
    let dir = scratch("bad");
    let bad = dir.join("bad.json");
    // A param of the wrong kind: the engine refuses the file.
    std::fs::write(
        &bad,
        r#"{"heliform":1,"nodes":{"a":{"type":"Number","params":{"value":"two"}}},"links":[]}"#,
    )
    .unwrap();
    let mut ed = Editor::new(registry());
    ed.add_node("Number", egui::pos2(0.0, 0.0)).unwrap();
    let expected = Graph::load(&bad, &registry()).err().unwrap().to_string();
    assert_eq!(ed.open(&bad), Err(expected.clone()));
    assert!(ed.model.document.graph.node("number").is_some());
    assert_eq!(ed.model.evaluation.message.as_ref().unwrap().text, expected);
    // A typo in a type name is no longer a blank canvas: a placeholder, with the suggestion.
    let typo = dir.join("typo.json");
    std::fs::write(
        &typo,
        r#"{"heliform":1,"nodes":{"a":{"type":"Numbr"}},"links":[]}"#,
    )
    .unwrap();
    ed.open(&typo).unwrap();
    let message = ed.model.evaluation.message.as_ref().unwrap().text.clone();
    assert!(
        message.contains("`a` (Numbr; did you mean `Number`?)"),
        "{message}"
    );
    assert!(ed.model.document.missing.nodes.contains_key("a"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn save_writes_layout_under_view_and_reloads() {
    let dir = scratch("save");
    let path = dir.join("g.json");
    let mut ed = Editor::new(registry());
    ed.add_node("Number", egui::pos2(10.0, 20.0)).unwrap();
    ed.add_node("Add", egui::pos2(300.0, 40.0)).unwrap();
    ed.connect("number.value", "add.a").unwrap();
    let sid = ed.snarl_id("add").unwrap();
    ed.snarl.get_node_info_mut(sid).unwrap().pos = egui::pos2(333.4, 55.6);
    ed.save_as(&path).unwrap();
    assert!(!ed.model.document.is_dirty());
    let file = GraphFile::parse(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(file.view["add"], serde_json::json!({"x": 333.0, "y": 56.0}));
    assert_eq!(
        file.view["number"],
        serde_json::json!({"x": 10.0, "y": 20.0})
    );
    assert_eq!(
        file.links,
        vec![["number.value".to_string(), "add.a".to_string()]]
    );
    let mut ed2 = Editor::new(registry());
    ed2.open(&path).unwrap();
    let p = ed2
        .snarl
        .get_node_info(ed2.snarl_id("add").unwrap())
        .unwrap()
        .pos;
    assert_eq!(p, egui::pos2(333.0, 56.0));
    assert_eq!(ed2.snarl.wires().count(), 1);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn autosave_is_offered_for_recovery() {
    let dir = scratch("auto");
    let path = dir.join("g.json");
    let mut ed = Editor::new(registry());
    ed.add_node("Number", egui::pos2(0.0, 0.0)).unwrap();
    ed.save_as(&path).unwrap();
    assert!(Editor::recoverable(&path).is_none());
    ed.model
        .set_param("number", "value", Some(serde_json::json!(5.0)))
        .unwrap();
    ed.autosave(true);
    // The autosave lives in the per-user folder, not beside the file.
    assert!(Editor::autosave_path(&path).exists());
    assert!(!dir.join("g.json.autosave").exists());
    assert_ne!(Editor::autosave_path(&path).parent(), Some(dir.as_path()));
    let text = Editor::recoverable(&path).expect("autosave differs from the file");
    let mut app = EditorApp::new(registry());
    app.open(path.clone()).unwrap();
    assert!(matches!(app.dialog, super::app::Dialog::Recover(_)));
    app.editor.recover(&text).unwrap();
    assert_eq!(
        app.editor
            .model
            .document
            .graph
            .node("number")
            .unwrap()
            .params()
            .get("value"),
        Some(&serde_json::json!(5.0))
    );
    assert!(app.editor.model.document.is_dirty());
    std::fs::remove_file(Editor::autosave_path(&path)).ok();
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn copy_paste_undo_redo_delete() {
    let mut ed = Editor::new(registry());
    ed.add_node("Number", egui::pos2(0.0, 0.0)).unwrap();
    ed.settle();
    ed.add_node("Add", egui::pos2(200.0, 0.0)).unwrap();
    ed.settle();
    ed.connect("number.value", "add.a").unwrap();
    ed.settle();
    ed.copy(&["number".into(), "add".into()]).unwrap();
    let new = ed.paste(None).unwrap();
    ed.settle();
    assert_eq!(new, vec!["add_2".to_string(), "number_2".to_string()]);
    assert!(ed
        .model
        .document
        .links
        .contains(&["number_2.value".to_string(), "add_2.a".to_string()]));
    assert_eq!(ed.snarl.nodes().count(), 4);
    assert_eq!(ed.snarl.wires().count(), 2);
    ed.remove_nodes(&["add".into()]);
    ed.settle();
    assert_eq!(ed.snarl.nodes().count(), 3);
    assert_eq!(ed.snarl.wires().count(), 1);
    ed.undo();
    assert_eq!(ed.snarl.nodes().count(), 4);
    ed.undo(); // the paste
    assert_eq!(ed.snarl.nodes().count(), 2);
    ed.redo();
    assert_eq!(ed.snarl.nodes().count(), 4);
    ed.undo();
    ed.undo(); // the link
    assert_eq!(ed.snarl.wires().count(), 0);
}

#[test]
fn triangulation_fans_polygons() {
    // A unit square and a pentagon: n - 2 triangles each.
    let v = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [2.0, 0.5, 0.0],
        [1.5, 1.5, 0.0],
    ];
    let mesh = heliform_nodes::kernels::geometry::mesh::Mesh::new(
        v,
        &[vec![0, 1, 2, 3], vec![1, 4, 5, 2]],
    )
    .unwrap();
    let p = super::viewport::MeshTriangles::new(&mesh, 0);
    assert_eq!(p.triangle_count(), 4);
    // Viridis end colours #440154 and #FDE725 (matplotlib's published table).
    assert_eq!(
        super::viewport::ramp(0.0),
        egui::Color32::from_rgb(68, 1, 84)
    );
    assert_eq!(
        super::viewport::ramp(1.0),
        egui::Color32::from_rgb(253, 231, 37)
    );
}

/// A Loop sweeping the cell size of a small footprint mesh: cheap, with a mesh per run.
fn sweep_loop_graph() -> String {
    serde_json::json!({
        "heliform": 1,
        "nodes": {
            "loop": {"type": "Loop", "params": {
                "mode": "sweep",
                "variable": "mesh.edge_length_m",
                "base": 4.0,
                "values": [2.0, 3.0, 6.0],
                "metrics": ["mesh.vertex_count", "mesh.face_count", "mesh.min_angle_deg"],
                "rank_by": "mesh.face_count",
                "mesh_port": "mesh.mesh",
                "body": {
                    "heliform": 1,
                    "nodes": {
                        "footprint": {"type": "Footprint", "params": {"rectangle": {"span": 12.0, "length": 18.0}}},
                        "mesh": {"type": "Topology", "params": {"edge_length_m": 4.0}}
                    },
                    "links": [["footprint.footprint", "mesh.footprint"]]
                }
            }}
        },
        "links": []
    })
    .to_string()
}

pub(crate) fn alternatives_table() -> super::alternatives::PlotTable {
    let reg = registry();
    let file = GraphFile::parse(&sweep_loop_graph()).unwrap();
    let g = Graph::from_file(&file, &reg).unwrap();
    let session = heliform_graph::Session::new(
        reg.clone(),
        heliform_graph::FilePolicy::new(std::env::temp_dir()),
    );
    let e = heliform_graph::Evaluator::new().evaluate(&g, &heliform_graph::Request::All, &session);
    let v = e.output("loop.alternatives").expect("the loop ran");
    let table = AlternativesTable::from_json(v.as_json().unwrap()).unwrap();
    super::alternatives::PlotTable::new(&table).unwrap()
}

#[test]
fn alternatives_table_layout_brush_and_pick() {
    use super::alternatives::{layout, Kind};
    let t = alternatives_table();
    // The variable and the three numeric metrics, one row per run, the base case first.
    assert_eq!(t.axes[0], "mesh.edge_length_m");
    // The metrics in the Loop's `metrics` order, not alphabetical.
    assert_eq!(
        t.axes[1..],
        ["mesh.vertex_count", "mesh.face_count", "mesh.min_angle_deg"]
    );
    assert_eq!(t.rows.len(), 4);
    assert!(t.rows[0].base && !t.rows[1].base);
    let vc = t
        .axes
        .iter()
        .position(|a| a == "mesh.vertex_count")
        .unwrap();
    // Smaller cells, more vertices: 2 m beats 3 m beats 4 m (base) beats 6 m.
    let counts: Vec<f64> = t.rows.iter().map(|r| r.values[vc]).collect();
    assert!(
        counts[1] > counts[2] && counts[2] > counts[0] && counts[0] > counts[3],
        "{counts:?}"
    );
    // rank_by face_count, max: the 2 m run is best.
    assert!(t.rows[1].best);

    let rect = egui::Rect::from_min_size(egui::pos2(0.0, 0.0), egui::vec2(600.0, 300.0));
    let none = vec![None; t.axes.len()];
    let lay = layout(&t, &none, None, rect);
    // The base case is drawn last (on top) and in its own style; the best one is marked.
    assert_eq!(lay.lines.last().unwrap().row, 0);
    assert_eq!(lay.lines.last().unwrap().kind, Kind::Base);
    assert_eq!(
        lay.lines.iter().find(|l| l.row == 1).unwrap().kind,
        Kind::Best
    );
    // Axis ends: the largest value at the top, the smallest at the bottom.
    let top_row = &lay.lines.iter().find(|l| l.row == 1).unwrap().points[vc];
    let bottom_row = &lay.lines.iter().find(|l| l.row == 3).unwrap().points[vc];
    assert_eq!(top_row.y, lay.top);
    assert_eq!(bottom_row.y, lay.bottom);

    // Brushing the edge-length axis to [2.5, 4.5] keeps the 3 m and 4 m runs only.
    let mut brush = none.clone();
    brush[0] = Some((2.5, 4.5));
    let lay = layout(&t, &brush, None, rect);
    let kind = |r: usize| lay.lines.iter().find(|l| l.row == r).unwrap().kind;
    assert_eq!(kind(1), Kind::Filtered);
    assert_eq!(kind(3), Kind::Filtered);
    assert_eq!(kind(0), Kind::Base);
    assert_eq!(kind(2), Kind::Alternative);
    // Filtered lines go under the others.
    assert!(lay.lines[..2].iter().all(|l| l.kind == Kind::Filtered));

    // Picking: the midpoint of run 2's first segment picks run 2; a filtered line is not picked.
    let l2 = lay.lines.iter().find(|l| l.row == 2).unwrap();
    let mid = l2.points[0] + (l2.points[1] - l2.points[0]) * 0.5;
    assert_eq!(lay.pick(mid, 4.0), Some(2));
    let l3 = lay.lines.iter().find(|l| l.row == 3).unwrap();
    let mid3 = l3.points[0] + (l3.points[1] - l3.points[0]) * 0.5;
    assert_ne!(lay.pick(mid3, 1.0), Some(3));
    // Screen height and value round-trip on an axis.
    let y = lay.y(&t, vc, t.rows[2].values[vc]);
    assert!((lay.value(&t, vc, y) - t.rows[2].values[vc]).abs() < 1e-6 * t.ranges[vc].1);
}

#[test]
fn parallel_coordinates_brush_drag_and_click_select() {
    use super::alternatives::{layout, show, PlotState};
    let t = alternatives_table();
    let t2 = t.clone();
    let mut h = Harness::builder()
        .with_size(egui::vec2(640.0, 320.0))
        .build_ui_state(
            move |ui, s: &mut PlotState| {
                show(ui, &t2, s, 300.0);
            },
            PlotState::default(),
        );
    h.run_steps(2);
    // The plot fills the central panel from its top-left corner (egui's default 8 px margin).
    let rect = egui::Rect::from_min_size(egui::pos2(8.0, 8.0), egui::vec2(624.0, 300.0));
    let none = vec![None; t.axes.len()];
    let lay = layout(&t, &none, None, rect);
    // Drag along the edge-length axis from 4.5 m down to 2.5 m.
    let x = lay.axis_x[0];
    let from = egui::pos2(x, lay.y(&t, 0, 4.5));
    let to = egui::pos2(x, lay.y(&t, 0, 2.5));
    h.drag_at(from);
    h.run_steps(1);
    for k in 1..=5 {
        h.hover_at(from + (to - from) * (k as f32 / 5.0));
        h.run_steps(1);
    }
    h.drop_at(to);
    h.run_steps(2);
    let (lo, hi) = h.state().brush[0].expect("the drag brushed the axis");
    assert!(
        (lo - 2.5).abs() < 0.05 && (hi - 4.5).abs() < 0.05,
        "{lo}..{hi}"
    );
    assert!(h.state().brush[1..].iter().all(|b| b.is_none()));
    assert!(!t.passes(1, &h.state().brush) && t.passes(2, &h.state().brush));

    // Clicking run 2's line selects it.
    let lay = layout(&t, &h.state().brush, None, rect);
    let l = lay.lines.iter().find(|l| l.row == 2).unwrap();
    let p = l.points[1] + (l.points[2] - l.points[1]) * 0.5;
    h.hover_at(p);
    h.run_steps(1);
    // A press and release at one spot is a click.
    h.drag_at(p);
    h.run_steps(1);
    h.drop_at(p);
    h.run_steps(2);
    assert_eq!(h.state().selected, Some(2));
}

#[test]
fn chosen_alternative_reruns_the_body_for_its_mesh() {
    use super::alternatives::{AlternativeMesh, Rerun};
    let t = alternatives_table();
    let file: serde_json::Value = serde_json::from_str(&sweep_loop_graph()).unwrap();
    let body = file["nodes"]["loop"]["params"]["body"].clone();
    let vc = t
        .axes
        .iter()
        .position(|a| a == "mesh.vertex_count")
        .unwrap();
    let ctx = egui::Context::default();
    let mut alt = AlternativeMesh::default();
    for row in [3, 1] {
        let job = Rerun {
            body: body.clone(),
            variable: "mesh.edge_length_m".into(),
            mesh_port: "mesh.mesh".into(),
            value: t.rows[row].variable.clone(),
            graph_dir: std::env::temp_dir(),
        };
        alt.request(job.clone(), registry(), &ctx);
        let start = Instant::now();
        while alt.busy() {
            assert!(start.elapsed() < Duration::from_secs(20));
            std::thread::sleep(Duration::from_millis(5));
        }
        let (mesh, _) = alt.mesh_for(&job).unwrap().as_ref().unwrap();
        // The rerun's mesh is the one the loop tabulated for that run.
        assert_eq!(mesh.vertex_count() as f64, t.rows[row].values[vc]);
    }
}

#[test]
fn histories_plot_as_log10_per_iteration() {
    let (pts, x, y) = super::app::history_points("residual_history", &[1.0, 0.1, 0.0, 0.001]);
    assert_eq!(pts, vec![[1.0, 0.0], [2.0, -1.0], [4.0, -3.0]]);
    assert_eq!((x, y.as_str()), ("iteration", "log10 residual_history"));
    let (pts, x, _) = super::app::history_points("values", &[3.0, -1.0]);
    assert_eq!((pts, x), (vec![[0.0, 3.0], [1.0, -1.0]], "index"));
}

#[test]
fn a_years_hourly_series_plots_against_the_day_with_the_months_marked() {
    use super::app::{history_points, month_label, month_marks};
    let hours: Vec<f64> = (0..8760).map(|h| h as f64).collect();
    let (pts, x, _) = history_points("wall_irradiance_w_m2", &hours);
    // Hour 36 is noon on 2 January: day 1.5; the last hour starts at day 364 23/24.
    assert_eq!(
        (pts[36], pts[8759][0], x),
        (
            [1.5, 36.0],
            8759.0 / 24.0,
            "day of the year (hourly values)"
        )
    );
    // A 365-day year's months start on these days (1 January is day 0).
    let marks: Vec<f64> = month_marks((0.0, 364.0)).iter().map(|m| m.value).collect();
    assert_eq!(
        marks,
        [0.0, 31.0, 59.0, 90.0, 120.0, 151.0, 181.0, 212.0, 243.0, 273.0, 304.0, 334.0]
    );
    assert_eq!(month_marks((100.0, 200.0)).len(), 3);
    assert_eq!(
        (month_label(59.0).as_str(), month_label(60.0).as_str()),
        ("Mar", "")
    );
}

/// Footprint, mesh, a morning sun path on two days and a photophilic behaviour on it.
pub(crate) fn sun_graph() -> heliform_graph::Evaluation {
    let text = serde_json::json!({
        "heliform": 1,
        "nodes": {
            "footprint": {"type": "Footprint", "params": {"rectangle": {"span": 12.0, "length": 18.0}}},
            "mesh": {"type": "Topology", "params": {"edge_length_m": 3.0}},
            "sun": {"type": "SunPath", "params": {
                "location_from": "params", "latitude_deg": 46.79, "longitude_deg": 7.60, "elevation_m": 560.0,
                "times": ["2025-06-21T07:30:00Z", "2025-06-21T08:30:00Z", "2025-06-21T09:30:00Z",
                          "2025-12-21T09:30:00Z", "2025-12-21T10:30:00Z"]}},
            "photophilic": {"type": "Photophilic", "params": {"sphere_radius_m": 20.0}}
        },
        "links": [["footprint.footprint", "mesh.footprint"], ["sun.sun", "photophilic.sun"],
                  ["mesh.mesh", "photophilic.mesh"]]
    })
    .to_string();
    let reg = registry();
    let g = Graph::from_file(&GraphFile::parse(&text).unwrap(), &reg).unwrap();
    let session = heliform_graph::Session::new(
        reg.clone(),
        heliform_graph::FilePolicy::new(std::env::temp_dir()),
    );
    heliform_graph::Evaluator::new().evaluate(&g, &heliform_graph::Request::All, &session)
}

#[test]
fn overlays_place_sun_arcs_through_the_attractors() {
    use super::viewport::{dome, sun_arcs};
    let e = sun_graph();
    assert!(e.nodes().all(|n| n.error.is_none()));
    let o = super::app::overlays(&e);
    assert_eq!(o.sun.len(), 1);
    assert_eq!(
        o.attractors.len() as f64,
        e.output("photophilic.attractor_count")
            .unwrap()
            .as_number()
            .unwrap()
    );
    assert!(o
        .attractors
        .iter()
        .all(|(_, r)| *r == heliform_nodes::kernels::form::relax::SunResponse::Photophilic));
    let mesh = e
        .output("mesh.mesh")
        .unwrap()
        .downcast_arc::<heliform_nodes::kernels::geometry::mesh::Mesh>()
        .unwrap();
    // The dome is the attractor sphere: centred on the plan centre at the lowest vertex, with
    // the behaviour's radius.
    let (c, r) = dome(&mesh, &o.attractors).unwrap();
    assert!((r - 20.0).abs() < 1e-9, "{r}");
    let (lo, hi) = mesh.bounds().unwrap();
    assert_eq!(c, [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0, lo[2]]);
    // Two days, so two arcs (three and two positions), and every arc point is an attractor.
    let arcs = sun_arcs(&o.sun[0], c, r);
    assert_eq!(arcs.iter().map(|a| a.len()).collect::<Vec<_>>(), vec![3, 2]);
    for p in arcs.iter().flatten() {
        assert!(o
            .attractors
            .iter()
            .any(|(a, _)| (0..3).all(|k| (a[k] - p[k]).abs() < 1e-9)));
    }
    // Without attractors, the dome spans 1.5 times the half plan diagonal.
    let (_, r0) = dome(&mesh, &[]).unwrap();
    let half = 0.5 * ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2)).sqrt();
    assert!((r0 - 1.5 * half).abs() < 1e-9);
}

/// The editor on examples/sum.json (a = 2, b = 3, sum = a + b), evaluated.
fn sum_example() -> Harness<'static, EditorApp> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/sum.json");
    let mut h = editor_on(&path, egui::vec2(1200.0, 700.0));
    settle_eval(&mut h);
    h
}

#[test]
fn select_on_canvas_then_drag_the_inspector_value_changes_downstream() {
    // sum.json: a = 2, b = 3, sum = a + b.
    let mut h = sum_example();
    let sum = |h: &Harness<'_, EditorApp>| {
        h.state()
            .editor
            .model
            .evaluation
            .last
            .as_ref()
            .and_then(|e| e.output("sum.value")?.as_number())
    };
    assert_eq!(sum(&h), Some(5.0));

    // Select node `a` with egui-snarl's gesture, shift+click inside its frame, off its widgets
    // and labels (labels take the click for text selection), through the canvas transform.
    let model = &h.state().editor.model;
    let r = model.ui.to_global * model.ui.node_rects["a"];
    let p = egui::pos2(r.left() + 14.0, r.bottom() - 14.0);
    h.hover_at(p);
    h.run_steps(1);
    for pressed in [true, false] {
        h.event_modifiers(
            egui::Event::PointerButton {
                pos: p,
                button: egui::PointerButton::Primary,
                pressed,
                modifiers: egui::Modifiers::SHIFT,
            },
            egui::Modifiers::SHIFT,
        );
        h.run_steps(1);
    }
    h.run_steps(2);
    let ctx = h.ctx.clone();
    assert_eq!(h.state().selected(&ctx), vec!["a".to_string()]);

    // The inspector shows `a`'s params: drag its value widget 40 points to the right.
    // (The canvas has one per Number too; the inspector's is the rightmost.)
    let w = h
        .get_all_by_role(Role::SpinButton)
        .map(|n| n.rect())
        .max_by(|a, b| a.center().x.total_cmp(&b.center().x))
        .unwrap();
    assert!(w.left() > h.state().editor.model.ui.canvas_rect.right());
    drag_right(&mut h, w.center(), 40.0, 8);
    settle_eval(&mut h);
    let a = h
        .state()
        .editor
        .model
        .document
        .graph
        .node("a")
        .unwrap()
        .params()
        .get("value")
        .and_then(|v| v.as_f64())
        .unwrap();
    assert!(a > 2.0, "dragging right raises the value, got {a}");
    // The downstream node follows: sum = a + 3.
    assert_eq!(sum(&h), Some(a + 3.0));
    // One drag, one undo step: back to 2 + 3.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    settle_eval(&mut h);
    assert_eq!(sum(&h), Some(5.0));
}

#[test]
fn a_plain_click_on_a_node_title_inspects_it() {
    // sum.json: clicking the title `b` (no modifier) shows b's params in the inspector.
    let mut h = sum_example();
    let ctx = h.ctx.clone();
    assert!(h.state().inspected(&ctx).is_empty());
    // The label `b` in the top strip of node b's frame (sum's input pin is also labelled `b`).
    // The canvas is a transformed layer: its widgets report graph-space rects.
    let title = click_on_node(&mut h, "b", "b", |(frame, r)| {
        r.center().y < frame.top() + 30.0
    });
    h.run_steps(2);
    assert_eq!(h.state().inspected(&ctx), vec!["b".to_string()]);
    // The inspector now has b's value widget, to the right of the canvas.
    assert!(h
        .get_all_by_role(Role::SpinButton)
        .any(|n| n.rect().left() > h.state().editor.model.ui.canvas_rect.right()));
    // The title still drags the node: 60 points to the right moves its frame.
    let before = h.state().editor.model.ui.node_rects["b"];
    drag_right(&mut h, title.center(), 60.0, 6);
    let after = h.state().editor.model.ui.node_rects["b"];
    assert!(
        after.left() > before.left() + 20.0,
        "{before:?} -> {after:?}"
    );
}

/// Clicks (no modifier) the widget labelled `label` inside canvas node `node`'s frame that
/// `pick` accepts (given the frame and the widget, in graph space); returns where it is on the
/// screen. The canvas is a transformed layer: its widgets report graph-space rects.
fn click_on_node(
    h: &mut Harness<'_, EditorApp>,
    node: &str,
    label: &str,
    pick: impl Fn((egui::Rect, egui::Rect)) -> bool,
) -> egui::Rect {
    let model = &h.state().editor.model;
    let (frame, to_global) = (model.ui.node_rects[node], model.ui.to_global);
    let at = h
        .get_all_by_label(label)
        .map(|n| n.rect())
        .find(|r| frame.contains(r.center()) && pick((frame, *r)))
        .map(|r| to_global * r)
        .unwrap_or_else(|| panic!("`{label}` on node {node}"));
    h.hover_at(at.center());
    h.run_steps(1);
    for pressed in [true, false] {
        h.event(egui::Event::PointerButton {
            pos: at.center(),
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
        h.run_steps(1);
    }
    at
}

/// The inspector's sliders (right of the canvas), top to bottom.
fn inspector_sliders(h: &Harness<'_, EditorApp>) -> Vec<egui::Rect> {
    let right = h.state().editor.model.ui.canvas_rect.right();
    let mut r: Vec<egui::Rect> = h
        .get_all_by_role(Role::Slider)
        .map(|n| n.rect())
        .filter(|r| r.left() > right)
        .collect();
    r.sort_by(|a, b| a.top().total_cmp(&b.top()));
    r
}

/// Drags with the primary button from `from` by `distance` points to the right, in `steps`
/// moves, and drops.
fn drag_right(h: &mut Harness<'_, EditorApp>, from: egui::Pos2, distance: f32, steps: usize) {
    h.hover_at(from);
    h.run_steps(1);
    h.drag_at(from);
    h.run_steps(1);
    for k in 1..=steps {
        h.hover_at(from + egui::vec2(distance * k as f32 / steps as f32, 0.0));
        h.run_steps(1);
    }
    h.drop_at(from + egui::vec2(distance, 0.0));
    h.run_steps(3);
}

#[test]
fn a_slider_spans_the_design_range_and_keeps_its_own_domain_in_the_file() {
    // Photophilic's weight is valid from 0 to 1e9; its declared design range is 0 to 2.
    let dir = scratch("slider");
    let path = dir.join("g.json");
    let mut app = EditorApp::new(registry());
    app.editor
        .add_node("Photophilic", egui::pos2(10.0, 20.0))
        .unwrap();
    app.editor.model.ui.inspected = Some("photophilic".into());
    let decl = app
        .editor
        .model
        .document
        .graph
        .node("photophilic")
        .unwrap()
        .kind
        .decl
        .clone();
    let weight = decl.param_decl("weight").unwrap();
    assert_eq!(
        super::canvas::slider_domain(&app.editor.model, "photophilic", weight),
        Some([0.0, 2.0])
    );
    // Which of the inspector's sliders is the weight's: declaration order.
    let index = decl
        .params
        .iter()
        .filter(|p| super::canvas::slider_domain(&app.editor.model, "photophilic", p).is_some())
        .position(|p| p.name == "weight")
        .unwrap();
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 900.0))
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app);
    h.run_steps(3);
    let value = |h: &Harness<'_, EditorApp>| {
        h.state()
            .editor
            .model
            .document
            .graph
            .node("photophilic")
            .unwrap()
            .params()
            .get("weight")
            .and_then(|v| v.as_f64())
            .unwrap()
    };
    // A drag to the end reaches the design range's end, not the validity bound.
    let rect = inspector_sliders(&h)[index];
    drag_right(&mut h, rect.center(), 400.0, 10);
    assert_eq!(value(&h), 2.0);

    // The designer's own domain: the same drag now ends at 0.5, and the domain is saved under
    // the node's `view` entry and read back.
    h.state_mut()
        .editor
        .model
        .set_slider_domain("photophilic", "weight", Some([0.0, 0.5]));
    h.run_steps(2);
    let rect = inspector_sliders(&h)[index];
    drag_right(&mut h, rect.center(), 400.0, 10);
    assert_eq!(value(&h), 0.5);
    h.state_mut().editor.save_as(&path).unwrap();
    let file = GraphFile::parse(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(
        file.view["photophilic"]["sliders"]["weight"],
        serde_json::json!([0.0, 0.5])
    );
    let mut ed2 = Editor::new(registry());
    ed2.open(&path).unwrap();
    assert_eq!(
        super::canvas::slider_domain(&ed2.model, "photophilic", weight),
        Some([0.0, 0.5])
    );
    // Back to the declared range: the entry goes.
    ed2.model.set_slider_domain("photophilic", "weight", None);
    assert!(ed2.model.document.graph.view()["photophilic"]
        .get("sliders")
        .is_none());
    std::fs::remove_dir_all(&dir).ok();
}

/// Waits until node `id` has run for a moment, presses Stop, and returns the time from the
/// frame that took the click to the cancelled result (polled without drawing frames, so the time
/// is the evaluation's, not the harness's). Fails unless `id` ended cancelled.
fn stop_while_running(h: &mut Harness<'_, EditorApp>, id: &str) -> Duration {
    let start = Instant::now();
    loop {
        h.step();
        // Independent nodes compute at the same time: `id` is one of those running.
        let running = h
            .state()
            .editor
            .model
            .evaluation
            .worker
            .progress
            .lock()
            .unwrap()
            .running
            .contains(&id.to_string());
        if running {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "`{id}` never started"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(Duration::from_millis(200));
    h.step();
    assert!(
        h.state().editor.model.evaluation.worker.busy(),
        "`{id}` ended before Stop"
    );
    h.get_by_label("Stop").click();
    h.step(); // the frame that takes the click
    let pressed = Instant::now();
    while h.state().editor.model.evaluation.worker.busy() {
        h.state_mut().editor.model.poll();
        assert!(
            pressed.elapsed() < Duration::from_secs(10),
            "Stop did not end the evaluation of `{id}`"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
    let latency = pressed.elapsed();
    h.run_steps(2);
    let e = h.state().editor.model.evaluation.last.clone().unwrap();
    assert_eq!(
        e.node(id).unwrap().status,
        heliform_graph::Status::Cancelled,
        "`{id}`"
    );
    eprintln!(
        "Stop during `{id}`: result after {:.1} ms",
        latency.as_secs_f64() * 1e3
    );
    latency
}

/// The editor on graph file `text`, written as `graph.json` in a scratch folder `name`, and
/// evaluated; returns the file's path and the harness.
fn open_written(name: &str, text: &str) -> (std::path::PathBuf, Harness<'static, EditorApp>) {
    let path = scratch(name).join("graph.json");
    std::fs::write(&path, text).unwrap();
    let mut h = editor_on(&path, egui::vec2(1400.0, 900.0));
    settle_eval(&mut h);
    (path, h)
}

fn open_example(name: &str) -> Harness<'static, EditorApp> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name);
    editor_on(&path, egui::vec2(1400.0, 900.0))
}

/// The editor with the graph file `path` open, in a window of `size`, not yet evaluated.
fn editor_on(path: &std::path::Path, size: egui::Vec2) -> Harness<'static, EditorApp> {
    let mut app = EditorApp::new(registry());
    app.open(path.to_path_buf()).unwrap();
    Harness::builder()
        .with_size(size)
        .build_ui_state(|ui, app: &mut EditorApp| app.show(ui), app)
}

#[test]
fn stop_ends_a_runaway_relax_and_the_next_edit_evaluates() {
    // The Heimberg form with a photophilic weight of 1.2e8 relaxes for minutes.
    let mut h = open_example("heimberg_form.json");
    settle_eval(&mut h);
    h.state_mut()
        .editor
        .model
        .set_param("photophilic", "weight", Some(serde_json::json!(1.2e8)))
        .unwrap();
    stop_while_running(&mut h, "form");
    // The next edit evaluates the graph again, to the end.
    h.state_mut()
        .editor
        .model
        .set_param("photophilic", "weight", Some(serde_json::json!(1.0)))
        .unwrap();
    settle_eval(&mut h);
    let e = h.state().editor.model.evaluation.last.clone().unwrap();
    assert!(e.succeeded(), "the graph evaluates after Stop");
}

#[test]
fn stop_ends_radiation_and_daylight_while_they_cast_rays() {
    // The Heimberg environment: Radiation and Daylight each cast rays for seconds.
    let mut h = open_example("heimberg_environment.json");
    stop_while_running(&mut h, "radiation");
    // Daylight at its defaults ends within the test's 200 ms: a finer grid and the finest rays
    // keep it casting for seconds.
    for (param, value) in [
        ("grid_m", serde_json::json!(1.0)),
        ("rays_per_patch", serde_json::json!(16)),
    ] {
        h.state_mut()
            .editor
            .model
            .set_param("daylight", param, Some(value))
            .unwrap();
    }
    stop_while_running(&mut h, "daylight");
}

#[test]
fn the_editor_writes_exports_to_its_own_folder_never_beside_the_graph() {
    let dir = scratch("exports");
    let path = dir.join("g.json");
    std::fs::write(
        &path,
        r#"{
  "heliform": 1,
  "nodes": {
    "export": { "type": "MeshExport", "params": { "path": "plan.ply" } },
    "footprint": { "type": "Footprint", "params": { "rectangle": { "length": 12.0, "span": 8.0 } } },
    "mesh": { "type": "Topology", "params": { "edge_length_m": 2.0, "pattern": "quad" } }
  },
  "links": [
    ["footprint.footprint", "mesh.footprint"],
    ["mesh.mesh", "export.mesh"]
  ]
}
"#,
    )
    .unwrap();
    let out = super::state::editor_files(&dir).out_dir;
    std::fs::remove_file(out.join("plan.ply")).ok();
    let mut h = editor_on(&path, egui::vec2(1000.0, 700.0));
    settle_eval(&mut h);
    let e = h.state().editor.model.evaluation.last.clone().unwrap();
    assert!(e.succeeded(), "the graph evaluates");
    assert!(
        !dir.join("plan.ply").exists(),
        "nothing written beside the graph"
    );
    assert!(
        out.join("plan.ply").is_file(),
        "the export is in {}",
        out.display()
    );
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("g.json")]);
    // File > Export files... writes them where the designer says: `out` beside the graph by
    // default, the same file as the live evaluation's.
    h.get_by_label("File").click();
    h.run_steps(2);
    h.get_by_label("Export files…").click();
    h.run_steps(2);
    h.get_by_label("Export").click();
    h.run_steps(2);
    let start = Instant::now();
    while h.state().export.is_some() {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "the export did not finish"
        );
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
    let exported = dir.join("out").join("plan.ply");
    assert_eq!(
        std::fs::read(&exported).unwrap(),
        std::fs::read(out.join("plan.ply")).unwrap()
    );
    let message = h.state().editor.model.evaluation.message.clone().unwrap();
    assert!(
        message.text.starts_with("exported 1 file(s) to "),
        "{}",
        message.text
    );
    assert!(!message.error);
    std::fs::remove_dir_all(&dir).ok();
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn the_inspector_draws_relax_as_it_relaxes() {
    // The Heimberg form inspected at node `form`; dynamic relaxation takes long enough (about a
    // second) to show its shape on the way.
    let mut h = open_example("heimberg_form.json");
    settle_eval(&mut h);
    h.state_mut().editor.model.ui.inspected = Some("form".into());
    h.state_mut()
        .editor
        .model
        .set_param(
            "form",
            "method",
            Some(serde_json::json!("dynamic_relaxation")),
        )
        .unwrap();
    settle_eval(&mut h);
    h.state_mut()
        .editor
        .model
        .set_param("photophilic", "weight", Some(serde_json::json!(0.5)))
        .unwrap();
    let edited = Instant::now();
    let mut first: Option<Duration> = None;
    let mut live_meshes = std::collections::BTreeSet::new();
    // Polled without drawing frames (a frame of this canvas takes longer than a preview lives).
    while h.state().editor.model.evaluation.worker.busy() {
        h.state_mut().editor.model.poll();
        if let Some((m, hash)) = h.state().editor.model.evaluation.worker.preview("form") {
            first.get_or_insert(edited.elapsed());
            assert_eq!(m.vertices.len(), 925, "the whole Heimberg 2 m mesh");
            live_meshes.insert(hash);
        }
        assert!(edited.elapsed() < Duration::from_secs(60), "did not settle");
        std::thread::sleep(Duration::from_millis(2));
    }
    let settled = edited.elapsed();
    let first = first.expect("no shape shown while relaxing");
    eprintln!(
        "weight change to first shape {:.0} ms, to settled {:.0} ms, {} shapes drawn",
        first.as_secs_f64() * 1e3,
        settled.as_secs_f64() * 1e3,
        live_meshes.len()
    );
    assert!(live_meshes.len() >= 2, "the shape moved on screen");
    // Settled: the inspector shows the result, not a preview.
    h.run_steps(2);
    assert!(h
        .state()
        .editor
        .model
        .evaluation
        .worker
        .preview("form")
        .is_none());
    assert!(h
        .state()
        .editor
        .model
        .evaluation
        .last
        .as_ref()
        .unwrap()
        .succeeded());
}

#[test]
fn a_weight_change_restarts_relax_from_its_last_equilibrium() {
    use heliform_graph::{Evaluator, FilePolicy, Request, Session};
    use heliform_nodes::kernels::geometry::mesh::Mesh;
    let mut h = open_example("heimberg_form.json");
    let set = |h: &mut Harness<'_, EditorApp>, node: &str, param: &str, v: serde_json::Value| {
        h.state_mut()
            .editor
            .model
            .set_param(node, param, Some(v))
            .unwrap();
    };
    set(&mut h, "form", "method", serde_json::json!("newton"));
    settle_eval(&mut h);
    set(&mut h, "photophilic", "weight", serde_json::json!(1.05));
    let edited = Instant::now();
    settle_eval(&mut h);
    eprintln!(
        "weight change to the settled shape, started from the last equilibrium: {:.0} ms (frames included)",
        edited.elapsed().as_secs_f64() * 1e3
    );
    let model = &h.state().editor.model;
    let warm = model.evaluation.last.clone().unwrap();
    let notes = warm.output("form.notes").and_then(|v| v.as_text()).unwrap();
    assert!(notes.contains("last equilibrium"), "{notes}");
    // The same graph from a cold start, as `heliform run` evaluates it.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let session = Session::new(registry(), FilePolicy::new(&dir));
    let request = Request::outputs(&model.document.graph, ["form.mesh"]).unwrap();
    let cold = Evaluator::new().evaluate(&model.document.graph, &request, &session);
    let mesh = |e: &heliform_graph::Evaluation| {
        e.output("form.mesh")
            .and_then(|v| v.downcast::<Mesh>())
            .unwrap()
            .vertices
            .clone()
    };
    let (w, c) = (mesh(&warm), mesh(&cold));
    let gap = w
        .iter()
        .zip(&c)
        .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
        .fold(0.0, f64::max);
    eprintln!("largest vertex gap to a cold start: {gap:.2e} m");
    // Relax's tolerance is 1e-6 of the load; the shells are metres across
    assert!(gap < 1e-4, "warm and cold shapes differ by {gap} m");
}

#[test]
fn a_promoted_param_is_driven_by_a_number_saved_in_the_links_and_demoted() {
    let dir = scratch("promote");
    let path = dir.join("g.json");
    let mut h = harness();
    h.run_steps(2);
    let (src, dst) = {
        let ed = &mut h.state_mut().editor;
        let src = ed.add_node("Number", egui::pos2(0.0, 0.0)).unwrap();
        let dst = ed.add_node("Number", egui::pos2(300.0, 0.0)).unwrap();
        ed.model
            .set_param(&src, "value", Some(serde_json::json!(4.0)))
            .unwrap();
        ed.model
            .set_param(&dst, "value", Some(serde_json::json!(7.0)))
            .unwrap();
        (src, dst)
    };
    // The canvas viewer's pin count, as egui-snarl asks it.
    let pins = |h: &mut Harness<'_, EditorApp>, id: &str| {
        let ed = &mut h.state_mut().editor;
        let node = ed.snarl.get_node(ed.snarl_id(id).unwrap()).unwrap().clone();
        Viewer {
            model: &mut ed.model,
        }
        .inputs(&node)
    };
    assert_eq!(
        pins(&mut h, &dst),
        0,
        "a Number has no input until a param is promoted"
    );
    {
        let ed = &mut h.state_mut().editor;
        super::state::set_promoted(&mut ed.model, &mut ed.snarl, &dst, "value", true);
    }
    h.run_steps(3);
    assert_eq!(pins(&mut h, &dst), 1);
    assert!(
        h.query_by_label("⚙ value").is_some(),
        "the promoted param shows as a pin"
    );
    // The wire goes to the param pin, the path a drag takes.
    canvas_link(&mut h, (&src, 0), (&dst, 0));
    h.run_steps(2);
    settle_eval(&mut h);
    let ev = h.state().editor.model.evaluation.last.clone().unwrap();
    assert_eq!(
        ev.output(&format!("{dst}.value"))
            .and_then(|v| v.as_number()),
        Some(4.0),
        "the link's value replaces the param's own 7"
    );
    assert!(h.query_by_label(&format!("value ← {src}.value")).is_some());
    // A slider edit of the driving Number reaches the driven one.
    h.state_mut()
        .editor
        .model
        .set_param(&src, "value", Some(serde_json::json!(5.5)))
        .unwrap();
    settle_eval(&mut h);
    let ev = h.state().editor.model.evaluation.last.clone().unwrap();
    assert_eq!(
        ev.output(&format!("{dst}.value"))
            .and_then(|v| v.as_number()),
        Some(5.5)
    );
    // Saved as a link, the promotion under `view`; reopened with the wire on the pin.
    h.state_mut().editor.save_as(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let file = GraphFile::parse(&text).unwrap();
    assert_eq!(
        file.links,
        vec![[format!("{src}.value"), format!("{dst}.value")]]
    );
    assert_eq!(file.view[&dst]["promoted"], serde_json::json!(["value"]));
    let mut again = Editor::new(registry());
    again.open(&path).unwrap();
    assert_eq!(again.snarl.wires().count(), 1);
    again.save_as(&path).unwrap();
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        text,
        "a reload saves the same file"
    );
    // Demoting removes the link: the param's own value serves again.
    {
        let ed = &mut h.state_mut().editor;
        super::state::set_promoted(&mut ed.model, &mut ed.snarl, &dst, "value", false);
    }
    settle_eval(&mut h);
    assert_eq!(h.state().editor.snarl.wires().count(), 0);
    assert_eq!(pins(&mut h, &dst), 0);
    let ev = h.state().editor.model.evaluation.last.clone().unwrap();
    assert_eq!(
        ev.output(&format!("{dst}.value"))
            .and_then(|v| v.as_number()),
        Some(7.0)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_loop_body_opens_on_its_own_canvas_and_comes_back_into_the_file() {
    let dir = scratch("body");
    let path = dir.join("loop.json");
    // The file as the editor writes it (canonical, with its layout), so a round trip can be
    // compared byte for byte.
    let mut ed = Editor::new(registry());
    ed.load_text(&sweep_loop_graph(), None).unwrap();
    ed.save_as(&path).unwrap();
    let original = std::fs::read_to_string(&path).unwrap();

    let mut h = editor_on(&path, egui::vec2(1400.0, 900.0));
    settle_eval(&mut h);
    // The body is a button on the Loop, not a JSON text box; clicked in the inspector (kittest's
    // pointer does not reach widgets inside the transformed canvas layer).
    let open_body = |h: &mut Harness<'_, EditorApp>| {
        h.state_mut().editor.model.ui.inspected = Some("loop".into());
        h.run_steps(2);
        // The inspector's button, right of the canvas, below the alternatives.
        let rightmost = |h: &Harness<'_, EditorApp>, click: bool| {
            let button = h
                .get_all_by_label("Open body (2 nodes) ›")
                .max_by(|a, b| a.rect().min.x.total_cmp(&b.rect().min.x))
                .expect("the body button");
            match click {
                true => button.click(),
                false => button.scroll_to_me(),
            }
        };
        rightmost(h, false);
        h.run_steps(3);
        rightmost(h, true);
        h.run_steps(3);
        settle_eval(h);
    };
    open_body(&mut h);
    {
        let ed = &h.state().editor;
        assert_eq!(ed.outer.len(), 1);
        let ids: Vec<String> = ed.snarl.nodes().map(|n| n.id.clone()).collect();
        assert_eq!(ids.len(), 2);
        assert!(
            ids.contains(&"footprint".into()) && ids.contains(&"mesh".into()),
            "{ids:?}"
        );
        // The body evaluates on its own: one alternative, the Topology at its own 4 m.
        let ev = ed.model.evaluation.last.clone().unwrap();
        assert!(ev.output("mesh.mesh").is_some());
        assert!(!ed.is_dirty(), "opening a body is not an edit");
    }
    assert!(
        h.query_by_label("loop (body)").is_some(),
        "the breadcrumb names the body"
    );
    // Back without an edit: the file saves identical.
    h.get_by_label("⬑ Back").click();
    h.run_steps(3);
    assert!(h.state().editor.outer.is_empty());
    assert!(!h.state().editor.is_dirty());
    h.state_mut().editor.save_as(&path).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), original);

    // An edit inside the body: one undoable edit of the enclosing graph, saved into the file.
    open_body(&mut h);
    h.state_mut()
        .editor
        .model
        .set_param("mesh", "edge_length_m", Some(serde_json::json!(5.0)))
        .unwrap();
    h.run_steps(2);
    // Saving from inside the body writes the whole file with the body in it.
    h.state_mut().editor.save_as(&path).unwrap();
    let saved = GraphFile::parse(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let body = &saved.nodes["loop"].params["body"];
    assert_eq!(
        body["nodes"]["mesh"]["params"]["edge_length_m"],
        serde_json::json!(5.0)
    );
    assert!(!h.state().editor.is_dirty());
    h.state_mut().editor.leave_body();
    h.run_steps(2);
    settle_eval(&mut h);
    let ed = &h.state().editor;
    assert!(ed.outer.is_empty());
    assert!(!ed.is_dirty(), "the saved body is what came back");
    // The Topology's edge length inside the Loop's body, as the enclosing graph holds it.
    let edge = |h: &Harness<'_, EditorApp>| {
        let graph = &h.state().editor.model.document.graph;
        let body = graph
            .node("loop")
            .unwrap()
            .params()
            .get("body")
            .unwrap()
            .clone();
        body["nodes"]["mesh"]["params"]["edge_length_m"].clone()
    };
    assert_eq!(edge(&h), serde_json::json!(5.0));
    // Undo in the enclosing graph takes the body edit back whole.
    h.state_mut().editor.undo();
    h.run_steps(2);
    assert_eq!(edge(&h), serde_json::json!(4.0));

    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_unknown_node_type_opens_as_a_placeholder_that_keeps_its_params_and_links() {
    let dir = scratch("missing");
    let path = dir.join("newer.json");
    // A graph from a build with a node type this one lacks, between two known nodes.
    let text = GraphFile::parse(
        r#"{"heliform": 1,
            "nodes": {
              "a": {"type": "Number", "params": {"value": 2}},
              "solver": {"type": "KangarooSolver", "params": {"threshold": 1e-9, "goals": ["anchor", "length"]}},
              "sum": {"type": "Add"}
            },
            "links": [["a.value", "solver.x"], ["a.value", "sum.a"], ["solver.result", "sum.b"]],
            "view": {"a": {"x": 0, "y": 0}, "solver": {"x": 300, "y": 0}, "sum": {"x": 600, "y": 0}}}"#,
    )
    .unwrap()
    .to_canonical_string();
    std::fs::write(&path, &text).unwrap();
    let mut h = editor_on(&path, egui::vec2(1200.0, 700.0));
    settle_eval(&mut h);
    {
        let ed = &h.state().editor;
        assert_eq!(
            ed.snarl.nodes().count(),
            3,
            "the placeholder is on the canvas"
        );
        assert_eq!(ed.snarl.wires().count(), 3, "with its links");
        let message = ed.model.evaluation.message.as_ref().unwrap().text.clone();
        assert!(message.contains("`solver` (KangarooSolver)"), "{message}");
        // The rest evaluates; the input the placeholder fed says it needs a link.
        let ev = ed.model.evaluation.last.clone().unwrap();
        assert_eq!(ev.output("a.value").and_then(|v| v.as_number()), Some(2.0));
        let sum = ev.node("sum").unwrap();
        assert!(
            sum.error
                .as_deref()
                .unwrap_or("")
                .contains("input `b` needs a link"),
            "{:?}",
            sum.error
        );
        assert!(!ed.is_dirty());
    }
    assert!(h.query_by_label("⚠ solver").is_some());
    assert!(h.query_by_label("KangarooSolver (unknown type)").is_some());
    // An edit elsewhere, undone: the placeholder survives the history.
    h.state_mut()
        .editor
        .model
        .set_param("a", "value", Some(serde_json::json!(3.0)))
        .unwrap();
    h.state_mut().editor.settle();
    h.state_mut().editor.undo();
    h.run_steps(2);
    assert_eq!(h.state().editor.snarl.nodes().count(), 3);
    // Saved back byte for byte: params, links and layout of the unknown node kept.
    h.state_mut().editor.save_as(&path).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), text);
    // Deleting it drops it and its links from the file.
    h.state_mut().editor.remove_nodes(&["solver".to_string()]);
    h.state_mut().editor.save_as(&path).unwrap();
    let file = GraphFile::parse(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert!(!file.nodes.contains_key("solver"));
    assert_eq!(
        file.links,
        vec![["a.value".to_string(), "sum.a".to_string()]]
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_legend_spans_percentiles_so_a_peak_does_not_flatten_the_colours() {
    use super::viewport::{legend_range, LegendRange};
    // 0, 1, ..., 99 and a peak at a support. numpy: np.percentile(np.r_[np.arange(100), 1e6],
    // [5, 95]) = [5, 95].
    let mut values: Vec<f32> = (0..100).map(|i| i as f32).collect();
    values.push(1e6);
    assert_eq!(legend_range(&values, LegendRange::Full), (0.0, 1e6));
    assert_eq!(legend_range(&values, LegendRange::Percentiles), (5.0, 95.0));
    assert_eq!(
        legend_range(&values, LegendRange::Typed(50.0, 10.0)),
        (10.0, 50.0)
    );
    // Interpolated between neighbours: np.percentile([0, 10], 5) = 0.5.
    let (lo, hi) = legend_range(&[0.0, 10.0], LegendRange::Percentiles);
    assert!(
        (lo - 0.5).abs() < 1e-6 && (hi - 9.5).abs() < 1e-6,
        "{lo} {hi}"
    );
    assert_eq!(legend_range(&[f32::NAN], LegendRange::Full), (0.0, 1.0));
}

/// A year of hourly sun positions at Heimberg (46.79 N, 7.60 E, UTC+1), the sun up only.
pub(crate) fn year_sun_path() -> Arc<heliform_nodes::values::SunPath> {
    let text = serde_json::json!({
        "heliform": 1,
        "nodes": {"sun": {"type": "SunPath", "params": {
            "location_from": "params", "latitude_deg": 46.79, "longitude_deg": 7.60,
            "elevation_m": 560.0, "utc_offset_h": 1.0,
            "period": {"year": 2025, "start": "01-01", "end": "12-31", "hours": [0, 23],
                       "step_minutes": 60, "offset_minutes": 0}}}},
        "links": []
    })
    .to_string();
    let reg = registry();
    let g = Graph::from_file(&GraphFile::parse(&text).unwrap(), &reg).unwrap();
    let session = heliform_graph::Session::new(
        reg.clone(),
        heliform_graph::FilePolicy::new(std::env::temp_dir()),
    );
    let e = heliform_graph::Evaluator::new().evaluate(&g, &heliform_graph::Request::All, &session);
    e.output("sun.sun").unwrap().downcast_arc().unwrap()
}

#[test]
fn a_years_sun_path_draws_as_month_arcs_and_hour_lines() {
    use super::viewport::sun_diagram;
    let sun = year_sun_path();
    let d = sun_diagram(&sun, [0.0; 3], 1.0).expect("a year is drawn as a diagram");
    let months: Vec<u32> = d.months.iter().map(|(m, _)| *m).collect();
    assert_eq!(months, (1..=12).collect::<Vec<_>>());
    // Every point of the solstices' arcs lies on the declination circle +-23.44 deg: from the
    // altitude a and azimuth A of a point, sin(decl) = sin(lat) sin(a) + cos(lat) cos(a) cos(A)
    // (A from north; refraction lifts the low sun, so points under 5 deg are left out).
    let lat = 46.79f64.to_radians();
    for (month, decl) in [(6, 23.44f64), (12, -23.44)] {
        let arc = &d.months.iter().find(|(m, _)| *m == month).unwrap().1;
        assert!(arc.len() >= 7, "{month}: {} points", arc.len());
        for p in arc.iter().filter(|p| p[2] > 5f64.to_radians().sin()) {
            let alt = p[2].asin();
            let az = p[0].atan2(p[1]);
            let sin_decl = lat.sin() * alt.sin() + lat.cos() * alt.cos() * az.cos();
            let got = sin_decl.asin().to_degrees();
            assert!((got - decl).abs() < 0.3, "month {month}: declination {got}");
        }
    }
    // One hour line per clock time the sun is up on most days; noon's runs the whole year.
    assert!(d.hours.len() >= 12, "{} hour lines", d.hours.len());
    let noon = d
        .hours
        .iter()
        .map(|(m, runs)| (m, runs.iter().map(Vec::len).sum::<usize>()));
    assert!(
        noon.clone().any(|(_, n)| n >= 360),
        "{:?}",
        noon.collect::<Vec<_>>()
    );
    // A few chosen instants stay points and arcs.
    let few = sun_graph();
    let o = super::app::overlays(&few);
    assert!(sun_diagram(&o.sun[0], [0.0; 3], 1.0).is_none());
}

#[test]
fn an_optimize_search_plots_its_numeric_variables_objectives_and_constraints() {
    use heliform_nodes::design::optimization::{OptimizationTable, Row, Sense};
    let row = |index: usize, weight: f64, exposure: &str, energy: f64, pareto: bool| Row {
        index,
        generation: 0,
        variables: vec![serde_json::json!(weight), serde_json::json!(exposure)],
        objectives: vec![energy, 70.0 + weight],
        constraints: vec![0.03 + 0.01 * weight],
        feasible: true,
        pareto,
    };
    let table = OptimizationTable {
        variables: vec!["photophilic.weight".into(), "photophilic.exposure".into()],
        objectives: vec![
            "energy.total_kwh (kWh)".into(),
            "radiation.below (kWh/m2)".into(),
        ],
        senses: vec![Sense::Minimise, Sense::Maximise],
        constraints: vec!["fe.max_displacement_m (m)".into()],
        baseline: row(0, 0.0, "uniform", 340.0, false),
        rows: vec![
            row(1, 1.0, "lit", 330.0, true),
            row(2, 2.0, "uniform", 350.0, false),
        ],
        reference: vec![450.0, -30.0],
        history: vec![],
    };
    let t = super::alternatives::PlotTable::from_optimization(&table).unwrap();
    // The choice is not an axis; the rest are, in the table's order.
    assert_eq!(
        t.axes,
        [
            "photophilic.weight",
            "energy.total_kwh (kWh)",
            "radiation.below (kWh/m2)",
            "fe.max_displacement_m (m)"
        ]
    );
    assert_eq!(t.rows.len(), 3);
    assert!(t.rows[0].base && !t.rows[0].best);
    assert!(
        t.rows[1].best && !t.rows[2].best,
        "the Pareto set is highlighted"
    );
    assert_eq!(t.rows[2].values, vec![2.0, 350.0, 72.0, 0.05]);
    assert_eq!(t.ranges[1], (330.0, 350.0));
    // The scatter of the two objectives: the runs, and the front through the Pareto runs.
    let mut table = table;
    table.rows[1].feasible = false;
    table.rows.push(row(3, 0.5, "lit", 320.0, true));
    let s = super::alternatives::Scatter::new(&table).unwrap();
    assert_eq!(s.infeasible, vec![[350.0, 72.0]]);
    assert_eq!(s.feasible, vec![[330.0, 71.0], [320.0, 70.5]]);
    assert_eq!(
        s.front,
        vec![[320.0, 70.5], [330.0, 71.0]],
        "in the order of energy"
    );
}

#[test]
fn a_previewed_node_draws_its_mesh_beside_the_inspected_one_and_the_toggle_is_saved() {
    // Two meshes of one footprint: the inspected 2 m quads and a previewed 4 m grid.
    let (path, mut h) = open_written(
        "preview",
        r#"{ "heliform": 1, "nodes": {
            "footprint": { "type": "Footprint", "params": { "rectangle": { "length": 24.0, "span": 16.0 } } },
            "coarse": { "type": "Topology", "params": { "edge_length_m": 4.0, "pattern": "quad" } },
            "fine": { "type": "Topology", "params": { "edge_length_m": 2.0, "pattern": "quad" } } },
          "links": [["footprint.footprint", "coarse.footprint"], ["footprint.footprint", "fine.footprint"]] }"#,
    );
    h.state_mut().editor.model.ui.inspected = Some("fine".into());
    h.run_steps(2);
    let faces = |h: &Harness<'_, EditorApp>| -> Vec<(usize, bool)> {
        let layers = h.state().layers();
        layers
            .iter()
            .map(|l| (l.mesh.face_count(), l.highlighted))
            .collect()
    };
    // 24 x 16 m at 2 m: 12 x 8 quads; at 4 m: 6 x 4.
    assert_eq!(faces(&h), vec![(96, true)]);
    let evaluated = h.state().editor.model.evaluation.last.clone().unwrap();
    // The eye on the coarse node's header turns its preview on.
    click_on_node(&mut h, "coarse", "👁", |_| true);
    h.run_steps(2);
    assert_eq!(faces(&h), vec![(96, true), (24, false)]);
    assert!(
        std::sync::Arc::ptr_eq(
            &evaluated,
            h.state().editor.model.evaluation.last.as_ref().unwrap()
        ),
        "a preview toggle evaluates nothing"
    );
    // The docked view under the canvas draws both.
    assert!(h.query_by_label_contains("2 meshes").is_some());
    // A layout edit: saved under the node's view, undone like a move, and no re-evaluation.
    h.state_mut().save(None);
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(saved["view"]["coarse"]["preview"], serde_json::json!(true));
    assert!(saved["view"]["fine"].get("preview").is_none());
    h.state_mut().editor.undo();
    h.run_steps(2);
    assert_eq!(faces(&h), vec![(96, true)]);
    // With nothing inspected the previewed meshes still show.
    h.state_mut().editor.redo();
    h.state_mut().editor.model.ui.inspected = None;
    h.run_steps(2);
    assert_eq!(faces(&h), vec![(24, false)]);
}

#[test]
fn a_note_shows_its_lines_on_the_canvas_and_computes_nothing() {
    let (_, h) = open_written(
        "note",
        r#"{ "heliform": 1, "nodes": {
            "a": { "type": "Number", "params": { "value": 2 } },
            "why": { "type": "Note", "params": { "text": "Pads of 1.5 m:\nthe thrust over 3 m" } } },
          "links": [] }"#,
    );
    let e = h.state().editor.model.evaluation.last.clone().unwrap();
    let note = e.node("why").unwrap();
    assert_eq!(note.status, heliform_graph::Status::Computed);
    assert!(note.outputs.is_empty());
    // Its text is a multi-line field on the node (nothing is inspected, so the canvas holds the
    // only one).
    let fields: Vec<String> = h
        .get_all_by_role(Role::MultilineTextInput)
        .filter_map(|n| n.value())
        .collect();
    assert_eq!(
        fields,
        vec!["Pads of 1.5 m:\nthe thrust over 3 m".to_string()]
    );
}

#[test]
fn a_group_is_kept_in_its_members_views_saved_and_undone_in_one_step() {
    use super::state::{group_of, groups, Group};
    let mut h = sum_example();
    let evaluated = h.state().editor.model.evaluation.last.clone().unwrap();
    let inputs = Group {
        title: "Inputs".into(),
        colour: [90, 140, 200],
        members: vec![],
    };
    h.state_mut()
        .editor
        .model
        .set_group(&["a".into(), "b".into()], Some(&inputs));
    h.run_steps(2);
    let graph = &h.state().editor.model.document.graph;
    assert_eq!(
        groups(graph),
        vec![Group {
            members: vec!["a".into(), "b".into()],
            ..inputs.clone()
        }]
    );
    assert!(group_of(graph, "sum").is_none());
    let text = h.state().editor.model.document.canonical_text();
    let file: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(
        file["view"]["b"]["group"],
        serde_json::json!({ "colour": "#5a8cc8", "title": "Inputs" })
    );
    // Layout only: nothing was evaluated for it.
    assert!(std::sync::Arc::ptr_eq(
        &evaluated,
        h.state().editor.model.evaluation.last.as_ref().unwrap()
    ));
    // One undo takes both members out again.
    h.state_mut().editor.undo();
    h.run_steps(2);
    assert!(groups(&h.state().editor.model.document.graph).is_empty());
}
