//! The checks that the parser and [`crate::ModelBuilder`] share: on names, the names reserved
//! in model expressions, what a valid identifier is, and one declaration per name, each caller
//! reporting a problem in its own words (the parser with the span of the name); on the model,
//! the first-order state layout.

use crate::expr::Symbol;
use crate::model::Model;
use std::collections::BTreeMap;

/// Names with a fixed meaning in expressions.
pub(crate) const RESERVED: [&str; 8] = ["t", "pi", "sin", "cos", "tan", "exp", "ln", "sqrt"];

/// Whether `name` has a fixed meaning in expressions: time, pi or a function.
pub(crate) fn is_reserved(name: &str) -> bool {
    RESERVED.contains(&name)
}

/// Whether `name` is a Rust identifier, as a declared name must be: not a keyword, unless raw
/// (`r#type`).
pub(crate) fn is_identifier(name: &str) -> bool {
    syn::parse_str::<syn::Ident>(name).is_ok()
}

/// Why a name cannot be declared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum NameError<K> {
    /// It is one of [`RESERVED`].
    Reserved,
    /// It is declared already, as the kind given.
    Duplicate(K),
}

/// The names declared so far, each with the kind `K` of its declaration (the parser's "a
/// coordinate", "a parameter", …; the builder's `()`).
#[derive(Debug)]
pub(crate) struct Names<K> {
    declared: BTreeMap<String, K>,
}

impl<K> Default for Names<K> {
    fn default() -> Self {
        Names { declared: BTreeMap::new() }
    }
}

impl<K: Copy> Names<K> {
    /// Declares `name` as a `kind`, unless it is reserved or declared already: then it is not
    /// declared (a duplicate keeps its first kind).
    pub(crate) fn declare(&mut self, name: &str, kind: K) -> Result<(), NameError<K>> {
        if is_reserved(name) {
            Err(NameError::Reserved)
        } else if let Some(previous) = self.declared.get(name) {
            Err(NameError::Duplicate(*previous))
        } else {
            self.declared.insert(name.to_string(), kind);
            Ok(())
        }
    }
}

/// First-order coordinates in range; each speed replaces one rate; the layout holds each state
/// once. The builder runs it with its other checks on the formulation; the parser checks the
/// rest of the formulation with spans and runs only this.
pub(crate) fn check_layout(model: &Model, messages: &mut Vec<String>) {
    let formulation = &model.formulation;
    let count = model.coordinates.len();
    if let Some(index) = formulation.linear_in.iter().find(|&&index| index >= count) {
        messages.push(format!("a first-order coordinate refers to coordinate {index}, but the model has {count}"));
        return;
    }
    // The rates the speeds replace: every rate a speed depends on.
    let mut replaced = std::collections::BTreeSet::new();
    for speed in &formulation.speeds {
        for symbol in model.expand(&speed.value).symbols() {
            match symbol {
                Symbol::Rate(index) => {
                    replaced.insert(index);
                }
                Symbol::Coordinate(_) | Symbol::Parameter(_) | Symbol::Input(_) | Symbol::Time | Symbol::Pi => {}
                other => {
                    messages.push(format!("the speed `{}` cannot depend on `{}`", speed.name, model.symbol_name(other)))
                }
            }
        }
    }
    if !formulation.speeds.is_empty() && replaced.len() != formulation.speeds.len() {
        messages.push(format!(
            "{} speeds depend on {} coordinate rates; each speed must replace one rate",
            formulation.speeds.len(),
            replaced.len()
        ));
    }
    if formulation.state_layout.is_empty() {
        if !formulation.speeds.is_empty() {
            messages.push("a model with speeds must give its state layout".to_string());
        }
        return;
    }
    let mut expected: Vec<crate::StateEntry> = (0..count).map(crate::StateEntry::Coordinate).collect();
    expected.extend((0..count).filter(|index| !replaced.contains(index)).map(crate::StateEntry::Rate));
    expected.extend((0..formulation.speeds.len()).map(crate::StateEntry::Speed));
    let mut given = formulation.state_layout.clone();
    let in_range = given.iter().all(|entry| match *entry {
        crate::StateEntry::Coordinate(index) | crate::StateEntry::Rate(index) => index < count,
        crate::StateEntry::Speed(index) => index < formulation.speeds.len(),
    });
    if !in_range {
        messages.push("the state layout refers to a coordinate or speed the model does not have".to_string());
        return;
    }
    let names = |entries: &[crate::StateEntry]| {
        entries.iter().map(|&entry| model.state_entry_name(entry)).collect::<Vec<_>>().join(", ")
    };
    given.sort_by_key(|entry| format!("{entry:?}"));
    expected.sort_by_key(|entry| format!("{entry:?}"));
    if given != expected {
        messages.push(format!(
            "the state layout must hold each of ({}) once; it holds ({})",
            names(&expected),
            names(&formulation.state_layout)
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_is_declared_once_and_never_reserved() {
        let mut names = Names::default();
        assert_eq!(names.declare("x", "a coordinate"), Ok(()));
        assert_eq!(names.declare("x", "a parameter"), Err(NameError::Duplicate("a coordinate")));
        assert_eq!(names.declare("sin", "a parameter"), Err(NameError::Reserved));
        // A reserved name is never declared, so it is reported as reserved each time.
        assert_eq!(names.declare("sin", "a parameter"), Err(NameError::Reserved));
    }

    #[test]
    fn identifiers_are_rusts() {
        assert!(is_identifier("theta_1"));
        assert!(is_identifier("r#type"));
        for invalid in ["1x", "x y", "", "fn", "_"] {
            assert!(!is_identifier(invalid), "{invalid}");
        }
    }
}
