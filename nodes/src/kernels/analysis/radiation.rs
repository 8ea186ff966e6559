//! Cumulative irradiation on points by ray casting a cumulative sky.
//!
//! For each point `p` with unit normal `n`:
//! ```text
//! E = sum_cells v_c max(0, n.d_c) V(p + offset n, d_c) T(d_c)
//!   + sum_suns DNI_s max(0, n.s) V(p + offset n, s) T(s) + rho GHI (1 - n_z) / 2
//! ```
//! where the cells are the sky patches split into `rays_per_patch_axis^2` sub-cells (1 = one
//! ray through each patch centre; the patch value is shared by solid angle, i.e. radiance is
//! taken uniform within a patch), `V` is 1 when the occluder BVH is not hit, and `T` is the
//! side (curtain wall) transmittance of an optional [`Enclosure`]. The ground term is not
//! occluded (see [`crate::kernels::climate::sky`]). Sums run in a fixed order per point and points are
//! processed in parallel with rayon into an ordered `Vec`, so results are bit-identical for any
//! thread count.
//!
//! # Enclosure (curtain walls) model
//! The shell stands on a footprint polygon; its open sides are closed by vertical glazing of
//! transmittance `side_transmittance`. A ray that hits the shell is blocked. A ray that escapes
//! is traced in plan to where it leaves the footprint's vertical prism; if it leaves below
//! `side_height_m` (default: the highest shell vertex, so any sideways exit under the roof
//! counts) it went through the curtain wall and is multiplied by `side_transmittance`. Rays that
//! leave above (through an oculus) or never cross the prism wall (vertical rays, points
//! outside the footprint) are not attenuated. Glazing transmittance is taken angle-independent.
//!
//! # Speed / accuracy
//! Grid of upward points at 0.8 m under the bench vault (`benches/radiation.rs`: 40 x 40 m,
//! edge 3 m, crown 10 m, 9,800 triangles, curtain walls tau = 0.7), annual sky of the test EPW.
//! Errors of the mean and point-wise RMS (relative to the reference mean) against the finest
//! setting, Reinhart MF:4 + Sun + 2x2 rays per patch (625 points; `cargo run --release -p heliform-nodes
//! --example radiation_table` re-measures this table, the grid spacing and the hourly wall series). Times: criterion, 10,000 points, on the shared 2-core test machine under a load
//! average of ~4-5 (other builds running), so wall times are inflated ~2x; CPU time of the
//! Reinhart MF:2 / Patches case measured with `perf stat` was ~1.7 CPU-s.
//!
//! | sky / direct                | rays/pt   | mean err | RMS err | 10k pts (wall, loaded) |
//! |-----------------------------|----------:|---------:|--------:|-----------------------:|
//! | Tregenza, Patches(1)        |       145 |  -1.92 % | 10.6 %  | 0.45-0.51 s |
//! | Tregenza, Sun               | 145+3462  |  +0.86 % |  3.4 %  | 12.0 s      |
//! | Reinhart MF:2, Patches(1)   |       577 |  +1.31 % |  4.3 %  | 1.63-2.66 s |
//! | Reinhart MF:2, Patches(3)   |       577 |  +1.43 % |  4.8 %  |  -          |
//! | Reinhart MF:2, Sun          | 577+3462  |  +1.16 % |  1.6 %  | 16.2 s      |
//! | Reinhart MF:2, Sun merged 1 deg | 577+1225 | +1.18 % | 1.7 % | 4.5 s      |
//! | Reinhart MF:2, Sun, 2x2     | 2308+3462 |  -0.15 % |  0.45 % |  -          |
//!
//! BVH build of the 9,800-triangle vault: 2.1-3.4 ms.
//!
//! Unshaded horizontal vs the EPW GHI sum (1435.9 kWh/m2): Sun -0.11 % (Tregenza) / -0.27 %
//! (MF:2), Patches(1) -0.44 % / -0.33 %; of this, -0.33 % is the closure gap of the data with the
//! test sun position (sum DNI cos z + DHI = 1431.1). Isotropic sky under a 10 x 10 m plate at
//! 5 m (analytic 0.4459): MF:2 1 ray 0.4463, MF:2 4x4 0.4474, Tregenza 8x8 0.4459.
//! Tilted planes vs pvlib Perez: within 0.6 % (south vertical, 30 deg south, east vertical).

use crate::kernels::climate::sky::{
    sky_hours, sky_patches, CumulativeSky, HourlyInput, SkyError, SkyHour, SkyOptions, SkyPatch,
    SunRay,
};
use crate::kernels::geometry::buckets::Buckets;
use crate::kernels::geometry::bvh::{
    many_rays_per_origin, Bundle, Bvh, FanTracer, OriginRays, ParallelRays, RayFan, RingTracer,
    SkyRings,
};
use crate::kernels::monitor::{par_map_polled, Cancelled, Monitor, Unmonitored};
use crate::kernels::site::footprint::point_in_polygon;
use thiserror::Error;

/// Errors of the radiation kernels.
#[derive(Debug, Error, PartialEq)]
pub enum RadiationError {
    #[error("points has {points} entries but normals has {normals}; give one normal per point")]
    LengthMismatch { points: usize, normals: usize },
    #[error("points has {points} entries but weights has {weights}; give one weight per point")]
    WeightsMismatch { points: usize, weights: usize },
    #[error("point {index} = {value:?} is not finite")]
    BadPoint { index: usize, value: [f64; 3] },
    #[error("normal {index} = {value:?} is not a unit vector; normalise it")]
    BadNormal { index: usize, value: [f64; 3] },
    #[error("`{name}` = {value} is out of range ({hint})")]
    BadOption {
        name: &'static str,
        value: f64,
        hint: &'static str,
    },
    #[error("footprint needs at least 3 finite corners, got {0}")]
    BadFootprint(usize),
    #[error("triangle {tri} is invalid ({why}); fix or remove it")]
    BadTriangle { tri: usize, why: &'static str },
    #[error("grid of {n} points exceeds the limit {max}; increase grid_m")]
    GridTooLarge { n: usize, max: usize },
    #[error("sky has {values} patch values for {patches} patches")]
    BadSky { values: usize, patches: usize },
    #[error("a sky's visibility traced for other samples or patches was read (an internal error; please report it)")]
    SightMismatch,
    #[error(transparent)]
    Sky(#[from] SkyError),
    #[error(transparent)]
    Cancelled(#[from] Cancelled),
}

/// Ray casting options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayOptions {
    /// Sub-rays per patch axis (1 = one ray per patch centre), 1..=16.
    pub rays_per_patch_axis: usize,
    /// Origin offset along the normal, m (avoids self-hits), default 1e-3 m.
    pub offset_m: f64,
}

impl Default for RayOptions {
    fn default() -> Self {
        RayOptions {
            rays_per_patch_axis: 1,
            offset_m: 1e-3,
        }
    }
}

/// Curtain-wall enclosure of the space under the shell (see module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct Enclosure {
    /// Footprint polygon corners (x, y), m, either orientation, not self-intersecting.
    pub footprint: Vec<[f64; 2]>,
    /// Height below which a sideways exit passes the curtain wall, m.
    pub side_height_m: f64,
    /// Transmittance of the side glazing, 0..=1.
    pub side_transmittance: f64,
}

impl Enclosure {
    /// Enclosure whose side height is the highest vertex of the shell.
    pub fn from_shell(
        footprint: &[[f64; 2]],
        shell_vertices: &[[f64; 3]],
        side_transmittance: f64,
    ) -> Self {
        let h = shell_vertices
            .iter()
            .map(|v| v[2])
            .fold(f64::NEG_INFINITY, f64::max);
        Enclosure {
            footprint: footprint.to_vec(),
            side_height_m: h,
            side_transmittance,
        }
    }

