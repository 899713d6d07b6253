#![warn(missing_docs)]
//! What an utterance measured, per acoustic segment: a vowel's formants at its middle (LPC of
//! the synthesised sound, and the chain-matrix formants of the tract there) and the Japanese
//! vowel it is nearest; a stop's closure (narrowest section, its place, sealed length), its level
//! against the vowels and the EPG contacts per zone; a nasal's closure and murmur (its spectral
//! peak, level and balance, Fujimura 1962); a fricative's constriction, flow and spectrum
//! (centre of gravity, Jongman, Wayland & Wong 2000) and periodicity.
use super::execute::{Trace, TractState};
use super::plan::Kind;
use super::segments::{frication_at, voicing, Segment};
use super::spectrum::{
    centre_of_gravity_hz, peak_below, periodicity, power_spectrum, spectral_balance_db,
};
use crate::acoustics::area3d::epg::Zone;
use crate::acoustics::area3d::places::{narrowest, Place};
use crate::acoustics::lpc::{frame_formants, track_formants};
use crate::acoustics::synth_td::nasal::nasal_tract;
use crate::acoustics::synth_td::{
    synthesize_speech, NasalBranch, Source, Sources, TdOptions, TractFrame,
};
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

/// A nasal's murmur at its closure's middle (Fujimura 1962: a first resonance near 250–300 Hz,
/// little energy above 1 kHz, a few to 15 dB below the vowels).
#[derive(Debug, Clone, serde::Serialize)]
pub struct MurmurReport {
    /// Frequency of the strongest spectral peak below [`MURMUR_PEAK_MAX_HZ`] (Hz).
    pub peak_hz: f64,
    /// The lowest LPC resonance of the middle 40 ms and its bandwidth (Hz; empty if LPC found
    /// none).
    pub lpc_f1_hz: Vec<f64>,
    /// The lowest resonance of the tract at the middle step with the nasal branch (its impulse
    /// response through the line, Hz).
    pub tract_f1_hz: f64,
    /// RMS level relative to the vowels' middles, dB.
    pub level_db: f64,
    /// Spectral balance: energy above 1 kHz against energy below 500 Hz, dB.
    pub balance_db: f64,
    /// The same balance at the vowels' middles (their mean), dB.
    pub vowel_balance_db: f64,
    /// Velopharyngeal port area at the middle step (cm²).
    pub port_cm2: f64,
}

/// A fricative at its segment's middle.
#[derive(Debug, Clone, serde::Serialize)]
pub struct FricationReport {
    /// The place narrowed below the fricative threshold during the segment.
    pub narrowed: bool,
    /// The fricative's place of articulation.
    pub place: Place,
    /// Narrowest section at the place at the middle step (cm²).
    pub min_area_cm2: f64,
    /// Whether any section is sealed at the middle step.
    pub sealed: bool,
    /// Steady airflow through the glottis and the constriction at the middle step (cm³/s).
    pub flow_cm3s: f64,
    /// Spectral centre of gravity (power-weighted mean frequency below [`COG_MAX_HZ`]) of the
    /// middle 30 ms (Hz).
    pub centre_of_gravity_hz: f64,
    /// RMS level relative to the vowels' middles, dB.
    pub level_db: f64,
    /// Largest normalised autocorrelation at lags of 2.5–20 ms (F0 50–400 Hz): near 1 for a
    /// voiced sound, small for noise.
    pub periodicity: f64,
    /// The same at the vowels' middles (their mean).
    pub vowel_periodicity: f64,
}

/// Highest frequency a fricative's centre of gravity counts, Hz: the band of Jongman et al.
/// (2000), who sampled at 22.05 kHz (at 16 kHz output the band ends at 8 kHz).
pub const COG_MAX_HZ: f64 = 11_025.0;

/// Highest frequency a murmur's spectral peak is searched below, Hz.
pub const MURMUR_PEAK_MAX_HZ: f64 = 1000.0;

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
    /// The closure's measurement (stops and nasals).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub closure: Option<ClosureReport>,
    /// The murmur's measurement (nasals only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub murmur: Option<MurmurReport>,
    /// The fricative's measurement (fricatives only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frication: Option<FricationReport>,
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

