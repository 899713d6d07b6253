//! Render tests: every panel, the help overlay and the too-small message on a TestBackend.
use glossa::model::Model;
use glossa::sim::Simulator;
use glossa::system::build::EffectOptions;
use glossa::tui::view;
use glossa::tui::worker::{Acoustics, QpStep, Reply, Scene, Update};
use glossa::tui::{Action, App};
use ratatui::backend::TestBackend;
use ratatui::Terminal;
use std::time::Instant;

/// An app as the worker would leave it after start-up, without solving (fast).
pub(crate) fn app() -> App {
    let model = Model::default_model(1).unwrap();
    let scene = Scene::from_model(&model);
    let sim = Simulator::new(model, &EffectOptions::default());
    let act = [0.0; 18];
    let snap = sim.snapshot(0.0, &act);
    let mut target = snap.posture_cm;
    for p in target.0.iter_mut() {
        p[1] += 0.2;
    }
    let mut app = App::new();
    app.on_reply(Reply::Ready {
        scene: Box::new(scene),
        targets: vec![target; 10],
        initial: Box::new(Update {
            snapshot: snap,
            dynamic: false,
            newton_iterations: 4,
            residual: Some(1e-10),
            wall_ms: 31.0,
            effects: sim.effect_stats().to_vec(),
            perturbed: false,
            stepped: false,
            acoustics: None,
            qp: None,
            formant: None,
            recording: None,
            speech: None,
        }),
        level: 1,
        models: Default::default(),
    });
    app
}

pub(crate) fn screen(app: &App, w: u16, h: u16, f: impl Fn(&mut ratatui::Frame, &App)) -> String {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|fr| f(fr, app)).unwrap();
    let buf = t.backend().buffer();
    (0..h)
        .map(|y| (0..w).map(|x| buf[(x, y)].symbol()).collect::<String>() + "\n")
        .collect()
}

#[test]
fn tui_midsagittal_panel_draws_outlines_and_points() {
    let mut a = app();
    a.apply(Action::SetTarget(Some(0)));
    let s = screen(&a, 60, 30, |f, a| view::midsagittal::render(f, f.area(), a));
    assert!(s.contains("midsagittal (cm)"));
    let braille = s
        .chars()
        .filter(|c| ('\u{2801}'..='\u{28ff}').contains(c))
        .count();
    assert!(braille > 100, "too few canvas cells drawn: {braille}\n{s}");
}

#[test]
fn tui_bars_panel_shows_all_units_and_selection() {
    let mut a = app();
    a.apply(Action::Select(2));
    a.apply(Action::Inc);
    let s = screen(&a, 80, 8, |f, a| view::bars::render(f, f.area(), a));
    for u in glossa::muscle::units::UNIT_NAMES {
        assert!(s.contains(u), "{u} missing\n{s}");
    }
    assert!(s.contains("selected GGp = 0.05"), "{s}");
}

#[test]
fn tui_distance_panel_with_and_without_target() {
    let mut a = app();
    let s = screen(&a, 50, 12, |f, a| view::distance::render(f, f.area(), a));
    assert!(
        s.contains("no target") && s.contains("not the thesis"),
        "{s}"
    );
    a.apply(Action::CycleTarget);
    let s = screen(&a, 50, 12, |f, a| view::distance::render(f, f.area(), a));
    assert!(s.contains("D to target 1/10"), "{s}");
    assert!(s.contains("0.200 cm"), "{s}");
}

#[test]
fn tui_stats_and_status_panels() {
    let a = app();
    let s = screen(&a, 60, 12, |f, a| view::stats::render(f, f.area(), a));
    assert!(
        s.contains("mode static") && s.contains("Newton its 4"),
        "{s}"
    );
    assert!(s.contains("equilibrium 31.0 ms"), "{s}");
    let s = screen(&a, 120, 1, |f, a| view::status::render(f, f.area(), a));
    assert!(
        s.contains("static | manual | paused") && s.contains("? help"),
        "{s}"
    );
}

