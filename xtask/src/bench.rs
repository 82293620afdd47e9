//! `cargo xtask bench [--n 1,2,4,8,16,30] [--json] [--no-peers] [--timeout SECONDS]`: the
//! n-link pendulum chain (`lagrange_families::pendulum_chain`) derived, linearised and
//! emitted by this toolkit, the emitted file compiled and its right-hand side timed, side by side
//! with SymPy's `LagrangesMethod`, a hand-written symengine derivation and CasADi SX (C code by
//! gcc -O3), all measured in the same run.
//!
//! Each measurement runs in a child process of its own: ours as `xtask bench-derive`, so that
//! its peak memory is its own and the one Symbolica thread an unlicensed user may run never
//! meets another; the peers as `python3 bench/peers/*.py`, each bounded by `--timeout` and
//! reported as stopped past it. Results go to stdout as a table (or JSON with `--json`), to
//! `target/bench/results.md`, and to the run's section of `bench/RESULTS.md`, the checked-in
//! record (`--paper-models`, `--constrained` and `--spatial` likewise, each to its own files
//! and section; see [`record`]).

mod harness;
mod spatial_chain;

use anyhow::{bail, Context, Result};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The tools compared, in table order.
const TOOLS: [&str; 4] = ["lagrange", "sympy", "symengine", "casadi"];

/// One row: a tool at one n. Every figure is optional: a tool without such a step, or one that
/// was stopped, has none.
#[derive(Clone, Debug, Default)]
struct Row {
    n: usize,
    tool: String,
    figures: BTreeMap<String, f64>,
    stopped: bool,
    note: String,
}

/// The columns, as JSON keys, with their table headings.
const COLUMNS: [(&str, &str); 9] = [
    ("derive_s", "derive s"),
    ("linearize_s", "linearize s"),
    ("emit_s", "emit s"),
    ("total_s", "total s"),
    ("compile_s", "compile s"),
    ("rhs_ns", "rhs ns"),
    ("ops_before_cse", "ops before CSE"),
    ("ops_after_cse", "ops after CSE"),
    ("peak_mib", "peak MiB"),
];

/// `cargo xtask bench`'s options.
#[derive(Debug, clap::Args)]
pub struct Options {
    /// The chain sizes, as a list such as 1,2,4.
    #[arg(long = "n", value_name = "SIZES", value_delimiter = ',', default_value = "1,2,4,8,16,30", value_parser = chain_size)]
    sizes: Vec<usize>,
    /// JSON on stdout instead of a table.
    #[arg(long)]
    json: bool,
    /// Ours only, without the Python peers.
    #[arg(long)]
    no_peers: bool,
    /// Seconds each measurement may take before it is stopped and reported as such.
    #[arg(long, value_name = "SECONDS", default_value = "300", value_parser = crate::seconds)]
    timeout: Duration,
    /// Time `generate` per workspace model, and a numeric sweep against lambdified SymPy.
    #[arg(long, conflicts_with_all = ["constrained", "spatial"])]
    paper_models: bool,
    /// The constrained models beside SymPy.
    #[arg(long, conflicts_with = "spatial")]
    constrained: bool,
    /// The 3-D models beside SymPy and CasADi.
    #[arg(long, conflicts_with = "multibody")]
    spatial: bool,
    /// The IFToMM multibody benchmark problems (A01, A02) beside SymPy with SciPy and CasADi.
    #[arg(long)]
    multibody: bool,
    /// The generated Python package's right-hand side (`rhs_batch`) beside a SymPy lambdify of
    /// the same model.
    #[arg(long, conflicts_with_all = ["multibody", "spatial", "constrained", "paper_models"])]
    python: bool,
    /// Points of the `--paper-models` sweep.
    #[arg(long, value_name = "N", default_value_t = 1_000_000)]
    points: usize,
}

fn chain_size(text: &str) -> std::result::Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(0) => Err("chain sizes start at 1".into()),
        Ok(n) => Ok(n),
        Err(_) => Err(format!("`{text}` is not a size")),
    }
}

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn bench_dir() -> PathBuf {
    workspace().join("target").join("bench")
}

/// Runs this command line again as a release build of the xtask.
fn in_release_build() -> Result<()> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    eprintln!("building the xtask as a release build, to time derivations at full optimisation");
    let status = Command::new(cargo)
        .args(["run", "--release", "--quiet", "--package", "xtask", "--"])
        .args(std::env::args_os().skip(1))
        .current_dir(workspace())
        .status()
        .context("running cargo")?;
    if !status.success() {
        bail!("the release build of `xtask bench` failed ({status})");
    }
    Ok(())
}

/// `cargo xtask bench …`.
pub fn run(options: &Options) -> Result<()> {
    // Derivation speed is measured on a release build: the dev profile builds Symbolica at a
    // lower optimisation level, for a clone's first build (the workspace `Cargo.toml`).
    if cfg!(debug_assertions) {
        return in_release_build();
    }
    let directory = bench_dir();
    std::fs::create_dir_all(&directory)?;
    if options.paper_models {
        return paper_models(options, &directory);
    }
    if options.constrained {
        return models_against_peers(options, &directory, &CONSTRAINED);
    }
    if options.spatial {
        models_against_peers(options, &directory, &SPATIAL)?;
        let chain = spatial_chain::run(options, &directory)?;
        record("spatial-chain", "The spatial chain", &chain)?;
        println!("{chain}");
        return Ok(());
    }
    if options.multibody {
        return multibody(options, &directory);
    }
    if options.python {
        return python_package(options, &directory);
    }
    let progress = crate::progress::Progress::new(options.sizes.len() * if options.no_peers { 1 } else { TOOLS.len() });
    let python = if !options.no_peers { Some(python_environment(&directory, &progress)?) } else { None };
    let mut rows = Vec::new();
    for &n in &options.sizes {
        // The peers first: CasADi writes the C code of its right-hand side, which ours then
        // times in the same binary as the generated and the hand-written ones.
        let mut peers = Vec::new();
        if let Some(python) = &python {
            for tool in &TOOLS[1..] {
                progress.step(&format!("{tool} n = {n}"));
                peers.push(peer(python, tool, n, options, &directory)?);
            }
        }
        let casadi =
            peers.iter_mut().find(|row| row.tool == "casadi" && !row.stopped && row.figures.contains_key("rhs_ns"));
        let casadi_source =
            casadi.as_ref().map(|_| directory.join(format!("casadi_rhs{n}.c"))).filter(|source| source.is_file());
        progress.step(&format!("lagrange n = {n}"));
        let (ours, casadi_rhs_ns) = ours(n, options, &directory, casadi_source.as_deref())?;
        if let (Some(casadi), Some(ns)) = (casadi, casadi_rhs_ns) {
            // Its own harness's figure is from another process at another time; the
            // interleaved one is comparable with ours.
            casadi.figures.insert("rhs_ns".into(), ns);
            casadi.note = "rhs timed interleaved with ours, in one binary".into();
        }
        rows.extend(ours);
        rows.extend(peers);
    }
    progress.finish();
    let machine = machine_description();
    let table = markdown(&rows, &machine);
    std::fs::write(directory.join("results.md"), &table)?;
    let recorded = record("chain", "The n-link pendulum chain", &table)?;
    if options.json {
        println!("{}", json(&rows, &machine));
    } else {
        println!("{table}");
        eprintln!("written to {} and {}", directory.join("results.md").display(), recorded.display());
    }
    Ok(())
}

