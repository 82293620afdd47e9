//! Algebra on atoms: rational normal forms, the Pythagorean simplification, determinants by
//! fraction-free elimination, and polynomials in one variable (coefficients, factors).

use super::{from_atom, guarded, polynomial_safe, Atom, AtomCore, AtomView, Variable};
use crate::DerivationError;
use lagrange_syntax::Expr;

/// The largest multiplicity of a factor that is expanded into copies of it.
const MAX_COPIED_MULTIPLICITY: i128 = 1024;

/// Expands `atom`, then rewrites `sin(x)^2` as `1 − cos(x)^2` and expands again, so that the
/// Pythagorean identity cancels (a rigid link's `l²(sin² + cos²)` becomes `l²`).
pub(crate) fn simplify(atom: &Atom) -> Atom {
    let mut rewritten = atom.expand();
    // Where no power of a sine is left, no rewrite matches (and each one checks Symbolica's
    // licence, which is much of the cost of `simplify` on small quantities).
    if has_sine_power(rewritten.as_view()) {
        SINE_POWERS.with(|rewrites| {
            for (power, replacement) in rewrites {
                rewritten = rewritten.replace(power.clone()).with(replacement.clone());
            }
        });
    }
    rewritten.expand()
}

/// Whether `view` holds a power of a sine (of anything), which [`SINE_POWERS`] rewrite; the
/// rewrites bring in no new ones.
fn has_sine_power(view: AtomView<'_>) -> bool {
    match view {
        AtomView::Num(_) | AtomView::Var(_) => false,
        AtomView::Fun(function) => function.iter().any(has_sine_power),
        AtomView::Pow(power) => {
            let (base, exponent) = power.get_base_exp();
            matches!(base, AtomView::Fun(function) if function.get_symbol() == symbolica::atom::Symbol::SIN)
                || has_sine_power(base)
                || has_sine_power(exponent)
        }
        AtomView::Mul(product) => product.iter().any(has_sine_power),
        AtomView::Add(sum) => sum.iter().any(has_sine_power),
    }
}

thread_local! {
    /// [`simplify`]'s rewrites, higher powers first: products of rotations give sin⁴ (cos⁴ +
    /// 2 cos² sin² + sin⁴ is 1). Parsed once: `simplify` runs on every quantity a linearisation
    /// takes at its point, and parsing the patterns on each call was half of its time.
    static SINE_POWERS: Vec<(Atom, Atom)> = [
        ("sin(x_)^8", "(1 - cos(x_)^2)^4"),
        ("sin(x_)^7", "sin(x_)*(1 - cos(x_)^2)^3"),
        ("sin(x_)^6", "(1 - cos(x_)^2)^3"),
        ("sin(x_)^5", "sin(x_)*(1 - cos(x_)^2)^2"),
        ("sin(x_)^4", "(1 - cos(x_)^2)^2"),
        ("sin(x_)^3", "sin(x_)*(1 - cos(x_)^2)"),
        ("sin(x_)^2", "1 - cos(x_)^2"),
    ]
    .into_iter()
    .map(|(power, replacement)| (symbolica::parse!(power), symbolica::parse!(replacement)))
    .collect();
}

/// Rational normal form: one fraction, common factors cancelled, numerator expanded.
pub(crate) fn rational(atom: &Atom) -> Atom {
    // What the polynomial routines cannot take stays as it is (a later conversion reports it).
    if !polynomial_safe(atom) {
        return atom.clone();
    }
    // `together` itself can create an infinity (a denominator that cancels to zero).
    let combined = atom.together();
    if !polynomial_safe(&combined) {
        return combined;
    }
    guarded(|| combined.cancel()).unwrap_or(combined)
}

/// A polynomial's expanded form, or the rational normal form (one fraction) when it has a
/// denominator.
pub(crate) fn normal(atom: &Atom) -> Atom {
    let normal = rational(atom);
    let has_denominator = from_atom(&normal).is_ok_and(|expr| has_symbolic_denominator(&expr));
    if has_denominator {
        normal
    } else {
        normal.expand()
    }
}