#[test]
fn tui_help_overlay_lists_keys() {
    let mut a = app();
    a.apply(Action::ToggleHelp);
    let s = screen(&a, 100, 30, view::draw);
    assert!(s.contains("keys (? closes)"), "{s}");
    for k in [
        "space",
        "run / pause",
        "toggle static / dynamic",
        "5 N downward",
        "controller: manual / QP",
        "acoustics on / off",
        "6-10 the vowels",
        "quit",
    ] {
        assert!(s.contains(k), "{k} missing\n{s}");
    }
}

#[test]
fn tui_too_small_terminal_gets_a_message() {
    let a = app();
    let s = screen(&a, 40, 10, view::draw);
    assert!(s.contains("Terminal too small"), "{s}");
    assert!(s.contains("40x10"), "{s}");
}

#[test]
fn tui_frame_time() {
    let mut a = app();
    a.apply(Action::SetTarget(Some(0)));
    let mut t = Terminal::new(TestBackend::new(120, 40)).unwrap();
    let n = 200;
    let t0 = Instant::now();
    for _ in 0..n {
        t.draw(|f| view::draw(f, &a)).unwrap();
    }
    let ms = t0.elapsed().as_secs_f64() * 1e3 / n as f64;
    println!("full frame 120x40 on TestBackend: {ms:.3} ms");
    assert!(ms < 20.0, "frame takes {ms} ms");
}

/// A worker reply as after one accepted QP iteration, with acoustics on.
fn qp_update(a: &App, d_cm: f64) -> Reply {
    let mut u = a.last.clone().unwrap();
    u.snapshot.posture_cm = a.targets[a.target.unwrap()];
    for p in u.snapshot.posture_cm.0.iter_mut() {
        p[1] -= d_cm;
    }
    u.stepped = true;
    u.qp = Some(QpStep {
        activations: [0.1; 18],
        accepted: true,
        solves: 19,
        stop: None,
    });
    u.acoustics = Some(Ok(Acoustics {
        lips: "a".into(),
        formants_hz: vec![700.0, 1220.0, 2600.0, 3500.0],
        profile: (0..40)
            .map(|i| [0.25 + 0.5 * i as f64, 1.0 + (i % 7) as f64 * 0.5])
            .collect(),
        wall_ms: 3.0,
    }));
    Reply::Update(Box::new(u))
}

#[test]
fn tui_acoustics_panel_shows_formants_and_area_function() {
    let mut a = app();
    let s = screen(&a, 60, 10, |f, a| view::acoustics::render(f, f.area(), a));
    assert!(s.contains("analysing"), "{s}");
    a.apply(Action::SetTarget(Some(5)));
    a.apply(Action::SetAcoustics(true));
    assert!(a.acoustics);
    assert_eq!(a.lips(), "a", "a vowel target brings its lip tube");
    let r = qp_update(&a, 0.1);
    a.on_reply(r);
    let s = screen(&a, 60, 10, |f, a| view::acoustics::render(f, f.area(), a));
    assert!(
        s.contains("F1 700") && s.contains("F4 3500") && s.contains("lips a"),
        "{s}"
    );
    assert!(s.contains("cm from glottis"), "{s}");
    let braille = s
        .chars()
        .filter(|c| ('\u{2801}'..='\u{28ff}').contains(c))
        .count();
    assert!(braille > 20, "area function not drawn\n{s}");
    // The full layout makes room for it at the minimum size.
    let s = screen(&a, 80, 24, view::draw);
    assert!(s.contains("F1 700"), "{s}");
}

