//! Tests of the EN ISO 52016-1 hourly kernel against analytic solutions (steady state of the
//! network, transient conduction in a plane wall) and its own energy balance.

use super::model::{H_CE_W_M2K, H_RI_W_M2K, MIN_NATURAL_CONVECTION_W_M2K};
use super::*;
use crate::kernels::analysis::energy::{EnergyError, GlassConvection, RHO_C_AIR_J_M3K};

const CONCRETE: Layer = Layer {
    thickness_m: 0.2,
    conductivity_w_mk: 2.0,
    density_kg_m3: 2400.0,
    heat_capacity_j_kgk: 1000.0,
};

/// A face under the sky with neither sun nor long-wave exchange: only the convective film.
const BARE: Exterior<'static> = Exterior {
    solar_absorptance: 0.0,
    emissivity: 0.0,
    sky_view_factor: 0.0,
    irradiance_w_m2: None,
    wind_m_s: None,
    wind_convection: WindConvection::Iso6946,
};

fn zone(elements: Vec<Element>) -> Zone {
    Zone {
        elements,
        air_heat_capacity_j_k: 0.0,
        ventilation_w_k: 0.0,
        heating_setpoint_c: 20.0,
        cooling_setpoint_c: 26.0,
        max_heating_w: f64::INFINITY,
        max_cooling_w: f64::INFINITY,
        gains_convective_fraction: 0.5,
        solar: SolarTarget::Area,
        node_spacing_m: 0.02,
    }
}

fn constant(n: usize, v: f64) -> Vec<f64> {
    vec![v; n]
}

/// The zone's year in outdoor temperatures `te` with no sky loss, no sun and no gains.
fn in_still_air(z: &Zone, te: &[f64], options: &Options) -> Result<Year, EnergyError> {
    let zero = constant(te.len(), 0.0);
    simulate(
        z,
        &Climate {
            outdoor_c: te,
            sky_difference_k: &zero,
            transmitted_solar_w: &zero,
            internal_gains_w: &zero,
        },
        options,
    )
}

#[test]
fn steady_state_equals_the_series_conductances() {
    // A layered wall (0.2 m concrete, R 0.1 m2K/W) and a light panel whose U leaves the same
    // R_c = 0.1 between its faces, both vertical, bare outside (h_ce 20, no long-wave): both
    // inside faces see the same series from the air to outdoors, so they share one temperature,
    // exchange no radiation, and the air held at 20 °C in a constant 0 °C loses, analytically,
    // sum(A) dT / (1/h_ci + R_c + 1/h_ce) + H_ve dT, with H_ve = rho c n V / 3600 (0.5 ACH of
    // 500 m3). U with the standard's films for the panel: 1 / (1/(2.5 + 5.13) + 0.1 + 1/20).
    let r_si = 1.0 / (2.5 + H_RI_W_M2K);
    let u_panel = 1.0 / (r_si + 0.1 + 1.0 / H_CE_W_M2K);
    let mut z = zone(vec![
        Element {
            area_m2: 50.0,
            inside: HeatFlow::Horizontal,
            inside_convection: InsideConvection::Standard,
            body: Body::Layers(vec![CONCRETE]),
            outside: Outside::Air(BARE),
        },
        Element {
            area_m2: 30.0,
            inside: HeatFlow::Horizontal,
            inside_convection: InsideConvection::Standard,
            body: Body::Light { u_w_m2k: u_panel },
            outside: Outside::Air(BARE),
        },
    ]);
    let h_ve = RHO_C_AIR_J_M3K * 0.5 * 500.0 / 3600.0;
    z.ventilation_w_k = h_ve;
    z.air_heat_capacity_j_k = RHO_C_AIR_J_M3K * 500.0;
    let n = 24 * 60;
    let te = constant(n, 0.0);
    let year = in_still_air(&z, &te, &Options::default()).unwrap();
    let expected = 80.0 * 20.0 / (1.0 / 2.5 + 0.1 + 1.0 / H_CE_W_M2K) + h_ve * 20.0;
    let got = *year.heating_w.last().unwrap();
    assert!(
        (got - expected).abs() <= 1e-6 * expected,
        "{got} W against {expected} W"
    );
    assert!((year.air_temperature_c[n - 1] - 20.0).abs() < 1e-9);
}

