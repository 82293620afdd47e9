//! Unit tests of the atom-level algebra: determinants, polynomial coefficients and the
//! angle-sum rewriting.

use super::algebra::{determinant, polynomial_coefficients};
use super::trig::{combine_angles, expand_angles};
use super::{Atom, AtomCore};
use symbolica::atom::Symbol as Cas;

#[test]
fn determinant_has_the_right_sign_at_every_size() {
    crate::hold_symbolica_lock();
    // diag(2, 3, 5, 7) with one off-diagonal pair: closed forms 2, 6, 2·(15 − 1), 2·(15 − 1)·7.
    let entry = |i: usize, j: usize| -> Atom {
        match (i, j) {
            (i, j) if i == j => Atom::num([2, 3, 5, 7][i]),
            (1, 2) | (2, 1) => Atom::num(1),
            _ => Atom::num(0),
        }
    };
    for (size, expected) in [(1, 2), (2, 6), (3, 28), (4, 196)] {
        let matrix: Vec<Vec<Atom>> = (0..size).map(|i| (0..size).map(|j| entry(i, j)).collect()).collect();
        assert_eq!(determinant(&matrix).unwrap().expand(), Atom::num(expected), "size {size}");
    }
    // An antidiagonal 3×3 of ones has determinant −1.
    let antidiagonal: Vec<Vec<Atom>> =
        (0..3).map(|i| (0..3).map(|j| Atom::num(if i + j == 2 { 1 } else { 0 })).collect()).collect();
    assert_eq!(determinant(&antidiagonal).unwrap().expand(), Atom::num(-1));
}

/// The angle-sum identities, both ways: combined products read as sines and cosines of sums
/// and differences, parameters are collected, and expanding the result again (through
/// `expand_angles`) gives back exactly the expansion it came from, on pseudo-random sums too.
#[test]
fn angles_combine_and_expand_back_exactly() {
    crate::hold_symbolica_lock();
    let variable = |name: &str| Atom::var(symbolica::symbol!(name));
    let (a, b, c) = (variable("trig_a"), variable("trig_b"), variable("trig_c"));
    let (m1, m2, l) = (variable("trig_m1"), variable("trig_m2"), variable("trig_l"));
    let parameters = [m1.clone(), m2.clone(), l.clone()];
    let is_parameter = |symbol: Cas| parameters.iter().any(|parameter| parameter == &Atom::var(symbol));
    let (sin, cos) = (|x: &Atom| Cas::SIN.call(x), |x: &Atom| Cas::COS.call(x));
    let same = |left: &Atom, right: &Atom| (expand_angles(left) - expand_angles(right)).expand().is_zero();
    // The four identities, each with a common factor.
    let cases = [
        (&cos(&a) * &cos(&b) + &sin(&a) * &sin(&b), cos(&(&a - &b))),
        (&cos(&a) * &cos(&b) - &sin(&a) * &sin(&b), cos(&(&a + &b))),
        (&sin(&a) * &cos(&b) + &cos(&a) * &sin(&b), sin(&(&a + &b))),
        (&sin(&a) * &cos(&b) - &cos(&a) * &sin(&b), sin(&(&a - &b))),
    ];
    for (products, expected) in cases {
        let input = (&m2 * &l * &products).expand();
        let combined = combine_angles(&input, &is_parameter);
        assert!((&combined - &m2 * &l * &expected).expand().is_zero(), "{products} gave {combined}");
    }
    // Parameters collected, a common factor taken out, the sign outside.
    let input = (-&m1 * &l * &l * sin(&c) - &m2 * &l * &l * sin(&c)).expand();
    let combined = combine_angles(&input, &is_parameter);
    let expected = -(&m1 + &m2) * &l * &l * sin(&c);
    assert!(combined == expected || (&combined - &expected).expand().is_zero() && combined.nterms() == 1, "{combined}");
    // The numbers' common divisor comes out too: −3 m₁ c + 3 m₂ c = 3 (m₂ − m₁) c.
    let input = (Atom::num(-3) * &m1 * sin(&c) + Atom::num(3) * &m2 * sin(&c)).expand();
    let combined = combine_angles(&input, &is_parameter);
    assert_eq!(combined, Atom::num(3) * (&m2 - &m1) * sin(&c), "{combined}");
    // Pseudo-random sums of products of sines and cosines of three angles and their sums:
    // combining never changes the value.
    let angles = [a.clone(), b.clone(), c.clone(), &a - &c];
    let mut state = 7u64;
    let mut next = |below: u64| {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 33) % below
    };
    for _ in 0..40 {
        let mut sum = Atom::num(0);
        for _ in 0..(1 + next(6)) {
            let mut term = Atom::num(next(5) as i64 - 2) * &parameters[next(3) as usize];
            for _ in 0..(1 + next(3)) {
                let angle = &angles[next(4) as usize];
                term *= if next(2) == 0 { sin(angle) } else { cos(angle) };
            }
            sum += term;
        }
        let expanded = expand_angles(&sum).expand();
        let combined = combine_angles(&expanded, &is_parameter);
        assert!(same(&combined, &expanded), "{expanded} gave {combined}");
    }
}

