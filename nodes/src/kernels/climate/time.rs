//! Civil calendar and instants for the solar kernels.
//!
//! An *instant* is an `f64` count of seconds since 1970-01-01T00:00:00Z (Unix time):
//! UTC, proleptic Gregorian calendar, no leap seconds (every day has 86 400 s). Near
//! the present an `f64` resolves about 0.2 µs, ample for solar geometry.
//!
//! Day counting uses Howard Hinnant's `days_from_civil` / `civil_from_days`
//! algorithms ("chrono-Compatible Low-Level Date Algorithms",
//! <https://howardhinnant.github.io/date_algorithms.html>), exact for any `i64`-sized
//! year range used here.
//!
//! Parsing accepts the common ISO 8601 / RFC 3339 subset
//! `YYYY-MM-DD[T| ]hh:mm[:ss[.fff…]](Z|±hh:mm|±hhmm|±hh)`. A UTC offset is *required*:
//! a bare local time is ambiguous and is rejected (append `Z` for UTC).

use serde::Deserialize;

use thiserror::Error;

/// Seconds in a civil day (Unix time has no leap seconds).
pub const SECONDS_PER_DAY: f64 = 86_400.0;
/// Julian Day of the Unix epoch 1970-01-01T00:00:00Z.
pub const JD_UNIX_EPOCH: f64 = 2_440_587.5;

/// Errors from parsing or building civil times.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TimeError {
    #[error("time string {input:?}: {reason}")]
    Syntax { input: String, reason: String },
    #[error("time field `{field}` = {value} is out of range {range}; fix the {field}")]
    OutOfRange {
        field: &'static str,
        value: f64,
        range: String,
    },
}

/// Gregorian leap-year rule.
pub fn is_leap_year(y: i64) -> bool {
    (y % 4 == 0 && y % 100 != 0) || y % 400 == 0
}

/// Number of days in month `m` (1..=12) of year `y`; 0 for an invalid month.
pub fn days_in_month(y: i64, m: u32) -> u32 {
    match m {
        1 | 3 | 5 | 7 | 8 | 10 | 12 => 31,
        4 | 6 | 9 | 11 => 30,
        2 => {
            if is_leap_year(y) {
                29
            } else {
                28
            }
        }
        _ => 0,
    }
}

/// Days since 1970-01-01 of the proleptic Gregorian date `y-m-d` (Hinnant).
/// Fields are not validated here (out-of-range days simply roll over).
pub fn days_from_civil(y: i64, m: u32, d: u32) -> i64 {
    let m = m as i64;
    let d = d as i64;
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400; // [0, 399]
    let mp = (m + 9) % 12; // March = 0
    let doy = (153 * mp + 2) / 5 + d - 1; // [0, 365]
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy; // [0, 146096]
    era * 146_097 + doe - 719_468
}

/// Day of the week of a proleptic Gregorian date, 0 = Monday ... 6 = Sunday.
pub fn weekday(y: i64, m: u32, d: u32) -> usize {
    // 1970-01-01, day 0, was a Thursday (3 with Monday = 0).
    (days_from_civil(y, m, d) + 3).rem_euclid(7) as usize
}

/// Day of the year, 1 for 1 January.
pub fn day_of_year(y: i64, m: u32, d: u32) -> u32 {
    (days_from_civil(y, m, d) - days_from_civil(y, 1, 1) + 1) as u32
}

/// Inverse of [`days_from_civil`]: (year, month 1..=12, day 1..=31).
pub fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097; // [0, 146096]
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365; // [0, 399]
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100); // [0, 365]
    let mp = (5 * doy + 2) / 153; // [0, 11]
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (if m <= 2 { y + 1 } else { y }, m, d)
}

/// Unix seconds of a UTC civil time. Fields are not range-checked (use
/// [`parse_iso8601`] for validated input); `sec` may carry a fraction.
pub fn unix_from_civil(y: i64, m: u32, d: u32, hour: u32, min: u32, sec: f64) -> f64 {
    days_from_civil(y, m, d) as f64 * SECONDS_PER_DAY
        + hour as f64 * 3600.0
        + min as f64 * 60.0
        + sec
}

