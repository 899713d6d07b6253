//! Chapter 5 of the thesis, the vowel experiments: the feedback loop's iterations (Fig. 5.1), the
//! five vowels reached (Table 5.1, Fig. 5.2), their activation patterns (Table 5.2), formants
//! (Table 5.3), extrinsic units only (Fig. 5.4) and the 5 N jaw perturbation (Tables 5.4–5.5).
use super::context::{reach_vowel, VowelRun, VOWEL_THRESHOLD};
use super::plot::{grid_svg, posture_series, Kind, Layout, Panel, Series, COLOURS, GREY};
use super::{figure, num, table, Context, Section};
use crate::acoustics::area3d::Extractor;
use crate::acoustics::vowels::JAPANESE_MALE;
use crate::acoustics::{formants, LipTable, TractOptions};
use crate::cli::reach::reach_simulator;
use crate::control::jaw::{force_moment, release_stop, stop_moment};
use crate::control::settle;
use crate::error::Result;
use crate::model::Model;
use crate::muscle::effect::MuscleUnitEffect;
use crate::muscle::units::{EXTRINSIC, N_UNITS, UNIT_NAMES};
use nalgebra::Vector3;

const VOWELS: [&str; 5] = ["a", "i", "u", "e", "o"];
/// Thesis Table 5.1: mean distance and its standard deviation over the 12 points (cm).
const THESIS_D: [f64; 5] = [0.123, 0.145, 0.06, 0.085, 0.168];
const THESIS_SD: [f64; 5] = [0.08, 0.051, 0.036, 0.053, 0.091];
/// Thesis Table 5.2: active muscle forces (N), units in our order.
const THESIS_FORCES: [[f64; N_UNITS]; 5] = [
    [
        0.0, 1.78, 1.71, 6.51, 6.04, 0.0, 0.11, 4.16, 1.30, 2.67, 0.0, 1.76, 1.72, 1.14, 0.0, 0.0,
        9.00, 0.0,
    ],
    [
        0.62, 0.51, 3.36, 0.0, 0.0, 0.02, 0.0, 0.78, 0.0, 0.41, 0.0, 0.0, 0.52, 0.0, 0.0, 3.01,
        0.0, 14.0,
    ],
    [
        0.0, 0.0, 0.0, 0.0, 3.12, 0.0, 0.09, 0.0, 0.0, 0.0, 0.67, 0.0, 0.87, 0.0, 0.0, 0.0, 0.0,
        3.0,
    ],
    [
        0.0, 0.0, 1.79, 0.0, 0.0, 0.0, 0.0, 0.76, 0.0, 0.0, 0.0, 0.0, 0.82, 0.0, 0.0, 0.0, 0.0, 0.0,
    ],
    [
        0.0, 0.48, 0.0, 5.13, 10.0, 0.0, 0.07, 0.0, 0.0, 0.0, 0.0, 0.0, 1.68, 1.50, 0.0, 0.0, 0.0,
        0.0,
    ],
];
/// Thesis Table 5.3 (Hz), a i u e o: the thesis's synthesis (the observed means are
/// `acoustics::vowels::JAPANESE_MALE`).
const THESIS_SYNTH: [[f64; 3]; 5] = [
    [687.0, 1037.0, 2252.0],
    [327.0, 2109.0, 2506.0],
    [400.0, 1032.0, 2173.0],
    [564.0, 1586.0, 2412.0],
    [572.0, 823.0, 2443.0],
];

/// F_max of every unit (N): activation × F_max is the active force at rest length, the unit of
/// the thesis's Tables 5.2 and 5.5.
pub fn fmax_all() -> Result<[f64; N_UNITS]> {
    let m = Model::default_model(1)?;
    Ok(std::array::from_fn(|u| {
        MuscleUnitEffect::new(u, UNIT_NAMES[u], m.units[u].clone(), &m.points.rest).total_fmax()
    }))
}

