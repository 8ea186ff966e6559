use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, PortType, Value,
};

use super::scene_params::{
    declare_grid_outputs, grid_error, grid_notes, grid_params, radiance_error, radiance_params,
    radiance_run, scene, set_grid_mesh, set_zone_outputs, Sky,
};
use crate::kernels::analysis::radiance;
use serde::{Deserialize, Serialize};

use crate::kernels::analysis::radiation::interreflection::{GatherDirections, Reflection};
use crate::kernels::analysis::radiation::shell::{
    analyse, ShellRadiationError, ShellRadiationOptions,
};
use crate::kernels::analysis::radiation::{GridLayout, RayOptions};
use crate::kernels::climate::sky::{
    diffuse_skies, DirectMode, HourlyInput, SkyError, SkyOptions, WeatherSky,
};
use crate::kernels::geometry::mesh::{Field, Mesh};
use crate::values::{WeatherData, MESH, WEATHER};

/// Annual solar irradiation on the shell and on the floor under it.
pub struct Radiation;

/// The `engine` param's doc.
const ENGINE_DOC: &str = "Who traces the light. `heliform`: the ray caster above, for searches. `radiance`: Radiance on the same scene, the reference check (its programs from the folder the environment variable HELIFORM_RADIANCE names, else `rtrace`'s folder on PATH, else the `pyradiance` Python wheel's (`pip install pyradiance`); never from the graph file), in a temporary folder with the time limit `radiance_time_limit_s`: the shell's triangles, the floor inside the outline and the `context` as grey Lambertian surfaces, the curtain walls (for the grid) as glazing of `side_transmittance` at every angle; the year's hourly sky by `gendaymtx` (Perez, the sun spread to its nearest patches, `sky`'s patches, the ground of `ground_reflectance`) from the weather, times `rcontrib`'s daylight coefficients at the triangles' centroids, the grid points and the wall samples. Without `interreflection`, `-ab 1` (the sky and ground seen directly); with it, `ambient_bounces` with every surface reflecting (the shell both sides `underside_reflectance`, the floor `floor_reflectance`, the context `ground_reflectance`), on and under the shell, and `below_reflected_kwh_m2` the difference to a direct run. `direct`, `rays_per_patch` and `reflection_directions` are the heliform engine's. See docs/environment.md for the calibration of the heliform engine against it.";

/// The outputs that read the grid's irradiation (with the per-side ones): the grid is traced
/// only when one of them is wanted. The notes name the per-side means left unset.
const UNDER_SHELL: [&str; 6] = [
    "below_shell_kwh",
    "below_shell_kwh_m2",
    "below_reflected_kwh_m2",
    "below_grid_kwh_m2",
    "grid_mesh",
    "notes",
];

/// The per-side outputs of the grid under the shell.
const BELOW_BY_SIDE: [&str; 5] = [
    "below_north_kwh_m2",
    "below_east_kwh_m2",
    "below_south_kwh_m2",
    "below_west_kwh_m2",
    "below_core_kwh_m2",
];

/// How the direct beam reaches the points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Direct {
    /// Spread to the sky patches nearest the sun (gendaymtx).
    Patches,
    /// Traced to each hour's sun position.
    Sun,
}

