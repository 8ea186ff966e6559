//! A 3D view of a [`Mesh`], painted with egui's painter.
//!
//! Software projection and the painter's algorithm (triangles sorted far to near every frame):
//! no depth buffer, so interpenetrating faces can show the wrong one in front, which is rare for
//! a shell surface. Lambert shading with the light at the eye, on both sides of a face. A field
//! colours the mesh through a perceptual ramp; vector fields use their magnitude.

use std::collections::BTreeMap;
use std::sync::Arc;

use egui::{Color32, Pos2, Rect, Sense, Stroke, Ui, Vec2};
use heliform_nodes::kernels::form::relax::SunResponse;
use heliform_nodes::kernels::geometry::mesh::Mesh;
use heliform_nodes::kernels::site::supports::Supports;
use heliform_nodes::values::SunPath;

/// What the viewport draws in place over the mesh: the supports on their vertices, the sun path
/// as arcs on a dome around the footprint, and the attractor points of the sun behaviours.
#[derive(Clone, Default)]
pub struct Overlays {
    pub supports: Option<Arc<Supports>>,
    pub sun: Vec<Arc<SunPath>>,
    /// Attractor points (m, model frame) and whether they pull or push.
    pub attractors: Vec<([f64; 3], SunResponse)>,
}

/// One mesh the view draws: the inspected node's (highlighted) or one a node previews.
#[derive(Clone)]
pub struct Layer {
    pub mesh: Arc<Mesh>,
    /// The mesh value's content hash: its triangles are made once per value.
    pub hash: u128,
    /// The inspected node's meshes are highlighted; previews are drawn cooler.
    pub highlighted: bool,
}

impl Layer {
    pub fn new(mesh: Arc<Mesh>, hash: u128, highlighted: bool) -> Layer {
        Layer {
            mesh,
            hash,
            highlighted,
        }
    }
}

/// Where the sun path is drawn: the centre of the mesh's plan bounding box at its lowest vertex
/// (the centre the sun behaviours put their attractor sphere on) and a radius, the attractors'
/// distance from it when there are any (so the arcs pass through them), else 1.5 times half the
/// plan diagonal.
pub fn dome(mesh: &Mesh, attractors: &[([f64; 3], SunResponse)]) -> Option<([f64; 3], f64)> {
    let (lo, hi) = mesh.bounds()?;
    let c = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0, lo[2]];
    let r = if attractors.is_empty() {
        1.5 * 0.5 * ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2)).sqrt()
    } else {
        attractors
            .iter()
            .map(|(a, _)| {
                ((a[0] - c[0]).powi(2) + (a[1] - c[1]).powi(2) + (a[2] - c[2]).powi(2)).sqrt()
            })
            .sum::<f64>()
            / attractors.len() as f64
    };
    (r > 0.0).then_some((c, r))
}

/// The sun positions as arcs on the dome (`centre`, `radius`): positions in time order, a new arc
/// wherever consecutive instants are more than three hours apart (another day).
pub fn sun_arcs(sun: &SunPath, centre: [f64; 3], radius: f64) -> Vec<Vec<[f64; 3]>> {
    let mut order: Vec<usize> = (0..sun.len().min(sun.direction.len())).collect();
    order.sort_by(|&a, &b| sun.time_utc_s[a].total_cmp(&sun.time_utc_s[b]));
    let mut arcs: Vec<Vec<[f64; 3]>> = vec![];
    let mut last: Option<f64> = None;
    for i in order {
        let t = sun.time_utc_s[i];
        if last.is_none_or(|l| t - l > 3.0 * 3600.0) {
            arcs.push(vec![]);
        }
        last = Some(t);
        let d = sun.direction[i];
        arcs.last_mut()
            .expect("pushed above")
            .push(std::array::from_fn(|k| centre[k] + radius * d[k]));
    }
    arcs
}

