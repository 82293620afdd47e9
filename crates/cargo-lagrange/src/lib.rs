//! `cargo lagrange`: the toolkit's command line, for any workspace whose crates declare models
//! with `lagrange_runtime::model!`.
//!
//! - `generate [--check]` derives every model's equations into `generated/` (the only command
//!   that runs the computer-algebra system, in a child process of its own);
//! - `show MODEL [--text | --latex]` prints a model's equations, linearisation and analysis;
//! - `study MODEL …` sweeps, tabulates and plots a model's modes, stability and frequency
//!   response, and `simulate MODEL …` integrates its nonlinear equations from an initial state,
//!   both through a small runner crate built against the model's crate (see `study.rs`);
//! - `fmu MODEL …` writes the model as an FMI 3.0 FMU (Model Exchange and Co-Simulation);
//! - `python` writes a crate's models as a Python package (an abi3 wheel);
//! - `merge DIR` joins the Parquet parts of sharded studies and ensembles.
#![warn(missing_docs)]

pub mod fmu;
pub mod generate;
pub mod python;
pub mod show;
mod sources;
pub mod study;
pub mod supervise;

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

pub use lagrange_study::{RunnerCommand, SimulateArgs, StudyArgs};

/// The command line, parsed by clap.
#[derive(Debug, clap::Parser)]
#[command(
    name = "cargo-lagrange",
    bin_name = "cargo lagrange",
    version,
    about = "Equations of motion from energies: generate, show, study, simulate and export models"
)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Derive every model of the workspace into `generated/` (only what changed is written).
    Generate {
        /// Write nothing; fail if `generated/` is not what the models give.
        #[arg(long)]
        check: bool,
        /// The workspace (or crate) manifest; by default the one around the current directory.
        #[arg(long, value_name = "PATH")]
        manifest_path: Option<PathBuf>,
        /// Seconds one model's derivation may take before it is stopped and reported.
        #[arg(long, default_value_t = 600.0, value_name = "SECONDS")]
        timeout: f64,
    },
    /// Print a model's equations of motion, linearisation and analysis.
    Show {
        /// The model, by its declared name.
        model: String,
        /// As LaTeX (`align*` environments), for a paper or a report.
        #[arg(long, conflicts_with = "text")]
        latex: bool,
        /// As plain text (the default).
        #[arg(long)]
        text: bool,
        /// The workspace (or crate) manifest; by default the one around the current directory.
        #[arg(long, value_name = "PATH")]
        manifest_path: Option<PathBuf>,
    },
    /// Modes, sweeps, root loci, stability charts and frequency responses of a generated model.
    Study {
        /// What to study: the model, its parameters, the sweeps and the output folder.
        #[command(flatten)]
        study: lagrange_study::StudyArgs,
        /// The workspace (or crate) manifest; by default the one around the current directory.
        #[arg(long, value_name = "PATH")]
        manifest_path: Option<PathBuf>,
    },
    /// The nonlinear motion of a generated model from an initial state: CSV, JSON and plots.
    Simulate {
        /// What to simulate: the model, its parameters, the initial state, the span and the
        /// output folder.
        #[command(flatten)]
        simulate: lagrange_study::SimulateArgs,
        /// The workspace (or crate) manifest; by default the one around the current directory.
        #[arg(long, value_name = "PATH")]
        manifest_path: Option<PathBuf>,
    },
    /// The model as an FMI 3.0 FMU (Model Exchange and Co-Simulation): `MODEL.fmu` in `--out`.
    Fmu {
        /// What to export: the model, its start values and the output folder.
        #[command(flatten)]
        fmu: fmu::FmuArgs,
        /// The workspace (or crate) manifest; by default the one around the current directory.
        #[arg(long, value_name = "PATH")]
        manifest_path: Option<PathBuf>,
    },
    /// The models of a crate as a Python package: an abi3 wheel (PyO3, built by maturin) with
    /// a class per model, NumPy in and out.
    Python {
        /// Which package, the module's name and the output folder.
        #[command(flatten)]
        python: python::PythonArgs,
        /// The workspace (or crate) manifest; by default the one around the current directory.
        #[arg(long, value_name = "PATH")]
        manifest_path: Option<PathBuf>,
    },
    /// Join the Parquet parts that sharded studies or ensembles wrote into DIRECTORY
    /// (`NAME.part-I-of-N.parquet`) into `NAME.csv` and `NAME.parquet`, as one unsharded run
    /// writes them.
    Merge {
        /// The directory holding the parts (every shard's `--out`).
        directory: PathBuf,
    },
    /// The derivation process of `generate` (not for direct use).
    #[command(hide = true)]
    GenerateChild {
        /// The workspace root.
        root: PathBuf,
        /// The index of the first model to derive, in the order `find_models` finds them.
        from: usize,
        /// The file to append a `started` and a `done` JSON line to for each model.
        results: PathBuf,
    },
    /// The derivation process of `show` (not for direct use).
    #[command(hide = true)]
    ShowChild {
        /// The workspace root.
        root: PathBuf,
        /// The model, by its declared name.
        model: String,
        /// `latex`, or anything else for text.
        format: String,
        /// The file the shown text is written to.
        out: PathBuf,
    },
}

