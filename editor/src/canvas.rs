//! The graph canvas: an [`egui_snarl`] viewer over the engine graph.
//!
//! Node bodies are generated from the [`NodeDecl`]: one widget per param, chosen by its
//! [`ParamKind`]. Links made on the canvas go to the engine first ([`super::state::connect`]);
//! a refused link never appears and the engine's message goes to the status bar.

use egui::{Color32, Pos2, Rect, RichText, Ui};
use egui_snarl::ui::{PinInfo, SnarlPin, SnarlViewer};
use egui_snarl::{InPin, NodeId, OutPin, Snarl};
use heliform_graph::{NodeDecl, ParamDecl, ParamKind, PortType, Status, Value};
use heliform_nodes::design::alternatives::significant_digits;
use serde_json::{json, Value as Json};

use super::state::{self, CanvasNode, Model};

pub struct Viewer<'a> {
    pub model: &'a mut Model,
}

/// The colour of a port type, for pins and wires.
pub fn type_color(t: PortType) -> Color32 {
    match t {
        PortType::Number => Color32::from_rgb(110, 180, 255),
        PortType::Numbers => Color32::from_rgb(60, 120, 230),
        PortType::Bool => Color32::from_rgb(230, 120, 200),
        PortType::Text => Color32::from_rgb(240, 200, 90),
        PortType::Json => Color32::from_rgb(200, 160, 110),
        PortType::Any => Color32::from_gray(200),
        PortType::Data(name) => {
            // A stable colour per domain type name.
            let h = name
                .bytes()
                .fold(2166136261u32, |h, b| (h ^ b as u32).wrapping_mul(16777619));
            let hue = (h % 360) as f32 / 360.0;
            egui::ecolor::Hsva::new(hue, 0.55, 0.85, 1.0).into()
        }
    }
}

pub fn status_color(status: Option<Status>, busy: bool) -> Color32 {
    match status {
        _ if busy => Color32::from_rgb(230, 200, 60),
        Some(Status::Computed) => Color32::from_rgb(80, 200, 100),
        Some(Status::Cached) => Color32::from_rgb(70, 160, 150),
        Some(Status::Failed) => Color32::from_rgb(230, 70, 60),
        Some(Status::Blocked) => Color32::from_rgb(230, 140, 50),
        Some(Status::Cancelled) | Some(Status::Skipped) | None => Color32::GRAY,
    }
}

/// A one-line view of a value for an output pin.
pub fn short_value(v: &Value) -> String {
    if let Some(x) = v.as_number() {
        return significant_digits(x, 4);
    }
    if let Some(b) = v.as_bool() {
        return b.to_string();
    }
    if let Some(t) = v.as_text() {
        let mut t: String = t.chars().take(24).collect();
        if t.len() == 24 {
            t.push('…');
        }
        return format!("{t:?}");
    }
    if let Some(xs) = v.as_numbers() {
        return format!("[{} numbers]", xs.len());
    }
    let s = v.summary();
    match s.get("type").and_then(Json::as_str) {
        Some(t) => t.to_string(),
        None => "…".into(),
    }
}

impl Viewer<'_> {
    fn decl(&self, snarl: &Snarl<CanvasNode>, node: NodeId) -> Option<std::sync::Arc<NodeDecl>> {
        let id = &snarl.get_node(node)?.id;
        Some(self.model.document.graph.node(id)?.kind.decl.clone())
    }
}

fn fmt_seconds(s: f64) -> String {
    if s < 1e-3 {
        format!("{:.0} µs", s * 1e6)
    } else if s < 1.0 {
        format!("{:.0} ms", s * 1e3)
    } else {
        format!("{s:.2} s")
    }
}

