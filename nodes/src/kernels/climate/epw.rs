//! EnergyPlus weather file (EPW) reader: header location plus hourly data, stored column-wise.
//!
//! # Format
//! Follows the "EnergyPlus Weather File (EPW) Data Dictionary" (EnergyPlus Auxiliary Programs
//! documentation, chapter "Weather Converter Program"; NREL/EnergyPlus
//! `doc/auxiliary-programs/src/weather-converter-program/energyplus-weather-file-epw-data-dictionary.tex`).
//! A file is 8 header lines — `LOCATION`, `DESIGN CONDITIONS`, `TYPICAL/EXTREME PERIODS`,
//! `GROUND TEMPERATURES`, `HOLIDAYS/DAYLIGHT SAVING(S)`, `COMMENTS 1`, `COMMENTS 2`, `DATA PERIODS` —
//! followed by data rows of 35 comma-separated fields (year, month, day, hour, minute, data-source
//! flags, then 29 numeric fields N6..N34 of the dictionary).
//!
//! # What is accepted (interpretation where the dictionary is vague)
//! - Header keywords are matched case-insensitively, in the order above; only `LOCATION`, the
//!   two comment lines and `DATA PERIODS` are interpreted. `HOLIDAYS/DAYLIGHT SAVING` and `...SAVINGS`
//!   are both accepted.
//! - `LOCATION` needs 10 fields; latitude in [-90, 90] deg, longitude in [-180, 180] deg (east
//!   positive), time zone in [-12, +14] h (the dictionary says ±12, but real zones reach +14),
//!   elevation in [-1000, 9999.9) m.
//! - `DATA PERIODS`: exactly one data period; `records per hour` n in 1..=60 and dividing 60.
//!   The data must be one complete calendar year: rows run hour by hour from 1/1 hour 1 to
//!   12/31 hour 24, each hour repeated n times (8760·n rows, or 8784·n with 29 February).
//!   Files starting on another date, partial periods or several periods are refused with a clear
//!   error rather than guessed.
//! - Data rows: exactly 35 fields; additional fields are tolerated only if empty (trailing commas).
//!   Year, month, day, hour, minute must be integers (hour 1..=24, minute 0..=60, day valid for
//!   the month with 29 February allowed). The year field is not checked for continuity because
//!   typical-year files splice months from different years.
//! - Numeric fields are parsed as decimal numbers; `NaN`/`inf` text is an error (not silently
//!   a missing value). A value is *missing* if it is ≥ the dictionary's `\missing` code (the
//!   dictionary defines "missing" as "values ≥ the following number"): 99.9 temperatures,
//!   999 RH, 999999 pressure, 9999 radiation and zenith luminance, 999900 illuminance (the
//!   dictionary's "missing if ≥ 999900"), 999 wind direction and speed, 99 sky covers,
//!   9999 visibility, 99999 ceiling height, 999 precipitable water, 0.999 aerosol optical depth,
//!   999 snow depth, 99 days since snowfall, 999 albedo, 999 liquid precipitation depth and
//!   99 liquid precipitation quantity. An empty numeric field is also recorded as missing.
//!   Missing values are NaN in [`Column::values`] and listed in [`Column::missing`].
//!   Values outside the dictionary's valid ranges (e.g. PVGIS's `-0.00` radiation) are kept as
//!   written: this reader does not alter data.
//! - The data-source flags (field 6) and present-weather fields (26, 27) are validated only for
//!   field count, not stored.
//!
//! # Time semantics
//! Hour h (1..=24) labels the hour *ending* at h:00 (the dictionary: "Hour 1 is 00:01 to 01:00"),
//! in local standard time (no daylight saving) at the `LOCATION` time zone. Irradiation fields are
//! Wh/m² summed over that hour ("during the number of minutes preceding the time indicated"),
//! so their numerical value equals the hour's mean irradiance in W/m². With n records per hour,
//! the k-th record (k = 0..n-1) of hour h covers [(h-1) + k/n, (h-1) + (k+1)/n] h after local
//! midnight; its minute field is not used for timing (writers disagree on 0 vs 60).
//! [`Weather::hour_mid_instants`] returns the Unix UTC instant of each interval's middle:
//! [`Timestamps::Local`] subtracts the `LOCATION` UTC offset; [`Timestamps::Utc`] takes the
//! file's clock as UTC (PVGIS writes UTC although its header says UTC+1).
//!
//! Input larger than [`MAX_INPUT_BYTES`] is refused before parsing.

use crate::kernels::climate::time::unix_from_civil;
use std::fmt;

/// Largest accepted input (64 MiB; a one-year file at 1-minute resolution is about 60 MB).
pub const MAX_INPUT_BYTES: usize = 64 * 1024 * 1024;
/// Number of header lines before the data rows.
pub const HEADER_LINES: usize = 8;
/// Number of fields of a data row.
pub const FIELDS_PER_ROW: usize = 35;
/// Hourly rows of a common (365-day) year.
pub const HOURS_COMMON_YEAR: usize = 8760;
/// Hourly rows of a leap (366-day) year.
pub const HOURS_LEAP_YEAR: usize = 8784;

