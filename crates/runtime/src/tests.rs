//! Unit tests of the analysis, response and integration modules against closed-form results.

use std::f64::consts::{LN_2, PI, TAU};

use nalgebra::{Complex, DMatrix, Matrix1, Matrix2, Matrix4, SMatrix, SVector, Vector1, Vector2};

use crate::__private::*;
use crate::integrate::*;
use crate::linear::*;
use crate::modal::*;
use crate::model::*;
use crate::polynomial::*;
use crate::response::*;
use crate::traits::*;
use crate::Error;

/// Asserts that `actual` is within `tolerance` of `expected`, relative to `max(1, |expected|)`.
fn assert_close(actual: f64, expected: f64, tolerance: f64) {
    let scale = expected.abs().max(1.0);
    assert!(
        (actual - expected).abs() <= tolerance * scale,
        "expected {expected}, got {actual} (difference {:e})",
        actual - expected
    );
}

/// The states of `ẋ = rhs(t, x)` at `times` ([`trajectory`] without progress).
fn states_at<const N: usize>(
    rhs: impl FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, Error>,
    x0: SVector<f64, N>,
    times: &[f64],
    tolerances: &Tolerances,
    limits: &StepLimits,
) -> Result<Vec<SVector<f64, N>>, Error> {
    trajectory(rhs, x0, times, tolerances, limits, |_| {}).map(|run| run.states)
}

/// The times and states of `ẋ = rhs(t, x)` at `t0` and after every accepted step to `t_end`.
#[allow(clippy::type_complexity)]
fn every_step<const N: usize>(
    rhs: impl FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, Error>,
    t0: f64,
    x0: SVector<f64, N>,
    t_end: f64,
    tolerances: &Tolerances,
) -> Result<(Vec<f64>, Vec<SVector<f64, N>>), Error> {
    let (mut times, mut states) = (Vec::new(), Vec::new());
    integrate(rhs, t0, x0, t_end, tolerances, &StepLimits::default(), |t, x| {
        times.push(t);
        states.push(*x);
    })?;
    Ok((times, states))
}

/// Asserts that two coefficient lists agree entry by entry.
fn assert_all_close(actual: &[f64], expected: &[f64], tolerance: f64) {
    assert_eq!(actual.len(), expected.len(), "lengths differ: {actual:?} vs {expected:?}");
    for (&actual_value, &expected_value) in actual.iter().zip(expected) {
        assert_close(actual_value, expected_value, tolerance);
    }
}

/// Asserts that two complex numbers agree in both parts.
fn assert_complex_close(actual: Complex<f64>, expected: Complex<f64>, tolerance: f64) {
    assert_close(actual.re, expected.re, tolerance);
    assert_close(actual.im, expected.im, tolerance);
}

/// The state matrix `[[0, 1], [−k/m, −c/m]]` of `m ẍ + c ẋ + k x = 0`.
fn oscillator_matrix(mass: f64, damping: f64, stiffness: f64) -> Matrix2<f64> {
    Matrix2::new(0.0, 1.0, -stiffness / mass, -damping / mass)
}

/// The companion matrix of the monic polynomial `sⁿ + c₁ sⁿ⁻¹ + … + cₙ`, whose characteristic
/// polynomial is that polynomial.
fn companion_matrix<const N: usize>(lower_coefficients: [f64; N]) -> SMatrix<f64, N, N> {
    let mut matrix = SMatrix::<f64, N, N>::zeros();
    for row in 0..N.saturating_sub(1) {
        matrix[(row, row + 1)] = 1.0;
    }
    for column in 0..N {
        matrix[(N - 1, column)] = -lower_coefficients[N - 1 - column];
    }
    matrix
}

// Modal analysis.

#[test]
fn damped_oscillator_eigenvalues_match_closed_form() {
    // m = 2, c = 4, k = 50 gives ω = √(k/m) = 5 and ζ = c / (2√(km)) = 0.2, so the closed form
    // λ = −ζω ± iω√(1 − ζ²) is −1 ± 5√0.96 i.
    let (natural_frequency, damping_ratio) = (5.0, 0.2);
    let values = eigenvalues(&oscillator_matrix(2.0, 4.0, 50.0)).expect("eigenvalues");
    let damped = natural_frequency * (1.0_f64 - damping_ratio * damping_ratio).sqrt();
    assert_eq!(values.len(), 2);
    assert_complex_close(values[0], Complex::new(-damping_ratio * natural_frequency, -damped), 1e-13);
    assert_complex_close(values[1], Complex::new(-damping_ratio * natural_frequency, damped), 1e-13);
}

#[test]
fn damped_oscillator_mode_matches_closed_form() {
    // For ω = 5 and ζ = 0.2: the period is 2π / (ω√(1 − ζ²)), the envelope halves in
    // ln 2 / (ζω) and falls to 1/e in 1 / (ζω).
    let (natural_frequency, damping_ratio) = (5.0, 0.2);
    let modes = modal_analysis(&oscillator_matrix(2.0, 4.0, 50.0)).expect("modes");
    assert_eq!(modes.len(), 1);
    let mode = modes[0];
    assert_eq!(mode.kind, ModeKind::Oscillatory);
    assert!(mode.eigenvalue.im > 0.0, "the member with positive imaginary part is kept");
    assert_close(mode.natural_frequency, natural_frequency, 1e-13);
    assert_close(mode.damping_ratio, damping_ratio, 1e-13);
    let damped = natural_frequency * (1.0_f64 - damping_ratio * damping_ratio).sqrt();
    assert_close(mode.damped_frequency, damped, 1e-13);
    let period = TAU / damped;
    assert_close(mode.period(1.0).expect("period"), period, 1e-13);
    // In milliseconds the same period is a thousand times larger.
    assert_close(mode.period(1e-3).expect("period in ms"), 1e3 * period, 1e-13);
    let decay_rate = damping_ratio * natural_frequency;
    assert_close(mode.time_to_half(1.0).expect("time to half"), LN_2 / decay_rate, 1e-13);
    assert_close(mode.time_constant(1.0).expect("time constant"), 1.0 / decay_rate, 1e-13);
    assert_eq!(mode.time_to_double(1.0), None);
    assert!(mode.is_stable());
    // An invalid time unit gives no answer rather than a meaningless one.
    assert_eq!(mode.period(0.0), None);
    assert_eq!(mode.period(-1.0), None);
    assert_eq!(mode.time_to_half(f64::NAN), None);
}

#[test]
fn overdamped_oscillator_has_two_real_modes() {
    // ẍ + 5ẋ + 4x = 0 has λ² + 5λ + 4 = (λ + 1)(λ + 4), so λ = −1 and λ = −4: two real modes with
    // ζ = 1, natural frequencies 1 and 4, halving times ln 2 and ln 2 / 4, and no period.
    let modes = modal_analysis(&oscillator_matrix(1.0, 5.0, 4.0)).expect("modes");
    assert_eq!(modes.len(), 2);
    for (mode, rate) in modes.iter().zip([1.0, 4.0]) {
        assert_eq!(mode.kind, ModeKind::Real);
        assert_close(mode.eigenvalue.re, -rate, 1e-13);
        assert_eq!(mode.eigenvalue.im, 0.0);
        assert_close(mode.natural_frequency, rate, 1e-13);
        assert_eq!(mode.damping_ratio, 1.0);
        assert_eq!(mode.period(1.0), None);
        assert_close(mode.time_to_half(1.0).expect("time to half"), LN_2 / rate, 1e-13);
        assert!(mode.is_stable());
    }
}

#[test]
fn negatively_damped_oscillator_grows() {
    // ẍ − 0.4ẋ + 4x = 0 has λ = 0.2 ± i√3.96: ω = 2, ζ = −0.1, and the envelope doubles in
    // ln 2 / 0.2.
    let modes = modal_analysis(&oscillator_matrix(1.0, -0.4, 4.0)).expect("modes");
    assert_eq!(modes.len(), 1);
    let mode = modes[0];
    assert_close(mode.natural_frequency, 2.0, 1e-13);
    assert_close(mode.damping_ratio, -0.1, 1e-13);
    assert_close(mode.time_to_double(1.0).expect("time to double"), LN_2 / 0.2, 1e-13);
    assert_eq!(mode.time_to_half(1.0), None);
    assert_eq!(mode.time_constant(1.0), None);
    assert!(!mode.is_stable());
}

#[test]
fn zero_eigenvalues_give_neutral_real_modes() {
    // A free mass, ẍ = 0, has a double eigenvalue at zero: natural frequency 0, damping ratio
    // defined as 1, real, and not stable.
    let modes = modal_analysis(&oscillator_matrix(1.0, 0.0, 0.0)).expect("modes");
    assert_eq!(modes.len(), 2);
    for mode in &modes {
        assert_eq!(mode.kind, ModeKind::Real);
        assert_eq!(mode.natural_frequency, 0.0);
        assert_eq!(mode.damping_ratio, 1.0);
        assert!(!mode.is_stable());
        assert_eq!(mode.time_to_half(1.0), None);
        assert_eq!(mode.time_to_double(1.0), None);
    }
    // The zero matrix of order 3 or more makes nalgebra's Schur decomposition divide by zero, so
    // it is handled before; its eigenvalues are all zero.
    let zeros = eigenvalues(&SMatrix::<f64, 6, 6>::zeros()).expect("eigenvalues of zero");
    assert_eq!(zeros, vec![Complex::new(0.0, 0.0); 6]);
}

#[test]
fn undamped_chain_has_neutral_modes() {
    // Two unit masses between three unit springs, K = [[2, −1], [−1, 2]], have ω² = 1 and ω² = 3,
    // so λ = ±i and ±i√3. Their real parts are rounding noise and come out exactly zero.
    let mut state_matrix = Matrix4::<f64>::zeros();
    state_matrix[(0, 2)] = 1.0;
    state_matrix[(1, 3)] = 1.0;
    state_matrix[(2, 0)] = -2.0;
    state_matrix[(2, 1)] = 1.0;
    state_matrix[(3, 0)] = 1.0;
    state_matrix[(3, 1)] = -2.0;
    let modes = modal_analysis(&state_matrix).expect("modes");
    assert_eq!(modes.len(), 2);
    for (mode, natural_frequency) in modes.iter().zip([1.0, 3.0_f64.sqrt()]) {
        assert_eq!(mode.kind, ModeKind::Oscillatory);
        assert_eq!(mode.eigenvalue.re, 0.0);
        assert_eq!(mode.damping_ratio, 0.0);
        assert_close(mode.natural_frequency, natural_frequency, 1e-13);
        assert_close(mode.period(1.0).expect("period"), TAU / natural_frequency, 1e-13);
        assert!(!mode.is_stable());
    }
}

#[test]
fn stalling_matrix_converges_after_restart() {
    // The Jacobi matrix of the Legendre polynomials makes nalgebra's double-shift QR iteration
    // stall. Its eigenvalues are the four-point Gauss–Legendre nodes ±√(3/7 ∓ (2/7)√(6/5)).
    let mut jacobi = DMatrix::<f64>::zeros(4, 4);
    for index in 1..4 {
        let order = index as f64;
        let off_diagonal = order / (4.0 * order * order - 1.0).sqrt();
        jacobi[(index, index - 1)] = off_diagonal;
        jacobi[(index - 1, index)] = off_diagonal;
    }
    let values = eigenvalues_dynamic(&jacobi).expect("eigenvalues");
    let inner = (3.0 / 7.0 - 2.0 / 7.0 * (6.0_f64 / 5.0).sqrt()).sqrt();
    let outer = (3.0 / 7.0 + 2.0 / 7.0 * (6.0_f64 / 5.0).sqrt()).sqrt();
    let expected = [-outer, -inner, inner, outer];
    for (value, node) in values.iter().zip(expected) {
        assert_close(value.re, node, 1e-13);
        assert_eq!(value.im, 0.0);
    }
}

#[test]
fn eigenvalues_are_sorted_by_real_then_imaginary_part() {
    // The companion matrix of s⁴ + 2s³ + 3s² + 4s + 5 has two complex pairs; the result is
    // sorted by real part, and conjugates by imaginary part.
    let values = eigenvalues(&companion_matrix([2.0, 3.0, 4.0, 5.0])).expect("eigenvalues");
    for pair in values.windows(2) {
        assert!(pair[0].re < pair[1].re || (pair[0].re == pair[1].re && pair[0].im <= pair[1].im));
    }
    let dynamic =
        eigenvalues_dynamic(&DMatrix::from_column_slice(4, 4, companion_matrix([2.0, 3.0, 4.0, 5.0]).as_slice()))
            .expect("dynamic eigenvalues");
    assert_eq!(values, dynamic);
}

#[test]
fn characteristic_polynomials_agree_with_companion_coefficients() {
    // The companion matrix of s⁴ + 2s³ + 3s² + 4s + 5 has exactly that characteristic polynomial;
    // both the product over its eigenvalues and the Faddeev–LeVerrier recursion must give it.
    let known = [1.0, 2.0, 3.0, 4.0, 5.0];
    let matrix = companion_matrix([2.0, 3.0, 4.0, 5.0]);
    let faddeev_leverrier = characteristic_polynomial_of(&matrix).expect("Faddeev–LeVerrier");
    assert_all_close(&faddeev_leverrier, &known, 1e-12);
    let from_eigenvalues = characteristic_polynomial(&eigenvalues(&matrix).expect("eigenvalues")).expect("product");
    assert_all_close(&from_eigenvalues, &known, 1e-12);
    let dynamic = characteristic_polynomial_of_dynamic(&DMatrix::from_column_slice(4, 4, matrix.as_slice()))
        .expect("dynamic Faddeev–LeVerrier");
    assert_eq!(dynamic, faddeev_leverrier);
}

#[test]
fn characteristic_polynomial_of_oscillator_is_its_differential_equation() {
    // det(λI − A) for m ẍ + c ẋ + k x = 0 is λ² + (c/m)λ + k/m; with m = 2, c = 4, k = 50 that is
    // λ² + 2λ + 25, from either method.
    let matrix = oscillator_matrix(2.0, 4.0, 50.0);
    let expected = [1.0, 2.0, 25.0];
    assert_all_close(&characteristic_polynomial_of(&matrix).expect("Faddeev–LeVerrier"), &expected, 1e-13);
    assert_all_close(
        &characteristic_polynomial(&eigenvalues(&matrix).expect("eigenvalues")).expect("product"),
        &expected,
        1e-13,
    );
    // The empty product is 1.
    assert_eq!(characteristic_polynomial(&[]), Ok(vec![1.0]));
}

// Routh–Hurwitz.

#[test]
fn routh_hurwitz_accepts_a_stable_cubic() {
    // (s + 1)(s + 2)(s + 3) = s³ + 6s² + 11s + 6: Δ₁ = a₁ = 6, Δ₂ = a₁a₂ − a₀a₃ = 66 − 6 = 60,
    // Δ₃ = a₃Δ₂ = 360; all roots are in the left half-plane.
    let result = routh_hurwitz(&[1.0, 6.0, 11.0, 6.0]).expect("Routh–Hurwitz");
    assert_all_close(&result.hurwitz_determinants, &[6.0, 60.0, 360.0], 1e-13);
    assert!(result.all_coefficients_positive);
    assert!(result.stable);
    assert_eq!(result.unstable_root_count, Some(0));
    // Negating every coefficient does not move the roots.
    let negated = routh_hurwitz(&[-1.0, -6.0, -11.0, -6.0]).expect("Routh–Hurwitz");
    assert_eq!(negated, result);
}