    fn validate(&self) -> Result<(), RadiationError> {
        if self.footprint.len() < 3
            || !self
                .footprint
                .iter()
                .all(|c| c[0].is_finite() && c[1].is_finite())
        {
            return Err(RadiationError::BadFootprint(self.footprint.len()));
        }
        if !(0.0..=1.0).contains(&self.side_transmittance) {
            return Err(RadiationError::BadOption {
                name: "side_transmittance",
                value: self.side_transmittance,
                hint: "use 0..=1",
            });
        }
        if !self.side_height_m.is_finite() {
            return Err(RadiationError::BadOption {
                name: "side_height_m",
                value: self.side_height_m,
                hint: "finite",
            });
        }
        Ok(())
    }

    /// The curtain walls as seen from `o`, for the transmittance of the rays escaping from it.
    pub(crate) fn seen_from(&self, o: [f64; 3]) -> WallsFrom<'_> {
        let n = self.footprint.len();
        let edges: Vec<WallEdge> = (0..n)
            .map(|i| {
                let a = self.footprint[i];
                let b = self.footprint[(i + 1) % n];
                let e = [b[0] - a[0], b[1] - a[1]];
                let w = [a[0] - o[0], a[1] - o[1]];
                WallEdge {
                    e,
                    w,
                    w_cross_e: w[0] * e[1] - w[1] * e[0],
                }
            })
            .collect();
        // Each edge listed in the sectors of plan direction it is seen in, so a ray tests only
        // its sector's. The crossing test below can accept a ray outside the edge's true span by
        // about 3 eps (|w| + |e|) / (the nearer corner's distance) radians: below 1e-9 unless a
        // corner is within 1e-6 of that from the origin, when the edge is listed everywhere;
        // the sectors are widened by 1e-7.
        let sectors = (2 * n).clamp(8, 1024);
        let sector = |p: f64| ((p * sectors as f64 / 4.0) as usize).min(sectors - 1);
        let spans: Vec<(usize, usize)> = edges
            .iter()
            .map(|g| {
                let wb = [g.w[0] + g.e[0], g.w[1] + g.e[1]];
                let len = |v: [f64; 2]| v[0].abs() + v[1].abs();
                let cross = g.w[0] * wb[1] - g.w[1] * wb[0];
                let dot = g.w[0] * wb[0] + g.w[1] * wb[1];
                let near = 1e-6 * (len(g.w) + len(g.e));
                // The origin at a corner or on the edge: seen in every direction.
                let around = len(g.w).min(len(wb)) < near
                    || (cross.abs() <= 1e-9 * len(g.w) * len(wb) && dot <= 0.0);
                let (pa, pb) = (pseudo_angle(g.w), pseudo_angle(wb));
                let mut arc = pb - pa;
                if arc > 2.0 {
                    arc -= 4.0;
                } else if arc < -2.0 {
                    arc += 4.0;
                }
                let pad = 1e-7;
                let from = pa.min(pa + arc) - pad;
                let width = arc.abs() + 2.0 * pad;
                if around || !width.is_finite() || width >= 2.0 {
                    (0, sectors)
                } else {
                    let first = sector(from.rem_euclid(4.0));
                    let last = sector((from + width).rem_euclid(4.0));
                    (first, (last + sectors - first) % sectors + 1)
                }
            })
            .collect();
        let mut listed = Buckets::new();
        listed.fill(sectors, || {
            spans
                .iter()
                .enumerate()
                .flat_map(move |(i, &(first, count))| {
                    (0..count).map(move |k| (i as u32, (first + k) % sectors))
                })
        });
        WallsFrom {
            enclosure: self,
            o,
            edges,
            listed,
        }
    }
}

/// The diamond angle of the plan direction `v`: 0..4 counter-clockwise from +x, increasing
/// with the angle (and 2 more at the opposite direction), without a transcendental function.
fn pseudo_angle(v: [f64; 2]) -> f64 {
    let [x, y] = v;
    let s = x.abs() + y.abs();
    if s == 0.0 {
        return 0.0;
    }
    match (x >= 0.0, y >= 0.0) {
        (true, true) => y / s,
        (false, true) => 1.0 - x / s,
        (false, false) => 2.0 - y / s,
        (true, false) => 3.0 + x / s,
    }
}

/// A footprint edge relative to a ray origin: the parts of the 2-D ray-edge intersection that do
/// not depend on the direction.
#[derive(Clone, Copy, Debug)]
struct WallEdge {
    e: [f64; 2],
    /// Edge start minus origin.
    w: [f64; 2],
    w_cross_e: f64,
}

/// An [`Enclosure`] seen from one origin ([`Enclosure::seen_from`]).
pub(crate) struct WallsFrom<'a> {
    enclosure: &'a Enclosure,
    o: [f64; 3],
    edges: Vec<WallEdge>,
    /// Per sector of plan direction (by [`pseudo_angle`]), the edges seen in it.
    listed: Buckets,
}

impl WallsFrom<'_> {
    /// Transmittance factor for an escaping ray along unit `d`.
    pub(crate) fn factor(&self, d: [f64; 3]) -> f64 {
        let dh = (d[0] * d[0] + d[1] * d[1]).sqrt();
        if dh < 1e-12 {
            return 1.0;
        }
        let sectors = self.listed.len();
        let p = pseudo_angle([d[0], d[1]]);
        let k = ((p * sectors as f64 / 4.0) as usize).min(sectors - 1);
        let mut t_exit = f64::INFINITY;
        for &i in self.listed.get(k) {
            let g = &self.edges[i as usize];
            let den = d[0] * g.e[1] - d[1] * g.e[0];
            if den.abs() < 1e-300 {
                continue;
            }
            // The ray parameter first: most edges lie behind the ray or farther than the exit
            // found, and need no edge parameter.
            let t = g.w_cross_e / den;
            if !(t > 0.0 && t < t_exit) {
                continue;
            }
            let s = (g.w[0] * d[1] - g.w[1] * d[0]) / den;
            if (0.0..=1.0).contains(&s) {
                t_exit = t;
            }
        }
        if t_exit.is_finite() && self.o[2] + t_exit * d[2] < self.enclosure.side_height_m {
            self.enclosure.side_transmittance
        } else {
            1.0
        }
    }
}

