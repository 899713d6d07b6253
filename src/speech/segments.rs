#![warn(missing_docs)]
//! Acoustic segments of an executed plan: closures found in the simulated tract (the stop's or
//! nasal's place sealed), fricatives where their place narrows, vowels between them; and what
//! the synthesis takes from them: the glottal source's voicing and F0, the release bursts, the
//! velopharyngeal port's area and the frication source.
use super::execute::{Trace, TractState};
use super::plan::{Kind, Plan};
use crate::acoustics::area3d::places::{Constriction, Place};
use crate::acoustics::synth_td::frication::{
    orifice_flow, source_pressure, GLOTTIS_ABDUCTED_M2, LUNG_PRESSURE_PA,
};
use crate::acoustics::synth_td::{Burst, Frication, TractFrame};
use crate::acoustics::{AreaFunction, AREA_FLOOR_CM2};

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
/// A fricative's segment: the steps with its place narrower than this, cm² (three times the
/// /s/ target's 0.1 cm²; with the glottis abducted the source there, K·U³/A^(5/2), is 8 dB below
/// its strength at 0.1 cm²: 618 against 332 cm³/s of flow offsets most of the wider area).
pub const FRICATION_MAX_CM2: f64 = 0.3;
/// Time the velum takes to lower before a nasal's closure and to rise after its release, s
/// (a raised-cosine ramp; assumed, docs/design/acoustics.md).
pub const VELUM_RAMP_S: f64 = 0.06;
/// The frication source sits where the jet leaves the constriction: the first section
/// downstream of the narrowest whose area is this many times the narrowest's.
pub const JET_EXIT_RATIO: f64 = 2.0;

/// One acoustic segment; a stop's or nasal's `closed` says whether the tract sealed at its
/// place, a fricative's `narrowed` whether its place got narrower than [`FRICATION_MAX_CM2`].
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
    /// Stops and nasals: sealed at the place (the interval is the measured closure) or not (the
    /// command's interval shifted by [`MOTOR_LAG_S`]).
    pub closed: bool,
    /// Fricatives: narrowed below [`FRICATION_MAX_CM2`] at the place (the interval is the
    /// measured one) or not (the lagged command's).
    pub narrowed: bool,
    /// Stops and nasals: where the seal is (distance from the glottis, m, at its last sealed
    /// step); fricatives: the narrowest section at its last narrow step.
    pub at_m: f64,
    /// Velopharyngeal port area the segment's command asks for, cm².
    pub velum_cm2: f64,
}

/// The place a consonant closes or narrows: velar for k g, alveolar for t d n s.
pub fn stop_place(phoneme: &str) -> Place {
    match phoneme {
        "k" | "g" => Place::Velar,
        _ => Place::Alveolar,
    }
}

/// The longest run of steps in [t0, t1] with `place` sealed: (first t, last t, seal position m).
fn sealed_run(trace: &Trace, place: Place, t0: f64, t1: f64) -> Option<(f64, f64, f64)> {
    longest_run(trace, place, t0, t1, &|c| c.closed_cm > 0.0)
}

/// The longest run of steps in [t0, t1] with `place` narrower than [`FRICATION_MAX_CM2`].
fn narrow_run(trace: &Trace, place: Place, t0: f64, t1: f64) -> Option<(f64, f64, f64)> {
    longest_run(trace, place, t0, t1, &|c| {
        c.min_area_cm2 < FRICATION_MAX_CM2
    })
}

