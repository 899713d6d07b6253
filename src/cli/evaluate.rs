//! `glossa evaluate`: the open-set evaluation of thesis §5.2–5.3 (Fig. 5.7–5.10) — for each
//! held-out test record (never seen in training), feedforward → simulate from rest → D
//! (Eq. 4.5) against the record's posture; integrated control refines where D > TH; optionally
//! the feedback loop from rest on a subset, for the wall-time comparison.
use crate::cli::learn::corpus_dir;
use crate::cli::reach::{load_named, reach_simulator};
use crate::control::distribution_plot::distribution_svg;
use crate::control::feedback::{self, FeedbackOptions};
use crate::control::integrated::{self, distribution_csv, rest_state, Summary};
use crate::control::network::Network;
use crate::control::open_set::dense_targets;
use crate::error::{GlossaError, Result};
use crate::muscle::units::N_UNITS;
use crate::posture::corpus::read_corpus;
use crate::posture::model_file::PostureModel;
use crate::posture::Posture;
use crate::record::Recorder;
use crate::sim::Simulator;
use clap::{Args, ValueEnum};
use serde::Serialize;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Which targets (see `control::open_set`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OpenSet {
    /// The network's held-out 30% of the corpus.
    HeldOut,
    /// The held-out records farther than --far-cm from rest.
    Far,
    /// New patterns at higher levels with more units than the corpus (never trained on).
    Dense,
}

/// Open-set evaluation of the feedforward mapping and of integrated control.
///
/// Examples:
///   glossa evaluate --json                     (the default model, runs/demo/)
///   glossa evaluate --corpus runs/c2k --model m.json --threshold 0.25 --n 100 --feedback-n 10
///   glossa evaluate --open-set dense --n 300 --feedback-n 40
#[derive(Debug, Args)]
pub struct EvaluateArgs {
    /// Corpus directory the network was trained on (its test split gives the targets; default:
    /// the default model's).
    #[arg(long)]
    pub corpus: Option<PathBuf>,
    /// Posture model file with its mapping (default runs/demo/posture-model.json, built on
    /// first use).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// A stand-alone network file (the sidecar format of earlier versions) instead of the
    /// model's mapping.
    #[arg(long)]
    pub network: Option<PathBuf>,
    /// Evaluate the model's mapping adapted to this condition (e.g. jaw:0,-5,0) on the
    /// unperturbed plant: the after-effect of adaptation.
    #[arg(long, allow_hyphen_values = true)]
    pub adapted: Option<String>,
    /// Targets: held-out, far (held-out beyond --far-cm from rest) or dense (new patterns).
    #[arg(long, value_enum, default_value = "held-out")]
    pub open_set: OpenSet,
    /// Distance from rest beyond which a held-out target counts as far (cm).
    #[arg(long, default_value_t = 0.16)]
    pub far_cm: f64,
    /// Seed of the dense patterns.
    #[arg(long, default_value_t = 1)]
    pub dense_seed: u64,
    /// Integrated control refines where D > this (cm); also the loop's stopping threshold.
    #[arg(long, default_value_t = 0.16)]
    pub threshold: f64,
    /// Number of targets (default: all of the test split; 300 dense ones).
    #[arg(long)]
    pub n: Option<usize>,
    /// Also run the feedback loop from rest on the first M targets (0 = skip).
    #[arg(long, default_value_t = 0)]
    pub feedback_n: usize,
    /// Iteration cap of the feedback loop.
    #[arg(long, default_value_t = 300)]
    pub max_iterations: usize,
    /// D distribution CSV (histogram + cumulative; default <model>.open-set[-far|-dense].csv);
    /// the plot (SVG, as thesis Fig. 5.8–5.10) is written beside it.
    #[arg(long)]
    pub dist_csv: Option<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// (One frame per target on the iteration timeline: the integrated controller's state.)
    #[command(flatten)]
    pub rec: crate::record::RecordArgs,
}

/// What `glossa evaluate --json` prints.
#[derive(Serialize)]
pub struct EvaluateReport {
    /// Targets evaluated.
    pub n_targets: usize,
    /// Integrated control refines where D > this (cm).
    pub threshold_cm: f64,
    /// Targets the loop refined.
    pub refined: usize,
    /// The feedforward mapping alone.
    pub feedforward: Summary,
    /// Integrated control.
    pub integrated: Summary,
    /// The feedback loop from rest on the first --feedback-n targets, if run.
    pub feedback: Option<Summary>,
    /// Targets the feedback loop ran on.
    pub feedback_n_targets: usize,
    /// No control at all: each target's distance from rest.
    pub rest: Summary,
    /// The D distribution CSV written.
    pub distribution_csv: String,
    /// Its plot (SVG).
    pub distribution_svg: String,
    /// `open-set`, `open-set-far` or `open-set-dense`.
    pub open_set: &'static str,
}

/// Distances (cm) and wall times (ms) per target of one controller.
#[derive(Default)]
struct Series {
    d: Vec<f64>,
    ms: Vec<f64>,
}

impl Series {
    fn push(&mut self, d: f64, ms: f64) {
        self.d.push(d);
        self.ms.push(ms);
    }
    fn summary(&self) -> Summary {
        Summary::of(&self.d, &self.ms)
    }
}

fn check(args: &EvaluateArgs) -> Result<()> {
    if !(args.threshold > 0.0) || !args.threshold.is_finite() {
        return Err(GlossaError::Invalid(format!(
            "--threshold {}: must be a positive number of cm",
            args.threshold
        )));
    }
    if !(args.far_cm >= 0.0) || !args.far_cm.is_finite() {
        return Err(GlossaError::Invalid(format!(
            "--far-cm {}: must be a non-negative number of cm",
            args.far_cm
        )));
    }
    Ok(())
}

/// `glossa evaluate`.
pub fn run(args: &EvaluateArgs) -> Result<()> {
    check(args)?;
    let need_mapping = args.network.is_none() && args.model.is_none();
    let (model_path, pm) = load_named(args.model.as_deref(), need_mapping)?;
    let net = network(args, &pm, &model_path.display().to_string())?;
    let mut sim = reach_simulator([true; N_UNITS], None)?;
    let rest_q = rest_state(&mut sim)?;
    pm.check_rest(&sim.posture(), 1e-3)?;
    let rest_p = sim.posture();
    let targets = targets(args, &net, &mut sim, &rest_q, &rest_p)?;
    let fb = FeedbackOptions {
        reach: crate::control::ReachOptions {
            threshold: args.threshold,
            max_iterations: args.max_iterations,
            enabled: [true; N_UNITS],
        },
        ..Default::default()
    };
    // Baseline for scale: how far each target is from the rest posture (no control at all).
    let rest_d: Vec<f64> = targets.iter().map(|t| rest_p.distance(t)).collect();
    let mut rec = args.rec.open(&sim)?;
    let (ff, it, refined) =
        integrated_all(args, &mut sim, &rest_q, &pm, &net, &targets, &fb, &mut rec)?;
    let mut fbs = Series::default();
    for t in targets.iter().take(args.feedback_n) {
        let t0 = Instant::now();
        sim.set_q(&rest_q);
        let r = feedback::reach(&mut sim, &pm, t, &[0.0; N_UNITS], &fb)?;
        fbs.push(r.distance_cm, t0.elapsed().as_secs_f64() * 1e3);
    }
    crate::record::finish(rec)?;
    let mut series: Vec<(&str, &[f64])> = vec![("feedforward", &ff.d), ("integrated", &it.d)];
    if !fbs.d.is_empty() {
        series.push(("feedback", &fbs.d));
    }
    let open_set = match args.open_set {
        OpenSet::HeldOut => "open-set",
        OpenSet::Far => "open-set-far",
        OpenSet::Dense => "open-set-dense",
    };
    let (csv, svg) = write_distribution(args, &model_path, &series, open_set, targets.len())?;
    let rep = EvaluateReport {
        n_targets: targets.len(),
        threshold_cm: args.threshold,
        refined,
        feedforward: ff.summary(),
        integrated: it.summary(),
        feedback: (!fbs.d.is_empty()).then(|| fbs.summary()),
        feedback_n_targets: fbs.d.len(),
        rest: Summary::of(&rest_d, &[]),
        distribution_csv: csv.display().to_string(),
        distribution_svg: svg.display().to_string(),
        open_set,
    };
    super::print_report(&rep, args.json, print_text)
}

/// The mapping evaluated: a stand-alone network, the model's adapted one, or its feedforward.
fn network(args: &EvaluateArgs, pm: &PostureModel, name: &str) -> Result<Network> {
    Ok(match (&args.network, &args.adapted) {
        (Some(p), _) => {
            let n = Network::load(p)?;
            n.check_model(&pm.rest_coords)
                .map_err(|e| GlossaError::Invalid(format!("{}: {e}", p.display())))?;
            n
        }
        (None, Some(c)) => {
            let c = crate::control::adapt::condition(&crate::cli::reach::parse_perturb(c)?);
            pm.adapted(&c)
                .ok_or_else(|| {
                    GlossaError::Invalid(format!(
                        "{name}: no mapping adapted to {c}; run glossa learn --adapt {c} or glossa reach --mode integrated --perturb {c} --adapt"
                    ))
                })?
                .network
                .clone()
        }
        (None, None) => pm.feedforward(name)?.clone(),
    })
}

/// The open set's targets: dense new patterns, or the network's held-out corpus records (those
/// beyond --far-cm from rest for `far`).
fn targets(
    args: &EvaluateArgs,
    net: &Network,
    sim: &mut Simulator,
    rest_q: &[f64],
    rest_p: &Posture,
) -> Result<Vec<Posture>> {
    let targets: Vec<_> = if args.open_set == OpenSet::Dense {
        let n = args.n.unwrap_or(300);
        dense_targets(sim, rest_q, n, args.dense_seed)
            .into_iter()
            .map(|(_, p)| p)
            .collect()
    } else {
        let dir = corpus_dir(&args.corpus, &args.model)?;
        let (_, recs) = read_corpus(&dir)?;
        let by_index: HashMap<u64, usize> =
            recs.iter().enumerate().map(|(k, r)| (r.index, k)).collect();
        let far = args.open_set == OpenSet::Far;
        let n = args.n.unwrap_or(net.test_indices.len());
        net.test_indices
            .iter()
            .filter_map(|i| by_index.get(i).map(|&k| recs[k].posture()))
            .filter(|p| !far || rest_p.distance(p) > args.far_cm)
            .take(n)
            .collect()
    };
    if targets.is_empty() {
        return Err(GlossaError::Invalid(
            "no test targets: the network's held-out records are not in this corpus (or none is beyond --far-cm)".into(),
        ));
    }
    Ok(targets)
}

/// Integrated control of every target from rest, one recording frame each: the feedforward and
/// the integrated series, and how many targets the loop refined.
#[allow(clippy::too_many_arguments)]
fn integrated_all(
    args: &EvaluateArgs,
    sim: &mut Simulator,
    rest_q: &[f64],
    pm: &PostureModel,
    net: &Network,
    targets: &[Posture],
    fb: &FeedbackOptions,
    rec: &mut Option<Recorder>,
) -> Result<(Series, Series, usize)> {
    let (mut ff, mut it, mut refined) = (Series::default(), Series::default(), 0);
    for (k, t) in targets.iter().enumerate() {
        let o = integrated::reach(sim, rest_q, pm, net, t, args.threshold, fb)?;
        if let Some(r) = rec.as_mut() {
            // The simulator holds the outcome's state unless a refinement ended worse than
            // the prediction (then re-settle the kept pattern from rest, rarely needed).
            if sim.posture().distance(&o.posture) > 1e-9 {
                sim.set_q(rest_q);
                crate::control::settle(sim, &[0.0; N_UNITS], &o.activations)?;
            }
            r.record(
                crate::record::Frame::from_sim(sim, &o.activations)
                    .at_iteration(k)
                    .with_target(Some(*t)),
            );
        }
        ff.push(o.feedforward_cm, o.feedforward_ms);
        it.push(o.distance_cm, o.ms);
        refined += o.refined as usize;
    }
    Ok((ff, it, refined))
}

/// The D distribution as CSV (--dist-csv, else beside the model) and its plot beside it.
fn write_distribution(
    args: &EvaluateArgs,
    model_path: &Path,
    series: &[(&str, &[f64])],
    suffix: &str,
    n_targets: usize,
) -> Result<(PathBuf, PathBuf)> {
    let csv_path = args
        .dist_csv
        .clone()
        .unwrap_or_else(|| model_path.with_extension(format!("{suffix}.csv")));
    std::fs::write(&csv_path, distribution_csv(series, 0.02))
        .map_err(|e| GlossaError::io(csv_path.display().to_string(), e))?;
    let svg_path = csv_path.with_extension("svg");
    let title = format!(
        "open set ({suffix}, {n_targets} targets): D after control, integrated TH = {} cm",
        args.threshold
    );
    distribution_svg(series, 0.02, &title, &svg_path)?;
    Ok((csv_path, svg_path))
}

/// The text printer of `glossa evaluate`: one row per controller.
fn print_text(r: &EvaluateReport) {
    println!(
        "{} held-out targets, TH = {} cm ({} refined by the loop)",
        r.n_targets, r.threshold_cm, r.refined
    );
    println!("              ≤0.25 cm  ≤0.16 cm  mean D (cm)  ms/target");
    let row = |name: &str, s: &Summary| {
        println!(
            "{name:12}  {:7.1}%  {:7.1}%  {:11.4}  {:9.1}",
            100.0 * s.within_0_25,
            100.0 * s.within_0_16,
            s.mean_cm,
            s.ms_per_target
        )
    };
    row("rest", &r.rest);
    row("feedforward", &r.feedforward);
    row("integrated", &r.integrated);
    if let Some(s) = &r.feedback {
        row(&format!("feedback({})", r.feedback_n_targets), s);
    }
    println!(
        "distribution → {} and {}",
        r.distribution_csv, r.distribution_svg
    );
}
