//! Key handling and the scripted mode (through the real binary).
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use glossa::tui::keys;
use glossa::tui::App;
use std::process::Command;

fn press(app: &mut App, code: KeyCode) {
    let a = keys::action(&KeyEvent::new(code, KeyModifiers::NONE)).expect("bound key");
    app.apply(a);
}

#[test]
fn tui_keys_select_and_change_activation() {
    let mut app = App::new();
    assert_eq!(app.selected, 0);
    press(&mut app, KeyCode::Left);
    assert_eq!(app.selected, 17, "← wraps to JC");
    press(&mut app, KeyCode::Right);
    press(&mut app, KeyCode::Right);
    press(&mut app, KeyCode::Right);
    assert_eq!(app.selected, 2, "GGp");
    press(&mut app, KeyCode::Char('+'));
    press(&mut app, KeyCode::Char('+'));
    assert!((app.activations[2] - 0.10).abs() < 1e-12);
    press(&mut app, KeyCode::Char('-'));
    assert!((app.activations[2] - 0.05).abs() < 1e-12);
    for _ in 0..5 {
        press(&mut app, KeyCode::Char('-'));
    }
    assert_eq!(app.activations[2], 0.0, "clamped at 0");
    for _ in 0..30 {
        press(&mut app, KeyCode::Char('+'));
    }
    assert_eq!(app.activations[2], 1.0, "clamped at 1");
    press(&mut app, KeyCode::Char('m'));
    app.selected = 5; // SLa is intrinsic: forced to 0 in the extrinsic set
    press(&mut app, KeyCode::Char('+'));
    assert_eq!(app.effective()[5], 0.0);
    assert_eq!(app.effective()[2], 1.0);
    press(&mut app, KeyCode::Char('0'));
    assert!(app.activations.iter().all(|&a| a == 0.0));
    let c = KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL);
    app.apply(keys::action(&c).unwrap());
    assert!(app.quit);
}

fn write(name: &str, text: &str) -> std::path::PathBuf {
    let p = std::env::temp_dir().join(format!("glossa-{}-{name}", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn tui_script_reaches_gesture_target() {
    // Target 1 is GGp=0.3,MH=0.2; raise both in thirds, one static equilibrium each.
    let p = write(
        "reach.txt",
        "# reach the front-raise gesture\ntarget 1\nmode static\n\
         set GGp 0.1\nset MH 0.0666667\nstep\n\
         set GGp 0.2\nset MH 0.1333333\nstep\n\
         set GGp 0.3\nset MH 0.2\nstep\nquit\n",
    );
    let out = Command::new(env!("CARGO_BIN_EXE_glossa"))
        .args(["tui", "--script", p.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let states: Vec<serde_json::Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(states.len(), 12, "one state per action");
    let s0 = &states[0];
    assert_eq!(s0["activations"].as_object().unwrap().len(), 18);
    assert_eq!(s0["posture_cm"].as_array().unwrap().len(), 12);
    let d0 = states[0]["distance_cm"].as_f64().unwrap();
    let steps: Vec<f64> = states
        .windows(2)
        .filter(|w| w[1]["step"] != w[0]["step"])
        .map(|w| w[1]["distance_cm"].as_f64().unwrap())
        .collect();
    assert_eq!(steps.len(), 3, "{steps:?}");
    assert!(d0 > 0.2, "start is far from the gesture: {d0}");
    assert!(
        steps[0] < d0 && steps[1] < steps[0] && steps[2] < steps[1],
        "{steps:?}"
    );
    assert!(steps[2] < 1e-3, "reached the target: {steps:?}");
    assert_eq!(states.last().unwrap()["mode"], "static");
}

#[test]
fn tui_bad_script_names_file_and_line() {
    let p = write("bad.txt", "target 1\n# fine\nset XX 0.3\n");
    let out = Command::new(env!("CARGO_BIN_EXE_glossa"))
        .args(["tui", "--script", p.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(&format!("{}:3:", p.display())), "{err}");
    assert!(err.contains("unknown muscle unit 'XX'"), "{err}");
    assert!(
        out.stdout.is_empty(),
        "nothing solved before the script is checked"
    );
}

#[test]
fn tui_keys_controller_and_acoustics() {
    let mut app = App::new();
    use glossa::tui::app::Controller as C;
    for c in [
        C::Qp,
        C::Feedback,
        C::Feedforward,
        C::Integrated,
        C::Formants,
        C::Manual,
    ] {
        press(&mut app, KeyCode::Char('c'));
        assert_eq!(app.controller, c);
    }
    let sent = {
        press(&mut app, KeyCode::Char('s'));
        app.in_flight
    };
    assert_eq!(sent, 1, "s sends a record command");
    press(&mut app, KeyCode::Char('T'));
    assert!(app.prompt.is_some(), "T opens the target-file prompt");
    press(&mut app, KeyCode::Char('a'));
    assert!(app.acoustics);
    assert_eq!(app.lips(), "neutral");
    for _ in 0..6 {
        press(&mut app, KeyCode::Char('t'));
    }
    assert_eq!(app.target, Some(5), "after the 5 gestures come the vowels");
    assert_eq!(app.lips(), "a");
}

#[test]
fn tui_script_qp_controller_reaches_vowel_a_with_formants() {
    let p = write(
        "qp.txt",
        "target a\ncontroller qp\nacoustics on\nstep 3\nquit\n",
    );
    let out = Command::new(env!("CARGO_BIN_EXE_glossa"))
        .args(["tui", "--script", p.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let states: Vec<serde_json::Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(states.len(), 7, "one state per action");
    assert_eq!(states[0]["target"], "vowel /a/");
    assert!(
        states[0].get("formants_hz").is_none(),
        "only when acoustics is on"
    );
    assert_eq!(states[1]["controller"], "qp");
    let d: Vec<f64> = states[2..6]
        .iter()
        .map(|s| s["distance_cm"].as_f64().unwrap())
        .collect();
    assert!(d[0] > 0.2, "rest is far from /a/: {d:?}");
    assert!(d.windows(2).all(|w| w[1] <= w[0]), "D never grows: {d:?}");
    assert!(d[1] < d[0], "the first iteration helps: {d:?}");
    assert!(
        d[3] < 0.2 * d[0],
        "most of the way to /a/ in 3 iterations: {d:?}"
    );
    for s in &states[2..] {
        let f = s["formants_hz"].as_array().unwrap();
        assert_eq!(f.len(), 4, "{s}");
        assert!(f.windows(2).all(|w| w[0].as_f64() < w[1].as_f64()), "{s}");
        assert_eq!(s["lips"], "a");
    }
    assert_eq!(states[5]["step"], 3);
}
