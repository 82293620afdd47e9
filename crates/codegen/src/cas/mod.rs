//! The bridge between the model IR and Symbolica: expressions become atoms by building them
//! through Symbolica's API, and atoms become expressions by walking their views. Symbolica's
//! printed text is never parsed (it prints some constants and functions with non-ASCII
//! symbols), so nothing it can produce breaks the conversion: what the IR cannot represent
//! (a complex number, an infinity, a float) is a [`DerivationError`].
//!
//! Mangled names (`q0`, `v0`, `p0`, `u0`) keep user names from colliding with Symbolica's
//! built-in functions and constants. Terms and factors are sorted on the way back, so the
//! result does not depend on Symbolica's internal symbol order.
//!
//! This module is the one place that names `symbolica` (an invariant of ARCHITECTURE.md,
//! checked by a test): the derivation, linearisation and analysis work on its [`Atom`]s and
//! [`Variable`]s through the re-exports and functions here, and [`algebra`] and [`trig`] hold
//! the rewriting that walks atoms.

pub(crate) mod algebra;
#[cfg(test)]
mod tests;
pub(crate) mod trig;

use crate::DerivationError;
use lagrange_syntax::{Expr, Function, Rational, Symbol};
use num_bigint::BigInt;
use std::cell::OnceCell;
use std::cmp::Ordering;
pub(crate) use symbolica::atom::{Atom, AtomCore, AtomView};
use symbolica::coefficient::{CoefficientView, SerializedRational};
use symbolica::domains::integer::Integer;

/// A variable of the CAS (a model symbol's mangled name, or one of the derivation's own such
/// as the characteristic polynomial's λ).
pub(crate) type Variable = symbolica::atom::Symbol;

/// A variable of the derivation's own, by name (registered after the model's symbols).
pub(crate) fn variable(name: &str) -> Variable {
    register_symbols();
    symbolica::symbol!(name)
}

/// Simultaneous substitutions: every occurrence of each atom replaced by its value, in one pass.
pub(crate) struct Substitution(Vec<symbolica::id::Replacement>);

impl Substitution {
    pub(crate) fn new(pairs: impl IntoIterator<Item = (Atom, Atom)>) -> Substitution {
        Substitution(
            pairs.into_iter().map(|(from, to)| symbolica::id::Replacement::new(from.to_pattern(), to)).collect(),
        )
    }

    pub(crate) fn apply(&self, atom: &Atom) -> Atom {
        atom.replace_multiple(&self.0)
    }
}

/// The Symbolica name of a model symbol.
pub fn symbol_name(symbol: Symbol) -> String {
    match symbol {
        Symbol::Coordinate(i) => format!("q{i}"),
        Symbol::Rate(i) => format!("v{i}"),
        Symbol::Parameter(i) => format!("p{i}"),
        Symbol::Input(i) => format!("u{i}"),
        Symbol::Definition(i) => format!("d{i}"),
        Symbol::Time => "t".into(),
        Symbol::Pi => "cpi".into(),
        Symbol::Unknown(i) => format!("e{i}"),
        Symbol::Group(i) => format!("g{i}"),
        Symbol::Coefficient(i) => format!("a{i}"),
        // Entries are replaced by their values before anything reaches the CAS.
        Symbol::Entry(matrix, row, column) => format!("{}_{row}_{column}", matrix.name()),
        Symbol::Independent => "cnu".into(),
        Symbol::Acceleration(i) => format!("w{i}"),
        Symbol::Shared(i) => format!("s{i}"),
    }
}

/// The Symbolica symbol of a model symbol.
pub(crate) fn cas_symbol(symbol: Symbol) -> Variable {
    register_symbols();
    thread_local! {
        /// The symbols looked up so far: a lookup by name builds the name and asks Symbolica's
        /// state (which checks its licence), and the conversions ask for every symbol they meet.
        static KNOWN: std::cell::RefCell<rustc_hash::FxHashMap<Symbol, Variable>> = Default::default();
    }
    KNOWN.with(|known| *known.borrow_mut().entry(symbol).or_insert_with(|| symbolica::symbol!(&symbol_name(symbol))))
}