/// Bareiss elimination against the Leibniz formula (a sum over all n! permutations, no
/// division), on pseudo-random 5×5 matrices of small polynomials in three symbols with zeros
/// placed so that pivots must be exchanged: the symbolic determinant evaluated at integer
/// points equals the Leibniz sum of the evaluated entries.
#[test]
fn fraction_free_elimination_agrees_with_the_permutation_expansion() {
    crate::hold_symbolica_lock();
    let names = ["det_x", "det_y", "det_z"];
    let symbols: Vec<Atom> = names.iter().map(|name| Atom::var(super::variable(name))).collect();
    let mut state = 11u64;
    let mut next = |below: u64| {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 33) % below
    };
    for case in 0..12 {
        let size = 5;
        let matrix: Vec<Vec<Atom>> = (0..size)
            .map(|i| {
                (0..size)
                    .map(|j| {
                        // The leading diagonal entries vanish often, forcing row exchanges.
                        if (i == j && i < 2 && case % 2 == 0) || next(4) == 0 {
                            return Atom::num(0);
                        }
                        let mut entry = Atom::num(next(7) as i64 - 3);
                        for symbol in &symbols {
                            entry = entry * symbol + Atom::num(next(5) as i64 - 2);
                        }
                        entry
                    })
                    .collect()
            })
            .collect();
        let symbolic = determinant(&matrix).unwrap();
        for _ in 0..3 {
            let point: Vec<i64> = (0..3).map(|_| next(9) as i64 - 4).collect();
            let at = |atom: &Atom| -> i128 {
                let mut value = atom.clone();
                for (symbol, coordinate) in symbols.iter().zip(&point) {
                    value = value.replace(symbol.clone()).with(Atom::num(*coordinate));
                }
                let value = value.expand();
                let text = value.to_string();
                text.parse().unwrap_or_else(|_| panic!("not an integer: {text}"))
            };
            let numeric: Vec<Vec<i128>> = matrix.iter().map(|row| row.iter().map(at).collect()).collect();
            assert_eq!(at(&symbolic), leibniz(&numeric), "case {case} at {point:?}");
        }
    }
}

/// `det A = Σ_σ sgn(σ) Π_i a_iσ(i)`, over the permutations in Heap's order.
fn leibniz(matrix: &[Vec<i128>]) -> i128 {
    fn permutations(prefix: &mut Vec<usize>, left: &mut Vec<usize>, sign: i128, matrix: &[Vec<i128>]) -> i128 {
        if left.is_empty() {
            return sign * prefix.iter().enumerate().map(|(row, &column)| matrix[row][column]).product::<i128>();
        }
        let mut total = 0;
        for position in 0..left.len() {
            let column = left.remove(position);
            prefix.push(column);
            // Taking the element at `position` of the remaining ones moves it past `position` others.
            let parity = if position % 2 == 0 { sign } else { -sign };
            total += permutations(prefix, left, parity, matrix);
            prefix.pop();
            left.insert(position, column);
        }
        total
    }
    permutations(&mut Vec::new(), &mut (0..matrix.len()).collect(), 1, matrix)
}

