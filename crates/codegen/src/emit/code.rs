//! The second stage of emission: expressions as syn's tree. A body's shared DAG becomes `let`
//! bindings of the symbols it uses and of its temporaries, then one expression per output,
//! parenthesised only where precedence needs it (the tree holds each parenthesis, as parsing the
//! same text would); the identifiers of the generated functions, the literals and the types they
//! are written with, and the function bodies built from blocks of expressions, whose statements
//! stand in the items' tokens as placeholders until [`Splices::fill`].

use super::dag::{Node, NodeId, OperationCount, Sharing};
use crate::definitions::NamedDefinition;
use lagrange_syntax::{Expr, Model, Rational, Symbol};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::{BTreeMap, BTreeSet};

/// The Rust identifier of a name. A model's name may arrive as `r#type`; a keyword of any
/// edition (`gen` included) becomes raw. Text that cannot be an identifier at all (only in a
/// model built by hand) keeps its ASCII letters and digits, the rest replaced by `_`.
pub(super) fn ident(name: &str) -> Ident {
    let name = name.strip_prefix("r#").unwrap_or(name);
    let parses = |text: &str| syn::parse_str::<Ident>(text).is_ok_and(|parsed| parsed == text);
    if name != "gen" && parses(name) {
        Ident::new(name, Span::call_site())
    } else if parses(&format!("r#{name}")) {
        Ident::new_raw(name, Span::call_site())
    } else {
        let cleaned: String =
            name.chars().map(|character| if character.is_ascii_alphanumeric() { character } else { '_' }).collect();
        Ident::new(&format!("_{cleaned}_"), Span::call_site())
    }
}

/// An unsuffixed integer literal: an index or a size.
pub(super) fn index(value: usize) -> Literal {
    Literal::usize_unsuffixed(value)
}