/// The checked-in record of the benchmark: `bench/RESULTS.md`.
fn results_file() -> PathBuf {
    workspace().join("bench").join("RESULTS.md")
}

/// What `bench/RESULTS.md` starts with when it does not exist yet.
const RESULTS_HEADER: &str = "# Benchmark results\n\nWritten by `cargo xtask bench`: each of its modes replaces its own section, between the\nmarkers `<!-- bench: NAME -->` and `<!-- end bench: NAME -->`, with the tables of its latest run;\nthe text outside the sections is written by hand.\n";

/// Writes `body`, this run's tables, as the section `name` of `bench/RESULTS.md` under
/// `heading`, with the run's date (UTC) and command line, replacing the section's last run and
/// keeping everything outside the section's markers; a new section goes at the end. Returns
/// the file's path.
fn record(name: &str, heading: &str, body: &str) -> Result<PathBuf> {
    let path = results_file();
    let existing = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => RESULTS_HEADER.to_string(),
        Err(error) => return Err(error).with_context(|| format!("reading {}", path.display())),
    };
    let arguments: Vec<String> = std::env::args().skip(2).collect();
    let command = if arguments.is_empty() {
        "cargo xtask bench".to_string()
    } else {
        format!("cargo xtask bench {}", arguments.join(" "))
    };
    let section = format!(
        "<!-- bench: {name} -->\n## {heading}\n\nRun of {} (`{command}`):\n\n{}\n<!-- end bench: {name} -->",
        today(),
        body.trim_end()
    );
    std::fs::write(&path, replace_section(&existing, name, &section))
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(path)
}

/// `text` with the section `name` (its markers included) replaced by `section`, or with
/// `section` appended when `text` has no such section.
fn replace_section(text: &str, name: &str, section: &str) -> String {
    let begin = format!("<!-- bench: {name} -->");
    let end = format!("<!-- end bench: {name} -->");
    match (text.find(&begin), text.find(&end)) {
        (Some(start), Some(stop)) if stop > start => {
            format!("{}{section}{}", &text[..start], &text[stop + end.len()..])
        }
        _ => format!("{}\n\n{section}\n", text.trim_end()),
    }
}

/// Today's date in UTC, `YYYY-MM-DD` (the proleptic Gregorian calendar from the Unix day
/// number, Howard Hinnant's `civil_from_days`).
fn today() -> String {
    let seconds =
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |elapsed| elapsed.as_secs());
    let days = (seconds / 86_400) as i64 + 719_468;
    let era = days.div_euclid(146_097);
    let day_of_era = days.rem_euclid(146_097);
    let year_of_era = (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let month_index = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * month_index + 2) / 5 + 1;
    let month = if month_index < 10 { month_index + 3 } else { month_index - 9 };
    let year = year_of_era + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}")
}

/// Our derivation in a child process, then the emitted file compiled and timed beside the
/// hand-written closed form (`bench/peers/hand_chain.rs`), which gets a row of its own, and
/// beside CasADi's C code when `casadi_source` is given (its ns per call returned).
fn ours(
    n: usize,
    options: &Options,
    directory: &Path,
    casadi_source: Option<&Path>,
) -> Result<(Vec<Row>, Option<f64>)> {
    let results = directory.join(format!("lagrange-{n}.txt"));
    let generated = directory.join(format!("pendulum_chain{n}.rs"));
    let executable = std::env::current_exe()?;
    let started = Instant::now();
    let mut child = Command::new(&executable)
        .arg("bench-derive")
        .arg(n.to_string())
        .arg(&results)
        .arg(&generated)
        .stdout(Stdio::null())
        .spawn()?;
    let mut row = Row { n, tool: "lagrange".into(), ..Row::default() };
    if !wait_bounded(&mut child, options.timeout, started)? {
        row.stopped = true;
        return Ok((vec![row], None));
    }
    for line in std::fs::read_to_string(&results)?.lines() {
        if let Some((key, value)) = line.split_once(' ') {
            row.figures.insert(key.to_string(), value.parse()?);
        }
    }
    let timed = compile_and_time(n, &generated, directory, casadi_source)?;
    row.figures.insert("compile_s".into(), timed.compile_s);
    row.figures.insert("rhs_ns".into(), timed.rhs_ns);
    let mut hand = Row { n, tool: "hand".into(), note: "closed form written by hand".into(), ..Row::default() };
    hand.figures.insert("rhs_ns".into(), timed.hand_rhs_ns);
    hand.figures.insert("ops_after_cse".into(), timed.hand_operations);
    Ok((vec![row, hand], timed.casadi_rhs_ns))
}

/// What [`compile_and_time`] measures.
struct Timed {
    compile_s: f64,
    rhs_ns: f64,
    hand_rhs_ns: f64,
    hand_operations: f64,
    casadi_rhs_ns: Option<f64>,
}

/// Waits for `child` until `timeout` from `started`; kills it and returns false past that.
fn wait_bounded(child: &mut std::process::Child, timeout: Duration, started: Instant) -> Result<bool> {
    match cargo_lagrange::supervise::wait_bounded(child, timeout, started)? {
        Some(status) if !status.success() => bail!("a benchmark child failed ({status})"),
        Some(_) => Ok(true),
        None => Ok(false),
    }
}

/// `xtask bench-derive [--spatial] N RESULTS GENERATED`: derive, linearise and emit
/// `pendulum_chain(N)` (or `spatial_chain(N)`), writing `key value` lines to RESULTS and the
/// emitted file to GENERATED. Runs Symbolica, so it is a process of its own.
pub fn derive_child(n: usize, spatial: bool, results: &Path, generated: &Path) -> Result<()> {
    let (model, source) = if spatial {
        (lagrange_families::spatial_chain(n).map_err(anyhow::Error::msg)?, "lagrange_families::spatial_chain")
    } else {
        let model = lagrange_families::pendulum_chain(n).map_err(|error| anyhow::anyhow!("{error}"))?;
        (model, "lagrange_families::pendulum_chain")
    };
    let started = Instant::now();
    let equations = lagrange_codegen::derive_equations(&model).map_err(|error| anyhow::anyhow!("{error}"))?;
    let derived = started.elapsed().as_secs_f64();
    let started = Instant::now();
    let linear = lagrange_codegen::linearize(&model, &equations).map_err(|error| anyhow::anyhow!("{error}"))?;
    let analysis =
        lagrange_codegen::analyze(&model, &equations, &linear).map_err(|error| anyhow::anyhow!("{error}"))?;
    let linearized = started.elapsed().as_secs_f64();
    let started = Instant::now();
    let emitted = lagrange_codegen::emit(&model, source, &equations, Some((&linear, &analysis)));
    let emit = started.elapsed().as_secs_f64();
    std::fs::write(generated, &emitted.text)?;
    let mut out = String::new();
    let _ = writeln!(out, "derive_s {derived}");
    let _ = writeln!(out, "linearize_s {linearized}");
    let _ = writeln!(out, "emit_s {emit}");
    let _ = writeln!(out, "total_s {}", derived + linearized + emit);
    // (M, f), the function a right-hand side evaluates, as the peers count theirs.
    let _ = writeln!(out, "ops_before_cse {}", emitted.mass_and_forcing.before_cse);
    let _ = writeln!(out, "ops_after_cse {}", emitted.mass_and_forcing.after_cse);
    // Every function of the file (the Jacobians, the linear system, the energies), for the
    // peers that emit more than (M, f).
    let _ = writeln!(out, "file_ops_after_cse {}", emitted.operations.after_cse);
    let _ = writeln!(out, "peak_mib {}", peak_memory_mib().unwrap_or(f64::NAN));
    std::fs::write(results, out)?;
    Ok(())
}

