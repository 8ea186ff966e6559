use criterion::{criterion_group, criterion_main, Criterion};
use heliform_nodes::kernels::climate::epw::{parse_epw, parse_epw_bytes, Timestamps};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let path = std::env::var("HELIFORM_EPW_TEST_FILE").unwrap_or_else(|_| {
        format!(
            "{}/tests/data/tmy_45.000_8.000_2005_2023.epw",
            env!("CARGO_MANIFEST_DIR")
        )
    });
    let text = std::fs::read_to_string(&path).expect("reference EPW file");
    c.bench_function("parse_epw pvgis tmy 8760 rows", |b| {
        b.iter(|| parse_epw(black_box(&text)).unwrap())
    });
    c.bench_function("parse_epw_bytes pvgis tmy 8760 rows", |b| {
        b.iter(|| parse_epw_bytes(black_box(text.as_bytes())).unwrap())
    });
    let w = parse_epw(&text).unwrap();
    c.bench_function("hour_mid_instants 8760 rows", |b| {
        b.iter(|| w.hour_mid_instants(Timestamps::Local, Some(2021)).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
