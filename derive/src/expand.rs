//! The expansion of `model!`, on `proc_macro2` tokens so that it is testable without rustc.

use lagrange_syntax::layout::{fingerprint_line, generated_dir, GENERATED_HEADER as HEADER};
use lagrange_syntax::{declared_names, fingerprint, parse_models, Model};

use proc_macro2::{Span, TokenStream};
use quote::{format_ident, quote};
use std::path::Path;

pub fn expand(input: TokenStream, manifest_dir: &Path) -> TokenStream {
    let names = declared_names(&input);
    match parse_models(input) {
        Ok(models) => models
            .iter()
            .map(|model| {
                let span =
                    names.iter().find(|(name, _)| *name == model.name).map_or_else(Span::call_site, |(_, span)| *span);
                expand_model(model, span, manifest_dir)
            })
            .collect(),
        Err(error) => error.into_compile_error(),
    }
}

/// The expansion of one model: the generated file when it is current, else a spanned error
/// (at the model's name) and a stand-in type.
fn expand_model(model: &Model, name_span: Span, manifest_dir: &Path) -> TokenStream {
    let path = generated_dir(manifest_dir).join(format!("{}.rs", model.file_stem()));
    let shown = format!("generated/{}.rs", model.file_stem());
    let path_text = path.display().to_string();
    let expected = fingerprint_line(&fingerprint(model));
    let message = match std::fs::read_to_string(&path) {
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => format!(
            "{shown} does not exist: model `{}` has not been generated; run `cargo lagrange generate`",
            model.name
        ),
        Err(error) => format!("{shown} cannot be read ({error}); run `cargo lagrange generate` to write it again"),
        Ok(contents) => {
            let mut lines = contents.lines();
            if lines.next() == Some(HEADER) && lines.next() == Some(expected.as_str()) {
                return quote! { include!(#path_text); };
            }
            format!(
                "{shown} is stale: model `{}` changed since it was generated; run `cargo lagrange generate`",
                model.name
            )
        }
    };
    let error = syn::Error::new(name_span, message).into_compile_error();
    let fallback = fallback(model);
    // Track the file even when it is stale, so that regenerating it rebuilds this crate.
    let track = if path.exists() {
        quote! { const _: &[u8] = include_bytes!(#path_text); }
    } else {
        quote! {}
    };
    quote! { #error #fallback #track }
}

/// A stand-in for the generated type, so that a missing or stale file gives one error rather
/// than one per use of the type (thiserror's fallback).
fn fallback(model: &Model) -> TokenStream {
    let name = format_ident!("{}", model.name);
    let fields = model.parameters.iter().map(|parameter| format_ident!("{}", parameter.name));
    quote! {
        #[allow(dead_code)]
        pub struct #name { #(pub #fields: ::core::primitive::f64,)* }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn oscillator() -> TokenStream {
        quote! {
            pub struct Oscillator;
            coordinates { x }
            parameters { m, k }
            kinetic = m / 2 * x.dot().powi(2);
            potential = k / 2 * x.powi(2);
        }
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lagrange-derive-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("member")).unwrap();
        std::fs::write(dir.join("Cargo.toml"), "[workspace]\nmembers = [\"member\"]\n").unwrap();
        std::fs::write(dir.join("member/Cargo.toml"), "[package]\nname = \"member\"\n").unwrap();
        dir
    }

    #[test]
    fn finds_the_workspace_generated_dir() {
        let dir = scratch("root");
        assert_eq!(generated_dir(&dir.join("member")), dir.join("generated"));
    }

    #[test]
    fn missing_stale_and_fresh() {
        let dir = scratch("states");
        let member = dir.join("member");
        let missing = expand(oscillator(), &member).to_string();
        assert!(missing.contains("generated/oscillator.rs does not exist"), "{missing}");
        assert!(missing.contains("run `cargo lagrange generate`"));
        assert!(missing.contains("pub struct Oscillator"), "fallback type is emitted: {missing}");

        std::fs::create_dir_all(dir.join("generated")).unwrap();
        let file = dir.join("generated/oscillator.rs");
        std::fs::write(&file, format!("{HEADER}\n// fingerprint: 0000\n")).unwrap();
        let stale = expand(oscillator(), &member).to_string();
        assert!(stale.contains("generated/oscillator.rs is stale"), "{stale}");
        assert!(stale.contains("include_bytes"), "a stale file is still tracked: {stale}");

        let model = lagrange_syntax::parse_model(oscillator()).unwrap();
        std::fs::write(&file, format!("{HEADER}\n// fingerprint: {}\n", fingerprint(&model))).unwrap();
        let fresh = expand(oscillator(), &member).to_string();
        assert!(fresh.starts_with("include ! ("), "{fresh}");
        assert!(!fresh.contains("compile_error"));
    }

    #[test]
    fn syntax_errors_are_compile_errors() {
        let tokens = expand(quote! { pub struct Empty; }, Path::new("/nonexistent"));
        assert!(tokens.to_string().contains("compile_error"));
    }
}