/// The characteristic polynomial of a 12×12 tridiagonal pencil, `det(x I + T)` with
/// `T = tridiag(−1, 2, −1)` (a chain of 12 equal springs and masses, both ends fixed), equals
/// the continuant `p_k = (x + 2) p_(k−1) − p_(k−2)`, `p_0 = 1`, `p_1 = x + 2` (expanding the
/// determinant along its last row); its coefficients are read off exactly.
#[test]
fn a_twelve_by_twelve_characteristic_polynomial_is_the_continuant() {
    crate::hold_symbolica_lock();
    let x_symbol = super::variable("det_lambda");
    let x = Atom::var(x_symbol);
    let size: usize = 12;
    let matrix: Vec<Vec<Atom>> = (0..size)
        .map(|i| {
            (0..size)
                .map(|j| match i.abs_diff(j) {
                    0 => &x + Atom::num(2),
                    1 => Atom::num(-1),
                    _ => Atom::num(0),
                })
                .collect()
        })
        .collect();
    let coefficients = polynomial_coefficients(&determinant(&matrix).unwrap(), x_symbol, size).unwrap();
    // The continuant's coefficients, as integer lists in ascending powers of x.
    let mut previous: Vec<i64> = vec![1];
    let mut current: Vec<i64> = vec![2, 1];
    for _ in 2..=size {
        let mut next = vec![0; current.len() + 1];
        for (power, coefficient) in current.iter().enumerate() {
            next[power] += 2 * coefficient;
            next[power + 1] += coefficient;
        }
        for (power, coefficient) in previous.iter().enumerate() {
            next[power] -= coefficient;
        }
        previous = std::mem::replace(&mut current, next);
    }
    let expected: Vec<Atom> = current.iter().map(|&coefficient| Atom::num(coefficient)).collect();
    assert_eq!(coefficients, expected);
    // det T = n + 1 for this T, the constant term.
    assert_eq!(current[0], size as i64 + 1);
}

/// `readable` finds the textbook `m sin²x` in `m − m cos²x`, and leaves alone an entry whose
/// expansion is long even when it has few terms as written: its normal forms of such entries
/// (Robe & Kane's forcing, 14 terms expanding to 4,696) took seconds each. The bound is on
/// display only; the derivation's own Pythagorean normal forms come before it.
#[test]
fn readable_rewrites_short_entries_and_leaves_long_expansions_alone() {
    use lagrange_syntax::{Expr, Function, Symbol};
    crate::hold_symbolica_lock();
    let parameter = |index: usize| Expr::Symbol(Symbol::Parameter(index));
    let angle = Expr::Symbol(Symbol::Coordinate(0));
    let squared = |function: Function| angle.clone().call(function).powi(2);
    let minus = |expr: Expr| Expr::product([Expr::integer(-1), expr]);
    let atom = |expr: &Expr| super::to_atom(expr).unwrap();
    let short = Expr::sum([parameter(0), minus(Expr::product([parameter(0), squared(Function::Cos)]))]);
    let readable = super::algebra::readable(&atom(&short));
    assert!(
        (&readable - atom(&Expr::product([parameter(0), squared(Function::Sin)]))).expand().is_zero()
            && readable.nterms() == 1,
        "{readable}"
    );
    // (p1 + … + p6)⁴ (1 − cos²x − sin²x) + m is m, but its expansion has 3 · 126 terms.
    let pythagorean = Expr::sum([Expr::integer(1), minus(squared(Function::Cos)), minus(squared(Function::Sin))]);
    let long = Expr::sum([Expr::product([Expr::sum((1..=6).map(parameter)).powi(4), pythagorean]), parameter(0)]);
    assert!(atom(&long).expand().nterms() > 200);
    assert_eq!(super::algebra::readable(&atom(&long)), atom(&long));
}

/// The canonical order of operands: a sum reads numbers last (`Expr::sum` folds them there),
/// positive terms before negative ones, and runs of digits compare as numbers (`p2` before
/// `p10`, a name before its numbered longer form, a letter before a digit). The order is that
/// of every generated file's sums and products.
#[test]
fn canonical_order_is_natural_with_positive_terms_first() {
    use lagrange_syntax::{Expr, Symbol};
    let parameter = |index: usize| Expr::Symbol(Symbol::Parameter(index));
    let sum = Expr::Add(vec![
        parameter(10),
        Expr::Mul(vec![Expr::integer(-2), parameter(3)]),
        parameter(2),
        Expr::integer(3),
        parameter(1),
        Expr::Mul(vec![parameter(12), parameter(2)]),
    ]);
    assert_eq!(super::canonical(sum).to_string(), "p1 + p2 + p2*p12 + p10 - 2*p3 + 3");
    let order = |a: &str, b: &str| super::natural_chunks(a).cmp(super::natural_chunks(b));
    assert_eq!(order("m2", "m10"), std::cmp::Ordering::Less);
    assert_eq!(order("m9", "m10"), std::cmp::Ordering::Less, "by the count of significant digits first");
    assert_eq!(order("m012", "m12"), std::cmp::Ordering::Less, "equal values: digit by digit");
    assert_eq!(order("a", "a1"), std::cmp::Ordering::Less);
    assert_eq!(order("qx", "q0"), std::cmp::Ordering::Less);
    assert_eq!(order("s7 + s8", "s7 + s8"), std::cmp::Ordering::Equal);
}

