//! Tests of the reports crate. The oracle, [`Reference`], is checked against the numbers and
//! closed forms of `shared/reference/bainum-coefficients.md` (cited by section, §) and against
//! an independent numerical linearisation of the energies of its §1; the report machinery is
//! checked against closed forms.

use crate::numerics::{analysis, linearize_lagrangian, root_distance, without_smallest};
use lagrange_runtime::nalgebra::{Complex, DMatrix, Matrix4, SVector};

use lagrange_runtime::polynomial::second_order_characteristic_polynomial;

use crate::output::report_json;
use crate::*;
use lagrange_runtime::polynomial::polynomial_product;

/// Asserts `|actual − expected| ≤ tolerance`.
pub(crate) fn assert_within(actual: f64, expected: f64, tolerance: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= tolerance,
        "{what}: expected {expected} ± {tolerance}, got {actual} (difference {:e})",
        actual - expected
    );
}

/// Asserts each `(what, actual, expected, tolerance)` with [`assert_within`].
pub(crate) fn assert_all_within(rows: &[(&str, f64, f64, f64)]) {
    for &(what, actual, expected, tolerance) in rows {
        assert_within(actual, expected, tolerance, what);
    }
}

/// Asserts that two lists have the same length and agree entry by entry within `tolerance`.
pub(crate) fn assert_each_within(actual: &[f64], expected: &[f64], tolerance: f64, what: &str) {
    assert_eq!(actual.len(), expected.len(), "{what}: {actual:?} vs {expected:?}");
    for (index, (value, wanted)) in actual.iter().zip(expected).enumerate() {
        assert_within(*value, *wanted, tolerance, &format!("{what} [{index}]"));
    }
}

/// Asserts that two floats agree to a relative tolerance.
fn assert_relative(actual: f64, expected: f64, tolerance: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= tolerance * expected.abs(),
        "{what}: expected {expected}, got {actual} (relative difference {:e})",
        (actual - expected) / expected
    );
}

fn reference(case: Case) -> Reference {
    Reference { parameters: case.nominal() }
}

fn nominal_equilibrium(case: Case) -> Equilibrium {
    equilibrium(&case.nominal(), reference(case).equilibrium_length()).expect("the nominal cases have an equilibrium")
}

// The equilibrium, §7.

#[test]
fn nominal_equilibria_match_the_reference_numbers() {
    // §7, nonsymmetric nominal case: μ = 275.917 slug, ω + s = 0.559465 rad/s,
    // μ(ω+s)² = 86.36 lb/ft, l_eq = 254.01 ft, L = 278.0 ft, tension 24,010 lb, station
    // acceleration 0.969 g; symmetric case: μ = 300 slug, μ(ω+s)² = 93.90 lb/ft,
    // l_eq = 256.32 ft, tension 26,322 lb; each to the precision printed there.
    let p = Case::Nonsymmetric.nominal();
    let n = nominal_equilibrium(Case::Nonsymmetric);
    let s = nominal_equilibrium(Case::Symmetric);
    #[rustfmt::skip]
    let rows = [
        ("ω + s, rad/s", p.omega + p.s, 0.559465, 5e-7),
        ("μ, slug", n.reduced_mass, 275.917, 5e-4),
        ("μ(ω+s)², lb/ft", n.mu_omega_s_squared, 86.36, 5e-3),
        ("l_eq, ft", n.l_eq, 254.01, 5e-3),
        ("L, ft", n.separation, 278.0, 5e-2),
        ("tension, lb", n.tension, 24_010.0, 5.0),
        ("station acceleration, g", n.station_acceleration_g, 0.969, 5e-4),
        ("symmetric μ, slug", s.reduced_mass, 300.0, 1e-12),
        ("symmetric μ(ω+s)², lb/ft", s.mu_omega_s_squared, 93.90, 5e-3),
        ("symmetric l_eq, ft", s.l_eq, 256.32, 5e-3),
        ("symmetric tension, lb", s.tension, 26_322.0, 0.5),
    ];
    assert_all_within(&rows);
}

