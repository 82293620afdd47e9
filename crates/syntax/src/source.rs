//! Finding `model!` invocations in Rust source text, for tools that read model sources
//! without compiling them (`cargo lagrange generate`, the snapshot tests).

use crate::{parse_models, Model};
use syn::visit::Visit;

/// One `model!` invocation found in a source file.
pub struct FoundInvocation {
    /// The 1-based line of the macro's path.
    pub line: usize,
    /// The models it declares (one, or a family's variants), or every error in them.
    pub models: syn::Result<Vec<Model>>,
    /// The type names it declares, each with its 1-based line, read from its tokens even when
    /// it is invalid.
    pub names: Vec<(String, usize)>,
}

impl FoundInvocation {
    /// Where the model `name` begins: the `model!` of a single model, a variant's own name.
    pub fn line_of(&self, name: &str) -> usize {
        match self.names.as_slice() {
            [_] | [] => self.line,
            names => names
                .iter()
                .find(|(declared, _)| declared == name)
                .map_or(self.line, |(_, line)| *line),
        }
    }

    /// The stems of the generated files of the models it declares, likewise.
    pub fn file_stems(&self) -> Vec<String> {
        self.names
            .iter()
            .map(|(name, _)| crate::model::file_stem_of(name))
            .collect()
    }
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
            let models = parse_models(mac.tokens.clone());
            let names = crate::parse::declared_names(&mac.tokens)
                .into_iter()
                .map(|(name, span)| (name, span.start().line))
                .collect();
            self.found.push(FoundInvocation {
                line,
                models,
                names,
            });
        }
        syn::visit::visit_macro(self, mac);
    }
}
