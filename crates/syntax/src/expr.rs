//! Scalar expressions of the model language: exact rationals, symbols, n-ary sums and
//! products, powers and elementary functions.

mod sample;

pub use sample::{parameter_samples, state_samples, Sample, SAMPLE_TIMES};
use std::fmt;
use std::ops;

/// An exact rational number `numerator / denominator`.
///
/// Invariant: `denominator > 0` and the fraction is in lowest terms, so equal numbers have
/// equal representations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Rational {
    numerator: i128,
    denominator: i128,
}

/// The greatest common divisor of `|a|` and `|b|`, in `u128` so that `i128::MIN` has one.
fn gcd(a: i128, b: i128) -> u128 {
    let (mut a, mut b) = (a.unsigned_abs(), b.unsigned_abs());
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// The `i128` of sign `negative` and magnitude `magnitude`, if it fits (`i128::MIN` does).
fn signed(negative: bool, magnitude: u128) -> Option<i128> {
    if negative {
        0i128.checked_sub_unsigned(magnitude)
    } else {
        i128::try_from(magnitude).ok()
    }
}

impl Rational {
    /// Zero.
    pub const ZERO: Rational = Rational { numerator: 0, denominator: 1 };
    /// One.
    pub const ONE: Rational = Rational { numerator: 1, denominator: 1 };

    /// `numerator / denominator` in lowest terms; `None` when the denominator is zero or the
    /// reduced fraction does not fit (`i128::MIN / -1`).
    pub fn new(numerator: i128, denominator: i128) -> Option<Rational> {
        if denominator == 0 {
            return None;
        }
        let divisor = gcd(numerator, denominator).max(1);
        let negative = (numerator < 0) != (denominator < 0);
        Some(Rational {
            numerator: signed(negative, numerator.unsigned_abs() / divisor)?,
            denominator: signed(false, denominator.unsigned_abs() / divisor)?,
        })
    }

    /// `-self`, `None` for `i128::MIN` (whose negation does not fit).
    pub fn checked_neg(self) -> Option<Rational> {
        Some(Rational { numerator: self.numerator.checked_neg()?, denominator: self.denominator })
    }

    /// `|self|`, `None` for `i128::MIN`.
    pub fn checked_abs(self) -> Option<Rational> {
        Some(Rational { numerator: self.numerator.checked_abs()?, denominator: self.denominator })
    }

    /// The order of the values (the derived `Ord` orders the representations): exact where the
    /// cross products fit, by the nearest `f64`s otherwise.
    pub fn cmp_value(self, other: Rational) -> std::cmp::Ordering {
        match (self.numerator.checked_mul(other.denominator), other.numerator.checked_mul(self.denominator)) {
            (Some(left), Some(right)) => left.cmp(&right),
            _ => self.to_f64().total_cmp(&other.to_f64()),
        }
    }

    /// The integer `value`.
    pub fn integer(value: i128) -> Rational {
        Rational { numerator: value, denominator: 1 }
    }

    /// The numerator (carries the sign).
    pub fn numerator(self) -> i128 {
        self.numerator
    }

    /// The denominator (positive).
    pub fn denominator(self) -> i128 {
        self.denominator
    }

    /// Whether this is an integer.
    pub fn is_integer(self) -> bool {
        self.denominator == 1
    }

    /// The nearest `f64`.
    pub fn to_f64(self) -> f64 {
        self.numerator as f64 / self.denominator as f64
    }

    /// Parses a decimal literal such as `12`, `0.055`, `1.5e-3` exactly; `None` when it does not
    /// fit in 128 bits.
    pub fn parse_decimal(text: &str) -> Option<Rational> {
        let text = text.replace('_', "");
        let (mantissa, exponent) = match text.find(['e', 'E']) {
            Some(at) => (&text[..at], text[at + 1..].parse::<i32>().ok()?),
            None => (text.as_str(), 0),
        };
        let (integer_part, fraction_part) = mantissa.split_once('.').unwrap_or((mantissa, ""));
        let digits = format!("{integer_part}{fraction_part}");
        let mut value = Rational::integer(if digits.is_empty() { 0 } else { digits.parse::<i128>().ok()? });
        let scale = exponent.checked_sub(i32::try_from(fraction_part.len()).ok()?)?;
        let power = Rational::integer(10i128.checked_pow(scale.unsigned_abs())?);
        value = if scale >= 0 { value.checked_mul(power)? } else { value.checked_div(power)? };
        Some(value)
    }

    /// `self + other`, `None` on overflow.
    pub fn checked_add(self, other: Rational) -> Option<Rational> {
        let numerator = self
            .numerator
            .checked_mul(other.denominator)?
            .checked_add(other.numerator.checked_mul(self.denominator)?)?;
        Rational::new(numerator, self.denominator.checked_mul(other.denominator)?)
    }

    /// `self * other`, `None` on overflow.
    pub fn checked_mul(self, other: Rational) -> Option<Rational> {
        Rational::new(self.numerator.checked_mul(other.numerator)?, self.denominator.checked_mul(other.denominator)?)
    }

    /// `self / other`, `None` on overflow or division by zero.
    pub fn checked_div(self, other: Rational) -> Option<Rational> {
        Rational::new(self.numerator.checked_mul(other.denominator)?, self.denominator.checked_mul(other.numerator)?)
    }
}

impl fmt::Display for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.denominator == 1 {
            write!(f, "{}", self.numerator)
        } else {
            write!(f, "{}/{}", self.numerator, self.denominator)
        }
    }
}

