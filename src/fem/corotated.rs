#![warn(missing_docs)]
//! Corotated linear tissue law: the small-strain law measured in each Gauss point's rotated
//! frame, for comparison with the linear and hyperelastic laws (`--material corotated`).
use super::material::{Material, Tangent};
use nalgebra::{Matrix3, Vector3};

/// Corotated linear deviatoric law ψ = μ dev(S − I):dev(S − I) with F = R S (polar
/// decomposition): the small-strain law measured in the element's rotated frame, so a rigid
/// rotation costs no energy (Müller & Gross 2004; stress and tangent after McAdams et al. 2011,
/// "Efficient elasticity for character skinning with contact and collisions", §4).
#[derive(Debug, Clone, Copy)]
pub struct CorotatedLinear {
    /// Shear modulus μ (Pa).
    pub mu: f64,
}

/// Polar decomposition F = R S (R a rotation, S symmetric) by SVD; None if det F ≤ 0.
pub fn polar(f: &Matrix3<f64>) -> Option<(Matrix3<f64>, Matrix3<f64>)> {
    if f.determinant() <= 0.0 {
        return None;
    }
    let svd = f.svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let r = u * vt;
    let s = vt.transpose() * Matrix3::from_diagonal(&svd.singular_values) * vt;
    Some((r, 0.5 * (s + s.transpose())))
}

impl CorotatedLinear {
    /// (R, S, tr S − 3) at F; the identity for an inverted F (the element check rejects it).
    fn frame(f: &Matrix3<f64>) -> (Matrix3<f64>, Matrix3<f64>, f64) {
        let (r, s) = polar(f).unwrap_or((Matrix3::identity(), *f));
        let tr = s.trace() - 3.0;
        (r, s, tr)
    }
}

impl Material for CorotatedLinear {
    fn energy(&self, f: &Matrix3<f64>) -> f64 {
        let (_, s, tr) = Self::frame(f);
        // |S − I|² − tr(S − I)²/3 = |dev(S − I)|².
        self.mu * ((s - Matrix3::identity()).norm_squared() - tr * tr / 3.0)
    }

    fn stress(&self, f: &Matrix3<f64>, tangent: Option<&mut Tangent>) -> Matrix3<f64> {
        let (r, s, tr) = Self::frame(f);
        let mu = self.mu;
        if let Some(t) = tangent {
            // dP = 2μ dF − (2μ/3)(R:dF) R − (2μ tr S/3) dR, with dR = R [w]× and
            // (tr S · I − S) w = axial(RᵀdF − dFᵀR) (differentiating F = R S).
            let g = (Matrix3::identity() * s.trace() - s)
                .try_inverse()
                .unwrap_or_else(Matrix3::zeros);
            let c = 2.0 * mu * s.trace() / 3.0;
            for k in 0..3 {
                for l in 0..3 {
                    let mut df = Matrix3::zeros();
                    df[(k, l)] = 1.0;
                    let m = r.transpose() * df - df.transpose() * r;
                    let w = g * Vector3::new(m[(2, 1)], m[(0, 2)], m[(1, 0)]);
                    let dr = r * w.cross_matrix();
                    let dp = 2.0 * mu * df - (2.0 * mu / 3.0) * r[(k, l)] * r - c * dr;
                    for i in 0..3 {
                        for jj in 0..3 {
                            t[(3 * i + jj, 3 * k + l)] = dp[(i, jj)];
                        }
                    }
                }
            }
        }
        // ∂|F − R|²/∂F = 2(F − R) and ∂ tr S/∂F = R (the ∂R terms vanish).
        2.0 * mu * (f - r) - (2.0 * mu / 3.0) * tr * r
    }

    fn shear_modulus(&self) -> f64 {
        self.mu
    }
    fn name(&self) -> &'static str {
        "corotated"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::material::tests::check_tangent_at;

    #[test]
    fn corotated_stress_is_energy_gradient() {
        let m = CorotatedLinear { mu: 1000.0 };
        // A stretch followed by a 40° rotation: far outside the small-strain range.
        let rot = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), 0.7);
        let f = rot.matrix() * Matrix3::new(1.2, 0.1, 0.0, 0.1, 0.9, 0.03, 0.0, 0.03, 1.05);
        let p = m.stress(&f, None);
        let h = 1e-7;
        for k in 0..3 {
            for l in 0..3 {
                let mut fp = f;
                fp[(k, l)] += h;
                let mut fm = f;
                fm[(k, l)] -= h;
                let d = (m.energy(&fp) - m.energy(&fm)) / (2.0 * h);
                assert!(
                    (d - p[(k, l)]).abs() < 1e-4 * (1.0 + d.abs()),
                    "{d} vs {}",
                    p[(k, l)]
                );
            }
        }
    }

    #[test]
    fn corotated_tangent_under_large_rotation() {
        let m = CorotatedLinear { mu: 1000.0 };
        let rot = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::x_axis(), 1.1);
        let f = rot.matrix() * Matrix3::new(1.1, 0.05, -0.02, 0.03, 0.95, 0.04, -0.01, 0.02, 1.02);
        check_tangent_at(&|f, t| m.stress(f, t), f);
    }
}
