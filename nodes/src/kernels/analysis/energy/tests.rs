//! Tests of the ISO 13790 5R1C kernel. Expected values come from analytic solutions of the network,
//! EN ISO 6946 hand calculations, or RC_BuildingSimulator output (benches/peers/energy_rc.py).

use super::programs::{office, school, sports_hall, Calendar};
use super::*;

fn simple_zone() -> Zone {
    Zone {
        floor_area_m2: 100.0,
        volume_m3: 300.0,
        roof_area_m2: 100.0,
        roof_u_w_m2k: 0.5,
        glazing_area_m2: 20.0,
        glazing_u_w_m2k: 2.0,
        glazing_u_hourly_w_m2k: None,
        glazing_g_value: 0.6,
        other_opaque: vec![],
        infiltration_ach: 0.5,
        ventilation_ach: 0.0,
        heat_recovery_efficiency: 0.0,
        mass_class: MassClass::Medium,
        internal_mass: None,
        total_internal_area_m2: None,
        heating_setpoint_c: 20.0,
        cooling_setpoint_c: 26.0,
        max_heating_w: f64::INFINITY,
        max_cooling_w: f64::INFINITY,
    }
}

/// An outdoor temperature swinging by `amplitude` about `mean` with a period of about a day, °C.
fn daily_wave(n: usize, mean: f64, amplitude: f64) -> Vec<f64> {
    (0..n)
        .map(|h| mean + amplitude * (h as f64 * 0.26).sin())
        .collect()
}

/// A solar gain of `peak` W at midday and none at night, on the same period as [`daily_wave`].
fn daily_sun(n: usize, peak: f64) -> Vec<f64> {
    (0..n)
        .map(|h| peak * (h as f64 * 0.26).cos().max(0.0))
        .collect()
}

fn no_warmup(tm0: f64) -> SimOptions {
    SimOptions {
        initial_mass_temperature_c: Some(tm0),
        warmup_days: 0,
        start_hour_of_year: 0,
        ..SimOptions::default()
    }
}

#[test]
fn roof_u_value_en_iso_6946() {
    // EN ISO 6946 by hand: R = R_si + d1/l1 + d2/l2 + R_se = 0.10 + 0.1/2.0 + 0.05/0.035 + 0.04 = 1.6185714 m2K/W.
    let u = u_value_from_layers(&[(0.10, 2.0), (0.05, 0.035)], R_SI_UPWARD, R_SE).unwrap();
    assert!((u - 1.0 / 1.618_571_428_571_428_6).abs() < 1e-12, "{u}");
    assert!((u - 0.6178).abs() < 1e-4);
    // lambda_EPS = 0.040: R = 0.10 + 0.05 + 1.25 + 0.04 = 1.44 -> U = 0.69444.
    let u40 = u_value_from_layers(&[(0.10, 2.0), (0.05, 0.040)], R_SI_UPWARD, R_SE).unwrap();
    assert!((u40 - 1.0 / 1.44).abs() < 1e-12);
    let e = u_value_from_layers(&[(0.1, 0.0)], R_SI_UPWARD, R_SE).unwrap_err();
    assert!(e.to_string().contains("layer 0"), "{e}");
}

#[test]
fn network_matches_iso_13790_hand_values() {
    // Hand calculation for simple_zone():
    // H_ve = 1200 * 300 * 0.5 / 3600 = 50 W/K; H_tr,w = 40; H_tr,op = 50; A_t = 450; A_m = 250;
    // H_tr,is = 3.45 * 450 = 1552.5; H_tr,ms = 9.1 * 250 = 2275; H_tr,em = 1/(1/50 - 1/2275) = 51.1235955...
    let n = network(&simple_zone()).unwrap();
    assert!((n.h_ve - 50.0).abs() < 1e-12);
    assert!((n.h_tr_w - 40.0).abs() < 1e-12);
    assert!((n.h_tr_is - 1552.5).abs() < 1e-9);
    assert!((n.h_tr_ms - 2275.0).abs() < 1e-9);
    assert!(
        (n.h_tr_em - 51.123_595_505_617_98).abs() < 1e-9,
        "{}",
        n.h_tr_em
    );
    assert!((n.c_m - 16.5e6).abs() < 1e-3);
    // H_tr,em and H_tr,ms in series give back H_tr,op (eq. 63).
    assert!((1.0 / (1.0 / n.h_tr_em + 1.0 / n.h_tr_ms) - 50.0).abs() < 1e-9);
}

#[test]
fn steady_state_heating_equals_network_conductance() {
    // Constant T_out = 0 °C, no gains, heating set point 20 °C on the air node, unlimited power.
    // At steady state the mass branch carries H_tr,ms in series with H_tr,em = H_tr,op, so the loss from the air node is
    // (H_ve + 1/(1/H_tr,is + 1/(H_tr,w + H_tr,op))) * 20 = (50 + 1/(1/1552.5 + 1/90)) * 20 W (hand value below).
    let h_ss = 50.0 + 1.0 / (1.0 / 1552.5 + 1.0 / 90.0);
    let z = simple_zone();
    let n_h = 24 * 60; // 60 days >> tau (~ 47 h)
    let te = vec![0.0; n_h];
    let ig = vec![0.0; n_h];
    let r = simulate(&z, &te, SolarInput::None, &ig, &no_warmup(0.0)).unwrap();
    let last = r.heating_w[n_h - 1];
    assert!(
        (last - h_ss * 20.0).abs() < 1e-6 * h_ss * 20.0,
        "{last} vs {}",
        h_ss * 20.0
    );
    assert!((r.air_temperature_c[n_h - 1] - 20.0).abs() < 1e-9);
    assert_eq!(r.cooling_kwh, 0.0);
    assert!((r.network.steady_state_air_node_conductance_w_k() - h_ss).abs() < 1e-9);
    // The monthly/ISO H_total = H_tr + H_ve = 140 W/K is larger: the 5R1C adds 1/H_tr,is in series (module docs).
    assert!((r.network.h_total_w_k() - 140.0).abs() < 1e-12);
    assert!(h_ss < 140.0);

    // Same with limited power 1000 W: free steady state theta_air = T_out + P / H_ss.
    let mut z2 = simple_zone();
    z2.max_heating_w = 1000.0;
    let r2 = simulate(&z2, &te, SolarInput::None, &ig, &no_warmup(0.0)).unwrap();
    assert!((r2.heating_w[n_h - 1] - 1000.0).abs() < 1e-9);
    assert!((r2.air_temperature_c[n_h - 1] - 1000.0 / h_ss).abs() < 1e-6);
}

#[test]
fn a_floor_on_the_ground_at_steady_state() {
    // simple_zone() plus a 100 m2 floor of U 0.3 (b = 1, H_g = 30 W/K, so H_tr,op = 80) on the
    // ground at 10 °C, outdoors 0 °C, air held at 20 °C. At steady state the opaque path's
    // outside end is at theta_x = 0 + 30/80 (10 - 0) = 3.75 °C (module docs of GroundCoupling),
    // the surface node at theta_s = (H_is 20 + H_w 0 + H_op theta_x) / (H_is + H_w + H_op) and
    // the heating is H_ve 20 + H_is (20 - theta_s).
    let mut z = simple_zone();
    z.other_opaque.push(OpaqueElement {
        area_m2: 100.0,
        u_w_m2k: 0.3,
        b_factor: 1.0,
    });
    let (h_ve, h_is, h_w, h_op) = (50.0, 1552.5, 40.0, 80.0);
    let theta_x = 30.0 / 80.0 * 10.0;
    let theta_s = (h_is * 20.0 + h_op * theta_x) / (h_is + h_w + h_op);
    let expected = h_ve * 20.0 + h_is * (20.0 - theta_s);
    let n_h = 24 * 60;
    let te = vec![0.0; n_h];
    let ig = vec![0.0; n_h];
    let ground = |temperature_c| SimOptions {
        ground: Some(GroundCoupling {
            h_g_w_k: 30.0,
            temperature_c,
        }),
        ..no_warmup(0.0)
    };
    let r = simulate(&z, &te, SolarInput::None, &ig, &ground(10.0)).unwrap();
    let last = r.heating_w[n_h - 1];
    assert!(
        (last - expected).abs() < 1e-6 * expected,
        "{last} vs {expected}"
    );
    // Ground at the outdoor temperature: the plain b = 1 element, to rounding.
    let plain = simulate(&z, &te, SolarInput::None, &ig, &no_warmup(0.0)).unwrap();
    let same = simulate(&z, &te, SolarInput::None, &ig, &ground(0.0)).unwrap();
    assert_eq!(plain.heating_w, same.heating_w);
    // A floor larger than the opaque path it is part of is refused.
    let too_big = SimOptions {
        ground: Some(GroundCoupling {
            h_g_w_k: 81.0,
            temperature_c: 10.0,
        }),
        ..no_warmup(0.0)
    };
    let e = simulate(&z, &te, SolarInput::None, &ig, &too_big).unwrap_err();
    assert!(e.to_string().contains("ground.h_g_w_k"), "{e}");
}

#[test]
fn steady_state_cooling() {
    // T_out = 35, cooling set point 26: cooling = H_ss * 9 W (same network conductance as heating).
    let h_ss = 50.0 + 1.0 / (1.0 / 1552.5 + 1.0 / 90.0);
    let z = simple_zone();
    let n_h = 24 * 60;
    let r = simulate(
        &z,
        &vec![35.0; n_h],
        SolarInput::None,
        &vec![0.0; n_h],
        &no_warmup(35.0),
    )
    .unwrap();
    assert!((r.cooling_w[n_h - 1] - 9.0 * h_ss).abs() < 1e-6 * 9.0 * h_ss);
    assert_eq!(r.heating_kwh, 0.0);
}

#[test]
fn step_response_matches_exponential() {
    // Free floating (no plant), no gains, mass in equilibrium at 20 °C, outdoor steps to 0 °C at t = 0.
    // Continuous 5R1C: C_m dtheta_m/dt = -(H_tr,em + H_tr,3) theta_m -> tau = C_m / (H_tr,em + H_tr,3).
    // Crank-Nicolson gives theta_m,n = 20 r^n with r = (1 - x/2)/(1 + x/2), x = 1 h / tau; |r - e^-x| <= x^3/12 per
    // step, so |r^n - e^{-nx}| <= n x^3 / 12. The reported mass temperature is the mean of the two ends of the hour,
    // compared with the exponential at mid-hour: the extra averaging error of a convex exponential is <= x^2/8.
    let mut z = simple_zone();
    z.max_heating_w = 0.0;
    z.max_cooling_w = 0.0;
    let n_h = 200;
    let r = simulate(
        &z,
        &vec![0.0; n_h],
        SolarInput::None,
        &vec![0.0; n_h],
        &no_warmup(20.0),
    )
    .unwrap();
    let n = r.network;
    let tau = n.c_m / 3600.0 / (n.h_tr_em + n.h_tr_3);
    assert!((tau - n.mass_node_time_constant_h()).abs() < 1e-12);
    let x = 1.0 / tau;
    let cn = (1.0 - x / 2.0) / (1.0 + x / 2.0);
    let mut worst = 0.0_f64;
    for k in 1..=n_h {
        let sim = r.mass_temperature_c[k - 1];
        // exact discrete value
        let disc = 20.0 * 0.5 * (cn.powi(k as i32) + cn.powi(k as i32 - 1));
        assert!((sim - disc).abs() < 1e-10, "hour {k}: {sim} vs {disc}");
        let cont = 20.0 * (-(k as f64 - 0.5) * x).exp();
        let tol = 20.0 * (k as f64 * x.powi(3) / 12.0 + x * x / 8.0);
        worst = worst.max((sim - cont).abs() / tol);
        assert!(
            (sim - cont).abs() <= tol,
            "hour {k}: {sim} vs exp {cont} (tol {tol})"
        );
    }
    assert!(worst > 0.0);
    // ISO 13790 12.2.1.3 tau = C_m/(H_tr + H_ve) = 16.5e6/3600/140 = 32.74 h (hand value); the network's own mass-node
    // constant differs because the mass also couples through H_tr,3 and H_tr,em (see module docs).
    assert!((n.iso_time_constant_h() - 16.5e6 / 3600.0 / 140.0).abs() < 1e-9);
}

