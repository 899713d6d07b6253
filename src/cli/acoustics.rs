//! `glossa acoustics`: formants, bandwidths and vowel audio from an area-function CSV, or from
//! the 3D model's own area function at the equilibrium of an activation pattern (`--act`).
use crate::acoustics::{
    area::AreaFunction,
    area3d::{neutral_lips, Extractor, TractAreas},
    formants, read_area_csv,
    synth::SynthParams,
    synthesize,
    wav::write_wav,
    LipTable, LipTube, TractOptions, LIP_SECTION_CM,
};
use crate::error::{GlossaError, Result};
use crate::model::Model;
use crate::muscle::units::parse_activations;
use crate::sim::Simulator;
use crate::system::build::{ContactPair, EffectOptions};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;

const EXAMPLES: &str = "\
Examples:
  glossa acoustics --area-function tract.csv
  glossa acoustics --area-function tract.csv --json
  glossa acoustics --area-function tract.csv --wav a.wav --f0 110 --duration 0.8 --rate 44100
  glossa acoustics --area-function model_a.csv --lips a      # append the /a/ lip tube
  glossa acoustics --act GGp=0.6,MH=0.3 --lips i --area-csv model_i.csv
  glossa acoustics --act GGp=0 --json                          # the model at rest

--act computes the model's static equilibrium for the pattern (contact on, level --level),
extracts its area function glottis -> incisors (76 grid planes, thesis Fig. 2.13) and appends a
lip tube: --lips VOWEL, else the neutral tube (mean of the a/e/i tubes of data/lips.toml,
spread lips); --area-csv writes the extracted sections without the lip tube.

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
    /// Area function CSV (`length_cm,area_cm2`, glottis first).
    #[arg(
        long,
        value_name = "FILE.csv",
        required_unless_present_any = ["act", "target"],
        conflicts_with_all = ["act", "target"]
    )]
    pub area_function: Option<PathBuf>,
    /// A posture target (vowel a i u e o from data/targets, or a 12-point CSV): the model first
    /// reaches it (QP inverse, contact on, level 1), then its own area function and lip tube
    /// (the vowel's, else neutral) give the formants.
    #[arg(long, value_name = "a|i|u|e|o|FILE.csv", conflicts_with = "act")]
    pub target: Option<String>,
    /// Activation pattern `UNIT=V,...` (e.g. GGp=0.6,MH=0.3): the model's static equilibrium
    /// with contact, then its own area function and lip tube.
    #[arg(long, value_name = "UNIT=V,...")]
    pub act: Option<String>,
    /// Mesh level of the model for --act.
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub level: u32,
    /// With --act: write the extracted area function (no lip tube) as `length_cm,area_cm2`.
    #[arg(long, value_name = "OUT.csv")]
    pub area_csv: Option<PathBuf>,
    /// No wall, viscous or thermal losses (radiation stays unless --no-radiation).
    #[arg(long)]
    pub lossless: bool,
    /// Ideal open end at the lips (load impedance 0) instead of the radiation impedance.
    #[arg(long)]
    pub no_radiation: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Append the lip tube of this vowel (a i u e o, or `neutral`) from data/lips.toml; for area
    /// functions that stop at the incisors, as the 3D model's do (--act: default neutral).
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

/// What `glossa acoustics --json` prints.
#[derive(Serialize)]
pub struct AcousticsReport {
    /// F1–F4 (Hz).
    pub formants_hz: Vec<f64>,
    /// Their −3 dB bandwidths (Hz).
    pub bandwidths_hz: Vec<f64>,
    /// [distance of the section centre from the glottis (cm), area (cm²)], the areas used (after
    /// flooring, lip tube included).
    pub area_function: Vec<[f64; 2]>,
    /// With --act or --target: the model's tract, lip tube and equilibrium.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<ModelReport>,
    /// For the text printer.
    #[serde(skip)]
    text: TextOnly,
}

/// The model's own tract in [`AcousticsReport`].
#[derive(Serialize)]
pub struct ModelReport {
    /// Length glottis → incisors (cm).
    pub tract_length_cm: f64,
    /// Grid planes extracted.
    pub sections: usize,
    /// The lip tube appended.
    pub lips: Option<LipsReport>,
    /// How the model reached its state.
    pub equilibrium: Equilibrium,
}

/// A lip tube and the vowel it is of (`neutral` for the mean tube).
#[derive(Serialize)]
pub struct LipsReport {
    /// The vowel of data/lips.toml, or `neutral`.
    pub vowel: String,
    /// Cross-section (cm²).
    pub area_cm2: f64,
    /// Length (cm).
    pub length_cm: f64,
}

