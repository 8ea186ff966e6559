//! Radiation kernel benchmarks: 10,000 upward points under a ~10,000-triangle vault.
//! Sky from the test EPW (Perez, Reinhart MF:2 = 577 patches or Tregenza 145), Patches vs Sun.
use criterion::{criterion_group, criterion_main, Criterion};
use heliform_nodes::kernels::analysis::radiation::interreflection::{
    sphere_directions, GatherDirections,
};
use heliform_nodes::kernels::analysis::radiation::{grid_irradiation, RayOptions};
use heliform_nodes::kernels::climate::epw::{parse_epw, Timestamps};
use heliform_nodes::kernels::climate::sky::{
    cumulative_sky, diffuse_skies, sky_patches, CumulativeSky, DirectMode, HourlyInput, SkyOptions,
    SkySubdivision, WeatherSky,
};
use heliform_nodes::kernels::geometry::bvh::{
    Bvh, FanTracer, OriginRays, ParallelRays, RayFan, RingTracer, SkyRings,
};
use heliform_nodes::kernels::monitor::Unmonitored;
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
    // Many rays from each of 100 points 1 m above the floor of a vault of 1,800 triangles (the
    // Heimberg shell's size at 2 m): Daylight's sky component (9,232 directions, MF:4) and the
    // interreflection's gather (2,320, MF:2), through the tree, through a light buffer and as a
    // fan (the directions binned once, each triangle testing its cells' directions).
    let (v, t) = vault(30);
    let shell = Bvh::build(&v, &t).unwrap();
    let origins: Vec<[f64; 3]> = (0..100)
        .map(|k| {
            [
                -18.0 + 3.6 * (k % 10) as f64,
                -18.0 + 3.6 * (k / 10) as f64,
                1.0,
            ]
        })
        .collect();
    let mut g = c.benchmark_group("rays_from_100_points");
    g.sample_size(10);
    for (name, dirs) in [
        ("mf4_any_hit", GatherDirections::Fine),
        ("mf2_closest_hit", GatherDirections::Standard),
    ] {
        let up: Vec<[f64; 3]> = sphere_directions(dirs)
            .into_iter()
            .map(|(d, _)| d)
            .filter(|d| d[2] > 0.0)
            .collect();
        let n = ((up.len() as f64 / 6.0).sqrt().ceil() as usize).clamp(4, 64);
        for (path, make) in [("tree", None), ("light_buffer", Some(n))] {
            g.bench_function(format!("{name}_{path}"), |b| {
                b.iter(|| {
                    let mut rays = match make {
                        None => OriginRays::through_tree(&shell),
                        Some(n) => OriginRays::through_buffer(&shell, n),
                    };
                    let mut hits = 0usize;
                    for &o in &origins {
                        rays.aim(o);
                        for &d in &up {
                            let hit = if name.ends_with("any_hit") {
                                rays.any_hit(d, f64::INFINITY)
                            } else {
                                rays.closest_hit(d, f64::INFINITY).is_some()
                            };
                            hits += usize::from(hit);
                        }
                    }
                    hits
                })
            });
        }
        let fan = RayFan::new(&up);
        g.bench_function(format!("{name}_fan"), |b| {
            b.iter(|| {
                let mut tracer = FanTracer::new(&fan, &shell);
                let (mut hit, mut closest) = (Vec::new(), Vec::new());
                let mut hits = 0usize;
                for &o in &origins {
                    if name.ends_with("any_hit") {
                        tracer.any_hits(o, |_| Some(f64::INFINITY), &mut hit);
                        hits += hit.iter().filter(|h| **h).count();
                    } else {
                        tracer.closest_hits(o, |_| Some(f64::INFINITY), &mut closest);
                        hits += closest.iter().filter(|h| h.is_some()).count();
                    }
                }
                hits
            })
        });
        if name.ends_with("any_hit") {
            // The same rays counted along their rings of altitude.
            let rings = SkyRings::new(&shell, &up).expect("the gather's directions lie on rings");
            g.bench_function(format!("{name}_rings"), |b| {
                b.iter(|| {
                    let mut tracer = RingTracer::new(&rings, &shell);
                    let mut hit = Vec::new();
                    let mut hits = 0usize;
                    for &o in &origins {
                        tracer.any_hits(o, |_| Some(f64::INFINITY), &mut hit);
                        hits += hit.iter().filter(|h| **h).count();
                    }
                    hits
                })
            });
        }
    }
    g.finish();
    // One set of directions from each of 700 points 1 m above the floor of the same vault (the
    // Heimberg grid's size at 2 m): the Tregenza sky (145), the gather (2,320 closest hits) and
    // Daylight's (9,232), through the tree or as fans against parallel rays (each direction's
    // triangles projected once for all the points).
    let origins: Vec<[f64; 3]> = (0..700)
        .map(|k| {
            [
                -19.0 + 1.5 * (k % 26) as f64,
                -19.0 + 1.4 * (k / 26) as f64,
                1.0,
            ]
        })
        .collect();
    let tregenza: Vec<[f64; 3]> = sky_patches(SkySubdivision::Tregenza)
        .unwrap()
        .iter()
        .map(|p| p.cells(1)[0].0)
        .collect();
    let mut g = c.benchmark_group("parallel_rays_from_700_points");
    g.sample_size(10);
    for (name, up, closest) in [
        ("tregenza_any_hit", tregenza, false),
        ("mf2_closest_hit", upward(GatherDirections::Standard), true),
        ("mf4_any_hit", upward(GatherDirections::Fine), false),
    ] {
        let all = |_| Some(f64::INFINITY);
        if up.len() < 256 {
            g.bench_function(format!("{name}_tree"), |b| {
                b.iter(|| {
                    let mut rays = OriginRays::through_tree(&shell);
                    let mut hits = 0usize;
                    for &o in &origins {
                        rays.aim(o);
                        for &d in &up {
                            hits += usize::from(rays.any_hit(d, f64::INFINITY));
                        }
                    }
                    hits
                })
            });
        } else {
            let fan = RayFan::new(&up);
            g.bench_function(format!("{name}_fan"), |b| {
                b.iter(|| {
                    let mut tracer = FanTracer::new(&fan, &shell);
                    let (mut hit, mut hits) = (Vec::new(), Vec::new());
                    let mut count = 0usize;
                    for &o in &origins {
                        if closest {
                            tracer.closest_hits(o, all, &mut hits);
                            count += hits.iter().filter(|h| h.is_some()).count();
                        } else {
                            tracer.any_hits(o, all, &mut hit);
                            count += hit.iter().filter(|h| **h).count();
                        }
                    }
                    count
                })
            });
        }
        g.bench_function(format!("{name}_parallel_rays"), |b| {
            b.iter(|| {
                let rays = ParallelRays::new(&shell, origins.clone());
                let mut bundle = rays.bundle();
                let (mut hit, mut hits) = (Vec::new(), Vec::new());
                let mut count = 0usize;
                for &d in &up {
                    if closest {
                        bundle.closest_hits(d, all, &mut hits);
                        count += hits.iter().filter(|h| h.is_some()).count();
                    } else {
                        bundle.any_hits(d, all, &mut hit);
                        count += hit.iter().filter(|h| **h).count();
                    }
                }
                count
            })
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
    // The same with the year's diffuse skies computed before (what every Radiation after the
    // first reading one weather value does): the direct part and the sums only.
    for (name, subdivision) in [
        ("tregenza", SkySubdivision::Tregenza),
        ("reinhart2", SkySubdivision::Reinhart { mf: 2 }),
    ] {
        let opts = SkyOptions {
            subdivision,
            direct: DirectMode::Patches { nearest: 1 },
            ground_reflectance: 0.2,
            perez_samples: 3,
            sun_merge_deg: 0.0,
        };
        let diffuse = diffuse_skies(&w.input(), &opts, &Unmonitored).unwrap();
        let input = HourlyInput {
            diffuse: Some(&diffuse),
            ..w.input()
        };
        c.bench_function(&format!("cumulative_sky_{name}_8760h_perez"), |b| {
            b.iter(|| cumulative_sky(&w.input(), &opts).unwrap())
        });
        c.bench_function(
            &format!("cumulative_sky_{name}_8760h_shared_diffuse"),
            |b| b.iter(|| cumulative_sky(&input, &opts).unwrap()),
        );
    }
}

/// The upper half of the gather directions.
fn upward(directions: GatherDirections) -> Vec<[f64; 3]> {
    sphere_directions(directions)
        .into_iter()
        .map(|(d, _)| d)
        .filter(|d| d[2] > 0.0)
        .collect()
}

criterion_group!(radiation, benches);
criterion_main!(radiation);
