//! The house's shape: no module of a crate imports from another that imports it back, directly
//! or round a longer cycle, so that every crate reads in one order (the design's "no two modules
//! import each other"). A parent module and its children count as one unit, and test modules
//! are left out.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use syn::visit::Visit;

/// A module's path below its crate root (`["parse", "lower"]`; the root is empty).
type ModulePath = Vec<String>;

/// The modules of the crate whose root folder is `src`, each with its file: `a.rs` and
/// `a/mod.rs` are `a`, `a/b.rs` is `a::b`; the root (`lib.rs`, `main.rs`) is empty. Test modules
/// (`tests.rs`, `*_tests.rs`) and binaries (`bin/`) are left out.
fn modules(src: &Path) -> BTreeMap<ModulePath, PathBuf> {
    fn walk(directory: &Path, prefix: &[String], found: &mut BTreeMap<ModulePath, PathBuf>) {
        let Ok(entries) = std::fs::read_dir(directory) else {
            return;
        };
        for path in entries.filter_map(|entry| entry.ok().map(|entry| entry.path())) {
            let name = path.file_stem().and_then(|stem| stem.to_str()).unwrap_or_default().to_owned();
            if path.is_dir() {
                if name != "bin" && name != "snapshots" {
                    walk(&path, &[prefix, &[name]].concat(), found);
                }
            } else if path.extension().is_some_and(|extension| extension == "rs") {
                if name == "tests" || name.ends_with("_tests") {
                    continue;
                }
                let module = match name.as_str() {
                    "lib" | "main" if prefix.is_empty() => Vec::new(),
                    "mod" => prefix.to_vec(),
                    _ => [prefix, &[name]].concat(),
                };
                found.insert(module, path);
            }
        }
    }
    let mut found = BTreeMap::new();
    walk(src, &[], &mut found);
    found
}

/// The paths a module names through `crate::` or `super::`, resolved to paths below the crate
/// root, outside `#[cfg(test)]` items.
struct References<'a> {
    module: &'a [String],
    found: BTreeSet<ModulePath>,
}

impl References<'_> {
    fn record(&mut self, segments: &[String]) {
        let Some(first) = segments.first() else {
            return;
        };
        let resolved = match first.as_str() {
            "crate" => segments[1..].to_vec(),
            "super" | "self" => {
                let ups = segments.iter().take_while(|segment| *segment == "super").count();
                let kept = self.module.len().saturating_sub(ups);
                let rest = &segments[ups.max(usize::from(first == "self"))..];
                [&self.module[..kept], rest].concat()
            }
            _ => return,
        };
        self.found.insert(resolved);
    }

    fn use_tree(&mut self, prefix: &mut Vec<String>, tree: &syn::UseTree) {
        match tree {
            syn::UseTree::Path(path) => {
                prefix.push(path.ident.to_string());
                self.use_tree(prefix, &path.tree);
                prefix.pop();
            }
            syn::UseTree::Name(name) => self.record(&[prefix.as_slice(), &[name.ident.to_string()]].concat()),
            syn::UseTree::Rename(rename) => self.record(&[prefix.as_slice(), &[rename.ident.to_string()]].concat()),
            syn::UseTree::Glob(_) => self.record(prefix),
            syn::UseTree::Group(group) => group.items.iter().for_each(|item| self.use_tree(prefix, item)),
        }
    }
}

/// Whether the attributes hold `#[cfg(test)]`.
fn is_test(attributes: &[syn::Attribute]) -> bool {
    attributes.iter().any(|attribute| {
        attribute.path().is_ident("cfg") && attribute.parse_args::<syn::Ident>().is_ok_and(|ident| ident == "test")
    })
}

impl<'ast> Visit<'ast> for References<'_> {
    fn visit_path(&mut self, path: &'ast syn::Path) {
        let segments: Vec<String> = path.segments.iter().map(|segment| segment.ident.to_string()).collect();
        self.record(&segments);
        syn::visit::visit_path(self, path);
    }

    fn visit_item_use(&mut self, item: &'ast syn::ItemUse) {
        if !is_test(&item.attrs) {
            self.use_tree(&mut Vec::new(), &item.tree);
        }
    }

    fn visit_item_mod(&mut self, item: &'ast syn::ItemMod) {
        if !is_test(&item.attrs) {
            syn::visit::visit_item_mod(self, item);
        }
    }

    fn visit_item_fn(&mut self, item: &'ast syn::ItemFn) {
        if !is_test(&item.attrs) {
            syn::visit::visit_item_fn(self, item);
        }
    }

    fn visit_item_impl(&mut self, item: &'ast syn::ItemImpl) {
        if !is_test(&item.attrs) {
            syn::visit::visit_item_impl(self, item);
        }
    }
}

