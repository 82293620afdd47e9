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
        constraints: None,
    };
    let linear = Linear {
        operating_point: OperatingPoint { coordinates: vec![Expr::zero()], rates: vec![Expr::zero()], inputs: vec![], unknowns: vec![] },
        unknowns: vec![],
        mass: vec![vec![input]],
        damping: vec![vec![Expr::zero()]],
        stiffness: vec![vec![stiffness]],
        input: vec![vec![]],
        forcing: vec![],
        residual: vec![],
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

/// A one-coordinate model named to collide with everything a module may hold, and forcing
/// terms that exercise the literals, powers and signs of the emitter.
fn hostile_emission() -> String {
    let mut builder = ModelBuilder::new("Hostile", "");
    let x = builder.coordinate("ψ", "");
    let keyword = builder.parameter("r#type", "");
    let variant = builder.parameter("None", "");
    let input = builder.input("Some", "");
    let half = Expr::Number(lagrange_syntax::Rational::new(1, 2).unwrap());
    builder.kinetic(half.clone() * keyword.clone() * x.rate().powi(2));
    builder.force(x, input.clone());
    let model = builder.build().unwrap();
    let pi = Expr::symbol(lagrange_syntax::Symbol::Pi);
    let sixth = Expr::Number(lagrange_syntax::Rational::new(1, 6).unwrap());
    let forcing = Expr::sum([
        Expr::integer(-1).pow(Expr::integer(3)),
        (sixth * pi).sin(),
        Expr::integer(2).sqrt(),
        x.value().pow(Expr::integer(3_000_000_000)),
        x.value().pow(Expr::integer(i32::MIN as i128)),
        x.value().pow(half.clone()),
        x.value().pow(Expr::Number(lagrange_syntax::Rational::new(1, 3).unwrap())),
        Expr::integer(-2) * variant.clone() * x.value(),
        -(Expr::integer(3).sqrt()),
        input,
    ]);
    let equations = Equations {
        mass_matrix: vec![vec![keyword]],
        forcing: vec![forcing],
        kinetic: model.kinetic.clone(),
        potential: Expr::zero(),
        dissipation: Expr::zero(),
        applied_forces: vec![],
        first_order: None,
        speeds: None,
        constraints: None,
    };
    emit(&model, "test", &equations, None).text
}

#[test]
fn numbers_are_typed_and_never_negative_receivers() {
    let text = hostile_emission();
    for expected in [
        "(-1f64).powi(3)",
        "(0.16666666666666666f64 * ::core::f64::consts::PI).sin()",
        "2f64.sqrt()",
        "ψ.powf(3000000000f64)",
        "ψ.powi(-2147483648)",
        "ψ.sqrt()",
        "ψ.powf(0.3333333333333333f64)",
        "- 2f64 * None_ * ψ",
        "- 3f64.sqrt()",
    ] {
        assert!(text.contains(expected), "`{expected}` missing from\n{text}");
    }
    assert!(syn::parse_file(&text).is_ok());
}

#[test]
fn generated_items_are_isolated_from_the_including_module() {
    let text = hostile_emission();
    for expected in [
        "::core::clone::Clone,",
        "::core::marker::Copy,",
        "::core::fmt::Debug,",
        "::core::cmp::PartialEq",
        "pub struct Hostile {",
        "pub r#type: ::core::primitive::f64,",
        "pub None: ::core::primitive::f64,",
        "mod __lagrange_hostile {",
        "impl super::Hostile {",
        "impl ::lagrange_runtime::Mechanical<1, 1> for super::Hostile {",
        "let r#type = self.r#type;",
        "let None_ = self.None;",
        "let Some_ = u[0];",
        "::core::result::Result<",
    ] {
        assert!(text.contains(expected), "`{expected}` missing from\n{text}");
    }
    // Only the struct stands in the including module; everything else is in the child module.
    let file = syn::parse_file(&text).unwrap();
    assert_eq!(file.items.len(), 2, "{text}");
    assert!(!text.contains(" f64") && !text.contains("<f64") && !text.contains(" Result<"), "{text}");
}

/// A model built by hand past the builder's checks: names that are no identifiers, and a
/// definition left in the equations. Emission still succeeds, and the file still parses.
#[test]
fn emission_never_panics_on_names_or_symbols() {
    let (mut model, mut equations, _) = colliding_model();
    model.name = "self".into();
    model.coordinates[0].name = "a b".into();
    model.parameters[0].name = "self".into();
    model.parameters[1].name = String::new();
    equations.forcing[0] = Expr::symbol(lagrange_syntax::Symbol::Definition(7)) + Expr::integer(i128::MIN + 1).pow(Expr::integer(i128::MAX));
    let text = emit(&model, "test", &equations, None).text;
    assert!(syn::parse_file(&text).is_ok(), "{text}");
    for expected in
        ["pub struct _self_ {", "pub _self_: ::core::primitive::f64,", "pub __: ::core::primitive::f64,", "let _a_b_ = q[0];", "::core::compile_error!"]
    {
        assert!(text.contains(expected), "`{expected}` missing from\n{text}");
    }
}

/// The angle-sum identities, both ways: combined products read as sines and cosines of sums
/// and differences, parameters are collected, and expanding the result again (through
/// `expand_angles`) gives back exactly the expansion it came from, on pseudo-random sums too.
#[test]
fn angles_combine_and_expand_back_exactly() {
    crate::hold_symbolica_lock();
    use symbolica::atom::{Atom, AtomCore, Symbol as Cas};
    let variable = |name: &str| Atom::var(symbolica::symbol!(name));
    let (a, b, c) = (variable("trig_a"), variable("trig_b"), variable("trig_c"));
    let (m1, m2, l) = (variable("trig_m1"), variable("trig_m2"), variable("trig_l"));
    let parameters = [m1.clone(), m2.clone(), l.clone()];
    let is_parameter = |symbol: Cas| parameters.iter().any(|parameter| parameter == &Atom::var(symbol));
    let (sin, cos) = (|x: &Atom| Cas::SIN.call(x), |x: &Atom| Cas::COS.call(x));
    let same = |left: &Atom, right: &Atom| (crate::trig::expand_angles(left) - crate::trig::expand_angles(right)).expand().is_zero();
    // The four identities, each with a common factor.
    let cases = [
        (&cos(&a) * &cos(&b) + &sin(&a) * &sin(&b), cos(&(&a - &b))),
        (&cos(&a) * &cos(&b) - &sin(&a) * &sin(&b), cos(&(&a + &b))),
        (&sin(&a) * &cos(&b) + &cos(&a) * &sin(&b), sin(&(&a + &b))),
        (&sin(&a) * &cos(&b) - &cos(&a) * &sin(&b), sin(&(&a - &b))),
    ];
    for (products, expected) in cases {
        let input = (&m2 * &l * &products).expand();
        let combined = crate::trig::combine_angles(&input, &is_parameter);
        assert!((&combined - &m2 * &l * &expected).expand().is_zero(), "{products} gave {combined}");
    }
    // Parameters collected, a common factor taken out, the sign outside.
    let input = (-&m1 * &l * &l * sin(&c) - &m2 * &l * &l * sin(&c)).expand();
    let combined = crate::trig::combine_angles(&input, &is_parameter);
    let expected = -(&m1 + &m2) * &l * &l * sin(&c);
    assert!(combined == expected || (&combined - &expected).expand().is_zero() && combined.nterms() == 1, "{combined}");
    // The numbers' common divisor comes out too: −3 m₁ c + 3 m₂ c = 3 (m₂ − m₁) c.
    let input = (Atom::num(-3) * &m1 * sin(&c) + Atom::num(3) * &m2 * sin(&c)).expand();
    let combined = crate::trig::combine_angles(&input, &is_parameter);
    assert_eq!(combined, Atom::num(3) * (&m2 - &m1) * sin(&c), "{combined}");
    // Pseudo-random sums of products of sines and cosines of three angles and their sums:
    // combining never changes the value.
    let angles = [a.clone(), b.clone(), c.clone(), &a - &c];
    let mut state = 7u64;
    let mut next = |below: u64| {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 33) % below
    };
    for _ in 0..40 {
        let mut sum = Atom::num(0);
        for _ in 0..(1 + next(6)) {
            let mut term = Atom::num(next(5) as i64 - 2) * &parameters[next(3) as usize];
            for _ in 0..(1 + next(3)) {
                let angle = &angles[next(4) as usize];
                term *= if next(2) == 0 { sin(angle) } else { cos(angle) };
            }
            sum += term;
        }
        let expanded = crate::trig::expand_angles(&sum).expand();
        let combined = crate::trig::combine_angles(&expanded, &is_parameter);
        assert!(same(&combined, &expanded), "{expanded} gave {combined}");
    }
}