#[test]
fn routh_hurwitz_rejects_a_cubic_with_two_unstable_roots() {
    // s³ + s² + 2s + 8: every coefficient is positive, but Δ₂ = 1·2 − 1·8 = −6 < 0 and
    // Δ₃ = 8Δ₂ = −48. The Routh column 1, 1, −6, 8 changes sign twice: two right-half-plane roots.
    let coefficients = [1.0, 1.0, 2.0, 8.0];
    let result = routh_hurwitz(&coefficients).expect("Routh–Hurwitz");
    assert_all_close(&result.hurwitz_determinants, &[1.0, -6.0, -48.0], 1e-13);
    assert!(result.all_coefficients_positive);
    assert!(!result.stable);
    assert_eq!(result.unstable_root_count, Some(2));
    // The eigenvalues of the companion matrix agree: two have positive real parts.
    let roots = eigenvalues(&companion_matrix([1.0, 2.0, 8.0])).expect("eigenvalues");
    assert_eq!(roots.iter().filter(|root| root.re > 0.0).count(), 2);
}

#[test]
fn routh_hurwitz_on_quartics() {
    // s⁴ + 2s³ + 3s² + 4s + 5: Δ₁ = 2, Δ₂ = 2·3 − 1·4 = 2,
    // Δ₃ = a₁a₂a₃ − a₁²a₄ − a₀a₃² = 24 − 20 − 16 = −12, Δ₄ = a₄Δ₃ = −60. The Routh column
    // 1, 2, 1, −6, 5 changes sign twice.
    let unstable = routh_hurwitz(&[1.0, 2.0, 3.0, 4.0, 5.0]).expect("Routh–Hurwitz");
    assert_all_close(&unstable.hurwitz_determinants, &[2.0, 2.0, -12.0, -60.0], 1e-13);
    assert!(!unstable.stable);
    assert_eq!(unstable.unstable_root_count, Some(2));
    let roots = eigenvalues(&companion_matrix([2.0, 3.0, 4.0, 5.0])).expect("eigenvalues");
    assert_eq!(roots.iter().filter(|root| root.re > 0.0).count(), 2);

    // (s + 1)⁴ = s⁴ + 4s³ + 6s² + 4s + 1: Δ₁ = 4, Δ₂ = 24 − 4 = 20, Δ₃ = 96 − 16 − 16 = 64,
    // Δ₄ = 1·64; stable.
    let stable = routh_hurwitz(&[1.0, 4.0, 6.0, 4.0, 1.0]).expect("Routh–Hurwitz");
    assert_all_close(&stable.hurwitz_determinants, &[4.0, 20.0, 64.0, 64.0], 1e-13);
    assert!(stable.stable);
    assert_eq!(stable.unstable_root_count, Some(0));
    assert_eq!(hurwitz_determinants(&[1.0, 4.0, 6.0, 4.0, 1.0]).expect("determinants"), stable.hurwitz_determinants);
    assert_eq!(unstable_root_count(&[1.0, 4.0, 6.0, 4.0, 1.0]).expect("count"), Some(0));
}

#[test]
fn routh_hurwitz_reports_marginal_polynomials() {
    // (s + 1)(s² + 1) = s³ + s² + s + 1 has roots ±i on the imaginary axis: Δ₂ = 1 − 1 = 0, so it
    // is not stable, and the Routh array's zero row leaves the count undetermined.
    let marginal = routh_hurwitz(&[1.0, 1.0, 1.0, 1.0]).expect("Routh–Hurwitz");
    assert_eq!(marginal.hurwitz_determinants[1], 0.0);
    assert!(!marginal.stable);
    assert_eq!(marginal.unstable_root_count, None);
    // s(s + 1) = s² + s has a root at zero: Δ₂ = a₂Δ₁ = 0 and the last Routh entry is zero.
    let root_at_zero = routh_hurwitz(&[1.0, 1.0, 0.0]).expect("Routh–Hurwitz");
    assert!(!root_at_zero.stable);
    assert!(!root_at_zero.all_coefficients_positive);
    assert_eq!(root_at_zero.unstable_root_count, None);
    // A constant has no roots, and s + 2 has its root at −2.
    assert_eq!(routh_hurwitz(&[3.0]).expect("constant").unstable_root_count, Some(0));
    let first_order = routh_hurwitz(&[1.0, 2.0]).expect("first order");
    assert_eq!(first_order.hurwitz_determinants, vec![2.0]);
    assert!(first_order.stable);
}

// Errors of the analysis.

#[test]
fn analysis_rejects_bad_input() {
    let mut with_nan = oscillator_matrix(1.0, 1.0, 1.0);
    with_nan[(1, 0)] = f64::NAN;
    assert_eq!(eigenvalues(&with_nan), Err(Error::NonFinite { what: "the matrix" }));
    assert_eq!(modal_analysis(&with_nan), Err(Error::NonFinite { what: "the matrix" }));
    assert_eq!(characteristic_polynomial_of(&with_nan), Err(Error::NonFinite { what: "the matrix" }));
    let mut with_infinity = DMatrix::<f64>::identity(3, 3);
    with_infinity[(0, 2)] = f64::INFINITY;
    assert_eq!(eigenvalues_dynamic(&with_infinity), Err(Error::NonFinite { what: "the matrix" }));
    assert!(matches!(eigenvalues_dynamic(&DMatrix::<f64>::zeros(2, 3)), Err(Error::InvalidArgument(_))));
    assert!(matches!(modal_analysis_dynamic(&DMatrix::<f64>::zeros(3, 2)), Err(Error::InvalidArgument(_))));
    assert!(matches!(
        characteristic_polynomial_of_dynamic(&DMatrix::<f64>::zeros(1, 2)),
        Err(Error::InvalidArgument(_))
    ));
    assert!(matches!(modes_from_eigenvalues(&[Complex::new(-1.0, 2.0)]), Err(Error::InvalidArgument(_))));
    assert_eq!(modes_from_eigenvalues(&[Complex::new(f64::NAN, 0.0)]), Err(Error::NonFinite { what: "an eigenvalue" }));
    assert!(matches!(hurwitz_determinants(&[]), Err(Error::InvalidArgument(_))));
    assert!(matches!(routh_hurwitz(&[0.0, 1.0, 2.0]), Err(Error::InvalidArgument(_))));
    assert_eq!(routh_hurwitz(&[1.0, f64::NAN]), Err(Error::NonFinite { what: "a coefficient of the polynomial" }));
    assert_eq!(
        unstable_root_count(&[1.0, f64::INFINITY, 1.0]),
        Err(Error::NonFinite { what: "a coefficient of the polynomial" })
    );
    // The empty matrix has no eigenvalues.
    assert_eq!(eigenvalues(&SMatrix::<f64, 0, 0>::zeros()), Ok(Vec::new()));
}

// Harmonic response.

#[test]
fn single_degree_of_freedom_response_matches_closed_form() {
    // m ẍ + c ẋ + k x = F cos ωt has the steady state X = F / (k − mω² + icω).
    let (mass, damping, stiffness, force, frequency) = (2.0, 0.6, 50.0, 3.0, 4.0);
    let expected =
        Complex::new(force, 0.0) / Complex::new(stiffness - mass * frequency * frequency, damping * frequency);
    let response = harmonic_response(
        &Matrix1::new(mass),
        &Matrix1::new(damping),
        &Matrix1::new(stiffness),
        &Matrix1::new(1.0),
        &Vector1::new(Complex::new(force, 0.0)),
        frequency,
    )
    .expect("response");
    assert_complex_close(response[0], expected, 1e-14);
    let to_force = harmonic_response_to_force(
        &Matrix1::new(mass),
        &Matrix1::new(damping),
        &Matrix1::new(stiffness),
        &Vector1::new(Complex::new(force, 0.0)),
        frequency,
    )
    .expect("response to force");
    assert_complex_close(to_force[0], expected, 1e-14);
    // Below resonance the response lags the force by atan(cω / (k − mω²)).
    let lag = (damping * frequency).atan2(stiffness - mass * frequency * frequency);
    assert_close(-response[0].arg(), lag, 1e-14);
}

#[test]
fn tuned_absorber_holds_the_primary_mass_still() {
    // Primary mass m₁ = 1 on k₁ = 10, absorber m₂ = 0.5 on k₂ = 2, force F on the primary. At
    // ω² = k₂/m₂ = 4 the closed form gives X₁ = F(k₂ − m₂ω²)/det = 0 and X₂ = −F/k₂.
    let mass = Matrix2::new(1.0, 0.0, 0.0, 0.5);
    let stiffness = Matrix2::new(12.0, -2.0, -2.0, 2.0);
    let damping = Matrix2::zeros();
    let input = SMatrix::<f64, 2, 1>::new(1.0, 0.0);
    let force = 3.0;
    let response = harmonic_response(&mass, &damping, &stiffness, &input, &Vector1::new(Complex::new(force, 0.0)), 2.0)
        .expect("response");
    assert!(response[0].norm() < 1e-14, "primary mass moves: {}", response[0]);
    assert_complex_close(response[1], Complex::new(-force / 2.0, 0.0), 1e-14);
    // With damping the response solves the dynamic-stiffness equation and matches the transfer
    // matrix applied to the input amplitude.
    let damping = Matrix2::new(0.3, -0.1, -0.1, 0.1);
    let amplitude = Vector1::new(Complex::new(1.0, -2.0));
    let response = harmonic_response(&mass, &damping, &stiffness, &input, &amplitude, 1.7).expect("response");
    let dynamic = dynamic_stiffness(&mass, &damping, &stiffness, 1.7).expect("dynamic stiffness");
    let residual = dynamic * response - input.map(|value| Complex::new(value, 0.0)) * amplitude;
    assert!(residual.norm() < 1e-13, "residual {residual}");
    let transfer = transfer_matrix(&mass, &damping, &stiffness, &input, 1.7).expect("transfer matrix");
    assert!((transfer * amplitude - response).norm() < 1e-14);
}

#[test]
fn response_to_cosine_and_sine_parts_satisfies_the_equation_at_every_time() {
    // m ẍ + c ẋ + k x = F_s sin ωt has the steady state X sin(ωt − φ) with
    // X = F_s/√((k − mω²)² + (cω)²) and tan φ = cω/(k − mω²).
    let (mass, damping, stiffness, force, frequency) = (2.0, 0.6, 50.0, 3.0, 4.0);
    let response = harmonic_response_to_cos_sin(
        &Matrix1::new(mass),
        &Matrix1::new(damping),
        &Matrix1::new(stiffness),
        &Vector1::new(0.0),
        &Vector1::new(force),
        frequency,
    )
    .expect("response");
    let detuning = stiffness - mass * frequency * frequency;
    let amplitude = force / (detuning * detuning + (damping * frequency).powi(2)).sqrt();
    let lag = (damping * frequency).atan2(detuning);
    assert_close(response[0].norm(), amplitude, 1e-14);
    for t in [0.0, 0.3, 1.1, 2.9] {
        // q = Re(q̂ e^{iωt}) against the closed form X sin(ωt − φ).
        let q = (response[0] * Complex::new(0.0, frequency * t).exp()).re;
        assert_close(q, amplitude * (frequency * t - lag).sin(), 1e-14);
    }
    // Two degrees of freedom with both parts: the residual of M q̈ + C q̇ + K q − f, evaluated
    // from q = Re(q̂ e^{iωt}) at several times, vanishes.
    let mass = Matrix2::new(1.0, 0.2, 0.2, 0.5);
    let damping = Matrix2::new(0.3, -0.1, -0.1, 0.1);
    let stiffness = Matrix2::new(12.0, -2.0, -2.0, 2.0);
    let (cos_part, sin_part, frequency) = (Vector2::new(1.0, -0.5), Vector2::new(0.25, 2.0), 1.7);
    let response =
        harmonic_response_to_cos_sin(&mass, &damping, &stiffness, &cos_part, &sin_part, frequency).expect("response");
    for t in [0.0, 0.4, 1.3] {
        let phase = Complex::new(0.0, frequency * t).exp();
        let q = response.map(|value| (value * phase).re);
        let q_dot = response.map(|value| (value * Complex::new(0.0, frequency) * phase).re);
        let q_ddot = response.map(|value| (value * -frequency * frequency * phase).re);
        let force = cos_part * (frequency * t).cos() + sin_part * (frequency * t).sin();
        let residual = mass * q_ddot + damping * q_dot + stiffness * q - force;
        assert!(residual.norm() < 1e-13, "residual {residual} at t = {t}");
    }
    assert_eq!(
        harmonic_response_to_cos_sin(
            &Matrix1::new(1.0),
            &Matrix1::zeros(),
            &Matrix1::new(4.0),
            &Vector1::new(f64::NAN),
            &Vector1::new(1.0),
            1.0
        ),
        Err(Error::NonFinite { what: "the cosine part of the force" })
    );
    // At the resonance of an undamped oscillator the response does not exist.
    assert_eq!(
        harmonic_response_to_cos_sin(
            &Matrix1::new(1.0),
            &Matrix1::zeros(),
            &Matrix1::new(4.0),
            &Vector1::new(0.0),
            &Vector1::new(1.0),
            2.0
        ),
        Err(Error::SingularMatrix)
    );
}

#[test]
fn harmonic_response_reports_singular_and_non_finite_input() {
    // A free-free pair of masses has a singular stiffness, so its static (ω = 0) response does
    // not exist.
    let mass = Matrix2::identity();
    let stiffness = Matrix2::new(1.0, -1.0, -1.0, 1.0);
    let force = Vector2::new(Complex::new(1.0, 0.0), Complex::new(0.0, 0.0));
    assert_eq!(
        harmonic_response_to_force(&mass, &Matrix2::zeros(), &stiffness, &force, 0.0),
        Err(Error::SingularMatrix)
    );
    // An undamped oscillator driven exactly at resonance, ω = √(k/m) = 2, is singular too.
    assert_eq!(
        harmonic_response_to_force(
            &Matrix1::new(1.0),
            &Matrix1::zeros(),
            &Matrix1::new(4.0),
            &Vector1::new(Complex::new(1.0, 0.0)),
            2.0
        ),
        Err(Error::SingularMatrix)
    );
    assert_eq!(
        harmonic_response_to_force(&mass, &Matrix2::zeros(), &stiffness, &force, f64::NAN),
        Err(Error::NonFinite { what: "the angular frequency" })
    );
    let mut nan_mass = mass;
    nan_mass[(0, 1)] = f64::NAN;
    assert_eq!(
        dynamic_stiffness(&nan_mass, &Matrix2::zeros(), &stiffness, 1.0),
        Err(Error::NonFinite { what: "the mass matrix" })
    );
    assert_eq!(
        harmonic_response(
            &mass,
            &Matrix2::zeros(),
            &stiffness,
            &SMatrix::<f64, 2, 1>::new(1.0, 0.0),
            &Vector1::new(Complex::new(f64::INFINITY, 0.0)),
            1.0
        ),
        Err(Error::NonFinite { what: "the input amplitude" })
    );
}

// Integration.

/// Tight tolerances for comparisons with closed forms.
const TIGHT: Tolerances = Tolerances { relative: 1e-12, absolute: 1e-14 };

#[test]
fn harmonic_oscillator_follows_cosine_for_ten_periods() {
    // ẍ = −x with x(0) = 1, ẋ(0) = 0 is x = cos t, ẋ = −sin t, with energy (x² + ẋ²)/2 = 1/2.
    let t_end = 10.0 * TAU;
    let mut last_time = f64::NAN;
    let mut largest_error: f64 = 0.0;
    let mut largest_energy_drift: f64 = 0.0;
    let stats = integrate(
        |_, x: &SVector<f64, 2>| Ok(Vector2::new(x[1], -x[0])),
        0.0,
        Vector2::new(1.0, 0.0),
        t_end,
        &TIGHT,
        &StepLimits::default(),
        |t, x| {
            assert!(last_time.is_nan() || t > last_time, "times increase");
            last_time = t;
            largest_error = largest_error.max((x[0] - t.cos()).abs()).max((x[1] + t.sin()).abs());
            largest_energy_drift = largest_energy_drift.max((0.5 * x.norm_squared() - 0.5).abs());
        },
    )
    .expect("integration");
    assert_eq!(last_time, t_end, "the last step lands exactly on t_end");
    assert!(largest_error < 1e-9, "largest error {largest_error:e}");
    assert!(largest_energy_drift < 1e-9, "largest energy drift {largest_energy_drift:e}");
    assert_explicit_cost::<2>(&stats);
    assert!(stats.accepted_steps > 0);
}