#[test]
fn the_tarp_coefficients_by_hand() {
    // Walton's TARP as the EnergyPlus Engineering Reference gives it, worked by hand: vertical
    // 1.31 |dT|^(1/3); unstable 9.482 |dT|^(1/3) / (7.238 - |cos|); stable 1.810 |dT|^(1/3) /
    // (1.382 + |cos|). 8^(1/3) = 2, 27^(1/3) = 3.
    let cases = [
        // A wall 8 K warmer or colder than the air: 1.31 x 2.
        (8.0, 0.0, 2.62),
        (-8.0, 0.0, 2.62),
        // A floor (facing up) 8 K warmer: unstable, 18.964 / 6.238.
        (8.0, 1.0, 3.040_077),
        // The same floor 8 K colder: stable, 3.62 / 2.382.
        (-8.0, 1.0, 1.519_731),
        // A ceiling (facing down) 27 K colder: unstable, 28.446 / 6.238.
        (-27.0, -1.0, 4.560_115),
        // A ceiling 1 K warmer: stable, 1.810 / 2.382.
        (1.0, -1.0, 0.759_866),
        // EnergyPlus's own unit test of the unstable form: dT 1, cos 1 gives 1.520.
        (1.0, 1.0, 1.520_038),
        // A 45 degree face up, 1 K warmer: 9.482 / (7.238 - 0.707107).
        (1.0, std::f64::consts::FRAC_1_SQRT_2, 1.451_869),
    ];
    for (dt, cos_up, expected) in cases {
        let got = tarp_natural_convection_w_m2k(dt, cos_up);
        assert!(
            (got - expected).abs() < 2e-6,
            "dT {dt}, cos {cos_up}: {got} against {expected}"
        );
    }
    // No temperature difference: the floor of 0.1 W/m2K.
    assert_eq!(tarp_natural_convection_w_m2k(0.0, 0.0), 0.1);
    assert_eq!(MIN_NATURAL_CONVECTION_W_M2K, 0.1);
    // The element's position gives the face's normal.
    assert_eq!(HeatFlow::Upward.inside_normal_cos_up(), -1.0);
    assert_eq!(HeatFlow::Horizontal.inside_normal_cos_up(), 0.0);
    assert_eq!(HeatFlow::Downward.inside_normal_cos_up(), 1.0);
}

#[test]
fn the_doe2_coefficients_by_hand() {
    // The EnergyPlus Engineering Reference's DOE-2 model worked by hand: h_n + R_f (sqrt(h_n^2 +
    // (a v^b)^2) - h_n), a v^b = 3.26 v^0.89 windward, 3.55 v^0.617 leeward.
    // Glass (R_f 1) on a wall 8 K above the outdoor air (h_n 2.62) in 2 m/s, half windward:
    // 3.26 x 2^0.89 = 6.04147, 3.55 x 2^0.617 = 5.44467; (6.58501 + 6.04217) / 2.
    let got = doe2_convection_w_m2k(8.0, 0.0, 2.0, 1.0, 0.5);
    assert!((got - 6.313_589).abs() < 2e-6, "{got}");
    // A smooth roof (R_f 1.11, facing up, windward) 8 K above the air (unstable, h_n
    // 3.040077) in 1 m/s: 3.040077 + 1.11 (sqrt(3.040077^2 + 3.26^2) - 3.040077).
    let got = doe2_convection_w_m2k(8.0, 1.0, 1.0, 1.11, 1.0);
    assert!((got - 4.613_462).abs() < 2e-6, "{got}");
    // A medium rough roof (1.52) 8 K below the air (stable, h_n 3.62 / 2.382) in 3 m/s,
    // leeward: 3.55 x 3^0.617.
    let got = doe2_convection_w_m2k(-8.0, 1.0, 3.0, 1.52, 0.0);
    assert!((got - 10.085_981).abs() < 2e-6, "{got}");
    // Still air at the air's temperature: the floor of 0.1.
    assert_eq!(doe2_convection_w_m2k(0.0, 0.0, 0.0, 1.0, 0.5), 0.1);
}

#[test]
fn steady_state_with_natural_convection_equals_the_one_pane_balance() {
    // One vertical pane, the zone's only face (so no inside radiation: a single face exchanges
    // none with itself), bare outside (h_ce 20, no long-wave), R_c between its faces, the air
    // held at 20 °C in a constant 0 °C (and at 26 °C in a constant 46 °C). Steady state: the
    // heating is A U (20 - 0), U from the inside balance h_c(T_g) (T_i - T_g) = (T_g - T_e) /
    // (R_c + 1/20), h_c = 1.31 |T_g - T_i|^(1/3). The 5R1C kernel's
    // `glazing_u_with_inside_convection` solves that balance on its own (bisection), given a
    // rated U whose films leave the same R_c + 1/20 outside the inside film, and emissivity 0
    // for no radiative part.
    //
    // Tolerance, before the run: the bisection is exact to 1e-15 K; the hourly lag converges
    // by a factor under 1/3 an hour (d ln h_c / d ln h_c' = -(1/3) R_out / (1/h_c + R_out)),
    // so after 60 days it is at the fixed point; 1e-9 relative.
    use crate::kernels::analysis::energy::glazing_u_with_inside_convection;
    let r_c = 0.1;
    let r_si = 1.0 / (2.5 + H_RI_W_M2K);
    let u_52016 = 1.0 / (r_si + r_c + 1.0 / H_CE_W_M2K);
    // The 5R1C kernel's rated U holds EN 673's inside film 1/8 and R_se 0.04; with the outside
    // film given as 1/20 it leaves R_out = 1/U - 1/8 - 0.04 + 1/20 = r_c + 1/20.
    let u_rated = 1.0 / (1.0 / 8.0 + 0.04 + r_c);
    for update in [FilmUpdate::PreviousHour, FilmUpdate::Iterated] {
        for (t_e, t_i, heating) in [(0.0, 20.0, true), (46.0, 26.0, false)] {
            let mut z = zone(vec![Element {
                area_m2: 40.0,
                inside: HeatFlow::Horizontal,
                inside_convection: InsideConvection::Natural,
                body: Body::Light { u_w_m2k: u_52016 },
                outside: Outside::Air(BARE),
            }]);
            z.air_heat_capacity_j_k = RHO_C_AIR_J_M3K * 200.0;
            let n = 24 * 60;
            let te = constant(n, t_e);
            let options = Options {
                films: update,
                ..Options::default()
            };
            let year = in_still_air(&z, &te, &options).unwrap();
            let (u, _) = glazing_u_with_inside_convection(
                u_rated,
                Some(1.0 / H_CE_W_M2K),
                t_i,
                t_e,
                0.0,
                GlassConvection::Tarp,
            )
            .unwrap();
            let expected = 40.0 * u * (t_i - t_e).abs();
            let got = if heating {
                *year.heating_w.last().unwrap()
            } else {
                *year.cooling_w.last().unwrap()
            };
            assert!(
                (got - expected).abs() <= 1e-9 * expected,
                "{update:?}, {t_e} °C outdoors: {got} W against {expected} W"
            );
            assert!((year.air_temperature_c[n - 1] - t_i).abs() < 1e-9);
        }
    }
}

