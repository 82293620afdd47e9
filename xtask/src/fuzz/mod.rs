//! `cargo xtask fuzz [--cases N] [--seed S] [--time-budget SECONDS] [--keep DIR]`: a model
//! fuzzer for the totality of generation (every model either generates code that compiles and
//! is right, or is rejected with a proper error).
//!
//! - `generator`: random models as source text, from the language's grammar, seeded: valid ones
//!   (positive definite T, an equilibrium at the operating point, by construction), near-valid
//!   mutations of them, and textual mutations of the workspace's own `model!` sources.
//! - `child`: `xtask fuzz-child`, the one process that runs Symbolica: parse and generate each
//!   case in process under `catch_unwind` on a 256 MiB-stack thread; it marks each case as
//!   started and done in a results file, so that a crash (stack overflow, abort) or a hang is
//!   pinned on its case, and this process restarts it after that case.
//! - `scratch`: every emitted file of a batch compiled in one crate; its binary evaluates each
//!   model's `rhs` and `jacobians` at random samples.
//! - `oracle`: an independent hyper-dual interpreter of the IR that computes `q̈ = M⁻¹f` from T,
//!   V, D and Q, and (over dual numbers) its exact Jacobian `∂q̈/∂(x, u)`, compared with the
//!   generated `rhs` and `jacobians`.
//!
//! Findings (a panic, a crash, a hang, code that does not compile or disagrees with the oracle,
//! an improper error, an outcome against the case's expectation) are printed by class and
//! saved with their source under `--keep DIR`. The exit status is non-zero on a panic, a
//! crash, a hang, a compile failure or a mismatch.

mod child;
mod generator;
mod oracle;
mod scratch;

pub use child::run as child;

use anyhow::{Context, Result};
use generator::{Case, Expect, WorkspaceModel};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// Samples of `rhs` per compared model.
const SAMPLES: usize = 3;

/// `cargo xtask fuzz`'s options.
#[derive(Debug, clap::Args)]
pub struct Options {
    /// How many cases to generate.
    #[arg(long, default_value_t = 200)]
    cases: usize,
    /// The generator's seed (by default the clock's seconds, printed at the start).
    #[arg(long, default_value_t = clock_seed())]
    seed: u64,
    /// Stop starting new batches after this many seconds (the cases left are reported).
    #[arg(long, value_name = "SECONDS", value_parser = crate::seconds)]
    time_budget: Option<Duration>,
    /// Where the findings' sources and reports go (by default `target/fuzz/findings`).
    #[arg(long, value_name = "DIR")]
    keep: Option<PathBuf>,
    /// Cases per child process.
    #[arg(long, default_value_t = 150, value_parser = at_least_one)]
    batch: usize,
    /// Seconds one case may take before it is reported as a hang.
    #[arg(long, value_name = "SECONDS", default_value = "60", value_parser = crate::seconds)]
    case_timeout: Duration,
    /// Run only the case of this index.
    #[arg(long, value_name = "INDEX")]
    only: Option<usize>,
    /// The first case index (cases `first..first + cases`).
    #[arg(long, value_name = "INDEX", default_value_t = 0)]
    first: usize,
    /// Model files to run instead of generated cases (to check a finding or its minimal form).
    #[arg(long = "file", value_name = "PATH")]
    files: Vec<PathBuf>,
}

fn at_least_one(text: &str) -> std::result::Result<usize, String> {
    match text.parse::<usize>() {
        Ok(0) | Err(_) => Err(format!("`{text}` is not a positive number")),
        Ok(count) => Ok(count),
    }
}

fn clock_seed() -> u64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|elapsed| elapsed.as_secs()).unwrap_or(1)
}

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A finding: something the toolkit must not do.
struct Finding {
    /// The bug class (deduplicated by this key).
    class: String,
    index: usize,
    kind: String,
    detail: String,
    /// Whether it fails the run (panic, crash, hang, compile failure, mismatch).
    fatal: bool,
}

