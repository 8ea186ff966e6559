use super::noaa::{noaa, noaa_batch, noaa_batch_serial};
use super::*;
use crate::kernels::climate::time::{parse_iso8601, unix_from_civil};

fn spa_site() -> (Site, Atmosphere) {
    (
        Site {
            latitude_deg: 39.742476,
            longitude_deg: -105.1786,
            elevation_m: 1830.14,
        },
        Atmosphere {
            pressure_hpa: 820.0,
            temperature_c: 11.0,
            atmos_refraction_deg: 0.5667,
        },
    )
}

fn close(name: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{name}: got {got}, want {want} (tol {tol}, diff {})",
        got - want
    );
}

/// Reda & Andreas 2004 (NREL/TP-560-34302 rev. 2008), section A.5 / Table A5.1 test case:
/// 2003-10-17 12:30:30 at UTC-7, Golden CO. Expected values as tabulated in the paper
/// (transcribed identically in pvlib's test_spa.py).
#[test]
fn spa_paper_test_case() {
    let (site, atm) = spa_site();
    let t = parse_iso8601("2003-10-17T12:30:30-07:00").unwrap();
    let (g, tp, pos) = spa_detailed(t, &site, &atm, 67.0).unwrap();
    close("JD", g.jd, 2452930.312847, 1e-6);
    close("JME", g.jme, 0.003792781991685, 1e-12);
    close("L", g.helio_longitude_deg, 24.0182616917, 1e-8);
    close("B", g.helio_latitude_deg, -0.0001011219, 1e-9);
    close("R", g.r_au, 0.9965422974, 1e-9);
    close("dPsi", g.delta_psi_deg, -0.00399840, 1e-8);
    close("dEpsilon", g.delta_epsilon_deg, 0.00166657, 1e-8);
    close("epsilon", g.epsilon_deg, 23.440465, 1e-6);
    close("lambda", g.lambda_deg, 204.0085519281, 1e-8);
    close("nu", g.nu_deg, 318.511910, 1e-6);
    close("alpha", g.alpha_deg, 202.227408, 1e-6);
    close("delta", g.delta_deg, -9.31434, 1e-5);
    close("H", tp.hour_angle_deg, 11.10590, 1e-5);
    close("xi", tp.parallax_deg, 0.002451, 1e-6);
    close("dAlpha", tp.delta_alpha_deg, -0.000369, 1e-6);
    close("alpha'", tp.alpha_prime_deg, 202.22704, 1e-5);
    close("delta'", tp.delta_prime_deg, -9.316179, 1e-6);
    close("H'", tp.hour_angle_prime_deg, 11.10627, 1e-5);
    close("e0", pos.altitude_geometric_deg, 39.872046, 1e-6);
    close("e", pos.altitude_deg, 39.888378, 1e-6);
    close("zenith", pos.zenith_deg, 50.111622, 1e-6);
    close("azimuth", pos.azimuth_deg, 194.340241, 1e-6);
    // Paper: equation of time 14.641503 min.
    close("EoT", pos.equation_of_time_min, 14.641503, 1e-5);
    // The batch path on the same instant (single instant -> direct fallback) and inside a
    // dense batch (interpolated) give the paper values too.
    let b = spa_batch(&[t], &site, &atm, 67.0).unwrap();
    assert_eq!(b[0], pos);
    let dense: Vec<f64> = (0..400)
        .map(|i| t - 200.0 * 3600.0 + i as f64 * 3600.0)
        .collect();
    let bd = spa_batch(&dense, &site, &atm, 67.0).unwrap();
    close("batch zenith", bd[200].zenith_deg, 50.111622, 1e-6);
    close("batch azimuth", bd[200].azimuth_deg, 194.340241, 1e-6);
}