/// UTC civil time of an instant: (year, month, day, hour, minute, seconds with fraction).
/// Non-finite input yields the epoch with NaN seconds.
pub fn civil_from_unix(t: f64) -> (i64, u32, u32, u32, u32, f64) {
    if !t.is_finite() {
        return (1970, 1, 1, 0, 0, f64::NAN);
    }
    let days = (t / SECONDS_PER_DAY).floor();
    let mut sod = t - days * SECONDS_PER_DAY;
    let mut days = days as i64;
    // Guard the rounding edge where t is a hair below a midnight.
    if sod >= SECONDS_PER_DAY {
        sod -= SECONDS_PER_DAY;
        days += 1;
    }
    if sod < 0.0 {
        sod = 0.0;
    }
    let (y, m, d) = civil_from_days(days);
    let hour = (sod / 3600.0).floor() as u32;
    let rem = sod - hour as f64 * 3600.0;
    let min = (rem / 60.0).floor() as u32;
    let sec = rem - min as f64 * 60.0;
    (y, m, d, hour.min(23), min.min(59), sec)
}

/// Julian Day (UT) of an instant: `JD = t/86400 + 2440587.5`.
pub fn julian_day(t: f64) -> f64 {
    t / SECONDS_PER_DAY + JD_UNIX_EPOCH
}

/// `YYYY-MM-DDThh:mm:ss[.fff]Z` to the nearest millisecond, the fraction only when there is
/// one (12:00:00.5 prints as `12:00:00.5Z`, the instant a position is computed for). Years
/// outside 0..=9999 are printed with a sign (`-0044`, `+12000`), as [`parse_iso8601`] reads
/// them. Non-finite input prints `"invalid"`.
pub fn format_iso8601_utc(t: f64) -> String {
    if !t.is_finite() {
        return "invalid".to_string();
    }
    let ms = (t * 1000.0).round();
    let whole = (ms / 1000.0).floor();
    let fraction = (ms - whole * 1000.0) as u32;
    let (y, m, d, hh, mm, ss) = civil_from_unix(whole);
    let ss = ss.round() as u32;
    let fraction = if fraction == 0 {
        String::new()
    } else {
        format!(".{fraction:03}").trim_end_matches('0').to_string()
    };
    let year = if (0..=9999).contains(&y) {
        format!("{y:04}")
    } else if y < 0 {
        format!("-{:04}", -y)
    } else {
        format!("+{y}")
    };
    format!("{year}-{m:02}-{d:02}T{hh:02}:{mm:02}:{ss:02}{fraction}Z")
}

fn syntax(input: &str, reason: impl Into<String>) -> TimeError {
    TimeError::Syntax {
        input: input.to_string(),
        reason: reason.into(),
    }
}

fn range(field: &'static str, value: f64, range: &str) -> TimeError {
    TimeError::OutOfRange {
        field,
        value,
        range: range.to_string(),
    }
}

/// Reads exactly `n` ASCII digits at `*pos`.
fn digits(s: &str, b: &[u8], pos: &mut usize, n: usize, what: &str) -> Result<u32, TimeError> {
    if *pos + n > b.len() || !b[*pos..*pos + n].iter().all(u8::is_ascii_digit) {
        return Err(syntax(
            s,
            format!(
                "expected {n} digits for the {what} at byte {pos}",
                pos = *pos
            ),
        ));
    }
    let v = b[*pos..*pos + n]
        .iter()
        .fold(0u32, |acc, &c| acc * 10 + (c - b'0') as u32);
    *pos += n;
    Ok(v)
}

fn expect(s: &str, b: &[u8], pos: &mut usize, c: u8, what: &str) -> Result<(), TimeError> {
    if b.get(*pos) == Some(&c) {
        *pos += 1;
        Ok(())
    } else {
        Err(syntax(
            s,
            format!("expected '{}' {what} at byte {}", c as char, *pos),
        ))
    }
}

