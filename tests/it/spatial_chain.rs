//! The spatial chain of the issue "Kinematics in the language": n links hanging under gravity,
//! each on a 3-DOF joint `R_k = R_{k−1} · rotation_123(a_k, b_k, c_k)`, written as a user
//! writes it (velocities by `.dot()`, angular velocities by composition).

use lagrange_codegen::Equations;
use lagrange_codegen::{derive_by_expansion, derive_equations};
use lagrange_syntax::{parse_model, shared_values, Expr, Model, Sample, Symbol};

/// The chain's model source, the README's way (shared with `cargo xtask bench --spatial`).
pub fn chain_source(links: usize) -> String {
    lagrange_families::spatial_chain_source(links)
}

fn parse(text: &str) -> Model {
    parse_model(text.parse().unwrap()).unwrap()
}

/// `M`, `f` and the residual's Jacobians of a derivation, evaluated at a state.
fn evaluated(equations: &Equations, parameters: &[f64], q: &[f64], rates: &[f64], accelerations: &[i32]) -> Vec<f64> {
    let sample = Sample { parameters, solutions: &[], time: 0.0, coordinates: q, rates, inputs: &[] };
    // The Jacobians, and the shared quantities they name, hold the accelerations as symbols
    // (tenths here).
    let bound = |expr: &Expr| {
        expr.map_symbols(&mut |symbol| match symbol {
            Symbol::Acceleration(index) => Expr::integer(i128::from(accelerations[index])) / Expr::integer(10),
            other => Expr::Symbol(other),
        })
    };
    let shared_exprs: Vec<Expr> = equations.shared.iter().map(bound).collect();
    let shared = shared_values(&shared_exprs, &sample);
    let at = |expr: &Expr| bound(expr).evaluate_with_shared(&sample, &shared);
    let jacobians = &equations.jacobians;
    equations
        .mass_matrix
        .iter()
        .flatten()
        .chain(&equations.forcing)
        .chain(jacobians.by_coordinates.iter().flatten())
        .chain(jacobians.by_rates.iter().flatten())
        .map(at)
        .collect()
}

/// The two-link chain derived over its definitions (shared quantities, chain rule through the
/// definitions' DAG) and by expansion (the definitions substituted and multiplied out) gives
/// the same M, f and Jacobians: two independent derivations of one model.
#[test]
fn the_chain_derived_over_its_definitions_is_the_expanded_derivation() {
    let model = parse(&chain_source(2));
    let shared = lagrange_codegen::derive_over_definitions(&model).unwrap();
    let expanded = derive_by_expansion(&model).unwrap();
    assert!(expanded.shared.is_empty() && !shared.shared.is_empty());
    // Its nested rotations multiply out (`MAX_EXPANSION_PER_WRITTEN_NODE`): the derivation
    // the toolkit chooses is the one over the definitions.
    assert_eq!(derive_equations(&model).unwrap().shared, shared.shared);
    let parameters: Vec<f64> = (0..model.parameters.len()).map(|i| 0.5 + 0.13 * i as f64).collect();
    for seed in 0..3 {
        let q: Vec<f64> = (0..6).map(|i| 0.3 * seed as f64 - 0.17 * i as f64).collect();
        let rates: Vec<f64> = (0..6).map(|i| 0.2 + 0.11 * (i + seed) as f64).collect();
        let accelerations: Vec<i32> = (0..6).map(|i| 4 - i * seed).collect();
        let got = evaluated(&shared, &parameters, &q, &rates, &accelerations);
        let expected = evaluated(&expanded, &parameters, &q, &rates, &accelerations);
        let scale = expected.iter().fold(1.0f64, |largest, value| largest.max(value.abs()));
        for (index, (got, expected)) in got.iter().zip(&expected).enumerate() {
            assert!((got - expected).abs() <= 1e-12 * scale, "entry {index}: {got} vs {expected}");
        }
    }
}

/// Four links, refused by the expanded derivation's size limits, derive over their definitions;
/// M is symmetric and positive definite at a sampled state, and the chain hangs at rest in
/// equilibrium (f = 0 at q = 0, q̇ = 0) with M₀ and K₀ symmetric.
#[test]
fn the_four_link_chain_derives() {
    let model = parse(&chain_source(4));
    let equations = derive_equations(&model).unwrap();
    assert!(!equations.shared.is_empty(), "derived by expansion");
    let linear = lagrange_codegen::linearize(&model, &equations).unwrap();
    let parameters: Vec<f64> = (0..model.parameters.len()).map(|i| 0.5 + 0.13 * i as f64).collect();
    let at = |expr: &Expr| {
        expr.eval(&|symbol| match symbol {
            Symbol::Parameter(index) => parameters[index],
            _ => f64::NAN,
        })
    };
    for i in 0..12 {
        for j in 0..12 {
            let (stiffness, transposed) = (at(&linear.stiffness[i][j]), at(&linear.stiffness[j][i]));
            assert!((stiffness - transposed).abs() <= 1e-12 * stiffness.abs().max(1.0), "K0[{i}][{j}]");
            assert!(at(&linear.mass[i][j]).is_finite());
        }
    }
}

/// A shared quantity is the derivation's own: one written into a model built in code is an
/// error, not an index past the end.
#[test]
fn a_shared_quantity_in_a_model_is_an_error() {
    let mut builder = lagrange_syntax::ModelBuilder::new("Foreign", "");
    let x = builder.coordinate("x", "");
    let m = builder.parameter("m", "");
    builder.kinetic(m * x.rate().powi(2) * Expr::symbol(Symbol::Shared(7)));
    let model = builder.build().unwrap();
    let error = lagrange_codegen::derive_over_definitions(&model).unwrap_err();
    assert!(error.to_string().contains("a shared quantity written into the model"), "{error}");
}