/// Meeus, Astronomical Algorithms (2nd ed.), Example 25.b (VSOP87): 1992 Oct 13.0 TD,
/// apparent α = 13h13m30.749s, δ = -7°47'01.74" (the values at the foot of p. 165, also the expected output
/// of the soniakeys/meeus Go port's ExampleApparentEquatorialVSOP87). SPA claims ±0.0003°.
#[test]
fn meeus_example_25b() {
    let dt = 59.0; // ΔT at 1992 (Meeus uses TD; choose UT = TD - ΔT so JDE is exact)
    let t = unix_from_civil(1992, 10, 13, 0, 0, 0.0) - dt;
    let g = geocentric(t, dt).unwrap();
    close(
        "alpha",
        g.alpha_deg,
        (13.0 + 13.0 / 60.0 + 30.749 / 3600.0) * 15.0,
        3e-4,
    );
    close(
        "delta",
        g.delta_deg,
        -(7.0 + 47.0 / 60.0 + 1.74 / 3600.0),
        3e-4,
    );
}

/// Simple deterministic LCG for test instants (not a reference value source).
fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn batch_matches_direct_spa() {
    let atm = Atmosphere::default();
    let t0 = unix_from_civil(2024, 1, 1, 0, 0, 0.0);
    let year = 366.0 * 86_400.0;
    let mut st = 12345u64;
    // ~5000 off-grid instants over the year, in random order.
    let times: Vec<f64> = (0..5000).map(|_| t0 + lcg(&mut st) * year).collect();
    for &lat in &[-80.0, -45.0, -10.0, 0.0, 23.5, 45.0, 80.0] {
        let site = Site {
            latitude_deg: lat,
            longitude_deg: 7.6,
            elevation_m: 500.0,
        };
        let b = spa_batch(&times, &site, &atm, 69.0).unwrap();
        let d = spa_direct_many(&times, &site, &atm, 69.0).unwrap();
        let (mut mz, mut ma) = (0.0f64, 0.0f64);
        for (x, y) in b.iter().zip(d.iter()) {
            let dz = (x.zenith_deg - y.zenith_deg).abs();
            let mut da = (x.azimuth_deg - y.azimuth_deg).abs();
            da = da.min(360.0 - da);
            mz = mz.max(dz);
            let sz = y.zenith_deg.to_radians().sin();
            ma = ma.max(da * sz);
            assert!(dz < 1e-8, "lat {lat}: zenith diff {dz}");
            assert!(da * sz < 1e-8, "lat {lat}: azimuth*sin(z) diff {}", da * sz);
            if y.zenith_deg > 0.05 {
                assert!(
                    da < 1e-6,
                    "lat {lat}: azimuth diff {da} at zenith {}",
                    y.zenith_deg
                );
            }
            close("decl", x.declination_deg, y.declination_deg, 1e-8);
            close("R", x.earth_sun_distance_au, y.earth_sun_distance_au, 1e-10);
            close("EoT", x.equation_of_time_min, y.equation_of_time_min, 1e-7);
        }
        eprintln!("lat {lat}: max |dz| = {mz:e}, max |daz|·sin z = {ma:e}");
    }
}

