//! Unit tests of the model language, without the macro.

use crate::{fingerprint, parse_model, Expr, ModelBuilder, Rational, Symbol};
use quote::quote;

fn pendulum_tokens() -> proc_macro2::TokenStream {
    quote! {
        /// A pendulum.
        pub struct SimplePendulum;
        coordinates {
            /// Angle from the downward vertical.
            theta,
        }
        parameters { m, l, g, c }
        inputs { torque }
        let height = -l * cos(theta);
        kinetic = m / 2 * (l * theta.dot()).powi(2);
        potential = m * g * height;
        dissipation = c / 2 * theta.dot().powi(2);
        forces { theta: torque }
        operating_point { theta = 0, theta.dot() = 0 }
    }
}

#[test]
fn parses_a_pendulum() {
    let model = parse_model(pendulum_tokens()).unwrap();
    assert_eq!(model.name, "SimplePendulum");
    assert_eq!(model.file_stem(), "simple_pendulum");
    assert_eq!(model.coordinates[0].docs, "Angle from the downward vertical.");
    assert_eq!(model.display(&model.kinetic).to_string(), "m*(l*theta.dot())^2/2");
    assert_eq!(model.display(&model.potential).to_string(), "m*g*height");
    assert_eq!(model.display(&model.expand(&model.potential)).to_string(), "-m*g*l*cos(theta)");
    assert_eq!(model.display(&model.forces[0]).to_string(), "torque");
}

#[test]
fn fingerprint_ignores_formatting_but_not_content() {
    let model = parse_model(pendulum_tokens()).unwrap();
    let spaced: proc_macro2::TokenStream = pendulum_tokens().to_string().replace(" * ", "*").parse().unwrap();
    assert_eq!(fingerprint(&model), fingerprint(&parse_model(spaced).unwrap()));
    let changed: proc_macro2::TokenStream = pendulum_tokens().to_string().replace("c / 2", "c / 3").parse().unwrap();
    assert_ne!(fingerprint(&model), fingerprint(&parse_model(changed).unwrap()));
    assert_eq!(fingerprint(&model).len(), 32);
}

#[test]
fn collects_every_error_at_once() {
    let error = parse_model(quote! {
        pub struct Broken;
        coordinates { x, x }
        parameters { m }
        kinetic = m * x.ddot() + unknown;
        potential = m * x.dot();
        dissipation = foo(x);
        operating_point { m = 1 }
    })
    .unwrap_err();
    let messages: Vec<String> = error.into_iter().map(|error| error.to_string()).collect();
    assert_eq!(messages.len(), 6, "{messages:#?}");
    assert!(messages[0].starts_with("duplicate name `x`"));
    assert!(messages.iter().any(|message| message.starts_with("accelerations cannot appear in the kinetic energy")));
    assert!(messages.iter().any(|message| message.starts_with("unknown identifier `unknown`")));
    assert!(messages.iter().any(|message| message.starts_with("the potential energy cannot depend on rates")));
    assert!(messages.iter().any(|message| message.starts_with("unsupported function `foo`")));
    assert!(messages.iter().any(|message| message.starts_with("`m` is not a coordinate")));
}

#[test]
fn definitions_carry_their_dependencies() {
    let error = parse_model(quote! {
        pub struct Leaky;
        coordinates { x }
        parameters { m }
        let speed = x.dot();
        kinetic = m * speed.powi(2);
        potential = m * speed;
    })
    .unwrap_err();
    assert!(error.to_string().starts_with("the potential energy cannot depend on rates (`speed`)"), "{error}");
}

#[test]
fn decimals_are_exact() {
    let model = parse_model(quote! {
        pub struct Decimal;
        coordinates { x }
        kinetic = 0.055 * x.dot().powi(2) + 1.5e-3 * x.dot().powi(2);
    })
    .unwrap();
    assert_eq!(model.display(&model.kinetic).to_string(), "11*x.dot()^2/200 + 3*x.dot()^2/2000");
}

