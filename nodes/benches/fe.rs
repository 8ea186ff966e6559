//! Criterion benches for the shell kernel: Scordelis-Lo 32x32 quarter model, as 2 triangles per
//! quad and as MITC4 quads, flat (the kernel's default) and curved (FEAnalysis's default), vs
//! CalculiX S4 on the same quads 0.20-0.39 s, and a ~100k-dof doubly curved shell (target:
//! assembly + solve < 2 s on 2 cores).
use criterion::{criterion_group, criterion_main, Criterion};
use heliform_nodes::kernels::analysis::fe::{self, models, Material, QuadElement, SolverOptions};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let (roof, _) = models::scordelis_lo(32);
    let roof_loads = models::scordelis_lo_loads();
    let roof_model = models::scordelis_lo_model(&roof, &roof_loads);
    let o = SolverOptions::default();
    c.bench_function("scordelis32_assembly", |b| {
        b.iter(|| black_box(fe::assemble(&roof_model, &o).unwrap()))
    });
    let sys = fe::assemble(&roof_model, &o).unwrap();
    c.bench_function("scordelis32_solve", |b| {
        b.iter(|| black_box(fe::solve_assembled(&sys).unwrap()))
    });

    let roof_quads = roof.clone().with_grid_quads(32, 32);
    let quad_model = models::scordelis_lo_model(&roof_quads, &roof_loads);
    c.bench_function("scordelis32_quad4_assembly", |b| {
        b.iter(|| black_box(fe::assemble(&quad_model, &o).unwrap()))
    });
    let sys = fe::assemble(&quad_model, &o).unwrap();
    c.bench_function("scordelis32_quad4_solve", |b| {
        b.iter(|| black_box(fe::solve_assembled(&sys).unwrap()))
    });
    let curved = SolverOptions {
        quad_element: QuadElement::Curved,
        ..o
    };
    c.bench_function("scordelis32_quad4curved_assembly", |b| {
        b.iter(|| black_box(fe::assemble(&quad_model, &curved).unwrap()))
    });
    let sys = fe::assemble(&quad_model, &curved).unwrap();
    c.bench_function("scordelis32_quad4curved_solve", |b| {
        b.iter(|| black_box(fe::solve_assembled(&sys).unwrap()))
    });

    let dome = models::doubly_curved_shell(128, 20.0, 3.0);
    let dome_loads = models::self_weight();
    let dome_model = dome.model(0.08, Material::c30_37(), &dome_loads);
    let mut g = c.benchmark_group("shell_100k_dof");
    g.sample_size(10);
    g.bench_function("assembly", |b| {
        b.iter(|| black_box(fe::assemble(&dome_model, &o).unwrap()))
    });
    let sys = fe::assemble(&dome_model, &o).unwrap();
    g.bench_function("solve", |b| {
        b.iter(|| black_box(fe::solve_assembled(&sys).unwrap()))
    });
    g.bench_function("assembly_plus_solve", |b| {
        b.iter(|| black_box(fe::analyze_shell(&dome_model, &o).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
