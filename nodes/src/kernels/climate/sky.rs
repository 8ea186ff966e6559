//! Sky subdivisions, the Perez all-weather sky and cumulative (annual) skies.
//!
//! # Patches
//! Tregenza (145) and Reinhart MF:m subdivisions exactly as Radiance `gendaymtx`'s `rh_init`
//! (and `reinhart.cal`): 7 altitude rows of 30, 30, 24, 24, 18, 12, 6 patches, each row split
//! into `m` rows and each patch into `m` columns, band height `alpha = 90 deg / (7 m + 0.5)` and a
//! polar cap of half-width `alpha / 2`. MF:1 is Tregenza (12 deg bands, 6 deg cap), MF:2 gives 577.
//! Directions: x east, y north, z up; azimuth measured from north towards east; column `j` of a
//! row with `n` patches is centred on azimuth `2 pi j / n` (so column 0 is centred on north).
//! Patch solid angles are exact (`dphi (sin a2 - sin a1)`) and sum to 2 pi.
//!
//! # Perez all-weather model
//! Relative radiance `lv = (1 + a exp(b / cos Z)) (1 + c exp(d gamma) + e cos^2 gamma)`
//! (Perez, Seals & Michalsky 1993, Solar Energy 50(3):235-245, eq. 1), parameters from Table 1 of
//! that paper (with the 1993 erratum, Solar Energy 51(5):423) via eqs. 6-8, the same table and the
//! same special cases as Radiance `gendaymtx.c` / `gendaylit` (clearness bin 1 uses eqs. 7/8 for
//! c and d; delta >= 0.2 for 1.065 < eps < 2.8; eps clamped to [1, 11.9], delta to [0.01, 0.6];
//! sun zenith clamped to [3, 90] deg). Sky clearness eps and brightness delta follow Perez et al.
//! 1990 (Solar Energy 44(5)), eqs. 1-2, with the Kasten (1966) air mass, solar constant
//! 1367 W/m2 and the Spencer/Sen eccentricity from the day of year.
//!
//! Each patch's relative radiance is the mean over `perez_samples^2` sub-cells (1 = patch centre,
//! as gendaymtx does); the patches are then scaled so that the piecewise-constant sky gives
//! exactly DHI on an unobstructed horizontal plane, using each patch's exact mean cosine
//! `(sin a1 + sin a2) / 2` (gendaymtx uses the centre cosine; the difference is < 0.5 %).
//! This is the *radiance* distribution (gendaymtx `-O1`); luminous efficacy is not needed.
//!
//! # Direct
//! * [`DirectMode::Patches`] adds each hour's DNI to the `nearest` patches around the sun with
//!   gendaymtx's weights `1 / (1.002 - cos(angle))` (nearest = 1 is Ladybug/`gendaymtx -5`-like;
//!   gendaymtx's default is 4). The sun is thereby moved to patch centres: a few % error on tilted
//!   planes, ~1 % on the horizontal.
//! * [`DirectMode::Sun`] keeps every hour's sun as its own direction (DNI in Wh/m2) for exact
//!   ray tracing; costs one ray per sun hour per point.
//!
//! Hours whose sun is at or below the horizon carry no direct (their DNI is reported in
//! [`CumulativeSky::dropped_direct_wh_m2`]); their diffuse is still distributed (sun on the horizon).
//!
//! # Ground
//! Isotropic ground of reflectance `rho` lit by the EPW GHI: a surface with unit normal `n`
//! receives `rho GHI (1 - n_z) / 2` ([`CumulativeSky::ground_on`]). The ground is *not* occluded by
//! the shell in this model (for upward-facing analysis points it contributes nothing anyway).
//!
//! Output values are Wh/m2 of `radiance x solid angle` per patch, i.e. the irradiation a surface
//! facing the patch (normal incidence) would receive from it.

use std::f64::consts::PI;
use thiserror::Error;

use crate::kernels::monitor::{Cancelled, Monitor, Unmonitored};

/// Sky subdivision scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SkySubdivision {
    /// 145 patches (Tregenza 1987), = Reinhart MF:1.
    Tregenza,
    /// Reinhart subdivision MF:`mf` (`mf` 1..=8); MF:2 gives 577 patches.
    Reinhart { mf: u32 },
}

impl SkySubdivision {
    /// Patches of the subdivision: 144 MF^2 + 1 (Reinhart), 145 for Tregenza (MF:1).
    pub fn patch_count(self) -> Result<usize, SkyError> {
        let mf = self.mf()? as usize;
        Ok(144 * mf * mf + 1)
    }

    fn mf(self) -> Result<u32, SkyError> {
        match self {
            SkySubdivision::Tregenza => Ok(1),
            SkySubdivision::Reinhart { mf } if (1..=8).contains(&mf) => Ok(mf),
            SkySubdivision::Reinhart { mf } => Err(SkyError::BadSubdivision { mf }),
        }
    }
}

/// One sky patch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkyPatch {
    /// Unit vector to the patch centre.
    pub dir: [f64; 3],
    /// Solid angle, sr.
    pub solid_angle_sr: f64,
    /// Altitude row, 0 = lowest; the zenith cap is the last row.
    pub row: usize,
    /// Column within the row (0 centred on north, increasing towards east).
    pub col: usize,
    /// Altitude range, rad.
    pub alt_min_rad: f64,
    pub alt_max_rad: f64,
    /// Azimuth of the centre (from north towards east) and full azimuthal width, rad.
    /// The cap has width 2 pi.
    pub az_centre_rad: f64,
    pub az_width_rad: f64,
    /// True for the zenith cap.
    pub is_cap: bool,
}

impl SkyPatch {
    /// Exact mean of `sin(altitude)` (horizontal cosine) over the patch solid angle.
    pub fn mean_cos_z(&self) -> f64 {
        0.5 * (self.alt_min_rad.sin() + self.alt_max_rad.sin())
    }

    /// Sub-cells `(unit direction, solid angle sr)` splitting the patch into `k x k` cells
    /// (the cap into `k` rings of `4k` sectors, or its centre for `k = 1`).
    pub fn cells(&self, k: usize) -> Vec<([f64; 3], f64)> {
        let k = k.max(1);
        if self.is_cap && k == 1 {
            return vec![([0.0, 0.0, 1.0], self.solid_angle_sr)];
        }
        let (na, nz) = if self.is_cap { (4 * k, k) } else { (k, k) };
        let da = (self.alt_max_rad - self.alt_min_rad) / nz as f64;
        let dphi = self.az_width_rad / na as f64;
        let az0 = self.az_centre_rad - 0.5 * self.az_width_rad;
        let mut out = Vec::with_capacity(na * nz);
        for i in 0..nz {
            let a1 = self.alt_min_rad + da * i as f64;
            let a2 = a1 + da;
            let am = 0.5 * (a1 + a2);
            let om = dphi * (a2.sin() - a1.sin());
            for j in 0..na {
                let az = az0 + dphi * (j as f64 + 0.5);
                out.push((dir_from_alt_az(am, az), om));
            }
        }
        out
    }
}

