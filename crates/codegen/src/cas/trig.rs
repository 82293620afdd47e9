//! Sines and cosines of sums, both ways. [`expand_angles`] writes `sin(a ± b)` and `cos(a ± b)`
//! through products of sines and cosines, so that expansion reaches one normal form (a
//! polynomial in the sines and cosines of single angles); [`combine_angles`] gathers such
//! products back, `m l₁ l₂ (cos θ₁ cos θ₂ + sin θ₁ sin θ₂) = m l₁ l₂ cos(θ₁ − θ₂)`, and collects
//! terms that differ only in their parameters, `m₁ l₁² + m₂ l₁² = (m₁ + m₂) l₁²`, so that the
//! equations read as a textbook writes them.

use std::collections::BTreeMap;
use symbolica::atom::{Atom, AtomCore, AtomView, Symbol as Cas};

/// `atom` with the sine and cosine of every sum (and of every negated argument) written
/// through the sines and cosines of its terms.
pub(crate) fn expand_angles(atom: &Atom) -> Atom {
    rewrite(atom.as_view())
}

fn rewrite(view: AtomView<'_>) -> Atom {
    match view {
        AtomView::Num(_) | AtomView::Var(_) => view.to_owned(),
        AtomView::Add(sum) => Atom::add_many(sum.iter().map(rewrite).collect::<Vec<_>>().iter()),
        AtomView::Mul(product) => Atom::mul_many(product.iter().map(rewrite).collect::<Vec<_>>().iter()),
        AtomView::Pow(power) => {
            let (base, exponent) = power.get_base_exp();
            rewrite(base).pow(rewrite(exponent))
        }
        AtomView::Fun(function) => {
            let symbol = function.get_symbol();
            let arguments: Vec<Atom> = function.iter().map(rewrite).collect();
            if arguments.len() == 1 && (symbol == Cas::SIN || symbol == Cas::COS) {
                let terms = terms_of(&arguments[0]);
                let (sin, cos) = sin_cos_of_sum(&terms);
                return if symbol == Cas::SIN { sin } else { cos };
            }
            match arguments.as_slice() {
                [argument] => symbol.call(argument),
                // The model's functions take one argument; anything else is left as it is.
                _ => view.to_owned(),
            }
        }
    }
}

/// The terms of a sum (a single term otherwise).
fn terms_of(atom: &Atom) -> Vec<Atom> {
    match atom.as_view() {
        AtomView::Add(sum) => sum.iter().map(|term| term.to_owned()).collect(),
        _ => vec![atom.clone()],
    }
}

/// `(sin Σ, cos Σ)` of a sum of terms, by the angle-sum formulas, each term's sign taken out.
fn sin_cos_of_sum(terms: &[Atom]) -> (Atom, Atom) {
    let Some((first, rest)) = terms.split_first() else {
        return (Atom::num(0), Atom::num(1));
    };
    let (magnitude, negative) = sign_split(first);
    let sin_first = Cas::SIN.call(&magnitude);
    let sin_first = if negative { -sin_first } else { sin_first };
    let cos_first = Cas::COS.call(&magnitude);
    if rest.is_empty() {
        return (sin_first, cos_first);
    }
    let (sin_rest, cos_rest) = sin_cos_of_sum(rest);
    (&sin_first * &cos_rest + &cos_first * &sin_rest, &cos_first * &cos_rest - &sin_first * &sin_rest)
}

/// A term as `(|term|, negative)`: its numeric coefficient's sign taken out.
fn sign_split(term: &Atom) -> (Atom, bool) {
    let negative = match term.as_view() {
        AtomView::Num(_) => is_negative_number(term.as_view()),
        AtomView::Mul(product) => product.iter().any(is_negative_number),
        _ => false,
    };
    if negative {
        (-term, true)
    } else {
        (term.clone(), false)
    }
}

fn is_negative_number(view: AtomView<'_>) -> bool {
    rational(view).is_some_and(|value| value.is_negative())
}

/// A number's exact value.
fn rational(view: AtomView<'_>) -> Option<lagrange_syntax::Rational> {
    match view {
        AtomView::Num(_) => match crate::cas::from_atom(&view.to_owned()) {
            Ok(lagrange_syntax::Expr::Number(value)) => Some(value),
            _ => None,
        },
        _ => None,
    }
}

/// `atom`, expanded, with pairs of terms `c·cos a·cos b ± c·sin a·sin b` and
/// `c·sin a·cos b ± c·cos a·sin b` written as one cosine or sine of `a ∓ b` or `a ± b`, then
/// terms that differ only in their parameters collected. Equal to `atom` (expanding the result
/// through [`expand_angles`] gives back its expansion).
pub(crate) fn combine_angles(atom: &Atom, is_parameter: &dyn Fn(Cas) -> bool) -> Atom {
    let terms = combine_pairs(terms_of(atom));
    collect_parameters(terms, is_parameter)
}