/// The model's state: reached by the QP inverse (--target) or solved for a pattern (--act).
#[derive(Serialize)]
#[serde(untagged)]
pub enum Equilibrium {
    /// --target: the QP inverse's result.
    Reached {
        /// Always `qp`.
        controller: &'static str,
        /// Eq. 4.5 distance to the target (cm).
        distance_cm: f64,
        /// Controller iterations.
        iterations: usize,
        /// Why the controller stopped.
        stop_reason: String,
        /// Jaw opening angle (°).
        jaw_angle_deg: f64,
    },
    /// --act: the static equilibrium.
    Solved {
        /// Whether Newton converged.
        converged: bool,
        /// Newton iterations.
        iterations: usize,
        /// Largest generalized force left (N).
        residual: f64,
        /// Jaw opening angle (°).
        jaw_angle_deg: f64,
    },
}

/// What only the text printer shows.
struct TextOnly {
    source: String,
    mode: &'static str,
    sections: usize,
    length_cm: f64,
    /// The model tract's narrowest section (cm²).
    narrowest_cm2: Option<f64>,
    /// The WAV written, with its rate, duration and f0.
    wav: Option<(String, u32, f64, f64)>,
}

/// The model's tract and how it got there.
struct ModelTract {
    tract: TractAreas,
    equilibrium: Equilibrium,
}

fn check(args: &AcousticsArgs) -> Result<()> {
    if args.rate != 16_000 && args.rate != 44_100 {
        return Err(GlossaError::Invalid(format!(
            "--rate {}: use 16000 or 44100",
            args.rate
        )));
    }
    if args.area_csv.is_some() && args.act.is_none() && args.target.is_none() {
        return Err(GlossaError::Invalid(
            "--area-csv writes the model's area function: use it with --act or --target".into(),
        ));
    }
    Ok(())
}

/// `glossa acoustics`.
pub fn run(args: &AcousticsArgs) -> Result<()> {
    check(args)?;
    let (mut af, source, model) = source(args)?;
    let lips = lip_tube(args, model.is_some())?;
    if let Some((_, l)) = &lips {
        af = af.with_lips(l, LIP_SECTION_CM)?;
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
    let text = TextOnly {
        source,
        mode: mode(args),
        sections: af.sections.len(),
        length_cm: af.length_m() * 100.0,
        narrowest_cm2: model.as_ref().map(|m| {
            let s = m.tract.sections_cm();
            s.iter().map(|s| s.1).fold(f64::INFINITY, f64::min)
        }),
        wav: args.wav.as_ref().map(|p| {
            let name = p.display().to_string();
            (name, args.rate, args.duration, args.f0)
        }),
    };
    let rep = AcousticsReport {
        formants_hz: fm.iter().map(|f| f.freq_hz).collect(),
        bandwidths_hz: fm.iter().map(|f| f.bandwidth_hz).collect(),
        area_function: af.profile_cm(),
        model: model.map(|m| model_report(m, lips)),
        text,
    };
    super::print_report(&rep, args.json, print_text)
}

/// The area function to analyse, a label for it and, from the model, its tract.
fn source(args: &AcousticsArgs) -> Result<(AreaFunction, String, Option<ModelTract>)> {
    let model = match (&args.area_function, &args.target, &args.act) {
        (Some(path), _, _) => return Ok((read_area_csv(path)?, path.display().to_string(), None)),
        (None, Some(spec), None) => (
            target_tract(spec)?,
            format!("model reaching --target {spec}"),
        ),
        (None, None, Some(spec)) => (
            model_tract(spec, args.level)?,
            format!("model level {} at --act {spec}", args.level),
        ),
        _ => {
            return Err(GlossaError::Invalid(
                "give --area-function FILE.csv or --act UNIT=V,...".into(),
            ))
        }
    };
    let (m, label) = model;
    if let Some(out) = &args.area_csv {
        std::fs::write(out, m.tract.to_csv())
            .map_err(|e| GlossaError::Invalid(format!("--area-csv {}: {e}", out.display())))?;
    }
    Ok((m.tract.area_function()?, label, Some(m)))
}

/// The lip tube to append and its name: --lips, else for the model the target vowel's or the
/// neutral one; none for a measured area function without --lips.
fn lip_tube(args: &AcousticsArgs, from_model: bool) -> Result<Option<(String, LipTube)>> {
    let vowel_target = args
        .target
        .as_deref()
        .filter(|t| crate::control::targets::VOWELS.contains(t));
    let name = match (&args.lips, from_model) {
        (Some(v), _) => v.as_str(),
        (None, true) => vowel_target.unwrap_or("neutral"),
        (None, false) => return Ok(None),
    };
    let table = LipTable::builtin()?;
    let tube = if name == "neutral" {
        neutral_lips(&table)?
    } else {
        table.get(name)?
    };
    Ok(Some((name.to_string(), tube)))
}

fn model_report(m: ModelTract, lips: Option<(String, LipTube)>) -> ModelReport {
    ModelReport {
        tract_length_cm: m.tract.length_cm(),
        sections: m.tract.planes.len(),
        lips: lips.map(|(name, l)| LipsReport {
            vowel: name,
            area_cm2: l.area_cm2,
            length_cm: l.length_cm,
        }),
        equilibrium: m.equilibrium,
    }
}

/// The losses and the lip end, as the text report names them.
fn mode(args: &AcousticsArgs) -> &'static str {
    match (args.lossless, args.no_radiation) {
        (false, false) => "walls + viscous + thermal losses, lip radiation",
        (false, true) => "walls + viscous + thermal losses, ideal open end",
        (true, false) => "lossless tube, lip radiation",
        (true, true) => "lossless tube, ideal open end",
    }
}

