//! Command-line interface: clap (derive), one subcommand per job. Errors print one line, exit 2.
use clap::{Parser, Subcommand};
use std::process::ExitCode;

pub mod acoustics;
pub mod mesh;

#[derive(Debug, Parser)]
#[command(name = "glossa", version, about = "A physiological articulatory model of speech production")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Formants, bandwidths and vowel audio from an area function.
    Acoustics(acoustics::AcousticsArgs),
    /// Import a hexahedral mesh (.node/.elem) and report degenerate and near-inverted elements.
    Mesh(mesh::MeshArgs),
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Acoustics(a) => acoustics::run(a),
        Command::Mesh(a) => mesh::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("glossa: {e}");
            ExitCode::from(2)
        }
    }
}
