//! Lowering expressions: resolving the names of one `syn` expression in the model's scope,
//! checking the symbols its place allows, into a scalar [`Expr`] or a [`Value`] of the 3-D
//! kinematics. Errors are collected in a [`Ctxt`], not returned.

use crate::check;
use crate::expr::{Expr, Function, Matrix, Rational, Symbol, MAX_LITERAL_DIGITS};
use proc_macro2::Span;
use quote::ToTokens;
use std::cell::RefCell;
use std::collections::BTreeMap;
use syn::spanned::Spanned;
use syn::Ident;

/// Collects errors, then reports them together (serde's `Ctxt`).
#[derive(Default)]
pub(super) struct Ctxt {
    errors: Vec<syn::Error>,
}

impl Ctxt {
    pub(super) fn error(&mut self, span: Span, message: impl Into<String>) {
        self.errors.push(syn::Error::new(span, message.into()));
    }

    /// An error over all of `tokens`: on stable Rust a macro cannot join spans, but
    /// `new_spanned` underlines from the first token to the last.
    pub(super) fn error_spanned(&mut self, tokens: impl ToTokens, message: impl Into<String>) {
        self.errors.push(syn::Error::new_spanned(tokens, message.into()));
    }

    pub(super) fn finish<T>(self, value: T) -> syn::Result<T> {
        let mut errors = self.errors.into_iter();
        match errors.next() {
            None => Ok(value),
            Some(mut first) => {
                for error in errors {
                    first.combine(error);
                }
                Err(first)
            }
        }
    }
}

/// Where an expression stands, which decides the symbols it may use.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Place {
    Definition,
    Kinetic,
    Potential,
    Dissipation,
    Force,
    OperatingPoint,
    /// A scale of the nondimensional form, or the time rate (which alone may use `t`).
    Scale,
    Group,
    Coefficient,
    Holonomic,
    Rolling,
    Period,
    Output,
}

impl Place {
    fn describe(self) -> &'static str {
        match self {
            Place::Definition => "a definition",
            Place::Kinetic => "the kinetic energy",
            Place::Potential => "the potential energy",
            Place::Dissipation => "the dissipation function",
            Place::Force => "a generalized force",
            Place::OperatingPoint => "an operating-point value",
            Place::Scale => "a nondimensional scale",
            Place::Group => "a group",
            Place::Coefficient => "a coefficient",
            Place::Holonomic => "a holonomic constraint",
            Place::Rolling => "a rolling constraint",
            Place::Period => "the period",
            Place::Output => "an output",
        }
    }
}

/// What a definition depends on, so that using it is checked like using its contents.
#[derive(Clone, Copy, Default)]
pub(super) struct Dependencies {
    pub(super) state: bool,
    pub(super) rates: bool,
    pub(super) inputs: bool,
    /// Inputs without a declared rate.
    pub(super) unprescribed_inputs: bool,
    /// Unknowns of the operating point (`l = solve(l_eq)`).
    pub(super) unknowns: bool,
}

#[derive(Default)]
pub(super) struct Scope {
    pub(super) names: BTreeMap<String, Symbol>,
    /// Vector and matrix definitions (`let rho = [p1, l + p2, p3];`): their components are
    /// scalar definitions.
    pub(super) values: BTreeMap<String, Value>,
    /// Inputs with a declared rate (`prescribed { u.dot() = … }`), which the energies may use.
    pub(super) prescribed: std::collections::BTreeSet<usize>,
    pub(super) definition_dependencies: RefCell<Vec<Dependencies>>,
    /// Each definition's value, for the time derivatives `.dot()` takes of them.
    pub(super) definition_values: RefCell<Vec<Expr>>,
    /// Each definition's name, for the names of their rates.
    pub(super) definition_names: RefCell<Vec<String>>,
    /// Each definition's values at the sample points of [`Scope::sampled`], filled in as needed.
    pub(super) definition_samples: RefCell<Vec<[f64; SAMPLE_POINTS]>>,
    /// The definitions' rates that `.dot()` made definitions of their own (`p[0].dot()`), by
    /// the index of the definition they differentiate: each rate is derived once and used by
    /// name, so a chain of definitions' rates grows with the chain, not with its nesting.
    pub(super) rate_definitions: RefCell<BTreeMap<usize, usize>>,
    /// Rate definitions made since the model's definitions were last taken
    /// ([`Scope::take_rate_definitions`]); their indices follow the model's definitions.
    pub(super) new_rate_definitions: RefCell<Vec<crate::Definition>>,
    /// The prescribed inputs' rates (`prescribed { u.dot() = … }`), by input.
    pub(super) input_rates: Vec<Option<Expr>>,
    /// `ν̇` of the independent variable, which `nu.dot()` stands for.
    pub(super) independent_rate: Option<Expr>,
}

/// The most operations a time derivative `.dot()` may have: far beyond any model's kinematics,
/// and reached at once by a chain of definitions each using the last twice.
pub(super) const MAX_DERIVATIVE_OPERATIONS: usize = 1_000_000;

/// How many points [`Scope::sampled`] evaluates at.
pub(super) const SAMPLE_POINTS: usize = 3;

/// Why an expression has no time derivative.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum RateError {
    /// This symbol has no rate (a rate, an input without a declared rate, …).
    NoRate(Symbol),
    /// The derivative is past [`MAX_DERIVATIVE_OPERATIONS`].
    TooLarge,
}

/// The definitions `expr` mentions.
fn definition_indices(expr: &Expr) -> Vec<usize> {
    let mut found = Vec::new();
    expr.visit_symbols(&mut |symbol| {
        if let Symbol::Definition(index) = symbol {
            found.push(index);
        }
    });
    found
}

impl Scope {
    /// The rate of a symbol for [`Expr::time_derivative`], with the rates of the definitions
    /// `rates` holds: a coordinate's rate, 1 for time, a prescribed input's declared rate, ν̇;
    /// the symbol that lacks one (a rate, whose derivative is an acceleration; an input without
    /// a declared rate; the analysis sections' symbols) otherwise, through definitions too.
    fn rate_of(&self, symbol: Symbol, rates: &BTreeMap<usize, Result<Expr, RateError>>) -> Result<Expr, RateError> {
        match symbol {
            Symbol::Coordinate(index) => Ok(Expr::Symbol(Symbol::Rate(index))),
            Symbol::Time => Ok(Expr::one()),
            Symbol::Parameter(_) | Symbol::Pi => Ok(Expr::zero()),
            Symbol::Definition(index) => rates.get(&index).cloned().unwrap_or(Err(RateError::NoRate(symbol))),
            Symbol::Input(index) => self.input_rates.get(index).cloned().flatten().ok_or(RateError::NoRate(symbol)),
            Symbol::Independent => self.independent_rate.clone().ok_or(RateError::NoRate(symbol)),
            _ => Err(RateError::NoRate(symbol)),
        }
    }

