//! The scene the light analyses trace rays in: the shell as triangles in a bounding volume
//! hierarchy with any context meshes, its plan outline, its ground, and the analysis grid on the
//! work plane under it.

use thiserror::Error;

use crate::kernels::analysis::enclosure::{faces_up, ground_z, plan_outline, GroundError};
use crate::kernels::analysis::radiation::grid_cells;
pub use crate::kernels::analysis::radiation::GridLayout;
use crate::kernels::geometry::bvh::Bvh;
use crate::kernels::geometry::mesh::{Field, Mesh, MeshError};

/// The most grid points an analysis uses, so that a tiny grid spacing is a clear error.
pub const MAX_GRID_POINTS: usize = 2_000_000;

/// The most ray casts one analysis may make, so that a legal but extreme combination of grid,
/// sky and rays is a clear error rather than hours of work.
pub const MAX_RAY_CASTS: f64 = 5e10;

/// The shell and its context, ready for ray casting.
pub struct Scene {
    pub vertices: Vec<[f64; 3]>,
    /// The shell's triangles first, wound counter-clockwise seen from above (right-hand normals
    /// up, out of the standing shell) and each starting at its smallest vertex index, so that a
    /// mesh and the same mesh wound the other way make the same scene; then the context's.
    pub triangles: Vec<[u32; 3]>,
    /// How many of `triangles` are the shell's own (the rest is context).
    pub shell_triangles: usize,
    pub bvh: Bvh,
    /// The shell's own triangles when there is context (else `bvh` is the shell's alone): what
    /// decides whether a grid point is under the shell.
    shell_bvh: Option<Bvh>,
    /// The shell's plan outline, counter-clockwise.
    pub outline: Vec<[f64; 2]>,
    /// The ground plane the shell stands on, m.
    pub ground_z: f64,
}

/// Why a shell and its context make no scene.
#[derive(Debug, Error)]
pub enum SceneError {
    /// The shell's geometry (a bounding volume could not be built).
    #[error("{0}")]
    Geometry(String),
    #[error("has no boundary: the analysis grid lies under the shell's outline, so the shell must be open")]
    NoOutline,
    #[error(transparent)]
    Ground(#[from] GroundError),
}

/// Why there is no grid under the shell, by the param that fixes it.
#[derive(Debug, Error, PartialEq)]
pub enum GridError {
    #[error("{spacing_m} m gives about {estimate:.0} points, more than the limit {MAX_GRID_POINTS}; use a coarser grid")]
    TooManyPoints { spacing_m: f64, estimate: f64 },
    #[error("{0}")]
    Spacing(String),
    #[error("no grid point falls inside the shell's outline: use a finer grid")]
    Empty,
    #[error("none of the {total} grid points inside the outline has the shell above it: the work plane must lie under the shell (link the standing shell, lower `height_m`)")]
    AboveShell { total: usize },
}

impl GridError {
    /// The param of the light analyses that fixes it.
    pub fn param(&self) -> &'static str {
        match self {
            GridError::AboveShell { .. } => "height_m",
            _ => "grid_m",
        }
    }
}

/// More ray casts than [`MAX_RAY_CASTS`].
#[derive(Debug, Error, PartialEq)]
#[error("{points} points x {patches} patches x {rays} rays is {casts:.1e} ray casts, above the limit {MAX_RAY_CASTS:.0e}: use a coarser grid, fewer rays or the tregenza sky")]
pub struct RayBudgetError {
    pub points: usize,
    pub patches: usize,
    pub rays: usize,
    pub casts: f64,
}

/// Checks that `points` points tracing `patches` sky patches with `rays_per_patch_axis`² rays
/// each stay within [`MAX_RAY_CASTS`].
pub fn check_ray_budget(
    points: usize,
    patches: usize,
    rays_per_patch_axis: usize,
) -> Result<(), RayBudgetError> {
    let rays = rays_per_patch_axis * rays_per_patch_axis;
    let casts = points as f64 * patches as f64 * rays as f64;
    if casts > MAX_RAY_CASTS {
        return Err(RayBudgetError {
            points,
            patches,
            rays,
            casts,
        });
    }
    Ok(())
}

