//! The editor window: menu bar, palette, canvas, inspector (3D view, plot), status bar, dialogs.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use egui::{Color32, Key, KeyboardShortcut, Modifiers, RichText, Ui};
use egui_snarl::ui::{get_selected_nodes, SnarlStyle, SnarlWidget};
use heliform_graph::Registry;
use heliform_nodes::design::alternatives::AlternativesTable;
use heliform_nodes::design::optimization::OptimizationTable;
use heliform_nodes::kernels::form::relax::SunAttraction;
use heliform_nodes::kernels::geometry::mesh::Mesh;
use heliform_nodes::kernels::site::supports::Supports;
use heliform_nodes::values::SunPath;

use super::alternatives::{self, AlternativeMesh, PlotState, PlotTable, Rerun};
use super::canvas::{self, Viewer};
use super::export::Export;
use super::state::{self, Editor};
use super::viewport::{Layer, Overlays, Viewport};

/// What to do once unsaved changes are dealt with.
#[derive(Clone, Debug, PartialEq)]
pub enum Pending {
    New,
    Open(PathBuf),
    Quit,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Dialog {
    None,
    Open {
        path: String,
        error: Option<String>,
    },
    SaveAs {
        path: String,
        error: Option<String>,
        then: Option<Pending>,
    },
    /// Unsaved changes would be lost by `Pending`.
    Confirm(Pending),
    /// An autosave differs from the file just opened.
    Recover(String),
    /// Where to export the graph's files.
    Export {
        path: String,
        error: Option<String>,
    },
}

/// Where the 3D view sits: docked under the canvas, beside it, in a window of its own, or inside
/// the inspector.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PreviewDock {
    #[default]
    Bottom,
    Right,
    Window,
    Inspector,
}

impl PreviewDock {
    pub const ALL: [(PreviewDock, &'static str); 4] = [
        (PreviewDock::Bottom, "under the canvas"),
        (PreviewDock::Right, "beside the canvas"),
        (PreviewDock::Window, "in a window"),
        (PreviewDock::Inspector, "in the inspector"),
    ];
}

/// What the inspected node gives the 3D view: its meshes and the supports to mark.
#[derive(Clone, Default)]
pub struct Inspected {
    pub meshes: Vec<(Arc<Mesh>, u128)>,
    pub supports: Option<Arc<Supports>>,
}

pub struct EditorApp {
    pub editor: Editor,
    pub preview_dock: PreviewDock,
    /// The inspected node's part of the 3D view, found while the inspector is drawn.
    pub inspected_meshes: Inspected,
    /// The export running, if any.
    pub export: Option<Export>,
    pub dialog: Dialog,
    pub palette_query: String,
    pub viewport: Viewport,
    /// The parallel-coordinates plot of the inspected Loop's alternatives.
    pub alternatives_plot: PlotState,
    pub alternative_mesh: AlternativeMesh,
    /// Set when the window may close.
    pub quit_confirmed: bool,
    pub frame_times: Vec<f32>,
    title: String,
    stats: FrameStats,
}

#[derive(Default)]
struct FrameStats {
    cpu: Vec<f32>,
    wall: Vec<f32>,
    last: Option<Instant>,
}

pub const SNARL_ID: &str = "heliform_canvas";

impl EditorApp {
    pub fn new(registry: Arc<Registry>) -> EditorApp {
        EditorApp {
            editor: Editor::new(registry),
            preview_dock: PreviewDock::default(),
            inspected_meshes: Inspected::default(),
            export: None,
            dialog: Dialog::None,
            palette_query: String::new(),
            viewport: Viewport::default(),
            alternatives_plot: PlotState::default(),
            alternative_mesh: AlternativeMesh::default(),
            quit_confirmed: false,
            frame_times: vec![],
            title: String::new(),
            stats: FrameStats::default(),
        }
    }

    /// Opens `path`, offering recovery when its autosave differs.
    pub fn open(&mut self, path: PathBuf) -> Result<(), String> {
        self.editor.open(&path)?;
        if let Some(text) = Editor::recoverable(&path) {
            self.dialog = Dialog::Recover(text);
        }
        Ok(())
    }

    /// Runs `action`, first asking when it would lose unsaved changes.
    pub fn request(&mut self, action: Pending) {
        if self.editor.is_dirty() {
            self.dialog = Dialog::Confirm(action);
        } else {
            self.perform(action);
        }
    }

    fn perform(&mut self, action: Pending) {
        match action {
            Pending::New => {
                self.editor.new_graph();
                self.dialog = Dialog::None;
            }
            Pending::Open(p) => {
                self.dialog = Dialog::None;
                if let Err(e) = self.open(p.clone()) {
                    self.dialog = Dialog::Open {
                        path: p.display().to_string(),
                        error: Some(e),
                    };
                }
            }
            Pending::Quit => {
                self.quit_confirmed = true;
                self.dialog = Dialog::None;
            }
        }
    }

    pub fn save(&mut self, then: Option<Pending>) {
        match self.editor.path().cloned() {
            Some(p) => {
                if self.editor.save_as(&p).is_ok() {
                    if let Some(a) = then {
                        self.perform(a);
                    }
                }
            }
            None => {
                self.dialog = Dialog::SaveAs {
                    path: "untitled.json".into(),
                    error: None,
                    then,
                }
            }
        }
    }

    pub fn selected(&self, ctx: &egui::Context) -> Vec<String> {
        get_selected_nodes(egui::Id::new(SNARL_ID), ctx)
            .into_iter()
            .filter_map(|s| self.editor.snarl.get_node(s).map(|n| n.id.clone()))
            .collect()
    }