// RC_BuildingSimulator reference --------------------------------------------------------------------------------
// Numbers below are copied from the output of `python benches/peers/energy_rc.py` (rcbsim 0.3b0, the PyPI fork of
// RC_BuildingSimulator, ETH Zurich), same zone and inputs as `rc_zone()` / `rc_inputs()`.

fn rc_zone() -> Zone {
    Zone {
        floor_area_m2: 200.0,
        volume_m3: 600.0,
        roof_area_m2: 200.0,
        roof_u_w_m2k: 0.664,
        glazing_area_m2: 80.0,
        glazing_u_w_m2k: 5.8,
        glazing_u_hourly_w_m2k: None,
        glazing_g_value: 0.85,
        other_opaque: vec![],
        infiltration_ach: 0.5,
        ventilation_ach: 1.0,
        heat_recovery_efficiency: 0.6,
        mass_class: MassClass::Medium,
        internal_mass: None,
        total_internal_area_m2: None,
        heating_setpoint_c: 20.0,
        cooling_setpoint_c: 26.0,
        max_heating_w: 55.0 * 200.0,
        max_cooling_w: 20.0 * 200.0,
    }
}

fn rc_inputs() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    use std::f64::consts::PI;
    let n = 72;
    let te = (0..n)
        .map(|h| {
            let base = if h < 36 { 2.0 } else { 28.0 };
            base + 6.0 * (2.0 * PI * (h as f64 - 9.0) / 24.0).sin()
        })
        .collect();
    let sol = (0..n)
        .map(|h| {
            let d = h % 24;
            if (6..18).contains(&d) {
                8000.0 * (PI * (d as f64 - 6.0) / 12.0).sin()
            } else {
                0.0
            }
        })
        .collect();
    let ig = (0..n)
        .map(|h| {
            if (8..18).contains(&(h % 24)) {
                2000.0
            } else {
                200.0
            }
        })
        .collect();
    (te, sol, ig)
}

#[test]
fn rc_buildingsimulator_reference() {
    let (te, sol, ig) = rc_inputs();
    let r = simulate(
        &rc_zone(),
        &te,
        SolarInput::GainsW(&sol),
        &ig,
        &no_warmup(20.0),
    )
    .unwrap();
    for h in 0..72 {
        let tol = |v: f64| 1e-6 * v.abs().max(1.0);
        assert!(
            (r.heating_w[h] - RC_HEATING_W[h]).abs() <= tol(RC_HEATING_W[h]),
            "h{h}: {} vs {}",
            r.heating_w[h],
            RC_HEATING_W[h]
        );
        assert!(
            (r.cooling_w[h] - RC_COOLING_W[h]).abs() <= tol(RC_COOLING_W[h]),
            "h{h}: {} vs {}",
            r.cooling_w[h],
            RC_COOLING_W[h]
        );
        assert!(
            (r.air_temperature_c[h] - RC_T_AIR_C[h]).abs() <= 1e-9 * 30.0,
            "h{h}"
        );
    }
    // H_tr,em as printed by the script (ISO eq. 63 in Python).
    assert!((r.network.h_tr_em - 136.792_538_259_530_94).abs() < 1e-9);
}

#[test]
fn solar_input_irradiance_equals_gains() {
    // Irradiance I on A m2 of glazing gives A * 0.9 * g * I W (ISO 13790 11.4.2, F_w = 0.9).
    let z = rc_zone();
    let (te, _, ig) = rc_inputs();
    let irr: Vec<f64> = (0..72)
        .map(|h| {
            if (8..16).contains(&(h % 24)) {
                300.0
            } else {
                0.0
            }
        })
        .collect();
    let half = [
        GlazedFacade {
            irradiance_w_m2: &irr,
            glazing_area_m2: 30.0,
        },
        GlazedFacade {
            irradiance_w_m2: &irr,
            glazing_area_m2: 50.0,
        },
    ];
    let gains: Vec<f64> = irr.iter().map(|i| 80.0 * 0.9 * 0.85 * i).collect();
    let a = simulate(
        &z,
        &te,
        SolarInput::Irradiance(&half),
        &ig,
        &no_warmup(20.0),
    )
    .unwrap();
    let b = simulate(&z, &te, SolarInput::GainsW(&gains), &ig, &no_warmup(20.0)).unwrap();
    for h in 0..72 {
        assert!((a.heating_w[h] - b.heating_w[h]).abs() < 1e-7);
        assert!((a.cooling_w[h] - b.cooling_w[h]).abs() < 1e-7);
    }
}

#[test]
fn monthly_sums_and_calendar() {
    // Non-leap calendar: hour 743 is 31 Jan 23:00, hour 744 is 1 Feb 00:00, hour 8759 is 31 Dec 23:00.
    assert_eq!(month_of_hour(743), 0);
    assert_eq!(month_of_hour(744), 1);
    assert_eq!(month_of_hour(8759), 11);
    assert_eq!(month_of_hour(8760), 0);
    let z = simple_zone();
    let te: Vec<f64> = (0..8760)
        .map(|h| 10.0 - 12.0 * (2.0 * std::f64::consts::PI * h as f64 / 8760.0).cos())
        .collect();
    let ig = vec![500.0; 8760];
    let r = simulate(&z, &te, SolarInput::None, &ig, &SimOptions::default()).unwrap();
    let mh: f64 = r.monthly_heating_kwh.iter().sum();
    let mc: f64 = r.monthly_cooling_kwh.iter().sum();
    assert!((mh - r.heating_kwh).abs() < 1e-6 * r.heating_kwh.max(1.0));
    assert!((mc - r.cooling_kwh).abs() < 1e-6 * r.cooling_kwh.max(1.0));
    assert!((r.total_kwh - r.heating_kwh - r.cooling_kwh).abs() < 1e-9);
    // January (-2 °C mean) must need heating, July (~22 °C) none.
    assert!(r.monthly_heating_kwh[0] > 0.0);
    assert_eq!(r.monthly_heating_kwh[6], 0.0);
    assert!(r
        .heating_w
        .iter()
        .chain(&r.cooling_w)
        .chain(&r.air_temperature_c)
        .all(|v| v.is_finite()));
}

#[test]
fn deterministic_bits() {
    let z = rc_zone();
    let (te, sol, ig) = rc_inputs();
    let a = simulate(
        &z,
        &te,
        SolarInput::GainsW(&sol),
        &ig,
        &SimOptions::default(),
    )
    .unwrap();
    let b = simulate(
        &z,
        &te,
        SolarInput::GainsW(&sol),
        &ig,
        &SimOptions::default(),
    )
    .unwrap();
    assert_eq!(a, b);
}

#[test]
fn validation_names_parameter() {
    let te = vec![0.0; 24];
    let ig = vec![0.0; 24];
    let run = |z: &Zone| {
        simulate(z, &te, SolarInput::None, &ig, &SimOptions::default())
            .unwrap_err()
            .to_string()
    };
    let mut z = simple_zone();
    z.floor_area_m2 = -1.0;
    assert!(run(&z).contains("floor_area_m2"));
    let mut z = simple_zone();
    z.glazing_g_value = 1.5;
    assert!(run(&z).contains("glazing_g_value"));
    let mut z = simple_zone();
    z.cooling_setpoint_c = 15.0;
    assert!(run(&z).contains("cooling_setpoint_c"));
    let mut z = simple_zone();
    z.infiltration_ach = 0.0;
    assert!(run(&z).contains("infiltration_ach"));
    let mut z = simple_zone();
    z.roof_u_w_m2k = 100.0;
    assert!(run(&z).contains("H_tr,op"));
    let mut z = simple_zone();
    z.max_heating_w = f64::NAN;
    assert!(run(&z).contains("max_heating_w"));
    let z = simple_zone();
    let e = simulate(&z, &te, SolarInput::None, &ig[..10], &SimOptions::default()).unwrap_err();
    assert!(e.to_string().contains("internal_gains_w"), "{e}");
    let mut bad = te.clone();
    bad[5] = f64::NAN;
    let e = simulate(&z, &bad, SolarInput::None, &ig, &SimOptions::default()).unwrap_err();
    assert!(e.to_string().contains("outdoor_temperature_c[5]"), "{e}");
    let e = simulate(&z, &[], SolarInput::None, &[], &SimOptions::default()).unwrap_err();
    assert_eq!(e, EnergyError::Empty);
    let irr = vec![0.0; 3];
    let f = [GlazedFacade {
        irradiance_w_m2: &irr,
        glazing_area_m2: 1.0,
    }];
    let e = simulate(
        &z,
        &te,
        SolarInput::Irradiance(&f),
        &ig,
        &SimOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("facade 0"), "{e}");
}

#[test]
fn programs_weekend_and_totals() {
    // Sports hall 10:00 (SIA 2024 11.1 / TEASER Gym, table in programs.rs): occupants 120 W/20 m2 x 1.0 +
    // lighting 10.5 = 16.5 W/m2, the same on a Saturday (one daily profile); 12:00 (occupancy 0) = nothing;
    // 19:00 (occupancy 0.8, lights on while occupied) = 4.8 + 10.5.
    // Classroom 03:00 = equipment standby 0.1 x 4 W/m2; 10:00 = 0.8 x 70/3 + 14 + 0.8 x 4.
    // Office Sunday 10:00 = standby 0.1 x 7 = 0.7 W/m2.
    let g = sports_hall()
        .hourly_internal_gains_w(100.0, 24 * 7, 0)
        .unwrap();
    assert!((g[10] - 1650.0).abs() < 1e-9);
    assert!((g[5 * 24 + 10] - 1650.0).abs() < 1e-9);
    assert!(g[12].abs() < 1e-9);
    assert!((g[19] - 1530.0).abs() < 1e-9);
    let o = office().hourly_internal_gains_w(1.0, 24 * 7, 0).unwrap();
    assert!((o[6 * 24 + 10] - 0.7).abs() < 1e-12);
    let s = school().hourly_internal_gains_w(1.0, 24, 0).unwrap();
    assert!((s[3] - 0.4).abs() < 1e-12);
    assert!((s[10] - (0.8 * 70.0 / 3.0 + 14.0 + 0.8 * 4.0)).abs() < 1e-12);
    assert!(office().hourly_internal_gains_w(1.0, 24, 7).is_err());
}
#[test]
fn a_custom_program_gives_its_hours_and_is_checked() {
    use super::programs::{CustomProgram, DayProfiles};
    // 8 W/m2 of people 08:00 to 17:00 on weekdays at 0.5, lights 12 W/m2 at full power in the same
    // hours, equipment 2 W/m2 round the clock; at weekends only the equipment, at 0.25.
    let hours = |from: usize, to: usize, f: f64| {
        (0..24)
            .map(|h| if (from..to).contains(&h) { f } else { 0.0 })
            .collect::<Vec<_>>()
    };
    let program = CustomProgram {
        occupancy_w_m2: 8.0,
        lighting_w_m2: 12.0,
        equipment_w_m2: 2.0,
        weekday: DayProfiles {
            occupancy: Some(hours(8, 17, 0.5)),
            lighting: Some(hours(8, 17, 1.0)),
            equipment: Some(vec![1.0; 24]),
        },
        weekend: Some(DayProfiles {
            occupancy: Some(vec![0.0; 24]),
            lighting: Some(vec![0.0; 24]),
            equipment: Some(vec![0.25; 24]),
        }),
    };
    // A week from Monday on 10 m2: per weekday 9 h x (4 + 12) + 24 h x 2 = 192 W h/m2, per
    // weekend day 24 h x 0.5 = 12, so 10 x (5 x 192 + 2 x 12) = 9,840 W h.
    let g = program
        .usage(20.0, 26.0)
        .unwrap()
        .hourly_internal_gains_w(10.0, 24 * 7, 0)
        .unwrap();
    assert!((g.iter().sum::<f64>() - 9840.0).abs() < 1e-9);
    assert!((g[9] - 10.0 * (4.0 + 12.0 + 2.0)).abs() < 1e-12);
    assert!((g[5 * 24 + 9] - 5.0).abs() < 1e-12);
    // The weekdays' profiles serve the weekend when it is not given.
    let every_day = CustomProgram {
        weekend: None,
        ..program.clone()
    };
    let g = every_day
        .usage(20.0, 26.0)
        .unwrap()
        .hourly_internal_gains_w(10.0, 24 * 7, 0)
        .unwrap();
    assert!((g.iter().sum::<f64>() - 7.0 * 1920.0).abs() < 1e-9);
    // Each fault names its place: a short day, a fraction above 1, a peak without its profile,
    // a negative peak.
    let mut short = program.clone();
    short.weekday.lighting = Some(vec![1.0; 23]);
    let mut over = program.clone();
    over.weekday.occupancy.as_mut().unwrap()[9] = 1.5;
    let mut missing = program.clone();
    missing.weekend.as_mut().unwrap().occupancy = None;
    let mut negative = program.clone();
    negative.equipment_w_m2 = -1.0;
    let name = |p: &CustomProgram| match p.usage(20.0, 26.0) {
        Err(EnergyError::InvalidParameter { name, .. })
        | Err(EnergyError::InvalidHourlyValue { name, .. }) => name,
        other => panic!("{other:?}"),
    };
    assert_eq!(name(&short), "custom_program.weekday.lighting");
    assert_eq!(name(&over), "custom_program.weekday.occupancy");
    assert_eq!(name(&missing), "custom_program.weekend.occupancy");
    assert_eq!(name(&negative), "custom_program.equipment_w_m2");
}