impl SnarlViewer<CanvasNode> for Viewer<'_> {
    fn title(&mut self, node: &CanvasNode) -> String {
        node.id.clone()
    }

    fn show_header(
        &mut self,
        node: NodeId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        ui: &mut Ui,
        snarl: &mut Snarl<CanvasNode>,
    ) {
        let id = snarl[node].id.clone();
        let Some(n) = self.model.document.graph.node(&id) else {
            let type_name = self
                .model
                .document
                .missing
                .nodes
                .get(&id)
                .map_or("?", |e| e.type_name.as_str());
            ui.label(
                RichText::new(format!("⚠ {id}"))
                    .strong()
                    .color(Color32::from_rgb(230, 140, 50)),
            )
            .on_hover_text(format!("this build has no node type `{type_name}`"));
            ui.label(RichText::new(format!("{type_name} (unknown type)")).weak());
            return;
        };
        let type_name = n.type_name();
        let doc = n.kind.decl.doc;
        let outcome = self
            .model
            .evaluation
            .last
            .as_ref()
            .and_then(|e| e.node(&id).map(|v| (v.status, v.seconds, v.error.clone())));
        let busy = self.model.evaluation.worker.busy();
        let color = status_color(outcome.as_ref().map(|o| o.0), busy);
        let mut preview_toggled = None;
        let resp = ui
            .horizontal(|ui| {
                let (rect, _) =
                    ui.allocate_exact_size(egui::vec2(10.0, 10.0), egui::Sense::hover());
                ui.painter().circle_filled(rect.center(), 5.0, color);
                // A plain click on the title inspects the node (egui-snarl selects on shift+click).
                let title = ui.add(
                    egui::Label::new(RichText::new(&id).strong())
                        .selectable(false)
                        .sense(egui::Sense::click()),
                );
                if title.clicked() {
                    self.model.ui.inspected = Some(id.clone());
                }
                ui.label(RichText::new(type_name).weak());
                if state::makes_mesh(&n.kind.decl) {
                    // Grasshopper's preview toggle: bright when the node's meshes show in 3D.
                    let on = state::previews(&self.model.document.graph, &id);
                    let eye = RichText::new("👁").color(match on {
                        true => Color32::from_rgb(150, 200, 255),
                        false => Color32::from_gray(90),
                    });
                    let toggle = ui
                        .add(
                            egui::Label::new(eye)
                                .selectable(false)
                                .sense(egui::Sense::click()),
                        )
                        .on_hover_text(match on {
                            true => "previewed in the 3D view: click to hide",
                            false => "click to preview this node's meshes in the 3D view",
                        });
                    if toggle.clicked() {
                        preview_toggled = Some(!on);
                    }
                }
                // As wide before the first result as after it ("cancelled" is the longest
                // status, "000 ms" the longest time), so the first frame's layout holds.
                let t = match &outcome {
                    Some((Status::Computed, secs, _)) if self.model.ui.show_times => {
                        fmt_seconds(*secs)
                    }
                    Some((s, _, _)) => s.name().to_string(),
                    None => String::new(),
                };
                let font = egui::TextStyle::Small.resolve(ui.style());
                let widest = ui.fonts_mut(|f| {
                    f.layout_no_wrap("cancelled".into(), font, Color32::WHITE)
                        .size()
                        .x
                });
                let size = egui::vec2(widest, ui.spacing().interact_size.y);
                ui.add_sized(
                    size,
                    egui::Label::new(RichText::new(t).small().color(color)),
                );
            })
            .response;
        let hover = match &outcome {
            Some((s, _, Some(err))) => format!("{}: {err}", s.name()),
            Some((s, secs, None)) => format!("{} in {}\n{doc}", s.name(), fmt_seconds(*secs)),
            None => doc.to_string(),
        };
        resp.on_hover_text(hover);
        if let Some(on) = preview_toggled {
            self.model.set_preview(&id, on);
        }
    }

    fn inputs(&mut self, node: &CanvasNode) -> usize {
        let graph = &self.model.document.graph;
        match graph.node(&node.id) {
            Some(n) => n.kind.decl.inputs.len() + state::param_pins(graph, &node.id).len(),
            None => self.model.document.missing.ports(&node.id, true).len(),
        }
    }

    fn outputs(&mut self, node: &CanvasNode) -> usize {
        match self.model.document.graph.node(&node.id) {
            Some(n) => n.kind.decl.outputs.len(),
            None => self.model.document.missing.ports(&node.id, false).len(),
        }
    }

    fn show_input(
        &mut self,
        pin: &InPin,
        ui: &mut Ui,
        snarl: &mut Snarl<CanvasNode>,
    ) -> impl SnarlPin + 'static {
        let Some(decl) = self.decl(snarl, pin.id.node) else {
            return placeholder_pin(self.model, &snarl[pin.id.node].id, pin.id.input, true, ui);
        };
        let Some(input) = decl.inputs.get(pin.id.input) else {
            return param_pin(self.model, snarl, pin, &decl, ui);
        };
        let mut text = RichText::new(input.name);
        if input.required && pin.remotes.is_empty() {
            text = text.color(Color32::from_rgb(230, 140, 50));
        }
        ui.label(text).on_hover_text(format!(
            "{}: {}{}{}",
            input.ty,
            input.doc,
            if input.many { " (many links)" } else { "" },
            if input.required { " (required)" } else { "" }
        ));
        let c = type_color(input.ty);
        let pin = if input.many {
            PinInfo::square()
        } else {
            PinInfo::circle()
        };
        pin.with_fill(c).with_wire_color(c)
    }

    fn show_output(
        &mut self,
        pin: &OutPin,
        ui: &mut Ui,
        snarl: &mut Snarl<CanvasNode>,
    ) -> impl SnarlPin + 'static {
        let Some(decl) = self.decl(snarl, pin.id.node) else {
            return placeholder_pin(self.model, &snarl[pin.id.node].id, pin.id.output, false, ui);
        };
        let Some(output) = decl.outputs.get(pin.id.output) else {
            return PinInfo::circle();
        };
        let id = &snarl[pin.id.node].id;
        let value = self
            .model
            .evaluation
            .last
            .as_ref()
            .and_then(|e| e.node(id)?.output(output.name).map(short_value));
        let text = match value {
            Some(v) => format!("{} = {v}", output.name),
            None => output.name.to_string(),
        };
        // Never wrapped or cut, and as wide before the value arrives as after (four significant
        // digits take at most `-8.888e-88`), so the layout made on the first frame still holds.
        let widest = format!("{} = -8.888e-88", output.name);
        let font = egui::TextStyle::Body.resolve(ui.style());
        let reserve = ui.fonts_mut(|f| f.layout_no_wrap(widest, font, Color32::WHITE).size().x);
        ui.set_min_width(reserve);
        ui.add(egui::Label::new(text).extend())
            .on_hover_text(format!("{}: {}", output.ty, output.doc));
        let c = type_color(output.ty);
        PinInfo::circle().with_fill(c).with_wire_color(c)
    }

    fn has_body(&mut self, node: &CanvasNode) -> bool {
        let Some(decl) = self
            .model
            .document
            .graph
            .node(&node.id)
            .map(|n| n.kind.decl.clone())
        else {
            return self.model.document.missing.nodes.contains_key(&node.id);
        };
        decl.params
            .iter()
            .any(|p| on_canvas(self.model, &node.id, p))
    }

    fn show_body(
        &mut self,
        node: NodeId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        ui: &mut Ui,
        snarl: &mut Snarl<CanvasNode>,
    ) {
        let id = snarl[node].id.clone();
        if let Some(entry) = self.model.document.missing.nodes.get(&id) {
            let params = serde_json::to_string_pretty(&entry.params).unwrap_or_default();
            ui.label(format!(
                "This build has no node type `{}`.\nIts {} params and links are kept\nand saved back as they are.",
                entry.type_name,
                entry.params.len()
            ))
            .on_hover_text(params);
            return;
        }
        param_widgets(self.model, &id, ui, true);
    }

    fn final_node_rect(
        &mut self,
        node: NodeId,
        rect: Rect,
        _ui: &mut Ui,
        snarl: &mut Snarl<CanvasNode>,
    ) {
        self.model
            .ui
            .node_rects
            .insert(snarl[node].id.clone(), rect);
    }

    fn connect(&mut self, from: &OutPin, to: &InPin, snarl: &mut Snarl<CanvasNode>) {
        let (Some(a), Some(b)) = (
            self.model.out_port(snarl, from.id),
            self.model.in_port(snarl, to.id),
        ) else {
            return;
        };
        let _ = state::connect(self.model, snarl, &a, &b);
    }

    fn disconnect(&mut self, from: &OutPin, to: &InPin, snarl: &mut Snarl<CanvasNode>) {
        state::disconnect(self.model, snarl, from.id, to.id);
    }

    fn drop_outputs(&mut self, pin: &OutPin, snarl: &mut Snarl<CanvasNode>) {
        for to in pin.remotes.clone() {
            state::disconnect(self.model, snarl, pin.id, to);
        }
    }

    fn drop_inputs(&mut self, pin: &InPin, snarl: &mut Snarl<CanvasNode>) {
        for from in pin.remotes.clone() {
            state::disconnect(self.model, snarl, from, pin.id);
        }
    }

    fn has_graph_menu(&mut self, _pos: Pos2, _snarl: &mut Snarl<CanvasNode>) -> bool {
        true
    }

    fn show_graph_menu(&mut self, pos: Pos2, ui: &mut Ui, snarl: &mut Snarl<CanvasNode>) {
        ui.label("Add node");
        let key = ("".to_string(), "#menu_search".to_string());
        let mut query = self.model.ui.drafts.get(&key).cloned().unwrap_or_default();
        let field = ui.text_edit_singleline(&mut query);
        let enter = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        field.request_focus();
        self.model.ui.drafts.insert(key, query.clone());
        if let Some(t) = palette(ui, &self.model.registry, &query, enter, "menu") {
            let _ = state::add_node(self.model, snarl, &t, pos);
            ui.close();
        }
    }

    fn has_node_menu(&mut self, _node: &CanvasNode) -> bool {
        true
    }

    fn show_node_menu(
        &mut self,
        node: NodeId,
        _inputs: &[InPin],
        _outputs: &[OutPin],
        ui: &mut Ui,
        snarl: &mut Snarl<CanvasNode>,
    ) {
        let id = snarl[node].id.clone();
        param_inputs_menu(self.model, snarl, &id, ui);
        shown_params_menu(self.model, &id, ui);
        group_menu(self.model, snarl, &id, ui);
        let graph = &self.model.document.graph;
        if graph
            .node(&id)
            .is_some_and(|n| state::makes_mesh(&n.kind.decl))
        {
            let mut on = state::previews(graph, &id);
            if ui
                .checkbox(&mut on, "Preview in 3D")
                .on_hover_text(
                    "Show this node's meshes in the 3D view while another node is inspected",
                )
                .changed()
            {
                self.model.set_preview(&id, on);
            }
        }
        if ui.button("Delete").clicked() {
            let doc = &mut self.model.document;
            if doc.graph.remove_node(&id) || doc.missing.remove(&id) {
                snarl.remove_node(node);
                self.model.changed();
            }
            ui.close();
        }
    }

    fn draw_background(
        &mut self,
        background: Option<&egui_snarl::ui::BackgroundPattern>,
        viewport: &Rect,
        snarl_style: &egui_snarl::ui::SnarlStyle,
        style: &egui::Style,
        painter: &egui::Painter,
        _snarl: &Snarl<CanvasNode>,
    ) {
        if let Some(b) = background {
            b.draw(viewport, snarl_style, style, painter);
        }
        paint_groups(self.model, painter);
    }

    fn current_transform(
        &mut self,
        to_global: &mut egui::emath::TSTransform,
        snarl: &mut Snarl<CanvasNode>,
    ) {
        // Frame once every node has been laid out (its size is known).
        let sized = snarl
            .nodes()
            .all(|n| self.model.ui.node_rects.contains_key(&n.id));
        if self.model.ui.frame_request && sized {
            self.model.ui.frame_request = false;
            let whole = std::mem::take(&mut self.model.ui.frame_whole);
            if let Some(t) = frame_transform(self.model, snarl, whole) {
                *to_global = t;
            }
        }
        self.model.ui.to_global = *to_global;
    }
}

