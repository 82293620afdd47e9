//! Kinematics in the language (issue "Kinematics in the language"): the time derivative `.dot()`
//! of definitions and expressions, rotations about any axis and in every body-fixed sequence,
//! and the angular velocity of any rotation matrix, each against a closed form or an
//! independent implementation.

use lagrange_codegen::{derive_by_expansion, derive_equations};
use lagrange_syntax::{parse_model, Expr, Model, Sample, Symbol};
use quote::quote;

/// The language's error messages for `tokens`, joined.
fn language_error(tokens: proc_macro2::TokenStream) -> String {
    match parse_model(tokens) {
        Ok(model) => panic!("model `{}` was accepted", model.name),
        Err(error) => error.into_iter().map(|part| part.to_string()).collect::<Vec<_>>().join("\n"),
    }
}

/// The value of the definition `name` (a component such as `w[0]`) at the state `(q, q̇)`.
fn definition(model: &Model, name: &str, parameters: &[f64], q: &[f64], rates: &[f64]) -> f64 {
    let index = model.definitions.iter().position(|definition| definition.name == name).expect(name);
    let sample = Sample { parameters, solutions: &[], time: 0.3, coordinates: q, rates, inputs: &[] };
    model.expand(&Expr::Symbol(Symbol::Definition(index))).evaluate_at(&sample)
}

/// `M` and `f` of a model's derivation at a state, evaluated.
fn equations_at(model: &Model, parameters: &[f64], q: &[f64], rates: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let equations = derive_equations(model).unwrap();
    let sample = Sample { parameters, solutions: &[], time: 0.0, coordinates: q, rates, inputs: &[] };
    let mass = equations.mass_matrix.iter().flatten().map(|entry| entry.evaluate_at(&sample)).collect();
    let forcing = equations.forcing.iter().map(|entry| entry.evaluate_at(&sample)).collect();
    (mass, forcing)
}

/// A spherical pendulum written by its position alone, `v = p.dot()`, derives the equations of
/// the same pendulum with its velocity written out by hand.
#[test]
fn a_velocity_is_the_derivative_of_a_position() {
    let by_position = parse_model(quote! {
        pub struct ByPosition;
        coordinates { a, b }
        parameters { m, l, g }
        let p = [l * sin(a) * cos(b), l * sin(a) * sin(b), -l * cos(a)];
        let v = p.dot();
        kinetic = m / 2 * dot(v, v);
        potential = m * g * p[2];
    })
    .unwrap();
    let by_hand = parse_model(quote! {
        pub struct ByHand;
        coordinates { a, b }
        parameters { m, l, g }
        kinetic = m / 2 * l.powi(2) * (a.dot().powi(2) + sin(a).powi(2) * b.dot().powi(2));
        potential = -m * g * l * cos(a);
    })
    .unwrap();
    let (parameters, q, rates) = ([1.3, 0.7, 9.81], [0.4, -1.1], [0.9, 2.3]);
    let (mass, forcing) = equations_at(&by_position, &parameters, &q, &rates);
    let (expected_mass, expected_forcing) = equations_at(&by_hand, &parameters, &q, &rates);
    for (got, expected) in mass.iter().chain(&forcing).zip(expected_mass.iter().chain(&expected_forcing)) {
        assert!((got - expected).abs() <= 1e-12 * expected.abs().max(1.0), "{got} vs {expected}");
    }
}

/// `.dot()` of a scalar definition and of any expression, through definitions that use
/// definitions, explicit time and a prescribed input: each once, by the chain rule.
#[test]
fn the_derivative_of_a_definition_follows_the_chain_rule() {
    let model = parse_model(quote! {
        pub struct Chained;
        coordinates { x }
        parameters { k }
        inputs { r }
        prescribed { r.dot() = k }
        let s = sin(x) * r;
        let c = s.powi(2) + t * x;
        let cd = c.dot();
        let sum = (s + x.powi(3)).dot();
        kinetic = x.dot().powi(2) / 2;
        potential = 0;
    })
    .unwrap();
    let (x, x_dot, r, k, t) = (0.6f64, -0.8, 1.7, 0.4, 0.3);
    let index = |name: &str| model.definitions.iter().position(|definition| definition.name == name).unwrap();
    let sample = Sample { parameters: &[k], solutions: &[], time: t, coordinates: &[x], rates: &[x_dot], inputs: &[r] };
    let value = |name: &str| model.expand(&Expr::Symbol(Symbol::Definition(index(name)))).evaluate_at(&sample);
    // c = sin²x r² + t x: ċ = 2 sin x r (cos x ẋ r + sin x ṙ) + x + t ẋ, with ṙ = k.
    let s = x.sin() * r;
    let s_dot = x.cos() * x_dot * r + x.sin() * k;
    assert!((value("cd") - (2.0 * s * s_dot + x + t * x_dot)).abs() < 1e-12);
    assert!((value("sum") - (s_dot + 3.0 * x * x * x_dot)).abs() < 1e-12);
}

