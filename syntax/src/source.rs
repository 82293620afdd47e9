//! Finding `model!` invocations in Rust source text, for tools that read model sources
//! without compiling them (`cargo xtask generate`, the snapshot tests).

use crate::{parse_model, Model};
use syn::visit::Visit;

/// One `model!` invocation found in a source file.
pub struct FoundInvocation {
    /// The 1-based line of the macro's path.
    pub line: usize,
    /// The model, or every error in it.
    pub model: syn::Result<Model>,
}

/// Every `model! { … }` (any path ending in `model`) in `text`, in source order; an error when
/// the file itself does not parse.
pub fn models_in_source(text: &str) -> syn::Result<Vec<FoundInvocation>> {
    let file = syn::parse_file(text)?;
    let mut finder = MacroFinder::default();
    finder.visit_file(&file);
    Ok(finder.found)
}

#[derive(Default)]
struct MacroFinder {
    found: Vec<FoundInvocation>,
}

impl<'ast> Visit<'ast> for MacroFinder {
    fn visit_macro(&mut self, mac: &'ast syn::Macro) {
        if mac.path.segments.last().is_some_and(|segment| segment.ident == "model") {
            let line = mac.path.segments.first().map(|segment| segment.ident.span().start().line).unwrap_or(0);
            self.found.push(FoundInvocation { line, model: parse_model(mac.tokens.clone()) });
        }
        syn::visit::visit_macro(self, mac);
    }
}
