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
use egui::{pos2, Pos2, Rect};
use egui_snarl::{InPinId, NodeId as SnarlId, OutPinId, Snarl};
use heliform_graph::{
    Evaluation, FilePolicy, Graph, GraphFile, NodeDecl, NodeEntry, PortRef, PortType, Registry,
    Status,
};
use serde_json::{json, Value as Json};

use super::document::{Document, Missing};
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
    /// That framing shows the whole graph however small (the user's Frame all); otherwise it
    /// stops at a readable zoom.
    pub frame_whole: bool,
    /// The canvas's graph-to-screen transform, as egui-snarl last drew it.
    pub to_global: TSTransform,
    pub canvas_rect: Rect,
    pub node_rects: BTreeMap<String, Rect>,
    /// Whether node headers show compute times (View menu; off for reproducible snapshots).
    pub show_times: bool,
    /// The node whose title was last clicked: the inspector shows it when nothing is selected.
    pub inspected: Option<String>,
    /// An embedded body the canvas asked to open (node, param), opened after the frame.
    pub open_body: Option<(String, String)>,
    /// Nodes placed by the automatic layout, laid out again with their drawn sizes once every
    /// one of them has been drawn.
    pub relayout: Vec<String>,
    /// Their sizes on the last frame.
    pub relayout_sizes: Vec<egui::Vec2>,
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
    /// The graphs enclosing the one on the canvas, outermost first, while an embedded body (a
    /// Loop's or an Optimize's) is being edited: each takes the edited body back on the way out.
    pub outer: Vec<Enclosing>,
}

/// A graph whose node's embedded body is open on the canvas, kept whole with its history.
pub struct Enclosing {
    pub document: Document,
    /// The node and param holding the body.
    pub node: String,
    pub param: String,
    /// The body's canonical text when it was opened (laid out): unchanged, it is not written back.
    body_text: String,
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

    /// The graph's `node.port` of a canvas input pin: a declared input, or past them a param pin.
    pub fn in_port(&self, snarl: &Snarl<CanvasNode>, pin: InPinId) -> Option<String> {
        let id = &snarl.get_node(pin.node)?.id;
        let graph = &self.document.graph;
        let decl = &graph.node(id)?.kind.decl;
        let name = match decl.inputs.get(pin.input) {
            Some(input) => input.name,
            None => *param_pins(graph, id).get(pin.input - decl.inputs.len())?,
        };
        Some(PortRef::new(id.as_str(), name).to_string())
    }

    /// Whether param `param` of node `id` shows as an input pin without a link (the designer's
    /// choice, kept under the node's `view` entry as `"promoted"`).
    pub fn is_promoted(&self, id: &str, param: &str) -> bool {
        view_names(&self.document.graph, id, "promoted").contains(&param)
    }

    /// Adds or removes `name` in the sorted list under `key` of node `id`'s `view` entry: a
    /// layout edit, with history and no evaluation.
    pub fn set_view_name(&mut self, id: &str, key: &str, name: &str, on: bool) {
        let mut list: Vec<String> = view_names(&self.document.graph, id, key)
            .into_iter()
            .filter(|n| *n != name)
            .map(String::from)
            .collect();
        if on {
            list.push(name.to_string());
            list.sort();
        }
        self.edit_view(id, |v| {
            match list.is_empty() {
                true => v.remove(key),
                false => v.insert(key.into(), json!(list)),
            };
        });
    }

    /// Turns the 3D preview of node `id`'s meshes on or off (its `view` entry's `"preview"`): a
    /// layout edit, with history and no evaluation.
    pub fn set_preview(&mut self, id: &str, on: bool) {
        self.edit_view(id, |v| {
            match on {
                true => v.insert("preview".into(), json!(true)),
                false => v.remove("preview"),
            };
        });
    }

    /// Puts nodes `ids` into the group `group` (a title and a colour), or with `None` takes them
    /// out of theirs: a layout edit of each member's `view` entry, one undo step.
    pub fn set_group(&mut self, ids: &[String], group: Option<&Group>) {
        for id in ids {
            self.edit_view(id, |v| {
                match group {
                    Some(g) => v.insert(
                        "group".into(),
                        json!({ "title": g.title, "colour": colour_hex(g.colour) }),
                    ),
                    None => v.remove("group"),
                };
            });
        }
    }

