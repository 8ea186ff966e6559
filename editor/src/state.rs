//! The editor's model: the engine [`Graph`] (the source of truth), the canvas ([`Snarl`]) kept in
//! step with it, the undo history, files and autosave.
//!
//! Every edit goes to the `Graph` first; only when the engine accepts it is the canvas changed, so
//! a refused link or an invalid param never reaches the canvas. Undo/redo and loading rebuild the
//! canvas from the graph. History entries are canonical graph-file texts, pushed when an edit
//! settles (no pointer button held), so a slider drag is one undo step.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use egui::emath::TSTransform;
use egui::{Pos2, Rect};
use egui_snarl::{InPinId, NodeId as SnarlId, OutPinId, Snarl};
use heliform_graph::{
    Evaluation, FilePolicy, Graph, GraphFile, NodeEntry, PortRef, Registry, Status,
};
use serde_json::{json, Value as Json};

use super::document::Document;
use super::worker::Worker;

/// The payload of a canvas node: the id of its graph node.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CanvasNode {
    pub id: String,
}

/// A message for the status bar.
#[derive(Clone, Debug)]
pub struct Message {
    pub text: String,
    pub error: bool,
    pub at: Instant,
}

/// The background evaluation and what the status bar reports of it.
pub struct EvaluationState {
    pub worker: Worker,
    /// The last finished evaluation.
    pub last: Option<Arc<Evaluation>>,
    /// Wall time of the last finished evaluation, seconds.
    pub seconds: f64,
    pub message: Option<Message>,
}

/// What the window shows of the document, kept between frames.
pub struct UiState {
    /// Text drafts of text/JSON/list params being typed, by (node, param).
    pub drafts: BTreeMap<(String, String), String>,
    /// Per-(node, param) error of the last commit.
    pub param_errors: BTreeMap<(String, String), String>,
    /// Frame the whole graph on the next canvas frame.
    pub frame_request: bool,
    /// The canvas's graph-to-screen transform, as egui-snarl last drew it.
    pub to_global: TSTransform,
    pub canvas_rect: Rect,
    pub node_rects: BTreeMap<String, Rect>,
    /// Whether node headers show compute times (View menu; off for reproducible snapshots).
    pub show_times: bool,
    /// The node whose title was last clicked: the inspector shows it when nothing is selected.
    pub inspected: Option<String>,
}

/// Everything except the canvas, so the canvas viewer can borrow it while the canvas is shown.
pub struct Model {
    pub registry: Arc<Registry>,
    pub document: Document,
    pub evaluation: EvaluationState,
    pub ui: UiState,
}

pub struct Editor {
    pub model: Model,
    pub snarl: Snarl<CanvasNode>,
}

/// `SunPath` -> `sun_path`.
pub fn snake(type_name: &str) -> String {
    let mut out = String::new();
    for (i, c) in type_name.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else if c.is_ascii_alphanumeric() {
            out.push(c);
        } else {
            out.push('_');
        }
    }
    if !out.starts_with(|c: char| c.is_ascii_lowercase()) {
        out.insert(0, 'n');
    }
    out
}

/// The `{"x","y"}` position stored in a node's view entry.
pub fn view_pos(view: Option<&Json>) -> Option<Pos2> {
    let v = view?;
    Some(Pos2::new(
        v.get("x")?.as_f64()? as f32,
        v.get("y")?.as_f64()? as f32,
    ))
}

impl Model {
    pub fn msg(&mut self, text: impl Into<String>) {
        self.evaluation.message = Some(Message {
            text: text.into(),
            error: false,
            at: Instant::now(),
        });
    }

    pub fn error(&mut self, text: impl Into<String>) {
        self.evaluation.message = Some(Message {
            text: text.into(),
            error: true,
            at: Instant::now(),
        });
    }

    /// After an edit of nodes, params or links: re-evaluate and mark for history.
    pub fn changed(&mut self) {
        self.document.changed();
        let dir = self.document.graph_dir();
        self.evaluation
            .worker
            .submit(self.document.graph.clone(), dir);
    }

