//! Panel 7 (under the formant controller, or with `v`): the F1–F2 plane the conventional way
//! round — F2 decreasing to the right, F1 increasing downward — with the reachable hull, the
//! published vowel means, the auditory loop's accepted path, the current state's point (●) and
//! the formant target (×).
use crate::tui::app::{App, Controller};
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line as TextLine, Span};
use ratatui::widgets::canvas::{Canvas, Line, Points};
use ratatui::widgets::Block;
use ratatui::Frame;

/// The plane shown at least: F1 (Hz, top to bottom) and F2 (Hz, right to left).
pub const F1_RANGE: (f64, f64) = (150.0, 1000.0);
/// The F2 range shown at least (Hz).
pub const F2_RANGE: (f64, f64) = (500.0, 2800.0);

/// The colour of reference set `name` (the set's label colour and its legend's).
pub fn set_colour(name: &str) -> Color {
    match name {
        "japanese" => Color::Yellow,
        "peterson-barney" => Color::Cyan,
        "hillenbrand" => Color::Magenta,
        _ => Color::Blue,
    }
}

/// The legend's short name of set `name`.
fn short(name: &str) -> &str {
    match name {
        "japanese" => "JA",
        "peterson-barney" => "PB52",
        "hillenbrand" => "H95",
        n => n,
    }
}

/// The current state's (F1, F2): the auditory loop's accepted state under the formant
/// controller, else the acoustics of the last state when it is on.
pub fn current_point(app: &App) -> Option<[f64; 2]> {
    if app.controller == Controller::Formants {
        if let Some(f) = &app.formant {
            return Some([f.formants_hz[0], f.formants_hz[1]]);
        }
    }
    let a = app.last.as_ref()?.acoustics.as_ref()?.as_ref().ok()?;
    (a.formants_hz.len() >= 2 && a.formants_hz[0] > 0.0)
        .then(|| [a.formants_hz[0], a.formants_hz[1]])
}

/// The plotted ranges (Hz): [`F1_RANGE`] × [`F2_RANGE`], widened to hold the current point
/// and the target.
fn ranges(extra: &[[f64; 2]]) -> ((f64, f64), (f64, f64)) {
    let (mut f1, mut f2) = (F1_RANGE, F2_RANGE);
    for p in extra.iter().filter(|p| p[0] > 0.0 && p[1] > 0.0) {
        f1 = (f1.0.min(p[0] - 30.0), f1.1.max(p[0] + 30.0));
        f2 = (f2.0.min(p[1] - 80.0), f2.1.max(p[1] + 80.0));
    }
    (f1, f2)
}

/// Draw the F1–F2 panel.
pub fn render(f: &mut Frame, area: Rect, app: &App) {
    let now = current_point(app);
    let target = app
        .formant_target
        .as_ref()
        .map(|c| [c.target.hz[0], c.target.hz[1]]);
    let extra: Vec<[f64; 2]> = now.into_iter().chain(target).collect();
    let (f1r, f2r) = ranges(&extra);
    // The set labelled: the target's, else the thesis's Japanese means; others are dots.
    let focus = app
        .formant_target
        .as_ref()
        .and_then(|c| c.mean)
        .and_then(|k| {
            crate::tui::vowels::mean_list(&app.means)
                .get(k)
                .map(|p| p.0)
        })
        .unwrap_or(0);
    let vs = &app.vowel_space;
    let hull_note = match (vs.hull.len(), vs.progress) {
        (0, Some((d, n))) if d < n => format!("hull: sampling {d}/{n} postures"),
        (0, _) => "no hull".to_string(),
        (_, Some((d, n))) if d < n => format!("hull {} tracts, sampling {d}/{n}", vs.tracts),
        _ => format!("hull {} tracts", vs.tracts),
    };
    let fmt = |p: Option<[f64; 2]>| {
        p.map(|p| format!("{:.0},{:.0}", p[0], p[1]))
            .unwrap_or_else(|| "—".into())
    };
    let bottom = format!(
        " ● now {}  × target {}  {hull_note} ",
        fmt(now),
        fmt(target)
    );
    let mut legend: Vec<Span> = vec![Span::raw(" ")];
    for s in &app.means {
        legend.push(Span::styled(
            format!("{} ", short(&s.name)),
            Style::new().fg(set_colour(&s.name)),
        ));
    }
    let block = Block::bordered()
        .title(format!(
            " F1–F2 Hz: F2 {:.0} → {:.0}, F1 {:.0} ↓ {:.0} ",
            f2r.1, f2r.0, f1r.0, f1r.1
        ))
        .title(TextLine::from(legend).right_aligned())
        .title_bottom(bottom);
    // One text cell in plane units (the canvas places text at (x − left)·(w − 1)/range), so
    // a label sits just right of its mean's dot.
    let inner_w = area.width.saturating_sub(3).max(1) as f64;
    let cell = (f2r.1 - f2r.0) / inner_w;
    let hull: Vec<[f64; 2]> = vs.hull.clone();
    let path = app.formant_path.clone();
    let means = app.means.clone();
    let canvas = Canvas::default()
        .block(block)
        .marker(Marker::Braille)
        .x_bounds([-f2r.1, -f2r.0])
        .y_bounds([-f1r.1, -f1r.0])
        .paint(move |ctx| {
            // (F1, F2) → canvas (x = −F2, y = −F1): F2 falls to the right, F1 grows downward.
            let xy = |p: [f64; 2]| (-p[1], -p[0]);
            for k in 0..hull.len() {
                let (a, b) = (xy(hull[k]), xy(hull[(k + 1) % hull.len()]));
                ctx.draw(&Line::new(a.0, a.1, b.0, b.1, Color::DarkGray));
            }
            for (_, s) in means.iter().enumerate().filter(|(si, _)| *si != focus) {
                let pts: Vec<(f64, f64)> = s.vowels.iter().map(|v| xy([v.f1, v.f2])).collect();
                ctx.draw(&Points::new(&pts, set_colour(&s.name)));
            }
            for w in path.windows(2) {
                let (a, b) = (xy(w[0]), xy(w[1]));
                ctx.draw(&Line::new(a.0, a.1, b.0, b.1, Color::LightRed));
            }
            ctx.layer();
            if let Some(s) = means.get(focus) {
                let c = set_colour(&s.name);
                for v in &s.vowels {
                    let (x, y) = xy([v.f1, v.f2]);
                    ctx.draw(&Points::new(&[(x, y)], c));
                    ctx.print(
                        x + cell,
                        y,
                        TextLine::styled(v.label.clone(), Style::new().fg(c)),
                    );
                }
            }
            if let Some(t) = target {
                let (x, y) = xy(t);
                ctx.print(
                    x,
                    y,
                    TextLine::styled("×", Style::new().fg(Color::LightGreen)),
                );
            }
            if let Some(p) = now {
                let (x, y) = xy(p);
                ctx.print(x, y, TextLine::styled("●", Style::new().fg(Color::White)));
            }
        });
    f.render_widget(canvas, area);
}