/// Takes the Symbolica lock, then registers the mangled names with Symbolica in one fixed order
/// before it sees any other. Symbolica orders symbols by registration, and the normal forms of
/// `together`, `cancel` and `factor` follow that order; registered on first use, a model's
/// generated code would depend on which models the process derived before it.
pub fn register_symbols() {
    static REGISTERED: std::sync::Once = std::sync::Once::new();
    crate::hold_symbolica_lock();
    REGISTERED.call_once(|| {
        let fixed = ["t", "cpi", "cnu", "lam", "lagrange_deformation_scale"].map(String::from);
        // `w` (the accelerations) last: registered later, it leaves the other symbols' order as it was.
        let indexed = ["p", "q", "v", "u", "e", "g", "a", "d", "staged", "w"]
            .into_iter()
            .flat_map(|prefix| (0..SYMBOLS_PER_KIND).map(move |index| format!("{prefix}{index}")));
        for name in fixed.into_iter().chain(indexed) {
            symbolica::symbol!(&name);
        }
    });
}

/// How many symbols of each kind [`register_symbols`] registers: more than any model of the
/// workspace has (a larger model's extra symbols follow in order of first use).
const SYMBOLS_PER_KIND: usize = 64;

/// Calls `found` on every variable an atom holds (once per occurrence), by one walk of it.
fn each_variable(view: AtomView<'_>, found: &mut impl FnMut(Variable)) {
    match view {
        AtomView::Num(_) => {}
        AtomView::Var(variable) => found(variable.get_symbol()),
        AtomView::Fun(function) => function.iter().for_each(|argument| each_variable(argument, found)),
        AtomView::Pow(power) => {
            let (base, exponent) = power.get_base_exp();
            each_variable(base, found);
            each_variable(exponent, found);
        }
        AtomView::Mul(product) => product.iter().for_each(|factor| each_variable(factor, found)),
        AtomView::Add(sum) => sum.iter().for_each(|term| each_variable(term, found)),
    }
}

/// The model symbols an atom holds (each once, in no particular order), by one walk of it.
pub(crate) fn symbols_in(atom: &Atom) -> Vec<Symbol> {
    let mut found = std::collections::HashSet::new();
    each_variable(atom.as_view(), &mut |variable| {
        if let Some(symbol) = symbol_of(variable) {
            found.insert(symbol);
        }
    });
    found.into_iter().collect()
}

/// The model symbol a CAS variable stands for, if it is one.
pub(crate) fn symbol_of(variable: Variable) -> Option<Symbol> {
    symbol_from_name(variable.get_stripped_name())
}

fn symbol_from_name(name: &str) -> Option<Symbol> {
    match name {
        "t" => return Some(Symbol::Time),
        "cpi" => return Some(Symbol::Pi),
        "cnu" => return Some(Symbol::Independent),
        _ => {}
    }
    let mut characters = name.chars();
    let prefix = characters.next()?;
    let index: usize = characters.as_str().parse().ok()?;
    match prefix {
        'q' => Some(Symbol::Coordinate(index)),
        'v' => Some(Symbol::Rate(index)),
        'p' => Some(Symbol::Parameter(index)),
        'u' => Some(Symbol::Input(index)),
        'd' => Some(Symbol::Definition(index)),
        'e' => Some(Symbol::Unknown(index)),
        'g' => Some(Symbol::Group(index)),
        'a' => Some(Symbol::Coefficient(index)),
        'w' => Some(Symbol::Acceleration(index)),
        's' => Some(Symbol::Shared(index)),
        _ => None,
    }
}

/// The Symbolica atom of an expression.
pub fn to_atom(expr: &Expr) -> Result<Atom, DerivationError> {
    register_symbols();
    build(expr)
}

