//! Cheap solar position: the NOAA Solar Calculator algorithm.
//!
//! Reference: NOAA Global Monitoring Laboratory, "Solar Calculation Details" and the
//! `NOAA_Solar_Calculations_year.xls` spreadsheet (C. Cornwall, A. Horiuchi, C. Lehman),
//! which implement the low-precision solar coordinates of J. Meeus, *Astronomical
//! Algorithms* (Willmann-Bell 1991), ch. 24-25 (mean longitude and anomaly, equation of
//! centre to 3M, nutation/aberration via the single Ω term, obliquity 23°26'21.448" -
//! 46.815" T..., declination, and the Smart equation of time). NOAA quotes ~1' accuracy
//! for 1800-2100. As in the spreadsheet, UT is used (no ΔT) and parallax is ignored.
//!
//! **Refraction:** the same SPA refraction model as [`crate::kernels::climate::sun::spa`] (pressure,
//! temperature, applied above `-(0.26667° + atmos_refraction_deg)`), not NOAA's own
//! piecewise Bennett-type fit, so that the error table below measures the ephemeris and
//! parallax simplifications only and the atmosphere inputs mean the same thing.
//!
//! **Speed:** per instant it costs 5 sin/cos pairs and 4 inverse trigonometric calls
//! (multiple angles of M and L0 and the small rotations by C and the nutation term are done
//! algebraically). That is about the same per-instant cost as the topocentric step of
//! [`crate::kernels::climate::sun::spa_batch`] (which does the expensive SPA series only at knots), so
//! `noaa_batch` is NOT several times faster than `spa_batch`; it is ~25x faster than direct
//! SPA and needs no knot set-up, which matters for few instants. (Polynomial replacements
//! for libm were tried and were slower here: libm dispatches to FMA code, the crate is
//! built for baseline x86-64 without FMA.) Instants run in fixed chunks with rayon; each is
//! independent, so results do not depend on the thread count.
//!
//! # Error against SPA
//!
//! Measured by `noaa_error_table` (run `cargo test --release -- --ignored --nocapture
//! noaa_error_table`): hourly instants of 2024, 1013.25 hPa, 12 °C, elevation 0, ΔT = 69 s,
//! only instants with the SPA sun above the horizon (altitude > 0). Degrees.
//!
//! | latitude | n    | zenith max | zenith RMS | azimuth max | azimuth RMS |
//! |---------:|-----:|-----------:|-----------:|------------:|------------:|
//! |        0 | 4462 |    0.01272 |    0.00464 |     0.15707 |     0.01122 |
//! |       45 | 4440 |    0.00954 |    0.00321 |     0.01472 |     0.00468 |
//! |       80 | 4543 |    0.00465 |    0.00263 |     0.01066 |     0.00348 |
//! |      -45 | 4398 |    0.01097 |    0.00369 |     0.02095 |     0.00582 |
//! |      -80 | 4388 |    0.00587 |    0.00272 |     0.01148 |     0.00612 |
//!
//! The 0.157° azimuth maximum at the equator occurs with the sun near the zenith, where a
//! small position error is a large azimuth error. Zenith errors are ~1/3 of NOAA's own 1' claim; part is the 0.0024° parallax
//! that NOAA omits.

use super::{
    check_time, validate, wrap, Atmosphere, Site, SolarPosition, SunError, SUN_RADIUS_DEG,
};
use rayon::prelude::*;

/// Site constants for the NOAA evaluation.
struct Pre {
    lon_deg: f64,
    sin_lat: f64,
    cos_lat: f64,
    refr_factor: f64,
    refr_limit_deg: f64,
}

/// (sin x, cos x) for |x| <= 0.05 rad by Taylor series (truncation < 1e-15).
#[inline]
fn small_sin_cos(x: f64) -> (f64, f64) {
    let x2 = x * x;
    (
        x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0))),
        1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0)),
    )
}

