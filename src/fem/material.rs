//! Hyperelastic tissue laws behind one trait (after fenris-solid's `HyperelasticMaterial`):
//! energy ψ(F), first Piola–Kirchhoff stress P(F) and its derivative A = ∂P/∂F (9×9, index iJ →
//! 3i+J). Deviatoric and volumetric parts are split (Simo–Taylor–Pister) so that the volumetric
//! part can be enforced per element (mixed u–P, Q1P0) or per Gauss point (plain penalty).
use nalgebra::{Matrix3, SMatrix};

pub type Tangent = SMatrix<f64, 9, 9>;

/// A deviatoric (isochoric) tissue law. Symmetric tangent: A_iJkL = A_kLiJ.
pub trait Material: Send + Sync {
    fn energy(&self, f: &Matrix3<f64>) -> f64;
    /// P and, if asked, A = ∂P/∂F.
    fn stress(&self, f: &Matrix3<f64>, tangent: Option<&mut Tangent>) -> Matrix3<f64>;
    /// P (with A if asked) and ψ together: one pass over F where the law allows it.
    fn stress_energy(
        &self,
        f: &Matrix3<f64>,
        tangent: Option<&mut Tangent>,
    ) -> (Matrix3<f64>, f64) {
        (self.stress(f, tangent), self.energy(f))
    }
    /// Shear modulus in the reference state (Pa), used to size the bulk modulus from ν.
    fn shear_modulus(&self) -> f64;
    fn name(&self) -> &'static str;
}

/// Isochoric laws that depend on Ī₁ = J^{-2/3} tr(FᵀF) only: W(Ī₁).
/// Neo-Hookean W = μ/2 (Ī₁−3) (thesis §2.5: E = 20 kPa, ν = 0.49);
/// Mooney–Rivlin (Yeoh form, as ArtiSynth's tongue) W = c10 (Ī₁−3) + c20 (Ī₁−3)².
#[derive(Debug, Clone, Copy)]
pub enum IsochoricI1 {
    NeoHookean { mu: f64 },
    MooneyRivlin { c10: f64, c20: f64 },
}

impl IsochoricI1 {
    /// (W, W', W'') at Ī₁.
    fn w(&self, i1b: f64) -> (f64, f64, f64) {
        let d = i1b - 3.0;
        match *self {
            IsochoricI1::NeoHookean { mu } => (0.5 * mu * d, 0.5 * mu, 0.0),
            IsochoricI1::MooneyRivlin { c10, c20 } => {
                (c10 * d + c20 * d * d, c10 + 2.0 * c20 * d, 2.0 * c20)
            }
        }
    }
}

impl Material for IsochoricI1 {
    fn energy(&self, f: &Matrix3<f64>) -> f64 {
        let j = f.determinant();
        let c = j.cbrt();
        let i1b = f.norm_squared() / (c * c);
        self.w(i1b).0
    }

    fn stress(&self, f: &Matrix3<f64>, tangent: Option<&mut Tangent>) -> Matrix3<f64> {
        self.stress_energy(f, tangent).0
    }

    fn stress_energy(
        &self,
        f: &Matrix3<f64>,
        tangent: Option<&mut Tangent>,
    ) -> (Matrix3<f64>, f64) {
        let j = f.determinant();
        // J^{-2/3} by cube root: several times cheaper than powf in the element loop.
        let c = j.cbrt();
        let a = 1.0 / (c * c);
        let i1 = f.norm_squared();
        let i1b = a * i1;
        let h = f
            .try_inverse()
            .unwrap_or_else(Matrix3::identity)
            .transpose(); // F^{-T}
                          // D = ∂Ī₁/∂F = a (2F − 2/3 I₁ F^{-T})
        let d = a * (2.0 * f - (2.0 / 3.0) * i1 * h);
        let (w0, w1, w2) = self.w(i1b);
        if let Some(t) = tangent {
            // A = W'' D⊗D + W' ∂D/∂F with
            // ∂D_iJ/∂F_kL = −2/3 H_kL D_iJ + a(2δ_ik δ_JL − 4/3 F_kL H_iJ + 2/3 I₁ H_iL H_kJ)
            for i in 0..3 {
                for jj in 0..3 {
                    let r = 3 * i + jj;
                    for k in 0..3 {
                        for l in 0..3 {
                            let c = 3 * k + l;
                            let mut dd = -(2.0 / 3.0) * h[(k, l)] * d[(i, jj)]
                                + a * (-(4.0 / 3.0) * f[(k, l)] * h[(i, jj)]
                                    + (2.0 / 3.0) * i1 * h[(i, l)] * h[(k, jj)]);
                            if i == k && jj == l {
                                dd += 2.0 * a;
                            }
                            t[(r, c)] = w2 * d[(i, jj)] * d[(k, l)] + w1 * dd;
                        }
                    }
                }
            }
        }
        (w1 * d, w0)
    }

