//! Linear-prediction formant analysis of audio (autocorrelation method, Levinson–Durbin; roots
//! of the predictor polynomial by companion-matrix eigenvalues). An independent check of the
//! synthesis: it sees only samples, not the tube model.
use super::formants::Formant;
use crate::error::{GlossaError, Result};
use nalgebra::DMatrix;
use std::f64::consts::PI;

/// Predictor `a` (a[0] = 1) of order `p` minimising the forward error of `x`, by Levinson–Durbin
/// on the biased autocorrelation (Makhoul 1975). Returns `None` if `x` has no energy.
pub fn lpc_autocorrelation(x: &[f64], p: usize) -> Option<Vec<f64>> {
    let r: Vec<f64> = (0..=p)
        .map(|k| x.iter().zip(&x[k.min(x.len())..]).map(|(a, b)| a * b).sum())
        .collect();
    if r[0].is_nan() || r[0] <= 0.0 {
        return None;
    }
    let mut a = vec![0.0; p + 1];
    a[0] = 1.0;
    let mut err = r[0];
    for i in 1..=p {
        let acc: f64 = (0..i).map(|j| a[j] * r[i - j]).sum();
        let k = -acc / err;
        let prev = a.clone();
        for j in 1..i {
            a[j] = prev[j] + k * prev[i - j];
        }
        a[i] = k;
        err *= 1.0 - k * k;
        if err.is_nan() || err <= 0.0 {
            return None;
        }
    }
    Some(a)
}

/// Formants from one frame: pre-emphasis (+6 dB/oct above 50 Hz), Hamming window, LPC of order
/// `order`, then the poles in (`f_min`, `f_max`) with bandwidth < `max_bw`, sorted by frequency.
pub fn frame_formants(frame: &[f64], fs: f64, order: usize, f_max: f64) -> Vec<Formant> {
    let n = frame.len();
    if n <= order + 1 {
        return Vec::new();
    }
    let alpha = (-2.0 * PI * 50.0 / fs).exp();
    let x: Vec<f64> = (0..n)
        .map(|i| {
            let pre = frame[i] - if i > 0 { alpha * frame[i - 1] } else { 0.0 };
            pre * (0.54 - 0.46 * (2.0 * PI * i as f64 / (n - 1) as f64).cos())
        })
        .collect();
    let Some(a) = lpc_autocorrelation(&x, order) else {
        return Vec::new();
    };
    // Companion matrix of z^p + a1 z^(p−1) + … + ap.
    let mut c = DMatrix::<f64>::zeros(order, order);
    for j in 0..order {
        c[(0, j)] = -a[j + 1];
    }
    for i in 1..order {
        c[(i, i - 1)] = 1.0;
    }
    let mut out: Vec<Formant> = c
        .complex_eigenvalues()
        .iter()
        .filter(|z| z.im > 0.0)
        .map(|z| Formant {
            freq_hz: z.arg() * fs / (2.0 * PI),
            bandwidth_hz: -z.norm().ln() * fs / PI,
        })
        .filter(|f| f.freq_hz > 90.0 && f.freq_hz < f_max && f.bandwidth_hz < 700.0)
        .collect();
    out.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    out
}

/// Median formant tracks over 40 ms frames every 10 ms (the middle 80 % of the signal):
/// F1…F`count` per frame, medians of the frames that found all of them.
pub fn track_formants(x: &[f64], fs: f64, order: usize, f_max: f64, count: usize) -> Vec<f64> {
    let (len, hop) = ((0.04 * fs) as usize, (0.01 * fs) as usize);
    let (lo, hi) = (x.len() / 10, x.len() - x.len() / 10);
    let mut tracks: Vec<Vec<f64>> = vec![Vec::new(); count];
    let mut start = lo;
    while start + len <= hi {
        let f = frame_formants(&x[start..start + len], fs, order, f_max);
        if f.len() >= count {
            for (t, fm) in tracks.iter_mut().zip(&f) {
                t.push(fm.freq_hz);
            }
        }
        start += hop;
    }
    tracks
        .into_iter()
        .filter(|t| !t.is_empty())
        .map(|mut t| {
            t.sort_by(f64::total_cmp);
            t[t.len() / 2]
        })
        .collect()
}

/// Band-limited resampling of `x` from `fs_in` to `fs_out` Hz: each output sample is the input
/// under a Hann-windowed sinc (±32 zero crossings of the lower Nyquist, cut off at 95 % of it).
pub fn resample(x: &[f64], fs_in: f64, fs_out: f64) -> Vec<f64> {
    if fs_in == fs_out {
        return x.to_vec();
    }
    let cutoff = 0.95 * 0.5 * fs_in.min(fs_out) / fs_in; // cycles per input sample
    let half = (32.0 / (2.0 * cutoff)).ceil() as isize;
    let n_out = (x.len() as f64 * fs_out / fs_in).floor() as usize;
    (0..n_out)
        .map(|k| {
            let t = k as f64 * fs_in / fs_out;
            let centre = t.floor() as isize;
            let mut acc = 0.0;
            for i in (centre - half).max(0)..=(centre + half).min(x.len() as isize - 1) {
                let d = t - i as f64;
                let arg = 2.0 * cutoff * d;
                let sinc = if arg.abs() < 1e-12 {
                    1.0
                } else {
                    (PI * arg).sin() / (PI * arg)
                };
                let window = 0.5 + 0.5 * (PI * d / (half as f64 + 1.0)).cos();
                acc += x[i as usize] * 2.0 * cutoff * sinc * window;
            }
            acc
        })
        .collect()
}

