//! Tests of the Etkin report. The oracle, [`Reference`], is checked against the numbers and
//! closed forms of `shared/reference/etkin-model.md` (cited by section, §) and against an
//! independent numerical linearisation of the energies of its §3–§4; the report's numbers are
//! checked against the statements of §9–§12. Every expected number comes from the reference
//! document, never from the report's own output.

use std::f64::consts::{LN_2, TAU};
use std::sync::OnceLock;

use crate::numerics::{analysed_time_eigenvalues, linearize_lagrangian};
use indicatif::ProgressBar;
use lagrange_runtime::modal::ModeKind;
use lagrange_runtime::model::Model;
use lagrange_runtime::nalgebra::{Complex, DMatrix, Matrix3, Vector3};
use lagrange_runtime::polynomial::{monic, polynomial_product, second_order_characteristic_polynomial};

use super::output::{report_json, Report};
use super::*;

use crate::tests::{assert_all_within, assert_each_within, assert_within};

/// Asserts that two complex numbers agree to `tolerance` in both parts.
fn assert_complex(actual: Complex<f64>, expected: Complex<f64>, tolerance: f64, what: &str) {
    let what = format!("{what} (real, imaginary)");
    assert_each_within(&[actual.re, actual.im], &[expected.re, expected.im], tolerance, &what);
}

fn reference(b_over_a: f64, r: f64) -> Reference {
    Reference { parameters: table_i(b_over_a, r) }
}

/// The coefficients of §9's closed forms for the Table I family: `X = 0.005 b/a`, `L = b/a`,
/// `I = 1 + (X/0.3)[(1+L)² + L²/3]`, `I1 = (X/0.6)(L + 4L²/3)`,
/// `I2 = (X/0.6) L² (4/3 − μ)` with `μ = X/(1+2X)` (consistent) or `μ = X` (Table I),
/// `I3 = (X/0.6) L² X/(1+2X)`, `I4 = I − 1`.
fn section9_coefficients(b_over_a: f64, table_i: bool) -> [f64; 5] {
    let (x, l) = (0.005 * b_over_a, b_over_a);
    let ratio = x / (1.0 + 2.0 * x);
    let i = 1.0 + (x / 0.3) * ((1.0 + l).powi(2) + l * l / 3.0);
    let i1 = (x / 0.6) * (l + 4.0 * l * l / 3.0);
    let i2 = (x / 0.6) * l * l * (4.0 / 3.0 - if table_i { x } else { ratio });
    let i3 = (x / 0.6) * l * l * ratio;
    [i, i1, i2, i3, i - 1.0]
}

// The coefficients, §9 and §10.1.

#[test]
fn coefficients_match_the_section9_test_vectors_in_both_conventions() {
    // §9, Table I convention, as I, I1, I2, I3, I4 (six decimals).
    let vectors = [
        (1.0, [1.072222, 0.019444, 0.011069, 0.000041, 0.072222]),
        (5.0, [4.694444, 1.597222, 1.362847, 0.024802, 3.694444]),
    ];
    for (b_over_a, expected) in vectors {
        let parameters = table_i(b_over_a, 0.4);
        let model = Reference { parameters };
        let paper = Convention::Paper.coefficients(model.coefficients(), &parameters);
        // I, I1, I2, I3, I4.
        assert_each_within(&paper[..5], &expected, 1e-6, &format!("b/a = {b_over_a}, Table I"));
        // r = c/(n0 B_b) is the grid's r.
        assert_within(paper[5], 0.4, 1e-15, "r");
        // The consistent convention differs in I2 only.
        let consistent = Convention::Consistent.coefficients(model.coefficients(), &parameters);
        for index in [0, 1, 3, 4, 5] {
            assert_eq!(consistent[index], paper[index]);
        }
    }
    // §9: "In the consistent model I2 = 1.364087" at b/a = 5; at b/a = 1 the consistent I2 is
    // §9's formula with m_alpha/m = X/(1+2X).
    let (at_5, at_1) = (reference(5.0, 0.0).coefficients()[2], reference(1.0, 0.0).coefficients()[2]);
    #[rustfmt::skip]
    let rows = [
        ("consistent I2 at b/a = 5", at_5, 1.364087, 1e-6),
        ("consistent I2 at b/a = 1", at_1, section9_coefficients(1.0, false)[2], 1e-12),
    ];
    assert_all_within(&rows);
}

#[test]
fn general_coefficients_reduce_to_the_section9_closed_forms_on_the_table_i_grid() {
    // §5's general definitions, divided by B_b, against §9's closed forms in X and L.
    for b_over_a in TABLE_I_B_OVER_A {
        let parameters = table_i(b_over_a, 0.0);
        let model = Reference { parameters };
        let consistent = model.coefficients();
        let paper = Convention::Paper.coefficients(consistent, &parameters);
        let (closed_consistent, closed_paper) =
            (section9_coefficients(b_over_a, false), section9_coefficients(b_over_a, true));
        let what = format!("b/a = {b_over_a}, consistent");
        assert_each_within(&consistent[..5], &closed_consistent, 1e-12, &what);
        let what = format!("b/a = {b_over_a}, Table I");
        assert_each_within(&paper[..5], &closed_paper, 1e-12, &what);
        // §9: B_alpha/B_b = X L²/1.8.
        let (x, l) = (0.005 * b_over_a, b_over_a);
        let ratio = parameters.b_rod / parameters.b_b;
        assert_within(ratio, x * l * l / 1.8, 1e-15, "B_alpha/B_b");
        // §10.1: the two I2 differ by (X/0.6) L² (X − X/(1+2X)), which grows like X².
        let difference = (x / 0.6) * l * l * (x - x / (1.0 + 2.0 * x));
        assert_within(consistent[2] - paper[2], difference, 1e-13, "I2 difference");
    }
}

// The linear equations, §3–§5.

/// `u(φ) = (cos φ, sin φ)` and its derivative direction `(−sin φ, cos φ)`.
fn unit(phi: f64) -> ([f64; 2], [f64; 2]) {
    ([phi.cos(), phi.sin()], [-phi.sin(), phi.cos()])
}

