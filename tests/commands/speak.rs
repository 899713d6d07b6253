//! `glossa speak` (issue 24): the checks of the issue that hold — the five vowels heard as
//! themselves at their segments' middles, velar and alveolar closures sealed, quiet and seen on the EPG
//! rows, stable at dt 1 ms and 8 syllables/s — and the bad-input contract.
use crate::common;
use glossa::speech::execute::speaking_simulator;
use glossa::speech::plan::{parse_utterance, plan_utterance};
use glossa::speech::report::SegmentReport;
use glossa::speech::{speak, SpeakOptions, Utterance};

fn say(text: &str, rate: f64, dt: f64) -> Utterance {
    let mut sim = speaking_simulator().unwrap();
    let plan = plan_utterance(&parse_utterance(text).unwrap(), rate, 120.0).unwrap();
    let o = SpeakOptions {
        dt_s: dt,
        ..Default::default()
    };
    let u = speak(&mut sim, &plan, text, &o).unwrap();
    for s in &u.report.segments {
        eprintln!("{}", serde_json::to_string(s).unwrap());
    }
    let r = &u.report;
    eprintln!(
        "\"{text}\" rate {rate} dt {dt}: {:.2} s wall, {:.3}× real time, synthesis {:.0}× real time, {} Newton iterations",
        r.wall_s, r.realtime_factor, r.synthesis.realtime_factor, r.solver.newton_iterations
    );
    assert!(u.samples.iter().all(|v| v.is_finite()));
    u
}

fn vowel(s: &SegmentReport) -> &glossa::speech::report::VowelReport {
    s.vowel.as_ref().expect("a vowel segment")
}

/// F1, F2 of a WAV at the times `at` by Praat's Burg analysis (maximum formant 5000 Hz) through
/// parselmouth; None (and a notice) when python3 with parselmouth is not installed.
fn praat_f1_f2(wav: &std::path::Path, at: &[f64]) -> Option<Vec<[f64; 2]>> {
    let script = "import sys, parselmouth\n\
        f = parselmouth.Sound(sys.argv[1]).to_formant_burg(maximum_formant=5000)\n\
        for t in sys.argv[2:]: print(f.get_value_at_time(1, float(t)), f.get_value_at_time(2, float(t)))";
    let mut cmd = std::process::Command::new("python3");
    cmd.args(["-c", script]).arg(wav);
    cmd.args(at.iter().map(|t| t.to_string()));
    let Some(out) = cmd.output().ok().filter(|o| o.status.success()) else {
        eprintln!("skipped the Praat cross-check: python3 with parselmouth is not installed");
        return None;
    };
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    let rows = text.lines().map(|l| {
        let v: Vec<f64> = l
            .split_whitespace()
            .filter_map(|x| x.parse().ok())
            .collect();
        [v[0], v[1]]
    });
    Some(rows.collect())
}

/// "a i u e o" at 4 syllables/s: at each vowel's middle, the LPC formants of the sound are
/// nearest the intended Japanese mean (thesis Table 5.3), and within 5 % of Praat's (F1, F2 of
/// the same WAV, when parselmouth is installed).
#[test]
fn five_vowels_are_heard_as_themselves() {
    let u = say("a i u e o", 4.0, 0.005);
    let heard: Vec<(&str, &str)> = u
        .report
        .segments
        .iter()
        .map(|s| (s.phoneme.as_str(), vowel(s).heard_as.as_str()))
        .collect();
    eprintln!("heard: {heard:?}");
    let hits = heard.iter().filter(|(p, h)| p == h).count();
    assert_eq!(hits, 5, "{heard:?}");
    let wav = common::tmp("aiueo.wav");
    let rate = u.report.synthesis.sample_rate;
    let peak = u.samples.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let scaled: Vec<f64> = u.samples.iter().map(|v| 0.9 * v / peak).collect();
    glossa::acoustics::wav::write_wav(&wav, &scaled, rate).unwrap();
    let mids: Vec<f64> = u
        .report
        .segments
        .iter()
        .map(|s| 0.5 * (s.start_s + s.end_s))
        .collect();
    if let Some(praat) = praat_f1_f2(&wav, &mids) {
        for (s, p) in u.report.segments.iter().zip(&praat) {
            let f = &vowel(s).formants_hz;
            let d = [100.0 * (f[0] / p[0] - 1.0), 100.0 * (f[1] / p[1] - 1.0)];
            eprintln!(
                "/{}/: LPC {:.0?} Hz, Praat {p:.0?} Hz ({d:+.1?} %)",
                s.phoneme,
                &f[..2]
            );
            assert!(d.iter().all(|e| e.abs() < 5.0), "/{}/: {d:?}", s.phoneme);
        }
    }
}

