//! Issue 23 in the dashboard: the F1–F2 panel (hull, published means, current point, target,
//! the conventional orientation), the formant-target keys, a scripted formant session that
//! lowers the error and never accepts a larger one, bad typed targets (one message, no panic),
//! and a start that does not wait for the vowel-space sample.
use crate::tui_controllers::{script, small_model, write};
use crate::tui_render::{app, screen};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use glossa::acoustics::LipTube;
use glossa::tui::app::Controller;
use glossa::tui::view;
use glossa::tui::vowels::parse_choice;
use glossa::tui::worker::{FormantStep, QpStep, Reply, VowelSpace, Worker};
use glossa::tui::{keys, Action, App, Options};
use ratatui::backend::TestBackend;
use ratatui::style::Color;
use ratatui::Terminal;
use std::time::Instant;

/// A worker reply as after one accepted auditory iteration that reached `now` (F1, F2).
fn formant_update(a: &App, now: [f64; 2], iteration: usize) -> Reply {
    let mut u = a.last.clone().unwrap();
    u.stepped = true;
    let target = a.formant_target.as_ref().unwrap().target.clone();
    let hz = [now[0], now[1], 2500.0, 3500.0];
    u.qp = Some(QpStep {
        activations: [0.05; 18],
        accepted: true,
        solves: 40,
        stop: None,
    });
    u.formant = Some(FormantStep {
        target_hz: target.hz.clone(),
        iteration,
        accepted: true,
        formants_hz: hz,
        candidate_hz: hz,
        error_pct: target.error_pct(&hz),
        cost: target.cost(&hz),
        candidate_cost: target.cost(&hz),
        lips: LipTube {
            area_cm2: 3.0,
            length_cm: 1.0,
        },
        target_posture: u.snapshot.posture_cm,
        stop: None,
    });
    Reply::Update(Box::new(u))
}

/// A square hull around the vowel space (Hz).
fn hull() -> VowelSpace {
    VowelSpace {
        hull: vec![
            [250.0, 800.0],
            [800.0, 800.0],
            [800.0, 2300.0],
            [250.0, 2300.0],
        ],
        tracts: 321,
        source: "test".into(),
        progress: None,
        table_ready: true,
    }
}

/// Cells of `area` (inside its border) holding `symbol`, optionally in colour `fg`.
fn cells(
    t: &Terminal<TestBackend>,
    w: u16,
    h: u16,
    symbol: &str,
    fg: Option<Color>,
) -> Vec<(u16, u16)> {
    let buf = t.backend().buffer();
    let mut v = Vec::new();
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let c = &buf[(x, y)];
            if c.symbol() == symbol && fg.is_none_or(|f| c.fg == f) {
                v.push((x, y));
            }
        }
    }
    v
}

