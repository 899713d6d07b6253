#![warn(missing_docs)]
//! Speech: a phoneme string or a score → motor plan → activation time course →
//! dynamics with contact → the moving tract's area function every step → time-domain synthesis
//! (`acoustics::synth_td`) → sound, EPG frames and a report per acoustic segment.
pub mod execute;
pub mod plan;
pub mod report;
pub mod score;
pub mod segments;
pub mod spectrum;

use crate::acoustics::area3d::epg::Frame as EpgFrame;
use crate::acoustics::synth_td::nasal::nasal_tract;
use crate::acoustics::synth_td::{synthesize_speech, NasalBranch, Sources, TdOptions};
use crate::error::Result;
use crate::sim::Simulator;
use execute::SolverStats;
use plan::Plan;
use report::SegmentReport;
use std::time::Instant;

/// How to say a plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeakOptions {
    /// Time step of the dynamics, s (≤ 5 ms).
    pub dt_s: f64,
    /// Output rate, Hz.
    pub sample_rate: u32,
}

impl Default for SpeakOptions {
    fn default() -> Self {
        SpeakOptions {
            dt_s: 0.005,
            sample_rate: 16_000,
        }
    }
}

/// The synthesis model of an utterance without n or s.
const MODEL: &str = "Kelly-Lochbaum line, Sondhi-Schroeter losses, Flanagan radiation";
/// With a nasal: the nasal branch.
const MODEL_NASAL: &str = "Kelly-Lochbaum line, Sondhi-Schroeter losses, Flanagan radiation; nasal branch (Dang et al. 1994) by a three-way junction at the velum, radiating at the nostrils";
/// With a fricative: the turbulence source.
const MODEL_FRICATION: &str = "Kelly-Lochbaum line, Sondhi-Schroeter losses, Flanagan radiation; frication: a pressure source p = K U^3/A^2.5 (Stevens 1971) downstream of the constriction";
/// With both.
const MODEL_NASAL_FRICATION: &str = "Kelly-Lochbaum line, Sondhi-Schroeter losses, Flanagan radiation; nasal branch (Dang et al. 1994) by a three-way junction at the velum, radiating at the nostrils; frication: a pressure source p = K U^3/A^2.5 (Stevens 1971) downstream of the constriction";

/// The synthesis model that said `src`: the line, with the nasal branch and the frication
/// source when they sounded.
fn synthesis_model(src: &segments::SourceFrames) -> &'static str {
    match (src.nasal(), src.fricated()) {
        (false, false) => MODEL,
        (true, false) => MODEL_NASAL,
        (false, true) => MODEL_FRICATION,
        (true, true) => MODEL_NASAL_FRICATION,
    }
}

/// The time-domain synthesis, as run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SynthesisReport {
    /// The synthesis model (waveguide, losses, radiation).
    pub model: &'static str,
    /// Output sample rate (Hz).
    pub sample_rate: u32,
    /// The rate the waveguide runs at internally (Hz).
    pub internal_rate: u32,
    /// Tube sections of the waveguide.
    pub sections: usize,
    /// Length of one tube section (cm).
    pub section_cm: f64,
    /// Release bursts (noise sources) synthesised.
    pub bursts: usize,
    /// Wall-clock time of the synthesis (s).
    pub wall_s: f64,
    /// Simulated s per wall s of the synthesis alone.
    pub realtime_factor: f64,
}

/// The report of `glossa speak` (`--json` serialises it).
#[derive(Debug, Clone, serde::Serialize)]
pub struct SpeakReport {
    /// The utterance's label (the phoneme string or score name).
    pub utterance: String,
    /// Measurements of each acoustic segment.
    pub segments: Vec<SegmentReport>,
    /// Simulated duration (s).
    pub duration_s: f64,
    /// Wall-clock time of the whole run (s).
    pub wall_s: f64,
    /// Simulated s per wall s, everything included (dynamics, extraction, synthesis, analysis).
    pub realtime_factor: f64,
    /// Time step of the dynamics (s).
    pub dt_s: f64,
    /// The solver scheme, as run.
    pub scheme: &'static str,
    /// Activation time constants (s): rise, fall.
    pub activation_tau_s: [f64; 2],
    /// What the dynamics' solver did over the run.
    pub solver: SolverStats,
    /// The time-domain synthesis, as run.
    pub synthesis: SynthesisReport,
}