#[derive(Default)]
struct Counts {
    cases: usize,
    valid: usize,
    near_valid: usize,
    workspace: usize,
    language: usize,
    derivation: usize,
    generated: usize,
    compiled: usize,
    compile_failures: usize,
    compared: usize,
    compile_only: usize,
    samples_agreeing: usize,
    samples_skipped: usize,
    mismatches: usize,
    panics: usize,
    crashes: usize,
    timeouts: usize,
    bad_messages: usize,
    unexpected: usize,
    not_run: usize,
}

struct Fuzz {
    options: Options,
    counts: Counts,
    findings: Vec<Finding>,
    /// Every case run, for saving findings' sources.
    sources: BTreeMap<usize, (String, String)>,
    slowest: Vec<(f64, usize, String)>,
    skips: BTreeMap<String, usize>,
}

/// `cargo xtask fuzz …`.
pub fn run(options: Options) -> Result<()> {
    let root = workspace();
    // No lock here: the children that run Symbolica take the per-user lock themselves.
    let started = Instant::now();
    let models = workspace_models(&root)?;
    let work = root.join("target").join("fuzz").join("work");
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work)?;
    // The child runs from a private copy of this executable: a shared target directory may
    // rebuild `xtask` (another checkout's) while the fuzzer runs.
    let executable = work.join("xtask-fuzz-child");
    std::fs::copy(std::env::current_exe()?, &executable).context("copying the xtask executable for the fuzz child")?;
    let files: Vec<String> = options
        .files
        .iter()
        .map(|path| std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display())))
        .collect::<Result<_>>()?;
    let indices: Vec<usize> = match options.only {
        _ if !files.is_empty() => (0..files.len()).collect(),
        Some(index) => vec![index],
        None => (options.first..options.first + options.cases).collect(),
    };
    eprintln!("fuzz: seed {}, {} cases, {} workspace models to mutate", options.seed, indices.len(), models.len());
    let plain = !std::io::stderr().is_terminal();
    let progress = ProgressBar::with_draw_target(
        Some(indices.len() as u64),
        if plain { ProgressDrawTarget::hidden() } else { ProgressDrawTarget::stderr() },
    );
    if let Ok(style) = ProgressStyle::with_template("{bar:30} {pos}/{len} {elapsed_precise} {msg}") {
        progress.set_style(style);
    }
    let mut fuzz = Fuzz {
        options,
        counts: Counts::default(),
        findings: Vec::new(),
        sources: BTreeMap::new(),
        slowest: Vec::new(),
        skips: BTreeMap::new(),
    };
    let mut compile_estimate = 60.0f64;
    let mut stopped_early = false;
    for (batch_number, batch) in indices.chunks(fuzz.options.batch).enumerate() {
        if let Some(budget) = fuzz.options.time_budget {
            if started.elapsed().as_secs_f64() + compile_estimate > budget.as_secs_f64() {
                fuzz.counts.not_run += indices.len() - batch_number * fuzz.options.batch;
                stopped_early = true;
                break;
            }
        }
        let cases: Vec<Case> = batch
            .iter()
            .map(|&index| match files.get(index) {
                Some(source) => Case {
                    index,
                    kind: format!("file {}", fuzz.options.files[index].display()),
                    source: source.clone(),
                    expect: Expect::Any,
                },
                None => generator::case(fuzz.options.seed, index, &models),
            })
            .collect();
        let deadline = fuzz
            .options
            .time_budget
            .map(|budget| started + budget.saturating_sub(Duration::from_secs_f64(compile_estimate)));
        let batch_dir = work.join(format!("batch{batch_number}"));
        std::fs::create_dir_all(&batch_dir)?;
        progress.set_message(format!("batch {batch_number}: deriving"));
        let outcomes = derive_batch(&executable, &cases, &batch_dir, fuzz.options.case_timeout, deadline, &progress)?;
        if outcomes.len() < cases.len() {
            stopped_early = true;
        }
        fuzz.counts.not_run += cases.len() - outcomes.len();
        let entries = fuzz.classify(&cases, &outcomes);
        if !entries.is_empty() {
            progress.set_message(format!("batch {batch_number}: compiling {} models", entries.len()));
            if plain {
                eprintln!(
                    "fuzz: batch {batch_number}: {} cases derived, compiling {} generated models",
                    outcomes.len(),
                    entries.len()
                );
            }
            let built = scratch::build_and_run(&root, &entries, Duration::from_secs(300))?;
            compile_estimate = built.compile_seconds.max(10.0);
            progress.set_message(format!("batch {batch_number}: comparing"));
            fuzz.check_built(&cases, &entries, built)?;
        }
        if stopped_early {
            break;
        }
    }
    progress.finish_and_clear();
    let report = fuzz.report(started.elapsed(), stopped_early);
    println!("{report}");
    let keep = fuzz.options.keep.clone().unwrap_or_else(|| root.join("target").join("fuzz").join("findings"));
    fuzz.save(&keep, &report)?;
    let fatal = fuzz.findings.iter().filter(|finding| finding.fatal).count();
    if fatal > 0 {
        eprintln!(
            "error: {fatal} fatal findings (panics, crashes, hangs, compile failures, mismatches); sources under {}",
            keep.display()
        );
        std::process::exit(1);
    }
    Ok(())
}

