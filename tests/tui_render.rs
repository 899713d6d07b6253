//! Render tests: every panel, the help overlay and the too-small message on a TestBackend.
use glossa::model::Model;
use glossa::sim::Simulator;
use glossa::system::build::EffectOptions;
use glossa::tui::view;
use glossa::tui::worker::{Reply, Scene, Update};
use glossa::tui::{Action, App};
use ratatui::backend::TestBackend;
use ratatui::Terminal;
use std::time::Instant;

/// An app as the worker would leave it after start-up, without solving (fast).
fn app() -> App {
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
        scene,
        targets: vec![target; 5],
        initial: Box::new(Update {
            snapshot: snap,
            dynamic: false,
            newton_iterations: 4,
            residual: Some(1e-10),
            wall_ms: 31.0,
            effects: sim.effect_stats().to_vec(),
            perturbed: false,
            stepped: false,
        }),
        level: 1,
    });
    app
}

fn screen(app: &App, w: u16, h: u16, f: impl Fn(&mut ratatui::Frame, &App)) -> String {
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
    assert!(s.contains("D to gesture 1/5"), "{s}");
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
    assert!(s.contains("static | paused") && s.contains("? help"), "{s}");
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