/// Field names of a data row, 1-based field k at index k-1 (names from the data dictionary).
pub const FIELD_NAMES: [&str; FIELDS_PER_ROW] = [
    "Year",
    "Month",
    "Day",
    "Hour",
    "Minute",
    "Data Source and Uncertainty Flags",
    "Dry Bulb Temperature",
    "Dew Point Temperature",
    "Relative Humidity",
    "Atmospheric Station Pressure",
    "Extraterrestrial Horizontal Radiation",
    "Extraterrestrial Direct Normal Radiation",
    "Horizontal Infrared Radiation Intensity",
    "Global Horizontal Radiation",
    "Direct Normal Radiation",
    "Diffuse Horizontal Radiation",
    "Global Horizontal Illuminance",
    "Direct Normal Illuminance",
    "Diffuse Horizontal Illuminance",
    "Zenith Luminance",
    "Wind Direction",
    "Wind Speed",
    "Total Sky Cover",
    "Opaque Sky Cover",
    "Visibility",
    "Ceiling Height",
    "Present Weather Observation",
    "Present Weather Codes",
    "Precipitable Water",
    "Aerosol Optical Depth",
    "Snow Depth",
    "Days Since Last Snowfall",
    "Albedo",
    "Liquid Precipitation Depth",
    "Liquid Precipitation Quantity",
];

const NCOL: usize = 27;

/// (0-based field index, column key, missing threshold: value ≥ threshold is missing).
const COLUMN_SPECS: [(usize, &str, f64); NCOL] = [
    (6, "dry_bulb_c", 99.9),
    (7, "dew_point_c", 99.9),
    (8, "relative_humidity_pct", 999.0),
    (9, "pressure_pa", 999_999.0),
    (10, "extraterrestrial_horizontal_wh_m2", 9999.0),
    (11, "extraterrestrial_direct_normal_wh_m2", 9999.0),
    (12, "horizontal_infrared_wh_m2", 9999.0),
    (13, "global_horizontal_wh_m2", 9999.0),
    (14, "direct_normal_wh_m2", 9999.0),
    (15, "diffuse_horizontal_wh_m2", 9999.0),
    (16, "global_horizontal_illuminance_lux", 999_900.0),
    (17, "direct_normal_illuminance_lux", 999_900.0),
    (18, "diffuse_horizontal_illuminance_lux", 999_900.0),
    (19, "zenith_luminance_cd_m2", 9999.0),
    (20, "wind_direction_deg", 999.0),
    (21, "wind_speed_m_s", 999.0),
    (22, "total_sky_cover_tenths", 99.0),
    (23, "opaque_sky_cover_tenths", 99.0),
    (24, "visibility_km", 9999.0),
    (25, "ceiling_height_m", 99_999.0),
    (28, "precipitable_water_mm", 999.0),
    (29, "aerosol_optical_depth", 0.999),
    (30, "snow_depth_cm", 999.0),
    (31, "days_since_last_snowfall", 99.0),
    (32, "albedo", 999.0),
    (33, "liquid_precipitation_depth_mm", 999.0),
    (34, "liquid_precipitation_quantity_h", 99.0),
];