    /// The time derivative of `expr`, by the chain rule through the definitions it uses: each
    /// of them differentiated once, in definition order (a definition uses only earlier ones),
    /// without recursion from one to the next. A definition's rate that is more than a number
    /// or a symbol becomes a definition of its own (`p[0].dot()`), made once for the model
    /// and used by name: the rates of nested kinematics (`R_k = R_{k−1} · rotation(…)`) are
    /// then as shared as the kinematics. A rate past [`MAX_DERIVATIVE_OPERATIONS`] is an error.
    pub(super) fn time_derivative(&self, expr: &Expr) -> Result<Expr, RateError> {
        let mut needed = std::collections::BTreeSet::new();
        let mut stack: Vec<usize> = definition_indices(expr);
        while let Some(index) = stack.pop() {
            if needed.insert(index) {
                if let Some(value) = self.definition_values.borrow().get(index) {
                    stack.extend(definition_indices(value));
                }
            }
        }
        let mut rates: BTreeMap<usize, Result<Expr, RateError>> = BTreeMap::new();
        for index in needed {
            if let Some(&rate) = self.rate_definitions.borrow().get(&index) {
                rates.insert(index, Ok(Expr::Symbol(Symbol::Definition(rate))));
                continue;
            }
            let value = self.definition_values.borrow().get(index).cloned();
            let rate = match value {
                Some(value) => value.time_derivative(&|symbol| self.rate_of(symbol, &rates)).and_then(|rate| {
                    if rate.operations() > MAX_DERIVATIVE_OPERATIONS {
                        Err(RateError::TooLarge)
                    } else {
                        Ok(rate)
                    }
                }),
                None => Err(RateError::NoRate(Symbol::Definition(index))),
            };
            let rate = match rate {
                Ok(rate) if !matches!(rate, Expr::Number(_) | Expr::Symbol(_)) => Ok(self.rate_definition(index, rate)),
                other => other,
            };
            rates.insert(index, rate);
        }
        let rate = expr.time_derivative(&|symbol| self.rate_of(symbol, &rates))?;
        if rate.operations() > MAX_DERIVATIVE_OPERATIONS {
            return Err(RateError::TooLarge);
        }
        Ok(rate)
    }

    /// The values of `expr` at [`SAMPLE_POINTS`] fixed points of every symbol (through the
    /// definitions it uses), NaN where it is undefined. An expression that vanishes at all of
    /// them is zero but for an accident of measure zero, so this tells an identity written in
    /// other terms (cos² λ + sin² λ = 1) from a mistake, without a computer algebra system.
    pub(super) fn sampled(&self, expr: &Expr) -> [f64; SAMPLE_POINTS] {
        let values = self.definition_values.borrow();
        let mut samples = self.definition_samples.borrow_mut();
        fn at(samples: &[[f64; SAMPLE_POINTS]], point: usize, symbol: Symbol) -> f64 {
            match symbol {
                Symbol::Definition(index) => samples.get(index).map_or(f64::NAN, |values| values[point]),
                other => crate::expr::symbol_sample(other, point),
            }
        }
        // A definition uses only earlier ones, so in order each is evaluated once.
        while samples.len() < values.len() {
            let value = &values[samples.len()];
            let sample = std::array::from_fn(|point| value.eval(&|symbol| at(&samples, point, symbol)));
            samples.push(sample);
        }
        std::array::from_fn(|point| expr.eval(&|symbol| at(&samples, point, symbol)))
    }

    /// Makes `rate`, the rate of definition `index`, a definition of its own, and returns it.
    fn rate_definition(&self, index: usize, rate: Expr) -> Expr {
        let new = self.definition_values.borrow().len();
        let mut dependencies = self.definition_dependencies.borrow().get(index).copied().unwrap_or_default();
        dependencies.rates |= dependencies.state;
        let name = format!("{}.dot()", self.definition_names.borrow().get(index).map_or("", String::as_str));
        self.definition_dependencies.borrow_mut().push(dependencies);
        self.definition_values.borrow_mut().push(rate.clone());
        self.definition_names.borrow_mut().push(name.clone());
        self.new_rate_definitions.borrow_mut().push(crate::Definition { name, docs: String::new(), value: rate });
        self.rate_definitions.borrow_mut().insert(index, new);
        Expr::Symbol(Symbol::Definition(new))
    }

    /// The rate definitions made since the last call, to append to the model's definitions
    /// (their indices are the next ones).
    pub(super) fn take_rate_definitions(&self) -> Vec<crate::Definition> {
        std::mem::take(&mut *self.new_rate_definitions.borrow_mut())
    }

    /// Records a definition the model makes (`let`), at the next index.
    pub(super) fn push_definition(&self, name: String, value: Expr, dependencies: Dependencies) {
        self.definition_dependencies.borrow_mut().push(dependencies);
        self.definition_values.borrow_mut().push(value);
        self.definition_names.borrow_mut().push(name);
    }

    /// The name a symbol was declared with, if it has one.
    fn name_of(&self, symbol: Symbol) -> Option<String> {
        self.names.iter().find(|(_, declared)| **declared == symbol).map(|(name, _)| name.clone())
    }
}

pub(super) struct Lowering<'a> {
    scope: &'a Scope,
    ctxt: &'a mut Ctxt,
    place: Place,
    pub(super) dependencies: Dependencies,
}

impl<'a> Lowering<'a> {
    /// A lowering of expressions at `place` in `scope`, its errors collected in `ctxt`.
    pub(super) fn new(scope: &'a Scope, ctxt: &'a mut Ctxt, place: Place) -> Self {
        Lowering { scope, ctxt, place, dependencies: Dependencies::default() }
    }
}