/// Unit vector from altitude and azimuth (from north towards east), radians.
pub fn dir_from_alt_az(alt: f64, az: f64) -> [f64; 3] {
    let c = alt.cos();
    [c * az.sin(), c * az.cos(), alt.sin()]
}

/// Errors of the sky kernels.
#[derive(Debug, Error, PartialEq)]
pub enum SkyError {
    #[error(transparent)]
    Cancelled(#[from] Cancelled),
    #[error("Reinhart subdivision mf = {mf} is not supported; use 1..=8 (2 gives 577 patches)")]
    BadSubdivision { mf: u32 },
    #[error("hourly input `{name}` has {len} entries but sun_dirs has {expected}; give one value per hour")]
    LengthMismatch {
        name: &'static str,
        len: usize,
        expected: usize,
    },
    #[error("hourly input `{name}` at hour index {hour} is {value} (must be finite and >= 0)")]
    BadValue {
        name: &'static str,
        hour: usize,
        value: f64,
    },
    #[error("sun_dirs[{hour}] = {value:?} is not a unit vector; normalise the sun directions")]
    BadSunDir { hour: usize, value: [f64; 3] },
    #[error("ground_reflectance = {0} must lie in [0, 1]")]
    BadReflectance(f64),
    #[error("`{name}` = {value} is out of range ({hint})")]
    BadOption {
        name: &'static str,
        value: f64,
        hint: &'static str,
    },
    #[error("the precomputed diffuse skies are for {given}, the analysis asks for {wanted}; compute them with the analysis' sky options")]
    DiffuseMismatch { given: String, wanted: String },
}

/// All patches of a subdivision, ordered row by row from the horizon, cap last.
pub fn sky_patches(sub: SkySubdivision) -> Result<Vec<SkyPatch>, SkyError> {
    const TNAZ: [usize; 7] = [30, 30, 24, 24, 18, 12, 6];
    let m = sub.mf()? as usize;
    let alpha = (PI / 2.0) / ((7 * m) as f64 + 0.5);
    let mut out = Vec::with_capacity(145 * m * m);
    for i in 0..7 * m {
        let a1 = alpha * i as f64;
        let a2 = alpha * (i + 1) as f64;
        let n = TNAZ[i / m] * m;
        let dphi = 2.0 * PI / n as f64;
        let om = dphi * (a2.sin() - a1.sin());
        for j in 0..n {
            let az = dphi * j as f64;
            out.push(SkyPatch {
                dir: dir_from_alt_az(0.5 * (a1 + a2), az),
                solid_angle_sr: om,
                row: i,
                col: j,
                alt_min_rad: a1,
                alt_max_rad: a2,
                az_centre_rad: az,
                az_width_rad: dphi,
                is_cap: false,
            });
        }
    }
    let a1 = alpha * (7 * m) as f64;
    out.push(SkyPatch {
        dir: [0.0, 0.0, 1.0],
        solid_angle_sr: 2.0 * PI * (1.0 - a1.sin()),
        row: 7 * m,
        col: 0,
        alt_min_rad: a1,
        alt_max_rad: PI / 2.0,
        az_centre_rad: 0.0,
        az_width_rad: 2.0 * PI,
        is_cap: true,
    });
    Ok(out)
}

/// How direct (beam) radiation is represented.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DirectMode {
    /// DNI spread to the `nearest` (1..=4) patches around the sun (gendaymtx weighting).
    Patches { nearest: usize },
    /// Every sun hour kept as a separate direction.
    Sun,
}

/// A sun direction with its direct normal irradiation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SunRay {
    pub dir: [f64; 3],
    pub dni_wh_m2: f64,
}

/// Options for [`cumulative_sky`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkyOptions {
    pub subdivision: SkySubdivision,
    pub direct: DirectMode,
    /// Ground (albedo) reflectance, default 0.2.
    pub ground_reflectance: f64,
    /// Sub-samples per patch axis for the Perez radiance integration (1 = centre, default 3).
    pub perez_samples: usize,
    /// Sun mode only: merge suns falling in the same cell of a `sun_merge_deg` altitude x
    /// azimuth grid (azimuth step widened by 1/cos(alt)) into one ray along their DNI-weighted
    /// vector sum (length = DNI), which keeps the cosine sum exact on every plane that faces
    /// all merged suns; only the shadow test is approximated. 0 = keep every hour (default).
    pub sun_merge_deg: f64,
}

impl Default for SkyOptions {
    fn default() -> Self {
        SkyOptions {
            subdivision: SkySubdivision::Reinhart { mf: 2 },
            direct: DirectMode::Sun,
            ground_reflectance: 0.2,
            perez_samples: 3,
            sun_merge_deg: 0.0,
        }
    }
}

/// Hourly inputs as plain slices, one entry per hour.
#[derive(Clone, Copy, Debug)]
pub struct HourlyInput<'a> {
    /// Unit vectors toward the sun.
    pub sun_dirs: &'a [[f64; 3]],
    pub dni_wh_m2: &'a [f64],
    pub dhi_wh_m2: &'a [f64],
    pub ghi_wh_m2: &'a [f64],
    /// 1..=366, for the extraterrestrial irradiance.
    pub day_of_year: &'a [u32],
    /// Solar zenith angle, deg (used for the Perez eps/delta/air mass).
    pub zenith_deg: &'a [f64],
    /// These hours' Perez diffuse skies computed before ([`diffuse_skies`]), used instead of
    /// evaluating them again; they must be for the same hours and the analysis' subdivision and
    /// Perez samples. `None`: evaluated hour by hour.
    pub diffuse: Option<&'a DiffuseSkies>,
}