/// A year's sun path as a sun-path diagram, as sun-path charts draw it: the day arcs of the 21st
/// of each month, and the hour lines (analemmas) through each clock time's positions over the
/// year, in local standard time. Drawn instead of the year's 4,000 points, which hide the shell.
#[derive(Clone, Debug, Default)]
pub struct SunDiagram {
    /// Month (1 to 12) and its 21st's positions, in time order.
    pub months: Vec<(u32, Vec<[f64; 3]>)>,
    /// Clock time (minutes after local midnight) and its positions by date, split where the sun
    /// is down for days.
    pub hours: Vec<(u32, Vec<Vec<[f64; 3]>>)>,
}

/// The civil date (year, month, day) of a day count from 1970-01-01 (Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

/// The diagram of `sun` on the dome (`centre`, `radius`); `None` for a path of less than 300
/// days (a few chosen instants are drawn as they are).
pub fn sun_diagram(sun: &SunPath, centre: [f64; 3], radius: f64) -> Option<SunDiagram> {
    let n = sun.time_utc_s.len().min(sun.direction.len());
    let (first, last) = sun.time_utc_s[..n]
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
            (a.min(t), b.max(t))
        });
    if n == 0 || last - first < 300.0 * 86_400.0 {
        return None;
    }
    let at = |i: usize| -> [f64; 3] {
        std::array::from_fn(|k| centre[k] + radius * sun.direction[i][k])
    };
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| sun.time_utc_s[a].total_cmp(&sun.time_utc_s[b]));
    let mut months: BTreeMap<u32, Vec<[f64; 3]>> = BTreeMap::new();
    let mut hours: BTreeMap<u32, Vec<(i64, [f64; 3])>> = BTreeMap::new();
    for i in order {
        let local = sun.time_utc_s[i] + sun.utc_offset_h * 3600.0;
        let day = (local / 86_400.0).floor() as i64;
        let minute = ((local - day as f64 * 86_400.0) / 60.0).round() as u32;
        let (_, month, date) = civil_from_days(day);
        if date == 21 {
            months.entry(month).or_default().push(at(i));
        }
        hours.entry(minute).or_default().push((day, at(i)));
    }
    let hours = hours
        .into_iter()
        .filter(|(_, pts)| pts.len() >= 30)
        .map(|(minute, pts)| {
            let mut runs: Vec<Vec<[f64; 3]>> = vec![];
            let mut previous: Option<i64> = None;
            for (day, p) in pts {
                if previous.is_none_or(|d| day - d > 2) {
                    runs.push(vec![]);
                }
                previous = Some(day);
                runs.last_mut().expect("pushed above").push(p);
            }
            (minute, runs)
        })
        .collect();
    Some(SunDiagram {
        months: months.into_iter().collect(),
        hours,
    })
}

#[derive(Clone, Debug)]
pub struct Camera {
    /// Around the vertical (z) axis, radians.
    pub yaw: f32,
    /// Above the horizontal plane, radians.
    pub pitch: f32,
    pub distance: f32,
    pub target: [f32; 3],
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            yaw: -0.8,
            pitch: 0.6,
            distance: 100.0,
            target: [0.0; 3],
        }
    }
}

/// Triangles of a mesh, computed once per mesh value.
pub struct MeshTriangles {
    pub hash: u128,
    tris: Vec<[u32; 3]>,
    /// The face of each triangle (for face fields).
    tri_face: Vec<u32>,
}

impl MeshTriangles {
    pub fn new(mesh: &Mesh, hash: u128) -> MeshTriangles {
        let mut tris = vec![];
        let mut tri_face = vec![];
        for (f, face) in mesh.faces().enumerate() {
            for k in 1..face.len().saturating_sub(1) {
                tris.push([face[0], face[k], face[k + 1]]);
                tri_face.push(f as u32);
            }
        }
        MeshTriangles {
            hash,
            tris,
            tri_face,
        }
    }

    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }
}

/// The value range the field's colour ramp spans.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum LegendRange {
    /// The field's smallest to largest value.
    #[default]
    Full,
    /// The 5th to the 95th percentile: a peak at a support no longer colours the rest alike.
    Percentiles,
    /// Values the user types; values beyond them take the end colours.
    Typed(f32, f32),
}

