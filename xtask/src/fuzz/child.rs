//! `xtask fuzz-child BATCH RESULTS`: the process of `cargo xtask fuzz` that runs Symbolica.
//!
//! It reads a batch of cases (JSON), and for each, in process, parses it
//! (`models_in_source`, `parse_model`) and generates it (`lagrange_codegen::generate`) under
//! `catch_unwind`, on one worker thread with a 256 MiB stack (Symbolica's thread permit is per
//! thread, so one thread does every case). Before a case it appends a `started` line to RESULTS,
//! after it a `done` line with the outcome, each flushed (the protocol of
//! `cargo_lagrange::supervise`): when a stack overflow or an abort kills the process, the
//! parent finds the case that did it as the last `started` without a `done`. Emitted files go to the batch's output directory.

use anyhow::{bail, Context, Result};
use serde_json::{json, Value};
use std::io::Write;
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// Where and what the last panic was, recorded by the panic hook (the payload alone has no
/// location).
static LAST_PANIC: Mutex<Option<String>> = Mutex::new(None);

pub const STACK_BYTES: usize = 256 << 20;

pub fn run(batch_path: &Path, results: &Path) -> Result<()> {
    let batch: Value = serde_json::from_str(
        &std::fs::read_to_string(batch_path).with_context(|| format!("reading {}", batch_path.display()))?,
    )?;
    let out_dir = PathBuf::from(batch["out_dir"].as_str().context("batch without out_dir")?);
    // Each case's place in the batch (what the protocol's lines name) and its number in the run.
    let cases: Vec<(usize, usize, String)> = batch["cases"]
        .as_array()
        .context("batch without cases")?
        .iter()
        .map(|case| {
            (
                case["index"].as_u64().unwrap_or(0) as usize,
                case["case"].as_u64().unwrap_or(0) as usize,
                case["source"].as_str().unwrap_or_default().to_string(),
            )
        })
        .collect();
    let mut file = std::fs::File::options()
        .create(true)
        .append(true)
        .open(results)
        .with_context(|| format!("opening {}", results.display()))?;
    std::panic::set_hook(Box::new(|info| {
        let location =
            info.location().map(|location| format!("{}:{}", location.file(), location.line())).unwrap_or_default();
        let message = payload_text(info.payload());
        let origin = origin(&std::backtrace::Backtrace::force_capture().to_string()).unwrap_or_default();
        if let Ok(mut last) = LAST_PANIC.lock() {
            *last = Some(format!("{message} (at {location}{origin})"));
        }
    }));
    let worker = std::thread::Builder::new().name("fuzz-worker".into()).stack_size(STACK_BYTES).spawn(
        move || -> Result<()> {
            for (index, case, source) in cases {
                writeln!(file, "{}", json!({"started": index}))?;
                file.flush()?;
                let outcome = run_case(case, &source, &out_dir);
                writeln!(file, "{}", json!({"done": index, "outcome": outcome}))?;
                file.flush()?;
            }
            Ok(())
        },
    )?;
    match worker.join() {
        Ok(result) => result,
        Err(_) => bail!("the fuzz worker thread panicked outside a case"),
    }
}

/// The innermost frame of the workspace's own crates (or of Symbolica) in a backtrace, as
/// `; from crate/src/file.rs:line (function)`: where a panic in `core` was called from.
fn origin(backtrace: &str) -> Option<String> {
    let lines: Vec<&str> = backtrace.lines().collect();
    for (i, line) in lines.iter().enumerate() {
        let Some(path) = line.trim().strip_prefix("at ") else {
            continue;
        };
        let local = ["/codegen/src/", "/syntax/src/", "/runtime/src/", "symbolica-"]
            .iter()
            .find_map(|marker| path.find(marker).map(|at| &path[at + 1..]));
        if let Some(local) = local {
            let function = i
                .checked_sub(1)
                .and_then(|j| lines[j].split_once(": "))
                .map(|(_, name)| name.trim().to_string())
                .unwrap_or_default();
            return Some(format!("; from {local} ({function})"));
        }
    }
    None
}

fn payload_text(payload: &dyn std::any::Any) -> String {
    if let Some(text) = payload.downcast_ref::<&str>() {
        text.to_string()
    } else if let Some(text) = payload.downcast_ref::<String>() {
        text.clone()
    } else {
        "(non-string panic payload)".into()
    }
}

fn panicked(phase: &str, payload: Box<dyn std::any::Any + Send>) -> Value {
    let located = LAST_PANIC.lock().ok().and_then(|mut last| last.take()).unwrap_or_else(|| payload_text(&*payload));
    json!({"kind": "panic", "phase": phase, "message": located})
}

/// Parse, then generate; every outcome as JSON.
fn run_case(index: usize, source: &str, out_dir: &std::path::Path) -> Value {
    let parsed = std::panic::catch_unwind(AssertUnwindSafe(|| lagrange_syntax::models_in_source(source)));
    let invocations = match parsed {
        Err(payload) => return panicked("parse", payload),
        Ok(Err(error)) => {
            let start = error.span().start();
            return json!({"kind": "not_a_file", "errors": [{"message": error.to_string(), "line": start.line, "column": start.column}]});
        }
        Ok(Ok(invocations)) => invocations,
    };
    let Some(invocation) = invocations.into_iter().next() else {
        return json!({"kind": "no_model"});
    };
    // A family's variants share their sections; its first variant stands for it here.
    let model = match invocation.models.map(|models| models.into_iter().next()) {
        Err(error) => {
            let errors: Vec<Value> = error
                .into_iter()
                .map(|part| {
                    let start = part.span().start();
                    json!({"message": part.to_string(), "line": start.line, "column": start.column})
                })
                .collect();
            return json!({"kind": "language", "model_line": invocation.line, "errors": errors});
        }
        Ok(Some(model)) => model,
        Ok(None) => return json!({"kind": "no_model"}),
    };
    let started = Instant::now();
    let generated = std::panic::catch_unwind(AssertUnwindSafe(|| {
        lagrange_codegen::generate(&model, &format!("fuzz case {index}"))
    }));
    let milliseconds = started.elapsed().as_secs_f64() * 1e3;
    match generated {
        Err(payload) => panicked("generate", payload),
        Ok(Err(error)) => {
            let debug = format!("{error:?}");
            let variant = debug.split(['{', '(', ' ']).next().unwrap_or_default().to_string();
            json!({"kind": "derivation", "variant": variant, "message": error.to_string(), "ms": milliseconds})
        }
        Ok(Ok(emitted)) => {
            let path = out_dir.join(format!("c{index:06}.rs"));
            if let Err(error) = std::fs::write(&path, &emitted.text) {
                return json!({"kind": "io_error", "message": error.to_string()});
            }
            // The oracle covers Lagrange's equations with or without constraints and an
            // operating point, not the other formulations.
            let formulation = &model.formulation;
            let plain = formulation.input_rates.iter().all(Option::is_none)
                && formulation.power.is_zero()
                && formulation.linear_in.is_empty()
                && formulation.speeds.is_empty()
                && formulation.state_layout.is_empty();
            let compare = plain && model.independent.is_none() && model.analysis.nondimensional.is_none();
            json!({
                "kind": "generated",
                "ms": milliseconds,
                "file": path.display().to_string(),
                "bytes": emitted.text.len(),
                "name": model.name,
                "parameters": model.parameters.iter().map(|parameter| parameter.name.clone()).collect::<Vec<_>>(),
                "coordinates": model.coordinates.len(),
                "inputs": model.inputs.len(),
                "compare": compare,
                "without_operating_point": model.formulation.without_operating_point,
            })
        }
    }
}
