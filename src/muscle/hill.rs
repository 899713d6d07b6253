//! The Hill-type force–length law of the thesis (Eq. 2.7–2.9, after Morecki and Dang & Honda).
//!
//! F(l) = F_max (σ_act(ε) a + σ_pas(ε)), ε = (l − l0)/l0, with
//! σ_act = 1.161ε⁴ + 0.243ε³ − 1.376ε² + 0.235ε + 0.164 on −0.185 < ε < 0.49 and 0 outside;
//! σ_pas = 0 below l0, rising linearly to 0.015 at l = 1.25 l0, constant beyond.
//! The thesis cuts σ_act off abruptly; a force that jumps has no equilibrium at the jump, so the
//! cut-off is made continuous by a linear taper over the last `TAPER` of strain inside each end
//! (the force is still exactly 0 outside the range and exactly Eq. 2.7 inside the tapers).
//! [`HillLaw`] holds the two readings this model offers beside the thesis's: F_max as the peak
//! force ([`ActiveScale`]) and the shortening limb continued ([`ShorteningLimb`]).

/// Lower end of Eq. 2.7's range of strain ε (shortening).
pub const EPS_MIN: f64 = -0.185;
/// Upper end of Eq. 2.7's range of strain ε (lengthening).
pub const EPS_MAX: f64 = 0.49;
/// Width in strain of the linear tapers that make the cut-offs of σ_act continuous.
pub const TAPER: f64 = 0.02;
/// The plateau of σ_pas (Eq. 2.9, fraction of F_max).
pub const PASSIVE_MAX: f64 = 0.015;
/// Strain at which σ_pas reaches [`PASSIVE_MAX`] (l = 1.25 l0).
pub const PASSIVE_STRAIN: f64 = 0.25;
/// The largest value of the Eq. 2.7 polynomial on its range (at ε ≈ 0.0886).
pub const SIGMA_PEAK: f64 = 0.174_260_01;

/// What F_max means in Eq. 2.8, F_act = F_max σ_act a.
///
/// The thesis's text (§2.4) says a = 1 "generates maximum force", i.e. F_max at the optimal
/// length, but Eq. 2.7 as printed peaks at σ_act ≈ 0.174, so F_max σ_act a delivers at most
/// 17 % of F_max. The F_max values are maximal isometric forces from the literature (thesis
/// §2.4, after [54, 78]; ArtiSynth's MuscleMaxForce), and thesis Table 5.2's forces (SG 10 N of
/// /o/, IL 4.2 N of /a/) exceed 0.174 F_max of those muscles — so the polynomial is read as a
/// force–length *shape* and normalised to its peak.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ActiveScale {
    /// σ_act / σ_peak: a = 1 at the optimal length gives F_max (the default).
    #[default]
    Peak,
    /// Eq. 2.7 as printed: a = 1 gives at most 0.174 F_max.
    Thesis,
}

impl ActiveScale {
    /// The factor applied to Eq. 2.7's σ_act.
    pub fn gain(self) -> f64 {
        match self {
            ActiveScale::Peak => 1.0 / SIGMA_PEAK,
            ActiveScale::Thesis => 1.0,
        }
    }
}

/// Eq. 2.7 polynomial and its derivative.
#[inline]
pub fn sigma_poly(e: f64) -> (f64, f64) {
    let s = (((1.161 * e + 0.243) * e - 1.376) * e + 0.235) * e + 0.164;
    let d = ((4.0 * 1.161 * e + 3.0 * 0.243) * e - 2.0 * 1.376) * e + 0.235;
    (s, d)
}

/// Where the active force ends on the shortening side (ε < 0).
///
/// The thesis sets σ_act = 0 below ε = −0.185, the edge of the strain range over which Eq. 2.7
/// was fitted to Morecki's data; at that edge the polynomial still gives 42 % of its peak, so the
/// force falls off a cliff (here a linear taper over 0.02 of strain). Skeletal muscle keeps
/// producing active force down to ≈ 0.6 of its optimal length (Gordon, Huxley & Julian 1966,
/// J. Physiol. 184: the ascending limb reaches zero at 1.27 µm of 2.0–2.25 µm sarcomeres), so
/// the tongue's extrinsic fibres, which shorten by 15–25 % in high and back vowels, stall at the
/// cliff. `Extended` continues Eq. 2.7 below −0.185 down to its own zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ShorteningLimb {
    /// Eq. 2.7 continued to its zero at ε = [`EPS_ZERO`] (the default).
    #[default]
    Extended,
    /// The thesis's cut-off at ε = −0.185 (tapered over [`TAPER`]).
    Thesis,
}

/// The zero of the Eq. 2.7 polynomial below its fitted range (ε ≈ −0.2717).
pub const EPS_ZERO: f64 = -0.271_727_525_973_633;

/// The active force–length law of one muscle: Eq. 2.7 scaled by [`ActiveScale`], cut off on
/// the shortening side as [`ShorteningLimb`] says and at ε = 0.49 on the lengthening side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HillLaw {
    /// Factor on Eq. 2.7.
    pub gain: f64,
    /// Lower end of the active range (strain).
    pub eps_min: f64,
    /// Width of the taper at `eps_min` (0: none, the polynomial is 0 at the end already).
    pub taper_min: f64,
}

