use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, PortType, Value,
};

use super::scene_params::{
    declare_grid_outputs, grid, grid_notes, grid_params, radiance_error, radiance_params,
    radiance_run, scene, set_grid_mesh, set_zone_outputs, Sky,
};
use crate::kernels::analysis::daylight::{daylight_factor, DaylightError, DaylightParams};
use crate::kernels::analysis::radiance;
use crate::kernels::analysis::scene::check_ray_budget;
use crate::kernels::analysis::scene::{Grid, Scene};
use crate::values::MESH;

/// Daylight factor under the shell.
pub struct Daylight;

/// The `engine` param's doc.
const ENGINE_DOC: &str = "Who traces the light. `heliform`: the sky patches and split-flux formula above, for searches. `radiance`: Radiance on the same scene, the reference check (its programs from the folder the environment variable HELIFORM_RADIANCE names, else `rtrace`'s folder on PATH, else the `pyradiance` Python wheel's (`pip install pyradiance`); never from the graph file), in a temporary folder with the time limit `radiance_time_limit_s`: the shell's triangles (`shell_reflectance`), the floor inside the outline (`floor_reflectance`) and the `context` (0.2) as grey Lambertian surfaces, the curtain walls as glazing of `side_transmittance` at every angle and reflectance 0.1; `gensky -c`'s CIE overcast sky over a ground of reflectance 0.2; `rtrace -I` at the grid points with `ambient_bounces`, over the unobstructed horizontal irradiance 7 pi L_z / 9. The daylight factor is Radiance's, with every interreflection; `irc_percent` its mean less the mean sky component of a run with `-ab 1` over a black ground. `sky`, `rays_per_patch` and `obstruction_angle_deg` are the heliform engine's. See docs/environment.md for the calibration of the heliform engine against it.";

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
             (numerical integration 36.2 %; Radiance 6.0a, engine `radiance` with `-ad 16384`, 36.24 %).",
        )
        .input("mesh", PortType::Data(MESH), "The shell.")
        .many_input("context", PortType::Data(MESH), "Other meshes that obstruct the sky.")
        .param(ParamDecl::choice("sky", Sky::Reinhart).doc("Sky subdivision."))
        .param(ParamDecl::integer("rays_per_patch", 4).range(1.0, 16.0).doc("Rays per patch axis for the sky component."))
        .param(ParamDecl::number("shell_reflectance", 0.5).range(0.0, 0.99).doc("Reflectance of the shell's underside (light concrete about 0.5)."))
        .param(ParamDecl::number("floor_reflectance", 0.2).range(0.0, 0.99).doc("Floor reflectance."))
        .param(ParamDecl::number("obstruction_angle_deg", 0.0).range(0.0, 80.0).unit("deg").doc("External obstruction above the horizon, for the IRC."));
        for g in grid_params().into_iter().chain(radiance_params(ENGINE_DOC)) {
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
                "grid_mesh",
                PortType::Data(MESH),
                "The grid under the shell as a mesh at the work plane, one quad per grid point (its cell), with \
                 the face field `df_percent`: the result in 3D under the shell, or to export. Computed only when read.",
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
        if let Some((tools, run)) = radiance_run(ctx)? {
            let params = DaylightParams {
                side_transmittance: p.number("side_transmittance")?,
                shell_reflectance: p.number("shell_reflectance")?,
                floor_reflectance: p.number("floor_reflectance")?,
                floor_z_m: scene.ground_z,
                ..DaylightParams::default()
            };
            // The curtain walls' top: the fast model's enclosure takes the highest vertex.
            let top = scene
                .vertices
                .iter()
                .map(|v| v[2])
                .fold(f64::NEG_INFINITY, f64::max);
            let r = radiance::daylight_factor(&scene, points, top, &params, &run, &tools, ctx)
                .map_err(radiance_error)?;
            let factors = Factors {
                df_percent: r.df_percent,
                mean: r.mean_df_percent,
                min: r.min_df_percent,
                irc: r.irc_percent,
            };
            return outputs(ctx, &scene, &grid, factors);
        }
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
        let factors = Factors {
            df_percent: r.df_percent,
            mean: r.mean_df_percent,
            min: r.min_df_percent,
            irc: r.irc_percent,
        };
        outputs(ctx, &scene, &grid, factors)
    }
}

/// Either engine's daylight factors, percent.
struct Factors {
    df_percent: Vec<f64>,
    mean: f64,
    min: f64,
    irc: f64,
}

/// The node's outputs from either engine's factors.
fn outputs(
    ctx: &EvalContext,
    scene: &Scene,
    grid: &Grid,
    f: Factors,
) -> Result<Outputs, NodeError> {
    let Factors {
        df_percent,
        mean,
        min,
        irc,
    } = f;
    let mut notes = grid_notes(ctx, "Daylight", scene, grid.uncovered, grid.points.len())?;
    let mut out = Outputs::new()
        .with("df_mean_percent", Value::number(mean))
        .with("df_min_percent", Value::number(min))
        .with("irc_percent", Value::number(irc))
        .with("uncovered_points", Value::number(grid.uncovered as f64));
    notes.extend(set_zone_outputs(
        ctx,
        &mut out,
        scene,
        &grid.points,
        &df_percent,
        DF_BY_SIDE,
    )?);
    set_grid_mesh(
        ctx,
        &mut out,
        &grid.points,
        grid.cell_m,
        ("df_percent", "%"),
        &df_percent,
    )?;
    Ok(out
        .with("notes", Value::text(notes.join("\n")))
        .with("df_percent", Value::numbers(df_percent)))
}