    /// After a layout-only edit: history, no evaluation.
    pub fn view_changed(&mut self) {
        self.document.unsettled = true;
    }

    /// Polls the worker; true when a new result arrived.
    pub fn poll(&mut self) -> bool {
        match self.evaluation.worker.poll() {
            Some(done) => {
                // HELIFORM_EDITOR_LOG=1: one line per finished evaluation on stderr, so a
                // script (editor/smoke.sh) can check what the window shows.
                if std::env::var_os("HELIFORM_EDITOR_LOG").is_some() {
                    let e = &done.evaluation;
                    let count = |s| e.count(s);
                    eprintln!(
                        "evaluation: {} computed, {} cached, {} failed, {} blocked, {} cancelled in {:.3} s",
                        count(Status::Computed),
                        count(Status::Cached),
                        count(Status::Failed),
                        count(Status::Blocked),
                        count(Status::Cancelled),
                        done.seconds
                    );
                }
                self.evaluation.last = Some(done.evaluation);
                self.evaluation.seconds = done.seconds;
                true
            }
            None => false,
        }
    }

    /// The graph-space point at the centre of the canvas.
    pub fn canvas_center(&self) -> Pos2 {
        self.ui.to_global.inverse() * self.ui.canvas_rect.center()
    }

    /// The graph's `node.port` of a canvas output pin.
    pub fn out_port(&self, snarl: &Snarl<CanvasNode>, pin: OutPinId) -> Option<String> {
        let id = &snarl.get_node(pin.node)?.id;
        let decl = &self.document.graph.node(id)?.kind.decl;
        Some(PortRef::new(id.as_str(), decl.outputs.get(pin.output)?.name).to_string())
    }

    pub fn in_port(&self, snarl: &Snarl<CanvasNode>, pin: InPinId) -> Option<String> {
        let id = &snarl.get_node(pin.node)?.id;
        let decl = &self.document.graph.node(id)?.kind.decl;
        Some(PortRef::new(id.as_str(), decl.inputs.get(pin.input)?.name).to_string())
    }

    /// Sets (or with `None` removes) the designer's slider domain of `param` on node `id`, kept
    /// in the node's `view` entry: a layout edit, with history and no evaluation.
    pub fn set_slider_domain(&mut self, id: &str, param: &str, domain: Option<[f64; 2]>) {
        let graph = &mut self.document.graph;
        let mut v = match graph.view().get(id).cloned() {
            Some(Json::Object(m)) => m,
            _ => Default::default(),
        };
        let mut sliders = match v.remove("sliders") {
            Some(Json::Object(m)) => m,
            _ => Default::default(),
        };
        match domain {
            Some([lo, hi]) => {
                sliders.insert(param.into(), json!([lo, hi]));
            }
            None => {
                sliders.remove(param);
            }
        }
        if !sliders.is_empty() {
            v.insert("sliders".into(), Json::Object(sliders));
        }
        graph.set_view(id, Json::Object(v));
        self.view_changed();
    }

    /// Sets a param through the engine's validation. `Err` is the engine's message.
    pub fn set_param(&mut self, id: &str, param: &str, value: Option<Json>) -> Result<(), String> {
        let key = (id.to_string(), param.to_string());
        match self.document.graph.set_param(id, param, value) {
            Ok(()) => {
                self.ui.param_errors.remove(&key);
                self.changed();
                Ok(())
            }
            Err(e) => {
                let text = e.to_string();
                self.ui.param_errors.insert(key, text.clone());
                self.error(text.clone());
                Err(text)
            }
        }
    }
}

/// The node id of a `node.port` link end ("" when it is not one).
pub fn node_of(port: &str) -> &str {
    PortRef::split(port).map_or("", |(node, _)| node)
}

