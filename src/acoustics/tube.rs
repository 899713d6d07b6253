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
    let mut p: Vec<C64> = omegas
        .iter()
        .map(|&w| load_impedance(af, opts, w))
        .collect();
    let mut u = vec![C64::new(1.0, 0.0); n];
    // Per-length cache: cosh x, γ·sinh x, sinh x/γ for every frequency.
    let mut cache_len = f64::NAN;
    let (mut ch, mut gsh, mut shg) = (
        vec![C64::default(); n],
        vec![C64::default(); n],
        vec![C64::default(); n],
    );
    for s in af.sections.iter().rev() {
        if s.length_m != cache_len {
            cache_len = s.length_m;
            for k in 0..n {
                let x = props[k].sigma_over_c * s.length_m;
                let (e, ei) = (x.exp(), (-x).exp());
                let sh = (e - ei) * 0.5;
                ch[k] = (e + ei) * 0.5;
                gsh[k] = sh * props[k].gamma;
                shg[k] = sh / props[k].gamma;
            }
        }
        let zc = AIR_DENSITY * SOUND_SPEED / s.area_m2;
        let yc = 1.0 / zc;
        for k in 0..n {
            let (pk, uk) = (p[k], u[k]);
            p[k] = ch[k] * pk + gsh[k] * (uk * zc);
            u[k] = shg[k] * (pk * yc) + ch[k] * uk;
        }
    }
    omegas
        .iter()
        .zip(&u)
        .map(|(&w, &ug)| {
            if w > 0.0 {
                finite(ug.inv())
            } else {
                C64::new(1.0, 0.0)
            }
        })
        .collect()
}

/// H at a single frequency (used by the formant refinement).
pub fn transfer_function_at(af: &AreaFunction, opts: &TractOptions, f_hz: f64) -> C64 {
    transfer_function(af, opts, &[f_hz])[0]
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