impl Default for HillLaw {
    fn default() -> Self {
        HillLaw::new(ActiveScale::default(), ShorteningLimb::default())
    }
}

impl HillLaw {
    /// The law of one reading of F_max and one shortening limb.
    pub fn new(scale: ActiveScale, limb: ShorteningLimb) -> HillLaw {
        let (eps_min, taper_min) = match limb {
            ShorteningLimb::Extended => (EPS_ZERO, 0.0),
            ShorteningLimb::Thesis => (EPS_MIN, TAPER),
        };
        HillLaw {
            gain: scale.gain(),
            eps_min,
            taper_min,
        }
    }

    /// The thesis's law exactly (Eq. 2.7 as printed, cut at −0.185).
    pub fn thesis() -> HillLaw {
        HillLaw::new(ActiveScale::Thesis, ShorteningLimb::Thesis)
    }

    /// Active stress gain·σ_act(ε) with continuous cut-offs, and its derivative.
    #[inline]
    pub fn active(&self, e: f64) -> (f64, f64) {
        if e <= self.eps_min || e >= EPS_MAX {
            return (0.0, 0.0);
        }
        let (s, d) = sigma_poly(e);
        let (s, d) = if e < self.eps_min + self.taper_min {
            let t = (e - self.eps_min) / self.taper_min;
            (s * t, d * t + s / self.taper_min)
        } else if e > EPS_MAX - TAPER {
            let t = (EPS_MAX - e) / TAPER;
            (s * t, d * t - s / TAPER)
        } else {
            (s, d)
        };
        (self.gain * s, self.gain * d)
    }

    /// ∫₀^ε σ dε′ for σ = a·active + σ_pas, exact: by the antiderivatives of Eq. 2.7 and 2.9
    /// where no taper or cut-off intervenes, otherwise by [`HillLaw::integral_quadrature`].
    #[inline]
    pub fn integral(&self, e: f64, a: f64) -> f64 {
        if e <= self.eps_min + self.taper_min || e >= EPS_MAX - TAPER {
            return self.integral_quadrature(e, a);
        }
        let act = ((((1.161 / 5.0 * e + 0.243 / 4.0) * e - 1.376 / 3.0) * e + 0.235 / 2.0) * e
            + 0.164)
            * e;
        self.gain * a * act + passive_integral(e)
    }

    /// The same integral for any ε: every piece is a polynomial of degree ≤ 5, integrated by
    /// 4-point Gauss–Legendre (exact to degree 7) between break points.
    pub fn integral_quadrature(&self, e: f64, a: f64) -> f64 {
        let breaks = [
            self.eps_min,
            self.eps_min + self.taper_min,
            0.0,
            PASSIVE_STRAIN,
            EPS_MAX - TAPER,
            EPS_MAX,
        ];
        let f = |x: f64| a * self.active(x).0 + sigma_passive(x).0;
        let (lo, hi, sign) = if e >= 0.0 {
            (0.0, e, 1.0)
        } else {
            (e, 0.0, -1.0)
        };
        let mut pts = [0.0; 8];
        let mut np = 1;
        pts[0] = lo;
        for &b in breaks.iter().filter(|&&b| b > lo && b < hi) {
            pts[np] = b;
            np += 1;
        }
        pts[np] = hi;
        np += 1;
        let mut sum = 0.0;
        for w in pts[..np].windows(2) {
            let (m, h) = (0.5 * (w[0] + w[1]), 0.5 * (w[1] - w[0]));
            for k in 0..4 {
                sum += GAUSS_W[k] * h * f(m + h * GAUSS_X[k]);
            }
        }
        // Outside the last break f is constant (or 0), so Gauss is exact there too.
        sign * sum
    }
}

const GAUSS_X: [f64; 4] = [
    -0.861_136_311_594_052_6,
    -0.339_981_043_584_856_3,
    0.339_981_043_584_856_3,
    0.861_136_311_594_052_6,
];
const GAUSS_W: [f64; 4] = [
    0.347_854_845_137_453_9,
    0.652_145_154_862_546_1,
    0.652_145_154_862_546_1,
    0.347_854_845_137_453_9,
];

/// ∫₀^ε σ_pas dε′ (Eq. 2.9).
fn passive_integral(e: f64) -> f64 {
    let slope = PASSIVE_MAX / PASSIVE_STRAIN;
    if e <= 0.0 {
        0.0
    } else if e < PASSIVE_STRAIN {
        0.5 * slope * e * e
    } else {
        0.5 * PASSIVE_MAX * PASSIVE_STRAIN + PASSIVE_MAX * (e - PASSIVE_STRAIN)
    }
}

/// The thesis's active stress (Eq. 2.7 as printed, cut at −0.185 and 0.49) and dσ/dε.
#[inline]
pub fn sigma_active(e: f64) -> (f64, f64) {
    HillLaw::thesis().active(e)
}