/// Why a weather file's hourly sky could not be built.
#[derive(Debug, Error)]
pub enum WeatherSkyError {
    #[error(transparent)]
    Weather(#[from] crate::kernels::climate::epw::EpwError),
    #[error(transparent)]
    Sun(#[from] crate::kernels::climate::sun::SunError),
    #[error("has {0} records per hour; the Perez sky takes hourly irradiation (W/m2 means of each hour): give an hourly weather file")]
    SubHourly(u32),
}

/// The hourly inputs of a weather year, owned: the sun at each row's middle (SPA at the file's
/// location, default atmosphere and Delta T), the irradiation columns and the day of the year.
#[derive(Clone, Debug, PartialEq)]
pub struct WeatherSky {
    pub sun_dirs: Vec<[f64; 3]>,
    pub zenith_deg: Vec<f64>,
    pub day_of_year: Vec<u32>,
    pub dni_wh_m2: Vec<f64>,
    pub dhi_wh_m2: Vec<f64>,
    pub ghi_wh_m2: Vec<f64>,
}

impl WeatherSky {
    /// From a parsed hourly weather file whose clock is `timestamps`; every irradiation row must
    /// be present.
    pub fn from_weather(
        w: &crate::kernels::climate::epw::Weather,
        timestamps: crate::kernels::climate::epw::Timestamps,
    ) -> Result<WeatherSky, WeatherSkyError> {
        use crate::kernels::climate::sun::{spa_batch, Atmosphere, Site, DEFAULT_DELTA_T_S};
        if w.records_per_hour != 1 {
            return Err(WeatherSkyError::SubHourly(w.records_per_hour));
        }
        let r = &w.records;
        let dni = r.direct_normal_wh_m2.require("direct normal irradiation")?;
        let dhi = r
            .diffuse_horizontal_wh_m2
            .require("diffuse horizontal irradiation")?;
        let ghi = r
            .global_horizontal_wh_m2
            .require("global horizontal irradiation")?;
        let l = &w.location;
        let site = Site {
            latitude_deg: l.latitude_deg,
            longitude_deg: l.longitude_deg,
            elevation_m: l.elevation_m,
        };
        let sun = spa_batch(
            &w.hour_mid_instants(timestamps, None)?,
            &site,
            &Atmosphere::default(),
            DEFAULT_DELTA_T_S,
        )?;
        Ok(WeatherSky {
            sun_dirs: sun.iter().map(|s| s.direction_enu()).collect(),
            zenith_deg: sun.iter().map(|s| s.zenith_deg).collect(),
            day_of_year: (0..r.len())
                .map(|i| {
                    crate::kernels::climate::time::day_of_year(
                        r.year[i] as i64,
                        r.month[i] as u32,
                        r.day[i] as u32,
                    )
                })
                .collect(),
            dni_wh_m2: dni.to_vec(),
            dhi_wh_m2: dhi.to_vec(),
            ghi_wh_m2: ghi.to_vec(),
        })
    }

    pub fn input(&self) -> HourlyInput<'_> {
        HourlyInput {
            sun_dirs: &self.sun_dirs,
            dni_wh_m2: &self.dni_wh_m2,
            dhi_wh_m2: &self.dhi_wh_m2,
            ghi_wh_m2: &self.ghi_wh_m2,
            day_of_year: &self.day_of_year,
            zenith_deg: &self.zenith_deg,
            diffuse: None,
        }
    }
}

/// A cumulative sky.
#[derive(Clone, Debug, PartialEq)]
pub struct CumulativeSky {
    pub patches: Vec<SkyPatch>,
    /// Per patch: radiance x solid angle, Wh/m2.
    pub patch_wh_m2: Vec<f64>,
    /// Sun mode: one entry per sun-up hour with DNI > 0 (empty in Patches mode).
    pub suns: Vec<SunRay>,
    pub direct: DirectMode,
    pub ground_reflectance: f64,
    /// Sum of GHI over the period, Wh/m2.
    pub ghi_sum_wh_m2: f64,
    /// DNI of hours with the sun at/below the horizon, not represented, Wh/m2.
    pub dropped_direct_wh_m2: f64,
}

impl CumulativeSky {
    /// Ground-reflected irradiation on an unobstructed surface with unit normal `n`, Wh/m2.
    pub fn ground_on(&self, n: [f64; 3]) -> f64 {
        self.ground_reflectance * self.ghi_sum_wh_m2 * 0.5 * (1.0 - n[2].clamp(-1.0, 1.0))
    }
}

/// Perez (1993) Table 1 coefficients a1..a4, b1..b4, c1..c4, d1..d4, e1..e4 for the 8 clearness
/// bins (same values as Radiance gendaymtx.c `PerezCoeff`).
const PEREZ: [[f64; 20]; 8] = [
    [
        1.3525, -0.2576, -0.2690, -1.4366, -0.7670, 0.0007, 1.2734, -0.1233, 2.8000, 0.6004,
        1.2375, 1.0000, 1.8734, 0.6297, 0.9738, 0.2809, 0.0356, -0.1246, -0.5718, 0.9938,
    ],
    [
        -1.2219, -0.7730, 1.4148, 1.1016, -0.2054, 0.0367, -3.9128, 0.9156, 6.9750, 0.1774, 6.4477,
        -0.1239, -1.5798, -0.5081, -1.7812, 0.1080, 0.2624, 0.0672, -0.2190, -0.4285,
    ],
    [
        -1.1000, -0.2515, 0.8952, 0.0156, 0.2782, -0.1812, -4.5000, 1.1766, 24.7219, -13.0812,
        -37.7000, 34.8438, -5.0000, 1.5218, 3.9229, -2.6204, -0.0156, 0.1597, 0.4199, -0.5562,
    ],
    [
        -0.5484, -0.6654, -0.2672, 0.7117, 0.7234, -0.6219, -5.6812, 2.6297, 33.3389, -18.3000,
        -62.2500, 52.0781, -3.5000, 0.0016, 1.1477, 0.1062, 0.4659, -0.3296, -0.0876, -0.0329,
    ],
    [
        -0.6000, -0.3566, -2.5000, 2.3250, 0.2937, 0.0496, -5.6812, 1.8415, 21.0000, -4.7656,
        -21.5906, 7.2492, -3.5000, -0.1554, 1.4062, 0.3988, 0.0032, 0.0766, -0.0656, -0.1294,
    ],
    [
        -1.0156, -0.3670, 1.0078, 1.4051, 0.2875, -0.5328, -3.8500, 3.3750, 14.0000, -0.9999,
        -7.1406, 7.5469, -3.4000, -0.1078, -1.0750, 1.5702, -0.0672, 0.4016, 0.3017, -0.4844,
    ],
    [
        -1.0000, 0.0211, 0.5025, -0.5119, -0.3000, 0.1922, 0.7023, -1.6317, 19.0000, -5.0000,
        1.2438, -1.9094, -4.0000, 0.0250, 0.3844, 0.2656, 1.0468, -0.3788, -2.4517, 1.4656,
    ],
    [
        -1.0500, 0.0289, 0.4260, 0.3590, -0.3250, 0.1156, 0.7781, 0.0025, 31.0625, -14.5000,
        -46.1148, 55.3750, -7.2312, 0.4050, 13.3500, 0.6234, 1.5000, -0.6426, 1.8564, 0.5636,
    ],
];
const EPS_BOUNDS: [f64; 7] = [1.065, 1.230, 1.500, 1.950, 2.800, 4.500, 6.200];

/// Perez model parameters `[a, b, c, d, e]` for sun zenith `z_rad` (clamped to [3, 90] deg),
/// clearness `eps` and brightness `delta` (clamped as in gendaymtx).
pub fn perez_parameters(z_rad: f64, eps: f64, delta: f64) -> [f64; 5] {
    let z = z_rad.clamp(3f64.to_radians(), PI / 2.0);
    let eps = eps.clamp(1.0, 11.9);
    let mut delta = delta.clamp(0.01, 0.6);
    if eps > 1.065 && eps < 2.8 {
        delta = delta.max(0.2);
    }
    let bin = EPS_BOUNDS.iter().filter(|&&b| eps >= b).count();
    let x = &PEREZ[bin];
    let lin = |i: usize| x[4 * i] + x[4 * i + 1] * z + delta * (x[4 * i + 2] + x[4 * i + 3] * z);
    if bin == 0 {
        let c = (delta * (x[8] + x[9] * z)).powf(x[10]).exp() - x[11];
        let d = -(delta * (x[12] + x[13] * z)).exp() + x[14] + delta * x[15];
        [lin(0), lin(1), c, d, lin(4)]
    } else {
        [lin(0), lin(1), lin(2), lin(3), lin(4)]
    }
}

/// Relative Perez radiance at zenith angle `zeta` of the sky point and angle `gamma` to the sun
/// (rad); negative values are clipped to 0 (as gendaymtx).
pub fn perez_relative(p: &[f64; 5], zeta: f64, gamma: f64) -> f64 {
    perez_relative_cz(p, zeta.cos().max(1e-6), gamma)
}

/// [`perez_relative`] from `cz = max(cos zeta, 1e-6)`, which a fixed sky point keeps every hour.
fn perez_relative_cz(p: &[f64; 5], cz: f64, gamma: f64) -> f64 {
    radiance_or_zero(
        (1.0 + p[0] * (p[1] / cz).exp())
            * (1.0 + p[2] * (p[3] * gamma).exp() + p[4] * gamma.cos().powi(2)),
    )
}

/// A relative radiance from the Perez formula, 0 where it is negative or not finite (an
/// overflow of `exp` at the horizon).
#[inline]
fn radiance_or_zero(v: f64) -> f64 {
    if v.is_finite() {
        v.max(0.0)
    } else {
        0.0
    }
}

/// Sky clearness eps and brightness delta (Perez et al. 1990, eqs. 1-2).
pub fn perez_clearness_brightness(
    dni: f64,
    dhi: f64,
    zenith_rad: f64,
    day_of_year: u32,
) -> (f64, f64) {
    let z = zenith_rad.clamp(3f64.to_radians(), PI / 2.0);
    let k = 1.041 * z.powi(3);
    let eps = if dhi > 0.0 {
        ((dhi + dni) / dhi + k) / (1.0 + k)
    } else {
        11.9
    };
    let zd = z.to_degrees();
    let am = 1.0 / (z.cos() + 0.15 * (93.885 - zd).powf(-1.253));
    let g = (day_of_year.max(1) as f64 - 1.0) * 2.0 * PI / 365.0;
    let e0 = 1.00011
        + 0.034221 * g.cos()
        + 0.00128 * g.sin()
        + 0.000719 * (2.0 * g).cos()
        + 0.000077 * (2.0 * g).sin();
    let delta = dhi * am / (1367.0 * e0);
    (eps, delta)
}

fn check(name: &'static str, v: &[f64], n: usize) -> Result<(), SkyError> {
    if v.len() != n {
        return Err(SkyError::LengthMismatch {
            name,
            len: v.len(),
            expected: n,
        });
    }
    for (h, &x) in v.iter().enumerate() {
        if !(x.is_finite() && x >= 0.0) {
            return Err(SkyError::BadValue {
                name,
                hour: h,
                value: x,
            });
        }
    }
    Ok(())
}

/// One hour of the sky, as [`sky_hours`] visits it.
#[derive(Clone, Copy, Debug)]
pub struct SkyHour<'a> {
    pub hour: usize,
    /// Per patch: radiance x solid angle over the hour, Wh/m2; the direct part is included in
    /// `Patches` mode.
    pub patch_wh_m2: &'a [f64],
    /// `Sun` mode: the hour's sun, if above the horizon with DNI > 0.
    pub sun: Option<SunRay>,
    pub ghi_wh_m2: f64,
    /// DNI with the sun at or below the horizon, not represented, Wh/m2.
    pub dropped_direct_wh_m2: f64,
}

