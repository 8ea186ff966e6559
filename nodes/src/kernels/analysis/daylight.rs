//! Daylight factor under the CIE standard overcast sky.
//!
//! `DF = SC + IRC` in percent.
//!
//! * Sky component SC: horizontal illuminance at the point from the visible patches of the CIE
//!   overcast sky `L = Lz (1 + 2 sin alt) / 3`, rays escaping through the curtain walls
//!   multiplied by the glazing transmittance (the [`Enclosure`] model of
//!   [`crate::kernels::analysis::radiation`]), divided by the unobstructed horizontal illuminance of the
//!   same discretised sky (so an unobstructed point gives exactly 100 %).
//! * Internally reflected component: BRE split-flux formula (Hopkinson, Longmore & Petherbridge;
//!   BRE Digest 309/310): `IRC = 0.85 W / (A (1 - R)) (C R_fw + 5 R_cw)` percent, multiplied by the
//!   glazing transmittance (the formula is for unglazed openings; the digest applies glazing and
//!   maintenance factors to the whole DF). Terms from our geometry:
//!   - `W`: side opening (curtain wall) area `= integral over the footprint perimeter of the
//!     clear height h(s)`, h = distance from the floor up to the shell at a point just inside
//!     the perimeter (0 where no shell is above), sampled every <= 0.25 m.
//!   - `A`: floor area + shell (ceiling) area + W.
//!   - `R`: area-weighted mean reflectance of floor, shell and glazing.
//!   - `R_fw`: mean reflectance of the floor and the lower half of the walls (W/2, glazing).
//!   - `R_cw`: mean reflectance of the shell and the upper half of the walls (W/2, glazing).
//!   - `C`: function of the external obstruction angle above the horizon, BRE table
//!     (0 deg: 39, 10: 35, 20: 31, 30: 25, 40: 20, 50: 14, 60: 10, 70: 7, 80: 5), linearly
//!     interpolated. Default 0 deg (open site). The BRE digests were not at hand; the formula
//!     (with the 0.85 glass transmittance) as quoted in teaching notes of the BRS inter-reflection
//!     formula, and this C table as tabulated in two independent open daylight calculators
//!     ("BRS/BRE coefficient C", 10 degree steps), agree with the values used here.
//!
//!   The IRC is one value for the whole space (the split-flux model gives an average).
//! * The ground is not part of the sky component (the CIE SC counts sky only); externally
//!   reflected light from the ground enters only through `C`.

use crate::kernels::analysis::radiation::{
    irradiation_at, irradiation_at_monitored, Enclosure, RadiationError, RayOptions,
};
use crate::kernels::climate::sky::{cie_overcast_sky, SkyError, SkySubdivision};
use crate::kernels::geometry::bvh::Bvh;
use crate::kernels::monitor::{Cancelled, Monitor};
use thiserror::Error;

