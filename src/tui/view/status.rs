//! Panel 5: one status line — mode, run state, perturbation, errors and the key hints.
use crate::tui::app::{App, Controller};
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;
use ratatui::Frame;

pub fn render(f: &mut Frame, area: Rect, app: &App) {
    let state = if !app.ready() {
        "loading".to_string()
    } else if app.running {
        "running".to_string()
    } else {
        "paused".to_string()
    };
    let mut spans = vec![
        Span::styled(
            format!(
                " {} | {} | {} ",
                app.mode.name(),
                if app.controller == Controller::Qp {
                    "QP"
                } else {
                    "manual"
                },
                state
            ),
            Style::new().fg(Color::Black).bg(Color::Cyan),
        ),
        Span::raw(if app.perturbed { " jaw −5 N " } else { "" }),
        Span::raw(if app.acoustics { " acoustics " } else { "" }),
    ];
    if let Some(e) = &app.error {
        spans.push(Span::styled(
            format!(" error: {e} "),
            Style::new().fg(Color::White).bg(Color::Red),
        ));
    }
    spans.push(Span::raw(
        " space step  r run  ←→ unit  +− act  d mode  t target  c ctrl  a acoust  ? help  q quit",
    ));
    f.render_widget(Paragraph::new(Line::from(spans)), area);
}