#[test]
fn exponential_decay_matches_closed_form() {
    // ẋ = −x with x(0) = 1 is x = e^{−t}.
    let mut largest_relative_error: f64 = 0.0;
    integrate(
        |_, x: &SVector<f64, 1>| Ok(-x),
        0.0,
        Vector1::new(1.0),
        5.0,
        &Tolerances::new(1e-10, 1e-14),
        &StepLimits::default(),
        |t, x| largest_relative_error = largest_relative_error.max((x[0] / (-t).exp() - 1.0).abs()),
    )
    .expect("integration");
    assert!(largest_relative_error < 1e-8, "largest relative error {largest_relative_error:e}");
}

#[test]
fn integration_runs_backwards() {
    // Integrating ẋ = −x back from x(2) = e^{−2} recovers x(0) = 1.
    let mut final_state = Vector1::new(f64::NAN);
    let mut final_time = f64::NAN;
    integrate(
        |_, x: &SVector<f64, 1>| Ok(-x),
        2.0,
        Vector1::new((-2.0_f64).exp()),
        0.0,
        &TIGHT,
        &StepLimits::default(),
        |t, x| {
            final_time = t;
            final_state = *x;
        },
    )
    .expect("integration");
    assert_eq!(final_time, 0.0);
    assert_close(final_state[0], 1.0, 1e-10);
}

/// A damped oscillator `m ẍ + c ẋ + k x = u` in first-order form, for the [`StateSpace`] tests.
struct Oscillator {
    /// The mass m.
    mass: f64,
    /// The damping coefficient c.
    damping: f64,
    /// The stiffness k.
    stiffness: f64,
}

impl StateSpace<2, 1> for Oscillator {
    fn rhs(&self, _t: f64, x: &SVector<f64, 2>, u: &SVector<f64, 1>) -> Result<SVector<f64, 2>, Error> {
        Ok(Vector2::new(x[1], (u[0] - self.damping * x[1] - self.stiffness * x[0]) / self.mass))
    }
    fn jacobians(
        &self,
        _t: f64,
        _x: &SVector<f64, 2>,
        _u: &SVector<f64, 1>,
    ) -> Result<(SMatrix<f64, 2, 2>, SMatrix<f64, 2, 1>), Error> {
        let a = Matrix2::new(0.0, 1.0, -self.stiffness / self.mass, -self.damping / self.mass);
        Ok((a, SMatrix::<f64, 2, 1>::new(0.0, 1.0 / self.mass)))
    }
}

/// The step response `x(t) = (F/k)[1 − e^{−ζωt}(cos ω_d t + ζ/√(1−ζ²) sin ω_d t)]` of an
/// underdamped oscillator at rest at t = 0.
fn step_response(oscillator: &Oscillator, force: f64, t: f64) -> f64 {
    let natural_frequency = (oscillator.stiffness / oscillator.mass).sqrt();
    let damping_ratio = oscillator.damping / (2.0 * (oscillator.stiffness * oscillator.mass).sqrt());
    let root = (1.0 - damping_ratio * damping_ratio).sqrt();
    let damped_frequency = natural_frequency * root;
    let envelope = (-damping_ratio * natural_frequency * t).exp();
    force / oscillator.stiffness
        * (1.0 - envelope * ((damped_frequency * t).cos() + damping_ratio / root * (damped_frequency * t).sin()))
}

#[test]
fn simulated_step_response_matches_closed_form() {
    // m = 2, c = 1, k = 8 (ω = 2, ζ = 0.125) under a constant force of 4 settles toward 4/8.
    let oscillator = Oscillator { mass: 2.0, damping: 1.0, stiffness: 8.0 };
    let force = 4.0;
    let (times, states) =
        every_step(|t, x| oscillator.rhs(t, x, &Vector1::new(force)), 0.0, Vector2::zeros(), 15.0, &TIGHT)
            .expect("simulation");
    assert_eq!(times.len(), states.len());
    assert_eq!(times[0], 0.0);
    assert_eq!(states[0], Vector2::zeros());
    assert_eq!(times.last().copied(), Some(15.0));
    for (&t, state) in times.iter().zip(&states) {
        assert_close(state[0], step_response(&oscillator, force, t), 1e-10);
    }
}

#[test]
fn simulation_at_requested_times_matches_closed_form() {
    // The same step response, sampled at requested times (a repeated time is allowed).
    let oscillator = Oscillator { mass: 2.0, damping: 1.0, stiffness: 8.0 };
    let force = 4.0;
    let times = [0.0, 0.1, 0.5, 0.5, 1.0, PI, 10.0];
    let states = states_at(
        |t, x| oscillator.rhs(t, x, &Vector1::new(force)),
        Vector2::zeros(),
        &times,
        &TIGHT,
        &StepLimits::default(),
    )
    .expect("simulation");
    assert_eq!(states.len(), times.len());
    for (&t, state) in times.iter().zip(&states) {
        assert_close(state[0], step_response(&oscillator, force, t), 1e-10);
    }
    // A plain closure sampled the same way: ẋ = −x at t = 0, 1, 2 is 1, e^{−1}, e^{−2}.
    let decay =
        states_at(|_, x: &SVector<f64, 1>| Ok(-x), Vector1::new(1.0), &[0.0, 1.0, 2.0], &TIGHT, &StepLimits::default())
            .expect("integration");
    for (index, state) in decay.iter().enumerate() {
        assert_close(state[0], (-(index as f64)).exp(), 1e-11);
    }
}

#[test]
fn integration_reports_bad_input_and_failure() {
    let decay = |_: f64, x: &SVector<f64, 1>| -> Result<SVector<f64, 1>, Error> { Ok(-x) };
    let ignore = |_: f64, _: &SVector<f64, 1>| {};
    // A NaN initial state, initial time or end time is not finite.
    assert_eq!(
        integrate(decay, 0.0, Vector1::new(f64::NAN), 1.0, &TIGHT, &StepLimits::default(), ignore),
        Err(Error::NonFinite { what: "the initial state" })
    );
    assert_eq!(
        integrate(decay, f64::NAN, Vector1::new(1.0), 1.0, &TIGHT, &StepLimits::default(), ignore),
        Err(Error::NonFinite { what: "the initial time" })
    );
    assert_eq!(
        integrate(decay, 0.0, Vector1::new(1.0), f64::INFINITY, &TIGHT, &StepLimits::default(), ignore),
        Err(Error::NonFinite { what: "the end time" })
    );
    // A derivative that is NaN at the initial point is not finite either.
    let nan_rhs = |_: f64, _: &SVector<f64, 1>| -> Result<SVector<f64, 1>, Error> { Ok(Vector1::new(f64::NAN)) };
    assert_eq!(
        integrate(nan_rhs, 0.0, Vector1::new(1.0), 1.0, &TIGHT, &StepLimits::default(), ignore),
        Err(Error::NonFiniteDerivative { t: 0.0 })
    );
    // Tolerances must be non-negative, finite and not both zero.
    for tolerances in [Tolerances::new(0.0, 0.0), Tolerances::new(-1e-6, 1e-9), Tolerances::new(f64::NAN, 1e-9)] {
        assert!(matches!(
            integrate(decay, 0.0, Vector1::new(1.0), 1.0, &tolerances, &StepLimits::default(), ignore),
            Err(Error::InvalidArgument(_))
        ));
    }
    let bad_limits = StepLimits { max_step: 0.0, ..StepLimits::default() };
    assert!(matches!(
        integrate(decay, 0.0, Vector1::new(1.0), 1.0, &TIGHT, &bad_limits, ignore),
        Err(Error::InvalidArgument(_))
    ));
    // ẋ = x² from x(0) = 1 is 1/(1 − t), which blows up at t = 1: the step size collapses there.
    let blow_up = |_: f64, x: &SVector<f64, 1>| -> Result<SVector<f64, 1>, Error> { Ok(Vector1::new(x[0] * x[0])) };
    match integrate(blow_up, 0.0, Vector1::new(1.0), 2.0, &Tolerances::default(), &StepLimits::default(), ignore) {
        // The numerical solution blows up near t = 1, within the tolerance of the exact time.
        Err(Error::StepSizeTooSmall { t }) => assert!((t - 1.0).abs() < 1e-3, "stopped at t = {t}"),
        other => panic!("expected StepSizeTooSmall, got {other:?}"),
    }
    // Too few steps to cover the interval is reported the same way.
    let few_steps = StepLimits { max_steps: 3, ..StepLimits::default() };
    assert!(matches!(
        integrate(decay, 0.0, Vector1::new(1.0), 100.0, &TIGHT, &few_steps, ignore),
        Err(Error::StepSizeTooSmall { .. })
    ));
    // An error from the right-hand side is passed on unchanged.
    let failing = |t: f64, _: &SVector<f64, 1>| -> Result<SVector<f64, 1>, Error> {
        if t > 0.5 {
            Err(Error::SingularMatrix)
        } else {
            Ok(Vector1::new(1.0))
        }
    };
    assert_eq!(
        integrate(failing, 0.0, Vector1::new(0.0), 1.0, &TIGHT, &StepLimits::default(), ignore),
        Err(Error::SingularMatrix)
    );
    // Output times must be non-empty, finite and non-decreasing.
    let oscillator = Oscillator { mass: 1.0, damping: 0.0, stiffness: 1.0 };
    let input = Vector1::new(0.0);
    assert!(matches!(
        states_at(|t, x| oscillator.rhs(t, x, &input), Vector2::zeros(), &[], &TIGHT, &StepLimits::default()),
        Err(Error::InvalidArgument(_))
    ));
    assert!(matches!(
        states_at(
            |t, x| oscillator.rhs(t, x, &input),
            Vector2::zeros(),
            &[0.0, 2.0, 1.0],
            &TIGHT,
            &StepLimits::default()
        ),
        Err(Error::InvalidArgument(_))
    ));
    assert_eq!(
        states_at(
            |t, x| oscillator.rhs(t, x, &input),
            Vector2::zeros(),
            &[0.0, f64::NAN],
            &TIGHT,
            &StepLimits::default()
        ),
        Err(Error::NonFinite { what: "an output time" })
    );
}

#[test]
fn integration_over_an_empty_interval_observes_the_initial_point() {
    let mut observed = Vec::new();
    let stats = integrate(
        |_, x: &SVector<f64, 1>| Ok(-x),
        1.0,
        Vector1::new(2.0),
        1.0,
        &TIGHT,
        &StepLimits::default(),
        |t, x| observed.push((t, x[0])),
    )
    .expect("integration");
    assert_eq!(observed, vec![(1.0, 2.0)]);
    assert_eq!(stats.accepted_steps, 0);
}

/// The cost of an explicit (RKV65e) run, by [`Method::Automatic`] on a problem that is not
/// stiff: each attempt evaluates 8 new stages (the ninth is the next step's first), each
/// accepted step one more for its continuous output, the start at most 4 (the initial
/// derivative, the step-size heuristic's and the method's own), and each stiffness check
/// differences the Jacobian (`N + 1`).
fn assert_explicit_cost<const N: usize>(stats: &IntegrationStats) {
    let attempts = stats.accepted_steps + stats.rejected_steps;
    let steps = 8 * attempts + stats.accepted_steps;
    let checks = stats.accepted_steps / STIFFNESS_CHECK_INTERVAL;
    assert!((steps..=steps + 4 + checks * (N + 1)).contains(&stats.rhs_evaluations), "{stats:?}");
    assert_eq!(stats.stiff_from, None);
    assert_eq!(stats.jacobian_evaluations, 0);
}

#[test]
fn a_long_integration_costs_nine_evaluations_a_step() {
    // Steps of at most 0.002 over 20 periods are over 60 000 steps; every one costs the same
    // and the solution follows cos t.
    let limits = StepLimits { max_step: 0.002, ..StepLimits::default() };
    let t_end = 20.0 * TAU;
    let (mut observations, mut last_time, mut last_state) = (0, f64::NAN, Vector2::zeros());
    let stats = integrate(
        |_, x: &SVector<f64, 2>| Ok(Vector2::new(x[1], -x[0])),
        0.0,
        Vector2::new(1.0, 0.0),
        t_end,
        &TIGHT,
        &limits,
        |t, x| {
            observations += 1;
            last_time = t;
            last_state = *x;
        },
    )
    .expect("integration");
    assert!(stats.accepted_steps > 60_000, "{stats:?}");
    assert_eq!(observations, stats.accepted_steps + 1);
    assert_eq!(last_time, t_end);
    assert_explicit_cost::<2>(&stats);
    assert_close(last_state[0], t_end.cos(), 1e-9);
    assert_close(last_state[1], -t_end.sin(), 1e-9);
}

// Unforced second-order systems.

#[test]
fn second_order_state_matrix_of_a_two_mass_chain_matches_closed_form() {
    // Wall — k1 — m1 — k2 — m2 with dampers c1, c2 alongside the springs:
    // −M⁻¹K = [[−(k1 + k2)/m1, k2/m1], [k2/m2, −k2/m2]] and likewise for C.
    let (m1, m2, k1, k2, c1, c2) = (2.0, 4.0, 6.0, 8.0, 0.2, 0.4);
    let mass = Matrix2::new(m1, 0.0, 0.0, m2);
    let stiffness = Matrix2::new(k1 + k2, -k2, -k2, k2);
    let damping = Matrix2::new(c1 + c2, -c2, -c2, c2);
    let a = second_order_state_matrix::<2, 4>(&mass, &damping, &stiffness).expect("state matrix");
    #[rustfmt::skip]
    let expected = Matrix4::new(
        0.0, 0.0, 1.0, 0.0,
        0.0, 0.0, 0.0, 1.0,
        -(k1 + k2) / m1, k2 / m1, -(c1 + c2) / m1, c2 / m1,
        k2 / m2, -k2 / m2, c2 / m2, -c2 / m2,
    );
    for (actual, expected) in a.iter().zip(expected.iter()) {
        assert_close(*actual, *expected, 1e-14);
    }
}

#[test]
fn second_order_characteristic_polynomial_matches_the_expanded_determinant() {
    // For two degrees of freedom det(Mλ² + Cλ + K) = (m₁₁λ² + c₁₁λ + k₁₁)(m₂₂λ² + c₂₂λ + k₂₂)
    // − (m₁₂λ² + c₁₂λ + k₁₂)(m₂₁λ² + c₂₁λ + k₂₁), expanded by powers of λ. The damping has a
    // skew (gyroscopic) part and the stiffness is unsymmetric, as in a spinning system.
    let mass = Matrix2::new(2.0, 0.5, 0.5, 1.0);
    let damping = Matrix2::new(0.3, 2.0, -2.0, 0.1);
    let stiffness = Matrix2::new(5.0, -1.0, -1.5, 3.0);
    let (m, c, k) = (mass, damping, stiffness);
    let expected = [
        m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)],
        m[(0, 0)] * c[(1, 1)] + c[(0, 0)] * m[(1, 1)] - m[(0, 1)] * c[(1, 0)] - c[(0, 1)] * m[(1, 0)],
        m[(0, 0)] * k[(1, 1)] + c[(0, 0)] * c[(1, 1)] + k[(0, 0)] * m[(1, 1)]
            - m[(0, 1)] * k[(1, 0)]
            - c[(0, 1)] * c[(1, 0)]
            - k[(0, 1)] * m[(1, 0)],
        c[(0, 0)] * k[(1, 1)] + k[(0, 0)] * c[(1, 1)] - c[(0, 1)] * k[(1, 0)] - k[(0, 1)] * c[(1, 0)],
        k[(0, 0)] * k[(1, 1)] - k[(0, 1)] * k[(1, 0)],
    ];
    let coefficients = second_order_characteristic_polynomial::<2, 4>(&mass, &damping, &stiffness).expect("polynomial");
    assert_all_close(&coefficients, &expected, 1e-13);
    // One degree of freedom gives back m λ² + c λ + k.
    let single =
        second_order_characteristic_polynomial::<1, 2>(&Matrix1::new(2.0), &Matrix1::new(4.0), &Matrix1::new(50.0))
            .expect("one degree of freedom");
    assert_all_close(&single, &[2.0, 4.0, 50.0], 1e-13);
}