impl Scene {
    /// The scene of `shell` standing on its ground, with `context` casting shadows.
    pub fn new(shell: &Mesh, context: &[&Mesh]) -> Result<Scene, SceneError> {
        let mut vertices = shell.vertices.clone();
        let up = faces_up(shell);
        let mut triangles: Vec<[u32; 3]> = shell
            .triangles()
            .into_iter()
            .map(|[a, b, c]| {
                let t = if up { [a, b, c] } else { [a, c, b] };
                let first = (0..3).min_by_key(|&k| t[k]).unwrap_or(0);
                [t[first], t[(first + 1) % 3], t[(first + 2) % 3]]
            })
            .collect();
        let shell_triangles = triangles.len();
        for other in context {
            let base = vertices.len() as u32;
            vertices.extend_from_slice(&other.vertices);
            triangles.extend(other.triangles().into_iter().map(|t| t.map(|i| i + base)));
        }
        let bvh =
            Bvh::build(&vertices, &triangles).map_err(|e| SceneError::Geometry(e.to_string()))?;
        let shell_bvh = if context.is_empty() {
            None
        } else {
            Some(
                Bvh::build(&vertices, &triangles[..shell_triangles])
                    .map_err(|e| SceneError::Geometry(e.to_string()))?,
            )
        };
        let outline = plan_outline(shell);
        if outline.len() < 3 {
            return Err(SceneError::NoOutline);
        }
        let ground_z = ground_z(shell)?;
        Ok(Scene {
            vertices,
            triangles,
            shell_triangles,
            bvh,
            shell_bvh,
            outline,
            ground_z,
        })
    }

    /// Whether the shell (not the context) lies straight above `q`.
    pub fn shell_above(&self, q: [f64; 3]) -> bool {
        self.shell_bvh
            .as_ref()
            .unwrap_or(&self.bvh)
            .any_hit(q, [0.0, 0.0, 1.0], f64::INFINITY)
    }

    /// The horizontal grid under the shell at `height_m` above the ground, at `spacing_m`: the
    /// cell centres inside its outline that have the shell straight above them. The others
    /// (under a hole, or where the shell dips below the work plane next to a support) are not
    /// under the shell and are only counted.
    pub fn grid(&self, spacing_m: f64, height_m: f64) -> Result<Grid, GridError> {
        let (lo, hi) = self
            .outline
            .iter()
            .fold(([f64::MAX; 2], [f64::MIN; 2]), |(lo, hi), c| {
                (
                    [lo[0].min(c[0]), lo[1].min(c[1])],
                    [hi[0].max(c[0]), hi[1].max(c[1])],
                )
            });
        let estimate = ((hi[0] - lo[0]) / spacing_m + 1.0) * ((hi[1] - lo[1]) / spacing_m + 1.0);
        if estimate > MAX_GRID_POINTS as f64 {
            return Err(GridError::TooManyPoints {
                spacing_m,
                estimate,
            });
        }
        let (layout, cells) = grid_cells(&self.outline, self.ground_z + height_m, spacing_m)
            .map_err(|e| GridError::Spacing(e.to_string()))?;
        if cells.is_empty() {
            return Err(GridError::Empty);
        }
        let total = cells.len();
        let points: Vec<[f64; 3]> = cells
            .into_iter()
            .map(|(_, q)| q)
            .filter(|q| self.shell_above(*q))
            .collect();
        if points.is_empty() {
            return Err(GridError::AboveShell { total });
        }
        Ok(Grid {
            uncovered: total - points.len(),
            points,
            cell_area_m2: layout.cell_area_m2(),
            cell_m: layout.cell,
        })
    }

    /// Which side of the hall each point is on: within `strip_width_m` of the outline, the
    /// side its nearest outline edge faces (by the edge's outward normal, x east and y north,
    /// so true north when the site is laid out that way); farther in, the core.
    pub fn zones(&self, points: &[[f64; 3]], strip_width_m: f64) -> Vec<Zone> {
        zones(&self.outline, points, strip_width_m)
    }
}

