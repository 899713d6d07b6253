#![warn(missing_docs)]
//! Hyperelastic tissue laws behind one trait (after fenris-solid's `HyperelasticMaterial`):
//! energy ψ(F), first Piola–Kirchhoff stress P(F) and its derivative A = ∂P/∂F (9×9, index iJ →
//! 3i+J). Deviatoric and volumetric parts are split (Simo–Taylor–Pister) so that the volumetric
//! part can be enforced per element (mixed u–P, Q1P0) or per Gauss point (plain penalty).
use nalgebra::{Matrix3, SMatrix, Vector3};

/// Material tangent A = ∂P/∂F as a 9×9 matrix (index iJ → 3i+J), Pa.
pub type Tangent = SMatrix<f64, 9, 9>;

/// A deviatoric (isochoric) tissue law. Symmetric tangent: A_iJkL = A_kLiJ.
pub trait Material: Send + Sync {
    /// Strain energy density ψ(F) (J/m³ = Pa).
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
    /// The law's name (as in `--material`).
    fn name(&self) -> &'static str;
    /// The law as an [`IsochoricI1`], if it is one: such laws run the structure-of-arrays
    /// kernel of [`super::kernel`] (the default tissue's hot path).
    fn isochoric_i1(&self) -> Option<IsochoricI1> {
        None
    }

    /// One Gauss point of an element with material gradients `g` and weight `w`: adds the
    /// internal forces f_a −= w P G_a and, if asked, the upper-triangle stiffness blocks
    /// K_ab += w Σ_JL G_aJ A_iJkL G_bL (a ≤ b); returns w ψ. This default goes through the 9×9
    /// tangent; a law with a closed-form block expression overrides it (fewer flops).
    fn gauss_point(
        &self,
        f: &Matrix3<f64>,
        g: &[Vector3<f64>; 8],
        w: f64,
        blocks: Option<&mut [Matrix3<f64>; 36]>,
        forces: &mut [Vector3<f64>; 8],
    ) -> f64 {
        let mut t = Tangent::zeros();
        let want_k = blocks.is_some();
        let (p, psi) = self.stress_energy(f, want_k.then_some(&mut t));
        for a in 0..8 {
            forces[a] -= w * (p * g[a]);
        }
        if let Some(kb) = blocks {
            add_tangent_blocks(&t, g, w, kb);
        }
        w * psi
    }
}

/// K_ab += w Σ_JL G_aJ A_iJkL G_bL for a ≤ b, from a 9×9 tangent A.
pub fn add_tangent_blocks(t: &Tangent, g: &[Vector3<f64>; 8], w: f64, kb: &mut [Matrix3<f64>; 36]) {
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
            kb[s] += w * blk;
            s += 1;
        }
    }
}

/// Isochoric laws that depend on Ī₁ = J^{-2/3} tr(FᵀF) only: W(Ī₁).
/// Neo-Hookean W = μ/2 (Ī₁−3) (thesis §2.5: E = 20 kPa, ν = 0.49);
/// Mooney–Rivlin (Yeoh form, as ArtiSynth's tongue) W = c10 (Ī₁−3) + c20 (Ī₁−3)².
#[derive(Debug, Clone, Copy)]
pub enum IsochoricI1 {
    /// Neo-Hookean W = μ/2 (Ī₁−3).
    NeoHookean {
        /// Shear modulus μ (Pa).
        mu: f64,
    },
    /// Mooney–Rivlin (Yeoh form) W = c10 (Ī₁−3) + c20 (Ī₁−3)².
    MooneyRivlin {
        /// First coefficient c10 (Pa).
        c10: f64,
        /// Second coefficient c20 (Pa).
        c20: f64,
    },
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
        let i1b = f.norm_squared() * j_pow_minus_two_thirds(f.determinant());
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
        let a = j_pow_minus_two_thirds(j);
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

