//! Etkin's articulated gravity-oriented satellite (`EtkinSatellite` of `models/src/etkin.rs`),
//! derived from its energies in the orbiting frame, against `shared/reference/etkin-model.md`
//! (which restates the paper's garbled OCR and re-derives it): the Eq. 2.43 form and its
//! coefficients (§5), the factored characteristic equation (§7), the test vectors (§9), the
//! ellipticity response (§11) and the text anchors (§12).

use lagrange_codegen::{analyze, derive_equations, linearize, symbolically_equal, LinearAnalysis};
use lagrange_models::{EtkinSatellite, RigidPitchSatellite};
use lagrange_runtime::linear::state_space;
use lagrange_runtime::modal::eigenvalues;
use lagrange_runtime::nalgebra::{Complex, SMatrix, SVector};
use lagrange_runtime::response::harmonic_response_to_force;
use lagrange_runtime::traits::Linearized;
use lagrange_syntax::{models_in_source, Expr, Model, Symbol};

/// `EtkinSatellite` as `models/src/etkin.rs` declares it, read the way the generator reads it.
fn etkin_satellite() -> Model {
    models_in_source(include_str!("../../models/src/etkin.rs"))
        .unwrap()
        .into_iter()
        .flat_map(|found| found.models.unwrap_or_default())
        .find(|model| model.name == "EtkinSatellite")
        .unwrap()
}

fn analysed(model: &Model) -> LinearAnalysis {
    let equations = derive_equations(model).unwrap();
    let linear = linearize(model, &equations).unwrap();
    analyze(model, &equations, &linear).unwrap()
}

fn parameter(model: &Model, name: &str) -> Expr {
    Expr::Symbol(Symbol::Parameter(model.parameters.iter().position(|parameter| parameter.name == name).unwrap()))
}

fn coefficient(model: &Model, analysis: &LinearAnalysis, name: &str) -> Expr {
    analysis.coefficients[model.analysis.coefficients.iter().position(|coefficient| coefficient.name == name).unwrap()]
        .clone()
}

fn equal(left: &Expr, right: &Expr) -> bool {
    symbolically_equal(left, right).unwrap()
}

/// Reference §5, the coefficients over B_b, from the body and rod data.
fn reference_coefficients(model: &Model) -> [Expr; 6] {
    let p = |name| parameter(model, name);
    let two = || Expr::integer(2);
    let total_mass = p("m_b") + two() * p("m_rod");
    let arm = p("a") + p("ell");
    let i = (p("b_b") + two() * p("b_rod") + two() * p("m_rod") * arm.clone().powi(2)) / p("b_b");
    let i1 = (p("b_rod") + p("m_rod") * p("ell") * arm.clone()) / p("b_b");
    let i2 = (p("b_rod") + p("m_rod") * p("ell").powi(2) * (Expr::one() - p("m_rod") / total_mass.clone())) / p("b_b");
    let i3 = p("m_rod").powi(2) * p("ell").powi(2) / total_mass / p("b_b");
    // A − C_b with A = A_b + 2 A_rod + 2 m_rod (a + ell)² and A_rod = B_rod (slender rod).
    let i4 = (p("a_b") - p("c_b") + two() * p("b_rod") + two() * p("m_rod") * arm.powi(2)) / p("b_b");
    let r = p("c") / (p("n0") * p("b_b"));
    [i, i1, i2, i3, i4, r]
}

