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
            names => names.iter().find(|(declared, _)| declared == name).map_or(self.line, |(_, line)| *line),
        }
    }

    /// The stems of the generated files of the models it declares, likewise.
    pub fn file_stems(&self) -> Vec<String> {
        self.names.iter().map(|(name, _)| crate::model::file_stem_of(name)).collect()
    }
}

/// Every invocation of this toolkit's `model!` in `text`, in source order; an error when the
/// file itself does not parse.
///
/// A macro named `model` is this toolkit's unless its path or the imports in scope say it is
/// another's: `lagrange_runtime::model!` (or `lagrange_derive::`, or an alias of either) and a
/// bare `model!` imported from them are read, while `orm::model!`, a bare `model!` imported from
/// another crate (or only glob-imported from others) and a local `macro_rules! model` are not.
/// A bare `model!` whose origin the file does not say (a `use super::*`, a `#[macro_use]`
/// crate) is read.
pub fn models_in_source(text: &str) -> syn::Result<Vec<FoundInvocation>> {
    let file = syn::parse_file(text)?;
    let mut finder = MacroFinder { found: Vec::new(), scopes: vec![Scope::of(&file.items, None)] };
    for item in &file.items {
        finder.visit_item(item);
    }
    Ok(finder.found)
}

/// The crates whose `model` is this toolkit's macro.
const TOOLKIT_CRATES: [&str; 2] = ["lagrange_runtime", "lagrange_derive"];

/// What one scope (a module, a block) says about the name `model` and its aliases.
#[derive(Clone, Debug, Default)]
struct Scope {
    /// Names imported from the toolkit's `model` (`model`, or an alias).
    ours: std::collections::BTreeSet<String>,
    /// Names imported from another crate's item of that name, or defined here as a macro.
    theirs: std::collections::BTreeSet<String>,
    /// Aliases of the toolkit's crates (`use lagrange_runtime as rt;`).
    crate_aliases: std::collections::BTreeSet<String>,
    /// Whether a glob import brings in the toolkit's names (`use lagrange_runtime::*`).
    toolkit_glob: bool,
    /// Whether a glob import of another path could bring in a `model` (`use orm::*`).
    foreign_glob: bool,
    /// Whether a glob import of this crate's own modules could (`use super::*`, `use crate::…::*`).
    local_glob: bool,
}

impl Scope {
    /// The scope of `items` (a module's, a block's), inside `parent` (whose names its blocks
    /// see; a module sees its parent's only through `use super::*`).
    fn of(items: &[syn::Item], parent: Option<&Scope>) -> Scope {
        let mut scope = parent.cloned().unwrap_or_default();
        for item in items {
            match item {
                syn::Item::Use(item) => scope.add_use(&mut Vec::new(), &item.tree),
                syn::Item::ExternCrate(item) => {
                    if let (true, Some((_, alias))) =
                        (TOOLKIT_CRATES.contains(&item.ident.to_string().as_str()), &item.rename)
                    {
                        scope.crate_aliases.insert(alias.to_string());
                    }
                }
                syn::Item::Macro(item) if item.mac.path.is_ident("macro_rules") => {
                    if let Some(ident) = &item.ident {
                        scope.theirs.insert(ident.to_string());
                    }
                }
                _ => {}
            }
        }
        scope
    }

    /// Whether the path's first segment names one of the toolkit's crates.
    fn is_toolkit_crate(&self, name: &str) -> bool {
        TOOLKIT_CRATES.contains(&name) || self.crate_aliases.contains(name)
    }