/// A symbol of a model, by its index in the model's declaration lists.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Symbol {
    /// Generalized coordinate `q_i`.
    Coordinate(usize),
    /// Its rate `q̇_i`, written `q.dot()`.
    Rate(usize),
    /// A real constant parameter.
    Parameter(usize),
    /// An input `u_i` (for the B matrices).
    Input(usize),
    /// A named auxiliary definition (`let`), by index; see [`crate::Model::expand`].
    Definition(usize),
    /// Time `t`.
    Time,
    /// The constant π.
    Pi,
    /// An operating-point value solved from the equations of motion (`l = solve(l_eq)`), by
    /// index into [`crate::OperatingPoint::unknowns`].
    Unknown(usize),
    /// A named nondimensional group, by index into [`crate::Analysis::groups`].
    Group(usize),
    /// A named coefficient of the analysed linear equations, by index into
    /// [`crate::Analysis::coefficients`].
    Coefficient(usize),
    /// Entry (row, column) of a matrix of the analysed linear equations, by coordinate index;
    /// it appears only in coefficient definitions (`a1 = mass(theta, theta)`).
    Entry(Matrix, usize, usize),
    /// The model's independent variable ν, a prescribed function of time with a given rate
    /// (a true anomaly, say); see [`crate::Independent`].
    Independent,
    /// The acceleration `q̈_i`: never in a model, only in the derivation's residual
    /// `M q̈ − f`, whose Jacobians are emitted with the accelerations as given values.
    Acceleration(usize),
}

/// A matrix of the linear equations `M q'' + C q' + K q = 0`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Matrix {
    /// `M`.
    Mass,
    /// `C`.
    Damping,
    /// `K`.
    Stiffness,
}

impl Matrix {
    /// The name used in the model language: `mass`, `damping`, `stiffness`.
    pub fn name(self) -> &'static str {
        match self {
            Matrix::Mass => "mass",
            Matrix::Damping => "damping",
            Matrix::Stiffness => "stiffness",
        }
    }
}

/// An elementary function of one argument.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Function {
    /// Sine.
    Sin,
    /// Cosine.
    Cos,
    /// Tangent.
    Tan,
    /// Exponential.
    Exp,
    /// Natural logarithm.
    Ln,
}

impl Function {
    /// Every function, for look-up by name.
    pub const ALL: [Function; 5] = [Function::Sin, Function::Cos, Function::Tan, Function::Exp, Function::Ln];

    /// The name in the model language (and in Rust's `f64` methods).
    pub fn name(self) -> &'static str {
        match self {
            Function::Sin => "sin",
            Function::Cos => "cos",
            Function::Tan => "tan",
            Function::Exp => "exp",
            Function::Ln => "ln",
        }
    }

    /// Applies the function to an `f64`.
    pub fn apply(self, value: f64) -> f64 {
        match self {
            Function::Sin => value.sin(),
            Function::Cos => value.cos(),
            Function::Tan => value.tan(),
            Function::Exp => value.exp(),
            Function::Ln => value.ln(),
        }
    }
}