impl Lowering<'_> {
    /// A scalar expression.
    pub(super) fn lower(&mut self, expr: &syn::Expr) -> Expr {
        let value = self.value(expr);
        self.scalar(value, expr)
    }

    fn scalar(&mut self, value: Value, expr: &syn::Expr) -> Expr {
        match value {
            Value::Scalar(scalar) => scalar,
            other => {
                self.ctxt.error_spanned(
                    expr,
                    format!("expected a scalar here, found a {}; take a component `v[0]` or `dot(a, b)`", other.kind()),
                );
                Expr::zero()
            }
        }
    }

    /// A scalar, 3-vector or 3×3-matrix expression.
    pub(super) fn value(&mut self, expr: &syn::Expr) -> Value {
        match expr {
            syn::Expr::Paren(inner) => self.value(&inner.expr),
            syn::Expr::Group(inner) => self.value(&inner.expr),
            syn::Expr::Path(path) => match path
                .path
                .get_ident()
                .and_then(|ident| self.scope.values.get(&ident.to_string()).map(|value| (ident, value.clone())))
            {
                Some((ident, value)) => {
                    // Each component is a definition: check it like one.
                    for symbol in value.components().iter().flat_map(Expr::symbols) {
                        self.check_symbol(symbol, ident, &ident.to_string());
                    }
                    value
                }
                None => Value::Scalar(self.scalar_expression(expr)),
            },
            syn::Expr::Array(array) => self.array(array),
            syn::Expr::Index(index) => self.index(index),
            syn::Expr::Unary(syn::ExprUnary { op: syn::UnOp::Neg(_), expr: operand, .. }) => {
                let value = self.value(operand);
                value.map(&|component| -component)
            }
            syn::Expr::Binary(binary)
                if matches!(
                    binary.op,
                    syn::BinOp::Add(_) | syn::BinOp::Sub(_) | syn::BinOp::Mul(_) | syn::BinOp::Div(_)
                ) =>
            {
                self.chain(expr, binary)
            }
            syn::Expr::Call(call) => match self.vector_function(call) {
                Some(value) => value,
                None => Value::Scalar(self.function_call(call)),
            },
            syn::Expr::MethodCall(call) if call.method == "dot" && !self.is_rate_of_a_name(call) => {
                self.time_derivative(call)
            }
            _ => Value::Scalar(self.scalar_expression(expr)),
        }
    }

    /// Whether `call` is `name.dot()` of a coordinate, the independent variable or a name the
    /// scope does not know (whose error [`Lowering::rate`] gives), rather than the time
    /// derivative of an expression or a definition.
    fn is_rate_of_a_name(&self, call: &syn::ExprMethodCall) -> bool {
        let syn::Expr::Path(path) = &*call.receiver else {
            return matches!(&*call.receiver, syn::Expr::MethodCall(inner) if inner.method == "dot");
        };
        let Some(ident) = path.path.get_ident() else { return true };
        let name = ident.to_string();
        !self.scope.values.contains_key(&name) && !matches!(self.scope.names.get(&name), Some(Symbol::Definition(_)))
    }

    /// `e.dot()` of a definition or an expression, scalar, vector or matrix: its total time
    /// derivative, by the chain rule through the coordinates, the prescribed inputs, time and
    /// the definitions (each differentiated once, at its `let`). An error at `.dot()` where it
    /// would hold accelerations.
    fn time_derivative(&mut self, call: &syn::ExprMethodCall) -> Value {
        if !call.args.is_empty() {
            self.ctxt.error(call.method.span(), "`.dot()` takes no arguments");
            return Value::Scalar(Expr::zero());
        }
        let value = self.value(&call.receiver);
        let mut components = Vec::new();
        for component in value.components() {
            match self.scope.time_derivative(&component) {
                Ok(rate) => components.push(rate),
                Err(RateError::TooLarge) => {
                    self.ctxt.error(call.method.span(), format!("cannot take `.dot()` here: the derivative would have more than {MAX_DERIVATIVE_OPERATIONS} operations (a chain of definitions each using the one before more than once?)"));
                    return Value::Scalar(Expr::zero());
                }
                Err(RateError::NoRate(symbol)) => {
                    let why = match symbol {
                        Symbol::Input(index) => format!(
                            "the input `{}` has no declared rate (declare it: `prescribed {{ {0}.dot() = … }}`)",
                            self.scope.name_of(symbol).unwrap_or_else(|| format!("u{index}"))
                        ),
                        Symbol::Rate(_) => {
                            "it holds rates, whose derivatives are accelerations, which the equations of motion supply; differentiate positions and orientations, not velocities".to_string()
                        }
                        _ => format!("`{}` has no rate", self.scope.name_of(symbol).unwrap_or_else(|| "a symbol".into())),
                    };
                    self.ctxt.error(call.method.span(), format!("cannot take `.dot()` here: {why}"));
                    return Value::Scalar(Expr::zero());
                }
            }
        }
        let name = format!("{}.dot()", call.receiver.to_token_stream());
        for symbol in components.iter().flat_map(Expr::symbols) {
            self.check_symbol(symbol, call, &name);
        }
        value.with_components(&components)
    }

    /// A chain `a + b - c …` or `a * b / c …` of one precedence level. syn builds it left-deep,
    /// one level per operator, so it is walked in a loop (a sum of many thousand terms must
    /// not recurse that deep), and all-scalar chains become one flat sum or product.
    fn chain(&mut self, expr: &syn::Expr, binary: &syn::ExprBinary) -> Value {
        let additive = |op: &syn::BinOp| matches!(op, syn::BinOp::Add(_) | syn::BinOp::Sub(_));
        let multiplicative = |op: &syn::BinOp| matches!(op, syn::BinOp::Mul(_) | syn::BinOp::Div(_));
        let is_additive = additive(&binary.op);
        let mut operands: Vec<(syn::BinOp, &syn::Expr)> = Vec::new();
        let mut leftmost = expr;
        while let syn::Expr::Binary(inner) = leftmost {
            if (is_additive && additive(&inner.op)) || (!is_additive && multiplicative(&inner.op)) {
                operands.push((inner.op, &inner.right));
                leftmost = &inner.left;
            } else {
                break;
            }
        }
        operands.reverse();
        let first = self.value(leftmost);
        let rest: Vec<(syn::BinOp, &syn::Expr, Value)> =
            operands.into_iter().map(|(op, operand)| (op, operand, self.value(operand))).collect();
        for (op, operand, value) in &rest {
            if matches!(op, syn::BinOp::Div(_)) && matches!(value, Value::Scalar(divisor) if divisor.is_zero()) {
                self.ctxt.error_spanned(operand, "division by zero");
                return Value::Scalar(Expr::zero());
            }
        }
        if matches!(first, Value::Scalar(_)) && rest.iter().all(|(_, _, value)| matches!(value, Value::Scalar(_))) {
            let scalar = |value: Value| match value {
                Value::Scalar(scalar) => scalar,
                _ => Expr::zero(),
            };
            let mut items = vec![scalar(first)];
            for (op, _, value) in rest {
                let value = scalar(value);
                items.push(match op {
                    syn::BinOp::Sub(_) => -value,
                    syn::BinOp::Div(_) => Expr::one() / value,
                    _ => value,
                });
            }
            return Value::Scalar(if is_additive { Expr::sum(items) } else { Expr::product(items) });
        }
        let mut value = first;
        for (op, _, right) in rest {
            value = match Value::binary(value, op, right) {
                Ok(value) => value,
                Err(message) => {
                    self.ctxt.error_spanned(expr, message);
                    return Value::Scalar(Expr::zero());
                }
            };
        }
        value
    }

    fn scalar_expression(&mut self, expr: &syn::Expr) -> Expr {
        match expr {
            syn::Expr::Lit(literal) => self.literal(literal),
            syn::Expr::Path(path) => match path.path.get_ident() {
                Some(ident) if path.qself.is_none() => self.identifier(ident),
                _ => self.unsupported(expr, "a path; use plain names declared in the model"),
            },
            syn::Expr::Unary(syn::ExprUnary { op: syn::UnOp::Neg(_), expr: operand, .. }) => -self.lower(operand),
            syn::Expr::Binary(binary) => {
                let left = self.lower(&binary.left);
                let right = self.lower(&binary.right);
                match binary.op {
                    syn::BinOp::Add(_) => left + right,
                    syn::BinOp::Sub(_) => left - right,
                    syn::BinOp::Mul(_) => left * right,
                    syn::BinOp::Div(_) => left / right,
                    syn::BinOp::BitXor(_) => {
                        self.ctxt.error(
                            binary.op.span(),
                            "`^` is exclusive or in Rust, not a power; write `x.powi(2)` or `x.powf(y)`",
                        );
                        Expr::zero()
                    }
                    other => {
                        self.ctxt.error(
                            other.span(),
                            format!(
                                "unsupported operator `{}`; expressions use `+ - * /` and powers `x.powi(n)`",
                                other.to_token_stream()
                            ),
                        );
                        Expr::zero()
                    }
                }
            }
            syn::Expr::MethodCall(call) => self.method_call(call),
            syn::Expr::Call(call) => self.function_call(call),
            _ => self.unsupported(expr, "this expression"),
        }
    }

    fn unsupported(&mut self, expr: &syn::Expr, what: &str) -> Expr {
        self.ctxt.error_spanned(expr, format!("unsupported in a model expression: {what}"));
        Expr::zero()
    }

    fn literal(&mut self, literal: &syn::ExprLit) -> Expr {
        let parsed = match &literal.lit {
            syn::Lit::Int(int) if int.suffix().is_empty() => Rational::parse_decimal(int.base10_digits()),
            syn::Lit::Float(float) if float.suffix().is_empty() => Rational::parse_decimal(float.base10_digits()),
            syn::Lit::Int(_) | syn::Lit::Float(_) => {
                self.ctxt.error(literal.span(), "numbers in a model are exact and take no type suffix");
                return Expr::zero();
            }
            _ => {
                self.ctxt.error(literal.span(), "only numeric literals can appear in a model expression");
                return Expr::zero();
            }
        };
        match parsed {
            Some(value) => Expr::Number(value),
            None => {
                self.ctxt.error(
                    literal.span(),
                    format!(
                        "number has too many digits or too large an exponent to represent exactly (at most {MAX_LITERAL_DIGITS} digits, within 10^±{MAX_LITERAL_DIGITS})"
                    ),
                );
                Expr::zero()
            }
        }
    }

    fn identifier(&mut self, ident: &Ident) -> Expr {
        let name = ident.to_string();
        let symbol = match name.as_str() {
            "t" => Symbol::Time,
            "pi" => Symbol::Pi,
            _ => match self.scope.names.get(&name) {
                Some(symbol) => *symbol,
                None => {
                    let hint = if check::is_reserved(&name) {
                        "; functions are called, e.g. `sin(x)` or `x.sin()`"
                    } else {
                        ""
                    };
                    self.ctxt.error(ident.span(), format!("unknown identifier `{name}`: declare it under `coordinates`, `parameters` or `inputs`, or define it with `let` before this use{hint}"));
                    return Expr::zero();
                }
            },
        };
        self.check_symbol(symbol, ident, &name);
        Expr::Symbol(symbol)
    }

    fn check_symbol(&mut self, symbol: Symbol, tokens: &dyn ToTokens, name: &str) {
        let dependencies = match symbol {
            Symbol::Coordinate(_) | Symbol::Time => Dependencies { state: true, ..Default::default() },
            Symbol::Rate(_) => Dependencies { state: true, rates: true, ..Default::default() },
            Symbol::Input(index) => Dependencies {
                inputs: true,
                unprescribed_inputs: !self.scope.prescribed.contains(&index),
                ..Default::default()
            },
            Symbol::Definition(index) => {
                self.scope.definition_dependencies.borrow().get(index).copied().unwrap_or_default()
            }
            Symbol::Unknown(_) => Dependencies { unknowns: true, ..Default::default() },
            Symbol::Parameter(_) | Symbol::Pi | Symbol::Group(_) | Symbol::Coefficient(_) | Symbol::Entry(..) => {
                Dependencies::default()
            }
            Symbol::Independent | Symbol::Acceleration(_) | Symbol::Shared(_) => {
                Dependencies { state: true, ..Default::default() }
            }
        };
        let place = self.place.describe();
        let unprescribed = match symbol {
            Symbol::Input(index) => !self.scope.prescribed.contains(&index),
            Symbol::Definition(_) => dependencies.unprescribed_inputs,
            _ => false,
        };
        if unprescribed && matches!(self.place, Place::Kinetic | Place::Potential | Place::Dissipation) {
            self.ctxt.error_spanned(tokens.to_token_stream(), format!("{place} cannot depend on inputs (`{name}`); inputs enter through `forces`, or declare the input's rate under `prescribed`"));
        }
        if dependencies.inputs && matches!(self.place, Place::Holonomic | Place::Rolling) {
            self.ctxt.error_spanned(
                tokens.to_token_stream(),
                format!(
                    "{place} cannot depend on inputs (`{name}`); it may depend on the coordinates, parameters and `t`"
                ),
            );
        }
        if dependencies.rates && self.place == Place::Holonomic {
            self.ctxt.error_spanned(tokens.to_token_stream(), format!("a holonomic constraint depends on the coordinates and `t` only (`{name}`); a constraint linear in the rates belongs in `rolling`"));
        }
        if matches!(symbol, Symbol::Acceleration(_)) && self.place == Place::Output {
            self.ctxt.error_spanned(tokens.to_token_stream(), format!("an output is a function of the state (`{name}`): it may depend on the coordinates, their rates, the inputs, the parameters and `t`, not on accelerations"));
        }
        if dependencies.rates && self.place == Place::Potential {
            self.ctxt.error_spanned(tokens.to_token_stream(), format!("the potential energy cannot depend on rates (`{name}`); put velocity-dependent terms in `kinetic` or `forces`"));
        }
        if dependencies.state
            && matches!(
                self.place,
                Place::OperatingPoint | Place::Scale | Place::Group | Place::Coefficient | Place::Period
            )
            && !(self.place == Place::Scale && matches!(symbol, Symbol::Time | Symbol::Independent))
        {
            self.ctxt.error_spanned(
                tokens.to_token_stream(),
                format!("{place} must be a constant: it cannot depend on coordinates, rates or time (`{name}`)"),
            );
        }
        let constant = matches!(
            self.place,
            Place::OperatingPoint | Place::Scale | Place::Group | Place::Coefficient | Place::Period
        );
        if dependencies.inputs && constant {
            self.ctxt.error_spanned(
                tokens.to_token_stream(),
                format!("{place} must be a constant: it cannot depend on inputs (`{name}`)"),
            );
        }
        if dependencies.unknowns
            && !matches!(self.place, Place::Definition | Place::Scale | Place::Group | Place::Coefficient)
        {
            self.ctxt.error_spanned(tokens.to_token_stream(), format!("{place} cannot use the operating point's unknown (`{name}`): it is solved from the equations of motion, so only the analysis sections (`nondimensional`, `groups`, `coefficients`) may use it"));
        }
        self.dependencies.state |= dependencies.state;
        self.dependencies.unknowns |= dependencies.unknowns;
        self.dependencies.rates |= dependencies.rates;
        self.dependencies.inputs |= dependencies.inputs;
        self.dependencies.unprescribed_inputs |= dependencies.unprescribed_inputs;
    }

    fn method_call(&mut self, call: &syn::ExprMethodCall) -> Expr {
        let method = call.method.to_string();
        let arguments: Vec<&syn::Expr> = call.args.iter().collect();
        let arity = |this: &mut Self, expected: usize| {
            if arguments.len() != expected {
                this.ctxt.error(
                    call.method.span(),
                    format!("`.{method}()` takes {expected} argument{}", if expected == 1 { "" } else { "s" }),
                );
                false
            } else {
                true
            }
        };
        match method.as_str() {
            "dot" => {
                if !arity(self, 0) {
                    return Expr::zero();
                }
                if self.is_rate_of_a_name(call) {
                    return self.rate(call);
                }
                let value = self.time_derivative(call);
                self.scalar(value, &syn::Expr::MethodCall(call.clone()))
            }
            "ddot" => {
                self.acceleration(call.method.span());
                Expr::zero()
            }
            "sqrt" => {
                let receiver = self.lower(&call.receiver);
                if arity(self, 0) {
                    receiver.sqrt()
                } else {
                    Expr::zero()
                }
            }
            "powi" | "powf" | "pow" => {
                let receiver = self.lower(&call.receiver);
                if !arity(self, 1) {
                    return Expr::zero();
                }
                let exponent = self.lower(arguments[0]);
                self.power(receiver, exponent, call.method.span())
            }
            name => match Function::ALL.iter().find(|function| function.name() == name) {
                Some(function) => {
                    let receiver = self.lower(&call.receiver);
                    if arity(self, 0) {
                        receiver.call(*function)
                    } else {
                        Expr::zero()
                    }
                }
                None => {
                    self.ctxt.error(call.method.span(), unsupported_function(name));
                    Expr::zero()
                }
            },
        }
    }

    /// `base ^ exponent`, with zero to a negative power an error (it is a division by zero).
    fn power(&mut self, base: Expr, exponent: Expr, span: Span) -> Expr {
        if base.is_zero() && matches!(&exponent, Expr::Number(value) if value.is_negative()) {
            self.ctxt.error(span, "division by zero: zero to a negative power");
            return Expr::zero();
        }
        base.pow(exponent)
    }

    fn rate(&mut self, call: &syn::ExprMethodCall) -> Expr {
        let receiver = match &*call.receiver {
            syn::Expr::Path(path) => path.path.get_ident().cloned(),
            syn::Expr::MethodCall(inner) if inner.method == "dot" => {
                self.acceleration(call.method.span());
                return Expr::zero();
            }
            _ => None,
        };
        let Some(ident) = receiver else {
            self.ctxt.error(call.receiver.span(), "`.dot()` applies to a generalized coordinate, e.g. `theta.dot()`");
            return Expr::zero();
        };
        match self.scope.names.get(&ident.to_string()) {
            Some(Symbol::Coordinate(index)) => {
                let symbol = Symbol::Rate(*index);
                self.check_symbol(symbol, call, &format!("{ident}.dot()"));
                Expr::Symbol(symbol)
            }
            Some(Symbol::Independent) => match &self.scope.independent_rate {
                Some(rate) => {
                    self.check_symbol(Symbol::Independent, call, &format!("{ident}.dot()"));
                    rate.clone()
                }
                None => Expr::zero(),
            },
            Some(_) => {
                self.ctxt.error(
                    ident.span(),
                    format!("`{ident}` is not a generalized coordinate, so it has no rate `.dot()`"),
                );
                Expr::zero()
            }
            None if check::is_reserved(&ident.to_string()) => {
                self.ctxt.error(
                    ident.span(),
                    format!("`{ident}` is not a generalized coordinate, so it has no rate `.dot()`"),
                );
                Expr::zero()
            }
            None => self.identifier(&ident),
        }
    }

    fn acceleration(&mut self, span: Span) {
        let place = self.place.describe();
        self.ctxt.error(span, format!("accelerations cannot appear in {place}: the equations of motion supply them; use coordinates and rates `q.dot()` only"));
    }

    fn function_call(&mut self, call: &syn::ExprCall) -> Expr {
        let name = match &*call.func {
            syn::Expr::Path(path) => path.path.get_ident().map(|ident| ident.to_string()),
            _ => None,
        };
        let Some(name) = name else {
            return self.unsupported(&call.func, "a call of something other than a named function");
        };
        if let Some(matrix) =
            [Matrix::Mass, Matrix::Damping, Matrix::Stiffness].into_iter().find(|matrix| matrix.name() == name)
        {
            return self.entry(call, matrix);
        }
        let arguments: Vec<Expr> = call.args.iter().map(|argument| self.lower(argument)).collect();
        let expected = if name == "pow" { 2 } else { 1 };
        let known = name == "pow" || name == "sqrt" || Function::ALL.iter().any(|function| function.name() == name);
        if !known {
            self.ctxt.error(call.func.span(), unsupported_function(&name));
            return Expr::zero();
        }
        if arguments.len() != expected {
            self.ctxt.error(
                call.func.span(),
                format!("`{name}` takes {expected} argument{}", if expected == 1 { "" } else { "s" }),
            );
            return Expr::zero();
        }
        let mut arguments = arguments.into_iter();
        let first = arguments.next().unwrap_or_else(Expr::zero);
        match name.as_str() {
            "pow" => {
                let exponent = arguments.next().unwrap_or_else(Expr::zero);
                self.power(first, exponent, call.func.span())
            }
            "sqrt" => first.sqrt(),
            _ => match Function::ALL.iter().find(|function| function.name() == name) {
                Some(function) => first.call(*function),
                None => Expr::zero(),
            },
        }
    }
}