/// The workspace's `model!` invocations, as text.
fn workspace_models(root: &Path) -> Result<Vec<WorkspaceModel>> {
    let mut files = Vec::new();
    for directory in ["models/src", "tests/it"] {
        if let Ok(entries) = std::fs::read_dir(root.join(directory)) {
            for entry in entries.flatten() {
                let path = entry.path();
                if path.extension().is_some_and(|ext| ext == "rs") {
                    files.push(path);
                }
            }
        }
    }
    files.sort();
    let mut models = Vec::new();
    for file in files {
        let text = std::fs::read_to_string(&file).with_context(|| format!("reading {}", file.display()))?;
        if !text.contains("model!") {
            continue;
        }
        let Ok(syntax) = syn::parse_file(&text) else {
            continue;
        };
        struct Finder<'a> {
            text: &'a str,
            found: Vec<WorkspaceModel>,
        }
        impl<'ast> syn::visit::Visit<'ast> for Finder<'_> {
            fn visit_macro(&mut self, mac: &'ast syn::Macro) {
                if mac.path.segments.last().is_some_and(|segment| segment.ident == "model") {
                    if let (Some(first), syn::MacroDelimiter::Brace(brace)) =
                        (mac.path.segments.first(), &mac.delimiter)
                    {
                        let start = first.ident.span().byte_range().start;
                        let end = brace.span.close().byte_range().end;
                        if start < end && end <= self.text.len() {
                            let text = self.text[start..end].to_string();
                            let name = text
                                .split("struct")
                                .nth(1)
                                .and_then(|rest| rest.split(';').next())
                                .map(|name| name.trim().to_string())
                                .unwrap_or_default();
                            self.found.push(WorkspaceModel { name, text });
                        }
                    }
                }
                syn::visit::visit_macro(self, mac);
            }
        }
        let mut finder = Finder { text: &text, found: Vec::new() };
        syn::visit::Visit::visit_file(&mut finder, &syntax);
        models.extend(finder.found);
    }
    Ok(models)
}

/// A compared case: its index, the comparison at each sample, or why there is none.
type Compared = (usize, Vec<oracle::Comparison>, Option<String>);

/// One case's outcome from the child, or what the parent saw of its end.
enum Outcome {
    Done(Value),
    Crashed(String),
    TimedOut(f64),
}

