//! `cargo xtask generate`: model sources in, `generated/*.rs` out.

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use lagrange_syntax::layout::workspace_root;
use lagrange_syntax::Model;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A model found in a source file, or built in code.
pub struct FoundModel {
    pub model: Model,
    /// Where it is declared, `path:line`, relative to the workspace root.
    pub source: String,
}

/// Directories never searched for models: build output, generated code, and the macro's ui
/// tests, which hold deliberately broken models.
const SKIPPED_DIRECTORIES: [&str; 3] = ["target", "generated", "ui"];

/// The stack of the thread that derives: deep expressions recurse in the derivation and in
/// Symbolica, and a stack overflow would abort the whole run.
const DERIVATION_STACK: usize = 512 << 20;

pub fn run(manifest_dir: &Path, check: bool) -> Result<()> {
    let manifest_dir = manifest_dir.to_path_buf();
    // All of Symbolica's work happens on this one thread (it allows one thread per user).
    std::thread::Builder::new()
        .name("generate".into())
        .stack_size(DERIVATION_STACK)
        .spawn(move || run_on_this_thread(&manifest_dir, check))
        .context("starting the derivation thread")?
        .join()
        .unwrap_or_else(|_| bail!("the derivation thread panicked"))
}

/// Derives one model, turning a panic (a bug in the toolkit or the CAS) into an error, so that
/// one model's failure never stops the others.
fn generate_one(found: &FoundModel) -> Result<lagrange_codegen::Emitted, String> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| lagrange_codegen::generate(&found.model, &found.source))) {
        Ok(Ok(emitted)) => Ok(emitted),
        Ok(Err(error)) => Err(error.to_string()),
        Err(panic) => {
            let message = panic.downcast_ref::<String>().cloned().or_else(|| panic.downcast_ref::<&str>().map(|text| text.to_string())).unwrap_or_default();
            Err(format!("internal error (a bug in lagrange, please report it): {message}"))
        }
    }
}

fn run_on_this_thread(manifest_dir: &Path, check: bool) -> Result<()> {
    let root = workspace_root(manifest_dir);
    // Everything that runs Symbolica queues on one per-user lock (see `lagrange_codegen::lock_path`).
    lagrange_codegen::hold_symbolica_lock();
    let FoundModels { models, errors: mut failures, declared_stems } = find_models(&root)?;
    let generated_dir = lagrange_syntax::layout::generated_dir(&root);
    let progress = ProgressBar::new(models.len() as u64);
    progress.set_style(ProgressStyle::with_template("{spinner} [{pos}/{len}] {msg}").unwrap_or_else(|_| ProgressStyle::default_spinner()));
    let mut stale = Vec::new();
    for found in &models {
        let stem = found.model.file_stem();
        progress.set_message(format!("deriving {}", found.model.name));
        let started = Instant::now();
        match generate_one(found) {
            Ok(generated) => {
                let path = generated_dir.join(format!("{stem}.rs"));
                let changed = ensure_file_contents(&path, &generated.text, check)?;
                let line = format!(
                    "{:<28} {:>2} coordinates  {:>8.1} ms  operations {:>6} -> {:<6} {}",
                    found.model.name,
                    found.model.coordinates.len(),
                    started.elapsed().as_secs_f64() * 1e3,
                    generated.operations.before_cse,
                    generated.operations.after_cse,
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
            }
            // The model's last good file (if any) is kept: it still declares the model.
            Err(error) => failures.push(format!("error: model `{}` ({}): {error}", found.model.name, found.source)),
        }
        progress.inc(1);
    }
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
                path.extension().is_some_and(|ext| ext == "rs") && !declared_stems.contains(&stem) && is_generated_file(path)
            })
            .collect();
        orphans.sort();
        for orphan in orphans {
            let shown = format!("generated/{}", orphan.file_name().map(|name| name.to_string_lossy().into_owned()).unwrap_or_default());
            if check {
                stale.push(format!("{shown} (no model declares it)"));
            } else {
                std::fs::remove_file(&orphan).with_context(|| format!("removing {shown}"))?;
                println!("removed {shown}: no model declares it");
            }
        }
    }
    if !failures.is_empty() {
        bail!("{} failed ({} models generated):\n{}", if failures.len() == 1 { "1 model or file".to_string() } else { format!("{} models or files", failures.len()) }, models.len() - failures.iter().filter(|failure| failure.starts_with("error: model")).count(), failures.join("\n"));
    }
    if !stale.is_empty() {
        bail!("generated code is out of date: {}; run `cargo xtask generate`", stale.join(", "));
    }
    println!("{} models, generated/ {}", models.len(), if check { "is up to date" } else { "written" });
    Ok(())
}