#[derive(Default)]
pub struct Viewport {
    pub camera: Camera,
    pub field: Option<String>,
    pub legend: LegendRange,
    /// The triangles of each mesh value drawn last frame, by content hash.
    triangles: BTreeMap<u128, Arc<MeshTriangles>>,
    /// The highlighted meshes last framed (their hashes combined).
    fitted_for: u128,
    /// Whether the overlays are drawn.
    pub hide_overlays: bool,
}

/// Viridis-like ramp, `t` in [0, 1].
pub fn ramp(t: f32) -> Color32 {
    const STOPS: [[f32; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * 4.0;
    let i = (t.floor() as usize).min(3);
    let f = t - i as f32;
    let c = |k: usize| STOPS[i][k] + (STOPS[i + 1][k] - STOPS[i][k]) * f;
    Color32::from_rgb(c(0) as u8, c(1) as u8, c(2) as u8)
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn norm(a: [f32; 3]) -> [f32; 3] {
    let l = dot(a, a).sqrt();
    if l > 0.0 {
        [a[0] / l, a[1] / l, a[2] / l]
    } else {
        [0.0, 0.0, 1.0]
    }
}

/// Per-item scalar of a field: its value, or the magnitude of a vector field.
fn scalars(values: &[f64], components: usize) -> Vec<f32> {
    let c = components.max(1);
    values
        .chunks(c)
        .map(|ch| {
            if c == 1 {
                ch[0] as f32
            } else {
                ch.iter().map(|x| x * x).sum::<f64>().sqrt() as f32
            }
        })
        .collect()
}

impl Viewport {
    /// Frames the highlighted layers (all layers when none is), and the sun dome of `overlays`
    /// when it has a sun path or attractors.
    pub fn fit(&mut self, layers: &[Layer], overlays: &Overlays) {
        let framed: Vec<&Layer> = match layers.iter().any(|l| l.highlighted) {
            true => layers.iter().filter(|l| l.highlighted).collect(),
            false => layers.iter().collect(),
        };
        let Some((lo, hi)) =
            framed
                .iter()
                .filter_map(|l| l.mesh.bounds())
                .reduce(|(a, b), (c, d)| {
                    (
                        std::array::from_fn(|k| a[k].min(c[k])),
                        std::array::from_fn(|k| b[k].max(d[k])),
                    )
                })
        else {
            return;
        };
        let mut c = [
            (lo[0] + hi[0]) as f32 / 2.0,
            (lo[1] + hi[1]) as f32 / 2.0,
            (lo[2] + hi[2]) as f32 / 2.0,
        ];
        let mut d = ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2))
            .sqrt() as f32;
        let dome = (!overlays.sun.is_empty() || !overlays.attractors.is_empty())
            .then(|| dome(&framed[0].mesh, &overlays.attractors))
            .flatten();
        if let (Some((centre, r)), false) = (dome, self.hide_overlays) {
            // The dome's bounding box: 2r wide, r high above its centre.
            let r = r as f32;
            c = [
                centre[0] as f32,
                centre[1] as f32,
                centre[2] as f32 + r / 2.0,
            ];
            d = d.max(2.0 * r);
        }
        self.camera.target = c;
        self.camera.distance = (d * 1.2).max(1e-3);
    }

    /// Shows `layers` with `overlays` in place (on the first highlighted layer), `height` high
    /// (by default as high as the view is wide, within 150 to 420 px).
    pub fn show(
        &mut self,
        ui: &mut Ui,
        layers: &[Layer],
        overlays: &Overlays,
        height: Option<f32>,
    ) {
        let Some(reference) = layers.iter().find(|l| l.highlighted).or(layers.first()) else {
            return;
        };
        self.toolbar(ui, layers, overlays);
        let preps = self.prepare(layers, overlays);
        let height = height.unwrap_or_else(|| ui.available_width().clamp(150.0, 420.0));
        let size = Vec2::new(ui.available_width(), height.max(80.0));
        let (rect, resp) = ui.allocate_exact_size(size, Sense::click_and_drag());
        self.camera_input(ui, &resp, rect, layers, overlays);
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, Color32::from_gray(28));
        let projection = Projection::new(&self.camera, rect);
        let verts: Vec<Vec<[f32; 3]>> = layers
            .iter()
            .map(|l| {
                l.mesh
                    .vertices
                    .iter()
                    .map(|v| [v[0] as f32, v[1] as f32, v[2] as f32])
                    .collect()
            })
            .collect();
        let screen: Vec<Vec<(Pos2, f32)>> = verts
            .iter()
            .map(|vs| vs.iter().map(|&p| projection.project(p)).collect())
            .collect();
        let colours = FieldColours::new(layers, self.field.as_deref(), self.legend);
        let drawn: Vec<Drawn> = (0..layers.len())
            .map(|l| Drawn {
                prep: &preps[l],
                verts: &verts[l],
                screen: &screen[l],
                highlighted: layers[l].highlighted,
            })
            .collect();
        paint_meshes(&painter, &drawn, projection.fwd, colours.as_ref());
        if !self.hide_overlays {
            let at = layers
                .iter()
                .position(|l| Arc::ptr_eq(&l.mesh, &reference.mesh))
                .unwrap_or(0);
            paint_overlays(
                &painter,
                &projection,
                &screen[at],
                &reference.mesh,
                overlays,
            );
        }
        if let Some(colours) = &colours {
            paint_legend(&painter, rect, colours);
        }
    }

    /// The row above the view: field choice, Fit, the overlays toggle and the meshes' size.
    fn toolbar(&mut self, ui: &mut Ui, layers: &[Layer], overlays: &Overlays) {
        let mut names: Vec<(String, bool)> = vec![];
        for l in layers {
            let fields = (l.mesh.vertex_fields.keys().map(|k| (k.clone(), true)))
                .chain(l.mesh.face_fields.keys().map(|k| (k.clone(), false)));
            for f in fields {
                if !names.contains(&f) {
                    names.push(f);
                }
            }
        }
        if self
            .field
            .as_ref()
            .is_some_and(|f| !names.iter().any(|(n, _)| n == f))
        {
            self.field = None;
        }
        ui.horizontal_wrapped(|ui| {
            egui::ComboBox::from_id_salt("viewport_field")
                .selected_text(self.field.clone().unwrap_or_else(|| "shading".into()))
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut self.field, None, "shading");
                    for (n, vertex) in &names {
                        let label = format!("{n} ({})", if *vertex { "vertex" } else { "face" });
                        ui.selectable_value(&mut self.field, Some(n.clone()), label);
                    }
                });
            if self.field.is_some() {
                self.legend_choice(ui, layers);
            }
            if ui.button("Fit").clicked() {
                self.fit(layers, overlays);
            }
            let any = overlays.supports.is_some()
                || !overlays.sun.is_empty()
                || !overlays.attractors.is_empty();
            if any {
                let mut show = !self.hide_overlays;
                ui.checkbox(&mut show, "overlays")
                    .on_hover_text("supports, sun path, attractor points");
                self.hide_overlays = !show;
            }
            let (v, f) = layers.iter().fold((0, 0), |(v, f), l| {
                (v + l.mesh.vertex_count(), f + l.mesh.face_count())
            });
            let meshes = match layers.len() {
                1 => String::new(),
                n => format!("{n} meshes, "),
            };
            ui.label(format!("{meshes}{v} vertices, {f} faces"));
        });
    }

    /// The legend's range: full, 5 to 95 %, or typed (starting from the range shown).
    fn legend_choice(&mut self, ui: &mut Ui, layers: &[Layer]) {
        let shown =
            FieldColours::new(layers, self.field.as_deref(), self.legend).map(|c| (c.lo, c.hi));
        let text = match self.legend {
            LegendRange::Full => "full range",
            LegendRange::Percentiles => "5-95 %",
            LegendRange::Typed(..) => "typed",
        };
        egui::ComboBox::from_id_salt("viewport_legend")
            .selected_text(text)
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut self.legend, LegendRange::Full, "full range");
                ui.selectable_value(&mut self.legend, LegendRange::Percentiles, "5-95 %");
                let (lo, hi) = shown.unwrap_or((0.0, 1.0));
                if ui
                    .selectable_label(matches!(self.legend, LegendRange::Typed(..)), "typed")
                    .clicked()
                {
                    self.legend = LegendRange::Typed(lo, hi);
                }
            });
        if let LegendRange::Typed(lo, hi) = &mut self.legend {
            let speed = ((*hi - *lo).abs() * 0.005).max(1e-6);
            ui.add(egui::DragValue::new(lo).speed(speed).prefix("from "));
            ui.add(egui::DragValue::new(hi).speed(speed).prefix("to "));
        }
    }

    /// The triangles of each layer, made again only for a new mesh value; new highlighted
    /// meshes are framed.
    fn prepare(&mut self, layers: &[Layer], overlays: &Overlays) -> Vec<Arc<MeshTriangles>> {
        let preps: Vec<Arc<MeshTriangles>> = layers
            .iter()
            .map(|l| match self.triangles.get(&l.hash) {
                Some(p) => p.clone(),
                None => Arc::new(MeshTriangles::new(&l.mesh, l.hash)),
            })
            .collect();
        self.triangles = preps.iter().map(|p| (p.hash, p.clone())).collect();
        let framed = layers
            .iter()
            .filter(|l| l.highlighted)
            .fold(0u128, |h, l| h.rotate_left(7) ^ l.hash);
        if self.fitted_for != framed {
            self.fitted_for = framed;
            self.fit(layers, overlays);
        }
        preps
    }

    /// Orbit (left), pan (right or shift), zoom (wheel), fit (double click).
    fn camera_input(
        &mut self,
        ui: &Ui,
        resp: &egui::Response,
        rect: Rect,
        layers: &[Layer],
        overlays: &Overlays,
    ) {
        let cam = &mut self.camera;
        if resp.dragged() {
            let d = resp.drag_delta();
            let pan = resp.dragged_by(egui::PointerButton::Secondary)
                || resp.dragged_by(egui::PointerButton::Middle)
                || ui.input(|i| i.modifiers.shift);
            if pan {
                let (right, up, _) = basis(cam);
                let s = cam.distance / rect.height().max(1.0);
                for k in 0..3 {
                    cam.target[k] -= (right[k] * d.x - up[k] * d.y) * s;
                }
            } else {
                cam.yaw -= d.x * 0.01;
                cam.pitch = (cam.pitch + d.y * 0.01).clamp(-1.55, 1.55);
            }
        }
        if resp.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                cam.distance *= (-scroll * 0.002).exp();
            }
        }
        if resp.double_clicked() {
            self.fit(layers, overlays);
        }
    }
}