#[test]
fn the_sky_shares_by_hand() {
    // TARP's split (EnergyPlus Engineering Reference, "External Longwave Radiation"): a wall's
    // form factor 0.5 of which sqrt(0.5) at the sky, 0.353553; a roof 1; the form factor alone
    // unchanged. A plane tilted 30 degrees: F = (1 + cos 30) / 2 = 0.933013, F^(3/2) = 0.901221.
    use crate::kernels::analysis::energy::hall::{roof_sky_share, sky_share, SkyView};
    use crate::kernels::geometry::mesh::Mesh;
    assert!((sky_share(SkyView::Tarp, 0.5) - 0.353553).abs() < 1e-6);
    assert_eq!(sky_share(SkyView::Tarp, 1.0), 1.0);
    assert_eq!(sky_share(SkyView::FormFactor, 0.5), 0.5);
    let t = 30f64.to_radians();
    let plane = Mesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [10.0 * t.cos(), 0.0, 10.0 * t.sin()],
            [10.0 * t.cos(), 10.0, 10.0 * t.sin()],
            [0.0, 10.0, 0.0],
        ],
        &[vec![0, 1, 2, 3]],
    )
    .unwrap();
    assert!((roof_sky_share(&plane, SkyView::Tarp) - 0.901221).abs() < 1e-6);
    assert!((roof_sky_share(&plane, SkyView::FormFactor) - 0.933013).abs() < 1e-6);
}

#[test]
fn the_iso15099_window_coefficients_by_hand() {
    // ISO 15099:2003 8.3.2.2 (eqs. 54 to 59, the air's properties of its Annex B) worked by hand
    // (the Rayleigh number, then Nu, then Nu lambda / H): a vertical pane 7 K below 20 °C air,
    // 2.82 m high: T_m 291.40 K, Ra 1.6876e10 under Ra_cv 1.0627e11, laminar, Nu 0.56 Ra^(1/4),
    // h 1.824114; 10 m high, Ra 7.5253e11 above Ra_cv: 2.259124; a roof window (tilt 0) 8 K
    // above the air, a warm face facing down, 0.58 Ra^(1/5): 0.685399; 8 K below, a cold face
    // facing down, 0.13 Ra^(1/3): 3.152545; no difference: the 0.1 floor.
    for (surface, air, tilt, height, expected) in [
        (13.0, 20.0, 90.0, 2.82, 1.824114),
        (13.0, 20.0, 90.0, 10.0, 2.259124),
        (28.0, 20.0, 0.0, 2.0, 0.685399),
        (12.0, 20.0, 0.0, 2.0, 3.152545),
        (20.0, 20.0, 90.0, 3.0, MIN_NATURAL_CONVECTION_W_M2K),
    ] {
        let h = iso15099_window_convection_w_m2k(surface, air, tilt, height);
        assert!(
            (h - expected).abs() < 1e-6,
            "{surface} °C in {air} °C air, tilt {tilt}, {height} m: {h} against {expected}"
        );
    }
    // Taller windows in laminar flow have weaker films (Nu ~ H^(3/4), h ~ H^(-1/4)).
    let (low, high) = (
        iso15099_window_convection_w_m2k(13.0, 20.0, 90.0, 1.0),
        iso15099_window_convection_w_m2k(13.0, 20.0, 90.0, 2.0),
    );
    assert!(
        (low / high - 2f64.powf(0.25)).abs() < 1e-3,
        "{low} / {high}"
    );
}

