#![warn(missing_docs)]
//! Triangular solves on faer's supernodal LDLᵀ factor, written out for one right-hand side.
//! faer's own solve dispatches a general matrix product per supernode, whose set-up costs more
//! than the arithmetic on our small supernodes (at level 1, most of a semi-implicit step's solve);
//! here each supernode is a dense unit-lower triangle and a rectangle swept four columns at a
//! time, compiled portable and with AVX2 + FMA (chosen as the element kernel's, [`Kernel`]).
use crate::fem::kernel::{Arith, Kernel, Plain};
use faer::sparse::linalg::cholesky::{SymbolicCholesky, SymbolicCholeskyRaw};

/// One supernode: columns `start..start + ncols` of L, stored column-major with `nrows` rows
/// (the diagonal block, then the rows listed in `pattern[pat..pat + nrows - ncols]`).
#[derive(Debug, Clone, Copy)]
struct Node {
    start: usize,
    ncols: usize,
    nrows: usize,
    val: usize,
    pat: usize,
}

/// The solve order of a supernodal factor (None for a simplicial one, which faer solves).
#[derive(Debug, Clone)]
pub struct SupernodalSolve {
    /// x = P b: `fwd[i]` is the original index of permuted row i; `inv` its inverse.
    fwd: Vec<usize>,
    inv: Vec<usize>,
    nodes: Vec<Node>,
    pattern: Vec<usize>,
    x: Vec<f64>,
    tmp: Vec<f64>,
    kernel: Kernel,
}

impl SupernodalSolve {
    /// The solve order of `symbolic`'s factor; None when it is simplicial.
    pub fn new(symbolic: &SymbolicCholesky<usize>) -> Option<SupernodalSolve> {
        let SymbolicCholeskyRaw::Supernodal(sn) = symbolic.raw() else {
            return None;
        };
        let n = symbolic.nrows();
        let (fwd, inv) = match symbolic.perm() {
            Some(p) => {
                let (f, i) = p.arrays();
                (f.to_vec(), i.to_vec())
            }
            None => ((0..n).collect(), (0..n).collect()),
        };
        let mut nodes = Vec::with_capacity(sn.n_supernodes());
        let mut pattern = Vec::new();
        let mut widest = 0;
        for s in 0..sn.n_supernodes() {
            let sym = sn.supernode(s);
            let ncols = sn.supernode_end()[s] - sn.supernode_begin()[s];
            let pat = pattern.len();
            pattern.extend_from_slice(sym.pattern());
            widest = widest.max(sym.pattern().len());
            nodes.push(Node {
                start: sym.start(),
                ncols,
                nrows: ncols + sym.pattern().len(),
                val: sn.col_ptr_for_val()[s],
                pat,
            });
        }
        // The sweeps index x by these rows without bounds checks.
        assert!(
            pattern.iter().all(|&r| r < n),
            "supernodal pattern row out of range"
        );
        Some(SupernodalSolve {
            fwd,
            inv,
            nodes,
            pattern,
            x: vec![0.0; n],
            tmp: vec![0.0; widest],
            kernel: Kernel::detect(),
        })
    }