/// Errors of the EPW reader. Line numbers are 1-based lines of the file; field numbers are
/// 1-based positions in the comma-separated record.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EpwError {
    #[error("input is {bytes} bytes, more than the {limit}-byte limit for an EPW file; split the file or resample it to fewer records per hour")]
    TooLarge { bytes: usize, limit: usize },
    #[error("line {line}: data is not valid UTF-8 (byte offset {byte_offset}); data rows must be ASCII text, re-save the file as UTF-8")]
    InvalidUtf8 { line: usize, byte_offset: usize },
    #[error("line {line}: expected the {expected} header record, found {found:?}; an EPW file starts with 8 header lines: LOCATION, DESIGN CONDITIONS, TYPICAL/EXTREME PERIODS, GROUND TEMPERATURES, HOLIDAYS/DAYLIGHT SAVINGS, COMMENTS 1, COMMENTS 2, DATA PERIODS")]
    MissingHeader {
        line: usize,
        expected: &'static str,
        found: String,
    },
    #[error("line {line}, {record} field '{field}': {reason}")]
    BadHeaderField {
        line: usize,
        record: &'static str,
        field: &'static str,
        reason: String,
    },
    #[error("line {line}, DATA PERIODS: {reason}")]
    UnsupportedDataPeriods { line: usize, reason: String },
    #[error("line {line}: {found} comma-separated fields, expected {expected} (an EPW data row has 35: year, month, day, hour, minute, flags and 29 values); field {missing_field} '{missing_name}' is the first one that is missing or unexpected")]
    FieldCount {
        line: usize,
        found: usize,
        expected: usize,
        missing_field: usize,
        missing_name: &'static str,
    },
    #[error("line {line}, field {field_number} '{field}': cannot read {text:?} as {kind}; write a plain decimal number (or the field's missing-value code)")]
    BadNumber {
        line: usize,
        field_number: usize,
        field: &'static str,
        text: String,
        kind: &'static str,
    },
    #[error("line {line}, field {field_number} '{field}': {value} is negative; radiation and illuminance cannot be")]
    Negative {
        line: usize,
        field_number: usize,
        field: &'static str,
        value: f64,
    },
    #[error("line {line}, field {field_number} '{field}': value {value} is outside {range}")]
    OutOfRange {
        line: usize,
        field_number: usize,
        field: &'static str,
        value: i64,
        range: &'static str,
    },
    #[error("line {line}: rows out of order: expected {expected}, found {found}; rows must run hour by hour from 1/1 hour 1 to 12/31 hour 24 with {records_per_hour} record(s) per hour, without gaps or repeats")]
    OutOfOrder {
        line: usize,
        expected: String,
        found: String,
        records_per_hour: u32,
    },
    #[error("line {line}: data continues after 12/31 hour 24; a file holds exactly one calendar year, remove the extra rows")]
    ExtraRows { line: usize },
    #[error("line {line}: blank line inside the data rows; remove it")]
    BlankLine { line: usize },
    #[error("no data rows after the 8 header lines")]
    NoData,
    #[error("incomplete year: {found} data rows, the last at line {last_line}; the next expected row was {next}; a full year needs {expected_common} rows (or {expected_leap} with 29 February) at {records_per_hour} record(s) per hour; the file is truncated or covers a partial period")]
    IncompleteYear {
        found: usize,
        last_line: usize,
        next: String,
        expected_common: usize,
        expected_leap: usize,
        records_per_hour: u32,
    },
    #[error("column '{column}' has {count} missing value(s) of {rows} rows, the first at {first}; fill or interpolate the gaps, or use a weather file that provides this quantity")]
    MissingValues {
        column: String,
        count: usize,
        rows: usize,
        first: RowStamp,
    },
    #[error("line {line}: the row is 29 February but year {year} is not a leap year; map the data onto a leap year (or None for the rows' own years) or drop 29 February")]
    LeapDayInCommonYear { line: usize, year: i32 },
}

/// Header `LOCATION` record.
#[derive(Debug, Clone, PartialEq)]
pub struct Location {
    pub city: String,
    pub region: String,
    pub country: String,
    pub source: String,
    /// WMO station number, kept as text (the dictionary says "used as alpha").
    pub wmo: String,
    /// Latitude, degrees, north positive.
    pub latitude_deg: f64,
    /// Longitude, degrees, east positive.
    pub longitude_deg: f64,
    /// Time zone of the file's clock, hours relative to UTC (east positive).
    pub utc_offset_h: f64,
    /// Station elevation above sea level, m.
    pub elevation_m: f64,
}

/// Where a data row sits in the file (for error messages).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RowStamp {
    /// 0-based row index in [`Records`].
    pub row: u32,
    /// 1-based line number in the file.
    pub line: u32,
    pub year: i32,
    pub month: u8,
    pub day: u8,
    /// EPW hour 1..=24 (hour ending).
    pub hour: u8,
    pub minute: u8,
}

impl fmt::Display for RowStamp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "line {} ({}-{:02}-{:02} hour {}, minute {})",
            self.line, self.year, self.month, self.day, self.hour, self.minute
        )
    }
}

/// One numeric data field over all rows.
#[derive(Debug, Clone, Default)]
pub struct Column {
    /// Values in the field's unit; NaN where the file had the missing code.
    pub values: Vec<f64>,
    /// Row indices (0-based, ascending) whose value was missing.
    pub missing: Vec<u32>,
    /// File position of the first missing row, if any.
    pub first_missing: Option<RowStamp>,
}

impl Column {
    /// True if at least one row has a value.
    pub fn is_available(&self) -> bool {
        self.missing.len() < self.values.len()
    }

    /// True if no row is missing.
    pub fn is_complete(&self) -> bool {
        self.missing.is_empty()
    }

    /// The values if none is missing; otherwise an error naming `name`, the count and the first
    /// missing row.
    pub fn require(&self, name: &str) -> Result<&[f64], EpwError> {
        if self.missing.is_empty() {
            return Ok(&self.values);
        }
        // A hand-built column may lack the stamp; report the row index alone then.
        let first = self.first_missing.unwrap_or(RowStamp {
            row: self.missing[0],
            line: 0,
            year: 0,
            month: 0,
            day: 0,
            hour: 0,
            minute: 0,
        });
        Err(EpwError::MissingValues {
            column: name.to_string(),
            count: self.missing.len(),
            rows: self.values.len(),
            first,
        })
    }
}

