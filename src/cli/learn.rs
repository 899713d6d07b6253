//! `glossa learn`: the feedforward mapping of thesis §4.3 (Fig. 4.5) from a corpus and
//! optionally the feedback loop's (activation, posture) pairs, hidden sizes compared as §5.2.
//!
//! The network is stored inside the posture model file (version 2, `mapping.feedforward`),
//! whose PCA basis defines its inputs; learning again replaces it (and drops the mappings
//! adapted from the old one). `--adapt COND` runs the adaptation experiment of §5.4 instead.
use crate::cli::default_model::default_corpus_dir;
use crate::cli::reach::{load_named, parse_perturb, reach_simulator};
use crate::control::adapt;
use crate::control::adapt::AdaptRow;
use crate::control::ambiguity::{ambiguity, per_unit_rms, Ambiguity};
use crate::control::feedback::FeedbackOptions;
use crate::control::network::{split, FineTune, Network, TrainOptions};
use crate::control::targets::load_target;
use crate::control::ReachOptions;
use crate::error::{GlossaError, Result};
use crate::muscle::units::{N_UNITS, UNIT_NAMES};
use crate::posture::corpus::{read_corpus, Record};
use crate::posture::model_file::{PostureModel, K};
use crate::posture::pca::{from_pca_vector, DIM};
use crate::posture::Posture;
use clap::Args;
use nalgebra::Vector3;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Learn the feedforward mapping (6-D PCA target → 18 activations) from simulations.
///
/// Examples:
///   glossa learn                       (the default model and its corpus, runs/demo/)
///   glossa learn --corpus runs/c2k --model m.json --hidden 20 --history-csv reach-i.csv
///   glossa learn --adapt jaw:0,-5,0 --targets a,i,u,e,o
#[derive(Debug, Args)]
pub struct LearnArgs {
    /// Corpus directory written by `glossa corpus` (default: the default model's, runs/demo/corpus).
    #[arg(long)]
    pub corpus: Option<PathBuf>,
    /// Posture model file: its PCA defines the network's inputs and the mapping is stored in it
    /// (default: runs/demo/posture-model.json, built on first use).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Hidden sizes to compare (thesis: 5,10,15,20,25; best 20).
    #[arg(long, value_delimiter = ',', default_value = "5,10,15,20,25")]
    pub hidden: Vec<usize>,
    /// Keep this hidden size instead of the lowest test error.
    #[arg(long)]
    pub keep: Option<usize>,
    /// Write the posture model with the mapping here instead of back into --model.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Seed of the 70/30 split and of the training.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Maximum training epochs (early stopping usually ends sooner).
    #[arg(long, default_value_t = 2000)]
    pub epochs: usize,
    /// Feedback-loop histories (`glossa reach --history-csv`) added to the training data.
    #[arg(long)]
    pub history_csv: Vec<PathBuf>,
    /// Adaptation experiment (thesis §5.4) under this perturbation (jaw:FX,FY,FZ, N) instead of
    /// learning: integrated control of --targets under it, fine-tune the mapping from the loop's
    /// pairs, predict again with and without it; the adapted mapping is stored in the model.
    #[arg(long, allow_hyphen_values = true)]
    pub adapt: Option<String>,
    /// Targets of --adapt: vowels and/or CSV files.
    #[arg(long, value_delimiter = ',', default_value = "i,o")]
    pub targets: Vec<String>,
    /// Under --adapt: weight of the fine-tune's L2 pull towards the starting weights.
    #[arg(long, default_value_t = FineTune::default().anchor)]
    pub anchor: f64,
    /// Threshold of the feedback stage under --adapt (cm).
    #[arg(long, default_value_t = 0.05)]
    pub threshold: f64,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// One training pair: the posture's PCA coordinates and the activation pattern, and the corpus
/// index (None for feedback-loop pairs, which are never test targets).
#[derive(Debug, Clone)]
pub struct Pair {
    /// The posture's 6-D PCA coordinates (the network's input).
    pub coords: [f64; K],
    /// The posture.
    pub posture: Posture,
    /// The activation pattern (the network's output).
    pub act: [f64; N_UNITS],
    /// The corpus index, or None for a feedback-loop pair.
    pub index: Option<u64>,
}

/// Pairs of the converged corpus records.
pub fn corpus_pairs(recs: &[Record], pm: &PostureModel) -> Vec<Pair> {
    recs.iter()
        .filter(|r| r.status.converged())
        .map(|r| Pair {
            coords: pm.project(&r.posture()),
            posture: r.posture(),
            act: r.act,
            index: Some(r.index),
        })
        .collect()
}

/// Pairs of a `glossa reach --history-csv` file (columns iteration, accepted, distance_cm, the
/// 18 activations, the 24 posture coordinates in corpus order).
pub fn history_pairs(path: &Path, pm: &PostureModel) -> Result<Vec<Pair>> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| GlossaError::io(&name, e))?;
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate().skip(1) {
        if line.trim().is_empty() {
            continue;
        }
        let v: Vec<f64> = line
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| GlossaError::input(&name, k + 1, "not a number"))?;
        if v.len() != 3 + N_UNITS + DIM {
            return Err(GlossaError::input(
                &name,
                k + 1,
                "expected the columns of glossa reach --history-csv",
            ));
        }
        let act: [f64; N_UNITS] = std::array::from_fn(|u| v[3 + u]);
        let pos: [f64; DIM] = std::array::from_fn(|i| v[3 + N_UNITS + i]);
        out.push(Pair {
            coords: pm.project(&from_pca_vector(&pos)),
            posture: from_pca_vector(&pos),
            act,
            index: None,
        });
    }
    Ok(out)
}

