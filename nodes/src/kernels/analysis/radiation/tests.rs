//! Tests of the radiation kernels against analytic values, the EPW's published sums and pvlib.
use super::*;
use crate::kernels::climate::sky::*;
use crate::kernels::geometry::bvh::Bvh;

const EPW: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../examples/weather/tmy_45.000_8.000_2005_2023.epw"
);
/// The shipped weather year, with the sun at each hour's middle by SPA (the file's clock is UTC).
fn weather() -> WeatherSky {
    use crate::kernels::climate::epw::{parse_epw, Timestamps};
    let epw = parse_epw(&std::fs::read_to_string(EPW).expect("weather file")).unwrap();
    assert_eq!(epw.records.len(), 8760);
    WeatherSky::from_weather(&epw, Timestamps::Utc).unwrap()
}

fn sky(w: &WeatherSky, subdivision: SkySubdivision, direct: DirectMode) -> CumulativeSky {
    cumulative_sky(&w.input(), &sky_options(subdivision, direct)).unwrap()
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / l, v[1] / l, v[2] / l]
}

const R2: SkySubdivision = SkySubdivision::Reinhart { mf: 2 };

#[test]
fn unshaded_horizontal_receives_ghi_sum() {
    // Reference: the file's published GHI sum 1435.9 kWh/m2 (weather README, PVGIS).
    let w = weather();
    let o = RayOptions::default();
    // Closure of the data with the test sun model: sum(DNI max(0, cos z)) + DHI (what an exact
    // model would give); its gap to GHI is the sun-position / data inconsistency, not our error.
    let closure: f64 = (0..w.dni_wh_m2.len())
        .map(|h| w.dni_wh_m2[h] * w.sun_dirs[h][2].max(0.0) + w.dhi_wh_m2[h])
        .sum::<f64>()
        / 1000.0;
    eprintln!(
        "closure DNI cos z + DHI = {closure:.1} kWh/m2 ({:+.2} % vs GHI)",
        100.0 * (closure / 1435.9 - 1.0)
    );
    for (sub, mode, tol) in [
        (R2, DirectMode::Sun, 0.005),
        (SkySubdivision::Tregenza, DirectMode::Sun, 0.005),
        (
            SkySubdivision::Tregenza,
            DirectMode::Patches { nearest: 1 },
            0.01,
        ),
        (R2, DirectMode::Patches { nearest: 1 }, 0.01),
        (R2, DirectMode::Patches { nearest: 3 }, 0.01),
    ] {
        let s = sky(&w, sub, mode);
        let e = irradiation_at(&[[0.0; 3]], &[[0.0, 0.0, 1.0]], None, &s, &o, None).unwrap()[0]
            / 1000.0;
        let err = e / 1435.9 - 1.0;
        eprintln!(
            "horizontal {sub:?} {mode:?}: {e:.1} kWh/m2, error {:+.2} %",
            100.0 * err
        );
        assert!(err.abs() < tol, "{sub:?} {mode:?}: {e}");
    }
}

#[test]
fn perez_patches_integrate_to_dhi_and_are_positive() {
    // Reference: the file's DHI sum 570.9 kWh/m2 (README); normalisation must reproduce it
    // (the file value is rounded to 0.1 kWh/m2).
    let w = weather();
    for sub in [SkySubdivision::Tregenza, R2] {
        let s = sky(&w, sub, DirectMode::Sun);
        let h: f64 = s
            .patches
            .iter()
            .zip(&s.patch_wh_m2)
            .map(|(p, v)| p.mean_cos_z() * v)
            .sum();
        assert!((h / 1000.0 - 570.9).abs() < 0.06, "{h}");
        let dhi: f64 = w.dhi_wh_m2.iter().sum();
        assert!((h - dhi).abs() < 1e-9 * dhi);
        assert!(s.patch_wh_m2.iter().all(|&v| v > 0.0));
    }
    // Relative radiance positive over the sky for every clearness bin / brightness / zenith.
    for eps in [1.0, 1.1, 1.3, 1.7, 2.0, 3.0, 5.0, 8.0, 11.0] {
        for delta in [0.01, 0.1, 0.3, 0.6] {
            for z in [0.1f64, 0.6, 1.0, 1.5] {
                let p = perez_parameters(z, eps, delta);
                for zeta in [0.0f64, 0.5, 1.0, 1.5] {
                    for gamma in [0.0f64, 0.3, 1.0, 2.0, 3.0] {
                        assert!(perez_relative(&p, zeta, gamma) >= 0.0);
                    }
                }
            }
        }
    }
}

