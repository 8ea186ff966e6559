//! The hall under a shell as one ISO 13790 zone: its enclosure (floor, volume, roof, curtain
//! walls), its solar heat flows (glazing, roof and walls, ISO 13790 11.3 and 11.4), its internal
//! gains, and the year's hourly simulation.

use thiserror::Error;

use super::energyplus::{
    CONCRETE_DENSITY_KG_M3, CONCRETE_HEAT_CAPACITY_J_KGK, FLOOR_SLAB_M, SITE_TERRAIN,
};
use super::ground::{slab_u_value, GroundSlab};
use super::iso52016::hall::window_height_m;
use super::programs::{Calendar, UsageProgram};
use super::{
    exterior_film_resistance_m2k_w, exterior_film_share_factor, glazing_u_in_wind,
    glazing_u_with_inside_convection, internal_mass, opaque_solar_gains_under_sky_w, simulate,
    sky_temperature_c, solar_gains_from_irradiance, wind_speed_at_height_m_s, EnergyError,
    GlassConvection, GlazedFacade, GroundCoupling, MassClass, MassElement, OpaqueElement,
    OpaqueSolar, SimOptions, SimResult, SolarDistribution, SolarInput, Zone, F_W_NON_SCATTERING,
    R_SE,
};
use crate::kernels::analysis::enclosure::{
    enclosure, plan_outline, vertical_irradiance_isotropic, Enclosure,
};
use crate::kernels::climate::epw::{EpwError, Timestamps, Weather};
use crate::kernels::climate::sky::{WeatherSky, WeatherSkyError};
use crate::kernels::geometry::mesh::{newell, Mesh};

/// Hemispherical emissivity of uncoated soda-lime glass (EN 673).
pub const GLASS_EMISSIVITY: f64 = 0.837;

/// The lowest height the wind is taken at, m (the power law has no meaning at the ground).
const WIND_HEIGHT_MIN_M: f64 = 1.0;

/// ISO 13790 11.4.6 form factor to the sky of a vertical element.
const VERTICAL_SKY_FORM_FACTOR: f64 = 0.5;

/// The ground floor's temperature adjustment factor b (ISO 13790 8.3, ground-coupled).
pub const FLOOR_B_FACTOR: f64 = 0.5;

/// What the hall is built of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Construction {
    pub roof_u_w_m2k: f64,
    /// The roof's concrete (inside) and insulation (outside) thicknesses, m: the roof's share of
    /// the mass with `mass: elements`.
    pub roof_concrete_thickness_m: f64,
    pub roof_insulation_thickness_m: f64,
    pub roof_absorptance: f64,
    /// Long-wave emissivity of the roof's and the opaque walls' outer surfaces.
    pub opaque_emissivity: f64,
    /// Glazed share of the curtain walls.
    pub glazing_fraction: f64,
    pub glazing_u_w_m2k: f64,
    /// Total solar energy transmittance g of the glazing.
    pub glazing_g: f64,
    /// The glazing's external film: the rated U's or the hour's wind.
    pub glazing_film: GlazingFilm,
    /// The glazing's inside film: the rated U's or natural convection at the glass's temperature.
    pub glazing_inside_film: GlazingInsideFilm,
    /// The roof's external film in its solar and sky flows (ISO 13790 11.4.6).
    pub roof_film: RoofFilm,
    /// The ISO 52016-1 engine's inside convection on every inside face.
    pub inside_convection: InsideConvectionModel,
    /// The ISO 52016-1 engine's outside convection in the wind (with `glazing_film` /
    /// `roof_film` in the wind).
    pub outside_convection: OutsideConvectionModel,
    /// How the outer faces' long-wave view of the sky is taken.
    pub sky_view: SkyView,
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
    /// Solar absorptance of the floor slab's top face (both engines).
    pub floor_solar_absorptance: f64,
    /// Where the 5R1C puts the solar transmitted through the glazing.
    pub solar_split: SolarSplit,
}

/// Where the 5R1C puts the solar transmitted through the glazing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolarSplit {
    /// ISO 13790 C.3: by area over the surface and mass nodes, less the share lost through the
    /// glazing ([`SolarDistribution::AreaWeighted`]).
    Area,
    /// On the floor slab (the mass node), the reflected rest by area
    /// ([`SolarDistribution::Floor`] with the floor's solar absorptance).
    Floor,
}