/// Ray directions and weights (Wh/m2 at normal incidence) of a sky, fixed order.
pub fn sky_rays(
    sky: &CumulativeSky,
    rays_per_patch_axis: usize,
) -> Result<Vec<([f64; 3], f64)>, RadiationError> {
    let rays = sourced_sky_rays(sky, rays_per_patch_axis)?;
    Ok(rays.into_iter().map(|(ray, _)| ray).collect())
}

/// Where a ray of [`sky_rays`] comes from.
#[derive(Clone, Copy, Debug)]
enum RaySource {
    /// Cell `cell` (of [`SkyPatch::cells`]) of patch `patch`.
    Cell {
        patch: usize,
        cell: usize,
    },
    Sun,
}

/// A ray of a sky: direction and weight (Wh/m2 at normal incidence).
type SkyRay = ([f64; 3], f64);

/// [`sky_rays`], each ray with where it comes from.
fn sourced_sky_rays(
    sky: &CumulativeSky,
    rays_per_patch_axis: usize,
) -> Result<Vec<(SkyRay, RaySource)>, RadiationError> {
    if sky.patch_wh_m2.len() != sky.patches.len() {
        return Err(RadiationError::BadSky {
            values: sky.patch_wh_m2.len(),
            patches: sky.patches.len(),
        });
    }
    check_rays_per_patch(rays_per_patch_axis)?;
    let mut rays = Vec::new();
    for (patch, (p, &v)) in sky.patches.iter().zip(&sky.patch_wh_m2).enumerate() {
        if v > 0.0 {
            for (cell, (d, o)) in p.cells(rays_per_patch_axis).into_iter().enumerate() {
                rays.push((
                    (d, v * o / p.solid_angle_sr),
                    RaySource::Cell { patch, cell },
                ));
            }
        }
    }
    for s in &sky.suns {
        if s.dni_wh_m2 > 0.0 {
            rays.push(((s.dir, s.dni_wh_m2), RaySource::Sun));
        }
    }
    Ok(rays)
}

fn check_offset(opts: &RayOptions) -> Result<(), RadiationError> {
    if !(opts.offset_m.is_finite() && opts.offset_m >= 0.0) {
        return Err(RadiationError::BadOption {
            name: "offset_m",
            value: opts.offset_m,
            hint: "finite, >= 0",
        });
    }
    Ok(())
}

/// Points finite, one unit normal per point.
fn check_samples(points: &[[f64; 3]], normals: &[[f64; 3]]) -> Result<(), RadiationError> {
    if points.len() != normals.len() {
        return Err(RadiationError::LengthMismatch {
            points: points.len(),
            normals: normals.len(),
        });
    }
    for (i, (p, n)) in points.iter().zip(normals).enumerate() {
        if !p.iter().all(|x| x.is_finite()) {
            return Err(RadiationError::BadPoint {
                index: i,
                value: *p,
            });
        }
        let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if !(l.is_finite() && (l - 1.0).abs() < 1e-6) {
            return Err(RadiationError::BadNormal {
                index: i,
                value: *n,
            });
        }
    }
    Ok(())
}

/// Irradiation (Wh/m2 over the sky's period) at each point; see the module doc.
pub fn irradiation_at(
    points: &[[f64; 3]],
    normals: &[[f64; 3]],
    occluders: Option<&Bvh>,
    sky: &CumulativeSky,
    opts: &RayOptions,
    enclosure: Option<&Enclosure>,
) -> Result<Vec<f64>, RadiationError> {
    irradiation_at_monitored(
        points,
        normals,
        occluders,
        sky,
        opts,
        enclosure,
        &Unmonitored,
    )
}

/// [`irradiation_at`] that polls `monitor` between blocks of points and stops with
/// [`RadiationError::Cancelled`] when asked; the numbers are the same (each point is
/// independent of the blocks).
pub fn irradiation_at_monitored(
    points: &[[f64; 3]],
    normals: &[[f64; 3]],
    occluders: Option<&Bvh>,
    sky: &CumulativeSky,
    opts: &RayOptions,
    enclosure: Option<&Enclosure>,
    monitor: &dyn Monitor,
) -> Result<Vec<f64>, RadiationError> {
    irradiation(
        points, normals, occluders, sky, opts, enclosure, None, monitor,
    )
}

/// [`irradiation_at_monitored`] of the samples `sight` was traced from, the sky's patch rays
/// read from it (the suns' traced); the same numbers.
pub(crate) fn irradiation_seen(
    points: &[[f64; 3]],
    normals: &[[f64; 3]],
    occluders: &Bvh,
    sky: &CumulativeSky,
    opts: &RayOptions,
    sight: SkySight,
    monitor: &dyn Monitor,
) -> Result<Vec<f64>, RadiationError> {
    let (occluders, sight) = (Some(occluders), Some(sight));
    irradiation(points, normals, occluders, sky, opts, None, sight, monitor)
}

#[allow(clippy::too_many_arguments)]
fn irradiation(
    points: &[[f64; 3]],
    normals: &[[f64; 3]],
    occluders: Option<&Bvh>,
    sky: &CumulativeSky,
    opts: &RayOptions,
    enclosure: Option<&Enclosure>,
    sight: Option<SkySight>,
    monitor: &dyn Monitor,
) -> Result<Vec<f64>, RadiationError> {
    check_offset(opts)?;
    check_samples(points, normals)?;
    if let Some(e) = enclosure {
        e.validate()?;
    }
    let sourced = sourced_sky_rays(sky, opts.rays_per_patch_axis)?;
    let rays: Vec<SkyRay> = sourced.iter().map(|(ray, _)| *ray).collect();
    let off = opts.offset_m;
    let origins: Vec<[f64; 3]> = points
        .iter()
        .zip(normals)
        .map(|(p, n)| [p[0] + off * n[0], p[1] + off * n[1], p[2] + off * n[2]])
        .collect();
    let plan = match sight {
        Some(sight) => {
            sight.check(sky.patches.len(), points.len(), opts.rays_per_patch_axis)?;
            Some(sight.plan_of(sourced.iter().map(|(_, source)| *source)))
        }
        None => occluders
            .map(|b| sky_plan(b, &rays, &origins, |p| normals[p], monitor))
            .transpose()?,
    };
    Ok(par_map_polled(
        points.len(),
        rays.len(),
        monitor,
        || {
            occluders
                .zip(plan.as_ref())
                .map(|(b, plan)| Sightlines::new(b, plan))
        },
        |occluders, i| {
            let n = normals[i];
            sky_seen(i, origins[i], n, &rays, occluders.as_mut(), enclosure) + sky.ground_on(n)
        },
    )?)
}