/// One hidden size's result.
pub struct Trained {
    /// The trained network.
    pub net: Network,
    /// Its activation RMS error on the test split.
    pub test_rms: f64,
}

/// Split the corpus pairs 70/30 (seeded), add the extra pairs to the training part, train each
/// hidden size and measure the test error. Returns the results and the test pairs.
pub fn learn(
    corpus: &[Pair],
    extra: &[Pair],
    hidden: &[usize],
    base: &TrainOptions,
    seed: u64,
) -> Result<(Vec<Trained>, Vec<Pair>)> {
    let (tr, te) = split(corpus.len(), 0.3, seed);
    let train: Vec<&Pair> = tr.iter().map(|&i| &corpus[i]).chain(extra).collect();
    let test: Vec<Pair> = te.iter().map(|&i| corpus[i].clone()).collect();
    let xs: Vec<[f64; K]> = train.iter().map(|p| p.coords).collect();
    let ys: Vec<[f64; N_UNITS]> = train.iter().map(|p| p.act).collect();
    let tx: Vec<[f64; K]> = test.iter().map(|p| p.coords).collect();
    let ty: Vec<[f64; N_UNITS]> = test.iter().map(|p| p.act).collect();
    let mut out = Vec::new();
    for &h in hidden {
        let opts = TrainOptions {
            hidden: h,
            seed,
            ..base.clone()
        };
        let mut net = Network::train(&xs, &ys, &opts)?;
        net.test_indices = test.iter().filter_map(|p| p.index).collect();
        let test_rms = net.rms_error(&tx, &ty);
        out.push(Trained { net, test_rms });
    }
    Ok((out, test))
}

/// The corpus of `--corpus`, or of the default model when no --model is given.
pub fn corpus_dir(corpus: &Option<PathBuf>, model: &Option<PathBuf>) -> Result<PathBuf> {
    match (corpus, model) {
        (Some(c), _) => Ok(c.clone()),
        (None, None) => Ok(default_corpus_dir()),
        (None, Some(m)) => Err(GlossaError::Invalid(format!(
            "--corpus: needed with --model {} (the corpus the mapping learns from)",
            m.display()
        ))),
    }
}