#[test]
fn second_order_functions_report_bad_input() {
    let singular = Matrix2::new(1.0, 2.0, 2.0, 4.0);
    let identity = Matrix2::identity();
    assert_eq!(second_order_state_matrix::<2, 4>(&singular, &identity, &identity), Err(Error::SingularMatrix));
    assert_eq!(
        second_order_characteristic_polynomial::<2, 4>(&singular, &identity, &identity),
        Err(Error::SingularMatrix)
    );
    assert!(matches!(
        second_order_state_matrix::<2, 3>(&identity, &identity, &identity),
        Err(Error::InvalidArgument(_))
    ));
    let mut with_nan = identity;
    with_nan[(0, 1)] = f64::NAN;
    assert_eq!(
        second_order_characteristic_polynomial::<2, 4>(&identity, &with_nan, &identity),
        Err(Error::NonFinite { what: "the damping matrix" })
    );
}

// Totality: numeric failures are errors, never NaN or infinity in an `Ok`, and the singularity
// test of the linear solves does not depend on the units of the coordinates.

/// The non-finite values every entry point must reject.
const NON_FINITE: [f64; 3] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];

/// The error [`Error::NonFinite`] naming `what`, as a result of any type.
fn non_finite<T>(what: &'static str) -> Result<T, Error> {
    Err(Error::NonFinite { what })
}

/// Whether `result` is an [`Error::NonFinite`] error.
fn is_non_finite<T: std::fmt::Debug>(result: &Result<T, Error>) -> bool {
    matches!(result, Err(Error::NonFinite { .. }))
}

/// Two bodies on springs: a main body `m1` tied to the ground by `k1`, and a proof mass `m2` tied
/// to the main body by `k2`, undamped, with the input a force on the main body. The main body's
/// displacement is in metres, the proof mass's in units of `unit2` metres (1e-6 for
/// micrometres): with `x₂ = unit2 · x̃₂`, the matrices become `T M T`, `T K T` and `T B` for
/// `T = diag(1, unit2)`.
struct ProofMassChain {
    /// The main body's mass, kg.
    m1: f64,
    /// The proof mass, kg.
    m2: f64,
    /// The main body's spring to the ground, N/m.
    k1: f64,
    /// The spring between the bodies, N/m.
    k2: f64,
    /// The unit of the proof mass's coordinate, in metres.
    unit2: f64,
}

impl ProofMassChain {
    /// A 1000 kg body and a 1 g proof mass, with `k1/m1 ≈ 4 s⁻²` and `k2/m2 = 9 s⁻²`.
    fn with_unit(unit2: f64) -> ProofMassChain {
        ProofMassChain { m1: 1000.0, m2: 1e-3, k1: 4000.0, k2: 9e-3, unit2 }
    }

    /// `T M T` in the chosen units.
    fn mass(&self) -> Matrix2<f64> {
        Matrix2::new(self.m1, 0.0, 0.0, self.m2 * self.unit2 * self.unit2)
    }

    /// `T K T` in the chosen units, from `K = [[k1 + k2, −k2], [−k2, k2]]` in metres.
    fn stiffness(&self) -> Matrix2<f64> {
        let (k1, k2, unit) = (self.k1, self.k2, self.unit2);
        Matrix2::new(k1 + k2, -k2 * unit, -k2 * unit, k2 * unit * unit)
    }

    /// `T B` for the force on the main body.
    fn input(&self) -> SMatrix<f64, 2, 1> {
        SMatrix::<f64, 2, 1>::new(1.0, 0.0)
    }

    /// The squared natural frequencies, the roots of the characteristic equation
    /// `m1 m2 ω⁴ − (m1 k2 + m2 (k1 + k2)) ω² + k1 k2 = 0` (the smaller one from the product of the
    /// roots, to avoid cancellation).
    fn squared_frequencies(&self) -> (f64, f64) {
        let sum = (self.m1 * self.k2 + self.m2 * (self.k1 + self.k2)) / (self.m1 * self.m2);
        let product = self.k1 * self.k2 / (self.m1 * self.m2);
        let larger = 0.5 * (sum + (sum * sum - 4.0 * product).sqrt());
        (product / larger, larger)
    }

    /// The accelerations in metres, `ẍ₁ = (−(k1 + k2) x₁ + k2 x₂ + F)/m1` and
    /// `ẍ₂ = k2 (x₁ − x₂)/m2`, for displacements in metres.
    fn accelerations_in_metres(&self, x1: f64, x2: f64, force: f64) -> (f64, f64) {
        ((-(self.k1 + self.k2) * x1 + self.k2 * x2 + force) / self.m1, self.k2 * (x1 - x2) / self.m2)
    }
}

impl Linearized<2, 4, 1> for ProofMassChain {
    fn operating_point(&self) -> (SVector<f64, 2>, SVector<f64, 2>, SVector<f64, 1>) {
        (SVector::zeros(), SVector::zeros(), SVector::zeros())
    }
    fn linear_mass(&self) -> Matrix2<f64> {
        self.mass()
    }
    fn linear_damping(&self) -> Matrix2<f64> {
        Matrix2::zeros()
    }
    fn linear_stiffness(&self) -> Matrix2<f64> {
        self.stiffness()
    }
    fn linear_input(&self) -> SMatrix<f64, 2, 1> {
        self.input()
    }
}

impl Mechanical<2, 1> for ProofMassChain {
    fn mass_matrix(&self, _t: f64, _q: &SVector<f64, 2>, _u: &SVector<f64, 1>) -> Matrix2<f64> {
        self.mass()
    }
    fn mass_matrix_and_forcing(
        &self,
        _t: f64,
        q: &SVector<f64, 2>,
        _q_dot: &SVector<f64, 2>,
        u: &SVector<f64, 1>,
    ) -> (Matrix2<f64>, SVector<f64, 2>) {
        (self.mass(), self.input() * u - self.stiffness() * q)
    }
    fn kinetic_energy(&self, _t: f64, _q: &SVector<f64, 2>, q_dot: &SVector<f64, 2>, _u: &SVector<f64, 1>) -> f64 {
        0.5 * q_dot.dot(&(self.mass() * q_dot))
    }
    fn potential_energy(&self, _t: f64, q: &SVector<f64, 2>, _u: &SVector<f64, 1>) -> f64 {
        0.5 * q.dot(&(self.stiffness() * q))
    }
    fn dissipation(&self, _t: f64, _q: &SVector<f64, 2>, _q_dot: &SVector<f64, 2>, _u: &SVector<f64, 1>) -> f64 {
        0.0
    }
}

#[test]
fn state_matrix_is_the_same_in_metres_and_micrometres() {
    // The proof mass's coordinate in micrometres makes M = diag(1000, 1e-15): a pivot 1e-18 of
    // the largest entry, which a test relative to the largest entry calls singular. The system
    // is the same, so its eigenvalues are ±iω for the closed-form ω² of the characteristic
    // equation, and its input matrix is (0, 0, 1/m1, 0) in either unit.
    for unit2 in [1.0, 1e-6] {
        let chain = ProofMassChain::with_unit(unit2);
        let (small, large) = chain.squared_frequencies();
        let a = chain.state_matrix().expect("state matrix");
        let values = eigenvalues(&a).expect("eigenvalues");
        let expected = [-large.sqrt(), -small.sqrt(), small.sqrt(), large.sqrt()];
        assert_eq!(values.len(), 4);
        for (value, frequency) in values.iter().zip(expected) {
            assert_eq!(value.re, 0.0, "an undamped mode is neutral in unit {unit2}: {value}");
            assert_close(value.im, frequency, 1e-12);
        }
        let b = chain.input_matrix().expect("input matrix");
        assert_eq!(b, SMatrix::<f64, 4, 1>::new(0.0, 0.0, 1.0 / chain.m1, 0.0));
        // The same state matrix from the free functions.
        let (from_state_space, _) =
            state_space::<2, 4, 1>(&chain.mass(), &Matrix2::zeros(), &chain.stiffness(), &chain.input())
                .expect("state_space");
        assert_eq!(from_state_space, a);
        let unforced = second_order_state_matrix::<2, 4>(&chain.mass(), &Matrix2::zeros(), &chain.stiffness())
            .expect("second_order_state_matrix");
        assert_eq!(unforced, a);
        // The right-hand side at x₁ = 1 mm, x₂ = 2 µm, under a 3 N force, agrees with the closed
        // form (the proof mass's acceleration in its own unit) and with A x + B u.
        let (x1, x2, force) = (1e-3, 2e-6, 3.0);
        let (a1, a2) = chain.accelerations_in_metres(x1, x2, force);
        let state = SVector::<f64, 4>::new(x1, x2 / unit2, 0.0, 0.0);
        let x_dot = second_order_rhs::<2, 4, 1>(&chain, 0.0, &state, &Vector1::new(force)).expect("rhs");
        assert_eq!(x_dot[0], 0.0);
        assert_eq!(x_dot[1], 0.0);
        assert_close(x_dot[2], a1, 1e-12);
        assert_close(x_dot[3] * unit2, a2, 1e-12);
        let linear = a * state + b * force;
        assert_close(linear[2], a1, 1e-12);
        assert_close(linear[3] * unit2, a2, 1e-12);
    }
}

#[test]
fn solve_general_is_invariant_to_diagonal_scaling() {
    // A diagonal system solves to bᵢ / dᵢ, however far apart the dᵢ.
    let x = solve_general(Matrix2::new(1e-12, 0.0, 0.0, 1e12), &Vector2::new(3e-12, 5e12)).expect("diagonal");
    assert_close(x[0], 3.0, 1e-15);
    assert_close(x[1], 5.0, 1e-15);
    // A = D₁ G D₂ with G = [[2, 1], [1, 3]], D₁ = diag(2⁶⁰, 2⁻⁴⁰), D₂ = diag(2⁻³⁰, 2⁷⁰), so
    // A = [[2³¹, 2¹³⁰], [2⁻⁷⁰, 3·2³⁰]]. G z = c for z = (1, −1), c = (1, −2), so A x = D₁ c has the
    // solution x = D₂⁻¹ z = (2³⁰, −2⁻⁷⁰). Its largest entry is 2¹⁰⁰ times the others.
    let p = |exponent: i32| 2f64.powi(exponent);
    let a = Matrix2::new(p(31), p(130), p(-70), 3.0 * p(30));
    let x = solve_general(a, &Vector2::new(p(60), -2.0 * p(-40))).expect("two-sided scaling");
    assert_close(x[0] / p(30), 1.0, 1e-15);
    assert_close(x[1] / p(-70), -1.0, 1e-15);
    // The symmetric D B D with B = [[1, 1/8], [1/8, 1]] and D = diag(2⁵⁶, 1) is
    // [[2¹¹², 2⁵³], [2⁵³, 1]]; for x = (3·2⁻⁵⁶, −5), b = A x = (19·2⁵³, −4.625).
    let coupled = Matrix2::new(p(112), p(53), p(53), 1.0);
    let b = Vector2::new(19.0 * p(53), -4.625);
    for x in [solve_general(coupled, &b).expect("general"), solve_symmetric(coupled, &b).expect("symmetric")] {
        assert_close(x[0] / p(-56), 3.0, 1e-15);
        assert_close(x[1], -5.0, 1e-15);
    }
    // Rank-deficient matrices stay singular, however they are scaled: equal rows, a zero row, a
    // zero column, the rank-2 matrix [[1, 2, 3], [4, 5, 6], [7, 8, 9]], and diag(1e16, 1) ·
    // [[1, 1], [1, 1]] · diag(1e16, 1).
    let ones = Vector2::new(1.0, 1.0);
    for singular in [
        Matrix2::new(1.0, 1.0, 1.0, 1.0),
        Matrix2::new(1.0, 2.0, 0.0, 0.0),
        Matrix2::new(1.0, 0.0, 2.0, 0.0),
        Matrix2::new(1e32, 1e16, 1e16, 1.0),
        Matrix2::new(1e-12, 1e-12, 1e12, 1e12),
    ] {
        assert_eq!(solve_general(singular, &ones), Err(Error::SingularMatrix), "{singular}");
    }
    let rank_two = SMatrix::<f64, 3, 3>::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0);
    assert_eq!(solve_general(rank_two, &SVector::from([1.0, 1.0, 1.0])), Err(Error::SingularMatrix));
    let scaled_rank_two = SMatrix::<f64, 3, 3>::from_diagonal(&SVector::from([1e10, 1.0, 1e-10]))
        * rank_two
        * SMatrix::<f64, 3, 3>::from_diagonal(&SVector::from([1e-8, 1e5, 1.0]));
    assert_eq!(solve_general(scaled_rank_two, &SVector::from([1.0, 1.0, 1.0])), Err(Error::SingularMatrix));
    // A solution too large to represent is an error, not infinity: 1e-300 x = 1e10.
    assert_eq!(
        solve_general(Matrix1::new(1e-300), &Vector1::new(1e10)),
        Err(Error::NonFinite { what: "the solution" })
    );
}

#[test]
fn solve_symmetric_is_invariant_to_diagonal_scaling_and_total() {
    // Diagonal systems solve to bᵢ / dᵢ, positive definite or not: diag(1e16, 1) by Cholesky,
    // diag(1e16, −1) (indefinite) by LU, both equilibrated.
    let x = solve_symmetric(Matrix2::new(1e16, 0.0, 0.0, 1.0), &Vector2::new(3e16, 2.0)).expect("definite");
    assert_close(x[0], 3.0, 1e-15);
    assert_close(x[1], 2.0, 1e-15);
    let x = solve_symmetric(Matrix2::new(1e16, 0.0, 0.0, -1.0), &Vector2::new(2e16, 3.0)).expect("indefinite");
    assert_close(x[0], 2.0, 1e-15);
    assert_close(x[1], -3.0, 1e-15);
    // [[0.1, 0.3], [0.3, 0.9]] has proportional rows (the second is three times the first): it
    // is singular to working precision, although rounding leaves its Cholesky pivot at +1e-16.
    let proportional = Matrix2::new(0.1, 0.3, 0.3, 0.9);
    assert_eq!(solve_symmetric(proportional, &Vector2::new(1.0, 0.0)), Err(Error::SingularMatrix));
    assert_eq!(solve_symmetric(Matrix2::new(1.0, 1.0, 1.0, 1.0), &Vector2::new(1.0, 0.0)), Err(Error::SingularMatrix));
    assert_eq!(solve_symmetric(Matrix2::new(1.0, 0.0, 0.0, 0.0), &Vector2::new(1.0, 0.0)), Err(Error::SingularMatrix));
    // A positive definite system whose solution overflows: 1e-300 a = 1e300.
    assert_eq!(
        solve_symmetric(Matrix1::new(1e-300), &Vector1::new(1e300)),
        Err(Error::NonFinite { what: "the solution" })
    );
    for value in NON_FINITE {
        let mut matrix = Matrix2::identity();
        matrix[(1, 0)] = value;
        assert_eq!(solve_symmetric(matrix, &ones_2()), Err(Error::NonFinite { what: "the matrix" }));
        assert_eq!(solve_general(matrix, &ones_2()), Err(Error::NonFinite { what: "the matrix" }));
        let rhs = Vector2::new(1.0, value);
        assert_eq!(solve_symmetric(Matrix2::identity(), &rhs), Err(Error::NonFinite { what: "the right-hand side" }));
        assert_eq!(solve_general(Matrix2::identity(), &rhs), Err(Error::NonFinite { what: "the right-hand side" }));
    }
}

