//! 16-bit PCM mono WAV output (hound), and a reader for round-trip checks.
use crate::error::{GlossaError, Result};
use std::path::Path;

/// Writes `samples` (expected in [−1, 1]; clamped, never wrapped) as 16-bit mono PCM.
pub fn write_wav(path: &Path, samples: &[f64], sample_rate: u32) -> Result<()> {
    let name = path.display().to_string();
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let io = |e: hound::Error| match e {
        hound::Error::IoError(e) => GlossaError::io(&name, e),
        other => GlossaError::Invalid(format!("{name}: {other}")),
    };
    let mut w = hound::WavWriter::create(path, spec).map_err(io)?;
    for &s in samples {
        let v = if s.is_finite() {
            s.clamp(-1.0, 1.0)
        } else {
            0.0
        };
        w.write_sample((v * 32767.0).round() as i16).map_err(io)?;
    }
    w.finalize().map_err(io)
}

/// Reads a WAV (integer PCM of 8–32 bits or 32-bit float, any number of channels, mixed down to
/// mono) as samples in [−1, 1] and its sample rate.
pub fn read_wav(path: &Path) -> Result<(u32, Vec<f64>)> {
    let name = path.display().to_string();
    let bad = |e: hound::Error| GlossaError::Invalid(format!("{name}: {e}"));
    let mut r = hound::WavReader::open(path).map_err(bad)?;
    let spec = r.spec();
    let channels = spec.channels.max(1) as usize;
    let interleaved: Vec<f64> = match spec.sample_format {
        hound::SampleFormat::Float => r
            .samples::<f32>()
            .map(|s| s.map(f64::from))
            .collect::<std::result::Result<_, _>>()
            .map_err(bad)?,
        hound::SampleFormat::Int => {
            let scale = 2f64.powi(i32::from(spec.bits_per_sample) - 1);
            r.samples::<i32>()
                .map(|s| s.map(|v| f64::from(v) / scale))
                .collect::<std::result::Result<_, _>>()
                .map_err(bad)?
        }
    };
    let mono = interleaved
        .chunks(channels)
        .map(|c| c.iter().sum::<f64>() / channels as f64)
        .collect();
    Ok((spec.sample_rate, mono))
}
