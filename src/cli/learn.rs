//! `glossa learn`: the feedforward mapping of thesis §4.3 (Fig. 4.5) from a corpus and
//! optionally the feedback loop's (activation, posture) pairs, hidden sizes compared as §5.2.
//!
//! The network is written to its own file (default: beside the posture model,
//! `<model>.feedforward.json`) rather than into the posture model: the posture model's format is
//! versioned and strictly checked by `PostureModel::load`, and the mapping changes far more
//! often (each adaptation, thesis §3.6, retrains it) than the PCA and workspaces do. The network
//! file records the posture model it belongs to (its rest coordinates) and is refused with
//! another one.
use crate::control::network::{split, Network, TrainOptions};
use crate::error::{GlossaError, Result};
use crate::muscle::units::N_UNITS;
use crate::posture::corpus::{read_corpus, Record};
use crate::posture::model_file::{PostureModel, K};
use crate::posture::pca::{from_pca_vector, DIM};
use clap::Args;
use serde_json::json;
use std::path::{Path, PathBuf};

/// Learn the feedforward mapping (6-D PCA target → 18 activations) from simulations.
///
/// Examples:
///   glossa learn --corpus runs/c2k --model target/posture/default-level1.json
///   glossa learn --corpus runs/c2k --model m.json --hidden 20 --history-csv reach-i.csv
#[derive(Debug, Args)]
pub struct LearnArgs {
    /// Corpus directory written by `glossa corpus`.
    #[arg(long)]
    pub corpus: PathBuf,
    /// Posture model file (its PCA defines the network's inputs).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Hidden sizes to compare (thesis: 5,10,15,20,25; best 20).
    #[arg(long, value_delimiter = ',', default_value = "5,10,15,20,25")]
    pub hidden: Vec<usize>,
    /// Keep this hidden size instead of the lowest test error.
    #[arg(long)]
    pub keep: Option<usize>,
    /// Network file to write (default <model>.feedforward.json).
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
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// One training pair: the posture's PCA coordinates and the activation pattern, and the corpus
/// index (None for feedback-loop pairs, which are never test targets).
#[derive(Debug, Clone)]
pub struct Pair {
    pub coords: [f64; K],
    pub act: [f64; N_UNITS],
    pub index: Option<u64>,
}

/// Pairs of the converged corpus records.
pub fn corpus_pairs(recs: &[Record], pm: &PostureModel) -> Vec<Pair> {
    recs.iter()
        .filter(|r| r.status.converged())
        .map(|r| Pair {
            coords: pm.project(&r.posture()),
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
            act,
            index: None,
        });
    }
    Ok(out)
}

/// Default network path beside the posture model.
pub fn default_network_path(model: &Path) -> PathBuf {
    let stem = model
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "posture".into());
    model.with_file_name(format!("{stem}.feedforward.json"))
}

/// One hidden size's result.
pub struct Trained {
    pub net: Network,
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

pub fn run(args: &LearnArgs) -> Result<()> {
    if args.hidden.is_empty() || args.hidden.contains(&0) {
        return Err(GlossaError::Invalid("--hidden: sizes must be ≥ 1".into()));
    }
    let model_path = args
        .model
        .clone()
        .unwrap_or_else(|| PathBuf::from("target/posture/default-level1.json"));
    let pm = crate::cli::reach::load_model(Some(&model_path))?;
    let (_, recs) = read_corpus(&args.corpus)?;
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
    let mut net = results[pick].net.clone();
    net.posture_rest_coords = pm.rest_coords;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_network_path(&model_path));
    net.save(&out)?;
    if args.json {
        let rows: Vec<_> = results
            .iter()
            .map(|r| {
                json!({
                    "hidden": r.net.hidden,
                    "test_rms": r.test_rms,
                    "train_rms": r.net.report.train_rms,
                    "validation_rms": r.net.report.validation_rms,
                    "epochs": r.net.report.epochs_run,
                    "seconds": r.net.report.seconds,
                })
            })
            .collect();
        println!(
            "{}",
            json!({
                "n_corpus_pairs": corpus.len(),
                "n_feedback_pairs": extra.len(),
                "n_test": test.len(),
                "sizes": rows,
                "kept_hidden": net.hidden,
                "out": out.display().to_string(),
            })
        );
    } else {
        println!(
            "{} corpus pairs + {} feedback pairs; test split {} (30%, seed {})",
            corpus.len(),
            extra.len(),
            test.len(),
            args.seed
        );
        println!("  H   test RMS  train RMS  epochs  seconds");
        for r in &results {
            println!(
                "{:3}   {:.5}    {:.5}   {:5}  {:7.2}",
                r.net.hidden,
                r.test_rms,
                r.net.report.train_rms,
                r.net.report.epochs_run,
                r.net.report.seconds
            );
        }
        println!("kept H = {} → {}", net.hidden, out.display());
    }
    Ok(())
}
