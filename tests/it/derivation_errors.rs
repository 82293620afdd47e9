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
    assert_eq!(
        error,
        DerivationError::NotAnOperatingPoint { coordinate: "theta".into(), residual: "-m*l*g*sin(1)".into() }
    );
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
    assert!(
        matches!(unbalanced, DerivationError::NotAnOperatingPoint { ref coordinate, .. } if coordinate == "r"),
        "{unbalanced}"
    );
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
    let value = |expr: &lagrange_syntax::Expr| {
        expr.eval(&|symbol| match symbol {
            lagrange_syntax::Symbol::Parameter(index) => [m, k, l0, s][index],
            _ => f64::NAN,
        })
    };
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

/// A mass on a spring in a plane, whirling at rate `s`: the steady radius is solved from the
/// radial equation, k (r − 1) = m r s², so r_eq = k / (k − m s²) (closed form).
fn whirling_spring(groups: proc_macro2::TokenStream, radial_force: proc_macro2::TokenStream) -> lagrange_syntax::Model {
    parse_model(quote! {
        pub struct Whirl;
        coordinates { r, theta }
        parameters { m, k, s }
        kinetic = m / 2 * (r.dot().powi(2) + (r * theta.dot()).powi(2));
        potential = k / 2 * (r - 1).powi(2);
        forces { r: #radial_force }
        operating_point { r = solve(r_eq), theta.dot() = s }
        nondimensional { time = s * t, energy = m * r_eq.powi(2) * s.powi(2), r = r_eq }
        groups { #groups }
    })
    .unwrap()
}

#[test]
fn steady_radius_is_solved_and_theta_is_cyclic() {
    let model = whirling_spring(quote! { k_bar = k / (m * s.powi(2)) }, quote! { 0 });
    let equations = derive_equations(&model).unwrap();
    let linear = linearize(&model, &equations).unwrap();
    let analysis = lagrange_codegen::analyze(&model, &equations, &linear).unwrap();
    let closed_form = lagrange_syntax::Expr::Symbol(lagrange_syntax::Symbol::Parameter(1))
        / (lagrange_syntax::Expr::Symbol(lagrange_syntax::Symbol::Parameter(1))
            - lagrange_syntax::Expr::Symbol(lagrange_syntax::Symbol::Parameter(0))
                * lagrange_syntax::Expr::Symbol(lagrange_syntax::Symbol::Parameter(2))
                    .pow(lagrange_syntax::Expr::integer(2)));
    assert!(
        lagrange_codegen::symbolically_equal(&linear.unknowns[0], &closed_form).unwrap(),
        "{}",
        model.display(&linear.unknowns[0])
    );
    assert_eq!(analysis.cyclic, [1]);
    // Radial stiffness (k − m s²) over m s², plus 4 from eliminating θ' (the Coriolis coupling
    // 2 r s squared over the r² inertia): r̄'' + (k̄ + 3) r̄ = 0, the point-mass case of Bainum's
    // paper with Γ = 1.
    let reduced = analysis.reduced.unwrap();
    let k_bar = lagrange_syntax::Expr::Symbol(lagrange_syntax::Symbol::Group(0));
    assert!(
        lagrange_codegen::symbolically_equal(&reduced.stiffness[0][0], &(k_bar + lagrange_syntax::Expr::integer(3)))
            .unwrap(),
        "{}",
        model.display(&reduced.stiffness[0][0])
    );
}

#[test]
fn an_entry_outside_the_groups_is_an_error() {
    // k/m is not a group of this nondimensionalisation: s is left over.
    let model = whirling_spring(quote! { k_per_m = k / m }, quote! { 0 });
    let equations = derive_equations(&model).unwrap();
    let linear = linearize(&model, &equations).unwrap();
    let error = lagrange_codegen::analyze(&model, &equations, &linear).unwrap_err();
    assert!(
        matches!(&error, DerivationError::NotInGroups { entry, remainder } if entry == "stiffness(r, r)" && remainder.contains("still depends on s")),
        "{error}"
    );
}

#[test]
fn an_unknown_that_enters_nonlinearly_is_an_error() {
    // A radial force −c r³ makes the steady-radius equation cubic in r_eq.
    let model = whirling_spring(quote! { k_bar = k / (m * s.powi(2)) }, quote! { -k * r.powi(3) });
    let equations = derive_equations(&model).unwrap();
    let error = linearize(&model, &equations).unwrap_err();
    assert_eq!(
        error,
        DerivationError::UnknownNotSolvable {
            unknown: "r_eq".into(),
            coordinate: "r".into(),
            reason: "the equation is not linear in it".into()
        }
    );
}

/// Through `generate`, which is where a constrained model's operating point is checked.
fn generation_error(tokens: proc_macro2::TokenStream) -> DerivationError {
    let model = parse_model(tokens).unwrap();
    lagrange_codegen::generate(&model, "test").map(|_| ()).unwrap_err()
}

#[test]
fn a_rolling_constraint_quadratic_in_the_rates_is_an_error() {
    // `(x.dot() + 1)^2 − x.dot()^2` would be linear; `x.dot()^2` is not, which only the
    // multiplied-out form shows.
    let error = generation_error(quote! {
        pub struct Skid;
        coordinates { x, y }
        parameters { m, r }
        kinetic = m / 2 * (x.dot().powi(2) + y.dot().powi(2));
        rolling { skid: x.dot().powi(2) - r * y.dot() }
        operating_point { none }
    });
    assert!(matches!(&error, DerivationError::Constraint { constraint, .. } if constraint == "skid"), "{error:?}");
    assert!(error.to_string().contains("not linear in the rates"), "{error}");
    // Linear once multiplied out: accepted.
    let model = parse_model(quote! {
        pub struct Slide;
        coordinates { x, y }
        parameters { m, r }
        kinetic = m / 2 * (x.dot().powi(2) + y.dot().powi(2));
        rolling { slide: (x.dot() + r).powi(2) - x.dot().powi(2) - y.dot() }
        operating_point { none }
    })
    .unwrap();
    lagrange_codegen::generate(&model, "test").unwrap();
}

#[test]
fn an_operating_point_off_the_constraints_is_an_error() {
    let error = generation_error(quote! {
        pub struct Off;
        coordinates { x, y }
        parameters { m, l, g }
        kinetic = m / 2 * (x.dot().powi(2) + y.dot().powi(2));
        potential = m * g * y;
        constraints { rod: x.powi(2) + y.powi(2) - l.powi(2) }
        operating_point { y = -2 * l }
    });
    assert!(
        matches!(&error, DerivationError::Constraint { constraint, reason } if constraint == "rod" && reason.contains("violates")),
        "{error:?}"
    );
    // A rolling constraint is a velocity constraint: the point's rates must satisfy it.
    let slipping = generation_error(quote! {
        pub struct Wheel;
        coordinates { x, phi }
        parameters { m, r, w }
        kinetic = m / 2 * (x.dot().powi(2) + (r * phi.dot()).powi(2));
        rolling { no_slip: x.dot() - r * phi.dot() }
        operating_point { phi.dot() = w }
    });
    assert!(
        matches!(&slipping, DerivationError::Constraint { constraint, .. } if constraint == "no_slip"),
        "{slipping:?}"
    );
}
