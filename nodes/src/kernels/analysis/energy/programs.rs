//! Standard usage programs (internal gains schedules and set points) for [`crate::kernels::analysis::energy::simulate`].
//!
//! Internal gains per floor area = occupancy x profile + lighting x profile + equipment x profile (sensible heat only).
//! Hours are local clock hours 0..23 (value of hour `h` applies to the interval h..h+1).
//!
//! Sources and values (peak W/m2 of floor area):
//!
//! | program       | occupants                      | lighting | equipment | heat/cool set point | source |
//! |---------------|--------------------------------|----------|-----------|---------------------|--------|
//! | `office`      | 14 m2/P x 70 W/P = 5.0         | 15.9     | 7.0       | 20 / 26 °C          | SIA 2024:2015 room 3.1 "Einzel-, Gruppenbüro" standard occupancy (14 m2/P, 70 W/P) and equipment (7 W/m2); lighting 15.9 W/m2 and the hourly profiles of "Single office" (DIN V 18599-10) in RWTH-EBC TEASER `UseConditions.json` |
//! | `school`      | 3 m2/P x 70 W/P = 23.3         | 14.0     | 4.0       | 21 / 26 °C          | SIA 2024 room 4.1 "Schulzimmer" (persons 23.3 W/m2, lighting 14, equipment 4, heating 21 °C, cooling 26 °C); TEASER "Class room (school), group room (kindergarden)" (DIN V 18599-10: 1/3 P/m2 at 70 W, 14 W/m2, 4 W/m2) gives the same numbers and the hourly profiles |
//! | `sports_hall` | 20 m2/P x 120 W/P = 6.0        | 10.5     | 0.0       | 18 / 26 °C          | SIA 2024 room 11.1 "Turnhalle" (persons 6 W/m2, lighting 10.5 W/m2, no equipment, heating 18 °C; no cooling given, 26 °C as EN 16798-1 cat. II); TEASER "Gym (without spectator area)" (DIN V 18599-10: 1/20 P/m2 at 120 W, 10.5 W/m2, no machines) gives the same numbers and the hourly profile; SIA 380/1 "Sportbauten" also heats to 18 °C |
//!
//! Where the values were read: SIA 2024 room data as tabulated in `architecture-building-systems/hive`
//! (`201008_SIA2024_Raumdaten_Standardwert.json`) and City Energy Analyst's Swiss use types (SCHOOL: 3 m2/P, 70 W/P,
//! 4 W/m2, 14 W/m2, 21 °C); TEASER `UseConditions.json` (commit 03640a07). The printed SIA sheets were not at hand;
//! three independent tabulations agree. TEASER lighting profiles run 06:00-18:00 at full power (no daylight dimming),
//! more full-load hours than SIA 2024's lighting (1180 h/a for a classroom).
//!
//! Set points: EN 16798-1:2019 Annex B category II (20 °C heating, 26 °C cooling) for offices, SIA 2024 for the
//! classroom (21 °C) and the sports hall (18 °C). They are informative: the Energy node's own
//! `heating_setpoint_c` / `cooling_setpoint_c` params apply (see its docs).
//!
//! Weekends: offices and schools unoccupied (equipment standby 10 %, TEASER's night value); the sports hall uses
//! TEASER's daily occupancy profile every day (clubs at weekends), with the lights on whenever it is occupied
//! (TEASER's gym lighting stops at 18:00 while its occupancy runs to 23:00). Holidays are not modelled.

use super::EnergyError;
use crate::kernels::climate::time::weekday;

/// A usage program: peak gains (W/m2) with weekday/weekend hourly fractions (0..1) and set points (°C).
#[derive(Debug, Clone, PartialEq)]
pub struct UsageProgram {
    pub name: &'static str,
    pub occupancy_w_m2: f64,
    pub lighting_w_m2: f64,
    pub equipment_w_m2: f64,
    pub weekday_occupancy: [f64; 24],
    pub weekday_lighting: [f64; 24],
    pub weekday_equipment: [f64; 24],
    pub weekend_occupancy: [f64; 24],
    pub weekend_lighting: [f64; 24],
    pub weekend_equipment: [f64; 24],
    pub heating_setpoint_c: f64,
    pub cooling_setpoint_c: f64,
    pub source: &'static str,
}

