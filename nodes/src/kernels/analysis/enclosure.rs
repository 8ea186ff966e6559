//! The space a shell encloses: floor, volume, roof, and the openings between the shell's free
//! edges and the ground that a hall closes with curtain walls.
//!
//! The ground is the plane `z = ground_z_m` (the support plane). The floor is the shell's plan
//! projection; the volume is the integral of the height over it; each free (boundary) edge of the
//! shell with its endpoints at heights h1, h2 above the ground bounds a vertical trapezoid of
//! area L (h1 + h2) / 2, L the edge's plan length, facing outward.

use nalgebra::Vector3;

use crate::kernels::geometry::mesh::Mesh;

/// One vertical wall panel under a free edge of the shell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    pub area_m2: f64,
    /// Outward horizontal unit normal (x east, y north).
    pub normal: [f64; 2],
    /// Plan position of the edge's two ends (x, y), m.
    pub ends: [[f64; 2]; 2],
    /// Height of the shell above the ground at the two ends, m (>= 0).
    pub heights_m: [f64; 2],
}

impl Wall {
    /// Cells of about `spacing_m` along and up the panel: how many [`Wall::samples`] gives.
    pub fn sample_count(&self, spacing_m: f64) -> f64 {
        let length = (self.ends[1][0] - self.ends[0][0]).hypot(self.ends[1][1] - self.ends[0][1]);
        let h = self.heights_m[0].max(self.heights_m[1]);
        (length / spacing_m).ceil().max(1.0) * (h / spacing_m).ceil().max(1.0)
    }

    /// Sample points on the panel's outer face (the plane of the edge, from the ground at
    /// `ground_z_m` up to the shell), with their areas in m2 (summing to `area_m2`): columns of
    /// about `spacing_m` along the edge, each split into equal cells up its height at the
    /// column's middle (exact for the trapezoid's linear top).
    pub fn samples(&self, ground_z_m: f64, spacing_m: f64) -> Vec<([f64; 3], f64)> {
        let [a, b] = self.ends;
        let length = (b[0] - a[0]).hypot(b[1] - a[1]);
        let columns = (length / spacing_m).ceil().max(1.0) as usize;
        let rows = (self.heights_m[0].max(self.heights_m[1]) / spacing_m)
            .ceil()
            .max(1.0) as usize;
        let mut out = Vec::with_capacity(columns * rows);
        for i in 0..columns {
            let s = (i as f64 + 0.5) / columns as f64;
            let h = self.heights_m[0] + s * (self.heights_m[1] - self.heights_m[0]);
            let (x, y) = (a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]));
            let cell = length / columns as f64 * h / rows as f64;
            for j in 0..rows {
                let z = ground_z_m + (j as f64 + 0.5) / rows as f64 * h;
                out.push(([x, y, z], cell));
            }
        }
        out
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Enclosure {
    pub floor_area_m2: f64,
    pub volume_m3: f64,
    /// Area of the shell surface (its triangles).
    pub roof_area_m2: f64,
    /// Area-weighted form factor of the shell's outer surface to the sky, `(1 + n_z) / 2` per
    /// triangle (ISO 13790 11.4.6 F_r: 1 for a horizontal roof, 0.5 for a vertical wall).
    pub roof_sky_form_factor: f64,
    pub walls: Vec<Wall>,
}

impl Enclosure {
    pub fn wall_area_m2(&self) -> f64 {
        self.walls.iter().map(|w| w.area_m2).sum()
    }
}

/// Why a mesh stands on no ground.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GroundError {
    #[error("has no boundary: a closed mesh encloses no hall")]
    NoBoundary,
    #[error(
        "dips {0:.3} m below its edges: link the standing (inverted) shell, not the hanging form"
    )]
    BelowEdges(f64),
}

/// The ground of a standing shell: the plane of its lowest boundary vertex (where it stands on its
/// supports). A vertex below it means a hanging or misplaced shell, which encloses nothing.
pub fn ground_z(mesh: &Mesh) -> Result<f64, GroundError> {
    let boundary = mesh.boundary_vertices();
    let ground = mesh
        .vertices
        .iter()
        .zip(&boundary)
        .filter(|(_, b)| **b)
        .map(|(v, _)| v[2])
        .fold(f64::INFINITY, f64::min);
    if !ground.is_finite() {
        return Err(GroundError::NoBoundary);
    }
    let lowest = mesh
        .vertices
        .iter()
        .map(|v| v[2])
        .fold(f64::INFINITY, f64::min);
    let tolerance = 1e-6
        * mesh
            .bounds()
            .map_or(1.0, |(lo, hi)| (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1.0));
    if lowest < ground - tolerance {
        return Err(GroundError::BelowEdges(ground - lowest));
    }
    Ok(ground)
}

