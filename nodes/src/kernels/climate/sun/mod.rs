//! Solar position for daylighting / solar-load analysis of shells.
//!
//! # Methods
//!
//! * [`spa`] — the NREL Solar Position Algorithm (I. Reda, A. Andreas, *Solar Position
//!   Algorithm for Solar Radiation Applications*, NREL/TP-560-34302, 2003, rev. Jan 2008),
//!   complete: all Earth periodic terms (L0..L5, B0..B1, R0..R4), the 63-term nutation,
//!   aberration, apparent sidereal time, topocentric parallax (site elevation) and the
//!   SPA refraction correction (pressure and temperature dependent), applied only while
//!   the geometric sun is above `-(0.26667° + atmos_refraction_deg)` exactly as SPA does.
//!   Stated uncertainty of SPA: ±0.0003° for years -2000..6000.
//! * [`spa_batch`] — the same algorithm for many instants at one site, fast (see below);
//!   agrees with [`spa`] to < 5e-9° (bound derived below; measured 7e-10°, tested < 1e-8°).
//! * [`noaa`] — the NOAA solar-calculator algorithm (low-precision Meeus), cheaper and
//!   accurate to ~0.01°; see its module doc for the error table against SPA.
//!
//! # Conventions and defaults
//!
//! Instants are Unix seconds (UTC, see [`crate::kernels::climate::time`]); the solar geometry treats
//! them as UT1 (|UT1-UTC| < 0.9 s, i.e. < 0.004° of hour angle). ΔT = TT - UT is an explicit
//! input in seconds; [`DEFAULT_DELTA_T_S`] = 67 s is the SPA paper's value for 2003 (about
//! 69 s in 2024; 2 s of ΔT moves the sun by ~2e-5°). Defaults of [`Atmosphere`]: 1013.25 hPa,
//! 12 °C (the SPA/pvlib annual-mean convention) and the SPA apparent sunrise refraction 0.5667°.
//! Azimuth is measured clockwise from north in [0, 360); zenith and altitude are topocentric,
//! apparent (refraction corrected). Longitude is east-positive.
//!
//! # Batch evaluation
//!
//! Only the location-independent geocentric quantities are expensive (≈ 260 trigonometric
//! terms). They are smooth in time, so [`spa_batch`] evaluates them at knots on a fixed
//! absolute grid (every [`KNOT_STEP_DAYS`] = 24 h of UT, anchored at J2000.0, so results for
//! an instant do not depend on the other instants of the batch) and interpolates them with
//! an 8-point (degree 7) Lagrange stencil centred on the instant's interval. (12 h with 6
//! points was 2.5x more accurate, 1e-10°, but needs twice the knots; 24 h/8 points keeps
//! the knot cost, ~15% of a one-year batch in a perf profile, at ~370 knots a year.) Interpolated are:
//! geocentric right ascension α (unwrapped), declination δ, Earth-Sun distance R, the
//! apparent sidereal time minus its linear part `360.98564736629° · (JD - 2451545)`
//! (i.e. `280.46061837 + 0.000387933 T² - T³/38710000 + Δψ cos ε`) and the equation of
//! time. The linear part and the whole topocentric part (parallax, refraction, azimuth) are
//! evaluated exactly per instant with the very same code as [`spa`].
//!
//! Knots are computed in blocks of [`KNOTS_PER_BLOCK`] intervals: the series phases
//! `B + C·JME` are linear in the knot index, so each block seeds `exp(i·phase)` exactly
//! and advances it by complex rotation (one complex multiply per term per knot instead of
//! a cosine); the nutation arguments are cubic in time and are advanced by a three-level
//! rotation (phase, first, second difference), which is exact for cubics. Rotation
//! round-off after ≤ 70 steps is ~1e-14 relative, negligible.
//!
//! **Interpolation bound.** For a term `A sin(ωt)` the 8-point Lagrange error is at most
//! `A (ωh)^8 · max|Π(u - x_m)|/8! ≈ 1.07e-3 A (ωh)^8` with h = 1 d. The annual terms give
//! < 1e-15°. The shortest periods with non-negligible amplitude are the lunar ones: L0
//! 161000.69 rad/millennium (14.25 d, 4.9e-5°) → 7e-11°; 77713.77 (29.5 d, 1.8e-3°) →
//! 8e-12°; nutation 2F+2Ω (13.66 d, 6.3e-5°) → 1.3e-10°, M'+2F+2Ω (9.13 d, 8.4e-6°) →
//! 4.5e-10°, 2D+2F+2Ω (7.1 d, 1.1e-6°) → 4e-10°, 2M'+2F+2Ω (6.86 d, 8.6e-7°) → 4.6e-10°,
//! and the ~5.5 d terms (≤ 2e-7°) → ≤ 5e-10° each. Summed the bound is < 5e-9° on α, δ and
//! sidereal time, hence on zenith; azimuth error is that divided by sin(zenith). The test
//! `batch_matches_direct_spa` checks |Δzenith| < 1e-8° and |Δazimuth|·sin(zenith) < 1e-8°
//! (and |Δazimuth| < 1e-6° wherever zenith > 0.05°) over a year at six latitudes with
//! off-grid, unsorted instants.
//!
//! Blocks holding fewer than [`MIN_INSTANTS_PER_BLOCK`] instants are evaluated directly, so
//! sparse instants (centuries apart) cost no more than direct evaluation and never allocate
//! more than a few blocks per instant. Blocks and instants are processed with rayon; each
//! value is computed independently of the thread split, so results are bit-identical for
//! any thread count.