impl Lowering<'_> {
    /// `mass(row, column)`, `damping(…)`, `stiffness(…)`: an entry of the linear equations.
    fn entry(&mut self, call: &syn::ExprCall, matrix: Matrix) -> Expr {
        let name = matrix.name();
        if self.place != Place::Coefficient {
            self.ctxt.error(call.func.span(), format!("`{name}(row, column)` names an entry of the linear equations; it can appear only under `coefficients`"));
            return Expr::zero();
        }
        let mut indices = Vec::new();
        for argument in &call.args {
            let coordinate = match argument {
                syn::Expr::Path(path) => {
                    path.path.get_ident().and_then(|ident| match self.scope.names.get(&ident.to_string()) {
                        Some(Symbol::Coordinate(index)) => Some(*index),
                        _ => None,
                    })
                }
                _ => None,
            };
            match coordinate {
                Some(index) => indices.push(index),
                None => self.ctxt.error_spanned(argument, format!("`{name}(row, column)` takes two generalized coordinates: the equation (row) and the coordinate (column)")),
            }
        }
        if call.args.len() != 2 {
            self.ctxt
                .error(call.func.span(), format!("`{name}` takes 2 arguments, the row and the column coordinates"));
            return Expr::zero();
        }
        match indices[..] {
            [row, column] => Expr::Symbol(Symbol::Entry(matrix, row, column)),
            _ => Expr::zero(),
        }
    }
}