/// The peak resident memory of this process (`VmHWM`), MiB.
fn peak_memory_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|line| line.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// Compiles the emitted file in a small release crate and times its right-hand side beside the
/// hand-written closed form's and, given its C source, CasADi's (compiled by gcc -O3 as its own
/// harness compiles it, and linked in): median ns per call of each, same states, batches
/// interleaved, after checking that they agree. The crate's dependencies are built once, first;
/// the compile time is the crate's own.
fn compile_and_time(n: usize, generated: &Path, directory: &Path, casadi_source: Option<&Path>) -> Result<Timed> {
    let crate_dir = directory.join("rhs");
    std::fs::create_dir_all(crate_dir.join("src"))?;
    let build_script = crate_dir.join("build.rs");
    let _ = std::fs::remove_file(&build_script);
    if let Some(source) = casadi_source {
        let library = crate_dir.join("casadi");
        std::fs::create_dir_all(&library)?;
        let object = library.join("casadi_rhs.o");
        let archive = library.join("libcasadi_rhs.a");
        let _ = std::fs::remove_file(&archive);
        let compiled = Command::new("gcc").args(["-O3", "-fPIC", "-c"]).arg(source).arg("-o").arg(&object).status()?;
        let archived = Command::new("ar").arg("rcs").arg(&archive).arg(&object).status()?;
        if !compiled.success() || !archived.success() {
            bail!("CasADi's C code of n = {n} did not compile");
        }
        std::fs::write(&build_script, harness::harness_build_script(&library, &archive))?;
    }
    let runtime = workspace().join("crates").join("runtime").canonicalize()?;
    std::fs::write(crate_dir.join("Cargo.toml"), harness::harness_manifest(&runtime))?;
    if !crate_dir.join("Cargo.lock").exists() {
        // The workspace's own lock, so the same crate versions are built.
        std::fs::copy(workspace().join("Cargo.lock"), crate_dir.join("Cargo.lock"))?;
    }
    std::fs::copy(generated, crate_dir.join("src").join("model.rs"))?;
    std::fs::copy(
        workspace().join("bench").join("peers").join("hand_chain.rs"),
        crate_dir.join("src").join("hand_chain.rs"),
    )?;
    std::fs::write(crate_dir.join("src").join("main.rs"), harness::harness_main(n, casadi_source.is_some()))?;
    let target = directory.join("rhs-target");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let build = |quiet: bool| -> Result<f64> {
        let started = Instant::now();
        let status = Command::new(&cargo)
            .current_dir(&crate_dir)
            .env("CARGO_TARGET_DIR", &target)
            .args(["build", "--release", "--quiet"])
            .stderr(if quiet { Stdio::null() } else { Stdio::inherit() })
            .status()?;
        if !status.success() {
            bail!("the emitted code of n = {n} did not compile");
        }
        Ok(started.elapsed().as_secs_f64())
    };
    // Dependencies first (nalgebra and the runtime), then only the bench crate is timed: touch
    // its main so cargo recompiles it alone.
    build(false)?;
    let touched = std::fs::File::options().write(true).open(crate_dir.join("src").join("main.rs"))?;
    touched.set_modified(std::time::SystemTime::now())?;
    let compile = build(false)?;
    let output = Command::new(target.join("release").join("lagrange-bench-rhs")).output()?;
    if !output.status.success() {
        bail!("the timing binary of n = {n} failed: {}", String::from_utf8_lossy(&output.stderr));
    }
    let text = String::from_utf8_lossy(&output.stdout);
    let mut figures = text.split_whitespace();
    let mut next = || -> Result<f64> { Ok(figures.next().context("the timing binary printed too little")?.parse()?) };
    Ok(Timed {
        compile_s: compile,
        rhs_ns: next()?,
        hand_rhs_ns: next()?,
        hand_operations: next()?,
        casadi_rhs_ns: {
            let _checksum = next()?;
            let casadi = next()?;
            casadi_source.map(|_| casadi)
        },
    })
}

/// A virtual environment with the peers installed, under target/bench/venv.
fn python_environment(directory: &Path, progress: &crate::progress::Progress) -> Result<PathBuf> {
    let venv = directory.join("venv");
    let python = venv.join("bin").join("python");
    let requirements = workspace().join("bench").join("peers").join("requirements.txt");
    let stamp = venv.join("installed.txt");
    let wanted = std::fs::read_to_string(&requirements)?;
    if std::fs::read_to_string(&stamp).ok().as_deref() == Some(wanted.as_str()) {
        return Ok(python);
    }
    progress.note("installing the Python peers (pip, once)");
    let status = Command::new("python3")
        .args(["-m", "venv"])
        .arg(&venv)
        .status()
        .context("python3 is needed for the peers (or pass --no-peers)")?;
    if !status.success() {
        bail!("cannot create a Python virtual environment at {}", venv.display());
    }
    let status = Command::new(&python).args(["-m", "pip", "install", "--quiet", "-r"]).arg(&requirements).status()?;
    if !status.success() {
        bail!("pip could not install {}", requirements.display());
    }
    std::fs::write(stamp, wanted)?;
    Ok(python)
}

/// One peer at one n: `python bench/peers/<tool>_chain.py N OUT`, bounded in time.
fn peer(python: &Path, tool: &str, n: usize, options: &Options, directory: &Path) -> Result<Row> {
    let script = workspace().join("bench").join("peers").join(format!("{tool}_chain.py"));
    let results = directory.join(format!("{tool}-{n}.txt"));
    let _ = std::fs::remove_file(&results);
    let started = Instant::now();
    let mut child = Command::new(python)
        .arg(&script)
        .arg(n.to_string())
        .arg(&results)
        .arg(directory)
        .stdout(Stdio::null())
        .spawn()?;
    let mut row = Row { n, tool: tool.into(), ..Row::default() };
    let finished = match wait_bounded(&mut child, options.timeout, started) {
        Ok(finished) => finished,
        Err(error) => {
            row.note = format!("failed: {error}");
            return Ok(row);
        }
    };
    // A stopped peer still reports the steps it finished before its bound.
    for line in std::fs::read_to_string(&results).unwrap_or_default().lines() {
        match line.split_once(' ') {
            Some(("note", note)) => row.note = note.to_string(),
            Some(("stopped", _)) => row.stopped = true,
            Some((key, value)) => {
                if let Ok(value) = value.parse() {
                    row.figures.insert(key.to_string(), value);
                }
            }
            None => {}
        }
    }
    if !finished {
        row.stopped = true;
        row.note = format!("stopped after {:.0} s", options.timeout.as_secs_f64());
    }
    Ok(row)
}

fn machine_description() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|line| line.starts_with("model name"))
                .and_then(|line| line.split(':').nth(1))
                .map(|name| name.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(0, |cores| cores.get());
    format!("{cpu}, {cores} cores, {} {}", std::env::consts::OS, std::env::consts::ARCH)
}

fn format_figure(key: &str, value: f64) -> String {
    match key {
        "ops_before_cse" | "ops_after_cse" => format!("{value:.0}"),
        "rhs_ns" | "peak_mib" => format!("{value:.0}"),
        _ if value < 0.01 => format!("{:.2} ms", value * 1e3),
        _ => format!("{value:.3}"),
    }
}