#[inline]
fn position(t: f64, p: &Pre) -> SolarPosition {
    #[inline(always)]
    fn sin_cos(x: f64) -> (f64, f64) {
        x.sin_cos()
    }
    #[inline(always)]
    fn atan2(y: f64, x: f64) -> f64 {
        y.atan2(x)
    }
    #[inline(always)]
    fn asin(x: f64) -> f64 {
        x.clamp(-1.0, 1.0).asin()
    }
    const D2R: f64 = std::f64::consts::PI / 180.0;
    const R2D: f64 = 180.0 / std::f64::consts::PI;
    // Julian century (UT) from J2000.0.
    let d = (t - 946_728_000.0) / 86_400.0;
    let jc = d / 36_525.0;
    let l0 = wrap(280.46646 + jc * (36000.76983 + jc * 0.0003032), 360.0);
    let m = 357.52911 + jc * (35999.05029 - 0.0001537 * jc);
    let e = 0.016708634 - jc * (0.000042037 + 0.0000001267 * jc);
    let (sm, cm) = sin_cos(m * D2R);
    let s2m = 2.0 * sm * cm;
    let s3m = sm * (3.0 - 4.0 * sm * sm);
    let c = sm * (1.914602 - jc * (0.004817 + 0.000014 * jc))
        + s2m * (0.019993 - 0.000101 * jc)
        + s3m * 0.000289;
    // cos(true anomaly) = cos(M + C); |C| <= 2° so rotate (sin M, cos M) by C.
    let (sc, cc) = small_sin_cos(c * D2R);
    let cos_v = cm * cc - sm * sc;
    let r_au = 1.000001018 * (1.0 - e * e) / (1.0 + e * cos_v);
    let (so, co) = sin_cos((125.04 - 1934.136 * jc) * D2R);
    // Apparent longitude λ = L0 + C - 0.00569 - 0.00478 sin Ω: rotate (sin L0, cos L0).
    let (sl0, cl0) = sin_cos(l0 * D2R);
    let (sdl, cdl) = small_sin_cos((c - 0.00569 - 0.00478 * so) * D2R);
    let sl = sl0 * cdl + cl0 * sdl;
    let cl = cl0 * cdl - sl0 * sdl;
    let eps0 =
        23.0 + (26.0 + (21.448 - jc * (46.815 + jc * (0.00059 - jc * 0.001813))) / 60.0) / 60.0;
    let eps = eps0 + 0.00256 * co;
    let (se, ce) = sin_cos(eps * D2R);
    let sin_dec = se * sl;
    let cos_dec = ((1.0 - sin_dec) * (1.0 + sin_dec)).sqrt();
    let dec = atan2(sin_dec, cos_dec) * R2D;
    let ra = atan2(ce * sl, cl) * R2D;
    // y = tan²(ε/2) = (1 - cos ε)/(1 + cos ε).
    let y = (1.0 - ce) / (1.0 + ce);
    let s2l = 2.0 * sl0 * cl0;
    let c2l = (cl0 - sl0) * (cl0 + sl0);
    let s4l = 2.0 * s2l * c2l;
    let eot = 4.0
        * R2D
        * (y * s2l - 2.0 * e * sm + 4.0 * e * y * sm * c2l
            - 0.5 * y * y * s4l
            - 1.25 * e * e * s2m);
    // True solar time in minutes of the UT day, then hour angle (degrees, west positive).
    let min_of_day = wrap(t / 60.0, 1440.0);
    let tst = wrap(min_of_day + eot + 4.0 * p.lon_deg, 1440.0);
    let mut ha = tst / 4.0 - 180.0;
    if ha >= 180.0 {
        ha -= 360.0;
    }
    let (sh, ch) = sin_cos(ha * D2R);
    let cos_z = p.sin_lat * sin_dec + p.cos_lat * cos_dec * ch;
    let e0 = asin(cos_z) * R2D;
    let de = if e0 >= p.refr_limit_deg {
        let a = (e0 + 10.3 / (e0 + 5.11)) * D2R;
        let (sa, ca) = sin_cos(a);
        p.refr_factor * 1.02 * ca / (60.0 * sa)
    } else {
        0.0
    };
    let alt = e0 + de;
    let gamma = atan2(sh * cos_dec, ch * cos_dec * p.sin_lat - sin_dec * p.cos_lat) * R2D;
    let mut az = gamma + 180.0;
    if az >= 360.0 {
        az -= 360.0;
    }
    SolarPosition {
        zenith_deg: 90.0 - alt,
        altitude_deg: alt,
        altitude_geometric_deg: e0,
        azimuth_deg: az,
        declination_deg: dec,
        right_ascension_deg: wrap(ra, 360.0),
        hour_angle_deg: ha,
        earth_sun_distance_au: r_au,
        equation_of_time_min: eot,
    }
}

fn pre(site: &Site, atm: &Atmosphere) -> Pre {
    let (sl, cl) = site.latitude_deg.to_radians().sin_cos();
    Pre {
        lon_deg: site.longitude_deg,
        sin_lat: sl,
        cos_lat: cl,
        refr_factor: (atm.pressure_hpa / 1010.0) * (283.0 / (273.0 + atm.temperature_c)),
        refr_limit_deg: -(SUN_RADIUS_DEG + atm.atmos_refraction_deg),
    }
}

/// NOAA solar position at instant `t` (Unix s). `site.elevation_m` is validated but unused
/// (no parallax). Valid inputs as for [`crate::kernels::climate::sun::spa`].
pub fn noaa(t: f64, site: &Site, atm: &Atmosphere) -> Result<SolarPosition, SunError> {
    validate(site, atm, 0.0)?;
    check_time(0, t)?;
    Ok(position(t, &pre(site, atm)))
}

/// [`noaa`] for many instants (any order), parallel in fixed chunks.
pub fn noaa_batch(
    times: &[f64],
    site: &Site,
    atm: &Atmosphere,
) -> Result<Vec<SolarPosition>, SunError> {
    noaa_batch_impl(times, site, atm, true)
}

/// [`noaa_batch`] on the calling thread only (bit-identical results).
pub fn noaa_batch_serial(
    times: &[f64],
    site: &Site,
    atm: &Atmosphere,
) -> Result<Vec<SolarPosition>, SunError> {
    noaa_batch_impl(times, site, atm, false)
}

fn noaa_batch_impl(
    times: &[f64],
    site: &Site,
    atm: &Atmosphere,
    parallel: bool,
) -> Result<Vec<SolarPosition>, SunError> {
    validate(site, atm, 0.0)?;
    for (i, &t) in times.iter().enumerate() {
        check_time(i, t)?;
    }
    let p = pre(site, atm);
    if !parallel {
        return Ok(times.iter().map(|&t| position(t, &p)).collect());
    }
    const CHUNK: usize = 1024;
    let mut out = vec![p.zero(); times.len()];
    out.par_chunks_mut(CHUNK)
        .zip(times.par_chunks(CHUNK))
        .for_each(|(o, t)| {
            for (oi, &ti) in o.iter_mut().zip(t) {
                *oi = position(ti, &p);
            }
        });
    Ok(out)
}

impl Pre {
    fn zero(&self) -> SolarPosition {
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
        }
    }
}
