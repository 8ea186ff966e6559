//! Apex displacement of the shallow dome (`models::shallow_dome_split`) under self-weight, for
//! each split of the mapped grid's quads and both load lumpings (prints markdown;
//! `benches/peers/dome_calculix.py` runs it).
//! usage: cargo run --release -p heliform-nodes --example fe_dome
use heliform_nodes::kernels::analysis::fe::{
    self, models, models::QuadSplit, LoadLumping, SolverOptions,
};
use std::time::Instant;

fn main() {
    println!("| n | mesh, lumping | w_apex m | time s |");
    println!("|---|---|---|---|");
    let loads = models::self_weight();
    let splits = [
        ("union jack", QuadSplit::Alternating),
        ("one diagonal", QuadSplit::OneDiagonal),
        ("shorter diagonal", QuadSplit::Shorter),
        ("centre split", QuadSplit::Centre),
        ("centre split at corner mean", QuadSplit::CentreMean),
    ];
    for n in [8usize, 16, 32, 64] {
        for (split_name, split) in splits {
            let (mesh, apex) = models::shallow_dome_split(n, split);
            let model = mesh.model(
                models::SHALLOW_DOME_THICKNESS_M,
                models::SHALLOW_DOME_MATERIAL,
                &loads,
            );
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
                println!("| {n} | {split_name}, {name} | {w:.6e} | {best:.4} |");
            }
        }
    }
}
