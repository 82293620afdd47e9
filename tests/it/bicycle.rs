//! The benchmark bicycle (`lagrange_models::BenchmarkBicycle`): Whipple's model written as
//! positions and orientations, with the steer axis the tilted product
//! `rotation_y(λ) * rotation_z(δ) * transpose(rotation_y(λ))` inside a contact constraint with
//! a square root, derived as written, and its linearisation against the published benchmark
//! (Meijaard, Papadopoulos, Ruina, Schwab, "Linearized dynamics equations for the balance and
//! steer of a bicycle: a benchmark and review", Proc. R. Soc. A 463, 2007).

use lagrange_codegen::{derive_by_expansion, derive_equations, derive_over_definitions, Equations};
use lagrange_models::BenchmarkBicycle;
use lagrange_runtime::constrained::{linearize_constrained, ConstrainedLinearization};
use lagrange_runtime::traits::Constrained;
use lagrange_syntax::{parse_model, shared_values, Expr, Sample};

/// The benchmark's parameters (its Table 1), at forward speed `v`.
fn benchmark(v: f64) -> BenchmarkBicycle {
    BenchmarkBicycle {
        w: 1.02,
        c: 0.08,
        lambda: std::f64::consts::PI / 10.0,
        g: 9.81,
        v,
        r_r: 0.3,
        m_r: 2.0,
        i_rxx: 0.0603,
        i_ryy: 0.12,
        x_b: 0.3,
        z_b: -0.9,
        m_b: 85.0,
        i_bxx: 9.2,
        i_byy: 11.0,
        i_bzz: 2.8,
        i_bxz: 2.4,
        x_h: 0.9,
        z_h: -0.7,
        m_h: 4.0,
        i_hxx: 0.05892,
        i_hyy: 0.06,
        i_hzz: 0.00708,
        i_hxz: -0.00756,
        r_f: 0.35,
        m_f: 3.0,
        i_fxx: 0.1405,
        i_fyy: 0.28,
    }
}

fn linearized(v: f64) -> ConstrainedLinearization {
    let bicycle = benchmark(v);
    let (q, q_dot, u) = bicycle.constrained_operating_point().expect("declared");
    linearize_constrained(&bicycle, 0.0, &q, &q_dot, &u, None).unwrap()
}

/// `M q̈ + v C₁ q̇ + (g K₀ + v² K₂) q = 0` in the roll and steer angles: the benchmark's
/// matrices to their published fourteen digits (its equations (A 19)–(A 22) evaluated, Table 2
/// of the paper), from Kane's second-order form of the constrained linearisation.
#[test]
fn the_benchmark_bicycle_has_the_published_matrices() {
    let mass = [[80.81722, 2.31941332208709], [2.31941332208709, 0.29784188199686]];
    let c1 = [[0.0, 33.86641391492494], [-0.85035641456978, 1.68540397397560]];
    let k0 = [[-80.95, -2.59951685249872], [-2.59951685249872, -0.80329488458618]];
    let k2 = [[0.0, 76.59734589573222], [0.0, 2.65431523794604]];
    let (g, v) = (9.81, 3.7);
    let linear = linearized(v);
    let names = &linear.state_names;
    // The independent speeds are the roll, steer and rear wheel rates (`dependent` names the
    // others); the coordinates that matter, roll and steer.
    let speed = |name: &str| names.iter().filter(|name| name.ends_with(".dot()")).position(|n| n == name).unwrap();
    let coordinate = |name: &str| names.iter().position(|n| n == name).unwrap();
    let form = linear.second_order();
    let (speeds, angles) = ([speed("phi.dot()"), speed("delta.dot()")], [coordinate("phi"), coordinate("delta")]);
    let close = |actual: f64, expected: f64, what: &str| {
        assert!((actual - expected).abs() <= 1e-12 * expected.abs().max(1.0), "{what}: {actual} vs {expected}");
    };
    for i in 0..2 {
        for j in 0..2 {
            close(form.mass[(speeds[i], speeds[j])], mass[i][j], &format!("M[{i}][{j}]"));
            close(form.damping[(speeds[i], speeds[j])], v * c1[i][j], &format!("C[{i}][{j}]"));
            let stiffness = g * k0[i][j] + v * v * k2[i][j];
            close(form.stiffness[(speeds[i], angles[j])], stiffness, &format!("K[{i}][{j}]"));
        }
    }
}

