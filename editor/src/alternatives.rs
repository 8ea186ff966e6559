//! The Loop's alternatives as a parallel-coordinates plot, and the mesh of a chosen alternative.
//!
//! [`PlotTable`] puts the Loop's typed alternatives table on the plot's axes; [`layout`] turns a table and the brushes into
//! positioned, coloured polylines (a pure function, so tests check it without a window); [`show`]
//! paints that layout and turns drags on an axis into brushes and clicks on a line into a
//! selection. The Loop keeps only the best run's mesh, so [`AlternativeMesh`] re-evaluates the Loop's body
//! with the chosen run's variable value through the Loop's own [`LoopBody::run`], on a thread of
//! its own (one evaluator shared across choices, so the loop-invariant nodes compute once).

use std::path::PathBuf;
use std::sync::mpsc::{channel, Receiver};
use std::sync::{Arc, Mutex};

use egui::{Color32, Pos2, Rect, Sense, Stroke, Ui, Vec2};
use heliform_graph::{Evaluator, PortRef, Registry, Request, Session, Value};
use heliform_nodes::design::alternatives::{position_on_axis, AlternativesTable};
use heliform_nodes::design::optimization::{OptimizationTable, Row as OptRow};
use heliform_nodes::design::LoopBody;
use heliform_nodes::kernels::geometry::mesh::Mesh;
use serde_json::Value as Json;

/// One run of the loop.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub run: usize,
    /// The loop variable's value for this run.
    pub variable: Json,
    /// One value per axis.
    pub values: Vec<f64>,
    pub base: bool,
    pub best: bool,
}

/// The 2-D scatter of an Optimize search's first two objectives: feasible and infeasible runs,
/// and the Pareto front joined in the order of the first objective. `None` with fewer than two
/// objectives.
pub struct Scatter {
    pub x: String,
    pub y: String,
    pub feasible: Vec<[f64; 2]>,
    pub infeasible: Vec<[f64; 2]>,
    pub front: Vec<[f64; 2]>,
}

impl Scatter {
    pub fn new(t: &OptimizationTable) -> Option<Scatter> {
        if t.objectives.len() < 2 {
            return None;
        }
        let point = |r: &OptRow| [r.objectives[0], r.objectives[1]];
        let (feasible, infeasible): (Vec<&OptRow>, Vec<&OptRow>) =
            t.rows.iter().partition(|r| r.feasible);
        let mut front: Vec<[f64; 2]> = t.rows.iter().filter(|r| r.pareto).map(point).collect();
        front.sort_by(|a, b| a[0].total_cmp(&b[0]));
        Some(Scatter {
            x: t.objectives[0].clone(),
            y: t.objectives[1].clone(),
            feasible: feasible.into_iter().map(point).collect(),
            infeasible: infeasible.into_iter().map(point).collect(),
            front,
        })
    }
}

/// The Loop's alternatives table as the plot draws it: the table's numeric axes (the loop
/// variable, then every metric that is a number in every run), one row of values per run.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotTable {
    pub variable: String,
    pub axes: Vec<String>,
    pub rows: Vec<Row>,
    /// Per axis, smallest and largest value.
    pub ranges: Vec<(f64, f64)>,
}

impl PlotTable {
    /// The rows of `table` on its numeric axes; `None` when it has no runs.
    pub fn new(table: &AlternativesTable) -> Option<PlotTable> {
        if table.runs.is_empty() {
            return None;
        }
        let axes = table.axes();
        let rows = table
            .runs
            .iter()
            .enumerate()
            .map(|(i, r)| Row {
                run: r.run,
                variable: r.variable.clone(),
                values: axes.columns.iter().map(|c| c[i]).collect(),
                base: r.base_case,
                best: r.best,
            })
            .collect();
        Some(PlotTable {
            variable: table.variable.clone(),
            axes: axes.names,
            rows,
            ranges: axes.ranges,
        })
    }

