//! Command-line interface: clap (derive), one subcommand per job. Errors print one line, exit 2.
#![warn(missing_docs)]
use clap::{Parser, Subcommand};
use std::process::ExitCode;

pub mod acoustics;
pub mod bench;
pub mod bench_report;
pub mod corpus;
pub mod default_model;
pub mod demo;
pub mod evaluate;
pub mod learn;
pub mod mesh;
pub mod muscles;
pub mod pca;
// Exempt from the missing-docs lint until its items are documented.
#[allow(missing_docs)]
pub mod reach;
pub mod reach_area;
pub mod reach_formants;
pub mod record_flags;
pub mod record_replay;
pub mod reproduce;
pub mod run;
// Exempt from the missing-docs lint until its items are documented.
#[allow(missing_docs)]
pub mod simulate;
pub mod speak;
pub mod study;
pub mod tui;
pub mod vowel_space;

#[derive(Debug, Parser)]
#[command(
    name = "glossa",
    version,
    about = "A physiological articulatory model of speech production"
)]
/// The command line: one subcommand per job.
pub struct Cli {
    #[command(subcommand)]
    /// The job.
    pub command: Command,
}

#[derive(Debug, Subcommand)]
/// The subcommands.
pub enum Command {
    /// Drive the model to equilibrium under an activation pattern (static or dynamic).
    Simulate(simulate::SimulateArgs),
    /// List the 18 muscle control units, their fibres and F_max.
    Muscles(muscles::MusclesArgs),
    /// Benchmark equilibria and time steps.
    Bench(bench::BenchArgs),
    /// Formants, bandwidths and vowel audio from an area function.
    Acoustics(acoustics::AcousticsArgs),
    /// Import a hexahedral mesh (.node/.elem) and report degenerate and near-inverted elements.
    Mesh(mesh::MeshArgs),
    /// Interactive terminal dashboard (or a scripted session with --script).
    Tui(tui::TuiArgs),
    /// Run a scene file: model, effects, activation schedule, solver, outputs (data/scenes/).
    Run(run::RunArgs),
    /// Posture corpus for the PCA (thesis §4.1.2): sampled patterns to equilibrium, resumable.
    Corpus(corpus::CorpusArgs),
    /// PCA of a corpus, muscle-function fits and workspaces (thesis §4.1, §4.2.2): posture model.
    Pca(pca::PcaArgs),
    /// End to end on the default speaker: corpus, posture model, the five vowels, audio, summary.
    Demo(demo::DemoArgs),
    /// Studies: what accuracy costs in time (mesh level, tolerance, u-P, dt, settling, PCA).
    Study(study::StudyArgs),
    /// Regenerate the thesis's tables and figures into one report (resumable).
    Reproduce(reproduce::ReproduceArgs),
    /// Reach a 12-point posture target by feedback error learning (thesis Fig. 4.4) or a QP inverse.
    Reach(reach::ReachArgs),
    /// Learn the feedforward mapping (6-D PCA target → 18 activations, thesis §4.3) from simulations.
    Learn(learn::LearnArgs),
    /// Open-set evaluation of feedforward and integrated control (thesis §5.2–5.3, Fig. 5.7–5.10).
    Evaluate(evaluate::EvaluateArgs),
    /// The reachable vowel space: sampled postures and lip tubes in the F1–F2 plane, with
    /// published vowel means and their coverage.
    VowelSpace(vowel_space::VowelSpaceArgs),
    /// Say a phoneme string ("a k a") or a score: gestures in time, dynamics with contact, audio.
    Speak(speak::SpeakArgs),
}

/// Non-zero activations as `GGp=0.2 MH=0.1`, or `none`.
pub fn format_activations(act: &[f64; crate::muscle::units::N_UNITS]) -> String {
    let active: Vec<String> = crate::muscle::units::UNIT_NAMES
        .iter()
        .zip(act.iter())
        .filter(|(_, a)| **a > 0.0)
        .map(|(n, a)| format!("{n}={a}"))
        .collect();
    if active.is_empty() {
        "none".into()
    } else {
        active.join(" ")
    }
}

/// Print a report: one JSON object with `json`, else through its text printer.
pub fn print_report<T: serde::Serialize>(
    rep: &T,
    json: bool,
    text: impl FnOnce(&T),
) -> crate::error::Result<()> {
    if json {
        let j = serde_json::to_string(rep)
            .map_err(|e| crate::error::GlossaError::Invalid(e.to_string()))?;
        println!("{j}");
    } else {
        text(rep);
    }
    Ok(())
}

/// The reached pattern and lip tube of an inversion, as two text lines.
pub fn print_pattern_and_lips(
    activations: &std::collections::BTreeMap<String, f64>,
    lips: &crate::acoustics::LipTube,
    note: &str,
) {
    let acts: Vec<String> = activations
        .iter()
        .map(|(k, v)| format!("{k}={v:.3}"))
        .collect();
    println!("activations: {}", acts.join(" "));
    println!(
        "lip tube: {:.2} cm² × {:.2} cm{note}",
        lips.area_cm2, lips.length_cm
    );
}