#[test]
fn paper_equilibrium_numbers_differ_from_its_data_as_the_reference_says() {
    // The paper's printed numbers for the nonsymmetric case against what its data give (§7):
    // * "k > 86.94 lb/ft": the data give μ(ω+s)² = 86.36 lb/ft, 0.7 % below the printed value.
    // * "a tensile force of 25,000 lb": the data give 24,010 lb; the printed value is 4.1 %
    //   above it, "at best a rounded figure".
    // * "k = 275 ft" (meant: L = 275 ft): the data give L = 278.0 ft; the printed value is
    //   1.1 % below it.
    // The relative differences are computed from the data and compared with those implied by
    // the reference's rounded numbers (86.36 vs 86.94, 24,010 vs 25,000, 278.0 vs 275). Then
    // the reference's two comparisons for the tension: m1·g = 24,774 lb and
    // μ · 275 ft · (ω+s)² = 23,750 lb.
    let computed = nominal_equilibrium(Case::Nonsymmetric);
    let stiffness = 1.0 - computed.mu_omega_s_squared / paper_numbers::MU_OMEGA_S_SQUARED;
    let tension = paper_numbers::TENSION / computed.tension - 1.0;
    let separation = 1.0 - paper_numbers::SEPARATION / computed.separation;
    let m1 = Case::Nonsymmetric.nominal().m1;
    let mu_l_spin = computed.mu_omega_s_squared * paper_numbers::SEPARATION;
    #[rustfmt::skip]
    let rows = [
        ("μ(ω+s)² below the paper's 86.94", stiffness, 0.007, 5e-4),
        ("μ(ω+s)² below the paper's 86.94", stiffness, 1.0 - 86.36 / 86.94, 1e-4),
        ("paper's 25,000 lb over the tension", tension, 25_000.0 / 24_010.0 - 1.0, 3e-4),
        ("paper's 25,000 lb over the tension", tension, 0.041, 5e-4),
        ("paper's L = 275 ft below L", separation, 1.0 - 275.0 / 278.0, 2e-4),
        ("paper's L = 275 ft below L", separation, 0.011, 5e-4),
        ("m1 g, lb", m1 * STANDARD_GRAVITY, 24_774.0, 0.5),
        ("μ 275 ft (ω+s)², lb", mu_l_spin, 23_750.0, 5.0),
    ];
    assert_all_within(&rows);
}

#[test]
fn no_equilibrium_below_the_least_cable_stiffness() {
    // §6 C: "k > μ(ω+s)²" is the condition for an equilibrium to exist; 86.36 lb/ft here.
    let parameters = Station { k: 80.0, ..Case::Nonsymmetric.nominal() };
    let model = Reference { parameters };
    let error = analyse(&model).expect_err("no equilibrium for k below μ(ω+s)²");
    assert!(error.to_string().contains("μ(ω+s)²"), "{error}");
    assert!(least_damped_time_constant_s(&model).is_err());
}

// The coefficients and the linear equations, §2–§4.

#[test]
fn reference_coefficients_satisfy_the_identities_of_sections_3_and_4() {
    for case in Case::ALL {
        let model = reference(case);
        let g = model.reference_groups();
        let [a1, a2, a3, a4, _, a6, _, _, _, a10, a11, _, _, _, _, a16, a17, _] = model.coefficients();
        // §3: the correct a2 and a3 are a10 and a16.
        assert_eq!(a2, a10);
        assert_eq!(a3, a16);
        assert_relative(a6, -g.gamma * g.gamma, 1e-15, "a6 = −Γ²");
        // §4: g1 = a4 a10/a1 − a11 = 2Γ[Ī1(1+ρ̄2) − Ī2ρ̄1]/a1, and g2 likewise.
        let g1 = 2.0 * g.gamma * (g.i1_bar * (1.0 + g.rho2_bar) - g.i2_bar * g.rho1_bar) / a1;
        let g2 = 2.0 * g.gamma * (g.i2_bar * (1.0 + g.rho1_bar) - g.i1_bar * g.rho2_bar) / a1;
        assert_relative(a4 * a10 / a1 - a11, g1, 1e-12, "g1");
        assert_relative(a4 * a16 / a1 - a17, g2, 1e-12, "g2");
    }
    // The paper's symmetric-case statements: a11 = a17, a10 = a16, a7 = a13, a8 = a14, a9 = a15.
    let a = reference(Case::Symmetric).coefficients();
    for (left, right) in [(11, 17), (10, 16), (7, 13), (8, 14), (9, 15)] {
        let what = format!("a{left} = a{right}");
        assert_relative(a[left - 1], a[right - 1], 1e-14, &what);
    }
}

#[test]
fn reference_full_system_has_the_structure_of_section_3() {
    // §3: M is symmetric with determinant Ī1Ī2, and the l̄–β and l̄–φ rate couplings are skew.
    for case in Case::ALL {
        let model = reference(case);
        let (mass, damping, _) = model.full_matrices();
        let g = model.reference_groups();
        assert_eq!(mass, mass.transpose());
        let product = g.i1_bar * g.i2_bar;
        assert_relative(mass.determinant(), product, 1e-10, "det M = Ī1Ī2");
        for column in 1..4 {
            assert_eq!(damping[(0, column)], -damping[(column, 0)], "skew l̄ coupling in column {column}");
        }
    }
}

/// The Lagrangian `T − V` of §1 in `x = (l, θ, φ1, φ2, l̇, θ̇, φ̇1, φ̇2)`.
fn lagrangian(parameters: &Station, x: &SVector<f64, 8>) -> f64 {
    let p = parameters;
    let (l, phi1, phi2, l_dot, theta_dot, phi1_dot, phi2_dot) = (x[0], x[2], x[3], x[4], x[5], x[6], x[7]);
    let gamma = p.omega + theta_dot;
    let (omega1, omega2) = (gamma + phi1_dot, gamma + phi2_dot);
    let u_a = l_dot - omega1 * p.rho1 * phi1.sin() - omega2 * p.rho2 * phi2.sin();
    let u_b = gamma * l + omega1 * p.rho1 * phi1.cos() + omega2 * p.rho2 * phi2.cos();
    let kinetic =
        0.5 * p.i1 * omega1 * omega1 + 0.5 * p.i2 * omega2 * omega2 + 0.5 * reduced_mass(p) * (u_a * u_a + u_b * u_b);
    let potential = 0.5 * p.k * (l - p.l0).powi(2) + 0.5 * (p.c1 * phi1 * phi1 + p.c2 * phi2 * phi2);
    kinetic - potential
}

