//! Tests of the EPW reader.
//!
//! Reference file: PVGIS TMY for 45.000 N, 8.000 E (pvlib test data
//! `tmy_45.000_8.000_2005_2023.epw`, BSD-3-Clause). Reference values come from the provider
//! README shipped beside it (annual sums, 8760 rows, UTC timestamps, illuminance missing,
//! 21 June peak at EPW hour 12), from the file's own LOCATION text, and from counts made with
//! awk on the raw file (independent tool). Unix instants were computed with GNU `date -u +%s`.

use super::*;

const FILE_NAME: &str = "tmy_45.000_8.000_2005_2023.epw";

/// The reference file: `$HELIFORM_EPW_TEST_FILE`, else the crate's `tests/data/`, else the
/// project's `examples/weather/` (beside or above the crate).
fn real_text() -> String {
    let dir = env!("CARGO_MANIFEST_DIR");
    let mut candidates: Vec<String> = Vec::new();
    if let Ok(p) = std::env::var("HELIFORM_EPW_TEST_FILE") {
        candidates.push(p);
    }
    candidates.push(format!("{dir}/tests/data/{FILE_NAME}"));
    candidates.push(format!("{dir}/../examples/weather/{FILE_NAME}"));
    candidates.push(format!("{dir}/examples/weather/{FILE_NAME}"));
    for c in &candidates {
        if let Ok(t) = std::fs::read_to_string(c) {
            return t;
        }
    }
    panic!("reference EPW file not found; looked in {candidates:?} (set HELIFORM_EPW_TEST_FILE)");
}

fn real() -> Weather {
    parse_epw(&real_text()).expect("reference file parses")
}

/// Lines of the text (without line endings).
fn lines(text: &str) -> Vec<String> {
    text.lines().map(str::to_string).collect()
}

fn join(lines: &[String]) -> String {
    let mut s = lines.join("\n");
    s.push('\n');
    s
}

/// Replace 0-based field `fi` of 1-based line `line_no`.
fn with_field(text: &str, line_no: usize, fi: usize, value: &str) -> String {
    let mut l = lines(text);
    let mut f: Vec<String> = l[line_no - 1].split(',').map(str::to_string).collect();
    f[fi] = value.to_string();
    l[line_no - 1] = f.join(",");
    join(&l)
}

fn sum_kwh(c: &Column) -> f64 {
    c.values.iter().sum::<f64>() / 1000.0
}

// ---------------------------------------------------------------- real file

#[test]
fn real_file_location() {
    // Values as written in the file's LOCATION line (README: 45.000 N, 8.000 E, header UTC+1).
    let w = real();
    let l = &w.location;
    assert_eq!(l.city, "unknown");
    assert_eq!(l.region, "-");
    assert_eq!(l.country, "unknown");
    assert_eq!(l.source, "ECMWF/ERA");
    assert_eq!(l.wmo, "unknown");
    assert_eq!(l.latitude_deg, 45.0);
    assert_eq!(l.longitude_deg, 8.0);
    assert_eq!(l.utc_offset_h, 1.0);
    assert_eq!(l.elevation_m, 250.0);
    assert!(w.comments_1.starts_with("Weather Analytics"));
    assert_eq!(w.comments_2, "");
}

#[test]
fn real_file_rows_and_annual_sums() {
    let w = real();
    let r = &w.records;
    // README: 8 header lines + 8760 hourly rows.
    assert_eq!(r.len(), 8760);
    assert_eq!(w.records_per_hour, 1);
    assert!(!w.has_leap_day);
    assert_eq!(w.first_data_line, 9);
    for v in [&r.month, &r.day, &r.hour, &r.minute] {
        assert_eq!(v.len(), 8760);
    }
    // README: minute field is 0.
    assert!(r.minute.iter().all(|&m| m == 0));
    // README annual sums (kWh/m2), to 0.1.
    let g = r
        .global_horizontal_wh_m2
        .require("global_horizontal_wh_m2")
        .unwrap();
    let b = r
        .direct_normal_wh_m2
        .require("direct_normal_wh_m2")
        .unwrap();
    let d = r
        .diffuse_horizontal_wh_m2
        .require("diffuse_horizontal_wh_m2")
        .unwrap();
    assert!((g.iter().sum::<f64>() / 1000.0 - 1435.9).abs() <= 0.1);
    assert!((b.iter().sum::<f64>() / 1000.0 - 1591.6).abs() <= 0.1);
    assert!((d.iter().sum::<f64>() / 1000.0 - 570.9).abs() <= 0.1);
}