/// Which of the rays along the cells of a sky's patches each of a set of samples sees: traced
/// once, read by the samples' irradiation ([`irradiation_seen`]) and their patch responses
/// ([`patch_response_seen`]).
pub(crate) struct SkySight {
    /// Per cell (the patches' cells in order), a row of bits per sample: blocked.
    table: HitTable,
    /// Per patch, its first cell.
    first_cell: Vec<usize>,
    /// What it was traced for: the samples and the cells a patch axis.
    samples: usize,
    rays_per_patch_axis: usize,
}

impl SkySight {
    /// The rays from `samples` along the cells of `patches` (`opts.rays_per_patch_axis` a
    /// side), each traced to infinity where it leaves the sample's front side; `None` when
    /// their table would pass [`MAX_TABLE_BITS`] (then trace them where they are read).
    pub(crate) fn new(
        samples: &WeightedSamples,
        occluders: &Bvh,
        patches: &[SkyPatch],
        opts: &RayOptions,
        monitor: &dyn Monitor,
    ) -> Result<Option<SkySight>, RadiationError> {
        samples.check(opts)?;
        check_rays_per_patch(opts.rays_per_patch_axis)?;
        let (mut dirs, mut first_cell) = (Vec::new(), Vec::with_capacity(patches.len()));
        for p in patches {
            first_cell.push(dirs.len());
            dirs.extend(p.cells(opts.rays_per_patch_axis).into_iter().map(|c| c.0));
        }
        if dirs.len().saturating_mul(samples.points.len()) > MAX_TABLE_BITS {
            return Ok(None);
        }
        let origins: Vec<[f64; 3]> = (0..samples.points.len())
            .map(|i| samples.origin(i, opts.offset_m))
            .collect();
        let normals = samples.normals;
        let facing = |j: usize, p: usize| facing(normals[p], dirs[j]);
        let table = match SightPlan::any_hits(occluders, &dirs, &origins, facing, monitor)? {
            SightPlan::Table(table) => table,
            plan => {
                // Answered origin by origin, a bit per direction: gathered into rows per
                // direction.
                let per_origin = par_map_polled(
                    origins.len(),
                    dirs.len(),
                    monitor,
                    || Sightlines::new(occluders, &plan),
                    |sightlines, p| {
                        let mut blocked = sightlines.from(p, origins[p], |j| facing(j, p));
                        let mut bits = vec![0u64; dirs.len().div_ceil(64)];
                        for (j, &d) in dirs.iter().enumerate() {
                            if facing(j, p).is_some() && blocked(j, d) {
                                bits[j / 64] |= 1 << (j % 64);
                            }
                        }
                        bits
                    },
                )?;
                let mut rows = vec![vec![0u64; origins.len().div_ceil(64)]; dirs.len()];
                for (p, bits) in per_origin.iter().enumerate() {
                    for (j, row) in rows.iter_mut().enumerate() {
                        row[p / 64] |= (bits[j / 64] >> (j % 64) & 1) << (p % 64);
                    }
                }
                HitTable { rows }
            }
        };
        Ok(Some(SkySight {
            table,
            first_cell,
            samples: samples.points.len(),
            rays_per_patch_axis: opts.rays_per_patch_axis,
        }))
    }

    /// Traced for `patches` patches, `points` samples and `rays_per_patch_axis` cells a patch
    /// axis, as asked (else an error: a caller's mistake, not the user's).
    fn check(
        &self,
        patches: usize,
        points: usize,
        rays_per_patch_axis: usize,
    ) -> Result<(), RadiationError> {
        let asked = (patches, points, rays_per_patch_axis);
        match asked
            == (
                self.first_cell.len(),
                self.samples,
                self.rays_per_patch_axis,
            ) {
            true => Ok(()),
            false => Err(RadiationError::SightMismatch),
        }
    }

    /// The plan that reads rays from these samples, coming from `sources` in turn
    /// ([`sourced_sky_rays`]): a patch's cell from its row, a sun through the tree.
    fn plan_of(self, sources: impl Iterator<Item = RaySource>) -> SightPlan {
        let rows = sources
            .map(|source| match source {
                RaySource::Cell { patch, cell } => (self.first_cell[patch] + cell) as u32,
                RaySource::Sun => u32::MAX,
            })
            .collect();
        SightPlan::Rows(self.table, rows)
    }
}

/// How one set of rays, one set of directions cast from each of a set of origins, is traced:
/// a few rays per origin through the tree, many as a [`RayFan`] from each origin, rays on rings
/// of altitude by counting the layers between silhouettes ([`SkyRings`]), or, from
/// many origins, each direction as parallel rays ([`ParallelRays`]) answered into a table
/// first; the same answers every way.
pub(crate) enum SightPlan {
    Tree,
    Fan(RayFan),
    Rings(Box<SkyRings>),
    Table(HitTable),
    /// Ray `i` read from row `rows[i]` of a table (`u32::MAX`: through the tree).
    Rows(HitTable, Vec<u32>),
}

/// Per direction and origin, whether the ray hits an occluder: a row of bits per direction.
pub(crate) struct HitTable {
    rows: Vec<Vec<u64>>,
}

impl HitTable {
    #[inline]
    fn get(&self, direction: usize, origin: usize) -> bool {
        self.rows[direction][origin / 64] >> (origin % 64) & 1 == 1
    }
}

/// The most table entries (bits) a [`SightPlan::Table`] may hold.
const MAX_TABLE_BITS: usize = 1 << 30;

/// Whether tracing each of `directions` from all of `origins` as parallel rays (one binning of
/// the triangles per direction) pays against tracing each ray through the tree: a binned
/// triangle costs about a twentieth of a ray through the tree.
fn parallel_rays_pay(bvh: &Bvh, directions: usize, origins: usize) -> bool {
    16 * origins >= bvh.len() && directions.saturating_mul(origins) <= MAX_TABLE_BITS
}

impl SightPlan {
    /// For any-hit rays along `dirs` from `origins`, ray `j` from origin `p` traced up to
    /// `t_max(j, p)` (not at all when `None`).
    pub(crate) fn any_hits(
        bvh: &Bvh,
        dirs: &[[f64; 3]],
        origins: &[[f64; 3]],
        t_max: impl Fn(usize, usize) -> Option<f64> + Sync,
        monitor: &dyn Monitor,
    ) -> Result<SightPlan, Cancelled> {
        if many_rays_per_origin(bvh, dirs.len()) {
            return Ok(SightPlan::many_rays(bvh, dirs));
        }
        if !parallel_rays_pay(bvh, dirs.len(), origins.len()) {
            return Ok(SightPlan::Tree);
        }
        let rays = ParallelRays::new(bvh, origins.to_vec());
        let rows = par_map_polled(
            dirs.len(),
            origins.len(),
            monitor,
            || (rays.bundle(), Vec::new()),
            |(bundle, hit), j| {
                bundle.any_hits(dirs[j], |p| t_max(j, p), hit);
                let mut row = vec![0u64; origins.len().div_ceil(64)];
                for (p, _) in hit.iter().enumerate().filter(|h| *h.1) {
                    row[p / 64] |= 1 << (p % 64);
                }
                row
            },
        )?;
        Ok(SightPlan::Table(HitTable { rows }))
    }

