//! Periodic coefficients: the Mathieu equation's stability boundaries by Floquet analysis of
//! the generated periodic linearisation, against Abramowitz & Stegun's table and an independent
//! evaluation of the characteristic values; the periodic forced response against a closed form.

use lagrange_models::Mathieu;
use lagrange_runtime::nalgebra::{DMatrix, SMatrix, SVector};
use lagrange_runtime::{
    bisect, floquet, floquet_of, floquet_tolerances, periodic_response, Error, FloquetStability,
    PeriodicLinearized,
};

/// `tr Φ(π)` of the Mathieu equation at `(a, q)`: the boundaries of period π have trace 2,
/// those of period 2π trace −2.
fn trace(a: f64, q: f64) -> Result<f64, Error> {
    Ok(floquet_of(&Mathieu { a, q }, &floquet_tolerances())?
        .monodromy
        .trace())
}

#[test]
fn mathieu_boundaries_at_q_1_are_abramowitz_and_stegun_table_20_1() {
    // A&S Table 20.1, q = 1: b₁ = −0.110248816, a₁ = 1.859108072, b₂ = 3.917024773.
    let b1 = bisect(|a| Ok(trace(a, 1.0)? + 2.0), -0.3, 0.8, 1e-10).unwrap();
    let a1 = bisect(|a| Ok(trace(a, 1.0)? + 2.0), 0.8, 3.0, 1e-10).unwrap();
    let b2 = bisect(|a| Ok(trace(a, 1.0)? - 2.0), 3.0, 4.2, 1e-10).unwrap();
    assert!((b1 - -0.110248816).abs() < 1e-6, "b1(1) = {b1}");
    assert!((a1 - 1.859108072).abs() < 1e-6, "a1(1) = {a1}");
    assert!((b2 - 3.917024773).abs() < 1e-6, "b2(1) = {b2}");
}

