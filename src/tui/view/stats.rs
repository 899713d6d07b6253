//! Panel 4: solver statistics — mode, simulated time, Newton iterations, residual, wall times,
//! the active effects with calls and ms, and the UI's own frame time.
use crate::tui::app::{App, Controller, QP_THRESHOLD};
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::text::Line;
use ratatui::widgets::{Block, Paragraph, Wrap};
use ratatui::Frame;

fn ms(v: Option<f64>) -> String {
    v.map(|v| format!("{v:.1} ms"))
        .unwrap_or_else(|| "—".into())
}

/// Draw the solver panel: time, step, jaw angle, iterations, residual, effects, frame time.
pub fn render(f: &mut Frame, area: Rect, app: &App) {
    let block = Block::bordered().title(format!(" solver (level {}) ", app.level));
    let Some(u) = app.last.as_ref() else {
        f.render_widget(Paragraph::new("waiting for the worker…").block(block), area);
        return;
    };
    let mut lines = vec![
        Line::raw(format!(
            "mode {:<7} t = {:.3} s  step {}  jaw {:+.2}°",
            app.mode.name(),
            u.snapshot.time,
            app.steps,
            u.snapshot.jaw_angle_deg
        )),
        Line::raw(format!(
            "Newton its {}  residual {}",
            u.newton_iterations,
            u.residual
                .map(|r| format!("{r:.2e}"))
                .unwrap_or_else(|| "—".into())
        )),
        Line::raw(format!(
            "equilibrium {}  dyn step {}",
            ms(app.eq_ms),
            ms(app.step_ms)
        )),
        Line::raw(format!(
            "UI frame {:.2} ms, {:.0} fps{}",
            app.frame_ms,
            app.fps,
            if app.in_flight > 0 {
                "  [solving…]"
            } else {
                ""
            }
        )),
    ];
    if app.controller != Controller::Manual {
        lines.extend(controller_lines(app, u.qp.as_ref().map(|_| u.wall_ms)));
    }
    if let Some((p, n)) = &app.recording {
        lines.push(Line::styled(
            format!("recording {p} ({n} frames)"),
            Style::new().fg(Color::Red),
        ));
    }
    if let Some(Ok(a)) = u.acoustics.as_ref() {
        lines.push(Line::raw(format!("acoustics {:.1} ms", a.wall_ms)));
    }
    for e in u.effects.iter().filter(|e| e.calls > 0) {
        lines.push(Line::raw(format!(
            "  {:<20} {:>6} calls {:>8.1} ms",
            e.name, e.calls, e.ms
        )));
    }
    // Wrapped, so a long "unavailable: … make one with …" message is readable in full.
    f.render_widget(
        Paragraph::new(lines)
            .block(block)
            .wrap(Wrap { trim: false }),
        area,
    );
}

/// The controller's details: iterations, solves, accepted/rejected, the last change of D, its
/// status, and for QP the trust radius; for the learned-model controllers which model is in
/// use, or why none is and how to make one.
fn controller_lines(app: &App, ms: Option<f64>) -> Vec<Line<'static>> {
    let y = Style::new().fg(Color::Yellow);
    let c = app.controller;
    let name = if c == Controller::Qp {
        "QP".to_string()
    } else {
        c.name().to_string()
    };
    let ms = ms.map(|m| format!("{m:.0} ms  ")).unwrap_or_default();
    let mut v = vec![Line::styled(
        if c == Controller::Qp {
            format!(
                "{name} it {}  trust {:.3}  {ms}{}",
                app.qp_iterations, app.qp_trust, app.qp_status
            )
        } else {
            format!("{name} it {}  {ms}{}", app.qp_iterations, app.qp_status)
        },
        y,
    )];
    if c == Controller::Formants {
        v.extend(formant_lines(app));
    } else if app.qp_iterations > 0 {
        let dd = app
            .ctl_last
            .map(|(b, a)| format!("  D {b:.3} → {a:.3} cm"))
            .unwrap_or_default();
        v.push(Line::styled(
            format!(
                "  solves {}  accepted {}  rejected {}{dd}  stop < {QP_THRESHOLD} cm",
                app.ctl_solves, app.ctl_accepted, app.ctl_rejected
            ),
            y,
        ));
    }
    if c == Controller::Qp && app.qp_iterations == 0 {
        v.push(Line::styled(
            "  per iteration: 18 probe solves (sensitivities) + 1 candidate",
            y,
        ));
    }
    if c.needs_model() {
        match app.model_missing(c) {
            Some(why) => v.push(Line::styled(
                format!("  unavailable: {why}"),
                Style::new().fg(Color::Red),
            )),
            None => {
                if let Ok(p) = &app.models.posture {
                    v.push(Line::styled(format!("  posture model {p}"), y));
                }
                if let (Ok(n), Controller::Feedforward | Controller::Integrated) =
                    (&app.models.network, c)
                {
                    v.push(Line::styled(format!("  network {n}"), y));
                }
            }
        }
    }
    v
}

/// The auditory loop's details: iterations, solves, accepted / rejected, the target, the
/// accepted formants and their error, the lip tube and the stop rule.
fn formant_lines(app: &App) -> Vec<Line<'static>> {
    let y = Style::new().fg(Color::Yellow);
    let tol = crate::acoustics::auditory::TOLERANCE_PCT;
    let mut v = Vec::new();
    let hz = |f: &[f64]| {
        f.iter()
            .map(|x| format!("{x:.0}"))
            .collect::<Vec<_>>()
            .join(",")
    };
    match (&app.formant_target, &app.formant) {
        (None, _) => v.push(Line::styled(
            "  no formant target: f picks a vowel mean, F types F1,F2",
            y,
        )),
        (Some(c), None) => v.push(Line::styled(
            format!(
                "  target {} ({} Hz); space: first guess reached from rest",
                c.label,
                hz(&c.target.hz)
            ),
            y,
        )),
        (Some(c), Some(fs)) => {
            let n = fs.target_hz.len();
            let errs: Vec<String> = fs.error_pct.iter().map(|e| format!("{e:+.1} %")).collect();
            v.push(Line::styled(
                format!(
                    "  {} → {} Hz  err {}",
                    hz(&c.target.hz),
                    hz(&fs.formants_hz[..n]),
                    errs.join(" ")
                ),
                y,
            ));
            v.push(Line::styled(
                format!(
                    "  solves {}  acc {}  rej {}  lips {:.2} cm² × {:.2} cm",
                    app.ctl_solves,
                    app.ctl_accepted,
                    app.ctl_rejected,
                    fs.lips.area_cm2,
                    fs.lips.length_cm
                ),
                y,
            ));
            v.push(Line::styled(
                format!(
                    "  stop: {} (tol {tol} % per formant)",
                    fs.stop.as_deref().unwrap_or("not yet")
                ),
                y,
            ));
        }
    }
    v.push(Line::styled(format!("  {}", vowel_space_line(app)), y));
    v
}

/// Where the F1–F2 panel's hull and the loop's table come from, and how far the background
/// sample is.
pub fn vowel_space_line(app: &App) -> String {
    let vs = &app.vowel_space;
    let table = if vs.table_ready {
        "table ready"
    } else {
        "table pending (the first step waits for it)"
    };
    match vs.progress {
        Some((d, n)) if d < n => format!(
            "vowel space: {}, {d}/{n} postures, {} tracts; {table}",
            vs.source, vs.tracts
        ),
        _ => format!("vowel space: {} ({} tracts); {table}", vs.source, vs.tracts),
    }
}
