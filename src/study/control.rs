//! The control sweeps of the accuracy study: the feedback loop's threshold TH (error = D to the
//! vowel targets, cost = wall time per reach) and the feedforward network's hidden size (error =
//! mean D after simulating its predictions on held-out corpus postures, cost = training time).
//! Both need a corpus and a posture model, built once in the study's folder (cached). Formant
//! error: F1–F3 of the reached vowels against those of the targets' own equilibria (their
//! generating patterns, `formants::VOWEL_PATTERNS`), with the vowel's lip tube.
use super::accuracy::Row;
use super::formants::{f123, lip_tube, vowel_pattern, FormantError};
use crate::acoustics::area3d::Extractor;
use crate::cli::learn::{corpus_pairs, learn};
use crate::cli::reach::reach_simulator;
use crate::control::integrated::{feedforward, rest_state};
use crate::control::network::TrainOptions;
use crate::control::settle;
use crate::control::targets::load_target;
use crate::error::Result;
use crate::muscle::units::N_UNITS;
use crate::reproduce::context::reach_vowel;
use crate::reproduce::{Context, Options};
use std::path::Path;

/// The corpus and posture model of the control sweeps (300 records quick, 3000 full), in `dir`.
pub fn context(dir: &Path, quick: bool) -> Context {
    Context::new(Options {
        out: dir.to_path_buf(),
        quick,
        seed: 1,
        jobs: None,
    })
}

/// The vowels the control sweeps reach.
fn vowels(quick: bool) -> &'static [&'static str] {
    if quick {
        &["a", "i", "o"]
    } else {
        &["a", "i", "u", "e", "o"]
    }
}

/// The simulator of `glossa reach` (level 1, contact on) at its rest equilibrium, with its
/// tract extractor and rest state.
struct Tract {
    sim: crate::sim::Simulator,
    ex: Extractor,
    rest_q: Vec<f64>,
}

impl Tract {
    fn new() -> Result<Tract> {
        let mut sim = reach_simulator([true; N_UNITS], None)?;
        let rest_q = rest_state(&mut sim)?;
        let ex = Extractor::new(sim.model());
        Ok(Tract { sim, ex, rest_q })
    }

    /// F1–F3 of the equilibrium of `act` settled from rest.
    fn formants_of(&mut self, act: &[f64; N_UNITS], vowel: &str) -> Result<[f64; 3]> {
        self.sim.set_q(&self.rest_q);
        settle(&mut self.sim, &[0.0; N_UNITS], act)?;
        f123(&self.sim, &self.ex, &lip_tube(Some(vowel))?)
    }

    /// F1–F3 of each vowel target's own equilibrium (the references).
    fn targets(&mut self, vowels: &[&str]) -> Result<Vec<[f64; 3]>> {
        vowels
            .iter()
            .map(|v| self.formants_of(&vowel_pattern(v)?, v))
            .collect()
    }
}

/// Feedback threshold TH: mean D to the vowel targets and mean wall time per reach from rest.
pub fn threshold_sweep(ctx: &mut Context, quick: bool) -> Result<Vec<Row>> {
    let pm = ctx.model()?.clone();
    let vowels = vowels(quick);
    let mut tract = Tract::new()?;
    let reference = tract.targets(vowels)?;
    let ths: &[f64] = if quick {
        &[0.2, 0.1, 0.05, 0.02]
    } else {
        &[0.2, 0.1, 0.05, 0.02, 0.01]
    };
    let mut rows = Vec::new();
    for &th in ths {
        let (mut d, mut ms, mut f) = (0.0, 0.0, Vec::new());
        for v in vowels {
            let r = reach_vowel(&pm, v, [true; N_UNITS], th, None, None)?;
            d += r.distance_cm / vowels.len() as f64;
            ms += r.ms / vowels.len() as f64;
            f.push(tract.formants_of(&r.activations, v)?);
        }
        rows.push(Row {
            sweep: "controller threshold",
            setting: format!("TH {th} cm (D to vowel targets; ms per reach)"),
            error_cm: d,
            formants: Some(FormantError::between(&f, &reference)),
            ms,
            reference: false,
        });
    }
    Ok(rows)
}

/// Feedforward hidden size H (thesis: 5, 10, 15, 20, 25; best 20): train on the 70 % split, then
/// mean D of the simulated prediction on (up to `n_targets` of) the held-out 30 %; formant error
/// of the simulated prediction for the vowel targets (the held-out postures are no vowels).
pub fn hidden_sweep(ctx: &mut Context, quick: bool) -> Result<Vec<Row>> {
    let pm = ctx.model()?.clone();
    let recs = ctx.records()?.to_vec();
    let pairs = corpus_pairs(&recs, &pm);
    let base = TrainOptions {
        max_epochs: if quick { 400 } else { 2000 },
        ..Default::default()
    };
    let hidden = [5, 10, 15, 20, 25];
    let (trained, test) = learn(&pairs, &[], &hidden, &base, 1)?;
    let n_targets = if quick { 40 } else { 300 };
    let targets: Vec<_> = test
        .iter()
        .take(n_targets)
        .filter_map(|p| {
            recs.iter()
                .find(|r| Some(r.index) == p.index)
                .map(|r| r.posture())
        })
        .collect();
    let vowels = vowels(quick);
    let mut tract = Tract::new()?;
    let reference = tract.targets(vowels)?;
    let vowel_targets = vowels
        .iter()
        .map(|v| load_target(v))
        .collect::<Result<Vec<_>>>()?;
    let mut rows = Vec::new();
    for t in &trained {
        let Tract { sim, ex, rest_q } = &mut tract;
        let d: f64 = targets
            .iter()
            .map(|target| feedforward(sim, rest_q, &pm, &t.net, target).2)
            .sum::<f64>()
            / targets.len().max(1) as f64;
        let mut f = Vec::new();
        for (v, target) in vowels.iter().zip(&vowel_targets) {
            feedforward(sim, rest_q, &pm, &t.net, target);
            f.push(f123(sim, ex, &lip_tube(Some(v))?)?);
        }
        rows.push(Row {
            sweep: "feedforward hidden size",
            setting: format!(
                "H {} (test RMS {:.4}; ms = training)",
                t.net.hidden, t.test_rms
            ),
            error_cm: d,
            formants: Some(FormantError::between(&f, &reference)),
            ms: t.net.report.seconds * 1e3,
            reference: false,
        });
    }
    Ok(rows)
}