/// Canvas positions for nodes without a stored one: columns by depth in the graph.
fn auto_layout(graph: &Graph, links: &[[String; 2]]) -> BTreeMap<String, Pos2> {
    let mut depth: BTreeMap<String, usize> = BTreeMap::new();
    let mut preds: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for [from, to] in links {
        preds.entry(node_of(to)).or_default().push(node_of(from));
    }
    for &ix in graph.topological_order() {
        let id = graph.node_at(ix).id.to_string();
        let d = preds
            .get(id.as_str())
            .map(|ps| {
                ps.iter()
                    .filter_map(|p| depth.get(*p))
                    .map(|d| d + 1)
                    .max()
                    .unwrap_or(0)
            })
            .unwrap_or(0);
        depth.insert(id, d);
    }
    // Column y cursors; a node's height is estimated from its param and port counts.
    let mut rows: BTreeMap<usize, f32> = BTreeMap::new();
    let mut out = BTreeMap::new();
    for id in graph.ids() {
        let d = depth.get(&**id).copied().unwrap_or(0);
        let decl = &graph.node(id).expect("id from the graph").kind.decl;
        let h =
            60.0 + 26.0 * (decl.params.len() + decl.inputs.len().max(decl.outputs.len())) as f32;
        let y = rows.entry(d).or_insert(0.0);
        out.insert(id.to_string(), Pos2::new(d as f32 * 520.0, *y));
        *y += h + 30.0;
    }
    out
}

fn parse_port<'a>(graph: &Graph, port: &'a str, input: bool) -> Option<(&'a str, usize)> {
    let (node, name) = PortRef::split(port).ok()?;
    let decl = &graph.node(node)?.kind.decl;
    let i = if input {
        decl.input_index(name)?
    } else {
        decl.output_index(name)?
    };
    Some((node, i))
}

/// A graph from a file, allowing required inputs without a link: the state of a graph being
/// edited (the engine's `Graph::from_file` refuses it; evaluation reports those nodes instead).
pub fn graph_lenient(
    file: &GraphFile,
    registry: &Registry,
) -> Result<Graph, heliform_graph::GraphError> {
    let mut g = Graph::new();
    for (id, entry) in &file.nodes {
        g.add_node(id, &entry.type_name, entry.params.clone(), registry)?;
    }
    for [from, to] in &file.links {
        g.connect(from, to)?;
    }
    for (id, v) in &file.view {
        g.set_view(id, v.clone());
    }
    Ok(g)
}

/// A canvas showing `graph`.
/// The per-user folder of autosaves: `HELIFORM_AUTOSAVE_DIR` if set, else `autosave` in
/// [`state_dir`].
pub fn autosave_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("HELIFORM_AUTOSAVE_DIR").filter(|d| !d.is_empty()) {
        return PathBuf::from(dir);
    }
    state_dir().join("autosave")
}

/// The editor's per-user folder: the platform's state folder (`$XDG_STATE_HOME` or
/// `~/.local/state` on Linux, `%LOCALAPPDATA%` on Windows, `~/Library/Application Support` on
/// macOS) under `heliform`, else the temporary folder's.
pub fn state_dir() -> PathBuf {
    let var = |name: &str| {
        std::env::var_os(name)
            .filter(|d| !d.is_empty())
            .map(PathBuf::from)
    };
    let base = if cfg!(windows) {
        var("LOCALAPPDATA")
    } else if cfg!(target_os = "macos") {
        var("HOME").map(|h| h.join("Library/Application Support"))
    } else {
        var("XDG_STATE_HOME").or_else(|| var("HOME").map(|h| h.join(".local/state")))
    };
    base.unwrap_or_else(std::env::temp_dir).join("heliform")
}

/// A name for `path` in a per-user folder: its last component and a hash of its absolute path,
/// so the user recognises it and two `main.json` in different folders do not share one.
fn per_user_name(path: &Path, fallback: &str) -> String {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let hash = xxhash_rust::xxh3::xxh3_64(absolute.as_os_str().as_encoded_bytes());
    let stem = path
        .file_stem()
        .map_or_else(|| fallback.into(), |s| s.to_string_lossy());
    format!("{stem}-{hash:016x}")
}

