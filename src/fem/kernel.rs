#![warn(missing_docs)]
//! The hot element kernel of the default tissue — an Ī₁ law (neo-Hookean, Mooney–Rivlin) with
//! mixed u–P (Q1P0) or none — in structure-of-arrays form: the eight Gauss points of an element
//! are the lanes of F, J, Ī₁, D (so F of all eight is 9 × 8 lane-wise multiply–adds per node),
//! and the eight nodes are the lanes of forces and stiffness blocks. The same generic body is
//! compiled twice: portable (baseline x86-64) and with AVX2 + FMA, chosen once at run time
//! ([`Kernel::detect`]), so the binary still runs on any x86-64.
//!
//! The arithmetic is that of [`super::material::IsochoricI1::gauss_point`] and
//! [`super::incompressibility::add_mean_dilatation`] (thesis §2.5, Simo–Taylor–Pister mean
//! dilatation), regrouped: per Gauss point one stress P = w(W′ D + U′(J̄) cof F) gives both
//! forces, and the mean-dilatation tangent's skew part −U′ Σ w J [h_a × h_b]× is folded into
//! the tissue's rank-one terms by [a × b]× = b aᵀ − a bᵀ. Results agree with the reference path
//! to round-off (`tests` below).
use super::hex8::Hex8Ref;
use super::material::{IsochoricI1, Volumetric};
use std::sync::OnceLock;

/// Eight lanes: Gauss points or element nodes.
pub type Lanes = [f64; 8];

/// Which compiled copy of the kernels runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// Baseline x86-64 (SSE2), any CPU.
    Portable,
    /// AVX2 + FMA (x86-64-v3): multiply–adds fused, 4 lanes per instruction.
    Avx2Fma,
}

impl Kernel {
    /// The best kernel this CPU runs, detected once per process. `GLOSSA_KERNEL=portable`
    /// forces the portable copy (to compare the two with one binary).
    pub fn detect() -> Kernel {
        static CHOICE: OnceLock<Kernel> = OnceLock::new();
        *CHOICE.get_or_init(|| {
            let forced = std::env::var("GLOSSA_KERNEL").is_ok_and(|v| v == "portable");
            if !forced && Kernel::Avx2Fma.available() {
                Kernel::Avx2Fma
            } else {
                Kernel::Portable
            }
        })
    }

    /// Whether this CPU can run the kernel.
    pub fn available(self) -> bool {
        match self {
            Kernel::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2Fma => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(not(target_arch = "x86_64"))]
            Kernel::Avx2Fma => false,
        }
    }
}