    /// For closest-hit rays along `dirs` (from origin after origin): as for
    /// [`SightPlan::any_hits`] when there are many, else the tree. Parallel rays beat the fan
    /// on the bench vault's gather but not in the Heimberg graph (docs/benchmarks.md), whose
    /// fan skips the triangles below its origins.
    pub(crate) fn closest_hits(bvh: &Bvh, dirs: &[[f64; 3]]) -> SightPlan {
        match many_rays_per_origin(bvh, dirs.len()) {
            true => SightPlan::many_rays(bvh, dirs),
            false => SightPlan::Tree,
        }
    }

    /// Many rays from each origin: counted along rings when they lie on rings of altitude
    /// (a sky's, or its mirror image below the horizon), else a fan.
    fn many_rays(bvh: &Bvh, dirs: &[[f64; 3]]) -> SightPlan {
        match SkyRings::new(bvh, dirs) {
            Some(rings) => SightPlan::Rings(Box::new(rings)),
            None => SightPlan::Fan(RayFan::new(dirs)),
        }
    }
}

/// The rays of a [`SightPlan`] from one origin after another (one per thread).
pub(crate) enum Sightlines<'a> {
    Tree(OriginRays<'a>),
    Fan {
        tracer: FanTracer<'a>,
        /// Per ray of the fan, its any-hit answer from the current origin.
        hit: Vec<bool>,
        /// Per ray of the fan, its closest hit from the current origin.
        closest: Vec<Option<(f64, usize)>>,
    },
    /// Answers counted along rings.
    Rings {
        tracer: Box<RingTracer<'a>>,
        /// Per ray, its closest hit from the current origin.
        closest: Vec<Option<(f64, usize)>>,
    },
    /// A table of any-hit answers (closest hits through the tree).
    Table(&'a HitTable, &'a Bvh),
    /// The same, ray `i` in row `rows[i]` (`u32::MAX`: through the tree).
    Rows(&'a HitTable, &'a [u32], &'a Bvh),
}

impl<'a> Sightlines<'a> {
    pub(crate) fn new(bvh: &'a Bvh, plan: &'a SightPlan) -> Sightlines<'a> {
        match plan {
            SightPlan::Fan(f) => Sightlines::Fan {
                tracer: FanTracer::new(f, bvh),
                hit: Vec::new(),
                closest: Vec::new(),
            },
            SightPlan::Tree => Sightlines::Tree(OriginRays::through_tree(bvh)),
            SightPlan::Rings(r) => Sightlines::Rings {
                tracer: Box::new(RingTracer::new(r, bvh)),
                closest: Vec::new(),
            },
            SightPlan::Table(t) => Sightlines::Table(t, bvh),
            SightPlan::Rows(t, rows) => Sightlines::Rows(t, rows, bvh),
        }
    }

    /// Aims at `o`: a fan traces all its rays (the closest hits or any hit), the tree waits
    /// for them one by one.
    fn aim(&mut self, o: [f64; 3], t_max: impl Fn(usize) -> Option<f64>, closest_hits: bool) {
        match self {
            Sightlines::Fan {
                tracer,
                hit,
                closest,
            } => match closest_hits {
                true => tracer.closest_hits(o, t_max, closest),
                false => tracer.any_hits(o, t_max, hit),
            },
            Sightlines::Tree(rays) => rays.aim(o),
            Sightlines::Rings { tracer, closest } => match closest_hits {
                true => tracer.closest_hits(o, t_max, closest),
                false => tracer.aim(o, t_max),
            },
            Sightlines::Table(..) | Sightlines::Rows(..) => {}
        }
    }

    /// From origin `p` at `o`: `blocked(i, d)` tells whether ray `i` (along `d`) hits an
    /// occluder before `t_max(i)` (the plan's `t_max(i, p)`); asked only for rays with
    /// `Some(t_max)`.
    pub(crate) fn from<'s, T: Fn(usize) -> Option<f64> + 's>(
        &'s mut self,
        p: usize,
        o: [f64; 3],
        t_max: T,
    ) -> impl FnMut(usize, [f64; 3]) -> bool + use<'a, 's, T> {
        self.aim(o, &t_max, false);
        move |i, d| match self {
            Sightlines::Tree(rays) => t_max(i).is_some_and(|t| rays.any_hit(d, t)),
            Sightlines::Fan { hit, .. } => hit[i],
            Sightlines::Rings { tracer, .. } => t_max(i).is_some_and(|t| tracer.blocked(i, t)),
            Sightlines::Table(table, _) => table.get(i, p),
            Sightlines::Rows(table, rows, bvh) => match rows[i] {
                u32::MAX => t_max(i).is_some_and(|t| bvh.any_hit(o, d, t)),
                row => table.get(row as usize, p),
            },
        }
    }

    /// From `o`: `closest(i, d)` is the closest hit `(t, original triangle index)` of ray `i`
    /// (along `d`) before `t_max(i)`; asked only for rays with `Some(t_max)`.
    pub(crate) fn closest_from<'s, T: Fn(usize) -> Option<f64> + 's>(
        &'s mut self,
        o: [f64; 3],
        t_max: T,
    ) -> impl FnMut(usize, [f64; 3]) -> Option<(f64, usize)> + use<'a, 's, T> {
        self.aim(o, &t_max, true);
        move |i, d| match self {
            Sightlines::Tree(rays) => t_max(i).and_then(|t| rays.closest_hit(d, t)),
            Sightlines::Fan { closest, .. } | Sightlines::Rings { closest, .. } => closest[i],
            Sightlines::Table(_, bvh) | Sightlines::Rows(_, _, bvh) => {
                t_max(i).and_then(|t| bvh.closest_hit(o, d, t))
            }
        }
    }
}

/// How far the sky ray along `d` is traced from an origin of normal `n`: to infinity when it
/// leaves the front side, not at all otherwise.
#[inline]
fn facing(n: [f64; 3], d: [f64; 3]) -> Option<f64> {
    (n[0] * d[0] + n[1] * d[1] + n[2] * d[2] > 0.0).then_some(f64::INFINITY)
}

/// The plan of the sky's `rays` from `origins` of `normals` ([`sky_seen`]'s).
pub(crate) fn sky_plan(
    bvh: &Bvh,
    rays: &[([f64; 3], f64)],
    origins: &[[f64; 3]],
    normals: impl Fn(usize) -> [f64; 3] + Sync,
    monitor: &dyn Monitor,
) -> Result<SightPlan, Cancelled> {
    let dirs: Vec<[f64; 3]> = rays.iter().map(|r| r.0).collect();
    SightPlan::any_hits(
        bvh,
        &dirs,
        origins,
        |j, p| facing(normals(p), dirs[j]),
        monitor,
    )
}