/// The grid's cells as a mesh for viewing and export: one quad of plan size `cell_m` around each
/// point (a cell centre, at the work plane), counter-clockwise seen from above, carrying
/// `values` (one per point, in `unit`) as the face field `name`. The cells share no vertices, so
/// a cell left out (no shell above it) leaves a hole of its own size.
pub fn grid_mesh(
    points: &[[f64; 3]],
    cell_m: [f64; 2],
    name: &str,
    unit: &str,
    values: Vec<f64>,
) -> Result<Mesh, MeshError> {
    let [hx, hy] = [cell_m[0] / 2.0, cell_m[1] / 2.0];
    let mut vertices = Vec::with_capacity(4 * points.len());
    let mut faces = Vec::with_capacity(points.len());
    for (k, p) in points.iter().enumerate() {
        for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            vertices.push([p[0] + sx * hx, p[1] + sy * hy, p[2]]);
        }
        let v = 4 * k as u32;
        faces.push(vec![v, v + 1, v + 2, v + 3]);
    }
    let mut mesh = Mesh::new(vertices, &faces)?;
    mesh.set_face_field(name, Field::new(1, unit, values))?;
    Ok(mesh)
}

/// The grid under the shell.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Points with the shell above them, row-major.
    pub points: Vec<[f64; 3]>,
    /// Plan area each point stands for, m2.
    pub cell_area_m2: f64,
    /// Plan size of each point's cell (x, y), m.
    pub cell_m: [f64; 2],
    /// Points inside the outline without the shell above them, dropped.
    pub uncovered: usize,
}

/// A side strip of the hall or its core.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Zone {
    North,
    East,
    South,
    West,
    Core,
}

impl Zone {
    pub const ALL: [Zone; 5] = [Zone::North, Zone::East, Zone::South, Zone::West, Zone::Core];

    pub fn name(self) -> &'static str {
        match self {
            Zone::North => "north",
            Zone::East => "east",
            Zone::South => "south",
            Zone::West => "west",
            Zone::Core => "core",
        }
    }

    /// The side an outward horizontal normal faces, by quadrants centred on the four
    /// directions (a wall facing north-north-east is north).
    pub fn facing(normal: [f64; 2]) -> Zone {
        let azimuth = normal[0].atan2(normal[1]).to_degrees().rem_euclid(360.0);
        match azimuth {
            a if !(45.0..315.0).contains(&a) => Zone::North,
            a if a < 135.0 => Zone::East,
            a if a < 225.0 => Zone::South,
            _ => Zone::West,
        }
    }
}

/// [`Scene::zones`] for a counter-clockwise `outline`.
pub fn zones(outline: &[[f64; 2]], points: &[[f64; 3]], strip_width_m: f64) -> Vec<Zone> {
    let n = outline.len();
    points
        .iter()
        .map(|q| {
            let mut best = (f64::INFINITY, Zone::Core);
            for i in 0..n {
                let (a, b) = (outline[i], outline[(i + 1) % n]);
                let e = [b[0] - a[0], b[1] - a[1]];
                let len2 = e[0] * e[0] + e[1] * e[1];
                if len2 <= 0.0 {
                    continue;
                }
                let s = (((q[0] - a[0]) * e[0] + (q[1] - a[1]) * e[1]) / len2).clamp(0.0, 1.0);
                let d = (q[0] - a[0] - s * e[0]).hypot(q[1] - a[1] - s * e[1]);
                if d < best.0 {
                    // Outward of a counter-clockwise outline: the right of each edge.
                    best = (d, Zone::facing([e[1], -e[0]]));
                }
            }
            if best.0 < strip_width_m {
                best.1
            } else {
                Zone::Core
            }
        })
        .collect()
}

