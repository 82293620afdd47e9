//! `cargo xtask report NAME [--out DIR] [ARGS…]`: runs a numeric report of the `lagrange-reports`
//! crate.
//!
//! A report uses only generated code and the runtime, so it is a binary of its own crate,
//! spawned through cargo: the xtask neither links it nor runs Symbolica for it.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};

/// The reports there are, by their names on the command line; each is the binary of
/// `papers/` whose name has `_` for `-`.
pub const REPORTS: [&str; 8] = [
    "bainum",
    "etkin",
    "robe-kane",
    "constrained",
    "etkin-eccentric",
    "etkin-lateral",
    "pitch-stability",
    "robe-kane-station",
];

/// Runs report `name` with `arguments`, which its binary parses (`--out DIR` among them).
///
/// # Errors
///
/// An unknown report, or one that fails.
pub fn run(name: &str, arguments: &[OsString]) -> Result<()> {
    if !REPORTS.contains(&name) {
        bail!("unknown report `{name}`; the reports are: {}", REPORTS.join(", "));
    }
    // Cargo runs the report in the current directory, so its relative paths (`--out DIR`,
    // `--cases FILE`) are where the user typed them.
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../Cargo.toml");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| OsString::from("cargo"));
    let status = Command::new(&cargo)
        .arg("run")
        .arg("--quiet")
        .arg("--manifest-path")
        .arg(&manifest)
        .args(["--package", "lagrange-reports", "--bin", &name.replace('-', "_"), "--"])
        .args(arguments)
        .status()
        .with_context(|| format!("cannot run `{}`", cargo.to_string_lossy()))?;
    if !status.success() {
        bail!("report `{name}` failed ({status})");
    }
    Ok(())
}

/// `cargo xtask figures`: each paper's figure (and the studies', the README's among them),
/// regenerated into `docs/` from the reports and a study, through `target/figures/`.
///
/// # Errors
///
/// A failing report or study, or a figure it did not write.
pub fn figures() -> Result<()> {
    let workspace = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let scratch = workspace.join("target").join("figures");
    let docs = workspace.join("docs");
    std::fs::create_dir_all(&docs).context("creating docs/")?;
    let runs: [(&str, &[&str]); 4] = [
        ("bainum", &["--points", "41"]),
        ("etkin", &["--conventions", "consistent"]),
        ("robe-kane-station", &[]),
        ("pitch-stability", &[]),
    ];
    for (name, extra) in runs {
        let mut arguments = vec![OsString::from("--out"), scratch.join(name).into_os_string()];
        arguments.extend(extra.iter().map(OsString::from));
        run(name, &arguments)?;
    }
    // The DeBra–Delp chart, from the general study (`cargo lagrange study`).
    let study = lagrange_study_arguments(&scratch.join("debra-delp"));
    cargo_lagrange::study::run(&workspace, &cargo_lagrange::RunnerCommand::Study(study), crate::FAMILIES)?;
    let copies = [
        ("bainum/fig2_length_against_stiffness.png", "bainum_fig2.png"),
        ("etkin/etkin_orbits_to_half.png", "etkin_orbits_to_half.png"),
        ("robe-kane-station/robe_kane_station_attitude.png", "robe_kane_station_attitude.png"),
        ("pitch-stability/stability.png", "pitch_stability.png"),
        ("debra-delp/stability.png", "debra_delp.png"),
    ];
    for (from, to) in copies {
        std::fs::copy(scratch.join(from), docs.join(to)).with_context(|| format!("copying {from} to docs/{to}"))?;
        println!("docs/{to}");
    }
    Ok(())
}

fn lagrange_study_arguments(out: &Path) -> cargo_lagrange::StudyArgs {
    cargo_lagrange::StudyArgs {
        model: "GravityGradientAttitude".into(),
        set: vec!["pitch_inertia=1".into(), "n=1".into()],
        parameters: None,
        vary: vec!["roll_inertia=0.05:1.95:40".into(), "yaw_inertia=0.05:1.95:40".into()],
        frequencies: None,
        shard: None,
        out: out.to_path_buf(),
    }
}
