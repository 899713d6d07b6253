//! `glossa speak`: say a phoneme string (or a score file) — motor plan, activation dynamics,
//! dynamics with contact, the moving tract, time-domain synthesis — and write the sound and
//! the EPG.
use crate::acoustics::synth::PEAK;
use crate::acoustics::synth_td::normalised;
use crate::acoustics::wav::write_wav;
use crate::error::{GlossaError, Result};
use crate::speech::execute::{check_dt, speaking_simulator};
use crate::speech::plan::{parse_utterance, plan_utterance, Plan};
use crate::speech::score::read_score;
use crate::speech::{epg_csv, speak, SpeakOptions, SpeakReport};
use clap::Args;
use std::path::PathBuf;

const EXAMPLES: &str = "\
Examples:
  glossa speak \"a i u e o\" --wav aiueo.wav
  glossa speak \"a k a\" --rate 3 --f0 110 --epg aka_epg.csv --json
  glossa speak --score data/scores/aka.toml --wav aka.wav
  glossa speak \"a n a s a\" --sample-rate 44100 --wav anasa.wav
  glossa speak \"a k a\" --rate 6 --record aka.rrd   (view with `rerun recordings/aka.rrd`)

Phonemes: the vowels a i u e o, the stops k g (velar) t d (alveolar), the nasal n (t's closure
with the velum lowered: a nasal branch) and the fricative s (an alveolar narrowing with
turbulence noise); g, d and n keep voicing through the closure, s is voiceless. Each vowel
(with a consonant before it) is one syllable at --rate.";

/// Say a phoneme string: each phoneme's target as a muscle command in time, the tongue moving
/// with contact, the moving tract's sound (Kelly–Lochbaum line with losses) and its EPG.
#[derive(Debug, Args)]
#[command(after_help = EXAMPLES)]
pub struct SpeakArgs {
    /// The utterance: phonemes separated by spaces, e.g. "a k a".
    #[arg(
        value_name = "PHONEMES",
        required_unless_present = "score",
        conflicts_with = "score"
    )]
    pub utterance: Option<String>,
    /// Syllables per second.
    #[arg(long, default_value_t = 4.0, value_name = "SYL_PER_S")]
    pub rate: f64,
    /// Mean fundamental frequency, Hz (declining ±5 % over the utterance).
    #[arg(long, default_value_t = 120.0, value_name = "HZ")]
    pub f0: f64,
    /// A score file (TOML, data/scores/aka.toml): explicit commands and timing.
    #[arg(long, value_name = "FILE.toml")]
    pub score: Option<PathBuf>,
    /// Write the sound as 16-bit mono WAV.
    #[arg(long, value_name = "OUT.wav")]
    pub wav: Option<PathBuf>,
    /// Write the EPG frames (every step; 62 electrodes of the Reading palate) as CSV.
    #[arg(long, value_name = "OUT.csv")]
    pub epg: Option<PathBuf>,
    /// Time step of the dynamics, s (0.0005–0.005).
    #[arg(long, default_value_t = 0.005, value_name = "S")]
    pub dt: f64,
    /// Output sample rate, Hz (16000 or 44100).
    #[arg(long, default_value_t = 16_000, value_name = "HZ")]
    pub sample_rate: u32,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// The recording of the utterance (`--record FILE.rrd` and its options).
    #[command(flatten)]
    pub rec: crate::record::RecordArgs,
}

/// The checked request: a plan, its label and the options.
struct Request {
    plan: Plan,
    label: String,
    opts: SpeakOptions,
}

fn request(args: &SpeakArgs) -> Result<Request> {
    check_dt(args.dt).map_err(|e| GlossaError::Invalid(format!("--dt: {e}")))?;
    if ![16_000, 44_100].contains(&args.sample_rate) {
        return Err(GlossaError::Invalid(format!(
            "--sample-rate {}: must be 16000 or 44100",
            args.sample_rate
        )));
    }
    let (plan, label) = match (&args.score, &args.utterance) {
        (Some(path), _) => (read_score(path, args.f0)?, path.display().to_string()),
        (None, Some(text)) => {
            let ps = parse_utterance(text)?;
            (plan_utterance(&ps, args.rate, args.f0)?, ps.join(" "))
        }
        (None, None) => return Err(GlossaError::Invalid("give an utterance or --score".into())),
    };
    let opts = SpeakOptions {
        dt_s: args.dt,
        sample_rate: args.sample_rate,
    };
    Ok(Request { plan, label, opts })
}