const RC_HEATING_W: [f64; 72] = [
    8579.536495823382,
    10284.708516427308,
    11000.0,
    11000.0,
    11000.0,
    11000.0,
    11000.0,
    11000.0,
    11000.0,
    10622.008029099825,
    8792.867589902064,
    7060.980618326289,
    5547.9707969242745,
    4359.794400956784,
    3579.6764094496943,
    3262.5629677835504,
    3431.475094672384,
    4076.0175322077894,
    6245.752181803771,
    7345.572510779231,
    8472.317060484078,
    9610.837845848875,
    10732.315486358417,
    11000.0,
    11000.0,
    11000.0,
    11000.0,
    11000.0,
    11000.0,
    11000.0,
    11000.0,
    11000.0,
    11000.0,
    11000.0,
    10538.302237445261,
    8441.99985712558,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
];
const RC_COOLING_W: [f64; 72] = [
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    885.3419698603368,
    2692.298543148416,
    3611.0989051423558,
    2678.3091540719656,
    2557.1818426796917,
    2204.7967844995483,
    1678.9631352860074,
    1042.2545599377672,
    359.21804945688365,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    953.2041341472578,
    2800.3558654896565,
    4000.0,
    4000.0,
    4000.0,
    4000.0,
    4000.0,
    4000.0,
    4000.0,
    4000.0,
    4000.0,
    4000.0,
    4000.0,
    4000.0,
    4000.0,
    4000.0,
];
const RC_T_AIR_C: [f64; 72] = [
    20.000000000000004,
    20.000000000000007,
    19.67643003445311,
    19.12171483022509,
    18.67457040171279,
    18.354162256635043,
    18.171843095539757,
    18.357597581819842,
    19.378765112476138,
    20.000000000000007,
    19.999999999999986,
    20.0,
    20.0,
    20.0,
    20.0,
    19.999999999999996,
    20.0,
    20.0,
    20.0,
    19.999999999999986,
    20.0,
    20.000000000000018,
    20.000000000000007,
    19.59022239459883,
    19.037228810248767,
    18.491984254185738,
    17.988034522929212,
    17.556374471461567,
    17.223316579933567,
    17.00868001474585,
    16.924423494591007,
    17.201093532649885,
    18.306550426472125,
    19.19981139483953,
    19.999999999999986,
    20.0,
    21.810658341337774,
    23.588963266705612,
    25.155598734711617,
    26.0,
    26.000000000000007,
    26.0,
    25.999999999999982,
    26.000000000000007,
    26.0,
    26.000000000000004,
    26.0,
    26.000000000000004,
    25.842605461115053,
    25.518345294269444,
    25.21927397019757,
    24.97756019447894,
    24.820604744231662,
    24.769235764590103,
    24.836347415689538,
    25.253353474473013,
    26.0,
    26.000000000000004,
    26.34315664458998,
    27.294154138850594,
    28.2490389902267,
    29.129741429930974,
    29.864194279974747,
    30.391175178882527,
    30.664414782434697,
    30.6556906056477,
    29.796276166169324,
    29.315925733231772,
    28.73899634360782,
    28.077413390045116,
    27.3508676297044,
    26.585327790817047,
];

// EnergyPlus comparison ------------------------------------------------------------------------------------------

/// Isotropic-sky transposition (Liu & Jordan) of EPW GHI/DNI/DHI onto vertical facades with outward normals
/// (east, north) components; ground reflectance 0.2. EPW hour h (1..24) covers (h-1, h] UTC (PVGIS), the sun
/// position is taken at mid-interval. Solar position: Spencer (1971) declination and equation of time.
fn vertical_irradiance(
    epw_rows: &[(usize, usize, f64, f64, f64)],
    lat_deg: f64,
    lon_deg: f64,
    normal: (f64, f64),
) -> Vec<f64> {
    use std::f64::consts::PI;
    let phi = lat_deg.to_radians();
    epw_rows
        .iter()
        .map(|&(doy, hour, ghi, dni, dhi)| {
            let g = 2.0 * PI * (doy as f64 - 1.0) / 365.0;
            let decl = 0.006918 - 0.399912 * g.cos() + 0.070257 * g.sin()
                - 0.006758 * (2.0 * g).cos()
                + 0.000907 * (2.0 * g).sin()
                - 0.002697 * (3.0 * g).cos()
                + 0.00148 * (3.0 * g).sin();
            let eot_min = 229.18
                * (0.000075 + 0.001868 * g.cos()
                    - 0.032077 * g.sin()
                    - 0.014615 * (2.0 * g).cos()
                    - 0.040849 * (2.0 * g).sin());
            let utc = hour as f64 - 0.5;
            let solar_time = utc + lon_deg / 15.0 + eot_min / 60.0;
            let omega = (15.0 * (solar_time - 12.0)).to_radians();
            let s_e = -decl.cos() * omega.sin();
            let s_n = decl.sin() * phi.cos() - decl.cos() * omega.cos() * phi.sin();
            let s_u = decl.sin() * phi.sin() + decl.cos() * omega.cos() * phi.cos();
            let cos_inc = (s_e * normal.0 + s_n * normal.1).max(0.0);
            let beam = if s_u > 0.0 { dni * cos_inc } else { 0.0 };
            beam + 0.5 * dhi + 0.2 * 0.5 * ghi
        })
        .collect()
}

/// The 5R1C's heat loss element by element over its heating hours, as the EnergyPlus script prints
/// its own: the glazing `H_tr,w (theta_s - theta_e)` (its U hour by hour), the opaque path
/// `H_tr,em (theta_m - theta_e)` shared among the roof and the other elements by their `U A`, the air
/// `H_ve (theta_air - theta_e)`; each also over the hours' sum of `theta_air - theta_e`, W/K.
fn print_element_flows(r: &SimResult, zone: &Zone, te: &[f64], u_glazing: &[f64]) {
    let n = r.network;
    let hours: Vec<usize> = (0..te.len()).filter(|&h| r.heating_w[h] > 0.0).collect();
    let dt: f64 = hours.iter().map(|&h| r.air_temperature_c[h] - te[h]).sum();
    let roof_share = zone.roof_area_m2 * zone.roof_u_w_m2k / n.h_tr_op;
    let sum = |f: &dyn Fn(usize) -> f64| hours.iter().map(|&h| f(h)).sum::<f64>() / 1000.0;
    let glazing =
        sum(&|h| zone.glazing_area_m2 * u_glazing[h] * (r.surface_temperature_c[h] - te[h]));
    let opaque = sum(&|h| n.h_tr_em * (r.mass_temperature_c[h] - te[h]));
    let air = sum(&|h| n.h_ve * (r.air_temperature_c[h] - te[h]));
    let heating = sum(&|h| r.heating_w[h]);
    println!(
        "  heat loss by element over the {} heating hours (sum of T_air - T_out {dt:.0} K h; heating {heating:.0} kWh):",
        hours.len()
    );
    for (label, kwh) in [
        ("roof", roof_share * opaque),
        ("frame strips", (1.0 - roof_share) * opaque),
        ("glazing", glazing),
        ("infiltration", air),
        ("sum", glazing + opaque + air),
    ] {
        println!("    {label}: {kwh:.0} kWh, {:.0} W/K", 1000.0 * kwh / dt);
    }
    let mean =
        |f: &dyn Fn(usize) -> f64| hours.iter().map(|&h| f(h)).sum::<f64>() / hours.len() as f64;
    println!(
        "    air less surface node {:.2} K, air less mass node {:.2} K; glazing U {:.2} W/m2K; H_tr,is {:.0}, H_tr,ms {:.0}, H_tr,em {:.0}, H_tr,op {:.0}, H_ve {:.0} W/K",
        mean(&|h| r.air_temperature_c[h] - r.surface_temperature_c[h]),
        mean(&|h| r.air_temperature_c[h] - r.mass_temperature_c[h]),
        mean(&|h| u_glazing[h]),
        n.h_tr_is,
        n.h_tr_ms,
        n.h_tr_em,
        n.h_tr_op,
        n.h_ve
    );
}

/// The box comparison's weather: hourly dry bulb, wind, horizontal infrared and (day of year,
/// hour, GHI, DNI, DHI) from the shipped EPW (or `HELIFORM_EPW`); none when it is missing.
#[allow(clippy::type_complexity)]
fn box_weather() -> Option<(
    Vec<f64>,
    Vec<f64>,
    Vec<f64>,
    Vec<(usize, usize, f64, f64, f64)>,
)> {
    let path = std::env::var("HELIFORM_EPW").unwrap_or_else(|_| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../examples/weather/tmy_45.000_8.000_2005_2023.epw"
        )
        .into()
    });
    let Ok(text) = std::fs::read_to_string(&path) else {
        eprintln!("weather file {path} not found; skipping");
        return None;
    };
    const CUM: [usize; 12] = [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334];
    let mut te = Vec::new();
    let mut wind = Vec::new();
    let mut infrared = Vec::new();
    let mut rows = Vec::new();
    for line in text.lines().skip(8) {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() < 16 {
            continue;
        }
        let month: usize = f[1].parse().unwrap();
        let day: usize = f[2].parse().unwrap();
        let hour: usize = f[3].parse().unwrap();
        te.push(f[6].parse::<f64>().unwrap());
        wind.push(f[21].parse::<f64>().unwrap());
        infrared.push(f[12].parse::<f64>().unwrap());
        let p = |i: usize| f[i].parse::<f64>().unwrap();
        rows.push((CUM[month - 1] + day, hour, p(13), p(14), p(15)));
    }
    assert_eq!(te.len(), 8760);
    Some((te, wind, infrared, rows))
}