fn has_symbolic_denominator(expr: &Expr) -> bool {
    match expr {
        Expr::Number(_) | Expr::Symbol(_) => false,
        Expr::Pow(base, exponent) => {
            matches!(&**exponent, Expr::Number(value) if value.is_negative()) && !base.symbols().is_empty()
                || has_symbolic_denominator(base)
        }
        Expr::Add(items) | Expr::Mul(items) => items.iter().any(has_symbolic_denominator),
        Expr::Call(_, argument) => has_symbolic_denominator(argument),
    }
}

/// How many terms an entry of the elimination may reach before [`determinant`] gives up: the
/// determinant of a dense symbolic matrix has up to n! terms, and a model whose analysis would
/// need one that large gets no symbolic characteristic polynomial rather than a hang.
pub(crate) const MAX_ELIMINATION_TERMS: usize = 50_000;

/// The determinant by fraction-free Gaussian elimination (Bareiss): `n³/3` entry updates
/// `a_ij ← (a_kk a_ij − a_ik a_kj) / a_(k−1)(k−1)`, each division exact (by Sylvester's
/// identity every intermediate entry is a minor of the matrix), carried out by cancelling the
/// rational normal form. Entries may be rational functions; sines and cosines are independent
/// indeterminates here, which keeps the identity exact. `None` when an intermediate entry
/// exceeds [`MAX_ELIMINATION_TERMS`].
pub(crate) fn determinant(matrix: &[Vec<Atom>]) -> Option<Atom> {
    let size = matrix.len();
    let mut rows: Vec<Vec<Atom>> = matrix.iter().map(|row| row.iter().map(rational).collect()).collect();
    let mut negated = false;
    let mut previous = Atom::num(1);
    for k in 0..size {
        // The pivot: a non-zero entry of column k at or below the diagonal, the shortest one
        // (fewer terms keep the exact divisions cheap).
        let Some(pivot) = (k..size).filter(|&i| !rows[i][k].is_zero()).min_by_key(|&i| rows[i][k].nterms()) else {
            return Some(Atom::num(0));
        };
        if pivot != k {
            rows.swap(pivot, k);
            negated = !negated;
        }
        for i in k + 1..size {
            for j in k + 1..size {
                let updated = rational(&((&rows[k][k] * &rows[i][j] - &rows[i][k] * &rows[k][j]) / &previous));
                if updated.nterms() > MAX_ELIMINATION_TERMS {
                    return None;
                }
                rows[i][j] = updated;
            }
        }
        previous = rows[k][k].clone();
    }
    let determinant = if size == 0 { Atom::num(1) } else { previous };
    Some(if negated { -determinant } else { determinant })
}

/// The coefficients of a polynomial in `variable`, ascending (`degree + 1` of them), read off
/// the terms of its expansion.
pub(crate) fn polynomial_coefficients(
    polynomial: &Atom,
    variable: Variable,
    degree: usize,
) -> Result<Vec<Atom>, DerivationError> {
    let not_polynomial = || {
        DerivationError::Unsupported(
            "the characteristic polynomial is not a polynomial of the degree its size allows".into(),
        )
    };
    let expanded = polynomial.expand();
    let mut terms: Vec<Vec<Atom>> = vec![Vec::new(); degree + 1];
    let mut add = |term: AtomView<'_>| -> Result<(), DerivationError> {
        let (power, rest) = power_of(term, variable).ok_or_else(not_polynomial)?;
        terms.get_mut(power).ok_or_else(not_polynomial)?.push(rest);
        Ok(())
    };
    match expanded.as_view() {
        AtomView::Add(sum) => sum.iter().try_for_each(&mut add)?,
        term => add(term)?,
    }
    Ok(terms.iter().map(|parts| if parts.is_empty() { Atom::num(0) } else { Atom::add_many(parts.iter()) }).collect())
}