/// Factors as bases with exponents.
type Factors = Vec<(Atom, Atom)>;

/// A term as its numeric coefficient and its other factors.
struct Term {
    coefficient: Atom,
    factors: Factors,
}

impl Term {
    fn of(atom: &Atom) -> Term {
        let mut coefficient = Atom::num(1);
        let mut factors = Vec::new();
        let mut take = |view: AtomView<'_>| match view {
            AtomView::Num(_) => coefficient = &coefficient * view.to_owned(),
            AtomView::Pow(power) => {
                let (base, exponent) = power.get_base_exp();
                factors.push((base.to_owned(), exponent.to_owned()));
            }
            other => factors.push((other.to_owned(), Atom::num(1))),
        };
        match atom.as_view() {
            AtomView::Mul(product) => product.iter().for_each(&mut take),
            other => take(other),
        }
        Term { coefficient, factors }
    }

    fn atom(&self) -> Atom {
        let factors: Vec<Atom> = self.factors.iter().map(|(base, exponent)| base.pow(exponent.clone())).collect();
        &self.coefficient * Atom::mul_many(factors.iter())
    }

    /// The factor at `index` as `(is_sine, argument)` when it is a sine or cosine to the first power.
    fn trig(&self, index: usize) -> Option<(bool, Atom)> {
        let (base, exponent) = &self.factors[index];
        if exponent != &Atom::num(1) {
            return None;
        }
        let AtomView::Fun(function) = base.as_view() else { return None };
        let symbol = function.get_symbol();
        if function.get_nargs() != 1 || (symbol != Cas::SIN && symbol != Cas::COS) {
            return None;
        }
        Some((symbol == Cas::SIN, function.get(0).to_owned()))
    }
}

/// The key of a pair of trigonometric factors in a term: the rest of the term (without its
/// coefficient), the two arguments in order, and whether the pair is of the cosine family
/// (cos·cos, sin·sin) or the sine family (sin·cos, cos·sin).
type PairKey = (Atom, Atom, Atom, bool);

fn combine_pairs(atoms: Vec<Atom>) -> Vec<Atom> {
    let terms: Vec<Term> = atoms.iter().map(Term::of).collect();
    // For each term, its pairs: key, and which member of the family it is (cos·cos or sin·cos
    // is the first, the other product the second).
    let mut by_key: BTreeMap<PairKey, Vec<(usize, bool)>> = BTreeMap::new();
    for (index, term) in terms.iter().enumerate() {
        let trig: Vec<(usize, bool, Atom)> = (0..term.factors.len())
            .filter_map(|at| term.trig(at).map(|(sine, argument)| (at, sine, argument)))
            .collect();
        for (i, (at_i, sine_i, argument_i)) in trig.iter().enumerate() {
            for (at_j, sine_j, argument_j) in &trig[i + 1..] {
                if argument_i == argument_j {
                    continue;
                }
                // Order the arguments, keeping each one's function.
                let ((sine_a, a), (sine_b, b)) = if argument_i < argument_j {
                    ((*sine_i, argument_i), (*sine_j, argument_j))
                } else {
                    ((*sine_j, argument_j), (*sine_i, argument_i))
                };
                let rest: Vec<Atom> = term
                    .factors
                    .iter()
                    .enumerate()
                    .filter(|(at, _)| at != at_i && at != at_j)
                    .map(|(_, (base, exponent))| base.pow(exponent.clone()))
                    .collect();
                let rest = Atom::mul_many(rest.iter());
                let cosine_family = sine_a == sine_b;
                // First member: cos a cos b, or sin a cos b.
                let first = if cosine_family { !sine_a } else { sine_a };
                by_key.entry((rest, a.clone(), b.clone(), cosine_family)).or_default().push((index, first));
            }
        }
    }
    let mut used = vec![false; terms.len()];
    let mut combined = Vec::new();
    for ((rest, a, b, cosine_family), members) in &by_key {
        for (position, &(first_index, is_first)) in members.iter().enumerate() {
            if used[first_index] || !is_first {
                continue;
            }
            let partner = members[position + 1..]
                .iter()
                .chain(&members[..position])
                .find(|&&(index, first)| !first && !used[index] && index != first_index);
            let Some(&(second_index, _)) = partner else { continue };
            let (alpha, beta) = (&terms[first_index].coefficient, &terms[second_index].coefficient);
            let (difference, sum) = ((a - b).expand(), (a + b).expand());
            // cos(−x) = cos x and sin(−x) = −sin x: the argument's sign taken out.
            let cosine = |argument: &Atom| Cas::COS.call(&sign_split(argument).0);
            let sine = |argument: &Atom| match sign_split(argument) {
                (magnitude, true) => -Cas::SIN.call(&magnitude),
                (magnitude, false) => Cas::SIN.call(&magnitude),
            };
            let value = match (*cosine_family, alpha == beta, alpha == &-beta) {
                // cos a cos b + sin a sin b = cos(a − b); with a minus, cos(a + b).
                (true, true, _) => cosine(&difference),
                (true, _, true) => cosine(&sum),
                // sin a cos b + cos a sin b = sin(a + b); with a minus, sin(a − b).
                (false, true, _) => sine(&sum),
                (false, _, true) => sine(&difference),
                _ => continue,
            };
            used[first_index] = true;
            used[second_index] = true;
            combined.push(alpha * rest * value);
        }
    }
    combined.extend(atoms.into_iter().zip(&used).filter(|(_, &used)| !used).map(|(atom, _)| atom));
    combined
}