#[test]
fn tui_plane_panel_shows_hull_means_current_point_and_target() {
    let mut a = app();
    a.on_reply(Reply::VowelSpace(hull()));
    let c = parse_choice("a", &a.means).unwrap();
    a.apply(Action::SetFormant(Some(c)));
    assert_eq!(a.controller, Controller::Formants);
    assert!(a.show_plane, "the formant controller shows the plane");
    let r = formant_update(&a, [300.0, 2200.0], 0);
    a.on_reply(r);
    let (w, h) = (90, 24);
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| view::plane::render(f, f.area(), &a)).unwrap();
    let s = screen(&a, w, h, |f, a| view::plane::render(f, f.area(), a));
    assert!(s.contains("F1–F2 Hz"), "{s}");
    assert!(s.contains("● now 300,2200"), "{s}");
    assert!(s.contains("× target 620,1243"), "{s}");
    assert!(s.contains("hull 321 tracts"), "{s}");
    // The Japanese means are labelled in their colour, each once.
    let at = |label: &str| {
        let v = cells(&t, w, h, label, Some(Color::Yellow));
        assert_eq!(v.len(), 1, "/{label}/ at {v:?}\n{s}");
        v[0]
    };
    let (i, a_, u, o) = (at("i"), at("a"), at("u"), at("o"));
    at("e");
    // F2 decreases to the right, F1 increases downward.
    assert!(
        i.0 < u.0 && u.0 < o.0,
        "F2 order: i {i:?} u {u:?} o {o:?}\n{s}"
    );
    assert!(
        i.1 < a_.1 && o.1 < a_.1,
        "F1 order: i {i:?} o {o:?} a {a_:?}\n{s}"
    );
    // The current point (F1 300, F2 2200) is above /a/ and left of /i/ (F2 1981).
    let now = cells(&t, w, h, "●", None);
    assert_eq!(now.len(), 1, "{s}");
    assert!(now[0].1 < a_.1 && now[0].0 < i.0, "now {now:?}\n{s}");
    // The target × sits on /a/'s dot, its label one cell to the right.
    let x = cells(&t, w, h, "×", None);
    assert_eq!(x, vec![(a_.0 - 1, a_.1)], "{s}");
    // The hull is drawn.
    let hull_cells = (1..h - 1)
        .flat_map(|y| (1..w - 1).map(move |x| (x, y)))
        .filter(|&p| t.backend().buffer()[p].fg == Color::DarkGray)
        .count();
    assert!(hull_cells > 20, "hull not drawn: {hull_cells}\n{s}");
}

#[test]
fn tui_formant_layout_error_beside_d_and_stats() {
    let mut a = app();
    a.on_reply(Reply::VowelSpace(hull()));
    a.apply(Action::SetFormant(Some(
        parse_choice("600,1300", &a.means).unwrap(),
    )));
    let s = screen(&a, 120, 40, |f, a| view::distance::render(f, f.area(), a));
    assert!(s.contains("600,1300 Hz  D —"), "{s}");
    let r = formant_update(&a, [630.0, 1235.0], 0);
    a.on_reply(r);
    let s = screen(&a, 120, 40, view::draw);
    assert!(s.contains("F1–F2 Hz"), "the plane is in the layout\n{s}");
    assert!(s.contains("D 0.000 cm  F1 +5.0 % F2 -5.0 %"), "{s}");
    assert!(s.contains("auditory iteration"), "{s}");
    assert!(s.contains("formants it 1"), "{s}");
    assert!(
        s.contains("600,1300 → 630,1235 Hz  err +5.0 % -5.0 %"),
        "{s}"
    );
    assert!(
        s.contains("vowel space: test (321 tracts); table ready"),
        "{s}"
    );
    // Fits at the minimum size too, and `v` hides the plane.
    let s = screen(&a, 80, 24, view::draw);
    assert!(s.contains("F1–F2"), "{s}");
    a.apply(Action::TogglePlane);
    let s = screen(&a, 120, 40, view::draw);
    assert!(!s.contains("F1–F2 Hz"), "{s}");
}

fn key(app: &mut App, c: char) {
    let k = KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE);
    let a = match app.prompt.as_mut() {
        Some(buf) => keys::prompt_key(buf, &k),
        None => keys::action(&k),
    };
    if let Some(a) = a {
        app.apply(a);
    }
}

fn enter(app: &mut App) {
    let k = KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE);
    let a = keys::prompt_key(app.prompt.as_mut().unwrap(), &k).unwrap();
    app.apply(a);
}