/// Data rows, column-wise. All vectors have the same length (the number of rows).
#[derive(Debug, Clone, Default)]
pub struct Records {
    pub year: Vec<i32>,
    pub month: Vec<u8>,
    pub day: Vec<u8>,
    /// EPW hour 1..=24 as in the file (hour ending at h:00).
    pub hour: Vec<u8>,
    pub minute: Vec<u8>,
    /// Dry bulb temperature, °C.
    pub dry_bulb_c: Column,
    /// Dew point temperature, °C.
    pub dew_point_c: Column,
    /// Relative humidity, %.
    pub relative_humidity_pct: Column,
    /// Atmospheric station pressure, Pa.
    pub pressure_pa: Column,
    /// Extraterrestrial horizontal radiation, Wh/m² over the interval.
    pub extraterrestrial_horizontal_wh_m2: Column,
    /// Extraterrestrial direct normal radiation, Wh/m² over the interval.
    pub extraterrestrial_direct_normal_wh_m2: Column,
    /// Horizontal infrared radiation intensity from the sky, Wh/m² over the interval.
    pub horizontal_infrared_wh_m2: Column,
    /// Global horizontal radiation, Wh/m² over the interval.
    pub global_horizontal_wh_m2: Column,
    /// Direct normal radiation, Wh/m² over the interval.
    pub direct_normal_wh_m2: Column,
    /// Diffuse horizontal radiation, Wh/m² over the interval.
    pub diffuse_horizontal_wh_m2: Column,
    /// Global horizontal illuminance, lux.
    pub global_horizontal_illuminance_lux: Column,
    /// Direct normal illuminance, lux.
    pub direct_normal_illuminance_lux: Column,
    /// Diffuse horizontal illuminance, lux.
    pub diffuse_horizontal_illuminance_lux: Column,
    /// Zenith luminance, cd/m².
    pub zenith_luminance_cd_m2: Column,
    /// Wind direction, degrees clockwise from north.
    pub wind_direction_deg: Column,
    /// Wind speed, m/s.
    pub wind_speed_m_s: Column,
    /// Total sky cover, tenths.
    pub total_sky_cover_tenths: Column,
    /// Opaque sky cover, tenths.
    pub opaque_sky_cover_tenths: Column,
    /// Visibility, km.
    pub visibility_km: Column,
    /// Ceiling height, m (77777 unlimited, 88888 cirroform, as written).
    pub ceiling_height_m: Column,
    /// Precipitable water, mm.
    pub precipitable_water_mm: Column,
    /// Aerosol optical depth (broadband, as written).
    pub aerosol_optical_depth: Column,
    /// Snow depth, cm.
    pub snow_depth_cm: Column,
    /// Days since last snowfall.
    pub days_since_last_snowfall: Column,
    /// Albedo (ratio, as written).
    pub albedo: Column,
    /// Liquid precipitation depth, mm.
    pub liquid_precipitation_depth_mm: Column,
    /// Liquid precipitation quantity, h.
    pub liquid_precipitation_quantity_h: Column,
}

impl Records {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.year.len()
    }

    /// True if there are no rows.
    pub fn is_empty(&self) -> bool {
        self.year.is_empty()
    }

    /// All numeric columns in file order with their keys (the field names of this struct).
    pub fn columns(&self) -> [(&'static str, &Column); NCOL] {
        let c = [
            &self.dry_bulb_c,
            &self.dew_point_c,
            &self.relative_humidity_pct,
            &self.pressure_pa,
            &self.extraterrestrial_horizontal_wh_m2,
            &self.extraterrestrial_direct_normal_wh_m2,
            &self.horizontal_infrared_wh_m2,
            &self.global_horizontal_wh_m2,
            &self.direct_normal_wh_m2,
            &self.diffuse_horizontal_wh_m2,
            &self.global_horizontal_illuminance_lux,
            &self.direct_normal_illuminance_lux,
            &self.diffuse_horizontal_illuminance_lux,
            &self.zenith_luminance_cd_m2,
            &self.wind_direction_deg,
            &self.wind_speed_m_s,
            &self.total_sky_cover_tenths,
            &self.opaque_sky_cover_tenths,
            &self.visibility_km,
            &self.ceiling_height_m,
            &self.precipitable_water_mm,
            &self.aerosol_optical_depth,
            &self.snow_depth_cm,
            &self.days_since_last_snowfall,
            &self.albedo,
            &self.liquid_precipitation_depth_mm,
            &self.liquid_precipitation_quantity_h,
        ];
        std::array::from_fn(|i| (COLUMN_SPECS[i].1, c[i]))
    }
}

/// Missing-value count of one column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ColumnSummary {
    /// Column key (field name in [`Records`]).
    pub key: &'static str,
    /// Field name in the data dictionary.
    pub field: &'static str,
    /// 1-based field number in the data row.
    pub field_number: usize,
    pub missing: usize,
    pub rows: usize,
}

/// Clock of the file's hour labels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Timestamps {
    /// Local standard time at the `LOCATION` UTC offset (the EPW convention).
    Local,
    /// The file's clock is already UTC (PVGIS).
    Utc,
}

