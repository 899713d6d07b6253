#![warn(missing_docs)]
//! What an utterance measured, per acoustic segment: a vowel's formants at its middle (LPC of
//! the synthesised sound, and the chain-matrix formants of the tract there) and the Japanese
//! vowel it is nearest; a stop's closure (narrowest section, its place, sealed length), its level
//! against the vowels and the EPG contacts per zone.
use super::execute::Trace;
use super::plan::Kind;
use super::segments::Segment;
use crate::acoustics::area3d::epg::Zone;
use crate::acoustics::area3d::places::{narrowest, Place};
use crate::acoustics::lpc::track_formants;
use crate::acoustics::{formant_frequencies, nearest_vowel};

/// Half-width of the window analysed around a segment's middle, s (two 40 ms LPC frames).
pub const MID_WINDOW_S: f64 = 0.04;
/// Half-width of the window whose level is compared (closure and vowel middles), s.
pub const LEVEL_WINDOW_S: f64 = 0.015;
/// How far outside a closure its transitions are read, s: about the first and last glottal
/// pulse of the vowels beside it, where formant transitions are measured (Delattre, Liberman &
/// Cooper 1955; Kewley-Port 1982).
pub const TRANSITION_S: f64 = 0.01;

/// A vowel's measurement at its middle.
#[derive(Debug, Clone, serde::Serialize)]
pub struct VowelReport {
    /// F1–F3 by LPC of the synthesised sound (Hz; empty if LPC found fewer).
    pub formants_hz: Vec<f64>,
    /// F1–F3 of the tract's chain-matrix transfer function at the middle step (Hz).
    pub tract_formants_hz: Vec<f64>,
    /// The nearest Japanese vowel mean (thesis Table 5.3) to the LPC F1, F2.
    pub heard_as: String,
}

/// A stop's measurement at its closure's middle.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ClosureReport {
    /// The tract sealed at the stop's place during the segment.
    pub sealed: bool,
    /// The stop's place of articulation.
    pub place: Place,
    /// Narrowest section above the larynx at the middle step and where it is.
    pub min_area_cm2: f64,
    /// Where the narrowest section is.
    pub narrowest_place: Place,
    /// Length of the sections at the area floor at the stop's place (cm).
    pub closed_cm: f64,
    /// RMS level of the sound at the closure's middle relative to the vowels' middles, dB.
    pub level_db: f64,
    /// EPG electrodes in contact per zone at the middle step: alveolar, palatal, velar.
    pub epg_contacts: [usize; 3],
    /// EPG rows fully in contact at the middle step (row 1 front).
    pub epg_full_rows: Vec<usize>,
    /// F1–F3 of the tract (chain matrix, Hz) [`TRANSITION_S`] before the closure starts and
    /// after it ends: where the transitions into and out of it arrive.
    pub formants_into_hz: Vec<f64>,
    /// See `formants_into_hz` (after the closure ends).
    pub formants_out_hz: Vec<f64>,
}

/// One acoustic segment of the report.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SegmentReport {
    /// The phoneme, as typed.
    pub phoneme: String,
    /// What kind of sound it is.
    pub kind: Kind,
    /// Start of the acoustic segment (s).
    pub start_s: f64,
    /// End of the acoustic segment (s).
    pub end_s: f64,
    /// The vowel's measurement (vowels only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vowel: Option<VowelReport>,
    /// The closure's measurement (stops only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub closure: Option<ClosureReport>,
}

/// RMS of `x` over [t − half, t + half] at rate `fs` (0 outside the signal).
fn rms(x: &[f64], fs: f64, t: f64, half: f64) -> f64 {
    let i0 = ((t - half) * fs).max(0.0) as usize;
    let i1 = (((t + half) * fs) as usize).min(x.len());
    if i1 <= i0 {
        return 0.0;
    }
    (x[i0..i1].iter().map(|v| v * v).sum::<f64>() / (i1 - i0) as f64).sqrt()
}

fn middle(s: &Segment) -> f64 {
    0.5 * (s.start_s + s.end_s)
}

/// The state nearest time t.
fn state_at(trace: &Trace, t: f64) -> &super::execute::TractState {
    let k = ((t / trace.dt_s).round() as usize).min(trace.states.len() - 1);
    &trace.states[k]
}

/// F1–F3 of the tract's chain-matrix transfer function at the step nearest t (Hz).
fn tract_formants(trace: &Trace, t: f64) -> Vec<f64> {
    formant_frequencies(&state_at(trace, t).area, 3)
}

fn vowel_report(seg: &Segment, trace: &Trace, x: &[f64], fs: f64) -> VowelReport {
    let t = middle(seg);
    let i0 = ((t - MID_WINDOW_S) * fs).max(0.0) as usize;
    let i1 = (((t + MID_WINDOW_S) * fs) as usize).min(x.len());
    let order = 2 + fs as usize / 1000;
    let lpc = if i1 > i0 {
        track_formants(&x[i0..i1], fs, order, 5000.0, 3)
    } else {
        Vec::new()
    };
    let tract = tract_formants(trace, t);
    let heard = match lpc.as_slice() {
        [f1, f2, ..] => nearest_vowel(*f1, *f2),
        _ => "?",
    };
    VowelReport {
        formants_hz: lpc,
        tract_formants_hz: tract,
        heard_as: heard.to_string(),
    }
}

fn closure_report(
    seg: &Segment,
    trace: &Trace,
    x: &[f64],
    fs: f64,
    vowel_rms: f64,
) -> ClosureReport {
    let t = middle(seg);
    let st = state_at(trace, t);
    let place = super::segments::stop_place(&seg.phoneme);
    let narrow = narrowest(&st.constrictions);
    let at = st.constrictions.iter().find(|c| c.place == place);
    let level = rms(x, fs, t, LEVEL_WINDOW_S);
    let zone = |z| st.epg.zone_count(z).0;
    ClosureReport {
        sealed: seg.closed,
        place,
        min_area_cm2: narrow.map_or(f64::NAN, |c| c.min_area_cm2),
        narrowest_place: narrow.map_or(place, |c| c.place),
        closed_cm: at.map_or(0.0, |c| c.closed_cm),
        level_db: 20.0 * (level.max(1e-300) / vowel_rms.max(1e-300)).log10(),
        epg_contacts: [zone(Zone::Alveolar), zone(Zone::Palatal), zone(Zone::Velar)],
        epg_full_rows: st.epg.full_rows(),
        formants_into_hz: tract_formants(trace, (seg.start_s - TRANSITION_S).max(0.0)),
        formants_out_hz: tract_formants(trace, seg.end_s + TRANSITION_S),
    }
}

/// The report of every segment from the trace and the synthesised sound `x` at rate `fs`.
pub fn segment_reports(segs: &[Segment], trace: &Trace, x: &[f64], fs: f64) -> Vec<SegmentReport> {
    let vowels: Vec<f64> = segs
        .iter()
        .filter(|s| s.kind == Kind::Vowel)
        .map(|s| rms(x, fs, middle(s), LEVEL_WINDOW_S))
        .collect();
    let vowel_rms = vowels.iter().sum::<f64>() / vowels.len().max(1) as f64;
    segs.iter()
        .map(|s| SegmentReport {
            phoneme: s.phoneme.clone(),
            kind: s.kind,
            start_s: s.start_s,
            end_s: s.end_s,
            vowel: (s.kind == Kind::Vowel).then(|| vowel_report(s, trace, x, fs)),
            closure: (s.kind != Kind::Vowel).then(|| closure_report(s, trace, x, fs, vowel_rms)),
        })
        .collect()
}