#[test]
fn reference_equations_agree_with_a_numerical_linearisation_of_the_energies() {
    // An independent check of the oracle: linearise Lagrange's equations of the §1 energies
    // about the steady spin (l = l_eq, θ̇ = s, φ = 0) by central differences of L = T − V:
    // M = L_q̇q̇, C = L_q̇q − L_qq̇ + F_q̇q̇, K = −L_qq, and the equilibrium residual L_l = 0.
    // Scaled as §2 prescribes (δl = l_eq l̄, d/dt = s d/dτ, the l-row divided by μ l_eq s², the
    // others by μ l_eq² s²), they must be the §3 matrices.
    for case in Case::ALL {
        let parameters = case.nominal();
        let model = reference(case);
        let l_eq = model.equilibrium_length();
        // Steps: 0.1 ft and 1e-3 rad for coordinates; rates enter L quadratically, so their
        // differences are exact and any step will do.
        let steps = [0.1, 1e-3, 1e-3, 1e-3, 1.0, 0.1, 0.1, 0.1];
        let numeric = linearize_lagrangian(
            |q, v| lagrangian(&parameters, &SVector::from_iterator(q.iter().chain(v).copied())),
            &[l_eq, 0.0, 0.0, 0.0],
            &[0.0, parameters.s, 0.0, 0.0],
            &steps,
        )
        .expect("x = (q, q̇) and its steps");
        // Eq. (21)/(47): ∂L/∂l vanishes at l_eq (relative to the tension it balances).
        let residual = numeric.residual[0];
        assert!(residual.abs() < 1e-6 * parameters.k * (l_eq - parameters.l0), "equilibrium residual {residual}");

        let dissipation = [parameters.k3, 0.0, parameters.k1, parameters.k2];
        let mu = reduced_mass(&parameters);
        let s = parameters.s;
        let coordinate_scale = [l_eq, 1.0, 1.0, 1.0];
        let row_scale = |row: usize| {
            if row == 0 {
                mu * l_eq * s * s
            } else {
                mu * l_eq * l_eq * s * s
            }
        };
        let mut damping = numeric.damping;
        for (index, dissipative) in dissipation.into_iter().enumerate() {
            damping[(index, index)] += dissipative;
        }
        let scaled = |matrix: &DMatrix<f64>, factor: f64| {
            Matrix4::from_fn(|i, j| matrix[(i, j)] * factor * coordinate_scale[j] / row_scale(i))
        };
        let (mass, damping) = (scaled(&numeric.mass, s * s), scaled(&damping, s));
        let stiffness = scaled(&numeric.stiffness, 1.0);
        let (expected_mass, expected_damping, expected_stiffness) = model.full_matrices();
        for (name, numeric, expected) in
            [("M", mass, expected_mass), ("C", damping, expected_damping), ("K", stiffness, expected_stiffness)]
        {
            for i in 0..4 {
                for j in 0..4 {
                    let (value, wanted) = (numeric[(i, j)], expected[(i, j)]);
                    assert!(
                        (value - wanted).abs() <= 1e-6 * wanted.abs() + 1e-9,
                        "{} case, {name}[{i}][{j}]: numerical linearisation {value}, reference {wanted}",
                        case.name()
                    );
                }
            }
        }
    }
}

#[test]
fn reduced_roots_are_the_full_eigenvalues_without_the_two_zero_roots() {
    // §3–§4: eliminating β by δp_θ = 0 removes exactly the double zero root of the cyclic β and
    // its first integral. Checked at both nominal cases and at a point far from them (the first
    // three of `parameter_sets`).
    for parameters in parameter_sets().into_iter().take(3) {
        let model = Reference { parameters };
        let reduced = reduced_roots_tau(&model).expect("reduced roots");
        let full = analysed_roots_tau(&model).expect("full eigenvalues");
        assert_eq!((reduced.len(), full.len()), (6, 8));
        let (without_zero_roots, zero_magnitude) = without_smallest(&full, 2).expect("eight eigenvalues");
        let smallest_reduced = reduced.iter().map(|root| root.norm()).fold(f64::INFINITY, f64::min);
        // A double (defective) zero root comes out of the eigenvalue iteration at about √ε.
        assert!(
            zero_magnitude < 1e-6 && smallest_reduced > 1e-2,
            "zero roots {zero_magnitude}, reduced {smallest_reduced}"
        );
        let distance = root_distance(&reduced, &without_zero_roots);
        assert!(distance < 1e-10, "reduced and full roots differ by {distance:e}");
    }
}