#[test]
fn tui_controller_status_in_stats_status_and_distance() {
    let mut a = app();
    a.apply(Action::SetTarget(Some(5)));
    a.apply(Action::CycleController);
    let s = screen(&a, 120, 1, |f, a| view::status::render(f, f.area(), a));
    assert!(s.contains("static | QP | paused"), "{s}");
    let s = screen(&a, 70, 12, |f, a| view::stats::render(f, f.area(), a));
    assert!(s.contains("QP it 0  trust 0.200"), "{s}");
    let r = qp_update(&a, 0.1);
    a.on_reply(r);
    assert_eq!(
        a.activations, [0.1; 18],
        "the controller's pattern is shown"
    );
    let s = screen(&a, 70, 12, |f, a| view::stats::render(f, f.area(), a));
    assert!(
        s.contains("QP it 1") && s.contains("accepted (19 solves)"),
        "{s}"
    );
    let s = screen(&a, 60, 12, |f, a| view::distance::render(f, f.area(), a));
    assert!(
        s.contains("D to target 6/10 vowel /a/") && s.contains("QP iteration"),
        "{s}"
    );
    // Below the threshold a run stops by itself.
    a.running = true;
    let r = qp_update(&a, 0.01);
    a.on_reply(r);
    assert!(!a.running);
    assert_eq!(a.qp_status, "threshold");
}

#[test]
fn tui_qp_stats_panel_details() {
    let mut a = app();
    a.apply(Action::SetTarget(Some(5)));
    a.apply(Action::SetController(glossa::tui::app::Controller::Qp));
    let s = screen(&a, 80, 14, |f, a| view::stats::render(f, f.area(), a));
    assert!(s.contains("18 probe solves"), "{s}");
    let r = qp_update(&a, 0.1);
    a.on_reply(r);
    let s = screen(&a, 80, 14, |f, a| view::stats::render(f, f.area(), a));
    assert!(
        s.contains("solves 19  accepted 1  rejected 0") && s.contains("D 0.200 → 0.100 cm"),
        "{s}"
    );
}

#[test]
fn tui_learned_controller_without_model_says_how_to_make_one() {
    let mut a = app();
    a.apply(Action::SetTarget(Some(5)));
    for _ in 0..3 {
        a.apply(Action::CycleController);
    }
    assert_eq!(a.controller, glossa::tui::app::Controller::Feedforward);
    let s = screen(&a, 120, 14, |f, a| view::stats::render(f, f.area(), a));
    assert!(s.contains("unavailable") && s.contains("not loaded"), "{s}");
    let sent = a.apply(Action::Step);
    assert!(sent.is_empty(), "nothing is sent without a model");
    assert!(a
        .error
        .as_deref()
        .unwrap()
        .contains("feedforward controller"));
    let s = screen(&a, 120, 1, |f, a| view::status::render(f, f.area(), a));
    assert!(
        s.contains("feedforward | paused") && s.contains("error"),
        "{s}"
    );
}

#[test]
fn tui_recording_and_target_prompt_on_the_status_line() {
    let mut a = app();
    a.recording = Some(("recordings/x.rrd".into(), 3));
    let s = screen(&a, 120, 1, |f, a| view::status::render(f, f.area(), a));
    assert!(s.contains("● rec"), "{s}");
    let s = screen(&a, 70, 12, |f, a| view::stats::render(f, f.area(), a));
    assert!(s.contains("recording recordings/x.rrd (3 frames)"), "{s}");
    a.apply(Action::OpenPrompt);
    a.prompt.as_mut().unwrap().push_str("my.csv");
    let s = screen(&a, 120, 1, |f, a| view::status::render(f, f.area(), a));
    assert!(s.contains("target file: my.csv"), "{s}");
    a.apply(Action::LoadTargetFile("/nonexistent/t.csv".into()));
    assert!(a.prompt.is_none());
    assert!(a.error.as_deref().unwrap().contains("/nonexistent/t.csv"));
    let p = glossa::control::targets::load_target("i").unwrap();
    a.apply(Action::FileTarget("i.csv".into(), p));
    assert_eq!(a.target, Some(10));
    let s = screen(&a, 60, 12, |f, a| view::distance::render(f, f.area(), a));
    assert!(s.contains("D to target 11/11 file i.csv"), "{s}");
}
