//! Speak mode: its keys and prompt (a bad utterance is one error line, nothing sent), its
//! panels drawn from a frame (EPG grid, area bars, phoneme and time), and a scripted session
//! that says "i t a" step by step to its end and writes the WAV `glossa speak` writes.
use crate::tui_controllers::{script, write};
use crate::tui_render::{app, screen};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use glossa::acoustics::area3d::epg::Frame as EpgFrame;
use glossa::acoustics::area3d::places::{Constriction, Place};
use glossa::tui::app::PromptKind;
use glossa::tui::speak::EXAMPLES;
use glossa::tui::view;
use glossa::tui::view::speak::area_columns;
use glossa::tui::worker::{Command, Reply, SpeechFrame};
use glossa::tui::{keys, Action, App};
use std::path::PathBuf;

fn key(c: KeyCode) -> KeyEvent {
    KeyEvent::new(c, KeyModifiers::NONE)
}

/// Type `text` into the open prompt and press Enter; returns the commands it sent.
fn type_in(a: &mut App, text: &str) -> Vec<Command> {
    let mut sent = Vec::new();
    let codes = text.chars().map(KeyCode::Char).chain([KeyCode::Enter]);
    for c in codes {
        let buf = a.prompt.as_mut().expect("prompt open");
        if let Some(act) = keys::prompt_key(buf, &key(c)) {
            sent.extend(a.apply(act));
        }
    }
    sent
}

#[test]
fn tui_speak_keys_and_a_bad_utterance_is_one_error_line() {
    let mut a = app();
    let u = keys::action(&key(KeyCode::Char('u'))).unwrap();
    assert!(a.apply(u).is_empty());
    assert!(a.speak.is_some() && a.prompt_kind == PromptKind::Utterance);
    assert!(type_in(&mut a, "a q a").is_empty(), "nothing sent");
    let e = a.error.clone().unwrap();
    assert!(e.contains("unknown phoneme `q`"), "{e}");
    let s = screen(&a, 160, 1, |f, a| view::status::render(f, f.area(), a));
    assert!(
        s.contains("speak | paused") && s.contains("error: unknown phoneme `q`"),
        "{s}"
    );
    a.apply(Action::OpenUtterancePrompt);
    assert!(type_in(&mut a, "   ").is_empty());
    assert!(a.error.as_deref().unwrap().contains("empty utterance"));
    // Stepping or writing before an utterance is said: a message, nothing sent.
    assert!(a.apply(Action::Step).is_empty());
    assert!(a.error.as_deref().unwrap().contains("no utterance yet"));
    assert!(a.apply(Action::WriteWav(None)).is_empty());
    assert!(a.error.as_deref().unwrap().contains("nothing to write yet"));
    // Typed and picked utterances become one start command at the mode's rate.
    a.apply(Action::OpenUtterancePrompt);
    let sent = type_in(&mut a, "o  k o");
    assert!(
        matches!(&sent[..], [Command::SpeakStart { utterance, rate }] if utterance == "o k o" && *rate == 4.0),
        "{sent:?}"
    );
    let one = keys::action(&key(KeyCode::Char('2'))).unwrap();
    let sent = a.apply(one);
    assert!(
        matches!(&sent[..], [Command::SpeakStart { utterance, .. }] if utterance == EXAMPLES[1]),
        "{sent:?}"
    );
    let sent = a.apply(keys::action(&key(KeyCode::Char('u'))).unwrap());
    assert!(matches!(&sent[..], [Command::SpeakEnd]) && a.speak.is_none());
}

/// A speech frame at step 24 of 70 in /t/, with three electrodes of row 1 touching.
fn frame() -> SpeechFrame {
    let mut rows = vec![vec![false; 8]; 8];
    rows[0] = vec![false; 6];
    rows[0][1..4].fill(true);
    let mut act = [0.0; 18];
    act[0] = 0.4;
    SpeechFrame {
        utterance: "a t a".into(),
        rate: 8.0,
        t_s: 0.12,
        duration_s: 0.35,
        step: 24,
        steps: 70,
        phoneme: Some(("t".into(), [0.11, 0.154])),
        activations: act,
        epg: EpgFrame { rows },
        area: (0..40)
            .map(|i| [0.25 + 0.5 * i as f64, if i == 30 { 0.05 } else { 3.0 }])
            .collect(),
        narrowest: Some(Constriction {
            place: Place::Alveolar,
            min_area_cm2: 0.05,
            at_cm: 15.25,
            closed_cm: 0.0,
        }),
        report: None,
        samples: 0,
        wav: None,
    }
}