#[test]
fn characteristic_polynomial_matches_section_4() {
    for case in Case::ALL {
        let model = reference(case);
        let g = model.reference_groups();
        let [a1, _, _, a4, _, a6, _, _, a9, _, _, a12, _, _, a15, _, _, a18] = model.coefficients();
        let polynomial = model.characteristic_polynomial();
        // §4: the λ⁶ coefficient of the correct model is Ī1Ī2, and the constant term is
        // (a9a15 − a6²a12²)(a4² + a1a6 + a1a18).
        assert_relative(polynomial[6], g.i1_bar * g.i2_bar, 1e-12, "λ⁶ coefficient");
        let constant = (a9 * a15 - a6 * a6 * a12 * a12) * (a4 * a4 + a1 * a6 + a1 * a18);
        assert_relative(polynomial[0], constant, 1e-12, "λ⁰ coefficient");
        // The cofactor expansion agrees with det M · det(λI − A) from the runtime.
        let (mass, damping, stiffness) = model.reduced();
        let descending =
            second_order_characteristic_polynomial::<3, 6>(&mass, &damping, &stiffness).expect("runtime polynomial");
        for (power, value) in descending.iter().rev().enumerate() {
            let what = format!("λ^{power} coefficient");
            assert_relative(a1 * value, polynomial[power], 1e-9, &what);
        }
    }
}

#[test]
fn constant_term_without_restoring_springs_is_gamma_to_the_fourth_rho_rho_l() {
    // §4: with c1 = c2 = 0, a9a15 − a6²a12² = Γ⁴ρ̄1ρ̄2L̄ (so it vanishes only for Γ = 0).
    let parameters = Station { c1: 0.0, c2: 0.0, ..Case::Nonsymmetric.nominal() };
    let model = Reference { parameters };
    let g = model.reference_groups();
    let [_, _, _, _, _, a6, _, _, a9, _, _, a12, _, _, a15, _, _, _] = model.coefficients();
    let expected = g.gamma.powi(4) * g.rho1_bar * g.rho2_bar * g.l_bar;
    let constant = a9 * a15 - a6 * a6 * a12 * a12;
    assert_relative(constant, expected, 1e-12, "a9a15 − a6²a12²");
}

#[test]
fn symmetric_case_splits_into_the_antiphase_quadratic_and_the_in_phase_quartic() {
    // §5: with complete symmetry the characteristic polynomial is, up to a constant factor,
    // [Ī λ² + k̄1 λ + ρ̄Γ²(1+2ρ̄) + c̄] × [(λ² + a5λ + B)(D_c λ² + a8λ + a9 + a6a12) + 2g1²λ²],
    // with B = a6 + a4²/a1 + a18, D_c = Ī/a1 and g1 = 2ΓĪ/a1.
    let model = reference(Case::Symmetric);
    let g = model.reference_groups();
    let [a1, _, _, a4, a5, a6, _, a8, a9, _, _, a12, _, _, _, _, _, a18] = model.coefficients();
    let (i_bar, rho_bar) = (g.i1_bar, g.rho1_bar);
    let antiphase = [rho_bar * g.gamma * g.gamma * (1.0 + 2.0 * rho_bar) + g.c1_bar, g.k1_bar, i_bar];
    let b = a6 + a4 * a4 / a1 + a18;
    let g1 = 2.0 * g.gamma * i_bar / a1;
    let mut in_phase = polynomial_product(&[b, a5, 1.0], &[a9 + a6 * a12, a8, i_bar / a1]);
    in_phase[2] += 2.0 * g1 * g1;
    let product = polynomial_product(&antiphase, &in_phase);
    let polynomial = model.characteristic_polynomial();
    for power in 0..7 {
        let (monic, expected) = (polynomial[power] / polynomial[6], product[power] / product[6]);
        assert_relative(monic, expected, 1e-10, &format!("monic λ^{power} coefficient"));
    }
}

#[test]
fn symmetric_least_damped_mode_is_the_antiphase_mode_independent_of_c() {
    // §5: the antiphase mode decays at k̄1/(2Ī) per unit τ, k1/(2I) per second, whatever c is.
    // At the symmetric nominal point it is the least-damped mode, so the time constant is
    // 2I/k1 = 2 · 86,400 / 13,000 s.
    let expected = 2.0 * 86_400.0 / 13_000.0;
    for c in [0.0, 2500.0, 5000.0, 10_000.0] {
        let parameters = Station { c1: c, c2: c, ..Case::Symmetric.nominal() };
        let time_constant = least_damped_time_constant_s(&Reference { parameters }).expect("analysis").expect("stable");
        let what = format!("least-damped time constant at c = {c}");
        assert_relative(time_constant, expected, 1e-10, &what);
    }
}