/// What `glossa learn --json` prints.
#[derive(Serialize)]
pub struct LearnReport {
    /// Pairs from the converged corpus records.
    pub n_corpus_pairs: usize,
    /// Pairs from the feedback-loop histories.
    pub n_feedback_pairs: usize,
    /// Pairs in the test split.
    pub n_test: usize,
    /// One row per hidden size.
    pub sizes: Vec<SizeReport>,
    /// The hidden size kept.
    pub kept_hidden: usize,
    /// How ambiguous the data is: nearest-posture pairs with different patterns.
    pub ambiguity: Ambiguity,
    /// Per unit: the kept network's test error and the unit's spread.
    pub per_unit: BTreeMap<String, UnitReport>,
    /// The posture model file the mapping was stored in.
    pub out: String,
    /// For the text printer.
    #[serde(skip)]
    text: LearnText,
}

/// One hidden size's training result.
#[derive(Serialize)]
pub struct SizeReport {
    /// Hidden units.
    pub hidden: usize,
    /// Activation RMS error on the test split.
    pub test_rms: f64,
    /// On the training part.
    pub train_rms: f64,
    /// On the validation part (early stopping).
    pub validation_rms: f64,
    /// Epochs run.
    pub epochs: usize,
    /// Training time (s).
    pub seconds: f64,
}

/// One unit's test error in [`LearnReport`].
#[derive(Serialize)]
pub struct UnitReport {
    /// The kept network's RMS error on the unit.
    pub test_rms: f64,
    /// The mean pattern's (the unit's spread in the test split).
    pub sd: f64,
}

/// What only the text printer of `glossa learn` shows.
struct LearnText {
    seed: u64,
    /// The ambiguity example's test and training patterns.
    example: Option<([f64; N_UNITS], [f64; N_UNITS])>,
}

/// What `glossa learn --adapt --json` prints.
#[derive(Serialize)]
pub struct AdaptReport {
    /// The perturbation adapted to.
    pub condition: String,
    /// Feedback-loop pairs the adaptation learned from.
    pub pairs: usize,
    /// Threshold of the feedback stage (cm).
    pub threshold_cm: f64,
    /// One row per target.
    pub targets: Vec<AdaptRow>,
    /// Wall time of the experiment (s).
    pub seconds: f64,
    /// The posture model file the adapted mapping was stored in.
    pub model: String,
}

/// `glossa learn`.
pub fn run(args: &LearnArgs) -> Result<()> {
    if let Some(cond) = &args.adapt {
        return run_adapt(args, cond);
    }
    if args.hidden.is_empty() || args.hidden.contains(&0) {
        return Err(GlossaError::Invalid("--hidden: sizes must be ≥ 1".into()));
    }
    let corpus_path = corpus_dir(&args.corpus, &args.model)?;
    let (model_path, mut pm) = load_named(args.model.as_deref(), false)?;
    let (_, recs) = read_corpus(&corpus_path)?;
    let corpus = corpus_pairs(&recs, &pm);
    let mut extra = Vec::new();
    for p in &args.history_csv {
        extra.extend(history_pairs(p, &pm)?);
    }
    let base = TrainOptions {
        max_epochs: args.epochs,
        ..Default::default()
    };
    let (results, test) = learn(&corpus, &extra, &args.hidden, &base, args.seed)?;
    let pick = match args.keep {
        Some(h) => results
            .iter()
            .position(|r| r.net.hidden == h)
            .ok_or_else(|| GlossaError::Invalid(format!("--keep {h}: not among --hidden")))?,
        None => (0..results.len())
            .min_by(|&a, &b| results[a].test_rms.total_cmp(&results[b].test_rms))
            .unwrap(),
    };
    let net = results[pick].net.clone();
    let rep = learn_report(args, &corpus, extra.len(), &results, &test, &net);
    pm.set_feedforward(net);
    let out = args.out.clone().unwrap_or(model_path);
    pm.save(&out)?;
    let rep = LearnReport {
        out: out.display().to_string(),
        ..rep
    };
    super::print_report(&rep, args.json, print_learn)
}

