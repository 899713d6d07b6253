//! Tissue elasticity of a hex8 mesh (total Lagrangian, 2×2×2 Gauss points, consistent tangent).
use super::hex8::Hex8Ref;
use super::material::{Material, Tangent, Volumetric};
use crate::effect::{Effect, EvalCtx, EvalError};
use crate::system::assembly::{Assembly, PatternBuilder, SlotRef};
use nalgebra::{Matrix3, SMatrix, Vector3};
use std::sync::Arc;

/// A Gauss-point law: (F, optional tangent out) → (P, energy density).
pub(crate) type StressFn<'a> =
    &'a dyn Fn(&Matrix3<f64>, Option<&mut Tangent>) -> (Matrix3<f64>, f64);

/// Element stiffness blocks: K_ab,ik = Σ_q w_q Σ_JL G_aJ A_iJkL G_bL for the upper triangle a ≤ b.
pub(crate) fn add_element(
    e: &Hex8Ref,
    x: &[Vector3<f64>; 8],
    stress: StressFn,
    want_k: bool,
    forces: &mut [Vector3<f64>; 8],
    kblocks: &mut [Matrix3<f64>; 36],
) -> Result<f64, f64> {
    let mut energy = 0.0;
    let mut t = Tangent::zeros();
    for q in 0..8 {
        let f = e.deformation_gradient(x, q);
        let det = f.determinant();
        if det <= 0.0 || !det.is_finite() {
            return Err(det);
        }
        let w = e.weights[q];
        let (p, psi) = stress(&f, if want_k { Some(&mut t) } else { None });
        energy += w * psi;
        let g = &e.grads[q];
        for a in 0..8 {
            forces[a] -= w * (p * g[a]);
        }
        if want_k {
            // C_b[iJ][k] = Σ_L A[iJ][kL] G_bL
            let mut cb = [SMatrix::<f64, 9, 3>::zeros(); 8];
            for b in 0..8 {
                for k in 0..3 {
                    let col = t.fixed_view::<9, 3>(0, 3 * k) * g[b];
                    cb[b].set_column(k, &col);
                }
            }
            let mut s = 0;
            for a in 0..8 {
                for b in a..8 {
                    let c = &cb[b];
                    let ga = g[a];
                    let mut blk = Matrix3::zeros();
                    for i in 0..3 {
                        for k in 0..3 {
                            blk[(i, k)] = ga[0] * c[(3 * i, k)]
                                + ga[1] * c[(3 * i + 1, k)]
                                + ga[2] * c[(3 * i + 2, k)];
                        }
                    }
                    kblocks[s] += w * blk;
                    s += 1;
                }
            }
        }
    }
    Ok(energy)
}

/// Deviatoric tissue elasticity of every element (plus a Gauss-point bulk penalty when
/// `penalty` is set — the plain, locking-prone alternative to mixed u–P).
pub struct TissueEffect {
    pub elements: Arc<Vec<Hex8Ref>>,
    pub material: Arc<dyn Material>,
    pub penalty: Option<Volumetric>,
    slots: Vec<[SlotRef; 36]>,
}

impl TissueEffect {
    pub fn new(
        elements: Arc<Vec<Hex8Ref>>,
        material: Arc<dyn Material>,
        penalty: Option<Volumetric>,
    ) -> Self {
        TissueEffect {
            elements,
            material,
            penalty,
            slots: Vec::new(),
        }
    }
}

pub(crate) fn declare_elements(
    elements: &[Hex8Ref],
    pb: &mut PatternBuilder,
) -> Vec<[SlotRef; 36]> {
    elements
        .iter()
        .map(|e| {
            let mut s = [SlotRef {
                idx: 0,
                transpose: false,
            }; 36];
            let mut k = 0;
            for a in 0..8 {
                for b in a..8 {
                    s[k] = pb.slot(e.nodes[a], e.nodes[b]);
                    k += 1;
                }
            }
            s
        })
        .collect()
}

pub(crate) fn scatter_element(
    e: &Hex8Ref,
    slots: &[SlotRef; 36],
    forces: &[Vector3<f64>; 8],
    kb: &[Matrix3<f64>; 36],
    want_k: bool,
    asm: &mut Assembly,
) {
    for a in 0..8 {
        asm.add_force(e.nodes[a], forces[a]);
    }
    if want_k {
        for (s, blk) in slots.iter().zip(kb.iter()) {
            asm.add_block(*s, blk);
        }
    }
}

impl Effect for TissueEffect {
    fn name(&self) -> String {
        format!("tissue ({})", self.material.name())
    }
    fn declare(&mut self, pb: &mut PatternBuilder) {
        self.slots = declare_elements(&self.elements, pb);
    }
    fn is_fem(&self) -> bool {
        true
    }
    fn check(&self, ctx: &EvalCtx) -> Result<(), EvalError> {
        for (ei, e) in self.elements.iter().enumerate() {
            let x: [Vector3<f64>; 8] = std::array::from_fn(|a| ctx.x[e.nodes[a]]);
            for q in 0..8 {
                let det = e.deformation_gradient(&x, q).determinant();
                if det <= 0.0 || !det.is_finite() {
                    return Err(EvalError::Inverted { element: ei, det });
                }
            }
        }
        Ok(())
    }
    fn evaluate(&mut self, ctx: &EvalCtx, asm: &mut Assembly) -> Result<(), EvalError> {
        let want_k = asm.want_stiffness;
        let mat = &self.material;
        let pen = self.penalty;
        let stress = |f: &Matrix3<f64>, t: Option<&mut Tangent>| -> (Matrix3<f64>, f64) {
            match (pen, t) {
                (None, t) => mat.stress_energy(f, t),
                (Some(v), Some(t)) => {
                    let p = mat.stress(f, Some(t));
                    let mut tv = Tangent::zeros();
                    let pv = v.stress(f, Some(&mut tv));
                    *t += tv;
                    (p + pv, mat.energy(f) + v.u(f.determinant()).0)
                }
                (Some(v), None) => (
                    mat.stress(f, None) + v.stress(f, None),
                    mat.energy(f) + v.u(f.determinant()).0,
                ),
            }
        };
        for (ei, e) in self.elements.iter().enumerate() {
            let x: [Vector3<f64>; 8] = std::array::from_fn(|a| ctx.x[e.nodes[a]]);
            let mut forces = [Vector3::zeros(); 8];
            let mut kb = [Matrix3::zeros(); 36];
            match add_element(e, &x, &stress, want_k, &mut forces, &mut kb) {
                Ok(en) => asm.energy += en,
                Err(det) => return Err(EvalError::Inverted { element: ei, det }),
            }
            scatter_element(e, &self.slots[ei], &forces, &kb, want_k, asm);
        }
        Ok(())
    }
}
