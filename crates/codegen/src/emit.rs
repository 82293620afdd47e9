//! Emission of a model's generated Rust file from its equations: common subexpressions shared
//! through a hash-consed DAG, the code built as tokens, parsed into a `syn::File` and formatted
//! by prettyplease, under a header with the fingerprint.
//!
//! The file is included into a user's module and must compile whatever else that module holds.
//! The struct, the only item placed there, names its derives and field type by full paths. Every
//! impl lives in a private child module, `__lagrange_<file stem>`, where none of the user's items
//! are in scope (only the prelude and the extern crates), so locals take the model's own names
//! without ever resolving to a user's `const`, `static` or unit struct. A local named like a
//! prelude variant (`Some`, `None`, `Ok`, `Err`), like one of the emitter's own locals or like
//! another local gets a `_` appended; a keyword becomes a raw identifier. Paths are fully
//! qualified in the child module too.

use crate::definitions::NamedDefinition;
use crate::{Equations, Linear, LinearAnalysis};
use lagrange_syntax::layout::{fingerprint_line, GENERATED_HEADER};
use lagrange_syntax::{fingerprint, Expr, Function, Model, Rational, StateEntry, Symbol};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::{BTreeMap, BTreeSet, HashMap};

/// Operation counts of the emitted code, before and after sharing common subexpressions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OperationCount {
    /// Arithmetic operations and function calls in the expression trees.
    pub before_cse: usize,
    /// The same, counting each shared subexpression once per function.
    pub after_cse: usize,
}

impl std::ops::AddAssign for OperationCount {
    fn add_assign(&mut self, other: OperationCount) {
        self.before_cse += other.before_cse;
        self.after_cse += other.after_cse;
    }
}

/// The generated file's text and its operation counts.
#[derive(Clone, Debug)]
pub struct Emitted {
    /// The whole file, header included.
    pub text: String,
    /// Operation counts over all emitted functions.
    pub operations: OperationCount,
    /// Operation counts of `mass_matrix_and_forcing` alone: `(M, f)`, what a right-hand side
    /// evaluates.
    pub mass_and_forcing: OperationCount,
}

type NodeId = usize;

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Node {
    Number(Rational),
    Symbol(Symbol),
    Add(Vec<NodeId>),
    Mul(Vec<NodeId>),
    Pow(NodeId, NodeId),
    Call(lagrange_syntax::Function, NodeId),
}

impl Node {
    fn children(&self) -> Vec<NodeId> {
        match self {
            Node::Number(_) | Node::Symbol(_) => Vec::new(),
            Node::Add(items) | Node::Mul(items) => items.clone(),
            Node::Pow(base, exponent) => vec![*base, *exponent],
            Node::Call(_, argument) => vec![*argument],
        }
    }
}

/// A hash-consed expression DAG: equal subexpressions get one id, and ids are topologically
/// ordered (children before parents).
#[derive(Default)]
struct Dag {
    nodes: Vec<Node>,
    ids: HashMap<Node, NodeId>,
}

impl Dag {
    fn intern(&mut self, node: Node) -> NodeId {
        if let Some(id) = self.ids.get(&node) {
            return *id;
        }
        self.nodes.push(node.clone());
        self.ids.insert(node, self.nodes.len() - 1);
        self.nodes.len() - 1
    }

    fn insert(&mut self, expr: &Expr) -> NodeId {
        let node = match expr {
            Expr::Number(value) => Node::Number(*value),
            Expr::Symbol(symbol) => Node::Symbol(*symbol),
            Expr::Add(terms) => Node::Add(terms.iter().map(|term| self.insert(term)).collect()),
            Expr::Mul(factors) => Node::Mul(factors.iter().map(|factor| self.insert(factor)).collect()),
            Expr::Pow(base, exponent) => Node::Pow(self.insert(base), self.insert(exponent)),
            Expr::Call(function, argument) => Node::Call(*function, self.insert(argument)),
        };
        self.intern(node)
    }

    fn children(&self, id: NodeId) -> Vec<NodeId> {
        self.nodes[id].children()
    }

    /// Operations of one node. A product's factor −1 is free: it makes the sum that holds the
    /// product subtract it (`a − b` is one operation, as peers count it).
    fn own_operations(&self, id: NodeId) -> usize {
        match &self.nodes[id] {
            Node::Number(_) | Node::Symbol(_) => 0,
            Node::Add(items) => items.len().saturating_sub(1),
            Node::Mul(items) => items.iter().filter(|&&item| self.nodes[item] != Node::Number(Rational::integer(-1))).count().saturating_sub(1),
            Node::Pow(..) | Node::Call(..) => 1,
        }
    }
}

/// Rounds of [`Dag::with_common_pairs`] at most (each makes the pairs of one count).
const MAX_PAIR_ROUNDS: usize = 4096;

/// Sums and products with more operands than this are left out of pair counting (their pairs
/// grow quadratically; the sums and products that share pairs are short).
const MAX_PAIRED_OPERANDS: usize = 64;

impl Dag {
    /// Common-pair elimination: a pair of operands that occurs together in several sums (or
    /// several products) becomes a node of its own, shared by all of them, most frequent pairs
    /// first, one count per round, until no pair occurs twice. Hash-consing shares only equal
    /// subexpressions; this shares parts of them, so the chain's mass sums `m_j + … + m_n`
    /// become suffix sums and its `μ_j l_i l_j` one product used by M and f. Returns the new DAG
    /// (rebuilt, so ids stay topological) and the outputs' ids in it.
    fn with_common_pairs(self, outputs: &[NodeId]) -> (Dag, Vec<NodeId>) {
        let mut nodes = self.nodes;
        for _round in 0..MAX_PAIR_ROUNDS {
            let reachable = reachable_from(&nodes, outputs);
            // (is a product, first, second) → how many nodes hold both; and each operand's nodes.
            let mut counts: HashMap<(bool, NodeId, NodeId), usize> = HashMap::new();
            let mut holders: HashMap<(bool, NodeId), Vec<NodeId>> = HashMap::new();
            for id in (0..nodes.len()).filter(|&id| reachable[id]) {
                let (product, items) = match &nodes[id] {
                    Node::Add(items) => (false, items),
                    Node::Mul(items) => (true, items),
                    _ => continue,
                };
                // A two-operand node counts as a holder of its pair (and then stands for it).
                if items.len() < 2 || items.len() > MAX_PAIRED_OPERANDS {
                    continue;
                }
                // A product's −1 is not paired: in a sum it is a subtraction, which costs
                // nothing, and `a - l1 * b` reads better than `a + minus_l1 * b`.
                let distinct: BTreeSet<NodeId> =
                    items.iter().copied().filter(|&item| !(product && nodes[item] == Node::Number(Rational::integer(-1)))).collect();
                let distinct: Vec<NodeId> = distinct.into_iter().collect();
                for (position, &first) in distinct.iter().enumerate() {
                    holders.entry((product, first)).or_default().push(id);
                    for &second in &distinct[position + 1..] {
                        *counts.entry((product, first, second)).or_default() += 1;
                    }
                }
            }
            // Only the most frequent pairs in a round: a pair made now changes the counts of the
            // pairs it takes part in (the chain's `(m11 + m12) + m10` is counted next round).
            let best = counts.values().copied().max().unwrap_or(0);
            if best < 2 {
                break;
            }
            let mut candidates: Vec<(bool, NodeId, NodeId)> = counts.into_iter().filter(|(_, count)| *count == best).map(|(pair, _)| pair).collect();
            candidates.sort();
            let mut changed = false;
            for (product, first, second) in candidates {
                let Some(first_holders) = holders.get(&(product, first)) else { continue };
                // Verified again: earlier pairs of this round may have taken an operand away.
                let holding: Vec<NodeId> = first_holders
                    .iter()
                    .copied()
                    .filter(|&id| match &nodes[id] {
                        Node::Add(items) | Node::Mul(items) => items.contains(&first) && items.contains(&second),
                        _ => false,
                    })
                    .collect();
                if holding.len() < 2 {
                    continue;
                }
                let (exact, larger): (Vec<NodeId>, Vec<NodeId>) =
                    holding.into_iter().partition(|&id| matches!(&nodes[id], Node::Add(items) | Node::Mul(items) if items.len() == 2));
                if larger.is_empty() {
                    continue;
                }
                // The pair is the existing two-operand node where there is one.
                let pair = match exact.first() {
                    Some(&existing) => existing,
                    None => {
                        nodes.push(if product { Node::Mul(vec![first, second]) } else { Node::Add(vec![first, second]) });
                        nodes.len() - 1
                    }
                };
                for id in larger {
                    if let Node::Add(items) | Node::Mul(items) = &mut nodes[id] {
                        let at = items.iter().position(|&item| item == first || item == second).unwrap_or(0);
                        let other = if items[at] == first { second } else { first };
                        items[at] = pair;
                        if let Some(other_at) = items.iter().position(|&item| item == other) {
                            items.remove(other_at);
                        }
                    }
                }
                changed = true;
            }
            if !changed {
                break;
            }
        }
        let (dag, ids, _) = rebuild(&nodes, outputs);
        (dag, ids)
    }

    /// The model's definitions found in the outputs: a sum (product) whose terms (factors)
    /// include all of a definition's becomes the definition plus (times) the rest, so that
    /// the definition is computed once, under its own name (`total_mass = m_b + 2 m_rod`, and
    /// `mu = m1 m2 / (m1 + m2)` in `mu l l_dot`). Values and the outputs' ids are unchanged;
    /// ids are no longer topological. Returns the DAG and the name of each definition node
    /// the outputs reach.
    fn with_definitions(mut self, outputs: &[NodeId], definitions: &[NamedDefinition]) -> (Dag, HashMap<NodeId, String>) {
        fn operands(node: &Node) -> Option<(bool, &[NodeId])> {
            match node {
                Node::Add(items) => Some((false, items)),
                Node::Mul(items) => Some((true, items)),
                _ => None,
            }
        }
        let mut named: Vec<(NodeId, &str)> = Vec::new();
        for NamedDefinition { name, value, component, .. } in definitions {
            let definition = self.insert(value);
            if *component {
                named.push((definition, name));
                continue;
            }
            let Some((product, wanted)) = operands(&self.nodes[definition]) else { continue };
            let wanted: Vec<NodeId> = wanted.to_vec();
            let reachable = reachable_from(&self.nodes, outputs);
            for id in (0..self.nodes.len()).filter(|&id| reachable[id] && id != definition) {
                let Some((kind, items)) = operands(&self.nodes[id]) else { continue };
                if kind != product || items.len() <= wanted.len() {
                    continue;
                }
                let Some(kept) = crate::definitions::with_operands_replaced(items, &wanted, definition) else { continue };
                self.nodes[id] = if product { Node::Mul(kept) } else { Node::Add(kept) };
            }
            named.push((definition, name));
        }
        // No rebuild here: the node order stays that of the outputs' expressions, so a model
        // none of whose definitions is found gets the same pairs as before (ties go by id).
        let reachable = reachable_from(&self.nodes, outputs);
        let mut names = HashMap::new();
        for (id, name) in named {
            if reachable[id] {
                names.entry(id).or_insert_with(|| name.to_string());
            }
        }
        (self, names)
    }

