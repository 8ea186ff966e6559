//! The weather EnergyPlus reads: an EPW written from the parsed [`Weather`], so the engine sees
//! the same hours as the 5R1C model whatever file (or test series) the weather came from.

use std::fmt::Write as _;

use crate::kernels::climate::epw::{Timestamps, Weather, COLUMN_SPECS, FIELDS_PER_ROW};

/// The EPW text of `weather`. The clock: [`Timestamps::Utc`] files (PVGIS) are written with
/// time zone 0, so EnergyPlus places the sun as the 5R1C model does; local files keep their
/// zone. Missing values are written as the data dictionary's missing codes; the fields the
/// reader does not keep (data source flags, present weather) are written as "unknown"
/// (`?9` flags, observation 9 and codes 999999999: not used).
pub fn epw_text(weather: &Weather, timestamps: Timestamps) -> String {
    let l = &weather.location;
    let zone = match timestamps {
        Timestamps::Local => l.utc_offset_h,
        Timestamps::Utc => 0.0,
    };
    let clean = |s: &str| s.replace([',', '\n', '\r', ';', '!'], " ");
    let mut out = String::with_capacity(weather.records.len() * 160 + 1024);
    let _ = writeln!(
        out,
        "LOCATION,{},{},{},{},{},{},{},{},{}",
        clean(&l.city),
        clean(&l.region),
        clean(&l.country),
        clean(&l.source),
        clean(&l.wmo),
        l.latitude_deg,
        l.longitude_deg,
        zone,
        l.elevation_m
    );
    out.push_str("DESIGN CONDITIONS,0\nTYPICAL/EXTREME PERIODS,0\nGROUND TEMPERATURES,0\n");
    let leap = if weather.has_leap_day { "Yes" } else { "No" };
    let _ = writeln!(out, "HOLIDAYS/DAYLIGHT SAVINGS,{leap},0,0,0");
    let _ = writeln!(out, "COMMENTS 1,{}", clean(&weather.comments_1));
    let _ = writeln!(out, "COMMENTS 2,{}", clean(&weather.comments_2));
    let _ = writeln!(
        out,
        "DATA PERIODS,1,{},Data,Sunday,1/1,12/31",
        weather.records_per_hour.max(1)
    );
    let r = &weather.records;
    let columns = r.columns();
    let mut fields = vec![String::new(); FIELDS_PER_ROW];
    for i in 0..r.len() {
        fields[0] = r.year[i].to_string();
        fields[1] = r.month[i].to_string();
        fields[2] = r.day[i].to_string();
        fields[3] = r.hour[i].to_string();
        fields[4] = r.minute[i].to_string();
        fields[5] = "?9?9?9?9E0?9?9?9?9?9?9?9?9?9?9?9?9?9?9?9*9*9?9*9*9".into();
        fields[25] = "9".into();
        fields[26] = "999999999".into();
        for ((_, column), (field, _, missing)) in columns.iter().zip(COLUMN_SPECS.iter()) {
            let v = column.values[i];
            fields[*field] = if v.is_finite() {
                format!("{v}")
            } else {
                format!("{missing}")
            };
        }
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::climate::epw::parse_epw;
    use crate::kernels::test_support::shipped_weather;

    #[test]
    fn the_written_file_reads_back_as_the_same_weather() {
        let w = shipped_weather();
        let back = parse_epw(&epw_text(&w, Timestamps::Local)).unwrap();
        assert_eq!(back.location, w.location);
        assert_eq!(back.records.len(), w.records.len());
        for ((k, a), (_, b)) in w
            .records
            .columns()
            .iter()
            .zip(back.records.columns().iter())
        {
            assert_eq!(a.missing, b.missing, "{k}");
            for (x, y) in a.values.iter().zip(&b.values) {
                assert!(x == y || (x.is_nan() && y.is_nan()), "{k}: {x} vs {y}");
            }
        }
        assert_eq!(back.records.hour, w.records.hour);
        // A UTC clock is written as time zone 0.
        let utc = parse_epw(&epw_text(&w, Timestamps::Utc)).unwrap();
        assert_eq!(utc.location.utc_offset_h, 0.0);
    }
}
