//! `glossa pca`: the posture space of thesis §4.1–4.2.2 from a corpus — PCA variance table
//! (Table 4.1), reconstruction error (Eq. 4.5), Eq. 4.4 fits with unit increments (Fig. 4.3) and
//! the reference workspaces of Eq. 4.10 — written as one posture model file.
use crate::error::{GlossaError, Result};
use crate::muscle::units::UNIT_NAMES;
use crate::posture::corpus::{read_corpus, CorpusMeta, Record};
use crate::posture::fits::{UnitFit, Workers};
use crate::posture::model_file::{PostureModel, Tag};
use crate::posture::pca::{ErrorStats, Pca};
use crate::posture::workspace::RefWorkspace;
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;

/// PCA of a posture corpus, muscle-function fits and workspaces; writes the posture model.
///
/// Examples:
///   glossa pca --corpus runs/c10k
///   glossa pca --corpus runs/c10k --json --out target/posture/default-level1.json
#[derive(Debug, Args)]
pub struct PcaArgs {
    /// Corpus directory written by `glossa corpus`.
    #[arg(long)]
    pub corpus: PathBuf,
    /// Components kept for the reconstruction error (the model file needs 6).
    #[arg(long, default_value_t = 6)]
    pub components: usize,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Posture model file to write (default target/posture/default-level<L>.json).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Only the PCA (no fits, workspaces or model file; no simulation).
    #[arg(long)]
    pub no_model: bool,
    /// Worker threads for the fits and workspaces (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
}

/// What `glossa pca --json` prints.
#[derive(Serialize)]
pub struct PcaReport {
    /// Each component's share of the variance, largest first.
    pub explained_variance_ratio: Vec<f64>,
    /// The components' variances (cm²).
    pub variances_cm2: Vec<f64>,
    /// Components kept for the reconstruction error.
    pub components_kept: usize,
    /// Eq. 4.5 distance of each posture to its reconstruction (cm).
    pub reconstruction_error_cm: ErrorStats,
    /// Converged postures the PCA is of.
    pub postures: usize,
    /// Records in the corpus.
    pub records: usize,
    /// With the model: the Eq. 4.4 muscle-function fits.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fits: Option<Vec<UnitFit>>,
    /// With the model: the reference workspaces of Eq. 4.10.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub workspaces: Option<Vec<WorkspaceReport>>,
    /// With the model: the posture model file written.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// For the text printer: the corpus and whether a model was asked for.
    #[serde(skip)]
    text: TextOnly,
}

/// A reference workspace: its origin in 6-D PCA coordinates and the units whose solve failed.
#[derive(Serialize)]
pub struct WorkspaceReport {
    /// The workspace's name.
    pub name: String,
    /// Its centre (6-D PCA coordinates).
    pub origin: [f64; 6],
    /// Units whose incremented solve failed (indices).
    pub failed: Vec<usize>,
}

/// What only the text printer shows.
struct TextOnly {
    corpus: String,
    no_model: bool,
}

/// `glossa pca`.
pub fn run(args: &PcaArgs) -> Result<()> {
    let k = args.components;
    if !(1..=24).contains(&k) {
        return Err(GlossaError::Invalid(format!(
            "--components {k}: must lie in 1..=24"
        )));
    }
    let (meta, recs) = read_corpus(&args.corpus)?;
    let data: Vec<[f64; 24]> = recs
        .iter()
        .filter(|r| r.status.converged())
        .map(|r| r.pos)
        .collect();
    let pca = Pca::fit(&data)?;
    let model = if !args.no_model && k == 6 {
        Some(build_model(args, &meta, &recs)?)
    } else {
        None
    };
    let (fits, workspaces, path) = match model {
        Some((m, out)) => (
            Some(m.fits),
            Some(m.workspaces.into_iter().map(workspace_report).collect()),
            Some(out.display().to_string()),
        ),
        None => (None, None, None),
    };
    let rep = PcaReport {
        explained_variance_ratio: pca.explained_ratio(),
        reconstruction_error_cm: pca.reconstruction_error(&data, k),
        variances_cm2: pca.variances,
        components_kept: k,
        postures: data.len(),
        records: recs.len(),
        fits,
        workspaces,
        model: path,
        text: TextOnly {
            corpus: args.corpus.display().to_string(),
            no_model: args.no_model,
        },
    };
    super::print_report(&rep, args.json, print_text)
}

/// Fits, workspaces and the posture model file, written to --out (or the default path).
fn build_model(
    args: &PcaArgs,
    meta: &CorpusMeta,
    recs: &[Record],
) -> Result<(PostureModel, PathBuf)> {
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let w = Workers::new(meta.level, jobs)?;
    let tag = Tag {
        speaker: meta.speaker.clone(),
        level: meta.level,
        material: meta.material.clone(),
    };
    let m = PostureModel::build(&w, recs, tag, meta.seed)?;
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!("target/posture/default-level{}.json", meta.level))
    });
    m.save(&out)?;
    Ok((m, out))
}

fn workspace_report(w: RefWorkspace) -> WorkspaceReport {
    WorkspaceReport {
        name: w.name,
        origin: w.origin,
        failed: w.failed,
    }
}

/// The text printer of `glossa pca`: the variance table (Table 4.1), the reconstruction error
/// and, with the model, the fits and the workspaces.
fn print_text(r: &PcaReport) {
    println!(
        "PCA of {} converged postures ({} records) from {}",
        r.postures, r.records, r.text.corpus
    );
    println!("component  variance (cm²)  VC (%)  AVC (%)");
    let mut acc = 0.0;
    let rows = r.variances_cm2.iter().zip(&r.explained_variance_ratio);
    for (c, (v, ratio)) in rows.enumerate().take(12) {
        acc += ratio;
        println!(
            "C{:<9} {:>13.6}  {:>6.2}  {:>7.2}",
            c + 1,
            v,
            100.0 * ratio,
            100.0 * acc
        );
    }
    let err = &r.reconstruction_error_cm;
    println!(
        "reconstruction error with {} components (Eq. 4.5): mean {:.4} cm, sd {:.4} cm, max {:.4} cm",
        r.components_kept, err.mean, err.sd, err.max
    );
    match (&r.fits, &r.workspaces, &r.model) {
        (Some(fits), Some(ws), Some(out)) => print_model(fits, ws, out),
        _ if !r.text.no_model => println!("(model file needs --components 6; not written)"),
        _ => {}
    }
}

/// The fits (Eq. 4.4) and the reference workspaces of a posture model, and where it went.
fn print_model(fits: &[UnitFit], workspaces: &[WorkspaceReport], out: &str) {
    println!("\nmuscle-function fits ML = x ln(y a + 1) (Eq. 4.4), ML from the rest equilibrium");
    println!("unit         x            y     rms (cm)  unit incr.  points");
    for f in fits {
        println!(
            "{:<5} {:>10.5} {:>12.4} {:>12.2e} {:>11.5} {:>7}",
            f.unit, f.x, f.y, f.rms, f.unit_increment, f.points
        );
    }
    println!("\nreference workspaces (origin in 6-D PCA coordinates)");
    for w in workspaces {
        let o: Vec<String> = w.origin.iter().map(|v| format!("{v:+.3}")).collect();
        let failed: Vec<&str> = w.failed.iter().map(|&u| UNIT_NAMES[u]).collect();
        println!(
            "{:<11} [{}]{}",
            w.name,
            o.join(", "),
            if failed.is_empty() {
                String::new()
            } else {
                format!("  failed: {}", failed.join(" "))
            }
        );
    }
    println!("\nposture model written to {out}");
}
