//! Every model a user can write gives correct code or a clear error: no panic, abort, stack
//! overflow or hang, and no silently wrong result (issue "Total generation"). Each test is one
//! of the failures found by trying the pipeline as a new user would.

use lagrange_codegen::{cyclic_coordinates, derive_equations, generate, linearize, DerivationError};
use lagrange_syntax::parse_model;
use proc_macro2::TokenStream;
use quote::quote;

/// The language's error messages for `tokens`, joined.
fn language_error(tokens: TokenStream) -> String {
    match parse_model(tokens) {
        Ok(model) => panic!("model `{}` was accepted", model.name),
        Err(error) => error.into_iter().map(|part| part.to_string()).collect::<Vec<_>>().join("\n"),
    }
}

/// The derivation's error for a model the language accepts.
fn generation_error(tokens: TokenStream) -> DerivationError {
    let model = parse_model(tokens).expect("the language accepts the model");
    match generate(&model, "tests/it/totality.rs") {
        Ok(_) => panic!("model `{}` generated", model.name),
        Err(error) => error,
    }
}

/// An error message a user reads: plain text, none of the CAS's private symbols.
fn assert_readable(message: &str) {
    assert!(!message.is_empty());
    for symbol in ['⧞', '∞', '𝑖', '𝑒', '𝜋', '¿'] {
        assert!(!message.contains(symbol), "{message}");
    }
}

#[test]
fn exp_and_functions_of_constants_derive() {
    // A damped spring whose stiffness is scaled by exp(1/2) and sqrt(2), plus a potential term
    // in exp(x): K₀ = k e^{1/2} √2 + m g (d²/dx² of exp(x) − x at 0 is 1), M₀ = m.
    let model = parse_model(quote! {
        pub struct Exponential;
        coordinates { x }
        parameters { m, k, g }
        kinetic = m / 2 * x.dot().powi(2);
        potential = k / 2 * exp(1 / 2) * sqrt(2) * x.powi(2) + m * g * (exp(x) - x) + sin(pi / 6) * x.powi(2);
        operating_point { x = 0 }
    })
    .unwrap();
    generate(&model, "tests/it/totality.rs").unwrap();
    let equations = derive_equations(&model).unwrap();
    let linear = linearize(&model, &equations).unwrap();
    let (m, k, g) = (2.0, 3.0, 9.81);
    let stiffness = linear.stiffness[0][0].eval(&|symbol| match symbol {
        lagrange_syntax::Symbol::Parameter(0) => m,
        lagrange_syntax::Symbol::Parameter(1) => k,
        lagrange_syntax::Symbol::Parameter(2) => g,
        lagrange_syntax::Symbol::Pi => std::f64::consts::PI,
        _ => f64::NAN,
    });
    // sin(π/6) x² contributes 2 · 1/2 = 1 to K₀.
    let expected = k * 0.5f64.exp() * 2f64.sqrt() + m * g + 1.0;
    assert!((stiffness - expected).abs() < 1e-12 * expected, "{stiffness} vs {expected}");
}

#[test]
fn an_imaginary_constant_is_a_derivation_error() {
    let error = generation_error(quote! {
        pub struct Imaginary;
        coordinates { x }
        parameters { m, k }
        kinetic = m / 2 * x.dot().powi(2);
        potential = k / 2 * x.powi(2) * (1 + sqrt(-1)).powi(2);
    });
    let message = error.to_string();
    assert!(message.contains("complex"), "{message}");
    assert_readable(&message);
}

#[test]
fn a_symbolic_division_by_zero_is_a_readable_error() {
    // `x - x` is zero only once the CAS normalises it: 1/0 then comes back as an infinity.
    let error = generation_error(quote! {
        pub struct Vanishing;
        coordinates { x }
        parameters { m, k }
        kinetic = m / 2 * x.dot().powi(2);
        potential = k / 2 * x.powi(2) + 1 / (x - x);
    });
    let message = error.to_string();
    assert!(message.contains("division by zero") || message.contains("undefined"), "{message}");
    assert_readable(&message);
}

