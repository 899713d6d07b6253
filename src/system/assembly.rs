#![warn(missing_docs)]
//! Sparse assembly: effects declare the point pairs they touch once; each evaluation they write
//! 3×3 blocks into fixed slots, and a precomputed scatter maps the blocks through ∂x/∂q into the
//! upper triangle of a CSC matrix whose pattern never changes (faer reuses its symbolic
//! factorisation). Two value arrays are kept: FEM stiffness K_F (Rayleigh β applies, thesis
//! Eq. 2.10) and the rest.
use super::points::{Col, Points, JAW_COMP};
use crate::fem::kernel::{Arith, Fused, Kernel, Plain};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;

/// Where an effect's 3×3 block for the ordered pair (p, q) goes.
#[derive(Debug, Clone, Copy)]
pub struct SlotRef {
    /// Index of the block slot.
    pub idx: u32,
    /// Whether the block is stored transposed (the pair was declared as (q, p)).
    pub transpose: bool,
}

/// Collects the block pattern while effects declare themselves.
#[derive(Debug, Default)]
pub struct PatternBuilder {
    pairs: Vec<(u32, u32)>,
    index: HashMap<(u32, u32), u32>,
    dof_pairs: Vec<(usize, usize)>,
    dof_index: HashMap<(usize, usize), usize>,
    /// Per pair / coordinate pair: which stiffness classes write it (bit 0 K_F, bit 1 the rest).
    pair_class: Vec<u8>,
    dof_class: Vec<u8>,
    class_bit: u8,
}

impl PatternBuilder {
    /// The stiffness class of the slots declared next (as [`Assembly::set_fem`]): each class
    /// clears and maps only its own slots, so an effect must declare under the class it
    /// evaluates in ([`crate::system::System::new`] sets it from `EffectKind::is_fem`).
    pub fn set_fem(&mut self, fem: bool) {
        self.class_bit = if fem { 1 } else { 2 };
    }

    fn class_bit(&self) -> u8 {
        // Undeclared class: both (safe for builders that never call `set_fem`).
        if self.class_bit == 0 {
            3
        } else {
            self.class_bit
        }
    }

    /// Slot for the block coupling points p and q (either order).
    pub fn slot(&mut self, p: usize, q: usize) -> SlotRef {
        let (a, b, transpose) = if p <= q { (p, q, false) } else { (q, p, true) };
        let key = (a as u32, b as u32);
        let n = self.pairs.len() as u32;
        let idx = *self.index.entry(key).or_insert_with(|| {
            self.pairs.push(key);
            n
        });
        let bit = self.class_bit();
        if idx as usize == self.pair_class.len() {
            self.pair_class.push(0);
        }
        self.pair_class[idx as usize] |= bit;
        SlotRef { idx, transpose }
    }
    /// Slot for a scalar coupling of generalized coordinates r and c (symmetric).
    pub fn dof_slot(&mut self, r: usize, c: usize) -> usize {
        let key = (r.min(c), r.max(c));
        let n = self.dof_pairs.len();
        let idx = *self.dof_index.entry(key).or_insert_with(|| {
            self.dof_pairs.push(key);
            n
        });
        let bit = self.class_bit();
        if idx == self.dof_class.len() {
            self.dof_class.push(0);
        }
        self.dof_class[idx] |= bit;
        idx
    }
}

/// Buffers an effect writes into during one evaluation.
#[derive(Debug)]
pub struct Assembly {
    /// Force on each point (N).
    pub force: Vec<Vector3<f64>>,
    /// Generalized force on each extra coordinate (N, or N·m for the jaw angle).
    pub dof_force: Vec<f64>,
    /// Potential energy accumulated (J).
    pub energy: f64,
    /// Whether stiffness blocks are wanted in this evaluation.
    pub want_stiffness: bool,
    blocks: [Vec<Matrix3<f64>>; 2],
    dof_blocks: [Vec<f64>; 2],
    class: usize,
}

