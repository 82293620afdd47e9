//! Project automation, run as `cargo xtask <command>` (see matklad/cargo-xtask).
//!
//! `cargo xtask generate [--check] [--manifest-path PATH]` finds every `model!` in a workspace,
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
mod generate;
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
       cargo xtask bench [--n 1,2,4,8,16,30] [--json] [--no-peers] [--timeout SECONDS]
       cargo xtask bench --paper-models [--points N] [--no-peers] [--timeout SECONDS]
       cargo xtask fuzz [--cases N] [--seed S] [--time-budget SECONDS] [--keep DIR] [--batch N] [--case-timeout SECONDS] [--first INDEX] [--only INDEX] [--file PATH]…";

fn main() -> Result<()> {
    let mut arguments = std::env::args().skip(1);
    let Some(command) = arguments.next() else {
        bail!("{USAGE}")
    };
    match command.as_str() {
        "generate" => {
            let mut check = false;
            let mut manifest_path = None;
            let mut timeout = generate::DEFAULT_TIMEOUT;
            while let Some(argument) = arguments.next() {
                match argument.as_str() {
                    "--check" => check = true,
                    "--timeout" => match arguments
                        .next()
                        .and_then(|seconds| seconds.parse::<f64>().ok())
                        .filter(|seconds| seconds.is_finite() && *seconds > 0.0)
                    {
                        Some(seconds) => timeout = std::time::Duration::from_secs_f64(seconds),
                        None => bail!("`--timeout` needs a positive number of seconds\n{USAGE}"),
                    },
                    "--manifest-path" => match arguments.next() {
                        Some(path) => manifest_path = Some(PathBuf::from(path)),
                        None => bail!("`--manifest-path` needs a path\n{USAGE}"),
                    },
                    other => bail!("unknown argument `{other}`\n{USAGE}"),
                }
            }
            let manifest_dir = match manifest_path {
                Some(path) => {
                    let path = std::fs::canonicalize(&path).map_err(|error| {
                        anyhow::anyhow!("cannot open `{}`: {error}", path.display())
                    })?;
                    path.parent().map(PathBuf::from).unwrap_or(path)
                }
                // The lagrange workspace itself.
                None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(".."),
            };
            generate::run(
                &manifest_dir,
                check,
                generate::Derivation::Supervised { timeout },
            )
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
        "bench" => bench::run(&mut arguments),
        // The child process of `bench` that runs Symbolica; not for direct use.
        "bench-derive" => bench::derive_child(&mut arguments),
        "bench-models" => bench::models_child(&mut arguments),
        // The child process of `generate` that runs Symbolica; not for direct use.
        "generate-child" => generate::child(&mut arguments),
        "fuzz" => fuzz::run(&mut arguments),
        // The child process of `fuzz` that runs Symbolica; not for direct use.
        "fuzz-child" => fuzz::child(&mut arguments),
        other => bail!("unknown command `{other}`\n{USAGE}"),
    }
}
