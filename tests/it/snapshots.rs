//! Readable snapshots of every model at each stage: the IR, Lagrange's equations, and the
//! linearisation. The generated Rust is not snapshotted here: `generated/` is that snapshot,
//! and `cargo lagrange generate --check` guards it.

use lagrange_families as families;
use lagrange_syntax::{models_in_source, Model};

/// The models of `models/src/`, read as text the way the xtask reads them, and the
/// builder-made chain.
fn workspace_models() -> Vec<Model> {
    let sources = [
        include_str!("../../models/src/lib.rs"),
        include_str!("../../models/src/station.rs"),
        include_str!("../../models/src/robe_kane.rs"),
        include_str!("../../models/src/constrained.rs"),
        include_str!("../../models/src/periodic.rs"),
        include_str!("../../models/src/attitude.rs"),
        include_str!("../../models/src/etkin.rs"),
        include_str!("../../models/src/bicycle.rs"),
        include_str!("../../models/src/multibody.rs"),
    ];
    let mut models: Vec<Model> = sources
        .iter()
        .flat_map(|source| models_in_source(source).unwrap())
        .flat_map(|found| found.models.unwrap())
        .collect();
    models.extend(families::workspace_models());
    models
}

fn check(model: &Model) {
    let stem = model.file_stem();
    insta::assert_snapshot!(format!("{stem}__ir"), model.canonical_text());
    if (model.formulation.without_operating_point && model.formulation.constraints.is_empty())
        || model.coordinates.len() > 9
    {
        // Nothing to linearise, or equations that run to pages (the 3-D models, the 12-link
        // chain): `generated/` holds them, and their checks are the test vectors, the gravity
        // snapshot of `robe_kane.rs` and the independent evaluation of `independent.rs`.
        return;
    }
    let equations = lagrange_codegen::derive_equations(model).unwrap();
    let text = lagrange_codegen::equations_text(model, &equations);
    if text.len() > 20_000 {
        // Equations that run to pages (Etkin's satellite in the exact orbit): `generated/`
        // holds them, and the reports' tests check them against the circular orbit.
        return;
    }
    insta::assert_snapshot!(format!("{stem}__equations"), text);
    if !model.formulation.constraints.is_empty() {
        // Constrained models are linearised at run time (`tests/it/constrained.rs`); where the
        // point is known, `show` prints Kane's second-order form in closed form too.
        if let Some(form) = lagrange_codegen::constrained_second_order(model, &equations).unwrap() {
            let text = lagrange_codegen::constrained_second_order_text(model, &form);
            insta::assert_snapshot!(format!("{stem}__second_order"), text);
        }
        return;
    }
    let linear = lagrange_codegen::linearize(model, &equations).unwrap();
    insta::assert_snapshot!(format!("{stem}__linear"), lagrange_codegen::linear_text(model, &linear));
}

#[test]
fn every_model_at_every_stage() {
    let models = workspace_models();
    assert_eq!(models.len(), 27);
    for model in &models {
        check(model);
    }
}

/// Models built in code have no macro to check their fingerprint, so this test does: the
/// included `generated/pendulum_chain3.rs` must come from `pendulum_chain(3)` as it is now.
#[test]
fn builder_models_match_their_generated_code() {
    let chain = families::pendulum_chain(3).unwrap();
    assert_eq!(
        lagrange_models::PendulumChain3::FINGERPRINT,
        lagrange_syntax::fingerprint(&chain),
        "generated/pendulum_chain3.rs is stale; run `cargo lagrange generate`"
    );
    let chain12 = families::pendulum_chain(12).unwrap();
    assert_eq!(
        lagrange_models::PendulumChain12::FINGERPRINT,
        lagrange_syntax::fingerprint(&chain12),
        "generated/pendulum_chain12.rs is stale; run `cargo lagrange generate`"
    );
}