/// Where the editor's evaluations of a graph in `graph_dir` read and write: inputs from the
/// graph's folder, the files nodes write (exports, tables, plots) to a per-user folder
/// (`HELIFORM_EXPORT_DIR`, else `exports` in [`state_dir`]), never beside the graph: a live
/// evaluation on every edit must not rewrite files in the user's folder or repository.
/// `heliform run GRAPH --out DIR` writes them where the user says.
pub fn editor_files(graph_dir: &Path) -> FilePolicy {
    let root = std::env::var_os("HELIFORM_EXPORT_DIR")
        .filter(|d| !d.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| state_dir().join("exports"));
    let mut files = FilePolicy::new(graph_dir);
    files.out_dir = root.join(per_user_name(graph_dir, "graph"));
    files
}

pub fn snarl_from_graph(graph: &Graph, links: &[[String; 2]]) -> Snarl<CanvasNode> {
    let auto = auto_layout(graph, links);
    let mut snarl = Snarl::new();
    let mut ids = BTreeMap::new();
    for id in graph.ids() {
        let pos = view_pos(graph.view().get(&**id)).unwrap_or(auto[&**id]);
        let sid = snarl.insert_node(pos, CanvasNode { id: id.to_string() });
        ids.insert(id.to_string(), sid);
    }
    for [from, to] in links {
        if let (Some((a, o)), Some((b, i))) =
            (parse_port(graph, from, false), parse_port(graph, to, true))
        {
            snarl.connect(
                OutPinId {
                    node: ids[a],
                    output: o,
                },
                InPinId {
                    node: ids[b],
                    input: i,
                },
            );
        }
    }
    snarl
}

impl Editor {
    pub fn new(registry: Arc<Registry>) -> Editor {
        let graph = Graph::new();
        let text = graph.to_file().to_canonical_string();
        let worker = Worker::new(registry.clone());
        let mut ed = Editor {
            model: Model {
                registry,
                document: Document::new(graph, text),
                evaluation: EvaluationState {
                    worker,
                    last: None,
                    seconds: 0.0,
                    message: None,
                },
                ui: UiState {
                    drafts: BTreeMap::new(),
                    param_errors: BTreeMap::new(),
                    frame_request: false,
                    to_global: TSTransform::IDENTITY,
                    canvas_rect: Rect::from_min_size(Pos2::ZERO, egui::vec2(800.0, 600.0)),
                    node_rects: BTreeMap::new(),
                    show_times: true,
                    inspected: None,
                },
            },
            snarl: Snarl::new(),
        };
        ed.model.changed();
        ed.model.document.unsettled = false;
        ed
    }

    /// Replaces the graph (after loading or undo) and rebuilds the canvas.
    fn replace_graph(&mut self, graph: Graph) {
        self.model.document.graph = graph;
        self.model.document.links = self.model.document.graph.to_file().links;
        self.snarl = snarl_from_graph(&self.model.document.graph, &self.model.document.links);
        self.model.ui.drafts.clear();
        self.model.ui.param_errors.clear();
        self.model.ui.node_rects.clear();
        let dir = self.model.document.graph_dir();
        self.model
            .evaluation
            .worker
            .submit(self.model.document.graph.clone(), dir);
    }

    /// Starts from a graph-file text, as if just opened from `path` (None: untitled).
    pub fn load_text(&mut self, text: &str, path: Option<PathBuf>) -> Result<(), String> {
        let file = GraphFile::parse(text).map_err(|e| e.to_string())?;
        let graph = graph_lenient(&file, &self.model.registry).map_err(|e| e.to_string())?;
        self.model.document.path = path;
        self.replace_graph(graph);
        // The automatic layout of nodes without a `view` is the file's own: not an edit.
        self.sync_positions();
        self.model.document.start_history();
        self.model.document.autosaved_text = self.model.document.saved_text.clone();
        self.model.ui.frame_request = true;
        Ok(())
    }

