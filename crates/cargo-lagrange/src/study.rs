//! `cargo lagrange study MODEL …`: the study runs in a small runner crate that this command
//! writes under the workspace's `target/lagrange-study/<package>/` and builds against the
//! model's crate. Its `main` is `lagrange_study::main` over every model of that crate it can
//! name, so one build serves all of them; cargo rebuilds it only when the crate changes.
//!
//! The runner's build goes to `target/lagrange-study/target` (or `$LAGRANGE_STUDY_TARGET_DIR`,
//! which lets several workspaces share the study's dependencies), in release (or the dev
//! profile with `LAGRANGE_STUDY_PROFILE=dev`, a quicker first build).
//!
//! The runner names a model by its path in the crate: the module path of the file declaring it
//! (through public modules), or the crate root where the crate re-exports it (`pub use`).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use serde_json::Value;

use crate::generate::{ensure_file_contents, find_models};

/// The study crate the runner depends on: the one this command was built with.
const STUDY_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../study");
/// The runtime that study crate depends on; the model's crate must use the same one, or the two
/// `Model` traits would be different traits.
const RUNTIME_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../runtime");

/// A library package of the workspace, as `cargo metadata` describes it.
#[derive(Clone)]
pub(crate) struct Package {
    pub(crate) name: String,
    pub(crate) manifest_dir: PathBuf,
    /// The library's crate name (`my_models`) and root file.
    pub(crate) library: Option<(String, PathBuf)>,
    /// Where its `lagrange-runtime` dependency comes from: a path, or a description.
    pub(crate) runtime: Option<Result<PathBuf, String>>,
}

fn packages(root: &Path) -> Result<Vec<Package>> {
    let output = std::process::Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()))
        .args(["metadata", "--format-version", "1", "--no-deps", "--manifest-path"])
        .arg(root.join("Cargo.toml"))
        .stderr(std::process::Stdio::inherit())
        .output()
        .context("running `cargo metadata`")?;
    if !output.status.success() {
        bail!("`cargo metadata` failed for {}", root.display())
    }
    let metadata: Value = serde_json::from_slice(&output.stdout).context("reading `cargo metadata`")?;
    let empty = Vec::new();
    Ok(metadata["packages"]
        .as_array()
        .unwrap_or(&empty)
        .iter()
        .map(|package| {
            let manifest = PathBuf::from(package["manifest_path"].as_str().unwrap_or_default());
            let library = package["targets"].as_array().unwrap_or(&empty).iter().find_map(|target| {
                let kinds = target["kind"].as_array()?;
                kinds.iter().any(|kind| kind == "lib" || kind == "rlib").then(|| {
                    (
                        target["name"].as_str().unwrap_or_default().replace('-', "_"),
                        PathBuf::from(target["src_path"].as_str().unwrap_or_default()),
                    )
                })
            });
            let runtime = package["dependencies"]
                .as_array()
                .unwrap_or(&empty)
                .iter()
                .find(|dependency| dependency["name"] == "lagrange-runtime")
                .map(|dependency| match dependency["path"].as_str() {
                    Some(path) => Ok(PathBuf::from(path)),
                    None => Err(format!(
                        "{} {}",
                        dependency["source"].as_str().unwrap_or("a registry"),
                        dependency["req"].as_str().unwrap_or("")
                    )),
                });
            Package {
                name: package["name"].as_str().unwrap_or_default().to_string(),
                manifest_dir: manifest.parent().map(Path::to_path_buf).unwrap_or_default(),
                library,
                runtime,
            }
        })
        .collect())
}

/// The paths a `use` item makes public, each as its segments (`*` for a glob).
fn use_paths(tree: &syn::UseTree, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match tree {
        syn::UseTree::Path(path) => {
            prefix.push(path.ident.to_string());
            use_paths(&path.tree, prefix, out);
            prefix.pop();
        }
        syn::UseTree::Name(name) => out.push([prefix.clone(), vec![name.ident.to_string()]].concat()),
        syn::UseTree::Glob(_) => out.push([prefix.clone(), vec!["*".to_string()]].concat()),
        syn::UseTree::Group(group) => group.items.iter().for_each(|item| use_paths(item, prefix, out)),
        // A renamed re-export is public under another name, which the runner does not guess.
        syn::UseTree::Rename(_) => {}
    }
}