fn check_hourly(input: &HourlyInput, opts: &SkyOptions) -> Result<(), SkyError> {
    let n = input.sun_dirs.len();
    check("dni_wh_m2", input.dni_wh_m2, n)?;
    check("dhi_wh_m2", input.dhi_wh_m2, n)?;
    check("ghi_wh_m2", input.ghi_wh_m2, n)?;
    check("zenith_deg", input.zenith_deg, n)?;
    if input.day_of_year.len() != n {
        return Err(SkyError::LengthMismatch {
            name: "day_of_year",
            len: input.day_of_year.len(),
            expected: n,
        });
    }
    for (h, s) in input.sun_dirs.iter().enumerate() {
        let l = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
        if !(l.is_finite() && (l - 1.0).abs() < 1e-6) {
            return Err(SkyError::BadSunDir { hour: h, value: *s });
        }
    }
    if !(0.0..=1.0).contains(&opts.ground_reflectance) {
        return Err(SkyError::BadReflectance(opts.ground_reflectance));
    }
    if !(1..=16).contains(&opts.perez_samples) {
        return Err(SkyError::BadOption {
            name: "perez_samples",
            value: opts.perez_samples as f64,
            hint: "use 1..=16",
        });
    }
    if let DirectMode::Patches { nearest } = opts.direct {
        if !(1..=4).contains(&nearest) {
            return Err(SkyError::BadOption {
                name: "DirectMode::Patches.nearest",
                value: nearest as f64,
                hint: "use 1..=4",
            });
        }
    }
    if !(opts.sun_merge_deg.is_finite() && (0.0..=10.0).contains(&opts.sun_merge_deg)) {
        return Err(SkyError::BadOption {
            name: "sun_merge_deg",
            value: opts.sun_merge_deg,
            hint: "use 0..=10 deg",
        });
    }
    Ok(())
}

/// Builds the cumulative Perez sky over all hours: the sum of the [`sky_hours`].
pub fn cumulative_sky(input: &HourlyInput, opts: &SkyOptions) -> Result<CumulativeSky, SkyError> {
    cumulative_sky_visiting(input, opts, |_| {}, &Unmonitored)
}