/// The table of rows, then ours over each peer per n and column.
fn markdown(rows: &[Row], machine: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "Pendulum chain benchmark ({machine})\n");
    let _ = writeln!(
        out,
        "| n | tool | {} | note |",
        COLUMNS.iter().map(|(_, heading)| *heading).collect::<Vec<_>>().join(" | ")
    );
    let _ = writeln!(out, "|---|---|{}---|", "---|".repeat(COLUMNS.len()));
    for row in rows {
        let cells: Vec<String> = COLUMNS
            .iter()
            .map(|(key, _)| row.figures.get(*key).map_or_else(|| "—".to_string(), |value| format_figure(key, *value)))
            .collect();
        let note = if row.stopped && row.note.is_empty() { "stopped".to_string() } else { row.note.clone() };
        let _ = writeln!(out, "| {} | {} | {} | {note} |", row.n, row.tool, cells.join(" | "));
    }
    let _ = writeln!(out, "\nRatios, lagrange / peer (below 1: lagrange is faster or smaller):\n");
    let ratio_columns = ["derive_s", "linearize_s", "total_s", "rhs_ns", "ops_after_cse"];
    let _ = writeln!(out, "| n | peer | {} |", ratio_columns.join(" | "));
    let _ = writeln!(out, "|---|---|{}", "---|".repeat(ratio_columns.len()));
    for ours in rows.iter().filter(|row| row.tool == "lagrange") {
        for peer in rows.iter().filter(|row| row.n == ours.n && row.tool != "lagrange") {
            let cells: Vec<String> = ratio_columns
                .iter()
                .map(|key| match (ours.figures.get(*key), peer.figures.get(*key)) {
                    (Some(mine), Some(theirs)) if *theirs > 0.0 => {
                        format!("{:.3}", mine / theirs)
                    }
                    _ => "—".to_string(),
                })
                .collect();
            let _ = writeln!(out, "| {} | {} | {} |", ours.n, peer.tool, cells.join(" | "));
        }
    }
    out.push_str(&verdicts(rows));
    out
}

/// The issue's targets, each met or missed by this run, with the numbers.
fn verdicts(rows: &[Row]) -> String {
    let figure = |tool: &str, n: usize, key: &str| {
        rows.iter().find(|row| row.tool == tool && row.n == n).and_then(|row| row.figures.get(key).copied())
    };
    let sizes: Vec<usize> = rows.iter().filter(|row| row.tool == "lagrange").map(|row| row.n).collect();
    let mut out = String::from("\nTargets:\n\n");
    let mut line = |text: String, met: bool| {
        let _ = writeln!(out, "- {}: {text}", if met { "met" } else { "MISSED" });
    };
    let both = |tool: &str, n: usize| Some(figure(tool, n, "derive_s")? + figure(tool, n, "linearize_s")?);
    let sympy: Vec<(usize, f64)> =
        sizes.iter().filter_map(|&n| Some((n, both("lagrange", n)? / both("sympy", n)?))).collect();
    if !sympy.is_empty() {
        let shown =
            sympy.iter().map(|(n, ratio)| format!("n = {n}: {:.0}×", 1.0 / ratio)).collect::<Vec<_>>().join(", ");
        line(
            format!("derive + linearise ≥ 1000× faster than SymPy where it finishes ({shown})"),
            sympy.iter().all(|(_, ratio)| *ratio <= 1e-3),
        );
    }
    let casadi: Vec<(usize, f64)> = sizes
        .iter()
        .filter(|&&n| n >= 4)
        .filter_map(|&n| Some((n, both("lagrange", n)? / both("casadi", n)?)))
        .collect();
    if !casadi.is_empty() {
        line(
            format!("derive + linearise no slower than CasADi at every n ≥ 4 (ours/CasADi {})", ratios_text(&casadi)),
            casadi.iter().all(|(_, ratio)| *ratio <= 1.0),
        );
    }
    if let (Some(total), Some(peak)) = (figure("lagrange", 30, "total_s"), figure("lagrange", 30, "peak_mib")) {
        line(
            format!("n = 30 derive + linearise + emit under 10 s ({total:.1} s) and under 1 GiB ({peak:.0} MiB)"),
            total < 10.0 && peak < 1024.0,
        );
    }
    if let Some(compile) = figure("lagrange", 30, "compile_s") {
        line(format!("n = 30 emitted file compiles in under 10 s ({compile:.1} s)"), compile < 10.0);
    }
    // (figure, peer, sizes it applies to (empty: every n), largest ratio, what it says)
    let targets: [(&str, &str, &[usize], f64, &str); 4] = [
        ("ops_after_cse", "casadi", &[], 1.0, "operations after CSE no more than CasADi's at every n"),
        (
            "ops_after_cse",
            "hand",
            &[16],
            2.0,
            "operations after CSE at most 2× the hand-written closed form's at n = 16",
        ),
        ("rhs_ns", "casadi", &[8, 16, 30], 0.8, "right-hand side at most 0.8× CasADi's -O3 C at n = 8, 16, 30"),
        (
            "rhs_ns",
            "hand",
            &[8, 16, 30],
            1.5,
            "right-hand side at most 1.5× the hand-written closed form's at n = 8, 16, 30",
        ),
    ];
    for (key, peer, applies, largest, what) in targets {
        let ratios: Vec<(usize, f64)> = sizes
            .iter()
            .filter(|n| applies.is_empty() || applies.contains(n))
            .filter_map(|&n| Some((n, figure("lagrange", n, key)? / figure(peer, n, key)?)))
            .collect();
        if !ratios.is_empty() {
            line(
                format!("{what} (ours/{peer} {})", ratios_text(&ratios)),
                ratios.iter().all(|(_, ratio)| *ratio <= largest),
            );
        }
    }
    out
}

/// `n = 8: 0.52, n = 16: 0.61`.
fn ratios_text(ratios: &[(usize, f64)]) -> String {
    ratios.iter().map(|(n, ratio)| format!("n = {n}: {ratio:.2}")).collect::<Vec<_>>().join(", ")
}

/// The rows as JSON: the machine, and per row its size, tool, figures (null where not
/// measured or not finite), whether it was stopped, and its note.
fn json(rows: &[Row], machine: &str) -> String {
    let rows: Vec<serde_json::Value> = rows
        .iter()
        .map(|row| {
            let mut fields = serde_json::Map::new();
            fields.insert("n".into(), row.n.into());
            fields.insert("tool".into(), row.tool.clone().into());
            for (key, _) in COLUMNS {
                let value = row.figures.get(key).copied().filter(|value| value.is_finite());
                fields.insert(key.into(), value.map_or(serde_json::Value::Null, Into::into));
            }
            fields.insert("stopped".into(), row.stopped.into());
            fields.insert("note".into(), row.note.clone().into());
            serde_json::Value::Object(fields)
        })
        .collect();
    serde_json::json!({ "machine": machine, "rows": rows }).to_string()
}