/// Whether the file `items` re-exports `name` from its child module `child` (`None`: from
/// anywhere) publicly.
fn reexports(items: &[syn::Item], child: Option<&str>, name: &str) -> bool {
    items.iter().any(|item| {
        let syn::Item::Use(item) = item else {
            return false;
        };
        if !matches!(item.vis, syn::Visibility::Public(_)) {
            return false;
        }
        let mut paths = Vec::new();
        use_paths(&item.tree, &mut Vec::new(), &mut paths);
        paths.iter().any(|path| {
            let path: Vec<&str> = path
                .iter()
                .map(String::as_str)
                .skip_while(|segment| *segment == "self" || *segment == "crate")
                .collect();
            let last = path.last().copied();
            let starts = match child {
                Some(child) => path.first() == Some(&child),
                None => true,
            };
            starts && (last == Some(name) || (child.is_some() && last == Some("*")))
        })
    })
}

/// The path of `name`, declared in the module `segments` below the module in `file` (whose
/// children live in `directory`), as the crate's users can write it.
fn resolve(file: &Path, directory: &Path, segments: &[String], name: &str) -> Result<Vec<String>, String> {
    let Some((next, rest)) = segments.split_first() else {
        return Ok(Vec::new());
    };
    let text = std::fs::read_to_string(file).map_err(|error| format!("cannot read {}: {error}", file.display()))?;
    let parsed = syn::parse_file(&text).map_err(|error| format!("cannot parse {}: {error}", file.display()))?;
    let public_module = parsed.items.iter().any(|item| matches!(item, syn::Item::Mod(module) if module.ident == next && matches!(module.vis, syn::Visibility::Public(_))));
    if public_module {
        let child_dir = directory.join(next);
        let child_file =
            [directory.join(format!("{next}.rs")), child_dir.join("mod.rs")].into_iter().find(|path| path.is_file());
        let child_file =
            child_file.ok_or_else(|| format!("the file of module `{next}` is not found in {}", directory.display()))?;
        return resolve(&child_file, &child_dir, rest, name).map(|path| [vec![next.clone()], path].concat());
    }
    if reexports(&parsed.items, Some(next), name) {
        return Ok(Vec::new());
    }
    Err(format!("module `{next}` in {} is private and `{name}` is not re-exported from it (`pub mod {next};` or `pub use {next}::{name};`)", file.display()))
}

/// The Rust path of a found model in its package's library, or why there is none.
fn model_path(package: &Package, file: Option<&Path>, name: &str) -> Result<String, String> {
    let Some((crate_name, root_file)) = &package.library else {
        return Err(format!("package `{}` has no library target for the runner to link", package.name));
    };
    let root_dir = root_file.parent().unwrap_or(Path::new(""));
    let segments: Vec<String> = match file {
        // A model built in code: only a re-export at the crate root names it.
        None => {
            let text = std::fs::read_to_string(root_file).unwrap_or_default();
            let parsed = syn::parse_file(&text).map_err(|error| error.to_string())?;
            return if reexports(&parsed.items, None, name) {
                Ok(format!("{crate_name}::{name}"))
            } else {
                Err(format!("`{name}` is built in code and not re-exported at the root of `{}`", package.name))
            };
        }
        Some(file) if file == root_file => Vec::new(),
        Some(file) => {
            let relative = file.strip_prefix(root_dir).map_err(|_| {
                format!("{} is outside the library's source directory {}", file.display(), root_dir.display())
            })?;
            let mut segments: Vec<String> = relative
                .with_extension("")
                .components()
                .map(|component| component.as_os_str().to_string_lossy().into_owned())
                .collect();
            if segments.last().is_some_and(|last| last == "mod") {
                segments.pop();
            }
            segments
        }
    };
    let path = resolve(root_file, root_dir, &segments, name)?;
    Ok(std::iter::once(crate_name.clone())
        .chain(path)
        .chain(std::iter::once(name.to_string()))
        .collect::<Vec<_>>()
        .join("::"))
}

pub(crate) fn quoted(path: &Path) -> String {
    serde_json::to_string(&path.display().to_string()).unwrap_or_default()
}

