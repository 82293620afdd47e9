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
        // r = input q̈ + stiffness q.
        jacobians: crate::ResidualJacobians {
            by_coordinates: vec![vec![stiffness.clone()]],
            by_rates: vec![vec![Expr::zero()]],
            by_inputs: vec![vec![]],
        },
        mass_matrix: vec![vec![input.clone()]],
        forcing: vec![-(stiffness.clone() * angle.value())],
        kinetic: model.kinetic.clone(),
        potential: model.potential.clone(),
        dissipation: Expr::zero(),
        outputs: Vec::new(),
        applied_forces: vec![],
        first_order: None,
        speeds: None,
        constraints: None,
        shared: Vec::new(),
        momenta: Vec::new(),
    };
    let linear = Linear {
        operating_point: OperatingPoint {
            coordinates: vec![Expr::zero()],
            rates: vec![Expr::zero()],
            inputs: vec![],
            unknowns: vec![],
        },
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
        // Only the emission matters here: ∂r/∂u = −1, and an entry in the acceleration, whose
        // local must not collide either.
        jacobians: crate::ResidualJacobians {
            by_coordinates: vec![vec![
                Expr::integer(2) * variant.clone() * Expr::symbol(lagrange_syntax::Symbol::Acceleration(0)),
            ]],
            by_rates: vec![vec![Expr::zero()]],
            by_inputs: vec![vec![Expr::integer(-1)]],
        },
        mass_matrix: vec![vec![keyword]],
        forcing: vec![forcing],
        kinetic: model.kinetic.clone(),
        potential: Expr::zero(),
        dissipation: Expr::zero(),
        outputs: Vec::new(),
        applied_forces: vec![],
        first_order: None,
        speeds: None,
        constraints: None,
        shared: Vec::new(),
        momenta: Vec::new(),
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
        "impl ::lagrange_runtime::traits::Mechanical<1, 1> for super::Hostile {",
        "::lagrange_runtime::__private::impl_model! {",
        "let r#type = self.r#type;",
        "let None_ = self.None;",
        "let Some_ = u[0];",
    ] {
        assert!(text.contains(expected), "`{expected}` missing from\n{text}");
    }
    // Only the struct stands in the including module; everything else is in the child module.
    let file = syn::parse_file(&text).unwrap();
    assert_eq!(file.items.len(), 2, "{text}");
    // The struct, in the including module, names its primitives by path; the child module
    // imports nothing, so a primitive's plain name there cannot be shadowed by the user's items.
    let (outside, inside) = text.split_once("mod __lagrange_hostile {").unwrap();
    assert!(!outside.contains(" f64") && !outside.contains("<f64"), "{outside}");
    assert!(!inside.contains("use ") && !text.contains(" Result<"), "{text}");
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
    equations.forcing[0] = Expr::symbol(lagrange_syntax::Symbol::Definition(7))
        + Expr::integer(i128::MIN + 1).pow(Expr::integer(i128::MAX));
    let text = emit(&model, "test", &equations, None).text;
    assert!(syn::parse_file(&text).is_ok(), "{text}");
    for expected in [
        "pub struct _self_ {",
        "pub _self_: ::core::primitive::f64,",
        "pub __: ::core::primitive::f64,",
        "let _a_b_ = q[0];",
        "::core::compile_error!",
    ] {
        assert!(text.contains(expected), "`{expected}` missing from\n{text}");
    }
}

/// ARCHITECTURE.md's invariant "one boundary to the CAS": no source file of this crate outside
/// `src/cas/` names the `symbolica` crate, and no other crate of the workspace depends on it.
#[test]
fn only_the_cas_module_names_symbolica() {
    fn sources(directory: &std::path::Path, found: &mut Vec<std::path::PathBuf>) {
        for entry in std::fs::read_dir(directory).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                sources(&path, found);
            } else if path.extension().is_some_and(|extension| extension == "rs") {
                found.push(path);
            }
        }
    }
    let crate_root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let boundary = crate_root.join("src").join("cas");
    let mut files = Vec::new();
    sources(&crate_root.join("src"), &mut files);
    assert!(files.iter().any(|file| file.starts_with(&boundary)), "the boundary module moved");
    for file in files.iter().filter(|file| !file.starts_with(&boundary)) {
        let text = std::fs::read_to_string(file).unwrap();
        let compact: String = text.chars().filter(|character| !character.is_whitespace()).collect();
        // Spelled in pieces, so that this file does not name the crate itself.
        let (cas, numeric) = (["symbo", "lica"].concat(), ["nume", "rica"].concat());
        for naming in [format!("{cas}::"), format!("use{cas}"), format!("externcrate{cas}"), format!("{numeric}::")] {
            assert!(!compact.contains(&naming), "{} names the CAS (`{naming}`) outside src/cas/", file.display());
        }
    }
    // Every manifest of the workspace: its root's folders and those of `crates/`.
    let workspace = lagrange_syntax::layout::workspace_root(crate_root);
    let folders = |directory: &std::path::Path| -> Vec<std::path::PathBuf> {
        std::fs::read_dir(directory)
            .map(|entries| entries.filter_map(|entry| entry.ok().map(|entry| entry.path())).collect())
            .unwrap_or_default()
    };
    let mut manifests: Vec<std::path::PathBuf> = folders(&workspace)
        .into_iter()
        .chain(folders(&workspace.join("crates")))
        .map(|folder| folder.join("Cargo.toml"))
        .collect();
    manifests.push(workspace.join("Cargo.toml"));
    assert!(manifests.iter().filter(|manifest| manifest.is_file()).count() > 8, "the workspace's manifests are found");
    for manifest in manifests {
        let Ok(text) = std::fs::read_to_string(&manifest) else { continue };
        if manifest.parent() == Some(crate_root) {
            continue;
        }
        let depends = text.lines().any(|line| {
            let line = line.trim_start();
            line.starts_with("symbolica")
                || line.starts_with("numerica")
                || line.contains("symbolica.workspace")
                || line.contains("package = \"symbolica\"")
        });
        // The workspace manifest pins the version for codegen; it is not a crate that uses it.
        let is_workspace_root = manifest.parent() == Some(workspace.as_path());
        assert!(is_workspace_root || !depends, "{} depends on Symbolica", manifest.display());
    }
}
