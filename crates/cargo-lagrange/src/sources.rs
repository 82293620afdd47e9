//! The source files of a workspace's crates, as rustc sees them: every target's crate root
//! (from `cargo metadata`) and the modules it declares, `mod name;` by name or `#[path]`. A file
//! under the crate's folder that no module declares (a scratch file, a trybuild case, a
//! generated file that is `include!`d) is not read.

use anyhow::{bail, Context, Result};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The Rust source files of every target of every package of the workspace at `root`, sorted.
pub fn workspace_sources(root: &Path) -> Result<Vec<PathBuf>> {
    let mut files = BTreeSet::new();
    for crate_root in crate_roots(root)? {
        module_tree(&crate_root, &mut files);
    }
    Ok(files.into_iter().collect())
}

/// The crate roots of the workspace's targets (libraries, binaries, tests, examples, benches;
/// build scripts too, which may declare modules like any crate).
fn crate_roots(root: &Path) -> Result<Vec<PathBuf>> {
    let manifest = root.join("Cargo.toml");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let output = std::process::Command::new(&cargo)
        .args(["metadata", "--no-deps", "--offline", "--format-version", "1", "--manifest-path"])
        .arg(&manifest)
        .stdin(std::process::Stdio::null())
        .output()
        .with_context(|| format!("running `{} metadata` for {}", cargo.to_string_lossy(), manifest.display()))?;
    if !output.status.success() {
        bail!(
            "`cargo metadata` cannot read {}, so its crates' modules are unknown:\n{}",
            manifest.display(),
            String::from_utf8_lossy(&output.stderr).trim_end()
        );
    }
    let metadata: serde_json::Value =
        serde_json::from_slice(&output.stdout).context("reading the output of `cargo metadata`")?;
    let mut roots = Vec::new();
    for package in metadata["packages"].as_array().into_iter().flatten() {
        for target in package["targets"].as_array().into_iter().flatten() {
            if let Some(path) = target["src_path"].as_str() {
                roots.push(PathBuf::from(path));
            }
        }
    }
    Ok(roots)
}

/// Adds `crate_root` and every file of its module tree to `files`.
fn module_tree(crate_root: &Path, files: &mut BTreeSet<PathBuf>) {
    let directory = crate_root.parent().unwrap_or(Path::new(".")).to_path_buf();
    visit_file(crate_root, &directory, files);
}

/// Adds the file at `path`, whose own modules live in `module_directory`, and its modules. A file
/// that cannot be read or parsed is still added (reading it reports why), with no modules.
fn visit_file(path: &Path, module_directory: &Path, files: &mut BTreeSet<PathBuf>) {
    let path = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    if !path.is_file() || !files.insert(path.clone()) {
        return;
    }
    let Ok(text) = std::fs::read_to_string(&path) else { return };
    let Ok(file) = syn::parse_file(&text) else { return };
    let file_directory = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    visit_items(&file.items, module_directory, &file_directory, files);
}

/// The modules among `items`. `module_directory` is where `mod name;` looks (`name.rs`,
/// `name/mod.rs`); `path_directory` is what a `#[path]` is relative to: the file's own folder
/// outside inline modules, the inline module's folder inside one (the Reference's rules).
fn visit_items(items: &[syn::Item], module_directory: &Path, path_directory: &Path, files: &mut BTreeSet<PathBuf>) {
    for item in items {
        let syn::Item::Mod(module) = item else { continue };
        let name = module.ident.to_string();
        let name = name.trim_start_matches("r#");
        let attribute_path = path_attribute(&module.attrs);
        match &module.content {
            // `mod name { … }`: its modules are in `name/` (or its `#[path]` folder).
            Some((_, inner)) => {
                let inner_directory = match &attribute_path {
                    Some(path) => path_directory.join(path),
                    None => module_directory.join(name),
                };
                visit_items(inner, &inner_directory, &inner_directory, files);
            }
            None => {
                let (file, own_directory) = match attribute_path {
                    // A `#[path]` file is a mod-rs file: its modules sit beside it.
                    Some(path) => {
                        let file = path_directory.join(path);
                        let directory = file.parent().unwrap_or(Path::new(".")).to_path_buf();
                        (file, directory)
                    }
                    None => {
                        let flat = module_directory.join(format!("{name}.rs"));
                        if flat.is_file() {
                            (flat, module_directory.join(name))
                        } else {
                            (module_directory.join(name).join("mod.rs"), module_directory.join(name))
                        }
                    }
                };
                visit_file(&file, &own_directory, files);
            }
        }
    }
}

/// The string of a `#[path = "…"]` attribute, also inside `#[cfg_attr(…, path = "…")]`.
fn path_attribute(attributes: &[syn::Attribute]) -> Option<String> {
    for attribute in attributes {
        if attribute.path().is_ident("path") {
            if let syn::Meta::NameValue(syn::MetaNameValue {
                value: syn::Expr::Lit(syn::ExprLit { lit: syn::Lit::Str(path), .. }),
                ..
            }) = &attribute.meta
            {
                return Some(path.value());
            }
        }
        if attribute.path().is_ident("cfg_attr") {
            let mut found = None;
            let _ = attribute.parse_nested_meta(|meta| {
                if meta.path.is_ident("path") {
                    found = Some(meta.value()?.parse::<syn::LitStr>()?.value());
                } else if meta.input.peek(syn::token::Paren) {
                    // The predicate, `all(…)` or `feature = "…"`: skipped.
                    let _ = meta.input.parse::<proc_macro2::Group>();
                } else if meta.input.peek(syn::Token![=]) {
                    let _ = meta.value()?.parse::<syn::Expr>();
                }
                Ok(())
            });
            if found.is_some() {
                return found;
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every way a module finds its file: `name.rs`, `name/mod.rs`, a non-mod-rs file's
    /// submodules in its own folder, inline modules, `#[path]` outside and inside them, raw
    /// identifiers; and what is not a module is not read.
    #[test]
    fn the_module_tree_is_what_rustc_reads() {
        let root = std::env::temp_dir().join(format!("lagrange-modules-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let write = |path: &str, text: &str| {
            let path = root.join(path);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, text).unwrap();
        };
        write(
            "src/lib.rs",
            "mod flat; mod folder; mod r#type; #[path = \"elsewhere/renamed.rs\"] mod moved; mod inline { mod deep; #[path = \"other.rs\"] mod pathed; }",
        );
        write("src/flat.rs", "mod child;");
        write("src/flat/child.rs", "");
        write("src/folder/mod.rs", "mod sibling;");
        write("src/folder/sibling.rs", "");
        write("src/type.rs", "");
        write("src/elsewhere/renamed.rs", "mod beside;");
        write("src/elsewhere/beside.rs", "");
        write("src/inline/deep.rs", "");
        write("src/inline/other.rs", "");
        write("src/scratch.rs", "this is not Rust, and not a module");
        let mut files = BTreeSet::new();
        module_tree(&root.join("src/lib.rs"), &mut files);
        let canonical = root.canonicalize().unwrap();
        let found: Vec<String> =
            files.iter().map(|file| file.strip_prefix(&canonical).unwrap().display().to_string()).collect();
        assert_eq!(
            found,
            [
                "src/elsewhere/beside.rs",
                "src/elsewhere/renamed.rs",
                "src/flat/child.rs",
                "src/flat.rs",
                "src/folder/mod.rs",
                "src/folder/sibling.rs",
                "src/inline/deep.rs",
                "src/inline/other.rs",
                "src/lib.rs",
                "src/type.rs",
            ]
        );
        std::fs::remove_dir_all(&root).unwrap();
    }
}
