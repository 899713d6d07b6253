//! The time-domain synthesiser (Kelly–Lochbaum line with losses, `acoustics::synth_td`) against
//! closed forms and the chain-matrix model: a uniform tube's odd quarter-wavelength resonances,
//! measured MRI vowels' formants by LPC of the synthesised sound, a closure's level, and a
//! fast-moving tract staying finite and bounded.
use glossa::acoustics::area_csv::read_vowel_tract;
use glossa::acoustics::fft::fft_in_place;
use glossa::acoustics::lpc::track_formants;
use glossa::acoustics::synth::{glottal_flow, SynthParams};
use glossa::acoustics::synth_td::nasal::nasal_tract;
use glossa::acoustics::synth_td::{
    synthesize_speech, synthesize_td, Burst, Frication, NasalBranch, Source, Sources, TdOptions,
    TractFrame,
};
use glossa::acoustics::{formants, pressure_at_distance, AreaFunction, TractOptions, C64};

fn frame(t: f64, area: AreaFunction) -> TractFrame {
    TractFrame {
        t_s: t,
        area,
        voicing: 1.0,
        f0_hz: 100.0,
    }
}

/// The `count` highest peaks of |FFT| (Hann window) of `x` below `f_max`, in frequency order,
/// refined by a parabola on the log magnitude (a Hann sidelobe is ≥ 31 dB below its own peak).
fn spectral_peaks(x: &[f64], fs: f64, f_max: f64, count: usize) -> Vec<f64> {
    let n = x.len().next_power_of_two();
    let mut z: Vec<C64> = (0..n)
        .map(|i| {
            let w = if i < x.len() {
                0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / x.len() as f64).cos()
            } else {
                0.0
            };
            C64::new(x.get(i).copied().unwrap_or(0.0) * w, 0.0)
        })
        .collect();
    fft_in_place(&mut z, false);
    let m: Vec<f64> = z[..n / 2]
        .iter()
        .map(|c| c.norm().max(1e-300).ln())
        .collect();
    let df = fs / n as f64;
    let mut peaks: Vec<usize> = (2..m.len() - 1)
        .filter(|&k| (k as f64) * df < f_max && m[k] > m[k - 1] && m[k] >= m[k + 1])
        .collect();
    peaks.sort_by(|&i, &j| m[j].total_cmp(&m[i]));
    peaks.truncate(count);
    peaks.sort_unstable();
    peaks
        .into_iter()
        .map(|k| {
            let (a, b, c) = (m[k - 1], m[k], m[k + 1]);
            (k as f64 + 0.5 * (a - c) / (a - 2.0 * b + c)) * df
        })
        .collect()
}

/// A lossless uniform tube closed at the glottis, ideally open at the lips, rings at
/// F_n = (2n − 1)c/4L: 500, 1500, 2500, 3500 Hz for L = 17.5 cm (c = 350 m/s). At 16 kHz the
/// line (Δx = 0.3646 cm) holds 17.5 cm exactly; at 44.1 kHz (Δx = 0.3968 cm) 44 sections,
/// 17.46 cm, whose resonances are 0.22 % higher.
#[test]
fn uniform_tube_rings_at_odd_quarter_wavelengths() {
    let af = AreaFunction::uniform(17.5, 4.0, 35).unwrap();
    for rate in [16_000u32, 44_100] {
        let o = TdOptions {
            sample_rate: rate,
            losses: TractOptions::lossless(false),
            source: Source::Impulse,
            ..Default::default()
        };
        let out = synthesize_td(&[frame(0.0, af.clone())], &[], 1.0, &o).unwrap();
        let line_m = out.sections as f64 * out.section_cm * 0.01;
        let peaks = spectral_peaks(&out.samples, rate as f64, 3800.0, 4);
        eprintln!(
            "{rate} Hz: {} sections, {:.3} cm, peaks {peaks:.1?}",
            out.sections,
            line_m * 100.0
        );
        assert_eq!(peaks.len(), 4, "{peaks:?}");
        for (n, f) in peaks.iter().enumerate() {
            let exact = (2 * n + 1) as f64 * 500.0;
            let line = (2 * n + 1) as f64 * 350.0 / (4.0 * line_m);
            assert!((f / line - 1.0).abs() < 5e-4, "F{}: {f} vs {line}", n + 1);
            assert!((f / exact - 1.0).abs() < 3e-3, "F{}: {f} vs {exact}", n + 1);
        }
    }
}