/// a·b + c: plain in the portable copy (no libm call), fused in the AVX2 + FMA copy.
pub(crate) trait Arith {
    fn fma(a: f64, b: f64, c: f64) -> f64;
}
pub(crate) struct Plain;
impl Arith for Plain {
    #[inline(always)]
    fn fma(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}
pub(crate) struct Fused;
impl Arith for Fused {
    #[inline(always)]
    fn fma(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

/// An element's reference data in both lane layouts: `gq[a][j]` = G_aj over the Gauss points
/// (for F), `ga[q][j]` = G_aj over the nodes (for forces and blocks).
#[derive(Debug, Clone)]
pub struct ElemSoa {
    /// `gq[a][j]`: G_aj of node a over the eight Gauss points (1/m).
    pub gq: [[Lanes; 3]; 8],
    /// `ga[q][j]`: G_aj at Gauss point q over the eight nodes (1/m).
    pub ga: [[Lanes; 3]; 8],
    /// Quadrature weight of each Gauss point (m³).
    pub w: Lanes,
    /// Reference volume V_e (m³).
    pub v0: f64,
    /// Shift of the mean dilatation in the bulk law, U(J̄ + s): the augmented-Lagrangian
    /// multiplier of nearly incompressible tissue ([`super::incompressibility::Augmented`]);
    /// 0 otherwise.
    pub dil_shift: f64,
}

impl ElemSoa {
    /// The lane layouts of element `e`'s reference data (no dilatation shift).
    pub fn new(e: &Hex8Ref) -> ElemSoa {
        let mut gq = [[[0.0; 8]; 3]; 8];
        let mut ga = [[[0.0; 8]; 3]; 8];
        for q in 0..8 {
            for a in 0..8 {
                for j in 0..3 {
                    gq[a][j][q] = e.grads[q][a][j];
                    ga[q][j][a] = e.grads[q][a][j];
                }
            }
        }
        ElemSoa {
            gq,
            ga,
            w: e.weights,
            v0: e.volume,
            dil_shift: 0.0,
        }
    }
}

/// The material a fast kernel evaluates: an Ī₁ law and, for mixed u–P, its bulk law.
#[derive(Debug, Clone, Copy)]
pub struct FastLaw {
    /// The deviatoric Ī₁ law.
    pub law: IsochoricI1,
    /// Bulk law for mixed u–P (mean dilatation), if the kernel evaluates it.
    pub mixed: Option<Volumetric>,
}

/// Stiffness of one element, all 8 × 8 blocks: `k[b][i][k][a]` = K_ab(i, k) (a over lanes).
pub type ElemK = [[[Lanes; 3]; 3]; 8];

/// Node positions of one element, `x[i][a]`.
pub type ElemX = [Lanes; 3];

/// Deformation gradients of the eight Gauss points: `f[i][j][q]`.
#[inline(always)]
fn deformation_gradients<A: Arith>(e: &ElemSoa, x: &ElemX) -> [[Lanes; 3]; 3] {
    let mut f = [[[0.0; 8]; 3]; 3];
    for a in 0..8 {
        for i in 0..3 {
            let xa = x[i][a];
            for j in 0..3 {
                for q in 0..8 {
                    f[i][j][q] = A::fma(xa, e.gq[a][j][q], f[i][j][q]);
                }
            }
        }
    }
    f
}

/// Cofactor matrix lane-wise (as [`super::material::cofactor`]).
#[inline(always)]
fn cofactors(f: &[[Lanes; 3]; 3]) -> [[Lanes; 3]; 3] {
    let mut c = [[[0.0; 8]; 3]; 3];
    for i in 0..3 {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        for j in 0..3 {
            let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
            for q in 0..8 {
                c[i][j][q] = f[i1][j1][q] * f[i2][j2][q] - f[i1][j2][q] * f[i2][j1][q];
            }
        }
    }
    c
}

#[inline(always)]
fn determinants(f: &[[Lanes; 3]; 3], c: &[[Lanes; 3]; 3]) -> Lanes {
    std::array::from_fn(|q| {
        f[0][0][q] * c[0][0][q] + f[0][1][q] * c[0][1][q] + f[0][2][q] * c[0][2][q]
    })
}

/// First Gauss point with det F ≤ 0 (or not finite), with its det.
#[inline(always)]
fn first_inverted(j: &Lanes) -> Option<f64> {
    // Lane-wise compares and'ed (no early exit): 0 < J < ∞ also rejects NaN.
    let mut ok = true;
    for &v in j {
        ok &= (v > 0.0) & (v < f64::INFINITY);
    }
    if !ok {
        j.iter().copied().find(|&v| !(v > 0.0 && v.is_finite()))
    } else {
        None
    }
}

/// J^{-2/3} lane-wise: the Newton iteration of [`super::material::j_pow_minus_two_thirds`] on
/// every lane, `cbrt` for lanes far from J = 1.
#[inline(always)]
fn j_pow_minus_two_thirds(j: &Lanes) -> Lanes {
    let mut out = [0.0; 8];
    for q in 0..8 {
        let d = j[q] - 1.0;
        let mut y = 1.0 - d / 3.0 + (2.0 / 9.0) * d * d;
        for _ in 0..3 {
            y *= (4.0 - j[q] * y * y * y) / 3.0;
        }
        out[q] = y * y;
    }
    for q in 0..8 {
        if (j[q] - 1.0).abs() >= 0.25 {
            out[q] = super::material::j_pow_minus_two_thirds(j[q]);
        }
    }
    out
}

/// Admissibility of one element: Err(det) of the first inverted Gauss point.
#[inline(always)]
fn check_element<A: Arith>(e: &ElemSoa, x: &ElemX) -> Result<(), f64> {
    let f = deformation_gradients::<A>(e, x);
    let c = cofactors(&f);
    match first_inverted(&determinants(&f, &c)) {
        Some(det) => Err(det),
        None => Ok(()),
    }
}

/// One element: forces `force[i][a]` (set, not added), stiffness `k` if given (set), energy.
/// Err(det) if a Gauss point is inverted.
#[inline(always)]
fn element<A: Arith>(
    e: &ElemSoa,
    law: &FastLaw,
    x: &ElemX,
    force: &mut ElemX,
    k: Option<&mut ElemK>,
) -> Result<f64, f64> {
    let f = deformation_gradients::<A>(e, x);
    let cof = cofactors(&f);
    let jq = determinants(&f, &cof);
    if let Some(det) = first_inverted(&jq) {
        return Err(det);
    }
    let a = j_pow_minus_two_thirds(&jq);
    let mut i1 = [0.0; 8];
    for row in &f {
        for fij in row {
            for q in 0..8 {
                i1[q] = A::fma(fij[q], fij[q], i1[q]);
            }
        }
    }
    let mut inv_j = [0.0; 8];
    for q in 0..8 {
        inv_j[q] = 1.0 / jq[q];
    }
    // h = F⁻ᵀ = cof / J, D = ∂Ī₁/∂F = a (2F − ⅔ I₁ h).
    let mut h = [[[0.0; 8]; 3]; 3];
    let mut d = [[[0.0; 8]; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            for q in 0..8 {
                h[i][j][q] = cof[i][j][q] * inv_j[q];
                d[i][j][q] = a[q] * (2.0 * f[i][j][q] - (2.0 / 3.0) * i1[q] * h[i][j][q]);
            }
        }
    }
    let (mut w0, mut w1, mut w2) = ([0.0; 8], [0.0; 8], [0.0; 8]);
    for q in 0..8 {
        let dd = a[q] * i1[q] - 3.0;
        (w0[q], w1[q], w2[q]) = match law.law {
            IsochoricI1::NeoHookean { mu } => (0.5 * mu * dd, 0.5 * mu, 0.0),
            IsochoricI1::MooneyRivlin { c10, c20 } => {
                (c10 * dd + c20 * dd * dd, c10 + 2.0 * c20 * dd, 2.0 * c20)
            }
        };
    }
    let mut energy = 0.0;
    for q in 0..8 {
        energy += e.w[q] * w0[q];
    }
    // Mean dilatation: J̄ = Σ w J / V₀, p = U'(J̄).
    let (mut u1, mut u2) = (0.0, 0.0);
    if let Some(vol) = law.mixed {
        let mut v = 0.0;
        for q in 0..8 {
            v += e.w[q] * jq[q];
        }
        let (u, p, k2) = vol.u(v / e.v0 + e.dil_shift);
        energy += e.v0 * u;
        (u1, u2) = (p, k2);
    }
    // Force: f_a = −Σ_q P_q G_qa with P = w (W′ D + U′ cof).
    let mut p = [[[0.0; 8]; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            for q in 0..8 {
                p[i][j][q] = e.w[q] * A::fma(w1[q], d[i][j][q], u1 * cof[i][j][q]);
            }
        }
    }
    *force = [[0.0; 8]; 3];
    for q in 0..8 {
        for i in 0..3 {
            for j in 0..3 {
                let pij = -p[i][j][q];
                for b in 0..8 {
                    force[i][b] = A::fma(pij, e.ga[q][j][b], force[i][b]);
                }
            }
        }
    }
    let Some(k) = k else {
        return Ok(energy);
    };
    // Per Gauss point and node: u = D G, hv = h G (= F⁻ᵀG), and the factors of
    // K_ab(i,k) = Σ_q [u_ai pv_bk + hv_ai m_bk + hv_bi n_ak + δ_ik cd (G_a·G_b)] + c dv_ai dv_bk
    // with pv = w(W″u − ⅔W′hv), m = −(4/3)aW′w F G + U′wJ hv, n = ⅔aW′I₁w hv − U′wJ hv,
    // cd = 2aW′w, c = U″/V₀ and dv_a = Σ_q wJ hv_a (thesis Eq. 2.10's K_F, mean dilatation).
    let mut u = [[[0.0; 8]; 3]; 8];
    let mut hv = [[[0.0; 8]; 3]; 8];
    let mut pv = [[[0.0; 8]; 3]; 8];
    let mut m = [[[0.0; 8]; 3]; 8];
    let mut n = [[[0.0; 8]; 3]; 8];
    let mut cd = [0.0; 8];
    let mut dv = [[0.0; 8]; 3];
    for q in 0..8 {
        let mut fg = [[0.0; 8]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let g = &e.ga[q][j];
                for b in 0..8 {
                    u[q][i][b] = A::fma(d[i][j][q], g[b], u[q][i][b]);
                    hv[q][i][b] = A::fma(h[i][j][q], g[b], hv[q][i][b]);
                    fg[i][b] = A::fma(f[i][j][q], g[b], fg[i][b]);
                }
            }
        }
        let w = e.w[q];
        let wj = w * jq[q];
        let (cm, cn) = (
            -(4.0 / 3.0) * a[q] * w1[q] * w,
            (2.0 / 3.0) * a[q] * w1[q] * i1[q] * w,
        );
        cd[q] = 2.0 * a[q] * w1[q] * w;
        let (c2, c1) = (w * w2[q], -(2.0 / 3.0) * w * w1[q]);
        for i in 0..3 {
            for b in 0..8 {
                let hqb = hv[q][i][b];
                pv[q][i][b] = A::fma(c2, u[q][i][b], c1 * hqb);
                m[q][i][b] = A::fma(cm, fg[i][b], u1 * wj * hqb);
                n[q][i][b] = A::fma(cn, hqb, -(u1 * wj) * hqb);
                dv[i][b] = A::fma(wj, hqb, dv[i][b]);
            }
        }
    }
    let c = if law.mixed.is_some() { u2 / e.v0 } else { 0.0 };
    for (b, kb) in k.iter_mut().enumerate() {
        // Σ_q cd (G_a·G_b), the isotropic part of the diagonal entries.
        let mut gg = [0.0; 8];
        for q in 0..8 {
            for j in 0..3 {
                let s = cd[q] * e.ga[q][j][b];
                for a_ in 0..8 {
                    gg[a_] = A::fma(e.ga[q][j][a_], s, gg[a_]);
                }
            }
        }
        for i in 0..3 {
            for kk in 0..3 {
                let s = c * dv[kk][b];
                let mut acc: Lanes = std::array::from_fn(|a_| dv[i][a_] * s);
                if i == kk {
                    for a_ in 0..8 {
                        acc[a_] += gg[a_];
                    }
                }
                for q in 0..8 {
                    let (pb, mb, hb) = (pv[q][kk][b], m[q][kk][b], hv[q][i][b]);
                    for a_ in 0..8 {
                        let mut v = A::fma(u[q][i][a_], pb, acc[a_]);
                        v = A::fma(hv[q][i][a_], mb, v);
                        acc[a_] = A::fma(n[q][kk][a_], hb, v);
                    }
                }
                kb[i][kk] = acc;
            }
        }
    }
    Ok(energy)
}

/// What the element loop does with one element's results (forces, blocks, energy); it is
/// called inside the compiled copy, so it should be small and `#[inline]`.
pub(crate) trait Sink {
    /// Positions of element `ei`'s nodes, `x[i][a]`.
    fn gather(&self, ei: usize, x: &mut ElemX);
    fn add(&mut self, ei: usize, force: &ElemX, k: Option<&ElemK>);
}

/// Every element through `element`, results to `sink`; Err((element, det)) at the first
/// inverted one.
#[inline(always)]
fn run<A: Arith, S: Sink>(
    elems: &[ElemSoa],
    law: &FastLaw,
    want_k: bool,
    sink: &mut S,
) -> Result<f64, (usize, f64)> {
    let mut x = [[0.0; 8]; 3];
    let mut force = [[0.0; 8]; 3];
    let mut k: ElemK = [[[[0.0; 8]; 3]; 3]; 8];
    let mut energy = 0.0;
    for (ei, e) in elems.iter().enumerate() {
        sink.gather(ei, &mut x);
        let kk = want_k.then_some(&mut k);
        energy += element::<A>(e, law, &x, &mut force, kk).map_err(|d| (ei, d))?;
        sink.add(ei, &force, want_k.then_some(&k));
    }
    Ok(energy)
}

#[inline(always)]
fn run_check<A: Arith, S: Sink>(elems: &[ElemSoa], sink: &S) -> Result<(), (usize, f64)> {
    let mut x = [[0.0; 8]; 3];
    for (ei, e) in elems.iter().enumerate() {
        sink.gather(ei, &mut x);
        check_element::<A>(e, &x).map_err(|d| (ei, d))?;
    }
    Ok(())
}

fn run_portable<S: Sink>(
    elems: &[ElemSoa],
    law: &FastLaw,
    want_k: bool,
    sink: &mut S,
) -> Result<f64, (usize, f64)> {
    run::<Plain, S>(elems, law, want_k, sink)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_avx2<S: Sink>(
    elems: &[ElemSoa],
    law: &FastLaw,
    want_k: bool,
    sink: &mut S,
) -> Result<f64, (usize, f64)> {
    run::<Fused, S>(elems, law, want_k, sink)
}

fn check_portable<S: Sink>(elems: &[ElemSoa], sink: &S) -> Result<(), (usize, f64)> {
    run_check::<Plain, S>(elems, sink)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn check_avx2<S: Sink>(elems: &[ElemSoa], sink: &S) -> Result<(), (usize, f64)> {
    run_check::<Fused, S>(elems, sink)
}

/// Evaluate every element with the chosen kernel copy (falls back to the portable one when the
/// CPU lacks the features). Returns the energy, or (element, det) of an inverted element.
pub(crate) fn evaluate<S: Sink>(
    kernel: Kernel,
    elems: &[ElemSoa],
    law: &FastLaw,
    want_k: bool,
    sink: &mut S,
) -> Result<f64, (usize, f64)> {
    #[cfg(target_arch = "x86_64")]
    if kernel == Kernel::Avx2Fma && kernel.available() {
        // SAFETY: the CPU supports AVX2 and FMA (checked just above).
        return unsafe { run_avx2(elems, law, want_k, sink) };
    }
    let _ = kernel;
    run_portable(elems, law, want_k, sink)
}

/// No inverted Gauss point in any element (the chosen kernel copy); Err((element, det)).
pub(crate) fn check<S: Sink>(
    kernel: Kernel,
    elems: &[ElemSoa],
    sink: &S,
) -> Result<(), (usize, f64)> {
    #[cfg(target_arch = "x86_64")]
    if kernel == Kernel::Avx2Fma && kernel.available() {
        // SAFETY: the CPU supports AVX2 and FMA (checked just above).
        return unsafe { check_avx2(elems, sink) };
    }
    let _ = kernel;
    check_portable(elems, sink)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::hex8::CORNERS;
    use crate::fem::incompressibility::add_mean_dilatation;
    use crate::fem::tissue::add_element;
    use nalgebra::{Matrix3, Vector3};

    /// A skewed, tapered brick (reference) and a strongly deformed state of it: stretch,
    /// shear, a twist and node jitter, so F differs between Gauss points and J ranges over
    /// roughly 0.6–1.5 (both branches of J^{-2/3}).
    fn distorted() -> (Hex8Ref, Vec<Vector3<f64>>) {
        let rest: Vec<Vector3<f64>> = CORNERS
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let k = k as f64;
                Vector3::new(
                    0.011 * c[0] + 0.002 * c[1] * c[2] + 0.0007 * (k * 1.3).sin(),
                    0.008 * c[1] * (1.0 + 0.2 * c[0]) + 0.0005 * (k * 0.7).cos(),
                    0.006 * c[2] + 0.001 * c[0] + 0.0004 * (k * 2.1).sin(),
                )
            })
            .collect();
        let e = Hex8Ref::new([0, 1, 2, 3, 4, 5, 6, 7], &rest).unwrap();
        let x = rest
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let k = k as f64;
                let t = 0.3 * p.z / 0.006;
                let (s, c) = t.sin_cos();
                Vector3::new(
                    1.5 * (c * p.x - s * p.y) + 0.3 * p.z,
                    0.9 * (s * p.x + c * p.y) + 0.0012 * (k * 1.7).sin(),
                    1.1 * p.z + 0.2 * p.x + 0.0009 * (k * 0.9).cos(),
                )
            })
            .collect();
        (e, x)
    }