/// [`cumulative_sky`] that also shows each hour to `visit`, so an hourly analysis shares the one
/// pass over the Perez distribution.
pub fn cumulative_sky_visiting(
    input: &HourlyInput,
    opts: &SkyOptions,
    mut visit: impl FnMut(&SkyHour<'_>),
    monitor: &dyn Monitor,
) -> Result<CumulativeSky, SkyError> {
    let mut acc = Vec::new();
    let mut suns = Vec::new();
    let mut dropped = 0.0;
    let mut ghi_sum = 0.0;
    let patches = sky_hours(
        input,
        opts,
        |h| {
            visit(&h);
            if acc.is_empty() {
                acc = vec![0.0; h.patch_wh_m2.len()];
            }
            for (a, v) in acc.iter_mut().zip(h.patch_wh_m2) {
                *a += v;
            }
            suns.extend(h.sun);
            dropped += h.dropped_direct_wh_m2;
            ghi_sum += h.ghi_wh_m2;
        },
        monitor,
    )?;
    acc.resize(patches.len(), 0.0);
    if opts.sun_merge_deg > 0.0 {
        suns = merge_suns(&suns, opts.sun_merge_deg.to_radians());
    }
    Ok(CumulativeSky {
        patches,
        patch_wh_m2: acc,
        suns,
        direct: opts.direct,
        ground_reflectance: opts.ground_reflectance,
        ghi_sum_wh_m2: ghi_sum,
        dropped_direct_wh_m2: dropped,
    })
}

/// Visits the sky of each hour in order (Perez diffuse normalised to the hour's DHI, direct by
/// patch or by sun) and returns the patches. `sun_merge_deg` does not apply here. Stops with
/// [`SkyError::Cancelled`] when `monitor` asks.
pub fn sky_hours(
    input: &HourlyInput,
    opts: &SkyOptions,
    visit: impl FnMut(SkyHour<'_>),
    monitor: &dyn Monitor,
) -> Result<Vec<SkyPatch>, SkyError> {
    sky_hours_by(input, opts, visit, monitor, PerezIntegration::Rings)
}

/// How the hourly loop integrates the Perez radiance over the sub-cells of the patches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum PerezIntegration {
    /// The gradation term once per altitude ring and hour, `cos gamma` from the dot product.
    Rings,
    /// [`perez_relative`] per sub-cell and hour: the reference for [`PerezIntegration::Rings`].
    #[cfg(test)]
    Plain,
}

/// The Perez integration points of a subdivision: the sub-cells of every patch, grouped by
/// altitude ring (the sub-cells of a patch row share their zenith angle, so the gradation
/// `1 + a exp(b / cos zeta)` takes one value per ring and hour).
struct SkyPoints {
    /// Per sub-cell: unit direction, fraction of its patch's solid angle, ring index.
    dir: Vec<[f64; 3]>,
    weight: Vec<f64>,
    ring: Vec<usize>,
    /// Sub-cells of patch `i`: `start[i]..start[i + 1]`.
    start: Vec<usize>,
    /// Per ring: the clipped cosine of the zenith angle, `max(cos zeta, 1e-6)`.
    ring_cz: Vec<f64>,
}

impl SkyPoints {
    fn new(patches: &[SkyPatch], samples: usize) -> Self {
        let mut ring_of = std::collections::BTreeMap::new();
        let mut pts = SkyPoints {
            dir: Vec::new(),
            weight: Vec::new(),
            ring: Vec::new(),
            start: vec![0],
            ring_cz: Vec::new(),
        };
        for p in patches {
            for (d, o) in p.cells(samples) {
                let cz = d[2].clamp(-1.0, 1.0).acos().cos().max(1e-6);
                let next = ring_of.len();
                let r = *ring_of.entry(cz.to_bits()).or_insert(next);
                if r == pts.ring_cz.len() {
                    pts.ring_cz.push(cz);
                }
                pts.dir.push(d);
                pts.weight.push(o / p.solid_angle_sr);
                pts.ring.push(r);
            }
            pts.start.push(pts.dir.len());
        }
        pts
    }

    /// Per patch the mean relative Perez radiance over its sub-cells into `rel`, the model sun
    /// at `ms`; `gradation` is scratch, one entry per ring.
    fn relative_rings(&self, p: &[f64; 5], ms: [f64; 3], gradation: &mut [f64], rel: &mut [f64]) {
        for (g, cz) in gradation.iter_mut().zip(&self.ring_cz) {
            *g = 1.0 + p[0] * (p[1] / cz).exp();
        }
        for (i, r) in rel.iter_mut().enumerate() {
            let mut sum = 0.0;
            for c in self.start[i]..self.start[i + 1] {
                let d = self.dir[c];
                let cg = (d[0] * ms[0] + d[1] * ms[1] + d[2] * ms[2]).clamp(-1.0, 1.0);
                let v = gradation[self.ring[c]]
                    * (1.0 + p[2] * (p[3] * cg.acos()).exp() + p[4] * cg * cg);
                sum += self.weight[c] * radiance_or_zero(v);
            }
            *r = sum;
        }
    }

    /// [`SkyPoints::relative_rings`] by [`perez_relative`] at every sub-cell.
    #[cfg(test)]
    fn relative_plain(&self, p: &[f64; 5], ms: [f64; 3], rel: &mut [f64]) {
        for (i, r) in rel.iter_mut().enumerate() {
            let mut sum = 0.0;
            for c in self.start[i]..self.start[i + 1] {
                let d = self.dir[c];
                let cg = (d[0] * ms[0] + d[1] * ms[1] + d[2] * ms[2]).clamp(-1.0, 1.0);
                sum += self.weight[c] * perez_relative_cz(p, self.ring_cz[self.ring[c]], cg.acos());
            }
            *r = sum;
        }
    }
}

/// The Perez diffuse part of a year's hourly skies, per patch: each hour's relative radiance
/// normalised to the hour's diffuse horizontal value (Wh/m2 of radiance x solid angle). It
/// depends on the weather and the discretisation (`subdivision`, `perez_samples`) only, not on
/// the direct mode, the ground or any geometry, so one computation serves every analysis of
/// the same weather and sky ([`HourlyInput::diffuse`]).
#[derive(Clone, Debug, PartialEq)]
pub struct DiffuseSkies {
    pub subdivision: SkySubdivision,
    pub perez_samples: usize,
    /// Hours of the year it was computed for.
    pub hours: usize,
    /// Per hour, its row in `values`, or `u32::MAX` for an hour without diffuse (DHI 0).
    row: Vec<u32>,
    /// `patches` values per row.
    values: Vec<f64>,
    patches: usize,
}

impl DiffuseSkies {
    /// Whether these skies are the ones `opts` asks for over `hours` hours.
    pub fn matches(&self, opts: &SkyOptions, hours: usize) -> bool {
        self.subdivision == opts.subdivision
            && self.perez_samples == opts.perez_samples
            && self.hours == hours
    }

    /// Skies of no hours, for tests of what holds them.
    #[cfg(test)]
    pub(crate) fn empty_for_tests(subdivision: SkySubdivision, perez_samples: usize) -> Self {
        DiffuseSkies {
            subdivision,
            perez_samples,
            hours: 0,
            row: Vec::new(),
            values: Vec::new(),
            patches: 0,
        }
    }

    /// Hour `h`'s diffuse values per patch, `None` for an hour without diffuse.
    fn hour(&self, h: usize) -> Option<&[f64]> {
        let r = *self.row.get(h)?;
        (r != u32::MAX).then(|| {
            let r = r as usize;
            &self.values[r * self.patches..(r + 1) * self.patches]
        })
    }
}

/// Computes the [`DiffuseSkies`] of `input`'s hours for `opts`' subdivision and Perez samples
/// (the other options are not used but checked as by [`sky_hours`]).
pub fn diffuse_skies(
    input: &HourlyInput,
    opts: &SkyOptions,
    monitor: &dyn Monitor,
) -> Result<DiffuseSkies, SkyError> {
    check_hourly(input, opts)?;
    let patches = sky_patches(opts.subdivision)?;
    let mut perez = PerezDiffuse::new(&patches, opts.perez_samples);
    let n = input.sun_dirs.len();
    let lit = input.dhi_wh_m2.iter().filter(|v| **v > 0.0).count();
    let mut out = DiffuseSkies {
        subdivision: opts.subdivision,
        perez_samples: opts.perez_samples,
        hours: n,
        row: vec![u32::MAX; n],
        values: vec![0.0; lit * patches.len()],
        patches: patches.len(),
    };
    let mut next = 0usize;
    for h in 0..n {
        if h % 24 == 0 {
            monitor.checkpoint()?;
        }
        if input.dhi_wh_m2[h] > 0.0 {
            let row = &mut out.values[next * patches.len()..(next + 1) * patches.len()];
            perez.hour(input, h, PerezIntegration::Rings, row);
            out.row[h] = next as u32;
            next += 1;
        }
    }
    Ok(out)
}

/// The per-hour Perez evaluation over a subdivision's patches, with its scratch.
struct PerezDiffuse<'p> {
    patches: &'p [SkyPatch],
    points: SkyPoints,
    gradation: Vec<f64>,
    mean_cos: Vec<f64>,
    rel: Vec<f64>,
}