/// `sum_rays v max(0, n.d) V(o, d) T(d)`: the sky part of [`irradiation_at`] at origin `o`,
/// origin `p` of the occluders' plan ([`sky_plan`]).
fn sky_seen(
    p: usize,
    o: [f64; 3],
    n: [f64; 3],
    rays: &[([f64; 3], f64)],
    occluders: Option<&mut Sightlines>,
    enclosure: Option<&Enclosure>,
) -> f64 {
    let walls = enclosure.map(|en| en.seen_from(o));
    let cos = |d: [f64; 3]| n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
    match occluders {
        Some(s) => {
            let facing = |i: usize| facing(n, rays[i].0);
            sky_sum(rays, cos, walls.as_ref(), s.from(p, o, facing))
        }
        None => sky_sum(rays, cos, walls.as_ref(), |_, _| false),
    }
}

/// The sum of [`sky_seen`], in the rays' order, with `blocked(i, d)` the occlusion of ray `i`.
fn sky_sum(
    rays: &[([f64; 3], f64)],
    cos: impl Fn([f64; 3]) -> f64,
    walls: Option<&WallsFrom>,
    mut blocked: impl FnMut(usize, [f64; 3]) -> bool,
) -> f64 {
    let mut e = 0.0;
    for (i, &(d, v)) in rays.iter().enumerate() {
        let c = cos(d);
        if c <= 0.0 || blocked(i, d) {
            continue;
        }
        let t = walls.map_or(1.0, |w| w.factor(d));
        e += v * c * t;
    }
    e
}

/// Per-face sample: centroid, unit outward normal (right-hand winding), area m2.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceSamples {
    pub centroids: Vec<[f64; 3]>,
    pub normals: Vec<[f64; 3]>,
    pub areas_m2: Vec<f64>,
}

/// Centroids, outward normals (counter-clockwise winding seen from outside) and areas of faces.
pub fn face_samples(
    vertices: &[[f64; 3]],
    triangles: &[[u32; 3]],
) -> Result<FaceSamples, RadiationError> {
    let mut out = FaceSamples {
        centroids: vec![],
        normals: vec![],
        areas_m2: vec![],
    };
    for (t, tri) in triangles.iter().enumerate() {
        let mut v = [[0.0; 3]; 3];
        for k in 0..3 {
            v[k] = *vertices
                .get(tri[k] as usize)
                .ok_or(RadiationError::BadTriangle {
                    tri: t,
                    why: "vertex index out of range",
                })?;
        }
        let e1 = [v[1][0] - v[0][0], v[1][1] - v[0][1], v[1][2] - v[0][2]];
        let e2 = [v[2][0] - v[0][0], v[2][1] - v[0][1], v[2][2] - v[0][2]];
        let c = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let l = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        if !(l.is_finite() && l > 1e-300) {
            return Err(RadiationError::BadTriangle {
                tri: t,
                why: "zero area or non-finite vertices",
            });
        }
        out.centroids.push([
            (v[0][0] + v[1][0] + v[2][0]) / 3.0,
            (v[0][1] + v[1][1] + v[2][1]) / 3.0,
            (v[0][2] + v[1][2] + v[2][2]) / 3.0,
        ]);
        out.normals.push([c[0] / l, c[1] / l, c[2] / l]);
        out.areas_m2.push(0.5 * l);
    }
    Ok(out)
}

/// Maximum grid size accepted by [`grid_points`].
pub const MAX_GRID_POINTS: usize = 4_000_000;

/// The cells of an analysis grid: equal cells, at most `grid_m` on a side, that exactly tile a
/// footprint's bounding box (the midpoint rule, so a coarse grid still weighs the strips along
/// the sides as much as the middle).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridLayout {
    /// Lower-left corner of the bounding box (x, y), m.
    pub lo: [f64; 2],
    /// Cell size (x, y), m.
    pub cell: [f64; 2],
    /// Cells along x and y.
    pub n: [usize; 2],
}

impl GridLayout {
    pub fn new(footprint: &[[f64; 2]], grid_m: f64) -> Result<GridLayout, RadiationError> {
        if footprint.len() < 3
            || !footprint
                .iter()
                .all(|c| c[0].is_finite() && c[1].is_finite())
        {
            return Err(RadiationError::BadFootprint(footprint.len()));
        }
        if !(grid_m.is_finite() && grid_m > 0.0) {
            return Err(RadiationError::BadOption {
                name: "grid_m",
                value: grid_m,
                hint: "finite, > 0",
            });
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for c in footprint {
            for k in 0..2 {
                lo[k] = lo[k].min(c[k]);
                hi[k] = hi[k].max(c[k]);
            }
        }
        let nx = ((hi[0] - lo[0]) / grid_m).ceil().max(1.0);
        let ny = ((hi[1] - lo[1]) / grid_m).ceil().max(1.0);
        if nx * ny > MAX_GRID_POINTS as f64 {
            return Err(RadiationError::GridTooLarge {
                n: (nx * ny).min(usize::MAX as f64) as usize,
                max: MAX_GRID_POINTS,
            });
        }
        Ok(GridLayout {
            lo,
            cell: [(hi[0] - lo[0]) / nx, (hi[1] - lo[1]) / ny],
            n: [nx as usize, ny as usize],
        })
    }

    /// Plan area of one cell, m2.
    pub fn cell_area_m2(&self) -> f64 {
        self.cell[0] * self.cell[1]
    }

    /// Centre of cell `(i, j)`.
    pub fn centre(&self, i: usize, j: usize) -> [f64; 2] {
        [
            self.lo[0] + (i as f64 + 0.5) * self.cell[0],
            self.lo[1] + (j as f64 + 0.5) * self.cell[1],
        ]
    }

    /// Row-major index (y outer, x inner) of the cell holding `p`, if it lies in the box.
    pub fn cell_of(&self, p: [f64; 2]) -> Option<usize> {
        let i = ((p[0] - self.lo[0]) / self.cell[0]).floor();
        let j = ((p[1] - self.lo[1]) / self.cell[1]).floor();
        let inside = (0.0..self.n[0] as f64).contains(&i) && (0.0..self.n[1] as f64).contains(&j);
        inside.then(|| j as usize * self.n[0] + i as usize)
    }
}

/// Grid of points at `height_m`: the centres of the cells of [`GridLayout`] kept when inside
/// the footprint. Row-major (y outer, x inner).
pub fn grid_points(
    footprint: &[[f64; 2]],
    height_m: f64,
    grid_m: f64,
) -> Result<Vec<[f64; 3]>, RadiationError> {
    Ok(grid_cells(footprint, height_m, grid_m)?
        .1
        .into_iter()
        .map(|(_, p)| p)
        .collect())
}

/// Grid points with their row-major cell index in a [`GridLayout`].
pub type GridCells = Vec<(usize, [f64; 3])>;

/// [`grid_points`] with the layout and each point's row-major cell index.
pub fn grid_cells(
    footprint: &[[f64; 2]],
    height_m: f64,
    grid_m: f64,
) -> Result<(GridLayout, GridCells), RadiationError> {
    let layout = GridLayout::new(footprint, grid_m)?;
    if !height_m.is_finite() {
        return Err(RadiationError::BadOption {
            name: "height_m",
            value: height_m,
            hint: "finite",
        });
    }
    let mut out = Vec::new();
    for j in 0..layout.n[1] {
        for i in 0..layout.n[0] {
            let p = layout.centre(i, j);
            if point_in_polygon(p, footprint) {
                out.push((j * layout.n[0] + i, [p[0], p[1], height_m]));
            }
        }
    }
    Ok((layout, out))
}

/// Irradiation on upward-facing grid points under a shell with curtain walls.
/// Returns `(points, Wh/m2)`.
#[allow(clippy::too_many_arguments)]
pub fn grid_irradiation(
    shell_vertices: &[[f64; 3]],
    bvh: &Bvh,
    footprint: &[[f64; 2]],
    height_m: f64,
    grid_m: f64,
    side_transmittance: f64,
    sky: &CumulativeSky,
    opts: &RayOptions,
) -> Result<(Vec<[f64; 3]>, Vec<f64>), RadiationError> {
    let pts = grid_points(footprint, height_m, grid_m)?;
    let normals = vec![[0.0, 0.0, 1.0]; pts.len()];
    let enc = Enclosure::from_shell(footprint, shell_vertices, side_transmittance);
    let e = irradiation_at(&pts, &normals, Some(bvh), sky, opts, Some(&enc))?;
    Ok((pts, e))
}

/// Surface samples with weights, for [`hourly_irradiance`].
#[derive(Clone, Copy, Debug)]
pub struct WeightedSamples<'a> {
    pub points: &'a [[f64; 3]],
    /// Unit normals, one per point.
    pub normals: &'a [[f64; 3]],
    /// Weights, one per point, finite and >= 0 (areas in m2 give W; area shares give W/m2).
    pub weights: &'a [f64],
}

