//! Panel 3: the distance D (Eq. 4.5) from the current posture to the target gesture, per step;
//! under the formant controller the formant error per auditory iteration, with D to the loop's
//! articulatory target beside it.
use crate::tui::app::App;
use crate::tui::app::Controller;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::symbols::Marker;
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType, Paragraph};
use ratatui::Frame;

/// Draw the distance to the target and its curve.
pub fn render(f: &mut Frame, area: Rect, app: &App) {
    if app.controller == Controller::Formants {
        render_formants(f, area, app);
        return;
    }
    let Some(ti) = app.target else {
        let block = Block::bordered().title(" distance to target ");
        f.render_widget(
            Paragraph::new("no target — press t to cycle the demo gestures\n(gestures, not the thesis's vowel targets), then the vowels /a i u e o/")
                .block(block),
            area,
        );
        return;
    };
    let d = app.distance().unwrap_or(f64::NAN);
    let title = format!(
        " D to target {}/{} {}: {:.3} cm ",
        ti + 1,
        app.targets.len(),
        app.target_label(ti),
        d
    );
    let xlabel = match app.controller {
        Controller::Manual => "step",
        Controller::Qp => "QP iteration",
        _ => "controller iteration",
    };
    let h = &app.history;
    let xmin = h.first().map(|p| p.0).unwrap_or(0.0);
    let xmax = h.last().map(|p| p.0).unwrap_or(1.0).max(xmin + 1.0);
    let ymax = h.iter().map(|p| p.1).fold(0.0, f64::max).max(0.01) * 1.1;
    let ds = Dataset::default()
        .marker(Marker::Braille)
        .graph_type(GraphType::Line)
        .style(Style::new().fg(Color::Green))
        .data(h);
    let chart = Chart::new(vec![ds])
        .block(Block::bordered().title(title))
        .x_axis(
            Axis::default()
                .title(xlabel)
                .bounds([xmin, xmax])
                .labels([format!("{xmin:.0}"), format!("{xmax:.0}")]),
        )
        .y_axis(
            Axis::default()
                .title("cm")
                .bounds([0.0, ymax])
                .labels(["0".to_string(), format!("{ymax:.2}")]),
        );
    f.render_widget(chart, area);
}

/// The formant error (each given formant, %) beside D, and the curve of the largest |error|
/// per auditory iteration with the tolerance line.
fn render_formants(f: &mut Frame, area: Rect, app: &App) {
    let Some(c) = app.formant_target.as_ref() else {
        let block = Block::bordered().title(" formant error ");
        f.render_widget(
            Paragraph::new(
                "no formant target — press f for a published vowel mean (F1, F2)\nor F to type F1,F2[,F3] in Hz",
            )
            .block(block),
            area,
        );
        return;
    };
    let d = app
        .distance()
        .map(|d| format!("{d:.3} cm"))
        .unwrap_or_else(|| "—".into());
    let errs = match app.formant.as_ref() {
        Some(fs) => fs
            .error_pct
            .iter()
            .enumerate()
            .map(|(i, e)| format!("F{} {e:+.1} %", i + 1))
            .collect::<Vec<_>>()
            .join(" "),
        None => "— (space: first guess)".into(),
    };
    let title = format!(" {}  D {d}  {errs} ", c.label);
    let tol = crate::acoustics::auditory::TOLERANCE_PCT;
    let h = &app.history;
    let xmin = h.first().map(|p| p.0).unwrap_or(0.0);
    let xmax = h.last().map(|p| p.0).unwrap_or(1.0).max(xmin + 1.0);
    let ymax = h.iter().map(|p| p.1).fold(2.0 * tol, f64::max) * 1.1;
    let tol_line = [(xmin, tol), (xmax, tol)];
    let ds = vec![
        Dataset::default()
            .marker(Marker::Braille)
            .graph_type(GraphType::Line)
            .style(Style::new().fg(Color::DarkGray))
            .data(&tol_line),
        Dataset::default()
            .marker(Marker::Braille)
            .graph_type(GraphType::Line)
            .style(Style::new().fg(Color::Green))
            .data(h),
    ];
    let chart = Chart::new(ds)
        .block(Block::bordered().title(title))
        .x_axis(
            Axis::default()
                .title("auditory iteration")
                .bounds([xmin, xmax])
                .labels([format!("{xmin:.0}"), format!("{xmax:.0}")]),
        )
        .y_axis(
            Axis::default()
                .title("max |err| %")
                .bounds([0.0, ymax])
                .labels(["0".to_string(), format!("{tol:.0}"), format!("{ymax:.0}")]),
        );
    f.render_widget(chart, area);
}