/// A pin of a placeholder (a node of an unknown type): the port name its kept link uses.
fn placeholder_pin(model: &Model, id: &str, i: usize, input: bool, ui: &mut Ui) -> PinInfo {
    if let Some(name) = model.document.missing.ports(id, input).get(i) {
        ui.label(RichText::new(name).weak());
    }
    PinInfo::circle()
        .with_fill(Color32::GRAY)
        .with_wire_color(Color32::GRAY)
}

/// A param's input pin (past the declared inputs): the param's name with a gear, its link type's
/// colour, and its declaration on hover.
fn param_pin(
    model: &Model,
    snarl: &Snarl<CanvasNode>,
    pin: &InPin,
    decl: &NodeDecl,
    ui: &mut Ui,
) -> PinInfo {
    let id = &snarl[pin.id.node].id;
    let pins = state::param_pins(&model.document.graph, id);
    let Some(p) = pins
        .get(pin.id.input - decl.inputs.len())
        .and_then(|name| decl.param_decl(name))
    else {
        return PinInfo::circle();
    };
    let ty = p.link_type().unwrap_or(PortType::Any);
    let unit = if p.unit.is_empty() {
        String::new()
    } else {
        format!(" [{}]", p.unit)
    };
    ui.label(RichText::new(format!("⚙ {}", p.name)).italics())
        .on_hover_text(format!(
            "param {}{unit}, driven by a {ty} link when one is there: {}",
            p.name, p.doc
        ));
    let c = type_color(ty);
    PinInfo::circle().with_fill(c).with_wire_color(c)
}