/// A value of the model language's 3-D kinematics: a scalar, a 3-vector or a 3×3 matrix (rows).
#[derive(Clone, Debug)]
// Values live only while one expression is lowered; boxing the matrix would buy nothing.
#[allow(clippy::large_enum_variant)]
pub(super) enum Value {
    Scalar(Expr),
    Vector([Expr; 3]),
    Matrix([[Expr; 3]; 3]),
}

impl Value {
    fn kind(&self) -> &'static str {
        match self {
            Value::Scalar(_) => "scalar",
            Value::Vector(_) => "3-vector",
            Value::Matrix(_) => "3×3 matrix",
        }
    }

    pub(super) fn components(&self) -> Vec<Expr> {
        match self {
            Value::Scalar(scalar) => vec![scalar.clone()],
            Value::Vector(vector) => vector.to_vec(),
            Value::Matrix(matrix) => matrix.iter().flatten().cloned().collect(),
        }
    }

    /// The suffixes that name the components of a vector or matrix definition, in the order of
    /// [`Value::components`]: `[0]`, or `[0][1]` for row 0, column 1.
    pub(super) fn component_suffixes(&self) -> Vec<String> {
        match self {
            Value::Vector(_) => (0..3).map(|i| format!("[{i}]")).collect(),
            _ => (0..3).flat_map(|i| (0..3).map(move |j| format!("[{i}][{j}]"))).collect(),
        }
    }

    /// A vector or matrix like this one, of `components` in the order of
    /// [`Value::components`].
    pub(super) fn with_components(&self, components: &[Expr]) -> Value {
        match self {
            Value::Scalar(_) => Value::Scalar(components[0].clone()),
            Value::Vector(_) => Value::Vector([components[0].clone(), components[1].clone(), components[2].clone()]),
            _ => Value::Matrix(
                [0, 1, 2]
                    .map(|i| [components[3 * i].clone(), components[3 * i + 1].clone(), components[3 * i + 2].clone()]),
            ),
        }
    }

    fn map(self, function: &dyn Fn(Expr) -> Expr) -> Value {
        match self {
            Value::Scalar(scalar) => Value::Scalar(function(scalar)),
            Value::Vector(vector) => Value::Vector(vector.map(function)),
            Value::Matrix(matrix) => Value::Matrix(matrix.map(|row| row.map(function))),
        }
    }

    fn binary(left: Value, op: syn::BinOp, right: Value) -> Result<Value, String> {
        use crate::space;
        let (left_kind, right_kind) = (left.kind(), right.kind());
        let mismatch = |symbol: &str| format!("cannot apply `{symbol}` to a {left_kind} and a {right_kind}");
        Ok(match (op, left, right) {
            (syn::BinOp::Add(_), Value::Scalar(a), Value::Scalar(b)) => Value::Scalar(a + b),
            (syn::BinOp::Sub(_), Value::Scalar(a), Value::Scalar(b)) => Value::Scalar(a - b),
            (syn::BinOp::Mul(_), Value::Scalar(a), Value::Scalar(b)) => Value::Scalar(a * b),
            (syn::BinOp::Div(_), Value::Scalar(a), Value::Scalar(b)) => Value::Scalar(a / b),
            (syn::BinOp::Add(_), Value::Vector(a), Value::Vector(b)) => Value::Vector(space::add(&a, &b)),
            (syn::BinOp::Sub(_), Value::Vector(a), Value::Vector(b)) => Value::Vector(space::sub(&a, &b)),
            (syn::BinOp::Add(_), Value::Matrix(a), Value::Matrix(b)) => {
                Value::Matrix([0, 1, 2].map(|i| space::add(&a[i], &b[i])))
            }
            (syn::BinOp::Sub(_), Value::Matrix(a), Value::Matrix(b)) => {
                Value::Matrix([0, 1, 2].map(|i| space::sub(&a[i], &b[i])))
            }
            (syn::BinOp::Mul(_), Value::Scalar(a), value) | (syn::BinOp::Mul(_), value, Value::Scalar(a)) => {
                value.map(&|component| a.clone() * component)
            }
            (syn::BinOp::Div(_), value, Value::Scalar(a)) => value.map(&|component| component / a.clone()),
            (syn::BinOp::Mul(_), Value::Matrix(a), Value::Vector(b)) => Value::Vector(space::apply(&a, &b)),
            (syn::BinOp::Mul(_), Value::Matrix(a), Value::Matrix(b)) => Value::Matrix(space::multiply(&a, &b)),
            (syn::BinOp::Mul(_), Value::Vector(_), Value::Vector(_)) => {
                return Err("`*` of two vectors is ambiguous; write `dot(a, b)` or `cross(a, b)`".into())
            }
            (syn::BinOp::Add(_), ..) => return Err(mismatch("+")),
            (syn::BinOp::Sub(_), ..) => return Err(mismatch("-")),
            (syn::BinOp::Mul(_), ..) => return Err(mismatch("*")),
            _ => return Err(mismatch("/")),
        })
    }
}

