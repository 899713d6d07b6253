//! The `glossa` command line: one subcommand per job (see `glossa --help`).
use std::process::ExitCode;

fn main() -> ExitCode {
    glossa::cli::main()
}