/// Standard deviation of the 12 point distances (Table 5.1's second row).
fn point_sd(r: &VowelRun) -> f64 {
    let d: Vec<f64> = (0..12)
        .map(|i| {
            ((r.posture.0[i][0] - r.target.0[i][0]).powi(2)
                + (r.posture.0[i][1] - r.target.0[i][1]).powi(2))
            .sqrt()
        })
        .collect();
    let m = d.iter().sum::<f64>() / 12.0;
    (d.iter().map(|x| (x - m).powi(2)).sum::<f64>() / 11.0).sqrt()
}

fn section(md: String, figures: &[&str], numbers: Vec<(String, f64)>) -> Section {
    Section {
        id: String::new(),
        title: String::new(),
        markdown: md,
        figures: figures.iter().map(|s| s.to_string()).collect(),
        numbers,
    }
}

/// Fig. 5.1: the feedback loop's D per iteration for each vowel.
pub fn iteration_curves(ctx: &mut Context) -> Result<Section> {
    let runs = ctx.vowels()?.to_vec();
    let mut panels = Vec::new();
    let mut rows = Vec::new();
    for r in &runs {
        let all: Vec<(f64, f64)> = r
            .history
            .iter()
            .filter(|h| h.1 >= 0.0)
            .map(|h| (h.0 as f64, h.1))
            .collect();
        let kept: Vec<(f64, f64)> = r
            .history
            .iter()
            .filter(|h| h.2 || h.0 == 0)
            .map(|h| (h.0 as f64, h.1))
            .collect();
        let start = r.history.first().map(|h| h.1).unwrap_or(f64::NAN);
        rows.push(vec![
            format!("/{}/", r.vowel),
            num(start, 4),
            num(r.distance_cm, 4),
            r.iterations.to_string(),
            r.solves.to_string(),
            r.stop.clone(),
            num(r.ms, 0),
        ]);
        panels.push(Panel {
            title: format!("/{}/", r.vowel),
            series: vec![
                Series::new("simulated", all, Kind::Points, GREY),
                Series::new("accepted", kept, Kind::LineAndPoints, COLOURS[0]),
            ],
            x_names: None,
        });
    }
    let layout = Layout {
        title: "Feedback loop (Fig. 4.4) from rest: D to the target per simulated pattern",
        x_label: "iteration",
        y_label: "D (cm)",
        cols: 5,
        shared_range: false,
        panel_px: (300, 260),
    };
    grid_svg(&ctx.opts.out.join("fig5_1.svg"), &layout, &panels)?;
    let mut md = format!("The feedback error learning loop (thesis Fig. 4.4, Eq. 4.5–4.10, with the step control and refinement of docs/design/control.md) from rest to each vowel target, stopping at D < {VOWEL_THRESHOLD} cm; contact on.\n\n");
    md += &table(
        &[
            "vowel",
            "D at rest (cm)",
            "final D (cm)",
            "iterations",
            "solves",
            "stop",
            "ms",
        ],
        &rows,
    );
    md += "\n";
    md += &figure("fig5_1.svg", "Fig. 5.1: iteration curves");
    md += "\nDifference: the thesis's curves (/a/, /o/) ripple around the target because fixed unit increments overshoot; our step control scales each step to its predicted displacement, so accepted D falls monotonically.\n";
    let n = runs
        .iter()
        .map(|r| (format!("iterations_{}", r.vowel), r.iterations as f64))
        .collect();
    Ok(section(md, &["fig5_1.svg"], n))
}