/// The vector (1, 1).
fn ones_2() -> Vector2<f64> {
    Vector2::new(1.0, 1.0)
}

/// A free body `m q̈ = u`: neither its mass matrix nor its forcing depends on `q`, `q̇` or `t`.
struct FreeBody {
    /// The mass.
    mass: f64,
    /// Whether `accelerations` is replaced by one that returns NaN, as a faulty hand-written
    /// implementation might.
    faulty: bool,
}

impl Mechanical<1, 1> for FreeBody {
    fn mass_matrix(&self, _t: f64, _q: &SVector<f64, 1>, _u: &SVector<f64, 1>) -> Matrix1<f64> {
        Matrix1::new(self.mass)
    }
    fn mass_matrix_and_forcing(
        &self,
        _t: f64,
        _q: &SVector<f64, 1>,
        _q_dot: &SVector<f64, 1>,
        u: &SVector<f64, 1>,
    ) -> (Matrix1<f64>, SVector<f64, 1>) {
        (Matrix1::new(self.mass), *u)
    }
    fn kinetic_energy(&self, _t: f64, _q: &SVector<f64, 1>, q_dot: &SVector<f64, 1>, _u: &SVector<f64, 1>) -> f64 {
        0.5 * self.mass * q_dot[0] * q_dot[0]
    }
    fn potential_energy(&self, _t: f64, _q: &SVector<f64, 1>, _u: &SVector<f64, 1>) -> f64 {
        0.0
    }
    fn dissipation(&self, _t: f64, _q: &SVector<f64, 1>, _q_dot: &SVector<f64, 1>, _u: &SVector<f64, 1>) -> f64 {
        0.0
    }
    fn accelerations(
        &self,
        t: f64,
        q: &SVector<f64, 1>,
        q_dot: &SVector<f64, 1>,
        u: &SVector<f64, 1>,
    ) -> Result<SVector<f64, 1>, Error> {
        if self.faulty {
            return Ok(Vector1::new(f64::NAN));
        }
        let (mass_matrix, forcing) = self.mass_matrix_and_forcing(t, q, q_dot, u);
        solve_symmetric(mass_matrix, &forcing)
    }
}

#[test]
fn second_order_rhs_rejects_non_finite_time_state_input_and_accelerations() {
    // m q̈ = u with m = 2 and u = 6: ẋ = (q̇, u/m) = (5, 3) at q = 1, q̇ = 5.
    let body = FreeBody { mass: 2.0, faulty: false };
    let x_dot = second_order_rhs::<1, 2, 1>(&body, 0.0, &Vector2::new(1.0, 5.0), &Vector1::new(6.0)).expect("rhs");
    assert_eq!(x_dot[0], 5.0);
    assert_close(x_dot[1], 3.0, 1e-15);
    for value in NON_FINITE {
        // Nothing of the body depends on t, q or q̇, so only a check of the inputs catches these.
        assert_eq!(
            second_order_rhs::<1, 2, 1>(&body, value, &Vector2::new(1.0, 5.0), &Vector1::new(6.0)),
            Err(Error::NonFinite { what: "the time" })
        );
        assert_eq!(
            second_order_rhs::<1, 2, 1>(&body, 0.0, &Vector2::new(value, 5.0), &Vector1::new(6.0)),
            Err(Error::NonFinite { what: "the state" })
        );
        assert_eq!(
            second_order_rhs::<1, 2, 1>(&body, 0.0, &Vector2::new(1.0, value), &Vector1::new(6.0)),
            Err(Error::NonFinite { what: "the state" })
        );
        assert_eq!(
            second_order_rhs::<1, 2, 1>(&body, 0.0, &Vector2::new(1.0, 5.0), &Vector1::new(value)),
            Err(Error::NonFinite { what: "the input" })
        );
        // The default accelerations reject a non-finite mass matrix or forcing.
        assert!(is_non_finite(&FreeBody { mass: value, faulty: false }.accelerations(
            0.0,
            &Vector1::new(0.0),
            &Vector1::new(0.0),
            &Vector1::new(1.0)
        )));
        assert!(is_non_finite(&body.accelerations(0.0, &Vector1::new(0.0), &Vector1::new(0.0), &Vector1::new(value))));
    }
    // A hand-written `accelerations` that returns NaN in an `Ok` is caught.
    let faulty = FreeBody { mass: 2.0, faulty: true };
    assert_eq!(
        second_order_rhs::<1, 2, 1>(&faulty, 0.0, &Vector2::new(1.0, 5.0), &Vector1::new(6.0)),
        Err(Error::NonFinite { what: "the accelerations" })
    );
    // A singular mass matrix is an error, and so is an acceleration too large to represent:
    // 1e-300 q̈ = 1e300.
    let massless = FreeBody { mass: 0.0, faulty: false };
    assert_eq!(
        second_order_rhs::<1, 2, 1>(&massless, 0.0, &Vector2::new(0.0, 0.0), &Vector1::new(1.0)),
        Err(Error::SingularMatrix)
    );
    let feather = FreeBody { mass: 1e-300, faulty: false };
    assert_eq!(
        second_order_rhs::<1, 2, 1>(&feather, 0.0, &Vector2::new(0.0, 0.0), &Vector1::new(1e300)),
        Err(Error::NonFinite { what: "the solution" })
    );
}

#[test]
fn first_order_accelerations_are_finite_and_unit_invariant() {
    // For diagonal matrices the expansion is componentwise:
    // aᵢ = f₀ᵢ/m₀ᵢ + (f₁ᵢ − m₁ᵢ f₀ᵢ/m₀ᵢ)/m₀ᵢ. With m₀ = (1e16, 1), m₁ = (1e13, 1e-3),
    // f₀ = (2e16, 4), f₁ = (1e14, 1e-2): a = (2 + (1e14 − 2e13)/1e16, 4 + (1e-2 − 4e-3)).
    let a = first_order_accelerations(
        Matrix2::new(1e16, 0.0, 0.0, 1.0),
        &Matrix2::new(1e13, 0.0, 0.0, 1e-3),
        &Vector2::new(2e16, 4.0),
        &Vector2::new(1e14, 1e-2),
    )
    .expect("accelerations");
    assert_close(a[0], 2.0 + 8e13 / 1e16, 1e-15);
    assert_close(a[1], 4.0 + 6e-3, 1e-15);
    // Accelerations too large to represent are an error: m₀ = 1, f₀ = 1.5e308 and m₁ = −1,
    // f₁ = 0 give a = 1.5e308 + 1.5e308, beyond f64::MAX.
    assert_eq!(
        first_order_accelerations(Matrix1::new(1.0), &Matrix1::new(-1.0), &Vector1::new(1.5e308), &Vector1::new(0.0)),
        Err(Error::NonFinite { what: "the accelerations" })
    );
    for value in NON_FINITE {
        let (one, zero) = (Matrix1::new(1.0), Vector1::new(0.0));
        let (bad_matrix, bad_vector) = (Matrix1::new(value), Vector1::new(value));
        assert_eq!(
            first_order_accelerations(bad_matrix, &one, &zero, &zero),
            Err(Error::NonFinite { what: "the zeroth-order mass matrix" })
        );
        assert_eq!(
            first_order_accelerations(one, &bad_matrix, &zero, &zero),
            Err(Error::NonFinite { what: "the first-order mass matrix" })
        );
        assert_eq!(
            first_order_accelerations(one, &one, &bad_vector, &zero),
            Err(Error::NonFinite { what: "the zeroth-order forcing" })
        );
        assert_eq!(
            first_order_accelerations(one, &one, &zero, &bad_vector),
            Err(Error::NonFinite { what: "the first-order forcing" })
        );
    }
}

#[test]
fn linear_models_reject_non_finite_matrices() {
    for value in NON_FINITE {
        let (identity, zero) = (Matrix2::identity(), Matrix2::zeros());
        let mut bad = identity;
        bad[(0, 1)] = value;
        let input = SMatrix::<f64, 2, 1>::new(1.0, 0.0);
        let bad_input = SMatrix::<f64, 2, 1>::new(1.0, value);
        let state = |m: &Matrix2<f64>, c: &Matrix2<f64>, k: &Matrix2<f64>, b: &SMatrix<f64, 2, 1>| {
            state_space::<2, 4, 1>(m, c, k, b)
        };
        assert_eq!(state(&bad, &zero, &identity, &input), Err(Error::NonFinite { what: "the mass matrix" }));
        assert_eq!(state(&identity, &bad, &identity, &input), Err(Error::NonFinite { what: "the damping matrix" }));
        assert_eq!(state(&identity, &zero, &bad, &input), Err(Error::NonFinite { what: "the stiffness matrix" }));
        assert_eq!(state(&identity, &zero, &identity, &bad_input), Err(Error::NonFinite { what: "the input matrix" }));
        assert!(is_non_finite(&second_order_state_matrix::<2, 4>(&identity, &zero, &bad)));
        assert!(is_non_finite(&second_order_characteristic_polynomial::<2, 4>(&bad, &zero, &identity)));
        // The trait's default methods, on a chain whose proof mass is NaN or infinite.
        let chain = ProofMassChain { m2: value, ..ProofMassChain::with_unit(1.0) };
        assert!(is_non_finite(&chain.state_matrix()));
        assert!(is_non_finite(&chain.input_matrix()));
        assert!(is_non_finite(&chain.accelerations(0.0, &Vector2::zeros(), &Vector2::zeros(), &Vector1::new(1.0))));
    }
}

#[test]
fn harmonic_responses_are_invariant_to_units() {
    // Uncoupled coordinates with masses 1e16 and 1: qᵢ = fᵢ / (kᵢ − ω² mᵢ + iω cᵢ), with
    // Z = diag(4e16 + 2e15 i, 6 + 0.3 i) at ω = 1.
    let mass = Matrix2::new(1e16, 0.0, 0.0, 1.0);
    let damping = Matrix2::new(2e15, 0.0, 0.0, 0.3);
    let stiffness = Matrix2::new(5e16, 0.0, 0.0, 7.0);
    let force = Vector2::new(Complex::new(3e16, 0.0), Complex::new(0.0, 2.0));
    let response = harmonic_response_to_force(&mass, &damping, &stiffness, &force, 1.0).expect("response");
    assert_complex_close(response[0], Complex::new(3e16, 0.0) / Complex::new(4e16, 2e15), 1e-15);
    assert_complex_close(response[1], Complex::new(0.0, 2.0) / Complex::new(6.0, 0.3), 1e-15);
    // The proof-mass chain is a tuned absorber: driven at ω² = k2/m2 = 9 the main body stands
    // still and the proof mass moves by −F/k2 metres, which is −F/(k2 · 1e-6) micrometres. The
    // proof mass's dynamic stiffness k2 − ω²m2 vanishes only to rounding, and the response is
    // sensitive to it by a factor |k1 + k2 − ω²m1| / k2 ≈ 6e5, hence a tolerance of 1e-9.
    for unit2 in [1.0, 1e-6] {
        let chain = ProofMassChain::with_unit(unit2);
        let force = 2.0;
        let frequency = 3.0;
        let expected = -force / chain.k2 / unit2;
        let response = harmonic_response(
            &chain.mass(),
            &Matrix2::zeros(),
            &chain.stiffness(),
            &chain.input(),
            &Vector1::new(Complex::new(force, 0.0)),
            frequency,
        )
        .expect("absorber response");
        assert!(response[0].norm() < 1e-12, "the main body moves in unit {unit2}: {}", response[0]);
        assert_complex_close(response[1] / expected, Complex::new(1.0, 0.0), 1e-9);
        let cos_sin = harmonic_response_to_cos_sin(
            &chain.mass(),
            &Matrix2::zeros(),
            &chain.stiffness(),
            &Vector2::new(force, 0.0),
            &Vector2::zeros(),
            frequency,
        )
        .expect("cos/sin response");
        assert_complex_close(cos_sin[1] / expected, Complex::new(1.0, 0.0), 1e-9);
        let transfer = transfer_matrix(&chain.mass(), &Matrix2::zeros(), &chain.stiffness(), &chain.input(), frequency)
            .expect("transfer matrix");
        assert_complex_close(transfer[(1, 0)] * force / expected, Complex::new(1.0, 0.0), 1e-9);
    }
}

#[test]
fn harmonic_responses_reject_every_non_finite_argument() {
    let (mass, damping, stiffness) = (Matrix2::identity(), Matrix2::zeros(), Matrix2::identity() * 4.0);
    let input = SMatrix::<f64, 2, 1>::new(1.0, 0.0);
    let force = Vector2::new(Complex::new(1.0, 0.0), Complex::new(0.0, 0.0));
    for value in NON_FINITE {
        let mut bad = Matrix2::identity();
        bad[(1, 1)] = value;
        assert_eq!(dynamic_stiffness(&bad, &damping, &stiffness, 1.0), non_finite("the mass matrix"));
        assert_eq!(dynamic_stiffness(&mass, &bad, &stiffness, 1.0), non_finite("the damping matrix"));
        assert_eq!(dynamic_stiffness(&mass, &damping, &bad, 1.0), non_finite("the stiffness matrix"));
        assert_eq!(dynamic_stiffness(&mass, &damping, &stiffness, value), non_finite("the angular frequency"));
        let bad_force = Vector2::new(Complex::new(1.0, 0.0), Complex::new(0.0, value));
        assert_eq!(
            harmonic_response_to_force(&mass, &damping, &stiffness, &bad_force, 1.0),
            non_finite("the force amplitude")
        );
        assert_eq!(harmonic_response_to_force(&bad, &damping, &stiffness, &force, 1.0), non_finite("the mass matrix"));
        let (cos_part, bad_part) = (Vector2::new(1.0, 0.0), Vector2::new(value, 0.0));
        assert_eq!(
            harmonic_response_to_cos_sin(&mass, &damping, &stiffness, &bad_part, &cos_part, 1.0),
            non_finite("the cosine part of the force")
        );
        assert_eq!(
            harmonic_response_to_cos_sin(&mass, &damping, &stiffness, &cos_part, &bad_part, 1.0),
            non_finite("the sine part of the force")
        );
        let bad_input = SMatrix::<f64, 2, 1>::new(value, 0.0);
        let amplitude = Vector1::new(Complex::new(1.0, 0.0));
        assert_eq!(
            harmonic_response(&mass, &damping, &stiffness, &bad_input, &amplitude, 1.0),
            non_finite("the input matrix")
        );
        assert_eq!(
            harmonic_response(&mass, &damping, &stiffness, &input, &Vector1::new(Complex::new(0.0, value)), 1.0),
            non_finite("the input amplitude")
        );
        assert_eq!(transfer_matrix(&mass, &damping, &stiffness, &bad_input, 1.0), non_finite("the input matrix"));
        assert_eq!(transfer_matrix(&mass, &damping, &bad, &input, 1.0), non_finite("the stiffness matrix"));
    }
    // ω² M overflowing makes the dynamic stiffness non-finite, and a response too large to
    // represent is an error: (K − ω² M) q = 1e300 with K − ω² M = 1e-300.
    assert_eq!(
        dynamic_stiffness(&mass, &damping, &stiffness, 1e200),
        Err(Error::NonFinite { what: "the dynamic stiffness" })
    );
    assert_eq!(
        harmonic_response_to_force(
            &Matrix1::new(0.0),
            &Matrix1::zeros(),
            &Matrix1::new(1e-300),
            &Vector1::new(Complex::new(1e300, 0.0)),
            1.0
        ),
        Err(Error::NonFinite { what: "the response" })
    );
}