/// A parsed EPW file.
#[derive(Debug, Clone)]
pub struct Weather {
    pub location: Location,
    /// `COMMENTS 1` text after the keyword (may be empty).
    pub comments_1: String,
    /// `COMMENTS 2` text after the keyword (may be empty).
    pub comments_2: String,
    /// Records per hour from `DATA PERIODS` (1 for hourly files).
    pub records_per_hour: u32,
    /// True if the data contain 29 February.
    pub has_leap_day: bool,
    /// 1-based file line of row 0.
    pub first_data_line: usize,
    pub records: Records,
}

impl Weather {
    /// Missing-value counts per column, in file order.
    pub fn missing_summary(&self) -> Vec<ColumnSummary> {
        self.records
            .columns()
            .iter()
            .zip(COLUMN_SPECS.iter())
            .map(|((key, col), spec)| ColumnSummary {
                key,
                field: FIELD_NAMES[spec.0],
                field_number: spec.0 + 1,
                missing: col.missing.len(),
                rows: col.values.len(),
            })
            .collect()
    }

    /// Unix UTC instant (s since 1970-01-01T00:00Z) of the middle of each row's interval.
    ///
    /// `year`: `None` uses each row's own year (typical years mix years, so the result is then
    /// not monotonic); `Some(y)` maps every row's month/day onto year `y`. Errors if a
    /// 29 February row falls in a common year.
    pub fn hour_mid_instants(
        &self,
        timestamps: Timestamps,
        year: Option<i32>,
    ) -> Result<Vec<f64>, EpwError> {
        let r = &self.records;
        let n = self.records_per_hour.max(1) as usize;
        let shift_s = match timestamps {
            Timestamps::Local => self.location.utc_offset_h * 3600.0,
            Timestamps::Utc => 0.0,
        };
        let mut out = Vec::with_capacity(r.len());
        for i in 0..r.len() {
            let y = year.unwrap_or(r.year[i]);
            let (m, d) = (r.month[i] as u32, r.day[i] as u32);
            if m == 2 && d == 29 && !crate::kernels::climate::time::is_leap_year(y as i64) {
                return Err(EpwError::LeapDayInCommonYear {
                    line: self.first_data_line + i,
                    year: y,
                });
            }
            let k = (i % n) as f64;
            let hours = (r.hour[i] as f64 - 1.0) + (k + 0.5) / n as f64;
            out.push(unix_from_civil(y as i64, m, d, 0, 0, 0.0) + hours * 3600.0 - shift_s);
        }
        Ok(out)
    }
}

/// Days in month `m` of a leap year (`leap`) or a common one.
fn days_in_month(m: u8, leap: bool) -> u8 {
    // 2000 is a leap year, 2001 is not.
    crate::kernels::climate::time::days_in_month(if leap { 2000 } else { 2001 }, m as u32) as u8
}

/// Parse EPW bytes: UTF-8 (with optional BOM); header lines that are not UTF-8 are read as
/// Latin-1 (city names in older files); data rows must be UTF-8. Input over
/// [`MAX_INPUT_BYTES`] is refused.
pub fn parse_epw_bytes(bytes: &[u8]) -> Result<Weather, EpwError> {
    check_size(bytes.len())?;
    match std::str::from_utf8(bytes) {
        Ok(text) => parse_epw(text),
        Err(_) => {
            // Split after the 8th newline: header may be Latin-1, data must be UTF-8.
            let mut split = bytes.len();
            let mut seen = 0;
            for (i, &b) in bytes.iter().enumerate() {
                if b == b'\n' {
                    seen += 1;
                    if seen == HEADER_LINES {
                        split = i + 1;
                        break;
                    }
                }
            }
            let (head, data) = bytes.split_at(split);
            let mut text = match std::str::from_utf8(head) {
                Ok(h) => h.to_string(),
                Err(_) => head.iter().map(|&b| b as char).collect(),
            };
            match std::str::from_utf8(data) {
                Ok(d) => text.push_str(d),
                Err(e) => {
                    let off = split + e.valid_up_to();
                    let line = 1 + bytes[..off].iter().filter(|&&b| b == b'\n').count();
                    return Err(EpwError::InvalidUtf8 {
                        line,
                        byte_offset: off,
                    });
                }
            }
            parse_epw(&text)
        }
    }
}

fn check_size(bytes: usize) -> Result<(), EpwError> {
    if bytes > MAX_INPUT_BYTES {
        return Err(EpwError::TooLarge {
            bytes,
            limit: MAX_INPUT_BYTES,
        });
    }
    Ok(())
}

const HEADER_KEYWORDS: [&str; HEADER_LINES] = [
    "LOCATION",
    "DESIGN CONDITIONS",
    "TYPICAL/EXTREME PERIODS",
    "GROUND TEMPERATURES",
    "HOLIDAYS/DAYLIGHT SAVING",
    "COMMENTS 1",
    "COMMENTS 2",
    "DATA PERIODS",
];

