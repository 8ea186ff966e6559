//! ~100k-dof doubly curved shell (129 x 129 nodes), one analysis; run under
//! `/usr/bin/time -v` for peak memory.
use heliform_nodes::kernels::analysis::fe::{self, models, Material, SolverOptions};
use std::time::Instant;

fn main() {
    let mesh = models::doubly_curved_shell(128, 20.0, 3.0);
    let loads = models::self_weight();
    let model = mesh.model(0.08, Material::c30_37(), &loads);
    let t0 = Instant::now();
    let sys = fe::assemble(&model, &SolverOptions::default()).unwrap();
    let t1 = Instant::now();
    let r = fe::solve_assembled(&sys).unwrap();
    let t2 = Instant::now();
    println!(
        "nodes {} dofs {} nnz(upper) {} assembly {:.3} s solve {:.3} s max|u| {:.4e} m at node {} vm max {:.3e} Pa",
        mesh.nodes.len(),
        sys.free_dofs(),
        sys.nonzeros(),
        (t1 - t0).as_secs_f64(),
        (t2 - t1).as_secs_f64(),
        r.max_displacement_m,
        r.max_displacement_node,
        r.von_mises_max_pa.0
    );
    println!(
        "reaction sum {:?} applied {:?}",
        r.reaction_sum, r.applied_load_sum
    );
}
