//! The skies Radiance is given: the year's hourly skies from the weather (a `.wea` file for
//! `gendaymtx`), the glowing dome whose patches `rcontrib` bins, and the CIE overcast sky of
//! `gensky -c`.

use std::fmt::Write as _;

use super::RadianceError;
use crate::kernels::climate::epw::{Timestamps, Weather};

/// The `.wea` text of `weather`: the site (Radiance's longitude and time-zone meridian are west
/// positive), then per hour its month, day, the hour's middle in decimal hours (the instant the
/// fast model places the sun at) and the direct normal and diffuse horizontal irradiation.
/// A UTC clock is written as the meridian 0.
pub fn wea_text(weather: &Weather, timestamps: Timestamps) -> Result<String, RadianceError> {
    if weather.records_per_hour != 1 {
        return Err(RadianceError::Weather(format!(
            "has {} records an hour: the Radiance engine takes hourly weather",
            weather.records_per_hour
        )));
    }
    let r = &weather.records;
    let column = |c: &crate::kernels::climate::epw::Column, name: &str| {
        c.require(name)
            .map(|v| v.to_vec())
            .map_err(|e| RadianceError::Weather(e.to_string()))
    };
    let dni = column(&r.direct_normal_wh_m2, "direct normal irradiation")?;
    let dhi = column(
        &r.diffuse_horizontal_wh_m2,
        "diffuse horizontal irradiation",
    )?;
    let l = &weather.location;
    let zone_h = match timestamps {
        Timestamps::Local => l.utc_offset_h,
        Timestamps::Utc => 0.0,
    };
    let mut out = String::with_capacity(r.len() * 24 + 200);
    let _ = writeln!(out, "place heliform");
    let _ = writeln!(out, "latitude {}", l.latitude_deg);
    let _ = writeln!(out, "longitude {}", -l.longitude_deg);
    let _ = writeln!(out, "time_zone {}", -15.0 * zone_h);
    let _ = writeln!(out, "site_elevation {}", l.elevation_m);
    let _ = writeln!(out, "weather_data_file_units 1");
    for i in 0..r.len() {
        let _ = writeln!(
            out,
            "{} {} {:.3} {} {}",
            r.month[i],
            r.day[i],
            r.hour[i] as f64 - 0.5,
            dni[i].max(0.0),
            dhi[i].max(0.0)
        );
    }
    Ok(out)
}

/// The modifier `rcontrib` bins the sky by.
pub const SKY_MODIFIER: &str = "sky_glow";

/// A dome of unit radiance over the whole sphere (sky above the horizon, ground below), for
/// `rcontrib` to bin into the patches `gendaymtx` writes values for.
pub fn unit_dome() -> String {
    format!(
        "void glow {SKY_MODIFIER}\n0\n0\n4 1 1 1 0\n\n\
         {SKY_MODIFIER} source sky\n0\n0\n4 0 0 1 180\n\n\
         {SKY_MODIFIER} source ground\n0\n0\n4 0 0 -1 180\n"
    )
}

/// Diffuse horizontal irradiance the CIE overcast sky is scaled to, W/m2 (any value: the
/// daylight factor is a ratio).
pub const OVERCAST_HORIZONTAL_W_M2: f64 = 100.0;

/// `gensky`'s arguments for the CIE overcast sky of [`OVERCAST_HORIZONTAL_W_M2`] (the date is
/// any: the overcast sky does not depend on the sun). Its sky function (skybright.cal) blends
/// the sky into the ground's brightness over the lowest ten degrees or so (weights
/// `(D_z + 1.01)^(+-10)`): over a black ground that darkens the horizon, the band of sky a
/// hall lit from its sides sees, by up to 45 %. So its ground brightness is set to the CIE
/// sky's own horizon value `L_z / 3` (`-g 3/7`, the ground being `g 7 L_z / 9`), which makes
/// the blend continuous (within 2 % of the CIE sky at 3 degrees), and the ground below the
/// horizon is a glow of its own ([`overcast_rad`]).
pub fn overcast_args() -> Vec<String> {
    ["3", "21", "12", "-c", "-B"]
        .iter()
        .map(|s| s.to_string())
        .chain([
            format!("{OVERCAST_HORIZONTAL_W_M2}"),
            "-g".into(),
            format!("{}", 3.0 / 7.0),
        ])
        .collect()
}

/// `gensky`'s sky function as the sky above the horizon, and below it a uniform ground of
/// radiance `ground_w_m2_sr` (0: black).
pub fn overcast_rad(gensky_output: &str, ground_w_m2_sr: f64) -> String {
    let g = ground_w_m2_sr;
    format!(
        "{gensky_output}\nskyfunc glow sky_glow\n0\n0\n4 1 1 1 0\n\n\
         sky_glow source sky\n0\n0\n4 0 0 1 180\n\n\
         void glow ground_glow\n0\n0\n4 {g} {g} {g} 0\n\n\
         ground_glow source ground\n0\n0\n4 0 0 -1 180\n"
    )
}

/// The zenith radiance `gensky -c` wrote (the second real argument of `skyfunc`), W/m2/sr.
pub fn zenith_radiance(gensky_output: &str) -> Result<f64, RadianceError> {
    let bad = || RadianceError::Parse(format!("gensky wrote no sky function: {gensky_output}"));
    let lines: Vec<&str> = gensky_output.lines().map(str::trim).collect();
    let start = lines
        .iter()
        .position(|l| l.starts_with("void brightfunc skyfunc"))
        .ok_or_else(bad)?;
    let reals = lines.get(start + 3).ok_or_else(bad)?;
    reals
        .split_whitespace()
        .nth(2)
        .and_then(|x| x.parse::<f64>().ok())
        .filter(|x| x.is_finite() && *x > 0.0)
        .ok_or_else(bad)
}

/// Horizontal irradiance of an unobstructed CIE overcast sky of zenith radiance `lz`:
/// the integral of `lz (1 + 2 sin a) / 3 sin a` over the hemisphere, `7 pi lz / 9`.
pub fn overcast_horizontal(lz: f64) -> f64 {
    7.0 * std::f64::consts::PI * lz / 9.0
}