    /// The nodes the inspector shows: the canvas selection, else the node whose title was
    /// clicked last (if it still exists).
    pub fn inspected(&self, ctx: &egui::Context) -> Vec<String> {
        let selected = self.selected(ctx);
        if !selected.is_empty() {
            return selected;
        }
        let model = &self.editor.model;
        model
            .ui
            .inspected
            .iter()
            .filter(|id| model.document.graph.node(id).is_some())
            .cloned()
            .collect()
    }

    fn shortcuts(&mut self, ctx: &egui::Context) {
        let typing = ctx.memory(|m| m.focused().is_some());
        let cmd = |k| KeyboardShortcut::new(Modifiers::COMMAND, k);
        if ctx.input_mut(|i| i.consume_shortcut(&cmd(Key::S))) {
            self.save(None);
        }
        if ctx.input_mut(|i| i.consume_shortcut(&cmd(Key::O))) {
            self.dialog = Dialog::Open {
                path: String::new(),
                error: None,
            };
        }
        if typing {
            return;
        }
        if ctx.input_mut(|i| {
            i.consume_shortcut(&KeyboardShortcut::new(
                Modifiers::COMMAND | Modifiers::SHIFT,
                Key::Z,
            ))
        }) || ctx.input_mut(|i| i.consume_shortcut(&cmd(Key::Y)))
        {
            self.editor.redo();
        }
        if ctx.input_mut(|i| i.consume_shortcut(&cmd(Key::Z))) {
            self.editor.undo();
        }
        if ctx.input_mut(|i| {
            i.consume_key(Modifiers::NONE, Key::Delete)
                || i.consume_key(Modifiers::NONE, Key::Backspace)
        }) {
            let sel = self.selected(ctx);
            self.editor.remove_nodes(&sel);
        }
        if ctx.input_mut(|i| i.consume_key(Modifiers::NONE, Key::F)) {
            self.editor.model.ui.frame_request = true;
            self.editor.model.ui.frame_whole = true;
        }
        if ctx.input_mut(|i| i.consume_key(Modifiers::ALT, Key::ArrowUp)) {
            self.editor.leave_body();
        }
        let (copy, paste) = ctx.input(|i| {
            let mut copy = false;
            let mut paste = None;
            for e in &i.events {
                match e {
                    egui::Event::Copy => copy = true,
                    egui::Event::Paste(t) => paste = Some(t.clone()),
                    _ => {}
                }
            }
            (copy, paste)
        });
        if copy {
            let sel = self.selected(ctx);
            if let Some(t) = self.editor.copy(&sel) {
                ctx.copy_text(t);
            }
        }
        if let Some(t) = paste {
            // Text that is not a graph file: paste the internal clipboard instead.
            let text = heliform_graph::GraphFile::parse(&t).is_ok().then_some(t);
            if let Err(e) = self.editor.paste(text.as_deref()) {
                self.editor.model.error(e);
            }
        }
    }

