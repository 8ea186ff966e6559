//! The year's irradiation on a shell and under it: per face on its outer surface, on the work
//! plane's grid under it (seen through the curtain walls), and, when asked for, the hourly series
//! on the curtain walls and on the roof, all from one pass over the weather's hourly skies.

use thiserror::Error;

use super::interreflection::{ray_count, reflected_on_points, Reflection, Underside};
use super::{
    face_samples, irradiation_at_monitored, irradiation_seen, Enclosure, HourlyAccumulator,
    RadiationError, RayOptions, SkySight, WeightedSamples,
};
use crate::kernels::analysis::enclosure::{enclosure, faces_up};
use crate::kernels::analysis::scene::{check_ray_budget, GridError, RayBudgetError, Scene};
use crate::kernels::climate::sky::{
    cumulative_sky_visiting, sky_patches, CumulativeSky, HourlyInput, SkyError, SkyOptions,
};
use crate::kernels::geometry::mesh::Mesh;
use crate::kernels::monitor::{Cancelled, Monitor};

/// What to compute and how finely.
#[derive(Debug, Clone, Copy)]
pub struct ShellRadiationOptions {
    pub sky: SkyOptions,
    pub rays: RayOptions,
    /// Spacing of the grid under the shell and of the curtain-wall samples, m.
    pub grid_m: f64,
    /// Height of the work plane above the ground, m.
    pub height_m: f64,
    /// Transmittance of the curtain walls closing the sides.
    pub side_transmittance: f64,
    /// Compute the hourly series on the curtain walls.
    pub wall_series: bool,
    /// Compute the hourly series on the roof.
    pub roof_series: bool,
    /// Compute the irradiation of the grid under the shell (off: the grid's layout only, its
    /// points and the uncovered count, and no ray traced for it or for the reflection).
    pub under_shell: bool,
    /// Add the light the shell's underside reflects onto the grid (`None`: direct only).
    pub interreflection: Option<Reflection>,
}

/// The year's irradiation on and under the shell.
#[derive(Debug, Clone)]
pub struct ShellRadiation {
    /// Per face of the shell, kWh/m2 (area-weighted over its triangles).
    pub face_kwh_m2: Vec<f64>,
    /// On the whole outer surface, kWh.
    pub on_shell_kwh: f64,
    pub shell_area_m2: f64,
    /// The grid points with the shell above them, m.
    pub grid_points: Vec<[f64; 3]>,
    /// Their irradiation, when [`ShellRadiationOptions::under_shell`] asks for it.
    pub under: Option<UnderShell>,
    /// The plan area the grid points stand for (their cells), m2.
    pub covered_area_m2: f64,
    /// Grid points inside the outline without the shell above them, left out.
    pub uncovered_points: usize,
    /// Hourly area-weighted irradiance on the curtain walls, W/m2 (zero when there are none).
    pub wall_irradiance_w_m2: Option<Vec<f64>>,
    /// Hourly area-weighted irradiance on the roof, W/m2.
    pub roof_irradiance_w_m2: Option<Vec<f64>>,
}

/// The year's irradiation on the grid under the shell.
#[derive(Debug, Clone)]
pub struct UnderShell {
    /// Per grid point, kWh/m2: direct plus, with interreflection, reflected.
    pub grid_kwh_m2: Vec<f64>,
    /// Per grid point, the part the underside reflects, kWh/m2 (with interreflection).
    pub reflected_kwh_m2: Option<Vec<f64>>,
    /// Mean over the grid, kWh/m2.
    pub mean_below_kwh_m2: f64,
}

impl UnderShell {
    /// From the grid's irradiation and (with interreflection) its reflected part, kWh/m2.
    pub fn new(grid_kwh_m2: Vec<f64>, reflected_kwh_m2: Option<Vec<f64>>) -> UnderShell {
        let mean_below_kwh_m2 = grid_kwh_m2.iter().sum::<f64>() / grid_kwh_m2.len() as f64;
        UnderShell {
            grid_kwh_m2,
            reflected_kwh_m2,
            mean_below_kwh_m2,
        }
    }
}