/// Table 5.1 and Fig. 5.2: the five vowels reached, D and its spread.
pub fn vowels_reached(ctx: &mut Context) -> Result<Section> {
    let runs = ctx.vowels()?.to_vec();
    let mut sim = super::context::plain_simulator()?;
    let rest = super::context::rest(&mut sim)?;
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    let mut numbers = Vec::new();
    for (k, r) in runs.iter().enumerate() {
        rows.push(vec![
            format!("/{}/", r.vowel),
            num(r.distance_cm, 4),
            num(point_sd(r), 4),
            num(THESIS_D[k], 3),
            num(THESIS_SD[k], 3),
        ]);
        numbers.push((format!("d_{}", r.vowel), r.distance_cm));
        let mut series = posture_series("rest", &rest, GREY);
        series.extend(posture_series("target", &r.target, COLOURS[1]));
        series.extend(posture_series("reached", &r.posture, COLOURS[0]));
        panels.push(Panel {
            title: format!("/{}/  D = {:.3} cm", r.vowel, r.distance_cm),
            series,
            x_names: None,
        });
    }
    let layout = Layout {
        title: "Vowels reached (black) vs targets (blue); rest in grey (cm)",
        x_label: "x (cm)",
        y_label: "y (cm)",
        cols: 5,
        shared_range: true,
        panel_px: (320, 300),
    };
    grid_svg(&ctx.opts.out.join("fig5_2.svg"), &layout, &panels)?;
    let mut md = String::from("Mean distance D (Eq. 4.5) over the 12 points and the standard deviation of the 12 point distances.\n\n");
    md += &table(
        &["vowel", "D (cm)", "sd (cm)", "thesis D", "thesis sd"],
        &rows,
    );
    md += "\n";
    md += &figure("fig5_2.svg", "Fig. 5.2: vowels reached");
    md += "\nDifference: ours are closer because our targets are postures of this model (equilibria of patterns found by inverting measured tracts, data/targets/README.md; no MRI of this speaker exists), so they are reachable exactly, while the thesis's were MRI postures of a real speaker; the loop stops as soon as D < 0.05 cm.\n";
    Ok(section(md, &["fig5_2.svg"], numbers))
}

/// Table 5.2: the activation patterns found, as active forces beside the thesis's.
pub fn activation_patterns(ctx: &mut Context) -> Result<Section> {
    let runs = ctx.vowels()?.to_vec();
    let fmax = fmax_all()?;
    let mut rows = Vec::new();
    for (u, name) in UNIT_NAMES.iter().enumerate() {
        let mut row = vec![format!("{name} ({:.0} N)", fmax[u])];
        for (k, r) in runs.iter().enumerate() {
            row.push(format!(
                "{} / {}",
                num(r.activations[u] * fmax[u], 2),
                num(THESIS_FORCES[k][u], 2)
            ));
        }
        rows.push(row);
    }
    let mut md = String::from("Active force a·F_max (N) of each unit in the pattern the loop found, **ours / thesis** (Table 5.2; JO and JC are group sums in both).\n\n");
    md += &table(&["unit (F_max)", "/a/", "/i/", "/u/", "/e/", "/o/"], &rows);
    let agree: Vec<String> = runs
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let top = |f: &dyn Fn(usize) -> f64| {
                (0..N_UNITS)
                    .max_by(|&a, &b| f(a).total_cmp(&f(b)))
                    .unwrap_or(0)
            };
            let ours = top(&|u| r.activations[u] * fmax[u]);
            let theirs = top(&|u| THESIS_FORCES[k][u]);
            format!(
                "/{}/ {} (thesis {})",
                r.vowel, UNIT_NAMES[ours], UNIT_NAMES[theirs]
            )
        })
        .collect();
    md += &format!("\nLargest force per vowel: {}.\n", agree.join(", "));
    md += "\nDifference: 18 activations map onto a 24-number posture many-to-one, so the loop finds one of many patterns reaching each target, and our F_max (Buchaillard et al. 2009) differ from the thesis's; the patterns agree in their prime movers only where the table above says so.\n";
    Ok(section(md, &[], vec![("units".into(), N_UNITS as f64)]))
}