#[test]
fn steady_state_with_iso15099_windows_equals_the_one_pane_balance() {
    // As the TARP pane above, with the pane's inside film by ISO 15099: the air held at 20 °C in
    // a constant 0 °C; at steady state h(T_g) (T_i - T_g) = (T_g - T_e) / (R_c + 1/20), solved
    // here by bisection on T_g, gives the heating A (T_g - T_e) / (R_c + 1/20). Tolerance,
    // before the run: as the TARP pane's, 1e-9 relative (the lag contracts by under 1/4 an
    // hour in laminar flow).
    let (r_c, t_e, t_i, height) = (0.1, 0.0, 20.0, 2.5);
    let r_out = r_c + 1.0 / H_CE_W_M2K;
    let r_si = 1.0 / (2.5 + H_RI_W_M2K);
    let mut z = zone(vec![Element {
        area_m2: 40.0,
        inside: HeatFlow::Horizontal,
        inside_convection: InsideConvection::Iso15099Window { height_m: height },
        body: Body::Light {
            u_w_m2k: 1.0 / (r_si + r_c + 1.0 / H_CE_W_M2K),
        },
        outside: Outside::Air(BARE),
    }]);
    z.air_heat_capacity_j_k = RHO_C_AIR_J_M3K * 200.0;
    let n = 24 * 60;
    let year = in_still_air(&z, &constant(n, t_e), &Options::default()).unwrap();
    let (mut lo, mut hi) = (t_e, t_i);
    for _ in 0..200 {
        let t_g = 0.5 * (lo + hi);
        let inside = iso15099_window_convection_w_m2k(t_g, t_i, 90.0, height) * (t_i - t_g);
        if inside > (t_g - t_e) / r_out {
            lo = t_g;
        } else {
            hi = t_g;
        }
    }
    let expected = 40.0 * (0.5 * (lo + hi) - t_e) / r_out;
    let got = *year.heating_w.last().unwrap();
    assert!(
        (got - expected).abs() <= 1e-9 * expected,
        "{got} W against {expected} W"
    );
}