/// What saying produced: the report, the sound (pressure at 1 m, Pa) and the EPG per step.
#[derive(Debug, Clone)]
pub struct Utterance {
    /// The report of the run.
    pub report: SpeakReport,
    /// The sound: radiated pressure at 1 m (Pa), at the report's sample rate.
    pub samples: Vec<f64>,
    /// EPG frame of each dynamic step, with its time (s).
    pub epg: Vec<(f64, EpgFrame)>,
}

/// Says `plan` on `sim` (from its rest equilibrium); `utterance` labels the report.
pub fn speak(
    sim: &mut Simulator,
    plan: &Plan,
    utterance: &str,
    o: &SpeakOptions,
) -> Result<Utterance> {
    speak_observed(sim, plan, utterance, o, &mut |_| {})
}

/// [`speak`], showing every step of the dynamics to `observe` ([`execute::execute_observed`]).
pub fn speak_observed(
    sim: &mut Simulator,
    plan: &Plan,
    utterance: &str,
    o: &SpeakOptions,
    observe: &mut dyn FnMut(execute::StepView),
) -> Result<Utterance> {
    let clock = Instant::now();
    let trace = execute::execute_observed(sim, plan, o.dt_s, observe)?;
    voice(plan, trace, utterance, o, clock)
}

/// The sound and report of an executed plan: its source frames, the time-domain synthesis and
/// the segment measurements. `clock` is when saying began (the report's wall time runs from it).
pub fn voice(
    plan: &Plan,
    trace: execute::Trace,
    utterance: &str,
    o: &SpeakOptions,
    clock: Instant,
) -> Result<Utterance> {
    let segs = segments::segments(plan, &trace);
    let src = segments::source_frames(plan, &trace, &segs);
    let synth_clock = Instant::now();
    let td = TdOptions {
        sample_rate: o.sample_rate,
        ..Default::default()
    };
    let nose = nasal_tract()?;
    let sources = Sources {
        bursts: &src.bursts,
        nasal: src.nasal().then_some(NasalBranch {
            tract: &nose,
            at_m: src.velum_at_m,
            port_m2: &src.port_m2,
        }),
        frication: if src.fricated() { &src.frication } else { &[] },
    };
    let out = synthesize_speech(&src.frames, &sources, plan.duration_s, &td)?;
    let synth_s = synth_clock.elapsed().as_secs_f64();
    let fs = f64::from(out.sample_rate);
    let segments = report::segment_reports(&segs, &trace, &out.samples, fs);
    let wall_s = clock.elapsed().as_secs_f64();
    let report = SpeakReport {
        utterance: utterance.to_string(),
        segments,
        duration_s: plan.duration_s,
        wall_s,
        realtime_factor: plan.duration_s / wall_s,
        dt_s: o.dt_s,
        scheme: "trapezoidal, exact Newton per step, contact on (tongue–palate with the soft velum, teeth, pharynx, jaw)",
        activation_tau_s: [plan::TAU_RISE_S, plan::TAU_FALL_S],
        solver: trace.stats,
        synthesis: SynthesisReport {
            model: synthesis_model(&src),
            sample_rate: out.sample_rate,
            internal_rate: out.internal_rate,
            sections: out.sections,
            section_cm: out.section_cm,
            bursts: src.bursts.len(),
            wall_s: synth_s,
            realtime_factor: plan.duration_s / synth_s.max(1e-12),
        },
    };
    let epg = trace.states.into_iter().map(|s| (s.t_s, s.epg)).collect();
    Ok(Utterance {
        report,
        samples: out.samples,
        epg,
    })
}

/// EPG frames as CSV: `t_s` then the 62 electrodes `rRcC` (row 1 front, column 1 first), 0/1.
pub fn epg_csv(frames: &[(f64, EpgFrame)]) -> String {
    let mut s = String::from("t_s");
    if let Some((_, f)) = frames.first() {
        for (r, row) in f.rows.iter().enumerate() {
            let first = if row.len() < 8 { 2 } else { 1 };
            for c in 0..row.len() {
                s.push_str(&format!(",r{}c{}", r + 1, c + first));
            }
        }
    }
    s.push('\n');
    for (t, f) in frames {
        s.push_str(&format!("{t:.4}"));
        for b in f.bits() {
            s.push(',');
            s.push(if b == 1 { '1' } else { '0' });
        }
        s.push('\n');
    }
    s
}
