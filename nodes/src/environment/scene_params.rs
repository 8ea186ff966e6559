//! What the Radiation and Daylight nodes share: the sky choice, the grid params, and the scene
//! and grid read from their inputs and params.

use heliform_graph::{EvalContext, NodeDecl, NodeError, Outputs, ParamDecl, PortType, Value};
use serde::{Deserialize, Serialize};

use crate::kernels::analysis::enclosure::lowest_free_edge;
use crate::kernels::analysis::radiance::{
    find_radiance, Ambient, RadianceError, RadianceTools, Run,
};
use crate::kernels::analysis::scene::{grid_mesh, zone_means, Grid, GridError, Scene, Zone};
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
pub fn grid_params() -> [ParamDecl; 4] {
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
        ParamDecl::number("strip_width_m", STRIP_WIDTH_M)
            .range(0.0, 1000.0)
            .unit("m")
            .doc("Depth of the side strips of the per-side outputs: grid points nearer the outline than this belong to the side their nearest edge faces (north, east, south, west by the outward normal, y north), the others to the core. Default 4.57 m, the 15 ft perimeter-zone depth of ASHRAE 90.1 Appendix G (Table G3.1, thermal blocks)."),
    ]
}

/// Default depth of the side strips, m: 15 ft, the perimeter zones of ASHRAE 90.1 Appendix G.
pub const STRIP_WIDTH_M: f64 = 4.572;

/// Boundary vertices within this of the ground stand on it (they end a free edge), m.
const ON_GROUND_M: f64 = 0.01;

