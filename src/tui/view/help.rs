//! The `?` overlay: the key table from `keys::HELP`, drawn over the panels.
use crate::tui::app::App;
use crate::tui::keys::HELP;
use ratatui::layout::Rect;
use ratatui::text::Line;
use ratatui::widgets::{Block, Clear, Paragraph};
use ratatui::Frame;

/// Draw the keys overlay.
pub fn render(f: &mut Frame, area: Rect, _app: &App) {
    let mut lines: Vec<Line> = HELP
        .iter()
        .map(|(k, what)| Line::raw(format!(" {k:<7} {what}")))
        .collect();
    lines.push(Line::raw(""));
    lines.push(Line::raw(
        " Targets 1-5 are demo gestures (activation patterns), 6-10 the vowels, 11 a file (T).",
    ));
    lines.push(Line::raw(
        " Formant targets: f cycles the means of data/vowels/means.toml; space = one iteration.",
    ));
    f.render_widget(Clear, area);
    f.render_widget(
        Paragraph::new(lines).block(Block::bordered().title(" keys (? closes) ")),
        area,
    );
}