/// A scalar expression.
///
/// Sums and products are n-ary, subtraction is a sum with a `-1` factor and division a power
/// with a negative exponent, as in most computer-algebra systems; square roots are powers `1/2`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Expr {
    /// An exact rational constant.
    Number(Rational),
    /// A symbol.
    Symbol(Symbol),
    /// A sum of two or more terms.
    Add(Vec<Expr>),
    /// A product of two or more factors.
    Mul(Vec<Expr>),
    /// `base ^ exponent`.
    Pow(Box<Expr>, Box<Expr>),
    /// An elementary function applied to an argument.
    Call(Function, Box<Expr>),
}

impl Expr {
    /// The constant zero.
    pub fn zero() -> Expr {
        Expr::Number(Rational::ZERO)
    }

    /// The constant one.
    pub fn one() -> Expr {
        Expr::Number(Rational::ONE)
    }

    /// Whether the expression is the number one.
    pub fn is_one(&self) -> bool {
        *self == Expr::one()
    }

    /// Whether `symbol` occurs in the expression.
    pub fn contains(&self, symbol: Symbol) -> bool {
        let mut found = false;
        self.visit_symbols(&mut |seen| found |= seen == symbol);
        found
    }

    /// The integer `value`.
    pub fn integer(value: i128) -> Expr {
        Expr::Number(Rational::integer(value))
    }

    /// The symbol `symbol`.
    pub fn symbol(symbol: Symbol) -> Expr {
        Expr::Symbol(symbol)
    }

    /// Whether this is the number zero.
    pub fn is_zero(&self) -> bool {
        matches!(self, Expr::Number(value) if *value == Rational::ZERO)
    }

    /// The sum of `terms`, flattened, with numbers folded and zeros dropped.
    pub fn sum(terms: impl IntoIterator<Item = Expr>) -> Expr {
        let mut flat = Vec::new();
        let mut constant = Rational::ZERO;
        for term in terms {
            match term {
                Expr::Add(inner) => flat.extend(inner),
                // On (unlikely) overflow the number stays a separate term rather than being lost.
                Expr::Number(value) => match constant.checked_add(value) {
                    Some(folded) => constant = folded,
                    None => flat.push(Expr::Number(value)),
                },
                other => flat.push(other),
            }
        }
        if constant != Rational::ZERO {
            flat.push(Expr::Number(constant));
        }
        match flat.len() {
            0 => Expr::zero(),
            1 => flat.pop().unwrap_or_else(Expr::zero),
            _ => Expr::Add(flat),
        }
    }

    /// The product of `factors`, flattened, with numbers folded (first) and ones dropped.
    pub fn product(factors: impl IntoIterator<Item = Expr>) -> Expr {
        let mut flat = Vec::new();
        let mut coefficient = Rational::ONE;
        for factor in factors {
            match factor {
                Expr::Mul(inner) => {
                    for inner_factor in inner {
                        match inner_factor {
                            Expr::Number(value) => match coefficient.checked_mul(value) {
                                Some(folded) => coefficient = folded,
                                None => flat.push(Expr::Number(value)),
                            },
                            other => flat.push(other),
                        }
                    }
                }
                // On (unlikely) overflow the number stays a separate factor rather than being lost.
                Expr::Number(value) => match coefficient.checked_mul(value) {
                    Some(folded) => coefficient = folded,
                    None => flat.push(Expr::Number(value)),
                },
                other => flat.push(other),
            }
        }
        if coefficient == Rational::ZERO {
            return Expr::zero();
        }
        if coefficient != Rational::ONE {
            flat.insert(0, Expr::Number(coefficient));
        }
        match flat.len() {
            0 => Expr::Number(Rational::ONE),
            1 => flat.pop().unwrap_or_else(Expr::zero),
            _ => Expr::Mul(flat),
        }
    }

