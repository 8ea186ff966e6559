//! Apex displacement of the shallow dome (`models::shallow_dome_split`) under self-weight, for
//! each split of the mapped grid's quads and both load lumpings, and for the quads themselves as
//! MITC4 elements (consistent loads; prints markdown;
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
                let (w, best) = best_of(if n > 32 { 3 } else { 10 }, || {
                    let r = fe::analyze_shell(&model, &options).expect("dome analysis");
                    -r.displacements[apex as usize][2]
                });
                println!("| {n} | {split_name}, {name} | {w:.6e} | {best:.4} |");
            }
        }
        let (mesh, apex) = models::shallow_dome(n);
        let mesh = mesh.with_grid_quads(n, n);
        let model = mesh.model(
            models::SHALLOW_DOME_THICKNESS_M,
            models::SHALLOW_DOME_MATERIAL,
            &loads,
        );
        let (w, best) = best_of(if n > 32 { 3 } else { 10 }, || {
            let r = fe::analyze_shell(&model, &SolverOptions::default()).expect("dome analysis");
            -r.displacements[apex as usize][2]
        });
        println!("| {n} | MITC4 quads, consistent | {w:.6e} | {best:.4} |");
    }
}

/// The value of `f` and its best time of `reps` runs (s).
fn best_of(reps: usize, f: impl Fn() -> f64) -> (f64, f64) {
    let mut best = f64::INFINITY;
    let mut w = 0.0;
    for _ in 0..reps {
        let t0 = Instant::now();
        w = f();
        best = best.min(t0.elapsed().as_secs_f64());
    }
    (w, best)
}