#[test]
fn point_mass_limit_gives_the_cable_equation() {
    // §5: with I = ρ = 0 the l-row is l̄'' + k̄3 l̄' + (k̄ + 3Γ²) l̄ = 0, uncoupled from φ.
    let parameters = Station { i1: 0.0, i2: 0.0, rho1: 0.0, rho2: 0.0, ..Case::Nonsymmetric.nominal() };
    let model = Reference { parameters };
    let g = model.reference_groups();
    let (_, damping, stiffness) = model.reduced();
    assert_relative(damping[(0, 0)], g.k3_bar, 1e-15, "k̄3");
    let expected = g.k_bar + 3.0 * g.gamma * g.gamma;
    assert_relative(stiffness[(0, 0)], expected, 1e-14, "k̄ + 3Γ²");
    assert_eq!((damping[(0, 1)], damping[(0, 2)]), (0.0, 0.0));
}

#[test]
fn routh_hurwitz_verdicts_follow_the_stability_conditions() {
    // Both nominal designs are stable, with every Hurwitz determinant positive.
    for case in Case::ALL {
        let analysis = analyse(&reference(case)).expect("analysis");
        assert!(analysis.routh_hurwitz.stable, "{} case", case.name());
        assert_eq!(analysis.routh_hurwitz.unstable_root_count, Some(0));
        assert!(analysis.least_damped_time_constant_s.is_some());
        assert!(analysis.consistency.consistent, "{:?}", analysis.consistency);
    }
    // Without rotary damping (k1 = k2 = 0) the symmetric antiphase mode is undamped (§5): not
    // stable, and no time constant.
    let undamped = Station { k1: 0.0, k2: 0.0, ..Case::Symmetric.nominal() };
    let analysis = analyse(&Reference { parameters: undamped }).expect("analysis");
    assert!(!analysis.routh_hurwitz.stable);
    assert_eq!(analysis.least_damped_time_constant_s, None);
    // With c1 = c2 = 0 and the spin equal and opposite to the orbital rate (Γ = 0) the constant
    // term vanishes (§4 and the paper's remark): a zero root, not stable.
    let parameters = Case::Nonsymmetric.nominal();
    let counter_spinning = Station { c1: 0.0, c2: 0.0, s: -parameters.omega, ..parameters };
    let model = Reference { parameters: counter_spinning };
    assert_eq!(model.reference_groups().gamma, 0.0);
    assert_eq!(model.characteristic_polynomial()[0], 0.0);
    let analysis = analyse(&model).expect("analysis");
    assert!(!analysis.routh_hurwitz.stable);
}

// The printed table.

#[test]
fn printed_appendix_is_wrong_in_a2_and_a3_only() {
    // §3: "16 of the 18 Appendix coefficients are reproduced exactly; a2 and a3 are not."
    let wrong: Vec<&str> = printed_coefficients().iter().filter(|c| !c.correct).map(|c| c.name).collect();
    assert_eq!(wrong, ["a2", "a3"]);
    assert_eq!(printed_coefficients()[1].printed, "Ī1");
    assert_eq!(printed_coefficients()[2].printed, "Ī2");
    let names: Vec<String> = (1..=18).map(|index| format!("a{index}")).collect();
    let printed_names: Vec<&str> = printed_coefficients().iter().map(|c| c.name).collect();
    assert_eq!(printed_names, names);
    let coefficients = analysis(&reference(Case::Symmetric)).coefficients;
    let names: Vec<&str> = coefficients.iter().map(|c| c.name).collect();
    assert_eq!(names, printed_names);
    assert_eq!(printed_group_definition("k3_bar"), None);
}

// The generated code against the oracle, through the same trait (`Model`).

/// The parameter sets compared: the two nominal cases, and two far from them.
fn parameter_sets() -> Vec<Station> {
    let nonsymmetric = Case::Nonsymmetric.nominal();
    vec![
        nonsymmetric,
        Case::Symmetric.nominal(),
        Station { k: 300.0, k3: 5.0, c1: 0.0, c2: 20_000.0, k1: 1000.0, ..nonsymmetric },
        Station { omega: -0.3 * nonsymmetric.s, rho2: 30.0, i2: 5000.0, k2: 30_000.0, ..nonsymmetric },
    ]
}

/// The value of `name` in a list of named values.
fn value_of(values: &[lagrange_runtime::model::Named], name: &str) -> f64 {
    values.iter().find(|value| value.name == name).expect(name).value
}

