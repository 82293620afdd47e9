//! Periodic coefficients: the Mathieu equation's stability boundaries by Floquet analysis of
//! the generated periodic linearisation, against Abramowitz & Stegun's table and an independent
//! evaluation of the characteristic values; the periodic forced response against a closed form.

use lagrange_models::Mathieu;
use lagrange_runtime::floquet::{bisect, floquet, floquet_of, floquet_tolerances, periodic_response, FloquetStability};
use lagrange_runtime::nalgebra::{DMatrix, SMatrix, SVector};
use lagrange_runtime::traits::PeriodicLinearized;
use lagrange_runtime::Error;

/// `tr Φ(π)` of the Mathieu equation at `(a, q)`: the boundaries of period π have trace 2,
/// those of period 2π trace −2.
fn trace(a: f64, q: f64) -> Result<f64, Error> {
    Ok(floquet_of(&Mathieu { a, q }, &floquet_tolerances())?.monodromy.trace())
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
    matrix.symmetric_eigenvalues().iter().copied().fold(f64::INFINITY, f64::min)
}

#[test]
fn mathieu_boundaries_match_an_independent_hill_matrix_evaluation() {
    for q in [0.25, 0.5, 2.0, 4.0] {
        let (b1, a1, b2) = (hill_value(1.0 - q, false, q), hill_value(1.0 + q, false, q), hill_value(4.0, true, q));
        // Brackets around each characteristic value that hold no other root of the same trace:
        // b₁ and a₁ are 2q apart; a₂ lies about q²/2 above b₂ for small q.
        let found_b1 = bisect(|a| Ok(trace(a, q)? + 2.0), b1 - 0.2, b1 + 0.2, 1e-10).unwrap();
        let found_a1 = bisect(|a| Ok(trace(a, q)? + 2.0), a1 - 0.2, a1 + 0.2, 1e-10).unwrap();
        let found_b2 = bisect(|a| Ok(trace(a, q)? - 2.0), b2 - 0.2, b2 + (q * q / 8.0).min(0.2), 1e-10).unwrap();
        for (found, expected, name) in [(found_b1, b1, "b1"), (found_a1, a1, "a1"), (found_b2, b2, "b2")] {
            assert!((found - expected).abs() < 1e-6, "{name}({q}) = {found}, Hill matrix {expected}");
        }
    }
}

#[test]
fn mathieu_verdicts_and_multipliers() {
    // Inside the first tongue (b₁ < a < a₁ at q = 1) the motion grows; between a₁ and b₂ it is
    // bounded, and a conservative system's multipliers stay on the unit circle.
    let unstable = floquet_of(&Mathieu { a: 1.0, q: 1.0 }, &floquet_tolerances()).unwrap();
    assert_eq!(unstable.stability, FloquetStability::Unstable);
    assert!(unstable.multipliers[0].re < -1.0, "{:?}", unstable.multipliers);
    let product = unstable.multipliers[0] * unstable.multipliers[1];
    assert!((product.re - 1.0).abs() < 1e-9, "det Φ = 1 for a conservative system: {product}");
    let bounded = floquet_of(&Mathieu { a: 3.0, q: 1.0 }, &floquet_tolerances()).unwrap();
    assert_eq!(bounded.stability, FloquetStability::Marginal);
    assert!((bounded.largest_modulus - 1.0).abs() < 1e-9);
    assert!(bounded.accuracy_warning().is_none(), "{:?}", bounded.accuracy_warning());
    // A conservative system's multipliers pair as μ and 1/μ.
    let pairs = unstable.reciprocal_pairs();
    assert_eq!(pairs.len(), 1);
    assert!((pairs[0].0 * pairs[0].1 - 1.0).norm() < 1e-9);
    // The exponents are ln μ / T.
    let exponent = unstable.exponents[0];
    assert!((exponent.re - unstable.multipliers[0].norm().ln() / std::f64::consts::PI).abs() < 1e-12);
    // With q = 0 the monodromy is the rotation by √a π: multipliers exp(±i √a π).
    let free = floquet_of(&Mathieu { a: 2.0, q: 0.0 }, &floquet_tolerances()).unwrap();
    let angle = 2f64.sqrt() * std::f64::consts::PI;
    assert!(
        (free.multipliers[0].arg().abs() - (angle - 2.0 * std::f64::consts::PI).abs()).abs() < 1e-9,
        "{:?}",
        free.multipliers
    );
    assert_eq!(Mathieu { a: 2.0, q: 0.0 }.period(), std::f64::consts::PI);
    // Its oscillation: y'' + 2 y = 0 has period 2π/√2, which the principal exponent gives
    // modulo 2π/T = 2 (|Im ρ| = 2 − √2 here, as √2 lies above the branch's 1).
    let periods = free.oscillation_periods();
    let principal = std::f64::consts::TAU / (2.0 - 2f64.sqrt());
    assert!(periods.iter().all(|period| period.is_some_and(|period| (period - principal).abs() < 1e-9)), "{periods:?}");
    let orbits = free.oscillation_periods_in_orbits()[0].unwrap();
    assert!((orbits * std::f64::consts::TAU - principal).abs() < 1e-9);
    let seconds = free.oscillation_periods_in_seconds(2.0)[0].unwrap();
    assert!((seconds - orbits * std::f64::consts::PI).abs() < 1e-9);
}