    /// An Optimize search on the plot's axes: the variables that are numbers in every run (a
    /// choice is not an axis), then the objectives and the constraints' outputs; the baseline is
    /// the base case and the Pareto set the best runs. `None` without runs.
    pub fn from_optimization(t: &OptimizationTable) -> Option<PlotTable> {
        if t.rows.is_empty() {
            return None;
        }
        let all: Vec<&OptRow> = std::iter::once(&t.baseline).chain(&t.rows).collect();
        let mut axes: Vec<(String, Vec<f64>)> = vec![];
        for (k, name) in t.variables.iter().enumerate() {
            let column: Option<Vec<f64>> = all
                .iter()
                .map(|r| r.variables.get(k).and_then(Json::as_f64))
                .collect();
            if let Some(c) = column {
                axes.push((name.clone(), c));
            }
        }
        for (k, name) in t.objectives.iter().enumerate() {
            axes.push((name.clone(), all.iter().map(|r| r.objectives[k]).collect()));
        }
        for (k, name) in t.constraints.iter().enumerate() {
            axes.push((name.clone(), all.iter().map(|r| r.constraints[k]).collect()));
        }
        let rows = all
            .iter()
            .enumerate()
            .map(|(i, r)| Row {
                run: r.index,
                variable: Json::Array(r.variables.clone()),
                values: axes.iter().map(|(_, c)| c[i]).collect(),
                base: i == 0,
                best: i > 0 && r.pareto,
            })
            .collect();
        let ranges = axes
            .iter()
            .map(|(_, c)| {
                c.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(*v), hi.max(*v))
                    })
            })
            .collect();
        Some(PlotTable {
            variable: "variables".into(),
            axes: axes.into_iter().map(|(n, _)| n).collect(),
            rows,
            ranges,
        })
    }

    /// Whether row `i` lies inside every brush.
    pub fn passes(&self, i: usize, brush: &[Option<(f64, f64)>]) -> bool {
        self.rows[i]
            .values
            .iter()
            .zip(brush)
            .all(|(v, b)| b.is_none_or(|(lo, hi)| *v >= lo && *v <= hi))
    }
}

/// How a line is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Outside a brush.
    Filtered,
    Alternative,
    Best,
    Selected,
    Base,
}

impl Kind {
    pub fn style(self) -> (Color32, f32) {
        // The paper's Figure 8: base case blue, alternatives red, the best one stronger.
        match self {
            Kind::Filtered => (Color32::from_gray(90), 1.0),
            Kind::Alternative => (Color32::from_rgb(244, 130, 130), 1.5),
            Kind::Best => (Color32::from_rgb(214, 39, 40), 3.0),
            Kind::Selected => (Color32::from_rgb(255, 200, 40), 3.0),
            Kind::Base => (Color32::from_rgb(60, 120, 230), 3.0),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    pub row: usize,
    pub kind: Kind,
    pub points: Vec<Pos2>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    pub axis_x: Vec<f32>,
    pub top: f32,
    pub bottom: f32,
    /// Back to front: filtered lines first, the base case last.
    pub lines: Vec<Line>,
}

impl Layout {
    /// Screen y of `v` on axis `k`.
    pub fn y(&self, table: &PlotTable, k: usize, v: f64) -> f32 {
        let t = position_on_axis(table.ranges[k], v);
        self.bottom - t as f32 * (self.bottom - self.top)
    }

    /// The value on axis `k` at screen height `y` (clamped to the axis).
    pub fn value(&self, table: &PlotTable, k: usize, y: f32) -> f64 {
        let (lo, hi) = table.ranges[k];
        let t = ((self.bottom - y) / (self.bottom - self.top).max(1.0)).clamp(0.0, 1.0) as f64;
        lo + t * (hi - lo)
    }

    /// The axis within `tol` pixels of `x`.
    pub fn axis_near(&self, x: f32, tol: f32) -> Option<usize> {
        self.axis_x
            .iter()
            .enumerate()
            .map(|(k, ax)| (k, (ax - x).abs()))
            .filter(|(_, d)| *d <= tol)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(k, _)| k)
    }

    /// The row of the unfiltered line nearest to `p`, if within `tol` pixels.
    pub fn pick(&self, p: Pos2, tol: f32) -> Option<usize> {
        self.lines
            .iter()
            .filter(|l| l.kind != Kind::Filtered)
            .map(|l| {
                let d = l
                    .points
                    .windows(2)
                    .map(|s| segment_distance(p, s[0], s[1]))
                    .fold(f32::INFINITY, f32::min);
                (l.row, d)
            })
            .filter(|(_, d)| *d <= tol)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(r, _)| r)
    }
}

