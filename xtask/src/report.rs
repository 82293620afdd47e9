//! `cargo xtask report NAME --out DIR`: runs a numeric report of the `lagrange-reports` crate.
//!
//! A report uses only generated code and the runtime, so it is a binary of its own crate,
//! spawned through cargo: the xtask neither links it nor runs Symbolica for it.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};

/// The reports there are: each is a binary of the same name in `reports/`.
const REPORTS: [&str; 2] = ["bainum", "etkin"];

/// Runs the report `name`, writing its files into `out`; `extra` is passed on to the report.
pub fn run(name: &str, out: &Path, extra: &[OsString]) -> Result<()> {
    if !REPORTS.contains(&name) {
        bail!("unknown report `{name}`; the reports are: {}", REPORTS.join(", "));
    }
    // The report runs in the workspace root, so a relative `out` is resolved here, where the
    // user typed it.
    let out = std::env::current_dir().context("cannot read the current directory")?.join(out);
    let workspace = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| OsString::from("cargo"));
    let status = Command::new(&cargo)
        .current_dir(&workspace)
        .args(["run", "--quiet", "--package", "lagrange-reports", "--bin", name, "--", "--out"])
        .arg(&out)
        .args(extra)
        .status()
        .with_context(|| format!("cannot run `{}`", cargo.to_string_lossy()))?;
    if !status.success() {
        bail!("report `{name}` failed ({status})");
    }
    Ok(())
}
