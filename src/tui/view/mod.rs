//! Drawing: layout, the panels (the F1–F2 plane below the midsagittal view when shown), the help overlay and the too-small message. Views only
//! read the `App`; they never touch the engine.
pub mod acoustics;
pub mod bars;
pub mod distance;
pub mod help;
pub mod midsagittal;
pub mod plane;
pub mod speak;
pub mod stats;
pub mod status;

use super::app::{App, Controller};
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::widgets::{Paragraph, Wrap};
use ratatui::Frame;

/// Smallest terminal width the layout fits in.
pub const MIN_W: u16 = 80;
/// Smallest terminal height the layout fits in.
pub const MIN_H: u16 = 24;

/// Draw every panel of `app` (or the too-small message).
pub fn draw(f: &mut Frame, app: &App) {
    let area = f.area();
    if area.width < MIN_W || area.height < MIN_H {
        let msg = format!(
            "Terminal too small: {}x{}, glossa tui needs at least {MIN_W}x{MIN_H}. \
             Enlarge the window (q quits).",
            area.width, area.height
        );
        f.render_widget(Paragraph::new(msg).wrap(Wrap { trim: true }), area);
        return;
    }
    let [main, bars_area, status_area] = Layout::vertical([
        Constraint::Min(10),
        Constraint::Length(8),
        Constraint::Length(1),
    ])
    .areas(area);
    let [left, right] =
        Layout::horizontal([Constraint::Percentage(55), Constraint::Percentage(45)]).areas(main);
    // The auditory loop's details take four more lines.
    let stats_rows = if app.controller == Controller::Formants {
        14
    } else {
        12
    };
    if app.speak.is_some() {
        speak::render(f, right, app);
    } else if app.acoustics {
        let [stats_area, dist_area, ac_area] = Layout::vertical([
            Constraint::Min(5),
            Constraint::Min(5),
            Constraint::Length(10),
        ])
        .areas(right);
        stats::render(f, stats_area, app);
        distance::render(f, dist_area, app);
        acoustics::render(f, ac_area, app);
    } else {
        let [stats_area, dist_area] =
            Layout::vertical([Constraint::Length(stats_rows), Constraint::Min(5)]).areas(right);
        stats::render(f, stats_area, app);
        distance::render(f, dist_area, app);
    }
    if app.show_plane {
        let [mid, plane_area] =
            Layout::vertical([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(left);
        midsagittal::render(f, mid, app);
        plane::render(f, plane_area, app);
    } else {
        midsagittal::render(f, left, app);
    }
    bars::render(f, bars_area, app);
    status::render(f, status_area, app);
    if app.show_help {
        let h = super::keys::HELP.len() as u16 + 5;
        help::render(f, centered(area, 80, h), app);
    }
}

/// A w×h rectangle centred in `r` (clipped to it).
pub fn centered(r: Rect, w: u16, h: u16) -> Rect {
    let w = w.min(r.width);
    let h = h.min(r.height);
    Rect::new(r.x + (r.width - w) / 2, r.y + (r.height - h) / 2, w, h)
}
