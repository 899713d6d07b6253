//! Chain-matrix (transmission-line) model of the tube sequence (Sondhi & Schroeter 1987).
//!
//! Each section maps the (pressure, volume velocity) at its lip-side end to its glottis-side
//! end: `[P_in; U_in] = K [P_out; U_out]`, `K = [[cosh x, Zc·γ·sinh x], [sinh x/(Zc·γ), cosh x]]`
//! with `x = σl/c` and `Zc = ρc/A`. The glottis is an ideal flow source (closed, infinite
//! impedance); the lips see `P = Z_load·U`. Then `H = U_lips/U_glottis = 1/(C·Z_load + D)`.
use super::area::{AreaFunction, Section};
use super::losses::{propagation, radiation_impedance, Propagation, TractOptions};
use super::{AIR_DENSITY, C64, SOUND_SPEED};
use std::f64::consts::PI;

/// A 2×2 complex chain (ABCD) matrix, row-major.
pub type Chain = [[C64; 2]; 2];

/// `n` frequencies `f_max·k/n`, k = 1..=n (no 0 Hz: the lossy σ is singular there).
pub fn frequency_grid(f_max_hz: f64, n: usize) -> Vec<f64> {
    (1..=n).map(|k| f_max_hz * k as f64 / n as f64).collect()
}

/// ABCD matrix of one section at one frequency. Its determinant is cosh² − sinh² = 1 for any
/// loss setting: the section is reciprocal.
pub fn section_matrix(s: &Section, p: &Propagation) -> Chain {
    let x = p.sigma_over_c * s.length_m;
    let (ch, sh) = (x.cosh(), x.sinh());
    let zc = AIR_DENSITY * SOUND_SPEED / s.area_m2;
    [[ch, sh * p.gamma * zc], [sh / (p.gamma * zc), ch]]
}

/// Product of two chain matrices.
pub fn chain_mul(a: &Chain, b: &Chain) -> Chain {
    [
        [
            a[0][0] * b[0][0] + a[0][1] * b[1][0],
            a[0][0] * b[0][1] + a[0][1] * b[1][1],
        ],
        [
            a[1][0] * b[0][0] + a[1][1] * b[1][0],
            a[1][0] * b[0][1] + a[1][1] * b[1][1],
        ],
    ]
}

/// Whole-tract chain matrix K₁K₂…K_N (glottis → lips) at `f_hz` (> 0).
pub fn chain_matrix(af: &AreaFunction, opts: &TractOptions, f_hz: f64) -> Chain {
    let p = propagation(2.0 * PI * f_hz, opts);
    let one = C64::new(1.0, 0.0);
    let zero = C64::new(0.0, 0.0);
    af.sections
        .iter()
        .fold([[one, zero], [zero, one]], |acc, s| {
            chain_mul(&acc, &section_matrix(s, &p))
        })
}

/// Load at the lips: Flanagan radiation impedance of the last section, or 0 (ideal open end).
pub fn load_impedance(af: &AreaFunction, opts: &TractOptions, omega: f64) -> C64 {
    match (opts.radiation, af.sections.last()) {
        (true, Some(last)) => radiation_impedance(omega, last.area_m2),
        _ => C64::new(0.0, 0.0),
    }
}

/// Volume-velocity transfer function H(f) = U_lips/U_glottis on `freqs_hz`.
///
/// Runs the state `[P; U]` from the lips (U = 1, P = Z_load) back to the glottis, one section
/// at a time for all frequencies at once; cosh/sinh are computed once per distinct section
/// length, because σ and γ do not depend on area in the S&S model. 0 Hz gives H = 1.
pub fn transfer_function(af: &AreaFunction, opts: &TractOptions, freqs_hz: &[f64]) -> Vec<C64> {
    let n = freqs_hz.len();
    let omegas: Vec<f64> = freqs_hz.iter().map(|f| 2.0 * PI * f.max(0.0)).collect();
    let props: Vec<Propagation> = omegas.iter().map(|&w| propagation(w, opts)).collect();
    let inv_gamma: Vec<C64> = props.iter().map(|p| p.gamma.inv()).collect();
    // State and per-length coefficients as separate real arrays (structure of arrays), so the
    // inner loop over frequencies vectorises.
    let zl: Vec<C64> = omegas
        .iter()
        .map(|&w| load_impedance(af, opts, w))
        .collect();
    let mut st = [
        zl.iter().map(|z| z.re).collect(),
        zl.iter().map(|z| z.im).collect(),
        vec![1.0; n],
        vec![0.0; n],
    ];
    let mut co: [Vec<f64>; 6] = std::array::from_fn(|_| vec![0.0; n]);
    let mut cache_len = f64::NAN;
    for s in af.sections.iter().rev() {
        if s.length_m != cache_len {
            cache_len = s.length_m;
            for (k, p) in props.iter().enumerate() {
                let x = p.sigma_over_c * s.length_m;
                let e = x.exp();
                let ei = e.inv();
                let (ch, sh) = ((e + ei) * 0.5, (e - ei) * 0.5);
                let (gsh, shg) = (sh * p.gamma, sh * inv_gamma[k]);
                [co[0][k], co[1][k], co[2][k], co[3][k], co[4][k], co[5][k]] =
                    [ch.re, ch.im, gsh.re, gsh.im, shg.re, shg.im];
            }
        }
        let zc = AIR_DENSITY * SOUND_SPEED / s.area_m2;
        step(&mut st, &co, zc, 1.0 / zc);
    }
    (0..n)
        .map(|k| {
            if omegas[k] > 0.0 {
                finite(C64::new(st[2][k], st[3][k]).inv())
            } else {
                C64::new(1.0, 0.0)
            }
        })
        .collect()
}

