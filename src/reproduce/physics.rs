//! Chapter 2 of the thesis on our model: each unit's function (Fig. 2.11), equilibria against
//! activation level (Fig. 2.12), one equilibrium from many starts (Fig. 2.16), response times
//! to 80 % of the equilibrium displacement (Fig. 2.17; thesis continuum model 75 ms). Fig. 2.16
//! and 2.17 also give F1–F3 of the end states (the 3D tract with the neutral lip tube, as
//! `glossa acoustics --act`), so a spread of end points reads in Hz too.
use super::context::{plain_simulator, rest};
use super::plot::{grid_svg, posture_series, Kind, Layout, Panel, Series, COLOURS, GREY};
use super::{figure, num, table, Context, Section};
use crate::acoustics::area3d::Extractor;
use crate::error::Result;
use crate::muscle::units::{unit_index, N_UNITS, UNIT_NAMES};
use crate::posture::corpus::{solve_from, Status};
use crate::posture::Posture;
use crate::study::formants::{f123, lip_tube};

/// Mean displacement of points `pts` along coordinate `c` (0 = x anterior, 1 = y superior), cm.
fn shift(p: &Posture, r: &Posture, pts: std::ops::RangeInclusive<usize>, c: usize) -> f64 {
    let n = pts.clone().count() as f64;
    pts.map(|i| p.0[i][c] - r.0[i][c]).sum::<f64>() / n
}

/// The function Table 2.1 gives each unit, and whether our equilibrium shows it (the same
/// criteria as `tests/tongue_physics.rs`).
fn anatomy(name: &str, p: &Posture, r: &Posture, jaw: f64, d: f64) -> (&'static str, bool) {
    match name {
        "GGa" => ("lowers the front dorsum", shift(p, r, 1..=3, 1) < -0.03),
        "GGm" => ("advances the body", shift(p, r, 2..=6, 0) > 0.05),
        "GGp" => ("advances the tongue body", shift(p, r, 4..=9, 0) > 0.1),
        "HG" => (
            "retracts and lowers",
            shift(p, r, 3..=7, 0) < -0.03 && shift(p, r, 2..=5, 1) < -0.03,
        ),
        "SG" => (
            "retracts, raises the back",
            shift(p, r, 0..=6, 0) < -0.05 && shift(p, r, 3..=5, 1) > 0.0,
        ),
        "SLa" => ("raises the tip", p.0[0][1] - r.0[0][1] > 0.03),
        "IL" => ("lowers the tip", p.0[0][1] - r.0[0][1] < -0.02),
        "MH" => ("raises the body", shift(p, r, 3..=8, 1) > 0.0),
        "JO" => ("opens the jaw", jaw > 1.0),
        "JC" => ("closes the jaw", jaw < -1.0),
        "GH" => ("pulls the tongue forward", shift(p, r, 3..=5, 0) > 0.0),
        _ => ("local shape change", d > 0.002),
    }
}

/// Fig. 2.11 / Table 2.1: each unit alone at full activation.
pub fn muscle_functions(ctx: &mut Context) -> Result<Section> {
    let _ = ctx;
    let mut sim = plain_simulator()?;
    let r = rest(&mut sim)?;
    let (q0, jaw0) = (sim.q().to_vec(), sim.jaw_angle_deg());
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    let mut agree = 0;
    for (u, name) in UNIT_NAMES.iter().enumerate() {
        let mut a = [0.0; N_UNITS];
        a[u] = 1.0;
        let status = solve_from(&mut sim, &q0, &a).0;
        let p = sim.posture();
        let jaw = sim.jaw_angle_deg() - jaw0;
        let d = p.distance(&r);
        let (expected, ok) = anatomy(name, &p, &r, jaw, d);
        agree += ok as usize;
        rows.push(vec![
            name.to_string(),
            expected.into(),
            num(d, 3),
            format!(
                "{}, {}",
                num(p.0[0][0] - r.0[0][0], 3),
                num(p.0[0][1] - r.0[0][1], 3)
            ),
            format!(
                "{}, {}",
                num(shift(&p, &r, 3..=5, 0), 3),
                num(shift(&p, &r, 3..=5, 1), 3)
            ),
            format!(
                "{}, {}",
                num(shift(&p, &r, 7..=9, 0), 3),
                num(shift(&p, &r, 7..=9, 1), 3)
            ),
            num(jaw, 2),
            if status == Status::Failed {
                "no (did not converge)".into()
            } else if ok {
                "yes".into()
            } else {
                "no".into()
            },
        ]);
        let mut series = posture_series("", &r, GREY);
        series.extend(posture_series("", &p, COLOURS[0]));
        panels.push(Panel {
            title: format!("{name}  D = {d:.2} cm"),
            series,
            x_names: None,
        });
    }
    let layout = Layout {
        title: "Individual muscle functions at full activation (grey: rest; cm)",
        x_label: "x (cm)",
        y_label: "y (cm)",
        cols: 6,
        shared_range: true,
        panel_px: (260, 230),
    };
    grid_svg(&ctx.opts.out.join("fig2_11.svg"), &layout, &panels)?;
    let mut md = String::from("Each unit alone at a = 1, static equilibrium from rest (gravity on, no contact), displacement from rest in cm; dorsum = mean of T4–T6, root = mean of T8–T10. The thesis assesses each function qualitatively against anatomy (its Table 2.1); the column *Table 2.1* gives that function and *agrees* whether our equilibrium shows it.\n\n");
    md += &table(
        &[
            "unit",
            "Table 2.1",
            "D (cm)",
            "tip dx, dy",
            "dorsum dx, dy",
            "root dx, dy",
            "jaw (°)",
            "agrees",
        ],
        &rows,
    );
    md += &format!("\n{agree} of 18 units act as the thesis describes.\n\n");
    md += &figure("fig2_11.svg", "Fig. 2.11: each unit at full activation");
    md += "\nDifference: the thesis held each activation for 200 ms of dynamics; we solve the static equilibrium directly, the state those 200 ms approach (Fig. 2.17 below gives how fast the dynamics get there).\n";
    Ok(Section {
        id: String::new(),
        title: String::new(),
        markdown: md,
        figures: vec!["fig2_11.svg".into()],
        numbers: vec![("units_agreeing".into(), agree as f64)],
    })
}

