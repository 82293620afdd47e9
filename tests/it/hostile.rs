//! The model of `models/src/hostile.rs`, whose module is hostile to generated code: that
//! `lagrange-models` compiles is most of the test. Here its numbers against the closed form.

use lagrange_models::Hostile;
use lagrange_runtime::nalgebra::SVector;
use lagrange_runtime::traits::{Linearized, Mechanical, StateSpace};

const MODEL: Hostile = Hostile { m: 1.5, r#type: 4.0, g: 9.81, l: 0.8, eps: 0.3 };

fn assert_close(actual: f64, expected: f64, what: &str) {
    assert!((actual - expected).abs() <= 1e-12 * expected.abs().max(1.0), "{what}: {actual} vs {expected}");
}

/// With T = m/2 (ẋ² + l² ψ̇²) and V = √2 type x²/2 + 2 sin(π/6) m g l (1 − cos ψ) + ε x^3000000000,
/// where 2 sin(π/6) = 1 and, for |x| < 1, x^3000000000 and its derivatives are 0 in `f64`:
/// ẍ = (−√2 type x + Some) / m and ψ̈ = −(g/l) sin ψ.
#[test]
fn right_hand_side_matches_the_closed_form() {
    let (m, stiffness, g, l) = (MODEL.m, MODEL.r#type * 2f64.sqrt(), MODEL.g, MODEL.l);
    for [x, psi, x_dot, psi_dot, force] in
        [[0.3, 0.4, -0.2, 0.7, 1.1], [-0.6, -1.2, 0.5, -0.3, -0.4], [0.99, 3.0, 0.0, 2.0, 0.0]]
    {
        let rate = MODEL.rhs(0.0, &SVector::from([x, psi, x_dot, psi_dot]), &SVector::from([force])).unwrap();
        let expected = [x_dot, psi_dot, (force - stiffness * x) / m, -(g / l) * psi.sin()];
        for (index, (actual, expected)) in rate.iter().zip(expected).enumerate() {
            assert_close(*actual, expected, &format!("rhs[{index}] at x = {x}, ψ = {psi}"));
        }
        let potential = MODEL.potential_energy(0.0, &SVector::from([x, psi]), &SVector::from([force]));
        assert_close(potential, stiffness * x * x / 2.0 + m * g * l * (1.0 - psi.cos()), "potential energy");
    }
}

/// The operating point is `ψ = (-1)⁴ − 1 = 0` and `Some = (-2)⁴ − 16 = 0`: a negative constant
/// raised to a power must not read as the negation of a power (that gives −2 and −32). The linear
/// stiffness is diag(√2 type, m g l).
#[test]
fn operating_point_and_stiffness() {
    let (q, q_dot, u) = MODEL.operating_point();
    assert_eq!((q.as_slice(), q_dot.as_slice(), u.as_slice()), (&[0.0, 0.0][..], &[0.0, 0.0][..], &[0.0][..]));
    let stiffness = MODEL.linear_stiffness();
    assert_close(stiffness[(0, 0)], MODEL.r#type * 2f64.sqrt(), "K[x, x]");
    assert_close(stiffness[(1, 1)], MODEL.m * MODEL.g * MODEL.l, "K[ψ, ψ]");
    assert_eq!((stiffness[(0, 1)], stiffness[(1, 0)]), (0.0, 0.0));
    assert_eq!(Hostile::COORDINATES, ["x", "ψ"]);
    assert_eq!(Hostile::INPUTS, ["Some"]);
}
