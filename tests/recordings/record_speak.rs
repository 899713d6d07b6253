//! `--record` on `speak` and `reach --formants`: the utterance's entities on `sim_time` (one
//! frame per step, the EPG with the velar closure, the area function, the activations, the
//! segments and the waveform; the EPG as the CSV has it), and the formant series of a formant reach on `iteration`.
use super::record_cli::{glossa, interrupted, tmp};
use rerun::external::re_log_encoding::rrd::DecoderApp;
use rerun::external::re_log_types::LogMsg;
use rerun::log::Chunk;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Every chunk of the file; panics if a message does not decode.
fn chunks(path: &Path) -> Vec<Chunk> {
    let f = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut v = Vec::new();
    for m in DecoderApp::decode_eager(f).unwrap() {
        if let LogMsg::ArrowMsg(_, msg) = m.expect("every message decodes") {
            v.push(Chunk::from_arrow_msg(&msg).unwrap());
        }
    }
    v
}

/// Distinct times of `entity` on `timeline`.
fn times(chunks: &[Chunk], entity: &str, timeline: &'static str) -> BTreeSet<i64> {
    let mut t = BTreeSet::new();
    for c in chunks
        .iter()
        .filter(|c| c.entity_path().to_string() == entity)
    {
        if let Some(tc) = c.timelines().get(&timeline.into()) {
            t.extend(tc.times_raw().iter().copied());
        }
    }
    t
}

/// Rows of scalars of `entity` by time on `timeline`.
fn scalars(chunks: &[Chunk], entity: &str, timeline: &'static str) -> BTreeMap<i64, Vec<f64>> {
    let d = rerun::Scalars::descriptor_scalars().component;
    let mut m = BTreeMap::new();
    for c in chunks
        .iter()
        .filter(|c| c.entity_path().to_string() == entity)
    {
        let Some(tc) = c.timelines().get(&timeline.into()) else {
            continue;
        };
        let rows = c.iter_component::<rerun::components::Scalar>(d);
        for (t, v) in tc.times_raw().iter().zip(rows) {
            m.insert(*t, v.iter().map(|s| s.0 .0).collect());
        }
    }
    m
}

fn ns(t_s: f64) -> i64 {
    (t_s * 1e9).round() as i64
}