impl<'p> PerezDiffuse<'p> {
    fn new(patches: &'p [SkyPatch], samples: usize) -> Self {
        let points = SkyPoints::new(patches, samples);
        PerezDiffuse {
            gradation: vec![0.0; points.ring_cz.len()],
            points,
            mean_cos: patches.iter().map(|p| p.mean_cos_z()).collect(),
            rel: vec![0.0; patches.len()],
            patches,
        }
    }

    /// Hour `h`'s diffuse sky (its DHI > 0) into `out`, one value per patch.
    fn hour(
        &mut self,
        input: &HourlyInput,
        h: usize,
        integration: PerezIntegration,
        out: &mut [f64],
    ) {
        let dni = input.dni_wh_m2[h];
        let dhi = input.dhi_wh_m2[h];
        let s = input.sun_dirs[h];
        let z = input.zenith_deg[h]
            .to_radians()
            .clamp(3f64.to_radians(), PI / 2.0);
        let (eps, delta) = perez_clearness_brightness(dni, dhi, z, input.day_of_year[h]);
        let p = perez_parameters(z, eps, delta);
        // Model sun: the real azimuth at the clamped zenith.
        let hz = (s[0] * s[0] + s[1] * s[1]).sqrt();
        let (sx, sy) = if hz > 1e-12 {
            (s[0] / hz, s[1] / hz)
        } else {
            (0.0, 1.0)
        };
        let ms = [z.sin() * sx, z.sin() * sy, z.cos()];
        let rel = &mut self.rel;
        match integration {
            PerezIntegration::Rings => self.points.relative_rings(&p, ms, &mut self.gradation, rel),
            #[cfg(test)]
            PerezIntegration::Plain => self.points.relative_plain(&p, ms, rel),
        }
        let mut horiz = 0.0;
        for (i, r) in rel.iter_mut().enumerate() {
            *r *= self.patches[i].solid_angle_sr;
            horiz += *r * self.mean_cos[i];
        }
        if horiz <= 1e-300 {
            // Degenerate distribution: fall back to a uniform sky (as gendaymtx).
            for (i, pt) in self.patches.iter().enumerate() {
                rel[i] = pt.solid_angle_sr;
            }
            horiz = PI;
        }
        let k = dhi / horiz;
        for (o, r) in out.iter_mut().zip(rel.iter()) {
            *o = r * k;
        }
    }
}

