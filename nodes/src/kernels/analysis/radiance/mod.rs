//! The reference engine for light: Radiance (Ward 1994; LBNL) on the scene the fast models
//! trace, so a chosen design's irradiation and daylight factor can be checked with the tool
//! the profession uses.
//!
//! # Steps
//! * `scene.rs` writes the `.rad` geometry: the shell's triangles, the floor inside its plan
//!   outline at the ground, the context meshes, and (for the grid under the shell) the curtain
//!   walls as the vertical faces of the outline's prism up to the top the fast models' enclosure
//!   takes, glazed with a straight-through transmittance the same at every angle and a mirror
//!   reflectance (`BRTDfunc` with constant parts), as the fast models take glazing. Every
//!   opaque surface is Radiance's grey `plastic` (Lambertian, both sides alike) of the node's
//!   reflectance.
//! * `sky.rs` writes the skies: the year from the weather as a `.wea` file (the hour's middle,
//!   where the fast model puts the sun) for `gendaymtx` (Perez all-weather sky, the sun spread
//!   to its nearest patches; `-m 1` Tregenza's 145 patches or `-m 2` Reinhart's 577, the fast
//!   model's `sky`; the ground below the horizon of the ground reflectance); a unit glowing dome
//!   for `rcontrib`'s daylight coefficients; the CIE overcast sky of `gensky -c`.
//! * `run.rs` finds Radiance (`HELIFORM_RADIANCE`, a folder with its programs; else `rtrace`'s
//!   folder on `PATH`; else the `pyradiance` wheel's `bin`, with `RAYPATH` its `lib`) and runs
//!   its programs in one temporary folder under one time limit; a program that fails gives its
//!   own `fatal`/`error` lines.
//! * `parse.rs` reads `rcontrib`'s and `rtrace`'s text and `gendaymtx`'s float32 matrix.
//!
//! # What is computed
//! * Radiation: daylight coefficients (`rcontrib -I`, one row per sensor: the irradiance from
//!   each patch at unit radiance, the ground glow as bin 0) at the shell's triangle centroids
//!   (facing out), the grid points (facing up, in the walled scene) and the curtain-wall samples;
//!   times the hourly sky matrix (`gendaymtx -O1`, solar radiance W/m2/sr): the hourly series
//!   and, summed, the year. Without interreflection `-ab 1` with `-av 0`: an ambient ray that
//!   meets a surface brings nothing, so only the sky and ground seen directly (through the
//!   glazing) count, the fast model's direct part; with interreflection `-ab` the node's bounces,
//!   every surface reflecting (the fast model counts only the underside's one reflection onto
//!   the grid), and the reflected part reported is the difference of the two runs.
//! * Daylight: `rtrace -I` at the grid points under the CIE overcast sky over a black ground,
//!   `-ab 1`, `-av 0`: the sky component; with the node's bounces, the ground of reflectance
//!   [`GROUND_REFLECTANCE`] and every surface reflecting: the daylight factor. Both over the
//!   unobstructed horizontal irradiance of the same sky, `7 pi L_z / 9` with `gensky`'s zenith
//!   radiance. The internally reflected component is the mean difference of the two.
//! * No ambient cache (`-aa 0`): each point is independent of the others and of their order;
//!   correlated sampling (`-u-`, one process): the same inputs give the same numbers.

mod parse;
mod run;
mod scene;
mod sky;

#[cfg(test)]
mod tests;

use std::time::Instant;

pub use run::{find_radiance, RadianceTools, RADIANCE_ENV};
pub use scene::{CurtainWalls, Surfaces};

use super::daylight::DaylightParams;
use super::enclosure::enclosure;
use super::radiation::shell::{
    wall_sample_points, PerFace, ShellRadiation, ShellRadiationOptions, UnderShell,
};
use super::radiation::{face_samples, RayOptions};
use super::scene::{GridError, Scene};
use crate::kernels::climate::epw::{Timestamps, Weather};
use crate::kernels::climate::sky::SkySubdivision;
use crate::kernels::geometry::mesh::Mesh;
use crate::kernels::monitor::Monitor;
use run::Pipeline;