/// The camera's perspective onto a screen rectangle.
struct Projection {
    right: [f32; 3],
    up: [f32; 3],
    fwd: [f32; 3],
    eye: [f32; 3],
    /// Focal length, pixels.
    focal: f32,
    center: Pos2,
}

impl Projection {
    fn new(cam: &Camera, rect: Rect) -> Projection {
        let (right, up, fwd) = basis(cam);
        Projection {
            right,
            up,
            fwd,
            eye: std::array::from_fn(|k| cam.target[k] - fwd[k] * cam.distance),
            focal: rect.height() / (2.0 * (0.4f32).tan()), // ~46° vertical field of view
            center: rect.center(),
        }
    }

    /// Screen position and depth along the view direction (at least 1e-3) of a model point.
    fn project(&self, p: [f32; 3]) -> (Pos2, f32) {
        let r = sub(p, self.eye);
        let z = dot(r, self.fwd).max(1e-3);
        (
            Pos2::new(
                self.center.x + self.focal * dot(r, self.right) / z,
                self.center.y - self.focal * dot(r, self.up) / z,
            ),
            z,
        )
    }

    /// Where a model point shows, if it lies in front of the eye.
    fn visible(&self, p: [f64; 3]) -> Option<Pos2> {
        let (s, z) = self.project([p[0] as f32, p[1] as f32, p[2] as f32]);
        (z > 1e-2).then_some(s)
    }
}