/// Where the 5R1C's mass and internal area come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MassModel {
    /// ISO 13790 Table 12's class per floor area, A_t = 4.5 A_f (7.2.2.2's default).
    Class,
    /// ISO 13790 12.3.1.2 from the elements: the roof's concrete and the floor slab (the
    /// EnergyPlus engine's 200 mm), A_t the enclosure's area (roof, curtain walls, floor).
    Elements,
}

/// The largest depth of an element that counts as its internal heat capacity, m (ISO 13786:2007
/// Annex A, effective thickness method: also at most half the element and not past its
/// insulation).
const EFFECTIVE_THICKNESS_MAX_M: f64 = 0.10;

/// The external surface film of the glazing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GlazingFilm {
    /// The rated U every hour: EN 673 / EN ISO 10077-1's R_se = 0.04 m2K/W (wind about 4 m/s).
    Standard,
    /// The hour's wind speed and outdoor temperature (EN ISO 6946:2017 Annex C.3,
    /// `h_ce = 4 + 4 v`): the glazing's U and its long-wave loss to the sky change each hour.
    Wind,
    /// As `Wind` with the wind at the curtain walls' mean height over the EnergyPlus engine's
    /// terrain ([`SITE_TERRAIN`], suburbs) in place of the weather station's at 10 m in open
    /// country ([`wind_speed_at_height_m_s`]).
    LocalWind,
}

/// The roof's external surface film in ISO 13790 11.4.6's flows (`R_se U A` times the absorbed
/// solar less the long-wave loss to the sky).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RoofFilm {
    /// EN ISO 6946's R_se = 0.04 m2K/W every hour (a wind of about 4 m/s).
    Standard,
    /// Each hour EN ISO 6946:2017 Annex C.3's film (`h_ce = 4 + 4 v`, the roof's emissivity) in
    /// the wind at the roof's area-weighted mean height over [`SITE_TERRAIN`], and the roof's U
    /// with it, in the 11.4.6 flows ([`exterior_film_share_factor`]); the roof's conduction in the
    /// network keeps the rated U.
    LocalWind,
}

/// The inside surface film of the glazing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GlazingInsideFilm {
    /// The rated U's: EN 673's h_i = 3.6 + 4.4 = 8.0 W/m2K every hour.
    Rated,
    /// Each hour natural convection on the glass, `1.31 |dT|^(1/3)` (ASHRAE, TARP), at the glass's
    /// inside surface temperature from a steady balance, plus EN 673's radiative 4.4
    /// ([`glazing_u_with_inside_convection`]), with the indoor air at the heating set point (at
    /// the cooling set point when the outdoor air is above it).
    NaturalConvection,
    /// As `NaturalConvection` with ISO 15099:2003 8.3.2.2's natural convection on a vertical
    /// window of the curtain walls' area-weighted window height
    /// ([`super::iso52016::hall::window_height_m`]) in place of TARP's: EnergyPlus's default inside
    /// algorithm for windows.
    NaturalIso15099,
}

/// The inside faces' convection to the air in the ISO 52016-1 engine (each face has its own
/// film there; the 5R1C lumps them into the U values and the mass node).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InsideConvectionModel {
    /// The standard's constant coefficients by the direction of the heat flow (EN ISO
    /// 13789:2017 Table 8: 5.0 up, 2.5 horizontal, 0.7 down), the glazing's by
    /// `glazing_inside_film`.
    Standard,
    /// Walton's TARP natural convection on every inside face, each hour by its surface-to-air
    /// temperature difference and position.
    Natural,
    /// As `Natural` on the opaque faces, and on the glazing ISO 15099:2003 8.3.2.2's natural
    /// convection by the windows' height: EnergyPlus's default inside algorithm (its TARP
    /// takes ISO 15099 for windows).
    NaturalIso15099,
}

/// How an outer face's long-wave exchange with the sky is shared between the sky and the air.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SkyView {
    /// The face's form factor to the sky, `F = (1 + cos tilt) / 2`, all at the sky temperature
    /// (ISO 13790 11.4.6's F_r, ISO 52016-1's F_sky): 1 for a horizontal roof, 0.5 for a wall.
    FormFactor,
    /// Walton's TARP exterior long-wave split (EnergyPlus Engineering Reference, "External
    /// Longwave Radiation"): of the sky's form factor `F`, the share `beta = sqrt(F)` at the sky
    /// temperature, the rest at the air temperature, so the sky's share is `F^(3/2)`: 0.354 for
    /// a wall, each roof triangle by its own tilt.
    Tarp,
}

