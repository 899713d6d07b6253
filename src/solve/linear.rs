#![warn(missing_docs)]
//! Sparse symmetric direct solves with faer: the pattern is analysed once (AMD ordering, symbolic
//! Cholesky), each Newton iteration refills the values and refactors numerically. LDLᵀ with
//! dynamic regularisation: a pivot that is not positive is reported, so the caller can shift the
//! matrix and keep a descent direction.
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LdltRef, SymbolicCholesky};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

use super::supernodal::SupernodalSolve;

/// n zeros whose pages are already mapped: `vec![0.0; n]` gets lazily mapped zero pages from
/// the allocator, and their first writes (one page fault per page) would land in the first
/// solve instead of in set-up.
pub fn zeros_mapped(n: usize) -> Vec<f64> {
    let mut v = vec![0.0; n];
    for page in v.chunks_mut(512) {
        page[0] = std::hint::black_box(0.0);
    }
    v
}

/// Sparse symmetric LDLᵀ solver (faer) for one fixed pattern: analysed once, refactored
/// numerically per matrix.
pub struct SymSolver {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    symbolic: SymbolicCholesky<usize>,
    l_vals: Vec<f64>,
    buf: MemBuffer,
    signs: Vec<i8>,
    /// The supernodal factor's own triangular solves (None: simplicial, faer solves).
    sweep: Option<SupernodalSolve>,
    factored: bool,
    /// The value faer gives a pivot it had to correct in the last factorisation.
    delta: f64,
    /// Numeric factorisations done so far.
    pub factorizations: u64,
}

