use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, PortType, Value,
};

use super::scene_params::{
    declare_grid_outputs, grid, grid_notes, grid_params, scene, set_zone_outputs, Sky,
};
use crate::kernels::analysis::daylight::{daylight_factor, DaylightError, DaylightParams};
use crate::kernels::analysis::scene::check_ray_budget;
use crate::values::MESH;

/// Daylight factor under the shell.
pub struct Daylight;

/// The per-side outputs.
const DF_BY_SIDE: [&str; 5] = [
    "df_north_percent",
    "df_east_percent",
    "df_south_percent",
    "df_west_percent",
    "df_core_percent",
];

impl NodeType for Daylight {
    fn declare(&self) -> NodeDecl {
        let mut d = NodeDecl::new(
            "Daylight",
            1,
            "Environment",
            "Daylight factor on the grid under the shell under the CIE standard overcast sky, L(gamma) = L_z (1 + 2 \
             sin gamma) / 3: the sky component is the illuminance from the sky patches a grid point sees through the \
             curtain-walled sides (transmittance `side_transmittance`), over the unobstructed horizontal illuminance; \
             the internally reflected component is the BRE split-flux formula IRC = 0.85 W / (A (1 - R)) (C R_fw + 5 \
             R_cw) with W the side openings' area, A all internal surfaces, R their area-weighted reflectance, R_fw \
             floor and lower half of the openings, R_cw the shell and upper half, C from the obstruction angle (BRE \
             table, as tabulated by the BRE and reproduced by two independent open daylight calculators), times the glazing transmittance; it is one value for the whole space. \
             Only grid points with the shell straight above them count (the others, under holes or where the shell \
             dips below the work plane next to a support, are left out and counted in `uncovered_points`). \
             Checked: the sky component 5 m under a black 10 x 10 m plate is 36.35 % with `reinhart` and 4 x 4 rays \
             (numerical integration 36.2 %, Radiance 36.13 %).",
        )
        .input("mesh", PortType::Data(MESH), "The shell.")
        .many_input("context", PortType::Data(MESH), "Other meshes that obstruct the sky.")
        .param(ParamDecl::choice("sky", Sky::Reinhart).doc("Sky subdivision."))
        .param(ParamDecl::integer("rays_per_patch", 4).range(1.0, 16.0).doc("Rays per patch axis for the sky component."))
        .param(ParamDecl::number("shell_reflectance", 0.5).range(0.0, 0.99).doc("Reflectance of the shell's underside (light concrete about 0.5)."))
        .param(ParamDecl::number("floor_reflectance", 0.2).range(0.0, 0.99).doc("Floor reflectance."))
        .param(ParamDecl::number("obstruction_angle_deg", 0.0).range(0.0, 80.0).unit("deg").doc("External obstruction above the horizon, for the IRC."));
        for g in grid_params() {
            d = d.param(g);
        }
        let d = d
            .output(
                "df_mean_percent",
                PortType::Number,
                "Mean daylight factor on the grid.",
            )
            .output(
                "df_min_percent",
                PortType::Number,
                "Smallest daylight factor on the grid.",
            )
            .output(
                "df_percent",
                PortType::Numbers,
                "Daylight factor per grid point.",
            )
            .output(
                "irc_percent",
                PortType::Number,
                "The internally reflected component (the same at every point).",
            );
        declare_grid_outputs(d, DF_BY_SIDE)
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let p = ctx.params();
        let scene = scene(ctx)?;
        let grid = grid(ctx, &scene)?;
        let points = &grid.points;
        check_ray_budget(
            points.len(),
            p.choice::<Sky>("sky")?.patch_count(),
            p.integer("rays_per_patch")? as usize,
        )
        .map_err(|e| NodeError::param("grid_m", e))?;
        let params = DaylightParams {
            subdivision: p.choice::<Sky>("sky")?.subdivision(),
            rays_per_patch_axis: p.integer("rays_per_patch")? as usize,
            side_transmittance: p.number("side_transmittance")?,
            shell_reflectance: p.number("shell_reflectance")?,
            floor_reflectance: p.number("floor_reflectance")?,
            obstruction_angle_deg: p.number("obstruction_angle_deg")?,
            floor_z_m: scene.ground_z,
            ..DaylightParams::default()
        };
        let shell = &scene.triangles[..scene.shell_triangles];
        let r = daylight_factor(
            points,
            &scene.vertices,
            shell,
            &scene.bvh,
            Some(&scene.outline),
            &params,
            ctx,
        )
        .map_err(|e| match e {
            DaylightError::Cancelled(_) => NodeError::Cancelled,
            e => NodeError::failed(e),
        })?;
        let mut notes = grid_notes(ctx, "Daylight", &scene, grid.uncovered, points.len())?;
        let mut out = Outputs::new()
            .with("df_mean_percent", Value::number(r.mean_df_percent))
            .with("df_min_percent", Value::number(r.min_df_percent))
            .with("irc_percent", Value::number(r.irc_percent))
            .with("uncovered_points", Value::number(grid.uncovered as f64));
        notes.extend(set_zone_outputs(
            ctx,
            &mut out,
            &scene,
            points,
            &r.df_percent,
            DF_BY_SIDE,
        )?);
        Ok(out
            .with("notes", Value::text(notes.join("\n")))
            .with("df_percent", Value::numbers(r.df_percent)))
    }
}