#[test]
fn tui_formant_keys_cycle_means_and_type_a_target() {
    let mut a = app();
    key(&mut a, 'f');
    assert_eq!(a.formant_target.as_ref().unwrap().label, "japanese /a/");
    assert_eq!(a.controller, Controller::Formants);
    key(&mut a, 'f');
    let c = a.formant_target.clone().unwrap();
    assert_eq!(
        (c.label.as_str(), c.target.hz.clone()),
        ("japanese /i/", vec![359.0, 1981.0])
    );
    // Every mean of every set, then none.
    for _ in 0..(5 + 10 + 12 - 2) {
        key(&mut a, 'f');
    }
    assert_eq!(a.formant_target.as_ref().unwrap().label, "hillenbrand /ɝ/");
    key(&mut a, 'f');
    assert!(a.formant_target.is_none());
    // Without a target, space says what to do and sends nothing.
    assert!(a.apply(Action::Step).is_empty());
    assert!(
        a.error.as_deref().unwrap().contains("press f"),
        "{:?}",
        a.error
    );
    key(&mut a, 'F');
    for ch in "700,1200".chars() {
        key(&mut a, ch);
    }
    let s = screen(&a, 120, 1, |f, a| view::status::render(f, f.area(), a));
    assert!(
        s.contains("formant target F1,F2[,F3] Hz or vowel: 700,1200"),
        "{s}"
    );
    enter(&mut a);
    assert!(a.prompt.is_none());
    assert_eq!(
        a.formant_target.as_ref().unwrap().target.hz,
        vec![700.0, 1200.0]
    );
    // A mean by set and label.
    key(&mut a, 'F');
    for ch in "hillenbrand/ɑ".chars() {
        key(&mut a, ch);
    }
    enter(&mut a);
    assert_eq!(
        a.formant_target.as_ref().unwrap().target.hz,
        vec![768.0, 1333.0]
    );
    // The model is missing here: space says so rather than sending.
    assert!(a.apply(Action::Step).is_empty());
    assert!(
        a.error.as_deref().unwrap().contains("formants controller"),
        "{:?}",
        a.error
    );
}

