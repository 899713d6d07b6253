//! Vowel synthesis: Rosenberg glottal flow pulses filtered by the tract's pressure response
//! (H(f)·jωρ/4πr, the radiated sound) by spectral multiplication, i.e. the impulse response
//! designed from the same chain-matrix H(f) used for formants, so audio and table agree.
use super::area::AreaFunction;
use super::fft::fft_in_place;
use super::losses::TractOptions;
use super::tube::transfer_function;
use super::{AIR_DENSITY, C64};
use crate::error::{GlossaError, Result};
use crate::rng::SplitMix64;
use std::f64::consts::PI;

/// Glottal-source and output settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SynthParams {
    /// Mean fundamental frequency, Hz.
    pub f0_hz: f64,
    /// Output length, s.
    pub duration_s: f64,
    /// Output sample rate, Hz (16 000 or 44 100 in the CLI).
    pub sample_rate: u32,
    /// Period-to-period jitter, fraction of the period (uniform ±), e.g. 0.005.
    pub jitter: f64,
    /// Seed of the jitter sequence: same seed → same samples.
    pub seed: u64,
}

impl Default for SynthParams {
    fn default() -> Self {
        SynthParams {
            f0_hz: 120.0,
            duration_s: 1.0,
            sample_rate: 16_000,
            jitter: 0.005,
            seed: 7,
        }
    }
}

/// Peak level of the normalised output (−0.9 dBFS): leaves room for 16-bit rounding.
pub const PEAK: f64 = 0.9;
/// Longest synthesis accepted, s (keeps the single FFT below 2²¹ points at 44.1 kHz).
pub const MAX_DURATION_S: f64 = 30.0;

impl SynthParams {
    fn check(&self) -> Result<()> {
        let bad = |m: String| Err(GlossaError::Invalid(m));
        if !(self.f0_hz.is_finite() && (20.0..=1000.0).contains(&self.f0_hz)) {
            return bad(format!("f0 {} Hz out of range 20..1000", self.f0_hz));
        }
        if !(self.duration_s.is_finite()
            && self.duration_s > 0.0
            && self.duration_s <= MAX_DURATION_S)
        {
            return bad(format!(
                "duration {} s out of range (0, {MAX_DURATION_S}]",
                self.duration_s
            ));
        }
        if !(8000..=192_000).contains(&self.sample_rate) {
            return bad(format!(
                "sample rate {} Hz out of range 8000..192000",
                self.sample_rate
            ));
        }
        if !(self.jitter.is_finite() && (0.0..0.2).contains(&self.jitter)) {
            return bad(format!("jitter {} out of range [0, 0.2)", self.jitter));
        }
        Ok(())
    }
}

/// Rosenberg (1971) glottal flow, shape "C": rise ½(1 − cos πt/T_p) over T_p = 0.40·T0, fall
/// cos(π(t − T_p)/2T_n) over T_n = 0.16·T0, closed for the rest. Peak 1 (arbitrary units);
/// 20 ms raised-cosine onset and offset avoid clicks.
pub fn glottal_flow(p: &SynthParams) -> Vec<f64> {
    let fs = p.sample_rate as f64;
    let n = (p.duration_s * fs).round() as usize;
    let mut out = vec![0.0; n];
    let mut rng = jitter_stream(p.seed);
    let mut start = 0.0; // s
    let total = n as f64 / fs;
    while start < total {
        let t0 = (1.0 + p.jitter * rng.signed()) / p.f0_hz;
        let (tp, tn) = (OPEN_FRACTION * t0, CLOSING_FRACTION * t0);
        let i0 = (start * fs).ceil() as usize;
        let i1 = (((start + tp + tn) * fs).ceil() as usize).min(n);
        for (i, v) in out.iter_mut().enumerate().take(i1).skip(i0) {
            *v = rosenberg((i as f64 / fs - start) / t0);
        }
        start += t0;
    }
    let ramp = ((0.02 * fs) as usize).min(n / 2);
    for i in 0..ramp {
        let g = 0.5 * (1.0 - (PI * i as f64 / ramp as f64).cos());
        out[i] *= g;
        out[n - 1 - i] *= g;
    }
    out
}

/// Rosenberg's opening phase, fraction of the period (T_p = 0.40·T0).
pub const OPEN_FRACTION: f64 = 0.40;
/// Rosenberg's closing phase, fraction of the period (T_n = 0.16·T0).
pub const CLOSING_FRACTION: f64 = 0.16;

