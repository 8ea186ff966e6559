//! Reading CalculiX's `.dat` back into [`ShellResults`] (see the module docs for what is read
//! and what is derived).

use super::super::element_quad::local_quad;
use super::super::model::{ElementResult, ShellModel, ShellResults};
use super::super::post::{largest_translation, von_mises_range};
use super::deck::Deck;
use super::CalculixError;
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;

/// A Fortran number: `1.234E-05`, or `1.234-105` where the exponent has three digits.
pub(super) fn number(s: &str) -> Option<f64> {
    if let Ok(x) = s.parse::<f64>() {
        return Some(x);
    }
    let k = s.rfind(['+', '-']).filter(|&k| k > 0)?;
    format!("{}E{}", &s[..k], &s[k..]).parse().ok()
}

/// A data row: its ids (node, or element and point) and its values.
type Row = (Vec<u32>, Vec<f64>);

/// The data rows of the `.dat` blocks whose header starts with `title` (all steps' blocks are
/// one here: the deck has one step), as `(ids, values)`; a row's trailing text is dropped.
fn rows(dat: &str, title: &str, ids: usize, values: usize) -> Result<Vec<Row>, CalculixError> {
    let mut out = Vec::new();
    let mut inside = false;
    for line in dat.lines() {
        let t = line.trim();
        if t.is_empty() {
            continue;
        }
        let first = t.split_whitespace().next().unwrap_or("");
        if first.parse::<u32>().is_err() {
            inside = t.starts_with(title);
            continue;
        }
        if !inside {
            continue;
        }
        let fields: Vec<&str> = t.split_whitespace().collect();
        if fields.len() < ids + values {
            return Err(CalculixError::Parse(format!(
                "short row in the {title} block: {t}"
            )));
        }
        let id: Option<Vec<u32>> = fields[..ids].iter().map(|f| f.parse().ok()).collect();
        let v: Option<Vec<f64>> = fields[ids..ids + values]
            .iter()
            .map(|f| number(f))
            .collect();
        match (id, v) {
            (Some(id), Some(v)) if v.iter().all(|x| x.is_finite()) => out.push((id, v)),
            _ => {
                return Err(CalculixError::Parse(format!(
                    "unreadable row in the {title} block: {t}"
                )))
            }
        }
    }
    Ok(out)
}

/// Integration points of the `C3D15` a CalculiX `S6` is expanded into: 3 in the plane at each
/// of the Gauss levels ζ = −√0.6, 0, +√0.6 through the thickness (bottom to top).
const POINTS: usize = 9;
const LEVEL: f64 = 0.774_596_669_241_483_4; // √0.6
/// Integration points of the `C3D8I` a CalculiX `S4` is expanded into: 4 in the plane at each
/// of the Gauss levels ζ = −1/√3, +1/√3 (bottom, top).
const QUAD_POINTS: usize = 8;
const QUAD_LEVEL: f64 = 0.577_350_269_189_625_8; // 1/√3

fn von_mises(s: &Matrix3<f64>) -> f64 {
    let (a, b, c) = (s[(0, 0)], s[(1, 1)], s[(2, 2)]);
    let q = 0.5 * ((a - b).powi(2) + (b - c).powi(2) + (c - a).powi(2))
        + 3.0 * (s[(0, 1)].powi(2) + s[(1, 2)].powi(2) + s[(0, 2)].powi(2));
    q.max(0.0).sqrt()
}

/// The element frame of the heliform solver: e1 along edge 1→2, e3 the normal, e2 = e3 × e1.
fn frame(model: &ShellModel, t: &[u32; 3]) -> Matrix3<f64> {
    let p = t.map(|v| Vector3::from(model.nodes[v as usize]));
    let e1 = (p[1] - p[0]).normalize();
    let e3 = (p[1] - p[0]).cross(&(p[2] - p[0])).normalize();
    let e2 = e3.cross(&e1);
    Matrix3::from_rows(&[e1.transpose(), e2.transpose(), e3.transpose()])
}