/// Errors of the Radiance engine.
#[derive(Debug, thiserror::Error)]
pub enum RadianceError {
    #[error("Radiance not found: install it with `pip install pyradiance` or set {RADIANCE_ENV}{detail}")]
    NotFound { detail: String },
    #[error(transparent)]
    Grid(#[from] GridError),
    /// The shell's faces.
    #[error("{0}")]
    Mesh(String),
    #[error("{0}")]
    Weather(String),
    #[error("`{name}` = {value} is out of range ({hint})")]
    BadParam {
        name: &'static str,
        value: f64,
        hint: &'static str,
    },
    #[error("Radiance could not be run in a temporary folder: {0}")]
    Io(String),
    #[error("Radiance ({tool}) took longer than the {limit_s:.0} s allowed and was stopped: raise `radiance_time_limit_s`, use a coarser grid or fewer `ambient_divisions`, or engine heliform")]
    Timeout { tool: String, limit_s: f64 },
    #[error("Radiance ({tool}) failed: {message}")]
    ToolFailed { tool: String, message: String },
    #[error("Radiance's results could not be read: {0}")]
    Parse(String),
    #[error("cancelled")]
    Cancelled,
}

/// Radiance's ambient (indirect) calculation: `-ab`, `-ad`, `-lw`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ambient {
    /// Ambient bounces with interreflection (`-ab`), >= 2: a reflection needs the bounce to
    /// the surface and the one from it to the sky.
    pub bounces: u32,
    /// Ambient divisions (`-ad`): hemisphere samples at the first bounce.
    pub divisions: u32,
    /// Limit weight (`-lw`): rays of less weight are ended by Russian roulette.
    pub limit_weight: f64,
}

impl Default for Ambient {
    fn default() -> Self {
        Ambient {
            bounces: 3,
            divisions: 2048,
            limit_weight: 1e-5,
        }
    }
}

impl Ambient {
    fn check(&self) -> Result<(), RadianceError> {
        if !(2..=16).contains(&self.bounces) {
            return Err(RadianceError::BadParam {
                name: "ambient_bounces",
                value: self.bounces as f64,
                hint: "use 2..=16",
            });
        }
        if !(64..=1_000_000).contains(&self.divisions) {
            return Err(RadianceError::BadParam {
                name: "ambient_divisions",
                value: self.divisions as f64,
                hint: "use 64..=1000000",
            });
        }
        if !(self.limit_weight > 0.0 && self.limit_weight < 1.0) {
            return Err(RadianceError::BadParam {
                name: "limit_weight",
                value: self.limit_weight,
                hint: "use a value in (0, 1)",
            });
        }
        Ok(())
    }

    /// The arguments for `bounces` ambient bounces (1: the sky seen directly only).
    fn args(&self, bounces: u32) -> Vec<String> {
        [
            ("-ab", bounces.to_string()),
            ("-ad", self.divisions.to_string()),
            ("-lw", format!("{:e}", self.limit_weight)),
            ("-aa", "0".into()),
            // Correlated sampling: the same numbers on every run (uncorrelated seeds by time).
            ("-u-", String::new()),
        ]
        .into_iter()
        .flat_map(|(k, v)| [k.to_string(), v])
        .filter(|a| !a.is_empty())
        .chain(["-av", "0", "0", "0"].map(String::from))
        .collect()
    }
}

/// Ground reflectance outside for the daylight factor with interreflection (the Radiation
/// node's default ground albedo).
pub const GROUND_REFLECTANCE: f64 = 0.2;

/// Reflectance of the context meshes in the daylight scene (the ground's).
pub const CONTEXT_REFLECTANCE: f64 = 0.2;

/// How finely the engine runs and how long it may take.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Run {
    pub ambient: Ambient,
    /// The whole pipeline's time limit, s.
    pub limit_s: f64,
}

impl Run {
    fn check(&self) -> Result<(), RadianceError> {
        self.ambient.check()?;
        if !(self.limit_s.is_finite() && self.limit_s > 0.0) {
            return Err(RadianceError::BadParam {
                name: "radiance_time_limit_s",
                value: self.limit_s,
                hint: "finite, > 0",
            });
        }
        Ok(())
    }
}

/// `rcontrib`'s arguments for daylight coefficients of the sky of `mf` (Reinhart's MF).
fn rcontrib_args(run: &Run, bounces: u32, mf: u32, octree: &str) -> Vec<String> {
    ["-I+", "-h", "-fa"]
        .map(String::from)
        .into_iter()
        .chain(run.ambient.args(bounces))
        .chain(
            [
                "-e",
                &format!("MF:{mf}"),
                "-f",
                "reinhart.cal",
                "-b",
                "rbin",
                "-bn",
                "Nrbins",
                "-m",
                sky::SKY_MODIFIER,
                octree,
            ]
            .map(String::from),
        )
        .collect()
}