/// Parse EPW text. See the module docs for what is accepted.
pub fn parse_epw(text: &str) -> Result<Weather, EpwError> {
    check_size(text.len())?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text.split('\n').map(|l| l.strip_suffix('\r').unwrap_or(l));

    let mut header: [&str; HEADER_LINES] = [""; HEADER_LINES];
    for (i, h) in header.iter_mut().enumerate() {
        let line = lines.next().unwrap_or("");
        let first = line.split(',').next().unwrap_or("").trim();
        let ok = if i == 4 {
            first.to_ascii_uppercase().starts_with(HEADER_KEYWORDS[i])
        } else {
            first.eq_ignore_ascii_case(HEADER_KEYWORDS[i])
        };
        if !ok {
            return Err(EpwError::MissingHeader {
                line: i + 1,
                expected: HEADER_KEYWORDS[i],
                found: line.chars().take(60).collect(),
            });
        }
        *h = line;
    }
    let location = parse_location(header[0])?;
    let comment = |l: &str| {
        l.split_once(',')
            .map(|(_, rest)| rest.trim().to_string())
            .unwrap_or_default()
    };
    let records_per_hour = parse_data_periods(header[7])?;
    let n = records_per_hour as usize;

    let mut rec = Records::default();
    let mut cols: [Column; NCOL] = std::array::from_fn(|_| Column::default());
    // Pre-size for a common year; bounded by the input size anyway.
    let cap = HOURS_COMMON_YEAR * n;
    for v in [&mut rec.month, &mut rec.day, &mut rec.hour, &mut rec.minute] {
        v.reserve(cap);
    }
    rec.year.reserve(cap);
    for c in cols.iter_mut() {
        c.values.reserve(cap);
    }

    // Calendar cursor: the (month, day, hour, k-th record) the next row must have.
    let mut exp_m: u8 = 1;
    let mut exp_d: u8 = 1;
    let mut exp_h: u8 = 1;
    let mut exp_k: usize = 0;
    let mut leap = false;
    let mut pending_blank: Option<usize> = None;
    let mut last_line = HEADER_LINES;
    let mut fields: [&str; FIELDS_PER_ROW] = [""; FIELDS_PER_ROW];

    for (idx, line) in lines.enumerate() {
        let line_no = HEADER_LINES + 1 + idx;
        if line.trim().is_empty() {
            pending_blank.get_or_insert(line_no);
            continue;
        }
        if let Some(b) = pending_blank {
            return Err(EpwError::BlankLine { line: b });
        }
        if exp_m > 12 {
            return Err(EpwError::ExtraRows { line: line_no });
        }
        split_fields(line, line_no, &mut fields)?;

        let year = parse_int(fields[0], line_no, 0)?;
        let year = i32::try_from(year).map_err(|_| EpwError::OutOfRange {
            line: line_no,
            field_number: 1,
            field: FIELD_NAMES[0],
            value: year,
            range: "the 32-bit integer range",
        })?;
        let month = ranged(fields[1], line_no, 1, 1, 12, "1..=12")?;
        let day = ranged(fields[2], line_no, 2, 1, 31, "1..=31")?;
        if day > days_in_month(month, true) {
            return Err(EpwError::OutOfRange {
                line: line_no,
                field_number: 3,
                field: FIELD_NAMES[2],
                value: day as i64,
                range: "the days of the row's month (29 February allowed)",
            });
        }
        let hour = ranged(fields[3], line_no, 3, 1, 24, "1..=24 (hour ending)")?;
        let minute = ranged(fields[4], line_no, 4, 0, 60, "0..=60")?;

        let expected_here = (month, day, hour) == (exp_m, exp_d, exp_h);
        // At the Feb 28 → Mar 1 transition a leap day may come instead.
        let leap_day_here = !leap
            && exp_k == 0
            && (exp_m, exp_d, exp_h) == (3, 1, 1)
            && (month, day, hour) == (2, 29, 1);
        if leap_day_here {
            leap = true;
            exp_m = 2;
            exp_d = 29;
        } else if !expected_here {
            return Err(EpwError::OutOfOrder {
                line: line_no,
                expected: stamp_text(exp_m, exp_d, exp_h, exp_k, n),
                found: format!("{month}/{day} hour {hour}"),
                records_per_hour,
            });
        }

        let row = rec.year.len() as u32;
        let stamp = RowStamp {
            row,
            line: line_no as u32,
            year,
            month,
            day,
            hour,
            minute,
        };
        for (col, &(fi, _, miss)) in cols.iter_mut().zip(COLUMN_SPECS.iter()) {
            let t = fields[fi].trim();
            let v = if t.is_empty() {
                f64::NAN
            } else {
                let v = parse_f64(t, line_no, fi)?;
                // Radiation and illuminance (fields 11 to 19) are never negative (-0, as PVGIS
                // writes it, is fine); a negative one is a corrupt file, not a value to compute with.
                if (10..=18).contains(&fi) && v < 0.0 {
                    return Err(EpwError::Negative {
                        line: line_no,
                        field_number: fi + 1,
                        field: FIELD_NAMES[fi],
                        value: v,
                    });
                }
                if v >= miss {
                    f64::NAN
                } else {
                    v
                }
            };
            if v.is_nan() {
                col.missing.push(row);
                col.first_missing.get_or_insert(stamp);
            }
            col.values.push(v);
        }
        rec.year.push(year);
        rec.month.push(month);
        rec.day.push(day);
        rec.hour.push(hour);
        rec.minute.push(minute);
        last_line = line_no;

        // Advance the calendar cursor.
        exp_k += 1;
        if exp_k == n {
            exp_k = 0;
            exp_h += 1;
            if exp_h > 24 {
                exp_h = 1;
                exp_d += 1;
                if exp_d > days_in_month(exp_m, leap) {
                    exp_d = 1;
                    exp_m += 1;
                }
            }
        }
    }

    if rec.is_empty() {
        return Err(EpwError::NoData);
    }
    if exp_m <= 12 {
        return Err(EpwError::IncompleteYear {
            found: rec.len(),
            last_line,
            next: stamp_text(exp_m, exp_d, exp_h, exp_k, n),
            expected_common: HOURS_COMMON_YEAR * n,
            expected_leap: HOURS_LEAP_YEAR * n,
            records_per_hour,
        });
    }

    let [dry_bulb_c, dew_point_c, relative_humidity_pct, pressure_pa, extraterrestrial_horizontal_wh_m2, extraterrestrial_direct_normal_wh_m2, horizontal_infrared_wh_m2, global_horizontal_wh_m2, direct_normal_wh_m2, diffuse_horizontal_wh_m2, global_horizontal_illuminance_lux, direct_normal_illuminance_lux, diffuse_horizontal_illuminance_lux, zenith_luminance_cd_m2, wind_direction_deg, wind_speed_m_s, total_sky_cover_tenths, opaque_sky_cover_tenths, visibility_km, ceiling_height_m, precipitable_water_mm, aerosol_optical_depth, snow_depth_cm, days_since_last_snowfall, albedo, liquid_precipitation_depth_mm, liquid_precipitation_quantity_h] =
        cols;
    let records = Records {
        dry_bulb_c,
        dew_point_c,
        relative_humidity_pct,
        pressure_pa,
        extraterrestrial_horizontal_wh_m2,
        extraterrestrial_direct_normal_wh_m2,
        horizontal_infrared_wh_m2,
        global_horizontal_wh_m2,
        direct_normal_wh_m2,
        diffuse_horizontal_wh_m2,
        global_horizontal_illuminance_lux,
        direct_normal_illuminance_lux,
        diffuse_horizontal_illuminance_lux,
        zenith_luminance_cd_m2,
        wind_direction_deg,
        wind_speed_m_s,
        total_sky_cover_tenths,
        opaque_sky_cover_tenths,
        visibility_km,
        ceiling_height_m,
        precipitable_water_mm,
        aerosol_optical_depth,
        snow_depth_cm,
        days_since_last_snowfall,
        albedo,
        liquid_precipitation_depth_mm,
        liquid_precipitation_quantity_h,
        ..rec
    };
    Ok(Weather {
        location,
        comments_1: comment(header[5]),
        comments_2: comment(header[6]),
        records_per_hour,
        has_leap_day: leap,
        first_data_line: HEADER_LINES + 1,
        records,
    })
}