/// A program given by the user (the Energy node's `custom_program`): peak sensible gains, W/m2
/// of floor, with their hourly fractions on weekdays and at weekends.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CustomProgram {
    #[serde(default)]
    pub occupancy_w_m2: f64,
    #[serde(default)]
    pub lighting_w_m2: f64,
    #[serde(default)]
    pub equipment_w_m2: f64,
    pub weekday: DayProfiles,
    /// Saturday and Sunday; the weekdays' when absent.
    #[serde(default)]
    pub weekend: Option<DayProfiles>,
}

/// One kind of day's hourly fractions (0 to 1) of each gain, hour 0 the clock's 00:00 to 01:00.
/// A gain whose peak is 0 needs no profile.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DayProfiles {
    #[serde(default)]
    pub occupancy: Option<Vec<f64>>,
    #[serde(default)]
    pub lighting: Option<Vec<f64>>,
    #[serde(default)]
    pub equipment: Option<Vec<f64>>,
}

/// A peak gain above this, W/m2 of floor, is taken for a unit slip (a crowded sports floor is
/// about 30 W/m2 of people; a data hall's equipment a few hundred).
const MAX_PEAK_GAIN_W_M2: f64 = 1000.0;

impl CustomProgram {
    /// The program as a [`UsageProgram`], checked: peaks finite within 0 to 1000 W/m2, each
    /// profile 24 fractions within 0 to 1, a profile wherever its peak is above 0. The set points
    /// are the Energy node's own (a custom program carries none).
    pub fn usage(
        &self,
        heating_setpoint_c: f64,
        cooling_setpoint_c: f64,
    ) -> Result<UsageProgram, EnergyError> {
        let peaks = [
            ("custom_program.occupancy_w_m2", self.occupancy_w_m2),
            ("custom_program.lighting_w_m2", self.lighting_w_m2),
            ("custom_program.equipment_w_m2", self.equipment_w_m2),
        ];
        for (name, v) in peaks {
            if !(v.is_finite() && (0.0..=MAX_PEAK_GAIN_W_M2).contains(&v)) {
                return Err(EnergyError::InvalidParameter {
                    name,
                    value: v,
                    expected: "must be a peak gain in W/m2 of floor within 0 to 1000",
                });
            }
        }
        let weekend = self.weekend.as_ref().unwrap_or(&self.weekday);
        let profile = |given: &Option<Vec<f64>>, peak: f64, name: &'static str| {
            let Some(v) = given else {
                return if peak > 0.0 {
                    Err(EnergyError::InvalidParameter {
                        name,
                        value: peak,
                        expected: "is missing: give 24 hourly fractions (0 to 1) for a gain whose peak is above 0",
                    })
                } else {
                    Ok([0.0; 24])
                };
            };
            if v.len() != 24 {
                return Err(EnergyError::InvalidParameter {
                    name,
                    value: v.len() as f64,
                    expected: "must have 24 hourly fractions, 00:00 to 23:00",
                });
            }
            let mut out = [0.0; 24];
            for (h, &f) in v.iter().enumerate() {
                if !(f.is_finite() && (0.0..=1.0).contains(&f)) {
                    return Err(EnergyError::InvalidHourlyValue {
                        name,
                        index: h,
                        value: f,
                        expected: "must be a fraction of the peak within 0 to 1",
                    });
                }
                out[h] = f;
            }
            Ok(out)
        };
        // One kind of day's occupancy, lighting and equipment, each fault named by its place.
        let day =
            |p: &DayProfiles, names: [&'static str; 3]| -> Result<[[f64; 24]; 3], EnergyError> {
                Ok([
                    profile(&p.occupancy, self.occupancy_w_m2, names[0])?,
                    profile(&p.lighting, self.lighting_w_m2, names[1])?,
                    profile(&p.equipment, self.equipment_w_m2, names[2])?,
                ])
            };
        let [weekday_occupancy, weekday_lighting, weekday_equipment] = day(
            &self.weekday,
            [
                "custom_program.weekday.occupancy",
                "custom_program.weekday.lighting",
                "custom_program.weekday.equipment",
            ],
        )?;
        let [weekend_occupancy, weekend_lighting, weekend_equipment] = day(
            weekend,
            [
                "custom_program.weekend.occupancy",
                "custom_program.weekend.lighting",
                "custom_program.weekend.equipment",
            ],
        )?;
        Ok(UsageProgram {
            name: "custom",
            occupancy_w_m2: self.occupancy_w_m2,
            lighting_w_m2: self.lighting_w_m2,
            equipment_w_m2: self.equipment_w_m2,
            weekday_occupancy,
            weekday_lighting,
            weekday_equipment,
            weekend_occupancy,
            weekend_lighting,
            weekend_equipment,
            heating_setpoint_c,
            cooling_setpoint_c,
            source: "the Energy node's custom_program",
        })
    }
}

