//! Unit tests of the analysis, response and integration modules against closed-form results.

use std::f64::consts::{LN_2, PI, TAU};

use nalgebra::{Complex, DMatrix, Matrix1, Matrix2, Matrix4, SMatrix, SVector, Vector1, Vector2};

use crate::*;

/// Asserts that `actual` is within `tolerance` of `expected`, relative to `max(1, |expected|)`.
fn assert_close(actual: f64, expected: f64, tolerance: f64) {
    let scale = expected.abs().max(1.0);
    assert!(
        (actual - expected).abs() <= tolerance * scale,
        "expected {expected}, got {actual} (difference {:e})",
        actual - expected
    );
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
    let from_eigenvalues = characteristic_polynomial(&eigenvalues(&matrix).expect("eigenvalues"));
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
    assert_all_close(&characteristic_polynomial(&eigenvalues(&matrix).expect("eigenvalues")), &expected, 1e-13);
    // The empty product is 1.
    assert_eq!(characteristic_polynomial(&[]), vec![1.0]);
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
    assert_eq!(eigenvalues(&with_nan), Err(Error::NonFinite));
    assert_eq!(modal_analysis(&with_nan), Err(Error::NonFinite));
    assert_eq!(characteristic_polynomial_of(&with_nan), Err(Error::NonFinite));
    let mut with_infinity = DMatrix::<f64>::identity(3, 3);
    with_infinity[(0, 2)] = f64::INFINITY;
    assert_eq!(eigenvalues_dynamic(&with_infinity), Err(Error::NonFinite));
    assert!(matches!(eigenvalues_dynamic(&DMatrix::<f64>::zeros(2, 3)), Err(Error::InvalidArgument(_))));
    assert!(matches!(modal_analysis_dynamic(&DMatrix::<f64>::zeros(3, 2)), Err(Error::InvalidArgument(_))));
    assert!(matches!(
        characteristic_polynomial_of_dynamic(&DMatrix::<f64>::zeros(1, 2)),
        Err(Error::InvalidArgument(_))
    ));
    assert!(matches!(modes_from_eigenvalues(&[Complex::new(-1.0, 2.0)]), Err(Error::InvalidArgument(_))));
    assert_eq!(modes_from_eigenvalues(&[Complex::new(f64::NAN, 0.0)]), Err(Error::NonFinite));
    assert!(matches!(hurwitz_determinants(&[]), Err(Error::InvalidArgument(_))));
    assert!(matches!(routh_hurwitz(&[0.0, 1.0, 2.0]), Err(Error::InvalidArgument(_))));
    assert_eq!(routh_hurwitz(&[1.0, f64::NAN]), Err(Error::NonFinite));
    assert_eq!(unstable_root_count(&[1.0, f64::INFINITY, 1.0]), Err(Error::NonFinite));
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
        Err(Error::NonFinite)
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
        Err(Error::NonFinite)
    );
    let mut nan_mass = mass;
    nan_mass[(0, 1)] = f64::NAN;
    assert_eq!(dynamic_stiffness(&nan_mass, &Matrix2::zeros(), &stiffness, 1.0), Err(Error::NonFinite));
    assert_eq!(
        harmonic_response(
            &mass,
            &Matrix2::zeros(),
            &stiffness,
            &SMatrix::<f64, 2, 1>::new(1.0, 0.0),
            &Vector1::new(Complex::new(f64::INFINITY, 0.0)),
            1.0
        ),
        Err(Error::NonFinite)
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
    // Every step costs six evaluations (the seventh stage is reused), plus one for the initial
    // derivative and one for the initial step-size heuristic.
    assert_eq!(stats.rhs_evaluations, 2 + 6 * (stats.accepted_steps + stats.rejected_steps));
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
        simulate(&oscillator, &Vector1::new(force), 0.0, Vector2::zeros(), 15.0, &TIGHT).expect("simulation");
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
    let states = simulate_at(&oscillator, &Vector1::new(force), Vector2::zeros(), &times, &TIGHT).expect("simulation");
    assert_eq!(states.len(), times.len());
    for (&t, state) in times.iter().zip(&states) {
        assert_close(state[0], step_response(&oscillator, force, t), 1e-10);
    }
    // A plain closure sampled the same way: ẋ = −x at t = 0, 1, 2 is 1, e^{−1}, e^{−2}.
    let decay = integrate_at(
        |_, x: &SVector<f64, 1>| Ok(-x),
        Vector1::new(1.0),
        &[0.0, 1.0, 2.0],
        &TIGHT,
        &StepLimits::default(),
    )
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
    assert_eq!(integrate(decay, 0.0, Vector1::new(f64::NAN), 1.0, &TIGHT, ignore), Err(Error::NonFinite));
    assert_eq!(integrate(decay, f64::NAN, Vector1::new(1.0), 1.0, &TIGHT, ignore), Err(Error::NonFinite));
    assert_eq!(integrate(decay, 0.0, Vector1::new(1.0), f64::INFINITY, &TIGHT, ignore), Err(Error::NonFinite));
    // A derivative that is NaN at the initial point is not finite either.
    let nan_rhs = |_: f64, _: &SVector<f64, 1>| -> Result<SVector<f64, 1>, Error> { Ok(Vector1::new(f64::NAN)) };
    assert_eq!(integrate(nan_rhs, 0.0, Vector1::new(1.0), 1.0, &TIGHT, ignore), Err(Error::NonFinite));
    // Tolerances must be non-negative, finite and not both zero.
    for tolerances in [Tolerances::new(0.0, 0.0), Tolerances::new(-1e-6, 1e-9), Tolerances::new(f64::NAN, 1e-9)] {
        assert!(matches!(
            integrate(decay, 0.0, Vector1::new(1.0), 1.0, &tolerances, ignore),
            Err(Error::InvalidArgument(_))
        ));
    }
    let bad_limits = StepLimits { max_step: 0.0, ..StepLimits::default() };
    assert!(matches!(
        integrate_with_limits(decay, 0.0, Vector1::new(1.0), 1.0, &TIGHT, &bad_limits, ignore),
        Err(Error::InvalidArgument(_))
    ));
    // ẋ = x² from x(0) = 1 is 1/(1 − t), which blows up at t = 1: the step size collapses there.
    let blow_up = |_: f64, x: &SVector<f64, 1>| -> Result<SVector<f64, 1>, Error> { Ok(Vector1::new(x[0] * x[0])) };
    match integrate(blow_up, 0.0, Vector1::new(1.0), 2.0, &Tolerances::default(), ignore) {
        // The numerical solution blows up near t = 1, within the tolerance of the exact time.
        Err(Error::StepSizeTooSmall { t }) => assert!((t - 1.0).abs() < 1e-3, "stopped at t = {t}"),
        other => panic!("expected StepSizeTooSmall, got {other:?}"),
    }
    // Too few steps to cover the interval is reported the same way.
    let few_steps = StepLimits { max_steps: 3, ..StepLimits::default() };
    assert!(matches!(
        integrate_with_limits(decay, 0.0, Vector1::new(1.0), 100.0, &TIGHT, &few_steps, ignore),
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
    assert_eq!(integrate(failing, 0.0, Vector1::new(0.0), 1.0, &TIGHT, ignore), Err(Error::SingularMatrix));
    // Output times must be non-empty, finite and non-decreasing.
    let oscillator = Oscillator { mass: 1.0, damping: 0.0, stiffness: 1.0 };
    let input = Vector1::new(0.0);
    assert!(matches!(simulate_at(&oscillator, &input, Vector2::zeros(), &[], &TIGHT), Err(Error::InvalidArgument(_))));
    assert!(matches!(
        simulate_at(&oscillator, &input, Vector2::zeros(), &[0.0, 2.0, 1.0], &TIGHT),
        Err(Error::InvalidArgument(_))
    ));
    assert_eq!(simulate_at(&oscillator, &input, Vector2::zeros(), &[0.0, f64::NAN], &TIGHT), Err(Error::NonFinite));
    assert_eq!(
        simulate(&oscillator, &Vector1::new(f64::NAN), 0.0, Vector2::zeros(), 1.0, &TIGHT),
        Err(Error::NonFinite)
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
        |t, x| observed.push((t, x[0])),
    )
    .expect("integration");
    assert_eq!(observed, vec![(1.0, 2.0)]);
    assert_eq!(stats.accepted_steps, 0);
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
    assert_eq!(second_order_characteristic_polynomial::<2, 4>(&identity, &with_nan, &identity), Err(Error::NonFinite));
}

#[test]
fn least_damped_time_constant_matches_closed_forms() {
    // Underdamped m ẍ + c ẋ + k x = 0 decays as e^{−ct/(2m)}: time constant 2m/c = 1 for m = 2,
    // c = 4, k = 50.
    let underdamped = eigenvalues(&oscillator_matrix(2.0, 4.0, 50.0)).expect("eigenvalues");
    assert_close(least_damped_time_constant(&underdamped).expect("finite").expect("decays"), 1.0, 1e-12);
    // Overdamped ẍ + 5ẋ + 4x = 0 has roots −1 and −4; the slower one sets the time constant, 1.
    let overdamped = eigenvalues(&oscillator_matrix(1.0, 5.0, 4.0)).expect("eigenvalues");
    assert_close(least_damped_time_constant(&overdamped).expect("finite").expect("decays"), 1.0, 1e-12);
    // The slowest of several modes wins: decay rates 3, 0.25 and 2 give 1/0.25 = 4.
    let mixed = [Complex::new(-3.0, 1.0), Complex::new(-3.0, -1.0), Complex::new(-0.25, 0.0), Complex::new(-2.0, 0.0)];
    assert_close(least_damped_time_constant(&mixed).expect("finite").expect("decays"), 4.0, 1e-15);
    // A neutral or a growing eigenvalue leaves no time constant.
    let undamped = eigenvalues(&oscillator_matrix(1.0, 0.0, 4.0)).expect("eigenvalues");
    assert_eq!(least_damped_time_constant(&undamped), Ok(None));
    assert_eq!(least_damped_time_constant(&[Complex::new(-1.0, 0.0), Complex::new(0.1, 0.0)]), Ok(None));
    assert!(matches!(least_damped_time_constant(&[]), Err(Error::InvalidArgument(_))));
    assert_eq!(least_damped_time_constant(&[Complex::new(f64::NAN, 0.0)]), Err(Error::NonFinite));
}