/// One section for all frequencies: `p ← ch·p + Zc·γsh·u`, `u ← (sh/γ)/Zc·p + ch·u`.
fn step(st: &mut [Vec<f64>; 4], co: &[Vec<f64>; 6], zc: f64, yc: f64) {
    let [pr, pi, ur, ui] = st;
    let n = pr.len();
    let (pr, pi, ur, ui) = (&mut pr[..n], &mut pi[..n], &mut ur[..n], &mut ui[..n]);
    let (cr, ci, gr, gi, sr, si) = (
        &co[0][..n],
        &co[1][..n],
        &co[2][..n],
        &co[3][..n],
        &co[4][..n],
        &co[5][..n],
    );
    for k in 0..n {
        let (a, b, c, d) = (pr[k], pi[k], ur[k], ui[k]);
        let (gzr, gzi) = (gr[k] * zc, gi[k] * zc);
        let (syr, syi) = (sr[k] * yc, si[k] * yc);
        pr[k] = cr[k] * a - ci[k] * b + gzr * c - gzi * d;
        pi[k] = cr[k] * b + ci[k] * a + gzr * d + gzi * c;
        ur[k] = syr * a - syi * b + cr[k] * c - ci[k] * d;
        ui[k] = syr * b + syi * a + cr[k] * d + ci[k] * c;
    }
}

/// H at a single frequency, the same recursion as [`transfer_function`] without allocation
/// (the formant refinement calls it a few hundred times per tract).
pub fn transfer_function_at(af: &AreaFunction, opts: &TractOptions, f_hz: f64) -> C64 {
    let w = 2.0 * PI * f_hz;
    if w.is_nan() || w <= 0.0 {
        return C64::new(1.0, 0.0);
    }
    let pr = propagation(w, opts);
    let (mut p, mut u) = (load_impedance(af, opts, w), C64::new(1.0, 0.0));
    let (mut cache_len, mut ch, mut gsh, mut shg) = (f64::NAN, u, u, u);
    for s in af.sections.iter().rev() {
        if s.length_m != cache_len {
            cache_len = s.length_m;
            let e = (pr.sigma_over_c * s.length_m).exp();
            let sh = (e - e.inv()) * 0.5;
            (ch, gsh, shg) = ((e + e.inv()) * 0.5, sh * pr.gamma, sh / pr.gamma);
        }
        let zc = AIR_DENSITY * SOUND_SPEED / s.area_m2;
        (p, u) = (ch * p + gsh * (u * zc), shg * (p / zc) + ch * u);
    }
    finite(u.inv())
}

/// Sound pressure at `distance_m` in front of the lips per unit glottal volume velocity,
/// P(r)/U_g = H · jωρ/(4πr) · e^(−jωr/c): the lips as a simple (monopole) source in free field
/// (Flanagan 1972), the radiation characteristic used for synthesis.
pub fn pressure_at_distance(
    af: &AreaFunction,
    opts: &TractOptions,
    freqs_hz: &[f64],
    distance_m: f64,
) -> Vec<C64> {
    transfer_function(af, opts, freqs_hz)
        .into_iter()
        .zip(freqs_hz)
        .map(|(h, &f)| {
            let w = 2.0 * PI * f;
            let delay = C64::new(0.0, -w * distance_m / SOUND_SPEED).exp();
            h * C64::new(0.0, w * AIR_DENSITY / (4.0 * PI * distance_m)) * delay
        })
        .collect()
}

/// An exact pole (D = 0 in the lossless, ideally open case) would give ∞; cap it instead.
fn finite(z: C64) -> C64 {
    if z.re.is_finite() && z.im.is_finite() {
        z
    } else {
        C64::new(1e300, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The vectorised and the single-frequency paths are the same recursion; the explicit
    /// matrix product K₁…K_N gives the same H = 1/(C·Z_L + D).
    #[test]
    fn three_paths_agree() {
        let af =
            AreaFunction::from_cm(&[(0.5, 2.0), (0.5, 0.3), (0.7, 6.0), (0.3, 6.0), (2.0, 3.3)])
                .unwrap();
        for opts in [TractOptions::default(), TractOptions::lossless(false)] {
            let grid = frequency_grid(5000.0, 37);
            for (h, &f) in transfer_function(&af, &opts, &grid).iter().zip(&grid) {
                let k = chain_matrix(&af, &opts, f);
                let zl = load_impedance(&af, &opts, 2.0 * PI * f);
                let want = (k[1][0] * zl + k[1][1]).inv();
                assert!((h - want).norm() < 1e-9 * want.norm(), "{f}: {h} vs {want}");
                assert!((transfer_function_at(&af, &opts, f) - want).norm() < 1e-9 * want.norm());
            }
        }
        assert_eq!(
            transfer_function(&af, &TractOptions::default(), &[0.0])[0],
            C64::new(1.0, 0.0)
        );
    }
}
