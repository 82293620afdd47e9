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

/// `cargo xtask figures`: the README's figure of each paper (and of the studies), regenerated
/// into `docs/` from the reports and a study, through `target/figures/`.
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
        let extra: Vec<OsString> = extra.iter().map(OsString::from).collect();
        run(name, Some(&scratch.join(name)), &extra)?;
    }
    // The DeBra–Delp chart, from the general study (`cargo lagrange study`).
    let study = lagrange_study_arguments(&scratch.join("debra-delp"));
    cargo_lagrange::study::run(&workspace, &study)?;
    let copies = [
        (
            "bainum/fig2_length_against_stiffness.png",
            "bainum_fig2.png",
        ),
        ("etkin/etkin_orbits_to_half.png", "etkin_orbits_to_half.png"),
        (
            "robe-kane-station/robe_kane_station_attitude.png",
            "robe_kane_station_attitude.png",
        ),
        ("pitch-stability/stability.png", "pitch_stability.png"),
        ("debra-delp/stability.png", "debra_delp.png"),
    ];
    for (from, to) in copies {
        std::fs::copy(scratch.join(from), docs.join(to))
            .with_context(|| format!("copying {from} to docs/{to}"))?;
        println!("docs/{to}");
    }
    Ok(())
}

fn lagrange_study_arguments(out: &Path) -> cargo_lagrange::StudyArgs {
    cargo_lagrange::StudyArgs {
        model: "GravityGradientAttitude".into(),
        set: vec!["pitch_inertia=1".into(), "n=1".into()],
        parameters: None,
        vary: vec![
            "roll_inertia=0.05:1.95:40".into(),
            "yaw_inertia=0.05:1.95:40".into(),
        ],
        frequencies: None,
        out: out.to_path_buf(),
    }
}