#[test]
fn tilted_planes_match_pvlib_perez() {
    // References: pvlib 0.16.1 Perez (1990) transposition, albedo 0.2, printed by
    // benches/peers/radiation_pvlib.py for this weather file:
    //   south vertical 1249.1, 30 deg tilt south 1729.6, east vertical 806.5 kWh/m2.
    // Tolerance 4 %: the all-weather luminance distribution discretised into patches is a
    // different model from Perez's three-component transposition (horizon band, circumsolar disc).
    let w = weather();
    let t30 = 30f64.to_radians();
    let cases = [
        ("south vertical", [0.0, -1.0, 0.0], 1249.1),
        ("30 deg south", unit([0.0, -t30.sin(), t30.cos()]), 1729.6),
        ("east vertical", [1.0, 0.0, 0.0], 806.5),
    ];
    let o = RayOptions {
        rays_per_patch_axis: 2,
        offset_m: 1e-3,
    };
    for mode in [DirectMode::Sun, DirectMode::Patches { nearest: 3 }] {
        let s = sky(&w, R2, mode);
        let pts = vec![[0.0; 3]; 3];
        let ns: Vec<[f64; 3]> = cases.iter().map(|c| c.1).collect();
        let e = irradiation_at(&pts, &ns, None, &s, &o, None).unwrap();
        for (c, got) in cases.iter().zip(&e) {
            let err = got / 1000.0 / c.2 - 1.0;
            eprintln!(
                "{} {mode:?}: {:.1} kWh/m2 vs pvlib {} ({:+.2} %)",
                c.0,
                got / 1000.0,
                c.2,
                100.0 * err
            );
            assert!(err.abs() < 0.04, "{} {mode:?}", c.0);
        }
    }
}

fn plate(z: f64, h: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    (
        vec![[-h, -h, z], [h, -h, z], [h, h, z], [-h, h, z]],
        vec![[0, 1, 2], [0, 2, 3]],
    )
}

#[test]
fn a_skys_many_rays_are_counted_along_rings_and_a_few_go_to_the_table() {
    // The plan the sky's rays get: Daylight's 9,232 rays a point as rings (their answers are
    // the tree's: `bvh::rings`'s tests, and the plate's view factor below), Tregenza's 145 as
    // parallel rays.
    let (v, t) = plate(5.0, 5.0);
    let b = Bvh::build(&v, &t).unwrap();
    for (sub, k, rings) in [(R2, 4, true), (SkySubdivision::Tregenza, 1, false)] {
        let sky = uniform_sky(sub, 1.0).unwrap();
        let rays = sky_rays(&sky, k).unwrap();
        let plan = sky_plan(&b, &rays, &[[0.0; 3]], |_| [0.0, 0.0, 1.0], &Unmonitored).unwrap();
        assert_eq!(matches!(plan, SightPlan::Rings(_)), rings, "{sub:?} x {k}");
    }
}

#[test]
fn point_under_plate_sees_one_minus_view_factor() {
    // Analytic: view factor from a horizontal differential area to a parallel coaxial square
    // (side 2a at distance c): F = (2/pi) [ X/sqrt(1+X^2) atan(Y/sqrt(1+X^2)) + (same with X<->Y) ]
    // with X = Y = a/c = 1 -> F = 0.5541, so an isotropic sky gives 1 - F = 0.4459.
    let x: f64 = 1.0;
    let s = (1.0 + x * x).sqrt();
    let f = 2.0 / std::f64::consts::PI * 2.0 * (x / s * (x / s).atan());
    assert!((f - 0.5541).abs() < 1e-4);
    let (v, t) = plate(5.0, 5.0);
    let b = Bvh::build(&v, &t).unwrap();
    for (sub, k, tol) in [
        (R2, 4, 0.01),
        (SkySubdivision::Tregenza, 8, 0.01),
        (R2, 1, 0.03),
    ] {
        let sky = uniform_sky(sub, 1.0).unwrap();
        let o = RayOptions {
            rays_per_patch_axis: k,
            offset_m: 1e-3,
        };
        let e =
            irradiation_at(&[[0.0; 3]], &[[0.0, 0.0, 1.0]], Some(&b), &sky, &o, None).unwrap()[0];
        let e0 = irradiation_at(&[[0.0; 3]], &[[0.0, 0.0, 1.0]], None, &sky, &o, None).unwrap()[0];
        eprintln!(
            "plate {sub:?} k={k}: {:.4} (unobstructed {:.5})",
            e / e0,
            e0
        );
        assert!(
            (e / e0 / (1.0 - f) - 1.0).abs() < tol,
            "{sub:?} {k}: {}",
            e / e0
        );
        assert!((e0 - 1.0).abs() < 0.01);
    }
}