/// Errors of the daylight kernel.
#[derive(Debug, Error, PartialEq)]
pub enum DaylightError {
    #[error(transparent)]
    Radiation(RadiationError),
    #[error(transparent)]
    Sky(#[from] SkyError),
    #[error("`{name}` = {value} is out of range ({hint})")]
    BadParam {
        name: &'static str,
        value: f64,
        hint: &'static str,
    },
    #[error("no analysis points were given (is the grid finer than the footprint?)")]
    NoPoints,
    #[error(transparent)]
    Cancelled(#[from] Cancelled),
}

impl From<RadiationError> for DaylightError {
    fn from(e: RadiationError) -> Self {
        match e {
            RadiationError::Cancelled(c) => DaylightError::Cancelled(c),
            e => DaylightError::Radiation(e),
        }
    }
}

/// Daylight parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DaylightParams {
    pub subdivision: SkySubdivision,
    /// Sub-rays per patch axis for the sky component, default 4.
    pub rays_per_patch_axis: usize,
    /// Diffuse transmittance of the side glazing, 0..=1.
    pub side_transmittance: f64,
    /// Reflectance of the shell's underside (ceiling), default 0.5.
    pub shell_reflectance: f64,
    /// Floor reflectance, default 0.2.
    pub floor_reflectance: f64,
    /// Reflectance of the glazing seen from inside, default 0.1.
    pub glazing_reflectance: f64,
    /// External obstruction angle above the horizon, deg (0..=80), default 0.
    pub obstruction_angle_deg: f64,
    /// Floor level, m (for the opening height W).
    pub floor_z_m: f64,
}

impl Default for DaylightParams {
    fn default() -> Self {
        DaylightParams {
            subdivision: SkySubdivision::Reinhart { mf: 2 },
            rays_per_patch_axis: 4,
            side_transmittance: 0.7,
            shell_reflectance: 0.5,
            floor_reflectance: 0.2,
            glazing_reflectance: 0.1,
            obstruction_angle_deg: 0.0,
            floor_z_m: 0.0,
        }
    }
}

/// Daylight factor results.
#[derive(Clone, Debug, PartialEq)]
pub struct DaylightResult {
    /// Per point DF = SC + IRC, percent.
    pub df_percent: Vec<f64>,
    /// Per point sky component, percent.
    pub sc_percent: Vec<f64>,
    /// Internally reflected component (uniform), percent.
    pub irc_percent: f64,
    pub mean_df_percent: f64,
    pub min_df_percent: f64,
    /// Terms of the split-flux formula.
    pub window_area_m2: f64,
    pub total_area_m2: f64,
    pub mean_reflectance: f64,
}

/// BRE coefficient C against obstruction angle (deg), linear interpolation.
pub fn bre_c_coefficient(angle_deg: f64) -> f64 {
    const T: [f64; 9] = [39.0, 35.0, 31.0, 25.0, 20.0, 14.0, 10.0, 7.0, 5.0];
    let a = angle_deg.clamp(0.0, 80.0) / 10.0;
    let i = (a.floor() as usize).min(7);
    let f = a - i as f64;
    T[i] * (1.0 - f) + T[i + 1] * f
}

/// Terms of the split-flux IRC: returns `(IRC percent before glazing transmittance, A, R)`.
pub fn split_flux_irc(
    window_area_m2: f64,
    floor_area_m2: f64,
    ceiling_area_m2: f64,
    p: &DaylightParams,
) -> (f64, f64, f64) {
    let w = window_area_m2;
    let a = floor_area_m2 + ceiling_area_m2 + w;
    if a <= 0.0 || w <= 0.0 {
        return (0.0, a.max(0.0), 0.0);
    }
    let rg = p.glazing_reflectance;
    let r =
        (floor_area_m2 * p.floor_reflectance + ceiling_area_m2 * p.shell_reflectance + w * rg) / a;
    let rfw = (floor_area_m2 * p.floor_reflectance + 0.5 * w * rg) / (floor_area_m2 + 0.5 * w);
    let rcw = (ceiling_area_m2 * p.shell_reflectance + 0.5 * w * rg) / (ceiling_area_m2 + 0.5 * w);
    let c = bre_c_coefficient(p.obstruction_angle_deg);
    (0.85 * w / (a * (1.0 - r)) * (c * rfw + 5.0 * rcw), a, r)
}

fn polygon_area(poly: &[[f64; 2]]) -> f64 {
    let n = poly.len();
    let mut s = 0.0;
    for i in 0..n {
        let a = poly[i];
        let b = poly[(i + 1) % n];
        s += a[0] * b[1] - b[0] * a[1];
    }
    0.5 * s
}

/// Opening area: integral of the clear height under the shell along the footprint perimeter.
pub fn side_opening_area(bvh: &Bvh, footprint: &[[f64; 2]], floor_z_m: f64) -> f64 {
    let n = footprint.len();
    let orient = polygon_area(footprint).signum();
    let mut w = 0.0;
    for i in 0..n {
        let a = footprint[i];
        let b = footprint[(i + 1) % n];
        let e = [b[0] - a[0], b[1] - a[1]];
        let len = (e[0] * e[0] + e[1] * e[1]).sqrt();
        if len <= 0.0 {
            continue;
        }
        // Inward normal: left of the edge for counter-clockwise polygons.
        let inw = [-e[1] / len * orient, e[0] / len * orient];
        let k = ((len / 0.25).ceil() as usize).clamp(1, 100_000);
        for s in 0..k {
            let f = (s as f64 + 0.5) / k as f64;
            let o = [
                a[0] + f * e[0] + 1e-4 * inw[0],
                a[1] + f * e[1] + 1e-4 * inw[1],
                floor_z_m,
            ];
            if let Some((t, _)) = bvh.closest_hit(o, [0.0, 0.0, 1.0], f64::INFINITY) {
                w += t * len / k as f64;
            }
        }
    }
    w
}

/// Daylight factor at upward-facing `points` under the shell (`shell_vertices`,
/// `shell_triangles`, `bvh` built from them) with curtain walls around `footprint`.
/// With `footprint = None` there are no walls (SC only through open sides, IRC = 0).
pub fn daylight_factor(
    points: &[[f64; 3]],
    shell_vertices: &[[f64; 3]],
    shell_triangles: &[[u32; 3]],
    bvh: &Bvh,
    footprint: Option<&[[f64; 2]]>,
    p: &DaylightParams,
    monitor: &dyn Monitor,
) -> Result<DaylightResult, DaylightError> {
    if points.is_empty() {
        return Err(DaylightError::NoPoints);
    }
    for (name, v) in [
        ("side_transmittance", p.side_transmittance),
        ("shell_reflectance", p.shell_reflectance),
        ("floor_reflectance", p.floor_reflectance),
        ("glazing_reflectance", p.glazing_reflectance),
    ] {
        if !(0.0..=1.0).contains(&v) {
            return Err(DaylightError::BadParam {
                name,
                value: v,
                hint: "use 0..=1",
            });
        }
    }
    if !(0.0..=80.0).contains(&p.obstruction_angle_deg) {
        return Err(DaylightError::BadParam {
            name: "obstruction_angle_deg",
            value: p.obstruction_angle_deg,
            hint: "use 0..=80",
        });
    }
    if !p.floor_z_m.is_finite() {
        return Err(DaylightError::BadParam {
            name: "floor_z_m",
            value: p.floor_z_m,
            hint: "finite",
        });
    }
    let sky = cie_overcast_sky(p.subdivision, 1.0)?;
    let opts = RayOptions {
        rays_per_patch_axis: p.rays_per_patch_axis,
        offset_m: 1e-3,
    };
    let up = vec![[0.0, 0.0, 1.0]; points.len()];
    let enc = footprint.map(|f| Enclosure::from_shell(f, shell_vertices, p.side_transmittance));
    let e = irradiation_at_monitored(points, &up, Some(bvh), &sky, &opts, enc.as_ref(), monitor)?;
    let e0 = irradiation_at(&[[0.0; 3]], &[[0.0, 0.0, 1.0]], None, &sky, &opts, None)?[0];
    let sc: Vec<f64> = e.iter().map(|x| 100.0 * x / e0).collect();
    let (irc, a, r, w) = match footprint {
        Some(f) => {
            let w = side_opening_area(bvh, f, p.floor_z_m);
            let floor = polygon_area(f).abs();
            let ceil: f64 = shell_triangles
                .iter()
                .filter_map(|t| {
                    let v: Vec<[f64; 3]> = t
                        .iter()
                        .filter_map(|&i| shell_vertices.get(i as usize).copied())
                        .collect();
                    (v.len() == 3).then(|| {
                        let e1 = [v[1][0] - v[0][0], v[1][1] - v[0][1], v[1][2] - v[0][2]];
                        let e2 = [v[2][0] - v[0][0], v[2][1] - v[0][1], v[2][2] - v[0][2]];
                        let c = [
                            e1[1] * e2[2] - e1[2] * e2[1],
                            e1[2] * e2[0] - e1[0] * e2[2],
                            e1[0] * e2[1] - e1[1] * e2[0],
                        ];
                        0.5 * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()
                    })
                })
                .sum();
            let (irc, a, r) = split_flux_irc(w, floor, ceil, p);
            (irc * p.side_transmittance, a, r, w)
        }
        None => (0.0, 0.0, 0.0, 0.0),
    };
    let df: Vec<f64> = sc.iter().map(|s| s + irc).collect();
    let mean = df.iter().sum::<f64>() / df.len() as f64;
    let min = df.iter().copied().fold(f64::INFINITY, f64::min);
    Ok(DaylightResult {
        df_percent: df,
        sc_percent: sc,
        irc_percent: irc,
        mean_df_percent: mean,
        min_df_percent: min,
        window_area_m2: w,
        total_area_m2: a,
        mean_reflectance: r,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::monitor::Unmonitored;

    fn plate(z: f64, h: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        (
            vec![[-h, -h, z], [h, -h, z], [h, h, z], [-h, h, z]],
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    #[test]
    fn sky_component_under_plate() {
        // Reference: 36.2 % sky component for a point 5 m under a 10 x 10 m opaque plate, CIE
        // overcast sky, no glazing (numerical integration below; Radiance 36.24 %, radiance::tests).
        let (v, t) = plate(5.0, 5.0);
        let b = Bvh::build(&v, &t).unwrap();
        // Independent re-integration (4000 x 4000 midpoint rule in theta, phi, python): 36.201 %.
        // Default (MF:2, 4x4 rays per patch) within 1 %; MF:4 within 0.1 % absolute.
        for (sub, tol) in [
            (SkySubdivision::Reinhart { mf: 2 }, 0.362),
            (SkySubdivision::Reinhart { mf: 4 }, 0.1),
        ] {
            let p = DaylightParams {
                side_transmittance: 1.0,
                subdivision: sub,
                ..Default::default()
            };
            let r =
                daylight_factor(&[[0.0, 0.0, 0.0]], &v, &t, &b, None, &p, &Unmonitored).unwrap();
            eprintln!("SC under plate {sub:?} = {:.3} %", r.sc_percent[0]);
            assert!((r.sc_percent[0] - 36.2).abs() < tol, "{}", r.sc_percent[0]);
            assert_eq!(r.irc_percent, 0.0);
        }
    }

    #[test]
    fn split_flux_box_matches_hand_calculation() {
        // Flat 10 x 10 m roof at 3 m over a 10 x 10 m footprint, glazed all round.
        // By hand: W = 40 m * 3 m = 120, A = 100 + 100 + 120 = 320,
        // R = (100*0.2 + 100*0.5 + 120*0.1)/320 = 82/320 = 0.25625,
        // Rfw = (20 + 6)/160 = 0.1625, Rcw = (50 + 6)/160 = 0.35, C = 39 (no obstruction),
        // IRC = 0.85*120/(320*0.74375) * (39*0.1625 + 5*0.35) = 0.428571.. * 8.0875 = 3.4661 %,
        // times tau = 0.7 -> 2.4263 %.
        let (v, t) = plate(3.0, 5.0);
        let b = Bvh::build(&v, &t).unwrap();
        let fp = [[-5.0, -5.0], [5.0, -5.0], [5.0, 5.0], [-5.0, 5.0]];
        let w = side_opening_area(&b, &fp, 0.0);
        assert!((w - 120.0).abs() < 1e-6, "{w}");
        let p = DaylightParams::default();
        let r =
            daylight_factor(&[[0.0, 0.0, 0.0]], &v, &t, &b, Some(&fp), &p, &Unmonitored).unwrap();
        let irc_hand: f64 =
            0.85 * 120.0 / (320.0 * (1.0 - 82.0 / 320.0)) * (39.0 * 0.1625 + 5.0 * 0.35) * 0.7;
        assert!((irc_hand - 2.4263).abs() < 1e-3);
        assert!((r.irc_percent - irc_hand).abs() < 1e-9, "{}", r.irc_percent);
        assert!((r.total_area_m2 - 320.0).abs() < 1e-6);
        // The SC through tau = 0.7 glazing must be 0.7 x the open-sided SC (every visible ray
        // leaves through the walls below roof height).
        let open = daylight_factor(
            &[[0.0, 0.0, 0.0]],
            &v,
            &t,
            &b,
            None,
            &DaylightParams {
                side_transmittance: 1.0,
                ..p
            },
            &Unmonitored,
        )
        .unwrap();
        assert!((r.sc_percent[0] - 0.7 * open.sc_percent[0]).abs() < 1e-9);
        assert!((r.df_percent[0] - r.sc_percent[0] - r.irc_percent).abs() < 1e-12);
    }

    #[test]
    fn c_table_and_bad_params() {
        assert_eq!(bre_c_coefficient(0.0), 39.0);
        assert_eq!(bre_c_coefficient(25.0), 28.0);
        assert_eq!(bre_c_coefficient(80.0), 5.0);
        let (v, t) = plate(3.0, 5.0);
        let b = Bvh::build(&v, &t).unwrap();
        let p = DaylightParams {
            floor_reflectance: 1.5,
            ..Default::default()
        };
        assert!(matches!(
            daylight_factor(&[[0.0; 3]], &v, &t, &b, None, &p, &Unmonitored),
            Err(DaylightError::BadParam {
                name: "floor_reflectance",
                ..
            })
        ));
        assert_eq!(
            daylight_factor(
                &[],
                &v,
                &t,
                &b,
                None,
                &DaylightParams::default(),
                &Unmonitored
            ),
            Err(DaylightError::NoPoints)
        );
    }
}
