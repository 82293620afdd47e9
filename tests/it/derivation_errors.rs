//! What only the derivation can see is an error from `derive_equations` or `linearize`, never
//! a panic: an operating point that is not an equilibrium (with its residual), a singular or
//! indefinite mass matrix, and a kinetic energy that is not quadratic in the rates.

use lagrange_codegen::{derive_equations, linearize, DerivationError};
use lagrange_syntax::parse_model;
use quote::quote;

fn derivation_error(tokens: proc_macro2::TokenStream) -> DerivationError {
    let model = parse_model(tokens).unwrap();
    match derive_equations(&model) {
        Err(error) => error,
        Ok(equations) => linearize(&model, &equations).unwrap_err(),
    }
}

#[test]
fn tilted_pendulum_is_not_an_equilibrium() {
    let error = derivation_error(quote! {
        pub struct Tilted;
        coordinates { theta }
        parameters { m, l, g }
        kinetic = m / 2 * (l * theta.dot()).powi(2);
        potential = -m * g * l * cos(theta);
        operating_point { theta = 1 }
    });
    // The residual is the gravity torque −m g l sin(1) at θ = 1.
    assert_eq!(error, DerivationError::NotAnOperatingPoint { coordinate: "theta".into(), residual: "-m*l*g*sin(1)".into() });
    assert!(error.to_string().contains("not an equilibrium or steady motion"));
}

#[test]
fn spinning_spring_needs_its_stretched_length() {
    // A mass on a spring in a plane spinning at rate s: r = l0 is not a steady motion (the
    // centrifugal force m r s² is unbalanced), r = k l0 / (k − m s²) is.
    let unbalanced = derivation_error(quote! {
        pub struct Spinner;
        coordinates { r, phi }
        parameters { m, k, l0, s }
        kinetic = m / 2 * (r.dot().powi(2) + (r * phi.dot()).powi(2));
        potential = k / 2 * (r - l0).powi(2);
        operating_point { r = l0, phi.dot() = s }
    });
    assert!(matches!(unbalanced, DerivationError::NotAnOperatingPoint { ref coordinate, .. } if coordinate == "r"), "{unbalanced}");
    let model = parse_model(quote! {
        pub struct Spinner;
        coordinates { r, phi }
        parameters { m, k, l0, s }
        let radius = k * l0 / (k - m * s.powi(2));
        kinetic = m / 2 * (r.dot().powi(2) + (r * phi.dot()).powi(2));
        potential = k / 2 * (r - l0).powi(2);
        operating_point { r = radius, phi.dot() = s }
    })
    .unwrap();
    let linear = linearize(&model, &derive_equations(&model).unwrap()).unwrap();
    // The gyroscopic coupling survives in C₀, antisymmetric: from f_r = m r φ̇² − k (r − l0) and
    // f_φ = −2 m r ṙ φ̇ (with m r² φ̈ on the left), C₀ = −∂f/∂q̇ has C₀[r][φ] = −2 m r₀ s and
    // C₀[φ][r] = +2 m r₀ s, with r₀ = k l0 / (k − m s²).
    let (m, k, l0, s) = (1.5, 40.0, 0.8, 2.0);
    let value = |expr: &lagrange_syntax::Expr| expr.eval(&|symbol| match symbol {
        lagrange_syntax::Symbol::Parameter(index) => [m, k, l0, s][index],
        _ => f64::NAN,
    });
    let radius = k * l0 / (k - m * s * s);
    assert!((value(&linear.damping[0][1]) + 2.0 * m * radius * s).abs() < 1e-12);
    assert!((value(&linear.damping[1][0]) - 2.0 * m * radius * s).abs() < 1e-12);
    assert_eq!(value(&linear.damping[0][0]), 0.0);
}

#[test]
fn missing_rate_gives_a_singular_mass_matrix() {
    let error = derivation_error(quote! {
        pub struct Massless;
        coordinates { x, y }
        parameters { m, k }
        kinetic = m / 2 * x.dot().powi(2);
        potential = k / 2 * (x.powi(2) + y.powi(2));
    });
    assert!(matches!(error, DerivationError::SingularMassMatrix { .. }), "{error}");
}

#[test]
fn negative_kinetic_energy_is_not_positive_definite() {
    let error = derivation_error(quote! {
        pub struct Negative;
        coordinates { x }
        parameters { m }
        kinetic = -m / 2 * x.dot().powi(2);
    });
    assert!(matches!(error, DerivationError::MassMatrixNotPositiveDefinite { .. }), "{error}");
}

#[test]
fn quartic_kinetic_energy_is_not_quadratic() {
    let error = derivation_error(quote! {
        pub struct Quartic;
        coordinates { x }
        parameters { m }
        kinetic = m * x.dot().powi(4);
    });
    assert_eq!(error, DerivationError::NotQuadraticInRates { entry: "M[x][x]".into(), rate: "x.dot()".into() });
}