/// `L = T − V` of §3–§4 in the orbiting frame, for frame rate `nu_dot` and tidal factor
/// `tidal = μ/R³`.
fn lagrangian(p: &Satellite, q: [f64; 3], q_dot: [f64; 3], nu_dot: f64, tidal: f64) -> f64 {
    let [theta, alpha, beta] = q;
    let [theta_dot, alpha_dot, beta_dot] = q_dot;
    let (upper, lower) = (theta + alpha, theta + beta);
    let (upper_dot, lower_dot) = (theta_dot + alpha_dot, theta_dot + beta_dot);
    let (u_body, d_body) = unit(theta);
    let (u_upper, d_upper) = unit(upper);
    let (u_lower, d_lower) = unit(lower);
    let k = p.m_rod * p.ell / (p.m_b + 2.0 * p.m_rod);
    let combine = |terms: &[(f64, [f64; 2])]| {
        terms
            .iter()
            .fold([0.0, 0.0], |sum, (factor, vector)| [sum[0] + factor * vector[0], sum[1] + factor * vector[1]])
    };
    // §3: the mass-centre positions and their rates relative to the frame.
    let rho_b = combine(&[(-k, u_upper), (k, u_lower)]);
    let rho_b_dot = combine(&[(-k * upper_dot, d_upper), (k * lower_dot, d_lower)]);
    let rho_u = combine(&[(1.0, rho_b), (p.a, u_body), (p.ell, u_upper)]);
    let rho_u_dot = combine(&[(1.0, rho_b_dot), (p.a * theta_dot, d_body), (p.ell * upper_dot, d_upper)]);
    let rho_l = combine(&[(1.0, rho_b), (-p.a, u_body), (-p.ell, u_lower)]);
    let rho_l_dot = combine(&[(1.0, rho_b_dot), (-p.a * theta_dot, d_body), (-p.ell * lower_dot, d_lower)]);
    let bodies = [(p.m_b, rho_b, rho_b_dot), (p.m_rod, rho_u, rho_u_dot), (p.m_rod, rho_l, rho_l_dot)];
    let mut kinetic = 0.5 * p.b_b * (nu_dot + theta_dot).powi(2)
        + 0.5 * p.b_rod * (nu_dot + upper_dot).powi(2)
        + 0.5 * p.b_rod * (nu_dot + lower_dot).powi(2);
    let mut potential = p.b_rod * (1.0 - 3.0 * upper.cos().powi(2))
        + p.b_rod * (1.0 - 3.0 * lower.cos().powi(2))
        + 3.0 * (p.a_b - p.c_b) * theta.sin().powi(2);
    for (mass, rho, rho_dot) in bodies {
        // The inertial velocity (ẋ − ν̇y, ẏ + ν̇x).
        let velocity = [rho_dot[0] - nu_dot * rho[1], rho_dot[1] + nu_dot * rho[0]];
        kinetic += 0.5 * mass * (velocity[0] * velocity[0] + velocity[1] * velocity[1]);
        potential += mass * (rho[0] * rho[0] + rho[1] * rho[1] - 3.0 * rho[0] * rho[0]);
    }
    kinetic - 0.5 * tidal * potential
}

#[test]
fn reference_equations_agree_with_a_numerical_linearisation_of_the_energies() {
    // Linearise Lagrange's equations of the §3–§4 energies about q = 0 on the circular orbit
    // (ν̇ = n0, μ/R³ = n0²) by central differences: M = L_q̇q̇, C = L_q̇q − L_qq̇ + D_q̇q̇,
    // K = −L_qq. They must be §5's dimensional matrices. The ellipticity forcing is −ν̈ g with
    // g = ∂²T/∂q̇∂ν̇ (§5: g = (I, I1, I1)), and q = 0 is an equilibrium for any ν̇ and μ/R³.
    let table_point = table_i(5.0, 0.4);
    // A point away from Table I: A_b ≠ C_b, other mass ratios and a slow orbit.
    let general = parameter_sets()[3];
    for parameters in [table_point, general] {
        let n0 = parameters.n0;
        // x = (θ, α, β, ν) and their rates: ν is cyclic, so M's last column is g = ∂²L/∂q̇∂ν̇
        // (L is quadratic in the rates, so their differences are exact up to rounding).
        let linearized = |nu_dot: f64, tidal: f64| {
            let rate = 0.1 * n0;
            linearize_lagrangian(
                |q, v| lagrangian(&parameters, [q[0], q[1], q[2]], [v[0], v[1], v[2]], v[3], tidal),
                &[0.0; 4],
                &[0.0, 0.0, 0.0, nu_dot],
                &[2e-4, 2e-4, 2e-4, 1.0, rate, rate, rate, rate],
            )
            .expect("x = (q, q̇) and its steps")
        };
        let numeric = linearized(n0, n0 * n0);
        let (expected_mass, expected_damping, expected_stiffness) = Reference { parameters }.dimensional_matrices();
        let block = |matrix: &DMatrix<f64>| Matrix3::from_fn(|i, j| matrix[(i, j)]);
        let hinges = Matrix3::from_diagonal(&Vector3::new(0.0, parameters.c, parameters.c));
        for (name, numeric, expected) in [
            ("M", block(&numeric.mass), expected_mass),
            ("C", block(&numeric.damping) + hinges, expected_damping),
            ("K", block(&numeric.stiffness), expected_stiffness),
        ] {
            let scale = expected.amax();
            assert!(
                (numeric - expected).amax() <= 1e-6 * scale,
                "{name}: numerical linearisation {numeric}, reference {expected}"
            );
        }
        let g: Vec<f64> = (0..3).map(|i| numeric.mass[(i, 3)]).collect();
        let [i, i1, ..] = Reference { parameters }.dimensional_inertias();
        for (index, expected) in [i, i1, i1].into_iter().enumerate() {
            assert_within(g[index], expected, 1e-6 * i, &format!("g[{index}]"));
        }
        // The analysed forcing is −ν̈ g/(n0² B_b) per unit e with ν̈ = −2 n0² e sin ν.
        let (forcing_cos, forcing_sin) = Reference { parameters }.forcing();
        assert_eq!(forcing_cos, Vector3::zeros());
        let expected: Vec<f64> = g.iter().map(|g| 2.0 * g / parameters.b_b).collect();
        assert_each_within(forcing_sin.as_slice(), &expected, 1e-6 * forcing_sin.amax(), "f_sin");
        // q = 0 is an equilibrium whatever the frame rate and the tidal factor.
        for (nu_dot, tidal) in [(n0, n0 * n0), (1.3 * n0, 1.6 * n0 * n0)] {
            let residual = linearized(nu_dot, tidal).residual;
            for (index, slope) in residual[..3].iter().enumerate() {
                assert!(slope.abs() < 1e-9 * i * n0 * n0, "∂L/∂q[{index}] = {slope} at q = 0");
            }
        }
    }
}