pub mod noaa;
pub mod selection;
mod tables;
#[cfg(test)]
mod tests;

use rayon::prelude::*;
use tables::*;
use thiserror::Error;

/// Default ΔT = TT - UT in seconds (SPA paper value, 2003).
pub const DEFAULT_DELTA_T_S: f64 = 67.0;
/// Apparent sun radius used by SPA for the refraction switch, degrees.
pub const SUN_RADIUS_DEG: f64 = 0.26667;
/// Knot spacing of [`spa_batch`], days of UT.
pub const KNOT_STEP_DAYS: f64 = 1.0;
/// Number of knot intervals per block of [`spa_batch`].
pub const KNOTS_PER_BLOCK: usize = 64;
/// Blocks with fewer instants than this are evaluated directly by [`spa_batch`].
pub const MIN_INSTANTS_PER_BLOCK: usize = 8;
/// Earliest supported instant: proleptic Gregorian -2000-01-01T00:00Z (SPA validity).
pub const T_MIN_UNIX: f64 = -125_281_123_200.0;
/// Latest supported instant: 6001-01-01T00:00Z (exclusive, SPA validity up to year 6000).
pub const T_MAX_UNIX: f64 = 127_206_115_200.0;
/// Largest accepted |ΔT| in seconds.
pub const DELTA_T_LIMIT_S: f64 = 10_000.0;

/// Unix time of J2000.0 in UT (2000-01-01T12:00:00Z, JD 2451545.0).
const T_J2000_UNIX: f64 = 946_728_000.0;
/// Interpolation stencil: 8 nodes at k-3..=k+4 around the interval [k, k+1).
const STENCIL: usize = 8;
const STENCIL_LEFT: i64 = 3;

/// Observer location.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Site {
    /// Geodetic latitude, degrees north, in [-90, 90].
    pub latitude_deg: f64,
    /// Longitude, degrees east-positive, in [-180, 180].
    pub longitude_deg: f64,
    /// Elevation above the ellipsoid/sea level, metres (only used for parallax).
    pub elevation_m: f64,
}

/// Local atmosphere for the refraction correction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Atmosphere {
    /// Annual mean local pressure, hPa (= mbar), in (0, 5000].
    pub pressure_hpa: f64,
    /// Annual mean local temperature, °C, in (-273, 6000].
    pub temperature_c: f64,
    /// Atmospheric refraction at sunrise/sunset, degrees, in [0, 2] (SPA default 0.5667).
    pub atmos_refraction_deg: f64,
}

impl Default for Atmosphere {
    fn default() -> Self {
        Atmosphere {
            pressure_hpa: 1013.25,
            temperature_c: 12.0,
            atmos_refraction_deg: 0.5667,
        }
    }
}

/// Sun position seen from a site at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolarPosition {
    /// Topocentric apparent zenith angle (refraction corrected), degrees in [0, 180].
    pub zenith_deg: f64,
    /// `90 - zenith_deg`, degrees.
    pub altitude_deg: f64,
    /// Topocentric altitude without refraction, degrees.
    pub altitude_geometric_deg: f64,
    /// Azimuth clockwise from north, degrees in [0, 360).
    pub azimuth_deg: f64,
    /// Geocentric declination of the sun, degrees.
    pub declination_deg: f64,
    /// Geocentric apparent right ascension, degrees in [0, 360).
    pub right_ascension_deg: f64,
    /// Local (geocentric) hour angle, degrees in [-180, 180), positive west (afternoon).
    pub hour_angle_deg: f64,
    /// Earth-Sun distance, AU.
    pub earth_sun_distance_au: f64,
    /// Equation of time (apparent minus mean solar time), minutes.
    pub equation_of_time_min: f64,
}

impl SolarPosition {
    /// Unit vector toward the (apparent) sun in a local frame x = east, y = north, z = up.
    pub fn direction_enu(&self) -> [f64; 3] {
        let (sa, ca) = self.azimuth_deg.to_radians().sin_cos();
        let (se, ce) = self.altitude_deg.to_radians().sin_cos();
        [sa * ce, ca * ce, se]
    }
}