/// F1–F3 by LPC of the synthesised sound (all losses, radiation, Rosenberg source at 100 Hz)
/// against the chain-matrix formants of the same tract: a uniform tube and six MRI vowels of
/// Story, Titze & Hoffman (1996), within 5 % each (the LPC of the frequency-domain synthesis
/// finds the transfer function's peaks within 3.6 %, docs/design/acoustics.md).
#[test]
fn vowel_formants_by_lpc_match_the_chain_matrix() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/area-functions/story1996.csv");
    let mut tracts = vec![(
        "uniform".to_string(),
        AreaFunction::uniform(17.5, 3.0, 35).unwrap(),
    )];
    for v in ["i", "ɑ", "u", "æ", "o", "ʌ"] {
        let af = AreaFunction::from_cm(&read_vowel_tract(&path, v).unwrap()).unwrap();
        tracts.push((v.to_string(), af));
    }
    let mut worst = 0.0f64;
    for (name, af) in tracts {
        let tf: Vec<f64> = formants(&af, &TractOptions::default())
            .iter()
            .take(3)
            .map(|f| f.freq_hz)
            .collect();
        let o = TdOptions::default();
        let out = synthesize_td(&[frame(0.0, af)], &[], 0.5, &o).unwrap();
        assert!(out.samples.iter().all(|v| v.is_finite()));
        let lpc = track_formants(&out.samples, 16_000.0, 18, 5000.0, 3);
        let err: Vec<f64> = tf
            .iter()
            .zip(&lpc)
            .map(|(a, b)| 100.0 * (b / a - 1.0))
            .collect();
        eprintln!("/{name}/: chain matrix {tf:.0?} Hz, LPC of the line's sound {lpc:.0?} Hz, {err:+.1?} %");
        assert_eq!(lpc.len(), 3, "/{name}/: {lpc:?}");
        worst = err.iter().fold(worst, |w, e| w.max(e.abs()));
    }
    eprintln!("largest |error| {worst:.2} %");
    assert!(worst < 5.0, "{worst}");
}

/// The level the chain matrix predicts for `af` driven by `src` (16 kHz): Σ |S(f)|²|P(f)/U(f)|²
/// over the FFT bins, P/U the pressure at 1 m (the same radiation as the line's output).
fn chain_matrix_power(af: &AreaFunction, src: &[f64]) -> f64 {
    let n = src.len().next_power_of_two();
    let mut z: Vec<C64> = (0..n)
        .map(|i| C64::new(src.get(i).copied().unwrap_or(0.0), 0.0))
        .collect();
    fft_in_place(&mut z, false);
    let freqs: Vec<f64> = (1..n / 2).map(|k| k as f64 * 16_000.0 / n as f64).collect();
    let h = pressure_at_distance(af, &TractOptions::default(), &freqs, 1.0);
    (1..n / 2).map(|k| (z[k] * h[k - 1]).norm_sqr()).sum()
}

/// A tract closed over 1 cm (four sections at the 0.01 cm² floor, which leaks the low
/// harmonics of an ideal flow source) is quieter than the open tract by what the chain matrix
/// predicts for the same source, within 1.5 dB; a tract jumping between the two every 10 ms
/// (interpolated) stays finite with its peak below the open tract's × 3.
#[test]
fn closure_level_matches_the_chain_matrix_and_a_fast_moving_tract_stays_bounded() {
    let open = AreaFunction::uniform(17.0, 3.0, 68).unwrap();
    let mut pairs: Vec<(f64, f64)> = (0..68).map(|_| (0.25, 3.0)).collect();
    for p in &mut pairs[50..54] {
        p.1 = 0.0;
    }
    let closed = AreaFunction::from_cm(&pairs).unwrap();
    let o = TdOptions {
        jitter: 0.0,
        ..Default::default()
    };
    let td_power = |af: &AreaFunction| {
        let x = synthesize_td(&[frame(0.0, af.clone())], &[], 0.3, &o)
            .unwrap()
            .samples;
        x.iter().map(|v| v * v).sum::<f64>()
    };
    let src = glottal_flow(&SynthParams {
        f0_hz: 100.0,
        duration_s: 0.3,
        sample_rate: 16_000,
        jitter: 0.0,
        ..Default::default()
    });
    let td_db = 10.0 * (td_power(&closed) / td_power(&open)).log10();
    let fd_db =
        10.0 * (chain_matrix_power(&closed, &src) / chain_matrix_power(&open, &src)).log10();
    eprintln!("closed over 1 cm re open: line {td_db:.1} dB, chain matrix {fd_db:.1} dB");
    assert!(
        td_db < -10.0 && (td_db - fd_db).abs() < 1.5,
        "{td_db} {fd_db}"
    );
    let frames: Vec<TractFrame> = (0..100)
        .map(|k| {
            frame(
                k as f64 * 0.01,
                if k % 2 == 0 {
                    open.clone()
                } else {
                    closed.clone()
                },
            )
        })
        .collect();
    let x = synthesize_td(&frames, &[], 1.0, &o).unwrap().samples;
    let peak_open = synthesize_td(&[frame(0.0, open)], &[], 0.3, &o)
        .unwrap()
        .samples
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()));
    let peak = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    eprintln!("moving tract: peak {peak:.3} Pa, open tract {peak_open:.3} Pa");
    assert!(
        x.iter().all(|v| v.is_finite()) && peak < 3.0 * peak_open,
        "{peak}"
    );
}