fn build(expr: &Expr) -> Result<Atom, DerivationError> {
    Ok(match expr {
        Expr::Number(value) => number_atom(value),
        Expr::Symbol(symbol) => Atom::var(cas_symbol(*symbol)),
        Expr::Add(terms) => {
            let terms: Vec<Atom> = terms.iter().map(build).collect::<Result<_, _>>()?;
            Atom::add_many(terms.iter())
        }
        Expr::Mul(factors) => {
            let factors: Vec<Atom> = factors.iter().map(build).collect::<Result<_, _>>()?;
            Atom::mul_many(factors.iter())
        }
        Expr::Pow(base, exponent) => match (&**base, &**exponent) {
            // The CAS takes exponents of 64 bits (a larger one made it panic): beyond that only
            // the powers that stay small, of 0, 1 and −1, are exact; the others are errors.
            (base, Expr::Number(power))
                if power
                    .to_fraction()
                    .is_none_or(|(top, bottom)| i64::try_from(top).is_err() || i64::try_from(bottom).is_err()) =>
            {
                match base {
                    Expr::Number(value) if *value == Rational::integer(1) => Atom::num(1),
                    Expr::Number(value) if *value == Rational::integer(0) && power.is_positive() => Atom::num(0),
                    Expr::Number(value) if *value == Rational::integer(-1) && power.is_integer() => {
                        Atom::num(if power.numerator().bit(0) { -1 } else { 1 })
                    }
                    _ => {
                        return Err(DerivationError::Unsupported(format!(
                            "the exponent {power} does not fit in 64 bits"
                        )))
                    }
                }
            }
            _ => build(base)?.pow(build(exponent)?),
        },
        Expr::Call(function, argument) => {
            let argument = build(argument)?;
            let cas = symbolica::atom::Symbol::call;
            match function {
                Function::Sin => cas(symbolica::atom::Symbol::SIN, &argument),
                Function::Cos => cas(symbolica::atom::Symbol::COS, &argument),
                Function::Tan => {
                    cas(symbolica::atom::Symbol::SIN, &argument) / cas(symbolica::atom::Symbol::COS, &argument)
                }
                Function::Exp => cas(symbolica::atom::Symbol::EXP, &argument),
                Function::Ln => cas(symbolica::atom::Symbol::LOG, &argument),
            }
        }
    })
}

/// The expression of a Symbolica atom, in canonical (sorted) order.
pub fn from_atom(atom: &Atom) -> Result<Expr, DerivationError> {
    walk(atom.as_view()).map(canonical)
}