/// Rate the vowel analysis runs at (Hz): twice the highest formant sought, as Praat's default
/// for adult male voices (maximum formant 5000 Hz).
pub const VOWEL_ANALYSIS_HZ: f64 = 10_000.0;

/// F1–F3 (Hz) of a steady vowel recording: resampled to [`VOWEL_ANALYSIS_HZ`], LPC of order 12
/// (2 + fs/kHz) over 40 ms frames, the medians over the middle 80 % ([`track_formants`]).
/// Too short, silent, non-finite or formantless input is an error naming the problem.
pub fn vowel_formants(x: &[f64], fs: f64) -> Result<[f64; 3]> {
    let secs = x.len() as f64 / fs;
    if !(fs.is_finite() && fs >= 8000.0) {
        return Err(GlossaError::Invalid(format!(
            "sample rate {fs} Hz: at least 8000 Hz is needed to measure F1–F3"
        )));
    }
    if secs < 0.1 {
        return Err(GlossaError::Invalid(format!(
            "{secs:.3} s of audio: a steady vowel of at least 0.1 s is needed"
        )));
    }
    if x.iter().any(|v| !v.is_finite()) {
        return Err(GlossaError::Invalid(
            "the audio has non-finite samples".into(),
        ));
    }
    let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
    if rms < 1e-4 {
        return Err(GlossaError::Invalid(format!(
            "the audio is silent (RMS {:.1} dBFS)",
            20.0 * rms.max(1e-12).log10()
        )));
    }
    let y = resample(x, fs, VOWEL_ANALYSIS_HZ);
    let f = track_formants(&y, VOWEL_ANALYSIS_HZ, 12, 0.5 * VOWEL_ANALYSIS_HZ, 3);
    match f[..] {
        [f1, f2, f3] if f1 < f2 && f2 < f3 => Ok([f1, f2, f3]),
        _ => Err(GlossaError::Invalid(
            "no steady vowel formants found (F1–F3 in the middle 80 % of the audio)".into(),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A two-pole resonator driven by a −6 dB/oct pulse train (what pre-emphasis flattens):
    /// LPC recovers its pole.
    #[test]
    fn recovers_a_resonator() {
        let (fs, f, b) = (16000.0, 800.0, 60.0);
        let r = (-PI * b / fs).exp();
        let (a1, a2) = (-2.0 * r * (2.0 * PI * f / fs).cos(), r * r);
        let alpha = (-2.0 * PI * 50.0 / fs).exp();
        let (mut e, mut y) = (0.0, vec![0.0; 4000]);
        for i in 0..y.len() {
            e = if i % 160 == 0 { 1.0 } else { 0.0 } + alpha * e;
            y[i] = e
                - a1 * if i > 0 { y[i - 1] } else { 0.0 }
                - a2 * if i > 1 { y[i - 2] } else { 0.0 };
        }
        let a = lpc_autocorrelation(&y, 3).unwrap();
        assert!(a.iter().all(|v| v.is_finite()));
        let t = track_formants(&y, fs, 2, 5000.0, 1);
        assert!((t[0] / f - 1.0).abs() < 0.02, "{t:?}");
    }

    /// Resampling keeps a tone below both Nyquists (amplitude and frequency) and removes one
    /// above the output's.
    #[test]
    fn resampling_keeps_the_band_and_removes_aliases() {
        let (fs_in, fs_out) = (44_100.0, 10_000.0);
        let tone = |f: f64| -> Vec<f64> {
            (0..44_100)
                .map(|i| (2.0 * PI * f * i as f64 / fs_in).sin())
                .collect()
        };
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        let kept = resample(&tone(1000.0), fs_in, fs_out);
        let mid = &kept[1000..9000];
        assert!((rms(mid) * 2f64.sqrt() - 1.0).abs() < 0.01, "{}", rms(mid));
        let zero_crossings = mid.windows(2).filter(|w| w[0] < 0.0 && w[1] >= 0.0).count();
        assert!(
            (zero_crossings as f64 - 800.0).abs() <= 1.0,
            "{zero_crossings}"
        );
        let alias = resample(&tone(7000.0), fs_in, fs_out);
        assert!(
            rms(&alias[1000..9000]) < 0.01,
            "{}",
            rms(&alias[1000..9000])
        );
    }

    /// Bad audio is refused with a reason: too short, silent, too low a rate.
    #[test]
    fn vowel_formants_refuses_bad_audio() {
        let err = |x: &[f64], fs| vowel_formants(x, fs).unwrap_err().to_string();
        assert!(err(&[0.1; 800], 16_000.0).contains("at least 0.1 s"));
        assert!(err(&[0.0; 16_000], 16_000.0).contains("silent"));
        assert!(err(&[0.1; 16_000], 4_000.0).contains("sample rate"));
    }
}