#[test]
fn constant_division_by_zero_is_a_language_error() {
    let message = language_error(quote! {
        pub struct DividedByZero;
        coordinates { x }
        parameters { m, k }
        kinetic = m / 2 * x.dot().powi(2);
        potential = k / 2 * x.powi(2) / (2 - 2);
    });
    assert!(message.contains("division by zero"), "{message}");
    assert_readable(&message);
}

#[test]
fn the_operating_points_unknown_cannot_enter_the_energies_or_forces() {
    // `l = solve(l_eq)` is solved from the equations; using it in them would be circular.
    let message = language_error(quote! {
        pub struct Hanging;
        coordinates { l }
        parameters { m, k, g, l0 }
        operating_point { l = solve(l_eq) }
        kinetic = m / 2 * l.dot().powi(2);
        potential = k / 2 * (l - l0).powi(2) - m * g * l;
        forces { l: k * l_eq }
    });
    assert!(message.contains("cannot use the operating point's unknown (`l_eq`)"), "{message}");
}

#[test]
fn inputs_and_time_are_not_constants() {
    let message = language_error(quote! {
        pub struct Pushed;
        coordinates { x }
        parameters { m, k }
        inputs { f }
        kinetic = m / 2 * x.dot().powi(2);
        potential = k / 2 * x.powi(2);
        forces { x: f }
        operating_point { x = f / k }
        nondimensional { time = (k / m).sqrt() * t, energy = k * f, x = t }
    });
    assert!(
        message.contains("an operating-point value must be a constant: it cannot depend on inputs (`f`)"),
        "{message}"
    );
    assert!(
        message.contains("a nondimensional scale must be a constant: it cannot depend on inputs (`f`)"),
        "{message}"
    );
    assert!(message.contains("cannot depend on time"), "{message}");
}

#[test]
fn a_periodic_linearisation_is_a_clear_error() {
    // The Mathieu oscillator: x = 0 is an equilibrium at every t, but K₀ = k (1 + ε cos ωt).
    let error = generation_error(quote! {
        pub struct Mathieu;
        coordinates { x }
        parameters { m, k, eps, w }
        kinetic = m / 2 * x.dot().powi(2);
        potential = k / 2 * (1 + eps * cos(w * t)) * x.powi(2);
        operating_point { x = 0 }
    });
    assert!(
        matches!(error, DerivationError::TimeDependentLinearization { ref variable, .. } if variable == "t"),
        "{error}"
    );
    assert!(
        error
            .to_string()
            .contains("declare the period of periodic coefficients (`period = 2 * pi / w;`) for a Floquet analysis"),
        "{error}"
    );
    // With its period declared it generates, its linear matrices functions of time.
    let model = lagrange_syntax::parse_model(quote! {
        pub struct Mathieu;
        coordinates { x }
        parameters { m, k, eps, w }
        kinetic = m / 2 * x.dot().powi(2);
        potential = k / 2 * (1 + eps * cos(w * t)) * x.powi(2);
        operating_point { x = 0 }
        period = 2 * pi / w;
    })
    .unwrap();
    let emitted = lagrange_codegen::generate(&model, "test").unwrap();
    assert!(emitted.text.contains("PeriodicLinearized<1, 2, 0>"), "{}", emitted.text);
}

#[test]
fn a_forced_spring_at_rest_is_no_equilibrium() {
    // m ẍ + k x = f0 cos ωt: at x = 0 the residual f0 cos ωt vanishes only at isolated times.
    let error = generation_error(quote! {
        pub struct Forced;
        coordinates { x }
        parameters { m, k, f0, w }
        kinetic = m / 2 * x.dot().powi(2);
        potential = k / 2 * x.powi(2);
        forces { x: f0 * cos(w * t) }
        operating_point { x = 0 }
    });
    assert!(
        matches!(error, DerivationError::NotAnOperatingPoint { ref coordinate, .. } if coordinate == "x"),
        "{error}"
    );
}

