//! The hall under a shell as one EN ISO 52016-1 zone: the same enclosure, weather, solar and
//! gains as the 5R1C's ([`hall_drivers`]), with the roof's and the floor slab's layers as the
//! EnergyPlus engine writes them.

use super::super::energyplus::{
    no_mass_r, RoofLayers, CONCRETE_DENSITY_KG_M3, CONCRETE_HEAT_CAPACITY_J_KGK, EPS_DENSITY_KG_M3,
    EPS_HEAT_CAPACITY_J_KGK, FLOOR_SLAB_CONDUCTIVITY_W_MK, FLOOR_SLAB_M, GAINS_RADIANT_FRACTION,
};
use super::super::hall::{
    floor_loss, hall_drivers, roof_local_wind, roof_sky_share, sky_share, FloorLoss,
    GlazingInsideFilm, HallError, HallInputs, InsideConvectionModel, OutsideConvectionModel,
    RoofFilm, SkyView, SolarSplit, FLOOR_B_FACTOR, GLASS_EMISSIVITY,
};
use super::super::{RHO_C_AIR_J_M3K, R_SE, R_SI_DOWNWARD};
use super::assemble::Climate;
use super::model::{
    Body, Element, Exterior, HeatFlow, InsideConvection, Layer, Outside, SolarTarget,
    WindConvection, Zone,
};
use super::solve::{simulate, Options, Year};
use crate::kernels::analysis::enclosure::Enclosure;

/// The thickest sub-layer of the roof's and the slab's layers, m: the 200 mm slab in ten, the
/// roof's 100 mm concrete in five (the step response's test shows what the spacing costs).
pub const NODE_SPACING_M: f64 = 0.02;

/// The vertical walls' view factor to the sky.
const WALL_SKY_VIEW_FACTOR: f64 = 0.5;

/// The hall's elements, by their index in the zone.
pub const HALL_ELEMENTS: [&str; 4] = ["roof", "glazing", "opaque wall", "floor"];

/// The index of the floor among the hall's elements.
const FLOOR: usize = 3;

/// The curtain walls' windows' mean height, m, by area: each panel's window the panel scaled
/// about its centroid to `glazing_fraction` of its area (as the EnergyPlus engine writes it), its
/// height its vertical extent (EnergyPlus's surface height of a vertical window).
pub fn window_height_m(space: &Enclosure, glazing_fraction: f64) -> f64 {
    let scale = glazing_fraction.clamp(0.0, 1.0).sqrt();
    let (mut area, mut sum) = (0.0, 0.0);
    for w in &space.walls {
        let a = w.area_m2;
        area += a;
        sum += a * scale * w.heights_m[0].max(w.heights_m[1]);
    }
    if area > 0.0 {
        sum / area
    } else {
        0.0
    }
}

/// The hall's year by the hourly method.
#[derive(Debug, Clone)]
pub struct HallYear {
    pub year: Year,
    pub enclosure: Enclosure,
    pub glazing_area_m2: f64,
    /// The solar transmitted through the glazing, kWh.
    pub glazing_solar_kwh: f64,
    /// R_se U times the solar the roof's and the opaque walls' outer faces absorb, kWh (the
    /// EnergyPlus engine's measure; the network's own flows are in its nodes).
    pub roof_solar_kwh: f64,
    pub wall_solar_kwh: f64,
    pub floor_u_w_m2k: f64,
}

/// The hall's annual heating and cooling by EN ISO 52016-1's hourly method.
///
/// From the 5R1C's inputs: the roof's layers from `roof` (EPS outside, concrete inside), the
/// floor the EnergyPlus engine's 200 mm slab, the glazing and the opaque walls light elements of
/// their U. `glazing_film` and `roof_film` give the faces' films in the wind;
/// `glazing_inside_film: natural_convection` the glazing's inside convection by TARP
/// ([`InsideConvection::Natural`], the vertical form the 5R1C's choice uses),
/// `inside_convection: natural` every inside face's, each hour from the previous hour's
/// temperatures; the 5R1C's `mass_class` and `mass` do not apply (the layers stand for them).
pub fn hall_energy_iso52016(input: &HallInputs, roof: &RoofLayers) -> Result<HallYear, HallError> {
    hall_energy_iso52016_with(input, roof, &Options::default())
}

