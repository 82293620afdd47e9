//! Scalar expressions of the model language: exact rationals, symbols, n-ary sums and
//! products, powers and elementary functions.

mod sample;

use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};
pub(crate) use sample::symbol_sample;
pub use sample::{parameter_samples, shared_values, state_samples, Sample, SAMPLE_TIMES};
use std::borrow::Cow;
use std::cell::Cell;
use std::fmt;
use std::ops;

/// An exact rational number of any size.
///
/// Numbers whose numerator and denominator fit in `i128` (all but a few) are stored inline; the
/// others (a physical constant in SI units, `9.1093837015e-31`, has a denominator of 10⁴¹, and
/// derivations multiply such constants) as arbitrary-precision fractions. Invariant: the fraction
/// is in lowest terms with a positive denominator, and stored inline whenever it fits, so equal
/// numbers have equal representations.
#[derive(Clone, PartialEq, Eq, Hash)]
pub struct Rational(Repr);

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Repr {
    Small { numerator: i128, denominator: i128 },
    Big(Box<BigRational>),
}

/// The most digits, and the largest decimal exponent in magnitude, of a literal
/// [`Rational::parse_decimal`] reads: far beyond any physical constant (an `f64` spans 10^±308),
/// and small enough that exact arithmetic on such numbers stays instant.
pub const MAX_LITERAL_DIGITS: usize = 1000;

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
    pub const ZERO: Rational = Rational(Repr::Small { numerator: 0, denominator: 1 });
    /// One.
    pub const ONE: Rational = Rational(Repr::Small { numerator: 1, denominator: 1 });

    /// `numerator / denominator` in lowest terms; `None` when the denominator is zero.
    pub fn new(numerator: i128, denominator: i128) -> Option<Rational> {
        if denominator == 0 {
            return None;
        }
        let divisor = gcd(numerator, denominator).max(1);
        let negative = (numerator < 0) != (denominator < 0);
        let (top, bottom) = (numerator.unsigned_abs() / divisor, denominator.unsigned_abs() / divisor);
        Some(match (signed(negative, top), signed(false, bottom)) {
            (Some(numerator), Some(denominator)) => Rational(Repr::Small { numerator, denominator }),
            // `i128::MIN / -1` and a denominator of 2^127.
            _ => Rational::from_big(BigRational::new(BigInt::from(numerator), BigInt::from(denominator))),
        })
    }

    /// `numerator / denominator` of any size; `None` when the denominator is zero.
    pub fn from_integers(numerator: BigInt, denominator: BigInt) -> Option<Rational> {
        (!denominator.is_zero()).then(|| Rational::from_big(BigRational::new(numerator, denominator)))
    }

    /// A reduced fraction, inline when it fits.
    fn from_big(value: BigRational) -> Rational {
        match (value.numer().to_i128(), value.denom().to_i128()) {
            (Some(numerator), Some(denominator)) => Rational(Repr::Small { numerator, denominator }),
            _ => Rational(Repr::Big(Box::new(value))),
        }
    }

    fn to_big(&self) -> BigRational {
        match &self.0 {
            &Repr::Small { numerator, denominator } => {
                BigRational::new_raw(BigInt::from(numerator), BigInt::from(denominator))
            }
            Repr::Big(value) => (**value).clone(),
        }
    }

    /// The integer `value`.
    pub fn integer(value: i128) -> Rational {
        Rational(Repr::Small { numerator: value, denominator: 1 })
    }

    /// The integer `value` of any size.
    pub fn from_bigint(value: BigInt) -> Rational {
        Rational::from_big(BigRational::from_integer(value))
    }

    /// `(numerator, denominator)` if both fit in `i128` (the denominator is positive).
    pub fn to_fraction(&self) -> Option<(i128, i128)> {
        match self.0 {
            Repr::Small { numerator, denominator } => Some((numerator, denominator)),
            Repr::Big(_) => None,
        }
    }

    /// The integer, if this is one that fits in `i128`.
    pub fn to_integer(&self) -> Option<i128> {
        self.to_fraction().and_then(|(numerator, denominator)| (denominator == 1).then_some(numerator))
    }

    /// The numerator (carries the sign), of any size.
    pub fn numerator(&self) -> BigInt {
        self.to_big().numer().clone()
    }

    /// The denominator (positive), of any size.
    pub fn denominator(&self) -> BigInt {
        self.to_big().denom().clone()
    }

    /// Whether this is below zero.
    pub fn is_negative(&self) -> bool {
        match &self.0 {
            Repr::Small { numerator, .. } => *numerator < 0,
            Repr::Big(value) => value.is_negative(),
        }
    }

    /// Whether this is above zero.
    pub fn is_positive(&self) -> bool {
        match &self.0 {
            Repr::Small { numerator, .. } => *numerator > 0,
            Repr::Big(value) => value.is_positive(),
        }
    }

    /// Whether this is an integer.
    pub fn is_integer(&self) -> bool {
        match &self.0 {
            Repr::Small { denominator, .. } => *denominator == 1,
            Repr::Big(value) => value.is_integer(),
        }
    }

    /// The number of bits of the larger of numerator and denominator in magnitude.
    pub fn bits(&self) -> u64 {
        match &self.0 {
            Repr::Small { numerator, denominator } => {
                u64::from(128 - numerator.unsigned_abs().max(denominator.unsigned_abs()).leading_zeros())
            }
            Repr::Big(value) => value.numer().bits().max(value.denom().bits()),
        }
    }

    /// The nearest `f64` (correctly rounded; `±∞` beyond its range, `0` below).
    pub fn to_f64(&self) -> f64 {
        match &self.0 {
            &Repr::Small { numerator, denominator } => {
                num_rational::Ratio::new_raw(numerator, denominator).to_f64().unwrap_or(f64::NAN)
            }
            Repr::Big(value) => value.to_f64().unwrap_or(f64::NAN),
        }
    }

    /// Parses a decimal literal such as `12`, `0.055`, `1.5e-3` or `9.1093837015e-31` exactly;
    /// `None` when it has more than [`MAX_LITERAL_DIGITS`] digits or a decimal exponent beyond
    /// ±[`MAX_LITERAL_DIGITS`].
    pub fn parse_decimal(text: &str) -> Option<Rational> {
        let text = text.replace('_', "");
        let (mantissa, exponent) = match text.find(['e', 'E']) {
            Some(at) => (&text[..at], text[at + 1..].parse::<i32>().ok()?),
            None => (text.as_str(), 0),
        };
        let (integer_part, fraction_part) = mantissa.split_once('.').unwrap_or((mantissa, ""));
        let digits = format!("{integer_part}{fraction_part}");
        let significant = digits.trim_start_matches('0');
        if significant.len() > MAX_LITERAL_DIGITS || !digits.bytes().all(|digit| digit.is_ascii_digit()) {
            return None;
        }
        let value = if significant.is_empty() { BigInt::zero() } else { significant.parse::<BigInt>().ok()? };
        let scale = exponent.checked_sub(i32::try_from(fraction_part.len()).ok()?)?;
        if scale.unsigned_abs() as usize > MAX_LITERAL_DIGITS + significant.len() {
            return None;
        }
        let power = BigInt::from(10u32).pow(scale.unsigned_abs());
        Some(if scale >= 0 {
            Rational::from_big(BigRational::from_integer(value * power))
        } else {
            Rational::from_big(BigRational::new(value, power))
        })
    }

    /// `-self`.
    pub fn neg(&self) -> Rational {
        match self.0 {
            Repr::Small { numerator, denominator } if numerator != i128::MIN => {
                Rational(Repr::Small { numerator: -numerator, denominator })
            }
            _ => Rational::from_big(-self.to_big()),
        }
    }

    /// `|self|`.
    pub fn abs(&self) -> Rational {
        if self.is_negative() {
            self.neg()
        } else {
            self.clone()
        }
    }

    /// `self + other`.
    pub fn add(&self, other: &Rational) -> Rational {
        if let (Some((a, b)), Some((c, d))) = (self.to_fraction(), other.to_fraction()) {
            let numerator = a.checked_mul(d).and_then(|ad| c.checked_mul(b).and_then(|cb| ad.checked_add(cb)));
            if let (Some(numerator), Some(denominator)) = (numerator, b.checked_mul(d)) {
                if let Some(sum) = Rational::new(numerator, denominator) {
                    return sum;
                }
            }
        }
        Rational::from_big(self.to_big() + other.to_big())
    }

    /// `self * other`.
    pub fn mul(&self, other: &Rational) -> Rational {
        if let (Some((a, b)), Some((c, d))) = (self.to_fraction(), other.to_fraction()) {
            if let (Some(numerator), Some(denominator)) = (a.checked_mul(c), b.checked_mul(d)) {
                if let Some(product) = Rational::new(numerator, denominator) {
                    return product;
                }
            }
        }
        Rational::from_big(self.to_big() * other.to_big())
    }

    /// `self / other`, `None` when `other` is zero.
    pub fn checked_div(&self, other: &Rational) -> Option<Rational> {
        if *other == Rational::ZERO {
            return None;
        }
        Some(self.mul(&Rational::from_big(other.to_big().recip())))
    }
}