/// Invalid input to the solar kernels.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SunError {
    #[error("latitude_deg = {0} must be a finite value in [-90, 90]")]
    Latitude(f64),
    #[error("longitude_deg = {0} must be a finite value in [-180, 180] (east positive)")]
    Longitude(f64),
    #[error("elevation_m = {0} must be finite and >= -6500000 m")]
    Elevation(f64),
    #[error("pressure_hpa = {0} must be finite, > 0 and <= 5000 hPa (typical 1013.25)")]
    Pressure(f64),
    #[error("temperature_c = {0} must be finite, > -273 and <= 6000 °C (typical 12)")]
    Temperature(f64),
    #[error(
        "atmos_refraction_deg = {0} must be finite and in [0, 2] degrees (SPA default 0.5667)"
    )]
    Refraction(f64),
    #[error("delta_t_s = {0} must be finite with |ΔT| <= 10000 s (about 69 s today)")]
    DeltaT(f64),
    #[error(
        "instant #{index} = {value} s is not finite or outside the SPA range years -2000..=6000"
    )]
    Time { index: usize, value: f64 },
}

/// Checks site, atmosphere and ΔT (instants are checked separately).
pub fn validate(site: &Site, atm: &Atmosphere, delta_t_s: f64) -> Result<(), SunError> {
    let ok = |v: f64, lo: f64, hi: f64| v.is_finite() && v >= lo && v <= hi;
    if !ok(site.latitude_deg, -90.0, 90.0) {
        return Err(SunError::Latitude(site.latitude_deg));
    }
    if !ok(site.longitude_deg, -180.0, 180.0) {
        return Err(SunError::Longitude(site.longitude_deg));
    }
    if !ok(site.elevation_m, -6_500_000.0, f64::MAX) {
        return Err(SunError::Elevation(site.elevation_m));
    }
    if !(ok(atm.pressure_hpa, 0.0, 5000.0) && atm.pressure_hpa > 0.0) {
        return Err(SunError::Pressure(atm.pressure_hpa));
    }
    if !(ok(atm.temperature_c, -273.0, 6000.0) && atm.temperature_c > -273.0) {
        return Err(SunError::Temperature(atm.temperature_c));
    }
    if !ok(atm.atmos_refraction_deg, 0.0, 2.0) {
        return Err(SunError::Refraction(atm.atmos_refraction_deg));
    }
    if !ok(delta_t_s, -DELTA_T_LIMIT_S, DELTA_T_LIMIT_S) {
        return Err(SunError::DeltaT(delta_t_s));
    }
    Ok(())
}

pub(crate) fn check_time(index: usize, t: f64) -> Result<(), SunError> {
    if t.is_finite() && (T_MIN_UNIX..T_MAX_UNIX).contains(&t) {
        Ok(())
    } else {
        Err(SunError::Time { index, value: t })
    }
}

/// Geocentric (location independent) SPA quantities at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geocentric {
    /// Julian Day (UT).
    pub jd: f64,
    /// Julian Ephemeris Millennium from J2000 (TT).
    pub jme: f64,
    /// Heliocentric longitude L, degrees in [0, 360).
    pub helio_longitude_deg: f64,
    /// Heliocentric latitude B, degrees.
    pub helio_latitude_deg: f64,
    /// Earth radius vector R, AU.
    pub r_au: f64,
    /// Nutation in longitude Δψ, degrees.
    pub delta_psi_deg: f64,
    /// Nutation in obliquity Δε, degrees.
    pub delta_epsilon_deg: f64,
    /// True obliquity of the ecliptic ε, degrees.
    pub epsilon_deg: f64,
    /// Apparent sun longitude λ, degrees in [0, 360).
    pub lambda_deg: f64,
    /// Apparent sidereal time at Greenwich ν, degrees in [0, 360).
    pub nu_deg: f64,
    /// Geocentric right ascension α, degrees in [0, 360).
    pub alpha_deg: f64,
    /// Geocentric declination δ, degrees.
    pub delta_deg: f64,
    /// Equation of time, minutes.
    pub eot_min: f64,
}

/// What the per-instant topocentric step needs (and what [`spa_batch`] interpolates).
#[derive(Debug, Clone, Copy)]
struct GeoCore {
    alpha_deg: f64,
    delta_deg: f64,
    r_au: f64,
    /// Apparent sidereal time minus `360.98564736629 · (JD - 2451545)`, degrees.
    nu_resid_deg: f64,
    eot_min: f64,
}

/// Days of UT since J2000.0 (JD - 2451545), computed from Unix seconds without forming
/// the large JD first (keeps ~1e-12 d resolution).
#[inline]
fn days_j2000(t: f64) -> f64 {
    (t - T_J2000_UNIX) / 86_400.0
}

/// `360.98564736629 · d` reduced to [0, 360), split as 360·frac(d) + 0.98564736629·d so the
/// large integer turns cancel exactly.
#[inline]
fn sidereal_linear_deg(d: f64) -> f64 {
    let fr = d - floor(d);
    wrap(360.0 * fr + 0.985_647_366_29 * d, 360.0)
}

/// floor(x) for |x| < 2^62 without a libm call (baseline x86-64 has no SSE4.1 `roundsd`,
/// so `f64::floor` is a function call); exact, since truncation to i64 is exact.
#[inline]
pub(crate) fn floor(x: f64) -> f64 {
    let i = x as i64 as f64;
    if i > x {
        i - 1.0
    } else {
        i
    }
}

