//! The hall under a shell as one ISO 13790 zone: its enclosure (floor, volume, roof, curtain
//! walls), its solar heat flows (glazing, roof and walls, ISO 13790 11.3 and 11.4), its internal
//! gains, and the year's hourly simulation.

use thiserror::Error;

use super::ground::{slab_u_value, GroundSlab};
use super::programs::UsageProgram;
use super::{
    opaque_solar_gains_w, simulate, solar_gains_from_irradiance, EnergyError, GlazedFacade,
    GroundCoupling, MassClass, OpaqueElement, OpaqueSolar, SimOptions, SimResult, SolarInput, Zone,
    F_W_NON_SCATTERING,
};
use crate::kernels::analysis::enclosure::{
    enclosure, plan_outline, vertical_irradiance_isotropic, Enclosure,
};
use crate::kernels::climate::epw::{EpwError, Timestamps, Weather};
use crate::kernels::climate::sky::{WeatherSky, WeatherSkyError};
use crate::kernels::climate::time::weekday;
use crate::kernels::geometry::mesh::Mesh;

/// Hemispherical emissivity of uncoated soda-lime glass (EN 673).
pub const GLASS_EMISSIVITY: f64 = 0.837;

/// ISO 13790 11.4.6 form factor to the sky of a vertical element.
const VERTICAL_SKY_FORM_FACTOR: f64 = 0.5;

/// The ground floor's temperature adjustment factor b (ISO 13790 8.3, ground-coupled).
pub const FLOOR_B_FACTOR: f64 = 0.5;

/// What the hall is built of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Construction {
    pub roof_u_w_m2k: f64,
    pub roof_absorptance: f64,
    /// Long-wave emissivity of the roof's and the opaque walls' outer surfaces.
    pub opaque_emissivity: f64,
    /// Glazed share of the curtain walls.
    pub glazing_fraction: f64,
    pub glazing_u_w_m2k: f64,
    /// Total solar energy transmittance g of the glazing.
    pub glazing_g: f64,
    /// U of the curtain walls' opaque part.
    pub wall_u_w_m2k: f64,
    /// Solar absorptance of the curtain walls' opaque part.
    pub wall_absorptance: f64,
    /// Ground floor U with ISO 13790's b = 0.5 to the outdoor air; 0 is an adiabatic floor.
    /// Ignored when `ground_slab` is given.
    pub floor_u_w_m2k: f64,
    /// A slab on the ground by ISO 13370 (U from the floor's size, the ground and the slab's
    /// resistance; to the annual mean outdoor temperature).
    pub ground_slab: Option<GroundSlab>,
}

/// Which of heating and cooling the hall has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Conditioning {
    /// Heated to the heating and cooled to the cooling set point.
    HeatingAndCooling,
    /// Heated only: above the heating set point it floats.
    HeatingOnly,
    /// Neither (free-running): the temperatures float and the set points only bound the
    /// hours counted as too cold or too warm.
    Unconditioned,
}

/// How the hall is used and conditioned.
#[derive(Debug, Clone)]
pub struct Operation {
    pub program: UsageProgram,
    pub infiltration_ach: f64,
    pub ventilation_ach: f64,
    pub heat_recovery: f64,
    pub mass_class: MassClass,
    pub heating_setpoint_c: f64,
    pub cooling_setpoint_c: f64,
    pub conditioning: Conditioning,
}

/// The climate the hall stands in.
#[derive(Debug, Clone, Copy)]
pub struct Climate<'a> {
    pub weather: &'a Weather,
    pub timestamps: Timestamps,
    /// Mean difference between the outdoor air and the sky temperature (ISO 13790 11.4.6).
    pub sky_temperature_difference_k: f64,
    /// Ground albedo for the walls' isotropic transposition (when `wall_irradiance_w_m2` is none).
    pub ground_reflectance: f64,
    /// Hourly area-weighted irradiance on the curtain walls, shaded (from a radiation analysis);
    /// none: each wall unshaded under an isotropic sky.
    pub wall_irradiance_w_m2: Option<&'a [f64]>,
    /// Hourly area-weighted irradiance on the roof; none: the global horizontal irradiation.
    pub roof_irradiance_w_m2: Option<&'a [f64]>,
}

