//! Accuracy/speed table for the docs: 101 x 101 vertex net (m = 100), q = 1, P = 1 downward,
//! boundary fixed. Reference centre sag 736.655490 P/q (analytic series).
//! Run: cargo run --release --example relax_table
use heliform_nodes::kernels::form::relax::*;
use std::time::Instant;

use heliform_nodes::kernels::form::relax::square_net as grid;

fn best_of<F: FnMut() -> RelaxResult>(reps: usize, mut f: F) -> (f64, RelaxResult) {
    let mut best = f64::INFINITY;
    let mut r = None;
    for _ in 0..reps {
        let t = Instant::now();
        let x = f();
        best = best.min(t.elapsed().as_secs_f64());
        r = Some(x);
    }
    (best, r.unwrap())
}

fn main() {
    let m = 100;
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
    let c = 50 * 101 + 50;
    let exact = 736.655490;
    println!(
        "| method | tolerance | iterations | centre sag | rel. error | time ms | ns/edge-iter |"
    );
    println!("|---|---|---|---|---|---|---|");
    let (t, r) = best_of(10, || {
        force_density(&net, &RelaxOptions::default()).unwrap()
    });
    println!(
        "| FD | direct | {} | {:.6} | {:.1e} | {:.2} | - |",
        r.iterations,
        -r.positions[c][2],
        (-r.positions[c][2] - exact).abs() / exact,
        t * 1e3
    );
    for tol in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8] {
        let o = RelaxOptions {
            tolerance: tol,
            record_history: false,
            ..Default::default()
        };
        let (t, r) = best_of(5, || dynamic_relaxation(&net, &o).unwrap());
        println!(
            "| DR | {tol:.0e} | {} | {:.6} | {:.1e} | {:.2} | {:.2} |",
            r.iterations,
            -r.positions[c][2],
            (-r.positions[c][2] - exact).abs() / exact,
            t * 1e3,
            t * 1e9 / (r.iterations as f64 * edges.len() as f64)
        );
    }
    let (pos, edges, fixed) = grid(1000);
    let s = Springs::force_densities(&edges, &[1.0]).unwrap();
    let p = NodalLoad::uniform(pos.len(), [0.0, 0.0, -1.0]);
    let bs: Vec<&dyn Behaviour> = vec![&s, &p];
    let net = Network {
        positions: &pos,
        edges: &edges,
        fixed: &fixed,
        behaviours: &bs,
    };
    let (t, r) = best_of(1, || force_density(&net, &RelaxOptions::default()).unwrap());
    println!(
        "FD 1001 x 1001 vertices: {:.2} s, centre sag {:.6}",
        t,
        -r.positions[500 * 1001 + 500][2]
    );
    let o = RelaxOptions {
        max_iterations: 2000,
        record_history: false,
        ..Default::default()
    };
    let (t, r) = best_of(1, || dynamic_relaxation(&net, &o).unwrap());
    println!(
        "DR 1001 x 1001, 2000 iterations cap: converged={} residual {:.3e} kN, {:.2} s, {:.2} ns/edge-iter",
        r.converged,
        r.residual_kn,
        t,
        t * 1e9 / (r.iterations as f64 * edges.len() as f64)
    );
}