#[test]
fn real_file_months_come_from_different_years() {
    // Year of each month, from `awk -F, 'NR>8{print $1,$2}' | uniq -c` on the raw file.
    let expected = [
        2018, 2007, 2009, 2013, 2008, 2006, 2011, 2010, 2020, 2006, 2007, 2016,
    ];
    let r = real().records;
    for i in 0..r.len() {
        assert_eq!(r.year[i], expected[r.month[i] as usize - 1], "row {i}");
    }
    // Month lengths of a common year: 744 January rows etc.
    let jan = r.month.iter().filter(|&&m| m == 1).count();
    let feb = r.month.iter().filter(|&&m| m == 2).count();
    assert_eq!((jan, feb), (744, 672));
}

#[test]
fn real_file_missing_columns() {
    let w = real();
    let r = &w.records;
    // README: illuminance fields 999999, extraterrestrial radiation 9999.
    for c in [
        &r.global_horizontal_illuminance_lux,
        &r.direct_normal_illuminance_lux,
        &r.diffuse_horizontal_illuminance_lux,
        &r.extraterrestrial_horizontal_wh_m2,
        &r.extraterrestrial_direct_normal_wh_m2,
    ] {
        assert_eq!(c.missing.len(), 8760);
        assert!(!c.is_available());
        assert!(c.values.iter().all(|v| v.is_nan()));
        assert_eq!(c.missing[0], 0);
        assert_eq!(c.missing[8759], 8759);
    }
    assert!(r.dry_bulb_c.is_available() && r.dry_bulb_c.is_complete());
    assert!(r.dry_bulb_c.values.iter().all(|v| v.is_finite()));

    let e = r
        .global_horizontal_illuminance_lux
        .require("global_horizontal_illuminance_lux")
        .unwrap_err();
    match &e {
        EpwError::MissingValues {
            column,
            count,
            rows,
            first,
        } => {
            assert_eq!(column, "global_horizontal_illuminance_lux");
            assert_eq!((*count, *rows), (8760, 8760));
            assert_eq!((first.row, first.line), (0, 9));
            assert_eq!(
                (first.year, first.month, first.day, first.hour),
                (2018, 1, 1, 1)
            );
        }
        other => panic!("unexpected {other:?}"),
    }
    let msg = e.to_string();
    assert!(msg.contains("global_horizontal_illuminance_lux"), "{msg}");
    assert!(msg.contains("line 9 (2018-01-01 hour 1"), "{msg}");
}