/// Everything the hall's energy balance needs.
#[derive(Debug, Clone)]
pub struct HallInputs<'a> {
    /// The standing shell.
    pub shell: &'a Mesh,
    /// The ground plane the shell stands on, m.
    pub ground_z_m: f64,
    pub construction: Construction,
    pub operation: Operation,
    pub climate: Climate<'a>,
}

/// The hall's year.
#[derive(Debug, Clone)]
pub struct HallEnergy {
    pub simulation: SimResult,
    pub enclosure: Enclosure,
    pub glazing_area_m2: f64,
    /// Annual solar heat gain through the glazing.
    pub glazing_solar_kwh: f64,
    /// Annual net solar heat flow through the roof (absorbed minus radiated to the sky).
    pub roof_solar_kwh: f64,
    /// Annual net flow through the walls besides the transmitted solar.
    pub wall_solar_kwh: f64,
    /// The ground floor's U (ISO 13370 for a slab, else as given), W/m2K.
    pub floor_u_w_m2k: f64,
    /// Hours whose operative temperature is outside the set points.
    pub comfort: Comfort,
}

/// How long and how far the operative temperature (ISO 13790 C.12) leaves the set points: what
/// an unconditioned or partly conditioned hall can report in place of energy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comfort {
    pub hours_below_heating_setpoint: f64,
    pub hours_above_cooling_setpoint: f64,
    /// Sum over the hours of the degrees below the heating set point, K h.
    pub degree_hours_below_k_h: f64,
    /// Sum over the hours of the degrees above the cooling set point, K h.
    pub degree_hours_above_k_h: f64,
}

impl Comfort {
    pub fn of(operative_c: &[f64], heating_c: f64, cooling_c: f64) -> Comfort {
        let mut c = Comfort {
            hours_below_heating_setpoint: 0.0,
            hours_above_cooling_setpoint: 0.0,
            degree_hours_below_k_h: 0.0,
            degree_hours_above_k_h: 0.0,
        };
        for &t in operative_c {
            if t < heating_c {
                c.hours_below_heating_setpoint += 1.0;
                c.degree_hours_below_k_h += heating_c - t;
            } else if t > cooling_c {
                c.hours_above_cooling_setpoint += 1.0;
                c.degree_hours_above_k_h += t - cooling_c;
            }
        }
        c
    }
}

/// What is wrong with the inputs, by the input it concerns.
#[derive(Debug, Error)]
pub enum HallError {
    #[error("{0}")]
    Weather(String),
    #[error("encloses no finite volume: link the standing (inverted) shell, above its supports")]
    NoVolume,
    #[error("{0}")]
    WallIrradiance(String),
    #[error("{0}")]
    RoofIrradiance(String),
    #[error(transparent)]
    Model(#[from] EnergyError),
}

impl From<EpwError> for HallError {
    fn from(e: EpwError) -> Self {
        HallError::Weather(e.to_string())
    }
}

impl From<WeatherSkyError> for HallError {
    fn from(e: WeatherSkyError) -> Self {
        HallError::Weather(e.to_string())
    }
}

/// The space under the shell, refused when it encloses no finite volume.
pub fn hall_enclosure(input: &HallInputs) -> Result<Enclosure, HallError> {
    let space = enclosure(input.shell, input.ground_z_m);
    let finite = space.floor_area_m2.is_finite()
        && space.volume_m3.is_finite()
        && space.roof_area_m2.is_finite();
    if !finite || space.floor_area_m2 <= 0.0 || space.volume_m3 <= 0.0 {
        return Err(HallError::NoVolume);
    }
    Ok(space)
}

/// How the ground floor loses heat, as both engines model it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FloorLoss {
    /// No loss (`floor_u_w_m2k` 0).
    Adiabatic,
    /// `u_w_m2k` with ISO 13790's b = 0.5 to the outdoor air.
    HalfToOutdoor { u_w_m2k: f64 },
    /// A slab on the ground (ISO 13370 U) to the ground at `temperature_c`, the weather's annual
    /// mean.
    Ground { u_w_m2k: f64, temperature_c: f64 },
}