/// Parses an ISO 8601 date-time with a UTC offset into Unix seconds.
///
/// Examples: `2003-10-17T19:30:30Z`, `2003-10-17 12:30:30-07:00`,
/// `2024-03-20T03:06:00.25+00:00`, `-0500-06-21T12:00:00Z` (ISO 8601's expanded years: a sign,
/// then four or more digits, year 0 being 1 BC). Fields are range-checked (month 1..=12, day
/// within the month, hour 0..=23, minute 0..=59, second 0..<60, offset within ±18:00).
pub fn parse_iso8601(s: &str) -> Result<f64, TimeError> {
    let st = s.trim();
    let b = st.as_bytes();
    let mut p = 0usize;
    let year = match b.first() {
        Some(&c @ (b'+' | b'-')) => {
            p = 1;
            let start = p;
            while p < b.len() && b[p].is_ascii_digit() && p - start < 6 {
                p += 1;
            }
            if p - start < 4 {
                return Err(syntax(
                    st,
                    "expected four to six digits after the sign of an expanded year (e.g. -0500)",
                ));
            }
            let v: i64 = st[start..p].parse().unwrap_or(0);
            if c == b'-' {
                -v
            } else {
                v
            }
        }
        _ => digits(st, b, &mut p, 4, "year (YYYY)")? as i64,
    };
    expect(st, b, &mut p, b'-', "after the year")?;
    let month = digits(st, b, &mut p, 2, "month (MM)")?;
    expect(st, b, &mut p, b'-', "after the month")?;
    let day = digits(st, b, &mut p, 2, "day (DD)")?;
    match b.get(p) {
        Some(b'T') | Some(b't') | Some(b' ') => p += 1,
        _ => {
            return Err(syntax(
                st,
                format!("expected 'T' or a space between date and time at byte {p}"),
            ))
        }
    }
    let hour = digits(st, b, &mut p, 2, "hour (hh)")?;
    expect(st, b, &mut p, b':', "after the hour")?;
    let minute = digits(st, b, &mut p, 2, "minute (mm)")?;
    let mut sec = 0.0f64;
    if b.get(p) == Some(&b':') {
        p += 1;
        let whole = digits(st, b, &mut p, 2, "second (ss)")?;
        sec = whole as f64;
        if b.get(p) == Some(&b'.') || b.get(p) == Some(&b',') {
            p += 1;
            let start = p;
            while p < b.len() && b[p].is_ascii_digit() {
                p += 1;
            }
            if p == start {
                return Err(syntax(
                    st,
                    "expected digits after the decimal point of the seconds",
                ));
            }
            // The fraction is at most 1 s, so parse it as a float of its own.
            let frac: f64 = format!("0.{}", &st[start..p])
                .parse()
                .map_err(|_| syntax(st, "bad fractional seconds"))?;
            sec += frac;
        }
    }
    let offset_s: f64 = match b.get(p) {
        Some(b'Z') | Some(b'z') => {
            p += 1;
            0.0
        }
        Some(&c) if c == b'+' || c == b'-' => {
            p += 1;
            let oh = digits(st, b, &mut p, 2, "offset hours")?;
            let mut om = 0;
            if b.get(p) == Some(&b':') {
                p += 1;
                om = digits(st, b, &mut p, 2, "offset minutes")?;
            } else if p < b.len() {
                om = digits(st, b, &mut p, 2, "offset minutes")?;
            }
            if oh > 18 {
                return Err(range("offset hours", oh as f64, "0..=18"));
            }
            if om > 59 {
                return Err(range("offset minutes", om as f64, "0..=59"));
            }
            let o = (oh * 3600 + om * 60) as f64;
            if c == b'-' {
                -o
            } else {
                o
            }
        }
        None => {
            return Err(syntax(
                st,
                "missing UTC offset: append 'Z' for UTC or '+hh:mm'/'-hh:mm'",
            ))
        }
        Some(_) => return Err(syntax(st, format!("unexpected character at byte {p}"))),
    };
    if p != b.len() {
        return Err(syntax(st, format!("trailing characters from byte {p}")));
    }
    if !(1..=12).contains(&month) {
        return Err(range("month", month as f64, "1..=12"));
    }
    let dim = days_in_month(year, month);
    if day < 1 || day > dim {
        return Err(range(
            "day",
            day as f64,
            &format!("1..={dim} for {year:04}-{month:02}"),
        ));
    }
    if hour > 23 {
        return Err(range("hour", hour as f64, "0..=23"));
    }
    if minute > 59 {
        return Err(range("minute", minute as f64, "0..=59"));
    }
    if sec >= 60.0 {
        return Err(range(
            "second",
            sec,
            "0..<60 (leap seconds are not representable in Unix time)",
        ));
    }
    Ok(unix_from_civil(year, month, day, hour, minute, sec) - offset_s)
}