/// `--paper-models`: `generate` time per workspace model (in a child process), then the sweep
/// throughput of the generated Bainum and Etkin models (`reports`' `sweep_throughput`, rayon,
/// release build) beside a NumPy loop over lambdified SymPy matrices of the Bainum sweep.
/// `--multibody`: A01 of the IFToMM benchmark library (the simple pendulum released
/// horizontally, 2000 s, 4000 output steps), A02 (the N-four-bar through its singular
/// configurations, 20 s), A04 (Bricard's overconstrained mechanism, 10 s) and A05 (the stiff
/// flyball governor, 10 s) by the workspace's models, methods and constraint formulations (the
/// `multibody_a0*` examples of `lagrange-models`, fastest of five runs) and by the peers
/// (`bench/peers/multibody_a0*.py`), every trajectory compared by the peer scripts with the
/// closed forms from SciPy's elliptic functions (A01, A02) or with SymPy's independent
/// derivation (A04, A05).
fn multibody(options: &Options, directory: &Path) -> Result<()> {
    let problems =
        [("A01", "multibody_a01"), ("A02", "multibody_a02"), ("A04", "multibody_a04"), ("A05", "multibody_a05")];
    let progress = crate::progress::Progress::new(problems.len() + usize::from(!options.no_peers));
    let out = directory.join("multibody");
    std::fs::create_dir_all(&out)?;
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut ours = String::new();
    for (problem, example) in problems {
        progress.step(&format!("{problem}: ours (release build)"));
        let output = Command::new(&cargo)
            .current_dir(workspace())
            .args(["run", "--quiet", "--release", "--package", "lagrange-models", "--example", example, "--"])
            .arg(&out)
            .stderr(Stdio::inherit())
            .output()?;
        if !output.status.success() {
            bail!("the {example} example failed ({})", output.status);
        }
        ours += &String::from_utf8_lossy(&output.stdout);
    }
    let mut figures: BTreeMap<String, f64> = BTreeMap::new();
    let mut notes: BTreeMap<String, String> = BTreeMap::new();
    let mut read = |text: &str| {
        for line in text.lines() {
            if let Some((key, value)) = line.split_once(' ') {
                if let Ok(value) = value.parse() {
                    figures.insert(key.to_string(), value);
                } else if key.ends_with("note") {
                    notes.insert(key.to_string(), value.to_string());
                }
            }
        }
    };
    read(&ours);
    let mut note = String::new();
    if !options.no_peers {
        progress.step("A01 … A05: SymPy + SciPy, CasADi, and every error against the references");
        let python = python_environment(directory, &progress)?;
        let results = out.join("peers.txt");
        let _ = std::fs::remove_file(&results);
        // Every script appends to `results`, each within the time budget.
        for script in ["multibody_a01.py", "multibody_a02.py", "multibody_a04.py", "multibody_a05.py"] {
            let started = Instant::now();
            let mut child = Command::new(&python)
                .arg(workspace().join("bench").join("peers").join(script))
                .arg(&results)
                .arg(&out)
                .stdout(Stdio::null())
                .spawn()?;
            if !wait_bounded(&mut child, options.timeout, started)? {
                note += &format!("{script} was stopped after {:.0} s. ", options.timeout.as_secs_f64());
            }
        }
        read(&std::fs::read_to_string(&results).unwrap_or_default());
    }
    progress.finish();
    let table = multibody_table(&figures, &notes, &note);
    std::fs::write(directory.join("multibody.md"), &table)?;
    let recorded = record("multibody", "IFToMM multibody benchmarks", &table)?;
    println!("{table}");
    eprintln!("written to {}", recorded.display());
    Ok(())
}

/// The tables of `--multibody`, one per problem, from the figures (`key value`) and notes the
/// examples and the peer scripts wrote, and a note on peers stopped by the time budget.
fn multibody_table(figures: &BTreeMap<String, f64>, notes: &BTreeMap<String, String>, note: &str) -> String {
    let figure = |key: &str, digits: usize| {
        figures.get(key).map_or_else(|| "–".to_string(), |value| format!("{value:.digits$}"))
    };
    let error = |key: &str| figures.get(key).map_or_else(|| "–".to_string(), |value| format!("{value:.1e}"));
    let mut table = format!(
        "A01, the simple pendulum released horizontally, 2000 s at 4000 output steps, relative tolerance 1e-10 ({}). \
         Error: the largest distance of the mass, in x or y, from the closed form at the output times (the benchmark's \
         high-precision limit is 1e-3). {note}\n\n| formulation | tool and method | wall s | steps | rhs evaluations | error, m |\n|---|---|---|---|---|---|\n",
        machine_description()
    );
    let rows = [
        ("angle", "lagrange, Verner 6(5)", "angle_explicit"),
        ("angle", "lagrange, Radau IIA (differential-equations)", "angle_radau"),
        ("natural coordinates + rod constraint", "lagrange, Verner 6(5)", "natural_explicit"),
        ("natural coordinates + rod constraint", "lagrange, Radau IIA (differential-equations)", "natural_radau"),
        ("angle", "SymPy LagrangesMethod + SciPy DOP853", "sympy_dop853"),
        ("angle", "SymPy LagrangesMethod + SciPy Radau", "sympy_radau"),
        ("angle", "CasADi CVODES", "casadi_cvodes"),
        ("hinge", "MuJoCo, RK4 at a fixed 1 ms", "mujoco_rk4"),
    ];
    for (formulation, tool, key) in rows {
        table += &format!(
            "| {formulation} | {tool} | {} | {} | {} | {} |\n",
            figure(&format!("{key}_seconds"), 3),
            figure(&format!("{key}_steps"), 0),
            figure(&format!("{key}_rhs"), 0),
            error(&format!("{key}_error")),
        );
    }
    // A run that did not reach the end has no error to show.
    let reached = |key: &str, shown: String| {
        if figures.contains_key(&format!("{key}_failed")) {
            "did not finish".to_string()
        } else {
            shown
        }
    };
    table += &format!(
        "\nA02, the N-four-bar mechanism (N = 4), 20 s through twenty flat, singular configurations at 400 output \
         steps, relative tolerance 1e-10. Error: point B0's largest distance in x or y (and of its velocity) from the \
         closed form of the parallelogram's motion (the benchmark allows 1e-3 m). {}\n\n\
         | formulation | tool and method | wall s | steps | rhs evaluations | B0 error, m | B0 velocity error, m/s |\n\
         |---|---|---|---|---|---|---|\n",
        notes
            .iter()
            .filter(|(key, _)| key.starts_with("a02_"))
            .map(|(_, note)| format!("{}.", note.trim_end_matches('.')))
            .collect::<Vec<_>>()
            .join(" ")
    );
    let rows = [
        ("multipliers + projection", "lagrange, Verner 6(5)", "a02_multipliers"),
        ("augmented Lagrangian + projection", "lagrange, Verner 6(5)", "a02_augmented"),
        ("multipliers", "SymPy LagrangesMethod + SciPy DOP853", "a02_sympy_dop853"),
    ];
    for (formulation, tool, key) in rows {
        table += &format!(
            "| {formulation} | {tool} | {} | {} | {} | {} | {} |\n",
            figure(&format!("{key}_seconds"), 3),
            figure(&format!("{key}_steps"), 0),
            figure(&format!("{key}_rhs"), 0),
            reached(key, error(&format!("{key}_error"))),
            reached(key, error(&format!("{key}_velocity_error"))),
        );
    }
    table += &format!(
        "\nA04, Bricard's mechanism, released at rest, 10 s at 1000 output steps, relative tolerance 1e-10: five \
         loop rows of rank four. Difference: point P3's largest distance in x, y or z from SymPy's trajectory; half \
         swing: the time the first joint comes to rest (the workspace's test has it from the energy integral, \
         2.495855757 s). {}\n\n\
         | formulation | tool and method | wall s | steps | rhs evaluations | P3 difference, m | energy drift, J |\n\
         |---|---|---|---|---|---|---|\n",
        notes
            .iter()
            .filter(|(key, _)| key.starts_with("a04_"))
            .map(|(_, note)| format!("{}.", note.trim_end_matches('.')))
            .collect::<Vec<_>>()
            .join(" ")
    );
    let rows = [
        ("multipliers (redundant row dropped) + projection", "lagrange, Verner 6(5)", "a04_multipliers"),
        ("augmented Lagrangian + projection", "lagrange, Verner 6(5)", "a04_augmented"),
        ("multipliers, least squares", "SymPy LagrangesMethod + SciPy DOP853", "a04_sympy_dop853"),
    ];
    for (formulation, tool, key) in rows {
        let difference = if key.contains("sympy") {
            format!("(reference; half swing {} s)", figure(&format!("{key}_half_swing"), 9))
        } else {
            error(&format!("{key}_difference"))
        };
        table += &format!(
            "| {formulation} | {tool} | {} | {} | {} | {} | {} |\n",
            figure(&format!("{key}_seconds"), 3),
            figure(&format!("{key}_steps"), 0),
            figure(&format!("{key}_rhs"), 0),
            reached(key, difference),
            reached(key, error(&format!("{key}_energy_drift"))),
        );
    }
    table += &format!(
        "\nA05, the stiff flyball governor (couplers of 8e5 N/m and 4e4 N s/m), 10 s at 1000 output steps, relative \
         tolerance 1e-8. Error: the slider height's largest distance from SymPy's KanesMethod integrated by SciPy's \
         Radau at 1e-12. {}\n\n\
         | tool and method | wall s | steps | rhs evaluations | Jacobians | s error, m |\n\
         |---|---|---|---|---|---|\n",
        notes
            .iter()
            .filter(|(key, _)| key.starts_with("a05_"))
            .map(|(_, note)| format!("{}.", note.trim_end_matches('.')))
            .collect::<Vec<_>>()
            .join(" ")
    );
    let rows = [
        ("lagrange, automatic (Verner 6(5), then Radau IIA with the emitted Jacobian)", "a05_automatic"),
        ("lagrange, Radau IIA with the emitted Jacobian", "a05_radau"),
        ("lagrange, Verner 6(5)", "a05_explicit"),
        ("SymPy KanesMethod + SciPy Radau (differenced Jacobian)", "a05_sympy_radau"),
        ("SymPy KanesMethod + SciPy DOP853", "a05_sympy_dop853"),
        ("SymPy KanesMethod + CasADi CVODES (BDF; Jacobians: its linear-solver setups)", "a05_casadi_cvodes"),
    ];
    for (tool, key) in rows {
        table += &format!(
            "| {tool} | {} | {} | {} | {} | {} |\n",
            figure(&format!("{key}_seconds"), 3),
            figure(&format!("{key}_steps"), 0),
            figure(&format!("{key}_rhs"), 0),
            figure(&format!("{key}_jacobians"), 0),
            reached(key, error(&format!("{key}_error"))),
        );
    }
    table
}