/// `glossa speak`.
pub fn run(args: &SpeakArgs) -> Result<()> {
    let req = request(args)?;
    if let Some(name) = &args.rec.record {
        crate::record::resolve_path(name)?;
        crate::record::prepare()?;
    }
    let mut sim = speaking_simulator()?;
    let u = match args.rec.open(&sim)? {
        #[cfg(feature = "record")]
        Some(rec) => super::record_replay::speech::speak_recorded(
            rec, &mut sim, &req.plan, &req.label, &req.opts, &args.rec,
        )?,
        _ => speak(&mut sim, &req.plan, &req.label, &req.opts)?,
    };
    if let Some(path) = &args.wav {
        write_sound(path, &u.samples, req.opts.sample_rate)?;
    }
    if let Some(path) = &args.epg {
        let name = path.display().to_string();
        std::fs::write(path, epg_csv(&u.epg)).map_err(|e| GlossaError::io(&name, e))?;
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&u.report).map_err(|e| GlossaError::Invalid(e.to_string()))?
        );
    } else {
        print_report(&u.report);
    }
    Ok(())
}

/// Writes the sound as `--wav` does: normalised to the synthesis peak, 16-bit mono at `rate`.
pub fn write_sound(path: &std::path::Path, samples: &[f64], rate: u32) -> Result<()> {
    write_wav(path, &normalised(samples, PEAK), rate)
}

fn fmt_hz(f: &[f64]) -> String {
    let v: Vec<String> = f.iter().map(|x| format!("{x:.0}")).collect();
    v.join("/")
}

/// A nasal's murmur, appended to its closure's line.
fn murmur_line(m: &crate::speech::report::MurmurReport) -> String {
    format!(
        "; murmur peak {:.0} Hz (tract's lowest resonance {:.0} Hz), {:+.1} dB vs vowels, >1 kHz/<500 Hz {:.1} dB (vowels {:.1} dB), port {:.2} cm²",
        m.peak_hz, m.tract_f1_hz, m.level_db, m.balance_db, m.vowel_balance_db, m.port_cm2
    )
}

/// A fricative's line: its constriction, flow and noise.
fn frication_line(f: &crate::speech::report::FricationReport) -> String {
    format!(
        "{} at the {} place, narrowest {:.3} cm²{}, flow {:.0} cm³/s, centre of gravity {:.0} Hz, {:+.1} dB vs vowels, periodicity {:.2} (vowels {:.2})",
        if f.narrowed { "narrowed" } else { "not narrowed" },
        f.place.name(),
        f.min_area_cm2,
        if f.sealed { " (sealed)" } else { "" },
        f.flow_cm3s,
        f.centre_of_gravity_hz,
        f.level_db,
        f.periodicity,
        f.vowel_periodicity
    )
}

/// The text printer: one line per segment, then time and solver totals.
fn print_report(r: &SpeakReport) {
    println!("\"{}\": {:.3} s of speech", r.utterance, r.duration_s);
    for s in &r.segments {
        let what = match (&s.vowel, &s.closure) {
            _ if s.frication.is_some() => frication_line(s.frication.as_ref().expect("checked")),
            (Some(v), _) => format!(
                "F1-F3 {} Hz (tract {}), heard as /{}/",
                fmt_hz(&v.formants_hz),
                fmt_hz(&v.tract_formants_hz),
                v.heard_as
            ),
            (_, Some(c)) => format!(
                "{} at the {} place, narrowest {:.3} cm² ({}), closed over {:.2} cm, {:+.1} dB vs vowels, EPG a/p/v {}/{}/{}",
                if c.sealed { "sealed" } else { "not sealed" },
                c.place.name(),
                c.min_area_cm2,
                c.narrowest_place.name(),
                c.closed_cm,
                c.level_db,
                c.epg_contacts[0],
                c.epg_contacts[1],
                c.epg_contacts[2]
            ),
            _ => String::new(),
        };
        let murmur = s.murmur.as_ref().map_or(String::new(), murmur_line);
        println!(
            "  /{}/ {:.3}–{:.3} s  {what}{murmur}",
            s.phoneme, s.start_s, s.end_s
        );
    }
    println!(
        "wall {:.2} s ({:.2}× real time; dynamics {:.2} s, extraction {:.2} s, synthesis {:.3} s = {:.0}× real time); {} steps of {} ms, {} Newton iterations (max {} per step), {} factorisations",
        r.wall_s,
        r.realtime_factor,
        r.solver.dynamics_s,
        r.solver.extraction_s,
        r.synthesis.wall_s,
        r.synthesis.realtime_factor,
        r.solver.steps,
        r.dt_s * 1e3,
        r.solver.newton_iterations,
        r.solver.max_newton_per_step,
        r.solver.factorizations
    );
}
