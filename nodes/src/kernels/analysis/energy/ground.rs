//! Heat loss of a slab-on-ground floor by the simplified method of ISO 13370:2007, clause 9.1.
//!
//! * Characteristic dimension of the floor `B' = A / (0.5 P)`, `A` the floor area and `P` its
//!   exposed perimeter.
//! * Total equivalent thickness `d_t = w + lambda (R_si + R_f + R_se)`, `w` the full thickness of
//!   the walls at the perimeter, `lambda` the ground's conductivity, `R_f` the floor's thermal
//!   resistance (slab and insulation), `R_si` = 0.17 m2K/W (downward heat flow) and
//!   `R_se` = 0.04 m2K/W (EN ISO 6946).
//! * Uninsulated and moderately insulated floors (`d_t < B'`):
//!   `U = 2 lambda / (pi B' + d_t) ln(pi B' / d_t + 1)`;
//!   well insulated floors (`d_t >= B'`): `U = lambda / (0.457 B' + d_t)`.
//! * The steady-state heat transfer coefficient `H_g = A U` (the edge thermal bridge `P psi_g`
//!   is left out), between the inside and the annual mean outdoor temperature.
//!
//! Ground conductivity, ISO 13370 Table 7: clay or silt 1.5, sand or gravel 2.0, homogeneous
//! rock 3.5 W/mK; 2.0 when the ground is not known.

use super::{EnergyError, R_SE, R_SI_DOWNWARD};

/// Ground conductivity when the soil is not known (ISO 13370), W/mK.
pub const GROUND_CONDUCTIVITY_W_MK: f64 = 2.0;

/// A slab-on-ground floor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundSlab {
    /// Conductivity of the ground, W/mK.
    pub ground_conductivity_w_mk: f64,
    /// Thermal resistance of the floor construction (slab, insulation), m2K/W.
    pub floor_resistance_m2k_w: f64,
    /// Thickness of the walls (or foundation) at the floor's perimeter, m.
    pub wall_thickness_m: f64,
}

/// The floor's U-value, W/m2K, for floor area `area_m2` and exposed perimeter `perimeter_m`.
pub fn slab_u_value(slab: &GroundSlab, area_m2: f64, perimeter_m: f64) -> Result<f64, EnergyError> {
    let check = |name: &'static str, value: f64, ok: bool, expected: &'static str| {
        if value.is_finite() && ok {
            Ok(())
        } else {
            Err(EnergyError::InvalidParameter {
                name,
                value,
                expected,
            })
        }
    };
    let lambda = slab.ground_conductivity_w_mk;
    check(
        "ground_conductivity_w_mk",
        lambda,
        lambda > 0.0,
        "must be > 0 W/mK",
    )?;
    let r_f = slab.floor_resistance_m2k_w;
    check(
        "floor_insulation_r_m2k_w",
        r_f,
        r_f >= 0.0,
        "must be >= 0 m2K/W",
    )?;
    let w = slab.wall_thickness_m;
    check("wall_thickness_m", w, w >= 0.0, "must be >= 0 m")?;
    check("floor_area_m2", area_m2, area_m2 > 0.0, "must be > 0 m2")?;
    check(
        "perimeter_m",
        perimeter_m,
        perimeter_m > 0.0,
        "must be > 0 m",
    )?;
    let b = area_m2 / (0.5 * perimeter_m);
    let d_t = w + lambda * (R_SI_DOWNWARD + r_f + R_SE);
    let pi = std::f64::consts::PI;
    Ok(if d_t < b {
        2.0 * lambda / (pi * b + d_t) * (pi * b / d_t + 1.0).ln()
    } else {
        lambda / (0.457 * b + d_t)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hall_slab_by_hand_from_the_standards_formulas() {
        // A 72 x 48 m hall (A 3456 m2, P 240 m), 0.3 m walls, sand (2.0 W/mK), no insulation:
        // B' = 3456 / 120 = 28.8 m, d_t = 0.3 + 2.0 (0.17 + 0 + 0.04) = 0.72 m < B', so
        // U = 2 x 2.0 / (pi 28.8 + 0.72) ln(pi 28.8 / 0.72 + 1) = 4 / 91.1979 x ln(126.664)
        //   = 0.0438606 x 4.84154 = 0.212353 W/m2K.
        let slab = GroundSlab {
            ground_conductivity_w_mk: 2.0,
            floor_resistance_m2k_w: 0.0,
            wall_thickness_m: 0.3,
        };
        let u = slab_u_value(&slab, 3456.0, 240.0).unwrap();
        assert!((u - 0.212353).abs() < 1e-6, "{u}");
        // Well insulated (d_t >= B'): a 10 x 10 m floor (B' = 5 m) on R_f = 5 m2K/W:
        // d_t = 0.3 + 2.0 (0.17 + 5 + 0.04) = 10.72 m, U = 2.0 / (0.457 x 5 + 10.72) = 0.153787.
        let insulated = GroundSlab {
            floor_resistance_m2k_w: 5.0,
            ..slab
        };
        let u = slab_u_value(&insulated, 100.0, 40.0).unwrap();
        assert!((u - 2.0 / (0.457 * 5.0 + 10.72)).abs() < 1e-12, "{u}");
        assert!((u - 0.153787).abs() < 1e-6, "{u}");
        // Bad input names its parameter.
        let bad = GroundSlab {
            ground_conductivity_w_mk: 0.0,
            ..slab
        };
        assert!(matches!(
            slab_u_value(&bad, 100.0, 40.0),
            Err(EnergyError::InvalidParameter {
                name: "ground_conductivity_w_mk",
                ..
            })
        ));
    }
}