/// Day of week of the first hour (0 = Monday ... 6 = Sunday).
pub type Weekday = usize;

impl UsageProgram {
    /// Internal gains of one hour-of-day, W/m2.
    pub fn gains_w_m2(&self, hour_of_day: usize, weekend: bool) -> f64 {
        let h = hour_of_day % 24;
        if weekend {
            self.occupancy_w_m2 * self.weekend_occupancy[h]
                + self.lighting_w_m2 * self.weekend_lighting[h]
                + self.equipment_w_m2 * self.weekend_equipment[h]
        } else {
            self.occupancy_w_m2 * self.weekday_occupancy[h]
                + self.lighting_w_m2 * self.weekday_lighting[h]
                + self.equipment_w_m2 * self.weekday_equipment[h]
        }
    }

    /// Hourly internal gains in W for `n_hours` hours starting at 00:00 of day-of-week `first_weekday`
    /// (0 = Monday); Saturday and Sunday use the weekend profile.
    pub fn hourly_internal_gains_w(
        &self,
        floor_area_m2: f64,
        n_hours: usize,
        first_weekday: Weekday,
    ) -> Result<Vec<f64>, EnergyError> {
        let calendar = Calendar {
            first_weekday,
            leap_day_left_out_at_hour: None,
        };
        self.hourly_internal_gains_on_w(floor_area_m2, n_hours, &calendar)
    }

    /// Hourly internal gains in W for `n_hours` hours on the days of week of `calendar`.
    pub fn hourly_internal_gains_on_w(
        &self,
        floor_area_m2: f64,
        n_hours: usize,
        calendar: &Calendar,
    ) -> Result<Vec<f64>, EnergyError> {
        let first_weekday = calendar.first_weekday;
        if !floor_area_m2.is_finite() || floor_area_m2 <= 0.0 {
            return Err(EnergyError::InvalidParameter {
                name: "floor_area_m2",
                value: floor_area_m2,
                expected: "must be finite and > 0",
            });
        }
        if first_weekday > 6 {
            return Err(EnergyError::InvalidParameter {
                name: "first_weekday",
                value: first_weekday as f64,
                expected: "must be 0 (Monday) ..= 6 (Sunday)",
            });
        }
        Ok((0..n_hours)
            .map(|h| {
                let dow = calendar.weekday_of_hour(h);
                floor_area_m2 * self.gains_w_m2(h % 24, dow >= 5)
            })
            .collect())
    }
}

/// The days of week of a year of hourly weather, 00:00 of its first day onwards.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Calendar {
    /// Day of week of the first hour (0 = Monday).
    pub first_weekday: Weekday,
    /// The hour of 1 March 00:00 when the rows go from 28 February to 1 March of the same leap
    /// year (the Weather node left 29 February out): from there on the day of week is one more
    /// than the count of days says.
    pub leap_day_left_out_at_hour: Option<usize>,
}

impl Calendar {
    /// The calendar of hourly rows dated `year`, `month`, `day` (one entry per hour). The day of
    /// week comes from the first row's date; a typical year whose months come from different
    /// years counts its days on without a gap.
    pub fn of(year: &[i32], month: &[u8], day: &[u8]) -> Calendar {
        let first_weekday = match (year.first(), month.first(), day.first()) {
            (Some(&y), Some(&m), Some(&d)) => weekday(y as i64, m as u32, d as u32),
            _ => 0,
        };
        let leap = |y: i32| y % 4 == 0 && (y % 100 != 0 || y % 400 == 0);
        let n = year.len().min(month.len()).min(day.len());
        let leap_day_left_out_at_hour = (1..n).find(|&h| {
            (month[h - 1], day[h - 1], month[h], day[h]) == (2, 28, 3, 1)
                && year[h] == year[h - 1]
                && leap(year[h])
        });
        Calendar {
            first_weekday,
            leap_day_left_out_at_hour,
        }
    }

    /// Day of week of hour `h` (0 = Monday).
    pub fn weekday_of_hour(&self, h: usize) -> Weekday {
        let skipped = self.leap_day_left_out_at_hour.is_some_and(|at| h >= at);
        (self.first_weekday + h / 24 + usize::from(skipped)) % 7
    }
}

const ZERO: [f64; 24] = [0.0; 24];

