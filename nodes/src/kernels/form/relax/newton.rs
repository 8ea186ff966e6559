//! Newton's method on the equilibrium equations, with a sparse Cholesky factorisation of the
//! tangent stiffness and a backtracking line search on the residual norm. A factorisation is
//! reused for chord steps (also into the next solve of a rise search) while they cut the residual
//! norm by 30 % and, at their rate, would reach the tolerance within about the cost of a
//! factorisation: a chord step costs a solve with the factors, a Newton step a factorisation.
//! In a rise search the factors also give the rate of the solved shape in the load factor
//! ([`super::SearchSolver::rate`]), from which the search steps and starts.

use super::fd::symbolic_llt;
use super::{
    add_scaled, dr, drive_search, Behaviour, BehaviourKind, HistoryEntry, LoadFactors, Network,
    Prepared, RelaxError, RelaxOptions, RelaxResult, SearchSolver, SolveEnd, Springs,
};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{LltRef, SymbolicCholesky, SymmetricOrdering};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

/// Steps (Newton and chord) of one solve before it is handed to dynamic relaxation (a
/// converging iteration needs a handful to a few dozen; more means the line search keeps
/// cutting the steps).
const MAX_NEWTON_STEPS: usize = 100;
/// A chord step (the last factorisation reused) is kept when it multiplies the squared
/// residual norm by at most this (a factorisation costs several chord steps).
const CHORD_DROP: f64 = 0.5;
/// Chord steps still needed (at the last chord step's rate) beyond which the tangent is
/// factorised again: a factorisation costs about 5 chord steps (on the Heimberg net 1.4 ms
/// against 0.18 ms for a solve with the factors and 0.1 ms for the forces), and from there
/// Newton's quadratic steps need about 2 more.
const CHORD_STEPS_WORTH_A_FACTORISATION: f64 = 7.0;
/// Step halvings of the line search before the step is given up.
const MAX_HALVINGS: usize = 12;

/// Solve the network by Newton's method; see the module docs. A solve whose tangent is not
/// positive definite, whose line search fails, or that needs more than 100 steps, or a
/// network with a position-dependent behaviour that has no tangent
/// ([`super::Behaviour::add_tangent`]), is finished by dynamic relaxation from the last
/// shape, with a note in the result.
pub fn newton_relaxation(net: &Network, opts: &RelaxOptions) -> Result<RelaxResult, RelaxError> {
    let prep = Prepared::new(*net, opts)?;
    // it may hand over to dynamic relaxation: the same worst case
    prep.check_work(opts)?;
    let springs: Vec<&Springs> = prep.behaviours().filter_map(|b| b.as_springs()).collect();
    // every solve of a rise search uses (and keeps) the one factorisation
    let mut search = Search {
        tangent: Tangent::new(&prep, &springs)?,
        prep: &prep,
        springs: &springs,
        opts,
    };
    drive_search(&prep, opts, false, &mut search)
}

/// [`newton_relaxation`] with the rise search that solvers without a tangent get (no rate:
/// the first step proportional, the secant, the starts extrapolated): the plain path that the
/// steps and starts from the rate are tested against.
#[cfg(test)]
pub(crate) fn newton_relaxation_without_rate(
    net: &Network,
    opts: &RelaxOptions,
) -> Result<RelaxResult, RelaxError> {
    let prep = Prepared::new(*net, opts)?;
    let springs: Vec<&Springs> = prep.behaviours().filter_map(|b| b.as_springs()).collect();
    let mut tangent = Tangent::new(&prep, &springs)?;
    super::drive(&prep, opts, false, |lf, start| {
        tangent.solve(&prep, &springs, opts, lf, start)
    })
}

/// The Newton solver in the rise search: its factorisation also gives the rate of the
/// solved shape in the load factor.
struct Search<'p, 'a> {
    tangent: Tangent,
    prep: &'p Prepared<'a>,
    springs: &'p [&'p Springs],
    opts: &'p RelaxOptions<'p>,
}

impl SearchSolver for Search<'_, '_> {
    fn solve(
        &mut self,
        lf: LoadFactors,
        start: Option<&[[f64; 3]]>,
    ) -> Result<RelaxResult, RelaxError> {
        self.tangent
            .solve(self.prep, self.springs, self.opts, lf, start)
    }