#[test]
#[ignore = "prints the EnergyPlus comparison table; run with --ignored --nocapture"]
fn eplus_box_hall_comparison() {
    let Some((te, wind, infrared, rows)) = box_weather() else {
        return;
    };
    let (lx, ly, h) = (72.0, 48.0, 10.0);
    let h_roof_m = h;
    // Same window areas as the EnergyPlus model (10 mm inset).
    let (a_s, a_e) = ((lx - 0.02) * (h - 0.02), (ly - 0.02) * (h - 0.02));
    let i_s = vertical_irradiance(&rows, 45.0, 8.0, (0.0, -1.0));
    let i_n = vertical_irradiance(&rows, 45.0, 8.0, (0.0, 1.0));
    let i_e = vertical_irradiance(&rows, 45.0, 8.0, (1.0, 0.0));
    let i_w = vertical_irradiance(&rows, 45.0, 8.0, (-1.0, 0.0));
    for (n, i) in [("S", &i_s), ("N", &i_n), ("E", &i_e), ("W", &i_w)] {
        println!(
            "isotropic incident on {n}: {:.1} kWh/m2a",
            i.iter().sum::<f64>() / 1000.0
        );
    }
    let facades = [
        GlazedFacade {
            irradiance_w_m2: &i_s,
            glazing_area_m2: a_s,
        },
        GlazedFacade {
            irradiance_w_m2: &i_n,
            glazing_area_m2: a_s,
        },
        GlazedFacade {
            irradiance_w_m2: &i_e,
            glazing_area_m2: a_e,
        },
        GlazedFacade {
            irradiance_w_m2: &i_w,
            glazing_area_m2: a_e,
        },
    ];
    let a_f = lx * ly;
    let u_roof = u_value_from_layers(&[(0.10, 2.0), (0.05, 0.038)], R_SI_UPWARD, R_SE).unwrap();
    let glass = 2.0 * (a_s + a_e);
    let ig = sports_hall().hourly_internal_gains_w(a_f, 8760, 0).unwrap();
    let sol = solar_gains_from_irradiance(&facades, 0.85, F_W_NON_SCATTERING, 8760).unwrap();
    println!(
        "transmitted solar (F_w g = 0.765): {:.0} kWh/a",
        sol.iter().sum::<f64>() / 1000.0
    );
    println!("| variant | heating kWh | cooling kWh |");
    let a_real = Some(2.0 * a_f + 2.0 * (lx + ly) * h);
    // The roof's net solar flow as EnergyPlus sees it: outer layer solar absorptance 0.7 and
    // emissivity 0.9 (the script's EPS50), on the horizontal global irradiance.
    let ghi: Vec<f64> = rows.iter().map(|r| r.2).collect();
    let roof_element = OpaqueSolar {
        area_m2: a_f,
        u_w_m2k: u_roof,
        absorptance: 0.7,
        emissivity: 0.9,
        sky_form_factor: 1.0,
        sky_temperature_difference_k: 11.0,
    };
    let roof = opaque_solar_gains_w(&roof_element, &ghi).unwrap();
    println!(
        "roof net solar (alpha 0.7): {:.0} kWh/a",
        roof.iter().sum::<f64>() / 1000.0
    );
    let with_roof: Vec<f64> = sol.iter().zip(&roof).map(|(a, b)| a + b).collect();
    // And the glass's long-wave loss to the sky (ISO 13790 11.4.6, F_r 0.5, emissivity 0.837).
    let glass_sky = opaque_solar_gains_w(
        &OpaqueSolar {
            area_m2: glass,
            u_w_m2k: 5.8,
            absorptance: 0.0,
            emissivity: 0.837,
            sky_form_factor: 0.5,
            sky_temperature_difference_k: 11.0,
        },
        &vec![0.0; 8760],
    )
    .unwrap();
    println!(
        "glass sky loss: {:.0} kWh/a",
        glass_sky.iter().sum::<f64>() / 1000.0
    );
    let with_sky: Vec<f64> = with_roof
        .iter()
        .zip(&glass_sky)
        .map(|(a, b)| a + b)
        .collect();
    // The glazing's U in each hour's wind (EN ISO 6946 Annex C.3 external film, glass emissivity).
    let u_wind: Vec<f64> = wind
        .iter()
        .zip(&te)
        .map(|(&v, &t)| glazing_u_in_wind(5.8, v, t, 0.837).unwrap())
        .collect();
    println!(
        "glazing U in the wind: mean {:.2} W/m2K",
        u_wind.iter().sum::<f64>() / 8760.0
    );
    let variants = [
        (
            "medium, A_t = 4.5 A_f",
            MassClass::Medium,
            None,
            true,
            false,
        ),
        (
            "medium, A_t = 4.5 A_f, roof solar",
            MassClass::Medium,
            None,
            true,
            true,
        ),
        (
            "medium, A_t = 4.5 A_f, roof solar, glass sky loss",
            MassClass::Medium,
            None,
            true,
            true,
        ),
        (
            "very heavy, A_t = 4.5 A_f",
            MassClass::VeryHeavy,
            None,
            true,
            false,
        ),
        (
            "medium, A_t = real 9312 m2",
            MassClass::Medium,
            a_real,
            true,
            false,
        ),
        (
            "medium, A_t = 4.5 A_f, no solar",
            MassClass::Medium,
            None,
            false,
            false,
        ),
        (
            "medium, A_t = real 9312 m2, no solar",
            MassClass::Medium,
            a_real,
            false,
            false,
        ),
    ];
    // ISO 13790 12.3.1.2 from the elements (ISO 13786's effective thickness: up to the
    // insulation, half the element, at most 0.10 m): the roof's concrete to half the roof's
    // 150 mm (kappa = 0.075 m x 2400 kg/m3 x 1000 J/kgK) and the adiabatic slab's inner 100 mm
    // (240 kJ/m2K); the glass has none.
    let layered_mass = internal_mass(&[
        MassElement {
            area_m2: a_f,
            areal_heat_capacity_j_m2k: 180_000.0,
        },
        MassElement {
            area_m2: a_f,
            areal_heat_capacity_j_m2k: 240_000.0,
        },
    ])
    .unwrap();
    // The glass's sky loss with the hour's film: F_r R_se U A h_r dtheta_er per hour.
    let glass_sky_wind: Vec<f64> = (0..8760)
        .map(|h| {
            let r_se = exterior_film_resistance_m2k_w(wind[h], te[h], 0.837).unwrap();
            -0.5 * r_se * u_wind[h] * glass * 5.0 * 0.837 * 11.0
        })
        .collect();
    let with_sky_wind: Vec<f64> = with_roof
        .iter()
        .zip(&glass_sky_wind)
        .map(|(a, b)| a + b)
        .collect();
    let box_zone = |in_wind: bool, mass: MassClass, a_t: Option<f64>, layered: bool| Zone {
        floor_area_m2: a_f,
        volume_m3: a_f * h,
        roof_area_m2: a_f,
        roof_u_w_m2k: u_roof,
        glazing_area_m2: glass,
        glazing_u_w_m2k: 5.8,
        glazing_u_hourly_w_m2k: in_wind.then(|| u_wind.clone()),
        glazing_g_value: 0.85,
        // 10 mm opaque frame strip around each window (roof construction, U of a wall: R_si 0.13).
        other_opaque: vec![OpaqueElement {
            area_m2: 2.0 * (lx + ly) * h - glass,
            u_w_m2k: u_value_from_layers(&[(0.10, 2.0), (0.05, 0.038)], R_SI_HORIZONTAL, R_SE)
                .unwrap(),
            b_factor: 1.0,
        }],
        infiltration_ach: 0.5,
        ventilation_ach: 0.0,
        heat_recovery_efficiency: 0.0,
        mass_class: mass,
        internal_mass: layered.then_some(layered_mass),
        total_internal_area_m2: a_t,
        heating_setpoint_c: 20.0,
        cooling_setpoint_c: 26.0,
        max_heating_w: f64::INFINITY,
        max_cooling_w: f64::INFINITY,
    };
    let base = variants.map(|v| (v, false, false));
    let more = [
        (
            (
                "medium, A_t = 4.5 A_f, U in the wind",
                MassClass::Medium,
                None,
                true,
                false,
            ),
            true,
            false,
        ),
        (
            (
                "medium, A_t = 4.5 A_f, U in the wind, no solar",
                MassClass::Medium,
                None,
                false,
                false,
            ),
            true,
            false,
        ),
        (
            (
                "A_t = real, mass from the elements",
                MassClass::Medium,
                a_real,
                true,
                false,
            ),
            false,
            true,
        ),
        (
            (
                "A_t = real, mass from the elements, U in the wind",
                MassClass::Medium,
                a_real,
                true,
                false,
            ),
            true,
            true,
        ),
        (
            (
                "A_t = real, mass from the elements, U in the wind, roof solar, glass sky loss",
                MassClass::Medium,
                a_real,
                true,
                true,
            ),
            true,
            true,
        ),
        (
            (
                "A_t = real, mass from the elements, U in the wind, no solar",
                MassClass::Medium,
                a_real,
                false,
                false,
            ),
            true,
            true,
        ),
    ];
    for ((label, mass, a_t, with_sun, with_roof_solar), in_wind, layered) in
        base.into_iter().chain(more)
    {
        let zone = box_zone(in_wind, mass, a_t, layered);
        let solar = match (with_sun, with_roof_solar) {
            (true, true) if label.ends_with("sky loss") && in_wind => {
                SolarInput::GainsW(&with_sky_wind)
            }
            (true, true) if label.ends_with("sky loss") => SolarInput::GainsW(&with_sky),
            (true, true) => SolarInput::GainsW(&with_roof),
            (true, false) => SolarInput::Irradiance(&facades),
            _ => SolarInput::None,
        };
        let r = simulate(&zone, &te, solar, &ig, &SimOptions::default()).unwrap();
        println!("| {label} | {:.0} | {:.0} |", r.heating_kwh, r.cooling_kwh);
        println!(
            "  monthly heating {:?}\n  monthly cooling {:?}",
            r.monthly_heating_kwh.map(|v| v.round()),
            r.monthly_cooling_kwh.map(|v| v.round())
        );
        println!(
            "  H_ss = {:.0} W/K, H_total = {:.0} W/K",
            r.network.steady_state_air_node_conductance_w_k(),
            r.network.h_total_w_k()
        );
    }
    // The transmitted solar's split, with both fixes and the roof's and the glass's other flows:
    // ISO 13790 C.3 against the solar on the floor (the EnergyPlus model's slab absorbs 0.7).
    let zone = box_zone(true, MassClass::Medium, a_real, true);
    let other: Vec<f64> = with_sky_wind.iter().zip(&sol).map(|(a, b)| a - b).collect();
    let nothing = vec![0.0; 8760];
    for (label, distribution, other) in [
        (
            "C.3 by area, roof solar and glass sky loss",
            SolarDistribution::AreaWeighted,
            &other,
        ),
        (
            "on the floor (0.7), roof solar and glass sky loss",
            SolarDistribution::Floor { absorptance: 0.7 },
            &other,
        ),
        (
            "on the floor (1), roof solar and glass sky loss",
            SolarDistribution::Floor { absorptance: 1.0 },
            &other,
        ),
        (
            "on the floor (0.7), the glazing's solar alone",
            SolarDistribution::Floor { absorptance: 0.7 },
            &nothing,
        ),
    ] {
        let shares = solar_shares(&network(&zone).unwrap(), distribution).unwrap();
        let options = SimOptions {
            solar_distribution: distribution,
            ..SimOptions::default()
        };
        let solar = SolarInput::Parts {
            transmitted_w: &sol,
            other_w: other,
        };
        let r = simulate(&zone, &te, solar, &ig, &options).unwrap();
        println!(
            "| both fixes, transmitted solar {label} (rated-U shares: surface {:.3}, mass {:.3}, lost {:.3}) | {:.0} | {:.0} |",
            shares.surface, shares.mass, shares.lost, r.heating_kwh, r.cooling_kwh
        );
    }
    // The heat loss's parts, one switch at a time from the node's full model with the solar on
    // the floor (0.7): the sky from the weather's infrared (roof and glazing), the glazing's
    // inside film by natural convection, and, as a diagnostic only, the glazing's sky share of
    // EnergyPlus's exterior long-wave model (F_sky beta = 0.5 sqrt(0.5) for a vertical face, the
    // rest of its sky half at the air temperature) in place of ISO 13790's F_r = 0.5.
    // The outside film in a wind series, and the U with it and the inside natural convection.
    let films = |wind: &[f64]| -> (Vec<f64>, Vec<f64>) {
        (0..8760)
            .map(|h| {
                let r_se = exterior_film_resistance_m2k_w(wind[h], te[h], 0.837).unwrap();
                let indoor = if te[h] > 26.0 { 26.0 } else { 20.0 };
                let (u, _) = glazing_u_with_inside_convection(
                    5.8,
                    Some(r_se),
                    indoor,
                    te[h],
                    0.837,
                    GlassConvection::Tarp,
                )
                .unwrap();
                (r_se, u)
            })
            .unzip()
    };
    let (r_se, u_convection) = films(&wind);
    let sky_difference: Vec<f64> = (0..8760)
        .map(|h| te[h] - sky_temperature_c(infrared[h]).unwrap())
        .collect();
    println!(
        "glazing U, wind and natural convection: mean {:.2} W/m2K; air less sky from the infrared: mean {:.2} K",
        u_convection.iter().sum::<f64>() / 8760.0,
        sky_difference.iter().sum::<f64>() / 8760.0
    );
    let floor_split = SolarDistribution::Floor { absorptance: 0.7 };
    // The roof's 11.4.6 flows are R_se U A (alpha I - F_r h_r dtheta); `roof_film` scales them
    // from the rated R_se U hour by hour (1 every hour: the rated film).
    let run_full = |label: &str,
                    r_se: &[f64],
                    u: &[f64],
                    sky: Option<&[f64]>,
                    glass_sky_factor: f64,
                    sun: bool,
                    roof_film: &[f64],
                    roof_sun: bool| {
        let dark = vec![0.0; 8760];
        let roof = opaque_solar_gains_under_sky_w(
            &roof_element,
            if sun && roof_sun { &ghi } else { &dark },
            sky,
        )
        .unwrap();
        let other: Vec<f64> = (0..8760)
            .map(|h| {
                let d = sky.map_or(11.0, |s| s[h]);
                roof_film[h] * roof[h] - glass_sky_factor * r_se[h] * u[h] * glass * 5.0 * 0.837 * d
            })
            .collect();
        let zone = Zone {
            glazing_u_hourly_w_m2k: Some(u.to_vec()),
            ..box_zone(true, MassClass::Medium, a_real, true)
        };
        let transmitted = if sun { sol.clone() } else { dark };
        let options = SimOptions {
            solar_distribution: floor_split,
            ..SimOptions::default()
        };
        let solar = SolarInput::Parts {
            transmitted_w: &transmitted,
            other_w: &other,
        };
        let r = simulate(&zone, &te, solar, &ig, &options).unwrap();
        println!("| {label} | {:.0} | {:.0} |", r.heating_kwh, r.cooling_kwh);
        if !sun && sky.is_some_and(|s| s.iter().all(|&d| d == 0.0)) {
            print_element_flows(&r, &zone, &te, u);
        }
    };
    let rated_roof_film = vec![1.0; 8760];
    let run_with = |label: &str,
                    r_se: &[f64],
                    u: &[f64],
                    sky: Option<&[f64]>,
                    glass_sky_factor: f64,
                    sun: bool| {
        run_full(
            label,
            r_se,
            u,
            sky,
            glass_sky_factor,
            sun,
            &rated_roof_film,
            true,
        )
    };
    let run = |label: &str, u: &[f64], sky: Option<&[f64]>, glass_sky_factor: f64, sun: bool| {
        run_with(label, &r_se, u, sky, glass_sky_factor, sun)
    };
    // The wind at the glazing's mid-height (5 m) over the EnergyPlus model's `City` terrain.
    let local_wind: Vec<f64> = wind
        .iter()
        .map(|&v| wind_speed_at_height_m_s(v, 5.0, Terrain::City).unwrap())
        .collect();
    let (r_se_local, u_local) = films(&local_wind);
    println!(
        "glazing U, local wind and natural convection: mean {:.2} W/m2K",
        u_local.iter().sum::<f64>() / 8760.0
    );
    let vertical_beta = 0.5 * 0.5f64.sqrt();
    println!("| the node's full model, solar on the floor (0.7), one switch at a time | heating | cooling |");
    run("wind film (as before)", &u_wind, None, 0.5, true);
    run(
        "+ sky from the infrared",
        &u_wind,
        Some(&sky_difference),
        0.5,
        true,
    );
    run(
        "+ inside natural convection",
        &u_convection,
        None,
        0.5,
        true,
    );
    run("+ both", &u_convection, Some(&sky_difference), 0.5, true);
    run(
        "+ both, glazing sky share 0.354 (diagnostic)",
        &u_convection,
        Some(&sky_difference),
        vertical_beta,
        true,
    );
    run(
        "wind film, glazing sky share 0.354 (diagnostic)",
        &u_wind,
        None,
        vertical_beta,
        true,
    );
    run_with(
        "+ both, wind at 5 m in a city",
        &r_se_local,
        &u_local,
        Some(&sky_difference),
        0.5,
        true,
    );
    // `glazing_inside_film: natural_iso15099`: ISO 15099's film on the windows' 9.98 m height in
    // place of TARP's (EnergyPlus's own inside algorithm for windows).
    let u_local_iso15099: Vec<f64> = (0..8760)
        .map(|hour| {
            let indoor = if te[hour] > 26.0 { 26.0 } else { 20.0 };
            glazing_u_with_inside_convection(
                5.8,
                Some(r_se_local[hour]),
                indoor,
                te[hour],
                0.837,
                GlassConvection::Iso15099 { height_m: h - 0.02 },
            )
            .unwrap()
            .0
        })
        .collect();
    println!(
        "glazing U, local wind and ISO 15099 natural convection: mean {:.2} W/m2K",
        u_local_iso15099.iter().sum::<f64>() / 8760.0
    );
    run_with(
        "+ both, wind at 5 m in a city, ISO 15099 on the windows",
        &r_se_local,
        &u_local_iso15099,
        Some(&sky_difference),
        0.5,
        true,
    );
    run_with(
        "+ both, wind at 5 m in a city, glazing sky share 0.354 (diagnostic)",
        &r_se_local,
        &u_local,
        Some(&sky_difference),
        vertical_beta,
        true,
    );
    // `roof_film: local_wind`: the roof's external film in the hour's wind at its 10 m over the
    // script's `City` (EN ISO 6946 Annex C.3, the EPS's emissivity 0.9) in 11.4.6's R_se U, the
    // roof's conduction kept rated.
    let roof_film: Vec<f64> = (0..8760)
        .map(|h| {
            let v = wind_speed_at_height_m_s(wind[h], h_roof_m, Terrain::City).unwrap();
            let r_se = exterior_film_resistance_m2k_w(v, te[h], 0.9).unwrap();
            exterior_film_share_factor(u_roof, r_se).unwrap()
        })
        .collect();
    println!(
        "roof R_se U in the local wind over the rated: mean {:.2}",
        roof_film.iter().sum::<f64>() / 8760.0
    );
    // EnergyPlus's roof with a solar absorptance of 0.01 (EPLUS_ROOF_ABS=0.01) against the 5R1C's
    // without the roof's absorbed solar (its sky loss kept), with either roof film.
    for (label, film, roof_sun) in [
        (
            "the roof's 11.4.6 film in the wind at 10 m",
            &roof_film,
            true,
        ),
        (
            "the roof's 11.4.6 film in the wind at 10 m, no solar absorbed by the roof",
            &roof_film,
            false,
        ),
        ("no solar absorbed by the roof", &rated_roof_film, false),
    ] {
        run_full(
            &format!("+ both, wind at 5 m in a city, {label}"),
            &r_se_local,
            &u_local,
            Some(&sky_difference),
            0.5,
            true,
            film,
            roof_sun,
        );
    }
    // Diagnostic: the glazing's inside radiative film to the room less the share of the room's
    // surface that is glazing at about the glass's own temperature (area-weighted: A_glazing /
    // A_t), through an effective emissivity in EN 673's h_r = 4.4 eps / 0.837.
    let glass_share = glass / (2.0 * a_f + 2.0 * (lx + ly) * h);
    let u_local_self: Vec<f64> = (0..8760)
        .map(|h| {
            let indoor = if te[h] > 26.0 { 26.0 } else { 20.0 };
            let eps = 0.837 * (1.0 - glass_share);
            glazing_u_with_inside_convection(
                5.8,
                Some(r_se_local[h]),
                indoor,
                te[h],
                eps,
                GlassConvection::Tarp,
            )
            .unwrap()
            .0
        })
        .collect();
    println!(
        "glazing U, local wind, natural convection, the glass's view of the glass taken off the radiative film ({glass_share:.3}): mean {:.2} W/m2K",
        u_local_self.iter().sum::<f64>() / 8760.0
    );
    run_with(
        "+ both, wind at 5 m in a city, the glass's radiative film less its view of glass (diagnostic)",
        &r_se_local,
        &u_local_self,
        Some(&sky_difference),
        0.5,
        true,
    );
    let zero = vec![0.0; 8760];
    run_with(
        "no sun, no sky: both films, wind at 5 m in a city, the glass's radiative film less its view of glass (diagnostic)",
        &r_se_local,
        &u_local_self,
        Some(&zero),
        0.5,
        false,
    );
    println!("| no sun (no transmitted, no absorbed solar) | heating | cooling |");
    run("wind film, no sky loss", &u_wind, Some(&zero), 0.5, false);
    run("wind film, sky 11 K", &u_wind, None, 0.5, false);
    run(
        "wind film, sky from the infrared",
        &u_wind,
        Some(&sky_difference),
        0.5,
        false,
    );
    run(
        "both films, no sky loss",
        &u_convection,
        Some(&zero),
        0.5,
        false,
    );
    run(
        "both films, sky from the infrared",
        &u_convection,
        Some(&sky_difference),
        0.5,
        false,
    );
    run(
        "both films, sky from the infrared, glazing sky share 0.354 (diagnostic)",
        &u_convection,
        Some(&sky_difference),
        vertical_beta,
        false,
    );
    run_with(
        "both films, wind at 5 m in a city, no sky loss",
        &r_se_local,
        &u_local,
        Some(&zero),
        0.5,
        false,
    );
    run_with(
        "both films, wind at 5 m in a city, sky from the infrared",
        &r_se_local,
        &u_local,
        Some(&sky_difference),
        0.5,
        false,
    );
}

