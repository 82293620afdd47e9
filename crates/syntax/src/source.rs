//! Finding `model!` invocations in Rust source text, for tools that read model sources
//! without compiling them (`cargo lagrange generate`, the snapshot tests).

use crate::{parse_model, Model};
use syn::visit::Visit;

/// One `model!` invocation found in a source file.
pub struct FoundInvocation {
    /// The 1-based line of the macro's path.
    pub line: usize,
    /// The model, or every error in it.
    pub model: syn::Result<Model>,
    /// The model's type name, when it can be read even if the model is invalid.
    pub name: Option<String>,
    /// The stem of its generated file, likewise.
    pub file_stem: Option<String>,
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
        if mac
            .path
            .segments
            .last()
            .is_some_and(|segment| segment.ident == "model")
        {
            let line = mac
                .path
                .segments
                .first()
                .map(|segment| segment.ident.span().start().line)
                .unwrap_or(0);
            let model = parse_model(mac.tokens.clone());
            let name = match &model {
                Ok(model) => Some(model.name.clone()),
                Err(_) => crate::parse::declared_name(&mac.tokens),
            };
            let file_stem = name.as_deref().map(crate::model::file_stem_of);
            self.found.push(FoundInvocation {
                line,
                model,
                name,
                file_stem,
            });
        }
        syn::visit::visit_macro(self, mac);
    }
}
