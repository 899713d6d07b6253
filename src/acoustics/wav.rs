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

/// Reads a mono 16-bit WAV back as samples in [−1, 1) and its sample rate.
pub fn read_wav(path: &Path) -> Result<(u32, Vec<f64>)> {
    let name = path.display().to_string();
    let mut r =
        hound::WavReader::open(path).map_err(|e| GlossaError::Invalid(format!("{name}: {e}")))?;
    let rate = r.spec().sample_rate;
    let samples = r
        .samples::<i16>()
        .map(|s| s.map(|v| v as f64 / 32768.0))
        .collect::<std::result::Result<Vec<f64>, _>>()
        .map_err(|e| GlossaError::Invalid(format!("{name}: {e}")))?;
    Ok((rate, samples))
}