    /// The pivots D of the factor with values `l`, in elimination order.
    pub fn pivots<'a>(&'a self, l: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
        self.nodes
            .iter()
            .flat_map(move |nd| (0..nd.ncols).map(move |k| l[nd.val + k * nd.nrows + k]))
    }

    /// Solve L D Lᵀ (P b) = P rhs in place with the factor values `l` (faer's layout).
    pub fn solve(&mut self, l: &[f64], rhs: &mut [f64]) {
        self.solve_with(self.kernel, l, rhs)
    }

    /// [`SupernodalSolve::solve`] with the kernel copy chosen by the caller (tests run both).
    pub fn solve_with(&mut self, kernel: Kernel, l: &[f64], rhs: &mut [f64]) {
        assert_eq!(
            rhs.len(),
            self.x.len(),
            "right-hand side of the wrong dimension"
        );
        for (x, &f) in self.x.iter_mut().zip(&self.fwd) {
            *x = rhs[f];
        }
        #[cfg(target_arch = "x86_64")]
        if kernel == Kernel::Avx2Fma && kernel.available() {
            // SAFETY: the CPU supports AVX2 and FMA (checked just above).
            unsafe { sweep_avx2(&self.nodes, &self.pattern, l, &mut self.x, &mut self.tmp) };
        } else {
            sweep::<Plain>(&self.nodes, &self.pattern, l, &mut self.x, &mut self.tmp);
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = kernel;
            sweep::<Plain>(&self.nodes, &self.pattern, l, &mut self.x, &mut self.tmp);
        }
        for (r, &i) in rhs.iter_mut().zip(&self.inv) {
            *r = self.x[i];
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn sweep_avx2(nodes: &[Node], pattern: &[usize], l: &[f64], x: &mut [f64], tmp: &mut [f64]) {
    sweep::<Avx2>(nodes, pattern, l, x, tmp)
}

/// Forward substitution with L, the diagonal D, back substitution with Lᵀ. `x` is the
/// [`SupernodalSolve`]'s own vector, of the factor's dimension: the pattern rows (checked below it
/// in [`SupernodalSolve::new`]) index it unchecked.
#[inline(always)]
fn sweep<A: Vector>(nodes: &[Node], pattern: &[usize], l: &[f64], x: &mut [f64], tmp: &mut [f64]) {
    for nd in nodes {
        let (c, m, p) = (nd.ncols, nd.nrows, nd.nrows - nd.ncols);
        let ls = &l[nd.val..nd.val + m * c];
        let top = &mut x[nd.start..nd.start + c];
        // Unit lower triangle of the diagonal block.
        for k in 0..c {
            let (done, rest) = top.split_at_mut(k + 1);
            let xk = done[k];
            for (t, l) in rest.iter_mut().zip(&ls[k * m + k + 1..k * m + c]) {
                *t = A::fma(-l, xk, *t);
            }
        }
        if p == 0 {
            continue;
        }
        // tmp = L_bottom · x_top, four columns per pass over tmp.
        let t = &mut tmp[..p];
        t.iter_mut().for_each(|v| *v = 0.0);
        let mut k = 0;
        while k + 4 <= c {
            let (x0, x1, x2, x3) = (top[k], top[k + 1], top[k + 2], top[k + 3]);
            let c0 = &ls[k * m + c..(k + 1) * m];
            let c1 = &ls[(k + 1) * m + c..(k + 2) * m];
            let c2 = &ls[(k + 2) * m + c..(k + 3) * m];
            let c3 = &ls[(k + 3) * m + c..(k + 4) * m];
            for i in 0..p {
                let s = A::fma(c0[i], x0, A::fma(c1[i], x1, t[i]));
                t[i] = A::fma(c2[i], x2, A::fma(c3[i], x3, s));
            }
            k += 4;
        }
        while k < c {
            let xk = top[k];
            let ck = &ls[k * m + c..(k + 1) * m];
            for i in 0..p {
                t[i] = A::fma(ck[i], xk, t[i]);
            }
            k += 1;
        }
        for (v, &r) in t.iter().zip(&pattern[nd.pat..nd.pat + p]) {
            // SAFETY: every pattern row is below n = x.len() (checked in `new`).
            unsafe { *x.get_unchecked_mut(r) -= v };
        }
    }
    for nd in nodes {
        let m = nd.nrows;
        for k in 0..nd.ncols {
            x[nd.start + k] /= l[nd.val + k * m + k];
        }
    }
    for nd in nodes.iter().rev() {
        let (c, m, p) = (nd.ncols, nd.nrows, nd.nrows - nd.ncols);
        let ls = &l[nd.val..nd.val + m * c];
        if p > 0 {
            let t = &mut tmp[..p];
            for (v, &r) in t.iter_mut().zip(&pattern[nd.pat..nd.pat + p]) {
                // SAFETY: as in the forward scatter.
                *v = unsafe { *x.get_unchecked(r) };
            }
            let top = &mut x[nd.start..nd.start + c];
            let mut k = 0;
            while k + 4 <= c {
                let col = |j: usize| &ls[(k + j) * m + c..(k + j + 1) * m];
                let d = A::dot4([col(0), col(1), col(2), col(3)], t);
                for (j, dj) in d.iter().enumerate() {
                    top[k + j] -= dj;
                }
                k += 4;
            }
            while k < c {
                top[k] -= A::dot(&ls[k * m + c..(k + 1) * m], t);
                k += 1;
            }
        }
        let top = &mut x[nd.start..nd.start + c];
        // Unit upper triangle (the diagonal block's Lᵀ), last column first.
        for k in (0..c).rev() {
            let s = A::dot(&ls[k * m + k + 1..k * m + c], &top[k + 1..]);
            top[k] -= s;
        }
    }
}

/// The sweep's arithmetic: multiply–add and the dot products of the backward substitution.
trait Vector: Arith {
    fn dot(a: &[f64], b: &[f64]) -> f64;
    fn dot4(cols: [&[f64]; 4], t: &[f64]) -> [f64; 4];
}

impl Vector for Plain {
    #[inline(always)]
    fn dot(a: &[f64], b: &[f64]) -> f64 {
        dot_lanes::<Plain>(a, b)
    }
    #[inline(always)]
    fn dot4(cols: [&[f64]; 4], t: &[f64]) -> [f64; 4] {
        dot4_lanes::<Plain>(cols, t)
    }
}

/// AVX2 + FMA: only instantiated inside [`sweep_avx2`], which runs after the CPU check.
struct Avx2;
impl Arith for Avx2 {
    #[inline(always)]
    fn fma(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}
#[cfg(target_arch = "x86_64")]
impl Vector for Avx2 {
    #[inline(always)]
    fn dot(a: &[f64], b: &[f64]) -> f64 {
        // SAFETY: `Avx2` is only used by `sweep_avx2`, called after the AVX2 + FMA check.
        unsafe { avx2::dot(a, b) }
    }
    #[inline(always)]
    fn dot4(cols: [&[f64]; 4], t: &[f64]) -> [f64; 4] {
        // SAFETY: as for `dot`.
        unsafe { avx2::dot4(cols, t) }
    }
}

/// Explicit 256-bit dot products: the compiler's own vectorisation of [`dot_lanes`] used
/// 128-bit lanes and shuffles, several times the work of the 256-bit form.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::*;

    #[target_feature(enable = "avx2,fma")]
    fn hsum(v: __m256d) -> f64 {
        let s = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
        _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)))
    }

    /// a · b over the shorter length.
    #[target_feature(enable = "avx2,fma")]
    pub fn dot(a: &[f64], b: &[f64]) -> f64 {
        let n = a.len().min(b.len());
        let (pa, pb) = (a.as_ptr(), b.as_ptr());
        let (mut s0, mut s1) = (_mm256_setzero_pd(), _mm256_setzero_pd());
        let mut i = 0;
        // SAFETY: every load reads four elements below n.
        unsafe {
            while i + 8 <= n {
                s0 = _mm256_fmadd_pd(_mm256_loadu_pd(pa.add(i)), _mm256_loadu_pd(pb.add(i)), s0);
                s1 = _mm256_fmadd_pd(
                    _mm256_loadu_pd(pa.add(i + 4)),
                    _mm256_loadu_pd(pb.add(i + 4)),
                    s1,
                );
                i += 8;
            }
            if i + 4 <= n {
                s0 = _mm256_fmadd_pd(_mm256_loadu_pd(pa.add(i)), _mm256_loadu_pd(pb.add(i)), s0);
                i += 4;
            }
        }
        let mut tail = 0.0;
        for (x, y) in a[i..n].iter().zip(&b[i..n]) {
            tail = x.mul_add(*y, tail);
        }
        hsum(_mm256_add_pd(s0, s1)) + tail
    }

    /// Each column's dot product with t (the columns at least as long as t).
    #[target_feature(enable = "avx2,fma")]
    pub fn dot4(cols: [&[f64]; 4], t: &[f64]) -> [f64; 4] {
        let n = t.len();
        let cols = cols.map(|c| &c[..n]);
        let mut acc = [_mm256_setzero_pd(); 4];
        let mut i = 0;
        // SAFETY: every load reads four elements below n of slices of length n.
        unsafe {
            while i + 4 <= n {
                let tv = _mm256_loadu_pd(t.as_ptr().add(i));
                for j in 0..4 {
                    acc[j] = _mm256_fmadd_pd(_mm256_loadu_pd(cols[j].as_ptr().add(i)), tv, acc[j]);
                }
                i += 4;
            }
        }
        let mut out = [0.0; 4];
        for j in 0..4 {
            let mut tail = 0.0;
            for (x, y) in cols[j][i..].iter().zip(&t[i..]) {
                tail = x.mul_add(*y, tail);
            }
            out[j] = hsum(acc[j]) + tail;
        }
        out
    }
}