impl Assembly {
    /// Adds force `f` (N) on point `p`.
    #[inline]
    pub fn add_force(&mut self, p: usize, f: Vector3<f64>) {
        self.force[p] += f;
    }
    /// Adds the 3×3 stiffness block `k` (N/m) into slot `s`, transposed if the slot says so.
    #[inline]
    pub fn add_block(&mut self, s: SlotRef, k: &Matrix3<f64>) {
        let b = &mut self.blocks[self.class][s.idx as usize];
        if s.transpose {
            *b += k.transpose();
        } else {
            *b += k;
        }
    }
    /// Adds generalized force `f` on extra coordinate `d`.
    #[inline]
    pub fn add_dof_force(&mut self, d: usize, f: f64) {
        self.dof_force[d] += f;
    }
    /// Adds stiffness `k` into coordinate-pair slot `slot`.
    #[inline]
    pub fn add_dof_block(&mut self, slot: usize, k: f64) {
        self.dof_blocks[self.class][slot] += k;
    }
    /// Route following stiffness blocks to K_F (true) or to the other stiffness (false).
    pub fn set_fem(&mut self, fem: bool) {
        self.class = if fem { 0 } else { 1 };
    }
    fn clear(&mut self, want_stiffness: bool) {
        self.force.iter_mut().for_each(|f| *f = Vector3::zeros());
        self.dof_force.iter_mut().for_each(|f| *f = 0.0);
        self.energy = 0.0;
        self.want_stiffness = want_stiffness;
    }
}

/// One scalar of the scatter: block entry (ca, cb) of a slot through the Jacobian columns of
/// its two points into CSC position `csc` (×2 where a block and its transpose land on the
/// same entry).
#[derive(Debug, Clone, Copy)]
struct Op {
    slot: u32,
    ca: u8,
    cb: u8,
    pa: u32,
    pb: u32,
    csc: u32,
    mult: f64,
}

/// An [`Op`] between plain coordinates (no jaw tangent): entry `lin` (column-major) of
/// block `slot` times `mult` into `csc`.
#[derive(Debug, Clone, Copy)]
struct PlainOp {
    slot: u32,
    lin: u32,
    csc: u32,
    mult: f64,
}

/// Per stiffness class: the slots it writes (cleared each evaluation), its scatter split into
/// plain and jaw operations, and its coordinate-pair slots with their CSC positions.
#[derive(Debug, Default)]
struct ClassProgram {
    slots: Vec<u32>,
    plain: Vec<PlainOp>,
    jaw: Vec<Op>,
    dof: Vec<(usize, usize)>,
}

/// The fixed CSC pattern (upper triangle incl. the full diagonal) and the scatter program.
#[derive(Debug)]
pub struct Pattern {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    classes: [ClassProgram; 2],
    diag: Vec<usize>,
    jaw_points: Vec<usize>,
    point_cols: Vec<Vec<Col>>,
    n_slots: usize,
    n_dof_slots: usize,
}