/// Numbers are ordered by `(numerator, denominator)` as integers, the order the representation
/// had when it was two `i128`s: canonical forms sort by it, so it keeps generated code stable. For
/// the order of the values, see [`Rational::cmp_value`].
impl Ord for Rational {
    fn cmp(&self, other: &Rational) -> std::cmp::Ordering {
        match (self.to_fraction(), other.to_fraction()) {
            (Some(left), Some(right)) => left.cmp(&right),
            _ => {
                let (left, right) = (self.to_big(), other.to_big());
                (left.numer(), left.denom()).cmp(&(right.numer(), right.denom()))
            }
        }
    }
}

impl PartialOrd for Rational {
    fn partial_cmp(&self, other: &Rational) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Rational {
    /// The order of the values (exact).
    pub fn cmp_value(&self, other: &Rational) -> std::cmp::Ordering {
        if let (Some((a, b)), Some((c, d))) = (self.to_fraction(), other.to_fraction()) {
            if let (Some(left), Some(right)) = (a.checked_mul(d), c.checked_mul(b)) {
                return left.cmp(&right);
            }
        }
        self.to_big().cmp(&other.to_big())
    }
}

/// The form of the two-`i128` representation this replaced, for every size: the model's
/// fingerprint hashes the IR's `Debug` text, so fingerprints stay what they were.
impl fmt::Debug for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Rational")
            .field("numerator", &format_args!("{}", self.numerator()))
            .field("denominator", &format_args!("{}", self.denominator()))
            .finish()
    }
}

