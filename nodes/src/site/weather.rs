use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, PortType, Value,
};

use crate::kernels::climate::epw::{parse_epw_bytes, Timestamps};
use crate::values::{WeatherData, WEATHER};

/// Reads an EnergyPlus weather file.
pub struct Weather;

impl NodeType for Weather {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "Weather",
            2,
            "Site",
            "Reads an EnergyPlus weather file (EPW): the location (LOCATION line) and the hourly series (dry bulb, dew \
             point, humidity, pressure, global horizontal, direct normal and diffuse horizontal irradiation, \
             illuminances, wind, sky cover). EPW hour h labels the hour ending at h:00 in local standard time; \
             irradiation is Wh/m2 over that hour. Missing values (the file's 99.9 / 9999 / 999999 codes) are recorded \
             as missing, never used as numbers: a node that needs a missing series says so, naming the first missing \
             line. Some sources (PVGIS) write UTC timestamps while the header says UTC+1: set `timestamps` to `utc` \
             for them. A leap-year file (8784 hourly rows, with 29 February) loses the 24 hours of 29 February, with a \
             note: the hourly models count a 365-day year, and EnergyPlus itself ignores a file's 29 February \
             unless its run period is a leap year. The path is relative to the graph file.",
        )
        .param(ParamDecl::path("path", &["epw"]).doc("The EPW file, relative to the graph file."))
        .param(ParamDecl::choice("timestamps", Timestamps::Local).doc("How to read the file's clock: local standard time (EPW) or UTC (PVGIS)."))
        .output("weather", PortType::Data(WEATHER), "Location and hourly series.")
        .output("latitude_deg", PortType::Number, "Latitude from the LOCATION line, degrees north.")
        .output("longitude_deg", PortType::Number, "Longitude from the LOCATION line, degrees east.")
        .output("global_horizontal_kwh_m2", PortType::Number, "Sum of the global horizontal irradiation over the file (missing hours excluded; see `missing_values`).")
        .output("direct_normal_kwh_m2", PortType::Number, "Sum of the direct normal irradiation over the file.")
        .output("diffuse_horizontal_kwh_m2", PortType::Number, "Sum of the diffuse horizontal irradiation over the file.")
        .output("mean_dry_bulb_c", PortType::Number, "Mean dry-bulb temperature over the available hours.")
        .output("missing_values", PortType::Number, "Missing values in the temperature and irradiation series.")
        .output("notes", PortType::Text, "What was left out of the file (29 February of a leap year); empty otherwise.")
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let timestamps: Timestamps = ctx.params().choice("timestamps")?;
        let (path, bytes) = ctx.read_file("path")?;
        let parsed = parse_epw_bytes(&bytes)
            .map_err(|e| NodeError::param("path", format!("{}: {e}", path.display())))?;
        let (weather, dropped) = parsed.without_leap_day();
        let notes = if dropped > 0 {
            format!(
                "{}: 29 February left out ({dropped} rows): the hourly models count 365 days",
                path.display()
            )
        } else {
            String::new()
        };
        let r = &weather.records;
        let core = [
            &r.dry_bulb_c,
            &r.global_horizontal_wh_m2,
            &r.direct_normal_wh_m2,
            &r.diffuse_horizontal_wh_m2,
        ];
        let missing: usize = core.iter().map(|c| c.missing.len()).sum();
        let temps: Vec<f64> = r
            .dry_bulb_c
            .values
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .collect();
        if temps.is_empty() {
            return Err(NodeError::param(
                "path",
                format!("{}: every dry-bulb temperature is missing", path.display()),
            ));
        }
        let mean_t = temps.iter().sum::<f64>() / temps.len() as f64;
        let source = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let data = WeatherData {
            timestamps,
            source,
            weather,
            skies: Default::default(),
        };
        let sum = |c: &crate::kernels::climate::epw::Column| {
            Value::number(WeatherData::sum_kwh_m2(&c.values))
        };
        let r = &data.weather.records;
        let out = Outputs::new()
            .with(
                "latitude_deg",
                Value::number(data.weather.location.latitude_deg),
            )
            .with(
                "longitude_deg",
                Value::number(data.weather.location.longitude_deg),
            )
            .with("global_horizontal_kwh_m2", sum(&r.global_horizontal_wh_m2))
            .with("direct_normal_kwh_m2", sum(&r.direct_normal_wh_m2))
            .with(
                "diffuse_horizontal_kwh_m2",
                sum(&r.diffuse_horizontal_wh_m2),
            )
            .with("mean_dry_bulb_c", Value::number(mean_t))
            .with("missing_values", Value::number(missing as f64))
            .with("notes", Value::text(notes));
        Ok(out.with("weather", Value::data(data)))
    }
}