#[test]
fn the_exterior_film_share_factor_by_hand() {
    // The roof of 100 mm concrete (2.0 W/mK) on 50 mm EPS (0.038): R = 0.10 + 0.05 + 1.315789 +
    // 0.04 = 1.505789 m2K/W. With R_se 0.1: U' = 1 / 1.565789 = 0.638655, and the 11.4.6 share
    // 0.1 x 0.638655 / (0.04 x 0.664103) = 2.404202; the rated film gives 1.
    let u = u_value_from_layers(&[(0.10, 2.0), (0.05, 0.038)], R_SI_UPWARD, R_SE).unwrap();
    assert!((exterior_film_share_factor(u, R_SE).unwrap() - 1.0).abs() < 1e-12);
    let f = exterior_film_share_factor(u, 0.1).unwrap();
    assert!((f - 2.404_202).abs() < 1e-6, "{f}");
    // No film, no share; a U beyond the rated film's is named.
    assert_eq!(exterior_film_share_factor(u, 0.0).unwrap(), 0.0);
    assert!(matches!(
        exterior_film_share_factor(30.0, 0.1),
        Err(EnergyError::InvalidParameter {
            name: "roof_u_w_m2k",
            ..
        })
    ));
}

#[test]
fn exterior_film_follows_en_iso_6946_annex_c() {
    // EN ISO 6946:2017 Table C.1: h_r0 = 4.6 W/m2K at 0 °C and 5.1 at 10 °C (rounded to 0.1).
    for (t, h_r0_table) in [(0.0, 4.6), (10.0, 5.1)] {
        let h_r0 = 1.0 / exterior_film_resistance_m2k_w(0.0, t, 1.0).unwrap() - 4.0;
        assert!((h_r0 - h_r0_table).abs() < 0.06, "{t} °C: {h_r0}");
    }
    // The standard's conditions (v = 4 m/s, eps 0.9, 10 °C) give its tabulated R_se = 0.04
    // (Table 7, to two digits): 1 / (20 + 0.9 x 5.149) = 0.0406.
    let r = exterior_film_resistance_m2k_w(4.0, 10.0, 0.9).unwrap();
    assert!((r - 0.04).abs() < 0.0015, "{r}");
    // Still air at 0 °C on glass (eps 0.837): h = 4 + 0.837 x 4.6225 = 7.8690 W/m2K; the rated
    // single glazing 5.8 becomes 1 / (1/5.8 - 0.04 + 1/7.8690) = 3.854 W/m2K.
    let u = glazing_u_in_wind(5.8, 0.0, 0.0, 0.837).unwrap();
    assert!((u - 3.854).abs() < 0.002, "{u}");
    assert!(matches!(
        glazing_u_in_wind(30.0, 1.0, 0.0, 0.837),
        Err(EnergyError::InvalidParameter {
            name: "glazing_u_w_m2k",
            ..
        })
    ));
    assert!(glazing_u_in_wind(5.8, f64::NAN, 0.0, 0.837).is_err());
    assert!(glazing_u_in_wind(5.8, -1.0, 0.0, 0.837).is_err());
}