#[test]
fn generated_equilibrium_coefficients_roots_and_polynomial_match_the_reference() {
    for generated in parameter_sets() {
        let reference = Reference { parameters: generated };
        let (unknowns, expected) = (analysis(&generated).unknowns, analysis(&reference).unknowns);
        assert_relative(value_of(&unknowns, "l_eq"), value_of(&expected, "l_eq"), 1e-12, "l_eq");
        assert_relative(generated.time_scale(), analysis(&reference).time_scale, 1e-15, "time scale");
        let expected = analysis(&reference).coefficients;
        for coefficient in analysis(&generated).coefficients {
            let wanted = value_of(&expected, coefficient.name);
            assert_relative(coefficient.value, wanted, 1e-12, coefficient.name);
        }
        let roots = reduced_roots_tau(&generated).expect("generated reduced roots");
        let expected = reduced_roots_tau(&reference).expect("reference reduced roots");
        assert!(root_distance(&roots, &expected) < 1e-10, "reduced roots {roots:?} vs {expected:?}");
        // The dimensional 4-DOF linearisation, scaled to τ, without its two zero roots.
        let full = full_eigenvalues_tau(&generated).expect("full eigenvalues");
        let (full, _) = without_smallest(&full, 2).expect("eight");
        assert!(root_distance(&full, &expected) < 1e-8, "full eigenvalues {full:?} vs {expected:?}");
        // Same normalisation, a1·det(Mλ² + Cλ + K): the coefficients agree one by one.
        let expected = reference.characteristic_polynomial();
        for (power, value) in analysis(&generated).characteristic_polynomial.iter().enumerate() {
            assert_relative(value.value, expected[power], 1e-9, &format!("λ^{power}"));
        }
    }
    for case in Case::ALL {
        let analysis = analyse(&case.nominal()).expect("analysis");
        assert!(analysis.consistency.consistent, "{} case: {:?}", case.name(), analysis.consistency);
    }
}

// The report machinery.

#[test]
fn studies_run_on_every_case_and_parameter_and_write_csv() {
    let studies = run_studies::<Reference>(3, &indicatif::ProgressBar::hidden()).expect("studies");
    let keys: Vec<(&str, &str)> = studies.iter().map(|study| (study.key.name(), study.parameter.name)).collect();
    assert_eq!(
        keys,
        [
            ("symmetric", "c"),
            ("symmetric", "k1"),
            ("nonsymmetric", "c"),
            ("nonsymmetric", "k"),
            ("nonsymmetric", "k1"),
            ("nonsymmetric", "k3"),
        ]
    );
    // The symmetric k1 study starts at k1 = 0, where the antiphase mode is undamped.
    assert!(!studies[1].points[0].defined());
    // At every study's nominal point the time constant is the nominal design's.
    for study in &studies {
        let nominal = least_damped_time_constant_s(&reference(study.key)).expect("nominal").expect("stable");
        assert_eq!(study.at_nominal(), Some(nominal));
    }
    let csv = studies_csv(&studies);
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("case,parameter,value,least_damped_time_constant_s,stable"));
    assert!(csv.contains("symmetric,k1,0,,false\n"), "{csv}");
    let points: usize = studies.iter().map(|study| study.points.len()).sum();
    assert_eq!(lines.count(), points);
}

#[test]
fn plots_are_svg_with_text_and_no_fonts_needed() {
    let studies = run_studies::<Reference>(5, &indicatif::ProgressBar::hidden()).expect("studies");
    let directory = std::env::temp_dir().join(format!("lagrange-reports-test-{}", std::process::id()));
    std::fs::create_dir_all(&directory).expect("temporary directory");
    let path = directory.join("symmetric.svg");
    plot_studies(&studies, Case::Symmetric, "Fig. 4", &path).expect("plot");
    let svg = std::fs::read_to_string(&path).expect("read the plot");
    std::fs::remove_dir_all(&directory).expect("remove the temporary directory");
    assert!(svg.starts_with("<svg"));
    assert!(svg.contains("<text") && svg.contains("Least-damped time constant, symmetric case"));
    assert!(svg.contains("k1 = k2, ft·lb·s/rad"));
}

#[test]
fn report_json_has_the_required_fields() {
    let analyses: Vec<(Case, CaseAnalysis)> =
        Case::ALL.iter().map(|&case| (case, analyse(&reference(case)).expect("analysis"))).collect();
    let studies = run_studies::<Reference>(3, &indicatif::ProgressBar::hidden()).expect("studies");
    let text = report_json("Reference", &analyses, &studies).expect("json");
    let json: serde_json::Value = serde_json::from_str(&text).expect("valid JSON");
    for case in ["nonsymmetric", "symmetric"] {
        let equilibrium = &json["equilibrium"][case];
        for key in ["mu_omega_s_squared", "l_eq", "tension"] {
            assert!(equilibrium[key].is_f64(), "equilibrium.{case}.{key}");
        }
        let json_case = &json["cases"][case];
        let length = |value: &serde_json::Value| value.as_array().map(Vec::len);
        let roots = json_case["roots_tau"].as_array().expect("roots_tau");
        assert_eq!(roots.len(), 6);
        assert!(roots.iter().all(|root| length(root) == Some(2)));
        assert!(json_case["least_damped_time_constant_s"].is_f64());
        assert_eq!(length(&json_case["full_eigenvalues_tau"]), Some(8));
        let polynomial = &json_case["characteristic_polynomial"]["ascending"];
        assert_eq!(length(polynomial), Some(7));
        let determinants = &json_case["routh_hurwitz"]["hurwitz_determinants"];
        assert_eq!(length(determinants), Some(6));
        assert_eq!(json["cases"][case]["routh_hurwitz"]["stable"], true);
        for index in 1..=18 {
            assert!(json["coefficients"][format!("a{index}")][format!("value_{case}")].is_f64());
        }
    }
    assert_eq!(json["coefficients"]["a2"]["printed"], "Ī1");
    assert_eq!(json["coefficients"]["a2"]["derived"], "i1_bar + rho1_bar*l_bar");
    // The coefficients keep their order: a9 before a10.
    assert!(text.find("\"a9\"") < text.find("\"a10\""));
    // The least-damped time constant is the time scale over the smallest decay rate of the roots.
    let nonsymmetric = &json["cases"]["nonsymmetric"];
    let slowest = nonsymmetric["roots_tau"]
        .as_array()
        .expect("roots")
        .iter()
        .map(|root| -root[0].as_f64().expect("re"))
        .fold(f64::INFINITY, f64::min);
    let time_scale = nonsymmetric["time_scale_s"].as_f64().expect("time scale");
    let time_constant = nonsymmetric["least_damped_time_constant_s"].as_f64();
    let one_over_s = 1.0 / (32.0 * std::f64::consts::PI / 180.0);
    assert_relative(time_scale, one_over_s, 1e-15, "1/s");
    assert_relative(time_constant.expect("τ"), time_scale / slowest, 1e-15, "time constant");
}

