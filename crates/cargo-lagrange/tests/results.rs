//! Results as columnar data, from the command line on a crate outside the workspace: a
//! simulation, a study and an ensemble write Parquet that pyarrow (from PyPI) reads back with
//! the CSV's numbers and the model's fingerprint and command line in its metadata; an ensemble
//! split over a four-task Slurm job array and merged is the unsharded run, byte for byte.

mod common;

use common::{cargo_lagrange, cargo_lagrange_with, outside_crate, python};

const MODELS: &str = r#"lagrange_runtime::model! {
    /// A cart on a spring with a damper, pushed by a force.
    pub struct PushedCart;
    coordinates { x }
    parameters { m, k, c }
    inputs { push }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * x.powi(2);
    dissipation = c / 2 * x.dot().powi(2);
    forces { x: push }
    operating_point { x = 0 }
}
"#;

#[test]
fn parquet_reads_back_in_pyarrow_and_four_slurm_shards_merge_into_one_run() {
    let directory = outside_crate("columnar", MODELS);
    let python = python();
    let simulation = directory.join("simulation");
    cargo_lagrange(
        &directory,
        &[
            "simulate",
            "PushedCart",
            "--set",
            "m=2,k=8,c=0.4",
            "--initial",
            "x=1",
            "--until",
            "2",
            "--out",
            simulation.to_str().unwrap(),
        ],
    );
    let study = directory.join("study");
    cargo_lagrange(
        &directory,
        &["study", "PushedCart", "--set", "m=2,c=0.4", "--vary", "k=1:9:5", "--out", study.to_str().unwrap()],
    );

    // Eight runs over k and the push's scale, once whole and once as a four-task array.
    let ensemble = directory.join("ensemble.csv");
    std::fs::write(&ensemble, "k,push,x\n1,1,0\n2,0.5,1\n3,,0.5\n4,2,\n5,1,1\n6,0,2\n7,1,-1\n8,3,0\n").unwrap();
    let common = ["simulate", "PushedCart", "--set", "m=2,c=0.4", "--input", "push=1", "--until", "3", "--step", "0.5"];
    let whole = directory.join("whole");
    let with_out = |out: &std::path::Path| {
        let mut arguments: Vec<String> = common.iter().map(|argument| argument.to_string()).collect();
        arguments.extend([
            "--ensemble".into(),
            ensemble.display().to_string(),
            "--out".into(),
            out.display().to_string(),
        ]);
        arguments
    };
    let arguments = with_out(&whole);
    cargo_lagrange(&directory, &arguments.iter().map(String::as_str).collect::<Vec<_>>());
    let array = directory.join("array");
    for task in 11..15 {
        let task = task.to_string();
        let output = cargo_lagrange_with(
            &directory,
            &with_out(&array).iter().map(String::as_str).collect::<Vec<_>>(),
            &[("SLURM_ARRAY_TASK_ID", &task), ("SLURM_ARRAY_TASK_COUNT", "4"), ("SLURM_ARRAY_TASK_MIN", "11")],
        );
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        let summary = String::from_utf8_lossy(&output.stdout);
        assert!(summary.contains(&format!("shard {} of 4", task.parse::<usize>().unwrap() - 10)), "{summary}");
    }
    let merged = cargo_lagrange(&directory, &["merge", array.to_str().unwrap()]);
    assert!(merged.contains("ensemble.csv written") && merged.contains("runs.csv written"), "{merged}");
    for name in ["ensemble.csv", "runs.csv"] {
        assert_eq!(std::fs::read(array.join(name)).unwrap(), std::fs::read(whole.join(name)).unwrap(), "{name}");
    }

    let files = [
        simulation.join("trajectory.parquet"),
        study.join("modes.parquet"),
        whole.join("ensemble.parquet"),
        array.join("ensemble.parquet"),
    ];
    let report = directory.join("pyarrow.json");
    let status = std::process::Command::new(&python)
        .arg(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/pyarrow_check.py"))
        .arg(&report)
        .args(&files)
        .status()
        .unwrap();
    assert!(status.success(), "pyarrow");
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let fingerprint = std::fs::read_to_string(directory.join("generated/pushed_cart.rs"))
        .unwrap()
        .lines()
        .find_map(|line| line.strip_prefix("// fingerprint: ").map(str::to_owned))
        .unwrap();
    for file in &files {
        let found = &report[file.display().to_string()];
        assert_eq!(found["metadata"]["lagrange.model"], "PushedCart", "{file:?}: {found}");
        assert_eq!(found["metadata"]["lagrange.fingerprint"], fingerprint.as_str(), "{file:?}");
        let command_line = found["metadata"]["lagrange.command_line"].as_str().unwrap();
        assert!(command_line.starts_with("cargo lagrange "), "{command_line}");
    }
    // The trajectory: every recorded time, its numbers those of the CSV.
    let trajectory = &report[files[0].display().to_string()];
    let csv = std::fs::read_to_string(simulation.join("trajectory.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(trajectory["columns"], serde_json::json!(header));
    assert!(trajectory["types"].as_array().unwrap().iter().all(|kind| kind == "double"), "{trajectory}");
    assert_eq!(trajectory["rows"], csv.lines().count() - 1);
    let last: Vec<f64> = csv.lines().last().unwrap().split(',').map(|cell| cell.parse().unwrap()).collect();
    for (name, value) in header.iter().zip(&last) {
        assert_eq!(trajectory["last"][name].as_f64(), Some(*value), "{name}");
    }
    assert!(trajectory["metadata"]["lagrange.command_line"].as_str().unwrap().contains("simulate PushedCart"));
    // The study's modes: one row per point and mode.
    let modes = &report[files[1].display().to_string()];
    assert_eq!(modes["rows"], 5);
    assert_eq!(modes["first"]["k"], 1.0);
    // The ensemble: eight runs of seven recorded times, merged or not.
    for file in &files[2..] {
        let ensemble = &report[file.display().to_string()];
        assert_eq!(ensemble["rows"], 8 * 7, "{file:?}");
        assert_eq!(ensemble["columns"][0], "run");
        assert_eq!(ensemble["last"]["run"], 8.0);
    }
    let _ = std::fs::remove_dir_all(&directory);
}