    fn rate(&mut self, x: &[[f64; 3]], dlf: LoadFactors) -> Option<Vec<[f64; 3]>> {
        self.tangent.rate(self.prep, x, dlf)
    }
}

/// The position-dependent behaviours other than the springs, with the factors they act with at
/// `lf`: their tangent blocks are added to the springs'.
fn tangent_behaviours<'p>(prep: &'p Prepared, lf: LoadFactors) -> Vec<(f64, &'p dyn Behaviour)> {
    let mut tangents: Vec<(f64, &dyn Behaviour)> = prep
        .behaviours()
        .filter(|b| b.kind() == BehaviourKind::Internal && b.as_springs().is_none())
        .filter(|b| b.is_position_dependent())
        .map(|b| (1.0, b))
        .collect();
    for (factor, group) in prep.load_groups(lf, |b| b.is_position_dependent()) {
        tangents.extend(group.into_iter().map(|b| (factor, b)));
    }
    tangents
}

/// The tangent stiffness over the free degrees of freedom (3 per free vertex, `3 k + c`),
/// lower triangle in compressed columns, with its symbolic factorisation.
struct Tangent {
    /// free index per vertex (usize::MAX for fixed)
    fidx: Vec<usize>,
    free: Vec<usize>,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    vals: Vec<f64>,
    /// per spring element (flattened over all Springs): the first slot of its off-diagonal
    /// block (column `3 lo`, row `3 hi`), usize::MAX unless both ends are free and distinct
    off_slot: Vec<usize>,
    symbolic: Option<SymbolicCholesky<usize>>,
    l_vals: Vec<f64>,
    /// `l_vals` holds the factorisation of a tangent (of an earlier step or solve)
    factored: bool,
    mem: MemBuffer,
}