/// The node menu's list of the params that may be promoted to input pins, each a checkbox.
fn param_inputs_menu(model: &mut Model, snarl: &mut Snarl<CanvasNode>, id: &str, ui: &mut Ui) {
    let Some(decl) = model.document.graph.node(id).map(|n| n.kind.decl.clone()) else {
        return;
    };
    let linkable: Vec<&ParamDecl> = decl
        .params
        .iter()
        .filter(|p| p.link_type().is_some())
        .collect();
    if linkable.is_empty() {
        return;
    }
    ui.menu_button("Param inputs", |ui| {
        for p in linkable {
            let linked = model.document.graph.param_linked(id, p.name);
            let mut on = linked.is_some() || model.is_promoted(id, p.name);
            let text = match &linked {
                Some(from) => format!("{} (from {from})", p.name),
                None => p.name.to_string(),
            };
            if ui.checkbox(&mut on, text).changed() {
                state::set_promoted(model, snarl, id, p.name, on);
            }
        }
    });
    ui.separator();
}

/// Behind the nodes, each group's frame around its members (as they were last drawn) with its
/// title above them.
fn paint_groups(model: &Model, painter: &egui::Painter) {
    for g in state::groups(&model.document.graph) {
        let Some(bounds) = g
            .members
            .iter()
            .filter_map(|id| model.ui.node_rects.get(id))
            .copied()
            .reduce(|a, b| a.union(b))
        else {
            continue;
        };
        let [r, gr, b] = g.colour;
        let frame = bounds.expand(12.0).with_min_y(bounds.top() - 34.0);
        painter.rect_filled(frame, 8.0, Color32::from_rgba_unmultiplied(r, gr, b, 36));
        painter.rect_stroke(
            frame,
            8.0,
            egui::Stroke::new(1.5, Color32::from_rgb(r, gr, b)),
            egui::StrokeKind::Inside,
        );
        painter.text(
            frame.left_top() + egui::vec2(10.0, 6.0),
            egui::Align2::LEFT_TOP,
            &g.title,
            egui::FontId::proportional(16.0),
            Color32::from_rgb(r, gr, b).gamma_multiply(1.4),
        );
    }
}