/// The root of the workspace around `manifest_path`, or around the current directory.
pub fn workspace_of(manifest_path: Option<&Path>) -> Result<PathBuf> {
    let directory = match manifest_path {
        Some(path) => {
            let path = std::fs::canonicalize(path).with_context(|| format!("cannot open `{}`", path.display()))?;
            path.parent().map(PathBuf::from).unwrap_or(path)
        }
        None => std::env::current_dir().context("finding the current directory")?,
    };
    // The nearest manifest at or above the directory, then its workspace.
    let manifest_dir = directory
        .ancestors()
        .find(|ancestor| ancestor.join("Cargo.toml").is_file())
        .with_context(|| format!("no Cargo.toml at or above {}", directory.display()))?;
    Ok(lagrange_syntax::layout::workspace_root(manifest_dir))
}

/// Runs a parsed command line.
///
/// # Errors
///
/// The command's errors.
pub fn run(cli: Cli) -> Result<()> {
    run_with(cli, generate::NONE)
}

/// Runs a parsed command line, generating the models `built` in code too (the lagrange
/// workspace's xtask passes its families).
///
/// # Errors
///
/// The command's errors.
pub fn run_with(cli: Cli, built: generate::Built) -> Result<()> {
    match cli.command {
        Command::Generate { check, manifest_path, timeout } => {
            if !(timeout.is_finite() && timeout > 0.0) {
                anyhow::bail!("`--timeout` needs a positive number of seconds");
            }
            let root = workspace_of(manifest_path.as_deref())?;
            generate::run(
                &root,
                check,
                generate::Derivation::Supervised { timeout: std::time::Duration::from_secs_f64(timeout) },
                built,
            )
        }
        Command::Show { model, latex, text: _, manifest_path } => {
            let root = workspace_of(manifest_path.as_deref())?;
            let format = if latex { show::Format::Latex } else { show::Format::Text };
            print!("{}", show::show(&root, &model, format)?);
            Ok(())
        }
        Command::Study { study, manifest_path } => {
            let root = workspace_of(manifest_path.as_deref())?;
            study::run(&root, &lagrange_study::RunnerCommand::Study(study), built)
        }
        Command::Simulate { simulate, manifest_path } => {
            let root = workspace_of(manifest_path.as_deref())?;
            study::run(&root, &lagrange_study::RunnerCommand::Simulate(simulate), built)
        }
        Command::Fmu { fmu, manifest_path } => {
            let root = workspace_of(manifest_path.as_deref())?;
            let written = fmu::run(&root, &fmu, built)?;
            println!("{} written (FMI 3.0, Model Exchange and Co-Simulation)", written.display());
            Ok(())
        }
        Command::Python { python, manifest_path } => {
            let root = workspace_of(manifest_path.as_deref())?;
            let wheel = python::run(&root, &python, built)?;
            println!("{} written (`pip install` it)", wheel.display());
            Ok(())
        }
        Command::Merge { directory } => {
            for file in lagrange_study::shard::merge(&directory)? {
                println!("{} written", file.display());
            }
            Ok(())
        }
        Command::GenerateChild { root, from, results } => generate::child(&root, from, &results, built),
        Command::ShowChild { root, model, format, out } => show::child(&root, &model, &format, &out, built),
    }
}

/// The arguments after the program's name, without the `lagrange` that cargo passes to a
/// `cargo-lagrange` it runs as `cargo lagrange`.
pub fn arguments() -> Vec<std::ffi::OsString> {
    let mut arguments: Vec<std::ffi::OsString> = std::env::args_os().collect();
    if arguments.get(1).is_some_and(|argument| argument == "lagrange") {
        arguments.remove(1);
    }
    arguments
}