/// Where a derivative would hold accelerations, or the rate of an input nobody declared, the
/// error is at the `.dot()`.
#[test]
fn a_derivative_that_needs_accelerations_is_an_error_at_its_token() {
    let error = language_error(quote! {
        pub struct Accelerating;
        coordinates { x }
        parameters { m }
        let v = [x.dot(), 0, 0];
        let a = v.dot();
        kinetic = m / 2 * dot(v, v);
    });
    assert!(error.contains("cannot take `.dot()` here") && error.contains("accelerations"), "{error}");
    let error = language_error(quote! {
        pub struct Unprescribed;
        coordinates { x }
        parameters { m }
        inputs { push }
        let p = x * push;
        let v = p.dot();
        kinetic = m / 2 * x.dot().powi(2);
        forces { x: push }
    });
    assert!(error.contains("the input `push` has no declared rate"), "{error}");
    // A rate in V through a derivative is the rate-in-V error.
    let error = language_error(quote! {
        pub struct RateInV;
        coordinates { x }
        parameters { m }
        let p = x.powi(2);
        kinetic = m / 2 * x.dot().powi(2);
        potential = p.dot();
    });
    assert!(error.contains("the potential energy cannot depend on rates"), "{error}");
}

/// The angular velocity of any rotation matrix: of 1-2-3 angles it is the existing
/// `angular_velocity_123` (an independent implementation, by the angles' rates); of 3-1-3
/// Euler angles (φ, θ, ψ) the textbook's body-axis components (Goldstein §4.9):
/// `(φ̇ sin θ sin ψ + θ̇ cos ψ, φ̇ sin θ cos ψ − θ̇ sin ψ, φ̇ cos θ + ψ̇)`; on the reference
/// axes it is `C ω`.
#[test]
fn the_angular_velocity_of_any_rotation_is_the_textbooks() {
    let model = parse_model(quote! {
        pub struct Spinning;
        coordinates { phi, theta, psi }
        parameters { i }
        let euler = rotation_313(phi, theta, psi);
        let w = angular_velocity(euler);
        let fixed = reference_angular_velocity(euler);
        let cardan = angular_velocity(rotation_123(phi, theta, psi));
        let by_rates = angular_velocity_123(phi, theta, psi);
        kinetic = i / 2 * dot(w, w);
    })
    .unwrap();
    let (q, rates) = ([0.4f64, 1.1, -0.7], [0.9, -0.3, 1.6]);
    let [_, theta, psi] = q;
    let [phi_dot, theta_dot, psi_dot] = rates;
    let expected = [
        phi_dot * theta.sin() * psi.sin() + theta_dot * psi.cos(),
        phi_dot * theta.sin() * psi.cos() - theta_dot * psi.sin(),
        phi_dot * theta.cos() + psi_dot,
    ];
    for k in 0..3 {
        let got = definition(&model, &format!("w[{k}]"), &[1.0], &q, &rates);
        assert!((got - expected[k]).abs() < 1e-12, "ω[{k}] = {got}, expected {}", expected[k]);
        let cardan = definition(&model, &format!("cardan[{k}]"), &[1.0], &q, &rates);
        let by_rates = definition(&model, &format!("by_rates[{k}]"), &[1.0], &q, &rates);
        assert!((cardan - by_rates).abs() < 1e-12, "1-2-3: {cardan} vs {by_rates}");
    }
    // ω on the reference axes is C ω on the body's.
    for i in 0..3 {
        let rotated: f64 =
            (0..3).map(|j| definition(&model, &format!("euler[{i}][{j}]"), &[1.0], &q, &rates) * expected[j]).sum();
        let got = definition(&model, &format!("fixed[{i}]"), &[1.0], &q, &rates);
        assert!((got - rotated).abs() < 1e-12, "reference ω[{i}] = {got}, expected {rotated}");
    }
}