fn as_strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// Daylight coefficients (`rcontrib -I`) of the `n` sensors in the file `pts` in `octree`:
/// per sensor, the irradiance from each of the `144 mf^2 + 2` bins (ground, then the sky
/// patches) at unit radiance.
fn daylight_coefficients(
    p: &Pipeline,
    run: &Run,
    mf: u32,
    octree: &str,
    bounces: u32,
    (pts, n): (&str, usize),
    out: &str,
) -> Result<Vec<Vec<f64>>, RadianceError> {
    let bins = 144 * (mf * mf) as usize + 2;
    p.step(
        "rcontrib",
        &as_strs(&rcontrib_args(run, bounces, mf, octree)),
        Some(pts),
        out,
    )?;
    parse::triples(&p.text(out)?, n, bins, "rcontrib")
}

/// The Reinhart MF of a subdivision.
fn mf_of(s: SkySubdivision) -> u32 {
    match s {
        SkySubdivision::Tregenza => 1,
        SkySubdivision::Reinhart { mf } => mf,
    }
}

/// The year's irradiation on and under the shell of `scene` (whose first triangles are
/// `shell`'s) by Radiance, the same quantities [`analyse`](super::radiation::shell::analyse)
/// gives; `options.rays` and `options.sky.direct` are the fast model's (Radiance samples with
/// `run.ambient`; its sun lies in the patches, as gendaymtx spreads it).
#[allow(clippy::too_many_arguments)]
pub fn shell_radiation(
    scene: &Scene,
    shell: &Mesh,
    weather: &Weather,
    timestamps: Timestamps,
    options: &ShellRadiationOptions,
    run: &Run,
    tools: &RadianceTools,
    monitor: &dyn Monitor,
) -> Result<ShellRadiation, RadianceError> {
    run.check()?;
    let mf = mf_of(options.sky.subdivision);
    if !(1..=4).contains(&mf) {
        return Err(RadianceError::BadParam {
            name: "sky",
            value: mf as f64,
            hint: "Reinhart MF 1..=4",
        });
    }
    let grid = scene.grid(options.grid_m, options.height_m)?;
    let (_, face_of) = shell.triangles_with_faces();
    let samples = face_samples(&scene.vertices, &scene.triangles[..scene.shell_triangles])
        .map_err(|e| RadianceError::Mesh(e.to_string()))?;
    let walls = options.wall_series.then(|| {
        let space = enclosure(shell, scene.ground_z);
        wall_sample_points(scene, &space.walls, options.grid_m)
    });
    let wea = sky::wea_text(weather, timestamps)?;
    let hours = weather.records.len();
    let g = options.sky.ground_reflectance;
    let reflect = options.interreflection;
    let top_z_m = shell
        .vertices
        .iter()
        .map(|v| v[2])
        .fold(f64::NEG_INFINITY, f64::max);
    let surfaces = Surfaces {
        shell: reflect.map_or(0.0, |r| r.underside),
        floor: reflect.map_or(0.0, |r| r.floor),
        context: g,
        walls: None,
    };
    let open = scene::scene_rad(scene, &surfaces);
    let walled = scene::scene_rad(
        scene,
        &Surfaces {
            walls: Some(CurtainWalls {
                top_z_m,
                transmittance: options.side_transmittance,
                reflectance: 0.0,
            }),
            ..surfaces
        },
    );
    // Outer samples: the triangles, then the wall samples.
    let offset = RayOptions::default().offset_m;
    let mut outer_points = samples.centroids.clone();
    let mut outer_normals = samples.normals.clone();
    if let Some(w) = &walls {
        outer_points.extend_from_slice(&w.points);
        outer_normals.extend_from_slice(&w.normals);
    }
    let up = vec![[0.0, 0.0, 1.0]; grid.points.len()];
    let outer_pts = scene::sensors(&outer_points, &outer_normals, offset);
    let grid_pts = scene::sensors(&grid.points, &up, offset);
    let dome = sky::unit_dome();
    let p = Pipeline::new(
        tools,
        &[
            ("sky.wea", &wea),
            ("dome.rad", &dome),
            ("open.rad", &open),
            ("walled.rad", &walled),
            ("outer.pts", &outer_pts),
            ("grid.pts", &grid_pts),
        ],
        run.limit_s,
        monitor,
    )?;
    p.step("oconv", &["open.rad", "dome.rad"], None, "open.oct")?;
    p.step("oconv", &["walled.rad", "dome.rad"], None, "walled.oct")?;
    let (gs, mfs) = (g.to_string(), mf.to_string());
    p.step(
        "gendaymtx",
        &[
            "-m", &mfs, "-O1", "-c", "1", "1", "1", "-g", &gs, &gs, &gs, "-h", "-of", "sky.wea",
        ],
        None,
        "sky.mtx",
    )?;
    let bins = 144 * (mf * mf) as usize + 2;
    let m = parse::sky_matrix(&p.bytes("sky.mtx")?, bins, hours)?;
    let annual: Vec<f64> = (0..bins)
        .map(|b| m[b * hours..(b + 1) * hours].iter().sum())
        .collect();
    monitor.progress(0.2, "Radiance: daylight coefficients on the shell");
    let bounces = reflect.map_or(1, |_| run.ambient.bounces);
    let coefficients = |octree: &str, bounces: u32, pts: &str, out: &str, n: usize| {
        daylight_coefficients(&p, run, mf, octree, bounces, (pts, n), out)
    };
    let dot = |dc: &[f64]| dc.iter().zip(&annual).map(|(c, s)| c * s).sum::<f64>();
    let outer = coefficients(
        "open.oct",
        bounces,
        "outer.pts",
        "outer.dc",
        outer_points.len(),
    )?;
    let tris = samples.centroids.len();
    let on_tris: Vec<f64> = outer[..tris].iter().map(|dc| dot(dc)).collect();
    monitor.progress(0.5, "Radiance: daylight coefficients under the shell");
    let under = if options.under_shell {
        let below = coefficients(
            "walled.oct",
            bounces,
            "grid.pts",
            "grid.dc",
            grid.points.len(),
        )?;
        let grid_kwh_m2: Vec<f64> = below.iter().map(|dc| dot(dc) / 1000.0).collect();
        let reflected_kwh_m2 = match reflect {
            Some(_) => {
                let direct =
                    coefficients("walled.oct", 1, "grid.pts", "direct.dc", grid.points.len())?;
                Some(
                    direct
                        .iter()
                        .zip(&grid_kwh_m2)
                        .map(|(dc, e)| e - dot(dc) / 1000.0)
                        .collect::<Vec<f64>>(),
                )
            }
            None => None,
        };
        Some(UnderShell::new(grid_kwh_m2, reflected_kwh_m2))
    } else {
        None
    };
    // An hourly series of weighted samples: the weighted coefficients times each hour's sky.
    let hourly = |rows: &[Vec<f64>], weights: &[f64]| -> Vec<f64> {
        let mut w = vec![0.0; bins];
        for (row, wi) in rows.iter().zip(weights) {
            for (a, c) in w.iter_mut().zip(row) {
                *a += wi * c;
            }
        }
        (0..hours)
            .map(|h| (0..bins).map(|b| w[b] * m[b * hours + h]).sum())
            .collect()
    };
    let faces = PerFace::of(shell.face_count(), &face_of, &on_tris, &samples.areas_m2);
    let roof_irradiance_w_m2 = options.roof_series.then(|| {
        let area: f64 = samples.areas_m2.iter().sum();
        let w: Vec<f64> = samples
            .areas_m2
            .iter()
            .map(|a| a / area.max(f64::MIN_POSITIVE))
            .collect();
        hourly(&outer[..tris], &w)
    });
    let wall_irradiance_w_m2 = walls.map(|w| {
        if w.points.is_empty() {
            vec![0.0; hours]
        } else {
            hourly(&outer[tris..], &w.weights)
        }
    });
    Ok(ShellRadiation {
        face_kwh_m2: faces.kwh_m2,
        on_shell_kwh: faces.on_shell_kwh,
        shell_area_m2: faces.area_m2,
        covered_area_m2: grid.points.len() as f64 * grid.cell_area_m2,
        grid_points: grid.points,
        under,
        uncovered_points: grid.uncovered,
        wall_irradiance_w_m2,
        roof_irradiance_w_m2,
    })
}

