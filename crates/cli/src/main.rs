//! The `asmw` command line: inspect meshes, compute spectra and descriptors, match shapes and
//! draw the results. Bad input exits 2 with one line naming the file and the fault.

mod allocator;
mod config;
mod describe;
mod info;
mod matching;
mod npy;
mod options;
mod progress;
mod spectrum;
mod viz;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Anisotropic spectral shape analysis: mesh inspection, spectra, descriptors, matching.
#[derive(Parser)]
#[command(
    name = "asmw",
    version,
    about,
    propagate_version = true,
    args_override_self = true
)]
#[command(
    after_help = "Options may also come from a TOML file, one table per subcommand, flags winning:\n  asmw --config asmw.toml describe a.off --out a.npy\n  # asmw.toml\n  [describe]\n  k = 150\n  alpha = \"3,10\"\n  [\"viz distance\"]\n  width = 1600\n\nExit codes: 0 success, 2 bad input (file, format, mesh, options), 3 numerical failure."
)]
struct Cli {
    /// Options from a TOML file (a table per subcommand: [describe], [match], ["viz distance"], …).
    #[arg(long, global = true, value_name = "FILE.toml")]
    config: Option<std::path::PathBuf>,
    /// Print nothing on stderr but errors.
    #[arg(long, short, global = true, conflicts_with = "verbose")]
    quiet: bool,
    /// Print stage timings and details on stderr.
    #[arg(long, short, global = true)]
    verbose: bool,
    /// Check meshes, do not change their topology: refuse non-manifold and non-orientable
    /// meshes (by default they are split and cut, and every repair is reported).
    #[arg(long, global = true)]
    strict: bool,
    #[command(subcommand)]
    command: Command,
}

/// `--strict`, set once before any command runs.
static STRICT: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// How every command repairs what it reads: [`RepairOptions::default`] (split, cut, report),
/// or with `--strict` [`RepairOptions::strict`].
pub fn repair_options() -> asmw_mesh::RepairOptions {
    if STRICT.load(std::sync::atomic::Ordering::Relaxed) {
        asmw_mesh::RepairOptions::strict()
    } else {
        asmw_mesh::RepairOptions::default()
    }
}

/// `--quiet`, set once before any command runs (for [`load_mesh`]'s repair report).
static QUIET: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Repair sentences of the meshes read so far, printed when the command succeeds (a failing
/// command prints its one error line only).
static REPAIRS: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());

/// Reads and repairs a mesh as every command does ([`repair_options`]); each repair and warning
/// becomes one sentence on stderr (`FILE: …`) when the command has succeeded, unless `--quiet`.
pub fn load_mesh(path: &std::path::Path) -> Result<asmw_mesh::io::LoadedMesh, Failure> {
    let loaded = asmw_mesh::io::read_mesh(path, &repair_options()).map_err(Failure::input)?;
    if let Ok(mut r) = REPAIRS.lock() {
        r.extend(
            loaded
                .report
                .messages()
                .into_iter()
                .map(|m| format!("{}: {m}", path.display())),
        );
    }
    Ok(loaded)
}

/// What every subcommand is told about output.
pub struct Ctx {
    /// No summaries on stderr.
    pub quiet: bool,
    /// Extra detail on stderr.
    pub verbose: bool,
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
    /// Per-vertex descriptors (ASMWD, HKS, WKS, SGWS, AHKS, WFT, AWFT, DEP) to .npy or .csv, in the file's
    /// vertex numbering (NaN rows for vertices removed by repair); --batch for a whole folder.
    #[command(
        after_help = "Examples:\n  asmw describe tr_reg_000.off --out d.npy\n  asmw describe scan.ply --descriptor hks --out hks.csv\n  asmw describe a.off --alpha 3,10,30 --angle-range full --out d.npy\n  asmw describe --batch scans/ --out descriptors/ --jobs 2\n  asmw describe --batch scans/ --out descriptors/ --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT"
    )]
    Describe(describe::DescribeArgs),
    /// A vertex-to-vertex map from SRC to TGT by nearest neighbours in descriptor space.
    #[command(
        after_help = "Examples:\n  asmw match a.off b.off --out map.txt\n  asmw match a.off b.off --out map.txt --descriptor hks --one-based --json"
    )]
    Match(matching::MatchArgs),
    /// Pictures: descriptor distance (Fig. 4), maps by colour transfer, wavelets (Fig. 1) and
    /// descriptor curves (Fig. 2), as PNG, PLY or SVG.
    #[command(subcommand)]
    Viz(viz::VizCommand),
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
    allocator::retain_freed_memory();
    let args = match config::expand(std::env::args_os().collect()) {
        Ok(a) => a,
        Err(message) => {
            eprintln!("asmw: error: {}", message.replace('\n', " "));
            return ExitCode::from(2);
        }
    };
    let cli = match Cli::try_parse_from(args) {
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
    let ctx = Ctx {
        quiet: cli.quiet,
        verbose: cli.verbose,
    };
    STRICT.store(cli.strict, std::sync::atomic::Ordering::Relaxed);
    QUIET.store(cli.quiet, std::sync::atomic::Ordering::Relaxed);
    let result = match cli.command {
        Command::Info(args) => info::run(&args),
        Command::Spectrum(args) => spectrum::run(&args),
        Command::Describe(args) => describe::run(&args, &ctx),
        Command::Match(args) => matching::run(&args, &ctx),
        Command::Viz(cmd) => viz::run(&cmd, &ctx),
    };
    match result {
        Ok(()) => {
            if !QUIET.load(std::sync::atomic::Ordering::Relaxed) {
                for m in REPAIRS.lock().map(|r| r.clone()).unwrap_or_default() {
                    eprintln!("{m}");
                }
            }
            ExitCode::SUCCESS
        }
        Err(f) => {
            // One line, whatever the message holds.
            eprintln!("asmw: error: {}", f.message.replace('\n', " "));
            ExitCode::from(f.code)
        }
    }
}