impl NodeType for Radiation {
    fn declare(&self) -> NodeDecl {
        let mut d = NodeDecl::new(
            "Radiation",
            1,
            "Environment",
            "Irradiation over the weather file's year from a cumulative sky: the dome divided into patches (`sky`: \
             `tregenza`, 145, or `reinhart` MF:2, 577: a speed/accuracy trade), each hour's diffuse radiance \
             distributed with the Perez all-weather model (Perez, Seals and Michalsky 1993, as Radiance's gendaymtx) \
             and normalised to the hour's diffuse horizontal value; the direct part either spread to the patches \
             nearest the sun (`direct: patches`, as gendaymtx) or traced to each hour's true sun position (`direct: \
             sun`); ground-reflected radiation with `ground_reflectance` (isotropic, not shaded). Occlusion by the \
             shell itself and any `context` meshes by ray casting against a bounding volume hierarchy. On the shell: \
             per face at its centroid, facing up (outward). Under the shell: a horizontal grid at `height_m` with \
             spacing `grid_m` inside the shell's plan outline, seen through the curtain-walled sides with \
             transmittance `side_transmittance`; only grid points with the shell straight above them count (the \
             others, under holes or where the shell dips below the work plane next to a support, are left out and \
             counted in `uncovered_points`). With `interreflection`, the light the shell's underside reflects onto \
             the grid is added: the underside (`underside_reflectance`, Lambertian) receives the sky through the \
             walls and what the floor (`floor_reflectance`) reflects of its own direct light, and one reflection \
             of that reaches each point (shell-to-shell and wall reflections left out, so a lower bound; checked \
             against the view factor of a point to a parallel rectangle, Howell B-3). Checked against the EPW's global horizontal sum (within 0.3 % with \
             `sun`), the analytic view factor under a plate (0.4459) and pvlib's Perez transposition (within 0.6 %).",
        )
        .input("mesh", PortType::Data(MESH), "The shell.")
        .input("weather", PortType::Data(WEATHER), "Hourly direct normal, diffuse and global horizontal irradiation.")
        .many_input("context", PortType::Data(MESH), "Other meshes that cast shadows (neighbouring buildings, terrain).")
        .param(ParamDecl::choice("sky", Sky::Tregenza).doc("Sky subdivision: `tregenza` (145 patches, faster) or `reinhart` (577)."))
        .param(ParamDecl::choice("direct", Direct::Patches).doc("Direct radiation by sky patch (fast) or by the true sun positions (accurate shadows)."))
        .param(ParamDecl::number("ground_reflectance", 0.2).range(0.0, 1.0).doc("Ground albedo."))
        .param(ParamDecl::integer("rays_per_patch", 1).range(1.0, 16.0).doc("Rays per patch axis (1: one ray through each patch centre)."))
        .param(ParamDecl::bool("interreflection", true).doc("Add the light the shell's underside reflects onto the grid (off: the direct sky only, through the walls)."))
        .param(ParamDecl::number("floor_reflectance", 0.2).range(0.0, 0.99).doc("Solar reflectance of the floor for the interreflection (0.2: the floor value of the ASHRAE/IES Advanced Energy Design Guides, the low end of the 0.2 to 0.4 range EN 12464-1 4.2.2 recommends)."))
        .param(ParamDecl::number("underside_reflectance", 0.5).range(0.0, 0.99).doc("Reflectance of the shell's underside for the interreflection (light unpainted concrete about 0.5, as Daylight's `shell_reflectance`)."))
        .param(ParamDecl::choice("reflection_directions", GatherDirections::Coarse).doc("How finely the interreflection's gather directions sample the sphere, the accuracy knob of its cost: `coarse` (592 per hemisphere), `standard` (2,320) or `fine` (9,232). On the Heimberg shells against `standard`: `coarse` moves every mean and total by under 0.5 % (the reflected part 0.45 %, the below-shell mean 0.1 %) and single grid points by up to 4.5 %, for about 20 % of the node's time; `fine` costs about 1.7x. The table is in docs/environment.md."));
        for g in grid_params().into_iter().chain(radiance_params(ENGINE_DOC)) {
            d = d.param(g);
        }
        let d = d.output(
            "on_shell_kwh",
            PortType::Number,
            "Annual irradiation incident on the shell's outer surface.",
        )
        .output(
            "on_shell_kwh_m2",
            PortType::Number,
            "The same per square metre of shell.",
        )
        .output(
            "below_shell_kwh",
            PortType::Number,
            "Annual irradiation on the grid under the shell, times the plan area of its points (`below_area_m2`).",
        )
        .output(
            "below_shell_kwh_m2",
            PortType::Number,
            "Mean annual irradiation on the grid under the shell (direct plus, with `interreflection`, reflected).",
        )
        .output(
            "below_reflected_kwh_m2",
            PortType::Number,
            "The part of `below_shell_kwh_m2` the underside reflects (0 without `interreflection`).",
        )
        .output(
            "below_area_m2",
            PortType::Number,
            "Plan area the grid points under the shell stand for (their cells).",
        )

        .output(
            "mesh",
            PortType::Data(MESH),
            "The shell with the face field `irradiation_kwh_m2`.",
        )
        .output(
            "below_grid_kwh_m2",
            PortType::Numbers,
            "Per grid point under the shell (direct plus reflected).",
        )
        .output(
            "below_grid_points",
            PortType::Json,
            "The grid points, [x, y, z] in m.",
        )
        .output(
            "grid_mesh",
            PortType::Data(MESH),
            "The grid under the shell as a mesh at the work plane, one quad per grid point (its cell), with the \
             face field `below_grid_kwh_m2`: the result in 3D under the shell, or to export. Computed only when read.",
        )
        .output(
            "wall_irradiance_w_m2",
            PortType::Numbers,
            "Hourly irradiance on the outer faces of the curtain walls (the openings between the shell's free \
             edges and the ground, as the Energy node closes them), area-weighted over all walls, W/m2 (Wh/m2 \
             in each hour): each hour's Perez sky, direct as `direct`, shaded by the shell and `context`, \
             sampled every `grid_m` along and up each wall; ground reflection unshaded; 0 when the shell has no walls. Link it to Energy's \
             `wall_irradiance_w_m2` for solar gains that see the shell's shading. Computed only when read.",
        )
        .output(
            "roof_irradiance_w_m2",
            PortType::Numbers,
            "Hourly irradiance on the shell's outer surface, area-weighted over its faces, W/m2 (Wh/m2 in \
             each hour), the shell shading itself and shaded by `context`: link it to Energy's \
             `roof_irradiance_w_m2` for the solar heat the roof absorbs. Computed only when read.",
        )
        .output(
            "wall_kwh_m2",
            PortType::Number,
            "Annual irradiation on the curtain walls per square metre of wall (the sum of \
             `wall_irradiance_w_m2`). Computed only when read.",
        );
        declare_grid_outputs(d, BELOW_BY_SIDE)
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let interreflection = if ctx.params().bool("interreflection")? {
            Some(Reflection {
                floor: ctx.params().number("floor_reflectance")?,
                underside: ctx.params().number("underside_reflectance")?,
                directions: ctx.params().choice("reflection_directions")?,
            })
        } else {
            None
        };
        let p = ctx.params();
        let w: &WeatherData = ctx.data("weather")?;
        let hours = w
            .skies
            .sun(|| WeatherSky::from_weather(&w.weather, w.timestamps))
            .map_err(|e| NodeError::input("weather", e))?;
        let direct = match p.choice("direct")? {
            Direct::Sun => DirectMode::Sun,
            Direct::Patches => DirectMode::Patches { nearest: 1 },
        };
        let options = ShellRadiationOptions {
            sky: SkyOptions {
                subdivision: p.choice::<Sky>("sky")?.subdivision(),
                direct,
                ground_reflectance: p.number("ground_reflectance")?,
                ..SkyOptions::default()
            },
            rays: RayOptions {
                rays_per_patch_axis: p.integer("rays_per_patch")? as usize,
                ..RayOptions::default()
            },
            grid_m: p.number("grid_m")?,
            height_m: p.number("height_m")?,
            side_transmittance: p.number("side_transmittance")?,
            wall_series: ctx.wants("wall_irradiance_w_m2") || ctx.wants("wall_kwh_m2"),
            roof_series: ctx.wants("roof_irradiance_w_m2"),
            under_shell: UNDER_SHELL
                .iter()
                .chain(&BELOW_BY_SIDE)
                .any(|o| ctx.wants(o)),
            interreflection,
        };
        let mesh: &Mesh = ctx.data("mesh")?;
        let scene = scene(ctx)?;
        let radiance = radiance_run(ctx)?;
        let r = match &radiance {
            None => {
                // The year's diffuse skies depend on the weather and the sky's discretisation
                // only: kept with the weather value, shared by every reader of it.
                let diffuse = w
                    .skies
                    .diffuse(options.sky.subdivision, options.sky.perez_samples, || {
                        diffuse_skies(&hours.input(), &options.sky, ctx)
                    })
                    .map_err(|e| match e {
                        SkyError::Cancelled(_) => NodeError::Cancelled,
                        e => NodeError::input("weather", e),
                    })?;
                let input = HourlyInput {
                    diffuse: Some(&diffuse),
                    ..hours.input()
                };
                analyse(&scene, mesh, &input, &options, ctx).map_err(|e| match e {
                    ShellRadiationError::Mesh(m) => NodeError::input("mesh", m),
                    ShellRadiationError::Grid(g) => grid_error(g),
                    ShellRadiationError::RayBudget(b) => NodeError::param("grid_m", b),
                    ShellRadiationError::Weather(m) => NodeError::input("weather", m),
                    ShellRadiationError::Model(m) => NodeError::failed(m),
                    ShellRadiationError::Cancelled(_) => NodeError::Cancelled,
                })?
            }
            Some((tools, run)) => radiance::shell_radiation(
                &scene,
                mesh,
                &w.weather,
                w.timestamps,
                &options,
                run,
                tools,
                ctx,
            )
            .map_err(radiance_error)?,
        };
        let mut shaded = mesh.clone();
        shaded
            .set_face_field(
                "irradiation_kwh_m2",
                Field {
                    components: 1,
                    unit: "kWh/m2".into(),
                    values: r.face_kwh_m2,
                },
            )
            .map_err(NodeError::failed)?;
        let mut out = Outputs::new()
            .with("on_shell_kwh", Value::number(r.on_shell_kwh))
            .with(
                "on_shell_kwh_m2",
                Value::number(r.on_shell_kwh / r.shell_area_m2.max(f64::MIN_POSITIVE)),
            )
            .with("below_area_m2", Value::number(r.covered_area_m2))
            .with("uncovered_points", Value::number(r.uncovered_points as f64))
            .with("mesh", Value::data(shaded));
        if let Some(under) = &r.under {
            let reflected = under
                .reflected_kwh_m2
                .as_ref()
                .map_or(0.0, |v| v.iter().sum::<f64>() / v.len() as f64);
            out.set(
                "below_shell_kwh",
                Value::number(under.mean_below_kwh_m2 * r.covered_area_m2),
            );
            out.set("below_shell_kwh_m2", Value::number(under.mean_below_kwh_m2));
            out.set("below_reflected_kwh_m2", Value::number(reflected));
            // The notes speak of the grid: made with its outputs (`notes` is among them).
            let mut notes = grid_notes(
                ctx,
                "Radiation",
                &scene,
                r.uncovered_points,
                r.grid_points.len(),
            )?;
            if radiance.is_some() && direct == DirectMode::Sun {
                notes.push("Radiation: engine radiance puts the sun into gendaymtx's sky patches; `direct: sun` is the heliform engine's".into());
            }
            notes.extend(set_zone_outputs(
                ctx,
                &mut out,
                &scene,
                &r.grid_points,
                &under.grid_kwh_m2,
                BELOW_BY_SIDE,
            )?);
            out.set("notes", Value::text(notes.join("\n")));
            out.set(
                "below_grid_kwh_m2",
                Value::numbers(under.grid_kwh_m2.clone()),
            );
        }
        if let Some(hourly) = r.wall_irradiance_w_m2 {
            out.set(
                "wall_kwh_m2",
                Value::number(hourly.iter().sum::<f64>() / 1000.0),
            );
            out.set("wall_irradiance_w_m2", Value::numbers(hourly));
        }
        if let Some(hourly) = r.roof_irradiance_w_m2 {
            out.set("roof_irradiance_w_m2", Value::numbers(hourly));
        }
        if let (true, Some(under)) = (ctx.wants("grid_mesh"), &r.under) {
            let grid_m = ctx.params().number("grid_m")?;
            let cell_m = GridLayout::new(&scene.outline, grid_m)
                .map_err(|e| NodeError::param("grid_m", e))?
                .cell;
            set_grid_mesh(
                ctx,
                &mut out,
                &r.grid_points,
                cell_m,
                ("below_grid_kwh_m2", "kWh/m2"),
                &under.grid_kwh_m2,
            )?;
        }
        if ctx.wants("below_grid_points") {
            out.set(
                "below_grid_points",
                Value::json(serde_json::json!(r.grid_points)),
            );
        }
        Ok(out)
    }
}
