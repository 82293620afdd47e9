//! The checks on names that the parser and [`crate::ModelBuilder`] share: the names reserved in
//! model expressions, what a valid identifier is, and one declaration per name. Each caller
//! reports a problem in its own words (the parser with the span of the name).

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
        Names {
            declared: BTreeMap::new(),
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_is_declared_once_and_never_reserved() {
        let mut names = Names::default();
        assert_eq!(names.declare("x", "a coordinate"), Ok(()));
        assert_eq!(
            names.declare("x", "a parameter"),
            Err(NameError::Duplicate("a coordinate"))
        );
        assert_eq!(
            names.declare("sin", "a parameter"),
            Err(NameError::Reserved)
        );
        // A reserved name is never declared, so it is reported as reserved each time.
        assert_eq!(
            names.declare("sin", "a parameter"),
            Err(NameError::Reserved)
        );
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