/// The longest run of steps in [t0, t1] whose constriction at `place` passes `hold`: (first t,
/// last t, the constriction's position m at the last step).
fn longest_run(
    trace: &Trace,
    place: Place,
    t0: f64,
    t1: f64,
    hold: &dyn Fn(&Constriction) -> bool,
) -> Option<(f64, f64, f64)> {
    let mut best: Option<(f64, f64, f64)> = None;
    let mut run: Option<(f64, f64, f64)> = None;
    for s in trace.states.iter().filter(|s| s.t_s >= t0 && s.t_s <= t1) {
        let c = s.constrictions.iter().find(|c| c.place == place);
        match c.filter(|c| hold(c)) {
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

/// The segments: stops and nasals at their measured closures, fricatives where their place is
/// narrow (or either at their lagged commands), vowels filling the time between their
/// neighbours.
pub fn segments(plan: &Plan, trace: &Trace) -> Vec<Segment> {
    let mut raw: Vec<Segment> = plan
        .commands
        .iter()
        .map(|c| {
            let nominal = (c.onset_s + MOTOR_LAG_S, c.offset_s + MOTOR_LAG_S);
            let (place, t1) = (stop_place(&c.phoneme), c.offset_s + CLOSURE_SEARCH_S);
            let measured = match c.kind {
                Kind::Stop { .. } | Kind::Nasal => sealed_run(trace, place, c.onset_s, t1),
                Kind::Fricative => narrow_run(trace, place, c.onset_s, t1),
                Kind::Vowel => None,
            };
            let (start_s, end_s, at_m) = measured.unwrap_or((nominal.0, nominal.1, 0.0));
            Segment {
                phoneme: c.phoneme.clone(),
                kind: c.kind,
                start_s,
                end_s,
                closed: c.kind.closes() && measured.is_some(),
                narrowed: c.kind == Kind::Fricative && measured.is_some(),
                at_m,
                velum_cm2: c.velum_cm2,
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
/// voiceless stop's closure until [`VOT_S`] after its release, and through a fricative (the
/// glottis abducted) until its end.
pub fn voicing(segs: &[Segment], t: f64) -> f64 {
    let (Some(first), Some(last)) = (segs.first(), segs.last()) else {
        return 0.0;
    };
    let (up, down, edge) = RAMP_S;
    let mut v =
        ramp(t, first.start_s - up, first.start_s) * (1.0 - ramp(t, last.end_s, last.end_s + down));
    for s in segs {
        let vot = match s.kind {
            Kind::Stop { voiced: false } => VOT_S,
            Kind::Fricative => 0.0,
            _ => continue,
        };
        let off = ramp(t, s.start_s - edge, s.start_s);
        let on = ramp(t, s.end_s + vot, s.end_s + vot + edge);
        v *= 1.0 - off * (1.0 - on);
    }
    v
}

/// Raised-cosine ramp from 0 at `a` to 1 at `b`.
fn smooth_ramp(t: f64, a: f64, b: f64) -> f64 {
    0.5 - 0.5 * (std::f64::consts::PI * ramp(t, a, b)).cos()
}

/// The velopharyngeal port's area at t, cm²: each segment's `velum_cm2`, reached
/// [`VELUM_RAMP_S`] before the segment by a raised-cosine lowering and released over as long
/// after it; the largest where segments' ramps overlap.
pub fn port_cm2(segs: &[Segment], t: f64) -> f64 {
    segs.iter()
        .filter(|s| s.velum_cm2 > 0.0)
        .map(|s| {
            let down = smooth_ramp(t, s.start_s - VELUM_RAMP_S, s.start_s);
            let up = smooth_ramp(t, s.end_s, s.end_s + VELUM_RAMP_S);
            s.velum_cm2 * down * (1.0 - up)
        })
        .fold(0.0, f64::max)
}

/// Distance from the glottis (m) where the jet leaves a constriction whose narrowest section
/// (`a_min_cm2`) is centred at `at_cm`: the start of the first section downstream at least
/// [`JET_EXIT_RATIO`] times as wide (the lip end if none is).
pub fn jet_exit_m(area: &AreaFunction, at_cm: f64, a_min_cm2: f64) -> f64 {
    let mut start = 0.0;
    let wide = JET_EXIT_RATIO * a_min_cm2.max(AREA_FLOOR_CM2) * 1e-4;
    for s in &area.sections {
        if start > at_cm * 0.01 && s.area_m2 >= wide {
            return start;
        }
        start += s.length_m;
    }
    start
}

/// A fricative's steady flow and source at one state with voicing `v`: the lung pressure across
/// the glottis (abducted as the voicing falls: A_g = [`GLOTTIS_ABDUCTED_M2`] (1 − v)) and the
/// narrowest section at `place` in series; (flow m³/s, source).
pub fn frication_at(state: &TractState, place: Place, v: f64) -> (f64, Frication) {
    let Some(c) = state.constrictions.iter().find(|c| c.place == place) else {
        return (0.0, Frication::default());
    };
    let a_c = c.min_area_cm2.max(AREA_FLOOR_CM2) * 1e-4;
    let u = orifice_flow(LUNG_PRESSURE_PA, GLOTTIS_ABDUCTED_M2 * (1.0 - v), a_c);
    let source = Frication {
        at_m: jet_exit_m(&state.area, c.at_cm, c.min_area_cm2),
        pressure_pa: source_pressure(u, a_c),
    };
    (u, source)
}

/// The frication source of one state: its fricative's (the one whose segment, widened by the
/// devoicing edges, holds t), else silent.
fn frication_frame(segs: &[Segment], state: &TractState, v: f64) -> Frication {
    let edge = RAMP_S.2;
    let t = state.t_s;
    segs.iter()
        .find(|s| s.kind == Kind::Fricative && t >= s.start_s - edge && t <= s.end_s + edge)
        .map_or(Frication::default(), |s| {
            frication_at(state, stop_place(&s.phoneme), v).1
        })
}

/// What the synthesis takes from an executed plan, one entry per step where per frame.
#[derive(Debug, Clone)]
pub struct SourceFrames {
    /// The tract and glottal source of each step.
    pub frames: Vec<TractFrame>,
    /// The release bursts of the sealed stops.
    pub bursts: Vec<Burst>,
    /// The velopharyngeal port's area at each step, m².
    pub port_m2: Vec<f64>,
    /// Where the nasal branch joins (the mean over the steps of the pharynx–velum boundary), m.
    pub velum_at_m: f64,
    /// The frication source at each step.
    pub frication: Vec<Frication>,
}

impl SourceFrames {
    /// Whether the port opens at any step (else the synthesis needs no nasal branch).
    pub fn nasal(&self) -> bool {
        self.port_m2.iter().any(|&a| a > 0.0)
    }

    /// Whether a frication source sounds at any step.
    pub fn fricated(&self) -> bool {
        self.frication.iter().any(|f| f.pressure_pa > 0.0)
    }
}

/// The synthesiser's frames (one per step), the release bursts of the sealed stops (a nasal's
/// release has none: the pressure behind it escaped through the nose), the port's area and the
/// frication source per step.
pub fn source_frames(plan: &Plan, trace: &Trace, segs: &[Segment]) -> SourceFrames {
    let dur = plan.duration_s.max(1e-9);
    let frames: Vec<TractFrame> = trace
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
        .filter(|s| s.closed && matches!(s.kind, Kind::Stop { .. }))
        .map(|s| Burst {
            t_s: s.end_s + trace.dt_s,
            at_m: s.at_m + 0.005,
        })
        .collect();
    let port_m2 = trace
        .states
        .iter()
        .map(|s| port_cm2(segs, s.t_s) * 1e-4)
        .collect();
    let n = trace.states.len().max(1) as f64;
    let velum_at_m = trace.states.iter().map(|s| s.velum_at_m).sum::<f64>() / n;
    let frication = trace
        .states
        .iter()
        .zip(&frames)
        .map(|(s, f)| frication_frame(segs, s, f.voicing))
        .collect();
    SourceFrames {
        frames,
        bursts,
        port_m2,
        velum_at_m,
        frication,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(kind: Kind, start_s: f64, end_s: f64, velum_cm2: f64) -> Segment {
        Segment {
            phoneme: "n".into(),
            kind,
            start_s,
            end_s,
            closed: true,
            narrowed: false,
            at_m: 0.15,
            velum_cm2,
        }
    }

    /// The port opens over the 60 ms before a nasal's closure, holds through it and shuts over
    /// the 60 ms after; half open half-way through each ramp.
    #[test]
    fn the_port_ramps_around_the_nasal() {
        let segs = [
            seg(Kind::Vowel, 0.0, 0.3, 0.0),
            seg(Kind::Nasal, 0.3, 0.4, 0.25),
        ];
        let at = |t| port_cm2(&segs, t);
        assert_eq!(at(0.2), 0.0);
        assert!((at(0.27) - 0.125).abs() < 1e-12);
        assert_eq!((at(0.3), at(0.35), at(0.4)), (0.25, 0.25, 0.25));
        assert!((at(0.43) - 0.125).abs() < 1e-12);
        assert_eq!(at(0.47), 0.0);
    }

    /// A fricative is voiceless from its start to its end; a nasal keeps the voice.
    #[test]
    fn fricatives_are_voiceless_and_nasals_voiced() {
        let v = |kind| {
            let segs = [
                seg(Kind::Vowel, 0.05, 0.3, 0.0),
                seg(kind, 0.3, 0.4, 0.0),
                seg(Kind::Vowel, 0.4, 0.6, 0.0),
            ];
            [0.2, 0.35, 0.5].map(|t| voicing(&segs, t))
        };
        assert_eq!(v(Kind::Fricative), [1.0, 0.0, 1.0]);
        assert_eq!(v(Kind::Nasal), [1.0, 1.0, 1.0]);
    }

    /// The jet leaves where the tract first widens to twice the narrowest area downstream.
    #[test]
    fn the_jet_leaves_where_the_tract_widens() {
        let af =
            AreaFunction::from_cm(&[(10.0, 3.0), (1.0, 0.1), (0.5, 0.15), (2.0, 2.0)]).unwrap();
        assert!((jet_exit_m(&af, 10.5, 0.1) - 0.115).abs() < 1e-12);
        assert!((jet_exit_m(&af, 13.0, 2.0) - 0.135).abs() < 1e-12);
    }
}