#[test]
fn hourly_glazing_u_equals_the_constant_u_it_repeats() {
    // The hourly path with every hour at 4.0 W/m2K against the plain constant-U network.
    let n = 72;
    let te = daily_wave(n, 5.0, 8.0);
    let sol = daily_sun(n, 20_000.0);
    let ig = vec![5_000.0; n];
    let constant = Zone {
        glazing_u_w_m2k: 4.0,
        ..rc_zone()
    };
    let hourly = Zone {
        glazing_u_w_m2k: 5.8,
        glazing_u_hourly_w_m2k: Some(vec![4.0; n]),
        ..rc_zone()
    };
    let opts = SimOptions::default();
    let a = simulate(&constant, &te, SolarInput::GainsW(&sol), &ig, &opts).unwrap();
    let b = simulate(&hourly, &te, SolarInput::GainsW(&sol), &ig, &opts).unwrap();
    for h in 0..n {
        assert!((a.heating_w[h] - b.heating_w[h]).abs() <= 1e-9 * (1.0 + a.heating_w[h]));
        assert!((a.cooling_w[h] - b.cooling_w[h]).abs() <= 1e-9 * (1.0 + a.cooling_w[h]));
        assert!((a.air_temperature_c[h] - b.air_temperature_c[h]).abs() < 1e-9);
        assert!((a.mass_temperature_c[h] - b.mass_temperature_c[h]).abs() < 1e-9);
    }
    let short = Zone {
        glazing_u_hourly_w_m2k: Some(vec![4.0; n - 1]),
        ..rc_zone()
    };
    assert!(matches!(
        simulate(&short, &te, SolarInput::GainsW(&sol), &ig, &opts),
        Err(EnergyError::LengthMismatch {
            name: "glazing_u_hourly_w_m2k",
            ..
        })
    ));
}

#[test]
fn internal_mass_follows_iso_13790_eqs_65_66() {
    // By hand: 100 m2 at 100 kJ/m2K and 50 m2 at 200 kJ/m2K: C_m = 2e7 J/K,
    // sum A kappa^2 = 1e12 + 2e12, A_m = 4e14 / 3e12 = 133.33 m2.
    let m = internal_mass(&[
        MassElement {
            area_m2: 100.0,
            areal_heat_capacity_j_m2k: 100_000.0,
        },
        MassElement {
            area_m2: 50.0,
            areal_heat_capacity_j_m2k: 200_000.0,
        },
    ])
    .unwrap();
    assert!((m.capacity_j_k - 2.0e7).abs() < 1e-3);
    assert!((m.area_m2 - 400.0 / 3.0).abs() < 1e-9);
    // Equal kappa: A_m is the elements' whole area.
    let eq = internal_mass(&[
        MassElement {
            area_m2: 30.0,
            areal_heat_capacity_j_m2k: 50_000.0,
        },
        MassElement {
            area_m2: 70.0,
            areal_heat_capacity_j_m2k: 50_000.0,
        },
    ])
    .unwrap();
    assert!((eq.area_m2 - 100.0).abs() < 1e-9);
    assert!(internal_mass(&[]).is_err());
    // The zone uses it in place of the class.
    let zone = Zone {
        internal_mass: Some(m),
        total_internal_area_m2: Some(1000.0),
        ..rc_zone()
    };
    let n = network(&zone).unwrap();
    assert_eq!(n.c_m, m.capacity_j_k);
    assert!((n.h_tr_ms - 9.1 * m.area_m2).abs() < 1e-9);
}

/// A 100 m2 roof of U 0.5 (R_se U A = 2 m2), absorptance 0.6, emissivity 0.9, under the sky.
fn hand_roof() -> OpaqueSolar {
    OpaqueSolar {
        area_m2: 100.0,
        u_w_m2k: 0.5,
        absorptance: 0.6,
        emissivity: 0.9,
        sky_form_factor: 1.0,
        sky_temperature_difference_k: 11.0,
    }
}

#[test]
fn opaque_roof_solar_follows_iso_13790_11_4_6() {
    // ISO 13790:2008 eq. 44/45 by hand: 100 m2 roof, U 0.5, R_se 0.04 -> R_se U A = 2 m2;
    // absorptance 0.6 at 500 W/m2 gives 600 W; sky loss F_r 1 x 2 x h_r (5 x 0.9) x 11 K = 99 W.
    let roof = hand_roof();
    let g = opaque_solar_gains_w(&roof, &[500.0, 0.0]).unwrap();
    assert!((g[0] - 501.0).abs() < 1e-9, "{g:?}");
    assert!((g[1] + 99.0).abs() < 1e-9, "{g:?}");
    let bad = OpaqueSolar {
        absorptance: 1.5,
        ..roof
    };
    assert!(matches!(
        opaque_solar_gains_w(&bad, &[0.0]),
        Err(EnergyError::InvalidParameter {
            name: "absorptance",
            ..
        })
    ));
    assert!(opaque_solar_gains_w(&roof, &[f64::NAN]).is_err());
}

#[test]
fn solar_shares_account_for_all_the_transmitted_solar() {
    // simple_zone() by hand (ISO 13790 C.2, C.3): A_m / A_t = 250 / 450, lost H_tr,w / (9.1 A_t)
    // = 40 / 4095, surface the rest.
    let net = network(&simple_zone()).unwrap();
    let (mass, lost) = (250.0 / 450.0, 40.0 / 4095.0);
    let area = solar_shares(&net, SolarDistribution::AreaWeighted).unwrap();
    assert!((area.mass - mass).abs() < 1e-12, "{area:?}");
    assert!((area.lost - lost).abs() < 1e-12, "{area:?}");
    assert!(
        (area.surface - (1.0 - mass - lost)).abs() < 1e-12,
        "{area:?}"
    );
    // On the floor with absorptance 0.6: 0.6 to the mass, the reflected 0.4 shared by area.
    let floor = solar_shares(&net, SolarDistribution::Floor { absorptance: 0.6 }).unwrap();
    assert!((floor.mass - (0.6 + 0.4 * mass)).abs() < 1e-12, "{floor:?}");
    assert!((floor.lost - 0.4 * lost).abs() < 1e-12, "{floor:?}");
    assert!((floor.surface - 0.4 * (1.0 - mass - lost)).abs() < 1e-12);
    // A black floor takes it all; a white one reflects it all, which is the area split.
    let black = solar_shares(&net, SolarDistribution::Floor { absorptance: 1.0 }).unwrap();
    assert_eq!((black.surface, black.mass, black.lost), (0.0, 1.0, 0.0));
    assert_eq!(
        solar_shares(&net, SolarDistribution::Floor { absorptance: 0.0 }).unwrap(),
        area
    );
    for a in [0.0, 0.3, 0.7, 1.0] {
        let s = solar_shares(&net, SolarDistribution::Floor { absorptance: a }).unwrap();
        assert!(
            (s.surface + s.mass + s.lost - 1.0).abs() < 1e-12,
            "{a}: {s:?}"
        );
    }
    for bad in [f64::NAN, -0.1, 1.5] {
        assert!(matches!(
            solar_shares(&net, SolarDistribution::Floor { absorptance: bad }),
            Err(EnergyError::InvalidParameter {
                name: "floor_solar_absorptance",
                ..
            })
        ));
    }
}

#[test]
fn solar_on_the_floor_warms_a_closed_box_by_q_over_c() {
    // No glazing, no opaque element, an air change of 1e-9 per hour (H_ve = 1e-7 W/K: the 5R1C
    // needs one), no heating or cooling: one hour of 100 kW of transmitted solar stays in the box
    // and warms it by Q / C_m = 3.6e8 J / 16.5e6 J/K = 21.818 K, whichever node it lands on
    // (the surface node has no capacity). Tolerance 1e-6 K, set before the run: the air change
    // takes about 1e-2 J of the 3.6e8.
    let zone = Zone {
        roof_area_m2: 0.0,
        glazing_area_m2: 0.0,
        infiltration_ach: 1e-9,
        heating_setpoint_c: -50.0,
        cooling_setpoint_c: 60.0,
        max_heating_w: 0.0,
        max_cooling_w: 0.0,
        ..simple_zone()
    };
    let n = 4;
    let te = vec![20.0; n];
    let transmitted = [1e5, 0.0, 0.0, 0.0];
    let other = vec![0.0; n];
    let expected = 20.0 + 1e5 * 3600.0 / 16.5e6;
    for distribution in [
        SolarDistribution::AreaWeighted,
        SolarDistribution::Floor { absorptance: 0.7 },
        SolarDistribution::Floor { absorptance: 1.0 },
    ] {
        let options = SimOptions {
            solar_distribution: distribution,
            ..no_warmup(20.0)
        };
        let solar = SolarInput::Parts {
            transmitted_w: &transmitted,
            other_w: &other,
        };
        let r = simulate(&zone, &te, solar, &vec![0.0; n], &options).unwrap();
        for h in 2..n {
            for (name, t) in [
                ("mass", r.mass_temperature_c[h]),
                ("surface", r.surface_temperature_c[h]),
                ("air", r.air_temperature_c[h]),
            ] {
                assert!(
                    (t - expected).abs() < 1e-6,
                    "{distribution:?} hour {h} {name}: {t} vs {expected}"
                );
            }
        }
        assert_eq!(r.heating_kwh + r.cooling_kwh, 0.0);
    }
}

#[test]
fn solar_parts_by_area_equal_the_summed_gains() {
    // The split input with ISO 13790's area split against the plain path it generalises: the
    // same network with the two series summed (GainsW). Relative 1e-9: only the order of the
    // additions differs.
    let n = 96;
    let te = daily_wave(n, 8.0, 15.0);
    let transmitted = daily_sun(n, 6_000.0);
    let other: Vec<f64> = (0..n).map(|h| -800.0 + 50.0 * (h % 24) as f64).collect();
    let sum: Vec<f64> = transmitted.iter().zip(&other).map(|(a, b)| a + b).collect();
    let ig = vec![500.0; n];
    let z = simple_zone();
    let o = SimOptions::default();
    let parts = SolarInput::Parts {
        transmitted_w: &transmitted,
        other_w: &other,
    };
    let a = simulate(&z, &te, parts, &ig, &o).unwrap();
    let b = simulate(&z, &te, SolarInput::GainsW(&sum), &ig, &o).unwrap();
    for (x, y) in [
        (a.heating_kwh, b.heating_kwh),
        (a.cooling_kwh, b.cooling_kwh),
    ] {
        assert!((x - y).abs() <= 1e-9 * y.abs().max(1.0), "{x} vs {y}");
    }
    assert!(
        a.heating_kwh > 0.0 && a.cooling_kwh > 0.0,
        "{} {}",
        a.heating_kwh,
        a.cooling_kwh
    );
    // Negative transmitted solar is refused, naming the series.
    let bad = vec![-1.0; n];
    let e = simulate(
        &z,
        &te,
        SolarInput::Parts {
            transmitted_w: &bad,
            other_w: &other,
        },
        &ig,
        &o,
    )
    .unwrap_err();
    assert!(e.to_string().contains("transmitted_w"), "{e}");
}