    /// Opens a graph file. On failure the current graph is kept and `Err` is the engine's message.
    pub fn open(&mut self, path: &Path) -> Result<(), String> {
        let mut note = None;
        let graph = match Graph::load(path, &self.model.registry) {
            Ok(g) => g,
            // A graph saved mid-edit: open it, and say what still needs a link.
            Err(
                e @ heliform_graph::FileError {
                    error: heliform_graph::GraphError::MissingInput { .. },
                    ..
                },
            ) => {
                let lenient = std::fs::read_to_string(path)
                    .ok()
                    .and_then(|t| GraphFile::parse(&t).ok())
                    .and_then(|f| graph_lenient(&f, &self.model.registry).ok());
                match lenient {
                    Some(g) => {
                        note = Some(e.to_string());
                        g
                    }
                    None => {
                        let text = e.to_string();
                        self.model.error(text.clone());
                        return Err(text);
                    }
                }
            }
            Err(e) => {
                let text = e.to_string();
                self.model.error(text.clone());
                return Err(text);
            }
        };
        self.model.document.path = Some(path.to_path_buf());
        self.replace_graph(graph);
        self.sync_positions();
        self.model.document.start_history();
        self.model.document.autosaved_text = self.model.document.saved_text.clone();
        self.model.ui.frame_request = true;
        match note {
            Some(n) => self
                .model
                .error(format!("opened with unlinked inputs: {n}")),
            None => self.model.msg(format!("opened {}", path.display())),
        }
        Ok(())
    }

    pub fn new_graph(&mut self) {
        self.model.document.path = None;
        self.replace_graph(Graph::new());
        self.model.document.start_history();
    }

    /// The autosave file of a graph file.
    /// Where the autosave of `path` goes: the per-user folder [`autosave_dir`], never beside the
    /// file (a shared or read-only folder, or a repository, gets no stray files). The name keeps
    /// the file's for the user to recognise it, and adds a hash of its absolute path so two
    /// `main.json` files in different folders do not share one.
    pub fn autosave_path(path: &Path) -> PathBuf {
        autosave_dir().join(format!("{}.json", per_user_name(path, "graph")))
    }

    /// An autosave of `path` that differs from the file and parses: worth offering.
    pub fn recoverable(path: &Path) -> Option<String> {
        let auto = std::fs::read_to_string(Self::autosave_path(path)).ok()?;
        let current = std::fs::read_to_string(path).unwrap_or_default();
        (auto != current && GraphFile::parse(&auto).is_ok()).then_some(auto)
    }

    /// Loads the autosave of the open file; the result is unsaved.
    pub fn recover(&mut self, text: &str) -> Result<(), String> {
        let path = self.model.document.path.clone();
        let saved = self.model.document.saved_text.clone();
        self.load_text(text, path)?;
        self.model.document.saved_text = saved;
        self.model.msg("recovered the autosave; save to keep it");
        Ok(())
    }

    /// Atomic save through the engine; the layout goes under `view`.
    pub fn save_as(&mut self, path: &Path) -> Result<(), String> {
        self.sync_positions();
        self.settle();
        match self.model.document.graph.save(path) {
            Ok(()) => {
                self.model.document.path = Some(path.to_path_buf());
                self.model.document.saved_text =
                    self.model.document.history[self.model.document.hist_pos].clone();
                let _ = std::fs::remove_file(Self::autosave_path(path));
                self.model.msg(format!("saved {}", path.display()));
                Ok(())
            }
            Err(e) => {
                let text = format!("cannot save `{}`: {e}", path.display());
                self.model.error(text.clone());
                Err(text)
            }
        }
    }

    /// Writes the autosave ([`Editor::autosave_path`]) when the graph changed since the last save
    /// or autosave.
    pub fn autosave(&mut self, force: bool) {
        let Some(path) = self.model.document.path.clone() else {
            return;
        };
        if !force
            && self.model.document.last_autosave.elapsed() < self.model.document.autosave_interval
        {
            return;
        }
        self.model.document.last_autosave = Instant::now();
        let text = self.model.document.canonical_text();
        if text == self.model.document.autosaved_text || text == self.model.document.saved_text {
            return;
        }
        let auto = Self::autosave_path(&path);
        let folder = auto.parent().map(std::fs::create_dir_all);
        if folder.is_some_and(|r| r.is_ok())
            && heliform_graph::write_atomic(&auto, text.as_bytes()).is_ok()
        {
            self.model.document.autosaved_text = text;
        }
    }