fn stamp_text(m: u8, d: u8, h: u8, k: usize, n: usize) -> String {
    if n > 1 {
        format!("{m}/{d} hour {h} (record {} of {n})", k + 1)
    } else {
        format!("{m}/{d} hour {h}")
    }
}

/// Split a data row into exactly 35 fields (extra fields allowed only if blank).
fn split_fields<'a>(
    line: &'a str,
    line_no: usize,
    out: &mut [&'a str; FIELDS_PER_ROW],
) -> Result<(), EpwError> {
    let mut count = 0usize;
    let mut first_bad_extra: Option<usize> = None;
    for f in line.split(',') {
        if count < FIELDS_PER_ROW {
            out[count] = f;
        } else if !f.trim().is_empty() && first_bad_extra.is_none() {
            first_bad_extra = Some(count);
        }
        count += 1;
    }
    if count < FIELDS_PER_ROW {
        return Err(EpwError::FieldCount {
            line: line_no,
            found: count,
            expected: FIELDS_PER_ROW,
            missing_field: count + 1,
            missing_name: FIELD_NAMES[count],
        });
    }
    if let Some(i) = first_bad_extra {
        return Err(EpwError::FieldCount {
            line: line_no,
            found: count,
            expected: FIELDS_PER_ROW,
            missing_field: i + 1,
            missing_name: "(extra field after Liquid Precipitation Quantity)",
        });
    }
    Ok(())
}