#[test]
fn the_day_of_week_follows_the_dates_past_a_left_out_29_february() {
    // 2024: 1 January a Monday, 28 February a Wednesday, 1 March a Friday (the Gregorian
    // calendar); the rows of a leap year with 29 February left out, 8760 hours.
    let (mut year, mut month, mut day) = (vec![], vec![], vec![]);
    let days = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
    for (m, &n) in days.iter().enumerate() {
        for d in 1..=n {
            for _ in 0..24 {
                year.push(2024);
                month.push(m as u8 + 1);
                day.push(d as u8);
            }
        }
    }
    assert_eq!(year.len(), 8760);
    let c = Calendar::of(&year, &month, &day);
    assert_eq!(c.first_weekday, 0);
    assert_eq!(c.leap_day_left_out_at_hour, Some(59 * 24));
    assert_eq!(c.weekday_of_hour(58 * 24 + 23), 2, "28 February, Wednesday");
    assert_eq!(c.weekday_of_hour(59 * 24), 4, "1 March, Friday");
    assert_eq!(c.weekday_of_hour(8759), 1, "31 December 2024, Tuesday");
    // The office's gains follow: Saturday 2 March is a weekend day, Friday 1 March is not.
    let o = office();
    let gains = o.hourly_internal_gains_on_w(1.0, 8760, &c).unwrap();
    let noon = |d: usize| gains[d * 24 + 12];
    assert_eq!(noon(59), o.gains_w_m2(12, false));
    assert_eq!(noon(60), o.gains_w_m2(12, true));
    assert!(o.gains_w_m2(12, false) > o.gains_w_m2(12, true));
    // A typical year whose February (2016, 28 days) and March (2011) come from different years
    // counts its days on.
    year[59 * 24..].fill(2011);
    year[..59 * 24].fill(2016);
    let tmy = Calendar::of(&year, &month, &day);
    assert_eq!(tmy.leap_day_left_out_at_hour, None);
    assert_eq!(tmy.weekday_of_hour(59 * 24), (tmy.first_weekday + 59) % 7);
}

#[test]
fn the_sky_temperature_is_the_black_body_temperature_of_the_infrared() {
    // IR = sigma T^4 of a black body at 260 K gives 260 K back.
    let sigma = 5.670_374_419e-8;
    let t = sky_temperature_c(sigma * 260f64.powi(4)).unwrap();
    assert!((t - (260.0 - 273.15)).abs() < 1e-9, "{t}");
    // A clear night by Berdahl and Martin (1984): eps_sky = 0.711 + 0.56 (T_dp / 100) + 0.73
    // (T_dp / 100)^2 with the dew point in °C, so 0.711 at 0 °C; under 10 °C air the infrared
    // is 0.711 sigma (283.15 K)^4 = 259.15 W/m2 and the sky 283.15 x 0.711^(1/4) K = -13.14 °C,
    // 23.1 K below the air where ISO 13790 11.4.6 takes 11 K (0.711^(1/4) = 0.918265).
    let ir = 0.711 * sigma * 283.15f64.powi(4);
    assert!((ir - 259.15).abs() < 0.01, "{ir}");
    let t = sky_temperature_c(ir).unwrap();
    assert!((t - (-13.14)).abs() < 0.01, "{t}");
    for bad in [f64::NAN, -1.0, 2000.0] {
        assert!(matches!(
            sky_temperature_c(bad),
            Err(EnergyError::InvalidParameter {
                name: "horizontal_infrared_w_m2",
                ..
            })
        ));
    }
}

#[test]
fn the_inside_film_by_natural_convection_has_its_analytic_balance() {
    // Built so the balance is exact: 8 K between the room air (20 °C) and the glass (12 °C)
    // gives h_c = 1.31 x 8^(1/3) = 2.62 and, with EN 673's h_r = 4.4 (eps 0.837), q = 7.02 x 8
    // = 56.16 W/m2; the glass and its outside film carry it to 0 °C outdoors with R_out = 12 /
    // 56.16 m2K/W. The rated U holds EN 673's inside film 1/8.0 in place of the 1/7.02:
    // 1/U_rated = 0.125 + R_out. The U in these conditions is q / 20 K = 2.808 W/m2K.
    let r_out = 12.0 / 56.16;
    let u_rated = 1.0 / (0.125 + r_out);
    let (u, t_g) =
        glazing_u_with_inside_convection(u_rated, None, 20.0, 0.0, 0.837, GlassConvection::Tarp)
            .unwrap();
    assert!((u - 2.808).abs() < 1e-9, "{u}");
    assert!((t_g - 12.0).abs() < 1e-9, "{t_g}");
    // The same glass warmed from outside (46 °C out, 26 °C in): the glass at 34 °C, the same U.
    let (u, t_g) =
        glazing_u_with_inside_convection(u_rated, None, 26.0, 46.0, 0.837, GlassConvection::Tarp)
            .unwrap();
    assert!((u - 2.808).abs() < 1e-9, "{u}");
    assert!((t_g - 34.0).abs() < 1e-9, "{t_g}");
    // The outside film given as the rated one is the rated case; a stiller one lowers U.
    let (u, _) = glazing_u_with_inside_convection(
        u_rated,
        Some(R_SE),
        20.0,
        0.0,
        0.837,
        GlassConvection::Tarp,
    )
    .unwrap();
    assert!((u - 2.808).abs() < 1e-9, "{u}");
    // No temperature difference: convection vanishes, radiation alone, 1/U = 1/4.4 + R_out.
    let (u, _) =
        glazing_u_with_inside_convection(u_rated, None, 20.0, 20.0, 0.837, GlassConvection::Tarp)
            .unwrap();
    assert!((u - 1.0 / (1.0 / 4.4 + r_out)).abs() < 1e-9, "{u}");
    // Single glazing 5.8 holds EN 673's films; above 1 / (0.125 + 0.04) it cannot.
    assert!(
        glazing_u_with_inside_convection(5.8, None, 20.0, 0.0, 0.837, GlassConvection::Tarp)
            .is_ok()
    );
    assert!(matches!(
        glazing_u_with_inside_convection(6.5, None, 20.0, 0.0, 0.837, GlassConvection::Tarp),
        Err(EnergyError::InvalidParameter {
            name: "glazing_u_w_m2k",
            ..
        })
    ));
    assert!(glazing_u_with_inside_convection(
        5.8,
        None,
        f64::NAN,
        0.0,
        0.837,
        GlassConvection::Tarp
    )
    .is_err());
}

#[test]
fn the_inside_film_by_iso_15099_has_its_analytic_balance() {
    // As the TARP case above, with ISO 15099:2003 8.3.2.2's film on a 2.82 m pane: 7 K between the
    // room air (20 °C) and the glass (13 °C) gives h_c = 1.824114 W/m2K (the standard's
    // equations worked by hand in iso52016/tests.rs: Ra 1.6876e10, laminar, Nu 0.56 Ra^(1/4)) and,
    // with EN 673's h_r = 4.4, q = 6.224114 x 7 W/m2; the glass and its outside film carry it to
    // 0 °C with R_out = 13 / q; the rated U holds EN 673's 1/8.0 in place of 1/6.224114.
    let q = (1.824114 + 4.4) * 7.0;
    let r_out = 13.0 / q;
    let u_rated = 1.0 / (0.125 + r_out);
    let iso = GlassConvection::Iso15099 { height_m: 2.82 };
    let (u, t_g) = glazing_u_with_inside_convection(u_rated, None, 20.0, 0.0, 0.837, iso).unwrap();
    // The hand value's six decimals bound the agreement.
    assert!((u / (q / 20.0) - 1.0).abs() < 1e-6, "{u}");
    assert!((t_g - 13.0).abs() < 1e-5, "{t_g}");
    // The same pane under TARP's 1.31 x 7^(1/3) = 2.5058 W/m2K (turbulent, height-free) would run
    // warmer and lose more: ISO 15099's laminar film on a 2.82 m pane is the smaller.
    let (u_tarp, _) =
        glazing_u_with_inside_convection(u_rated, None, 20.0, 0.0, 0.837, GlassConvection::Tarp)
            .unwrap();
    assert!(u_tarp > u, "{u_tarp} {u}");
}

#[test]
fn an_hourly_sky_difference_gives_the_flow_of_each_hour() {
    let roof = hand_roof();
    let irradiance = [500.0, 0.0, 0.0];
    let constant = opaque_solar_gains_w(&roof, &irradiance).unwrap();
    let same = opaque_solar_gains_under_sky_w(&roof, &irradiance, Some(&[11.0; 3])).unwrap();
    assert_eq!(constant, same);
    // R_se U A = 2 W/K; the sky part 2 x 5 x 0.9 x dtheta = 9 dtheta W; the sun 0.6 x 2 x 500.
    let hourly =
        opaque_solar_gains_under_sky_w(&roof, &irradiance, Some(&[20.0, 0.0, -2.0])).unwrap();
    for (got, want) in hourly.iter().zip([600.0 - 180.0, 0.0, 18.0]) {
        assert!((got - want).abs() < 1e-9, "{got} {want}");
    }
    assert!(matches!(
        opaque_solar_gains_under_sky_w(&roof, &irradiance, Some(&[1.0; 2])),
        Err(EnergyError::LengthMismatch { .. })
    ));
}

#[test]
fn the_wind_at_a_height_follows_the_power_law() {
    // The station's own terrain and height give its wind back: (270/10)^0.14 (10/270)^0.14 = 1.
    let v = wind_speed_at_height_m_s(3.0, 10.0, Terrain::Country).unwrap();
    assert!((v - 3.0).abs() < 1e-12, "{v}");
    // Suburbs at 5 m: 27^0.14 x (5/370)^0.22 = 1.58632 x 0.38794 = 0.61540 (by hand).
    let v = wind_speed_at_height_m_s(1.0, 5.0, Terrain::Suburbs).unwrap();
    assert!((v - 0.61540).abs() < 1e-4, "{v}");
    // A city at 5 m: 1.58632 x (5/460)^0.33 = 1.58632 x 0.22488 = 0.35673.
    let v = wind_speed_at_height_m_s(1.0, 5.0, Terrain::City).unwrap();
    assert!((v - 0.35673).abs() < 1e-4, "{v}");
    assert!(wind_speed_at_height_m_s(1.0, 0.0, Terrain::City).is_err());
    assert!(wind_speed_at_height_m_s(-1.0, 5.0, Terrain::City).is_err());
}