/// Whether the mesh's faces run counter-clockwise seen from above overall (signed plan area >= 0),
/// as Topology makes them: then their right-hand normals point up and out of a standing shell.
pub fn faces_up(mesh: &Mesh) -> bool {
    let mut plan = 0.0;
    for [a, b, c] in mesh.triangles() {
        let [pa, pb, pc] = [a, b, c].map(|i| mesh.vertices[i as usize]);
        plan += (pb[0] - pa[0]) * (pc[1] - pa[1]) - (pb[1] - pa[1]) * (pc[0] - pa[0]);
    }
    plan >= 0.0
}

/// The enclosure of `mesh` above the ground plane `z = ground_z_m`, whichever way its faces run.
pub fn enclosure(mesh: &Mesh, ground_z_m: f64) -> Enclosure {
    let mut floor = 0.0;
    let mut volume = 0.0;
    let mut roof = 0.0;
    for [a, b, c] in mesh.triangles() {
        let [pa, pb, pc] = [a, b, c].map(|i| mesh.vertices[i as usize]);
        let a = Vector3::from(pa);
        let cross = (Vector3::from(pb) - a).cross(&(Vector3::from(pc) - a));
        roof += 0.5 * cross.norm();
        // Signed plan area: positive for counter-clockwise faces seen from above.
        let plan = 0.5 * cross[2];
        floor += plan;
        let mean_height = (pa[2] + pb[2] + pc[2]) / 3.0 - ground_z_m;
        volume += plan * mean_height;
    }
    // Faces may run either way (OBJ files from other modellers): the outward side of a standing
    // shell is the one that faces up overall, so a clockwise mesh has its walls on the left.
    let outward = if floor >= 0.0 { 1.0 } else { -1.0 };
    let walls = mesh
        .boundary_edges_directed()
        .iter()
        .filter_map(|&[a, b]| {
            let (pa, pb) = (mesh.vertices[a as usize], mesh.vertices[b as usize]);
            let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
            let length = (dx * dx + dy * dy).sqrt();
            let heights_m = [(pa[2] - ground_z_m).max(0.0), (pb[2] - ground_z_m).max(0.0)];
            let height = (heights_m[0] + heights_m[1]) / 2.0;
            // Counter-clockwise boundary: the outside is on the right, (dy, -dx).
            (length > 0.0 && height > 0.0).then(|| Wall {
                area_m2: length * height,
                normal: [outward * dy / length, -outward * dx / length],
                ends: [[pa[0], pa[1]], [pb[0], pb[1]]],
                heights_m,
            })
        })
        .collect();
    Enclosure {
        floor_area_m2: floor.abs(),
        volume_m3: volume.abs(),
        roof_area_m2: roof,
        // sum over faces of A (1 + n_z) / 2 = (roof + |signed plan area|) / 2, n up and out.
        roof_sky_form_factor: if roof > 0.0 {
            (roof + floor.abs()) / (2.0 * roof)
        } else {
            1.0
        },
        walls,
    }
}

/// Irradiance on a vertical surface with outward normal `n` (horizontal), Wh/m2 over an hour,
/// by the isotropic-sky transposition (Liu and Jordan 1963): beam `DNI max(0, n . s)`, half the
/// diffuse sky (`DHI (1 + cos 90) / 2`) and half the ground-reflected `rho GHI (1 - cos 90) / 2`.
pub fn vertical_irradiance_isotropic(
    n: [f64; 2],
    sun: [f64; 3],
    dni: f64,
    dhi: f64,
    ghi: f64,
    ground_reflectance: f64,
) -> f64 {
    let cos_incidence = n[0] * sun[0] + n[1] * sun[1];
    let beam = if sun[2] > 0.0 {
        dni * cos_incidence.max(0.0)
    } else {
        0.0
    };
    beam + dhi / 2.0 + ground_reflectance * ghi / 2.0
}

