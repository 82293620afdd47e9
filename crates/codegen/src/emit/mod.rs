//! Emission of a model's generated Rust file from its equations: common subexpressions shared
//! through a hash-consed DAG, the items built as tokens and parsed into a `syn::File`, the
//! bodies' statements built as syn's tree and spliced into it (so the bulk of the file is never
//! printed as tokens and parsed back), formatted by prettyplease, under a header with the
//! fingerprint.
//!
//! The file is included into a user's module and must compile whatever else that module holds.
//! The struct, the only item placed there, names its derives and field type by full paths. Every
//! impl lives in a private child module, `__lagrange_<file stem>`, where none of the user's items
//! are in scope (only the prelude and the extern crates), so locals take the model's own names
//! without ever resolving to a user's `const`, `static` or unit struct. A local named like a
//! prelude variant (`Some`, `None`, `Ok`, `Err`), like one of the emitter's own locals or like
//! another local gets a `_` appended; a keyword becomes a raw identifier. Paths are fully
//! qualified in the child module too.
//!
//! Three stages, each using only those before it: [`dag`] shares common subexpressions (a
//! hash-consed DAG, common pairs, the model's definitions, angle sums) and names the
//! temporaries; [`code`] writes expressions and function bodies; [`impls`] writes the impls
//! (those of the linearisation in `impls::linear`). This module puts the file together.

mod code;
mod dag;
mod impls;

use crate::{Equations, Linear, LinearAnalysis};
use code::Names;
pub use dag::OperationCount;
use impls::{EquationsCode, LinearPart};
use lagrange_syntax::layout::{fingerprint_line, GENERATED_HEADER};
use lagrange_syntax::{fingerprint, Model};

/// The generated file's text and its operation counts.
#[derive(Clone, Debug)]
pub struct Emitted {
    /// The whole file, header included.
    pub text: String,
    /// Operation counts over all emitted functions.
    pub operations: OperationCount,
    /// Operation counts of `mass_matrix_and_forcing` alone: `(M, f)`, what a right-hand side
    /// evaluates.
    pub mass_and_forcing: OperationCount,
}

/// The text of `generated/<model>.rs`; `linear` is the linearisation and its analysis, absent
/// for a model without an operating point.
pub fn emit(model: &Model, source: &str, equations: &Equations, linear: Option<(&Linear, &LinearAnalysis)>) -> Emitted {
    emit_parts(
        model,
        source,
        equations,
        linear.map_or(LinearPart::None, |(linear, analysis)| LinearPart::Constant(linear, analysis)),
    )
}

/// The text of `generated/<model>.rs` for a model with periodic coefficients: its linear
/// matrices are functions of time (`PeriodicLinearized`).
pub(crate) fn emit_periodic(model: &Model, source: &str, equations: &Equations, linear: &Linear) -> Emitted {
    emit_parts(model, source, equations, LinearPart::Periodic(linear))
}

fn emit_parts(model: &Model, source: &str, equations: &Equations, linear: LinearPart) -> Emitted {
    let names = if equations.shared.is_empty() {
        Names::new(model)
    } else {
        // Derived over the definitions, the definitions are shared quantities already, named
        // by index: none is looked for by value (expanding them is what this derivation avoids).
        Names::with_shared(model, &equations.shared)
    };
    let mut operations = OperationCount::default();
    let equations_code = EquationsCode::new(&names, model, equations, &mut operations);
    let model_code = impls::model_invocation(&names, model, equations, &linear);
    let linear_code = impls::linear_impls(&names, model, linear, &mut operations);
    let fingerprint_text = fingerprint(model);
    let code = impls::file_items(&names, model, &fingerprint_text, &equations_code, &model_code, &linear_code);
    let formatted = match syn::parse2::<syn::File>(code.clone()) {
        Ok(file) => prettyplease::unparse(&names.splices.fill(file)),
        // Unparseable output is a bug in this module; keep the raw tokens so they can be read.
        Err(error) => format!("// emit error: {error}\n{code}"),
    };
    let text = format!(
        "{GENERATED_HEADER}\n{}\n// model `{}` from {source}; {} coordinates, {} inputs; operations {} before CSE, {} after\n\n{formatted}",
        fingerprint_line(&fingerprint_text),
        model.name,
        model.coordinates.len(),
        model.inputs.len(),
        operations.before_cse,
        operations.after_cse
    );
    Emitted { text, operations, mass_and_forcing: equations_code.mass_and_forcing }
}