fn sky_hours_by(
    input: &HourlyInput,
    opts: &SkyOptions,
    mut visit: impl FnMut(SkyHour<'_>),
    monitor: &dyn Monitor,
    integration: PerezIntegration,
) -> Result<Vec<SkyPatch>, SkyError> {
    check_hourly(input, opts)?;
    let n = input.sun_dirs.len();
    let patches = sky_patches(opts.subdivision)?;
    let diffuse = match input.diffuse {
        Some(d) if d.matches(opts, n) => Some(d),
        Some(d) => {
            return Err(SkyError::DiffuseMismatch {
                given: format!(
                    "{:?}, {} Perez samples, {} hours",
                    d.subdivision, d.perez_samples, d.hours
                ),
                wanted: format!(
                    "{:?}, {} Perez samples, {} hours",
                    opts.subdivision, opts.perez_samples, n
                ),
            })
        }
        None => None,
    };
    // Without precomputed skies, each hour's diffuse by the same evaluation here.
    let mut perez = diffuse
        .is_none()
        .then(|| PerezDiffuse::new(&patches, opts.perez_samples));
    let mut acc = vec![0.0; patches.len()];
    for h in 0..n {
        // A poll a day: a year of hours takes most of a second.
        if h % 24 == 0 {
            monitor.checkpoint()?;
        }
        acc.fill(0.0);
        let mut sun = None;
        let mut dropped = 0.0;
        let dni = input.dni_wh_m2[h];
        let dhi = input.dhi_wh_m2[h];
        let s = input.sun_dirs[h];
        if dhi > 0.0 {
            match (&mut perez, diffuse) {
                (Some(p), _) => p.hour(input, h, integration, &mut acc),
                (None, Some(d)) => {
                    if let Some(v) = d.hour(h) {
                        acc.copy_from_slice(v);
                    }
                }
                (None, None) => unreachable!("one of the two is set above"),
            }
        }
        if dni > 0.0 {
            if s[2] <= 0.0 {
                dropped = dni;
            } else {
                match opts.direct {
                    DirectMode::Sun => {
                        sun = Some(SunRay {
                            dir: s,
                            dni_wh_m2: dni,
                        })
                    }
                    DirectMode::Patches { nearest } => {
                        let mut best: [(f64, usize); 4] = [(-2.0, 0); 4];
                        for (i, pt) in patches.iter().enumerate() {
                            let c = pt.dir[0] * s[0] + pt.dir[1] * s[1] + pt.dir[2] * s[2];
                            // Strict '>' keeps the lowest index on ties: deterministic.
                            if let Some(pos) = best[..nearest].iter().position(|b| c > b.0) {
                                best.copy_within(pos..nearest - 1, pos + 1);
                                best[pos] = (c, i);
                            }
                        }
                        let w: Vec<f64> = best[..nearest]
                            .iter()
                            .map(|b| 1.0 / (1.002 - b.0))
                            .collect();
                        let wt: f64 = w.iter().sum();
                        for (b, wi) in best[..nearest].iter().zip(&w) {
                            acc[b.1] += dni * wi / wt;
                        }
                    }
                }
            }
        }
        visit(SkyHour {
            hour: h,
            patch_wh_m2: &acc,
            sun,
            ghi_wh_m2: input.ghi_wh_m2[h],
            dropped_direct_wh_m2: dropped,
        });
    }
    Ok(patches)
}

/// Merges suns per grid cell (see [`SkyOptions::sun_merge_deg`]); output ordered by cell key.
fn merge_suns(suns: &[SunRay], step: f64) -> Vec<SunRay> {
    use std::collections::BTreeMap;
    let mut cells: BTreeMap<(i64, i64), [f64; 3]> = BTreeMap::new();
    for s in suns {
        let alt = s.dir[2].clamp(-1.0, 1.0).asin();
        let ia = (alt / step).floor();
        let c = ((ia + 0.5) * step).cos().max(0.05);
        let az = s.dir[0].atan2(s.dir[1]).rem_euclid(2.0 * PI);
        let iz = (az * c / step).floor();
        let e = cells.entry((ia as i64, iz as i64)).or_insert([0.0; 3]);
        for (ek, dk) in e.iter_mut().zip(s.dir) {
            *ek += s.dni_wh_m2 * dk;
        }
    }
    cells
        .values()
        .filter_map(|v| {
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            (l > 0.0).then(|| SunRay {
                dir: [v[0] / l, v[1] / l, v[2] / l],
                dni_wh_m2: l,
            })
        })
        .collect()
}

/// A sky whose radiance follows `f(altitude_rad)` (integrated over each patch with
/// `samples^2` cells), scaled so the unobstructed horizontal irradiance is `horizontal_wh_m2`.
fn altitude_sky(
    sub: SkySubdivision,
    horizontal_wh_m2: f64,
    samples: usize,
    f: impl Fn(f64) -> f64,
) -> Result<CumulativeSky, SkyError> {
    if !(horizontal_wh_m2.is_finite() && horizontal_wh_m2 >= 0.0) {
        return Err(SkyError::BadOption {
            name: "horizontal_wh_m2",
            value: horizontal_wh_m2,
            hint: "finite, >= 0",
        });
    }
    let patches = sky_patches(sub)?;
    let mut v: Vec<f64> = patches
        .iter()
        .map(|p| {
            p.cells(samples.clamp(1, 16))
                .iter()
                .map(|(d, o)| o * f(d[2].clamp(-1.0, 1.0).asin()))
                .sum()
        })
        .collect();
    let h: f64 = v
        .iter()
        .zip(&patches)
        .map(|(x, p)| x * p.mean_cos_z())
        .sum();
    for x in &mut v {
        *x *= horizontal_wh_m2 / h;
    }
    Ok(CumulativeSky {
        patches,
        patch_wh_m2: v,
        suns: vec![],
        direct: DirectMode::Sun,
        ground_reflectance: 0.0,
        ghi_sum_wh_m2: 0.0,
        dropped_direct_wh_m2: 0.0,
    })
}

/// Uniform (isotropic) sky giving `horizontal_wh_m2` on an unobstructed horizontal plane.
pub fn uniform_sky(sub: SkySubdivision, horizontal_wh_m2: f64) -> Result<CumulativeSky, SkyError> {
    altitude_sky(sub, horizontal_wh_m2, 1, |_| 1.0)
}

/// CIE standard overcast sky `L = Lz (1 + 2 sin(alt)) / 3` (Moon & Spencer 1942; CIE S 011),
/// scaled to `horizontal` on the unobstructed horizontal plane.
pub fn cie_overcast_sky(sub: SkySubdivision, horizontal: f64) -> Result<CumulativeSky, SkyError> {
    altitude_sky(sub, horizontal, 4, |a| (1.0 + 2.0 * a.sin()) / 3.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sub_hourly_weather_is_refused_for_the_perez_sky() {
        // Perez's clearness and brightness take hourly means (W/m2); a half-hourly file's
        // Wh/m2 per record would halve the brightness.
        use crate::kernels::climate::epw::{parse_epw, Timestamps};
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../examples/weather/tmy_45.000_8.000_2005_2023.epw"
        );
        let mut w = parse_epw(&std::fs::read_to_string(path).unwrap()).unwrap();
        assert!(WeatherSky::from_weather(&w, Timestamps::Utc).is_ok());
        w.records_per_hour = 2;
        let e = WeatherSky::from_weather(&w, Timestamps::Utc).unwrap_err();
        assert!(e.to_string().contains("hourly weather file"), "{e}");
    }

    #[test]
    fn ring_integration_matches_the_plain_perez_sum_every_hour() {
        // The fast path against the per-sub-cell evaluation it replaces, on the shipped year:
        // they differ only by `cos gamma` taken from the dot product instead of cos(acos(..)),
        // a rounding difference, so 1e-12 relative per patch and hour (set before the run).
        use crate::kernels::climate::epw::{parse_epw, Timestamps};
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../examples/weather/tmy_45.000_8.000_2005_2023.epw"
        );
        let w = parse_epw(&std::fs::read_to_string(path).unwrap()).unwrap();
        let sky = WeatherSky::from_weather(&w, Timestamps::Utc).unwrap();
        let input = sky.input();
        for (subdivision, direct) in [
            (SkySubdivision::Tregenza, DirectMode::Patches { nearest: 4 }),
            (SkySubdivision::Reinhart { mf: 2 }, DirectMode::Sun),
        ] {
            let opts = SkyOptions {
                subdivision,
                direct,
                ..SkyOptions::default()
            };
            let run = |integration| {
                let mut hours: Vec<(Vec<f64>, Option<SunRay>)> = Vec::new();
                sky_hours_by(
                    &input,
                    &opts,
                    |h| hours.push((h.patch_wh_m2.to_vec(), h.sun)),
                    &Unmonitored,
                    integration,
                )
                .unwrap();
                hours
            };
            let (fast, plain) = (run(PerezIntegration::Rings), run(PerezIntegration::Plain));
            assert_eq!(fast.len(), 8760);
            assert_eq!(fast.len(), plain.len());
            let mut lit = 0;
            for (h, (f, p)) in fast.iter().zip(&plain).enumerate() {
                assert_eq!(f.1, p.1, "hour {h}");
                lit += p.0.iter().any(|&v| v > 0.0) as usize;
                for (i, (a, b)) in f.0.iter().zip(&p.0).enumerate() {
                    assert!(
                        (a - b).abs() <= 1e-12 * b.abs(),
                        "{subdivision:?} hour {h} patch {i}: {a} vs {b}"
                    );
                }
            }
            // about half the year has daylight: the comparison is not over empty hours
            assert!(lit > 4000, "{lit}");
        }
    }

    #[test]
    fn precomputed_diffuse_skies_give_the_same_hours_bit_for_bit() {
        // The hours from the skies computed before (what a Radiation reading a weather value
        // shares) against the hours evaluated in the loop, on the shipped year: the same numbers
        // to the last bit, the direct part added either way; skies of another discretisation
        // are refused.
        let w = crate::kernels::test_support::shipped_weather();
        let sky =
            WeatherSky::from_weather(&w, crate::kernels::climate::epw::Timestamps::Utc).unwrap();
        let plain = sky.input();
        for (subdivision, direct, samples) in [
            (
                SkySubdivision::Tregenza,
                DirectMode::Patches { nearest: 1 },
                3,
            ),
            (
                SkySubdivision::Tregenza,
                DirectMode::Patches { nearest: 4 },
                1,
            ),
            (SkySubdivision::Reinhart { mf: 2 }, DirectMode::Sun, 3),
        ] {
            let opts = SkyOptions {
                subdivision,
                direct,
                perez_samples: samples,
                ..SkyOptions::default()
            };
            let diffuse = diffuse_skies(&plain, &opts, &Unmonitored).unwrap();
            let shared = HourlyInput {
                diffuse: Some(&diffuse),
                ..plain
            };
            let run = |input: &HourlyInput| {
                let mut hours: Vec<(Vec<u64>, Option<SunRay>, u64)> = Vec::new();
                sky_hours(
                    input,
                    &opts,
                    |h| {
                        hours.push((
                            h.patch_wh_m2.iter().map(|v| v.to_bits()).collect(),
                            h.sun,
                            h.dropped_direct_wh_m2.to_bits(),
                        ))
                    },
                    &Unmonitored,
                )
                .unwrap();
                hours
            };
            let (a, b) = (run(&plain), run(&shared));
            assert_eq!(a.len(), 8760);
            let lit = a.iter().filter(|h| h.0.iter().any(|&v| v != 0)).count();
            assert!(lit > 4000, "{lit}");
            assert!(a == b, "{subdivision:?} {direct:?}: the hours differ");
            let other = SkyOptions {
                perez_samples: samples + 1,
                ..opts
            };
            let e = sky_hours(&shared, &other, |_| {}, &Unmonitored).unwrap_err();
            assert!(matches!(e, SkyError::DiffuseMismatch { .. }), "{e}");
        }
    }

    #[test]
    fn patch_counts_and_solid_angles() {
        // Counts: Tregenza 145, Reinhart MF:2 577 (Radiance reinhart.cal / gendaymtx rh_init).
        for (sub, n) in [
            (SkySubdivision::Tregenza, 145),
            (SkySubdivision::Reinhart { mf: 2 }, 577),
            (SkySubdivision::Reinhart { mf: 4 }, 2305),
        ] {
            let p = sky_patches(sub).unwrap();
            assert_eq!(p.len(), n);
            let s: f64 = p.iter().map(|x| x.solid_angle_sr).sum();
            assert!((s - 2.0 * PI).abs() < 1e-12, "{s}"); // hemisphere = 2 pi sr
            for x in &p {
                let l = x.dir.iter().map(|c| c * c).sum::<f64>();
                assert!((l - 1.0).abs() < 1e-12);
                let cs: f64 = x.cells(3).iter().map(|c| c.1).sum();
                assert!((cs - x.solid_angle_sr).abs() < 1e-12);
            }
        }
        // Tregenza: 12 deg bands, first band centre at 6 deg altitude, row 0 has 30 patches.
        let t = sky_patches(SkySubdivision::Tregenza).unwrap();
        assert!((t[0].dir[2] - 6f64.to_radians().sin()).abs() < 1e-12);
        assert_eq!(t.iter().filter(|p| p.row == 0).count(), 30);
        assert_eq!(t.iter().filter(|p| p.row == 6).count(), 6);
        assert!(matches!(
            sky_patches(SkySubdivision::Reinhart { mf: 0 }),
            Err(SkyError::BadSubdivision { .. })
        ));
    }

    #[test]
    fn perez_bin1_parameters_match_hand_evaluation() {
        // Hand evaluation of Perez 1993 eq. 6 with Table 1 bin 8 (eps > 6.2): a = a1 + a2 Z + D (a3 + a4 Z),
        // bin 8 row: a = (-1.05, 0.0289, 0.426, 0.359), e = (1.5, -0.6426, 1.8564, 0.5636).
        let z: f64 = 0.5;
        let d = 0.1;
        let p = perez_parameters(z, 8.0, d);
        assert!((p[0] - (-1.05 + 0.0289 * z + d * (0.426 + 0.359 * z))).abs() < 1e-12);
        assert!((p[4] - (1.5 - 0.6426 * z + d * (1.8564 + 0.5636 * z))).abs() < 1e-12);
        // Bin 1 (overcast) c from eq. 7: c = exp((D (c1 + c2 Z))^c3) - c4, row c = (2.8, 0.6004, 1.2375, 1.0).
        let q = perez_parameters(z, 1.0, d);
        assert!((q[2] - ((d * (2.8 + 0.6004 * z)).powf(1.2375).exp() - 1.0)).abs() < 1e-12);
    }
}