#[test]
fn curtain_walls_scale_escaping_rays() {
    // Under a plate covering the whole footprint every unblocked ray leaves through the side
    // walls below roof height, so the result is exactly tau times the open-sided one.
    let (v, t) = plate(3.0, 5.0);
    let b = Bvh::build(&v, &t).unwrap();
    let sky = uniform_sky(R2, 1.0).unwrap();
    let o = RayOptions::default();
    let fp = [[-5.0, -5.0], [5.0, -5.0], [5.0, 5.0], [-5.0, 5.0]];
    let (pts, e) = grid_irradiation(&v, &b, &fp, 0.0, 2.5, 0.4, &sky, &o).unwrap();
    assert_eq!(pts.len(), 16);
    let up = vec![[0.0, 0.0, 1.0]; pts.len()];
    let open = irradiation_at(&pts, &up, Some(&b), &sky, &o, None).unwrap();
    for (a, b) in e.iter().zip(&open) {
        assert!((a - 0.4 * b).abs() < 1e-12);
        assert!(*b > 0.0);
    }
    // A roof with an oculus: rays up through the hole exit above the side height -> not attenuated.
    let sky_z = CumulativeSky {
        patch_wh_m2: sky
            .patches
            .iter()
            .map(|p| if p.is_cap { 1.0 } else { 0.0 })
            .collect(),
        ..sky
    };
    let enc = Enclosure::from_shell(&fp, &[[0.0, 0.0, 3.0]], 0.4);
    let e = irradiation_at(
        &[[0.0; 3]],
        &[[0.0, 0.0, 1.0]],
        None,
        &sky_z,
        &o,
        Some(&enc),
    )
    .unwrap()[0];
    assert_eq!(e, 1.0);
}

#[test]
fn grid_and_faces_and_errors() {
    // 10 x 10 footprint, 1 m grid: 100 cell centres; right triangle of legs 10: the 45 cells
    // strictly below the diagonal (cell centres on the diagonal are excluded by the even-odd rule).
    let sq = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
    assert_eq!(grid_points(&sq, 1.0, 1.0).unwrap().len(), 100);
    // A spacing that does not divide the side: 10 / 3 -> 4 cells of 2.5 m a side, centred.
    let g = grid_points(&sq, 1.0, 3.0).unwrap();
    assert_eq!(g.len(), 16);
    assert_eq!(g[0], [1.25, 1.25, 1.0]);
    assert_eq!(g[15], [8.75, 8.75, 1.0]);
    let tri = [[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]];
    let n = grid_points(&tri, 1.0, 1.0).unwrap().len();
    assert!((45..=55).contains(&n), "{n}");
    assert!(matches!(
        grid_points(&sq, 1.0, 0.0),
        Err(RadiationError::BadOption { name: "grid_m", .. })
    ));
    let (v, t) = plate(3.0, 5.0);
    let f = face_samples(&v, &t).unwrap();
    assert_eq!(f.normals, vec![[0.0, 0.0, 1.0]; 2]);
    assert!((f.areas_m2.iter().sum::<f64>() - 100.0).abs() < 1e-12);
    let sky = uniform_sky(R2, 1.0).unwrap();
    let err = irradiation_at(
        &[[0.0; 3]],
        &[[0.0, 0.0, 2.0]],
        None,
        &sky,
        &RayOptions::default(),
        None,
    )
    .unwrap_err();
    assert_eq!(
        err,
        RadiationError::BadNormal {
            index: 0,
            value: [0.0, 0.0, 2.0]
        }
    );
}

