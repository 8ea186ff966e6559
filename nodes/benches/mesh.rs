use criterion::{criterion_group, criterion_main, Criterion};
use heliform_nodes::kernels::geometry::mesh::MeshLimits;
use heliform_nodes::kernels::site::footprint::Footprint;
use heliform_nodes::kernels::site::topology::{mesh_footprint, Pattern, Size};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let lim = MeshLimits::default();
    // 999 x 999 m at 1 m: 1000 x 1000 = 1e6 vertices (target < 0.5 s)
    let sq = Footprint::rectangle(999.0, 999.0, 0.0).unwrap();
    let rot = Footprint::rectangle(999.0, 999.0, 30.0).unwrap();
    let mut g = c.benchmark_group("mesh");
    g.sample_size(10);
    g.bench_function("quad_grid_1M_vertices", |b| {
        b.iter(|| {
            mesh_footprint(black_box(&sq), Pattern::Quad, Size::EdgeLength(1.0), &lim).unwrap()
        })
    });
    g.bench_function("quad_grid_1M_vertices_rotated30", |b| {
        b.iter(|| {
            mesh_footprint(black_box(&rot), Pattern::Quad, Size::EdgeLength(1.0), &lim).unwrap()
        })
    });
    g.bench_function("triangle_grid_1M_vertices", |b| {
        b.iter(|| {
            mesh_footprint(
                black_box(&sq),
                Pattern::Triangle,
                Size::EdgeLength(1.0),
                &lim,
            )
            .unwrap()
        })
    });
    let l = Footprint::polygon(
        vec![
            [0., 0.],
            [300., 0.],
            [300., 120.],
            [130., 120.],
            [130., 250.],
            [0., 250.],
        ],
        20.0,
    )
    .unwrap();
    g.bench_function("quad_lshape_clipped_~55k_vertices", |b| {
        b.iter(|| {
            mesh_footprint(black_box(&l), Pattern::Quad, Size::EdgeLength(1.0), &lim).unwrap()
        })
    });
    g.bench_function("hexagon_lshape_~70k_faces", |b| {
        b.iter(|| {
            mesh_footprint(black_box(&l), Pattern::Hexagon, Size::EdgeLength(0.6), &lim).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
