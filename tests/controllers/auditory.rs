//! Auditory goals (issue 23): formant targets from the model's own tracts are met within 3 %,
//! the thesis's Japanese means are met or lie outside the sampled vowel space, the loop never
//! accepts a larger error, bad `--formants`, `--lips`, `--mode` and `vowel-space --n` input fails
//! with one line and exit status 2, the plot is drawn the conventional way round, and the
//! vowel-space samples are the same whatever the thread count and after a resume.
//! The posture model is the controller tests' small one; the generator's table is a small
//! vowel space (seed 11) cached under CARGO_TARGET_TMPDIR.
use crate::common::{control_model, glossa, tmp};
use glossa::acoustics::area3d::Extractor;
use glossa::acoustics::auditory::FormantTarget;
use glossa::acoustics::vowel_plane::{convex_hull, coverage, inside_convex, Mean, MeanSet, Pt};
use glossa::acoustics::JAPANESE_MALE;
use glossa::cli::reach::reach_simulator;
use glossa::cli::vowel_space::{build, plane_svg, Meta};
use glossa::control::auditory::{
    reach_formants, AuditoryOptions, AuditoryReach, AuditoryStop, Plan,
};
use glossa::control::settle;
use glossa::control::target_generator::TargetGenerator;
use glossa::control::vowel_space::{sample_posture, Sample};
use glossa::muscle::units::N_UNITS;
use std::sync::OnceLock;

fn meta(n: u64, seed: u64) -> Meta {
    Meta {
        format: glossa::cli::vowel_space::FORMAT.into(),
        seed,
        n,
        lips_per_posture: 4,
    }
}

/// The generator's table: 1000 postures × 4 lip tubes (seed 11).
fn table() -> &'static Vec<Sample> {
    static T: OnceLock<Vec<Sample>> = OnceLock::new();
    T.get_or_init(|| {
        build(&tmp("auditory-table-n1000"), &meta(1000, 11), 2, None)
            .unwrap()
            .unwrap()
    })
}

fn reach(target: &FormantTarget) -> AuditoryReach {
    reach_keeping(target, false)
}

/// [`reach`], the simulator keeping each accepted step's state when `keep`.
fn reach_keeping(target: &FormantTarget, keep: bool) -> AuditoryReach {
    let pm = control_model();
    let generator = TargetGenerator::new(table(), pm).unwrap();
    let mut sim = reach_simulator([true; N_UNITS], None).unwrap();
    sim.keep_states(keep);
    let zero = [0.0; N_UNITS];
    settle(&mut sim, &zero, &zero).unwrap();
    let rest = sim.q().to_vec();
    let ext = Extractor::new(sim.model());
    let plan = Plan {
        pm,
        generator: &generator,
        mapping: None,
    };
    let t = std::time::Instant::now();
    let r = reach_formants(
        &mut sim,
        &rest,
        &ext,
        &plan,
        target,
        &AuditoryOptions::default(),
    )
    .unwrap();
    eprintln!(
        "target {:?} → {:.0?} Hz, error {:.2?} %, {} iterations, {} solves, {:?}, {:.1} s",
        target.hz,
        r.formants_hz,
        target.error_pct(&r.formants_hz),
        r.iterations,
        r.solves,
        r.stop_reason,
        t.elapsed().as_secs_f64()
    );
    never_worse(&r);
    r
}

/// Accepted steps only ever lower the error, and the result is the last accepted one.
fn never_worse(r: &AuditoryReach) {
    let acc: Vec<f64> = r
        .steps
        .iter()
        .filter(|s| s.accepted)
        .map(|s| s.cost)
        .collect();
    assert!(acc.windows(2).all(|w| w[1] < w[0]), "{acc:?}");
    assert_eq!(*acc.last().unwrap(), r.cost);
    let best = r.steps.iter().map(|s| s.cost).fold(f64::INFINITY, f64::min);
    assert_eq!(best, r.cost, "a better step was rejected");
}

