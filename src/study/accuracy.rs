//! What accuracy costs in time: each setting is run on the same
//! vowel-like activation patterns and compared with a reference run at the finest setting of its
//! sweep; the error is the posture distance D (thesis Eq. 4.5, cm) and, where the setting changes
//! the tract's shape, |ΔF1..3| (Hz) of its area function (`formants.rs`); the cost is the wall
//! time per solve (per reach for the controller threshold, training time for the hidden size).
use super::control;
use super::formants::{f123, lip_tube, vowel_pattern, FormantError};
use super::sweeps;
use crate::acoustics::area3d::Extractor;
use crate::acoustics::LipTube;
use crate::error::Result;
use crate::model::Model;
use crate::muscle::units::N_UNITS;
use crate::posture::Posture;
use crate::sim::Simulator;
use crate::solve::statics::NewtonOptions;
use crate::system::build::{ContactPair, EffectOptions};
use std::path::Path;
use std::time::Instant;

/// One measured setting.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Row {
    /// Which sweep (mesh level, Newton tolerance, …).
    pub sweep: &'static str,
    /// The setting, as the table prints it.
    pub setting: String,
    /// Mean over the patterns of D to the reference (cm).
    pub error_cm: f64,
    /// Formant error against the reference's formants (Hz); `None` where the setting has no 3D
    /// configuration of its own (PCA reconstruction).
    pub formants: Option<FormantError>,
    /// Mean wall time per solve (ms).
    pub ms: f64,
    /// Whether this is the sweep's reference (errors 0 by definition).
    pub reference: bool,
}

/// The activation patterns every mechanical sweep solves: the generating patterns of the vowel
/// targets (`formants::VOWEL_PATTERNS`), each with its vowel's lip tube.
#[derive(Debug, Clone)]
pub struct Patterns {
    /// The vowels whose patterns these are.
    pub vowels: Vec<&'static str>,
    /// Their generating activation patterns.
    pub acts: Vec<[f64; N_UNITS]>,
    /// Their lip tubes.
    pub lips: Vec<LipTube>,
}

/// Quick: /e/ and /o/ (thesis Table 5.2 converted); full: /a/, /e/, /o/ as well.
pub fn vowels(quick: bool) -> &'static [&'static str] {
    if quick {
        &["e", "o"]
    } else {
        &["a", "e", "o"]
    }
}