/// A synthesis of frames with release bursts.
type Synthesis<'a> = &'a dyn Fn(&[TractFrame], &[Burst]) -> Vec<f64>;

/// Frames of a vowel (Story et al. 1996 /ɑ/) with voicing, F0 and one release burst: the plain
/// synthesis's sound and `synthesis`'s.
fn with_and_without(synthesis: Synthesis) -> (Vec<f64>, Vec<f64>) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/area-functions/story1996.csv");
    let af = AreaFunction::from_cm(&read_vowel_tract(&path, "ɑ").unwrap()).unwrap();
    let frames: Vec<TractFrame> = (0..40)
        .map(|k| frame(k as f64 * 0.005, af.clone()))
        .collect();
    let bursts = [Burst {
        t_s: 0.1,
        at_m: 0.15,
    }];
    let plain = synthesize_td(&frames, &bursts, 0.2, &TdOptions::default())
        .unwrap()
        .samples;
    (plain, synthesis(&frames, &bursts))
}

/// With the velopharyngeal port shut at every frame (and a frication source of 0 Pa) the nasal
/// branch and the dipole source change nothing: the sound is the plain synthesis's, sample for
/// sample (the three-way junction with a branch of area 0 is the two-way junction).
#[test]
fn a_shut_port_and_a_silent_source_change_nothing() {
    let nose = nasal_tract().unwrap();
    let (plain, branched) = with_and_without(&|frames, bursts| {
        let port = vec![0.0; frames.len()];
        let silent = vec![
            Frication {
                at_m: 0.16,
                pressure_pa: 0.0
            };
            frames.len()
        ];
        let s = Sources {
            bursts,
            nasal: Some(NasalBranch {
                tract: &nose,
                at_m: 0.09,
                port_m2: &port,
            }),
            frication: &silent,
        };
        synthesize_speech(frames, &s, 0.2, &TdOptions::default())
            .unwrap()
            .samples
    });
    let peak = plain.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let worst = plain
        .iter()
        .zip(&branched)
        .fold(0.0f64, |a, (p, q)| a.max((p - q).abs()));
    eprintln!("port shut: largest difference {worst:e} Pa (peak {peak:.3} Pa)");
    assert_eq!(plain.len(), branched.len());
    assert!(worst <= 1e-12 * peak, "{worst}");
}

/// Lossless chain matrix [[A, B], [C, D]] of tube sections `(length m, area m²)` at the
/// complex frequency s = σ + jω (input side first): [P_in, U_in] = K [P_out, U_out], with
/// cos(kl) and j sin(kl) of k = s/jc.
fn chain(sections: &[(f64, f64)], s: C64) -> [[C64; 2]; 2] {
    let (rho_c, j) = (1.14 * 350.0, C64::new(0.0, 1.0));
    let k = s / (j * 350.0);
    let one = C64::new(1.0, 0.0);
    let mut m = [[one, C64::new(0.0, 0.0)], [C64::new(0.0, 0.0), one]];
    for &(l, a) in sections {
        let z = rho_c / a;
        let (c, sn) = ((k * l).cos(), j * (k * l).sin());
        let t = [[c, sn * z], [sn / z, c]];
        m = [
            [
                m[0][0] * t[0][0] + m[0][1] * t[1][0],
                m[0][0] * t[0][1] + m[0][1] * t[1][1],
            ],
            [
                m[1][0] * t[0][0] + m[1][1] * t[1][0],
                m[1][0] * t[0][1] + m[1][1] * t[1][1],
            ],
        ];
    }
    m
}

/// The branched tube's radiated pressure per glottal flow, s·(U_lips + U_nostrils)/U_glottis,
/// ideal open ends, at s = σ + j2πf: with P = 1 at the junction, each front tube carries
/// U_out = 1/B and takes U_in = D/B, the back tube's input flow is U_g = C + D (U_in,oral +
/// U_in,nasal).
fn branched_h(back: &[(f64, f64)], oral: &[(f64, f64)], nasal: &[(f64, f64)], s: C64) -> C64 {
    let (p, o, n) = (chain(back, s), chain(oral, s), chain(nasal, s));
    let (u_lips, u_nose) = (o[0][1].inv(), n[0][1].inv());
    let into_front = o[1][1] * u_lips + n[1][1] * u_nose;
    s * (u_lips + u_nose) / (p[1][0] + p[1][1] * into_front)
}