impl Pattern {
    /// The pattern and scatter program of the blocks `pb` collected, for `points`' coordinates.
    pub fn build(pb: PatternBuilder, points: &Points) -> Pattern {
        let n = points.layout.n_dofs;
        let point_cols: Vec<Vec<Col>> = (0..points.len()).map(|p| points.cols(p)).collect();
        let mut entries: Vec<(usize, usize)> = (0..n).map(|d| (d, d)).collect();
        let mut raw_ops = Vec::new();
        for (s, &(p, q)) in pb.pairs.iter().enumerate() {
            let (p, q) = (p as usize, q as usize);
            for a in &point_cols[p] {
                for b in &point_cols[q] {
                    let (r, c) = (a.dof, b.dof);
                    if p == q && r > c {
                        continue;
                    }
                    let mult = if p != q && r == c { 2.0 } else { 1.0 };
                    entries.push((r.min(c), r.max(c)));
                    raw_ops.push((s, a.comp, b.comp, p, q, (r.min(c), r.max(c)), mult));
                }
            }
        }
        for &(r, c) in &pb.dof_pairs {
            entries.push((r, c));
        }
        // Column-major order: sort by (col, row).
        entries.sort_by_key(|&(r, c)| (c, r));
        entries.dedup();
        let mut col_ptr = vec![0usize; n + 1];
        let mut row_idx = Vec::with_capacity(entries.len());
        let mut pos = HashMap::with_capacity(entries.len());
        for (k, &(r, c)) in entries.iter().enumerate() {
            col_ptr[c + 1] += 1;
            row_idx.push(r);
            pos.insert((r, c), k);
        }
        for c in 0..n {
            col_ptr[c + 1] += col_ptr[c];
        }
        let ops: Vec<Op> = raw_ops
            .into_iter()
            .map(|(s, ca, cb, p, q, rc, mult)| Op {
                slot: s as u32,
                ca,
                cb,
                pa: p as u32,
                pb: q as u32,
                csc: pos[&rc] as u32,
                mult,
            })
            .collect();
        let dof_ops: Vec<usize> = pb.dof_pairs.iter().map(|rc| pos[rc]).collect();
        let classes = [1u8, 2u8].map(|bit| {
            let used = |s: u32| pb.pair_class[s as usize] & bit != 0;
            let plain = |o: &Op| o.ca != JAW_COMP && o.cb != JAW_COMP;
            ClassProgram {
                slots: (0..pb.pairs.len() as u32).filter(|&s| used(s)).collect(),
                plain: ops
                    .iter()
                    .filter(|o| used(o.slot) && plain(o))
                    .map(|o| PlainOp {
                        slot: o.slot,
                        lin: o.cb as u32 * 3 + o.ca as u32,
                        csc: o.csc,
                        mult: o.mult,
                    })
                    .collect(),
                jaw: ops
                    .iter()
                    .filter(|o| used(o.slot) && !plain(o))
                    .copied()
                    .collect(),
                dof: (0..dof_ops.len())
                    .filter(|&s| pb.dof_class[s] & bit != 0)
                    .map(|s| (s, dof_ops[s]))
                    .collect(),
            }
        });
        let diag = (0..n).map(|d| pos[&(d, d)]).collect();
        let jaw_points = (0..points.len())
            .filter(|&p| point_cols[p].iter().any(|c| c.comp == JAW_COMP))
            .collect();
        Pattern {
            n,
            col_ptr,
            row_idx,
            classes,
            diag,
            jaw_points,
            point_cols,
            n_slots: pb.pairs.len(),
            n_dof_slots: pb.dof_pairs.len(),
        }
    }

