//! Apex displacement of the union-jack shallow dome (`models::shallow_dome`) under self-weight,
//! for both load lumpings (prints markdown; `benches/peers/dome_calculix.py` runs it).
//! usage: cargo run --release -p heliform-nodes --example fe_dome
use heliform_nodes::kernels::analysis::fe::{
    self, models, LoadLumping, Loads, ShellModel, SolverOptions,
};
use std::time::Instant;

fn main() {
    println!("| n | lumping | w_apex m | time s |");
    println!("|---|---|---|---|");
    let loads = Loads {
        self_weight: true,
        ..Default::default()
    };
    for n in [8usize, 16, 32, 64, 128] {
        let (mesh, apex) = models::shallow_dome(n);
        let model = ShellModel {
            nodes: &mesh.nodes,
            triangles: &mesh.triangles,
            supports: &mesh.supports,
            thickness_m: models::SHALLOW_DOME_THICKNESS_M,
            material: models::SHALLOW_DOME_MATERIAL,
            loads: &loads,
        };
        for (name, lumping) in [
            ("dual-cell", LoadLumping::DualCell),
            ("A/3", LoadLumping::ThirdArea),
        ] {
            let options = SolverOptions {
                load_lumping: lumping,
                ..Default::default()
            };
            let mut best = f64::INFINITY;
            let mut w = 0.0;
            for _ in 0..if n > 32 { 3 } else { 10 } {
                let t0 = Instant::now();
                let r = fe::analyze_shell(&model, &options).expect("dome analysis");
                best = best.min(t0.elapsed().as_secs_f64());
                w = -r.displacements[apex as usize][2];
            }
            println!("| {n} | {name} | {w:.6e} | {best:.4} |");
        }
    }
}