impl fmt::Display for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.0 {
            Repr::Small { numerator, denominator: 1 } => write!(f, "{numerator}"),
            Repr::Small { numerator, denominator } => write!(f, "{numerator}/{denominator}"),
            Repr::Big(value) if value.is_integer() => write!(f, "{}", value.numer()),
            Repr::Big(value) => write!(f, "{}/{}", value.numer(), value.denom()),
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
    /// An intermediate quantity of the derivation, by index into `Equations::shared` of the
    /// generator: never in a model, only in equations derived over the definitions' DAG (a
    /// definition, or a derivative of one, computed once and used by name).
    Shared(usize),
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
                Expr::Number(value) => constant = constant.add(&value),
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
                            Expr::Number(value) => coefficient = coefficient.mul(&value),
                            other => flat.push(other),
                        }
                    }
                }
                Expr::Number(value) => coefficient = coefficient.mul(&value),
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

    /// The total time derivative, by the chain rule: each symbol's rate comes from `rate_of`
    /// (a coordinate's is its rate, time's is 1, a definition's the derivative of its value),
    /// numbers, π and parameters are constant. The error is `rate_of`'s for the first symbol
    /// without a rate (a rate, whose derivative would be an acceleration; an input whose rate is
    /// not declared).
    ///
    /// ```
    /// use lagrange_syntax::{Expr, Symbol};
    /// // d/dt (l sin θ) = l cos θ θ̇.
    /// let (theta, l) = (Expr::symbol(Symbol::Coordinate(0)), Expr::symbol(Symbol::Parameter(0)));
    /// let position = l.clone() * theta.clone().sin();
    /// let rate = |symbol| match symbol {
    ///     Symbol::Coordinate(i) => Ok(Expr::symbol(Symbol::Rate(i))),
    ///     other => Err(other),
    /// };
    /// let velocity = position.time_derivative(&rate).unwrap();
    /// assert_eq!(velocity, theta.cos() * Expr::symbol(Symbol::Rate(0)) * l);
    /// ```
    pub fn time_derivative<E>(&self, rate_of: &dyn Fn(Symbol) -> Result<Expr, E>) -> Result<Expr, E> {
        Ok(match self {
            Expr::Number(_) | Expr::Symbol(Symbol::Pi | Symbol::Parameter(_)) => Expr::zero(),
            Expr::Symbol(symbol) => rate_of(*symbol)?,
            Expr::Add(terms) => {
                Expr::sum(terms.iter().map(|term| term.time_derivative(rate_of)).collect::<Result<Vec<_>, _>>()?)
            }
            // Σ_i ḟ_i Π_{j≠i} f_j.
            Expr::Mul(factors) => {
                let mut terms = Vec::with_capacity(factors.len());
                for (i, factor) in factors.iter().enumerate() {
                    let rate = factor.time_derivative(rate_of)?;
                    if rate.is_zero() {
                        continue;
                    }
                    let others = factors.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, other)| other.clone());
                    terms.push(Expr::product(std::iter::once(rate).chain(others)));
                }
                Expr::sum(terms)
            }
            Expr::Pow(base, exponent) => {
                let base_rate = base.time_derivative(rate_of)?;
                let exponent_rate = exponent.time_derivative(rate_of)?;
                if exponent_rate.is_zero() {
                    // e b^(e−1) ḃ.
                    let reduced = Expr::sum([(**exponent).clone(), Expr::integer(-1)]);
                    Expr::product([(**exponent).clone(), (**base).clone().pow(reduced), base_rate])
                } else {
                    // b^e (ė ln b + e ḃ / b).
                    let logarithm = Expr::product([exponent_rate, (**base).clone().call(Function::Ln)]);
                    let ratio = Expr::product([(**exponent).clone(), base_rate, (**base).clone().powi(-1)]);
                    Expr::product([self.clone(), Expr::sum([logarithm, ratio])])
                }
            }
            Expr::Call(function, argument) => {
                let rate = argument.time_derivative(rate_of)?;
                let argument = (**argument).clone();
                let slope = match function {
                    Function::Sin => argument.cos(),
                    Function::Cos => -argument.sin(),
                    Function::Tan => Expr::sum([Expr::one(), argument.call(Function::Tan).powi(2)]),
                    Function::Exp => argument.call(Function::Exp),
                    Function::Ln => argument.powi(-1),
                };
                Expr::product([slope, rate])
            }
        })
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
                match &**exponent {
                    Expr::Number(number) if number.to_integer().is_some_and(|power| i32::try_from(power).is_ok()) => {
                        base.powi(number.to_integer().and_then(|power| i32::try_from(power).ok()).unwrap_or(0))
                    }
                    Expr::Number(number) if Rational::new(1, 2).as_ref() == Some(number) => base.sqrt(),
                    _ => base.powf(exponent.eval(value)),
                }
            }
            Expr::Call(function, argument) => function.apply(argument.eval(value)),
        }
    }

    /// Formats the expression with `name(symbol)` giving each symbol's text.
    pub fn display<'a>(&'a self, name: &'a dyn Fn(Symbol) -> String) -> impl fmt::Display + 'a {
        DisplayExpr { expr: self, name, limit: usize::MAX, cut: Cell::new(None) }
    }

    /// The start of the printed form ([`Display`](fmt::Display)): at least `limit` bytes of it,
    /// and `true` with it where that is not the whole. Printing stops soon after `limit` bytes,
    /// so that comparing the printed forms of large expressions need not print them whole.
    ///
    /// ```
    /// use lagrange_syntax::{Expr, Symbol};
    /// let sum = Expr::sum((0..40).map(|index| Expr::Symbol(Symbol::Parameter(index))));
    /// let (start, cut) = sum.printed_prefix(10);
    /// assert!(cut && start.len() >= 10 && sum.to_string().starts_with(&start));
    /// assert_eq!(sum.printed_prefix(1000), (sum.to_string(), false));
    /// ```
    pub fn printed_prefix(&self, limit: usize) -> (String, bool) {
        let display = DisplayExpr { expr: self, name: &default_name, limit, cut: Cell::new(None) };
        let mut out = String::new();
        display.write(self, Precedence::Sum, &mut out);
        match display.cut.get() {
            Some(length) => {
                out.truncate(length);
                (out, true)
            }
            None => (out, false),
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
        Symbol::Shared(i) => format!("s{i}"),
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
    /// The length after which nothing more is printed ([`Expr::printed_prefix`]).
    limit: usize,
    /// Where printing stopped, if it did: what follows in the output is not the printed form.
    cut: Cell<Option<usize>>,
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
    /// Whether printing stops here ([`Expr::printed_prefix`]).
    fn stops(&self, out: &str) -> bool {
        if self.cut.get().is_some() {
            return true;
        }
        if out.len() >= self.limit {
            self.cut.set(Some(out.len()));
            return true;
        }
        false
    }

    fn write(&self, expr: &Expr, context: Precedence, out: &mut String) {
        if self.stops(out) {
            return;
        }
        match expr {
            Expr::Mul(factors) => {
                let factors: Vec<Cow<'_, Expr>> = factors.iter().map(Cow::Borrowed).collect();
                return self.write_product(&factors, context, out);
            }
            Expr::Pow(base, exponent) => return self.write_power(base, exponent, context, out),
            _ => {}
        }
        let own = match expr {
            Expr::Add(_) => Precedence::Sum,
            Expr::Number(value) if !value.is_integer() || value.is_negative() => Precedence::Product,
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
                    let (coefficient, rest) = split_coefficient(term);
                    let negative = coefficient.is_negative();
                    if index == 0 {
                        if negative {
                            out.push('-');
                        }
                    } else {
                        out.push_str(if negative { " - " } else { " + " });
                    }
                    let magnitude = coefficient.abs();
                    match rest {
                        None => out.push_str(&magnitude.to_string()),
                        Some(rest) => self.write_scaled(magnitude, rest, out),
                    }
                }
            }
            Expr::Call(function, argument) => {
                out.push_str(function.name());
                out.push('(');
                self.write(argument, Precedence::Sum, out);
                out.push(')');
            }
            Expr::Mul(_) | Expr::Pow(..) => {}
        }
        if parenthesise {
            out.push(')');
        }
    }

    /// A sum's term `magnitude * rest`, printed as `Expr::product([magnitude, rest])` is,
    /// without building that product where it is `magnitude` and `rest`'s own factors.
    fn write_scaled(&self, magnitude: Rational, rest: Rest<'_>, out: &mut String) {
        // `Expr::product` folds numbers among its factors (and among a product factor's
        // factors) into its coefficient, and takes a product factor's factors as its own; where
        // there is nothing to fold or take apart, the product is `magnitude` (if it is not one)
        // followed by `rest`'s factors.
        let factors: Option<&[Expr]> = match rest {
            Rest::Factors(factors) => {
                factors.iter().all(|factor| !matches!(factor, Expr::Number(_) | Expr::Mul(_))).then_some(factors)
            }
            Rest::Whole(Expr::Mul(factors)) => {
                factors.iter().all(|factor| !matches!(factor, Expr::Number(_))).then_some(&factors[..])
            }
            Rest::Whole(whole) => (!matches!(whole, Expr::Number(_))).then_some(std::slice::from_ref(whole)),
        };
        let Some(factors) = factors.filter(|_| magnitude != Rational::ZERO) else {
            let rest = match rest {
                Rest::Factors(factors) => Expr::product(factors.iter().cloned()),
                Rest::Whole(whole) => whole.clone(),
            };
            return self.write(&Expr::product([Expr::Number(magnitude), rest]), Precedence::Product, out);
        };
        let mut scaled: Vec<Cow<'_, Expr>> = Vec::with_capacity(factors.len() + 1);
        if magnitude != Rational::ONE {
            scaled.push(Cow::Owned(Expr::Number(magnitude)));
        }
        scaled.extend(factors.iter().map(Cow::Borrowed));
        match &scaled[..] {
            [] => self.write(&Expr::Number(Rational::ONE), Precedence::Product, out),
            [single] => self.write(single, Precedence::Product, out),
            _ => self.write_product(&scaled, Precedence::Product, out),
        }
    }

    /// A product of `factors`, a fraction where some are reciprocals.
    fn write_product<'e>(&self, factors: &'e [Cow<'e, Expr>], context: Precedence, out: &mut String) {
        let parenthesise = Precedence::Product < context;
        if parenthesise {
            out.push('(');
        }
        let mut numerator: Vec<Cow<'e, Expr>> = Vec::new();
        // A reciprocal's base, with its positive exponent where that is not one.
        let mut denominator: Vec<(Cow<'e, Expr>, Option<Expr>)> = Vec::new();
        for factor in factors {
            match &**factor {
                Expr::Number(value) if !value.is_integer() => {
                    if !value.numerator().is_one() {
                        numerator.push(Cow::Owned(Expr::Number(Rational::from_bigint(value.numerator()))));
                    }
                    denominator.push((Cow::Owned(Expr::Number(Rational::from_bigint(value.denominator()))), None));
                }
                Expr::Pow(base, exponent) => match &**exponent {
                    Expr::Number(power) if power.is_negative() => {
                        let positive = power.neg();
                        let exponent = (positive != Rational::ONE).then_some(Expr::Number(positive));
                        denominator.push((Cow::Borrowed(&**base), exponent));
                    }
                    _ => numerator.push(Cow::Borrowed(&**factor)),
                },
                _ => numerator.push(Cow::Borrowed(&**factor)),
            }
        }
        if numerator.is_empty() {
            out.push('1');
        }
        for (index, factor) in numerator.iter().enumerate() {
            if index == 0
                && matches!(&**factor, Expr::Number(value) if *value == Rational::integer(-1))
                && numerator.len() > 1
            {
                out.push('-');
                continue;
            }
            if index > 0 && !out.ends_with('-') {
                out.push('*');
            }
            // A leading negative integer reads `-2*x`, not `(-2)*x`.
            if let (0, Expr::Number(value)) = (index, &**factor) {
                if value.is_integer() && value.is_negative() {
                    out.push_str(&value.to_string());
                    continue;
                }
            }
            self.write(factor, Precedence::Power, out);
        }
        if !denominator.is_empty() {
            out.push('/');
            let write_factor =
                |(base, exponent): &(Cow<'_, Expr>, Option<Expr>), context, out: &mut String| match exponent {
                    Some(exponent) => self.write_power(base, exponent, context, out),
                    None => self.write(base, context, out),
                };
            if denominator.len() == 1 {
                write_factor(&denominator[0], Precedence::Atom, out);
            } else {
                out.push('(');
                for (index, factor) in denominator.iter().enumerate() {
                    if index > 0 {
                        out.push('*');
                    }
                    write_factor(factor, Precedence::Power, out);
                }
                out.push(')');
            }
        }
        if parenthesise {
            out.push(')');
        }
    }

    /// `base ^ exponent`; a square root as `sqrt`.
    fn write_power(&self, base: &Expr, exponent: &Expr, context: Precedence, out: &mut String) {
        if self.stops(out) {
            return;
        }
        let parenthesise = Precedence::Power < context;
        if parenthesise {
            out.push('(');
        }
        if *exponent == Expr::Number(Rational::new(1, 2).unwrap_or(Rational::ONE)) {
            out.push_str("sqrt(");
            self.write(base, Precedence::Sum, out);
            out.push(')');
        } else {
            self.write(base, Precedence::Atom, out);
            out.push('^');
            self.write(exponent, Precedence::Atom, out);
        }
        if parenthesise {
            out.push(')');
        }
    }
}

/// What a sum's term is, besides its numeric coefficient: the factors after a leading number,
/// or the whole term.
enum Rest<'a> {
    Factors(&'a [Expr]),
    Whole(&'a Expr),
}

/// The numeric coefficient of a term and the rest of it: `-3*x*y` gives `(-3, x*y)`.
fn split_coefficient(term: &Expr) -> (Rational, Option<Rest<'_>>) {
    match term {
        Expr::Number(value) => (value.clone(), None),
        Expr::Mul(factors) => match factors.first() {
            Some(Expr::Number(value)) => (value.clone(), Some(Rest::Factors(&factors[1..]))),
            _ => (Rational::ONE, Some(Rest::Whole(term))),
        },
        _ => (Rational::ONE, Some(Rest::Whole(term))),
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
                Expr::product([self, Expr::Number(Rational::ONE.checked_div(&value).unwrap_or(Rational::ONE))])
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