#[test]
fn builder_gives_the_parsed_model() {
    let mut builder = ModelBuilder::new("SimplePendulum", "A pendulum.");
    let theta = builder.coordinate("theta", "Angle from the downward vertical.");
    let m = builder.parameter("m", "");
    let l = builder.parameter("l", "");
    let g = builder.parameter("g", "");
    let c = builder.parameter("c", "");
    let torque = builder.input("torque", "");
    let height = builder.define("height", "", -l.clone() * theta.value().cos());
    let half = || Expr::from(1) / Expr::from(2);
    builder.kinetic(m.clone() * half() * (l * theta.rate()).powi(2));
    builder.potential(m * g * height);
    builder.dissipation(c * half() * theta.rate().powi(2));
    builder.force(theta, torque);
    let built = builder.build().unwrap();
    let parsed = parse_model(pendulum_tokens()).unwrap();
    assert_eq!(built.canonical_text(), parsed.canonical_text());
}

#[test]
fn builder_reports_every_problem() {
    let mut builder = ModelBuilder::new("Bad", "");
    let x = builder.coordinate("x", "");
    builder.coordinate("x", "");
    let u = builder.input("u", "");
    builder.potential(x.rate() + u);
    let error = builder.build().unwrap_err();
    assert_eq!(
        error.messages,
        ["duplicate name `x`", "model `Bad` has no kinetic energy", "the potential energy cannot depend on `x.dot()`"]
    );
}

#[test]
fn builder_rejects_handles_of_another_model() {
    let mut other = ModelBuilder::new("Other", "");
    other.coordinate("a", "");
    let foreign = other.coordinate("b", "");
    let mut builder = ModelBuilder::new("One", "");
    let x = builder.coordinate("x", "");
    builder.kinetic(x.rate().powi(2));
    builder.force(foreign, Expr::from(1));
    let error = builder.build().unwrap_err();
    assert_eq!(error.messages, ["a force refers to coordinate 1, but the model has 1"]);
}

/// A rigid body in a frame turning at a prescribed rate, in the model language's 3-D
/// kinematics, against the same energy from `space` by hand: equal at sample values.
#[test]
fn vector_definitions_expand_to_the_builders_scalars() {
    let model = parse_model(quote! {
        pub struct TurningBody;
        coordinates { q1, q2, q3 }
        parameters { a, b, c }
        inputs { spin }
        prescribed { spin.dot() = 0 }
        let orientation = rotation_123(q1, q2, q3);
        let omega = angular_velocity_123(q1, q2, q3) + spin * orientation[2];
        let inertia = diag(a, b, c);
        kinetic = dot(omega, inertia * omega) / 2 + dot(cross(omega, [1, 0, 0]), transpose(orientation) * [0, 0, 1]);
        speeds { w1 = omega[0], w2 = omega[1], w3 = omega[2] }
        state { q1, q2, q3, w1, w2, w3 }
        operating_point { none }
    })
    .unwrap();
    assert!(model.formulation.without_operating_point);
    assert_eq!(model.formulation.speeds.len(), 3);
    assert_eq!(
        model.definitions.iter().map(|definition| definition.name.as_str()).take(4).collect::<Vec<_>>(),
        ["orientation[0][0]", "orientation[0][1]", "orientation[0][2]", "orientation[1][0]"]
    );
    use crate::space::{self, XYZ};
    use crate::Symbol;
    let angles = [0, 1, 2].map(|i| Expr::Symbol(Symbol::Coordinate(i)));
    let rates = [0, 1, 2].map(|i| Expr::Symbol(Symbol::Rate(i)));
    let orientation = space::body_fixed(XYZ, &angles);
    let omega = space::add(
        &space::angular_velocity(XYZ, &angles, &rates),
        &space::scale(&Expr::Symbol(Symbol::Input(0)), &orientation[2]),
    );
    let inertia = space::diagonal([0, 1, 2].map(|i| Expr::Symbol(Symbol::Parameter(i))));
    let by_hand = space::half() * space::quadratic_form(&omega, &inertia)
        + space::dot(
            &space::cross(&omega, &space::unit(space::Axis::X)),
            &space::apply_transpose(&orientation, &space::unit(space::Axis::Z)),
        );
    let values = |symbol: Symbol| match symbol {
        Symbol::Coordinate(i) => [0.3, -0.7, 1.1][i],
        Symbol::Rate(i) => [0.2, 0.5, -0.4][i],
        Symbol::Parameter(i) => [1.5, 2.5, 3.5][i],
        Symbol::Input(_) => 0.9,
        _ => f64::NAN,
    };
    let declared = model.expand(&model.kinetic).eval(&values);
    assert!((declared - by_hand.eval(&values)).abs() < 1e-13, "{declared} vs {}", by_hand.eval(&values));
}