    fn menu_bar(&mut self, ui: &mut Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("New").clicked() {
                    self.request(Pending::New);
                    ui.close();
                }
                if ui.button("Open…").clicked() {
                    self.dialog = Dialog::Open {
                        path: String::new(),
                        error: None,
                    };
                    ui.close();
                }
                if ui.button("Save").clicked() {
                    self.save(None);
                    ui.close();
                }
                if ui.button("Save as…").clicked() {
                    let path = self
                        .editor
                        .model
                        .document
                        .path
                        .as_ref()
                        .map(|p| p.display().to_string())
                        .unwrap_or_default();
                    self.dialog = Dialog::SaveAs {
                        path,
                        error: None,
                        then: None,
                    };
                    ui.close();
                }
                let exporting = self.export.is_some();
                if ui
                    .add_enabled(!exporting, egui::Button::new("Export files…"))
                    .on_hover_text("Write the graph's files (meshes, tables, plots) into a folder, as `heliform run --out` does; live evaluations write none there")
                    .clicked()
                {
                    let out = self.editor.graph_dir().join("out");
                    self.dialog = Dialog::Export {
                        path: out.display().to_string(),
                        error: None,
                    };
                    ui.close();
                }
                if ui.button("Quit").clicked() {
                    self.request(Pending::Quit);
                    ui.close();
                }
            });
            ui.menu_button("Edit", |ui| {
                if ui
                    .add_enabled(
                        self.editor.model.document.can_undo(),
                        egui::Button::new("Undo"),
                    )
                    .clicked()
                {
                    self.editor.undo();
                    ui.close();
                }
                if ui
                    .add_enabled(
                        self.editor.model.document.can_redo(),
                        egui::Button::new("Redo"),
                    )
                    .clicked()
                {
                    self.editor.redo();
                    ui.close();
                }
                let sel = self.selected(ui.ctx());
                if ui
                    .add_enabled(!sel.is_empty(), egui::Button::new("Copy"))
                    .clicked()
                {
                    if let Some(t) = self.editor.copy(&sel) {
                        ui.ctx().copy_text(t);
                    }
                    ui.close();
                }
                if ui.button("Paste").clicked() {
                    if let Err(e) = self.editor.paste(None) {
                        self.editor.model.error(e);
                    }
                    ui.close();
                }
                if ui
                    .add_enabled(!sel.is_empty(), egui::Button::new("Delete"))
                    .clicked()
                {
                    self.editor.remove_nodes(&sel);
                    ui.close();
                }
            });
            ui.menu_button("View", |ui| {
                ui.checkbox(&mut self.editor.model.ui.show_times, "Node times");
                ui.menu_button("3D view", |ui| {
                    for (dock, name) in PreviewDock::ALL {
                        ui.radio_value(&mut self.preview_dock, dock, name);
                    }
                    ui.separator();
                    if ui.button("Preview every mesh node").clicked() {
                        self.set_every_preview(true);
                        ui.close();
                    }
                    if ui.button("Preview none").clicked() {
                        self.set_every_preview(false);
                        ui.close();
                    }
                });
                if ui.button("Frame all (F)").clicked() {
                    self.editor.model.ui.frame_request = true;
                    self.editor.model.ui.frame_whole = true;
                    ui.close();
                }
            });
            if ui
                .add_enabled(
                    self.editor.model.document.can_undo(),
                    egui::Button::new("⟲ Undo"),
                )
                .clicked()
            {
                self.editor.undo();
            }
            if ui
                .add_enabled(
                    self.editor.model.document.can_redo(),
                    egui::Button::new("⟳ Redo"),
                )
                .clicked()
            {
                self.editor.redo();
            }
            if ui.button("Frame all").clicked() {
                self.editor.model.ui.frame_request = true;
                self.editor.model.ui.frame_whole = true;
            }
        });
    }

    /// Where the canvas is: the file, then each body opened inside it; a click on a level goes
    /// back to it, writing the bodies on the way back into their nodes.
    fn breadcrumb(&mut self, ui: &mut Ui) {
        let mut back_to = None;
        ui.horizontal(|ui| {
            let file = self
                .editor
                .path()
                .and_then(|p| p.file_name())
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or("untitled".into());
            if ui.link(file).clicked() {
                back_to = Some(0);
            }
            let levels = self.editor.outer.len();
            for (i, enc) in self.editor.outer.iter().enumerate() {
                ui.label("›");
                let text = format!("{} ({})", enc.node, enc.param);
                if i + 1 == levels {
                    ui.strong(text);
                } else if ui.link(text).clicked() {
                    back_to = Some(i + 1);
                }
            }
            ui.separator();
            if ui
                .button("⬑ Back")
                .on_hover_text("Close the body (Alt+Up)")
                .clicked()
            {
                back_to = Some(levels - 1);
            }
        });
        if let Some(level) = back_to {
            while self.editor.outer.len() > level && self.editor.leave_body() {}
        }
    }

    fn palette_panel(&mut self, ui: &mut Ui) {
        ui.heading("Nodes");
        let field = ui
            .add(egui::TextEdit::singleline(&mut self.palette_query).hint_text("search nodes"))
            .on_hover_text("Names first, then descriptions; Enter adds the first match.");
        let enter = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        egui::ScrollArea::vertical().show(ui, |ui| {
            let reg = self.editor.model.registry.clone();
            if let Some(t) = canvas::palette(ui, &reg, &self.palette_query, enter, "side") {
                let n = self.editor.snarl.nodes().count() as f32;
                let pos = self.editor.model.canvas_center()
                    + egui::vec2(n * 12.0 % 120.0, n * 12.0 % 120.0);
                if let Ok(id) = self.editor.add_node(&t, pos) {
                    if let Some(sid) = self.editor.snarl_id(&id) {
                        let _ = sid; // selection is owned by the canvas widget
                    }
                }
            }
        });
    }

    fn status_bar(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            if self.editor.model.evaluation.worker.busy() && ui.button("Stop").clicked() {
                self.editor.model.evaluation.worker.stop();
                self.editor
                    .model
                    .msg("stopped: change a value to evaluate again");
            }
            if let Some(export) = &self.export {
                if ui.button("Stop export").clicked() {
                    export.stop();
                }
                ui.spinner();
                ui.label(format!("exporting to {}…", export.dir.display()));
                ui.separator();
            }
            let model = &self.editor.model;
            if model.evaluation.worker.busy() {
                ui.spinner();
                let p = model
                    .evaluation
                    .worker
                    .progress
                    .lock()
                    .map(|p| p.clone())
                    .unwrap_or_default();
                let mut text = format!("evaluating… {} done", p.finished);
                if !p.running.is_empty() {
                    let names: Vec<String> = p.running.iter().map(|n| format!("`{n}`")).collect();
                    text.push_str(&format!(", running {}", names.join(", ")));
                }
                if let (Some(n), Some(f)) = (&p.node, p.fraction) {
                    text.push_str(&format!("; `{n}` {:.0}% {}", f * 100.0, p.message));
                }
                ui.label(text);
            } else if let Some(e) = &model.evaluation.last {
                let failed = e.count(heliform_graph::Status::Failed)
                    + e.count(heliform_graph::Status::Blocked);
                let cancelled = e.count(heliform_graph::Status::Cancelled);
                let t = format!("evaluated in {:.3} s", model.evaluation.seconds);
                if cancelled > 0 {
                    ui.label(
                        RichText::new(format!("{t}; stopped, {cancelled} node(s) not computed"))
                            .color(Color32::from_rgb(230, 140, 50)),
                    );
                } else if failed > 0 {
                    ui.label(
                        RichText::new(format!("{t}; {failed} node(s) failed or blocked"))
                            .color(Color32::from_rgb(230, 140, 50)),
                    );
                } else {
                    ui.label(t);
                }
            }
            ui.separator();
            if let Some(m) = &model.evaluation.message {
                let c = if m.error {
                    Color32::from_rgb(240, 90, 80)
                } else {
                    ui.visuals().text_color()
                };
                ui.label(RichText::new(&m.text).color(c));
            }
        });
    }

    /// What the 3D view draws: the inspected node's meshes, highlighted, then the meshes of
    /// every node whose preview is on (each mesh value once).
    pub fn layers(&self) -> Vec<Layer> {
        let mut layers: Vec<Layer> = self
            .inspected_meshes
            .meshes
            .iter()
            .map(|(m, h)| Layer::new(m.clone(), *h, true))
            .collect();
        let model = &self.editor.model;
        let Some(eval) = &model.evaluation.last else {
            return layers;
        };
        let graph = &model.document.graph;
        for id in graph.ids() {
            if !state::previews(graph, id) {
                continue;
            }
            let Some(v) = eval.node(id) else { continue };
            for val in v.outputs.iter().flatten() {
                let Some(m) = val.downcast_arc::<Mesh>() else {
                    continue;
                };
                let hash = val.content_hash();
                if !layers.iter().any(|l| l.hash == hash) {
                    layers.push(Layer::new(m, hash, false));
                }
            }
        }
        layers
    }

    /// The overlays of the last evaluation, with the inspected node's supports.
    fn overlays(&self) -> Overlays {
        let mut o = (self.editor.model.evaluation.last.as_deref())
            .map(overlays)
            .unwrap_or_default();
        o.supports = self.inspected_meshes.supports.clone();
        o
    }

    /// Turns the preview of every node that makes a mesh on or off: one undo step.
    fn set_every_preview(&mut self, on: bool) {
        let graph = &self.editor.model.document.graph;
        let ids: Vec<String> = graph
            .ids()
            .filter(|id| {
                graph
                    .node(id)
                    .is_some_and(|n| state::makes_mesh(&n.kind.decl))
                    && state::previews(graph, id) != on
            })
            .map(|id| id.to_string())
            .collect();
        for id in ids {
            self.editor.model.set_preview(&id, on);
        }
    }

    /// Starts writing the whole file's graph's files into `dir`: one evaluation from scratch on
    /// its own thread, its result reported in the status bar.
    pub fn start_export(&mut self, dir: &std::path::Path) -> Result<(), String> {
        if dir.as_os_str().is_empty() {
            return Err("type the folder to export into".into());
        }
        let graph = self.editor.outermost_graph()?;
        let export = Export::start(
            self.editor.model.registry.clone(),
            graph,
            self.editor.path().map(PathBuf::as_path),
            &self.editor.graph_dir(),
            dir,
        )?;
        self.editor
            .model
            .msg(format!("exporting to {}…", export.dir.display()));
        self.export = Some(export);
        Ok(())
    }

    /// Reports a finished export.
    fn poll_export(&mut self, ctx: &egui::Context) {
        let Some(export) = &self.export else { return };
        let Some(done) = export.poll() else {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
            return;
        };
        let dir = export.dir.display().to_string();
        self.export = None;
        let done = match done {
            Ok(done) => done,
            Err(e) => return self.editor.model.error(format!("export to {dir}: {e}")),
        };
        let n = done.files.len();
        let mut text = format!("exported {n} file(s) to {dir} in {:.1} s", done.seconds);
        if done.failed.is_empty() {
            self.editor.model.msg(text);
        } else {
            let names: Vec<&str> = done.failed.iter().map(|(id, _)| id.as_str()).collect();
            text.push_str(&format!(
                "; not written by {}: {}",
                names.join(", "),
                done.failed[0].1
            ));
            self.editor.model.error(text);
        }
    }

    /// The 3D view inside the inspector, when docked there and there is something to draw.
    fn inspector_view(&mut self, ui: &mut Ui) {
        if self.preview_dock != PreviewDock::Inspector {
            return;
        }
        let layers = self.layers();
        if !layers.is_empty() {
            ui.separator();
            let overlays = self.overlays();
            self.viewport.show(ui, &layers, &overlays, None);
        }
    }

    /// The 3D view docked in a panel or a window: it fills what it is given.
    fn preview_panel(&mut self, ui: &mut Ui) {
        let layers = self.layers();
        if layers.is_empty() {
            ui.label(
                RichText::new(
                    "Inspect a node that makes a mesh, or click 👁 on nodes to preview their meshes here.",
                )
                .weak(),
            );
            return;
        }
        let overlays = self.overlays();
        self.viewport
            .show(ui, &layers, &overlays, Some(f32::INFINITY));
    }

    fn inspector(&mut self, ui: &mut Ui, selected: &[String]) {
        let Some(id) = selected.first().cloned() else {
            self.inspected_meshes = Inspected::default();
            ui.label("Select a node to inspect it.");
            self.inspector_view(ui);
            return;
        };
        let model = &self.editor.model;
        let links = model.document.links.clone();
        let Some(n) = model.document.graph.node(&id) else {
            self.inspected_meshes = Inspected::default();
            return;
        };
        let decl = n.kind.decl.clone();
        ui.heading(&id);
        ui.label(RichText::new(decl.type_name).weak());
        ui.label(decl.doc);
        let eval = model.evaluation.last.clone();
        let view = eval.as_ref().and_then(|e| e.node(&id));
        if let Some(v) = &view {
            ui.label(format!("{} in {:.3} s", v.status.name(), v.seconds));
            if let Some(err) = &v.error {
                ui.label(RichText::new(err).color(Color32::from_rgb(240, 90, 80)));
            }
        }
        egui::ScrollArea::vertical().show(ui, |ui| {
            // Outputs: values, a plot for series, the 3D view for meshes.
            let mut meshes: Vec<(Arc<Mesh>, u128)> = vec![];
            let mut supports: Option<Arc<Supports>> = None;
            if let Some(v) = &view {
                for (i, o) in decl.outputs.iter().enumerate() {
                    let Some(val) = v.outputs[i].as_ref() else {
                        continue;
                    };
                    ui.label(format!("{}: {}", o.name, canvas::short_value(val)));
                    if let Some(m) = val.downcast_arc::<Mesh>() {
                        meshes.push((m, val.content_hash()));
                    }
                    if supports.is_none() {
                        supports = val.downcast_arc::<Supports>();
                    }
                    if let (heliform_graph::PortType::Numbers, Some(xs)) = (o.ty, val.as_numbers())
                    {
                        // Convergence histories (Relax's residual, kinetic energy) span decades:
                        // plot their logarithm, per iteration.
                        let (pts, x_label, y_label) = history_points(o.name, xs);
                        let mut plot = egui_plot::Plot::new(("plot", &id, o.name))
                            .height(180.0)
                            .x_axis_label(x_label)
                            .y_axis_label(y_label);
                        if xs.len() == HOURS_PER_YEAR && !o.name.ends_with("_history") {
                            plot = plot
                                .x_grid_spacer(|g| month_marks(g.bounds))
                                .x_axis_formatter(|m, _| month_label(m.value));
                        }
                        plot.show(ui, |p| p.line(egui_plot::Line::new(o.name, pts)));
                    }
                }
            }
            // A node reading a mesh without giving it back (Supports, Daylight...): show its
            // input mesh too, and supports made downstream of a mesh.
            let gives_its_mesh = decl.outputs.iter().any(|o| o.name == "mesh");
            let mut input_mesh = None;
            if let Some(e) = &eval {
                for [from, to] in &links {
                    let (a, b) = (state::node_of(from), state::node_of(to));
                    if input_mesh.is_none() && !gives_its_mesh && b == id {
                        if let Some(val) = e.output(from) {
                            input_mesh =
                                val.downcast_arc::<Mesh>().map(|m| (m, val.content_hash()));
                        }
                    }
                    if supports.is_none() && a == id {
                        supports = e.node(b).and_then(|v| {
                            v.outputs
                                .iter()
                                .flatten()
                                .find_map(|x| x.downcast_arc::<Supports>())
                        });
                    }
                }
            }
            meshes.splice(0..0, input_mesh);
            if let Some(t) = view.as_ref().and_then(|v| {
                let i = decl.outputs.iter().position(|o| o.name == "alternatives")?;
                let table = AlternativesTable::from_json(v.outputs[i].as_ref()?.as_json()?).ok()?;
                PlotTable::new(&table)
            }) {
                if let Some(m) = self.alternatives(ui, &id, &t) {
                    meshes = vec![m];
                }
            } else if let Some((table, t)) = view.as_ref().and_then(|v| {
                let i = decl.outputs.iter().position(|o| o.name == "table")?;
                let json = v.outputs[i].as_ref()?.as_json()?.clone();
                let table: OptimizationTable = serde_json::from_value(json).ok()?;
                let plot = PlotTable::from_optimization(&table)?;
                Some((table, plot))
            }) {
                // An Optimize search: its evaluations on the same plot, the Pareto set marked,
                // and the scatter of two objectives with the front.
                self.evaluations(ui, &id, &table, &t);
            }
            // While the node computes, its live shape (Relax as it relaxes).
            if let Some(live) = self.editor.model.evaluation.worker.preview(&id) {
                meshes = vec![live];
            }
            self.inspected_meshes = Inspected { meshes, supports };
            self.inspector_view(ui);
            ui.separator();
            ui.label("Params");
            canvas::param_widgets(&mut self.editor.model, &id, ui, false);
        });
    }

    /// The alternatives plot of Loop `id` and the chosen run's values; returns that run's mesh
    /// once the body has been rerun for it.
    /// The parallel-coordinates plot of `t` with brushing, and the values of the clicked run;
    /// returns that run.
    fn plot_runs<'t>(
        &mut self,
        ui: &mut Ui,
        id: &str,
        t: &'t PlotTable,
        what: &str,
    ) -> Option<&'t alternatives::Row> {
        ui.separator();
        ui.label(format!(
            "{what}: {} runs. Drag along an axis to brush, click a line to show that run.",
            t.rows.len()
        ));
        alternatives::show(ui, t, &mut self.alternatives_plot, 260.0);
        let row = self
            .alternatives_plot
            .selected
            .and_then(|i| t.rows.get(i))?;
        ui.label(RichText::new(format!(
            "{} {} = {}{}",
            if row.base { "Base case" } else { "Run" },
            t.variable,
            row.variable,
            if row.best { " (best)" } else { "" }
        )));
        egui::Grid::new(("alt_values", id))
            .striped(true)
            .show(ui, |ui| {
                for (k, a) in t.axes.iter().enumerate() {
                    ui.label(a);
                    ui.label(alternatives::short(row.values[k]));
                    ui.end_row();
                }
            });
        Some(row)
    }

    /// An Optimize node's evaluations: the baseline as the base case, the Pareto set as the best.
    fn evaluations(&mut self, ui: &mut Ui, id: &str, table: &OptimizationTable, t: &PlotTable) {
        let _ = self.plot_runs(ui, id, t, "Evaluations (the Pareto set highlighted)");
        let Some(s) = alternatives::Scatter::new(table) else {
            return;
        };
        ui.label(format!(
            "{} against {}: feasible, infeasible, the Pareto front",
            s.y, s.x
        ));
        egui_plot::Plot::new(("scatter", id))
            .height(220.0)
            .x_axis_label(s.x.clone())
            .y_axis_label(s.y.clone())
            .legend(egui_plot::Legend::default())
            .show(ui, |p| {
                p.points(
                    egui_plot::Points::new("feasible", s.feasible.clone())
                        .radius(2.5)
                        .color(Color32::from_gray(170)),
                );
                p.points(
                    egui_plot::Points::new("infeasible", s.infeasible.clone())
                        .radius(2.5)
                        .color(Color32::from_rgb(220, 90, 70)),
                );
                p.line(
                    egui_plot::Line::new("Pareto front", s.front.clone())
                        .color(Color32::from_rgb(255, 170, 40)),
                );
            });
    }

    fn alternatives(&mut self, ui: &mut Ui, id: &str, t: &PlotTable) -> Option<(Arc<Mesh>, u128)> {
        let row = self.plot_runs(ui, id, t, "Alternatives")?;
        let model = &self.editor.model;
        let params = model.document.graph.node(id)?.params().clone();
        let Some(mesh_port) = params.get("mesh_port").and_then(|m| m.as_str()) else {
            ui.label(RichText::new("Set the Loop's `mesh_port` to see each run's mesh.").weak());
            return None;
        };
        let job = Rerun {
            body: params.get("body").cloned().unwrap_or_default(),
            variable: params
                .get("variable")
                .and_then(|v| v.as_str())
                .unwrap_or_default()
                .to_string(),
            mesh_port: mesh_port.to_string(),
            value: row.variable.clone(),
            graph_dir: model.document.graph_dir(),
        };
        let registry = model.registry.clone();
        self.alternative_mesh
            .request(job.clone(), registry, ui.ctx());
        if self.alternative_mesh.busy() {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label("rerunning the body for this run…");
            });
            return None;
        }
        match self.alternative_mesh.mesh_for(&job)? {
            Ok(m) => Some(m.clone()),
            Err(e) => {
                ui.label(RichText::new(e).color(Color32::from_rgb(240, 90, 80)));
                None
            }
        }
    }

    fn dialogs(&mut self, ctx: &egui::Context) {
        let mut dialog = std::mem::replace(&mut self.dialog, Dialog::None);
        let mut keep = true;
        match &mut dialog {
            Dialog::None => keep = false,
            Dialog::Open { path, error } => {
                egui::Window::new("Open")
                    .collapsible(false)
                    .show(ctx, |ui| {
                        let r = path_field(ui, "Graph file path:", path, error, Browse::Open);
                        ui.horizontal(|ui| {
                            let enter = r.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter));
                            if ui.button("Open").clicked() || enter {
                                let p = PathBuf::from(path.trim());
                                if self.editor.is_dirty() {
                                    self.dialog = Dialog::Confirm(Pending::Open(p));
                                    keep = false;
                                } else {
                                    match self.open(p) {
                                        Ok(()) => keep = false,
                                        Err(e) => *error = Some(e),
                                    }
                                }
                            }
                            if ui.button("Cancel").clicked() {
                                keep = false;
                            }
                        });
                    });
                if keep && matches!(self.dialog, Dialog::Recover(_)) {
                    keep = false;
                }
                if keep
                    && self
                        .editor
                        .model
                        .document
                        .path
                        .as_ref()
                        .is_some_and(|p| p.display().to_string() == path.trim())
                    && error.is_none()
                {
                    keep = false;
                }
            }
            Dialog::SaveAs { path, error, then } => {
                egui::Window::new("Save as")
                    .collapsible(false)
                    .show(ctx, |ui| {
                        path_field(ui, "Save to path:", path, error, Browse::Save);
                        ui.horizontal(|ui| {
                            if ui.button("Save").clicked() {
                                match self.editor.save_as(&PathBuf::from(path.trim())) {
                                    Ok(()) => {
                                        keep = false;
                                        if let Some(a) = then.take() {
                                            self.perform(a);
                                        }
                                    }
                                    Err(e) => *error = Some(e),
                                }
                            }
                            if ui.button("Cancel").clicked() {
                                keep = false;
                            }
                        });
                    });
            }
            Dialog::Export { path, error } => {
                egui::Window::new("Export files")
                    .collapsible(false)
                    .show(ctx, |ui| {
                        let label = "Write the graph's files into the folder:";
                        path_field(ui, label, path, error, Browse::Folder);
                        ui.horizontal(|ui| {
                            if ui.button("Export").clicked() {
                                match self.start_export(&PathBuf::from(path.trim())) {
                                    Ok(()) => keep = false,
                                    Err(e) => *error = Some(e),
                                }
                            }
                            if ui.button("Cancel").clicked() {
                                keep = false;
                            }
                        });
                    });
            }
            Dialog::Confirm(action) => {
                egui::Window::new("Unsaved changes")
                    .collapsible(false)
                    .show(ctx, |ui| {
                        ui.label("The graph has unsaved changes.");
                        ui.horizontal(|ui| {
                            if ui.button("Save").clicked() {
                                keep = false;
                                let a = action.clone();
                                self.save(Some(a));
                            }
                            if ui.button("Discard").clicked() {
                                keep = false;
                                let a = action.clone();
                                self.perform(a);
                            }
                            if ui.button("Cancel").clicked() {
                                keep = false;
                            }
                        });
                    });
            }
            Dialog::Recover(text) => {
                egui::Window::new("Recover autosave?")
                    .collapsible(false)
                    .show(ctx, |ui| {
                        ui.label("An autosave of this file holds changes that were never saved.");
                        ui.horizontal(|ui| {
                            if ui.button("Recover").clicked() {
                                let t = text.clone();
                                if let Err(e) = self.editor.recover(&t) {
                                    self.editor
                                        .model
                                        .error(format!("cannot recover the autosave: {e}"));
                                }
                                keep = false;
                            }
                            if ui.button("Discard autosave").clicked() {
                                if let Some(p) = &self.editor.model.document.path {
                                    let _ = std::fs::remove_file(Editor::autosave_path(p));
                                }
                                keep = false;
                            }
                        });
                    });
            }
        }
        if keep && self.dialog == Dialog::None {
            self.dialog = dialog;
        }
    }

    /// One frame of the whole editor inside `ui`.
    pub fn show(&mut self, ui: &mut Ui) {
        let start = Instant::now();
        let ctx = ui.ctx().clone();
        self.editor.model.evaluation.worker.set_context(&ctx);
        self.editor.model.poll();
        self.poll_export(&ctx);
        if self.editor.model.evaluation.worker.busy() {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
        self.shortcuts(&ctx);
        let selected = self.inspected(&ctx);

        egui::Panel::top("menu").show(ui, |ui| self.menu_bar(ui));
        if !self.editor.outer.is_empty() {
            egui::Panel::top("breadcrumb").show(ui, |ui| self.breadcrumb(ui));
        }
        egui::Panel::bottom("status").show(ui, |ui| self.status_bar(ui));
        egui::Panel::left("palette")
            .default_size(170.0)
            .resizable(true)
            .show(ui, |ui| self.palette_panel(ui));
        egui::Panel::right("inspector")
            .default_size(360.0)
            .resizable(true)
            .show(ui, |ui| self.inspector(ui, &selected));
        let docked = match self.preview_dock {
            PreviewDock::Bottom => Some(
                egui::Panel::bottom("preview")
                    .default_size(300.0)
                    .min_size(200.0),
            ),
            PreviewDock::Right => Some(
                egui::Panel::right("preview")
                    .default_size(440.0)
                    .min_size(240.0),
            ),
            _ => None,
        };
        if let Some(panel) = docked {
            panel.resizable(true).show(ui, |ui| self.preview_panel(ui));
        }
        match self.preview_dock {
            PreviewDock::Window => {
                egui::Window::new("3D view")
                    .default_size([560.0, 440.0])
                    .resizable(true)
                    .show(&ctx, |ui| self.preview_panel(ui));
            }
            PreviewDock::Bottom | PreviewDock::Right | PreviewDock::Inspector => {}
        }
        egui::CentralPanel::no_frame().show(ui, |ui| {
            self.editor.model.ui.canvas_rect = ui.available_rect_before_wrap();
            let mut style = SnarlStyle::new();
            style.collapsible = Some(true);
            // On the frame edge: inside, a pin covers the end of a long output label.
            style.pin_placement = Some(egui_snarl::ui::PinPlacement::Edge);
            let mut viewer = Viewer {
                model: &mut self.editor.model,
            };
            SnarlWidget::new()
                .id(egui::Id::new(SNARL_ID))
                .style(style)
                .show(&mut self.editor.snarl, &mut viewer, ui);
        });
        self.dialogs(&ctx);
        self.editor.relayout_when_drawn();
        if let Some((id, param)) = self.editor.model.ui.open_body.take() {
            if let Err(e) = self.editor.enter_body(&id, &param) {
                self.editor.model.error(e);
            }
        }

        // Layout and history settle once no button is held (a drag is one undo step).
        if !ctx.input(|i| i.pointer.any_down()) {
            self.editor.sync_positions();
            self.editor.settle();
        }
        self.editor.autosave(false);

        let title = format!(
            "Heliform — {}{}",
            self.editor
                .path()
                .map(|p| p.display().to_string())
                .unwrap_or("untitled".into()),
            if self.editor.is_dirty() { " *" } else { "" }
        );
        if title != self.title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.title = title;
        }
        if ctx.input(|i| i.viewport().close_requested()) && !self.quit_confirmed {
            if self.editor.is_dirty() {
                ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
                self.dialog = Dialog::Confirm(Pending::Quit);
            }
        }
        if self.quit_confirmed {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
        self.frame_times.push(start.elapsed().as_secs_f32());
        if self.frame_times.len() > 1000 {
            self.frame_times.drain(..500);
        }
    }
}