impl<'a> WeightedSamples<'a> {
    fn check(&self, opts: &RayOptions) -> Result<(), RadiationError> {
        check_offset(opts)?;
        check_samples(self.points, self.normals)?;
        if self.weights.len() != self.points.len() {
            return Err(RadiationError::WeightsMismatch {
                points: self.points.len(),
                weights: self.weights.len(),
            });
        }
        if let Some(i) = self
            .weights
            .iter()
            .position(|w| !(w.is_finite() && *w >= 0.0))
        {
            return Err(RadiationError::BadOption {
                name: "weights",
                value: self.weights[i],
                hint: "finite and >= 0",
            });
        }
        Ok(())
    }

    fn origin(&self, i: usize, off: f64) -> [f64; 3] {
        let (p, n) = (self.points[i], self.normals[i]);
        [p[0] + off * n[0], p[1] + off * n[1], p[2] + off * n[2]]
    }

    /// The occluders of beams cast from every sample: each direction as parallel rays when
    /// there are samples enough, else each ray through the tree.
    fn beams(&self, occluders: Option<&'a Bvh>, off: f64) -> Beams<'a> {
        match occluders {
            Some(b) if parallel_rays_pay(b, 1, self.points.len()) => {
                let origins = (0..self.points.len()).map(|i| self.origin(i, off));
                Beams::Parallel(ParallelRays::new(b, origins.collect()))
            }
            Some(b) => Beams::Tree(b),
            None => Beams::Open,
        }
    }

    /// `sum_i w_i max(0, n_i.d) V(p_i, d)`: the weighted response to a unit beam along `d`.
    fn beam_response(&self, d: [f64; 3], occluders: &mut Beam, off: f64) -> f64 {
        let mut hint = 0u32;
        if let Beam::Parallel(b, hit) = occluders {
            let lit = |i: usize| {
                (self.cos(i, d) > 0.0 && self.weights[i] != 0.0).then_some(f64::INFINITY)
            };
            b.any_hits(d, lit, hit);
        }
        self.response_to(d, |i| match occluders {
            Beam::Open => false,
            Beam::Tree(b) => b.any_hit_hint(self.origin(i, off), d, f64::INFINITY, &mut hint),
            Beam::Parallel(_, hit) => hit[i],
        })
    }

    fn cos(&self, i: usize, d: [f64; 3]) -> f64 {
        let n = self.normals[i];
        n[0] * d[0] + n[1] * d[1] + n[2] * d[2]
    }

    /// [`WeightedSamples::beam_response`] with `blocked(i)` the occlusion of sample `i`'s ray,
    /// asked only where the sample faces the beam and weighs.
    fn response_to(&self, d: [f64; 3], mut blocked: impl FnMut(usize) -> bool) -> f64 {
        let mut r = 0.0;
        for (i, w) in self.weights.iter().enumerate() {
            let c = self.cos(i, d);
            if c <= 0.0 || *w == 0.0 {
                continue;
            }
            if !blocked(i) {
                r += w * c;
            }
        }
        r
    }
}

/// How beams from samples are traced ([`WeightedSamples::beams`]).
enum Beams<'a> {
    Open,
    Tree(&'a Bvh),
    Parallel(ParallelRays<'a>),
}

impl Beams<'_> {
    /// A tracer of its own (one per thread).
    fn beam(&self) -> Beam<'_> {
        match self {
            Beams::Open => Beam::Open,
            Beams::Tree(b) => Beam::Tree(b),
            Beams::Parallel(p) => Beam::Parallel(Box::new(p.bundle()), Vec::new()),
        }
    }
}