/// The report of a training: the sizes compared, the data's ambiguity and the kept network's
/// per-unit error (`out` is filled in once the model is saved).
fn learn_report(
    args: &LearnArgs,
    corpus: &[Pair],
    n_extra: usize,
    results: &[Trained],
    test: &[Pair],
    net: &Network,
) -> LearnReport {
    // How ambiguous the data is: nearest-posture pairs with different patterns (notes).
    let (tr, te) = split(corpus.len(), 0.3, args.seed);
    let pa = |idx: &[usize]| -> Vec<(Posture, [f64; N_UNITS])> {
        idx.iter()
            .map(|&i| (corpus[i].posture, corpus[i].act))
            .collect()
    };
    let (train_pa, test_pa) = (pa(&tr), pa(&te));
    let amb = ambiguity(&train_pa, &test_pa, 0.02);
    let example = amb
        .example
        .map(|(i, j, _, _)| (test_pa[i].1, train_pa[j].1));
    LearnReport {
        n_corpus_pairs: corpus.len(),
        n_feedback_pairs: n_extra,
        n_test: test.len(),
        sizes: results.iter().map(size_report).collect(),
        kept_hidden: net.hidden,
        ambiguity: amb,
        per_unit: per_unit(test, net),
        out: String::new(),
        text: LearnText {
            seed: args.seed,
            example,
        },
    }
}

fn size_report(r: &Trained) -> SizeReport {
    SizeReport {
        hidden: r.net.hidden,
        test_rms: r.test_rms,
        train_rms: r.net.report.train_rms,
        validation_rms: r.net.report.validation_rms,
        epochs: r.net.report.epochs_run,
        seconds: r.net.report.seconds,
    }
}

/// Per unit: the network's test error, and the mean pattern's (the unit's spread).
fn per_unit(test: &[Pair], net: &Network) -> BTreeMap<String, UnitReport> {
    let truth: Vec<[f64; N_UNITS]> = test.iter().map(|p| p.act).collect();
    let pred: Vec<[f64; N_UNITS]> = test.iter().map(|p| net.predict(&p.coords)).collect();
    let mean: [f64; N_UNITS] =
        std::array::from_fn(|u| truth.iter().map(|t| t[u]).sum::<f64>() / truth.len() as f64);
    let unit_rms = per_unit_rms(&pred, &truth);
    let unit_sd = per_unit_rms(&vec![mean; truth.len()], &truth);
    UNIT_NAMES
        .iter()
        .enumerate()
        .map(|(u, n)| {
            let r = UnitReport {
                test_rms: unit_rms[u],
                sd: unit_sd[u],
            };
            (n.to_string(), r)
        })
        .collect()
}

/// The text printer of `glossa learn`.
fn print_learn(r: &LearnReport) {
    println!(
        "{} corpus pairs + {} feedback pairs; test split {} (30%, seed {})",
        r.n_corpus_pairs, r.n_feedback_pairs, r.n_test, r.text.seed
    );
    println!("  H   test RMS  train RMS  epochs  seconds");
    for s in &r.sizes {
        println!(
            "{:3}   {:.5}    {:.5}   {:5}  {:7.2}",
            s.hidden, s.test_rms, s.train_rms, s.epochs, s.seconds
        );
    }
    let amb = &r.ambiguity;
    println!(
        "nearest training posture of each test posture: mean D {:.4} cm, activation RMS {:.4}; {} within {} cm, activation RMS {:.4}",
        amb.nn_distance_cm, amb.nn_activation_rms, amb.n_close, amb.close_cm, amb.close_activation_rms
    );
    println!(
        "per-unit test RMS of H = {} (spread of the unit in the test split):",
        r.kept_hidden
    );
    for n in UNIT_NAMES {
        if let Some(u) = r.per_unit.get(n) {
            println!("  {n:4} {:.4} ({:.4})", u.test_rms, u.sd);
        }
    }
    if let (Some((_, _, d, e)), Some((test, train))) = (amb.example, &r.text.example) {
        println!("  e.g. D = {d:.4} cm, activation RMS {e:.4}:");
        println!("    test  {}", crate::cli::format_activations(test));
        println!("    train {}", crate::cli::format_activations(train));
    }
    println!("kept H = {} → mapping stored in {}", r.kept_hidden, r.out);
}