#[test]
fn coefficients_and_the_eq_2_43_form() {
    let model = etkin_satellite();
    let analysis = analysed(&model);
    let names = ["i", "i1", "i2", "i3", "i4", "r"];
    let expected = reference_coefficients(&model);
    for (name, reference) in names.iter().zip(&expected) {
        assert!(
            equal(&coefficient(&model, &analysis, name), reference),
            "{name} = {}",
            model.display(&coefficient(&model, &analysis, name))
        );
    }
    let [i, i1, i2, i3, i4, r] = names.map(|name| coefficient(&model, &analysis, name));
    let zero = Expr::zero;
    let three = || Expr::integer(3);
    // Reference §5: M, C, K of Eq. 2.43 (in θ, α, β, per radian of true anomaly, over n0² B_b).
    let mass = [[i.clone(), i1.clone(), i1.clone()], [i1.clone(), i2.clone(), i3.clone()], [i1.clone(), i3, i2]];
    let damping = [[zero(), zero(), zero()], [zero(), r.clone(), zero()], [zero(), zero(), r]];
    let stiffness = [
        [three() * i4, three() * i1.clone(), three() * i1.clone()],
        [three() * i1.clone(), three() * i1.clone(), zero()],
        [three() * i1.clone(), zero(), three() * i1.clone()],
    ];
    for row in 0..3 {
        for column in 0..3 {
            assert!(equal(&analysis.system.mass[row][column], &mass[row][column]), "M[{row}][{column}]");
            assert!(equal(&analysis.system.damping[row][column], &damping[row][column]), "C[{row}][{column}]");
            assert!(equal(&analysis.system.stiffness[row][column], &stiffness[row][column]), "K[{row}][{column}]");
        }
    }
    // The ellipticity forcing, 2 e sin ν (I, I1, I1) with angles positive about the orbit normal
    // (Etkin's nose-up angles give the opposite sign).
    let (cosine, sine) = analysis.forcing.clone().unwrap();
    for (row, expected) in [i.clone(), i1.clone(), i1].into_iter().enumerate() {
        assert!(cosine[row].is_zero(), "cos part {row}");
        assert!(equal(&sine[row], &(Expr::integer(2) * expected)), "sin part {row}: {}", model.display(&sine[row]));
    }
}

#[test]
fn the_characteristic_equation_factors_into_the_references_quadratic_and_quartic() {
    let model = etkin_satellite();
    let analysis = analysed(&model);
    let [i, i1, i2, i3, i4, r] = reference_coefficients(&model);
    let three = || Expr::integer(3);
    // Reference §7.
    let quadratic = [three() * i1.clone(), r.clone(), i2.clone() - i3.clone()];
    let twelve = Expr::integer(12);
    let quartic = [
        Expr::integer(9) * i1.clone() * (i4.clone() - Expr::integer(2) * i1.clone()),
        three() * i4.clone() * r.clone(),
        three() * i.clone() * i1.clone() + three() * i4.clone() * (i2.clone() + i3.clone())
            - twelve * i1.clone().powi(2),
        i.clone() * r,
        i * (i2 + i3) - Expr::integer(2) * i1.powi(2),
    ];
    let factors = &analysis.characteristic_factors;
    assert_eq!(factors.iter().map(Vec::len).collect::<Vec<_>>(), [3, 5], "exactly a quadratic and a quartic");
    // Each factor is the reference's up to a constant: f_j ref_k = f_k ref_j for all j, k.
    for (factor, reference) in [(&factors[0], &quadratic[..]), (&factors[1], &quartic[..])] {
        for j in 0..reference.len() {
            for k in j + 1..reference.len() {
                assert!(
                    equal(&(factor[j].clone() * reference[k].clone()), &(factor[k].clone() * reference[j].clone())),
                    "factor of degree {}: coefficients {j}, {k}",
                    reference.len() - 1
                );
            }
        }
    }
    insta::assert_snapshot!("etkin_satellite__analysis", lagrange_codegen::analysis_text(&model, &analysis));
}

/// Table I's satellite (reference §9): lengths in a, masses in m_b, n0 = 1.
fn table_satellite(b_over_a: f64, r: f64) -> EtkinSatellite {
    let m_rod = 0.005 * b_over_a;
    let ell = b_over_a;
    EtkinSatellite {
        m_b: 1.0,
        a_b: 0.6,
        b_b: 0.6,
        c_b: 0.6,
        m_rod,
        b_rod: m_rod * ell * ell / 3.0,
        a: 1.0,
        ell,
        c: r * 0.6,
        n0: 1.0,
        e: 0.0,
    }
}