#[test]
fn deterministic_across_thread_counts() {
    let w = weather();
    let s = sky(&w, SkySubdivision::Tregenza, DirectMode::Sun);
    let (v, t) = plate(3.0, 5.0);
    let b = Bvh::build(&v, &t).unwrap();
    let pts: Vec<[f64; 3]> = (0..200)
        .map(|i| {
            [
                (i % 20) as f64 * 0.7 - 7.0,
                (i / 20) as f64 * 1.3 - 6.0,
                0.0,
            ]
        })
        .collect();
    let ns = vec![unit([0.2, -0.3, 1.0]); pts.len()];
    let run = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| {
                irradiation_at(&pts, &ns, Some(&b), &s, &RayOptions::default(), None).unwrap()
            })
    };
    let a = run(1);
    let c = run(3);
    assert!(a.iter().zip(&c).all(|(x, y)| x.to_bits() == y.to_bits()));
}

#[test]
fn merged_suns_keep_unobstructed_cosine_sums() {
    // Merging along the DNI-weighted vector sum is exact (linearity of n.d) for planes facing
    // all merged suns; horizontal and 30 deg south planes face every sun-up hour's sun except
    // very low suns behind the tilted plane, so compare the horizontal exactly.
    let w = weather();
    let input = w.input();
    let base = SkyOptions {
        subdivision: SkySubdivision::Tregenza,
        direct: DirectMode::Sun,
        ..Default::default()
    };
    let a = cumulative_sky(&input, &base).unwrap();
    let b = cumulative_sky(
        &input,
        &SkyOptions {
            sun_merge_deg: 1.0,
            ..base
        },
    )
    .unwrap();
    eprintln!("suns: {} -> {} merged at 1 deg", a.suns.len(), b.suns.len());
    assert!(b.suns.len() < a.suns.len());
    let h = |s: &CumulativeSky| s.suns.iter().map(|x| x.dni_wh_m2 * x.dir[2]).sum::<f64>();
    assert!((h(&a) - h(&b)).abs() < 1e-9 * h(&a));
}

fn sky_options(subdivision: SkySubdivision, direct: DirectMode) -> SkyOptions {
    SkyOptions {
        subdivision,
        direct,
        ground_reflectance: 0.2,
        perez_samples: 3,
        sun_merge_deg: 0.0,
    }
}

/// Month (1..=12) of each hour of the non-leap test year.
fn months() -> Vec<usize> {
    const DAYS: [usize; 12] = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
    DAYS.iter()
        .enumerate()
        .flat_map(|(m, d)| std::iter::repeat_n(m + 1, d * 24))
        .collect()
}

#[test]
fn hourly_vertical_walls_match_pvlib_monthly() {
    // References: pvlib 0.16.1 Perez (1990) transposition, albedo 0.2, monthly sums printed by
    // benches/peers/radiation_pvlib.py for this weather file (kWh/m2). Tolerances: 4 % a month
    // where the beam dominates (east, south, west); 8 % on the north wall, which sees almost only
    // diffuse light, where the all-weather sky discretised into patches and Perez's three-part
    // transposition (horizon band, circumsolar disc) are different models of the same sky.
    let pvlib: [(&str, [f64; 3], f64, [f64; 12]); 4] = [
        (
            "north",
            [0.0, 1.0, 0.0],
            0.08,
            [
                13.8, 19.5, 30.6, 36.5, 45.4, 62.4, 60.0, 47.5, 34.3, 25.4, 16.3, 13.0,
            ],
        ),
        (
            "east",
            [1.0, 0.0, 0.0],
            0.04,
            [
                31.0, 37.5, 72.3, 66.1, 79.8, 107.5, 110.1, 99.3, 76.6, 55.2, 40.0, 31.1,
            ],
        ),
        (
            "south",
            [0.0, -1.0, 0.0],
            0.04,
            [
                95.5, 97.5, 123.6, 82.5, 80.8, 96.5, 98.9, 112.6, 124.5, 114.7, 114.4, 107.5,
            ],
        ),
        (
            "west",
            [-1.0, 0.0, 0.0],
            0.04,
            [
                38.8, 54.1, 86.7, 81.3, 92.5, 131.8, 126.1, 116.4, 97.8, 68.2, 46.5, 37.5,
            ],
        ),
    ];
    let w = weather();
    let input = w.input();
    let month = months();
    let o = RayOptions {
        rays_per_patch_axis: 2,
        offset_m: 1e-3,
    };
    for (name, n, tolerance, reference) in pvlib {
        let samples = WeightedSamples {
            points: &[[0.0; 3]],
            normals: &[n],
            weights: &[1.0],
        };
        let e = hourly_irradiance(
            &samples,
            None,
            &input,
            &sky_options(R2, DirectMode::Sun),
            &o,
        )
        .unwrap();
        assert_eq!(e.len(), 8760);
        let mut got = [0.0; 12];
        for (h, v) in e.iter().enumerate() {
            assert!(v.is_finite() && *v >= 0.0, "{name} hour {h}: {v}");
            got[month[h] - 1] += v / 1000.0;
        }
        for m in 0..12 {
            let err = got[m] / reference[m] - 1.0;
            eprintln!(
                "{name} month {}: {:.1} vs pvlib {} ({:+.1} %)",
                m + 1,
                got[m],
                reference[m],
                100.0 * err
            );
            assert!(
                err.abs() < tolerance,
                "{name} month {}: {:+.1} %",
                m + 1,
                100.0 * err
            );
        }
    }
}