/// The functions of the 3-D kinematics, with their arities.
const VECTOR_FUNCTIONS: [(&str, usize, &str); 31] = [
    ("small_rotation", 3, "small_rotation(a, b, c): the direction cosines 1 + [θ×] of a small rotation, first order in the angles"),
    ("rotation_x", 1, "rotation_x(angle): the direction cosines of a frame turned by `angle` about the first axis (any expression)"),
    ("rotation_y", 1, "rotation_y(angle): the same about the second axis"),
    ("rotation_z", 1, "rotation_z(angle): the same about the third axis"),
    ("rotation_about", 2, "rotation_about(axis, angle): the direction cosines of a turn by `angle` about the direction of `axis`, divided by its length unless it is a unit vector (Rodrigues: 1 + sin θ [k×] + (1 − cos θ) [k×]²)"),
    ("rotation_132", 3, "rotation_132(a, b, c): the direction cosines of body-fixed 1-3-2 angles (any expressions)"),
    ("rotation_213", 3, "rotation_213(a, b, c): body-fixed 2-1-3 angles"),
    ("rotation_231", 3, "rotation_231(a, b, c): body-fixed 2-3-1 angles"),
    ("rotation_312", 3, "rotation_312(a, b, c): body-fixed 3-1-2 angles"),
    ("rotation_121", 3, "rotation_121(a, b, c): body-fixed 1-2-1 (Euler) angles"),
    ("rotation_131", 3, "rotation_131(a, b, c): body-fixed 1-3-1 angles"),
    ("rotation_212", 3, "rotation_212(a, b, c): body-fixed 2-1-2 angles"),
    ("rotation_232", 3, "rotation_232(a, b, c): body-fixed 2-3-2 angles"),
    ("rotation_313", 3, "rotation_313(a, b, c): body-fixed 3-1-3 angles (the classical Euler angles)"),
    ("rotation_323", 3, "rotation_323(a, b, c): body-fixed 3-2-3 angles"),
    ("angular_velocity", 1, "angular_velocity(r): the angular velocity of the frame of the rotation matrix `r` on its own (body) axes, the vee of rᵀ ṙ"),
    ("reference_angular_velocity", 1, "reference_angular_velocity(r): the same on the reference axes, the vee of ṙ rᵀ"),
    ("body_kinetic", 4, "body_kinetic(mass, inertia, centre, orientation): a rigid body's kinetic energy ½ m |ċ|² + ½ ωᵀ I ω, with I its 3×3 inertia about its centre on its own axes, c its centre's position and ω the angular velocity of its rotation matrix on its axes"),
    ("point_kinetic", 2, "point_kinetic(mass, position): a particle's kinetic energy ½ m |ṗ|²"),
    ("uniform_gravity_potential", 3, "uniform_gravity_potential(mass, gravity, position): −m g · p, the potential of a mass at `position` in the uniform field `gravity` (a 3-vector, e.g. [0, 0, -g])"),
    ("dot", 2, "dot(a, b): the scalar product of two vectors"),
    ("cross", 2, "cross(a, b): the vector product"),
    ("transpose", 1, "transpose(m)"),
    ("diag", 3, "diag(a, b, c): a diagonal matrix, e.g. an inertia tensor on principal axes"),
    ("rotation_123", 3, "rotation_123(q1, q2, q3): the direction cosines C_ij = reference_i · body_j of body-fixed 1-2-3 angles"),
    ("rotation_321", 3, "rotation_321(q1, q2, q3): the same for body-fixed 3-2-1 angles"),
    ("angular_velocity_123", 3, "angular_velocity_123(q1, q2, q3): the angular velocity on the body's axes from three coordinates' rates, body-fixed 1-2-3"),
    ("angular_velocity_321", 3, "angular_velocity_321(q1, q2, q3): the same for body-fixed 3-2-1 angles"),
    ("tidal_force", 5, "tidal_force(gm, radius, vertical, offset, mass): the central-gravity force less its value at the system's mass centre, first order in offset/radius"),
    ("gravity_torque", 5, "gravity_torque(gm, radius, vertical, offset, inertia): the central-gravity torque about the body's mass centre, first order in offset/radius"),
    ("gravity_potential", 6, "gravity_potential(gm, radius, vertical, offset, mass, inertia): the central-gravity potential to the same order"),
];