/// One Rosenberg (1971) "C" pulse at `phase` (fraction of the period, [0, 1)): rise
/// ½(1 − cos πφ/φ_p), fall cos(π(φ − φ_p)/2φ_n), closed after; peak 1.
pub fn rosenberg(phase: f64) -> f64 {
    let (tp, tn) = (OPEN_FRACTION, CLOSING_FRACTION);
    if phase < 0.0 || phase >= tp + tn {
        0.0
    } else if phase < tp {
        0.5 * (1.0 - (PI * phase / tp).cos())
    } else {
        (PI * (phase - tp) / (2.0 * tn)).cos().max(0.0)
    }
}

/// The [`SplitMix64`] stream of the glottal jitter under a seed (record 0 of the seed).
pub(crate) fn jitter_stream(seed: u64) -> SplitMix64 {
    SplitMix64::for_record(seed, 0)
}

/// The [`SplitMix64`] stream of the noise sources under a seed (record 1 of the seed).
pub(crate) fn noise_stream(seed: u64) -> SplitMix64 {
    SplitMix64::for_record(seed, 1)
}

/// Synthesises the vowel of `af`: returns samples normalised to peak [`PEAK`], finite.
///
/// Y(f) = U_g(f) · H(f) · jωρ/(4π·1 m): pressure at 1 m (free-field monopole, Flanagan 1972)
/// without the 2.9 ms travel delay. One FFT of the padded source (≥ 0.2 s of tail so the
/// decaying response does not wrap), multiply by the exact H at every bin, inverse FFT.
pub fn synthesize(af: &AreaFunction, opts: &TractOptions, p: &SynthParams) -> Result<Vec<f64>> {
    p.check()?;
    let fs = p.sample_rate as f64;
    let src = glottal_flow(p);
    let n = src.len();
    let m = (n + (0.2 * fs) as usize).next_power_of_two();
    let mut x: Vec<C64> = src
        .iter()
        .map(|&v| C64::new(v, 0.0))
        .chain(std::iter::repeat(C64::default()))
        .take(m)
        .collect();
    fft_in_place(&mut x, false);
    let freqs: Vec<f64> = (1..=m / 2).map(|k| k as f64 * fs / m as f64).collect();
    let h = transfer_function(af, opts, &freqs);
    x[0] = C64::default(); // jω radiation: no DC pressure
    for k in 1..=m / 2 {
        let w = 2.0 * PI * freqs[k - 1];
        let y = x[k] * h[k - 1] * C64::new(0.0, w * AIR_DENSITY / (4.0 * PI));
        if k == m / 2 {
            x[k] = C64::new(y.re, 0.0);
        } else {
            x[k] = y;
            x[m - k] = y.conj();
        }
    }
    fft_in_place(&mut x, true);
    let mut y: Vec<f64> = x[..n].iter().map(|v| v.re).collect();
    let peak = y.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if !(peak.is_finite() && peak > 0.0) {
        return Err(GlossaError::Solver(format!(
            "synthesis produced peak {peak}"
        )));
    }
    y.iter_mut().for_each(|v| *v *= PEAK / peak);
    Ok(y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn source_is_deterministic_periodic_and_bounded() {
        let p = SynthParams {
            jitter: 0.0,
            duration_s: 0.1,
            ..Default::default()
        };
        let g = glottal_flow(&p);
        assert_eq!(g.len(), 1600);
        assert!(g.iter().all(|v| (0.0..=1.0).contains(v)));
        // Mid-signal, one period (16000/120 = 133.3 samples) later the flow repeats.
        let (a, b) = (g[800], g[800 + 133]);
        assert!((a - b).abs() < 0.1, "{a} {b}");
        let pj = SynthParams {
            duration_s: 0.1,
            ..Default::default()
        };
        assert_eq!(glottal_flow(&pj), glottal_flow(&pj));
        assert_ne!(glottal_flow(&pj), g);
    }

    #[test]
    fn rejects_bad_params() {
        let af = AreaFunction::uniform(17.5, 3.0, 10).unwrap();
        let o = TractOptions::default();
        for p in [
            SynthParams {
                f0_hz: f64::NAN,
                ..Default::default()
            },
            SynthParams {
                duration_s: 0.0,
                ..Default::default()
            },
            SynthParams {
                sample_rate: 100,
                ..Default::default()
            },
        ] {
            assert!(synthesize(&af, &o, &p).is_err());
        }
    }
}
