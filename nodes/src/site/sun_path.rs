use heliform_graph::{
    Choice, EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, Params, PortType, Value,
};
use serde::{Deserialize, Serialize};

use crate::kernels::climate::sun::{
    noaa::noaa_batch, spa_batch, Atmosphere, Site, SolarPosition, DEFAULT_DELTA_T_S,
};
use crate::kernels::climate::time::{parse_iso8601, Period};
use crate::values::{self, WeatherData, SUN_PATH, WEATHER};

/// Sun positions for a site over chosen instants.
pub struct SunPath;

/// The `location_from` param.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum LocationFrom {
    Weather,
    Params,
}

/// The `algorithm` param: NREL's SPA, or the NOAA/Meeus low-precision algorithm (`fast`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum SunAlgorithm {
    Spa,
    #[serde(rename = "fast")]
    Noaa,
}

/// The most instants one SunPath computes (a year at one-minute steps is 525,600).
pub const MAX_INSTANTS: usize = 2_000_000;

/// Where the instants come from.
enum Times {
    List(Vec<f64>),
    Period(Period),
    WeatherHours,
}

fn times(p: &Params) -> Result<Times, NodeError> {
    let list: Option<Vec<String>> = p.parse("times")?;
    let period: Option<Period> = p.parse("period")?;
    match (list, period) {
        (Some(_), Some(_)) => Err(NodeError::param(
            "period",
            "give either `times` or `period`, not both",
        )),
        (Some(list), None) => {
            if list.len() > MAX_INSTANTS {
                return Err(NodeError::param(
                    "times",
                    format!(
                        "{} instants is more than the limit {MAX_INSTANTS}",
                        list.len()
                    ),
                ));
            }
            let parsed = list
                .iter()
                .enumerate()
                .map(|(i, t)| {
                    parse_iso8601(t)
                        .map_err(|e| NodeError::param("times", format!("item {i} `{t}`: {e}")))
                })
                .collect::<Result<_, _>>()?;
            Ok(Times::List(parsed))
        }
        (None, Some(period)) => {
            period
                .count(MAX_INSTANTS)
                .map_err(|e| NodeError::param("period", e))?;
            Ok(Times::Period(period))
        }
        (None, None) => Ok(Times::WeatherHours),
    }
}

fn check_choice_consistency(p: &Params) -> Result<(), NodeError> {
    times(p)?;
    Ok(())
}

impl NodeType for SunPath {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "SunPath",
            1,
            "Site",
            "Sun positions seen from the site. The location is the linked weather file's (`location_from`: \
             `weather`) or the params' (`params`). The instants are `times` (UTC ISO 8601, e.g. \
             \"2003-10-17T19:30:30Z\"), or a `period` in local standard time ({\"year\": 2025, \"start\": \"06-21\", \
             \"end\": \"06-21\", \"hours\": [6, 12], \"step_minutes\": 60, \"offset_minutes\": 30}), or, when neither is \
             given, the weather file's hours at mid-hour, which also carry that hour's direct normal, diffuse and \
             global horizontal irradiation. `algorithm`: `spa` is NREL's Solar Position Algorithm (Reda and Andreas \
             2004, uncertainty 0.0003 degrees; evaluated in batch with daily knots of the geocentric terms, within \
             1e-8 degrees of direct SPA); `fast` is the NOAA/Meeus low-precision algorithm, measured against SPA over \
             2024 at latitudes 0 to 80: zenith error at most 0.013 degrees (RMS 0.005), azimuth at most 0.16 degrees \
             with the sun near the zenith (RMS 0.011). Zenith is apparent (refraction corrected with pressure and \
             temperature); azimuth is clockwise from north; `direction` is the unit vector toward the sun, x east, y \
             north, z up. With `above_horizon_only` night instants are dropped (an hour whose middle is below the \
             horizon is dropped with its, small, irradiation).",
        )
        .optional_input("weather", PortType::Data(WEATHER), "A weather file: its location, its hours, its irradiation.")
        .param(ParamDecl::choice("location_from", LocationFrom::Weather).doc("Take the location from the linked weather file or from the params below."))
        .param(ParamDecl::number("latitude_deg", 0.0).range(-90.0, 90.0).unit("deg").doc("Site latitude, north positive (with `location_from: params`)."))
        .param(ParamDecl::number("longitude_deg", 0.0).range(-180.0, 180.0).unit("deg").doc("Site longitude, east positive."))
        .param(ParamDecl::number("elevation_m", 0.0).range(-500.0, 9000.0).unit("m").doc("Site elevation (parallax)."))
        .param(ParamDecl::number("utc_offset_h", 0.0).range(-12.0, 14.0).unit("h").doc("Local standard time minus UTC, for `period`."))
        .param(ParamDecl::json("times", Some(serde_json::Value::Null)).doc("UTC instants, ISO 8601 strings."))
        .param(ParamDecl::json("period", Some(serde_json::Value::Null)).doc("Days and hours in local standard time."))
        .param(ParamDecl::choice("algorithm", SunAlgorithm::Spa).doc("Accuracy/speed trade: see the node doc."))
        .param(ParamDecl::number("pressure_hpa", 1013.25).range(1.0, 5000.0).unit("hPa").doc("Mean local pressure, for refraction."))
        .param(ParamDecl::number("temperature_c", 12.0).range(-90.0, 60.0).unit("C").doc("Mean local temperature, for refraction."))
        .param(ParamDecl::number("delta_t_s", DEFAULT_DELTA_T_S).range(-10000.0, 10000.0).unit("s").doc("TT - UT (about 69 s in the 2020s)."))
        .param(ParamDecl::number("refraction_deg", 0.5667).range(0.0, 2.0).unit("deg").doc("Atmospheric refraction at sunrise and sunset."))
        .param(ParamDecl::bool("above_horizon_only", true).doc("Drop instants with the sun below the horizon."))
        .output("sun", PortType::Data(SUN_PATH), "The positions (and irradiation with weather hours).")
        .output("count", PortType::Number, "Number of positions kept.")
        .output("max_altitude_deg", PortType::Number, "Highest altitude over all instants (negative in polar night).")
    }

    fn validate(&self, params: &Params) -> Result<(), (String, String)> {
        check_choice_consistency(params).map_err(|e| crate::adapter::param_error(e, "times"))
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let p = ctx.params();
        let weather: Option<&WeatherData> = match ctx.input("weather")? {
            Some(_) => Some(ctx.data("weather")?),
            None => None,
        };
        let (site, utc_offset_h) = site(p, weather)?;
        let (instants, irradiation) = instants(p, weather, utc_offset_h)?;
        if instants.is_empty() {
            // Nothing to compute, and no highest altitude to report.
            return Err(NodeError::param(
                "times",
                "gives no instant: list at least one time, or give a `period`",
            ));
        }
        let atm = Atmosphere {
            pressure_hpa: p.number("pressure_hpa")?,
            temperature_c: p.number("temperature_c")?,
            atmos_refraction_deg: p.number("refraction_deg")?,
        };
        let algorithm: SunAlgorithm = p.choice("algorithm")?;
        ctx.check_cancelled()?;
        let positions: Vec<SolarPosition> = match algorithm {
            SunAlgorithm::Noaa => noaa_batch(&instants, &site, &atm),
            SunAlgorithm::Spa => spa_batch(&instants, &site, &atm, p.number("delta_t_s")?),
        }
        .map_err(NodeError::failed)?;
        let max_altitude = positions
            .iter()
            .map(|s| s.altitude_deg)
            .fold(f64::NEG_INFINITY, f64::max);
        let keep_all = !p.bool("above_horizon_only")?;
        let mut sun = values::SunPath {
            algorithm: algorithm.name(),
            latitude_deg: site.latitude_deg,
            longitude_deg: site.longitude_deg,
            utc_offset_h,
            time_utc_s: vec![],
            zenith_deg: vec![],
            altitude_deg: vec![],
            azimuth_deg: vec![],
            direction: vec![],
            direct_normal_wh_m2: vec![],
            diffuse_horizontal_wh_m2: vec![],
            global_horizontal_wh_m2: vec![],
        };
        for (i, s) in positions.iter().enumerate() {
            if !(keep_all || s.altitude_deg > 0.0) {
                continue;
            }
            sun.time_utc_s.push(instants[i]);
            sun.zenith_deg.push(s.zenith_deg);
            sun.altitude_deg.push(s.altitude_deg);
            sun.azimuth_deg.push(s.azimuth_deg);
            sun.direction.push(s.direction_enu());
            if let Some([dni, dhi, ghi]) = &irradiation {
                sun.direct_normal_wh_m2.push(dni[i]);
                sun.diffuse_horizontal_wh_m2.push(dhi[i]);
                sun.global_horizontal_wh_m2.push(ghi[i]);
            }
        }
        Ok(Outputs::new()
            .with("count", Value::number(sun.len() as f64))
            .with("max_altitude_deg", Value::number(max_altitude))
            .with("sun", Value::data(sun)))
    }
}