/// `x` reduced to [0, p) (floor based; much cheaper than `rem_euclid`'s fmod).
#[inline]
pub(crate) fn wrap(x: f64, p: f64) -> f64 {
    let r = x - p * floor(x / p);
    if r >= p {
        r - p
    } else if r < 0.0 {
        r + p
    } else {
        r
    }
}

#[inline]
fn poly(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ci| acc * x + ci)
}

fn series_sum(table: &[[f64; 3]], jme: f64) -> f64 {
    table.iter().map(|t| t[0] * (t[1] + t[2] * jme).cos()).sum()
}

/// Sums of the Earth series at one JME: `[L0..L5, B0, B1, R0..R4]` (units 1e-8).
type SeriesSums = [f64; 13];

/// SPA steps after the periodic sums: geocentric longitude, aberration, obliquity,
/// α, δ, sidereal time, equation of time (eqs. 9-14, 20-34 of the paper).
fn finish_geocentric(s: &SeriesSums, dpsi_deg: f64, deps_deg: f64, d: f64, jme: f64) -> Geocentric {
    let l_rad = poly(&s[0..6], jme) / 1e8;
    let b_rad = poly(&s[6..8], jme) / 1e8;
    let r_au = poly(&s[8..13], jme) / 1e8;
    let l_deg = wrap(l_rad.to_degrees(), 360.0);
    let b_deg = b_rad.to_degrees();
    let theta = wrap(l_deg + 180.0, 360.0);
    let beta = -b_deg;
    let u = jme / 10.0;
    let eps0_arcsec = poly(
        &[
            84381.448, -4680.93, -1.55, 1999.25, -51.38, -249.67, -39.05, 7.12, 27.87, 5.79, 2.45,
        ],
        u,
    );
    let eps = eps0_arcsec / 3600.0 + deps_deg;
    let dtau = -20.4898 / (3600.0 * r_au);
    let lambda = theta + dpsi_deg + dtau;
    let (sl, cl) = lambda.to_radians().sin_cos();
    let (se, ce) = eps.to_radians().sin_cos();
    let beta_r = beta.to_radians();
    let alpha = wrap((sl * ce - beta_r.tan() * se).atan2(cl).to_degrees(), 360.0);
    let delta = (beta_r.sin() * ce + beta_r.cos() * se * sl)
        .asin()
        .to_degrees();
    let jc = d / 36_525.0;
    let nu_resid =
        280.46061837 + 0.000387933 * jc * jc - jc * jc * jc / 38_710_000.0 + dpsi_deg * ce;
    let nu = wrap(sidereal_linear_deg(d) + nu_resid, 360.0);
    let m = wrap(
        poly(
            &[
                280.4664567,
                360007.6982779,
                0.03032028,
                1.0 / 49931.0,
                -1.0 / 15300.0,
                -1.0 / 2_000_000.0,
            ],
            jme,
        ),
        360.0,
    );
    let mut eot = 4.0 * wrap(m - 0.0057183 - alpha + dpsi_deg * ce, 360.0);
    // SPA limit_minutes: bring into (-20, 20] min.
    if eot > 20.0 {
        eot -= 1440.0;
    }
    if eot < -20.0 {
        eot += 1440.0;
    }
    Geocentric {
        jd: d + 2_451_545.0,
        jme,
        helio_longitude_deg: l_deg,
        helio_latitude_deg: b_deg,
        r_au,
        delta_psi_deg: dpsi_deg,
        delta_epsilon_deg: deps_deg,
        epsilon_deg: eps,
        lambda_deg: wrap(lambda, 360.0),
        nu_deg: nu,
        alpha_deg: alpha,
        delta_deg: delta,
        eot_min: eot,
    }
}

fn core_of(g: &Geocentric) -> GeoCore {
    let d = g.jd - 2_451_545.0;
    let jc = d / 36_525.0;
    let ce = g.epsilon_deg.to_radians().cos();
    GeoCore {
        alpha_deg: g.alpha_deg,
        delta_deg: g.delta_deg,
        r_au: g.r_au,
        nu_resid_deg: 280.46061837 + 0.000387933 * jc * jc - jc * jc * jc / 38_710_000.0
            + g.delta_psi_deg * ce,
        eot_min: g.eot_min,
    }
}

#[inline]
fn time_args(d: f64, delta_t_s: f64) -> (f64, f64) {
    let jce = (d + delta_t_s / 86_400.0) / 36_525.0;
    (jce, jce / 10.0)
}

fn geocentric_at_days(d: f64, delta_t_s: f64) -> Geocentric {
    let (jce, jme) = time_args(d, delta_t_s);
    let s: SeriesSums = [
        series_sum(&L0, jme),
        series_sum(&L1, jme),
        series_sum(&L2, jme),
        series_sum(&L3, jme),
        series_sum(&L4, jme),
        series_sum(&L5, jme),
        series_sum(&B0, jme),
        series_sum(&B1, jme),
        series_sum(&R0, jme),
        series_sum(&R1, jme),
        series_sum(&R2, jme),
        series_sum(&R3, jme),
        series_sum(&R4, jme),
    ];
    let x: [f64; 5] = std::array::from_fn(|i| poly(&NUT_X_POLY[i], jce));
    let (mut dpsi, mut deps) = (0.0, 0.0);
    for (abcd, y) in NUT_ABCD.iter().zip(NUT_Y.iter()) {
        let arg: f64 = (0..5).map(|i| x[i] * y[i] as f64).sum();
        let (sa, ca) = arg.to_radians().sin_cos();
        dpsi += (abcd[0] + abcd[1] * jce) * sa;
        deps += (abcd[2] + abcd[3] * jce) * ca;
    }
    finish_geocentric(&s, dpsi / 36_000_000.0, deps / 36_000_000.0, d, jme)
}