    fn shear_modulus(&self) -> f64 {
        match *self {
            IsochoricI1::NeoHookean { mu } => mu,
            IsochoricI1::MooneyRivlin { c10, .. } => 2.0 * c10,
        }
    }

    fn name(&self) -> &'static str {
        match self {
            IsochoricI1::NeoHookean { .. } => "neo-hookean",
            IsochoricI1::MooneyRivlin { .. } => "mooney-rivlin",
        }
    }
}

/// Cofactor matrix cof(F) = det(F) F^{-T}, without a division.
#[inline]
pub fn cofactor(f: &Matrix3<f64>) -> Matrix3<f64> {
    Matrix3::new(
        f[(1, 1)] * f[(2, 2)] - f[(1, 2)] * f[(2, 1)],
        f[(1, 2)] * f[(2, 0)] - f[(1, 0)] * f[(2, 2)],
        f[(1, 0)] * f[(2, 1)] - f[(1, 1)] * f[(2, 0)],
        f[(0, 2)] * f[(2, 1)] - f[(0, 1)] * f[(2, 2)],
        f[(0, 0)] * f[(2, 2)] - f[(0, 2)] * f[(2, 0)],
        f[(0, 1)] * f[(2, 0)] - f[(0, 0)] * f[(2, 1)],
        f[(0, 1)] * f[(1, 2)] - f[(0, 2)] * f[(1, 1)],
        f[(0, 2)] * f[(1, 0)] - f[(0, 0)] * f[(1, 2)],
        f[(0, 0)] * f[(1, 1)] - f[(0, 1)] * f[(1, 0)],
    )
}

/// Small-strain deviatoric law ψ = μ dev(ε):dev(ε), ε = sym(F − I), for comparison: not
/// invariant under rotation, so it shows what large-deformation mechanics buys.
#[derive(Debug, Clone, Copy)]
pub struct LinearDeviatoric {
    pub mu: f64,
}

impl Material for LinearDeviatoric {
    fn energy(&self, f: &Matrix3<f64>) -> f64 {
        let e = 0.5 * (f + f.transpose()) - Matrix3::identity();
        let dev = e - Matrix3::identity() * (e.trace() / 3.0);
        self.mu * dev.norm_squared()
    }
    fn stress(&self, f: &Matrix3<f64>, tangent: Option<&mut Tangent>) -> Matrix3<f64> {
        let e = 0.5 * (f + f.transpose()) - Matrix3::identity();
        let dev = e - Matrix3::identity() * (e.trace() / 3.0);
        if let Some(t) = tangent {
            t.fill(0.0);
            for i in 0..3 {
                for jj in 0..3 {
                    for k in 0..3 {
                        for l in 0..3 {
                            let mut v = 0.0;
                            if i == k && jj == l {
                                v += self.mu;
                            }
                            if i == l && jj == k {
                                v += self.mu;
                            }
                            if i == jj && k == l {
                                v -= 2.0 / 3.0 * self.mu;
                            }
                            t[(3 * i + jj, 3 * k + l)] = v;
                        }
                    }
                }
            }
        }
        2.0 * self.mu * dev
    }
    fn shear_modulus(&self) -> f64 {
        self.mu
    }
    fn name(&self) -> &'static str {
        "linear"
    }
}

/// Volumetric energy U(J) = κ/2 (J − 1)²; returns (U, U', U'').
#[derive(Debug, Clone, Copy)]
pub struct Volumetric {
    pub kappa: f64,
}

