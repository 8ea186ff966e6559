//! 101 x 101 vertex net (q = 1, P = 1 downward, boundary fixed): FD and DR to 1e-6 of the load;
//! 1001 x 1001 vertex net FD.
use criterion::{criterion_group, criterion_main, Criterion};
use heliform_nodes::kernels::form::relax::*;
use std::hint::black_box;

use heliform_nodes::kernels::form::relax::square_net as grid;

fn bench(c: &mut Criterion) {
    for (m, label) in [(100usize, "101x101"), (1000, "1001x1001")] {
        let (pos, edges, fixed) = grid(m);
        let s = Springs::force_densities(&edges, &[1.0]).unwrap();
        let p = NodalLoad::uniform(pos.len(), [0.0, 0.0, -1.0]);
        let bs: Vec<&dyn Behaviour> = vec![&s, &p];
        let net = Network {
            positions: &pos,
            edges: &edges,
            fixed: &fixed,
            behaviours: &bs,
        };
        let opts = RelaxOptions {
            tolerance: 1e-6,
            record_history: false,
            ..Default::default()
        };
        let mut g = c.benchmark_group(format!("relax_{label}"));
        if m > 200 {
            g.sample_size(10);
        }
        g.bench_function("force_density", |b| {
            b.iter(|| black_box(force_density(black_box(&net), &opts).unwrap()))
        });
        if m <= 200 {
            let r = dynamic_relaxation(&net, &opts).unwrap();
            assert!(r.converged);
            eprintln!(
                "DR {label}: {} iterations x {} edges",
                r.iterations,
                edges.len()
            );
            g.bench_function("dynamic_relaxation", |b| {
                b.iter(|| black_box(dynamic_relaxation(black_box(&net), &opts).unwrap()))
            });
        }
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