/// Local extrema of `g` on a 0.5 Hz grid in (50, f_max): maxima (`peaks`) or minima.
fn extrema(g: &dyn Fn(f64) -> f64, f_max: f64, peaks: bool) -> Vec<f64> {
    let grid: Vec<f64> = (100..(2.0 * f_max) as usize)
        .map(|i| i as f64 * 0.5)
        .collect();
    let v: Vec<f64> = grid.iter().map(|&f| g(f)).collect();
    (1..v.len() - 1)
        .filter(|&i| {
            if peaks {
                v[i] > v[i - 1] && v[i] >= v[i + 1]
            } else {
                v[i] < v[i - 1] && v[i] <= v[i + 1]
            }
        })
        .map(|i| grid[i])
        .collect()
}

/// Where `g` is smallest in [lo, hi] on a 0.5 Hz grid.
fn local_minimum(g: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let grid = (0..=((hi - lo) * 2.0) as usize).map(|i| lo + i as f64 * 0.5);
    grid.min_by(|a, b| g(*a).total_cmp(&g(*b))).unwrap_or(lo)
}

/// A lossless uniform 17.5 cm tube (4 cm², 48 sections at 16 kHz) with a nasal branch at its
/// middle (24 sections from the glottis): a 0.5 cm² port section, then 2 cm² to the nostrils,
/// 31 sections (11.30 cm), both ends ideally open. Impulse-driven, the line's spectrum has the
/// resonances and antiresonances of the closed form (chain matrices of the three tubes joined
/// with pressure continuous and the volume velocities summing), each within 0.5 %: the branch
/// adds resonances (the port-closed tube has four below 3.8 kHz) and puts antiresonances between
/// them (read 10 Hz off the jω axis, the line's under an exponential window: the smallest value
/// within 50 Hz of each).
#[test]
fn an_open_port_adds_the_branched_tubes_resonances_and_antiresonances() {
    let o = TdOptions {
        losses: TractOptions::lossless(false),
        source: Source::Impulse,
        ..Default::default()
    };
    let dx = o.section_m();
    let tube = AreaFunction::uniform(17.5, 4.0, 48).unwrap();
    let mut nose_cm = vec![(dx * 100.0, 0.5)];
    nose_cm.extend(std::iter::repeat_n((dx * 100.0, 2.0), 30));
    let nose = AreaFunction::from_cm(&nose_cm).unwrap();
    let port = [0.5e-4];
    let s = Sources {
        nasal: Some(NasalBranch {
            tract: &nose,
            at_m: 24.0 * dx,
            port_m2: &port,
        }),
        ..Default::default()
    };
    let out = synthesize_speech(&[frame(0.0, tube)], &s, 1.0, &o).unwrap();
    let back = vec![(dx, 4e-4); 24];
    let nasal: Vec<(f64, f64)> = std::iter::once((dx, 0.5e-4))
        .chain(std::iter::repeat_n((dx, 2e-4), 30))
        .collect();
    // Poles on the jω axis; the zeros where the line's spectrum is read, 10 Hz off it.
    let sigma = std::f64::consts::PI * 10.0;
    let h = |sig: f64, f: f64| {
        let s = C64::new(sig, 2.0 * std::f64::consts::PI * f);
        branched_h(&back, &back, &nasal, s).norm()
    };
    let poles = extrema(&|f| h(0.0, f), 3800.0, true);
    let zeros = extrema(&|f| h(sigma, f), 3800.0, false);
    let line = spectral_peaks(&out.samples, 16_000.0, 3800.0, poles.len());
    eprintln!(
        "closed form: resonances {poles:.1?} Hz, antiresonances {zeros:.1?} Hz; line {line:.1?} Hz"
    );
    assert!(poles.len() > 4, "{poles:?}");
    assert_eq!(line.len(), poles.len());
    for (a, b) in line.iter().zip(&poles) {
        assert!((a / b - 1.0).abs() < 5e-3, "resonance {a} vs {b}");
    }
    // The spectrum of the impulse response under an exponential window e^(−σt): the transfer
    // function at s = σ + jω, every pole and zero 10 Hz wider, nothing truncated.
    let spectrum = |f: f64| {
        let w = 2.0 * std::f64::consts::PI * f / 16_000.0;
        let decay = sigma / 16_000.0;
        let z: C64 = out
            .samples
            .iter()
            .enumerate()
            .map(|(i, v)| C64::from_polar(v * (-decay * i as f64).exp(), -w * i as f64))
            .sum();
        z.norm()
    };
    for &z in &zeros {
        let near = local_minimum(&spectrum, z - 50.0, z + 50.0);
        eprintln!("antiresonance {z:.1} Hz: line's dip at {near:.1} Hz");
        assert!((near / z - 1.0).abs() < 5e-3, "antiresonance {z} vs {near}");
    }
}
