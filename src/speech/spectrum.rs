#![warn(missing_docs)]
//! Spectral measures of a stretch of the synthesised sound, for the consonants' reports: a
//! Hann-windowed power spectrum, band energies and their balance, the centre of gravity, the
//! strongest peak below a frequency and the periodicity (normalised autocorrelation).
use crate::acoustics::fft::fft_in_place;
use crate::acoustics::C64;

/// Power spectrum of `x` over [t − half, t + half] (Hann window, zero-padded to a power of two):
/// the power per bin from 0 to fs/2, and the bin spacing (Hz).
pub fn power_spectrum(x: &[f64], fs: f64, t: f64, half: f64) -> (Vec<f64>, f64) {
    let i0 = ((t - half) * fs).max(0.0) as usize;
    let i1 = (((t + half) * fs) as usize).min(x.len());
    let seg = &x[i0.min(i1)..i1];
    let n = seg.len().max(2).next_power_of_two();
    let len = seg.len().max(1) as f64;
    let mut z: Vec<C64> = (0..n)
        .map(|i| {
            let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / len).cos();
            C64::new(seg.get(i).map_or(0.0, |v| v * w), 0.0)
        })
        .collect();
    fft_in_place(&mut z, false);
    (
        z[..n / 2].iter().map(|c| c.norm_sqr()).collect(),
        fs / n as f64,
    )
}

/// Energy of a power spectrum between `lo` and `hi` Hz.
fn band(p: &[f64], df: f64, lo: f64, hi: f64) -> f64 {
    p.iter()
        .enumerate()
        .filter(|(k, _)| (lo..hi).contains(&(*k as f64 * df)))
        .map(|(_, v)| v)
        .sum()
}

/// Energy above 1 kHz against energy below 500 Hz, dB (the murmur's spectral balance).
pub fn spectral_balance_db(p: &[f64], df: f64) -> f64 {
    let high = band(p, df, 1000.0, f64::INFINITY);
    let low = band(p, df, 0.0, 500.0);
    10.0 * (high.max(1e-300) / low.max(1e-300)).log10()
}

/// Power-weighted mean frequency of a power spectrum below `f_max`, Hz (the first spectral
/// moment, Forrest et al. 1988, as Jongman et al. 2000 measure fricatives).
pub fn centre_of_gravity_hz(p: &[f64], df: f64, f_max: f64) -> f64 {
    let top = ((f_max / df) as usize + 1).min(p.len());
    let total: f64 = p[..top].iter().sum();
    let moment: f64 = p[..top]
        .iter()
        .enumerate()
        .map(|(k, v)| k as f64 * df * v)
        .sum();
    moment / total.max(1e-300)
}

/// Frequency of the strongest bin below `f_max`, Hz.
pub fn peak_below(p: &[f64], df: f64, f_max: f64) -> f64 {
    let top = ((f_max / df) as usize).min(p.len());
    (1..top).max_by(|&a, &b| p[a].total_cmp(&p[b])).unwrap_or(0) as f64 * df
}

/// Largest normalised autocorrelation of `x` over [t − half, t + half] at lags of 2.5–20 ms.
pub fn periodicity(x: &[f64], fs: f64, t: f64, half: f64) -> f64 {
    let i0 = ((t - half) * fs).max(0.0) as usize;
    let i1 = (((t + half) * fs) as usize).min(x.len());
    let seg = &x[i0.min(i1)..i1];
    let (lo, hi) = ((0.0025 * fs) as usize, (0.02 * fs) as usize);
    (lo..hi.min(seg.len() / 2))
        .map(|lag| {
            let (a, b) = (&seg[..seg.len() - lag], &seg[lag..]);
            let ab: f64 = a.iter().zip(b).map(|(p, q)| p * q).sum();
            let (aa, bb): (f64, f64) =
                (a.iter().map(|v| v * v).sum(), b.iter().map(|v| v * v).sum());
            ab / (aa * bb).sqrt().max(1e-300)
        })
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// A 300 Hz tone: its peak, its centre of gravity and a periodicity near 1; white noise:
    /// a centre of gravity near a quarter of the rate, little periodicity and a balance far
    /// above the tone's.
    #[test]
    fn measures_a_tone_and_noise() {
        let fs = 16_000.0;
        let tone: Vec<f64> = (0..1600)
            .map(|i| (2.0 * PI * 300.0 * i as f64 / fs).sin())
            .collect();
        let (p, df) = power_spectrum(&tone, fs, 0.05, 0.04);
        assert!((peak_below(&p, df, 1000.0) - 300.0).abs() <= df);
        assert!((centre_of_gravity_hz(&p, df, 8000.0) - 300.0).abs() < 20.0);
        assert!(periodicity(&tone, fs, 0.05, 0.015) > 0.99);
        let mut rng = crate::rng::SplitMix64(3);
        let noise: Vec<f64> = (0..1600).map(|_| rng.signed()).collect();
        let (q, dq) = power_spectrum(&noise, fs, 0.05, 0.04);
        let cog = centre_of_gravity_hz(&q, dq, 8000.0);
        assert!((3500.0..4500.0).contains(&cog), "{cog}");
        assert!(periodicity(&noise, fs, 0.05, 0.015) < 0.3);
        assert!(spectral_balance_db(&q, dq) > spectral_balance_db(&p, df) + 30.0);
    }
}