/// The lowest eigenvalue of the truncated Hill matrix of the Mathieu equation: the Fourier
/// series `Σ c_m sin(mz)` or `Σ c_m cos(mz)` over odd or even m turns the equation into the
/// symmetric tridiagonal recurrence `(m² − a) c_m + q (c_{m−2} + c_{m+2}) = 0`, whose first
/// diagonal entry is `1 − q` (b₁, sines), `1 + q` (a₁, cosines) or `4` (b₂, even sines).
fn hill_value(first: f64, even: bool, q: f64) -> f64 {
    let size = 40;
    let order = |k: usize| {
        if even {
            2.0 * (k as f64 + 1.0)
        } else {
            2.0 * k as f64 + 1.0
        }
    };
    let matrix = DMatrix::from_fn(size, size, |i, j| match (i, j) {
        (0, 0) => first,
        (i, j) if i == j => order(i).powi(2),
        (i, j) if i.abs_diff(j) == 1 => q,
        _ => 0.0,
    });
    matrix
        .symmetric_eigenvalues()
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn mathieu_boundaries_match_an_independent_hill_matrix_evaluation() {
    for q in [0.25, 0.5, 2.0, 4.0] {
        let (b1, a1, b2) = (
            hill_value(1.0 - q, false, q),
            hill_value(1.0 + q, false, q),
            hill_value(4.0, true, q),
        );
        // Brackets around each characteristic value that hold no other root of the same trace:
        // b₁ and a₁ are 2q apart; a₂ lies about q²/2 above b₂ for small q.
        let found_b1 = bisect(|a| Ok(trace(a, q)? + 2.0), b1 - 0.2, b1 + 0.2, 1e-10).unwrap();
        let found_a1 = bisect(|a| Ok(trace(a, q)? + 2.0), a1 - 0.2, a1 + 0.2, 1e-10).unwrap();
        let found_b2 = bisect(
            |a| Ok(trace(a, q)? - 2.0),
            b2 - 0.2,
            b2 + (q * q / 8.0).min(0.2),
            1e-10,
        )
        .unwrap();
        for (found, expected, name) in [
            (found_b1, b1, "b1"),
            (found_a1, a1, "a1"),
            (found_b2, b2, "b2"),
        ] {
            assert!(
                (found - expected).abs() < 1e-6,
                "{name}({q}) = {found}, Hill matrix {expected}"
            );
        }
    }
}

#[test]
fn mathieu_verdicts_and_multipliers() {
    // Inside the first tongue (b₁ < a < a₁ at q = 1) the motion grows; between a₁ and b₂ it is
    // bounded, and a conservative system's multipliers stay on the unit circle.
    let unstable = floquet_of(&Mathieu { a: 1.0, q: 1.0 }, &floquet_tolerances()).unwrap();
    assert_eq!(unstable.stability, FloquetStability::Unstable);
    assert!(
        unstable.multipliers[0].re < -1.0,
        "{:?}",
        unstable.multipliers
    );
    let product = unstable.multipliers[0] * unstable.multipliers[1];
    assert!(
        (product.re - 1.0).abs() < 1e-9,
        "det Φ = 1 for a conservative system: {product}"
    );
    let bounded = floquet_of(&Mathieu { a: 3.0, q: 1.0 }, &floquet_tolerances()).unwrap();
    assert_eq!(bounded.stability, FloquetStability::Marginal);
    assert!((bounded.largest_modulus - 1.0).abs() < 1e-9);
    assert!(
        bounded.accuracy_warning().is_none(),
        "{:?}",
        bounded.accuracy_warning()
    );
    // The exponents are ln μ / T.
    let exponent = unstable.exponents[0];
    assert!(
        (exponent.re - unstable.multipliers[0].norm().ln() / std::f64::consts::PI).abs() < 1e-12
    );
    // With q = 0 the monodromy is the rotation by √a π: multipliers exp(±i √a π).
    let free = floquet_of(&Mathieu { a: 2.0, q: 0.0 }, &floquet_tolerances()).unwrap();
    let angle = 2f64.sqrt() * std::f64::consts::PI;
    assert!(
        (free.multipliers[0].arg().abs() - (angle - 2.0 * std::f64::consts::PI).abs()).abs() < 1e-9,
        "{:?}",
        free.multipliers
    );
    assert_eq!(Mathieu { a: 2.0, q: 0.0 }.period(), std::f64::consts::PI);
}

#[test]
fn damping_makes_the_bounded_region_asymptotically_stable() {
    // y'' + 0.2 y' + (3 − 2 cos 2t) y = 0: the damped Mathieu equation in its bounded region.
    let a = |t: f64| -> Result<SMatrix<f64, 2, 2>, Error> {
        Ok(SMatrix::<f64, 2, 2>::new(
            0.0,
            1.0,
            -(3.0 - 2.0 * (2.0 * t).cos()),
            -0.2,
        ))
    };
    let analysis = floquet(&a, 0.0, std::f64::consts::PI, &floquet_tolerances()).unwrap();
    assert_eq!(analysis.stability, FloquetStability::AsymptoticallyStable);
    // Liouville: det Φ(T) = exp(−0.2 π), and |μ₁ μ₂| is that.
    let product = (analysis.multipliers[0] * analysis.multipliers[1]).norm();
    assert!(
        (product - (-0.2 * std::f64::consts::PI).exp()).abs() < 1e-10,
        "{product}"
    );
    assert!(analysis.liouville_error < 1e-10);
}

#[test]
fn periodic_response_of_a_forced_oscillator_is_the_closed_form() {
    // y'' + c y' + 4 y = cos t: the steady response is (4 − 1) cos t + c sin t over 9 + c².
    let c = 0.3;
    let a = |_: f64| -> Result<SMatrix<f64, 2, 2>, Error> {
        Ok(SMatrix::<f64, 2, 2>::new(0.0, 1.0, -4.0, -c))
    };
    let b = |t: f64| -> Result<SVector<f64, 2>, Error> { Ok(SVector::from([0.0, t.cos()])) };
    let times = [0.0, 1.0, 2.5];
    let states = periodic_response(
        &a,
        &b,
        0.0,
        std::f64::consts::TAU,
        &times,
        &floquet_tolerances(),
    )
    .unwrap();
    for (state, t) in states.iter().zip(times) {
        let expected = (3.0 * t.cos() + c * t.sin()) / (9.0 + c * c);
        assert!(
            (state[0] - expected).abs() < 1e-10,
            "t = {t}: {} vs {expected}",
            state[0]
        );
    }
    // At resonance with no damping there is no periodic solution.
    let resonant = |_: f64| -> Result<SMatrix<f64, 2, 2>, Error> {
        Ok(SMatrix::<f64, 2, 2>::new(0.0, 1.0, -1.0, 0.0))
    };
    assert!(periodic_response(
        &resonant,
        &b,
        0.0,
        std::f64::consts::TAU,
        &times,
        &floquet_tolerances()
    )
    .is_err());
}
