//! `glossa tui`: the interactive dashboard, or with `--script` the same session without a
//! terminal, printing each state as a JSON line.
use crate::error::{GlossaError, Result};
use clap::Args;

/// Interactive terminal dashboard: midsagittal view, activations, distance to a target gesture,
/// solver statistics, the F1–F2 plane and formant targets.
///
/// Examples:
///   glossa tui
///   glossa tui --script session.txt
///   glossa tui --vowel-space runs/vowel-space
#[derive(Debug, Args)]
pub struct TuiArgs {
    /// Mesh level: 1 = 240 elements; each level halves the spacing.
    #[arg(long, default_value_t = 1)]
    pub level: u32,
    /// Run the actions in FILE (one per line) without a terminal; print each state as JSON.
    #[arg(long, value_name = "FILE")]
    pub script: Option<String>,
    /// Posture-model file (with its feedforward mapping) for the feedback / feedforward /
    /// integrated controllers (default: runs/demo/posture-model.json, what `glossa demo` caches).
    #[arg(long, value_name = "FILE")]
    pub model: Option<std::path::PathBuf>,
    /// Start with this 12-point target CSV selected (the format of `glossa reach --target`).
    #[arg(long, value_name = "FILE.csv")]
    pub target: Option<String>,
    /// Record the session from the start (`s` starts/stops recording interactively).
    #[arg(long, value_name = "FILE.rrd")]
    pub record: Option<String>,
    /// The reachable vowel space of the F1–F2 panel and the auditory loop's table: a
    /// `glossa vowel-space --out` directory (its samples.csv), a samples CSV, or a
    /// `glossa vowel-space --json` report (hull only; the table is then sampled). Default: the
    /// table `glossa reach --formants` reads (data/vowel-space/table.csv), else
    /// runs/demo/vowel-space if an earlier reach built it, else a small sample drawn in the
    /// background.
    #[arg(long, value_name = "PATH")]
    pub vowel_space: Option<std::path::PathBuf>,
    /// Postures of the background vowel-space sample (4 lip tubes each).
    #[arg(long, value_name = "N", default_value_t = crate::tui::vowels::SAMPLE_POSTURES)]
    pub vowel_space_n: u64,
}

/// `glossa tui`.
pub fn run(args: &TuiArgs) -> Result<()> {
    if !(1..=4).contains(&args.level) {
        return Err(GlossaError::Invalid(format!(
            "--level {}: must lie in 1..=4",
            args.level
        )));
    }
    if !(40..=100_000).contains(&args.vowel_space_n) {
        return Err(GlossaError::Invalid(format!(
            "--vowel-space-n {}: must lie in 40..=100000 (the target generator needs about 40 postures)",
            args.vowel_space_n
        )));
    }
    let vowel_space = match &args.vowel_space {
        Some(p) => Some(crate::tui::vowels::load_input(p)?),
        None => crate::tui::vowels::default_input(),
    };
    let opts = crate::tui::Options {
        vowel_space,
        sample_postures: args.vowel_space_n,
        model: args.model.clone(),
        target: args.target.clone(),
        record: args
            .record
            .as_deref()
            .map(crate::record::resolve_path)
            .transpose()?,
    };
    // Check the target file before the terminal is taken over.
    opts.startup_actions()?;
    match &args.script {
        Some(path) => crate::tui::script::run(path, args.level, &opts),
        None => crate::tui::term::run(args.level, &opts),
    }
}