/// Every sun path and sun behaviour's attractor points in the evaluation (the supports are
/// chosen per mesh by the caller).
pub fn overlays(e: &heliform_graph::Evaluation) -> Overlays {
    let mut o = Overlays::default();
    for v in e
        .nodes()
        .flat_map(|n| n.outputs.iter().flatten().cloned().collect::<Vec<_>>())
    {
        if let Some(s) = v.downcast_arc::<SunPath>() {
            o.sun.push(s);
        }
        if let Some(b) = v.downcast::<SunAttraction>() {
            o.attractors
                .extend(b.attractors.iter().map(|a| (*a, b.response)));
        }
    }
    o
}

/// What a native file dialog picks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Browse {
    Open,
    Save,
    Folder,
}

/// Whether the desktop's own file dialogs can be reached: they come through the XDG desktop
/// portal, over the session's D-Bus (none under Xvfb or on a server, where the typed path is
/// the way).
fn native_dialogs() -> bool {
    std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_some_and(|a| !a.is_empty())
}

/// A dialog's typed path under `label`, its Browse… button and its error, if any; returns the
/// text field's response.
fn path_field(
    ui: &mut Ui,
    label: &str,
    path: &mut String,
    error: &Option<String>,
    kind: Browse,
) -> egui::Response {
    ui.label(label);
    let r = ui.text_edit_singleline(path);
    browse_button(ui, path, kind);
    if let Some(e) = error {
        ui.label(RichText::new(e.as_str()).color(Color32::from_rgb(240, 90, 80)));
    }
    r
}

