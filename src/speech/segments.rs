#![warn(missing_docs)]
//! Acoustic segments of an executed plan: closures found in the simulated tract (the stop's
//! place sealed), vowels between them; and the glottal source's voicing, F0 and release bursts
//! that follow from them.
use super::execute::Trace;
use super::plan::{Kind, Plan};
use crate::acoustics::area3d::places::Place;
use crate::acoustics::synth_td::{Burst, TractFrame};

/// Delay from a command's onset to the tract's arrival (s): the activation rise (15 ms) plus the
/// tongue's response to 80 % of equilibrium (47 ms, mean of the 18 units; README).
pub const MOTOR_LAG_S: f64 = 0.06;
/// Voice onset time after the release of a voiceless stop, s (Japanese /k/ 20–40 ms, /t/
/// 15–30 ms; one value for both).
pub const VOT_S: f64 = 0.025;
/// Voicing ramps: utterance onset, utterance offset, devoicing edges (s).
pub const RAMP_S: (f64, f64, f64) = (0.02, 0.03, 0.005);
/// How long after a stop's command ends its closure may still be found, s.
pub const CLOSURE_SEARCH_S: f64 = 0.15;
/// F0 declination over the utterance: F0 falls from (1 + d) to (1 − d) times the mean.
pub const DECLINATION: f64 = 0.05;

/// One acoustic segment; a stop's `closed` says whether the tract sealed at its place.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// The phoneme, as typed.
    pub phoneme: String,
    /// What kind of sound it is.
    pub kind: Kind,
    /// Start of the segment (s).
    pub start_s: f64,
    /// End of the segment (s).
    pub end_s: f64,
    /// Stops: sealed at the place (the interval is the measured closure) or not (the command's
    /// interval shifted by [`MOTOR_LAG_S`]).
    pub closed: bool,
    /// Stops: where the seal is (distance from the glottis, m, at its last sealed step).
    pub at_m: f64,
}

/// The place a stop seals: velar for k g, alveolar for t d.
pub fn stop_place(phoneme: &str) -> Place {
    match phoneme {
        "k" | "g" => Place::Velar,
        _ => Place::Alveolar,
    }
}

/// The longest run of steps in [t0, t1] with `place` sealed: (first t, last t, seal position m).
fn sealed_run(trace: &Trace, place: Place, t0: f64, t1: f64) -> Option<(f64, f64, f64)> {
    let mut best: Option<(f64, f64, f64)> = None;
    let mut run: Option<(f64, f64, f64)> = None;
    for s in trace.states.iter().filter(|s| s.t_s >= t0 && s.t_s <= t1) {
        let c = s.constrictions.iter().find(|c| c.place == place);
        match c.filter(|c| c.closed_cm > 0.0) {
            Some(c) => {
                let r = run.get_or_insert((s.t_s, s.t_s, 0.0));
                (r.1, r.2) = (s.t_s, c.at_cm * 0.01);
            }
            None => run = None,
        }
        if let Some(r) = run {
            if best.is_none_or(|b| r.1 - r.0 > b.1 - b.0) {
                best = Some(r);
            }
        }
    }
    best
}

/// The segments: stops at their measured closures (or their lagged commands), vowels filling
/// the time between their neighbours.
pub fn segments(plan: &Plan, trace: &Trace) -> Vec<Segment> {
    let mut raw: Vec<Segment> = plan
        .commands
        .iter()
        .map(|c| {
            let nominal = (c.onset_s + MOTOR_LAG_S, c.offset_s + MOTOR_LAG_S);
            let sealed = match c.kind {
                Kind::Stop { .. } => sealed_run(
                    trace,
                    stop_place(&c.phoneme),
                    c.onset_s,
                    c.offset_s + CLOSURE_SEARCH_S,
                ),
                Kind::Vowel => None,
            };
            let (start_s, end_s, at_m) = sealed.unwrap_or((nominal.0, nominal.1, 0.0));
            Segment {
                phoneme: c.phoneme.clone(),
                kind: c.kind,
                start_s,
                end_s,
                closed: sealed.is_some(),
                at_m,
            }
        })
        .collect();
    let n = raw.len();
    for i in 0..n {
        if raw[i].kind != Kind::Vowel {
            continue;
        }
        if i > 0 {
            raw[i].start_s = raw[i - 1].end_s;
        }
        if i + 1 < n {
            raw[i].end_s = raw[i + 1].start_s.max(raw[i].start_s);
        }
    }
    raw
}

/// Linear ramp from 0 at `a` to 1 at `b`.
fn ramp(t: f64, a: f64, b: f64) -> f64 {
    ((t - a) / (b - a).max(1e-9)).clamp(0.0, 1.0)
}

/// Voicing at t: on from the first segment (ramped), off after the last; off through a
/// voiceless stop's closure until [`VOT_S`] after its release.
pub fn voicing(segs: &[Segment], t: f64) -> f64 {
    let (Some(first), Some(last)) = (segs.first(), segs.last()) else {
        return 0.0;
    };
    let (up, down, edge) = RAMP_S;
    let mut v =
        ramp(t, first.start_s - up, first.start_s) * (1.0 - ramp(t, last.end_s, last.end_s + down));
    for s in segs {
        if let Kind::Stop { voiced: false } = s.kind {
            let off = ramp(t, s.start_s - edge, s.start_s);
            let on = ramp(t, s.end_s + VOT_S, s.end_s + VOT_S + edge);
            v *= 1.0 - off * (1.0 - on);
        }
    }
    v
}

/// The synthesiser's frames (one per step) and the release bursts of the sealed stops.
pub fn source_frames(
    plan: &Plan,
    trace: &Trace,
    segs: &[Segment],
) -> (Vec<TractFrame>, Vec<Burst>) {
    let dur = plan.duration_s.max(1e-9);
    let frames = trace
        .states
        .iter()
        .map(|s| TractFrame {
            t_s: s.t_s,
            area: s.area.clone(),
            voicing: voicing(segs, s.t_s),
            f0_hz: plan.f0_hz * (1.0 + DECLINATION * (1.0 - 2.0 * s.t_s / dur)),
        })
        .collect();
    let bursts = segs
        .iter()
        .filter(|s| s.closed)
        .map(|s| Burst {
            t_s: s.end_s + trace.dt_s,
            at_m: s.at_m + 0.005,
        })
        .collect();
    (frames, bursts)
}
