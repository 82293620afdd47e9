//! `cargo xtask report NAME [--out DIR] [ARGS…]`: runs a numeric report of the `lagrange-reports`
//! crate.
//!
//! A report uses only generated code and the runtime, so it is a binary of its own crate,
//! spawned through cargo: the xtask neither links it nor runs Symbolica for it.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};

/// A report: its name on the command line, its binary in `reports/`, and whether it writes
/// files into `--out DIR` (the others print on stdout, which is passed through untouched).
struct Report {
    name: &'static str,
    binary: &'static str,
    writes_files: bool,
}

/// The reports there are.
const REPORTS: [Report; 8] = [
    Report {
        name: "bainum",
        binary: "bainum",
        writes_files: true,
    },
    Report {
        name: "etkin",
        binary: "etkin",
        writes_files: true,
    },
    Report {
        name: "robe-kane",
        binary: "robe_kane",
        writes_files: false,
    },
    Report {
        name: "constrained",
        binary: "constrained",
        writes_files: true,
    },
    Report {
        name: "etkin-eccentric",
        binary: "etkin_eccentric",
        writes_files: true,
    },
    Report {
        name: "etkin-lateral",
        binary: "etkin_lateral",
        writes_files: true,
    },
    Report {
        name: "pitch-stability",
        binary: "pitch_stability",
        writes_files: true,
    },
    Report {
        name: "robe-kane-station",
        binary: "robe_kane_station",
        writes_files: true,
    },
];

/// Runs the report `name`, writing its files into `out` if it writes any; `extra` is passed on
/// to the report.
pub fn run(name: &str, out: Option<&Path>, extra: &[OsString]) -> Result<()> {
    let Some(report) = REPORTS.iter().find(|report| report.name == name) else {
        let names: Vec<&str> = REPORTS.iter().map(|report| report.name).collect();
        bail!(
            "unknown report `{name}`; the reports are: {}",
            names.join(", ")
        );
    };
    // The report runs in the workspace root, so relative paths (`out`, and the file after
    // `--cases`) are resolved here, where the user typed them.
    let here = std::env::current_dir().context("cannot read the current directory")?;
    let mut arguments: Vec<OsString> = Vec::new();
    match (report.writes_files, out) {
        (true, Some(out)) => {
            arguments.push(OsString::from("--out"));
            arguments.push(here.join(out).into_os_string());
        }
        (true, None) => bail!("`report {name}` needs `--out DIR`"),
        (false, Some(_)) => bail!("`report {name}` prints on stdout and takes no `--out`"),
        (false, None) => {}
    }
    let mut extra = extra.iter();
    while let Some(argument) = extra.next() {
        arguments.push(argument.clone());
        if argument == "--cases" {
            if let Some(path) = extra.next() {
                arguments.push(here.join(path).into_os_string());
            }
        }
    }
    let workspace = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| OsString::from("cargo"));
    let status = Command::new(&cargo)
        .current_dir(&workspace)
        .args([
            "run",
            "--quiet",
            "--package",
            "lagrange-reports",
            "--bin",
            report.binary,
            "--",
        ])
        .args(&arguments)
        .status()
        .with_context(|| format!("cannot run `{}`", cargo.to_string_lossy()))?;
    if !status.success() {
        bail!("report `{name}` failed ({status})");
    }
    Ok(())
}