    /// Closed-form blocks (no 9×9 tangent): with u_a = D G_a, h_a = F⁻ᵀ G_a, f_a = F G_a,
    /// K_ab = W'' u_a⊗u_b + W'[−⅔ u_a⊗h_b + a(2 (G_a·G_b) I − 4/3 h_a⊗f_b + ⅔ I₁ h_b⊗h_a)],
    /// the same A as `stress_energy` contracted with G_a, G_b (about 2× fewer flops).
    fn gauss_point(
        &self,
        f: &Matrix3<f64>,
        g: &[Vector3<f64>; 8],
        w: f64,
        blocks: Option<&mut [Matrix3<f64>; 36]>,
        forces: &mut [Vector3<f64>; 8],
    ) -> f64 {
        let cof = cofactor(f);
        let j = f[(0, 0)] * cof[(0, 0)] + f[(0, 1)] * cof[(0, 1)] + f[(0, 2)] * cof[(0, 2)];
        let a = j_pow_minus_two_thirds(j);
        let i1 = f.norm_squared();
        let h = cof / j; // F^{-T}
        let d = a * (2.0 * f - (2.0 / 3.0) * i1 * h);
        let (w0, w1, w2) = self.w(a * i1);
        let u: [Vector3<f64>; 8] = std::array::from_fn(|k| d * g[k]);
        for k in 0..8 {
            forces[k] -= (w * w1) * u[k];
        }
        if let Some(kb) = blocks {
            let hv: [Vector3<f64>; 8] = std::array::from_fn(|k| h * g[k]);
            let p: [Vector3<f64>; 8] =
                std::array::from_fn(|k| w * (w2 * u[k] - (2.0 / 3.0) * w1 * hv[k]));
            let m: [Vector3<f64>; 8] =
                std::array::from_fn(|k| (-(4.0 / 3.0) * a * w1 * w) * (f * g[k]));
            let n: [Vector3<f64>; 8] =
                std::array::from_fn(|k| ((2.0 / 3.0) * a * w1 * i1 * w) * hv[k]);
            let cd = 2.0 * a * w1 * w;
            let mut s = 0;
            for ka in 0..8 {
                for kb_ in ka..8 {
                    let blk = &mut kb[s];
                    *blk += u[ka] * p[kb_].transpose()
                        + hv[ka] * m[kb_].transpose()
                        + hv[kb_] * n[ka].transpose();
                    let diag = cd * g[ka].dot(&g[kb_]);
                    for i in 0..3 {
                        blk[(i, i)] += diag;
                    }
                    s += 1;
                }
            }
        }
        w * w0
    }