/// A node's printed vector in global components: CalculiX prints a node with a `*TRANSFORM`
/// in its local frame.
fn to_global(deck: &Deck, node: u32, v: &[f64]) -> Vector3<f64> {
    match deck.frames.get(&node) {
        Some(ax) => (0..3).map(|j| Vector3::from(ax[j]) * v[j]).sum(),
        None => Vector3::new(v[0], v[1], v[2]),
    }
}

pub(super) fn results(
    model: &ShellModel,
    deck: &Deck,
    dat: &str,
) -> Result<ShellResults, CalculixError> {
    let n = model.nodes.len();
    // Displacements at the vertices.
    let mut displacements = vec![[0.0f64; 6]; n];
    let mut seen = 0usize;
    for (id, v) in rows(dat, "displacements", 1, 3)? {
        let k = id[0] as usize;
        if (1..=n).contains(&k) {
            let u = to_global(deck, id[0], &v);
            displacements[k - 1][..3].copy_from_slice(u.as_slice());
            seen += 1;
        }
    }
    let used = deck.used.iter().filter(|&&u| u).count();
    if seen != used {
        return Err(CalculixError::Parse(format!(
            "{seen} displacements for {used} vertices"
        )));
    }
    let umax = largest_translation(&displacements);

    // Reactions, global; a mid-side node's shared between its edge's ends.
    let mut reaction_of: HashMap<u32, [f64; 6]> = HashMap::new();
    let mut reaction_sum = [0.0f64; 6];
    let rf = if deck.supported.is_empty() {
        Vec::new()
    } else {
        rows(dat, "forces", 1, 3)?
    };
    for (id, v) in rf {
        let node = id[0];
        let f = to_global(deck, node, &v);
        let m = deck.position(model, node).cross(&f);
        for k in 0..3 {
            reaction_sum[k] += f[k];
            reaction_sum[3 + k] += m[k];
        }
        let k = node as usize - 1;
        let shares: Vec<(u32, f64)> = if k < n {
            vec![(k as u32, 1.0)]
        } else {
            let [a, b] = deck.midsides[k - n];
            vec![(a, 0.5), (b, 0.5)]
        };
        for (vtx, w) in shares {
            let r = reaction_of.entry(vtx).or_insert([0.0; 6]);
            for c in 0..3 {
                r[c] += w * f[c];
            }
        }
    }
    let reactions: Vec<(u32, [f64; 6])> = deck
        .supports
        .iter()
        .map(|&(v, _)| (v, reaction_of.get(&v).copied().unwrap_or([0.0; 6])))
        .collect();

    // Applied loads: the uniform vertical load's resultant of each flat triangle acts at its
    // centroid, plus the point loads.
    let mut applied = [0.0f64; 6];
    let q = model.vertical_load_pa();
    let mut add = |at: Vector3<f64>, f: Vector3<f64>| {
        let m = at.cross(&f);
        for k in 0..3 {
            applied[k] += f[k];
            applied[3 + k] += m[k];
        }
    };
    for t in model.triangles {
        let p = t.map(|v| Vector3::from(model.nodes[v as usize]));
        let area = 0.5 * (p[1] - p[0]).cross(&(p[2] - p[0])).norm();
        add(
            (p[0] + p[1] + p[2]) / 3.0,
            Vector3::new(0.0, 0.0, -q * area),
        );
    }
    // A quad's at the mean of its corners, over its area on its mean plane (the deck checked
    // that every quad has one).
    let quad_geometry: Vec<_> = model
        .quads
        .iter()
        .filter_map(|quad| local_quad(quad.map(|v| model.nodes[v as usize])))
        .collect();
    for (quad, g) in model.quads.iter().zip(&quad_geometry) {
        let centre = quad
            .iter()
            .map(|&v| Vector3::from(model.nodes[v as usize]))
            .sum::<Vector3<f64>>()
            / 4.0;
        add(centre, Vector3::new(0.0, 0.0, -q * g.area_m2));
    }
    for (v, f) in &model.loads.point_loads {
        add(Vector3::from(model.nodes[*v as usize]), Vector3::from(*f));
    }

    // Stresses: per element, the mean tensor of each Gauss level, extrapolated to the fibres.
    // Elements: the triangles (S6), then the quads (S4), as in the deck.
    let nt = model.triangles.len();
    let ne = nt + model.quads.len();
    let points = |e: usize| if e < nt { POINTS } else { QUAD_POINTS };
    let mut levels = vec![[Matrix3::<f64>::zeros(); 3]; ne];
    let mut count = vec![0usize; ne];
    for (id, s) in rows(dat, "stresses", 2, 6)? {
        let (e, p) = (id[0] as usize, id[1] as usize);
        if !(1..=ne).contains(&e) || !(1..=points(e - 1)).contains(&p) {
            return Err(CalculixError::Parse(format!(
                "stress at element {e} point {p}: expected elements 1..{ne} with {} points",
                if e <= nt { POINTS } else { QUAD_POINTS }
            )));
        }
        // sxx, syy, szz, sxy, sxz, syz
        let m = Matrix3::new(s[0], s[3], s[4], s[3], s[1], s[5], s[4], s[5], s[2]);
        // S6: levels 0, 1, 2 of 3 points; S4: levels 0 and 2 (bottom, top) of 4 points.
        let (level, share) = if e <= nt {
            ((p - 1) / 3, 3.0)
        } else {
            (2 * ((p - 1) / 4), 4.0)
        };
        levels[e - 1][level] += m / share;
        count[e - 1] += 1;
    }
    if let Some(e) = (0..ne).find(|&e| count[e] != points(e)) {
        return Err(CalculixError::Parse(format!(
            "element {} has {} stress points, expected {} (S6 expanded into C3D15, S4 into C3D8I)",
            e + 1,
            count[e],
            points(e)
        )));
    }
    let th = model.thickness_m;
    let mut elements = Vec::with_capacity(ne);
    let frames = model
        .triangles
        .iter()
        .map(|t| frame(model, t))
        .chain(quad_geometry.iter().map(|g| g.frame));
    for (e, (r, l)) in frames.zip(&levels).enumerate() {
        let (mid, slope) = if e < nt {
            (l[1], (l[2] - l[0]) / (2.0 * LEVEL))
        } else {
            ((l[0] + l[2]) / 2.0, (l[2] - l[0]) / (2.0 * QUAD_LEVEL))
        };
        let (top, bottom) = (mid + slope, mid - slope);
        let local = |s: &Matrix3<f64>| r * s * r.transpose();
        let (lm, lt) = (local(&mid), local(&top));
        let in_plane = |s: &Matrix3<f64>| [s[(0, 0)], s[(1, 1)], s[(0, 1)]];
        let (nm, nt) = (in_plane(&lm), in_plane(&lt));
        let vm = [von_mises(&top), von_mises(&mid), von_mises(&bottom)];
        elements.push(ElementResult {
            frame: std::array::from_fn(|a| std::array::from_fn(|b| r[(a, b)])),
            membrane_forces_n_per_m: nm.map(|x| x * th),
            moments_nm_per_m: std::array::from_fn(|k| (nt[k] - nm[k]) * th * th / 6.0),
            von_mises_pa: vm,
        });
    }
    let (vmin, vmax) = von_mises_range(&elements);
    let energy: f64 = rows(dat, "internal energy", 1, 1)?
        .iter()
        .map(|(_, v)| v[0])
        .sum();
    let unused_nodes = (0..n as u32).filter(|&v| !deck.used[v as usize]).collect();
    if !(umax.0.is_finite() && energy.is_finite()) {
        return Err(CalculixError::Parse("a result is not finite".into()));
    }
    Ok(ShellResults {
        displacements,
        max_displacement_m: umax.0,
        max_displacement_node: umax.1,
        elements,
        quad_gauss_samples: Vec::new(),
        von_mises_min_pa: vmin,
        von_mises_max_pa: vmax,
        reactions,
        reaction_sum,
        applied_load_sum: applied,
        strain_energy_j: energy,
        unused_nodes,
        collapsed_triangles: Vec::new(),
    })
}
