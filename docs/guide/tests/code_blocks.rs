//! The documentation's code blocks, read as text: the language reference (`docs/language.md`),
//! the README and this guide's chapters. Their Rust blocks are doctests (of `lagrange-runtime`
//! and of this crate); this test adds what a doctest cannot say:
//!
//! - a `compile_fail` block fails for the reason its `// error: …` comment gives, in the model
//!   language's own check (not for a missing generated file or a typo elsewhere);
//! - a model shown in full is the workspace's model of that name, to the fingerprint, and the
//!   failure names the two places to bring together;
//! - every block says what it is: an untagged block would be a Rust doctest.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A fenced code block: its info string, its first line in the file, and its text.
struct Block {
    info: String,
    line: usize,
    code: String,
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn documents() -> Vec<PathBuf> {
    let root = workspace();
    let mut found = vec![root.join("docs/language.md"), root.join("README.md")];
    let mut chapters: Vec<PathBuf> = std::fs::read_dir(root.join("docs/guide"))
        .unwrap()
        .filter_map(|entry| entry.ok().map(|entry| entry.path()))
        .filter(|path| path.extension().is_some_and(|extension| extension == "md"))
        .collect();
    chapters.sort();
    found.extend(chapters);
    found
}

fn blocks(text: &str) -> Vec<Block> {
    let mut found = Vec::new();
    let mut open: Option<Block> = None;
    for (index, line) in text.lines().enumerate() {
        match (&mut open, line.strip_prefix("```")) {
            (None, Some(info)) => {
                open = Some(Block { info: info.trim().to_owned(), line: index + 1, code: String::new() })
            }
            (Some(_), Some(rest)) if rest.trim().is_empty() => found.extend(open.take()),
            (Some(block), _) => {
                block.code.push_str(line);
                block.code.push('\n');
            }
            (None, None) => {}
        }
    }
    assert!(open.is_none(), "a code block is not closed");
    found
}

/// The code as rustdoc compiles it: hidden lines (`# …`) shown.
fn compiled(code: &str) -> String {
    code.lines()
        .map(|line| match line.trim_start().strip_prefix('#') {
            Some(rest) if rest.is_empty() || rest.starts_with(' ') => rest.trim_start(),
            _ => line,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every model declared in the workspace's `models/src`, by name, with its fingerprint and file.
fn workspace_models() -> BTreeMap<String, (String, String)> {
    fn walk(directory: &Path, files: &mut Vec<PathBuf>) {
        for path in std::fs::read_dir(directory).unwrap().filter_map(|entry| entry.ok().map(|entry| entry.path())) {
            if path.is_dir() {
                walk(&path, files);
            } else if path.extension().is_some_and(|extension| extension == "rs") {
                files.push(path);
            }
        }
    }
    let root = workspace();
    let mut files = Vec::new();
    walk(&root.join("models/src"), &mut files);
    let mut models = BTreeMap::new();
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        let shown = file.strip_prefix(&root).unwrap_or(&file).display().to_string();
        for invocation in lagrange_syntax::models_in_source(&text).unwrap() {
            for model in invocation.models.unwrap_or_default() {
                models.insert(model.name.clone(), (lagrange_syntax::fingerprint(&model), shown.clone()));
            }
        }
    }
    models
}

#[test]
fn every_block_is_tagged_and_every_failure_fails_for_its_reason() {
    let known = ["rust", "compile_fail", "sh", "toml", "text", "python"];
    let mut checked = 0;
    for document in documents() {
        let text = std::fs::read_to_string(&document).unwrap();
        let name = document.file_name().unwrap().to_string_lossy().into_owned();
        for block in blocks(&text) {
            assert!(
                known.contains(&block.info.as_str()),
                "{name}:{}: a code block tagged `{}`; tag it one of {known:?} (an untagged block is a Rust doctest)",
                block.line,
                block.info
            );
            if block.info != "compile_fail" {
                continue;
            }
            let expected = block
                .code
                .lines()
                .find_map(|line| line.trim().strip_prefix("// error: "))
                .unwrap_or_else(|| panic!("{name}:{}: a compile_fail block says `// error: …`", block.line));
            let invocations = lagrange_syntax::models_in_source(&compiled(&block.code))
                .unwrap_or_else(|error| panic!("{name}:{}: not Rust: {error}", block.line));
            let messages: Vec<String> = invocations
                .into_iter()
                .filter_map(|invocation| invocation.models.err())
                .flat_map(|error| error.into_iter().map(|part| part.to_string()).collect::<Vec<_>>())
                .collect();
            assert!(
                messages.iter().any(|message| message.contains(expected)),
                "{name}:{}: expected an error containing `{expected}`, the model language says {messages:#?}",
                block.line
            );
            checked += 1;
        }
    }
    assert!(checked >= 5, "the reference's failing examples are found ({checked})");
}

#[test]
fn every_model_shown_in_full_is_the_workspaces() {
    let models = workspace_models();
    let mut checked = 0;
    for document in documents() {
        let text = std::fs::read_to_string(&document).unwrap();
        let name = document.file_name().unwrap().to_string_lossy().into_owned();
        for block in blocks(&text).into_iter().filter(|block| block.info == "rust") {
            let invocations = lagrange_syntax::models_in_source(&compiled(&block.code))
                .unwrap_or_else(|error| panic!("{name}:{}: not Rust: {error}", block.line));
            for invocation in invocations {
                let shown = invocation.models.unwrap_or_else(|error| {
                    panic!("{name}:{}: the model does not parse: {error}", block.line + invocation.line)
                });
                for model in shown {
                    let (fingerprint, file) = models.get(&model.name).unwrap_or_else(|| {
                        panic!(
                            "{name}:{}: no model `{}` in models/src; add it (to models/src/language.rs) exactly as shown",
                            block.line, model.name
                        )
                    });
                    assert_eq!(
                        &lagrange_syntax::fingerprint(&model),
                        fingerprint,
                        "{name}:{}: `{}` differs from the model of that name in {file}; make them the same, doc comments included, then run `cargo xtask generate`",
                        block.line,
                        model.name
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= 10, "the models shown are found ({checked})");
}