/// The roots of `zeta tan zeta = bi`, one in each `((k - 1) pi, (k - 1) pi + pi / 2)`.
fn plane_wall_eigenvalues(bi: f64, terms: usize) -> Vec<f64> {
    use std::f64::consts::PI;
    (0..terms)
        .map(|k| {
            let (mut lo, mut hi) = (k as f64 * PI, k as f64 * PI + 0.5 * PI - 1e-12);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid * mid.tan() < bi {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        })
        .collect()
}

#[test]
fn a_slab_after_a_step_outdoors_follows_the_series_solution() {
    // A 0.3 m concrete slab (k 2.0, rho c 2.4e6), bare outside face (h 20 W/m2K, Bi = h L / k
    // = 3), adiabatic inside (no air capacity, no ventilation, one face: the air node follows
    // it), at 0 °C when the outdoor air steps to 10 °C. Incropera and DeWitt, Fundamentals of
    // Heat and Mass Transfer, eqs. 5.39 to 5.42: at the adiabatic face
    // theta* = sum C_n exp(-zeta_n^2 Fo), C_n = 4 sin zeta_n / (2 zeta_n + sin 2 zeta_n),
    // zeta_n tan zeta_n = Bi, Fo = alpha t / L^2.
    //
    // Tolerance, before the run: implicit Euler's error on the slowest mode, of decay x =
    // zeta_1^2 alpha dt / L^2 = 0.047 per hour, is at most x C_1 / (2e) = 1.1 % of the step; the
    // second mode's (x = 0.48) is under 0.2 % from 12 h; 15 sub-layers of 0.02 m move the
    // eigenvalues by (zeta dx / L)^2 / 12, under 0.1 %. So 1.5 % of the step (0.15 K) from 12 h.
    let (l, k, rho_c, h) = (0.3, 2.0, 2.4e6, 20.0);
    let mut z = zone(vec![Element {
        area_m2: 1.0,
        inside: HeatFlow::Horizontal,
        inside_convection: InsideConvection::Standard,
        body: Body::Layers(vec![Layer {
            thickness_m: l,
            conductivity_w_mk: k,
            density_kg_m3: 2400.0,
            heat_capacity_j_kgk: 1000.0,
        }]),
        outside: Outside::Air(BARE),
    }]);
    z.max_heating_w = 0.0;
    z.max_cooling_w = 0.0;
    let n = 240;
    let te = constant(n, 10.0);
    let year = in_still_air(
        &z,
        &te,
        &Options {
            initial_temperature_c: Some(0.0),
            warmup_days: 0,
            ..Options::default()
        },
    )
    .unwrap();
    let zetas = plane_wall_eigenvalues(h * l / k, 40);
    let alpha = k / rho_c;
    let mut worst: f64 = 0.0;
    for (i, &t) in year.air_temperature_c.iter().enumerate() {
        let time_s = (i + 1) as f64 * 3600.0;
        let fo = alpha * time_s / (l * l);
        let theta_star: f64 = zetas
            .iter()
            .map(|&z| 4.0 * z.sin() / (2.0 * z + (2.0 * z).sin()) * (-z * z * fo).exp())
            .sum();
        let exact = 10.0 - 10.0 * theta_star;
        if i + 1 >= 12 {
            worst = worst.max((t - exact).abs());
        }
    }
    eprintln!("step response: worst {worst} K");
    assert!(worst <= 0.15, "worst difference {worst} K");
}

/// The film coefficients the test writes down itself: EN ISO 6946 Annex C.3 in the wind, or
/// DOE-2 on a vertical face (`sqrt(h_n^2 + (a v^b)^2)` on glass, h_n = 1.31 |dT|^(1/3) at the
/// outer face's temperature `t_s`, windward 3.26 v^0.89 and leeward 3.55 v^0.617 by their
/// shares), else the standard's 20 + eps 4 sigma (273.15 K)^3.
fn films(x: &Exterior, h: usize, t_e: f64, t_s: f64) -> (f64, f64) {
    let sigma = 5.670_374_419e-8;
    let h_re = x.emissivity * 4.0 * sigma * (t_e + 273.15).powi(3);
    match (x.wind_m_s, x.wind_convection) {
        (Some(v), WindConvection::Iso6946) => (4.0 + 4.0 * v[h], h_re),
        (
            Some(v),
            WindConvection::Doe2 {
                roughness_multiplier,
                windward_share,
            },
        ) => {
            assert_eq!(roughness_multiplier, 1.0, "the test's DOE-2 is glass's");
            let h_n = 1.31 * (t_s - t_e).abs().cbrt();
            let windward = (h_n.powi(2) + (3.26 * v[h].powf(0.89)).powi(2)).sqrt();
            let leeward = (h_n.powi(2) + (3.55 * v[h].powf(0.617)).powi(2)).sqrt();
            let h_c = windward_share * windward + (1.0 - windward_share) * leeward;
            (h_c.max(0.1), h_re)
        }
        (None, _) => (20.0, x.emissivity * 4.0 * sigma * 273.15f64.powi(3)),
    }
}

#[test]
fn every_hour_the_flows_in_equal_the_heat_stored() {
    // A zone with every kind of boundary: a sunny roof in the wind with its sky loss, a window,
    // a slab with ISO 13790's b = 0.5 below, a wall to the ground, gains, solar on the floor,
    // ventilation, heating and cooling; the window's and the slab's inside convection natural
    // (TARP), the window's outside DOE-2's, the hour's films from the previous hour's
    // temperatures. Each hour the heat the
    // boundaries, the gains, the sun and the plant bring, from the node temperatures, must
    // equal sum C dtheta / dt; and the air node's own balance, with the inside films written
    // down here from the previous hour's temperatures, must hold.
    let n = 24 * 14;
    let te: Vec<f64> = (0..n)
        .map(|h| 8.0 + 9.0 * (h as f64 * 0.2618).sin())
        .collect();
    let sun: Vec<f64> = (0..n)
        .map(|h| 700.0 * (h as f64 * 0.2618).sin().max(0.0))
        .collect();
    let wind: Vec<f64> = (0..n)
        .map(|h| 1.0 + (h as f64 * 0.7).cos().abs() * 3.0)
        .collect();
    let sky: Vec<f64> = (0..n)
        .map(|h| 12.0 + 3.0 * (h as f64 * 0.1).cos())
        .collect();
    let transmitted: Vec<f64> = sun.iter().map(|s| 20.0 * s).collect();
    let gains: Vec<f64> = (0..n)
        .map(|h| if h % 24 > 8 { 3000.0 } else { 0.0 })
        .collect();
    let roof_x = Exterior {
        solar_absorptance: 0.7,
        emissivity: 0.9,
        sky_view_factor: 1.0,
        irradiance_w_m2: Some(&sun),
        wind_m_s: Some(&wind),
        wind_convection: WindConvection::Iso6946,
    };
    let window_x = Exterior {
        solar_absorptance: 0.0,
        emissivity: 0.837,
        sky_view_factor: 0.5,
        irradiance_w_m2: None,
        wind_m_s: Some(&wind),
        wind_convection: WindConvection::Doe2 {
            roughness_multiplier: 1.0,
            windward_share: 0.5,
        },
    };
    // The window's inside film by TARP, then by ISO 15099 (2.5 m high): the zone's balance
    // holds for both; the air node's is written down for TARP's.
    for window in [
        InsideConvection::Natural,
        InsideConvection::Iso15099Window { height_m: 2.5 },
    ] {
        let mut z = zone(vec![
            Element {
                area_m2: 100.0,
                inside: HeatFlow::Upward,
                inside_convection: InsideConvection::Standard,
                body: Body::Layers(vec![
                    Layer {
                        thickness_m: 0.05,
                        conductivity_w_mk: 0.038,
                        density_kg_m3: 20.0,
                        heat_capacity_j_kgk: 1450.0,
                    },
                    CONCRETE,
                ]),
                outside: Outside::Air(roof_x),
            },
            Element {
                area_m2: 40.0,
                inside: HeatFlow::Horizontal,
                inside_convection: window,
                body: Body::Light { u_w_m2k: 5.8 },
                outside: Outside::Air(window_x),
            },
            Element {
                area_m2: 100.0,
                inside: HeatFlow::Downward,
                inside_convection: InsideConvection::Natural,
                body: Body::Layers(vec![CONCRETE]),
                outside: Outside::Adjusted {
                    conductance_w_m2k: 2.0,
                    b_factor: 0.5,
                },
            },
            Element {
                area_m2: 30.0,
                inside: HeatFlow::Horizontal,
                inside_convection: InsideConvection::Standard,
                body: Body::Layers(vec![CONCRETE]),
                outside: Outside::Ground {
                    conductance_w_m2k: 1.5,
                    temperature_c: 11.0,
                },
            },
        ]);
        z.air_heat_capacity_j_k = RHO_C_AIR_J_M3K * 400.0;
        z.ventilation_w_k = 60.0;
        z.cooling_setpoint_c = 21.0;
        z.solar = SolarTarget::Floor {
            element: 2,
            absorptance: 0.7,
        };
        let climate = Climate {
            outdoor_c: &te,
            sky_difference_k: &sky,
            transmitted_solar_w: &transmitted,
            internal_gains_w: &gains,
        };
        let year = simulate(
            &z,
            &climate,
            &Options {
                keep_nodes: true,
                films: FilmUpdate::PreviousHour,
                ..Options::default()
            },
        )
        .unwrap();
        // The low-rank update of the films against factoring every hour's matrix afresh.
        let plain = simulate(
            &z,
            &climate,
            &Options {
                factor_every_hour: true,
                films: FilmUpdate::PreviousHour,
                ..Options::default()
            },
        )
        .unwrap();
        for h in 0..n {
            for (a, b) in [
                (year.heating_w[h], plain.heating_w[h]),
                (year.cooling_w[h], plain.cooling_w[h]),
                (year.air_temperature_c[h], plain.air_temperature_c[h]),
                (
                    year.mean_radiant_temperature_c[h],
                    plain.mean_radiant_temperature_c[h],
                ),
            ] {
                assert!(
                    (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                    "hour {h}: {a} against {b}"
                );
            }
        }
        assert!(
            year.heating_kwh > 0.0 && year.cooling_kwh > 0.0,
            "{} / {}",
            year.heating_kwh,
            year.cooling_kwh
        );
        let nodes = year.node_temperatures_c.as_ref().unwrap();
        let net = &year.network;
        for h in 1..n {
            let (now, before) = (&nodes[h], &nodes[h - 1]);
            let stored: f64 = net
                .capacity_j_k
                .iter()
                .zip(now.iter().zip(before))
                .map(|(c, (a, b))| c * (a - b) / 3600.0)
                .sum();
            let t_air = now[net.air];
            let mut terms = vec![
                z.ventilation_w_k * (te[h] - t_air),
                gains[h],
                transmitted[h],
                year.heating_w[h],
                -year.cooling_w[h],
            ];
            for en in &net.elements {
                let a = en.area_m2;
                let t_s = now[en.outer];
                terms.push(match z.elements[en.element].outside {
                    Outside::Air(x) => {
                        let (h_ce, h_re) = films(&x, h, te[h], before[en.outer]);
                        (h_ce + h_re) * a * (te[h] - t_s)
                            + x.solar_absorptance * x.irradiance_w_m2.map_or(0.0, |i| i[h]) * a
                            - x.sky_view_factor * h_re * a * sky[h]
                    }
                    Outside::Adjusted {
                        conductance_w_m2k,
                        b_factor,
                    } => {
                        conductance_w_m2k * a * (b_factor * te[h] + (1.0 - b_factor) * t_air - t_s)
                    }
                    Outside::Ground {
                        conductance_w_m2k,
                        temperature_c,
                    } => conductance_w_m2k * a * (temperature_c - t_s),
                    Outside::Adiabatic => 0.0,
                });
            }
            let inflow: f64 = terms.iter().sum();
            let scale: f64 = terms.iter().map(|t| t.abs()).sum::<f64>() + stored.abs();
            assert!(
                (inflow - stored).abs() <= 1e-9 * scale,
                "hour {h}: in {inflow} W, stored {stored} W"
            );
        }
        if window != InsideConvection::Natural {
            continue;
        }
        // The air node's balance: C_air dtheta_air / dt = sum h_c A (theta_s - theta_air) + H_ve
        // (theta_e - theta_air) + the convective gains + heating - cooling, the roof's and the
        // ground wall's h_c the standard's 5.0 and 2.5, the window's (vertical) and the slab's
        // (facing up) TARP written down here, from the previous hour's temperatures, or with the
        // films iterated from the hour's own (to 1e-9 of each film: 1e-8 of the flows).
        let tarp = |dt: f64, facing_up: bool| -> f64 {
            let c = dt.abs().cbrt();
            let h = match (facing_up, dt > 0.0) {
                (false, _) => 1.31 * c,
                (true, true) => 9.482 * c / (7.238 - 1.0),
                (true, false) => 1.810 * c / (1.382 + 1.0),
            };
            h.max(0.1)
        };
        let iterated = simulate(
            &z,
            &climate,
            &Options {
                keep_nodes: true,
                films: FilmUpdate::Iterated,
                ..Options::default()
            },
        )
        .unwrap();
        for (run, lagged, tolerance) in [(&year, true, 1e-9), (&iterated, false, 1e-8)] {
            let nodes = run.node_temperatures_c.as_ref().unwrap();
            for h in 1..n {
                let (now, before) = (&nodes[h], &nodes[h - 1]);
                let films_at = if lagged { before } else { now };
                let t_air = now[net.air];
                let mut terms = vec![
                    z.ventilation_w_k * (te[h] - t_air),
                    z.gains_convective_fraction * gains[h],
                    run.heating_w[h],
                    -run.cooling_w[h],
                ];
                for en in &net.elements {
                    let d = films_at[en.inner] - films_at[net.air];
                    let h_c = match en.element {
                        0 => 5.0,
                        1 => tarp(d, false),
                        2 => tarp(d, true),
                        _ => 2.5,
                    };
                    terms.push(h_c * en.area_m2 * (now[en.inner] - t_air));
                }
                let stored = z.air_heat_capacity_j_k * (now[net.air] - before[net.air]) / 3600.0;
                let inflow: f64 = terms.iter().sum();
                let scale: f64 = terms.iter().map(|t| t.abs()).sum::<f64>() + stored.abs();
                assert!(
                    (inflow - stored).abs() <= tolerance * scale,
                    "lagged {lagged}, hour {h}: air in {inflow} W, stored {stored} W"
                );
            }
        }
    }
}

#[test]
fn zero_areas_zero_gains_and_heating_only_give_finite_years() {
    // A window of no area, no sun, no gains, heated only: the element without area has no
    // nodes, the year is finite, never cooled, and the air sits at the set point whenever
    // heated (the unit response's power is exact in the linear network).
    let n = 24 * 30;
    let te: Vec<f64> = (0..n)
        .map(|h| 15.0 + 12.0 * (h as f64 * 0.2618).sin())
        .collect();
    let mut z = zone(vec![
        Element {
            area_m2: 0.0,
            inside: HeatFlow::Horizontal,
            inside_convection: InsideConvection::Standard,
            body: Body::Light { u_w_m2k: 5.8 },
            outside: Outside::Air(BARE),
        },
        Element {
            area_m2: 80.0,
            inside: HeatFlow::Upward,
            inside_convection: InsideConvection::Standard,
            body: Body::Layers(vec![CONCRETE]),
            outside: Outside::Air(BARE),
        },
        Element {
            area_m2: 80.0,
            inside: HeatFlow::Downward,
            inside_convection: InsideConvection::Standard,
            body: Body::Layers(vec![CONCRETE]),
            outside: Outside::Adiabatic,
        },
    ]);
    z.max_cooling_w = 0.0;
    z.air_heat_capacity_j_k = RHO_C_AIR_J_M3K * 300.0;
    let year = in_still_air(&z, &te, &Options::default()).unwrap();
    assert_eq!(year.network.elements.len(), 2);
    assert_eq!(year.cooling_kwh, 0.0);
    assert!(year.heating_kwh > 0.0);
    for (h, (&p, &t)) in year
        .heating_w
        .iter()
        .zip(&year.air_temperature_c)
        .enumerate()
    {
        assert!(p.is_finite() && t.is_finite(), "hour {h}");
        assert!(t > 20.0 - 1e-9, "hour {h}: {t} °C");
        if p > 0.0 {
            assert!((t - 20.0).abs() < 1e-9, "hour {h}: heated to {t} °C");
        }
    }
    assert!(year.operative_temperature_c.iter().all(|t| t.is_finite()));
    // No elements at all: the air alone, ventilated.
    let mut bare = zone(vec![]);
    bare.ventilation_w_k = 10.0;
    bare.air_heat_capacity_j_k = 1000.0;
    let alone = in_still_air(&bare, &te, &Options::default()).unwrap();
    assert!(alone.heating_w.iter().all(|p| p.is_finite()));
}

#[test]
fn a_zone_with_no_path_outdoors_is_refused_by_name() {
    // Air and an adiabatic light panel, no ventilation, no capacity: no node is held by
    // anything, so the hour cannot be solved.
    let z = zone(vec![Element {
        area_m2: 10.0,
        inside: HeatFlow::Horizontal,
        inside_convection: InsideConvection::Standard,
        body: Body::Light { u_w_m2k: 1.0 },
        outside: Outside::Adiabatic,
    }]);
    let zero = constant(24, 0.0);
    let r = in_still_air(&z, &zero, &Options::default());
    assert!(
        matches!(r, Err(EnergyError::SingularNetwork { .. })),
        "{r:?}"
    );
    let short = constant(3, 0.0);
    let r = simulate(
        &zone(vec![]),
        &Climate {
            outdoor_c: &zero,
            sky_difference_k: &short,
            transmitted_solar_w: &zero,
            internal_gains_w: &zero,
        },
        &Options::default(),
    );
    assert!(matches!(
        r,
        Err(EnergyError::LengthMismatch {
            name: "sky_difference_k",
            ..
        })
    ));
}

#[test]
fn doe2_films_out_of_range_are_refused_by_name() {
    // A roughness multiplier below glass's 1.0 or a windward share outside 0..=1.
    let wind = constant(24, 2.0);
    for (roughness_multiplier, windward_share, name) in [
        (0.5, 0.5, "roughness_multiplier"),
        (f64::NAN, 0.5, "roughness_multiplier"),
        (1.0, 1.5, "windward_share"),
    ] {
        let z = zone(vec![Element {
            area_m2: 10.0,
            inside: HeatFlow::Horizontal,
            inside_convection: InsideConvection::Standard,
            body: Body::Light { u_w_m2k: 5.8 },
            outside: Outside::Air(Exterior {
                wind_m_s: Some(&wind),
                wind_convection: WindConvection::Doe2 {
                    roughness_multiplier,
                    windward_share,
                },
                ..BARE
            }),
        }]);
        let r = in_still_air(&z, &constant(24, 0.0), &Options::default());
        assert!(
            matches!(r, Err(EnergyError::InvalidParameter { name: n, .. }) if n == name),
            "{r:?}"
        );
    }
}

mod hall {
    use super::super::hall_energy_iso52016;
    use crate::kernels::analysis::energy::energyplus::RoofLayers;
    use crate::kernels::analysis::energy::hall::tests::inputs;
    use crate::kernels::analysis::energy::hall::{
        Conditioning, GlazingFilm, GlazingInsideFilm, InsideConvectionModel, RoofFilm, SkyView,
    };
    use crate::kernels::test_support::{shipped_weather, tent};

    const ROOF: RoofLayers = RoofLayers {
        concrete_thickness_m: 0.1,
        concrete_conductivity_w_mk: 2.0,
        insulation_thickness_m: 0.05,
        insulation_conductivity_w_mk: 0.038,
    };

    #[test]
    fn the_tent_hall_by_the_hourly_method() {
        // The tent of the 5R1C's hall tests (400 m2 floor, 192 m2 of glazing) under the shipped
        // weather: the same enclosure and transmitted solar as the 5R1C's, a finite year with
        // both loads; heated only, never cooled and never below the set point; all glazed or
        // all opaque walls (an element of no area) give finite years too.
        let weather = shipped_weather();
        let shell = tent();
        let both = hall_energy_iso52016(&inputs(&shell, &weather), &ROOF).unwrap();
        let plain =
            crate::kernels::analysis::energy::hall::hall_energy(&inputs(&shell, &weather)).unwrap();
        assert!((both.enclosure.floor_area_m2 - 400.0).abs() < 1e-9);
        assert!((both.glazing_area_m2 - 192.0).abs() < 1e-9);
        assert_eq!(both.glazing_solar_kwh, plain.glazing_solar_kwh);
        assert!(both.year.heating_kwh > 0.0 && both.year.cooling_kwh > 0.0);
        let mut heated = inputs(&shell, &weather);
        heated.operation.conditioning = Conditioning::HeatingOnly;
        let heated = hall_energy_iso52016(&heated, &ROOF).unwrap();
        assert_eq!(heated.year.cooling_kwh, 0.0);
        assert!(heated
            .year
            .air_temperature_c
            .iter()
            .all(|t| *t > 18.0 - 1e-9));
        for fraction in [0.0, 1.0] {
            let mut walls = inputs(&shell, &weather);
            walls.construction.glazing_fraction = fraction;
            walls.construction.glazing_film = GlazingFilm::LocalWind;
            walls.construction.roof_film = RoofFilm::LocalWind;
            let y = hall_energy_iso52016(&walls, &ROOF).unwrap().year;
            assert!(y.heating_kwh.is_finite() && y.cooling_kwh.is_finite());
            assert!(y.operative_temperature_c.iter().all(|t| t.is_finite()));
        }
        // The same inputs, the same bits.
        let again = hall_energy_iso52016(&inputs(&shell, &weather), &ROOF).unwrap();
        assert_eq!(again.year.heating_w, both.year.heating_w);
        // The glazing's inside film by natural convection: its film now follows the hour, the
        // year is finite and repeats to the bit.
        let mut natural = inputs(&shell, &weather);
        natural.construction.glazing_inside_film = GlazingInsideFilm::NaturalConvection;
        natural.construction.glazing_film = GlazingFilm::LocalWind;
        let first = hall_energy_iso52016(&natural, &ROOF).unwrap().year;
        assert_eq!(first.network.natural.len(), 1);
        assert!(first.heating_kwh.is_finite() && first.cooling_kwh.is_finite());
        assert_ne!(first.heating_w, both.year.heating_w);
        let second = hall_energy_iso52016(&natural, &ROOF).unwrap().year;
        assert_eq!(first.heating_w, second.heating_w);
        assert_eq!(first.cooling_w, second.cooling_w);
        // EnergyPlus's TARP as it takes windows and the sky (`natural_iso15099`, `sky_view:
        // tarp`): every inside film follows the hour, the sky's share is smaller, the year is
        // finite and repeats to the bit.
        let mut eplus = inputs(&shell, &weather);
        eplus.construction.inside_convection = InsideConvectionModel::NaturalIso15099;
        eplus.construction.sky_view = SkyView::Tarp;
        let first = hall_energy_iso52016(&eplus, &ROOF).unwrap().year;
        assert_eq!(first.network.natural.len(), first.network.elements.len());
        assert!(first.heating_kwh.is_finite() && first.cooling_kwh.is_finite());
        let second = hall_energy_iso52016(&eplus, &ROOF).unwrap().year;
        assert_eq!(first.heating_w, second.heating_w);
        assert_eq!(first.cooling_w, second.cooling_w);
    }
}
