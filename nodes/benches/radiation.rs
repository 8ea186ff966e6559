//! Radiation kernel benchmarks: 10,000 upward points under a ~10,000-triangle vault.
//! Sky from the test EPW (Perez, Reinhart MF:2 = 577 patches or Tregenza 145), Patches vs Sun.
use criterion::{criterion_group, criterion_main, Criterion};
use heliform_nodes::kernels::analysis::radiation::{grid_irradiation, RayOptions};
use heliform_nodes::kernels::climate::epw::{parse_epw, Timestamps};
use heliform_nodes::kernels::climate::sky::{
    cumulative_sky, CumulativeSky, DirectMode, SkyOptions, SkySubdivision, WeatherSky,
};
use heliform_nodes::kernels::geometry::bvh::Bvh;
use std::hint::black_box;

#[path = "common/vault.rs"]
mod vault;
use vault::vault;

const EPW: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../examples/weather/tmy_45.000_8.000_2005_2023.epw"
);

/// The shipped weather year (the file's clock is UTC) with the sun by SPA.
fn weather() -> WeatherSky {
    let epw = parse_epw(&std::fs::read_to_string(EPW).expect("weather file")).unwrap();
    WeatherSky::from_weather(&epw, Timestamps::Utc).unwrap()
}

fn epw_sky(
    w: &WeatherSky,
    subdivision: SkySubdivision,
    direct: DirectMode,
    merge: f64,
) -> CumulativeSky {
    cumulative_sky(
        &w.input(),
        &SkyOptions {
            subdivision,
            direct,
            ground_reflectance: 0.2,
            perez_samples: 3,
            sun_merge_deg: merge,
        },
    )
    .unwrap()
}

fn benches(c: &mut Criterion) {
    let w = weather();
    let (v, t) = vault(70); // 9,800 triangles
    c.bench_function("bvh_build_9800_tris", |b| {
        b.iter(|| Bvh::build(black_box(&v), black_box(&t)).unwrap())
    });
    let bvh = Bvh::build(&v, &t).unwrap();
    let fp = [[-20.0, -20.0], [20.0, -20.0], [20.0, 20.0], [-20.0, 20.0]];
    let o = RayOptions::default();
    let mut g = c.benchmark_group("grid_10k_points");
    g.sample_size(10);
    let r2 = SkySubdivision::Reinhart { mf: 2 };
    for (name, sub, mode, merge) in [
        (
            "reinhart2_patches1",
            r2,
            DirectMode::Patches { nearest: 1 },
            0.0,
        ),
        (
            "tregenza_patches1",
            SkySubdivision::Tregenza,
            DirectMode::Patches { nearest: 1 },
            0.0,
        ),
        ("reinhart2_sun", r2, DirectMode::Sun, 0.0),
        ("reinhart2_sun_merge1deg", r2, DirectMode::Sun, 1.0),
        (
            "tregenza_sun",
            SkySubdivision::Tregenza,
            DirectMode::Sun,
            0.0,
        ),
    ] {
        let sky = epw_sky(&w, sub, mode, merge);
        // 0.4 m grid over 40 x 40 m = 10,000 points at 0.8 m, curtain walls tau = 0.7.
        g.bench_function(name, |b| {
            b.iter(|| grid_irradiation(&v, &bvh, &fp, 0.8, 0.4, 0.7, black_box(&sky), &o).unwrap())
        });
    }
    g.finish();
    c.bench_function("cumulative_sky_reinhart2_8760h", |b| {
        b.iter(|| {
            epw_sky(
                &w,
                SkySubdivision::Reinhart { mf: 2 },
                DirectMode::Patches { nearest: 1 },
                0.0,
            )
        })
    });
}

criterion_group!(radiation, benches);
criterion_main!(radiation);