/// `--python`: the workspace's models as a Python package (`cargo lagrange python`, release),
/// installed into the peers' environment, and `bench/peers/python_batch.py`: the double
/// pendulum's right-hand side per evaluation, ours (`rhs_batch`, and `rhs` point by point) beside
/// a SymPy lambdify of the same model (NumPy-vectorised, and point by point).
fn python_package(options: &Options, directory: &Path) -> Result<()> {
    if options.no_peers {
        bail!("`--python` measures against SymPy: it needs the peers")
    }
    let progress = crate::progress::Progress::new(3);
    let python = python_environment(directory, &progress)?;
    progress.step("the Python package of lagrange-models (cargo lagrange python, release)");
    let wheels = directory.join("python");
    let arguments = cargo_lagrange::python::PythonArgs {
        package: Some("lagrange-models".into()),
        module: Some("lagrange_models".into()),
        out: wheels,
    };
    // The peers' environment has maturin (bench/peers/requirements.txt).
    std::env::set_var("MATURIN", python.with_file_name("maturin"));
    let wheel = cargo_lagrange::python::run(&workspace(), &arguments, crate::FAMILIES)?;
    progress.step("installing the wheel");
    let status = Command::new(&python)
        .args(["-m", "pip", "install", "--quiet", "--force-reinstall", "--no-deps"])
        .arg(&wheel)
        .status()?;
    if !status.success() {
        bail!("pip could not install {}", wheel.display());
    }
    progress.step("rhs per evaluation: ours beside SymPy's lambdify");
    let results = directory.join("python.txt");
    let _ = std::fs::remove_file(&results);
    let started = Instant::now();
    let mut child = Command::new(&python)
        .arg(workspace().join("bench").join("peers").join("python_batch.py"))
        .arg(&results)
        .arg("lagrange_models")
        .stdout(Stdio::null())
        .spawn()?;
    if !wait_bounded(&mut child, options.timeout, started)? {
        bail!("the Python benchmark was stopped after {:.0} s", options.timeout.as_secs_f64());
    }
    progress.finish();
    let mut figures: BTreeMap<String, f64> = BTreeMap::new();
    for line in std::fs::read_to_string(&results)?.lines() {
        if let Some((key, value)) = line.split_once(' ') {
            if let Ok(value) = value.parse() {
                figures.insert(key.to_string(), value);
            }
        }
    }
    let figure = |key: &str| figures.get(key).copied().context(format!("the Python benchmark gave no `{key}`"));
    let ours = figure("ours_batch_ns")?;
    let mut table = format!(
        "The double pendulum's right-hand side from Python, per evaluation, best of five ({}); {} random states; \
         ours and SymPy's agree to {:.1e} (relative). Goal: `rhs_batch` at least 100× faster than SymPy's lambdify.\n\n\
         | evaluation | ns per state | ours (`rhs_batch`) faster by |\n|---|---|---|\n",
        machine_description(),
        figure("states")?,
        figure("agreement")?
    );
    for (label, key) in [
        ("ours, `rhs_batch` (one call)", "ours_batch_ns"),
        ("ours, `rhs` point by point", "ours_point_ns"),
        ("SymPy lambdify, NumPy-vectorised (one batched solve)", "sympy_vectorised_ns"),
        ("SymPy lambdify, point by point", "sympy_point_ns"),
    ] {
        let value = figure(key)?;
        table += &format!("| {label} | {value:.1} | {:.1}× |\n", value / ours);
    }
    std::fs::write(directory.join("python.md"), &table)?;
    let recorded = record("python", "The Python package against SymPy's lambdify", &table)?;
    println!("{table}");
    eprintln!("written to {}", recorded.display());
    Ok(())
}

