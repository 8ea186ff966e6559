//! Standard usage programs (internal gains schedules and set points) for [`crate::kernels::energy::simulate`].
//!
//! Internal gains per floor area = occupancy x profile + lighting x profile + equipment x profile (sensible heat only).
//! Hours are local clock hours 0..23 (value of hour `h` applies to the interval h..h+1).
//!
//! Sources and values (peak W/m2 of floor area):
//!
//! | program       | occupants                      | lighting | equipment | heat/cool set point | source |
//! |---------------|--------------------------------|----------|-----------|---------------------|--------|
//! | `office`      | 14 m2/P x 70 W/P = 5.0         | 15.9     | 7.0       | 20 / 26 °C          | SIA 2024:2015 room 3.1 "Einzel-, Gruppenbüro" standard occupancy (14 m2/P, 70 W/P) and equipment (7 W/m2); lighting 15.9 W/m2 and the hourly profiles as tabulated for "Single office" (DIN V 18599-10 basis) in RWTH-EBC TEASER `UseConditions.json` |
//! | `school`      | 2.5 m2/P x 70 W/P = 28.0       | 10.0     | 4.0       | 20 / 26 °C          | SIA 2024:2015 room 4.1 "Schulzimmer" (values as recalled, see below) |
//! | `sports_hall` | 20 m2/P x 100 W/P = 5.0        | 9.0      | 1.0       | 18 / 26 °C          | SIA 380/1:2016 standard use "Sportbauten" (20 m2/P, 100 W/P, 18 °C) and SIA 2024:2015 "Turnhalle" lighting/equipment (as recalled) |
//!
//! Set points: EN 16798-1:2019 Annex B default category II design values for offices/classrooms (heating 20 °C operative,
//! cooling 26 °C operative); applied here to the air temperature (see module docs). Sports hall heating 18 °C from
//! SIA 380/1 "Sportbauten". The school and sports-hall numbers were written down from the standards' tables from memory
//! in this session (the printed Merkblatt was not at hand): verify them against SIA 2024:2015 before relying on them;
//! the structure (peak x hourly fraction) does not change.
//!
//! Weekends: offices and schools unoccupied (equipment standby 10 % in offices), sports hall used by clubs
//! 09–18 at half occupancy. Holidays are not modelled.

use super::EnergyError;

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
                let dow = (first_weekday + h / 24) % 7;
                floor_area_m2 * self.gains_w_m2(h % 24, dow >= 5)
            })
            .collect())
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

/// Classroom (SIA 2024 4.1 "Schulzimmer").
pub fn school() -> UsageProgram {
    let mut occ = [0.0; 24];
    // Lessons 08-12 and 13-16, lunch break 12-13 at 20 %.
    occ[8..12].iter_mut().for_each(|v| *v = 1.0);
    occ[12] = 0.2;
    occ[13..16].iter_mut().for_each(|v| *v = 1.0);
    let mut light = [0.0; 24];
    light[8..16].iter_mut().for_each(|v| *v = 1.0);
    let mut eq = [0.05; 24];
    eq[8..16].iter_mut().for_each(|v| *v = 1.0);
    UsageProgram {
        name: "school",
        occupancy_w_m2: 70.0 / 2.5,
        lighting_w_m2: 10.0,
        equipment_w_m2: 4.0,
        weekday_occupancy: occ,
        weekday_lighting: light,
        weekday_equipment: eq,
        weekend_occupancy: ZERO,
        weekend_lighting: ZERO,
        weekend_equipment: [0.05; 24],
        heating_setpoint_c: 20.0,
        cooling_setpoint_c: 26.0,
        source: "SIA 2024:2015 4.1 Schulzimmer (2.5 m2/P, 70 W/P, 10 W/m2 light, 4 W/m2 equipment; to verify); EN 16798-1 cat. II 20/26 C",
    }
}

/// Sports hall (SIA 380/1 "Sportbauten", SIA 2024 "Turnhalle").
pub fn sports_hall() -> UsageProgram {
    // Weekdays: school sport 08-16 (full), clubs 17-22 (full), 16-17 changeover at 50 %.
    let mut occ = [0.0; 24];
    occ[8..16].iter_mut().for_each(|v| *v = 1.0);
    occ[16] = 0.5;
    occ[17..22].iter_mut().for_each(|v| *v = 1.0);
    let mut light = [0.0; 24];
    light[8..22].iter_mut().for_each(|v| *v = 1.0);
    let mut eq = [0.0; 24];
    eq[8..22].iter_mut().for_each(|v| *v = 1.0);
    let mut we_occ = [0.0; 24];
    we_occ[9..18].iter_mut().for_each(|v| *v = 0.5);
    let mut we_light = [0.0; 24];
    we_light[9..18].iter_mut().for_each(|v| *v = 1.0);
    UsageProgram {
        name: "sports_hall",
        occupancy_w_m2: 100.0 / 20.0,
        lighting_w_m2: 9.0,
        equipment_w_m2: 1.0,
        weekday_occupancy: occ,
        weekday_lighting: light,
        weekday_equipment: eq,
        weekend_occupancy: we_occ,
        weekend_lighting: we_light,
        weekend_equipment: we_light,
        heating_setpoint_c: 18.0,
        cooling_setpoint_c: 26.0,
        source: "SIA 380/1:2016 Sportbauten (20 m2/P, 100 W/P, 18 C); SIA 2024:2015 Turnhalle light 9 W/m2, equipment 1 W/m2 (to verify)",
    }
}
