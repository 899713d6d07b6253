//! `glossa tui`: the interactive dashboard, or with `--script` the same session without a
//! terminal, printing each state as a JSON line.
use crate::error::{GlossaError, Result};
use clap::Args;

/// Interactive terminal dashboard: midsagittal view, activations, distance to a target gesture,
/// solver statistics.
///
/// Examples:
///   glossa tui
///   glossa tui --script session.txt
#[derive(Debug, Args)]
pub struct TuiArgs {
    /// Mesh level: 1 = 240 elements; each level halves the spacing.
    #[arg(long, default_value_t = 1)]
    pub level: u32,
    /// Run the actions in FILE (one per line) without a terminal; print each state as JSON.
    #[arg(long, value_name = "FILE")]
    pub script: Option<String>,
}

pub fn run(args: &TuiArgs) -> Result<()> {
    if !(1..=4).contains(&args.level) {
        return Err(GlossaError::Invalid(format!(
            "--level {}: must lie in 1..=4",
            args.level
        )));
    }
    match &args.script {
        Some(path) => crate::tui::script::run(path, args.level),
        None => crate::tui::term::run(args.level),
    }
}