/// Why the analysis could not run, by what fixes it.
#[derive(Debug, Error)]
pub enum ShellRadiationError {
    /// The shell's faces.
    #[error("{0}")]
    Mesh(RadiationError),
    #[error(transparent)]
    Grid(#[from] GridError),
    #[error(transparent)]
    RayBudget(#[from] RayBudgetError),
    /// The weather's hourly sky.
    #[error("{0}")]
    Weather(SkyError),
    #[error(transparent)]
    Model(RadiationError),
    #[error(transparent)]
    Cancelled(#[from] Cancelled),
}

impl From<RadiationError> for ShellRadiationError {
    fn from(e: RadiationError) -> Self {
        match e {
            RadiationError::Cancelled(c) => ShellRadiationError::Cancelled(c),
            e => ShellRadiationError::Model(e),
        }
    }
}

/// Irradiation on and under the shell of `scene` (whose first triangles are `shell`'s) over the
/// hours of `input`.
pub fn analyse(
    scene: &Scene,
    shell: &Mesh,
    input: &HourlyInput,
    options: &ShellRadiationOptions,
    monitor: &dyn Monitor,
) -> Result<ShellRadiation, ShellRadiationError> {
    let rays = &options.rays;
    let (tris, face_of) = shell.triangles_with_faces();
    // The scene's shell triangles are `tris` wound with the outer side up, whichever way the
    // file's faces run.
    let samples = face_samples(&scene.vertices, &scene.triangles[..scene.shell_triangles])
        .map_err(ShellRadiationError::Mesh)?;
    let patches = options
        .sky
        .subdivision
        .patch_count()
        .map_err(RadiationError::from)?;
    // The cheap checks first: the grid under the shell and the ray budget of the whole analysis
    // (grid, shell faces, and the roof's hourly series if asked for: its samples trace the
    // patches again and, with the sun traced, one beam per sun hour).
    let grid = scene.grid(options.grid_m, options.height_m)?;
    let points = grid.points;
    let roof_points = if options.roof_series {
        hourly_ray_points(tris.len() as f64, input, patches, rays)
    } else {
        0
    };
    // The reflected part, in grid points' worth of sky rays: the floor cells (about the grid's
    // points) and the triangles trace the sky again, the triangles and points the gather rays.
    let sky_rays_per_point = (patches * rays.rays_per_patch_axis.pow(2)).max(1);
    let under_points = if options.under_shell { points.len() } else { 0 };
    let reflected_points =
        if let (true, Some(reflection)) = (options.under_shell, &options.interreflection) {
            let floor_cells = points.len() + grid.uncovered;
            let casts = ray_count(
                points.len(),
                floor_cells,
                tris.len(),
                sky_rays_per_point,
                reflection.directions,
            );
            (casts / sky_rays_per_point as f64)
                .ceil()
                .min(usize::MAX as f64) as usize
        } else {
            0
        };
    check_ray_budget(
        under_points + tris.len() + roof_points + reflected_points,
        patches,
        rays.rays_per_patch_axis,
    )?;
    let space = enclosure(shell, scene.ground_z);
    let walls = if options.wall_series {
        Some(wall_samples(
            scene,
            &space.walls,
            options.grid_m,
            input,
            patches,
            rays,
        )?)
    } else {
        None
    };
    let mut wall_hours = match &walls {
        Some(w) if !w.points.is_empty() => Some(HourlyAccumulator::new(
            w.as_samples(),
            Some(&scene.bvh),
            &options.sky,
            rays,
            monitor,
        )?),
        _ => None,
    };
    monitor.checkpoint()?;
    let roof_area: f64 = samples.areas_m2.iter().sum();
    let roof_weights: Vec<f64> = samples
        .areas_m2
        .iter()
        .map(|a| a / roof_area.max(f64::MIN_POSITIVE))
        .collect();
    let roof = WeightedSamples {
        points: &samples.centroids,
        normals: &samples.normals,
        weights: &roof_weights,
    };
    // The roof's hourly series and the triangles' irradiation trace the same rays from the
    // same points: once.
    let roof_sight = match options.roof_series {
        true => {
            let patches = sky_patches(options.sky.subdivision).map_err(RadiationError::from)?;
            SkySight::new(&roof, &scene.bvh, &patches, rays, monitor)?
        }
        false => None,
    };
    let mut roof_hours = match (&roof_sight, options.roof_series) {
        (Some(sight), _) => Some(HourlyAccumulator::seen(
            roof,
            &scene.bvh,
            &options.sky,
            rays,
            sight,
        )?),
        (None, true) => Some(HourlyAccumulator::new(
            roof,
            Some(&scene.bvh),
            &options.sky,
            rays,
            monitor,
        )?),
        (None, false) => None,
    };
    let cumulative = cumulative_sky_visiting(
        input,
        &options.sky,
        |h| {
            for acc in [wall_hours.as_mut(), roof_hours.as_mut()]
                .into_iter()
                .flatten()
            {
                acc.add(h);
            }
        },
        monitor,
    )
    .map_err(|e| match e {
        SkyError::Cancelled(c) => ShellRadiationError::Cancelled(c),
        e => ShellRadiationError::Weather(e),
    })?;
    monitor.checkpoint()?;
    let (centroids, normals) = (&samples.centroids, &samples.normals);
    let on_tris = match roof_sight {
        Some(sight) => irradiation_seen(
            centroids,
            normals,
            &scene.bvh,
            &cumulative,
            rays,
            sight,
            monitor,
        )?,
        None => irradiation_at_monitored(
            centroids,
            normals,
            Some(&scene.bvh),
            &cumulative,
            rays,
            None,
            monitor,
        )?,
    };
    monitor.progress(0.5, "grid under the shell");
    monitor.checkpoint()?;
    let faces = PerFace::of(shell.face_count(), &face_of, &on_tris, &samples.areas_m2);

    let under = if options.under_shell {
        Some(under_shell(
            scene,
            shell,
            &face_of,
            &points,
            &cumulative,
            options,
            monitor,
        )?)
    } else {
        None
    };
    let wall_irradiance_w_m2 = if walls.is_some() {
        monitor.progress(0.9, "curtain walls, hour by hour");
        monitor.checkpoint()?;
        // No walls (no free edge above the ground): nothing on them.
        Some(match wall_hours {
            Some(acc) => acc.finish(monitor)?,
            None => vec![0.0; input.ghi_wh_m2.len()],
        })
    } else {
        None
    };
    Ok(ShellRadiation {
        face_kwh_m2: faces.kwh_m2,
        on_shell_kwh: faces.on_shell_kwh,
        shell_area_m2: faces.area_m2,
        covered_area_m2: points.len() as f64 * grid.cell_area_m2,
        grid_points: points,
        under,
        uncovered_points: grid.uncovered,
        wall_irradiance_w_m2,
        roof_irradiance_w_m2: roof_hours.map(|acc| acc.finish(monitor)).transpose()?,
    })
}

/// The irradiation of the grid `points` under the shell: the sky through the curtain walls and,
/// with interreflection, the light the underside reflects.
fn under_shell(
    scene: &Scene,
    shell: &Mesh,
    face_of: &[u32],
    points: &[[f64; 3]],
    cumulative: &CumulativeSky,
    options: &ShellRadiationOptions,
    monitor: &dyn Monitor,
) -> Result<UnderShell, ShellRadiationError> {
    let rays = &options.rays;
    let up = vec![[0.0, 0.0, 1.0]; points.len()];
    let sides = Enclosure::from_shell(&scene.outline, &shell.vertices, options.side_transmittance);
    let below = irradiation_at_monitored(
        points,
        &up,
        Some(&scene.bvh),
        cumulative,
        rays,
        Some(&sides),
        monitor,
    )?;
    let reflected_kwh_m2 = match options.interreflection {
        Some(reflectance) => {
            monitor.progress(0.7, "light reflected by the underside");
            monitor.checkpoint()?;
            let faces = face_centres(shell, &scene.vertices, &scene.triangles, face_of);
            let underside = Underside {
                bvh: &scene.bvh,
                shell_triangles: scene.shell_triangles,
                centroids: &faces.0,
                outward_normals: &faces.1,
                sample_of: face_of,
                outline: &scene.outline,
                ground_z: scene.ground_z,
                floor_cell_m: options.grid_m,
            };
            let r = reflected_on_points(
                &underside,
                points,
                cumulative,
                rays,
                &sides,
                reflectance,
                monitor,
            )?;
            Some(
                r.on_points_wh_m2
                    .iter()
                    .map(|e| e / 1000.0)
                    .collect::<Vec<f64>>(),
            )
        }
        None => None,
    };
    let grid_kwh_m2: Vec<f64> = match &reflected_kwh_m2 {
        Some(r) => below.iter().zip(r).map(|(e, r)| e / 1000.0 + r).collect(),
        None => below.iter().map(|e| e / 1000.0).collect(),
    };
    Ok(UnderShell::new(grid_kwh_m2, reflected_kwh_m2))
}

/// The triangles' irradiation gathered per face.
pub(crate) struct PerFace {
    /// Per face, area-weighted over its triangles, kWh/m2.
    pub kwh_m2: Vec<f64>,
    pub on_shell_kwh: f64,
    pub area_m2: f64,
}

impl PerFace {
    /// From the irradiation `on_tris` (Wh/m2) and areas of the triangles, `face_of` each.
    pub fn of(faces: usize, face_of: &[u32], on_tris: &[f64], areas_m2: &[f64]) -> PerFace {
        let mut face_wh = vec![0.0; faces];
        let mut face_area = vec![0.0; faces];
        for (t, &f) in face_of.iter().enumerate() {
            face_wh[f as usize] += on_tris[t] * areas_m2[t];
            face_area[f as usize] += areas_m2[t];
        }
        PerFace {
            kwh_m2: face_wh
                .iter()
                .zip(&face_area)
                .map(|(e, a)| if *a > 0.0 { e / a / 1000.0 } else { 0.0 })
                .collect(),
            on_shell_kwh: face_wh.iter().sum::<f64>() / 1000.0,
            area_m2: face_area.iter().sum(),
        }
    }
}

/// Per face of `shell`: a point on it over its vertices' mean in plan (on whichever of its
/// triangles, in the scene's `triangles`, lies there) and its outward (upper) unit normal. Both
/// depend on the face alone, not on how it was split into triangles (for a planar face).
fn face_centres(
    shell: &Mesh,
    vertices: &[[f64; 3]],
    triangles: &[[u32; 3]],
    face_of: &[u32],
) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let sign = if faces_up(shell) { 1.0 } else { -1.0 };
    let mut centres = Vec::with_capacity(shell.face_count());
    let mut normals = Vec::with_capacity(shell.face_count());
    let mut first = 0;
    for f in 0..shell.face_count() {
        let face = shell.face(f);
        let k = face.len() as f64;
        let mut c = [0.0; 3];
        for &v in face {
            for (ci, vi) in c.iter_mut().zip(vertices[v as usize]) {
                *ci += vi / k;
            }
        }
        // The face's triangles are consecutive in `triangles`.
        let mut last = first;
        while last < face_of.len() && face_of[last] as usize == f {
            last += 1;
        }
        if let Some(z) = triangles[first..last]
            .iter()
            .find_map(|t| height_in(t.map(|i| vertices[i as usize]), c[0], c[1]))
        {
            c[2] = z;
        }
        first = last;
        centres.push(c);
        normals.push(shell.face_normal(f).map(|x| sign * x));
    }
    (centres, normals)
}

/// The height of triangle `t` over the plan point `(x, y)`, if it lies over it.
fn height_in(t: [[f64; 3]; 3], x: f64, y: f64) -> Option<f64> {
    let [a, b, c] = t;
    let det = (b[1] - c[1]) * (a[0] - c[0]) + (c[0] - b[0]) * (a[1] - c[1]);
    if det == 0.0 {
        return None;
    }
    let l1 = ((b[1] - c[1]) * (x - c[0]) + (c[0] - b[0]) * (y - c[1])) / det;
    let l2 = ((c[1] - a[1]) * (x - c[0]) + (a[0] - c[0]) * (y - c[1])) / det;
    let l3 = 1.0 - l1 - l2;
    let tol = -1e-9;
    (l1 >= tol && l2 >= tol && l3 >= tol).then(|| l1 * a[2] + l2 * b[2] + l3 * c[2])
}

/// Sample points on the curtain walls, weighted by their share of the wall area (so the hourly
/// sum is the area-weighted mean irradiance, W/m2).
pub(crate) struct WallSamples {
    pub points: Vec<[f64; 3]>,
    pub normals: Vec<[f64; 3]>,
    pub weights: Vec<f64>,
}

impl WallSamples {
    fn as_samples(&self) -> WeightedSamples<'_> {
        WeightedSamples {
            points: &self.points,
            normals: &self.normals,
            weights: &self.weights,
        }
    }
}

fn wall_samples(
    scene: &Scene,
    walls: &[crate::kernels::analysis::enclosure::Wall],
    spacing_m: f64,
    input: &HourlyInput,
    patches: usize,
    rays: &RayOptions,
) -> Result<WallSamples, RayBudgetError> {
    let count: f64 = walls.iter().map(|w| w.sample_count(spacing_m)).sum();
    check_ray_budget(
        hourly_ray_points(count, input, patches, rays),
        patches,
        rays.rays_per_patch_axis,
    )?;
    Ok(wall_sample_points(scene, walls, spacing_m))
}

/// Samples about `spacing_m` apart along and up each curtain wall, on its outer face, weighted
/// by their share of the walls' area (none when there are no walls).
pub(crate) fn wall_sample_points(
    scene: &Scene,
    walls: &[crate::kernels::analysis::enclosure::Wall],
    spacing_m: f64,
) -> WallSamples {
    let total_area: f64 = walls.iter().map(|w| w.area_m2).sum();
    let mut out = WallSamples {
        points: Vec::new(),
        normals: Vec::new(),
        weights: Vec::new(),
    };
    if walls.is_empty() || total_area <= 0.0 {
        return out;
    }
    for w in walls {
        for (q, a) in w.samples(scene.ground_z, spacing_m) {
            out.points.push(q);
            out.normals.push([w.normal[0], w.normal[1], 0.0]);
            out.weights.push(a / total_area);
        }
    }
    out
}

/// How many grid points cost as many ray casts as `samples` samples of an hourly series: each
/// traces every patch ray once and, with the sun traced, one beam per sun hour.
fn hourly_ray_points(
    samples: f64,
    input: &HourlyInput,
    patches: usize,
    rays: &RayOptions,
) -> usize {
    let sun_hours = input.dni_wh_m2.iter().filter(|v| **v > 0.0).count();
    let per_point = (patches * rays.rays_per_patch_axis.pow(2)).max(1);
    (samples * (1 + sun_hours.div_ceil(per_point)) as f64).min(usize::MAX as f64) as usize
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::climate::epw::Timestamps;
    use crate::kernels::climate::sky::{DirectMode, SkySubdivision, WeatherSky};
    use crate::kernels::monitor::Unmonitored;
    use crate::kernels::test_support::{shipped_weather, tent};

    fn options(direct: DirectMode) -> ShellRadiationOptions {
        ShellRadiationOptions {
            sky: SkyOptions {
                subdivision: SkySubdivision::Tregenza,
                direct,
                ..SkyOptions::default()
            },
            rays: RayOptions::default(),
            grid_m: 2.0,
            height_m: 1.0,
            side_transmittance: 0.8,
            wall_series: true,
            roof_series: true,
            under_shell: true,
            interreflection: None,
        }
    }

    #[test]
    fn the_roof_series_sums_to_the_annual_roof_irradiation() {
        // Both come from the same hourly skies: the area-weighted hourly roof series summed over
        // the year is the annual irradiation per m2 of shell (to rounding), for either direct mode.
        let epw = shipped_weather();
        let sky = WeatherSky::from_weather(&epw, Timestamps::Utc).unwrap();
        let shell = tent();
        let scene = Scene::new(&shell, &[]).unwrap();
        for direct in [DirectMode::Sun, DirectMode::Patches { nearest: 1 }] {
            let r = analyse(&scene, &shell, &sky.input(), &options(direct), &Unmonitored).unwrap();
            let annual = r.on_shell_kwh / r.shell_area_m2;
            let hourly = r.roof_irradiance_w_m2.unwrap().iter().sum::<f64>() / 1000.0;
            assert!(
                (annual - hourly).abs() < 1e-9 * annual,
                "{annual} vs {hourly}"
            );
            assert_eq!(r.under.unwrap().grid_kwh_m2.len(), r.grid_points.len());
            // The tent's 4 m roof covers the whole 20 x 20 m floor at 1 m.
            assert!((r.covered_area_m2 - 400.0).abs() < 1e-9);
            assert_eq!(r.uncovered_points, 0);
            assert_eq!(r.wall_irradiance_w_m2.unwrap().len(), 8760);
        }
    }

    #[test]
    fn the_bounce_is_the_same_on_one_and_two_threads() {
        // The gather and the underside's view of the floor trace their directions as fans,
        // one origin per item: the same numbers, bit for bit, whatever the threads.
        use crate::kernels::analysis::radiation::interreflection::{GatherDirections, Reflection};
        let epw = shipped_weather();
        let sky = WeatherSky::from_weather(&epw, Timestamps::Utc).unwrap();
        let shell = tent();
        let scene = Scene::new(&shell, &[]).unwrap();
        let mut o = options(DirectMode::Patches { nearest: 1 });
        o.interreflection = Some(Reflection {
            floor: 0.2,
            underside: 0.5,
            directions: GatherDirections::Standard,
        });
        let run = |n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
                .install(|| analyse(&scene, &shell, &sky.input(), &o, &Unmonitored).unwrap())
        };
        let (a, b) = (run(1), run(2));
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let (a, b) = (a.under.unwrap(), b.under.unwrap());
        let (ra, rb) = (a.reflected_kwh_m2.unwrap(), b.reflected_kwh_m2.unwrap());
        assert!(ra.iter().any(|r| *r > 0.0));
        assert_eq!(bits(&ra), bits(&rb));
        assert_eq!(bits(&a.grid_kwh_m2), bits(&b.grid_kwh_m2));
    }

    #[test]
    fn a_work_plane_above_the_shell_names_height() {
        let epw = shipped_weather();
        let sky = WeatherSky::from_weather(&epw, Timestamps::Utc).unwrap();
        let shell = tent();
        let scene = Scene::new(&shell, &[]).unwrap();
        let mut o = options(DirectMode::Sun);
        o.height_m = 5.0;
        let e = analyse(&scene, &shell, &sky.input(), &o, &Unmonitored).unwrap_err();
        assert!(
            matches!(&e, ShellRadiationError::Grid(g) if g.param() == "height_m"),
            "{e}"
        );
    }

    #[test]
    fn a_cancelled_analysis_stops() {
        struct Stop;
        impl Monitor for Stop {
            fn cancelled(&self) -> bool {
                true
            }
        }
        let epw = shipped_weather();
        let sky = WeatherSky::from_weather(&epw, Timestamps::Utc).unwrap();
        let shell = tent();
        let scene = Scene::new(&shell, &[]).unwrap();
        let e = analyse(
            &scene,
            &shell,
            &sky.input(),
            &options(DirectMode::Sun),
            &Stop,
        );
        assert!(matches!(e, Err(ShellRadiationError::Cancelled(_))));
    }
}