#[test]
fn real_file_missing_summary_matches_awk_counts() {
    // Counts of values >= the dictionary's missing code per field, from awk on the raw file.
    let expected: [(&str, usize); 27] = [
        ("dry_bulb_c", 0),
        ("dew_point_c", 0),
        ("relative_humidity_pct", 0),
        ("pressure_pa", 0),
        ("extraterrestrial_horizontal_wh_m2", 8760),
        ("extraterrestrial_direct_normal_wh_m2", 8760),
        ("horizontal_infrared_wh_m2", 0),
        ("global_horizontal_wh_m2", 0),
        ("direct_normal_wh_m2", 0),
        ("diffuse_horizontal_wh_m2", 0),
        ("global_horizontal_illuminance_lux", 8760),
        ("direct_normal_illuminance_lux", 8760),
        ("diffuse_horizontal_illuminance_lux", 8760),
        ("zenith_luminance_cd_m2", 8760),
        ("wind_direction_deg", 0),
        ("wind_speed_m_s", 0),
        ("total_sky_cover_tenths", 8760),
        ("opaque_sky_cover_tenths", 8760),
        ("visibility_km", 8760),
        ("ceiling_height_m", 8760),
        ("precipitable_water_mm", 8760),
        ("aerosol_optical_depth", 8760),
        ("snow_depth_cm", 8760),
        ("days_since_last_snowfall", 8760),
        ("albedo", 8760),
        ("liquid_precipitation_depth_mm", 8760),
        ("liquid_precipitation_quantity_h", 8760),
    ];
    let s = real().missing_summary();
    assert_eq!(s.len(), expected.len());
    for (got, (key, n)) in s.iter().zip(expected.iter()) {
        assert_eq!(got.key, *key);
        assert_eq!(got.missing, *n, "{key}");
        assert_eq!(got.rows, 8760);
    }
    assert_eq!(s[0].field, "Dry Bulb Temperature");
    assert_eq!(s[0].field_number, 7);
    assert_eq!(s[26].field_number, 35);
}

#[test]
fn real_file_june_21_peak_at_hour_12() {
    // README: the 21 June global-horizontal peak falls at EPW hour 12 (UTC clock).
    let r = real().records;
    let (mut best_h, mut best) = (0u8, f64::NEG_INFINITY);
    for i in 0..r.len() {
        if r.month[i] == 6 && r.day[i] == 21 {
            let g = r.global_horizontal_wh_m2.values[i];
            if g > best {
                best = g;
                best_h = r.hour[i];
            }
        }
    }
    assert_eq!(best_h, 12);
}

#[test]
fn real_file_instants() {
    let w = real();
    let n = w.records.len();
    // 2018-01-01T00:00Z = 1514764800 (date -u); row 0 is hour 1 → middle at 00:30.
    let utc = w.hour_mid_instants(Timestamps::Utc, None).unwrap();
    assert_eq!(utc.len(), n);
    assert_eq!(utc[0], 1_514_764_800.0 + 1800.0);
    // Local: header UTC+1 → 1 h earlier in UTC.
    let local = w.hour_mid_instants(Timestamps::Local, None).unwrap();
    assert_eq!(local[0], 1_514_764_800.0 + 1800.0 - 3600.0);
    // Mapped onto 2021: 2021-01-01T00:00Z = 1609459200, 2022-01-01T00:00Z = 1640995200.
    let y = w.hour_mid_instants(Timestamps::Utc, Some(2021)).unwrap();
    assert_eq!(y[0], 1_609_459_200.0 + 1800.0);
    assert_eq!(y[n - 1], 1_640_995_200.0 - 1800.0);
    // A single year is a regular hourly grid.
    assert!(y.windows(2).all(|p| p[1] - p[0] == 3600.0));
    // Own years: January is 2018, February 2007, so instants jump back at the month change.
    assert!(utc[744] < utc[743]);
}

// ------------------------------------------------------- corrupted copies

#[test]
fn truncated_year_is_refused() {
    let mut l = lines(&real_text());
    l.truncate(l.len() - 24); // drop 31 December
    let e = parse_epw(&join(&l)).unwrap_err();
    match &e {
        EpwError::IncompleteYear {
            found,
            last_line,
            next,
            expected_common,
            expected_leap,
            ..
        } => {
            assert_eq!(*found, 8736);
            assert_eq!(*last_line, 8744);
            assert_eq!(next, "12/31 hour 1");
            assert_eq!((*expected_common, *expected_leap), (8760, 8784));
        }
        other => panic!("unexpected {other:?}"),
    }
    assert!(e.to_string().contains("line 8744"), "{e}");
}