/// Runs the child over the batch through the workspace's one supervisor, which restarts it after
/// a crash or a hang; the outcomes in case order (fewer than the cases when the deadline passed).
fn derive_batch(
    executable: &Path,
    cases: &[Case],
    dir: &Path,
    case_timeout: Duration,
    deadline: Option<Instant>,
    progress: &ProgressBar,
) -> Result<Vec<(usize, Outcome)>> {
    use cargo_lagrange::supervise::{supervise, Limits, Report, Stop};
    let restarts = std::cell::Cell::new(0usize);
    // Each child gets the cases from `first` on, numbered by their place in the batch.
    let command = |first: usize, results: &Path| {
        let batch_file = dir.join(format!("cases{}.json", restarts.get()));
        restarts.set(restarts.get() + 1);
        let batch = json!({
            "out_dir": dir.display().to_string(),
            "cases": cases.iter().enumerate().skip(first).map(|(position, case)| json!({"index": position, "case": case.index, "source": case.source})).collect::<Vec<_>>(),
        });
        // A batch file that cannot be written makes the child fail, which is reported.
        let _ = serde_json::to_string(&batch).map(|text| std::fs::write(&batch_file, text));
        let mut command = Command::new(executable);
        command.arg("fuzz-child").arg(&batch_file).arg(results).env("SYMBOLICA_HIDE_BANNER", "1");
        command
    };
    let mut outcomes: Vec<(usize, Outcome)> = Vec::new();
    let limits = Limits { timeout: case_timeout, deadline };
    supervise(command, cases.len(), limits, &mut |report| {
        let (position, outcome) = match report {
            Report::Started(..) => return Ok(()),
            Report::Done(position, value) => (position, Outcome::Done(value["outcome"].clone())),
            Report::Stopped(position, Stop::Crashed { status, stderr }) => {
                (position, Outcome::Crashed(format!("{status}: {stderr}")))
            }
            Report::Stopped(position, Stop::TimedOut(spent)) => (position, Outcome::TimedOut(spent.as_secs_f64())),
        };
        progress.inc(1);
        outcomes.push((cases[position].index, outcome));
        Ok(())
    })?;
    Ok(outcomes)
}

/// Symbolica's own notation, which must not leak into error messages.
const SYMBOLICA_SYMBOLS: [char; 6] = ['⧞', '𝑖', '𝑒', '∞', '𝜋', '\u{fffd}'];

/// What is wrong with an error message, if anything.
fn message_problem(message: &str) -> Option<String> {
    if message.trim().is_empty() {
        return Some("an empty error message".into());
    }
    if let Some(symbol) = message.chars().find(|c| SYMBOLICA_SYMBOLS.contains(c)) {
        return Some(format!("Symbolica's notation `{symbol}` in an error message"));
    }
    if message.chars().any(|c| c.is_control() && c != '\n' && c != '\t') {
        return Some("a control character in an error message".into());
    }
    if message.len() > 3000 {
        return Some("an error message over 3000 bytes".into());
    }
    None
}

/// A message with numbers and quoted names blurred, for grouping findings into classes.
fn normalise(message: &str) -> String {
    let mut out = String::new();
    let mut in_quote = false;
    let mut last_digit = false;
    for c in message.chars() {
        if c == '`' {
            in_quote = !in_quote;
            if in_quote {
                out.push_str("`…`");
            }
            continue;
        }
        if in_quote {
            continue;
        }
        if c.is_ascii_digit() {
            if !last_digit {
                out.push('#');
            }
            last_digit = true;
            continue;
        }
        last_digit = false;
        out.push(c);
    }
    let out: String = out.split_whitespace().collect::<Vec<_>>().join(" ");
    out.chars().take(110).collect()
}

/// The mutation's name without its numbers (`200 nested parentheses` → `# nested parentheses`).
fn kind_class(kind: &str) -> String {
    normalise(kind.split(':').nth(1).unwrap_or(kind).trim())
}

impl Fuzz {
    fn finding(&mut self, case: &Case, class: String, detail: String, fatal: bool) {
        self.findings.push(Finding { class, index: case.index, kind: case.kind.clone(), detail, fatal });
    }