/// Exact SPA geocentric quantities at instant `t` (Unix s) with ΔT in seconds.
pub fn geocentric(t: f64, delta_t_s: f64) -> Result<Geocentric, SunError> {
    check_time(0, t)?;
    if !(delta_t_s.is_finite() && delta_t_s.abs() <= DELTA_T_LIMIT_S) {
        return Err(SunError::DeltaT(delta_t_s));
    }
    Ok(geocentric_at_days(days_j2000(t), delta_t_s))
}

/// Site constants of the topocentric step.
#[derive(Debug, Clone, Copy)]
struct SitePre {
    lon_deg: f64,
    sin_lat: f64,
    cos_lat: f64,
    /// SPA eq. 38-39 terms x = ρ cos φ', y = ρ sin φ'.
    x: f64,
    y: f64,
    /// (P/1010)·(283/(273+T)).
    refr_factor: f64,
    /// Refraction applies while e0 >= this (degrees).
    refr_limit_deg: f64,
}

impl SitePre {
    fn new(site: &Site, atm: &Atmosphere) -> SitePre {
        let lat = site.latitude_deg.to_radians();
        let u = (0.99664719 * lat.tan()).atan();
        let (sl, cl) = lat.sin_cos();
        let h = site.elevation_m / 6_378_140.0;
        SitePre {
            lon_deg: site.longitude_deg,
            sin_lat: sl,
            cos_lat: cl,
            x: u.cos() + h * cl,
            y: 0.99664719 * u.sin() + h * sl,
            refr_factor: (atm.pressure_hpa / 1010.0) * (283.0 / (273.0 + atm.temperature_c)),
            refr_limit_deg: -(SUN_RADIUS_DEG + atm.atmos_refraction_deg),
        }
    }
}

/// Topocentric intermediate values of one evaluation (sines/cosines kept to avoid trig).
#[derive(Debug, Clone, Copy)]
struct Topo {
    pos: SolarPosition,
    /// Geocentric hour angle H in [0, 360), degrees.
    h_deg: f64,
    sin_dalpha: f64,
    cos_dalpha: f64,
    sin_dec_t: f64,
    cos_dec_t: f64,
}

/// SPA steps 3.9-3.15 (parallax, topocentric angles, refraction, azimuth) for one instant.
/// Shared verbatim by [`spa`] and [`spa_batch`], so they differ only by interpolation.
#[inline]
fn topocentric(g: &GeoCore, d: f64, sp: &SitePre) -> Topo {
    let h_deg = wrap(
        sidereal_linear_deg(d) + g.nu_resid_deg + sp.lon_deg - g.alpha_deg,
        360.0,
    );
    let (sh, ch) = h_deg.to_radians().sin_cos();
    let (sd, cd) = g.delta_deg.to_radians().sin_cos();
    // ξ ≈ 4.3e-5 rad: sin ξ by Taylor to ξ^5 is exact to double precision.
    let xi = (8.794 / (3600.0 * g.r_au)).to_radians();
    let sxi = xi * (1.0 - xi * xi / 6.0 * (1.0 - xi * xi / 20.0));
    // Δα = atan2(-x sinξ sinH, cosδ - x sinξ cosH): keep it as a (sin, cos) pair.
    let num = -sp.x * sxi * sh;
    let den = cd - sp.x * sxi * ch;
    let hyp = (num * num + den * den).sqrt();
    let (sda, cda) = (num / hyp, den / hyp);
    // δ' = atan2((sinδ - y sinξ) cosΔα, den) as a normalised pair.
    let n2 = (sd - sp.y * sxi) * cda;
    let r2 = (n2 * n2 + den * den).sqrt();
    let (sdt, cdt) = (n2 / r2, den / r2);
    // H' = H - Δα.
    let sht = sh * cda - ch * sda;
    let cht = ch * cda + sh * sda;
    let e0 = (sp.sin_lat * sdt + sp.cos_lat * cdt * cht)
        .clamp(-1.0, 1.0)
        .asin()
        .to_degrees();
    let de = if e0 >= sp.refr_limit_deg {
        sp.refr_factor * 1.02 / (60.0 * (e0 + 10.3 / (e0 + 5.11)).to_radians().tan())
    } else {
        0.0
    };
    let e = e0 + de;
    // Γ = atan2(sinH', cosH' sinφ - tanδ' cosφ), multiplied through by cosδ' > 0.
    let gamma = (sht * cdt)
        .atan2(cht * cdt * sp.sin_lat - sdt * sp.cos_lat)
        .to_degrees();
    let az = wrap(gamma + 180.0, 360.0);
    let ha = if h_deg >= 180.0 { h_deg - 360.0 } else { h_deg };
    Topo {
        pos: SolarPosition {
            zenith_deg: 90.0 - e,
            altitude_deg: e,
            altitude_geometric_deg: e0,
            azimuth_deg: if az >= 360.0 { 0.0 } else { az },
            declination_deg: g.delta_deg,
            right_ascension_deg: wrap(g.alpha_deg, 360.0),
            hour_angle_deg: ha,
            earth_sun_distance_au: g.r_au,
            equation_of_time_min: g.eot_min,
        },
        h_deg,
        sin_dalpha: sda,
        cos_dalpha: cda,
        sin_dec_t: sdt,
        cos_dec_t: cdt,
    }
}