/// The module graph of the crate at `src`: an edge from each module to every other module it
/// names, by the longest module prefix of each path, leaving out a module's ancestors and
/// descendants (a parent and its children are one unit).
fn module_graph(src: &Path) -> BTreeMap<ModulePath, BTreeSet<ModulePath>> {
    let modules = modules(src);
    let mut graph = BTreeMap::new();
    for (module, file) in &modules {
        let text = std::fs::read_to_string(file).unwrap();
        let parsed = syn::parse_file(&text).unwrap_or_else(|error| panic!("{}: {error}", file.display()));
        let mut references = References { module, found: BTreeSet::new() };
        references.visit_file(&parsed);
        let targets = references
            .found
            .iter()
            .filter_map(|path| {
                (0..=path.len()).rev().map(|length| &path[..length]).find(|prefix| modules.contains_key(*prefix))
            })
            .filter(|target| !target.starts_with(module) && !module.starts_with(target))
            .map(|target| target.to_vec())
            .collect();
        graph.insert(module.clone(), targets);
    }
    graph
}

/// The strongly connected components of more than one module (Tarjan's algorithm): the cycles.
fn cycles(graph: &BTreeMap<ModulePath, BTreeSet<ModulePath>>) -> Vec<Vec<ModulePath>> {
    struct Search<'a> {
        graph: &'a BTreeMap<ModulePath, BTreeSet<ModulePath>>,
        index: BTreeMap<&'a ModulePath, usize>,
        low: BTreeMap<&'a ModulePath, usize>,
        stack: Vec<&'a ModulePath>,
        found: Vec<Vec<ModulePath>>,
    }
    impl<'a> Search<'a> {
        fn visit(&mut self, module: &'a ModulePath) {
            let next = self.index.len();
            self.index.insert(module, next);
            self.low.insert(module, next);
            self.stack.push(module);
            for target in self.graph.get(module).into_iter().flatten() {
                if !self.index.contains_key(target) {
                    self.visit(target);
                    let low = self.low[module].min(self.low[target]);
                    self.low.insert(module, low);
                } else if self.stack.contains(&target) {
                    let low = self.low[module].min(self.index[target]);
                    self.low.insert(module, low);
                }
            }
            if self.low[module] == self.index[module] {
                let mut component = Vec::new();
                while let Some(member) = self.stack.pop() {
                    component.push(member.clone());
                    if member == module {
                        break;
                    }
                }
                if component.len() > 1 {
                    component.sort();
                    self.found.push(component);
                }
            }
        }
    }
    let mut search =
        Search { graph, index: BTreeMap::new(), low: BTreeMap::new(), stack: Vec::new(), found: Vec::new() };
    for module in graph.keys() {
        if !search.index.contains_key(module) {
            search.visit(module);
        }
    }
    search.found
}

/// Every crate of the workspace: its library or binary's source folder.
fn crate_sources() -> Vec<PathBuf> {
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf();
    let mut sources: Vec<PathBuf> = std::fs::read_dir(workspace.join("crates"))
        .unwrap()
        .filter_map(|entry| entry.ok().map(|entry| entry.path().join("src")))
        .collect();
    for folder in ["derive/src", "models/src", "models/families/src", "papers/src", "xtask/src", "tests/it"] {
        sources.push(workspace.join(folder));
    }
    sources.retain(|source| source.is_dir());
    sources
}

#[test]
fn no_two_modules_of_a_crate_import_each_other() {
    let sources = crate_sources();
    assert!(sources.len() >= 10, "the workspace's crates are found: {sources:?}");
    let mut found = Vec::new();
    for source in &sources {
        for cycle in cycles(&module_graph(source)) {
            let names: Vec<String> = cycle
                .iter()
                .map(|module| if module.is_empty() { "crate".to_owned() } else { module.join("::") })
                .collect();
            found.push(format!("{}: {}", source.display(), names.join(" ↔ ")));
        }
    }
    assert!(found.is_empty(), "import cycles between modules:\n{}", found.join("\n"));
}

/// The check itself: two sibling modules that name each other are a cycle, a parent and its
/// child are not, and a test module is left out.
#[test]
fn the_cycle_check_sees_a_two_module_cycle() {
    let folder = std::env::temp_dir().join(format!("lagrange-house-{}", std::process::id()));
    let src = folder.join("src");
    std::fs::create_dir_all(src.join("parent")).unwrap();
    let write = |name: &str, text: &str| std::fs::write(src.join(name), text).unwrap();
    write("lib.rs", "mod a; mod b; mod parent; #[cfg(test)] mod tests;");
    write("a.rs", "use crate::b::B; pub struct A;");
    write("b.rs", "pub struct B(crate::a::A);");
    write("parent/mod.rs", "mod child; pub use child::C; pub struct P;");
    write("parent/child.rs", "pub struct C(super::P);");
    write("tests.rs", "use crate::a::A;");
    let found = cycles(&module_graph(&src));
    std::fs::remove_dir_all(&folder).unwrap();
    assert_eq!(found, [vec![vec!["a".to_owned()], vec!["b".to_owned()]]]);
}