/// A one-term edit of a model changes few lines of its generated file: temporaries are named
/// after what they compute, not numbered by position (a new temporary once renumbered every
/// later `tmpN`). Measured on the three-link chain, with a term `m1 g l1 cos(θ1 + θ3)` added to
/// V: 13 of 400 lines change, where positional names (`tmpN`) changed 24 of 387.
#[test]
fn a_one_term_edit_gives_a_small_diff() {
    one_term_edit_changes_few_lines(3);
}

/// The same edit of the 12-link chain (issue "Structure-preserving derivation", item 3), whose
/// bodies share sums and products across rows and are split into part functions.
#[test]
fn a_one_term_edit_of_the_twelve_link_chain_gives_a_small_diff() {
    one_term_edit_changes_few_lines(12);
}

/// Adds `m1 g l1 cos(θ1 + θ3)` to the n-link chain's V and asserts that fewer than a tenth of
/// the generated file's lines change.
fn one_term_edit_changes_few_lines(links: usize) {
    use lagrange_syntax::{Expr, Symbol};
    let chain = families::pendulum_chain(links).unwrap();
    let mut edited = chain.clone();
    let p = |index| Expr::symbol(Symbol::Parameter(index));
    let angle = Expr::symbol(Symbol::Coordinate(0)) + Expr::symbol(Symbol::Coordinate(2));
    let g = chain.parameters.iter().position(|parameter| parameter.name == "g").unwrap();
    let (m1, l1) = (
        chain.parameters.iter().position(|parameter| parameter.name == "m1").unwrap(),
        chain.parameters.iter().position(|parameter| parameter.name == "l1").unwrap(),
    );
    edited.potential = edited.potential.clone() + p(m1) * p(g) * p(l1) * angle.cos();
    let text =
        |model: &lagrange_syntax::Model| lagrange_codegen::generate(model, "tests/it/snapshots.rs").unwrap().text;
    let (before, after) = (text(&chain), text(&edited));
    // Lines of the edited file that the original lacks (a multiset difference: an upper bound on
    // a line diff's insertions).
    let mut remaining: std::collections::BTreeMap<&str, usize> = std::collections::BTreeMap::new();
    for line in before.lines() {
        *remaining.entry(line).or_default() += 1;
    }
    let mut changed = 0;
    for line in after.lines() {
        match remaining.get_mut(line) {
            Some(count) if *count > 0 => *count -= 1,
            _ => changed += 1,
        }
    }
    let total = after.lines().count();
    eprintln!("{links} links: {changed} of {total} lines changed");
    assert!(changed * 10 < total, "{changed} of {total} lines changed");
}

/// The model's own definitions name the generated code's locals wherever a body computes them
/// (issue "Structure-preserving derivation", items 2 and 3): `mu` and `total` are parameter
/// groups that survive differentiation, found inside the longer products and sums of M, f and
/// the linear matrices; `span` is a sum of coordinates, found in the potential energy.
#[test]
fn definitions_name_the_generated_locals() {
    let source = r#"
        model! {
            pub struct TwoBodies;
            coordinates { x1, x2 }
            parameters { m1, m2, k, c, g }
            let mu = m1 * m2 / (m1 + m2);
            let total = m1 + m2 + c;
            let span = x2 - x1;
            kinetic = mu / 2 * (x2.dot() - x1.dot()).powi(2) + total / 2 * x1.dot().powi(2);
            potential = k / 2 * span.powi(2) + g * total / 2 * x1.powi(2);
            dissipation = c * mu / 2 * x1.dot().powi(2);
            operating_point { x1 = 0, x2 = 0 }
        }
    "#;
    let model = models_in_source(source).unwrap().remove(0).models.unwrap().remove(0);
    let text = lagrange_codegen::generate(&model, "tests/it/snapshots.rs").unwrap().text;
    for local in ["let mu = m1 * m2 / ", "let total = ", "let span = x2 - x1;", "mass_matrix[(1, 1)] = mu;"] {
        assert!(text.contains(local), "no `{local}` in\n{text}");
    }
    // Used where they stand, not re-expanded: no other line spells μ out again.
    for line in text.lines().filter(|line| line.contains("m1 * m2 /")) {
        assert!(line.trim_start().starts_with("let mu = "), "{line}\n{text}");
    }
}
