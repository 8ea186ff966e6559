//! The CalculiX input deck (`.inp`) of a shell model (see the module docs for the choices).

use super::super::assemble::supported_model;
use super::super::element_quad::local_quad;
use super::super::model::{FeError, ShellModel};
use super::CalculixError;
use nalgebra::Vector3;
use std::collections::HashMap;
use std::fmt::Write;

/// A written deck and the numbering needed to read its results back.
pub(super) struct Deck {
    pub(super) text: String,
    /// Per CalculiX node `k + 1`: the mesh vertex (`k < vertices`) or, beyond, the two vertices
    /// of the edge whose mid-side node it is.
    pub(super) midsides: Vec<[u32; 2]>,
    /// Mesh vertices used by an element (the others are not in the deck).
    pub(super) used: Vec<bool>,
    /// Per CalculiX node with a `*TRANSFORM`: its local axes (rows 1, 2, 3 in global).
    pub(super) frames: HashMap<u32, [[f64; 3]; 3]>,
    /// Supported CalculiX nodes (1-based), the reactions' nodes.
    pub(super) supported: Vec<u32>,
    /// The model's supports, merged (repeated vertices OR-ed), in first-appearance order.
    pub(super) supports: Vec<(u32, [bool; 6])>,
}

impl Deck {
    /// CalculiX node (1-based) → position in the deck.
    pub(super) fn position(&self, model: &ShellModel, node: u32) -> Vector3<f64> {
        let n = model.nodes.len();
        let k = node as usize - 1;
        if k < n {
            Vector3::from(model.nodes[k])
        } else {
            let [a, b] = self.midsides[k - n];
            (Vector3::from(model.nodes[a as usize]) + Vector3::from(model.nodes[b as usize])) / 2.0
        }
    }
}

/// Angle within which a global axis counts as a node's normal: a fixed rotation about it is the
/// drilling rotation, and it may stand for the normal in a support's frame.
const NEAR_NORMAL: f64 = 15.0 * std::f64::consts::PI / 180.0;

/// Lines of at most 8 ids, as CalculiX's set definitions want (16 per line at most).
fn write_set(o: &mut String, keyword: &str, ids: &[u32]) {
    let _ = writeln!(o, "{keyword}");
    for chunk in ids.chunks(8) {
        let line: Vec<String> = chunk.iter().map(|i| i.to_string()).collect();
        let _ = writeln!(o, "{}", line.join(", "));
    }
}

/// The tangent directions (orthonormal, at most 2) in which rotations are fixed at a node of
/// normal `n`: the fixed global axes projected onto the tangent plane, leaving out an axis within
/// NEAR_NORMAL of the normal (its rotation is the drilling rotation).
fn fixed_rotation_tangents(fix: [bool; 3], n: Vector3<f64>) -> Vec<Vector3<f64>> {
    let mut out: Vec<Vector3<f64>> = Vec::new();
    for k in (0..3).filter(|&k| fix[k]) {
        let mut v = Vector3::ith(k, 1.0);
        v -= n * n.dot(&v);
        if v.norm() < NEAR_NORMAL.sin() {
            continue;
        }
        for b in &out {
            v -= *b * b.dot(&v);
        }
        if v.norm() > 1e-6 {
            out.push(v.normalize());
        }
    }
    out
}

/// A node's local frame `[e1, e2, n]` (n its unit normal) in which its fixed rotations are
/// rotations about e1 (and e2) and its fixed global translations are a set of local axes; with
/// the fixed local translations. `None` when no such frame exists.
fn local_frame(fix: [bool; 6], n: Vector3<f64>) -> Option<([Vector3<f64>; 3], [bool; 3], usize)> {
    let tangents = fixed_rotation_tangents([fix[3], fix[4], fix[5]], n);
    let candidates: Vec<Vector3<f64>> = if tangents.len() == 1 {
        tangents.clone()
    } else {
        (0..3)
            .map(|k| {
                let v = Vector3::ith(k, 1.0);
                v - n * n.dot(&v)
            })
            .filter(|v| v.norm() > 1e-6)
            .map(|v| v.normalize())
            .collect()
    };
    let fixed_translations = (0..3).filter(|&k| fix[k]).count();
    candidates.into_iter().find_map(|e1| {
        let axes = [e1, n.cross(&e1), n];
        let mut local = [false; 3];
        for (a, l) in axes.iter().zip(local.iter_mut()) {
            // share of the axis in the span of the fixed global translations
            let share: f64 = (0..3).filter(|&k| fix[k]).map(|k| a[k] * a[k]).sum();
            if share > 1.0 - 1e-9 {
                *l = true;
            } else if share > 1e-9 {
                return None;
            }
        }
        (local.iter().filter(|&&x| x).count() == fixed_translations).then_some((
            axes,
            local,
            tangents.len(),
        ))
    })
}