    /// Copies canvas positions into the graph's `view` entries.
    pub fn sync_positions(&mut self) {
        let mut moved = false;
        for (_, pos, node) in self.snarl.nodes_pos_ids() {
            let (x, y) = (pos.x.round() as f64, pos.y.round() as f64);
            let old = self.model.document.graph.view().get(&node.id).cloned();
            let same = old
                .as_ref()
                .and_then(|v| Some((v.get("x")?.as_f64()?, v.get("y")?.as_f64()?)))
                == Some((x, y));
            if !same {
                let mut v = match old {
                    Some(Json::Object(m)) => m,
                    _ => Default::default(),
                };
                v.insert("x".into(), json!(x));
                v.insert("y".into(), json!(y));
                self.model
                    .document
                    .graph
                    .set_view(&node.id, Json::Object(v));
                moved = true;
            }
        }
        if moved {
            self.model.view_changed();
        }
    }

    /// Pushes a history entry for the edits since the last one.
    pub fn settle(&mut self) {
        if !self.model.document.unsettled {
            return;
        }
        self.model.document.unsettled = false;
        let text = self.model.document.canonical_text();
        if text != self.model.document.history[self.model.document.hist_pos] {
            self.model
                .document
                .history
                .truncate(self.model.document.hist_pos + 1);
            self.model.document.history.push(text);
            self.model.document.hist_pos += 1;
        }
    }

    fn goto_history(&mut self, pos: usize) {
        let text = self.model.document.history[pos].clone();
        let file = GraphFile::parse(&text).expect("history holds canonical files");
        match graph_lenient(&file, &self.model.registry) {
            Ok(g) => {
                self.model.document.hist_pos = pos;
                self.replace_graph(g);
            }
            Err(e) => self
                .model
                .error(format!("cannot restore the history entry: {e}")),
        }
    }

    pub fn undo(&mut self) {
        self.sync_positions();
        self.settle();
        if self.model.document.hist_pos > 0 {
            self.goto_history(self.model.document.hist_pos - 1);
            self.model.msg("undone");
        }
    }

    pub fn redo(&mut self) {
        self.settle();
        if self.model.document.can_redo() {
            self.goto_history(self.model.document.hist_pos + 1);
            self.model.msg("redone");
        }
    }

    pub fn snarl_id(&self, id: &str) -> Option<SnarlId> {
        self.snarl
            .nodes_ids_data()
            .find(|(_, n)| n.value.id == id)
            .map(|(sid, _)| sid)
    }

    /// Adds a node of `type_name` at `pos` (graph space); returns its id.
    pub fn add_node(&mut self, type_name: &str, pos: Pos2) -> Result<String, String> {
        add_node(&mut self.model, &mut self.snarl, type_name, pos)
    }

    pub fn remove_nodes(&mut self, ids: &[String]) {
        for id in ids {
            if self.model.document.graph.remove_node(id) {
                if let Some(sid) = self.snarl_id(id) {
                    self.snarl.remove_node(sid);
                }
            }
        }
        if !ids.is_empty() {
            self.model.changed();
        }
    }

    /// Links `from` ("node.output") to `to` ("node.input"); `Err` is the engine's refusal.
    pub fn connect(&mut self, from: &str, to: &str) -> Result<(), String> {
        connect(&mut self.model, &mut self.snarl, from, to)
    }

    /// The selected nodes as a graph file text (links between them kept).
    pub fn copy(&mut self, ids: &[String]) -> Option<String> {
        if ids.is_empty() {
            return None;
        }
        self.sync_positions();
        let file = self.model.document.graph.to_file();
        let keep: BTreeSet<&str> = ids.iter().map(String::as_str).collect();
        let sub = GraphFile {
            nodes: file
                .nodes
                .into_iter()
                .filter(|(k, _)| keep.contains(k.as_str()))
                .collect(),
            links: file
                .links
                .into_iter()
                .filter(|[a, b]| keep.contains(node_of(a)) && keep.contains(node_of(b)))
                .collect(),
            view: file
                .view
                .into_iter()
                .filter(|(k, _)| keep.contains(k.as_str()))
                .collect(),
        };
        let text = sub.to_canonical_string();
        self.model.document.clipboard = Some(text.clone());
        Some(text)
    }