#[test]
fn formants_of_the_models_own_tracts_are_met_within_3_percent() {
    // Tracts the table does not contain: other seed, the first with F1–F3.
    let mut sim = reach_simulator([true; N_UNITS], None).unwrap();
    let ext = Extractor::new(sim.model());
    let own: Vec<Sample> = (1..40)
        .flat_map(|i| sample_posture(&mut sim, &ext, 12, i, 1))
        .filter(|s| s.usable())
        .take(3)
        .collect();
    for (k, s) in own.iter().enumerate() {
        // Two with F1, F2; the last with F3 too.
        let n = if k == 2 { 3 } else { 2 };
        let t = FormantTarget::new(s.formants_hz[..n].to_vec()).unwrap();
        let r = reach(&t);
        assert_eq!(r.stop_reason, AuditoryStop::Tolerance, "{:?}", t.hz);
        assert!(t.met(&r.formants_hz, 3.0));
    }
}

/// A recording reads the accepted steps' states (`reach --formants --record` solves nothing
/// again): kept, they change nothing of the reach, and the last one is the reached posture.
#[test]
fn accepted_steps_keep_their_states_for_a_recording() {
    let t = FormantTarget::new(vec![700.0, 1200.0]).unwrap();
    let plain = reach_keeping(&t, false);
    let kept = reach_keeping(&t, true);
    assert_eq!(plain.formants_hz, kept.formants_hz);
    assert_eq!(
        (plain.iterations, plain.solves),
        (kept.iterations, kept.solves)
    );
    assert!(plain.steps.iter().all(|s| s.state.is_none()));
    let accepted: Vec<_> = kept.steps.iter().filter(|s| s.accepted).collect();
    assert!(accepted.iter().all(|s| s.state.is_some()));
    assert!(kept
        .steps
        .iter()
        .filter(|s| !s.accepted)
        .all(|s| s.state.is_none()));
    let model = reach_simulator([true; N_UNITS], None).unwrap();
    let mut sim = model;
    sim.set_q(accepted.last().unwrap().state.as_deref().unwrap());
    let p = sim.posture();
    let gap = (0..12)
        .flat_map(|i| (0..2).map(move |c| (i, c)))
        .map(|(i, c)| (p.0[i][c] - kept.posture.0[i][c]).abs())
        .fold(0.0, f64::max);
    assert!(
        gap < 1e-9,
        "last kept state {gap} cm from the reached posture"
    );
}

#[test]
fn japanese_means_are_met_or_outside_the_sampled_space() {
    let points: Vec<Pt> = table()
        .iter()
        .filter(|s| s.usable())
        .map(|s| [s.formants_hz[0], s.formants_hz[1]])
        .collect();
    let hull = convex_hull(&points);
    for v in JAPANESE_MALE {
        let t = FormantTarget::new(vec![v.f1, v.f2]).unwrap();
        let r = reach(&t);
        let inside = inside_convex(&hull, [v.f1, v.f2]);
        eprintln!("/{}/: inside the sampled hull {inside}", v.vowel);
        assert!(
            t.met(&r.formants_hz, 3.0) || !inside,
            "/{}/ missed inside the space",
            v.vowel
        );
    }
}

#[test]
fn bad_input_is_one_line_and_exit_2() {
    for bad in [
        "700",
        "x,1200",
        "1200,700",
        "0,1200",
        "-300,1200",
        "50,1200",
        "700,6000",
        "300,2200,2000,3000",
    ] {
        one_line_exit_2(&["reach", "--formants", bad]);
    }
    one_line_exit_2(&["reach", "--formants", "500,1500", "--lips", "x"]);
    one_line_exit_2(&["reach", "--formants", "500,1500", "--mode", "feedforward"]);
    one_line_exit_2(&["vowel-space", "--n", "0"]);
}