/// A span of days and hours in local standard time.
#[derive(Deserialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Period {
    pub year: i64,
    /// First day, "MM-DD".
    #[serde(default = "first_day")]
    pub start: String,
    /// Last day, "MM-DD", included.
    #[serde(default = "last_day")]
    pub end: String,
    /// Local hours [from, to): instants from `from`:00 up to but excluding `to`:00.
    #[serde(default = "all_day")]
    pub hours: [f64; 2],
    #[serde(default = "hourly")]
    pub step_minutes: f64,
    /// Where in each step the instant sits: 0 at its start, 30 at the middle of an hourly step.
    #[serde(default)]
    pub offset_minutes: f64,
}

fn first_day() -> String {
    "01-01".into()
}
fn last_day() -> String {
    "12-31".into()
}
fn all_day() -> [f64; 2] {
    [0.0, 24.0]
}
fn hourly() -> f64 {
    60.0
}

fn month_day(text: &str, year: i64) -> Result<i64, String> {
    let bad = || format!("`{text}` is not a date: write \"MM-DD\", e.g. \"06-21\"");
    let (m, d) = text.split_once('-').ok_or_else(bad)?;
    let (m, d): (u32, u32) = (m.parse().map_err(|_| bad())?, d.parse().map_err(|_| bad())?);
    if !(1..=12).contains(&m) || d < 1 || d > days_in_month(year, m) {
        return Err(format!("`{text}` is not a day of {year}"));
    }
    Ok(days_from_civil(year, m, d))
}

impl Period {
    /// How many instants the period has (at most `max_instants`), checking its fields.
    pub fn count(&self, max_instants: usize) -> Result<usize, String> {
        self.shape(max_instants)
            .map(|(per_day, days, _)| per_day * days)
    }

    /// The UTC instants of the period, for a site whose standard time is UTC + `utc_offset_h`;
    /// at most `max_instants` of them.
    pub fn instants(&self, utc_offset_h: f64, max_instants: usize) -> Result<Vec<f64>, String> {
        let (per_day, days, first) = self.shape(max_instants)?;
        let [from, _] = self.hours;
        let mut out = Vec::with_capacity(per_day * days);
        for day in first..first + days as i64 {
            let midnight_local = day as f64 * SECONDS_PER_DAY;
            for k in 0..per_day {
                let minutes = from * 60.0 + self.offset_minutes + k as f64 * self.step_minutes;
                out.push(midnight_local + minutes * 60.0 - utc_offset_h * 3600.0);
            }
        }
        Ok(out)
    }