impl Lowering<'_> {
    fn array(&mut self, array: &syn::ExprArray) -> Value {
        let elements: Vec<Value> = array.elems.iter().map(|element| self.value(element)).collect();
        if elements.len() != 3 {
            self.ctxt.error_spanned(array, "a vector has three components `[x, y, z]`, a matrix three rows");
            return Value::Scalar(Expr::zero());
        }
        let scalars: Vec<Expr> = elements
            .iter()
            .filter_map(|value| if let Value::Scalar(scalar) = value { Some(scalar.clone()) } else { None })
            .collect();
        let rows: Vec<[Expr; 3]> = elements
            .iter()
            .filter_map(|value| if let Value::Vector(row) = value { Some(row.clone()) } else { None })
            .collect();
        match (scalars.len(), rows.len()) {
            (3, _) => Value::Vector([scalars[0].clone(), scalars[1].clone(), scalars[2].clone()]),
            (_, 3) => Value::Matrix([rows[0].clone(), rows[1].clone(), rows[2].clone()]),
            _ => {
                self.ctxt.error_spanned(
                    array,
                    "the components of `[…]` must be all scalars (a vector) or all vectors (the rows of a matrix)",
                );
                Value::Scalar(Expr::zero())
            }
        }
    }

    fn index(&mut self, index: &syn::ExprIndex) -> Value {
        let value = self.value(&index.expr);
        let position = match &*index.index {
            syn::Expr::Lit(syn::ExprLit { lit: syn::Lit::Int(int), .. }) => {
                int.base10_parse::<usize>().ok().filter(|position| *position < 3)
            }
            _ => None,
        };
        let Some(position) = position else {
            self.ctxt.error_spanned(&index.index, "an index is a literal 0, 1 or 2");
            return Value::Scalar(Expr::zero());
        };
        match value {
            Value::Vector(vector) => Value::Scalar(vector[position].clone()),
            Value::Matrix(matrix) => Value::Vector(matrix[position].clone()),
            Value::Scalar(_) => {
                self.ctxt.error_spanned(&index.expr, "only a vector or a matrix can be indexed");
                Value::Scalar(Expr::zero())
            }
        }
    }

    /// The coordinate a kinematics function's angle argument names, or an error.
    fn angle_coordinate(&mut self, argument: &syn::Expr, function: &str) -> Option<usize> {
        let coordinate = match argument {
            syn::Expr::Path(path) => {
                path.path.get_ident().and_then(|ident| match self.scope.names.get(&ident.to_string()) {
                    Some(Symbol::Coordinate(index)) => Some(*index),
                    _ => None,
                })
            }
            _ => None,
        };
        if coordinate.is_none() {
            self.ctxt
                .error_spanned(argument, format!("`{function}` takes generalized coordinates, whose rates it uses"));
        }
        coordinate
    }

    /// A call of one of [`VECTOR_FUNCTIONS`], or `None` for a scalar function.
    fn vector_function(&mut self, call: &syn::ExprCall) -> Option<Value> {
        use crate::space;
        let name = match &*call.func {
            syn::Expr::Path(path) => path.path.get_ident()?.to_string(),
            _ => return None,
        };
        let (_, arity, usage) = VECTOR_FUNCTIONS.iter().find(|(candidate, ..)| *candidate == name)?;
        let arguments: Vec<&syn::Expr> = call.args.iter().collect();
        if arguments.len() != *arity {
            self.ctxt.error(call.func.span(), format!("`{name}` takes {arity} arguments: {usage}"));
            return Some(Value::Scalar(Expr::zero()));
        }
        if let Some(sequence) = name.strip_prefix("rotation_").and_then(sequence_of) {
            // Any scalar expressions: the angles need not be coordinates.
            let angles: Vec<Expr> = arguments.iter().map(|argument| self.lower(argument)).collect();
            return Some(Value::Matrix(space::body_fixed(
                sequence,
                &[angles[0].clone(), angles[1].clone(), angles[2].clone()],
            )));
        }
        if let Some(axis) = name.strip_prefix("rotation_").and_then(axis_of) {
            let angle = self.lower(arguments[0]);
            return Some(Value::Matrix(space::rotation(axis, &angle)));
        }
        if name == "rotation_about" {
            return Some(self.rotation_about(arguments[0], arguments[1]));
        }
        if name == "angular_velocity" || name == "reference_angular_velocity" {
            let rotation = self.value(arguments[0]);
            let Value::Matrix(rotation) = rotation else {
                self.ctxt.error_spanned(
                    arguments[0],
                    format!("`{name}` takes a 3×3 rotation matrix, given a {}", rotation.kind()),
                );
                return Some(Value::Scalar(Expr::zero()));
            };
            let rate = self.matrix_rate(&rotation, arguments[0], &name)?;
            let skew = if name == "angular_velocity" {
                space::multiply(&space::transpose(&rotation), &rate)
            } else {
                space::multiply(&rate, &space::transpose(&rotation))
            };
            let omega = space::vee(&skew);
            let text = format!("{}", call.to_token_stream());
            for symbol in omega.iter().flat_map(Expr::symbols) {
                self.check_symbol(symbol, call, &text);
            }
            return Some(Value::Vector(omega));
        }
        if name == "body_kinetic" || name == "point_kinetic" {
            return Some(self.kinetic_energy(call, &name, &arguments));
        }
        if name.starts_with("angular_velocity") || name.starts_with("rotation") {
            let sequence = if name.ends_with("123") { space::XYZ } else { space::ZYX };
            let coordinates: Vec<usize> =
                arguments.iter().filter_map(|argument| self.angle_coordinate(argument, &name)).collect();
            if coordinates.len() != 3 {
                return Some(Value::Scalar(Expr::zero()));
            }
            let angles = [0, 1, 2].map(|i| Expr::Symbol(Symbol::Coordinate(coordinates[i])));
            for (argument, &index) in arguments.iter().zip(&coordinates) {
                self.check_symbol(Symbol::Coordinate(index), argument, &argument.to_token_stream().to_string());
            }
            if name.starts_with("rotation") {
                return Some(Value::Matrix(space::body_fixed(sequence, &angles)));
            }
            for (argument, &index) in arguments.iter().zip(&coordinates) {
                self.check_symbol(Symbol::Rate(index), argument, &format!("{}.dot()", argument.to_token_stream()));
            }
            let rates = [0, 1, 2].map(|i| Expr::Symbol(Symbol::Rate(coordinates[i])));
            return Some(Value::Vector(space::angular_velocity(sequence, &angles, &rates)));
        }
        let values: Vec<Value> = arguments.iter().map(|argument| self.value(argument)).collect();
        let mut scalars = Vec::new();
        let mut vectors = Vec::new();
        let mut matrices = Vec::new();
        for value in &values {
            match value {
                Value::Scalar(scalar) => scalars.push(scalar.clone()),
                Value::Vector(vector) => vectors.push(vector.clone()),
                Value::Matrix(matrix) => matrices.push(matrix.clone()),
            }
        }
        let kinds: Vec<&str> = values.iter().map(Value::kind).collect();
        let expected: &[&str] = match name.as_str() {
            "dot" | "cross" => &["3-vector", "3-vector"],
            "transpose" => &["3×3 matrix"],
            "small_rotation" => &["scalar", "scalar", "scalar"],
            "diag" => &["scalar", "scalar", "scalar"],
            "tidal_force" => &["scalar", "scalar", "3-vector", "3-vector", "scalar"],
            "gravity_torque" => &["scalar", "scalar", "3-vector", "3-vector", "3×3 matrix"],
            "uniform_gravity_potential" => &["scalar", "3-vector", "3-vector"],
            _ => &["scalar", "scalar", "3-vector", "3-vector", "scalar", "3×3 matrix"],
        };
        if kinds != expected {
            self.ctxt.error_spanned(
                call,
                format!("`{name}` takes ({}), given ({}): {usage}", expected.join(", "), kinds.join(", ")),
            );
            return Some(Value::Scalar(Expr::zero()));
        }
        if matches!(name.as_str(), "gravity_torque" | "gravity_potential") {
            let at = if name == "gravity_torque" { 4 } else { 5 };
            if !self.symmetric_inertia(&matrices[0], arguments[at], &name) {
                return Some(Value::Scalar(Expr::zero()));
            }
        }
        Some(match name.as_str() {
            "dot" => Value::Scalar(space::dot(&vectors[0], &vectors[1])),
            "uniform_gravity_potential" => Value::Scalar(-(scalars[0].clone() * space::dot(&vectors[0], &vectors[1]))),
            "cross" => Value::Vector(space::cross(&vectors[0], &vectors[1])),
            "transpose" => Value::Matrix(space::transpose(&matrices[0])),
            "diag" => Value::Matrix(space::diagonal([scalars[0].clone(), scalars[1].clone(), scalars[2].clone()])),
            "small_rotation" => {
                Value::Matrix(space::small_rotation(&[scalars[0].clone(), scalars[1].clone(), scalars[2].clone()]))
            }
            "tidal_force" => Value::Vector(
                space::central_gravity_force(&scalars[0], &scalars[1], &vectors[0], &vectors[1], &scalars[2]).1,
            ),
            "gravity_torque" => Value::Vector(space::central_gravity_torque(
                &scalars[0],
                &scalars[1],
                &vectors[0],
                &vectors[1],
                &matrices[0],
            )),
            _ => Value::Scalar(space::central_gravity_potential(
                &scalars[0],
                &scalars[1],
                &vectors[0],
                &vectors[1],
                &scalars[2],
                &matrices[0],
            )),
        })
    }
}