    fn add_use(&mut self, prefix: &mut Vec<String>, tree: &syn::UseTree) {
        match tree {
            syn::UseTree::Path(path) => {
                prefix.push(path.ident.to_string());
                self.add_use(prefix, &path.tree);
                prefix.pop();
            }
            syn::UseTree::Name(name) => self.add_name(prefix, &name.ident.to_string(), &name.ident.to_string()),
            syn::UseTree::Rename(rename) => {
                self.add_name(prefix, &rename.ident.to_string(), &rename.rename.to_string())
            }
            syn::UseTree::Glob(_) => match prefix.first().map(String::as_str) {
                Some(first) if self.is_toolkit_crate(first) && prefix.len() == 1 => self.toolkit_glob = true,
                Some("super" | "crate" | "self") => self.local_glob = true,
                Some(_) => self.foreign_glob = true,
                None => {}
            },
            syn::UseTree::Group(group) => group.items.iter().for_each(|item| self.add_use(prefix, item)),
        }
    }

    /// `use prefix::name as alias;`.
    fn add_name(&mut self, prefix: &[String], name: &str, alias: &str) {
        let toolkit = prefix.first().is_some_and(|first| self.is_toolkit_crate(first));
        if prefix.is_empty() {
            // `use lagrange_runtime as rt;` (or `use lagrange_runtime;`).
            if self.is_toolkit_crate(name) {
                self.crate_aliases.insert(alias.to_owned());
            }
        } else if name == "model" && toolkit && prefix.len() == 1 {
            self.theirs.remove(alias);
            self.ours.insert(alias.to_owned());
        } else if !matches!(prefix[0].as_str(), "super" | "crate" | "self") {
            // Another crate's item (or the toolkit's of another name) under this name.
            self.ours.remove(alias);
            self.theirs.insert(alias.to_owned());
        }
    }

    /// Whose macro `path!` is.
    fn resolves(&self, path: &syn::Path) -> Resolution {
        let segments: Vec<String> = path.segments.iter().map(|segment| segment.ident.to_string()).collect();
        let ours = |is: bool| {
            if is {
                Resolution::Ours
            } else {
                Resolution::Theirs
            }
        };
        match segments.as_slice() {
            [name] if self.ours.contains(name) => Resolution::Ours,
            [name] if self.theirs.contains(name) => Resolution::Theirs,
            [name] if name == "model" && (self.toolkit_glob || self.local_glob || !self.foreign_glob) => {
                Resolution::Ours
            }
            [name] if name == "model" => Resolution::Ambiguous,
            [_] => Resolution::Theirs,
            [first, .., last] if last == "model" => {
                ours(self.is_toolkit_crate(first) || matches!(first.as_str(), "crate" | "self" | "super"))
            }
            _ => Resolution::Theirs,
        }
    }
}

/// Whose macro an invocation is, as far as the file says.
enum Resolution {
    /// This toolkit's `model!`, by its path or an import (or of no origin the file says).
    Ours,
    /// Another crate's, or another macro altogether.
    Theirs,
    /// A bare `model!` that only another path's glob import could have brought in.
    Ambiguous,
}

struct MacroFinder {
    found: Vec<FoundInvocation>,
    /// The scopes around the current item, innermost last.
    scopes: Vec<Scope>,
}

impl<'ast> Visit<'ast> for MacroFinder {
    fn visit_item_mod(&mut self, module: &'ast syn::ItemMod) {
        let Some((_, items)) = &module.content else {
            return;
        };
        // A module sees its parent's names only through a glob import of it.
        let inherits = items.iter().any(|item| {
            matches!(item, syn::Item::Use(item) if matches!(&item.tree, syn::UseTree::Path(path) if path.ident == "super" && matches!(&*path.tree, syn::UseTree::Glob(_))))
        });
        let parent = inherits.then(|| self.scopes.last().cloned()).flatten();
        self.scopes.push(Scope::of(items, parent.as_ref()));
        syn::visit::visit_item_mod(self, module);
        self.scopes.pop();
    }

    fn visit_block(&mut self, block: &'ast syn::Block) {
        let items: Vec<syn::Item> = block
            .stmts
            .iter()
            .filter_map(|statement| match statement {
                syn::Stmt::Item(item) => Some(item.clone()),
                _ => None,
            })
            .collect();
        let scope = Scope::of(&items, self.scopes.last());
        self.scopes.push(scope);
        syn::visit::visit_block(self, block);
        self.scopes.pop();
    }