/// Table 5.3: the formants of the reached vowels beside the thesis's.
pub fn formant_table(ctx: &mut Context) -> Result<Section> {
    let runs = ctx.vowels()?.to_vec();
    let table_lips = LipTable::builtin()?;
    let mut sim = reach_simulator([true; N_UNITS], None)?;
    let zero = [0.0; N_UNITS];
    let mut rows = Vec::new();
    let mut numbers = Vec::new();
    let mut err_ours = 0.0;
    let mut err_thesis = 0.0;
    for (k, r) in runs.iter().enumerate() {
        sim.reset_to_rest();
        settle(&mut sim, &zero, &zero)?;
        settle(&mut sim, &zero, &r.activations)?;
        let af = Extractor::new(sim.model()).tract_with_lips(&sim, &table_lips.get(&r.vowel)?)?;
        let f = formants(&af, &TractOptions::default());
        let fz: Vec<f64> = (0..3)
            .map(|i| f.get(i).map(|x| x.freq_hz).unwrap_or(f64::NAN))
            .collect();
        let m = &JAPANESE_MALE[k];
        let observed = [m.f1, m.f2, m.f3];
        for i in 0..2 {
            err_ours += (fz[i] / observed[i]).ln().abs() / 10.0;
            err_thesis += (THESIS_SYNTH[k][i] / observed[i]).ln().abs() / 10.0;
        }
        rows.push(vec![
            format!("/{}/", r.vowel),
            fz.iter()
                .map(|x| num(*x, 0))
                .collect::<Vec<_>>()
                .join(" / "),
            THESIS_SYNTH[k]
                .iter()
                .map(|x| num(*x, 0))
                .collect::<Vec<_>>()
                .join(" / "),
            observed
                .iter()
                .map(|x| num(*x, 0))
                .collect::<Vec<_>>()
                .join(" / "),
        ]);
        numbers.push((format!("f1_{}", r.vowel), fz[0]));
        numbers.push((format!("f2_{}", r.vowel), fz[1]));
    }
    let pct = |e: f64| 100.0 * (e.exp() - 1.0);
    let mut md = String::from("F1 / F2 / F3 (Hz) of the reached postures: our 3D area function (76 planes, docs/design/acoustics.md) with the vowel's lip tube, chain-matrix tube model with losses and radiation (docs/design/acoustics.md).\n\n");
    md += &table(
        &["vowel", "ours", "thesis synthesized", "observed (thesis)"],
        &rows,
    );
    md += &format!(
        "\nMean |log| deviation of F1 and F2 from the observed: ours {} %, the thesis's synthesis {} %.\n",
        num(pct(err_ours), 1),
        num(pct(err_thesis), 1)
    );
    md += "\nDifference: our targets are postures of this model whose tracts best match measured ones (Fant 1960 /a e i/, Story et al. 1996 /o/; /u/ from a formant search, data/targets/README.md), not the thesis's MRI speaker, and our speaker is drawn from published dimensions, so the acoustic match depends on the vowel targets, not on the controller.\n";
    numbers.push(("mean_f12_deviation_pct".into(), pct(err_ours)));
    Ok(section(md, &[], numbers))
}

