//! `glossa acoustics`: formants, bandwidths and vowel audio from an area-function CSV.
use crate::acoustics::{
    formants, read_area_csv, synth::SynthParams, synthesize, wav::write_wav, AreaFunction,
    LipTable, TractOptions,
};
use crate::error::{GlossaError, Result};
use clap::Args;
use std::path::PathBuf;

const EXAMPLES: &str = "\
Examples:
  glossa acoustics --area-function tract.csv
  glossa acoustics --area-function tract.csv --json
  glossa acoustics --area-function tract.csv --wav a.wav --f0 110 --duration 0.8 --rate 44100
  glossa acoustics --area-function model_a.csv --lips a      # append the /a/ lip tube

The CSV has rows `length_cm,area_cm2` ordered from the glottis to the lips; a header line and
`#` comments are allowed; areas below 0.01 cm² are floored.

--json prints one object: {\"formants_hz\": [F1..F4], \"bandwidths_hz\": [..],
\"area_function\": [[distance_from_glottis_cm, area_cm2], ..]} where the distance is the centre
of each section and areas are those used (after flooring, lip tube included).";

/// Formants (F1–F4 with −3 dB bandwidths) of a vocal-tract area function by a chain-matrix tube
/// model (Sondhi & Schroeter 1987: yielding walls, viscous and thermal losses, lip radiation),
/// and optionally a synthesized vowel as WAV.
#[derive(Debug, Args)]
#[command(after_help = EXAMPLES)]
pub struct AcousticsArgs {
    // A later `--target a|i|u|e|o|FILE.csv` may make this optional (group with it then).
    /// Area function CSV (`length_cm,area_cm2`, glottis first).
    #[arg(long, value_name = "FILE.csv")]
    pub area_function: PathBuf,
    /// No wall, viscous or thermal losses (radiation stays unless --no-radiation).
    #[arg(long)]
    pub lossless: bool,
    /// Ideal open end at the lips (load impedance 0) instead of the radiation impedance.
    #[arg(long)]
    pub no_radiation: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Append the lip tube of this vowel (a i u e o) from data/lips.toml; for area functions
    /// that stop at the incisors, as the 3D model's do.
    #[arg(long, value_name = "VOWEL")]
    pub lips: Option<String>,
    /// Write a synthesized vowel (16-bit mono WAV, peak −0.9 dBFS).
    #[arg(long, value_name = "OUT.wav")]
    pub wav: Option<PathBuf>,
    /// Fundamental frequency of the glottal source, Hz (with --wav).
    #[arg(long, value_name = "HZ", default_value_t = 120.0)]
    pub f0: f64,
    /// Duration of the WAV, s (with --wav).
    #[arg(long, value_name = "S", default_value_t = 1.0)]
    pub duration: f64,
    /// Sample rate of the WAV: 16000 or 44100 Hz.
    #[arg(long, value_name = "HZ", default_value_t = 16000)]
    pub rate: u32,
}

pub fn run(args: &AcousticsArgs) -> Result<()> {
    if args.rate != 16_000 && args.rate != 44_100 {
        return Err(GlossaError::Invalid(format!(
            "--rate {}: use 16000 or 44100",
            args.rate
        )));
    }
    let mut af: AreaFunction = read_area_csv(&args.area_function)?;
    if let Some(v) = &args.lips {
        af = af.with_lips(&LipTable::builtin()?.get(v)?, 0.5)?;
    }
    let opts = TractOptions {
        radiation: !args.no_radiation,
        ..if args.lossless {
            TractOptions::lossless(true)
        } else {
            TractOptions::default()
        }
    };
    let fm = formants(&af, &opts);
    if let Some(path) = &args.wav {
        let p = SynthParams {
            f0_hz: args.f0,
            duration_s: args.duration,
            sample_rate: args.rate,
            ..Default::default()
        };
        write_wav(path, &synthesize(&af, &opts, &p)?, args.rate)?;
    }
    if args.json {
        let v = serde_json::json!({
            "formants_hz": fm.iter().map(|f| f.freq_hz).collect::<Vec<_>>(),
            "bandwidths_hz": fm.iter().map(|f| f.bandwidth_hz).collect::<Vec<_>>(),
            "area_function": af.profile_cm(),
        });
        println!("{v}");
        return Ok(());
    }
    let mode = match (args.lossless, args.no_radiation) {
        (false, false) => "walls + viscous + thermal losses, lip radiation",
        (false, true) => "walls + viscous + thermal losses, ideal open end",
        (true, false) => "lossless tube, lip radiation",
        (true, true) => "lossless tube, ideal open end",
    };
    println!(
        "{}: {} sections, {:.2} cm; {mode}",
        args.area_function.display(),
        af.sections.len(),
        af.length_m() * 100.0
    );
    println!("formant  frequency_Hz  bandwidth_Hz");
    for (i, f) in fm.iter().enumerate() {
        println!(
            "F{:<7} {:>12.1}  {:>12.1}",
            i + 1,
            f.freq_hz,
            f.bandwidth_hz
        );
    }
    if fm.is_empty() {
        println!("(no resonance peak below 5 kHz)");
    }
    if let Some(path) = &args.wav {
        println!(
            "wrote {} ({} Hz, {} s, f0 {} Hz)",
            path.display(),
            args.rate,
            args.duration,
            args.f0
        );
    }
    Ok(())
}