/// A field's per-item scalars on each layer that has it, and their common range, for colouring
/// and the legend.
struct FieldColours {
    /// Per layer: per vertex (true) or per face, and the values; none where the layer lacks it.
    layers: Vec<Option<(bool, Vec<f32>)>>,
    /// Every layer's values together (the legend's full range).
    all: Vec<f32>,
    unit: String,
    lo: f32,
    hi: f32,
}

impl FieldColours {
    /// The chosen field on `layers`; none for plain shading or when no layer has it.
    fn new(layers: &[Layer], field: Option<&str>, range: LegendRange) -> Option<FieldColours> {
        let name = field?;
        let mut unit = None;
        let per: Vec<Option<(bool, Vec<f32>)>> = layers
            .iter()
            .map(|l| {
                let (vertex, f) = l
                    .mesh
                    .vertex_fields
                    .get(name)
                    .map(|f| (true, f))
                    .or_else(|| l.mesh.face_fields.get(name).map(|f| (false, f)))?;
                unit.get_or_insert_with(|| f.unit.clone());
                Some((vertex, scalars(&f.values, f.components)))
            })
            .collect();
        let unit = unit?;
        let all: Vec<f32> = per
            .iter()
            .flatten()
            .flat_map(|(_, v)| v.iter().copied())
            .collect();
        let (lo, hi) = legend_range(&all, range);
        Some(FieldColours {
            layers: per,
            all,
            unit,
            lo,
            hi,
        })
    }

