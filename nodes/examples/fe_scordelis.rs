//! Accuracy/speed table for the Scordelis-Lo roof (prints markdown).
//! usage: cargo run --release --example fe_scordelis [alternate] [centre] [dual_cell]
use heliform_nodes::kernels::analysis::fe::{self, models, LoadLumping, SolverOptions};
use std::time::Instant;

fn main() {
    let alt = std::env::args().any(|a| a == "alternate");
    // "centre": each quad split into four around the mean of its corners; "dual_cell": loads
    // lumped by dual cells.
    let centre = std::env::args().any(|a| a == "centre");
    let lumping = if std::env::args().any(|a| a == "dual_cell") {
        LoadLumping::DualCell
    } else {
        LoadLumping::ThirdArea
    };
    let mut options = SolverOptions::default();
    println!("| n x n | dofs | w_mid | err vs 0.3024 | assembly s | solve s |");
    println!("|---|---|---|---|---|---|");
    for n in [4usize, 8, 16, 32, 64, 128] {
        let (mut mesh, mid) = models::scordelis_lo(n);
        if centre {
            let (nodes, tris) = models::grid_centre_split(n, n, mesh.nodes.clone());
            mesh.nodes = nodes;
            mesh.triangles = tris;
        }
        if lumping == LoadLumping::DualCell {
            options.load_lumping = lumping;
        }
        if alt {
            let (nodes, tris) = models::grid(n, n, true, |i, j| mesh.nodes[j * (n + 1) + i]);
            mesh.nodes = nodes;
            mesh.triangles = tris;
        }
        let loads = models::scordelis_lo_loads();
        let model = models::scordelis_lo_model(&mesh, &loads);
        let reps = if n <= 32 { 20 } else { 3 };
        let (mut ta, mut ts) = (f64::MAX, f64::MAX);
        let mut w = 0.0;
        let mut dofs = 0;
        for _ in 0..reps {
            let t0 = Instant::now();
            let sys = fe::assemble(&model, &options).unwrap();
            let t1 = Instant::now();
            let r = fe::solve_assembled(&sys).unwrap();
            let t2 = Instant::now();
            ta = ta.min((t1 - t0).as_secs_f64());
            ts = ts.min((t2 - t1).as_secs_f64());
            w = -r.displacements[mid as usize][2];
            dofs = sys.free_dofs();
        }
        println!(
            "| {n} | {dofs} | {w:.5} | {:+.2}% | {ta:.4} | {ts:.4} |",
            (w - 0.3024) / 0.3024 * 100.0
        );
    }
}