    /// Records what the kernel produced for one element.
    struct Keep {
        x: ElemX,
        force: ElemX,
        k: ElemK,
    }
    impl Sink for Keep {
        fn gather(&self, _: usize, x: &mut ElemX) {
            *x = self.x;
        }
        fn add(&mut self, _: usize, force: &ElemX, k: Option<&ElemK>) {
            self.force = *force;
            self.k = *k.unwrap();
        }
    }

    fn run_kernel(kernel: Kernel, law: &FastLaw, e: &Hex8Ref, x: &[Vector3<f64>]) -> (f64, Keep) {
        let mut keep = Keep {
            x: std::array::from_fn(|i| std::array::from_fn(|a| x[a][i])),
            force: [[0.0; 8]; 3],
            k: [[[[0.0; 8]; 3]; 3]; 8],
        };
        let energy = evaluate(kernel, &[ElemSoa::new(e)], law, true, &mut keep).unwrap();
        (energy, keep)
    }

    /// Largest difference over the largest magnitude, forces and blocks separately.
    fn rel_diff(a: &Keep, b: &Keep) -> (f64, f64) {
        let flat =
            |k: &ElemK| -> Vec<f64> { k.iter().flatten().flatten().flatten().copied().collect() };
        let rel = |u: &[f64], v: &[f64]| {
            let scale = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let diff = u
                .iter()
                .zip(v)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            diff / scale
        };
        let (fa, fb): (Vec<f64>, Vec<f64>) = (
            a.force.iter().flatten().copied().collect(),
            b.force.iter().flatten().copied().collect(),
        );
        (rel(&fa, &fb), rel(&flat(&a.k), &flat(&b.k)))
    }

