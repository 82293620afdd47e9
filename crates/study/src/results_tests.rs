//! Columnar results, shards and ensembles: Parquet tables read back equal, shards split work
//! into contiguous blocks, an ensemble runs each row against its closed form, and four shards
//! merged are the unsharded run byte for byte.

use std::path::PathBuf;

use crate::columnar::{read_table, write_table, Cell, Table};
use crate::shard::{merge, Shard};

fn scratch(name: &str) -> PathBuf {
    let directory = std::env::temp_dir().join(format!("lagrange-results-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(&directory).unwrap();
    directory
}

#[test]
fn a_table_reads_back_from_parquet_as_written() {
    // The study prints numbers with `{}`: the shortest decimal text that reads back the same.
    let csv = format!("t,x,label,stable\n0,1.5,\"a, b\",true\n0.1,{},,false\n0.2,,c,true\n", -2e-300);
    let table = Table::from_csv(&csv).unwrap();
    assert_eq!(table.rows[1][1], Cell::Number(-2e-300));
    assert_eq!(table.rows[2][1], Cell::Missing);
    assert_eq!(table.rows[0][2], Cell::Text("a, b".into()));
    // CSV back: the same text (the numbers were printed in their shortest form).
    assert_eq!(table.to_csv(), csv);
    let out = scratch("parquet");
    let path = out.join("table.parquet");
    let metadata = vec![("lagrange.model".to_owned(), "M".to_owned())];
    write_table(&path, &table, &metadata).unwrap();
    let (read, read_metadata) = read_table(&path).unwrap();
    assert_eq!(read, table);
    assert!(read_metadata.contains(&("lagrange.model".to_owned(), "M".to_owned())), "{read_metadata:?}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn shards_are_contiguous_blocks_covering_every_item_once() {
    for total in [0, 1, 3, 10, 11] {
        for count in 1..=5 {
            let mut covered = Vec::new();
            for index in 1..=count {
                covered.extend(Shard { index, count }.range(total));
            }
            assert_eq!(covered, (0..total).collect::<Vec<_>>(), "{total} items in {count} shards");
        }
    }
    assert_eq!(Shard::parse("2/4").unwrap(), Shard { index: 2, count: 4 });
    for bad in ["0/4", "5/4", "2", "a/b", "1/0"] {
        assert!(Shard::parse(bad).is_err(), "{bad}");
    }
    assert_eq!(Shard { index: 3, count: 12 }.part_name("runs"), "runs.part-0003-of-0012.parquet");
}

/// A Slurm job array's task, counted from the array's first ID, is the shard when `--shard` is
/// not given.
#[test]
fn a_slurm_array_task_is_the_default_shard() {
    // Tests run on one thread (.cargo/config.toml), so the environment is this test's.
    std::env::set_var("SLURM_ARRAY_TASK_COUNT", "4");
    std::env::set_var("SLURM_ARRAY_TASK_ID", "7");
    std::env::set_var("SLURM_ARRAY_TASK_MIN", "5");
    let from_slurm = Shard::from_arguments(None);
    let given = Shard::from_arguments(Some("1/2"));
    std::env::set_var("SLURM_ARRAY_TASK_ID", "9");
    let outside = Shard::from_arguments(None);
    for name in ["SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_MIN"] {
        std::env::remove_var(name);
    }
    assert_eq!(from_slurm.unwrap(), Some(Shard { index: 3, count: 4 }));
    assert_eq!(given.unwrap(), Some(Shard { index: 1, count: 2 }));
    assert!(outside.is_err());
    assert_eq!(Shard::from_arguments(None).unwrap(), None);
}

/// Five undamped springs from x₀ = 1 at rest, each run x = x₀ cos(ωt) with ω = √(k/m), the
/// inputs scaled (a constant force F shifts the centre to F/k).
#[test]
fn an_ensemble_runs_every_row_and_four_shards_merge_into_the_unsharded_run() {
    let out = scratch("ensemble");
    let ensemble = out.join("ensemble-input.csv");
    std::fs::write(&ensemble, "k,x,force\n8,1,\n2,0.5,\n18,,2\n8,-1,0\n32,2,1\n").unwrap();
    let common = ["--set", "m=2,k=1,c=0", "--initial", "x=1", "--input", "force=0.5", "--until", "2", "--step", "0.25"];
    let single = out.join("single");
    let mut arguments = crate::tests::spring_simulation(&single, &common);
    arguments.ensemble = Some(ensemble.clone());
    let report = crate::simulate::<lagrange_models::SpringMassDamper>(&arguments).unwrap();
    assert!(report.summary.contains("an ensemble of 5"), "{}", report.summary);
    let table = Table::from_csv(&std::fs::read_to_string(single.join("ensemble.csv")).unwrap()).unwrap();
    assert_eq!(table.columns[..3], ["run", "t", "x"]);
    assert_eq!(table.rows.len(), 5 * 9);
    let rows = [(8.0, 1.0, 0.5), (2.0, 0.5, 0.5), (18.0, 1.0, 1.0), (8.0, -1.0, 0.0), (32.0, 2.0, 0.5)];
    for row in &table.rows {
        let [Cell::Number(run), Cell::Number(t), Cell::Number(x), ..] = row[..] else { panic!("{row:?}") };
        let (k, x0, force) = rows[run as usize - 1];
        let centre = force / k;
        let expected = centre + (x0 - centre) * ((k / 2.0f64).sqrt() * t).cos();
        assert!((x - expected).abs() < 1e-8, "run {run}: x({t}) = {x}, expected {expected}");
    }
    let runs = std::fs::read_to_string(single.join("runs.csv")).unwrap();
    assert!(runs.starts_with("run,k,x,force,final_time,stopped_at,steps,rejected_steps,error\n1,8,1,,2,,"), "{runs}");
    assert!(single.join("ensemble.parquet").is_file() && single.join("runs.parquet").is_file());

    // Four shards into one directory, merged: the same CSV, byte for byte.
    let sharded = out.join("sharded");
    for index in 1..=4 {
        let mut arguments = crate::tests::spring_simulation(&sharded, &common);
        arguments.ensemble = Some(ensemble.clone());
        arguments.shard = Some(format!("{index}/4"));
        let report = crate::simulate::<lagrange_models::SpringMassDamper>(&arguments).unwrap();
        assert!(report.summary.contains(&format!("shard {index} of 4")), "{}", report.summary);
    }
    assert!(!sharded.join("ensemble.csv").exists());
    let written = merge(&sharded).unwrap();
    assert_eq!(written.len(), 4, "{written:?}");
    for name in ["ensemble.csv", "runs.csv"] {
        assert_eq!(
            std::fs::read(sharded.join(name)).unwrap(),
            std::fs::read(single.join(name)).unwrap(),
            "{name} merged from four shards"
        );
    }
    assert_eq!(read_table(&sharded.join("ensemble.parquet")).unwrap().0, table);
    // A missing part is an error naming what is there.
    std::fs::remove_file(sharded.join(Shard { index: 2, count: 4 }.part_name("runs"))).unwrap();
    let error = merge(&sharded).unwrap_err().to_string();
    assert!(error.contains("has the parts 1/4, 3/4, 4/4 of 4"), "{error}");

    // An unknown column is an error at the file's header.
    std::fs::write(&ensemble, "k,z\n1,2\n").unwrap();
    let mut arguments = crate::tests::spring_simulation(&single, &common);
    arguments.ensemble = Some(ensemble.clone());
    let error = format!("{:#}", crate::simulate::<lagrange_models::SpringMassDamper>(&arguments).unwrap_err());
    assert!(error.contains("ensemble-input.csv:1: the column `z` is not a parameter"), "{error}");
    let _ = std::fs::remove_dir_all(&out);
}

/// A sharded study's point tables, merged, are the unsharded study's.
#[test]
fn a_sharded_study_merges_into_the_unsharded_tables() {
    use clap::Parser as _;
    #[derive(clap::Parser)]
    struct Command {
        #[command(flatten)]
        study: crate::StudyArgs,
    }
    let out = scratch("study-shards");
    let arguments = |out: &std::path::Path, shard: Option<&str>| {
        let mut arguments = vec!["study", "SpringMassDamper", "--set", "m=2,c=0.3", "--vary", "k=1:9:7"];
        if let Some(shard) = shard {
            arguments.extend(["--shard", shard]);
        }
        arguments.extend(["--out", out.to_str().unwrap()]);
        Command::try_parse_from(arguments).unwrap().study
    };
    crate::run::<lagrange_models::SpringMassDamper>(&arguments(&out.join("single"), None)).unwrap();
    for index in 1..=3 {
        let study = crate::run::<lagrange_models::SpringMassDamper>(&arguments(
            &out.join("sharded"),
            Some(&format!("{index}/3")),
        ))
        .unwrap();
        assert!(study.summary.contains(&format!("shard {index} of 3")), "{}", study.summary);
    }
    merge(&out.join("sharded")).unwrap();
    for name in ["modes.csv", "mode_shapes.csv"] {
        assert_eq!(
            std::fs::read_to_string(out.join("sharded").join(name)).unwrap(),
            std::fs::read_to_string(out.join("single").join(name)).unwrap(),
            "{name}"
        );
    }
    assert!(out.join("single").join("modes.parquet").is_file());
    let _ = std::fs::remove_dir_all(&out);
}