/// Rodrigues' rotation about the third axis is `rotation_z`; about a steer axis tilted by λ
/// it is orthogonal and leaves the axis fixed; and `ry(λ) rz(δ) ry(λ)ᵀ`, the tilted-axis
/// product of the issue, is that same rotation.
#[test]
fn a_rotation_about_any_axis_is_rodrigues() {
    let model = parse_model(quote! {
        pub struct Steering;
        coordinates { delta }
        parameters { lambda }
        let about_z = rotation_about([0, 0, 1], delta);
        let elementary = rotation_z(delta);
        let axis = [sin(lambda), 0, cos(lambda)];
        let tilted = rotation_about(axis, delta);
        let product = rotation_y(lambda) * rotation_z(delta) * transpose(rotation_y(lambda));
        let fixed = tilted * axis;
        kinetic = delta.dot().powi(2);
    })
    .unwrap();
    let (parameters, q, rates) = ([0.3], [0.8], [0.0]);
    let entry = |name: &str| definition(&model, name, &parameters, &q, &rates);
    for i in 0..3 {
        for j in 0..3 {
            let (a, b) = (entry(&format!("about_z[{i}][{j}]")), entry(&format!("elementary[{i}][{j}]")));
            assert!((a - b).abs() < 1e-15, "({i}, {j}): {a} vs {b}");
            let (a, b) = (entry(&format!("tilted[{i}][{j}]")), entry(&format!("product[{i}][{j}]")));
            assert!((a - b).abs() < 1e-14, "tilted ({i}, {j}): {a} vs {b}");
            let gram: f64 =
                (0..3).map(|k| entry(&format!("tilted[{k}][{i}]")) * entry(&format!("tilted[{k}][{j}]"))).sum();
            assert!((gram - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14, "CᵀC ({i}, {j}) = {gram}");
        }
        let axis = [0.3f64.sin(), 0.0, 0.3f64.cos()];
        assert!((entry(&format!("fixed[{i}]")) - axis[i]).abs() < 1e-15, "the axis is fixed");
    }
}

/// A chain of definitions each using the one before twice would have a derivative that doubles
/// with every link written as a tree (2⁴⁰ at the fortieth); each definition's rate is a
/// definition of its own instead, `a_i.dot() = (2 a_{i−1} + 1) a_{i−1}.dot()`, so `.dot()` of
/// the fortieth is forty small definitions, evaluated here in order against that recurrence.
#[test]
fn the_derivative_of_a_doubling_chain_is_a_chain_of_rates() {
    let mut source = "pub struct Doubling; coordinates { x } parameters { m } let a0 = x;".to_string();
    for i in 1..=40 {
        source.push_str(&format!(" let a{i} = a{prev} * a{prev} + a{prev};", prev = i - 1));
    }
    source.push_str(" let rate = a40.dot(); kinetic = m / 2 * x.dot().powi(2);");
    let model = parse_model(source.parse().unwrap()).unwrap();
    assert!(model.definitions.len() < 100, "{} definitions", model.definitions.len());
    let (x, x_dot) = (-0.5f64, 1.3f64);
    let mut values: Vec<f64> = Vec::new();
    for definition in &model.definitions {
        let value = definition.value.eval(&|symbol| match symbol {
            Symbol::Coordinate(0) => x,
            Symbol::Rate(0) => x_dot,
            Symbol::Definition(index) => values[index],
            _ => f64::NAN,
        });
        values.push(value);
    }
    let rate = model.definitions.iter().position(|definition| definition.name == "rate").unwrap();
    let (mut a, mut a_dot) = (x, x_dot);
    for _ in 0..40 {
        (a, a_dot) = (a * a + a, (2.0 * a + 1.0) * a_dot);
    }
    assert!((values[rate] - a_dot).abs() <= 1e-12 * a_dot.abs(), "{} vs {a_dot}", values[rate]);
}

/// A rigid body on an arm turning about the vertical, written with `body_kinetic` and
/// `uniform_gravity_potential`, derives the equations of its kinetic and potential energies
/// written out by hand: on the arm's axes the centre (r, h sin θ, −h cos θ) moves with
/// v = (−ψ̇ h sin θ, ψ̇ r + θ̇ h cos θ, θ̇ h sin θ), the body turns with
/// ω = (θ̇, ψ̇ sin θ, ψ̇ cos θ), and the product of inertia D couples them by D θ̇ ψ̇ sin θ.
#[test]
fn a_rigid_body_is_one_line() {
    let by_body = parse_model(quote! {
        pub struct BodyOnArm;
        coordinates { psi, theta }
        parameters { m, r, h, a, b, c, d, g }
        let orientation = rotation_z(psi) * rotation_x(theta);
        let centre = rotation_z(psi) * [r, 0, 0] + orientation * [0, 0, -h];
        kinetic = body_kinetic(m, [[a, d, 0], [d, b, 0], [0, 0, c]], centre, orientation);
        potential = uniform_gravity_potential(m, [0, 0, -g], centre);
    })
    .unwrap();
    let by_hand = parse_model(quote! {
        pub struct ByHand;
        coordinates { psi, theta }
        parameters { m, r, h, a, b, c, d, g }
        kinetic = m / 2 * (psi.dot().powi(2) * (h.powi(2) * sin(theta).powi(2) + r.powi(2))
                + 2 * psi.dot() * theta.dot() * r * h * cos(theta) + h.powi(2) * theta.dot().powi(2))
            + (a * theta.dot().powi(2) + b * (psi.dot() * sin(theta)).powi(2) + c * (psi.dot() * cos(theta)).powi(2)) / 2
            + d * theta.dot() * psi.dot() * sin(theta);
        potential = -m * g * h * cos(theta);
    })
    .unwrap();
    let (parameters, q, rates) = ([1.3, 0.7, 0.4, 0.21, 0.33, 0.45, 0.05, 9.81], [0.4, -1.1], [0.9, 2.3]);
    let (mass, forcing) = equations_at(&by_body, &parameters, &q, &rates);
    let (expected_mass, expected_forcing) = equations_at(&by_hand, &parameters, &q, &rates);
    for (got, expected) in mass.iter().chain(&forcing).zip(expected_mass.iter().chain(&expected_forcing)) {
        assert!((got - expected).abs() <= 1e-12 * expected.abs().max(1.0), "{got} vs {expected}");
    }
    // A particle's is its translation alone.
    let particle = parse_model(quote! {
        pub struct Particle;
        coordinates { x, y }
        parameters { m, g }
        kinetic = point_kinetic(m, [x, y, x * y]);
        potential = uniform_gravity_potential(m, [0, 0, -g], [x, y, x * y]);
    })
    .unwrap();
    let (mass, _) = equations_at(&particle, &[2.0, 9.81], &[0.3, 0.5], &[0.0, 0.0]);
    // M = m (I + ∇z ∇zᵀ) with ∇(x y) = (y, x).
    let expected = [2.0 * (1.0 + 0.25), 2.0 * 0.15, 2.0 * 0.15, 2.0 * (1.0 + 0.09)];
    for (got, expected) in mass.iter().zip(expected) {
        assert!((got - expected).abs() <= 1e-12, "{got} vs {expected}");
    }
    let message = language_error(quote! {
        pub struct Wrong;
        coordinates { x }
        parameters { m }
        kinetic = body_kinetic(m, [x, 0, 0], [x, 0, 0], rotation_z(x));
    });
    assert!(message.contains("`body_kinetic` takes (scalar, 3×3 matrix, 3-vector, 3×3 matrix), given (scalar, 3-vector, 3-vector, 3×3 matrix)"), "{message}");
}

/// Every body-fixed sequence is the product of its three elementary rotations, and its
/// `angular_velocity` is the vee of `Cᵀ Ċ`, here with `Ċ` by central differences of that
/// product computed in `f64` (independent of the language's symbolic rates).
#[test]
fn every_body_fixed_sequence_is_its_elementary_product_with_its_angular_velocity() {
    const SEQUENCES: [&str; 12] = ["121", "123", "131", "132", "212", "213", "231", "232", "312", "313", "321", "323"];
    let mut source = "pub struct Sequences; coordinates { a, b, c } parameters { i }".to_string();
    for sequence in SEQUENCES {
        source.push_str(&format!(
            " let r{sequence} = rotation_{sequence}(a, b, c); let w{sequence} = angular_velocity(r{sequence});"
        ));
    }
    source.push_str(" kinetic = i / 2 * (a.dot().powi(2) + b.dot().powi(2) + c.dot().powi(2));");
    let model = parse_model(source.parse().unwrap()).unwrap();
    // The direction cosines of a turn about axis `k` (rows (1, 0, 0), (0, c, −s), (0, s, c) for x).
    let elementary = |k: usize, angle: f64| {
        let mut matrix = [[0.0; 3]; 3];
        let (j, l) = ((k + 1) % 3, (k + 2) % 3);
        matrix[k][k] = 1.0;
        (matrix[j][j], matrix[l][l], matrix[j][l], matrix[l][j]) =
            (angle.cos(), angle.cos(), -angle.sin(), angle.sin());
        matrix
    };
    let product = |p: [[f64; 3]; 3], q: [[f64; 3]; 3]| {
        let mut matrix = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                matrix[i][j] = (0..3).map(|k| p[i][k] * q[k][j]).sum();
            }
        }
        matrix
    };
    let (q, rates) = ([0.7f64, -0.4, 1.9], [0.8f64, 1.3, -0.6]);
    for sequence in SEQUENCES {
        let axes: Vec<usize> = sequence.chars().map(|digit| digit.to_digit(10).unwrap() as usize - 1).collect();
        let rotation = |angles: [f64; 3]| {
            product(
                product(elementary(axes[0], angles[0]), elementary(axes[1], angles[1])),
                elementary(axes[2], angles[2]),
            )
        };
        let expected = rotation(q);
        let h = 1e-5;
        let (ahead, behind) =
            (rotation([0, 1, 2].map(|k| q[k] + h * rates[k])), rotation([0, 1, 2].map(|k| q[k] - h * rates[k])));
        // ω× = Cᵀ Ċ.
        let skew =
            |i: usize, j: usize| (0..3).map(|k| expected[k][i] * (ahead[k][j] - behind[k][j]) / (2.0 * h)).sum::<f64>();
        let omega = [skew(2, 1), skew(0, 2), skew(1, 0)];
        for i in 0..3 {
            for j in 0..3 {
                let got = definition(&model, &format!("r{sequence}[{i}][{j}]"), &[1.0], &q, &rates);
                assert!((got - expected[i][j]).abs() < 1e-14, "{sequence} ({i}, {j}): {got} vs {}", expected[i][j]);
            }
            let got = definition(&model, &format!("w{sequence}[{i}]"), &[1.0], &q, &rates);
            assert!((got - omega[i]).abs() < 1e-8, "{sequence} ω[{i}]: {got} vs {}", omega[i]);
        }
    }
}

