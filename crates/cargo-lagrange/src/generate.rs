//! `cargo lagrange generate`: model sources in, `generated/*.rs` out.

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use lagrange_syntax::layout::workspace_root;
use lagrange_syntax::Model;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A model found in a source file, or built in code.
pub struct FoundModel {
    /// The parsed model.
    pub model: Model,
    /// Where it is declared, `path:line`, relative to the workspace root.
    pub source: String,
}

/// The stack of the thread that derives: deep expressions recurse in the derivation and in
/// Symbolica, and a stack overflow would abort the whole run.
pub(crate) const DERIVATION_STACK: usize = 512 << 20;

/// How long one model's derivation may take before it is stopped and reported as failed, unless
/// `--timeout` says otherwise: the workspace's largest model takes seconds.
pub const DEFAULT_TIMEOUT: Duration = Duration::from_secs(600);

/// Models a generator builds in code, beside those declared in sources: this workspace's
/// families (`lagrange_families`), which `cargo xtask generate` passes; the general CLI passes
/// [`NONE`]. A generated file whose model was built in code is never swept as an orphan by a
/// generator that does not build it.
#[derive(Clone, Copy)]
pub struct Built {
    /// Where they come from, for the generated files' third line (`lagrange_families`).
    pub label: &'static str,
    /// The models.
    pub models: fn() -> Vec<Model>,
}

/// No models built in code.
pub const NONE: Built = Built { label: "", models: Vec::new };

/// The third line of a generated file names its source; for a model built in code it starts so.
const BUILT_IN_CODE: &str = "built in code by";

/// Where the models are derived.
pub enum Derivation {
    /// In child processes (`cargo-lagrange generate-child`, or the xtask's), one model at a time under a timeout: a
    /// derivation that hangs or crashes (the CAS cannot be interrupted) is killed and reported,
    /// and a new child goes on with the next model.
    Supervised {
        /// How long one model's derivation may take before its child is killed.
        timeout: Duration,
    },
    /// In this process, on a thread of its own (the tests).
    #[cfg_attr(not(test), allow(dead_code))]
    InProcess,
}

/// `cargo lagrange generate [--check]` for the workspace around `manifest_dir`: derives every
/// model (those declared in its sources and those `built` in code) and writes what changed into
/// `generated/`, removing files no model declares; with `check`, writes nothing.
///
/// # Errors
///
/// Invalid models, unreadable sources and failed derivations, all listed (the other models are
/// still generated), and, with `check`, the stale or orphaned files.
pub fn run(manifest_dir: &Path, check: bool, derivation: Derivation, built: Built) -> Result<()> {
    let root = workspace_root(manifest_dir);
    match derivation {
        Derivation::Supervised { timeout } => {
            let executable = std::env::current_exe().context("finding this executable")?;
            let command = |from: usize, results: &Path| {
                let mut command = std::process::Command::new(&executable);
                command.arg("generate-child").arg(&root).arg(from.to_string()).arg(results);
                command
            };
            run_with(&root, check, built, |found, report| {
                let names: Vec<String> = found.models.iter().map(|found| found.model.name.clone()).collect();
                supervise(command, &names, timeout, report)
            })
        }
        Derivation::InProcess => {
            // All of Symbolica's work happens on this one thread (it allows one thread per user).
            std::thread::Builder::new()
                .name("generate".into())
                .stack_size(DERIVATION_STACK)
                .spawn(move || {
                    run_with(&root, check, built, |found, report| {
                        lagrange_codegen::hold_symbolica_lock();
                        for (index, model) in found.models.iter().enumerate() {
                            report(Event::Started(index))?;
                            report(Event::Done(index, derive_one(model)))?;
                        }
                        Ok(())
                    })
                })
                .context("starting the derivation thread")?
                .join()
                .unwrap_or_else(|_| bail!("the derivation thread panicked"))
        }
    }
}

/// A generated file, with what its summary line shows.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct Derived {
    /// The generated file's text.
    pub text: String,
    /// The emitted code's operation count before common subexpressions are shared.
    pub before_cse: usize,
    /// The operation count after.
    pub after_cse: usize,
    /// How long the derivation took, in milliseconds.
    pub milliseconds: f64,
}