#[test]
fn analysed_equations_are_the_dimensional_ones_in_true_anomaly() {
    // §5–§6: with d/dt = n0 d/dν, the roots in ν are the roots in t times 1/n0, and the
    // analysed matrices are §5's with r = c/(n0 B_b).
    let parameters = Satellite { n0: 2.3e-3, c: 4.0e-4, ..table_i(4.5, 0.0) };
    let model = Reference { parameters };
    let (mass, damping, stiffness) = model.analysed_matrices();
    let (form_mass, form_damping, form_stiffness) = section5_matrices(&model.coefficients());
    assert!((mass - form_mass).amax() < 1e-15 && (damping - form_damping).amax() < 1e-15);
    assert!((stiffness - form_stiffness).amax() < 1e-14);
    let r = 4.0e-4 / (2.3e-3 * parameters.b_b);
    assert_within(model.coefficients()[5], r, 1e-12, "r");
    let time_roots = analysed_time_eigenvalues(&model).expect("eigenvalues");
    let system = ConventionSystem::new(&model, Convention::Consistent).expect("system");
    let roots: Vec<Complex<f64>> =
        system.symmetric_roots().unwrap().into_iter().chain(system.antisymmetric_roots().unwrap()).collect();
    assert!(crate::numerics::root_distance(&time_roots, &roots) < 1e-10, "{time_roots:?} vs {roots:?}");
}

// The characteristic equation, §7.

#[test]
fn section7_factors_multiply_to_the_determinant() {
    for (b_over_a, r) in [(1.0, 0.0), (2.5, 0.15), (5.0, 0.4), (11.0, 1.0)] {
        let model = reference(b_over_a, r);
        let (quadratic, quartic) = model.section7_factors();
        let product = polynomial_product(&quadratic, &quartic);
        let determinant = model.characteristic_polynomial();
        let scale = determinant.iter().fold(0.0_f64, |largest, value| largest.max(value.abs()));
        let what = format!("λ^k at b/a = {b_over_a}, r = {r}");
        assert_each_within(&product, &determinant, 1e-12 * scale, &what);
        // And against the runtime's det M · det(λI − A).
        let (mass, damping, stiffness) = model.analysed_matrices();
        let runtime = second_order_characteristic_polynomial::<3, 6>(&mass, &damping, &stiffness).expect("polynomial");
        let ascending: Vec<f64> = runtime.into_iter().rev().collect();
        assert_each_within(&ascending, &determinant, 1e-9 * scale, "runtime λ^k");
        // §7: the quartic is (Iλ² + 3I4)((I2+I3)λ² + rλ + 3I1) − 2I1²(λ² + 3)².
        let [i, i1, i2, i3, i4, r] = model.coefficients();
        let mut expected = polynomial_product(&[3.0 * i4, 0.0, i], &[3.0 * i1, r, i2 + i3]);
        for (power, value) in polynomial_product(&[3.0, 0.0, 1.0], &[3.0, 0.0, 1.0]).iter().enumerate() {
            expected[power] -= 2.0 * i1 * i1 * value;
        }
        assert_each_within(&quartic, &expected, 1e-12 * scale, "quartic λ^k");
    }
}

#[test]
fn symmetry_split_gives_the_section7_factors_in_both_conventions() {
    for (b_over_a, r) in [(1.0, 0.05), (5.0, 0.4), (8.0, 0.8)] {
        let parameters = table_i(b_over_a, r);
        let model = Reference { parameters };
        let (mass, damping, stiffness) = model.analysed_matrices();
        let (quadratic, quartic) = symmetry_factors(&mass, &damping, &stiffness).expect("split");
        let (expected_quadratic, expected_quartic) = model.section7_factors();
        assert_each_within(&quadratic, &expected_quadratic, 1e-14, "quadratic");
        assert_each_within(&quartic, &expected_quartic, 1e-12, "quartic");
        // The paper's convention: the split of §5's matrices with the Table I I2 is §7 with it.
        let system = ConventionSystem::new(&model, Convention::Paper).expect("system");
        let [i, i1, i2, i3, i4, r] = system.coefficients;
        assert_within(i2, section9_coefficients(b_over_a, true)[2], 1e-12, "Table I I2");
        let expected_quartic = [
            9.0 * i1 * (i4 - 2.0 * i1),
            3.0 * i4 * r,
            3.0 * i * i1 + 3.0 * i4 * (i2 + i3) - 12.0 * i1 * i1,
            i * r,
            i * (i2 + i3) - 2.0 * i1 * i1,
        ];
        let (quadratic, quartic) = system.factors;
        assert_eq!(quadratic, [3.0 * i1, r, i2 - i3]);
        assert_each_within(&quartic, &expected_quartic, 1e-12, "paper quartic");
    }
    // A system that is not symmetric under α ↔ β has no such split.
    let mut mass = Matrix3::identity();
    mass[(1, 1)] = 2.0;
    assert!(symmetry_factors(&mass, &Matrix3::zeros(), &Matrix3::identity()).is_err());
}