/// The benchmark's eigenvalues at 5 m/s (its Table 2: weave, capsize and castor) and its
/// self-stable speed range, 4.292 < v < 6.024 m/s between the weave and capsize speeds.
#[test]
fn the_benchmark_bicycle_is_self_stable_between_its_published_speeds() {
    let values = linearized(5.0).nonzero_eigenvalues().unwrap();
    let expected = [
        (-14.07838969279822, 0.0),
        (-0.77534188219585, -4.46486771378823),
        (-0.77534188219585, 4.46486771378823),
        (-0.32286642900409, 0.0),
    ];
    assert_eq!(values.len(), expected.len(), "{values:?}");
    let mut values: Vec<(f64, f64)> = values.iter().map(|value| (value.re, value.im)).collect();
    values.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    for (actual, wanted) in values.iter().zip(expected) {
        assert!((actual.0 - wanted.0).abs() < 1e-10 && (actual.1 - wanted.1).abs() < 1e-10, "{actual:?} vs {wanted:?}");
    }
    // The eigenvalues of the roll and steer block of A (its rows depend on nothing else: yaw
    // enters them by rounding only, ~1e-14), where `nonzero_eigenvalues` would drop the
    // capsize root as it passes through zero.
    let largest_real = |v: f64| {
        let linear = linearized(v);
        let states: Vec<usize> = ["phi", "delta", "phi.dot()", "delta.dot()"]
            .iter()
            .map(|name| linear.state_names.iter().position(|state| state == name).unwrap())
            .collect();
        let block = linear.state_matrix.select_rows(&states).select_columns(&states);
        let values = lagrange_runtime::modal::eigenvalues_dynamic(&block).unwrap();
        values.iter().map(|value| value.re).fold(f64::NEG_INFINITY, f64::max)
    };
    let boundary = |unstable: f64, stable: f64| {
        lagrange_runtime::floquet::bisect(
            |v| Ok(if largest_real(v) > 0.0 { 1.0 } else { -1.0 }),
            unstable,
            stable,
            1e-11,
        )
        .unwrap()
    };
    assert!((boundary(4.0, 5.0) - 4.29238253634111).abs() < 1e-9, "weave speed");
    assert!((boundary(6.5, 5.0) - 6.02426201538837).abs() < 1e-9, "capsize speed");
}

/// The disc on its contact (`disc_on_its_contact`), derived over its definitions and by
/// expansion, two independent derivations: its constraint rows, biases, acceleration form and
/// every Jacobian agree.
#[test]
fn constraints_derived_over_the_definitions_are_the_expanded_ones() {
    let model = disc_on_its_contact(quote::quote! { operating_point { none } });
    let shared = derive_over_definitions(&model).unwrap();
    let expanded = derive_by_expansion(&model).unwrap();
    assert!(expanded.shared.is_empty() && !shared.shared.is_empty());
    let parameters = [1.3, 0.4, 9.81];
    for seed in 0..3 {
        let q: Vec<f64> = (0..6).map(|i| 0.3 * seed as f64 - 0.17 * i as f64 + 0.1).collect();
        let rates: Vec<f64> = (0..6).map(|i| 0.2 + 0.11 * (i + seed) as f64).collect();
        let got = constraint_values(&shared, &parameters, &q, &rates);
        let expected = constraint_values(&expanded, &parameters, &q, &rates);
        assert_eq!(got.len(), expected.len());
        let scale = expected.iter().fold(1.0f64, |largest, value| largest.max(value.abs()));
        for (index, (got, expected)) in got.iter().zip(&expected).enumerate() {
            assert!((got - expected).abs() <= 1e-12 * scale, "entry {index}: {got} vs {expected}");
        }
    }
}