    /// Sets (or with `None` removes) the designer's slider domain of `param` on node `id`, kept
    /// in the node's `view` entry: a layout edit, with history and no evaluation.
    pub fn set_slider_domain(&mut self, id: &str, param: &str, domain: Option<[f64; 2]>) {
        self.edit_view(id, |v| {
            let mut sliders = match v.remove("sliders") {
                Some(Json::Object(m)) => m,
                _ => Default::default(),
            };
            match domain {
                Some([lo, hi]) => sliders.insert(param.into(), json!([lo, hi])),
                None => sliders.remove(param),
            };
            if !sliders.is_empty() {
                v.insert("sliders".into(), Json::Object(sliders));
            }
        });
    }

    /// Edits node `id`'s `view` entry (an object; made when missing): a layout edit, with
    /// history and no evaluation.
    fn edit_view(&mut self, id: &str, edit: impl FnOnce(&mut serde_json::Map<String, Json>)) {
        let graph = &mut self.document.graph;
        let mut v = match graph.view().get(id).cloned() {
            Some(Json::Object(m)) => m,
            _ => Default::default(),
        };
        edit(&mut v);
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

/// A titled, coloured frame around nodes on the canvas, as Grasshopper's groups. Each member's
/// `view` entry holds it (`"group": {"title": "Sun", "colour": "#e0a040"}`): layout the engine
/// never reads, so grouping recomputes nothing and the file format is unchanged.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    pub title: String,
    pub colour: [u8; 3],
    /// Member node ids, sorted.
    pub members: Vec<String>,
}

/// The colours a group can take: muted, so text on them stays readable.
pub const GROUP_COLOURS: [[u8; 3]; 6] = [
    [90, 140, 200],
    [200, 150, 70],
    [110, 170, 110],
    [190, 100, 110],
    [150, 120, 190],
    [130, 130, 130],
];

fn colour_hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

fn parse_colour(text: &str) -> Option<[u8; 3]> {
    let hex = text.strip_prefix('#').filter(|h| h.len() == 6)?;
    let byte = |i: usize| u8::from_str_radix(hex.get(i..i + 2)?, 16).ok();
    Some([byte(0)?, byte(2)?, byte(4)?])
}

/// The group node `id` belongs to (title and colour; `members` empty), if any. A colour that
/// does not read as `#rrggbb` falls back to grey.
pub fn group_of(graph: &Graph, id: &str) -> Option<Group> {
    let g = graph.view().get(id)?.get("group")?;
    let title = g.get("title")?.as_str()?.to_string();
    let colour = g
        .get("colour")
        .and_then(Json::as_str)
        .and_then(parse_colour)
        .unwrap_or(GROUP_COLOURS[5]);
    Some(Group {
        title,
        colour,
        members: vec![],
    })
}

/// The graph's groups by title, each with its members (the colour of its first member).
pub fn groups(graph: &Graph) -> Vec<Group> {
    let mut out: BTreeMap<String, Group> = BTreeMap::new();
    for id in graph.ids() {
        if let Some(g) = group_of(graph, id) {
            out.entry(g.title.clone())
                .or_insert(g)
                .members
                .push(id.to_string());
        }
    }
    out.into_values().collect()
}

/// Whether node `id` shows its meshes in the 3D view when not inspected, as Grasshopper's
/// preview toggle (its `view` entry's `"preview": true`).
pub fn previews(graph: &Graph, id: &str) -> bool {
    graph
        .view()
        .get(id)
        .and_then(|v| v.get("preview")?.as_bool())
        .unwrap_or(false)
}

/// Whether node type `decl` has a mesh output, and so something to preview.
pub fn makes_mesh(decl: &NodeDecl) -> bool {
    decl.outputs
        .iter()
        .any(|o| o.ty == PortType::Data(heliform_nodes::values::MESH))
}

/// The names listed under `key` in node `id`'s `view` entry: the params the designer promoted to
/// input pins (`"promoted"`) or shows on the canvas (`"shown"`).
pub fn view_names<'g>(graph: &'g Graph, id: &str, key: &str) -> Vec<&'g str> {
    graph
        .view()
        .get(id)
        .and_then(|v| v.get(key)?.as_array())
        .map(|a| a.iter().filter_map(Json::as_str).collect())
        .unwrap_or_default()
}

