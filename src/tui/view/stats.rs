//! Panel 4: solver statistics — mode, simulated time, Newton iterations, residual, wall times,
//! the active effects with calls and ms, and the UI's own frame time.
use crate::tui::app::{App, Controller};
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::text::Line;
use ratatui::widgets::{Block, Paragraph};
use ratatui::Frame;

fn ms(v: Option<f64>) -> String {
    v.map(|v| format!("{v:.1} ms"))
        .unwrap_or_else(|| "—".into())
}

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
    if app.controller == Controller::Qp {
        let ms =
            u.qp.map(|_| format!("{:.0} ms  ", u.wall_ms))
                .unwrap_or_default();
        lines.push(Line::styled(
            format!(
                "QP it {}  trust {:.3}  {ms}{}",
                app.qp_iterations, app.qp_trust, app.qp_status
            ),
            Style::new().fg(Color::Yellow),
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
    f.render_widget(Paragraph::new(lines).block(block), area);
}