    /// Number of generalized coordinates (the matrix order).
    pub fn n(&self) -> usize {
        self.n
    }
    /// CSC column starts (n + 1 of them).
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }
    /// CSC row indices of the stored entries (upper triangle with the full diagonal).
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }
    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }
    /// CSC position of the diagonal entry of coordinate d.
    pub fn diag_index(&self, d: usize) -> usize {
        self.diag[d]
    }

    /// Empty evaluation buffers for `n_points` points and `n_dofs` extra coordinates.
    pub fn new_assembly(&self, n_points: usize, n_dofs: usize) -> Assembly {
        Assembly {
            force: vec![Vector3::zeros(); n_points],
            dof_force: vec![0.0; n_dofs],
            energy: 0.0,
            want_stiffness: false,
            blocks: [
                vec![Matrix3::zeros(); self.n_slots],
                vec![Matrix3::zeros(); self.n_slots],
            ],
            dof_blocks: [vec![0.0; self.n_dof_slots], vec![0.0; self.n_dof_slots]],
            class: 1,
        }
    }

    /// Clears `asm` for an evaluation (stiffness blocks too when `want_stiffness`).
    pub fn begin(&self, asm: &mut Assembly, want_stiffness: bool) {
        asm.clear(want_stiffness);
        asm.class = 1;
        if want_stiffness {
            for (c, prog) in self.classes.iter().enumerate() {
                for &s in &prog.slots {
                    asm.blocks[c][s as usize] = Matrix3::zeros();
                }
                for &(s, _) in &prog.dof {
                    asm.dof_blocks[c][s] = 0.0;
                }
            }
        }
    }

    /// Generalized force Q = Σ_p (∂x_p/∂q)ᵀ f_p + direct coordinate forces.
    pub fn map_forces(&self, asm: &Assembly, x: &[Vector3<f64>], points: &Points, out: &mut [f64]) {
        out.copy_from_slice(&asm.dof_force);
        for (p, cols) in self.point_cols.iter().enumerate() {
            let f = asm.force[p];
            for c in cols {
                out[c.dof] += if c.comp == JAW_COMP {
                    points.hinge.tangent(&x[p]).dot(&f)
                } else {
                    f[c.comp as usize]
                };
            }
        }
    }

    /// Stiffness values (K = −∂Q/∂q) into `kf` (FEM) and `ko` (others, incl. the hinge's
    /// geometric term f·∂²x/∂θ² of every jaw point).
    pub fn map_stiffness(
        &self,
        asm: &Assembly,
        x: &[Vector3<f64>],
        points: &Points,
        kf: &mut [f64],
        ko: &mut [f64],
    ) {
        kf.iter_mut().for_each(|v| *v = 0.0);
        ko.iter_mut().for_each(|v| *v = 0.0);
        let jvec = |p: u32, comp: u8| -> Vector3<f64> {
            if comp == JAW_COMP {
                points.hinge.tangent(&x[p as usize])
            } else {
                let mut e = Vector3::zeros();
                e[comp as usize] = 1.0;
                e
            }
        };
        for (class, out) in [(0usize, &mut *kf), (1usize, &mut *ko)] {
            let blocks = &asm.blocks[class];
            let prog = &self.classes[class];
            for op in &prog.plain {
                out[op.csc as usize] += op.mult * blocks[op.slot as usize][op.lin as usize];
            }
            for op in &prog.jaw {
                let b = &blocks[op.slot as usize];
                let v = jvec(op.pa, op.ca).dot(&(b * jvec(op.pb, op.cb)));
                out[op.csc as usize] += op.mult * v;
            }
            for &(s, k) in &prog.dof {
                out[k] += asm.dof_blocks[class][s];
            }
        }
        if let Some(j) = points.layout.jaw {
            let d = self.diag[j];
            for &p in &self.jaw_points {
                ko[d] -= asm.force[p].dot(&points.hinge.curvature(&x[p]));
            }
        }
    }
}

/// y = A x for a symmetric matrix stored as its upper triangle in CSC (rows ascending within a
/// column, as [`Pattern`] builds them). Each off-diagonal entry is read once for both of its
/// products, the column's own row sum is kept in two registers (two dependency chains), and
/// the diagonal (the column's last entry when present) is taken out of the loop. Runs the
/// AVX2 + FMA copy when the CPU has it ([`Kernel::detect`]).
pub fn sym_upper_matvec(
    n: usize,
    col_ptr: &[usize],
    row_idx: &[usize],
    vals: &[f64],
    x: &[f64],
    y: &mut [f64],
) {
    sym_upper_matvec_with(Kernel::detect(), n, col_ptr, row_idx, vals, x, y)
}