/// What the derivation of the models reports, in order.
pub enum Event {
    /// The derivation of model `index` started.
    Started(usize),
    /// Model `index` is derived, or failed with this message.
    Done(usize, std::result::Result<Derived, String>),
}

/// Derives one model, turning a panic (a bug in the toolkit or the CAS) into an error, so that
/// one model's failure never stops the others.
fn derive_one(found: &FoundModel) -> std::result::Result<Derived, String> {
    let started = Instant::now();
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        lagrange_codegen::generate(&found.model, &found.source)
    })) {
        Ok(Ok(emitted)) => Ok(Derived {
            text: emitted.text,
            before_cse: emitted.operations.before_cse,
            after_cse: emitted.operations.after_cse,
            milliseconds: started.elapsed().as_secs_f64() * 1e3,
        }),
        Ok(Err(error)) => Err(error.to_string()),
        Err(panic) => {
            let message = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|text| text.to_string()))
                .unwrap_or_default();
            Err(format!("internal error (a bug in lagrange, please report it): {message}"))
        }
    }
}

/// `generate-child ROOT FROM RESULTS`: derives the models of ROOT from index FROM on, and
/// appends to RESULTS a `started` line before each and a `done` line (JSON) after it, flushed,
/// so that its parent can tell which model hung or crashed it. Only this process runs
/// Symbolica, whose licence banner goes to its standard output, which the parent discards.
pub fn child(root: &Path, from: usize, results: &Path, built: Built) -> Result<()> {
    let (root, results) = (root.to_path_buf(), results.to_path_buf());
    std::thread::Builder::new()
        .name("generate".into())
        .stack_size(DERIVATION_STACK)
        .spawn(move || -> Result<()> {
            use std::io::Write;
            lagrange_codegen::hold_symbolica_lock();
            let found = find_models(&root, built)?;
            let mut file = std::fs::File::options()
                .append(true)
                .open(&results)
                .with_context(|| format!("opening {}", results.display()))?;
            for (index, model) in found.models.iter().enumerate().skip(from) {
                writeln!(file, "{}", serde_json::json!({ "started": index, "name": model.model.name }))?;
                file.flush()?;
                let outcome = match derive_one(model) {
                    Ok(derived) => serde_json::json!({ "done": index, "name": model.model.name, "derived": derived }),
                    Err(error) => serde_json::json!({ "done": index, "name": model.model.name, "error": error }),
                };
                writeln!(file, "{outcome}")?;
                file.flush()?;
            }
            Ok(())
        })
        .context("starting the derivation thread")?
        .join()
        .unwrap_or_else(|_| bail!("the derivation thread panicked"))
}

/// Runs child processes (`command(from, results)`) until every one of `names` is done: a child
/// that takes longer than `timeout` over one model is killed, one that exits before finishing
/// a model crashed, and either way that model fails and a new child starts after it
/// ([`crate::supervise`]).
pub fn supervise(
    command: impl Fn(usize, &Path) -> std::process::Command,
    names: &[String],
    timeout: Duration,
    report: &mut dyn FnMut(Event) -> Result<()>,
) -> Result<()> {
    let limits = crate::supervise::Limits { timeout, deadline: None };
    crate::supervise::supervise(command, names.len(), limits, &mut |line| {
        let (index, value) = match &line {
            crate::supervise::Report::Started(index, value) | crate::supervise::Report::Done(index, value) => {
                (*index, *value)
            }
            crate::supervise::Report::Stopped(index, stop) => {
                let message = match stop {
                    crate::supervise::Stop::Crashed { status, stderr } => format!(
                        "the derivation crashed ({status}{}); this is a bug in lagrange or its computer-algebra system, please report it",
                        if stderr.is_empty() { String::new() } else { format!(": {stderr}") }
                    ),
                    crate::supervise::Stop::TimedOut(_) => format!(
                        "the derivation did not finish within {} s and was stopped (`--timeout SECONDS` allows longer)",
                        timeout.as_secs_f64()
                    ),
                };
                return report(Event::Done(*index, Err(message)));
            }
        };
        let name = value["name"].as_str().unwrap_or_default();
        if names.get(index).map(String::as_str) != Some(name) {
            bail!("the model sources changed while they were derived (model {index} is now `{name}`); run the command again");
        }
        match line {
            crate::supervise::Report::Started(..) => report(Event::Started(index)),
            _ => {
                let derived = match value.get("derived") {
                    Some(derived) => Ok(serde_json::from_value(derived.clone())?),
                    None => Err(value["error"].as_str().unwrap_or_default().to_string()),
                };
                report(Event::Done(index, derived))
            }
        }
    })?;
    Ok(())
}

