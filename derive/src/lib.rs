//! The `model!` macro. It parses the model with `lagrange_syntax`, computes its fingerprint and
//! includes `generated/<model>.rs`, or reports a spanned error naming `cargo lagrange generate`.
//!
//! It never runs the computer-algebra system: rustc runs many macro expansions at once, and
//! unlicensed Symbolica allows one thread per user. Use it through `lagrange_runtime::model!`.

mod expand;

/// Declares a mechanical model by its energies and includes its generated code.
///
/// Use it as `lagrange_runtime::model!`, which re-exports it: the language reference is its
/// documentation there (the same text as `docs/language.md`).
#[proc_macro]
pub fn model(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    let manifest_dir = std::env::var_os("CARGO_MANIFEST_DIR").map(std::path::PathBuf::from).unwrap_or_default();
    expand::expand(input.into(), &manifest_dir).into()
}