/// The share of a face's long-wave exchange at the sky temperature for a sky form factor `f`.
pub fn sky_share(view: SkyView, form_factor: f64) -> f64 {
    match view {
        SkyView::FormFactor => form_factor,
        SkyView::Tarp => form_factor * form_factor.max(0.0).sqrt(),
    }
}

/// The shell's area-weighted sky share, each triangle's form factor `(1 + n_z) / 2` with its
/// normal up and out (as [`Enclosure::roof_sky_form_factor`]).
pub fn roof_sky_share(shell: &Mesh, view: SkyView) -> f64 {
    let up = crate::kernels::analysis::enclosure::faces_up(shell);
    let (mut area, mut sum) = (0.0, 0.0);
    for [a, b, c] in shell.triangles() {
        let p = |i: u32| nalgebra::Vector3::from(shell.vertices[i as usize]);
        let n = (p(b) - p(a)).cross(&(p(c) - p(a)));
        let a2 = n.norm();
        if a2 <= 0.0 {
            continue;
        }
        let n_z = if up { n[2] } else { -n[2] } / a2;
        area += a2;
        sum += a2 * sky_share(view, 0.5 * (1.0 + n_z));
    }
    if area > 0.0 {
        sum / area
    } else {
        sky_share(view, 1.0)
    }
}

/// The outer faces' convection in the wind in the ISO 52016-1 engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutsideConvectionModel {
    /// EN ISO 6946:2017 Annex C.3's `h_ce = 4 + 4 v`.
    Iso6946,
    /// The DOE-2 model (EnergyPlus's default outside algorithm): TARP natural convection at
    /// the face's temperature combined with MoWiTT's smooth-surface forced convection, windward
    /// and leeward, times the surface's roughness.
    Doe2,
}

/// Where the sky temperature of the long-wave loss (ISO 13790 11.4.6) comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SkyTemperature {
    /// `sky_temperature_difference_k` below the outdoor air every hour (11.4.6's constant).
    Constant,
    /// Each hour from the weather's horizontal infrared, `T_sky = (IR / sigma)^(1/4)`
    /// ([`sky_temperature_c`]).
    Weather,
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

impl Conditioning {
    /// The most heating and cooling power (magnitude), W.
    pub fn power_limits_w(self) -> (f64, f64) {
        match self {
            Conditioning::HeatingAndCooling => (f64::INFINITY, f64::INFINITY),
            Conditioning::HeatingOnly => (f64::INFINITY, 0.0),
            Conditioning::Unconditioned => (0.0, 0.0),
        }
    }
}

/// How the hall is used and conditioned.
#[derive(Debug, Clone)]
pub struct Operation {
    pub program: UsageProgram,
    pub infiltration_ach: f64,
    pub ventilation_ach: f64,
    pub heat_recovery: f64,
    pub mass_class: MassClass,
    pub mass: MassModel,
    pub heating_setpoint_c: f64,
    pub cooling_setpoint_c: f64,
    pub conditioning: Conditioning,
}

/// The climate the hall stands in.
#[derive(Debug, Clone, Copy)]
pub struct Climate<'a> {
    pub weather: &'a Weather,
    pub timestamps: Timestamps,
    /// Mean difference between the outdoor air and the sky temperature (ISO 13790 11.4.6), with
    /// `sky_temperature: constant`.
    pub sky_temperature_difference_k: f64,
    /// The sky temperature: the constant difference or the weather's horizontal infrared.
    pub sky_temperature: SkyTemperature,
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

/// The hourly wind at `height_m` (at least [`WIND_HEIGHT_MIN_M`]) over [`SITE_TERRAIN`], from
/// the weather station's hourly wind.
pub(crate) fn local_wind(station_m_s: &[f64], height_m: f64) -> Result<Vec<f64>, EnergyError> {
    let height = height_m.max(WIND_HEIGHT_MIN_M);
    station_m_s
        .iter()
        .map(|&v| wind_speed_at_height_m_s(v, height, SITE_TERRAIN))
        .collect()
}