/// Activation levels of Fig. 2.12.
pub const LEVELS: [f64; 5] = [0.002, 0.01, 0.03, 0.1, 0.4];

/// Fig. 2.12: equilibria at increasing activation levels.
pub fn activation_levels(ctx: &mut Context) -> Result<Section> {
    let mut sim = plain_simulator()?;
    let r = rest(&mut sim)?;
    let q0 = sim.q().to_vec();
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    let mut monotonic = 0;
    for name in ["GGa", "GGm", "SG", "SLa"] {
        let u = unit_index(name).expect("known unit");
        let mut series = posture_series("rest", &r, GREY);
        let mut ds = Vec::new();
        for (k, &level) in LEVELS.iter().enumerate() {
            let mut a = [0.0; N_UNITS];
            a[u] = level;
            solve_from(&mut sim, &q0, &a);
            let p = sim.posture();
            ds.push(p.distance(&r));
            series.extend(posture_series(
                &format!("a = {level}"),
                &p,
                COLOURS[1 + k % 6],
            ));
        }
        let mono = ds.windows(2).all(|w| w[1] > w[0]);
        monotonic += mono as usize;
        let mut row = vec![name.to_string()];
        row.extend(ds.iter().map(|d| num(*d, 4)));
        row.push(if mono { "yes" } else { "no" }.into());
        rows.push(row);
        panels.push(Panel {
            title: name.into(),
            series,
            x_names: None,
        });
    }
    let layout = Layout {
        title: "Equilibria at activation levels 0.002, 0.01, 0.03, 0.1, 0.4 (cm)",
        x_label: "x (cm)",
        y_label: "y (cm)",
        cols: 2,
        shared_range: true,
        panel_px: (420, 320),
    };
    grid_svg(&ctx.opts.out.join("fig2_12.svg"), &layout, &panels)?;
    let mut md = String::from("Static equilibria from rest; D from rest (Eq. 4.5, cm). The thesis shows the shapes (its Fig. 2.12) and states that each level gives one equilibrium and that displacement grows with activation, quasi-logarithmically.\n\n");
    md += &table(
        &[
            "unit",
            "a = 0.002",
            "0.01",
            "0.03",
            "0.1",
            "0.4",
            "D increases",
        ],
        &rows,
    );
    md += &format!("\n{monotonic} of 4 units move monotonically further with activation, as in the thesis.\n\n");
    md += &figure("fig2_12.svg", "Fig. 2.12: activation levels");
    Ok(Section {
        id: String::new(),
        title: String::new(),
        markdown: md,
        figures: vec!["fig2_12.svg".into()],
        numbers: vec![("monotonic_units".into(), monotonic as f64)],
    })
}

/// The starting patterns of Fig. 2.16 (released when the test pattern is switched on).
const STARTS: [&str; 5] = [
    "",
    "HG=0.3",
    "SG=0.3,JO=0.3",
    "GGa=0.4,MH=0.3",
    "SLa=0.5,JC=0.2",
];