#[test]
fn hourly_horizontal_follows_each_hours_components() {
    // Unshaded horizontal plane, direct by sun: each hour must give DNI cos z + DHI (the Perez
    // patches are normalised to the hour's DHI). Tolerance 1 %: with one ray per patch the
    // response uses the centre cosine of each Tregenza patch, the normalisation its mean cosine.
    let w = weather();
    let input = w.input();
    let samples = WeightedSamples {
        points: &[[0.0; 3]],
        normals: &[[0.0, 0.0, 1.0]],
        weights: &[1.0],
    };
    let opts = sky_options(SkySubdivision::Tregenza, DirectMode::Sun);
    let e = hourly_irradiance(&samples, None, &input, &opts, &RayOptions::default()).unwrap();
    let mut checked = 0;
    for (h, e_h) in e.iter().enumerate() {
        let closure = w.dni_wh_m2[h] * w.sun_dirs[h][2].max(0.0) + w.dhi_wh_m2[h];
        if closure > 50.0 {
            checked += 1;
            assert!(
                (e_h / closure - 1.0).abs() < 0.01,
                "hour {h}: {e_h} vs {closure}"
            );
        } else {
            assert!(
                *e_h <= closure * 1.01 + 1e-9,
                "hour {h}: {e_h} vs {closure}"
            );
        }
    }
    assert!(checked > 3000, "{checked} daylight hours");
}

#[test]
fn hourly_sum_is_the_cumulative_irradiation() {
    // Linearity: the cumulative sky is the sum of the hourly skies, so summing the hourly series
    // must give what irradiation_at gives on the cumulative sky (same samples, a shading plate).
    let w = weather();
    let input = w.input();
    let (v, t) = plate(5.0, 5.0);
    let bvh = Bvh::build(&v, &t).unwrap();
    let points = [[0.0, 0.0, 0.0], [4.0, -7.0, 1.0], [-3.0, 2.0, 0.5]];
    let normals = [[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], unit([1.0, 1.0, 1.0])];
    let weights = [1.0, 2.0, 0.5];
    let o = RayOptions::default();
    for direct in [DirectMode::Sun, DirectMode::Patches { nearest: 3 }] {
        let opts = sky_options(SkySubdivision::Tregenza, direct);
        let samples = WeightedSamples {
            points: &points,
            normals: &normals,
            weights: &weights,
        };
        let hourly: f64 = hourly_irradiance(&samples, Some(&bvh), &input, &opts, &o)
            .unwrap()
            .iter()
            .sum();
        let cumulative = cumulative_sky(&input, &opts).unwrap();
        let e = irradiation_at(&points, &normals, Some(&bvh), &cumulative, &o, None).unwrap();
        let annual: f64 = e.iter().zip(&weights).map(|(e, w)| e * w).sum();
        assert!(
            (hourly / annual - 1.0).abs() < 1e-9,
            "{direct:?}: {hourly} vs {annual}"
        );
    }
}