/// A term of an expanded polynomial as `(k, c)` with `term = c variable^k`, `c` free of the
/// variable; `None` if the term is not of that form (a negative or symbolic power).
fn power_of(term: AtomView<'_>, variable: Variable) -> Option<(usize, Atom)> {
    let factor_power = |factor: AtomView<'_>| -> Option<Option<usize>> {
        match factor {
            AtomView::Var(name) if name.get_symbol() == variable => Some(Some(1)),
            AtomView::Pow(power) => {
                let (base, exponent) = power.get_base_exp();
                if !matches!(base, AtomView::Var(name) if name.get_symbol() == variable) {
                    return (!factor.to_owned().contains_symbol(variable)).then_some(None);
                }
                match from_atom(&exponent.to_owned()).ok()? {
                    Expr::Number(value) if value.is_integer() && value.is_positive() => {
                        Some(Some(usize::try_from(value.to_integer()?).ok()?))
                    }
                    _ => None,
                }
            }
            other => (!other.to_owned().contains_symbol(variable)).then_some(None),
        }
    };
    match term {
        AtomView::Mul(product) => {
            let mut power = 0;
            let mut rest = Vec::new();
            for factor in product.iter() {
                match factor_power(factor)? {
                    Some(exponent) => power += exponent,
                    None => rest.push(factor.to_owned()),
                }
            }
            Some((power, if rest.is_empty() { Atom::num(1) } else { Atom::mul_many(rest.iter()) }))
        }
        single => Some(match factor_power(single)? {
            Some(exponent) => (exponent, Atom::num(1)),
            None => (0, single.to_owned()),
        }),
    }
}

/// The factors of a polynomial in `variable` (over the rationals, through Symbolica's `factor`)
/// that contain it, as ascending coefficient lists, lowest degree first, the remaining constant
/// folded into the first. A polynomial that does not factor gives itself.
pub(crate) fn factors_in(
    polynomial: &Atom,
    variable: Variable,
    degree: usize,
) -> Result<Vec<Vec<Atom>>, DerivationError> {
    if !polynomial_safe(polynomial) {
        return Ok(vec![]);
    }
    let factored = polynomial.factor();
    let items: Vec<Atom> = match factored.as_mul_view() {
        Some(product) => product.iter().map(|factor| factor.to_owned()).collect(),
        None => vec![factored.clone()],
    };
    let mut constant = Atom::num(1);
    let mut with_variable: Vec<Atom> = Vec::new();
    for item in items {
        // A repeated factor comes as a power: expand it into copies.
        let (base, copies) = match item.as_view() {
            AtomView::Pow(power) => {
                let (base, exponent) = power.get_base_exp();
                match from_atom(&exponent.to_owned())? {
                    // A multiplicity too large to copy stays one power.
                    Expr::Number(value)
                        if value.to_integer().is_some_and(|copies| (1..=MAX_COPIED_MULTIPLICITY).contains(&copies)) =>
                    {
                        (
                            base.to_owned(),
                            value.to_integer().and_then(|copies| usize::try_from(copies).ok()).unwrap_or(1),
                        )
                    }
                    _ => (item.clone(), 1),
                }
            }
            _ => (item.clone(), 1),
        };
        if base.contains_symbol(variable) {
            for _ in 0..copies {
                with_variable.push(base.clone());
            }
        } else {
            constant *= item;
        }
    }
    if with_variable.is_empty() {
        return Ok(Vec::new());
    }
    let mut coefficient_lists = Vec::new();
    for factor in &with_variable {
        coefficient_lists.push(polynomial_coefficients(factor, variable, degree)?);
    }
    for list in &mut coefficient_lists {
        while list.len() > 1 && list.last().is_some_and(|coefficient| coefficient.is_zero()) {
            list.pop();
        }
    }
    coefficient_lists.sort_by_key(|list| list.len());
    if let Some(first) = coefficient_lists.first_mut() {
        for coefficient in first.iter_mut() {
            *coefficient = rational(&(&*coefficient * &constant));
        }
    }
    Ok(coefficient_lists)
}

/// `atom` (expanded) with every power `sin(x)^k`, k ≥ 2, rewritten through `sin² = 1 − cos²`
/// and expanded: a polynomial in the sines and cosines of independent angles is then in a
/// normal form (sines of degree at most one), zero exactly when the polynomial is.
pub(crate) fn without_sine_powers(atom: &Atom) -> Atom {
    without_powers_of(atom, "sin", "cos")
}