fn walk(view: AtomView<'_>) -> Result<Expr, DerivationError> {
    use symbolica::atom::Symbol as Cas;
    Ok(match view {
        AtomView::Num(number) => Expr::Number(coefficient(number.get_coeff_view())?),
        AtomView::Var(variable) => {
            let symbol = variable.get_symbol();
            if symbol == Cas::PI {
                Expr::Symbol(Symbol::Pi)
            } else if symbol == Cas::E {
                Expr::one().call(Function::Exp)
            } else {
                let name = symbol.get_stripped_name();
                Expr::Symbol(symbol_from_name(name).ok_or_else(|| {
                    DerivationError::Unsupported(format!(
                        "the computer-algebra system introduced a symbol `{}` that is not the model's",
                        name.escape_default()
                    ))
                })?)
            }
        }
        AtomView::Fun(function) => {
            let symbol = function.get_symbol();
            let known = [
                (Cas::SIN, Some(Function::Sin)),
                (Cas::COS, Some(Function::Cos)),
                (Cas::EXP, Some(Function::Exp)),
                (Cas::LOG, Some(Function::Ln)),
                (Cas::SQRT, None),
            ];
            let Some((_, kind)) = known.iter().find(|(candidate, _)| *candidate == symbol) else {
                return Err(DerivationError::Unsupported(format!(
                    "the computer-algebra system produced a function `{}`, which the model language does not have",
                    symbol.get_stripped_name().escape_default()
                )));
            };
            if function.get_nargs() != 1 {
                return Err(DerivationError::Unsupported(format!("a function of {} arguments", function.get_nargs())));
            }
            let argument = walk(function.get(0))?;
            // The logarithm of a constant that is not positive is not real (or infinite): the
            // emitted `ln` would be NaN or −∞.
            if let (Some(Function::Ln), Expr::Number(value)) = (kind, &argument) {
                if !value.is_positive() {
                    return Err(DerivationError::Unsupported(format!(
                        "the derivation produced ln({value}), which is not a real number"
                    )));
                }
            }
            match kind {
                Some(kind) => argument.call(*kind),
                None => argument.sqrt(),
            }
        }
        AtomView::Pow(power) => {
            let (base, exponent) = power.get_base_exp();
            let (base, exponent) = (walk(base)?, walk(exponent)?);
            // A negative constant to a fractional power has no real principal value (the
            // emitted `powf` would be NaN).
            if let (Expr::Number(base), Expr::Number(exponent)) = (&base, &exponent) {
                if base.is_negative() && !exponent.is_integer() {
                    return Err(DerivationError::Unsupported(format!(
                        "the derivation produced ({base})^({exponent}), a negative number to a fractional power, which is not real"
                    )));
                }
            }
            match exponent {
                // `x^-n` as `1/x^n`: a reciprocal of a power reads (and emits) as a division.
                Expr::Number(value) if value.is_integer() && value.cmp_value(&Rational::integer(-1)).is_lt() => {
                    Expr::Pow(
                        Box::new(Expr::Pow(Box::new(base), Box::new(Expr::Number(value.neg())))),
                        Box::new(Expr::integer(-1)),
                    )
                }
                exponent => Expr::Pow(Box::new(base), Box::new(exponent)),
            }
        }
        AtomView::Mul(product) => {
            // Reciprocals gathered into one denominator, `a/(x y)`: one division instead of two.
            let mut numerator = Vec::new();
            let mut denominator = Vec::new();
            for factor in product.iter() {
                match walk(factor)? {
                    Expr::Pow(base, exponent) if *exponent == Expr::integer(-1) => denominator.push(*base),
                    other => numerator.push(other),
                }
            }
            if !denominator.is_empty() {
                numerator.push(Expr::product(denominator).powi(-1));
            }
            Expr::product(numerator)
        }
        AtomView::Add(sum) => Expr::sum(sum.iter().map(walk).collect::<Result<Vec<_>, _>>()?),
    })
}

/// The largest exponent the rational-function routines are given: their cost grows fast with
/// the degree (`exp(710)`, which the CAS writes as `𝑒^710`, a polynomial of degree 710 in `𝑒`,
/// took minutes in `together`; `𝑒^300` takes half a second), while a characteristic polynomial
/// (at most twelve coordinates) has degree 24.
pub(crate) const MAX_POLYNOMIAL_EXPONENT: u64 = 256;

/// Whether Symbolica's rational-function routines (`together`, `cancel`, `factor`) can take the
/// atom in reasonable time: they convert it to polynomials, which fails (by panicking) on an
/// infinite or undefined coefficient and on an integer exponent beyond 16 bits, and is slow
/// for high degrees ([`MAX_POLYNOMIAL_EXPONENT`]).
pub(crate) fn polynomial_safe(atom: &Atom) -> bool {
    fn safe(view: AtomView<'_>) -> bool {
        match view {
            AtomView::Num(number) => !matches!(
                number.get_coeff_view(),
                CoefficientView::Indeterminate | CoefficientView::Infinity(_) | CoefficientView::Float(..)
            ),
            AtomView::Var(_) => true,
            AtomView::Fun(function) => function.iter().all(safe),
            AtomView::Pow(power) => {
                let (base, exponent) = power.get_base_exp();
                let small = match exponent {
                    AtomView::Num(number) => match number.get_coeff_view() {
                        CoefficientView::Natural(numerator, denominator, 0, _) => {
                            numerator.unsigned_abs() <= MAX_POLYNOMIAL_EXPONENT
                                && denominator.unsigned_abs() <= MAX_POLYNOMIAL_EXPONENT
                        }
                        _ => false,
                    },
                    _ => true,
                };
                small && safe(base) && safe(exponent)
            }
            AtomView::Mul(product) => product.iter().all(safe),
            AtomView::Add(sum) => sum.iter().all(safe),
        }
    }
    safe(atom.as_view())
}