/// The same with the solver's options (e.g. `keep_nodes` for the elements' face flows; the
/// elements are the roof, the glazing, the opaque wall and the floor, in [`HALL_ELEMENTS`]).
pub fn hall_energy_iso52016_with(
    input: &HallInputs,
    roof: &RoofLayers,
    options: &Options,
) -> Result<HallYear, HallError> {
    let (c, op) = (&input.construction, &input.operation);
    let d = hall_drivers(input, "ISO 52016-1")?;
    let n = d.temperature.len();
    let space = &d.space;
    let wall_area = space.wall_area_m2();
    let glazing_area = wall_area * c.glazing_fraction;
    let sky_difference = d
        .sky_difference
        .clone()
        .unwrap_or_else(|| vec![input.climate.sky_temperature_difference_k; n]);
    let roof_wind = match c.roof_film {
        RoofFilm::Standard => None,
        RoofFilm::LocalWind => Some(roof_local_wind(input)?),
    };
    let floor = floor_loss(c, input.shell, space.floor_area_m2, d.temperature)?;
    let slab_r = FLOOR_SLAB_M / FLOOR_SLAB_CONDUCTIVITY_W_MK;
    let below = |u: f64| 1.0 / (no_mass_r(u, R_SI_DOWNWARD + R_SE, slab_r) + R_SE);
    let (floor_outside, floor_u_w_m2k) = match floor {
        FloorLoss::Adiabatic => (Outside::Adiabatic, 0.0),
        FloorLoss::HalfToOutdoor { u_w_m2k } => (
            Outside::Adjusted {
                conductance_w_m2k: below(u_w_m2k),
                b_factor: FLOOR_B_FACTOR,
            },
            u_w_m2k,
        ),
        FloorLoss::Ground {
            u_w_m2k,
            temperature_c,
        } => (
            Outside::Ground {
                conductance_w_m2k: below(u_w_m2k),
                temperature_c,
            },
            u_w_m2k,
        ),
    };
    let concrete = |thickness_m: f64, conductivity_w_mk: f64| Layer {
        thickness_m,
        conductivity_w_mk,
        density_kg_m3: CONCRETE_DENSITY_KG_M3,
        heat_capacity_j_kgk: CONCRETE_HEAT_CAPACITY_J_KGK,
    };
    let glazing_wind = d.glazing_wind.as_deref();
    // The outer faces' convection in the wind: DOE-2 with the EnergyPlus engine's outer layers'
    // roughness (glass very smooth, the roof's EPS smooth, the opaque wall medium rough).
    let wind_convection =
        |roughness_multiplier: f64, windward_share: f64| match c.outside_convection {
            OutsideConvectionModel::Iso6946 => WindConvection::Iso6946,
            OutsideConvectionModel::Doe2 => WindConvection::Doe2 {
                roughness_multiplier,
                windward_share,
            },
        };
    let others = match c.inside_convection {
        InsideConvectionModel::Standard => InsideConvection::Standard,
        InsideConvectionModel::Natural | InsideConvectionModel::NaturalIso15099 => {
            InsideConvection::Natural
        }
    };
    let elements = vec![
        Element {
            area_m2: space.roof_area_m2,
            inside: HeatFlow::Upward,
            inside_convection: others,
            // A roof of no thickness is its films alone.
            body: if roof.insulation_thickness_m + roof.concrete_thickness_m > 0.0 {
                Body::Layers(vec![
                    Layer {
                        thickness_m: roof.insulation_thickness_m,
                        conductivity_w_mk: roof.insulation_conductivity_w_mk,
                        density_kg_m3: EPS_DENSITY_KG_M3,
                        heat_capacity_j_kgk: EPS_HEAT_CAPACITY_J_KGK,
                    },
                    concrete(roof.concrete_thickness_m, roof.concrete_conductivity_w_mk),
                ])
            } else {
                Body::Light {
                    u_w_m2k: c.roof_u_w_m2k,
                }
            },
            outside: Outside::Air(Exterior {
                solar_absorptance: c.roof_absorptance,
                emissivity: c.opaque_emissivity,
                sky_view_factor: match c.sky_view {
                    SkyView::FormFactor => space.roof_sky_form_factor,
                    SkyView::Tarp => roof_sky_share(input.shell, SkyView::Tarp),
                },
                irradiance_w_m2: Some(d.roof_irradiance),
                wind_m_s: roof_wind.as_deref(),
                wind_convection: wind_convection(1.11, 1.0),
            }),
        },
        Element {
            area_m2: glazing_area,
            inside: HeatFlow::Horizontal,
            inside_convection: match (c.inside_convection, c.glazing_inside_film) {
                (InsideConvectionModel::NaturalIso15099, _)
                | (_, GlazingInsideFilm::NaturalIso15099) => InsideConvection::Iso15099Window {
                    height_m: window_height_m(space, c.glazing_fraction),
                },
                (InsideConvectionModel::Standard, GlazingInsideFilm::Rated) => {
                    InsideConvection::Standard
                }
                _ => InsideConvection::Natural,
            },
            body: Body::Light {
                u_w_m2k: c.glazing_u_w_m2k,
            },
            outside: Outside::Air(Exterior {
                solar_absorptance: 0.0,
                emissivity: GLASS_EMISSIVITY,
                sky_view_factor: sky_share(c.sky_view, WALL_SKY_VIEW_FACTOR),
                irradiance_w_m2: None,
                wind_m_s: glazing_wind,
                wind_convection: wind_convection(1.0, 0.5),
            }),
        },
        Element {
            area_m2: wall_area - glazing_area,
            inside: HeatFlow::Horizontal,
            inside_convection: others,
            body: Body::Light {
                u_w_m2k: c.wall_u_w_m2k,
            },
            outside: Outside::Air(Exterior {
                solar_absorptance: c.wall_absorptance,
                emissivity: c.opaque_emissivity,
                sky_view_factor: sky_share(c.sky_view, WALL_SKY_VIEW_FACTOR),
                irradiance_w_m2: Some(&d.wall_mean),
                wind_m_s: glazing_wind,
                wind_convection: wind_convection(1.52, 0.5),
            }),
        },
        Element {
            area_m2: space.floor_area_m2,
            inside: HeatFlow::Downward,
            inside_convection: others,
            body: Body::Layers(vec![concrete(FLOOR_SLAB_M, FLOOR_SLAB_CONDUCTIVITY_W_MK)]),
            outside: floor_outside,
        },
    ];
    let (max_heating_w, max_cooling_w) = op.conditioning.power_limits_w();
    let air_changes = op.infiltration_ach + op.ventilation_ach * (1.0 - op.heat_recovery);
    let zone = Zone {
        elements,
        air_heat_capacity_j_k: RHO_C_AIR_J_M3K * space.volume_m3,
        ventilation_w_k: RHO_C_AIR_J_M3K * space.volume_m3 * air_changes / 3600.0,
        heating_setpoint_c: op.heating_setpoint_c,
        cooling_setpoint_c: op.cooling_setpoint_c,
        max_heating_w,
        max_cooling_w,
        gains_convective_fraction: 1.0 - GAINS_RADIANT_FRACTION,
        solar: match c.solar_split {
            SolarSplit::Area => SolarTarget::Area,
            SolarSplit::Floor => SolarTarget::Floor {
                element: FLOOR,
                absorptance: c.floor_solar_absorptance,
            },
        },
        node_spacing_m: NODE_SPACING_M,
    };
    let year = simulate(
        &zone,
        &Climate {
            outdoor_c: d.temperature,
            sky_difference_k: &sky_difference,
            transmitted_solar_w: &d.glazing_solar,
            internal_gains_w: &d.gains,
        },
        options,
    )?;
    let kwh = |series: &[f64]| series.iter().sum::<f64>() / 1000.0;
    let roof_absorbed = c.roof_absorptance * space.roof_area_m2 * kwh(d.roof_irradiance);
    let wall_absorbed = c.wall_absorptance * (wall_area - glazing_area) * kwh(&d.wall_mean);
    Ok(HallYear {
        glazing_solar_kwh: kwh(&d.glazing_solar),
        roof_solar_kwh: R_SE * c.roof_u_w_m2k * roof_absorbed,
        wall_solar_kwh: R_SE * c.wall_u_w_m2k * wall_absorbed,
        floor_u_w_m2k,
        glazing_area_m2: glazing_area,
        enclosure: d.space,
        year,
    })
}
