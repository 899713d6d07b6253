//! What several sections share, built on first use and cached in the output folder: the corpus
//! (`corpus/`, resumable), the posture model (`posture-model.json`), and the five vowels reached
//! by the feedback loop from rest (`cache/vowels.json`).
use super::Options;
use crate::cli::reach::{load_model, reach_simulator};
use crate::control::feedback::{self, FeedbackOptions};
use crate::control::targets::{load_target, VOWELS};
use crate::control::{settle, ReachOptions};
use crate::error::{GlossaError, Result};
use crate::model::Model;
use crate::muscle::units::N_UNITS;
use crate::posture::corpus::{read_corpus, Record};
use crate::posture::fits::Workers;
use crate::posture::model_file::{PostureModel, Tag};
use crate::posture::Posture;
use crate::sim::Simulator;
use crate::system::build::EffectOptions;
use std::time::Instant;

/// Threshold of the vowel reaches (cm): the project's accuracy target, below the thesis's D.
pub const VOWEL_THRESHOLD: f64 = 0.05;

/// One vowel reached from rest (feedback loop, all units, contact on).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct VowelRun {
    /// The vowel (`a`, `i`, …).
    pub vowel: String,
    /// Its target posture.
    pub target: Posture,
    /// The activations the loop found.
    pub activations: [f64; N_UNITS],
    /// The posture reached.
    pub posture: Posture,
    /// Eq. 4.5 distance to the target (cm).
    pub distance_cm: f64,
    /// Simulated candidate patterns.
    pub iterations: usize,
    /// Static solves, probes included.
    pub solves: usize,
    /// Why the loop stopped.
    pub stop: String,
    /// Wall time of the reach (ms).
    pub ms: f64,
    /// (simulation number, D, accepted) of every simulated pattern.
    pub history: Vec<(usize, f64, bool)>,
}

#[derive(serde::Serialize, serde::Deserialize)]
struct CachedVowels {
    key: String,
    runs: Vec<VowelRun>,
}

/// What the sections share, built on first use: the corpus, the posture model, the vowels
/// reached.
pub struct Context {
    /// What to run.
    pub opts: Options,
    records: Option<Vec<Record>>,
    model: Option<PostureModel>,
    vowels: Option<Vec<VowelRun>>,
}

/// The level-1 simulator of the physics sections (default effects, no contact: thesis ch. 2).
pub fn plain_simulator() -> Result<Simulator> {
    Ok(Simulator::new(
        Model::default_model(1)?,
        &EffectOptions::default(),
    ))
}

/// Rest equilibrium under gravity from the undeformed mesh; returns its posture.
pub fn rest(sim: &mut Simulator) -> Result<Posture> {
    sim.reset_to_rest();
    sim.equilibrate(&[0.0; N_UNITS], 0.0)?;
    Ok(sim.posture())
}

impl Context {
    /// An empty context for `opts`.
    pub fn new(opts: Options) -> Context {
        Context {
            opts,
            records: None,
            model: None,
            vowels: None,
        }
    }

    /// Worker threads for the corpus (the option, else the machine's cores).
    pub fn jobs(&self) -> usize {
        self.opts
            .jobs
            .unwrap_or_else(|| {
                std::thread::available_parallelism()
                    .map(|n| n.get())
                    .unwrap_or(1)
            })
            .max(1)
    }

    /// The corpus records (computed with `glossa corpus`'s code, resumable).
    pub fn records(&mut self) -> Result<&[Record]> {
        if self.records.is_none() {
            let dir = self.opts.out.join("corpus");
            crate::cli::corpus::run(&crate::cli::corpus::CorpusArgs {
                checkpoint: 100,
                ..crate::cli::corpus::CorpusArgs::single(
                    dir.clone(),
                    self.opts.corpus_size(),
                    self.opts.seed,
                    Some(self.jobs()),
                )
            })?;
            self.records = Some(read_corpus(&dir)?.1);
        }
        Ok(self.records.as_deref().unwrap())
    }