/// Whether param `p` of node `id` shows on its canvas node: declared so (a Number's value), an
/// embedded graph (its button), or chosen by the designer (the `view` entry's `"shown"`).
pub fn shows_on_canvas(graph: &Graph, id: &str, p: &heliform_graph::ParamDecl) -> bool {
    p.canvas
        || matches!(p.kind, heliform_graph::ParamKind::Graph)
        || view_names(graph, id, "shown").contains(&p.name)
}

/// The params shown as input pins of node `id` after its declared inputs, in declaration order:
/// those a link drives and those the designer promoted, as Grasshopper's promoted inputs.
pub fn param_pins(graph: &Graph, id: &str) -> Vec<&'static str> {
    let Some(n) = graph.node(id) else {
        return vec![];
    };
    let promoted = view_names(graph, id, "promoted");
    n.kind
        .decl
        .params
        .iter()
        .filter(|p| p.link_type().is_some())
        .filter(|p| promoted.contains(&p.name) || graph.param_linked(id, p.name).is_some())
        .map(|p| p.name)
        .collect()
}

/// Promotes param `param` of node `id` to an input pin, or demotes it (removing its link, so the
/// param's own value serves again). The promotion is layout, kept in the node's `view` entry.
pub fn set_promoted(
    model: &mut Model,
    snarl: &mut Snarl<CanvasNode>,
    id: &str,
    param: &str,
    on: bool,
) {
    model.set_view_name(id, "promoted", param, on);
    let graph = &mut model.document.graph;
    let unlinked = match (on, graph.param_linked(id, param)) {
        (false, Some(from)) => graph
            .disconnect(&from, &PortRef::new(id, param).to_string())
            .is_ok(),
        _ => false,
    };
    rewire_param_pins(model, snarl, id);
    if unlinked {
        model.changed();
    }
}

/// Redraws the wires into node `id`'s param pins from the graph's links: a pin added or removed
/// moves the pins after it.
fn rewire_param_pins(model: &Model, snarl: &mut Snarl<CanvasNode>, id: &str) {
    let graph = &model.document.graph;
    let Some(n) = graph.node(id) else { return };
    let first = n.kind.decl.inputs.len();
    let Some(node) = canvas_node(snarl, id) else {
        return;
    };
    let stale: Vec<_> = snarl
        .wires()
        .filter(|(_, to)| to.node == node && to.input >= first)
        .collect();
    for (from, to) in stale {
        snarl.disconnect(from, to);
    }
    let links: Vec<(String, String)> = graph
        .to_file()
        .links
        .into_iter()
        .filter(|[_, to]| node_of(to) == id)
        .map(|[a, b]| (a, b))
        .collect();
    for (from, to) in links {
        if let (Some((a, o)), Some((_, i))) = (
            parse_port(graph, &from, false),
            parse_port(graph, &to, true),
        ) {
            if let (Some(src), true) = (canvas_node(snarl, a), i >= first) {
                snarl.connect(
                    OutPinId {
                        node: src,
                        output: o,
                    },
                    InPinId { node, input: i },
                );
            }
        }
    }
}

/// The node id of a `node.port` link end ("" when it is not one).
pub fn node_of(port: &str) -> &str {
    PortRef::split(port).map_or("", |(node, _)| node)
}

/// The canvas node showing graph node `id`.
fn canvas_node(snarl: &Snarl<CanvasNode>, id: &str) -> Option<SnarlId> {
    snarl
        .nodes_ids_data()
        .find(|(_, n)| n.value.id == id)
        .map(|(s, _)| s)
}

/// The port (or param) name of a `node.port` link end ("" when it is not one).
fn port_of(port: &str) -> &str {
    PortRef::split(port).map_or("", |(_, name)| name)
}