#[test]
fn modes_split_by_symmetry_have_the_mode_shapes_of_section7() {
    // §7: the quadratic's roots have θ = 0, β = −α; the quartic's have α = β and
    // θ0/α0 = −2 I1 (λ² + 3)/(I λ² + 3 I4).
    let model = reference(5.0, 0.4);
    let (mass, damping, stiffness) = model.analysed_matrices();
    let [i, i1, _, _, i4, _] = model.coefficients();
    let system = ConventionSystem::new(&model, Convention::Consistent).expect("system");
    let complex = |matrix: &Matrix3<f64>| matrix.map(|value| Complex::new(value, 0.0));
    let pencil =
        |lambda: Complex<f64>| complex(&mass) * lambda * lambda + complex(&damping) * lambda + complex(&stiffness);
    for lambda in system.symmetric_roots().expect("roots") {
        let shape = Vector3::new(Complex::new(0.0, 0.0), Complex::new(1.0, 0.0), Complex::new(-1.0, 0.0));
        assert!((pencil(lambda) * shape).norm() < 1e-12, "symmetric shape at {lambda}");
    }
    for lambda in system.antisymmetric_roots().expect("roots") {
        let theta = -2.0 * i1 * (lambda * lambda + 3.0) / (i * lambda * lambda + 3.0 * i4);
        let shape = Vector3::new(theta, Complex::new(1.0, 0.0), Complex::new(1.0, 0.0));
        assert!((pencil(lambda) * shape).norm() < 1e-10, "antisymmetric shape at {lambda}");
    }
}

#[test]
fn undamped_system_is_neutrally_stable_exactly_when_i4_exceeds_twice_i1() {
    // §7: T0 = 9 I1 (I4 − 2 I1) > 0 is the stability condition of the undamped system; with
    // A_b = C_b (Table I) it holds, and every root at r = 0 is on the imaginary axis, so each
    // mode is undamped with infinite time to half amplitude and ζ = 0.
    for b_over_a in TABLE_I_B_OVER_A {
        let [i, i1, _, _, i4, _] = reference(b_over_a, 0.0).coefficients();
        assert!(i4 > 2.0 * i1, "I4 > 2 I1 at b/a = {b_over_a}");
        assert!(i > 0.0);
        let modes = table_i_system::<Reference>(b_over_a, 0.0, Convention::Consistent).unwrap().modes().unwrap();
        assert_eq!(modes.len(), 3);
        for mode in modes {
            assert_eq!(mode.kind, ModeKind::Oscillatory);
            assert_eq!(mode.orbits_to_half, Some(f64::INFINITY));
            assert_eq!(mode.damping_ratio, Some(0.0));
            assert!(mode.damping_ratio.unwrap().is_sign_positive());
        }
    }
    // A body with a strong negative gravity-gradient stiffness of its own (C_b ≫ A_b) breaks the
    // condition: a real root is positive, and that mode has no time to half amplitude.
    let parameters = Satellite { c_b: 5.0, ..table_i(2.0, 0.0) };
    let model = Reference { parameters };
    let [_, i1, _, _, i4, _] = model.coefficients();
    assert!(i4 < 2.0 * i1);
    let modes = ConventionSystem::new(&model, Convention::Consistent).unwrap().modes().unwrap();
    let growing: Vec<&ModalQuantities> = modes.iter().filter(|mode| mode.sigma < 0.0).collect();
    assert!(!growing.is_empty(), "{modes:?}");
    assert!(growing.iter().all(|mode| mode.orbits_to_half.is_none()));
}

#[test]
fn symmetric_mode_damping_ratio_is_the_closed_form_of_section13() {
    // §13.3: ζ_S = r/(2√(3 I1 (I2 − I3))), which confirms r = c/(n0 B_b).
    for convention in Convention::ALL {
        let system = table_i_system::<Reference>(5.0, 0.4, convention).expect("system");
        let [_, i1, i2, i3, _, r] = system.coefficients;
        let mode = least_damped(&system.modes().unwrap(), Family::Symmetric).expect("symmetric mode");
        let expected = r / (2.0 * (3.0 * i1 * (i2 - i3)).sqrt());
        assert_within(mode.damping_ratio.unwrap(), expected, 1e-12, "ζ_S");
    }
}

// The roots and modal quantities, §8–§9.

#[test]
fn roots_at_b_over_a_5_and_r_0_4_match_section9() {
    // §9 (Table I convention): symmetric −0.149472 ± 1.886465i; antisymmetric
    // −0.326936 ± 1.703108i and −0.337999 ± 1.256307i.
    let system = table_i_system::<Reference>(5.0, 0.4, Convention::Paper).expect("system");
    let symmetric = system.symmetric_roots().expect("roots");
    let antisymmetric = system.antisymmetric_roots().expect("roots");
    assert_eq!(antisymmetric.len(), 4);
    let mut upper: Vec<Complex<f64>> = antisymmetric.into_iter().filter(|root| root.im > 0.0).collect();
    upper.sort_by(|a, b| b.im.total_cmp(&a.im));
    assert_eq!(upper.len(), 2);
    #[rustfmt::skip]
    let rows = [
        ("symmetric root", symmetric[0], Complex::new(-0.149472, -1.886465)),
        ("symmetric root", symmetric[1], Complex::new(-0.149472, 1.886465)),
        ("antisymmetric root", upper[0], Complex::new(-0.326936, 1.703108)),
        ("antisymmetric root", upper[1], Complex::new(-0.337999, 1.256307)),
    ];
    for (what, root, expected) in rows {
        assert_complex(root, expected, 1e-6, what);
    }
}