/// The shell's area-weighted centroid height above the ground, m.
fn roof_mean_height_m(shell: &Mesh, ground_z_m: f64) -> f64 {
    let (mut moment, mut area) = (0.0, 0.0);
    for [a, b, c] in shell.triangles() {
        let [pa, pb, pc] = [a, b, c].map(|i| shell.vertices[i as usize]);
        let n = newell([pa, pb, pc].into_iter());
        let da = 0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        moment += da * ((pa[2] + pb[2] + pc[2]) / 3.0 - ground_z_m);
        area += da;
    }
    if area > 0.0 {
        (moment / area).max(0.0)
    } else {
        0.0
    }
}

/// The curtain walls' area-weighted centroid height above the ground, m: each panel a trapezoid
/// of heights h0, h1, its centroid at (h0^2 + h0 h1 + h1^2) / (3 (h0 + h1)).
fn walls_mean_height_m(space: &Enclosure) -> f64 {
    let (mut moment, mut area) = (0.0, 0.0);
    for w in &space.walls {
        let [a, b] = w.heights_m;
        if a + b > 0.0 {
            moment += w.area_m2 * (a * a + a * b + b * b) / (3.0 * (a + b));
            area += w.area_m2;
        }
    }
    if area > 0.0 {
        moment / area
    } else {
        0.0
    }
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

/// What both hourly models take from the hall's weather and enclosure, hour by hour.
pub(crate) struct HallDrivers<'a> {
    pub space: Enclosure,
    pub temperature: &'a [f64],
    /// The wind on the glazing (`glazing_film`); none: the rated film.
    pub glazing_wind: Option<Vec<f64>>,
    /// The outdoor air less the sky from the weather's infrared; none: the constant difference.
    pub sky_difference: Option<Vec<f64>>,
    /// The walls' areas (one for the given mean series, else one per wall).
    pub wall_areas: Vec<f64>,
    /// Their area-weighted mean irradiance, W/m2.
    pub wall_mean: Vec<f64>,
    /// The solar transmitted through the glazing, W.
    pub glazing_solar: Vec<f64>,
    /// The internal gains, W.
    pub gains: Vec<f64>,
    pub roof_irradiance: &'a [f64],
}

/// The hourly wind at the roof's area-weighted mean height over [`SITE_TERRAIN`].
pub(crate) fn roof_local_wind(input: &HallInputs) -> Result<Vec<f64>, HallError> {
    Ok(local_wind(
        input
            .climate
            .weather
            .records
            .wind_speed_m_s
            .require("wind speed")?,
        roof_mean_height_m(input.shell, input.ground_z_m),
    )?)
}