/// `rotation_about` takes any axis that is not zero: one that is not a unit vector is divided
/// by its length (Rodrigues' formula needs a unit axis). The turn about (1, 1, 0) is checked
/// against `cos δ 1 + sin δ [n×] + (1 − cos δ) n nᵀ` with n = (1, 1, 0)/√2, and a tilted axis
/// of length 2 against the same axis of length 1, which (cos² λ + sin² λ being 1) is not
/// divided by its length at all.
#[test]
fn a_rotation_about_an_axis_of_any_length_is_about_its_direction() {
    let model = parse_model(quote! {
        pub struct Axes;
        coordinates { delta }
        parameters { lambda }
        let diagonal = rotation_about([1, 1, 0], delta);
        let unit = [sin(lambda), 0, cos(lambda)];
        let tilted = rotation_about(unit, delta);
        let long = rotation_about([2 * sin(lambda), 0, 2 * cos(lambda)], delta);
        kinetic = delta.dot().powi(2);
    })
    .unwrap();
    let (parameters, q, rates) = ([0.3], [0.8], [0.0]);
    let entry = |name: &str| definition(&model, name, &parameters, &q, &rates);
    let n = [1.0 / 2f64.sqrt(), 1.0 / 2f64.sqrt(), 0.0];
    let skew = [[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]];
    let (c, s) = (0.8f64.cos(), 0.8f64.sin());
    for i in 0..3 {
        for j in 0..3 {
            let expected = if i == j { c } else { 0.0 } + s * skew[i][j] + (1.0 - c) * n[i] * n[j];
            let got = entry(&format!("diagonal[{i}][{j}]"));
            assert!((got - expected).abs() < 1e-15, "({i}, {j}): {got} vs {expected}");
            let (long, tilted) = (entry(&format!("long[{i}][{j}]")), entry(&format!("tilted[{i}][{j}]")));
            assert!((long - tilted).abs() < 1e-15, "({i}, {j}): {long} vs {tilted}");
        }
    }
    let roots = |name: &str| {
        let index = model.definitions.iter().position(|definition| definition.name == name).unwrap();
        model.expand(&Expr::Symbol(Symbol::Definition(index))).to_string().matches("sqrt").count()
    };
    assert_eq!(roots("tilted[0][1]"), 0, "a unit axis is used as it is");
    assert!(roots("long[0][1]") > 0, "a longer one is divided by its length");
    let message = language_error(quote! {
        pub struct Still;
        coordinates { delta }
        parameters { a }
        let turn = rotation_about([0, a - a, 0], delta);
        kinetic = delta.dot().powi(2);
    });
    assert!(message.contains("`rotation_about`'s axis is zero"), "{message}");
}