    /// `self ^ exponent`.
    pub fn pow(self, exponent: Expr) -> Expr {
        match (&self, &exponent) {
            (_, Expr::Number(value)) if *value == Rational::ONE => self,
            (_, Expr::Number(value)) if *value == Rational::ZERO => Expr::integer(1),
            _ => Expr::Pow(Box::new(self), Box::new(exponent)),
        }
    }

    /// `self ^ exponent` for an integer exponent.
    pub fn powi(self, exponent: i32) -> Expr {
        self.pow(Expr::integer(exponent as i128))
    }

    /// The square root, as the power `1/2`.
    pub fn sqrt(self) -> Expr {
        self.pow(Expr::Number(Rational::new(1, 2).unwrap_or(Rational::ONE)))
    }

    /// `function(self)`.
    pub fn call(self, function: Function) -> Expr {
        Expr::Call(function, Box::new(self))
    }

    /// The sine.
    pub fn sin(self) -> Expr {
        self.call(Function::Sin)
    }

    /// The cosine.
    pub fn cos(self) -> Expr {
        self.call(Function::Cos)
    }

    /// Every symbol the expression mentions, in order of first appearance.
    pub fn symbols(&self) -> Vec<Symbol> {
        let mut found = Vec::new();
        self.visit_symbols(&mut |symbol| {
            if !found.contains(&symbol) {
                found.push(symbol);
            }
        });
        found
    }

    /// Calls `visit` on every symbol occurrence.
    pub fn visit_symbols(&self, visit: &mut impl FnMut(Symbol)) {
        match self {
            Expr::Number(_) => {}
            Expr::Symbol(symbol) => visit(*symbol),
            Expr::Add(items) | Expr::Mul(items) => items.iter().for_each(|item| item.visit_symbols(visit)),
            Expr::Pow(base, exponent) => {
                base.visit_symbols(visit);
                exponent.visit_symbols(visit);
            }
            Expr::Call(_, argument) => argument.visit_symbols(visit),
        }
    }

    /// Replaces every symbol by `replace(symbol)`, rebuilding sums and products.
    pub fn map_symbols(&self, replace: &mut impl FnMut(Symbol) -> Expr) -> Expr {
        match self {
            Expr::Number(_) => self.clone(),
            Expr::Symbol(symbol) => replace(*symbol),
            Expr::Add(items) => Expr::sum(items.iter().map(|item| item.map_symbols(replace)).collect::<Vec<_>>()),
            Expr::Mul(items) => Expr::product(items.iter().map(|item| item.map_symbols(replace)).collect::<Vec<_>>()),
            Expr::Pow(base, exponent) => base.map_symbols(replace).pow(exponent.map_symbols(replace)),
            Expr::Call(function, argument) => argument.map_symbols(replace).call(*function),
        }
    }

    /// The arithmetic operations and function calls of the tree, each subexpression counted
    /// wherever it occurs: `n − 1` for a sum or product of `n` operands, one for a power or a
    /// call. A product's factor −1 is free: it makes the sum that holds the product subtract it
    /// (`a − b` is one operation, as generated code and its peers count it).
    pub fn operations(&self) -> usize {
        match self {
            Expr::Number(_) | Expr::Symbol(_) => 0,
            Expr::Add(items) => items.len().saturating_sub(1) + items.iter().map(Expr::operations).sum::<usize>(),
            Expr::Mul(items) => {
                let minus_one = Expr::Number(Rational::integer(-1));
                items.iter().filter(|item| **item != minus_one).count().saturating_sub(1)
                    + items.iter().map(Expr::operations).sum::<usize>()
            }
            Expr::Pow(base, exponent) => 1 + base.operations() + exponent.operations(),
            Expr::Call(_, argument) => 1 + argument.operations(),
        }
    }