/// Solar position by the full NREL SPA at instant `t` (Unix seconds, UTC).
///
/// `delta_t_s` is ΔT = TT - UT in seconds (use [`DEFAULT_DELTA_T_S`] if unknown).
pub fn spa(
    t: f64,
    site: &Site,
    atm: &Atmosphere,
    delta_t_s: f64,
) -> Result<SolarPosition, SunError> {
    validate(site, atm, delta_t_s)?;
    check_time(0, t)?;
    let d = days_j2000(t);
    let g = geocentric_at_days(d, delta_t_s);
    Ok(topocentric(&core_of(&g), d, &SitePre::new(site, atm)).pos)
}

/// Topocentric SPA intermediates (paper Table A5.1), degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TopocentricDetail {
    /// Observer local hour angle H (geocentric), [0, 360).
    pub hour_angle_deg: f64,
    /// Equatorial horizontal parallax ξ.
    pub parallax_deg: f64,
    /// Parallax in right ascension Δα.
    pub delta_alpha_deg: f64,
    /// Topocentric right ascension α'.
    pub alpha_prime_deg: f64,
    /// Topocentric declination δ'.
    pub delta_prime_deg: f64,
    /// Topocentric local hour angle H'.
    pub hour_angle_prime_deg: f64,
}

/// [`spa`] together with all intermediate values (for inspection and testing).
pub fn spa_detailed(
    t: f64,
    site: &Site,
    atm: &Atmosphere,
    delta_t_s: f64,
) -> Result<(Geocentric, TopocentricDetail, SolarPosition), SunError> {
    validate(site, atm, delta_t_s)?;
    check_time(0, t)?;
    let d = days_j2000(t);
    let g = geocentric_at_days(d, delta_t_s);
    let tp = topocentric(&core_of(&g), d, &SitePre::new(site, atm));
    let dalpha = tp.sin_dalpha.atan2(tp.cos_dalpha).to_degrees();
    let detail = TopocentricDetail {
        hour_angle_deg: tp.h_deg,
        parallax_deg: 8.794 / (3600.0 * g.r_au),
        delta_alpha_deg: dalpha,
        alpha_prime_deg: g.alpha_deg + dalpha,
        delta_prime_deg: tp.sin_dec_t.atan2(tp.cos_dec_t).to_degrees(),
        hour_angle_prime_deg: tp.h_deg - dalpha,
    };
    Ok((g, detail, tp.pos))
}

// ---------------------------------------------------------------------------------------
// Batch evaluation
// ---------------------------------------------------------------------------------------

/// All Earth-series terms flattened, with group boundaries, for rotation stepping.
struct FlatSeries {
    amp: Vec<f64>,
    phase0: Vec<f64>,
    rate: Vec<f64>,
    /// End index (exclusive) of each of the 13 groups L0..L5, B0, B1, R0..R4.
    ends: [usize; 13],
}

fn flat_series() -> &'static FlatSeries {
    static CELL: std::sync::OnceLock<FlatSeries> = std::sync::OnceLock::new();
    CELL.get_or_init(|| {
        let groups: [&[[f64; 3]]; 13] = [
            &L0, &L1, &L2, &L3, &L4, &L5, &B0, &B1, &R0, &R1, &R2, &R3, &R4,
        ];
        let mut fs = FlatSeries {
            amp: vec![],
            phase0: vec![],
            rate: vec![],
            ends: [0; 13],
        };
        for (gi, g) in groups.iter().enumerate() {
            for t in g.iter() {
                fs.amp.push(t[0]);
                fs.phase0.push(t[1]);
                fs.rate.push(t[2]);
            }
            fs.ends[gi] = fs.amp.len();
        }
        fs
    })
}

/// Interpolation values stored per knot: α (unwrapped), δ, R, ν residual, EoT.
type KnotVals = [f64; 5];