#[test]
fn vertical_wall_under_a_long_overhang_sees_sin_beta_of_the_sky() {
    // Analytic (Hottel's crossed strings, 2D): a differential vertical strip under an infinitely
    // long horizontal overhang of depth D at height H above it sees the sky between its normal's
    // horizon and the overhang edge at beta = atan(H / D): F = sin(beta) / 2 of the hemisphere,
    // against 1/2 unshaded. So a uniform sky gives sin(beta) of the unshaded vertical irradiance.
    // The overhang is a 2 km long plate (its finite ends change F by < 1e-5).
    let sky = uniform_sky(SkySubdivision::Reinhart { mf: 4 }, 1000.0).unwrap();
    let o = RayOptions {
        rays_per_patch_axis: 4,
        offset_m: 1e-3,
    };
    let irradiance = |bvh: Option<&Bvh>| {
        let samples = WeightedSamples {
            points: &[[0.0; 3]],
            normals: &[[0.0, -1.0, 0.0]],
            weights: &[1.0],
        };
        let c = patch_response(
            &samples,
            bvh,
            &sky.patches,
            &o,
            &crate::kernels::monitor::Unmonitored,
        )
        .unwrap();
        c.iter()
            .zip(&sky.patch_wh_m2)
            .map(|(c, v)| c * v)
            .sum::<f64>()
    };
    let unshaded = irradiance(None);
    // Unshaded vertical under a uniform sky: half the horizontal value.
    assert!((unshaded / 500.0 - 1.0).abs() < 0.005, "{unshaded}");
    for (h, d) in [(2.0, 2.0), (1.0, 3.0), (3.0, 1.0)] {
        let v = vec![
            [-1000.0, 0.0, h],
            [1000.0, 0.0, h],
            [1000.0, -d, h],
            [-1000.0, -d, h],
        ];
        let bvh = Bvh::build(&v, &[[0, 1, 2], [0, 2, 3]]).unwrap();
        let ratio = irradiance(Some(&bvh)) / unshaded;
        let expected = (h / d).atan().sin();
        eprintln!("H {h} D {d}: {ratio:.4} vs sin(beta) {expected:.4}");
        assert!(
            (ratio - expected).abs() < 0.01,
            "H {h} D {d}: {ratio} vs {expected}"
        );
    }
}

#[test]
fn hourly_rejects_bad_samples() {
    let w = weather();
    let input = w.input();
    let opts = sky_options(SkySubdivision::Tregenza, DirectMode::Sun);
    let bad = |points: &[[f64; 3]], normals: &[[f64; 3]], weights: &[f64]| {
        let s = WeightedSamples {
            points,
            normals,
            weights,
        };
        hourly_irradiance(&s, None, &input, &opts, &RayOptions::default()).unwrap_err()
    };
    let up = [0.0, 0.0, 1.0];
    assert!(matches!(
        bad(&[[0.0; 3]], &[up], &[f64::NAN]),
        RadiationError::BadOption {
            name: "weights",
            ..
        }
    ));
    assert!(matches!(
        bad(&[[0.0; 3]], &[up], &[]),
        RadiationError::WeightsMismatch { .. }
    ));
    assert!(matches!(
        bad(&[[f64::INFINITY, 0.0, 0.0]], &[up], &[1.0]),
        RadiationError::BadPoint { .. }
    ));
    assert!(matches!(
        bad(&[[0.0; 3]], &[[0.0, 0.0, 2.0]], &[1.0]),
        RadiationError::BadNormal { .. }
    ));
}

#[test]
fn a_polled_analysis_stops_between_blocks_and_otherwise_gives_each_points_own_value() {
    use crate::kernels::monitor::{Cancelled, Monitor};
    use std::cell::Cell;
    // Polls counted; cancels from poll `stop_at` on.
    struct Polls {
        count: Cell<usize>,
        stop_at: usize,
    }
    impl Monitor for Polls {
        fn cancelled(&self) -> bool {
            self.count.set(self.count.get() + 1);
            self.count.get() >= self.stop_at
        }
    }
    let (v, t) = plate(3.0, 5.0);
    let b = Bvh::build(&v, &t).unwrap();
    let sky = uniform_sky(SkySubdivision::Tregenza, 1.0).unwrap();
    let o = RayOptions {
        rays_per_patch_axis: 16,
        offset_m: 1e-3,
    };
    // 145 patches x 256 rays = 37,120 rays per point: one point per block.
    let pts: Vec<[f64; 3]> = (0..5).map(|i| [i as f64 - 2.0, 0.5, 0.0]).collect();
    let up = vec![[0.0, 0.0, 1.0]; pts.len()];
    let never = Polls {
        count: Cell::new(0),
        stop_at: usize::MAX,
    };
    let all = irradiation_at_monitored(&pts, &up, Some(&b), &sky, &o, None, &never).unwrap();
    assert_eq!(
        never.count.get(),
        pts.len(),
        "one poll per block of one point"
    );
    for (p, e) in pts.iter().zip(&all) {
        let alone = irradiation_at(&[*p], &[[0.0, 0.0, 1.0]], Some(&b), &sky, &o, None).unwrap();
        assert_eq!(alone[0].to_bits(), e.to_bits());
    }
    let third = Polls {
        count: Cell::new(0),
        stop_at: 3,
    };
    let r = irradiation_at_monitored(&pts, &up, Some(&b), &sky, &o, None, &third);
    assert_eq!(r, Err(RadiationError::Cancelled(Cancelled)));
    assert_eq!(third.count.get(), 3, "no block after the cancelled poll");
}

