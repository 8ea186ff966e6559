//! Sparse Cholesky factorisation (faer), solve with iterative refinement.

use super::assemble::AssembledSystem;
use super::model::{check_memory, FeError, ShellResults};
use super::post::{element_forces, postprocess};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

const DOF_NAMES: [&str; 6] = ["ux", "uy", "uz", "rx", "ry", "rz"];
/// Fixed parallelism of the factorisation so the bits do not depend on the pool size.
const FACTOR_THREADS: usize = 2;
/// Below this many free dofs the factorisation runs on one thread: there the tasks are too
/// small to gain from a second one (5,598 dofs, the Heimberg example's shell: 15 ms on one
/// thread, 23 ms split in two, with one or two threads in the pool, 2 shared cores).
const SEQUENTIAL_FACTOR_DOFS: usize = 20_000;

/// The factorisation's and solves' parallelism: a function of the system's size only, so the
/// bits do not depend on the pool.
fn factor_parallelism(free_dofs: usize) -> Par {
    if free_dofs < SEQUENTIAL_FACTOR_DOFS {
        Par::Seq
    } else {
        Par::rayon(FACTOR_THREADS)
    }
}

/// y += A x for the symmetric matrix stored as its upper triangle.
fn sym_upper_matvec(col_ptr: &[usize], row_idx: &[usize], vals: &[f64], x: &[f64], y: &mut [f64]) {
    for j in 0..x.len() {
        let mut acc = 0.0;
        for p in col_ptr[j]..col_ptr[j + 1] {
            let i = row_idx[p];
            let a = vals[p];
            acc += a * x[i];
            if i != j {
                y[i] += a * x[j];
            }
        }
        y[j] += acc;
    }
}

/// The fill-reducing ordering of the free dofs (`(forward, inverse)`, forward: new position
/// to dof): approximate minimum degree (Amestoy, Davis & Duff 1996) on the graph of the nodes,
/// each node's free dofs kept together in their order. The dofs of a node couple to the same
/// neighbours, so this is the ordering AMD looks for on the dofs' graph (where it merges them
/// as indistinguishable), found on a graph with about 36 times fewer entries.
fn node_ordering(sys: &AssembledSystem) -> Result<(Vec<usize>, Vec<usize>), FeError> {
    let n = sys.n_free;
    // Free dofs are numbered node by node (assemble.rs): each node's are consecutive.
    let mut node_of = vec![0usize; n];
    let mut start: Vec<usize> = Vec::new();
    let mut last_node = usize::MAX;
    for (g, &d) in sys.dof_map.iter().enumerate() {
        if d == usize::MAX {
            continue;
        }
        if g / 6 != last_node {
            last_node = g / 6;
            start.push(d);
        }
        node_of[d] = start.len() - 1;
    }
    let nodes = start.len();
    start.push(n);
    // The nodes' upper pattern: column c holds the nodes (<= c) any of its dofs' columns reach.
    let mut col_ptr = Vec::with_capacity(nodes + 1);
    col_ptr.push(0usize);
    let mut row_idx: Vec<usize> = Vec::new();
    for c in 0..nodes {
        let first = row_idx.len();
        for j in start[c]..start[c + 1] {
            row_idx.extend(
                sys.row_idx[sys.col_ptr[j]..sys.col_ptr[j + 1]]
                    .iter()
                    .map(|&r| node_of[r]),
            );
        }
        row_idx[first..].sort_unstable();
        let mut kept = first;
        for i in first..row_idx.len() {
            if i == first || row_idx[i] != row_idx[kept - 1] {
                row_idx[kept] = row_idx[i];
                kept += 1;
            }
        }
        row_idx.truncate(kept);
        col_ptr.push(row_idx.len());
    }
    let node_fwd =
        crate::kernels::sparse::amd_order(nodes, &col_ptr, &row_idx).map_err(FeError::Solver)?;
    let fwd: Vec<usize> = node_fwd
        .iter()
        .flat_map(|&c| start[c]..start[c + 1])
        .collect();
    let mut inv = vec![0usize; n];
    for (new, &old) in fwd.iter().enumerate() {
        inv[old] = new;
    }
    Ok((fwd, inv))
}