#[test]
fn batch_is_order_independent_and_handles_sparse_sets() {
    let (site, atm) = spa_site();
    let t0 = unix_from_civil(2030, 1, 1, 0, 0, 0.0);
    let sorted: Vec<f64> = (0..3000).map(|i| t0 + i as f64 * 1800.0).collect();
    let mut shuffled = sorted.clone();
    let mut st = 7u64;
    for i in (1..shuffled.len()).rev() {
        let j = (lcg(&mut st) * (i + 1) as f64) as usize;
        shuffled.swap(i, j.min(i));
    }
    let a = spa_batch(&sorted, &site, &atm, 70.0).unwrap();
    let b = spa_batch(&shuffled, &site, &atm, 70.0).unwrap();
    for (i, &t) in shuffled.iter().enumerate() {
        let k = sorted.iter().position(|&s| s == t).unwrap();
        assert_eq!(a[k], b[i], "order changed bits");
    }
    // Instants centuries apart plus a dense cluster: sparse ones take the direct path.
    let mut mixed = vec![
        unix_from_civil(1600, 6, 1, 12, 0, 0.0),
        unix_from_civil(5900, 1, 1, 0, 0, 0.0),
        unix_from_civil(-1999, 3, 1, 0, 0, 0.0),
    ];
    mixed.extend_from_slice(&sorted[..100]);
    let m = spa_batch(&mixed, &site, &atm, 70.0).unwrap();
    for (i, &t) in mixed.iter().enumerate().take(3) {
        assert_eq!(m[i], spa(t, &site, &atm, 70.0).unwrap());
    }
    for i in 3..mixed.len() {
        close("dense zenith", m[i].zenith_deg, a[i - 3].zenith_deg, 1e-12);
    }
    assert!(spa_batch(&[], &site, &atm, 70.0).unwrap().is_empty());
}

/// Hourly samples of one UTC day at longitude 0.
fn day_hours(y: i64, m: u32, d: u32, lat: f64) -> Vec<SolarPosition> {
    let site = Site {
        latitude_deg: lat,
        longitude_deg: 0.0,
        elevation_m: 0.0,
    };
    let times: Vec<f64> = (0..24)
        .map(|h| unix_from_civil(y, m, d, h, 0, 0.0))
        .collect();
    spa_batch(&times, &site, &Atmosphere::default(), 69.0).unwrap()
}

/// Polar day/night. Analytic: sun altitude extremes over a day are 90 - |φ - δ| (upper
/// culmination) and |φ + δ| - 90 (lower culmination) for the geometric (unrefracted) sun.
/// δ on 2024-06-21 / 12-21 ≈ ±23.44° (solstices 2024-06-20 20:51 UT and 12-21 09:20 UT per
/// USNO; δ stays within 0.003° of ε for a day around a solstice). Tolerance 0.02° covers
/// δ's daily drift (< 0.003°), parallax (< 0.0025°), hourly sampling of the culminations
/// (< 0.002° at 80°) and the uncertainty of the quoted 23.44° (±0.005°); the apparent
/// altitude adds at most 0.07° of refraction (13.4° altitude, 1013 hPa).
#[test]
fn polar_day_and_night() {
    let dec = 23.44;
    for (m, d, s) in [(6u32, 21u32, 1.0f64), (12, 21, -1.0)] {
        for lat in [80.0, -80.0] {
            let p = day_hours(2024, m, d, lat);
            let decl = s * dec;
            let hi = p
                .iter()
                .map(|x| x.altitude_geometric_deg)
                .fold(f64::MIN, f64::max);
            let lo = p
                .iter()
                .map(|x| x.altitude_geometric_deg)
                .fold(f64::MAX, f64::min);
            close("max alt", hi, 90.0 - (lat - decl).abs(), 0.02);
            close("min alt", lo, (lat + decl).abs() - 90.0, 0.02);
            let day = lat * decl > 0.0;
            for x in &p {
                assert_eq!(
                    x.altitude_deg > 0.0,
                    day,
                    "lat {lat} month {m}: alt {}",
                    x.altitude_deg
                );
                if day {
                    assert!(x.altitude_deg - x.altitude_geometric_deg < 0.08);
                } else {
                    // Below -(0.26667 + 0.5667)°: no refraction applied (SPA rule).
                    assert_eq!(x.altitude_deg, x.altitude_geometric_deg);
                }
            }
        }
    }
}

