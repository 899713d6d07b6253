//! Panel 1: the midsagittal view — vocal-tract walls, the rotated jaw, the rest tongue (dotted),
//! the current tongue through the 11 posture points, the incisor, and the target when set (under the formant
//! controller, the auditory loop's articulatory target).
use crate::tui::app::App;
use ratatui::layout::Rect;
use ratatui::style::Color;
use ratatui::symbols::Marker;
use ratatui::widgets::canvas::{Canvas, Context, Line, Points};
use ratatui::widgets::{Block, Paragraph};
use ratatui::Frame;

/// Jaw outline point rotated by θ about the hinge, the engine's convention (+θ opens).
pub fn rotate(p: [f64; 2], hinge: [f64; 2], theta: f64) -> [f64; 2] {
    let (s, c) = theta.sin_cos();
    let (rx, ry) = (p[0] - hinge[0], p[1] - hinge[1]);
    [hinge[0] + c * rx + s * ry, hinge[1] - s * rx + c * ry]
}

fn polyline(ctx: &mut Context, pts: &[[f64; 2]], color: Color) {
    for w in pts.windows(2) {
        ctx.draw(&Line::new(w[0][0], w[0][1], w[1][0], w[1][1], color));
    }
}

/// Draw the midsagittal view: walls, jaw, rest and current tongue, posture and target points.
pub fn render(f: &mut Frame, area: Rect, app: &App) {
    let block = Block::bordered().title(" midsagittal (cm) ");
    let (Some(scene), Some(last)) = (app.scene.as_ref(), app.last.as_ref()) else {
        f.render_widget(
            Paragraph::new("building the model and the gesture targets…").block(block),
            area,
        );
        return;
    };
    let theta = last.snapshot.jaw_angle_deg.to_radians();
    let jaw: Vec<[f64; 2]> = scene
        .jaw
        .iter()
        .map(|&p| rotate(p, scene.hinge, theta))
        .collect();
    let all = scene
        .roof
        .iter()
        .chain(&scene.pharynx)
        .chain(&scene.larynx)
        .chain(&jaw)
        .chain(&scene.rest_tongue);
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in all {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y0 = y0.min(p[1]);
        y1 = y1.max(p[1]);
    }
    let pad = 0.5;
    let posture = last.snapshot.posture_cm.0;
    let tongue: Vec<[f64; 2]> = posture[..11].to_vec();
    let rest: Vec<(f64, f64)> = scene.rest_tongue.iter().map(|p| (p[0], p[1])).collect();
    let pts: Vec<(f64, f64)> = posture.iter().map(|p| (p[0], p[1])).collect();
    let target: Option<Vec<(f64, f64)>> = app
        .target_ref()
        .map(|t| t.0.iter().map(|p| (p[0], p[1])).collect());
    let canvas = Canvas::default()
        .block(block)
        .marker(Marker::Braille)
        .x_bounds([x0 - pad, x1 + pad])
        .y_bounds([y0 - pad, y1 + pad])
        .paint(move |ctx| {
            polyline(ctx, &scene.roof, Color::Gray);
            polyline(ctx, &scene.pharynx, Color::Gray);
            polyline(ctx, &scene.larynx, Color::Gray);
            polyline(ctx, &jaw, Color::Yellow);
            ctx.draw(&Points::new(&rest, Color::DarkGray));
            ctx.layer();
            polyline(ctx, &tongue, Color::LightRed);
            ctx.layer();
            ctx.draw(&Points::new(&pts, Color::White));
            if let Some(t) = &target {
                ctx.draw(&Points::new(t, Color::Green));
            }
        });
    f.render_widget(canvas, area);
}
