//! `cargo xtask generate`: model sources in, `generated/*.rs` out.

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use lagrange_syntax::layout::workspace_root;
use lagrange_syntax::Model;
use std::fs::File;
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

pub fn run(manifest_dir: &Path, check: bool) -> Result<()> {
    let root = workspace_root(manifest_dir);
    let _lock = lock()?;
    let models = find_models(&root)?;
    let generated_dir = lagrange_syntax::layout::generated_dir(&root);
    let progress = ProgressBar::new(models.len() as u64);
    progress.set_style(ProgressStyle::with_template("{spinner} [{pos}/{len}] {msg}").unwrap_or_else(|_| ProgressStyle::default_spinner()));
    let mut stale = Vec::new();
    let mut failures = Vec::new();
    let mut expected_files = Vec::new();
    for found in &models {
        let stem = found.model.file_stem();
        progress.set_message(format!("deriving {}", found.model.name));
        let started = Instant::now();
        match lagrange_codegen::generate(&found.model, &found.source) {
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
                expected_files.push(path);
            }
            Err(error) => failures.push(format!("error: model `{}` ({}): {error}", found.model.name, found.source)),
        }
        progress.inc(1);
    }
    progress.finish_and_clear();
    // Generated files whose model is gone.
    if let Ok(entries) = std::fs::read_dir(&generated_dir) {
        let mut orphans: Vec<PathBuf> = entries.filter_map(|entry| entry.ok().map(|entry| entry.path())).filter(|path| path.extension().is_some_and(|ext| ext == "rs") && !expected_files.contains(path)).collect();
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
        bail!("{}", failures.join("\n"));
    }
    if !stale.is_empty() {
        bail!("generated code is out of date: {}; run `cargo xtask generate`", stale.join(", "));
    }
    println!("{} models, generated/ {}", models.len(), if check { "is up to date" } else { "written" });
    Ok(())
}

/// Takes the per-user lock: unlicensed Symbolica allows one Symbolica process per user, and a
/// second one aborts, so concurrent runs queue here instead.
pub(crate) fn lock() -> Result<File> {
    let path = std::env::temp_dir().join("lagrange-xtask-symbolica.lock");
    let file = File::options().create(true).truncate(false).write(true).open(&path).with_context(|| format!("opening lock file {}", path.display()))?;
    if file.try_lock().is_err() {
        eprintln!("waiting for another `cargo xtask` run to finish (lock {})", path.display());
        file.lock().with_context(|| format!("locking {}", path.display()))?;
    }
    Ok(file)
}

/// Every model of the workspace: each `model!` in its Rust sources, in path order, then the
/// models it builds in code.
pub fn find_models(root: &Path) -> Result<Vec<FoundModel>> {
    let mut files = Vec::new();
    collect_rust_files(root, &mut files)?;
    files.sort();
    let mut models = Vec::new();
    let mut errors = Vec::new();
    for file in files {
        let text = std::fs::read_to_string(&file).with_context(|| format!("reading {}", file.display()))?;
        if !text.contains("model!") {
            continue;
        }
        let relative = file.strip_prefix(root).unwrap_or(&file).display().to_string();
        let invocations = match lagrange_syntax::models_in_source(&text) {
            Ok(invocations) => invocations,
            Err(error) => {
                errors.push(format!("{relative}:{}: {error}", error.span().start().line));
                continue;
            }
        };
        for invocation in invocations {
            match invocation.model {
                Ok(model) => models.push(FoundModel { model, source: format!("{relative}:{}", invocation.line) }),
                Err(error) => {
                    for part in error {
                        let start = part.span().start();
                        errors.push(format!("{relative}:{}:{}: {part}", start.line, start.column + 1));
                    }
                }
            }
        }
    }
    // Built-in families only belong to the lagrange workspace itself.
    if root.join("xtask").join("src").join("generate.rs").exists() {
        for model in lagrange_syntax::families::workspace_models() {
            models.push(FoundModel { source: format!("lagrange_syntax::families ({})", model.name), model });
        }
    }
    if !errors.is_empty() {
        bail!("invalid models:\n{}", errors.join("\n"));
    }
    let mut names = std::collections::BTreeMap::new();
    for found in &models {
        if let Some(previous) = names.insert(found.model.file_stem(), found.source.clone()) {
            bail!("two models generate generated/{}.rs: {previous} and {}", found.model.file_stem(), found.source);
        }
    }
    Ok(models)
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
    let temporary = directory.join(format!(".{}.tmp", path.file_name().map(|name| name.to_string_lossy().into_owned()).unwrap_or_default()));
    std::fs::write(&temporary, contents).with_context(|| format!("writing {}", temporary.display()))?;
    std::fs::rename(&temporary, path).with_context(|| format!("replacing {}", path.display()))?;
    Ok(true)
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
}