fn one_line_exit_2(args: &[&str]) {
    let out = glossa(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    assert!(out.stdout.is_empty());
}

#[test]
fn vowel_space_is_the_same_whatever_the_jobs_and_after_a_resume() {
    let (a, b) = (tmp("vs-jobs1"), tmp("vs-jobs2"));
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
    let m = meta(60, 5);
    assert!(
        build(&a, &m, 1, Some(1)).unwrap().is_none(),
        "stopped after one chunk"
    );
    let resumed = build(&a, &m, 1, None).unwrap().unwrap();
    let fresh = build(&b, &m, 2, None).unwrap().unwrap();
    assert_eq!(resumed, fresh);
    assert_eq!(
        std::fs::read(a.join("samples.csv")).unwrap(),
        std::fs::read(b.join("samples.csv")).unwrap()
    );
    assert!(
        resumed.iter().filter(|s| s.usable()).count() > 150,
        "{}",
        resumed.len()
    );
    // Other settings in the same folder are refused, and so is a folder of an older sampler.
    assert!(build(&a, &meta(61, 5), 1, None).is_err());
    let old = tmp("vs-old-format");
    let _ = std::fs::remove_dir_all(&old);
    std::fs::create_dir_all(&old).unwrap();
    let old_meta = Meta {
        format: "glossa-vowel-space".into(),
        ..m.clone()
    };
    std::fs::write(
        old.join("meta.json"),
        serde_json::to_string(&old_meta).unwrap(),
    )
    .unwrap();
    let e = build(&old, &m, 1, None).unwrap_err().to_string();
    assert!(e.contains("format glossa-vowel-space "), "{e}");
}

#[test]
fn the_plane_has_f2_decreasing_to_the_right_and_f1_increasing_downward() {
    let mean = |label: &str, f1: f64, f2: f64| Mean {
        label: label.into(),
        f1,
        f2,
        f3: 3000.0,
    };
    let set = MeanSet {
        name: "t".into(),
        source: String::new(),
        vowels: vec![mean("i", 300.0, 2300.0), mean("a", 700.0, 1200.0)],
    };
    let svg = plane_svg(&[], &[], std::slice::from_ref(&set), &[coverage(&set, &[])]);
    let attr = |c: &str, name: &str| -> f64 {
        let rest = &c[c.find(&format!("{name}=\"")).unwrap() + name.len() + 2..];
        rest[..rest.find('"').unwrap()].parse().unwrap()
    };
    let c: Vec<(f64, f64)> = svg
        .split("<circle ")
        .skip(1)
        .map(|c| (attr(c, "cx"), attr(c, "cy")))
        .collect();
    // /i/ (high F2, low F1) is left of and above /a/.
    assert!(c[0].0 < c[1].0 && c[0].1 < c[1].1, "{c:?}");
}

/// F1–F3 of a WAV by Praat's Burg analysis (maximum formant 5000 Hz) at its middle, through
/// parselmouth; None (and a notice) when python3 with parselmouth is not installed.
fn praat_formants(wav: &std::path::Path) -> Option<Vec<f64>> {
    let script = "import sys, parselmouth\n\
        s = parselmouth.Sound(sys.argv[1]); f = s.to_formant_burg(maximum_formant=5000)\n\
        print(*[f.get_value_at_time(i, s.duration / 2) for i in (1, 2, 3)])";
    let out = std::process::Command::new("python3")
        .args(["-c", script])
        .arg(wav)
        .output()
        .ok()
        .filter(|o| o.status.success());
    let Some(out) = out else {
        eprintln!("skipped the Praat cross-check: python3 with parselmouth is not installed");
        return None;
    };
    let text = String::from_utf8_lossy(&out.stdout);
    Some(
        text.split_whitespace()
            .filter_map(|v| v.parse().ok())
            .collect(),
    )
}

/// `reach --wav`: the model's own five vowels, synthesized (`glossa acoustics --target V --wav`),
/// are measured by the 10 kHz LPC within 4 % of their tracts' F1–F3 and within 1.5 % of Praat's
/// Burg formants (when parselmouth is installed); reaching the measured formants lands each of
/// the five within 5 % of its source tract on F1–F3 (the round trip).
#[test]
fn synthesized_vowels_round_trip_through_their_wav() {
    for v in ["a", "e", "i", "o", "u"] {
        let wav = tmp(&format!("roundtrip-{v}.wav"));
        let out = glossa(&[
            "acoustics",
            "--target",
            v,
            "--wav",
            wav.to_str().unwrap(),
            "--json",
        ]);
        let src: Vec<f64> = crate::common::json_ok(&out)["formants_hz"]
            .as_array()
            .unwrap()
            .iter()
            .take(3)
            .map(|f| f.as_f64().unwrap())
            .collect();
        let (rate, samples) = glossa::acoustics::wav::read_wav(&wav).unwrap();
        let measured = glossa::acoustics::lpc::vowel_formants(&samples, f64::from(rate)).unwrap();
        let off = |a: &[f64], b: &[f64]| -> Vec<f64> {
            a.iter()
                .zip(b)
                .map(|(x, y)| 100.0 * (x / y - 1.0))
                .collect()
        };
        let lpc_err = off(&measured, &src);
        eprintln!("/{v}/: tract {src:.0?} Hz, LPC {measured:.0?} Hz ({lpc_err:+.1?} %)");
        assert!(
            lpc_err.iter().all(|e| e.abs() < 4.0),
            "/{v}/ LPC {lpc_err:?}"
        );
        if let Some(praat) = praat_formants(&wav) {
            let d = off(&measured, &praat);
            eprintln!("/{v}/: Praat {praat:.0?} Hz, LPC − Praat {d:+.2?} %");
            assert!(
                d.len() == 3 && d.iter().all(|e| e.abs() < 1.5),
                "/{v}/ vs Praat {d:?}"
            );
        }
        let r = reach(&FormantTarget::new(measured.to_vec()).unwrap());
        let trip = off(&r.formants_hz[..3], &src);
        eprintln!("/{v}/: round trip {trip:+.1?} % ({:?})", r.stop_reason);
        assert!(
            trip.iter().all(|e| e.abs() < 5.0),
            "/{v}/ round trip {trip:?}"
        );
    }
}

/// `reach --wav` refuses a missing, too short or silent recording with one line, exit 2.
#[test]
fn bad_wav_is_one_line_and_exit_2() {
    let short = tmp("short.wav");
    glossa::acoustics::wav::write_wav(&short, &[0.1; 800], 16_000).unwrap();
    let silent = tmp("silent.wav");
    glossa::acoustics::wav::write_wav(&silent, &[0.0; 16_000], 16_000).unwrap();
    for (path, says) in [
        ("/nonexistent/a.wav", "/nonexistent/a.wav"),
        (short.to_str().unwrap(), "at least 0.1 s"),
        (silent.to_str().unwrap(), "silent"),
    ] {
        let out = glossa(&["reach", "--wav", path]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{path}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{path}: {err}");
        assert!(err.contains(says), "{path}: {err}");
    }
}

/// The shipped table (data/vowel-space/table.csv) is what the model makes now: a few of its
/// postures, re-solved from their corpus patterns, give the stored posture to its rounding
/// (0.5e-3 cm) and F1–F4 to the whole Hz (0.5 Hz) plus 0.05 % — so a change of the physics or
/// the acoustics that moves the vowel space fails here (regenerate: data/vowel-space/README.md).
#[test]
fn the_shipped_table_agrees_with_the_model() {
    use glossa::control::vowel_table::{parse_table, shipped_table_path};
    let path = shipped_table_path().expect("data/vowel-space/table.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let (settings, samples) = parse_table(&text, &path.display().to_string()).unwrap();
    assert_eq!(
        (settings.seed, settings.n, settings.lips_per_posture),
        (1, 2000, 4)
    );
    assert!(samples.iter().filter(|s| s.usable()).count() >= 7900);
    let mut sim = reach_simulator([true; N_UNITS], None).unwrap();
    let ext = Extractor::new(sim.model());
    for index in [1, 777, 1999] {
        let stored: Vec<&Sample> = samples.iter().filter(|s| s.index == index).collect();
        let fresh = sample_posture(
            &mut sim,
            &ext,
            settings.seed,
            index,
            settings.lips_per_posture,
        );
        assert_eq!(stored.len(), fresh.len(), "posture {index}");
        for (s, f) in stored.iter().zip(&fresh) {
            assert_eq!((s.variant, s.lips), (f.variant, f.lips));
            let dp = s
                .posture
                .iter()
                .zip(&f.posture)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(dp <= 0.5e-3 + 1e-9, "posture {index}: {dp} cm");
            for (a, b) in s.formants_hz.iter().zip(&f.formants_hz) {
                assert!(
                    (a - b).abs() <= 0.5 + 5e-4 * b,
                    "posture {index}: {a} vs {b} Hz"
                );
            }
        }
    }
}

/// A first formant reach in an empty folder reads the shipped table: it succeeds and builds no
/// vowel space (runs/demo/vowel-space stays absent).
#[test]
fn a_first_reach_in_a_fresh_folder_builds_no_vowel_space() {
    control_model();
    let dir = tmp("fresh-folder-reach");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_glossa"))
        .current_dir(&dir)
        .args(["reach", "--formants", "620,1243", "--json", "--model"])
        .arg(tmp("control-model-n1200.json"))
        .output()
        .unwrap();
    let j = crate::common::json_ok(&out);
    assert_eq!(j["formants_hz"].as_array().unwrap().len(), 4);
    assert!(!dir.join("runs/demo/vowel-space").exists());
    assert!(
        !String::from_utf8_lossy(&out.stderr).contains("building the formant-target table"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