/// Terms that differ only in their parameter factors, collected: `Σ pᵢ x = (Σ pᵢ) x`, with the
/// factors common to every `pᵢ` taken out of the sum.
fn collect_parameters(atoms: Vec<Atom>, is_parameter: &dyn Fn(Cas) -> bool) -> Atom {
    let constant = |base: &Atom| -> bool {
        match base.as_view() {
            AtomView::Var(variable) => is_parameter(variable.get_symbol()),
            _ => false,
        }
    };
    // The rest of each term (what is not a parameter) → its parameter parts.
    let mut groups: BTreeMap<Atom, Vec<Term>> = BTreeMap::new();
    let mut order: Vec<Atom> = Vec::new();
    for atom in &atoms {
        let term = Term::of(atom);
        let (parameters, rest): (Factors, Factors) = term
            .factors
            .into_iter()
            .partition(|(base, exponent)| constant(base) && matches!(exponent.as_view(), AtomView::Num(_)));
        let rest = Term { coefficient: Atom::num(1), factors: rest }.atom();
        if !groups.contains_key(&rest) {
            order.push(rest.clone());
        }
        groups.entry(rest).or_default().push(Term { coefficient: term.coefficient, factors: parameters });
    }
    let mut result = Vec::with_capacity(order.len());
    for rest in order {
        let Some(parts) = groups.remove(&rest) else { continue };
        if parts.len() == 1 {
            result.push(parts[0].atom() * rest);
            continue;
        }
        // Factors common to every part, at their least exponent (numeric exponents only).
        let mut common: Vec<(Atom, Atom)> = Vec::new();
        for (base, _) in &parts[0].factors {
            let least = parts
                .iter()
                .map(|part| part.factors.iter().find(|(other, _)| other == base).map(|(_, exponent)| exponent.clone()))
                .collect::<Option<Vec<Atom>>>();
            let Some(exponents) = least else { continue };
            let values: Option<Vec<lagrange_syntax::Rational>> =
                exponents.iter().map(|exponent| rational(exponent.as_view())).collect();
            let Some(values) = values else { continue };
            let Some(least) = values.iter().min_by(|a, b| a.cmp_value(b)) else {
                continue;
            };
            if let Some(fraction @ (1.., _)) = least.to_fraction() {
                common.push((base.clone(), Atom::num(fraction)));
            }
        }
        // A sum of negative parts reads better with its sign outside: −(m₁ + m₂).
        let negative = parts.iter().all(|part| is_negative_number(part.coefficient.as_view()));
        // And the numbers' greatest common divisor: 3 (k₂ − k₁), not (−3 k₁ + 3 k₂).
        let coefficients: Option<Vec<lagrange_syntax::Rational>> =
            parts.iter().map(|part| rational(part.coefficient.as_view())).collect();
        let (numerator, denominator) = coefficients.map_or((1, 1), |values| common_divisor(&values));
        let sign = if negative { -1 } else { 1 };
        let common_factor =
            Term { coefficient: Atom::num((sign * numerator, denominator)), factors: common.clone() }.atom();
        let sum = Atom::add_many(parts.iter().map(|part| part.atom() / &common_factor).collect::<Vec<_>>().iter());
        result.push(common_factor * sum * rest);
    }
    Atom::add_many(result.iter())
}

/// The greatest common divisor of rationals, `gcd(numerators) / lcm(denominators)`, as a
/// numerator and a denominator (1 when they, or the values, do not fit in `i128`).
fn common_divisor(values: &[lagrange_syntax::Rational]) -> (i128, i128) {
    fn gcd(a: i128, b: i128) -> Option<i128> {
        let (mut a, mut b) = (a.unsigned_abs(), b.unsigned_abs());
        while b != 0 {
            (a, b) = (b, a % b);
        }
        i128::try_from(a).ok()
    }
    let mut numerator = 0i128;
    let mut denominator = 1i128;
    for value in values {
        let Some((top, bottom)) = value.to_fraction() else { return (1, 1) };
        let Some(lcm) = gcd(numerator, top).zip(gcd(denominator, bottom)).and_then(|(common, divisor)| {
            numerator = common;
            (denominator / divisor).checked_mul(bottom)
        }) else {
            return (1, 1);
        };
        denominator = lcm;
    }
    if numerator == 0 {
        (1, 1)
    } else {
        (numerator, denominator)
    }
}
