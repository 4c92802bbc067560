//! The `asmw` command line: inspect meshes (and, as the workspace grows, compute spectra,
//! descriptors and matches). Bad input exits 2 with one line naming the file and the fault.

mod describe;
mod info;
mod npy;
mod spectrum;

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
    /// The k smallest eigenpairs of the anisotropic Laplace–Beltrami operator of a mesh.
    #[command(
        after_help = "Examples:\n  asmw spectrum tr_reg_000.off --k 200 --values evals.txt --vectors evecs.npy\n  asmw spectrum scan.ply --k 100 --alpha 10 --theta 0.785"
    )]
    Spectrum(spectrum::SpectrumArgs),
    /// Per-vertex descriptors (ASMWD, HKS, WKS, SGWS, AHKS) to .npy or .csv, in the file's
    /// vertex numbering (NaN rows for vertices removed by repair).
    #[command(
        after_help = "Examples:\n  asmw describe tr_reg_000.off --out d.npy\n  asmw describe scan.ply --descriptor hks --out hks.csv\n  asmw describe a.off --alpha 3,10,30 --angle-range full --out d.npy"
    )]
    Describe(describe::DescribeArgs),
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

    /// Numerical failure (no convergence, singular factorisation): exit code 3.
    pub fn numerical(message: impl std::fmt::Display) -> Self {
        Failure {
            code: 3,
            message: message.to_string(),
        }
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            // One line: clap's first line (what is wrong), without the usage block.
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("invalid arguments");
            let first = first.strip_prefix("error: ").unwrap_or(first);
            eprintln!("asmw: error: {first} (see asmw --help)");
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Info(args) => info::run(&args),
        Command::Spectrum(args) => spectrum::run(&args),
        Command::Describe(args) => describe::run(&args),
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