/// The site and the local clock's offset from UTC: the weather file's or the params'.
fn site(p: &Params, weather: Option<&WeatherData>) -> Result<(Site, f64), NodeError> {
    Ok(match (p.choice("location_from")?, weather) {
            (LocationFrom::Weather, Some(w)) => {
                let l = &w.weather.location;
                (Site { latitude_deg: l.latitude_deg, longitude_deg: l.longitude_deg, elevation_m: l.elevation_m }, l.utc_offset_h)
            }
            (LocationFrom::Weather, None) => {
                return Err(NodeError::param("location_from", "is `weather` but no weather is linked: link a Weather node, or set `location_from` to `params`"))
            }
            (LocationFrom::Params, _) => {
                let site = Site { latitude_deg: p.number("latitude_deg")?, longitude_deg: p.number("longitude_deg")?, elevation_m: p.number("elevation_m")? };
                (site, p.number("utc_offset_h")?)
            }
        })
}

/// The instants (UTC, s) and, for the weather file's hours, their direct normal, diffuse and
/// global horizontal irradiation.
type Instants = (Vec<f64>, Option<[Vec<f64>; 3]>);

fn instants(
    p: &Params,
    weather: Option<&WeatherData>,
    utc_offset_h: f64,
) -> Result<Instants, NodeError> {
    Ok(match times(p)? {
        Times::List(t) => (t, None),
        Times::Period(period) => (
            period
                .instants(utc_offset_h, MAX_INSTANTS)
                .map_err(|e| NodeError::param("period", e))?,
            None,
        ),
        Times::WeatherHours => {
            let w = weather.ok_or_else(|| {
                NodeError::param(
                    "times",
                    "give `times` or a `period`, or link a weather file to use its hours",
                )
            })?;
            let t = w
                .weather
                .hour_mid_instants(w.timestamps, None)
                .map_err(|e| NodeError::input("weather", e))?;
            let r = &w.weather.records;
            let col = |c: &crate::kernels::climate::epw::Column, name| {
                c.require(name)
                    .map(|v| v.to_vec())
                    .map_err(|e| NodeError::input("weather", e))
            };
            let irr = [
                col(&r.direct_normal_wh_m2, "direct normal irradiation")?,
                col(
                    &r.diffuse_horizontal_wh_m2,
                    "diffuse horizontal irradiation",
                )?,
                col(&r.global_horizontal_wh_m2, "global horizontal irradiation")?,
            ];
            (t, Some(irr))
        }
    })
}