/// The constrained report's critical spin rate of a thin disc's upright rolling is the
/// classical `√(g/(3r))` (Routh; and exactly `√654/10` from the independent SymPy `KanesMethod`
/// derivation in `tests/data/rolling_disc_kane.py`).
#[test]
fn constrained_report_critical_spin_rate_is_the_classical_one() {
    let critical = crate::constrained::critical_spin_rate().unwrap();
    let expected = (9.81f64 / (3.0 * 0.5)).sqrt();
    assert!((critical - expected).abs() < 1e-9 * expected, "{critical} vs {expected}");
}

#[test]
fn constrained_report_has_every_field_the_issue_names() {
    let report = serde_json::to_value(crate::constrained::report().unwrap()).unwrap();
    for spin in ["2", "5", "10"] {
        let pairs = report["rolling_disc"]["eigenvalues"][spin].as_array().unwrap();
        assert_eq!(pairs.len(), 2, "spin {spin}: {pairs:?}");
    }
    let angle = report["four_bar"]["equilibrium_crank_angle"].as_f64().unwrap();
    assert!((0.0..std::f64::consts::TAU).contains(&angle));
    // ω = √(g/l) for l = 1.
    let frequency = report["cartesian_pendulum"]["frequency"].as_f64().unwrap();
    assert!((frequency - 9.81f64.sqrt()).abs() < 1e-12);
}

/// The pitch chart on a few points: inside the first tongue (K = 1/12 at e = 0.1, where the
/// tongue of 3K = m²/4 with m = 1 starts at e = 0) unstable, between the tongues (K = 0.2)
/// bounded, and the CSV has the issue's columns.
#[test]
fn pitch_stability_chart_marks_the_first_tongue() {
    use lagrange_study::{run, StudyArgs};
    let out = std::env::temp_dir().join(format!("lagrange-pitch-{}", std::process::id()));
    let study = run::<lagrange_models::EllipticPitchSatellite>(&StudyArgs {
        model: "EllipticPitchSatellite".into(),
        set: vec!["n=1".into()],
        parameters: None,
        vary: vec![format!("k={}:0.2:2", 1.0 / 12.0), "e=0.1:0.1:1".into()],
        frequencies: None,
        shard: None,
        out: out.clone(),
    })
    .unwrap();
    std::fs::remove_dir_all(&out).unwrap();
    let outcome = |index: usize| study.points[index].outcome.as_ref().unwrap();
    let (inside, between) = (outcome(0), outcome(1));
    assert!(!inside.stable && inside.largest_multiplier.unwrap() > 1.01);
    assert!(between.stable && (between.largest_multiplier.unwrap() - 1.0).abs() < 1e-8);
    assert!(crate::pitch_stability::csv(&study).starts_with("K,e,max_multiplier,stable\n"));
}

