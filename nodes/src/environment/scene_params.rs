//! What the Radiation and Daylight nodes share: the sky choice, the grid params, and the scene
//! and grid read from their inputs and params.

use heliform_graph::{EvalContext, NodeError, ParamDecl};
use serde::{Deserialize, Serialize};

use crate::kernels::analysis::scene::{GridError, Scene};
use crate::kernels::climate::sky::SkySubdivision;
use crate::kernels::geometry::mesh::Mesh;

/// The `sky` param of Radiation and Daylight.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sky {
    /// 145 patches.
    Tregenza,
    /// Reinhart MF:2, 577 patches.
    Reinhart,
}

impl Sky {
    pub fn subdivision(self) -> SkySubdivision {
        match self {
            Sky::Tregenza => SkySubdivision::Tregenza,
            Sky::Reinhart => SkySubdivision::Reinhart { mf: 2 },
        }
    }

    pub fn patch_count(self) -> usize {
        self.subdivision()
            .patch_count()
            .expect("both choices are valid subdivisions")
    }
}

/// The grid params both nodes declare, with the same names, units and ranges.
pub fn grid_params() -> [ParamDecl; 3] {
    [
        ParamDecl::number("grid_m", 2.0)
            .range(0.05, 100.0)
            .unit("m")
            .doc("Spacing of the analysis grid under the shell: the largest side of its cells, which tile the shell's plan bounding box (also the spacing of the curtain-wall samples in Radiation)."),
        ParamDecl::number("height_m", 1.0)
            .range(-100.0, 100.0)
            .unit("m")
            .doc("Height of the grid above the ground (the work plane)."),
        ParamDecl::number("side_transmittance", 0.8)
            .range(0.0, 1.0)
            .doc("Transmittance of the curtain walls closing the sides (0: opaque, 1: open)."),
    ]
}

/// The scene of the linked shell and `context` meshes.
pub fn scene(ctx: &EvalContext) -> Result<Scene, NodeError> {
    let mesh: &Mesh = ctx.data("mesh")?;
    let context = ctx
        .inputs("context")?
        .iter()
        .enumerate()
        .map(|(k, other)| {
            other
                .downcast::<Mesh>()
                .ok_or_else(|| NodeError::input("context", format!("link {k} is not a mesh")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Scene::new(mesh, &context).map_err(|e| NodeError::input("mesh", e))
}

/// The grid under the shell from the grid params.
pub fn grid(ctx: &EvalContext, scene: &Scene) -> Result<Vec<[f64; 3]>, NodeError> {
    let p = ctx.params();
    scene
        .grid(p.number("grid_m")?, p.number("height_m")?)
        .map_err(grid_error)
}

pub fn grid_error(e: GridError) -> NodeError {
    NodeError::param(e.param(), e)
}