/// The node menu's group entry: a title and colour swatches that put the selected nodes (with
/// this one) or this node's group into a group, and taking them out again.
fn group_menu(model: &mut Model, snarl: &Snarl<CanvasNode>, id: &str, ui: &mut Ui) {
    let graph = &model.document.graph;
    let current = state::group_of(graph, id);
    let mut targets: Vec<String> =
        egui_snarl::ui::get_selected_nodes(egui::Id::new(super::app::SNARL_ID), ui.ctx())
            .into_iter()
            .filter_map(|n| snarl.get_node(n).map(|c| c.id.clone()))
            .collect();
    if let Some(g) = &current {
        targets.extend(
            state::groups(graph)
                .into_iter()
                .filter(|x| x.title == g.title)
                .flat_map(|x| x.members),
        );
    }
    targets.push(id.to_string());
    targets.sort();
    targets.dedup();
    let key = (id.to_string(), "#group".to_string());
    ui.menu_button("Group", |ui| {
        let mut title = model
            .ui
            .drafts
            .get(&key)
            .cloned()
            .unwrap_or_else(|| current.as_ref().map_or("Group".into(), |g| g.title.clone()));
        ui.horizontal(|ui| {
            ui.label("title");
            if ui.text_edit_singleline(&mut title).changed() {
                model.ui.drafts.insert(key.clone(), title.clone());
            }
        });
        ui.label(format!(
            "{} node(s); pick a colour to group them:",
            targets.len()
        ));
        let mut chosen = None;
        ui.horizontal(|ui| {
            for c in state::GROUP_COLOURS {
                let swatch = egui::Button::new("   ").fill(Color32::from_rgb(c[0], c[1], c[2]));
                if ui.add(swatch).clicked() {
                    chosen = Some(c);
                }
            }
        });
        let title = title.trim().to_string();
        if let (Some(colour), false) = (chosen, title.is_empty()) {
            model.ui.drafts.remove(&key);
            let group = state::Group {
                title,
                colour,
                members: vec![],
            };
            model.set_group(&targets, Some(&group));
            ui.close();
        }
        if let Some(g) = &current {
            if ui.button("Take this node out of the group").clicked() {
                model.set_group(&[id.to_string()], None);
                ui.close();
            }
            if ui.button(format!("Ungroup `{}`", g.title)).clicked() {
                model.set_group(&targets, None);
                ui.close();
            }
        }
    });
}

/// The node menu's list of params to show on the node itself (the rest are in the inspector).
fn shown_params_menu(model: &mut Model, id: &str, ui: &mut Ui) {
    let Some(decl) = model.document.graph.node(id).map(|n| n.kind.decl.clone()) else {
        return;
    };
    let choosable: Vec<&ParamDecl> = decl
        .params
        .iter()
        .filter(|p| !p.canvas && !matches!(p.kind, ParamKind::Graph))
        .collect();
    if choosable.is_empty() {
        return;
    }
    ui.menu_button("Show on canvas", |ui| {
        for p in choosable {
            let mut on = on_canvas(model, id, p);
            if ui.checkbox(&mut on, p.name).changed() {
                model.set_view_name(id, "shown", p.name, on);
            }
        }
    });
}

/// The smallest zoom the canvas frames to: its 13 px text is then about 10 px, still readable.
pub const READABLE_ZOOM: f32 = 0.75;

/// The transform that shows every node inside the canvas, or, when that would make the text
/// unreadable, its top left at [`READABLE_ZOOM`].
fn frame_transform(
    model: &Model,
    snarl: &Snarl<CanvasNode>,
    whole: bool,
) -> Option<egui::emath::TSTransform> {
    let mut bbox = Rect::NOTHING;
    for (pos, node) in snarl.nodes_pos() {
        let r = model
            .ui
            .node_rects
            .get(&node.id)
            .map(|r| Rect::from_min_size(pos, r.size()))
            .unwrap_or_else(|| Rect::from_min_size(pos, egui::vec2(220.0, 140.0)));
        bbox = bbox.union(r);
    }
    if !bbox.is_positive() {
        return None;
    }
    let view = model.ui.canvas_rect.shrink(20.0);
    let fit = (view.width() / bbox.width()).min(view.height() / bbox.height());
    let scale = fit.clamp(if whole { 0.1 } else { READABLE_ZOOM }, 1.5);
    // A graph too large to read whole starts at its sources (top left); the rest is a pan away.
    let translation = if scale > fit {
        view.min.to_vec2() - bbox.min.to_vec2() * scale
    } else {
        view.center().to_vec2() - bbox.center().to_vec2() * scale
    };
    Some(egui::emath::TSTransform::new(translation, scale))
}