    /// Evaluates the expression in `f64`, with `value(symbol)` giving each symbol's value.
    pub fn eval(&self, value: &impl Fn(Symbol) -> f64) -> f64 {
        match self {
            Expr::Number(number) => number.to_f64(),
            Expr::Symbol(Symbol::Pi) => std::f64::consts::PI,
            Expr::Symbol(symbol) => value(*symbol),
            Expr::Add(items) => items.iter().map(|item| item.eval(value)).sum(),
            Expr::Mul(items) => items.iter().map(|item| item.eval(value)).product(),
            Expr::Pow(base, exponent) => {
                let base = base.eval(value);
                match **exponent {
                    Expr::Number(number)
                        if number.is_integer() && number.numerator().unsigned_abs() < i32::MAX as u128 =>
                    {
                        base.powi(number.numerator() as i32)
                    }
                    Expr::Number(number) if number == Rational::new(1, 2).unwrap_or(Rational::ONE) => base.sqrt(),
                    _ => base.powf(exponent.eval(value)),
                }
            }
            Expr::Call(function, argument) => function.apply(argument.eval(value)),
        }
    }

    /// Formats the expression with `name(symbol)` giving each symbol's text.
    pub fn display<'a>(&'a self, name: &'a dyn Fn(Symbol) -> String) -> impl fmt::Display + 'a {
        DisplayExpr { expr: self, name }
    }

    /// The numeric coefficient of a term and the rest of it: `-3*x*y` gives `(-3, x*y)`.
    fn split_coefficient(&self) -> (Rational, Option<Expr>) {
        match self {
            Expr::Number(value) => (*value, None),
            Expr::Mul(factors) => match factors.first() {
                Some(Expr::Number(value)) => (*value, Some(Expr::product(factors[1..].iter().cloned()))),
                _ => (Rational::ONE, Some(self.clone())),
            },
            _ => (Rational::ONE, Some(self.clone())),
        }
    }
}

fn default_name(symbol: Symbol) -> String {
    match symbol {
        Symbol::Coordinate(i) => format!("q{i}"),
        Symbol::Rate(i) => format!("q{i}.dot()"),
        Symbol::Parameter(i) => format!("p{i}"),
        Symbol::Input(i) => format!("u{i}"),
        Symbol::Definition(i) => format!("d{i}"),
        Symbol::Time => "t".into(),
        Symbol::Pi => "pi".into(),
        Symbol::Unknown(i) => format!("e{i}"),
        Symbol::Group(i) => format!("g{i}"),
        Symbol::Coefficient(i) => format!("a{i}"),
        Symbol::Entry(matrix, row, column) => format!("{}(q{row}, q{column})", matrix.name()),
        Symbol::Independent => "nu".into(),
        Symbol::Acceleration(i) => format!("q{i}.ddot()"),
    }
}

impl fmt::Display for Expr {
    /// Formats with index names (`q0`, `p1`); models name symbols with [`crate::Model::display`].
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.display(&default_name))
    }
}

struct DisplayExpr<'a> {
    expr: &'a Expr,
    name: &'a dyn Fn(Symbol) -> String,
}

/// Binding strength, weakest first, for parenthesisation.
#[derive(Clone, Copy, PartialEq, PartialOrd)]
enum Precedence {
    Sum,
    Product,
    Power,
    Atom,
}

