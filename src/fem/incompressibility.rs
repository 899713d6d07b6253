#![warn(missing_docs)]
//! Mixed u–P incompressibility with one pressure per element (Q1P0), statically condensed:
//! the element pressure p_e = U'(J̄_e) with J̄_e = v_e / V_e (mean dilatation, Simo–Taylor–Pister
//! 1985). Condensation leaves a symmetric system in the displacements only, so ν → 0.4999 does
//! not lock the way Gauss-point penalties do.
use super::hex8::Hex8Ref;
use super::material::{cofactor, Volumetric};
use super::tissue::{declare_elements, scatter_element};
use crate::effect::{Effect, EffectKind, EvalCtx, EvalError};
use crate::system::assembly::{Assembly, PatternBuilder, SlotRef};
use nalgebra::{Matrix3, Vector3};
use std::sync::Arc;

/// Nearly incompressible tissue by the method of multipliers (augmented Lagrangian; Glowinski &
/// Le Tallec 1989, Simo & Taylor 1991). The bulk law κ/2 (J̄ − 1)² is solved as
/// p_e (J̄ − 1) + κ_a/2 (J̄ − 1 − p_e/κ)² per element with a moderate κ_a — up to a constant
/// κ_a/2 (J̄ − 1 + s_e)² with s_e = p_e (1/κ_a − 1/κ). The tangent carries κ_a only, so Newton
/// keeps the contraction region of a moderately compressible solid; after each converged solve
/// p_e takes the element's pressure κ_a (J̄ − 1 + s_e), and at the fixed point p_e = κ (J̄ − 1),
/// the target law.
#[derive(Debug, Clone)]
pub struct Augmented {
    /// Target bulk modulus κ (Pa).
    pub kappa: f64,
    /// Modulus of the solves' bulk law κ_a < κ (Pa).
    pub kappa_a: f64,
    /// Multipliers p_e: each element's pressure (Pa).
    pub pressures: Vec<f64>,
}

impl Augmented {
    /// Multipliers at zero for `elements` elements, target modulus `kappa` and solve modulus
    /// `kappa_a` (Pa).
    pub fn new(kappa: f64, kappa_a: f64, elements: usize) -> Self {
        Augmented {
            kappa,
            kappa_a,
            pressures: vec![0.0; elements],
        }
    }

    /// The dilatation shift s_e of the solves' bulk law for multiplier `p`.
    pub fn shift(&self, p: f64) -> f64 {
        p * (1.0 / self.kappa_a - 1.0 / self.kappa)
    }

    /// The next multiplier of an element at mean dilatation `jbar`: its pressure under the
    /// solves' law with multiplier `p` (`init`: the target law's pressure κ (J̄ − 1), which a
    /// state that is not an equilibrium of the multipliers starts from).
    pub fn next(&self, p: f64, jbar: f64, init: bool) -> f64 {
        if init {
            self.kappa * (jbar - 1.0)
        } else {
            self.kappa_a * (jbar - 1.0 + self.shift(p))
        }
    }
}

/// J̄ = v / V of an element at positions `x` (the Gauss-point volume sum).
pub fn mean_dilatation(e: &Hex8Ref, x: &[Vector3<f64>]) -> f64 {
    let xe: [Vector3<f64>; 8] = std::array::from_fn(|a| x[e.nodes[a]]);
    let vol: f64 = (0..8)
        .map(|q| e.weights[q] * e.deformation_gradient(&xe, q).determinant())
        .sum();
    vol / e.volume
}

/// Mixed u–P incompressibility (Q1P0, mean dilatation) of every element as its own effect.
pub struct MeanDilatationEffect {
    /// The elements, shared with the tissue effect.
    pub elements: Arc<Vec<Hex8Ref>>,
    /// The bulk law U(J̄) applied per element.
    pub law: Volumetric,
    slots: Vec<[SlotRef; 36]>,
    /// Element pressures p_e (Pa) from the last evaluation, for read-out.
    pub pressures: Vec<f64>,
    /// Element dilatations J̄_e from the last evaluation.
    pub dilatations: Vec<f64>,
}

impl MeanDilatationEffect {
    /// The effect on `elements` with bulk law `law`.
    pub fn new(elements: Arc<Vec<Hex8Ref>>, law: Volumetric) -> Self {
        let n = elements.len();
        MeanDilatationEffect {
            elements,
            law,
            slots: Vec::new(),
            pressures: vec![0.0; n],
            dilatations: vec![1.0; n],
        }
    }
}

