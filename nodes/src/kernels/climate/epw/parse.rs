//! The EPW parser: header lines, data rows, the calendar checks.

use super::*;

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
