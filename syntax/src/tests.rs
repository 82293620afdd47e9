//! Unit tests of the model language, without the macro.

use crate::{fingerprint, parse_model, Expr, ModelBuilder};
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
    assert_eq!(error.messages, ["duplicate name `x`", "model `Bad` has no kinetic energy", "the potential energy cannot depend on `x.dot()`"]);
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