impl Lowering<'_> {
    /// `rotation_about(axis, angle)`: Rodrigues' rotation about the axis' direction, or zero after
    /// an error at an axis that is not a 3-vector or is zero.
    fn rotation_about(&mut self, axis_argument: &syn::Expr, angle_argument: &syn::Expr) -> Value {
        use crate::space;
        let (axis, angle) = (self.value(axis_argument), self.lower(angle_argument));
        let Value::Vector(axis) = axis else {
            self.ctxt.error_spanned(
                axis_argument,
                format!("`rotation_about` takes (3-vector, scalar), given a {} for the axis", axis.kind()),
            );
            return Value::Scalar(Expr::zero());
        };
        // Rodrigues' formula takes a unit axis: any other is divided by its length, unless
        // its length is 1 identically (`[sin λ, 0, cos λ]`), when that would only add a root.
        let length_squared = space::dot(&axis, &axis);
        let samples: Vec<f64> =
            self.scope.sampled(&length_squared).into_iter().filter(|value| value.is_finite()).collect();
        if !samples.is_empty() && samples.iter().all(|&value| value == 0.0) {
            self.ctxt.error_spanned(axis_argument, "`rotation_about`'s axis is zero: give a direction to turn about");
            return Value::Scalar(Expr::zero());
        }
        let unit = !samples.is_empty() && samples.iter().all(|value| (value - 1.0).abs() <= 1e-12);
        let axis = if unit {
            axis
        } else {
            let length = length_squared.sqrt();
            axis.map(|component| component / length.clone())
        };
        Value::Matrix(space::rotation_about(&axis, &angle))
    }

    /// The rate of a matrix, entry by entry, or `None` (reported at `argument`) where it would
    /// hold accelerations.
    fn matrix_rate(&mut self, matrix: &[[Expr; 3]; 3], argument: &syn::Expr, name: &str) -> Option<[[Expr; 3]; 3]> {
        let mut rates = Vec::new();
        for entry in matrix.iter().flatten() {
            match self.scope.time_derivative(entry) {
                Ok(rate) => rates.push(rate),
                Err(_) => {
                    self.ctxt.error_spanned(
                        argument,
                        format!("`{name}` needs the rate of this, which would hold accelerations (it holds rates)"),
                    );
                    return None;
                }
            }
        }
        Some([0, 1, 2].map(|i| [rates[3 * i].clone(), rates[3 * i + 1].clone(), rates[3 * i + 2].clone()]))
    }

    /// Whether `inertia` is symmetric, as an inertia tensor is (each product of inertia appears
    /// twice); if not, an error at `argument`. Entries are compared at sample points
    /// ([`Scope::sampled`]), so equal entries written differently pass.
    fn symmetric_inertia(&mut self, inertia: &[[Expr; 3]; 3], argument: &syn::Expr, name: &str) -> bool {
        for (row, column) in [(0, 1), (0, 2), (1, 2)] {
            let (upper, lower) = (&inertia[row][column], &inertia[column][row]);
            let differ =
                self.scope.sampled(&(upper.clone() - lower.clone())).into_iter().zip(self.scope.sampled(upper)).any(
                    |(difference, value)| {
                        difference.is_finite() && difference.abs() > 1e-9 * value.abs().max(difference.abs() / 2.0)
                    },
                );
            if differ {
                self.ctxt.error_spanned(
                    argument,
                    format!(
                        "`{name}`'s inertia is not symmetric: entry [{row}][{column}] differs from [{column}][{row}]; an inertia tensor holds each product of inertia twice"
                    ),
                );
                return false;
            }
        }
        true
    }

    /// `body_kinetic(m, I, c, R)` = ½ m |ċ|² + ½ ωᵀ I ω with ω the angular velocity of `R` on
    /// its own axes (the vee of Rᵀ Ṙ); `point_kinetic(m, p)` = ½ m |ṗ|². Expanded into the
    /// kinetic energy, so the derivation stays Lagrange's.
    fn kinetic_energy(&mut self, call: &syn::ExprCall, name: &str, arguments: &[&syn::Expr]) -> Value {
        use crate::space;
        let values: Vec<Value> = arguments.iter().map(|argument| self.value(argument)).collect();
        let kinds: Vec<&str> = values.iter().map(Value::kind).collect();
        let expected: &[&str] = if name == "body_kinetic" {
            &["scalar", "3×3 matrix", "3-vector", "3×3 matrix"]
        } else {
            &["scalar", "3-vector"]
        };
        let usage = VECTOR_FUNCTIONS.iter().find(|(candidate, ..)| *candidate == name).map_or("", |(.., usage)| *usage);
        if kinds != expected {
            self.ctxt.error_spanned(
                call,
                format!("`{name}` takes ({}), given ({}): {usage}", expected.join(", "), kinds.join(", ")),
            );
            return Value::Scalar(Expr::zero());
        }
        let half = Expr::one() / Expr::integer(2);
        // The centre is the last argument of a particle's, the third of a body's.
        let at = if name == "body_kinetic" { 2 } else { 1 };
        let (Some(Value::Scalar(mass)), Some(Value::Vector(centre)), Some(&centre_argument)) =
            (values.first(), values.get(at), arguments.get(at))
        else {
            return Value::Scalar(Expr::zero());
        };
        let mut velocity = Vec::with_capacity(3);
        for component in centre {
            match self.scope.time_derivative(component) {
                Ok(rate) => velocity.push(rate),
                Err(_) => {
                    self.ctxt.error_spanned(centre_argument, format!("`{name}` needs the velocity of this position, which would hold accelerations (it holds rates)"));
                    return Value::Scalar(Expr::zero());
                }
            }
        }
        let velocity = [velocity[0].clone(), velocity[1].clone(), velocity[2].clone()];
        let mut energy = half.clone() * mass.clone() * space::dot(&velocity, &velocity);
        if let [_, Value::Matrix(inertia), _, Value::Matrix(orientation)] = &values[..] {
            if !self.symmetric_inertia(inertia, arguments[1], name) {
                return Value::Scalar(Expr::zero());
            }
            let Some(rate) = self.matrix_rate(orientation, arguments.get(3).copied().unwrap_or(centre_argument), name)
            else {
                return Value::Scalar(Expr::zero());
            };
            let omega = space::vee(&space::multiply(&space::transpose(orientation), &rate));
            let momentum = space::apply(inertia, &omega);
            energy = energy + half * space::dot(&omega, &momentum);
        }
        let text = format!("{}", call.to_token_stream());
        for symbol in energy.symbols() {
            self.check_symbol(symbol, call, &text);
        }
        Value::Scalar(energy)
    }
}

/// The body-fixed sequence of a rotation function's digits (`"313"`), other than the two that
/// take coordinates' rates too.
fn sequence_of(digits: &str) -> Option<[crate::space::Axis; 3]> {
    let axes: Vec<crate::space::Axis> =
        digits.chars().map(|digit| axis_of(&digit.to_string())).collect::<Option<_>>()?;
    (axes.len() == 3).then(|| [axes[0], axes[1], axes[2]])
}

/// The axis of `x`/`1`, `y`/`2`, `z`/`3`.
fn axis_of(name: &str) -> Option<crate::space::Axis> {
    use crate::space::Axis;
    match name {
        "x" | "1" => Some(Axis::X),
        "y" | "2" => Some(Axis::Y),
        "z" | "3" => Some(Axis::Z),
        _ => None,
    }
}

fn unsupported_function(name: &str) -> String {
    format!("unsupported function `{name}`; the model language has sin, cos, tan, exp, ln, sqrt, powers `x.powi(n)`, `x.powf(y)`, `pow(x, y)`, and for 3-D kinematics dot, cross, transpose, diag, small_rotation, rotation_x, rotation_y, rotation_z, rotation_about, rotation_ijk (all twelve body-fixed sequences, `rotation_313`), angular_velocity, reference_angular_velocity, angular_velocity_123, angular_velocity_321, body_kinetic, point_kinetic, uniform_gravity_potential, tidal_force, gravity_torque, gravity_potential")
}
