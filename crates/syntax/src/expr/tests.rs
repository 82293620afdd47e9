//! Unit tests of the expressions' own measures and their evaluation at sample points.

use super::{
    parameter_samples, state_samples, Expr, Function, Rational, Sample, Symbol, MAX_LITERAL_DIGITS, SAMPLE_TIMES,
};
use num_bigint::BigInt;

fn x() -> Expr {
    Expr::symbol(Symbol::Coordinate(0))
}

fn p(index: usize) -> Expr {
    Expr::symbol(Symbol::Parameter(index))
}

#[test]
fn operations_count_each_occurrence_and_a_minus_one_is_free() {
    assert_eq!(x().operations(), 0);
    assert_eq!(Expr::integer(3).operations(), 0);
    // a − b c: the product's −1 makes the sum subtract, so one multiplication and one
    // subtraction.
    let difference = Expr::Add(vec![p(0), Expr::Mul(vec![Expr::integer(-1), p(1), p(2)])]);
    assert_eq!(difference.operations(), 2);
    // Another number is a factor like any other.
    assert_eq!(Expr::Mul(vec![Expr::integer(2), p(1)]).operations(), 1);
    // sin(x)² + sin(x)²: nothing is shared in a tree.
    let square = Expr::Pow(Box::new(x().call(Function::Sin)), Box::new(Expr::integer(2)));
    assert_eq!(Expr::Add(vec![square.clone(), square]).operations(), 5);
    let half = Expr::Number(Rational::new(1, 2).unwrap());
    assert_eq!(Expr::Pow(Box::new(p(0)), Box::new(half)).operations(), 1);
}

#[test]
fn a_sample_binds_every_symbol_it_has_and_nothing_else() {
    let parameters = [2.0, 3.0];
    // The unknown e0 = p0 p1 is evaluated in the same parameters.
    let solutions = [p(0) * p(1)];
    let sample = Sample {
        parameters: &parameters,
        solutions: &solutions,
        time: 0.5,
        coordinates: &[0.25],
        rates: &[],
        inputs: &[],
    };
    let expr = Expr::sum([Expr::symbol(Symbol::Unknown(0)), x(), Expr::symbol(Symbol::Time), Expr::symbol(Symbol::Pi)]);
    assert_eq!(expr.evaluate_at(&sample), 6.0 + 0.25 + 0.5 + std::f64::consts::PI);
    // What the sample does not bind is NaN, never a number a check could pass on.
    for unbound in [
        Expr::symbol(Symbol::Rate(0)),
        Expr::symbol(Symbol::Parameter(2)),
        Expr::symbol(Symbol::Unknown(1)),
        Expr::symbol(Symbol::Definition(0)),
    ] {
        assert!(unbound.evaluate_at(&sample).is_nan());
    }
}

#[test]
fn sample_points_are_deterministic_and_in_their_ranges() {
    let samples = parameter_samples(5);
    assert_eq!(samples, parameter_samples(5));
    assert_eq!(samples.len(), 3);
    assert!(samples.iter().flatten().all(|value| (0.5..2.0).contains(value)));
    assert!(samples.iter().all(|sample| sample.len() == 5));
    let states = state_samples(7, 17);
    assert_eq!(states, state_samples(7, 17));
    assert_ne!(states, state_samples(7, 91));
    assert!(states.iter().all(|value| (-1.0..1.0).contains(value)));
    assert!(SAMPLE_TIMES.iter().any(|&time| time != 0.0));
}

/// Literals beyond the reader's bounds (an exponent at the ends of `i32`, more than
/// [`MAX_LITERAL_DIGITS`] digits) are refused (`None`), never a panic or a hang; everything
/// else is exact, however large: `i128::MIN / -1` is 2^127.
#[test]
fn extreme_literals_are_refused_and_fractions_never_overflow() {
    let long_mantissa = "7".repeat(MAX_LITERAL_DIGITS + 1);
    for text in ["1e-2147483648", "0.5e-2147483648", "1e2147483647", "1.5e2147483647", "1e99999999999", &long_mantissa]
    {
        assert_eq!(Rational::parse_decimal(text), None, "{text}");
    }
    assert_eq!(Rational::parse_decimal("2.5e-3"), Rational::new(1, 400));
    let two_to_127 = BigInt::from(1u8) << 127u32;
    let minimum = Rational::integer(i128::MIN);
    assert_eq!(Rational::new(i128::MIN, -1), Rational::from_integers(two_to_127.clone(), BigInt::from(1)));
    assert_eq!(Rational::new(i128::MIN, i128::MIN), Some(Rational::ONE));
    assert_eq!(Rational::new(3, i128::MIN).map(|value| value.denominator()), Some(two_to_127.clone()));
    assert_eq!(Rational::new(-4, -6), Rational::new(2, 3));
    assert_eq!(minimum.neg().numerator(), two_to_127);
    assert_eq!(minimum.abs(), minimum.neg());
    assert_eq!(minimum.checked_div(&Rational::integer(-1)), Some(minimum.neg()));
    assert_eq!(minimum.mul(&Rational::integer(-1)), minimum.neg());
    // Back inside `i128`, a number is stored inline again: equal values, equal representations.
    assert_eq!(minimum.neg().add(&Rational::integer(-1)).to_integer(), Some(i128::MAX));
    assert_eq!(minimum.neg().neg(), minimum);
    assert_eq!(minimum.checked_div(&Rational::ZERO), None);
    // Values ordered as numbers, also where the cross products overflow.
    let (small, large) = (Rational::new(1, i128::MAX).unwrap(), Rational::integer(i128::MAX));
    assert_eq!(small.cmp_value(&large), std::cmp::Ordering::Less);
    assert_eq!(large.cmp_value(&minimum.neg()), std::cmp::Ordering::Less);
    assert_eq!(Rational::new(-1, 2).unwrap().cmp_value(&Rational::new(1, 3).unwrap()), std::cmp::Ordering::Less);
}