/// Eq. 2.43 from the generated coefficients, with Table I's I2 (reference §10.1: m_rod/m_b in
/// place of m_rod/m).
fn table_convention(satellite: &EtkinSatellite) -> (SMatrix<f64, 3, 3>, SMatrix<f64, 3, 3>, SMatrix<f64, 3, 3>) {
    let [i, i1, _, i3, i4, r] = satellite.coefficients();
    let x = satellite.m_rod / satellite.m_b;
    let table_i2 =
        satellite.b_rod / satellite.b_b + satellite.m_rod * satellite.ell.powi(2) * (1.0 - x) / satellite.b_b;
    let mass = SMatrix::<f64, 3, 3>::new(i, i1, i1, i1, table_i2, i3, i1, i3, table_i2);
    let damping = SMatrix::<f64, 3, 3>::new(0.0, 0.0, 0.0, 0.0, r, 0.0, 0.0, 0.0, r);
    let stiffness = 3.0 * SMatrix::<f64, 3, 3>::new(i4, i1, i1, i1, i1, 0.0, i1, 0.0, i1);
    (mass, damping, stiffness)
}

fn roots(mass: &SMatrix<f64, 3, 3>, damping: &SMatrix<f64, 3, 3>, stiffness: &SMatrix<f64, 3, 3>) -> Vec<Complex<f64>> {
    let (a, _) = state_space::<3, 6, 0>(mass, damping, stiffness, &SMatrix::<f64, 3, 0>::zeros()).unwrap();
    eigenvalues(&a).unwrap()
}

fn assert_roots(actual: &[Complex<f64>], expected: &[Complex<f64>], tolerance: f64) {
    for root in expected {
        let distance = actual.iter().map(|candidate| (candidate - root).norm()).fold(f64::INFINITY, f64::min);
        assert!(distance <= tolerance, "{root} not among {actual:?}");
    }
}

#[test]
fn table_i_test_vectors() {
    // Reference §9, as I, I1, I2, I3, I4 (Table I's convention, whose I2 uses m_rod/m_b).
    for (b_over_a, expected, consistent_i2) in [
        (1.0, [1.072222, 0.019444, 0.011069, 0.000041, 0.072222], None),
        (5.0, [4.694444, 1.597222, 1.362847, 0.024802, 3.694444], Some(1.364087)),
    ] {
        let satellite = table_satellite(b_over_a, 0.4);
        let [i, i1, i2, i3, i4, r] = satellite.coefficients();
        for (index, (value, expected)) in [i, i1, i2, i3, i4].iter().zip(expected).enumerate() {
            // The consistent I2 differs from Table I's by O(X²): 4e-7 at b/a = 1, 1.2e-3 at 5.
            let expected = if index == 2 { consistent_i2.unwrap_or(expected) } else { expected };
            assert!((value - expected).abs() < 1e-6, "b/a = {b_over_a}, coefficient {index}: {value} vs {expected}");
        }
        assert!((r - 0.4).abs() < 1e-12);
    }
    // Roots at b/a = 5, r = 0.4 in Table I's convention: rebuild Eq. 2.43 with its I2.
    let satellite = table_satellite(5.0, 0.4);
    let [i, i1, _, i3, _, _] = satellite.coefficients();
    let (mass, damping, stiffness) = table_convention(&satellite);
    assert!((mass[(1, 1)] - 1.362847).abs() < 1e-6);
    let expected =
        [Complex::new(-0.149472, 1.886465), Complex::new(-0.326936, 1.703108), Complex::new(-0.337999, 1.256307)];
    assert_roots(&roots(&mass, &damping, &stiffness), &expected, 2e-6);
    // The generated (consistent) matrices are Eq. 2.43 with the consistent I2.
    let (generated_mass, generated_damping, generated_stiffness) = satellite.analysed_linear();
    let [_, _, i2, ..] = satellite.coefficients();
    let consistent_mass = SMatrix::<f64, 3, 3>::new(i, i1, i1, i1, i2, i3, i1, i3, i2);
    assert!((generated_mass - consistent_mass).amax() < 1e-12);
    assert!((generated_damping - damping).amax() < 1e-12);
    assert!((generated_stiffness - stiffness).amax() < 1e-12);
}