/// The floor's loss from the construction, the shell's plan and the outdoor temperatures.
pub fn floor_loss(
    c: &Construction,
    shell: &Mesh,
    floor_area_m2: f64,
    outdoor_c: &[f64],
) -> Result<FloorLoss, EnergyError> {
    Ok(match &c.ground_slab {
        Some(slab) => {
            let perimeter = {
                let o = plan_outline(shell);
                (0..o.len())
                    .map(|i| {
                        let (a, b) = (o[i], o[(i + 1) % o.len()]);
                        (b[0] - a[0]).hypot(b[1] - a[1])
                    })
                    .sum::<f64>()
            };
            FloorLoss::Ground {
                u_w_m2k: slab_u_value(slab, floor_area_m2, perimeter)?,
                temperature_c: outdoor_c.iter().sum::<f64>() / outdoor_c.len() as f64,
            }
        }
        None if c.floor_u_w_m2k > 0.0 => FloorLoss::HalfToOutdoor {
            u_w_m2k: c.floor_u_w_m2k,
        },
        None => FloorLoss::Adiabatic,
    })
}

/// An hourly series given for `what`, one value per weather hour.
fn hourly(
    series: &[f64],
    hours: usize,
    what: fn(String) -> HallError,
) -> Result<&[f64], HallError> {
    if series.len() != hours {
        return Err(what(format!(
            "has {} hours but the weather has {hours}: link a Radiation node that reads the same weather file",
            series.len()
        )));
    }
    Ok(series)
}