    /// The ramp colour of item `i` of layer `layer`, if it has a value.
    fn colour(&self, layer: usize, vertex: u32, face: u32) -> Option<Color32> {
        let (on_vertices, values) = self.layers.get(layer)?.as_ref()?;
        let span = if self.hi > self.lo {
            self.hi - self.lo
        } else {
            1.0
        };
        let i = if *on_vertices { vertex } else { face };
        values.get(i as usize).map(|x| ramp((x - self.lo) / span))
    }

    fn on(&self, layer: usize) -> bool {
        self.layers.get(layer).is_some_and(Option::is_some)
    }
}

/// One layer ready to paint: its triangles and its vertices in the model and on the screen.
struct Drawn<'a> {
    prep: &'a MeshTriangles,
    verts: &'a [[f32; 3]],
    screen: &'a [(Pos2, f32)],
    highlighted: bool,
}

/// Every layer's triangles together far to near (the painter's algorithm), shaded, coloured by
/// the field where the layer has it. Without it the highlighted layers are warm grey, the
/// previews cool grey; a layer without the chosen field is drawn see-through, so a field on
/// the grid under a shell shows through the shell.
fn paint_meshes(
    painter: &egui::Painter,
    layers: &[Drawn],
    fwd: [f32; 3],
    colours: Option<&FieldColours>,
) {
    let mut order: Vec<(f32, u32, u32)> = vec![];
    for (l, d) in layers.iter().enumerate() {
        order.extend(d.prep.tris.iter().enumerate().map(|(i, t)| {
            let z =
                (d.screen[t[0] as usize].1 + d.screen[t[1] as usize].1 + d.screen[t[2] as usize].1)
                    / 3.0;
            (z, l as u32, i as u32)
        }));
    }
    order.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut out = egui::epaint::Mesh::default();
    for &(_, l, i) in &order {
        let d = &layers[l as usize];
        let base = match d.highlighted {
            true => Color32::from_rgb(200, 200, 190),
            false => Color32::from_rgb(150, 165, 190),
        };
        let alpha = match colours.is_some_and(|c| !c.on(l as usize)) {
            true => 70.0 / 255.0,
            false => 1.0,
        };
        let t = d.prep.tris[i as usize];
        let face = d.prep.tri_face[i as usize];
        let [a, b, c] = t.map(|k| d.verts[k as usize]);
        let n = norm(cross(sub(b, a), sub(c, a)));
        let shade = 0.25 + 0.75 * dot(n, fwd).abs();
        let colour = |k: usize| -> Color32 {
            let c = colours
                .and_then(|f| f.colour(l as usize, t[k], face))
                .unwrap_or(base);
            let s = |x: u8| (x as f32 * shade * alpha) as u8;
            // Premultiplied: egui blends the mesh's vertex colours as premultiplied alpha.
            Color32::from_rgba_premultiplied(s(c.r()), s(c.g()), s(c.b()), (255.0 * alpha) as u8)
        };
        let idx = out.vertices.len() as u32;
        for k in 0..3 {
            out.colored_vertex(d.screen[t[k] as usize].0, colour(k));
        }
        out.add_triangle(idx, idx + 1, idx + 2);
    }
    painter.add(egui::Shape::mesh(out));
}