/// Etkin's satellite in an exact Kepler orbit (the generated `EtkinSatelliteEccentric`): as
/// e → 0 its Floquet multipliers are `exp(2π λ)` of the circular orbit's eigenvalues (the
/// generated `EtkinSatellite`'s state matrix, in ν), and the forced pitch amplitude over e is
/// the first-order |θ0/e|, 4.212 in the consistent conventions (reference §11; 4.2115 by the
/// nonlinear integration of `etkin::tests`).
#[test]
fn etkin_eccentric_reduces_to_the_circular_orbit_as_e_vanishes() {
    use lagrange_runtime::floquet::{floquet_of, floquet_tolerances};
    use lagrange_runtime::modal::eigenvalues;
    use lagrange_runtime::traits::Linearized;
    let circular = crate::etkin::table_i(5.0, 0.4);
    let mut expected: Vec<Complex<f64>> = eigenvalues(&circular.state_matrix().unwrap())
        .unwrap()
        .iter()
        .map(|lambda| (lambda * std::f64::consts::TAU).exp())
        .collect();
    expected.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(b.im.total_cmp(&a.im)));
    for e in [0.0, 1e-7] {
        let analysis =
            floquet_of(&crate::etkin_eccentric::satellite(5.0, 0.4, e).unwrap(), &floquet_tolerances()).unwrap();
        eprintln!("e = {e}: {:?}", analysis.multipliers);
        for (multiplier, wanted) in analysis.multipliers.iter().zip(&expected) {
            assert!((multiplier - wanted).norm() < 1e-8, "e = {e}: {multiplier} vs exp(2πλ) = {wanted}");
        }
    }
    let far = floquet_of(&crate::etkin_eccentric::satellite(5.0, 0.4, 0.3).unwrap(), &floquet_tolerances()).unwrap();
    eprintln!("e = 0.3: {:?}", far.multipliers);
    let point = crate::etkin_eccentric::point(5.0, 0.4, 1e-4).unwrap();
    eprintln!("slope {}", point.theta_amplitude / 1e-4);
    assert_within(point.theta_amplitude / 1e-4, 4.2115, 5e-4, "|θ|/e as e → 0");
}

/// Etkin's satellite in three dimensions (the generated `EtkinSatellite3d`): its pitch plane
/// is the planar model's (the generated `EtkinSatellite`, Eq. 2.43) entry for entry, its
/// roll–yaw block decouples, and with the hinges fixed laterally (they turn about the pitch
/// axis only) roll–yaw is a rigid body of the composite inertias, whose modes are the
/// roll–yaw quartic's, undamped.
#[test]
fn etkin_3d_pitch_plane_is_the_planar_model_and_roll_yaw_the_rigid_quartic() {
    use crate::etkin_lateral::{
        lateral_modes, lateral_state_matrix, rigid_roll_yaw_frequencies, satellite, PITCH_PLANE,
    };
    use crate::numerics::submatrix;
    use lagrange_runtime::traits::Linearized;
    for (b_over_a, r) in [(5.0, 0.4), (2.0, 0.1), (9.0, 1.0)] {
        let spatial = satellite(b_over_a, r).unwrap();
        let planar = crate::etkin::table_i(b_over_a, r);
        for (name, spatial_matrix, planar_matrix) in [
            ("M", submatrix(&spatial.linear_mass(), PITCH_PLANE), planar.linear_mass()),
            ("C", submatrix(&spatial.linear_damping(), PITCH_PLANE), planar.linear_damping()),
            ("K", submatrix(&spatial.linear_stiffness(), PITCH_PLANE), planar.linear_stiffness()),
        ] {
            let difference = (spatial_matrix - planar_matrix).amax();
            assert!(
                difference < 1e-12 * planar_matrix.amax().max(1e-300),
                "b/a = {b_over_a}, r = {r}, {name}: {spatial_matrix} vs {planar_matrix}"
            );
        }
        let p = crate::etkin::table_i(b_over_a, r);
        let arm = p.m_rod * (p.a + p.ell).powi(2) + p.b_rod;
        let expected = rigid_roll_yaw_frequencies(p.a_b + 2.0 * arm, p.b_b + 2.0 * arm, p.c_b);
        // Eigenvalues ±i s for each root (a double zero root, a neutral yaw, is resolved to
        // about √ε).
        let mut actual = lagrange_runtime::modal::eigenvalues(&lateral_state_matrix(b_over_a, r).unwrap()).unwrap();
        let mut wanted: Vec<Complex<f64>> =
            expected.iter().flat_map(|s| [Complex::new(0.0, *s), Complex::new(0.0, -*s)]).collect();
        let order = |x: &Complex<f64>, y: &Complex<f64>| x.im.total_cmp(&y.im).then(x.re.total_cmp(&y.re));
        actual.sort_by(order);
        wanted.sort_by(order);
        for (value, target) in actual.iter().zip(&wanted) {
            assert!((value - target).norm() < 1e-6, "b/a = {b_over_a}, r = {r}: {actual:?} vs {wanted:?}");
        }
    }
    // Table I's body has equal moments (A_b = B_b = C_b), and the rods add the same to roll and
    // pitch, so k₃ = (B − A)/C = 0: yaw is neutral, and roll oscillates at √(1 + 3k₁).
    let modes = lateral_modes(5.0, 0.4).unwrap();
    let oscillating: Vec<f64> =
        modes.iter().filter(|mode| mode.natural_frequency > 1e-6).map(|mode| mode.natural_frequency).collect();
    let p = crate::etkin::table_i(5.0, 0.4);
    let arm = p.m_rod * (p.a + p.ell).powi(2) + p.b_rod;
    let k1 = (p.b_b + 2.0 * arm - p.c_b) / (p.a_b + 2.0 * arm);
    assert_eq!(oscillating.len(), 1, "{modes:?}");
    assert_within(oscillating[0], (1.0 + 3.0 * k1).sqrt(), 1e-9, "roll frequency at b/a = 5");
}