fn segment_distance(p: Pos2, a: Pos2, b: Pos2) -> f32 {
    let ab = b - a;
    let t = if ab.length_sq() > 0.0 {
        ((p - a).dot(ab) / ab.length_sq()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t - p).length()
}

/// Margins inside the plot rectangle: room for the axis names above and the ranges below.
const TOP: f32 = 46.0;
const BOTTOM: f32 = 22.0;
const SIDE: f32 = 40.0;

/// Where every line goes in `rect`, given the brushes and the selected row.
pub fn layout(
    table: &PlotTable,
    brush: &[Option<(f64, f64)>],
    selected: Option<usize>,
    rect: Rect,
) -> Layout {
    let n = table.axes.len();
    let (left, right) = (rect.left() + SIDE, rect.right() - SIDE);
    let axis_x: Vec<f32> = (0..n)
        .map(|k| {
            if n < 2 {
                (left + right) / 2.0
            } else {
                left + k as f32 * (right - left) / (n - 1) as f32
            }
        })
        .collect();
    let mut lay = Layout {
        axis_x,
        top: rect.top() + TOP,
        bottom: rect.bottom() - BOTTOM,
        lines: vec![],
    };
    let mut lines: Vec<Line> = (0..table.rows.len())
        .map(|i| {
            let r = &table.rows[i];
            let kind = if !table.passes(i, brush) {
                Kind::Filtered
            } else if Some(i) == selected {
                Kind::Selected
            } else if r.base {
                Kind::Base
            } else if r.best {
                Kind::Best
            } else {
                Kind::Alternative
            };
            let points = (0..n)
                .map(|k| Pos2::new(lay.axis_x[k], lay.y(table, k, r.values[k])))
                .collect();
            Line {
                row: i,
                kind,
                points,
            }
        })
        .collect();
    let depth = |k: Kind| match k {
        Kind::Filtered => 0,
        Kind::Alternative => 1,
        Kind::Best => 2,
        Kind::Base => 3,
        Kind::Selected => 4,
    };
    lines.sort_by_key(|l| (depth(l.kind), l.row));
    lay.lines = lines;
    lay
}

/// Brushes, the drag in progress and the selected row of one plot.
#[derive(Clone, Debug, Default)]
pub struct PlotState {
    /// Per axis, the kept range in data units.
    pub brush: Vec<Option<(f64, f64)>>,
    /// Axis and starting value of a brush being dragged.
    drag: Option<(usize, f64)>,
    pub selected: Option<usize>,
    /// The table these belong to; a different table resets them.
    table: Option<PlotTable>,
}

impl PlotState {
    fn reset_for(&mut self, table: &PlotTable) {
        if self.table.as_ref() != Some(table) {
            // Brushes set before the first table (or kept from one with the same axes) stay.
            let same_axes = self
                .table
                .as_ref()
                .map_or(self.brush.len() == table.axes.len(), |t| {
                    t.axes == table.axes
                });
            if !same_axes {
                self.brush = vec![None; table.axes.len()];
            }
            self.selected = self.selected.filter(|&s| s < table.rows.len());
            self.drag = None;
            self.table = Some(table.clone());
        }
    }
}

/// Paints the plot; returns the row clicked this frame.
pub fn show(ui: &mut Ui, table: &PlotTable, state: &mut PlotState, height: f32) -> Option<usize> {
    state.reset_for(table);
    let size = Vec2::new(ui.available_width().max(200.0), height);
    let (rect, resp) = ui.allocate_exact_size(size, Sense::click_and_drag());
    let lay = layout(table, &state.brush, state.selected, rect);
    let mut clicked = None;
    // A drag that starts on an axis brushes it; a click on a line selects its run; a click on an
    // axis away from any line clears that axis's brush; a double click clears every brush.
    if resp.drag_started() {
        // From where the button went down: egui reports a drag only after the pointer has moved.
        let origin = ui.input(|i| i.pointer.press_origin());
        if let Some(p) = origin.or(resp.interact_pointer_pos()) {
            if let Some(k) = lay.axis_near(p.x, 12.0) {
                state.drag = Some((k, lay.value(table, k, p.y)));
            }
        }
    }
    if let (Some((k, start)), Some(p)) = (state.drag, resp.interact_pointer_pos()) {
        if resp.dragged() || resp.drag_stopped() {
            let v = lay.value(table, k, p.y);
            state.brush[k] = Some((start.min(v), start.max(v)));
        }
        if resp.drag_stopped() {
            state.drag = None;
        }
    }
    if resp.double_clicked() {
        state.brush.iter_mut().for_each(|b| *b = None);
    } else if resp.clicked() {
        if let Some(p) = resp.interact_pointer_pos() {
            if let Some(row) = lay.pick(p, 6.0) {
                state.selected = Some(row);
                clicked = Some(row);
            } else if let Some(k) = lay.axis_near(p.x, 12.0) {
                state.brush[k] = None;
            }
        }
    }
    // The brushes may have changed: paint what they say now.
    let lay = layout(table, &state.brush, state.selected, rect);
    paint(ui, table, &state.brush, &lay, rect);
    clicked
}

fn paint(ui: &Ui, table: &PlotTable, brush: &[Option<(f64, f64)>], lay: &Layout, rect: Rect) {
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 0.0, Color32::from_gray(24));
    let text = Color32::from_gray(220);
    let small = egui::FontId::proportional(10.0);
    for l in &lay.lines {
        let (c, w) = l.kind.style();
        painter.add(egui::Shape::line(l.points.clone(), Stroke::new(w, c)));
    }
    for (k, name) in table.axes.iter().enumerate() {
        let x = lay.axis_x[k];
        painter.line_segment(
            [Pos2::new(x, lay.top), Pos2::new(x, lay.bottom)],
            Stroke::new(1.0, text),
        );
        if let Some((lo, hi)) = brush.get(k).copied().flatten() {
            let r =
                Rect::from_x_y_ranges(x - 5.0..=x + 5.0, lay.y(table, k, hi)..=lay.y(table, k, lo));
            painter.rect_filled(r, 2.0, Color32::from_rgba_unmultiplied(255, 255, 255, 60));
            painter.rect_stroke(
                r,
                2.0,
                Stroke::new(1.0, Color32::WHITE),
                egui::StrokeKind::Outside,
            );
        }
        // Long port names: the node id on one line, the port under it.
        let (node, port) = PortRef::split(name).unwrap_or(("", name));
        painter.text(
            Pos2::new(x, rect.top() + 2.0),
            egui::Align2::CENTER_TOP,
            node,
            small.clone(),
            text,
        );
        painter.text(
            Pos2::new(x, rect.top() + 14.0),
            egui::Align2::CENTER_TOP,
            port,
            small.clone(),
            text,
        );
        let (lo, hi) = table.ranges[k];
        painter.text(
            Pos2::new(x, lay.top - 1.0),
            egui::Align2::CENTER_BOTTOM,
            short(hi),
            small.clone(),
            Color32::from_gray(160),
        );
        painter.text(
            Pos2::new(x, lay.bottom + 2.0),
            egui::Align2::CENTER_TOP,
            short(lo),
            small.clone(),
            Color32::from_gray(160),
        );
    }
}