    /// Energy, forces and blocks of two evaluations agree to 1e-12 relative (printed).
    fn assert_same(law: &FastLaw, what: &str, want: (f64, &Keep), got: (f64, &Keep)) {
        assert!(
            (got.0 - want.0).abs() <= 1e-12 * want.0.abs(),
            "{what}: energy {} vs {}",
            got.0,
            want.0
        );
        let (df, dk) = rel_diff(got.1, want.1);
        assert!(
            df < 1e-12 && dk < 1e-12,
            "{what}, {law:?}: forces {df:e}, blocks {dk:e}"
        );
        eprintln!("{what}, {law:?}: forces {df:e}, blocks {dk:e}");
    }

    fn laws() -> Vec<FastLaw> {
        let vol = Volumetric::from_poisson(6711.4, 0.49);
        let mut out = Vec::new();
        for law in [
            IsochoricI1::NeoHookean { mu: 6711.4 },
            IsochoricI1::MooneyRivlin {
                c10: 1037.0,
                c20: 486.0,
            },
        ] {
            out.push(FastLaw {
                law,
                mixed: Some(vol),
            });
            out.push(FastLaw { law, mixed: None });
        }
        out
    }

    #[test]
    fn the_test_element_is_distorted() {
        let (e, x) = distorted();
        let xs: [Vector3<f64>; 8] = std::array::from_fn(|a| x[a]);
        let dets: Vec<f64> = (0..8)
            .map(|q| e.deformation_gradient(&xs, q).determinant())
            .collect();
        let (lo, hi) = dets
            .iter()
            .fold((f64::MAX, 0.0f64), |(l, h), &d| (l.min(d), h.max(d)));
        assert!(lo > 0.0 && hi - lo > 0.05, "dets {dets:?}");
        eprintln!("det F at the Gauss points: {dets:?}");
        assert!(
            dets.iter().any(|d| (d - 1.0).abs() >= 0.25),
            "dets {dets:?}"
        );
    }

