//! The model language of `lagrange`: one definition of "what a model is", shared by the
//! `model!` macro and by `cargo lagrange generate`.
//!
//! [`parse_models`] turns the tokens inside `model! { … }` into the [`Model`]s it declares (one,
//! or a family of variants that share sections), reporting every error it can see at once, each
//! with the span of the offending token. [`ModelBuilder`]
//! constructs the same IR from Rust code, for families of models. [`fingerprint`] hashes the
//! canonical form of a model; the generated file records it, and the macro compares it.
//!
//! Apart from [`layout`], which reads `Cargo.toml` files to find `generated/`, this crate does
//! no IO, and it knows nothing of the computer-algebra system.
//!
//! ```
//! let tokens: proc_macro2::TokenStream = quote::quote! {
//!     /// A mass on a spring.
//!     pub struct Oscillator;
//!     coordinates { x }
//!     parameters { m, k }
//!     kinetic = m / 2 * x.dot().powi(2);
//!     potential = k / 2 * x.powi(2);
//! };
//! let model = lagrange_syntax::parse_model(tokens).unwrap();
//! assert_eq!(model.file_stem(), "oscillator");
//! assert_eq!(model.display(&model.potential).to_string(), "k*x^2/2");
//! ```
#![warn(missing_docs)]

mod builder;
mod check;
mod expr;
mod fingerprint;
mod latex;
pub mod layout;
mod model;
pub mod orbital;
mod parse;
mod source;
pub mod space;

pub use builder::{BuildError, CoordinateHandle, ModelBuilder};
pub use expr::{
    parameter_samples, shared_values, state_samples, Expr, Function, Matrix, Rational, Sample, Symbol,
    MAX_LITERAL_DIGITS, SAMPLE_TIMES,
};
pub use fingerprint::fingerprint;
pub use latex::{latex, latex_name};
pub use model::{
    Analysis, Constraint, ConstraintKind, Declaration, Definition, Formulation, Independent, Model, Nondimensional,
    OperatingPoint, StateEntry, Unknown,
};
pub use parse::{declared_names, parse_model, parse_models, MAX_NESTING, MAX_VARIANTS};
pub use source::{models_in_source, FoundInvocation};

#[cfg(test)]
mod tests;
