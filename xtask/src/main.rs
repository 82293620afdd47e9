//! Project automation, run as `cargo xtask <command>` (see matklad/cargo-xtask).
//!
//! `cargo xtask generate [--check] [--manifest-path PATH]` is `cargo lagrange generate` for this
//! workspace (crates/cargo-lagrange): it finds every `model!` in a workspace,
//! derives its equations with the computer-algebra system, and writes `generated/<model>.rs`.
//! It is the only program of this project that runs Symbolica, and it never links `models/` or
//! `generated/`: it reads model sources as text. The derivations run in a child process
//! (`generate-child`), one model at a time under `--timeout SECONDS` (600 by default), so that
//! a model whose derivation hangs or crashes is reported and the others are still generated.
//!
//! `cargo xtask bench` measures derivation and generated code against SymPy, symengine and
//! CasADi (see `bench.rs`).
//!
//! `cargo xtask fuzz [--cases N] [--seed S] [--time-budget SECONDS] [--keep DIR]` generates random
//! and mutated models, derives each in a child process, compiles what it emits and compares its
//! right-hand sides with an independent hyper-dual evaluation (see `fuzz/mod.rs`).
//!
//! `cargo xtask report bainum --out DIR [ARGS…]` runs a numeric report of `reports/` (a binary
//! there, through cargo), passing it the remaining arguments; `cargo xtask report robe-kane
//! --gravity paper|potential --cases FILE` prints its JSON on stdout and takes no `--out`.

mod bench;
mod fuzz;
mod one_build;
mod progress;
mod report;

use anyhow::{bail, Result};
use std::path::PathBuf;

const USAGE: &str = "usage: cargo xtask generate [--check] [--manifest-path PATH] [--timeout SECONDS]
       cargo xtask report bainum --out DIR [--points N]
       cargo xtask report etkin --conventions consistent|paper --out DIR
       cargo xtask report robe-kane --gravity paper|potential --cases FILE
       cargo xtask report robe-kane-station --out DIR [--gravity paper|potential] [--orbits N]
       cargo xtask figures   (the README's figures, into docs/)
       cargo xtask bench [--n 1,2,4,8,16,30] [--json] [--no-peers] [--timeout SECONDS]
       cargo xtask bench --paper-models [--points N] [--no-peers] [--timeout SECONDS]
       cargo xtask fuzz [--cases N] [--seed S] [--time-budget SECONDS] [--keep DIR] [--batch N] [--case-timeout SECONDS] [--first INDEX] [--only INDEX] [--file PATH]…";

/// This workspace's models built in code, which `cargo xtask generate` derives beside those
/// declared in sources.
const FAMILIES: cargo_lagrange::generate::Built = cargo_lagrange::generate::Built {
    label: "lagrange_families",
    models: lagrange_families::workspace_models,
};

fn main() -> Result<()> {
    let mut arguments = std::env::args().skip(1);
    let Some(command) = arguments.next() else {
        bail!("{USAGE}")
    };
    match command.as_str() {
        "generate" => {
            // `cargo lagrange generate`, with this workspace as the default.
            let mut forwarded = vec!["cargo-lagrange".to_string(), "generate".to_string()];
            let mut with_manifest = false;
            for argument in arguments {
                with_manifest |= argument == "--manifest-path";
                forwarded.push(argument);
            }
            if !with_manifest {
                forwarded.push("--manifest-path".into());
                forwarded.push(concat!(env!("CARGO_MANIFEST_DIR"), "/../Cargo.toml").into());
            }
            let cli = match <cargo_lagrange::Cli as clap::Parser>::try_parse_from(forwarded) {
                Ok(cli) => cli,
                Err(error) => bail!("{error}\n{USAGE}"),
            };
            cargo_lagrange::run_with(cli, FAMILIES)
        }
        "report" => {
            let Some(name) = arguments.next() else {
                bail!("`report` needs a report name\n{USAGE}")
            };
            let mut out = None;
            let mut extra = Vec::new();
            while let Some(argument) = arguments.next() {
                match argument.as_str() {
                    "--out" => match arguments.next() {
                        Some(path) => out = Some(PathBuf::from(path)),
                        None => bail!("`--out` needs a directory\n{USAGE}"),
                    },
                    _ => extra.push(std::ffi::OsString::from(argument)),
                }
            }
            report::run(&name, out.as_deref(), &extra)
        }
        "figures" => report::figures(),
        "bench" => bench::run(&mut arguments),
        // The child process of `bench` that runs Symbolica; not for direct use.
        "bench-derive" => bench::derive_child(&mut arguments),
        "bench-models" => bench::models_child(&mut arguments),
        // The child process of `generate` that runs Symbolica; not for direct use.
        "generate-child" => {
            let (Some(root), Some(from), Some(results)) =
                (arguments.next(), arguments.next(), arguments.next())
            else {
                bail!("usage: xtask generate-child ROOT FROM RESULTS")
            };
            let from: usize = from
                .parse()
                .map_err(|_| anyhow::anyhow!("FROM is a model index"))?;
            cargo_lagrange::generate::child(
                &PathBuf::from(root),
                from,
                &PathBuf::from(results),
                FAMILIES,
            )
        }
        "fuzz" => fuzz::run(&mut arguments),
        // The child process of `fuzz` that runs Symbolica; not for direct use.
        "fuzz-child" => fuzz::child(&mut arguments),
        other => bail!("unknown command `{other}`\n{USAGE}"),
    }
}