#[test]
fn factors_multiply_to_the_characteristic_polynomial_and_split_the_modes() {
    let satellite = table_satellite(5.0, 0.4);
    let (quadratic, quartic) = satellite.characteristic_factors();
    let polynomial = satellite.characteristic_polynomial();
    // det(Mλ² + Cλ + K): its λ⁶ coefficient is det M and its constant det K (an odd size shows a
    // sign slip that an even one hides).
    let (mass, _, stiffness) = satellite.analysed_linear();
    assert!(
        (polynomial[6] - mass.determinant()).abs() < 1e-12 * mass.determinant().abs(),
        "{} vs {}",
        polynomial[6],
        mass.determinant()
    );
    assert!((polynomial[0] - stiffness.determinant()).abs() < 1e-12 * stiffness.determinant().abs().max(1e-300));
    for power in 0..7 {
        let product: f64 =
            (0..=power).filter(|j| *j < 3 && power - j < 5).map(|j| quadratic[j] * quartic[power - j]).sum();
        assert!(
            (product - polynomial[power]).abs() <= 1e-12 * polynomial.iter().fold(0.0f64, |m, v| m.max(v.abs())),
            "λ^{power}"
        );
    }
    // The quadratic is the symmetric mode: (I2 − I3) λ² + r λ + 3 I1 (reference §7).
    let [_, i1, i2, i3, _, r] = satellite.coefficients();
    let scale = quadratic[2] / (i2 - i3);
    assert!((quadratic[1] / scale - r).abs() < 1e-12 && (quadratic[0] / scale - 3.0 * i1).abs() < 1e-12);
}

#[test]
fn text_anchors_at_b_over_a_5() {
    let satellite = table_satellite(5.0, 0.4);
    let (mass, damping, stiffness) = satellite.analysed_linear();
    let all = roots(&mass, &damping, &stiffness);
    let (quadratic, _) = satellite.characteristic_factors();
    // Symmetric roots solve the quadratic; the rest are antisymmetric.
    let is_symmetric = |root: &Complex<f64>| {
        (Complex::new(quadratic[0], 0.0) + root * quadratic[1] + root * root * quadratic[2]).norm()
            < 1e-9 * quadratic[2].abs().max(1.0)
    };
    let orbits_to_half = |root: &Complex<f64>| std::f64::consts::LN_2 / (2.0 * std::f64::consts::PI * -root.re);
    let antisymmetric_slowest = all.iter().filter(|root| !is_symmetric(root)).map(orbits_to_half).fold(0.0, f64::max);
    // The paper: "halves in 0.34 orbits". Consistent model, exact ln 2/(2π): 0.341.
    assert!((antisymmetric_slowest - 0.34).abs() < 0.005, "{antisymmetric_slowest}");
    // Reference §12's 0.3365 is Table I's convention (its I2 and 0.110/σ, §10).
    let (table_mass, table_damping, table_stiffness) = table_convention(&satellite);
    let table_roots = roots(&table_mass, &table_damping, &table_stiffness);
    let slowest_table = table_roots
        .iter()
        .filter(|root| (root.re + 0.149472).abs() > 1e-4)
        .map(|root| 0.110 / -root.re)
        .fold(0.0, f64::max);
    assert!((slowest_table - 0.3365).abs() < 5e-4, "{slowest_table}");
    // Symmetric period ≈ 0.53 orbits (reference: 0.528–0.539 for all r): period = 1/ω per radian.
    for r in [0.0, 0.2, 0.4, 1.0] {
        let satellite = table_satellite(5.0, r);
        let (quadratic, _) = satellite.characteristic_factors();
        let discriminant = quadratic[1] * quadratic[1] - 4.0 * quadratic[0] * quadratic[2];
        let frequency = (-discriminant).sqrt() / (2.0 * quadratic[2].abs());
        let period = 1.0 / frequency;
        assert!((0.527..0.540).contains(&period), "r = {r}: {period}");
    }
    // Reference §11: |θ0/e| = 4.212 (consistent model; the paper: 4.2) and |α0/e| = 3.3259 (its
    // nonlinear integration, which the linear consistent model matches to 4 digits).
    let (cosine, sine) = satellite.small_parameter_forcing();
    let amplitude = |s: &SVector<f64, 3>, c: &SVector<f64, 3>| -> SVector<Complex<f64>, 3> {
        SVector::from_fn(|row, _| Complex::new(c[row], -s[row]))
    };
    let response = harmonic_response_to_force(&mass, &damping, &stiffness, &amplitude(&sine, &cosine), 1.0).unwrap();
    assert!((response[0].norm() - 4.212).abs() < 1e-3, "{}", response[0].norm());
    assert!((response[1].norm() - 3.3259).abs() < 1e-3, "{}", response[1].norm());
    assert!((response[1] - response[2]).norm() < 1e-9, "α0 = β0 by symmetry");
}