/// The runner's `main.rs`: `lagrange_study::main` over the models at `paths` (in the crate
/// `library`, which the runner names `models`), built as tokens and formatted.
///
/// # Errors
///
/// A path that is not a Rust path (it came from a module or file name that is not an
/// identifier).
fn runner_main(package: &str, library: Option<&str>, paths: &[String]) -> Result<String> {
    let prefix = library.map(|library| format!("{library}::"));
    let entries = paths
        .iter()
        .map(|path| {
            // The runner depends on the library under the name `models`.
            let local = match prefix.as_deref().and_then(|prefix| path.strip_prefix(prefix)) {
                Some(rest) => format!("::models::{rest}"),
                None => path.clone(),
            };
            syn::parse_str::<syn::Path>(&local)
                .with_context(|| format!("`{local}` is not a Rust path the runner can name"))
        })
        .collect::<Result<Vec<_>>>()?;
    let doc = format!(" Written by `cargo lagrange study` and `simulate`: the runner of the models of `{package}`.");
    let file: syn::File = syn::parse_quote! {
        #![doc = #doc]

        fn main() -> ::std::process::ExitCode {
            ::lagrange_study::main(&[#(::lagrange_study::entry::<#entries>()),*])
        }
    };
    Ok(prettyplease::unparse(&file))
}

/// Writes the runner for `package` with `paths` (the models' Rust paths) and returns its
/// manifest.
fn write_runner(root: &Path, package: &Package, paths: &[String]) -> Result<PathBuf> {
    let directory = root.join("target").join("lagrange-study").join(&package.name);
    let study = std::fs::canonicalize(STUDY_DIR).with_context(|| {
        format!("the study crate this command was built with is gone ({STUDY_DIR}); reinstall cargo-lagrange")
    })?;
    let manifest = format!(
        "# Written by `cargo lagrange study`; rewritten when the models change.\n[package]\nname = \"lagrange-study-runner\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n[dependencies]\nmodels = {{ package = \"{}\", path = {} }}\nlagrange-study = {{ path = {} }}\n\n# A workspace of its own, outside the studied one.\n[workspace]\n",
        package.name,
        quoted(&package.manifest_dir),
        quoted(&study)
    );
    let main = runner_main(&package.name, package.library.as_ref().map(|library| library.0.as_str()), paths)?;
    ensure_file_contents(&directory.join("Cargo.toml"), &manifest, false)?;
    ensure_file_contents(&directory.join("src").join("main.rs"), &main, false)?;
    Ok(directory.join("Cargo.toml"))
}

/// A model found in its package: the package, the model's Rust path there, and the paths of the
/// package's other models the runner can name.
pub(crate) struct Located {
    pub(crate) package: Package,
    pub(crate) path: String,
    pub(crate) others: Vec<String>,
    /// The model as declared.
    pub(crate) model: lagrange_syntax::Model,
}

/// Finds the model `model_name` of the workspace at `root` (declared in its sources or among
/// `built`), its package and its path in the package's library.
///
/// # Errors
///
/// An unknown model, a model the runner cannot name, or a crate on another `lagrange-runtime`.
pub(crate) fn locate(root: &Path, model_name: &str, built: crate::generate::Built) -> Result<Located> {
    let found = find_models(root, built)?;
    let model = found.named(model_name, root)?;
    let file_of = |source: &str| -> Option<PathBuf> {
        let (path, line) = source.rsplit_once(':')?;
        line.parse::<usize>().ok()?;
        Some(root.join(path))
    };
    let packages = packages(root)?;
    let package_of = |file: Option<&Path>| -> Option<&Package> {
        match file {
            Some(file) => packages
                .iter()
                .filter(|package| file.starts_with(&package.manifest_dir))
                .max_by_key(|package| package.manifest_dir.components().count()),
            // A model built in code belongs to the workspace's `models` package, which
            // re-exports it.
            None => packages.iter().find(|package| package.manifest_dir == root.join("models")),
        }
    };
    let file = file_of(&model.source);
    let file = file.as_deref().map(|file| std::fs::canonicalize(file).unwrap_or_else(|_| file.to_path_buf()));
    let Some(package) = package_of(file.as_deref()) else {
        bail!("model `{}` ({}) is in no package of the workspace", model_name, model.source)
    };
    match &package.runtime {
        None => bail!("package `{}` does not depend on lagrange-runtime", package.name),
        Some(Err(source)) => bail!("package `{}` takes lagrange-runtime from {source}; this cargo-lagrange studies models built against {RUNTIME_DIR}", package.name),
        Some(Ok(path)) => {
            let (theirs, ours) = (std::fs::canonicalize(path).unwrap_or_else(|_| path.clone()), std::fs::canonicalize(RUNTIME_DIR).unwrap_or_else(|_| PathBuf::from(RUNTIME_DIR)));
            if theirs != ours {
                bail!(
                    "package `{}` uses lagrange-runtime at {}, but this cargo-lagrange was built with the one at {}; depend on that one (`lagrange-runtime = {{ path = {} }}`) or install cargo-lagrange from the other",
                    package.name,
                    theirs.display(),
                    ours.display(),
                    quoted(&ours)
                )
            }
        }
    }
    let requested = model_path(package, file.as_deref(), model_name)
        .map_err(|why| anyhow::anyhow!("cannot run `{model_name}`: {why}"))?;
    // Every other model of the package the runner can name, so one build serves them all.
    let mut others = Vec::new();
    for other in &found.models {
        if other.model.name == model_name {
            continue;
        }
        let file = file_of(&other.source).map(|file| std::fs::canonicalize(&file).unwrap_or(file));
        if package_of(file.as_deref()).is_some_and(|owner| owner.name == package.name) {
            if let Ok(path) = model_path(package, file.as_deref(), &other.model.name) {
                others.push(path);
            }
        }
    }
    Ok(Located { package: package.clone(), path: requested, others, model: model.model.clone() })
}

/// Every model of one package of the workspace at `root` with its Rust path there: the
/// package named `name`, or the only one that declares models.
///
/// # Errors
///
/// No such package, several packages with models and none named, a package without models or
/// on another `lagrange-runtime`.
pub(crate) fn package_models(
    root: &Path,
    name: Option<&str>,
    built: crate::generate::Built,
) -> Result<(Package, Vec<(String, lagrange_syntax::Model)>)> {
    let found = find_models(root, built)?;
    let packages = packages(root)?;
    let owner = |source: &str| -> Option<&Package> {
        let (path, line) = source.rsplit_once(':')?;
        line.parse::<usize>().ok()?;
        let file = root.join(path);
        let file = std::fs::canonicalize(&file).unwrap_or(file);
        packages
            .iter()
            .filter(|package| file.starts_with(&package.manifest_dir))
            .max_by_key(|package| package.manifest_dir.components().count())
    };
    let mut with_models: Vec<&str> =
        found.models.iter().filter_map(|model| owner(&model.source)).map(|package| package.name.as_str()).collect();
    with_models.sort_unstable();
    with_models.dedup();
    let chosen = match name {
        Some(name) => packages
            .iter()
            .find(|package| package.name == name)
            .with_context(|| format!("no package `{name}` in the workspace at {}", root.display()))?,
        None => match with_models.as_slice() {
            [only] => packages.iter().find(|package| package.name == *only).context("the package of the models")?,
            [] => bail!("no package of the workspace at {} declares a model", root.display()),
            several => bail!("several packages declare models ({}); choose one with `--package`", several.join(", ")),
        },
    };
    let mut models = Vec::new();
    for model in &found.models {
        if owner(&model.source).is_some_and(|package| package.name == chosen.name) {
            let located = locate(root, &model.model.name, built)?;
            models.push((located.path, model.model.clone()));
        }
    }
    if models.is_empty() {
        bail!("package `{}` declares no model", chosen.name)
    }
    Ok((chosen.clone(), models))
}

/// Where the runners' builds go: `$LAGRANGE_STUDY_TARGET_DIR`, or `target/lagrange-study/target`
/// (one directory, so that the study's and the FMU's builds share their dependencies).
pub(crate) fn runner_target_dir(root: &Path) -> PathBuf {
    std::env::var_os("LAGRANGE_STUDY_TARGET_DIR")
        .map_or_else(|| root.join("target").join("lagrange-study").join("target"), PathBuf::from)
}

/// Whether the runners build in release (unless `LAGRANGE_STUDY_PROFILE=dev`, a quicker first
/// build, for tests).
pub(crate) fn release_runners() -> bool {
    std::env::var("LAGRANGE_STUDY_PROFILE").map_or(true, |profile| profile != "dev")
}

/// Runs `command` (a study or a simulation) for its model in the workspace at `root` (declared
/// in its sources or among `built`).
///
/// # Errors
///
/// An unknown model, a model the runner cannot name, a crate on another `lagrange-runtime`, a
/// build failure, or the study's own errors.
pub fn run(root: &Path, command: &lagrange_study::RunnerCommand, built: crate::generate::Built) -> Result<()> {
    let model_name = command.model();
    let Located { package, path: requested, others, .. } = locate(root, model_name, built)?;
    let package = &package;
    let mut paths = vec![requested.clone()];
    paths.extend(others);
    paths.sort();
    let target_dir = runner_target_dir(root);
    let release = release_runners();
    let build = |paths: &[String]| -> Result<bool> {
        let manifest = write_runner(root, package, paths)?;
        let status = std::process::Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()))
            .arg("build")
            .args(release.then_some("--release"))
            .arg("--manifest-path")
            .arg(&manifest)
            .arg("--target-dir")
            .arg(&target_dir)
            .status()
            .context("building the study's runner")?;
        Ok(status.success())
    };
    // Every model of the package in one runner, so that one build serves them all; if one of
    // them cannot be named after all (a module behind a `cfg`, a path this command misread),
    // the requested model alone.
    if !build(&paths)? {
        if paths.len() == 1 {
            bail!("the study's runner for `{}` does not build (above)", model_name)
        }
        eprintln!(
            "note: the runner naming every model of `{}` does not build; building it for `{}` alone",
            package.name, model_name
        );
        if !build(std::slice::from_ref(&requested))? {
            bail!(
                "the study's runner for `{}` ({requested}) does not build (above); is the model public at that path?",
                model_name
            )
        }
    }
    let runner = target_dir
        .join(if release { "release" } else { "debug" })
        .join(format!("lagrange-study-runner{}", std::env::consts::EXE_SUFFIX));
    // The command line as the user typed it, for the results' metadata.
    let typed: Vec<String> = crate::arguments()
        .iter()
        .skip(1)
        .map(|argument| lagrange_study::columnar::shell_word(&argument.to_string_lossy()))
        .collect();
    let status = std::process::Command::new(&runner)
        .args(command.to_arguments())
        .env("LAGRANGE_COMMAND_LINE", format!("cargo lagrange {}", typed.join(" ")))
        .status()
        .with_context(|| format!("running {}", runner.display()))?;
    if !status.success() {
        let what = match command {
            lagrange_study::RunnerCommand::Study(_) => "study",
            lagrange_study::RunnerCommand::Simulate(_) => "simulation",
        };
        bail!("the {what} of `{model_name}` failed")
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    /// The runner's `main.rs` names each model through the crate as `models`, and a path that
    /// is not Rust is an error rather than a file that does not compile.
    #[test]
    fn the_runner_main_lists_the_models_through_the_crate() {
        let paths = ["my_machines::Cart".to_owned(), "my_machines::fleet::Kart".to_owned()];
        let main = super::runner_main("my-machines", Some("my_machines"), &paths).unwrap();
        let file = syn::parse_file(&main).unwrap();
        assert_eq!(file.items.len(), 1, "{main}");
        assert!(main.contains("::lagrange_study::entry::<::models::Cart>()"), "{main}");
        assert!(main.contains("::lagrange_study::entry::<::models::fleet::Kart>()"), "{main}");
        assert!(main.contains("the runner of the models of `my-machines`"), "{main}");
        let error = super::runner_main("p", Some("p"), &["p::not a path".to_owned()]).unwrap_err();
        assert!(error.to_string().contains("not a Rust path"), "{error}");
    }

    #[test]
    fn the_study_and_runtime_crates_are_where_the_runner_expects_them() {
        assert!(std::path::Path::new(super::STUDY_DIR).join("Cargo.toml").is_file());
        let runtime = std::fs::read_to_string(std::path::Path::new(super::RUNTIME_DIR).join("Cargo.toml")).unwrap();
        assert!(runtime.contains("name = \"lagrange-runtime\""));
    }
}