/// The sound's RMS over [t0, t1] s and its share of first-difference energy Σ(Δx)² / Σx² — small
/// for a vowel (low-frequency energy), about 2 for white noise.
fn level_and_tilt(u: &Utterance, t0: f64, t1: f64) -> (f64, f64) {
    let fs = f64::from(u.report.synthesis.sample_rate);
    let x = &u.samples[(t0 * fs) as usize..(t1 * fs) as usize];
    let e: f64 = x.iter().map(|v| v * v).sum();
    let d: f64 = x.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum();
    ((e / x.len() as f64).sqrt(), d / e.max(1e-300))
}

/// Checks of one stop: sealed at its place during the segment, the closure's middle ≥ 20 dB
/// below the vowels' middles, one release burst that is audible — the 10 ms after the release
/// ≥ 20 dB above the closure's middle and noise-like (its first-difference share more than
/// twice the next vowel's middle); returns the EPG contacts per zone.
fn stop_checks(text: &str) -> [usize; 3] {
    let u = say(text, 3.0, 0.005);
    let seg = &u.report.segments;
    let c = seg[1].closure.as_ref().expect("a closure");
    assert!(c.sealed && c.closed_cm > 0.0, "{text}: {c:?}");
    assert!(c.level_db <= -20.0, "{text}: {}", c.level_db);
    assert_eq!(u.report.synthesis.bursts, 1);
    let (release, mid) = (seg[1].end_s, 0.5 * (seg[1].start_s + seg[1].end_s));
    let (closure, _) = level_and_tilt(&u, mid - 0.01, mid + 0.01);
    let (burst, burst_tilt) = level_and_tilt(&u, release, release + 0.01);
    let v = 0.5 * (seg[2].start_s + seg[2].end_s);
    let (_, vowel_tilt) = level_and_tilt(&u, v - 0.02, v + 0.02);
    let above_db = 20.0 * (burst / closure.max(1e-300)).log10();
    eprintln!(
        "{text}: burst {above_db:.1} dB above the closure, first-difference share {burst_tilt:.3} \
         (vowel {vowel_tilt:.3})"
    );
    assert!(above_db >= 20.0, "{text}: burst {above_db:.1} dB");
    assert!(
        burst_tilt > 2.0 * vowel_tilt,
        "{text}: {burst_tilt} vs {vowel_tilt}"
    );
    c.epg_contacts
}

/// "a t a": the blade seals at the alveolar ridge, quiet, and the EPG shows it in the alveolar
/// rows only.
#[test]
fn alveolar_closure_is_sealed_quiet_and_alveolar_on_the_epg() {
    let epg = stop_checks("a t a");
    assert!(epg[0] > 0 && epg[2] == 0, "{epg:?}");
}

/// "o k o": the dorsum seals on the soft velum, quiet, with no alveolar EPG contact (the seal
/// lies behind the hard palate, where a Reading palate has no electrodes).
#[test]
fn velar_closure_is_sealed_and_quiet() {
    let epg = stop_checks("o k o");
    assert_eq!(epg[0], 0, "{epg:?}");
}