#[test]
fn modal_quantities_follow_section8() {
    // §8: T = 1/ω, ζ = σ/|λ|, t½ = ln2/(2πσ) (exact) or 0.110/σ (Table I); 0.110318/σ is the
    // exact constant, and the paper's is 0.288 % below it (§10.2).
    let root = Complex::new(-0.326936, 1.703108);
    let mode = |family, root, kind, convention| ModalQuantities::new(family, root, kind, convention);
    let (oscillatory, real) = (ModeKind::Oscillatory, ModeKind::Real);
    let consistent = mode(Family::Antisymmetric, root, oscillatory, Convention::Consistent);
    let paper = mode(Family::Antisymmetric, root.conj(), oscillatory, Convention::Paper);
    assert_eq!(paper.root, root);
    let exact = Convention::Consistent.half_amplitude_constant();
    #[rustfmt::skip]
    let rows = [
        ("period", consistent.period_orbits.unwrap(), 1.0 / 1.703108, 1e-15),
        ("ζ", consistent.damping_ratio.unwrap(), 0.326936 / root.norm(), 1e-15),
        ("exact t½", consistent.orbits_to_half.unwrap(), LN_2 / (TAU * 0.326936), 1e-15),
        ("Table I t½", paper.orbits_to_half.unwrap(), 0.110 / 0.326936, 1e-15),
        ("ln2/2π", exact, 0.110318, 5e-7),
        ("0.288 %", 1.0 - 0.110 / exact, 0.00288, 5e-6),
    ];
    assert_all_within(&rows);
    // Real roots have neither period nor damping ratio; σ = 0 is undamped; σ < 0 grows.
    let real = mode(Family::Symmetric, Complex::new(-0.5, 0.0), real, Convention::Paper);
    assert_eq!((real.period_orbits, real.damping_ratio), (None, None));
    assert_within(real.orbits_to_half.unwrap(), 0.22, 1e-15, "real-root t½");
    let undamped = mode(Family::Symmetric, Complex::new(0.0, 2.0), oscillatory, Convention::Paper);
    assert_eq!((undamped.orbits_to_half, undamped.damping_ratio), (Some(f64::INFINITY), Some(0.0)));
    let growing = mode(Family::Symmetric, Complex::new(0.1, 2.0), oscillatory, Convention::Paper);
    assert_eq!(growing.orbits_to_half, None);
}

// The shared runs of the report, one per convention.

struct Run {
    table: Vec<PointAnalysis>,
    sweeps: Vec<DampingSweep>,
    response: ResponseSweep,
    resonances: Resonances,
    anchors: Anchors,
}

fn run(convention: Convention) -> &'static Run {
    static RUNS: [OnceLock<Run>; 2] = [OnceLock::new(), OnceLock::new()];
    let index = Convention::ALL.iter().position(|&c| c == convention).expect("a convention");
    RUNS[index].get_or_init(|| {
        let progress = ProgressBar::hidden();
        let table = run_table::<Reference>(convention, &progress).expect("table");
        let sweeps = run_damping_sweeps::<Reference>(convention, &progress).expect("damping sweeps");
        let response = run_response_sweep::<Reference>(convention, &progress).expect("response sweep");
        let resonances = find_resonances::<Reference>(convention, &response).expect("resonances");
        let anchors = anchors::<Reference>(convention).expect("anchors");
        Run { table, sweeps, response, resonances, anchors }
    })
}

fn report(convention: Convention) -> Report<'static> {
    let run = run(convention);
    let model = reference(1.0, 0.0);
    Report {
        source: "Reference: hand implementation of shared/reference/etkin-model.md §5–§11",
        convention,
        coefficients: analysis(&model).coefficients,
        characteristic_polynomial: analysis(&model).characteristic_polynomial,
        table: &run.table,
        sweeps: &run.sweeps,
        response: &run.response,
        resonances: &run.resonances,
        anchors: &run.anchors,
    }
}

// The statements of the text, §12.

#[test]
fn anchors_match_section12() {
    // "the least-damped antisymmetric mode halves in 0.3365 orbits" (paper 0.34), and "the model
    // gives 0.127" after one orbit (paper ≈ 1/8); "the period is 0.528–0.539 orbits for all r"
    // (paper ≈ 0.53); "the symmetric mode decays faster … for r > 0.565" (paper 0.57).
    let paper = &run(Convention::Paper).anchors;
    #[rustfmt::skip]
    let rows = [
        ("orbits to half amplitude", paper.least_damped_orbits_to_half, 0.3365, 5e-5),
        ("amplitude after one orbit", paper.amplitude_after_one_orbit, 0.127, 5e-4),
        ("shortest symmetric period", paper.symmetric_period_range.0, 0.528, 5e-4),
    ];
    assert_all_within(&rows);
    for convention in Convention::ALL {
        let anchors = &run(convention).anchors;
        let (low, high) = anchors.symmetric_period_range;
        assert!(low >= 0.528 - 5e-4 && high <= 0.539 + 5e-4 && high > low, "{convention:?}: {low}–{high}");
        let crossing = anchors.symmetric_faster_above_r.expect("a crossing");
        assert_all_within(&[("longest symmetric period", high, 0.539, 5e-4), ("crossing r", crossing, 0.565, 5e-4)]);
    }
}

// The steady response, §11.

#[test]
fn response_matches_the_closed_forms_of_section11() {
    // (−M + iC + K) q0 = −2e g in Etkin's signs; ours are the negatives.
    for (b_over_a, r) in [(1.5, 0.05), (2.3, 0.4), (5.0, 0.4), (8.0, 1.0)] {
        for convention in Convention::ALL {
            let system = table_i_system::<Reference>(b_over_a, r, convention).expect("system");
            let response = system.response().expect("response").expect("not at a resonance");
            let (theta, alpha) = Reference::etkin_amplitudes_for(&system.coefficients);
            assert_complex(response.theta, -theta, 1e-12 * theta.norm(), "θ0/e");
            assert_complex(response.alpha, -alpha, 1e-12 * theta.norm(), "α0/e");
            assert_complex(response.beta, response.alpha, 1e-12 * theta.norm(), "β0/e");
        }
    }
    // b/a = 5, r = 0.4: |θ0/e| = 4.210 (Table I) or 4.212 (consistent), |α0/e| = 3.32; and the
    // nonlinear integration's 4.2115 and 3.3259 agree with the consistent model to 4 digits.
    let (paper, consistent) = (run(Convention::Paper).anchors, run(Convention::Consistent).anchors);
    #[rustfmt::skip]
    let rows = [
        ("|θ0/e|, Table I convention", paper.abs_theta0_over_e, 4.210, 5e-4),
        ("|θ0/e|, consistent", consistent.abs_theta0_over_e, 4.212, 5e-4),
        ("|θ0/e| against the nonlinear integration", consistent.abs_theta0_over_e, 4.2115, 5e-4),
        ("|α0/e| against the nonlinear integration", consistent.abs_alpha0_over_e, 3.3259, 5e-4),
        ("|α0/e|, Table I convention", paper.abs_alpha0_over_e, 3.32, 1e-2),
        ("|α0/e|, consistent", consistent.abs_alpha0_over_e, 3.32, 1e-2),
    ];
    assert_all_within(&rows);
}