    /// Instants per day, days, and the first day (days since 1970-01-01).
    fn shape(&self, max_instants: usize) -> Result<(usize, usize, i64), String> {
        if !(-2000..=6000).contains(&self.year) {
            return Err(format!(
                "year {} is outside -2000..6000, the range of the solar position algorithm",
                self.year
            ));
        }
        let (first, last) = (
            month_day(&self.start, self.year)?,
            month_day(&self.end, self.year)?,
        );
        if last < first {
            return Err(format!(
                "`end` {} is before `start` {}",
                self.end, self.start
            ));
        }
        let [from, to] = self.hours;
        if !(0.0..=24.0).contains(&from) || !(0.0..=24.0).contains(&to) || to <= from {
            return Err(format!(
                "`hours` [{from}, {to}] must satisfy 0 <= from < to <= 24"
            ));
        }
        if !(self.step_minutes.is_finite() && self.step_minutes >= 1.0 / 60.0) {
            return Err(format!(
                "`step_minutes` {} must be at least 1 s (1/60 min)",
                self.step_minutes
            ));
        }
        if !(0.0..self.step_minutes).contains(&self.offset_minutes) {
            return Err(format!(
                "`offset_minutes` {} must be in [0, step_minutes)",
                self.offset_minutes
            ));
        }
        let per_day = (((to - from) * 60.0 - self.offset_minutes) / self.step_minutes)
            .ceil()
            .max(0.0) as usize;
        let days = (last - first + 1) as usize;
        if per_day.saturating_mul(days) > max_instants {
            return Err(format!(
                "the period has {} instants, more than the limit {max_instants}; use a larger step",
                per_day * days
            ));
        }
        Ok((per_day, days, first))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_period_lists_local_standard_time_instants() {
        let p = Period {
            year: 2025,
            start: "06-21".into(),
            end: "06-22".into(),
            hours: [6.0, 12.0],
            step_minutes: 60.0,
            offset_minutes: 30.0,
        };
        let t = p.instants(1.0, 2_000_000).unwrap();
        assert_eq!(t.len(), 12);
        // 2025-06-21 06:30 at UTC+1 is 05:30Z; checked with `date -u -d 2025-06-21T05:30:00Z +%s`.
        assert_eq!(t[0], 1750483800.0);
        assert_eq!(t[6] - t[0], 86_400.0);
        assert!(Period {
            end: "02-30".into(),
            ..p.clone()
        }
        .instants(0.0, 2_000_000)
        .is_err());
        assert!(Period {
            hours: [12.0, 6.0],
            ..p.clone()
        }
        .instants(0.0, 2_000_000)
        .is_err());
        assert!(Period {
            step_minutes: 0.02,
            offset_minutes: 0.0,
            start: "01-01".into(),
            end: "12-31".into(),
            hours: [0.0, 24.0],
            ..p
        }
        .instants(0.0, 2_000_000)
        .unwrap_err()
        .contains("limit"));
    }

    #[test]
    fn weekdays_of_known_dates() {
        // 2000-01-01 was a Saturday, 2024-01-01 a Monday, 1582-10-15 (the first Gregorian day) a
        // Friday, 1969-12-31 a Wednesday (before the epoch: negative day numbers).
        assert_eq!(weekday(2000, 1, 1), 5);
        assert_eq!(weekday(2024, 1, 1), 0);
        assert_eq!(weekday(1582, 10, 15), 4);
        assert_eq!(weekday(1969, 12, 31), 2);
    }

    #[test]
    fn hinnant_reference_days() {
        // Known day numbers: 1970-01-01 = 0; 2000-03-01 = 11017 (Hinnant's paper example);
        // 2000-01-01 = 10957 (J2000 date, JD 2451544.5 - 2440587.5).
        assert_eq!(days_from_civil(1970, 1, 1), 0);
        assert_eq!(days_from_civil(2000, 1, 1), 10957);
        assert_eq!(days_from_civil(2000, 3, 1), 11017);
        // 1582-10-15 (first Gregorian day) is JD 2299160.5 -> days = 2299160.5 - 2440587.5.
        assert_eq!(days_from_civil(1582, 10, 15), 2_299_160 - 2_440_587);
        assert_eq!(days_from_civil(1969, 12, 31), -1);
    }

    #[test]
    fn civil_round_trip_wide_range() {
        // Round trip over ~±1.1 million days (about year -1000 .. 5000) in strides.
        let mut z = -1_100_000i64;
        while z < 1_100_000 {
            let (y, m, d) = civil_from_days(z);
            assert!((1..=12).contains(&m) && d >= 1 && d <= days_in_month(y, m));
            assert_eq!(days_from_civil(y, m, d), z, "z={z}");
            z += 37;
        }
    }

    #[test]
    fn leap_rules() {
        assert!(is_leap_year(2000) && is_leap_year(2024) && is_leap_year(1600));
        assert!(!is_leap_year(1900) && !is_leap_year(2100) && !is_leap_year(2023));
        assert_eq!(days_in_month(2024, 2), 29);
        assert_eq!(days_in_month(2023, 2), 28);
        assert_eq!(days_in_month(2023, 13), 0);
    }

    #[test]
    fn julian_day_reference() {
        // SPA test instant 2003-10-17T19:30:30Z has JD 2452930.312847 (Reda & Andreas 2004, A.5).
        let t = parse_iso8601("2003-10-17T19:30:30Z").unwrap();
        assert!((julian_day(t) - 2_452_930.312_847).abs() < 1e-6);
        // J2000.0 epoch 2000-01-01T12:00:00 is JD 2451545.0 (definition).
        assert_eq!(
            julian_day(unix_from_civil(2000, 1, 1, 12, 0, 0.0)),
            2_451_545.0
        );
    }

    #[test]
    fn parse_variants() {
        // 1 000 000 000 s is 2001-09-09T01:46:40Z (well-known Unix "billennium").
        assert_eq!(parse_iso8601("2001-09-09T01:46:40Z").unwrap(), 1e9);
        assert_eq!(parse_iso8601("2001-09-09 01:46:40Z").unwrap(), 1e9);
        assert_eq!(parse_iso8601("2001-09-09T03:46:40+02:00").unwrap(), 1e9);
        assert_eq!(parse_iso8601("2001-09-08T20:16:40-05:30").unwrap(), 1e9);
        assert_eq!(parse_iso8601("2001-09-08T20:16:40-0530").unwrap(), 1e9);
        assert_eq!(parse_iso8601("2001-09-09T01:46Z").unwrap(), 1e9 - 40.0);
        let f = parse_iso8601("2001-09-09T01:46:40.25Z").unwrap();
        assert!((f - (1e9 + 0.25)).abs() < 1e-6);
        // The SPA test: 12:30:30 local at UTC-7 equals 19:30:30Z.
        assert_eq!(
            parse_iso8601("2003-10-17 12:30:30-07:00").unwrap(),
            parse_iso8601("2003-10-17T19:30:30Z").unwrap()
        );
    }

    #[test]
    fn parse_rejects() {
        for bad in [
            "2003-13-01T00:00:00Z",
            "2003-02-29T00:00:00Z",
            "2003-01-01T24:00:00Z",
            "2003-01-01T00:60:00Z",
            "2003-01-01T00:00:60Z",
            "2003-01-01T00:00:00",
            "2003-01-01T00:00:00+19:00",
            "2003-1-01T00:00:00Z",
            "2003-01-01X00:00:00Z",
            "2003-01-01T00:00:00Zjunk",
            "",
        ] {
            assert!(parse_iso8601(bad).is_err(), "{bad} should fail");
        }
        let e = parse_iso8601("2003-02-30T00:00:00Z")
            .unwrap_err()
            .to_string();
        assert!(e.contains("day"), "{e}");
        let e = parse_iso8601("2003-01-01T00:00:00")
            .unwrap_err()
            .to_string();
        assert!(e.contains("offset"), "{e}");
    }

    #[test]
    fn format_round_trip() {
        assert_eq!(format_iso8601_utc(1e9), "2001-09-09T01:46:40Z");
        // the label is the instant itself, to the millisecond, not a rounded second
        assert_eq!(format_iso8601_utc(1e9 + 0.4), "2001-09-09T01:46:40.4Z");
        assert_eq!(format_iso8601_utc(1e9 + 0.6), "2001-09-09T01:46:40.6Z");
        assert_eq!(format_iso8601_utc(1e9 + 0.0004), "2001-09-09T01:46:40Z");
        assert_eq!(format_iso8601_utc(-1.0), "1969-12-31T23:59:59Z");
        assert_eq!(format_iso8601_utc(-0.25), "1969-12-31T23:59:59.75Z");
        assert_eq!(format_iso8601_utc(86_399.7), "1970-01-01T23:59:59.7Z");
        assert_eq!(format_iso8601_utc(86_399.999_6), "1970-01-02T00:00:00Z");
        assert_eq!(format_iso8601_utc(f64::NAN), "invalid");
        let t = parse_iso8601("1600-02-29T23:59:59Z").unwrap();
        assert_eq!(format_iso8601_utc(t), "1600-02-29T23:59:59Z");
        let (y, m, d, hh, mm, ss) = civil_from_unix(t + 0.5);
        assert_eq!((y, m, d, hh, mm), (1600, 2, 29, 23, 59));
        assert!((ss - 59.5).abs() < 1e-6);
    }

    #[test]
    fn expanded_years_round_trip() {
        for text in [
            "-0500-06-21T12:00:00Z",
            "+12000-01-01T00:00:00Z",
            "-0044-03-15T11:00:00Z",
        ] {
            let t = parse_iso8601(text).unwrap();
            assert_eq!(format_iso8601_utc(t), text);
        }
        // proleptic Gregorian: 2400 years are six 400-year cycles of 146,097 days
        let a = parse_iso8601("-0430-03-01T00:00:00Z").unwrap();
        let b = parse_iso8601("1970-03-01T00:00:00Z").unwrap();
        assert_eq!((b - a) / 86_400.0, 6.0 * 146_097.0);
        assert_eq!(
            parse_iso8601("0000-01-01T00:00:00Z").unwrap(),
            parse_iso8601("+0000-01-01T00:00:00Z").unwrap()
        );
        assert!(parse_iso8601("-05-01-01T00:00:00Z").is_err());
    }
}