/// The formant transitions into and out of each stop point the way measured ones do
/// (Delattre, Liberman & Cooper 1955; Kewley-Port 1982; Stevens 1998 ch. 7): F1 falls from
/// the open vowel /a/ toward the closure (from /i/, whose F1 is already near the closed tract's,
/// there is little to fall); F2 rises from /a/ toward the alveolar locus (about 1800 Hz) for
/// /t/; F2 and F3 come together at a velar (the velar pinch), beside /a/ and the front vowel /i/.
/// Read from the tract's chain-matrix formants 10 ms outside each closure, against the vowels'
/// middles, at 3 syllables/s.
#[test]
fn formant_transitions_point_the_right_way() {
    for (text, check) in [
        ("a t a", "alveolar"),
        ("a k a", "velar"),
        ("i k i", "velar"),
    ] {
        let u = say(text, 3.0, 0.005);
        let seg = &u.report.segments;
        let c = seg[1].closure.as_ref().expect("a closure");
        let mids = [&seg[0], &seg[2]].map(|s| vowel(s).tract_formants_hz.clone());
        let edges = [&c.formants_into_hz, &c.formants_out_hz];
        for (mid, edge) in mids.iter().zip(edges) {
            eprintln!("{text}: vowel middle {mid:.0?} Hz, closure edge {edge:.0?} Hz");
            if text.starts_with('a') {
                assert!(edge[0] < mid[0] - 100.0, "{text}: F1 {edge:?} vs {mid:?}");
            }
            match check {
                "alveolar" => assert!(
                    edge[1] > mid[1] + 200.0 && (1500.0..2100.0).contains(&edge[1]),
                    "{text}: F2 {edge:?} vs {mid:?}"
                ),
                _ => assert!(
                    edge[2] - edge[1] < 0.8 * (mid[2] - mid[1]),
                    "{text}: F3 - F2 {edge:?} vs {mid:?}"
                ),
            }
        }
    }
}

/// Fast speech at a fine step: "a k i" at 8 syllables/s, dt 1 ms, stays finite throughout.
#[test]
fn fast_speech_at_1_ms_stays_finite() {
    let u = say("a k i", 8.0, 0.001);
    assert_eq!(
        u.report.solver.steps,
        (u.report.duration_s / 0.001).round() as usize
    );
    assert!(u.report.segments.iter().all(|s| s.end_s >= s.start_s));
}