    /// Pastes a graph file text (or the internal clipboard) with fresh ids, offset from the
    /// originals; returns the new ids.
    pub fn paste(&mut self, text: Option<&str>) -> Result<Vec<String>, String> {
        let text = match text {
            Some(t) => t.to_string(),
            None => self
                .model
                .document
                .clipboard
                .clone()
                .ok_or("nothing to paste")?,
        };
        let file = GraphFile::parse(&text).map_err(|e| format!("cannot paste: {e}"))?;
        let mut rename = BTreeMap::new();
        let mut added = vec![];
        let center = self.model.canvas_center();
        for (old, NodeEntry { type_name, params }) in &file.nodes {
            let id = self.model.document.fresh_id(type_name);
            let pos = view_pos(file.view.get(old))
                .map(|p| p + egui::vec2(40.0, 40.0))
                .unwrap_or(center);
            if let Err(e) = self.model.document.graph.add_node(
                &id,
                type_name,
                params.clone(),
                &self.model.registry,
            ) {
                self.model.error(format!("cannot paste `{old}`: {e}"));
                continue;
            }
            self.model
                .document
                .graph
                .set_view(&id, json!({"x": pos.x.round(), "y": pos.y.round()}));
            self.snarl.insert_node(pos, CanvasNode { id: id.clone() });
            rename.insert(old.clone(), id.clone());
            added.push(id);
        }
        for [a, b] in &file.links {
            let map = |p: &str| -> Option<String> {
                let (n, port) = PortRef::split(p).ok()?;
                Some(PortRef::new(rename.get(n)?.as_str(), port).to_string())
            };
            if let (Some(a), Some(b)) = (map(a), map(b)) {
                let _ = connect(&mut self.model, &mut self.snarl, &a, &b);
            }
        }
        self.model.changed();
        Ok(added)
    }
}

pub fn add_node(
    model: &mut Model,
    snarl: &mut Snarl<CanvasNode>,
    type_name: &str,
    pos: Pos2,
) -> Result<String, String> {
    let id = model.document.fresh_id(type_name);
    let registry = model.registry.clone();
    if let Err(e) = model
        .document
        .graph
        .add_node(&id, type_name, BTreeMap::new(), &registry)
    {
        let text = e.to_string();
        model.error(text.clone());
        return Err(text);
    }
    model
        .document
        .graph
        .set_view(&id, json!({"x": pos.x.round(), "y": pos.y.round()}));
    snarl.insert_node(pos, CanvasNode { id: id.clone() });
    model.changed();
    model.msg(format!("added `{id}`"));
    Ok(id)
}

pub fn connect(
    model: &mut Model,
    snarl: &mut Snarl<CanvasNode>,
    from: &str,
    to: &str,
) -> Result<(), String> {
    if let Err(e) = model.document.graph.connect(from, to) {
        let text = e.to_string();
        model.error(text.clone());
        return Err(text);
    }
    let pins = (|| {
        let (a, o) = parse_port(&model.document.graph, from, false)?;
        let (b, i) = parse_port(&model.document.graph, to, true)?;
        let find = |id: &str| {
            snarl
                .nodes_ids_data()
                .find(|(_, n)| n.value.id == id)
                .map(|(s, _)| s)
        };
        Some((
            OutPinId {
                node: find(a)?,
                output: o,
            },
            InPinId {
                node: find(b)?,
                input: i,
            },
        ))
    })();
    if let Some((o, i)) = pins {
        snarl.connect(o, i);
    }
    model.changed();
    model.msg(format!("linked {from} -> {to}"));
    Ok(())
}

pub fn disconnect(model: &mut Model, snarl: &mut Snarl<CanvasNode>, from: OutPinId, to: InPinId) {
    let (Some(a), Some(b)) = (model.out_port(snarl, from), model.in_port(snarl, to)) else {
        return;
    };
    match model.document.graph.disconnect(&a, &b) {
        Ok(_) => {
            snarl.disconnect(from, to);
            model.changed();
        }
        Err(e) => model.error(e.to_string()),
    }
}