/// The hall's hourly drivers, `model` naming the model in the error of a sub-hourly file.
pub(crate) fn hall_drivers<'a>(
    input: &HallInputs<'a>,
    model: &str,
) -> Result<HallDrivers<'a>, HallError> {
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
        return Err(HallError::Weather(format!(
            "the {model} model steps hourly: give an hourly weather file"
        )));
    }
    let n = temperature.len();
    let space = hall_enclosure(input)?;
    // The wind on the glazing each hour: the station's, or at the walls' mean height.
    let glazing_wind: Option<Vec<f64>> = match c.glazing_film {
        GlazingFilm::Standard => None,
        GlazingFilm::Wind => Some(r.wind_speed_m_s.require("wind speed")?.to_vec()),
        GlazingFilm::LocalWind => Some(local_wind(
            r.wind_speed_m_s.require("wind speed")?,
            walls_mean_height_m(&space),
        )?),
    };
    // The outdoor air less the sky each hour, from the weather's horizontal infrared.
    let sky_difference: Option<Vec<f64>> = match climate.sky_temperature {
        SkyTemperature::Constant => None,
        SkyTemperature::Weather => {
            let ir = r
                .horizontal_infrared_wh_m2
                .require("horizontal infrared radiation")
                .map_err(|e| {
                    HallError::Weather(format!(
                        "{e}: `sky_temperature: weather` takes the sky from it; choose `sky_temperature: constant` for ISO 13790's constant difference"
                    ))
                })?;
            Some(
                ir.iter()
                    .zip(temperature)
                    .map(|(&ir, &t)| sky_temperature_c(ir).map(|sky| t - sky))
                    .collect::<Result<_, _>>()?,
            )
        }
    };

    // Given: one mean irradiance over all the glazing; else one series per wall, unshaded.
    let (areas, irradiance): (Vec<f64>, Vec<Vec<f64>>) = match climate.wall_irradiance_w_m2 {
        Some(series) => (
            vec![space.wall_area_m2()],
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

    let calendar = Calendar::of(&r.year, &r.month, &r.day);
    let gains = op
        .program
        .hourly_internal_gains_on_w(space.floor_area_m2, n, &calendar)?;
    let glazing_solar = solar_gains_from_irradiance(&facades, c.glazing_g, F_W_NON_SCATTERING, n)?;
    let roof_irradiance = match climate.roof_irradiance_w_m2 {
        Some(series) => hourly(series, n, HallError::RoofIrradiance)?,
        None => ghi,
    };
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
    Ok(HallDrivers {
        space,
        temperature,
        glazing_wind,
        sky_difference,
        wall_areas: areas,
        wall_mean,
        glazing_solar,
        gains,
        roof_irradiance,
    })
}

/// The hall's annual heating and cooling by the ISO 13790 simple hourly method.
pub fn hall_energy(input: &HallInputs) -> Result<HallEnergy, HallError> {
    let (c, op, climate) = (&input.construction, &input.operation, &input.climate);
    let HallDrivers {
        space,
        temperature,
        glazing_wind: wind,
        sky_difference,
        wall_areas: areas,
        wall_mean,
        glazing_solar,
        gains,
        roof_irradiance,
    } = hall_drivers(input, "5R1C")?;
    let r = &climate.weather.records;
    let r_se_hourly: Option<Vec<f64>> = match &wind {
        None => None,
        Some(wind) => Some(
            wind.iter()
                .zip(temperature)
                .map(|(&v, &t)| exterior_film_resistance_m2k_w(v, t, GLASS_EMISSIVITY))
                .collect::<Result<_, _>>()?,
        ),
    };
    // The glazing's inside convection when its film follows the hour's temperatures.
    let glass_convection = match c.glazing_inside_film {
        GlazingInsideFilm::Rated => None,
        GlazingInsideFilm::NaturalConvection => Some(GlassConvection::Tarp),
        GlazingInsideFilm::NaturalIso15099 => Some(GlassConvection::Iso15099 {
            height_m: window_height_m(&space, c.glazing_fraction),
        }),
    };
    let u_hourly: Option<Vec<f64>> = match (glass_convection, &wind) {
        (None, None) => None,
        (None, Some(wind)) => Some(
            wind.iter()
                .zip(temperature)
                .map(|(&v, &t)| glazing_u_in_wind(c.glazing_u_w_m2k, v, t, GLASS_EMISSIVITY))
                .collect::<Result<_, _>>()?,
        ),
        (Some(convection), _) => Some(
            temperature
                .iter()
                .enumerate()
                .map(|(h, &t)| {
                    let indoor = if t > op.cooling_setpoint_c {
                        op.cooling_setpoint_c
                    } else {
                        op.heating_setpoint_c
                    };
                    let film = r_se_hourly.as_ref().map(|r| r[h]);
                    glazing_u_with_inside_convection(
                        c.glazing_u_w_m2k,
                        film,
                        indoor,
                        t,
                        GLASS_EMISSIVITY,
                        convection,
                    )
                    .map(|(u, _)| u)
                })
                .collect::<Result<_, _>>()?,
        ),
    };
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
    let (internal_mass, total_internal_area_m2) = match op.mass {
        MassModel::Class => (None, None),
        MassModel::Elements => {
            // Concrete under the insulation: the effective thickness stops at the insulation,
            // half the roof and 0.10 m; the slab is adiabatic below, so half of it counts too.
            let roof_d = c
                .roof_concrete_thickness_m
                .min(0.5 * (c.roof_concrete_thickness_m + c.roof_insulation_thickness_m))
                .min(EFFECTIVE_THICKNESS_MAX_M);
            let floor_d = (0.5 * FLOOR_SLAB_M).min(EFFECTIVE_THICKNESS_MAX_M);
            let rho_c = CONCRETE_DENSITY_KG_M3 * CONCRETE_HEAT_CAPACITY_J_KGK;
            let mass = internal_mass(&[
                MassElement {
                    area_m2: space.roof_area_m2,
                    areal_heat_capacity_j_m2k: rho_c * roof_d,
                },
                MassElement {
                    area_m2: space.floor_area_m2,
                    areal_heat_capacity_j_m2k: rho_c * floor_d,
                },
            ])?;
            let a_t = space.roof_area_m2 + wall_area + space.floor_area_m2;
            (Some(mass), Some(a_t))
        }
    };
    let (max_heating_w, max_cooling_w) = op.conditioning.power_limits_w();
    let zone = Zone {
        floor_area_m2: space.floor_area_m2,
        volume_m3: space.volume_m3,
        roof_area_m2: space.roof_area_m2,
        roof_u_w_m2k: c.roof_u_w_m2k,
        glazing_area_m2: wall_area * c.glazing_fraction,
        glazing_u_w_m2k: c.glazing_u_w_m2k,
        glazing_u_hourly_w_m2k: u_hourly.clone(),
        glazing_g_value: c.glazing_g,
        other_opaque,
        infiltration_ach: op.infiltration_ach,
        ventilation_ach: op.ventilation_ach,
        heat_recovery_efficiency: op.heat_recovery,
        mass_class: op.mass_class,
        internal_mass,
        total_internal_area_m2,
        heating_setpoint_c: op.heating_setpoint_c,
        cooling_setpoint_c: op.cooling_setpoint_c,
        max_heating_w,
        max_cooling_w,
    };

    let roof_solar = opaque_solar_gains_under_sky_w(
        &OpaqueSolar {
            area_m2: space.roof_area_m2,
            u_w_m2k: zone.roof_u_w_m2k,
            absorptance: c.roof_absorptance,
            emissivity: c.opaque_emissivity,
            sky_form_factor: match c.sky_view {
                SkyView::FormFactor => space.roof_sky_form_factor,
                SkyView::Tarp => roof_sky_share(input.shell, SkyView::Tarp),
            },
            sky_temperature_difference_k: climate.sky_temperature_difference_k,
        },
        roof_irradiance,
        sky_difference.as_deref(),
    )
    .map_err(|e| HallError::RoofIrradiance(e.to_string()))?;
    let mut roof_solar = roof_solar;
    if c.roof_film == RoofFilm::LocalWind {
        let wind = local_wind(
            r.wind_speed_m_s.require("wind speed")?,
            roof_mean_height_m(input.shell, input.ground_z_m),
        )?;
        for ((flow, &v), &t) in roof_solar.iter_mut().zip(&wind).zip(temperature) {
            let r_se = exterior_film_resistance_m2k_w(v, t, c.opaque_emissivity)?;
            *flow *= exterior_film_share_factor(zone.roof_u_w_m2k, r_se)?;
        }
    }
    // The curtain walls (ISO 13790 11.4.6, F_r 0.5 for vertical elements): the glazing's and the
    // opaque part's long-wave loss to the sky, and the solar the opaque part absorbs, on the
    // walls' area-weighted mean irradiance.
    let total_area: f64 = areas.iter().sum();
    let wall_flow = |area_m2, u_w_m2k, absorptance, emissivity| {
        opaque_solar_gains_under_sky_w(
            &OpaqueSolar {
                area_m2,
                u_w_m2k,
                absorptance,
                emissivity,
                sky_form_factor: sky_share(c.sky_view, VERTICAL_SKY_FORM_FACTOR),
                sky_temperature_difference_k: climate.sky_temperature_difference_k,
            },
            &wall_mean,
            sky_difference.as_deref(),
        )
        .map_err(|e| HallError::WallIrradiance(e.to_string()))
    };
    let mut glass_sky = wall_flow(
        zone.glazing_area_m2,
        zone.glazing_u_w_m2k,
        0.0,
        GLASS_EMISSIVITY,
    )?;
    // ISO 13790 11.4.6's R_se U of the glazing with the hour's films in place of 0.04 x U_rated.
    if let Some(u) = &u_hourly {
        for (h, flow) in glass_sky.iter_mut().enumerate() {
            let r_se = r_se_hourly.as_ref().map_or(R_SE, |r| r[h]);
            *flow *= r_se * u[h] / (R_SE * zone.glazing_u_w_m2k);
        }
    }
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
    let opaque_solar: Vec<f64> = (0..temperature.len())
        .map(|h| roof_solar[h] + wall_solar[h])
        .collect();
    let solar_distribution = match c.solar_split {
        SolarSplit::Area => SolarDistribution::AreaWeighted,
        SolarSplit::Floor => SolarDistribution::Floor {
            absorptance: c.floor_solar_absorptance,
        },
    };
    let simulation = simulate(
        &zone,
        temperature,
        SolarInput::Parts {
            transmitted_w: &glazing_solar,
            other_w: &opaque_solar,
        },
        &gains,
        &SimOptions {
            ground,
            solar_distribution,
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
pub(crate) mod tests {
    use super::*;
    use crate::kernels::analysis::energy::programs::sports_hall;
    use crate::kernels::test_support::{shipped_weather, tent};

    pub(crate) fn inputs<'a>(shell: &'a Mesh, weather: &'a Weather) -> HallInputs<'a> {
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
                glazing_film: GlazingFilm::Standard,
                glazing_inside_film: GlazingInsideFilm::Rated,
                inside_convection: InsideConvectionModel::Standard,
                outside_convection: OutsideConvectionModel::Iso6946,
                sky_view: SkyView::FormFactor,
                roof_film: RoofFilm::Standard,
                roof_concrete_thickness_m: 0.1,
                roof_insulation_thickness_m: 0.05,
                wall_u_w_m2k: 0.5,
                wall_absorptance: 0.6,
                floor_u_w_m2k: 0.0,
                ground_slab: None,
                floor_solar_absorptance: 0.7,
                solar_split: SolarSplit::Area,
            },
            operation: Operation {
                program: sports_hall(),
                infiltration_ach: 0.5,
                ventilation_ach: 0.0,
                heat_recovery: 0.0,
                mass_class: MassClass::Medium,
                mass: MassModel::Class,
                heating_setpoint_c: 18.0,
                cooling_setpoint_c: 26.0,
                conditioning: Conditioning::HeatingAndCooling,
            },
            climate: Climate {
                weather,
                timestamps: Timestamps::Utc,
                sky_temperature_difference_k: 11.0,
                sky_temperature: SkyTemperature::Constant,
                ground_reflectance: 0.2,
                wall_irradiance_w_m2: None,
                roof_irradiance_w_m2: None,
            },
        }
    }

    /// The two years' flows and energies agree to 1e-9 relative.
    fn assert_same_year(a: &HallEnergy, b: &HallEnergy) {
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * x.abs().max(1.0);
        for (what, x, y) in [
            ("glazing solar", a.glazing_solar_kwh, b.glazing_solar_kwh),
            ("roof solar", a.roof_solar_kwh, b.roof_solar_kwh),
            ("wall solar", a.wall_solar_kwh, b.wall_solar_kwh),
            (
                "heating",
                a.simulation.heating_kwh,
                b.simulation.heating_kwh,
            ),
            (
                "cooling",
                a.simulation.cooling_kwh,
                b.simulation.cooling_kwh,
            ),
        ] {
            assert!(close(x, y), "{what}: {x} against {y}");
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
        assert_same_year(&linked, &plain);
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
    fn the_mass_from_the_elements_and_the_films_in_the_wind() {
        // The tent: roof 0.1 m concrete under 0.05 m insulation, so 0.075 m (half the roof)
        // counts, kappa = 180 kJ/m2K; the 200 mm slab's inner 0.1 m, 240 kJ/m2K. By hand with
        // ISO 13790 eqs. 65, 66 and A_t = roof + walls + floor.
        let weather = shipped_weather();
        let shell = tent();
        let mut elements = inputs(&shell, &weather);
        elements.operation.mass = MassModel::Elements;
        let hall = hall_energy(&elements).unwrap();
        let e = &hall.enclosure;
        let c_m = 180_000.0 * e.roof_area_m2 + 240_000.0 * e.floor_area_m2;
        let sum_sq = e.roof_area_m2 * 180_000f64.powi(2) + e.floor_area_m2 * 240_000f64.powi(2);
        let n = hall.simulation.network;
        assert!((n.c_m - c_m).abs() < 1e-6 * c_m);
        assert!((n.a_m - c_m * c_m / sum_sq).abs() < 1e-9 * n.a_m);
        let a_t = e.roof_area_m2 + e.wall_area_m2() + e.floor_area_m2;
        assert!((n.a_t - a_t).abs() < 1e-9 * a_t);
        // The shipped file's wind is below the standard's 4 m/s in most hours: the glazing loses
        // less in winter and its sky loss grows, so heating drops with the films in the wind.
        let mut windy = inputs(&shell, &weather);
        windy.construction.glazing_film = GlazingFilm::Wind;
        let windy = hall_energy(&windy).unwrap();
        let plain = hall_energy(&inputs(&shell, &weather)).unwrap();
        assert!(windy.simulation.heating_kwh < plain.simulation.heating_kwh);
        assert!(windy.wall_solar_kwh < plain.wall_solar_kwh);
    }

    #[test]
    fn the_sky_from_the_infrared_and_the_inside_film_by_convection() {
        // An infrared whose black-body temperature is 11 K below the air every hour gives
        // exactly ISO 13790 11.4.6's constant 11 K (the plain path it replaces).
        let mut weather = shipped_weather();
        let sigma = 5.670_374_419e-8;
        weather.records.horizontal_infrared_wh_m2.values = weather
            .records
            .dry_bulb_c
            .values
            .iter()
            .map(|t| sigma * (t + 273.15 - 11.0).powi(4))
            .collect();
        let shell = tent();
        let plain = hall_energy(&inputs(&shell, &weather)).unwrap();
        let mut from_ir = inputs(&shell, &weather);
        from_ir.climate.sky_temperature = SkyTemperature::Weather;
        let from_ir = hall_energy(&from_ir).unwrap();
        assert_same_year(&from_ir, &plain);
        // A file without the infrared names it and the way out.
        weather.records.horizontal_infrared_wh_m2.missing = vec![0];
        let mut missing = inputs(&shell, &weather);
        missing.climate.sky_temperature = SkyTemperature::Weather;
        assert!(matches!(
            hall_energy(&missing),
            Err(HallError::Weather(m)) if m.contains("sky_temperature: constant")
        ));
        // The inside film by natural convection (its balance is checked in the kernel's
        // tests): below EN 673's fixed film in winter, so less heating than rated.
        let shipped = shipped_weather();
        let mut convection = inputs(&shell, &shipped);
        convection.construction.glazing_inside_film = GlazingInsideFilm::NaturalConvection;
        let convection = hall_energy(&convection).unwrap();
        let rated = hall_energy(&inputs(&shell, &shipped)).unwrap();
        assert!(convection.simulation.heating_kwh < rated.simulation.heating_kwh);
    }

    #[test]
    fn the_roofs_film_in_still_air_scales_its_flows_by_hand() {
        // Still air at 10 °C every hour: whatever the roof's height, Annex C.3's film is
        // 1 / (4 + 0.9 x 4 sigma (283.15 K)^3) = 1 / (4 + 0.9 x 5.148983) = 0.115820 m2K/W, the roof's
        // U with it 1 / (1/0.66 - 0.04 + 0.115820) and the 11.4.6 flows R_se U / (0.04 x 0.66) =
        // 2.757512 times the standard film's, hour by hour.
        let mut weather = shipped_weather();
        weather.records.wind_speed_m_s.values = vec![0.0; 8760];
        weather.records.dry_bulb_c.values = vec![10.0; 8760];
        let shell = tent();
        let standard = hall_energy(&inputs(&shell, &weather)).unwrap();
        let mut windless = inputs(&shell, &weather);
        windless.construction.roof_film = RoofFilm::LocalWind;
        let windless = hall_energy(&windless).unwrap();
        let ratio = windless.roof_solar_kwh / standard.roof_solar_kwh;
        assert!((ratio - 2.757_512).abs() < 1e-6, "{ratio}");
        // Only the roof's flows change.
        assert_eq!(windless.wall_solar_kwh, standard.wall_solar_kwh);
        assert_eq!(windless.glazing_solar_kwh, standard.glazing_solar_kwh);
        // A wind thins the film: the share falls toward the standard's.
        weather.records.wind_speed_m_s.values = vec![4.0; 8760];
        let mut windy = inputs(&shell, &weather);
        windy.construction.roof_film = RoofFilm::LocalWind;
        let windy = hall_energy(&windy).unwrap();
        let windy_ratio = windy.roof_solar_kwh / standard.roof_solar_kwh;
        assert!(windy_ratio > 1.0 && windy_ratio < ratio, "{windy_ratio}");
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