    /// The mean-dilatation tangent split for the damping: the bulk blocks plus the pressure's
    /// geometric blocks give the whole tangent; the bulk part is positive semi-definite, the
    /// geometric part indefinite (why it stays out of the Rayleigh damping).
    #[test]
    fn the_pressure_geometry_split_sums_to_the_tangent() {
        let (e, x) = distorted();
        let xs: [Vector3<f64>; 8] = std::array::from_fn(|a| x[a]);
        let fs: [Matrix3<f64>; 8] = std::array::from_fn(|q| e.deformation_gradient(&xs, q));
        let law = Volumetric::from_poisson(6711.4, 0.4999);
        let mut f = [Vector3::zeros(); 8];
        let mut whole = [Matrix3::zeros(); 36];
        let (_, p, _) =
            add_mean_dilatation(&e, &fs, &law, 0.0, &mut f, Some(&mut whole), None).unwrap();
        let (mut bulk, mut geo) = ([Matrix3::zeros(); 36], [Matrix3::zeros(); 36]);
        add_mean_dilatation(&e, &fs, &law, 0.0, &mut f, Some(&mut bulk), Some(&mut geo)).unwrap();
        let full = |blocks: &[Matrix3<f64>; 36]| {
            let mut m = nalgebra::DMatrix::<f64>::zeros(24, 24);
            let mut s = 0;
            for a in 0..8 {
                for b in a..8 {
                    for i in 0..3 {
                        for k in 0..3 {
                            m[(3 * a + i, 3 * b + k)] = blocks[s][(i, k)];
                            m[(3 * b + k, 3 * a + i)] = blocks[s][(i, k)];
                        }
                    }
                    s += 1;
                }
            }
            m
        };
        let (w, b, g) = (full(&whole), full(&bulk), full(&geo));
        let scale = w.amax();
        assert!((&b + &g - &w).amax() <= 1e-12 * scale);
        let eig = |m: nalgebra::DMatrix<f64>| m.symmetric_eigen().eigenvalues;
        let (eb, eg) = (eig(b), eig(g));
        assert!(p.abs() > 1.0, "the test state is dilated: p = {p} Pa");
        assert!(eb.min() >= -1e-9 * scale, "bulk part {}", eb.min());
        assert!(eg.min() < -1e-6 * eg.amax() && eg.max() > 1e-6 * eg.amax());
    }