/// Fig. 2.16: the same equilibrium from different starts.
pub fn convergence(ctx: &mut Context) -> Result<Section> {
    let mut sim = plain_simulator()?;
    rest(&mut sim)?;
    let q_rest = sim.q().to_vec();
    let (ex, lip) = (Extractor::new(sim.model()), lip_tube(None)?);
    let fmax_all = super::vowels::fmax_all()?;
    let fmax = |u: usize| fmax_all[u];
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    let mut numbers = Vec::new();
    // Thesis: GGp with 3.5 N (tip positions) and GGa with 3.5 N (dorsum positions).
    for (name, point, label) in [("GGp", 0usize, "tip T1"), ("GGa", 4usize, "dorsum T5")] {
        let u = unit_index(name).expect("known unit");
        let a_u = (3.5 / fmax(u)).min(1.0);
        let mut test = [0.0; N_UNITS];
        test[u] = a_u;
        let mut finals: Vec<Posture> = Vec::new();
        let mut fs: Vec<[f64; 3]> = Vec::new();
        for s in STARTS {
            let a0 = if s.is_empty() {
                [0.0; N_UNITS]
            } else {
                crate::muscle::units::parse_activations(s).expect("valid pattern")
            };
            solve_from(&mut sim, &q_rest, &a0);
            let q_start = sim.q().to_vec();
            solve_from(&mut sim, &q_start, &test);
            finals.push(sim.posture());
            fs.push(f123(&sim, &ex, &lip)?);
        }
        // Largest difference of each formant between any two end states (Hz).
        let spread_hz: [f64; 3] = std::array::from_fn(|k| {
            let (lo, hi) = fs
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), f| {
                    (a.min(f[k]), b.max(f[k]))
                });
            hi - lo
        });
        let spread = finals
            .iter()
            .flat_map(|a| finals.iter().map(move |b| a.max_distance(b)))
            .fold(0.0, f64::max);
        let pt: Vec<(f64, f64)> = finals
            .iter()
            .map(|p| (p.0[point][0], p.0[point][1]))
            .collect();
        rows.push(vec![
            format!("{name} {:.3} (3.5 N of {:.1} N)", a_u, fmax(u)),
            label.into(),
            num(spread * 1e4, 3),
            format!("{:.0} / {:.0} / {:.0}", fs[0][0], fs[0][1], fs[0][2]),
            spread_hz
                .iter()
                .map(|v| format!("{v:.1e}"))
                .collect::<Vec<_>>()
                .join(" / "),
            "smaller than the discrete model's (no number given)".into(),
        ]);
        numbers.push((format!("{name}_spread_um"), spread * 1e4));
        numbers.push((
            format!("{name}_formant_spread_hz"),
            spread_hz.iter().copied().fold(0.0, f64::max),
        ));
        let cx = pt.iter().map(|p| p.0).sum::<f64>() / pt.len() as f64;
        let cy = pt.iter().map(|p| p.1).sum::<f64>() / pt.len() as f64;
        // Displacements from their mean in micrometres, so the spread is visible at all.
        let um: Vec<(f64, f64)> = pt
            .iter()
            .map(|p| ((p.0 - cx) * 1e4, (p.1 - cy) * 1e4))
            .collect();
        panels.push(Panel {
            title: format!("{name} 3.5 N: {label} from 5 starts"),
            series: vec![Series::new("equilibria", um, Kind::Points, COLOURS[2])],
            x_names: None,
        });
    }
    let layout = Layout {
        title: "Equilibria from five different starts (offset from their mean, µm)",
        x_label: "x (µm)",
        y_label: "y (µm)",
        cols: 2,
        shared_range: false,
        panel_px: (420, 340),
    };
    grid_svg(&ctx.opts.out.join("fig2_16.svg"), &layout, &panels)?;
    let mut md = String::from("The model is first brought to five different states by other patterns (rest; HG 0.3; SG 0.3 + JO 0.3; GGa 0.4 + MH 0.3; SLa 0.5 + JC 0.2), then that pattern is released and the unit switched on with 3.5 N of active force, as in the thesis; spread = largest distance between any two of the five final postures at any of the 12 points; formant spread = largest difference of F1, F2, F3 between any two of the five end states (their 3D tract with the neutral lip tube, all losses, as `glossa acoustics --act`).\n\n");
    md += &table(
        &[
            "pattern",
            "thesis plots",
            "spread (µm)",
            "F1 / F2 / F3 (Hz)",
            "formant spread F1 / F2 / F3 (Hz)",
            "thesis (continuum)",
        ],
        &rows,
    );
    md += "\n";
    md += &figure(
        "fig2_16.svg",
        "Fig. 2.16: convergence from different starts",
    );
    md += "\nDifference: our equilibria are static Newton solves to a 1e-7 N residual, so they agree to solver tolerance; the thesis ran dynamics for a fixed time and shows a small region of end points.\n";
    Ok(Section {
        id: String::new(),
        title: String::new(),
        markdown: md,
        figures: vec!["fig2_16.svg".into()],
        numbers,
    })
}