/// The node types matching `query` (case-insensitive), best first: the name equal to it, then
/// names starting with it, names containing it, categories containing it, and last the
/// descriptions that mention it; alphabetical within each rank. Empty query: none.
pub fn palette_matches<'r>(
    registry: &'r heliform_graph::Registry,
    query: &str,
) -> Vec<&'r NodeDecl> {
    let q = query.trim().to_lowercase();
    if q.is_empty() {
        return vec![];
    }
    let rank = |d: &NodeDecl| {
        let name = d.type_name.to_lowercase();
        if name == q {
            Some(0)
        } else if name.starts_with(&q) {
            Some(1)
        } else if name.contains(&q) {
            Some(2)
        } else if d.category.to_lowercase().contains(&q) {
            Some(3)
        } else if d.doc.to_lowercase().contains(&q) {
            Some(4)
        } else {
            None
        }
    };
    let mut found: Vec<(u8, &NodeDecl)> = registry
        .kinds()
        .filter_map(|k| rank(&k.decl).map(|r| (r, &*k.decl)))
        .collect();
    found.sort_by(|a, b| (a.0, a.1.type_name).cmp(&(b.0, b.1.type_name)));
    found.into_iter().map(|(_, d)| d).collect()
}

/// The palette: every node type by category, or with a query the matches best first (the top
/// one marked: `enter` adds it). Returns the type to add.
pub fn palette(
    ui: &mut Ui,
    registry: &heliform_graph::Registry,
    query: &str,
    enter: bool,
    salt: &str,
) -> Option<String> {
    let mut chosen = None;
    if !query.trim().is_empty() {
        let matches = palette_matches(registry, query);
        if matches.is_empty() {
            ui.weak("no node type matches");
        }
        for (i, d) in matches.iter().enumerate() {
            let button = egui::Button::new(d.type_name).selected(i == 0);
            let hover = if i == 0 {
                format!("{} (Enter adds it)", d.doc)
            } else {
                d.doc.to_string()
            };
            if ui.add(button).on_hover_text(hover).clicked() {
                chosen = Some(d.type_name.to_string());
            }
        }
        if enter && chosen.is_none() {
            chosen = matches.first().map(|d| d.type_name.to_string());
        }
        return chosen;
    }
    let mut by_cat: std::collections::BTreeMap<&str, Vec<&NodeDecl>> = Default::default();
    for k in registry.kinds() {
        by_cat.entry(k.decl.category).or_default().push(&k.decl);
    }
    for (cat, decls) in by_cat {
        egui::CollapsingHeader::new(cat)
            .id_salt((salt, cat))
            .default_open(true)
            .show(ui, |ui| {
                for d in decls {
                    if ui.button(d.type_name).on_hover_text(d.doc).clicked() {
                        chosen = Some(d.type_name.to_string());
                    }
                }
            });
    }
    chosen
}