impl SymSolver {
    /// Analyse the upper-triangular CSC pattern once.
    pub fn new(n: usize, col_ptr: &[usize], row_idx: &[usize]) -> SymSolver {
        let sym = SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx);
        let symbolic =
            factorize_symbolic_cholesky(sym, Side::Upper, Default::default(), Default::default())
                .expect("symbolic Cholesky of a valid pattern");
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_ldlt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let l_vals = zeros_mapped(symbolic.len_val());
        let sweep = SupernodalSolve::new(&symbolic);
        SymSolver {
            sweep,
            n,
            col_ptr: col_ptr.to_vec(),
            row_idx: row_idx.to_vec(),
            symbolic,
            l_vals,
            buf: MemBuffer::new(req),
            signs: vec![1; n],
            factored: false,
            delta: 0.0,
            factorizations: 0,
        }
    }

    /// Numeric LDLᵀ of the matrix with these values. Pivots that are not positive are replaced
    /// by a small positive value (the caller checks the step is a descent direction).
    pub fn factor(&mut self, vals: &[f64]) -> bool {
        let sym = SymbolicSparseColMatRef::new_checked(
            self.n,
            self.n,
            &self.col_ptr,
            None,
            &self.row_idx,
        );
        let a = SparseColMatRef::new(sym, vals);
        let max_diag = vals.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
        let reg = LdltRegularization {
            dynamic_regularization_signs: Some(&self.signs),
            dynamic_regularization_delta: max_diag * 1e-8,
            dynamic_regularization_epsilon: max_diag * 1e-13,
        };
        self.factorizations += 1;
        self.delta = reg.dynamic_regularization_delta;
        let stack = MemStack::new(&mut self.buf);
        let res = self.symbolic.factorize_numeric_ldlt(
            &mut self.l_vals,
            a,
            Side::Upper,
            reg,
            Par::Seq,
            stack,
            Default::default(),
        );
        self.factored = true;
        res.is_ok()
    }

    /// Stored values of the factor (a measure of fill-in).
    pub fn factor_len(&self) -> usize {
        self.symbolic.len_val()
    }

    /// The numeric factor's values, to be restored later by [`SymSolver::load_factor`] (a copy
    /// is far cheaper than a factorisation).
    pub fn factor_values(&self) -> Option<&[f64]> {
        self.factored.then_some(&self.l_vals[..])
    }

    /// Make a factor saved by [`SymSolver::factor_values`] (same pattern) the current one.
    pub fn load_factor(&mut self, vals: &[f64]) {
        self.l_vals.copy_from_slice(vals);
        self.factored = true;
    }

    /// Solve in place with the last factorisation.
    pub fn solve(&mut self, rhs: &mut [f64]) {
        assert!(self.factored, "solve before factor");
        match self.sweep.as_mut() {
            Some(sweep) => sweep.solve(&self.l_vals, rhs),
            None => self.solve_faer(rhs),
        }
    }

    /// Whether the last factorisation is exactly of the matrix given (no pivot was corrected
    /// by faer's dynamic regularisation); None when that cannot be read (a simplicial factor).
    pub fn exact(&self) -> Option<bool> {
        let sweep = self.sweep.as_ref()?;
        Some(self.factored && sweep.pivots(&self.l_vals).all(|d| d.abs() > self.delta))
    }

    /// Whether the factor is supernodal (solved by [`SupernodalSolve`]).
    pub fn is_supernodal(&self) -> bool {
        self.sweep.is_some()
    }

    /// Solve in place with faer's own triangular solves (the reference for [`SupernodalSolve`]).
    pub fn solve_faer(&mut self, rhs: &mut [f64]) {
        assert!(self.factored, "solve before factor");
        let ldlt = LdltRef::<usize, f64>::new(&self.symbolic, &self.l_vals);
        let stack = MemStack::new(&mut self.buf);
        let m = MatMut::from_column_major_slice_mut(rhs, self.n, 1);
        ldlt.solve_in_place_with_conj(Conj::No, m, Par::Seq, stack);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::kernel::Kernel;

    /// A hex-mesh-like SPD matrix (6×6×6 nodes, 3 unknowns each, every node coupled to its 26
    /// neighbours, diagonally dominant): faer factors it supernodally, as the tongue's tangent.
    /// Both copies of the supernodal sweep against faer's solve.
    #[test]
    fn supernodal_sweep_matches_faers_solve() {
        let g: usize = 6;
        let n = 3 * g * g * g;
        let node = |d: usize| d / 3;
        let ijk = |v: usize| (v % g, (v / g) % g, v / (g * g));
        let near = |a: usize, b: usize| {
            let ((i, j, k), (p, q, r)) = (ijk(a), ijk(b));
            i.abs_diff(p) <= 1 && j.abs_diff(q) <= 1 && k.abs_diff(r) <= 1
        };
        let (mut col_ptr, mut row_idx, mut vals) = (vec![0], Vec::new(), Vec::new());
        for c in 0..n {
            for r in 0..=c {
                if r == c {
                    row_idx.push(r);
                    vals.push(90.0 + (c % 7) as f64);
                } else if near(node(r), node(c)) {
                    row_idx.push(r);
                    vals.push(((r * 31 + c * 17) as f64 * 0.13).sin());
                }
            }
            col_ptr.push(row_idx.len());
        }
        let mut lin = SymSolver::new(n, &col_ptr, &row_idx);
        assert!(
            lin.is_supernodal(),
            "the test matrix should be factored supernodally"
        );
        assert!(lin.factor(&vals));
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).cos()).collect();
        let mut want = b.clone();
        lin.solve_faer(&mut want);
        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for kernel in [Kernel::Portable, Kernel::Avx2Fma] {
            if !kernel.available() {
                continue;
            }
            let mut got = b.clone();
            lin.sweep
                .as_mut()
                .unwrap()
                .solve_with(kernel, &lin.l_vals, &mut got);
            let err = got
                .iter()
                .zip(&want)
                .fold(0.0f64, |m, (g, w)| m.max((g - w).abs()));
            assert!(
                err <= 1e-13 * scale,
                "{kernel:?}: largest difference {err:e}"
            );
        }
    }
}