/// A rolling disc whose centre's height is a coordinate tied to its lean by a contact
/// constraint, written with the kinematics (`body_kinetic`, `.dot()`, the contact point's
/// material velocity), at `point`.
fn disc_on_its_contact(point: proc_macro2::TokenStream) -> lagrange_syntax::Model {
    parse_model(quote::quote! {
        pub struct HeightDisc;
        coordinates { x, y, z, psi, theta, phi }
        parameters { m, r, g }
        let lean = rotation_z(psi) * rotation_x(theta);
        let disc = lean * rotation_y(phi);
        let centre = [x, y, z];
        let to_contact = lean * [0, 0, -r];
        let slip = centre.dot() + cross(reference_angular_velocity(disc), to_contact);
        kinetic = body_kinetic(m, diag(m * r.powi(2) / 4, m * r.powi(2) / 2, m * r.powi(2) / 4), centre, disc);
        potential = uniform_gravity_potential(m, [0, 0, -g], centre);
        constraints { touch: z + to_contact[2] }
        rolling { slip_x: slip[0], slip_y: slip[1] }
        #point
    })
    .unwrap()
}

/// Every field of a derivation's constraint equations, evaluated at a state.
fn constraint_values(equations: &Equations, parameters: &[f64], q: &[f64], rates: &[f64]) -> Vec<f64> {
    let sample = Sample { parameters, solutions: &[], time: 0.0, coordinates: q, rates, inputs: &[] };
    let shared = shared_values(&equations.shared, &sample);
    let at = |expr: &Expr| expr.evaluate_with_shared(&sample, &shared);
    let constraints = equations.constraints.as_ref().expect("constrained");
    let blocks = [
        &constraints.matrix,
        &constraints.velocity_jacobian,
        &constraints.acceleration_by_coordinates,
        &constraints.acceleration_by_rates,
        &constraints.forcing_by_coordinates,
        &constraints.forcing_by_rates,
    ];
    let lists = [&constraints.holonomic, &constraints.bias, &constraints.acceleration];
    lists
        .into_iter()
        .flatten()
        .chain(blocks.into_iter().flatten().flatten())
        .chain(constraints.hessians.iter().flatten().flatten())
        .map(at)
        .collect()
}

/// A constrained model the expansion refuses (a potential through twelve nested tangents) is
/// derived over its definitions, and its constraints are checked there as by expansion: a
/// rolling constraint that is not linear in the rates is an error naming it, and an operating
/// point off a holonomic constraint is one naming what it violates.
#[test]
fn constraints_over_the_definitions_are_checked() {
    let source = |rolling: &str, point: &str| {
        let mut text = String::from("pub struct Nested; coordinates { x, y, s } parameters { m, k, l } let a0 = x;");
        for i in 1..=12 {
            text += &format!(" let a{i} = tan(a{});", i - 1);
        }
        text += " kinetic = m / 2 * (x.dot().powi(2) + y.dot().powi(2) + s.dot().powi(2)); potential = k / 2 * a12.powi(2);";
        text += &format!(" constraints {{ rod: x.powi(2) + y.powi(2) - l.powi(2) }} rolling {{ {rolling} }} {point}");
        parse_model(text.parse().unwrap()).unwrap()
    };
    let good = source("roll: s.dot() - l * y.dot()", "operating_point { y = -l }");
    let equations = derive_equations(&good).unwrap();
    assert!(!equations.shared.is_empty(), "derived by expansion");
    lagrange_codegen::generate(&good, "tests/it/bicycle.rs").unwrap();
    let nonlinear = source("roll: s.dot() - l * y.dot() * x.dot()", "operating_point { y = -l }");
    let error = derive_equations(&nonlinear).unwrap_err().to_string();
    assert!(error.contains("the constraint `roll`") && error.contains("not linear in the rates"), "{error}");
    let off = source("roll: s.dot() - l * y.dot()", "operating_point { y = l / 2 }");
    let error = lagrange_codegen::generate(&off, "tests/it/bicycle.rs").unwrap_err().to_string();
    assert!(error.contains("the constraint `rod`") && error.contains("violates"), "{error}");
}