/// The sun path on its dome, the attractor points and the supports.
fn paint_overlays(
    painter: &egui::Painter,
    projection: &Projection,
    screen: &[(Pos2, f32)],
    mesh: &Mesh,
    overlays: &Overlays,
) {
    if let Some((c, r)) = dome(mesh, &overlays.attractors) {
        let sun = Color32::from_rgb(255, 170, 40);
        if !overlays.sun.is_empty() {
            // The horizon circle the arcs stand on.
            let horizon: Vec<Pos2> = (0..=64)
                .filter_map(|k| {
                    let a = k as f64 / 64.0 * std::f64::consts::TAU;
                    projection.visible([c[0] + r * a.cos(), c[1] + r * a.sin(), c[2]])
                })
                .collect();
            painter.add(egui::Shape::line(
                horizon,
                Stroke::new(1.0, Color32::from_gray(90)),
            ));
        }
        for path in &overlays.sun {
            if let Some(diagram) = sun_diagram(path, c, r) {
                paint_sun_diagram(painter, projection, &diagram, c, r);
                continue;
            }
            for arc in sun_arcs(path, c, r) {
                let pts: Vec<Pos2> = arc.iter().filter_map(|&p| projection.visible(p)).collect();
                if pts.len() > 1 {
                    painter.add(egui::Shape::line(pts.clone(), Stroke::new(1.5, sun)));
                }
                for p in pts {
                    painter.circle_filled(p, 2.0, sun);
                }
            }
        }
    }
    for (a, response) in &overlays.attractors {
        if let Some(p) = projection.visible(*a) {
            let fill = match response {
                SunResponse::Photophilic => Color32::from_rgb(255, 230, 80),
                SunResponse::Photophobic => Color32::from_rgb(90, 160, 255),
            };
            painter.circle(p, 4.5, fill, Stroke::new(1.0, Color32::BLACK));
        }
    }
    if let Some(s) = &overlays.supports {
        for (v, _) in &s.entries {
            if let Some(&(p, _)) = screen.get(*v as usize) {
                painter.circle(
                    p,
                    3.5,
                    Color32::from_rgb(240, 80, 60),
                    Stroke::new(1.0, Color32::WHITE),
                );
            }
        }
    }
}

/// The sun-path diagram: month arcs, hour lines with their clock time at the summer end, and the
/// compass on the horizon (north is +y).
fn paint_sun_diagram(
    painter: &egui::Painter,
    projection: &Projection,
    diagram: &SunDiagram,
    c: [f64; 3],
    r: f64,
) {
    let line = |pts: &[[f64; 3]], stroke: Stroke| {
        let screen: Vec<Pos2> = pts.iter().filter_map(|&p| projection.visible(p)).collect();
        if screen.len() > 1 {
            painter.add(egui::Shape::line(screen, stroke));
        }
    };
    let font = egui::FontId::proportional(10.0);
    for (_, arc) in &diagram.months {
        line(arc, Stroke::new(1.2, Color32::from_rgb(255, 170, 40)));
    }
    for (minute, runs) in &diagram.hours {
        for run in runs {
            line(run, Stroke::new(0.8, Color32::from_rgb(200, 150, 90)));
        }
        let highest = runs.iter().flatten().max_by(|a, b| a[2].total_cmp(&b[2]));
        if let Some(p) = highest.and_then(|&p| projection.visible(p)) {
            let text = format!("{}:{:02}", minute / 60, minute % 60);
            painter.text(
                p,
                egui::Align2::CENTER_BOTTOM,
                text,
                font.clone(),
                Color32::from_gray(210),
            );
        }
    }
    for (deg, name) in [(0.0, "N"), (90.0, "E"), (180.0, "S"), (270.0, "W")] {
        let a: f64 = f64::to_radians(deg);
        let p = [c[0] + 1.08 * r * a.sin(), c[1] + 1.08 * r * a.cos(), c[2]];
        if let Some(s) = projection.visible(p) {
            let strong = egui::FontId::proportional(13.0);
            painter.text(s, egui::Align2::CENTER_CENTER, name, strong, Color32::WHITE);
        }
    }
    for k in 0..36 {
        let a = f64::to_radians(k as f64 * 10.0);
        let (inner, outer) = (if k % 3 == 0 { 0.96 } else { 0.98 }, 1.0);
        let p = |f: f64| [c[0] + f * r * a.sin(), c[1] + f * r * a.cos(), c[2]];
        line(
            &[p(inner), p(outer)],
            Stroke::new(1.0, Color32::from_gray(110)),
        );
    }
}