/// The hall's annual heating and cooling by the ISO 13790 simple hourly method.
pub fn hall_energy(input: &HallInputs) -> Result<HallEnergy, HallError> {
    let (c, op, climate) = (&input.construction, &input.operation, &input.climate);
    let w = climate.weather;
    let r = &w.records;
    let temperature = r.dry_bulb_c.require("dry bulb temperature")?;
    let dni = r.direct_normal_wh_m2.require("direct normal irradiation")?;
    let dhi = r
        .diffuse_horizontal_wh_m2
        .require("diffuse horizontal irradiation")?;
    let ghi = r
        .global_horizontal_wh_m2
        .require("global horizontal irradiation")?;
    if w.records_per_hour != 1 {
        return Err(HallError::Weather(
            "the 5R1C model steps hourly: give an hourly weather file".into(),
        ));
    }
    let n = temperature.len();

    let space = hall_enclosure(input)?;
    let wall_area = space.wall_area_m2();
    let mut other_opaque = vec![OpaqueElement {
        area_m2: wall_area * (1.0 - c.glazing_fraction),
        u_w_m2k: c.wall_u_w_m2k,
        b_factor: 1.0,
    }];
    let floor = floor_loss(c, input.shell, space.floor_area_m2, temperature)?;
    let mut ground = None;
    let floor_u_w_m2k = match floor {
        FloorLoss::Ground {
            u_w_m2k,
            temperature_c,
        } => {
            other_opaque.push(OpaqueElement {
                area_m2: space.floor_area_m2,
                u_w_m2k,
                b_factor: 1.0,
            });
            ground = Some(GroundCoupling {
                h_g_w_k: u_w_m2k * space.floor_area_m2,
                temperature_c,
            });
            u_w_m2k
        }
        FloorLoss::HalfToOutdoor { u_w_m2k } => {
            other_opaque.push(OpaqueElement {
                area_m2: space.floor_area_m2,
                u_w_m2k,
                b_factor: FLOOR_B_FACTOR,
            });
            u_w_m2k
        }
        FloorLoss::Adiabatic => 0.0,
    };
    let (max_heating_w, max_cooling_w) = match op.conditioning {
        Conditioning::HeatingAndCooling => (f64::INFINITY, f64::INFINITY),
        Conditioning::HeatingOnly => (f64::INFINITY, 0.0),
        Conditioning::Unconditioned => (0.0, 0.0),
    };
    let zone = Zone {
        floor_area_m2: space.floor_area_m2,
        volume_m3: space.volume_m3,
        roof_area_m2: space.roof_area_m2,
        roof_u_w_m2k: c.roof_u_w_m2k,
        glazing_area_m2: wall_area * c.glazing_fraction,
        glazing_u_w_m2k: c.glazing_u_w_m2k,
        glazing_g_value: c.glazing_g,
        other_opaque,
        infiltration_ach: op.infiltration_ach,
        ventilation_ach: op.ventilation_ach,
        heat_recovery_efficiency: op.heat_recovery,
        mass_class: op.mass_class,
        total_internal_area_m2: None,
        heating_setpoint_c: op.heating_setpoint_c,
        cooling_setpoint_c: op.cooling_setpoint_c,
        max_heating_w,
        max_cooling_w,
    };

    // Given: one mean irradiance over all the glazing; else one series per wall, unshaded.
    let (areas, irradiance): (Vec<f64>, Vec<Vec<f64>>) = match climate.wall_irradiance_w_m2 {
        Some(series) => (
            vec![wall_area],
            vec![hourly(series, n, HallError::WallIrradiance)?.to_vec()],
        ),
        None => {
            // The sun at each hour's middle, at the weather file's location.
            let sun = WeatherSky::from_weather(w, climate.timestamps)?.sun_dirs;
            let rho = climate.ground_reflectance;
            space
                .walls
                .iter()
                .map(|wall| {
                    let series = (0..n)
                        .map(|h| {
                            vertical_irradiance_isotropic(
                                wall.normal,
                                sun[h],
                                dni[h],
                                dhi[h],
                                ghi[h],
                                rho,
                            )
                        })
                        .collect();
                    (wall.area_m2, series)
                })
                .unzip()
        }
    };
    let facades: Vec<GlazedFacade> = areas
        .iter()
        .zip(&irradiance)
        .map(|(area, i)| GlazedFacade {
            irradiance_w_m2: i,
            glazing_area_m2: area * c.glazing_fraction,
        })
        .collect();

    let first_weekday = weekday(r.year[0] as i64, r.month[0] as u32, r.day[0] as u32);
    let gains = op
        .program
        .hourly_internal_gains_w(space.floor_area_m2, n, first_weekday)?;
    let glazing_solar =
        solar_gains_from_irradiance(&facades, zone.glazing_g_value, F_W_NON_SCATTERING, n)?;
    let roof_irradiance = match climate.roof_irradiance_w_m2 {
        Some(series) => hourly(series, n, HallError::RoofIrradiance)?,
        None => ghi,
    };
    let roof_solar = opaque_solar_gains_w(
        &OpaqueSolar {
            area_m2: space.roof_area_m2,
            u_w_m2k: zone.roof_u_w_m2k,
            absorptance: c.roof_absorptance,
            emissivity: c.opaque_emissivity,
            sky_form_factor: space.roof_sky_form_factor,
            sky_temperature_difference_k: climate.sky_temperature_difference_k,
        },
        roof_irradiance,
    )
    .map_err(|e| HallError::RoofIrradiance(e.to_string()))?;
    // The curtain walls (ISO 13790 11.4.6, F_r 0.5 for vertical elements): the glazing's and the
    // opaque part's long-wave loss to the sky, and the solar the opaque part absorbs, on the
    // walls' area-weighted mean irradiance.
    let total_area: f64 = areas.iter().sum();
    let wall_mean: Vec<f64> = (0..n)
        .map(|h| {
            let s: f64 = areas.iter().zip(&irradiance).map(|(a, i)| a * i[h]).sum();
            if total_area > 0.0 {
                s / total_area
            } else {
                0.0
            }
        })
        .collect();
    let wall_flow = |area_m2, u_w_m2k, absorptance, emissivity| {
        opaque_solar_gains_w(
            &OpaqueSolar {
                area_m2,
                u_w_m2k,
                absorptance,
                emissivity,
                sky_form_factor: VERTICAL_SKY_FORM_FACTOR,
                sky_temperature_difference_k: climate.sky_temperature_difference_k,
            },
            &wall_mean,
        )
        .map_err(|e| HallError::WallIrradiance(e.to_string()))
    };
    let glass_sky = wall_flow(
        zone.glazing_area_m2,
        zone.glazing_u_w_m2k,
        0.0,
        GLASS_EMISSIVITY,
    )?;
    let opaque_wall = wall_flow(
        total_area * (1.0 - c.glazing_fraction),
        c.wall_u_w_m2k,
        c.wall_absorptance,
        c.opaque_emissivity,
    )?;
    let wall_solar: Vec<f64> = glass_sky
        .iter()
        .zip(&opaque_wall)
        .map(|(a, b)| a + b)
        .collect();
    let solar: Vec<f64> = (0..n)
        .map(|h| glazing_solar[h] + roof_solar[h] + wall_solar[h])
        .collect();
    let simulation = simulate(
        &zone,
        temperature,
        SolarInput::GainsW(&solar),
        &gains,
        &SimOptions {
            ground,
            ..SimOptions::default()
        },
    )?;
    let kwh = |series: &[f64]| series.iter().sum::<f64>() / 1000.0;
    Ok(HallEnergy {
        glazing_area_m2: zone.glazing_area_m2,
        glazing_solar_kwh: kwh(&glazing_solar),
        roof_solar_kwh: kwh(&roof_solar),
        wall_solar_kwh: kwh(&wall_solar),
        floor_u_w_m2k,
        comfort: Comfort::of(
            &simulation.operative_temperature_c,
            op.heating_setpoint_c,
            op.cooling_setpoint_c,
        ),
        simulation,
        enclosure: space,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::analysis::energy::programs::sports_hall;
    use crate::kernels::test_support::{shipped_weather, tent};

    fn inputs<'a>(shell: &'a Mesh, weather: &'a Weather) -> HallInputs<'a> {
        HallInputs {
            shell,
            ground_z_m: 0.0,
            construction: Construction {
                roof_u_w_m2k: 0.66,
                roof_absorptance: 0.6,
                opaque_emissivity: 0.9,
                glazing_fraction: 0.8,
                glazing_u_w_m2k: 5.8,
                glazing_g: 0.85,
                wall_u_w_m2k: 0.5,
                wall_absorptance: 0.6,
                floor_u_w_m2k: 0.0,
                ground_slab: None,
            },
            operation: Operation {
                program: sports_hall(),
                infiltration_ach: 0.5,
                ventilation_ach: 0.0,
                heat_recovery: 0.0,
                mass_class: MassClass::Medium,
                heating_setpoint_c: 18.0,
                cooling_setpoint_c: 26.0,
                conditioning: Conditioning::HeatingAndCooling,
            },
            climate: Climate {
                weather,
                timestamps: Timestamps::Utc,
                sky_temperature_difference_k: 11.0,
                ground_reflectance: 0.2,
                wall_irradiance_w_m2: None,
                roof_irradiance_w_m2: None,
            },
        }
    }

    #[test]
    fn the_tent_hall_has_its_analytic_enclosure() {
        // Each of the 16 boundary edges (5 m) spans a corner (height 0) and an edge vertex (4 m)
        // or two edge vertices: 8 trapezoids of 5 (0 + 4) / 2 = 10 m2 and 8 rectangles of 20 m2,
        // 240 m2 of wall, 80 % glazed. The floor is the 20 x 20 m plan.
        let weather = shipped_weather();
        let shell = tent();
        let hall = hall_energy(&inputs(&shell, &weather)).unwrap();
        assert!((hall.enclosure.floor_area_m2 - 400.0).abs() < 1e-9);
        assert!((hall.enclosure.wall_area_m2() - 240.0).abs() < 1e-9);
        assert!((hall.glazing_area_m2 - 192.0).abs() < 1e-9);
        assert!(hall.simulation.heating_kwh > 0.0 && hall.simulation.cooling_kwh >= 0.0);
    }

    #[test]
    fn the_walls_mean_series_gives_the_per_wall_result() {
        // The glazing's gain and the walls' flows are linear in irradiance times area, so the
        // area-weighted mean of the walls' own isotropic series, given as the walls' series,
        // must give the same year as the unshaded per-wall transposition.
        let weather = shipped_weather();
        let shell = tent();
        let plain = hall_energy(&inputs(&shell, &weather)).unwrap();
        let r = &weather.records;
        let sun = WeatherSky::from_weather(&weather, Timestamps::Utc)
            .unwrap()
            .sun_dirs;
        let walls = &plain.enclosure.walls;
        let total: f64 = walls.iter().map(|w| w.area_m2).sum();
        let mean: Vec<f64> = (0..r.len())
            .map(|h| {
                walls
                    .iter()
                    .map(|w| {
                        w.area_m2
                            * vertical_irradiance_isotropic(
                                w.normal,
                                sun[h],
                                r.direct_normal_wh_m2.values[h],
                                r.diffuse_horizontal_wh_m2.values[h],
                                r.global_horizontal_wh_m2.values[h],
                                0.2,
                            )
                    })
                    .sum::<f64>()
                    / total
            })
            .collect();
        let mut given = inputs(&shell, &weather);
        given.climate.wall_irradiance_w_m2 = Some(&mean);
        let linked = hall_energy(&given).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(1.0);
        assert!(close(linked.glazing_solar_kwh, plain.glazing_solar_kwh));
        assert!(close(linked.wall_solar_kwh, plain.wall_solar_kwh));
        assert!(close(
            linked.simulation.heating_kwh,
            plain.simulation.heating_kwh
        ));
        assert!(close(
            linked.simulation.cooling_kwh,
            plain.simulation.cooling_kwh
        ));
    }

    #[test]
    fn heating_only_and_unconditioned_halls() {
        // The same tent hall. Heated only, it is never cooled, so it is at least as warm as the
        // conditioned hall at every hour (the network is linear with positive couplings) and
        // needs at most its heating; free running, it uses no energy and its hours outside the
        // set points are counted.
        let weather = shipped_weather();
        let shell = tent();
        let both = hall_energy(&inputs(&shell, &weather)).unwrap();
        let mut heating = inputs(&shell, &weather);
        heating.operation.conditioning = Conditioning::HeatingOnly;
        let heating = hall_energy(&heating).unwrap();
        let mut free = inputs(&shell, &weather);
        free.operation.conditioning = Conditioning::Unconditioned;
        let free = hall_energy(&free).unwrap();
        assert!(both.simulation.cooling_kwh > 0.0);
        assert_eq!(heating.simulation.cooling_kwh, 0.0);
        assert!(heating.simulation.heating_kwh <= both.simulation.heating_kwh + 1e-9);
        assert_eq!(free.simulation.total_kwh, 0.0);
        let c = free.comfort;
        assert!(c.hours_below_heating_setpoint > 0.0 && c.hours_above_cooling_setpoint > 0.0);
        // Counted by hand from the hourly operative temperature.
        let t = &free.simulation.operative_temperature_c;
        let above = t.iter().filter(|x| **x > 26.0).count() as f64;
        let below_kh: f64 = t.iter().map(|x| (18.0 - x).max(0.0)).sum();
        assert_eq!(c.hours_above_cooling_setpoint, above);
        assert!((c.degree_hours_below_k_h - below_kh).abs() < 1e-9 * below_kh);
        // Heated only: never too cold, to the 10 W/m2 test's exactness.
        assert!(heating
            .simulation
            .air_temperature_c
            .iter()
            .all(|x| *x > 18.0 - 1e-6));
    }

    #[test]
    fn a_slab_on_the_ground_loses_heat_by_iso_13370() {
        // The tent's 20 x 20 m floor (P 80 m, B' = 10 m), 0.3 m walls, sand, uninsulated:
        // d_t = 0.72 m, U = 4 / (10 pi + 0.72) ln(10 pi / 0.72 + 1) = 4 / 32.1359 x 3.79852
        //   = 0.472802 W/m2K (by hand).
        let weather = shipped_weather();
        let shell = tent();
        let mut slab = inputs(&shell, &weather);
        slab.construction.ground_slab = Some(GroundSlab {
            ground_conductivity_w_mk: 2.0,
            floor_resistance_m2k_w: 0.0,
            wall_thickness_m: 0.3,
        });
        let on_ground = hall_energy(&slab).unwrap();
        let b = 10.0 * std::f64::consts::PI;
        let u = 4.0 / (b + 0.72) * (b / 0.72 + 1.0).ln();
        assert!((u - 0.472802).abs() < 1e-6, "{u}");
        assert!((on_ground.floor_u_w_m2k - u).abs() < 1e-12);
        // It adds a loss in the heating season: more heating than on an adiabatic floor.
        let adiabatic = hall_energy(&inputs(&shell, &weather)).unwrap();
        assert!(on_ground.simulation.heating_kwh > adiabatic.simulation.heating_kwh);
    }

    #[test]
    fn a_series_of_another_length_names_its_input() {
        let weather = shipped_weather();
        let shell = tent();
        let short = vec![0.0; 24];
        let mut given = inputs(&shell, &weather);
        given.climate.roof_irradiance_w_m2 = Some(&short);
        assert!(matches!(
            hall_energy(&given),
            Err(HallError::RoofIrradiance(m)) if m.contains("has 24 hours but the weather has 8760")
        ));
    }
}
