//! Thesis §5.2–5.3 (Fig. 5.8–5.10): the feedforward network (H = 20, 70/30 split) trained on the
//! corpus, evaluated on the held-out 30 %: feedforward alone, integrated control with the
//! thresholds 0.25 and 0.16 cm, and the feedback loop from rest on a subset.
use super::plot::{grid_svg, Kind, Layout, Panel, Series, COLOURS, GREY};
use super::{figure, num, table, Context, Section};
use crate::cli::learn::{corpus_pairs, learn};
use crate::cli::reach::reach_simulator;
use crate::control::feedback::{self, FeedbackOptions};
use crate::control::integrated::{self, rest_state, Summary};
use crate::control::network::TrainOptions;
use crate::control::ReachOptions;
use crate::error::Result;
use crate::muscle::units::N_UNITS;
use std::time::Instant;

const BIN_CM: f64 = 0.02;

/// Histogram counts (bin lower edges) and the cumulative fraction at each upper edge.
/// Points of a plotted series.
type Points = Vec<(f64, f64)>;

fn histogram(d: &[f64], bins: usize) -> (Points, Points) {
    let mut counts = vec![0usize; bins];
    for &x in d {
        counts[((x / BIN_CM).floor().max(0.0) as usize).min(bins - 1)] += 1;
    }
    let mut acc = 0;
    let mut cum = vec![(0.0, 0.0)];
    let mut bars = Vec::new();
    for (b, &c) in counts.iter().enumerate() {
        acc += c;
        bars.push((b as f64 * BIN_CM, c as f64));
        cum.push(((b + 1) as f64 * BIN_CM, acc as f64 / d.len().max(1) as f64));
    }
    (bars, cum)
}

fn distribution_svg(path: &std::path::Path, title: &str, series: &[(&str, &[f64])]) -> Result<()> {
    let max = series
        .iter()
        .flat_map(|s| s.1.iter().copied())
        .fold(0.3, f64::max);
    let bins = ((max / BIN_CM).ceil() as usize).max(1);
    let w = BIN_CM / series.len() as f64;
    let mut counts = Panel {
        title: "occurrences".into(),
        ..Default::default()
    };
    let mut cumulative = Panel {
        title: "cumulative fraction".into(),
        ..Default::default()
    };
    for (k, (name, d)) in series.iter().enumerate() {
        let colour = if k == 0 { GREY } else { COLOURS[1 + k] };
        let (bars, cum) = histogram(d, bins);
        let shifted = bars
            .into_iter()
            .map(|(x, c)| (x + k as f64 * w, c))
            .collect();
        counts
            .series
            .push(Series::new(name, shifted, Kind::Bars(w), colour));
        cumulative
            .series
            .push(Series::new(name, cum, Kind::Line, colour));
    }
    let layout = Layout {
        title,
        x_label: "D between target and reached posture (cm)",
        y_label: "",
        cols: 2,
        shared_range: false,
        panel_px: (480, 360),
    };
    grid_svg(path, &layout, &[counts, cumulative])
}