#[test]
fn speak_records_the_utterance_on_sim_time() {
    let (p, csv) = (tmp("aka.rrd"), tmp("aka_epg.csv"));
    let _ = std::fs::remove_file(&p);
    let out = glossa(&[
        "speak",
        "a k a",
        "--epg",
        csv.to_str().unwrap(),
        "--rate",
        "6",
        "--dt",
        "0.005",
        "--json",
        "--record",
        p.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout stays JSON");
    let steps = v["solver"]["steps"].as_u64().unwrap() as usize;
    let duration = v["duration_s"].as_f64().unwrap();
    let ch = chunks(&p);
    // The rest state at t = 0, then one frame per step: tongue, activations, EPG, area function.
    let frames: BTreeSet<i64> = (0..=steps).map(|k| ns(k as f64 * 0.005)).collect();
    for e in [
        "/world/tongue",
        "/activation",
        "/epg",
        "/acoustics/area_function",
        "/acoustics/formants",
    ] {
        let t = times(&ch, e, "sim_time");
        assert_eq!(t.len(), steps + 1, "{e}: one row per frame");
        let near = t.iter().zip(&frames).all(|(a, b)| (a - b).abs() <= 1_000);
        assert!(near, "{e}: at the steps' times");
    }
    assert_eq!(scalars(&ch, "/activation", "sim_time").len(), steps + 1);
    // The segments: one text entry and one marker at each segment's start.
    let segs = v["segments"].as_array().unwrap();
    let starts: BTreeSet<i64> = segs
        .iter()
        .map(|s| ns(s["start_s"].as_f64().unwrap()))
        .collect();
    assert_eq!(times(&ch, "/segments", "sim_time"), starts);
    assert_eq!(times(&ch, "/segments/start", "sim_time"), starts);
    let vowels = segs.iter().filter(|s| !s["vowel"].is_null()).count();
    let vf = scalars(&ch, "/acoustics/vowel_formants", "sim_time");
    assert!(vf.len() >= vowels && vowels == 2, "{vf:?}");
    assert!(vf.values().all(|f| f.len() == 3 && f[0] > 200.0));
    // The waveform: every sample at 16 kHz, over the utterance, not silent.
    let audio = scalars(&ch, "/audio", "sim_time");
    let n = (duration * 16_000.0).round() as usize;
    assert!(audio.len().abs_diff(n) <= 2, "{} vs {n}", audio.len());
    let last = *audio.keys().last().unwrap();
    assert!(last <= ns(duration), "{last}");
    assert!(audio.values().any(|a| a[0].abs() > 1e-4));
    // The EPG: the CSV written in the same run, frame by frame.
    assert_eq!(epg_on(&ch), epg_csv(&csv));
}

/// The recorded EPG: per frame, the 62 electrodes (row order) in contact (red) or not.
fn epg_on(ch: &[Chunk]) -> Vec<Vec<bool>> {
    let col = rerun::Points2D::descriptor_colors().component;
    let mut on = BTreeMap::new();
    for c in ch
        .iter()
        .filter(|c| c.entity_path().to_string() == "/epg" && !c.is_static())
    {
        let tc = c.timelines().get(&"sim_time".into()).unwrap();
        let rows = c.iter_component::<rerun::components::Color>(col);
        for (t, row) in tc.times_raw().iter().zip(rows) {
            let lit: Vec<bool> = row.iter().map(|c| c.0 .0 >> 24 > 200).collect();
            on.insert(*t, lit);
        }
    }
    on.into_values().collect()
}

/// The EPG CSV's frames (`t_s`, then 0/1 per electrode).
fn epg_csv(path: &Path) -> Vec<Vec<bool>> {
    let text = std::fs::read_to_string(path).unwrap();
    let rows = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').skip(1).map(|x| x == "1").collect());
    rows.collect()
}

#[test]
fn the_recorded_epg_shows_the_contacts_of_i_k_i() {
    let (p, csv) = (tmp("iki.rrd"), tmp("iki_epg.csv"));
    let out = glossa(&[
        "speak",
        "i k i",
        "--rate",
        "6",
        "--record-no-acoustics",
        "--epg",
        csv.to_str().unwrap(),
        "--record",
        p.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let ch = chunks(&p);
    let on = epg_on(&ch);
    assert!(on.iter().all(|f| f.len() == 62));
    assert!(on.iter().any(|f| f.iter().any(|&c| c)), "some contact");
    assert_eq!(on, epg_csv(&csv));
    assert!(
        times(&ch, "/acoustics/area_function", "sim_time").is_empty(),
        "no acoustics"
    );
}

#[test]
fn reach_formants_records_targets_errors_and_the_f1_f2_path() {
    let p = tmp("formants.rrd");
    let _ = std::fs::remove_file(&p);
    let out = glossa(&[
        "reach",
        "--formants",
        "700,1200",
        "--max-iterations",
        "3",
        "--json",
        "--record",
        p.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let accepted: Vec<&serde_json::Value> = v["steps"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["accepted"] == true)
        .collect();
    assert!(!accepted.is_empty());
    let ch = chunks(&p);
    let its: BTreeSet<i64> = accepted
        .iter()
        .map(|s| s["iteration"].as_i64().unwrap() + 1)
        .collect();
    let reached = scalars(&ch, "/formants/reached", "iteration");
    let target = scalars(&ch, "/formants/target", "iteration");
    let error = scalars(&ch, "/formants/error_pct", "iteration");
    assert_eq!(reached.keys().copied().collect::<BTreeSet<_>>(), its);
    assert_eq!(target.len(), its.len());
    assert_eq!(error.len(), its.len());
    for (s, (it, f)) in accepted.iter().zip(&reached) {
        let hz: Vec<f64> = s["formants_hz"].as_array().unwrap()[..2]
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let same = f
            .iter()
            .zip(&hz)
            .all(|(a, b)| (a - b).abs() <= 1e-9 * b.abs());
        assert!(same && f.len() == 2, "iteration {it}: {f:?} vs {hz:?}");
        assert_eq!(target[it], vec![700.0, 1200.0]);
        let e = &error[it];
        assert!(
            (e[0] - 100.0 * (hz[0] - 700.0) / 700.0).abs() < 1e-9,
            "{e:?}"
        );
        assert!(
            (e[1] - 100.0 * (hz[1] - 1200.0) / 1200.0).abs() < 1e-9,
            "{e:?}"
        );
    }
    // The last accepted step's error is the report's.
    let last = error.values().last().unwrap();
    let rep: Vec<f64> = v["error_pct"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        last.iter().zip(&rep).all(|(a, b)| (a - b).abs() < 1e-6),
        "{last:?} {rep:?}"
    );
    // The F1–F2 path grows by one point per accepted step.
    assert_eq!(times(&ch, "/f1_f2/path", "iteration"), its);
    assert!(ch
        .iter()
        .any(|c| c.entity_path().to_string() == "/f1_f2/target"));
    // The replayed tongue frames are on the same iterations (and the rest at 0).
    let tongue = times(&ch, "/world/tongue", "iteration");
    assert!(its.is_subset(&tongue), "{its:?} {tongue:?}");
}

/// A Ctrl-C while the utterance is said still leaves a complete file.
#[cfg(unix)]
#[test]
fn ctrl_c_during_speak_leaves_a_complete_recording() {
    let p = tmp("speak_interrupted.rrd");
    let _ = std::fs::remove_file(&p);
    let out = interrupted(
        &["speak", "a i u e o", "--record", p.to_str().unwrap()],
        &p,
        1500,
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    // Every message decodes; the frames before the interrupt are in it, not the whole utterance.
    let t = times(&chunks(&p), "/world/tongue", "sim_time");
    assert!(!t.is_empty() && t.len() < 271, "{}", t.len());
}