/// The canonical order decided from printed forms' starts agrees with the order of the whole
/// forms wherever it decides: every pair of strings over `a`, `0`, `1` up to four characters,
/// cut anywhere (a start that goes on may end inside a run of digits, which then decides
/// nothing), and not cut.
#[test]
fn order_from_printed_starts_agrees_with_whole_forms() {
    let mut strings = vec![String::new()];
    for length in 1..=4 {
        let shorter: Vec<String> = strings.iter().filter(|text| text.len() == length - 1).cloned().collect();
        strings.extend(shorter.iter().flat_map(|text| ['a', '0', '1'].map(|next| format!("{text}{next}"))));
    }
    let starts = |text: &str| -> Vec<(String, bool)> {
        (0..=text.len()).map(|end| (text[..end].to_string(), true)).chain([(text.to_string(), false)]).collect()
    };
    let (mut decided, mut undecided) = (0, 0);
    for a in &strings {
        for b in &strings {
            let whole = super::natural_chunks(a).cmp(super::natural_chunks(b));
            for (a_start, a_cut) in starts(a) {
                for (b_start, b_cut) in starts(b) {
                    match super::natural_order_of_starts((&a_start, a_cut), (&b_start, b_cut)) {
                        Some(order) => {
                            assert_eq!(
                                order, whole,
                                "{a_start:?} ({a_cut}) of {a:?} against {b_start:?} ({b_cut}) of {b:?}"
                            );
                            decided += 1;
                        }
                        None => undecided += 1,
                    }
                }
            }
            // Whole forms always decide.
            assert_eq!(super::natural_order_of_starts((a, false), (b, false)), Some(whole));
        }
    }
    assert!(decided > 0 && undecided > 0);
    // A complete chunk decides; a run of digits at a cut decides nothing (`m1…` may be `m12`).
    let order = |a: (&str, bool), b: (&str, bool)| super::natural_order_of_starts(a, b);
    assert_eq!(order(("m1*x", true), ("m2*", true)), Some(std::cmp::Ordering::Less));
    assert_eq!(order(("m1", true), ("m2*x", false)), None);
    assert_eq!(order(("m1", false), ("m1*", true)), Some(std::cmp::Ordering::Less), "a whole form before what goes on");
}

/// `partials` is Symbolica's own derivative, atom for atom (so the derivation over the
/// definitions gives the same bytes with it), on pseudo-random sums of products, powers and
/// functions in which most terms lack most variables, and on atoms that are not sums.
#[test]
fn partials_are_the_derivatives_atom_for_atom() {
    crate::hold_symbolica_lock();
    let variables: Vec<super::Variable> = ["part_x", "part_y", "part_z", "part_w"].map(super::variable).to_vec();
    let atoms: Vec<Atom> = variables.iter().map(|variable| Atom::var(*variable)).collect();
    let mut state = 7u64;
    let mut next = |below: u64| {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 33) % below
    };
    for case in 0..40 {
        let factor = |next: &mut dyn FnMut(u64) -> u64| -> Atom {
            let base = atoms[next(4) as usize].clone();
            match next(5) {
                0 => Cas::SIN.call(&base),
                1 => Cas::COS.call(&base),
                2 => base.pow(Atom::num(next(3) as i64 + 2)),
                3 => (base + &atoms[next(4) as usize]).pow(Atom::num(-1)),
                _ => base,
            }
        };
        let terms: Vec<Atom> = (0..next(12) + 1)
            .map(|_| {
                let mut term = Atom::num(next(9) as i64 - 4);
                for _ in 0..next(3) + 1 {
                    term *= factor(&mut next);
                }
                term
            })
            .collect();
        let sum = Atom::add_many(terms.iter());
        let atom = if case % 5 == 0 { Cas::SIN.call(&sum) * &atoms[0] } else { sum };
        let found = super::partials(&atom, &variables);
        for (variable, partial) in variables.iter().zip(&found) {
            assert_eq!(partial, &atom.derivative(*variable), "case {case}: ∂({atom})/∂{variable}");
        }
    }
    assert!(super::partials(&Atom::num(3), &variables).iter().all(Atom::is_zero));
}