/// Fig. 5.4: the extrinsic units alone against all units.
pub fn extrinsic_vs_all(ctx: &mut Context) -> Result<Section> {
    let quick = ctx.opts.quick;
    let th = if quick { VOWEL_THRESHOLD } else { 0.01 };
    let pm = ctx.model()?.clone();
    let all_runs: Vec<VowelRun> = if quick {
        ctx.vowels()?.to_vec()
    } else {
        VOWELS
            .iter()
            .map(|v| reach_vowel(&pm, v, [true; N_UNITS], th, None, None))
            .collect::<Result<_>>()?
    };
    let ext: [bool; N_UNITS] = std::array::from_fn(|u| EXTRINSIC.contains(&UNIT_NAMES[u]));
    let mut rows = Vec::new();
    let mut bars_all = Vec::new();
    let mut bars_ext = Vec::new();
    let mut numbers = Vec::new();
    for (k, v) in VOWELS.iter().enumerate() {
        let e = reach_vowel(&pm, v, ext, th, None, None)?;
        let a = &all_runs[k];
        rows.push(vec![
            format!("/{v}/"),
            num(e.distance_cm, 4),
            e.stop.clone(),
            num(a.distance_cm, 4),
            a.stop.clone(),
        ]);
        bars_ext.push((k as f64 + 0.1, e.distance_cm));
        bars_all.push((k as f64 + 0.5, a.distance_cm));
        numbers.push((format!("extrinsic_{v}"), e.distance_cm));
        numbers.push((format!("all_{v}"), a.distance_cm));
    }
    let names = Some(VOWELS.iter().map(|v| format!("/{v}/")).collect());
    let panels = [Panel {
        title: String::new(),
        series: vec![
            Series::new("extrinsic only", bars_ext, Kind::Bars(0.4), GREY),
            Series::new("all units", bars_all, Kind::Bars(0.4), COLOURS[0]),
        ],
        x_names: names,
    }];
    let layout = Layout {
        title: "D to the vowel targets: extrinsic units only vs all 18",
        x_label: "vowel",
        y_label: "D (cm)",
        cols: 1,
        shared_range: false,
        panel_px: (700, 420),
    };
    grid_svg(&ctx.opts.out.join("fig5_4.svg"), &layout, &panels)?;
    let mut md = format!("The feedback loop from rest with the extrinsic units only (GGa GGm GGp HG SG GH MH JO JC; the others not built) and with all 18, threshold {th} cm.\n\n");
    md += &table(
        &["vowel", "extrinsic D (cm)", "stop", "all D (cm)", "stop"],
        &rows,
    );
    let ordered = VOWELS
        .iter()
        .filter(|v| {
            let get = |p: &str| {
                numbers
                    .iter()
                    .find(|n| n.0 == format!("{p}_{v}"))
                    .map(|n| n.1)
                    .unwrap_or(f64::NAN)
            };
            get("extrinsic") >= get("all")
        })
        .count();
    md += &format!("\nThesis (bars only, no numbers): the extrinsic units get close and the intrinsic ones give the fine shape. Ours: all units reach at least as close as the extrinsic ones for {ordered} of 5 vowels.\n\n");
    md += &figure("fig5_4.svg", "Fig. 5.4: extrinsic vs all");
    if quick {
        md += "\n(Quick run: threshold 0.05 cm, where both sets may stop at the threshold; the full run uses 0.01 cm.)\n";
    }
    Ok(section(md, &["fig5_4.svg"], numbers))
}