    fn visit_macro(&mut self, mac: &'ast syn::Macro) {
        let ours = match self.scopes.last().map(|scope| scope.resolves(&mac.path)) {
            Some(Resolution::Ours) => true,
            // Only another path's glob could have brought a bare `model` in: read it if it
            // declares a model (`pub struct Name`), so that nothing of ours is lost silently.
            Some(Resolution::Ambiguous) => !crate::parse::declared_names(&mac.tokens).is_empty(),
            Some(Resolution::Theirs) | None => false,
        };
        if ours {
            let line = mac.path.segments.first().map(|segment| segment.ident.span().start().line).unwrap_or(0);
            let models = parse_models(mac.tokens.clone());
            let names = crate::parse::declared_names(&mac.tokens)
                .into_iter()
                .map(|(name, span)| (name, span.start().line))
                .collect();
            self.found.push(FoundInvocation { line, models, names });
        }
        syn::visit::visit_macro(self, mac);
    }
}

#[cfg(test)]
mod tests {
    use super::models_in_source;

    /// The names of the models found in `text`.
    fn found(text: &str) -> Vec<String> {
        models_in_source(text)
            .unwrap()
            .into_iter()
            .flat_map(|invocation| invocation.names.into_iter().map(|(name, _)| name))
            .collect()
    }

    const MODEL: &str = "{ pub struct A; coordinates { x } kinetic = x.dot().powi(2); }";

    #[test]
    fn the_toolkits_model_is_read_by_path_and_import() {
        assert_eq!(found(&format!("lagrange_runtime::model! {MODEL}")), ["A"]);
        assert_eq!(found(&format!("::lagrange_runtime::model! {MODEL}")), ["A"]);
        assert_eq!(found(&format!("use lagrange_runtime::model; model! {MODEL}")), ["A"]);
        assert_eq!(found(&format!("use lagrange_runtime::{{model, nalgebra}}; model! {MODEL}")), ["A"]);
        assert_eq!(found(&format!("use lagrange_runtime::model as energies; energies! {MODEL}")), ["A"]);
        assert_eq!(found(&format!("use lagrange_runtime as rt; rt::model! {MODEL}")), ["A"]);
        assert_eq!(found(&format!("use lagrange_runtime::*; use orm::*; model! {MODEL}")), ["A"]);
        // Imports are order-independent within a module.
        assert_eq!(found(&format!("model! {MODEL} use lagrange_runtime::model;")), ["A"]);
        // Origin unknown to this file (a parent's import, a `#[macro_use]` crate): read.
        assert_eq!(found(&format!("use super::*; model! {MODEL}")), ["A"]);
        assert_eq!(found(&format!("model! {MODEL}")), ["A"]);
        assert_eq!(found(&format!("fn f() {{ use lagrange_runtime::model; model! {MODEL} }}")), ["A"]);
    }

    #[test]
    fn another_librarys_model_is_not_read() {
        assert!(found(r#"orm::model!(User, "users");"#).is_empty());
        assert!(found(r#"use orm::model; model!(User, "users");"#).is_empty());
        assert!(found(r#"use orm::model as table; table!(User, "users");"#).is_empty());
        assert!(found(r#"use orm::*; model!(User, "users");"#).is_empty());
        // Beside another path's glob, a bare `model!` that declares a model is still read.
        assert_eq!(found(&format!("use nalgebra::*; model! {MODEL}")), ["A"]);
        assert!(found(r#"macro_rules! model { ($($t:tt)*) => {}; } model!(User, "users");"#).is_empty());
        // A module's own import decides inside it, whatever its parent imports.
        let nested = format!("use lagrange_runtime::model; mod db {{ use orm::model; model!(User); }} model! {MODEL}");
        assert_eq!(found(&nested), ["A"]);
        let inner = format!("use orm::model; mod m {{ use lagrange_runtime::model; model! {MODEL} }} model!(User);");
        assert_eq!(found(&inner), ["A"]);
    }
}
