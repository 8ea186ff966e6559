//! Choosing sun positions: by azimuth and altitude windows, months and hours of the local clock.

use crate::kernels::climate::time::civil_from_unix;

/// Which sun positions to keep. Empty `months` or `hours` keep all.
#[derive(Clone, Debug, PartialEq)]
pub struct SunSelection {
    /// Azimuth window, degrees clockwise from north, inclusive. `from > to` wraps through north
    /// (e.g. 300 to 60).
    pub azimuth_deg: (f64, f64),
    /// Altitude window above the horizon, degrees, inclusive.
    pub altitude_deg: (f64, f64),
    /// Months 1 to 12 on the local clock.
    pub months: Vec<u32>,
    /// Hours 0 to 23 on the local clock: an instant counts for the hour it falls in.
    pub hours: Vec<u32>,
    /// Local clock minus UTC, hours.
    pub utc_offset_h: f64,
}

impl SunSelection {
    /// Whether the position at `time_utc_s` (s since 1970) with this azimuth and altitude is kept.
    pub fn keeps(&self, time_utc_s: f64, azimuth_deg: f64, altitude_deg: f64) -> bool {
        let (a0, a1) = self.azimuth_deg;
        let az = azimuth_deg.rem_euclid(360.0);
        let (a0, a1) = (a0.rem_euclid(360.0), a1.rem_euclid(360.0));
        let in_azimuth = if self.azimuth_deg.1 - self.azimuth_deg.0 >= 360.0 {
            true
        } else if a0 <= a1 {
            (a0..=a1).contains(&az)
        } else {
            az >= a0 || az <= a1
        };
        if !in_azimuth || !(self.altitude_deg.0..=self.altitude_deg.1).contains(&altitude_deg) {
            return false;
        }
        let (_, month, _, hour, _, _) = civil_from_unix(time_utc_s + self.utc_offset_h * 3600.0);
        (self.months.is_empty() || self.months.contains(&month))
            && (self.hours.is_empty() || self.hours.contains(&hour))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::climate::time::unix_from_civil;

    fn all() -> SunSelection {
        SunSelection {
            azimuth_deg: (0.0, 360.0),
            altitude_deg: (-90.0, 90.0),
            months: vec![],
            hours: vec![],
            utc_offset_h: 0.0,
        }
    }

    #[test]
    fn windows_wrap_through_north_and_hours_follow_the_local_clock() {
        let t = unix_from_civil(2026, 6, 21, 5, 30, 0.0); // 06:30 at UTC+1
        assert!(all().keeps(t, 123.0, 10.0));
        let north = SunSelection {
            azimuth_deg: (300.0, 60.0),
            ..all()
        };
        assert!(north.keeps(t, 330.0, 10.0) && north.keeps(t, 30.0, 10.0));
        assert!(!north.keeps(t, 90.0, 10.0));
        let low = SunSelection {
            altitude_deg: (0.0, 20.0),
            ..all()
        };
        assert!(low.keeps(t, 90.0, 20.0) && !low.keeps(t, 90.0, 20.5));
        let morning = SunSelection {
            hours: vec![6],
            months: vec![6],
            utc_offset_h: 1.0,
            ..all()
        };
        assert!(morning.keeps(t, 60.0, 10.0));
        assert!(!SunSelection {
            utc_offset_h: 0.0,
            ..morning.clone()
        }
        .keeps(t, 60.0, 10.0));
        assert!(!SunSelection {
            months: vec![12],
            ..morning
        }
        .keeps(t, 60.0, 10.0));
    }
}