/// The curtain-wall factor computed from scratch for each ray: the 2-D exit of the ray from the
/// footprint's prism, every edge's intersection divided out.
fn plain_wall_factor(en: &Enclosure, o: [f64; 3], d: [f64; 3]) -> f64 {
    let dh = (d[0] * d[0] + d[1] * d[1]).sqrt();
    if dh < 1e-12 {
        return 1.0;
    }
    let mut t_exit = f64::INFINITY;
    let n = en.footprint.len();
    for i in 0..n {
        let a = en.footprint[i];
        let b = en.footprint[(i + 1) % n];
        let e = [b[0] - a[0], b[1] - a[1]];
        let den = d[0] * e[1] - d[1] * e[0];
        if den.abs() < 1e-300 {
            continue;
        }
        let w = [a[0] - o[0], a[1] - o[1]];
        let t = (w[0] * e[1] - w[1] * e[0]) / den;
        let s = (w[0] * d[1] - w[1] * d[0]) / den;
        if t > 0.0 && (0.0..=1.0).contains(&s) && t < t_exit {
            t_exit = t;
        }
    }
    if t_exit.is_finite() && o[2] + t_exit * d[2] < en.side_height_m {
        en.side_transmittance
    } else {
        1.0
    }
}

#[test]
fn the_walls_seen_from_a_point_give_the_plain_factor() {
    // An L-shaped (non-convex) footprint: rays may cross several edges; origins inside, outside
    // and on its corners, directions at random and along the edges.
    let en = Enclosure {
        footprint: vec![
            [0.0, 0.0],
            [30.0, 0.0],
            [30.0, 12.0],
            [12.0, 12.0],
            [12.0, 25.0],
            [0.0, 25.0],
        ],
        side_height_m: 6.0,
        side_transmittance: 0.7,
    };
    let mut rnd = crate::kernels::test_support::lcg(5);
    let mut origins: Vec<[f64; 3]> = (0..200)
        .map(|_| [rnd() * 40.0 - 5.0, rnd() * 35.0 - 5.0, rnd() * 8.0])
        .collect();
    origins.extend(en.footprint.iter().map(|c| [c[0], c[1], 1.0]));
    // On the edges and on their lines beyond the corners.
    let k = en.footprint.len();
    for i in 0..k {
        let (a, b) = (en.footprint[i], en.footprint[(i + 1) % k]);
        for f in [0.5, 1e-9, -0.5, 1.5] {
            origins.push([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), 2.0]);
        }
    }
    let (mut attenuated, mut rays) = (0, 0);
    for o in origins {
        let walls = en.seen_from(o);
        let mut dirs: Vec<[f64; 3]> = (0..200)
            .map(|_| unit([rnd() - 0.5, rnd() - 0.5, rnd() * 0.6 - 0.1]))
            .collect();
        dirs.extend([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]);
        // Through the corners, where a sector ends.
        for c in &en.footprint {
            if (c[0] - o[0]).abs() + (c[1] - o[1]).abs() > 0.0 {
                dirs.push(unit([c[0] - o[0], c[1] - o[1], 0.1]));
            }
        }
        for d in dirs {
            let want = plain_wall_factor(&en, o, d);
            assert_eq!(walls.factor(d), want, "{o:?} {d:?}");
            attenuated += usize::from(want < 1.0);
            rays += 1;
        }
    }
    assert!(
        attenuated > rays / 10 && attenuated < rays * 9 / 10,
        "{attenuated} of {rays}"
    );
}