impl Effect for MeanDilatationEffect {
    fn name(&self) -> String {
        "incompressibility (u-P, Q1P0)".into()
    }
    fn declare(&mut self, pb: &mut PatternBuilder) {
        self.slots = declare_elements(&self.elements, pb);
    }
    fn kind(&self) -> EffectKind {
        EffectKind::Incompressibility
    }
    fn evaluate(&mut self, ctx: &EvalCtx, asm: &mut Assembly) -> Result<(), EvalError> {
        let want_k = asm.want_stiffness;
        let mut kb = [Matrix3::zeros(); 36];
        for (ei, e) in self.elements.iter().enumerate() {
            let x: [Vector3<f64>; 8] = std::array::from_fn(|a| ctx.x[e.nodes[a]]);
            let fs: [Matrix3<f64>; 8] = std::array::from_fn(|q| e.deformation_gradient(&x, q));
            let mut forces = [Vector3::zeros(); 8];
            if want_k {
                kb.fill(Matrix3::zeros());
            }
            let (en, p, jbar) = add_mean_dilatation(
                e,
                &fs,
                &self.law,
                0.0,
                &mut forces,
                want_k.then_some(&mut kb),
                None,
            )
            .map_err(|det| EvalError::Inverted { element: ei, det })?;
            self.pressures[ei] = p;
            self.dilatations[ei] = jbar;
            asm.energy += en;
            scatter_element(e, &self.slots[ei], &forces, &kb, want_k, asm);
        }
        Ok(())
    }
}

/// One element's mean-dilatation forces (added to `forces`) and, if asked, its upper-triangle
/// stiffness blocks (added to `kblocks`; the pressure's geometric blocks to `geo` instead when
/// given), from the Gauss-point deformation gradients `fs` (shared
/// with the tissue law when both run in one pass), the bulk law taken at J̄ + `shift` (see
/// [`Augmented`]). Returns (energy V₀U(J̄ + shift), p = U'(J̄ + shift), J̄), or Err(det) if a
/// Gauss point is inverted.
pub(crate) fn add_mean_dilatation(
    e: &Hex8Ref,
    fs: &[Matrix3<f64>; 8],
    law: &Volumetric,
    shift: f64,
    forces: &mut [Vector3<f64>; 8],
    kblocks: Option<&mut [Matrix3<f64>; 36]>,
    mut geo: Option<&mut [Matrix3<f64>; 36]>,
) -> Result<(f64, f64, f64), f64> {
    // v = Σ_q w_q J_q ; dv/dx_a = Σ_q w_q J_q ∇_x N_a = Σ_q w_q cof(F_q) G_a.
    let mut vol = 0.0;
    let mut dv = [Vector3::zeros(); 8];
    // c_q,a = w_q cof(F_q) G_a = w_q J_q ∇_x N_a (the cofactor avoids the inverse).
    let mut cg = [[Vector3::zeros(); 8]; 8];
    let mut inv_wj = [0.0; 8];
    for (q, f) in fs.iter().enumerate() {
        let cof = cofactor(f);
        let j = f[(0, 0)] * cof[(0, 0)] + f[(0, 1)] * cof[(0, 1)] + f[(0, 2)] * cof[(0, 2)];
        if j <= 0.0 || !j.is_finite() {
            return Err(j);
        }
        let cof = cof * e.weights[q];
        let w = e.weights[q] * j;
        inv_wj[q] = 1.0 / w;
        vol += w;
        for a in 0..8 {
            let c = cof * e.grads[q][a];
            dv[a] += c;
            cg[q][a] = c;
        }
    }
    let v0 = e.volume;
    let jbar = vol / v0;
    let (u, u1, u2) = law.u(jbar + shift);
    for a in 0..8 {
        forces[a] -= u1 * dv[a];
    }
    if let Some(kb) = kblocks {
        // K_ab = U''/V (dv_a)(dv_b)ᵀ + U' Σ_q w J [∇N_a ⊗ ∇N_b − ∇N_b ⊗ ∇N_a]. The bracket is
        // skew: ∇N_a ⊗ ∇N_b − ∇N_b ⊗ ∇N_a = −[∇N_a × ∇N_b]×, so only
        // Σ_q (U'/(w J)) c_q,a × c_q,b is accumulated (3 numbers, not 9, per pair).
        let mut s = 0;
        for a in 0..8 {
            for b in a..8 {
                let mut axial = Vector3::zeros();
                for q in 0..8 {
                    axial += inv_wj[q] * cg[q][a].cross(&cg[q][b]);
                }
                kb[s] += (u2 / v0) * dv[a] * dv[b].transpose();
                match geo.as_deref_mut() {
                    Some(g) => g[s] -= (u1 * axial).cross_matrix(),
                    None => kb[s] -= (u1 * axial).cross_matrix(),
                }
                s += 1;
            }
        }
    }
    Ok((v0 * u, u1, jbar))
}

#[cfg(test)]
mod tests {
    use super::Augmented;

    /// The multipliers' fixed point is the target law p = κ (J̄ − 1), and the classical update
    /// contracts toward it by 1 − κ_a/κ where J̄ does not respond.
    #[test]
    fn multiplier_fixed_point_is_the_target_law() {
        let (kappa, kappa_a, jbar) = (3.3e7, 3.3e5, 1.0 - 2e-4);
        let al = Augmented::new(kappa, kappa_a, 1);
        let target = kappa * (jbar - 1.0);
        assert!((al.next(target, jbar, false) - target).abs() < 1e-9 * target.abs());
        assert_eq!(al.next(0.0, jbar, true), target);
        let p1 = al.next(0.0, jbar, false);
        assert!(((target - p1) / target - (1.0 - kappa_a / kappa)).abs() < 1e-12);
    }
}