    /// Sorts each case's outcome into the counts and findings; the generated models to build.
    fn classify(&mut self, cases: &[Case], outcomes: &[(usize, Outcome)]) -> Vec<scratch::Entry> {
        let by_index: BTreeMap<usize, &Case> = cases.iter().map(|case| (case.index, case)).collect();
        let mut entries = Vec::new();
        for (index, outcome) in outcomes {
            let Some(case) = by_index.get(index).copied() else {
                continue;
            };
            self.sources.insert(case.index, (case.kind.clone(), case.source.clone()));
            self.counts.cases += 1;
            match case.kind.split([' ', ':']).next() {
                Some("valid") => self.counts.valid += 1,
                Some("near-valid") => self.counts.near_valid += 1,
                _ => self.counts.workspace += 1,
            }
            let outcome = match outcome {
                Outcome::Crashed(status) => {
                    self.counts.crashes += 1;
                    let class = if status.contains("overflowed its stack") {
                        "crash: stack overflow".to_string()
                    } else {
                        format!("crash: {}", normalise(status.split(':').next().unwrap_or(status)))
                    };
                    self.finding(case, class, status.clone(), true);
                    continue;
                }
                Outcome::TimedOut(seconds) => {
                    self.counts.timeouts += 1;
                    self.finding(
                        case,
                        format!(
                            "hang: generation takes over {:.0} s ({})",
                            self.options.case_timeout.as_secs_f64(),
                            kind_class(&case.kind)
                        ),
                        format!("stopped after {seconds:.0} s"),
                        true,
                    );
                    continue;
                }
                Outcome::Done(outcome) => outcome,
            };
            let kind = outcome["kind"].as_str().unwrap_or_default();
            if let Some(ms) = outcome["ms"].as_f64() {
                self.slowest.push((ms, case.index, case.kind.clone()));
            }
            match kind {
                "panic" => self.classify_panic(case, outcome),
                "not_a_file" | "no_model" | "language" => self.classify_language(case, kind, outcome),
                "derivation" => self.classify_derivation(case, outcome),
                "generated" => entries.extend(self.classify_generated(case, outcome)),
                other => {
                    self.finding(case, format!("fuzzer: unexpected outcome {other}"), outcome.to_string(), false);
                }
            }
        }
        entries
    }

    /// A case that panicked: a finding classed by where it panicked (the workspace frame, else
    /// the message).
    fn classify_panic(&mut self, case: &Case, outcome: &Value) {
        self.counts.panics += 1;
        let message = outcome["message"].as_str().unwrap_or_default().to_string();
        let phase = outcome["phase"].as_str().unwrap_or_default();
        // The class is where it panicked: the workspace frame, else the message.
        let place = message
            .rsplit_once("; from ")
            .map(|(_, from)| from.trim_end_matches(')').to_string())
            .or_else(|| message.rsplit_once("(at ").map(|(_, at)| at.trim_end_matches(')').to_string()))
            .unwrap_or_default();
        let text = message.split(" (at ").next().unwrap_or_default();
        self.finding(
            case,
            format!("panic in {phase} at {place}: {}", normalise(text).chars().take(70).collect::<String>()),
            message,
            true,
        );
    }

    /// A case the language rejected: unexpected when it should be valid, and its messages
    /// checked (wording, a span inside the model).
    fn classify_language(&mut self, case: &Case, kind: &str, outcome: &Value) {
        self.counts.language += 1;
        if case.expect == Expect::Success {
            self.counts.unexpected += 1;
            let detail = outcome.to_string();
            self.finding(
                case,
                format!("a valid model is rejected by the language ({})", kind_class(&case.kind)),
                detail,
                false,
            );
        }
        let model_line = outcome["model_line"].as_u64().unwrap_or(0);
        for error in outcome["errors"].as_array().into_iter().flatten() {
            let message = error["message"].as_str().unwrap_or_default();
            if let Some(problem) = message_problem(message) {
                self.counts.bad_messages += 1;
                self.finding(case, format!("language error: {problem}"), message.to_string(), false);
            }
            let line = error["line"].as_u64().unwrap_or(0);
            if kind == "language" && line < model_line {
                self.counts.bad_messages += 1;
                self.finding(
                    case,
                    format!("language error without a span in the model: {}", normalise(message)),
                    format!("at line {line}, the model starts at line {model_line}: {message}"),
                    false,
                );
            }
        }
    }