#[test]
fn analysis_rejects_every_non_finite_argument_and_result() {
    for value in NON_FINITE {
        let mut matrix = oscillator_matrix(1.0, 1.0, 1.0);
        matrix[(0, 0)] = value;
        let dynamic = DMatrix::from_column_slice(2, 2, matrix.as_slice());
        assert_eq!(eigenvalues(&matrix), non_finite("the matrix"));
        assert_eq!(eigenvalues_dynamic(&dynamic), non_finite("the matrix"));
        assert_eq!(modal_analysis(&matrix), non_finite("the matrix"));
        assert_eq!(modal_analysis_dynamic(&dynamic), non_finite("the matrix"));
        assert_eq!(characteristic_polynomial_of(&matrix), non_finite("the matrix"));
        assert_eq!(characteristic_polynomial_of_dynamic(&dynamic), non_finite("the matrix"));
        let roots = [Complex::new(-1.0, value), Complex::new(-1.0, -value)];
        assert_eq!(modes_from_eigenvalues(&roots), non_finite("an eigenvalue"));
        assert_eq!(characteristic_polynomial(&roots), non_finite("an eigenvalue"));
        assert_eq!(characteristic_polynomial(&[Complex::new(value, 0.0)]), non_finite("an eigenvalue"));
        let coefficients = [1.0, 2.0, value];
        assert_eq!(hurwitz_determinants(&coefficients), non_finite("a coefficient of the polynomial"));
        assert_eq!(routh_hurwitz(&coefficients), non_finite("a coefficient of the polynomial"));
        assert_eq!(unstable_root_count(&coefficients), non_finite("a coefficient of the polynomial"));
    }
    // A 1×1 matrix is its own eigenvalue, and the empty product of (λ − λᵢ) is 1.
    assert_eq!(eigenvalues(&Matrix1::new(-3.0)), Ok(vec![Complex::new(-3.0, 0.0)]));
    assert_eq!(modal_analysis(&Matrix1::new(-3.0)), Ok(vec![Mode::new(Complex::new(-3.0, 0.0))]));
    // (λ − 1e200)² = λ² − 2e200 λ + 1e400: the constant coefficient overflows.
    let large = [Complex::new(1e200, 0.0), Complex::new(1e200, 0.0)];
    assert_eq!(
        characteristic_polynomial(&large),
        Err(Error::NonFinite { what: "a coefficient of the characteristic polynomial" })
    );
    // λ = 1.5e308 (1 ± i) has |λ| = 2.1e308 > f64::MAX: the natural frequency overflows, both
    // from the eigenvalues and from the matrix [[σ, ω], [−ω, σ]] that has them.
    let huge = 1.5e308;
    assert_eq!(
        modes_from_eigenvalues(&[Complex::new(huge, huge), Complex::new(huge, -huge)]),
        Err(Error::NonFinite { what: "a natural frequency" })
    );
    assert_eq!(
        modal_analysis(&Matrix2::new(huge, huge, -huge, huge)),
        Err(Error::NonFinite { what: "a natural frequency" })
    );
}

#[test]
fn mode_times_that_overflow_are_absent() {
    // A decay rate of 1e-320 (subnormal) has a time constant 1e320 and a halving time 0.69e320,
    // both beyond f64::MAX; likewise a growth rate's doubling time, and the period 2π/1e-320.
    let slow = Mode::new(Complex::new(-1e-320, 0.0));
    assert_eq!(slow.time_constant(1.0), None);
    assert_eq!(slow.time_to_half(1.0), None);
    assert_eq!(Mode::new(Complex::new(1e-320, 0.0)).time_to_double(1.0), None);
    let slow_oscillation = Mode::new(Complex::new(-1.0, 1e-320));
    assert_eq!(slow_oscillation.kind, ModeKind::Oscillatory);
    assert_eq!(slow_oscillation.period(1.0), None);
    // A representable time in too small a unit overflows too: a period of 2π in units of 1e-308.
    let unit_frequency = Mode::new(Complex::new(-0.5, 1.0));
    assert_close(unit_frequency.period(1.0).expect("period"), TAU, 1e-15);
    assert_eq!(unit_frequency.period(1e-308), None);
}

#[test]
fn hurwitz_determinants_of_extreme_coefficients() {
    // c (s³ + 2s² + 3s + 1) has Δ₁ = 2c, Δ₂ = (2·3 − 1·1) c² = 5c² and Δ₃ = 1·Δ₂ · c = 5c³, all
    // positive: stable, whatever c > 0.
    let scaled = |c: f64| [c, 2.0 * c, 3.0 * c, c];
    // With c³ = 2e307, Δ₃ = 1e308 is representable but Hadamard's bound on it (≈ 3e308) is not.
    let c = 2e307_f64.cbrt();
    let result = routh_hurwitz(&scaled(c)).expect("Routh–Hurwitz of large coefficients");
    let expected = [2.0 * c, 5.0 * c * c, 5.0 * c * c * c];
    for (determinant, expected) in result.hurwitz_determinants.iter().zip(expected) {
        assert_close(determinant / expected, 1.0, 1e-13);
    }
    assert!(result.stable);
    assert_eq!(result.unstable_root_count, Some(0));
    // With c = 1e-120, Δ₃ = 5e-360 underflows to zero, but keeps its sign for the verdict.
    let tiny = routh_hurwitz(&scaled(1e-120)).expect("Routh–Hurwitz of tiny coefficients");
    assert_close(tiny.hurwitz_determinants[1] / 5e-240, 1.0, 1e-13);
    assert!(tiny.stable);
    assert_eq!(tiny.unstable_root_count, Some(0));
    // s³ + 1e200 s² + 1e200 s + 1e200: Δ₂ = 1e400 − 1e200 is beyond f64::MAX, an error rather than
    // infinity or a flushed zero.
    let overflowing = [1.0, 1e200, 1e200, 1e200];
    assert_eq!(hurwitz_determinants(&overflowing), Err(Error::NonFinite { what: "a Hurwitz determinant" }));
    assert_eq!(routh_hurwitz(&overflowing), Err(Error::NonFinite { what: "a Hurwitz determinant" }));
}

#[test]
fn routh_array_of_extreme_coefficients() {
    // s³ + 1e300 s² + 1e300 s + 1 is stable (a₁a₂ = 1e600 > a₀a₃ = 1): its Routh column is
    // 1, 1e300, 1e300 − 1e-300, 1, with no sign change. Forming a₁a₂ = 1e600 on the way would
    // overflow.
    assert_eq!(unstable_root_count(&[1.0, 1e300, 1e300, 1.0]), Ok(Some(0)));
    // s³ + 1e300 s² + 1e-300 s + 1: a₁a₂ − a₀a₃ = 1 − 1 = 0 at the rounding level, a pair on the
    // imaginary axis: undetermined.
    assert_eq!(unstable_root_count(&[1.0, 1e300, 1e-300, 1.0]), Ok(None));
    // 1e-300 (s³ + s² + 2s + 8): the column of s³ + s² + 2s + 8 (1, 1, −6, 8) scaled by 1e-300,
    // so two sign changes, whatever the common scale.
    assert_eq!(unstable_root_count(&[1e-300, 1e-300, 2e-300, 8e-300]), Ok(Some(2)));
    assert_eq!(unstable_root_count(&[1e300, 1e300, 2e300, 8e300]), Ok(Some(2)));
}

#[test]
fn integration_reports_a_right_hand_side_that_stays_non_finite() {
    let ignore = |_: f64, _: &SVector<f64, 1>| {};
    // ẋ = 1 until t = 0.5 and NaN after: no step size gets past t = 0.5, so the integration
    // reports the non-finite derivative there, not a step-size failure.
    let nan_after_half = |t: f64, _: &SVector<f64, 1>| -> Result<SVector<f64, 1>, Error> {
        Ok(Vector1::new(if t > 0.5 { f64::NAN } else { 1.0 }))
    };
    match integrate(nan_after_half, 0.0, Vector1::new(0.0), 1.0, &TIGHT, &StepLimits::default(), ignore) {
        Err(Error::NonFiniteDerivative { t }) => assert!((t - 0.5).abs() < 1e-6, "stopped at t = {t}"),
        other => panic!("expected NonFiniteDerivative, got {other:?}"),
    }
    let infinite_after_half = |t: f64, _: &SVector<f64, 1>| -> Result<SVector<f64, 1>, Error> {
        Ok(Vector1::new(if t > 0.5 { f64::INFINITY } else { 1.0 }))
    };
    assert!(matches!(
        states_at(infinite_after_half, Vector1::new(0.0), &[0.0, 0.25, 1.0], &TIGHT, &StepLimits::default()),
        Err(Error::NonFiniteDerivative { .. })
    ));
    // The same when the step budget runs out while the stages are non-finite (a first step
    // to 0.4, and the next ones rejected beyond 0.5).
    let few_steps = StepLimits { max_steps: 3, initial_step: Some(0.4), ..StepLimits::default() };
    assert!(matches!(
        integrate(nan_after_half, 0.0, Vector1::new(0.0), 1.0, &TIGHT, &few_steps, ignore),
        Err(Error::NonFiniteDerivative { .. })
    ));
    // A derivative that is infinite at the initial point.
    let infinite = |_: f64, _: &SVector<f64, 1>| -> Result<SVector<f64, 1>, Error> { Ok(Vector1::new(f64::INFINITY)) };
    assert_eq!(
        integrate(infinite, 2.0, Vector1::new(1.0), 3.0, &TIGHT, &StepLimits::default(), ignore),
        Err(Error::NonFiniteDerivative { t: 2.0 })
    );
}

#[test]
fn integration_steps_around_non_finite_stages() {
    // ẋ = v, v̇ = −x from (1, 0) is x = cos t. Outside |x| ≤ 1.5, where the solution never goes,
    // one right-hand side is NaN and the other a huge 1e308 (whose stage states overflow), and
    // both refuse a state that is not finite. A first step of 10 leaves the region; the
    // integration retries with shorter steps, never asks about an overflowed state, and follows
    // the closed form.
    let nan_outside = |_: f64, x: &SVector<f64, 2>| -> Result<SVector<f64, 2>, Error> {
        if !x.iter().all(|value| value.is_finite()) {
            return Err(Error::InvalidArgument("asked about a non-finite state".to_owned()));
        }
        Ok(if x[0].abs() > 1.5 { Vector2::new(f64::NAN, f64::NAN) } else { Vector2::new(x[1], -x[0]) })
    };
    let huge_outside = |_: f64, x: &SVector<f64, 2>| -> Result<SVector<f64, 2>, Error> {
        if !x.iter().all(|value| value.is_finite()) {
            return Err(Error::InvalidArgument("asked about a non-finite state".to_owned()));
        }
        Ok(if x[0].abs() > 1.5 { Vector2::new(1e308, 1e308) } else { Vector2::new(x[1], -x[0]) })
    };
    follows_cosine_from_a_long_first_step(nan_outside);
    follows_cosine_from_a_long_first_step(huge_outside);
}

/// Integrates `ẋ = rhs(t, x)` from (1, 0) to t = 20 with a first step of 10, and checks that the
/// integration rejected steps, observed only finite states and ended at (cos 20, −sin 20).
fn follows_cosine_from_a_long_first_step(rhs: impl FnMut(f64, &SVector<f64, 2>) -> Result<SVector<f64, 2>, Error>) {
    let limits = StepLimits { initial_step: Some(10.0), ..StepLimits::default() };
    let mut final_state = Vector2::new(f64::NAN, f64::NAN);
    let stats = integrate(rhs, 0.0, Vector2::new(1.0, 0.0), 20.0, &TIGHT, &limits, |_, x| {
        assert!(x.iter().all(|value| value.is_finite()));
        final_state = *x;
    })
    .expect("integration");
    assert!(stats.rejected_steps > 0);
    assert_close(final_state[0], 20.0_f64.cos(), 1e-9);
    assert_close(final_state[1], -(20.0_f64.sin()), 1e-9);
}

#[test]
fn integration_rejects_every_non_finite_argument() {
    let decay = |_: f64, x: &SVector<f64, 1>| -> Result<SVector<f64, 1>, Error> { Ok(-x) };
    let ignore = |_: f64, _: &SVector<f64, 1>| {};
    let limits = StepLimits::default();
    let oscillator = Oscillator { mass: 1.0, damping: 0.0, stiffness: 1.0 };
    for value in NON_FINITE {
        let one = Vector1::new(1.0);
        assert_eq!(
            integrate(decay, value, one, 1.0, &TIGHT, &StepLimits::default(), ignore),
            non_finite("the initial time")
        );
        assert_eq!(
            integrate(decay, 0.0, Vector1::new(value), 1.0, &TIGHT, &StepLimits::default(), ignore),
            non_finite("the initial state")
        );
        assert_eq!(
            integrate(decay, 0.0, one, value, &TIGHT, &StepLimits::default(), ignore),
            non_finite("the end time")
        );
        assert_eq!(integrate(decay, 0.0, one, value, &TIGHT, &limits, ignore), non_finite("the end time"));
        assert_eq!(states_at(decay, one, &[value, 1.0], &TIGHT, &limits), non_finite("an output time"));
        assert_eq!(states_at(decay, one, &[0.0, value], &TIGHT, &limits), non_finite("an output time"));
        assert_eq!(
            states_at(decay, Vector1::new(value), &[0.0, 1.0], &TIGHT, &limits),
            non_finite("the initial state")
        );
        assert_eq!(
            every_step(|t, x| oscillator.rhs(t, x, &Vector1::new(0.0)), 0.0, Vector2::new(value, 0.0), 1.0, &TIGHT),
            non_finite("the initial state")
        );
    }
}

#[test]
fn error_messages_are_lowercase_without_a_period() {
    // The crate's style: a message starts in lower case and has no trailing period.
    for error in [
        Error::SingularMatrix,
        Error::NonFinite { what: "the mass matrix" },
        Error::NonFiniteDerivative { t: 0.5 },
        Error::NoConvergence,
        Error::StepSizeTooSmall { t: 1.0 },
        Error::InvalidArgument("max_steps must be positive".to_owned()),
    ] {
        let message = error.to_string();
        assert!(message.starts_with(|c: char| c.is_lowercase()), "{message}");
        assert!(!message.ends_with('.'), "{message}");
    }
    assert_eq!(Error::NonFinite { what: "the mass matrix" }.to_string(), "the mass matrix is NaN or infinite");
    assert_eq!(
        Error::NonFiniteDerivative { t: 0.5 }.to_string(),
        "the right-hand side is NaN or infinite near t = 0.5"
    );
}

#[test]
fn polynomial_roots_match_closed_forms() {
    // (λ + 1)(λ + 2)(λ² + 2λ + 5) = λ⁴ + 5λ³ + 13λ² + 19λ + 10: roots −1, −2, −1 ± 2i.
    let expected =
        [Complex::new(-2.0, 0.0), Complex::new(-1.0, -2.0), Complex::new(-1.0, 0.0), Complex::new(-1.0, 2.0)];
    // Scaling the polynomial does not move the roots.
    for ascending in [[10.0, 19.0, 13.0, 5.0, 1.0], [30.0, 57.0, 39.0, 15.0, 3.0]] {
        let roots = polynomial_roots(&ascending).unwrap();
        assert_eq!(roots.len(), expected.len());
        for wanted in &expected {
            let nearest = roots.iter().map(|root| (root - wanted).norm()).fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-12, "{wanted} is not among {roots:?}");
        }
    }
    assert!(polynomial_roots(&[1.0, 0.0]).is_err());
    assert!(polynomial_roots(&[]).is_err());
}