/// Fig. 5.8–5.10: open-set distributions of feedforward and integrated control.
pub fn open_set(ctx: &mut Context) -> Result<Section> {
    let quick = ctx.opts.quick;
    let seed = ctx.opts.seed;
    let pm = ctx.model()?.clone();
    let recs = ctx.records()?.to_vec();
    let pairs = corpus_pairs(&recs, &pm);
    let base = TrainOptions {
        max_epochs: if quick { 400 } else { 2000 },
        ..Default::default()
    };
    let (trained, test) = learn(&pairs, &[], &[20], &base, seed)?;
    let net = &trained[0].net;
    let mut sim = reach_simulator([true; N_UNITS], None)?;
    let rest_q = rest_state(&mut sim)?;
    let rest_p = sim.posture();
    let targets: Vec<_> = test
        .iter()
        .map(|p| {
            let r = recs
                .iter()
                .find(|r| Some(r.index) == p.index)
                .expect("test pair from the corpus");
            r.posture()
        })
        .collect();
    let fb = |th: f64| FeedbackOptions {
        reach: ReachOptions {
            threshold: th,
            max_iterations: 300,
            enabled: [true; N_UNITS],
        },
        ..Default::default()
    };
    let mut ff = (Vec::new(), Vec::new());
    let mut runs = Vec::new();
    for th in [0.25, 0.16] {
        let (mut d, mut ms, mut refined) = (Vec::new(), Vec::new(), 0usize);
        for t in &targets {
            let o = integrated::reach(&mut sim, &rest_q, &pm, net, t, th, &fb(th))?;
            if th == 0.25 {
                ff.0.push(o.feedforward_cm);
                ff.1.push(o.feedforward_ms);
            }
            d.push(o.distance_cm);
            ms.push(o.ms);
            refined += o.refined as usize;
        }
        runs.push((th, d, ms, refined));
    }
    let n_fb = if quick { 5 } else { 40 }.min(targets.len());
    let (mut fb_d, mut fb_ms) = (Vec::new(), Vec::new());
    for t in targets.iter().take(n_fb) {
        let t0 = Instant::now();
        sim.set_q(&rest_q);
        let r = feedback::reach(&mut sim, &pm, t, &[0.0; N_UNITS], &fb(0.16))?;
        fb_ms.push(t0.elapsed().as_secs_f64() * 1e3);
        fb_d.push(r.distance_cm);
    }
    let rest_d: Vec<f64> = targets.iter().map(|t| rest_p.distance(t)).collect();
    let pc = |x: f64| format!("{} %", num(100.0 * x, 1));
    let row = |name: &str, s: &Summary, thesis: &str| {
        vec![
            name.to_string(),
            pc(s.within_0_25),
            pc(s.within_0_16),
            num(s.mean_cm, 4),
            num(s.ms_per_target, 1),
            thesis.to_string(),
        ]
    };
    let n = targets.len() as f64;
    let s_ff = Summary::of(&ff.0, &ff.1);
    let s25 = Summary::of(&runs[0].1, &runs[0].2);
    let s16 = Summary::of(&runs[1].1, &runs[1].2);
    let rows = vec![
        row("rest posture (no control)", &Summary::of(&rest_d, &[]), "–"),
        row("feedforward", &s_ff, "88.9 % within 0.25"),
        row(
            &format!(
                "integrated, TH 0.25 ({} refined = {})",
                runs[0].3,
                pc(runs[0].3 as f64 / n)
            ),
            &s25,
            "99.8 % within 0.25; 11.1 % refined",
        ),
        row(
            &format!(
                "integrated, TH 0.16 ({} refined = {})",
                runs[1].3,
                pc(runs[1].3 as f64 / n)
            ),
            &s16,
            "36.4 % refined",
        ),
        row(
            &format!("feedback from rest, TH 0.16 (first {n_fb})"),
            &Summary::of(&fb_d, &fb_ms),
            "–",
        ),
    ];
    let out = &ctx.opts.out;
    distribution_svg(
        &out.join("fig5_8.svg"),
        "Fig. 5.8: feedforward on the open set",
        &[("feedforward", &ff.0)],
    )?;
    distribution_svg(
        &out.join("fig5_9.svg"),
        "Fig. 5.9: feedforward vs integrated, TH 0.25 cm",
        &[("feedforward", &ff.0), ("integrated TH 0.25", &runs[0].1)],
    )?;
    distribution_svg(
        &out.join("fig5_10.svg"),
        "Fig. 5.10: feedforward vs integrated, TH 0.16 cm",
        &[("feedforward", &ff.0), ("integrated TH 0.16", &runs[1].1)],
    )?;
    let mut md = format!(
        "Network 6 → 20 (tanh) → 18 trained on {} corpus pairs (70 %, seed {seed}; Adam, early stopping), test activation RMS **{}** (thesis 0.003); the {} held-out postures are the open set (thesis: 2580). Each target: predict, simulate from rest, D (Eq. 4.5); integrated control runs the feedback loop from the prediction where D > TH.\n\n",
        pairs.len() - test.len(),
        num(trained[0].test_rms, 4),
        targets.len()
    );
    md += &table(
        &[
            "control",
            "≤ 0.25 cm",
            "≤ 0.16 cm",
            "mean D (cm)",
            "ms/target",
            "thesis",
        ],
        &rows,
    );
    md += "\n";
    md += &figure("fig5_8.svg", "Fig. 5.8: feedforward distribution");
    md += &figure("fig5_9.svg", "Fig. 5.9: integrated, TH 0.25");
    md += &figure("fig5_10.svg", "Fig. 5.10: integrated, TH 0.16");
    md += "\nDifference: our open set is easier (most corpus postures lie close to rest, see the first row), so our fractions are higher than the thesis's and the mean D is the informative number; the activation error is higher because many of our sparse random patterns give nearly the same posture and the network learns their mean (docs/design/control.md).\n";
    let numbers = vec![
        ("test_rms".into(), trained[0].test_rms),
        ("feedforward_within_0_25".into(), s_ff.within_0_25),
        ("feedforward_mean_cm".into(), s_ff.mean_cm),
        ("integrated_0_25_within_0_25".into(), s25.within_0_25),
        ("integrated_0_16_within_0_16".into(), s16.within_0_16),
    ];
    Ok(Section {
        id: String::new(),
        title: String::new(),
        markdown: md,
        figures: vec![
            "fig5_8.svg".into(),
            "fig5_9.svg".into(),
            "fig5_10.svg".into(),
        ],
        numbers,
    })
}
