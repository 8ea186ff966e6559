//! Speed/accuracy tables of the radiation kernels (docs/environment.md):
//! `cargo run --release -p heliform-nodes --example radiation_table`.
//!
//! Scene: the bench vault (40 x 40 m, edge 3 m, crown 10 m, 9,800 triangles, curtain walls
//! tau = 0.7) under the shipped weather year. Errors are of the mean irradiation under the shell
//! and point-wise RMS (relative to the reference mean) on a common 625-point grid, against the
//! finest setting (Reinhart MF:4, direct by sun, 2 x 2 rays per patch); the grid table compares
//! the mean against a 0.4 m grid. Times are one wall-clock run each on this machine (not a
//! benchmark: criterion figures are in `benches/radiation.rs`).
use heliform_nodes::kernels::analysis::radiation::{
    grid_irradiation, hourly_irradiance, RayOptions, WeightedSamples,
};
use heliform_nodes::kernels::climate::epw::{parse_epw, Timestamps};
use heliform_nodes::kernels::climate::sky::{
    cumulative_sky, DirectMode, SkyOptions, SkySubdivision, WeatherSky,
};
use heliform_nodes::kernels::geometry::bvh::Bvh;
use std::time::Instant;

#[path = "../benches/common/vault.rs"]
mod vault;

const EPW: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../examples/weather/tmy_45.000_8.000_2005_2023.epw"
);
const FOOTPRINT: [[f64; 2]; 4] = [[-20.0, -20.0], [20.0, -20.0], [20.0, 20.0], [-20.0, 20.0]];
const TAU: f64 = 0.7;
const HEIGHT_M: f64 = 0.8;

fn options(subdivision: SkySubdivision, direct: DirectMode) -> SkyOptions {
    SkyOptions {
        subdivision,
        direct,
        ..SkyOptions::default()
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn main() {
    let epw = parse_epw(&std::fs::read_to_string(EPW).expect("weather file")).unwrap();
    let w = WeatherSky::from_weather(&epw, Timestamps::Utc).unwrap();
    let (v, t) = vault::vault(70);
    let bvh = Bvh::build(&v, &t).unwrap();
    let grid = |sky: &SkyOptions, rays: usize, spacing: f64| {
        let start = Instant::now();
        let c = cumulative_sky(&w.input(), sky).unwrap();
        let o = RayOptions {
            rays_per_patch_axis: rays,
            ..RayOptions::default()
        };
        let (_, e) =
            grid_irradiation(&v, &bvh, &FOOTPRINT, HEIGHT_M, spacing, TAU, &c, &o).unwrap();
        (e, start.elapsed().as_secs_f64())
    };

    let r2 = SkySubdivision::Reinhart { mf: 2 };
    let (reference, _) = grid(
        &options(SkySubdivision::Reinhart { mf: 4 }, DirectMode::Sun),
        2,
        1.6,
    );
    let ref_mean = mean(&reference);
    println!("| sky / direct | rays per point | mean error | RMS error | 10,000 points |");
    println!("|---|---|---|---|---|");
    for (name, sub, direct) in [
        (
            "Tregenza, patches",
            SkySubdivision::Tregenza,
            DirectMode::Patches { nearest: 1 },
        ),
        ("Tregenza, sun", SkySubdivision::Tregenza, DirectMode::Sun),
        (
            "Reinhart MF:2, patches",
            r2,
            DirectMode::Patches { nearest: 1 },
        ),
        ("Reinhart MF:2, sun", r2, DirectMode::Sun),
    ] {
        let sky = options(sub, direct);
        let (e, _) = grid(&sky, 1, 1.6);
        let rms = (e
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            / e.len() as f64)
            .sqrt();
        let (_, seconds) = grid(&sky, 1, 0.4);
        let suns = if direct == DirectMode::Sun {
            format!(" + {}", w.dni_wh_m2.iter().filter(|d| **d > 0.0).count())
        } else {
            String::new()
        };
        println!(
            "| {name} | {}{suns} | {:+.2} % | {:.1} % | {seconds:.2} s |",
            heliform_nodes::kernels::climate::sky::sky_patches(sub)
                .unwrap()
                .len(),
            100.0 * (mean(&e) / ref_mean - 1.0),
            100.0 * rms / ref_mean
        );
    }

    println!();
    println!("| grid_m | points | mean error vs 0.4 m | time |");
    println!("|---|---|---|---|");
    let sky = options(r2, DirectMode::Patches { nearest: 1 });
    let (fine, _) = grid(&sky, 1, 0.4);
    for spacing in [0.4, 0.8, 1.6, 3.2, 6.4] {
        let (e, seconds) = grid(&sky, 1, spacing);
        println!(
            "| {spacing} | {} | {:+.2} % | {seconds:.3} s |",
            e.len(),
            100.0 * (mean(&e) / mean(&fine) - 1.0)
        );
    }

    // The curtain walls' hourly series: the vault's four 40 m edges at 3 m, sampled every 0.5 m.
    let mut points = Vec::new();
    let mut normals = Vec::new();
    // Outward normal (x, y); a point along the edge is normal * 20 + tangent * s.
    for [nx, ny] in [[0.0, -1.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]] {
        let n = [nx, ny, 0.0];
        for i in 0..80 {
            for j in 0..6 {
                let s = -20.0 + 0.5 * (i as f64 + 0.5);
                let [x, y] = [20.0 * nx - ny * s, 20.0 * ny + nx * s];
                points.push([x, y, 0.5 * (j as f64 + 0.5)]);
                normals.push(n);
            }
        }
    }
    let weights = vec![1.0 / points.len() as f64; points.len()];
    let samples = WeightedSamples {
        points: &points,
        normals: &normals,
        weights: &weights,
    };
    println!();
    println!(
        "| curtain walls, hourly ({} samples) | year kWh/m2 | time |",
        points.len()
    );
    println!("|---|---|---|");
    for (name, direct) in [
        ("patches", DirectMode::Patches { nearest: 1 }),
        ("sun", DirectMode::Sun),
    ] {
        for (sky_name, sub) in [
            ("Tregenza", SkySubdivision::Tregenza),
            ("Reinhart MF:2", r2),
        ] {
            let start = Instant::now();
            let e = hourly_irradiance(
                &samples,
                Some(&bvh),
                &w.input(),
                &options(sub, direct),
                &RayOptions::default(),
            )
            .unwrap();
            println!(
                "| {sky_name}, {name} | {:.1} | {:.3} s |",
                e.iter().sum::<f64>() / 1000.0,
                start.elapsed().as_secs_f64()
            );
        }
    }
}