/// Computes knots `k0 .. k0 + n` (knot k at d = k · KNOT_STEP_DAYS) by rotation stepping.
fn knot_block(k0: i64, n: usize, delta_t_s: f64) -> Vec<KnotVals> {
    let fs = flat_series();
    let nt = fs.amp.len();
    let d0 = k0 as f64 * KNOT_STEP_DAYS;
    let (jce0, jme0) = time_args(d0, delta_t_s);
    let djme = KNOT_STEP_DAYS / 365_250.0;
    let djce = KNOT_STEP_DAYS / 36_525.0;
    // Earth series: z = exp(i(B + C·JME)), advanced by w = exp(i·C·ΔJME).
    let mut zr = vec![0.0; nt];
    let mut zi = vec![0.0; nt];
    let mut wr = vec![0.0; nt];
    let mut wi = vec![0.0; nt];
    for j in 0..nt {
        let (s, c) = (fs.phase0[j] + fs.rate[j] * jme0).sin_cos();
        zr[j] = c;
        zi[j] = s;
        let (s, c) = (fs.rate[j] * djme).sin_cos();
        wr[j] = c;
        wi[j] = s;
    }
    // Nutation: phase φ(δ) cubic in the step index δ; Taylor coefficients (degrees).
    let mut xc = [[0.0f64; 4]; 5]; // X_i(jce0 + s δ) = Σ_n xc[i][n] δ^n
    for i in 0..5 {
        let p = &NUT_X_POLY[i];
        let x = jce0;
        xc[i][0] = poly(p, x);
        xc[i][1] = (p[1] + 2.0 * p[2] * x + 3.0 * p[3] * x * x) * djce;
        xc[i][2] = (p[2] + 3.0 * p[3] * x) * djce * djce;
        xc[i][3] = p[3] * djce * djce * djce;
    }
    let nn = NUT_Y.len();
    let mut nz = vec![(0.0, 0.0); nn];
    let mut nw = vec![(0.0, 0.0); nn];
    let mut nv = vec![(0.0, 0.0); nn];
    let mut nu = vec![(0.0, 0.0); nn];
    let cis = |deg: f64| {
        let (s, c) = deg.to_radians().sin_cos();
        (c, s)
    };
    for j in 0..nn {
        let mut c = [0.0f64; 4];
        for (i, &yi) in NUT_Y[j].iter().enumerate() {
            for n in 0..4 {
                c[n] += yi as f64 * xc[i][n];
            }
        }
        nz[j] = cis(c[0]);
        nw[j] = cis(c[1] + c[2] + c[3]);
        nv[j] = cis(2.0 * c[2] + 6.0 * c[3]);
        nu[j] = cis(6.0 * c[3]);
    }
    let mul = |a: (f64, f64), b: (f64, f64)| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);

    let mut out: Vec<KnotVals> = Vec::with_capacity(n);
    let mut prev_alpha: Option<f64> = None;
    for step in 0..n {
        let k = k0 + step as i64;
        let d = k as f64 * KNOT_STEP_DAYS;
        let (jce, jme) = time_args(d, delta_t_s);
        let mut s: SeriesSums = [0.0; 13];
        let mut start = 0;
        for (gi, &end) in fs.ends.iter().enumerate() {
            let mut acc = 0.0;
            for j in start..end {
                acc += fs.amp[j] * zr[j];
                let r = zr[j] * wr[j] - zi[j] * wi[j];
                let im = zr[j] * wi[j] + zi[j] * wr[j];
                zr[j] = r;
                zi[j] = im;
            }
            s[gi] = acc;
            start = end;
        }
        let (mut dpsi, mut deps) = (0.0, 0.0);
        for j in 0..nn {
            let a = &NUT_ABCD[j];
            dpsi += (a[0] + a[1] * jce) * nz[j].1;
            deps += (a[2] + a[3] * jce) * nz[j].0;
            nz[j] = mul(nz[j], nw[j]);
            nw[j] = mul(nw[j], nv[j]);
            nv[j] = mul(nv[j], nu[j]);
        }
        let g = finish_geocentric(&s, dpsi / 36_000_000.0, deps / 36_000_000.0, d, jme);
        let c = core_of(&g);
        let mut alpha = c.alpha_deg;
        if let Some(p) = prev_alpha {
            alpha += 360.0 * ((p - alpha) / 360.0).round();
        }
        prev_alpha = Some(alpha);
        out.push([alpha, c.delta_deg, c.r_au, c.nu_resid_deg, c.eot_min]);
    }
    out
}

/// Lagrange weights for nodes x_m = m - STENCIL_LEFT (m = 0..STENCIL) at u in [0, 1).
#[inline]
fn lagrange_weights(u: f64) -> [f64; STENCIL] {
    // Denominators Π_{n≠m} (x_m - x_n) for nodes -3..=4: (-1)^(7-m) m! (7-m)!.
    const DEN: [f64; STENCIL] = [-5040.0, 720.0, -240.0, 144.0, -144.0, 240.0, -720.0, 5040.0];
    let x: [f64; STENCIL] = std::array::from_fn(|m| u - (m as f64 - STENCIL_LEFT as f64));
    let mut w = [0.0; STENCIL];
    for m in 0..STENCIL {
        let mut p = 1.0;
        for (n, xn) in x.iter().enumerate() {
            if n != m {
                p *= xn;
            }
        }
        w[m] = p / DEN[m];
    }
    w
}

