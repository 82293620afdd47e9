//! `cargo lagrange python` on a crate outside the workspace: the wheel it builds installs with
//! `pip` into a fresh virtual environment, and pytest checks the package against SymPy's own
//! derivation of the same model, python-control's poles and `cargo lagrange simulate`
//! (`tests/data/test_python_package.py`).

mod common;

use std::process::Command;

use common::{cargo_lagrange_with, outside_crate, python};

/// What the package's tests import beside the wheel.
const TEST_PACKAGES: &[&str] = &["pytest==8.4.2", "sympy==1.14.0", "control==0.10.2", "pandas==2.3.3"];

const MODELS: &str = r#"lagrange_runtime::model! {
    /// A pendulum hanging from a cart on a damped track, the cart pushed.
    pub struct CartPendulum;
    coordinates {
        /// The cart's position, m.
        x,
        /// The pendulum's angle from the downward vertical, rad.
        theta,
    }
    parameters {
        /// The cart's mass, kg.
        big_m,
        /// The bob's mass, kg.
        m,
        /// The pendulum length, m.
        l,
        /// Gravity, m/s².
        g,
        /// The track's damping, N s/m.
        c,
    }
    inputs {
        /// The push on the cart, N.
        push,
    }
    let bob_x = x + l * sin(theta);
    let bob_y = -l * cos(theta);
    kinetic = big_m / 2 * x.dot().powi(2) + m / 2 * (bob_x.dot().powi(2) + bob_y.dot().powi(2));
    potential = m * g * bob_y;
    dissipation = c / 2 * x.dot().powi(2);
    forces { x: push }
    operating_point { theta = 0 }
}
"#;

#[test]
fn the_wheel_installs_and_agrees_with_sympy_and_python_control() {
    let directory = outside_crate("python-machines", MODELS);
    let tools = python();
    let maturin = tools.parent().unwrap().join("maturin");
    let wheels = directory.join("wheels");
    let output = cargo_lagrange_with(
        &directory,
        &["python", "--out", wheels.to_str().unwrap()],
        &[("MATURIN", maturin.to_str().unwrap())],
    );
    assert!(
        output.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    let wheel = stdout.lines().find_map(|line| line.strip_suffix(" written (`pip install` it)")).unwrap().to_owned();
    assert!(wheel.contains("python_machines-0.1.0-cp39-abi3-"), "{wheel}");

    // The same motion by `cargo lagrange simulate`, for the package's `simulate` to match.
    let simulation = directory.join("simulation");
    common::cargo_lagrange(
        &directory,
        &[
            "simulate",
            "CartPendulum",
            "--set",
            "big_m=3,m=0.7,l=1.3,g=9.81,c=0.4",
            "--initial",
            "theta=0.5,x.dot=0.2",
            "--input",
            "push=1",
            "--until",
            "3",
            "--step",
            "0.1",
            "--tolerance",
            "1e-12",
            "--out",
            simulation.to_str().unwrap(),
        ],
    );
    // A fresh environment: the wheel and the peers the tests compare with.
    let venv = directory.join("venv");
    let status = Command::new("python3").args(["-m", "venv"]).arg(&venv).status().unwrap();
    assert!(status.success());
    let python = venv.join("bin/python");
    let status =
        Command::new(&python).args(["-m", "pip", "install", "--quiet", &wheel]).args(TEST_PACKAGES).status().unwrap();
    assert!(status.success(), "pip install of {wheel}");
    let tests = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/test_python_package.py");
    let output = Command::new(&python)
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
        .arg(&tests)
        .env("LAGRANGE_PYTHON_MODULE", "python_machines")
        .env("LAGRANGE_SIMULATION_CSV", simulation.join("trajectory.csv"))
        .current_dir(&directory)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "pytest:\n{}\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(
        String::from_utf8_lossy(&output.stdout).contains("7 passed"),
        "{}",
        String::from_utf8_lossy(&output.stdout)
    );
    let _ = std::fs::remove_dir_all(&directory);
}