    /// The regrouped kernel against the reference path (`add_element` + `add_mean_dilatation`,
    /// the laws' own Gauss-point code): same energy, forces and blocks to round-off.
    #[test]
    fn portable_kernel_matches_the_reference_path() {
        let (e, x) = distorted();
        let xs: [Vector3<f64>; 8] = std::array::from_fn(|a| x[a]);
        let fs: [Matrix3<f64>; 8] = std::array::from_fn(|q| e.deformation_gradient(&xs, q));
        for law in laws() {
            let mut forces = [Vector3::zeros(); 8];
            let mut kb = [Matrix3::zeros(); 36];
            let mut energy =
                add_element(&e, &fs, &law.law, None, &mut forces, Some(&mut kb)).unwrap();
            if let Some(v) = law.mixed {
                energy += add_mean_dilatation(&e, &fs, &v, 0.0, &mut forces, Some(&mut kb), None)
                    .unwrap()
                    .0;
            }
            let (en, got) = run_kernel(Kernel::Portable, &law, &e, &x);
            let mut want = Keep {
                x: got.x,
                force: std::array::from_fn(|i| std::array::from_fn(|a| forces[a][i])),
                k: [[[[0.0; 8]; 3]; 3]; 8],
            };
            let mut s = 0;
            for a in 0..8 {
                for b in a..8 {
                    for i in 0..3 {
                        for k in 0..3 {
                            want.k[b][i][k][a] = kb[s][(i, k)];
                            // The lower blocks are the transposes (K is symmetric).
                            want.k[a][k][i][b] = kb[s][(i, k)];
                        }
                    }
                    s += 1;
                }
            }
            assert_same(&law, "reference vs portable", (energy, &want), (en, &got));
        }
    }