impl Tangent {
    fn new(prep: &Prepared, springs: &[&Springs]) -> Result<Self, RelaxError> {
        let (fidx, free) = prep.free_numbering();
        // The free vertices renumbered in the approximate minimum degree order of their graph:
        // the tangent is assembled in the elimination order, three unknowns per vertex.
        let order = vertex_ordering(&neighbours_above(&fidx, springs, free.len()))?;
        let free: Vec<usize> = order.iter().map(|&k| free[k]).collect();
        let mut fidx = vec![usize::MAX; fidx.len()];
        for (k, &v) in free.iter().enumerate() {
            fidx[v] = k;
        }
        let nf = free.len();
        let upper = neighbours_above(&fidx, springs, nf);
        let ends = |i: u32, j: u32| {
            let (a, b) = (fidx[i as usize], fidx[j as usize]);
            (a != usize::MAX && b != usize::MAX && a != b).then(|| (a.min(b), a.max(b)))
        };
        let mut col_ptr = Vec::with_capacity(3 * nf + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for (a, up) in upper.iter().enumerate() {
            for c in 0..3 {
                row_idx.extend((c..3).map(|r| 3 * a + r));
                for &b in up {
                    row_idx.extend((0..3).map(|r| 3 * b + r));
                }
                col_ptr.push(row_idx.len());
            }
        }
        let mut off_slot = Vec::new();
        for s in springs {
            for el in &s.el {
                off_slot.push(match ends(el.i, el.j) {
                    Some((lo, hi)) => {
                        let rank = upper[lo].binary_search(&hi).map_err(|_| {
                            RelaxError::Factorization("internal: sparsity slot not found".into())
                        })?;
                        col_ptr[3 * lo] + 3 + 3 * rank
                    }
                    None => usize::MAX,
                });
            }
        }
        let vals = vec![0.0; row_idx.len()];
        // assembled in the elimination order already: no factorisation permutes it
        let (symbolic, l_vals, mem) = symbolic_llt(
            3 * nf,
            &col_ptr,
            &row_idx,
            SupernodalThreshold::FORCE_SUPERNODAL,
            SymmetricOrdering::Identity,
            1,
        )?;
        Ok(Self {
            fidx,
            free,
            col_ptr,
            row_idx,
            vals,
            off_slot,
            symbolic,
            l_vals,
            factored: false,
            mem,
        })
    }

    /// Adds the symmetric block `m` (xx, yy, zz, xy, xz, yz) to the diagonal block of free
    /// vertex `a`.
    fn add_diagonal(&mut self, a: usize, m: &[f64; 6]) {
        let full = [[m[0], m[3], m[4]], [m[3], m[1], m[5]], [m[4], m[5], m[2]]];
        // symmetric: column c of the block is its row c
        for (c, column) in full.iter().enumerate() {
            let start = self.col_ptr[3 * a + c];
            for (r, v) in column.iter().enumerate().skip(c) {
                self.vals[start + r - c] += v;
            }
        }
    }

    /// Assembles the tangent at `x`: the springs' `k n n^T + T/L (I - n n^T)` (the geometric
    /// part of a slack spring left out, so the matrix stays positive semi-definite), plus the
    /// per-vertex blocks of the other behaviours.
    fn assemble(&mut self, springs: &[&Springs], x: &[[f64; 3]], blocks: &[[f64; 6]]) {
        self.vals.iter_mut().for_each(|v| *v = 0.0);
        let mut e = 0;
        for s in springs {
            for el in &s.el {
                let slot = self.off_slot[e];
                e += 1;
                if el.i == el.j {
                    continue;
                }
                let (a, b) = (x[el.i as usize], x[el.j as usize]);
                let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                let k = if el.l0 == 0.0 {
                    // T = k L along d: exactly k I
                    [el.k, el.k, el.k, 0.0, 0.0, 0.0]
                } else if l > 0.0 {
                    let geometric = (el.k * (1.0 - el.l0 / l)).max(0.0);
                    let m = (el.k - geometric) / (l * l);
                    [
                        m * d[0] * d[0] + geometric,
                        m * d[1] * d[1] + geometric,
                        m * d[2] * d[2] + geometric,
                        m * d[0] * d[1],
                        m * d[0] * d[2],
                        m * d[1] * d[2],
                    ]
                } else {
                    continue; // no direction: no force, no stiffness
                };
                for v in [el.i, el.j] {
                    let f = self.fidx[v as usize];
                    if f != usize::MAX {
                        self.add_diagonal(f, &k);
                    }
                }
                if slot != usize::MAX {
                    // the block (row hi, column lo) is -k; symmetric, so the orientation is free
                    let full = [[k[0], k[3], k[4]], [k[3], k[1], k[5]], [k[4], k[5], k[2]]];
                    let lo = self.fidx[el.i as usize].min(self.fidx[el.j as usize]);
                    for (c, column) in full.iter().enumerate() {
                        let start = self.col_ptr[3 * lo + c] + (slot - self.col_ptr[3 * lo]);
                        // the column's own diagonal block has 3 - c entries, column 3 lo has 3
                        let start = start - c;
                        for (r, v) in column.iter().enumerate() {
                            self.vals[start + r] -= v;
                        }
                    }
                }
            }
        }
        for k in 0..self.free.len() {
            let b = blocks[self.free[k]];
            self.add_diagonal(k, &b);
        }
    }

    fn factorise(&mut self) -> Result<(), ()> {
        let Some(sym) = &self.symbolic else {
            return Ok(());
        };
        let dofs = 3 * self.free.len();
        let a_sym =
            SymbolicSparseColMatRef::new_checked(dofs, dofs, &self.col_ptr, None, &self.row_idx);
        let a = SparseColMatRef::new(a_sym, &self.vals);
        sym.factorize_numeric_llt::<f64>(
            &mut self.l_vals,
            a,
            Side::Lower,
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut self.mem),
            Default::default(),
        )
        .map(|_| ())
        .map_err(|_| ())
    }

    fn solve_rhs(&mut self, rhs: &mut [f64]) {
        let Some(sym) = &self.symbolic else { return };
        let llt = LltRef::new(sym, &self.l_vals);
        let m = MatMut::from_column_major_slice_mut(rhs, rhs.len(), 1);
        llt.solve_in_place_with_conj(Conj::No, m, Par::Seq, MemStack::new(&mut self.mem));
    }