/// A number in at most about six characters.
pub fn short(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-2..1e5).contains(&a) {
        format!("{v:.2e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.3}")
    }
}

/// What the Loop needs to rerun one alternative: its body, variable and mesh port.
#[derive(Clone, Debug, PartialEq)]
pub struct Rerun {
    pub body: Json,
    pub variable: String,
    pub mesh_port: String,
    pub value: Json,
    pub graph_dir: PathBuf,
}

type MeshResult = Result<(Arc<Mesh>, u128), String>;

/// The mesh of a chosen alternative, computed off the UI thread.
#[derive(Default)]
pub struct AlternativeMesh {
    evaluator: Arc<Mutex<Evaluator>>,
    /// The body the evaluator's cache belongs to.
    body: Option<Json>,
    want: Option<Rerun>,
    rx: Option<Receiver<(Rerun, MeshResult)>>,
    pub result: Option<(Rerun, MeshResult)>,
}

impl AlternativeMesh {
    /// Asks for the mesh of `job` (nothing new when it is the one already asked for).
    pub fn request(&mut self, job: Rerun, registry: Arc<Registry>, ctx: &egui::Context) {
        if self.want.as_ref() == Some(&job) {
            return;
        }
        if self.body.as_ref() != Some(&job.body) {
            // Another body: a cache of the old one would only hold memory.
            self.evaluator = Default::default();
            self.body = Some(job.body.clone());
        }
        self.want = Some(job.clone());
        let (tx, rx) = channel();
        self.rx = Some(rx);
        let evaluator = self.evaluator.clone();
        let ctx = ctx.clone();
        std::thread::spawn(move || {
            let r = rerun(&job, registry, &evaluator);
            let _ = tx.send((job, r));
            ctx.request_repaint();
        });
    }

    /// True while the newest request has no result yet.
    pub fn busy(&mut self) -> bool {
        if let Some(rx) = &self.rx {
            if let Ok((job, r)) = rx.try_recv() {
                if self.want.as_ref() == Some(&job) {
                    self.result = Some((job, r));
                    self.rx = None;
                }
            }
        }
        self.rx.is_some()
    }

    /// The mesh for `job`, once computed.
    pub fn mesh_for(&self, job: &Rerun) -> Option<&MeshResult> {
        self.result
            .as_ref()
            .filter(|(j, _)| j == job)
            .map(|(_, r)| r)
    }
}

fn rerun(job: &Rerun, registry: Arc<Registry>, evaluator: &Mutex<Evaluator>) -> MeshResult {
    let mut body = LoopBody::new(&job.body, &job.variable, &registry).map_err(|e| e.to_string())?;
    let request =
        Request::outputs(body.graph(), [job.mesh_port.as_str()]).map_err(|e| e.to_string())?;
    let session = Session::new(registry, crate::state::editor_files(&job.graph_dir));
    let mut ev = evaluator.lock().unwrap_or_else(|e| e.into_inner());
    let e = body
        .run(&mut ev, &job.value, &request, &session)
        .map_err(|e| e.to_string())?;
    let v: &Value = e
        .output(&job.mesh_port)
        .ok_or_else(|| format!("`{}` has no value", job.mesh_port))?;
    let mesh = v
        .downcast_arc::<Mesh>()
        .ok_or_else(|| format!("`{}` is not a mesh", job.mesh_port))?;
    Ok((mesh, v.content_hash()))
}