    /// The posture model of the corpus (PCA, fits, workspaces), built once.
    pub fn model(&mut self) -> Result<&PostureModel> {
        if self.model.is_none() {
            let path = self.opts.out.join("posture-model.json");
            let pm = match load_model(Some(&path)) {
                Ok(pm)
                    if pm.provenance.corpus_seed == self.opts.seed
                        && pm.provenance.corpus_records == self.opts.corpus_size() =>
                {
                    pm
                }
                _ => {
                    let jobs = self.jobs();
                    let seed = self.opts.seed;
                    let recs = self.records()?.to_vec();
                    let tag = Tag {
                        speaker: "default-adult-male".into(),
                        level: 1,
                        material: "neo-hookean".into(),
                    };
                    let pm = PostureModel::build(&Workers::new(1, jobs)?, &recs, tag, seed)?;
                    pm.save(&path)?;
                    pm
                }
            };
            self.model = Some(pm);
        }
        Ok(self.model.as_ref().unwrap())
    }

    /// The five vowels reached from rest at [`VOWEL_THRESHOLD`].
    pub fn vowels(&mut self) -> Result<&[VowelRun]> {
        if self.vowels.is_none() {
            let path = self.opts.out.join("cache").join("vowels.json");
            let key = self.opts.key();
            let cached = std::fs::read_to_string(&path)
                .ok()
                .and_then(|t| serde_json::from_str::<CachedVowels>(&t).ok())
                .filter(|c| c.key == key);
            let runs = match cached {
                Some(c) => c.runs,
                None => {
                    let pm = self.model()?.clone();
                    let runs = VOWELS
                        .iter()
                        .map(|v| reach_vowel(&pm, v, [true; N_UNITS], VOWEL_THRESHOLD, None, None))
                        .collect::<Result<Vec<_>>>()?;
                    let text = serde_json::to_string_pretty(&CachedVowels {
                        key,
                        runs: runs.clone(),
                    })
                    .unwrap();
                    super::write_atomic(&path, &text)?;
                    runs
                }
            };
            self.vowels = Some(runs);
        }
        Ok(self.vowels.as_deref().unwrap())
    }
}

/// Reach a vowel target with the feedback loop: from rest, or from `start` (a pattern settled
/// first), with the given units and an optional jaw force (N).
pub fn reach_vowel(
    pm: &PostureModel,
    vowel: &str,
    units: [bool; N_UNITS],
    threshold: f64,
    force: Option<nalgebra::Vector3<f64>>,
    start: Option<&[f64; N_UNITS]>,
) -> Result<VowelRun> {
    let target = load_target(vowel)?;
    let mut sim = reach_simulator(units, force)?;
    let zero = [0.0; N_UNITS];
    settle(&mut sim, &zero, &zero)?;
    let a0 = start.copied().unwrap_or(zero);
    if start.is_some() {
        settle(&mut sim, &zero, &a0)?;
    }
    let t0 = Instant::now();
    let opts = FeedbackOptions {
        reach: ReachOptions {
            threshold,
            max_iterations: 300,
            enabled: units,
        },
        ..Default::default()
    };
    let r = feedback::reach(&mut sim, pm, &target, &a0, &opts)
        .map_err(|e| GlossaError::Solver(format!("reaching /{vowel}/: {e}")))?;
    Ok(VowelRun {
        vowel: vowel.into(),
        target,
        activations: r.activations,
        posture: r.posture,
        distance_cm: r.distance_cm,
        iterations: r.iterations,
        solves: r.solves,
        stop: r.stop_reason.as_str().into(),
        ms: t0.elapsed().as_secs_f64() * 1e3,
        history: r
            .history
            .iter()
            .map(|h| (h.iteration, h.distance_cm, h.accepted))
            .collect(),
    })
}