    /// The tangent at `x` (the springs' and the `tangents`' blocks) assembled and factorised;
    /// why not, when a behaviour has no tangent or the tangent is not positive definite.
    fn refactor(
        &mut self,
        springs: &[&Springs],
        x: &[[f64; 3]],
        tangents: &[(f64, &dyn Behaviour)],
        blocks: &mut [[f64; 6]],
        step: usize,
    ) -> Result<(), String> {
        blocks.iter_mut().for_each(|b| *b = [0.0; 6]);
        if let Some((_, b)) = tangents.iter().find(|(f, b)| !b.add_tangent(x, *f, blocks)) {
            self.factored = false;
            return Err(format!("{} has no tangent stiffness", b.name()));
        }
        self.assemble(springs, x, blocks);
        self.factored = self.factorise().is_ok();
        if !self.factored {
            return Err(format!(
                "the tangent stiffness is not positive definite at Newton step {step}"
            ));
        }
        Ok(())
    }

    /// `K^-1 f` over the free degrees of freedom into `rhs`, with the current factorisation.
    fn step_of(&mut self, f: &[[f64; 3]], rhs: &mut [f64]) {
        for (k, &v) in self.free.iter().enumerate() {
            rhs[3 * k..3 * k + 3].copy_from_slice(&f[v]);
        }
        self.solve_rhs(rhs);
    }

    /// `dx/ds = K^-1 dR/ds` at `x` with the last factorisation (of this shape or an earlier
    /// one of the search), `dR/ds` the loads at the factors `dlf`; `None` without one.
    fn rate(&mut self, prep: &Prepared, x: &[[f64; 3]], dlf: LoadFactors) -> Option<Vec<[f64; 3]>> {
        if !self.factored {
            return None;
        }
        let n = x.len();
        let (mut load, mut tmp) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
        for (factor, group) in prep.load_groups(dlf, |_| true) {
            add_scaled(&group, factor, x, &mut load, &mut tmp);
        }
        let mut rhs = vec![0.0; 3 * self.free.len()];
        self.step_of(&load, &mut rhs);
        if !rhs.iter().all(|v| v.is_finite()) {
            return None;
        }
        let mut v = vec![[0.0; 3]; n];
        for (k, &i) in self.free.iter().enumerate() {
            v[i].copy_from_slice(&rhs[3 * k..3 * k + 3]);
        }
        Some(v)
    }

    /// Sum of the squared free-vertex residuals.
    fn merit(&self, force: &[[f64; 3]]) -> f64 {
        self.free
            .iter()
            .map(|&v| force[v].iter().map(|c| c * c).sum::<f64>())
            .sum()
    }