    /// The AVX2 + FMA copy against the portable copy, both run explicitly: ≤ 1e-12 relative.
    #[test]
    fn dispatched_and_portable_kernels_agree() {
        if !Kernel::Avx2Fma.available() {
            eprintln!("skipped: this CPU has no AVX2 + FMA");
            return;
        }
        let (e, x) = distorted();
        for law in laws() {
            let (e1, p) = run_kernel(Kernel::Portable, &law, &e, &x);
            let (e2, v) = run_kernel(Kernel::Avx2Fma, &law, &e, &x);
            // Fused multiply–adds do round differently: the copies are not the same code.
            assert_same(&law, "portable vs AVX2 + FMA", (e1, &p), (e2, &v));
        }
    }

    #[test]
    fn both_copies_find_an_inverted_gauss_point() {
        let (e, mut x) = distorted();
        x[6] = x[0];
        x[6].x -= 0.003;
        for kernel in [Kernel::Portable, Kernel::Avx2Fma] {
            if !kernel.available() {
                continue;
            }
            let keep = Keep {
                x: std::array::from_fn(|i| std::array::from_fn(|a| x[a][i])),
                force: [[0.0; 8]; 3],
                k: [[[[0.0; 8]; 3]; 3]; 8],
            };
            let soa = [ElemSoa::new(&e)];
            let err = check(kernel, &soa, &keep).unwrap_err();
            assert_eq!(err.0, 0);
            assert!(err.1 <= 0.0, "det {}", err.1);
        }
    }
}