/// The daylight factor by Radiance at upward `points` under the shell of `scene` with curtain
/// walls around its outline up to `top_z_m` (as the fast model's enclosure).
#[derive(Clone, Debug, PartialEq)]
pub struct RadianceDaylight {
    /// Per point, percent.
    pub df_percent: Vec<f64>,
    /// Per point, the sky component (the sky seen directly, through the glazing), percent.
    pub sc_percent: Vec<f64>,
    /// Mean daylight factor less mean sky component, percent.
    pub irc_percent: f64,
    pub mean_df_percent: f64,
    pub min_df_percent: f64,
    /// Wall time of the Radiance runs, s.
    pub run_time_s: f64,
}

/// Daylight factor at upward `points` under the shell of `scene` (see the module doc).
pub fn daylight_factor(
    scene: &Scene,
    points: &[[f64; 3]],
    top_z_m: f64,
    params: &DaylightParams,
    run: &Run,
    tools: &RadianceTools,
    monitor: &dyn Monitor,
) -> Result<RadianceDaylight, RadianceError> {
    run.check()?;
    if points.is_empty() {
        return Err(RadianceError::Grid(GridError::Empty));
    }
    let start = Instant::now();
    let glazing = |reflectance| CurtainWalls {
        top_z_m,
        transmittance: params.side_transmittance,
        reflectance,
    };
    let black = scene::scene_rad(
        scene,
        &Surfaces {
            shell: 0.0,
            floor: 0.0,
            context: 0.0,
            walls: Some(glazing(0.0)),
        },
    );
    let lit = scene::scene_rad(
        scene,
        &Surfaces {
            shell: params.shell_reflectance,
            floor: params.floor_reflectance,
            context: CONTEXT_REFLECTANCE,
            walls: Some(glazing(params.glazing_reflectance)),
        },
    );
    let up = vec![[0.0, 0.0, 1.0]; points.len()];
    let pts = scene::sensors(points, &up, RayOptions::default().offset_m);
    let (sc, df) = overcast_factors(&black, &lit, (&pts, points.len()), run, tools, monitor)?;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    Ok(RadianceDaylight {
        irc_percent: mean(&df) - mean(&sc),
        mean_df_percent: mean(&df),
        min_df_percent: df.iter().copied().fold(f64::INFINITY, f64::min),
        df_percent: df,
        sc_percent: sc,
        run_time_s: start.elapsed().as_secs_f64(),
    })
}