/// Factorises and solves an assembled system and recovers all results.
pub fn solve_assembled(sys: &AssembledSystem) -> Result<ShellResults, FeError> {
    let n = sys.n_free;
    let mut u_free = vec![0.0f64; n];
    if n > 0 {
        let a_sym = SymbolicSparseColMatRef::new_checked(n, n, &sys.col_ptr, None, &sys.row_idx);
        let a = SparseColMatRef::new(a_sym, &sys.values);
        let (fwd, inv) = node_ordering(sys)?;
        let symbolic: SymbolicCholesky<usize> = factorize_symbolic_cholesky(
            a_sym,
            Side::Upper,
            SymmetricOrdering::Custom(PermRef::new_checked(&fwd, &inv, n)),
            Default::default(),
        )
        .map_err(|e| FeError::Solver(format!("{e:?}")))?;
        let par = factor_parallelism(n);
        let scratch = symbolic
            .factorize_numeric_llt_scratch::<f64>(par, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(1, par));
        // The factor, its scratch and the solve's six n-vectors come on top of the system.
        let factor_bytes = (8 * symbolic.len_val() + scratch.size_bytes() + 6 * 8 * n) as f64;
        check_memory(
            "factorisation",
            sys.assembled_bytes + factor_bytes,
            n,
            sys.memory_limit_bytes,
        )?;
        let mut l_values = vec![0.0f64; symbolic.len_val()];
        let mut mem = MemBuffer::try_new(scratch).map_err(|e| FeError::Solver(format!("{e:?}")))?;
        let stack = MemStack::new(&mut mem);
        let res = symbolic.factorize_numeric_llt::<f64>(
            &mut l_values,
            a,
            Side::Upper,
            LltRegularization::default(),
            par,
            stack,
            Default::default(),
        );
        match res {
            Ok(_) => {}
            Err(faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index }) => {
                let orig = symbolic
                    .perm()
                    .map(|p| p.arrays().0[index])
                    .unwrap_or(index);
                let g = sys.dof_map.iter().position(|&d| d == orig).unwrap_or(0);
                return Err(FeError::Singular {
                    node: (g / 6) as u32,
                    dof: DOF_NAMES[g % 6],
                });
            }
        }
        let llt = LltRef::<usize, f64>::new(&symbolic, &l_values);
        let mut rhs = vec![0.0f64; n];
        for g in 0..sys.n_nodes * 6 {
            let d = sys.dof_map[g];
            if d != usize::MAX {
                rhs[d] = sys.f[g];
            }
        }
        u_free.copy_from_slice(&rhs);
        llt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut u_free, n, 1),
            par,
            stack,
        );
        // Iterative refinement (at most 3 steps): r = f - K u, u += K⁻¹ r.
        let fnorm = rhs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut ku = vec![0.0f64; n];
        for _ in 0..3 {
            ku.iter_mut().for_each(|v| *v = 0.0);
            sym_upper_matvec(&sys.col_ptr, &sys.row_idx, &sys.values, &u_free, &mut ku);
            let mut r: Vec<f64> = rhs.iter().zip(&ku).map(|(f, k)| f - k).collect();
            let rnorm = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if rnorm.is_nan() || rnorm <= 1e-15 * fnorm {
                break;
            }
            llt.solve_in_place_with_conj(
                Conj::No,
                MatMut::from_column_major_slice_mut(&mut r, n, 1),
                par,
                stack,
            );
            for (u, d) in u_free.iter_mut().zip(&r) {
                *u += d;
            }
        }
        if !u_free.iter().all(|v| v.is_finite()) {
            return Err(FeError::NonFiniteSolution);
        }
        // Element-based refinement: the residual from deformation-only element forces is far
        // more accurate than K u with large rigid displacements (flexible shells), so this
        // is what makes reactions balance the loads to ~1e-12.
        let fsum: f64 = rhs.iter().map(|v| v.abs()).sum();
        for _ in 0..2 {
            let u = expand(sys, &u_free);
            let forces = element_forces(sys, &u);
            let mut r = vec![0.0f64; n];
            for g in 0..sys.n_nodes * 6 {
                let d = sys.dof_map[g];
                if d != usize::MAX {
                    r[d] = sys.f[g] - forces.0[g];
                }
            }
            let rmax = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if rmax.is_nan() || rmax <= 1e-14 * fsum {
                return postprocess(sys, &u, forces);
            }
            llt.solve_in_place_with_conj(
                Conj::No,
                MatMut::from_column_major_slice_mut(&mut r, n, 1),
                par,
                stack,
            );
            for (u, d) in u_free.iter_mut().zip(&r) {
                *u += d;
            }
        }
    }
    let u = expand(sys, &u_free);
    let forces = element_forces(sys, &u);
    postprocess(sys, &u, forces)
}

fn expand(sys: &AssembledSystem, u_free: &[f64]) -> Vec<f64> {
    let mut u = vec![0.0f64; sys.n_nodes * 6];
    for g in 0..sys.n_nodes * 6 {
        let d = sys.dof_map[g];
        if d != usize::MAX {
            u[g] = u_free[d];
        }
    }
    super::assemble::expand_rigid(&sys.rigid, &mut u);
    for &(node, into) in &sys.merged_nodes {
        let (a, b) = (node as usize * 6, into as usize * 6);
        u.copy_within(b..b + 6, a);
    }
    u
}