/// The generating patterns of `vowels`, with their lip tubes.
pub fn patterns(vowels: &[&'static str]) -> Result<Patterns> {
    Ok(Patterns {
        vowels: vowels.to_vec(),
        acts: vowels
            .iter()
            .map(|v| vowel_pattern(v))
            .collect::<Result<_>>()?,
        lips: vowels
            .iter()
            .map(|v| lip_tube(Some(v)))
            .collect::<Result<_>>()?,
    })
}

/// The options of every mechanical sweep: the defaults with all four contact pairs on (as the
/// vowel targets were made and as `glossa reach` runs), so the tracts are physical.
pub fn contact_options() -> EffectOptions {
    EffectOptions {
        contact: ContactPair::ALL.to_vec(),
        ..Default::default()
    }
}

/// The end states of one setting on every pattern.
pub struct Run {
    /// The end posture per pattern.
    pub postures: Vec<Posture>,
    /// F1–F3 (Hz) per pattern.
    pub formants: Vec<[f64; 3]>,
    /// Mean wall time per solve (ms), the formant extraction excluded.
    pub ms: f64,
}

/// Static equilibria from rest of every pattern.
pub fn statics(
    model: Model,
    opts: &EffectOptions,
    newton: NewtonOptions,
    pats: &Patterns,
) -> Result<Run> {
    let ex = Extractor::new(&model);
    let mut sim = Simulator::new(model, opts);
    sim.set_newton_options(newton);
    let (mut postures, mut formants, mut ms) = (Vec::new(), Vec::new(), 0.0);
    for (a, lip) in pats.acts.iter().zip(&pats.lips) {
        sim.reset_to_rest();
        let t0 = Instant::now();
        if sim.equilibrate(a, 0.0).is_err() {
            // A stiff setting can defeat the line search from rest (one of the full run's
            // incompressibility solves did): ramp the activations in instead, as reach does.
            sim.reset_to_rest();
            crate::control::settle(&mut sim, &[0.0; N_UNITS], a)?;
        }
        ms += t0.elapsed().as_secs_f64() * 1e3;
        postures.push(sim.posture());
        formants.push(f123(&sim, &ex, lip)?);
    }
    Ok(Run {
        postures,
        formants,
        ms: ms / pats.acts.len().max(1) as f64,
    })
}

/// Rest under gravity, then the pattern held for `duration` at step `dt`.
pub fn settle(model: Model, dt: f64, duration: f64, lagged: bool, pats: &Patterns) -> Result<Run> {
    let ex = Extractor::new(&model);
    let mut sim = Simulator::new(model, &contact_options());
    sim.step_options_mut().lagged = lagged;
    let (mut postures, mut formants, mut ms) = (Vec::new(), Vec::new(), 0.0);
    for (a, lip) in pats.acts.iter().zip(&pats.lips) {
        sim.reset_to_rest();
        sim.equilibrate(&[0.0; N_UNITS], 0.0)?;
        let t0 = Instant::now();
        let mut st = sim.start_dynamic(a, 0.0)?;
        let steps = (duration / dt).round().max(1.0) as usize;
        for _ in 0..steps {
            sim.step(&mut st, a, dt)?;
        }
        ms += t0.elapsed().as_secs_f64() * 1e3;
        postures.push(sim.posture());
        formants.push(f123(&sim, &ex, lip)?);
    }
    Ok(Run {
        postures,
        formants,
        ms: ms / pats.acts.len().max(1) as f64,
    })
}

/// The row of `run` against `reference`.
pub fn row(sweep: &'static str, setting: String, run: &Run, reference: &Run) -> Row {
    Row {
        sweep,
        setting,
        error_cm: run
            .postures
            .iter()
            .zip(&reference.postures)
            .map(|(p, r)| p.distance(r))
            .sum::<f64>()
            / run.postures.len().max(1) as f64,
        formants: Some(FormantError::between(&run.formants, &reference.formants)),
        ms: run.ms,
        reference: false,
    }
}

/// The reference's own row: errors exactly 0, its own cost.
pub fn reference_row(sweep: &'static str, setting: String, reference: &Run) -> Row {
    Row {
        reference: true,
        ..row(sweep, setting, reference, reference)
    }
}

/// Newton options for the references: a residual of 1e-11 N, exact Newton.
pub fn tight() -> NewtonOptions {
    NewtonOptions {
        tol_force: 1e-11,
        tol_step: 1e-12,
        max_iterations: 100,
        lagged: false,
        ..Default::default()
    }
}

/// Run every sweep. `quick`: mesh levels 1–2 (reference 2), fewer patterns and settings.
/// `dir` keeps what is expensive to recompute: the level-3 reference (full run) and the corpus
/// and posture model of the control sweeps.
pub fn run(quick: bool, dir: &Path, progress: &mut dyn FnMut(&str)) -> Result<Vec<Row>> {
    let pats = patterns(vowels(quick))?;
    let mut rows = Vec::new();
    progress("mesh level");
    rows.extend(sweeps::mesh(quick, dir, &pats)?);
    progress("Newton tolerance");
    let exact = statics(Model::default_model(1)?, &contact_options(), tight(), &pats)?;
    rows.extend(sweeps::newton(&pats, &exact)?);
    progress("incompressibility");
    rows.extend(sweeps::incompressibility(quick, &pats)?);
    progress("time step and settling");
    rows.extend(sweeps::dynamics(quick, &pats, &exact)?);
    progress("PCA components");
    rows.extend(sweeps::pca(quick)?);
    progress("controller threshold");
    let mut ctx = control::context(&dir.join("control"), quick);
    rows.extend(control::threshold_sweep(&mut ctx, quick)?);
    progress("feedforward hidden size");
    rows.extend(control::hidden_sweep(&mut ctx, quick)?);
    Ok(rows)
}

/// Rows on the Pareto front within a sweep by `error` (rows without one are on no front): no
/// other row is both at most as slow and at most as wrong, and better in one.
pub fn pareto_by(rows: &[Row], error: impl Fn(&Row) -> Option<f64>) -> Vec<bool> {
    rows.iter()
        .map(|r| {
            let Some(e) = error(r) else { return false };
            !rows.iter().any(|o| {
                o.sweep == r.sweep
                    && error(o).is_some_and(|oe| o.ms <= r.ms && oe <= e && (o.ms < r.ms || oe < e))
            })
        })
        .collect()
}

/// The front by posture error D.
pub fn pareto(rows: &[Row]) -> Vec<bool> {
    pareto_by(rows, |r| Some(r.error_cm))
}

/// The front by the largest formant error.
pub fn pareto_formants(rows: &[Row]) -> Vec<bool> {
    pareto_by(rows, |r| r.formants.map(|f| f.max_hz))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(sweep: &'static str, e: f64, ms: f64) -> Row {
        Row {
            sweep,
            setting: format!("{e}/{ms}"),
            error_cm: e,
            formants: Some(FormantError {
                df_hz: [e * 1e3; 3],
                max_hz: e * 1e3,
            }),
            ms,
            reference: false,
        }
    }

    #[test]
    fn pareto_front_is_per_sweep_and_strict() {
        let mut rows = vec![
            row("a", 0.1, 1.0),
            row("a", 0.01, 10.0),
            row("a", 0.1, 20.0),
            row("a", 0.001, 100.0),
            row("b", 1.0, 1000.0),
        ];
        assert_eq!(pareto(&rows), vec![true, true, false, true, true]);
        assert_eq!(pareto_formants(&rows), pareto(&rows));
        rows[1].formants = None;
        assert_eq!(pareto_formants(&rows), vec![true, false, false, true, true]);
    }

    #[test]
    fn plot_writes_both_svgs() {
        let mut rows = vec![
            row("a", 0.1, 1.0),
            row("a", 0.0, 10.0),
            row("b", 0.01, 0.001),
        ];
        rows[2].formants = None;
        for metric in [
            super::super::plot::Metric::D,
            super::super::plot::Metric::Formants,
        ] {
            let p = std::env::temp_dir().join(format!(
                "glossa-pareto-{}-{metric:?}.svg",
                std::process::id()
            ));
            crate::study::plot::pareto_svg(&rows, metric, &p).unwrap();
            let svg = std::fs::read_to_string(&p).unwrap();
            assert!(svg.contains("<svg") && svg.contains("what accuracy costs"));
            std::fs::remove_file(&p).ok();
        }
    }
}