/// The glazed box of `eplus_box_hall_comparison` by EN ISO 52016-1's hourly method: the roof's
/// 50 mm EPS on 100 mm concrete, the adiabatic 200 mm slab, the four single-glazed walls (the
/// 10 mm frame strips, 5.6 m2, left out), 0.5 ACH, sports-hall gains, 20 / 26 C, the sky from
/// the infrared as EnergyPlus takes it; the transmitted solar as the 5R1C's (isotropic, F_w g).
#[test]
#[ignore = "prints the ISO 52016-1 side of the EnergyPlus comparison; run with --ignored --nocapture"]
fn eplus_box_hall_iso52016() {
    use super::iso52016::{
        simulate as simulate_52016, Body, Climate as Climate52016, Element, Exterior, FilmUpdate,
        HeatFlow, InsideConvection, Layer, Options as Options52016, Outside, SolarTarget,
        WindConvection, Zone as Zone52016,
    };
    let Some((te, wind, infrared, rows)) = box_weather() else {
        return;
    };
    let (lx, ly, h) = (72.0, 48.0, 10.0);
    let (a_s, a_e) = ((lx - 0.02) * (h - 0.02), (ly - 0.02) * (h - 0.02));
    let irradiance = [(0.0, -1.0), (0.0, 1.0), (1.0, 0.0), (-1.0, 0.0)]
        .map(|normal| vertical_irradiance(&rows, 45.0, 8.0, normal));
    let facades: Vec<GlazedFacade> = irradiance
        .iter()
        .zip([a_s, a_s, a_e, a_e])
        .map(|(i, a)| GlazedFacade {
            irradiance_w_m2: i,
            glazing_area_m2: a,
        })
        .collect();
    let transmitted =
        solar_gains_from_irradiance(&facades, 0.85, F_W_NON_SCATTERING, 8760).unwrap();
    let a_f = lx * ly;
    let gains = sports_hall().hourly_internal_gains_w(a_f, 8760, 0).unwrap();
    let ghi: Vec<f64> = rows.iter().map(|r| r.2).collect();
    let sky: Vec<f64> = (0..8760)
        .map(|h| te[h] - sky_temperature_c(infrared[h]).unwrap())
        .collect();
    // EnergyPlus's terrain in the script is `City`; the walls' mean height 5 m, the roof 10 m.
    let at = |z: f64| -> Vec<f64> {
        wind.iter()
            .map(|&v| wind_speed_at_height_m_s(v, z, Terrain::City).unwrap())
            .collect()
    };
    let (wind_walls, wind_roof) = (at(5.0), at(10.0));
    let concrete = |d: f64| Layer {
        thickness_m: d,
        conductivity_w_mk: 2.0,
        density_kg_m3: 2400.0,
        heat_capacity_j_kgk: 1000.0,
    };
    let (no_sun, no_sky) = (vec![0.0; 8760], vec![0.0; 8760]);
    // The outer films in the wind: EN ISO 6946's, or DOE-2 (with `doe2` set) with the
    // EnergyPlus engine's roughness: the roof's EPS smooth (1.11, windward: horizontal), the
    // glass very smooth (1.0, the walls half windward).
    let doe2 = std::cell::Cell::new(false);
    // EnergyPlus's TARP as it takes windows and the sky: ISO 15099 on the glazing's inside face
    // (the windows 9.98 m high) and the walls' sky share F^(3/2) (`natural_iso15099`, `sky_view:
    // tarp` of the node).
    let eplus_like = std::cell::Cell::new(false);
    let eplus_sky = std::cell::Cell::new(false);
    const ROOF_SMOOTH: (f64, f64) = (1.11, 1.0);
    const GLASS: (f64, f64) = (1.0, 0.5);
    let outside = |(roughness_multiplier, windward_share): (f64, f64)| {
        if doe2.get() {
            WindConvection::Doe2 {
                roughness_multiplier,
                windward_share,
            }
        } else {
            WindConvection::Iso6946
        }
    };
    // Which inside faces take TARP's natural convection, and how its films follow the hour.
    #[derive(Clone, Copy, PartialEq)]
    enum Inside {
        Standard,
        Glazing(FilmUpdate),
        All(FilmUpdate),
    }
    let run_inside = |label: &str,
                      roof_absorptance: f64,
                      local: bool,
                      floor: bool,
                      sun: bool,
                      inside: Inside| {
        let convection = |glazing: bool| match inside {
            Inside::All(_) if glazing && eplus_like.get() => {
                InsideConvection::Iso15099Window { height_m: h - 0.02 }
            }
            Inside::All(_) => InsideConvection::Natural,
            Inside::Glazing(_) if glazing => InsideConvection::Natural,
            _ => InsideConvection::Standard,
        };
        let update = match inside {
            Inside::Glazing(u) | Inside::All(u) => u,
            Inside::Standard => FilmUpdate::PreviousHour,
        };
        let elements = vec![
            Element {
                area_m2: a_f,
                inside: HeatFlow::Upward,
                inside_convection: convection(false),
                body: Body::Layers(vec![
                    Layer {
                        thickness_m: 0.05,
                        conductivity_w_mk: 0.038,
                        density_kg_m3: 20.0,
                        heat_capacity_j_kgk: 1450.0,
                    },
                    concrete(0.1),
                ]),
                outside: Outside::Air(Exterior {
                    solar_absorptance: roof_absorptance,
                    emissivity: 0.9,
                    sky_view_factor: 1.0,
                    irradiance_w_m2: Some(&ghi),
                    wind_m_s: local.then_some(wind_roof.as_slice()),
                    wind_convection: outside(ROOF_SMOOTH),
                }),
            },
            Element {
                area_m2: 2.0 * (a_s + a_e),
                inside: HeatFlow::Horizontal,
                inside_convection: convection(true),
                body: Body::Light { u_w_m2k: 5.8 },
                outside: Outside::Air(Exterior {
                    solar_absorptance: 0.0,
                    emissivity: 0.837,
                    sky_view_factor: if eplus_sky.get() {
                        super::hall::sky_share(super::hall::SkyView::Tarp, 0.5)
                    } else {
                        0.5
                    },
                    irradiance_w_m2: None,
                    wind_m_s: local.then_some(wind_walls.as_slice()),
                    wind_convection: outside(GLASS),
                }),
            },
            Element {
                area_m2: a_f,
                inside: HeatFlow::Downward,
                inside_convection: convection(false),
                body: Body::Layers(vec![concrete(0.2)]),
                outside: Outside::Adiabatic,
            },
        ];
        let zone = Zone52016 {
            elements,
            air_heat_capacity_j_k: RHO_C_AIR_J_M3K * a_f * h,
            ventilation_w_k: RHO_C_AIR_J_M3K * a_f * h * 0.5 / 3600.0,
            heating_setpoint_c: 20.0,
            cooling_setpoint_c: 26.0,
            max_heating_w: f64::INFINITY,
            max_cooling_w: f64::INFINITY,
            gains_convective_fraction: 0.5,
            solar: if floor {
                SolarTarget::Floor {
                    element: 2,
                    absorptance: 0.7,
                }
            } else {
                SolarTarget::Area
            },
            node_spacing_m: 0.02,
        };
        let climate = Climate52016 {
            outdoor_c: &te,
            sky_difference_k: if sun { &sky } else { &no_sky },
            transmitted_solar_w: if sun { &transmitted } else { &no_sun },
            internal_gains_w: &gains,
        };
        let start = std::time::Instant::now();
        let options = Options52016 {
            films: update,
            ..Options52016::default()
        };
        let y = simulate_52016(&zone, &climate, &options).unwrap();
        let ms = start.elapsed().as_secs_f64() * 1000.0;
        println!(
            "| {label} | {:.0} | {:.0} | {} nodes, {ms:.1} ms |",
            y.heating_kwh,
            y.cooling_kwh,
            y.network.capacity_j_k.len()
        );
        // As the EnergyPlus script prints its own: each element's inside-face conduction (into
        // the element at its inside face: the face node's storage and its link into the body)
        // over the heating hours, and over their sum of T_air - T_out, W/K.
        let kept = simulate_52016(
            &zone,
            &climate,
            &Options52016 {
                keep_nodes: true,
                ..options
            },
        )
        .unwrap();
        let nodes = kept.node_temperatures_c.as_ref().unwrap();
        let net = &kept.network;
        let hours: Vec<usize> = (1..8760).filter(|&h| kept.heating_w[h] > 0.0).collect();
        let dt: f64 = hours.iter().map(|&h| nodes[h][net.air] - te[h]).sum();
        for (name, en) in ["roof", "glazing", "floor"].iter().zip(&net.elements) {
            let body = net
                .links
                .iter()
                .find(|(i, j, _)| {
                    (*j == en.inner && (en.outer..en.inner).contains(i))
                        || (*i == en.inner && (en.outer..en.inner).contains(j))
                })
                .map(|&(i, j, g)| (if i == en.inner { j } else { i }, g))
                .unwrap();
            let wh: f64 = hours
                .iter()
                .map(|&h| {
                    let (now, before) = (&nodes[h], &nodes[h - 1]);
                    net.capacity_j_k[en.inner] * (now[en.inner] - before[en.inner]) / 3600.0
                        + body.1 * (now[en.inner] - now[body.0])
                })
                .sum();
            // The inside face's mean difference to the air over the heating hours.
            let below_air = hours
                .iter()
                .map(|&h| nodes[h][net.air] - nodes[h][en.inner])
                .sum::<f64>()
                / hours.len() as f64;
            println!(
                "    {name}: {:.0} kWh, {:.0} W/K over {} heating hours, its inside face {below_air:.2} K below the air",
                wh / 1000.0,
                wh / dt,
                hours.len()
            );
        }
        let air: f64 = hours
            .iter()
            .map(|&h| zone.ventilation_w_k * (nodes[h][net.air] - te[h]))
            .sum();
        println!(
            "    infiltration: {:.0} kWh, {:.0} W/K",
            air / 1000.0,
            air / dt
        );
    };
    let run_with = |label: &str, roof_absorptance: f64, local: bool, floor: bool, sun: bool| {
        run_inside(label, roof_absorptance, local, floor, sun, Inside::Standard)
    };
    let run = |label: &str, roof_absorptance: f64, local: bool, floor: bool| {
        run_with(label, roof_absorptance, local, floor, true)
    };
    println!(
        "transmitted solar: {:.0} kWh/a",
        transmitted.iter().sum::<f64>() / 1000.0
    );
    println!("| ISO 52016-1 variant | heating kWh | cooling kWh | |");
    run("standard films, solar on the floor", 0.7, false, true);
    run("standard films, solar by area", 0.7, false, false);
    run(
        "films in the local wind, solar on the floor",
        0.7,
        true,
        true,
    );
    run("films in the local wind, solar by area", 0.7, true, false);
    run("roof dark (0.01), standard films, floor", 0.01, false, true);
    run(
        "roof dark (0.01), films in the local wind, floor",
        0.01,
        true,
        true,
    );
    run(
        "roof dark (0.01), films in the local wind, by area",
        0.01,
        true,
        false,
    );
    // EnergyPlus's EPLUS_SHGC=0.01 EPLUS_SKY=air EPLUS_ROOF_ABS=0.01: no sun on or through any
    // face, no sky.
    run_with("no sun, no sky, standard films", 0.01, false, true, false);
    run_with(
        "no sun, no sky, films in the local wind",
        0.01,
        true,
        true,
        false,
    );
    // The glazing's inside convection by TARP (`glazing_inside_film: natural_convection`), and
    // as a diagnostic every inside face's.
    let lag = FilmUpdate::PreviousHour;
    let iterated = FilmUpdate::Iterated;
    for (name, inside) in [
        ("glazing TARP, lagged", Inside::Glazing(lag)),
        ("glazing TARP, iterated", Inside::Glazing(iterated)),
        ("all faces TARP, lagged", Inside::All(lag)),
        ("all faces TARP, iterated", Inside::All(iterated)),
        ("DOE-2 outside, all faces TARP, lagged", Inside::All(lag)),
        (
            "DOE-2 outside, all faces TARP, iterated",
            Inside::All(iterated),
        ),
        (
            "DOE-2 outside, all faces TARP, corrected",
            Inside::All(FilmUpdate::Corrected),
        ),
        ("DOE-2 outside, glazing TARP, lagged", Inside::Glazing(lag)),
        ("DOE-2 outside, standard inside", Inside::Standard),
    ] {
        doe2.set(name.starts_with("DOE-2"));
        for (what, roof, local, floor, sun) in [
            ("local wind, floor", 0.7, true, true, true),
            ("local wind, by area", 0.7, true, false, true),
            ("standard films, floor", 0.7, false, true, true),
            ("roof dark, local wind, floor", 0.01, true, true, true),
            ("no sun, no sky, local wind", 0.01, true, true, false),
        ] {
            run_inside(&format!("{name}, {what}"), roof, local, floor, sun, inside);
        }
    }
    doe2.set(true);
    let scenes = [
        ("local wind, floor", 0.7, true),
        ("roof dark, local wind, floor", 0.01, true),
        ("no sun, no sky, local wind", 0.01, false),
    ];
    for (windows, sky, count) in [(true, false, 3), (false, true, 1), (true, true, 3)] {
        eplus_like.set(windows);
        eplus_sky.set(sky);
        for &(what, roof, sun) in &scenes[..count] {
            run_inside(
                &format!("DOE-2 outside, TARP inside, ISO 15099 windows {windows}, TARP sky split {sky}, {what}"),
                roof,
                true,
                true,
                sun,
                Inside::All(FilmUpdate::Corrected),
            );
        }
    }
}
