//! The scene the light analyses trace rays in: the shell as triangles in a bounding volume
//! hierarchy with any context meshes, its plan outline, its ground, and the analysis grid on the
//! work plane under it.

use thiserror::Error;

use crate::kernels::analysis::enclosure::{ground_z, plan_outline, GroundError};
use crate::kernels::analysis::radiation::grid_points;
use crate::kernels::geometry::bvh::Bvh;
use crate::kernels::geometry::mesh::Mesh;

/// The most grid points an analysis uses, so that a tiny grid spacing is a clear error.
pub const MAX_GRID_POINTS: usize = 2_000_000;

/// The most ray casts one analysis may make, so that a legal but extreme combination of grid,
/// sky and rays is a clear error rather than hours of work.
pub const MAX_RAY_CASTS: f64 = 5e10;

/// The shell and its context, ready for ray casting.
pub struct Scene {
    pub vertices: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
    /// How many of `triangles` are the shell's own (the rest is context).
    pub shell_triangles: usize,
    pub bvh: Bvh,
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
    #[error("only {covered} of {total} grid points have the shell above them: the work plane must lie under the shell (link the standing shell, lower `height_m`)")]
    AboveShell { covered: usize, total: usize },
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
        let mut triangles = shell.triangles();
        let shell_triangles = triangles.len();
        for other in context {
            let base = vertices.len() as u32;
            vertices.extend_from_slice(&other.vertices);
            triangles.extend(other.triangles().into_iter().map(|t| t.map(|i| i + base)));
        }
        let bvh =
            Bvh::build(&vertices, &triangles).map_err(|e| SceneError::Geometry(e.to_string()))?;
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
            outline,
            ground_z,
        })
    }

    /// The horizontal grid under the shell at `height_m` above the ground, inside its outline,
    /// at `spacing_m`.
    pub fn grid(&self, spacing_m: f64, height_m: f64) -> Result<Vec<[f64; 3]>, GridError> {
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
        let points = grid_points(&self.outline, self.ground_z + height_m, spacing_m)
            .map_err(|e| GridError::Spacing(e.to_string()))?;
        if points.is_empty() {
            return Err(GridError::Empty);
        }
        // The grid is the floor under the shell: most points must have the shell above them.
        let covered = points
            .iter()
            .filter(|q| self.bvh.any_hit(**q, [0.0, 0.0, 1.0], f64::INFINITY))
            .count();
        if 2 * covered < points.len() {
            return Err(GridError::AboveShell {
                covered,
                total: points.len(),
            });
        }
        Ok(points)
    }
}