/// The sky component and the daylight factor, percent, at the `n` sensors `pts` (`rtrace -I`
/// lines): the first under the overcast sky over a black ground in the scene `black`
/// (`-ab 1`), the second over the ground of [`GROUND_REFLECTANCE`] in `lit` (the bounces of
/// `run`); both over the unobstructed horizontal irradiance of the sky.
fn overcast_factors(
    black: &str,
    lit: &str,
    (pts, n): (&str, usize),
    run: &Run,
    tools: &RadianceTools,
    monitor: &dyn Monitor,
) -> Result<(Vec<f64>, Vec<f64>), RadianceError> {
    let p = Pipeline::new(
        tools,
        &[("black.rad", black), ("lit.rad", lit), ("grid.pts", pts)],
        run.limit_s,
        monitor,
    )?;
    let mut runs = Vec::new();
    p.step("gensky", &as_strs(&sky::overcast_args()), None, "sky.txt")?;
    let text = p.text("sky.txt")?;
    let horizontal = sky::overcast_horizontal(sky::zenith_radiance(&text)?);
    for (name, ground, bounces) in [
        ("sc", 0.0, 1),
        ("df", GROUND_REFLECTANCE, run.ambient.bounces),
    ] {
        let sky_rad = format!("{name}_sky.rad");
        let ground = ground * horizontal / std::f64::consts::PI;
        p.write(&sky_rad, &sky::overcast_rad(&text, ground))?;
        let octree = format!("{name}.oct");
        let geometry = if name == "sc" { "black.rad" } else { "lit.rad" };
        p.step("oconv", &[geometry, &sky_rad], None, &octree)?;
        let args: Vec<String> = ["-I", "-h"]
            .map(String::from)
            .into_iter()
            .chain(run.ambient.args(bounces))
            .chain([octree])
            .collect();
        let out = format!("{name}.txt");
        p.step("rtrace", &as_strs(&args), Some("grid.pts"), &out)?;
        let e = parse::triples(&p.text(&out)?, n, 1, "rtrace")?;
        runs.push(
            e.iter()
                .map(|v| 100.0 * v[0] / horizontal)
                .collect::<Vec<f64>>(),
        );
    }
    let df = runs.pop().unwrap_or_default();
    let sc = runs.pop().unwrap_or_default();
    Ok((sc, df))
}