/// `cargo lagrange study`'s sweep over the speed finds the self-stable range at the published
/// weave and capsize speeds, to the bisection's tolerance (a millionth of the range): the
/// capsize root crosses zero from a strictly decaying side, so the boundary is placed at its
/// crossing, not where it passes the verdict's marginal tolerance (1e-4 m/s later).
#[test]
fn a_study_over_the_speed_finds_the_weave_and_capsize_speeds() {
    let bicycle = benchmark(0.0);
    let names = <BenchmarkBicycle as lagrange_runtime::model::Model>::parameter_names();
    let values = lagrange_runtime::model::Model::parameter_values(&bicycle);
    let set: Vec<String> = names
        .iter()
        .zip(&values)
        .filter(|(name, _)| **name != "v")
        .map(|(name, value)| format!("{name}={value:?}"))
        .collect();
    let out = std::env::temp_dir().join(format!("lagrange-study-bicycle-{}", std::process::id()));
    let args = lagrange_study::StudyArgs {
        model: "BenchmarkBicycle".to_string(),
        set,
        parameters: None,
        vary: vec!["v=3:7:9".to_string()],
        frequencies: None,
        shard: None,
        out: out.clone(),
    };
    let study = lagrange_study::run::<BenchmarkBicycle>(&args).unwrap();
    let found: Vec<(f64, bool)> = study.boundary.iter().map(|point| (point.first, point.stable_below)).collect();
    assert_eq!(found.len(), 2, "{found:?}");
    assert!((found[0].0 - 4.29238253634111).abs() < 1e-5 && !found[0].1, "weave: {found:?}");
    assert!((found[1].0 - 6.02426201538837).abs() < 1e-5 && found[1].1, "capsize: {found:?}");
    let _ = std::fs::remove_dir_all(&out);
}

/// The disc on its contact standing upright at rest, derived over its definitions and by
/// expansion: Kane's second-order form at the point is the closed form of both, the textbook's
/// upright disc pivoting on its contact point: heading `I_d = m r²/4`, lean
/// `I_d + m r² = 5 m r²/4` with the toppling stiffness `−m g r`, spin `I_a + m r² = 3 m r²/2`,
/// nothing coupled and no damping.
#[test]
fn the_second_order_form_over_the_definitions_is_the_closed_form() {
    let model = disc_on_its_contact(quote::quote! { operating_point { z = r } });
    let (m, r, g) = (1.3, 0.4, 9.81);
    let sample =
        Sample { parameters: &[m, r, g], solutions: &[], time: 0.0, coordinates: &[], rates: &[], inputs: &[] };
    let (heading, lean, spin) = (m * r * r / 4.0, 5.0 * m * r * r / 4.0, 1.5 * m * r * r);
    for equations in [derive_over_definitions(&model).unwrap(), derive_by_expansion(&model).unwrap()] {
        let shared = !equations.shared.is_empty();
        let form = lagrange_codegen::constrained_second_order(&model, &equations).unwrap().expect("a closed form");
        assert_eq!(form.speeds, [3, 4, 5], "shared: {shared}");
        let coordinate = |index: usize| form.coordinates.iter().position(|&c| c == index).expect("independent");
        for (row, &expected) in [heading, lean, spin].iter().enumerate() {
            for column in 0..3 {
                let mass = form.mass[row][column].evaluate_at(&sample);
                let want = if row == column { expected } else { 0.0 };
                assert!((mass - want).abs() < 1e-12, "shared: {shared}: M[{row}][{column}] = {mass}, not {want}");
                let damping = form.damping[row][column].evaluate_at(&sample);
                assert!(damping.abs() < 1e-12, "shared: {shared}: C[{row}][{column}] = {damping}");
            }
            for (index, stiffness) in form.stiffness[row].iter().enumerate() {
                let stiffness = stiffness.evaluate_at(&sample);
                let want = if row == 1 && index == coordinate(4) { -m * g * r } else { 0.0 };
                assert!(
                    (stiffness - want).abs() < 1e-12,
                    "shared: {shared}: K[{row}][{index}] = {stiffness}, not {want}"
                );
            }
        }
    }
}