#[test]
fn vector_misuse_is_reported_with_its_span() {
    let error = parse_model(quote! {
        pub struct Bad;
        coordinates { q1, q2, q3 }
        parameters { a }
        let v = [q1, q2, q3];
        kinetic = a * v * v;
    })
    .unwrap_err();
    assert!(error.to_string().contains("`*` of two vectors is ambiguous"), "{error}");
}

#[test]
fn small_rotation_is_the_first_order_part_of_every_sequence() {
    use crate::space::{self, XYZ, ZYX};
    use crate::Symbol;
    let angles = [0, 1, 2].map(|i| Expr::Symbol(Symbol::Coordinate(i)));
    for (sequence, about_axes) in [(XYZ, [0, 1, 2]), (ZYX, [2, 1, 0])] {
        let exact = space::body_fixed(sequence, &angles);
        // ZYX turns first about z: its first angle is the rotation vector's third component.
        let small = space::small_rotation(&about_axes.map(|k| angles[k].clone()));
        // At angles of size h the difference is O(h²).
        for h in [1e-3, 1e-4] {
            let values = |symbol: Symbol| match symbol {
                Symbol::Coordinate(i) => h * [0.3, -0.7, 1.1][i],
                _ => f64::NAN,
            };
            for i in 0..3 {
                for j in 0..3 {
                    assert!(
                        (exact[i][j].eval(&values) - small[i][j].eval(&values)).abs() < 2.0 * h * h,
                        "{i}{j} at {h}"
                    );
                }
            }
        }
    }
}

/// A family of two variants that share a mass, a spring and the operating point, and the same
/// two models written out in full.
const SPRING_FAMILY: &str = r#"
    coordinates {
        /// Extension.
        x,
    }
    parameters { m, k, c, e }
    let stretch = x;
    kinetic = m / 2 * x.dot().powi(2);
    /// A linear spring.
    pub struct LinearSpring {
        potential = k / 2 * stretch.powi(2);
    }
    operating_point { x = 0, x.dot() = 0 }
    /// A hardening spring with damping.
    pub struct HardeningSpring {
        let quartic = e * stretch.powi(4);
        potential = k / 2 * stretch.powi(2) + quartic / 4;
        dissipation = c / 2 * x.dot().powi(2);
    }
"#;

const LINEAR_SPRING: &str = r#"
    /// A linear spring.
    pub struct LinearSpring;
    coordinates {
        /// Extension.
        x,
    }
    parameters { m, k, c, e }
    let stretch = x;
    kinetic = m / 2 * x.dot().powi(2);
    operating_point { x = 0, x.dot() = 0 }
    potential = k / 2 * stretch.powi(2);
"#;

const HARDENING_SPRING: &str = r#"
    /// A hardening spring with damping.
    pub struct HardeningSpring;
    coordinates {
        /// Extension.
        x,
    }
    parameters { m, k, c, e }
    let stretch = x;
    kinetic = m / 2 * x.dot().powi(2);
    operating_point { x = 0, x.dot() = 0 }
    let quartic = e * stretch.powi(4);
    potential = k / 2 * stretch.powi(2) + quartic / 4;
    dissipation = c / 2 * x.dot().powi(2);
"#;

fn tokens(text: &str) -> proc_macro2::TokenStream {
    text.parse().unwrap()
}

fn messages(text: &str) -> Vec<String> {
    crate::parse_models(tokens(text))
        .err()
        .map(|error| error.into_iter().map(|part| part.to_string()).collect())
        .unwrap_or_default()
}

#[test]
fn a_family_is_its_variants_written_out() {
    let family = crate::parse_models(tokens(SPRING_FAMILY)).unwrap();
    let written = [LINEAR_SPRING, HARDENING_SPRING].map(|text| parse_model(tokens(text)).unwrap());
    assert_eq!(family.len(), 2);
    for (variant, model) in family.iter().zip(&written) {
        assert_eq!(variant.canonical_text(), model.canonical_text());
        assert_eq!(fingerprint(variant), fingerprint(model));
    }
    assert_eq!(family[0].docs, "A linear spring.");
    assert!(family[0].dissipation.is_zero());
    assert_eq!(family[1].display(&family[1].expand(&family[1].potential)).to_string(), "k*x^2/2 + e*x^4/4");
    let names: Vec<String> = crate::declared_names(&tokens(SPRING_FAMILY)).into_iter().map(|(name, _)| name).collect();
    assert_eq!(names, ["LinearSpring", "HardeningSpring"]);
    // One model is not a family, and `parse_model` wants one.
    assert_eq!(crate::parse_models(tokens(LINEAR_SPRING)).unwrap().len(), 1);
    let error = parse_model(tokens(SPRING_FAMILY)).unwrap_err();
    assert!(error.to_string().contains("a family of 2 variants"), "{error}");
}

