//! `cargo lagrange fmu` on a crate outside the workspace, checked by a client nobody here wrote:
//! FMPy (installed from PyPI into a virtual environment under `target/python/`) validates each FMU
//! and simulates it through Model Exchange and Co-Simulation, and both trajectories agree with
//! `cargo lagrange simulate` to 1e-8. The models: a damped cart with an input, a pendulum on a
//! rod in Cartesian coordinates (a holonomic constraint, its tension an output) and a Mathieu
//! oscillator (periodic coefficients).

mod common;

use std::path::Path;
use std::process::Command;

use common::{cargo_lagrange, cargo_lagrange_with, outside_crate, python};

const MODELS: &str = r#"lagrange_runtime::model! {
    /// A cart on a spring with a damper, pushed by a force.
    pub struct PushedCart;
    coordinates {
        /// Position, m.
        x,
    }
    parameters {
        /// Mass, kg.
        m,
        /// Stiffness, N/m.
        k,
        /// Damping, N s/m.
        c,
    }
    inputs {
        /// The push, N.
        push,
    }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * x.powi(2);
    dissipation = c / 2 * x.dot().powi(2);
    forces { x: push }
    outputs {
        /// The spring's force, N.
        spring_force = -k * x,
    }
    operating_point { x = 0 }
}

lagrange_runtime::model! {
    /// A bob on a rigid rod of length l, in Cartesian coordinates (y up).
    pub struct RodPendulum;
    coordinates { x, y }
    parameters { m, l, g }
    kinetic = m / 2 * (x.dot().powi(2) + y.dot().powi(2));
    potential = m * g * y;
    constraints {
        /// The rod.
        rod: x.powi(2) + y.powi(2) - l.powi(2),
    }
    operating_point { y = -l }
}

lagrange_runtime::model! {
    /// The Mathieu equation y'' + (a - 2 q cos 2t) y = 0.
    pub struct Pumped;
    coordinates { y }
    parameters { a, q }
    kinetic = y.dot().powi(2) / 2;
    potential = (a - 2 * q * cos(2 * t)) * y.powi(2) / 2;
    period = pi;
}
"#;

/// `trajectory.csv` of `cargo lagrange simulate`: its header and rows.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(str::to_owned).collect();
    let rows = lines.map(|line| line.split(',').map(|field| field.parse().unwrap()).collect()).collect();
    (header, rows)
}

/// Exports `model`, simulates it with the CLI and FMPy, and compares every output FMPy records
/// that the CLI's CSV has, at every recorded time.
fn check(directory: &Path, python: &Path, model: &str, set: &str, initial: &str, input: Option<&str>) {
    let out = directory.join("fmu");
    let mut arguments =
        vec!["fmu", model, "--set", set, "--initial", initial, "--tolerance", "1e-12", "--stop-time", "3"];
    if let Some(input) = input {
        arguments.extend(["--input", input]);
    }
    arguments.extend(["--out", out.to_str().unwrap()]);
    let written = cargo_lagrange(directory, &arguments);
    assert!(written.contains(&format!("{model}.fmu written")), "{written}");
    let simulation = directory.join(format!("simulation-{model}"));
    let mut arguments = vec![
        "simulate",
        model,
        "--set",
        set,
        "--initial",
        initial,
        "--until",
        "3",
        "--step",
        "0.1",
        "--tolerance",
        "1e-12",
    ];
    if let Some(input) = input {
        arguments.extend(["--input", input]);
    }
    arguments.extend(["--out", simulation.to_str().unwrap()]);
    cargo_lagrange(directory, &arguments);
    let (header, rows) = read_csv(&simulation.join("trajectory.csv"));

    let report = directory.join(format!("{model}.json"));
    let fmu = out.join(format!("{model}.fmu"));
    let status = Command::new(python)
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fmpy_check.py"))
        .arg(&fmu)
        .args(["3", "0.1", "1e-12"])
        .arg(&report)
        .status()
        .unwrap();
    assert!(status.success(), "FMPy on {}", fmu.display());
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(report["problems"], serde_json::json!([]), "FMPy's validation of {model}");
    let names: Vec<String> = serde_json::from_value(report["names"].clone()).unwrap();
    let mut compared = 0;
    for interface in ["model_exchange", "co_simulation"] {
        let fmpy_rows: Vec<Vec<f64>> = serde_json::from_value(report[interface].clone()).unwrap();
        assert_eq!(fmpy_rows.len(), rows.len(), "{model} {interface}: one row per recorded time");
        for (theirs, ours) in fmpy_rows.iter().zip(&rows) {
            assert!((theirs[0] - ours[0]).abs() < 1e-12, "{model} {interface}: t = {} against {}", theirs[0], ours[0]);
            for (index, name) in names.iter().enumerate() {
                let Some(column) = header.iter().position(|column| column == name) else {
                    continue;
                };
                let (value, expected) = (theirs[index + 1], ours[column]);
                assert!(
                    (value - expected).abs() < 1e-8 * expected.abs().max(1.0),
                    "{model} {interface}: {name}({}) = {value}, `cargo lagrange simulate` gives {expected}",
                    ours[0]
                );
                compared += 1;
            }
        }
    }
    assert!(compared > 4 * rows.len(), "{model}: {compared} values compared");
}

#[test]
fn fmpy_validates_and_simulates_the_fmus_as_cargo_lagrange_simulates_the_models() {
    let directory = outside_crate("exported", MODELS);
    let python = python();

    check(&directory, &python, "PushedCart", "m=2,k=8,c=0.4", "x=1,x.dot=-0.5", Some("push=1.5"));
    check(&directory, &python, "RodPendulum", "m=1.5,l=2,g=9.81", "x=1.2,y=-1.6,x.dot=0.8,y.dot=0.6", None);
    check(&directory, &python, "Pumped", "a=1.2,q=0.3", "y=0.5", None);

    // Start values the model refuses are an error naming them.
    let refused = cargo_lagrange_with(&directory, &["fmu", "PushedCart", "--set", "m=2,k=8"], &[]);
    assert!(!refused.status.success());
    let error = String::from_utf8_lossy(&refused.stderr);
    assert!(error.contains("missing: c"), "{error}");
    let _ = std::fs::remove_dir_all(&directory);
}