/// Runs one of Symbolica's rational-function routines, which panic (instead of returning an
/// error) when an intermediate result has an infinite coefficient that [`polynomial_safe`] could
/// not see beforehand: the panic becomes `None`.
pub(crate) fn guarded(operation: impl FnOnce() -> Atom) -> Option<Atom> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(operation)).ok()
}

/// A Symbolica coefficient as an exact rational, or why it is not one.
fn coefficient(view: CoefficientView<'_>) -> Result<Rational, DerivationError> {
    let complex = || {
        DerivationError::Unsupported(
            "the derivation produced a complex number (the square root or logarithm of a negative constant?); the model's expressions must be real".into(),
        )
    };
    let zero_denominator =
        || DerivationError::Unsupported("the derivation produced a fraction with a zero denominator".into());
    match view {
        CoefficientView::Natural(numerator, denominator, imaginary, _) => {
            if imaginary != 0 {
                return Err(complex());
            }
            Rational::new(numerator.into(), denominator.into()).ok_or_else(zero_denominator)
        }
        CoefficientView::Large(real, imaginary) => {
            if !imaginary.is_zero() {
                return Err(complex());
            }
            let value = match real {
                SerializedRational::Natural(numerator, denominator) => {
                    return Rational::new(numerator.into(), denominator.into()).ok_or_else(zero_denominator)
                }
                large => large.to_rat(),
            };
            Rational::from_integers(to_bigint(&value.numerator()), to_bigint(&value.denominator())).ok_or_else(zero_denominator)
        }
        CoefficientView::Indeterminate => Err(DerivationError::Unsupported("the derivation produced an undefined value such as 0/0 (a division by an expression that is zero?)".into())),
        CoefficientView::Infinity(_) => Err(DerivationError::Unsupported("the derivation produced an infinite value: a division by zero (an expression such as 1/(x - x), or a denominator that vanishes at the operating point)".into())),
        CoefficientView::Float(..) => Err(DerivationError::Unsupported("the derivation produced a floating-point number; the model's numbers must be exact".into())),
        CoefficientView::FiniteField(..) | CoefficientView::RationalPolynomial(_) => Err(DerivationError::Unsupported("the derivation produced a coefficient the model language cannot represent".into())),
    }
}

/// 2^62: the base in which integers cross the boundary, since the CAS's integer type converts
/// to `i64` only.
const LIMB: i64 = 1 << 62;

/// A CAS integer of any size as a `BigInt`, through base-2^62 digits (`value = q·2^62 + r`,
/// whatever the sign convention of the CAS's division).
fn to_bigint(value: &Integer) -> BigInt {
    if let Some(small) = value.to_i64() {
        return BigInt::from(small);
    }
    let (quotient, remainder) = value.quot_rem(&Integer::new(LIMB));
    to_bigint(&quotient) * BigInt::from(LIMB) + BigInt::from(remainder.to_i64().unwrap_or_default())
}