/// a · b in four independent chains (vectorisable; the order differs from a plain sum only at
/// round-off).
#[inline(always)]
fn dot_lanes<A: Arith>(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ac, bc) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ar, br) = (ac.remainder(), bc.remainder());
    for (x, y) in ac.zip(bc) {
        for l in 0..4 {
            acc[l] = A::fma(x[l], y[l], acc[l]);
        }
    }
    let mut tail = 0.0;
    for (x, y) in ar.iter().zip(br) {
        tail = A::fma(*x, *y, tail);
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Four dot products of the columns `cols` with one vector `t` (equal lengths), sharing its
/// loads; each as [`dot_lanes`].
#[inline(always)]
fn dot4_lanes<A: Arith>(cols: [&[f64]; 4], t: &[f64]) -> [f64; 4] {
    let mut acc = [[0.0; 4]; 4];
    let n4 = t.len() / 4 * 4;
    for (i, y) in t[..n4].chunks_exact(4).enumerate() {
        for (j, col) in cols.iter().enumerate() {
            let x = &col[4 * i..4 * i + 4];
            for l in 0..4 {
                acc[j][l] = A::fma(x[l], y[l], acc[j][l]);
            }
        }
    }
    let mut out = [0.0; 4];
    for (j, col) in cols.iter().enumerate() {
        let mut tail = 0.0;
        for (x, y) in col[n4..].iter().zip(&t[n4..]) {
            tail = A::fma(*x, *y, tail);
        }
        out[j] = (acc[j][0] + acc[j][1]) + (acc[j][2] + acc[j][3]) + tail;
    }
    out
}
