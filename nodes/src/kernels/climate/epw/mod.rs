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

pub(crate) const NCOL: usize = 27;

/// (0-based field index, column key, missing threshold: value ≥ threshold is missing).
pub(crate) const COLUMN_SPECS: [(usize, &str, f64); NCOL] = [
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

    fn columns_mut(&mut self) -> [&mut Column; NCOL] {
        [
            &mut self.dry_bulb_c,
            &mut self.dew_point_c,
            &mut self.relative_humidity_pct,
            &mut self.pressure_pa,
            &mut self.extraterrestrial_horizontal_wh_m2,
            &mut self.extraterrestrial_direct_normal_wh_m2,
            &mut self.horizontal_infrared_wh_m2,
            &mut self.global_horizontal_wh_m2,
            &mut self.direct_normal_wh_m2,
            &mut self.diffuse_horizontal_wh_m2,
            &mut self.global_horizontal_illuminance_lux,
            &mut self.direct_normal_illuminance_lux,
            &mut self.diffuse_horizontal_illuminance_lux,
            &mut self.zenith_luminance_cd_m2,
            &mut self.wind_direction_deg,
            &mut self.wind_speed_m_s,
            &mut self.total_sky_cover_tenths,
            &mut self.opaque_sky_cover_tenths,
            &mut self.visibility_km,
            &mut self.ceiling_height_m,
            &mut self.precipitable_water_mm,
            &mut self.aerosol_optical_depth,
            &mut self.snow_depth_cm,
            &mut self.days_since_last_snowfall,
            &mut self.albedo,
            &mut self.liquid_precipitation_depth_mm,
            &mut self.liquid_precipitation_quantity_h,
        ]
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
    /// The data without the rows of 29 February (24 per record per hour), and how many rows
    /// went. The hourly models count a 365-day year (8760 hours: the energy model's months,
    /// the EnergyPlus engine's run period); EnergyPlus itself reads a leap day only when the
    /// run period's year is a leap year and the file's "LeapYear Observed" flag is Yes, and
    /// ignores it otherwise. Missing-value records follow the rows that stay.
    pub fn without_leap_day(&self) -> (Weather, usize) {
        let r = &self.records;
        let keep: Vec<bool> = (0..r.len())
            .map(|i| (r.month[i], r.day[i]) != (2, 29))
            .collect();
        let dropped = keep.iter().filter(|k| !**k).count();
        if dropped == 0 {
            return (self.clone(), 0);
        }
        // New index of each kept row.
        let mut new_index = vec![u32::MAX; r.len()];
        let mut next = 0u32;
        for (i, k) in keep.iter().enumerate() {
            if *k {
                new_index[i] = next;
                next += 1;
            }
        }
        fn filter<T: Copy>(v: &[T], keep: &[bool]) -> Vec<T> {
            v.iter()
                .zip(keep)
                .filter(|(_, k)| **k)
                .map(|(x, _)| *x)
                .collect()
        }
        let mut out = self.clone();
        let o = &mut out.records;
        o.year = filter(&r.year, &keep);
        o.month = filter(&r.month, &keep);
        o.day = filter(&r.day, &keep);
        o.hour = filter(&r.hour, &keep);
        o.minute = filter(&r.minute, &keep);
        for column in o.columns_mut() {
            let old_missing = std::mem::take(&mut column.missing);
            column.values = filter(&column.values, &keep);
            let first_old = old_missing.iter().copied().find(|&m| keep[m as usize]);
            column.missing = old_missing
                .iter()
                .filter(|&&m| keep[m as usize])
                .map(|&m| new_index[m as usize])
                .collect();
            column.first_missing = first_old.map(|m| {
                let i = m as usize;
                RowStamp {
                    row: new_index[i],
                    line: (self.first_data_line + i) as u32,
                    year: r.year[i],
                    month: r.month[i],
                    day: r.day[i],
                    hour: r.hour[i],
                    minute: r.minute[i],
                }
            });
        }
        out.has_leap_day = false;
        (out, dropped)
    }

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

mod parse;
pub use parse::{parse_epw, parse_epw_bytes};

#[cfg(test)]
mod tests;