#[test]
fn damping_makes_the_bounded_region_asymptotically_stable() {
    // y'' + 0.2 y' + (3 − 2 cos 2t) y = 0: the damped Mathieu equation in its bounded region.
    let a = |t: f64| -> Result<SMatrix<f64, 2, 2>, Error> {
        Ok(SMatrix::<f64, 2, 2>::new(0.0, 1.0, -(3.0 - 2.0 * (2.0 * t).cos()), -0.2))
    };
    let analysis = floquet(&a, 0.0, std::f64::consts::PI, &floquet_tolerances()).unwrap();
    assert_eq!(analysis.stability, FloquetStability::AsymptoticallyStable);
    // Liouville: det Φ(T) = exp(−0.2 π), and |μ₁ μ₂| is that.
    let product = (analysis.multipliers[0] * analysis.multipliers[1]).norm();
    assert!((product - (-0.2 * std::f64::consts::PI).exp()).abs() < 1e-10, "{product}");
    assert!(analysis.liouville_error < 1e-10);
}

#[test]
fn periodic_response_of_a_forced_oscillator_is_the_closed_form() {
    // y'' + c y' + 4 y = cos t: the steady response is (4 − 1) cos t + c sin t over 9 + c².
    let c = 0.3;
    let a = |_: f64| -> Result<SMatrix<f64, 2, 2>, Error> { Ok(SMatrix::<f64, 2, 2>::new(0.0, 1.0, -4.0, -c)) };
    let b = |t: f64| -> Result<SVector<f64, 2>, Error> { Ok(SVector::from([0.0, t.cos()])) };
    let times = [0.0, 1.0, 2.5];
    let states = periodic_response(&a, &b, 0.0, std::f64::consts::TAU, &times, &floquet_tolerances()).unwrap();
    for (state, t) in states.iter().zip(times) {
        let expected = (3.0 * t.cos() + c * t.sin()) / (9.0 + c * c);
        assert!((state[0] - expected).abs() < 1e-10, "t = {t}: {} vs {expected}", state[0]);
    }
    // At resonance with no damping there is no periodic solution.
    let resonant = |_: f64| -> Result<SMatrix<f64, 2, 2>, Error> { Ok(SMatrix::<f64, 2, 2>::new(0.0, 1.0, -1.0, 0.0)) };
    assert!(periodic_response(&resonant, &b, 0.0, std::f64::consts::TAU, &times, &floquet_tolerances()).is_err());
}

use lagrange_models::EllipticPitchSatellite;

fn pitch(k: f64, e: f64) -> EllipticPitchSatellite {
    EllipticPitchSatellite { k, e, n: 1.0 }
}