#[test]
fn quadratic_roots_match_closed_forms() {
    // λ² + 2λ + 5: −1 ± 2i; 2λ² − 6λ + 4: 1 and 2; 3λ² + 12: ±2i exactly.
    assert_eq!(quadratic_roots(&[5.0, 2.0, 1.0]).unwrap(), [Complex::new(-1.0, -2.0), Complex::new(-1.0, 2.0)]);
    let real = quadratic_roots(&[4.0, -6.0, 2.0]).unwrap();
    assert!((real[0] - Complex::new(1.0, 0.0)).re.abs() <= 1e-15 && real[0].im.abs() <= 1e-15);
    assert!((real[1] - Complex::new(2.0, 0.0)).re.abs() <= 1e-15 && real[1].im.abs() <= 1e-15);
    assert_eq!(quadratic_roots(&[12.0, 0.0, 3.0]).unwrap(), [Complex::new(0.0, -2.0), Complex::new(0.0, 2.0)]);
    assert_eq!(quadratic_roots(&[0.0, 0.0, 1.0]).unwrap(), [Complex::new(0.0, 0.0); 2]);
    assert!(quadratic_roots(&[1.0, 1.0, 0.0]).is_err());
    assert!(quadratic_roots(&[f64::NAN, 1.0, 1.0]).is_err());
}

/// `(1 + 2x)(3 − x + x²) = 3 + 5x − x² + 2x³`.
#[test]
fn polynomial_products() {
    assert_eq!(polynomial_product(&[1.0, 2.0], &[3.0, -1.0, 1.0]), [3.0, 5.0, -1.0, 2.0]);
}

/// A second-order system's fixed-size matrices are the ones it was built from, and a system of
/// another size is an error.
#[test]
fn second_order_systems_convert_back_to_fixed_size_matrices() {
    let mass = Matrix2::new(2.0, 0.5, 0.5, 1.0);
    let (damping, stiffness) = (Matrix2::new(0.1, 0.0, 0.0, 0.2), Matrix2::new(4.0, -1.0, -1.0, 3.0));
    let system = SecondOrderSystem::new(&["x", "y"], (mass, damping, stiffness));
    assert_eq!(system.fixed::<2>().unwrap(), (mass, damping, stiffness));
    assert!(system.fixed::<3>().is_err());
}

/// `5(x − 1)(x − 2) = 10 − 15x + 5x²` is 5 times the monic `2 − 3x + x²`.
#[test]
fn monic_polynomials() {
    assert_eq!(monic(&[10.0, -15.0, 5.0]), [2.0, -3.0, 1.0]);
    assert_eq!(monic(&polynomial_product(&[-1.0, 1.0], &[-2.0, 1.0])), [2.0, -3.0, 1.0]);
}

/// An oscillator `m ẍ + k x = 0` through the run-time-sized face only: its parameters by name.
#[derive(Clone, Debug, PartialEq)]
struct NamedOscillator {
    m: f64,
    k: f64,
}

impl Model for NamedOscillator {
    fn model_name() -> &'static str {
        "NamedOscillator"
    }
    fn coordinate_names() -> &'static [&'static str] {
        &["x"]
    }
    fn parameter_names() -> &'static [&'static str] {
        &["m", "k"]
    }
    fn input_names() -> &'static [&'static str] {
        &[]
    }
    fn parameter_values(&self) -> Vec<f64> {
        vec![self.m, self.k]
    }
    fn from_parameter_values(values: &[f64]) -> Result<Self, Error> {
        match values {
            &[m, k] => Ok(NamedOscillator { m, k }),
            _ => Err(Error::InvalidArgument("two values".into())),
        }
    }
    fn kind(&self) -> ModelKind<'_> {
        ModelKind::Linearized(self)
    }
    fn simulate(&self, _: &SimulationRequest, _: &mut dyn FnMut(f64)) -> Result<Simulation, Error> {
        Err(Error::InvalidArgument("only its linearisation is written here".into()))
    }
}

impl LinearizedModel for NamedOscillator {
    fn linear_system(&self) -> Result<LinearSystem, Error> {
        let [m, c, k] = [self.m, 0.0, self.k].map(Matrix1::new);
        LinearSystem::of_second_order(SecondOrderSystem::new(&["x"], (m, c, k)))
    }
    fn operating_state(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0, 0.0], Vec::new())
    }
    /// Time in units of `1/ω = √(m/k)`.
    fn analysis(&self) -> Analysis {
        Analysis { time_scale: (self.m / self.k).sqrt(), ..Analysis::default() }
    }
}

/// Parameters by name in any order make the model; a name it lacks, one given twice or one
/// missing is an error.
#[test]
fn models_are_made_from_parameters_by_name() {
    let model: NamedOscillator = from_named_values([("k", 4.0), ("m", 2.0)]).unwrap();
    assert_eq!(model, NamedOscillator { m: 2.0, k: 4.0 });
    let unknown = from_named_values::<NamedOscillator>([("m", 2.0), ("c", 1.0)]);
    assert!(matches!(unknown, Err(Error::UnknownName { .. })), "{unknown:?}");
    let twice = from_named_values::<NamedOscillator>([("m", 2.0), ("m", 3.0), ("k", 1.0)]);
    assert!(matches!(&twice, Err(Error::InvalidArgument(text)) if text.contains("`m`")), "{twice:?}");
    let missing = from_named_values::<NamedOscillator>([("m", 2.0)]);
    assert!(matches!(&missing, Err(Error::InvalidArgument(text)) if text.contains('k')), "{missing:?}");
}

/// The verdicts in words of (s + 1)⁴ (stable), s⁴ + 2s³ + 3s² + 4s + 5 (two roots in the right
/// half-plane) and (s + 1)(s² + 1) (roots ±i: marginal).
#[test]
fn routh_hurwitz_verdicts_in_words() {
    let verdict = |coefficients: &[f64]| routh_hurwitz(coefficients).expect("Routh–Hurwitz").verdict();
    assert_eq!(verdict(&[1.0, 4.0, 6.0, 4.0, 1.0]), "stable: every Hurwitz determinant is positive");
    assert_eq!(verdict(&[1.0, 2.0, 3.0, 4.0, 5.0]), "not stable: 2 root(s) in the right half-plane");
    assert_eq!(verdict(&[1.0, 1.0, 1.0, 1.0]), "not stable: marginal (a zero in the Routh array)");
}

/// Complex numbers ordered by real part, then imaginary part: −1 < 1 − i < 1 + 2i.
#[test]
fn eigenvalues_are_ordered_by_real_then_imaginary_part() {
    let mut values = [Complex::new(1.0, 2.0), Complex::new(-1.0, 0.0), Complex::new(1.0, -1.0)];
    values.sort_by(compare_eigenvalues);
    assert_eq!(values, [Complex::new(-1.0, 0.0), Complex::new(1.0, -1.0), Complex::new(1.0, 2.0)]);
}

/// A complex pair oscillates and a real root does not, and the kinds are named so.
#[test]
fn mode_kinds_are_named() {
    let modes = modes_from_eigenvalues(&[Complex::new(-1.0, 2.0), Complex::new(-1.0, -2.0), Complex::new(-3.0, 0.0)])
        .expect("modes");
    let names: Vec<&str> = modes.iter().map(|mode| mode.kind.name()).collect();
    assert_eq!(names.iter().filter(|&&name| name == "oscillatory").count(), 1, "{names:?}");
    assert_eq!(names.iter().filter(|&&name| name == "real").count(), 1, "{names:?}");
}

/// An undamped oscillator `m ẍ + k x = u` as a [`Mechanical`] system, for the simulation tests.
struct MechanicalOscillator {
    m: f64,
    k: f64,
}

impl Mechanical<1, 1> for MechanicalOscillator {
    fn mass_matrix(&self, _t: f64, _q: &SVector<f64, 1>, _u: &SVector<f64, 1>) -> Matrix1<f64> {
        Matrix1::new(self.m)
    }
    fn mass_matrix_and_forcing(
        &self,
        _t: f64,
        q: &SVector<f64, 1>,
        _q_dot: &SVector<f64, 1>,
        u: &SVector<f64, 1>,
    ) -> (Matrix1<f64>, SVector<f64, 1>) {
        (Matrix1::new(self.m), Vector1::new(u[0] - self.k * q[0]))
    }
    fn kinetic_energy(&self, _t: f64, _q: &SVector<f64, 1>, q_dot: &SVector<f64, 1>, _u: &SVector<f64, 1>) -> f64 {
        0.5 * self.m * q_dot[0] * q_dot[0]
    }
    fn potential_energy(&self, _t: f64, q: &SVector<f64, 1>, _u: &SVector<f64, 1>) -> f64 {
        0.5 * self.k * q[0] * q[0]
    }
    fn dissipation(&self, _t: f64, _q: &SVector<f64, 1>, _q_dot: &SVector<f64, 1>, _u: &SVector<f64, 1>) -> f64 {
        0.0
    }
}

impl StateSpace<2, 1> for MechanicalOscillator {
    fn rhs(&self, t: f64, x: &SVector<f64, 2>, u: &SVector<f64, 1>) -> Result<SVector<f64, 2>, Error> {
        second_order_rhs(self, t, x, u)
    }
    fn jacobians(
        &self,
        t: f64,
        x: &SVector<f64, 2>,
        u: &SVector<f64, 1>,
    ) -> Result<(SMatrix<f64, 2, 2>, SMatrix<f64, 2, 1>), Error> {
        // r = m q̈ − (u − k q).
        second_order_jacobians(self, t, x, u, |_, _, _| (Matrix1::new(self.k), Matrix1::zeros(), Matrix1::new(-1.0)))
    }
}

#[test]
fn second_order_jacobians_solve_the_residual_jacobians() {
    // m ẍ + k x = u: A = [[0, 1], [−k/m, 0]], B = [[0], [1/m]].
    let oscillator = MechanicalOscillator { m: 4.0, k: 3.0 };
    let (a, b) = oscillator.jacobians(0.2, &Vector2::new(0.5, -1.0), &Vector1::new(2.0)).expect("jacobians");
    assert_eq!(a, Matrix2::new(0.0, 1.0, -0.75, 0.0));
    assert_eq!(b, SMatrix::<f64, 2, 1>::new(0.0, 0.25));
    assert!(matches!(
        oscillator.jacobians(f64::NAN, &Vector2::zeros(), &Vector1::zeros()),
        Err(Error::NonFinite { .. })
    ));
}

fn oscillator_request(initial: Vec<f64>, inputs: Vec<f64>) -> SimulationRequest {
    SimulationRequest {
        initial,
        inputs,
        start: 0.5,
        end: 3.0,
        output_step: 0.25,
        tolerances: Tolerances { relative: 1e-11, absolute: 1e-13 },
        method: Method::default(),
        input_table: None,
        stop_when: None,
        constraints: Default::default(),
    }
}

/// `m ẍ + k x = u` from `(x₀, v₀)` at `t₀`: `x = u/k + (x₀ − u/k) cos ωτ + (v₀/ω) sin ωτ` with
/// `τ = t − t₀`, `ω = √(k/m)`; without input, `T + V = (m v₀² + k x₀²)/2` throughout.
#[test]
fn a_simulation_records_the_closed_form_motion_and_its_energies() {
    let (m, k) = (2.0f64, 8.0f64);
    let omega = (k / m).sqrt();
    let oscillator = MechanicalOscillator { m, k };
    let (x0, v0, force) = (0.3, -0.4, 1.2);
    let mut progress_calls = 0;
    let simulation = simulate_mechanical(&oscillator, &oscillator_request(vec![x0, v0], vec![force]), &mut |t| {
        assert!((0.5..=3.0).contains(&t), "progress at {t}");
        progress_calls += 1;
    })
    .unwrap();
    let expected_times: Vec<f64> = (0..=10).map(|k| 0.5 + 0.25 * f64::from(k)).collect();
    assert_eq!(simulation.times, expected_times);
    assert!(progress_calls >= 10, "{progress_calls}");
    let statistics = simulation.statistics;
    assert_eq!(statistics.accepted_steps, progress_calls);
    assert!(statistics.rhs_evaluations >= 6 * statistics.accepted_steps, "{statistics:?}");
    let offset = force / k;
    for (index, &t) in simulation.times.iter().enumerate() {
        let tau = t - 0.5;
        let x = offset + (x0 - offset) * (omega * tau).cos() + v0 / omega * (omega * tau).sin();
        let v = -(x0 - offset) * omega * (omega * tau).sin() + v0 * (omega * tau).cos();
        assert_close(simulation.states[index][0], x, 1e-9);
        assert_close(simulation.states[index][1], v, 1e-9);
        assert_close(simulation.kinetic_energy[index], 0.5 * m * v * v, 1e-9);
        assert_close(simulation.potential_energy[index], 0.5 * k * x * x, 1e-9);
    }
    assert_eq!(simulation.constraint_drift, None);
    let free = simulate_mechanical(&oscillator, &oscillator_request(vec![x0, v0], vec![0.0]), &mut |_| {}).unwrap();
    let energy = 0.5 * (m * v0 * v0 + k * x0 * x0);
    for (kinetic, potential) in free.kinetic_energy.iter().zip(&free.potential_energy) {
        assert_close(kinetic + potential, energy, 1e-10);
    }
}

/// A request of the wrong shape, or with values that are not finite, is an error before any
/// integration.
#[test]
fn a_malformed_simulation_request_is_an_error() {
    let oscillator = MechanicalOscillator { m: 1.0, k: 1.0 };
    let run = |request: SimulationRequest| simulate_mechanical(&oscillator, &request, &mut |_| {});
    let short = run(oscillator_request(vec![1.0], vec![0.0]));
    assert!(matches!(&short, Err(Error::InvalidArgument(why)) if why.contains("1 entries, not 2")), "{short:?}");
    let inputs = run(oscillator_request(vec![1.0, 0.0], vec![]));
    assert!(matches!(&inputs, Err(Error::InvalidArgument(why)) if why.contains("0 inputs")), "{inputs:?}");
    let nan = run(oscillator_request(vec![f64::NAN, 0.0], vec![0.0]));
    assert!(matches!(nan, Err(Error::NonFinite { .. })), "{nan:?}");
    let infinite_input = run(oscillator_request(vec![1.0, 0.0], vec![f64::INFINITY]));
    assert!(matches!(infinite_input, Err(Error::NonFinite { .. })), "{infinite_input:?}");
    let backwards = run(SimulationRequest { end: 0.0, ..oscillator_request(vec![1.0, 0.0], vec![0.0]) });
    assert!(matches!(&backwards, Err(Error::InvalidArgument(why)) if why.contains("before")), "{backwards:?}");
    let step = run(SimulationRequest { output_step: 0.0, ..oscillator_request(vec![1.0, 0.0], vec![0.0]) });
    assert!(matches!(&step, Err(Error::InvalidArgument(why)) if why.contains("output step")), "{step:?}");
    let huge = run(SimulationRequest { output_step: 1e-12, ..oscillator_request(vec![1.0, 0.0], vec![0.0]) });
    assert!(matches!(&huge, Err(Error::InvalidArgument(why)) if why.contains("more than")), "{huge:?}");
}

/// The grid is `start + k·step`, with `end` last; a remainder within rounding of a step
/// replaces the last point instead of adding a sliver.
#[test]
fn the_output_grid_is_multiples_of_the_step_ending_at_the_end() {
    assert_eq!(output_grid(-1.0, 1.25, 0.5).unwrap(), [-1.0, -0.5, 0.0, 0.5, 1.0, 1.25]);
    assert_eq!(output_grid(0.0, 0.3, 1.0).unwrap(), [0.0, 0.3]);
    assert_eq!(output_grid(2.0, 2.0, 0.1).unwrap(), [2.0]);
    let grid = output_grid(0.0, 1.0, 0.1).unwrap();
    assert_eq!(grid.len(), 11);
    assert_eq!(grid[10], 1.0);
    assert!(matches!(output_grid(f64::NAN, 1.0, 0.1), Err(Error::NonFinite { .. })));
}