    /// A case whose derivation failed: unexpected for a valid model or one the language should
    /// have caught, and its message checked.
    fn classify_derivation(&mut self, case: &Case, outcome: &Value) {
        self.counts.derivation += 1;
        let message = outcome["message"].as_str().unwrap_or_default().to_string();
        let variant = outcome["variant"].as_str().unwrap_or_default().to_string();
        if let Some(problem) = message_problem(&message) {
            self.counts.bad_messages += 1;
            self.finding(
                case,
                format!("derivation error {variant}: {problem}"),
                scratch::shorten(&message, 3000),
                false,
            );
        }
        if variant == "Unsupported" {
            self.finding(
                case,
                format!(
                    "derivation error Unsupported (the CAS bridge cannot represent a result): {}",
                    normalise(&message).chars().take(60).collect::<String>()
                ),
                scratch::shorten(&message, 3000),
                false,
            );
        }
        match case.expect {
            Expect::Success => {
                self.counts.unexpected += 1;
                self.finding(
                    case,
                    format!("a valid model fails to derive: {variant}"),
                    scratch::shorten(&message, 3000),
                    false,
                );
            }
            Expect::LanguageError => {
                self.counts.unexpected += 1;
                self.finding(
                    case,
                    format!("the language accepts {} (the derivation catches it: {variant})", kind_class(&case.kind)),
                    scratch::shorten(&message, 1000),
                    false,
                );
            }
            _ => {}
        }
    }

    /// A case that generated code: unexpected where an error was expected; the entry to compile
    /// and compare, with its samples where the oracle covers it.
    fn classify_generated(&mut self, case: &Case, outcome: &Value) -> Option<scratch::Entry> {
        self.counts.generated += 1;
        if outcome["bytes"].as_u64().unwrap_or(0) == 0 {
            self.finding(case, "generation succeeded with an empty file".into(), String::new(), true);
            return None;
        }
        match case.expect {
            Expect::LanguageError | Expect::Error => {
                self.counts.unexpected += 1;
                self.finding(
                    case,
                    format!("accepted without an error: {}", kind_class(&case.kind)),
                    format!("expected {}, but it generated code", case.expect.name()),
                    false,
                );
            }
            _ => {}
        }
        let compare = outcome["compare"].as_bool().unwrap_or(false);
        let parameters: Vec<String> = outcome["parameters"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|name| name.as_str().unwrap_or_default().to_string())
            .collect();
        let coordinates = outcome["coordinates"].as_u64().unwrap_or(0) as usize;
        let inputs = outcome["inputs"].as_u64().unwrap_or(0) as usize;
        let samples = if compare {
            samples(self.options.seed, case.index, parameters.len(), coordinates, inputs)
        } else {
            Vec::new()
        };
        Some(scratch::Entry {
            index: case.index,
            file: PathBuf::from(outcome["file"].as_str().unwrap_or_default()),
            name: outcome["name"].as_str().unwrap_or_default().to_string(),
            parameters,
            coordinates,
            inputs,
            samples,
        })
    }