/// Fig. 2.17: response times to 80 % of the equilibrium.
pub fn response_times(ctx: &mut Context) -> Result<Section> {
    let units: Vec<&str> = if ctx.opts.quick {
        vec!["GGa", "GGp", "HG", "SG", "JO", "JC"]
    } else {
        UNIT_NAMES.to_vec()
    };
    let mut sim = plain_simulator()?;
    let r = rest(&mut sim)?;
    let q_rest = sim.q().to_vec();
    let (ex, lip) = (Extractor::new(sim.model()), lip_tube(None)?);
    let f_rest = f123(&sim, &ex, &lip)?;
    let max_diff =
        |a: &[f64; 3], b: &[f64; 3]| (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max);
    let (mut shifts, mut ends) = (Vec::new(), Vec::new());
    let dt = 0.005;
    let mut rows = Vec::new();
    let mut curves = Vec::new();
    let mut times = Vec::new();
    for (k, name) in units.iter().enumerate() {
        let u = unit_index(name).expect("known unit");
        let mut a = [0.0; N_UNITS];
        a[u] = 0.2;
        solve_from(&mut sim, &q_rest, &a);
        let d_eq = sim.posture().distance(&r);
        let f_eq = f123(&sim, &ex, &lip)?;
        sim.set_q(&q_rest);
        let mut st = sim.start_dynamic(&a, 0.0)?;
        let mut curve = vec![(0.0, 0.0)];
        let mut t80 = None;
        let mut t_end = 0.0;
        for step in 1..=60 {
            sim.step(&mut st, &a, dt)?;
            let f = sim.posture().distance(&r) / d_eq;
            let t = step as f64 * dt * 1e3;
            t_end = t;
            curve.push((t, f));
            if t80.is_none() && f >= 0.8 {
                t80 = Some(t);
            }
            if t80.is_some() && step >= 30 {
                break;
            }
        }
        if let Some(t) = t80 {
            times.push(t);
        }
        let (shift, end) = (
            max_diff(&f_eq, &f_rest),
            max_diff(&f123(&sim, &ex, &lip)?, &f_eq),
        );
        shifts.push(shift);
        ends.push(end);
        rows.push(vec![
            name.to_string(),
            num(d_eq, 3),
            t80.map(|t| num(t, 0)).unwrap_or_else(|| "> 300".into()),
            num(shift, 1),
            num(t_end, 0),
            num(end, 2),
        ]);
        curves.push(Series::new(
            name,
            curve,
            Kind::Line,
            super::plot::COLOURS[k % 7],
        ));
    }
    let mean = times.iter().sum::<f64>() / times.len().max(1) as f64;
    let layout = Layout {
        title: "Response: D from rest / equilibrium D, each unit at a = 0.2 (dt 5 ms)",
        x_label: "time (ms)",
        y_label: "fraction of equilibrium displacement",
        cols: 1,
        shared_range: false,
        panel_px: (800, 460),
    };
    let panels = [Panel {
        title: String::new(),
        series: curves,
        x_names: None,
    }];
    grid_svg(&ctx.opts.out.join("fig2_17.svg"), &layout, &panels)?;
    let mut md = String::from("Each unit at a = 0.2 switched on at t = 0 from the rest equilibrium; dynamics (trapezoidal, dt = 5 ms, Rayleigh damping α = 40 s⁻¹, β = 0.03 s); response time = first time D from rest reaches 80 % of the equilibrium's D, as the thesis defines it. Formants: F1–F3 of the 3D tract with the neutral lip tube; *shift* = largest |ΔFk| from rest to the static equilibrium, *end vs equilibrium* = largest |ΔFk| between the state where the run stops (at least 150 ms, and past the 80 % time) and the static equilibrium.\n\n");
    md += &table(
        &[
            "unit",
            "equilibrium D (cm)",
            "time to 80 % (ms)",
            "formant shift rest → equilibrium (Hz)",
            "run ends at (ms)",
            "end vs equilibrium (Hz)",
        ],
        &rows,
    );
    md += &format!("\nMean response time **{} ms** over {} units (thesis continuum model: **75 ms**, discrete model 115 ms).\n\n", num(mean, 0), times.len());
    md += &figure("fig2_17.svg", "Fig. 2.17: response curves");
    md += "\nDifference: ours is faster on average; the thesis gives neither the activation level nor per-unit times, so only the means compare, and we have not established the cause (our jaw units, which move a rigid body on a hinge, are the fastest).\n";
    Ok(Section {
        id: String::new(),
        title: String::new(),
        markdown: md,
        figures: vec!["fig2_17.svg".into()],
        numbers: vec![
            ("mean_response_ms".into(), mean),
            (
                "max_formant_shift_hz".into(),
                shifts.iter().copied().fold(0.0, f64::max),
            ),
            (
                "max_end_vs_equilibrium_hz".into(),
                ends.iter().copied().fold(0.0, f64::max),
            ),
        ],
    })
}