#[test]
fn row_with_34_fields_is_refused() {
    let mut l = lines(&real_text());
    let row = &l[99];
    l[99] = row[..row.rfind(',').unwrap()].to_string();
    let e = parse_epw(&join(&l)).unwrap_err();
    assert_eq!(
        e,
        EpwError::FieldCount {
            line: 100,
            found: 34,
            expected: 35,
            missing_field: 35,
            missing_name: "Liquid Precipitation Quantity",
        }
    );
    let msg = e.to_string();
    assert!(
        msg.contains("line 100") && msg.contains("Liquid Precipitation Quantity"),
        "{msg}"
    );
}

#[test]
fn extra_fields_only_if_empty() {
    let text = real_text();
    let mut l = lines(&text);
    l[50].push(',');
    l[51].push_str(", ,");
    let w = parse_epw(&join(&l)).unwrap();
    assert_eq!(w.records.len(), 8760);
    l[60].push_str(",7");
    let e = parse_epw(&join(&l)).unwrap_err();
    assert!(
        matches!(
            e,
            EpwError::FieldCount {
                line: 61,
                found: 36,
                missing_field: 36,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn non_numeric_field_is_refused() {
    let t = with_field(&real_text(), 500, 6, "abc");
    let e = parse_epw(&t).unwrap_err();
    assert_eq!(
        e,
        EpwError::BadNumber {
            line: 500,
            field_number: 7,
            field: "Dry Bulb Temperature",
            text: "abc".into(),
            kind: "a finite decimal number",
        }
    );
    let msg = e.to_string();
    assert!(
        msg.contains("line 500") && msg.contains("Dry Bulb Temperature"),
        "{msg}"
    );
}

#[test]
fn nan_and_inf_text_are_refused() {
    for bad in ["NaN", "nan", "inf", "-infinity"] {
        let t = with_field(&real_text(), 2000, 13, bad);
        let e = parse_epw(&t).unwrap_err();
        assert!(
            matches!(&e, EpwError::BadNumber { line: 2000, field_number: 14, field: "Global Horizontal Radiation", text, .. } if text == bad),
            "{bad}: {e:?}"
        );
    }
}

#[test]
fn hour_25_is_refused() {
    let t = with_field(&real_text(), 1000, 3, "25");
    let e = parse_epw(&t).unwrap_err();
    assert!(
        matches!(
            e,
            EpwError::OutOfRange {
                line: 1000,
                field_number: 4,
                field: "Hour",
                value: 25,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("line 1000, field 4 'Hour'"), "{e}");
    let t = with_field(&real_text(), 1000, 3, "0");
    assert!(matches!(
        parse_epw(&t).unwrap_err(),
        EpwError::OutOfRange {
            line: 1000,
            field: "Hour",
            value: 0,
            ..
        }
    ));
}

#[test]
fn invalid_month_and_day_are_refused() {
    let text = real_text();
    let e = parse_epw(&with_field(&text, 300, 1, "13")).unwrap_err();
    assert!(
        matches!(
            e,
            EpwError::OutOfRange {
                line: 300,
                field: "Month",
                value: 13,
                ..
            }
        ),
        "{e:?}"
    );
    let e = parse_epw(&with_field(&text, 300, 2, "32")).unwrap_err();
    assert!(
        matches!(
            e,
            EpwError::OutOfRange {
                line: 300,
                field: "Day",
                value: 32,
                ..
            }
        ),
        "{e:?}"
    );
    // Line 9 + 744 + 24 = 777 is 2/2 hour 1; 30 February does not exist.
    let e = parse_epw(&with_field(&text, 777, 2, "30")).unwrap_err();
    assert!(
        matches!(
            e,
            EpwError::OutOfRange {
                line: 777,
                field: "Day",
                value: 30,
                ..
            }
        ),
        "{e:?}"
    );
    let e = parse_epw(&with_field(&text, 300, 0, "20x8")).unwrap_err();
    assert!(
        matches!(
            e,
            EpwError::BadNumber {
                line: 300,
                field: "Year",
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn rows_out_of_order_are_refused() {
    let mut l = lines(&real_text());
    l.swap(19, 20); // lines 20 and 21 = hours 12 and 13 of 1 January
    let e = parse_epw(&join(&l)).unwrap_err();
    assert_eq!(
        e,
        EpwError::OutOfOrder {
            line: 20,
            expected: "1/1 hour 12".into(),
            found: "1/1 hour 13".into(),
            records_per_hour: 1,
        }
    );
    // A missing hour in the middle.
    let mut l = lines(&real_text());
    l.remove(4000);
    let e = parse_epw(&join(&l)).unwrap_err();
    assert!(
        matches!(e, EpwError::OutOfOrder { line: 4001, .. }),
        "{e:?}"
    );
    // A repeated row at the end.
    let mut l = lines(&real_text());
    let last = l.last().unwrap().clone();
    l.push(last);
    let e = parse_epw(&join(&l)).unwrap_err();
    assert_eq!(e, EpwError::ExtraRows { line: 8769 });
}

#[test]
fn garbled_location_is_refused() {
    let text = real_text();
    let mut l = lines(&text);
    l[0] = l[0].replacen("LOCATION", "LOCATON", 1);
    let e = parse_epw(&join(&l)).unwrap_err();
    assert!(
        matches!(
            e,
            EpwError::MissingHeader {
                line: 1,
                expected: "LOCATION",
                ..
            }
        ),
        "{e:?}"
    );

    let e = parse_epw(&with_field(&text, 1, 6, "north")).unwrap_err();
    assert!(
        matches!(
            e,
            EpwError::BadHeaderField {
                line: 1,
                field: "Latitude",
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        e.to_string().contains("line 1, LOCATION field 'Latitude'"),
        "{e}"
    );
    let e = parse_epw(&with_field(&text, 1, 6, "95")).unwrap_err();
    assert!(
        matches!(
            e,
            EpwError::BadHeaderField {
                field: "Latitude",
                ..
            }
        ),
        "{e:?}"
    );
    let e = parse_epw(&with_field(&text, 1, 7, "-181")).unwrap_err();
    assert!(
        matches!(
            e,
            EpwError::BadHeaderField {
                field: "Longitude",
                ..
            }
        ),
        "{e:?}"
    );
    let e = parse_epw(&with_field(&text, 1, 8, "15")).unwrap_err();
    assert!(
        matches!(
            e,
            EpwError::BadHeaderField {
                field: "TimeZone",
                ..
            }
        ),
        "{e:?}"
    );
    let e = parse_epw(&with_field(&text, 1, 8, "NaN")).unwrap_err();
    assert!(
        matches!(
            e,
            EpwError::BadHeaderField {
                field: "TimeZone",
                ..
            }
        ),
        "{e:?}"
    );

    let mut l = lines(&text);
    l[0] = "LOCATION,unknown,-,unknown,ECMWF/ERA,unknown,45.0,8.0".into();
    let e = parse_epw(&join(&l)).unwrap_err();
    assert!(
        matches!(
            e,
            EpwError::BadHeaderField {
                line: 1,
                field: "TimeZone",
                ..
            }
        ),
        "{e:?}"
    );
    // A comma inside the city name shifts every field.
    l[0] = "LOCATION,Zurich, Kloten,ZH,CHE,src,066700,47.48,8.53,1,432".into();
    let e = parse_epw(&join(&l)).unwrap_err();
    assert!(
        matches!(e, EpwError::BadHeaderField { line: 1, .. }),
        "{e:?}"
    );
}

#[test]
fn missing_header_line_is_refused() {
    let mut l = lines(&real_text());
    l.remove(6); // COMMENTS 2
    let e = parse_epw(&join(&l)).unwrap_err();
    assert!(
        matches!(
            e,
            EpwError::MissingHeader {
                line: 7,
                expected: "COMMENTS 2",
                ..
            }
        ),
        "{e:?}"
    );
    assert!(matches!(
        parse_epw("").unwrap_err(),
        EpwError::MissingHeader { line: 1, .. }
    ));
    // Header only.
    let l = lines(&real_text());
    assert_eq!(parse_epw(&join(&l[..8])).unwrap_err(), EpwError::NoData);
}

#[test]
fn data_periods_are_checked() {
    let text = real_text();
    let t = with_field(&text, 8, 1, "2");
    assert!(matches!(
        parse_epw(&t).unwrap_err(),
        EpwError::UnsupportedDataPeriods { line: 8, .. }
    ));
    let t = with_field(&text, 8, 2, "7");
    let e = parse_epw(&t).unwrap_err();
    assert!(
        matches!(e, EpwError::UnsupportedDataPeriods { line: 8, .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("Records per Hour"), "{e}");
    // Claiming 2 records per hour with hourly data: row 2 must repeat hour 1.
    let t = with_field(&text, 8, 2, "2");
    let e = parse_epw(&t).unwrap_err();
    assert!(
        matches!(&e, EpwError::OutOfOrder { line: 10, expected, records_per_hour: 2, .. } if expected == "1/1 hour 1 (record 2 of 2)"),
        "{e:?}"
    );
}

#[test]
fn missing_codes_and_blank_fields() {
    let text = real_text();
    // Data dictionary: dry bulb missing code 99.9, RH 999, wind speed 999; line 40 = row 31.
    let t = with_field(&text, 40, 6, "99.9");
    let t = with_field(&t, 41, 8, "999");
    let t = with_field(&t, 42, 21, "");
    let t = with_field(&t, 43, 6, "99.8"); // just below the code: a value
    let r = parse_epw(&t).unwrap().records;
    assert_eq!(r.dry_bulb_c.missing, vec![31]);
    assert!(r.dry_bulb_c.values[31].is_nan());
    assert_eq!(r.dry_bulb_c.values[34], 99.8);
    assert_eq!(r.relative_humidity_pct.missing, vec![32]);
    assert_eq!(r.wind_speed_m_s.missing, vec![33]);
    assert!(r.dry_bulb_c.is_available() && !r.dry_bulb_c.is_complete());
    let e = r.dry_bulb_c.require("dry_bulb_c").unwrap_err();
    let msg = e.to_string();
    // Line 40 is row 31: 2 January hour 8.
    assert!(
        msg.contains("dry_bulb_c") && msg.contains("line 40 (2018-01-02 hour 8"),
        "{msg}"
    );
}

#[test]
fn blank_lines_and_crlf() {
    let text = real_text();
    // CRLF line endings and trailing blank lines are accepted; sums unchanged.
    let crlf = format!("\u{feff}{}\r\n\r\n", text.trim_end().replace('\n', "\r\n"));
    let w = parse_epw(&crlf).unwrap();
    assert_eq!(w.records.len(), 8760);
    assert!((sum_kwh(&w.records.global_horizontal_wh_m2) - 1435.9).abs() <= 0.1);
    // A blank line inside the data is an error naming it.
    let mut l = lines(&text);
    l.insert(100, String::new());
    assert_eq!(
        parse_epw(&join(&l)).unwrap_err(),
        EpwError::BlankLine { line: 101 }
    );
}

// ----------------------------------------------------- synthetic variants

#[test]
fn sub_hourly_file() {
    // Every hourly row twice (minutes 30 and 60) with 2 records per hour.
    let l = lines(&real_text());
    let mut out: Vec<String> = l[..8].to_vec();
    out[7] = out[7].replacen("DATA PERIODS,1,1,", "DATA PERIODS,1,2,", 1);
    for row in &l[8..] {
        for minute in ["30", "60"] {
            let mut f: Vec<&str> = row.split(',').collect();
            f[4] = minute;
            out.push(f.join(","));
        }
    }
    let w = parse_epw(&join(&out)).unwrap();
    assert_eq!(w.records_per_hour, 2);
    assert_eq!(w.records.len(), 17520);
    let t = w.hour_mid_instants(Timestamps::Utc, Some(2021)).unwrap();
    // 2021-01-01T00:00Z = 1609459200; half-hour intervals centred at :15 and :45.
    assert_eq!(t[0], 1_609_459_200.0 + 900.0);
    assert_eq!(t[1], 1_609_459_200.0 + 2700.0);
    assert!(t.windows(2).all(|p| p[1] - p[0] == 1800.0));
    // Truncated sub-hourly year.
    out.truncate(out.len() - 1);
    let e = parse_epw(&join(&out)).unwrap_err();
    assert!(
        matches!(
            e,
            EpwError::IncompleteYear {
                found: 17519,
                expected_common: 17520,
                expected_leap: 17568,
                ..
            }
        ),
        "{e:?}"
    );
}

/// The real file with 29 February inserted (copies of 28 February, year `feb29_year`).
fn leap_text(feb29_year: &str) -> String {
    let l = lines(&real_text());
    // Rows 0..744 January, 744..1416 February 1..28: line index 8 + 1416 is 1 March hour 1.
    let split = 8 + 744 + 672;
    let mut out: Vec<String> = l[..split].to_vec();
    for row in &l[split - 24..split] {
        let mut f: Vec<&str> = row.split(',').collect();
        assert_eq!((f[1], f[2]), ("2", "28"));
        f[0] = feb29_year;
        f[2] = "29";
        out.push(f.join(","));
    }
    out.extend_from_slice(&l[split..]);
    join(&out)
}

#[test]
fn leap_day_file() {
    let w = parse_epw(&leap_text("2007")).unwrap();
    assert_eq!(w.records.len(), 8784);
    assert!(w.has_leap_day);
    // 29 February of 2007 does not exist: the first such row is line 9 + 1416 = 1425.
    assert_eq!(
        w.hour_mid_instants(Timestamps::Utc, None).unwrap_err(),
        EpwError::LeapDayInCommonYear {
            line: 1425,
            year: 2007
        }
    );
    assert_eq!(
        w.hour_mid_instants(Timestamps::Local, Some(2021))
            .unwrap_err(),
        EpwError::LeapDayInCommonYear {
            line: 1425,
            year: 2021
        }
    );
    // Onto 2024: 2025-01-01T00:00Z = 1735689600 (date -u); last row ends there.
    let t = w.hour_mid_instants(Timestamps::Utc, Some(2024)).unwrap();
    assert_eq!(t[8783], 1_735_689_600.0 - 1800.0);
    assert!(t.windows(2).all(|p| p[1] - p[0] == 3600.0));
    // With its own (leap) year 2008 the rows' own years work.
    let w = parse_epw(&leap_text("2008")).unwrap();
    assert!(w.hour_mid_instants(Timestamps::Utc, None).is_ok());
    // A 29 February row in the wrong place is out of order.
    let mut l = lines(&real_text());
    l.truncate(l.len() - 24);
    let mut f: Vec<String> = l[8 + 744].split(',').map(str::to_string).collect();
    f[1] = "2".into();
    f[2] = "29".into();
    l.push(f.join(","));
    assert!(matches!(
        parse_epw(&join(&l)).unwrap_err(),
        EpwError::OutOfOrder { .. }
    ));
}

#[test]
fn bytes_latin1_header_and_invalid_utf8_data() {
    let text = real_text();
    let mut bytes = text
        .replacen("LOCATION,unknown", "LOCATION,Z?rich", 1)
        .into_bytes();
    let pos = bytes.iter().position(|&b| b == b'?').unwrap();
    bytes[pos] = 0xFC; // Latin-1 'ü'
    assert!(std::str::from_utf8(&bytes).is_err());
    let w = parse_epw_bytes(&bytes).unwrap();
    assert_eq!(w.location.city, "Zürich");
    assert_eq!(w.records.len(), 8760);

    // An invalid byte in a data row (line 50) is an error naming the line.
    let mut bytes = text.into_bytes();
    let start = {
        let mut n = 0;
        let mut i = 0;
        while n < 49 {
            if bytes[i] == b'\n' {
                n += 1;
            }
            i += 1;
        }
        i
    };
    bytes[start + 2] = 0xFF;
    let e = parse_epw_bytes(&bytes).unwrap_err();
    assert!(matches!(e, EpwError::InvalidUtf8 { line: 50, .. }), "{e:?}");
}

#[test]
fn oversized_input_is_refused() {
    let big = vec![b' '; MAX_INPUT_BYTES + 1];
    assert_eq!(
        parse_epw_bytes(&big).unwrap_err(),
        EpwError::TooLarge {
            bytes: MAX_INPUT_BYTES + 1,
            limit: MAX_INPUT_BYTES
        }
    );
}

#[test]
fn parse_is_deterministic() {
    let t = real_text();
    let a = parse_epw(&t).unwrap();
    let b = parse_epw_bytes(t.as_bytes()).unwrap();
    for ((_, ca), (_, cb)) in a.records.columns().iter().zip(b.records.columns().iter()) {
        assert_eq!(ca.missing, cb.missing);
        let ba: Vec<u64> = ca.values.iter().map(|v| v.to_bits()).collect();
        let bb: Vec<u64> = cb.values.iter().map(|v| v.to_bits()).collect();
        assert_eq!(ba, bb);
    }
}

#[test]
fn negative_irradiation_is_an_error_with_its_line() {
    // EnergyPlus data dictionary: radiation fields are >= 0. Field 14 (global horizontal) of line 12.
    let text = real_text();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut fields: Vec<String> = lines[11].split(',').map(String::from).collect();
    fields[13] = "-500".into();
    lines[11] = fields.join(",");
    let err = parse_epw(&lines.join("\n")).unwrap_err().to_string();
    assert!(
        err.contains("line 12, field 14") && err.contains("negative"),
        "{err}"
    );
}

#[test]
fn leaving_out_29_february_gives_back_the_365_day_file() {
    // The reference file with a missing dry bulb on 10 March hour 9 (row 1640: 1416 + 9 x 24
    // + 8), and the same file with 29 February inserted and one more missing dry bulb on
    // 29 February hour 4: dropping that day must give the first file's rows and values back,
    // the missing record following its row (line 9 + 1640 + 24 in the leap file).
    let common = with_field(&real_text(), 9 + 1640, 6, "99.9");
    let leap = with_field(&leap_text("2008"), 9 + 1640 + 24, 6, "99.9");
    let leap = with_field(&leap, 9 + 1416 + 3, 6, "99.9");
    let expected = parse_epw(&common).unwrap();
    let w = parse_epw(&leap).unwrap();
    assert_eq!((w.records.len(), w.has_leap_day), (HOURS_LEAP_YEAR, true));
    let (dropped, n) = w.without_leap_day();
    assert_eq!(n, 24);
    assert!(!dropped.has_leap_day);
    let (a, b) = (&dropped.records, &expected.records);
    assert_eq!(a.len(), HOURS_COMMON_YEAR);
    assert_eq!(
        (&a.year, &a.month, &a.day, &a.hour, &a.minute),
        (&b.year, &b.month, &b.day, &b.hour, &b.minute)
    );
    for ((key, x), (_, y)) in a.columns().iter().zip(b.columns().iter()) {
        let bits = |c: &Column| c.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(x), bits(y), "{key}");
        assert_eq!(x.missing, y.missing, "{key}");
        match (x.first_missing, y.first_missing) {
            (Some(p), Some(q)) if *key == "dry_bulb_c" => {
                assert_eq!((p.row, p.month, p.day, p.hour), (1640, 3, 10, 9));
                assert_eq!(p.line as usize, 9 + 1640 + 24);
                assert_eq!((q.row, q.line as usize), (1640, 9 + 1640));
            }
            (p, q) => assert_eq!(p, q, "{key}"),
        }
    }
    // A 365-day file is left as it is.
    assert_eq!(expected.without_leap_day().1, 0);
}