/// Physical constants in SI units are exact (they were refused as "too large" when the IR's
/// rationals were 128-bit): the electron's mass (CODATA 2018) is 91093837015 / 10^41, its
/// square and its quotients exact, and its `f64` the one Rust's parser gives.
#[test]
fn physical_constants_in_si_units_are_exact() {
    let electron = Rational::parse_decimal("9.1093837015e-31").expect("read");
    assert_eq!(
        Some(&electron),
        Rational::from_integers(BigInt::from(91_093_837_015u64), BigInt::from(10).pow(41)).as_ref()
    );
    assert_eq!(electron.denominator(), BigInt::from(2) * BigInt::from(10).pow(40), "in lowest terms");
    assert_eq!(electron.to_f64(), 9.1093837015e-31);
    let planck = Rational::parse_decimal("6.62607015e-34").expect("read");
    let squared = electron.mul(&electron);
    assert!(squared.bits() > 256, "m_e² has a denominator of 10^82");
    assert_eq!(squared.checked_div(&electron), Some(electron.clone()));
    assert_eq!(squared.mul(&planck).checked_div(&planck.mul(&electron)), Some(electron.clone()));
    // 91093837015² = 8298087142115384110225 (Python's integers), so m_e² = 8.298…225e-61 exactly,
    // which a product of `f64`s misses by an ulp.
    assert_eq!(squared.to_f64(), "8.298087142115384110225e-61".parse::<f64>().unwrap());
    let avogadro = Rational::parse_decimal("6.02214076e23").expect("read");
    assert_eq!(avogadro.to_integer(), Some(602_214_076_000_000_000_000_000));
    let digits = "123456789012345678901234567890123456789012345";
    let long = Rational::parse_decimal(digits).expect("read");
    assert_eq!(long.to_string(), digits);
    assert_eq!(Rational::parse_decimal(&format!("0.{}1", "0".repeat(60))).map(|value| value.to_f64()), Some(1e-61));
    // A third, three times, is one; through the inline and the large forms alike.
    let third = Rational::new(1, 3).unwrap();
    assert_eq!(third.add(&third).add(&third), Rational::ONE);
    let tiny_third = third.mul(&electron);
    assert_eq!(tiny_third.add(&tiny_third).add(&tiny_third), electron);
    assert_eq!(format!("{:?}", Rational::new(-1, 2).unwrap()), "Rational { numerator: -1, denominator: 2 }");
}

/// The literal reader over many mantissas and exponents, from a fixed-seed generator: it never
/// panics, and a literal it reads is the number `f64` parses.
#[test]
fn the_literal_reader_is_total_and_exact() {
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move || {
        // xorshift64*
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        state.wrapping_mul(0x2545_f491_4f6c_dd1d)
    };
    let exponents = [i32::MIN, i32::MIN + 1, -400, -39, -1, 0, 1, 38, 39, 400, i32::MAX - 1, i32::MAX];
    for case in 0..20_000 {
        let digits = (next() % 48) as usize;
        let mantissa: String = (0..digits.max(1)).map(|_| char::from(b'0' + (next() % 10) as u8)).collect();
        let point = (next() % (mantissa.len() as u64 + 1)) as usize;
        let exponent = if case % 3 == 0 {
            exponents[(next() % exponents.len() as u64) as usize]
        } else {
            (next() % 90) as i32 - 45
        };
        let text = format!("{}.{}e{exponent}", &mantissa[..point], &mantissa[point..]);
        let text = text.trim_start_matches('.').to_string();
        let Some(value) = Rational::parse_decimal(&text) else { continue };
        let expected: f64 = text.parse().unwrap();
        // Both round correctly, so they agree exactly (0 below f64's range, ∞ above).
        assert_eq!(value.to_f64(), expected, "{text}");
    }
}