#[test]
fn a_raw_identifier_is_the_identifier() {
    // `r#t` is `t`, time: it cannot name a coordinate (it silently shadowed time before).
    let message = language_error(quote! {
        pub struct RawTime;
        coordinates { r#t }
        parameters { m }
        kinetic = m / 2 * r#t.dot().powi(2);
    });
    assert!(message.contains("`t` is reserved"), "{message}");
    // Raw and plain spellings of other names are one name, as in rustc.
    let model = parse_model(quote! {
        pub struct RawNames;
        coordinates { r#x }
        parameters { m, k }
        kinetic = m / 2 * x.dot().powi(2);
        potential = r#k / 2 * r#x.powi(2);
    })
    .unwrap();
    assert_eq!(model.coordinates[0].name, "x");
    assert_eq!(
        lagrange_syntax::fingerprint(&model),
        lagrange_syntax::fingerprint(
            &parse_model(quote! {
                pub struct RawNames;
                coordinates { x }
                parameters { m, k }
                kinetic = m / 2 * x.dot().powi(2);
                potential = k / 2 * x.powi(2);
            })
            .unwrap()
        )
    );
}

#[test]
fn identifiers_are_nfc_normalised_before_fingerprinting() {
    // "é" precomposed (U+00E9) and decomposed (e + U+0301) are one identifier to rustc, which
    // hands the macro NFC; the xtask reads source text as written.
    let model = |name: &str| {
        let source = format!(
            "pub struct Accent; coordinates {{ {name} }} parameters {{ m }} kinetic = m / 2 * {name}.dot().powi(2);"
        );
        parse_model(source.parse().unwrap()).unwrap()
    };
    let composed = model("\u{e9}");
    let decomposed = model("e\u{301}");
    assert_eq!(composed.coordinates[0].name, decomposed.coordinates[0].name);
    assert_eq!(lagrange_syntax::fingerprint(&composed), lagrange_syntax::fingerprint(&decomposed));
}

#[test]
fn nesting_beyond_the_limit_is_a_spanned_error() {
    let deep: TokenStream = format!("pub struct Deep; coordinates {{ x }} parameters {{ m, k }} kinetic = m / 2 * x.dot().powi(2); potential = k * {}x{};", "(".repeat(1000), ")".repeat(1000)).parse().unwrap();
    assert!(language_error(deep).contains("nested too deeply"));
    let negated: TokenStream = format!("pub struct Negated; coordinates {{ x }} parameters {{ m, k }} kinetic = m / 2 * x.dot().powi(2); potential = k * {}x * x;", "- ".repeat(500)).parse().unwrap();
    assert!(language_error(negated).contains("nested too deeply"));
    let chained: TokenStream = format!("pub struct Chained; coordinates {{ x }} parameters {{ m, k }} kinetic = m / 2 * x.dot().powi(2); potential = k * x{};", ".sin()".repeat(300)).parse().unwrap();
    assert!(language_error(chained).contains("nested too deeply"));
    // At the limit it is accepted.
    let limit = lagrange_syntax::MAX_NESTING - 4;
    let fine: TokenStream = format!("pub struct Fine; coordinates {{ x }} parameters {{ m, k }} kinetic = m / 2 * x.dot().powi(2); potential = k * {}x{};", "(".repeat(limit), ")".repeat(limit)).parse().unwrap();
    parse_model(fine).unwrap();
}

#[test]
fn a_long_sum_derives_without_recursing_per_term() {
    // V = Σ_{i=1}^{20000} i k x², written out term by term: K₀ = 2 k Σ i = k · 20000 · 20001.
    let terms = (1..=20_000).map(|i| format!("{i} * k * x.powi(2)")).collect::<Vec<_>>().join(" + ");
    let source: TokenStream = format!("pub struct LongSum; coordinates {{ x }} parameters {{ m, k }} kinetic = m / 2 * x.dot().powi(2); potential = {terms}; operating_point {{ x = 0 }}").parse().unwrap();
    let model = parse_model(source).unwrap();
    let equations = derive_equations(&model).unwrap();
    let linear = linearize(&model, &equations).unwrap();
    let k = 3.0;
    let stiffness = linear.stiffness[0][0].eval(&|symbol| {
        if symbol == lagrange_syntax::Symbol::Parameter(1) {
            k
        } else {
            f64::NAN
        }
    });
    let expected = k * 20_000.0 * 20_001.0;
    assert_eq!(stiffness, expected);
}

#[test]
fn exponent_expansion_is_bounded() {
    // A large power of a single symbol is fine (it is never multiplied out)...
    let model = parse_model(quote! {
        pub struct HighPower;
        coordinates { x }
        parameters { m, k }
        kinetic = m / 2 * x.dot().powi(2);
        potential = k / 2 * x.powi(2) + k * x.powi(3000000000);
        operating_point { x = 0 }
    })
    .unwrap();
    generate(&model, "tests/it/totality.rs").unwrap();
    // ...and a large power of a sum, which would be multiplied out in the expanded derivation,
    // is derived over its definitions instead: never expanded, exact. With the linear term
    // cancelling the force at 0, K₀ = k n (n − 1) for n = 3·10⁹.
    let model = parse_model(quote! {
        pub struct HugeExpansion;
        coordinates { x }
        parameters { m, k }
        kinetic = m / 2 * x.dot().powi(2);
        potential = k * (1 + x).powi(3000000000) - 3000000000 * k * x;
    })
    .unwrap();
    generate(&model, "tests/it/totality.rs").unwrap();
    let linear = linearize(&model, &derive_equations(&model).unwrap()).unwrap();
    let stiffness = at_parameters(&linear.stiffness[0][0], &[1.0, 1.5]);
    let expected = 1.5 * 3e9 * (3e9 - 1.0);
    assert!((stiffness - expected).abs() <= 1e-15 * expected, "{stiffness} vs {expected}");
}

/// An expression's value with the parameters bound (and nothing else in it).
fn at_parameters(expr: &lagrange_syntax::Expr, parameters: &[f64]) -> f64 {
    expr.eval(&|symbol| match symbol {
        lagrange_syntax::Symbol::Parameter(index) => parameters[index],
        _ => f64::NAN,
    })
}

/// Found by the fuzzer (seed 21, case 166): an exponent beyond 64 bits made the CAS panic.
/// Powers of −1, 0 and 1 are exact at any size; a symbol to such a power is a readable error.
#[test]
fn exponents_beyond_64_bits_are_exact_or_an_error() {
    let model = parse_model(quote! {
        pub struct HugeExponents;
        coordinates { x }
        parameters { m, k }
        kinetic = m / 2 * x.dot().powi(2) * (2 + (-1).powi(100000000000000000001) + pow(1, 100000000000000000000));
        potential = k / 2 * x.powi(2) * (2 + (-1).powi(100000000000000000000)) + pow(0, 100000000000000000000) * x;
        operating_point { x = 0 }
    })
    .unwrap();
    generate(&model, "tests/it/totality.rs").unwrap();
    // M₀ = m (2 − 1 + 1) = 2m and K₀ = k (2 + 1) = 3k, by the exponents' parities.
    let equations = derive_equations(&model).unwrap();
    let linear = linearize(&model, &equations).unwrap();
    let at = |expr: &lagrange_syntax::Expr| {
        expr.eval(&|symbol| match symbol {
            lagrange_syntax::Symbol::Parameter(0) => 1.5,
            lagrange_syntax::Symbol::Parameter(1) => 7.0,
            _ => f64::NAN,
        })
    };
    assert_eq!(at(&linear.mass[0][0]), 2.0 * 1.5);
    assert_eq!(at(&linear.stiffness[0][0]), 3.0 * 7.0);
    let error = generation_error(quote! {
        pub struct HugeSymbolicExponent;
        coordinates { x }
        parameters { m, k }
        kinetic = m / 2 * x.dot().powi(2);
        potential = k / 2 * x.powi(2) + x.powi(100000000000000000000);
        operating_point { x = 0 }
    });
    assert!(error.to_string().contains("does not fit in 64 bits"), "{error}");
    assert_readable(&error.to_string());
}

#[test]
fn chained_definitions_derive_over_the_definitions() {
    // Each definition uses the previous one twice: substituted, a60 has 2^60 nodes; derived over
    // the definitions, each is differentiated once. a_i' = (2 a_{i−1} + 1) a_{i−1}' is 1 at
    // x = 0 and a_i'' = 2 a_{i−1}'² + (2 a_{i−1} + 1) a_{i−1}'' is 2i there, so
    // V = k (a60 − x) is at rest at 0 with K₀ = 120 k.
    let mut source = "pub struct Doubling; coordinates { x } parameters { m, k } let a0 = x;".to_string();
    for i in 1..=60 {
        source.push_str(&format!(" let a{i} = a{prev} * a{prev} + a{prev};", prev = i - 1));
    }
    source.push_str(" kinetic = m / 2 * x.dot().powi(2); potential = k * (a60 - x);");
    let model = parse_model(source.parse().unwrap()).unwrap();
    generate(&model, "tests/it/totality.rs").unwrap();
    let linear = linearize(&model, &derive_equations(&model).unwrap()).unwrap();
    assert_eq!(at_parameters(&linear.stiffness[0][0], &[1.0, 1.5]), 120.0 * 1.5);
    // A chain of definitions each wrapping the previous one, 3000 deep: f = −k Π cos(a_{i−1}),
    // the chain rule's product, evaluated here by iterating the sines.
    let mut source = "pub struct Wrapped; coordinates { x } parameters { m, k } let a0 = x;".to_string();
    for i in 1..=3000 {
        source.push_str(&format!(" let a{i} = sin(a{});", i - 1));
    }
    source.push_str(" kinetic = m / 2 * x.dot().powi(2); potential = k * a3000; operating_point { none }");
    let model = parse_model(source.parse().unwrap()).unwrap();
    generate(&model, "tests/it/totality.rs").unwrap();
    let equations = derive_equations(&model).unwrap();
    let (parameters, x) = ([1.0, 1.5], 0.3f64);
    let sample = lagrange_syntax::Sample {
        parameters: &parameters,
        solutions: &[],
        time: 0.0,
        coordinates: &[x],
        rates: &[0.0],
        inputs: &[],
    };
    let shared = lagrange_syntax::shared_values(&equations.shared, &sample);
    let forcing = equations.forcing[0].evaluate_with_shared(&sample, &shared);
    let (mut angle, mut product) = (x, 1.0);
    for _ in 0..3000 {
        product *= angle.cos();
        angle = angle.sin();
    }
    assert!((forcing + 1.5 * product).abs() <= 1e-12, "{forcing} vs {}", -1.5 * product);
}

#[test]
fn exact_numbers_are_bounded_at_the_operating_point() {
    // x^3000000000 is harmless at x = 0 (it derives, above) but is a 3·10⁹-bit integer at
    // x = 2, and 2^x is one at x = 3·10⁹: both are refused instead of computed.
    for (name, potential, point) in [
        ("AtTwo", quote! { k / 2 * (x - 2).powi(2) + k * x.powi(3000000000) }, quote! { x = 2 }),
        ("PowerOfTwo", quote! { k / 2 * (x - 3000000000).powi(2) + k * pow(2, x) }, quote! { x = 3000000000 }),
    ] {
        let name = quote::format_ident!("{name}");
        let error = generation_error(quote! {
            pub struct #name;
            coordinates { x }
            parameters { m, k }
            kinetic = m / 2 * x.dot().powi(2);
            potential = #potential;
            operating_point { #point }
        });
        assert!(matches!(error, DerivationError::NumberTooLarge { .. }), "{error}");
        assert!(
            error.to_string().contains("the potential energy at the operating point holds exact numbers"),
            "{error}"
        );
    }
    // A large power of a constant is refused wherever it stands: 3^(10^9) has 1.6·10⁹ bits.
    let error = generation_error(quote! {
        pub struct ConstantPower;
        coordinates { x }
        parameters { m, k }
        kinetic = m / 2 * x.dot().powi(2);
        potential = k * 3.powi(1000000000) * x.powi(2);
    });
    assert!(matches!(error, DerivationError::NumberTooLarge { .. }), "{error}");
    // Ordinary numbers pass: k 2^100 (x − 3)² has a 100-bit coefficient and its equilibrium at
    // x = 3.
    let model = parse_model(quote! {
        pub struct ModestPower;
        coordinates { x }
        parameters { m, k }
        kinetic = m / 2 * x.dot().powi(2);
        potential = k * 2.powi(100) * (x - 3).powi(2);
        operating_point { x = 3 }
    })
    .unwrap();
    generate(&model, "tests/it/totality.rs").unwrap();
}

/// Physical constants in SI units derive exactly (they were refused as "too large" when the
/// IR's rationals were 128-bit): a particle of one mole of electrons' mass, m_e N_A, on a spring
/// whose stiffness holds 3 m_e², a number with an 82-digit denominator. Expected values are
/// Python's `fractions.Fraction` of the CODATA 2018 literals: m_e N_A =
/// 2742899544364141157 / (5·10²⁴) ≈ 5.485799088728283e-7 kg, 3 m_e² ≈ 2.4894261426346155e-60.
#[test]
fn physical_constants_in_si_units_derive_exactly() {
    let model = parse_model(quote! {
        pub struct MolarElectron;
        coordinates { x }
        parameters { k }
        kinetic = 9.1093837015e-31 * 6.02214076e23 / 2 * x.dot().powi(2);
        potential = k * 3 * 9.1093837015e-31.powi(2) / 2 * x.powi(2);
        operating_point { x = 0 }
    })
    .unwrap();
    let equations = derive_equations(&model).unwrap();
    let linear = linearize(&model, &equations).unwrap();
    let at = |expr: &lagrange_syntax::Expr| {
        expr.eval(&|symbol| match symbol {
            lagrange_syntax::Symbol::Parameter(0) => 1.0,
            _ => f64::NAN,
        })
    };
    assert_eq!(at(&linear.mass[0][0]), 5.485799088728283e-7);
    assert_eq!(at(&linear.stiffness[0][0]), 2.4894261426346155e-60);
    let exact = |text: &str| lagrange_syntax::Rational::parse_decimal(text).unwrap();
    assert_eq!(
        linear.mass[0][0],
        lagrange_syntax::Expr::Number(exact("9.1093837015e-31").mul(&exact("6.02214076e23"))),
        "the mass is the exact product"
    );
    generate(&model, "tests/it/totality.rs").unwrap();
    // Past the bound on exact numbers, a clear error instead of an hours-long computation.
    let error = generation_error(quote! {
        pub struct HugeConstant;
        coordinates { x }
        parameters { m }
        kinetic = m / 2 * x.dot().powi(2);
        potential = 2.powi(10000) * x.powi(2);
    });
    assert!(matches!(error, DerivationError::NumberTooLarge { .. }), "{error}");
}

/// A rolling constraint written through velocity vectors, in a model past
/// `STRUCTURAL_ABOVE` coordinates (whose results stay unexpanded): its bias `a` of
/// `A q̇ + a` is the constraint at zero rates, with no rate left in it. It used to be
/// `g − A q̇`, unexpanded, which left `x.dot()` terms that cancel only when multiplied out, and
/// the emitted `constraint_rows(t, q)` then named `q_dot`, which it does not have (a compile
/// failure the fuzzer found in 41 of 1000 cases, seed 5, once it wrote such models).
#[test]
fn a_rolling_constraint_through_velocity_vectors_has_a_bias_without_rates() {
    let model = parse_model(quote! {
        pub struct SledAmongOthers;
        coordinates { x, y, heading, a, b, c }
        parameters { m, i, arm }
        let turn = [[cos(heading), -sin(heading), 0], [sin(heading), cos(heading), 0], [0, 0, 1]];
        let centre_velocity = [x.dot(), y.dot(), 0];
        let spin = [0, 0, heading.dot()];
        let contact_velocity = centre_velocity + cross(spin, turn * [arm, 0, 0]);
        kinetic = m / 2 * dot(centre_velocity, centre_velocity) + i / 2 * heading.dot().powi(2)
            + m / 2 * (a.dot().powi(2) + b.dot().powi(2) + c.dot().powi(2));
        potential = m * (a.powi(2) + b.powi(2) + c.powi(2)) / 2;
        rolling { no_slip: dot(contact_velocity, turn * [0, 1, 0]) }
    })
    .unwrap();
    assert!(model.coordinates.len() > lagrange_codegen::STRUCTURAL_ABOVE);
    let equations = derive_equations(&model).unwrap();
    let constraints = equations.constraints.expect("a constrained model");
    let mut rates = Vec::new();
    constraints.bias[0].visit_symbols(&mut |symbol| {
        if matches!(symbol, lagrange_syntax::Symbol::Rate(_)) {
            rates.push(symbol);
        }
    });
    assert!(rates.is_empty(), "the bias {:?} holds rates {rates:?}", constraints.bias[0]);
    assert!(constraints.bias[0].is_zero(), "the sled's constraint has no bias: {:?}", constraints.bias[0]);
    generate(&model, "tests/it/totality.rs").unwrap();
}

/// A constrained model's operating point must be a steady state of the constrained equations,
/// as an unconstrained one's must be of Lagrange's: a pendulum held on its rod by a holonomic
/// constraint, at rest 0.3 rad from the vertical, is not one (its constrained acceleration
/// there is g sin 0.3 along the arc), nor is the bottom of the arc of a pendulum whose mass
/// changes with time (the linearised equations there change with t); both were accepted, and
/// the run-time linearisation about them would have been silently wrong.
#[test]
fn a_constrained_operating_point_is_a_steady_state() {
    let error = generation_error(quote! {
        pub struct OffsetRod;
        coordinates { x, y }
        parameters { m, l, g }
        kinetic = m / 2 * (x.dot().powi(2) + y.dot().powi(2));
        potential = m * g * y;
        constraints { rod: x.powi(2) + y.powi(2) - l.powi(2) }
        operating_point { x = l * sin(0.3), y = -l * cos(0.3) }
    });
    assert!(matches!(error, DerivationError::NotAnOperatingPoint { .. }), "{error}");
    assert!(error.to_string().contains("constrained acceleration"), "{error}");
    let error = generation_error(quote! {
        pub struct PulsingRod;
        coordinates { x, y }
        parameters { m, l, g }
        kinetic = m * (2 + sin(t)) / 2 * (x.dot().powi(2) + y.dot().powi(2));
        potential = m * g * y;
        constraints { rod: x.powi(2) + y.powi(2) - l.powi(2) }
        operating_point { x = 0, y = -l }
    });
    assert!(matches!(error, DerivationError::TimeDependentLinearization { .. }), "{error}");
    // At the bottom of a constant pendulum's arc: a steady state (the rod's tension holds it).
    let model = parse_model(quote! {
        pub struct HangingRod;
        coordinates { x, y }
        parameters { m, l, g }
        kinetic = m / 2 * (x.dot().powi(2) + y.dot().powi(2));
        potential = m * g * y;
        constraints { rod: x.powi(2) + y.powi(2) - l.powi(2) }
        operating_point { x = 0, y = -l }
    })
    .unwrap();
    generate(&model, "tests/it/totality.rs").unwrap();
}

#[test]
fn nested_functions_derive_however_deep() {
    // tan(a) is sin(a)/cos(a) in the CAS: two copies of `a`, and each differentiation doubles
    // the terms. Twelve nested tangents took minutes and 14 GB; now they are refused at once.
    let tangents = |name: &str, depth: usize| {
        let mut source = format!("pub struct {name}; coordinates {{ x }} parameters {{ m, k }} let a0 = x;");
        for i in 1..=depth {
            source.push_str(&format!(" let a{i} = tan(a{});", i - 1));
        }
        source.push_str(&format!(
            " kinetic = m / 2 * x.dot().powi(2); potential = k / 2 * a{depth}.powi(2); operating_point {{ x = 0 }}"
        ));
        source.parse::<TokenStream>().unwrap()
    };
    // Twelve nested tangents took minutes and 14 GB expanded, forty are 2^40 nodes before any
    // differentiation: both derive over their definitions, K₀ = k as for six (below).
    for (name, depth) in [("Tangents", 12), ("DeepTangents", 40)] {
        let model = parse_model(tangents(name, depth)).unwrap();
        generate(&model, "tests/it/totality.rs").unwrap();
        let linear = linearize(&model, &derive_equations(&model).unwrap()).unwrap();
        assert_eq!(at_parameters(&linear.stiffness[0][0], &[1.0, 1.5]), 1.5, "{name}");
    }
    // Written inline instead, thirty nested tangents are 2³⁰ nodes in the CAS's form (which
    // writes tan(a) as sin(a)/cos(a)): refused at once, naming the energy, where they took all
    // the memory.
    let inline = format!(
        "pub struct InlineTangents; coordinates {{ x }} parameters {{ m, k }} kinetic = m / 2 * x.dot().powi(2); potential = k * {}x{}.powi(2); operating_point {{ x = 0 }}",
        "tan(".repeat(30),
        ")".repeat(30)
    );
    let model = parse_model(inline.parse().unwrap()).unwrap();
    let error = derive_equations(&model).unwrap_err().to_string();
    assert!(error.contains("the potential energy, whose tangents nest inline, would expand to"), "{error}");
    // Six derive, with the stiffness of (k/2) x² at x = 0 (tan's derivative is 1 there).
    let model = parse_model(tangents("FewTangents", 6)).unwrap();
    let equations = derive_equations(&model).unwrap();
    let linear = linearize(&model, &equations).unwrap();
    let k = lagrange_syntax::Expr::symbol(lagrange_syntax::Symbol::Parameter(1));
    assert!(
        lagrange_codegen::symbolically_equal(&linear.stiffness[0][0], &k).unwrap(),
        "{}",
        model.display(&linear.stiffness[0][0])
    );
}

#[test]
fn a_forced_coordinate_is_not_cyclic() {
    // A cart pushed by f: x appears in no energy, but its momentum is not conserved.
    let model = parse_model(quote! {
        pub struct Cart;
        coordinates { x }
        parameters { m }
        inputs { f }
        kinetic = m / 2 * x.dot().powi(2);
        forces { x: f }
    })
    .unwrap();
    let equations = derive_equations(&model).unwrap();
    assert!(cyclic_coordinates(&model, &equations).is_empty());
    // Unforced, it is cyclic.
    let free = parse_model(quote! {
        pub struct FreeCart;
        coordinates { x }
        parameters { m }
        kinetic = m / 2 * x.dot().powi(2);
    })
    .unwrap();
    assert_eq!(cyclic_coordinates(&free, &derive_equations(&free).unwrap()), vec![0]);
}

#[test]
fn the_mass_matrix_is_checked_without_an_operating_point() {
    // A negative mass: M = −m is not positive definite anywhere.
    let error = generation_error(quote! {
        pub struct NegativeMass;
        coordinates { x }
        parameters { m, k }
        kinetic = -m / 2 * x.dot().powi(2);
        potential = k / 2 * x.powi(2);
        operating_point { none }
    });
    assert!(matches!(error, DerivationError::MassMatrixNotPositiveDefinite { .. }), "{error}");
}

#[test]
fn time_has_no_rate_and_negative_roots_are_not_real() {
    let message = language_error(quote! {
        pub struct TimeRate;
        coordinates { x }
        parameters { m }
        kinetic = m / 2 * x.dot().powi(2) * t.dot();
    });
    assert!(message.contains("`t` is not a generalized coordinate"), "{message}");
    // (−8)^(1/3) has no real principal value: `powf` would give NaN at run time.
    let error = generation_error(quote! {
        pub struct CubeRoot;
        coordinates { x }
        parameters { m, k }
        kinetic = m / 2 * x.dot().powi(2);
        potential = k * (-8).powf(1 / 3) * x.powi(2);
    });
    assert!(error.to_string().contains("not real"), "{error}");
}

#[test]
fn the_logarithm_of_a_constant_that_is_not_positive_is_an_error() {
    // ln(−1) is not real and ln(0) is −∞: the emitted `ln` would give NaN or −∞ at run time.
    for argument in [quote! { -1 }, quote! { 0 }] {
        let error = generation_error(quote! {
            pub struct Logarithm;
            coordinates { x }
            parameters { m, k }
            kinetic = m / 2 * x.dot().powi(2);
            potential = k * (2 + ln(#argument)) * x.powi(2);
        });
        let message = error.to_string();
        assert!(
            message.contains("not a real number") || message.contains("infinite") || message.contains("complex"),
            "{message}"
        );
        assert_readable(&message);
    }
}