fn paper_models(options: &Options, directory: &Path) -> Result<()> {
    let progress = crate::progress::Progress::new(3);
    progress.step("generate time per model");
    let timings = directory.join("models.txt");
    let executable = std::env::current_exe()?;
    let status = Command::new(&executable).arg("bench-models").arg(&timings).stdout(Stdio::null()).status()?;
    if !status.success() {
        bail!("timing the models failed ({status})");
    }
    progress.step("sweep throughput (generated code, rayon)");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let output = Command::new(&cargo)
        .current_dir(workspace())
        .args([
            "run",
            "--quiet",
            "--release",
            "--package",
            "lagrange-reports",
            "--bin",
            "sweep_throughput",
            "--",
            "--points",
        ])
        .arg(options.points.to_string())
        .stderr(Stdio::inherit())
        .output()?;
    if !output.status.success() {
        bail!("sweep_throughput failed ({})", output.status);
    }
    let sweep = String::from_utf8_lossy(&output.stdout).trim().to_string();
    let mut numpy = String::from("not run (--no-peers)");
    if !options.no_peers {
        progress.step("NumPy loop over lambdified SymPy matrices");
        let python = python_environment(directory, &progress)?;
        let results = directory.join("numpy.txt");
        let _ = std::fs::remove_file(&results);
        let started = Instant::now();
        let points = options.points.min(100_000);
        let mut child = Command::new(&python)
            .arg(workspace().join("bench").join("peers").join("numpy_sweep.py"))
            .arg(points.to_string())
            .arg(&results)
            .stdout(Stdio::null())
            .spawn()?;
        let finished = wait_bounded(&mut child, options.timeout, started)?;
        numpy = std::fs::read_to_string(&results).unwrap_or_default().lines().collect::<Vec<_>>().join(", ");
        if !finished {
            numpy.push_str(&format!(" (stopped after {:.0} s)", options.timeout.as_secs_f64()));
        }
    }
    progress.finish();
    let mut out = String::new();
    let _ = writeln!(out, "Paper models ({})\n", machine_description());
    let _ = writeln!(out, "| model | generate ms |\n|---|---|");
    for line in std::fs::read_to_string(&timings)?.lines() {
        if let [name, milliseconds, ..] = line.split(' ').collect::<Vec<_>>()[..] {
            let _ = writeln!(out, "| {name} | {milliseconds} |");
        }
    }
    let _ = writeln!(out, "\nSweep throughput (generated code, rayon): {sweep}");
    let _ = writeln!(
        out,
        "\nNumPy loop (numpy.linalg.eig over lambdified SymPy matrices, Bainum sweep and Etkin grid): {numpy}"
    );
    std::fs::write(directory.join("paper-models.md"), &out)?;
    record("paper-models", "Generation per model, and sweep throughput", &out)?;
    println!("{out}");
    Ok(())
}

/// Workspace models timed beside SymPy's derivation of the same systems: what each tool
/// derives, the peer script, and what the table's note says.
struct ModelSet {
    /// The table's title, and the stem of its files in `target/bench/` (`constrained.md`).
    title: &'static str,
    stem: &'static str,
    /// The peers: `(tool, its script in bench/peers/)`.
    peers: &'static [(&'static str, &'static str)],
    /// `(model, the peers' key, our formulation, each peer's formulation)`.
    models: &'static [(&'static str, &'static str, &'static str, &'static [&'static str])],
    note: &'static str,
}

/// `--constrained`: the four-bar and the rolling disc (`bench/peers/sympy_constrained.py`).
const CONSTRAINED: ModelSet = ModelSet {
    title: "Constrained models",
    stem: "constrained",
    peers: &[("sympy", "sympy_constrained.py")],
    models: &[
        (
            "FourBar",
            "four_bar",
            "3 angles, 2 holonomic constraints",
            &["LagrangesMethod: 3 angles, 2 holonomic constraints"],
        ),
        (
            "RollingDisc",
            "rolling_disc",
            "5 coordinates, 2 rolling constraints",
            &["KanesMethod: 3 angles, 3 body-rate speeds (minimal)"],
        ),
    ],
    note: "Ours: `cargo xtask generate`'s whole work for the model (equations, constraint rows and \
         accelerations, and the Jacobians of the equations and constraints as functions of the state, \
         which `lagrange_runtime::constrained::linearize_constrained` evaluates about any point in microseconds). \
         SymPy: the equations (with multipliers for the four-bar), their CSE, and `linearize` as functions \
         of the state. The operations are those of M and f after CSE in each tool's formulation: the \
         rolling disc's differ in kind (five coordinates and two constraints here, SymPy's minimal \
         three speeds).",
};

/// `--spatial`: the 3-D models, a rigid body's attitude and Etkin's body with two hinged rods,
/// in body-fixed 3-2-1 angles (`bench/peers/sympy_spatial.py`).
const SPATIAL: ModelSet = ModelSet {
    title: "3-D models",
    stem: "spatial",
    peers: &[("sympy", "sympy_spatial.py"), ("casadi", "casadi_spatial.py")],
    models: &[
        (
            "GravityGradientAttitude",
            "gravity_gradient_attitude",
            "3 angles (3-2-1), gravity gradient",
            &["LagrangesMethod: the same energies", "SX: the same energies, AD"],
        ),
        (
            "EtkinSatellite3d",
            "etkin_satellite3d",
            "3 angles + 2 hinge angles, gravity gradient, hinge friction",
            &[
                "LagrangesMethod: the same energies, friction as hinge torques",
                "SX: the same energies and dissipation, AD",
            ],
        ),
    ],
    note: "Ours: `cargo xtask generate`'s whole work for the model (equations, linearisation about \
         alignment, analysis and emission). SymPy: `LagrangesMethod`'s equations from the same \
         energies, their CSE, and `linearize` about alignment (every angle and rate zero). CasADi: \
         the same energies on SX with the same rotations, M and f by algorithmic differentiation, \
         and the Jacobian of the right-hand side at the zero state (its operations are the SX \
         function's instructions). The two peers' M and f agree to 1e-15 at a random state. The \
         operations are those of M and f after CSE.",
};

/// Runs `python bench/peers/SCRIPT N RESULTS DIRECTORY`, bounded by `--timeout`: whether it
/// finished, and the `key value` figures it wrote (those of the steps it finished, if stopped).
fn run_peer_script(
    python: &Path,
    script: &str,
    n: usize,
    results: &Path,
    directory: &Path,
    options: &Options,
) -> Result<(bool, Vec<(String, f64)>)> {
    let _ = std::fs::remove_file(results);
    let started = Instant::now();
    let mut child = Command::new(python)
        .arg(workspace().join("bench").join("peers").join(script))
        .arg(n.to_string())
        .arg(results)
        .arg(directory)
        .stdout(Stdio::null())
        .spawn()?;
    let finished = wait_bounded(&mut child, options.timeout, started)?;
    let figures = std::fs::read_to_string(results)
        .unwrap_or_default()
        .lines()
        .filter_map(|line| {
            let (key, value) = line.split_once(' ')?;
            Some((key.to_string(), value.parse().ok()?))
        })
        .collect();
    Ok((finished, figures))
}

