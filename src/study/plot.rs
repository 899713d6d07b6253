//! Pareto plot (error vs wall time, log–log) of the accuracy study, as SVG.
use super::accuracy::Row;
use crate::error::{GlossaError, Result};
use plotters::prelude::*;
use std::path::Path;

const COLOURS: [RGBColor; 7] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

/// Errors below this are drawn at it (a log axis has no zero).
pub const FLOOR_CM: f64 = 1e-6;

pub fn pareto_svg(rows: &[Row], path: &Path) -> Result<()> {
    let err = |e: Box<dyn std::error::Error>| {
        GlossaError::Invalid(format!("{}: plot: {e}", path.display()))
    };
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(Box::new(e)))?;
    let (tmin, tmax) = rows.iter().fold((f64::INFINITY, 0.0f64), |(a, b), r| {
        (a.min(r.ms.max(1e-4)), b.max(r.ms))
    });
    let emax = rows.iter().fold(FLOOR_CM * 10.0, |m, r| m.max(r.error_cm));
    let mut chart = ChartBuilder::on(&root)
        .caption("glossa: what accuracy costs in time", ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(
            (tmin * 0.5..tmax * 2.0).log_scale(),
            (FLOOR_CM * 0.5..emax * 2.0).log_scale(),
        )
        .map_err(|e| err(Box::new(e)))?;
    chart
        .configure_mesh()
        .x_desc("wall time per solve (ms)")
        .y_desc("posture error D vs reference (cm)")
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(|e| err(Box::new(e)))?;
    let mut sweeps: Vec<&str> = rows.iter().map(|r| r.sweep).collect();
    sweeps.dedup();
    for (i, sweep) in sweeps.iter().enumerate() {
        let c = COLOURS[i % COLOURS.len()];
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.sweep == *sweep)
            .map(|r| (r.ms.max(1e-4), r.error_cm.max(FLOOR_CM)))
            .collect();
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 5, c.filled())))
            .map_err(|e| err(Box::new(e)))?
            .label(*sweep)
            .legend(move |(x, y)| Circle::new((x, y), 5, c.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperMiddle)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(Box::new(e)))?;
    root.present().map_err(|e| err(Box::new(e)))?;
    Ok(())
}
