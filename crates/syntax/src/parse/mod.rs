//! Parsing `model! { … }` tokens into a checked [`Model`].
//!
//! The stages, each a module that uses only the stages before it:
//!
//! 1. [`tokens`]: the nesting bound and identifier normalisation, on the bare tokens;
//! 2. [`raw`]: `syn` reads the sections into a raw form (a syntax error stops there);
//! 3. [`expr`]: lowering one expression, resolving its names and checking the symbols its place
//!    allows;
//! 4. [`lower`]: lowering one raw model into the IR, with the checks across sections;
//! 5. [`family`]: one model per variant of a family.
//!
//! From the lowering on, every error is collected with the span of the offending token, as
//! serde's `Ctxt` does. The checks on names that the builder shares are in [`crate::check`].

mod expr;
mod family;
mod lower;
mod raw;
mod tokens;

use crate::model::Model;
use proc_macro2::{Span, TokenStream};
use raw::RawInvocation;
use tokens::{check_nesting, identifier_name, normalize_identifiers};

pub use raw::MAX_VARIANTS;
pub use tokens::MAX_NESTING;

/// Parses and checks the body of a `model!` invocation.
///
/// Every error the model language can see is reported, all at once, as one combined
/// [`syn::Error`] whose parts carry the spans of the offending tokens.
///
/// This is [`parse_models`] for an invocation that declares one model; a family of variants is
/// an error here.
pub fn parse_model(tokens: TokenStream) -> syn::Result<Model> {
    let mut models = parse_models(tokens)?;
    match models.len() {
        1 => Ok(models.remove(0)),
        count => {
            Err(syn::Error::new(Span::call_site(), format!("expected one model, found a family of {count} variants")))
        }
    }
}

/// Parses and checks the body of a `model!` invocation into every model it declares: one for
/// `pub struct Name;` and its sections, or one per variant `pub struct Name { … }`: the
/// sections outside every variant and the variant's own (in its declaring block and in later
/// `Name { … }` blocks), all in source order.
///
/// Errors are reported as by [`parse_model`]; an error in a shared section is reported once,
/// not once per variant.
pub fn parse_models(tokens: TokenStream) -> syn::Result<Vec<Model>> {
    check_nesting(&tokens)?;
    let raw: RawInvocation = syn::parse2(normalize_identifiers(tokens))?;
    family::lower_invocation(raw)
}

/// The type names an invocation declares (each identifier after a top-level `struct`), read
/// from the tokens alone: for naming models that do not parse, and for their spans.
pub fn declared_names(tokens: &TokenStream) -> Vec<(String, Span)> {
    let mut names = Vec::new();
    let mut after_struct = false;
    for token in tokens.clone() {
        match token {
            proc_macro2::TokenTree::Ident(ident) if after_struct => {
                names.push((identifier_name(&ident), ident.span()));
                after_struct = false;
            }
            proc_macro2::TokenTree::Ident(ident) => after_struct = ident == "struct",
            _ => after_struct = false,
        }
    }
    names
}