/// Mean of `values` per [`Zone::ALL`] and how many points each has (a zone without points has
/// no mean).
pub fn zone_means(zones: &[Zone], values: &[f64]) -> [(Option<f64>, usize); 5] {
    let mut sum = [0.0; 5];
    let mut count = [0usize; 5];
    for (z, v) in zones.iter().zip(values) {
        let k = Zone::ALL.iter().position(|x| x == z).unwrap_or(4);
        sum[k] += v;
        count[k] += 1;
    }
    std::array::from_fn(|k| ((count[k] > 0).then(|| sum[k] / count[k] as f64), count[k]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_mesh_tiles_the_outline_with_one_upward_cell_per_point() {
        // A 10 x 6 m rectangle at a 2 m spacing: 5 x 3 cells of 2 x 2 m, which tile it exactly.
        let rect = [[0.0, 0.0], [10.0, 0.0], [10.0, 6.0], [0.0, 6.0]];
        let (layout, cells) = grid_cells(&rect, 1.0, 2.0).unwrap();
        let points: Vec<[f64; 3]> = cells.into_iter().map(|(_, q)| q).collect();
        let values: Vec<f64> = (0..points.len()).map(|k| k as f64).collect();
        let mesh = grid_mesh(&points, layout.cell, "df_percent", "%", values.clone()).unwrap();
        assert_eq!(mesh.face_count(), 15);
        assert!((mesh.area() - 60.0).abs() < 1e-12, "{}", mesh.area());
        for (f, p) in points.iter().enumerate() {
            let n = mesh.face_normal(f);
            assert!((n[2] - 1.0).abs() < 1e-12, "face {f} faces {n:?}");
            let c = mesh.face(f).iter().fold([0.0; 3], |c, &v| {
                let q = mesh.vertices[v as usize];
                [c[0] + q[0] / 4.0, c[1] + q[1] / 4.0, c[2] + q[2] / 4.0]
            });
            assert!((0..3).all(|k| (c[k] - p[k]).abs() < 1e-12), "{c:?} {p:?}");
        }
        let field = &mesh.face_fields["df_percent"];
        assert_eq!((field.unit.as_str(), &field.values), ("%", &values));
        assert!(grid_mesh(&points, layout.cell, "x", "", vec![0.0]).is_err());
    }

    #[test]
    fn points_belong_to_the_side_their_nearest_edge_faces() {
        // A 30 x 20 m rectangle, x east, y north, strips 4 m deep.
        let rect = [[0.0, 0.0], [30.0, 0.0], [30.0, 20.0], [0.0, 20.0]];
        let points = [
            [15.0, 1.0, 0.0],
            [15.0, 19.0, 0.0],
            [1.0, 10.0, 0.0],
            [29.0, 10.0, 0.0],
            [15.0, 10.0, 0.0],
            [2.0, 1.0, 0.0],
            [4.5, 10.0, 0.0],
        ];
        use Zone::*;
        assert_eq!(
            zones(&rect, &points, 4.0),
            [South, North, West, East, Core, South, Core]
        );
        // The same square turned 30 degrees anticlockwise: its sides face azimuths 330 (north),
        // 60 (east), 150 (south) and 240 (west); a point 1 m inside the middle of each.
        let (s, c) = (30f64.to_radians().sin(), 30f64.to_radians().cos());
        let turn = |x: f64, y: f64| [c * x - s * y, s * x + c * y];
        let square = [
            turn(-10.0, -10.0),
            turn(10.0, -10.0),
            turn(10.0, 10.0),
            turn(-10.0, 10.0),
        ];
        let inside =
            [(0.0, -9.0), (9.0, 0.0), (0.0, 9.0), (-9.0, 0.0), (0.0, 0.0)].map(|(x, y)| {
                let p = turn(x, y);
                [p[0], p[1], 0.0]
            });
        assert_eq!(
            zones(&square, &inside, 4.0),
            [South, East, North, West, Core]
        );
        assert_eq!(
            zone_means(&[South, South, Core], &[1.0, 3.0, 5.0]),
            [
                (None, 0),
                (None, 0),
                (Some(2.0), 2),
                (None, 0),
                (Some(5.0), 1)
            ]
        );
    }
}