/// `--constrained` or `--spatial`: the set's models generated by this toolkit (in a child
/// process) beside the peers' derivation and linearisation of the same systems.
fn models_against_peers(options: &Options, directory: &Path, set: &ModelSet) -> Result<()> {
    let progress = crate::progress::Progress::new(1 + if options.no_peers { 0 } else { set.peers.len() });
    progress.step(&format!("lagrange: generate the {}", set.title.to_lowercase()));
    let timings = directory.join(format!("{}-lagrange.txt", set.stem));
    let executable = std::env::current_exe()?;
    let mut command = Command::new(&executable);
    command.arg("bench-models").arg(&timings);
    for (name, ..) in set.models {
        command.arg(name);
    }
    let status = command.stdout(Stdio::null()).status()?;
    if !status.success() {
        bail!("timing the {} failed ({status})", set.title.to_lowercase());
    }
    let ours: BTreeMap<String, (f64, f64)> = std::fs::read_to_string(&timings)?
        .lines()
        .filter_map(|line| match line.split(' ').collect::<Vec<_>>()[..] {
            [name, milliseconds, _, operations] => {
                Some((name.to_string(), (milliseconds.parse().ok()?, operations.parse().ok()?)))
            }
            _ => None,
        })
        .collect();
    // (tool, key) → figure, and a note per tool stopped at its bound.
    let mut peers: BTreeMap<(String, String), f64> = BTreeMap::new();
    let mut peer_note = String::from("Peers not run (--no-peers).");
    if !options.no_peers {
        peer_note.clear();
        let python = python_environment(directory, &progress)?;
        for (tool, script) in set.peers {
            progress.step(&format!("{tool}: derive and linearise"));
            let results = directory.join(format!("{}-{tool}.txt", set.stem));
            let (finished, figures) = run_peer_script(&python, script, 0, &results, directory, options)?;
            for (key, value) in figures {
                peers.insert((tool.to_string(), key), value);
            }
            if !finished {
                let _ = write!(peer_note, "{tool} stopped after {:.0} s. ", options.timeout.as_secs_f64());
            }
        }
    }
    progress.finish();
    let shown = |value: Option<f64>, scale: f64, digits: usize| {
        value.map_or_else(|| "–".to_string(), |value| format!("{:.digits$}", value * scale))
    };
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} ({})
",
        set.title,
        machine_description()
    );
    let _ = writeln!(
        out,
        "| model | tool | formulation | derive + emit ms | linearise ms | total ms | ops after CSE (M, f) |\n|---|---|---|---|---|---|---|"
    );
    for (name, key, ours_formulation, peer_formulations) in set.models {
        let (milliseconds, operations) = ours.get(*name).copied().unwrap_or((f64::NAN, f64::NAN));
        let _ = writeln!(
            out,
            "| {name} | lagrange | {ours_formulation} | {milliseconds:.1} | (in generate) | {milliseconds:.1} | {operations:.0} |"
        );
        for ((tool, _), formulation) in set.peers.iter().zip(*peer_formulations) {
            let figure = |what: &str| peers.get(&(tool.to_string(), format!("{key}.{what}"))).copied();
            let (derive, emit, linearize) = (figure("derive_s"), figure("emit_s"), figure("linearize_s"));
            let total = match (derive, emit, linearize) {
                (Some(derive), Some(emit), Some(linearize)) => Some(derive + emit + linearize),
                _ => None,
            };
            let _ = writeln!(
                out,
                "| {name} | {tool} | {formulation} | {} | {} | {} | {} |",
                shown(derive.zip(emit).map(|(derive, emit)| derive + emit), 1e3, 1),
                shown(linearize, 1e3, 1),
                shown(total, 1e3, 1),
                shown(figure("ops_after_cse"), 1.0, 0),
            );
        }
    }
    let _ = writeln!(out, "\n{} {peer_note}", set.note);
    std::fs::write(directory.join(format!("{}.md", set.stem)), &out)?;
    record(set.stem, set.title, &out)?;
    println!("{out}");
    Ok(())
}

/// `xtask bench-models RESULTS [NAME…]`: `generate`'s work (derive, linearise, analyse, emit)
/// for every model of the workspace (or the named ones), timed; `name milliseconds operations
/// mass_and_forcing_operations` lines (after CSE: the whole file, and `M` and `f` together).
/// Runs Symbolica, so it is a process of its own.
pub fn models_child(results: &Path, wanted: &[String]) -> Result<()> {
    let mut out = String::new();
    let mut profile = String::new();
    for found in cargo_lagrange::generate::find_models(&workspace(), crate::FAMILIES)?.models {
        if !wanted.is_empty() && !wanted.contains(&found.model.name) {
            continue;
        }
        let started = Instant::now();
        let emitted = lagrange_codegen::generate(&found.model, &found.source)
            .map_err(|error| anyhow::anyhow!("{}: {error}", found.model.name))?;
        let whole = started.elapsed();
        phases(&found.model, &found.source, &mut profile)?;
        let _ = writeln!(
            out,
            "{} {:.1} {} {}",
            found.model.name,
            whole.as_secs_f64() * 1e3,
            emitted.operations.after_cse,
            emitted.mass_and_forcing.after_cse
        );
    }
    std::fs::write(results, out)?;
    let mut phases_path = results.as_os_str().to_owned();
    phases_path.push(".phases");
    std::fs::write(phases_path, profile)?;
    Ok(())
}

/// Where `generate`'s time goes for a model with an operating point and constant coefficients:
/// `name derive_ms linearize_ms analyze_ms emit_ms` (the phases run again, after the timed
/// whole, so Symbolica's first use is not in them).
fn phases(model: &lagrange_syntax::Model, source: &str, out: &mut String) -> Result<()> {
    let failed = |error: lagrange_codegen::DerivationError| anyhow::anyhow!("{}: {error}", model.name);
    if model.formulation.without_operating_point
        || !model.formulation.constraints.is_empty()
        || model.analysis.period.is_some()
    {
        return Ok(());
    }
    let clock = Instant::now();
    let equations = lagrange_codegen::derive_equations(model).map_err(failed)?;
    let derived = clock.elapsed();
    let linear = lagrange_codegen::linearize(model, &equations).map_err(failed)?;
    let linearized = clock.elapsed();
    let analysis = lagrange_codegen::analyze(model, &equations, &linear).map_err(failed)?;
    let analysed = clock.elapsed();
    let _ = lagrange_codegen::emit(model, source, &equations, Some((&linear, &analysis)));
    let emitted = clock.elapsed();
    let milliseconds = |duration: Duration| duration.as_secs_f64() * 1e3;
    let _ = writeln!(
        out,
        "{} {:.1} {:.1} {:.1} {:.1}",
        model.name,
        milliseconds(derived),
        milliseconds(linearized - derived),
        milliseconds(analysed - linearized),
        milliseconds(emitted - analysed)
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run replaces its own section, keeps the text around it and the other sections, and
    /// appends a section the file does not have yet.
    #[test]
    fn a_run_replaces_its_own_section_of_the_record() {
        let text = "# Results\n\nBy hand.\n\n<!-- bench: chain -->\nold chain\n<!-- end bench: chain -->\n\nNotes.\n\n<!-- bench: spatial -->\nold spatial\n<!-- end bench: spatial -->\n";
        let replaced = replace_section(text, "chain", "<!-- bench: chain -->\nnew chain\n<!-- end bench: chain -->");
        assert_eq!(replaced, text.replace("old chain", "new chain"));
        let appended = replace_section(
            text,
            "constrained",
            "<!-- bench: constrained -->\nfour-bar\n<!-- end bench: constrained -->",
        );
        assert!(appended.starts_with(text.trim_end()));
        assert!(appended.ends_with("\n\n<!-- bench: constrained -->\nfour-bar\n<!-- end bench: constrained -->\n"));
    }

    /// Today's date is a plausible `YYYY-MM-DD`.
    #[test]
    fn today_is_a_date() {
        let date = today();
        let parts: Vec<u32> = date.split('-').map(|part| part.parse().unwrap()).collect();
        assert_eq!(date.len(), 10, "{date}");
        assert!(parts[0] >= 2024 && (1..=12).contains(&parts[1]) && (1..=31).contains(&parts[2]), "{date}");
    }
}