/// Office (SIA 2024 3.1 / TEASER "Single office" profiles).
pub fn office() -> UsageProgram {
    // TEASER UseConditions.json "Single office": persons_profile, machines_profile, lighting_profile.
    let occ = [
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2, 0.4, 0.6, 0.8, 0.8, 0.4, 0.6, 0.8, 0.8, 0.4, 0.2,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ];
    let eq = [
        0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.2, 0.4, 0.6, 0.8, 0.8, 0.4, 0.6, 0.8, 0.8, 0.4, 0.2,
        0.1, 0.1, 0.1, 0.1, 0.1, 0.1,
    ];
    let mut light = [0.0; 24];
    light[6..18].iter_mut().for_each(|v| *v = 1.0);
    UsageProgram {
        name: "office",
        occupancy_w_m2: 70.0 / 14.0,
        lighting_w_m2: 15.9,
        equipment_w_m2: 7.0,
        weekday_occupancy: occ,
        weekday_lighting: light,
        weekday_equipment: eq,
        weekend_occupancy: ZERO,
        weekend_lighting: ZERO,
        weekend_equipment: [0.1; 24],
        heating_setpoint_c: 20.0,
        cooling_setpoint_c: 26.0,
        source: "SIA 2024:2015 3.1 (14 m2/P, 70 W/P, 7 W/m2); TEASER UseConditions 'Single office' (15.9 W/m2 light, profiles); EN 16798-1 cat. II 20/26 C",
    }
}

/// Classroom (SIA 2024 4.1 "Schulzimmer"; TEASER "Class room" profiles).
pub fn school() -> UsageProgram {
    // TEASER UseConditions.json "Class room (school), group room (kindergarden)".
    let occ = [
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2, 0.4, 0.8, 0.8, 0.4, 0.2, 0.4, 0.8, 0.8, 0.2, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ];
    let eq = [
        0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.2, 0.4, 0.8, 0.8, 0.4, 0.2, 0.4, 0.8, 0.8, 0.2, 0.1,
        0.1, 0.1, 0.1, 0.1, 0.1, 0.1,
    ];
    let mut light = [0.0; 24];
    light[6..18].iter_mut().for_each(|v| *v = 1.0);
    UsageProgram {
        name: "school",
        occupancy_w_m2: 70.0 / 3.0,
        lighting_w_m2: 14.0,
        equipment_w_m2: 4.0,
        weekday_occupancy: occ,
        weekday_lighting: light,
        weekday_equipment: eq,
        weekend_occupancy: ZERO,
        weekend_lighting: ZERO,
        weekend_equipment: [0.1; 24],
        heating_setpoint_c: 21.0,
        cooling_setpoint_c: 26.0,
        source: "SIA 2024 4.1 Schulzimmer (23.3 W/m2 persons, 14 W/m2 light, 4 W/m2 equipment, 21/26 C); TEASER 'Class room' profiles (DIN V 18599-10)",
    }
}

/// Sports hall (SIA 2024 11.1 "Turnhalle"; TEASER "Gym (without spectator area)" profile).
pub fn sports_hall() -> UsageProgram {
    // TEASER UseConditions.json "Gym (without spectator area)": one daily profile, every day.
    let occ = [
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.4, 0.8, 1.0, 1.0, 0.8, 0.0, 0.8, 1.0, 1.0, 0.8, 0.5,
        0.8, 0.8, 0.8, 0.5, 0.5, 0.0,
    ];
    // Lights on whenever the hall is in use (TEASER's lighting profile stops at 18:00 although
    // its occupancy runs to 23:00; an evening sports hall is lit).
    let light = occ.map(|o| if o > 0.0 { 1.0 } else { 0.0 });
    UsageProgram {
        name: "sports_hall",
        occupancy_w_m2: 120.0 / 20.0,
        lighting_w_m2: 10.5,
        equipment_w_m2: 0.0,
        weekday_occupancy: occ,
        weekday_lighting: light,
        weekday_equipment: ZERO,
        weekend_occupancy: occ,
        weekend_lighting: light,
        weekend_equipment: ZERO,
        heating_setpoint_c: 18.0,
        cooling_setpoint_c: 26.0,
        source: "SIA 2024 11.1 Turnhalle (6 W/m2 persons, 10.5 W/m2 light, no equipment, 18 C); TEASER 'Gym (without spectator area)' occupancy profile (DIN V 18599-10), every day; lights on while occupied",
    }
}