    /// Sines and cosines of `±a ± b` (two angles) written through the sines and cosines of
    /// `a` and `b`, when that takes fewer transcendental calls than it saves (an n-link chain
    /// has n(n − 1) of them over n angles): `cos(a − b) = cos a cos b + sin a sin b`, three
    /// multiplications and additions instead of a call. Returns the new DAG, the outputs' ids
    /// and, for each rewritten node, the call it stands for (its temporary keeps that name).
    fn with_angle_sums_expanded(self, outputs: &[NodeId]) -> (Dag, Vec<NodeId>, HashMap<NodeId, NodeId>) {
        let reachable = reachable_from(&self.nodes, outputs);
        let signed_symbol = |id: NodeId| -> Option<(bool, NodeId)> {
            match &self.nodes[id] {
                Node::Symbol(_) => Some((false, id)),
                Node::Mul(factors) if factors.len() == 2 => match (&self.nodes[factors[0]], &self.nodes[factors[1]]) {
                    (Node::Number(value), Node::Symbol(_)) if *value == Rational::integer(-1) => Some((true, factors[1])),
                    (Node::Symbol(_), Node::Number(value)) if *value == Rational::integer(-1) => Some((true, factors[0])),
                    _ => None,
                },
                _ => None,
            }
        };
        // (call, function, (negated, angle) twice) for every reachable sine or cosine of two angles.
        let mut sums = Vec::new();
        for id in (0..self.nodes.len()).filter(|&id| reachable[id]) {
            let Node::Call(function, argument) = &self.nodes[id] else { continue };
            if !matches!(function, Function::Sin | Function::Cos) {
                continue;
            }
            let Node::Add(terms) = &self.nodes[*argument] else { continue };
            if let [first, second] = terms[..] {
                if let (Some(a), Some(b)) = (signed_symbol(first), signed_symbol(second)) {
                    sums.push((id, *function, a, b));
                }
            }
        }
        let angles: BTreeSet<NodeId> = sums.iter().flat_map(|(_, _, (_, a), (_, b))| [*a, *b]).collect();
        let present = |function: Function, angle: NodeId| self.ids.get(&Node::Call(function, angle)).is_some_and(|id| reachable[*id]);
        let new_calls =
            angles.iter().map(|&angle| [Function::Sin, Function::Cos].into_iter().filter(|&function| !present(function, angle)).count()).sum::<usize>();
        let mut dag = self;
        if new_calls >= sums.len() {
            let (dag, ids, _) = rebuild(&dag.nodes, outputs);
            return (dag, ids, HashMap::new());
        }
        let minus_one = dag.intern(Node::Number(Rational::integer(-1)));
        let mut replacement: HashMap<NodeId, NodeId> = HashMap::new();
        for (call, function, (negate_a, a), (negate_b, b)) in sums {
            let (sin_a, cos_a) = (dag.intern(Node::Call(Function::Sin, a)), dag.intern(Node::Call(Function::Cos, a)));
            let (sin_b, cos_b) = (dag.intern(Node::Call(Function::Sin, b)), dag.intern(Node::Call(Function::Cos, b)));
            let mut product = |negative: bool, factors: [NodeId; 2]| -> NodeId {
                let mut items = Vec::with_capacity(3);
                if negative {
                    items.push(minus_one);
                }
                items.extend(factors);
                dag.intern(Node::Mul(items))
            };
            // cos(±a ± b) = cos a cos b ∓∓ sin a sin b; sin(±a ± b) = ±sin a cos b ± cos a sin b.
            let terms = match function {
                Function::Cos => [product(false, [cos_a, cos_b]), product(negate_a == negate_b, [sin_a, sin_b])],
                _ => [product(negate_a, [sin_a, cos_b]), product(negate_b, [cos_a, sin_b])],
            };
            replacement.insert(call, dag.intern(Node::Add(terms.to_vec())));
        }
        let swap = |id: &mut NodeId| {
            if let Some(new) = replacement.get(id) {
                *id = *new;
            }
        };
        for node in dag.nodes.iter_mut() {
            match node {
                Node::Add(items) | Node::Mul(items) => items.iter_mut().for_each(swap),
                Node::Pow(base, exponent) => {
                    swap(base);
                    swap(exponent);
                }
                Node::Call(_, argument) => swap(argument),
                Node::Number(_) | Node::Symbol(_) => {}
            }
        }
        let mut outputs = outputs.to_vec();
        outputs.iter_mut().for_each(swap);
        // The calls themselves are kept (unreachable) so that their names can be spelled; the
        // rebuild below keeps what the outputs reach, plus the calls, as extra roots.
        let calls: Vec<NodeId> = replacement.keys().copied().collect();
        let roots: Vec<NodeId> = outputs.iter().copied().chain(calls.iter().copied()).collect();
        let (dag, ids, map) = rebuild(&dag.nodes, &roots);
        let aliases = calls.iter().filter_map(|call| Some((map[replacement[call]]?, map[*call]?))).collect();
        (dag, ids[..outputs.len()].to_vec(), aliases)
    }
}

/// Which nodes the outputs reach (ids need not be topological).
fn reachable_from(nodes: &[Node], outputs: &[NodeId]) -> Vec<bool> {
    let mut reachable = vec![false; nodes.len()];
    let mut stack: Vec<NodeId> = outputs.to_vec();
    while let Some(id) = stack.pop() {
        if std::mem::replace(&mut reachable[id], true) {
            continue;
        }
        stack.extend(nodes[id].children());
    }
    reachable
}

/// A hash-consed, topologically ordered DAG of what `outputs` reach in `nodes`, built by an
/// explicit post-order walk (expressions can be deeper than the stack allows recursion).
fn rebuild(nodes: &[Node], outputs: &[NodeId]) -> (Dag, Vec<NodeId>, Vec<Option<NodeId>>) {
    let mut dag = Dag::default();
    let mut new_id: Vec<Option<NodeId>> = vec![None; nodes.len()];
    for &output in outputs {
        let mut stack: Vec<(NodeId, bool)> = vec![(output, false)];
        while let Some((id, expanded)) = stack.pop() {
            if new_id[id].is_some() {
                continue;
            }
            if !expanded {
                stack.push((id, true));
                stack.extend(nodes[id].children().into_iter().filter(|&child| new_id[child].is_none()).map(|child| (child, false)));
                continue;
            }
            let map = |child: &NodeId| new_id[*child].unwrap_or_default();
            let node = match &nodes[id] {
                Node::Add(items) => Node::Add(items.iter().map(map).collect()),
                Node::Mul(items) => Node::Mul(items.iter().map(map).collect()),
                Node::Pow(base, exponent) => Node::Pow(map(base), map(exponent)),
                Node::Call(function, argument) => Node::Call(*function, map(argument)),
                leaf => leaf.clone(),
            };
            new_id[id] = Some(dag.intern(node));
        }
    }
    let ids = outputs.iter().map(|output| new_id[*output].unwrap_or_default()).collect();
    (dag, ids, new_id)
}

pub(crate) fn tree_operations(expr: &Expr) -> usize {
    match expr {
        Expr::Number(_) | Expr::Symbol(_) => 0,
        Expr::Add(items) => items.len().saturating_sub(1) + items.iter().map(tree_operations).sum::<usize>(),
        // As in `own_operations`, a factor −1 is free.
        Expr::Mul(items) => {
            let minus_one = Expr::Number(Rational::integer(-1));
            items.iter().filter(|item| **item != minus_one).count().saturating_sub(1) + items.iter().map(tree_operations).sum::<usize>()
        }
        Expr::Pow(base, exponent) => 1 + tree_operations(base) + tree_operations(exponent),
        Expr::Call(_, argument) => 1 + tree_operations(argument),
    }
}

/// The Rust identifier of a name. A model's name may arrive as `r#type`; a keyword of any
/// edition (`gen` included) becomes raw. Text that cannot be an identifier at all (only in a
/// model built by hand) keeps its ASCII letters and digits, the rest replaced by `_`.
fn ident(name: &str) -> Ident {
    let name = name.strip_prefix("r#").unwrap_or(name);
    let parses = |text: &str| syn::parse_str::<Ident>(text).is_ok_and(|parsed| parsed == text);
    if name != "gen" && parses(name) {
        Ident::new(name, Span::call_site())
    } else if parses(&format!("r#{name}")) {
        Ident::new_raw(name, Span::call_site())
    } else {
        let cleaned: String = name.chars().map(|character| if character.is_ascii_alphanumeric() { character } else { '_' }).collect();
        Ident::new(&format!("_{cleaned}_"), Span::call_site())
    }
}

/// An unsuffixed integer literal: an index or a size.
fn index(value: usize) -> Literal {
    Literal::usize_unsuffixed(value)
}