/// The CAS number of an exact rational of any size, built by the CAS's own exact arithmetic
/// from base-2^62 digits where it does not fit in `i128`.
fn number_atom(value: &Rational) -> Atom {
    if let Some(fraction) = value.to_fraction() {
        return Atom::num(fraction);
    }
    let integer = |value: BigInt| -> Atom {
        let (sign, digits) = value.to_u64_digits();
        // Base 2^32 digits, most significant first: each fits an `i64`.
        let mut atom = Atom::num(0);
        for digit in digits.iter().rev().flat_map(|digit| [digit >> 32, digit & 0xffff_ffff]) {
            atom = atom * Atom::num(1i64 << 32) + Atom::num(digit as i64);
        }
        if sign == num_bigint::Sign::Minus {
            -atom
        } else {
            atom
        }
    };
    integer(value.numerator()) / integer(value.denominator())
}

/// Sorts the operands of sums and products recursively, numbers first.
pub fn canonical(expr: Expr) -> Expr {
    match expr {
        Expr::Add(terms) => Expr::sum(sorted(terms.into_iter().map(canonical).collect())),
        Expr::Mul(factors) => Expr::product(sorted(factors.into_iter().map(canonical).collect())),
        Expr::Pow(base, exponent) => canonical(*base).pow(canonical(*exponent)),
        Expr::Call(function, argument) => canonical(*argument).call(function),
        other => other,
    }
}

/// `operands` in the order of [`sort_key`], equal ones in their given order (a stable sort).
fn sorted(operands: Vec<Expr>) -> Vec<Expr> {
    if operands.len() < 2 {
        return operands;
    }
    let keys: Vec<SortKey> = operands.iter().map(sort_key).collect();
    let mut order: Vec<usize> = (0..operands.len()).collect();
    order.sort_by(|&a, &b| keys[a].order(&keys[b], &operands[a], &operands[b]));
    let mut operands: Vec<Option<Expr>> = operands.into_iter().map(Some).collect();
    order.into_iter().filter_map(|index| operands[index].take()).collect()
}

/// How much of an operand's printed form [`sort_key`] prints at first: operands mostly differ
/// within it, and printing each one whole at every level of a deep expression is quadratic.
const SORT_PREFIX: usize = 64;

/// Numbers first, then terms with a positive sign before those with a negative one (a sum
/// reads `θ₁ − θ₂`, not `−θ₂ + θ₁`), then by printed form with runs of digits compared as
/// numbers (`m2 + m3 + … + m12`, not `m10 + m11 + m12 + m2`): stable, and readable.
fn sort_key(expr: &Expr) -> SortKey {
    // Factors are sorted first, so a product's number leads it.
    let negative = match expr {
        Expr::Mul(factors) => matches!(factors.first(), Some(Expr::Number(value)) if value.is_negative()),
        _ => false,
    };
    let (start, cut) = expr.printed_prefix(SORT_PREFIX);
    SortKey { not_number: !matches!(expr, Expr::Number(_)), negative, start, cut, whole: OnceCell::new() }
}

/// [`sort_key`]'s key. The printed forms are compared in natural order ([`natural_chunks`]),
/// chunk by chunk without allocating: by their starts where those decide, whole otherwise.
struct SortKey {
    not_number: bool,
    negative: bool,
    /// The printed form's start, and whether it goes on.
    start: String,
    cut: bool,
    /// The whole printed form of a cut one, printed when the starts do not decide.
    whole: OnceCell<String>,
}

impl SortKey {
    /// The order of the operands `a` and `b`, whose keys `self` and `other` are.
    fn order(&self, other: &SortKey, a: &Expr, b: &Expr) -> Ordering {
        (self.not_number, self.negative).cmp(&(other.not_number, other.negative)).then_with(|| {
            natural_order_of_starts((&self.start, self.cut), (&other.start, other.cut))
                .unwrap_or_else(|| natural_chunks(self.whole(a)).cmp(natural_chunks(other.whole(b))))
        })
    }

    /// The whole printed form of `expr`, whose key this is.
    fn whole(&self, expr: &Expr) -> &str {
        if self.cut {
            self.whole.get_or_init(|| expr.to_string())
        } else {
            &self.start
        }
    }
}