#[test]
fn a_shared_error_is_reported_once_and_a_variant_error_in_its_variant() {
    // `unknown` in the shared kinetic energy is one error, not one per variant; the second
    // variant's second `potential` is its own.
    let broken = SPRING_FAMILY
        .replace("m / 2 * x.dot()", "m / 2 * unknown * x.dot()")
        .replace("dissipation = c / 2 * x.dot().powi(2)", "potential = c * x");
    let found = messages(&broken);
    assert_eq!(found.len(), 2, "{found:#?}");
    assert!(found[0].starts_with("unknown identifier `unknown`"), "{found:#?}");
    assert!(found[1].starts_with("duplicate section `potential`"), "{found:#?}");
}

#[test]
fn a_family_is_checked_for_its_shape() {
    let cases = [
        // A single model and variants together.
        (
            "pub struct One; coordinates { x } parameters { m } kinetic = m * x.dot().powi(2); pub struct Two { potential = x.powi(2); }",
            "not both",
        ),
        // The single model's name after its sections.
        (
            "coordinates { x } parameters { m } pub struct Late; kinetic = m * x.dot().powi(2);",
            "comes first",
        ),
        // A variant inside a variant.
        (
            "coordinates { x } parameters { m } pub struct Outer { pub struct Inner { kinetic = m * x.dot().powi(2); } }",
            "variants do not nest",
        ),
        // Two variants of one name.
        (
            "coordinates { x } parameters { m } kinetic = m * x.dot().powi(2); pub struct Twice { } pub struct Twice { }",
            "duplicate variant `Twice`",
        ),
        // Sections and no name at all.
        (
            "coordinates { x } parameters { m } kinetic = m * x.dot().powi(2);",
            "a model starts with `pub struct Name;`",
        ),
        // Neither `;` nor a body after the name.
        (
            "pub struct Odd = 1;",
            "expected `;` after the model's name",
        ),
        // Something that is neither a model nor a section.
        ("fn main() {}", "a model starts with `pub struct Name;`"),
    ];
    // More variants than the bound: each would be lowered with every shared section.
    let many: String = (0..=crate::MAX_VARIANTS).map(|index| format!("pub struct V{index} {{}}")).collect();
    let too_many = format!("coordinates {{ x }} parameters {{ m }} kinetic = m * x.dot().powi(2); {many}");
    let found = messages(&too_many);
    assert!(
        found
            == [format!(
                "a family has at most {} variants; declare the others in another `model!`",
                crate::MAX_VARIANTS
            )],
        "{found:#?}"
    );
    assert_eq!(
        crate::parse_models(tokens(&too_many.replace(&format!("pub struct V{} {{}}", crate::MAX_VARIANTS), "")))
            .unwrap()
            .len(),
        crate::MAX_VARIANTS
    );
    for (text, expected) in cases {
        let found = messages(text);
        assert!(found.iter().any(|message| message.contains(expected)), "{text}: {found:#?}");
    }
}

