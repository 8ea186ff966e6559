//! Criterion benchmark: one year (8760 h) of the ISO 13790 5R1C kernel for the 48 x 72 m glass sports hall.
//! Target: < 1 ms per year (RC_BuildingSimulator in Python: ~0.26 s, EnergyPlus: ~1.6 s for the same box).
use criterion::{criterion_group, criterion_main, Criterion};
use heliform_nodes::kernels::analysis::energy::{
    programs, simulate, MassClass, SimOptions, SolarInput, Zone,
};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let a_f = 48.0 * 72.0;
    let zone = Zone {
        floor_area_m2: a_f,
        volume_m3: a_f * 10.0,
        roof_area_m2: a_f,
        roof_u_w_m2k: 0.664,
        glazing_area_m2: 2400.0,
        glazing_u_w_m2k: 5.8,
        glazing_u_hourly_w_m2k: None,
        glazing_g_value: 0.85,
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
    };
    let te: Vec<f64> = (0..8760)
        .map(|h| {
            let y = 2.0 * std::f64::consts::PI * h as f64 / 8760.0;
            let d = 2.0 * std::f64::consts::PI * h as f64 / 24.0;
            12.0 - 11.0 * y.cos() - 5.0 * d.cos()
        })
        .collect();
    let sol: Vec<f64> = (0..8760)
        .map(|h| {
            let d = (h % 24) as f64;
            if (6.0..18.0).contains(&d) {
                300_000.0 * (std::f64::consts::PI * (d - 6.0) / 12.0).sin()
            } else {
                0.0
            }
        })
        .collect();
    let ig = programs::sports_hall()
        .hourly_internal_gains_w(a_f, 8760, 0)
        .unwrap();
    let opts = SimOptions::default();
    c.bench_function("energy_5r1c_year_8760h", |b| {
        b.iter(|| {
            simulate(
                black_box(&zone),
                black_box(&te),
                SolarInput::GainsW(black_box(&sol)),
                black_box(&ig),
                &opts,
            )
            .unwrap()
        })
    });
    // The same year with the glazing's U in each hour's wind (a network per hour).
    let windy = Zone {
        glazing_u_hourly_w_m2k: Some(
            (0..8760)
                .map(|h| 4.0 + 1.5 * (h as f64 * 0.37).sin().abs())
                .collect(),
        ),
        ..zone.clone()
    };
    c.bench_function("energy_5r1c_year_8760h_hourly_glazing_u", |b| {
        b.iter(|| {
            simulate(
                black_box(&windy),
                black_box(&te),
                SolarInput::GainsW(black_box(&sol)),
                black_box(&ig),
                &opts,
            )
            .unwrap()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