/// Canvas positions for nodes without a stored one, a layered layout drawn left to right:
/// 1. each node's column is its longest path from a source (links go left to right);
/// 2. within a column, nodes are ordered by the barycentre of their neighbours' rows, sweeping
///    right then left a few times (Sugiyama's crossing reduction);
/// 3. each node is placed level with the mean height of the nodes it reads from, pushed down
///    past the node above it by its estimated height, so no two nodes overlap.
///
/// Written here rather than taken from a layout crate: the crates found (rust-sugiyama) space
/// vertices on a uniform grid, and node heights here vary tenfold.
fn auto_layout(
    graph: &Graph,
    links: &[[String; 2]],
    drawn: &BTreeMap<String, Rect>,
) -> BTreeMap<String, Pos2> {
    const COLUMN: f32 = 520.0;
    const GAP: f32 = 30.0;
    const COLUMN_GAP: f32 = 90.0;
    let mut preds: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    let mut succs: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for [from, to] in links {
        preds.entry(node_of(to)).or_default().push(node_of(from));
        succs.entry(node_of(from)).or_default().push(node_of(to));
    }
    let mut depth: BTreeMap<&str, usize> = BTreeMap::new();
    for &ix in graph.topological_order() {
        let id: &str = &graph.node_at(ix).id;
        let d = preds.get(id).map_or(0, |ps| {
            ps.iter()
                .filter_map(|p| depth.get(p))
                .map(|d| d + 1)
                .max()
                .unwrap_or(0)
        });
        depth.insert(id, d);
    }
    let columns = depth.values().max().map_or(0, |d| d + 1);
    let mut layers: Vec<Vec<&str>> = vec![Vec::new(); columns];
    for id in graph.ids() {
        let id: &str = id;
        layers[depth[id]].push(id);
    }
    // Crossing reduction: order by the mean row of the neighbours in the column just placed.
    let mut row: BTreeMap<&str, f32> = BTreeMap::new();
    for layer in &layers {
        for (i, id) in layer.iter().enumerate() {
            row.insert(id, i as f32);
        }
    }
    for sweep in 0..4 {
        let (order, neighbours): (Vec<usize>, _) = if sweep % 2 == 0 {
            ((1..columns).collect(), &preds)
        } else {
            ((0..columns.saturating_sub(1)).rev().collect(), &succs)
        };
        for d in order {
            let key = |id: &&str| {
                let ns = neighbours.get(id).map(Vec::as_slice).unwrap_or(&[]);
                match ns.is_empty() {
                    true => row[id],
                    false => ns.iter().map(|n| row[n]).sum::<f32>() / ns.len() as f32,
                }
            };
            let mut keyed: Vec<(f32, &str)> = layers[d].iter().map(|id| (key(id), *id)).collect();
            keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(b.1)));
            layers[d] = keyed.into_iter().map(|(_, id)| id).collect();
            for (i, id) in layers[d].iter().enumerate() {
                row.insert(id, i as f32);
            }
        }
    }
    // Sizes as drawn, else estimated from what the node shows: its canvas params and its pins.
    let size = |id: &str| {
        if let Some(r) = drawn.get(id) {
            return r.size();
        }
        let decl = &graph.node(id).expect("id from the graph").kind.decl;
        let shown = decl
            .params
            .iter()
            .filter(|p| shows_on_canvas(graph, id, p))
            .count();
        let pins = (decl.inputs.len() + param_pins(graph, id).len()).max(decl.outputs.len());
        egui::vec2(COLUMN - COLUMN_GAP, 60.0 + 26.0 * (shown + pins) as f32)
    };
    let height = |id: &str| size(id).y;
    let mut out: BTreeMap<String, Pos2> = BTreeMap::new();
    let mut centre: BTreeMap<&str, f32> = BTreeMap::new();
    let mut x = 0.0f32;
    for layer in &layers {
        let width = layer.iter().map(|id| size(id).x).fold(0.0, f32::max);
        let mut cursor = 0.0f32;
        for &id in layer {
            let h = height(id);
            let wanted = preds
                .get(id)
                .filter(|ps| !ps.is_empty())
                .map_or(cursor, |ps| {
                    ps.iter().map(|p| centre[p]).sum::<f32>() / ps.len() as f32 - 0.5 * h
                });
            let y = wanted.max(cursor);
            centre.insert(id, y + 0.5 * h);
            out.insert(id.to_string(), Pos2::new(x, y));
            cursor = y + h + GAP;
        }
        x += width + COLUMN_GAP;
    }
    out
}