/// Declares what both nodes say about their grid: `uncovered_points`, `notes` and the per-side
/// outputs `names` (north, east, south, west, core).
pub fn declare_grid_outputs(d: NodeDecl, names: [&'static str; 5]) -> NodeDecl {
    let mut d = d        .output(
            "uncovered_points",
            PortType::Number,
            "Grid points inside the outline without the shell above them, left out of every metric.",
        )
        .output(
            "notes",
            PortType::Text,
            "What the metrics leave out, one per line: uncovered grid points, a work plane above the lowest free edge, a side strip without points; empty otherwise.",
        );
    const DOCS: [&str; 5] = [
        "Mean over the grid points of the north side's strip (`strip_width_m` deep); unset when none falls in it.",
        "Mean over the east side's strip; unset when no grid point falls in it.",
        "Mean over the south side's strip; unset when no grid point falls in it.",
        "Mean over the west side's strip; unset when no grid point falls in it.",
        "Mean over the core (grid points at least `strip_width_m` from the outline); unset when none falls in it.",
    ];
    for (name, doc) in names.into_iter().zip(DOCS) {
        d = d.optional_output(name, PortType::Number, doc);
    }
    d
}

/// Sets `grid_mesh` when it is read: the cells of `cell_m` around `points` with `values` as the
/// face field `field` in `unit`.
pub fn set_grid_mesh(
    ctx: &EvalContext,
    out: &mut Outputs,
    points: &[[f64; 3]],
    cell_m: [f64; 2],
    (field, unit): (&str, &str),
    values: &[f64],
) -> Result<(), NodeError> {
    if ctx.wants("grid_mesh") {
        let mesh =
            grid_mesh(points, cell_m, field, unit, values.to_vec()).map_err(NodeError::failed)?;
        out.set("grid_mesh", Value::data(mesh));
    }
    Ok(())
}

/// Sets the per-side means of `values` (one per point of `points`) on `names`, leaving a side
/// without points unset; returns a note for each such side.
pub fn set_zone_outputs(
    ctx: &EvalContext,
    out: &mut Outputs,
    scene: &Scene,
    points: &[[f64; 3]],
    values: &[f64],
    names: [&'static str; 5],
) -> Result<Vec<String>, NodeError> {
    let strip = ctx.params().number("strip_width_m")?;
    let zones = scene.zones(points, strip);
    let mut notes = Vec::new();
    for ((zone, (mean, _)), name) in Zone::ALL.iter().zip(zone_means(&zones, values)).zip(names) {
        match mean {
            Some(m) => out.set(name, Value::number(m)),
            None => notes.push(format!(
                "no grid point falls in the {} zone (`strip_width_m` = {strip} m): `{name}` is unset",
                zone.name()
            )),
        }
    }
    Ok(notes)
}

/// What the node `node` should say about its grid: points left out, and a work plane above the
/// lowest free edge.
pub fn grid_notes(
    ctx: &EvalContext,
    node: &str,
    scene: &Scene,
    uncovered: usize,
    covered: usize,
) -> Result<Vec<String>, NodeError> {
    let mesh: &Mesh = ctx.data("mesh")?;
    let height = ctx.params().number("height_m")?;
    let mut notes = Vec::new();
    if uncovered > 0 {
        notes.push(format!(
            "{node}: {} of {} grid points inside the outline have no shell above them (under a hole, or where the shell dips below the work plane next to a support) and are left out of every metric (`uncovered_points`)",
            uncovered,
            uncovered + covered
        ));
    }
    if let Some((top, at)) = lowest_free_edge(mesh, scene.ground_z, ON_GROUND_M) {
        if height > top {
            notes.push(format!(
                "{node}: the work plane (`height_m` = {height} m) is above the lowest free edge, which rises only {top:.2} m above the ground at ({:.1}, {:.1}): that opening lies wholly below the work plane; lower `height_m` under {top:.2} m to see it",
                at[0], at[1]
            ));
        }
    }
    Ok(notes)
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
pub fn grid(ctx: &EvalContext, scene: &Scene) -> Result<Grid, NodeError> {
    let p = ctx.params();
    scene
        .grid(p.number("grid_m")?, p.number("height_m")?)
        .map_err(grid_error)
}

pub fn grid_error(e: GridError) -> NodeError {
    NodeError::param(e.param(), e)
}

/// The `engine` param of Radiation and Daylight: who traces the light.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LightEngine {
    /// The fast ray caster, for searches.
    Heliform,
    /// Radiance on the same scene, the reference check.
    Radiance,
}

/// The params both nodes declare for the Radiance engine; `engine_doc` says what the node's
/// Radiance run computes.
pub fn radiance_params(engine_doc: &'static str) -> [ParamDecl; 5] {
    let a = Ambient::default();
    [
        ParamDecl::choice("engine", LightEngine::Heliform).doc(engine_doc),
        ParamDecl::integer("ambient_bounces", a.bounces as i64)
            .range(2.0, 16.0)
            .doc("Radiance's ambient bounces (`-ab`) with interreflection (engine radiance only; without it 1: the sky seen directly)."),
        ParamDecl::integer("ambient_divisions", a.divisions as i64)
            .range(64.0, 1_000_000.0)
            .doc("Radiance's ambient divisions (`-ad`): hemisphere samples per point at the first bounce, no ambient cache (engine radiance only). 2048 scatters a single point's sky component by about 0.6 %; grid means much less."),
        ParamDecl::number("limit_weight", a.limit_weight)
            .range(1e-9, 0.5)
            .doc("Radiance's limit weight (`-lw`): rays of less weight end by Russian roulette (engine radiance only)."),
        ParamDecl::number("radiance_time_limit_s", 1800.0)
            .range(1.0, 86_400.0)
            .unit("s")
            .doc("Time allowed to the whole Radiance run; past it the programs are stopped and the node fails (engine radiance only)."),
    ]
}

/// The Radiance programs and run settings when the node's `engine` is `radiance`.
pub fn radiance_run(ctx: &EvalContext) -> Result<Option<(RadianceTools, Run)>, NodeError> {
    let p = ctx.params();
    if p.choice::<LightEngine>("engine")? == LightEngine::Heliform {
        return Ok(None);
    }
    let tools = find_radiance().map_err(|e| NodeError::param("engine", e))?;
    let run = Run {
        ambient: Ambient {
            bounces: p.integer("ambient_bounces")? as u32,
            divisions: p.integer("ambient_divisions")? as u32,
            limit_weight: p.number("limit_weight")?,
        },
        limit_s: p.number("radiance_time_limit_s")?,
    };
    Ok(Some((tools, run)))
}

/// A Radiance error as the node's: on the param or input that fixes it.
pub fn radiance_error(e: RadianceError) -> NodeError {
    match e {
        RadianceError::Grid(g) => grid_error(g),
        RadianceError::Mesh(m) => NodeError::input("mesh", m),
        RadianceError::Weather(m) => NodeError::input("weather", m),
        RadianceError::BadParam { name, .. } => NodeError::param(name, e),
        RadianceError::Timeout { .. } => NodeError::param("radiance_time_limit_s", e),
        RadianceError::NotFound { .. } => NodeError::param("engine", e),
        RadianceError::Cancelled => NodeError::Cancelled,
        e => NodeError::failed(e),
    }
}
