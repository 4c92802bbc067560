//! The `asmw` command line: inspect meshes (and, as the workspace grows, compute spectra,
//! descriptors and matches). Bad input exits 2 with one line naming the file and the fault.

mod info;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Anisotropic spectral shape analysis: mesh inspection, spectra, descriptors, matching.
#[derive(Parser)]
#[command(name = "asmw", version, about, propagate_version = true)]
#[command(
    after_help = "Exit codes: 0 success, 2 bad input (file, format, mesh), 3 numerical failure."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Counts, topology, area and every repair or warning of a mesh file (OFF, OBJ, PLY).
    #[command(after_help = "Examples:\n  asmw info scan.ply\n  asmw info tr_reg_000.off --json")]
    Info(info::InfoArgs),
}

/// A failure of a subcommand: the message and the exit code.
pub struct Failure {
    code: u8,
    message: String,
}

impl Failure {
    /// Bad input: exit code 2.
    pub fn input(message: impl std::fmt::Display) -> Self {
        Failure {
            code: 2,
            message: message.to_string(),
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Info(args) => info::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            // One line, whatever the message holds.
            eprintln!("asmw: error: {}", f.message.replace('\n', " "));
            ExitCode::from(f.code)
        }
    }
}