#[test]
fn a_variants_sections_stand_where_its_blocks_stand() {
    // Each variant defines the spring the shared potential uses, and one adds a section later.
    let family = crate::parse_models(tokens(
        r#"
        coordinates { x }
        parameters { m, k, e }
        /// A linear spring.
        pub struct Soft { let spring = k * x.powi(2) / 2; }
        /// A hardening spring.
        pub struct Hard { let spring = k * x.powi(2) / 2 + e * x.powi(4) / 4; }
        kinetic = m / 2 * x.dot().powi(2);
        potential = spring;
        Hard { operating_point { x = 0 } }
    "#,
    ))
    .unwrap();
    let written = [
        "/// A linear spring.\npub struct Soft; coordinates { x } parameters { m, k, e } let spring = k * x.powi(2) / 2; kinetic = m / 2 * x.dot().powi(2); potential = spring;",
        "/// A hardening spring.\npub struct Hard; coordinates { x } parameters { m, k, e } let spring = k * x.powi(2) / 2 + e * x.powi(4) / 4; kinetic = m / 2 * x.dot().powi(2); potential = spring; operating_point { x = 0 }",
    ]
    .map(|text| parse_model(tokens(text)).unwrap());
    assert_eq!(family.len(), 2);
    for (variant, model) in family.iter().zip(&written) {
        assert_eq!(variant.canonical_text(), model.canonical_text());
    }
    // A block for a variant not declared above, and a doc comment on a later block.
    let found =
        messages("coordinates { x } parameters { m } Later { kinetic = m * x.dot().powi(2); } pub struct Later {}");
    assert!(
        found.iter().any(|message| message.contains("a variant declared above as `pub struct Later { … }`")),
        "{found:#?}"
    );
    let found = messages(
        "coordinates { x } parameters { m } pub struct Once {} /// Again.\nOnce { kinetic = m * x.dot().powi(2); }",
    );
    assert!(
        found.iter().any(|message| message.contains("a variant's doc comment goes on its `pub struct`")),
        "{found:#?}"
    );
}

/// The language reference's example of a family (`docs/language.md`, the rustdoc of
/// `lagrange_runtime::model!`) parses into its two variants, the second damped.
#[test]
fn the_references_family_example_parses() {
    let reference = include_str!("../../../docs/language.md");
    let section = &reference[reference.find("## Variants").expect("the reference has a Variants section")..];
    let code = section
        .split("```rust\n")
        .nth(1)
        .and_then(|rest| rest.split("```").next())
        .expect("the section has a Rust example");
    let body = code
        .split_once("model! {")
        .and_then(|(_, rest)| rest.rsplit_once("\n}"))
        .map(|(body, _)| body)
        .expect("the example is one model! invocation");
    let family = crate::parse_models(tokens(body)).unwrap();
    let names: Vec<&str> = family.iter().map(|model| model.name.as_str()).collect();
    assert_eq!(names, ["LinearSpring", "HardeningSpring"]);
    assert!(family[0].dissipation.is_zero());
    assert!(!family[1].dissipation.is_zero());
}

/// An `outputs` section: functions of the state, using definitions and their time derivatives
/// (a point's speed), part of the fingerprint; a vector or matrix is an output per component
/// (`position[0]`, `r[0][1]`); an acceleration (directly or through the derivative of a rate)
/// or a name used twice is an error on its token.
#[test]
fn outputs_are_functions_of_the_state() {
    let model = parse_model(quote! {
        pub struct Cart;
        coordinates { x }
        parameters { m, k }
        inputs { push }
        let p = [x, 0, 0];
        kinetic = m / 2 * x.dot().powi(2);
        potential = k / 2 * x.powi(2);
        forces { x: push }
        outputs {
            /// The spring's force.
            spring_force = -k * x,
            speed = sqrt(dot(p.dot(), p.dot())),
            power = push * x.dot(),
        }
    })
    .unwrap();
    let names: Vec<&str> = model.outputs.iter().map(|output| output.name.as_str()).collect();
    assert_eq!(names, ["spring_force", "speed", "power"]);
    assert_eq!(model.outputs[0].docs, "The spring's force.");
    assert!(model.canonical_text().contains("outputs:\n  /// The spring's force.\n  spring_force = -k*x"));
    let speed = model.expand(&model.outputs[1].value);
    let at = |symbol| match symbol {
        crate::Symbol::Rate(0) => -3.0,
        _ => 1.0,
    };
    assert_eq!(speed.eval(&at), 3.0);
    let components = parse_model(quote! {
        pub struct Cart;
        coordinates { x }
        parameters { m }
        let p = [x, 0, 0];
        kinetic = m / 2 * x.dot().powi(2);
        outputs { position = p + [0, 1, 0], r = rotation_z(x) }
    })
    .unwrap();
    let names: Vec<&str> = components.outputs.iter().map(|output| output.name.as_str()).collect();
    assert_eq!(&names[..4], ["position[0]", "position[1]", "position[2]", "r[0][0]"]);
    assert_eq!(names.len(), 12);
    let at_half = |symbol| if symbol == crate::Symbol::Coordinate(0) { 0.5 } else { f64::NAN };
    let value = |index: usize| components.expand(&components.outputs[index].value).eval(&at_half);
    assert_eq!((value(0), value(1), value(2)), (0.5, 1.0, 0.0));
    // The direction cosines `C_ij = reference_i · body_j`: r[0][1] = −sin x.
    assert_eq!(value(4), -(0.5f64.sin()));
    for (outputs, message) in [
        (quote!(outputs { jerk = x.dot().dot() }), "acceleration"),
        (quote!(outputs { kinetic_power = (m * x.dot()).dot() }), "acceleration"),
        (quote!(outputs { m = x }), "duplicate name `m`"),
        (quote!(outputs { a = x, a = k }), "duplicate name `a`"),
    ] {
        let error = parse_model(quote! {
            pub struct Cart;
            coordinates { x }
            parameters { m, k }
            let p = [x, 0, 0];
            kinetic = m / 2 * x.dot().powi(2);
            #outputs
        })
        .err()
        .unwrap_or_else(|| panic!("{outputs} was accepted"));
        let text = error.into_iter().map(|error| error.to_string()).collect::<Vec<_>>().join("; ");
        assert!(text.contains(message), "{outputs}: {text}");
    }
}