    fn isochoric_i1(&self) -> Option<IsochoricI1> {
        Some(*self)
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

/// J^{-2/3}, the isochoric scaling. Near J = 1, where (nearly incompressible) tissue lives:
/// y = J^{-1/3} by three Newton steps y ← y(4 − J y³)/3 from its second-order series, which
/// reach round-off for |J − 1| < 0.25 (error 2.7e-3 → 1.5e-5 → 4e-10 → 1e-19); `cbrt`, ten
/// times dearer, elsewhere.
#[inline]
pub fn j_pow_minus_two_thirds(j: f64) -> f64 {
    let d = j - 1.0;
    if d.abs() < 0.25 {
        let mut y = 1.0 - d / 3.0 + (2.0 / 9.0) * d * d;
        for _ in 0..3 {
            y *= (4.0 - j * y * y * y) / 3.0;
        }
        y * y
    } else {
        let c = j.cbrt();
        1.0 / (c * c)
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
    /// Shear modulus μ (Pa).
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
    /// Bulk modulus κ (Pa).
    pub kappa: f64,
}

impl Volumetric {
    /// The bulk law of shear modulus `mu` (Pa) and Poisson's ratio `nu`:
    /// κ = 2μ(1+ν) / (3(1−2ν)).
    pub fn from_poisson(mu: f64, nu: f64) -> Self {
        // κ = 2μ(1+ν) / (3(1−2ν)), i.e. E/(3(1−2ν)).
        Volumetric {
            kappa: 2.0 * mu * (1.0 + nu) / (3.0 * (1.0 - 2.0 * nu)),
        }
    }
    /// (U, U', U'') at volume ratio `j` (Pa).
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
pub(crate) mod tests {
    use super::*;

    pub(crate) type Law<'a> = &'a dyn Fn(&Matrix3<f64>, Option<&mut Tangent>) -> Matrix3<f64>;

    fn check_tangent(m: Law) {
        check_tangent_at(
            m,
            Matrix3::new(1.1, 0.05, -0.02, 0.03, 0.95, 0.04, -0.01, 0.02, 1.02),
        );
    }

    pub(crate) fn check_tangent_at(m: Law, f: Matrix3<f64>) {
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
        let cor = crate::fem::corotated::CorotatedLinear { mu: 1000.0 };
        check_tangent(&|f, t| cor.stress(f, t));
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

    /// The law's stress and tangent without its own `gauss_point`: the generic 9×9 path.
    struct Generic<'a>(&'a IsochoricI1);
    impl Material for Generic<'_> {
        fn energy(&self, f: &Matrix3<f64>) -> f64 {
            self.0.energy(f)
        }
        fn stress(&self, f: &Matrix3<f64>, t: Option<&mut Tangent>) -> Matrix3<f64> {
            self.0.stress(f, t)
        }
        fn shear_modulus(&self) -> f64 {
            self.0.shear_modulus()
        }
        fn name(&self) -> &'static str {
            "generic"
        }
    }

    #[test]
    fn closed_form_blocks_match_the_tangent_contraction() {
        let f = Matrix3::new(1.1, 0.05, -0.02, 0.03, 0.95, 0.04, -0.01, 0.02, 1.02);
        let g: [Vector3<f64>; 8] = std::array::from_fn(|k| {
            let k = k as f64;
            Vector3::new((k * 0.7).sin(), (k * 1.3).cos(), (k * 0.4 + 0.2).sin())
        });
        for law in [
            IsochoricI1::NeoHookean { mu: 1000.0 },
            IsochoricI1::MooneyRivlin {
                c10: 1037.0,
                c20: 486.0,
            },
        ] {
            let (mut k1, mut k2) = ([Matrix3::zeros(); 36], [Matrix3::zeros(); 36]);
            let (mut f1, mut f2) = ([Vector3::zeros(); 8], [Vector3::zeros(); 8]);
            let e1 = law.gauss_point(&f, &g, 0.3, Some(&mut k1), &mut f1);
            let e2 = Generic(&law).gauss_point(&f, &g, 0.3, Some(&mut k2), &mut f2);
            assert!((e1 - e2).abs() < 1e-12 * e2.abs().max(1.0));
            for k in 0..8 {
                assert!((f1[k] - f2[k]).norm() < 1e-10 * f2[k].norm().max(1.0));
            }
            for s in 0..36 {
                assert!(
                    (k1[s] - k2[s]).norm() < 1e-10 * k2[s].norm().max(1.0),
                    "{s}"
                );
            }
        }
    }

    #[test]
    fn isochoric_scaling_matches_powf() {
        for k in 0..=1000 {
            let j = 0.3 + 1.4 * k as f64 / 1000.0;
            let (fast, exact) = (j_pow_minus_two_thirds(j), j.powf(-2.0 / 3.0));
            assert!(
                (fast - exact).abs() < 2e-15 * exact,
                "J {j}: {fast} vs {exact}"
            );
        }
    }

    #[test]
    fn isochoric_stress_vanishes_under_pure_dilatation() {
        let nh = IsochoricI1::NeoHookean { mu: 1000.0 };
        let p = nh.stress(&(Matrix3::identity() * 1.1), None);
        assert!(p.norm() < 1e-9);
    }
}
