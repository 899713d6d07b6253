//! Panel 5: one status line — mode, run state, perturbation, errors and the key hints.
use crate::tui::app::{App, Controller, PromptKind};
use crate::tui::keys::{HINTS, SPEAK_HINTS};
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;
use ratatui::Frame;

/// Draw the status line: mode, controller, running or paused, errors, the prompt.
pub fn render(f: &mut Frame, area: Rect, app: &App) {
    let state = if !app.ready() {
        "loading".to_string()
    } else if app.running {
        "running".to_string()
    } else {
        "paused".to_string()
    };
    let what = match app.speak {
        Some(_) => "speak".to_string(),
        None => format!(
            "{} | {}",
            app.mode.name(),
            match app.controller {
                Controller::Qp => "QP",
                c => c.name(),
            }
        ),
    };
    let mut spans = vec![
        Span::styled(
            format!(" {what} | {state} "),
            Style::new().fg(Color::Black).bg(Color::Cyan),
        ),
        Span::raw(if app.perturbed { " jaw −5 N " } else { "" }),
        Span::raw(if app.acoustics { " acoustics " } else { "" }),
        Span::styled(
            if app.recording.is_some() {
                " ● rec "
            } else {
                ""
            },
            Style::new().fg(Color::White).bg(Color::Red),
        ),
    ];
    if let Some(buf) = &app.prompt {
        spans.push(Span::styled(
            match app.prompt_kind {
                PromptKind::TargetFile => {
                    format!(" target file: {buf}▏ (Enter loads, Esc cancels) ")
                }
                PromptKind::Formants => format!(
                    " formant target F1,F2[,F3] Hz or vowel: {buf}▏ (Enter sets, Esc cancels) "
                ),
                PromptKind::Utterance => {
                    format!(" utterance (a i u e o k g t d): {buf}▏ (Enter says it, Esc cancels) ")
                }
            },
            Style::new().fg(Color::Black).bg(Color::Yellow),
        ));
        f.render_widget(Paragraph::new(Line::from(spans)), area);
        return;
    }
    if let Some(e) = &app.error {
        spans.push(Span::styled(
            format!(" error: {e} "),
            Style::new().fg(Color::White).bg(Color::Red),
        ));
    }
    if let Some(w) = wav_written(app) {
        spans.push(Span::styled(
            format!(" wrote {w} "),
            Style::new().fg(Color::Black).bg(Color::Green),
        ));
    }
    spans.push(Span::raw(if app.speak.is_some() {
        SPEAK_HINTS
    } else {
        HINTS
    }));
    f.render_widget(Paragraph::new(Line::from(spans)), area);
}

/// The WAV speak mode last wrote, if any.
fn wav_written(app: &App) -> Option<&str> {
    app.speak.as_ref()?.frame.as_ref()?.wav.as_deref()
}