/// One thread's tracer of [`Beams`] (with the parallel rays' answers).
enum Beam<'a> {
    Open,
    Tree(&'a Bvh),
    Parallel(Box<Bundle<'a>>, Vec<bool>),
}

/// Weighted patch responses `C_p = sum_cells (omega_c / Omega_p) R(d_c)`, `R` the beam response
/// of the samples: `sum_p C_p v_p` is the weighted irradiance under patch values `v_p`.
pub fn patch_response(
    samples: &WeightedSamples,
    occluders: Option<&Bvh>,
    patches: &[SkyPatch],
    opts: &RayOptions,
    monitor: &dyn Monitor,
) -> Result<Vec<f64>, RadiationError> {
    samples.check(opts)?;
    check_rays_per_patch(opts.rays_per_patch_axis)?;
    // Parallel over patches, each a fixed-order sum: bit-identical for any thread count.
    let rays_per_patch = opts.rays_per_patch_axis.pow(2) * samples.points.len();
    let beams = samples.beams(occluders, opts.offset_m);
    Ok(par_map_polled(
        patches.len(),
        rays_per_patch,
        monitor,
        || beams.beam(),
        |beam, i| {
            patch_sum(&patches[i], opts.rays_per_patch_axis, |_, d| {
                samples.beam_response(d, beam, opts.offset_m)
            })
        },
    )?)
}

/// [`patch_response`] of the samples `sight` was traced from, read from it; the same numbers.
pub(crate) fn patch_response_seen(
    samples: &WeightedSamples,
    patches: &[SkyPatch],
    opts: &RayOptions,
    sight: &SkySight,
) -> Vec<f64> {
    patches
        .iter()
        .zip(&sight.first_cell)
        .map(|(p, &first)| {
            patch_sum(p, opts.rays_per_patch_axis, |c, d| {
                samples.response_to(d, |i| sight.table.get(first + c, i))
            })
        })
        .collect()
}

/// `sum_cells (omega_c / Omega_p) R(c, d_c)` over the cells of patch `p`, in their order.
fn patch_sum(p: &SkyPatch, k: usize, mut response: impl FnMut(usize, [f64; 3]) -> f64) -> f64 {
    p.cells(k)
        .into_iter()
        .enumerate()
        .map(|(c, (d, o))| o / p.solid_angle_sr * response(c, d))
        .sum()
}

fn check_rays_per_patch(rays_per_patch_axis: usize) -> Result<(), RadiationError> {
    match (1..=16).contains(&rays_per_patch_axis) {
        true => Ok(()),
        false => Err(RadiationError::BadOption {
            name: "rays_per_patch_axis",
            value: rays_per_patch_axis as f64,
            hint: "use 1..=16",
        }),
    }
}

/// Hour-by-hour weighted irradiance of samples, fed one [`SkyHour`] at a time (from
/// [`sky_hours`] or [`crate::kernels::climate::sky::cumulative_sky_visiting`]); see [`hourly_irradiance`].
pub struct HourlyAccumulator<'a> {
    samples: WeightedSamples<'a>,
    occluders: Option<&'a Bvh>,
    offset_m: f64,
    ground_reflectance: f64,
    /// Per patch: the samples' weighted response.
    response: Vec<f64>,
    /// `sum_i w_i (1 - n_z,i) / 2`: the samples' view of the ground.
    ground_view: f64,
    hourly: Vec<f64>,
    suns: Vec<(usize, SunRay)>,
}

impl<'a> HourlyAccumulator<'a> {
    pub fn new(
        samples: WeightedSamples<'a>,
        occluders: Option<&'a Bvh>,
        sky: &SkyOptions,
        opts: &RayOptions,
        monitor: &dyn Monitor,
    ) -> Result<Self, RadiationError> {
        samples.check(opts)?;
        let patches = sky_patches(sky.subdivision)?;
        let response = patch_response(&samples, occluders, &patches, opts, monitor)?;
        Ok(Self::with_response(samples, occluders, sky, opts, response))
    }

    /// [`HourlyAccumulator::new`] of the samples `sight` was traced from along the patches of
    /// `sky`'s subdivision, their responses read from it; the same numbers.
    pub(crate) fn seen(
        samples: WeightedSamples<'a>,
        occluders: &'a Bvh,
        sky: &SkyOptions,
        opts: &RayOptions,
        sight: &SkySight,
    ) -> Result<Self, RadiationError> {
        samples.check(opts)?;
        let patches = sky_patches(sky.subdivision)?;
        sight.check(
            patches.len(),
            samples.points.len(),
            opts.rays_per_patch_axis,
        )?;
        let response = patch_response_seen(&samples, &patches, opts, sight);
        Ok(Self::with_response(
            samples,
            Some(occluders),
            sky,
            opts,
            response,
        ))
    }

    fn with_response(
        samples: WeightedSamples<'a>,
        occluders: Option<&'a Bvh>,
        sky: &SkyOptions,
        opts: &RayOptions,
        response: Vec<f64>,
    ) -> Self {
        let ground_view = samples
            .normals
            .iter()
            .zip(samples.weights)
            .map(|(n, w)| w * 0.5 * (1.0 - n[2].clamp(-1.0, 1.0)))
            .sum();
        HourlyAccumulator {
            samples,
            occluders,
            offset_m: opts.offset_m,
            ground_reflectance: sky.ground_reflectance,
            response,
            ground_view,
            hourly: Vec::new(),
            suns: Vec::new(),
        }
    }

    /// Adds the diffuse (and patch-direct) and ground parts of one hour; the hour's sun is kept
    /// for [`HourlyAccumulator::finish`].
    pub fn add(&mut self, h: &SkyHour<'_>) {
        // The hour must come from a sky of the subdivision given to `new`.
        debug_assert_eq!(h.patch_wh_m2.len(), self.response.len());
        let sky: f64 = self
            .response
            .iter()
            .zip(h.patch_wh_m2)
            .map(|(c, v)| c * v)
            .sum();
        self.hourly
            .push(sky + self.ground_reflectance * h.ghi_wh_m2 * self.ground_view);
        self.suns.extend(h.sun.map(|s| (self.hourly.len() - 1, s)));
    }

    /// The hourly series, with each hour's beam traced from every sample (in parallel, one
    /// fixed-order sum per hour).
    pub fn finish(mut self, monitor: &dyn Monitor) -> Result<Vec<f64>, Cancelled> {
        let (samples, occluders, off) = (&self.samples, self.occluders, self.offset_m);
        let suns = &self.suns;
        let tracers = samples.beams(occluders, off);
        let beams = par_map_polled(
            suns.len(),
            samples.points.len(),
            monitor,
            || tracers.beam(),
            |beam, i| {
                let s = &suns[i].1;
                s.dni_wh_m2 * samples.beam_response(s.dir, beam, off)
            },
        )?;
        for ((h, _), b) in self.suns.iter().zip(beams) {
            self.hourly[*h] += b;
        }
        Ok(self.hourly)
    }
}

/// Hourly weighted irradiance `sum_i w_i E_i(t)` (Wh per hour) of the samples under each hour's
/// Perez sky ([`sky_hours`]): the patch responses times the hour's patch values, plus in `Sun`
/// mode the hour's beam traced from every sample, plus the ground-reflected part
/// `rho GHI(t) sum_i w_i (1 - n_z,i) / 2` (unshaded, as in [`irradiation_at`]). Its sum over the
/// hours equals the cumulative sky's irradiation of the same samples (`sun_merge_deg` 0).
pub fn hourly_irradiance(
    samples: &WeightedSamples,
    occluders: Option<&Bvh>,
    input: &HourlyInput,
    sky: &SkyOptions,
    opts: &RayOptions,
) -> Result<Vec<f64>, RadiationError> {
    let mut acc = HourlyAccumulator::new(*samples, occluders, sky, opts, &Unmonitored)?;
    sky_hours(input, sky, |h| acc.add(&h), &Unmonitored)?;
    Ok(acc.finish(&Unmonitored)?)
}

pub mod interreflection;
pub mod shell;

#[cfg(test)]
mod tests;