#[test]
fn tui_speak_panels_draw_the_epg_the_area_function_and_the_time() {
    let mut a = app();
    a.apply(Action::SetSpeak(true));
    let s = screen(&a, 100, 30, view::draw);
    assert!(
        s.contains("e: type an utterance") && s.contains("1  a i u e o") && s.contains("4  o k o"),
        "{s}"
    );
    let mut u = a.last.clone().unwrap();
    u.speech = Some(frame());
    a.on_reply(Reply::Update(Box::new(u)));
    assert_eq!(
        a.activations[0], 0.4,
        "the bars show the speech activations"
    );
    let s = screen(&a, 100, 30, view::draw);
    for want in [
        "speak \"a t a\" — 8 syllables/s",
        "t 0.120 / 0.350 s   step 24/70",
        "phoneme /t/ (0.110–0.154 s)",
        "EPG (Reading, 62) — 3 in contact",
        "area, min 0.05 cm² alveolar, 15.2 cm",
        "glottis → lips",
        "speak | paused",
        "w write WAV",
    ] {
        assert!(s.contains(want), "{want} missing\n{s}");
    }
    let epg: Vec<&str> = s.lines().filter(|l| l.contains("··")).collect();
    assert_eq!(epg.len(), 8, "eight rows\n{s}");
    assert_eq!(epg[0].matches("██").count(), 3, "{}", epg[0]);
    assert_eq!(epg[0].matches("··").count(), 3, "row 1 has six electrodes");
    assert_eq!(epg[1].matches("··").count(), 8);
    // The narrow section shows as a short bar among full ones.
    let cols = area_columns(&frame().area, 20);
    assert_eq!(cols.len(), 20);
    assert_eq!(cols.iter().filter(|&&c| c < 1.0).count(), 1, "{cols:?}");
}

fn tmp(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}

/// EPG frames of `glossa speak --epg` as the palatogram rows the script prints.
fn epg_rows(csv: &str) -> Vec<Vec<String>> {
    csv.lines()
        .skip(1)
        .map(|l| {
            let bits: Vec<&str> = l.split(',').skip(1).collect();
            let mut rows = vec!["  ".to_string() + &cells(&bits[..6])];
            rows.extend(bits[6..].chunks(8).map(cells));
            rows
        })
        .collect()
}

fn cells(bits: &[&str]) -> String {
    let v: Vec<&str> = bits
        .iter()
        .map(|b| if *b == "1" { "o" } else { "." })
        .collect();
    v.join(" ")
}

#[test]
fn tui_speak_script_says_an_utterance_step_by_step_and_writes_its_wav() {
    let wav = tmp("tui-speak-ita.wav");
    let _ = std::fs::remove_file(&wav);
    let p = write(
        "speak.txt",
        &format!(
            "speak rate 8\nspeak i t a\nstep 3\nrun\nwav {}\nquit\n",
            wav.display()
        ),
    );
    let (code, s, err) = script(&["--script", p.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    let sp: Vec<&serde_json::Value> = s.iter().map(|v| &v["speak"]).collect();
    assert_eq!(sp[1]["step"], 0, "the start state");
    assert_eq!(sp[4]["step"], 3);
    assert!((sp[4]["t_s"].as_f64().unwrap() - 0.015).abs() < 1e-9);
    let last = sp[sp.len() - 2];
    assert_eq!(last["finished"], true);
    assert_eq!(last["step"], 70);
    assert_eq!(last["steps"], 70);
    assert_eq!(last["wav"], wav.display().to_string());
    assert_eq!(last["segments"].as_array().unwrap().len(), 3);
    // One state per step from the start to the end (the `run` line repeats step 3), the
    // phonemes in order.
    let mut states: Vec<&serde_json::Value> = sp[1..].to_vec();
    states.dedup_by_key(|v| v["step"].clone());
    let steps: Vec<u64> = states.iter().map(|v| v["step"].as_u64().unwrap()).collect();
    assert_eq!(steps, (0..=70).collect::<Vec<u64>>());
    let mut said: Vec<&str> = states
        .iter()
        .filter_map(|v| v["phoneme"].as_str())
        .collect();
    said.dedup();
    assert_eq!(said, ["i", "t", "a"]);
    assert!(states
        .iter()
        .all(|v| v["area_sections"].as_u64() > Some(20)));
    let touching = states
        .iter()
        .filter(|v| v["epg_contacts"].as_u64() > Some(0))
        .count();
    assert!(touching > 5, "{touching} states with contact");
    // The EPG panel's frames are the command's, step for step.
    let csv = tmp("tui-speak-ita.csv");
    let cli_wav = tmp("tui-speak-ita-cli.wav");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_glossa"))
        .args(["speak", "i t a", "--rate", "8", "--wav"])
        .arg(&cli_wav)
        .arg("--epg")
        .arg(&csv)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let want = epg_rows(&std::fs::read_to_string(&csv).unwrap());
    let got: Vec<Vec<String>> = states
        .iter()
        .map(|v| serde_json::from_value(v["epg"].clone()).unwrap())
        .collect();
    assert_eq!(got, want);
    // The WAV is the command's, byte for byte: 0.35 s at 16 kHz, not silent.
    let bytes = std::fs::read(&wav).unwrap();
    assert_eq!(bytes, std::fs::read(&cli_wav).unwrap());
    let r = hound::WavReader::open(&wav).unwrap();
    assert_eq!((r.spec().sample_rate, r.len()), (16_000, 5600));
    let peak = r
        .into_samples::<i16>()
        .map(|x| x.unwrap().unsigned_abs())
        .max();
    assert!(peak > Some(1000), "{peak:?}");
}

#[test]
fn tui_speak_script_rejects_a_bad_utterance_with_its_line() {
    let p = write("speak-bad.txt", "speak rate 8\nspeak a q a\nquit\n");
    let (code, s, err) = script(&["--script", p.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{err}");
    assert!(s.is_empty(), "nothing run");
    assert!(
        err.contains(":2:") && err.contains("unknown phoneme `q`"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}