pub(super) fn write_deck(model: &ShellModel) -> Result<Deck, CalculixError> {
    let sm = supported_model(model)?;
    let n = model.nodes.len();
    let mut o = String::new();
    if !model.triangles.is_empty() && !model.quads.is_empty() {
        return Err(CalculixError::MixedElements);
    }
    let _ = writeln!(o, "** Heliform FEAnalysis, engine calculix: S6 shells on the mesh's triangles, S4 on its quads, SI units (m, N, Pa)");
    let _ = writeln!(o, "*NODE, NSET=NVERT");
    for (i, p) in model.nodes.iter().enumerate().filter(|(i, _)| sm.used[*i]) {
        let _ = writeln!(o, "{}, {:.12e}, {:.12e}, {:.12e}", i + 1, p[0], p[1], p[2]);
    }
    // Mid-side nodes, one per edge, and the area-weighted normals at vertices and edges.
    let mut edge_id: HashMap<[u32; 2], u32> = HashMap::new();
    let mut midsides: Vec<[u32; 2]> = Vec::new();
    let mut vertex_normal = vec![Vector3::zeros(); n];
    let mut edge_normal: Vec<Vector3<f64>> = Vec::new();
    let mut elements = String::new();
    for (ti, t) in model.triangles.iter().enumerate() {
        let p = t.map(|v| Vector3::from(model.nodes[v as usize]));
        let normal = (p[1] - p[0]).cross(&(p[2] - p[0]));
        let degenerate = normal
            .norm()
            .partial_cmp(&(1e-12 * (p[1] - p[0]).norm_squared()))
            != Some(std::cmp::Ordering::Greater);
        if degenerate || t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            return Err(FeError::DegenerateTriangle {
                triangle: ti,
                nodes: *t,
            }
            .into());
        }
        let mut mid = [0u32; 3];
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let key = [a.min(b), a.max(b)];
            let id = *edge_id.entry(key).or_insert_with(|| {
                midsides.push(key);
                edge_normal.push(Vector3::zeros());
                (n + midsides.len()) as u32
            });
            edge_normal[id as usize - n - 1] += normal;
            mid[k] = id;
            vertex_normal[t[k] as usize] += normal;
        }
        let _ = writeln!(
            elements,
            "{}, {}, {}, {}, {}, {}, {}",
            ti + 1,
            t[0] + 1,
            t[1] + 1,
            t[2] + 1,
            mid[0],
            mid[1],
            mid[2]
        );
    }
    // Quads: S4 on the corners (no mid-side nodes; the normal along the diagonals' cross
    // product, twice the area as a triangle's).
    let mut quad_elements = String::new();
    for (qi, q) in model.quads.iter().enumerate() {
        let corners = q.map(|v| model.nodes[v as usize]);
        if local_quad(corners).is_none() {
            return Err(FeError::DegenerateQuad {
                quad: qi,
                nodes: *q,
            }
            .into());
        }
        let p = corners.map(Vector3::from);
        let normal = (p[2] - p[0]).cross(&(p[3] - p[1]));
        for &v in q {
            vertex_normal[v as usize] += normal;
        }
        let _ = writeln!(
            quad_elements,
            "{}, {}, {}, {}, {}",
            model.triangles.len() + qi + 1,
            q[0] + 1,
            q[1] + 1,
            q[2] + 1,
            q[3] + 1
        );
    }
    if !midsides.is_empty() {
        let _ = writeln!(o, "*NODE, NSET=NMID");
    }
    for (k, [a, b]) in midsides.iter().enumerate() {
        let (pa, pb) = (model.nodes[*a as usize], model.nodes[*b as usize]);
        let _ = writeln!(
            o,
            "{}, {:.12e}, {:.12e}, {:.12e}",
            n + k + 1,
            (pa[0] + pb[0]) / 2.0,
            (pa[1] + pb[1]) / 2.0,
            (pa[2] + pb[2]) / 2.0
        );
    }
    if !elements.is_empty() {
        let _ = writeln!(o, "*ELEMENT, TYPE=S6, ELSET=EALL");
        o.push_str(&elements);
    }
    if !quad_elements.is_empty() {
        let _ = writeln!(o, "*ELEMENT, TYPE=S4, ELSET=EALL");
        o.push_str(&quad_elements);
    }

    // Supports of the vertices and of the mid-side nodes between two supported vertices.
    let mut fix_of: HashMap<u32, [bool; 6]> = HashMap::new();
    for &(v, f) in &sm.supports {
        if f.iter().any(|&x| x) {
            fix_of.insert(v, f);
        }
    }
    let mut fixed_nodes: Vec<(u32, [bool; 6], Vector3<f64>)> = Vec::new();
    for &(v, f) in &sm.supports {
        if f.iter().any(|&x| x) && sm.used[v as usize] {
            fixed_nodes.push((v + 1, f, vertex_normal[v as usize]));
        }
    }
    for (k, [a, b]) in midsides.iter().enumerate() {
        if let (Some(fa), Some(fb)) = (fix_of.get(a), fix_of.get(b)) {
            let f: [bool; 6] = std::array::from_fn(|d| fa[d] && fb[d]);
            if f.iter().any(|&x| x) {
                fixed_nodes.push(((n + k + 1) as u32, f, edge_normal[k]));
            }
        }
    }
    let mut frames = HashMap::new();
    let mut boundary = String::new();
    for &(node, f, normal) in &fixed_nodes {
        let normal = normal.normalize();
        if fixed_rotation_tangents([f[3], f[4], f[5]], normal).is_empty() {
            // no rotation fixed, or only the drilling rotation (left free)
            for d in (0..3).filter(|&d| f[d]) {
                let _ = writeln!(boundary, "{node}, {0}, {0}", d + 1);
            }
            continue;
        }
        // The mean facet normal at a symmetry line or edge leans by half an element's angle:
        // the global axis nearest it is tried as the normal too, when within NEAR_NORMAL.
        let g = (0..3)
            .max_by(|&a, &b| normal[a].abs().total_cmp(&normal[b].abs()))
            .unwrap_or(2);
        let snapped =
            (normal[g].abs() > NEAR_NORMAL.cos()).then(|| Vector3::ith(g, normal[g].signum()));
        let frame = local_frame(f, normal).or_else(|| snapped.and_then(|n| local_frame(f, n)));
        let Some((axes, local, rotations)) = frame else {
            let names = ["ux", "uy", "uz", "rx", "ry", "rz"];
            let fixed: Vec<&str> = (0..6).filter(|&d| f[d]).map(|d| names[d]).collect();
            let vertex = if (node as usize) <= n {
                node - 1
            } else {
                midsides[node as usize - n - 1][0]
            };
            return Err(CalculixError::NoSurfaceFrame {
                vertex,
                fixed: fixed.join(", "),
            });
        };
        let [e1, e2, _] = axes;
        let _ = writeln!(o, "*NSET, NSET=NT{node}\n{node}");
        let _ = writeln!(
            o,
            "*TRANSFORM, NSET=NT{node}, TYPE=R\n{:.12e}, {:.12e}, {:.12e}, {:.12e}, {:.12e}, {:.12e}",
            e1[0], e1[1], e1[2], e2[0], e2[1], e2[2]
        );
        frames.insert(node, axes.map(|a| a.into()));
        for d in (0..3).filter(|&d| local[d]) {
            let _ = writeln!(boundary, "{node}, {0}, {0}", d + 1);
        }
        let _ = writeln!(boundary, "{node}, 4, {}", 3 + rotations);
    }
    let mut supported: Vec<u32> = fixed_nodes.iter().map(|x| x.0).collect();
    supported.sort_unstable();
    if !supported.is_empty() {
        write_set(&mut o, "*NSET, NSET=NSUP", &supported);
    }
    let m = model.material;
    let _ = writeln!(o, "*MATERIAL, NAME=SHELL");
    let _ = writeln!(
        o,
        "*ELASTIC\n{:.12e}, {:.12e}",
        m.youngs_modulus_pa, m.poisson_ratio
    );
    // Density 1: the body force below carries the whole vertical load per volume.
    let _ = writeln!(o, "*DENSITY\n1.");
    let _ = writeln!(
        o,
        "*SHELL SECTION, ELSET=EALL, MATERIAL=SHELL\n{:.12e}",
        model.thickness_m
    );
    if !boundary.is_empty() {
        let _ = writeln!(o, "*BOUNDARY");
        o.push_str(&boundary);
    }
    let _ = writeln!(o, "*STEP\n*STATIC");
    let q = model.vertical_load_pa();
    if q != 0.0 {
        let _ = writeln!(
            o,
            "*DLOAD\nEALL, GRAV, {:.12e}, 0., 0., -1.",
            q / model.thickness_m
        );
    }
    let point_loads: Vec<_> = model
        .loads
        .point_loads
        .iter()
        .filter(|(_, f)| f.iter().any(|&x| x != 0.0))
        .collect();
    if !point_loads.is_empty() {
        let _ = writeln!(o, "*CLOAD");
        for (v, f) in point_loads {
            for (d, x) in f.iter().enumerate().filter(|(_, x)| **x != 0.0) {
                let _ = writeln!(o, "{}, {}, {:.12e}", v + 1, d + 1, x);
            }
        }
    }
    let _ = writeln!(o, "*NODE PRINT, NSET=NVERT\nU");
    if !supported.is_empty() {
        let _ = writeln!(o, "*NODE PRINT, NSET=NSUP, TOTALS=NO\nRF");
    }
    let _ = writeln!(o, "*EL PRINT, ELSET=EALL\nS\nELSE");
    let _ = writeln!(o, "*END STEP");
    Ok(Deck {
        text: o,
        midsides,
        used: sm.used,
        frames,
        supported,
        supports: sm.supports,
    })
}