/// The boundary loops of a mesh, as vertex indices in the direction of its directed boundary
/// edges.
fn boundary_loops(mesh: &Mesh) -> Vec<Vec<u32>> {
    use std::collections::BTreeMap;
    let next: BTreeMap<u32, u32> = mesh
        .boundary_edges_directed()
        .into_iter()
        .map(|[a, b]| (a, b))
        .collect();
    let mut seen = std::collections::BTreeSet::new();
    let mut loops = Vec::new();
    for &start in next.keys() {
        if seen.contains(&start) {
            continue;
        }
        let mut lp = vec![start];
        seen.insert(start);
        let mut cur = start;
        while let Some(&n) = next.get(&cur) {
            if n == start || !seen.insert(n) {
                break;
            }
            lp.push(n);
            cur = n;
        }
        loops.push(lp);
    }
    loops
}

/// The plan outline of a mesh: its longest boundary loop projected on the ground, counter-clockwise.
pub fn plan_outline(mesh: &Mesh) -> Vec<[f64; 2]> {
    let mut best: Vec<u32> = vec![];
    for lp in boundary_loops(mesh) {
        if lp.len() > best.len() {
            best = lp;
        }
    }
    let mut outline: Vec<[f64; 2]> = best
        .iter()
        .map(|&i| [mesh.vertices[i as usize][0], mesh.vertices[i as usize][1]])
        .collect();
    let area2: f64 = (0..outline.len())
        .map(|i| {
            let (p, q) = (outline[i], outline[(i + 1) % outline.len()]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum();
    if area2 < 0.0 {
        outline.reverse();
    }
    outline
}

/// The lowest free edge: each free edge runs along the boundary between two vertices standing
/// on the ground (within `tolerance_m`), or round a whole loop that never touches it (a hole's
/// rim); its height is its highest point above the ground. Returns the lowest of those heights
/// and the plan position of that highest point, or `None` when no boundary vertex is off the
/// ground.
pub fn lowest_free_edge(mesh: &Mesh, ground_z_m: f64, tolerance_m: f64) -> Option<(f64, [f64; 2])> {
    let mut lowest: Option<(f64, [f64; 2])> = None;
    let mut close = |top: Option<(f64, [f64; 2])>| {
        if let Some(t) = top {
            if lowest.is_none_or(|l| t.0 < l.0) {
                lowest = Some(t);
            }
        }
    };
    for lp in boundary_loops(mesh) {
        let height = |k: usize| mesh.vertices[lp[k % lp.len()] as usize][2] - ground_z_m;
        // Start at a support so that no free edge is split by the loop's start.
        let start = (0..lp.len()).find(|&k| height(k) <= tolerance_m);
        let Some(start) = start else {
            let top =
                (0..lp.len())
                    .map(|k| (height(k), lp[k]))
                    .fold(None, |m: Option<(f64, u32)>, x| match m {
                        Some(m) if m.0 >= x.0 => Some(m),
                        _ => Some(x),
                    });
            close(top.map(|(h, v)| (h, plan(mesh, v))));
            continue;
        };
        let mut top: Option<(f64, [f64; 2])> = None;
        for k in start + 1..=start + lp.len() {
            let h = height(k);
            if h <= tolerance_m {
                close(top.take());
            } else if top.is_none_or(|t| h > t.0) {
                top = Some((h, plan(mesh, lp[k % lp.len()])));
            }
        }
    }
    lowest
}

fn plan(mesh: &Mesh, v: u32) -> [f64; 2] {
    let p = mesh.vertices[v as usize];
    [p[0], p[1]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_shaped_shell_encloses_a_box() {
        // A flat roof 10 x 20 m at height 4 m: floor 200 m2, volume 800 m3, walls 2 (10 + 20) 4 = 240 m2.
        let mesh = Mesh::new(
            vec![
                [0.0, 0.0, 4.0],
                [10.0, 0.0, 4.0],
                [10.0, 20.0, 4.0],
                [0.0, 20.0, 4.0],
            ],
            &[vec![0, 1, 2, 3]],
        )
        .unwrap();
        let e = enclosure(&mesh, 0.0);
        assert!((e.floor_area_m2 - 200.0).abs() < 1e-12);
        assert!((e.volume_m3 - 800.0).abs() < 1e-12);
        assert!((e.roof_area_m2 - 200.0).abs() < 1e-12);
        assert!((e.roof_sky_form_factor - 1.0).abs() < 1e-12);
        assert!((e.wall_area_m2() - 240.0).abs() < 1e-12);
        // The south wall (y = 0) faces south.
        let south = e.walls.iter().find(|w| w.normal[1] < -0.5).unwrap();
        assert!((south.area_m2 - 40.0).abs() < 1e-12 && south.normal[0].abs() < 1e-12);
        // Reversed faces (clockwise from above): the same walls, still facing out.
        let cw = Mesh::new(mesh.vertices.clone(), &[vec![0, 3, 2, 1]]).unwrap();
        assert!(!faces_up(&cw) && faces_up(&mesh));
        let r = enclosure(&cw, 0.0);
        assert!((r.wall_area_m2() - 240.0).abs() < 1e-12);
        assert!(r
            .walls
            .iter()
            .any(|w| w.normal[1] < -0.5 && w.ends[0][1] == 0.0));
        assert!((r.roof_sky_form_factor - 1.0).abs() < 1e-12);
    }

    #[test]
    fn wall_samples_tile_the_trapezoid() {
        // An edge 10 m long from 0 m to 4 m high: area 20 m2. Samples at 2 m: 5 columns x 2 rows,
        // their areas summing to the trapezoid's, each inside it, in the wall's plane (y = 0).
        let w = Wall {
            area_m2: 20.0,
            normal: [0.0, -1.0],
            ends: [[0.0, 0.0], [10.0, 0.0]],
            heights_m: [0.0, 4.0],
        };
        let s = w.samples(1.0, 2.0);
        assert_eq!(s.len(), w.sample_count(2.0) as usize);
        assert_eq!(s.len(), 10);
        assert!((s.iter().map(|(_, a)| a).sum::<f64>() - 20.0).abs() < 1e-12);
        for ([x, y, z], _) in &s {
            assert!(*y == 0.0 && (0.0..=10.0).contains(x));
            assert!(*z > 1.0 && *z < 1.0 + 0.4 * x, "{x} {z}");
        }
    }

    #[test]
    fn a_gable_roof_volume_is_its_prism() {
        // A ridge at 6 m over a 10 m span, eaves at 2 m, 8 m long: cross-section (2 + 6) / 2 x 10 = 40 m2.
        let v = vec![
            [0.0, 0.0, 2.0],
            [5.0, 0.0, 6.0],
            [10.0, 0.0, 2.0],
            [0.0, 8.0, 2.0],
            [5.0, 8.0, 6.0],
            [10.0, 8.0, 2.0],
        ];
        let mesh = Mesh::new(v, &[vec![0, 1, 4, 3], vec![1, 2, 5, 4]]).unwrap();
        let e = enclosure(&mesh, 0.0);
        assert!((e.volume_m3 - 320.0).abs() < 1e-9, "{}", e.volume_m3);
        // Gable walls: 2 x 40 m2; side walls: 2 x 8 x 2 m2.
        assert!((e.wall_area_m2() - (80.0 + 32.0)).abs() < 1e-9);
        // Both slopes rise 4 m over 5 m: cos(tilt) = 5 / sqrt(41), F_r = (1 + cos) / 2.
        let f_r = (1.0 + 5.0 / 41f64.sqrt()) / 2.0;
        assert!((e.roof_sky_form_factor - f_r).abs() < 1e-12);
    }

    #[test]
    fn vertical_irradiance_by_hand() {
        // Sun due south at 30 degrees altitude on a south wall: cos(30) of the beam.
        let s = 30f64.to_radians();
        let i = vertical_irradiance_isotropic(
            [0.0, -1.0],
            [0.0, -s.cos(), s.sin()],
            800.0,
            100.0,
            500.0,
            0.2,
        );
        assert!((i - (800.0 * s.cos() + 50.0 + 50.0)).abs() < 1e-9);
        // The north wall gets no beam.
        let i = vertical_irradiance_isotropic(
            [0.0, 1.0],
            [0.0, -s.cos(), s.sin()],
            800.0,
            100.0,
            500.0,
            0.2,
        );
        assert!((i - 100.0).abs() < 1e-9);
    }
}