impl Volumetric {
    pub fn from_poisson(mu: f64, nu: f64) -> Self {
        // κ = 2μ(1+ν) / (3(1−2ν)), i.e. E/(3(1−2ν)).
        Volumetric {
            kappa: 2.0 * mu * (1.0 + nu) / (3.0 * (1.0 - 2.0 * nu)),
        }
    }
    #[inline]
    pub fn u(&self, j: f64) -> (f64, f64, f64) {
        let d = j - 1.0;
        (0.5 * self.kappa * d * d, self.kappa * d, self.kappa)
    }

    /// Gauss-point volumetric stress and tangent (plain penalty):
    /// P = U' J F^{-T}; A = (U''J + U')J H⊗H − U'J H_iL H_kJ.
    pub fn stress(&self, f: &Matrix3<f64>, tangent: Option<&mut Tangent>) -> Matrix3<f64> {
        let j = f.determinant();
        let h = f
            .try_inverse()
            .unwrap_or_else(Matrix3::identity)
            .transpose();
        let (_, u1, u2) = self.u(j);
        if let Some(t) = tangent {
            for i in 0..3 {
                for jj in 0..3 {
                    for k in 0..3 {
                        for l in 0..3 {
                            t[(3 * i + jj, 3 * k + l)] = (u2 * j + u1) * j * h[(i, jj)] * h[(k, l)]
                                - u1 * j * h[(i, l)] * h[(k, jj)];
                        }
                    }
                }
            }
        }
        u1 * j * h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    type Law<'a> = &'a dyn Fn(&Matrix3<f64>, Option<&mut Tangent>) -> Matrix3<f64>;

    fn check_tangent(m: Law) {
        let f = Matrix3::new(1.1, 0.05, -0.02, 0.03, 0.95, 0.04, -0.01, 0.02, 1.02);
        let mut t = Tangent::zeros();
        m(&f, Some(&mut t));
        let h = 1e-7;
        for k in 0..3 {
            for l in 0..3 {
                let mut fp = f;
                fp[(k, l)] += h;
                let mut fm = f;
                fm[(k, l)] -= h;
                let dp = (m(&fp, None) - m(&fm, None)) / (2.0 * h);
                for i in 0..3 {
                    for j in 0..3 {
                        let a = t[(3 * i + j, 3 * k + l)];
                        assert!(
                            (a - dp[(i, j)]).abs() < 1e-5 * (1.0 + a.abs()),
                            "{a} vs {}",
                            dp[(i, j)]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn tangents_match_finite_differences() {
        let nh = IsochoricI1::NeoHookean { mu: 1000.0 };
        check_tangent(&|f, t| nh.stress(f, t));
        let mr = IsochoricI1::MooneyRivlin {
            c10: 1037.0,
            c20: 486.0,
        };
        check_tangent(&|f, t| mr.stress(f, t));
        let lin = LinearDeviatoric { mu: 1000.0 };
        check_tangent(&|f, t| lin.stress(f, t));
        let vol = Volumetric { kappa: 5e4 };
        check_tangent(&|f, t| vol.stress(f, t));
    }

    #[test]
    fn stress_is_energy_gradient() {
        let nh = IsochoricI1::MooneyRivlin {
            c10: 1037.0,
            c20: 486.0,
        };
        let f = Matrix3::new(1.2, 0.1, 0.0, -0.05, 0.9, 0.03, 0.0, 0.02, 1.05);
        let p = nh.stress(&f, None);
        let h = 1e-7;
        for k in 0..3 {
            for l in 0..3 {
                let mut fp = f;
                fp[(k, l)] += h;
                let mut fm = f;
                fm[(k, l)] -= h;
                let d = (nh.energy(&fp) - nh.energy(&fm)) / (2.0 * h);
                assert!((d - p[(k, l)]).abs() < 1e-4 * (1.0 + d.abs()));
            }
        }
    }

    #[test]
    fn isochoric_stress_vanishes_under_pure_dilatation() {
        let nh = IsochoricI1::NeoHookean { mu: 1000.0 };
        let p = nh.stress(&(Matrix3::identity() * 1.1), None);
        assert!(p.norm() < 1e-9);
    }
}