/// Passive stress (Eq. 2.9, normalised by F_max) and its derivative.
#[inline]
pub fn sigma_passive(e: f64) -> (f64, f64) {
    if e <= 0.0 {
        (0.0, 0.0)
    } else if e < PASSIVE_STRAIN {
        (
            PASSIVE_MAX * e / PASSIVE_STRAIN,
            PASSIVE_MAX / PASSIVE_STRAIN,
        )
    } else {
        (PASSIVE_MAX, 0.0)
    }
}

/// ∫₀^ε (a σ_act + σ_pas) dε′ of the thesis's law.
#[inline]
pub fn sigma_integral(e: f64, a: f64) -> f64 {
    HillLaw::thesis().integral(e, a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq_2_7_values() {
        assert!((sigma_active(0.0).0 - 0.164).abs() < 1e-12);
        let e: f64 = 0.1;
        let want = 1.161 * e.powi(4) + 0.243 * e.powi(3) - 1.376 * e * e + 0.235 * e + 0.164;
        assert!((sigma_active(e).0 - want).abs() < 1e-12);
        assert_eq!(sigma_active(-0.2).0, 0.0);
        assert_eq!(sigma_active(0.5).0, 0.0);
    }

    #[test]
    fn sigma_peak_is_the_polynomial_maximum() {
        let (mut best, mut at) = (0.0, 0.0);
        for k in 0..=200_000 {
            let e = EPS_MIN + (EPS_MAX - EPS_MIN) * k as f64 / 200_000.0;
            let s = sigma_poly(e).0;
            if s > best {
                (best, at) = (s, e);
            }
        }
        assert!((best - SIGMA_PEAK).abs() < 1e-7, "peak {best} at {at}");
        assert!((at - 0.0886).abs() < 1e-3, "peak at ε = {at}");
        assert!(sigma_poly(at).1.abs() < 1e-4);
        assert!((ActiveScale::Peak.gain() * best - 1.0).abs() < 1e-6);
    }

    #[test]
    fn extended_limb_continues_eq_2_7_to_its_zero() {
        assert!(sigma_poly(EPS_ZERO).0.abs() < 1e-12);
        let law = HillLaw::new(ActiveScale::Peak, ShorteningLimb::Extended);
        // Eq. 2.7 (scaled) on the whole extended range, 0 below.
        for &e in &[-0.27, -0.25, -0.2, -0.185, -0.1, 0.0, 0.3] {
            let want = sigma_poly(e).0 / SIGMA_PEAK;
            assert!((law.active(e).0 - want).abs() < 1e-12, "at {e}");
        }
        assert_eq!(law.active(-0.28).0, 0.0);
        // Continuous at the zero (no jump for Newton to straddle).
        assert!(law.active(EPS_ZERO + 1e-9).0 < 1e-8);
        // The thesis's law is zero there.
        assert_eq!(sigma_active(-0.2).0, 0.0);
        for &e in &[-0.26, -0.2, 0.05, 0.3] {
            let h = 1e-7;
            let d = (law.active(e + h).0 - law.active(e - h).0) / (2.0 * h);
            assert!((d - law.active(e).1).abs() < 1e-5, "slope at {e}");
            let di = (law.integral(e + h, 0.6) - law.integral(e - h, 0.6)) / (2.0 * h);
            let s = 0.6 * law.active(e).0 + sigma_passive(e).0;
            assert!((di - s).abs() < 1e-6, "integral at {e}: {di} vs {s}");
        }
    }

    #[test]
    fn passive_eq_2_9() {
        assert_eq!(sigma_passive(-0.1).0, 0.0);
        assert!((sigma_passive(0.125).0 - 0.0075).abs() < 1e-15);
        assert!((sigma_passive(0.6).0 - 0.015).abs() < 1e-15);
    }

    #[test]
    fn closed_form_integral_matches_quadrature() {
        for k in 0..=200 {
            let e = -0.3 + 0.9 * k as f64 / 200.0;
            for a in [0.0, 0.3, 1.0] {
                for law in [
                    HillLaw::thesis(),
                    HillLaw::new(ActiveScale::Peak, ShorteningLimb::Extended),
                ] {
                    let (c, g) = (law.integral(e, a), law.integral_quadrature(e, a));
                    assert!((c - g).abs() < 1e-13, "ε {e} a {a}: {c} vs {g}");
                }
            }
        }
    }

    #[test]
    fn derivatives_and_integral_consistent() {
        for &e in &[-0.18, -0.17, -0.1, 0.05, 0.2, 0.3, 0.48, 0.6] {
            let h = 1e-7;
            let d = (sigma_active(e + h).0 - sigma_active(e - h).0) / (2.0 * h);
            assert!((d - sigma_active(e).1).abs() < 1e-5, "at {e}");
            let a = 0.7;
            let di = (sigma_integral(e + h, a) - sigma_integral(e - h, a)) / (2.0 * h);
            let s = a * sigma_active(e).0 + sigma_passive(e).0;
            assert!((di - s).abs() < 1e-6, "integral at {e}: {di} vs {s}");
        }
    }
}