/// The printed form of sums' terms, fractions and powers, including products that are not
/// canonical (a number after the first factor, a product among a product's factors, a zero
/// coefficient), which print as `Expr::product` would fold them; and `printed_prefix`, which
/// gives a start of that form, the whole where it says so. The strings follow the printing
/// rules worked out by hand: a term's sign joins it to the sum, negative powers and fractions'
/// denominators go after `/`, a power's fractional exponent is parenthesised.
#[test]
fn printed_forms_fold_as_products_do_and_their_starts_are_prefixes() {
    let [x, y, z] = [0, 1, 2].map(|index| Expr::Symbol(Symbol::Parameter(index)));
    let number = |numerator: i128, denominator: i128| Expr::Number(Rational::new(numerator, denominator).unwrap());
    let cases = [
        (
            Expr::Add(vec![
                Expr::Mul(vec![Expr::integer(-3), x.clone(), y.clone()]),
                Expr::Mul(vec![Expr::integer(2), z.clone().powi(-1)]),
                number(1, 2),
            ]),
            "-3*p0*p1 + 2/p2 + 1/2",
        ),
        (Expr::Add(vec![Expr::Mul(vec![x.clone(), Expr::integer(3), y.clone()])]), "3*p0*p1"),
        (
            Expr::Add(vec![Expr::Mul(vec![Expr::integer(2), Expr::Mul(vec![x.clone(), y.clone()])]), z.clone()]),
            "2*p0*p1 + p2",
        ),
        (Expr::Mul(vec![Expr::integer(-1), x.clone().powi(-2), y.clone().sqrt()]), "-sqrt(p1)/(p0^2)"),
        (Expr::Add(vec![y.clone(), Expr::Mul(vec![number(-3, 4), x.clone()])]), "p1 - 3*p0/4"),
        (x.clone().pow(number(3, 2)), "p0^(3/2)"),
        (Expr::Mul(vec![Expr::integer(2), Expr::Add(vec![x.clone(), y.clone()])]), "2*(p0 + p1)"),
        (Expr::Add(vec![Expr::Mul(vec![Expr::integer(0), x.clone()]), y.clone()]), "0 + p1"),
        (Expr::Add(vec![Expr::Mul(vec![Expr::integer(1), x.clone()]), Expr::Mul(vec![Expr::integer(5)])]), "p0 + 5"),
        (Expr::Mul(vec![x.clone(), y.clone().powi(-1), z.clone().powi(-3)]), "p0/(p1*p2^3)"),
    ];
    for (expr, printed) in cases {
        assert_eq!(expr.to_string(), printed);
        for limit in 0..=printed.len() + 2 {
            let (start, cut) = expr.printed_prefix(limit);
            assert!(printed.starts_with(&start), "{start:?} starts {printed:?}");
            if cut {
                assert!(start.len() >= limit, "{start:?} has at least {limit} bytes");
            } else {
                assert_eq!(start, printed, "not cut at {limit}: the whole");
            }
        }
    }
}