/// The benchmark's matrices again, now from the closed form `cargo lagrange show` prints: the
/// workspace model read as text, derived over its definitions (the path it takes), and Kane's
/// form at its upright point evaluated at the benchmark's parameters, against the published
/// `M`, `C₁`, `K₀`, `K₂` (Table 2 of the paper) as `C = v C₁`, `K = g K₀ + v² K₂`.
#[test]
fn the_benchmark_bicycle_closed_form_has_the_published_matrices() {
    let source = include_str!("../../models/src/bicycle.rs");
    let model = lagrange_syntax::models_in_source(source)
        .unwrap()
        .into_iter()
        .flat_map(|found| found.models.unwrap())
        .find(|model| model.name == "BenchmarkBicycle")
        .expect("the benchmark bicycle");
    let equations = derive_equations(&model).unwrap();
    assert!(!equations.shared.is_empty(), "derived over its definitions");
    let form = lagrange_codegen::constrained_second_order(&model, &equations).unwrap().expect("a closed form");
    let (g, v) = (9.81, 3.7);
    let bicycle = benchmark(v);
    let names = <BenchmarkBicycle as lagrange_runtime::model::Model>::parameter_names();
    let values = lagrange_runtime::model::Model::parameter_values(&bicycle);
    let parameters: Vec<f64> = model
        .parameters
        .iter()
        .map(|declared| values[names.iter().position(|name| *name == declared.name).expect("named")])
        .collect();
    let sample =
        Sample { parameters: &parameters, solutions: &[], time: 0.0, coordinates: &[], rates: &[], inputs: &[] };
    let index = |name: &str| model.coordinates.iter().position(|c| c.name == name).unwrap();
    let speed = |name: &str| form.speeds.iter().position(|&s| s == index(name)).expect("an independent speed");
    let coordinate = |name: &str| form.coordinates.iter().position(|&c| c == index(name)).expect("independent");
    let (speeds, angles) = ([speed("phi"), speed("delta")], [coordinate("phi"), coordinate("delta")]);
    let mass = [[80.81722, 2.31941332208709], [2.31941332208709, 0.29784188199686]];
    let c1 = [[0.0, 33.86641391492494], [-0.85035641456978, 1.68540397397560]];
    let k0 = [[-80.95, -2.59951685249872], [-2.59951685249872, -0.80329488458618]];
    let k2 = [[0.0, 76.59734589573222], [0.0, 2.65431523794604]];
    let close = |actual: &Expr, expected: f64, what: &str| {
        let actual = actual.evaluate_at(&sample);
        assert!((actual - expected).abs() <= 1e-12 * expected.abs().max(1.0), "{what}: {actual} vs {expected}");
    };
    for i in 0..2 {
        for j in 0..2 {
            close(&form.mass[speeds[i]][speeds[j]], mass[i][j], &format!("M[{i}][{j}]"));
            close(&form.damping[speeds[i]][speeds[j]], v * c1[i][j], &format!("C[{i}][{j}]"));
            let stiffness = g * k0[i][j] + v * v * k2[i][j];
            close(&form.stiffness[speeds[i]][angles[j]], stiffness, &format!("K[{i}][{j}]"));
        }
    }
}
