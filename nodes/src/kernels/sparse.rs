//! Sparse-matrix steps that more than one solver takes (Relax's Newton, the shell FE).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::amd;
use faer::sparse::SymbolicSparseColMatRef;

/// The approximate minimum degree order (faer's AMD) of the symmetric graph whose upper pattern
/// is `n` compressed columns `col_ptr`, `row_idx`: per new position the old index. A solver
/// orders its vertices or nodes this way rather than their unknowns, a fraction of the entries
/// to about the same fill. The error is faer's, for the caller to name.
pub fn amd_order(n: usize, col_ptr: &[usize], row_idx: &[usize]) -> Result<Vec<usize>, String> {
    let pattern = SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx);
    let (mut forward, mut inverse) = (vec![0usize; n], vec![0usize; n]);
    let mut mem = MemBuffer::try_new(amd::order_scratch::<usize>(n, row_idx.len()))
        .map_err(|e| format!("{e:?}"))?;
    amd::order(
        &mut forward,
        &mut inverse,
        pattern,
        amd::Control::default(),
        MemStack::new(&mut mem),
    )
    .map_err(|e| format!("{e:?}"))?;
    Ok(forward)
}