/// The ramp's ends for `values`: their extremes, their 5th and 95th percentiles (linear
/// between the sorted values, as numpy's default), or the typed ones.
pub fn legend_range(values: &[f32], range: LegendRange) -> (f32, f32) {
    let mut finite: Vec<f32> = values.iter().copied().filter(|x| x.is_finite()).collect();
    finite.sort_by(f32::total_cmp);
    let (Some(&first), Some(&last)) = (finite.first(), finite.last()) else {
        return (0.0, 1.0);
    };
    let percentile = |p: f32| {
        let at = p * (finite.len() - 1) as f32;
        let (i, t) = (at.floor() as usize, at.fract());
        let next = finite[(i + 1).min(finite.len() - 1)];
        finite[i] + t * (next - finite[i])
    };
    match range {
        LegendRange::Full => (first, last),
        LegendRange::Percentiles => (percentile(0.05), percentile(0.95)),
        LegendRange::Typed(lo, hi) => (lo.min(hi), lo.max(hi)),
    }
}

/// The field's colour bar with its range, at the view's top right; an end that cuts values off
/// says so (`≥`, `≤`).
fn paint_legend(painter: &egui::Painter, rect: Rect, colours: &FieldColours) {
    let (lo, hi, unit) = (colours.lo, colours.hi, &colours.unit);
    let (min, max) = legend_range(&colours.all, LegendRange::Full);
    let digits = |x: f32| heliform_nodes::design::alternatives::significant_digits(x as f64, 4);
    let top = format!("{}{} {unit}", if max > hi { "≥ " } else { "" }, digits(hi));
    let bottom = format!("{}{} {unit}", if min < lo { "≤ " } else { "" }, digits(lo));
    let bar = Rect::from_min_size(
        rect.right_top() + Vec2::new(-40.0, 20.0),
        Vec2::new(14.0, 150.0),
    );
    let steps = 32;
    for s in 0..steps {
        let t0 = s as f32 / steps as f32;
        let r = Rect::from_min_max(
            Pos2::new(
                bar.left(),
                bar.bottom() - bar.height() * (t0 + 1.0 / steps as f32),
            ),
            Pos2::new(bar.right(), bar.bottom() - bar.height() * t0),
        );
        painter.rect_filled(r, 0.0, ramp(t0 + 0.5 / steps as f32));
    }
    let font = egui::FontId::proportional(11.0);
    painter.text(
        bar.left_top() - Vec2::new(4.0, 0.0),
        egui::Align2::RIGHT_TOP,
        top,
        font.clone(),
        Color32::WHITE,
    );
    painter.text(
        bar.left_bottom() - Vec2::new(4.0, 0.0),
        egui::Align2::RIGHT_BOTTOM,
        bottom,
        font,
        Color32::WHITE,
    );
}

/// Camera right, up and forward unit vectors (z up).
fn basis(cam: &Camera) -> ([f32; 3], [f32; 3], [f32; 3]) {
    let (cy, sy, cp, sp) = (
        cam.yaw.cos(),
        cam.yaw.sin(),
        cam.pitch.cos(),
        cam.pitch.sin(),
    );
    // Forward points from the eye to the target; the eye sits above the plane at `pitch`.
    let fwd = [-cp * cy, -cp * sy, -sp];
    let right = norm(cross(fwd, [0.0, 0.0, 1.0]));
    let up = cross(right, fwd);
    (right, up, fwd)
}
