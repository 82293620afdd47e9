//! The README's two commands, `cargo xtask generate` and `cargo test --workspace`, must share
//! one build of Symbolica (it takes most of a fresh clone's time) and of everything else the
//! first builds: cargo unifies features per invocation, so every crate the xtask's build holds
//! must get the same features in both.
//! xtask's manifest declares the features other workspace members turn on (cargo-hakari's
//! workspace-hack idea); this test catches a new dependency that breaks the match.

#[cfg(test)]
mod tests {
    use std::collections::{BTreeMap, BTreeSet};
    use std::process::Command;

    /// `cargo tree` lines `name version [features]` for the given arguments, as a map from
    /// package to its feature lists (one per build kind: a proc-macro's host build may differ).
    fn features(arguments: &[&str]) -> BTreeMap<String, BTreeSet<String>> {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let output = Command::new(cargo)
            .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
            .args(["tree", "--offline", "--prefix", "none", "-f", "{p} [{f}]"])
            .args(arguments)
            .output()
            .expect("cargo tree runs");
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let mut map: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for line in String::from_utf8_lossy(&output.stdout).lines() {
            let line = line.trim_end_matches(" (*)");
            let Some((package, rest)) = line.split_once(" [") else {
                continue;
            };
            let package = package.trim_end_matches(" (proc-macro)").to_string();
            let features: BTreeSet<&str> = rest
                .trim_end_matches(']')
                .split(',')
                .filter(|feature| !feature.is_empty())
                .collect();
            map.entry(package)
                .or_default()
                .insert(features.into_iter().collect::<Vec<_>>().join(","));
        }
        map
    }

    /// Symbolica first, but every crate `cargo xtask generate` builds: a feature that differs
    /// rebuilds the crate and everything above it in the test build (serde's `alloc` once
    /// cost a fresh clone forty crates, the runtime and codegen among them).
    #[test]
    fn generate_and_the_workspace_tests_build_symbolica_with_the_same_features() {
        let xtask = features(&["-p", "xtask", "-e", "normal,build"]);
        let closure = xtask.clone();
        let workspace = features(&["--workspace", "-e", "normal,build,dev"]);
        let largest = |sets: Option<&BTreeSet<String>>| -> BTreeSet<String> {
            // The union over the package's nodes: what its build is compiled with.
            sets.into_iter()
                .flatten()
                .flat_map(|set| set.split(',').map(str::to_string).collect::<Vec<_>>())
                .filter(|feature| !feature.is_empty())
                .collect()
        };
        let differing: Vec<String> = closure
            .keys()
            .filter(|package| largest(xtask.get(*package)) != largest(workspace.get(*package)))
            .map(|package| {
                format!(
                    "{package}: xtask {:?}, cargo test --workspace {:?}",
                    largest(xtask.get(package)),
                    largest(workspace.get(package))
                )
            })
            .collect();
        assert!(
            differing.is_empty(),
            "declare these features in xtask/Cargo.toml so that Symbolica is built once:\n{}",
            differing.join("\n")
        );
    }
}