/// The natural order of two printed forms known by their starts (each with whether it goes
/// on), or `None` where the starts do not decide it. A run of digits that ends a start which
/// goes on may be longer in the whole, so it decides nothing; every other chunk is the whole's.
fn natural_order_of_starts((a, a_cut): (&str, bool), (b, b_cut): (&str, bool)) -> Option<Ordering> {
    let mut a_chunks = natural_chunks(a).peekable();
    let mut b_chunks = natural_chunks(b).peekable();
    loop {
        let a_chunk = a_chunks.next();
        let a_open = a_cut && a_chunks.peek().is_none();
        let b_chunk = b_chunks.next();
        let b_open = b_cut && b_chunks.peek().is_none();
        match (a_chunk, b_chunk) {
            (None, None) => return (!a_cut && !b_cut).then_some(Ordering::Equal),
            (None, Some(_)) => return (!a_cut).then_some(Ordering::Less),
            (Some(_), None) => return (!b_cut).then_some(Ordering::Greater),
            (Some(a_chunk), Some(b_chunk)) => {
                let open = |chunk: &NaturalChunk, open: bool| open && matches!(chunk, NaturalChunk::Digits(..));
                if open(&a_chunk, a_open) || open(&b_chunk, b_open) {
                    return None;
                }
                if a_chunk != b_chunk {
                    return Some(a_chunk.cmp(&b_chunk));
                }
            }
        }
    }
}

/// A piece of text for natural ordering: a run of digits (by the length of its significant
/// digits, then digit by digit, so that any length compares as a number) or a single other
/// character. Characters order before digit runs.
#[derive(PartialEq, Eq, PartialOrd, Ord)]
enum NaturalChunk<'a> {
    Character(char),
    Digits(usize, &'a str),
}

/// The natural chunks of `text`, in order (compared lexicographically, a prefix first).
fn natural_chunks(text: &str) -> impl Iterator<Item = NaturalChunk<'_>> {
    let mut rest = text;
    std::iter::from_fn(move || {
        let character = rest.chars().next()?;
        if character.is_ascii_digit() {
            let end = rest.find(|next: char| !next.is_ascii_digit()).unwrap_or(rest.len());
            let (digits, after) = rest.split_at(end);
            rest = after;
            Some(NaturalChunk::Digits(digits.trim_start_matches('0').len(), digits))
        } else {
            rest = &rest[character.len_utf8()..];
            Some(NaturalChunk::Character(character))
        }
    })
}

pub fn is_zero(atom: &Atom) -> bool {
    atom.is_zero()
}

/// `∂atom/∂v` for each of `variables`, what Symbolica's `derivative` gives, with a sum's terms
/// walked once and each differentiated only by the variables it holds. Differentiated whole, a
/// sum builds and adds a zero for every term that lacks the variable, so the partials of a long
/// sum by each of its many variables cost their number times its length.
pub(crate) fn partials(atom: &Atom, variables: &[Variable]) -> Vec<Atom> {
    let slot_of: rustc_hash::FxHashMap<Variable, usize> =
        variables.iter().enumerate().map(|(slot, variable)| (*variable, slot)).collect();
    let mut terms: Vec<Vec<Atom>> = vec![Vec::new(); variables.len()];
    let mut slots = Vec::new();
    let mut differentiate = |term: AtomView<'_>| {
        slots.clear();
        each_variable(term, &mut |variable| {
            if let Some(&slot) = slot_of.get(&variable) {
                if !slots.contains(&slot) {
                    slots.push(slot);
                }
            }
        });
        for &slot in &slots {
            terms[slot].push(term.derivative(variables[slot]));
        }
    };
    match atom.as_view() {
        AtomView::Add(sum) => sum.iter().for_each(&mut differentiate),
        whole => differentiate(whole),
    }
    terms
        .into_iter()
        .map(|mut terms| match terms.len() {
            0 => Atom::num(0),
            1 => terms.pop().unwrap_or_default(),
            _ => Atom::add_many(terms.iter()),
        })
        .collect()
}