#[test]
fn a_sky_traced_once_for_the_roof_gives_the_plain_irradiation_and_patch_responses() {
    // The fast path against the plain one it replaces, bit for bit: a wavy roof whose crests
    // shade its troughs, a block beside it, its triangles' centroids as the samples, the patch
    // sky alone and with the suns: 580 rays a sample are counted along rings, 145 from a few
    // samples go through the tree, from all of them as parallel rays.
    let n = 12;
    let mut v = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (2.0 * i as f64, 2.0 * j as f64);
            v.push([x, y, 4.0 + 1.5 * (x / 2.5).sin() * (y / 4.0).cos()]);
        }
    }
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut t = Vec::new();
    for j in 0..n {
        for i in 0..n {
            t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    let roof = t.len();
    let o = v.len() as u32;
    v.extend([
        [26.0, 4.0, 0.0],
        [30.0, 4.0, 0.0],
        [30.0, 20.0, 12.0],
        [26.0, 20.0, 12.0],
    ]);
    t.extend([[o, o + 1, o + 2], [o, o + 2, o + 3]]);
    let bvh = Bvh::build(&v, &t).unwrap();
    let samples = face_samples(&v, &t[..roof]).unwrap();
    let area: f64 = samples.areas_m2.iter().sum();
    let weights: Vec<f64> = samples.areas_m2.iter().map(|a| a / area).collect();
    let w = weather();
    for (direct, k, few) in [
        (DirectMode::Patches { nearest: 3 }, 2, 7),
        (DirectMode::Sun, 2, 7),
        (DirectMode::Patches { nearest: 1 }, 1, 7),
    ] {
        let options = sky_options(SkySubdivision::Tregenza, direct);
        let cumulative = cumulative_sky(&w.input(), &options).unwrap();
        let opts = RayOptions {
            rays_per_patch_axis: k,
            offset_m: 1e-3,
        };
        for count in [few, samples.centroids.len()] {
            let (points, normals) = (&samples.centroids[..count], &samples.normals[..count]);
            let s = WeightedSamples {
                points,
                normals,
                weights: &weights[..count],
            };
            let sight = SkySight::new(&s, &bvh, &cumulative.patches, &opts, &Unmonitored)
                .unwrap()
                .expect("a small table");
            let plain = patch_response(&s, Some(&bvh), &cumulative.patches, &opts, &Unmonitored);
            let seen = patch_response_seen(&s, &cumulative.patches, &opts, &sight);
            assert_eq!(plain.unwrap(), seen, "{direct:?} x {k}, {count} samples");
            let open = patch_response(&s, None, &cumulative.patches, &opts, &Unmonitored).unwrap();
            assert!(
                seen.iter().zip(&open).any(|(a, b)| a < b),
                "some rays blocked"
            );
            let plain = irradiation_at(points, normals, Some(&bvh), &cumulative, &opts, None);
            let seen = irradiation_seen(
                points,
                normals,
                &bvh,
                &cumulative,
                &opts,
                sight,
                &Unmonitored,
            );
            assert_eq!(
                plain.unwrap(),
                seen.unwrap(),
                "{direct:?} x {k}, {count} samples"
            );
        }
        // A sight traced for other samples is refused, not read.
        let s = WeightedSamples {
            points: &samples.centroids[..3],
            normals: &samples.normals[..3],
            weights: &weights[..3],
        };
        let sight = SkySight::new(&s, &bvh, &cumulative.patches, &opts, &Unmonitored)
            .unwrap()
            .expect("a small table");
        let (points, normals) = (&samples.centroids[..100], &samples.normals[..100]);
        let wrong = irradiation_seen(
            points,
            normals,
            &bvh,
            &cumulative,
            &opts,
            sight,
            &Unmonitored,
        );
        assert_eq!(wrong, Err(RadiationError::SightMismatch));
        // And one traced at another number of cells a patch.
        let sight = SkySight::new(&s, &bvh, &cumulative.patches, &opts, &Unmonitored)
            .unwrap()
            .expect("a small table");
        let other = RayOptions {
            rays_per_patch_axis: k + 1,
            ..opts
        };
        let (points, normals) = (&samples.centroids[..3], &samples.normals[..3]);
        let wrong = irradiation_seen(
            points,
            normals,
            &bvh,
            &cumulative,
            &other,
            sight,
            &Unmonitored,
        );
        assert_eq!(wrong, Err(RadiationError::SightMismatch));
    }
}