/// [`sym_upper_matvec`] with the kernel copy chosen by the caller (tests run both).
pub fn sym_upper_matvec_with(
    kernel: Kernel,
    n: usize,
    col_ptr: &[usize],
    row_idx: &[usize],
    vals: &[f64],
    x: &[f64],
    y: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    if kernel == Kernel::Avx2Fma && kernel.available() {
        // SAFETY: the CPU supports AVX2 and FMA (checked just above).
        return unsafe { matvec_avx2(n, col_ptr, row_idx, vals, x, y) };
    }
    let _ = kernel;
    matvec_body::<Plain>(n, col_ptr, row_idx, vals, x, y)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn matvec_avx2(
    n: usize,
    col_ptr: &[usize],
    row_idx: &[usize],
    vals: &[f64],
    x: &[f64],
    y: &mut [f64],
) {
    matvec_body::<Fused>(n, col_ptr, row_idx, vals, x, y)
}

#[inline(always)]
fn matvec_body<A: Arith>(
    n: usize,
    col_ptr: &[usize],
    row_idx: &[usize],
    vals: &[f64],
    x: &[f64],
    y: &mut [f64],
) {
    let (x, y) = (&x[..n], &mut y[..n]);
    y.iter_mut().for_each(|v| *v = 0.0);
    for c in 0..n {
        let (lo, hi) = (col_ptr[c], col_ptr[c + 1]);
        if lo == hi {
            continue;
        }
        let (rows, vs) = (&row_idx[lo..hi], &vals[lo..hi]);
        let xc = x[c];
        let last = rows.len() - 1;
        let (off, diag) = if rows[last] == c {
            (last, vs[last] * xc)
        } else {
            (rows.len(), 0.0)
        };
        let (mut acc0, mut acc1) = (diag, 0.0);
        let (rows, vs) = (&rows[..off], &vs[..off]);
        let pairs = off / 2;
        for k in 0..pairs {
            let (r0, r1) = (rows[2 * k], rows[2 * k + 1]);
            let (a0, a1) = (vs[2 * k], vs[2 * k + 1]);
            y[r0] = A::fma(a0, xc, y[r0]);
            y[r1] = A::fma(a1, xc, y[r1]);
            acc0 = A::fma(a0, x[r0], acc0);
            acc1 = A::fma(a1, x[r1], acc1);
        }
        if off % 2 == 1 {
            let (r, a) = (rows[off - 1], vs[off - 1]);
            y[r] = A::fma(a, xc, y[r]);
            acc0 = A::fma(a, x[r], acc0);
        }
        y[c] += acc0 + acc1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the dense product, on a pattern with an empty column, a column without its
    /// diagonal and a dense block (sizes and values arbitrary).
    #[test]
    fn sym_upper_matvec_matches_the_dense_product() {
        let n = 7;
        let mut dense = vec![vec![0.0; n]; n];
        let (mut col_ptr, mut row_idx, mut vals) = (vec![0], Vec::new(), Vec::new());
        for c in 0..n {
            for r in 0..=c {
                let keep = c != 2 && !(c == 4 && r == 4) && (r + 2 * c) % 3 != 1
                    || r == c && c != 2 && c != 4;
                if keep {
                    let v = ((r * 7 + c * 3) as f64 * 0.37).sin();
                    dense[r][c] = v;
                    dense[c][r] = v;
                    row_idx.push(r);
                    vals.push(v);
                }
            }
            col_ptr.push(row_idx.len());
        }
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 1.1).cos()).collect();
        for kernel in [Kernel::Portable, Kernel::Avx2Fma] {
            if !kernel.available() {
                continue;
            }
            let mut y = vec![1.0; n];
            sym_upper_matvec_with(kernel, n, &col_ptr, &row_idx, &vals, &x, &mut y);
            for i in 0..n {
                let want: f64 = (0..n).map(|j| dense[i][j] * x[j]).sum();
                assert!(
                    (y[i] - want).abs() < 1e-14,
                    "{kernel:?} row {i}: {} vs {want}",
                    y[i]
                );
            }
        }
        assert!(col_ptr[3] == col_ptr[2] && !row_idx[col_ptr[4]..col_ptr[5]].contains(&4));
    }
}