    /// Compile failures, evaluation failures and the oracle's comparison.
    fn check_built(&mut self, cases: &[Case], entries: &[scratch::Entry], built: scratch::Built) -> Result<()> {
        let by_index: BTreeMap<usize, &Case> = cases.iter().map(|case| (case.index, case)).collect();
        self.counts.compiled += built.compiled.len();
        for (index, message, in_generated) in &built.failures {
            let Some(case) = by_index.get(index).copied() else {
                continue;
            };
            self.counts.compile_failures += 1;
            let first = message.lines().find(|line| line.starts_with("error")).unwrap_or("error").to_string();
            let place = if *in_generated { "the generated code" } else { "the harness's use of the generated type" };
            self.finding(
                case,
                format!("compile failure in {place}: {}", normalise(&first)),
                scratch::shorten(message, 4000),
                true,
            );
        }
        // The comparison parses the models again, on a large stack like the child's.
        let compared = std::thread::scope(|scope| -> Result<Vec<Compared>> {
            let handle = std::thread::Builder::new().stack_size(child::STACK_BYTES).spawn_scoped(scope, || {
                let mut results = Vec::new();
                for entry in entries {
                    if entry.samples.is_empty() || !built.compiled.contains(&entry.index) {
                        continue;
                    }
                    let Some(case) = by_index.get(&entry.index) else {
                        continue;
                    };
                    let model = lagrange_syntax::models_in_source(&case.source)
                        .ok()
                        .and_then(|found| found.into_iter().next())
                        .and_then(|found| found.models.ok())
                        .and_then(|models| models.into_iter().next());
                    let Some(model) = model else {
                        results.push((entry.index, Vec::new(), Some("the case no longer parses".to_string())));
                        continue;
                    };
                    match built.outputs.get(&entry.index) {
                        Some(scratch::Output::Samples(values)) => {
                            let comparisons = entry
                                .samples
                                .iter()
                                .zip(values)
                                .map(|(sample, value)| oracle::compare(&model, sample, value))
                                .collect();
                            results.push((entry.index, comparisons, None));
                        }
                        Some(scratch::Output::Panic(message)) => results.push((
                            entry.index,
                            Vec::new(),
                            Some(format!("the generated code panicked: {message}")),
                        )),
                        Some(scratch::Output::Missing(why)) => {
                            results.push((entry.index, Vec::new(), Some(format!("no result: {why}"))))
                        }
                        None => results.push((entry.index, Vec::new(), Some("no result".to_string()))),
                    }
                }
                results
            })?;
            handle.join().map_err(|_| anyhow::anyhow!("the oracle panicked"))
        })?;
        self.counts.compile_only +=
            entries.iter().filter(|entry| entry.samples.is_empty() && built.compiled.contains(&entry.index)).count();
        for (index, comparisons, failure) in compared {
            let Some(case) = by_index.get(&index).copied() else {
                continue;
            };
            self.counts.compared += 1;
            if let Some(failure) = failure {
                self.counts.mismatches += 1;
                self.finding(case, format!("evaluation: {}", normalise(&failure)), failure, true);
                continue;
            }
            let mut mismatch = None;
            for comparison in comparisons {
                match comparison {
                    oracle::Comparison::Agree => self.counts.samples_agreeing += 1,
                    oracle::Comparison::Skipped(skip) => {
                        self.counts.samples_skipped += 1;
                        let key = match skip {
                            oracle::Skip::NonFinite => "non-finite".to_string(),
                            oracle::Skip::IllConditioned => "ill-conditioned M".to_string(),
                            oracle::Skip::Unsupported(what) => format!("unsupported {what}"),
                            oracle::Skip::TooDeep => "too deep".to_string(),
                        };
                        *self.skips.entry(key).or_default() += 1;
                    }
                    oracle::Comparison::Mismatch(detail) => {
                        if mismatch.is_none() {
                            mismatch = Some(detail);
                        }
                    }
                }
            }
            if let Some(detail) = mismatch {
                self.counts.mismatches += 1;
                let class = if detail.starts_with("the generated rhs failed") {
                    "mismatch: the generated rhs fails where the oracle is finite".to_string()
                } else {
                    format!("mismatch: generated rhs differs from the oracle ({})", kind_class(&case.kind))
                };
                self.finding(case, class, detail, true);
            }
        }
        Ok(())
    }