/// `glossa learn --adapt COND`: the adaptation experiment (see [`adapt::experiment`]).
fn run_adapt(args: &LearnArgs, cond: &str) -> Result<()> {
    let (force, targets) = adapt_request(args, cond)?;
    let condition = adapt::condition(&force);
    let (model_path, mut pm) = load_named(args.model.as_deref(), args.model.is_none())?;
    let name = model_path.display().to_string();
    let base = pm.feedforward(&name)?.clone();
    let mut perturbed = reach_simulator([true; N_UNITS], Some(force))?;
    let mut plain = reach_simulator([true; N_UNITS], None)?;
    let fb = FeedbackOptions {
        reach: ReachOptions {
            threshold: args.threshold,
            ..Default::default()
        },
        ..Default::default()
    };
    let tune = FineTune {
        seed: args.seed,
        anchor: args.anchor,
        ..Default::default()
    };
    let t0 = std::time::Instant::now();
    let (net, rows, n_pairs) = adapt::experiment(
        &mut perturbed,
        &mut plain,
        &pm,
        &base,
        &targets,
        args.threshold,
        &fb,
        &tune,
    )?;
    let seconds = t0.elapsed().as_secs_f64();
    pm.set_adapted(crate::posture::model_file::AdaptedMapping {
        condition: condition.clone(),
        pairs: n_pairs as u64,
        network: net,
    });
    let out = args.out.clone().unwrap_or(model_path);
    pm.save(&out)?;
    let rep = AdaptReport {
        condition,
        pairs: n_pairs,
        threshold_cm: args.threshold,
        targets: rows,
        seconds,
        model: out.display().to_string(),
    };
    super::print_report(&rep, args.json, print_adapt)
}

/// Named posture targets.
type Targets = Vec<(String, Posture)>;

/// The checked request of `--adapt`: the force and the named targets.
fn adapt_request(args: &LearnArgs, cond: &str) -> Result<(Vector3<f64>, Targets)> {
    if !(args.threshold > 0.0) || !args.threshold.is_finite() {
        return Err(GlossaError::Invalid(format!(
            "--threshold {}: must be a positive number of cm",
            args.threshold
        )));
    }
    if !(args.anchor >= 0.0) || !args.anchor.is_finite() {
        return Err(GlossaError::Invalid(format!(
            "--anchor {}: must be a non-negative number",
            args.anchor
        )));
    }
    let force = parse_perturb(cond)?;
    let targets = args
        .targets
        .iter()
        .map(|t| Ok((t.clone(), load_target(t)?)))
        .collect::<Result<Vec<_>>>()?;
    if targets.is_empty() {
        return Err(GlossaError::Invalid("--targets: none given".into()));
    }
    Ok((force, targets))
}

/// The text printer of `glossa learn --adapt`.
fn print_adapt(r: &AdaptReport) {
    println!(
        "adaptation to {}: {} feedback-loop pairs from {} targets (TH {} cm), {:.1} s",
        r.condition,
        r.pairs,
        r.targets.len(),
        r.threshold_cm,
        r.seconds
    );
    println!(
        "feedforward D (cm): without the force (base / practised) | under it: practised, integrated (its), adapted | adapted without it"
    );
    for t in &r.targets {
        println!(
            "{:8}  {:.4} / {:.4}  |  {:.4}  {:.4} ({:3})  {:.4}  |  {:.4}",
            t.name,
            t.unperturbed_base_cm,
            t.unperturbed_practised_cm,
            t.perturbed_before_cm,
            t.integrated_cm,
            t.feedback_iterations,
            t.perturbed_after_cm,
            t.unperturbed_adapted_cm
        );
    }
    println!(
        "adapted mapping stored in {} (used by glossa reach --perturb {})",
        r.model, r.condition
    );
}