/// An inertia tensor holds each product of inertia twice: one given once is an error at the
/// tensor, and the same product written two ways is not.
#[test]
fn an_inertia_tensor_is_symmetric() {
    let message = language_error(quote! {
        pub struct Lopsided;
        coordinates { x }
        parameters { m, a, b, c, d }
        kinetic = body_kinetic(m, [[a, d, 0], [0, b, 0], [0, 0, c]], [0, 0, 0], rotation_z(x));
    });
    assert!(
        message.contains("`body_kinetic`'s inertia is not symmetric: entry [0][1] differs from [1][0]"),
        "{message}"
    );
    let model = parse_model(quote! {
        pub struct Balanced;
        coordinates { x }
        parameters { m, a, b, c, d }
        kinetic = body_kinetic(m, [[a, d / 2 + d / 2, 0], [d, b, 0], [0, 0, c]], [0, 0, 0], rotation_z(x));
    });
    assert!(model.is_ok(), "{:?}", model.err().map(|error| error.to_string()));
}

/// A gyrostat: a rigid body on a pivot, tilted by α and β, carrying a rotor that spins about
/// the body's z axis at a steady rate, its angle ψ cyclic. Derived over its definitions (as a
/// model too large to expand is), the first integral's steady value is the rotor's momentum
/// `c (ω_z + ψ̇) = c s` upright and at rest, as by expansion.
#[test]
fn a_cyclic_spin_has_its_steady_momentum_when_derived_over_the_definitions() {
    let model = parse_model(quote! {
        pub struct Gyrostat;
        coordinates { alpha, beta, psi }
        parameters { m, a, b, c, h, g, s }
        let orientation = rotation_x(alpha) * rotation_y(beta);
        let w = angular_velocity(orientation);
        let centre = orientation * [0, 0, h];
        kinetic = body_kinetic(m, diag(a, b, a), centre, orientation) + c / 2 * (w[2] + psi.dot()).powi(2);
        potential = uniform_gravity_potential(m, [0, 0, -g], centre);
        operating_point { alpha = 0, beta = 0, psi.dot() = s }
    })
    .unwrap();
    let parameters = [1.5, 0.3, 0.35, 0.7, 0.4, 9.81, 25.0];
    let sample =
        Sample { parameters: &parameters, solutions: &[], time: 0.0, coordinates: &[], rates: &[], inputs: &[] };
    let expected = 0.7 * 25.0;
    for equations in [lagrange_codegen::derive_over_definitions(&model).unwrap(), derive_by_expansion(&model).unwrap()]
    {
        let shared = !equations.shared.is_empty();
        let linear = lagrange_codegen::linearize(&model, &equations).unwrap();
        let analysis = lagrange_codegen::analyze(&model, &equations, &linear).unwrap();
        let integrals = &analysis.first_integrals;
        assert_eq!(integrals.iter().map(|integral| integral.coordinate).collect::<Vec<_>>(), [2], "shared: {shared}");
        let steady = integrals[0].steady.evaluate_at(&sample);
        assert!((steady - expected).abs() < 1e-12 * expected, "shared: {shared}: {steady} vs {expected}");
    }
}