#[test]
fn tui_bad_typed_formants_give_one_message_and_no_panic() {
    for bad in [
        "",
        "700",
        "700,x",
        "1200,700",
        "0,1200",
        "-5,1200",
        "50,1200",
        "700,6000",
        "300,2200,2000,3000",
        "zz",
        "nope/a",
        "1e999,2000",
        ",,",
    ] {
        let mut a = app();
        key(&mut a, 'F');
        for ch in bad.chars() {
            key(&mut a, ch);
        }
        enter(&mut a);
        let e = a
            .error
            .clone()
            .unwrap_or_else(|| panic!("'{bad}': no message"));
        assert!(
            !e.contains('\n') && !e.contains("--formants"),
            "'{bad}': {e}"
        );
        assert!(e.starts_with("formants"), "'{bad}': {e}");
        assert!(a.formant_target.is_none() && a.prompt.is_none(), "'{bad}'");
        let s = screen(&a, 200, 1, |f, a| view::status::render(f, f.area(), a));
        assert_eq!(s.matches("error:").count(), 1, "'{bad}': {s}");
        assert!(s.contains(&e), "'{bad}': {s}");
    }
    // The same through a script: the line is refused before anything is solved.
    let p = write("bad-formants.txt", "formants a\nformants 700,x\nstep\n");
    let (code, s, err) = script(&["--script", p.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{err}");
    assert!(s.is_empty());
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains(&format!("{}:2:", p.display())) && err.contains("'x' is not a number"),
        "{err}"
    );
}

#[test]
fn tui_script_formant_session_lowers_the_error_and_never_accepts_a_worse_one() {
    let model = small_model();
    let p = write(
        "formants.txt",
        "formants 343,2097,2823\nstep\nstep\nrun\nquit\n",
    );
    let t = Instant::now();
    let (code, s, err) = script(&[
        "--script",
        p.to_str().unwrap(),
        "--model",
        model.to_str().unwrap(),
    ]);
    eprintln!(
        "formant session: {} states in {:.1} s",
        s.len(),
        t.elapsed().as_secs_f64()
    );
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(s[0]["formant_target"], "343,2097,2823 Hz");
    assert_eq!(s[0]["controller"], "formants");
    assert!(s[0].get("formant").is_none(), "{}", s[0]);
    // One state per stepped update (`run` also prints the state it starts from).
    let steps: Vec<&serde_json::Value> = s
        .iter()
        .enumerate()
        .filter(|(k, v)| v.get("formant").is_some() && (*k == 0 || s[k - 1]["step"] != v["step"]))
        .map(|(_, v)| v)
        .collect();
    // The model's /i/ tract formants (F1–F3) take corrections from the shipped table's first
    // guess (7 auditory iterations here, F2 error −6.8 % → −2.3 %).
    assert!(steps.len() >= 2, "{s:?}");
    for v in &steps {
        assert!(v.get("error").is_none(), "{v}");
    }
    let f = |v: &serde_json::Value, k: &str| v["formant"][k].as_f64().unwrap();
    let max_err = |v: &serde_json::Value| {
        v["formant"]["error_pct"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| e.as_f64().unwrap().abs())
            .fold(0.0, f64::max)
    };
    for (k, v) in steps.iter().enumerate() {
        eprintln!(
            "iteration {} accepted {} cost {:.3e} candidate {:.3e} error {:?} {}",
            v["formant"]["iteration"],
            v["formant"]["accepted"],
            f(v, "cost"),
            f(v, "candidate_cost"),
            v["formant"]["error_pct"],
            v["controller_status"]
        );
        assert_eq!(
            v["formant"]["iteration"], k,
            "one auditory iteration per step"
        );
    }
    // The accepted error never increases; a rejected candidate was no better.
    for w in steps.windows(2) {
        let (c0, c1) = (f(w[0], "cost"), f(w[1], "cost"));
        assert!(c1 <= c0, "accepted error rose: {c0} → {c1}");
        if w[1]["formant"]["accepted"] == false {
            assert_eq!(c1, c0);
            assert!(f(w[1], "candidate_cost") >= c0);
        } else {
            assert!(c1 < c0);
        }
    }
    // The error fell, and the run went to the loop's stop and said why.
    let (first, last) = (steps[0], steps[steps.len() - 1]);
    assert!(f(last, "cost") < f(first, "cost"), "no improvement");
    assert!(
        max_err(last) < max_err(first),
        "{} → {}",
        max_err(first),
        max_err(last)
    );
    let stop = last["formant"]["stop_reason"]
        .as_str()
        .expect("a stop reason");
    assert!(
        ["tolerance", "no-improvement", "max-iterations"].contains(&stop),
        "{stop}"
    );
    assert_eq!(last["controller_status"], stop);
    assert_eq!(last["vowel_space"]["table_ready"], true);
    assert!(last["vowel_space"]["tracts"].as_u64().unwrap() >= 160);
    // D is measured to the loop's articulatory target.
    assert!(
        last["distance_cm"].as_f64().unwrap() < 0.5,
        "{}",
        last["distance_cm"]
    );
}

#[test]
fn tui_start_does_not_wait_for_the_vowel_space_sample() {
    let t = Instant::now();
    let w = Worker::spawn_opts(1, &Options::default());
    let mut app = App::new();
    let progress_at_ready = loop {
        let r = w.rx.recv().unwrap();
        let ready = matches!(r, Reply::Ready { .. });
        app.on_reply(r);
        if ready {
            break app.vowel_space.progress;
        }
    };
    let ready_s = t.elapsed().as_secs_f64();
    // The hull then fills in while the dashboard runs.
    let mut hull_s = None;
    while let Ok(r) = w.rx.recv_timeout(std::time::Duration::from_secs(120)) {
        app.on_reply(r);
        if app.vowel_space.table_ready {
            hull_s = Some(t.elapsed().as_secs_f64());
            break;
        }
    }
    eprintln!(
        "ready after {ready_s:.2} s (sample at {progress_at_ready:?}); hull of {} tracts after {hull_s:?} s",
        app.vowel_space.tracts
    );
    let (done, n) = progress_at_ready.expect("the sample reports progress");
    assert!(
        done < n,
        "the start waited for the whole sample ({done}/{n})"
    );
    assert!(hull_s.is_some(), "the background sample never finished");
    assert!(app.vowel_space.hull.len() >= 3 && app.vowel_space.tracts >= 160);
}