/// The text printer of `glossa acoustics`: the source, the model's tract, the formant table.
fn print_text(r: &AcousticsReport) {
    let t = &r.text;
    println!(
        "{}: {} sections, {:.2} cm; {}",
        t.source, t.sections, t.length_cm, t.mode
    );
    if let (Some(m), Some(narrowest)) = (&r.model, t.narrowest_cm2) {
        if let Some(l) = &m.lips {
            println!(
                "model tract glottis -> incisors {:.2} cm in {} sections, narrowest {:.2} cm²; lip tube {} ({:.2} cm², {:.2} cm)",
                m.tract_length_cm,
                m.sections,
                narrowest,
                l.vowel,
                l.area_cm2,
                l.length_cm
            );
        }
    }
    println!("formant  frequency_Hz  bandwidth_Hz");
    for (i, (f, b)) in r.formants_hz.iter().zip(&r.bandwidths_hz).enumerate() {
        println!("F{:<7} {:>12.1}  {:>12.1}", i + 1, f, b);
    }
    if r.formants_hz.is_empty() {
        println!("(no resonance peak below 5 kHz)");
    }
    if let Some((path, rate, duration, f0)) = &t.wav {
        println!("wrote {path} ({rate} Hz, {duration} s, f0 {f0} Hz)");
    }
}

/// The model's static equilibrium for `spec` (contact on, from rest) and its area function.
/// Reach the target with the QP inverse (no posture model needed), then extract the tract.
fn target_tract(spec: &str) -> Result<ModelTract> {
    let target = crate::control::targets::load_target(spec)?;
    let mut sim = crate::cli::reach::reach_simulator([true; crate::muscle::units::N_UNITS], None)?;
    let zero = [0.0; crate::muscle::units::N_UNITS];
    sim.equilibrate(&zero, 0.0)?;
    let r = crate::control::qp::reach(
        &mut sim,
        &target,
        &zero,
        &crate::control::qp::QpOptions::default(),
    )?;
    let tract = Extractor::new(sim.model()).extract_sim(&sim)?;
    let equilibrium = Equilibrium::Reached {
        controller: "qp",
        distance_cm: r.distance_cm,
        iterations: r.iterations,
        stop_reason: format!("{:?}", r.stop_reason),
        jaw_angle_deg: sim.jaw_angle_deg(),
    };
    Ok(ModelTract { tract, equilibrium })
}

/// The model's static equilibrium for the pattern `spec` (contact on) and its area function.
fn model_tract(spec: &str, level: u32) -> Result<ModelTract> {
    let act = parse_activations(spec).map_err(|m| GlossaError::Invalid(format!("--act: {m}")))?;
    let opts = EffectOptions {
        contact: ContactPair::ALL.to_vec(),
        ..Default::default()
    };
    let mut sim = Simulator::new(Model::default_model(level)?, &opts);
    let st = sim.equilibrate(&act, 0.0)?;
    let tract = Extractor::new(sim.model()).extract_sim(&sim)?;
    let equilibrium = Equilibrium::Solved {
        converged: st.converged,
        iterations: st.iterations,
        residual: st.residual,
        jaw_angle_deg: sim.jaw_angle_deg(),
    };
    Ok(ModelTract { tract, equilibrium })
}