/// `vector[at]`.
fn element(vector: &str, at: usize) -> TokenStream {
    let (vector, at) = (format_ident!("{}", vector), index(at));
    quote!(#vector[#at])
}

/// `SVector<f64, size>`.
fn vector(size: usize) -> TokenStream {
    let size = index(size);
    quote!(::lagrange_runtime::nalgebra::SVector<f64, #size>)
}

/// `SMatrix<f64, rows, columns>`.
fn matrix(rows: usize, columns: usize) -> TokenStream {
    let (rows, columns) = (index(rows), index(columns));
    quote!(::lagrange_runtime::nalgebra::SMatrix<f64, #rows, #columns>)
}

/// A doc comment, one `///` line per line of `text`.
fn docs(text: &str) -> TokenStream {
    let lines = text.lines().map(|line| format!(" {line}"));
    quote!(#(#[doc = #lines])*)
}

/// The emitter's own locals and arguments, and the prelude's variants (a `let` of one of those
/// would be a pattern): no local of a model's symbol is named like them.
const TAKEN: &str = "t q q_dot u mass_matrix forcing mass damping stiffness input cosine sine mass_zeroth mass_first forcing_zeroth \
    forcing_first speed_matrix speed_offset speed_rates speeds replaced q_ddot y y_dot tmp this Some None Ok Err \
    constraint_residuals constraint_matrix constraint_bias constraint_acceleration forcing_by_coordinates forcing_by_rates \
    forcing_by_inputs velocity_by_coordinates acceleration_by_coordinates acceleration_by_rates";

fn is_temporary_name(name: &str) -> bool {
    ["tmp", "part", "constraint_hessian"]
        .iter()
        .any(|prefix| name.strip_prefix(prefix).is_some_and(|digits| !digits.is_empty() && digits.chars().all(|c| c.is_ascii_digit())))
}

/// The identifiers of the generated functions: the type, the struct's fields, and a local for
/// each of the model's symbols, unique among themselves and against the functions' own names.
#[derive(Clone)]
struct Names {
    /// The type as the child module names it, `super::Name`.
    ty: TokenStream,
    /// The state and input sizes, for split bodies' part functions.
    coordinates: usize,
    inputs: usize,
    symbols: BTreeMap<Symbol, Ident>,
    fields: Vec<Ident>,
    /// Every local's name, without `r#`.
    taken: BTreeSet<String>,
    /// The model's definitions that a generated body may contain, named as the model names
    /// them, larger values first.
    definitions: Vec<NamedDefinition>,
}

impl Names {
    fn new(model: &Model) -> Names {
        let name = ident(&model.name);
        let mut names = Names {
            ty: quote!(super::#name),
            coordinates: model.coordinates.len(),
            inputs: model.inputs.len(),
            symbols: BTreeMap::new(),
            fields: model.parameters.iter().map(|parameter| ident(&parameter.name)).collect(),
            taken: TAKEN.split_whitespace().map(String::from).collect(),
            definitions: crate::definitions::named_definitions(model),
        };
        for (index, coordinate) in model.coordinates.iter().enumerate() {
            names.declare(Symbol::Coordinate(index), &coordinate.name);
        }
        for (index, parameter) in model.parameters.iter().enumerate() {
            names.declare(Symbol::Parameter(index), &parameter.name);
        }
        for (index, input) in model.inputs.iter().enumerate() {
            names.declare(Symbol::Input(index), &input.name);
        }
        for (index, coordinate) in model.coordinates.iter().enumerate() {
            let name = coordinate.name.strip_prefix("r#").unwrap_or(&coordinate.name);
            names.declare(Symbol::Rate(index), &format!("{name}_dot"));
        }
        // With an independent variable ν, the generated functions' time argument is ν.
        for time in [Symbol::Time, Symbol::Independent] {
            names.symbols.insert(time, format_ident!("t"));
        }
        names
    }

    /// Gives `symbol` a local named `wanted`, with `_` appended until it is free.
    fn declare(&mut self, symbol: Symbol, wanted: &str) {
        let mut name = wanted.strip_prefix("r#").unwrap_or(wanted).to_string();
        loop {
            let local = ident(&name);
            let text = local.to_string();
            let text = text.strip_prefix("r#").unwrap_or(&text);
            if !self.taken.contains(text) && !is_temporary_name(text) {
                self.taken.insert(text.to_string());
                self.symbols.insert(symbol, local);
                return;
            }
            name.push('_');
        }
    }

    /// A symbol's value: its local, or π.
    fn symbol(&self, symbol: Symbol) -> Code {
        match (symbol, self.symbols.get(&symbol)) {
            (Symbol::Pi, _) => Code::atom(quote!(::core::f64::consts::PI)),
            (_, Some(local)) => Code::atom(quote!(#local)),
            // Definitions, coefficients and matrix entries are expanded before emission; were one
            // left, the file says so where it is compiled.
            (other, None) => {
                let message = format!("lagrange: {other:?} has no value in generated code");
                Code::atom(quote!(::core::compile_error!(#message)))
            }
        }
    }
}

/// How tightly an emitted expression binds, loosest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum,
    Product,
    Negation,
    /// A method call or an index.
    Postfix,
    /// A name, a literal, a path, parentheses.
    Atom,
}

/// An emitted expression, with what a context needs to know to parenthesise it.
#[derive(Clone)]
struct Code {
    tokens: TokenStream,
    prec: Prec,
    /// It begins with a number: `2f64`, `2f64.sqrt()`, `-2f64`.
    literal: bool,
}

impl Code {
    fn atom(tokens: TokenStream) -> Code {
        Code { tokens, prec: Prec::Atom, literal: false }
    }

    fn parenthesized(self) -> Code {
        let tokens = self.tokens;
        Code::atom(quote!((#tokens)))
    }

    /// As an operand that must bind at least as tightly as `at_least`, parenthesised otherwise.
    /// A negation stands bare only at the start of a chain (`-x * y`, `-x + y`), and a negative
    /// number nowhere.
    fn operand(self, at_least: Prec, leading: bool) -> Code {
        let bare = match self.prec {
            Prec::Negation => leading && !self.literal,
            prec => prec >= at_least,
        };
        if bare {
            self
        } else {
            self.parenthesized()
        }
    }
}

/// The magnitude of a number as a typed literal: `0.5f64`.
fn literal(value: Rational) -> Code {
    // Always finite (|numerator| < 2^127); `min` keeps `f64_suffixed` from ever asserting.
    let magnitude = Literal::f64_suffixed(value.to_f64().abs().min(f64::MAX));
    Code { tokens: quote!(#magnitude), prec: Prec::Atom, literal: true }
}

/// A number: `0.5f64`, `-0.5f64`.
fn number(value: Rational) -> Code {
    if value.numerator() < 0 {
        negate(literal(value))
    } else {
        literal(value)
    }
}

/// `-code`. A method call on a number is parenthesised first (`-(2f64.sqrt())`), so that it
/// never reads as a call on a negative number.
fn negate(code: Code) -> Code {
    let operand = if code.prec == Prec::Postfix && code.literal { code.parenthesized() } else { code.operand(Prec::Postfix, false) };
    let tokens = operand.tokens;
    Code { tokens: quote!(-#tokens), prec: Prec::Negation, literal: operand.literal }
}

/// `receiver.name(argument)`.
fn method(receiver: Code, name: &str, argument: Option<TokenStream>) -> Code {
    let receiver = receiver.operand(Prec::Postfix, false);
    let (tokens, name) = (receiver.tokens, Ident::new(name, Span::call_site()));
    Code { tokens: quote!(#tokens.#name(#argument)), prec: Prec::Postfix, literal: receiver.literal }
}

/// `first op operand op operand …` at `prec` (a sum or a product), evaluated left to right.
fn chain(prec: Prec, first: Code, rest: impl IntoIterator<Item = (TokenStream, Code)>) -> Code {
    let mut rest = rest.into_iter().peekable();
    if rest.peek().is_none() {
        return first;
    }
    let right = if prec == Prec::Sum { Prec::Product } else { Prec::Postfix };
    let first = first.operand(prec, true);
    let mut tokens = first.tokens;
    for (operator, operand) in rest {
        tokens.extend(operator);
        tokens.extend(operand.operand(right, false).tokens);
    }
    Code { tokens, prec, literal: first.literal }
}

/// `±n₁ * n₂ * … / d₁ / d₂ …`. The sign goes on the first factor (`-x * y`) unless that begins
/// with a number (`-(2f64 * x)`).
fn product(negative: bool, numerator: Vec<Code>, denominator: Vec<Code>) -> Code {
    let mut factors = numerator.into_iter();
    let first = factors.next().unwrap_or_else(|| number(Rational::ONE));
    let sign_on_first = negative && (!first.literal || (factors.len() == 0 && denominator.is_empty()));
    let first = if sign_on_first { negate(first) } else { first };
    let rest = factors.map(|factor| (quote!(*), factor)).chain(denominator.into_iter().map(|divisor| (quote!(/), divisor)));
    let code = chain(Prec::Product, first, rest);
    if negative && !sign_on_first {
        negate(code)
    } else {
        code
    }
}

/// One generated function body: the outputs' expressions, sharing temporaries.
struct Body<'a> {
    dag: Dag,
    names: &'a Names,
    outputs: Vec<NodeId>,
    before_cse: usize,
    /// Nodes that stand for another (unreachable) one, whose name they take: a sine of a
    /// difference computed through products.
    aliases: HashMap<NodeId, NodeId>,
    /// Nodes that compute one of the model's definitions, and its name.
    definitions: HashMap<NodeId, String>,
}

/// The longest spelled-out name of a temporary; longer ones are named by their content hash.
const MAX_SPELLED: usize = 28;

/// Bodies with more shared temporaries than this are split into part functions.
const SPLIT_ABOVE: usize = 300;

/// Temporaries per part function of a split body.
const PART_SIZE: usize = 200;

impl<'a> Body<'a> {
    fn new(names: &'a Names, outputs: &[&Expr]) -> Body<'a> {
        let mut dag = Dag::default();
        let ids: Vec<NodeId> = outputs.iter().map(|expr| dag.insert(expr)).collect();
        let (dag, definitions) = dag.with_definitions(&ids, &names.definitions);
        // The definitions' nodes ride along as extra outputs, so that their new ids are known.
        let (named, definitions): (Vec<NodeId>, Vec<String>) = definitions.into_iter().collect::<BTreeMap<_, _>>().into_iter().unzip();
        let roots: Vec<NodeId> = ids.iter().chain(&named).copied().collect();
        let (dag, roots) = dag.with_common_pairs(&roots);
        let (dag, roots, aliases) = dag.with_angle_sums_expanded(&roots);
        let (ids, named) = roots.split_at(ids.len());
        let definitions = named.iter().copied().zip(definitions).collect();
        Body { dag, names, outputs: ids.to_vec(), before_cse: outputs.iter().map(|expr| tree_operations(expr)).sum(), aliases, definitions }
    }

    /// The statements (`let` bindings of inputs and temporaries) and one expression per output.
    fn render(&self, operations: &mut OperationCount) -> (Vec<TokenStream>, Vec<Code>) {
        // Reachable nodes and their parent counts.
        let mut uses = vec![0usize; self.dag.nodes.len()];
        let mut reachable = vec![false; self.dag.nodes.len()];
        let mut stack: Vec<NodeId> = self.outputs.clone();
        for output in &self.outputs {
            uses[*output] += 1;
        }
        while let Some(id) = stack.pop() {
            if reachable[id] {
                continue;
            }
            reachable[id] = true;
            for child in self.dag.children(id) {
                uses[child] += 1;
                stack.push(child);
            }
        }
        let mut symbols_used = BTreeSet::new();
        for (id, node) in self.dag.nodes.iter().enumerate() {
            if let (true, Node::Symbol(symbol)) = (reachable[id], node) {
                symbols_used.insert(*symbol);
            }
        }
        let bindings = |receiver: &TokenStream| -> Vec<TokenStream> {
            let bind = |symbol: &Symbol| {
                let local = self.names.symbols.get(symbol)?;
                let source = match *symbol {
                    Symbol::Coordinate(at) => element("q", at),
                    Symbol::Rate(at) => element("q_dot", at),
                    Symbol::Parameter(at) => {
                        let field = self.names.fields.get(at)?;
                        quote!(#receiver.#field)
                    }
                    Symbol::Input(at) => element("u", at),
                    _ => return None,
                };
                Some(quote!(let #local = #source;))
            };
            symbols_used.iter().filter_map(bind).collect()
        };
        // A definition has a local even where it is used once: the reader looks for its name.
        let shared: Vec<bool> = (0..self.dag.nodes.len())
            .map(|id| reachable[id] && (uses[id] > 1 || self.definitions.contains_key(&id)) && !matches!(self.dag.nodes[id], Node::Number(_) | Node::Symbol(_)))
            .collect();
        let shared_count = shared.iter().filter(|&&shared| shared).count();
        // A very large body is split into part functions over one array of temporaries, so that
        // rustc and LLVM never see one giant function (compile time grows much faster than size).
        let split = shared_count > SPLIT_ABOVE
            && symbols_used.iter().all(|symbol| {
                matches!(
                    symbol,
                    Symbol::Coordinate(_) | Symbol::Rate(_) | Symbol::Parameter(_) | Symbol::Input(_) | Symbol::Time | Symbol::Independent | Symbol::Pi
                )
            });
        let mut statements = bindings(&quote!(self));
        let hashes = self.content_hashes();
        let mut used_names: BTreeSet<String> = self.names.taken.clone();
        let mut parts: Vec<Vec<TokenStream>> = Vec::new();
        // Unreachable nodes keep an empty placeholder; no reachable node refers to one.
        let mut rendered: Vec<Code> = Vec::with_capacity(self.dag.nodes.len());
        let mut temporaries = 0;
        let mut after_cse = 0;
        for id in 0..self.dag.nodes.len() {
            if !reachable[id] {
                rendered.push(Code::atom(TokenStream::new()));
                continue;
            }
            after_cse += self.dag.own_operations(id);
            let code = self.node(id, &rendered, &shared);
            if !shared[id] {
                rendered.push(code);
                continue;
            }
            let value = code.tokens;
            if split {
                if temporaries % PART_SIZE == 0 {
                    parts.push(Vec::new());
                }
                let slot = index(temporaries);
                if let Some(part) = parts.last_mut() {
                    part.push(quote!(tmp[#slot] = #value;));
                }
                rendered.push(Code { tokens: quote!(tmp[#slot]), prec: Prec::Postfix, literal: false });
            } else {
                let name = self.temporary_name(id, &hashes, &mut used_names);
                statements.push(quote!(let #name = #value;));
                rendered.push(Code::atom(quote!(#name)));
            }
            temporaries += 1;
        }
        if split {
            let uses = |kind: fn(&Symbol) -> bool| symbols_used.iter().any(kind);
            let (ty, state, input) = (&self.names.ty, vector(self.names.coordinates), vector(self.names.inputs));
            // Only what the body uses: some callers (the linear matrices) have no state at all.
            let optional = [
                (uses(|symbol| matches!(symbol, Symbol::Time | Symbol::Independent)), quote!(t: f64), quote!(t)),
                (uses(|symbol| matches!(symbol, Symbol::Coordinate(_))), quote!(q: &#state), quote!(q)),
                (uses(|symbol| matches!(symbol, Symbol::Rate(_))), quote!(q_dot: &#state), quote!(q_dot)),
                (uses(|symbol| matches!(symbol, Symbol::Input(_))), quote!(u: &#input), quote!(u)),
            ];
            let (mut parameters, mut arguments) = (vec![quote!(this: &#ty)], vec![quote!(self)]);
            for (_, parameter, argument) in optional.into_iter().filter(|(used, ..)| *used) {
                parameters.push(parameter);
                arguments.push(argument);
            }
            let count = index(temporaries);
            parameters.push(quote!(tmp: &mut [f64; #count]));
            arguments.push(quote!(&mut tmp));
            let part_bindings = bindings(&quote!(this));
            let names: Vec<Ident> = (0..parts.len()).map(|index| format_ident!("part{}", index)).collect();
            let zero = number(Rational::ZERO).tokens;
            let mut code: Vec<TokenStream> = names
                .iter()
                .zip(&parts)
                .map(|(name, part)| {
                    quote! {
                        #[inline(never)]
                        fn #name(#(#parameters),*) { #(#part_bindings)* #(#part)* }
                    }
                })
                .collect();
            code.push(quote!(let mut tmp = [#zero; #count];));
            code.extend(names.iter().map(|name| quote!(#name(#(#arguments),*);)));
            code.append(&mut statements);
            statements = code;
        }
        operations.before_cse += self.before_cse;
        operations.after_cse += after_cse;
        let outputs = self.outputs.iter().map(|id| rendered[*id].clone()).collect();
        (statements, outputs)
    }

    /// A hash of what each node computes (its kind, numbers, the names of its symbols and its
    /// children's hashes), independent of where in the DAG it stands.
    fn content_hashes(&self) -> Vec<u64> {
        // FNV-1a: stable across runs and platforms, unlike the standard library's hasher.
        fn mix(hash: u64, bytes: &[u8]) -> u64 {
            bytes.iter().fold(hash, |hash, byte| (hash ^ u64::from(*byte)).wrapping_mul(0x100000001b3))
        }
        let mut hashes: Vec<u64> = Vec::with_capacity(self.dag.nodes.len());
        for node in &self.dag.nodes {
            let start = 0xcbf29ce484222325u64;
            let children = |hash: u64, ids: &[NodeId]| ids.iter().fold(hash, |hash, id| mix(hash, &hashes[*id].to_le_bytes()));
            let hash = match node {
                Node::Number(value) => mix(mix(start, b"n"), value.to_string().as_bytes()),
                Node::Symbol(symbol) => {
                    let name = self.names.symbols.get(symbol).map_or_else(|| format!("{symbol:?}"), |local| local.to_string());
                    mix(mix(start, b"s"), name.as_bytes())
                }
                Node::Add(items) => children(mix(start, b"+"), items),
                Node::Mul(items) => children(mix(start, b"*"), items),
                Node::Pow(base, exponent) => children(mix(start, b"^"), &[*base, *exponent]),
                Node::Call(function, argument) => children(mix(start, function.name().as_bytes()), &[*argument]),
            };
            hashes.push(hash);
        }
        hashes
    }

    /// The local of a shared temporary, named after what it computes so that an edit of the
    /// model renames only the temporaries it changes: spelled out when short (`m1_plus_m2`,
    /// `cos_theta1_minus_theta2`, `l1_sq`), otherwise `t_` and six hex digits of its content
    /// hash; `_` is appended while the name is taken.
    fn temporary_name(&self, id: NodeId, hashes: &[u64], used: &mut BTreeSet<String>) -> Ident {
        let spelled_as = self.aliases.get(&id).copied().unwrap_or(id);
        let mut name = match self.definitions.get(&id) {
            Some(definition) => definition.clone(),
            None => self.spelled(spelled_as, 4).filter(|name| name.len() <= MAX_SPELLED).unwrap_or_else(|| format!("t_{:06x}", hashes[spelled_as] & 0xff_ffff)),
        };
        while used.contains(&name) {
            name.push('_');
        }
        used.insert(name.clone());
        ident(&name)
    }

    /// A node spelled out in words, for a temporary's name, if it is small (`depth` levels).
    fn spelled(&self, id: NodeId, depth: usize) -> Option<String> {
        if depth == 0 {
            return None;
        }
        let inner = |child: NodeId| self.spelled(child, depth - 1);
        if let Some(definition) = self.definitions.get(&id) {
            return Some(definition.clone());
        }
        match &self.dag.nodes[id] {
            Node::Symbol(Symbol::Pi) => Some("pi".into()),
            Node::Symbol(symbol) => self.names.symbols.get(symbol).map(|local| local.to_string().trim_start_matches("r#").to_string()),
            Node::Number(value) if value.is_integer() && value.numerator() >= 0 => Some(value.numerator().to_string()),
            Node::Number(_) => None,
            Node::Call(function, argument) => inner(*argument).map(|argument| format!("{}_{argument}", function.name())),
            Node::Pow(base, exponent) => {
                let base = inner(*base)?;
                match &self.dag.nodes[*exponent] {
                    Node::Number(value) if *value == Rational::integer(2) => Some(format!("{base}_sq")),
                    Node::Number(value) if *value == Rational::integer(-1) => Some(format!("inv_{base}")),
                    Node::Number(value) if value.is_integer() && value.numerator() > 2 => Some(format!("{base}_pow{}", value.numerator())),
                    _ => None,
                }
            }
            Node::Mul(factors) if factors.len() <= 3 => {
                // −x is the product of −1 and x.
                let (negative, rest): (Vec<NodeId>, Vec<NodeId>) =
                    factors.iter().partition(|factor| matches!(&self.dag.nodes[**factor], Node::Number(value) if *value == Rational::integer(-1)));
                let words = rest.iter().map(|factor| inner(*factor)).collect::<Option<Vec<_>>>()?.join("_");
                Some(if negative.is_empty() { words } else { format!("minus_{words}") })
            }
            Node::Add(terms) if terms.len() <= 3 => {
                let mut words = String::new();
                for (index, term) in terms.iter().enumerate() {
                    let word = inner(*term)?;
                    match (index, word.strip_prefix("minus_")) {
                        (0, _) => words.push_str(&word),
                        (_, Some(subtracted)) => words.push_str(&format!("_minus_{subtracted}")),
                        (_, None) => words.push_str(&format!("_plus_{word}")),
                    }
                }
                Some(words)
            }
            _ => None,
        }
    }

    /// The expression of one node, its children already rendered.
    fn node(&self, id: NodeId, rendered: &[Code], shared: &[bool]) -> Code {
        match &self.dag.nodes[id] {
            Node::Number(value) => number(*value),
            Node::Symbol(symbol) => self.names.symbol(*symbol),
            Node::Add(terms) => {
                let first = terms.first().map_or_else(|| number(Rational::ZERO), |&first| rendered[first].clone());
                let rest = terms.iter().skip(1).map(|&term| match self.subtracted(term, rendered, shared) {
                    Some(magnitude) => (quote!(-), magnitude),
                    None => (quote!(+), rendered[term].clone()),
                });
                chain(Prec::Sum, first, rest)
            }
            Node::Mul(factors) => {
                let (negative, numerator, denominator) = self.factors(factors, rendered);
                product(negative, numerator, denominator)
            }
            Node::Pow(base, exponent) => {
                let base = rendered[*base].clone();
                let power = match &self.dag.nodes[*exponent] {
                    Node::Number(value) => Some((value.numerator(), value.denominator())),
                    _ => None,
                };
                match power {
                    Some((2, 1)) => product(false, vec![base.clone(), base], Vec::new()),
                    Some((-1, 1)) => product(false, Vec::new(), vec![base]),
                    Some((1, 2)) => method(base, "sqrt", None),
                    Some((-1, 2)) => product(false, Vec::new(), vec![method(base, "sqrt", None)]),
                    Some((integer, 1)) if i32::try_from(integer).is_ok() => {
                        let magnitude = Literal::u128_unsuffixed(integer.unsigned_abs());
                        method(base, "powi", Some(if integer < 0 { quote!(-#magnitude) } else { quote!(#magnitude) }))
                    }
                    // Integers beyond `i32`, fractions and symbolic exponents.
                    _ => method(base, "powf", Some(rendered[*exponent].tokens.clone())),
                }
            }
            Node::Call(function, argument) => method(rendered[*argument].clone(), function.name(), None),
        }
    }

    /// A product's sign, numerator and denominator (the bases of powers `-1`); a negative
    /// number factor gives its magnitude to the numerator (`1` nothing).
    fn factors(&self, factors: &[NodeId], rendered: &[Code]) -> (bool, Vec<Code>, Vec<Code>) {
        let mut negative = false;
        let (mut numerator, mut denominator) = (Vec::new(), Vec::new());
        for &factor in factors {
            match &self.dag.nodes[factor] {
                Node::Pow(base, exponent) if self.dag.nodes[*exponent] == Node::Number(Rational::integer(-1)) => denominator.push(rendered[*base].clone()),
                Node::Number(value) if value.numerator() < 0 => {
                    negative = !negative;
                    if *value != Rational::integer(-1) {
                        numerator.push(literal(*value));
                    }
                }
                _ => numerator.push(rendered[factor].clone()),
            }
        }
        (negative, numerator, denominator)
    }

    /// The magnitude of a term that a sum subtracts: a negative number, or a product with a
    /// negative coefficient that is not a shared temporary (`-1 * x` even then: `- x` is free).
    fn subtracted(&self, id: NodeId, rendered: &[Code], shared: &[bool]) -> Option<Code> {
        match &self.dag.nodes[id] {
            Node::Number(value) if value.numerator() < 0 => Some(literal(*value)),
            Node::Mul(factors) if !shared[id] || (factors.len() == 2 && self.dag.nodes[factors[0]] == Node::Number(Rational::integer(-1))) => {
                let (negative, numerator, denominator) = self.factors(factors, rendered);
                negative.then(|| product(false, numerator, denominator))
            }
            _ => None,
        }
    }
}

/// A function body returning one or more matrices built from `blocks` of expressions, then
/// `result`. Each block is `(name, rows, columns, entries)`; `columns` is `None` for a vector.
fn function_body(names: &Names, blocks: &[(&str, usize, Option<usize>, Vec<&Expr>)], result: TokenStream, operations: &mut OperationCount) -> TokenStream {
    let all: Vec<&Expr> = blocks.iter().flat_map(|block| block.3.iter().copied()).collect();
    let (mut statements, outputs) = Body::new(names, &all).render(operations);
    let mut outputs = outputs.into_iter();
    for &(label, rows, columns, ref entries) in blocks {
        let name = format_ident!("{}", label);
        let ty = match columns {
            None => vector(rows),
            Some(columns) => matrix(rows, columns),
        };
        statements.push(quote!(let mut #name = <#ty>::zeros();));
        for (place, (entry, output)) in entries.iter().zip(outputs.by_ref()).enumerate() {
            if entry.is_zero() {
                continue;
            }
            let at = match columns {
                None => element(label, place),
                Some(columns) => {
                    let (row, column) = (index(place / columns.max(1)), index(place % columns.max(1)));
                    quote!(#name[(#row, #column)])
                }
            };
            let value = output.tokens;
            statements.push(quote!(#at = #value;));
        }
    }
    quote!(#(#statements)* #result)
}

/// The statements and expressions of `exprs`, sharing temporaries.
fn expressions(names: &Names, exprs: &[Expr], operations: &mut OperationCount) -> (Vec<TokenStream>, Vec<TokenStream>) {
    let refs: Vec<&Expr> = exprs.iter().collect();
    let (statements, outputs) = Body::new(names, &refs).render(operations);
    (statements, outputs.into_iter().map(|output| output.tokens).collect())
}

/// A body evaluating one expression.
fn scalar_body(names: &Names, expr: &Expr, operations: &mut OperationCount) -> TokenStream {
    let (statements, outputs) = expressions(names, std::slice::from_ref(expr), operations);
    quote!(#(#statements)* #(#outputs)*)
}

/// A body returning an array of expressions.
fn array_body(names: &Names, entries: &[Expr], operations: &mut OperationCount) -> TokenStream {
    let (statements, outputs) = expressions(names, entries, operations);
    quote!(#(#statements)* [#(#outputs),*])
}

/// A matrix's entries, row by row.
fn row_major(rows: &[Vec<Expr>]) -> Vec<Expr> {
    rows.iter().flat_map(|row| row.iter().cloned()).collect()
}

/// The inherent functions of the analysis: unknowns, groups, coefficients, nondimensional and
/// reduced systems, characteristic polynomial. Every value is written in the parameters.
fn analysis_impl(model: &Model, plain_names: &Names, linear: &Linear, analysis: &LinearAnalysis, operations: &mut OperationCount) -> TokenStream {
    // Inside these functions the unknowns and groups are locals, computed first (the prelude),
    // so the results read as they do in the snapshots and share the groups.
    // The plain names plus the analysis's own symbols (its model's definitions found once).
    let mut names = plain_names.clone();
    for (index, unknown) in model.operating_point.unknowns.iter().enumerate() {
        names.declare(Symbol::Unknown(index), &unknown.name);
    }
    for (index, group) in model.analysis.groups.iter().enumerate() {
        names.declare(Symbol::Group(index), &group.name);
    }
    let names = &names;
    let real = quote!(f64);
    let mut prelude_operations = OperationCount::default();
    let values = linear.unknowns.iter().enumerate().map(|(index, value)| (Symbol::Unknown(index), value.clone()));
    let groups = model.analysis.groups.iter().enumerate().map(|(index, group)| (Symbol::Group(index), model.expand(&group.value)));
    let prelude: Vec<TokenStream> = values
        .chain(groups)
        .map(|(symbol, value)| {
            let local = names.symbol(symbol).tokens;
            let (statements, outputs) = expressions(names, &[value], &mut prelude_operations);
            if statements.is_empty() {
                quote!(let #local = #(#outputs)*;)
            } else {
                quote!(let #local = { #(#statements)* #(#outputs)* };)
            }
        })
        .collect();
    let with_prelude = |body: TokenStream| quote!(#(#prelude)* #body);
    let shown = |expr: &Expr| model.display(expr).to_string();
    let mut items = Vec::new();

    let unknown_names = model.operating_point.unknowns.iter().map(|unknown| unknown.name.as_str());
    let solved: Vec<String> =
        model.operating_point.unknowns.iter().zip(&linear.unknowns).map(|(unknown, value)| format!("`{} = {}`", unknown.name, shown(value))).collect();
    let unknowns_doc = docs(&format!("The operating point's unknowns, solved from the equations of motion: {}.", solved.join(", ")));
    let unknown_texts = linear.unknowns.iter().map(shown);
    let (count, values) = (index(model.operating_point.unknowns.len()), index(linear.unknowns.len()));
    let body = array_body(plain_names, &linear.unknowns, operations);
    items.push(quote! {
        #unknowns_doc
        pub const UNKNOWNS: [&'static str; #count] = [#(#unknown_names),*];
        /// Their values as the derivation solved them.
        pub const UNKNOWN_EXPRESSIONS: [&'static str; #values] = [#(#unknown_texts),*];
        /// The values of [`Self::UNKNOWNS`].
        pub fn unknowns(&self) -> [#real; #values] { #body }
    });

    let cyclic: Vec<&str> = analysis.cyclic.iter().filter_map(|&index| model.coordinates.get(index)).map(|coordinate| coordinate.name.as_str()).collect();
    let count = index(cyclic.len());
    items.push(quote! {
        /// The cyclic coordinates, eliminated in [`Self::reduced_linear`] by their first integrals.
        pub const CYCLIC_COORDINATES: [&'static str; #count] = [#(#cyclic),*];
    });

    let groups = &model.analysis.groups;
    let (group_names, group_texts) = (groups.iter().map(|group| group.name.as_str()), groups.iter().map(|group| shown(&group.value)));
    let group_symbols: Vec<Expr> = (0..groups.len()).map(|index| Expr::Symbol(Symbol::Group(index))).collect();
    let (count, body) = (index(groups.len()), with_prelude(array_body(names, &group_symbols, operations)));
    items.push(quote! {
        /// The named groups.
        pub const GROUPS: [&'static str; #count] = [#(#group_names),*];
        /// Their definitions.
        pub const GROUP_EXPRESSIONS: [&'static str; #count] = [#(#group_texts),*];
        /// Their values.
        pub fn groups(&self) -> [#real; #count] { #body }
    });

    let coefficients = &model.analysis.coefficients;
    let coefficient_names = coefficients.iter().map(|coefficient| coefficient.name.as_str());
    let coefficient_places = coefficients.iter().map(|coefficient| shown(&coefficient.value));
    let coefficient_texts = analysis.coefficients.iter().map(shown);
    let (count, values, body) =
        (index(coefficients.len()), index(analysis.coefficients.len()), with_prelude(array_body(names, &analysis.coefficients, operations)));
    items.push(quote! {
        /// The named coefficients.
        pub const COEFFICIENTS: [&'static str; #count] = [#(#coefficient_names),*];
        /// Their places in the linear equations, as the model names them.
        pub const COEFFICIENT_PLACES: [&'static str; #count] = [#(#coefficient_places),*];
        /// Their derived values, in the groups.
        pub const COEFFICIENT_EXPRESSIONS: [&'static str; #values] = [#(#coefficient_texts),*];
        /// Their values.
        pub fn coefficients(&self) -> [#real; #values] { #body }
    });

    let time_rate = model.analysis.nondimensional.as_ref().map_or(Expr::one(), |form| model.expand(&form.time_rate));
    let body = with_prelude(scalar_body(names, &(Expr::one() / time_rate), operations));
    items.push(quote! {
        /// Seconds (model time units) per unit of the analysed time τ.
        pub fn time_scale(&self) -> #real { #body }
    });

    let form = if analysis.nondimensional { "nondimensional" } else { "dimensional" };
    let mut system_function = |name: &str, doc: String, system: &crate::System, operations: &mut OperationCount| {
        let n = system.coordinates.len();
        let flat = |rows: &Vec<Vec<Expr>>| -> Vec<Expr> { rows.iter().flatten().map(|entry| model.expand(entry)).collect() };
        let (mass, damping, stiffness) = (flat(&system.mass), flat(&system.damping), flat(&system.stiffness));
        let blocks = [
            ("mass", n, Some(n), mass.iter().collect()),
            ("damping", n, Some(n), damping.iter().collect()),
            ("stiffness", n, Some(n), stiffness.iter().collect()),
        ];
        let body = with_prelude(function_body(names, &blocks, quote!((mass, damping, stiffness)), operations));
        let (name, doc, ty) = (Ident::new(name, Span::call_site()), docs(&doc), matrix(n, n));
        items.push(quote! {
            #doc
            pub fn #name(&self) -> (#ty, #ty, #ty) { #body }
        });
    };
    system_function(
        "analysed_linear",
        format!("`(M, C, K)` of the {form} linear equations over all coordinates, in the analysed time."),
        &analysis.system,
        operations,
    );
    if let Some(reduced) = &analysis.reduced {
        let doc = format!("`(M, C, K)` of the {form} linear equations with the cyclic coordinates eliminated (their first integrals held at zero).");
        system_function("reduced_linear", doc, reduced, operations);
        let reduced_names: Vec<&str> =
            reduced.coordinates.iter().filter_map(|&index| model.coordinates.get(index)).map(|coordinate| coordinate.name.as_str()).collect();
        let count = index(reduced_names.len());
        items.push(quote! {
            /// The coordinates of [`Self::reduced_linear`].
            pub const REDUCED_COORDINATES: [&'static str; #count] = [#(#reduced_names),*];
        });
    }

    if !analysis.characteristic_polynomial.is_empty() {
        let texts = analysis.characteristic_polynomial.iter().map(shown);
        let powers = (0..analysis.characteristic_polynomial.len()).map(|power| format!("lambda^{power}"));
        let doc = docs(&format!(
            "The coefficients of `det(Mλ² + Cλ + K) / λ^{}` of [`Self::analysed_linear`] (the zero roots of the cyclic coordinates removed), ascending in λ, in the groups.",
            2 * analysis.cyclic.len()
        ));
        let (count, body) = (index(analysis.characteristic_polynomial.len()), with_prelude(array_body(names, &analysis.characteristic_polynomial, operations)));
        items.push(quote! {
            #doc
            pub const CHARACTERISTIC_POLYNOMIAL: [&'static str; #count] = [#(#texts),*];
            /// The powers of λ they multiply.
            pub const CHARACTERISTIC_POWERS: [&'static str; #count] = [#(#powers),*];
            /// Their values, ascending in λ.
            pub fn characteristic_polynomial(&self) -> [#real; #count] { #body }
        });
    }

    let factors = &analysis.characteristic_factors;
    if factors.len() > 1 {
        let text = |factor: &Vec<Expr>| {
            factor.iter().enumerate().map(|(power, coefficient)| format!("({})*λ^{power}", shown(coefficient))).collect::<Vec<_>>().join(" + ")
        };
        let texts = factors.iter().map(text);
        let types = factors.iter().map(|factor| index(factor.len()));
        let all: Vec<Expr> = factors.iter().flatten().cloned().collect();
        let (statements, outputs) = expressions(names, &all, operations);
        let mut outputs = outputs.into_iter();
        let arrays: Vec<TokenStream> =
            factors.iter().map(|factor| outputs.by_ref().take(factor.len()).collect::<Vec<_>>()).map(|entries| quote!([#(#entries),*])).collect();
        let (count, body) = (index(factors.len()), with_prelude(quote!(#(#statements)* (#(#arrays),*))));
        items.push(quote! {
            /// The factors of [`Self::CHARACTERISTIC_POLYNOMIAL`] over the rationals, as polynomials in λ.
            pub const CHARACTERISTIC_FACTORS: [&'static str; #count] = [#(#texts),*];
            /// Their coefficients, ascending in λ, lowest degree first; their product is [`Self::characteristic_polynomial`].
            pub fn characteristic_factors(&self) -> (#([#real; #types]),*) { #body }
        });
    }

    if let Some((cosine, sine)) = &analysis.forcing {
        let n = cosine.len();
        let small = model.analysis.small_parameter.and_then(|index| model.parameters.get(index)).map_or("", |parameter| parameter.name.as_str());
        let variable = if model.independent.is_some() { model.symbol_name(Symbol::Independent) } else { "t".to_string() };
        let doc = docs(&format!(
            "The forcing of [`Self::analysed_linear`] per unit `{small}`, first order in `{small}` with the matrices at `{small} = 0`: `M q'' + C q' + K q = {small} (cosine cos {variable} + sine sin {variable})`. Returns `(cosine, sine)`."
        ));
        let blocks = [("cosine", n, None, cosine.iter().collect()), ("sine", n, None, sine.iter().collect())];
        let (body, ty) = (with_prelude(function_body(names, &blocks, quote!((cosine, sine)), operations)), vector(n));
        items.push(quote! {
            #doc
            pub fn small_parameter_forcing(&self) -> (#ty, #ty) { #body }
        });
    }
    *operations += prelude_operations;
    let ty = &plain_names.ty;
    quote!(impl #ty { #(#items)* })
}

/// The linearisation with the operating point's unknowns written out in the parameters.
fn resolved(linear: &Linear) -> Linear {
    // The operating point's unknowns are written out in the parameters.
    let resolve = |expr: &Expr| -> Expr {
        expr.map_symbols(&mut |symbol| match symbol {
            Symbol::Unknown(index) => linear.unknowns.get(index).cloned().unwrap_or(Expr::Symbol(symbol)),
            other => Expr::Symbol(other),
        })
    };
    let resolve_matrix = |rows: &Vec<Vec<Expr>>| -> Vec<Vec<Expr>> { rows.iter().map(|row| row.iter().map(resolve).collect()).collect() };
    Linear {
        operating_point: lagrange_syntax::OperatingPoint {
            coordinates: linear.operating_point.coordinates.iter().map(resolve).collect(),
            ..linear.operating_point.clone()
        },
        unknowns: linear.unknowns.clone(),
        forcing: linear.forcing.clone(),
        residual: linear.residual.iter().map(resolve).collect(),
        mass: resolve_matrix(&linear.mass),
        damping: resolve_matrix(&linear.damping),
        stiffness: resolve_matrix(&linear.stiffness),
        input: resolve_matrix(&linear.input),
    }
}

/// The `Linearized` impl and the analysis of a model with an operating point.
fn linear_impl(names: &Names, model: &Model, linear: &Linear, analysis: &LinearAnalysis, operations: &mut OperationCount) -> TokenStream {
    let nq = model.coordinates.len();
    let nu = model.inputs.len();
    let linear = &resolved(linear);
    let point = &linear.operating_point;
    let operating_point = point_body(names, &point.coordinates, &point.rates, &point.inputs, quote!((q, q_dot, u)), operations);
    let [linear_mass, linear_damping, linear_stiffness, linear_input] = linear_matrix_bodies(names, linear, operations);
    let analysis_code = if analysis.is_trivial(model) { quote!() } else { analysis_impl(model, names, linear, analysis, operations) };
    let (ty, state, input, square, input_matrix) = (&names.ty, vector(nq), vector(nu), matrix(nq, nq), matrix(nq, nu));
    let (nq, nx, nu) = (index(nq), index(2 * nq), index(nu));
    quote! {
        impl ::lagrange_runtime::traits::Linearized<#nq, #nx, #nu> for #ty {
            fn operating_point(&self) -> (#state, #state, #input) { #operating_point }
            fn linear_mass(&self) -> #square { #linear_mass }
            fn linear_damping(&self) -> #square { #linear_damping }
            fn linear_stiffness(&self) -> #square { #linear_stiffness }
            fn linear_input(&self) -> #input_matrix { #linear_input }
        }
        #analysis_code
    }
}

/// The body of an operating point function: `q`, `q_dot` and `u` filled in, then `result`.
fn point_body(names: &Names, coordinates: &[Expr], rates: &[Expr], inputs: &[Expr], result: TokenStream, operations: &mut OperationCount) -> TokenStream {
    let blocks = [
        ("q", coordinates.len(), None, coordinates.iter().collect()),
        ("q_dot", rates.len(), None, rates.iter().collect()),
        ("u", inputs.len(), None, inputs.iter().collect()),
    ];
    function_body(names, &blocks, result, operations)
}

/// The bodies of the four functions returning `M₀`, `C₀`, `K₀` and `B₀` (constant or of time).
fn linear_matrix_bodies(names: &Names, linear: &Linear, operations: &mut OperationCount) -> [TokenStream; 4] {
    let nq = linear.mass.len();
    let nu = linear.input.first().map_or(0, Vec::len);
    let mut block = |name: &str, rows: &Vec<Vec<Expr>>, columns: usize| {
        let (entries, result) = (row_major(rows), Ident::new(name, Span::call_site()));
        function_body(names, &[(name, nq, Some(columns), entries.iter().collect())], quote!(#result), operations)
    };
    [block("mass", &linear.mass, nq), block("damping", &linear.damping, nq), block("stiffness", &linear.stiffness, nq), block("input", &linear.input, nu)]
}

/// The `PeriodicLinearized` impl of a model with a declared period: the linear matrices as
/// functions of time (or of the independent variable).
fn periodic_impl(names: &Names, model: &Model, linear: &Linear, period: &Expr, operations: &mut OperationCount) -> TokenStream {
    let linear = &resolved(linear);
    let nq = model.coordinates.len();
    let nu = model.inputs.len();
    let point = &linear.operating_point;
    let operating_point = point_body(names, &point.coordinates, &point.rates, &point.inputs, quote!((q, q_dot, u)), operations);
    let period = scalar_body(names, &model.expand(period), operations);
    let [mass, damping, stiffness, input] = linear_matrix_bodies(names, linear, operations);
    let residual: Vec<Expr> = (0..nq).map(|i| linear.residual.get(i).cloned().unwrap_or_else(Expr::zero)).collect();
    let forcing = function_body(names, &[("forcing", nq, None, residual.iter().collect())], quote!(forcing), operations);
    let (ty, real, state, input_vector, square, input_matrix) = (&names.ty, quote!(f64), vector(nq), vector(nu), matrix(nq, nq), matrix(nq, nu));
    let (nq, nx, nu) = (index(nq), index(2 * nq), index(nu));
    quote! {
        impl ::lagrange_runtime::traits::PeriodicLinearized<#nq, #nx, #nu> for #ty {
            fn period(&self) -> #real { #period }
            fn operating_point(&self) -> (#state, #state, #input_vector) { #operating_point }
            fn linear_mass_at(&self, t: #real) -> #square { #mass }
            fn linear_damping_at(&self, t: #real) -> #square { #damping }
            fn linear_stiffness_at(&self, t: #real) -> #square { #stiffness }
            fn linear_input_at(&self, t: #real) -> #input_matrix { #input }
            fn linear_forcing_at(&self, t: #real) -> #state { #forcing }
        }
    }
}

/// The first-order parts of a partially linearised model and its `accelerations` override.
fn first_order_impl(
    names: &Names,
    model: &Model,
    equations: &Equations,
    first: &crate::FirstOrder,
    operations: &mut OperationCount,
) -> (TokenStream, TokenStream) {
    let nq = model.coordinates.len();
    let (mass_zeroth, mass_first) = (row_major(&equations.mass_matrix), row_major(&first.mass_matrix));
    let blocks = [
        ("mass_zeroth", nq, Some(nq), mass_zeroth.iter().collect()),
        ("mass_first", nq, Some(nq), mass_first.iter().collect()),
        ("forcing_zeroth", nq, None, equations.forcing.iter().collect()),
        ("forcing_first", nq, None, first.forcing.iter().collect()),
    ];
    let body = function_body(names, &blocks, quote!((mass_zeroth, mass_first, forcing_zeroth, forcing_first)), operations);
    let linear_in: Vec<&str> =
        model.formulation.linear_in.iter().filter_map(|&index| model.coordinates.get(index)).map(|coordinate| coordinate.name.as_str()).collect();
    let (ty, real, count) = (&names.ty, quote!(f64), index(linear_in.len()));
    let (state, input, square) = (vector(nq), vector(model.inputs.len()), matrix(nq, nq));
    let code = quote! {
        impl #ty {
            /// The coordinates the equations are first order in (jointly with their rates).
            pub const FIRST_ORDER_IN: [&'static str; #count] = [#(#linear_in),*];

            /// `(M₀, M₁, f₀, f₁)`: the mass matrix and forcing at zero deformation and their parts
            /// linear in the deformation; `M = M₀ + M₁`, `f = f₀ + f₁`.
            pub fn first_order_parts(&self, t: #real, q: &#state, q_dot: &#state, u: &#input) -> (#square, #square, #state, #state) { #body }
        }
    };
    let accelerations = quote! {
        /// The first-order Taylor expansion of `M⁻¹f` in the deformation:
        /// `M₀⁻¹f₀ + M₀⁻¹(f₁ − M₁M₀⁻¹f₀)`.
        fn accelerations(&self, t: #real, q: &#state, q_dot: &#state, u: &#input) -> ::core::result::Result<#state, ::lagrange_runtime::Error> {
            let (mass_zeroth, mass_first, forcing_zeroth, forcing_first) = self.first_order_parts(t, q, q_dot, u);
            ::lagrange_runtime::linear::first_order_accelerations(mass_zeroth, &mass_first, &forcing_zeroth, &forcing_first)
        }
    };
    (code, accelerations)
}

/// The generalized speeds' kinematics and the first-order system in the model's state layout.
fn speeds_impl(names: &Names, model: &Model, speeds: &crate::SpeedKinematics, operations: &mut OperationCount) -> TokenStream {
    let (nq, nu, count) = (model.coordinates.len(), model.inputs.len(), speeds.replaced.len());
    let layout = &model.formulation.state_layout;
    let entries = row_major(&speeds.matrix);
    let blocks = [("speed_matrix", count, Some(count), entries.iter().collect()), ("speed_offset", count, None, speeds.offset.iter().collect())];
    let kinematics = function_body(names, &blocks, quote!((speed_matrix, speed_offset)), operations);
    let rates = function_body(names, &[("speed_rates", count, None, speeds.rate_at_rest.iter().collect())], quote!(speed_rates), operations);
    let speed_names = model.formulation.speeds.iter().map(|speed| speed.name.as_str());
    let layout_names = layout.iter().map(|&entry| model.state_entry_name(entry));
    let (mut unpack, mut pack) = (Vec::new(), Vec::new());
    for (position, entry) in layout.iter().enumerate() {
        let position = index(position);
        let (state, rate) = match *entry {
            StateEntry::Coordinate(at) => (element("q", at), element("q_dot", at)),
            StateEntry::Rate(at) => (element("q_dot", at), element("q_ddot", at)),
            StateEntry::Speed(at) => (element("speeds", at), element("speed_rates", at)),
        };
        unpack.push(quote!(#state = y[#position];));
        pack.push(quote!(y_dot[#position] = #rate;));
    }
    let replaced_rates = speeds.replaced.iter().enumerate().map(|(at, &rate)| {
        let (rate, replaced) = (element("q_dot", rate), element("replaced", at));
        quote!(#rate = #replaced;)
    });
    let replaced_accelerations = speeds.replaced.iter().map(|&rate| element("q_ddot", rate));
    let (ty, real) = (&names.ty, quote!(f64));
    let (state, input, speed_vector, state_y, speed_matrix) = (vector(nq), vector(nu), vector(count), vector(layout.len()), matrix(count, count));
    let (count, ny, nq, nu) = (index(count), index(layout.len()), index(nq), index(nu));
    quote! {
        impl #ty {
            /// The generalized speeds.
            pub const SPEEDS: [&'static str; #count] = [#(#speed_names),*];
            /// The first-order state of [`Self::speed_state_rhs`], in order.
            pub const SPEED_STATE: [&'static str; #ny] = [#(#layout_names),*];

            /// `(W, Z)` of the speeds `u = W q̇_r + Z`, over the rates they replace.
            pub fn speed_kinematics(&self, t: #real, q: &#state, u: &#input) -> (#speed_matrix, #speed_vector) { #kinematics }

            /// `b` of the speeds' rates `u̇ = W q̈_r + b`: `du/dt` at zero accelerations.
            pub fn speed_rates_at_rest(&self, t: #real, q: &#state, q_dot: &#state, u: &#input) -> #speed_vector { #rates }

            /// The right-hand side of the first-order system in [`Self::SPEED_STATE`]: the replaced
            /// rates from the speeds (`W q̇_r = u − Z`), the accelerations from the equations of
            /// motion, and the speeds' rates `W q̈_r + b`.
            pub fn speed_state_rhs(&self, t: #real, y: &#state_y, u: &#input) -> ::core::result::Result<#state_y, ::lagrange_runtime::Error> {
                let mut q = <#state>::zeros();
                let mut q_dot = <#state>::zeros();
                let mut speeds = <#speed_vector>::zeros();
                #(#unpack)*
                let (speed_matrix, speed_offset) = self.speed_kinematics(t, &q, u);
                let replaced = ::lagrange_runtime::linear::solve_general(speed_matrix, &(speeds - speed_offset))?;
                #(#replaced_rates)*
                let q_ddot = ::lagrange_runtime::traits::Mechanical::<#nq, #nu>::accelerations(self, t, &q, &q_dot, u)?;
                let speed_rates = speed_matrix * <#speed_vector>::from([#(#replaced_accelerations),*]) + self.speed_rates_at_rest(t, &q, &q_dot, u);
                let mut y_dot = <#state_y>::zeros();
                #(#pack)*
                ::core::result::Result::Ok(y_dot)
            }
        }

    }
}

/// The `Constrained` impl of a model with constraints: the constraint rows, their acceleration
/// form, the Jacobians of the run-time linearisation, and the operating point.
fn constrained_impl(names: &Names, model: &Model, constraints: &crate::ConstraintEquations, operations: &mut OperationCount) -> TokenStream {
    let formulation = &model.formulation;
    let (nq, nc, nu) = (model.coordinates.len(), formulation.constraints.len(), model.inputs.len());
    let holonomic = formulation.holonomic_count();
    let residual_entries: Vec<Expr> = (0..nc).map(|j| constraints.holonomic.get(j).cloned().unwrap_or_else(Expr::zero)).collect();
    let residuals = function_body(names, &[("constraint_residuals", nc, None, residual_entries.iter().collect())], quote!(constraint_residuals), operations);
    let (rows, bias) = (row_major(&constraints.matrix), &constraints.bias);
    let blocks = [("constraint_matrix", nc, Some(nq), rows.iter().collect()), ("constraint_bias", nc, None, bias.iter().collect())];
    let matrix_and_bias = function_body(names, &blocks, quote!((constraint_matrix, constraint_bias)), operations);
    let acceleration =
        function_body(names, &[("constraint_acceleration", nc, None, constraints.acceleration.iter().collect())], quote!(constraint_acceleration), operations);
    let jacobian_parts = [
        ("forcing_by_coordinates", nq, nq, row_major(&constraints.forcing_by_coordinates)),
        ("forcing_by_rates", nq, nq, row_major(&constraints.forcing_by_rates)),
        ("forcing_by_inputs", nq, nu, row_major(&constraints.forcing_by_inputs)),
        ("velocity_by_coordinates", nc, nq, row_major(&constraints.velocity_jacobian)),
        ("acceleration_by_coordinates", nc, nq, row_major(&constraints.acceleration_by_coordinates)),
        ("acceleration_by_rates", nc, nq, row_major(&constraints.acceleration_by_rates)),
    ];
    let blocks: Vec<(&str, usize, Option<usize>, Vec<&Expr>)> =
        jacobian_parts.iter().map(|(name, rows, columns, entries)| (*name, *rows, Some(*columns), entries.iter().collect())).collect();
    let fields: Vec<Ident> = jacobian_parts.iter().map(|(name, ..)| format_ident!("{}", name)).collect();
    let jacobians = function_body(names, &blocks, quote!(::lagrange_runtime::traits::ConstrainedJacobians { #(#fields),* }), operations);
    let hessian_entries: Vec<Vec<Expr>> = constraints.hessians.iter().map(|hessian| row_major(hessian)).collect();
    let hessian_names: Vec<String> = (0..nc).map(|j| format!("constraint_hessian{j}")).collect();
    let blocks: Vec<(&str, usize, Option<usize>, Vec<&Expr>)> =
        hessian_names.iter().zip(&hessian_entries).map(|(name, entries)| (name.as_str(), nq, Some(nq), entries.iter().collect())).collect();
    let hessian_idents = hessian_names.iter().map(|name| format_ident!("{}", name));
    let hessians = function_body(names, &blocks, quote!([#(#hessian_idents),*]), operations);
    let operating_point = if formulation.without_operating_point {
        quote!(::core::option::Option::None)
    } else {
        let point = &model.operating_point;
        let expand = |entries: &[Expr]| -> Vec<Expr> { entries.iter().map(|expr| model.expand(expr)).collect() };
        let (coordinates, rates, inputs) = (expand(&point.coordinates), expand(&point.rates), expand(&point.inputs));
        let body = point_body(names, &coordinates, &rates, &inputs, quote!(::core::option::Option::Some((q, q_dot, u))), operations);
        quote!({ #body })
    };
    let constraint_names = formulation.constraints.iter().map(|constraint| constraint.name.as_str());
    let dependent_coordinates = formulation.dependent_coordinates.iter().map(|&at| index(at));
    let dependent_rates = formulation.dependent_rates.iter().map(|&at| index(at));
    let (ty, real) = (&names.ty, quote!(f64));
    let (state, input, constraint_vector) = (vector(nq), vector(nu), vector(nc));
    let (rows_matrix, square) = (matrix(nc, nq), matrix(nq, nq));
    let (nq, nc, nu, holonomic) = (index(nq), index(nc), index(nu), index(holonomic));
    quote! {
        impl ::lagrange_runtime::traits::Constrained<#nq, #nc, #nu> for #ty {
            const CONSTRAINTS: [&'static str; #nc] = [#(#constraint_names),*];
            const HOLONOMIC: usize = #holonomic;
            const COORDINATE_NAMES: [&'static str; #nq] = Self::COORDINATES;
            const DEPENDENT_COORDINATES: &'static [usize] = &[#(#dependent_coordinates),*];
            const DEPENDENT_RATES: &'static [usize] = &[#(#dependent_rates),*];

            fn holonomic_residuals(&self, t: #real, q: &#state) -> #constraint_vector { #residuals }

            fn constraint_rows(&self, t: #real, q: &#state) -> (#rows_matrix, #constraint_vector) { #matrix_and_bias }

            fn constraint_acceleration(&self, t: #real, q: &#state, q_dot: &#state) -> #constraint_vector { #acceleration }

            fn constrained_jacobians(&self, t: #real, q: &#state, q_dot: &#state, u: &#input) -> ::lagrange_runtime::traits::ConstrainedJacobians<#nq, #nc, #nu> { #jacobians }

            fn constraint_hessians(&self, t: #real, q: &#state) -> [#square; #nc] { #hessians }

            fn constrained_operating_point(&self) -> ::core::option::Option<(#state, #state, #input)> { #operating_point }
        }
    }
}

/// The one invocation of the runtime's `impl_model!` that writes the glue between this file's
/// mathematics and the runtime (`StateSpace`, `Model` and its kind, `SpeedState`): the file
/// says what the model has, the runtime how that is used.
fn model_invocation(names: &Names, model: &Model, equations: &Equations, linear: &LinearPart) -> TokenStream {
    let ty = &names.ty;
    let fields = &names.fields;
    let model_name = &model.name;
    let nq = model.coordinates.len();
    let (nx, nu) = (index(2 * nq), index(model.inputs.len()));
    let kind = match linear {
        LinearPart::Constant(_, analysis) if !analysis.is_trivial(model) => {
            let mut items = vec![quote!(unknowns), quote!(groups), quote!(coefficients), quote!(time_scale), quote!(analysed)];
            if analysis.reduced.is_some() {
                items.push(quote!(reduced));
            }
            if !analysis.characteristic_polynomial.is_empty() {
                items.push(quote!(characteristic_polynomial));
            }
            // Under the same conditions as the inherent items (`analysis_impl`).
            if analysis.characteristic_factors.len() > 1 {
                let positions = (0..analysis.characteristic_factors.len()).map(index);
                items.push(quote!(characteristic_factors(#(#positions),*)));
            }
            if analysis.forcing.is_some() {
                items.push(quote!(small_parameter));
            }
            quote!(linearized [#(#items),*])
        }
        LinearPart::Constant(..) => quote!(linearized),
        LinearPart::Periodic(_) => quote!(periodic),
        LinearPart::None if equations.constraints.is_some() => {
            let nc = index(model.formulation.constraints.len());
            quote!(constrained(#nc))
        }
        LinearPart::None => quote!(nonlinear),
    };
    let speeds = equations.speeds.as_ref().map(|_| {
        let ny = index(model.formulation.state_layout.len());
        quote!(speeds = #ny,)
    });
    let nq = index(nq);
    quote! {
        ::lagrange_runtime::__private::impl_model! {
            #ty { #(#fields),* },
            name = #model_name, nq = #nq, nx = #nx, nu = #nu,
            kind = #kind,
            #speeds
        }
    }
}

/// The text of `generated/<model>.rs`; `linear` is the linearisation and its analysis, absent
/// for a model without an operating point.
pub fn emit(model: &Model, source: &str, equations: &Equations, linear: Option<(&Linear, &LinearAnalysis)>) -> Emitted {
    emit_parts(model, source, equations, linear.map_or(LinearPart::None, |(linear, analysis)| LinearPart::Constant(linear, analysis)))
}

/// The text of `generated/<model>.rs` for a model with periodic coefficients: its linear
/// matrices are functions of time (`PeriodicLinearized`).
pub(crate) fn emit_periodic(model: &Model, source: &str, equations: &Equations, linear: &Linear) -> Emitted {
    emit_parts(model, source, equations, LinearPart::Periodic(linear))
}

/// What of the linearisation a generated file holds.
enum LinearPart<'a> {
    None,
    Constant(&'a Linear, &'a LinearAnalysis),
    Periodic(&'a Linear),
}

fn emit_parts(model: &Model, source: &str, equations: &Equations, linear: LinearPart) -> Emitted {
    let names = Names::new(model);
    let mut operations = OperationCount::default();
    let nq = model.coordinates.len();
    let nu = model.inputs.len();
    // A partially linearised model's equations are M = M₀ + M₁, f = f₀ + f₁.
    let (mass_entries, forcing_entries) = match &equations.first_order {
        Some(first) => (
            row_major(&equations.mass_matrix).into_iter().zip(row_major(&first.mass_matrix)).map(|(zeroth, first)| zeroth + first).collect::<Vec<_>>(),
            equations.forcing.iter().zip(&first.forcing).map(|(zeroth, first)| zeroth.clone() + first.clone()).collect::<Vec<_>>(),
        ),
        None => (row_major(&equations.mass_matrix), equations.forcing.clone()),
    };
    let mass_refs: Vec<&Expr> = mass_entries.iter().collect();

    let mass_matrix = function_body(&names, &[("mass_matrix", nq, Some(nq), mass_refs.clone())], quote!(mass_matrix), &mut operations);
    let mut mass_and_forcing_operations = OperationCount::default();
    let mass_and_forcing = if equations.first_order.is_some() {
        // The parts are computed once, in `first_order_parts`.
        quote! {
            let (mass_zeroth, mass_first, forcing_zeroth, forcing_first) = self.first_order_parts(t, q, q_dot, u);
            (mass_zeroth + mass_first, forcing_zeroth + forcing_first)
        }
    } else {
        let blocks = [("mass_matrix", nq, Some(nq), mass_refs), ("forcing", nq, None, forcing_entries.iter().collect())];
        function_body(&names, &blocks, quote!((mass_matrix, forcing)), &mut mass_and_forcing_operations)
    };
    operations += mass_and_forcing_operations;
    let kinetic = scalar_body(&names, &equations.kinetic, &mut operations);
    let potential = scalar_body(&names, &equations.potential, &mut operations);
    let dissipation = scalar_body(&names, &equations.dissipation, &mut operations);
    let (first_order_code, accelerations) = match &equations.first_order {
        Some(first) => first_order_impl(&names, model, equations, first, &mut operations),
        None => (quote!(), quote!()),
    };
    let (constrained_code, accelerations) = match &equations.constraints {
        Some(constraints) => {
            let (state, input, real) = (vector(nq), vector(nu), quote!(f64));
            let accelerations = quote! {
                /// The constrained accelerations: `M q̈ = f + Cᵀ λ` and `C q̈ = γ` solved together
                /// (no stabilisation; see `lagrange_runtime::constrained::simulate_constrained`).
                fn accelerations(&self, t: #real, q: &#state, q_dot: &#state, u: &#input) -> ::core::result::Result<#state, ::lagrange_runtime::Error> {
                    ::lagrange_runtime::constrained::constrained_accelerations(self, t, q, q_dot, u).map(|(q_ddot, _)| q_ddot)
                }
            };
            (constrained_impl(&names, model, constraints, &mut operations), accelerations)
        }
        None => (quote!(), accelerations),
    };
    let speeds_code = match &equations.speeds {
        Some(speeds) => speeds_impl(&names, model, speeds, &mut operations),
        None => quote!(),
    };
    let (ty, real) = (&names.ty, quote!(f64));
    let (state, input, square) = (vector(nq), vector(nu), matrix(nq, nq));
    let applied_code = if equations.applied_forces.is_empty() {
        quote!()
    } else {
        let body = function_body(&names, &[("forcing", nq, None, equations.applied_forces.iter().collect())], quote!(forcing), &mut operations);
        quote! {
            impl #ty {
                /// The generalized forces of the applied forces, `Q + ∂P/∂q̇` (the power's forces times their partial velocities), exact.
                pub fn generalized_forces(&self, t: #real, q: &#state, q_dot: &#state, u: &#input) -> #state { #body }
            }
        }
    };
    let model_code = model_invocation(&names, model, equations, &linear);
    let linear_code = match (linear, &model.analysis.period) {
        (LinearPart::Constant(linear, analysis), _) => linear_impl(&names, model, linear, analysis, &mut operations),
        (LinearPart::Periodic(linear), Some(period)) => periodic_impl(&names, model, linear, period, &mut operations),
        _ => quote!(),
    };
    let (name, module) = (ident(&model.name), ident(&format!("__lagrange_{}", model.file_stem())));
    let model_docs = docs(&if model.docs.is_empty() { format!("The model `{}`.", model.name) } else { model.docs.clone() });
    let fields = model.parameters.iter().zip(&names.fields).map(|(parameter, field)| {
        let docs = docs(&parameter.docs);
        quote!(#docs pub #field: ::core::primitive::f64,)
    });
    let listed = |list: &[lagrange_syntax::Declaration]| list.iter().map(|declaration| declaration.name.clone()).collect::<Vec<_>>();
    let (coordinates, parameters, inputs) = (listed(&model.coordinates), listed(&model.parameters), listed(&model.inputs));
    let fingerprint_text = fingerprint(model);
    let np = index(model.parameters.len());
    let (nq, nx, nu) = (index(nq), index(2 * nq), index(nu));
    let code = quote! {
        #model_docs
        ///
        /// Generated from the model's energies by `cargo lagrange generate`; the fields are its parameters.
        #[derive(::core::clone::Clone, ::core::marker::Copy, ::core::fmt::Debug, ::core::cmp::PartialEq)]
        pub struct #name { #(#fields)* }

        #[doc(hidden)]
        #[allow(unused_variables, unused_mut, non_snake_case, clippy::all)]
        mod #module {
            impl #ty {
                /// The fingerprint of the model this code was generated from.
                pub const FINGERPRINT: &'static str = #fingerprint_text;
                /// The generalized coordinates, in state order.
                pub const COORDINATES: [&'static str; #nq] = [#(#coordinates),*];
                /// The parameters, in declaration order.
                pub const PARAMETERS: [&'static str; #np] = [#(#parameters),*];
                /// The inputs, in order.
                pub const INPUTS: [&'static str; #nu] = [#(#inputs),*];
                /// The number of generalized coordinates.
                pub const NQ: usize = #nq;
                /// The number of states, `2 NQ`.
                pub const NX: usize = #nx;
                /// The number of inputs.
                pub const NU: usize = #nu;
            }

            impl ::lagrange_runtime::traits::Mechanical<#nq, #nu> for #ty {
                fn mass_matrix(&self, t: #real, q: &#state) -> #square { #mass_matrix }

                fn mass_matrix_and_forcing(&self, t: #real, q: &#state, q_dot: &#state, u: &#input) -> (#square, #state) { #mass_and_forcing }

                fn kinetic_energy(&self, t: #real, q: &#state, q_dot: &#state, u: &#input) -> #real { #kinetic }

                fn potential_energy(&self, t: #real, q: &#state, u: &#input) -> #real { #potential }

                fn dissipation(&self, t: #real, q: &#state, q_dot: &#state, u: &#input) -> #real { #dissipation }

                #accelerations
            }

            #model_code
            #linear_code
            #first_order_code
            #speeds_code
            #applied_code
            #constrained_code
        }
    };
    let formatted = match syn::parse2::<syn::File>(code.clone()) {
        Ok(file) => prettyplease::unparse(&file),
        // Unparseable output is a bug in this module; keep the raw tokens so they can be read.
        Err(error) => format!("// emit error: {error}\n{code}"),
    };
    let text = format!(
        "{GENERATED_HEADER}\n{}\n// model `{}` from {source}; {} coordinates, {} inputs; operations {} before CSE, {} after\n\n{formatted}",
        fingerprint_line(&fingerprint_text),
        model.name,
        model.coordinates.len(),
        model.inputs.len(),
        operations.before_cse,
        operations.after_cse
    );
    Emitted { text, operations, mass_and_forcing: mass_and_forcing_operations }
}