/// `vector[at]`.
pub(super) fn element(vector: &str, at: usize) -> TokenStream {
    let (vector, at) = (format_ident!("{}", vector), index(at));
    quote!(#vector[#at])
}

/// `SVector<f64, size>`.
pub(super) fn vector(size: usize) -> TokenStream {
    let size = index(size);
    quote!(::lagrange_runtime::nalgebra::SVector<f64, #size>)
}

/// `SMatrix<f64, rows, columns>`.
pub(super) fn matrix(rows: usize, columns: usize) -> TokenStream {
    let (rows, columns) = (index(rows), index(columns));
    quote!(::lagrange_runtime::nalgebra::SMatrix<f64, #rows, #columns>)
}

/// A doc comment, one `///` line per line of `text`.
pub(super) fn docs(text: &str) -> TokenStream {
    let lines = text.lines().map(|line| format!(" {line}"));
    quote!(#(#[doc = #lines])*)
}

/// The emitter's own locals and arguments, and the prelude's variants (a `let` of one of those
/// would be a pattern): no local of a model's symbol is named like them.
const TAKEN: &str = "t q q_dot u mass_matrix forcing mass damping stiffness input cosine sine mass_zeroth mass_first forcing_zeroth \
    forcing_first speed_matrix speed_offset speed_rates speeds replaced q_ddot y y_dot tmp this Some None Ok Err \
    constraint_residuals constraint_matrix constraint_bias constraint_acceleration forcing_by_coordinates forcing_by_rates \
    forcing_by_inputs velocity_by_coordinates acceleration_by_coordinates acceleration_by_rates residual_by_coordinates \
    residual_by_rates residual_by_inputs first_by_coordinates first_by_rates first_by_inputs";

fn is_temporary_name(name: &str) -> bool {
    ["tmp", "part", "constraint_hessian"].iter().any(|prefix| {
        name.strip_prefix(prefix).is_some_and(|digits| !digits.is_empty() && digits.chars().all(|c| c.is_ascii_digit()))
    })
}

/// The identifiers of the generated functions: the type, the struct's fields, and a local for
/// each of the model's symbols, unique among themselves and against the functions' own names.
#[derive(Clone)]
pub(super) struct Names {
    /// The type as the child module names it, `super::Name`.
    pub(super) ty: TokenStream,
    /// The state and input sizes, for split bodies' part functions.
    coordinates: usize,
    inputs: usize,
    symbols: BTreeMap<Symbol, Ident>,
    pub(super) fields: Vec<Ident>,
    /// Every local's name, without `r#`.
    taken: BTreeSet<String>,
    /// The model's definitions that a generated body may contain, named as the model names
    /// them, larger values first.
    definitions: Vec<NamedDefinition>,
    /// The values of the equations' shared quantities ([`crate::Equations::shared`]).
    pub(super) shared: Vec<Expr>,
    /// The names of the shared quantities that are the model's own definitions, by index.
    pub(super) shared_names: Vec<String>,
    /// The statements of the file's bodies, spliced in after parsing.
    pub(super) splices: Splices,
}

impl Names {
    pub(super) fn new(model: &Model) -> Names {
        Names::declared(model, crate::definitions::named_definitions(model))
    }

    /// The names of a model whose equations name `shared` quantities
    /// ([`crate::Equations::shared`]), the first of them its definitions.
    pub(super) fn with_shared(model: &Model, shared: &[Expr]) -> Names {
        let mut names = Names::declared(model, Vec::new());
        names.shared = shared.to_vec();
        names.shared_names =
            model.definitions.iter().map(|definition| crate::definitions::identifier(&definition.name)).collect();
        names
    }

    fn declared(model: &Model, definitions: Vec<NamedDefinition>) -> Names {
        let name = ident(&model.name);
        let mut names = Names {
            ty: quote!(super::#name),
            coordinates: model.coordinates.len(),
            inputs: model.inputs.len(),
            symbols: BTreeMap::new(),
            fields: model.parameters.iter().map(|parameter| ident(&parameter.name)).collect(),
            taken: TAKEN.split_whitespace().map(String::from).collect(),
            definitions,
            shared: Vec::new(),
            shared_names: Vec::new(),
            splices: Splices::default(),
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
        // Declared after every other symbol, so that they never rename a model's own locals.
        for (index, coordinate) in model.coordinates.iter().enumerate() {
            let name = coordinate.name.strip_prefix("r#").unwrap_or(&coordinate.name);
            names.declare(Symbol::Acceleration(index), &format!("{name}_ddot"));
        }
        // With an independent variable ν, the generated functions' time argument is ν.
        for time in [Symbol::Time, Symbol::Independent] {
            names.symbols.insert(time, format_ident!("t"));
        }
        names
    }

    /// Gives `symbol` a local named `wanted`, with `_` appended until it is free.
    pub(super) fn declare(&mut self, symbol: Symbol, wanted: &str) {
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
    pub(super) fn symbol(&self, symbol: Symbol) -> Code {
        match (symbol, self.symbols.get(&symbol)) {
            (Symbol::Pi, _) => Code::atom(parsed(quote!(::core::f64::consts::PI))),
            (_, Some(local)) => Code::atom(path(local.clone())),
            // Definitions, coefficients and matrix entries are expanded before emission; were one
            // left, the file says so where it is compiled.
            (other, None) => {
                let message = format!("lagrange: {other:?} has no value in generated code");
                Code::atom(parsed(quote!(::core::compile_error!(#message))))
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

/// An emitted expression, with what a context needs to know to parenthesise it. It is built as
/// syn's tree, not as tokens: a body's statements are spliced into the parsed file
/// ([`Splices`]), so the largest part of the file is never printed as tokens and parsed back.
#[derive(Clone)]
pub(super) struct Code {
    pub(super) expr: syn::Expr,
    prec: Prec,
    /// It begins with a number: `2f64`, `2f64.sqrt()`, `-2f64`.
    literal: bool,
}

/// `name` as an expression.
fn path(name: Ident) -> syn::Expr {
    syn::Expr::Path(syn::ExprPath { attrs: Vec::new(), qself: None, path: name.into() })
}

/// `base.member`.
fn field(base: syn::Expr, member: Ident) -> syn::Expr {
    syn::Expr::Field(syn::ExprField {
        attrs: Vec::new(),
        base: Box::new(base),
        dot_token: Default::default(),
        member: syn::Member::Named(member),
    })
}

/// `base[at]`.
fn indexed(base: syn::Expr, at: syn::Expr) -> syn::Expr {
    syn::Expr::Index(syn::ExprIndex {
        attrs: Vec::new(),
        expr: Box::new(base),
        bracket_token: Default::default(),
        index: Box::new(at),
    })
}

/// A literal as an expression.
fn lit(literal: Literal) -> syn::Expr {
    syn::Expr::Lit(syn::ExprLit { attrs: Vec::new(), lit: syn::Lit::new(literal) })
}

/// `-expr`.
fn neg(expr: syn::Expr) -> syn::Expr {
    syn::Expr::Unary(syn::ExprUnary { attrs: Vec::new(), op: syn::UnOp::Neg(Default::default()), expr: Box::new(expr) })
}

/// Tokens of an expression the emitter writes rarely (a path or a macro), as syn parses them.
fn parsed(tokens: TokenStream) -> syn::Expr {
    syn::parse2(tokens).unwrap_or_else(|error| {
        let message = format!("lagrange: the emitter wrote an unparseable expression: {error}");
        syn::parse_quote!(::core::compile_error!(#message))
    })
}

/// `let name = value;`.
fn let_statement(name: Ident, value: syn::Expr) -> syn::Stmt {
    syn::Stmt::Local(syn::Local {
        attrs: Vec::new(),
        let_token: Default::default(),
        pat: syn::Pat::Ident(syn::PatIdent {
            attrs: Vec::new(),
            by_ref: None,
            mutability: None,
            ident: name,
            subpat: None,
        }),
        init: Some(syn::LocalInit { eq_token: Default::default(), expr: Box::new(value), diverge: None }),
        semi_token: Default::default(),
    })
}

/// `place = value;`.
fn assignment(place: syn::Expr, value: syn::Expr) -> syn::Stmt {
    let assign = syn::Expr::Assign(syn::ExprAssign {
        attrs: Vec::new(),
        left: Box::new(place),
        eq_token: Default::default(),
        right: Box::new(value),
    });
    syn::Stmt::Expr(assign, Some(Default::default()))
}

/// A statement the emitter writes once per body (a declaration, a call), as syn parses it.
fn parsed_statement(tokens: TokenStream) -> syn::Stmt {
    syn::parse2(tokens).unwrap_or_else(|error| {
        let message = format!("lagrange: the emitter wrote an unparseable statement: {error}");
        syn::parse_quote!(::core::compile_error!(#message);)
    })
}

impl Code {
    fn atom(expr: syn::Expr) -> Code {
        Code { expr, prec: Prec::Atom, literal: false }
    }

    /// The expression's tokens, for a context that is written as tokens.
    pub(super) fn tokens(&self) -> TokenStream {
        quote::ToTokens::to_token_stream(&self.expr)
    }

    fn parenthesized(self) -> Code {
        let expr = syn::Expr::Paren(syn::ExprParen {
            attrs: Vec::new(),
            paren_token: Default::default(),
            expr: Box::new(self.expr),
        });
        Code::atom(expr)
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
fn literal(value: &Rational) -> Code {
    let magnitude = value.to_f64().abs();
    // Beyond `f64`'s range (an exact constant past 1.8·10³⁰⁸) the number is what `f64` makes of
    // it, infinity, which the runtime's finiteness checks then report; `f64_suffixed` would panic.
    let expr = if magnitude.is_finite() {
        lit(Literal::f64_suffixed(magnitude))
    } else {
        parsed(quote!(::core::f64::INFINITY))
    };
    Code { expr, prec: Prec::Atom, literal: true }
}

/// A number: `0.5f64`, `-0.5f64`.
fn number(value: &Rational) -> Code {
    if value.is_negative() {
        negate(literal(value))
    } else {
        literal(value)
    }
}

/// `-code`. A method call on a number is parenthesised first (`-(2f64.sqrt())`), so that it
/// never reads as a call on a negative number.
fn negate(code: Code) -> Code {
    let operand = if code.prec == Prec::Postfix && code.literal {
        code.parenthesized()
    } else {
        code.operand(Prec::Postfix, false)
    };
    Code { expr: neg(operand.expr), prec: Prec::Negation, literal: operand.literal }
}

/// `receiver.name(argument)`.
fn method(receiver: Code, name: &str, argument: Option<syn::Expr>) -> Code {
    let receiver = receiver.operand(Prec::Postfix, false);
    let expr = syn::Expr::MethodCall(syn::ExprMethodCall {
        attrs: Vec::new(),
        receiver: Box::new(receiver.expr),
        dot_token: Default::default(),
        method: Ident::new(name, Span::call_site()),
        turbofish: None,
        paren_token: Default::default(),
        args: argument.into_iter().collect(),
    });
    Code { expr, prec: Prec::Postfix, literal: receiver.literal }
}

/// `first op operand op operand …` at `prec` (a sum or a product), evaluated left to right.
fn chain(prec: Prec, first: Code, rest: impl IntoIterator<Item = (syn::BinOp, Code)>) -> Code {
    let mut rest = rest.into_iter().peekable();
    if rest.peek().is_none() {
        return first;
    }
    let right = if prec == Prec::Sum { Prec::Product } else { Prec::Postfix };
    let first = first.operand(prec, true);
    let literal = first.literal;
    let mut expr = first.expr;
    for (op, operand) in rest {
        expr = syn::Expr::Binary(syn::ExprBinary {
            attrs: Vec::new(),
            left: Box::new(expr),
            op,
            right: Box::new(operand.operand(right, false).expr),
        });
    }
    Code { expr, prec, literal }
}

/// `±n₁ * n₂ * … / d₁ / d₂ …`. The sign goes on the first factor (`-x * y`) unless that begins
/// with a number (`-(2f64 * x)`).
fn product(negative: bool, numerator: Vec<Code>, denominator: Vec<Code>) -> Code {
    let mut factors = numerator.into_iter();
    let first = factors.next().unwrap_or_else(|| number(&Rational::ONE));
    let sign_on_first = negative && (!first.literal || (factors.len() == 0 && denominator.is_empty()));
    let first = if sign_on_first { negate(first) } else { first };
    let rest = factors
        .map(|factor| (syn::BinOp::Mul(Default::default()), factor))
        .chain(denominator.into_iter().map(|divisor| (syn::BinOp::Div(Default::default()), divisor)));
    let code = chain(Prec::Product, first, rest);
    if negative && !sign_on_first {
        negate(code)
    } else {
        code
    }
}

/// Statements built as syn's tree, each list standing in the tokens as one placeholder
/// statement until [`Splices::fill`] puts it in the parsed file. Shared by the clones of a
/// [`Names`], so every body of one file registers here.
#[derive(Clone, Default)]
pub(super) struct Splices(std::rc::Rc<std::cell::RefCell<Vec<Vec<syn::Stmt>>>>);

/// The placeholder macro's name; none is left in a file ([`Splices::fill`] replaces each).
const SPLICE: &str = "__lagrange_splice";

impl Splices {
    /// The placeholder for `statements`: `__lagrange_splice!(k);`.
    pub(super) fn splice(&self, statements: Vec<syn::Stmt>) -> TokenStream {
        let mut lists = self.0.borrow_mut();
        let at = index(lists.len());
        lists.push(statements);
        let name = Ident::new(SPLICE, Span::call_site());
        quote!(#name!(#at);)
    }

    /// `file` with each placeholder replaced by its statements.
    pub(super) fn fill(&self, mut file: syn::File) -> syn::File {
        use syn::visit_mut::VisitMut;
        /// Counts the placeholders first (a body's tokens may be written into more than one
        /// function, as a prelude is), then moves each list into its last use.
        struct Replace {
            lists: Vec<Vec<syn::Stmt>>,
            remaining: Vec<usize>,
            counting: bool,
        }
        fn placeholder(statement: &syn::Stmt) -> Option<usize> {
            match statement {
                syn::Stmt::Macro(call) if call.mac.path.is_ident(SPLICE) => {
                    call.mac.parse_body::<syn::LitInt>().ok()?.base10_parse().ok()
                }
                _ => None,
            }
        }
        impl VisitMut for Replace {
            fn visit_block_mut(&mut self, block: &mut syn::Block) {
                let statements = std::mem::take(&mut block.stmts);
                for mut statement in statements {
                    match placeholder(&statement).filter(|&at| at < self.lists.len()) {
                        Some(at) if self.counting => {
                            self.remaining[at] += 1;
                            block.stmts.push(statement);
                        }
                        Some(at) => {
                            self.remaining[at] -= 1;
                            if self.remaining[at] == 0 {
                                block.stmts.append(&mut self.lists[at]);
                            } else {
                                block.stmts.extend(self.lists[at].iter().cloned());
                            }
                        }
                        None => {
                            syn::visit_mut::visit_stmt_mut(self, &mut statement);
                            block.stmts.push(statement);
                        }
                    }
                }
            }
        }
        let lists = std::mem::take(&mut *self.0.borrow_mut());
        let remaining = vec![0; lists.len()];
        let mut replace = Replace { lists, remaining, counting: true };
        replace.visit_file_mut(&mut file);
        replace.counting = false;
        replace.visit_file_mut(&mut file);
        file
    }
}

/// The fields of a split body's struct that another part or an output reads; each temporary
/// that only the part computing it reads becomes a `let` of that part instead (`tmp.x = …;` and
/// every `tmp.x` in it). A struct field is a store to memory and the struct is zeroed per call,
/// where a local stays in a register. Decided on the statements as written, so that every way
/// a parent reaches past a temporary (a subtracted product, a reciprocal) is seen.
fn keep_part_local_values_local(
    parts: &mut [Vec<syn::Stmt>],
    fields: Vec<(usize, Ident)>,
    outputs: &mut [Code],
) -> Vec<Ident> {
    use rustc_hash::{FxHashMap, FxHashSet};
    use syn::visit_mut::VisitMut;
    /// `tmp.name`'s name, as text: `Ident`'s own comparisons and hash print it each time.
    fn temporary(expr: &syn::Expr) -> Option<(&Ident, String)> {
        match expr {
            syn::Expr::Field(syn::ExprField { base, member: syn::Member::Named(name), .. }) => match &**base {
                syn::Expr::Path(base) if base.path.is_ident("tmp") => Some((name, name.to_string())),
                _ => None,
            },
            _ => None,
        }
    }
    /// The fields read outside the part that assigns them (`at` is `None` for the outputs).
    struct Readers<'a> {
        home: &'a FxHashMap<String, usize>,
        passed: &'a mut FxHashSet<String>,
        at: Option<usize>,
    }
    impl VisitMut for Readers<'_> {
        fn visit_expr_mut(&mut self, expr: &mut syn::Expr) {
            match temporary(expr) {
                Some((_, name)) => {
                    if self.home.get(&name).copied() != self.at {
                        self.passed.insert(name);
                    }
                }
                None => syn::visit_mut::visit_expr_mut(self, expr),
            }
        }
    }
    /// Rewrites the locals' assignments into `let`s and their reads into paths.
    struct Localize<'a>(&'a FxHashSet<String>);
    impl Localize<'_> {
        fn local<'e>(&self, expr: &'e syn::Expr) -> Option<&'e Ident> {
            temporary(expr).filter(|(_, text)| self.0.contains(text)).map(|(name, _)| name)
        }
    }
    impl VisitMut for Localize<'_> {
        fn visit_stmt_mut(&mut self, statement: &mut syn::Stmt) {
            if let syn::Stmt::Expr(syn::Expr::Assign(assign), Some(_)) = statement {
                if let Some(name) = self.local(&assign.left).cloned() {
                    let mut value = std::mem::replace(&mut *assign.right, syn::Expr::Verbatim(TokenStream::new()));
                    self.visit_expr_mut(&mut value);
                    *statement = let_statement(name, value);
                    return;
                }
            }
            syn::visit_mut::visit_stmt_mut(self, statement);
        }
        fn visit_expr_mut(&mut self, expr: &mut syn::Expr) {
            match self.local(expr).cloned() {
                Some(name) => *expr = path(name),
                None => syn::visit_mut::visit_expr_mut(self, expr),
            }
        }
    }
    let home: FxHashMap<String, usize> = fields.iter().map(|(at, name)| (name.to_string(), *at)).collect();
    let mut passed = FxHashSet::default();
    for (at, part) in parts.iter_mut().enumerate() {
        let mut visit = Readers { home: &home, passed: &mut passed, at: Some(at) };
        part.iter_mut().for_each(|statement| visit.visit_stmt_mut(statement));
    }
    for output in outputs {
        Readers { home: &home, passed: &mut passed, at: None }.visit_expr_mut(&mut output.expr);
    }
    // A field is read where it is assigned, by its assignment itself; one never read elsewhere
    // becomes a local.
    let (kept, locals): (Vec<_>, Vec<_>) = fields.into_iter().partition(|(_, name)| passed.contains(&name.to_string()));
    let locals: FxHashSet<String> = locals.into_iter().map(|(_, name)| name.to_string()).collect();
    if !locals.is_empty() {
        let mut localize = Localize(&locals);
        for part in parts.iter_mut() {
            part.iter_mut().for_each(|statement| localize.visit_stmt_mut(statement));
        }
    }
    kept.into_iter().map(|(_, name)| name).collect()
}

/// One generated function body: the outputs' expressions, sharing temporaries.
struct Body<'a> {
    sharing: Sharing,
    names: &'a Names,
    before_cse: usize,
}

/// Bodies with more shared temporaries than this are split into part functions.
const SPLIT_ABOVE: usize = 300;

/// Temporaries per part function of a split body.
const PART_SIZE: usize = 200;

impl<'a> Body<'a> {
    fn new(names: &'a Names, outputs: &[&Expr]) -> Body<'a> {
        let (sharing, shared_operations) =
            Sharing::new(outputs, &names.definitions, &names.shared, &names.shared_names);
        let before_cse = outputs.iter().map(|expr| expr.operations()).sum::<usize>() + shared_operations;
        Body { sharing, names, before_cse }
    }

    /// The shared DAG's nodes.
    fn nodes(&self) -> &[Node] {
        &self.sharing.dag.nodes
    }

    /// The statements (`let` bindings of inputs and temporaries) and one expression per output.
    fn render(&self, operations: &mut OperationCount) -> (Vec<syn::Stmt>, Vec<Code>) {
        // Reachable nodes and their parent counts.
        let mut uses = vec![0usize; self.nodes().len()];
        let mut reachable = vec![false; self.nodes().len()];
        let mut stack: Vec<NodeId> = self.sharing.outputs.clone();
        for output in &self.sharing.outputs {
            uses[*output] += 1;
        }
        while let Some(id) = stack.pop() {
            if reachable[id] {
                continue;
            }
            reachable[id] = true;
            for child in self.sharing.dag.children(id) {
                uses[child] += 1;
                stack.push(child);
            }
        }
        let mut symbols_used = BTreeSet::new();
        for (id, node) in self.nodes().iter().enumerate() {
            if let (true, Node::Symbol(symbol)) = (reachable[id], node) {
                symbols_used.insert(*symbol);
            }
        }
        let bindings = |receiver: &str| -> Vec<syn::Stmt> {
            let bind = |symbol: &Symbol| {
                let local = self.names.symbols.get(symbol)?;
                let element = |vector: &str, at: usize| indexed(path(format_ident!("{}", vector)), lit(index(at)));
                let source = match *symbol {
                    Symbol::Coordinate(at) => element("q", at),
                    Symbol::Rate(at) => element("q_dot", at),
                    Symbol::Parameter(at) => {
                        field(path(Ident::new(receiver, Span::call_site())), self.names.fields.get(at)?.clone())
                    }
                    Symbol::Input(at) => element("u", at),
                    Symbol::Acceleration(at) => element("q_ddot", at),
                    _ => return None,
                };
                Some(let_statement(local.clone(), source))
            };
            symbols_used.iter().filter_map(bind).collect()
        };
        // A definition has a local even where it is used once: the reader looks for its name.
        let shared: Vec<bool> = (0..self.nodes().len())
            .map(|id| {
                reachable[id]
                    && (uses[id] > 1 || self.sharing.definitions.contains_key(&id))
                    && !matches!(self.nodes()[id], Node::Number(_) | Node::Symbol(_))
            })
            .collect();
        let shared_count = shared.iter().filter(|&&shared| shared).count();
        // A very large body is split into part functions, so that rustc and LLVM never see one
        // giant function (compile time grows much faster than size). What a part passes on is a
        // field of one struct, the rest its own locals, all named as the temporaries of an unsplit
        // body are, after what they hold.
        let split = shared_count > SPLIT_ABOVE
            && symbols_used.iter().all(|symbol| {
                matches!(
                    symbol,
                    Symbol::Coordinate(_)
                        | Symbol::Rate(_)
                        | Symbol::Parameter(_)
                        | Symbol::Input(_)
                        | Symbol::Acceleration(_)
                        | Symbol::Time
                        | Symbol::Independent
                        | Symbol::Pi
                )
            });
        let mut statements = bindings("self");
        let hashes = self.sharing.content_hashes(&self.names.symbols);
        let mut used_names: BTreeSet<String> = self.names.taken.clone();
        let mut parts: Vec<Vec<syn::Stmt>> = Vec::new();
        // Unreachable nodes keep an empty placeholder; no reachable node refers to one.
        let mut rendered: Vec<Code> = Vec::with_capacity(self.nodes().len());
        let mut temporaries = 0;
        let mut fields: Vec<(usize, Ident)> = Vec::new();
        let mut after_cse = 0;
        for id in 0..self.nodes().len() {
            if !reachable[id] {
                rendered.push(Code::atom(syn::Expr::Verbatim(TokenStream::new())));
                continue;
            }
            after_cse += self.sharing.dag.own_operations(id);
            let code = self.node(id, &rendered, &shared);
            if !shared[id] {
                rendered.push(code);
                continue;
            }
            let value = code.expr;
            let name = ident(&self.sharing.temporary_name(id, &hashes, &mut used_names, &self.names.symbols));
            if split {
                if temporaries % PART_SIZE == 0 {
                    parts.push(Vec::new());
                }
                let place = field(path(format_ident!("tmp")), name.clone());
                if let Some(part) = parts.last_mut() {
                    part.push(assignment(place.clone(), value));
                }
                rendered.push(Code { expr: place, prec: Prec::Postfix, literal: false });
                fields.push((parts.len() - 1, name));
            } else {
                statements.push(let_statement(name.clone(), value));
                rendered.push(Code::atom(path(name)));
            }
            temporaries += 1;
        }
        let mut outputs: Vec<Code> = self.sharing.outputs.iter().map(|id| rendered[*id].clone()).collect();
        if split {
            let fields = keep_part_local_values_local(&mut parts, fields, &mut outputs);
            let mut code = self.split_preamble(&symbols_used, &fields, parts, &bindings("this"));
            code.append(&mut statements);
            statements = code;
        }
        operations.before_cse += self.before_cse;
        operations.after_cse += after_cse;
        (statements, outputs)
    }

    /// A split body's first statements: the struct of its temporaries, the part functions that
    /// fill it (each binding what the body uses, `part_bindings`), and their calls in order.
    fn split_preamble(
        &self,
        symbols_used: &BTreeSet<Symbol>,
        fields: &[Ident],
        parts: Vec<Vec<syn::Stmt>>,
        part_bindings: &[syn::Stmt],
    ) -> Vec<syn::Stmt> {
        let uses = |kind: fn(&Symbol) -> bool| symbols_used.iter().any(kind);
        let (ty, state, input) = (&self.names.ty, vector(self.names.coordinates), vector(self.names.inputs));
        // Only what the body uses: some callers (the linear matrices) have no state at all.
        let optional = [
            (uses(|symbol| matches!(symbol, Symbol::Time | Symbol::Independent)), quote!(t: f64), quote!(t)),
            (uses(|symbol| matches!(symbol, Symbol::Coordinate(_))), quote!(q: &#state), quote!(q)),
            (uses(|symbol| matches!(symbol, Symbol::Rate(_))), quote!(q_dot: &#state), quote!(q_dot)),
            (uses(|symbol| matches!(symbol, Symbol::Input(_))), quote!(u: &#input), quote!(u)),
            (uses(|symbol| matches!(symbol, Symbol::Acceleration(_))), quote!(q_ddot: &#state), quote!(q_ddot)),
        ];
        let (mut parameters, mut arguments) = (vec![quote!(this: &#ty)], vec![quote!(self)]);
        for (_, parameter, argument) in optional.into_iter().filter(|(used, ..)| *used) {
            parameters.push(parameter);
            arguments.push(argument);
        }
        parameters.push(quote!(tmp: &mut Temporaries));
        arguments.push(quote!(&mut tmp));
        let names: Vec<Ident> = (0..parts.len()).map(|index| format_ident!("part{}", index)).collect();
        let mut code: Vec<syn::Stmt> = vec![parsed_statement(quote! {
            /// The values a part passes to later parts or to the outputs, filled in in order.
            #[derive(Default)]
            struct Temporaries { #(#fields: f64),* }
        })];
        code.extend(names.iter().zip(parts).map(|(name, part)| {
            let mut function = parsed_statement(quote! {
                #[inline(never)]
                fn #name(#(#parameters),*) {}
            });
            if let syn::Stmt::Item(syn::Item::Fn(function)) = &mut function {
                function.block.stmts = part_bindings.iter().cloned().chain(part).collect();
            }
            function
        }));
        code.push(parsed_statement(quote!(let mut tmp = Temporaries::default();)));
        code.extend(names.iter().map(|name| parsed_statement(quote!(#name(#(#arguments),*);))));
        code
    }

    /// The expression of one node, its children already rendered.
    fn node(&self, id: NodeId, rendered: &[Code], shared: &[bool]) -> Code {
        match &self.nodes()[id] {
            Node::Number(value) => number(value),
            Node::Symbol(symbol) => self.names.symbol(*symbol),
            Node::Add(terms) => {
                let first = terms.first().map_or_else(|| number(&Rational::ZERO), |&first| rendered[first].clone());
                let rest = terms.iter().skip(1).map(|&term| match self.subtracted(term, rendered, shared) {
                    Some(magnitude) => (syn::BinOp::Sub(Default::default()), magnitude),
                    None => (syn::BinOp::Add(Default::default()), rendered[term].clone()),
                });
                chain(Prec::Sum, first, rest)
            }
            Node::Mul(factors) => {
                let (negative, numerator, denominator) = self.factors(factors, rendered);
                product(negative, numerator, denominator)
            }
            Node::Pow(base, exponent) => {
                let base = rendered[*base].clone();
                let power = match &self.nodes()[*exponent] {
                    Node::Number(value) => value.to_fraction(),
                    _ => None,
                };
                match power {
                    Some((2, 1)) => product(false, vec![base.clone(), base], Vec::new()),
                    Some((-1, 1)) => product(false, Vec::new(), vec![base]),
                    Some((1, 2)) => method(base, "sqrt", None),
                    Some((-1, 2)) => product(false, Vec::new(), vec![method(base, "sqrt", None)]),
                    Some((integer, 1)) if i32::try_from(integer).is_ok() => {
                        let magnitude = lit(Literal::u128_unsuffixed(integer.unsigned_abs()));
                        method(base, "powi", Some(if integer < 0 { neg(magnitude) } else { magnitude }))
                    }
                    // Integers beyond `i32`, fractions and symbolic exponents.
                    _ => method(base, "powf", Some(rendered[*exponent].expr.clone())),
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
            match &self.nodes()[factor] {
                Node::Pow(base, exponent) if self.nodes()[*exponent] == Node::Number(Rational::integer(-1)) => {
                    denominator.push(rendered[*base].clone())
                }
                Node::Number(value) if value.is_negative() => {
                    negative = !negative;
                    if *value != Rational::integer(-1) {
                        numerator.push(literal(value));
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
        match &self.nodes()[id] {
            Node::Number(value) if value.is_negative() => Some(literal(value)),
            Node::Mul(factors)
                if !shared[id]
                    || (factors.len() == 2 && self.nodes()[factors[0]] == Node::Number(Rational::integer(-1))) =>
            {
                let (negative, numerator, denominator) = self.factors(factors, rendered);
                negative.then(|| product(false, numerator, denominator))
            }
            _ => None,
        }
    }
}

/// A function body returning one or more matrices built from `blocks` of expressions, then
/// `result`. Each block is `(name, rows, columns, entries)`; `columns` is `None` for a vector.
pub(super) fn function_body(
    names: &Names,
    blocks: &[(&str, usize, Option<usize>, Vec<&Expr>)],
    result: TokenStream,
    operations: &mut OperationCount,
) -> TokenStream {
    let all: Vec<&Expr> = blocks.iter().flat_map(|block| block.3.iter().copied()).collect();
    let (mut statements, outputs) = Body::new(names, &all).render(operations);
    let mut outputs = outputs.into_iter();
    for &(label, rows, columns, ref entries) in blocks {
        let name = format_ident!("{}", label);
        let ty = match columns {
            None => vector(rows),
            Some(columns) => matrix(rows, columns),
        };
        statements.push(parsed_statement(quote!(let mut #name = <#ty>::zeros();)));
        for (place, (entry, output)) in entries.iter().zip(outputs.by_ref()).enumerate() {
            if entry.is_zero() {
                continue;
            }
            let at = match columns {
                None => lit(index(place)),
                Some(columns) => {
                    let (row, column) = (index(place / columns.max(1)), index(place % columns.max(1)));
                    let mut pair = syn::punctuated::Punctuated::new();
                    pair.push(lit(row));
                    pair.push(lit(column));
                    syn::Expr::Tuple(syn::ExprTuple { attrs: Vec::new(), paren_token: Default::default(), elems: pair })
                }
            };
            statements.push(assignment(indexed(path(name.clone()), at), output.expr));
        }
    }
    let statements = names.splices.splice(statements);
    quote!(#statements #result)
}

/// The statements and expressions of `exprs`, sharing temporaries: the statements as one
/// placeholder for [`Splices`] (none if there are none).
pub(super) fn expressions(
    names: &Names,
    exprs: &[Expr],
    operations: &mut OperationCount,
) -> (Vec<TokenStream>, Vec<TokenStream>) {
    let refs: Vec<&Expr> = exprs.iter().collect();
    let (statements, outputs) = Body::new(names, &refs).render(operations);
    let statements = if statements.is_empty() { Vec::new() } else { vec![names.splices.splice(statements)] };
    (statements, outputs.iter().map(Code::tokens).collect())
}

/// A body evaluating one expression.
pub(super) fn scalar_body(names: &Names, expr: &Expr, operations: &mut OperationCount) -> TokenStream {
    let (statements, outputs) = expressions(names, std::slice::from_ref(expr), operations);
    quote!(#(#statements)* #(#outputs)*)
}

/// A body returning an array of expressions.
pub(super) fn array_body(names: &Names, entries: &[Expr], operations: &mut OperationCount) -> TokenStream {
    let (statements, outputs) = expressions(names, entries, operations);
    quote!(#(#statements)* [#(#outputs),*])
}

/// A matrix's entries, row by row.
pub(super) fn row_major(rows: &[Vec<Expr>]) -> Vec<Expr> {
    rows.iter().flat_map(|row| row.iter().cloned()).collect()
}

/// The body of an operating point function: `q`, `q_dot` and `u` filled in, then `result`.
pub(super) fn point_body(
    names: &Names,
    coordinates: &[Expr],
    rates: &[Expr],
    inputs: &[Expr],
    result: TokenStream,
    operations: &mut OperationCount,
) -> TokenStream {
    let blocks = [
        ("q", coordinates.len(), None, coordinates.iter().collect()),
        ("q_dot", rates.len(), None, rates.iter().collect()),
        ("u", inputs.len(), None, inputs.iter().collect()),
    ];
    function_body(names, &blocks, result, operations)
}

#[cfg(test)]
mod tests {
    use super::{index, keep_part_local_values_local, let_statement, lit, Code, Prec, Splices, SPLICE};
    use quote::{format_ident, quote};

    /// Every placeholder gets its statements, a body written into two functions gets them in
    /// both (inside a block expression too), and no placeholder is left.
    #[test]
    fn splices_fill_every_placeholder() {
        let splices = Splices::default();
        let once = splices.splice(vec![let_statement(format_ident!("a"), lit(index(1)))]);
        let twice = splices.splice(vec![let_statement(format_ident!("b"), lit(index(2)))]);
        let file: syn::File = syn::parse2(quote! {
            fn first() { #once #twice }
            fn second() -> usize { let c = { #twice 3 }; c }
        })
        .expect("the items parse");
        let text = prettyplease::unparse(&splices.fill(file));
        assert!(!text.contains(SPLICE), "{text}");
        assert_eq!(text.matches("let a = 1;").count(), 1, "{text}");
        assert_eq!(text.matches("let b = 2;").count(), 2, "{text}");
        syn::parse_file(&text).expect("the filled file parses");
    }

    /// A split body's temporary read only by the part that computes it becomes a `let` there;
    /// one read by a later part or by an output stays a field.
    #[test]
    fn part_local_temporaries_become_locals() {
        let statements = |tokens: proc_macro2::TokenStream| -> Vec<syn::Stmt> {
            syn::parse2::<syn::Block>(quote!({ #tokens })).expect("the statements parse").stmts
        };
        let mut parts = vec![
            statements(quote! {
                tmp.x = q[0] * q[1];
                tmp.square = tmp.x * tmp.x;
                tmp.y = tmp.square + 1.0;
                tmp.z = q[2].sin();
            }),
            statements(quote! {
                tmp.w = tmp.y - tmp.z;
                tmp.v = tmp.w * tmp.w;
            }),
        ];
        let fields = ["x", "square", "y", "z", "w", "v"].map(|name| format_ident!("{}", name));
        let fields: Vec<(usize, proc_macro2::Ident)> =
            fields.into_iter().enumerate().map(|(at, name)| (usize::from(at >= 4), name)).collect();
        let output = syn::parse2(quote!(tmp.v + tmp.x)).expect("the output parses");
        let mut outputs = vec![Code { expr: output, prec: Prec::Sum, literal: false }];
        let kept = keep_part_local_values_local(&mut parts, fields, &mut outputs);
        let kept: Vec<String> = kept.iter().map(ToString::to_string).collect();
        assert_eq!(kept, ["x", "y", "z", "v"]);
        let text = |part: &[syn::Stmt]| quote!(#(#part)*).to_string();
        assert_eq!(
            text(&parts[0]),
            quote! {
                tmp.x = q[0] * q[1];
                let square = tmp.x * tmp.x;
                tmp.y = square + 1.0;
                tmp.z = q[2].sin();
            }
            .to_string()
        );
        assert_eq!(
            text(&parts[1]),
            quote! {
                let w = tmp.y - tmp.z;
                tmp.v = w * w;
            }
            .to_string()
        );
    }
}
