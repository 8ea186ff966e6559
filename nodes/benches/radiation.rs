//! Radiation kernel benchmarks: 10,000 upward points under a ~10,000-triangle vault.
//! Sky from the test EPW (Perez, Reinhart MF:2 = 577 patches or Tregenza 145), Patches vs Sun.
use criterion::{criterion_group, criterion_main, Criterion};
use heliform_nodes::kernels::bvh::Bvh;
use heliform_nodes::kernels::radiation::{grid_irradiation, RayOptions};
use heliform_nodes::kernels::sky::{
    cumulative_sky, CumulativeSky, DirectMode, HourlyInput, SkyOptions, SkySubdivision,
};
use std::hint::black_box;

const EPW: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../examples/weather/tmy_45.000_8.000_2005_2023.epw"
);

/// Vault z = 3 + 7 (1 - (x/20)^2)(1 - (y/20)^2) over [-20, 20]^2, n x n quads, 2 n^2 triangles.
pub fn vault(n: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut v = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let x = -20.0 + 40.0 * i as f64 / n as f64;
            let y = -20.0 + 40.0 * j as f64 / n as f64;
            v.push([
                x,
                y,
                3.0 + 7.0 * (1.0 - (x / 20.0).powi(2)) * (1.0 - (y / 20.0).powi(2)),
            ]);
        }
    }
    let mut t = Vec::new();
    let w = (n + 1) as u32;
    for j in 0..n as u32 {
        for i in 0..n as u32 {
            let a = j * w + i;
            t.push([a, a + 1, a + w + 1]);
            t.push([a, a + w + 1, a + w]);
        }
    }
    (v, t)
}

/// Sky from the EPW with a Spencer sun position (see src/kernels/radiation/tests.rs).
fn epw_sky(subdivision: SkySubdivision, direct: DirectMode, merge: f64) -> CumulativeSky {
    const CUM: [u32; 12] = [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334];
    let text = std::fs::read_to_string(EPW).expect("weather file");
    let (mut dirs, mut zen, mut doy, mut ghi, mut dni, mut dhi) =
        (vec![], vec![], vec![], vec![], vec![], vec![]);
    for l in text.lines().skip(8).filter(|l| !l.trim().is_empty()) {
        let f: Vec<&str> = l.split(',').collect();
        let d =
            CUM[f[1].trim().parse::<usize>().unwrap() - 1] + f[2].trim().parse::<u32>().unwrap();
        let utc = f[3].trim().parse::<f64>().unwrap() - 0.5;
        let g = 2.0 * std::f64::consts::PI * (d as f64 - 1.0 + (utc - 12.0) / 24.0) / 365.0;
        let dec = 0.006918 - 0.399912 * g.cos() + 0.070257 * g.sin() - 0.006758 * (2.0 * g).cos()
            + 0.000907 * (2.0 * g).sin()
            - 0.002697 * (3.0 * g).cos()
            + 0.00148 * (3.0 * g).sin();
        let eot = 229.18
            * (0.000075 + 0.001868 * g.cos()
                - 0.032077 * g.sin()
                - 0.014615 * (2.0 * g).cos()
                - 0.040849 * (2.0 * g).sin());
        let h = (15.0 * (utc + 8.0 / 15.0 + eot / 60.0 - 12.0)).to_radians();
        let p = 45f64.to_radians();
        let v = [
            -dec.cos() * h.sin(),
            dec.sin() * p.cos() - dec.cos() * p.sin() * h.cos(),
            dec.sin() * p.sin() + dec.cos() * p.cos() * h.cos(),
        ];
        zen.push(v[2].clamp(-1.0, 1.0).acos().to_degrees());
        dirs.push(v);
        doy.push(d);
        ghi.push(f[13].parse().unwrap());
        dni.push(f[14].parse().unwrap());
        dhi.push(f[15].parse().unwrap());
    }
    let input = HourlyInput {
        sun_dirs: &dirs,
        dni_wh_m2: &dni,
        dhi_wh_m2: &dhi,
        ghi_wh_m2: &ghi,
        day_of_year: &doy,
        zenith_deg: &zen,
    };
    cumulative_sky(
        &input,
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
        let sky = epw_sky(sub, mode, merge);
        // 0.4 m grid over 40 x 40 m = 10,000 points at 0.8 m, curtain walls tau = 0.7.
        g.bench_function(name, |b| {
            b.iter(|| grid_irradiation(&v, &bvh, &fp, 0.8, 0.4, 0.7, black_box(&sky), &o).unwrap())
        });
    }
    g.finish();
    c.bench_function("cumulative_sky_reinhart2_8760h", |b| {
        b.iter(|| {
            epw_sky(
                SkySubdivision::Reinhart { mf: 2 },
                DirectMode::Patches { nearest: 1 },
                0.0,
            )
        })
    });
}

criterion_group!(radiation, benches);
criterion_main!(radiation);