    fn report(&mut self, elapsed: Duration, stopped_early: bool) -> String {
        let c = &self.counts;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "\nModel fuzzer: seed {}, {:.0} s{}\n",
            self.options.seed,
            elapsed.as_secs_f64(),
            if stopped_early { " (stopped at the time budget)" } else { "" }
        );
        let rows: [(&str, usize); 20] = [
            ("cases run", c.cases),
            ("  valid by construction", c.valid),
            ("  near-valid mutations", c.near_valid),
            ("  workspace model mutations", c.workspace),
            ("rejected by the language", c.language),
            ("derivation errors", c.derivation),
            ("generated", c.generated),
            ("compiled", c.compiled),
            ("compile failures", c.compile_failures),
            ("compared with the oracle (models)", c.compared),
            ("  samples agreeing", c.samples_agreeing),
            ("  samples skipped (oracle)", c.samples_skipped),
            ("compile-only (formulation the oracle lacks)", c.compile_only),
            ("mismatches", c.mismatches),
            ("panics", c.panics),
            ("crashes (abort, stack overflow)", c.crashes),
            ("hangs (case timeout)", c.timeouts),
            ("improper error messages", c.bad_messages),
            ("outcomes against expectation", c.unexpected),
            ("not run (time budget)", c.not_run),
        ];
        let _ = writeln!(out, "| count | value |\n|---|---:|");
        for (name, value) in rows {
            let _ = writeln!(out, "| {name} | {value} |");
        }
        if !self.skips.is_empty() {
            let skips: Vec<String> = self.skips.iter().map(|(why, count)| format!("{why} {count}")).collect();
            let _ = writeln!(out, "\nOracle samples skipped: {}", skips.join(", "));
        }
        self.slowest.sort_by(|a, b| b.0.total_cmp(&a.0));
        let slowest: Vec<String> =
            self.slowest.iter().take(3).map(|(ms, index, kind)| format!("case {index} {ms:.0} ms ({kind})")).collect();
        if !slowest.is_empty() {
            let _ = writeln!(out, "Slowest: {}", slowest.join("; "));
        }
        let mut classes: BTreeMap<(bool, String), Vec<&Finding>> = BTreeMap::new();
        for finding in &self.findings {
            classes.entry((!finding.fatal, finding.class.clone())).or_default().push(finding);
        }
        let _ = writeln!(
            out,
            "\n{} findings in {} classes ({} fatal):",
            self.findings.len(),
            classes.len(),
            self.findings.iter().filter(|finding| finding.fatal).count()
        );
        for ((not_fatal, class), findings) in &classes {
            let first = findings[0];
            let cases: Vec<String> = findings.iter().take(8).map(|finding| finding.index.to_string()).collect();
            let _ = writeln!(
                out,
                "\n- [{}] {class} — {} case(s): {}{}",
                if *not_fatal { "finding" } else { "FATAL" },
                findings.len(),
                cases.join(", "),
                if findings.len() > 8 { ", …" } else { "" }
            );
            let _ = writeln!(
                out,
                "  first: case {} ({}), seed {}: {}",
                first.index,
                first.kind,
                self.options.seed,
                scratch::shorten(&first.detail.replace('\n', " "), 400)
            );
        }
        out
    }

    fn save(&self, keep: &Path, report: &str) -> Result<()> {
        if self.findings.is_empty() {
            return Ok(());
        }
        std::fs::create_dir_all(keep).with_context(|| format!("creating {}", keep.display()))?;
        let seed = self.options.seed;
        let mut by_case: BTreeMap<usize, Vec<&Finding>> = BTreeMap::new();
        for finding in &self.findings {
            by_case.entry(finding.index).or_default().push(finding);
        }
        for (index, findings) in by_case {
            let Some((kind, source)) = self.sources.get(&index) else {
                continue;
            };
            std::fs::write(keep.join(format!("seed{seed}-case{index}.rs")), source)?;
            let mut text =
                format!("seed {seed}, case {index} ({kind}); rerun: cargo xtask fuzz --seed {seed} --only {index}\n");
            for finding in findings {
                let _ = writeln!(
                    text,
                    "\n[{}] {}\n{}",
                    if finding.fatal { "FATAL" } else { "finding" },
                    finding.class,
                    finding.detail
                );
            }
            std::fs::write(keep.join(format!("seed{seed}-case{index}.txt")), text)?;
        }
        std::fs::write(keep.join(format!("seed{seed}-summary.md")), report)?;
        Ok(())
    }
}

/// The samples of a compared model: parameters in [0.5, 2], q and q̇ in [−1, 1], inputs in
/// [−1, 1], t in [0, 2].
fn samples(seed: u64, index: usize, parameters: usize, coordinates: usize, inputs: usize) -> Vec<oracle::Sample> {
    let mut rng = StdRng::seed_from_u64(generator::mix(seed, index as u64, 0x7361_6d70_6c65));
    (0..SAMPLES)
        .map(|_| oracle::Sample {
            parameters: (0..parameters).map(|_| rng.random_range(0.5..2.0)).collect(),
            state: (0..2 * coordinates).map(|_| rng.random_range(-1.0..1.0)).collect(),
            inputs: (0..inputs).map(|_| rng.random_range(-1.0..1.0)).collect(),
            time: rng.random_range(0.0..2.0),
        })
        .collect()
}