impl DisplayExpr<'_> {
    fn write(&self, expr: &Expr, context: Precedence, out: &mut String) {
        let own = match expr {
            Expr::Add(_) => Precedence::Sum,
            Expr::Mul(_) => Precedence::Product,
            Expr::Number(value) if !value.is_integer() || value.numerator() < 0 => Precedence::Product,
            Expr::Pow(..) => Precedence::Power,
            _ => Precedence::Atom,
        };
        let parenthesise = own < context;
        if parenthesise {
            out.push('(');
        }
        match expr {
            Expr::Number(value) => out.push_str(&value.to_string()),
            Expr::Symbol(symbol) => out.push_str(&(self.name)(*symbol)),
            Expr::Add(terms) => {
                for (index, term) in terms.iter().enumerate() {
                    let (coefficient, rest) = term.split_coefficient();
                    let negative = coefficient.numerator() < 0;
                    if index == 0 {
                        if negative {
                            out.push('-');
                        }
                    } else {
                        out.push_str(if negative { " - " } else { " + " });
                    }
                    let magnitude = coefficient.checked_abs().unwrap_or(coefficient);
                    match rest {
                        None => out.push_str(&magnitude.to_string()),
                        Some(rest) => {
                            self.write(&Expr::product([Expr::Number(magnitude), rest]), Precedence::Product, out)
                        }
                    }
                }
            }
            Expr::Mul(factors) => {
                let mut numerator = Vec::new();
                let mut denominator = Vec::new();
                for factor in factors {
                    match factor {
                        Expr::Number(value) if !value.is_integer() => {
                            if value.numerator() != 1 {
                                numerator.push(Expr::integer(value.numerator()));
                            }
                            denominator.push(Expr::integer(value.denominator()));
                        }
                        Expr::Pow(base, exponent) => match **exponent {
                            Expr::Number(power) if power.numerator() < 0 => {
                                let positive = power.checked_neg().unwrap_or(power);
                                denominator.push((**base).clone().pow(Expr::Number(positive)));
                            }
                            _ => numerator.push(factor.clone()),
                        },
                        _ => numerator.push(factor.clone()),
                    }
                }
                if numerator.is_empty() {
                    out.push('1');
                }
                for (index, factor) in numerator.iter().enumerate() {
                    if index == 0
                        && matches!(factor, Expr::Number(value) if *value == Rational::integer(-1))
                        && numerator.len() > 1
                    {
                        out.push('-');
                        continue;
                    }
                    if index > 0 && !out.ends_with('-') {
                        out.push('*');
                    }
                    // A leading negative integer reads `-2*x`, not `(-2)*x`.
                    if let (0, Expr::Number(value)) = (index, factor) {
                        if value.is_integer() && value.numerator() < 0 {
                            out.push_str(&value.to_string());
                            continue;
                        }
                    }
                    self.write(factor, Precedence::Power, out);
                }
                if !denominator.is_empty() {
                    out.push('/');
                    if denominator.len() == 1 {
                        self.write(&denominator[0], Precedence::Atom, out);
                    } else {
                        out.push('(');
                        for (index, factor) in denominator.iter().enumerate() {
                            if index > 0 {
                                out.push('*');
                            }
                            self.write(factor, Precedence::Power, out);
                        }
                        out.push(')');
                    }
                }
            }
            Expr::Pow(base, exponent) => {
                if **exponent == Expr::Number(Rational::new(1, 2).unwrap_or(Rational::ONE)) {
                    out.push_str("sqrt(");
                    self.write(base, Precedence::Sum, out);
                    out.push(')');
                } else {
                    self.write(base, Precedence::Atom, out);
                    out.push('^');
                    self.write(exponent, Precedence::Atom, out);
                }
            }
            Expr::Call(function, argument) => {
                out.push_str(function.name());
                out.push('(');
                self.write(argument, Precedence::Sum, out);
                out.push(')');
            }
        }
        if parenthesise {
            out.push(')');
        }
    }
}

impl fmt::Display for DisplayExpr<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut out = String::new();
        self.write(self.expr, Precedence::Sum, &mut out);
        f.write_str(&out)
    }
}

impl Default for Expr {
    /// Zero.
    fn default() -> Expr {
        Expr::zero()
    }
}

impl From<i64> for Expr {
    fn from(value: i64) -> Expr {
        Expr::integer(value as i128)
    }
}

impl From<Rational> for Expr {
    fn from(value: Rational) -> Expr {
        Expr::Number(value)
    }
}

impl ops::Add for Expr {
    type Output = Expr;
    fn add(self, other: Expr) -> Expr {
        Expr::sum([self, other])
    }
}

impl ops::Sub for Expr {
    type Output = Expr;
    fn sub(self, other: Expr) -> Expr {
        Expr::sum([self, -other])
    }
}

impl ops::Mul for Expr {
    type Output = Expr;
    fn mul(self, other: Expr) -> Expr {
        Expr::product([self, other])
    }
}

impl ops::Div for Expr {
    type Output = Expr;
    fn div(self, other: Expr) -> Expr {
        match other {
            Expr::Number(value) if value != Rational::ZERO => {
                Expr::product([self, Expr::Number(Rational::ONE.checked_div(value).unwrap_or(Rational::ONE))])
            }
            other => Expr::product([self, other.powi(-1)]),
        }
    }
}

impl ops::Neg for Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        Expr::product([Expr::integer(-1), self])
    }
}

#[cfg(test)]
mod tests;