#[test]
fn resonances_match_section11() {
    for convention in Convention::ALL {
        let resonances = &run(convention).resonances;
        // "3 I4 = I, at b/a = 2.328" (I2 does not enter).
        assert_eq!(resonances.locked.len(), 1, "{:?}", resonances.locked);
        assert_within(resonances.locked[0], 2.328, 5e-4, "locked resonance");
        // "The quartic has a root at λ² = −1 with r = 0 when b/a = 4.195".
        assert_eq!(resonances.free_hinge.len(), 1, "{:?}", resonances.free_hinge);
        let tolerance = if convention == Convention::Paper { 5e-4 } else { 5e-3 };
        assert_within(resonances.free_hinge[0], 4.195, tolerance, "free-hinge resonance");
        for peaks in &resonances.peaks {
            let nearest = |target: f64| {
                peaks
                    .theta
                    .iter()
                    .map(|peak| peak.b_over_a)
                    .min_by(|a, b| (a - target).abs().total_cmp(&(b - target).abs()))
            };
            // "The |θ0/e| peak is at b/a ≈ 4.18–4.20 for r ≤ 0.2" (two decimals).
            if peaks.r > 0.0 && peaks.r <= 0.2 {
                let peak = nearest(4.2).expect("a peak");
                assert!((4.175..=4.205).contains(&peak), "r = {}: peak at {peak}", peaks.r);
            }
            // "at b/a ≈ 2.29–2.33 for r ≥ 0.4 (2.300 at r = 0.4 …)" (two decimals).
            if peaks.r >= 0.4 {
                let peak = nearest(2.3).expect("a peak");
                assert!((2.285..=2.335).contains(&peak), "r = {}: peak at {peak}", peaks.r);
            }
            if peaks.r == 0.4 {
                assert_within(nearest(2.3).unwrap(), 2.300, 5e-4, "peak at r = 0.4");
            }
        }
    }
    // "… 2.328 as r → ∞": the peak of |θ0/e| near 2.3 at a very large r, on a fine grid.
    let peak = (0..=300)
        .map(|step| 2.2 + step as f64 * 1e-3)
        .map(|b_over_a| {
            let response =
                table_i_system::<Reference>(b_over_a, 1000.0, Convention::Paper).unwrap().response().unwrap().unwrap();
            (b_over_a, response.theta.norm())
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .expect("a maximum");
    assert_within(peak.0, 2.328, 1.5e-3, "peak as r → ∞");
}

// The report machinery.

#[test]
fn every_grid_point_is_consistent() {
    for convention in Convention::ALL {
        let run = run(convention);
        assert_eq!(run.table.len(), TABLE_I_B_OVER_A.len() * TABLE_I_R.len());
        for point in &run.table {
            assert!(
                point.consistency.consistent,
                "{convention:?} b/a = {}, r = {}: {:?}",
                point.b_over_a, point.r, point.consistency
            );
            assert_eq!(point.symmetric_roots.len(), 2);
            assert_eq!(point.antisymmetric_roots.len(), 4);
            // One mode per pair or real root: 2 roots per oscillatory mode, 1 per real one.
            let oscillatory = |mode: &ModalQuantities| mode.kind == ModeKind::Oscillatory;
            let roots: usize = point.modes.iter().map(|mode| 1 + usize::from(oscillatory(mode))).sum();
            assert_eq!(roots, 6);
        }
        let consistency = run.table[0].consistency;
        let only_consistent = [
            consistency.distances[3], // model_factors_vs_symmetry_split
            consistency.distances[5], // linearized_vs_analysed
        ];
        assert_eq!(only_consistent.iter().all(Option::is_some), convention == Convention::Consistent);
    }
}

#[test]
fn modes_csv_has_the_required_format() {
    let csv = modes_csv(&run(Convention::Paper).table);
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("b_over_a,r,family,kind,orbits_to_half,period_orbits,damping_ratio"));
    let rows: Vec<Vec<&str>> = lines.map(|line| line.split(',').collect()).collect();
    let modes: usize = run(Convention::Paper).table.iter().map(|point| point.modes.len()).sum();
    assert_eq!(rows.len(), modes);
    for row in &rows {
        assert_eq!(row.len(), 7, "{row:?}");
        assert!(["symmetric", "antisymmetric"].contains(&row[2]), "{row:?}");
        match row[3] {
            // A real root has only the time to half amplitude.
            "real" => assert!(row[5].is_empty() && row[6].is_empty() && !row[4].is_empty(), "{row:?}"),
            "oscillatory" => assert!(!row[4].is_empty() && !row[5].is_empty() && !row[6].is_empty(), "{row:?}"),
            other => panic!("unknown kind `{other}`"),
        }
        for field in [row[0], row[1]].into_iter().chain(row[4..].iter().copied().filter(|field| !field.is_empty())) {
            assert!(field == "inf" || field.parse::<f64>().is_ok_and(f64::is_finite), "{row:?}");
        }
    }
    // At r = 0 every mode is undamped: `inf` orbits to half amplitude, ζ = 0.
    let undamped: Vec<&Vec<&str>> = rows.iter().filter(|row| row[1] == "0").collect();
    assert_eq!(undamped.len(), 3 * TABLE_I_B_OVER_A.len());
    assert!(undamped.iter().all(|row| row[4] == "inf" && row[6] == "0"), "{undamped:?}");
    // b/a = 5, r = 0.4: the least-damped antisymmetric mode, 0.110/0.326936 orbits (§9, §12).
    let least_damped = rows
        .iter()
        .filter(|row| row[0] == "5" && row[1] == "0.4" && row[2] == "antisymmetric")
        .map(|row| row[4].parse::<f64>().expect("a number"))
        .fold(0.0_f64, f64::max);
    let what = "least-damped orbits to half at b/a = 5, r = 0.4";
    assert_within(least_damped, 0.110 / 0.326936, 1e-6, what);
    // The grid covers Table I.
    for b_over_a in TABLE_I_B_OVER_A {
        assert!(rows.iter().any(|row| row[0].parse::<f64>() == Ok(b_over_a)));
    }
}

#[test]
fn report_json_has_the_required_fields() {
    for convention in Convention::ALL {
        let text = report_json(&report(convention)).expect("json");
        let json: serde_json::Value = serde_json::from_str(&text).expect("valid JSON");
        assert_eq!(json["report"], "etkin");
        assert_eq!(json["convention"]["name"], convention.name());
        assert!(json["convention"]["half_amplitude_constant"].is_f64());
        let points = json["points"].as_array().expect("points");
        assert_eq!(points.len(), 108);
        let length = |value: &serde_json::Value| value.as_array().map(Vec::len);
        for point in points {
            for name in ["i", "i1", "i2", "i3", "i4", "r"] {
                assert!(point["coefficients"][name].is_f64(), "coefficient {name}");
            }
            for (family, factor, roots) in [("symmetric", 3, 2), ("antisymmetric", 5, 4)] {
                assert_eq!(length(&point["factors"][family]), Some(factor));
                assert_eq!(length(&point["roots"][family]), Some(roots));
            }
            assert!(length(&point["modes"]).is_some_and(|modes| modes > 0));
            assert!(point["response"]["abs_theta0_over_e"].is_f64());
            assert_eq!(point["consistency"]["consistent"], true);
            assert!(point["parameters"]["m_rod"].is_f64());
        }
        // b/a = 5, r = 0.4 (index 8 · 9 + 5): its coefficients and the response.
        let anchor = &points[8 * 9 + 5];
        assert_eq!((anchor["b_over_a"].as_f64(), anchor["r"].as_f64()), (Some(5.0), Some(0.4)));
        let theta = if convention == Convention::Paper { 4.210 } else { 4.212 };
        let number = |value: &serde_json::Value| value.as_f64().unwrap();
        #[rustfmt::skip]
        let rows = [
            ("I", number(&anchor["coefficients"]["i"]), 4.694444, 1e-6),
            ("|θ0/e|", number(&anchor["response"]["abs_theta0_over_e"]), theta, 5e-4),
            ("locked", number(&json["resonances"]["locked"][0]), 2.328, 5e-4),
        ];
        assert_all_within(&rows);
        // Undamped modes are written as "inf".
        assert_eq!(points[0]["modes"][0]["orbits_to_half"], "inf");
        assert_eq!(length(&json["response_sweep"]["b_over_a"]), Some(1001));
        assert_eq!(length(&json["response_sweep"]["curves"]), Some(9));
        assert_eq!(length(&json["damping_sweeps"]), Some(SWEEP_B_OVER_A.len()));
        assert!(json["resonances"]["free_hinge_r0"][0].is_f64());
        assert_eq!(length(&json["resonances"]["peaks"]), Some(9));
        assert!(json["anchors"]["least_damped_antisymmetric_orbits_to_half"].is_f64());
        assert_eq!(json["coefficients"]["names"][2], "i2");
        assert!(json["coefficients"]["expressions"]["i2"].is_string());
        assert_eq!(json["consistency"]["consistent"], true);
    }
}

#[test]
fn text_report_has_the_table_and_the_anchors() {
    let text = output::text_report(&report(Convention::Paper));
    assert!(text.contains("Modes (cf. Table I)"));
    assert!(text.contains("symmetric") && text.contains("antisymmetric"));
    assert!(text.contains("halves in 0.3365 orbits"), "{text}");
    assert!(text.contains("|θ0/e| = 4.210"));
    assert!(text.contains("b/a = 4.1951") && text.contains("b/a = 2.3283"), "{text}");
    // One table line per grid point.
    let lines = text.lines().filter(|line| line.contains(" │ ") && !line.contains("b/a")).count();
    assert_eq!(lines, 108 + 1);
}

#[test]
fn plots_are_svg_with_text() {
    let run = run(Convention::Consistent);
    let directory = std::env::temp_dir().join(format!("lagrange-reports-etkin-test-{}", std::process::id()));
    std::fs::create_dir_all(&directory).expect("temporary directory");
    let mut texts = Vec::new();
    let consistent = Convention::Consistent;
    for (index, path) in ["half", "period", "theta", "alpha"].iter().enumerate() {
        let path = directory.join(format!("{path}.svg"));
        match index {
            0 => plot_damping(&run.sweeps, ModePlot::OrbitsToHalf, consistent, &path),
            1 => plot_damping(&run.sweeps, ModePlot::Period, consistent, &path),
            2 => plot_response(&run.response, &run.resonances, ResponsePlot::Theta, consistent, &path),
            _ => plot_response(&run.response, &run.resonances, ResponsePlot::Alpha, consistent, &path),
        }
        .expect("plot");
        texts.push(std::fs::read_to_string(&path).expect("read the plot"));
    }
    std::fs::remove_dir_all(&directory).expect("remove the temporary directory");
    for svg in &texts {
        assert!(svg.starts_with("<svg") && svg.contains("<text"), "not an SVG with text");
        assert!(svg.contains("consistent convention"));
    }
    assert!(texts[0].contains("Orbits to half amplitude") && texts[0].contains("b/a = 5, symmetric mode"));
    assert!(texts[1].contains("Period of the least-damped antisymmetric mode"));
    assert!(
        texts[2].contains("|θ0/e|") && texts[2].contains("r = 0.4") && texts[2].contains("resonance, hinges locked")
    );
    assert!(texts[3].contains("|α0/e|"));
}

#[test]
fn conventions_have_names_and_constants() {
    // The names on the command line (clap's) are the names in the files.
    let named = |name| <Convention as clap::ValueEnum>::from_str(name, false).ok();
    assert_eq!(named("consistent"), Some(Convention::Consistent));
    assert_eq!(named("paper"), Some(Convention::Paper));
    assert_eq!(named("both"), None);
    for convention in Convention::ALL {
        assert_eq!(named(convention.name()), Some(convention));
    }
    assert_eq!(Convention::Paper.half_amplitude_constant(), 0.110);
    assert_eq!(Convention::Consistent.half_amplitude_constant(), LN_2 / TAU);
    // The Table I recipe of §9.
    let parameters = table_i(5.0, 0.4);
    assert_eq!((parameters.a, parameters.m_b, parameters.ell, parameters.b_b), (1.0, 1.0, 5.0, 0.6));
    assert_within(parameters.m_rod, 0.025, 1e-15, "m_rod");
    assert_within(parameters.b_rod, 0.025 * 25.0 / 3.0, 1e-15, "b_rod");
    assert_within(parameters.c, 0.4 * 0.6, 1e-15, "c");
    assert_eq!(parameters.a_b, parameters.c_b);
}

// The generated code against the oracle, through the same trait (`Model`), at
// Table I points and at points away from them.

/// The parameter sets compared: Table I points, and two far from them (A_b ≠ C_b, other mass
/// ratios, slow orbits).
fn parameter_sets() -> Vec<Satellite> {
    let general = Satellite {
        m_b: 3.0,
        a_b: 2.1,
        b_b: 1.7,
        c_b: 1.2,
        m_rod: 0.4,
        b_rod: 0.9,
        a: 0.8,
        ell: 2.5,
        c: 0.03,
        n0: 1.1e-3,
        e: 0.0,
    };
    vec![
        table_i(1.0, 0.0),
        table_i(5.0, 0.4),
        table_i(11.0, 1.0),
        general,
        Satellite { c_b: 0.3, n0: 7.0, c: 2.0, ..general },
    ]
}

fn assert_scaled(actual: f64, expected: f64, tolerance: f64, scale: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= tolerance * scale.max(f64::MIN_POSITIVE),
        "{what}: generated {actual}, reference {expected}"
    );
}