/// A model with a small parameter `ε`: `x'' + k x = ε cos ν` in the analysed time τ, where ν, the
/// model's own variable, runs `s` times as fast (`time_scale = s`), so the forcing's frequency
/// is `s` and `q̂ = 1/(k − s²)`.
#[derive(Clone, Debug, PartialEq)]
struct ForcedOscillator {
    k: f64,
    s: f64,
}

impl Model for ForcedOscillator {
    fn model_name() -> &'static str {
        "ForcedOscillator"
    }
    fn coordinate_names() -> &'static [&'static str] {
        &["x"]
    }
    fn parameter_names() -> &'static [&'static str] {
        &["k", "s"]
    }
    fn input_names() -> &'static [&'static str] {
        &[]
    }
    fn parameter_values(&self) -> Vec<f64> {
        vec![self.k, self.s]
    }
    fn from_parameter_values(values: &[f64]) -> Result<Self, Error> {
        match values {
            &[k, s] => Ok(ForcedOscillator { k, s }),
            _ => Err(Error::InvalidArgument("two values".into())),
        }
    }
    fn kind(&self) -> ModelKind<'_> {
        ModelKind::Linearized(self)
    }
    fn simulate(&self, _: &SimulationRequest, _: &mut dyn FnMut(f64)) -> Result<Simulation, Error> {
        Err(Error::InvalidArgument("only its linearisation is written here".into()))
    }
}

impl LinearizedModel for ForcedOscillator {
    fn linear_system(&self) -> Result<LinearSystem, Error> {
        LinearSystem::of_second_order(self.analysed())
    }
    fn operating_state(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0, 0.0], Vec::new())
    }
    fn analysis(&self) -> Analysis {
        let mut analysis = Analysis {
            analysed: Some(self.analysed()),
            small_parameter_forcing: Some((nalgebra::DVector::from_element(1, 1.0), nalgebra::DVector::zeros(1))),
            time_scale: self.s,
            ..Analysis::default()
        };
        analysis.small_parameter_response = small_parameter_response::<1>(&analysis);
        analysis
    }
}

impl ForcedOscillator {
    fn analysed(&self) -> SecondOrderSystem {
        SecondOrderSystem::new(&["x"], (Matrix1::new(1.0), Matrix1::new(0.0), Matrix1::new(self.k)))
    }
}

/// The analysis of a [`ModelKind::Linearized`] model.
fn analysis_of(model: &impl Model) -> Analysis {
    model.kind().analysis().expect("a linearised model")
}

#[test]
fn the_small_parameter_response_is_at_the_frequency_of_the_models_variable() {
    let response = |model: ForcedOscillator| analysis_of(&model).small_parameter_response.unwrap().unwrap();
    assert_complex_close(response(ForcedOscillator { k: 5.0, s: 2.0 })[0], Complex::new(1.0, 0.0), 1e-15);
    assert_complex_close(response(ForcedOscillator { k: 10.0, s: 3.0 })[0], Complex::new(1.0, 0.0), 1e-15);
    assert_complex_close(response(ForcedOscillator { k: 3.0, s: 1.0 })[0], Complex::new(0.5, 0.0), 1e-15);
    assert_eq!(analysis_of(&NamedOscillator { m: 1.0, k: 1.0 }).small_parameter_response, None);
    let wrong_size = small_parameter_response::<2>(&analysis_of(&ForcedOscillator { k: 3.0, s: 1.0 }));
    assert!(matches!(wrong_size, Some(Err(Error::InvalidArgument(_)))), "{wrong_size:?}");
}

/// `ẏ = −y`: after the state is replaced at the step t₁ that covers t = 1 the integration goes
/// on from the new state (`y(2) = y₁ e^{−(2 − t₁)}`), counting its work against the same
/// budget; a state that is not finite is refused and leaves the integrator as it was. Every
/// method does the same.
#[test]
fn an_integrators_state_can_be_replaced_between_runs() {
    for method in Method::ALL {
        let decay = |_t: f64, y: &SVector<f64, 1>| Ok::<_, Error>(-y);
        let tolerances = Tolerances { relative: 1e-12, absolute: 1e-14 };
        let mut integrator = Integrator::new(decay, 0.0, Vector1::new(1.0), 2.0, &tolerances, &StepLimits::default())
            .unwrap()
            .with_method(method);
        let at_one = integrator.advance_to(1.0, |_, _| {}).unwrap();
        // Radau IIA's continuous output is its collocation polynomial, of order 3.
        assert_close(at_one[0], (-1.0f64).exp(), 1e-10);
        let replaced_at = integrator.time();
        assert!((1.0..=2.0).contains(&replaced_at), "{method}: {replaced_at}");
        let before = integrator.stats();
        integrator.set_state(Vector1::new(3.0)).unwrap();
        assert_eq!(integrator.stats().rhs_evaluations, before.rhs_evaluations + 1);
        assert_eq!(integrator.set_state(Vector1::new(f64::NAN)), Err(Error::NonFinite { what: "the state" }));
        assert_eq!(integrator.state()[0], 3.0);
        let at_two = integrator.advance_to(2.0, |_, _| {}).unwrap();
        assert_close(at_two[0], 3.0 * (replaced_at - 2.0).exp(), 1e-10);
        assert_eq!(integrator.time(), 2.0);
        assert!(integrator.finished());
        assert!(integrator.stats().accepted_steps > before.accepted_steps || replaced_at == 2.0);
    }
}

/// A stiff linear system: `ẋ₀ = −x₀`, `ẋ₁ = λ (x₀ − x₁)` with `λ = 10⁶` from (1, 1), whose
/// closed form is `x₀ = e^{−t}`, `x₁ = a e^{−t} + (1 − a) e^{−λt}` with `a = λ / (λ − 1)`.
fn stiff_pair(t: f64) -> Vector2<f64> {
    let lambda = 1e6;
    let a = lambda / (lambda - 1.0);
    Vector2::new((-t).exp(), a * (-t).exp() + (1.0 - a) * (-lambda * t).exp())
}

/// Radau IIA keeps the tolerance asked whatever the state's size: four undamped oscillators
/// (eight states, `x_k = cos(ω_k t)`) over ten of the slowest one's periods, whose error falls
/// with the tolerance as the explicit method's does. (`differential-equations` 0.7 rescaled a
/// scalar tolerance once per component: at eight states every tolerance became ~1e-3.)
#[test]
fn radau_keeps_the_tolerance_at_any_state_size() {
    let frequencies = [1.0f64, 1.5, 2.0, 3.0];
    let rhs = move |_t: f64, x: &SVector<f64, 8>| {
        Ok::<_, Error>(SVector::<f64, 8>::from_fn(|i, _| {
            if i < 4 {
                x[i + 4]
            } else {
                -frequencies[i - 4].powi(2) * x[i - 4]
            }
        }))
    };
    let jacobian = move |_t: f64, _x: &SVector<f64, 8>| {
        Ok(SMatrix::<f64, 8, 8>::from_fn(|i, j| match (i < 4, j) {
            (true, j) if j == i + 4 => 1.0,
            (false, j) if j + 4 == i => -frequencies[i - 4].powi(2),
            _ => 0.0,
        }))
    };
    let end = 10.0 * TAU;
    let error = |relative: f64| {
        let tolerances = Tolerances::new(relative, relative * 1e-2);
        let mut initial = SVector::<f64, 8>::zeros();
        initial.fixed_rows_mut::<4>(0).fill(1.0);
        let mut run = Integrator::new(rhs, 0.0, initial, end, &tolerances, &StepLimits::default())
            .unwrap()
            .with_method(Method::Radau)
            .with_jacobian(jacobian);
        let last = run.advance_to(end, |_, _| {}).unwrap();
        (0..4).map(|k| (last[k] - (frequencies[k] * end).cos()).abs()).fold(0.0, f64::max)
    };
    let (loose, tight) = (error(1e-6), error(1e-10));
    assert!(loose < 1e-4, "{loose:e} at 1e-6");
    assert!(tight < 1e-7 && tight * 100.0 < loose, "{tight:e} at 1e-10 against {loose:e} at 1e-6");
}

/// Radau IIA takes the stiff pair in steps set by the slow motion, with the exact Jacobian or
/// differences; the automatic method changes to it early instead of taking the explicit
/// method's ~10⁶ steps; and all follow the closed form.
#[test]
fn a_stiff_system_is_integrated_by_radau_in_few_steps() {
    let rhs = |_t: f64, x: &SVector<f64, 2>| Ok::<_, Error>(Vector2::new(-x[0], 1e6 * (x[0] - x[1])));
    let jacobian = |_t: f64, _x: &SVector<f64, 2>| Ok(SMatrix::<f64, 2, 2>::new(-1.0, 0.0, 1e6, -1e6));
    let tolerances = Tolerances::new(1e-8, 1e-10);
    let times = output_grid(0.0, 10.0, 0.5).unwrap();
    let run = |method: Method, exact: bool| {
        let mut integrator =
            Integrator::new(rhs, 0.0, Vector2::new(1.0, 1.0), 10.0, &tolerances, &StepLimits::default())
                .unwrap()
                .with_method(method);
        if exact {
            integrator = integrator.with_jacobian(jacobian);
        }
        for &t in &times[1..] {
            let state = integrator.advance_to(t, |_, _| {}).unwrap();
            let expected = stiff_pair(t);
            // Between its steps Radau IIA's continuous output is its collocation polynomial, of
            // order 3: less accurate than the steps themselves, which land on the end time.
            let bound = if t == 10.0 { 1e-8 } else { 2e-6 };
            assert!((state - expected).amax() < bound, "{method} at {t}: {state} vs {expected}");
        }
        integrator.stats()
    };
    // The slow decay e^(−t) to 1e-8 over 10 s takes some 220 steps; the explicit method's
    // stability bound, 2.7e-6 s, would take 3.7 million.
    let exact = run(Method::Radau, true);
    assert!(exact.accepted_steps < 500, "{exact:?}");
    assert!(exact.jacobian_evaluations > 0 && exact.factorizations > 0, "{exact:?}");
    let differenced = run(Method::Radau, false);
    assert_eq!(differenced.jacobian_evaluations, 0);
    assert!(differenced.accepted_steps < 500, "{differenced:?}");
    let automatic = run(Method::Automatic, true);
    let changed_at = automatic.stiff_from.expect("the automatic method changes to Radau IIA");
    assert!(changed_at < 1e-2, "{automatic:?}");
    assert!(automatic.accepted_steps < 1000, "{automatic:?}");
}

/// Where the states are recorded does not change the steps: recording 1 001 times costs the
/// steps of recording 2, and the recorded states are the continuous output's, within the
/// tolerance of the closed form (`x = cos t`).
#[test]
fn the_recorded_times_do_not_change_the_steps() {
    let oscillator = |_t: f64, x: &SVector<f64, 2>| Ok::<_, Error>(Vector2::new(x[1], -x[0]));
    for method in Method::ALL {
        let tolerances = Tolerances::new(1e-9, 1e-12);
        let record = |times: &[f64]| {
            let mut integrator =
                Integrator::new(oscillator, 0.0, Vector2::new(1.0, 0.0), 10.0, &tolerances, &StepLimits::default())
                    .unwrap()
                    .with_method(method);
            // Radau IIA damps an undamped oscillation a little at every step (it is L-stable),
            // and its continuous output is of order 3: it is the method for stiff models.
            let bound = if method == Method::Radau { 1e-5 } else { 1e-8 };
            for &t in &times[1..] {
                let state = integrator.advance_to(t, |_, _| {}).unwrap();
                assert!((state[0] - t.cos()).abs() < bound, "{method}: x({t}) = {}", state[0]);
            }
            integrator.stats()
        };
        let sparse = record(&[0.0, 10.0]);
        let dense = record(&output_grid(0.0, 10.0, 0.01).unwrap());
        assert_eq!(sparse.accepted_steps, dense.accepted_steps, "{method}");
        assert_eq!(sparse.rhs_evaluations, dense.rhs_evaluations, "{method}");
        assert!(sparse.accepted_steps < 1001, "{method}: {sparse:?}");
    }
}

/// Backwards, every method reads the continuous output in reversed time: `ẋ = −x` from
/// `x(2) = 1` is `x = e^{2 − t}`.
#[test]
fn every_method_interpolates_backwards() {
    for method in Method::ALL {
        let decay = |_t: f64, x: &SVector<f64, 1>| Ok::<_, Error>(-x);
        let tolerances = Tolerances::new(1e-10, 1e-12);
        let mut integrator = Integrator::new(decay, 2.0, Vector1::new(1.0), 0.0, &tolerances, &StepLimits::default())
            .unwrap()
            .with_method(method);
        for t in [1.5, 1.0, 0.25, 0.0] {
            let state = integrator.advance_to(t, |_, _| {}).unwrap();
            assert_close(state[0], (2.0 - t).exp(), 1e-8);
        }
        assert!(integrator.finished());
        assert!(matches!(integrator.advance_to(-1.0, |_, _| {}), Err(Error::InvalidArgument(_))));
        assert_eq!(Ok(method), method.name().parse::<Method>());
    }
    assert!(matches!("rk4".parse::<Method>(), Err(Error::InvalidArgument(_))));
}

/// `ẍ + 2ζω ẋ + ω² x = 0` from (1, 0) first crosses `x = 0` where `tan ω_d t = −ω_d/(ζω)`:
/// `t = (π − atan(ω_d/(ζω)))/ω_d`. Every method finds it on its continuous output; an event
/// that never happens gives `None` at the end time; a NaN event is an error.
#[test]
fn an_event_is_found_at_its_closed_form_crossing() {
    let (omega, zeta) = (2.0f64, 0.1f64);
    let damped = omega * (1.0 - zeta * zeta).sqrt();
    let crossing = (PI - (damped / (zeta * omega)).atan()) / damped;
    let oscillator = move |_t: f64, x: &SVector<f64, 2>| {
        Ok::<_, Error>(Vector2::new(x[1], -2.0 * zeta * omega * x[1] - omega * omega * x[0]))
    };
    for method in Method::ALL {
        let tolerances = Tolerances::new(1e-11, 1e-13);
        let mut run =
            Integrator::new(oscillator, 0.0, Vector2::new(1.0, 0.0), 5.0, &tolerances, &StepLimits::default())
                .unwrap()
                .with_method(method);
        let (t, x) = run.advance_until(|_, x| x[0], |_, _| {}).unwrap().expect("a crossing");
        let bound = if method == Method::Radau { 1e-7 } else { 1e-10 };
        assert!((t - crossing).abs() < bound, "{method}: {t} vs {crossing}");
        assert!(x[0].abs() < bound, "{method}: {x}");
        // The next crossing is half a damped period later.
        let (next, _) = run.advance_until(|_, x| x[0], |_, _| {}).unwrap().expect("a second crossing");
        assert!((next - crossing - PI / damped).abs() < bound * 10.0, "{method}: {next}");
        // Nothing crosses x = 2: the run ends.
        assert_eq!(run.advance_until(|_, x| x[0] - 2.0, |_, _| {}).unwrap(), None);
        assert!(run.finished());
    }
    let mut run =
        Integrator::new(oscillator, 0.0, Vector2::new(1.0, 0.0), 5.0, &Tolerances::default(), &StepLimits::default())
            .unwrap();
    assert_eq!(run.advance_until(|_, _| f64::NAN, |_, _| {}), Err(Error::NonFinite { what: "the event function" }));
}