fn numbers_text(v: &Json) -> String {
    v.as_array()
        .map(|xs| {
            xs.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_default()
}

/// One widget per declared param of node `id`.
/// The param widgets of node `id`: every param in the inspector, and on the canvas only those
/// [`on_canvas`] shows.
pub fn param_widgets(model: &mut Model, id: &str, ui: &mut Ui, canvas: bool) {
    let Some(n) = model.document.graph.node(id) else {
        return;
    };
    let decl = n.kind.decl.clone();
    let params = n.params().clone();
    ui.vertical(|ui| {
        ui.set_max_width(260.0);
        for p in &decl.params {
            if canvas && !on_canvas(model, id, p) {
                continue;
            }
            if let Some(from) = model.document.graph.param_linked(id, p.name) {
                ui.label(RichText::new(format!("{} ← {from}", p.name)).italics())
                    .on_hover_text("driven by the link: remove it to edit the param here");
                continue;
            }
            let current = params.get(p.name).cloned().unwrap_or(Json::Null);
            ui.push_id(p.name, |ui| param_widget(model, id, p, &current, ui));
            if let Some(err) = model
                .ui
                .param_errors
                .get(&(id.to_string(), p.name.to_string()))
            {
                ui.label(
                    RichText::new(err)
                        .color(Color32::from_rgb(230, 90, 80))
                        .small(),
                );
            }
        }
    });
}

/// Whether param `p` of node `id` shows on the canvas: declared so (a Number's value), an
/// embedded graph (its button), or chosen by the designer (the node's `view` entry's `"shown"`);
/// every other param is edited in the inspector, so nodes stay small.
pub fn on_canvas(model: &Model, id: &str, p: &ParamDecl) -> bool {
    state::shows_on_canvas(&model.document.graph, id, p)
}

fn label(ui: &mut Ui, p: &ParamDecl) {
    let r = ui.label(p.name);
    if !p.doc.is_empty() {
        r.on_hover_text(p.doc);
    }
}

/// A number param's slider is logarithmic when its range spans more than this ratio.
const WIDE_RANGE_RATIO: f64 = 1e3;

/// A range over many decades (a stiffness from 1 to 1e9) is logarithmic, so a few pixels change
/// the value by a fraction, not by millions.
fn is_wide([lo, hi]: [f64; 2]) -> bool {
    lo >= 0.0 && hi > WIDE_RANGE_RATIO * lo.max(1.0)
}

/// The range the slider of param `p` on node `id` spans: the designer's own domain from the
/// node's `view` entry (`"sliders": {"weight": [0, 2]}`), else the declaration's design range.
/// `None` for a number with no bounds and no design range (a plain number box).
pub fn slider_domain(model: &Model, id: &str, p: &ParamDecl) -> Option<[f64; 2]> {
    let own = model
        .document
        .graph
        .view()
        .get(id)
        .and_then(|v| v.get("sliders")?.get(p.name)?.as_array().cloned())
        .and_then(|a| Some([a.first()?.as_f64()?, a.get(1)?.as_f64()?]))
        .filter(|[lo, hi]| lo < hi);
    if own.is_some() {
        return own;
    }
    let bounded = match p.kind {
        ParamKind::Number { min, max } => min.is_some() && max.is_some(),
        ParamKind::Integer { min, max } => min.is_some() && max.is_some(),
        _ => false,
    };
    if bounded || p.slider.is_some() {
        p.slider_range()
    } else {
        None
    }
}

/// The slider's context menu: its domain (Grasshopper's slider domain), kept in the node's
/// `view` entry, so it is saved with the layout and undone like a move.
fn domain_menu(model: &mut Model, id: &str, p: &ParamDecl, domain: [f64; 2], r: &egui::Response) {
    r.context_menu(|ui| {
        ui.label(format!("slider domain of `{}`", p.name));
        let mut d = domain;
        let mut edited = false;
        ui.horizontal(|ui| {
            ui.label("from");
            edited |= ui
                .add(egui::DragValue::new(&mut d[0]).speed(0.01))
                .changed();
            ui.label("to");
            edited |= ui
                .add(egui::DragValue::new(&mut d[1]).speed(0.01))
                .changed();
        });
        if edited && d[0] < d[1] {
            model.set_slider_domain(id, p.name, Some(d));
        }
        if ui.button("declared range").clicked() {
            model.set_slider_domain(id, p.name, None);
            ui.close();
        }
    });
}

fn param_widget(model: &mut Model, id: &str, p: &ParamDecl, current: &Json, ui: &mut Ui) {
    let unit = if p.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", p.unit)
    };
    let mut commit: Option<Json> = None;
    match &p.kind {
        ParamKind::Number { min, max } => {
            let mut v = current.as_f64().unwrap_or(0.0);
            ui.horizontal(|ui| {
                label(ui, p);
                // Four significant digits, so 1e-6 does not show as 0.000.
                let digits = |x: f64, _: std::ops::RangeInclusive<usize>| significant_digits(x, 4);
                // Typed entry takes what Rust reads as a number (`1e-6` included).
                let parse = |text: &str| text.trim().parse::<f64>().ok();
                let changed = match slider_domain(model, id, p) {
                    Some(domain) => {
                        let slider = egui::Slider::new(&mut v, domain[0]..=domain[1])
                            .suffix(&unit)
                            .logarithmic(is_wide(domain))
                            .clamping(egui::SliderClamping::Never)
                            .custom_formatter(digits)
                            .custom_parser(parse);
                        let r = ui.add(slider);
                        domain_menu(model, id, p, domain, &r);
                        r.changed()
                    }
                    None => {
                        let mut dv = egui::DragValue::new(&mut v)
                            .suffix(&unit)
                            .speed(0.1)
                            .custom_formatter(digits)
                            .custom_parser(parse);
                        if let Some(lo) = min {
                            dv = dv.range(*lo..=f64::MAX);
                        }
                        if let Some(hi) = max {
                            dv = dv.range(f64::MIN..=*hi);
                        }
                        ui.add(dv).changed()
                    }
                };
                if changed {
                    commit = Some(json!(v));
                }
            });
        }
        ParamKind::Integer { min, max } => {
            let mut v = current.as_i64().unwrap_or(0);
            ui.horizontal(|ui| {
                label(ui, p);
                let changed = match slider_domain(model, id, p) {
                    Some(domain) => {
                        let slider = egui::Slider::new(&mut v, domain[0] as i64..=domain[1] as i64)
                            .suffix(&unit)
                            .logarithmic(is_wide(domain))
                            .clamping(egui::SliderClamping::Never);
                        let r = ui.add(slider);
                        domain_menu(model, id, p, domain, &r);
                        r.changed()
                    }
                    None => ui
                        .add(
                            egui::DragValue::new(&mut v)
                                .suffix(&unit)
                                .range(min.unwrap_or(i64::MIN)..=max.unwrap_or(i64::MAX)),
                        )
                        .changed(),
                };
                if changed {
                    commit = Some(json!(v));
                }
            });
        }
        ParamKind::Bool => {
            let mut v = current.as_bool().unwrap_or(false);
            if ui.checkbox(&mut v, p.name).on_hover_text(p.doc).changed() {
                commit = Some(json!(v));
            }
        }
        ParamKind::Choice { choices } => {
            let cur = current.as_str().unwrap_or("").to_string();
            ui.horizontal(|ui| {
                label(ui, p);
                egui::ComboBox::from_id_salt((id, p.name))
                    .selected_text(&cur)
                    .show_ui(ui, |ui| {
                        for c in *choices {
                            if ui.selectable_label(cur == *c, *c).clicked() && cur != *c {
                                commit = Some(json!(c));
                            }
                        }
                    });
            });
        }
        ParamKind::Text | ParamKind::Path { .. } | ParamKind::Numbers => {
            let shown = match &p.kind {
                ParamKind::Numbers => numbers_text(current),
                _ => current.as_str().unwrap_or("").to_string(),
            };
            let key = (id.to_string(), p.name.to_string());
            let mut text = model.ui.drafts.get(&key).cloned().unwrap_or(shown.clone());
            ui.horizontal(|ui| {
                label(ui, p);
                // Free text may run over lines (a Note's); paths and number lists are one line.
                let edit = match p.kind {
                    ParamKind::Text => egui::TextEdit::multiline(&mut text)
                        .desired_rows(shown.lines().count().clamp(1, 12))
                        .desired_width(220.0),
                    _ => egui::TextEdit::singleline(&mut text).desired_width(150.0),
                };
                let r = ui.add(edit.hint_text(if matches!(p.kind, ParamKind::Numbers) {
                    "1, 2.5, 3"
                } else {
                    ""
                }));
                if !unit.is_empty() {
                    ui.label(unit.trim());
                }
                if r.changed() {
                    model.ui.drafts.insert(key.clone(), text.clone());
                }
                if r.lost_focus() {
                    model.ui.drafts.remove(&key);
                    if text != shown {
                        commit = Some(match &p.kind {
                            ParamKind::Numbers => {
                                match text
                                    .split([',', ' ', ';'])
                                    .filter(|s| !s.trim().is_empty())
                                    .map(|s| s.trim().parse::<f64>().map(Json::from))
                                    .collect::<Result<Vec<_>, _>>()
                                {
                                    Ok(xs) => Json::Array(xs),
                                    Err(_) => Json::String(text.clone()),
                                }
                            }
                            _ => Json::String(text.clone()),
                        });
                    }
                }
            });
        }
        ParamKind::Graph => {
            let nodes = current
                .get("nodes")
                .and_then(Json::as_object)
                .map_or(0, |n| n.len());
            label(ui, p);
            let r = ui.button(format!("Open body ({nodes} nodes) ›"));
            if r.on_hover_text("Edit the embedded graph on its own canvas; the breadcrumb above the canvas leads back").clicked() {
                model.ui.open_body = Some((id.to_string(), p.name.to_string()));
            }
        }
        ParamKind::Json => {
            let shown = serde_json::to_string_pretty(current).unwrap_or_default();
            let key = (id.to_string(), p.name.to_string());
            let mut text = model.ui.drafts.get(&key).cloned().unwrap_or(shown.clone());
            label(ui, p);
            let r = ui.add(
                egui::TextEdit::multiline(&mut text)
                    .code_editor()
                    .desired_rows(3)
                    .desired_width(240.0),
            );
            if r.changed() {
                model.ui.drafts.insert(key.clone(), text.clone());
            }
            let parsed = serde_json::from_str::<Json>(&text);
            if let Err(e) = &parsed {
                ui.label(
                    RichText::new(format!("not valid JSON: {e}"))
                        .color(Color32::from_rgb(230, 90, 80))
                        .small(),
                );
            }
            if r.lost_focus() {
                match parsed {
                    Ok(v) => {
                        model.ui.drafts.remove(&key);
                        if &v != current {
                            commit = Some(v);
                        }
                    }
                    Err(e) => model.error(format!("`{id}.{}`: not valid JSON: {e}", p.name)),
                }
            }
        }
    }
    if let Some(v) = commit {
        let _ = model.set_param(id, p.name, Some(v));
    }
}