/// The vowels' mean of `measure` at their middles (0 without vowels).
fn vowel_mean(segs: &[Segment], measure: &dyn Fn(f64) -> f64) -> f64 {
    let v: Vec<f64> = segs
        .iter()
        .filter(|s| s.kind == Kind::Vowel)
        .map(|s| measure(middle(s)))
        .collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// The report of every segment from the trace and the synthesised sound `x` at rate `fs`.
pub fn segment_reports(segs: &[Segment], trace: &Trace, x: &[f64], fs: f64) -> Vec<SegmentReport> {
    let vowel_rms = vowel_mean(segs, &|t| rms(x, fs, t, LEVEL_WINDOW_S));
    let db = |v: f64| 20.0 * (v.max(1e-300) / vowel_rms.max(1e-300)).log10();
    let around = Around { x, fs, db: &db };
    segs.iter()
        .map(|s| SegmentReport {
            phoneme: s.phoneme.clone(),
            kind: s.kind,
            start_s: s.start_s,
            end_s: s.end_s,
            vowel: (s.kind == Kind::Vowel).then(|| vowel_report(s, trace, x, fs)),
            closure: s
                .kind
                .closes()
                .then(|| closure_report(s, trace, x, fs, vowel_rms)),
            murmur: (s.kind == Kind::Nasal).then(|| murmur_report(s, segs, trace, &around)),
            frication: (s.kind == Kind::Fricative)
                .then(|| frication_report(s, segs, trace, &around)),
        })
        .collect()
}

/// The sound a consonant's measurement reads, and its level in dB against the vowels.
struct Around<'a> {
    x: &'a [f64],
    fs: f64,
    db: &'a dyn Fn(f64) -> f64,
}

/// The lowest resonance of the tract at `state` with the nasal branch open to `port_cm2`, Hz:
/// the first spectral peak above 100 Hz of the line's impulse response (0.5 s, every loss), free
/// of the source's harmonics that a spectral peak or an LPC pole of the murmur snap to.
fn tract_murmur_hz(state: &TractState, port_cm2: f64) -> f64 {
    let Ok(nose) = nasal_tract() else {
        return f64::NAN;
    };
    let port = [port_cm2 * 1e-4];
    let frame = TractFrame {
        t_s: 0.0,
        area: state.area.clone(),
        voicing: 0.0,
        f0_hz: 100.0,
    };
    let sources = Sources {
        nasal: Some(NasalBranch {
            tract: &nose,
            at_m: state.velum_at_m,
            port_m2: &port,
        }),
        ..Default::default()
    };
    let o = TdOptions {
        source: Source::Impulse,
        ..Default::default()
    };
    let Ok(out) = synthesize_speech(&[frame], &sources, 0.5, &o) else {
        return f64::NAN;
    };
    let fs = f64::from(out.sample_rate);
    let (p, df) = power_spectrum(&out.samples, fs, 0.25, 0.25);
    let first = ((100.0 / df) as usize).max(1);
    (first..p.len() - 1)
        .find(|&k| p[k] > p[k - 1] && p[k] >= p[k + 1])
        .map_or(f64::NAN, |k| k as f64 * df)
}

fn murmur_report(seg: &Segment, segs: &[Segment], trace: &Trace, a: &Around) -> MurmurReport {
    let t = middle(seg);
    let port_cm2 = super::segments::port_cm2(segs, t);
    let (p, df) = power_spectrum(a.x, a.fs, t, MID_WINDOW_S);
    let vowel_balance = vowel_mean(segs, &|tv| {
        let (pv, dv) = power_spectrum(a.x, a.fs, tv, MID_WINDOW_S);
        spectral_balance_db(&pv, dv)
    });
    let i0 = ((t - 0.02) * a.fs).max(0.0) as usize;
    let i1 = (((t + 0.02) * a.fs) as usize).min(a.x.len());
    let order = 2 + a.fs as usize / 1000;
    let lpc = frame_formants(&a.x[i0.min(i1)..i1], a.fs, order, 5000.0);
    MurmurReport {
        peak_hz: peak_below(&p, df, MURMUR_PEAK_MAX_HZ),
        lpc_f1_hz: lpc
            .first()
            .map_or(Vec::new(), |f| vec![f.freq_hz, f.bandwidth_hz]),
        level_db: (a.db)(rms(a.x, a.fs, t, LEVEL_WINDOW_S)),
        balance_db: spectral_balance_db(&p, df),
        vowel_balance_db: vowel_balance,
        tract_f1_hz: tract_murmur_hz(state_at(trace, t), port_cm2),
        port_cm2,
    }
}

fn frication_report(seg: &Segment, segs: &[Segment], trace: &Trace, a: &Around) -> FricationReport {
    let t = middle(seg);
    let st = state_at(trace, t);
    let place = super::segments::stop_place(&seg.phoneme);
    let (flow, _) = frication_at(st, place, voicing(segs, st.t_s));
    let (p, df) = power_spectrum(a.x, a.fs, t, LEVEL_WINDOW_S);
    let c = st.constrictions.iter().find(|c| c.place == place);
    FricationReport {
        narrowed: seg.narrowed,
        place,
        min_area_cm2: c.map_or(f64::NAN, |c| c.min_area_cm2),
        sealed: st.constrictions.iter().any(|c| c.closed_cm > 0.0),
        flow_cm3s: flow * 1e6,
        centre_of_gravity_hz: centre_of_gravity_hz(&p, df, COG_MAX_HZ),
        level_db: (a.db)(rms(a.x, a.fs, t, LEVEL_WINDOW_S)),
        periodicity: periodicity(a.x, a.fs, t, LEVEL_WINDOW_S),
        vowel_periodicity: vowel_mean(segs, &|tv| periodicity(a.x, a.fs, tv, LEVEL_WINDOW_S)),
    }
}
