//! Sparse assembly: effects declare the point pairs they touch once; each evaluation they write
//! 3×3 blocks into fixed slots, and a precomputed scatter maps the blocks through ∂x/∂q into the
//! upper triangle of a CSC matrix whose pattern never changes (faer reuses its symbolic
//! factorisation). Two value arrays are kept: FEM stiffness K_F (Rayleigh β applies, thesis
//! Eq. 2.10) and the rest.
use super::points::{Col, Points, JAW_COMP};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;

/// Where an effect's 3×3 block for the ordered pair (p, q) goes.
#[derive(Debug, Clone, Copy)]
pub struct SlotRef {
    pub idx: u32,
    pub transpose: bool,
}

/// Collects the block pattern while effects declare themselves.
#[derive(Debug, Default)]
pub struct PatternBuilder {
    pairs: Vec<(u32, u32)>,
    index: HashMap<(u32, u32), u32>,
    dof_pairs: Vec<(usize, usize)>,
    dof_index: HashMap<(usize, usize), usize>,
}

impl PatternBuilder {
    /// Slot for the block coupling points p and q (either order).
    pub fn slot(&mut self, p: usize, q: usize) -> SlotRef {
        let (a, b, transpose) = if p <= q { (p, q, false) } else { (q, p, true) };
        let key = (a as u32, b as u32);
        let n = self.pairs.len() as u32;
        let idx = *self.index.entry(key).or_insert_with(|| {
            self.pairs.push(key);
            n
        });
        SlotRef { idx, transpose }
    }
    /// Slot for a scalar coupling of generalized coordinates r and c (symmetric).
    pub fn dof_slot(&mut self, r: usize, c: usize) -> usize {
        let key = (r.min(c), r.max(c));
        let n = self.dof_pairs.len();
        *self.dof_index.entry(key).or_insert_with(|| {
            self.dof_pairs.push(key);
            n
        })
    }
}

/// Buffers an effect writes into during one evaluation.
#[derive(Debug)]
pub struct Assembly {
    pub force: Vec<Vector3<f64>>,
    pub dof_force: Vec<f64>,
    pub energy: f64,
    pub want_stiffness: bool,
    blocks: [Vec<Matrix3<f64>>; 2],
    dof_blocks: [Vec<f64>; 2],
    class: usize,
}

impl Assembly {
    #[inline]
    pub fn add_force(&mut self, p: usize, f: Vector3<f64>) {
        self.force[p] += f;
    }
    #[inline]
    pub fn add_block(&mut self, s: SlotRef, k: &Matrix3<f64>) {
        let b = &mut self.blocks[self.class][s.idx as usize];
        if s.transpose {
            *b += k.transpose();
        } else {
            *b += k;
        }
    }
    #[inline]
    pub fn add_dof_force(&mut self, d: usize, f: f64) {
        self.dof_force[d] += f;
    }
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
        if want_stiffness {
            for c in 0..2 {
                self.blocks[c]
                    .iter_mut()
                    .for_each(|b| *b = Matrix3::zeros());
                self.dof_blocks[c].iter_mut().for_each(|b| *b = 0.0);
            }
        }
    }
}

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

/// The fixed CSC pattern (upper triangle incl. the full diagonal) and the scatter program.
#[derive(Debug)]
pub struct Pattern {
    pub n: usize,
    pub col_ptr: Vec<usize>,
    pub row_idx: Vec<usize>,
    ops: Vec<Op>,
    dof_ops: Vec<usize>,
    diag: Vec<usize>,
    jaw_points: Vec<usize>,
    point_cols: Vec<Vec<Col>>,
    n_slots: usize,
    n_dof_slots: usize,
}

impl Pattern {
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
        let ops = raw_ops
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
        let dof_ops = pb.dof_pairs.iter().map(|rc| pos[rc]).collect();
        let diag = (0..n).map(|d| pos[&(d, d)]).collect();
        let jaw_points = (0..points.len())
            .filter(|&p| point_cols[p].iter().any(|c| c.comp == JAW_COMP))
            .collect();
        Pattern {
            n,
            col_ptr,
            row_idx,
            ops,
            dof_ops,
            diag,
            jaw_points,
            point_cols,
            n_slots: pb.pairs.len(),
            n_dof_slots: pb.dof_pairs.len(),
        }
    }

    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }
    /// CSC position of the diagonal entry of coordinate d.
    pub fn diag_index(&self, d: usize) -> usize {
        self.diag[d]
    }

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

    pub fn begin(&self, asm: &mut Assembly, want_stiffness: bool) {
        asm.clear(want_stiffness);
        asm.class = 1;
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
            for op in &self.ops {
                let b = &blocks[op.slot as usize];
                let v = if op.ca != JAW_COMP && op.cb != JAW_COMP {
                    b[(op.ca as usize, op.cb as usize)]
                } else {
                    jvec(op.pa, op.ca).dot(&(b * jvec(op.pb, op.cb)))
                };
                out[op.csc as usize] += op.mult * v;
            }
            for (s, &k) in self.dof_ops.iter().enumerate() {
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

/// y = A x for a symmetric matrix stored as its upper triangle in CSC.
pub fn sym_upper_matvec(
    n: usize,
    col_ptr: &[usize],
    row_idx: &[usize],
    vals: &[f64],
    x: &[f64],
    y: &mut [f64],
) {
    y.iter_mut().for_each(|v| *v = 0.0);
    for c in 0..n {
        for k in col_ptr[c]..col_ptr[c + 1] {
            let r = row_idx[k];
            let a = vals[k];
            y[r] += a * x[c];
            if r != c {
                y[c] += a * x[r];
            }
        }
    }
}