/// Tables 5.4–5.5: the 5 N jaw perturbation and the re-adapted patterns.
pub fn perturbation(ctx: &mut Context) -> Result<Section> {
    let pm = ctx.model()?.clone();
    let runs = ctx.vowels()?.to_vec();
    let fmax = fmax_all()?;
    let force = Vector3::new(0.0, -5.0, 0.0);
    let zero = [0.0; N_UNITS];
    // Thesis Table 5.4 (cm) and the units Table 5.5 marks as changed (N, before → after).
    let thesis_d = [("i", 0.145, 0.151), ("o", 0.168, 0.162)];
    let thesis_changed = [
        "Va 0 → 0.35, MH 3.01 → 4.23, JC 14.0 → 21.3",
        "GGp 0 → 0.3, SG 10.0 → 11.5, Tm 1.68 → 1.73, Tp 1.50 → 1.66, JC 0 → 8.4",
    ];
    let mut rows = Vec::new();
    let mut changes = Vec::new();
    let mut numbers = Vec::new();
    let jc = 17;
    let mut released = Vec::new();
    for (k, (v, tb, ta)) in thesis_d.iter().enumerate() {
        let mut before = runs
            .iter()
            .find(|r| r.vowel == *v)
            .expect("vowel run")
            .clone();
        // A jaw pressed into the teeth stop would let the stop take the force (nothing to
        // compensate); the thesis's jaw is held by muscle, so lower JC first to the least that
        // keeps D within 0.005 cm (control::jaw::release_stop, docs/design/control.md).
        let mut free = reach_simulator([true; N_UNITS], None)?;
        settle(&mut free, &zero, &zero)?;
        settle(&mut free, &zero, &before.activations)?;
        let m_stop = stop_moment(&free);
        if m_stop > 0.0 {
            let rel = release_stop(
                &mut free,
                &before.target,
                &before.activations,
                jc,
                before.distance_cm + 0.005,
                14,
            )?;
            released.push(format!(
                "/{v}/: the reached pattern pressed the jaw into the teeth stop ({} N·m; the 5 N add {} N·m of opening moment), so JC was lowered {} → {} (D {} → {} cm) before the force was applied",
                num(m_stop, 3),
                num(force_moment(&free, &force), 3),
                num(before.activations[jc], 3),
                num(rel.activations[jc], 3),
                num(before.distance_cm, 4),
                num(rel.distance_cm, 4),
            ));
            numbers.push((format!("released_jc_{v}"), rel.activations[jc]));
            before.activations = rel.activations;
            before.distance_cm = rel.distance_cm;
            before.posture = rel.posture;
        }
        let mut sim = reach_simulator([true; N_UNITS], Some(force))?;
        settle(&mut sim, &zero, &zero)?;
        let d_push = settle(&mut sim, &zero, &before.activations)?.distance(&before.target);
        let after = reach_vowel(
            &pm,
            v,
            [true; N_UNITS],
            VOWEL_THRESHOLD,
            Some(force),
            Some(&before.activations),
        )?;
        rows.push(vec![
            format!("/{v}/"),
            num(before.distance_cm, 4),
            num(d_push, 4),
            num(after.distance_cm, 4),
            after.iterations.to_string(),
            num(*tb, 3),
            num(*ta, 3),
        ]);
        numbers.push((format!("perturbed_{v}"), d_push));
        numbers.push((format!("readapted_{v}"), after.distance_cm));
        let mut ch: Vec<(usize, f64)> = (0..N_UNITS)
            .map(|u| (u, (after.activations[u] - before.activations[u]) * fmax[u]))
            .filter(|c| c.1.abs() >= 0.05)
            .collect();
        ch.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
        let ours: Vec<String> = ch
            .iter()
            .map(|&(u, _)| {
                format!(
                    "{} {} → {}",
                    UNIT_NAMES[u],
                    num(before.activations[u] * fmax[u], 2),
                    num(after.activations[u] * fmax[u], 2)
                )
            })
            .collect();
        numbers.push((
            format!("jc_change_{v}_n"),
            (after.activations[jc] - before.activations[jc]) * fmax[jc],
        ));
        changes.push(vec![
            format!("/{v}/"),
            ours.join(", "),
            thesis_changed[k].into(),
        ]);
    }
    let mut md = String::from("Reach the vowel (loop from rest), add a 5 N downward force at the jaw's centre of mass with the same pattern (static equilibrium), then let the loop re-adapt from that pattern (threshold 0.05 cm).\n\n");
    for r in &released {
        md += &format!("* {r}.\n");
    }
    if !released.is_empty() {
        md += "\n";
    }
    md += &table(
        &[
            "vowel",
            "D before (cm)",
            "D with 5 N",
            "D re-adapted",
            "iterations",
            "thesis before",
            "thesis after",
        ],
        &rows,
    );
    md += "\nActive forces (N) that changed by at least 0.05 N in the re-adapted pattern (Table 5.5):\n\n";
    md += &table(&["vowel", "ours", "thesis"], &changes);
    let jc_up = numbers
        .iter()
        .filter(|n| n.0.starts_with("jc_change"))
        .all(|n| n.1 > 0.0);
    md += if jc_up {
        "\nThe jaw closers (JC) take up the load in both vowels, as in the thesis."
    } else {
        "\nUnlike the thesis, JC does not rise in both vowels."
    };
    md += " Difference: which tongue units help differs (a many-to-one map, see Table 5.2), and our D is below the thesis's because our targets are reachable model postures.\n";
    Ok(section(md, &[], numbers))
}