#[test]
fn generated_model_matches_the_reference() {
    /// The eigenvalues of a model's own linearisation, per radian of ν.
    fn roots<M: Model>(model: &M) -> Vec<Complex<f64>> {
        analysed_time_eigenvalues(model).expect("eigenvalues")
    }
    let largest = |values: &[f64]| values.iter().fold(0.0_f64, |largest, v| largest.max(v.abs()));
    for generated in parameter_sets() {
        let reference = Reference { parameters: generated };
        // The coefficients, by name.
        let expected = reference.coefficients();
        let coefficients = analysis(&generated).coefficients;
        let names: Vec<&str> = coefficients.iter().map(|c| c.name).collect();
        assert_eq!(names, ["i", "i1", "i2", "i3", "i4", "r"]);
        for (coefficient, wanted) in coefficients.iter().zip(expected) {
            assert_scaled(coefficient.value, wanted, 1e-12, wanted.abs(), coefficient.name);
        }
        // The analysed matrices and the forcing.
        let (mass, damping, stiffness) = analysed_matrices(&generated).expect("analysed");
        let (expected_mass, expected_damping, expected_stiffness) = reference.analysed_matrices();
        let matrix_scale = expected_mass.amax().max(expected_stiffness.amax());
        for (name, value, wanted) in
            [("M", mass, expected_mass), ("C", damping, expected_damping), ("K", stiffness, expected_stiffness)]
        {
            assert!((value - wanted).amax() <= 1e-12 * matrix_scale, "{name}: {value} vs {wanted}");
        }
        // Both through `Model`: the generated code's trait methods and the oracle's.
        let (cosine, sine) = forcing(&generated).unwrap();
        let (expected_cosine, expected_sine) = forcing(&reference).unwrap();
        let forcing_scale = 1e-12 * expected_sine.amax();
        assert!((cosine - expected_cosine).amax() <= forcing_scale, "f_cos {cosine}");
        assert!((sine - expected_sine).amax() <= forcing_scale, "f_sin {sine} vs {expected_sine}");
        // The characteristic polynomial; the factors may be normalised differently from §7's:
        // made monic they agree, and their product is the characteristic polynomial.
        let polynomial: Vec<f64> = analysis(&generated).characteristic_polynomial.iter().map(|c| c.value).collect();
        let expected = reference.characteristic_polynomial();
        assert_each_within(&polynomial, &expected, 1e-10 * largest(&expected), "λ^k");
        let (quadratic, quartic) = characteristic_factors(&generated).unwrap();
        let (expected_quadratic, expected_quartic) = reference.section7_factors();
        for (value, wanted) in monic(&quadratic).iter().zip(monic(&expected_quadratic)) {
            assert_scaled(*value, wanted, 1e-12, wanted.abs().max(1.0), "monic quadratic");
        }
        for (value, wanted) in monic(&quartic).iter().zip(monic(&expected_quartic)) {
            assert_scaled(*value, wanted, 1e-10, wanted.abs().max(1.0), "monic quartic");
        }
        let product = polynomial_product(&quadratic, &quartic);
        let what = "factor product λ^k";
        assert_each_within(&product, &polynomial, 1e-12 * largest(&polynomial), what);
        // The roots of the two linearisations in true anomaly, and the operating point q = 0 at
        // rest.
        let (roots, expected) = (roots(&generated), roots(&reference));
        let distance = crate::numerics::root_distance(&roots, &expected);
        assert!(distance < 1e-10, "{roots:?} vs {expected:?}");
        let (q, q_dot, _) = lagrange_runtime::traits::Linearized::operating_point(&generated);
        assert_eq!((q.amax(), q_dot.amax()), (0.0, 0.0));
    }
}

#[test]
fn generated_model_analyses_consistently_in_both_conventions() {
    for convention in Convention::ALL {
        for (b_over_a, r) in [(1.0, 0.05), (5.0, 0.4), (8.0, 1.0)] {
            let generated = analyse_point::<Satellite>(b_over_a, r, convention).expect("analysis");
            let reference = analyse_point::<Reference>(b_over_a, r, convention).expect("analysis");
            assert!(generated.consistency.consistent, "{convention:?} {b_over_a} {r}: {:?}", generated.consistency);
            let roots = |point: &PointAnalysis| {
                point.symmetric_roots.iter().chain(&point.antisymmetric_roots).copied().collect::<Vec<_>>()
            };
            assert!(crate::numerics::root_distance(&roots(&generated), &roots(&reference)) < 1e-10);
            let (response, expected) = (generated.response.expect("response"), reference.response.expect("response"));
            assert!((response.theta - expected.theta).norm() < 1e-10 * expected.theta.norm());
            assert!((response.alpha - expected.alpha).norm() < 1e-10 * expected.theta.norm());
        }
    }
}