/// A "Browse…" button beside a typed path, when native dialogs can be reached: the desktop's
/// dialog (rfd) starts where the typed path points and, unless cancelled, replaces it. The
/// typed path stays the way that always works.
fn browse_button(ui: &mut Ui, path: &mut String, kind: Browse) {
    if !native_dialogs() || !ui.button("Browse…").clicked() {
        return;
    }
    let typed = PathBuf::from(path.trim());
    let start = match kind {
        Browse::Folder => Some(typed.clone()),
        _ => typed.parent().map(PathBuf::from),
    }
    .filter(|d| d.is_dir());
    let mut dialog = rfd::FileDialog::new();
    if let Some(d) = start {
        dialog = dialog.set_directory(d);
    }
    let graphs = |d: rfd::FileDialog| d.add_filter("Heliform graph", &["json"]);
    let picked = match kind {
        Browse::Open => graphs(dialog).pick_file(),
        Browse::Save => {
            let name = typed.file_name().map(|n| n.to_string_lossy().into_owned());
            graphs(dialog)
                .set_file_name(name.unwrap_or_else(|| "untitled.json".into()))
                .save_file()
        }
        Browse::Folder => dialog.pick_folder(),
    };
    if let Some(p) = picked {
        *path = p.display().to_string();
    }
}