fn run_with(
    root: &Path,
    check: bool,
    built: Built,
    derive: impl FnOnce(&FoundModels, &mut dyn FnMut(Event) -> Result<()>) -> Result<()>,
) -> Result<()> {
    let found = find_models(root, built)?;
    let models = &found.models;
    let declared_stems = &found.declared_stems;
    let mut failures = found.errors.clone();
    let generated_dir = lagrange_syntax::layout::generated_dir(root);
    let progress = ProgressBar::new(models.len() as u64);
    progress.set_style(
        ProgressStyle::with_template("{spinner} [{pos}/{len}] {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    let mut stale = Vec::new();
    derive(&found, &mut |event| {
        match event {
            Event::Started(index) => progress.set_message(format!("deriving {}", models[index].model.name)),
            Event::Done(index, Ok(generated)) => {
                let found = &models[index];
                let stem = found.model.file_stem();
                let path = generated_dir.join(format!("{stem}.rs"));
                let changed = ensure_file_contents(&path, &generated.text, check)?;
                let line = format!(
                    "{:<28} {:>2} coordinates  {:>8.1} ms  operations {:>6} -> {:<6} {}",
                    found.model.name,
                    found.model.coordinates.len(),
                    generated.milliseconds,
                    generated.before_cse,
                    generated.after_cse,
                    match (changed, check) {
                        (false, _) => "up to date",
                        (true, true) => "STALE",
                        (true, false) => "written",
                    }
                );
                // indicatif drops `println` when its bar is hidden (output is not a terminal).
                if progress.is_hidden() {
                    println!("{line}");
                } else {
                    progress.println(line);
                }
                if changed && check {
                    stale.push(format!("generated/{stem}.rs"));
                }
                progress.inc(1);
            }
            // The model's last good file (if any) is kept: it still declares the model.
            Event::Done(index, Err(error)) => {
                let found = &models[index];
                failures.push(format!("error: model `{}` ({}): {error}", found.model.name, found.source));
                progress.inc(1);
            }
        }
        Ok(())
    })?;
    progress.finish_and_clear();
    // Generated files whose model is gone: only files this tool wrote (the `@generated` header),
    // and only when every source file could be read, so that a syntax error elsewhere never
    // deletes a good file.
    let sources_complete = failures.iter().all(|failure| !failure.starts_with(UNREADABLE));
    if let (true, Ok(entries)) = (sources_complete, std::fs::read_dir(&generated_dir)) {
        let mut orphans: Vec<PathBuf> = entries
            .filter_map(|entry| entry.ok().map(|entry| entry.path()))
            .filter(|path| {
                let stem = path.file_stem().map(|stem| stem.to_string_lossy().into_owned()).unwrap_or_default();
                path.extension().is_some_and(|ext| ext == "rs")
                    && !declared_stems.contains(&stem)
                    && is_generated_file(path)
                    && !is_built_in_code(path)
            })
            .collect();
        orphans.sort();
        for orphan in orphans {
            let shown = format!(
                "generated/{}",
                orphan.file_name().map(|name| name.to_string_lossy().into_owned()).unwrap_or_default()
            );
            if check {
                stale.push(format!("{shown} (no model declares it)"));
            } else {
                std::fs::remove_file(&orphan).with_context(|| format!("removing {shown}"))?;
                println!("removed {shown}: no model declares it");
            }
        }
    }
    if !failures.is_empty() {
        bail!(
            "{} failed ({} models generated):\n{}",
            if failures.len() == 1 {
                "1 model or file".to_string()
            } else {
                format!("{} models or files", failures.len())
            },
            models.len() - failures.iter().filter(|failure| failure.starts_with("error: model")).count(),
            failures.join("\n")
        );
    }
    if !stale.is_empty() {
        bail!("generated code is out of date: {}; run `cargo lagrange generate`", stale.join(", "));
    }
    println!("{} models, generated/ {}", models.len(), if check { "is up to date" } else { "written" });
    Ok(())
}

/// What `find_models` found: the valid models, an error line per invalid model or unreadable
/// file, and the file stem of every model declared, valid or not (their files are no orphans).
pub struct FoundModels {
    /// The valid models, in path order, then those built in code.
    pub models: Vec<FoundModel>,
    /// An error line per invalid model or unreadable source file.
    pub errors: Vec<String>,
    /// The file stem (`simple_pendulum`) of every model declared, valid or not.
    pub declared_stems: std::collections::BTreeSet<String>,
}

impl FoundModels {
    /// The model called `name`.
    ///
    /// # Errors
    ///
    /// None of that name: the error lists the models there are.
    pub fn named(&self, name: &str, root: &Path) -> Result<&FoundModel> {
        if let Some(found) = self.models.iter().find(|found| found.model.name == name) {
            return Ok(found);
        }
        let mut known: Vec<&str> = self.models.iter().map(|found| found.model.name.as_str()).collect();
        known.sort_unstable();
        bail!(
            "no model `{name}` in {}; the models are: {}",
            root.display(),
            if known.is_empty() { "none".to_string() } else { known.join(", ") }
        )
    }
}

/// The prefix of an error about a source file that could not be read as Rust.
const UNREADABLE: &str = "error: cannot read models from";
/// The prefix of an error about an invalid model.
const INVALID: &str = "error: invalid model";

/// Every model of the workspace: each `model!` in its crates' modules (their module trees from
/// the crate roots, by `cargo metadata` and their `mod` declarations), in path order, then the
/// models it builds in code. An invalid model or an unparseable file is an error line, and the
/// others are still found.
pub fn find_models(root: &Path, built: Built) -> Result<FoundModels> {
    let files = crate::sources::workspace_sources(root)?;
    // The sources' paths are canonical; so must the root be that they are shown relative to.
    let canonical_root = root.canonicalize().unwrap_or_else(|_| root.to_path_buf());
    let mut models = Vec::new();
    let mut errors = Vec::new();
    let mut declared_stems = std::collections::BTreeSet::new();
    for file in files {
        let Ok(text) = std::fs::read_to_string(&file) else {
            // Not UTF-8: not a Rust source rustc would accept either.
            continue;
        };
        if !text.contains("model!") {
            continue;
        }
        let relative = file.strip_prefix(&canonical_root).unwrap_or(&file).display().to_string();
        let invocations = match lagrange_syntax::models_in_source(&text) {
            Ok(invocations) => invocations,
            Err(error) => {
                let start = error.span().start();
                errors.push(format!("{UNREADABLE} {relative}:{}:{}: {error}", start.line, start.column + 1));
                continue;
            }
        };
        for mut invocation in invocations {
            declared_stems.extend(invocation.file_stems());
            match std::mem::replace(&mut invocation.models, Ok(Vec::new())) {
                Ok(found) => models.extend(found.into_iter().map(|model| FoundModel {
                    source: format!("{relative}:{}", invocation.line_of(&model.name)),
                    model,
                })),
                Err(error) => {
                    let names: Vec<&str> = invocation.names.iter().map(|(name, _)| name.as_str()).collect();
                    let name = if names.is_empty() { "?".to_owned() } else { names.join("`, `") };
                    let parts: Vec<String> = error
                        .into_iter()
                        .map(|part| {
                            let start = part.span().start();
                            format!("  {relative}:{}:{}: {part}", start.line, start.column + 1)
                        })
                        .collect();
                    errors.push(format!("{INVALID} `{name}` ({relative}:{}):\n{}", invocation.line, parts.join("\n")));
                }
            }
        }
    }
    for model in (built.models)() {
        declared_stems.insert(model.file_stem());
        models.push(FoundModel { source: format!("{BUILT_IN_CODE} {} ({})", built.label, model.name), model });
    }
    let mut names = std::collections::BTreeMap::new();
    let mut clashing = std::collections::BTreeSet::new();
    for found in &models {
        if let Some(previous) = names.insert(found.model.file_stem(), found.source.clone()) {
            errors.push(format!(
                "error: two models generate generated/{}.rs: {previous} and {}",
                found.model.file_stem(),
                found.source
            ));
            clashing.insert(found.model.file_stem());
        }
    }
    // Neither of two clashing models is written: which one would win is arbitrary.
    models.retain(|found| !clashing.contains(&found.model.file_stem()));
    Ok(FoundModels { models, errors, declared_stems })
}

/// Whether `path` was written by this tool: its first line is the `@generated` header.
fn is_generated_file(path: &Path) -> bool {
    use std::io::BufRead;
    let Ok(file) = std::fs::File::open(path) else {
        return false;
    };
    let mut first = String::new();
    std::io::BufReader::new(file).read_line(&mut first).is_ok()
        && first.trim_end() == lagrange_syntax::layout::GENERATED_HEADER
}

/// Whether the generated file at `path` is of a model built in code (its third line says so):
/// only the generator that builds the model may remove it.
fn is_built_in_code(path: &Path) -> bool {
    std::fs::read_to_string(path)
        .is_ok_and(|text| text.lines().nth(2).is_some_and(|line| line.contains(&format!("from {BUILT_IN_CODE} "))))
}

/// Makes `path` hold `contents`. In check mode nothing is written; the result says whether the
/// file differs. In write mode the file is replaced atomically, and only when it differs.
pub fn ensure_file_contents(path: &Path, contents: &str, check: bool) -> Result<bool> {
    let current = std::fs::read_to_string(path).ok().map(|text| text.replace("\r\n", "\n"));
    if current.as_deref() == Some(contents) {
        return Ok(false);
    }
    if check {
        return Ok(true);
    }
    let directory = path.parent().context("generated file has no directory")?;
    std::fs::create_dir_all(directory).with_context(|| format!("creating {}", directory.display()))?;
    // A name unique to this process and call, so concurrent writers never share a temporary,
    // removed again if the rename fails.
    static COUNTER: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let unique = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let temporary = directory.join(format!(
        ".{}.{}-{unique}.tmp",
        path.file_name().map(|name| name.to_string_lossy().into_owned()).unwrap_or_default(),
        std::process::id()
    ));
    let written = std::fs::write(&temporary, contents)
        .with_context(|| format!("writing {}", temporary.display()))
        .and_then(|()| std::fs::rename(&temporary, path).with_context(|| format!("replacing {}", path.display())));
    if written.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    written.map(|()| true)
}

#[cfg(test)]
mod tests {
    /// A crate of its own (models are read from crates' module trees).
    const SCRATCH_MANIFEST: &str =
        "[package]\nname = \"scratch\"\nversion = \"0.0.0\"\nedition = \"2021\"\n\n[workspace]\n";

    /// `cargo test` fails when generated/ is stale, as `cargo lagrange generate --check` does.
    #[test]
    fn generated_code_is_up_to_date() {
        let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
        if let Err(error) = super::run(
            &root,
            true,
            super::Derivation::InProcess,
            super::Built { label: "lagrange_families", models: lagrange_families::workspace_models },
        ) {
            panic!("{error}");
        }
    }

    /// A derivation error names the model, its file and its line, and nothing is written.
    #[test]
    fn derivation_errors_name_the_model_file_and_line() {
        let root = std::env::temp_dir().join(format!("lagrange-xtask-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(root.join("src")).unwrap();
        std::fs::write(root.join("Cargo.toml"), SCRATCH_MANIFEST).unwrap();
        let source = "//! A model whose operating point is not an equilibrium.\n\nlagrange_runtime::model! {\n    pub struct Tilted;\n    coordinates { theta }\n    parameters { m, l, g }\n    kinetic = m / 2 * (l * theta.dot()).powi(2);\n    potential = -m * g * l * cos(theta);\n    operating_point { theta = 1 }\n}\n";
        std::fs::write(root.join("src/lib.rs"), source).unwrap();
        let error = super::run(&root, false, super::Derivation::InProcess, super::NONE).unwrap_err().to_string();
        assert!(error.contains("error: model `Tilted` (src/lib.rs:3)"), "{error}");
        assert!(error.contains("the equation of `theta` has residual -m*l*g*sin(1)"), "{error}");
        assert!(!root.join("generated/tilted.rs").exists());
    }

    /// One failing model stops neither the others nor keeps its last good file from staying;
    /// the orphan sweep removes only generated files whose model is gone.
    #[test]
    fn a_failing_model_keeps_its_last_good_file() {
        let root = std::env::temp_dir().join(format!("lagrange-xtask-keep-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(root.join("src")).unwrap();
        std::fs::write(root.join("Cargo.toml"), SCRATCH_MANIFEST).unwrap();
        let model = |name: &str, point: &str| {
            format!("lagrange_runtime::model! {{\n    pub struct {name};\n    coordinates {{ theta }}\n    parameters {{ m, l, g }}\n    kinetic = m / 2 * (l * theta.dot()).powi(2);\n    potential = -m * g * l * cos(theta);\n    operating_point {{ theta = {point} }}\n}}\n")
        };
        std::fs::write(root.join("src/lib.rs"), format!("{}{}", model("Hanging", "0"), model("Swinging", "0")))
            .unwrap();
        super::run(&root, false, super::Derivation::InProcess, super::NONE).unwrap();
        let good = std::fs::read_to_string(root.join("generated/swinging.rs")).unwrap();
        // A hand-written file in generated/ that this tool did not write is never touched.
        std::fs::write(root.join("generated/notes.rs"), "// written by hand\n").unwrap();
        // Swinging now fails to derive, a third model is invalid and Hanging is deleted.
        let invalid =
            "lagrange_runtime::model! {\n    pub struct Broken;\n    coordinates { x }\n    kinetic = x.ddot();\n}\n";
        std::fs::write(
            root.join("src/lib.rs"),
            format!("{}{}{}", model("Swinging", "1"), invalid, model("Fresh", "0")),
        )
        .unwrap();
        let error = super::run(&root, false, super::Derivation::InProcess, super::NONE).unwrap_err().to_string();
        assert!(error.contains("error: model `Swinging` (src/lib.rs:1)"), "{error}");
        assert!(error.contains("invalid model `Broken`"), "{error}");
        assert_eq!(
            std::fs::read_to_string(root.join("generated/swinging.rs")).unwrap(),
            good,
            "the last good file is kept"
        );
        assert!(root.join("generated/fresh.rs").exists(), "the other models are still generated");
        assert!(!root.join("generated/hanging.rs").exists(), "a generated file whose model is gone is removed");
        assert!(root.join("generated/notes.rs").exists(), "a file without the @generated header is not ours");
        let leftovers: Vec<_> = std::fs::read_dir(root.join("generated"))
            .unwrap()
            .filter_map(|entry| entry.ok())
            .filter(|entry| entry.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty(), "no temporary files are left behind");
    }

    /// Models come from the crate's modules only: a model in a declared module is generated, a
    /// scratch file under `src/` that no module declares (here one that is not even Rust) is not
    /// read, and neither are the trybuild-style cases under `tests/ui/`.
    #[test]
    fn only_the_crates_modules_are_read() {
        let root = std::env::temp_dir().join(format!("lagrange-modules-read-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(root.join("src/nested")).unwrap();
        std::fs::create_dir_all(root.join("tests/ui")).unwrap();
        std::fs::write(root.join("Cargo.toml"), SCRATCH_MANIFEST).unwrap();
        let model = |name: &str| {
            format!("lagrange_runtime::model! {{\n    pub struct {name};\n    coordinates {{ x }}\n    parameters {{ m, k }}\n    kinetic = m / 2 * x.dot().powi(2);\n    potential = k / 2 * x.powi(2);\n}}\n")
        };
        std::fs::write(root.join("src/lib.rs"), "mod nested;\n").unwrap();
        std::fs::write(root.join("src/nested/mod.rs"), format!("mod inner;\n{}", model("Outer"))).unwrap();
        std::fs::write(root.join("src/nested/inner.rs"), model("Inner")).unwrap();
        std::fs::write(root.join("src/scratch.rs"), "lagrange_runtime::model! { pub struct Scratch; ( }").unwrap();
        std::fs::write(root.join("tests/ui/broken.rs"), "lagrange_runtime::model! { pub struct Broken; }").unwrap();
        super::run(&root, false, super::Derivation::InProcess, super::NONE).unwrap();
        let mut written: Vec<String> = std::fs::read_dir(root.join("generated"))
            .unwrap()
            .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        written.sort();
        assert_eq!(written, ["inner.rs", "outer.rs"]);
        std::fs::remove_dir_all(&root).unwrap();
    }

    /// The supervisor reports a model whose derivation hangs (killed at the timeout) or crashes
    /// the child (an abort), and goes on with the next model in a new child; here the children
    /// are shell scripts that write the protocol's lines.
    #[test]
    fn a_hanging_or_crashing_derivation_fails_that_model_alone() {
        let script = r#"
            results=$2
            derived='"derived":{"text":"ok","before_cse":1,"after_cse":1,"milliseconds":1.0}'
            case $1 in
            0) echo '{"started":0,"name":"A"}' >> $results
               echo "{\"done\":0,\"name\":\"A\",$derived}" >> $results
               echo '{"started":1,"name":"B"}' >> $results
               exec sleep 60 ;;
            2) echo '{"started":2,"name":"C"}' >> $results
               kill -ABRT $$ ;;
            3) echo '{"started":3,"name":"D"}' >> $results
               echo '{"done":3,"name":"D","error":"not an equilibrium"}' >> $results
               echo '{"started":4,"name":"E"}' >> $results
               echo "{\"done\":4,\"name\":\"E\",$derived}" >> $results ;;
            esac
        "#;
        let command = |from: usize, results: &std::path::Path| {
            let mut command = std::process::Command::new("sh");
            command.arg("-c").arg(script).arg("child").arg(from.to_string()).arg(results);
            command
        };
        let names: Vec<String> = ["A", "B", "C", "D", "E"].iter().map(|name| name.to_string()).collect();
        let mut outcomes = Vec::new();
        let started = std::time::Instant::now();
        super::supervise(command, &names, std::time::Duration::from_secs(1), &mut |event| {
            if let super::Event::Done(index, outcome) = event {
                outcomes.push((index, outcome.map(|derived| derived.text)));
            }
            Ok(())
        })
        .unwrap();
        assert!(started.elapsed() < std::time::Duration::from_secs(30), "the hanging child was killed");
        let indices: Vec<usize> = outcomes.iter().map(|(index, _)| *index).collect();
        assert_eq!(indices, [0, 1, 2, 3, 4], "each model is reported once, in order");
        assert_eq!(outcomes[0].1.as_deref(), Ok("ok"));
        assert!(
            outcomes[1].1.as_ref().is_err_and(|error| error.contains("did not finish within 1 s")),
            "{:?}",
            outcomes[1]
        );
        assert!(outcomes[2].1.as_ref().is_err_and(|error| error.contains("crashed")), "{:?}", outcomes[2]);
        assert_eq!(outcomes[3].1, Err("not an equilibrium".to_string()));
        assert_eq!(outcomes[4].1.as_deref(), Ok("ok"));
    }

    /// The lock is per user, in a place the user owns, and shared by every process that runs
    /// Symbolica (this test process holds it already, since the tests above derived).
    #[test]
    fn the_symbolica_lock_is_per_user() {
        let path = lagrange_codegen::lock_path();
        let home = std::env::var_os("XDG_RUNTIME_DIR")
            .or_else(|| std::env::var_os("HOME"))
            .map(std::path::PathBuf::from)
            .unwrap();
        assert!(path.starts_with(&home), "{}", path.display());
        lagrange_codegen::hold_symbolica_lock();
        let other = std::fs::File::options().write(true).open(&path).unwrap();
        assert!(other.try_lock().is_err(), "a second holder must wait");
    }
}