/// Formant frequencies for a text report: "F1 / F2 / …" in whole Hz, at most the first four.
pub(crate) fn hz_list(v: &[f64]) -> String {
    v.iter()
        .take(4)
        .map(|f| format!("{f:.0}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

/// Print a 12-point posture as the text commands do (cm, tip → root, then the lower incisor).
pub fn print_posture(posture: &crate::posture::Posture) {
    println!("posture (cm), tip → root, then lower incisor:");
    for (i, p) in posture.0.iter().enumerate() {
        let label = if i == 11 {
            "incisor".to_string()
        } else {
            format!("T{}", i + 1)
        };
        println!("  {label:>7}  x = {:+7.3}  y = {:+7.3}", p[0], p[1]);
    }
}

/// Run the command line: one line and exit status 2 on bad input or a failed job.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return flag_error(e),
    };
    // A recording's viewer layout is made through the rerun SDK's own threads: start it now,
    // beside the model's loading, rather than beside the first steps of the run; a build
    // without recordings says so before any work.
    let rec = match &cli.command {
        Command::Simulate(a) => Some(&a.rec),
        Command::Demo(a) => Some(&a.rec),
        Command::Reach(a) => Some(&a.rec),
        Command::Evaluate(a) => Some(&a.rec),
        _ => None,
    };
    if rec.is_some_and(|r| r.record.is_some()) {
        if let Err(e) = crate::record::prepare() {
            eprintln!("glossa: {e}");
            return ExitCode::from(2);
        }
    } else if matches!(cli.command, Command::Tui(_)) && crate::record::available().is_ok() {
        // The dashboard may start a recording at any moment (`s`).
        let _ = crate::record::prepare();
    }
    let result = match &cli.command {
        Command::Simulate(a) => simulate::run(a),
        Command::Muscles(a) => muscles::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Acoustics(a) => acoustics::run(a),
        Command::Mesh(a) => mesh::run(a),
        Command::Tui(a) => tui::run(a),
        Command::Run(a) => run::run(a),
        Command::Corpus(a) => corpus::run(a),
        Command::VowelSpace(a) => vowel_space::run(a),
        Command::Pca(a) => pca::run(a),
        Command::Study(a) => study::run_study(a),
        Command::Demo(a) => demo::run(a),
        Command::Reach(a) => reach::run(a),
        Command::Reproduce(a) => reproduce::run_cli(a),
        Command::Learn(a) => learn::run(a),
        Command::Evaluate(a) => evaluate::run(a),
        Command::Speak(a) => speak::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("glossa: {e}");
            ExitCode::from(2)
        }
    }
}

/// A clap error as the one line the bad-input contract asks for ("glossa: PROBLEM (tip …; see
/// 'glossa CMD --help')", exit 2); help and version requests print as clap renders them.
fn flag_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        e.exit();
    }
    // Clap names the subcommand in its usage line only for some errors; else take it from argv.
    let sub = std::env::args()
        .skip(1)
        .find(|a| {
            <Cli as clap::CommandFactory>::command()
                .find_subcommand(a)
                .is_some()
        })
        .map(|a| format!("glossa {a}"))
        .unwrap_or_else(|| "glossa".into());
    eprintln!("glossa: {}", one_line(&e.render().to_string(), &sub));
    ExitCode::from(2)
}

/// Folds clap's multi-line rendering (problem, optional tips, usage, help hint) into one line.
fn one_line(rendered: &str, fallback_command: &str) -> String {
    let mut problem = String::new();
    let mut tips = Vec::new();
    let mut command = fallback_command.to_string();
    let lines = rendered.lines().map(str::trim);
    for line in lines.filter(|l| !l.is_empty() && !l.starts_with("For more information")) {
        if let Some(p) = line.strip_prefix("error: ") {
            problem = p.to_string();
        } else if let Some(t) = line.strip_prefix("tip: ") {
            tips.push(t.to_string());
        } else if let Some(u) = line.strip_prefix("Usage: ") {
            command = u
                .split_whitespace()
                .take_while(|w| !w.starts_with(['[', '<', '-']))
                .collect::<Vec<_>>()
                .join(" ");
        } else {
            // Continuation lines (e.g. the missing required arguments) belong to the problem.
            if !problem.is_empty() && !problem.ends_with(':') {
                problem.push(';');
            }
            problem.push(' ');
            problem.push_str(line);
        }
    }
    let mut out = problem;
    for t in tips {
        out.push_str(&format!("; tip: {t}"));
    }
    out.push_str(&format!(" (see '{command} --help')"));
    out
}

#[cfg(test)]
mod tests {
    use super::one_line;

    #[test]
    fn clap_errors_fold_into_one_line() {
        let r = "error: unexpected argument '--actt' found\n\n  tip: a similar argument exists: '--act'\n\nUsage: glossa simulate --act <ACT>\n\nFor more information, try '--help'.\n";
        assert_eq!(
            one_line(r, "glossa"),
            "unexpected argument '--actt' found; tip: a similar argument exists: '--act' (see 'glossa simulate --help')"
        );
        let r = "error: the following required arguments were not provided:\n  --target <TARGET>\n\nUsage: glossa reach --target <TARGET>\n\nFor more information, try '--help'.\n";
        assert_eq!(
            one_line(r, "glossa"),
            "the following required arguments were not provided: --target <TARGET> (see 'glossa reach --help')"
        );
        let r = "error: invalid value 'x' for '--level <LEVEL>': invalid digit found in string\n\nFor more information, try '--help'.\n";
        assert_eq!(
            one_line(r, "glossa simulate"),
            "invalid value 'x' for '--level <LEVEL>': invalid digit found in string (see 'glossa simulate --help')"
        );
    }
}