/// Solar positions for many instants (Unix s, any order) at one site; same algorithm
/// and outputs as [`spa`] to < 1e-8° (see the module doc), much faster for dense sets.
pub fn spa_batch(
    times: &[f64],
    site: &Site,
    atm: &Atmosphere,
    delta_t_s: f64,
) -> Result<Vec<SolarPosition>, SunError> {
    spa_batch_impl(times, site, atm, delta_t_s, true)
}

/// [`spa_batch`] on the calling thread only (bit-identical results; for callers that
/// already parallelise over sites, and for profiling).
pub fn spa_batch_serial(
    times: &[f64],
    site: &Site,
    atm: &Atmosphere,
    delta_t_s: f64,
) -> Result<Vec<SolarPosition>, SunError> {
    spa_batch_impl(times, site, atm, delta_t_s, false)
}

fn spa_batch_impl(
    times: &[f64],
    site: &Site,
    atm: &Atmosphere,
    delta_t_s: f64,
    parallel: bool,
) -> Result<Vec<SolarPosition>, SunError> {
    validate(site, atm, delta_t_s)?;
    for (i, &t) in times.iter().enumerate() {
        check_time(i, t)?;
    }
    let sp = SitePre::new(site, atm);
    let blk = KNOTS_PER_BLOCK as i64;
    // Block id and position of each instant.
    let block_of = |t: f64| -> i64 {
        let u = days_j2000(t) / KNOT_STEP_DAYS;
        (floor(u) as i64).div_euclid(blk)
    };
    // Distinct blocks: dedup runs first (cheap for ordered input), then sort.
    let mut ids: Vec<i64> = Vec::new();
    for &t in times {
        let b = block_of(t);
        if ids.last() != Some(&b) {
            ids.push(b);
        }
    }
    ids.sort_unstable();
    ids.dedup();
    let slot: Vec<usize> = times
        .iter()
        .map(|&t| ids.binary_search(&block_of(t)).unwrap_or(0))
        .collect();
    let mut counts = vec![0usize; ids.len()];
    for &s in &slot {
        counts[s] += 1;
    }
    let n_knots = KNOTS_PER_BLOCK + STENCIL - 1;
    let make = |(&b, &c): (&i64, &usize)| {
        (c >= MIN_INSTANTS_PER_BLOCK)
            .then(|| knot_block(b * blk - STENCIL_LEFT, n_knots, delta_t_s))
    };
    let blocks: Vec<Option<Vec<KnotVals>>> = if parallel {
        ids.par_iter().zip(counts.par_iter()).map(make).collect()
    } else {
        ids.iter().zip(counts.iter()).map(make).collect()
    };
    let mut out = vec![
        SolarPosition {
            zenith_deg: 0.0,
            altitude_deg: 0.0,
            altitude_geometric_deg: 0.0,
            azimuth_deg: 0.0,
            declination_deg: 0.0,
            right_ascension_deg: 0.0,
            hour_angle_deg: 0.0,
            earth_sun_distance_au: 0.0,
            equation_of_time_min: 0.0,
        };
        times.len()
    ];
    const CHUNK: usize = 512;
    let run = |(ci, chunk): (usize, &mut [SolarPosition])| {
        for (j, o) in chunk.iter_mut().enumerate() {
            let i = ci * CHUNK + j;
            let d = days_j2000(times[i]);
            let core = match &blocks[slot[i]] {
                Some(kv) => {
                    let u = d / KNOT_STEP_DAYS;
                    let k = floor(u);
                    let f = u - k;
                    let local = (k as i64 - ids[slot[i]] * blk) as usize;
                    let w = lagrange_weights(f);
                    let mut v = [0.0; 5];
                    for (m, wm) in w.iter().enumerate() {
                        let kvm = &kv[local + m];
                        for q in 0..5 {
                            v[q] += wm * kvm[q];
                        }
                    }
                    GeoCore {
                        alpha_deg: v[0],
                        delta_deg: v[1],
                        r_au: v[2],
                        nu_resid_deg: v[3],
                        eot_min: v[4],
                    }
                }
                None => core_of(&geocentric_at_days(d, delta_t_s)),
            };
            *o = topocentric(&core, d, &sp).pos;
        }
    };
    if parallel {
        out.par_chunks_mut(CHUNK).enumerate().for_each(run);
    } else {
        out.chunks_mut(CHUNK).enumerate().for_each(run);
    }
    Ok(out)
}

/// Direct [`spa`] for every instant (reference for [`spa_batch`]; slow: ~µs per instant).
pub fn spa_direct_many(
    times: &[f64],
    site: &Site,
    atm: &Atmosphere,
    delta_t_s: f64,
) -> Result<Vec<SolarPosition>, SunError> {
    validate(site, atm, delta_t_s)?;
    let sp = SitePre::new(site, atm);
    times
        .iter()
        .enumerate()
        .map(|(i, &t)| {
            check_time(i, t)?;
            let d = days_j2000(t);
            Ok(topocentric(&core_of(&geocentric_at_days(d, delta_t_s)), d, &sp).pos)
        })
        .collect()
}
