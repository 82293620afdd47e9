//! The model's own definitions (`let mu = m1 m2 / (m1 + m2);`) found again in derived
//! expressions, so that generated code and the printed equations use their names.
//!
//! The derivation expands definitions: kept opaque, `total_mass` would hide the cancellations
//! that give M its textbook form. Afterwards, a definition that survived (a parameter group, a
//! velocity inside the kinetic energy) is found as a sum whose terms, or a product whose
//! factors, include all of its own, and named there. Values are unchanged.

use lagrange_syntax::{Expr, Model, Symbol};

/// Definitions larger than this many nodes, expanded, are not looked for (a chain of
/// definitions can expand to exponentially many; so large a subexpression is shared by content
/// anyway).
const MAX_NAMED_DEFINITION_NODES: usize = 2_000;

/// At most this many definitions are looked for, the largest first: each is a pass over every
/// generated body, and a model has far fewer that survive the derivation.
const MAX_NAMED_DEFINITIONS: usize = 256;

/// A definition to name wherever a derived expression computes it.
#[derive(Clone)]
pub(crate) struct NamedDefinition {
    /// Its index in the model's definitions.
    pub(crate) index: usize,
    /// A name that is an identifier: `mu`, or `rho_0` for the component `rho[0]`.
    pub(crate) name: String,
    /// The canonical expanded value, in the form of the derived expressions.
    pub(crate) value: Expr,
    /// A vector's or matrix's component: named where an expression is exactly it, but not taken
    /// out of larger sums and products (a rotation's `cos θ sin φ` inside a longer product
    /// would cost shared pairs and read no better).
    pub(crate) component: bool,
}

/// The model's definitions worth naming: sums and products (a definition that is one symbol,
/// number, call or power reads as well spelled out), larger first (a definition inside a larger
/// one is then found inside it), model order among equals.
pub(crate) fn named_definitions(model: &Model) -> Vec<NamedDefinition> {
    let mut sizes = Vec::with_capacity(model.definitions.len());
    for definition in &model.definitions {
        let size = nodes(&definition.value, &sizes);
        sizes.push(size);
    }
    let mut values = Vec::new();
    for (index, (definition, size)) in model.definitions.iter().zip(sizes).enumerate() {
        if size > MAX_NAMED_DEFINITION_NODES {
            continue;
        }
        let Ok(value) =
            crate::cas::to_atom(&model.expand(&definition.value)).and_then(|atom| crate::cas::from_atom(&atom))
        else {
            continue;
        };
        if operands(&value)
            .is_some_and(|(_, items)| items.iter().filter(|item| **item != Expr::integer(-1)).count() >= 2)
        {
            let component = definition.name.contains('[');
            let name = identifier(&definition.name);
            values.push((nodes(&value, &[]), NamedDefinition { index, name, value, component }));
        }
    }
    // Among equal values the model's own name comes first: `let v = p.dot();` is named `v`,
    // not by the rate definition `p.dot()` it equals.
    values.sort_by_key(|(size, definition)| {
        (std::cmp::Reverse(*size), model.definitions[definition.index].name.ends_with(".dot()"))
    });
    values.into_iter().take(MAX_NAMED_DEFINITIONS).map(|(_, definition)| definition).collect()
}

/// A definition's name as an identifier: `mu`, `rho_0` for the component `rho[0]`, `p_0_dot`
/// for the rate `p[0].dot()`.
pub(crate) fn identifier(name: &str) -> String {
    name.replace(".dot()", "_dot").replace("][", "_").replace('[', "_").replace(']', "")
}

/// Nodes of an expression with its definitions expanded (`sizes` of the earlier ones), saturating.
fn nodes(expr: &Expr, sizes: &[usize]) -> usize {
    match expr {
        Expr::Symbol(Symbol::Definition(index)) => sizes.get(*index).copied().unwrap_or(1),
        Expr::Number(_) | Expr::Symbol(_) => 1,
        Expr::Add(items) | Expr::Mul(items) => {
            items.iter().fold(1usize, |total, item| total.saturating_add(nodes(item, sizes)))
        }
        Expr::Pow(base, exponent) => nodes(base, sizes).saturating_add(nodes(exponent, sizes)).saturating_add(1),
        // tan(a) is sin(a)/cos(a) in the CAS: two copies of its argument.
        Expr::Call(lagrange_syntax::Function::Tan, argument) => {
            nodes(argument, sizes).saturating_mul(2).saturating_add(3)
        }
        Expr::Call(_, argument) => nodes(argument, sizes).saturating_add(1),
    }
}

/// A sum's terms or a product's factors, and whether it is a product.
fn operands(expr: &Expr) -> Option<(bool, &[Expr])> {
    match expr {
        Expr::Add(items) => Some((false, items)),
        Expr::Mul(items) => Some((true, items)),
        _ => None,
    }
}