fn parse_port<'a>(graph: &Graph, port: &'a str, input: bool) -> Option<(&'a str, usize)> {
    let (node, name) = PortRef::split(port).ok()?;
    let decl = &graph.node(node)?.kind.decl;
    let i = if input {
        match decl.input_index(name) {
            Some(i) => i,
            None => decl.inputs.len() + param_pins(graph, node).iter().position(|p| *p == name)?,
        }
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

/// A graph from a file as the editor holds it: nodes of types this build lacks set aside as
/// placeholders ([`Missing`]), and required inputs allowed without a link.
pub fn editable(
    file: &GraphFile,
    registry: &Registry,
) -> Result<(Graph, Missing), heliform_graph::GraphError> {
    let mut file = file.clone();
    let missing = Missing::split(&mut file, registry);
    Ok((graph_lenient(&file, registry)?, missing))
}

/// Puts the placeholders of `document`'s missing nodes on the canvas, with the kept links whose
/// other end is on it too.
fn add_placeholders(snarl: &mut Snarl<CanvasNode>, document: &Document) {
    let missing = &document.missing;
    let placed: Vec<Pos2> = snarl.nodes_pos().map(|(p, _)| p).collect();
    let below = placed.iter().map(|p| p.y).fold(0.0, f32::max) + 200.0;
    for (i, id) in missing.nodes.keys().enumerate() {
        let pos = view_pos(missing.view.get(id)).unwrap_or(Pos2::new(i as f32 * 300.0, below));
        snarl.insert_node(pos, CanvasNode { id: id.clone() });
    }
    let pin = |port: &str, input: bool| -> Option<(String, usize)> {
        let (node, name) = PortRef::split(port).ok()?;
        let i = match missing.nodes.contains_key(node) {
            true => missing.ports(node, input).iter().position(|p| p == name)?,
            false => parse_port(&document.graph, port, input)?.1,
        };
        Some((node.to_string(), i))
    };
    for [from, to] in &missing.links {
        if let (Some((a, o)), Some((b, i))) = (pin(from, false), pin(to, true)) {
            if let (Some(a), Some(b)) = (canvas_node(snarl, &a), canvas_node(snarl, &b)) {
                snarl.connect(
                    OutPinId { node: a, output: o },
                    InPinId { node: b, input: i },
                );
            }
        }
    }
}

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

/// A canvas showing `graph` (its nodes of unknown types are added by [`add_placeholders`]).
pub fn snarl_from_graph(graph: &Graph, links: &[[String; 2]]) -> Snarl<CanvasNode> {
    let auto = auto_layout(graph, links, &BTreeMap::new());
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
                    frame_whole: false,
                    to_global: TSTransform::IDENTITY,
                    canvas_rect: Rect::from_min_size(Pos2::ZERO, egui::vec2(800.0, 600.0)),
                    node_rects: BTreeMap::new(),
                    show_times: true,
                    inspected: None,
                    open_body: None,
                    relayout: Vec::new(),
                    relayout_sizes: Vec::new(),
                },
            },
            snarl: Snarl::new(),
            outer: Vec::new(),
        };
        ed.model.changed();
        ed.model.document.unsettled = false;
        ed
    }

    /// Replaces the graph (after loading or undo) and rebuilds the canvas.
    fn replace_graph(&mut self, graph: Graph, missing: Missing) {
        self.model.document.graph = graph;
        self.model.document.missing = missing;
        self.model.document.links = self.model.document.graph.to_file().links;
        self.snarl = snarl_from_graph(&self.model.document.graph, &self.model.document.links);
        add_placeholders(&mut self.snarl, &self.model.document);
        self.model.ui.drafts.clear();
        self.model.ui.param_errors.clear();
        self.model.ui.node_rects.clear();
        let graph = &self.model.document.graph;
        self.model.ui.relayout = graph
            .ids()
            .filter(|id| view_pos(graph.view().get(&***id)).is_none())
            .map(|id| id.to_string())
            .collect();
        let dir = self.model.document.graph_dir();
        self.model
            .evaluation
            .worker
            .submit(self.model.document.graph.clone(), dir);
    }

    /// Starts from a graph-file text, as if just opened from `path` (None: untitled).
    pub fn load_text(&mut self, text: &str, path: Option<PathBuf>) -> Result<(), String> {
        let file = GraphFile::parse(text).map_err(|e| e.to_string())?;
        let (graph, missing) = editable(&file, &self.model.registry).map_err(|e| e.to_string())?;
        self.close_bodies();
        self.model.document.path = path;
        self.replace_graph(graph, missing);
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
        let (graph, missing) = match Graph::load(path, &self.model.registry) {
            Ok(g) => (g, Missing::default()),
            // A graph saved mid-edit, or from a build with node types this one lacks: open it,
            // and say what still needs a link or what is kept as a placeholder.
            Err(
                e @ heliform_graph::FileError {
                    error:
                        heliform_graph::GraphError::MissingInput { .. }
                        | heliform_graph::GraphError::UnknownNodeType { .. },
                    ..
                },
            ) => {
                let lenient = std::fs::read_to_string(path)
                    .ok()
                    .and_then(|t| GraphFile::parse(&t).ok())
                    .and_then(|f| editable(&f, &self.model.registry).ok());
                match lenient {
                    Some((g, missing)) => {
                        note = Some(match missing.nodes.is_empty() {
                            true => format!("opened with unlinked inputs: {e}"),
                            false => format!(
                                "opened with {} node(s) of a type this build lacks, kept as placeholders and saved back as they are: {}",
                                missing.nodes.len(),
                                missing
                                    .nodes
                                    .iter()
                                    .map(|(id, n)| match self.model.registry.suggest(&n.type_name) {
                                        Some(s) => format!("`{id}` ({}; did you mean `{s}`?)", n.type_name),
                                        None => format!("`{id}` ({})", n.type_name),
                                    })
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            ),
                        });
                        (g, missing)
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
        self.close_bodies();
        self.model.document.path = Some(path.to_path_buf());
        self.replace_graph(graph, missing);
        self.sync_positions();
        self.model.document.start_history();
        self.model.document.autosaved_text = self.model.document.saved_text.clone();
        self.model.ui.frame_request = true;
        match note {
            Some(n) => self.model.error(n),
            None => self.model.msg(format!("opened {}", path.display())),
        }
        Ok(())
    }

    pub fn new_graph(&mut self) {
        self.close_bodies();
        self.model.document.path = None;
        self.replace_graph(Graph::new(), Missing::default());
        self.model.document.start_history();
    }

    /// Opens the embedded body in param `param` of node `id` on the canvas, edited with the
    /// same tools (its own undo history); [`Editor::leave_body`] takes it back.
    pub fn enter_body(&mut self, id: &str, param: &str) -> Result<(), String> {
        let body = self
            .model
            .document
            .graph
            .node(id)
            .and_then(|n| n.params().get(param).cloned())
            .ok_or_else(|| format!("`{id}` has no param `{param}`"))?;
        let file = GraphFile::parse(&body.to_string())
            .map_err(|e| format!("`{id}.{param}` is not a graph: {e}"))?;
        let (graph, missing) =
            editable(&file, &self.model.registry).map_err(|e| format!("`{id}.{param}`: {e}"))?;
        self.sync_positions();
        self.settle();
        let folder = self.model.document.graph_dir();
        let mut body_doc = Document::new(graph.clone(), String::new());
        body_doc.folder = Some(folder);
        body_doc.clipboard = self.model.document.clipboard.clone();
        let document = std::mem::replace(&mut self.model.document, body_doc);
        self.outer.push(Enclosing {
            document,
            node: id.to_string(),
            param: param.to_string(),
            body_text: String::new(),
        });
        self.replace_graph(graph, missing);
        self.sync_positions();
        self.model.document.start_history();
        // The automatic layout of a body without one is not an edit: compare with it laid out.
        let laid_out = self.model.document.canonical_text();
        if let Some(enc) = self.outer.last_mut() {
            enc.body_text = laid_out;
        }
        self.model.ui.frame_request = true;
        self.model.ui.inspected = None;
        self.model.msg(format!("editing the body of `{id}`"));
        Ok(())
    }

    /// Closes the open body and writes it back into its node's param, as one undoable edit of the
    /// enclosing graph; an unchanged body writes nothing. A body the node refuses stays open
    /// with the node's message, so no edit is lost. False when no body is open or it stays.
    pub fn leave_body(&mut self) -> bool {
        if self.outer.is_empty() {
            return false;
        }
        self.sync_positions();
        self.settle();
        let enc = self.outer.last().expect("checked above");
        let text = self.model.document.canonical_text();
        let mut enclosing = enc.document.graph.clone();
        if text != enc.body_text {
            let body: Json = serde_json::from_str(&text).expect("a canonical graph file is JSON");
            if let Err(e) = enclosing.set_param(&enc.node, &enc.param, Some(body)) {
                self.model.error(format!(
                    "the body stays open: `{}` refuses it: {e}",
                    enc.node
                ));
                return false;
            }
        }
        let enc = self.outer.pop().expect("checked above");
        let clipboard = self.model.document.clipboard.take();
        self.model.document = enc.document;
        self.model.document.clipboard = clipboard;
        let changed = text != enc.body_text;
        let missing = self.model.document.missing.clone();
        self.replace_graph(enclosing, missing);
        if changed {
            self.model.document.changed();
        }
        self.model.ui.frame_request = true;
        self.model.ui.inspected = Some(enc.node.clone());
        self.model
            .msg(format!("back from the body of `{}`", enc.node));
        true
    }

    /// Drops the open bodies and goes back to the outermost document as it was (before another
    /// file replaces it; the caller asked about unsaved edits).
    fn close_bodies(&mut self) {
        if !self.outer.is_empty() {
            self.model.document = self.outer.swap_remove(0).document;
            self.outer.clear();
        }
    }

    /// Once every automatically placed node has been drawn, lays them out again with their
    /// drawn sizes (the first layout only estimates them) and frames the canvas. The layout of
    /// a file without one is the file's own, so a clean document stays clean.
    pub fn relayout_when_drawn(&mut self) {
        let ui = &self.model.ui;
        if ui.relayout.is_empty() || !ui.relayout.iter().all(|id| ui.node_rects.contains_key(id)) {
            return;
        }
        // egui sizes a new node over its first frames: wait until the sizes hold still.
        let sizes: Vec<egui::Vec2> = ui
            .relayout
            .iter()
            .map(|id| ui.node_rects[id].size())
            .collect();
        if sizes != self.model.ui.relayout_sizes {
            self.model.ui.relayout_sizes = sizes;
            return;
        }
        let ids = std::mem::take(&mut self.model.ui.relayout);
        self.model.ui.relayout_sizes.clear();
        let clean = !self.is_dirty();
        let laid = auto_layout(
            &self.model.document.graph,
            &self.model.document.links,
            &self.model.ui.node_rects,
        );
        for id in &ids {
            if let (Some(sid), Some(&pos)) = (self.snarl_id(id), laid.get(id)) {
                if let Some(node) = self.snarl.get_node_info_mut(sid) {
                    node.pos = pos;
                }
            }
        }
        self.sync_positions();
        if clean {
            self.model.document.start_history();
            let text = self.model.document.canonical_text();
            if let Some(enc) = self.outer.last_mut() {
                enc.body_text = text;
            } else {
                self.model.document.autosaved_text = text;
            }
        }
        self.model.ui.frame_request = true;
    }

    /// The file of the outermost graph (the one saved), wherever the canvas is.
    pub fn path(&self) -> Option<&PathBuf> {
        match self.outer.first() {
            Some(enc) => enc.document.path.as_ref(),
            None => self.model.document.path.as_ref(),
        }
    }

    /// Whether anything differs from the saved file: the open graph or any enclosing one.
    pub fn is_dirty(&self) -> bool {
        match self.outer.first() {
            None => self.model.document.is_dirty(),
            Some(enc) => self
                .outermost_text()
                .map_or(true, |text| text != enc.document.saved_text),
        }
    }

    /// The outermost graph's file text with the open bodies written back in, without leaving
    /// them. `Err` names the node that refuses its body.
    /// The whole file's graph, with the bodies open on the canvas written into their nodes.
    pub fn outermost_graph(&self) -> Result<Graph, String> {
        if self.outer.is_empty() {
            return Ok(self.model.document.graph.clone());
        }
        let file = GraphFile::parse(&self.outermost_text()?).map_err(|e| e.to_string())?;
        editable(&file, &self.model.registry)
            .map(|(g, _)| g)
            .map_err(|e| e.to_string())
    }

    /// The folder the file's relative paths resolve in.
    pub fn graph_dir(&self) -> PathBuf {
        match self.outer.first() {
            Some(enc) => enc.document.graph_dir(),
            None => self.model.document.graph_dir(),
        }
    }

    fn outermost_text(&self) -> Result<String, String> {
        let mut text = self.model.document.canonical_text();
        for enc in self.outer.iter().rev() {
            let mut g = enc.document.graph.clone();
            if text != enc.body_text {
                let body: Json =
                    serde_json::from_str(&text).expect("canonical graph files are JSON");
                g.set_param(&enc.node, &enc.param, Some(body))
                    .map_err(|e| format!("`{}` refuses its body: {e}", enc.node))?;
            }
            text = enc.document.text_of(&g);
        }
        Ok(text)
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
    /// Inside a body, the outermost file is saved with the open bodies written back in.
    pub fn save_as(&mut self, path: &Path) -> Result<(), String> {
        self.sync_positions();
        self.settle();
        let text = match self.outermost_text() {
            Ok(t) => t,
            Err(e) => {
                let text = format!("cannot save `{}`: {e}", path.display());
                self.model.error(text.clone());
                return Err(text);
            }
        };
        match heliform_graph::write_atomic(path, text.as_bytes()) {
            Ok(()) => {
                let outermost = match self.outer.first_mut() {
                    Some(enc) => &mut enc.document,
                    None => &mut self.model.document,
                };
                outermost.path = Some(path.to_path_buf());
                outermost.saved_text = text;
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
            let missing = &mut self.model.document.missing;
            if missing.nodes.contains_key(&node.id) {
                let v = missing
                    .view
                    .entry(node.id.clone())
                    .or_insert_with(|| json!({}));
                if view_pos(Some(v)) != Some(pos2(x as f32, y as f32)) {
                    if let Json::Object(m) = v {
                        m.insert("x".into(), json!(x));
                        m.insert("y".into(), json!(y));
                    }
                    moved = true;
                }
                continue;
            }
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
        match editable(&file, &self.model.registry) {
            Ok((g, missing)) => {
                self.model.document.hist_pos = pos;
                self.replace_graph(g, missing);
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
        canvas_node(&self.snarl, id)
    }

    /// Adds a node of `type_name` at `pos` (graph space); returns its id.
    pub fn add_node(&mut self, type_name: &str, pos: Pos2) -> Result<String, String> {
        add_node(&mut self.model, &mut self.snarl, type_name, pos)
    }

    pub fn remove_nodes(&mut self, ids: &[String]) {
        for id in ids {
            let doc = &mut self.model.document;
            if doc.graph.remove_node(id) || doc.missing.remove(id) {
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
        let find = |id: &str| canvas_node(snarl, id);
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
    if model
        .document
        .graph
        .param_linked(node_of(to), port_of(to))
        .is_some()
    {
        rewire_param_pins(model, snarl, node_of(to));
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
            rewire_param_pins(model, snarl, node_of(&b));
            model.changed();
        }
        Err(e) => model.error(e.to_string()),
    }
}