/// March equinox 2024-03-20 03:06 UT (USNO). At the equator the noon zenith equals |δ|,
/// and δ grows ~0.395°/day near the equinox, so δ(noon ≈ 12:07 UT) ≈ +0.15°; the sun rises
/// at azimuth ≈ 90° - δ.
#[test]
fn equator_at_march_equinox() {
    let site = Site {
        latitude_deg: 0.0,
        longitude_deg: 0.0,
        elevation_m: 0.0,
    };
    let atm = Atmosphere::default();
    let t0 = unix_from_civil(2024, 3, 20, 0, 0, 0.0);
    let times: Vec<f64> = (0..1440).map(|i| t0 + i as f64 * 60.0).collect();
    let p = spa_batch(&times, &site, &atm, 69.0).unwrap();
    let (inoon, noon) = p
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.zenith_deg.total_cmp(&b.1.zenith_deg))
        .unwrap();
    assert!(noon.zenith_deg < 0.5, "noon zenith {}", noon.zenith_deg);
    close(
        "noon zenith vs delta",
        noon.zenith_deg,
        0.395 * (12.1 - 3.1) / 24.0,
        0.03,
    );
    // Solar noon near 12:00 + 7.5 min (equation of time ≈ -7.5 min on 20 March).
    close("noon minute", inoon as f64, 12.0 * 60.0 + 7.5, 2.0);
    // Sunrise: first minute with apparent altitude > 0.
    let rise = p.iter().position(|x| x.altitude_deg > 0.0).unwrap();
    close("sunrise azimuth", p[rise].azimuth_deg, 90.0, 0.5);
    // Apparent altitude 0 means geometric ≈ -0.56° (SPA refraction), reached 0.56°/15°·h ≈
    // 2.2 min before 06:00 + 7.5 min (EoT) at 0° longitude, i.e. ≈ 06:05 UT.
    close("sunrise minute", rise as f64, 6.0 * 60.0 + 5.3, 3.0);
}

/// Far from J2000. The maximum declination in a year is the true obliquity (±|β| < 1e-4°).
/// Independent reference: IAU 1976 (Lieske) mean obliquity 23°26'21.448" - 46.8150"T
/// minus 0.00059"T² + 0.001813"T³ (SPA uses Laskar's polynomial; the two differ far less than
/// the tolerance for |T| <= 4), plus nutation in obliquity |Δε| <= 9.3". Tolerance 0.004° covers
/// nutation (0.0026°) and hourly sampling near the solstice.
#[test]
fn far_dates_obliquity_and_noon_relation() {
    for (year, dt) in [(1600i64, 120.0), (2400, 1000.0)] {
        let t_sol = unix_from_civil(year, 6, 10, 0, 0, 0.0);
        let times: Vec<f64> = (0..24 * 22).map(|h| t_sol + h as f64 * 3600.0).collect();
        let site = Site {
            latitude_deg: 30.0,
            longitude_deg: 0.0,
            elevation_m: 0.0,
        };
        let p = spa_batch(&times, &site, &Atmosphere::default(), dt).unwrap();
        let dmax = p.iter().map(|x| x.declination_deg).fold(f64::MIN, f64::max);
        let jd = crate::kernels::climate::time::julian_day(t_sol + 11.0 * 86400.0);
        let tc = (jd - 2451545.0) / 36525.0;
        let eps = (84381.448 - 46.815 * tc - 0.00059 * tc * tc + 0.001813 * tc * tc * tc) / 3600.0;
        close(&format!("max decl {year}"), dmax, eps, 0.004);
        // Over the whole year |δ| <= ε and the noon (upper-culmination) relation holds.
        let t_y = unix_from_civil(year, 1, 1, 0, 0, 0.0);
        let days: Vec<f64> = (0..365 * 24).map(|h| t_y + h as f64 * 3600.0).collect();
        let q = spa_batch(&days, &site, &Atmosphere::default(), dt).unwrap();
        for x in &q {
            assert!(x.declination_deg.abs() <= eps + 0.003);
            if x.hour_angle_deg.abs() < 1e-9 + 7.5 {
                // At |H| <= 7.5°, altitude is within (1 - cos H)·cos φ cos δ / cos(alt)
                // (< 0.01° for these angles) plus parallax of 90 - |φ - δ|.
                let want = 90.0 - (site.latitude_deg - x.declination_deg).abs();
                let slack = (1.0 - x.hour_angle_deg.to_radians().cos()) * 1.2 + 0.003;
                assert!(x.altitude_geometric_deg <= want + 0.003);
                assert!(x.altitude_geometric_deg >= want - slack.to_degrees() - 0.003);
            }
        }
        // The batch equals direct evaluation there too.
        for i in (0..q.len()).step_by(997) {
            close(
                "far zenith",
                q[i].zenith_deg,
                spa(days[i], &site, &Atmosphere::default(), dt)
                    .unwrap()
                    .zenith_deg,
                1e-8,
            );
        }
    }
}