/// What `find_models` found: the valid models, an error line per invalid model or unreadable
/// file, and the file stem of every model declared, valid or not (their files are no orphans).
pub struct FoundModels {
    pub models: Vec<FoundModel>,
    pub errors: Vec<String>,
    pub declared_stems: std::collections::BTreeSet<String>,
}

/// The prefix of an error about a source file that could not be read as Rust.
const UNREADABLE: &str = "error: cannot read models from";
/// The prefix of an error about an invalid model.
const INVALID: &str = "error: invalid model";

/// Every model of the workspace: each `model!` in its Rust sources, in path order, then the
/// models it builds in code. An invalid model or an unparseable file is an error line, and the
/// others are still found.
pub fn find_models(root: &Path) -> Result<FoundModels> {
    let mut files = Vec::new();
    collect_rust_files(root, &mut files)?;
    files.sort();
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
        let relative = file.strip_prefix(root).unwrap_or(&file).display().to_string();
        let invocations = match lagrange_syntax::models_in_source(&text) {
            Ok(invocations) => invocations,
            Err(error) => {
                let start = error.span().start();
                errors.push(format!("{UNREADABLE} {relative}:{}:{}: {error}", start.line, start.column + 1));
                continue;
            }
        };
        for invocation in invocations {
            if let Some(stem) = &invocation.file_stem {
                declared_stems.insert(stem.clone());
            }
            match invocation.model {
                Ok(model) => models.push(FoundModel { model, source: format!("{relative}:{}", invocation.line) }),
                Err(error) => {
                    let name = invocation.name.as_deref().unwrap_or("?");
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
    // Built-in families only belong to the lagrange workspace itself.
    if root.join("xtask").join("src").join("generate.rs").exists() {
        for model in lagrange_syntax::families::workspace_models() {
            declared_stems.insert(model.file_stem());
            models.push(FoundModel { source: format!("lagrange_syntax::families ({})", model.name), model });
        }
    }
    let mut names = std::collections::BTreeMap::new();
    let mut clashing = std::collections::BTreeSet::new();
    for found in &models {
        if let Some(previous) = names.insert(found.model.file_stem(), found.source.clone()) {
            errors.push(format!("error: two models generate generated/{}.rs: {previous} and {}", found.model.file_stem(), found.source));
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
    let Ok(file) = std::fs::File::open(path) else { return false };
    let mut first = String::new();
    std::io::BufReader::new(file).read_line(&mut first).is_ok() && first.trim_end() == lagrange_syntax::layout::GENERATED_HEADER
}

fn collect_rust_files(directory: &Path, files: &mut Vec<PathBuf>) -> Result<()> {
    for entry in std::fs::read_dir(directory).with_context(|| format!("reading {}", directory.display()))? {
        let path = entry?.path();
        let name = path.file_name().map(|name| name.to_string_lossy().into_owned()).unwrap_or_default();
        if path.is_dir() {
            if !name.starts_with('.') && !SKIPPED_DIRECTORIES.contains(&name.as_str()) {
                collect_rust_files(&path, files)?;
            }
        } else if name.ends_with(".rs") {
            files.push(path);
        }
    }
    Ok(())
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
    let temporary = directory.join(format!(".{}.{}-{unique}.tmp", path.file_name().map(|name| name.to_string_lossy().into_owned()).unwrap_or_default(), std::process::id()));
    let written = std::fs::write(&temporary, contents).with_context(|| format!("writing {}", temporary.display())).and_then(|()| std::fs::rename(&temporary, path).with_context(|| format!("replacing {}", path.display())));
    if written.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    written.map(|()| true)
}

#[cfg(test)]
mod tests {
    /// `cargo test` fails when generated/ is stale, as `cargo xtask generate --check` does.
    #[test]
    fn generated_code_is_up_to_date() {
        let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
        if let Err(error) = super::run(&root, true) {
            panic!("{error}");
        }
    }

    /// A derivation error names the model, its file and its line, and nothing is written.
    #[test]
    fn derivation_errors_name_the_model_file_and_line() {
        let root = std::env::temp_dir().join(format!("lagrange-xtask-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(root.join("src")).unwrap();
        std::fs::write(root.join("Cargo.toml"), "[workspace]\n").unwrap();
        let source = "//! A model whose operating point is not an equilibrium.\n\nlagrange_runtime::model! {\n    pub struct Tilted;\n    coordinates { theta }\n    parameters { m, l, g }\n    kinetic = m / 2 * (l * theta.dot()).powi(2);\n    potential = -m * g * l * cos(theta);\n    operating_point { theta = 1 }\n}\n";
        std::fs::write(root.join("src/lib.rs"), source).unwrap();
        let error = super::run(&root, false).unwrap_err().to_string();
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
        std::fs::write(root.join("Cargo.toml"), "[workspace]\n").unwrap();
        let model = |name: &str, point: &str| format!("lagrange_runtime::model! {{\n    pub struct {name};\n    coordinates {{ theta }}\n    parameters {{ m, l, g }}\n    kinetic = m / 2 * (l * theta.dot()).powi(2);\n    potential = -m * g * l * cos(theta);\n    operating_point {{ theta = {point} }}\n}}\n");
        std::fs::write(root.join("src/lib.rs"), format!("{}{}", model("Hanging", "0"), model("Swinging", "0"))).unwrap();
        super::run(&root, false).unwrap();
        let good = std::fs::read_to_string(root.join("generated/swinging.rs")).unwrap();
        // A hand-written file in generated/ that this tool did not write is never touched.
        std::fs::write(root.join("generated/notes.rs"), "// written by hand\n").unwrap();
        // Swinging now fails to derive, a third model is invalid and Hanging is deleted.
        let invalid = "lagrange_runtime::model! {\n    pub struct Broken;\n    coordinates { x }\n    kinetic = x.ddot();\n}\n";
        std::fs::write(root.join("src/lib.rs"), format!("{}{}{}", model("Swinging", "1"), invalid, model("Fresh", "0"))).unwrap();
        let error = super::run(&root, false).unwrap_err().to_string();
        assert!(error.contains("error: model `Swinging` (src/lib.rs:1)"), "{error}");
        assert!(error.contains("invalid model `Broken`"), "{error}");
        assert_eq!(std::fs::read_to_string(root.join("generated/swinging.rs")).unwrap(), good, "the last good file is kept");
        assert!(root.join("generated/fresh.rs").exists(), "the other models are still generated");
        assert!(!root.join("generated/hanging.rs").exists(), "a generated file whose model is gone is removed");
        assert!(root.join("generated/notes.rs").exists(), "a file without the @generated header is not ours");
        let leftovers: Vec<_> = std::fs::read_dir(root.join("generated")).unwrap().filter_map(|entry| entry.ok()).filter(|entry| entry.file_name().to_string_lossy().ends_with(".tmp")).collect();
        assert!(leftovers.is_empty(), "no temporary files are left behind");
    }

    /// The lock is per user, in a place the user owns, and shared by every process that runs
    /// Symbolica (this test process holds it already, since the tests above derived).
    #[test]
    fn the_symbolica_lock_is_per_user() {
        let path = lagrange_codegen::lock_path();
        let home = std::env::var_os("XDG_RUNTIME_DIR").or_else(|| std::env::var_os("HOME")).map(std::path::PathBuf::from).unwrap();
        assert!(path.starts_with(&home), "{}", path.display());
        lagrange_codegen::hold_symbolica_lock();
        let other = std::fs::File::options().write(true).open(&path).unwrap();
        assert!(other.try_lock().is_err(), "a second holder must wait");
    }
}