/// Bad input: one line naming the problem, exit status 2.
#[test]
fn speak_rejects_bad_input() {
    let bad_score = common::tmp("bad_score.toml");
    std::fs::write(
        &bad_score,
        "[[segment]]\nphoneme = \"a\"\nstart_s = \"x\"\nend_s = 1\n",
    )
    .unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["speak", ""], "empty utterance"),
        (vec!["speak", "a q a"], "`q`"),
        (vec!["speak", "a", "--rate", "0"], "rate"),
        (vec!["speak", "a", "--rate=-2"], "rate"),
        (vec!["speak", "a", "--dt", "0.01"], "dt"),
        (
            vec!["speak", "--score", bad_score.to_str().unwrap()],
            "bad_score.toml:3",
        ),
        (vec!["speak", "--score", "/nonexistent/s.toml"], "s.toml"),
        // A recording's name is checked before the utterance is said.
        (vec!["speak", "a", "--record", "a.json"], ".rrd"),
    ];
    for (args, want) in cases {
        let out = common::glossa(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
}

/// The shipped score runs through the command: `--json` has the report's fields, the WAV and
/// the EPG CSV (a time and 62 electrodes per step) are written.
#[test]
fn speak_a_score_writes_json_wav_and_epg() {
    let (wav, epg) = (common::tmp("aka.wav"), common::tmp("aka_epg.csv"));
    let score = concat!(env!("CARGO_MANIFEST_DIR"), "/data/scores/aka.toml");
    let out = common::glossa(&[
        "speak",
        "--score",
        score,
        "--json",
        "--wav",
        wav.to_str().unwrap(),
        "--epg",
        epg.to_str().unwrap(),
    ]);
    let v = common::json_ok(&out);
    for key in [
        "segments",
        "duration_s",
        "wall_s",
        "realtime_factor",
        "solver",
        "synthesis",
    ] {
        assert!(!v[key].is_null(), "{key}: {v}");
    }
    assert_eq!(v["segments"].as_array().unwrap().len(), 3);
    let (rate, x) = glossa::acoustics::wav::read_wav(&wav).unwrap();
    assert_eq!(rate, 16_000);
    let dur = v["duration_s"].as_f64().unwrap();
    assert_eq!(x.len(), (dur * 16_000.0).round() as usize);
    let text = std::fs::read_to_string(&epg).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(
        lines.iter().all(|l| l.split(',').count() == 63),
        "{}",
        lines[0]
    );
    assert_eq!(lines.len(), 2 + (dur / 0.005).round() as usize);
}

/// "a i u e o" at 4 syllables/s: the tract's F1 and F2 move continuously — no 5 ms step changes
/// either by more than 200 Hz (40 Hz/ms) — and F2 passes between the vowels' values: it rises
/// from /a/ to /i/, falls from /i/ to /u/, rises to /e/ and falls to /o/. (A first-order lip
/// tube, fastest at its start, made F2 jump 236 Hz in the first step of /u/ → /e/.)
#[test]
fn formants_move_continuously_between_vowels() {
    use glossa::acoustics::{formants, TractOptions};
    use glossa::speech::execute::execute;
    let plan = plan_utterance(&parse_utterance("a i u e o").unwrap(), 4.0, 120.0).unwrap();
    let mut sim = speaking_simulator().unwrap();
    let trace = execute(&mut sim, &plan, 0.005).unwrap();
    let track: Vec<(f64, [f64; 2])> = trace
        .states
        .iter()
        .map(|s| {
            let f = formants(&s.area, &TractOptions::default());
            (s.t_s, [f[0].freq_hz, f[1].freq_hz])
        })
        .collect();
    let worst = track
        .windows(2)
        .map(|w| {
            (w[1].1[0] - w[0].1[0])
                .abs()
                .max((w[1].1[1] - w[0].1[1]).abs())
        })
        .fold(0.0, f64::max);
    let f2_at = |t: f64| {
        track
            .iter()
            .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
            .unwrap()
            .1[1]
    };
    let mids: Vec<f64> = plan
        .commands
        .iter()
        .map(|c| f2_at(0.5 * (c.onset_s + c.offset_s) + 0.05))
        .collect();
    eprintln!("largest 5 ms change of F1 or F2: {worst:.0} Hz; F2 at the vowels {mids:.0?} Hz");
    assert!(worst < 200.0, "a formant jumped {worst:.0} Hz in one step");
    let rises = [true, false, true, false];
    for (k, up) in rises.iter().enumerate() {
        assert_eq!(mids[k + 1] > mids[k], *up, "F2 {mids:?}");
    }
}

/// "a n a" and "a d a" at 3 syllables/s: the alveolar closure of /n/ seals as /d/'s does, but
/// with the velopharyngeal port open the sound leaves through the nose. At the closure's middle
/// the murmur is what Fujimura (1962) measured of /n/: its spectral peak below 400 Hz (his
/// first murmur resonance, 250–300 Hz), within 20 dB of the vowels (a few to 15 dB below them,
/// and more than 10 dB above the voiced oral closure of /d/), and its energy above 1 kHz against
/// below 500 Hz at least 6 dB lower than the vowels'; no release burst.
#[test]
fn nasal_murmur_is_low_strong_and_dull_as_measured() {
    let n = say("a n a", 3.0, 0.005);
    let d = say("a d a", 3.0, 0.005);
    let c = n.report.segments[1].closure.as_ref().expect("a closure");
    let m = n.report.segments[1].murmur.as_ref().expect("a murmur");
    let oral = d.report.segments[1].closure.as_ref().expect("a closure");
    eprintln!(
        "/n/ murmur: peak {:.0} Hz (LPC F1, bandwidth {:.0?} Hz; the tract's lowest resonance \
         {:.0} Hz), {:+.1} dB re vowels, balance {:.1} dB (vowels {:.1} dB), port {:.2} cm²; \
         /d/ closure {:+.1} dB",
        m.peak_hz,
        m.lpc_f1_hz,
        m.tract_f1_hz,
        m.level_db,
        m.balance_db,
        m.vowel_balance_db,
        m.port_cm2,
        oral.level_db
    );
    assert!(c.sealed && c.closed_cm > 0.0, "{c:?}");
    assert!(c.epg_contacts[0] > 0 && c.epg_contacts[2] == 0, "{c:?}");
    assert!(m.peak_hz < 400.0 && m.tract_f1_hz < 400.0, "{m:?}");
    assert!(m.level_db > -20.0 && m.level_db < 0.0, "{m:?}");
    assert!(m.level_db > oral.level_db + 10.0, "{m:?} vs {oral:?}");
    assert!(m.balance_db < m.vowel_balance_db - 6.0, "{m:?}");
    assert_eq!(n.report.synthesis.bursts, 0);
}

/// "a s a" at 3 syllables/s, 44.1 kHz: the blade narrows the alveolar section without sealing
/// it, the glottis opens (voiceless) and the turbulence source makes noise whose spectral centre
/// of gravity at the fricative's middle lies above 4 kHz (Jongman, Wayland & Wong 2000: /s/
/// 6133 Hz over 20 speakers, band 0–11 kHz) and which is not periodic: its largest normalised
/// autocorrelation at lags of 2.5–20 ms below 0.5, where the vowels' is above 0.9.
#[test]
fn fricative_is_alveolar_noise_with_a_high_centre_of_gravity() {
    let mut sim = speaking_simulator().unwrap();
    let plan = plan_utterance(&parse_utterance("a s a").unwrap(), 3.0, 120.0).unwrap();
    let o = SpeakOptions {
        sample_rate: 44_100,
        ..Default::default()
    };
    let u = speak(&mut sim, &plan, "a s a", &o).unwrap();
    assert!(u.samples.iter().all(|v| v.is_finite()));
    let s = &u.report.segments[1];
    let f = s.frication.as_ref().expect("a fricative");
    eprintln!("{}", serde_json::to_string(s).unwrap());
    eprintln!(
        "/s/: {:.3} cm² at the {} place, flow {:.0} cm³/s, centre of gravity {:.0} Hz, {:+.1} dB \
         re vowels, periodicity {:.2} (vowels {:.2})",
        f.min_area_cm2,
        f.place.name(),
        f.flow_cm3s,
        f.centre_of_gravity_hz,
        f.level_db,
        f.periodicity,
        f.vowel_periodicity
    );
    assert!(f.narrowed && !f.sealed, "{f:?}");
    assert!((0.03..0.3).contains(&f.min_area_cm2), "{f:?}");
    assert!(f.centre_of_gravity_hz > 4000.0, "{f:?}");
    assert!(f.periodicity < 0.5 && f.vowel_periodicity > 0.9, "{f:?}");
    assert_eq!(u.report.synthesis.bursts, 0);
}

/// Bad n and s input keeps the contract: a port area out of range in a score, one line, exit 2.
#[test]
fn speak_rejects_a_bad_port_area() {
    let bad = common::tmp("bad_velum.toml");
    std::fs::write(
        &bad,
        "[[segment]]\nphoneme = \"n\"\nstart_s = 0.05\nend_s = 0.2\nvelum_cm2 = 4\n",
    )
    .unwrap();
    let out = common::glossa(&["speak", "--score", bad.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("bad_velum.toml: segment 1") && err.contains("velum_cm2"),
        "{err}"
    );
}

/// The nasal and fricative score runs through the command: its /n/ and /s/ segments carry the
/// `murmur` and `frication` reports, and no segment of another kind does.
#[test]
fn speak_the_nasal_and_fricative_score() {
    let score = concat!(env!("CARGO_MANIFEST_DIR"), "/data/scores/anasa.toml");
    let v = common::json_ok(&common::glossa(&["speak", "--score", score, "--json"]));
    let segs = v["segments"].as_array().unwrap();
    let kinds: Vec<&str> = segs
        .iter()
        .map(|s| s["kind"].as_str().unwrap_or(""))
        .collect();
    assert_eq!(
        kinds,
        ["vowel", "nasal", "vowel", "fricative", "vowel"],
        "{v}"
    );
    assert!(segs[1]["murmur"]["peak_hz"].is_number() && segs[1]["closure"]["sealed"].is_boolean());
    assert!(segs[3]["frication"]["centre_of_gravity_hz"].is_number());
    for (i, s) in segs.iter().enumerate() {
        assert_eq!(s["murmur"].is_null(), i != 1, "{s}");
        assert_eq!(s["frication"].is_null(), i != 3, "{s}");
    }
}

/// The /s/ command holds the blade statically (from rest, every contact pair) at 0.05–0.15 cm²
/// under the alveolar ridge without sealing any section, as the issue asks of a fricative target.
#[test]
fn the_s_command_narrows_the_alveolar_section_statically() {
    let act = glossa::speech::plan::S_PATTERN;
    let v = common::json_ok(&common::glossa(&[
        "simulate",
        "--act",
        act,
        "--contact",
        "all",
        "--json",
    ]));
    let cs = v["tract"]["constrictions"].as_array().unwrap();
    let alveolar = cs.iter().find(|c| c["place"] == "alveolar").unwrap();
    let area = alveolar["min_area_cm2"].as_f64().unwrap();
    eprintln!("/s/ statically: alveolar {area:.3} cm²");
    assert!((0.05..0.15).contains(&area), "{alveolar}");
    assert!(
        cs.iter().all(|c| c["closed_cm"].as_f64() == Some(0.0)),
        "{v}"
    );
}