#[test]
fn direction_vector() {
    let (site, atm) = spa_site();
    let t = parse_iso8601("2003-10-17T12:30:30-07:00").unwrap();
    let p = spa(t, &site, &atm, 67.0).unwrap();
    let v = p.direction_enu();
    close(
        "norm",
        (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
        1.0,
        1e-14,
    );
    // Azimuth 194.34° (just west of south), altitude 39.89°.
    assert!(v[0] < 0.0 && v[1] < 0.0 && v[2] > 0.0);
    close("up", v[2], 39.888378f64.to_radians().sin(), 1e-8);
    close(
        "az",
        v[0].atan2(v[1]).to_degrees().rem_euclid(360.0),
        194.340241,
        1e-6,
    );
}

#[test]
fn validation_errors_name_parameter() {
    let (site, atm) = spa_site();
    let t = 1e9;
    let bad = |s: Site, a: Atmosphere, dt: f64| spa(t, &s, &a, dt).unwrap_err().to_string();
    assert!(bad(
        Site {
            latitude_deg: 91.0,
            ..site
        },
        atm,
        67.0
    )
    .contains("latitude_deg"));
    assert!(bad(
        Site {
            latitude_deg: f64::NAN,
            ..site
        },
        atm,
        67.0
    )
    .contains("latitude_deg"));
    assert!(bad(
        Site {
            longitude_deg: -181.0,
            ..site
        },
        atm,
        67.0
    )
    .contains("longitude_deg"));
    assert!(bad(
        Site {
            elevation_m: f64::INFINITY,
            ..site
        },
        atm,
        67.0
    )
    .contains("elevation_m"));
    assert!(bad(
        site,
        Atmosphere {
            pressure_hpa: 0.0,
            ..atm
        },
        67.0
    )
    .contains("pressure_hpa"));
    assert!(bad(
        site,
        Atmosphere {
            pressure_hpa: f64::NAN,
            ..atm
        },
        67.0
    )
    .contains("pressure_hpa"));
    assert!(bad(
        site,
        Atmosphere {
            temperature_c: -300.0,
            ..atm
        },
        67.0
    )
    .contains("temperature_c"));
    assert!(bad(
        site,
        Atmosphere {
            atmos_refraction_deg: 9.0,
            ..atm
        },
        67.0
    )
    .contains("atmos_refraction_deg"));
    assert!(bad(site, atm, 20_000.0).contains("delta_t_s"));
    assert!(bad(site, atm, f64::NAN).contains("delta_t_s"));
    assert!(spa(f64::NAN, &site, &atm, 67.0)
        .unwrap_err()
        .to_string()
        .contains("instant #0"));
    let e = spa_batch(&[1e9, 1e20], &site, &atm, 67.0).unwrap_err();
    assert_eq!(
        e,
        SunError::Time {
            index: 1,
            value: 1e20
        }
    );
    assert!(noaa(
        1e9,
        &Site {
            latitude_deg: -95.0,
            ..site
        },
        &atm
    )
    .is_err());
    assert!(noaa_batch(&[f64::NAN], &site, &atm).is_err());
    // Poles are valid and give finite results.
    for lat in [-90.0, 90.0] {
        let p = spa(
            t,
            &Site {
                latitude_deg: lat,
                ..site
            },
            &atm,
            67.0,
        )
        .unwrap();
        assert!(p.zenith_deg.is_finite() && p.azimuth_deg.is_finite());
    }
}

fn fast_errors(lat: f64) -> (usize, f64, f64, f64, f64) {
    let site = Site {
        latitude_deg: lat,
        longitude_deg: 0.0,
        elevation_m: 0.0,
    };
    let atm = Atmosphere::default();
    let t0 = unix_from_civil(2024, 1, 1, 0, 0, 0.0);
    let times: Vec<f64> = (0..8784).map(|h| t0 + h as f64 * 3600.0).collect();
    let s = spa_batch(&times, &site, &atm, 69.0).unwrap();
    let f = noaa_batch(&times, &site, &atm).unwrap();
    let (mut n, mut zmax, mut zss, mut amax, mut ass) = (0usize, 0.0f64, 0.0, 0.0f64, 0.0);
    for (a, b) in s.iter().zip(f.iter()) {
        if a.altitude_deg <= 0.0 {
            continue;
        }
        n += 1;
        let dz = (a.zenith_deg - b.zenith_deg).abs();
        let mut da = (a.azimuth_deg - b.azimuth_deg).abs();
        da = da.min(360.0 - da);
        zmax = zmax.max(dz);
        zss += dz * dz;
        amax = amax.max(da);
        ass += da * da;
    }
    (
        n,
        zmax,
        (zss / n as f64).sqrt(),
        amax,
        (ass / n as f64).sqrt(),
    )
}

/// NOAA's stated accuracy is ~1 arcmin (0.017°); parallax adds 0.0024°. Bound 0.03°.
#[test]
fn fast_is_close_to_spa() {
    for lat in [0.0, 45.0, -45.0, 80.0] {
        let (n, zmax, zrms, amax, _) = fast_errors(lat);
        assert!(n > 1000);
        assert!(zmax < 0.03, "lat {lat}: zenith max {zmax}");
        assert!(zrms < 0.015, "lat {lat}: zenith rms {zrms}");
        if lat != 0.0 {
            assert!(amax < 0.1, "lat {lat}: azimuth max {amax}");
        }
    }
}

/// Prints the fast-vs-SPA error table for the module doc of `noaa`.
#[test]
#[ignore]
fn noaa_error_table() {
    println!("| latitude | n    | zenith max | zenith RMS | azimuth max | azimuth RMS |");
    for lat in [0.0, 45.0, 80.0, -45.0, -80.0] {
        let (n, zmax, zrms, amax, arms) = fast_errors(lat);
        println!(
            "| {lat:>8} | {n:>4} | {zmax:>10.5} | {zrms:>10.5} | {amax:>11.5} | {arms:>11.5} |"
        );
    }
}

#[test]
fn batches_give_the_same_bits_on_one_thread_or_many() {
    // a year of hours at a mid latitude: enough instants to be split across threads
    let (site, atm) = spa_site();
    let t0 = unix_from_civil(2025, 1, 1, 0, 30, 0.0);
    let times: Vec<f64> = (0..8760).map(|h| t0 + 3600.0 * h as f64).collect();
    let bits = |v: &[SolarPosition]| -> Vec<[u64; 2]> {
        v.iter()
            .map(|p| [p.zenith_deg.to_bits(), p.azimuth_deg.to_bits()])
            .collect()
    };
    let spa = spa_batch(&times, &site, &atm, 67.0).unwrap();
    let spa1 = spa_batch_serial(&times, &site, &atm, 67.0).unwrap();
    assert_eq!(bits(&spa), bits(&spa1));
    let noaa_many = noaa_batch(&times, &site, &atm).unwrap();
    let noaa_one = noaa_batch_serial(&times, &site, &atm).unwrap();
    assert_eq!(bits(&noaa_many), bits(&noaa_one));
}