/// Points of a number series for the inspector's plot, with axis labels: `*_history` outputs as
/// log10 per iteration (non-positive entries dropped), anything else as is per index.
pub fn history_points(name: &str, xs: &[f64]) -> (Vec<[f64; 2]>, &'static str, String) {
    if name.ends_with("_history") {
        let pts = xs
            .iter()
            .enumerate()
            .filter(|(_, y)| **y > 0.0)
            .map(|(i, y)| [(i + 1) as f64, y.log10()])
            .collect();
        (pts, "iteration", format!("log10 {name}"))
    } else if xs.len() == HOURS_PER_YEAR {
        // A year of hourly values (the weather's clock): plotted against the day of the year,
        // the axis marked at the first of each month.
        let pts = xs
            .iter()
            .enumerate()
            .map(|(i, y)| [i as f64 / 24.0, *y])
            .collect();
        (pts, "day of the year (hourly values)", name.to_string())
    } else {
        let pts = xs.iter().enumerate().map(|(i, y)| [i as f64, *y]).collect();
        (pts, "index", name.to_string())
    }
}

/// Hours in the 365-day year every hourly series has (the Weather node drops 29 February).
pub const HOURS_PER_YEAR: usize = 8760;

/// The day of the year (0 on 1 January) each month of a 365-day year starts on.
const MONTH_STARTS: [(f64, &str); 12] = [
    (0.0, "Jan"),
    (31.0, "Feb"),
    (59.0, "Mar"),
    (90.0, "Apr"),
    (120.0, "May"),
    (151.0, "Jun"),
    (181.0, "Jul"),
    (212.0, "Aug"),
    (243.0, "Sep"),
    (273.0, "Oct"),
    (304.0, "Nov"),
    (334.0, "Dec"),
];

