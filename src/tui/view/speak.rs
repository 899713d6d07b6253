//! Speak mode's panels (in place of the stats and distance panels): the utterance with its
//! current phoneme, time and step; the EPG of the current state on the 62-electrode Reading
//! grid; the area function as bars from glottis to lips.
use crate::acoustics::area3d::epg::{Frame as EpgFrame, COLUMNS};
use crate::tui::app::App;
use crate::tui::speak::{SpeakMode, EXAMPLES};
use crate::tui::worker::SpeechFrame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Sparkline};
use ratatui::Frame;

/// A filled (contact) and an empty electrode on the EPG grid.
pub const ON: &str = "██";
/// An electrode without contact.
pub const OFF: &str = "··";
/// Lowest top of the area bars' scale, cm² (the scale grows with a wider tract, never below
/// this, so the bars of a narrowing tract visibly fall).
pub const AREA_SCALE_CM2: f64 = 6.0;

/// Draw the three speak-mode panels in `area`.
pub fn render(f: &mut Frame, area: Rect, app: &App) {
    let Some(m) = app.speak.as_ref() else {
        return;
    };
    let [info, epg, tract] = Layout::vertical([
        Constraint::Length(6),
        Constraint::Length(10),
        Constraint::Min(4),
    ])
    .areas(area);
    render_info(f, info, m);
    let frame = m.frame.as_ref();
    render_epg(f, epg, frame.map(|s| &s.epg));
    render_area(f, tract, frame);
}

fn render_info(f: &mut Frame, area: Rect, m: &SpeakMode) {
    // The frame's utterance and rate once one is shown; the rate of the next one before.
    let said = m.frame.as_ref().map(|s| (s.utterance.as_str(), s.rate));
    let title = match said.or(m.utterance.as_deref().map(|u| (u, m.rate))) {
        Some((u, rate)) => format!(" speak \"{u}\" — {rate} syllables/s "),
        None => format!(" speak — {} syllables/s ", m.rate),
    };
    let block = Block::bordered().title(title);
    let lines = match (&m.frame, &m.utterance) {
        (Some(s), _) => frame_lines(s),
        (None, Some(_)) => vec![Line::raw(" planning…")],
        (None, None) => example_lines(),
    };
    f.render_widget(Paragraph::new(lines).block(block), area);
}

fn example_lines() -> Vec<Line<'static>> {
    let picks: Vec<String> = EXAMPLES
        .iter()
        .enumerate()
        .map(|(i, u)| format!("{}  {u}", i + 1))
        .collect();
    vec![
        Line::raw(" e: type an utterance, or pick one:"),
        Line::raw(format!("  {}   {}", picks[0], picks[1])),
        Line::raw(format!("  {}   {}", picks[2], picks[3])),
    ]
}

fn frame_lines(s: &SpeechFrame) -> Vec<Line<'static>> {
    let phoneme = match &s.phoneme {
        Some((p, [a, b])) => format!(" phoneme /{p}/ ({a:.3}–{b:.3} s)"),
        None => " rest (no command)".to_string(),
    };
    let status = match (&s.report, &s.wav) {
        (None, _) => " space: one 5 ms step, r: run".to_string(),
        (Some(_), Some(w)) => format!(" finished; wrote {w}"),
        (Some(_), None) => format!(" finished ({} samples); w writes the WAV", s.samples),
    };
    let mut v = vec![
        Line::raw(format!(
            " t {:.3} / {:.3} s   step {}/{}",
            s.t_s, s.duration_s, s.step, s.steps
        )),
        Line::raw(phoneme),
        Line::styled(status, Style::new().fg(Color::Yellow)),
    ];
    if let Some(r) = &s.report {
        let heard: Vec<String> = r
            .segments
            .iter()
            .map(|g| match (&g.vowel, &g.closure) {
                (Some(v), _) => format!("/{}/→{}", g.phoneme, v.heard_as),
                (_, Some(c)) => {
                    format!(
                        "/{}/ {}",
                        g.phoneme,
                        if c.sealed { "sealed" } else { "open" }
                    )
                }
                _ => format!("/{}/", g.phoneme),
            })
            .collect();
        v.push(Line::raw(format!(" {}", heard.join("  "))));
    }
    v
}

/// The EPG grid: row 1 (front, 6 electrodes) on top, row 8 at the back; filled cells touch.
fn render_epg(f: &mut Frame, area: Rect, epg: Option<&EpgFrame>) {
    let title = match epg {
        Some(e) => format!(" EPG (Reading, 62) — {} in contact ", e.count()),
        None => " EPG (Reading, 62) ".to_string(),
    };
    let block = Block::bordered().title(title);
    let Some(e) = epg else {
        f.render_widget(Paragraph::new("").block(block), area);
        return;
    };
    let lines: Vec<Line> = e
        .rows
        .iter()
        .enumerate()
        .map(|(i, row)| epg_row(i + 1, row))
        .collect();
    f.render_widget(Paragraph::new(lines).block(block), area);
}

fn epg_row(n: usize, row: &[bool]) -> Line<'static> {
    let mut spans = vec![Span::raw(format!(" {n} "))];
    // Row 1 has columns 2–7 only: indent it by one cell.
    for _ in row.len()..COLUMNS {
        spans.push(Span::raw("   "));
    }
    for &on in row {
        spans.push(if on {
            Span::styled(ON, Style::new().fg(Color::Red))
        } else {
            Span::styled(OFF, Style::new().fg(Color::DarkGray))
        });
        spans.push(Span::raw(" "));
    }
    Line::from(spans)
}

/// The area function as one bar per column, glottis (left) to lips (right).
fn render_area(f: &mut Frame, area: Rect, s: Option<&SpeechFrame>) {
    let Some(s) = s.filter(|s| !s.area.is_empty()) else {
        f.render_widget(Block::bordered().title(" area function "), area);
        return;
    };
    let title = match &s.narrowest {
        Some(c) => format!(
            " area, min {:.2} cm² {}, {:.1} cm ",
            c.min_area_cm2,
            serde_json::to_value(c.place)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default(),
            c.at_cm
        ),
        None => " area function ".to_string(),
    };
    let amax = s.area.iter().map(|p| p[1]).fold(AREA_SCALE_CM2, f64::max);
    let width = area.width.saturating_sub(2).max(1) as usize;
    let bars = area_columns(&s.area, width);
    let block = Block::bordered()
        .title(title)
        .title_bottom(format!(" glottis → lips, 0–{amax:.1} cm² "));
    let data: Vec<u64> = bars.iter().map(|a| (a * 100.0).round() as u64).collect();
    let spark = Sparkline::default()
        .block(block)
        .data(&data)
        .max((amax * 100.0).round() as u64)
        .style(Style::new().fg(Color::Magenta));
    f.render_widget(spark, area);
}

/// The area (cm²) under each of `n` equal columns from glottis to lips: the section whose
/// centre is nearest the column's centre.
pub fn area_columns(profile: &[[f64; 2]], n: usize) -> Vec<f64> {
    let (Some(first), Some(last)) = (profile.first(), profile.last()) else {
        return vec![];
    };
    let (x0, x1) = (first[0], last[0]);
    (0..n)
        .map(|j| {
            let x = x0 + (x1 - x0) * (j as f64 + 0.5) / n as f64;
            let i = profile.partition_point(|p| p[0] < x).min(profile.len() - 1);
            let nearer = if i > 0 && (x - profile[i - 1][0]) < (profile[i][0] - x) {
                i - 1
            } else {
                i
            };
            profile[nearer][1]
        })
        .collect()
}
