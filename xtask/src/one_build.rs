//! The README's two commands, `cargo xtask generate` and `cargo test --workspace`, must share
//! one build of Symbolica (it takes most of a fresh clone's time) and of everything else the
//! first builds: cargo unifies features per invocation, so every crate the xtask's build holds
//! must get the same features in both.
//! xtask's manifest declares the features other workspace members turn on (cargo-hakari's
//! workspace-hack idea); the first test catches a new dependency that breaks the match, the
//! second a proc-macro dev-dependency, which the test build would compile again for the host.

#[cfg(test)]
mod tests {
    use std::collections::{BTreeMap, BTreeSet};
    use std::process::Command;

    /// `cargo tree` lines `name version [features]` for the given arguments, as a map from
    /// package to its feature lists (one per build kind: a proc-macro's host build may differ).
    /// The standard output of `cargo ARGUMENTS` in the workspace, which must succeed.
    fn cargo(arguments: &[&str]) -> Vec<u8> {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let output = Command::new(cargo)
            .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
            .args(arguments)
            .output()
            .expect("cargo runs");
        assert!(output.status.success(), "cargo {arguments:?}: {}", String::from_utf8_lossy(&output.stderr));
        output.stdout
    }

    fn features(arguments: &[&str]) -> BTreeMap<String, BTreeSet<String>> {
        let mut tree = vec!["tree", "--offline", "--prefix", "none", "-f", "{p} [{f}]"];
        tree.extend_from_slice(arguments);
        let output = cargo(&tree);
        let mut map: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for line in String::from_utf8_lossy(&output).lines() {
            let line = line.trim_end_matches(" (*)");
            let Some((package, rest)) = line.split_once(" [") else {
                continue;
            };
            let package = package.trim_end_matches(" (proc-macro)").to_string();
            let features: BTreeSet<&str> =
                rest.trim_end_matches(']').split(',').filter(|feature| !feature.is_empty()).collect();
            map.entry(package).or_default().insert(features.into_iter().collect::<Vec<_>>().join(","));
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

    /// A proc-macro's tests are host code: a dev-dependency of one (the runtime, say) is built
    /// a second time for the host, with host-side features, in every `cargo test --workspace`,
    /// which no feature declared here can share.
    #[test]
    fn proc_macro_crates_have_no_dev_dependencies_but_trybuild() {
        let output = cargo(&["metadata", "--offline", "--no-deps", "--format-version", "1"]);
        let metadata: serde_json::Value = serde_json::from_slice(&output).expect("cargo metadata prints JSON");
        let mut offending = Vec::new();
        let mut proc_macros = 0;
        for package in metadata["packages"].as_array().into_iter().flatten() {
            let is_proc_macro = package["targets"]
                .as_array()
                .into_iter()
                .flatten()
                .any(|target| target["kind"].as_array().into_iter().flatten().any(|kind| kind == "proc-macro"));
            if !is_proc_macro {
                continue;
            }
            proc_macros += 1;
            for dependency in package["dependencies"].as_array().into_iter().flatten() {
                if dependency["kind"] == "dev" && dependency["name"] != "trybuild" {
                    offending.push(format!("{} → {}", package["name"], dependency["name"]));
                }
            }
        }
        assert!(proc_macros > 0, "the workspace's macro crate was not found");
        assert!(offending.is_empty(), "{}", offending.join("\n"));
    }
}