#[test]
fn rigid_limit_is_the_classical_pitch_libration() {
    // Rods locked (c → ∞, α = β = 0): I θ'' + 3 I4 θ = 0, so ω² = 3 (A − C)/B per radian of
    // orbit, with A, B, C the whole satellite's roll, pitch, yaw inertias.
    let satellite = EtkinSatellite { a_b: 0.9, c_b: 0.5, ..table_satellite(3.0, 0.2) };
    let (mass, _, stiffness) = satellite.analysed_linear();
    let rod_arm = (satellite.a + satellite.ell).powi(2);
    let roll = satellite.a_b + 2.0 * satellite.b_rod + 2.0 * satellite.m_rod * rod_arm;
    let pitch = satellite.b_b + 2.0 * satellite.b_rod + 2.0 * satellite.m_rod * rod_arm;
    let yaw = satellite.c_b;
    let locked = stiffness[(0, 0)] / mass[(0, 0)];
    assert!((locked - 3.0 * (roll - yaw) / pitch).abs() < 1e-12, "{locked}");
    // The same from a single rigid body with those inertias, modelled alone (dimensional time).
    let n0 = 1.3;
    let rigid = RigidPitchSatellite { roll_inertia: roll, pitch_inertia: pitch, yaw_inertia: yaw, mass: 2.0, n0 };
    let a = rigid.state_matrix().unwrap();
    let frequencies: Vec<f64> = eigenvalues(&a).unwrap().iter().map(|root| root.im.abs()).collect();
    let expected = n0 * (3.0 * (roll - yaw) / pitch).sqrt();
    assert!(frequencies.iter().all(|frequency| (frequency - expected).abs() < 1e-12), "{frequencies:?} vs {expected}");
}

#[test]
fn eccentric_orbit_pitch_in_the_model_language() {
    // A rigid satellite pitching in an elliptic orbit, declared with `model!` syntax: to first
    // order in e and θ, θ'' + 3 (A − C)/B θ = 2 e sin ν (the classical result; reference §5's
    // forcing with g = I).
    let model = lagrange_syntax::parse_model(quote::quote! {
        pub struct EccentricPitch;
        coordinates { theta }
        parameters { roll, pitch, yaw, n0, e }
        independent { nu.dot() = n0 * (1 + 2 * e * cos(nu)) }
        small_parameter = e;
        let tidal = n0.powi(2) * (1 + 3 * e * cos(nu));
        kinetic = pitch / 2 * (nu.dot() + theta.dot()).powi(2);
        potential = 3 * tidal / 2 * (roll - yaw) * sin(theta).powi(2);
        nondimensional { time = nu, energy = n0.powi(2) * pitch }
    })
    .unwrap();
    let analysis = analysed(&model);
    let p = |name| parameter(&model, name);
    assert!(equal(&analysis.system.mass[0][0], &Expr::one()));
    assert!(analysis.system.damping[0][0].is_zero());
    assert!(equal(&analysis.system.stiffness[0][0], &(Expr::integer(3) * (p("roll") - p("yaw")) / p("pitch"))));
    let (cosine, sine) = analysis.forcing.unwrap();
    assert!(
        cosine[0].is_zero() && equal(&sine[0], &Expr::integer(2)),
        "{} {}",
        model.display(&cosine[0]),
        model.display(&sine[0])
    );
}