#[test]
fn elliptic_pitch_is_the_textbook_equation() {
    // (1 + e cos ν) θ'' − 2 e sin ν (θ' + 1) + 3 k θ = 0 to first order in θ: the generated
    // M, C, K and r agree with it up to the common factor.
    let (k, e) = (0.4, 0.3);
    let satellite = pitch(k, e);
    for nu in [0.0, 0.7, 2.0, 4.4] {
        let (m, c, stiffness, r) = (
            satellite.linear_mass_at(nu)[(0, 0)],
            satellite.linear_damping_at(nu)[(0, 0)],
            satellite.linear_stiffness_at(nu)[(0, 0)],
            satellite.linear_forcing_at(nu)[0],
        );
        let leading = 1.0 + e * nu.cos();
        assert!((c / m - -2.0 * e * nu.sin() / leading).abs() < 1e-12, "C/M at ν = {nu}");
        assert!((stiffness / m - 3.0 * k / leading).abs() < 1e-12, "K/M at ν = {nu}");
        assert!((r / m - 2.0 * e * nu.sin() / leading).abs() < 1e-12, "r/M at ν = {nu}");
    }
    assert_eq!(satellite.period(), std::f64::consts::TAU);
}

/// `tr Φ(2π)` of the pitch linearised about θ = 0 (det Φ = 1: the ν-form's damping −2e sin ν/(1 + e cos ν) integrates to zero).
fn pitch_trace(k: f64, e: f64) -> Result<f64, Error> {
    Ok(floquet_of(&pitch(k, e), &floquet_tolerances())?.monodromy.trace())
}

#[test]
fn elliptic_pitch_first_tongue_starts_at_3k_equal_one_quarter() {
    // The first tongue of parametric resonance starts at e = 0 where the pitch frequency √(3k)
    // (per orbit) is 1/2: k = 1/12. Its edges are where tr Φ = −2; it narrows like e.
    let centre = 1.0 / 12.0;
    let mut widths = Vec::new();
    for e in [0.04, 0.02] {
        assert!(pitch_trace(centre, e).unwrap() < -2.0, "e = {e}: stable at k = 1/12");
        let edge = |k: f64| Ok(pitch_trace(k, e)? + 2.0);
        let (low, high) =
            (bisect(edge, centre - 0.05, centre, 1e-9).unwrap(), bisect(edge, centre, centre + 0.05, 1e-9).unwrap());
        assert!(
            ((low + high) / 2.0 - centre).abs() < 0.25 * (high - low),
            "e = {e}: the tongue {low}..{high} leaves k = 1/12"
        );
        widths.push(high - low);
    }
    assert!((widths[0] / widths[1] - 2.0).abs() < 0.1, "the width is linear in e: {widths:?}");
}

#[test]
fn elliptic_pitch_second_tongue_is_closed_at_every_eccentricity() {
    // The issue expected a tongue from 3k = m²/4 for every m; for m = 2 there is none. With
    // θ = φ / (1 + e cos ν) the linear equation becomes φ'' + [1 + (3k − 1)/(1 + e cos ν)] φ = 0
    // (checked with SymPy), which at 3k = 1 is φ'' + φ = 0: both solutions are 2π-periodic
    // (coexistence), so Φ(2π) = I for every e and the tongue has zero width.
    for e in [0.05, 0.3, 0.6] {
        let analysis = floquet_of(&pitch(1.0 / 3.0, e), &floquet_tolerances()).unwrap();
        let distance = (analysis.monodromy.clone() - DMatrix::identity(2, 2)).amax();
        assert!(distance < 1e-8, "e = {e}: Φ(2π) − I = {distance:e}");
        // Next to it, the motion is bounded on both sides (|tr Φ| < 2).
        for k in [1.0 / 3.0 - 0.01, 1.0 / 3.0 + 0.01] {
            assert!(pitch_trace(k, e).unwrap().abs() < 2.0, "e = {e}, k = {k}");
        }
    }
}

#[test]
fn elliptic_pitch_forced_response_at_small_e_is_the_first_order_one() {
    // To first order in e: θ'' + 3kθ = 2e sin ν, so θ = 2e sin ν / (3k − 1).
    let (k, e) = (0.5, 1e-4);
    let times = [std::f64::consts::FRAC_PI_2, 2.0, 4.0];
    let states = lagrange_runtime::floquet::periodic_response_of(&pitch(k, e), &times, &floquet_tolerances()).unwrap();
    for (state, nu) in states.iter().zip(times) {
        let first_order = 2.0 * e * nu.sin() / (3.0 * k - 1.0);
        assert!(
            (state[0] - first_order).abs() < 1e-3 * (2.0 * e / (3.0 * k - 1.0)),
            "ν = {nu}: {} vs {first_order}",
            state[0]
        );
    }
}