/// `expr` with the definitions written by name (`Symbol::Definition`) wherever it computes
/// them. A sum (product) that holds all of a definition's terms
/// (factors) holds the definition instead, in the place of the first of them.
pub(crate) fn folded(expr: &Expr, definitions: &[&NamedDefinition]) -> Expr {
    let expr = match expr {
        Expr::Add(items) => Expr::Add(items.iter().map(|item| folded(item, definitions)).collect()),
        Expr::Mul(items) => Expr::Mul(items.iter().map(|item| folded(item, definitions)).collect()),
        Expr::Pow(base, exponent) => {
            Expr::Pow(Box::new(folded(base, definitions)), Box::new(folded(exponent, definitions)))
        }
        Expr::Call(function, argument) => Expr::Call(*function, Box::new(folded(argument, definitions))),
        leaf => return leaf.clone(),
    };
    // The children are folded already, so a definition is compared with the folded form of
    // the larger definitions before it.
    let mut expr = expr;
    for &definition in definitions {
        if expr == definition.value {
            return Expr::Symbol(Symbol::Definition(definition.index));
        }
        if definition.component {
            continue;
        }
        let (Some((product, items)), Some((wanted_product, wanted))) = (operands(&expr), operands(&definition.value))
        else {
            continue;
        };
        if product != wanted_product || items.len() <= wanted.len() {
            continue;
        }
        let Some(kept) = with_operands_replaced(items, wanted, Expr::Symbol(Symbol::Definition(definition.index)))
        else {
            continue;
        };
        expr = if product { Expr::Mul(kept) } else { Expr::Add(kept) };
    }
    expr
}

/// `items` (a sum's terms or a product's factors) with `wanted` taken out, as a multiset, and
/// `replacement` in the place of the first of them; `None` unless `items` hold all of `wanted`.
/// Shared by the emitted DAG (over node ids) and the printed expressions.
pub(crate) fn with_operands_replaced<T: PartialEq + Clone>(
    items: &[T],
    wanted: &[T],
    replacement: T,
) -> Option<Vec<T>> {
    let mut taken = vec![false; items.len()];
    for operand in wanted {
        let at = (0..items.len()).find(|&at| !taken[at] && items[at] == *operand)?;
        taken[at] = true;
    }
    let first = taken.iter().position(|&taken| taken)?;
    let mut kept = Vec::with_capacity(items.len() - wanted.len() + 1);
    for (at, item) in items.iter().enumerate() {
        if at == first {
            kept.push(replacement.clone());
        }
        if !taken[at] {
            kept.push(item.clone());
        }
    }
    Some(kept)
}

/// The definitions an expression names, in model order.
pub(crate) fn used(expr: &Expr, found: &mut std::collections::BTreeSet<usize>) {
    match expr {
        Expr::Symbol(Symbol::Definition(index)) => {
            found.insert(*index);
        }
        Expr::Add(items) | Expr::Mul(items) => items.iter().for_each(|item| used(item, found)),
        Expr::Pow(base, exponent) => {
            used(base, found);
            used(exponent, found);
        }
        Expr::Call(_, argument) => used(argument, found),
        Expr::Number(_) | Expr::Symbol(_) => {}
    }
}

/// Folds the expressions a reader is shown and remembers which definitions they name, so that
/// the text can say what each one is.
pub(crate) struct Folder {
    definitions: Vec<NamedDefinition>,
    used: std::cell::RefCell<std::collections::BTreeSet<usize>>,
}

impl Folder {
    pub(crate) fn new(model: &Model) -> Folder {
        Folder { definitions: named_definitions(model), used: Default::default() }
    }

    /// A folder for equations derived over the definitions, whose shared quantities name the
    /// definitions already: nothing is looked for.
    pub(crate) fn for_equations(model: &Model, equations: &crate::Equations) -> Folder {
        if equations.shared.is_empty() {
            Folder::new(model)
        } else {
            Folder { definitions: Vec::new(), used: Default::default() }
        }
    }

    /// `expr` in its shortest Pythagorean form, with the definitions named.
    pub(crate) fn fold(&self, expr: &Expr) -> Expr {
        let readable = crate::cas::to_atom(expr)
            .and_then(|atom| crate::cas::from_atom(&crate::cas::algebra::readable(&atom)))
            .unwrap_or_else(|_| expr.clone());
        let all: Vec<&NamedDefinition> = self.definitions.iter().collect();
        let expr = folded(&readable, &all);
        used(&expr, &mut self.used.borrow_mut());
        expr
    }

    pub(crate) fn rows(&self, rows: &[Vec<Expr>]) -> Vec<Vec<Expr>> {
        rows.iter().map(|row| self.list(row)).collect()
    }

    pub(crate) fn list(&self, entries: &[Expr]) -> Vec<Expr> {
        entries.iter().map(|entry| self.fold(entry)).collect()
    }

    /// The definitions named so far and those their own values name, in model order, each
    /// with its value written through the others: `(index, value)`.
    pub(crate) fn named(&self) -> Vec<(usize, Expr)> {
        let mut done = std::collections::BTreeMap::new();
        loop {
            let pending: Vec<usize> =
                self.used.borrow().iter().copied().filter(|index| !done.contains_key(index)).collect();
            if pending.is_empty() {
                break;
            }
            for index in pending {
                let Some(definition) = self.definitions.iter().find(|definition| definition.index == index) else {
                    done.insert(index, Expr::Symbol(Symbol::Definition(index)));
                    continue;
                };
                // Written through the definitions before it (only they can be inside it).
                let earlier: Vec<&NamedDefinition> =
                    self.definitions.iter().filter(|other| other.index < index).collect();
                let value = folded(&definition.value, &earlier);
                used(&value, &mut self.used.borrow_mut());
                done.insert(index, value);
            }
        }
        done.into_iter().collect()
    }
}