fn parse_int(t: &str, line: usize, fi: usize) -> Result<i64, EpwError> {
    let t = t.trim();
    t.parse::<i64>().map_err(|_| EpwError::BadNumber {
        line,
        field_number: fi + 1,
        field: FIELD_NAMES[fi],
        text: t.to_string(),
        kind: "an integer",
    })
}

fn ranged(
    t: &str,
    line: usize,
    fi: usize,
    lo: i64,
    hi: i64,
    range: &'static str,
) -> Result<u8, EpwError> {
    let v = parse_int(t, line, fi)?;
    if v < lo || v > hi {
        return Err(EpwError::OutOfRange {
            line,
            field_number: fi + 1,
            field: FIELD_NAMES[fi],
            value: v,
            range,
        });
    }
    Ok(v as u8)
}

fn parse_f64(t: &str, line: usize, fi: usize) -> Result<f64, EpwError> {
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(EpwError::BadNumber {
            line,
            field_number: fi + 1,
            field: FIELD_NAMES[fi],
            text: t.to_string(),
            kind: "a finite decimal number",
        }),
    }
}

const LOCATION_FIELDS: [&str; 10] = [
    "LOCATION",
    "City",
    "State Province Region",
    "Country",
    "Source",
    "WMO",
    "Latitude",
    "Longitude",
    "TimeZone",
    "Elevation",
];

fn parse_location(line: &str) -> Result<Location, EpwError> {
    let f: Vec<&str> = line.split(',').map(str::trim).collect();
    if f.len() < LOCATION_FIELDS.len() {
        return Err(EpwError::BadHeaderField {
            line: 1,
            record: "LOCATION",
            field: LOCATION_FIELDS[f.len()],
            reason: format!(
                "the record has {} fields, needs 10 (LOCATION, city, region, country, source, WMO, latitude, longitude, time zone, elevation)",
                f.len()
            ),
        });
    }
    if let Some(i) = (10..f.len()).find(|&i| !f[i].is_empty()) {
        return Err(EpwError::BadHeaderField {
            line: 1,
            record: "LOCATION",
            field: "Elevation",
            reason: format!(
                "unexpected field {} ({:?}) after Elevation; LOCATION has 10 fields (a comma inside a name?)",
                i + 1,
                f[i]
            ),
        });
    }
    let num = |i: usize, lo: f64, hi: f64, hi_inclusive: bool, range: &str| {
        let field = LOCATION_FIELDS[i];
        let v: f64 = f[i]
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| EpwError::BadHeaderField {
                line: 1,
                record: "LOCATION",
                field,
                reason: format!("cannot read {:?} as a finite decimal number", f[i]),
            })?;
        let in_range = v >= lo && if hi_inclusive { v <= hi } else { v < hi };
        if !in_range {
            return Err(EpwError::BadHeaderField {
                line: 1,
                record: "LOCATION",
                field,
                reason: format!("value {v} is outside {range}"),
            });
        }
        Ok(v)
    };
    Ok(Location {
        city: f[1].to_string(),
        region: f[2].to_string(),
        country: f[3].to_string(),
        source: f[4].to_string(),
        wmo: f[5].to_string(),
        latitude_deg: num(6, -90.0, 90.0, true, "[-90, 90] degrees (north positive)")?,
        longitude_deg: num(
            7,
            -180.0,
            180.0,
            true,
            "[-180, 180] degrees (east positive)",
        )?,
        utc_offset_h: num(8, -12.0, 14.0, true, "[-12, +14] hours from UTC")?,
        elevation_m: num(9, -1000.0, 9999.9, false, "[-1000, 9999.9) m")?,
    })
}

/// Returns records per hour; refuses several data periods.
fn parse_data_periods(line: &str) -> Result<u32, EpwError> {
    let f: Vec<&str> = line.split(',').map(str::trim).collect();
    let bad = |reason: String| EpwError::UnsupportedDataPeriods {
        line: HEADER_LINES,
        reason,
    };
    if f.len() < 3 {
        return Err(bad(format!(
            "the record has {} fields, needs at least 3 (DATA PERIODS, number of data periods, records per hour)",
            f.len()
        )));
    }
    match f[1].parse::<u32>() {
        Ok(1) => {}
        Ok(k) => {
            return Err(bad(format!(
                "field 'Number of Data Periods' is {k}; only files with exactly 1 data period are supported, split the file"
            )))
        }
        Err(_) => {
            return Err(bad(format!(
                "field 'Number of Data Periods': cannot read {:?} as an integer",
                f[1]
            )))
        }
    }
    match f[2].parse::<u32>() {
        Ok(n) if (1..=60).contains(&n) && 60 % n == 0 => Ok(n),
        Ok(n) => Err(bad(format!(
            "field 'Number of Records per Hour' is {n}; supported are divisors of 60 (1, 2, 3, 4, 5, 6, 10, 12, 15, 20, 30, 60)"
        ))),
        Err(_) => Err(bad(format!(
            "field 'Number of Records per Hour': cannot read {:?} as an integer",
            f[2]
        ))),
    }
}

#[cfg(test)]
mod tests;
