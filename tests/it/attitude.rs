//! A rigid satellite's attitude in a circular orbit against the classical results: pitch
//! ω² = 3n²(A − C)/B, the roll–yaw quartic s⁴ + (1 + 3k₁ + k₁k₃)s² + 4k₁k₃ = 0 (Hughes,
//! Spacecraft Attitude Dynamics, §9.3; s in units of n, k₁ = (B − C)/A, k₃ = (B − A)/C), and
//! the DeBra–Delp stability conditions over a grid of inertias.

use lagrange_models::GravityGradientAttitude;
use lagrange_runtime::modal::eigenvalues;
use lagrange_runtime::nalgebra::Complex;
use lagrange_runtime::traits::Linearized;

/// The closed-form eigenvalues: the pitch pair and the roll–yaw quartic's four roots.
fn closed_form(a: f64, b: f64, c: f64, n: f64) -> Vec<Complex<f64>> {
    let (k1, k3) = ((b - c) / a, (b - a) / c);
    let pitch = Complex::new(-3.0 * (a - c) / b, 0.0);
    let (linear, constant) = (1.0 + 3.0 * k1 + k1 * k3, 4.0 * k1 * k3);
    let root = Complex::new(linear * linear - 4.0 * constant, 0.0).sqrt();
    let squares = [pitch, (-linear + root) / 2.0, (-linear - root) / 2.0];
    squares.iter().flat_map(|square| [square.sqrt() * n, -square.sqrt() * n]).collect()
}

fn sorted(mut values: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    values.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    values
}

#[test]
fn attitude_modes_are_the_pitch_pair_and_the_roll_yaw_quartic() {
    let n = 1.3e-3;
    for (a, b, c) in [(1.0, 1.5, 0.7), (2.0, 3.0, 1.5), (1.2, 1.0, 0.9), (0.8, 1.1, 1.0)] {
        let satellite = GravityGradientAttitude { roll_inertia: a, pitch_inertia: b, yaw_inertia: c, n };
        let actual = sorted(eigenvalues(&satellite.state_matrix().unwrap()).unwrap());
        let expected = sorted(closed_form(a, b, c, n));
        for (x, y) in actual.iter().zip(&expected) {
            assert!((x - y).norm() < 1e-9 * n, "A = {a}, B = {b}, C = {c}: {actual:?} vs {expected:?}");
        }
    }
    // Pitch alone: ω² = 3n²(A − C)/B.
    let pitch_only = GravityGradientAttitude { roll_inertia: 2.0, pitch_inertia: 1.5, yaw_inertia: 1.0, n: 1.0 };
    let stiffness = pitch_only.linear_stiffness();
    let mass = pitch_only.linear_mass();
    assert!((stiffness[(1, 1)] / mass[(1, 1)] - 3.0 * (2.0 - 1.0) / 1.5).abs() < 1e-12);
}

#[test]
fn attitude_stability_is_debra_delp_over_a_grid_of_inertias() {
    let mut checked = 0;
    let grid = (1..=9).flat_map(|i| (1..=9).flat_map(move |j| [0.7, 1.0, 1.3].map(move |b| (i, j, b))));
    for (i, j, b) in grid {
        let (a, c) = (0.2 * i as f64, 0.2 * j as f64);
        let (k1, k3) = ((b - c) / a, (b - a) / c);
        let linear = 1.0 + 3.0 * k1 + k1 * k3;
        let margins = [(a - c) / b, k1 * k3, linear - 4.0 * (k1 * k3).abs().sqrt()];
        if margins.iter().any(|margin| margin.abs() < 1e-6) {
            continue; // on a boundary
        }
        let expected = margins.iter().all(|margin| *margin > 0.0);
        let satellite = GravityGradientAttitude { roll_inertia: a, pitch_inertia: b, yaw_inertia: c, n: 1.0 };
        let values = eigenvalues(&satellite.state_matrix().unwrap()).unwrap();
        let stable = values.iter().all(|value| value.re.abs() < 1e-7);
        assert_eq!(stable, expected, "A = {a}, B = {b}, C = {c}: k1 = {k1}, k3 = {k3}, eigenvalues {values:?}");
        checked += 1;
    }
    // 81 × 3 points less those on a boundary (A = C, B = A or B = C).
    assert!(checked > 170, "{checked} grid points");
}