    fn solve(
        &mut self,
        prep: &Prepared,
        springs: &[&Springs],
        opts: &RelaxOptions,
        lf: LoadFactors,
        start: Option<&[[f64; 3]]>,
    ) -> Result<RelaxResult, RelaxError> {
        let n = prep.net.positions.len();
        let nf = self.free.len();
        let mut x = start.unwrap_or(prep.net.positions).to_vec();
        let (load_scale, scale_note) = prep.load_scale(lf);
        let tol_abs = opts.tolerance * load_scale;
        let tangents = tangent_behaviours(prep, lf);
        let mut force = vec![[0.0; 3]; n];
        let mut trial = vec![[0.0; 3]; n];
        let mut tmp = vec![[0.0; 3]; n];
        let mut blocks = vec![[0.0; 6]; n];
        let mut rhs = vec![0.0; 3 * nf];
        let mut x0 = x.clone();
        let mut history = Vec::new();
        let record = |history: &mut Vec<HistoryEntry>, residual_kn: f64| {
            if opts.record_history {
                history.push(HistoryEntry {
                    residual_kn,
                    kinetic_energy: 0.0,
                });
            }
        };
        prep.total_force(&x, lf, &mut force, &mut tmp);
        let mut residual = if nf == 0 { 0.0 } else { prep.max_free(&force) };
        let mut merit = self.merit(&force);
        let mut converged = nf == 0 || load_scale == 0.0 || residual <= tol_abs;
        if !residual.is_finite() {
            return Err(RelaxError::NonFinite { iteration: 0 });
        }
        let mut iterations = 0;
        let mut hand_over: Option<String> = None;
        let steps = opts.max_iterations.min(MAX_NEWTON_STEPS);
        // The last Newton step was shortened by the line search: its tangent did not model
        // the residual over the step, so a chord step with it is not tried.
        let mut damped = false;
        // The last chord step contracted the residual too slowly to be worth repeating.
        let mut slow = false;
        while !converged && iterations < steps {
            if opts.cancel.requested() {
                return Err(RelaxError::Cancelled {
                    iteration: iterations,
                });
            }
            opts.observe.offer(prep, opts.invert, &x);
            iterations += 1;
            if self.factored && !damped && !slow {
                // A chord step with the last factorisation (of an earlier step, or of the last
                // solve of a rise search): kept when it cuts the residual norm by 30 %, else
                // the tangent is assembled and factorised again here.
                self.step_of(&force, &mut rhs);
                if rhs.iter().all(|v| v.is_finite()) {
                    x0.copy_from_slice(&x);
                    for (k, &v) in self.free.iter().enumerate() {
                        for c in 0..3 {
                            x[v][c] = x0[v][c] + rhs[3 * k + c];
                        }
                    }
                    prep.total_force(&x, lf, &mut trial, &mut tmp);
                    let m = self.merit(&trial);
                    if m.is_finite() && m <= CHORD_DROP * merit {
                        std::mem::swap(&mut force, &mut trial);
                        // the norm's contraction, and the chord steps at that rate to go
                        let rate = (m / merit).sqrt();
                        merit = m;
                        residual = prep.max_free(&force);
                        record(&mut history, residual);
                        converged = residual <= tol_abs;
                        slow = (tol_abs / residual).ln() / rate.ln()
                            > CHORD_STEPS_WORTH_A_FACTORISATION;
                        continue;
                    }
                    x.copy_from_slice(&x0);
                }
            }
            if let Err(why) = self.refactor(springs, &x, &tangents, &mut blocks, iterations) {
                hand_over = Some(why);
                break;
            }
            self.step_of(&force, &mut rhs);
            if !rhs.iter().all(|v| v.is_finite()) {
                hand_over = Some(format!("non-finite Newton step {iterations}"));
                break;
            }
            // Backtracking: the Newton step descends the squared residual (its derivative
            // along the step is -2 |R|^2 with the exact tangent); halve it until it decreases.
            x0.copy_from_slice(&x);
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..=MAX_HALVINGS {
                for (k, &v) in self.free.iter().enumerate() {
                    for c in 0..3 {
                        x[v][c] = x0[v][c] + alpha * rhs[3 * k + c];
                    }
                }
                prep.total_force(&x, lf, &mut force, &mut tmp);
                let m = self.merit(&force);
                if m.is_finite() && m < merit {
                    merit = m;
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            damped = alpha < 1.0;
            slow = false;
            if !accepted {
                x.copy_from_slice(&x0);
                prep.total_force(&x, lf, &mut force, &mut tmp);
                hand_over = Some(format!(
                    "the line search found no decrease of the residual at Newton step {iterations}"
                ));
                break;
            }
            residual = prep.max_free(&force);
            record(&mut history, residual);
            converged = residual <= tol_abs;
        }
        if !converged && hand_over.is_none() && opts.max_iterations > steps {
            hand_over = Some(format!(
                "{steps} Newton steps did not reach the tolerance (relative residual {:.3e})",
                residual / load_scale.max(f64::MIN_POSITIVE)
            ));
        }
        if let Some(why) = hand_over {
            let mut r = dr::run(prep, opts, lf, Some(&x))?;
            r.notes.push(format!(
                "Newton: {why}; dynamic relaxation finished the solve from the last shape"
            ));
            return Ok(r);
        }
        let end = SolveEnd {
            converged,
            iterations,
            residual_kn: residual,
            load_scale_kn: load_scale,
        };
        let notes = scale_note.into_iter().collect();
        Ok(RelaxResult::of_solve(prep, x, lf, end, history, notes))
    }
}

/// Per free vertex (by the free numbering `fidx`), the free vertices above it joined to it by
/// a spring, sorted.
fn neighbours_above(fidx: &[usize], springs: &[&Springs], nf: usize) -> Vec<Vec<usize>> {
    let mut upper: Vec<Vec<usize>> = vec![Vec::new(); nf];
    for s in springs {
        for el in &s.el {
            let (a, b) = (fidx[el.i as usize], fidx[el.j as usize]);
            if a != usize::MAX && b != usize::MAX && a != b {
                upper[a.min(b)].push(a.max(b));
            }
        }
    }
    for u in &mut upper {
        u.sort_unstable();
        u.dedup();
    }
    upper
}

/// The approximate minimum degree order (faer's AMD) of the graph of `upper` (per vertex its
/// neighbours above it): per new position the vertex. Ordering the vertices rather than their
/// unknowns orders a ninth of the entries, to about the same fill (on the Heimberg mesh
/// 116,000 entries of the factor against 119,000).
fn vertex_ordering(upper: &[Vec<usize>]) -> Result<Vec<usize>, RelaxError> {
    let n = upper.len();
    if n == 0 {
        return Ok(Vec::new());
    }
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::new();
    col_ptr.push(0);
    for (a, up) in upper.iter().enumerate() {
        row_idx.push(a);
        row_idx.extend_from_slice(up);
        col_ptr.push(row_idx.len());
    }
    crate::kernels::sparse::amd_order(n, &col_ptr, &row_idx).map_err(RelaxError::Factorization)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::form::relax::{square_net, NodalLoad};

    /// The tangent assembled in the vertex order and factorised without a permutation solves
    /// the system as a dense Gaussian elimination of the same matrix does (to round-off).
    #[test]
    fn the_renumbered_tangent_solves_as_a_dense_elimination() {
        let (mut pos, edges, fixed) = square_net(7);
        let springs = Springs::new(&pos, &edges, &[50.0], 0.8).unwrap();
        for (i, p) in pos.iter_mut().enumerate() {
            if !fixed[i] {
                // off the plane, so every block is full
                p[2] = 0.3 * (i as f64 * 0.7).sin();
                p[0] += 0.1 * (i as f64 * 1.3).cos();
            }
        }
        let load = NodalLoad::uniform(pos.len(), [0.0, 0.0, -1.0]);
        let bs: Vec<&dyn Behaviour> = vec![&springs, &load];
        let net = Network {
            positions: &pos,
            edges: &edges,
            fixed: &fixed,
            behaviours: &bs,
        };
        let prep = Prepared::new(net, &RelaxOptions::default()).unwrap();
        let sp: Vec<&Springs> = vec![&springs];
        let mut t = Tangent::new(&prep, &sp).unwrap();
        // not the identity: the renumbering is exercised
        assert!(t.free.windows(2).any(|w| w[0] > w[1]));
        let blocks = vec![[0.0; 6]; pos.len()];
        t.assemble(&sp, &pos, &blocks);
        assert!(t.factorise().is_ok());
        let dofs = 3 * t.free.len();
        // the dense matrix from the lower triangle, solved by nalgebra's LU
        let mut a = nalgebra::DMatrix::<f64>::zeros(dofs, dofs);
        for (c, cols) in t.col_ptr.windows(2).enumerate() {
            for k in cols[0]..cols[1] {
                let r = t.row_idx[k];
                a[(r, c)] = t.vals[k];
                a[(c, r)] = t.vals[k];
            }
        }
        let b: Vec<f64> = (0..dofs).map(|k| ((k * 7 % 11) as f64) - 5.0).collect();
        let mut x = b.clone();
        t.solve_rhs(&mut x);
        let y = a
            .lu()
            .solve(&nalgebra::DVector::from_vec(b))
            .expect("the tangent is regular");
        let scale = y.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        let gap = x
            .iter()
            .zip(&y)
            .fold(0.0f64, |s, (p, q)| s.max((p - q).abs()));
        // a well-conditioned 108 x 108 system: both solutions agree to round-off
        assert!(
            gap <= 1e-10 * scale,
            "sparse and dense differ by {gap} (scale {scale})"
        );
    }
}