/// `atom` (expanded) with every power `f(x)^k`, k ≥ 2, written through `f² = 1 − g²` (`f`, `g`
/// a sine and a cosine) until nothing changes (at most eight rounds, powers up to eight).
fn without_powers_of(atom: &Atom, function: &str, other: &str) -> Atom {
    let mut reduced = atom.expand();
    for _ in 0..8 {
        let mut next = reduced.clone();
        for power in 2..=8 {
            let pattern = symbolica::parse!(&format!("{function}(x_)^{power}"));
            let replacement = symbolica::parse!(&format!("{function}(x_)^{}*(1 - {other}(x_)^2)", power - 2));
            next = next.replace(pattern).with(replacement);
        }
        let next = next.expand();
        if next == reduced {
            break;
        }
        reduced = next;
    }
    reduced
}

/// `atom` (expanded) with every power `cos(x)^k`, k ≥ 2, rewritten through `cos² = 1 − sin²`:
/// the twin of [`without_sine_powers`].
pub(crate) fn without_cosine_powers(atom: &Atom) -> Atom {
    without_powers_of(atom, "cos", "sin")
}

/// Whether `atom` has a sine or a cosine (of anything) in it.
pub(crate) fn has_sine_or_cosine(atom: &Atom) -> bool {
    fn walk(expr: &Expr) -> bool {
        match expr {
            Expr::Call(lagrange_syntax::Function::Sin | lagrange_syntax::Function::Cos, _) => true,
            Expr::Call(_, argument) => walk(argument),
            Expr::Add(items) | Expr::Mul(items) => items.iter().any(walk),
            Expr::Pow(base, exponent) => walk(base) || walk(exponent),
            Expr::Number(_) | Expr::Symbol(_) => false,
        }
    }
    from_atom(atom).is_ok_and(|expr| walk(&expr))
}

/// Entries with more terms than this, expanded, are left as they are by [`readable`]: its
/// rational normal forms grow fast with size (a Robe–Kane forcing entry of 14 terms expands to
/// 4,696 and took seconds), and a reader does not read such an entry term by term.
const MAX_READABLE_TERMS: usize = 200;

/// Entries with more terms than this are not factored by [`readable`] (factoring grows fast
/// with size, and a long entry rarely factors).
const MAX_FACTORED_TERMS: usize = 64;

/// The shortest of an entry's equal forms under `sin² + cos² = 1`, for a reader: as it is, with
/// every power of a sine written through cosines, or every power of a cosine through sines,
/// each in its rational normal form and factored. Fewest operations wins; the form as it is on
/// a tie. A pendulum's `m l² − m l² cos²θ` reads `m l² sin²θ`, and a conical pendulum's
/// characteristic polynomial loses the `sin²θ₀` and `cos²θ₀` terms that cancel.
pub(crate) fn readable(atom: &Atom) -> Atom {
    let operations = |candidate: &Atom| from_atom(candidate).map_or(usize::MAX, |expr| expr.operations());
    if atom.nterms() > MAX_READABLE_TERMS || !polynomial_safe(atom) || !has_sine_or_cosine(atom) {
        return atom.clone();
    }
    // Expanded once, for the bound and for both rewritings (which start from the expansion).
    let expanded = atom.expand();
    if expanded.nterms() > MAX_READABLE_TERMS {
        return atom.clone();
    }
    let mut best = (operations(atom), atom.clone());
    for form in [without_sine_powers(&expanded), without_cosine_powers(&expanded)] {
        let normal = normal(&form);
        let mut candidates = vec![normal.clone()];
        if normal.nterms() <= MAX_FACTORED_TERMS && polynomial_safe(&normal) {
            if let Some(factored) = guarded(|| normal.factor()) {
                // The factors `cos x − 1` and `cos x + 1` that factoring finds are `−sin² x`.
                let squares = factored
                    .replace(symbolica::parse!("(cos(x_) - 1)*(cos(x_) + 1)"))
                    .with(symbolica::parse!("-sin(x_)^2"))
                    .replace(symbolica::parse!("(1 - cos(x_))*(1 + cos(x_))"))
                    .with(symbolica::parse!("sin(x_)^2"));
                candidates.push(factored);
                candidates.push(squares);
            }
        }
        for candidate in candidates {
            let count = operations(&candidate);
            if count < best.0 {
                best = (count, candidate);
            }
        }
    }
    best.1
}