/// The grid marks of a year's axis: the first of each month within `bounds` (days).
pub fn month_marks(bounds: (f64, f64)) -> Vec<egui_plot::GridMark> {
    MONTH_STARTS
        .iter()
        .filter(|(d, _)| *d >= bounds.0 - 1e-9 && *d <= bounds.1 + 1e-9)
        .map(|&(value, _)| egui_plot::GridMark {
            value,
            step_size: 30.0,
        })
        .collect()
}

/// The month a year's axis mark starts, empty between them.
pub fn month_label(day: f64) -> String {
    MONTH_STARTS
        .iter()
        .find(|(d, _)| (d - day).abs() < 1e-6)
        .map_or(String::new(), |(_, m)| m.to_string())
}

impl eframe::App for EditorApp {
    fn ui(&mut self, ui: &mut Ui, frame: &mut eframe::Frame) {
        self.show(ui);
        // HELIFORM_FRAME_STATS=1: repaint continuously and print frame times every 120 frames.
        if std::env::var_os("HELIFORM_FRAME_STATS").is_some() {
            ui.ctx().request_repaint();
            let now = Instant::now();
            if let Some(cpu) = frame.info().cpu_usage {
                self.stats.cpu.push(cpu);
            }
            if let Some(last) = self.stats.last.replace(now) {
                self.stats.wall.push((now - last).as_secs_f32());
            }
            if self.stats.wall.len() >= 120 {
                let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len().max(1) as f32 * 1e3;
                let max = |v: &[f32]| v.iter().cloned().fold(0.0, f32::max) * 1e3;
                let n = self.frame_times.len().min(120);
                let ui_t = &self.frame_times[self.frame_times.len() - n..];
                eprintln!(
                    "frames: {} nodes; ui {:.2} ms mean {:.2} max; cpu (ui+tessellate+paint) {:.2} ms mean {:.2} max; wall {:.2} ms mean {:.2} max",
                    self.editor.model.document.graph.len(), mean(ui_t), max(ui_t), mean(&self.stats.cpu), max(&self.stats.cpu),
                    mean(&self.stats.wall), max(&self.stats.wall)
                );
                self.stats = FrameStats::default();
            }
        }
    }

    fn on_exit(&mut self, _gl: Option<&eframe::glow::Context>) {
        self.editor.autosave(true);
    }
}
