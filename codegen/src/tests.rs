//! Unit tests of emission, on hand-written equations (no CAS needed).

use crate::{emit, Equations, Linear};
use lagrange_syntax::{Expr, ModelBuilder, OperatingPoint};

/// A torsional oscillator whose parameter names collide with the generated code's locals.
fn colliding_model() -> (lagrange_syntax::Model, Equations, Linear) {
    let mut builder = ModelBuilder::new("Torsion", "");
    let angle = builder.coordinate("angle", "");
    let stiffness = builder.parameter("stiffness", "");
    let input = builder.parameter("input", "");
    let half = || Expr::from(1) / Expr::from(2);
    builder.kinetic(half() * input.clone() * angle.rate().powi(2));
    builder.potential(half() * stiffness.clone() * angle.value().powi(2));
    let model = builder.build().unwrap();
    let equations = Equations {
        mass_matrix: vec![vec![input.clone()]],
        forcing: vec![-(stiffness.clone() * angle.value())],
        kinetic: model.kinetic.clone(),
        potential: model.potential.clone(),
        dissipation: Expr::zero(),
        applied_forces: vec![],
        first_order: None,
        speeds: None,
    };
    let linear = Linear {
        operating_point: OperatingPoint { coordinates: vec![Expr::zero()], rates: vec![Expr::zero()], inputs: vec![], unknowns: vec![] },
        unknowns: vec![],
        mass: vec![vec![input]],
        damping: vec![vec![Expr::zero()]],
        stiffness: vec![vec![stiffness]],
        input: vec![vec![]],
        forcing: vec![],
    };
    (model, equations, linear)
}

#[test]
fn parameter_names_never_shadow_generated_locals() {
    let (model, equations, linear) = colliding_model();
    let analysis = crate::analyze(&model, &equations, &linear).unwrap();
    let text = emit(&model, "test", &equations, Some((&linear, &analysis))).text;
    assert!(text.contains("let stiffness_ = self.stiffness;"), "{text}");
    assert!(text.contains("stiffness[(0, 0)] = stiffness_;"), "{text}");
    assert!(syn::parse_file(&text).is_ok());
}

#[test]
fn emission_is_deterministic() {
    let (model, equations, linear) = colliding_model();
    let analysis = crate::analyze(&model, &equations, &linear).unwrap();
    let first = emit(&model, "test", &equations, Some((&linear, &analysis))).text;
    let second = emit(&model, "test", &equations, Some((&linear, &analysis))).text;
    assert_eq!(first, second);
}

#[test]
fn determinant_has_the_right_sign_at_every_size() {
    crate::hold_symbolica_lock();
    use symbolica::atom::{Atom, AtomCore};
    // diag(2, 3, 5, 7) with one off-diagonal pair: closed forms 2, 6, 2·(15 − 1), 2·(15 − 1)·7.
    let entry = |i: usize, j: usize| -> Atom {
        match (i, j) {
            (i, j) if i == j => Atom::num([2, 3, 5, 7][i]),
            (1, 2) | (2, 1) => Atom::num(1),
            _ => Atom::num(0),
        }
    };
    for (size, expected) in [(1, 2), (2, 6), (3, 28), (4, 196)] {
        let matrix: Vec<Vec<Atom>> = (0..size).map(|i| (0..size).map(|j| entry(i, j)).collect()).collect();
        assert_eq!(crate::analysis::determinant(&matrix).expand(), Atom::num(expected), "size {size}");
    }
    // An antidiagonal 3×3 of ones has determinant −1.
    let antidiagonal: Vec<Vec<Atom>> = (0..3).map(|i| (0..3).map(|j| Atom::num(if i + j == 2 { 1 } else { 0 })).collect()).collect();
    assert_eq!(crate::analysis::determinant(&antidiagonal).expand(), Atom::num(-1));
}
